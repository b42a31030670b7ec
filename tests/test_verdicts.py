"""Verdicts that can fail: each study verdict fed synthetic numbers comes out reproduced, differs or not decided.

The studies' quick runs check that the rows exist; these check that the criterion behind each row can go either
way, and that a sample too small to decide says so instead of flipping with the sample size.
"""

import math
from collections import Counter

import numpy as np
import pytest

from slipkit.aslip.studies.foothold_horizon import check_exact_n2, check_horizons, diff_interval
from slipkit.aslip.studies.noise import NOISE_BAND_PP, check_noise
from slipkit.aslip.studies.rough_terrain import check_update_gain, gain_interval
from slipkit.aslip.studies.terrain_recovery import fig19_reason
from slipkit.errors import ParameterError
from slipkit.studies import Interval, StudyResult, Verdict, mean_interval, paired_interval
from slipkit.studies.document import MARKS, counts_text, reason

R, D, U = Verdict.REPRODUCED, Verdict.DIFFERS, Verdict.UNDECIDED


def _res() -> StudyResult:
    return StudyResult("synthetic")


# --- the machinery ---------------------------------------------------------------------------------------------


def test_mean_interval_matches_the_student_t_formula():
    rng = np.random.default_rng(0)
    x = rng.normal(2.0, 0.5, 50)
    iv = mean_interval(x)
    from scipy import stats

    half = stats.t.ppf(0.975, 49) * x.std(ddof=1) / math.sqrt(50)
    assert iv.n == 50 and iv.estimate == pytest.approx(x.mean(), abs=1e-12)
    assert iv.low == pytest.approx(x.mean() - half, abs=1e-12) and iv.high == pytest.approx(x.mean() + half, abs=1e-12)
    # NaNs dropped; one sample: unbounded; none: NaN estimate, unbounded
    assert mean_interval(np.r_[x, np.nan]).n == 50
    one = mean_interval([1.0])
    assert one.estimate == 1.0 and one.low == -math.inf and one.high == math.inf
    assert mean_interval([]).n == 0
    with pytest.raises(ParameterError):
        mean_interval(x, level=1.0)
    with pytest.raises(ParameterError):
        paired_interval([1.0, 2.0], [1.0])
    assert paired_interval([1.0, 2.0, 3.0], [2.0, 3.0, 4.5]).estimate == pytest.approx(7 / 6)


@pytest.mark.parametrize(
    "low, high, want",
    [(0.1, 0.4, R), (0.6, 0.9, D), (0.4, 0.7, U), (-math.inf, math.inf, U)],
)
def test_check_interval_decides_by_where_the_interval_lies(low, high, want):
    res = _res()
    c = res.check_interval(
        "q", "0.5", "x", interval=Interval((low + high) / 2 if math.isfinite(low) else 0.0, low, high, 10),
        at_most=0.5, criterion="<= 0.5", why_not="too big",
    )  # fmt: skip
    assert c.verdict is want
    assert "95 %" in c.criterion and "10 samples" in c.criterion
    if want is D:
        assert c.note == "too big"
    if want is U:
        assert c.note.startswith("not decided at this size") and "too big" not in c.note
        assert reason(c) == c.note and MARKS[U].endswith("not decided at this size")


def test_check_interval_with_a_band_and_several_intervals():
    res = _res()
    inside, straddle, outside = Interval(1, 0.5, 1.5, 9), Interval(0, -0.5, 0.5, 9), Interval(3, 2.5, 3.5, 9)
    kw = dict(at_least=0.0, at_most=2.0, criterion="in [0, 2]", why_not="out")
    assert res.check_interval("a", "", "", interval=[inside, inside], **kw).verdict is R
    assert res.check_interval("b", "", "", interval=[inside, straddle], **kw).verdict is U
    assert res.check_interval("c", "", "", interval=[straddle, outside], **kw).verdict is D  # one wholly out
    assert res.check_interval("d", "", "", interval=Interval(-1, -1.5, -0.5, 9), **kw).verdict is D
    with pytest.raises(ValueError):
        res.check_interval("e", "", "", interval=inside, criterion="x")  # no bound
    with pytest.raises(ValueError):
        res.check_interval("f", "", "", interval=Interval(0, 1, 0, 3), at_most=1, criterion="x")  # low > high
    assert "1 not decided at this size" in counts_text({v: int(v is U) for v in Verdict})


def test_an_undecided_comparison_serialises_with_its_verdict(tmp_path):
    import json

    res = _res()
    res.check_interval("q", "1", "x", interval=Interval(1, 0, 2, 5), at_most=1.5, criterion="<= 1.5")
    res.write(tmp_path)
    row = json.loads((tmp_path / "result.json").read_text())["comparisons"][0]
    assert row["verdict"] == "not decided at this size" and row["note"].startswith("not decided")


# --- aslip-foothold-horizon -------------------------------------------------------------------------------------


def _errors(mean_cm: float, n: int, sd_cm: float, seed: int = 1) -> np.ndarray:
    """n per-jump errors [m] with exactly this mean and standard deviation."""
    z = np.random.default_rng(seed).normal(size=n)
    z = (z - z.mean()) / z.std(ddof=1)
    return (mean_cm + sd_cm * z) / 100


@pytest.mark.parametrize(
    "mean_cm, n, want",
    [(0.44, 10000, R), (0.70, 10000, D), (0.55, 20, U), (0.60, 200, U), (0.924, 2000, D), (0.442, 2000, R)],
)
def test_n6_verdict_is_reproduced_differs_or_undecided(mean_cm, n, want):
    """A mean near the bar (0.5625 cm) on a few jumps is not decided; far from it, or on many jumps, it is."""
    res = _res()
    improved = {N: _errors(mean_cm + 0.01 * (6 - N), n, 0.5) for N in (2, 3, 4, 5, 6)}
    check_horizons(res, improved, _errors(1.0, n, 0.5))
    row = res.comparisons[0]
    assert "N = 6" in row.quantity and row.verdict is want


def test_n6_reason_and_horizon_rows_say_what_the_run_did():
    res = _res()
    # best horizon N = 4; the error grows beyond it
    means = {2: 0.8, 3: 0.6, 4: 0.5, 5: 0.7, 6: 0.9}
    best = check_horizons(res, {N: _errors(m, 5000, 0.3) for N, m in means.items()}, _errors(1.0, 100, 0.5))
    n6, hz = res.comparisons
    assert best[0] == 4 and n6.verdict is D and "past this planner's best horizon (N = 4" in n6.note
    assert hz.verdict is D and "N = 4 → 5" in hz.note and "only beyond the best N = 4" in hz.note
    # best at N = 6 but still above the bar: the reason may not claim a better horizon
    res = _res()
    check_horizons(res, {N: _errors(1.0 - 0.05 * N, 5000, 0.3) for N in (2, 3, 4, 5, 6)}, _errors(1.0, 100, 0.5))
    n6, hz = res.comparisons
    assert n6.verdict is D and "best horizon, and its error is still above" in n6.note and "past" not in n6.note
    assert hz.verdict is R
    # growth before the best horizon: no claim about trading beyond it
    res = _res()
    check_horizons(res, {2: _errors(0.5, 50, 0.1), 3: _errors(0.6, 50, 0.1), 6: _errors(0.3, 50, 0.1)}, np.zeros(0))
    assert res.comparisons[1].verdict is D and "only beyond" not in res.comparisons[1].note


def test_diff_interval_is_welch():
    rng = np.random.default_rng(2)
    a, b = rng.normal(1.0, 0.5, 40), rng.normal(1.3, 1.0, 70)
    from scipy import stats

    r = stats.ttest_ind(b, a, equal_var=False)
    ci = r.confidence_interval(0.95)
    iv = diff_interval(a, b)
    assert iv.estimate == pytest.approx(b.mean() - a.mean(), abs=1e-12) and iv.n == 40
    assert iv.low == pytest.approx(ci.low, abs=1e-10) and iv.high == pytest.approx(ci.high, abs=1e-10)
    assert diff_interval(a[:1], b).low == -math.inf and math.isnan(diff_interval([], b).estimate)


@pytest.mark.parametrize("step_cm, n, want", [(-0.05, 5000, R), (0.05, 5000, D), (-0.05, 20, U), (0.0, 5000, U)])
def test_horizon_trend_is_decided_on_the_intervals_of_the_change(step_cm, n, want):
    """Errors that fall (rise) with N by a step far beyond the noise decide the row; a small sample or no change
    leaves it open (and says which horizons)."""
    res = _res()
    improved = {N: _errors(1.0 + step_cm * N, n, 0.3, seed=N) for N in (2, 3, 4, 5, 6)}
    check_horizons(res, improved, np.zeros(0))
    hz = res.comparisons[1]
    assert hz.verdict is want
    if want is U:
        assert hz.note.startswith("not decided at this size") and "straddles" in hz.note
    if want is D:
        assert "it grows at N = 2 → 3" in hz.note


@pytest.mark.parametrize("mean_cm, n, want", [(2.0, 500, R), (6.0, 500, D), (4.4, 4, U)])
def test_exact_planner_n2_verdict(mean_cm, n, want):
    res = _res()
    check_exact_n2(res, _errors(mean_cm, n, 1.0))
    assert res.comparisons[0].verdict is want
    res = _res()
    check_exact_n2(res, np.zeros(0))
    assert res.comparisons[0].verdict is U and res.comparisons[0].ours == "no jump was run"


# --- aslip-noise ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "shift, n, want",
    [(0.5, 4000, R), (NOISE_BAND_PP + 1.0, 4000, D), (-0.5, 4000, D), (0.02, 400, U), (NOISE_BAND_PP, 400, U)],
)
def test_noise_verdict_checks_both_sides(shift, n, want):
    """ "Noise degrades" is a lower bound (noisy above clean), "accuracy stays good" an upper one: both can fail."""
    rng = np.random.default_rng(3)
    clean = np.abs(rng.normal(2.0, 1.0, (n, 3)))
    noisy = clean + shift + rng.normal(0.0, 0.5, (n, 3))
    res = _res()
    check_noise(res, "γ = 20, improved", clean, noisy)
    c = res.comparisons[0]
    assert c.verdict is want
    if want is D:
        assert ("makes it smaller" if shift < 0 else "costs more than that") in c.note


# --- aslip-rough-terrain ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("plain_mean, upd_mean, n, want", [(2.0, 0.8, 300, R), (2.0, 1.9, 300, D), (2.0, 1.5, 15, U)])
def test_rough_terrain_update_gain_verdict(plain_mean, upd_mean, n, want):
    rng = np.random.default_rng(5)
    plain = plain_mean + rng.normal(0, 0.5, n)
    upd = upd_mean + rng.normal(0, 0.5, n)
    res = _res()
    check_update_gain(res, plain, upd, 1, {"plain": Counter(), "update": Counter()})
    c = res.comparisons[0]
    assert c.verdict is want
    if want is D:
        assert f"gains {100 * (1 - np.mean(upd) / np.mean(plain)):.0f} %" in c.note
    iv = gain_interval(plain, upd)
    assert iv.estimate == pytest.approx(np.mean(upd) - 0.75 * np.mean(plain))


def test_rough_terrain_heights_are_not_a_verdict():
    """The landing heights come from the generator's own bounds: shown as ours only, never 'reproduced'."""
    import inspect

    from slipkit.aslip.studies import rough_terrain

    src = inspect.getsource(rough_terrain.aslip_rough_terrain)
    i = src.index('"terrain: largest landing height')
    assert src[:i].rstrip().endswith("res.ours_only(")


# --- aslip-terrain-recovery -------------------------------------------------------------------------------------


def test_fig19_reason_follows_the_run():
    assert "SPRING_BOTTOM_OUT" in fig19_reason("SPRING_BOTTOM_OUT", 0, None, "update")
    assert "bottom-out comes before the bottom" in fig19_reason("SPRING_BOTTOM_OUT", 0, None, "update")
    # the robust controller re-plans l_c1 at touchdown, the plain one has no update: the explanation is the update's
    assert "before the bottom" not in fig19_reason("SPRING_BOTTOM_OUT", 2, None, "robust")
    assert "before the bottom" not in fig19_reason("SPRING_BOTTOM_OUT", 0, None, "plain")
    other = fig19_reason("NO_LIFTOFF", 3, None, "plain")
    assert "jump 4 ended in NO_LIFTOFF" == other and "bottom" not in other
    assert fig19_reason(None, 15, None, "plain") == "J stays above 1 % over all 15 jumps"
    assert fig19_reason(None, 15, 7, "robust") == "J reaches 1 % only after 7 jumps"


def test_undecided_row_says_why():
    """A run with no sample for the criterion (e.g. no Monte-Carlo cell with enough failures) is not decided, not
    'differs'."""
    c = _res().undecided(
        "q", "within 20 %", "0 of 0 cells", criterion="|a - b| <= 0.2 b", why="no cell has 20 failures"
    )
    assert c.verdict is U and c.note == "not decided at this size: no cell has 20 failures" and c.criterion
    with pytest.raises(ValueError):
        from slipkit.studies import Comparison

        Comparison("q", "", "", "", verdict=U, criterion="")
