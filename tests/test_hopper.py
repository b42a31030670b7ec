"""The planar hopper (Piovan & Byl 2016 Sec. VI-D): parameters, derived equations, impact, maps, reference, control."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from slipkit.conformance import check_return_map
from slipkit.control import ApexController, run_jumps
from slipkit.errors import ParameterError
from slipkit.hopper import HopperApex, HopperApproxMap, HopperExactMap, HopperParams, trajectory
from slipkit.hopper import _generated as generated
from slipkit.hopper import _systems as systems
from slipkit.maps import StepStatus, SupportsTracking

sys.path.insert(0, str(Path(__file__).parent))
from reference.hopper_reference import Ref  # noqa: E402

P = HopperParams()
DYN = P._dyn_args()
#: energy/momentum drift allowed with rtol 1e-12 over one stance or flight (the planar-hopper work: <= 1e-8 relative)
CONSERVATION_TOL = 1e-8
#: agreement of the compiled simulator with the solve_ivp reference (both at rtol ~1e-11, the
#: controllers have kinks the reference restarts at too): measured 1e-13 (PID) to 5e-11 (ideal), allow 20x
REF_TOL = 1e-9


# ---------------------------------------------------------------- parameters and state
def test_defaults_are_table_ii():
    assert (P.M, P.m, P.J, P.J_l, P.ell0, P.ell_l) == (10.0, 1.0, 10.0, 1.0, 1.0, 0.5)
    assert (P.u_max, P.tau_max, P.b, P.f, P.kappa, P.m_eff, P.v_c, P.lc_max, P.lact_max) == (
        20.0,
        50.0,
        50.0,
        5.0,
        68.8,
        10.0,
        0.5,
        0.05,
        0.1,
    )
    assert P.k == pytest.approx(1962.0) and P.gamma == pytest.approx(20.0)
    assert P.impact_ratio == pytest.approx((10.5) / 11.25)  # docs/paper-notes.md: 0.933
    assert HopperParams.from_gamma(20.0, total=True).k == pytest.approx(20 * 11 * 9.81)


@pytest.mark.parametrize(
    "field, value",
    [
        ("M", -1.0),
        ("m", 0.0),
        ("J", math.nan),
        ("ell_l", 1.5),
        ("ellk0", 1.2),
        ("tau_max", -5.0),
        ("k", 1e-3),
        ("retract", 0.6),
    ],
)
def test_bad_params_raise_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        HopperParams(**{field: value})


def test_apex_from_com():
    a = HopperApex.from_com(0.5, 1.3, 1.2)
    assert (a.x, a.y, a.dx) == (0.5, 1.3, 1.2)
    assert a.phi == a.dphi == a.dtheta == a.dell == 0.0 and a.theta == math.pi / 2 and a.ell == 1.0
    assert len(a) == 9


# ---------------------------------------------------------------- the derived equations
def test_generated_module_matches_its_digest():
    import hashlib

    text = Path(generated.__file__).read_text()
    body, _, tail = text.rpartition("\n#: sha256")
    assert hashlib.sha256(body.encode()).hexdigest() == generated.DIGEST and generated.DIGEST in tail


def _flight_free(t, z, kt, c0, k):
    """Flight with a conservative hip spring τ = -kt (φ - θ + c0) and a free leg on a spring F = -k (ℓ - 1)."""
    q, qd = z[:5], z[5:]
    tau = -kt * (q[2] - q[3] + c0)
    F = -k * (q[4] - 1.0)
    qdd = np.empty(5)
    systems.flight_accel_free(q, qd, tau, F, DYN, qdd)
    return np.r_[qd, qdd]


def _flight_energy(z, kt, c0, k):
    e = np.empty(1)
    generated.flight_energy(z[:5], z[5:], DYN, e)
    return e[0] + 0.5 * kt * (z[2] - z[3] + c0) ** 2 + 0.5 * k * (z[4] - 1.0) ** 2


def test_flight_energy_and_angular_momentum_are_conserved():
    z0 = np.array([0.0, 1.3, 0.1, 1.6, 0.95, 1.5, 2.0, -0.5, 1.0, 0.3])
    kt, c0, k = 30.0, -1.5, 500.0
    sol = solve_ivp(
        _flight_free, (0.0, 0.6), z0, method="DOP853", rtol=1e-12, atol=1e-13, args=(kt, c0, k), dense_output=True
    )
    e0 = _flight_energy(z0, kt, c0, k)
    h = np.empty(1)
    generated.flight_hcom(z0[:5], z0[5:], DYN, h)
    h0 = h[0]
    for t in np.linspace(0.0, 0.6, 7):
        z = sol.sol(t)
        assert abs(_flight_energy(z, kt, c0, k) - e0) <= CONSERVATION_TOL * abs(e0)
        generated.flight_hcom(z[:5], z[5:], DYN, h)
        assert abs(h[0] - h0) <= CONSERVATION_TOL * max(1.0, abs(h0))
        com = np.empty(4)
        generated.flight_com(z[:5], z[5:], DYN, com)
        com0 = np.empty(4)
        generated.flight_com(z0[:5], z0[5:], DYN, com0)
        assert com[2] == pytest.approx(com0[2], abs=1e-9)  # the COM is ballistic
        assert com[3] == pytest.approx(com0[3] - 9.81 * t, abs=1e-9)


def test_flight_momentum_with_the_servo_and_pd_of_the_map():
    """The map's flight (hip PD, leg servo: internal forces) keeps the COM angular momentum."""
    p = np.zeros(systems.SYSTEM.n_params)
    p[systems.I_P0 : systems.I_P0 + len(P._kernel_args())] = P._kernel_args()
    p[0] = systems.UP
    p[systems.I_THTD] = 1.8
    z0 = np.array([0.0, 1.3, 0.05, 1.3, 1.03, 1.5, 2.0, -0.3, -1.0, 0.3])

    def f(t, z):
        out = np.empty(10)
        systems.rhs(t, z, p, out)
        return out

    sol = solve_ivp(f, (0.0, 0.05), z0, method="DOP853", rtol=1e-12, atol=1e-13)  # before the PD saturates
    h = np.empty(1)
    generated.flight_hcom(z0[:5], z0[5:], DYN, h)
    h0 = h[0]
    generated.flight_hcom(sol.y[:5, -1], sol.y[5:, -1], DYN, h)
    assert abs(h[0] - h0) <= CONSERVATION_TOL * max(1.0, abs(h0))
    assert abs(sol.y[4, -1] - z0[4]) > 1e-3  # the servo did move the leg


def test_stance_energy_is_conserved_with_the_actuator_frozen():
    la, k = 0.03, P.k

    def f(t, z):
        qdd = np.empty(3)
        systems.stance_accel(z[:3], z[3:], 0.0, k * (1.0 + la - z[1]), DYN, qdd)
        return np.r_[z[3:], qdd]

    def energy(z):
        e = np.empty(1)
        generated.stance_energy(z[:3], z[3:], DYN, e)
        return e[0] + 0.5 * k * (z[1] - 1.0 - la) ** 2

    z0 = np.array([1.75, 1.0, 0.02, -1.0, -2.8, 0.1])
    sol = solve_ivp(f, (0.0, 0.25), z0, method="DOP853", rtol=1e-12, atol=1e-13, dense_output=True)
    e0 = energy(z0)
    for t in np.linspace(0, 0.25, 6):
        assert abs(energy(sol.sol(t)) - e0) <= CONSERVATION_TOL * abs(e0)


def test_stance_leg_length_equation_is_slip_eq3_with_the_body_mass():
    """M ℓ̈ = F + M ℓ θ̇² - M g sin θ whatever the leg's mass, inertia and the hip torque (see docs/paper-notes.md)."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        dyn = np.array(
            [
                rng.uniform(1, 50),
                rng.uniform(0.01, 5),
                rng.uniform(0.1, 20),
                rng.uniform(0, 3),
                rng.uniform(0, 0.9),
                9.81,
            ]
        )
        q = np.array([rng.uniform(1.0, 2.1), rng.uniform(0.6, 1.1), rng.uniform(-0.5, 0.5)])
        qd = rng.normal(size=3)
        tau, F = rng.normal() * 20, rng.uniform(0, 800)
        qdd = np.empty(3)
        systems.stance_accel(q, qd, tau, F, dyn, qdd)
        M = dyn[0]
        assert qdd[1] == pytest.approx((F + M * q[1] * qd[0] ** 2 - M * 9.81 * math.sin(q[0])) / M, rel=1e-13)
        Is = M * q[1] ** 2 + dyn[1] * dyn[4] ** 2 + dyn[3]
        assert qdd[0] == pytest.approx(
            (-tau - 2 * M * q[1] * qd[1] * qd[0] - (M * q[1] + dyn[1] * dyn[4]) * 9.81 * math.cos(q[0])) / Is, rel=1e-12
        )


def test_ideal_pfl_stance_follows_the_closed_form():
    """Under ideal PFL with ℓ_c ≡ 0 the simulated leg length is ℓ0 + A cos ωt + B sin ωt (eq. 6) exactly."""
    m = HopperExactMap(actuator="ideal")
    s = m.step((0.0, 1.3, 1.4), (math.radians(100), 0.0, 0.0))
    assert s.ok
    th, l0, _, thd, ld0, _ = s.touchdown
    w = math.sqrt(P.k / P.M)
    A, B = l0 - P.ell0, ld0 / w
    # bottom: ℓ̇ = ω(-A sin ωt + B cos ωt) = 0, first root with ℓ̇ rising
    tb = (math.atan2(B, A) % math.pi) / w
    assert s.t_bottom == pytest.approx(tb, abs=1e-9)
    t = s.t_takeoff
    l_to, ld_to = s.takeoff_stance[1], s.takeoff_stance[4]
    assert l_to == pytest.approx(P.ell0 + A * math.cos(w * t) + B * math.sin(w * t), abs=1e-9)
    assert ld_to == pytest.approx(w * (-A * math.sin(w * t) + B * math.cos(w * t)), abs=1e-8)


# ---------------------------------------------------------------- the touchdown impact
def test_closed_form_impact_equals_the_general_impulse_solution_and_loses_energy():
    rng = np.random.default_rng(1)
    for _ in range(30):
        zf = np.array(
            [
                0.0,
                1.0,
                rng.uniform(-0.3, 0.3),
                rng.uniform(1.4, 2.1),
                rng.uniform(0.9, 1.05),
                rng.uniform(0.3, 3),
                rng.uniform(-4, -0.5),
                rng.normal(),
                rng.normal(),
                rng.normal() * 0.3,
            ]
        )
        post = np.empty(6)
        systems.impact_exact(zf, DYN, post)
        qd = np.empty(5)
        systems.impact_general(zf, DYN, qd)
        th, l = zf[3], zf[4]
        c, s = math.cos(th), math.sin(th)
        # the general solution in stance coordinates: the foot is at rest, the body moves by (ℓ̇, θ̇) about it
        assert qd[3] == pytest.approx(post[3], rel=1e-10, abs=1e-12)
        assert qd[4] == pytest.approx(post[4], rel=1e-10, abs=1e-12)
        assert qd[0] * c + qd[1] * s == pytest.approx(post[4], rel=1e-10, abs=1e-12)
        assert -qd[0] * s + qd[1] * c == pytest.approx(l * post[3], rel=1e-10, abs=1e-12)
        assert qd[2] == pytest.approx(post[5], rel=1e-12, abs=1e-14)
        foot_v = np.empty(4)
        generated.flight_foot(zf[:5], qd, DYN, foot_v)
        assert abs(foot_v[2]) < 1e-10 and abs(foot_v[3]) < 1e-10
        # energy: lost, and by the impulse's work (Kelvin: ΔT = -½ Δq̇ᵀ M Δq̇ for a plastic impact)
        e0, e1 = np.empty(1), np.empty(1)
        kin = DYN.copy()
        kin[5] = 0.0  # kinetic energy only (the potentials have other origins)
        generated.flight_energy(zf[:5], zf[5:], kin, e0)
        generated.stance_energy(post[:3], post[3:], kin, e1)
        Mm = np.empty((5, 5))
        generated.flight_mass(zf[:5], DYN, Mm)
        dq = qd - zf[5:]
        assert e0[0] - e1[0] == pytest.approx(0.5 * dq @ Mm @ dq, rel=1e-9)
        assert e0[0] - e1[0] > 0


def test_impact_scales_the_tangential_speed_as_paper_notes_say():
    """Leg not rotating: v_θ⁺ = (Mℓ0 + mℓ_l)ℓ0/(Mℓ0² + mℓ_l² + J_l) v_θ⁻, v_r kept; ~9-10 % of KE lost."""
    th = math.radians(100)
    v = np.array([1.5, -2.0])
    zf = np.array([0.0, 1.0, 0.0, th, 1.0, v[0], v[1], 0.0, 0.0, 0.0])
    post = np.empty(6)
    systems.impact_exact(zf, DYN, post)
    er, et = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    assert post[4] == pytest.approx(v @ er)
    assert post[3] * 1.0 == pytest.approx(P.impact_ratio * (v @ et))
    s = HopperExactMap().step((0.0, 1.3, 1.5), (math.radians(100), 0.0, 0.0))
    ke = 0.5 * (P.M + P.m) * (1.5**2 + 2 * 9.81 * (1.3 - 0.95 * math.sin(s.theta_touchdown)))
    assert 0.05 < s.impact_loss / ke < 0.15


# ---------------------------------------------------------------- the maps
@pytest.fixture(scope="module")
def exact():
    return HopperExactMap()


def test_exact_map_contract(exact):
    assert isinstance(exact, SupportsTracking)
    check_return_map(exact, n=12)


@pytest.mark.parametrize("impact", ["paper", "exact"])
@pytest.mark.parametrize("method", ["paper", "improved"])
def test_approx_map_contract(impact, method):
    m = HopperApproxMap(impact=impact, method=method)
    assert isinstance(m, SupportsTracking)
    res = check_return_map(m, n=48)
    assert res["status_counts"].get("OK", 0) > 5


def test_com_apex_and_full_apex_inputs_agree(exact):
    u = (math.radians(100), 0.01, 0.0)
    a = exact.step((0.0, 1.3, 1.5), u)
    b = exact.step(HopperApex.from_com(0.0, 1.3, 1.5), u)
    assert a.apex == b.apex
    assert isinstance(a.apex, HopperApex)


def test_map_does_not_depend_on_x(exact):
    u = (math.radians(102), 0.02, -0.01)
    a, b = exact.step((0.0, 1.3, 1.5), u), exact.step((5.0, 1.3, 1.5), u)
    assert a.apex.x + 5.0 == pytest.approx(b.apex.x, abs=1e-9)
    assert np.allclose(a.apex[1:], b.apex[1:], atol=1e-9)


@pytest.mark.parametrize("actuator", ["pid", "ideal"])
def test_exact_map_agrees_with_the_solve_ivp_reference(actuator):
    m = HopperExactMap(actuator=actuator, rtol=1e-11)
    ref = Ref(actuator=actuator)
    cases = [((0.0, 1.3, 1.5), (math.radians(100), 0.02, 0.0)), ((0.0, 1.2, 1.0), (math.radians(97), -0.03, 0.04))]
    for apex, u in cases:
        s = m.step(apex, u)
        st, ap, info = ref.jump(apex, *u)
        assert s.ok and st == "ok"
        assert np.max(np.abs(np.array(s.apex[:3]) - ap)) < REF_TOL
        assert abs(s.t_takeoff - info["t_takeoff"]) < REF_TOL
        assert abs(s.apex.phi - info["phi"]) < REF_TOL


def test_statuses(exact):
    u = (math.radians(100), 0.0, 0.0)
    assert exact.step((0.0, 0.9, 1.0), u).status is StepStatus.APEX_BELOW_TOUCHDOWN
    assert exact.step((0.0, 1.2, 0.3), (math.radians(120), 0.0, 0.0)).status is StepStatus.NEGATIVE_FORWARD_SPEED
    assert exact.step((0.0, 1.2, 6.0), (math.radians(100), 0.0, 0.0)).status is StepStatus.SPRING_TENSION_AT_TOUCHDOWN
    tip = HopperExactMap(dataclasses.replace(P, phi_max=0.005))
    assert tip.step((0.0, 1.3, 1.5), u).status is StepStatus.BODY_TIPPED
    soft = HopperExactMap(HopperParams.from_gamma(3.0))
    assert soft.step((0.0, 2.5, 1.0), (math.radians(95), -0.05, -0.05)).status is StepStatus.SPRING_BOTTOM_OUT
    assert exact.step((0.0, 1000.0, 1.0), u).status is StepStatus.NO_TOUCHDOWN
    assert (
        exact.step((0.0, 2.997, 2.571), (math.radians(83.9), -0.044, 0.007)).status is StepStatus.LEG_FORCE_NONPOSITIVE
    )
    # (the attitude feed-forward's share changed the stance: the earlier witness (1.501, 3.246) at 94.4° is now a
    # LEG_FORCE_NONPOSITIVE jump; this one has the status at 93.0° too, and at 1.35 m, 94.0°)
    assert (
        exact.step((0.0, 1.4, 2.8), (math.radians(93.5), 0.01, 0.005)).status is StepStatus.LIFTOFF_VELOCITY_NONPOSITIVE
    )
    slack = HopperExactMap(dataclasses.replace(P, retract=0.0, omega_leg=1.0))  # a leg that does not lift
    assert slack.step((0.0, 1.3, 1.5), (math.radians(100), 0.0, -0.05)).status is StepStatus.FOOT_SCUFF
    # saturation is counted, not hidden: a large swing saturates the flight PD
    s = exact.step((0.0, 1.4, 1.5), (math.radians(120), 0.0, 0.0))
    assert s.n_torque_sat >= 1


def test_trajectory_comes_from_the_same_run(exact):
    apex, u = (0.0, 1.3, 1.5), (math.radians(100), 0.02, 0.0)
    tr = trajectory(exact, apex, u, n=300)
    s = exact.step(apex, u)
    assert tr.y[-1] == pytest.approx(s.apex.y, abs=1e-8) and tr.dx[-1] == pytest.approx(s.apex.dx, abs=1e-8)
    st = tr.mode == 1
    assert st.any() and np.all(tr.R_y[st] > 0)
    assert abs(tr.dy[-1]) < 1e-8


# ---------------------------------------------------------------- control
def test_apex_controller_on_the_approximate_map_runs_the_hopper():
    plan = HopperApproxMap(impact="exact")
    ctl = ApexController(plan)
    start = HopperApex.from_com(0.0, 1.3, 1.5)
    log = run_jumps(HopperExactMap(), ctl, start, (1.3, 1.5), 4)
    assert all(s is StepStatus.OK for s in log.status)
    assert log.apex.shape == (5, 9)
    err = np.abs(log.apex[1:, 1:3] - np.array([1.3, 1.5]))
    # after the first jump (from the upright apex, before the body settles at its lean) the error is the
    # approximate map's own: measured <= 1.1 mm, 10 mm/s here; the study's worst over 300 jumps 3.1 mm, 13 mm/s
    assert np.all(err[1:, 0] < 0.005) and np.all(err[1:, 1] < 0.02)


def test_compiled_stance_conserves_energy_with_the_actuator_frozen_and_no_hip_torque():
    """On the hybrid driver itself: touchdown⁺ to take-off, E = T + V_g + ½kδ² is constant (ℓ_act frozen, τ = 0)."""
    m = HopperExactMap(hip="none", actuator="frozen", rtol=1e-12, atol=1e-14)
    for apex, th in (((0.0, 1.3, 1.5), 100.0), ((0.0, 1.2, 1.0), 97.0), ((0.0, 1.4, 2.0), 104.0)):
        s = m.step(apex, (math.radians(th), 0.03, -0.02))
        assert s.t_takeoff is not None
        e = np.empty(1)
        generated.stance_energy(np.array(s.touchdown[:3]), np.array(s.touchdown[3:]), DYN, e)
        d_td = s.touchdown[1] - P.ell0 - s.l_nl_td
        e_td = e[0] + 0.5 * P.k * d_td**2
        generated.stance_energy(np.array(s.takeoff_stance[:3]), np.array(s.takeoff_stance[3:]), DYN, e)
        e_to = e[0]  # the spring is at rest at take-off
        assert abs(e_to - e_td) <= CONSERVATION_TOL * abs(e_td)


@pytest.mark.parametrize(
    "kw",
    [dict(hip="attitude"), dict(hip="none"), dict(sea="reaction"), dict(actuator="ideal"), dict(actuator="frozen")],
)
def test_exact_map_contract_every_option(kw):
    check_return_map(HopperExactMap(**kw), n=8, seed=3)


def test_approx_map_contract_without_the_attitude_term():
    check_return_map(HopperApproxMap(attitude=False), n=24, seed=3)


def test_bad_map_options_raise_naming_the_option():
    for cls, kw in (
        (HopperExactMap, dict(hip="pd")),
        (HopperExactMap, dict(sea="x")),
        (HopperExactMap, dict(actuator="ideal ")),
        (HopperApproxMap, dict(impact="none")),
        (HopperApproxMap, dict(method="exact")),
    ):
        with pytest.raises(ParameterError, match=next(iter(kw))):
            cls(**kw)


#: apexes and controls of the hopper-tracking study (simulated apexes: body tilted and spinning, leg swinging)
STUDY_JUMPS = np.array(
    [
        [5.4608, 1.3005, 1.4933, -0.2036, 0.0479, 1.7035, 0.3187, 0.9001, -0.0045, 1.7153, 0.0066, 0.0178],
        [21.412, 1.2156, 1.5877, -0.1856, -0.065, 1.6901, 0.721, 0.9004, -0.0136, 1.7335, 0.013, 0.0159],
        [41.5006, 1.1501, 1.5328, -0.1722, -0.1135, 1.6571, 1.1465, 0.9009, -0.033, 1.7263, -0.0003, 0.0078],
    ]
)


#: the gains the study jumps above were recorded with (the plain PD, under which the body leaned ~ -0.2 rad)
P_PLAIN_PD = dataclasses.replace(P, kp_att=40.0, kd_att=20.0, kff_att=0.0)


def _tilted(jumps: np.ndarray, phi: float) -> np.ndarray:
    out = jumps.copy()
    out[:, 3:5] = (phi, 0.0)  # the same jumps from a body tilted by phi, not spinning
    return out


@pytest.mark.parametrize(
    "p, jumps",
    [(P_PLAIN_PD, STUDY_JUMPS), (P, _tilted(STUDY_JUMPS, -0.1)), (P, _tilted(STUDY_JUMPS, 0.1))],
    ids=["recorded-plain-pd", "tilted-back-default", "tilted-forward-default"],
)
def test_attitude_deflection_predicts_the_simulated_effect_of_the_attitude_torque(p, jumps):
    """Eq. (21) corrected: the approximate map's take-off change by the stance attitude torque τ_c equals the
    simulator's.

    The simulator with and without the attitude torque (kp_att = kd_att = kff_att = 0) has the same flight and
    touchdown, so the take-off difference is the effect of τ_c alone; the approximate map's deflection (the
    variational equation along the stance, with the take-off shift) must match it within 3 % (measured
    ~0.5 %; the constant-coefficient form it replaces, ℓ ≡ ℓ0, was 16 % off on θ and 9 % on θ̇).  Run on the
    study jumps with the gains they were recorded with, and on the same jumps from a body tilted by ∓0.1 rad
    with the default law (feed-forward + PD).
    """
    A, U = np.ascontiguousarray(jumps[:, :9]), np.ascontiguousarray(jumps[:, 9:])
    p0 = dataclasses.replace(p, kp_att=0.0, kd_att=0.0, kff_att=0.0)  # no attitude torque at all
    sim = HopperExactMap(p).step_batch(A, U)
    sim0 = HopperExactMap(p0).step_batch(A, U)
    apx = HopperApproxMap(p).step_batch(A, U)
    apx0 = HopperApproxMap(p, attitude=False).step_batch(A, U)
    assert sim.ok.all() and sim0.ok.all() and apx.ok.all() and apx0.ok.all()
    d_sim = sim.values("takeoff_stance") - sim0.values("takeoff_stance")
    d_apx = apx.values("takeoff_stance") - apx0.values("takeoff_stance")
    for j in (0, 3):  # θ, θ̇ at take-off
        assert np.all(np.abs(d_sim[:, j]) > 0.005)  # the torque matters
        np.testing.assert_allclose(d_apx[:, j], d_sim[:, j], rtol=0.03)
    dt_sim = sim.values("t_takeoff") - sim0.values("t_takeoff")
    dt_apx = apx.values("t_takeoff") - apx0.values("t_takeoff")
    np.testing.assert_allclose(dt_apx, dt_sim, rtol=0.2)  # the take-off shift (sub-ms)
    # and the next apex's forward speed: the approximate map is as close with the torque as without it
    e = np.abs(apx.values("apex")[:, 2] - sim.values("apex")[:, 2])
    e0 = np.abs(apx0.values("apex")[:, 2] - sim0.values("apex")[:, 2])
    assert np.all(e < e0 + 0.003) and np.all(e < 0.015)


def test_approx_scalar_step_leaves_no_state_behind():
    """The lean scalar path reuses scratch records: a jump reaching the bottom then one failing must equal fresh
    maps."""
    S, U = HopperApproxMap().sample_inputs(20, np.random.default_rng(5))
    m = HopperApproxMap()
    b = m.step_batch(S, U)
    for i in list(range(20)) + [3, 0, 7]:
        one = m.step(S[i], U[i])
        assert one.status == b.status[i]
        row = b.row(i)
        for name, v in row.items():
            if name != "status" and v is not None:
                np.testing.assert_array_equal(np.asarray(getattr(one, name), float), np.asarray(v, float))


# ---------------------------------------------------------------- review findings (the planar-hopper work, second pass)
#: the COM height at which the upright hopper with its leg vertical at ℓ0 touches down
Y_TD_VERTICAL = P.ell0 - P.m / (P.M + P.m) * (P.ell0 - P.ell_l)


@pytest.mark.parametrize("cls", [HopperExactMap, HopperApproxMap])
def test_an_apex_already_tipped_is_body_tipped(cls):
    m = cls(hip="none") if cls is HopperExactMap else cls()
    tipped = HopperApex(0.0, 1.3, 1.5, 1.2, 0.0, math.pi / 2, 0.0, 0.9, 0.0)  # φ = 1.2 > φ_max = 1.047
    assert m.step(tipped, (1.745, 0.02, 0.0)).status is StepStatus.BODY_TIPPED
    assert m.step(tipped._replace(phi=-1.2), (1.745, 0.02, 0.0)).status is StepStatus.BODY_TIPPED
    b = m.step_batch(np.array([tipped, tipped._replace(phi=0.0)]), np.array([1.745, 0.02, 0.0]))
    assert b.status[0] == StepStatus.BODY_TIPPED and b.status[1] != StepStatus.BODY_TIPPED


@pytest.mark.parametrize("cls", [HopperExactMap, HopperApproxMap])
def test_an_apex_not_moving_forward_is_one_typed_status(cls):
    """Backward or zero forward speed: NEGATIVE_FORWARD_SPEED in both maps (as the active-SLIP maps)."""
    m = cls()
    u = (math.radians(100), 0.02, 0.0)
    for v in (-1.5, -0.2, 0.0):
        s = m.step((0.0, 1.3, v), u)
        assert s.status is StepStatus.NEGATIVE_FORWARD_SPEED, (v, s.status)
        assert math.isfinite(s.t_touchdown)
    assert m.step((0.0, 1.3, 1.5), u).ok


@pytest.mark.parametrize(
    "field, value",
    [
        ("ell", 0.0),
        ("ell", -0.5),
        ("ell", 11.0),
        ("theta", 0.0),
        ("theta", math.pi),
        ("phi", 4.0),
        ("dphi", math.nan),
        ("dell", math.inf),
        ("dtheta", 2e4),
        ("x", math.nan),
        ("dx", 2e3),
    ],
)
@pytest.mark.parametrize("cls", [HopperExactMap, HopperApproxMap])
def test_bad_apex_fields_raise_naming_the_field(cls, field, value):
    m = cls()
    a = HopperApex.from_com(0.0, 1.3, 1.5)._replace(**{field: value})
    u = (math.radians(100), 0.02, 0.0)
    for call in (
        lambda: m.step(a, u),
        lambda: m.step(np.array(a), np.array(u)),
        lambda: m.step_batch(np.array([HopperApex.from_com(0.0, 1.3, 1.5), a]), np.array([u, u])),
    ):
        # the scalar calls name the field, the batch also its row; ``argument`` says the same for code
        with pytest.raises(ParameterError, match=rf"apex\.{field}(\[\d+\])? = ") as e:
            call()
        assert e.value.argument == f"state.{field}"


def test_a_leg_standing_on_its_spring_is_no_liftoff(exact):
    """Just above touchdown, leg vertical, nearly at rest: the spring never reaches its rest length (ℓ_nl ≈ Mg/k)."""
    s = exact.step((0.0, Y_TD_VERTICAL + 0.01, 0.01), (math.pi / 2, 0.0, 0.0))
    assert s.status is StepStatus.NO_LIFTOFF
    assert math.isfinite(s.t_touchdown)


def test_current_and_actuator_limits_are_counted():
    u0 = (math.radians(100), 0.02, 0.0)
    assert HopperExactMap().step((0.0, 1.3, 1.5), u0).n_current_sat == 0
    low = HopperExactMap(dataclasses.replace(P, u_max=5.0)).step((0.0, 1.3, 1.5), u0)
    assert low.ok and low.n_current_sat >= 1
    u = (math.radians(100), 0.05, -0.05)
    s = HopperExactMap().step((0.0, 1.3, 1.5), u)
    assert s.ok and s.n_lact_over == 0 and s.n_vact_over == 0
    tight = HopperExactMap(dataclasses.replace(P, lact_max=0.05, vact_max=0.3))
    st = tight.step((0.0, 1.3, 1.5), u)
    assert st.ok and st.n_lact_over >= 1 and st.n_vact_over >= 1
    # not enforced: the jump is the same as without the limits
    assert st.apex.dx == pytest.approx(s.apex.dx, abs=1e-9)
    # the counts agree with the sampled actuator: beyond the limits exactly when counted
    tr = trajectory(tight, (0.0, 1.3, 1.5), u, n=3000)
    stn = tr.mode == 1
    assert np.max(np.abs(tr.ell_act[stn])) > 0.05 and np.max(np.abs(tr.dell_act[stn])) > 0.3
    assert np.max(np.abs(tr.ell_act[stn])) < 0.1 and s.n_lact_over == 0
    assert HopperApproxMap().step((0.0, 1.3, 1.5), u).n_lact_over == 0


def test_ramped_pfl_stance_follows_the_closed_form_eq5():
    """Ideal PFL with the ℓ_c ramps: e = ℓ - ℓ0 - ℓ_c obeys ë = -ω² e (ℓ̈_c = 0 between the kinks) and ė jumps by
    minus the change of the ramp rate at each kink — eq. (5) piecewise, against the simulated leg length."""
    m = HopperExactMap(actuator="ideal")
    apex, u = (0.0, 1.3, 1.4), (math.radians(100), 0.02, -0.03)
    s = m.step(apex, u)
    assert s.ok
    w = math.sqrt(P.k / P.M)
    vc = P.v_c
    _, l0, _, _, ld0, _ = s.touchdown
    tb = s.t_bottom
    t1 = u[1] / vc  # end of the first ramp (0 -> ℓ_c1)
    assert t1 < tb
    lc_b = u[1]
    t2 = tb + abs(u[2] - lc_b) / vc  # end of the second ramp (ℓ_c1 -> ℓ_c2)
    assert t2 < s.t_takeoff
    r2 = math.copysign(vc, u[2] - lc_b)
    # kinks (time, ramp rate after it)
    kinks = [(0.0, vc), (t1, 0.0), (tb, r2), (t2, 0.0)]

    def closed(t):
        e, ed = l0 - P.ell0, ld0 - vc
        lc = 0.0
        for (ta, ra), nxt in zip(kinks, kinks[1:] + [(math.inf, 0.0)]):
            tb_ = min(nxt[0], t)
            dt = tb_ - ta
            e, ed = e * math.cos(w * dt) + ed / w * math.sin(w * dt), -e * w * math.sin(w * dt) + ed * math.cos(w * dt)
            lc += ra * dt
            if t <= nxt[0]:
                return P.ell0 + lc + e, ed + ra
            ed -= nxt[1] - ra  # ė = ℓ̇ - ℓ̇_c: the rate change moves ė
        raise AssertionError

    # the bottom (ℓ̇ = 0) where the closed form has it, and the leg length along the stance
    assert closed(tb)[1] == pytest.approx(0.0, abs=1e-8)
    tr = trajectory(m, apex, u, n=2000)
    st = tr.mode == 1
    ts = tr.t[st] - s.t_touchdown
    ell = np.array([closed(t)[0] for t in ts])
    assert np.max(np.abs(ell - tr.ell[st])) < 1e-7
    l_to = closed(s.t_takeoff)
    assert s.takeoff_stance[1] == pytest.approx(l_to[0], abs=1e-8)
    assert s.takeoff_stance[4] == pytest.approx(l_to[1], abs=1e-7)


@pytest.mark.parametrize("impact", ["exact", "paper"])
def test_approx_map_compiled_planning_equals_its_step_batch(impact):
    # SupportsCompiledApexPlanning: the residual rows (sharing the stance before the bottom along ℓ_c2) are
    # bitwise those of step_batch, and the compiled solve plans as the step_batch LM path
    from slipkit.maps import SupportsCompiledApexPlanning, SupportsCompiledPlanning

    m = HopperApproxMap(impact=impact)
    assert isinstance(m, SupportsCompiledApexPlanning) and not isinstance(m, SupportsCompiledPlanning)
    ctl = ApexController(m, solver="lm")
    G = ctl._grid
    rng = np.random.default_rng(3)
    for _ in range(3):
        a = np.array(HopperApex.from_com(0.0, rng.uniform(1.15, 1.5), rng.uniform(0.6, 2.0)))
        a[3], a[4] = rng.uniform(-0.05, 0.05), rng.uniform(-0.3, 0.3)
        tgt = (rng.uniform(1.2, 1.45), rng.uniform(0.8, 1.8))
        R, ok = m.apex_residuals(a, G, tgt)
        b = m.step_batch(np.repeat(a[None, :], len(G), axis=0), G)
        assert 0 < ok.sum() and np.array_equal(ok == 1, b.ok)
        assert np.array_equal(R[ok == 1], ((m.tracked(b) - tgt) / m.tracked_scales)[b.ok])
        slow = ApexController(m, solver="lm")
        slow._apex_compiled = False  # the step_batch path
        u1, u2 = ctl.control_for(a, tgt), slow.control_for(a, tgt)
        assert np.allclose(u1, u2, atol=1e-6) and abs(ctl.last_cost - slow.last_cost) < 1e-7
    with pytest.raises(ParameterError, match="ground"):
        m.apex_residuals(a, G[:2], (1.3, 1.4), ground=0.1)
