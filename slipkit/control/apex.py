"""One-step apex control of the active SLIP (Piovan & Byl 2016 Sec. V-A, V-B).

:class:`ApexController` picks (θ_TD, ℓ_c1, ℓ_c2) minimising eq. (16),

    J = 100 sqrt(((y_{n+1} - y_des)/ℓ0)² + (τ (ẋ_{n+1} - ẋ_des)/ℓ0)²),

on its planning map (the fast approximate map, or the exact one).  The model tells
the controller what it needs through :class:`~slipkit.maps.SupportsTracking`: the
control box (``control_bounds()``), the tracked next-apex outputs (``tracked``) and
their scales (``tracked_scales``, which are ℓ0 and ℓ0/τ for eq. 16).

Three inputs for two targets: the minimiser is not unique.  Ties are broken by the
search itself, made deterministic.  Two solvers (``solver``): the default on a map
with a compiled planning path (:class:`~slipkit.maps.SupportsCompiledPlanning`) is a
multi-start Levenberg–Marquardt from the cheapest points of a batched scan of the
control box, one compiled call per plan (the same on the hopper's approximate map, which has
the one-jump part of the capability, :class:`~slipkit.maps.SupportsCompiledApexPlanning`; the
scan dominates the time, and its rows of one (θ_TD, ℓ_c1) share the stance before the bottom),
in the adaptive controller first from
the previous reachable plan (``warm_start``: the operating point the adaptation learned
at stays put), polished by Nelder–Mead when no start reaches; "nelder-mead" (the default on any
other map) starts a bounded Nelder–Mead at the cheapest point of the same scan plus
the previous jump's solution (warm start).  When the plan does not reach the target
(cost above ``reach_tol``), either search is repeated once from a scan twice as fine
and the better plan kept (the controls that hold a slow state can lie in a band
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
import time
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from ..errors import ParameterError
from ..maps import StepStatus, SupportsCompiledApexPlanning, SupportsCompiledPlanning, TerrainTrackingMap, TrackingMap
from ..params import check_int, check_value
from ._common import check_count, check_vector, control_box, tracking_map
from ._kernels import FAIL_RES, solve_starts
from .options import LMOptions, ScanOptions, options_from

__all__ = [
    "ApexController",
    "AdaptiveApexController",
    "JumpLog",
    "run_jumps",
    "apex_cost",
    "stance_lc2",
    "touchdown_replan",
    "recourse_rows",
    "FAIL_COST",
]

#: cost [%, eq. 16 units] of a planned failure (plus its distance to the box centre), raised above the best feasible
#: cost when needed; also the environments' default charge per failed stride (:mod:`slipkit.envs`)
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


def recourse_rows(lo: np.ndarray, hi: np.ndarray, free: Any) -> np.ndarray:
    """The controls tried at touchdown to save a jump: each free control at its bounds and centre.

    Rows (3^k, n) over the ``free`` control indices (k of them), NaN elsewhere (keep the
    planned value); an empty ``free`` gives no rows.
    """
    n = len(lo)
    free = list(free)
    if not free:
        return np.zeros((0, n))
    axes = [np.array([lo[i], 0.5 * (lo[i] + hi[i]), hi[i]]) for i in free]
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(free))
    R = np.full((G.shape[0], n), np.nan)
    R[:, free] = G
    return np.ascontiguousarray(R)


class ApexController:
    """θ_TD, ℓ_c1, ℓ_c2 minimising eq. (16) on ``planning_map`` in one jump.

    The control box and the cost scales come from the planning map
    (:class:`~slipkit.maps.SupportsTracking`); for the active-SLIP maps the box is
    θ_TD ∈ [90°, 135°] (the validated range of docs/paper-notes.md) and ``|ℓ_c| <= lc_max``.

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
        Points per control axis of the coarse start scan, in [2, 65] (default 9): a shortcut
        for ``scan.n_scan``.
    xatol : float, optional
        Nelder–Mead tolerance on the controls, in (0, 1] (default 1e-6): a shortcut for
        ``scan.xtol``.
    reach_tol : float, optional
        Planned cost [%, eq. 16] up to which the target counts as reachable.
    solver : str or None, optional
        None (default): "lm" when the planning map has a compiled planning path
        (:class:`~slipkit.maps.SupportsCompiledPlanning`, the approximate maps), else
        "nelder-mead".  "nelder-mead": the controller of the reliability review (scan with the warm start,
        then bounded Nelder–Mead, one map call per evaluation).  "lm": starts in tiers — the
        ``n_scan`` scan, then (if that plan does not reach the target) the twice-finer scan —
        in each tier the cheapest start of each ℓ_c1 level in turn, cheapest level first
        (eq. 16 has local minima: the next apex height is U-shaped in ℓ_c1; three levels
        were not always enough), each refined by box-constrained Levenberg–Marquardt on the
        two eq. (16) residuals with a forward-difference Jacobian, stopping at the first
        reachable plan.  On a map with the
        compiled path (:class:`~slipkit.maps.SupportsCompiledApexPlanning`, e.g. the active-SLIP and
        hopper approximate maps) the whole solve is one compiled call
        (:func:`slipkit.control._kernels.make_start_solve`); on any other map every cost and
        Jacobian is one ``step_batch``.  Ties (3 inputs, 2 targets: a curve of plans reach the
        target) are broken by the start (see ``warm_start``).  When no start reaches the
        target, the best plan is polished by a bounded Nelder–Mead on the same compiled cost
        (the LM stalls at the edge of a failure region, see :meth:`_polish`).
    warm_start : bool or None, optional
        ``solver="lm"`` only: whether the previous jump's plan, if it was reachable, is the
        first start (alone, the scan tiers follow if it does not reach the target), refined
        with ℓ_c1 held at its value: (θ_TD, ℓ_c2) for the two targets is locally unique, so
        the operating point on the curve of plans that reach the target stays put from jump
        to jump (a free warm start drifts along the curve as the commanded target moves,
        and the adaptation then oscillates); from the scan it is wherever the cheapest
        scanned start leads.  None (default): False here, True in
        :class:`AdaptiveApexController`.  Why (docs/decisions.md): without feedback the
        executed error is the planning map's error at the chosen point, which varies along
        the curve by ~10x, and a warm start keeps whatever point the first jump found
        (measured over bench_planning's 464 closed-loop jumps: executed J 0.66 % warm vs
        0.59 % scan); the adaptive update (eqs. 17-18) learns the map's bias *at the
        operating point*, which is worth most when the point does not move (0.12 % warm vs
        0.22 % scan).
    scan : ScanOptions, optional
        The start scan and the Nelder–Mead tolerance as one record (default ``ScanOptions(9,
        1e-6)``); give it or the ``n_scan`` / ``xatol`` shortcuts, not both.
    lm : LMOptions, optional
        ``solver="lm"``: the Levenberg–Marquardt's settings.  Default (derived from ``reach_tol``
        and ``n_scan``): 60 iterations per start, ``ftol`` 1e-14, ``atol`` (reach_tol/100)² 1e-12,
        every ℓ_c1 level of either scan (``n_starts`` = 2 n_scan) until a plan's cost reaches
        ``reach`` = (reach_tol/100)² (eq. 16's J = 100 ``|r|``).  ``last_reachable`` still compares
        the planned cost with ``reach_tol``.
    band_slack : float, optional
        With an error band (:meth:`control_for`'s ``band``): when no plan that survives the
        band reaches the target, the best plan on the expected ground alone is taken instead
        if it is more than ``band_slack`` [%, eq. 16] cheaper (default 0: the band gives way
        to any better tracking; ``inf``: the band is a hard constraint as long as some plan
        survives it; when none does, the plan ignores it and ``last_band_ok`` is False).
    """

    #: ``warm_start=None`` means this (see ``warm_start``)
    _WARM_START = False
    #: the start scan when neither ``scan`` nor its shortcuts are given
    DEFAULT_SCAN = ScanOptions(n_scan=9, xtol=1e-6)

    def __init__(
        self,
        planning_map: TrackingMap,
        theta_bounds: tuple[float, float] | None = None,
        n_scan: int | None = None,
        xatol: float | None = None,
        reach_tol: float = REACH_TOL,
        solver: str | None = None,
        warm_start: bool | None = None,
        *,
        scan: ScanOptions | None = None,
        lm: LMOptions | None = None,
        band_slack: float = 0.0,
    ) -> None:
        self.planning_map = tracking_map(planning_map, "planning_map", type(self).__name__)
        self.scan = options_from(
            "scan", scan, ScanOptions, self.DEFAULT_SCAN, aliases={"xatol": "xtol"}, n_scan=n_scan, xatol=xatol
        )
        n_scan = check_int("n_scan", self.scan.n_scan, 2, 65, "ApexController scan points per axis")
        if lm is not None and not isinstance(lm, LMOptions):
            raise ParameterError(f"lm = {lm!r} must be an LMOptions (slipkit.control.LMOptions) or None")
        if warm_start is None:
            warm_start = self._WARM_START
        if not isinstance(warm_start, (bool, np.bool_)):
            raise ParameterError(f"warm_start = {warm_start!r}; allowed True, False or None (the class default)")
        self.warm_start = bool(warm_start)
        self._compiled = isinstance(planning_map, SupportsCompiledPlanning)
        # the one-jump compiled solve (also on maps without terrain, e.g. the hopper's approximate map)
        self._apex_compiled = isinstance(planning_map, SupportsCompiledApexPlanning)
        if solver is None:
            solver = "lm" if self._compiled else "nelder-mead"
        if not isinstance(solver, str) or solver not in ("nelder-mead", "lm"):
            raise ParameterError(f"solver = {solver!r}; allowed 'nelder-mead', 'lm' (or None: the default)")
        self.solver = solver
        self.band_slack = check_value(
            "band_slack", band_slack, 0.0, math.inf, "[]", "%", "ApexController, eq. (16) cost given for the error band"
        )
        # the band of the current plan (control_for's band / recourse / safe; empty: none)
        self._safe = False
        self._band = np.zeros(0)
        self._recourse = np.zeros((0, 3))
        lo, hi = control_box(planning_map, theta_bounds)
        if lo.shape != hi.shape or not np.all(lo < hi):
            raise ParameterError(f"{type(planning_map).__name__}.control_bounds() = ({lo}, {hi}) is not a box lo < hi")
        reach_tol = check_vector("reach_tol", reach_tol, 1, "planned cost, %")[0]
        if reach_tol < 0.0:
            raise ParameterError(f"reach_tol = {reach_tol:g} % must be >= 0")
        self.bounds = [(float(a), float(b)) for a, b in zip(lo, hi)]
        self._lo, self._hi = lo, hi
        self._centre = 0.5 * (self._lo + self._hi)
        self.scales = np.array(planning_map.tracked_scales, dtype=float).reshape(-1)
        self.xatol = check_value(
            "xatol", self.scan.xtol, 0.0, 1.0, "(]", "", "ApexController, Nelder-Mead control tolerance"
        )
        self.reach_tol = float(reach_tol)
        r2 = (self.reach_tol / 100.0) ** 2
        self.lm = lm if lm is not None else LMOptions(60, 1e-14, r2 * 1e-12, 2 * int(n_scan), r2)
        axes = [np.linspace(a, b, int(n_scan)) for a, b in self.bounds]
        self._grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(self.bounds))
        self._grid_levels = _levels(self._grid)
        self._n_scan = int(n_scan)
        self._fine: np.ndarray | None = None
        self._last: np.ndarray | None = None
        self.last_cost: float | None = None
        self.last_reachable: bool | None = None
        self.last_target: np.ndarray | None = None
        self.last_band_ok: bool | None = None

    def reset(self) -> None:
        """Forget the warm start."""
        self._last = None

    def _plan(self, S: np.ndarray, U: np.ndarray, tgt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ok, J): whether each planned jump succeeds, and its eq. (16) cost (meaningful where ok)."""
        b = self.planning_map.step_batch(S, U)
        E = np.abs((self.planning_map.tracked(b) - tgt) / self.scales)
        return b.ok, 100.0 * np.hypot.reduce(E, axis=1)

    def control_for(
        self, state: Any, target: Any, *, band: Any = None, recourse: Any = (), safe: bool = False
    ) -> np.ndarray:
        """The control (θ_TD, ℓ_c1, ℓ_c2) taking ``state`` to ``target`` = (y_des, ẋ_des) per the plan.

        Sets ``last_cost``, ``last_reachable`` and ``last_target`` (the target planned toward;
        see the class docstring) and ``last_band_ok``.

        Planning against the terrain estimate's error (beyond the paper): with a ``band``
        (:class:`slipkit.terrain.Band`, landing heights relative to the expected ground) a
        control counts as feasible only if its jump also survives a landing on each of the
        band's heights — as planned, or re-choosing the controls listed in ``recourse`` at
        touchdown (e.g. ``(2,)`` for the in-stance ℓ_c2 update, ``(1, 2)`` for the touchdown
        re-plan; each is tried at its box's bounds and centre) — evaluated as one batch on the
        planning map; the cost is still taken on the expected ground.  When no scanned control
        survives the band, the plan ignores it (``last_band_ok`` False).  With a band, or
        ``safe``, the planned jumps keep the planning map's robust-planning margins (the
        active SLIP's: a margin to the spring's bottom-out), the same the touchdown re-plan
        (:func:`touchdown_replan`) keeps, so the flight plan and the re-plan agree.  Needs
        ``solver="lm"`` on a map with terrain planning (:class:`~slipkit.maps.SupportsCompiledPlanning`).

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ), relative to the expected ground.
        target : tuple of float
            Desired next (y, ẋ); finite, else :class:`~slipkit.errors.ParameterError`.
        band : Band, optional
            Landing heights to survive (None or an empty band: only the expected ground).
        recourse : tuple of int, optional
            Indices of the controls that may be re-chosen at touchdown on another height.
        safe : bool, optional
            Plan with the map's robust-planning margins even without a band.
        """
        apex = np.array(check_vector("state", state, None, "current apex state"))
        tgt = np.array(check_vector("target", target, len(self.scales), "desired next apex outputs"))
        self._set_band(band, recourse, safe)
        self.last_target = tgt
        if self.solver == "lm":
            return self._control_lm(apex, tgt)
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

        from scipy import optimize  # imported at first use: import slipkit stays light

        r = optimize.minimize(
            f, x0, method="Nelder-Mead", bounds=self.bounds, options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600)
        )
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
            r2 = optimize.minimize(
                f,
                self._fine[int(np.argmin(Jf))],
                method="Nelder-Mead",
                bounds=self.bounds,
                options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600),
            )
            u2 = np.clip(r2.x, self._lo, self._hi)
            ok2, J2 = self._plan(S1, u2[None, :], tgt)
            if ok2[0] and float(J2[0]) < cost:
                u, cost = u2, float(J2[0])
        self._last = u
        self.last_cost = cost
        self.last_reachable = bool(self.last_cost <= self.reach_tol)
        return u

    # -- the batched Levenberg–Marquardt path (solver="lm") ------------------------------
    def _resid(self, apex: np.ndarray, tgt: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (16) residual rows (B, 2) [fractions; ``J = 100 |r|``] and ok (B,) of controls U (B, 3)."""
        U = np.ascontiguousarray(U, dtype=float)
        if self._apex_compiled:
            return self.planning_map.apex_residuals(apex, U, tgt, 0.0, self._band, self._recourse, self._safe)
        b = self.planning_map.step_batch(np.repeat(apex[None, :], U.shape[0], axis=0), U)
        R = (self.planning_map.tracked(b) - tgt) / self.scales
        ok = np.asarray(b.ok, dtype=np.int64)
        R[ok == 0] = FAIL_RES
        return R, ok

    def _lm_from(
        self,
        apex: np.ndarray,
        tgt: np.ndarray,
        cands: np.ndarray,
        levels: np.ndarray,
        box: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, float]:
        """The best plan from the starts ``cands`` (see the class docstring, ``solver``) and its cost [%]."""
        if self._apex_compiled:
            rows = max(cands.shape[0], cands.shape[1] + 1)
            prob = self.planning_map.apex_problem(
                apex, tgt, 0.0, self._band, self._recourse, max_rows=rows, safe=self._safe
            )
            # a banded solve refines the three cheapest ℓ_c1 levels only: it chooses among the plans that reach the
            # target, which the cheapest levels hold when there are any (else the unbanded solve decides)
            opts = self.lm._replace(n_starts=min(self.lm.n_starts, 3)) if self._band.size else self.lm
            u, c, found = solve_starts(prob, cands, levels, box or (self._lo, self._hi - self._lo), opts)
        else:
            u, c, found = self._lm_from_py(apex, tgt, cands, levels, box)
        if not found:
            # nothing feasible: the control nearest the box centre, as the Nelder–Mead path
            return cands[int(np.argmin(np.linalg.norm(cands - self._centre, axis=1)))].copy(), math.inf
        return np.asarray(u, dtype=float), 100.0 * math.sqrt(c) if math.isfinite(c) else math.inf

    def _lm_from_py(
        self,
        apex: np.ndarray,
        tgt: np.ndarray,
        cands: np.ndarray,
        levels: np.ndarray,
        box: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, float, bool]:
        """The algorithm of :func:`slipkit.control._kernels.make_start_solve`, one ``step_batch`` per call."""
        from .footholds import lm_box

        opts = self.lm

        R, ok = self._resid(apex, tgt, cands)
        J = np.where(ok == 1, np.einsum("ij,ij->i", R, R), math.inf)
        firsts = []
        for v in range(int(levels.max()) + 1):
            sel = np.flatnonzero((levels == v) & (ok == 1))
            if sel.size:
                firsts.append(int(sel[np.argmin(J[sel])]))
        firsts.sort(key=lambda i: (J[i], levels[i]))
        best, cbest = cands[0], math.inf
        for q, b in enumerate(firsts[: opts.n_starts]):
            lo_b, w_b = box or (self._lo, self._hi - self._lo)
            u, _, _ = lm_box(
                lambda U: self._resid(apex, tgt, U),
                cands[b],
                lo_b,
                w_b,
                float(J[b]),
                opts.max_iter,
                opts.ftol,
                opts.atol,
            )
            R1, ok1 = self._resid(apex, tgt, u[None, :])
            c = float(R1[0] @ R1[0]) if ok1[0] else math.inf
            if q == 0 or c < cbest:
                best, cbest = u, c
            if cbest <= opts.reach:
                break
        return best, cbest, bool(firsts)

    def _set_band(self, band: Any, recourse: Any, safe: Any = False) -> None:
        """Check ``band`` / ``recourse`` / ``safe`` (see :meth:`control_for`) and hold them for this plan."""
        from ..terrain import Band

        if not isinstance(safe, (bool, np.bool_)):
            raise ParameterError(f"safe = {safe!r} must be True or False")
        if safe and (self.solver != "lm" or not self._compiled):
            raise ParameterError(
                "safe needs solver='lm' and a planning map with terrain planning "
                "(slipkit.maps.SupportsCompiledPlanning, e.g. AslipApproxMap)"
            )
        self._safe = bool(safe)

        if band is not None and not isinstance(band, Band):
            raise ParameterError(f"band = {band!r} must be a slipkit.terrain.Band or None")
        rec = tuple(recourse) if isinstance(recourse, (tuple, list)) else recourse
        n_u = len(self.bounds)
        if not isinstance(rec, tuple) or not all(
            isinstance(i, (int, np.integer)) and not isinstance(i, bool) and 0 <= i < n_u for i in rec
        ):
            raise ParameterError(f"recourse = {recourse!r} must be a tuple of control indices in [0, {n_u})")
        if band is None or band.empty:
            self._band = np.zeros(0)
            self._recourse = np.zeros((0, n_u))
            self.last_band_ok = None
            return
        if self.solver != "lm" or not self._compiled:
            raise ParameterError(
                "band needs solver='lm' and a planning map with terrain planning "
                "(slipkit.maps.SupportsCompiledPlanning, e.g. AslipApproxMap)"
            )
        self._band = band.offsets()
        self._recourse = recourse_rows(self._lo, self._hi, sorted(set(int(i) for i in rec)))
        self.last_band_ok = True

    def _control_lm(self, apex: np.ndarray, tgt: np.ndarray) -> np.ndarray:
        """The LM plan; with a band, the band is given up only for a plan more than ``band_slack`` cheaper."""
        # with a band, a quick solve first (warm start and the coarse scan, no finer tier, no polish): the
        # band only chooses among the plans that reach the target, and those the coarse tier finds
        u, cost = self._solve_lm(apex, tgt, full=not self._band.size)
        if self._band.size and not cost <= self.reach_tol:
            band, rec = self._band, self._recourse
            self._band, self._recourse = np.zeros(0), np.zeros((0, len(self.bounds)))
            un, cn = self._solve_lm(apex, tgt)
            # a plan that survives the band is kept unless one on the expected ground alone is more than
            # band_slack cheaper; no plan survives the band (cost inf): the plan without it, whatever the slack
            if not math.isfinite(cost) or cn + self.band_slack < cost:
                u, cost = un, cn
                self.last_band_ok = False
            else:
                self._band, self._recourse = band, rec
        self._last = u
        self.last_cost = cost
        self.last_reachable = bool(cost <= self.reach_tol)
        return u

    def _solve_lm(self, apex: np.ndarray, tgt: np.ndarray, full: bool = True) -> tuple[np.ndarray, float]:
        """The tiers of starts, each refined by the LM, then the polish (see the class docstring).

        ``full`` False: only the warm start and the coarse scan, no polish.
        """
        if self._band.size:
            R, ok = self._resid(apex, tgt, self._grid)
            if not np.any(ok):
                return self._grid[0].copy(), math.inf  # no scanned control survives the band
        if self._fine is None:
            axes = [np.linspace(a, b, 2 * self._n_scan - 1) for a, b in self.bounds]
            self._fine = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(self.bounds))
            self._fine_levels = _levels(self._fine)
        # starts in tiers, stopping at the first reachable plan: the previous plan alone (warm_start),
        # the n_scan scan, then the twice-finer scan (see the class docstring, warm_start)
        tiers = [(self._grid, self._grid_levels)] + ([(self._fine, self._fine_levels)] if full else [])
        # only a reachable previous plan is an operating point (an unreachable one is a transient the
        # adaptation did not learn at: anti-windup)
        if self.warm_start and self._last is not None and self.last_reachable:
            tiers.insert(0, (self._last[None, :], np.zeros(1, dtype=np.int64)))
        u, cost = None, math.inf
        for k, (cands, levels) in enumerate(tiers):
            box = None
            if k == 0 and cands is not self._grid and len(self.bounds) == 3:
                # the warm tier holds ℓ_c1 at the previous plan's value: with (θ_TD, ℓ_c2) for the two
                # targets the plan is locally unique, so the point on the curve of exact plans stays put
                # (a free warm start drifts along it as the commanded target moves)
                lo_b, w_b = self._lo.copy(), self._hi - self._lo
                lo_b[1], w_b[1] = float(cands[0, 1]), 1e-12
                box = (lo_b, w_b)
            ut, ct = self._lm_from(apex, tgt, cands, levels, box)
            if u is None or ct < cost:
                u, cost = ut, ct
            if cost <= self.reach_tol:
                break
        assert u is not None  # tiers is never empty
        if full and math.isfinite(cost) and cost > self.reach_tol:
            u, cost = self._polish(apex, tgt, u, cost)
        return u, cost

    def _polish(self, apex: np.ndarray, tgt: np.ndarray, u0: np.ndarray, c0: float) -> tuple[np.ndarray, float]:
        """Bounded Nelder–Mead from the best LM plan ``u0`` (cost ``c0`` [%]) when no start reached the target.

        The LM stops at the edge of the failure region: a step into it is rejected and a
        finite-difference perturbation across it gets no slope, so where the plans that
        reach the target lie along a narrow feasible corridor (an error band, the
        bottom-out bound), every damped step leaves it and the LM stalls far from the
        target.  Nelder–Mead on the same cost with failures penalised as in the
        Nelder–Mead solver (``FAIL_COST`` + distance to the box centre) slides along that
        edge.  One compiled residual call per evaluation (≈ 10 µs); the better plan is kept,
        so the planned cost never gets worse.  Only the unreachable jumps pay it.
        """
        fail = max(FAIL_COST, 2.0 * c0)
        lo, hi, centre = self._lo, self._hi, self._centre
        U1 = np.empty((1, len(self.bounds)))

        def f(u: np.ndarray) -> float:
            np.clip(u, lo, hi, out=U1[0])
            R, ok = self._resid(apex, tgt, U1)
            if ok[0]:
                return 100.0 * math.sqrt(float(R[0] @ R[0]))
            return float(fail + np.linalg.norm(U1[0] - centre))

        from scipy import optimize  # imported at first use: import slipkit stays light

        r = optimize.minimize(
            f,
            np.asarray(u0, dtype=float),
            method="Nelder-Mead",
            bounds=self.bounds,
            options=dict(xatol=self.xatol, fatol=1e-9, maxiter=600),
        )
        u = np.clip(r.x, lo, hi)
        R, ok = self._resid(apex, tgt, u[None, :])
        c = 100.0 * math.sqrt(float(R[0] @ R[0])) if ok[0] else math.inf
        return (u, c) if c < c0 else (np.asarray(u0, dtype=float), c0)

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
    observed jump on (docs/paper-notes.md: "after the first jump") the commanded target
    is updated after each jump, in one of two forms (``learn``):

    * "executed" (default): the controller learns the planning map's bias on the control
      actually executed.  After a jump from ``state`` with ``control`` (as executed, e.g.
      after an update at touchdown, from the state relative to the ground it landed on) the
      map's error is e = reached - (the planning map's prediction of that jump), the bias
      estimate moves b ← b + σ (e - b), and the commanded target is goal - b.  When the plan
      was reachable and executed as planned on the expected ground, the prediction is the
      commanded target and this is exactly eqs. 17-18; a terrain surprise or an update at
      touchdown is in the prediction, so it is not mistaken for bias (with eqs. 17-18
      literally, a 0.5 m drop moves the commanded height by 0.4 m and the next jumps can
      fail).  A jump the planning map predicts to fail teaches nothing (no update).
    * "target" (the paper's literal eqs. 17-18): the commanded target moves by
      -σ (reached - goal) per jump.  Anti-windup: after a jump whose plan was not
      reachable (``last_reachable`` False), a component of the commanded target moves
      only if that brings it closer to the goal.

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
    scan, lm : ScanOptions, LMOptions, optional
        The search's settings as records (see :class:`ApexController`).
    band_slack : float, optional
        See :class:`ApexController`.
    learn : str, optional
        "executed" (default) or "target" (see above).
    solver : str, optional
        "lm", "nelder-mead" or None (default: "lm" on a map with a compiled planning path,
        else "nelder-mead"; see :class:`ApexController`).
    warm_start : bool or None, optional
        ``solver="lm"``: start from the previous plan first; None (default) is True here:
        the adapted target corrects the planning map's bias at the operating point the
        update was learned at, so the plan should not wander along the curve of
        equivalent plans (see :class:`ApexController`).
    """

    _WARM_START = True

    def __init__(
        self,
        planning_map: TrackingMap,
        sigma: tuple[float, ...] | None = None,
        theta_bounds: tuple[float, float] | None = None,
        n_scan: int | None = None,
        xatol: float | None = None,
        reach_tol: float = REACH_TOL,
        solver: str | None = None,
        warm_start: bool | None = None,
        *,
        scan: ScanOptions | None = None,
        lm: LMOptions | None = None,
        band_slack: float = 0.0,
        learn: str = "executed",
    ) -> None:
        super().__init__(
            planning_map,
            theta_bounds,
            n_scan,
            xatol,
            reach_tol,
            solver,
            warm_start=warm_start,
            scan=scan,
            lm=lm,
            band_slack=band_slack,
        )
        n_out = len(self.scales)
        if sigma is None:
            sigma = (0.8,) * n_out  # the paper's σ1 = σ2 = 0.8
        sigma = check_vector("sigma", sigma, n_out, "adaptation gains, one per tracked output (paper eqs. 17-18)")
        for i, s_ in enumerate(sigma):
            if not (0.0 < s_ < 1.0):
                raise ParameterError(f"sigma{i + 1} = {s_:g} is outside (0, 1) (paper eqs. 17-18)")
        self.sigma = tuple(float(v) for v in sigma)
        if not isinstance(learn, str) or learn not in ("executed", "target"):
            raise ParameterError(f"learn = {learn!r}; allowed 'executed' or 'target'")
        self.learn = learn
        self.goal: tuple[float, ...] | None = None
        self.commanded: tuple[float, ...] | None = None
        #: the planning map's bias estimate per tracked output (learn="executed")
        self.bias: tuple[float, ...] = (0.0,) * n_out

    def control_for(
        self, state: Any, target: Any, *, band: Any = None, recourse: Any = (), safe: bool = False
    ) -> np.ndarray:
        """The control for ``state``, planned toward the adapted target (the goal is ``target``).

        ``last_target`` is the adapted (commanded) target: an update at touchdown
        (:func:`run_jumps`' ``stance_update``) aims at it too, so the adaptation learns the bias
        of the control actually executed.

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        target : tuple of float
            The true goal (y_des,0, ẋ_des,0); a new goal restarts the adaptation.
        band, recourse, safe : optional
            Planning against the terrain estimate's error (see :meth:`ApexController.control_for`).
        """
        goal = check_vector("target", target, len(self.scales), "goal (the tracked outputs, e.g. y_des,0, xdot_des,0)")
        if self.goal is None or goal != self.goal:
            self.goal = goal
            self.commanded = goal
            self.bias = (0.0,) * len(goal)
        return super().control_for(state, self.commanded, band=band, recourse=recourse, safe=safe)

    def observe(self, state: Any, control: Any, next_state: Any) -> None:
        """Update the commanded target after a jump (see the class docstring, ``learn``).

        Parameters
        ----------
        state, control, next_state : Any
            The jump just executed: its start apex (relative to the ground it landed on), the
            control as executed and the apex reached.
        """
        if self.goal is None or self.commanded is None:
            return
        reached = [float(v) for v in self.planning_map.tracked_state(next_state)]
        if self.learn == "executed":
            pred = self.planning_map.step(state, control)
            if not pred.ok:
                return  # the planning map cannot say what it expected: nothing to learn
            expected = [float(v) for v in self.planning_map.tracked_state(pred.apex)]
            self.bias = tuple(b + s * ((r - e) - b) for b, s, r, e in zip(self.bias, self.sigma, reached, expected))
            self.commanded = tuple(g - b for g, b in zip(self.goal, self.bias))
            return
        new = []
        for c, g, s, r in zip(self.commanded, self.goal, self.sigma, reached):
            v = c - s * (r - g)
            if not self.last_reachable and abs(v - g) > abs(c - g):
                v = c  # the plan could not reach c: do not wind the target further out
            new.append(v)
        self.commanded = tuple(new)


@dataclass
class JumpLog:
    """A closed-loop run: ``apex[n]`` is the apex before jump n; ``cost[n]`` is eq. (16) after it.

    ``planned_cost[n]`` and ``reachable[n]`` are the controller's ``last_cost`` and
    ``last_reachable`` for jump n (the plan toward the target it was commanded).

    On terrain (``run_jumps(..., terrain=, estimate=, stance_update=)``), per jump:
    ``foot_x`` [m] and ``ground`` [m] (the true touchdown), ``ground_plan`` [m] (the
    ground the flight plan assumed), ``touchdown_cost`` (eq. 16 [%] of the flight plan's
    control re-planned on the planning map from the actual touchdown, i.e. on the true
    ground) and ``updated_cost`` (the same after the update at touchdown; equal to
    ``touchdown_cost`` without one), ``lc1_update`` and ``lc2_update`` [m] (the executed
    ℓ_c1, ℓ_c2), ``band_ok`` (the plan survived the error band, :meth:`ApexController.control_for`;
    True without a band); ``touchdown_cost`` and ``updated_cost`` are taken toward the target the
    controller planned toward (``last_target``: the adapted one of an adaptive controller), ``cost``
    toward the true target;
    ``cost`` and the targets are relative to each jump's true ground; ``apex`` stays in
    world coordinates.  ``update_time`` [s] per jump; ``risers``: landings on a step's riser
    (the ground of such a jump is the contact height on the riser, :mod:`slipkit.terrain`).
    """

    apex: np.ndarray
    controls: np.ndarray
    cost: np.ndarray
    status: list[StepStatus] = field(default_factory=list)
    planned_cost: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reachable: list[bool] = field(default_factory=list)
    foot_x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ground: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ground_plan: np.ndarray = field(default_factory=lambda: np.zeros(0))
    touchdown_cost: np.ndarray = field(default_factory=lambda: np.zeros(0))
    updated_cost: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lc1_update: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lc2_update: np.ndarray = field(default_factory=lambda: np.zeros(0))
    band_ok: list[bool] = field(default_factory=list)
    update_time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    risers: int = 0


def stance_lc2(
    planning_map: TerrainTrackingMap,
    apex: Any,
    control: Any,
    ground: float,
    target: Any,
    n_scan: int = 11,
    iters: int = 24,
) -> tuple[float, float, float]:
    """The in-stance update of Sec. VI-A: ℓ_c2 re-chosen from the actual touchdown.

    Minimises eq. (16) toward ``target`` = (y_des above ``ground``, ẋ_des) over ℓ_c2 alone,
    θ_TD and ℓ_c1 fixed, on ``planning_map`` landing on the true ``ground``.  The touchdown
    state is a function of (apex, θ_TD, ground), so planning from the apex on the true
    ground is planning from the actual touchdown state.  ℓ_c2 acts only after the bottom,
    so executing the jump with the new ℓ_c2 from touchdown on is the same as switching it
    inside stance before the bottom.  Scan of ``n_scan`` values plus the planned one, then
    golden section on the bracket around the best; the planned ℓ_c2 is kept unless a
    strictly cheaper one is found, so the planned cost never gets worse.

    Returns (ℓ_c2, J with the planned ℓ_c2, J with the returned ℓ_c2) [m, %, %].
    """
    n_scan = check_int("n_scan", n_scan, 2, 100_000, "stance_lc2, scan points over l_c2")
    iters = check_int("iters", iters, 0, 1000, "stance_lc2, golden-section steps")
    th, l1, l2 = (float(v) for v in control)
    x, y, dx = (float(v) for v in apex)
    yt, dxt = (float(v) for v in target)
    sy, sdx = (float(v) for v in planning_map.tracked_scales)
    lo, hi = (np.array(b, dtype=float).reshape(-1) for b in planning_map.control_bounds())
    if isinstance(planning_map, SupportsCompiledPlanning):
        return planning_map.stance_lc2((x, y, dx), (th, l1, l2), float(ground), (yt, dxt), int(n_scan), int(iters))

    def cost(v: float) -> float:
        st = planning_map.step((x, y, dx), (th, l1, float(v)), ground=ground)
        if not st.ok:
            return math.inf
        return 100.0 * math.hypot((st.apex[1] - ground - yt) / sy, (st.apex[2] - dxt) / sdx)

    j0 = cost(l2)
    grid = np.linspace(lo[2], hi[2], int(n_scan))
    b = planning_map.step_batch(
        np.tile([x, y, dx], (len(grid), 1)),
        np.column_stack([np.full(len(grid), th), np.full(len(grid), l1), grid]),
        ground=ground,
    )
    a = b.values("apex")
    J = np.where(b.ok, 100.0 * np.hypot((a[:, 1] - ground - yt) / sy, (a[:, 2] - dxt) / sdx), math.inf)
    best, jb = l2, j0
    i = int(np.argmin(J))
    if J[i] < jb:
        best, jb = float(grid[i]), float(J[i])
    if math.isfinite(jb):
        step = grid[1] - grid[0]
        from scipy import optimize  # imported at first use: import slipkit stays light

        r = optimize.minimize_scalar(
            cost,
            bounds=(max(lo[2], best - step), min(hi[2], best + step)),
            method="bounded",
            options=dict(xatol=1e-7, maxiter=iters),
        )
        if r.fun < jb:
            best, jb = float(r.x), float(r.fun)
    return float(best), float(j0), float(jb)


#: points per stance-control axis of the touchdown re-plan's start scan
TOUCHDOWN_SCAN = 7


def touchdown_replan(
    planning_map: TerrainTrackingMap,
    apex: Any,
    control: Any,
    ground: float,
    target: Any,
    n_scan: int = TOUCHDOWN_SCAN,
) -> tuple[np.ndarray, float, float]:
    """The touchdown re-plan (beyond the paper): ℓ_c1 and ℓ_c2 re-chosen from the actual touchdown, θ_TD fixed.

    At the sensed touchdown the flight is over (θ_TD is spent) but the stance has not begun:
    the ℓ_c1 ramp starts at touchdown and ℓ_c2 acts from the bottom on, so both can still be
    chosen, from the actual touchdown state (a function of apex, θ_TD and the true ground).
    Minimises eq. (16) toward ``target`` = (y_des above ``ground``, ẋ_des) over (ℓ_c1, ℓ_c2) on
    ``planning_map`` landing on ``ground``: an ``n_scan`` x ``n_scan`` scan of the stance box
    plus the planned pair, the cheapest start refined by the box Levenberg–Marquardt (20
    iterations at most), one compiled call on a map with terrain planning
    (:class:`~slipkit.maps.SupportsCompiledPlanning`, whose jumps keep the map's bottom-out
    margin; when nothing in the scan is feasible, a three-times finer scan, then that scan
    without the margin; else the scan through ``step_batch``).  The
    planned pair is kept unless a strictly cheaper one is found, so the planned cost never
    gets worse — except where the planned pair fails or lies inside the bottom-out margin
    (e.g. a spring bottom-out on an unexpected drop): then the best safe pair is taken.

    Returns (control executed, J with the planned control (no margin), J with the returned one)
    [-, %, %].

    Parameters
    ----------
    planning_map : TerrainTrackingMap
        The planning map (an active-SLIP map; the compiled path on the approximate maps).
    apex : tuple of float
        The apex (x, y, ẋ) before the touchdown, in world coordinates.
    control : tuple of float
        The flight plan (θ_TD, ℓ_c1, ℓ_c2); θ_TD is kept.
    ground : float
        The ground the touchdown revealed [m].
    target : tuple of float
        (y_des above ``ground``, ẋ_des).
    n_scan : int, optional
        Scan points per stance control, in [2, 65] (default 7).
    """
    n_scan = check_int("n_scan", n_scan, 2, 65, "touchdown_replan, scan points per stance control")
    u = np.array(check_vector("control", control, 3, "the flight plan's (theta_td, lc1, lc2)"))
    a = check_vector("apex", apex, 3, "the apex (x, y, xdot) before the touchdown")
    tgt = check_vector("target", target, 2, "(y_des above the ground, xdot_des)")
    ground = check_vector("ground", ground, 1, "the touchdown ground, m")[0]
    lo, hi = (np.array(b, dtype=float).reshape(-1) for b in planning_map.control_bounds())

    def grid(n: int) -> tuple[np.ndarray, np.ndarray]:
        g1, g2 = np.linspace(lo[1], hi[1], n), np.linspace(lo[2], hi[2], n)
        G = np.stack(np.meshgrid(g1, g2, indexing="ij"), axis=-1).reshape(-1, 2)
        starts = np.ascontiguousarray(np.vstack([u[1:][None, :], G]))
        return starts, np.concatenate([[0], 1 + np.repeat(np.arange(n), n)]).astype(np.int64)

    if isinstance(planning_map, SupportsCompiledPlanning):
        r2 = (REACH_TOL / 100.0) ** 2
        # the cheapest start of the best ℓ_c1 level, refined (the 1 % recovery criterion needs no more)
        opts = LMOptions(20, 1e-10, r2 * 1e-12, 1, r2)
        box = (lo[1:], hi[1:] - lo[1:])
        j0, jb, v = math.inf, math.inf, u[1:]
        R0, ok0 = planning_map.apex_residuals(a, np.ascontiguousarray(u[None, :]), tgt, float(ground))
        j_plan = 100.0 * math.sqrt(float(R0[0] @ R0[0])) if ok0[0] else math.inf  # as planned, no margin
        # tiers: the scan, a scan three times finer (a feasible region narrower than the scan's step, e.g. ℓ_c1
        # near its lower bound after a deep drop), then the same without the bottom-out margin (a plan with a
        # chance beats a certain failure); the planned cost is always the one with the margin
        for k, (n, safe) in enumerate(((n_scan, True), (3 * n_scan, True), (3 * n_scan, False))):
            starts, levels = grid(n)
            prob = planning_map.touchdown_problem(
                a, float(u[0]), float(ground), tgt, max_rows=starts.shape[0], safe=safe
            )
            if k == 0:
                R0, ok0 = prob.residuals(np.ascontiguousarray(u[1:][None, :]))
                j0 = 100.0 * math.sqrt(float(R0[0] @ R0[0])) if ok0[0] else math.inf
            vk, c, found = solve_starts(prob, starts, levels, box, opts)
            if found and math.isfinite(c):
                v, jb = vk, 100.0 * math.sqrt(c)
                break
        if not math.isfinite(j0) and math.isfinite(jb):
            # the planned pair is inside the bottom-out margin (or fails): the safe re-plan, even if dearer
            out = u.copy()
            out[1:] = v
            return out, j_plan, jb
        j0 = j_plan
    else:
        starts, _ = grid(n_scan)
        S = np.tile(np.array(a), (starts.shape[0], 1))
        U = np.column_stack([np.full(starts.shape[0], u[0]), starts])
        b = planning_map.step_batch(S, U, ground=float(ground))
        sy, sdx = (float(w) for w in planning_map.tracked_scales)
        A = b.values("apex")
        J = np.where(b.ok, 100.0 * np.hypot((A[:, 1] - ground - tgt[0]) / sy, (A[:, 2] - tgt[1]) / sdx), math.inf)
        j0 = float(J[0])
        i = int(np.argmin(J))
        v, jb = starts[i], float(J[i])
    out = u.copy()
    if jb < j0:
        out[1:] = v
        return out, j0, jb
    return out, j0, j0


def run_jumps(
    execution_map: TrackingMap,
    controller: ApexController,
    start: Any,
    target: Any,
    n: int,
    terrain: Any = None,
    estimate: Any = None,
    stance_update: bool | str = False,
    band: Any = "auto",
) -> JumpLog:
    """Run ``controller`` for ``n`` jumps toward the constant ``target`` = (y_des, ẋ_des).

    Sequential by nature; stops at the first failed jump.  The inputs are checked
    before the first jump (:class:`~slipkit.errors.ParameterError` naming the argument).

    Terrain (Sec. VI).  With ``terrain`` (a :class:`slipkit.terrain.Piecewise`, the true
    ground), ``estimate`` or ``stance_update`` given, the run is on terrain: the plant lands
    on ``terrain`` (default flat at 0) at the first touchdown of the fall; y_des is the apex
    height above the ground of the jump.  The controller plans in the frame of the ground it
    expects: with ``estimate`` None, the last touchdown ground (before the first jump the
    ground under the start apex x) — every change is unexpected; with an ``estimate``, the
    estimate's landing height for the control (the landing depends on θ_TD: planned once
    with the landing of the previous θ_TD, re-planned once if the planned θ_TD lands on
    another estimated height).

    At the sensed touchdown (``stance_update``): False — the flight plan is executed;
    True or "lc2" — ℓ_c2 is re-chosen from the actual touchdown (:func:`stance_lc2`, the
    paper's Sec. VI-A update); "touchdown" — ℓ_c1 and ℓ_c2 are (:func:`touchdown_replan`,
    beyond the paper; the flight plans then keep the same robust-planning margins,
    ``control_for(..., safe=True)``).  Either update aims at the target the controller planned toward
    (``last_target``: the adapted target of an :class:`AdaptiveApexController`).

    Planning against the terrain estimate's error (``band``, beyond the paper): "auto"
    (default) plans every jump against :func:`slipkit.terrain.band_for` of the estimate
    (±its ``error``; ±ℓ0/2 with no estimate), with the update's controls as the recourse at
    touchdown (see :meth:`ApexController.control_for`), when the controller can (``solver="lm"``
    on a map with terrain planning; else no band); a :class:`slipkit.terrain.Band` gives the
    band (and makes the run a terrain run); None plans on the expected ground only (the paper's
    planner).  Without
    ``terrain``, ``estimate`` or ``stance_update`` the run is the flat-ground run (unchanged).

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
    terrain : Piecewise, optional
        The true terrain.
    estimate : Piecewise, optional
        The terrain the controller plans on (None: the last touchdown ground).
    stance_update : bool or str, optional
        False, True / "lc2" (Sec. VI-A) or "touchdown" (see above).
    band : "auto", Band or None, optional
        The error band every plan must survive (see above).
    """
    from ..terrain import check_terrain

    tracking_map(execution_map, "execution_map", "run_jumps")
    x0 = np.array(check_vector("start", start, None, "initial apex state"))
    scales = np.asarray(execution_map.tracked_scales, dtype=float)
    target = check_vector("target", target, len(scales), "the tracked outputs, e.g. (y_des, xdot_des)")
    tgt = np.array(target)
    n = check_count("n", n)
    terrain = check_terrain("terrain", terrain)
    estimate = check_terrain("estimate", estimate)
    mode = _update_mode(stance_update)
    explicit_band = not (isinstance(band, str) and band == "auto") and band is not None
    if explicit_band:
        from ..terrain import Band

        if not isinstance(band, Band):
            raise ParameterError(f"band = {band!r} must be 'auto', a slipkit.terrain.Band or None")
    if terrain is not None or estimate is not None or mode or explicit_band:
        if x0.size != 3 or len(target) != 2:
            raise ParameterError(
                "terrain runs need an active-SLIP apex start (x, y, xdot) and target (y_des, xdot_des)"
            )
        # a terrain run needs a TerrainTrackingMap (ground=, params.ell0 / .g: the active-SLIP maps); its
        # run-time check is the active-SLIP apex and target above (another map fails at its first use, as before)
        plant = cast(TerrainTrackingMap, execution_map)
        return _run_on_terrain(plant, controller, x0, target, n, terrain, estimate, mode, band)
    apex = [x0]
    ctl, cost, status, planned = [], [], [], []
    reach: list[bool] = []
    for _ in range(n):
        u = controller.control_for(apex[-1], target)
        planned.append(controller.last_cost)
        reach.append(bool(controller.last_reachable))  # control_for always sets it (a bool)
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
    return JumpLog(
        apex=np.array(apex),
        controls=np.array(ctl).reshape(-1, n_u),
        cost=np.array(cost),
        status=status,
        planned_cost=np.array(planned, dtype=float),
        reachable=reach,
    )


#: the controls an update at touchdown re-chooses, by update mode (the recourse of a banded plan)
RECOURSE = {"": (), "lc2": (2,), "touchdown": (1, 2)}


def _update_mode(stance_update: Any) -> str:
    """``run_jumps``' ``stance_update`` as "" (none), "lc2" or "touchdown"."""
    if isinstance(stance_update, (bool, np.bool_)):
        return "lc2" if stance_update else ""
    if isinstance(stance_update, str) and stance_update in ("lc2", "touchdown"):
        return stance_update
    raise ParameterError(f"stance_update = {stance_update!r}; allowed False, True, 'lc2' or 'touchdown'")


def _run_on_terrain(
    plant: TerrainTrackingMap,
    controller: ApexController,
    x0: np.ndarray,
    target: tuple,
    n: int,
    terrain: Any,
    estimate: Any,
    mode: str,
    band: Any,
) -> JumpLog:
    from ..terrain import band_for, flat

    true = terrain if terrain is not None else flat(0.0)
    p = plant.params
    ell0, g = float(p.ell0), float(p.g)
    s0, s1 = (float(v) for v in plant.tracked_scales)
    th_guess = 0.5 * (controller.bounds[0][0] + controller.bounds[0][1])
    # the ground "last touched" before the first jump: the ground under the start apex (the hip)
    h_last = true.height(x0[0])
    # robust planning (a band, the margins) needs the compiled LM planner: "auto" means none on another controller
    robust = getattr(controller, "solver", None) == "lm" and bool(getattr(controller, "_compiled", False))
    if isinstance(band, str):
        band = band_for(estimate, ell0) if robust else None
    recourse = RECOURSE[mode]
    # the touchdown re-plan keeps the map's margins; the flight plan keeps them too, so that the two agree
    safe = mode == "touchdown" and robust
    apex = [x0]
    L: dict[str, list] = {
        k: []
        for k in (
            "ctl",
            "cost",
            "status",
            "planned",
            "reach",
            "foot",
            "ground",
            "gplan",
            "jtd",
            "jup",
            "lc1",
            "lc2",
            "tup",
            "band",
        )
    }
    risers = 0
    for _ in range(n):
        a = apex[-1]
        if estimate is None:
            hp = h_last
        else:
            hp = (
                estimate.height(a[0] - ell0 * math.cos(th_guess))
                if not L["ctl"]
                else estimate.ground_for(a[0], a[1], a[2], L["ctl"][-1][0], ell0, g)
            )
        kw = dict(band=band, recourse=recourse, safe=safe)
        u = controller.control_for((a[0], a[1] - hp, a[2]), target, **kw)
        if estimate is not None:
            h2 = estimate.ground_for(a[0], a[1], a[2], u[0], ell0, g)
            if h2 != hp:
                hp = h2
                u = controller.control_for((a[0], a[1] - hp, a[2]), target, **kw)
        aim = controller.last_target if controller.last_target is not None else np.asarray(target)
        L["band"].append(controller.last_band_ok is not False)
        L["planned"].append(controller.last_cost)
        L["reach"].append(controller.last_reachable)
        L["gplan"].append(hp)
        land = true.landing(a[0], a[1], a[2], u[0], ell0, g)
        if not land.clear:
            L["ctl"].append(u)
            L["status"].append(StepStatus.APEX_BELOW_TOUCHDOWN)
            break
        risers += int(land.tripped)
        h = land.h
        u_exec = np.array(u, dtype=float)
        t0 = time.perf_counter()
        if mode == "lc2":
            lc2, jtd, jup = stance_lc2(controller.planning_map, a, u, h, aim)
            u_exec[2] = lc2
        elif mode == "touchdown":
            u_exec, jtd, jup = touchdown_replan(controller.planning_map, a, u, h, aim)
        else:
            _, jtd, _ = _touchdown_cost(controller.planning_map, a, u, h, aim)
            jup = jtd
        L["tup"].append(time.perf_counter() - t0)
        L["jtd"].append(jtd)
        L["jup"].append(jup)
        L["lc1"].append(u_exec[1])
        L["lc2"].append(u_exec[2])
        L["ctl"].append(u_exec)
        s = plant.step(a, u_exec, ground=h)
        L["status"].append(s.status)
        L["foot"].append(s.foot_x)
        L["ground"].append(h)
        if not s.ok:
            break
        nxt = np.array(s.apex)
        rel = np.array([nxt[0], nxt[1] - h, nxt[2]])
        controller.observe((a[0], a[1] - h, a[2]), u_exec, rel)
        L["cost"].append(apex_cost(rel, target, s0, s0 / s1))
        apex.append(nxt)
        h_last = h
        th_guess = float(u[0])
    f = lambda k: np.array(L[k], dtype=float)  # noqa: E731
    return JumpLog(
        apex=np.array(apex),
        controls=np.array(L["ctl"]).reshape(-1, 3),
        cost=f("cost"),
        status=L["status"],
        planned_cost=f("planned"),
        reachable=L["reach"],
        foot_x=f("foot"),
        ground=f("ground"),
        ground_plan=f("gplan"),
        touchdown_cost=f("jtd"),
        updated_cost=f("jup"),
        lc1_update=f("lc1"),
        lc2_update=f("lc2"),
        band_ok=L["band"],
        update_time=f("tup"),
        risers=risers,
    )


def _touchdown_cost(
    planning_map: TerrainTrackingMap, apex: Any, u: Any, h: float, target: Any
) -> tuple[float, float, float]:
    """(ℓ_c2, J, J): eq. (16) of the planned control on the planning map from the actual touchdown (no update)."""
    sy, sdx = (float(v) for v in planning_map.tracked_scales)
    st = planning_map.step(tuple(float(v) for v in apex), tuple(float(v) for v in u), ground=h)
    j = 100.0 * math.hypot((st.apex[1] - h - target[0]) / sy, (st.apex[2] - target[1]) / sdx) if st.ok else math.inf
    return float(u[2]), j, j


def _levels(cands: np.ndarray) -> np.ndarray:
    """Start labels for the multi-start solve: the index of each start's ℓ_c1 value (0 if one control)."""
    if cands.shape[1] < 2:
        return np.zeros(len(cands), dtype=np.int64)
    return np.unique(np.round(cands[:, 1], 12), return_inverse=True)[1].astype(np.int64).reshape(-1)
