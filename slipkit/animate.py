"""Animations of a run: ``animate(model, out, ...)`` writes a GIF (or an MP4 when ffmpeg exists).

Models:

============  ==========================================================================  ==================
``model``     what is shown                                                               default run
============  ==========================================================================  ==================
``scm``       SLIP-SCM strides: body, slider-crank (arm and rod), spring, ground          y = 0.6 m, θ2 = 24°
``aslip``     active-SLIP jumps: body, series actuator (ℓ_act), spring (coloured by        (0, 1.4, 2.0),
              its force), foot, footholds                                                  apex controller
``hopper``    the planar hopper: body (attitude φ), leg with its mass, actuator, spring   (0, 1.3, 1.5),
                                                                                           apex controller
``terrain``   active-SLIP jumps over seeded rough terrain (the plant lands where the     (0, 1.4, 1.5),
              fall meets the ground; ``slipkit.control.run_jumps`` with ``terrain=``)    apex controller
============  ==========================================================================  ==================

Every frame is drawn from the trajectory API (``slipkit.scm.trajectory``,
``slipkit.aslip.trajectory``, ``slipkit.hopper.trajectory``): the samples of the
step's own recorded run, so the animation shows exactly what the map computed.
Without ``control``, the active SLIP, the hopper and the terrain run plan each
jump with :class:`~slipkit.control.ApexController` on the improved approximate
map toward the start's (y, ẋ) (steady hopping); with ``control`` every jump uses
it.  The run stops at the first failed jump (its status is in the result); a
first jump that fails raises :class:`~slipkit.errors.ParameterError`.

Frames: SCM and active-SLIP trajectories are sampled with the same number of
frames in descent, stance and ascent, so the short stance plays in slow motion
(the caption says so); the hopper's frames are uniform in time.  Defaults keep a
GIF at a few hundred kB (low fps, small dpi).
"""
from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError
from .params import check_int
from .status import StepStatus

__all__ = ["MODELS", "AnimationResult", "Scene", "animate", "scene", "report_animations"]

#: the model names :func:`animate` accepts
MODELS = ("scm", "aslip", "hopper", "terrain")
_SUFFIXES = (".gif", ".mp4")


@dataclass
class Scene:
    """What one animation draws: per-frame series (``data``, all of length ``n``) and static ``info``."""

    model: str
    t: np.ndarray                                      #: time of each frame from the first apex [s]
    data: dict[str, np.ndarray]                        #: per-frame series by name
    info: dict[str, Any] = field(default_factory=dict)  #: parameters, terrain, the frame title
    jumps: int = 0                                     #: jumps (strides) completed
    stopped: StepStatus | None = None                  #: status of the jump that ended the run early, if any

    @property
    def n(self) -> int:
        return int(self.t.size)


@dataclass(frozen=True)
class AnimationResult:
    """The written file, its frame count, the jumps shown and why the run stopped early (None: it did not)."""

    path: Path
    frames: int
    jumps: int
    stopped: StepStatus | None


def _vec(name: str, value: Any, size: int, what: str) -> tuple[float, ...]:
    from .control._common import check_vector
    return check_vector(name, value, size, what)


def _frame_rows(n_samples: int, per_jump: int) -> np.ndarray:
    return np.unique(np.linspace(0, n_samples - 1, per_jump).round().astype(int))


def _concat(parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """The jumps one after the other; a jump's first frame (the previous one's last apex) is dropped."""
    return {k: np.concatenate([p[k][1 if j else 0:] for j, p in enumerate(parts)]) for k in parts[0]}


def _scm_scene(start: Any, control: Any, jumps: int, per_jump: int) -> Scene:
    from .scm import ScmExactMap, ScmParams
    from .scm.trajectory import trajectory
    p = ScmParams()
    y = 0.6 if start is None else _vec("start", start, 1, "apex height y [m] (scm)")[0]
    th2 = math.radians(24.0) if control is None else _vec("control", control, 1, "crank target θ2 [rad] (scm)")[0]
    m = ScmExactMap(p)
    parts, t_off, stopped, done = [], 0.0, None, 0
    for j in range(jumps):
        st = m.step(y, th2)
        if not st.ok:
            if j == 0:
                raise ParameterError(f"start = {y!r} m, control = {th2!r} rad: the first stride fails "
                                     f"({st.status.name}: {st.status.message})")
            stopped = st.status
            break
        tr = trajectory(m, y, th2, n=200)
        i = _frame_rows(tr.t.size, per_jump)
        parts.append(dict(t=tr.t[i] + t_off, y=tr.y[i], theta=tr.theta[i], phase=tr.phase[i]))
        t_off += tr.t[-1]
        y = float(st.apex)
        done += 1
    d = _concat(parts)
    return Scene("scm", d.pop("t"), d, dict(l0=p.l0, l1=p.l1, l2=p.l2, theta2=th2,
                                            title=f"SLIP-SCM, θ2 = {math.degrees(th2):.0f}° (stance slowed)"),
                 done, stopped)


def _aslip_runs(plant: Any, planner: Any, start: tuple, control: Any, jumps: int,
                terrain: Any = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, StepStatus | None]:
    """(apexes, controls, grounds, stopped) of up to ``jumps`` jumps: planned (``control`` None) or fixed."""
    from .control import ApexController, run_jumps
    if control is None:
        target = (start[1], start[2])
        kw = dict(terrain=terrain, estimate=terrain, stance_update=True) if terrain is not None else {}
        log = run_jumps(plant, ApexController(planner), start, target, jumps, **kw)
        n = len(log.cost)
        grounds = log.ground[:n] if terrain is not None else np.zeros(n)
        return log.apex[:n], log.controls[:n], grounds, (None if n == jumps else log.status[-1])
    apex = np.array(start, dtype=float)
    A: list[np.ndarray] = []
    U: list[np.ndarray] = []
    stopped: StepStatus | None = None
    for _ in range(jumps):
        s = plant.step(apex, control)
        if not s.ok:
            stopped = s.status
            break
        A.append(apex)
        U.append(np.array(control, dtype=float))
        apex = np.array(s.apex, dtype=float)
    return np.array(A).reshape(-1, len(start)), np.array(U).reshape(-1, 3), np.zeros(len(A)), stopped


def _first_fail(start: Any, control: Any, stopped: StepStatus | None) -> ParameterError:
    what = f"control = {tuple(control)!r}" if control is not None else "the planned control"
    st = stopped if stopped is not None else StepStatus.NOT_COMPUTED
    return ParameterError(f"start = {tuple(start)!r}, {what}: the first jump fails ({st.name}: {st.message})")


def _aslip_scene(model: str, start: Any, control: Any, jumps: int, per_jump: int, seed: int) -> Scene:
    from .aslip import AslipApproxMap, AslipExactMap, AslipParams
    from .aslip.trajectory import trajectory
    p = AslipParams()
    dflt = (0.0, 1.4, 2.0) if model == "aslip" else (0.0, 1.4, 1.5)
    s0 = dflt if start is None else _vec("start", start, 3, "apex (x [m], y [m], ẋ [m/s])")
    u0 = None if control is None else _vec("control", control, 3, "(θ_TD [rad], ℓ_c1 [m], ℓ_c2 [m])")
    terr = None
    if model == "terrain":
        from .terrain import rough
        terr = rough(2.5 * jumps + 3.0, seed=seed, width=(0.8, 2.0), heights=(-0.15, 0.2), start=1.0)
    plant = AslipExactMap(p, saturation=True)
    A, U, H, stopped = _aslip_runs(plant, AslipApproxMap(p, method="improved"), s0, u0, jumps, terr)
    if len(A) == 0:
        raise _first_fail(s0, u0, stopped)
    parts, t_off = [], 0.0
    for a, u, h in zip(A, U, H):
        tr = trajectory(plant, (a[0], a[1] - h, a[2]), tuple(u), n=120)
        i = _frame_rows(tr.t.size, per_jump)
        foot = np.where(tr.phase[i] == 1, tr.step.foot_x, np.nan)
        parts.append(dict(t=tr.t[i] + t_off, x=tr.x[i], y=tr.y[i] + h, ell=tr.ell[i], theta=tr.theta[i],
                          l_act=tr.l_act[i], force=tr.spring_force[i], phase=tr.phase[i], ground=np.full(i.size, h),
                          foot=foot))
        t_off += tr.t[-1]
    d = _concat(parts)
    cap = ("active SLIP on rough terrain" if model == "terrain" else
           "active SLIP, " + ("apex controller" if u0 is None else "fixed control"))
    return Scene(model, d.pop("t"), d, dict(ell0=p.ell0, k=p.k, terrain=terr, title=cap + " (stance slowed)"),
                 len(A), stopped)


def _hopper_scene(start: Any, control: Any, jumps: int, per_jump: int) -> Scene:
    from .hopper import HopperApproxMap, HopperExactMap, HopperParams
    from .hopper.params import HopperApex
    from .hopper.trajectory import trajectory
    p = HopperParams()
    c = (0.0, 1.3, 1.5) if start is None else _vec("start", start, 3, "COM apex (x [m], y [m], ẋ [m/s])")
    s0 = np.array(HopperApex.from_com(c[0], c[1], c[2], p.ell0))
    u0 = None if control is None else _vec("control", control, 3, "(θ_TD [rad], ℓ_c1 [m], ℓ_c2 [m])")
    plant = HopperExactMap(p)
    A, U, _, stopped = _aslip_runs(plant, HopperApproxMap(p, impact="exact"), tuple(s0), u0, jumps)
    if len(A) == 0:
        raise _first_fail(c, u0, stopped)
    parts, t_off = [], 0.0
    for a, u in zip(A, U):
        tr = trajectory(plant, a, tuple(u), n=400)
        i = _frame_rows(tr.t.size, per_jump)
        stance = tr.mode[i] == 1
        parts.append(dict(t=tr.t[i] + t_off, xb=tr.xb[i], yb=tr.yb[i], phi=tr.phi[i], theta=tr.theta[i],
                          ell=tr.ell[i], ell_act=tr.ell_act[i], force=tr.F_s[i], phase=stance.astype(int),
                          foot=np.where(stance, tr.step.foot_x, np.nan)))
        t_off += tr.t[-1]
    d = _concat(parts)
    cap = "planar hopper, " + ("apex controller" if u0 is None else "fixed control")
    return Scene("hopper", d.pop("t"), d, dict(ell0=p.ell0, ell_l=p.ell_l, ellk0=p.ellk0, title=cap), len(A), stopped)


def scene(model: str, start: Any = None, control: Any = None, jumps: int | None = None, frames_per_jump: int = 36,
          seed: int = 0) -> Scene:
    """The frames of an animation, without drawing them (see :func:`animate` for the arguments).

    Parameters
    ----------
    model : str
        One of :data:`MODELS`.
    start, control : sequence of float, optional
        Start apex and control (per model, see the module table); None: the defaults.
    jumps : int, optional
        Jumps (strides) to run, 1-50 (default 1 for ``scm``, 3 otherwise).
    frames_per_jump : int, optional
        Frames drawn per jump, 4-400.
    seed : int, optional
        Seed of the rough terrain (``terrain`` only).
    """
    if not isinstance(model, str) or model not in MODELS:
        raise ParameterError(f"model = {model!r} is not an animated model; choose one of {', '.join(MODELS)}")
    jumps = (1 if model == "scm" else 3) if jumps is None else check_int("jumps", jumps, 1, 50, "animate")
    per = check_int("frames_per_jump", frames_per_jump, 4, 400, "animate")
    seed = check_int("seed", seed, 0, 2 ** 32 - 1, "animate (terrain)")
    if model == "scm":
        return _scm_scene(start, control, jumps, per)
    if model == "hopper":
        return _hopper_scene(start, control, jumps, per)
    if model == "terrain" and control is not None:
        raise ParameterError("control: the terrain animation plans every jump on the terrain (apex controller); "
                             "use model 'aslip' for a fixed control")
    return _aslip_scene(model, start, control, jumps, per, seed)


def _check_out(out: Path | str) -> Path:
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ParameterError(f"out = {str(out)!r}: the file must end in {' or '.join(_SUFFIXES)} (GIF or MP4)")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ParameterError(f"out = {str(out)!r}: writing MP4 needs ffmpeg on PATH; write a .gif instead")
    return path


def animate(model: str, out: Path | str, start: Any = None, control: Any = None, jumps: int | None = None,
            fps: int = 12, dpi: int = 60, frames_per_jump: int = 36, seed: int = 0) -> AnimationResult:
    """Animate a run of ``model`` into ``out`` (``.gif`` through Pillow, ``.mp4`` through ffmpeg).

    Parameters
    ----------
    model : str
        ``"scm"``, ``"aslip"``, ``"hopper"`` or ``"terrain"`` (:data:`MODELS`).
    out : path
        The file to write; its extension picks the format.
    start : sequence of float, optional
        ``scm``: apex height y [m]; ``aslip`` / ``terrain``: apex (x, y, ẋ); ``hopper``: COM apex (x, y, ẋ).
    control : sequence of float, optional
        ``scm``: θ2 [rad]; ``aslip`` / ``hopper``: (θ_TD [rad], ℓ_c1 [m], ℓ_c2 [m]) for every jump
        (None: planned by the apex controller).  ``terrain`` always plans.
    jumps : int, optional
        Jumps (strides) to run, 1-50 (default 1 for ``scm``, 3 otherwise).
    fps : int, optional
        Frames per second of the file, 1-50.
    dpi : int, optional
        Resolution of the 4 x 3 inch frames, 20-300 (60: 240 x 180 px).
    frames_per_jump : int, optional
        Frames per jump, 4-400.
    seed : int, optional
        Seed of the rough terrain (``terrain`` only).

    Returns
    -------
    AnimationResult
        The path, the frame count, the jumps shown and why the run stopped early.

    Raises
    ------
    ParameterError
        A model, option or file name out of range (named in the message), or a first jump that fails.
    """
    path = _check_out(out)
    fps = check_int("fps", fps, 1, 50, "animate")
    dpi = check_int("dpi", dpi, 20, 300, "animate")
    sc = scene(model, start, control, jumps, frames_per_jump, seed)
    from .plotting.animation import write_animation
    write_animation(sc, path, fps=fps, dpi=dpi)
    return AnimationResult(path, sc.n, sc.jumps, sc.stopped)


def report_animations(model_name: str) -> list[tuple[str, str, Callable[[Path, bool], Path]]]:
    """The animations ``slipkit reproduce`` embeds for a model package: (name, caption, make(path, quick) -> path).

    Parameters
    ----------
    model_name : str
        A model package name (``scm``, ``aslip``, ``hopper``); the active SLIP also gets ``terrain``.
    """
    def maker(name: str, jumps: int, quick_jumps: int) -> Callable[[Path, bool], Path]:
        def make(path: Path, quick: bool) -> Path:
            path.parent.mkdir(parents=True, exist_ok=True)
            per = 16 if quick else 30
            return animate(name, path, jumps=quick_jumps if quick else jumps, fps=10, dpi=50 if quick else 60,
                           frames_per_jump=per).path
        return make
    slow = "descent, stance and ascent get the same number of frames (the short stance plays slowed)"
    table = {"scm": [("scm", f"SLIP-SCM strides from a 0.6 m apex, θ2 = 24°: body, crank arm (orange), rod, spring "
                             f"(red when compressed); {slow}", 2, 1)],
             "aslip": [("aslip", "active-SLIP jumps (exact map with saturation), each planned by the apex controller "
                                 f"on the improved map: body, series actuator (grey), spring (red under load), "
                                 f"footholds (x); {slow}", 4, 2),
                       ("terrain", "active-SLIP jumps over seeded rough terrain, planned on the terrain with the "
                                   f"in-stance ℓ_c2 update; {slow}", 5, 3)],
             "hopper": [("hopper", "the planar hopper (simulator) with leg mass (green) and body attitude, each jump "
                                   "planned by the apex controller on the approximate map; frames uniform in time",
                         3, 2)]}
    return [(n, cap, maker(n, j, qj)) for n, cap, j, qj in table.get(model_name, [])]
