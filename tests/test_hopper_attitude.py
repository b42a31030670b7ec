"""The planar hopper's stance attitude torque: a feed-forward of the leg's swing momentum plus a PD.

From tilted and spinning apexes: the approximate map predicts the simulator's stance torque, and the closed
loop (planner on the approximate map, the simulator as plant) rights the body and keeps tracking; without the
feed-forward the body settles at a lean of about -τ_ff / k_p.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from slipkit.control import ApexController
from slipkit.errors import ParameterError
from slipkit.hopper import HopperApex, HopperApproxMap, HopperExactMap, HopperParams
from slipkit.hopper import _approx as approx
from slipkit.hopper import _systems as systems

P = HopperParams()
TARGET = (1.3, 1.5)


def _apex(phi: float, dphi: float, y: float = TARGET[0], dx: float = TARGET[1]) -> np.ndarray:
    return np.array(HopperApex(0.0, y, dx, phi, dphi, math.pi / 2, 0.0, P.ell0, 0.0))


def _closed_loop(p: HopperParams, apex: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """n jumps toward TARGET: planner ApexController on the approximate map, the simulator as plant."""
    plant = HopperExactMap(p)
    ctl = ApexController(HopperApproxMap(p, impact="exact"), solver="lm")
    apexes = [apex]
    for _ in range(n):
        u = ctl.control_for(apexes[-1], TARGET)
        s = plant.step(apexes[-1], u)
        assert s.ok, s.status
        nxt = np.array(s.apex)
        ctl.observe(apexes[-1], u, nxt)
        apexes.append(nxt)
    a = np.array(apexes[1:])
    return a[:, 3], np.abs(a[:, 1:3] - np.array(TARGET))


def test_feedforward_is_the_swing_momentum_over_the_half_period():
    l, thd = 0.97, -1.2
    i_rel = P.J_l + P.M * P.m / (P.M + P.m) * (l - P.ell_l) ** 2
    want = -i_rel * thd / (math.pi * math.sqrt(P.M / P.k))
    assert systems.attitude_feedforward(l, thd, P.M, P.m, P.J_l, P.ell_l, P.k, False) == pytest.approx(want, rel=1e-14)
    assert want > 0  # the leg swings backward in stance: the body needs a forward (counter-clockwise) torque
    # with the leg's inertia cancelled (hip="massless-leg") the body keeps M l^2 / (M l^2 + I_l) of the torque
    share = P.M * l**2 / (P.M * l**2 + P.m * P.ell_l**2 + P.J_l)
    got = systems.attitude_feedforward(l, thd, P.M, P.m, P.J_l, P.ell_l, P.k, True)
    assert got * share == pytest.approx(want, rel=1e-14)


def test_the_body_keeps_its_share_of_the_attitude_torque_under_the_massless_leg_hip():
    """Under hip="massless-leg" the body's angular impulse over the stance is τ_c T M l^2/(M l^2 + I_l) plus the
    cancelling torque's own small terms, not τ_c T: J Δφ̇ = ∫τ, and the simulator's stance shows the share."""
    from slipkit.hopper import trajectory

    p = P
    a = _apex(0.0, 0.0)
    tr = trajectory(HopperExactMap(p), a, (math.radians(100.0), 0.0, 0.0), n=4000)
    d = tr.data
    st = d["mode"] == 1
    t, tau, th = d["t"][st], d["tau"][st], d["theta"][st]
    td, to = np.array(tr.step.touchdown), np.array(tr.step.takeoff_stance)
    i_l = p.m * p.ell_l**2 + p.J_l
    tau_c = p.kff_att * systems.attitude_feedforward(td[1], td[3], p.M, p.m, p.J_l, p.ell_l, p.k, True)
    tau_c -= p.kp_att * td[2] + p.kd_att * td[5]
    impulse = np.trapezoid(tau, t)
    assert p.J * (to[5] - td[5]) == pytest.approx(impulse, rel=2e-3)  # the body gets the hip torque's impulse
    # ∫τ = τ_c ∫ M l^2/(M l^2 + I_l) dt - I_l Δθ̇ - m l_l g ∫cos θ dt (the cancelling torque's integral)
    ell = d["ell"][st]
    want = (
        tau_c * np.trapezoid(p.M * ell**2 / (p.M * ell**2 + i_l), t)
        - i_l * (to[3] - td[3])
        - p.m * p.ell_l * p.g * np.trapezoid(np.cos(th), t)
    )
    assert impulse == pytest.approx(want, rel=2e-2)
    assert abs(impulse - tau_c * tr.step.t_takeoff) > 0.05 * abs(impulse)  # the share matters (~11 %)


@pytest.mark.parametrize("phi, dphi", [(0.15, 0.0), (-0.12, 0.0), (0.0, 0.8), (0.0, -0.8), (0.1, -0.5)])
def test_approx_predicts_the_simulators_attitude_torque_from_tilted_and_spinning_apexes(phi, dphi):
    """τ_c = k_ff τ_ff(ℓ, θ̇_TD) - k_p φ_TD - k_d φ̇_TD: the map's prediction from the apex against the simulator's
    touchdown state (within 2 % of the torque's size, and 0.2 N m)."""
    a = _apex(phi, dphi)
    th = math.radians(100.0)
    s = HopperExactMap(P).step(a, (th, 0.0, 0.0))
    assert s.touchdown is not None, s.status  # τ_c is set at touchdown (the stance may fail later: a fast spin)
    td = np.array(s.touchdown)  # post-impact (θ, ℓ, φ, θ̇, ℓ̇, φ̇)
    ff = systems.attitude_feedforward(td[1], td[3], P.M, P.m, P.J_l, P.ell_l, P.k, True)
    tau_sim = P.kff_att * ff - P.kp_att * td[2] - P.kd_att * td[5]
    m = HopperApproxMap(P, impact="exact")
    pre = approx.approx_touchdown(a, th, m._K, m._impact)
    tau_apx = approx.attitude_torque(a, th, pre[1], pre[6], m._K)
    assert abs(tau_sim) > 1.0  # the tilt or spin matters
    assert abs(tau_apx - tau_sim) <= max(0.2, 0.02 * abs(tau_sim))


@pytest.mark.parametrize("phi, dphi", [(0.15, 0.0), (-0.15, 0.0), (0.0, 1.0), (0.1, -0.8)])
def test_the_body_rights_itself_from_a_tilted_or_spinning_apex(phi, dphi):
    """The tilt or spin dies out while the target is held: over jumps 11-16 the mean apex |φ| is <= 1° (measured
    0.61-0.91°) and none exceeds 2.5° (measured <= 1.97°); from jump 4 on the apex is within 5 mm and 30 mm/s of the
    target (measured <= 2.0 mm, 13 mm/s).  The first jumps swing through several degrees (up to 14° after a
    1 rad/s spin): the stance torque and the planner's next touchdown angle act on the same stride."""
    ph, err = _closed_loop(P, _apex(phi, dphi), 16)
    late = np.abs(np.degrees(ph[10:]))
    assert late.mean() <= 1.0 and late.max() <= 2.5
    assert np.all(err[3:, 0] <= 5e-3) and np.all(err[3:, 1] <= 0.03)


def test_without_the_feedforward_the_body_leans():
    """k_ff = 0 (the plain PD): the body settles at about -τ_ff / k_p; with it, within 1° of upright."""
    plain = dataclasses.replace(P, kff_att=0.0)
    ph0, _ = _closed_loop(plain, _apex(0.0, 0.0), 14)
    ph1, _ = _closed_loop(P, _apex(0.0, 0.0), 14)
    lean0, lean1 = np.degrees(ph0[6:]).mean(), np.degrees(ph1[6:]).mean()
    assert lean0 < -2.0  # τ_ff ≈ 6 N m at k_p = 120 N m/rad: ≈ -3°
    assert abs(lean1) <= 1.0


def test_hip_mode_names():
    """ "massless-leg" says what the mode does (the leg angle follows the massless-leg SLIP equation); "track", its
    older name, still works and gives the same jump."""
    a, u = _apex(0.05, 0.3), (math.radians(100.0), 0.01, 0.02)
    new, old = HopperExactMap(hip="massless-leg"), HopperExactMap(hip="track")
    assert new.hip == old.hip == HopperExactMap().hip == "massless-leg"
    np.testing.assert_array_equal(np.array(new.step(a, u).apex), np.array(old.step(a, u).apex))
    with pytest.raises(ParameterError, match="massless-leg"):
        HopperExactMap(hip="slip")
