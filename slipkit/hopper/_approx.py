"""Compiled kernel of the hopper's approximate map: the active-SLIP closed form with the Appendix's TD/TO treatment.

apex (COM) → ballistic COM fall to the touchdown height of the COM with the leg at θ_TD, ℓ0
(the leg at rest relative to the body, so every point moves with the COM) → touchdown:
``IMPACT_PAPER`` the body starts the stance with the COM velocity (the Appendix: no impact at
touchdown; its "energy loss at take-off" is the COM formula below), ``IMPACT_EXACT`` the closed-
form plastic impact (:func:`slipkit.hopper._systems.impact_exact`) → stance of the body as the
active SLIP of the body mass (:func:`slipkit.aslip.compiled.pfl_stride`, ``method`` paper or
improved), started from a virtual apex whose ballistic fall arrives with the post-impact body
velocity → take-off: COM velocity = (M v_body + m ℓ_l θ̇ e_θ)/(M + m) (the Appendix formula in
the paper's frame, docs/paper-notes.md) → ballistic COM apex.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..aslip.compiled import AT_BOTTOM, pfl_head, pfl_resume, pfl_run, pfl_stride
from ..control._kernels import FAIL_RES
from ..status import StepStatus as Status
from ._outputs import IMPACT_EXACT
from ._systems import impact_exact
from .params import PARAM

__all__ = [
    "approx_stride",
    "approx_one",
    "approx_rows",
    "approx_rows_par",
    "attitude_deflection",
    "takeoff_shift",
    "apex_rows_args",
]


@njit(cache=True, error_model="numpy")
def approx_touchdown(a, th, K, impact):
    """(code, t_fall, x_foot, virtual body apex x, y, ẋ, θ̇_TD, ℓ̇_TD, impact loss) of the approximate touchdown.

    The virtual apex is the body apex whose ballistic fall arrives at the touchdown point with
    the post-impact body velocity (so the active-SLIP kernel starts its stance from that state);
    code OUTSIDE_VALIDITY if that velocity is not downward (or its fall height is below round-off).
    """
    M, m, ll, g, ell0 = K[PARAM.M], K[PARAM.m], K[PARAM.ell_l], K[PARAM.g], K[PARAM.ell0]
    mu = m / (M + m)
    c = math.cos(th)
    s = math.sin(th)
    x_a, y_a, dx_a = a[0], a[1], a[2]
    y_td = (ell0 - mu * (ell0 - ll)) * s  # COM height at touchdown
    if not (y_a > y_td):
        return Status.APEX_BELOW_TOUCHDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    tf = math.sqrt(2.0 * (y_a - y_td) / g)
    vx = dx_a
    vy = -g * tf
    xb = x_a + dx_a * tf + mu * (ell0 - ll) * c
    x_foot = xb - ell0 * c
    loss = 0.0
    if impact == IMPACT_EXACT:
        zf = np.zeros(10)
        zf[3] = th
        zf[4] = ell0
        zf[5] = vx
        zf[6] = vy
        post = np.empty(6)
        impact_exact(zf, K[0:6], post)
        ld, thd = post[4], post[3]
        vx = ld * c - ell0 * thd * s
        vy = ld * s + ell0 * thd * c
        ke0 = 0.5 * (M + m) * (dx_a * dx_a + g * tf * g * tf)
        ke1 = 0.5 * M * (ld * ld + ell0 * ell0 * thd * thd) + 0.5 * (m * ll * ll + K[PARAM.J_l]) * thd * thd
        loss = ke0 - ke1
    else:
        ld = vx * c + vy * s
        thd = (-vx * s + vy * c) / ell0
    if not (vy < 0.0):
        return Status.OUTSIDE_VALIDITY, tf, x_foot, 0.0, 0.0, vx, thd, ld, loss
    tv = -vy / g
    yv = ell0 * s + 0.5 * vy * vy / g
    xv = x_foot + ell0 * c - vx * tv
    if not (yv > ell0 * s):
        # the post-impact downward speed is below round-off: no virtual apex above the touchdown height
        return Status.OUTSIDE_VALIDITY, tf, x_foot, 0.0, 0.0, vx, thd, ld, loss
    return Status.OK, tf, x_foot, xv, yv, vx, thd, ld, loss


@njit(cache=True, error_model="numpy")
def attitude_torque(a, th, tf, thd_td, K):
    """The stance attitude torque τ_c = k_ff τ_ff - k_p φ_TD - k_d φ̇_TD predicted from the apex record a.

    ``thd_td`` is the (predicted) post-impact leg rate; τ_ff = -I_rel(ℓ0) θ̇_TD / (π √(M/k)) (Mℓ0² + I_l)/(Mℓ0²),
    as the simulator's touchdown sets it under ``hip="massless-leg"``
    (:func:`slipkit.hopper._systems.attitude_feedforward`).

    In flight the angular momentum about the COM, L = J φ̇ + I_rel θ̇ with the relative inertia
    I_rel = J_l + M m/(M + m) (ℓ - ℓ_l)², is conserved; the hip PD brings the leg from θ_a to θ_TD
    and to rest, so φ̇_TD = L/J and φ_TD = φ_a + (L t_f - I_rel(ℓ0) (θ_TD - θ_a))/J.
    """
    M, m, J, Jl, ll, ell0 = K[PARAM.M], K[PARAM.m], K[PARAM.J], K[PARAM.J_l], K[PARAM.ell_l], K[PARAM.ell0]
    Ia = Jl + M * m / (M + m) * (a[7] - ll) ** 2
    I0 = Jl + M * m / (M + m) * (ell0 - ll) ** 2
    L = J * a[4] + Ia * a[6]
    phi_td = a[3] + (L * tf - I0 * (th - a[5])) / J
    # the simulator's attitude_feedforward at ℓ = ℓ0, the hip cancelling the leg's inertia (the stance modelled here)
    ff = -I0 * thd_td / (math.pi * math.sqrt(M / K[PARAM.k])) * (M * ell0**2 + m * ll**2 + Jl) / (M * ell0**2)
    return K[PARAM.kff_att] * ff - K[PARAM.kp_att] * phi_td - K[PARAM.kd_att] * (L / J)


#: RK4 steps of the attitude deflection over the stance (on the study's jumps 8 steps are within 2e-6
#: relative of 96: far below the approximation's own error)
N_DEFLECT = 8
#: largest take-off shift |dT| / T the first-order correction is trusted with (the study's are ~0.3 %)
MAX_SHIFT = 0.25


@njit(cache=True, error_model="numpy")
def _deflect_rhs(t, y, yd, tau_c, T, A, w, c, th0, thd0, th1, thd1, M, Il, g, ell0):
    """(ẏ, ÿ) of the attitude deflection y = δθ along the reconstructed base stance (see attitude_deflection)."""
    l = ell0 + A * math.sin(w * t) + c * t
    ld = A * w * math.cos(w * t) + c
    s = t / T
    s2 = s * s
    s3 = s2 * s
    th = (
        (2.0 * s3 - 3.0 * s2 + 1.0) * th0
        + (s3 - 2.0 * s2 + s) * T * thd0
        + (3.0 * s2 - 2.0 * s3) * th1
        + (s3 - s2) * T * thd1
    )
    return yd, -(2.0 * ld / l) * yd + (g * math.sin(th) / l) * y - tau_c / (M * l * l + Il)


@njit(cache=True, error_model="numpy")
def attitude_deflection(tau_c, t_end, T, l_to, ld_td, th_td, thd_td, th_to, thd_to, K):
    """(δθ, δθ̇) at ``t_end`` from touchdown: the leg-angle deflection by the constant stance attitude torque τ_c.

    Under ``hip="massless-leg"`` the stance leg angle obeys (Mℓ² + I_l)(θ̈ - θ̈_SLIP) = -τ_c exactly (the
    hip cancels the leg's own inertia and weight), I_l = mℓ_l² + J_l, θ̈_SLIP = -(2ℓ̇θ̇ + g cos θ)/ℓ,
    and PFL keeps ℓ(t) independent of θ.  Linearised about the active-SLIP stance:
    δθ̈ = -(2ℓ̇/ℓ) δθ̇ + (g sin θ/ℓ) δθ - τ_c/(Mℓ² + I_l), δθ(0) = δθ̇(0) = 0, integrated by RK4
    (``N_DEFLECT`` steps) along the base stance reconstructed from its ends: ℓ = ℓ0 + A sin ωt + ct
    (the PFL leg is a spring-mass of ω = √(k/M), A = ℓ̇_TD/ω, c matching the take-off length ℓ_TO
    at T), θ the cubic Hermite of (θ, θ̇) at touchdown and take-off.  Replaces the constant-
    coefficient form I_s θ̈_φ - I_s(g/ℓ0)θ_φ = -τ_c (ℓ ≡ ℓ0), which was ~16 % low on δθ and
    ~9 % high on δθ̇ at take-off (docs/decisions.md).
    """
    M, m, Jl, ll, g, ell0, k = (
        K[PARAM.M],
        K[PARAM.m],
        K[PARAM.J_l],
        K[PARAM.ell_l],
        K[PARAM.g],
        K[PARAM.ell0],
        K[PARAM.k],
    )
    Il = m * ll * ll + Jl
    w = math.sqrt(k / M)
    A = ld_td / w
    c = (l_to - ell0 - A * math.sin(w * T)) / T
    y = 0.0
    yd = 0.0
    h = t_end / N_DEFLECT
    t = 0.0
    for _ in range(N_DEFLECT):
        a1, b1 = _deflect_rhs(t, y, yd, tau_c, T, A, w, c, th_td, thd_td, th_to, thd_to, M, Il, g, ell0)
        a2, b2 = _deflect_rhs(
            t + 0.5 * h,
            y + 0.5 * h * a1,
            yd + 0.5 * h * b1,
            tau_c,
            T,
            A,
            w,
            c,
            th_td,
            thd_td,
            th_to,
            thd_to,
            M,
            Il,
            g,
            ell0,
        )
        a3, b3 = _deflect_rhs(
            t + 0.5 * h,
            y + 0.5 * h * a2,
            yd + 0.5 * h * b2,
            tau_c,
            T,
            A,
            w,
            c,
            th_td,
            thd_td,
            th_to,
            thd_to,
            M,
            Il,
            g,
            ell0,
        )
        a4, b4 = _deflect_rhs(
            t + h, y + h * a3, yd + h * b3, tau_c, T, A, w, c, th_td, thd_td, th_to, thd_to, M, Il, g, ell0
        )
        y += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        yd += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        t += h
    return y, yd


@njit(cache=True, error_model="numpy")
def takeoff_shift(dth, dthd, T, tb, l, ld, th, thd, lc1, lc2, K):
    """First-order shift dT of the take-off time by a leg-angle deflection (δθ, δθ̇) at the base take-off T.

    Take-off is the spring at rest, f = ℓ - ℓ0 - ℓ_c - ℓ_nl(θ, θ̇, ℓ) ↑ 0 with the ideal actuator
    ℓ_act = ℓ_nl + ℓ_c, ℓ_nl = (M/k)(g sin θ - ℓθ̇²); ℓ and ℓ_c do not depend on θ, so
    δf = -(M/k)(g cos θ δθ - 2ℓθ̇ δθ̇) and dT = -δf/ḟ, ḟ = ℓ̇ - ℓ̇_c - ℓ̇_nl (ℓ̇_c: the ℓ_c ramp at
    speed v_c, toward ℓ_c1 from touchdown, toward ℓ_c2 from the bottom ``tb``, if still running).
    0 if ḟ <= 0 (no crossing to move).
    """
    M, g, k, v_c = K[PARAM.M], K[PARAM.g], K[PARAM.k], K[PARAM.v_c]
    thdd = -(2.0 * ld * thd + g * math.cos(th)) / l
    lnl_d = (M / k) * (g * math.cos(th) * thd - ld * thd * thd - 2.0 * l * thd * thdd)
    lcb = lc1 if abs(lc1) <= v_c * tb else math.copysign(v_c * tb, lc1)
    lc_d = 0.0
    if tb < T:
        if abs(lc2 - lcb) > v_c * (T - tb):
            lc_d = math.copysign(v_c, lc2 - lcb)
    elif abs(lc1) > v_c * T:
        lc_d = math.copysign(v_c, lc1)
    fd = ld - lc_d - lnl_d
    if not (fd > 0.0):
        return 0.0
    dnl = (M / k) * (g * math.cos(th) * dth - 2.0 * l * thd * dthd)
    return dnl / fd


@njit(cache=True, error_model="numpy")
def approx_stance_samples(a, th, lc1, lc2, K, PA, method, impact, ts, arecs):
    """The approximate stance state (ℓ, ℓ̇, θ, θ̇, ℓ_act, ℓ_c) at touchdown-clock times ``ts`` (into arecs.sample)."""
    code, tf, x_foot, xv, yv, vx, thd, ld, loss = approx_touchdown(a, th, K, impact)
    for i in range(ts.shape[0]):
        if code == Status.OK:
            pfl_stride(xv, yv, vx, th, lc1, lc2, PA, method, False, arecs[i], ts[i])
    return code


# approx_stride stays one function (as pfl_stride): approx_pre + approx_post below are the shared-scan path's copy
@njit(cache=True, error_model="numpy")
def approx_stride(a, th, lc1, lc2, K, PA, method, impact, use_att, out, arec):
    M, m, ll, g, ell0, retract = K[PARAM.M], K[PARAM.m], K[PARAM.ell_l], K[PARAM.g], K[PARAM.ell0], K[PARAM.retract]
    s = math.sin(th)
    code, tf, x_foot, xv, yv, vx, thd_td, ld_td, loss = approx_touchdown(a, th, K, impact)
    out.n_torque_sat = 0.0
    out.n_current_sat = 0.0
    out.n_lact_over = 0.0
    out.n_vact_over = 0.0
    if code == Status.APEX_BELOW_TOUCHDOWN:
        out.status = code
        return code
    if not (abs(a[3]) < K[PARAM.phi_max]):
        # the body is already tipped at the apex (K[PARAM.phi_max] = phi_max), as the exact map
        out.status = Status.BODY_TIPPED
        return Status.BODY_TIPPED
    out.impact_loss = loss
    out.t_touchdown = tf
    out.theta_touchdown = th
    out.foot_x = x_foot
    out.touchdown[0] = th
    out.touchdown[1] = ell0
    out.touchdown[2] = 0.0
    out.touchdown[3] = thd_td
    out.touchdown[4] = ld_td
    out.touchdown[5] = 0.0
    out.l_nl_td = (M / K[PARAM.k]) * (g * s - ell0 * thd_td * thd_td)
    if code != Status.OK:
        out.status = code
        return code
    if not (vx > 0.0):
        # the body moves backward (or not forward) after touchdown: a reversal, as the exact map reports it
        out.status = Status.NEGATIVE_FORWARD_SPEED
        return Status.NEGATIVE_FORWARD_SPEED
    arec.reached_bottom = 0.0  # pfl_stride sets it only when the stance reaches its bottom
    st = pfl_stride(xv, yv, vx, th, lc1, lc2, PA, method, False, arec)
    if arec.reached_bottom > 0.5:
        out.reached_bottom = 1.0
        out.t_bottom = arec.t_bottom
    if not (st == Status.OK or st == Status.LIFTOFF_VELOCITY_NONPOSITIVE):
        out.status = st
        return st
    l = arec.takeoff_polar[0]
    ldo = arec.takeoff_polar[1]
    thdo = arec.takeoff_polar[2]
    tho = arec.theta_takeoff
    T = arec.t_takeoff
    if use_att:
        # eq. (21) corrected: the constant attitude torque τ_c of the stance deflects the leg angle by θ_φ
        # (the linear variational equation along the active-SLIP stance, attitude_deflection), and the
        # deflection moves the take-off (spring at rest: ℓ_nl depends on θ, θ̇) by dT (takeoff_shift)
        tau_c = attitude_torque(a, th, tf, thd_td, K)
        dth, dthd = attitude_deflection(tau_c, T, T, l, ld_td, th, thd_td, tho, thdo, K)
        tb = arec.t_bottom if arec.reached_bottom > 0.5 else T
        dT = takeoff_shift(dth, dthd, T, tb, l, ldo, tho, thdo, lc1, lc2, K)
        if not (abs(dT) <= MAX_SHIFT * T):
            # the first-order take-off shift is only valid for a small one (the fuzzer found T + dT <= 0)
            out.status = Status.OUTSIDE_VALIDITY
            return Status.OUTSIDE_VALIDITY
        tho, thdo, l, ldo = (
            tho + thdo * dT + dth,
            thdo - (2.0 * ldo * thdo + g * math.cos(tho)) / l * dT + dthd,
            l + ldo * dT,
            ldo + (l * thdo * thdo - g * math.sin(tho)) * dT,
        )
        T += dT
    if not (T > 0.0 and l > 0.0 and 0.0 < tho < math.pi):
        # the (shifted) take-off must leave the body above the ground with a positive stance time
        out.status = Status.OUTSIDE_VALIDITY
        return Status.OUTSIDE_VALIDITY
    co = math.cos(tho)
    so = math.sin(tho)
    xbo = x_foot + l * co
    ybo = l * so
    vxb = ldo * co - l * thdo * so
    vyb = ldo * so + l * thdo * co
    xc = (M * xbo + m * (x_foot + ll * co)) / (M + m)
    yc = (M * ybo + m * ll * so) / (M + m)
    vxc = (M * vxb - m * ll * thdo * so) / (M + m)
    vyc = (M * vyb + m * ll * thdo * co) / (M + m)
    out.t_takeoff = T
    out.takeoff[0] = xc
    out.takeoff[1] = yc
    out.takeoff[2] = vxc
    out.takeoff[3] = vyc
    out.takeoff_stance[0] = tho
    out.takeoff_stance[1] = l
    out.takeoff_stance[2] = 0.0
    out.takeoff_stance[3] = thdo
    out.takeoff_stance[4] = ldo
    out.takeoff_stance[5] = 0.0
    if not (math.isfinite(xc) and math.isfinite(yc) and math.isfinite(vxc) and math.isfinite(vyc)):
        out.status = Status.NONFINITE
        return Status.NONFINITE
    if not (vyc > 0.0):
        out.status = Status.LIFTOFF_VELOCITY_NONPOSITIVE
        return Status.LIFTOFF_VELOCITY_NONPOSITIVE
    if not (vxc > 0.0):
        out.status = Status.NEGATIVE_FORWARD_SPEED
        return Status.NEGATIVE_FORWARD_SPEED
    tu = vyc / g
    out.t_apex = T + tu
    out.apex[0] = xc + vxc * tu
    out.apex[1] = yc + 0.5 * vyc * tu
    out.apex[2] = vxc
    # the internal state at the apex is not predicted: the nominal one (upright, leg vertical, retracted)
    out.apex[3] = 0.0
    out.apex[4] = 0.0
    out.apex[5] = 0.5 * math.pi
    out.apex[6] = 0.0
    out.apex[7] = ell0 - retract
    out.apex[8] = 0.0
    out.status = Status.OK
    return Status.OK


@njit(cache=True, error_model="numpy")
def approx_pre(a, th, K, impact, out):
    """(code, t_fall, x_foot, virtual apex x, y, ẋ, θ̇_TD, ℓ̇_TD) of :func:`approx_stride` before the stance."""
    M, g, ell0 = K[PARAM.M], K[PARAM.g], K[PARAM.ell0]
    s = math.sin(th)
    code, tf, x_foot, xv, yv, vx, thd_td, ld_td, loss = approx_touchdown(a, th, K, impact)
    out.n_torque_sat = 0.0
    out.n_current_sat = 0.0
    out.n_lact_over = 0.0
    out.n_vact_over = 0.0
    if code == Status.APEX_BELOW_TOUCHDOWN:
        out.status = code
        return code, tf, x_foot, xv, yv, vx, thd_td, ld_td
    if not (abs(a[3]) < K[PARAM.phi_max]):
        # the body is already tipped at the apex (K[PARAM.phi_max] = phi_max), as the exact map
        out.status = Status.BODY_TIPPED
        return Status.BODY_TIPPED, tf, x_foot, xv, yv, vx, thd_td, ld_td
    out.impact_loss = loss
    out.t_touchdown = tf
    out.theta_touchdown = th
    out.foot_x = x_foot
    out.touchdown[0] = th
    out.touchdown[1] = ell0
    out.touchdown[2] = 0.0
    out.touchdown[3] = thd_td
    out.touchdown[4] = ld_td
    out.touchdown[5] = 0.0
    out.l_nl_td = (M / K[PARAM.k]) * (g * s - ell0 * thd_td * thd_td)
    if code != Status.OK:
        out.status = code
        return code, tf, x_foot, xv, yv, vx, thd_td, ld_td
    if not (vx > 0.0):
        # the body moves backward (or not forward) after touchdown: a reversal, as the exact map reports it
        out.status = Status.NEGATIVE_FORWARD_SPEED
        return Status.NEGATIVE_FORWARD_SPEED, tf, x_foot, xv, yv, vx, thd_td, ld_td
    return Status.OK, tf, x_foot, xv, yv, vx, thd_td, ld_td


@njit(cache=True, error_model="numpy")
def approx_post(st, a, th, lc1, lc2, K, use_att, out, arec, tf, x_foot, thd_td, ld_td):
    """:func:`approx_stride` from the active-SLIP stance's result ``st`` (in ``arec``) on: take-off and apex."""
    M, m, ll, g, retract = K[PARAM.M], K[PARAM.m], K[PARAM.ell_l], K[PARAM.g], K[PARAM.retract]
    ell0 = K[PARAM.ell0]
    if arec.reached_bottom > 0.5:
        out.reached_bottom = 1.0
        out.t_bottom = arec.t_bottom
    if not (st == Status.OK or st == Status.LIFTOFF_VELOCITY_NONPOSITIVE):
        out.status = st
        return st
    l = arec.takeoff_polar[0]
    ldo = arec.takeoff_polar[1]
    thdo = arec.takeoff_polar[2]
    tho = arec.theta_takeoff
    T = arec.t_takeoff
    if use_att:
        # eq. (21) corrected: the constant attitude torque τ_c of the stance deflects the leg angle by θ_φ
        # (the linear variational equation along the active-SLIP stance, attitude_deflection), and the
        # deflection moves the take-off (spring at rest: ℓ_nl depends on θ, θ̇) by dT (takeoff_shift)
        tau_c = attitude_torque(a, th, tf, thd_td, K)
        dth, dthd = attitude_deflection(tau_c, T, T, l, ld_td, th, thd_td, tho, thdo, K)
        tb = arec.t_bottom if arec.reached_bottom > 0.5 else T
        dT = takeoff_shift(dth, dthd, T, tb, l, ldo, tho, thdo, lc1, lc2, K)
        if not (abs(dT) <= MAX_SHIFT * T):
            # the first-order take-off shift is only valid for a small one (the fuzzer found T + dT <= 0)
            out.status = Status.OUTSIDE_VALIDITY
            return Status.OUTSIDE_VALIDITY
        tho, thdo, l, ldo = (
            tho + thdo * dT + dth,
            thdo - (2.0 * ldo * thdo + g * math.cos(tho)) / l * dT + dthd,
            l + ldo * dT,
            ldo + (l * thdo * thdo - g * math.sin(tho)) * dT,
        )
        T += dT
    if not (T > 0.0 and l > 0.0 and 0.0 < tho < math.pi):
        # the (shifted) take-off must leave the body above the ground with a positive stance time
        out.status = Status.OUTSIDE_VALIDITY
        return Status.OUTSIDE_VALIDITY
    co = math.cos(tho)
    so = math.sin(tho)
    xbo = x_foot + l * co
    ybo = l * so
    vxb = ldo * co - l * thdo * so
    vyb = ldo * so + l * thdo * co
    xc = (M * xbo + m * (x_foot + ll * co)) / (M + m)
    yc = (M * ybo + m * ll * so) / (M + m)
    vxc = (M * vxb - m * ll * thdo * so) / (M + m)
    vyc = (M * vyb + m * ll * thdo * co) / (M + m)
    out.t_takeoff = T
    out.takeoff[0] = xc
    out.takeoff[1] = yc
    out.takeoff[2] = vxc
    out.takeoff[3] = vyc
    out.takeoff_stance[0] = tho
    out.takeoff_stance[1] = l
    out.takeoff_stance[2] = 0.0
    out.takeoff_stance[3] = thdo
    out.takeoff_stance[4] = ldo
    out.takeoff_stance[5] = 0.0
    if not (math.isfinite(xc) and math.isfinite(yc) and math.isfinite(vxc) and math.isfinite(vyc)):
        out.status = Status.NONFINITE
        return Status.NONFINITE
    if not (vyc > 0.0):
        out.status = Status.LIFTOFF_VELOCITY_NONPOSITIVE
        return Status.LIFTOFF_VELOCITY_NONPOSITIVE
    if not (vxc > 0.0):
        out.status = Status.NEGATIVE_FORWARD_SPEED
        return Status.NEGATIVE_FORWARD_SPEED
    tu = vyc / g
    out.t_apex = T + tu
    out.apex[0] = xc + vxc * tu
    out.apex[1] = yc + 0.5 * vyc * tu
    out.apex[2] = vxc
    # the internal state at the apex is not predicted: the nominal one (upright, leg vertical, retracted)
    out.apex[3] = 0.0
    out.apex[4] = 0.0
    out.apex[5] = 0.5 * math.pi
    out.apex[6] = 0.0
    out.apex[7] = ell0 - retract
    out.apex[8] = 0.0
    out.status = Status.OK
    return Status.OK


@njit(cache=True, error_model="numpy")
def aslip_params(K):
    """The active-SLIP parameter tuple of the body (M, ℓ0, ℓ_k0, ℓ_k,min, k, v_c, lc_max, lact_max, vact_max, g)."""
    return (
        K[PARAM.M],
        K[PARAM.ell0],
        K[PARAM.ellk0],
        K[PARAM.ellk_min],
        K[PARAM.k],
        K[PARAM.v_c],
        K[PARAM.lc_max],
        K[PARAM.lact_max],
        K[PARAM.vact_max],
        K[PARAM.g],
    )


@njit(cache=True, error_model="numpy")
def approx_one(a, u, K, method, impact, use_att, out, arec):
    """One row into the one-record arrays ``out`` (hopper) and ``arec`` (active-SLIP scratch): the scalar step."""
    approx_stride(a, u[0], u[1], u[2], K, aslip_params(K), method, impact, use_att, out[0], arec[0])


@njit(cache=True, error_model="numpy")
def approx_rows(A, U, K, method, impact, use_att, out, arecs):
    PA = aslip_params(K)
    for i in range(A.shape[0]):
        approx_stride(A[i], U[i, 0], U[i, 1], U[i, 2], K, PA, method, impact, use_att, out[i], arecs[i])
    return out


@njit(cache=True, error_model="numpy", parallel=True)
def approx_rows_par(A, U, K, method, impact, use_att, out, arecs):
    PA = aslip_params(K)
    for i in prange(A.shape[0]):
        approx_stride(A[i], U[i, 0], U[i, 1], U[i, 2], K, PA, method, impact, use_att, out[i], arecs[i])
    return out


@njit(cache=True, error_model="numpy")
def apex_rows_args(U, args, R, ok):
    """Eq. (16) residual rows of one approximate jump per control row U (B, 3), in the shared optimiser's form.

    ``args`` = (a, K, method, impact, use_att, y_t, ẋ_t, sy, sẋ, out, arec): the apex record
    ``a`` (9), the kernel's parameters and options, the target COM (y, ẋ) and its scales, and
    one hopper and one active-SLIP scratch record (rows run in turn on them).  R[b] =
    ((y' - y_t)/sy, (ẋ' - ẋ_t)/sẋ) of the next COM apex, ok[b] = 1 where the jump succeeds;
    failing rows get (FAIL_RES, FAIL_RES) (as the ``step_batch`` path of the controller).
    """
    a, K, method, impact, use_att, y_t, dx_t, sy, sdx, out, arec = args
    PA = aslip_params(K)
    rec = out[0]
    ar = arec[0]
    # consecutive rows of one (θ_TD, ℓ_c1) (a scan's ℓ_c2 axis) share the fall, the touchdown and the stance
    # before the bottom (ℓ_c2 acts from the bottom on): the same arithmetic as approx_stride per row
    have = False
    th_s = 0.0
    l1_s = 0.0
    pre = (0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    sst = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, 0.0, 0.0, 0.0, True, 0.0)
    x_f = 0.0
    tb = 0.0
    thb = 0.0
    for b in range(U.shape[0]):
        th, l1, l2 = U[b, 0], U[b, 1], U[b, 2]
        if not (have and th == th_s and l1 == l1_s):
            have = False
            pre = approx_pre(a, th, K, impact, rec)
            if pre[0] == Status.OK:
                ar.reached_bottom = 0.0
                code, st0, x_f = pfl_head(pre[3], pre[4], pre[5], th, l1, l2, PA, False, ar)
                if code == Status.OK and st0[7]:
                    code, sst = pfl_run(st0, l2, PA, method, ar, -1.0, x_f, True)
                    if code == AT_BOTTOM:
                        have = True
                        th_s, l1_s = th, l1
                        tb = ar.t_bottom
                        thb = ar.theta_bottom
        if have:
            ar.reached_bottom = 1.0
            ar.t_bottom = tb
            ar.theta_bottom = thb
            sp = pfl_resume(sst, l2, PA, method, ar, x_f)
            st = approx_post(sp, a, th, l1, l2, K, use_att, rec, ar, pre[1], pre[2], pre[6], pre[7])
        else:
            st = approx_stride(a, th, l1, l2, K, PA, method, impact, use_att, rec, ar)
        if st == Status.OK:
            R[b, 0] = (rec.apex[1] - y_t) / sy
            R[b, 1] = (rec.apex[2] - dx_t) / sdx
            ok[b] = 1
        else:
            R[b, 0] = FAIL_RES
            R[b, 1] = FAIL_RES
            ok[b] = 0
