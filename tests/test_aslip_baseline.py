"""The library's solve_ivp timing baseline (slipkit.aslip.baseline) agrees with the exact map; the library never
imports from tests/."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import slipkit
from slipkit import ParameterError, StepStatus
from slipkit.aslip import AslipExactMap, AslipParams
from slipkit.aslip.baseline import solve_ivp_jump

DEG = math.pi / 180

JUMPS = [
    ((0.0, 1.4, 2.0), (103 * DEG, 0.02, -0.01)),
    ((0.0, 1.3, 1.0), (100 * DEG, -0.03, 0.04)),
    ((0.5, 1.7, 2.8), (118 * DEG, 0.05, 0.05)),
    ((0.0, 1.1, 0.6), (92 * DEG, 0.0, -0.05)),
]


@pytest.mark.parametrize("actuation", ["pfl", "pfl_only", "none"])
@pytest.mark.parametrize("gamma", [20, 100])
def test_baseline_agrees_with_the_exact_map(actuation, gamma):
    p = AslipParams.from_gamma(gamma)
    m = AslipExactMap(p, actuation=actuation, rtol=1e-12, atol=1e-12)
    n_ok = 0
    for apex, u in JUMPS:
        s = m.step(apex, u)
        r = solve_ivp_jump(apex, u, p, actuation=actuation, rtol=1e-11, atol=1e-12)
        assert r.status == s.status, (apex, u)
        assert r.t_touchdown == pytest.approx(s.t_touchdown, rel=1e-12)
        if s.ok:
            n_ok += 1
            assert r.ok and np.isfinite(r.apex).all()
            np.testing.assert_allclose(r.apex, s.apex, rtol=1e-7, atol=1e-9)
            assert r.t_takeoff == pytest.approx(s.t_takeoff, rel=1e-7)
            assert r.t_bottom == pytest.approx(s.t_bottom, rel=1e-7, abs=1e-9)
        else:
            assert np.isnan(r.apex).all()
    assert n_ok >= 3


@pytest.mark.parametrize(
    "apex,u,act,want",
    [
        ((0.0, 0.9, 2.0), (103 * DEG, 0.0, 0.0), "pfl", StepStatus.APEX_BELOW_TOUCHDOWN),
        ((0.0, 1.4, 0.3), (150 * DEG, 0.0, 0.0), "pfl", StepStatus.SPRING_TENSION_AT_TOUCHDOWN),
        ((0.0, 1.01, 3.0), (60 * DEG, 0.0, 0.0), "none", StepStatus.LEG_FORCE_NONPOSITIVE),
        ((0.0, 1.2, 0.5), (135 * DEG, 0.0, 0.0), "none", StepStatus.NEGATIVE_FORWARD_SPEED),
        ((0.0, 1.8, 0.3), (100 * DEG, 0.05, 0.05), "pfl", StepStatus.NEGATIVE_FORWARD_SPEED),
        ((0.0, 2.5, 0.5), (95 * DEG, 0.05, -0.05), "pfl", StepStatus.SPRING_BOTTOM_OUT),
    ],
)
def test_baseline_reports_the_same_failures(apex, u, act, want):
    p = AslipParams()
    s = AslipExactMap(p, actuation=act).step(apex, u)
    r = solve_ivp_jump(apex, u, p, actuation=act)
    assert r.status == s.status == want
    assert not r.ok and np.isnan(r.apex).all()


def test_baseline_rejects_an_unknown_actuation():
    with pytest.raises(ParameterError, match="actuation"):
        solve_ivp_jump((0, 1.4, 2.0), (103 * DEG, 0, 0), actuation="saturated")


def test_the_library_never_imports_from_tests():
    root = Path(slipkit.__file__).resolve().parent
    offenders = []
    for f in sorted(root.rglob("*.py")):
        src = f.read_text()
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            if any(n.split(".")[0] in ("tests", "reference", "strategies", "conftest") for n in names):
                offenders.append(f"{f.relative_to(root)}:{node.lineno}")
        if "sys.path" in src:
            offenders.append(f"{f.relative_to(root)}: touches sys.path")
    assert offenders == []


def test_baseline_docstring_example():
    import doctest

    import slipkit.aslip.baseline as mod

    res = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0
