"""Planning-path benchmark (the terrain and planning work): controller, in-stance update and foothold planner per jump.

    python benchmarks/bench_planning.py [--jumps 100] [--segments 3] [--horizons 1,2,3,4,5,6] [--exact-jumps 40]

Medians on this machine, planning on the improved approximate map, plant = exact map
with saturation.  Targets (the terrain and planning work): ApexController.control_for <= 1 ms per jump at
equal or better J than the Nelder-Mead controller of the reliability review (J = executed eq. 16 over
the same closed-loop runs); in-stance ℓ_c2 update <= 0.2 ms; foothold planner N = 6 <=
5 ms per jump (paper: 0.05 s), the numeric (exact-map) N = 2 planner fast enough for 1,000
jumps in the study.  Ratios: to the Nelder-Mead controller, to the issue's ~32 ms
AdaptiveApexController.control_for, to the earlier foothold planner (full-rollout rows,
clipped LM steps, ftol 1e-6, cold start whenever the shifted plan fails) on the same
footholds, and to the exact map's step_batch rollouts.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from _common import machine, table

from slipkit.aslip import AslipApproxMap, AslipExactMap
from slipkit.aslip import _planning as planning_
from slipkit.aslip._outputs import OUTPUTS
from slipkit.control import AdaptiveApexController, ApexController, FootholdPlanner, run_footholds, run_jumps
from slipkit.control._kernels import solve_box
from slipkit.control.apex import stance_lc2
from slipkit.control.options import LMOptions
from slipkit.maps import ResidualProblem
from slipkit.terrain import flat

DEG = math.pi / 180
#: AdaptiveApexController.control_for when the terrain and planning work was filed (~210 one-row step_batch calls) [ms]
BASELINE_MS = 32.0


def footholds(start, n, rng, lo=0.3, hi=1.0):
    """First foothold where the start apex lands with θ_TD = 100°, then spacings U(lo, hi) ℓ0."""
    x, y, dx = start
    f0 = x + dx * math.sqrt(2 * (y - math.sin(100 * DEG)) / 9.81) - math.cos(100 * DEG)
    return f0 + np.concatenate([[0.0], np.cumsum(rng.uniform(lo, hi, n - 1))])


class EarlierPlanner(FootholdPlanner):
    """The foothold planner before the paper-size work: full rollouts per row, clipped LM steps, ftol 1e-6."""

    DEFAULT_LM = LMOptions(max_iter=30, ftol=1e-6, atol=1e-10)
    active_set = False
    repair = False

    def _lm(self, st, u0, r0, c0, nf0, F, jp, y_des, terrain, max_iter, active_set=False):
        pm = self.planning_map
        m, only = pm._plan_method()
        N = self.horizon
        args = (
            *(float(v) for v in st), N, pm._P, m, only, terrain.edges, terrain.heights, F, int(jp), self.skip,
            float(y_des), math.sqrt(self.w_y), math.sqrt(self.w_xd), pm._recs(3 * N + 1), np.empty((3 * N + 1, 4)),
        )  # fmt: skip
        prob = ResidualProblem(planning_.foothold_rows_args, args, 2 * N + 1, 3 * N, 3 * N + 1)
        opts = self.lm if max_iter == self.lm.max_iter else self.lm._replace(max_iter=max_iter)
        u, cost, it = solve_box(prob, u0, c0, (self._LO, self._W), opts)
        self.last_iterations = it
        return u, cost


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jumps", type=int, default=100, help="foothold jumps per segment")
    ap.add_argument("--segments", type=int, default=3, help="foothold segments (fresh footholds) per horizon")
    ap.add_argument("--exact-jumps", type=int, default=40, help="jumps of the exact-map planner")
    ap.add_argument("--horizons", default="1,2,3,4,5,6")
    ap.add_argument("--runs", type=int, default=50, help="random closed-loop runs (8 jumps each) for the controllers")
    a = ap.parse_args()
    pm = AslipApproxMap(method="improved")
    plant = AslipExactMap(saturation=True)
    print(machine())
    rows = []
    # 1. the one-step controllers: Nelder-Mead (the reliability review) and the default compiled LM path, over the same
    # closed-loop runs: 8 fixed cases plus a.runs random (y, xdot) in Table I's box, each 8 jumps from its target
    rng = np.random.default_rng(11)
    cases = [(1.4, 1.5), (1.8, 2.2), (1.2, 0.9), (2.2, 2.8), (1.1, 0.6), (2.4, 0.7), (1.6, 1.2), (2.0, 2.0)]
    cases += [(rng.uniform(1.1, 2.4), rng.uniform(0.6, 2.8)) for _ in range(a.runs)]
    res = {}
    for cls in (ApexController, AdaptiveApexController):
        for solver in ("nelder-mead", None):
            ts, Js, Cs = [], [], []
            for y, dx in cases:
                ctl = cls(pm, solver=solver)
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
            name = ctl.solver
            res[(cls.__name__, name)] = (np.median(ts), np.mean(Cs))
            rows.append(
                [
                    f"{cls.__name__}(solver={name!r}).control_for",
                    f"{1e3 * np.median(ts):.2f} ms",
                    f"executed J mean {np.mean(Cs):.3f} % median {np.median(Cs):.3f} % over {len(Cs)} jumps "
                    f"({len(cases)} runs); planned J max {np.max(Js):.2g} %",
                    "<= 1 ms at equal or better J",
                ]
            )
        t_nm, j_nm = res[(cls.__name__, "nelder-mead")]
        t_lm, j_lm = res[(cls.__name__, "lm")]
        rows.append(
            [
                f"  {cls.__name__}: default vs Nelder-Mead",
                f"{t_nm / t_lm:.0f}x faster",
                f"J {j_lm:.3f} % vs {j_nm:.3f} % ({'equal or better' if j_lm <= j_nm else 'WORSE'}); "
                f"{BASELINE_MS / (1e3 * t_lm):.0f}x faster than the issue's ~{BASELINE_MS:.0f} ms",
                "",
            ]
        )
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
    rows.append(
        [
            "in-stance ℓ_c2 update (stance_lc2, compiled)",
            f"{1e3 * np.median(tt):.3f} ms",
            f"11-point scan + 24 golden; {BASELINE_MS / (1e3 * np.median(tt)):.0f}x under the ~32 ms baseline",
            "<= 0.2 ms",
        ]
    )
    # one approximate jump in the compiled path
    m, only, P = pm._m, pm._only, pm._P
    t0 = time.perf_counter()
    for _ in range(20000):
        planning_.jump(0.0, 1.5, 1.5, 100 * DEG, 0.01, 0.0, 0.0, P, m, only, rec)
    tj = (time.perf_counter() - t0) / 20000
    rows.append(["one approximate jump, compiled (incl. dispatch)", f"{1e6 * tj:.2f} µs", "", ""])
    # 3. foothold planner per horizon, against the earlier planner (full-rollout rows, no active set, ftol 1e-6, no
    # repair of a failing shifted plan) on the same footholds in the same run
    for N in (int(v) for v in a.horizons.split(",")):
        start = (0.0, 1.4, 1.0)
        stats = {}
        fast = FootholdPlanner(pm, horizon=N)
        fast.active_set = True  # the option: the active set in the refinements from the shifted plan
        planners = (
            ("now", FootholdPlanner(pm, horizon=N)),
            ("earlier", EarlierPlanner(pm, horizon=N)),
            ("active", fast),
        )
        for name, pl in planners:
            errs, tms = [], []
            for seg in range(a.segments):
                F = footholds(start, a.jumps + N + 3, np.random.default_rng(1000 * N + seg))
                lg = run_footholds(plant, pl, start, F, 1.4, a.jumps)
                errs += list(lg.error)
                tms += list(lg.plan_time)
            stats[name] = (np.array(errs), np.array(tms))
        (e1, t1), (e0, t0_), (e2, t2) = stats["now"], stats["earlier"], stats["active"]
        # a full residual + Jacobian evaluation (1 + 3N candidates) in one call
        pl = FootholdPlanner(pm, horizon=N)
        U = np.tile([100 * DEG, 0.0, 0.0], (1 + 3 * N, N))
        U[1 + np.arange(3 * N), np.arange(3 * N)] += 1e-6
        F = footholds(start, N + 3, np.random.default_rng(1))
        prob = pm.sequence_problem(start, N, flat(), F, -1, False, 1.4, 0.8, 1.0)
        tc = []
        for _ in range(200):
            t0 = time.perf_counter()
            prob.residuals(U)
            tc.append(time.perf_counter() - t0)
        rows.append(
            [
                f"FootholdPlanner N = {N} per jump",
                f"{1e3 * np.median(t1):.2f} ms",
                f"mean {1e3 * np.mean(t1):.2f} ms; earlier planner median {1e3 * np.median(t0_):.2f} ms, mean "
                f"{1e3 * np.mean(t0_):.2f} ms: {np.median(t0_) / np.median(t1):.1f}x (median), "
                f"{np.mean(t0_) / np.mean(t1):.1f}x (mean) faster; mean error {100 * np.mean(e1):.3f} cm (earlier "
                f"{100 * np.mean(e0):.3f}) over {len(e1)} / {len(e0)} jumps; "
                f"cost+Jacobian call {1e6 * np.median(tc):.0f} µs",
                "<= 5 ms at N = 6" if N == 6 else "",
            ]
        )
        rows.append(
            [
                f"  with active_set = True, N = {N}",
                f"{1e3 * np.median(t2):.2f} ms",
                f"mean {1e3 * np.mean(t2):.2f} ms: {np.mean(t0_) / np.mean(t2):.1f}x the earlier planner (mean); "
                f"mean error {100 * np.mean(e2):.3f} cm over {len(e2)} jumps (off by default: not validated at "
                "10,000 jumps)",
                "",
            ]
        )
    # 4. the numeric (exact-map) planner at N = 2: compiled rollouts vs step_batch per jump, same footholds
    pe = AslipExactMap(saturation=True, track_work=False)
    stats = {}
    for name in ("compiled", "step_batch"):
        pl = FootholdPlanner(pe, horizon=2)
        pl._compiled = name == "compiled"
        F = footholds((0.0, 1.4, 1.0), a.exact_jumps + 5, np.random.default_rng(7))
        lg = run_footholds(plant, pl, (0.0, 1.4, 1.0), F, 1.4, a.exact_jumps)
        stats[name] = (lg.error, lg.plan_time)
    (e1, t1), (e0, t0_) = stats["compiled"], stats["step_batch"]
    rows.append(
        [
            "FootholdPlanner on the exact map, N = 2, per jump",
            f"{1e3 * np.median(t1):.2f} ms",
            f"mean {1e3 * np.mean(t1):.2f} ms; step_batch rollouts median {1e3 * np.median(t0_):.2f} ms, mean "
            f"{1e3 * np.mean(t0_):.2f} ms: {np.mean(t0_) / np.mean(t1):.1f}x faster (mean); mean error "
            f"{100 * np.mean(e1):.2f} / {100 * np.mean(e0):.2f} cm over {len(e1)} jumps",
            "1,000 jumps in the study",
        ]
    )
    print(table(rows, ["what", "median", "notes", "target"]))


if __name__ == "__main__":
    main()
