"""Active-SLIP benchmark: exact and approximate maps vs solve_ivp, measured in one run.

    python benchmarks/bench_aslip.py [--n 10000] [--n-ivp 100]

Work-precision: every method's max relative apex error is measured on the same
successful stances against a solve_ivp reference at rtol 1e-13.  "x solve_ivp at
equal accuracy" is given two ways: against the loosest compiled tolerance whose
error is no larger than solve_ivp's at rtol 1e-10 (conservative: it is usually
more accurate), and against the compiled time interpolated (log-log, on the
work-precision curve) at exactly solve_ivp's error.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _common import best_time, machine, table
from reference.aslip_reference import reference_jump

from slipkit.aslip import AslipApproxMap, AslipExactMap, AslipParams, YuLiCaiMap


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--n-ivp", type=int, default=100)
    ap.add_argument("--gamma", type=float, default=20.0)
    a = ap.parse_args()
    p = AslipParams.from_gamma(a.gamma)
    rng = np.random.default_rng(0)
    m0 = AslipExactMap(p)
    S, U = m0.sample_inputs(a.n, rng)
    ok = np.flatnonzero(m0.step_batch(S, U).ok)[: a.n_ivp]
    kw = dict(M=p.M, ell0=p.ell0, k=p.k, v_c=p.v_c, g=p.g)
    ref = np.array([reference_jump(S[i], U[i], rtol=1e-13, atol=1e-13, **kw)["apex"] for i in ok])
    scale = np.maximum(np.abs(ref), 1.0)
    t0 = time.perf_counter()
    ivp = np.array([reference_jump(S[i], U[i], rtol=1e-10, atol=1e-12, **kw)["apex"] for i in ok])
    t_ivp = (time.perf_counter() - t0) / len(ok)
    e_ivp = float(np.max(np.abs(ivp - ref) / scale))
    rows = [
        [
            "solve_ivp DOP853 rtol 1e-10 (Python)",
            len(ok),
            f"{t_ivp * 1e6:,.0f} µs",
            f"{1 / t_ivp:,.0f}",
            "1",
            f"{e_ivp:.1e}",
        ]
    ]
    equal = None
    curve = []
    for rtol in (1e-8, 1e-9, 3e-10, 2e-10, 1e-10, 1e-11):
        m = AslipExactMap(p, rtol=rtol, atol=1e-12)
        t = best_time(lambda: m.step_batch(S, U)) / a.n
        e = float(np.max(np.abs(m.step_batch(S[ok], U[ok]).apex.data - ref) / scale))
        rows.append(
            [
                f"AslipExactMap rtol {rtol:g} (batch, 2 cores)",
                a.n,
                f"{t * 1e6:.2f} µs",
                f"{1 / t:,.0f}",
                f"{t_ivp / t:,.0f}",
                f"{e:.1e}",
            ]
        )
        curve.append((e, t))
        if e <= e_ivp and equal is None:
            equal = (rtol, t)
    for label, m in (
        ("AslipExactMap rtol 1e-10, track_work=False", AslipExactMap(p, track_work=False)),
        ("AslipExactMap, full state (eq. 3 integrated)", AslipExactMap(p, fast=False)),
        ("AslipExactMap, saturated actuator", AslipExactMap(p, saturation=True)),
        ("AslipApproxMap paper (batch)", AslipApproxMap(p)),
        ("AslipApproxMap improved (batch)", AslipApproxMap(p, method="improved")),
        ("YuLiCaiMap (batch)", YuLiCaiMap(p)),
    ):
        t = best_time(lambda: m.step_batch(S, U)) / a.n
        if m.is_exact and m.saturation is False:
            e = float(np.max(np.abs(m.step_batch(S[ok], U[ok]).apex.data - ref) / scale))
            err = f"{e:.1e}"
        else:
            err = "(model differs)" if m.is_exact else "(approximation)"
        rows.append([label, a.n, f"{t * 1e6:.2f} µs", f"{1 / t:,.0f}", f"{t_ivp / t:,.0f}", err])
    ts = best_time(lambda: [m0.step(S[i], U[i]) for i in range(500)], repeats=3) / 500
    rows.append(
        [
            "AslipExactMap.step (scalar Python call)",
            500,
            f"{ts * 1e6:.1f} µs",
            f"{1 / ts:,.0f}",
            f"{t_ivp / ts:,.0f}",
            "",
        ]
    )
    print(f"Active SLIP maps, γ = {a.gamma:g} — {machine()}")
    print(table(rows, ["method", "stances", "per stance", "stances/s", "x solve_ivp", "max rel. apex error"]))
    if equal is not None:
        print(
            f"\nat equal accuracy (compiled rtol {equal[0]:g}, error <= solve_ivp's {e_ivp:.1e}): "
            f"{t_ivp / equal[1]:,.0f}x faster than solve_ivp per stance"
        )
    es, ts = np.log([c[0] for c in curve]), np.log([c[1] for c in curve])
    order = np.argsort(es)
    t_at = float(np.exp(np.interp(np.log(e_ivp), es[order], ts[order])))
    print(
        f"at solve_ivp's error {e_ivp:.1e} exactly (interpolated on the work-precision curve): "
        f"{t_at * 1e6:.2f} µs per stance, {t_ivp / t_at:,.0f}x faster than solve_ivp"
    )


if __name__ == "__main__":
    main()
