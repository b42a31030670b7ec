"""The hybrid driver against a minimal hand-written kernel, in one run.

    python benchmarks/bench_driver.py [--n 20000] [--gamma 20]

Rows: the library's passive active-SLIP exact map (``actuation="none"``: the driver with
four terminal guards, the bottom switch, event rates) and ``minimal_slip.py`` (one guard,
nothing else) on the same inputs at the same rtol, both batched on all cores; the ratio
is the price of the general machinery.  Issue target: within 2x.
"""

from __future__ import annotations

import argparse

import numpy as np
from _common import best_time, machine, table
from minimal_slip import jumps

from slipkit.aslip import AslipExactMap, AslipParams


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=20_000)
    ap.add_argument("--gamma", type=float, default=20.0)
    a = ap.parse_args()
    p = AslipParams.from_gamma(a.gamma)
    rows = []
    for rtol in (1e-8, 1e-10, 1e-12):
        m = AslipExactMap(p, actuation="none", rtol=rtol, atol=1e-12)
        S, U = m.sample_inputs(a.n, np.random.default_rng(1))
        b = m.step_batch(S, U)
        ok = b.ok
        S, U = np.ascontiguousarray(S[ok]), np.ascontiguousarray(U[ok])  # both on jumps that succeed
        t_lib = best_time(lambda: m.step_batch(S, U)) / len(S)
        t_min = best_time(lambda: jumps(S, U, p.M, p.ell0, p.k, p.g, rtol, 1e-12)) / len(S)
        diff = np.max(np.abs(m.step_batch(S, U).values("apex") - jumps(S, U, p.M, p.ell0, p.k, p.g, rtol, 1e-12)))
        rows.append(
            [
                f"{rtol:g}",
                len(S),
                f"{t_lib * 1e6:.2f} µs",
                f"{t_min * 1e6:.2f} µs",
                f"{t_lib / t_min:.2f}",
                f"{diff:.1e}",
            ]
        )
    print(f"Passive SLIP jump: library driver vs minimal hand-written kernel, γ = {a.gamma:g} — {machine()}")
    print(table(rows, ["rtol", "jumps", "AslipExactMap(none)", "minimal kernel", "ratio", "max |Δ apex|"]))


if __name__ == "__main__":
    main()
