"""Compiled kernels of the active-SLIP exact map.

Parameter tuple ``P = (M, ell0, ellk0, ellk_min, k, v_c, lc_max, lact_max, vact_max, g)``
(``AslipParams._kernel_args``).  Stance in polar coordinates about the foot
(foot at the origin, hip at ℓ(cos θ, sin θ), θ counter-clockwise from +x), eq. (3) and (2):

    ℓ̈ = -(k/M)(ℓ - ℓ0 - ℓ_act) - g sin θ + ℓ θ̇²,   θ̈ = -2 ℓ̇ θ̇ / ℓ - g cos θ / ℓ.

Actuation modes: ``ACT_NONE`` (ℓ_act ≡ 0, passive SLIP), ``ACT_PFL``
(ℓ_act = ℓ_nl + ℓ_c, eq. 4, two-element ℓ_c schedule), ``ACT_PFL_ONLY`` (ℓ_c ≡ 0).
With ``sat`` the actuator is a rate- and position-limited state tracking ℓ_nl + ℓ_c.

ℓ_c schedule (PAPER-NOTES): ℓ_c(TD) = 0, signed ramp at v_c toward ℓ_c1; at the
bottom (ℓ̇ crosses 0 upward) the target becomes ℓ_c2 and the ramp restarts from
wherever ℓ_c has got to.  Each ramp or hold is one *segment*; under PFL without
saturation the leg length in a segment is exactly

    ℓ(τ) = ℓ0 + ℓ_c,start + u τ + A cos ωτ + B sin ωτ,   ω = sqrt(k/M)

(the paper's (5)/(6) with local time), the bottom time is explicit and only the
angle (θ, θ̇) is integrated (``fast`` path).  Every other case integrates the full
state (ℓ, ℓ̇, θ, θ̇, ℓ_act).  Two quadrature states carry the actuator work
∫|P_act| dt and ∫P_act dt, P_act = -k δ ℓ̇_act, δ = ℓ - ℓ0 - ℓ_act (spring deflection).

Guards: 0 bottom ℓ̇ ↑ (pre-bottom only), 1 take-off δ ↑, 2 forward speed ẋ ↓,
3 bottom-out δ - (ℓ_k,min - ℓ_k0) ↓, 4 body on the ground y ↓, 5 actuator velocity ℓ̇_act
crossing 0 (either way): not a phase change, the integration just restarts there so that
the quadrature of |P_act| = k|δ||ℓ̇_act| never steps across its kink (δ < 0 in stance, so
ℓ̇_act carries every sign change of P_act; using P itself would tie with take-off, δ = 0).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..integrate import EVENT, MAX_STEPS, REACHED_END, WS_ROWS, make_integrator

OK = 0
APEX_BELOW_TOUCHDOWN = 1
NO_LIFTOFF = 2
LIFTOFF_VELOCITY_NONPOSITIVE = 3
LEG_FORCE_NONPOSITIVE = 5
NEGATIVE_FORWARD_SPEED = 6
SPRING_BOTTOM_OUT = 7
SPRING_TENSION_AT_TOUCHDOWN = 8
S_MAX_STEPS = 100
S_SOLVER_FAILED = 101

ACT_NONE = 0
ACT_PFL = 1
ACT_PFL_ONLY = 2

SAT_NONE = 0      # ideal actuator
SAT_LIMITS = 1    # rate- and position-limited actuator state
SAT_NOISY = 2     # PFL law sampled at a fixed rate from noisy θ, θ̇, ℓ (zero-order hold)

# output layout
O_STATUS, O_X, O_Y, O_DX = 0, 1, 2, 3
O_TTD, O_TB, O_TTO = 4, 5, 6
O_XTO, O_YTO, O_DXTO, O_DYTO, O_THTO = 7, 8, 9, 10, 11
O_THB, O_WABS, O_WSGN, O_EPRE, O_LNLTD, O_XF, O_LTO, O_LDTO, O_THDTO = 12, 13, 14, 15, 16, 17, 18, 19, 20
# state at t_stop (trajectory sampling): ℓ, ℓ̇, θ, θ̇, ℓ_act, ℓ_c
O_SL, O_SLD, O_STH, O_STHD, O_SLA, O_SLC = 21, 22, 23, 24, 25, 26
N_OUT = 27
SAMPLED = 99   # internal code: stopped at t_stop

_DIRS = np.array([1, 1, -1, -1, -1, 0])
N_GUARDS = 6
_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def touchdown_state(x_a, y_a, dx_a, th_td, P):
    """(code, t_fall, x_foot, ℓ̇_TD, θ̇_TD) of the flight from the apex to touchdown."""
    ell0, g = P[1], P[9]
    y_td = ell0 * math.sin(th_td)
    if not (y_a > y_td):
        return APEX_BELOW_TOUCHDOWN, 0.0, 0.0, 0.0, 0.0
    tf = math.sqrt(2.0 * (y_a - y_td) / g)
    dy = -g * tf
    xr = ell0 * math.cos(th_td)
    x_f = x_a + dx_a * tf - xr
    ld = (xr * dx_a + y_td * dy) / ell0
    thd = (xr * dy - y_td * dx_a) / (ell0 * ell0)
    return OK, tf, x_f, ld, thd


@njit(cache=True)
def begin_stride(out, x_a, y_a, dx_a, th_td, P):
    """Clear ``out`` and fill the flight to touchdown; returns touchdown_state's tuple (status in out[0])."""
    for i in range(N_OUT):
        out[i] = 0.0
    out[O_TB] = -1.0          # bottom not reached
    code, tf, x_f, ld0, thd0 = touchdown_state(x_a, y_a, dx_a, th_td, P)
    out[O_STATUS] = code
    if code == OK:
        out[O_TTD] = tf
        out[O_XF] = x_f
    return code, tf, x_f, ld0, thd0


@njit(cache=True)
def l_nl(th, thd, l, P):
    """ℓ_nl = (M/k)(g sin θ - ℓ θ̇²) (eq. 4)."""
    return (P[0] / P[4]) * (P[9] * math.sin(th) - l * thd * thd)


# ------------------------------------------------------------ full state
@njit(cache=True)
def _full_terms(t, z, a):
    # a = P (10) + (lc_start, u, t_seg, pre_bottom, act, sat, gain, held ℓ_nl)
    M, ell0, k, lact_max, vact_max, g = a[0], a[1], a[4], a[7], a[8], a[9]
    lc = a[10] + a[11] * (t - a[12])
    lcd = a[11]
    act = a[14]
    sat = a[15]
    l, ld, th, thd = z[0], z[1], z[2], z[3]
    sth = math.sin(th)
    cth = math.cos(th)
    thdd = -2.0 * ld * thd / l - g * cth / l
    if act == ACT_NONE:
        la = 0.0
        lad = 0.0
    else:
        if act == ACT_PFL_ONLY:
            lc = 0.0
            lcd = 0.0
        nl = (M / k) * (g * sth - l * thd * thd)
        if sat == SAT_NOISY:
            # sampled PFL law: ℓ_nl held from the last (noisy) sample, ℓ_c continuous
            la = a[17] + lc
            lad = lcd
        elif sat == 0:
            la = nl + lc
            # ℓ̇_act = ℓ̇_nl + ℓ̇_c, ℓ̇_nl = (M/k)(g cos θ θ̇ - ℓ̇ θ̇² - 2 ℓ θ̇ θ̈)
            lad = (M / k) * (g * cth * thd - ld * thd * thd - 2.0 * l * thd * thdd) + lcd
        else:
            la = z[4]
            cmd = nl + lc
            dcmd = (M / k) * (g * cth * thd - ld * thd * thd - 2.0 * l * thd * thdd) + lcd
            if cmd > lact_max:
                ref = lact_max
                dref = 0.0
            elif cmd < -lact_max:
                ref = -lact_max
                dref = 0.0
            else:
                ref = cmd
                dref = dcmd
            lad = dref + a[16] * (ref - la)
            if lad > vact_max:
                lad = vact_max
            elif lad < -vact_max:
                lad = -vact_max
            if (la >= lact_max and lad > 0.0) or (la <= -lact_max and lad < 0.0):
                lad = 0.0
    ldd = -(k / M) * (l - ell0 - la) - g * sth + l * thd * thd
    return l, ld, th, thd, ldd, thdd, la, lad


@njit(cache=True)
def _rhs_full(t, z, a, out):
    l, ld, th, thd, ldd, thdd, la, lad = _full_terms(t, z, a)
    k, ell0 = a[4], a[1]
    out[0] = ld
    out[1] = ldd
    out[2] = thd
    out[3] = thdd
    out[4] = lad if a[15] != 0 else 0.0
    dl = l - ell0 - la
    p = -k * dl * lad
    # |P_act| written as k(-δ)|ℓ̇_act|: δ <= 0 in stance, and unlike abs(P) it stays smooth through
    # δ = 0, so the step that straddles take-off integrates it at full order (kinks of |ℓ̇_act| are
    # guard 5, where the integration restarts)
    out[5] = -k * dl * abs(lad)
    out[6] = p


@njit(cache=True)
def _ev_full(t, z, a, out):
    l, ld, th, thd, ldd, thdd, la, lad = _full_terms(t, z, a)
    ell0, ellk0, ellk_min = a[1], a[2], a[3]
    dl = l - ell0 - la
    out[0] = ld if a[13] > 0.5 else -1.0
    out[1] = dl
    out[2] = ld * math.cos(th) - l * thd * math.sin(th)
    out[3] = dl - (ellk_min - ellk0)
    out[4] = l * math.sin(th)
    out[5] = lad


_FULL = make_integrator(_rhs_full, _ev_full)


# ------------------------------------------------------------- PFL fast path
@njit(cache=True)
def seg_eval(tau, r0, u, A, B, w):
    """Closed-form leg length in a segment: (ℓ, ℓ̇, ℓ̈) at local time tau."""
    c = math.cos(w * tau)
    s = math.sin(w * tau)
    l = r0 + u * tau + A * c + B * s
    ld = u - A * w * s + B * w * c
    ldd = -w * w * (A * c + B * s)
    return l, ld, ldd


@njit(cache=True)
def seg_bottom(A, B, u, w):
    """First local time > 0 where ℓ̇ = u - Aω sin ωτ + Bω cos ωτ crosses 0 upward (inf if none)."""
    R = math.hypot(A, B)
    if R == 0.0:
        return math.inf
    q = u / (w * R)
    if q >= 1.0 or q <= -1.0:
        return math.inf
    phi = math.atan2(B, A)
    x = phi + math.pi - math.asin(q)
    # smallest representative > 0
    x = x - _TWO_PI * math.floor(x / _TWO_PI)
    if x <= 1e-14:
        x += _TWO_PI
    return x / w


@njit(cache=True)
def _pfl_terms(t, z, a):
    # a = P (10) + (t_seg, r0, u, A, B, lc_start, ω)
    M, k, g = a[0], a[4], a[9]
    w = a[16]
    tau = t - a[10]
    l, ld, ldd = seg_eval(tau, a[11], a[12], a[13], a[14], w)
    lc = a[15] + a[12] * tau
    th, thd = z[0], z[1]
    sth = math.sin(th)
    cth = math.cos(th)
    thdd = -2.0 * ld * thd / l - g * cth / l
    nl = (M / k) * (g * sth - l * thd * thd)
    la = nl + lc
    lad = (M / k) * (g * cth * thd - ld * thd * thd - 2.0 * l * thd * thdd) + a[12]
    return l, ld, th, thd, thdd, la, lad


@njit(cache=True)
def _rhs_pfl(t, z, a, out):
    l, ld, th, thd, thdd, la, lad = _pfl_terms(t, z, a)
    out[0] = thd
    out[1] = thdd
    dl = l - a[1] - la
    out[2] = -a[4] * dl * abs(lad)      # |P_act| = k(-δ)|ℓ̇_act|, smooth through take-off (see _rhs_full)
    out[3] = -a[4] * dl * lad


@njit(cache=True)
def _ev_pfl(t, z, a, out):
    l, ld, th, thd, thdd, la, lad = _pfl_terms(t, z, a)
    dl = l - a[1] - la
    out[0] = -1.0
    out[1] = dl
    out[2] = ld * math.cos(th) - l * thd * math.sin(th)
    out[3] = dl - (a[3] - a[2])
    out[4] = l * math.sin(th)
    out[5] = lad


_PFL = make_integrator(_rhs_pfl, _ev_pfl)


# ------------------------------------------------------------------ stride
@njit(cache=True)
def _finish(out, code, ev, t, l, ld, th, thd, x_f, g):
    """Map the end of stance (event ``ev`` at time t) to a status and the next apex."""
    if code == MAX_STEPS:
        return S_MAX_STEPS
    if code != EVENT and code != REACHED_END:
        return S_SOLVER_FAILED
    if code == REACHED_END:
        return NO_LIFTOFF
    if ev == 2:
        return NEGATIVE_FORWARD_SPEED
    if ev == 3:
        return SPRING_BOTTOM_OUT
    if ev == 4:
        return NO_LIFTOFF
    return takeoff_to_apex(out, t, l, ld, th, thd, x_f, g)


@njit(cache=True)
def takeoff_to_apex(out, t, l, ld, th, thd, x_f, g):
    """Write the take-off state at time t (polar ℓ, ℓ̇, θ, θ̇ about the foot x_f) and the ballistic next apex."""
    out[O_TTO] = t
    c = math.cos(th)
    s = math.sin(th)
    x = x_f + l * c
    y = l * s
    dx = ld * c - l * thd * s
    dy = ld * s + l * thd * c
    out[O_XTO] = x
    out[O_YTO] = y
    out[O_DXTO] = dx
    out[O_DYTO] = dy
    out[O_THTO] = th
    out[O_LTO] = l
    out[O_LDTO] = ld
    out[O_THDTO] = thd
    if not (dx > 0.0):
        return NEGATIVE_FORWARD_SPEED
    if not (dy > 0.0):
        return LIFTOFF_VELOCITY_NONPOSITIVE
    out[O_X] = x + dx * dy / g
    out[O_Y] = y + dy * dy / (2.0 * g)
    out[O_DX] = dx
    return OK


@njit(cache=True)
def plan_segment(t, l, ld, lc_now, target, pre_bottom, t_max, ell0, v_c, w):
    """The next ℓ_c segment from time t and leg state (ℓ, ℓ̇): a ramp toward ``target`` or a hold.

    Returns (u, duration, r0, A, B, t_end, at_bottom): the closed form
    ℓ = r0 + uτ + A cos ωτ + B sin ωτ, its end (ramp end, explicit bottom when
    ``pre_bottom``, or t_max) and whether that end is the bottom.
    """
    u, dur = _schedule_next(lc_now, target, v_c)
    r0 = ell0 + lc_now
    A = l - r0
    B = (ld - u) / w
    t_end = t + dur if dur > 0.0 else t_max
    at_bottom = False
    if pre_bottom:
        tb = t + seg_bottom(A, B, u, w)
        if tb <= t_end:
            t_end = tb
            at_bottom = True
    if t_end > t_max:
        t_end = t_max
        at_bottom = False
    return u, dur, r0, A, B, t_end, at_bottom


@njit(cache=True)
def _schedule_next(lc_now, target, v_c):
    """(u, duration) of a signed ramp from lc_now to target at speed v_c."""
    d = target - lc_now
    if d == 0.0 or v_c == 0.0:
        return 0.0, 0.0
    return (v_c if d > 0.0 else -v_c), abs(d) / v_c


@njit(cache=True)
def stride(x_a, y_a, dx_a, th_td, lc1, lc2, P, act, sat, fast, work, rtol, atol, out, t_stop, nz):
    """One apex-to-apex jump; fills ``out`` (N_OUT) and returns the status.

    With ``t_stop >= 0`` the stance stops there (if it lasts that long), the state
    is written to O_SL.. and SAMPLED is returned (used by ``trajectory``).
    ``nz = (σ_θ, σ_θ̇, σ_ℓ, period, seed)`` configures ``sat == SAT_NOISY``.  With ``work`` the
    kink guard 5 is active, so the ∫|P_act| quadrature never steps across a kink; without it
    the work states are not meaningful (the maps then report them as None).
    """
    M, ell0, ellk0, ellk_min, k, v_c, lc_max, lact_max, vact_max, g = P
    code, tf, x_f, ld0, thd0 = begin_stride(out, x_a, y_a, dx_a, th_td, P)
    if code != OK:
        return code
    w = math.sqrt(k / M)
    if act == ACT_PFL_ONLY or act == ACT_NONE:
        lc1 = 0.0
        lc2 = 0.0
    # actuator pre-positioned in flight: ℓ_act(TD) = ℓ_nl,TD (spring pre-loaded)
    la0 = 0.0
    if act != ACT_NONE:
        la0 = l_nl(th_td, thd0, ell0, P)
        out[O_LNLTD] = la0
        if la0 < 0.0:
            out[0] = SPRING_TENSION_AT_TOUCHDOWN
            return SPRING_TENSION_AT_TOUCHDOWN
        if sat == SAT_LIMITS and la0 > lact_max:
            la0 = lact_max
        if sat == SAT_NOISY:
            np.random.seed(int(nz[4]))
            la0 = l_nl(th_td + nz[0] * np.random.randn(), thd0 + nz[1] * np.random.randn(),
                       ell0 + nz[2] * np.random.randn(), P)
            if la0 < 0.0:
                la0 = 0.0
    e_pre = 0.5 * k * la0 * la0
    out[O_EPRE] = e_pre
    # leg must load just after touchdown: δ(0) = -ℓ_act(0) < 0, or = 0 and falling
    if la0 == 0.0 and ld0 >= 0.0:
        out[0] = LEG_FORCE_NONPOSITIVE
        return LEG_FORCE_NONPOSITIVE
    t_max = 4.0 * _TWO_PI / w
    sampling = t_stop >= 0.0
    if sampling and t_stop < t_max:
        t_max = t_stop
    h0 = 0.2 / w          # first step; later segments continue with the controller's proposal
    hmax = (math.pi / w) / 8.0
    t = 0.0
    lc_now = 0.0
    target = lc1
    pre_bottom = ld0 < 0.0
    if not pre_bottom:
        out[O_TB] = 0.0
        out[O_THB] = th_td
        target = lc2
    wabs = e_pre
    wsgn = e_pre
    kinks = 0
    n_guards = N_GUARDS if work else N_GUARDS - 1
    if fast and act != ACT_NONE and sat == SAT_NONE:
        l, ld, th, thd = ell0, ld0, th_td, thd0
        z = np.array([th, thd, wabs, wsgn])
        W = np.empty((WS_ROWS, 4))
        G = np.empty((3, N_GUARDS))
        while True:
            u, dur, r0, A, B, t_end, at_bottom = plan_segment(t, l, ld, lc_now, target, pre_bottom, t_max, ell0, v_c, w)
            a = (M, ell0, ellk0, ellk_min, k, v_c, lc_max, lact_max, vact_max, g, t, r0, u, A, B, lc_now, w)
            t_int = t
            while True:
                code, t1, zw, ev, ns, h0 = _PFL.integrate_ws(n_guards, _DIRS, t_int, z, t_end, a, rtol, atol, h0,
                                                               100000, hmax, 2, W, G)
                for i in range(4):
                    z[i] = zw[i]
                if code == EVENT and ev == 5:
                    # |P_act| kink: restart the integration there, same segment and arguments
                    kinks += 1
                    if kinks > 256:
                        out[0] = S_MAX_STEPS
                        return S_MAX_STEPS
                    t_int = t1
                    continue
                break
            z1 = z
            l1, ld1, ldd1 = seg_eval(t1 - t, r0, u, A, B, w)
            if sampling and code == REACHED_END and t1 >= t_max:
                out[O_SL] = l1
                out[O_SLD] = ld1
                out[O_STH] = z1[0]
                out[O_STHD] = z1[1]
                out[O_SLC] = 0.0 if act == ACT_PFL_ONLY else lc_now + u * (t1 - t)
                out[O_SLA] = l_nl(z1[0], z1[1], l1, P) + out[O_SLC]
                out[O_WABS] = z1[2]
                out[O_WSGN] = z1[3]
                out[0] = SAMPLED
                return SAMPLED
            if code != REACHED_END or t1 >= t_max:
                out[O_WABS] = z1[2]
                out[O_WSGN] = z1[3]
                st = _finish(out, code, ev, t1, l1, ld1, z1[0], z1[1], x_f, g)
                out[0] = st
                return st
            if at_bottom:
                pre_bottom = False
                out[O_TB] = t1
                out[O_THB] = z1[0]
                lc_now = target if (dur > 0.0 and t1 >= t + dur) else lc_now + u * (t1 - t)
                target = lc2
            else:
                lc_now = target       # ramp completed
            t = t1
            l, ld = l1, ld1
            z = z1
    # full state
    z = np.array([ell0, ld0, th_td, thd0, la0, wabs, wsgn])
    n_err = 5 if sat == SAT_LIMITS else 4
    held = la0
    next_sample = nz[3] if sat == SAT_NOISY else math.inf
    t_seg = t
    lc_seg = lc_now
    while True:
        u, dur = _schedule_next(lc_seg, target, v_c)
        seg_end = t_seg + dur if dur > 0.0 else t_max
        t_end = min(seg_end, t_max, next_sample)
        a = (M, ell0, ellk0, ellk_min, k, v_c, lc_max, lact_max, vact_max, g, lc_seg, u, t_seg,
             1.0 if pre_bottom else 0.0, float(act), float(sat), 40.0 * w, held)
        t_int = t
        while True:
            code, t1, z1, ev, ns, h0 = _FULL.integrate(n_guards, _DIRS, t_int, z, t_end, a, rtol, atol, h0, 100000,
                                                       hmax, n_err)
            if code == EVENT and ev == 5:
                # |P_act| kink: restart the integration there, same segment and arguments
                kinks += 1
                if kinks > 256:
                    out[0] = S_MAX_STEPS
                    return S_MAX_STEPS
                t_int = t1
                z = z1
                continue
            break
        if code == REACHED_END and t1 < min(seg_end, t_max) and t1 >= next_sample:
            # sample instant of the noisy PFL law: new held ℓ_nl; δ may jump across a guard here
            held = l_nl(z1[2] + nz[0] * np.random.randn(), z1[3] + nz[1] * np.random.randn(),
                        z1[0] + nz[2] * np.random.randn(), P)
            next_sample += nz[3]
            dl = z1[0] - ell0 - held - (lc_seg + u * (t1 - t_seg))
            t = t1
            z = z1
            if dl >= 0.0 or dl < ellk_min - ellk0:
                out[O_WABS] = z1[5]
                out[O_WSGN] = z1[6]
                st = _finish(out, EVENT, 1 if dl >= 0.0 else 3, t1, z1[0], z1[1], z1[2], z1[3], x_f, g)
                out[0] = st
                return st
            continue
        if code == EVENT and ev == 0:
            pre_bottom = False
            out[O_TB] = t1
            out[O_THB] = z1[2]
            lc_seg = lc_seg + u * (t1 - t_seg)
            t_seg = t1
            target = lc2
            t = t1
            z = z1
            continue
        if sampling and code == REACHED_END and t1 >= t_max:
            out[O_SL] = z1[0]
            out[O_SLD] = z1[1]
            out[O_STH] = z1[2]
            out[O_STHD] = z1[3]
            lcs = 0.0 if act != ACT_PFL else lc_seg + u * (t1 - t_seg)
            out[O_SLC] = lcs
            if act == ACT_NONE:
                out[O_SLA] = 0.0
            elif sat == SAT_LIMITS:
                out[O_SLA] = z1[4]
            elif sat == SAT_NOISY:
                out[O_SLA] = held + lcs
            else:
                out[O_SLA] = l_nl(z1[2], z1[3], z1[0], P) + lcs
            out[O_WABS] = z1[5]
            out[O_WSGN] = z1[6]
            out[0] = SAMPLED
            return SAMPLED
        if code != REACHED_END or t1 >= t_max:
            out[O_WABS] = z1[5]
            out[O_WSGN] = z1[6]
            st = _finish(out, code, ev, t1, z1[0], z1[1], z1[2], z1[3], x_f, g)
            out[0] = st
            return st
        lc_seg = target       # ramp completed
        t_seg = t1
        t = t1
        z = z1


@njit(cache=True)
def stride_scalar(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz):
    out = np.empty(N_OUT)
    stride(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, out, -1.0, nz)
    return out


@njit(cache=True)
def stance_samples(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, ts, nz):
    """Stance states at touchdown-clock times ``ts`` (one re-run per sample; rows of N_OUT)."""
    out = np.empty((ts.shape[0], N_OUT))
    for i in range(ts.shape[0]):
        stride(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, out[i], ts[i], nz)
    return out


@njit(cache=True, parallel=True)
def stride_batch(S, U, P, act, sat, fast, work, rtol, atol, nz):
    """Batch of jumps; with SAT_NOISY row i uses the seed nz[4] + i."""
    n = S.shape[0]
    out = np.empty((n, N_OUT))
    for i in prange(n):
        nzi = nz.copy()
        nzi[4] = nz[4] + i
        stride(S[i, 0], S[i, 1], S[i, 2], U[i, 0], U[i, 1], U[i, 2], P, act, sat, fast, work, rtol, atol, out[i], -1.0,
               nzi)
    return out
