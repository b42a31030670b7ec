"""The updates at touchdown and planning against an error band, per jump (Piovan & Byl 2016 Sec. VI-A, beyond).

    python benchmarks/bench_touchdown.py            # 200 random touchdowns
    python benchmarks/bench_touchdown.py --rows 50

Random touchdowns over Table I's box (apex y U(1.2, 2.3) m, ẋ U(0.8, 2.5) m/s, a flight plan's
control θ_TD U(95°, 115°), |ℓ_c| <= 0.05 m, landing U(-0.6, 0.3) m from the expected ground) on the
improved approximate map.  Per call: the paper's in-stance ℓ_c2 update (``stance_lc2``) and the
touchdown re-plan of ℓ_c1 and ℓ_c2 (``touchdown_replan``), each compiled and through the generic
``step_batch`` path (the same scan without the compiled solve: the reference a user without the
compiled planning path gets); then one flight plan (``ApexController.control_for``) without a band,
with ±ℓ0/2 and the ℓ_c2 recourse, and with ±ℓ0/2 and the touchdown recourse.  Prints median and
95th-percentile times per call and the ratio of each generic path to its compiled one.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, table  # noqa: E402


class _Generic:
    """The planning map without its compiled planning path (the generic ``step_batch`` path)."""

    def __init__(self, m):
        self._m = m

    def __getattr__(self, k):
        if k in ("apex_problem", "apex_residuals", "sequence_problem", "touchdown_problem", "stance_lc2"):
            raise AttributeError(k)
        return getattr(self._m, k)


def _times(fn, cases) -> np.ndarray:
    fn(*cases[0])  # compile / warm up
    out = []
    for c in cases:
        t0 = time.perf_counter()
        fn(*c)
        out.append(time.perf_counter() - t0)
    return np.array(out)


def main(argv: list[str] | None = None) -> int:
    from slipkit.aslip import AslipApproxMap
    from slipkit.control import ApexController
    from slipkit.control.apex import stance_lc2, touchdown_replan
    from slipkit.terrain import Band

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rows", type=int, default=200, help="random touchdowns (default 200)")
    ap.add_argument("--seed", type=int, default=20261222)
    a = ap.parse_args(argv)
    print(machine())
    pm = AslipApproxMap(method="improved")
    gen = _Generic(pm)
    rng = np.random.default_rng(a.seed)
    cases = []
    for _ in range(a.rows):
        s = (0.0, rng.uniform(1.2, 2.3), rng.uniform(0.8, 2.5))
        u = (math.radians(rng.uniform(95, 115)), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05))
        cases.append((s, u, rng.uniform(-0.6, 0.3), (s[1], s[2])))
    rows = []
    pairs = {}
    for name, fn in (
        ("stance_lc2 (paper's ℓ_c2 update)", stance_lc2),
        ("touchdown_replan (ℓ_c1 and ℓ_c2)", touchdown_replan),
    ):
        tc = _times(lambda s, u, h, t, f=fn: f(pm, s, u, h, t), cases)
        tg = _times(lambda s, u, h, t, f=fn: f(gen, s, u, h, t), cases)
        pairs[name] = (tc, tg)
        rows.append(
            [
                name,
                f"{1e3 * np.median(tc):.3f}",
                f"{1e3 * np.percentile(tc, 95):.3f}",
                f"{1e3 * np.median(tg):.3f}",
                f"{np.median(tg) / np.median(tc):.1f}x",
            ]
        )
    print(table(rows, ["update at touchdown", "compiled median [ms]", "p95 [ms]", "generic median [ms]", "ratio"]))
    rows = []
    ctl = ApexController(pm)
    band = Band(0.5, 0.5)
    for name, kw in (
        ("no band (the paper's planner)", {}),
        ("band ±0.5 m, ℓ_c2 recourse", dict(band=band, recourse=(2,))),
        ("band ±0.5 m, touchdown recourse + margin", dict(band=band, recourse=(1, 2), safe=True)),
    ):
        t = _times(lambda s, u, h, tg, kw=kw: ctl.control_for(s, tg, **kw), cases[: max(1, a.rows // 4)])
        rows.append([name, f"{1e3 * np.median(t):.2f}", f"{1e3 * np.percentile(t, 95):.2f}"])
    print(table(rows, ["flight plan (control_for)", "median [ms]", "p95 [ms]"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
