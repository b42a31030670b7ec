"""Drawing of a :class:`slipkit.animate.Scene`, frame by frame, into a GIF (Pillow) or an MP4 (ffmpeg).

Plotting never integrates: the scene holds the sampled run; this module only draws it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import animation
from matplotlib.patches import Circle, Polygon, Rectangle

from . import plt

__all__ = ["write_animation", "draw_frame", "spring_points"]

_GROUND = "#6b5b4b"
_BODY = "#2f5597"
_ACT = "#7f7f7f"
_LEG = "#333333"


def spring_points(a: np.ndarray, b: np.ndarray, coils: int = 6, width: float = 0.04) -> np.ndarray:
    """A zig-zag from ``a`` to ``b`` (2-vectors): straight ends, ``coils`` teeth of half-width ``width``.

    Parameters
    ----------
    a, b : array_like
        End points.
    coils : int, optional
        Number of teeth.
    width : float, optional
        Half-width of a tooth (plot units).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    L = float(np.hypot(*d))
    if L < 1e-12:
        return np.vstack([a, b])
    u = d / L
    nrm = np.array([-u[1], u[0]])
    s = np.concatenate([[0.0, 0.15], 0.15 + 0.7 * (np.arange(2 * coils) + 0.5) / (2 * coils), [0.85, 1.0]])
    off = np.concatenate([[0.0, 0.0], width * np.where(np.arange(2 * coils) % 2 == 0, 1.0, -1.0), [0.0, 0.0]])
    return a + np.outer(s * L, u) + np.outer(off, nrm)


def _force_colour(f: float, scale: float) -> Any:
    """Spring colour: grey unloaded, toward red as the force reaches ``scale``."""
    x = min(max(f / scale, 0.0), 1.0) if scale > 0 else 0.0
    return (0.35 + 0.6 * x, 0.35 * (1 - x), 0.35 * (1 - x))


def _ground(ax: Any, x0: float, x1: float, terrain: Any = None, h: float = 0.0) -> None:
    if terrain is None:
        xs, hs = np.array([x0, x1]), np.array([h, h])
    else:
        edges = terrain.edges[(terrain.edges > x0) & (terrain.edges < x1)]
        xs = np.repeat(np.concatenate([[x0], edges, [x1]]), 2)[1:-1]
        hs = np.repeat(terrain.height(np.concatenate([[x0], edges])), 2)
    ax.fill_between(xs, hs, min(hs.min(), h) - 1.0, color="#e6ddd1", lw=0)
    ax.plot(xs, hs, color=_GROUND, lw=1.5)
    # tick marks every 0.5 m so that forward motion shows when the view follows the body
    for xt in np.arange(math.floor(x0 * 2) / 2, x1 + 0.5, 0.5):
        ht = h if terrain is None else terrain.height(xt)
        ax.plot([xt, xt - 0.08], [ht, ht - 0.08], color=_GROUND, lw=0.8)


def _leg(ax: Any, hip: np.ndarray, foot: np.ndarray, act: float, force: float, fscale: float, a0: float) -> None:
    """Actuator (grey bar, ``a0 + act`` long from the hip) then the spring to the foot."""
    d = foot - hip
    L = float(np.hypot(*d))
    u = d / L if L > 0 else np.array([0.0, -1.0])
    mid = hip + u * min(max(a0 + act, 0.02), L)
    ax.plot(*np.vstack([hip, mid]).T, color=_ACT, lw=5, solid_capstyle="butt", zorder=3)
    sp = spring_points(mid, foot, coils=6, width=0.035 * L if L > 0 else 0.03)
    ax.plot(*sp.T, color=_force_colour(force, fscale), lw=1.6, zorder=2)
    ax.add_patch(Circle(tuple(foot), 0.02 * max(L, 0.2), color=_LEG, zorder=4))


def _frame_scm(ax: Any, sc: Any, i: int) -> None:
    d, inf = sc.data, sc.info
    y, th, ph = d["y"][i], d["theta"][i], d["phase"][i]
    l1, l2, l0 = inf["l1"], inf["l2"], inf["l0"]
    r = l1 * math.cos(th) + l2 * math.sqrt(max(1.0 - (l1 / l2 * math.sin(th)) ** 2, 0.0))
    pin = np.array([l1 * math.sin(th), y - l1 * math.cos(th)])
    slider = np.array([0.0, y - r])
    spring_len = (y - r) if ph == 1 else l0
    foot = np.array([0.0, y - r - spring_len])
    ymax = float(np.max(d["y"])) + 0.12
    _ground(ax, -0.3, 0.3)
    ax.add_patch(Rectangle((-0.09, y), 0.18, 0.06, color=_BODY, zorder=5))
    ax.plot([0, 0], [y, slider[1]], color="#cccccc", lw=0.8, ls=":", zorder=1)  # slider guide
    ax.plot(*np.vstack([[0.0, y], pin]).T, color="#c55a11", lw=3, zorder=6)  # crank arm l1
    ax.plot(*np.vstack([pin, slider]).T, color=_LEG, lw=2, zorder=6)  # connecting rod l2
    ax.add_patch(Circle((0.0, y), 0.012, color="k", zorder=7))
    ax.add_patch(Rectangle((-0.02, slider[1] - 0.01), 0.04, 0.02, color=_ACT, zorder=6))
    sp = spring_points(slider, foot, coils=7, width=0.025)
    ax.plot(*sp.T, color=_force_colour(l0 - spring_len, 0.3 * l0), lw=1.6, zorder=2)
    ax.add_patch(Circle(tuple(foot), 0.01, color=_LEG, zorder=4))
    ax.set_xlim(-0.3, 0.3)
    ax.set_ylim(-0.05, ymax)
    ax.text(0.02, 0.97, f"θ = {math.degrees(th):4.1f}°  y = {y:.3f} m", transform=ax.transAxes, va="top", fontsize=7)


def _frame_aslip(ax: Any, sc: Any, i: int) -> None:
    d, inf = sc.data, sc.info
    ell0 = inf["ell0"]
    x, y, ell, th = d["x"][i], d["y"][i], d["ell"][i], d["theta"][i]
    hip = np.array([x, y])
    foot = hip - ell * np.array([math.cos(th), math.sin(th)])
    w = 3.2 * ell0
    x0, x1 = x - 0.4 * w, x + 0.6 * w
    ymin = float(np.min(d["ground"])) - 0.15 * ell0
    ymax = float(np.max(d["y"])) + 0.3 * ell0
    _ground(ax, x0, x1, inf.get("terrain"), float(d["ground"][i]))
    seen = d["foot"][: i + 1]
    ax.plot(seen[np.isfinite(seen)], d["ground"][: i + 1][np.isfinite(seen)], "x", color="#c00000", ms=4, zorder=3)
    _leg(ax, hip, foot, d["l_act"][i], d["force"][i], 2.5 * inf["k"] * 0.1 * ell0, 0.3 * ell0)
    ax.add_patch(Circle((x, y), 0.09 * ell0, color=_BODY, zorder=5))
    ax.plot(d["x"][: i + 1], d["y"][: i + 1], color=_BODY, lw=0.6, alpha=0.4, zorder=1)
    ax.set_xlim(x0, x1)
    ax.set_ylim(ymin, ymax)
    ax.text(
        0.02,
        0.97,
        f"ℓ_act = {100 * d['l_act'][i]:+5.1f} cm  F = {d['force'][i]:5.0f} N",
        transform=ax.transAxes,
        va="top",
        fontsize=7,
    )


def _frame_hopper(ax: Any, sc: Any, i: int) -> None:
    d, inf = sc.data, sc.info
    ell0 = inf["ell0"]
    xb, yb, phi, th, ell = d["xb"][i], d["yb"][i], d["phi"][i], d["theta"][i], d["ell"][i]
    hip = np.array([xb, yb])
    u = np.array([math.cos(th), math.sin(th)])
    foot = hip - ell * u
    w = 3.2 * ell0
    x0, x1 = xb - 0.4 * w, xb + 0.6 * w
    _ground(ax, x0, x1)
    seen = d["foot"][: i + 1]
    ax.plot(seen[np.isfinite(seen)], np.zeros(np.isfinite(seen).sum()), "x", color="#c00000", ms=4, zorder=3)
    _leg(
        ax,
        hip,
        foot,
        d["ell_act"][i] if d["phase"][i] == 1 else 0.0,
        d["force"][i],
        2.0 * np.max(d["force"]),
        ell0 - inf["ellk0"],
    )
    mass = foot + inf["ell_l"] * u  # the leg's COM, ell_l from the foot
    ax.add_patch(Circle(tuple(mass), 0.035 * ell0, color="#548235", zorder=6))
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, -s], [s, c]])
    box = np.array([[-0.25, -0.07], [0.25, -0.07], [0.25, 0.07], [-0.25, 0.07]]) * ell0
    ax.add_patch(Polygon(hip + box @ R.T, closed=True, color=_BODY, zorder=5))
    ax.plot(d["xb"][: i + 1], d["yb"][: i + 1], color=_BODY, lw=0.6, alpha=0.4, zorder=1)
    ax.set_xlim(x0, x1)
    ax.set_ylim(-0.15 * ell0, float(np.max(d["yb"])) + 0.3 * ell0)
    ax.text(
        0.02,
        0.97,
        f"φ = {math.degrees(phi):+5.1f}°  θ = {math.degrees(th):5.1f}°",
        transform=ax.transAxes,
        va="top",
        fontsize=7,
    )


_DRAW = {"scm": _frame_scm, "aslip": _frame_aslip, "terrain": _frame_aslip, "hopper": _frame_hopper}


def draw_frame(ax: Any, sc: Any, i: int) -> None:
    """Draw frame ``i`` of scene ``sc`` on ``ax`` (cleared first).

    Parameters
    ----------
    ax : matplotlib Axes
        Target axes.
    sc : slipkit.animate.Scene
        The scene.
    i : int
        Frame index.
    """
    ax.cla()
    _DRAW[sc.model](ax, sc, i)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{sc.info['title']}   t = {sc.t[i]:4.2f} s", fontsize=7)


def write_animation(sc: Any, path: Path | str, fps: int = 12, dpi: int = 80) -> Path:
    """Write scene ``sc`` to ``path``: GIF through Pillow, MP4 through ffmpeg (by the extension).

    Parameters
    ----------
    sc : slipkit.animate.Scene
        The frames.
    path : path
        ``.gif`` or ``.mp4``.
    fps : int, optional
        Frames per second.
    dpi : int, optional
        Resolution of the 4 x 3 inch frames.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(4.0, 3.0))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.92)
    writer = animation.FFMpegWriter(fps=fps) if path.suffix.lower() == ".mp4" else animation.PillowWriter(fps=fps)
    try:
        with writer.saving(fig, str(path), dpi):
            for i in range(sc.n):
                draw_frame(ax, sc, i)
                writer.grab_frame()
    finally:
        plt.close(fig)
    return path
