"""The planar hopper as a hybrid automaton on the shared driver: vector fields, guards and resets.

Modes (one 10-component state, read per mode):

* ``down`` (flight, apex → touchdown), z = (x, y, φ, θ, ℓ, ẋ, ẏ, φ̇, θ̇, ℓ̇), (x, y) the body
  COM (hip).  Hip PD to θ_TD: τ = clip(-k_p (θ_TD - θ) + k_d θ̇, ±τ_max); the leg length is a
  critically damped servo (bandwidth ``omega_leg``) to ℓ0, its force F_ℓ solved with the
  accelerations (the 5-DOF equations with ℓ̈ prescribed).
* ``stance`` (foot pinned at ``foot_x``), z = (θ, ℓ, φ, θ̇, ℓ̇, φ̇, ℓ_act, ℓ̇_act, ∫e, ℓ_c).  Spring
  F_s = k (ℓ0 + ℓ_act - ℓ); ℓ_act tracks ℓ_nl + ℓ_c (PFL, eq. 4) through eq. (20) and a PID
  current loop; the ℓ_c schedule; the hip torque (``opt_hip``): the leg's inertia and weight
  cancelled (the leg angle obeys the massless-leg SLIP equation) plus a constant attitude torque
  τ_c = -k_p φ_TD - k_d φ̇_TD set at touchdown (the paper's "constant τ_hip to keep the body upright").
* ``up`` (flight, take-off → apex), as ``down`` with the leg-length servo to ℓ0 - ``retract``;
  the mode ends at the COM apex, known in closed form (the COM is ballistic).

The equations are the generated ones (:mod:`slipkit.hopper._generated`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..integrate.hybrid import END, SWITCH, TERMINAL, Guard, HybridSystem, Mode, make_driver, make_sampler
from . import _generated as generated_
from ._outputs import ACT_IDEAL, ACT_PID, HIP_ATTITUDE, HIP_TRACK, P_NAMES, SEA_REACTION
from .params import PARAM

RUNTIME = (
    "theta_td",
    "lc1",
    "lc2",
    "lc_target",
    "lc_rate",
    "pre_bottom",
    "foot_x",
    "tsat_on",
    "isat_on",
    "n_tsat",
    "n_isat",
    "opt_hip",
    "opt_sea",
    "opt_act",
    "t_td",
    "t_bottom",
    "reached",
    "t_to",
    "theta_bottom",
    "l_nl_td",
    "impact_loss",
    "theta_td_act",
    "stop",
    "td0",
    "td1",
    "td2",
    "td3",
    "td4",
    "td5",
    "to0",
    "to1",
    "to2",
    "to3",
    "to4",
    "to5",
    "com0",
    "com1",
    "com2",
    "com3",
    "t_stance_max",
    "tau_c",
    "lsat_on",
    "vsat_on",
    "n_lsat",
    "n_vsat",
)

SYSTEM = HybridSystem(
    "hopper",
    state=tuple(f"z{i}" for i in range(10)),
    n_err=10,
    params=("mode", "t_end") + P_NAMES + RUNTIME,
    modes=(
        Mode(
            "down",
            (
                Guard("touchdown", -1, SWITCH, "foot height y - ℓ sin θ = 0"),
                Guard("tipped", +1, TERMINAL, "|φ| = φ_max"),
                Guard("torque_sat", 0, SWITCH, "|τ_hip| = τ_max (kink; counted)"),
            ),
            "flight from the apex, hip PD to θ_TD, leg servo to ℓ0",
        ),
        Mode(
            "stance",
            (
                Guard("bottom", +1, SWITCH, "ℓ̇ = 0 (first): ℓ_c target -> ℓ_c2"),
                Guard("takeoff", +1, SWITCH, "spring at rest: ℓ - ℓ0 - ℓ_act = 0"),
                Guard("reversal", -1, TERMINAL, "hip forward speed = 0"),
                Guard("bottom_out", -1, TERMINAL, "spring deflection = ℓ_k,min - ℓ_k0"),
                Guard("unloading", -1, TERMINAL, "normal force R_y = 0 before take-off"),
                Guard("tipped", +1, TERMINAL, "|φ| = φ_max"),
                Guard("torque_sat", 0, SWITCH, "|τ_hip| = τ_max (kink; counted)"),
                Guard("current_sat", 0, SWITCH, "|u| = u_max (kink; counted)"),
                Guard("ramp_end", +1, SWITCH, "ℓ_c reaches its target"),
                Guard("lact_limit", 0, SWITCH, "|ℓ_act| = lact_max (counted, not enforced)"),
                Guard("vact_limit", 0, SWITCH, "|ℓ̇_act| = vact_max (counted, not enforced)"),
            ),
            "foot pinned; PFL on the SEA; ℓ_c schedule; hip torque",
        ),
        Mode(
            "up",
            (
                Guard("scuff", -1, TERMINAL, "foot height = -1e-9 m after take-off"),
                Guard("tipped", +1, TERMINAL, "|φ| = φ_max"),
                Guard("torque_sat", 0, SWITCH, "|τ_hip| = τ_max (kink; counted)"),
            ),
            "flight from take-off to the COM apex (mode end time), leg retracted",
        ),
    ),
)

_SL = SYSTEM.slots()
I_P0 = _SL["M"]
(
    I_M,
    I_m,
    I_J,
    I_Jl,
    I_ll,
    I_g,
    I_ell0,
    I_ellk0,
    I_ellkmin,
    I_k,
    I_vc,
    I_lcmax,
    I_lactmax,
    I_vactmax,
    I_umax,
    I_taumax,
    I_b,
    I_f,
    I_kappa,
    I_meff,
    I_kpf,
    I_kdf,
    I_wleg,
    I_retract,
    I_wact,
    I_kpa,
    I_kda,
    I_kffa,
    I_phimax,
) = [_SL[n] for n in P_NAMES]
(
    I_THTD,
    I_LC1,
    I_LC2,
    I_LCT,
    I_LCR,
    I_PRE,
    I_FOOT,
    I_TSON,
    I_ISON,
    I_NTS,
    I_NIS,
    I_OHIP,
    I_OSEA,
    I_OACT,
    I_TTD,
    I_TBOT,
    I_REACHED,
    I_TTO,
    I_THBOT,
    I_LNLTD,
    I_IMPLOSS,
    I_THTDA,
    I_STOP,
) = [_SL[n] for n in RUNTIME[:23]]
I_TD = _SL["td0"]
I_TO = _SL["to0"]
I_COM = _SL["com0"]
I_TSMAX = _SL["t_stance_max"]
I_TAUC = _SL["tau_c"]
I_LSON = _SL["lsat_on"]
I_VSON = _SL["vsat_on"]
I_NLS = _SL["n_lsat"]
I_NVS = _SL["n_vsat"]

DOWN = 0
STANCE = 1
UP = 2
# guard indices
G_TOUCHDOWN = 0
G_FL_TIPPED = 1
G_FL_TSAT = 2
G_BOTTOM = 0
G_TAKEOFF = 1
G_REVERSAL = 2
G_BOTTOM_OUT = 3
G_UNLOADING = 4
G_ST_TIPPED = 5
G_ST_TSAT = 6
G_ST_ISAT = 7
G_RAMP = 8
G_ST_LACT = 9
G_ST_VACT = 10
N_GUARDS_MAX = 11
G_SCUFF = 0
# reset stop codes (negative: the driver returns R_STOPPED with them)
STOP_APEX = -1
STOP_NO_TOUCHDOWN = -2
STOP_TENSION = -3
STOP_NO_LIFTOFF = -4
STOP_NO_APEX = -5
STOP_NONFINITE = -6
STOP_UNLOADED = -7
STOP_REVERSED = -8
SCUFF_TOL = 1e-9
#: smoothing speed of sign(ℓ̇_act) in eq. (20): tanh(v / SIGN_V)
SIGN_V = 0.01


# ------------------------------------------------------------------ small dense solver
@njit(cache=True, error_model="numpy")
def solve(A, b, n):
    """Solve A x = b in place (Gaussian elimination with partial pivoting); x returned in b."""
    for c in range(n):
        piv = c
        big = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                piv = r
        if piv != c:
            for j in range(n):
                A[c, j], A[piv, j] = A[piv, j], A[c, j]
            b[c], b[piv] = b[piv], b[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for j in range(c, n):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for j in range(c + 1, n):
            s -= A[c, j] * b[j]
        b[c] = s / A[c, c]


# ------------------------------------------------------------------ flight
@njit(cache=True, error_model="numpy")
def flight_accel_free(q, qd, tau, F, P, qdd):
    """q̈ of the 5-DOF flight with the leg-axis force F given (M q̈ = f); P = (M, m, J, J_l, ℓ_l, g)."""
    A = np.empty((5, 5))
    generated_.flight_mass(q, P, A)
    generated_.flight_forcing(q, qd, tau, F, P, qdd)
    solve(A, qdd, 5)


@njit(cache=True, error_model="numpy")
def flight_accel_servo(q, qd, tau, a_l, P, qdd):
    """q̈ of the flight with ℓ̈ = a_l prescribed; returns the servo force F_ℓ (unknowns q̈0..3, F)."""
    A = np.empty((5, 5))
    b = np.empty(5)
    generated_.flight_mass(q, P, A)
    generated_.flight_forcing(q, qd, tau, 0.0, P, b)
    for i in range(5):
        b[i] -= A[i, 4] * a_l
        A[i, 4] = 0.0
    A[4, 4] = -1.0  # the forcing's ℓ row holds +F: move it to the left
    solve(A, b, 5)
    F = b[4]
    for i in range(4):
        qdd[i] = b[i]
    qdd[4] = a_l
    return F


@njit(cache=True, error_model="numpy")
def _flight(z, p, qdd):
    """(τ_unsat, τ) and q̈ (in qdd) of the flight modes."""
    P = p[I_P0 : I_P0 + 6]
    tu = -p[I_kpf] * (p[I_THTD] - z[3]) + p[I_kdf] * z[8]
    tm = p[I_taumax]
    tau = min(max(tu, -tm), tm)
    w = p[I_wleg]
    lref = p[I_ell0] - (p[I_retract] if p[0] == UP else 0.0)
    a_l = w * w * (lref - z[4]) - 2.0 * w * z[9]
    flight_accel_servo(z[0:5], z[5:10], tau, a_l, P, qdd)
    return tu, tau


# ------------------------------------------------------------------ stance
@njit(cache=True, error_model="numpy")
def stance_accel(q, qd, tau, F, P, qdd):
    """q̈ of the stance (θ, ℓ, φ) with hip torque τ and leg force F (M q̈ = f)."""
    A = np.empty((3, 3))
    generated_.stance_mass(q, P, A)
    generated_.stance_forcing(q, qd, tau, F, P, qdd)
    solve(A, qdd, 3)


@njit(cache=True, error_model="numpy")
def _stance(z, p, qdd, aux):
    """Stance accelerations into qdd (θ̈, ℓ̈, φ̈) and aux = (F_s, τ_u, τ, u_u, u, ℓ̈_act, ė, ℓ_act_eff, ℓ̇_act_eff)."""
    P = p[I_P0 : I_P0 + 6]
    M, m, Jl, ll, g = p[I_M], p[I_m], p[I_Jl], p[I_ll], p[I_g]
    k, ell0 = p[I_k], p[I_ell0]
    # the body angle φ, φ̇ enter through stance_accel only (the attitude torque is set at touchdown)
    th, l, thd, ld = z[0], z[1], z[3], z[4]
    la, lad, lc = z[6], z[7], z[9]
    act = int(p[I_OACT])
    c = math.cos(th)
    s = math.sin(th)
    lnl = (M / k) * (g * s - l * thd * thd)
    if act == ACT_IDEAL:
        la = lnl + lc
    F = k * (ell0 + la - l)
    # hip torque
    hip = int(p[I_OHIP])
    tu = 0.0
    if hip == HIP_TRACK:
        thdd_s = -(2.0 * ld * thd + g * c) / l  # the massless-leg (SLIP) angle equation
        tu = -((m * ll * ll + Jl) * thdd_s + m * ll * g * c)
    if hip == HIP_TRACK or hip == HIP_ATTITUDE:
        tu += p[I_TAUC]  # the attitude torque, constant over the stance (set at touchdown)
    tm = p[I_taumax]
    tau = min(max(tu, -tm), tm)
    stance_accel(z[0:3], z[3:6], tau, F, P, qdd)
    thdd = qdd[0]
    # actuator
    uu = 0.0
    u = 0.0
    ladd = 0.0
    e = 0.0
    lnld = (M / k) * (g * c * thd - ld * thd * thd - 2.0 * l * thd * thdd)
    vact = 0.0
    if act == ACT_IDEAL:
        vact = lnld + p[I_LCR]
    if act == ACT_PID:
        vact = lad
        e = lnl + lc - la
        ed = lnld + p[I_LCR] - lad
        w = p[I_wact]
        a_cmd = 3.0 * w * w * e + 3.0 * w * ed + w * w * w * z[8]
        meff, b, f, kap = p[I_meff], p[I_b], p[I_f], p[I_kappa]
        sg = math.tanh(lad / SIGN_V)
        Fr = F if int(p[I_OSEA]) == SEA_REACTION else 0.0
        uu = -(meff * (a_cmd + f * sg) + b * lad + Fr) / kap
        um = p[I_umax]
        u = min(max(uu, -um), um)
        ladd = (-b * lad - kap * u - Fr) / meff - f * sg
    aux[0] = F
    aux[1] = tu
    aux[2] = tau
    aux[3] = uu
    aux[4] = u
    aux[5] = ladd
    aux[6] = e
    aux[7] = la
    aux[8] = vact


@njit(cache=True, error_model="numpy")
def rhs(t, z, p, out):
    mode = p[0]
    if mode == STANCE:
        qdd = np.empty(3)
        aux = np.empty(9)
        _stance(z, p, qdd, aux)
        out[0] = z[3]
        out[1] = z[4]
        out[2] = z[5]
        out[3] = qdd[0]
        out[4] = qdd[1]
        out[5] = qdd[2]
        act = int(p[I_OACT])
        if act == ACT_PID:
            out[6] = z[7]
            out[7] = aux[5]
            out[8] = aux[6]
        else:
            out[6] = 0.0
            out[7] = 0.0
            out[8] = 0.0
        out[9] = p[I_LCR]
    else:
        qdd = np.empty(5)
        _flight(z, p, qdd)
        for i in range(5):
            out[i] = z[5 + i]
            out[5 + i] = qdd[i]


@njit(cache=True, error_model="numpy")
def grf(z, p, qdd):
    """(R_x, R_y) in stance from the state and the accelerations."""
    R = np.empty(2)
    generated_.stance_grf(z[0:3], z[3:6], qdd, p[I_P0 : I_P0 + 6], R)
    return R[0], R[1]


@njit(cache=True, error_model="numpy")
def guards(t, z, p, out):
    mode = p[0]
    if mode == STANCE:
        qdd = np.empty(3)
        aux = np.empty(9)
        _stance(z, p, qdd, aux)
        th, l = z[0], z[1]
        out[G_BOTTOM] = z[4] if p[I_PRE] > 0.5 else 1.0
        dl = l - p[I_ell0] - aux[7]
        out[G_TAKEOFF] = dl
        out[G_REVERSAL] = z[4] * math.cos(th) - l * z[3] * math.sin(th)
        out[G_BOTTOM_OUT] = dl - (p[I_ellkmin] - p[I_ellk0])
        rx, ry = grf(z, p, qdd)
        out[G_UNLOADING] = ry
        out[G_ST_TIPPED] = abs(z[2]) - p[I_phimax]
        out[G_ST_TSAT] = abs(aux[1]) - p[I_taumax]
        out[G_ST_ISAT] = abs(aux[3]) - p[I_umax] if int(p[I_OACT]) == ACT_PID else -1.0
        r = p[I_LCR]
        out[G_RAMP] = (z[9] - p[I_LCT]) * (1.0 if r > 0.0 else -1.0) if r != 0.0 else -1.0
        out[G_ST_LACT] = abs(aux[7]) - p[I_lactmax]
        out[G_ST_VACT] = abs(aux[8]) - p[I_vactmax]
    else:
        tu = -p[I_kpf] * (p[I_THTD] - z[3]) + p[I_kdf] * z[8]
        fy = z[1] - z[4] * math.sin(z[3])
        out[0] = fy if mode == DOWN else fy + SCUFF_TOL
        out[1] = abs(z[2]) - p[I_phimax]
        out[2] = abs(tu) - p[I_taumax]


# ------------------------------------------------------------------ resets
@njit(cache=True, error_model="numpy")
def stance_energy_of(z, p):
    """Kinetic + gravity energy of a stance state (spring excluded)."""
    e = np.empty(1)
    generated_.stance_energy(z[0:3], z[3:6], p[I_P0 : I_P0 + 6], e)
    return e[0]


@njit(cache=True, error_model="numpy")
def impact_exact(zf, P, post):
    """Plastic touchdown impact, closed form: flight state zf (10) -> stance (θ, ℓ, φ, θ̇, ℓ̇, φ̇) in ``post``.

    The foot stops; the hip joint passes no torque impulse (φ̇ kept); the spring passes no
    axial impulse (the body's axial speed kept, ℓ̇ = e_r · v_body); angular momentum about the
    foot of body + leg (without the body spin) is conserved:
    (Mℓ² + mℓ_l² + J_l) θ̇⁺ = Mℓ v_θ + mℓ_l (v_θ - (ℓ - ℓ_l) θ̇⁻) + J_l θ̇⁻, v_θ = e_θ · v_body.
    """
    M, m, Jl, ll = P[PARAM.M], P[PARAM.m], P[PARAM.J_l], P[PARAM.ell_l]  # J: the body spin passes through unchanged
    th, l = zf[3], zf[4]
    c = math.cos(th)
    s = math.sin(th)
    vx, vy, thd = zf[5], zf[6], zf[8]
    vr = vx * c + vy * s
    vt = -vx * s + vy * c
    H = M * l * vt + m * ll * (vt - (l - ll) * thd) + Jl * thd
    post[0] = th
    post[1] = l
    post[2] = zf[2]
    post[3] = H / (M * l * l + m * ll * ll + Jl)
    post[4] = vr
    post[5] = zf[7]


@njit(cache=True, error_model="numpy")
def impact_general(zf, P, qd_post):
    """Plastic impact by the general impulse solution: [M -Jᵀ; J 0] [q̇⁺; Λ] = [M q̇⁻; 0] (5-DOF flight)."""
    A = np.zeros((7, 7))
    b = np.zeros(7)
    Mm = np.empty((5, 5))
    Jc = np.empty((2, 5))
    generated_.flight_mass(zf[0:5], P, Mm)
    generated_.flight_foot_jac(zf[0:5], P, Jc)
    for i in range(5):
        for j in range(5):
            A[i, j] = Mm[i, j]
            b[i] += Mm[i, j] * zf[5 + j]
        for r in range(2):
            A[i, 5 + r] = -Jc[r, i]
            A[5 + r, i] = Jc[r, i]
    solve(A, b, 7)
    for i in range(5):
        qd_post[i] = b[i]


@njit(cache=True, error_model="numpy")
def flight_energy_of(z, p):
    e = np.empty(1)
    generated_.flight_energy(z[0:5], z[5:10], p[I_P0 : I_P0 + 6], e)
    return e[0]


@njit(cache=True, error_model="numpy")
def _count_sat(p, slot_on, slot_n, value):
    """Saturation guard crossed: entering (value rising through 0) counts one."""
    if p[slot_on] < 0.5:
        p[slot_on] = 1.0
        p[slot_n] += 1.0
    else:
        p[slot_on] = 0.0


@njit(cache=True, error_model="numpy")
def set_ramp(p, lc_now, target):
    p[I_LCT] = target
    d = target - lc_now
    p[I_LCR] = 0.0 if d == 0.0 else (p[I_vc] if d > 0.0 else -p[I_vc])


@njit(cache=True, error_model="numpy")
def init_sat_flags(z, p):
    """Saturation flags from the actual values at a mode start (a kink already passed is not counted).

    At the stance start the actuator-limit flags (|ℓ_act| > lact_max, |ℓ̇_act| > vact_max) count as an
    entry when already beyond: the actuator exists in stance only.
    """
    out = np.empty(N_GUARDS_MAX)
    guards(0.0, z, p, out)
    if p[0] == STANCE:
        p[I_TSON] = 1.0 if out[G_ST_TSAT] > 0.0 else 0.0
        p[I_ISON] = 1.0 if out[G_ST_ISAT] > 0.0 else 0.0
        p[I_LSON] = 0.0
        p[I_VSON] = 0.0
        refresh_sat_flags(z, p)
    else:
        p[I_TSON] = 1.0 if out[G_FL_TSAT] > 0.0 else 0.0


@njit(cache=True, error_model="numpy")
def refresh_sat_flags(z, p):
    """Stance: re-read the limit flags after a reset that moves a limited value discontinuously (the ℓ_c rate
    enters the current command and the ideal actuator's speed); a value that jumped beyond its limit counts
    as an entry."""
    out = np.empty(N_GUARDS_MAX)
    guards(0.0, z, p, out)
    for g, on, n in (
        (G_ST_TSAT, I_TSON, I_NTS),
        (G_ST_ISAT, I_ISON, I_NIS),
        (G_ST_LACT, I_LSON, I_NLS),
        (G_ST_VACT, I_VSON, I_NVS),
    ):
        beyond = out[g] > 0.0
        if beyond and p[on] < 0.5:
            p[n] += 1.0
        p[on] = 1.0 if beyond else 0.0


@njit(cache=True, error_model="numpy")
def attitude_feedforward(l, thd, M, m, Jl, ll, k, track):
    """The stance torque that gives the body back, over one stance, the angular momentum the leg takes in flight.

    In flight the angular momentum about the COM, J φ̇ + I_rel θ̇ with I_rel = J_l + M m/(M + m)(ℓ - ℓ_l)², is
    conserved; the hip brings the leg from its take-off rate θ̇_TO to rest at θ_TD, so the body's rate changes by
    -I_rel θ̇_TO / J in every flight.  A constant stance torque τ over the stance time T gives it back when
    τ T = -I_rel θ̇_TO.  At touchdown θ̇_TO is taken as the post-impact θ̇ (a near-symmetric stance) and T as the
    PFL leg's half period π √(M/k): τ_ff = -I_rel(ℓ) θ̇ / (π √(M/k)).  Without it the PD's angle term must supply
    this torque and the body settles at φ ≈ -τ_ff / k_p (about -10° at k_p = 40 N m/rad).

    With ``track`` (the hip cancels the leg's inertia and weight, ``hip="massless-leg"``) the body keeps only the
    part Mℓ²/(Mℓ² + I_l) of a constant torque τ (I_l = m ℓ_l² + J_l): τ also turns the leg,
    (Mℓ² + I_l)(θ̈ - θ̈_SLIP) = -τ, and the cancelling torque -I_l θ̈_SLIP then hands back I_l/(Mℓ² + I_l) of τ's
    impulse.  The feed-forward is divided by that share (at the touchdown length ℓ).
    """
    I_rel = Jl + M * m / (M + m) * (l - ll) ** 2
    ff = -I_rel * thd / (math.pi * math.sqrt(M / k))
    if track:
        Ml2 = M * l * l
        ff *= (Ml2 + m * ll * ll + Jl) / Ml2
    return ff


@njit(cache=True, error_model="numpy")
def touchdown(t, z, p):
    """Flight -> stance: exact plastic impact, actuator pre-positioned (ℓ_act = ℓ_nl⁺, ℓ̇_act = ℓ̇_nl⁺)."""
    P = p[I_P0 : I_P0 + 6]
    e_before = flight_energy_of(z, p)
    post = np.empty(6)
    impact_exact(z, P, post)
    foot_x = z[0] - z[4] * math.cos(z[3])
    p[I_FOOT] = foot_x
    p[I_TTD] = t
    p[I_THTDA] = z[3]
    for i in range(6):
        z[i] = post[i]
        p[I_TD + i] = post[i]
    # attitude: a constant torque for the whole stance, a feed-forward of the leg's swing momentum plus a PD on the
    # post-impact body angle and rate
    ff = attitude_feedforward(z[1], z[3], p[I_M], p[I_m], p[I_Jl], p[I_ll], p[I_k], int(p[I_OHIP]) == HIP_TRACK)
    p[I_TAUC] = p[I_kffa] * ff - p[I_kpa] * z[2] - p[I_kda] * z[5]
    M, k, g = p[I_M], p[I_k], p[I_g]
    th, l, thd, ld = z[0], z[1], z[3], z[4]
    lnl = (M / k) * (g * math.sin(th) - l * thd * thd)
    p[I_LNLTD] = lnl
    z[6] = lnl
    z[7] = 0.0
    z[8] = 0.0
    z[9] = 0.0
    p[0] = STANCE
    e_after = stance_energy_of(z, p)
    p[I_IMPLOSS] = e_before - e_after
    if lnl < 0.0:
        return STOP_TENSION
    # ℓ̇_nl at touchdown from the stance accelerations (ideal pre-positioning)
    set_ramp(p, 0.0, p[I_LC1])
    p[I_PRE] = 1.0 if ld < 0.0 else 0.0
    if p[I_PRE] < 0.5:
        p[I_REACHED] = 1.0
        p[I_TBOT] = t
        p[I_THBOT] = th
        set_ramp(p, 0.0, p[I_LC2])
    qdd = np.empty(3)
    aux = np.empty(9)
    _stance(z, p, qdd, aux)
    z[7] = (M / k) * (g * math.cos(th) * thd - ld * thd * thd - 2.0 * l * thd * qdd[0])
    if int(p[I_OACT]) != ACT_PID:
        z[7] = 0.0
    rx, ry = grf(z, p, qdd)
    if not (ry > 0.0):
        return STOP_UNLOADED
    if not (ld * math.cos(th) - l * thd * math.sin(th) > 0.0):
        # the hip already moves backward (or not forward) after the impact: the stance reversal guard
        # (forward speed falling through 0) cannot fire, so this is the reversal (NEGATIVE_FORWARD_SPEED)
        return STOP_REVERSED
    p[1] = t + p[I_TSMAX]
    init_sat_flags(z, p)
    return 0


@njit(cache=True, error_model="numpy")
def takeoff(t, z, p):
    """Stance -> flight at spring rest: the foot leaves at rest; returns 0 or STOP_NO_APEX."""
    th, l, phi, thd, ld, phid = z[0], z[1], z[2], z[3], z[4], z[5]
    for i in range(6):
        p[I_TO + i] = z[i]
    p[I_TTO] = t
    c = math.cos(th)
    s = math.sin(th)
    xf = p[I_FOOT]
    zf = np.empty(10)
    zf[0] = xf + l * c
    zf[1] = l * s
    zf[2] = phi
    zf[3] = th
    zf[4] = l
    zf[5] = ld * c - l * thd * s
    zf[6] = ld * s + l * thd * c
    zf[7] = phid
    zf[8] = thd
    zf[9] = ld
    for i in range(10):
        z[i] = zf[i]
    com = np.empty(4)
    generated_.flight_com(z[0:5], z[5:10], p[I_P0 : I_P0 + 6], com)
    for i in range(4):
        p[I_COM + i] = com[i]
    p[0] = UP
    if not (com[3] > 0.0):
        return STOP_NO_APEX
    p[1] = t + com[3] / p[I_g]
    init_sat_flags(z, p)
    return 0


@njit(cache=True, error_model="numpy")
def reset(ev, t, z, p):
    mode = p[0]
    if mode == DOWN:
        if ev == END:
            return STOP_NO_TOUCHDOWN
        if ev == G_TOUCHDOWN:
            return touchdown(t, z, p)
        _count_sat(p, I_TSON, I_NTS, 0.0)
        return 0
    if mode == STANCE:
        if ev == END:
            return STOP_NO_LIFTOFF
        if ev == G_BOTTOM:
            p[I_PRE] = 0.0
            p[I_REACHED] = 1.0
            p[I_TBOT] = t
            p[I_THBOT] = z[0]
            set_ramp(p, z[9], p[I_LC2])
            refresh_sat_flags(z, p)
            return 0
        if ev == G_TAKEOFF:
            return takeoff(t, z, p)
        if ev == G_ST_TSAT:
            _count_sat(p, I_TSON, I_NTS, 0.0)
            return 0
        if ev == G_ST_ISAT:
            _count_sat(p, I_ISON, I_NIS, 0.0)
            return 0
        if ev == G_RAMP:
            z[9] = p[I_LCT]
            p[I_LCR] = 0.0
            refresh_sat_flags(z, p)
            return 0
        if ev == G_ST_LACT:
            _count_sat(p, I_LSON, I_NLS, 0.0)
            return 0
        if ev == G_ST_VACT:
            _count_sat(p, I_VSON, I_NVS, 0.0)
            return 0
        return 0
    # UP
    if ev == END:
        return STOP_APEX
    _count_sat(p, I_TSON, I_NTS, 0.0)
    return 0


# ------------------------------------------------------------------ observation (trajectories)
#: observed quantities: t, COM x, y, ẋ, ẏ, body x, y, φ, φ̇, θ, θ̇, ℓ, ℓ̇, ℓ_act, ℓ_c, F_s, τ, u, R_x, R_y, mode, ℓ_nl,
#: ℓ̇_act (the actuator's in stance, 0 in flight)
OBS = (
    "t",
    "x",
    "y",
    "dx",
    "dy",
    "xb",
    "yb",
    "phi",
    "dphi",
    "theta",
    "dtheta",
    "ell",
    "dell",
    "ell_act",
    "ell_c",
    "F_s",
    "tau",
    "u",
    "R_x",
    "R_y",
    "mode",
    "ell_nl",
    "dell_act",
)
N_OBS = len(OBS)


@njit(cache=True, error_model="numpy")
def observe(kind, t, z, p, row):
    P = p[I_P0 : I_P0 + 6]
    for i in range(N_OBS):
        row[i] = 0.0
    row[0] = t
    row[20] = p[0]
    if p[0] == STANCE:
        qdd = np.empty(3)
        aux = np.empty(9)
        _stance(z, p, qdd, aux)
        th, l, phi, thd, ld, phid = z[0], z[1], z[2], z[3], z[4], z[5]
        c = math.cos(th)
        s = math.sin(th)
        zf = np.empty(10)
        zf[0] = p[I_FOOT] + l * c
        zf[1] = l * s
        zf[2] = phi
        zf[3] = th
        zf[4] = l
        zf[5] = ld * c - l * thd * s
        zf[6] = ld * s + l * thd * c
        zf[7] = phid
        zf[8] = thd
        zf[9] = ld
        rx, ry = grf(z, p, qdd)
        row[13] = aux[7]
        row[14] = z[9]
        row[15] = aux[0]
        row[16] = aux[2]
        row[17] = aux[4]
        row[18] = rx
        row[19] = ry
        row[21] = (p[I_M] / p[I_k]) * (p[I_g] * s - l * thd * thd)
        row[22] = aux[8]
    else:
        zf = z
        qdd = np.empty(5)
        tu, tau = _flight(z, p, qdd)
        row[16] = tau
    com = np.empty(4)
    generated_.flight_com(zf[0:5], zf[5:10], P, com)
    row[1] = com[0]
    row[2] = com[1]
    row[3] = com[2]
    row[4] = com[3]
    row[5] = zf[0]
    row[6] = zf[1]
    row[7] = zf[2]
    row[8] = zf[7]
    row[9] = zf[3]
    row[10] = zf[8]
    row[11] = zf[4]
    row[12] = zf[9]


DRIVER = make_driver(SYSTEM, rhs, guards, reset)
sample = make_sampler(SYSTEM, DRIVER.integrator.dense_eval, observe, N_OBS)
