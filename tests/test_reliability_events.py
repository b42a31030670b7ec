"""Event-location cases of the active SLIP's exact maps found by the reliability review.

Each is a jump where the map at its default tolerance disagreed with the independent
``solve_ivp`` reference (``tests/reference``) because of how an event was located, with the
inputs that showed it.
"""

import math

import pytest
from reference.aslip_saturated_reference import saturated_jump

from slipkit.aslip import AslipExactMap, AslipParams

#: ℓ̇_act dips through 0 and back within ~10 ms near the bottom: two kinks of |P_act| inside one step
_DIP = AslipParams(
    M=1113.0725966407815,
    ell0=0.5171576889709161,
    ellk0=0.5005574331584187,
    ellk_min=0.0,
    k=2058675.802324612,
    v_c=0.01504422373160898,
    lc_max=0.0,
    lact_max=0.0008801374479491416,
    vact_max=0.00946096821751298,
    g=34.96111511737011,
)
_DIP_APEX = (0.0, 0.600765918943417, 2.9214353419587047)
_DIP_CTL = (1.9473191439301656, 0.0, 0.0)


@pytest.mark.parametrize("fast", [True, False])
def test_work_books_see_a_dip_of_the_actuator_speed_inside_one_step(fast):
    """work_abs was 670.0407 J (fast), 670.0434 J (full); |work_signed| 670.0434 J, the reference 670.0491 J."""
    p = _DIP
    s = AslipExactMap(p, fast=fast).step(_DIP_APEX, _DIP_CTL)
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    ref = saturated_jump(_DIP_APEX, _DIP_CTL, actuation="pfl", lact_max=math.inf, vact_max=math.inf, **kw)
    assert s.status.name == ref["status"] == "OK"
    assert ref["switches"]["kink"] == 2
    assert s.work_abs >= abs(s.work_signed)
    assert s.work_abs == pytest.approx(ref["work_abs"], rel=1e-8)
    assert s.work_signed == pytest.approx(ref["work_signed"], rel=1e-8)


@pytest.mark.parametrize(
    "actuation, fast, p, apex, ctl",
    [
        (
            "pfl_only",
            True,
            AslipParams(),
            (0.0, 1.2038015770098314, 2.2621114147426775),
            (1.974283284832521, -0.01517921806043443, -0.03865799309895207),
        ),
        (
            "pfl",
            False,
            AslipParams(
                M=511.50723399807083,
                ell0=1.6412749702158247,
                ellk0=0.5565005160819169,
                ellk_min=0.0,
                k=3383725.0959192077,
                v_c=0.010130430276246513,
                lc_max=0.0,
                lact_max=0.10209966206892018,
                vact_max=6.437840250119658,
                g=39.11663927687641,
            ),
            (0.0, 1.9736963434482673, 5.3593038391117895),
            (1.9235534881345553, 0.0, 0.0),
        ),
    ],
)
def test_work_books_see_the_second_kink_after_a_restart_that_lands_on_the_root(actuation, fast, p, apex, ctl):
    """ℓ̇_act dips below 0 for ~7 ms early in the stance; the first kink's restart landed exactly on ℓ̇_act = 0.

    With the guard at exactly 0 at the start of the next step, neither the crossing test nor the
    bump test saw ℓ̇_act go negative and come back, so that 20 ms step straddled the second kink:
    work_abs was 37.81258 J against |work_signed| 37.81455 J and the reference's 37.81619 J (Table I
    parameters, 1 of 10^6 wide rows; the second case 116.96253 vs 116.96593 J).  A guard with a rate
    that starts on zero now takes the side its rate points to.
    """
    s = AslipExactMap(p, actuation=actuation, fast=fast).step(apex, ctl)
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    ref = saturated_jump(apex, ctl, actuation=actuation, lact_max=math.inf, vact_max=math.inf, **kw)
    assert s.status.name == ref["status"] == "OK"
    assert ref["switches"]["kink"] == 2
    assert s.work_abs >= abs(s.work_signed)
    assert s.work_abs == pytest.approx(ref["work_abs"], rel=1e-8)
    assert s.work_signed == pytest.approx(ref["work_signed"], rel=1e-8)
