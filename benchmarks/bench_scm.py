"""SLIP-SCM benchmark: exact and approximate maps vs solve_ivp, measured in one run.

    python benchmarks/bench_scm.py [--n 10000] [--n-ivp 200]

Prints map | strides | time | per stride | strides/s | x solve_ivp | max apex error,
with the error of every method measured against a solve_ivp reference at
rtol 1e-13, and the time of the scm-accuracy study (compile time apart).
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from _common import best_time, machine, table
from reference.scm_reference import reference_stride

from slipkit.scm import ScmApproxMap, ScmExactMap, ScmParams


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument(
        "--n-ivp", type=int, default=200, help="strides timed with solve_ivp (per-stride time is extrapolated)"
    )
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    y = rng.uniform(0.4, 0.8, a.n)
    th = rng.uniform(math.radians(15), math.radians(45), a.n)
    rows = []
    idx = np.arange(a.n_ivp)
    # accuracy reference on the first n_ivp strides
    ref = np.array([reference_stride(y[i], th[i], rtol=1e-13, atol=1e-15)["apex"] for i in idx])
    t0 = time.perf_counter()
    ivp = np.array([reference_stride(y[i], th[i], rtol=1e-10, atol=1e-12)["apex"] for i in idx])
    t_ivp = (time.perf_counter() - t0) / a.n_ivp
    err_ivp = np.max(np.abs(ivp - ref))
    rows.append(
        [
            "solve_ivp DOP853 rtol 1e-10 (Python loop)",
            a.n_ivp,
            f"{t_ivp * a.n_ivp:.3f} s",
            f"{t_ivp * 1e6:.1f} µs",
            f"{1 / t_ivp:,.0f}",
            "1",
            f"{err_ivp:.1e}",
        ]
    )
    p = ScmParams()
    for label, mp in (
        ("ScmExactMap (closed form, l1 = l2)", ScmExactMap(p)),
        ("ScmExactMap (compiled DOP853 phase 1)", ScmExactMap(p, numeric=True)),
        ("ScmApproxMap (converged lift-off)", ScmApproxMap(p)),
        ("ScmApproxMap (one Newton step)", ScmApproxMap(p, newton_steps=1)),
    ):
        t = best_time(lambda: mp.step_batch(y, th))
        b = mp.step_batch(y, th)
        err = np.max(np.abs(b.apex[idx] - ref)) if mp.is_exact else float("nan")
        per = t / a.n
        rows.append(
            [
                label + " batch",
                a.n,
                f"{t * 1e3:.2f} ms",
                f"{per * 1e6:.3f} µs",
                f"{1 / per:,.0f}",
                f"{t_ivp / per:,.0f}",
                f"{err:.1e}" if mp.is_exact else "(approximation)",
            ]
        )
    t1 = best_time(lambda: [ScmExactMap(p).step(y[i], th[i]) for i in range(1000)], repeats=3) / 1000
    rows.append(
        [
            "ScmExactMap.step (scalar, Python call)",
            1000,
            f"{t1 * 1e3:.2f} ms",
            f"{t1 * 1e6:.2f} µs",
            f"{1 / t1:,.0f}",
            f"{t_ivp / t1:,.0f}",
            "",
        ]
    )
    print("SLIP-SCM maps —", machine())
    print(
        table(
            rows,
            [
                "method",
                "strides",
                "time",
                "per stride",
                "strides/s",
                "x solve_ivp",
                "max |Δapex| vs rtol-1e-13 ref [m]",
            ],
        )
    )
    # scm-accuracy study: compile (fresh cache) and warm run, in subprocesses
    code = (
        "import time; t=time.perf_counter(); from slipkit.scm.studies import scm_accuracy; import slipkit.scm as s;"
        "s.ScmExactMap().step_batch([0.6],[0.4]); s.ScmApproxMap().step_batch([0.6],[0.4]);"
        "s.ScmApproxMap(newton_steps=1).step_batch([0.6],[0.4]); t1=time.perf_counter();"
        "scm_accuracy(); t2=time.perf_counter(); print(t1-t, t2-t1)"
    )
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True).stdout.split()
        warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True).stdout.split()
    print(
        f"\nscm-accuracy study (4 settings, 80,000 strides): {float(warm[1]):.3f} s after compilation; "
        f"import + compile from an empty cache {float(cold[0]):.1f} s, import + load from the on-disk cache "
        f"{float(warm[0]):.2f} s"
    )


if __name__ == "__main__":
    main()
