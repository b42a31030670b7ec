"""One-step apex control of the active SLIP (paper seeds/001 Sec. V-A, V-B).

:class:`ApexController` picks (θ_TD, ℓ_c1, ℓ_c2) minimising eq. (16),

    J = 100 sqrt(((y_{n+1} - y_des)/ℓ0)² + (τ (ẋ_{n+1} - ẋ_des)/ℓ0)²),

on its planning map (the fast approximate map, or the exact one).  The model tells
the controller what it needs through :class:`~slipkit.maps.SupportsTracking`: the
control box (``control_bounds()``), the tracked next-apex outputs (``tracked``) and
their scales (``tracked_scales``, which are ℓ0 and ℓ0/τ for eq. 16).

Three inputs for two targets: the minimiser is not unique.  Ties are broken by the
search itself, made deterministic: a batched coarse scan of the control box picks the
start (the previous jump's solution, when there is one, is always a candidate: warm
start), then a bounded Nelder–Mead refines it.  When that plan does not reach the
target (cost above ``reach_tol``), the search is repeated once from a scan twice as
fine and the better plan kept (the controls that hold a slow state can lie in a band
narrower than the coarse grid).

Failed plans.  A planned jump that fails costs F + its distance to the box centre, so
the search leaves failure regions.  F = ``FAIL_COST`` (1e3) while the scan finds a
feasible control cheaper than that; when every feasible control costs more (a target
far outside what one jump reaches), F is raised to twice the cheapest feasible scanned
cost.  Either way a failing control costs more than the search's start, so a feasible
control always beats a failing one: the returned control fails on the planning map
only when no scanned control succeeds.

Reachability.  After each :meth:`ApexController.control_for`, ``last_cost`` is the
planned eq. (16) cost of the returned control (``inf`` when the planned jump fails) and
``last_reachable`` says whether the target is reachable in one jump per the plan:
``last_cost <= reach_tol`` (default ``REACH_TOL`` = 1e-3 %, i.e. 10 µm at ℓ0 = 1 m;
a reachable target is planned to ~1e-9 %, so any larger cost is the distance to the
set one jump reaches).

:class:`AdaptiveApexController` adds the paper's update of the *desired* state
(eqs. 17-18): after each jump, y_des ← y_des - σ1 (y - y_des,0) and likewise for
ẋ, which removes the planning map's steady bias on flat terrain.  Anti-windup: when
the plan for the commanded target was not reachable, the jump's error comes from the
controller's authority, not from the planning map's bias, so the commanded target is
not moved further from the goal (a component may still move back toward it).  The
commanded target therefore stays within one update of what the planner can reach.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from ..errors import ParameterError
from ..params import check_int, check_value
from ..maps import ReturnMap, StepStatus
from ._common import check_count, check_vector, tracking_map

__all__ = ["ApexController", "AdaptiveApexController", "JumpLog", "run_jumps", "apex_cost"]

#: cost of a planned failure (plus its distance to the box centre), raised above the best feasible cost when needed
FAIL_COST = 1e3
#: default planned cost [%, eq. 16] up to which a target counts as reachable in one jump
REACH_TOL = 1e-3


def apex_cost(next_apex: Any, target: tuple[float, float], ell0: float = 1.0, tau: float = 1.0) -> float:
    """Eq. (16): percentage distance of the next apex (y, ẋ) from the target (y_des, ẋ_des).

    Parameters
    ----------
    next_apex : tuple of float
        (x, y, ẋ) reached.
    target : tuple of float
        (y_des, ẋ_des).
    ell0, tau : float
        Length and time scales.
    """
    return 100.0 * math.hypot((next_apex[1] - target[0]) / ell0, tau * (next_apex[2] - target[1]) / ell0)


class ApexController:
    """θ_TD, ℓ_c1, ℓ_c2 minimising eq. (16) on ``planning_map`` in one jump.

    The control box and the cost scales come from the planning map
    (:class:`~slipkit.maps.SupportsTracking`); for the active-SLIP maps the box is
    θ_TD ∈ [90°, 135°] (the validated range of PAPER-NOTES) and |ℓ_c| <= lc_max.

    After each :meth:`control_for`: ``last_cost`` is the planned eq. (16) cost [%]
    of the returned control (``inf`` if the planned jump fails) and ``last_reachable``
    is ``last_cost <= reach_tol`` (see the module docstring).

    Parameters
    ----------
    planning_map : ReturnMap
        An active-SLIP map (``AslipApproxMap`` for speed, or ``AslipExactMap``) that
        implements :class:`~slipkit.maps.SupportsTracking`.
    theta_bounds : tuple of float, optional
        Touchdown-angle bounds [rad], in (0, π); default the map's box (for the active
        SLIP [90°, 135°]).
    n_scan : int, optional
        Points per control axis of the coarse start scan.
    xatol : float, optional
        Nelder–Mead tolerance on the controls.
    reach_tol : float, optional
        Planned cost [%, eq. 16] up to which the target counts as reachable.
    """

    def __init__(self, planning_map: ReturnMap, theta_bounds: tuple[float, float] | None = None,
                 n_scan: int = 9, xatol: float = 1e-6, reach_tol: float = REACH_TOL) -> None:
        self.planning_map = tracking_map(planning_map, "planning_map", type(self).__name__)
        lo, hi = (np.array(b, dtype=float).reshape(-1) for b in planning_map.control_bounds())
        if theta_bounds is not None:
            tlo, thi = check_vector("theta_bounds", theta_bounds, 2, "touchdown-angle bounds, rad")
            if not (0.0 < tlo < thi < math.pi):
                raise ParameterError(f"theta_bounds = ({tlo:g}, {thi:g}) rad must satisfy 0 < lo < hi < pi")
            lo[0], hi[0] = tlo, thi
        if lo.shape != hi.shape or not np.all(lo < hi):
            raise ParameterError(f"{type(planning_map).__name__}.control_bounds() = ({lo}, {hi}) is not a box lo < hi")
        n_scan = check_int("n_scan", n_scan, 2, 65, "ApexController scan points per axis")
        reach_tol = check_vector("reach_tol", reach_tol, 1, "planned cost, %")[0]
        if reach_tol < 0.0:
            raise ParameterError(f"reach_tol = {reach_tol:g} % must be >= 0")
        self.bounds = [(float(a), float(b)) for a, b in zip(lo, hi)]
        self._lo, self._hi = lo, hi
        self._centre = 0.5 * (self._lo + self._hi)
        self.scales = np.array(planning_map.tracked_scales, dtype=float).reshape(-1)
        self.xatol = check_value("xatol", xatol, 0.0, 1.0, "(]", "", "ApexController, Nelder-Mead control tolerance")
        self.reach_tol = float(reach_tol)
        axes = [np.linspace(a, b, int(n_scan)) for a, b in self.bounds]
        self._grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(self.bounds))
        self._n_scan = int(n_scan)
        self._fine: np.ndarray | None = None
        self._last: np.ndarray | None = None
        self.last_cost: float | None = None
        self.last_reachable: bool | None = None

    def reset(self) -> None:
        """Forget the warm start."""
        self._last = None

    def _plan(self, S: np.ndarray, U: np.ndarray, tgt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ok, J): whether each planned jump succeeds, and its eq. (16) cost (meaningful where ok)."""
        b = self.planning_map.step_batch(S, U)
        E = np.abs((self.planning_map.tracked(b) - tgt) / self.scales)
        return b.ok, 100.0 * np.hypot.reduce(E, axis=1)

    def control_for(self, state: Any, target: Any) -> np.ndarray:
        """The control (θ_TD, ℓ_c1, ℓ_c2) taking ``state`` to ``target`` = (y_des, ẋ_des) per the plan.

        Sets ``last_cost`` and ``last_reachable`` (see the class docstring).

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        target : tuple of float
            Desired next (y, ẋ); finite, else :class:`~slipkit.errors.ParameterError`.
        """
        apex = np.array(check_vector("state", state, None, "current apex state"))
        tgt = np.array(check_vector("target", target, len(self.scales), "desired next apex outputs"))
        cands = self._grid if self._last is None else np.vstack([self._grid, self._last[None, :]])
        ok, J = self._plan(np.repeat(apex[None, :], len(cands), axis=0), cands, tgt)
        best_ok = float(np.min(J[ok])) if np.any(ok) else math.inf
        # a failing control must cost more than the start of the search (see the module docstring)
        fail = 2.0 * best_ok if FAIL_COST <= best_ok < math.inf else FAIL_COST
        J = np.where(ok, J, fail + np.linalg.norm(cands - self._centre, axis=1))
        x0 = cands[int(np.argmin(J))]
        # Nelder–Mead evaluates one control per call: reuse the row buffers, read only ``ok`` and ``tracked``
        S1 = np.ascontiguousarray(apex[None, :])
        U1 = np.empty((1, len(self.bounds)))
        u1 = U1[0]
        lo, hi, scales, centre = self._lo, self._hi, self.scales, self._centre
        step_batch, tracked = self.planning_map.step_batch, self.planning_map.tracked

        def f(u: np.ndarray) -> float:
            np.clip(u, lo, hi, out=u1)
            b = step_batch(S1, U1)
            if b.ok[0]:
                return float(100.0 * np.hypot.reduce(np.abs((tracked(b)[0] - tgt) / scales)))
            return float(fail + np.linalg.norm(U1 - centre, axis=1)[0])
        r = optimize.minimize(f, x0, method="Nelder-Mead", bounds=self.bounds,
                              options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600))
        u = np.clip(r.x, self._lo, self._hi)
        ok1, J1 = self._plan(S1, u[None, :], tgt)
        cost = float(J1[0]) if ok1[0] else math.inf
        if not cost <= self.reach_tol:
            # unreachable from the coarse start: search once more from a scan twice as fine (the controls
            # that hold a slow state can sit in a band narrower than the coarse grid, e.g. θ_TD in
            # [90°, 94°] at ẋ = 0.5 m/s); keep whichever plan is better
            if self._fine is None:
                axes = [np.linspace(a, b, 2 * self._n_scan - 1) for a, b in self.bounds]
                self._fine = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(self.bounds))
            okf, Jf = self._plan(np.repeat(S1, len(self._fine), axis=0), self._fine, tgt)
            Jf = np.where(okf, Jf, fail + np.linalg.norm(self._fine - centre, axis=1))
            r2 = optimize.minimize(f, self._fine[int(np.argmin(Jf))], method="Nelder-Mead", bounds=self.bounds,
                                   options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600))
            u2 = np.clip(r2.x, self._lo, self._hi)
            ok2, J2 = self._plan(S1, u2[None, :], tgt)
            if ok2[0] and float(J2[0]) < cost:
                u, cost = u2, float(J2[0])
        self._last = u
        self.last_cost = cost
        self.last_reachable = bool(self.last_cost <= self.reach_tol)
        return u

    def observe(self, state: Any, control: Any, next_state: Any) -> None:
        """Feedback after a jump (unused by the plain controller).

        Parameters
        ----------
        state, control, next_state : Any
            The jump.
        """


class AdaptiveApexController(ApexController):
    """:class:`ApexController` with the paper's adaptive desired state (eqs. 17-18).

    The true goal (y_des,0, ẋ_des,0) is the target of the first call; from the first
    observed jump on (PAPER-NOTES: "after the first jump") the commanded target
    moves by -σ (reached - goal) per jump.  Anti-windup: after a jump whose plan was
    not reachable (``last_reachable`` False), a component of the commanded target
    moves only if that brings it closer to the goal.

    Parameters
    ----------
    planning_map : ReturnMap
        Planning map.
    sigma : tuple of float, optional
        One gain per tracked output (active SLIP: (σ1, σ2)), each in (0, 1); default 0.8 each (the paper).
    theta_bounds : tuple of float, optional
        Touchdown-angle bounds [rad].
    n_scan : int, optional
        Coarse scan resolution.
    xatol : float, optional
        Nelder–Mead tolerance.
    reach_tol : float, optional
        Planned cost [%] up to which the commanded target counts as reachable.
    """

    def __init__(self, planning_map: ReturnMap, sigma: tuple[float, ...] | None = None,
                 theta_bounds: tuple[float, float] | None = None, n_scan: int = 9, xatol: float = 1e-6,
                 reach_tol: float = REACH_TOL) -> None:
        super().__init__(planning_map, theta_bounds, n_scan, xatol, reach_tol)
        n_out = len(self.scales)
        if sigma is None:
            sigma = (0.8,) * n_out        # the paper's σ1 = σ2 = 0.8
        sigma = check_vector("sigma", sigma, n_out, "adaptation gains, one per tracked output (paper eqs. 17-18)")
        for i, s_ in enumerate(sigma):
            if not (0.0 < s_ < 1.0):
                raise ParameterError(f"sigma{i + 1} = {s_:g} is outside (0, 1) (paper eqs. 17-18)")
        self.sigma = tuple(float(v) for v in sigma)
        self.goal: tuple[float, ...] | None = None
        self.commanded: tuple[float, ...] | None = None

    def control_for(self, state: Any, target: Any) -> np.ndarray:
        """The control for ``state``, planned toward the adapted target (the goal is ``target``).

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        target : tuple of float
            The true goal (y_des,0, ẋ_des,0); a new goal restarts the adaptation.
        """
        goal = check_vector("target", target, len(self.scales), "goal (the tracked outputs, e.g. y_des,0, xdot_des,0)")
        if self.goal is None or goal != self.goal:
            self.goal = goal
            self.commanded = goal
        return super().control_for(state, self.commanded)

    def observe(self, state: Any, control: Any, next_state: Any) -> None:
        """Move the commanded target by -σ (reached - goal) (eqs. 17-18), with anti-windup.

        Parameters
        ----------
        state, control, next_state : Any
            The jump just executed.
        """
        if self.goal is None or self.commanded is None:
            return
        reached = [float(v) for v in self.planning_map.tracked_state(next_state)]
        new = []
        for c, g, s, r in zip(self.commanded, self.goal, self.sigma, reached):
            v = c - s * (r - g)
            if not self.last_reachable and abs(v - g) > abs(c - g):
                v = c            # the plan could not reach c: do not wind the target further out
            new.append(v)
        self.commanded = tuple(new)


@dataclass
class JumpLog:
    """A closed-loop run: ``apex[n]`` is the apex before jump n; ``cost[n]`` is eq. (16) after it.

    ``planned_cost[n]`` and ``reachable[n]`` are the controller's ``last_cost`` and
    ``last_reachable`` for jump n (the plan toward the target it was commanded).
    """

    apex: np.ndarray
    controls: np.ndarray
    cost: np.ndarray
    status: list[StepStatus] = field(default_factory=list)
    planned_cost: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reachable: list[bool] = field(default_factory=list)


def run_jumps(execution_map: ReturnMap, controller: ApexController, start: Any, target: Any, n: int) -> JumpLog:
    """Run ``controller`` for ``n`` jumps toward the constant ``target`` = (y_des, ẋ_des).

    Sequential by nature; stops at the first failed jump.  The inputs are checked
    before the first jump (:class:`~slipkit.errors.ParameterError` naming the argument).

    Parameters
    ----------
    execution_map : ReturnMap
        The plant (exact map); its ``tracked_scales`` are eq. (16)'s (ℓ0, ℓ0/τ).
    controller : ApexController
        Plans on its own map.
    start : tuple of float
        Initial apex (x, y, ẋ).
    target : tuple of float
        (y_des, ẋ_des).
    n : int
        Number of jumps.
    """
    tracking_map(execution_map, "execution_map", "run_jumps")
    x0 = np.array(check_vector("start", start, None, "initial apex state"))
    scales = np.asarray(execution_map.tracked_scales, dtype=float)
    target = check_vector("target", target, len(scales), "the tracked outputs, e.g. (y_des, xdot_des)")
    tgt = np.array(target)
    n = check_count("n", n)
    apex = [x0]
    ctl, cost, status, planned, reach = [], [], [], [], []
    for _ in range(n):
        u = controller.control_for(apex[-1], target)
        planned.append(controller.last_cost)
        reach.append(controller.last_reachable)
        s = execution_map.step(apex[-1], u)
        status.append(s.status)
        ctl.append(u)
        if not s.ok:
            break
        nxt = np.atleast_1d(np.array(s.apex, dtype=float))
        controller.observe(apex[-1], u, nxt)
        # eq. (16) on the model's tracked outputs and scales
        cost.append(float(100.0 * np.hypot.reduce(np.abs((execution_map.tracked_state(nxt) - tgt) / scales))))
        apex.append(nxt)
    n_u = len(np.atleast_1d(ctl[0])) if ctl else len(controller.bounds)
    return JumpLog(apex=np.array(apex), controls=np.array(ctl).reshape(-1, n_u), cost=np.array(cost), status=status,
                   planned_cost=np.array(planned, dtype=float), reachable=reach)
