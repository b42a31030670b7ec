"""Planning-path benchmark (issue 8): controller, in-stance update and foothold planner per jump.

    python benchmarks/bench_planning.py [--jumps 40] [--horizons 1,2,3,4,5,6]

Medians on this machine, planning on the improved approximate map, plant = exact map
with saturation.  Targets (issue 8): ApexController.control_for <= 1 ms per jump at
equal or better J than the Nelder-Mead controller of today; in-stance ℓ_c2 update <=
0.2 ms; foothold planner N = 6 <= 20 ms per jump (paper: 0.05 s).
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from _common import machine, table

from slipkit.aslip import AslipApproxMap, AslipExactMap
from slipkit.aslip import _planning as KP
from slipkit.aslip._layout import OUTPUTS
from slipkit.control import ApexController, FootholdPlanner, run_footholds, run_jumps
from slipkit.control.apex import stance_lc2
from slipkit.terrain import flat, step

DEG = math.pi / 180


def footholds(start, n, rng, lo=0.3, hi=1.0):
    """First foothold where the start apex lands with θ_TD = 100°, then spacings U(lo, hi) ℓ0."""
    x, y, dx = start
    f0 = x + dx * math.sqrt(2 * (y - math.sin(100 * DEG)) / 9.81) - math.cos(100 * DEG)
    return f0 + np.concatenate([[0.0], np.cumsum(rng.uniform(lo, hi, n - 1))])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jumps", type=int, default=40)
    ap.add_argument("--horizons", default="1,2,3,4,5,6")
    a = ap.parse_args()
    pm = AslipApproxMap(method="improved")
    plant = AslipExactMap(saturation=True)
    print(machine())
    rows = []
    # 1. the one-step controller: today's Nelder-Mead and the batched Levenberg-Marquardt path
    cases = ((1.4, 1.5), (1.8, 2.2), (1.2, 0.9), (2.2, 2.8), (1.1, 0.6), (2.4, 0.7), (1.6, 1.2), (2.0, 2.0))
    res = {}
    for solver in ("nelder-mead", "lm"):
        ts, Js, Cs = [], [], []
        for y, dx in cases:
            ctl = ApexController(pm, solver=solver)
            inner = ctl.control_for

            def timed(*args, _inner=inner):
                t0 = time.perf_counter()
                out = _inner(*args)
                ts.append(time.perf_counter() - t0)
                return out
            ctl.control_for = timed
            log = run_jumps(plant, ctl, (0.0, y, dx), (y, dx), 8)
            Js += list(log.planned_cost)
            Cs += list(log.cost)
        res[solver] = np.median(ts)
        rows.append([f"ApexController(solver={solver!r}).control_for", f"{1e3 * np.median(ts):.2f} ms",
                     f"planned J median {np.median(Js):.2g} % (max {np.max(Js):.2g}); executed J mean "
                     f"{np.mean(Cs):.2f} % (max {np.max(Cs):.2f})", "<= 1 ms at equal or better planned J"])
    rows.append(["  ratio Nelder-Mead / LM", f"{res['nelder-mead'] / res['lm']:.0f}x", "", ""])
    # 2. in-stance update, compiled
    rng = np.random.default_rng(0)
    tt = []
    rec = OUTPUTS.new(1)[0]
    for _ in range(200):
        apx = (0.0, rng.uniform(1.3, 2.3), rng.uniform(1.0, 2.5))
        u = (rng.uniform(98, 110) * DEG, rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03))
        h = rng.uniform(-0.5, 0.3)
        stance_lc2(pm, apx, u, h, (apx[1], apx[2]))
        t0 = time.perf_counter()
        stance_lc2(pm, apx, u, h, (apx[1], apx[2]))
        tt.append(time.perf_counter() - t0)
    rows.append(["in-stance ℓ_c2 update (stance_lc2, compiled)", f"{1e3 * np.median(tt):.3f} ms", "11-point scan + 24 golden",
                 "<= 0.2 ms"])
    # one approximate jump in the compiled path
    m, only, P = pm._m, pm._only, pm._P
    t0 = time.perf_counter()
    for _ in range(20000):
        KP.jump(0.0, 1.5, 1.5, 100 * DEG, 0.01, 0.0, 0.0, P, m, only, rec)
    tj = (time.perf_counter() - t0) / 20000
    rows.append(["one approximate jump, compiled (incl. dispatch)", f"{1e6 * tj:.2f} µs", "", ""])
    # 3. foothold planner per horizon
    for N in (int(v) for v in a.horizons.split(",")):
        pl = FootholdPlanner(pm, horizon=N)
        start = (0.0, 1.4, 1.2)
        F = footholds(start, a.jumps + N + 2, np.random.default_rng(1))
        lg = run_footholds(plant, pl, start, F, 1.4, a.jumps)
        # a full residual + Jacobian evaluation (1 + 3N candidates) in one call
        U = np.tile([100 * DEG, 0.0, 0.0], (1 + 3 * N, N))
        tc = []
        for _ in range(200):
            t0 = time.perf_counter()
            pl.residuals(start, U, F, -1, 1.4, flat())
            tc.append(time.perf_counter() - t0)
        rows.append([f"FootholdPlanner N = {N} per jump", f"{1e3 * np.median(lg.plan_time):.2f} ms",
                     f"mean error {100 * np.mean(lg.error):.2f} cm over {len(lg.error)} jumps; cost+Jacobian call "
                     f"{1e6 * np.median(tc):.0f} µs", "<= 20 ms at N = 6"])
    print(table(rows, ["what", "median", "notes", "target"]))


if __name__ == "__main__":
    main()
