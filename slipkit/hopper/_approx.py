"""Compiled kernel of the hopper's approximate map: the active-SLIP closed form with the Appendix's TD/TO treatment.

apex (COM) → ballistic COM fall to the touchdown height of the COM with the leg at θ_TD, ℓ0
(the leg at rest relative to the body, so every point moves with the COM) → touchdown:
``IMPACT_PAPER`` the body starts the stance with the COM velocity (the Appendix: no impact at
touchdown; its "energy loss at take-off" is the COM formula below), ``IMPACT_EXACT`` the closed-
form plastic impact (:func:`slipkit.hopper._fields.impact_exact`) → stance of the body as the
active SLIP of the body mass (:func:`slipkit.aslip._approx.pfl_stride`, ``method`` paper or
improved), started from a virtual apex whose ballistic fall arrives with the post-impact body
velocity → take-off: COM velocity = (M v_body + m ℓ_l θ̇ e_θ)/(M + m) (the Appendix formula in
the paper's frame, PAPER-NOTES) → ballistic COM apex.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..aslip._approx import pfl_stride
from ..status import StepStatus as S
from ._fields import impact_exact
from ._layout import IMPACT_EXACT

__all__ = ["approx_stride", "approx_rows", "approx_rows_par"]


@njit(cache=True, error_model="numpy")
def approx_touchdown(a, th, K, impact):
    """(code, t_fall, x_foot, virtual body apex x, y, ẋ, θ̇_TD, ℓ̇_TD, impact loss) of the approximate touchdown.

    The virtual apex is the body apex whose ballistic fall arrives at the touchdown point with
    the post-impact body velocity (so the active-SLIP kernel starts its stance from that state);
    code OUTSIDE_VALIDITY if that velocity is not downward.
    """
    M, m, ll, g, ell0 = K[0], K[1], K[4], K[5], K[6]
    mu = m / (M + m)
    c = math.cos(th)
    s = math.sin(th)
    x_a, y_a, dx_a = a[0], a[1], a[2]
    y_td = (ell0 - mu * (ell0 - ll)) * s            # COM height at touchdown
    if not (y_a > y_td):
        return S.APEX_BELOW_TOUCHDOWN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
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
        ke1 = 0.5 * M * (ld * ld + ell0 * ell0 * thd * thd) + 0.5 * (m * ll * ll + K[3]) * thd * thd
        loss = ke0 - ke1
    else:
        ld = vx * c + vy * s
        thd = (-vx * s + vy * c) / ell0
    if not (vy < 0.0):
        return S.OUTSIDE_VALIDITY, tf, x_foot, 0.0, 0.0, vx, thd, ld, loss
    tv = -vy / g
    yv = ell0 * s + 0.5 * vy * vy / g
    xv = x_foot + ell0 * c - vx * tv
    return S.OK, tf, x_foot, xv, yv, vx, thd, ld, loss


@njit(cache=True, error_model="numpy")
def attitude_torque(a, th, tf, K):
    """The stance attitude torque τ_c = -k_p φ_TD - k_d φ̇_TD predicted from the apex record a.

    In flight the angular momentum about the COM, L = J φ̇ + I_rel θ̇ with the relative inertia
    I_rel = J_l + M m/(M + m) (ℓ - ℓ_l)², is conserved; the hip PD brings the leg from θ_a to θ_TD
    and to rest, so φ̇_TD = L/J and φ_TD = φ_a + (L t_f - I_rel(ℓ0) (θ_TD - θ_a))/J.
    """
    M, m, J, Jl, ll, ell0 = K[0], K[1], K[2], K[3], K[4], K[6]
    Ia = Jl + M * m / (M + m) * (a[7] - ll) ** 2
    I0 = Jl + M * m / (M + m) * (ell0 - ll) ** 2
    L = J * a[4] + Ia * a[6]
    phi_td = a[3] + (L * tf - I0 * (th - a[5])) / J
    return -K[25] * phi_td - K[26] * (L / J)


@njit(cache=True, error_model="numpy")
def approx_stance_samples(a, th, lc1, lc2, K, PA, method, impact, ts, arecs):
    """The approximate stance state (ℓ, ℓ̇, θ, θ̇, ℓ_act, ℓ_c) at touchdown-clock times ``ts`` (into arecs.sample)."""
    code, tf, x_foot, xv, yv, vx, thd, ld, loss = approx_touchdown(a, th, K, impact)
    for i in range(ts.shape[0]):
        if code == S.OK:
            pfl_stride(xv, yv, vx, th, lc1, lc2, PA, method, False, arecs[i], ts[i])
    return code


@njit(cache=True, error_model="numpy")
def approx_stride(a, th, lc1, lc2, K, PA, method, impact, use_att, out, arec):
    M, m, ll, g, ell0, retract = K[0], K[1], K[4], K[5], K[6], K[23]
    mu = m / (M + m)
    c = math.cos(th)
    s = math.sin(th)
    code, tf, x_foot, xv, yv, vx, thd_td, ld_td, loss = approx_touchdown(a, th, K, impact)
    out.n_torque_sat = 0.0
    out.n_current_sat = 0.0
    if code == S.APEX_BELOW_TOUCHDOWN:
        out.status = code
        return code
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
    out.l_nl_td = (M / K[9]) * (g * s - ell0 * thd_td * thd_td)
    if code != S.OK:
        out.status = code
        return code
    st = pfl_stride(xv, yv, vx, th, lc1, lc2, PA, method, False, arec)
    if arec.reached_bottom > 0.5:
        out.reached_bottom = 1.0
        out.t_bottom = arec.t_bottom
    if not (st == S.OK or st == S.LIFTOFF_VELOCITY_NONPOSITIVE):
        out.status = st
        return st
    l = arec.takeoff_polar[0]
    ldo = arec.takeoff_polar[1]
    thdo = arec.takeoff_polar[2]
    tho = arec.theta_takeoff
    if use_att:
        # eq. (21) corrected: the constant attitude torque τ_c of the stance deflects the leg angle by θ_φ,
        # I_s θ̈_φ - I_s (g/ℓ0) θ_φ = -τ_c (the leg's own inertia and weight are cancelled by the hip)
        tau_c = attitude_torque(a, th, tf, K)
        Is = M * ell0 * ell0 + m * ll * ll + K[3]
        lam = math.sqrt(g / ell0)
        T = arec.t_takeoff
        tho += -(tau_c / (Is * lam * lam)) * (math.cosh(lam * T) - 1.0)
        thdo += -(tau_c / (Is * lam)) * math.sinh(lam * T)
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
    out.t_takeoff = arec.t_takeoff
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
        out.status = S.NONFINITE
        return S.NONFINITE
    if not (vyc > 0.0):
        out.status = S.LIFTOFF_VELOCITY_NONPOSITIVE
        return S.LIFTOFF_VELOCITY_NONPOSITIVE
    if not (vxc > 0.0):
        out.status = S.NEGATIVE_FORWARD_SPEED
        return S.NEGATIVE_FORWARD_SPEED
    tu = vyc / g
    out.t_apex = arec.t_takeoff + tu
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
    out.status = S.OK
    return S.OK


@njit(cache=True, error_model="numpy")
def aslip_params(K):
    """The active-SLIP parameter tuple of the body (M, ℓ0, ℓ_k0, ℓ_k,min, k, v_c, lc_max, lact_max, vact_max, g)."""
    return (K[0], K[6], K[7], K[8], K[9], K[10], K[11], K[12], K[13], K[5])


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
