"""The map contract over the registry, the study registry and CLI, and the public docstrings."""
import dataclasses
import inspect
import json
import re

import pytest

import slipkit
import slipkit.analysis
import slipkit.control
import slipkit.studies
from slipkit.cli import main
from slipkit.maps import StepStatus, check_return_map, registry
from slipkit.studies import studies


@pytest.mark.parametrize("map_id", sorted(registry()))
def test_registered_maps_honour_the_contract(map_id):
    cls = registry()[map_id]
    summary = check_return_map(cls(), n=32)
    assert summary["n"] == 32
    if map_id.startswith("scm"):
        assert summary["fixed_point"] is not None       # the SLIP-SCM maps have one at the sampled θ2


def test_status_codes_are_typed_and_documented():
    for s in StepStatus:
        assert s.message
        assert s.physical == (0 < s.value < 100)


def test_cli_lists_and_runs_studies(tmp_path, capsys):
    assert main(["study", "list"]) == 0
    out = capsys.readouterr().out
    for sid in studies():
        assert sid in out
    assert main(["study", "run", "scm-accuracy", "--out", str(tmp_path), "--quick"]) == 0
    out = capsys.readouterr().out
    assert "1.31 ± 1.05" in out
    d = tmp_path / "scm-accuracy"
    meta = json.loads((d / "result.json").read_text())
    assert meta["slipkit_version"] == slipkit.__version__ and meta["params"]["k"] == 2500.0
    assert (d / "figure.png").stat().st_size > 10_000
    assert (d / "setting0.csv").read_text().startswith("theta2,")
    assert main(["study", "run", "no-such-study", "--out", str(tmp_path)]) == 2


def test_reproduce_writes_a_report(tmp_path):
    assert main(["reproduce", "--out", str(tmp_path), "--quick", "--only", "scm-stride", "scm-stability"]) == 0
    text = (tmp_path / "report.md").read_text()
    assert "## scm-stride" in text and "## scm-stability" in text and "| quantity | paper | ours |" in text
    assert (tmp_path / "scm-stride" / "figure.png").exists()


def _public_callables():
    mods = [slipkit.maps, slipkit.analysis, slipkit.control, slipkit.scm, slipkit.studies]
    try:
        import slipkit.aslip as aslip
        mods.append(aslip)
    except ImportError:
        pass
    for mod in mods:
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            if inspect.isclass(obj):
                # dataclass fields are documented where they are declared (#: comments / parameter tables)
                for meth in ("__init__", "step", "step_batch", "control_for", "sample_inputs"):
                    f = obj.__dict__.get(meth)
                    if meth == "__init__" and dataclasses.is_dataclass(obj):
                        continue
                    if f is not None:
                        yield f"{mod.__name__}.{name}.{meth}", f, (obj.__doc__ if meth == "__init__" else f.__doc__)
            elif inspect.isfunction(obj):
                yield f"{mod.__name__}.{name}", obj, obj.__doc__


@pytest.mark.parametrize("qual,func,doc", list(_public_callables()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_public_parameter_is_documented(qual, func, doc):
    sig = inspect.signature(func)
    names = [p for p in sig.parameters if p not in ("self", "cls") and sig.parameters[p].kind not in
             (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)]
    if not names:
        return
    assert doc, f"{qual} has no docstring"
    for n in names:
        assert re.search(rf"(^|\n)\s*{n}\b[^\n]*:", doc) or re.search(rf"(^|\n)\s*[\w, ]*\b{n}\b[\w, ]*:", doc), \
            f"{qual}: parameter {n!r} is not documented under Parameters"


def test_numba_cache_is_keyed_by_the_kernel_sources():
    import os

    import numba

    from slipkit._numba_cache import kernel_hash
    h = kernel_hash()
    assert len(h) == 12 and int(h, 16) >= 0
    if not os.environ.get("NUMBA_CACHE_DIR"):
        assert str(numba.config.CACHE_DIR).endswith(f"numba-{h}")
