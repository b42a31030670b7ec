"""Dependencies point one way: shared machinery never imports a model package (STYLE A.1).

Scans the source with ``ast`` (imports inside functions count too): every module of
``slipkit`` outside the model packages (``slipkit.models.model_specs()``) — the map
contract, terrain, integrators, control, analysis, studies registry, plotting, CLI —
must not import ``slipkit.<model>`` (absolute or relative).  The top-level
``slipkit/__init__.py`` is the public catalogue and may re-export model names.

Above the models sit the *front-ends* that exist per model by nature: the Gymnasium
environments (``slipkit/envs``: an SLIP-SCM env, an active-SLIP env) and the animations
(``slipkit/animate.py``: a scene per model).  They may import models; nothing imports them
(checked below).  Everything generic — the sweep included, which reads each model's declared
``inputs=`` — stays model-free.
"""

import ast
from pathlib import Path

from slipkit.models import model_specs

ROOT = Path(__file__).resolve().parent.parent / "slipkit"
MODELS = {spec.package.rsplit(".", 1)[-1] for spec in model_specs()}
CATALOGUE = {ROOT / "__init__.py"}
FRONT_ENDS = {"envs", "animate.py"}  # first path part under slipkit/


def _module_parts(path: Path) -> list[str]:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imported(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module) of every import in ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    pkg = _module_parts(path) if path.name == "__init__.py" else _module_parts(path)[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.append((node.lineno, mod))
            # ``from .. import aslip``: the names may be model packages too
            out += [(node.lineno, f"{mod}.{a.name}") for a in node.names]
    return out


def _shared_files() -> list[Path]:
    files = []
    for p in sorted(ROOT.rglob("*.py")):
        rel = p.relative_to(ROOT)
        if rel.parts[0] in MODELS or p in CATALOGUE or rel.parts[0] in FRONT_ENDS:
            continue
        files.append(p)
    return files


def test_the_scan_sees_the_model_packages_and_the_machinery():
    assert {"aslip", "scm"} <= MODELS
    names = {p.relative_to(ROOT).as_posix() for p in _shared_files()}
    for f in (
        "maps.py",
        "terrain.py",
        "control/apex.py",
        "control/footholds.py",
        "control/_kernels.py",
        "integrate/_kernels.py",
        "studies/base.py",
    ):
        assert f in names
    # the detector itself finds a relative import of a model package
    assert any(m == "slipkit.aslip.maps" for _, m in _imported(ROOT / "aslip" / "__init__.py"))


def test_shared_machinery_imports_no_model_package():
    bad = []
    for p in _shared_files():
        for line, mod in _imported(p):
            parts = mod.split(".")
            if len(parts) >= 2 and parts[0] == "slipkit" and parts[1] in MODELS:
                bad.append(f"{p.relative_to(ROOT.parent)}:{line} imports {mod}")
    assert not bad, "shared machinery must not import a model package:\n" + "\n".join(bad)


def test_nothing_below_the_front_ends_imports_them():
    bad = []
    for p in sorted(ROOT.rglob("*.py")):
        rel = p.relative_to(ROOT)
        if rel.parts[0] in FRONT_ENDS or p == ROOT / "cli.py":
            continue
        for line, mod in _imported(p):
            parts = mod.split(".")
            if len(parts) >= 2 and parts[0] == "slipkit" and (parts[1] in {"envs", "animate"}):
                # the report embeds one animation per model: a lazy call from the study runner
                if p == ROOT / "studies" / "report.py" and parts[1] == "animate":
                    continue
                bad.append(f"{rel}:{line} imports {mod}")
    assert not bad, "\n".join(bad)
