"""Sphinx configuration of the slipkit documentation.

Build (from the repository root, with ``pip install -e ".[docs]"``)::

    .venv/bin/sphinx-build -W -b html docs docs/_build/html

``-W`` turns every warning into an error: the site is built warning-free in CI.  The gallery
(``docs/examples``, ``docs/tutorial``) is executed on every build, so no example can rot.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
# the sweep example starts an in-process Dask cluster: keep its INFO log lines out of the build output
os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checked-out slipkit, also without an editable install
sys.path.insert(0, str(Path(__file__).resolve().parent))  # docs/_ext helpers

import slipkit  # noqa: E402

project = "slipkit"
author = "the slipkit developers"
copyright = "2026, the slipkit developers"
version = release = slipkit.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "_ext.registry_tables",
    "_ext.report_summary",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = [
    "_build",
    "**.ipynb_checkpoints",
    "examples/GALLERY_HEADER.rst",
    "tutorial/GALLERY_HEADER.rst",
    "examples/*.py",
    "tutorial/*.py",
]
templates_path = ["_templates"]

# -- autodoc / autosummary / numpydoc ------------------------------------------------------
autosummary_generate = True
autosummary_ignore_module_all = False  # a module's public names are its __all__
autosummary_imported_members = False
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autodoc_inherit_docstrings = True
numpydoc_show_class_members = False  # the class template lists members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# -- intersphinx (off-line builds keep working: the inventories are optional) ----------------
intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "numpy": ("https://numpy.org/doc/stable", None),
    "scipy": ("https://docs.scipy.org/doc/scipy", None),
    "matplotlib": ("https://matplotlib.org/stable", None),
}
if os.environ.get("SLIPKIT_DOCS_INTERSPHINX") != "1":
    intersphinx_mapping = {}  # opt in with SLIPKIT_DOCS_INTERSPHINX=1 (off-line CI: no fetches)

# -- MyST ------------------------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# -- sphinx-gallery -------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": ["examples", "tutorial"],
    "gallery_dirs": ["auto_examples", "auto_tutorial"],
    "filename_pattern": r"/plot_",  # every plot_*.py is executed
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib", "_ext.gif_scraper.gif_scraper"),  # and the GIFs an example writes (docs/_ext)
    "abort_on_example_error": True,
    "show_memory": False,
    "min_reported_time": 1,
}

# -- HTML -----------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"slipkit {release}"
html_static_path: list[str] = []
nitpicky = False


def _reexported() -> dict[str, tuple[str, list[str]]]:
    """For each module of the API index, the names its nearest listed parent package re-exports.

    ``slipkit.sweep`` re-exports ``run`` from ``slipkit.sweep.runner``: documented on both pages
    it would be two descriptions of one object (a warning, an error under ``-W``), so the
    submodule's page links to the package's entry instead (``_templates/autosummary/module.rst``).
    """
    import importlib
    import re

    text = (Path(__file__).resolve().parent / "api" / "index.rst").read_text()
    listed = re.findall(r"^ {3}(slipkit[\w.]*)\s*$", text, re.M)
    out: dict[str, tuple[str, list[str]]] = {}
    for mod in listed:
        parents = [p for p in listed if mod.startswith(p + ".")]
        if not parents:
            continue
        parent = max(parents, key=len)
        m, pm = importlib.import_module(mod), importlib.import_module(parent)
        names = [
            n for n in getattr(m, "__all__", ()) if n in getattr(pm, "__all__", ()) and getattr(pm, n) is getattr(m, n)
        ]
        if names:
            out[mod] = (parent, names)
    return out


# skip_data: names in an __all__ that are not slipkit's to document (slipkit.plotting re-exports matplotlib.pyplot)
autosummary_context = {"skip_data": ["plt"], "reexported": _reexported()}


def _drop_type_docstrings(app, what, name, obj, options, lines):
    """A module constant without its own ``#:`` comment would show its type's docstring (int's): drop it."""
    tdoc = getattr(type(obj), "__doc__", None)
    text = [line.strip() for line in lines if line.strip()]
    if what in ("data", "attribute") and text and isinstance(tdoc, str) and tdoc.strip():
        if text[0] == tdoc.strip().splitlines()[0].strip():
            lines.clear()


def setup(app):
    app.connect("autodoc-process-docstring", _drop_type_docstrings)
