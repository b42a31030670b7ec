"""Foothold planning for the active SLIP (Piovan & Byl 2016 Sec. V-C, eq. 19; Sec. VI-C, Fig. 21).

:class:`FootholdPlanner` minimises eq. (19) over N jumps of (θ_TD, ℓ_c1, ℓ_c2),

    J_N^f = Σ d_i² + w_y Σ (y_i - h_i - y_des)² + w_ẋ (ẋ_N - ẋ_{N-1})²,

by box-constrained least squares, receding horizon: only the first jump is executed,
and the next plan starts from the previous one shifted by a jump (the last jump's
control repeated).  d_i is the distance of jump i's foothold to the desired foothold
it aims at; the foothold is the first touchdown on the terrain (docs/paper-notes.md's
corrected formula x_f = x_a + ẋ_a √(2(y_a - h - ℓ0 sin θ_TD)/g) - ℓ0 cos θ_TD on the
ground h reached, :mod:`slipkit.terrain`), y_i - h_i the apex height above the
ground of jump i.  With N = 1, ẋ_{N-1} is the current apex speed.

Which foothold a jump aims at: ``skip=False`` (Fig. 17) — jump i aims at the next
desired foothold after the one the previous jump aimed at; ``skip=True`` (Fig. 21) —
at the nearest desired foothold after that one (so footholds may be skipped, never
revisited).  The aimed index is fixed by the rollout, so with ``skip=True`` the cost is
piecewise smooth.

Optimiser (not given by the paper beyond "a least-square algorithm"): projected
Levenberg–Marquardt in the control box scaled to the unit cube, forward-difference
Jacobian (step 1e-6 of the box), Marquardt's diagonal damping floored at 1e-3 of its
largest entry (a direction the map is flat in must still be damped), the damping multiplied by 4 on a rejected step and
divided by 3 on an accepted one, stopping when the relative cost decrease falls below ``ftol``
(1e-5), the cost below ``atol`` or after ``max_iter`` iterations.  (An active set at the box
faces, ``active_set``, is available but off: it cut the iterations by a third but from some starts
converged to a worse local minimum than the clipped steps, and from cold starts it settled in a
far basin in about one 100-jump run in ten at N = 6, missing footholds by metres.)  Start: the
shifted previous plan; when it fails at a later jump, the same plan up to that jump and a
greedy tail from the apex it reached (refined with three times the iterations); for the first
plan, or when neither is feasible, the two cheapest of the shifted plan,
a greedy sequence (each jump the scanned control best for that jump alone) and a
scan of constant sequences (7 θ_TD x 3 x 3 interior ℓ_c values), each refined with three times
the iterations, the better plan kept.  On a map with compiled rollouts
(:class:`~slipkit.maps.SupportsCompiledSequencePlanning`: the approximate maps and the exact map)
the whole least squares is one compiled call (the map's ``sequence_problem`` solved by
:func:`slipkit.control._kernels.solve_box`, the same algorithm as :func:`lm_box`), whose rows
roll out the jumps a Jacobian row shares with its base point once
(:func:`slipkit.control._kernels.make_sequence_rows`); any other map is rolled out with
``step_batch(..., ground=)`` per jump for all candidates at once.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..maps import StepStatus, SupportsCompiledSequencePlanning, TerrainTrackingMap
from ..terrain import Piecewise, check_terrain, flat
from ._common import check_count, check_series, check_vector, control_box, terrain_map
from ._kernels import FAIL_RES, FD_STEP, aim, solve_box
from .options import LMOptions, options_from

__all__ = ["FootholdPlanner", "FootholdLog", "run_footholds"]


def _check_weight(name: str, w: Any) -> float:
    v = check_vector(name, w, 1, "eq. (19) weight")[0]
    if v < 0.0:
        raise ParameterError(f"{name} = {v:g} must be >= 0 (eq. 19 weight; the paper uses values in [0, 1])")
    return v


class FootholdPlanner:
    """Receding-horizon foothold planner minimising eq. (19) on ``planning_map`` (see the module).

    Parameters
    ----------
    planning_map : ReturnMap
        An active-SLIP map with ``ground=`` (``AslipApproxMap`` "paper"/"improved" and
        ``AslipExactMap`` use compiled rollouts; any other map ``step_batch``).
    horizon : int
        N >= 1 jumps planned.
    w_y, w_xd : float
        Weights of the apex-height and final-speed terms (>= 0).
    skip : bool
        Let a jump aim at any desired foothold not yet used (Fig. 21).
    max_iter : int
        Levenberg–Marquardt iterations per plan, >= 1 (default 30; a cold start gets three
        times as many): a shortcut for ``lm.max_iter``.
    ftol : float
        Relative cost decrease below which the iteration stops, >= 0 (default 1e-5): ``lm.ftol``.
    atol : float
        Cost J_N^f [m²] below which the iteration stops, >= 0 (default 1e-10: 10 µm): ``lm.atol``.
    theta_bounds : tuple of float, optional
        θ_TD bounds [rad]; default the map's box ([90°, 135°]).
    lm : LMOptions, optional
        The three as one record (default ``LMOptions(30, 1e-5, 1e-10)``); give it or the
        shortcuts, not both.
    """

    #: the least squares' settings when neither ``lm`` nor its shortcuts are given
    DEFAULT_LM = LMOptions(max_iter=30, ftol=1e-5, atol=1e-10)
    #: the active set at the box faces in the refinements from the shifted plan (off: see the module) and the
    #: repair of a shifted plan that fails at a later jump (on; off, with ``ftol`` 1e-6, is the earlier planner
    #: that ``benchmarks/bench_planning.py`` compares with)
    active_set = False
    repair = True

    def __init__(
        self,
        planning_map: TerrainTrackingMap,
        horizon: int = 1,
        w_y: float = 0.8,
        w_xd: float = 1.0,
        skip: bool = False,
        max_iter: int | None = None,
        ftol: float | None = None,
        atol: float | None = None,
        theta_bounds: tuple[float, float] | None = None,
        *,
        lm: LMOptions | None = None,
    ) -> None:
        self.planning_map = terrain_map(planning_map, "planning_map", "FootholdPlanner")
        if isinstance(horizon, (bool, np.bool_)) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
            raise ParameterError(f"horizon = {horizon!r} must be an integer >= 1 (jumps planned)")
        if not isinstance(skip, (bool, np.bool_)):
            raise ParameterError(f"skip = {skip!r} must be True or False")
        self.lm = options_from("lm", lm, LMOptions, self.DEFAULT_LM, max_iter=max_iter, ftol=ftol, atol=atol)
        self.horizon = int(horizon)
        self.w_y = _check_weight("w_y", w_y)
        self.w_xd = _check_weight("w_xd", w_xd)
        self.skip = bool(skip)
        self.max_iter = self.lm.max_iter
        self.ftol = self.lm.ftol
        self.atol = self.lm.atol
        lo, hi = control_box(planning_map, theta_bounds)
        self._lo, self._hi = lo, hi
        N = self.horizon
        self._LO, self._HI = np.tile(lo, N), np.tile(hi, N)
        self._W = self._HI - self._LO
        p = planning_map.params
        self._ell0, self._g = float(p.ell0), float(p.g)
        self._compiled = isinstance(planning_map, SupportsCompiledSequencePlanning)
        self._warm: np.ndarray | None = None
        self.last_cost: float | None = None
        self.last_iterations = 0
        # constant sequences for the cold start
        # interior values of ℓ_c (the box corners sit against failure boundaries)
        ax = [
            np.linspace(lo[0], hi[0], 7),
            np.linspace(0.6 * lo[1], 0.6 * hi[1], 3),
            np.linspace(0.6 * lo[2], 0.6 * hi[2], 3),
        ]
        self._scan = np.stack(np.meshgrid(*ax, indexing="ij"), axis=-1).reshape(-1, 3)

    def reset(self) -> None:
        """Forget the warm start."""
        self._warm = None

    # -- residuals ---------------------------------------------------------------------
    def residuals(
        self,
        state: Any,
        U: np.ndarray,
        footholds: np.ndarray,
        j_prev: int,
        y_des: float,
        terrain: Piecewise,
        horizon: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(R, nfail): eq. (19) residual rows (B, 2N + 1) of control sequences U (B, N, 3) or (B, 3N).

        ``nfail[b]`` is the first failing jump of row b (N: none).  Σ R[b]² is J_N^f.  After the
        call ``last_ends`` (B, 4) holds each row's last apex reached and last aimed foothold index.
        """
        N = self.horizon if horizon is None else int(horizon)
        U = np.ascontiguousarray(np.asarray(U, dtype=float).reshape(-1, 3 * N))
        B = U.shape[0]
        x0, y0, dx0 = (float(v) for v in state)
        if self._compiled:
            R, nfail, XE = self.planning_map.sequence_residuals(
                (x0, y0, dx0), U, N, terrain, footholds, int(j_prev), self.skip, float(y_des), self.w_y, self.w_xd
            )
            self.last_ends = XE
            return R, nfail
        R = np.empty((B, 2 * N + 1))
        nfail = np.empty(B, dtype=np.int64)
        XE = np.empty((B, 4))
        self.last_ends = XE
        sw_y, sw_xd = math.sqrt(self.w_y), math.sqrt(self.w_xd)
        return self._residuals_py(x0, y0, dx0, U, N, footholds, j_prev, y_des, terrain, R, nfail, XE, sw_y, sw_xd)

    def _residuals_py(
        self,
        x0: float,
        y0: float,
        dx0: float,
        U: np.ndarray,
        N: int,
        F: np.ndarray,
        j_prev: int,
        y_des: float,
        terrain: Piecewise,
        R: np.ndarray,
        nfail: np.ndarray,
        XE: np.ndarray,
        sw_y: float,
        sw_xd: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        B = U.shape[0]
        S = np.tile([x0, y0, dx0], (B, 1))
        alive = np.ones(B, dtype=bool)
        nfail[:] = N
        jp = np.full(B, int(j_prev))
        dx_last = np.full(B, dx0)
        dx_before = np.full(B, dx0)
        R[:] = FAIL_RES
        for i in range(N):
            Ui = U[:, 3 * i : 3 * i + 3]
            hs = np.zeros(B)
            for b in np.flatnonzero(alive):
                land = terrain.landing(S[b, 0], S[b, 1], S[b, 2], Ui[b, 0], self._ell0, self._g)
                if not land.clear:
                    alive[b] = False
                    nfail[b] = i
                hs[b] = land.h
            idx = np.flatnonzero(alive)
            if idx.size:
                res = self.planning_map.step_batch(S[idx], Ui[idx], ground=hs[idx])
                ap, ft, ok = res.values("apex"), res.values("foot_x"), res.ok
                for k, b in enumerate(idx):
                    if not ok[k]:
                        alive[b] = False
                        nfail[b] = i
                        continue
                    j = int(aim(F, int(jp[b]), float(ft[k]), self.skip))
                    jp[b] = j
                    R[b, i] = ft[k] - F[j]
                    R[b, N + i] = sw_y * (ap[k, 1] - hs[b] - y_des)
                    dx_before[b], dx_last[b] = dx_last[b], ap[k, 2]
                    S[b] = ap[k]
        R[alive, 2 * N] = sw_xd * (dx_last[alive] - dx_before[alive])
        XE[:, :3] = S
        XE[:, 3] = jp
        return R, nfail

    # -- planning ------------------------------------------------------------------------
    def plan(
        self, state: Any, footholds: Any, j_prev: int = -1, y_des: float = 1.4, terrain: Piecewise | None = None
    ) -> np.ndarray:
        """The planned (N, 3) control sequence from apex ``state`` (sets ``last_cost`` = J_N^f [m²]).

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ), world coordinates.
        footholds : array_like
            Desired footholds [m], increasing.
        j_prev : int
            Index of the foothold the last executed jump aimed at (-1: none yet).
        y_des : float
            Desired apex height above the terrain [m].
        terrain : Piecewise, optional
            The terrain the plan assumes (default flat at 0).
        """
        st = np.array(check_vector("state", state, 3, "current apex (x, y, xdot)"))
        F = np.ascontiguousarray(check_series("footholds", footholds, "desired footholds, m"))
        if F.size == 0:
            raise ParameterError("footholds is empty (desired footholds, m)")
        if F.size > 1 and not np.all(np.diff(F) > 0):
            raise ParameterError("footholds must increase strictly (desired footholds, m)")
        y_des = check_vector("y_des", y_des, 1, "desired apex height above the terrain, m")[0]
        terrain = check_terrain("terrain", terrain) or flat(0.0)
        jp = int(j_prev)
        N = self.horizon
        starts = []
        repaired = False
        if self._warm is not None:
            starts.append(np.concatenate([self._warm[3:], self._warm[-3:]]))
        if starts:
            cands = np.vstack(starts)
            R, nf = self.residuals(st, cands, F, jp, y_des, terrain)
            if self.repair and 0 < nf[0] < N:
                # the shifted plan fails at a later jump: keep its jumps up to there and re-choose the rest
                # greedily from the apex it reached; a feasible repair is a warm start like the shifted plan
                f, end = int(nf[0]), self.last_ends[0].copy()
                tail = self._greedy(end[:3], F, int(end[3]), y_des, terrain, N - f)
                rep = np.concatenate([starts[0][: 3 * f], tail])
                R1, nf1 = self.residuals(st, rep[None], F, jp, y_des, terrain)
                if nf1[0] == N:
                    starts, cands, R, nf = [rep], rep[None], R1, nf1
                    repaired = True
        if not starts or nf[0] < N:
            # no warm start, or the shifted plan fails: add the greedy start and the constant scan
            cands = np.vstack(starts + [self._greedy(st, F, jp, y_des, terrain), np.tile(self._scan, (1, N))])
            R, nf = self.residuals(st, cands, F, jp, y_des, terrain)
        J = np.einsum("ij,ij->i", R, R)
        cold = self._warm is None or nf[0] < N
        order = np.argsort(J, kind="stable")
        u, cost = None, math.inf
        for b in order[:2] if cold else order[:1]:
            # cold: refine the two best starts with three times the iterations, keep the better plan; a repaired
            # shifted plan: the one start, with three times the iterations
            far = cold or repaired
            n_it = 3 * self.max_iter if far else self.max_iter
            # the active set (if on) only from the shifted plan: from a far start it settled in a far basin
            ub, cb = self._lm(st, cands[b], R[b], J[b], nf[b], F, jp, y_des, terrain, n_it, self.active_set and not far)
            if cb < cost:
                u, cost = ub, cb
        assert u is not None  # order is never empty and a plan's cost is finite (a failed jump: FAIL_RES)
        self._warm = u
        self.last_cost = float(cost)
        return u.reshape(N, 3)

    def _greedy(
        self, st: np.ndarray, F: np.ndarray, jp: int, y_des: float, terrain: Piecewise, jumps: int | None = None
    ) -> np.ndarray:
        """A start built jump by jump (``jumps``, default N): each jump the scanned control best for that jump
        alone (eq. 19, N = 1)."""
        seq: list[np.ndarray] = []
        n = self.horizon if jumps is None else int(jumps)
        s, j = np.array(st, dtype=float), int(jp)
        for _ in range(n):
            R, nf = self.residuals(s, self._scan, F, j, y_des, terrain, horizon=1)
            J = np.einsum("ij,ij->i", R, R)
            b = int(np.argmin(J))
            seq.append(self._scan[b])
            if nf[b] < 1:
                seq.extend([self._scan[b]] * (n - len(seq)))
                break
            s, j = self.last_ends[b, :3].copy(), int(self.last_ends[b, 3])
        return np.concatenate(seq)

    def _lm(
        self,
        st: np.ndarray,
        u0: np.ndarray,
        r0: np.ndarray,
        c0: float,
        nf0: int,
        F: np.ndarray,
        jp: int,
        y_des: float,
        terrain: Piecewise,
        max_iter: int,
        active_set: bool = False,
    ) -> tuple[np.ndarray, float]:
        if self._compiled:
            prob = self.planning_map.sequence_problem(
                st, self.horizon, terrain, F, jp, self.skip, y_des, self.w_y, self.w_xd
            )
            opts = self.lm if max_iter == self.lm.max_iter else self.lm._replace(max_iter=max_iter)
            u, cost, it = solve_box(prob, u0, c0, (self._LO, self._W), opts, active_set=active_set)
            self.last_iterations = it
            return u, cost
        u, cost, it = lm_box(
            lambda U: self.residuals(st, U, F, jp, y_des, terrain),
            u0,
            self._LO,
            self._W,
            float(c0),
            max_iter,
            self.ftol,
            self.atol,
            active_set=active_set,
        )
        self.last_iterations = it
        return u, cost

    def control_for(
        self, state: Any, footholds: Any, j_prev: int = -1, y_des: float = 1.4, terrain: Piecewise | None = None
    ) -> np.ndarray:
        """The first control of :meth:`plan`.

        Parameters
        ----------
        state : tuple of float
            Current apex (x, y, ẋ).
        footholds : array_like
            Desired footholds [m], increasing.
        j_prev : int
            Index of the foothold the last executed jump aimed at (-1: none yet).
        y_des : float
            Desired apex height above the terrain [m].
        terrain : Piecewise, optional
            The terrain the plan assumes (default flat at 0).
        """
        return self.plan(state, footholds, j_prev, y_des, terrain)[0].copy()


def lm_box(
    resid: Any,
    u0: np.ndarray,
    LO: np.ndarray,
    W: np.ndarray,
    c0: float,
    max_iter: int,
    ftol: float,
    atol: float,
    active_set: bool = False,
) -> tuple[np.ndarray, float, int]:
    """Projected Levenberg–Marquardt on the box [LO, LO + W], scaled to the unit cube.

    ``resid(U)`` returns (R, nfail) for rows of controls U (B, n): residual rows and a
    failure pattern per row (rows whose pattern differs from the base row get no slope).
    One call evaluates the point and its n forward-difference perturbations.  Returns
    (u, cost, iterations); cost = Σ r².  ``active_set``: a variable on a face of the box
    whose gradient points out of it is held there for the iteration and the step solved
    for the others (see :func:`slipkit.control._kernels.make_box_lm`); when all are held
    the point is stationary on the box and the iteration stops.
    """
    n = LO.size
    z = np.clip((np.asarray(u0, dtype=float) - LO) / W, 0.0, 1.0)
    cost = float(c0)
    lam = 1e-4
    it = 0
    idx = np.arange(n)
    while it < max_iter and cost >= atol:
        it += 1
        Z = np.repeat(z[None, :], n + 1, axis=0)
        h = np.where(z + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
        Z[1 + idx, idx] += h
        R, nfs = resid(LO + Z * W)
        r, nf = R[0], nfs[0]
        cost = float(r @ r)
        Jm = (R[1:] - r).T / h
        Jm[:, nfs[1:] != nf] = 0.0  # a perturbation that changes the failure pattern: no slope
        g = Jm.T @ r
        A = Jm.T @ Jm
        dA = np.diag(A)
        # Marquardt scaling with a floor: a nearly flat direction (ℓ_c2 held by the rate limit)
        # must still be damped, or its tiny gradient sends the step to the box edge
        D = np.diag(np.maximum(dA, 1e-3 * max(float(dA.max()), 1e-300)))
        held = ((z <= 0.0) & (g > 0.0)) | ((z >= 1.0) & (g < 0.0)) if active_set else np.zeros(n, dtype=bool)
        if held.all():
            break
        accepted = False
        rel = 0.0
        while lam < 1e10:
            M = A + lam * D
            rhs = -g
            if held.any():
                M[held, :] = 0.0
                M[:, held] = 0.0
                M[held, held] = 1.0
                rhs = np.where(held, 0.0, rhs)
            try:
                dz = np.linalg.solve(M, rhs)
            except np.linalg.LinAlgError:
                lam *= 4.0
                continue
            zn = np.clip(z + dz, 0.0, 1.0)
            Rn, _ = resid((LO + zn * W)[None, :])
            cn = float(Rn[0] @ Rn[0])
            if cn < cost:
                accepted = True
                rel = (cost - cn) / max(cost, 1e-300)
                z, cost = zn, cn
                lam = max(lam / 3.0, 1e-12)
                break
            lam *= 4.0
        if not accepted or rel < ftol or cost < atol:
            break
    return LO + z * W, cost, it


@dataclass
class FootholdLog:
    """A foothold run: ``apex[n]`` before jump n; per jump ``foot_x``, ``aimed`` (index), ``error``
    (``|foot_x - footholds[aimed]|`` [m]), ``ground`` [m], ``plan_time`` [s], ``planned_cost`` (J_N^f [m²]);
    ``risers``: landings on a step's riser (:mod:`slipkit.terrain`)."""

    apex: np.ndarray
    controls: np.ndarray
    foot_x: np.ndarray
    aimed: np.ndarray
    error: np.ndarray
    ground: np.ndarray
    plan_time: np.ndarray
    planned_cost: np.ndarray
    status: list[StepStatus] = field(default_factory=list)
    risers: int = 0


def run_footholds(
    plant_map: TerrainTrackingMap,
    planner: FootholdPlanner,
    start: Any,
    footholds: Any,
    y_des: float,
    n_jumps: int,
    terrain: Piecewise | None = None,
) -> FootholdLog:
    """Hop ``n_jumps`` jumps on the desired ``footholds`` with ``planner`` (receding horizon).

    The planner knows the terrain (``terrain``, default flat at 0); the plant lands on it
    (first touchdown, :mod:`slipkit.terrain`).  Stops at the first failed jump (status in
    the log; an apex too low to place the leg is APEX_BELOW_TOUCHDOWN).  A jump's error is the
    distance to the foothold it aimed at (see :class:`FootholdPlanner`'s module).

    Parameters
    ----------
    plant_map : ReturnMap
        The plant (Sec. VI: the exact map with saturation).
    planner : FootholdPlanner
        The planner.
    start : tuple of float
        Initial apex (x, y, ẋ).
    footholds : array_like
        Desired footholds [m], increasing; at least ``n_jumps`` + horizon of them are useful.
    y_des : float
        Desired apex height above the terrain [m].
    n_jumps : int
        Jumps to run.
    terrain : Piecewise, optional
        The terrain.
    """
    if not isinstance(planner, FootholdPlanner):
        raise ParameterError(f"planner = {planner!r} is not a FootholdPlanner")
    terrain_map(plant_map, "plant_map", "run_footholds")
    x = np.array(check_vector("start", start, 3, "initial apex (x, y, xdot)"))
    F = np.ascontiguousarray(check_series("footholds", footholds, "desired footholds, m"))
    if F.size == 0 or (F.size > 1 and not np.all(np.diff(F) > 0)):
        raise ParameterError("footholds must be a non-empty, strictly increasing array (m)")
    y_des = check_vector("y_des", y_des, 1, "desired apex height above the terrain, m")[0]
    n = check_count("n_jumps", n_jumps)
    terrain = check_terrain("terrain", terrain) or flat(0.0)
    p = plant_map.params
    planner.reset()
    apex = [x]
    ctl, foot, aimed, err, gr, pt, pc, status = [], [], [], [], [], [], [], []
    jp = -1
    risers = 0
    for _ in range(n):
        t0 = time.perf_counter()
        u = planner.control_for(apex[-1], F, jp, y_des, terrain)
        pt.append(time.perf_counter() - t0)
        pc.append(planner.last_cost)
        ctl.append(u)
        land = terrain.landing(apex[-1][0], apex[-1][1], apex[-1][2], u[0], p.ell0, p.g)
        if not land.clear:
            status.append(StepStatus.APEX_BELOW_TOUCHDOWN)
            break
        risers += int(land.tripped)
        s = plant_map.step(apex[-1], u, ground=land.h)
        status.append(s.status)
        if not s.ok:
            break
        j = int(aim(F, jp, float(s.foot_x), planner.skip))
        jp = j
        foot.append(s.foot_x)
        aimed.append(j)
        err.append(abs(s.foot_x - F[j]))
        gr.append(land.h)
        apex.append(np.array(s.apex))
    return FootholdLog(
        apex=np.array(apex),
        controls=np.array(ctl).reshape(-1, 3),
        foot_x=np.array(foot),
        aimed=np.array(aimed, dtype=int),
        error=np.array(err),
        ground=np.array(gr),
        plan_time=np.array(pt),
        planned_cost=np.array(pc, dtype=float),
        status=status,
        risers=risers,
    )
