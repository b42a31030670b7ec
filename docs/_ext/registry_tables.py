"""Sphinx directives that render slipkit's registries at build time.

``.. slipkit-models::``   one row per model package (:func:`slipkit.models.model_specs`): name, title, maps.
``.. slipkit-studies::``  one row per registered study (:func:`slipkit.studies.studies`): id, model, source, title.
``.. slipkit-exports::``  the names :mod:`slipkit` re-exports and where each is documented.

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


class ExportsTable(_TableDirective):
    """The names ``slipkit`` re-exports, each linked to the public package that documents it."""

    def lines(self) -> list[str]:
        import importlib

        import slipkit

        rows = []
        for name in slipkit.__all__:
            if name.startswith("_"):
                continue
            obj = getattr(slipkit, name)
            parts = getattr(obj, "__module__", "slipkit").split(".")
            home = None
            for i in range(2, len(parts) + 1):  # the shortest public package listing the name in __all__
                mod = ".".join(parts[:i])
                if any(q.startswith("_") for q in parts[1:i]):
                    break
                if name in getattr(importlib.import_module(mod), "__all__", ()):
                    home = mod
                    break
            if home is None:
                raise RuntimeError(f"slipkit.{name}: no public module of {obj.__module__} lists it in __all__")
            role = "class" if isinstance(obj, type) else "func"
            rows.append([f":{role}:`~{home}.{name}`", f":mod:`{home}`"])
        return _list_table(["name", "documented in"], rows, "50 50")


def setup(app: Sphinx) -> dict[str, object]:
    app.add_directive("slipkit-models", ModelsTable)
    app.add_directive("slipkit-studies", StudiesTable)
    app.add_directive("slipkit-exports", ExportsTable)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
