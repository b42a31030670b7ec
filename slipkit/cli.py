"""Command line: ``slipkit study list | study run ID --out DIR [--quick] | reproduce --out DIR [--quick]``.

Usage errors (an unknown study id, ``--only`` without ids, an ``--out`` that is
not a writable folder) print one line on stderr and return 2 before any study runs.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Sequence

from ._version import __version__

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="slipkit", description="SLIP-family hopping models: maps, controllers, paper studies")
    ap.add_argument("--version", action="version", version=f"slipkit {__version__}")
    sub = ap.add_subparsers(dest="cmd", required=True)
    st = sub.add_parser("study", help="list or run one study")
    ssub = st.add_subparsers(dest="study_cmd", required=True)
    ssub.add_parser("list", help="list the registered studies")
    run = ssub.add_parser("run", help="run one study")
    run.add_argument("study_id")
    run.add_argument("--out", default="results", help="output folder (default: results)")
    run.add_argument("--quick", action="store_true", help="smaller sample sizes")
    run.add_argument("--paper-size", action="store_true",
                     help="the paper's sample sizes where full mode is smaller (e.g. 10,000 foothold jumps per map and N)")
    rep = sub.add_parser("reproduce", help="run every study and write report.md")
    rep.add_argument("--out", default="results", help="output folder (default: results)")
    rep.add_argument("--quick", action="store_true", help="smaller sample sizes (under 2 minutes)")
    rep.add_argument("--only", nargs="*", default=None, help="run only these study ids")
    rep.add_argument("--paper-size", action="store_true",
                     help="the paper's sample sizes where full mode is smaller (much longer than 15 minutes)")
    return ap


def _out_error(out: str) -> str | None:
    """Why ``out`` cannot take the results (None if it can): created if missing, then a probe file is written."""
    folder = Path(out)
    try:
        if folder.exists() and not folder.is_dir():
            return f"--out {out!r} is a file, not a folder"
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".slipkit-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        return f"--out {out!r} is not a writable folder: {e.strerror or e}"
    return None


def _fail(msg: str) -> int:
    print(f"slipkit: {msg}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``slipkit`` console script; returns the exit code."""
    args = _parser().parse_args(argv)
    from .studies import get_study, reproduce, run_study, studies
    if args.cmd == "study" and args.study_cmd == "list":
        for s in studies().values():
            print(f"{s.study_id:<22} {s.title}  [{s.source}]")
        return 0
    if args.cmd == "study" and args.study_cmd == "run":
        try:
            get_study(args.study_id)
        except KeyError as e:
            return _fail(e.args[0])
        err = _out_error(args.out)
        if err:
            return _fail(err)
        if args.quick and args.paper_size:
            return _fail("--quick and --paper-size exclude each other")
        res, folder = run_study(args.study_id, args.out, args.quick, args.paper_size)
        print(f"{args.study_id}: {res.elapsed_s:.2f} s -> {folder}")
        w = max([len(c.quantity) for c in res.comparisons] + [8])
        for c in res.comparisons:
            print(f"  {c.quantity:<{w}}  paper: {c.paper:<26} ours: {c.ours}  {c.note}")
        return 0
    if args.cmd == "reproduce":
        if args.only is not None:
            known = studies()
            if not args.only:
                return _fail(f"reproduce --only needs at least one study id; known: {', '.join(known)}")
            bad = [s for s in args.only if s not in known]
            if bad:
                return _fail(f"unknown study id(s) {', '.join(bad)}; known: {', '.join(known)}")
        err = _out_error(args.out)
        if err:
            return _fail(err)
        if args.quick and args.paper_size:
            return _fail("--quick and --paper-size exclude each other")
        report = reproduce(args.out, quick=args.quick, only=args.only, paper_size=args.paper_size)
        print(f"report: {report}")
        return 0
    return 2  # pragma: no cover


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
