"""Compiled adaptive integrator (DOP853) with directional event location.

The Butcher tableau is scipy's (``scipy.integrate._ivp.dop853_coefficients``),
so the stepping and the error estimate are those of ``solve_ivp(method="DOP853")``;
the step-size controller follows scipy's ``RungeKutta._step_impl``.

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
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _c

N_STAGES = _c.N_STAGES
N_EXT = _c.N_STAGES_EXTENDED
A = np.ascontiguousarray(_c.A[:N_STAGES, :N_STAGES])
B = np.ascontiguousarray(_c.B)
C = np.ascontiguousarray(_c.C[:N_STAGES])
A_EXTRA = np.ascontiguousarray(_c.A[N_STAGES + 1:])
C_EXTRA = np.ascontiguousarray(_c.C[N_STAGES + 1:])
D_DENSE = np.ascontiguousarray(_c.D)
E3 = np.ascontiguousarray(_c.E3)
E5 = np.ascontiguousarray(_c.E5)

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERR_EXPONENT = -1.0 / 8.0

# rows of the integrate_ws workspace: K (13), extra stages (3), dense coefficients (7), 4 vectors
WS_ROWS = N_STAGES + 15

# integrate() return codes
REACHED_END = 0
EVENT = 1
MAX_STEPS = 2
STEP_UNDERFLOW = 3


@njit(cache=True)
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
    return abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * n)


@njit(cache=True)
def _crossed(g0, g1, direction):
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


def make_integrator(rhs, events):
    """Build ``integrate`` and ``rk_step`` specialised to ``rhs`` and ``events``.

    ``rhs`` and ``events`` must be ``numba.njit`` functions defined at module
    level.  The returned functions are closures over them, which numba compiles
    with direct calls and caches on disk (a function passed as an argument
    would be a dynamic global and defeat the cache).
    """
    @njit(cache=True)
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

    @njit(cache=True)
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

    @njit(cache=True)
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

    @njit(cache=True)
    def _locate(k, direction, t, y, h, g_lo, g_hi, args, F, yt, gbuf):
        """Root of guard ``k`` on the step [t, t+h] by Illinois on the dense output."""
        a = 0.0
        b = h
        fa = g_lo
        fb = g_hi
        side = 0
        tol = 4.0 * 2.220446049250313e-16 * max(abs(t), abs(t + h), 1e-300)
        for _ in range(200):
            if b - a <= tol:
                break
            tau = (a * fb - b * fa) / (fb - fa)
            if not (a < tau < b):
                tau = 0.5 * (a + b)
            _dense_eval(tau / h, y, F, yt)
            events(t + tau, yt, args, gbuf)
            ft = gbuf[k]
            if _crossed(fa, ft, direction) or ft == 0.0:
                b = tau
                fb = ft
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a = tau
                fa = ft
                if side == 1:
                    fb *= 0.5
                side = 1
        return b

    @njit(cache=True)
    def integrate_ws(n_events, directions, t0, y0, t_end, args, rtol, atol, h0, max_steps, max_step, n_err, W, G):
        """``integrate`` with caller-provided workspace: W (WS_ROWS x n), G (3 x max(n_events, 1)).

        The returned state is a row of W: copy it before W is reused.
        """
        n = y0.shape[0]
        ne = n if n_err < 0 else n_err
        K = W[0:N_STAGES + 1]
        KX = W[N_STAGES + 1:N_STAGES + 4]
        F = W[N_STAGES + 4:N_STAGES + 11]
        ytmp = W[N_STAGES + 11]
        y = W[N_STAGES + 12]
        y_new = W[N_STAGES + 13]
        yt = W[N_STAGES + 14]
        for i in range(n):
            y[i] = y0[i]
        t = t0
        rhs(t, y, args, K[0])
        g_old = G[0]
        g_new = G[1]
        gbuf = G[2]
        if n_events > 0:
            events(t, y, args, g_old)
        h_abs = min(abs(h0), abs(t_end - t0)) if t_end > t0 else 0.0
        if h_abs <= 10.0 * abs(np.nextafter(t, np.inf) - t):
            # empty or round-off-sized interval: nothing to integrate
            return REACHED_END, max(t, t_end), y, -1, 0, h0
        steps = 0
        while steps < max_steps:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            if h_abs < min_step:
                return STEP_UNDERFLOW, t, y, -1, steps, h_abs
            rejected = False
            while True:
                h = min(h_abs, max_step)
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
                        fac = min(MAX_FACTOR, SAFETY * en ** ERR_EXPONENT)
                    if rejected:
                        fac = min(1.0, fac)
                    h_next = h * fac
                    break
                h_abs = h * max(MIN_FACTOR, SAFETY * en ** ERR_EXPONENT)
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
                    if _crossed(g_old[k], g_new[k], directions[k]):
                        if not have_dense:
                            _dense(t, y, h, y_new, args, K, KX, F, ytmp)
                            have_dense = True
                        tau = _locate(k, directions[k], t, y, h, g_old[k], g_new[k], args, F, yt, gbuf)
                        if best < 0 or tau < best_tau:
                            best = k
                            best_tau = tau
                if best >= 0:
                    if best_tau >= h:
                        for i in range(n):
                            yt[i] = y_new[i]
                    else:
                        # the event state from a fresh step of size tau: full order, and its stages
                        # never straddle the event (a kink of the vector field there, e.g. take-off
                        # or a sign change inside a quadrature integrand, does not pollute it)
                        rk_step(t, y, best_tau, args, K, ytmp, yt)
                    return EVENT, t + best_tau, yt, best, steps, h_next
                for k in range(n_events):
                    g_old[k] = g_new[k]
            t = t + h
            for i in range(n):
                y[i] = y_new[i]
                K[0, i] = K[N_STAGES, i]
            h_abs = h_next
            if last:
                return REACHED_END, t_end, y, -1, steps, h_abs
        return MAX_STEPS, t, y, -1, steps, h_abs

    @njit(cache=True)
    def integrate(n_events, directions, t0, y0, t_end, args, rtol, atol, h0, max_steps, max_step=np.inf,
                  n_err=-1):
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
        G = np.empty((3, max(n_events, 1)))
        code, t, y, ev, steps, hn = integrate_ws(n_events, directions, t0, y0, t_end, args, rtol, atol, h0,
                                                 max_steps, max_step, n_err, W, G)
        return code, t, y.copy(), ev, steps, hn

    return Integrator(integrate, integrate_ws, rk_step)
