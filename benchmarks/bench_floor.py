"""The exact active-SLIP maps against the integrator's floor, one thread, in one run.

    python benchmarks/bench_floor.py [--n 4000] [--n-ref 150] [--gamma 20]

The floor is ``minimal_slip.py``: a hand-written passive-SLIP stance on the same compiled
DOP853 (one guard, no max step, no failure checks, no outputs but the apex).  Rows: the
passive map (``actuation="none"``) and the PFL map (the default; with and without work
tracking) on the same apex/touchdown-angle rows (rows where every method and the reference
complete), all on one thread (``numba.set_num_threads(1)``), at rtol 1e-6 ... 1e-12 (atol
1e-12).  Accuracy: the max |Δ apex| against an independent ``solve_ivp`` reference at rtol 1e-13
on the first ``--n-ref`` rows, so a ratio can be read at the same rtol and at the same accuracy
(the minimal kernel's time interpolated, log-log, at the library's error).  The PFL map integrates
a different vector field (the same SLIP with the PFL actuator); its floor is the passive stance of
the same rows, the cheapest stance a DOP853 kernel can integrate there.  Last: the PFL map against
``solve_ivp`` (the reference's own code at rtol 1e-10) at equal accuracy.  Targets: passive and PFL
<= 1.3x the minimal kernel, PFL >= 400x ``solve_ivp`` at equal accuracy.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from _common import best_time, machine, table
from minimal_slip import jumps
from reference.aslip_reference import reference_jump

from slipkit.aslip import AslipExactMap, AslipParams

RTOLS = (1e-6, 1e-8, 1e-10, 1e-12)


def _at(err: float, curve: list[tuple[float, float]]) -> float:
    """Time on a work-precision curve [(error, time)] at ``err`` (log-log interpolation, clamped)."""
    es = np.log([max(c[0], 1e-300) for c in curve])
    ts = np.log([c[1] for c in curve])
    o = np.argsort(es)
    return float(np.exp(np.interp(np.log(max(err, 1e-300)), es[o], ts[o])))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--n-ref", type=int, default=150)
    ap.add_argument("--gamma", type=float, default=20.0)
    a = ap.parse_args()
    numba.set_num_threads(1)
    p = AslipParams.from_gamma(a.gamma)
    kw = dict(M=p.M, ell0=p.ell0, k=p.k, v_c=p.v_c, g=p.g)
    pfl = AslipExactMap(p)
    S, U = pfl.sample_inputs(a.n, np.random.default_rng(1))
    ok = pfl.step_batch(S, U).ok & AslipExactMap(p, actuation="none").step_batch(S, U).ok
    S, U = np.ascontiguousarray(S[ok]), np.ascontiguousarray(U[ok])
    n = len(S)
    refs = {}
    for act in ("none", "pfl"):
        refs[act] = np.array(
            [reference_jump(S[i], U[i], actuation=act, rtol=1e-13, atol=1e-13, **kw)["apex"] for i in range(a.n_ref)]
        )
    t0 = time.perf_counter()
    for i in range(a.n_ref):
        reference_jump(S[i], U[i], actuation="pfl", rtol=1e-10, atol=1e-12, **kw)
    t_ivp = (time.perf_counter() - t0) / a.n_ref
    ivp = np.array(
        [reference_jump(S[i], U[i], actuation="pfl", rtol=1e-10, atol=1e-12, **kw)["apex"] for i in range(a.n_ref)]
    )
    e_ivp = float(np.max(np.abs(ivp - refs["pfl"])))
    r = slice(0, a.n_ref)
    curves: dict[str, list[tuple[float, float]]] = {"minimal": [], "passive": [], "pfl": [], "pfl_nowork": []}
    rows = []
    for rtol in RTOLS:
        maps = {
            "passive": AslipExactMap(p, actuation="none", rtol=rtol, atol=1e-12),
            "pfl": AslipExactMap(p, rtol=rtol, atol=1e-12),
            "pfl_nowork": AslipExactMap(p, rtol=rtol, atol=1e-12, track_work=False),
        }
        t_min = best_time(lambda: jumps(S, U, p.M, p.ell0, p.k, p.g, rtol, 1e-12)) / n
        e_min = float(np.max(np.abs(jumps(S[r], U[r], p.M, p.ell0, p.k, p.g, rtol, 1e-12) - refs["none"])))
        curves["minimal"].append((e_min, t_min))
        res = {}
        for name, m in maps.items():
            t = best_time(lambda m=m: m.step_batch(S, U)) / n
            ref = refs["none" if name == "passive" else "pfl"]
            e = float(np.max(np.abs(m.step_batch(S[r], U[r]).values("apex") - ref)))
            curves[name].append((e, t))
            res[name] = (t, e)
        rows.append(
            [
                f"{rtol:g}",
                f"{t_min * 1e6:.2f} µs ({e_min:.0e})",
                f"{res['passive'][0] * 1e6:.2f} µs ({res['passive'][1]:.0e})",
                f"{res['passive'][0] / t_min:.2f}",
                f"{res['pfl'][0] * 1e6:.2f} µs ({res['pfl'][1]:.0e})",
                f"{res['pfl'][0] / t_min:.2f}",
                f"{res['pfl_nowork'][0] * 1e6:.2f} µs ({res['pfl_nowork'][1]:.0e})",
                f"{res['pfl_nowork'][0] / t_min:.2f}",
            ]
        )
    print(f"Exact active-SLIP maps vs the minimal DOP853 kernel, one thread, γ = {a.gamma:g}, {n} rows — {machine()}")
    print("(µs per jump; in brackets the max |Δ apex| against solve_ivp at rtol 1e-13 on the first", a.n_ref, "rows)")
    print(
        table(
            rows,
            ["rtol", "minimal kernel", "passive map", "passive / min", "PFL map", "PFL / min", "PFL, no work", "/ min"],
        )
    )
    eq = []
    for name in ("passive", "pfl", "pfl_nowork"):
        for e, t in curves[name]:
            eq.append((name, e, t, t / _at(e, curves["minimal"])))
    print("\nat equal accuracy (the minimal kernel's time interpolated at the map's error):")
    print(
        table(
            [[nm, f"{e:.1e}", f"{t * 1e6:.2f} µs", f"{q:.2f}"] for nm, e, t, q in eq],
            ["map", "max |Δ apex|", "per jump", "/ minimal at equal error"],
        )
    )
    t_eq = _at(e_ivp, curves["pfl"])
    print(
        f"\nsolve_ivp (DOP853, rtol 1e-10, Python): {t_ivp * 1e6:,.0f} µs per PFL jump, max |Δ apex| {e_ivp:.1e}; "
        f"the PFL map at that error: {t_eq * 1e6:.2f} µs, {t_ivp / t_eq:,.0f}x faster (one thread)"
    )


if __name__ == "__main__":
    main()
