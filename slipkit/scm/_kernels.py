"""Compiled kernels of the SLIP-SCM return maps.

Parameter tuple ``P = (k, d, m, l0, l1, l2, g, theta1, omega)`` (see
``ScmParams._kernel_args``).  Times in stance are on the touchdown clock.

Stance (eq. 4):  ÿ = -g - (k/m)(y - l0 - r(θ(t))) - (d/m) ẏ.
Phase 1: the crank moves from θ1 toward θ2 at |ω| until it reaches θ2 (t*) or
until the bottom (ẏ = 0), whichever is first.  Phase 2: the crank is locked
at θ_L, the stance is a damped linear oscillator with a closed form.  For
l1 = l2, r(t) = 2 l1 cos(θ1 + Ωt) is sinusoidal and phase 1 is closed form
too (linear ODE with sinusoidal forcing); otherwise phase 1 is integrated
with the compiled DOP853 of :mod:`slipkit.integrate`.

Lift-off is the first upward crossing of h = k(y - l0 - r) + d ẏ after the
bottom (eq. 12).  After the bottom h rises monotonically until its next
maximum, whose time is explicit, so the root is bracketed and unique.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..integrate import EVENT, MAX_STEPS, REACHED_END, make_integrator

# status codes (mirror slipkit.maps.StepStatus)
OK = 0
APEX_BELOW_TOUCHDOWN = 1
NO_LIFTOFF = 2
LIFTOFF_VELOCITY_NONPOSITIVE = 3
NEXT_APEX_BELOW_TOUCHDOWN = 4
LEG_FORCE_NONPOSITIVE = 5
S_MAX_STEPS = 100
S_SOLVER_FAILED = 101

# methods
EXACT_AUTO = 0      # closed form when l1 == l2 and not resonant, else integrate phase 1
EXACT_NUMERIC = 1   # always integrate phase 1
APPROX = 2          # Section III: instantaneous crank (r jumps to r2 at touchdown)

N_OUT = 10  # status, apex, y_lo, v_lo, t_td, t_b, t_lo, theta_lock, reached, t_star

_EPS = 2.220446049250313e-16


@njit(cache=True)
def crank_r(theta, l1, l2):
    s = (l1 / l2) * math.sin(theta)
    return l1 * math.cos(theta) + l2 * math.sqrt(1.0 - s * s)


@njit(cache=True)
def crank_dr(theta, l1, l2):
    """dr/dθ."""
    s = math.sin(theta)
    return -l1 * s - l1 * l1 * s * math.cos(theta) / math.sqrt(l2 * l2 - l1 * l1 * s * s)


# ---------------------------------------------------------------- phase 2
@njit(cache=True)
def _osc_coeffs(y2, v2, r_l, P):
    k, d, m, l0 = P[0], P[1], P[2], P[3]
    g = P[6]
    s = d / (2.0 * m)
    w02 = k / m
    wd = math.sqrt(w02 - s * s)
    y_eq = l0 + r_l - g / w02
    a1 = y2 - y_eq
    a2 = (v2 + s * a1) / wd
    b1 = v2
    b2 = -(wd * a1 + s * a2)
    return s, wd, y_eq, a1, a2, b1, b2


@njit(cache=True)
def _osc_eval(tau, s, wd, y_eq, a1, a2, b1, b2):
    e = math.exp(-s * tau)
    c = math.cos(wd * tau)
    sn = math.sin(wd * tau)
    return e * (a1 * c + a2 * sn) + y_eq, e * (b1 * c + b2 * sn)


@njit(cache=True)
def _h_eval(tau, s, wd, c1, c2, mg):
    return math.exp(-s * tau) * (c1 * math.cos(wd * tau) + c2 * math.sin(wd * tau)) - mg


@njit(cache=True)
def phase2(y2, v2, r_l, P, newton_steps):
    """Locked-crank stance from (y2, v2 <= 0).

    Returns (code, tau_b, tau_lo, y_lo, v_lo) with tau measured from the start
    of the phase.  ``newton_steps < 0``: the exact root of h (bracketed);
    ``newton_steps = n >= 1``: n Newton steps on h from 2 tau_b (paper eq. 13).
    """
    k, d, m = P[0], P[1], P[2]
    g = P[6]
    s, wd, y_eq, a1, a2, b1, b2 = _osc_coeffs(y2, v2, r_l, P)
    c1 = k * a1 + d * b1
    c2 = k * a2 + d * b2
    mg = m * g
    if v2 < 0.0:
        xb = math.atan2(-b1, b2)
        tau_b = xb / wd
        # cos, sin of wd*tau_b straight from the atan2 arguments (no trig)
        rb = math.hypot(b1, b2)
        hb = math.exp(-s * tau_b) * (c1 * b2 - c2 * b1) / rb - mg
    else:
        tau_b = 0.0
        hb = c1 - mg
    if hb >= 0.0:
        return LEG_FORCE_NONPOSITIVE, tau_b, 0.0, 0.0, 0.0
    if newton_steps >= 0:
        t = 2.0 * tau_b
        for _ in range(newton_steps):
            y, v = _osc_eval(t, s, wd, y_eq, a1, a2, b1, b2)
            h = _h_eval(t, s, wd, c1, c2, mg)
            acc = -g - h / m
            dh = k * v + d * acc
            t = t - h / dh
        if not (t > tau_b) or not math.isfinite(t):
            return NO_LIFTOFF, tau_b, 0.0, 0.0, 0.0
        y, v = _osc_eval(t, s, wd, y_eq, a1, a2, b1, b2)
        return OK, tau_b, t, y, v
    # first maximum of h after the bottom: wd*tau - phi = -atan(s/wd) + 2 pi n
    phi = math.atan2(c2, c1)
    base = (phi - math.atan(s / wd)) / wd
    period = 2.0 * math.pi / wd
    n = math.ceil((tau_b - base) / period)
    tau_m = base + n * period
    if tau_m <= tau_b:
        tau_m += period
    R = math.hypot(c1, c2)
    em = math.exp(-s * tau_m)
    # h at its maximum, cos(wd tau_m - phi) = cos(atan(s/wd)) = wd / sqrt(wd² + s²)
    hm = em * R * wd / math.sqrt(wd * wd + s * s) - mg
    if hm < 0.0:
        return NO_LIFTOFF, tau_b, 0.0, 0.0, 0.0
    # safeguarded Newton on the monotone bracket [tau_b, tau_m]; start from the rising branch of
    # e^{-s tau} R cos(wd tau - phi) = mg with the decay frozen at tau_m: wd tau = wd tau_m + atan(s/wd) - acos(c)
    a = tau_b
    b = tau_m
    cg = mg / (em * R)
    if cg > 1.0:
        cg = 1.0
    t = tau_m + (math.atan(s / wd) - math.acos(cg)) / wd
    if not (a < t < b):
        t = 0.5 * (a + b)
    dc1 = -s * c1 + wd * c2
    dc2 = -s * c2 - wd * c1
    e = 1.0
    c = 1.0
    sn = 0.0
    for _ in range(100):
        e = math.exp(-s * t)
        c = math.cos(wd * t)
        sn = math.sin(wd * t)
        ft = e * (c1 * c + c2 * sn) - mg
        if ft == 0.0:
            break
        if ft > 0.0:
            b = t
        else:
            a = t
        dft = e * (dc1 * c + dc2 * sn)
        if dft > 0.0:
            dt = ft / dft
            if abs(dt) <= 1e-8 * t:
                # converged: Newton is quadratic, so the step left after this one is
                # O((wd dt)^2) < 1e-15 t; the state moves by a first-order Taylor step
                y = e * (a1 * c + a2 * sn) + y_eq
                v = e * (b1 * c + b2 * sn)
                acc = -g - ft / m
                return OK, tau_b, t - dt, y - v * dt, v - acc * dt
            tn = t - dt
        else:
            tn = 0.5 * (a + b)
        if not (a < tn < b):
            tn = 0.5 * (a + b)
        if b - a <= 4.0 * _EPS * b:
            break
        t = tn
    y, v = _osc_eval(t, s, wd, y_eq, a1, a2, b1, b2)
    return OK, tau_b, t, y, v


# ------------------------------------------------ phase 1, closed form (l1 = l2)
@njit(cache=True)
def _p1_coeffs(y_td, v_td, om, P):
    k, d, m, l0, l1 = P[0], P[1], P[2], P[3], P[4]
    g, th1 = P[6], P[7]
    s = d / (2.0 * m)
    w02 = k / m
    wd = math.sqrt(w02 - s * s)
    R = 2.0 * l1
    c0 = l0 - g / w02
    den = (w02 - om * om) ** 2 + (2.0 * s * om) ** 2
    pc = w02 * R * (w02 - om * om) / den
    qc = w02 * R * (2.0 * s * om) / den
    yp0 = c0 + pc * math.cos(th1) + qc * math.sin(th1)
    vp0 = om * (-pc * math.sin(th1) + qc * math.cos(th1))
    ah = y_td - yp0
    bh = (v_td - vp0 + s * ah) / wd
    return s, wd, c0, pc, qc, ah, bh, den


@njit(cache=True)
def _p1_eval(t, om, th1, s, wd, c0, pc, qc, ah, bh):
    e = math.exp(-s * t)
    c = math.cos(wd * t)
    sn = math.sin(wd * t)
    ph = th1 + om * t
    cp = math.cos(ph)
    sp = math.sin(ph)
    y = e * (ah * c + bh * sn) + c0 + pc * cp + qc * sp
    v = e * ((bh * wd - s * ah) * c - (ah * wd + s * bh) * sn) + om * (-pc * sp + qc * cp)
    return y, v


@njit(cache=True)
def phase1_closed(y_td, v_td, om, t_end, P):
    """Moving crank, l1 = l2.  Returns (code, t1, y1, v1, bottom_found)."""
    k, d, l0, l1 = P[0], P[1], P[3], P[4]
    th1 = P[7]
    s, wd, c0, pc, qc, ah, bh, den = _p1_coeffs(y_td, v_td, om, P)
    dt = min(math.pi / wd, math.pi / max(abs(om), 1e-300)) / 16.0
    n = max(4, int(math.ceil(t_end / dt)))
    # a retracting crank (θ increasing, r shrinking) can unload the leg for a moment right after
    # touchdown: sample densely there (quadratic spacing); an extending crank only loads it further
    retract = om > 0.0
    if retract:
        n = max(n, 64)
    t_prev = 0.0
    v_prev = v_td
    for i in range(1, n + 1):
        t = t_end * (i / n) ** 2 if retract else t_end * i / n
        y, v = _p1_eval(t, om, th1, s, wd, c0, pc, qc, ah, bh)
        if v >= 0.0:
            a = t_prev
            b = t
            fa = v_prev
            fb = v
            side = 0
            for _ in range(200):
                if b - a <= 4.0 * _EPS * b:
                    break
                tm = (a * fb - b * fa) / (fb - fa)
                if not (a < tm < b):
                    tm = 0.5 * (a + b)
                ym, vm = _p1_eval(tm, om, th1, s, wd, c0, pc, qc, ah, bh)
                if vm >= 0.0:
                    b = tm
                    fb = vm
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a = tm
                    fa = vm
                    if side == 1:
                        fb *= 0.5
                    side = 1
            tb = b if abs(fb) <= abs(fa) else a
            yb, vb = _p1_eval(tb, om, th1, s, wd, c0, pc, qc, ah, bh)
            return OK, tb, yb, 0.0, True
        h = k * (y - l0 - 2.0 * l1 * math.cos(th1 + om * t)) + d * v
        if h >= 0.0:
            return LEG_FORCE_NONPOSITIVE, t, y, v, False
        t_prev = t
        v_prev = v
    y, v = _p1_eval(t_end, om, th1, s, wd, c0, pc, qc, ah, bh)
    return OK, t_end, y, v, False


# ----------------------------------------------- phase 1, numerical (any l1, l2)
@njit(cache=True)
def _rhs(t, z, P, out):
    k, d, m, l0, l1, l2, g, th1, om = P
    r = crank_r(th1 + om * t, l1, l2)
    out[0] = z[1]
    out[1] = -g - (k / m) * (z[0] - l0 - r) - (d / m) * z[1]


@njit(cache=True)
def _events(t, z, P, out):
    k, d, m, l0, l1, l2, g, th1, om = P
    out[0] = z[1]                                               # bottom: ẏ crosses 0 upward
    # leg unloads: h crosses a tiny threshold upward (h is exactly 0 at touchdown when d = 0, and
    # Drake's rule would ignore a guard that starts at zero, dips and comes back within one step)
    out[1] = k * (z[0] - l0 - crank_r(th1 + om * t, l1, l2)) + d * z[1] - 1e-12 * k * l0


_INTEGRATOR = make_integrator(_rhs, _events)
_DIRS = np.array([1, 1])


@njit(cache=True)
def phase1_numeric(y_td, v_td, om, t_end, P, rtol, atol):
    """Moving crank, any l1 <= l2.  Returns (code, t1, y1, v1, bottom_found)."""
    k, d, m, l0, l1, l2, g, th1, _om = P
    Pn = (k, d, m, l0, l1, l2, g, th1, om)
    z0 = np.array([y_td, v_td])
    h0 = min(t_end, 0.01 / math.sqrt(k / m))
    # guards are checked at least 16 times per half period of the fastest motion (as in phase1_closed)
    hmax = min(math.pi / math.sqrt(k / m), math.pi / abs(om)) / 16.0
    code, t, z, ev, ns, hn = _INTEGRATOR.integrate(2, _DIRS, 0.0, z0, t_end, Pn, rtol, atol, h0, 100000, hmax)
    if code == EVENT:
        if ev == 0:
            return OK, t, z[0], 0.0, True
        return LEG_FORCE_NONPOSITIVE, t, z[0], z[1], False
    if code == REACHED_END:
        return OK, t_end, z[0], z[1], False
    if code == MAX_STEPS:
        return S_MAX_STEPS, t, z[0], z[1], False
    return S_SOLVER_FAILED, t, z[0], z[1], False


# ------------------------------------------------------------------- stride
@njit(cache=True)
def stride(y_a, theta2, P, method, newton_steps, rtol, atol, out):
    """One apex-to-apex stride; fills ``out`` (N_OUT,) and returns the status."""
    k, d, m, l0, l1, l2, g, th1, omega = P
    for i in range(N_OUT):
        out[i] = 0.0
    r1 = crank_r(th1, l1, l2)
    y_td = l0 + r1
    if not (y_a > y_td):
        out[0] = APEX_BELOW_TOUCHDOWN
        return APEX_BELOW_TOUCHDOWN
    t_td = math.sqrt(2.0 * (y_a - y_td) / g)
    v_td = -g * t_td
    out[4] = t_td
    if method == APPROX:
        r_l = crank_r(theta2, l1, l2)
        out[7] = theta2
        out[8] = 1.0
        h0 = k * (r1 - r_l) + d * v_td      # y_td - l0 - r2 without the round-off of l0 + r1 - l0
        # leg force -h must be > 0 just after touchdown: h(0) < 0, or h(0) = 0 and falling
        if h0 > 0.0 or (h0 == 0.0 and k * v_td - d * g >= 0.0):
            out[0] = LEG_FORCE_NONPOSITIVE
            return LEG_FORCE_NONPOSITIVE
        code, tau_b, tau_lo, y_lo, v_lo = phase2(y_td, v_td, r_l, P, newton_steps)
        t0 = 0.0
    else:
        dth = theta2 - th1
        om = omega if dth >= 0.0 else -omega
        t_star = abs(dth) / omega
        out[9] = t_star
        w02 = k / m
        s = d / (2.0 * m)
        den = (w02 - om * om) ** 2 + (2.0 * s * om) ** 2
        closed = method == EXACT_AUTO and l1 == l2 and den > 1e-9 * w02 * w02
        # touchdown: the spring is at rest, h(0) = d ẏ_td; with d = 0 the leg loads only if h is falling
        h0 = d * v_td
        om_eff = om if t_star > 0.0 else 0.0
        dh0 = k * (v_td - om_eff * crank_dr(th1, l1, l2)) + d * (-g - h0 / m)
        if h0 > 0.0 or (h0 == 0.0 and dh0 >= 0.0):
            out[0] = LEG_FORCE_NONPOSITIVE
            return LEG_FORCE_NONPOSITIVE
        if t_star > 0.0:
            if closed:
                code, t1, y1, v1, bottom = phase1_closed(y_td, v_td, om, t_star, P)
            else:
                code, t1, y1, v1, bottom = phase1_numeric(y_td, v_td, om, t_star, P, rtol, atol)
            if code != OK:
                out[0] = code
                return code
        else:
            t1, y1, v1, bottom = 0.0, y_td, v_td, False
        theta_l = theta2 if not bottom else th1 + om * t1
        out[7] = theta_l
        out[8] = 0.0 if bottom else 1.0
        r_l = crank_r(theta_l, l1, l2)
        code, tau_b, tau_lo, y_lo, v_lo = phase2(y1, v1, r_l, P, -1)
        t0 = t1
    out[5] = t0 + tau_b
    if code != OK:
        out[0] = code
        return code
    out[6] = t0 + tau_lo
    out[2] = y_lo
    out[3] = v_lo
    if not (v_lo > 0.0):
        out[0] = LIFTOFF_VELOCITY_NONPOSITIVE
        return LIFTOFF_VELOCITY_NONPOSITIVE
    apex = y_lo + v_lo * v_lo / (2.0 * g)
    out[1] = apex
    if apex <= y_td:
        out[0] = NEXT_APEX_BELOW_TOUCHDOWN
        return NEXT_APEX_BELOW_TOUCHDOWN
    out[0] = OK
    return OK


@njit(cache=True)
def stride_scalar(y_a, theta2, P, method, newton_steps, rtol, atol):
    out = np.empty(N_OUT)
    stride(y_a, theta2, P, method, newton_steps, rtol, atol, out)
    return out


@njit(cache=True, parallel=True)
def stride_batch(y_a, theta2, P, method, newton_steps, rtol, atol):
    n = y_a.shape[0]
    out = np.empty((n, N_OUT))
    for i in prange(n):
        stride(y_a[i], theta2[i], P, method, newton_steps, rtol, atol, out[i])
    return out


@njit(cache=True)
def phase1_samples(ts, y_td, v_td, om, P, closed, rtol, atol):
    """States (y, ẏ) of the moving-crank phase at increasing times ``ts`` (touchdown clock)."""
    n = ts.shape[0]
    out = np.empty((n, 2))
    if closed:
        s, wd, c0, pc, qc, ah, bh, den = _p1_coeffs(y_td, v_td, om, P)
        for i in range(n):
            y, v = _p1_eval(ts[i], om, P[7], s, wd, c0, pc, qc, ah, bh)
            out[i, 0] = y
            out[i, 1] = v
        return out
    k, d, m, l0, l1, l2, g, th1, _om = P
    Pn = (k, d, m, l0, l1, l2, g, th1, om)
    z = np.array([y_td, v_td])
    t = 0.0
    h0 = 0.01 / math.sqrt(k / m)
    for i in range(n):
        if ts[i] > t:
            code, t, z, ev, ns, hn = _INTEGRATOR.integrate(0, _DIRS, t, z, ts[i], Pn, rtol, atol, h0, 100000)
        out[i, 0] = z[0]
        out[i, 1] = z[1]
    return out


@njit(cache=True)
def phase2_samples(taus, y2, v2, r_l, P):
    """States (y, ẏ) of the locked-crank phase at times ``taus`` from its start."""
    s, wd, y_eq, a1, a2, b1, b2 = _osc_coeffs(y2, v2, r_l, P)
    out = np.empty((taus.shape[0], 2))
    for i in range(taus.shape[0]):
        y, v = _osc_eval(taus[i], s, wd, y_eq, a1, a2, b1, b2)
        out[i, 0] = y
        out[i, 1] = v
    return out
