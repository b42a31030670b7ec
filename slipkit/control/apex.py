"""One-step apex control of the active SLIP (paper seeds/001 Sec. V-A, V-B).

:class:`ApexController` picks (θ_TD, ℓ_c1, ℓ_c2) minimising eq. (16),

    J = 100 sqrt(((y_{n+1} - y_des)/ℓ0)² + (τ (ẋ_{n+1} - ẋ_des)/ℓ0)²),

on its planning map (the fast approximate map, or the exact one).  Three inputs
for two targets: the minimiser is not unique.  Ties are broken by the search
itself, made deterministic: a batched coarse scan of the control box picks the
start (the previous jump's solution, when there is one, is always a candidate:
warm start), then a bounded Nelder–Mead refines it.  A planned jump that fails
costs 1e3 + its distance to the box centre, so the search leaves failure regions.

:class:`AdaptiveApexController` adds the paper's update of the *desired* state
(eqs. 17-18): after each jump, y_des ← y_des - σ1 (y - y_des,0) and likewise for
ẋ, which removes the planning map's steady bias on flat terrain.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from ..errors import ParameterError
from ..maps import ReturnMap, StepStatus

__all__ = ["ApexController", "AdaptiveApexController", "JumpLog", "run_jumps", "apex_cost"]

FAIL_COST = 1e3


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

    Parameters
    ----------
    planning_map : ReturnMap
        An active-SLIP map (``AslipApproxMap`` for speed, or ``AslipExactMap``).
    theta_bounds : tuple of float, optional
        Touchdown-angle bounds [rad]; default [90°, 135°] (the validated range of PAPER-NOTES).
    n_scan : int, optional
        Points per control axis of the coarse start scan.
    xatol : float, optional
        Nelder–Mead tolerance on the controls.
    """

    def __init__(self, planning_map: ReturnMap, theta_bounds: tuple[float, float] | None = None,
                 n_scan: int = 9, xatol: float = 1e-6) -> None:
        self.planning_map = planning_map
        p = planning_map.params
        lo, hi = theta_bounds if theta_bounds is not None else (math.radians(90.0), math.radians(135.0))
        if not (0.0 < lo < hi < math.pi):
            raise ParameterError(f"theta_bounds = ({lo:g}, {hi:g}) rad must satisfy 0 < lo < hi < pi")
        if int(n_scan) < 2:
            raise ParameterError(f"n_scan = {n_scan} must be >= 2")
        self.bounds = [(lo, hi), (-p.lc_max, p.lc_max), (-p.lc_max, p.lc_max)]
        self._lo = np.array([b[0] for b in self.bounds])
        self._hi = np.array([b[1] for b in self.bounds])
        self._centre = 0.5 * (self._lo + self._hi)
        self.ell0 = p.ell0
        self.xatol = float(xatol)
        axes = [np.linspace(a, b, int(n_scan)) for a, b in self.bounds]
        self._grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        self._last: np.ndarray | None = None
        self.last_cost: float | None = None

    def reset(self) -> None:
        """Forget the warm start."""
        self._last = None

    def _costs(self, apex: np.ndarray, U: np.ndarray, target: tuple[float, float]) -> np.ndarray:
        b = self.planning_map.step_batch(np.repeat(apex[None, :], len(U), axis=0), U)
        A = b.apex.filled(0.0)
        J = 100.0 * np.hypot((A[:, 1] - target[0]) / self.ell0, (A[:, 2] - target[1]) / self.ell0)
        return np.where(b.ok, J, FAIL_COST + np.linalg.norm(U - self._centre, axis=1))

    def control_for(self, state: Any, target: Any) -> np.ndarray:
        """The control (θ_TD, ℓ_c1, ℓ_c2) taking ``state`` to ``target`` = (y_des, ẋ_des) per the plan.

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        target : tuple of float
            Desired next (y, ẋ).
        """
        apex = np.asarray(state, dtype=float).reshape(3)
        tgt = (float(target[0]), float(target[1]))
        cands = self._grid if self._last is None else np.vstack([self._grid, self._last[None, :]])
        J = self._costs(apex, cands, tgt)
        x0 = cands[int(np.argmin(J))]

        def f(u):
            return float(self._costs(apex, np.clip(u, self._lo, self._hi)[None, :], tgt)[0])
        r = optimize.minimize(f, x0, method="Nelder-Mead", bounds=self.bounds,
                              options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600))
        u = np.clip(r.x, self._lo, self._hi)
        self._last = u
        self.last_cost = float(r.fun)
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
    moves by -σ (reached - goal) per jump.

    Parameters
    ----------
    planning_map : ReturnMap
        Planning map.
    sigma : tuple of float, optional
        (σ1, σ2), each in (0, 1); the paper uses 0.8.
    theta_bounds : tuple of float, optional
        Touchdown-angle bounds [rad].
    n_scan : int, optional
        Coarse scan resolution.
    xatol : float, optional
        Nelder–Mead tolerance.
    """

    def __init__(self, planning_map: ReturnMap, sigma: tuple[float, float] = (0.8, 0.8),
                 theta_bounds: tuple[float, float] | None = None, n_scan: int = 9, xatol: float = 1e-6) -> None:
        super().__init__(planning_map, theta_bounds, n_scan, xatol)
        for name, s in zip(("sigma1", "sigma2"), sigma):
            if not (0.0 < s < 1.0):
                raise ParameterError(f"{name} = {s:g} is outside (0, 1) (paper eqs. 17-18)")
        self.sigma = (float(sigma[0]), float(sigma[1]))
        self.goal: tuple[float, float] | None = None
        self.commanded: tuple[float, float] | None = None

    def control_for(self, state: Any, target: Any) -> np.ndarray:
        """The control for ``state``, planned toward the adapted target (the goal is ``target``).

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        target : tuple of float
            The true goal (y_des,0, ẋ_des,0); a new goal restarts the adaptation.
        """
        if self.goal is None or (float(target[0]), float(target[1])) != self.goal:
            self.goal = (float(target[0]), float(target[1]))
            self.commanded = self.goal
        return super().control_for(state, self.commanded)

    def observe(self, state: Any, control: Any, next_state: Any) -> None:
        """Move the commanded target by -σ (reached - goal) (eqs. 17-18).

        Parameters
        ----------
        state, control, next_state : Any
            The jump just executed.
        """
        if self.goal is None or self.commanded is None:
            return
        dy = float(next_state[1]) - self.goal[0]
        dx = float(next_state[2]) - self.goal[1]
        self.commanded = (self.commanded[0] - self.sigma[0] * dy, self.commanded[1] - self.sigma[1] * dx)


@dataclass
class JumpLog:
    """A closed-loop run: ``apex[n]`` is the apex before jump n; ``cost[n]`` is eq. (16) after it."""

    apex: np.ndarray
    controls: np.ndarray
    cost: np.ndarray
    status: list[StepStatus] = field(default_factory=list)


def run_jumps(execution_map: ReturnMap, controller: ApexController, start: Any, target: Any, n: int) -> JumpLog:
    """Run ``controller`` for ``n`` jumps toward the constant ``target`` = (y_des, ẋ_des).

    Sequential by nature; stops at the first failed jump.

    Parameters
    ----------
    execution_map : ReturnMap
        The plant (exact map).
    controller : ApexController
        Plans on its own map.
    start : tuple of float
        Initial apex (x, y, ẋ).
    target : tuple of float
        (y_des, ẋ_des).
    n : int
        Number of jumps.
    """
    apex = [np.asarray(start, dtype=float).reshape(3)]
    ctl, cost, status = [], [], []
    ell0 = execution_map.params.ell0
    for _ in range(int(n)):
        u = controller.control_for(apex[-1], target)
        s = execution_map.step(apex[-1], u)
        status.append(s.status)
        ctl.append(u)
        if not s.ok:
            break
        nxt = np.array(s.apex)
        controller.observe(apex[-1], u, nxt)
        cost.append(apex_cost(nxt, target, ell0))
        apex.append(nxt)
    return JumpLog(apex=np.array(apex), controls=np.array(ctl).reshape(-1, 3), cost=np.array(cost), status=status)
