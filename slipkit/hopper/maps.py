"""Return maps of the planar hopper: the exact (simulated) and the approximate map (Piovan & Byl 2016, VI-D).

Both take an apex state — a :class:`~slipkit.hopper.HopperApex` (9 numbers) or just the COM's
(x, y, ẋ), read as :meth:`HopperApex.from_com` — and a control (θ_TD, ℓ_c1, ℓ_c2), and both
implement :class:`~slipkit.maps.SupportsTracking` (box, tracked (y, ẋ) of the COM, scales), so
they plug into :class:`~slipkit.control.ApexController` and :func:`~slipkit.control.run_jumps`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..aslip.compiled import OUTPUTS as ASLIP_OUTPUTS
from ..errors import ParameterError
from ..maps import KernelMap, ResidualProblem
from ..outputs import Step, StepBatch
from ..params import check_flag, check_value
from . import _approx as approx_
from . import _kernels as kernels
from . import _systems as systems
from ._outputs import (
    ACT_FROZEN,
    ACT_IDEAL,
    ACT_PID,
    HIP_ATTITUDE,
    HIP_NONE,
    HIP_TRACK,
    IMPACT_EXACT,
    IMPACT_PAPER,
    OUTPUTS,
    SEA_PRINTED,
    SEA_REACTION,
)
from .inputs import INPUTS
from .params import HopperParams

__all__ = ["HopperExactMap", "HopperApproxMap", "HopperStep", "HopperStepBatch"]

RTOL = 1e-10
ATOL = 1e-12
SERIAL_BELOW = 16  # the exact map: jumps of ~1 ms (see KernelMap.serial_below)
SERIAL_BELOW_APPROX = 256  # jumps of ~10-40 µs
HIPS = {"massless-leg": HIP_TRACK, "attitude": HIP_ATTITUDE, "none": HIP_NONE}
#: older names of the hip modes, still accepted: "track" was "massless-leg"
HIP_ALIASES = {"track": "massless-leg"}
SEAS = {"printed": SEA_PRINTED, "reaction": SEA_REACTION}
ACTUATORS = {"pid": ACT_PID, "ideal": ACT_IDEAL, "frozen": ACT_FROZEN}
IMPACTS = {"paper": IMPACT_PAPER, "exact": IMPACT_EXACT}
METHODS = {"paper": 0, "improved": 1}


@OUTPUTS.step_type
class HopperStep(Step):
    """One hopper jump.  ``t_touchdown`` from the apex; other times from touchdown."""


@OUTPUTS.batch_type
class HopperStepBatch(StepBatch):
    """A batch of hopper jumps."""

    __slots__ = ()


HopperStep.__module__ = HopperStepBatch.__module__ = __name__


def _choice(name: str, value: Any, table: dict, who: str) -> int:
    if not isinstance(value, str) or value not in table:
        raise ParameterError(f"{name} = {value!r}; allowed {sorted(table)} ({who})", argument=name)
    return table[value]


class HopperMapBase(KernelMap):
    """The hopper maps' kernel calls on the shared plumbing (inputs: :data:`slipkit.hopper.inputs.INPUTS`)."""

    outputs = OUTPUTS
    inputs = INPUTS
    serial_below = SERIAL_BELOW
    params: HopperParams

    def __init__(self, params: HopperParams | None = None) -> None:
        super().__init__(params)
        self._K = self.params._kernel_args()
        self._lm = self.params.lc_max

    def _states(self, name: str, a: Any) -> np.ndarray:
        """Apex rows (N, 9) from 9- or 3-wide input, range-checked (ParameterError naming the field)."""
        S = self._batch_rows("state", a)
        self._range_error("state", S)
        return S

    def step(self, apex: Any, control: Any) -> HopperStep:  # type: ignore[override]
        """One jump from ``apex`` under ``control`` = (θ_TD [rad], ℓ_c1 [m], ℓ_c2 [m]).

        Parameters
        ----------
        apex : HopperApex or sequence of float
            The apex: 9 numbers (a :class:`HopperApex`) or the COM's (x, y, ẋ) (upright, leg at rest).
        control : sequence of float
            (θ_TD in (0, π), ℓ_c1, ℓ_c2 with ``|ℓ_c| <= lc_max``).
        """
        return KernelMap.step(self, apex, control)  # type: ignore[return-value]

    def step_batch(self, apex: Any, control: Any) -> HopperStepBatch:  # type: ignore[override]
        """Jumps for ``apex`` (N, 9) or (N, 3) and ``control`` (N, 3) (one row of either broadcasts).

        Parameters
        ----------
        apex : array_like
            Apex rows.
        control : array_like
            Control rows.
        """
        return KernelMap.step_batch(self, apex, control)  # type: ignore[return-value]


class HopperExactMap(HopperMapBase):
    """HopperExactMap — the simulated apex-to-apex map of the planar hopper [Piovan & Byl 2016, Sec. VI-D].

    State and control::

        State   | symbol                      | meaning                                   | unit
        apex    | x, y, ẋ                     | system COM position and forward speed     | m, m/s
                | φ, φ̇, θ, θ̇, ℓ, ℓ̇            | body angle/rate, leg angle/rate, leg length/rate | rad, rad/s, m, m/s
        Control | θ_TD, ℓ_c1, ℓ_c2            | touchdown angle (from +x), ℓ_c targets    | rad, m

    Phases (one hybrid system on the shared driver, :mod:`slipkit.hopper._systems`): flight with a
    hip PD to θ_TD and a leg-length servo to ℓ0 → touchdown (foot height ↓ 0) with the exact
    plastic impact → stance, foot pinned: PFL (eq. 4) through the SEA (eq. 20, PID current loop,
    current and torque limits enforced and counted), the ℓ_c1/ℓ_c2 schedule, the hip torque →
    take-off at spring rest → flight with the leg retracted → the COM apex (closed-form time).

    Statuses: OK, APEX_BELOW_TOUCHDOWN (foot not above the ground at the apex), NO_TOUCHDOWN,
    SPRING_TENSION_AT_TOUCHDOWN (ℓ_nl < 0 after the impact), LEG_FORCE_NONPOSITIVE (normal force
    ≤ 0 at touchdown or before take-off: unloading), NEGATIVE_FORWARD_SPEED (reversal), SPRING_BOTTOM_OUT,
    NO_LIFTOFF (no take-off in 4 periods), LIFTOFF_VELOCITY_NONPOSITIVE (COM ẏ ≤ 0 at take-off: no
    apex), BODY_TIPPED (``|φ|`` reaches phi_max), FOOT_SCUFF (foot below ground after take-off),
    MAX_STEPS / SOLVER_FAILED / NONFINITE.  ``n_torque_sat`` and ``n_current_sat`` count the
    entries into the limits (never hidden).

    Parameters
    ----------
    params : HopperParams, optional
        Table II and the gains (docs/decisions.md).
    hip : str, optional
        Stance hip torque: "massless-leg" (default: cancel the leg's inertia and weight so the
        leg angle obeys the massless-leg SLIP angle equation that the approximation solves, plus
        the attitude torque), "attitude" (the attitude torque only) or "none".  "track", the
        older name of "massless-leg", is still accepted (``map.hip`` reads "massless-leg").
        The attitude torque is constant over the stance, set at touchdown:
        τ_c = k_ff τ_ff - k_p φ_TD - k_d φ̇_TD (``kff_att``, ``kp_att``, ``kd_att``), τ_ff the
        feed-forward of the leg's swing momentum, divided under "massless-leg" by the body's share
        Mℓ²/(Mℓ² + I_l) of a stance torque (:func:`slipkit.hopper._systems.attitude_feedforward`).
    sea : str, optional
        Eq. (20) "printed" (default: no spring reaction on the actuator) or "reaction".
    actuator : str, optional
        "pid" (default: eq. 20 + PID current loop), "ideal" (ℓ_act = ℓ_nl + ℓ_c exactly) or
        "frozen" (ℓ_act held at its touchdown value; for energy checks).
    rtol, atol : float, optional
        Integration tolerances.
    """

    map_id = "hopper-exact"
    is_exact = True

    def __init__(
        self,
        params: HopperParams | None = None,
        hip: str = "massless-leg",
        sea: str = "printed",
        actuator: str = "pid",
        rtol: float = RTOL,
        atol: float = ATOL,
    ) -> None:
        super().__init__(params)
        if isinstance(hip, str):
            hip = HIP_ALIASES.get(hip, hip)
        self.hip = hip
        self.sea = sea
        self.actuator = actuator
        self._hip = _choice("hip", hip, HIPS, "HopperExactMap")
        self._sea = _choice("sea", sea, SEAS, "HopperExactMap")
        self._act = _choice("actuator", actuator, ACTUATORS, "HopperExactMap")
        self.rtol = check_value("rtol", rtol, 1e-14, 1e-3, "[]", "", "HopperExactMap")
        self.atol = check_value("atol", atol, 1e-300, 1.0, "[]", "", "HopperExactMap")

    def _rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        fn = kernels.stride_rows if serial else kernels.stride_rows_par
        fn(S, U, self._K, self._hip, self._sea, self._act, self.rtol, self.atol, out)

    def record(
        self, apex: Any, control: Any, max_steps: int = 20000, max_segments: int = 2000
    ) -> tuple[HopperStep, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """One jump with its run recorded, for :func:`slipkit.hopper.trajectory`.

        Parameters
        ----------
        apex, control : sequence of float
            As :meth:`step`.
        max_steps, max_segments : int, optional
            Capacity of the record (doubled on overflow).
        """
        S, U = self._validate(apex, control)
        while True:
            rec, segs, cnt = systems.SYSTEM.record_buffers(max_steps, max_segments)
            out = OUTPUTS.new(1)
            kernels.stride_record(
                S[0],
                U[0, 0],
                U[0, 1],
                U[0, 2],
                self._K,
                self._hip,
                self._sea,
                self._act,
                self.rtol,
                self.atol,
                out,
                rec,
                segs,
                cnt,
            )
            if cnt[2] == 0:
                break
            max_steps *= 2
            max_segments *= 2
        return OUTPUTS.make_step(HopperStep, out), (rec, segs, cnt)


class HopperApproxMap(HopperMapBase):
    """HopperApproxMap — approximate apex map of the hopper: active-SLIP closed form + the Appendix's TD/TO treatment.

    The stance of the body is the active SLIP of the body mass M (with the foot pinned, the
    leg-length equation is SLIP eq. (3) with M, so the closed forms (5)/(6) hold; the leg
    angle is the small-angle Mathieu approximation, ``method`` "paper" (corrected δ̃) or
    "improved", :mod:`slipkit.aslip._approx`).  Touchdown: the COM falls ballistically to
    the height where the leg, at θ_TD and ℓ0 and at rest relative to the body, touches;
    ``impact="paper"``: the stance starts with the COM velocity (the Appendix; its
    x_body offset with the sign fixed by docs/paper-notes.md), ``impact="exact"``: the closed-form
    plastic impact.  Take-off: ẋ_com = (M ẋ_body - m ℓ_l sin θ θ̇)/(M + m) (and ẏ_com), then
    the ballistic COM apex.  Under the exact map's default ``hip="massless-leg"`` the leg angle obeys the
    SLIP angle equation except for the share of the constant attitude torque τ_c, which
    ``attitude=True`` adds as eq. (21) intends, corrected: the deflection δθ solves the
    variational equation (Mℓ² + I_l) δθ̈ = -(Mℓ² + I_l)(2ℓ̇/ℓ) δθ̇ + (Mℓ² + I_l)(g sin θ/ℓ) δθ - τ_c
    along the active-SLIP stance, and moves the take-off (spring at rest) to first order
    (:func:`slipkit.hopper._approx.attitude_deflection`, :func:`~slipkit.hopper._approx.takeoff_shift`;
    docs/decisions.md).  The apex's internal state is not predicted: the nominal one is
    reported (upright, leg vertical and retracted).

    Parameters
    ----------
    params : HopperParams, optional
        Parameters.
    impact : str, optional
        "exact" (default) or "paper".
    method : str, optional
        "improved" (default) or "paper" (the angle approximation of Sec. III-A with the corrected δ̃).
    attitude : bool, optional
        Add the leg-angle deflection by the stance's constant attitude torque and the take-off
        shift it causes (eq. 21 corrected; the torque predicted from the apex's body angle and
        rate, see :func:`slipkit.hopper._approx.attitude_torque`).  False: the plain active-SLIP angle.
    """

    map_id = "hopper-approx"
    serial_below = SERIAL_BELOW_APPROX
    is_exact = False

    def __init__(
        self, params: HopperParams | None = None, impact: str = "exact", method: str = "improved", attitude: bool = True
    ) -> None:
        super().__init__(params)
        self.attitude = check_flag("attitude", attitude, "HopperApproxMap")
        self._att = self.attitude
        self.impact = impact
        self.method = method
        self._impact = _choice("impact", impact, IMPACTS, "HopperApproxMap")
        self._method = _choice("method", method, METHODS, "HopperApproxMap")
        p = self.params
        self._PA = (p.M, p.ell0, p.ellk0, p.ellk_min, p.k, p.v_c, p.lc_max, p.lact_max, p.vact_max, p.g)

    # -- slipkit.maps.SupportsCompiledApexPlanning: the residuals the controller's compiled solve runs on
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
        """Eq. (16) residuals of the next COM apex as a compiled problem (:class:`slipkit.maps.ResidualProblem`).

        :class:`slipkit.maps.SupportsCompiledApexPlanning`: residuals ((y' - y_des)/ℓ0, (ẋ' - ẋ_des)/ℓ0)
        of control rows (B, 3) inside the control box (not checked: the planner's candidates), a failed
        jump's are FAIL_RES; flat ground only (``ground`` 0, no ``band`` or ``recourse``).  The rows run in turn on
        one scratch record, so any batch size is fine (``max_rows`` is accepted for the protocol).

        Parameters
        ----------
        apex : HopperApex or sequence of float
            The apex (9 numbers, or the COM's (x, y, ẋ)).
        target : sequence of float
            (y_des, ẋ_des) of the COM.
        ground : float
            Must be 0.
        band, recourse : None
            Must be None or empty (no terrain to plan against).
        safe : bool
            Must be False (the hopper's map has no robust-planning margins).
        max_rows : int
            Unused (no per-row scratch).
        """
        if (
            ground != 0.0
            or safe
            or np.size(band if band is not None else ())
            or np.size(recourse if recourse is not None else ())
        ):
            raise ParameterError(
                f"ground = {ground!r}, band = {band!r}, recourse = {recourse!r}: HopperApproxMap plans on flat "
                "ground only (ground 0, no band, no recourse)"
            )
        a = self._states("apex", apex)
        if a.shape[0] != 1:
            raise ParameterError("apex: one apex per plan")
        sy, sdx = (float(v) for v in self.tracked_scales)
        args = (
            np.ascontiguousarray(a[0]),
            self._K,
            self._method,
            self._impact,
            self._att,
            float(target[0]),
            float(target[1]),
            sy,
            sdx,
            OUTPUTS.new(1),
            ASLIP_OUTPUTS.new(1),
        )
        return ResidualProblem(approx_.apex_rows_args, args, 2, 3, 2**62)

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
        """Eq. (16) residual rows (B, 2) of the next COM apex and ok (B,) for control rows U (B, 3).

        One evaluation of :meth:`apex_problem` (same parameters).
        """
        return self.apex_problem(apex, target, ground, band, recourse, safe=safe).residuals(U)

    def _one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        # the scalar path: one kernel call on the per-thread scratch records (the hopper's and the
        # active-SLIP kernel's; the kernel resets the fields of the latter that it reads)
        approx_.approx_one(
            np.array(s), np.array(u), self._K, self._method, self._impact, self._att, rec, ASLIP_OUTPUTS.scratch()[0]
        )

    def _rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        arecs = ASLIP_OUTPUTS.new(S.shape[0])
        fn = approx_.approx_rows if serial else approx_.approx_rows_par
        fn(S, U, self._K, self._method, self._impact, self._att, out, arecs)
