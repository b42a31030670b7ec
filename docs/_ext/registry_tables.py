"""Sphinx directives that render slipkit's registries at build time.

``.. slipkit-models::``   one row per model package (:func:`slipkit.models.model_specs`): name, title, maps.
``.. slipkit-studies::``  one row per registered study (:func:`slipkit.studies.studies`): id, model, source, title.

The tables are read from the code, so a new model or study appears in the docs without editing them.
"""

from __future__ import annotations

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective


def _list_table(header: list[str], rows: list[list[str]], widths: str) -> list[str]:
    lines = [".. list-table::", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header] + rows:
        first = True
        for cell in row:
            lines.append(("   * - " if first else "     - ") + (cell or " "))
            first = False
    return lines


class _TableDirective(SphinxDirective):
    has_content = False

    def lines(self) -> list[str]:  # pragma: no cover - overridden
        raise NotImplementedError

    def run(self) -> list[nodes.Node]:
        node = nodes.container()
        self.state.nested_parse(StringList(self.lines(), source="<slipkit registry>"), self.content_offset, node)
        return node.children


class ModelsTable(_TableDirective):
    def lines(self) -> list[str]:
        from slipkit.models import model_specs

        rows = []
        for spec in model_specs():
            maps = ", ".join(f":class:`~{spec.package}.{ref.partition(':')[2]}`" for ref in spec.maps)
            rows.append([f":mod:`{spec.package}`", spec.title, maps])
        return _list_table(["package", "model", "registered maps"], rows, "15 45 40")


class StudiesTable(_TableDirective):
    def lines(self) -> list[str]:
        from slipkit.models import model_specs
        from slipkit.studies import studies

        specs = model_specs()
        rows = []
        for st in studies().values():
            mod = getattr(st.run, "__module__", "") or ""
            model = next((sp.name for sp in specs if mod == sp.package or mod.startswith(sp.package + ".")), "")
            rows.append([f"``{st.study_id}``", model, st.source, st.title])
        return _list_table(["id", "model", "reproduces", "title"], rows, "22 8 35 35")


def setup(app: Sphinx) -> dict[str, object]:
    app.add_directive("slipkit-models", ModelsTable)
    app.add_directive("slipkit-studies", StudiesTable)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
