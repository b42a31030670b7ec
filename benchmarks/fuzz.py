"""Long fuzz run over every map and option (the reliability review: "a fuzzer that stays").

    python benchmarks/fuzz.py                 # 10^6 rows per map and option (see below for the time)
    python benchmarks/fuzz.py --rows 100000   # about a tenth of that
    python benchmarks/fuzz.py --quick         # 20,000 rows per map, a smoke run
    python benchmarks/fuzz.py --only aslip-exact[saturation] scm-exact
    python benchmarks/fuzz.py --only hopper-exact hopper-approx --exact-hopper-rows 100000

Measured on 2 shared cores: the 22 configurations other than the sensor-noise and exact-hopper ones
took 19 min at 10^6 rows (benchmarks/RESULTS-fuzz.md); each sensor-noise one takes ~25 min more (~30 s
per 20,000 rows).  The planar hopper's exact maps simulate ~1 ms per jump, so they run ``--exact-hopper-rows``
(default 20,000) rows each unless ``--rows`` is smaller; the hopper's approximate maps run ``--rows``.

Each batch draws its parameters (two thirds far outside the paper's boxes, one third the
defaults) and its rows (wide ranges mixed with edge values) from ``--seed`` and the batch
index, then runs the checks of ``tests/test_fuzz.py`` (one engine for the CI tests and
this script):

* every row: refused (a batch of declared-valid rows refused with ParameterError, none of its
  rows checked), exception (the rows of a batch that raised), bad status code, OK row with a
  non-finite / masked-but-required field, OK row that is physically impossible, OK row
  breaking an exact identity (ballistic flight, touchdown closed form, the exact maps'
  energy budget), non-finite value in an unmasked field;
* ``--scalar`` rows per batch re-run with ``step`` (batch == scalar);
* up to ``--scans`` batches per map with failures re-run row by row: the rows that raise
  alone are counted as exceptions, a batch that returned normally despite them as a
  silent exception, and the checks re-run on the other rows (so the other columns count
  failures of clean batches, not the debris of a kernel exception);
* ``--recheck`` batches per map (spread evenly, the first included) run again
  (determinism) and with one numba thread (1 thread == 2 threads).

Prints a table of counts per map and option (the goal is 0 in every failure column),
then the first example of each failure kind.  Exit code 1 if any failure was found.
"""

from __future__ import annotations

import argparse
import sys
import time
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
from _common import machine, table  # noqa: E402  (also puts tests/ on sys.path)
from test_fuzz import CONFIGS, FAILURE_KINDS, FuzzReport, fuzz_batch, make_map, params_for, rows_for  # noqa: E402

from slipkit import StepStatus  # noqa: E402

#: statuses that are numerical failures (codes >= 100 but OUTSIDE_VALIDITY, an approximation's own refusal):
#: counted and printed per map (valid results, but each is a jump the map could not compute)
NUMERICAL = tuple(s.name for s in StepStatus if int(s) >= 100 and s is not StepStatus.OUTSIDE_VALIDITY)

HEADER = [
    "map",
    "rows",
    "OK",
    "refused",
    "exception",
    "silent exc.",
    "bad status",
    "OK-nonfinite",
    "OK-impossible",
    "OK-inconsistent",
    "NaN-unmasked",
    "batch≠scalar",
    "nondeterministic",
    "thread mismatch",
    "s",
]


def fuzz_config(
    name: str, rows: int, seed: int, batch: int, scalar: int, recheck: int, scans: int
) -> tuple[FuzzReport, dict]:
    model, _ = CONFIGS[name]
    total = FuzzReport()
    meta = dict(scalar_checked=0, rechecked=0, batches=0, scans=0, dry=0)
    tag = zlib.crc32(name.encode())  # a stable per-map stream (str hash() is salted per process)
    k = 0
    done = 0
    while done < rows:
        n = min(batch, rows - done)
        rng = np.random.default_rng([seed, tag, k])
        defaults = k % 3 == 0
        k += 1
        p = None if defaults else params_for(model, rng)
        if not defaults and p is None:
            continue  # the drawn parameters were rejected (ParameterError): draw again
        try:
            m = make_map(name, p)
        except (ValueError, TypeError):
            continue
        S, U = rows_for(model, m.params, n, rng)
        every = max(1, -(-rows // batch) // recheck) if recheck else 0
        again = recheck > 0 and meta["batches"] % every == 0 and meta["rechecked"] < recheck
        # scan budget; 4 scans in a row that find no raising row (failures of another kind, e.g. the
        # sensor-noise map's by-design batch != scalar) stop the scans of failing batches for this map
        # (a failure of a kind that kernel-exception debris leaves, SERIOUS_KINDS, is always scanned)
        rep = fuzz_batch(
            m,
            S,
            U,
            rng=rng,
            scalar_rows=scalar,
            determinism=again,
            threads=again,
            scan=True if meta["scans"] < scans and meta["dry"] < 4 else "serious",
        )
        meta["scans"] += int(rep.scanned)
        if rep.scanned:
            meta["dry"] = 0 if rep.culprits else meta["dry"] + 1
        total.merge(rep)
        meta["batches"] += 1
        meta["scalar_checked"] += min(scalar, n)
        meta["rechecked"] += int(again)
        done += n
    return total, meta


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", type=int, default=10**6, help="rows per map and option (default 10^6)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the parameter and row draws")
    ap.add_argument("--quick", action="store_true", help="20,000 rows per map and option")
    ap.add_argument("--batch", type=int, default=4096, help="rows per batch")
    ap.add_argument("--scalar", type=int, default=8, help="rows per batch re-run one by one")
    ap.add_argument(
        "--recheck", type=int, default=16, help="batches per map run again and with 1 thread, spread evenly (0: none)"
    )
    ap.add_argument(
        "--scans",
        type=int,
        default=24,
        help="batches per map with failures whose rows are re-run one by one to find the rows that "
        "raise inside a normal-looking batch (silent exceptions); a batch that raises is always "
        "scanned",
    )
    ap.add_argument("--only", nargs="*", default=None, help="map/option names (default: all)")
    ap.add_argument(
        "--exact-hopper-rows",
        type=int,
        default=20_000,
        help="rows per exact hopper map and option (~1 ms per jump; default 20,000)",
    )
    args = ap.parse_args(argv)
    if args.rows < 1 or args.batch < 1 or args.scalar < 0 or args.recheck < 0:
        ap.error("--rows and --batch must be >= 1, --scalar and --recheck >= 0")
    rows = 20_000 if args.quick else args.rows
    names = sorted(CONFIGS) if not args.only else args.only
    unknown = [n for n in names if n not in CONFIGS]
    if unknown:
        ap.error(f"unknown map/option {unknown}; known: {sorted(CONFIGS)}")
    print(
        f"# slipkit fuzz: {rows} rows per map and option, seed {args.seed}, batches of {args.batch}, "
        f"{args.scalar} scalar re-runs per batch, determinism/thread re-check of {args.recheck} batches per map"
    )
    print(f"# {machine()}")
    out, details = [], []
    t_all = time.perf_counter()
    for name in names:
        t0 = time.perf_counter()
        n_rows = min(rows, args.exact_hopper_rows) if name.startswith("hopper-exact") else rows
        rep, meta = fuzz_config(name, n_rows, args.seed, args.batch, args.scalar, args.recheck, args.scans)
        dt = time.perf_counter() - t0
        c = rep.counts
        out.append(
            [name, rep.rows, rep.ok]
            + [c[k] for k in FAILURE_KINDS[:8]]
            + [
                f"{c['batch_scalar']}/{meta['scalar_checked']}",
                f"{c['nondeterministic']}/{meta['rechecked']}",
                f"{c['threads']}/{meta['rechecked']}",
                f"{dt:.0f}",
            ]
        )
        numerical = {k: v for k, v in sorted(rep.statuses.items()) if k in NUMERICAL}
        print(
            f"  {name}: {rep.rows} rows in {dt:.1f} s, "
            + (", ".join(f"{k} {c[k]}" for k in FAILURE_KINDS if c[k]) or "clean")
            + (f"; numerical statuses {numerical}" if numerical else ""),
            flush=True,
        )
        for kind in FAILURE_KINDS:
            for e in rep.examples.get(kind, [])[:1]:
                details.append(f"- {name} / {kind}: {e}")
    print()
    print(table(out, HEADER))
    print(
        f"\nbatch≠scalar: failures / rows re-run; nondeterministic, thread mismatch: failures / batches re-run; "
        f"total {time.perf_counter() - t_all:.0f} s"
    )
    if details:
        print("\nfirst example of each failure kind:")
        print("\n".join(details))
    return 1 if details else 0


if __name__ == "__main__":
    sys.exit(main())
