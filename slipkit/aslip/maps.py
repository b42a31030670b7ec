"""Active-SLIP return maps: the exact map, the approximate maps, and their result types.

The result types are generated from the one output declaration
:data:`slipkit.aslip._outputs.OUTPUTS` (fields, units, and for which statuses each
field is defined).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ParameterError, ParameterTypeError
from ..maps import KernelMap, ResidualProblem
from ..outputs import Step, StepBatch
from ..params import check_flag, check_int, check_value
from ..status import StepStatus
from . import _approx as approx_
from . import _foothold as foothold_
from . import _kernels as kernels
from . import _planning as planning
from ._outputs import ACT_NONE, ACT_PFL, ACT_PFL_ONLY, OUTPUTS, SAT_LIMITS, SAT_NOISY, SAT_NONE
from .inputs import EXACT_INPUTS, INPUTS
from .params import PARAM, AslipParams, SensorNoise

__all__ = ["AslipExactMap", "AslipApproxMap", "YuLiCaiMap", "AslipStep", "AslipStepBatch", "SensorNoise", "ACTUATIONS"]

ACTUATIONS = {"none": ACT_NONE, "pfl": ACT_PFL, "pfl_only": ACT_PFL_ONLY}
RTOL = 1e-10
ATOL = 1e-12
#: batches smaller than this run the serial kernel (see KernelMap.serial_below): the exact map's
#: jumps cost ~100 µs, the approximations' ~10 µs
SERIAL_BELOW = 64
SERIAL_BELOW_APPROX = 256
_NO_WORK = frozenset({"track_work"})


@OUTPUTS.step_type
class AslipStep(Step):
    """One active-SLIP jump.  ``t_touchdown`` is from the apex; the other times from touchdown."""


@OUTPUTS.batch_type
class AslipStepBatch(StepBatch):
    """A batch of active-SLIP jumps."""

    __slots__ = ()


AslipStep.__module__ = AslipStepBatch.__module__ = __name__


_OK = int(StepStatus.OK)
_LIFTOFF_DOWN = int(StepStatus.LIFTOFF_VELOCITY_NONPOSITIVE)


def _lower(S: np.ndarray, h: Any) -> np.ndarray:
    """Apex rows relative to the ground (y - h), a copy."""
    S = S.copy()
    S[:, 1] -= h
    return S


def _lift(out: np.ndarray, h: Any) -> None:
    """Back to world coordinates: add the ground ``h`` to every height output where it is defined.

    The heights are the next apex's y (status OK) and the take-off y (OK or
    LIFTOFF_VELOCITY_NONPOSITIVE); all other outputs are invariant under a vertical shift.
    """
    st = out["status"]
    hh = np.broadcast_to(np.asarray(h, dtype=float), st.shape)
    ok = st == int(StepStatus.OK)
    to = ok | (st == int(StepStatus.LIFTOFF_VELOCITY_NONPOSITIVE))
    out["apex"][ok, 1] += hh[ok]
    out["takeoff"][to, 1] += hh[to]


class AslipMapBase(KernelMap):
    """The active-SLIP maps' kernel calls on the shared plumbing (inputs: :data:`slipkit.aslip.inputs.INPUTS`).

    A jump on the ground height ``ground`` is the flat-ground jump from y - ground with
    ``ground`` added back to every height output (apex y, take-off y).  Subclasses implement
    ``_kernel_one(s, u, X, rec)`` and ``_kernel_rows(S, U, X, out, serial)`` on ground-relative
    rows (``X``: the declared extras after ``ground``).
    """

    outputs = OUTPUTS
    inputs = INPUTS
    serial_below = SERIAL_BELOW
    params: AslipParams

    def __init__(self, params: AslipParams | None = None) -> None:
        super().__init__(params)
        self._P = self.params._kernel_args()
        self._blank = OUTPUTS.new(1)

    def _one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        h = X[0]
        if h == 0.0:
            self._kernel_one(s, u, X, rec)
            return
        self._kernel_one([s[0], s[1] - h, s[2]], u, X, rec)
        st = int(rec["status"][0])  # back to world coordinates (as _lift, for the one record)
        if st == _OK:
            rec["apex"][0, 1] += h
        if st == _OK or st == _LIFTOFF_DOWN:
            rec["takeoff"][0, 1] += h

    def _rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        h = X[0]
        flat = (type(h) is float and h == 0.0) or not np.any(h != 0.0)
        self._kernel_rows(S if flat else _lower(S, h), U, X, out, serial)
        if not flat:
            _lift(out, h)

    def _kernel_one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        raise NotImplementedError

    def _kernel_rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        raise NotImplementedError

    def step(self, apex: Any, control: Any, *, ground: Any = 0.0) -> AslipStep:  # type: ignore[override]
        """One jump from ``apex`` = (x, y, ẋ) under ``control`` = (θ_TD, ℓ_c1, ℓ_c2).

        Parameters
        ----------
        apex : tuple of float
            (x [m], y [m], ẋ [m/s]) at the apex, world coordinates.
        control : tuple of float
            (θ_TD [rad] in (0, π), ℓ_c1 [m], ℓ_c2 [m]) with ``|ℓ_c| <= lc_max``.
        ground : float, optional
            Height [m] of the ground the jump touches down on and takes off from
            (default 0).  The jump is the flat-ground jump from y - ground, with
            ``ground`` added to every height output (apex y, take-off y).
        """
        if type(ground) is float and ground == 0.0:  # the common flat-ground call: no keyword to parse
            return KernelMap.step(self, apex, control)  # type: ignore[return-value]
        return KernelMap.step(self, apex, control, ground=ground)  # type: ignore[return-value]

    def step_batch(self, apex: Any, control: Any, *, ground: Any = 0.0) -> AslipStepBatch:  # type: ignore[override]
        """Jumps for ``apex`` (N, 3) and ``control`` (N, 3) (a single row of either broadcasts).

        Parameters
        ----------
        apex : array_like
            (N, 3) apex states (world coordinates).
        control : array_like
            (N, 3) or (3,) controls.
        ground : float or array_like, optional
            Ground height [m] for every row, or one per row (N,); default 0.
        """
        if type(ground) is float and ground == 0.0:
            return KernelMap.step_batch(self, apex, control)  # type: ignore[return-value]
        return KernelMap.step_batch(self, apex, control, ground=ground)  # type: ignore[return-value]


class AslipExactMap(AslipMapBase):
    """AslipExactMap — exact apex-to-apex map of the active SLIP [Piovan & Byl 2016].

    State and control::

        State   | symbol       | meaning                         | unit
        apex    | (x, y, ẋ)    | forward position, height, speed | m, m, m/s
        Control | θ_TD         | touchdown angle from +x (CCW)   | rad, (0, π); > π/2: foot ahead
                | ℓ_c1, ℓ_c2   | actuator targets before / after the bottom | m, |ℓ_c| <= lc_max

    Guards (touchdown clock): y - ℓ0 sin θ_TD (↓, explicit), ℓ̇ (↑, bottom, switches ℓ_c target),
    δ = ℓ - ℓ0 - ℓ_act (↑, take-off), ẋ (↓, reversal), δ - (ℓ_k,min - ℓ_k0) (↓, bottom-out), y (↓, body on the ground).

    Statuses: OK, APEX_BELOW_TOUCHDOWN, SPRING_TENSION_AT_TOUCHDOWN (ℓ_nl,TD < 0),
    LEG_FORCE_NONPOSITIVE (passive, ℓ̇_TD >= 0), NEGATIVE_FORWARD_SPEED, SPRING_BOTTOM_OUT,
    NO_LIFTOFF (no take-off within 4 natural periods, or the body reaches the ground),
    LIFTOFF_VELOCITY_NONPOSITIVE, MAX_STEPS / SOLVER_FAILED / NONFINITE (numerical).

    Actuation: ``"pfl"`` ℓ_act = ℓ_nl + ℓ_c (eq. 4 and the two-element ℓ_c schedule);
    ``"pfl_only"`` ℓ_c ≡ 0; ``"none"`` passive SLIP.  With PFL and no saturation the
    leg length is the closed form (5)/(6) per segment and only (θ, θ̇) is integrated
    (compiled DOP853, ``rtol``/``atol``).  ``saturation=True`` limits the actuator:
    ℓ̇_act = clip(ṙ + G (r - ℓ_act), ±vact_max), r = clip(ℓ_nl + ℓ_c, ±lact_max)
    (ṙ = 0 while clipped), G = 40 ω, and ℓ_act held at ±lact_max; the clips are
    regimes switched at located events, ℓ_act is a closed form within each regime,
    and (ℓ, ℓ̇, θ, θ̇) with the work quadratures is integrated.  The stance runs on the
    shared hybrid driver (:mod:`slipkit.aslip._systems`).  Decisions: docs/decisions.md.

    Parameters
    ----------
    params : AslipParams, optional
        Model parameters (Table I).
    actuation : str, optional
        "pfl" (default), "pfl_only" or "none".
    saturation : bool, optional
        Apply Table I's actuator position and rate limits.
    rtol, atol : float, optional
        Integration tolerances.
    fast : bool, optional
        Use the closed-form leg length under PFL (default); False integrates eq. (3).
    sensor_noise : SensorNoise, optional
        Run the PFL law from noisy, sampled measurements (Fig. 12); the full state is integrated.
    track_work : bool, optional
        Integrate the actuator work (``work_abs``, ``work_signed``) with a restart at every
        kink of ``|P_act|`` (default).  False skips that guard (about 15 % faster) and reports
        the work fields as None.

    Examples
    --------
    >>> import math
    >>> s = AslipExactMap().step((0.0, 1.4, 2.0), (math.radians(103), 0.02, -0.01))
    >>> s.status.name, [round(v, 4) for v in s.apex]
    ('OK', [1.4041, 1.4006, 1.5948])
    """

    map_id = "aslip-exact"
    is_exact = True

    def __init__(
        self,
        params: AslipParams | None = None,
        actuation: str = "pfl",
        saturation: bool = False,
        rtol: float = RTOL,
        atol: float = ATOL,
        fast: bool = True,
        sensor_noise: SensorNoise | None = None,
        track_work: bool = True,
    ) -> None:
        super().__init__(params)
        saturation = check_flag("saturation", saturation, "AslipExactMap")
        fast = check_flag("fast", fast, "AslipExactMap")
        track_work = check_flag("track_work", track_work, "AslipExactMap")
        if sensor_noise is not None and not isinstance(sensor_noise, SensorNoise):
            raise ParameterTypeError(f"sensor_noise = {sensor_noise!r} must be a SensorNoise or None")
        if sensor_noise is not None and saturation:
            raise ParameterError("sensor_noise and saturation cannot be combined (choose one actuator model)")
        if not isinstance(actuation, str) or actuation not in ACTUATIONS:
            raise ParameterError(f"actuation = {actuation!r}; allowed {sorted(ACTUATIONS)}")
        if sensor_noise is not None and actuation == "none":
            raise ParameterError("sensor_noise needs a PFL actuation ('pfl' or 'pfl_only')")
        self.sensor_noise = sensor_noise
        self.track_work = track_work
        self.actuation = actuation
        self.saturation = saturation
        self.rtol = check_value("rtol", rtol, 1e-14, 1e-3, "[]", "", "AslipExactMap")
        self.atol = check_value("atol", atol, 1e-300, 1.0, "[]", "", "AslipExactMap")
        self.fast = fast
        self._act = ACTUATIONS[actuation]
        self._sat = SAT_NOISY if sensor_noise is not None else (SAT_LIMITS if saturation else SAT_NONE)
        self._nz = sensor_noise._array() if sensor_noise is not None else np.zeros(4)
        self._seed = sensor_noise.seed if sensor_noise is not None else 0
        self._disabled = frozenset() if track_work else _NO_WORK

    inputs = EXACT_INPUTS

    def _extra_default(self, name: str) -> Any:
        return self._seed if name == "seed" else super()._extra_default(name)

    def _refuse(self, name: str) -> None:
        if name == "seed" and self.sensor_noise is None:
            raise ParameterError("seed is only used with sensor_noise (this map has none)", argument="seed")

    def step(  # type: ignore[override]
        self, apex: Any, control: Any, *, seed: int | None = None, ground: Any = 0.0
    ) -> AslipStep:
        """One jump from ``apex`` = (x, y, ẋ) under ``control`` = (θ_TD, ℓ_c1, ℓ_c2).

        Parameters
        ----------
        apex : tuple of float
            (x [m], y [m], ẋ [m/s]) at the apex, world coordinates.
        control : tuple of float
            (θ_TD [rad] in (0, π), ℓ_c1 [m], ℓ_c2 [m]) with ``|ℓ_c| <= lc_max``.
        seed : int, optional
            Noise seed of this jump (``sensor_noise`` only; default ``sensor_noise.seed``).
        ground : float, optional
            Height [m] of the ground of touchdown and take-off (default 0): the
            flat-ground jump from y - ground, every height output raised by ``ground``.
        """
        if seed is None and type(ground) is float and ground == 0.0:
            return KernelMap.step(self, apex, control)  # type: ignore[return-value]
        return KernelMap.step(self, apex, control, seed=seed, ground=ground)  # type: ignore[return-value]

    def step_batch(  # type: ignore[override]
        self, apex: Any, control: Any, *, seed: Any = None, ground: Any = 0.0, seeds: Any = None
    ) -> AslipStepBatch:
        """Jumps for ``apex`` (N, 3) and ``control`` (N, 3) (a single row of either broadcasts).

        Parameters
        ----------
        apex : array_like
            (N, 3) apex states (world coordinates).
        control : array_like
            (N, 3) or (3,) controls.
        seed : int or array_like of int, optional
            Noise seed of every row, or one per row (``sensor_noise`` only); default: every row
            uses ``sensor_noise.seed``, as a scalar :meth:`step` does.
        ground : float or array_like, optional
            Ground height [m] for every row, or one per row (N,); default 0.
        seeds : array_like of int, optional
            The same as ``seed`` (the plural spelling of one seed per row).
        """
        if seeds is not None:
            if seed is not None:
                raise ParameterError("give seed or seeds, not both (they are one input)", argument="seed")
            return KernelMap.step_batch(self, apex, control, seeds=seeds, ground=ground)  # type: ignore[return-value]
        return KernelMap.step_batch(self, apex, control, seed=seed, ground=ground)  # type: ignore[return-value]

    def _kernel_one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        kernels.stride_one(
            s[0],
            s[1],
            s[2],
            u[0],
            u[1],
            u[2],
            self._P,
            self._act,
            self._sat,
            self.fast,
            self.track_work,
            self.rtol,
            self.atol,
            self._nz,
            int(X[1]),
            rec,
        )

    def _kernel_rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        sd = X[1]
        seeds = sd if isinstance(sd, np.ndarray) else np.full(S.shape[0], sd, dtype=np.int64)
        fn = kernels.stride_rows if serial else kernels.stride_rows_par
        fn(S, U, seeds, self._P, self._act, self._sat, self.fast, self.track_work, self.rtol, self.atol, self._nz, out)

    def sequence_problem(
        self,
        apex: Any,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
        max_rows: int | None = None,
    ) -> ResidualProblem:
        """Eq. (19) on this map's compiled stride, as a problem for the box LM (see
        :class:`~slipkit.maps.SupportsCompiledSequencePlanning`): the numeric planner of Fig. 17.

        ``max_rows``: the largest batch it will be evaluated on (default 3N + 1, a Jacobian).
        """
        N = int(horizon)
        B = 3 * N + 1 if max_rows is None else int(max_rows)
        jargs = (
            self._P,
            self._act,
            self._sat,
            self.fast,
            self.track_work,
            self.rtol,
            self.atol,
            self._nz,
            int(self._seed),
            np.zeros((0, 1)),
            np.zeros((0, 1)),
            np.zeros(3, dtype=np.int64),
        )
        return _sequence_problem(
            foothold_.exact_rows,
            jargs,
            self._P,
            apex,
            N,
            terrain,
            footholds,
            j_prev,
            skip,
            y_des,
            w_y,
            w_xd,
            OUTPUTS.new(B),
            B,
        )

    def sequence_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eq. (19) residual rows, first failing jumps and last apexes of control sequences U (B, 3N), compiled."""
        N = int(horizon)
        U = np.ascontiguousarray(np.asarray(U, dtype=float).reshape(-1, 3 * N))
        prob = self.sequence_problem(apex, N, terrain, footholds, j_prev, skip, y_des, w_y, w_xd, U.shape[0])
        R, nfail = prob.residuals(U)
        return R, nfail, prob.args[-1]

    def record(
        self, apex: Any, control: Any, seed: int | None = None, max_steps: int = 20000, max_segments: int = 5000
    ) -> tuple[AslipStep, Any]:
        """One jump with its run recorded (dense output and closed-form segments), for trajectories.

        Parameters
        ----------
        apex, control : tuple of float
            As :meth:`step`.
        seed : int, optional
            Noise seed (``sensor_noise`` only).
        max_steps, max_segments : int, optional
            Capacity of the record (doubled and re-run on overflow).
        """
        S, U = self._validate(apex, control)
        s, u = S[0].tolist(), U[0].tolist()
        max_steps = check_int("max_steps", max_steps, 1, 10**8, "record")
        max_segments = check_int("max_segments", max_segments, 1, 10**8, "record")
        if seed is not None and self.sensor_noise is None:
            raise ParameterError("seed is only used with sensor_noise")
        sd = self._seed if seed is None else check_int("seed", seed, 0, 2**32 - 1)
        if self._act == ACT_NONE:
            system, sampler = kernels.systems.PASSIVE, kernels.systems.sample_passive
        elif self.fast and self._sat == SAT_NONE:
            system, sampler = kernels.systems.FAST, kernels.systems.sample_fast
        else:
            system, sampler = kernels.systems.FULL, kernels.systems.sample_full
        while True:
            rec, segs, cnt = system.record_buffers(max_steps, max_segments)
            out = self._blank.copy()
            kernels.stride_record(
                s[0],
                s[1],
                s[2],
                u[0],
                u[1],
                u[2],
                self._P,
                self._act,
                self._sat,
                self.fast,
                self.track_work,
                self.rtol,
                self.atol,
                self._nz,
                sd,
                out,
                rec,
                segs,
                cnt,
            )
            if cnt[2] == 0:
                break
            max_steps *= 2
            max_segments *= 2
        step = OUTPUTS.make_step(AslipStep, out, self._disabled)
        return step, (sampler, rec, segs, cnt)


def _sequence_problem(
    rows: Any,
    jargs: tuple,
    P: Any,
    apex: Any,
    horizon: int,
    terrain: Any,
    footholds: np.ndarray,
    j_prev: int,
    skip: bool,
    y_des: float,
    w_y: float,
    w_xd: float,
    recs: np.ndarray,
    max_rows: int | None = None,
) -> ResidualProblem:
    """Eq. (19) over ``horizon`` jumps as a :class:`ResidualProblem` on the compiled rows of :mod:`._foothold`."""
    N = int(horizon)
    B = 3 * N + 1 if max_rows is None else int(max_rows)
    args = (
        float(apex[0]),
        float(apex[1]),
        float(apex[2]),
        N,
        jargs,
        float(P[PARAM.ell0]),
        float(P[PARAM.g]),
        terrain.edges,
        terrain.heights,
        np.ascontiguousarray(footholds, dtype=float),
        int(j_prev),
        bool(skip),
        float(y_des),
        math.sqrt(w_y),
        math.sqrt(w_xd),
        recs,
        np.empty((B, 4)),
    )
    return ResidualProblem(rows, args, 2 * N + 1, 3 * N, B)


# ------------------------------------------------------------ approximate maps
_METHODS = {"paper": approx_.METHOD_PAPER, "improved": approx_.METHOD_IMPROVED}


#: the robust plans' margin to the spring's bottom-out [m]: 0.005 m removed every jump the improved map called OK
#: and the exact saturated map a bottom-out in 15,731 drops of 0.2-0.7 m from 1.8-2.6 m (12 at 0), doubled
BOTTOM_OUT_MARGIN = 0.01
_NO_BAND = np.zeros(0)
_NO_RECOURSE = np.zeros((0, 3))


def _offsets(band: Any) -> np.ndarray:
    """The band's height offsets [m] as a contiguous float array (empty: no band)."""
    if band is None:
        return _NO_BAND
    return np.ascontiguousarray(np.asarray(band, dtype=float).reshape(-1))


def _recourse(recourse: Any) -> np.ndarray:
    """The touchdown recourse rows (Q, 3) as a contiguous float array (empty: none)."""
    if recourse is None:
        return _NO_RECOURSE
    return np.ascontiguousarray(np.asarray(recourse, dtype=float).reshape(-1, 3))


class _CompiledPlanning:
    """:class:`slipkit.maps.SupportsCompiledPlanning` on the approximate kernel (:mod:`slipkit.aslip._planning`).

    A subclass sets ``_plan_method()`` -> (method, only_nl).  The scratch records grow
    with the largest batch seen and are reused (one map is not thread-safe).
    """

    _P: tuple
    _recs_buf: Any = None
    #: the robust plans' margin to the spring's bottom-out [m] (see :meth:`_p_safe`)
    bottom_out_margin: float = BOTTOM_OUT_MARGIN

    def _plan_method(self) -> tuple[int, bool]:
        raise NotImplementedError

    def _recs(self, B: int) -> np.ndarray:
        if self._recs_buf is None or len(self._recs_buf) < B:
            self._recs_buf = OUTPUTS.new(max(B, 32))
        return self._recs_buf

    def _p_safe(self) -> tuple:
        """The parameters a robust plan (a band, the touchdown re-plan) checks its jumps with.

        The spring's bottom-out length ``ellk_min`` raised by ``bottom_out_margin`` (at most
        halfway to ``ellk0``): a re-plan that minimises the cost runs to the edge of the
        bottom-out region, and the approximate map places that edge a little off the
        exact map's (docs/decisions.md, "Robust terrain planning").
        """
        P = list(self._P)
        lo, k0 = P[PARAM.ellk_min], P[PARAM.ellk0]
        P[PARAM.ellk_min] = min(lo + float(self.bottom_out_margin), 0.5 * (lo + k0))
        return tuple(P)

    def _scales(self) -> tuple[float, float]:
        sc = self.tracked_scales  # type: ignore[attr-defined]
        return float(sc[0]), float(sc[1])

    def apex_problem(
        self,
        apex: Any,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        max_rows: int = 32,
        safe: bool = False,
    ) -> ResidualProblem:
        """Eq. (16) residuals of one jump as a compiled problem (:class:`~slipkit.maps.SupportsCompiledPlanning`).

        ``band``: height offsets [m] from ``ground`` a row must also survive a landing on
        (None: none); ``recourse`` (Q, 3): the controls that may be re-chosen at touchdown there
        (NaN: keep the planned value; None: none).  With a band, or ``safe``, every jump is
        checked with the bottom-out margin (:meth:`_p_safe`).  ``max_rows``: the largest batch of control
        rows it will be evaluated on (its scratch records).
        """
        m, only = self._plan_method()
        sy, sdx = self._scales()
        off = _offsets(band)
        args = (
            float(apex[0]),
            float(apex[1]),
            float(apex[2]),
            float(ground),
            off,
            _recourse(recourse),
            self._p_safe() if (off.size or safe) else self._P,
            m,
            only,
            float(target[0]),
            float(target[1]),
            sy,
            sdx,
            self._recs(int(max_rows)),
        )
        return ResidualProblem(planning.apex_rows_args, args, 2, 3, int(max_rows))

    def apex_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        safe: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (16) residual rows and ok of control rows U (see :class:`~slipkit.maps.SupportsCompiledPlanning`)."""
        U = np.ascontiguousarray(U, dtype=float).reshape(-1, 3)
        return self.apex_problem(apex, target, ground, band, recourse, U.shape[0], safe).residuals(U)

    def touchdown_problem(
        self, apex: Any, theta_td: float, ground: float, target: Any, max_rows: int = 64, safe: bool = True
    ) -> ResidualProblem:
        """Eq. (16) residuals of the stance controls (ℓ_c1, ℓ_c2) with θ_TD fixed, landing on ``ground``.

        The touchdown re-plan (:class:`~slipkit.maps.SupportsCompiledPlanning`): control rows (B, 2),
        B <= ``max_rows``; the touchdown state is a function of (apex, θ_TD, ground), so this is
        planning from the actual touchdown state.  Its jumps are checked with the bottom-out
        margin (:meth:`_p_safe`) unless ``safe`` is False.
        """
        m, only = self._plan_method()
        sy, sdx = self._scales()
        B = int(max_rows)
        args = (
            float(apex[0]),
            float(apex[1]),
            float(apex[2]),
            float(ground),
            float(theta_td),
            self._p_safe() if safe else self._P,
            m,
            only,
            float(target[0]),
            float(target[1]),
            sy,
            sdx,
            self._recs(B),
            np.empty((B, 3)),
        )
        return ResidualProblem(planning.touchdown_rows_args, args, 2, 2, B)

    def sequence_problem(
        self,
        apex: Any,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> ResidualProblem:
        """The eq. (19) residuals of a control sequence as a compiled problem, for the box LM (3N + 1 rows a call).

        See :class:`~slipkit.maps.SupportsCompiledPlanning`.
        """
        m, only = self._plan_method()
        return _sequence_problem(
            foothold_.approx_rows,
            (self._P, m, only),
            self._P,
            apex,
            horizon,
            terrain,
            footholds,
            j_prev,
            skip,
            y_des,
            w_y,
            w_xd,
            self._recs(3 * int(horizon) + 1),
        )

    def sequence_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eq. (19) residual rows of control sequences (see :class:`~slipkit.maps.SupportsCompiledPlanning`)."""
        N = int(horizon)
        U = np.ascontiguousarray(np.asarray(U, dtype=float).reshape(-1, 3 * N))
        B = U.shape[0]
        R = np.empty((B, 2 * N + 1))
        nfail = np.empty(B, dtype=np.int64)
        ends = np.empty((B, 4))
        m, only = self._plan_method()
        fn = planning.foothold_rows_par if B >= 64 else planning.foothold_rows
        fn(
            float(apex[0]),
            float(apex[1]),
            float(apex[2]),
            U,
            N,
            self._P,
            m,
            only,
            terrain.edges,
            terrain.heights,
            footholds,
            int(j_prev),
            bool(skip),
            float(y_des),
            math.sqrt(w_y),
            math.sqrt(w_xd),
            self._recs(B),
            R,
            nfail,
            ends,
        )
        return R, nfail, ends

    def stance_lc2(
        self, apex: Any, control: Any, ground: float, target: Any, n_scan: int, iters: int
    ) -> tuple[float, float, float]:
        """The in-stance ℓ_c2 update (see :class:`~slipkit.maps.SupportsCompiledPlanning`)."""
        m, only = self._plan_method()
        sy, sdx = self._scales()
        x, y, dx = (float(v) for v in apex)
        th, l1, l2 = (float(v) for v in control)
        lo, hi = self.control_bounds()  # type: ignore[attr-defined]
        rec = self._recs(1)[0]
        j0 = planning.apex_cost_on(
            x, y, dx, th, l1, l2, float(ground), self._P, m, only, float(target[0]), float(target[1]), sy, sdx, rec
        )
        best, jb = planning.lc2_update(
            x,
            y,
            dx,
            th,
            l1,
            l2,
            float(ground),
            self._P,
            m,
            only,
            float(target[0]),
            float(target[1]),
            sy,
            sdx,
            float(lo[2]),
            float(hi[2]),
            int(n_scan),
            int(iters),
            rec,
        )
        return float(best), float(j0), float(jb)


class AslipApproxMap(_CompiledPlanning, AslipMapBase):
    """AslipApproxMap — approximate stance map of the active SLIP under PFL (Sec. III-A).

    The leg length is the exact closed form (5)/(6) per ℓ_c segment; the angle is
    the small-angle Mathieu approximation α = (u0 + ε u1)/ℓ with closed-form u0,
    u1 (see :mod:`slipkit.aslip._approx`).  The take-off time is the root of the
    spring deflection on the approximate solution.

    ``method="paper"`` is the faithful method with the corrected δ̃ of docs/paper-notes.md
    (its errors are the honest baseline: mean PE_ẋ ≈ 15 % at γ = 20, ≈ 4 % at
    γ = 200).  ``method="improved"`` keeps the same closed form with better
    coefficients: the exact mean, first and second Fourier harmonics of
    1/(1 + ε cos ψ) instead of its first-order truncation, and a least-squares fit
    of the ramp term ξψ over each segment's own phase range instead of its
    tangent at ψ = π/2.  It cuts PE_x, PE_y, PE_ẋ 5-14x at no extra order of cost.

    Statuses: as the exact map; reversal and bottom-out are checked at 10 samples
    per segment; the actuator work is a trapezoid quadrature over those samples.
    A physically impossible approximate result (take-off below the ground, θ_TO
    outside (0, π), absurd work, a non-finite value, λ² <= 0) is OUTSIDE_VALIDITY.

    Parameters
    ----------
    params : AslipParams, optional
        Model parameters.
    method : str, optional
        "paper" or "improved".
    actuation : str, optional
        "pfl" (two-element strategy) or "pfl_only" (ℓ_c ≡ 0, Fig. 10).
    """

    map_id = "aslip-approx"
    serial_below = SERIAL_BELOW_APPROX
    is_exact = False

    def __init__(self, params: AslipParams | None = None, method: str = "paper", actuation: str = "pfl") -> None:
        super().__init__(params)
        if not isinstance(method, str) or method not in _METHODS:
            raise ParameterError(f"method = {method!r}; allowed {sorted(_METHODS)}")
        if not isinstance(actuation, str) or actuation not in ("pfl", "pfl_only"):
            raise ParameterError(f"actuation = {actuation!r}; the approximation needs PFL: 'pfl' or 'pfl_only'")
        self.method = method
        self.actuation = actuation
        self._m = _METHODS[method]
        self._only = actuation == "pfl_only"

    def _kernel_rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        fn = approx_.approx_rows if serial else approx_.approx_rows_par
        fn(S, U, self._P, self._m, self._only, out)

    def _kernel_one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        approx_.approx_one(s[0], s[1], s[2], u[0], u[1], u[2], self._P, self._m, self._only, rec)

    def _plan_method(self) -> tuple[int, bool]:
        return self._m, self._only


class YuLiCaiMap(_CompiledPlanning, AslipMapBase):
    """YuLiCaiMap — Yu, Li & Cai's perturbation stance map of the passive SLIP (ICRA 2012).

    The baseline of paper Fig. 10.  Dimensionless (t̄ = t/√(ℓ0/g), k̄ = γ): angular
    momentum frozen at touchdown, C = r̄²θ̄' (r̄ = 1); linearised radial motion
    r̄ = r_b + a cos(ω0 t̄ + β), r_b = (k̄ + 4C² - 1)/(k̄ + 3C²), ω0 = √(k̄ + 3C²);
    θ = π/2 + u/r̄ with u'' - (λ² - εδ cos ψ) u = 0, λ² = 1/r_b, ε = a/r_b,
    δ = ω0² + 1/r_b, first-order perturbation solution; take-off at r̄ = 1.
    The control's ℓ_c1, ℓ_c2 are ignored (passive leg).

    Parameters
    ----------
    params : AslipParams, optional
        Model parameters (only M, ℓ0, k, g, ℓ_k0, ℓ_k,min are used).
    """

    map_id = "aslip-yulicai"
    serial_below = SERIAL_BELOW_APPROX
    is_exact = False

    def _kernel_rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        fn = approx_.approx_rows if serial else approx_.approx_rows_par
        fn(S, U, self._P, approx_.METHOD_YLC, True, out)

    def _kernel_one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        approx_.approx_one(s[0], s[1], s[2], u[0], u[1], u[2], self._P, approx_.METHOD_YLC, True, rec)

    def _plan_method(self) -> tuple[int, bool]:
        return approx_.METHOD_YLC, True
