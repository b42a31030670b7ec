"""The terrain and foothold studies in quick mode: they run, count failures, and their headline numbers hold."""

import numpy as np

from slipkit.aslip.studies import aslip_footholds, aslip_rough_terrain, aslip_terrain_recovery


def test_footholds_study_beats_the_papers_mean_error():
    r = aslip_footholds(quick=True)
    e = np.asarray(r.tables["fig21"]["error"])
    assert len(e) == 20 and np.mean(e) < 0.0205  # paper: 2.05 cm over 50 steps
    assert r.comparisons and "failures" in r.extras


def test_rough_terrain_update_lowers_the_mean_cost():
    r = aslip_rough_terrain(quick=True)
    plain, upd = np.asarray(r.tables["fig20_plain"]["J"]), np.asarray(r.tables["fig20_update"]["J"])
    assert len(plain) == len(upd) == 15
    assert np.mean(upd) < np.mean(plain)
    g = np.asarray(r.tables["fig20_update"]["ground"])
    assert np.ptp(g) > 0.1  # the terrain is rough


def test_recovery_study_counts_every_cell():
    r = aslip_terrain_recovery(quick=True)
    ny, nx = r.extras["shape"]
    for key in ("plain", "update", "robust"):
        for dh in (-0.5, -0.2, 0.2, 0.5):
            ex = r.extras[f"{key}_{dh:+.1f}"]
            n_fail = sum(ex["failures"].values())
            # every cell is blank, recovered, not recovered after 15 jumps, or a failed run (which may recover first)
            assert ex["recovered"] + ex["blank"] + ex["not_recovered"] + n_fail >= ny * nx
            assert ex["blank"] == (0 if dh < 0 else 3)
    # the robust controller's misses are each classified from computed facts
    for c in r.extras["robust_misses"]:
        assert c["verdict"] in ("outside", "information", "planner", "undetermined")
        assert (c["survivors"] == 0) == (c["verdict"] == "outside")
    fig19 = np.asarray(r.tables["fig19_robust"]["J"])
    assert len(fig19) == 15 and np.flatnonzero(fig19 <= 1.0)[0] < 5  # within 1 % in 5 jumps, no per-case setting


def test_foothold_horizon_quick_run_leaves_the_error_verdicts_open():
    """20 jumps per (map, N) cannot decide the paper's error claims: the quick run says so instead of flipping."""
    from slipkit.aslip.studies import aslip_foothold_horizon
    from slipkit.studies import Verdict

    r = aslip_foothold_horizon(quick=True)
    rows = {c.quantity: c for c in r.comparisons}
    for q in (
        "mean foothold error, numeric (exact-map) planner, N = 2 [cm]",
        "mean foothold error, approximate planner, N = 6 [cm]",
    ):
        assert rows[q].verdict is Verdict.UNDECIDED and "quick run" in rows[q].note
    t = r.tables["fig17"]
    assert set(np.asarray(t["map"])) == {"exact", "paper", "improved"} and r.config["processes"] == 1
    assert np.all(np.asarray(t["mean_error_low_cm"]) <= np.asarray(t["mean_error_cm"]))
