"""Active-SLIP return maps: the exact map (this module) and the shared result types."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..maps import ReturnMap, Step, StepBatch, StepStatus, masked, register_map
from ..params import check_value
from . import _kernels as K
from .params import ActiveApex, AslipParams, SensorNoise

__all__ = ["AslipExactMap", "AslipApproxMap", "YuLiCaiMap", "AslipStep", "AslipStepBatch", "SensorNoise", "ACTUATIONS"]

ACTUATIONS = {"none": K.ACT_NONE, "pfl": K.ACT_PFL, "pfl_only": K.ACT_PFL_ONLY}
RTOL = 1e-10
ATOL = 1e-12

_TO_CODES = (StepStatus.OK, StepStatus.LIFTOFF_VELOCITY_NONPOSITIVE)


@dataclass(frozen=True)
class AslipStep(Step):
    """One active-SLIP jump.  ``t_touchdown`` is from the apex; the other times from touchdown."""

    apex: ActiveApex | None = None                  #: next apex (x, y, ẋ)
    t_touchdown: float | None = None                #: fall time apex -> touchdown [s]
    t_bottom: float | None = None                   #: touchdown -> leg-length minimum [s]
    t_takeoff: float | None = None                  #: touchdown -> take-off [s]
    takeoff: tuple[float, float, float, float] | None = None   #: (x, y, ẋ, ẏ) at take-off
    theta_takeoff: float | None = None              #: leg angle at take-off [rad]
    theta_bottom: float | None = None               #: leg angle at the bottom [rad]
    foot_x: float | None = None                     #: foothold [m]
    work_abs: float | None = None                   #: ∫|P_act| dt + pre-load energy [J] (paper's W_act,tot)
    work_signed: float | None = None                #: ∫P_act dt + pre-load energy [J] (= ΔE at apex)
    preload_energy: float | None = None             #: k ℓ_nl,TD² / 2 [J]
    l_nl_td: float | None = None                    #: ℓ_nl at touchdown [m]



@dataclass(frozen=True)
class AslipStepBatch(StepBatch):
    """A batch of active-SLIP jumps (masked arrays; ``apex`` and ``takeoff`` are (N, 3) / (N, 4))."""

    apex: np.ma.MaskedArray = None
    t_touchdown: np.ma.MaskedArray = None
    t_bottom: np.ma.MaskedArray = None
    t_takeoff: np.ma.MaskedArray = None
    takeoff: np.ma.MaskedArray = None
    theta_takeoff: np.ma.MaskedArray = None
    theta_bottom: np.ma.MaskedArray = None
    foot_x: np.ma.MaskedArray = None
    work_abs: np.ma.MaskedArray = None
    work_signed: np.ma.MaskedArray = None
    preload_energy: np.ma.MaskedArray = None
    l_nl_td: np.ma.MaskedArray = None



def unpack_scalar(o: np.ndarray, work: bool = True) -> AslipStep:
    st = StepStatus(int(o[K.O_STATUS]))
    ok = st is StepStatus.OK
    td = st is not StepStatus.APEX_BELOW_TOUCHDOWN
    stance = td and st not in (StepStatus.SPRING_TENSION_AT_TOUCHDOWN, StepStatus.LEG_FORCE_NONPOSITIVE)
    to = st in _TO_CODES
    hb = stance and o[K.O_TB] >= 0.0
    f = float
    return AslipStep(
        status=st,
        apex=ActiveApex(f(o[K.O_X]), f(o[K.O_Y]), f(o[K.O_DX])) if ok else None,
        t_touchdown=f(o[K.O_TTD]) if td else None,
        t_bottom=f(o[K.O_TB]) if hb else None,
        t_takeoff=f(o[K.O_TTO]) if to else None,
        takeoff=(f(o[K.O_XTO]), f(o[K.O_YTO]), f(o[K.O_DXTO]), f(o[K.O_DYTO])) if to else None,
        theta_takeoff=f(o[K.O_THTO]) if to else None,
        theta_bottom=f(o[K.O_THB]) if hb else None,
        foot_x=f(o[K.O_XF]) if td else None,
        work_abs=f(o[K.O_WABS]) if to and work else None,
        work_signed=f(o[K.O_WSGN]) if to and work else None,
        preload_energy=f(o[K.O_EPRE]) if stance else None,
        l_nl_td=f(o[K.O_LNLTD]) if td else None,
    )


def unpack_batch(o: np.ndarray, work: bool = True) -> AslipStepBatch:
    st = o[:, K.O_STATUS].astype(np.int64)
    ok = st == StepStatus.OK
    td = st != StepStatus.APEX_BELOW_TOUCHDOWN
    stance = td & ~np.isin(st, [StepStatus.SPRING_TENSION_AT_TOUCHDOWN, StepStatus.LEG_FORCE_NONPOSITIVE])
    to = np.isin(st, np.array(_TO_CODES))
    hb = stance & (o[:, K.O_TB] >= 0.0)
    m2 = lambda cols, mask: np.ma.MaskedArray(np.where(mask[:, None], o[:, cols], 0.0),   # noqa: E731
                                              mask=np.repeat(~mask[:, None], len(cols), axis=1))
    return AslipStepBatch(
        status=st, apex=m2([K.O_X, K.O_Y, K.O_DX], ok), t_touchdown=masked(o[:, K.O_TTD], td),
        t_bottom=masked(o[:, K.O_TB], hb), t_takeoff=masked(o[:, K.O_TTO], to),
        takeoff=m2([K.O_XTO, K.O_YTO, K.O_DXTO, K.O_DYTO], to), theta_takeoff=masked(o[:, K.O_THTO], to),
        theta_bottom=masked(o[:, K.O_THB], hb), foot_x=masked(o[:, K.O_XF], td),
        work_abs=masked(o[:, K.O_WABS], to & work), work_signed=masked(o[:, K.O_WSGN], to & work),
        preload_energy=masked(o[:, K.O_EPRE], stance), l_nl_td=masked(o[:, K.O_LNLTD], td))


class AslipMapBase(ReturnMap):
    """Validation and plumbing shared by the active-SLIP maps."""

    def __init__(self, params: AslipParams | None = None) -> None:
        if params is None:
            params = AslipParams()
        if not isinstance(params, AslipParams):
            raise ParameterError(f"params = {params!r} is not an AslipParams")
        self.params = params
        self._P = params._kernel_args()

    def _check_control(self, theta_td: float, lc1: float, lc2: float, where: str = "") -> tuple[float, float, float]:
        p = self.params
        th = check_value(f"theta_td{where}", theta_td, 0.0, math.pi, "()", "rad", "AslipControl",
                         "pass radians, not degrees")
        a = check_value(f"lc1{where}", lc1, -p.lc_max, p.lc_max, "[]", "m", "AslipControl, |ℓ_c| <= lc_max")
        b = check_value(f"lc2{where}", lc2, -p.lc_max, p.lc_max, "[]", "m", "AslipControl, |ℓ_c| <= lc_max")
        return th, a, b

    def _validate(self, state: Any, control: Any) -> tuple[np.ndarray, np.ndarray]:
        s = np.asarray(state, dtype=float).reshape(-1)
        if s.size != 3:
            raise ParameterError(f"apex = {state!r} must be (x, y, xdot)")
        for name, v in zip(("apex.x", "apex.y", "apex.xdot"), s):
            check_value(name, v, -math.inf, math.inf, "()", "", "ActiveApex")
        u = np.asarray(control, dtype=float).reshape(-1)
        if u.size != 3:
            raise ParameterError(f"control = {control!r} must be (theta_td, lc1, lc2)")
        return s, np.array(self._check_control(*u))

    def _validate_batch(self, states: Any, controls: Any) -> tuple[np.ndarray, np.ndarray]:
        S = np.ascontiguousarray(np.asarray(states, dtype=float).reshape(-1, 3))
        U = np.ascontiguousarray(np.asarray(controls, dtype=float).reshape(-1, 3))
        if U.shape[0] == 1 and S.shape[0] > 1:
            U = np.ascontiguousarray(np.repeat(U, S.shape[0], axis=0))
        if S.shape[0] != U.shape[0]:
            raise ParameterError(f"apex has {S.shape[0]} rows but control has {U.shape[0]}; they must match")
        if not np.all(np.isfinite(S)):
            i = int(np.flatnonzero(~np.all(np.isfinite(S), axis=1))[0])
            raise ParameterError(f"apex[{i}] = {S[i]} is not finite")
        bad = ~((U[:, 0] > 0) & (U[:, 0] < math.pi))
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(f"theta_td[{i}] = {U[i, 0]:g} rad is outside (0, pi) (AslipControl); "
                                 "pass radians, not degrees")
        lm = self.params.lc_max
        bad = ~(np.abs(U[:, 1:]) <= lm).all(axis=1)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(f"lc1, lc2 [{i}] = {U[i, 1]:g}, {U[i, 2]:g} m outside [-{lm:g}, {lm:g}] "
                                 "(AslipControl, |ℓ_c| <= lc_max)")
        return S, U

    def step(self, apex: Any, control: Any) -> AslipStep:  # type: ignore[override]
        """One jump from ``apex`` = (x, y, ẋ) under ``control`` = (θ_TD, ℓ_c1, ℓ_c2).

        Parameters
        ----------
        apex : tuple of float
            (x [m], y [m], ẋ [m/s]) at the apex.
        control : tuple of float
            (θ_TD [rad] in (0, π), ℓ_c1 [m], ℓ_c2 [m]) with |ℓ_c| <= lc_max.
        """
        return super().step(apex, control)

    def step_batch(self, apex: Any, control: Any) -> AslipStepBatch:  # type: ignore[override]
        """Jumps for ``apex`` (N, 3) and ``control`` (N, 3) (a single control row broadcasts).

        Parameters
        ----------
        apex : array_like
            (N, 3) apex states.
        control : array_like
            (N, 3) or (3,) controls.
        """
        return super().step_batch(apex, control)

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Planning box of (θ_TD, ℓ_c1, ℓ_c2): θ_TD ∈ [90°, 135°] (validated range, PAPER-NOTES), |ℓ_c| <= lc_max."""
        lm = self.params.lc_max
        return (np.array([math.radians(90.0), -lm, -lm]), np.array([math.radians(135.0), lm, lm]))

    def tracked(self, batch: AslipStepBatch) -> np.ndarray:
        """(y, ẋ) of the next apex per row, 0 where the jump failed (plain array).

        Parameters
        ----------
        batch : AslipStepBatch
            Result of :meth:`step_batch`.
        """
        return np.asarray(batch.apex.filled(0.0))[:, 1:3]

    @property
    def tracked_scales(self) -> np.ndarray:
        """(ℓ0, ℓ0/τ) with τ = 1 s: eq. (16) divides both errors by ℓ0."""
        return np.array([self.params.ell0, self.params.ell0])

    def sample_inputs(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Fig. 11's ranges: y ∈ [ℓ0, 1.8ℓ0], ẋ ∈ [0.5, 3] ℓ0/τ, θ_TD ∈ [90°, 135°], ℓ_c ∈ ±lc_max.

        Parameters
        ----------
        n : int
            Number of samples.
        rng : numpy.random.Generator
            Random source.
        """
        p = self.params
        S = np.column_stack([np.zeros(n), rng.uniform(p.ell0, 1.8 * p.ell0, n), rng.uniform(0.5, 3.0, n)])
        U = np.column_stack([np.radians(rng.uniform(90, 135, n)), rng.uniform(-p.lc_max, p.lc_max, n),
                             rng.uniform(-p.lc_max, p.lc_max, n)])
        return S, U


@register_map
class AslipExactMap(AslipMapBase):
    """AslipExactMap — exact apex-to-apex map of the active SLIP [Piovan & Byl, seeds/001].

    State   | symbol       | meaning                         | unit
    apex    | (x, y, ẋ)    | forward position, height, speed | m, m, m/s
    Control | θ_TD         | touchdown angle from +x (CCW)   | rad, (0, π); > π/2: foot ahead
            | ℓ_c1, ℓ_c2   | actuator targets before / after the bottom | m, |ℓ_c| <= lc_max

    Guards (touchdown clock)
    ------------------------
    y - ℓ0 sin θ_TD (↓, explicit), ℓ̇ (↑, bottom, switches ℓ_c target), δ = ℓ - ℓ0 - ℓ_act (↑, take-off),
    ẋ (↓, reversal), δ - (ℓ_k,min - ℓ_k0) (↓, bottom-out), y (↓, body on the ground).

    Statuses: OK, APEX_BELOW_TOUCHDOWN, SPRING_TENSION_AT_TOUCHDOWN (ℓ_nl,TD < 0),
    LEG_FORCE_NONPOSITIVE (passive, ℓ̇_TD >= 0), NEGATIVE_FORWARD_SPEED, SPRING_BOTTOM_OUT,
    NO_LIFTOFF (no take-off within 4 natural periods, or the body reaches the ground),
    LIFTOFF_VELOCITY_NONPOSITIVE, MAX_STEPS / SOLVER_FAILED.

    Actuation: ``"pfl"`` ℓ_act = ℓ_nl + ℓ_c (eq. 4 and the two-element ℓ_c schedule);
    ``"pfl_only"`` ℓ_c ≡ 0; ``"none"`` passive SLIP.  With PFL and no saturation the
    leg length is the closed form (5)/(6) per segment and only (θ, θ̇) is integrated
    (compiled DOP853, ``rtol``/``atol``).  ``saturation=True`` makes ℓ_act a state:
    ℓ̇_act = clip(ṙ + G (r - ℓ_act), ±vact_max), r = clip(ℓ_nl + ℓ_c, ±lact_max)
    (ṙ = 0 while clipped), G = 40 ω, and ℓ_act held at ±lact_max; the full state
    (ℓ, ℓ̇, θ, θ̇, ℓ_act) is integrated.  Decisions: docs/decisions.md.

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
        kink of |P_act| (default).  False skips that guard (about 15 % faster) and reports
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

    def __init__(self, params: AslipParams | None = None, actuation: str = "pfl", saturation: bool = False,
                 rtol: float = RTOL, atol: float = ATOL, fast: bool = True, sensor_noise: SensorNoise | None = None,
                 track_work: bool = True) -> None:
        super().__init__(params)
        if sensor_noise is not None and saturation:
            raise ParameterError("sensor_noise and saturation cannot be combined (choose one actuator model)")
        if sensor_noise is not None and actuation == "none":
            raise ParameterError("sensor_noise needs a PFL actuation ('pfl' or 'pfl_only')")
        self.sensor_noise = sensor_noise
        self.track_work = bool(track_work)
        if actuation not in ACTUATIONS:
            raise ParameterError(f"actuation = {actuation!r}; allowed {sorted(ACTUATIONS)}")
        self.actuation = actuation
        self.saturation = bool(saturation)
        self.rtol = check_value("rtol", rtol, 1e-14, 1e-3, "[]", "", "AslipExactMap")
        self.atol = check_value("atol", atol, 0.0, 1.0, "(]", "", "AslipExactMap")
        self.fast = bool(fast)
        self._act = ACTUATIONS[actuation]
        self._sat = K.SAT_NOISY if sensor_noise is not None else (K.SAT_LIMITS if self.saturation else K.SAT_NONE)
        self._nz = sensor_noise._array() if sensor_noise is not None else np.zeros(5)

    def _step(self, state: np.ndarray, control: np.ndarray) -> AslipStep:
        o = K.stride_scalar(state[0], state[1], state[2], control[0], control[1], control[2], self._P,
                            self._act, self._sat, self.fast, self.track_work, self.rtol, self.atol, self._nz)
        return unpack_scalar(o, self.track_work)

    def _step_batch(self, states: np.ndarray, controls: np.ndarray) -> AslipStepBatch:
        o = K.stride_batch(states, controls, self._P, self._act, self._sat, self.fast, self.track_work, self.rtol,
                           self.atol, self._nz)
        return unpack_batch(o, self.track_work)


# ------------------------------------------------------------ approximate maps
from . import _approx as KA  # noqa: E402

_METHODS = {"paper": KA.METHOD_PAPER, "improved": KA.METHOD_IMPROVED}


@register_map
class AslipApproxMap(AslipMapBase):
    """AslipApproxMap — approximate stance map of the active SLIP under PFL (Sec. III-A).

    The leg length is the exact closed form (5)/(6) per ℓ_c segment; the angle is
    the small-angle Mathieu approximation α = (u0 + ε u1)/ℓ with closed-form u0,
    u1 (see :mod:`slipkit.aslip._approx`).  The take-off time is the root of the
    spring deflection on the approximate solution.

    ``method="paper"`` is the faithful method with the corrected δ̃ of PAPER-NOTES
    (its errors are the honest baseline: mean PE_ẋ ≈ 15 % at γ = 20, ≈ 4 % at
    γ = 200).  ``method="improved"`` keeps the same closed form with better
    coefficients: the exact mean, first and second Fourier harmonics of
    1/(1 + ε cos ψ) instead of its first-order truncation, and a least-squares fit
    of the ramp term ξψ over each segment's own phase range instead of its
    tangent at ψ = π/2.  It cuts PE_x, PE_y, PE_ẋ 5-14x at no extra order of cost.

    Statuses: as the exact map; reversal and bottom-out are checked at 10 samples
    per segment; the actuator work is a trapezoid quadrature over those samples.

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
    is_exact = False

    def __init__(self, params: AslipParams | None = None, method: str = "paper", actuation: str = "pfl") -> None:
        super().__init__(params)
        if method not in _METHODS:
            raise ParameterError(f"method = {method!r}; allowed {sorted(_METHODS)}")
        if actuation not in ("pfl", "pfl_only"):
            raise ParameterError(f"actuation = {actuation!r}; the approximation needs PFL: 'pfl' or 'pfl_only'")
        self.method = method
        self.actuation = actuation
        self._m = _METHODS[method]
        self._only = actuation == "pfl_only"

    def _step(self, state: np.ndarray, control: np.ndarray) -> AslipStep:
        return unpack_scalar(KA.approx_scalar(state[0], state[1], state[2], control[0], control[1], control[2],
                                              self._P, self._m, self._only))

    def _step_batch(self, states: np.ndarray, controls: np.ndarray) -> AslipStepBatch:
        return unpack_batch(KA.approx_batch(states, controls, self._P, self._m, self._only))


@register_map
class YuLiCaiMap(AslipMapBase):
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
    is_exact = False

    def _step(self, state: np.ndarray, control: np.ndarray) -> AslipStep:
        return unpack_scalar(KA.approx_scalar(state[0], state[1], state[2], control[0], control[1], control[2],
                                              self._P, KA.METHOD_YLC, True))

    def _step_batch(self, states: np.ndarray, controls: np.ndarray) -> AslipStepBatch:
        return unpack_batch(KA.approx_batch(states, controls, self._P, KA.METHOD_YLC, True))
