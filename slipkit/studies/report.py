"""``slipkit reproduce``: run every study and write ``report.md``."""
from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TextIO

from .._version import __version__
from ..errors import ParameterError
from .base import run_study, studies

__all__ = ["reproduce"]


def _bar(i: int, n: int, label: str, stream: TextIO, t0: float) -> None:
    width = 30
    filled = int(width * i / max(n, 1))
    stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {i}/{n} {time.perf_counter() - t0:6.1f}s {label[:40]:<40}")
    stream.flush()


def reproduce(out: Path | str, quick: bool = False, only: list[str] | None = None,
              stream: TextIO | None = None, paper_size: bool = False) -> Path:
    """Run every registered study (or ``only`` those) and write ``out/report.md``.

    Parameters
    ----------
    out : path
        Output folder.
    quick : bool
        Smaller sample sizes.
    only : list of str, optional
        Study ids to run (at least one; an unknown id raises ``ParameterError``).
    stream : file, optional
        Where the progress bar goes (default stderr).
    paper_size : bool
        The paper's sample sizes in the studies that shrink them to fit the time budget
        (:func:`~slipkit.studies.base.run_study`); much longer.
    """
    stream = sys.stderr if stream is None else stream
    known = studies()
    if only is not None:
        if not only:
            raise ParameterError("only = []: give at least one study id (or None for all)")
        bad = [s for s in only if s not in known]
        if bad:
            raise ParameterError(f"only: unknown study id(s) {', '.join(bad)}; known: {', '.join(known)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    todo = [s for s in known.values() if only is None or s.study_id in only]
    lines = [f"# slipkit {__version__} — paper reproduction report", "",
             f"Settings: {'quick (reduced sample sizes)' if quick else 'full, paper sample sizes' if paper_size else 'full (paper sample sizes where they fit the time budget; --paper-size for all)'}.", "",
             "Each section: the figure, the paper's numbers next to ours, and the decisions that matter.",
             "Data (CSV/JSON with parameters, seed and version) sits next to each figure.", ""]
    t0 = time.perf_counter()
    for i, st in enumerate(todo):
        _bar(i, len(todo), st.study_id, stream, t0)
        res, folder = run_study(st.study_id, out, quick, paper_size)
        rel = folder.relative_to(out)
        lines += [f"## {st.study_id} — {st.title}", "", f"Reproduces: {st.source}. Run time {res.elapsed_s:.2f} s.", "",
                  f"![{st.study_id}]({rel.as_posix()}/figure.png)", ""]
        if res.comparisons:
            lines += ["| quantity | paper | ours | note |", "|---|---|---|---|"]
            lines += [f"| {c.quantity} | {c.paper} | {c.ours} | {c.note} |" for c in res.comparisons]
            lines.append("")
        if res.decisions:
            lines += ["Decisions:", ""] + [f"- {d}" for d in res.decisions] + [""]
    _bar(len(todo), len(todo), "done", stream, t0)
    stream.write("\n")
    report = out / "report.md"
    report.write_text("\n".join(lines))
    return report
