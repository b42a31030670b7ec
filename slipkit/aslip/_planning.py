"""Compiled planning path of the active SLIP on terrain (Piovan & Byl 2016 Sec. V-C, VI-A).

A cost evaluation of a planner must not pay Python overhead per map call, so the
rollouts that planners need run here, on the approximate maps' kernel
(:func:`slipkit.aslip._approx.stride_any`), many candidates per call:

* :func:`jump` — one jump on ground ``h`` (the flat jump from y - h, heights + h).
* :func:`foothold_rows` — for a batch of control sequences (B, 3N), the residual
  vectors of eq. (19) over N jumps (one row per candidate): ``d_i`` (distance of the
  foot to the aimed foothold), ``√w_y (y_i - h_i - y_des)`` and
  ``√w_ẋ (ẋ_N - ẋ_{N-1})``; the first failing jump's index per row.  Calling it with
  a base sequence and its 3N perturbations gives the costs and a forward-difference
  Jacobian in one call.
* :func:`lc2_update` — the in-stance update of VI-A: ℓ_c2 minimising eq. (16) from
  the actual touchdown (scan plus golden section), never worse than the given ℓ_c2.
* :func:`survives` — whether a planned jump can be saved on another landing height
  (planning against the terrain estimate's error band).
* :func:`touchdown_rows_args` — the touchdown re-plan: eq. (16) over (ℓ_c1, ℓ_c2) with θ_TD
  fixed, from the actual touchdown.
* :func:`apex_rows_args` and :func:`foothold_rows_args` — the eq. (16) and eq. (19)
  residual rows in the ``rows(U, args, R, ok)`` form the shared optimisers are compiled
  on (the maps hand them out as :class:`slipkit.maps.ResidualProblem` s).

The model-independent pieces (the terrain landing, the foothold aim, the optimisers)
are the shared machinery's (:mod:`slipkit.control._kernels`); this module only
supplies the active-SLIP rollouts.  The maps expose all of it through
:class:`slipkit.maps.SupportsCompiledPlanning` (``slipkit.aslip.maps``), and the
controllers of :mod:`slipkit.control` solve it.

Failed jumps.  From the first failing jump of a candidate on, its d and height
residuals are ``FAIL_RES`` (10 m) and its speed residual too, so a failing sequence
costs more than any feasible one the planner sees.
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..control._kernels import FAIL_RES, LAND_NOT_CLEAR, aim, landing
from ..status import StepStatus as Status
from ._approx import AT_BOTTOM, METHOD_YLC, pfl_head, pfl_resume, pfl_run, stride_any, validity
from .params import PARAM

_GR = 0.5 * (math.sqrt(5.0) - 1.0)


@njit(cache=True, error_model="numpy")
def jump(x, y, dx, th, l1, l2, h, P, method, only_nl, rec):
    """(status, x', y', ẋ', foot_x) of one approximate jump on ground h (world coordinates)."""
    rec.reached_bottom = 0.0
    st = stride_any(x, y - h, dx, th, l1, l2, P, method, only_nl, rec)
    if st != 0:
        return st, 0.0, 0.0, 0.0, rec.foot_x
    return 0, rec.apex[0], rec.apex[1] + h, rec.apex[2], rec.foot_x


@njit(cache=True, error_model="numpy")
def foothold_row(
    x0, y0, dx0, u, N, P, method, only_nl, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, rec, r, xe
):
    """Residuals of eq. (19) for one control sequence u (3N) into r (2N + 1); returns the first failing jump (N: none).

    ``xe`` (4) receives the last apex reached (x, y, ẋ) and the index of the last aimed foothold.
    """
    ell0, g = P[PARAM.ell0], P[PARAM.g]
    x, y, dx = x0, y0, dx0
    dx_last = dx0
    dx_before = dx0
    jp = j_prev
    first_fail = N
    for i in range(N):
        if first_fail == N:
            th, l1, l2 = u[3 * i], u[3 * i + 1], u[3 * i + 2]
            code, h, xfl = landing(x, y, dx, th, ell0, g, edges, heights)
            if code == LAND_NOT_CLEAR:
                first_fail = i
            else:
                st, xn, yn, dxn, foot = jump(x, y, dx, th, l1, l2, h, P, method, only_nl, rec)
                if st != 0:
                    first_fail = i
                else:
                    j = aim(F, jp, foot, skip)
                    jp = j
                    r[i] = foot - F[j]
                    r[N + i] = sw_y * (yn - h - y_des)
                    dx_before = dx_last
                    dx_last = dxn
                    x, y, dx = xn, yn, dxn
        if first_fail <= i:
            r[i] = FAIL_RES
            r[N + i] = FAIL_RES
    if first_fail < N:
        r[2 * N] = FAIL_RES
    else:
        r[2 * N] = sw_xd * (dx_last - dx_before)
    xe[0] = x
    xe[1] = y
    xe[2] = dx
    xe[3] = jp
    return first_fail


@njit(cache=True, error_model="numpy")
def foothold_rows(
    x0, y0, dx0, U, N, P, method, only_nl, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, recs, R, nfail, XE
):
    """:func:`foothold_row` for every row of U (B, 3N) into R (B, 2N + 1), nfail (B,) and XE (B, 4), serial."""
    for b in range(U.shape[0]):
        nfail[b] = foothold_row(
            x0,
            y0,
            dx0,
            U[b],
            N,
            P,
            method,
            only_nl,
            edges,
            heights,
            F,
            j_prev,
            skip,
            y_des,
            sw_y,
            sw_xd,
            recs[b],
            R[b],
            XE[b],
        )


@njit(cache=True, error_model="numpy", parallel=True)
def foothold_rows_par(
    x0, y0, dx0, U, N, P, method, only_nl, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, recs, R, nfail, XE
):
    """:func:`foothold_rows` on all threads."""
    for b in prange(U.shape[0]):
        nfail[b] = foothold_row(
            x0,
            y0,
            dx0,
            U[b],
            N,
            P,
            method,
            only_nl,
            edges,
            heights,
            F,
            j_prev,
            skip,
            y_des,
            sw_y,
            sw_xd,
            recs[b],
            R[b],
            XE[b],
        )


@njit(cache=True, error_model="numpy")
def apex_cost_on(x, y, dx, th, l1, l2, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec):
    """Eq. (16) [%] of one approximate jump on ground h toward (y_t above h, ẋ_t); inf if it fails."""
    st, xn, yn, dxn, foot = jump(x, y, dx, th, l1, l2, h, P, method, only_nl, rec)
    if st != 0:
        return math.inf
    return 100.0 * math.hypot((yn - h - y_t) / sy, (dxn - dx_t) / sdx)


@njit(cache=True, error_model="numpy")
def lc2_update(x, y, dx, th, l1, l2, h, P, method, only_nl, y_t, dx_t, sy, sdx, lo, hi, n_scan, iters, rec):
    """(ℓ_c2, J) minimising eq. (16) over ℓ_c2 ∈ [lo, hi] with θ_TD, ℓ_c1 fixed, on ground h.

    A scan of ``n_scan`` points (plus the given ℓ_c2), then ``iters`` golden-section steps
    in the bracket around the best scanned point; the given ℓ_c2 is kept unless a
    strictly cheaper value is found, so the update never raises the planned cost.
    """
    best = l2
    jbest = apex_cost_on(x, y, dx, th, l1, l2, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
    ib = -1
    step = (hi - lo) / (n_scan - 1)
    for i in range(n_scan):
        v = lo + step * i
        jv = apex_cost_on(x, y, dx, th, l1, v, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
        if jv < jbest:
            jbest, best, ib = jv, v, i
    if ib < 0:
        if not math.isfinite(jbest):
            return l2, jbest
        a = max(lo, l2 - step)
        b = min(hi, l2 + step)
    else:
        a = max(lo, best - step)
        b = min(hi, best + step)
    c = b - _GR * (b - a)
    d = a + _GR * (b - a)
    fc = apex_cost_on(x, y, dx, th, l1, c, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
    fd = apex_cost_on(x, y, dx, th, l1, d, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
    for _ in range(iters):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GR * (b - a)
            fc = apex_cost_on(x, y, dx, th, l1, c, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
        else:
            a, c, fc = c, d, fd
            d = a + _GR * (b - a)
            fd = apex_cost_on(x, y, dx, th, l1, d, h, P, method, only_nl, y_t, dx_t, sy, sdx, rec)
    if fc < jbest:
        jbest, best = fc, c
    if fd < jbest:
        jbest, best = fd, d
    return best, jbest


@njit(cache=True, error_model="numpy")
def _apex_row(b, x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok):
    """Row b of :func:`apex_rows`."""
    st, xn, yn, dxn, foot = jump(x, y, dx, U[b, 0], U[b, 1], U[b, 2], h, P, method, only_nl, recs[b])
    if st == 0:
        R[b, 0] = (yn - h - y_t) / sy
        R[b, 1] = (dxn - dx_t) / sdx
        ok[b] = 1
    else:
        R[b, 0] = FAIL_RES
        R[b, 1] = FAIL_RES
        ok[b] = 0


@njit(cache=True, error_model="numpy")
def apex_rows(x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok):
    """Eq. (16) residuals ((y' - h - y_t)/sy, (ẋ' - ẋ_t)/sdx) of one jump per control row U (B, 3), serial.

    ``ok[b]`` = 1 where the jump succeeds; failing rows get residuals (FAIL_RES, FAIL_RES).
    """
    for b in range(U.shape[0]):
        _apex_row(b, x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)


@njit(cache=True, error_model="numpy", parallel=True)
def apex_rows_par(x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok):
    """:func:`apex_rows` on all threads."""
    for b in prange(U.shape[0]):
        _apex_row(b, x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)


@njit(cache=True, error_model="numpy")
def _apex_rows_shared(x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok):
    """:func:`apex_rows` (PFL methods), sharing the stance before the bottom among consecutive rows of one (θ_TD, ℓ_c1).

    ℓ_c2 acts only from the bottom on, so a run of rows with the same θ_TD and ℓ_c1 (a scan's
    ℓ_c2 axis) computes the fall and the compression once (:func:`slipkit.aslip._approx.pfl_run`
    stopped at the bottom) and resumes from there per row (:func:`~slipkit.aslip._approx.pfl_resume`):
    the same arithmetic as one :func:`jump` per row, so the same residuals.  A run's rows use the
    record of its first row.
    """
    yh = y - h
    have = False  # a shared state of (th_s, l1_s) is held
    final = False  # ... and the jump ended before the bottom (the same result for every ℓ_c2)
    th_s = 0.0
    l1_s = 0.0
    tb = 0.0
    thb = 0.0
    x_f = 0.0
    st = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, 0.0, 0.0, True, 0.0)
    code = 0
    rec = recs[0]
    for b in range(U.shape[0]):
        th, l1, l2 = U[b, 0], U[b, 1], U[b, 2]
        if only_nl:
            l2 = 0.0
        if have and th == th_s and l1 == l1_s:
            if final:
                R[b, 0] = R[b - 1, 0]
                R[b, 1] = R[b - 1, 1]
                ok[b] = ok[b - 1]
                continue
            rec.reached_bottom = 1.0
            rec.t_bottom = tb
            rec.theta_bottom = thb
            code = pfl_resume(st, l2, P, method, rec, x_f)
        else:
            rec = recs[b]
            rec.reached_bottom = 0.0
            have = False
            final = False
            code, st0, x_f = pfl_head(x, yh, dx, th, l1, l2, P, only_nl, rec)
            if code == Status.OK:
                if st0[7]:
                    # the stance starts before the bottom: run it to the bottom once for the run of rows
                    code, st = pfl_run(st0, l2, P, method, rec, -1.0, x_f, True)
                    have = True
                    th_s, l1_s = th, l1
                    if code == AT_BOTTOM:
                        tb = rec.t_bottom
                        thb = rec.theta_bottom
                        code = pfl_resume(st, l2, P, method, rec, x_f)
                    else:
                        final = True
                else:
                    code = pfl_run(st0, l2, P, method, rec, -1.0, x_f, False)[0]
            else:
                # a failure at touchdown: the same for every ℓ_c2
                have = True
                final = True
                th_s, l1_s = th, l1
        code = validity(rec, code, x, yh, dx, P)
        rec.status = code
        if code == 0:
            R[b, 0] = ((rec.apex[1] + h) - h - y_t) / sy
            R[b, 1] = (rec.apex[2] - dx_t) / sdx
            ok[b] = 1
        else:
            R[b, 0] = FAIL_RES
            R[b, 1] = FAIL_RES
            ok[b] = 0


@njit(cache=True, error_model="numpy")
def survives(x, y, dx, th, l1, l2, hk, recourse, P, method, only_nl, rec):
    """Whether the jump (θ_TD, ℓ_c1, ℓ_c2) from (x, y, ẋ) landing on ``hk`` succeeds, or can be saved there.

    ``recourse`` (Q, 3): the controls that may be re-chosen at touchdown (NaN: keep the planned
    value; θ_TD is never re-chosen).  The planned control is tried first, then each recourse row
    in turn; True at the first success.  A height above the foot at the apex (y - hk < ℓ0 sin θ_TD)
    is no landing for this θ_TD: the foot would start inside that ground (on a real step it
    meets the riser, which the band does not model), so it is not checked.
    """
    if y - hk < P[PARAM.ell0] * math.sin(th):
        return True
    if jump(x, y, dx, th, l1, l2, hk, P, method, only_nl, rec)[0] == 0:
        return True
    for q in range(recourse.shape[0]):
        a0 = th if math.isnan(recourse[q, 0]) else recourse[q, 0]
        a1 = l1 if math.isnan(recourse[q, 1]) else recourse[q, 1]
        a2 = l2 if math.isnan(recourse[q, 2]) else recourse[q, 2]
        if jump(x, y, dx, a0, a1, a2, hk, P, method, only_nl, rec)[0] == 0:
            return True
    return False


@njit(cache=True, error_model="numpy")
def apex_rows_args(U, args, R, ok):
    """:func:`apex_rows` in the ``rows(U, args, R, ok)`` form of the shared optimiser (serial).

    ``args`` = (x, y, ẋ, h, band, recourse, P, method, only_nl, y_t, ẋ_t, sy, sẋ, recs): with a
    non-empty ``band`` (K,) of height offsets [m] a row also fails unless its jump survives a
    landing on every ``h + band[k]`` (:func:`survives`, with the touchdown ``recourse``
    (Q, 3)) — planning against the terrain estimate's error.  Without a band, on the PFL
    methods, consecutive rows of one (θ_TD, ℓ_c1) share their stance before the bottom
    (:func:`_apex_rows_shared`).
    """
    x, y, dx, h, band, recourse, P, method, only_nl, y_t, dx_t, sy, sdx, recs = args
    if band.shape[0] == 0 and method != METHOD_YLC:
        _apex_rows_shared(x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)
        return
    for b in range(U.shape[0]):
        _apex_row(b, x, y, dx, h, U, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)
        if ok[b] == 1:
            for k in range(band.shape[0]):
                if not survives(
                    x, y, dx, U[b, 0], U[b, 1], U[b, 2], h + band[k], recourse, P, method, only_nl, recs[b]
                ):
                    R[b, 0] = FAIL_RES
                    R[b, 1] = FAIL_RES
                    ok[b] = 0
                    break


@njit(cache=True, error_model="numpy")
def touchdown_rows_args(U, args, R, ok):
    """Eq. (16) residuals of the stance controls (ℓ_c1, ℓ_c2) rows U (B, 2) with θ_TD fixed, on ground h.

    The touchdown re-plan: ``args`` = (x, y, ẋ, h, θ_TD, P, method, only_nl, y_t, ẋ_t, sy, sẋ,
    recs, U3) with ``U3`` (≥ B, 3) scratch; the rows are those of :func:`apex_rows` for
    (θ_TD, ℓ_c1, ℓ_c2) (rows of one ℓ_c1 share their stance before the bottom on the PFL methods).
    """
    x, y, dx, h, th, P, method, only_nl, y_t, dx_t, sy, sdx, recs, U3 = args
    B = U.shape[0]
    for b in range(B):
        U3[b, 0] = th
        U3[b, 1] = U[b, 0]
        U3[b, 2] = U[b, 1]
    if method != METHOD_YLC:
        _apex_rows_shared(x, y, dx, h, U3[:B], P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)
    else:
        for b in range(B):
            _apex_row(b, x, y, dx, h, U3, P, method, only_nl, y_t, dx_t, sy, sdx, recs, R, ok)


@njit(cache=True, error_model="numpy")
def foothold_rows_args(U, args, R, nfail):
    """:func:`foothold_rows` in the ``rows(U, args, R, ok)`` form of the shared optimiser (the failure
    pattern is the first failing jump).  ``args`` = (x0, y0, ẋ0, N, P, method, only_nl, edges, heights, F,
    j_prev, skip, y_des, √w_y, √w_ẋ, recs, XE)."""
    x0, y0, dx0, N, P, method, only_nl, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, recs, XE = args
    foothold_rows(
        x0, y0, dx0, U, N, P, method, only_nl, edges, heights, F, j_prev, skip, y_des, sw_y, sw_xd, recs, R, nfail, XE
    )
