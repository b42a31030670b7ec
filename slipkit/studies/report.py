"""``slipkit reproduce``: run every study and write ``report.md`` and ``report.html``.

Both files are rendered from one :class:`Report` (the studies' results, their
paper-vs-ours :class:`~slipkit.studies.base.Comparison` records and the
animations), so they hold the same content: a summary table of every
comparison with its verdict at the top, then one section per study (figure,
comparisons, decisions).  ``report.md`` links the figures and animations next
to it; ``report.html`` (:mod:`slipkit.studies.html`) embeds them and opens on
its own.

Progress goes through ``tqdm`` to ``stream`` (stderr by default) and is quiet
when that stream is not a terminal.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from .._version import __version__
from ..errors import ParameterError
from .base import Comparison, Study, StudyResult, Verdict, run_study, studies

__all__ = ["reproduce", "Report", "ReportEntry", "ReportAnimation", "MARKS", "render_markdown"]

#: the mark shown for each verdict (Markdown and HTML)
MARKS = {
    Verdict.REPRODUCED: "✔ reproduced",
    Verdict.DIFFERS: "✘ differs",
    Verdict.FIGURE_ONLY: "▣ figure only",
    Verdict.OURS_ONLY: "○ ours only",
}


@dataclass(frozen=True)
class ReportEntry:
    """One study's section: the registered study, its result and its folder relative to the report."""

    study: Study
    result: StudyResult
    folder: Path

    @property
    def anchor(self) -> str:
        return f"study-{self.study.study_id}"


@dataclass(frozen=True)
class ReportAnimation:
    """One animation: the model it shows, a caption, the file relative to the report, and how long it took."""

    model: str
    caption: str
    path: Path
    seconds: float


@dataclass
class Report:
    """What ``report.md`` and ``report.html`` show (in this order)."""

    title: str
    settings: str
    entries: list[ReportEntry] = field(default_factory=list)
    animations: list[ReportAnimation] = field(default_factory=list)
    elapsed_s: float = 0.0

    def summary(self) -> list[tuple[ReportEntry, Comparison]]:
        """Every comparison of every study, in report order."""
        return [(e, c) for e in self.entries for c in e.result.comparisons]

    def counts(self) -> dict[Verdict, int]:
        """How many comparisons have each verdict."""
        out = {v: 0 for v in Verdict}
        for _, c in self.summary():
            out[c.verdict] += 1
        return out


def counts_text(counts: dict[Verdict, int]) -> str:
    """``"12 reproduced, 3 differ, ..."``: the counts line under the summary's title.

    Parameters
    ----------
    counts : dict
        :meth:`Report.counts`.
    """
    words = {
        Verdict.REPRODUCED: "reproduced",
        Verdict.DIFFERS: "differ",
        Verdict.FIGURE_ONLY: "figure only",
        Verdict.OURS_ONLY: "ours only",
    }
    return ", ".join(f"{counts[v]} {words[v]}" for v in Verdict)


def reason(c: Comparison) -> str:
    """The summary's last column: the reason of a difference, else the criterion (or the note).

    Parameters
    ----------
    c : Comparison
        The row.
    """
    if c.verdict is Verdict.DIFFERS:
        return c.note
    if c.verdict is Verdict.REPRODUCED:
        return c.criterion
    return c.note


INTRO = (
    "Each section: the figure, the paper's numbers next to ours with a verdict, and the decisions that matter. "
    "Data (CSV/JSON with parameters, seed and version) sits next to each figure. A verdict is computed from "
    "the numbers by the criterion shown; 'differs' gives the reason, 'figure only' means the paper gives no "
    "number, 'ours only' is a check the paper does not report."
)


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(report: Report) -> str:
    """``report.md``: the report with relative links to the figures and animations.

    Parameters
    ----------
    report : Report
        What to render.
    """
    lines = [
        f"# {report.title}",
        "",
        f"Settings: {report.settings}.",
        "",
        INTRO,
        "",
        "## Summary",
        "",
        counts_text(report.counts()) + ".",
        "",
        "| study | quantity | paper | ours | verdict | criterion / reason |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| [{e.study.study_id}](#{e.anchor}) | {_md_cell(c.quantity)} | {_md_cell(c.paper)} | "
        f"{_md_cell(c.ours)} | {MARKS[c.verdict]} | {_md_cell(reason(c))} |"
        for e, c in report.summary()
    ]
    lines.append("")
    if report.animations:
        lines += ["## Animations", ""]
        for a in report.animations:
            lines += [f"![{a.model}]({a.path.as_posix()})", "", f"*{a.model}*: {a.caption}", ""]
    for e in report.entries:
        st, res = e.study, e.result
        lines += [
            f'<a id="{e.anchor}"></a>',
            "",
            f"## {st.study_id} — {st.title}",
            "",
            f"Reproduces: {st.source}. Run time {res.elapsed_s:.2f} s.",
            "",
            f"![{st.study_id}]({e.folder.as_posix()}/figure.png)",
            "",
        ]
        if res.comparisons:
            lines += ["| quantity | paper | ours | verdict | criterion | note |", "|---|---|---|---|---|---|"]
            lines += [
                f"| {_md_cell(c.quantity)} | {_md_cell(c.paper)} | {_md_cell(c.ours)} | {MARKS[c.verdict]} | "
                f"{_md_cell(c.criterion)} | {_md_cell(c.note)} |"
                for c in res.comparisons
            ]
            lines.append("")
        if res.decisions:
            lines += ["Decisions:", ""] + [f"- {d}" for d in res.decisions] + [""]
    return "\n".join(lines)


def _model_of(st: Study) -> str | None:
    from ..models import model_specs

    mod = getattr(st.run, "__module__", "") or ""
    for spec in model_specs():
        if mod == spec.package or mod.startswith(spec.package + "."):
            return spec.name
    return None


def reproduce(
    out: Path | str,
    quick: bool = False,
    only: list[str] | None = None,
    stream: TextIO | None = None,
    animations: bool = True,
    paper_size: bool = False,
) -> Path:
    """Run every registered study (or ``only`` those); write ``out/report.md`` and ``out/report.html``.

    Parameters
    ----------
    out : path
        Output folder.
    quick : bool
        Smaller sample sizes (and smaller animations).
    only : list of str, optional
        Study ids to run (at least one; an unknown id raises ``ParameterError``).
    stream : file, optional
        Where the progress bar goes (default stderr); nothing is written when it is not a terminal.
    animations : bool, optional
        Also animate each model whose studies ran (``out/animations/<name>.gif``), embedded in the report.
    paper_size : bool, optional
        The paper's sample sizes in the studies that shrink them to fit the time budget
        (:func:`~slipkit.studies.base.run_study`); much longer.

    Returns
    -------
    Path
        ``out/report.md`` (``report.html`` is beside it).
    """
    import sys

    from tqdm import tqdm

    from .html import render_html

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
    anims = []
    if animations:
        from ..animate import report_animations

        models = list(dict.fromkeys(m for m in map(_model_of, todo) if m is not None))
        anims = [a for m in models for a in report_animations(m)]
    report = Report(
        f"slipkit {__version__} — paper reproduction report",
        "quick (reduced sample sizes)"
        if quick
        else "full, paper sample sizes"
        if paper_size
        else "full (paper sample sizes where they fit the time budget; --paper-size for all)",
    )
    t0 = time.perf_counter()
    # disable=None: tqdm stays quiet when the stream is not a terminal
    with tqdm(total=len(todo) + len(anims), file=stream, disable=None, unit="step", dynamic_ncols=True) as bar:
        for st in todo:
            bar.set_postfix_str(st.study_id)
            res, folder = run_study(st.study_id, out, quick, paper_size)
            report.entries.append(ReportEntry(st, res, folder.relative_to(out)))
            bar.update()
        for name, caption, make in anims:
            bar.set_postfix_str(f"animation {name}")
            t1 = time.perf_counter()
            path = make(out / "animations" / f"{name}.gif", quick)
            report.animations.append(ReportAnimation(name, caption, path.relative_to(out), time.perf_counter() - t1))
            bar.update()
    report.elapsed_s = time.perf_counter() - t0
    md = out / "report.md"
    md.write_text(render_markdown(report))
    (out / "report.html").write_text(render_html(report, out), encoding="utf-8")
    return md
