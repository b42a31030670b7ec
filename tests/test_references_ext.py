"""Active SLIP against independent references: statuses and every field, saturation and sensor noise.

The references (``tests/reference/aslip_saturated_reference.py``,
``tests/reference/aslip_noise_reference.py``) are plain ``solve_ivp`` and share no
code with slipkit.  Every comparison checks the **status** (the StepStatus name, not
only OK / not OK) and, where defined, the apex, the take-off state and times, the
bottom, the touchdown quantities and the actuator work.  A status disagreement is a
failure: nothing is filtered out with ``assume``; the sweeps count the disagreements
by (map status, reference status) and print the table in the failure message.

Issue 7 item 7: ``AslipExactMap(saturation=True)`` ends 0.02-0.2 % of valid Table I
jumps in ``MAX_STEPS``; ``MAX_STEPS_CASES`` below are such jumps (found by a
100,000-row scan of the box at γ = 10, 12.5, 15, 17.5, 20 on 667efa0), with the
outcome the reference gives for them.  These tests fail until the map is fixed.
"""
import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from reference.aslip_noise_reference import noisy_jump
from reference.aslip_saturated_reference import saturated_jump
from slipkit.aslip import AslipExactMap, AslipParams, SensorNoise

DEG = math.pi / 180
# next apex, take-off state and times: the map integrates at rtol 1e-10 (default), the references at
# rtol 1e-12 with every switch located as an event; measured agreement <= 1e-11 where both succeed
# (issue 7 quotes <= 1.5e-8 for its own integration of the same law), so 1e-8 leaves 3 decades
APEX_TOL = 1e-8
# take-off time and state: the take-off point may slide along the trajectory without moving the apex
# (the spring force vanishes there); issue #3's standard for the exact maps is 1e-7.  Measured on
# 667efa0 at the default rtol 1e-10: <= 4e-9 without a clip switch, up to 5e-7 (Δt 5e-8 s) after a
# position-clip switch of the saturated map (it steps through the switch, issue 7 item 7)
TAKEOFF_TOL = 1e-7
# closed forms (ballistic fall, touchdown velocity, ℓ_nl,TD, pre-load): round-off only
CLOSED_TOL = 1e-12
# the map's work quadrature is not error-controlled (~1e-5 relative, docs/decisions.md)
WORK_RTOL = 1e-4

_HAS_TO = ("OK", "LIFTOFF_VELOCITY_NONPOSITIVE")


def _sat_kw(p, limits=True):
    kw = dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g)
    kw.update(lact_max=p.lact_max, vact_max=p.vact_max) if limits else kw.update(lact_max=math.inf,
                                                                                  vact_max=math.inf)
    return kw


def _noise_kw(p, nz):
    return dict(M=p.M, ell0=p.ell0, ellk0=p.ellk0, ellk_min=p.ellk_min, k=p.k, v_c=p.v_c, g=p.g,
                sigma_theta=nz.sigma_theta, sigma_thetadot=nz.sigma_thetadot, sigma_ell=nz.sigma_ell,
                period=nz.period)


def _close(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.all(np.abs(a - b) <= tol * (1.0 + np.abs(b))))


def compare(step, ref, work=True, passive=False, preload=True):
    """Differences between a map's AslipStep and a reference dict (empty list: they agree)."""
    bad = []
    st_ref = ref["status"]
    if step.status.name != st_ref:
        return [f"status map {step.status.name} != reference {st_ref}"]
    if st_ref == "APEX_BELOW_TOUCHDOWN":
        return bad
    for name in ("t_touchdown", "foot_x") + (() if passive else ("l_nl_td",)):
        if not _close(getattr(step, name), ref[name], CLOSED_TOL):
            bad.append(f"{name} map {getattr(step, name)!r} != reference {ref[name]!r}")
    if st_ref in ("SPRING_TENSION_AT_TOUCHDOWN", "LEG_FORCE_NONPOSITIVE"):
        return bad
    if preload and not _close(step.preload_energy, ref["preload_energy"], CLOSED_TOL):
        bad.append(f"preload_energy map {step.preload_energy!r} != reference {ref['preload_energy']!r}")
    if st_ref in _HAS_TO or "t_bottom" in ref:
        if (step.t_bottom is None) != ("t_bottom" not in ref):
            bad.append(f"t_bottom map {step.t_bottom!r} vs reference {ref.get('t_bottom')!r}")
        elif step.t_bottom is not None:
            for name in ("t_bottom", "theta_bottom"):
                if not _close(getattr(step, name), ref[name], APEX_TOL):
                    bad.append(f"{name} map {getattr(step, name)!r} != reference {ref[name]!r}")
    if st_ref in _HAS_TO:
        for name in ("t_takeoff", "takeoff", "theta_takeoff"):
            if not _close(getattr(step, name), ref[name], TAKEOFF_TOL):
                bad.append(f"{name} map {getattr(step, name)!r} != reference {ref[name]!r}")
        if work and step.work_signed is not None:
            scale = abs(ref["work_abs"]) + 1e-9
            if abs(step.work_signed - ref["work_signed"]) > WORK_RTOL * scale:
                bad.append(f"work_signed map {step.work_signed!r} != reference {ref['work_signed']!r}")
            if abs(step.work_abs - ref["work_abs"]) > WORK_RTOL * scale:
                bad.append(f"work_abs map {step.work_abs!r} != reference {ref['work_abs']!r}")
    if st_ref == "OK" and not _close(tuple(step.apex), ref["apex"], APEX_TOL):
        bad.append(f"apex map {tuple(step.apex)!r} != reference {ref['apex']!r}")
    return bad


def _report(pairs: Counter, examples: list) -> str:
    lines = ["map status | reference status | count"] + [f"{a} | {b} | {n}" for (a, b), n in sorted(pairs.items())]
    lines += ["first disagreements:"] + [repr(e) for e in examples[:8]]
    return "\n".join(lines)


# ----------------------------------------------------------------- strategies (Table I box)
@st.composite
def table1_case(draw, gamma=(10.0, 20.0)):
    """(params, apex, control): y ∈ [1, 1.8] m, ẋ ∈ [0.5, 3] m/s, θ_TD ∈ [90°, 135°], |ℓ_c| <= 0.05 m."""
    p = AslipParams.from_gamma(draw(st.floats(*gamma)))
    apex = (draw(st.floats(-2.0, 2.0)), draw(st.floats(1.0, 1.8)), draw(st.floats(0.5, 3.0)))
    ctl = (draw(st.floats(90.0, 135.0)) * DEG, draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.05, 0.05)))
    return p, apex, ctl


def _box(n, rng, gamma=(10.0, 20.0)):
    g = rng.uniform(*gamma, n)
    S = np.column_stack([np.zeros(n), rng.uniform(1.0, 1.8, n), rng.uniform(0.5, 3.0, n)])
    U = np.column_stack([np.radians(rng.uniform(90, 135, n)), rng.uniform(-0.05, 0.05, n),
                         rng.uniform(-0.05, 0.05, n)])
    return g, S, U


# ========================================================== saturation (Table I limits)
@given(case=table1_case(), act=st.sampled_from(["pfl", "pfl_only"]))
def test_saturated_map_matches_reference(case, act):
    p, apex, ctl = case
    s = AslipExactMap(p, actuation=act, saturation=True).step(apex, ctl)
    ref = saturated_jump(apex, ctl, actuation=act, **_sat_kw(p))
    assert ref["status"] != "REFERENCE_FAILED", ref
    bad = compare(s, ref)
    assert not bad, (apex, ctl, p.gamma, bad)


def test_saturated_box_sweep_counts_disagreements():
    """300 Table I jumps (γ ∈ [10, 20]) against the reference: every disagreement is counted."""
    rng = np.random.default_rng(20240707)
    g, S, U = _box(300, rng)
    pairs, examples = Counter(), []
    for gam, apex, ctl in zip(g, S, U):
        p = AslipParams.from_gamma(gam)
        s = AslipExactMap(p, saturation=True).step(apex, ctl)
        ref = saturated_jump(apex, ctl, **_sat_kw(p))
        bad = compare(s, ref)
        if bad:
            pairs[(s.status.name, ref["status"])] += 1
            examples.append((gam, tuple(apex), tuple(ctl), bad))
    assert not pairs, _report(pairs, examples)


def test_saturated_map_never_ends_a_valid_jump_in_max_steps():
    """Issue 7 item 7: no numerical status on valid Table I inputs (4,000 rows at γ = 10 and 12.5)."""
    rng = np.random.default_rng(77)
    counts = {}
    for gam in (10.0, 12.5):
        _, S, U = _box(2000, rng)
        b = AslipExactMap(AslipParams.from_gamma(gam), saturation=True).step_batch(S, U)
        counts[gam] = int(np.sum(b.status >= 100))
    assert not any(counts.values()), f"rows with a numerical status per γ: {counts}"


#: (γ, (y, ẋ), (θ_TD, ℓ_c1, ℓ_c2), reference status): jumps the saturated map ends in MAX_STEPS on
#: 667efa0; first the case quoted in issue 7 (ẋ = 3.49 m/s is just outside the box)
MAX_STEPS_CASES = [
    (20.0, (1.599967, 3.489195), (1.672287, -0.016277, -0.02658), "LIFTOFF_VELOCITY_NONPOSITIVE"),
    (10.0, (1.6797546741171574, 1.6822070637655528), (2.059826485372694, 0.028084302263258462, -0.030768034911748034), 'SPRING_BOTTOM_OUT'),
    (10.0, (1.625117185689085, 1.3833370683034023), (1.6928263383583328, 0.029996938766454997, 0.006930345716105589), 'SPRING_BOTTOM_OUT'),
    (10.0, (1.231425094754449, 0.8597745972886754), (2.0806925435355414, 0.033516441218229207, 0.03527056263932045), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.5464917130900409, 0.7627071784039092), (1.9392703092870158, 0.018079264072702023, 0.01118325464807949), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.2360505271480036, 1.29393935287922), (2.079333199786329, 0.025370078316778524, -0.018969457300185545), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.562662524531356, 2.4730777928734407), (1.6786881149592152, -0.03696368038037462, 0.04318990499459906), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (10.0, (1.3022856270442429, 0.5099531859527985), (1.653099836797388, 0.03000409386600182, -0.045241157081649934), 'OK'),
    (10.0, (1.3419256604458414, 2.4775365374209057), (2.2300841181741275, 0.028713972562767295, -0.019896816095222793), 'SPRING_BOTTOM_OUT'),
    (10.0, (1.1992019210802032, 1.144546980756135), (1.6089306675266932, 0.037905437282039434, -0.04243249325841328), 'OK'),
    (10.0, (1.2431329202171097, 1.5489227155371958), (1.8205935463701046, 0.04507977742457313, -0.036390105243011575), 'OK'),
    (10.0, (1.0272731084295885, 0.9030246416093439), (1.701140455072799, 0.03213785365353393, -0.03836160154091139), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (10.0, (1.7169781741565244, 1.2777963328747919), (1.7271574747875793, 0.016575321287381373, -0.034975982891264995), 'SPRING_BOTTOM_OUT'),
    (10.0, (1.7660806478242732, 2.3605752803177245), (1.6989680777572482, -0.03592357062390508, -0.011155415627468648), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (10.0, (1.2756100839666602, 0.7745446691628639), (1.7098073276789172, 0.041307526959083476, -0.003942910798078979), 'OK'),
    (10.0, (1.359485146226833, 1.1681378060679541), (1.5812111019962545, 0.03816995041066186, -0.017698283628653923), 'OK'),
    (10.0, (1.7097144672094131, 2.450203771674764), (1.6812026933926973, -0.028166991541689414, -0.004795989149652055), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (10.0, (1.6680410560770609, 1.9712854172753353), (1.6383417385279027, -0.044935580127402154, -0.034433592845987196), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (10.0, (1.0605336650475314, 0.8259148821506943), (1.6909244703569335, 0.035884679570788613, -0.047804484976171895), 'OK'),
    (10.0, (1.2710813729287762, 1.6255166591557337), (1.8332274071564458, 0.03499451645111644, -0.03125276911842159), 'OK'),
    (10.0, (1.3487760180235904, 1.5612315733574804), (1.7010957845650436, 0.044097389834505674, -0.04791557316386008), 'OK'),
    (10.0, (1.1863102782603605, 1.9354543503550545), (1.9779142484283063, 0.0142250020304749, 0.0024679954266898646), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.0573010103877085, 2.0017456070900543), (2.3058899168744036, 0.04823822439904399, 0.0342453105878152), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.628539894349528, 1.4289191471488762), (2.006186744308862, 0.023972760350078295, -0.028192840822149148), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.3272779024756423, 1.6931467488272949), (1.9202563129256007, 0.013615752807065493, -0.040644753124557155), 'NEGATIVE_FORWARD_SPEED'),
    (10.0, (1.1415615601685898, 1.0517842528844166), (1.6966853529192154, 0.026689747600980085, -0.0027664955274540187), 'OK'),
    (10.0, (1.3638447771580087, 1.5770799460135547), (1.7698109444309773, 0.01878260241328901, 0.01746086242607625), 'OK'),
    (12.5, (1.2637092878917677, 2.8155464577514304), (2.0999457206419336, 0.04805292719844105, -0.029787845409641123), 'NEGATIVE_FORWARD_SPEED'),
    (12.5, (1.574677549672644, 1.374167555500317), (1.797657901400488, 0.03139045260377914, -0.035096036982409554), 'OK'),
    (12.5, (1.580720159214152, 2.8381173115936345), (1.7249627622551904, -0.03747539229852004, 0.02785506103966115), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.1781764303633655, 2.868141693526394), (1.6348294645348145, -0.0422533284961141, 0.03734623771938374), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.2453894378325292, 2.780094476147703), (1.5883242251233338, -0.02973206534175117, 0.030770706299204573), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.00138841825657, 0.9486538934676401), (1.9014479620947646, 0.03666789306239675, 0.01973910785994515), 'NEGATIVE_FORWARD_SPEED'),
    (12.5, (1.6117140445032332, 2.9989987202892494), (1.6830882830664524, -0.037139503437338885, 0.012334072462172184), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.2626982548388255, 1.9777804936872703), (1.865086963576982, 0.04845238977011, -0.04014929630614497), 'OK'),
    (12.5, (1.031309940458755, 0.9083636459315785), (1.6179079521129383, 0.027672740202013102, 0.01821599067184021), 'OK'),
    (12.5, (1.3282982889501045, 2.9058389644614615), (1.6276600651315158, -0.002248648805445508, 0.04283755352228295), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.6532186736953625, 2.8148850169642516), (1.7348793619510383, -0.02311701345556362, -0.03500542745423588), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.0080661939821525, 1.4089549976990052), (1.6598153844378016, 0.045105095561901204, -0.0432100076588815), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.237708914500379, 2.916663631084214), (1.5896217977477591, -0.020627574875020684, 0.03128171367938258), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.7424977934642008, 2.6460314094803987), (1.6114415351778795, 0.019322916563431672, -0.01429092073590639), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (12.5, (1.2803182685944534, 1.6299178469292408), (1.933115324478045, 0.03729059321385504, -0.04069582782638351), 'NEGATIVE_FORWARD_SPEED'),
    (12.5, (1.2746937344993279, 1.1180590487784872), (1.8472735864138814, 0.029257010320582144, 0.00637026097656794), 'NEGATIVE_FORWARD_SPEED'),
    (15.0, (1.3808601831380227, 0.8574116326386806), (1.7140922551259348, 0.04167744482537815, -0.023611744962419523), 'OK'),
    (15.0, (1.650110813554908, 1.1755034008290335), (1.7111028216996131, 0.04679253466358571, -0.003807262140464951), 'OK'),
    (15.0, (1.3648564120281497, 2.775311191199651), (1.6345926040587286, -0.04564238370277338, -0.023433196571171877), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (15.0, (1.793280902905126, 2.986339823366872), (1.7050113608513158, -0.04905696795716578, 0.006137851279716555), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (15.0, (1.7663683941023367, 2.8420515027331175), (1.6634348257865637, -0.03248326311574105, 0.002791283870019645), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (15.0, (1.525279515921262, 1.6963003187504073), (1.902292973390096, 0.03862939625340432, 0.028317906596914827), 'NEGATIVE_FORWARD_SPEED'),
    (15.0, (1.1969982935057897, 1.986340769774982), (2.0217505526798694, 0.04746625929716723, 0.02270604569174714), 'NEGATIVE_FORWARD_SPEED'),
    (17.5, (1.715368937283016, 2.3552387843272973), (1.5927641823889434, -0.048504709786184, -0.047281311322342284), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
    (17.5, (1.1372492850354576, 1.4695498673897291), (1.8800018631654225, 0.0499426440173797, 0.017465067586892424), 'OK'),
    (17.5, (1.7180541701794039, 2.973186334176732), (1.5900036924238552, -0.04149783515766318, 0.03720109962737085), 'LIFTOFF_VELOCITY_NONPOSITIVE'),
]


@pytest.mark.parametrize("gamma,apex,ctl,expected", MAX_STEPS_CASES,
                         ids=[f"g{c[0]:g}-{i}" for i, c in enumerate(MAX_STEPS_CASES)])
def test_saturated_max_steps_cases(gamma, apex, ctl, expected):
    p = AslipParams.from_gamma(gamma)
    apex = (0.0,) + tuple(apex)
    ref = saturated_jump(apex, ctl, **_sat_kw(p))
    assert ref["status"] == expected           # the reference is stable (its own regression)
    s = AslipExactMap(p, saturation=True).step(apex, ctl)
    bad = compare(s, ref)
    assert not bad, bad
    b = AslipExactMap(p, saturation=True).step_batch(np.array([apex]), np.array([ctl]))
    assert b.row(0)["status"].name == expected


# ====================================== ideal PFL and passive: statuses against the same reference
@given(case=table1_case(gamma=(10.0, 200.0)), act=st.sampled_from(["pfl", "pfl_only", "none"]),
       fast=st.booleans())
def test_exact_map_statuses_match_reference(case, act, fast):
    """The unsaturated exact map (the existing reference test skips bottom-out and tension): statuses too.

    The saturated reference with infinite limits is the ideal PFL law (ℓ_act tracks ℓ_nl + ℓ_c exactly).
    """
    p, apex, ctl = case
    s = AslipExactMap(p, actuation=act, fast=fast).step(apex, ctl)
    ref = saturated_jump(apex, ctl, actuation=act, **_sat_kw(p, limits=False))
    bad = compare(s, ref, passive=act == "none")
    assert not bad, (apex, ctl, p.gamma, act, fast, bad)


def test_exact_map_sweep_counts_disagreements():
    rng = np.random.default_rng(5150)
    g, S, U = _box(240, rng, gamma=(10.0, 200.0))
    pairs, examples = Counter(), []
    for i, (gam, apex, ctl) in enumerate(zip(g, S, U)):
        act = ("pfl", "pfl_only", "none")[i % 3]
        p = AslipParams.from_gamma(gam)
        s = AslipExactMap(p, actuation=act).step(apex, ctl)
        ref = saturated_jump(apex, ctl, actuation=act, **_sat_kw(p, limits=False))
        bad = compare(s, ref, passive=act == "none")
        if bad:
            pairs[(s.status.name, ref["status"])] += 1
            examples.append((act, gam, tuple(apex), tuple(ctl), bad))
    assert not pairs, _report(pairs, examples)


# ============================================================= sensor noise (sampled PFL law)
@given(case=table1_case(gamma=(10.0, 200.0)), act=st.sampled_from(["pfl", "pfl_only"]))
def test_noiseless_sampled_law_matches_reference(case, act):
    """σ = 0: the sampled, zero-order-hold PFL law against the reference at integration accuracy."""
    p, apex, ctl = case
    nz = SensorNoise(0.0, 0.0, 0.0)
    s = AslipExactMap(p, actuation=act, sensor_noise=nz).step(apex, ctl)
    ref = noisy_jump(apex, ctl, actuation=act, **_noise_kw(p, nz))
    bad = compare(s, ref, work=False)
    assert not bad, (apex, ctl, p.gamma, bad)


def test_noiseless_sampled_law_converges_to_ideal_pfl_at_first_order():
    """σ = 0: the zero-order hold's error against the ideal PFL map shrinks like the period (order 1)."""
    p = AslipParams.from_gamma(20)
    apex, ctl = (0.0, 1.4, 2.0), (103 * DEG, 0.02, -0.01)
    ideal = np.array(AslipExactMap(p, rtol=1e-12).step(apex, ctl).apex)
    periods = np.array([8e-3, 4e-3, 2e-3, 1e-3, 5e-4])
    err = [np.abs(np.array(AslipExactMap(p, rtol=1e-12, sensor_noise=SensorNoise(0, 0, 0, period=h)).step(
        apex, ctl).apex) - ideal).max() for h in periods]
    slope = np.polyfit(np.log(periods), np.log(err), 1)[0]
    assert abs(slope - 1.0) < 0.2, (err, slope)        # band: the hold error is O(h), constant drifts ±20 %


#: the random stream: numpy's legacy MT19937 seeded with the jump's seed (``SensorNoise.seed``, or the
#: per-row ``seeds`` of a batch), three standard normals per sample in the order θ, θ̇, ℓ, the first
#: sample at touchdown (np.random.RandomState(seed).standard_normal reproduces numba's np.random.randn)
def _legacy(seed):
    return np.random.RandomState(seed)


@given(case=table1_case(gamma=(10.0, 200.0)), seed=st.integers(0, 2 ** 31 - 1))
def test_noisy_map_matches_reference_on_the_same_stream(case, seed):
    p, apex, ctl = case
    nz = SensorNoise(seed=seed)
    s = AslipExactMap(p, sensor_noise=nz).step(apex, ctl)
    ref = noisy_jump(apex, ctl, noise_rng=_legacy(seed), **_noise_kw(p, nz))
    bad = compare(s, ref, work=False, preload=False)       # preload_energy: its own test below
    assert not bad, (apex, ctl, p.gamma, seed, bad)


def test_noisy_map_preload_energy_is_k_lnl_td_squared_over_2():
    """preload_energy is documented as k ℓ_nl,TD² / 2 (and l_nl_td is the exact ℓ_nl,TD); with sensor noise
    the map reports k ℓ_nl,m²/2 of the first *noisy* sample instead."""
    p = AslipParams.from_gamma(20)
    rng = np.random.default_rng(8)
    _, S, U = _box(32, rng)
    b = AslipExactMap(p, sensor_noise=SensorNoise(seed=2)).step_batch(S, U)
    has = ~np.ma.getmaskarray(b.preload_energy)
    pre, lnl = b.preload_energy.data[has], b.l_nl_td.data[has]
    rel = np.abs(pre - 0.5 * p.k * lnl ** 2) / (0.5 * p.k * lnl ** 2)
    assert rel.max() <= 1e-12, f"preload_energy differs from k l_nl_td²/2 by up to {rel.max():.3g} (relative)"


def test_noisy_batch_row_i_uses_its_seed():
    p = AslipParams.from_gamma(20)
    rng = np.random.default_rng(9)
    _, S, U = _box(24, rng)
    nz = SensorNoise(seed=100)
    b = AslipExactMap(p, sensor_noise=nz).step_batch(S, U, seeds=100 + np.arange(len(S)))
    for i in range(len(S)):
        ref = noisy_jump(S[i], U[i], noise_rng=_legacy(100 + i), **_noise_kw(p, nz))
        row = b.row(i)
        assert row["status"].name == ref["status"], i
        if ref["status"] == "OK":
            assert _close(row["apex"], ref["apex"], APEX_TOL), i


def test_noise_statistics_match_reference():
    """Independent of the stream: 160 seeds of the map vs 160 draws of the reference's own generator.

    Failure fraction within 4 binomial σ; next-apex y and ẋ two-sample KS p > 1e-3 (deterministic seeds).
    Controller period 2 ms (fewer samples, same law) to keep the reference fast.
    """
    p = AslipParams.from_gamma(20)
    apex, ctl = (0.0, 1.4, 2.0), (103 * DEG, 0.02, -0.01)
    nz = SensorNoise(sigma_theta=0.1, sigma_thetadot=0.1, sigma_ell=0.01, period=2e-3, seed=0)
    n = 160
    b = AslipExactMap(p, sensor_noise=nz).step_batch(np.repeat([apex], n, axis=0), np.array(ctl), seeds=np.arange(n))
    gen = np.random.default_rng(31337)
    refs = [noisy_jump(apex, ctl, noise_rng=gen, **_noise_kw(p, nz)) for _ in range(n)]
    ok_ref = np.array([r["status"] == "OK" for r in refs])
    f_map, f_ref = 1 - b.ok.mean(), 1 - ok_ref.mean()
    pool = 0.5 * (f_map + f_ref)
    assert abs(f_map - f_ref) <= 4 * math.sqrt(max(pool * (1 - pool), 1e-4) * 2 / n), (f_map, f_ref)
    A = np.asarray(b.apex.data[b.ok])
    R = np.array([r["apex"] for r in refs if r["status"] == "OK"])
    for j, name in ((1, "y"), (2, "xdot")):
        pval = stats.ks_2samp(A[:, j], R[:, j]).pvalue
        assert pval > 1e-3, (name, pval, A[:, j].mean(), R[:, j].mean(), A[:, j].std(), R[:, j].std())


@pytest.mark.parametrize("sigma", [0.0, 1.0], ids=["noiseless", "paper-noise"])
def test_noisy_map_energy_budget(sigma):
    """work_signed is documented as "= ΔE at apex"; under the sampled law ℓ_act jumps at every sample,
    and those jumps do work on the spring (the reference books k(δ_after² - δ_before²)/2 per jump)."""
    p = AslipParams.from_gamma(20)
    nz = SensorNoise(0.1 * sigma, 0.1 * sigma, 0.01 * sigma, seed=3)
    rng = np.random.default_rng(4)
    _, S, U = _box(64, rng)
    b = AslipExactMap(p, sensor_noise=nz).step_batch(S, U, seeds=3 + np.arange(len(S)))
    ok = b.ok
    assert ok.sum() > 10
    A = b.apex.data[ok]
    dE = p.M * p.g * (A[:, 1] - S[ok, 1]) + 0.5 * p.M * (A[:, 2] ** 2 - S[ok, 2] ** 2)
    e0 = p.M * p.g * S[ok, 1] + 0.5 * p.M * S[ok, 2] ** 2
    err = np.abs(b.work_signed.data[ok] - dE) / e0
    # the reference's own budget closes (a check of the reference)
    i = int(np.flatnonzero(ok)[0])
    ref = noisy_jump(S[i], U[i], noise_rng=_legacy(3 + i), **_noise_kw(p, nz))
    e_ref = p.M * p.g * (ref["apex"][1] - S[i, 1]) + 0.5 * p.M * (ref["apex"][2] ** 2 - S[i, 2] ** 2)
    assert ref["work_signed"] == pytest.approx(e_ref, rel=1e-8, abs=1e-8 * e0[0])
    assert err.max() <= 1e-6, f"work_signed - ΔE up to {err.max():.3g} of the jump's energy ({ok.sum()} OK rows)"


# ============================================== the saturated reference checks itself
def _brute_force_saturated(apex, ctl, p, max_step=4e-5):
    """The same law with the clips evaluated inside a non-smooth right-hand side (no switch events),
    small fixed-size steps: a check of the reference's mode bookkeeping, good to ~1e-6."""
    from scipy.integrate import solve_ivp
    M, k, g, l0, L, V = p.M, p.k, p.g, p.ell0, p.lact_max, p.vact_max
    G = 40 * math.sqrt(k / M)
    th_td, lc1, lc2 = ctl
    y_td = l0 * math.sin(th_td)
    tf = math.sqrt(2 * (apex[1] - y_td) / g)
    vx, vy, xr = apex[2], -g * tf, l0 * math.cos(th_td)
    ld0, thd0 = (xr * vx + y_td * vy) / l0, (xr * vy - y_td * vx) / l0 ** 2
    ramp = dict(c0=0.0, tgt=lc1, t0=0.0)

    def lc(t):
        s = 1.0 if ramp["tgt"] >= ramp["c0"] else -1.0
        te = ramp["t0"] + abs(ramp["tgt"] - ramp["c0"]) / p.v_c
        return (ramp["tgt"], 0.0) if t >= te else (ramp["c0"] + s * p.v_c * (t - ramp["t0"]), s * p.v_c)

    def rhs(t, z):
        l, ld, th, thd, a = z
        thdd = (-2 * ld * thd - g * math.cos(th)) / l
        c, cd = lc(t)
        q = M / k * (g * math.sin(th) - l * thd ** 2) + c
        qd = M / k * (g * math.cos(th) * thd - ld * thd ** 2 - 2 * l * thd * thdd) + cd
        r, rd = (L, 0.0) if q > L else ((-L, 0.0) if q < -L else (q, qd))
        v = min(V, max(-V, rd + G * (r - a)))
        v = 0.0 if (a >= L and v > 0) or (a <= -L and v < 0) else v
        return [ld, -k / M * (l - l0 - a) - g * math.sin(th) + l * thd ** 2, thd, thdd, v]

    def ev(f, d):
        f.terminal, f.direction = True, d
        return f
    bottom = ev(lambda t, z: z[1], 1)
    to = ev(lambda t, z: z[0] - l0 - z[4], 1)
    rev = ev(lambda t, z: z[1] * math.cos(z[2]) - z[0] * z[3] * math.sin(z[2]), -1)
    bo = ev(lambda t, z: z[0] - l0 - z[4] - (p.ellk_min - p.ellk0), -1)
    z, t = [l0, ld0, th_td, thd0, M / k * (g * math.sin(th_td) - l0 * thd0 ** 2)], 0.0
    for evs in ([bottom, to, rev, bo], [to, rev, bo]):
        sol = solve_ivp(rhs, (t, t + 3.0), z, method="RK45", rtol=1e-10, atol=1e-12, max_step=max_step, events=evs)
        hit = min((i for i in range(len(evs)) if sol.t_events[i].size), key=lambda i: sol.t_events[i][0])
        t, z = sol.t_events[hit][0], sol.y_events[hit][0]
        if evs[hit] is rev:
            return "NEGATIVE_FORWARD_SPEED", None
        if evs[hit] is bo:
            return "SPRING_BOTTOM_OUT", None
        if evs[hit] is to:
            break
        ramp.update(c0=lc(t)[0], tgt=lc2, t0=t)
    l, ld, th, thd, _ = z
    vx, vy = ld * math.cos(th) - l * thd * math.sin(th), ld * math.sin(th) + l * thd * math.cos(th)
    if vy <= 0:
        return "LIFTOFF_VELOCITY_NONPOSITIVE", None
    return "OK", np.array([l * math.sin(th) + vy ** 2 / (2 * g), vx])


@pytest.mark.slow
@pytest.mark.parametrize("i", [0, 2, 7])      # issue 7 case (position + rate clip); hold + bottom-out; OK (hold, kink)
def test_saturated_reference_agrees_with_brute_force(i):
    gamma, (y, dx), ctl, _ = MAX_STEPS_CASES[i]
    p = AslipParams.from_gamma(gamma)
    ref = saturated_jump((0.0, y, dx), ctl, **_sat_kw(p))
    st_, yx = _brute_force_saturated((0.0, y, dx), ctl, p)
    assert st_ == ref["status"]
    if yx is not None:
        np.testing.assert_allclose(yx, np.array(ref["apex"])[1:], atol=1e-6)   # the brute force's own accuracy
