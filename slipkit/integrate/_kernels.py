"""Compiled adaptive integrator (DOP853) with directional event location.

The Butcher tableau is the Dormand–Prince one vendored in
:mod:`slipkit.integrate.dop853_coefficients` (the same literals as scipy's), so the
stepping and the error estimate are those of ``solve_ivp(method="DOP853")``; the
step-size controller follows scipy's ``RungeKutta._step_impl``.

Vector fields and events are numba-compiled module-level functions, bound by
:func:`make_integrator`:

* ``rhs(t, y, args, out)`` writes dy/dt into ``out`` (no allocation in the step loop),
* ``events(t, y, args, out)`` writes the value of each guard into ``out``.

Trigger rule (Drake's witness rule): guard ``i`` with direction ``+1`` fires when
its value goes from ``< 0`` to ``>= 0`` inside a step, direction ``-1`` from ``> 0`` to
``<= 0``.  A guard that is zero at the start of an integration never fires there.
An event is located by root-finding (Illinois) on DOP853's 7th-order dense
output of the step (scipy's ``Dop853DenseOutput``: three extra stages per
located step); the event state then comes from one fresh DOP853 step of size
tau from the step start, so it carries the method's full order and no stage
straddles the event.

Dense output on request: ``integrate_ws`` records every accepted step (start
time, size, start state and the 7 x n interpolant coefficients) into a caller's
buffer when one is given (a 0-row buffer records nothing and costs nothing), so a
trajectory is read from the same run as the step (see :mod:`slipkit.integrate.hybrid`).

All kernels compile with ``error_model="numpy"``: a division by zero gives inf
or NaN (caught by the error norm, a non-finite step is rejected) instead of a
Python exception that a parallel batch cannot carry.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit

from . import dop853_coefficients as _c
from .roots import make_illinois

N_STAGES = _c.N_STAGES
N_EXT = _c.N_STAGES_EXTENDED
A = np.ascontiguousarray(_c.A[:N_STAGES, :N_STAGES])
B = np.ascontiguousarray(_c.B)
C = np.ascontiguousarray(_c.C[:N_STAGES])
A_EXTRA = np.ascontiguousarray(_c.A[N_STAGES + 1 :])
C_EXTRA = np.ascontiguousarray(_c.C[N_STAGES + 1 :])
D_DENSE = np.ascontiguousarray(_c.D)
E3 = np.ascontiguousarray(_c.E3)
E5 = np.ascontiguousarray(_c.E5)

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERR_EXPONENT = -1.0 / 8.0

# rows of the integrate_ws workspace: K (13), extra stages (3), dense coefficients (7), 4 vectors
WS_ROWS = N_STAGES + 15

# columns of a recorded step: segment id, t, h, y (n), F (7 n)
REC_HEAD = 3


def rec_width(n: int) -> int:
    """Columns of a step record for an n-dimensional state."""
    return REC_HEAD + 8 * n


class Workspace(NamedTuple):
    """The scratch and record buffers of one integration, as one record (numba takes it as one argument).

    ``W`` (``WS_ROWS`` x n): stages, dense-output coefficients and state vectors; ``G`` (3 x at
    least twice the guards written): old, new and probe guard values (rates from column
    ``roff`` on); ``rec`` (steps x ``rec_width(n)``), ``segs`` (segments x ``SEG_HEAD`` + len(p),
    used by :mod:`slipkit.integrate.hybrid`) and ``cnt`` (3 int64: steps recorded, segments
    recorded, overflow flag): the dense-output record, 0 rows for none (then nothing is
    recorded and nothing is paid).  Allocate once per kernel call and reuse it.
    """

    W: np.ndarray
    G: np.ndarray
    rec: np.ndarray
    segs: np.ndarray
    cnt: np.ndarray


# integrate() return codes
REACHED_END = 0
EVENT = 1
MAX_STEPS = 2
STEP_UNDERFLOW = 3


@njit(cache=True, error_model="numpy")
def error_norm(K, h, y, y_new, rtol, atol, n):
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        a5 = 0.0
        a3 = 0.0
        for j in range(N_STAGES + 1):
            a5 += K[j, i] * E5[j]
            a3 += K[j, i] * E3[j]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    en = abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * n)
    if not (en < np.inf):  # NaN or inf: reject the step
        return np.inf
    return en


@njit(cache=True)
def crossed(g0, g1, direction):
    if direction > 0:
        return g0 < 0.0 and g1 >= 0.0
    if direction < 0:
        return g0 > 0.0 and g1 <= 0.0
    return (g0 < 0.0 and g1 >= 0.0) or (g0 > 0.0 and g1 <= 0.0)


class Integrator(NamedTuple):
    """Compiled functions specialised to one vector field and one set of guards."""

    integrate: Any
    integrate_ws: Any
    rk_step: Any
    dense_eval: Any


def make_integrator(rhs, events):
    """Build ``integrate`` and ``rk_step`` specialised to ``rhs`` and ``events``.

    ``rhs`` and ``events`` must be ``numba.njit`` functions defined at module
    level.  The returned functions are closures over them, which numba compiles
    with direct calls and caches on disk (a function passed as an argument
    would be a dynamic global and defeat the cache).
    """

    @njit(cache=True, error_model="numpy")
    def rk_step(t, y, h, args, K, ytmp, y_new):
        """One DOP853 step of size ``h`` from (t, y) with K[0] = f(t, y) already set.

        Fills K[1..12] and ``y_new``; K[12] becomes f(t + h, y_new).
        """
        n = y.shape[0]
        for s in range(1, N_STAGES):
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += A[s, j] * K[j, i]
                ytmp[i] = y[i] + h * acc
            rhs(t + C[s] * h, ytmp, args, K[s])
        for i in range(n):
            acc = 0.0
            for j in range(N_STAGES):
                acc += B[j] * K[j, i]
            y_new[i] = y[i] + h * acc
        rhs(t + h, y_new, args, K[N_STAGES])

    @njit(cache=True, error_model="numpy")
    def _dense(t, y, h, y1, args, K, KX, F, ytmp):
        """Coefficients F (7 x n) of the step's dense output (scipy's DOP853 interpolant).

        K[0..12] hold the step's stages with K[12] = f(t + h, y1); KX (3 x n) gets the
        three extra stages.
        """
        n = y.shape[0]
        for e in range(3):
            for i in range(n):
                acc = 0.0
                for j in range(N_STAGES + 1):
                    acc += A_EXTRA[e, j] * K[j, i]
                for j in range(e):
                    acc += A_EXTRA[e, N_STAGES + 1 + j] * KX[j, i]
                ytmp[i] = y[i] + h * acc
            rhs(t + C_EXTRA[e] * h, ytmp, args, KX[e])
        for i in range(n):
            dy = y1[i] - y[i]
            F[0, i] = dy
            F[1, i] = h * K[0, i] - dy
            F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
            for r in range(4):
                acc = 0.0
                for j in range(N_STAGES + 1):
                    acc += D_DENSE[r, j] * K[j, i]
                for j in range(3):
                    acc += D_DENSE[r, N_STAGES + 1 + j] * KX[j, i]
                F[3 + r, i] = h * acc

    @njit(cache=True, error_model="numpy")
    def _dense_eval(x, y, F, out):
        """Dense output at the fraction x of the step (scipy's Dop853DenseOutput)."""
        n = y.shape[0]
        for i in range(n):
            v = 0.0
            for q in range(7):
                v += F[6 - q, i]
                if q % 2 == 0:
                    v *= x
                else:
                    v *= 1.0 - x
            out[i] = v + y[i]

    @njit(cache=True, error_model="numpy")
    def _guard_at(tau, a):
        k, t, y, h, args, F, yt, gbuf = a
        _dense_eval(tau / h, y, F, yt)
        events(t + tau, yt, args, gbuf)
        return gbuf[k]

    _illinois = make_illinois(_guard_at)

    @njit(cache=True, error_model="numpy")
    def _locate(k, t, y, h, b_end, g_lo, g_hi, args, F, yt, gbuf):
        """Root of guard ``k`` on [t, t + b_end] (inside the step of size h) on the dense output.

        Returns the first point known to be past the crossing.
        """
        tol = 4.0 * 2.220446049250313e-16 * max(abs(t), abs(t + h), 1e-300)
        a, b, fa, fb = _illinois(0.0, b_end, g_lo, g_hi, (k, t, y, h, args, F, yt, gbuf), tol)
        return b

    @njit(cache=True, error_model="numpy")
    def _bump(k, sg, t, y, h, a0, a1, b0, b1, args, F, yt, gbuf):
        """A crossing hidden inside a step: both ends on the safe side, the guard turning toward zero.

        (a0, a1) are sg * guard at the step ends (< 0), (b0, b1) sg * its rates times h
        (b0 > 0 > b1: an interior maximum).  The Hermite cubic of the ends locates the
        maximum; if it comes near zero, the dense output is searched there (golden section,
        stopping at the first point past zero).  Returns the fraction of the step of a point
        past the crossing, or -1.
        """
        # Hermite cubic p(s) on [0, 1]; p'(s) = A s^2 + B s + b0 with p'(0) = b0 > 0 > p'(1) = b1
        A = 6.0 * a0 + 3.0 * b0 - 6.0 * a1 + 3.0 * b1
        B = -6.0 * a0 - 4.0 * b0 + 6.0 * a1 - 2.0 * b1
        lo = 0.0
        hi = 1.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if (A * mid + B) * mid + b0 > 0.0:
                lo = mid
            else:
                hi = mid
        sm = 0.5 * (lo + hi)
        s2 = sm * sm
        s3 = s2 * sm
        pm = (2 * s3 - 3 * s2 + 1) * a0 + (s3 - 2 * s2 + sm) * b0 + (-2 * s3 + 3 * s2) * a1 + (s3 - s2) * b1
        if pm < -0.2 * min(-a0, -a1):
            return -1.0
        _dense_eval(sm, y, F, yt)
        events(t + sm * h, yt, args, gbuf)
        if sg * gbuf[k] >= 0.0:
            return sm
        # golden section for the maximum of sg * guard on [0, 1]
        gr = 0.6180339887498949
        a = 0.0
        b = 1.0
        c = b - gr * (b - a)
        d = a + gr * (b - a)
        _dense_eval(c, y, F, yt)
        events(t + c * h, yt, args, gbuf)
        fc = sg * gbuf[k]
        _dense_eval(d, y, F, yt)
        events(t + d * h, yt, args, gbuf)
        fd = sg * gbuf[k]
        for _ in range(24):
            if fc >= 0.0:
                return c
            if fd >= 0.0:
                return d
            if fc > fd:
                b = d
                d = c
                fd = fc
                c = b - gr * (b - a)
                _dense_eval(c, y, F, yt)
                events(t + c * h, yt, args, gbuf)
                fc = sg * gbuf[k]
            else:
                a = c
                c = d
                fc = fd
                d = a + gr * (b - a)
                _dense_eval(d, y, F, yt)
                events(t + d * h, yt, args, gbuf)
                fd = sg * gbuf[k]
        return -1.0

    @njit(cache=True, error_model="numpy")
    def _record(rec, cnt, seg, t, y, h, F):
        i = cnt[0]
        if i >= rec.shape[0]:
            cnt[2] = 1  # overflow: the caller sees an incomplete record
            return
        n = y.shape[0]
        rec[i, 0] = seg
        rec[i, 1] = t
        rec[i, 2] = h
        for j in range(n):
            rec[i, REC_HEAD + j] = y[j]
        for r in range(7):
            for j in range(n):
                rec[i, REC_HEAD + n + r * n + j] = F[r, j]
        cnt[0] = i + 1

    @njit(cache=True, error_model="numpy")
    def integrate_ws(
        n_events,
        directions,
        t0,
        y0,
        t_end,
        args,
        rtol,
        atol,
        h0,
        max_steps,
        max_step,
        n_err,
        ws,
        seg,
        bump,
        roff,
    ):
        """``integrate`` with a caller's :class:`Workspace` ``ws`` (its W, G, and its record ``rec``, ``cnt``).

        The returned state is a row of ``ws.W``: copy it before W is reused.  With ``ws.rec`` of
        ``rec_width(n)`` columns and at least one row, every accepted step (cut at the
        event) is appended at row ``cnt[0]`` with segment id ``seg``; ``cnt[2]`` is set
        to 1 if ``rec`` overflows.

        Guards with ``bump[k] != 0`` also write their rate of change at ``out[roff + k]``:
        a crossing and re-crossing inside one step (a grazing take-off, say) is then found
        from the Hermite cubic of the step's end values and rates, confirmed on the dense
        output.
        """
        W = ws.W
        G = ws.G
        rec = ws.rec
        cnt = ws.cnt
        recording = rec.shape[0] > 0
        n = y0.shape[0]
        ne = n if n_err < 0 else n_err
        K = W[0 : N_STAGES + 1]
        KX = W[N_STAGES + 1 : N_STAGES + 4]
        F = W[N_STAGES + 4 : N_STAGES + 11]
        ytmp = W[N_STAGES + 11]
        y = W[N_STAGES + 12]
        y_new = W[N_STAGES + 13]
        yt = W[N_STAGES + 14]
        for i in range(n):
            y[i] = y0[i]
        t = t0
        rhs(t, y, args, K[0])
        zs = 0
        g_old = G[0]
        g_new = G[1]
        gbuf = G[2]
        if n_events > 0:
            events(t, y, args, g_old)
            # a guard with a rate that starts exactly on zero (a restart landed on its root) takes the side its
            # rate points to: at g = 0 neither the crossing test nor the bump test would see it leave and come
            # back inside the first step (a second kink of |P_act| 7 ms after the first was missed so)
            # (a guard that then stays on zero must not fire on round-off: for these guards, bit k of ``zs``, a
            # crossing counts in the first step only if the step ends off zero and the root is past the start's
            # round-off floor)
            for k in range(n_events):
                if bump[k] != 0 and g_old[k] == 0.0:
                    if g_old[roff + k] > 0.0:
                        g_old[k] = 5e-324
                        zs |= 1 << k
                    elif g_old[roff + k] < 0.0:
                        g_old[k] = -5e-324
                        zs |= 1 << k
        span = t_end - t0 if t_end > t0 else 0.0
        ulp10 = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if not span > ulp10:
            # empty or round-off-sized interval: nothing to integrate
            return REACHED_END, max(t, t_end), y, -1, 0, h0
        # the first step: the caller's proposal, within the interval, never below the round-off floor
        h_abs = min(abs(h0), span) if h0 > 0.0 else span
        if h_abs < 2.0 * ulp10:
            h_abs = min(2.0 * ulp10, span)
        steps = 0
        while steps < max_steps:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if h_abs < min_step:
                return STEP_UNDERFLOW, t, y, -1, steps, h_abs
            rejected = False
            while True:
                h = min(h_abs, max_step)
                h_full = h
                last = False
                if t + h >= t_end:
                    h = t_end - t
                    last = True
                rk_step(t, y, h, args, K, ytmp, y_new)
                en = error_norm(K, h, y, y_new, rtol, atol, ne)
                if en < 1.0:
                    if en == 0.0:
                        fac = MAX_FACTOR
                    else:
                        fac = min(MAX_FACTOR, SAFETY * en**ERR_EXPONENT)
                    if rejected:
                        fac = min(1.0, fac)
                    h_next = h * fac
                    if last and h < h_full and h_next < h_full:
                        # a last step cut short to land on t_end says little about the step size: the
                        # continuation (the next mode, after reset) keeps the step the controller had
                        # proposed, not ten times a sliver (which restarts the step-size ramp)
                        h_next = h_full
                    break
                h_abs = h * max(MIN_FACTOR, SAFETY * en**ERR_EXPONENT)
                rejected = True
                last = False
                if h_abs < min_step:
                    return STEP_UNDERFLOW, t, y, -1, steps, h_abs
            steps += 1
            if n_events > 0:
                events(t + h, y_new, args, g_new)
                best = -1
                best_tau = h
                have_dense = False
                for k in range(n_events):
                    if crossed(g_old[k], g_new[k], directions[k]):
                        if (zs >> k) & 1 and g_new[k] == 0.0:
                            continue
                        if not have_dense:
                            _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                            have_dense = True
                        tau = _locate(k, t, y, h, h, g_old[k], g_new[k], args, F, yt, gbuf)
                        if (zs >> k) & 1 and tau <= min_step:
                            continue
                        if best < 0 or tau < best_tau:
                            best = k
                            best_tau = tau
                for k in range(n_events):
                    if bump[k] == 0:
                        continue
                    d = directions[k]
                    g0 = g_old[k]
                    g1 = g_new[k]
                    if d >= 0 and g0 < 0.0 and g1 < 0.0:
                        sg = 1.0
                    elif d <= 0 and g0 > 0.0 and g1 > 0.0:
                        sg = -1.0
                    else:
                        continue
                    b0 = sg * g_old[roff + k] * h
                    b1 = sg * g_new[roff + k] * h
                    if not (b0 > 0.0 and b1 < 0.0):
                        continue
                    if not have_dense:
                        _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                        have_dense = True
                    xf = _bump(k, sg, t, y, h, sg * g0, sg * g1, b0, b1, args, F, yt, gbuf)
                    if xf > 0.0:
                        _dense_eval(xf, y, F, yt)
                        events(t + xf * h, yt, args, gbuf)
                        tau = _locate(k, t, y, h, xf * h, g0, gbuf[k], args, F, yt, gbuf)
                        if (zs >> k) & 1 and tau <= min_step:
                            continue
                        if best < 0 or tau < best_tau:
                            best = k
                            best_tau = tau
                if best >= 0:
                    if best_tau >= h:
                        for i in range(n):
                            yt[i] = y_new[i]
                        if recording:
                            if not have_dense:
                                _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                            _record(rec, cnt, seg, t, y, h, F)
                    else:
                        # the event state from a fresh step of size tau: full order, and its stages
                        # never straddle the event (a kink of the vector field there, e.g. take-off
                        # or a sign change inside a quadrature integrand, does not pollute it)
                        rk_step(t, y, best_tau, args, K, ytmp, yt)
                        if recording:
                            _dense(t, y, best_tau, yt, args, K, KX, F, ytmp)
                            _record(rec, cnt, seg, t, y, best_tau, F)
                    return EVENT, t + best_tau, yt, best, steps, h_next
                zs = 0
                for k in range(n_events):
                    g_old[k] = g_new[k]
                    if bump[k] != 0:
                        g_old[roff + k] = g_new[roff + k]
                if recording:
                    if not have_dense:
                        _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                    _record(rec, cnt, seg, t, y, h, F)
            elif recording:
                _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                _record(rec, cnt, seg, t, y, h, F)
            t = t + h
            for i in range(n):
                y[i] = y_new[i]
                K[0, i] = K[N_STAGES, i]
            h_abs = h_next
            if last:
                return REACHED_END, t_end, y, -1, steps, h_abs
        return MAX_STEPS, t, y, -1, steps, h_abs

    @njit(cache=True, error_model="numpy")
    def integrate(n_events, directions, t0, y0, t_end, args, rtol, atol, h0, max_steps, max_step=np.inf, n_err=-1):
        """Integrate from ``t0`` until ``t_end`` or the first event.

        ``max_step`` caps the step size (use it so that a guard cannot cross
        zero twice inside one step unseen); only the first ``n_err`` components
        are error-controlled (-1: all; quadrature states such as work integrals
        ride along at the method's order).  Returns ``(code, t, y, event_index, n_steps, h_next)``
        with ``code`` one of REACHED_END, EVENT, MAX_STEPS, STEP_UNDERFLOW and
        ``event_index`` -1 when no event fired; ``h_next`` is the step size the
        controller proposes next (pass it as ``h0`` of a continuation).
        """
        n = y0.shape[0]
        W = np.empty((WS_ROWS, n))
        # ``events`` may write more guards than the n_events tested: room for 32 (no rates here)
        G = np.empty((3, 2 * max(n_events, 32)))
        code, t, y, ev, steps, hn = integrate_ws(
            n_events,
            directions,
            t0,
            y0,
            t_end,
            args,
            rtol,
            atol,
            h0,
            max_steps,
            max_step,
            n_err,
            Workspace(W, G, np.zeros((0, 1)), np.zeros((0, 1)), np.zeros(3, dtype=np.int64)),
            0,
            np.zeros(max(n_events, 1), dtype=np.int64),
            max(n_events, 32),
        )
        return code, t, y.copy(), ev, steps, hn

    return Integrator(integrate, integrate_ws, rk_step, _dense_eval)
