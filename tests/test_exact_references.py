"""Every exact map at its DEFAULT tolerance against an independent ``solve_ivp`` reference.

A few hundred random jumps per map from its declared sample range (the engine is
``tests/reference/exact_checks.py``; ``benchmarks/bench_references.py`` runs >= 10^4 per
map).  Statuses must agree row by row and the next apex to ``APEX_BAR`` = 1e-6 m wherever
both complete; the failure message lists the disagreements.
"""

import numpy as np
import pytest
from reference.aslip_saturated_reference import saturated_jump
from reference.exact_checks import APEX_BAR, CONFIGS, check

from slipkit.aslip import AslipExactMap, AslipParams

ROWS = {"hopper": 80}  # the references take 0.03-0.3 s a jump (the hopper the slowest); the others run 200


@pytest.mark.parametrize("name", CONFIGS)
def test_exact_map_at_default_tolerance_matches_reference(name):
    t = check(name, ROWS.get(name, 200), seed=20261222)
    assert t.both_ok > 0.1 * t.rows, f"{name}: too few completed jumps to compare ({t.both_ok} of {t.rows})"
    assert t.ref_failed == 0
    assert not t.mismatches, f"{name}: status disagreements (map, reference, inputs): {t.mismatches[:5]}"
    assert t.max_dapex <= APEX_BAR, f"{name}: max |Δ apex| {t.max_dapex:.3g} at {t.worst}"


def test_saturated_jump_whose_kink_event_ties_with_the_clip_switch():
    """The saturating jump that was 6.5e-4 m off at the default tolerance.

    At t ≈ 0.2119 s the command ℓ_nl + ℓ_c crosses -ℓ_max upward: the reference clip lets go and
    ℓ̇_act jumps from ≈ 0⁻ to above the rate limit.  The kink guard (ℓ̇_act changes sign) and the
    clip's switch guard then have the same root; when the kink won the tie it was a RESTART, the
    regime was never re-settled, and the actuator tracked past its rate limit for ~17 ms.
    """
    p = AslipParams.from_gamma(10)
    apex = (0.0, 1.951413011772388, 3.3156522643711916)
    ctl = (1.856523415507593, 0.03493518156874113, -0.0343293234315445)
    s = AslipExactMap(p, saturation=True).step(apex, ctl)
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    ref = saturated_jump(apex, ctl, lact_max=p.lact_max, vact_max=p.vact_max, **kw)
    assert s.status.name == ref["status"] == "OK"
    assert max(abs(a - b) for a, b in zip(s.apex, ref["apex"])) <= 1e-8
    assert abs(s.t_takeoff - ref["t_takeoff"]) <= 1e-8
    # the same map at rtol 1e-12 (the witness) agrees too
    tight = AslipExactMap(p, saturation=True, rtol=1e-12).step(apex, ctl)
    assert max(abs(a - b) for a, b in zip(s.apex, tight.apex)) <= 1e-8


def test_saturated_jump_whose_rate_limit_event_state_is_inside_the_hysteresis():
    """The saturating jump that was 6.1e-5 m off at the default tolerance.

    At t ≈ 0.1013 s the tracking speed v reaches -v_max: the guard's root (dense output) is past
    the threshold, but the event state (a fresh step) was still 2.3e-12 v_max above it, inside the
    1e-12 hysteresis, so re-settling undid the switch to the rate limit; the restarted step then
    jumped over the whole rate-limited stretch (0.1013-0.1199 s).  The regime entered at the event
    now gets an exit band that covers that gap.
    """
    p = AslipParams.from_gamma(10)
    apex = (0.0, 1.598102983666997, 2.495446837104696)
    ctl = (1.7696066227669909, -0.0005481734662741017, 0.03821779705112291)
    mp = AslipExactMap(p, saturation=True)
    s = mp.step(apex, ctl)
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    ref = saturated_jump(apex, ctl, lact_max=p.lact_max, vact_max=p.vact_max, **kw)
    assert s.status.name == ref["status"] == "OK"
    assert ref["switches"]["rate"] >= 1  # the reference does rate-limit on this jump
    assert max(abs(a - b) for a, b in zip(s.apex, ref["apex"])) <= 1e-8
    assert abs(s.t_takeoff - ref["t_takeoff"]) <= 1e-8
    # the recorded run (the trajectory path) agrees with the step bit for bit
    rec, _ = mp.record(apex, ctl)
    assert rec.apex == s.apex


@pytest.mark.parametrize(
    "gamma, apex, ctl, dip",
    [
        (12.5, (0.0, 1.6811211782830098, 1.5390656609478366), (1.8680705531278639, -0.0185, 0.0069), 2.9e-4),
        (15.0, (0.0, 1.771185009256274, 2.663815678153429), (1.9554904470305692, -0.0468, 0.0447), 3.9e-5),
    ],
)
def test_reference_sees_a_bottom_out_that_dips_past_the_threshold_inside_one_step(gamma, apex, ctl, dip):
    """Two passive jumps of the 10^4-jump benchmark whose spring length dips below ℓ_k,min and back.

    The map said SPRING_BOTTOM_OUT (at its default tolerance and at rtol 1e-12); the reference said
    NEGATIVE_FORWARD_SPEED and OK: solve_ivp compares event signs only at step ends, and the spring
    length was below ℓ_k,min (by ``dip`` m) only between two of them.  The reference now checks every
    minimum of δ against the threshold; its own trajectory shows the dip.
    """
    p = AslipParams.from_gamma(gamma)
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    assert AslipExactMap(p, actuation="none").step(apex, ctl).status.name == "SPRING_BOTTOM_OUT"
    ref = saturated_jump(apex, ctl, actuation="none", dense=True, **kw)
    assert ref["status"] == "SPRING_BOTTOM_OUT"
    # the passive leg's δ = ℓ - ℓ0 has its minimum at ℓ̇ = 0: sample the reference's stance finely
    T = np.linspace(0.0, 0.3, 30001)
    Z = np.array([ref["dense"](t) for t in T])
    depth = (p.ellk_min - p.ellk0) - np.min(Z[:, 0] - p.ell0)
    assert 0.5 * dip < depth < 2 * dip
