"""Compiled planning machinery shared by every model (private; the terrain and planning work).

Model-independent pieces of the planning path, compiled once, used by the
controllers of :mod:`slipkit.control` and by the models' compiled planning
rollouts (a model package imports these; nothing here imports a model):

* :data:`FAIL_RES` — the residual a failed planned jump gets (10 m, or 10 in the
  dimensionless eq. 16 residuals), so a failing candidate costs more than any
  feasible one a planner sees;
* :func:`aim` — which desired foothold a foot at x_f is scored against (eq. 19);
* :func:`landing` — the first touchdown of a ballistic fall on a piecewise-constant
  terrain (the algorithm of :meth:`slipkit.terrain.Piecewise.landing`);
* :func:`make_box_lm` and :func:`make_start_solve` — factories that compile, for a
  model's residual-rows kernel ``rows(U, args, R, ok)``, the projected
  Levenberg–Marquardt of :func:`slipkit.control.footholds.lm_box` and a multi-start
  solve on top of it (the pattern of :func:`slipkit.integrate.roots.make_illinois`).
  ``rows`` fills the residual rows ``R`` (B, m) and a failure code per row ``ok``
  (B,) for control rows ``U`` (B, n); rows whose code differs from the base row's
  give no slope.  Their settings are one :class:`slipkit.control.options.LMOptions`.
* :func:`make_sequence_rows` — a factory that compiles eq. (19)'s residual rows over a
  horizon for a model's one-jump kernel, sharing the rollout of the controls a row has in
  common with row 0 (the base point of a forward-difference Jacobian).
* :func:`solve_starts` and :func:`solve_box` — the controllers' entry points: the
  optimiser for a map's :class:`slipkit.maps.ResidualProblem` (its compiled ``rows``
  and their argument record), compiled once per ``rows`` kernel and kept.

Numba's disk cache and factories.  numba keys a cached closure on a pickle of the
objects it closes over, and a compiled function pickles with a random per-process
identity: a closure over one would never be read back from the cache (every process
recompiled the optimisers, ~47 s).  :func:`slipkit._stable_identity.stable_identity` gives the
closures, ``rows`` and what they call an identity derived from their qualified names, code
and closed-over values, so the optimisers are cached like any kernel.  That is safe because the cache folder is keyed by
the kernel sources (:mod:`slipkit._numba_cache`): a changed kernel starts a fresh cache.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from .._stable_identity import stable_identity

__all__ = [
    "FAIL_RES",
    "FD_STEP",
    "LAND_OK",
    "LAND_TRIPPED",
    "LAND_NOT_CLEAR",
    "aim",
    "landing",
    "make_box_lm",
    "make_start_solve",
    "make_sequence_rows",
    "solve_starts",
    "solve_box",
]

#: residual of a failed planned jump (and of every later jump of its sequence)
FAIL_RES = 10.0
#: forward-difference step of the Jacobians, as a fraction of the control box
FD_STEP = 1e-6
LAND_OK = 0
LAND_TRIPPED = 1
LAND_NOT_CLEAR = 2


@njit(cache=True, error_model="numpy")
def aim(F, j_prev, xf, skip):
    """Index of the desired foothold (in increasing ``F``) a foot at ``xf`` is scored against.

    Without ``skip``: the one after ``j_prev``; with ``skip``: the nearest one after
    ``j_prev`` (footholds may be skipped, never revisited).  The last foothold once
    they run out.
    """
    n = F.shape[0]
    j = j_prev + 1
    if j >= n:
        return n - 1
    if not skip:
        return j
    k = np.searchsorted(F, xf)
    if k <= j:
        return j
    if k >= n:
        return n - 1
    return k if abs(F[k] - xf) < abs(F[k - 1] - xf) else k - 1


@njit(cache=True, error_model="numpy")
def landing(x_a, y_a, dx_a, th, ell0, g, edges, heights):
    """(code, h, x_foot) of the first touchdown of the fall from apex (x_a, y_a, ẋ_a) with leg angle θ_TD.

    ``code``: LAND_OK; LAND_TRIPPED (the foot met a riser; ``h`` is the contact height
    on its face, a valid landing); LAND_NOT_CLEAR (the foot starts below the ground).
    """
    c = ell0 * math.cos(th)
    s = ell0 * math.sin(th)
    y0 = y_a - s
    xf0 = x_a - c
    i0 = np.searchsorted(edges, xf0, side="right")
    i = i0
    n = edges.shape[0]
    t_in = 0.0
    while True:
        h = heights[i]
        if y0 - 0.5 * g * t_in * t_in <= h:
            if i == i0:
                return LAND_NOT_CLEAR, h, xf0
            return LAND_TRIPPED, y0 - 0.5 * g * t_in * t_in, xf0 + dx_a * t_in
        t = math.sqrt(2.0 * (y0 - h) / g)
        if i >= n or dx_a <= 0.0:
            return LAND_OK, h, xf0 + dx_a * t
        t_out = (edges[i] - xf0) / dx_a
        if t <= t_out:
            return LAND_OK, h, xf0 + dx_a * t
        t_in = t_out
        i += 1


@njit(cache=True, error_model="numpy")
def _spd_solve(M, b, out):
    """Solve M x = b for a symmetric positive-definite M (Cholesky) into ``out``; False if M is not SPD."""
    n = b.shape[0]
    L = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * out[k]
        out[i] = s / L[i, i]
    return True


def make_box_lm(rows, active_set=False):
    """Compile the projected Levenberg–Marquardt of ``lm_box`` for the residual kernel ``rows``.

    The returned ``lm(u0, LO, W, args, m, c0, opts) -> (u, cost, iterations)`` (``opts`` an
    :class:`~slipkit.control.options.LMOptions`: ``max_iter``, ``ftol``, ``atol``)
    minimises Σ r² (``m`` residuals) over the box [LO, LO + W] scaled to the unit cube,
    from ``u0`` whose cost is ``c0``: forward-difference Jacobian (step :data:`FD_STEP`
    of the box, pointing inwards at the upper face), Marquardt's diagonal damping floored
    at 1e-3 of its largest entry, damping x4 on a rejected step and /3 on an accepted one;
    stops when the relative decrease falls below ``ftol``, the cost below ``atol`` or after
    ``max_iter`` iterations.  The same algorithm as
    :func:`slipkit.control.footholds.lm_box` (which calls ``rows`` from Python).

    ``active_set`` (a compile-time constant of the closure): a variable on a face of the box
    whose gradient points out of the box is held there for the iteration (its row and column
    of the damped normal equations replaced by the identity, its step 0) and the step is solved
    for the others, instead of solving for all and clipping.  Clipping a coupled step at the
    box bends it away from the descent direction the damping was tuned for, so with bounds
    active the clipped iteration crawls (eq. 19's plans hold ℓ_c1 at its limit on most jumps).
    When every variable is held, the point is stationary on the box and the iteration stops.
    """

    @njit(cache=True, error_model="numpy")
    def lm(u0, LO, W, args, m, c0, opts):
        max_iter = opts.max_iter
        ftol = opts.ftol
        atol = opts.atol
        n = LO.shape[0]
        z = np.empty(n)
        for k in range(n):
            z[k] = min(1.0, max(0.0, (u0[k] - LO[k]) / W[k]))
        cost = c0
        lam = 1e-4
        it = 0
        U = np.empty((n + 1, n))
        R = np.empty((n + 1, m))
        ok = np.empty(n + 1, dtype=np.int64)
        Ut = np.empty((1, n))
        Rt = np.empty((1, m))
        okt = np.empty(1, dtype=np.int64)
        h = np.empty(n)
        Jm = np.empty((m, n))
        g = np.empty(n)
        A = np.empty((n, n))
        M = np.empty((n, n))
        D = np.empty(n)
        dz = np.empty(n)
        zn = np.empty(n)
        held = np.zeros(n, dtype=np.bool_)
        rhs = np.empty(n)
        while it < max_iter and cost >= atol:
            it += 1
            for k in range(n):
                h[k] = FD_STEP if z[k] + FD_STEP <= 1.0 else -FD_STEP
            for i in range(n + 1):
                for k in range(n):
                    U[i, k] = LO[k] + z[k] * W[k]
            for k in range(n):
                U[1 + k, k] = LO[k] + (z[k] + h[k]) * W[k]
            rows(U, args, R, ok)
            cost = 0.0
            for j in range(m):
                cost += R[0, j] * R[0, j]
            for k in range(n):
                same = ok[1 + k] == ok[0]
                for j in range(m):
                    Jm[j, k] = (R[1 + k, j] - R[0, j]) / h[k] if same else 0.0
            dmax = 0.0
            for a in range(n):
                s = 0.0
                for j in range(m):
                    s += Jm[j, a] * R[0, j]
                g[a] = s
                for b in range(n):
                    s = 0.0
                    for j in range(m):
                        s += Jm[j, a] * Jm[j, b]
                    A[a, b] = s
                dmax = max(dmax, A[a, a])
            floor = 1e-3 * max(dmax, 1e-300)
            for a in range(n):
                D[a] = max(A[a, a], floor)
            n_free = n
            if active_set:
                for a in range(n):
                    held[a] = (z[a] <= 0.0 and g[a] > 0.0) or (z[a] >= 1.0 and g[a] < 0.0)
                    if held[a]:
                        n_free -= 1
                if n_free == 0:
                    break
            accepted = False
            rel = 0.0
            while lam < 1e10:
                for a in range(n):
                    for b in range(n):
                        M[a, b] = A[a, b]
                    M[a, a] += lam * D[a]
                    rhs[a] = -g[a]
                if active_set and n_free < n:
                    for a in range(n):
                        if held[a]:
                            for b in range(n):
                                M[a, b] = 0.0
                                M[b, a] = 0.0
                            M[a, a] = 1.0
                            rhs[a] = 0.0
                good = _spd_solve(M, rhs, dz)
                if not good:
                    lam *= 4.0
                    continue
                for k in range(n):
                    zn[k] = min(1.0, max(0.0, z[k] + dz[k]))
                    Ut[0, k] = LO[k] + zn[k] * W[k]
                rows(Ut, args, Rt, okt)
                cn = 0.0
                for j in range(m):
                    cn += Rt[0, j] * Rt[0, j]
                if cn < cost:
                    accepted = True
                    rel = (cost - cn) / max(cost, 1e-300)
                    for k in range(n):
                        z[k] = zn[k]
                    cost = cn
                    lam = max(lam / 3.0, 1e-12)
                    break
                lam *= 4.0
            if not accepted or rel < ftol or cost < atol:
                break
        u = np.empty(n)
        for k in range(n):
            u[k] = LO[k] + z[k] * W[k]
        return u, cost, it

    return stable_identity(lm)


def make_start_solve(rows, lm):
    """Compile a multi-start solve over candidate starts for ``rows`` and its ``lm`` (:func:`make_box_lm`).

    The returned ``solve(starts, levels, LO, W, args, m, opts) -> (u, cost, found)``
    (``opts`` an :class:`~slipkit.control.options.LMOptions`) evaluates every start (one ``rows``
    call), takes the cheapest feasible start of each level (``levels[b]`` in [0, max(levels)]: a label of the
    starts, e.g. one per value of a control the cost is multimodal in), orders the
    levels by that cost (ties: the lower start index) and refines the starts of the
    ``opts.n_starts`` cheapest levels in turn with ``lm``, stopping at the first plan with
    cost <= ``opts.reach``; returns the best plan (its cost re-evaluated; ``inf`` if it
    fails).  ``found`` is False when no start is feasible (then ``u`` is the first start
    and the caller decides).
    """

    @njit(cache=True, error_model="numpy")
    def solve(starts, levels, LO, W, args, m, opts):
        n_starts = opts.n_starts
        reach = opts.reach
        B, n = starts.shape
        n_levels = 0
        for b in range(B):
            n_levels = max(n_levels, levels[b] + 1)
        R = np.empty((B, m))
        ok = np.empty(B, dtype=np.int64)
        rows(starts, args, R, ok)
        bestJ = np.full(n_levels, np.inf)
        bestI = np.full(n_levels, -1)
        for b in range(B):
            if ok[b] == 1:
                s = 0.0
                for j in range(m):
                    s += R[b, j] * R[b, j]
                lv = levels[b]
                if s < bestJ[lv]:
                    bestJ[lv] = s
                    bestI[lv] = b
        order = np.argsort(bestJ, kind="mergesort")
        u_best = starts[0].copy()
        c_best = np.inf
        found = False
        Ut = np.empty((1, n))
        Rt = np.empty((1, m))
        okt = np.empty(1, dtype=np.int64)
        for q in range(min(n_starts, n_levels)):
            lv = order[q]
            if bestI[lv] < 0:
                break
            found = True
            u, _, _ = lm(starts[bestI[lv]], LO, W, args, m, bestJ[lv], opts)
            for k in range(n):
                Ut[0, k] = u[k]
            rows(Ut, args, Rt, okt)
            c = np.inf
            if okt[0] == 1:
                c = 0.0
                for j in range(m):
                    c += Rt[0, j] * Rt[0, j]
            if c < c_best or q == 0:
                u_best, c_best = u, c
            if c_best <= reach:
                break
        return u_best, c_best, found

    return stable_identity(solve)


def make_sequence_rows(jump):
    """Compile eq. (19)'s residual rows over a horizon of jumps for a model's one-jump kernel ``jump``.

    ``jump(x, y, ẋ, θ_TD, ℓ_c1, ℓ_c2, h, jargs, rec) -> (status, x', y', ẋ', x_foot)`` is one
    jump from the apex (x, y, ẋ) landing on ground h (world coordinates; status 0 = OK),
    ``jargs`` the model's arguments and ``rec`` its scratch output record.  The returned
    ``rows(U, args, R, nfail)`` has the ``rows`` form of the optimisers, with
    ``args`` = (x0, y0, ẋ0, N, jargs, ℓ0, g, edges, heights, F, j_prev, skip, y_des, √w_y,
    √w_ẋ, recs, XE): for every control sequence U[b] (3N) the residuals of eq. (19) into R[b]
    (2N + 1: the N foothold distances, the N weighted heights, the weighted speed change), the
    first failing jump into nfail[b] (N: none) and the last apex reached with the last aimed
    foothold's index into XE[b] (4).  A failing jump and every later one get :data:`FAIL_RES`.

    Shared prefixes.  Row 0 is rolled out in full and the state before each of its jumps
    kept; a later row that equals row 0 in its first k controls starts at jump k // 3 from
    row 0's state there (its earlier residuals are row 0's).  A jump's result depends only on
    its start state, its control and the terrain, so this is the same arithmetic as a full
    rollout, bit for bit, and a forward-difference Jacobian (row 0 and its 3N one-column
    perturbations) costs 3N(N + 1)/2 + N jumps instead of (3N + 1) N.
    """

    @njit(cache=True, error_model="numpy")
    def rows(U, args, R, nfail):
        x0, y0, dx0, N, jargs, ell0, g, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, recs, XE = args
        B = U.shape[0]
        n = 3 * N
        # state before jump i of row 0: x, y, ẋ, ẋ of the last jump, ẋ of the one before, last aimed index
        keep = np.empty((N + 1, 6))
        for b in range(B):
            i0 = 0
            if b > 0:
                k = 0
                while k < n and U[b, k] == U[0, k]:
                    k += 1
                i0 = k // 3
                if i0 > nfail[0]:
                    i0 = N  # differs only after row 0's failing jump: row 0's residuals
                if i0 == N:
                    for j in range(2 * N + 1):
                        R[b, j] = R[0, j]
                    nfail[b] = nfail[0]
                    for j in range(4):
                        XE[b, j] = XE[0, j]
                    continue
                for i in range(i0):
                    R[b, i] = R[0, i]
                    R[b, N + i] = R[0, N + i]
                x, y, dx, dx_last, dx_before = keep[i0, 0], keep[i0, 1], keep[i0, 2], keep[i0, 3], keep[i0, 4]
                jp = int(keep[i0, 5])
            else:
                x, y, dx, dx_last, dx_before, jp = x0, y0, dx0, dx0, dx0, j_prev
            rec = recs[b]
            first_fail = N
            for i in range(i0, N):
                if b == 0:
                    keep[i, 0] = x
                    keep[i, 1] = y
                    keep[i, 2] = dx
                    keep[i, 3] = dx_last
                    keep[i, 4] = dx_before
                    keep[i, 5] = jp
                if first_fail == N:
                    th, l1, l2 = U[b, 3 * i], U[b, 3 * i + 1], U[b, 3 * i + 2]
                    code, h, xfl = landing(x, y, dx, th, ell0, g, edges, heights)
                    if code == LAND_NOT_CLEAR:
                        first_fail = i
                    else:
                        st, xn, yn, dxn, foot = jump(x, y, dx, th, l1, l2, h, jargs, rec)
                        if st != 0:
                            first_fail = i
                        else:
                            j = aim(F, jp, foot, skip)
                            jp = j
                            R[b, i] = foot - F[j]
                            R[b, N + i] = sw_y * (yn - h - y_des)
                            dx_before = dx_last
                            dx_last = dxn
                            x, y, dx = xn, yn, dxn
                if first_fail <= i:
                    R[b, i] = FAIL_RES
                    R[b, N + i] = FAIL_RES
            if first_fail < N:
                R[b, 2 * N] = FAIL_RES
            else:
                R[b, 2 * N] = sw_xd * (dx_last - dx_before)
            nfail[b] = first_fail
            XE[b, 0] = x
            XE[b, 1] = y
            XE[b, 2] = dx
            XE[b, 3] = jp

    return stable_identity(rows)


#: the optimisers compiled so far, by residual kernel: rows (or (rows, True) with the active set) -> (lm, solve)
_SOLVERS: dict[Any, tuple[Any, Any]] = {}


def _solvers(rows: Any, active_set: bool = False) -> tuple[Any, Any]:
    key = (rows, True) if active_set else rows
    s = _SOLVERS.get(key)
    if s is None:
        lm = make_box_lm(rows, bool(active_set))
        s = _SOLVERS[key] = (lm, make_start_solve(rows, lm))
    return s


def solve_starts(problem: Any, starts: np.ndarray, levels: np.ndarray, box: tuple, opts: Any) -> tuple:
    """The compiled multi-start solve (:func:`make_start_solve`) of a :class:`slipkit.maps.ResidualProblem`.

    ``starts`` (B, n) with their level labels ``levels`` (B,), ``box`` = (lower corner,
    widths), ``opts`` an :class:`~slipkit.control.options.LMOptions`.  Returns
    ``(u, cost, found)``, cost = Σ r² of ``u``.
    """
    lo, w = box
    u, c, found = _solvers(problem.rows)[1](
        np.ascontiguousarray(starts, dtype=float),
        np.ascontiguousarray(levels, dtype=np.int64),
        np.ascontiguousarray(lo, dtype=float),
        np.ascontiguousarray(w, dtype=float),
        problem.args,
        problem.n_res,
        opts,
    )
    return u, float(c), bool(found)


def solve_box(problem: Any, u0: np.ndarray, c0: float, box: tuple, opts: Any, active_set: bool = False) -> tuple:
    """The compiled projected Levenberg–Marquardt (:func:`make_box_lm`) of a :class:`slipkit.maps.ResidualProblem`.

    From ``u0`` of cost ``c0`` in ``box`` = (lower corner, widths), ``opts`` an
    :class:`~slipkit.control.options.LMOptions`; ``active_set``: hold the variables the
    gradient pushes out of the box (see :func:`make_box_lm`).  Returns ``(u, cost, iterations)``.
    """
    lo, w = box
    u, c, it = _solvers(problem.rows, active_set)[0](
        np.ascontiguousarray(u0, dtype=float),
        np.ascontiguousarray(lo, dtype=float),
        np.ascontiguousarray(w, dtype=float),
        problem.args,
        problem.n_res,
        float(c0),
        opts,
    )
    return u, float(c), int(it)
