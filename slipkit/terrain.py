"""Terrain profiles and terrain estimates (model-independent; Piovan & Byl 2016 Sec. V-C, VI).

Every profile is piecewise constant: :class:`Piecewise` ``(edges, heights)`` with
``len(heights) == len(edges) + 1`` — ``heights[0]`` left of ``edges[0]``,
``heights[i]`` on ``[edges[i-1], edges[i])``, ``heights[-1]`` from ``edges[-1]`` on.
:func:`flat`, :func:`step` and :func:`rough` build the common cases.  Heights in m,
positions x in m, ground below the hip.

Landing.  A hopper falling from an apex (x_a, y_a, ẋ_a) with the leg held at θ_TD
has its foot at x_f(t) = x_a + ẋ_a t - ℓ0 cos θ_TD, y_f(t) = y_a - g t²/2 - ℓ0 sin θ_TD.
It touches down at the *first* t where y_f(t) = h(x_f(t)) — not at the height under
the apex (docs/paper-notes.md, "Terrain and footholds").  :meth:`Piecewise.landing` solves
that exactly for a piecewise-constant profile: it walks the segments the foot passes
in x and returns the first whose height the foot reaches while over it.  If the foot
is already below a segment's height when it reaches that segment's left edge, it hits
the riser of a step up: the point foot touches down on the riser's face, at its height
there (``tripped``); the stance is then the flat-ground stance at that contact height (a
point foot pinned anywhere on the surface gives the same stance), with that height as
the jump's ground.  That is a modelling choice (the paper does not say).

Estimates.  A controller plans on an estimate of the terrain, the plant lands on the
true one.  :meth:`Piecewise.perturbed` returns a seeded faulty estimate (each
segment's height off by U(-e, e)) that knows its error ``e`` (``Piecewise.error``);
``None`` as an estimate means "no terrain knowledge": the ground stays at the last
touchdown height (see :func:`slipkit.control.run_jumps`).

Error bands.  A :class:`Band` is the set of landing heights around the expected ground a
plan must survive (planning against the estimate's error, :func:`band_for`): ±e for an
estimate with error e, and ±``UNKNOWN_BAND`` ℓ0 (half a leg length) with no estimate —
the size of the largest unexpected steps the active-SLIP paper recovers from
(Piovan & Byl 2016, Fig. 18: ±0.5 m with ℓ0 = 1 m).  A height above the foot at the apex
(y - h < ℓ0 sin θ_TD) is no landing for that θ_TD and is not checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, overload

import numpy as np

from .errors import ParameterError

__all__ = [
    "Piecewise",
    "Landing",
    "Band",
    "band_for",
    "UNKNOWN_BAND",
    "flat",
    "step",
    "rough",
    "GroundedMap",
    "check_terrain",
]

#: half-width of the error band [in leg lengths ℓ0] assumed on terrain with no estimate (see the module)
UNKNOWN_BAND = 0.5
#: landing heights a band is sampled at (both ends included)
BAND_POINTS = 5


#: most blocks :func:`rough` draws (its loop is per block; 10^6 take about a second)
MAX_BLOCKS = 10**6


def _seed(name: str, seed: Any) -> int:
    """``seed`` as numpy's seed: an int in [0, 2^63) (bools and floats refused)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2**63:
        raise ParameterError(f"{name} = {seed!r} must be an int in [0, 2^63)")
    return int(seed)


def _finite(name: str, value: Any, positive: bool = False) -> float:
    """``value`` as a finite float (> 0 with ``positive``), else a ParameterError naming it."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} must be a real number") from None
    if not math.isfinite(v) or (positive and not v > 0.0):
        raise ParameterError(f"{name} = {value!r} must be finite{' and > 0' if positive else ''}")
    return v


@dataclass(frozen=True)
class Landing:
    """Where a fall meets the terrain: ground height ``h`` [m], foot position ``x_foot`` [m],
    fall time ``t_fall`` [s]; ``tripped``: the foot met a step's riser (``x_foot`` is the riser's x),
    ``clear``: the apex was not above the touchdown height
    anywhere (the leg cannot be placed; ``h`` is the height under the foot at the apex).
    With ``tripped``, ``h`` is the contact height on the riser (between the two step heights)."""

    h: float
    x_foot: float
    t_fall: float
    tripped: bool = False
    clear: bool = True


def _floats(name: str, value: Any) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a sequence of real numbers (m)") from None
    if np.asarray(value).dtype.kind == "b":
        raise ParameterError(f"{name} = {value!r} holds bools, not heights/positions in m")
    if not np.all(np.isfinite(arr)):
        i = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ParameterError(f"{name}[{i}] = {arr[i]} is not finite (m)")
    return arr


class Piecewise:
    """Piecewise-constant terrain ``h(x)``: ``heights[i]`` between ``edges[i-1]`` and ``edges[i]``.

    Parameters
    ----------
    edges : array_like
        Strictly increasing step positions [m] (may be empty: flat ground).
    heights : array_like
        ``len(edges) + 1`` heights [m].
    error : float, optional
        The largest error [m] of these heights, when the profile is an estimate (default 0:
        exact); :func:`band_for` plans against it.

    Examples
    --------
    >>> t = Piecewise([1.0, 2.0], [0.0, 0.2, -0.1])
    >>> float(t.height(0.5)), float(t.height(1.0)), float(t.height(5.0))
    (0.0, 0.2, -0.1)
    """

    def __init__(self, edges: Any, heights: Any, error: float = 0.0) -> None:
        ok_type = isinstance(error, (int, float, np.integer, np.floating)) and not isinstance(error, (bool, np.bool_))
        err = float(error) if ok_type else math.nan
        if not (math.isfinite(err) and err >= 0.0):
            raise ParameterError(f"error = {error!r} must be a finite height error >= 0 (m)")
        e = _floats("edges", edges)
        h = _floats("heights", heights)
        if h.size != e.size + 1:
            raise ParameterError(f"heights has {h.size} entries; it needs len(edges) + 1 = {e.size + 1}")
        if e.size > 1 and not np.all(np.diff(e) > 0.0):
            i = int(np.flatnonzero(~(np.diff(e) > 0.0))[0])
            raise ParameterError(
                f"edges must increase strictly: edges[{i}] = {e[i]:g} >= edges[{i + 1}] = {e[i + 1]:g}"
            )
        self.edges = e
        self.heights = h
        self.error = err
        self.edges.flags.writeable = False
        self.heights.flags.writeable = False

    def __repr__(self) -> str:
        tail = f", error={self.error!r}" if self.error else ""
        return f"Piecewise(edges={self.edges.tolist()!r}, heights={self.heights.tolist()!r}{tail})"

    def height(self, x: Any) -> Any:
        """h(x) [m]; a float for a scalar x, an array otherwise (a step's height holds from its edge on)."""
        i = np.searchsorted(self.edges, x, side="right")
        out = self.heights[i]
        return float(out) if np.ndim(out) == 0 else out

    def shifted(self, dh: float) -> "Piecewise":
        """The same profile raised by ``dh`` [m] (with the same error)."""
        return Piecewise(self.edges, self.heights + float(dh), self.error)

    def perturbed(self, error: float, seed: int = 0) -> "Piecewise":
        """A faulty estimate: every segment's height off by U(-error, error) [m] (seeded).

        The estimate knows its error: its ``error`` is this profile's plus ``error``.
        """
        if not (isinstance(error, (int, float)) and math.isfinite(error) and error >= 0.0):
            raise ParameterError(f"error = {error!r} must be a finite height error >= 0 (m)")
        rng = np.random.default_rng(_seed("seed", seed))
        return Piecewise(
            self.edges, self.heights + rng.uniform(-error, error, self.heights.size), self.error + float(error)
        )

    def landing(self, x_a: float, y_a: float, dx_a: float, theta_td: float, ell0: float, g: float) -> Landing:
        """The first touchdown of a fall from the apex (x_a, y_a, ẋ_a) with the leg at θ_TD (see the module).

        Parameters
        ----------
        x_a, y_a, dx_a : float
            Apex (world coordinates) [m, m, m/s]; ẋ_a >= 0.
        theta_td : float
            Touchdown angle [rad] from +x.
        ell0, g : float
            Leg rest length [m] and gravity [m/s²].
        """
        if not (math.isfinite(x_a) and math.isfinite(y_a) and math.isfinite(dx_a) and dx_a >= 0.0):
            raise ParameterError(f"apex = ({x_a}, {y_a}, {dx_a}) must be finite with xdot >= 0 (landing)")
        theta_td = _finite("theta_td", theta_td)
        ell0 = _finite("ell0", ell0, positive=True)
        g = _finite("g", g, positive=True)
        c, s = ell0 * math.cos(theta_td), ell0 * math.sin(theta_td)
        y0 = y_a - s  # foot height at the apex
        xf0 = x_a - c  # foot x at the apex
        i = i0 = int(np.searchsorted(self.edges, xf0, side="right"))
        n = self.edges.size
        t_in = 0.0
        while True:
            h = float(self.heights[i])
            if y0 - 0.5 * g * t_in * t_in <= h:
                # below this segment's height when the foot enters it
                if i == i0:
                    return Landing(h, xf0, 0.0, False, False)
                # the foot meets the riser: contact on the vertical face, at the foot's height there
                return Landing(float(y0 - 0.5 * g * t_in * t_in), float(xf0 + dx_a * t_in), float(t_in), True, True)
            t = math.sqrt(2.0 * (y0 - h) / g)
            t_out = math.inf if (i >= n or dx_a == 0.0) else (self.edges[i] - xf0) / dx_a
            if t <= t_out:
                return Landing(h, xf0 + dx_a * t, t, False, True)
            t_in = t_out
            i += 1

    def ground_for(self, x_a: float, y_a: float, dx_a: float, theta_td: float, ell0: float, g: float) -> float:
        """Height [m] of the ground the fall lands on (:meth:`landing`'s ``h``)."""
        return self.landing(x_a, y_a, dx_a, theta_td, ell0, g).h


@dataclass(frozen=True)
class Band:
    """Landing heights around the expected ground that a plan must survive [m]: from ``-below`` to ``+above``.

    Parameters
    ----------
    below, above : float
        How much lower / higher than expected the landing may be [m], >= 0.
    n : int, optional
        Heights sampled across the band, both ends included (default 5).

    Examples
    --------
    >>> Band(0.5, 0.5).offsets().tolist()
    [-0.5, -0.25, 0.25, 0.5]
    """

    below: float
    above: float
    n: int = BAND_POINTS

    def __post_init__(self) -> None:
        for name in ("below", "above"):
            v = getattr(self, name)
            real = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
            if not (real and math.isfinite(v) and v >= 0.0):
                raise ParameterError(f"{name} = {v!r} must be a finite height >= 0 (m)")
        if not (isinstance(self.n, (int, np.integer)) and not isinstance(self.n, bool) and 2 <= self.n <= 101):
            raise ParameterError(f"n = {self.n!r} must be an integer in [2, 101] (band sample heights)")

    @property
    def empty(self) -> bool:
        """True for the zero band (nothing to check beyond the expected ground)."""
        return self.below == 0.0 and self.above == 0.0

    def offsets(self) -> np.ndarray:
        """The sampled height offsets [m], the expected ground (0) left out."""
        if self.empty:
            return np.zeros(0)
        o = np.linspace(-float(self.below), float(self.above), int(self.n))
        return o[np.abs(o) > 1e-12 * (self.below + self.above)]


def band_for(estimate: Piecewise | None, ell0: float) -> Band:
    """The error band to plan against: ±``estimate.error``, or ±``UNKNOWN_BAND`` ℓ0 with no estimate.

    Parameters
    ----------
    estimate : Piecewise or None
        The terrain estimate the controller plans on (None: no terrain knowledge).
    ell0 : float
        Leg rest length [m].
    """
    if estimate is None:
        e = UNKNOWN_BAND * _finite("ell0", ell0, positive=True)
    else:
        e = float(check_terrain("estimate", estimate, False).error)
    return Band(e, e)


@overload
def check_terrain(name: str, terrain: Any, allow_none: Literal[False]) -> Piecewise: ...


@overload
def check_terrain(name: str, terrain: Any, allow_none: bool = True) -> Piecewise | None: ...


def check_terrain(name: str, terrain: Any, allow_none: bool = True) -> Piecewise | None:
    """``terrain`` if it is a :class:`Piecewise` (or None when allowed).

    Anything else raises :class:`ParameterError` naming ``name``.
    """
    if terrain is None and allow_none:
        return None
    if not isinstance(terrain, Piecewise):
        raise ParameterError(
            f"{name} = {terrain!r} is not a terrain (slipkit.terrain.Piecewise, flat, step or rough)"
            + (" or None" if allow_none else "")
        )
    return terrain


def flat(h: float = 0.0) -> Piecewise:
    """Flat ground at height ``h`` [m]."""
    return Piecewise([], [h])


def step(x: float, dh: float, h0: float = 0.0) -> Piecewise:
    """Ground ``h0`` left of ``x`` [m] and ``h0 + dh`` from ``x`` on (a step up for dh > 0, a drop for dh < 0)."""
    return Piecewise([x], [h0, h0 + dh])


def rough(
    length: float,
    seed: int = 0,
    width: tuple[float, float] = (0.3, 1.0),
    heights: tuple[float, float] = (0.0, 0.26),
    start: float = 0.5,
    max_jump: float | None = None,
) -> Piecewise:
    """Seeded random rough terrain: blocks of width U(width) [m], heights U(heights) [m], flat (0) before ``start``.

    ``max_jump`` [m], when given, limits the height change between neighbouring blocks
    (a block is redrawn until it fits).  The paper's Fig. 20 terrain has landing heights up
    to about 0.26 m and height changes up to about 0.46 m; its generator is not given.

    Parameters
    ----------
    length : float
        Terrain length [m] past ``start`` (the last block extends to infinity).
    seed : int
        Random seed.
    width, heights : tuple of float
        Ranges of the block widths [m] and heights [m].
    start : float
        Where the first block begins [m].
    max_jump : float, optional
        Largest height change between neighbours [m].
    """
    if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
        raise ParameterError(f"length = {length!r} must be a positive length (m)")
    w0, w1 = (float(v) for v in width)
    if not (0.0 < w0 <= w1 and math.isfinite(w1)):
        raise ParameterError(f"width = {width!r} must satisfy 0 < lo <= hi < inf (m)")
    start = _finite("start", start)
    if length / (0.5 * (w0 + w1)) > MAX_BLOCKS:
        raise ParameterError(
            f"length = {length!r} with width = {width!r} needs about {length / (0.5 * (w0 + w1)):.3g} blocks; "
            f"at most {MAX_BLOCKS} (a shorter length or wider blocks)"
        )
    h0, h1 = (float(v) for v in heights)
    if not (math.isfinite(h0) and math.isfinite(h1) and h0 <= h1):
        raise ParameterError(f"heights = {heights!r} must satisfy lo <= hi (m)")
    if max_jump is not None and not (max_jump > 0):
        raise ParameterError(f"max_jump = {max_jump!r} must be > 0 (m) or None")
    rng = np.random.default_rng(_seed("seed", seed))
    edges, hs = [float(start)], [0.0]
    prev = 0.0
    while edges[-1] < start + length:
        h = rng.uniform(h0, h1)
        if max_jump is not None:
            for _ in range(100):
                if abs(h - prev) <= max_jump:
                    break
                h = rng.uniform(h0, h1)
            else:
                h = prev + math.copysign(max_jump, h - prev)
        hs.append(h)
        prev = h
        edges.append(edges[-1] + rng.uniform(w0, w1))
    return Piecewise(edges[:-1], hs)  # the last block extends to infinity


class GroundedMap:
    """A map that always steps on the fixed ground ``h`` (world-coordinate apexes), for conformance checks.

    ``step(apex, control)`` is ``map_.step(apex, control, ground=h)``; ``sample_inputs`` are the
    map's, raised by ``h``.  Everything else is forwarded.

    Parameters
    ----------
    map_ : ReturnMap
        A map whose ``step``/``step_batch`` take ``ground=``.
    h : float
        Ground height [m].
    """

    def __init__(self, map_: Any, h: float) -> None:
        self._map = map_
        self.h = float(h)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._map, name)

    def step(self, apex: Any, control: Any, **kw: Any) -> Any:
        return self._map.step(apex, control, ground=self.h, **kw)

    def step_batch(self, apex: Any, control: Any, **kw: Any) -> Any:
        return self._map.step_batch(apex, control, ground=self.h, **kw)

    def sample_inputs(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        S, U = self._map.sample_inputs(n, rng)
        S = np.array(S, dtype=float)
        S[:, 1] += self.h
        return S, U
