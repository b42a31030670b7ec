"""The viability studies (quick runs): vibly's SLIP demo, the active SLIP's viable set, the MFPT study."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from slipkit.studies.base import Verdict, run_study


def test_viability_slip_reproduces_vibly_on_its_grid(tmp_path):
    res, folder = run_study("viability-slip", tmp_path, quick=True)
    rows = {c.quantity: c for c in res.comparisons}
    for q in (
        "viable states (viability kernel) on vibly's grid",
        "safety measure per state (fraction of viable actions)",
        "viable state-action pairs on vibly's grid, vibly's edge rule (outside='clip')",
    ):
        assert rows[q].verdict is Verdict.REPRODUCED, rows[q]
    assert res.extras["differing_off_boundary"] == 0
    assert res.extras["pairs_differing_clip"] == 0  # every pair as vibly's own code classifies it
    st = res.tables["states"]
    assert len(st["s"]) == 180 and int(np.sum(st["viable"])) == res.extras["viable_states"]
    assert (folder / "figure.png").stat().st_size > 0
    assert json.loads((folder / "result.json").read_text())["study"] == "viability-slip"


def test_aslip_viability_quick(tmp_path):
    res, folder = run_study("aslip-viability", tmp_path, quick=True)
    by = res.extras["by_limits"]
    assert len(by) == 4
    n = len(res.tables["viable"]["y"])
    for c in by.values():
        assert 0 <= c["viable_states"] <= n and c["numerical"] == 0
    # no viable pair without a viable state, and the capture basin's target is in it
    assert res.extras["capture_basin"]["nodes"] >= res.extras["capture_basin"]["target_nodes"] >= 1
    assert (folder / "viable.csv").exists() and (folder / "figure.png").exists()


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_aslip_mfpt_quick(tmp_path):
    res, folder = run_study("aslip-mfpt", tmp_path, quick=True)
    t = res.tables["mfpt"]
    assert list(t["controller"]) == ["plain", "plain + update", "adaptive", "adaptive + update"]
    assert np.all(np.asarray(t["chain_at_start"], dtype=float) >= 1.0)
    assert np.all(np.asarray(t["eigenvalue"], dtype=float) < 1.0)
    assert (folder / "mfpt.csv").exists()
    ts = res.tables["sensor"]
    assert list(ts["controller"]) == ["plain"] and float(ts["sd_y"][0]) > 0
    assert np.all(np.asarray(ts["chain_at_start"], dtype=float) >= 1.0)
    assert (folder / "sensor.csv").exists()


def test_aslip_mfpt_sizes_and_ratio_interval():
    from slipkit.aslip.studies.mfpt import _config, _ratio, _runs

    full, paper = _config(False), _config(False, paper_size=True)
    # runs from the stride budget, within [min_runs, max_runs]; none beyond the budget's MFPT bound
    assert _runs(full, 3.0) == full["max_runs"]
    assert _runs(full, 15.0) == math.ceil(full["mc_strides"] / 15.0)
    assert _runs(full, full["mc_mfpt"] * 1.01) == 0
    assert _runs(paper, 150.0) == max(paper["min_runs"], math.ceil(paper["mc_strides"] / 150.0))
    assert paper["mc_mfpt"] > full["mc_mfpt"] and paper["mc_strides"] > full["mc_strides"]
    # chain / MC: the MC interval [lo, hi] maps to [chain / hi, chain / lo], the estimate inside
    iv = _ratio(12.0, 10.0, (8.0, 13.0), 150)
    assert iv.low == 12.0 / 13.0 and iv.high == 12.0 / 8.0 and iv.low < iv.estimate == 1.2 < iv.high and iv.n == 150
