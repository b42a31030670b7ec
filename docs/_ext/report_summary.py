"""``.. slipkit-report-summary::`` — the paper-vs-ours summary table of a ``slipkit reproduce`` run.

The table is never written into the docs by hand, and the docs build does not run the studies
(the quick report alone takes minutes on two cores).  Instead:

* ``SLIPKIT_DOCS_REPORT=<dir>`` (the ``--out`` folder of ``slipkit reproduce``): the directive
  reads ``<dir>/<study id>/result.json`` of every registered study and renders its comparisons —
  the same records, verdicts, marks and criterion/reason column as the summary at the top of
  ``report.md`` / ``report.html`` (:mod:`slipkit.studies.report` supplies the marks and the
  reason column), with the run's settings (quick or full) and slipkit version;
* unset (CI, a fresh clone): a note saying how to produce the table, and nothing else.

Cells are built as docutils text nodes, not reST source, so a quantity such as ``E_ap`` or
``|df/dy| < 1`` is shown as written.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.errors import ExtensionError
from sphinx.util.docutils import SphinxDirective

ENV = "SLIPKIT_DOCS_REPORT"

HOWTO = f"""\
.. note::

   This build was made without a results folder, so the summary table is not shown here:
   the docs never carry numbers that were not computed for them, and the build does not run the
   studies.  Produce the table with ``slipkit reproduce --out results`` (full size, minutes on two
   cores) or ``--quick``; it is the top of ``results/report.md`` and ``results/report.html``.
   To put it on this page, build with the folder named::

      slipkit reproduce --out results --quick
      {ENV}=results sphinx-build -W -b html docs docs/_build/html
"""


def _table(header: list[str], rows: list[list[str]], widths: list[int]) -> nodes.table:
    table = nodes.table(classes=["slipkit-summary"])
    group = nodes.tgroup(cols=len(header))
    table += group
    for w in widths:
        group += nodes.colspec(colwidth=w)

    def row(cells: list[str]) -> nodes.row:
        r = nodes.row()
        for text in cells:
            entry = nodes.entry()
            entry += nodes.paragraph(text=text)
            r += entry
        return r

    head = nodes.thead()
    head += row(header)
    body = nodes.tbody()
    for cells in rows:
        body += row(cells)
    group += head
    group += body
    return table


class ReportSummary(SphinxDirective):
    has_content = False

    def run(self) -> list[nodes.Node]:
        folder = self.config.slipkit_docs_report.strip()
        if not folder:
            node = nodes.container()
            self.state.nested_parse(
                StringList(HOWTO.splitlines(), source="<slipkit-report-summary>"), self.content_offset, node
            )
            return node.children
        return self._from_folder(Path(folder).expanduser())

    def _from_folder(self, folder: Path) -> list[nodes.Node]:
        from slipkit.studies import studies
        from slipkit.studies.base import Comparison, Verdict
        from slipkit.studies.report import MARKS, counts_text, reason

        if not folder.is_dir():
            raise ExtensionError(f"{ENV}={str(folder)!r}: not a folder (give the --out folder of slipkit reproduce)")
        rows, settings, versions, missing = [], set(), set(), []
        counts = {v: 0 for v in Verdict}
        for sid in studies():
            path = folder / sid / "result.json"
            if not path.is_file():
                missing.append(sid)
                continue
            meta = json.loads(path.read_text())
            self.env.note_dependency(str(path.resolve()))
            settings.add(
                "quick (reduced sample sizes)" if meta.get("config", {}).get("quick") else "full (paper sample sizes)"
            )
            versions.add(str(meta.get("slipkit_version", "?")))
            for rec in meta.get("comparisons", []):
                c = Comparison(
                    rec["quantity"],
                    rec["paper"],
                    rec["ours"],
                    rec.get("note", ""),
                    verdict=rec["verdict"],
                    criterion=rec.get("criterion", ""),
                )
                counts[c.verdict] += 1
                rows.append([sid, c.quantity, c.paper, c.ours, MARKS[c.verdict], reason(c)])
        if not rows:
            raise ExtensionError(f"{ENV}={str(folder)!r}: no <study id>/result.json in it (run slipkit reproduce)")
        intro = nodes.paragraph(
            text=(
                f"Generated when this page was built from the result.json files of a slipkit reproduce run: "
                f"settings {' and '.join(sorted(settings))}; slipkit {', '.join(sorted(versions))}. "
                f"{counts_text(counts)}."
            )
        )
        out: list[nodes.Node] = [intro]
        if missing:
            out.append(nodes.paragraph(text="Not in that folder (not run): " + ", ".join(missing) + "."))
        out.append(
            _table(
                ["study", "quantity", "paper", "ours", "verdict", "criterion / reason"], rows, [12, 22, 14, 16, 9, 27]
            )
        )
        return out


def setup(app: Sphinx) -> dict[str, object]:
    # a config value (read from the environment) so that setting or changing it re-reads the pages
    app.add_config_value("slipkit_docs_report", os.environ.get(ENV, ""), "env", types=[str])
    app.add_directive("slipkit-report-summary", ReportSummary)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
