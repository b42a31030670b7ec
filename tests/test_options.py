"""Settings as records: the driver's SolverOptions / Workspace and the controllers' LMOptions / ScanOptions."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from slipkit.control import (
    AdaptiveApexController,
    AdaptiveDeadbeatController,
    ApexController,
    DeadbeatController,
    FootholdPlanner,
    LMOptions,
    ScanOptions,
)
from slipkit.control.apex import stance_lc2
from slipkit.errors import ParameterError
from slipkit.integrate.hybrid import SolverOptions, Workspace


@pytest.fixture(scope="module")
def aslip_approx():
    from slipkit.aslip import AslipApproxMap

    return AslipApproxMap(method="improved")


@pytest.fixture(scope="module")
def scm_approx():
    from slipkit.scm import ScmApproxMap

    return ScmApproxMap()


def test_lm_options_check_every_field_and_name_it():
    o = LMOptions(max_iter=5, ftol=0, atol=1e-9, n_starts=2, reach=0)
    assert o == (5, 0.0, 1e-9, 2, 0.0) and type(o.ftol) is float and type(o.max_iter) is int
    for kw, name in (
        (dict(max_iter=0), "max_iter"),
        (dict(max_iter=3.0), "max_iter"),
        (dict(max_iter=True), "max_iter"),
        (dict(ftol=-1e-6), "ftol"),
        (dict(ftol=math.nan), "ftol"),
        (dict(atol=math.inf), "atol"),
        (dict(atol=-1.0), "atol"),
        (dict(n_starts=0), "n_starts"),
        (dict(reach=math.nan), "reach"),
        (dict(reach="0.1"), "reach"),
    ):
        with pytest.raises(ParameterError, match=name):
            LMOptions(**kw)
    # _replace checks too
    with pytest.raises(ParameterError, match="ftol"):
        o._replace(ftol=math.nan)
    assert o._replace(max_iter=7).max_iter == 7


def test_scan_options_check_every_field_and_name_it():
    assert ScanOptions(3, 1e-3) == (3, 1e-3)
    for kw, name in (
        (dict(n_scan=3.7), "n_scan"),
        (dict(n_scan=1), "n_scan"),
        (dict(xtol=math.nan), "xtol"),
        (dict(xtol=0.0), "xtol"),
        (dict(xtol=-1e-6), "xtol"),
    ):
        with pytest.raises(ParameterError, match=name):
            ScanOptions(**kw)


def test_controllers_refuse_bad_settings_with_the_field_named(aslip_approx, scm_approx):
    for kw, name in (
        (dict(n_scan=3.7), "n_scan"),
        (dict(n_scan=100), "n_scan"),  # the 3-D scan is capped at 65 per axis
        (dict(xatol=math.nan), "xatol"),
        (dict(xatol=-1e-6), "xatol"),
        (dict(scan=(9, 1e-6)), "scan"),
        (dict(lm=(60, 1e-14, 0.0, 18, 0.0)), "lm"),
        (dict(scan=ScanOptions(9, 1e-6), n_scan=9), "scan"),  # a record and its shortcut: ambiguous
    ):
        with pytest.raises(ParameterError, match=name):
            ApexController(aslip_approx, **kw)
        with pytest.raises(ParameterError, match=name):
            AdaptiveApexController(aslip_approx, **kw)
    for kw, name in (
        (dict(n_scan=3.7), "n_scan"),
        (dict(n_scan=2), "n_scan"),  # the dead-beat scan needs three points
        (dict(xtol=math.nan), "xtol"),
        (dict(xtol=-1.0), "xtol"),
        (dict(scan=ScanOptions(121, 1e-13), xtol=1e-12), "scan"),
    ):
        with pytest.raises(ParameterError, match=name):
            DeadbeatController(scm_approx, **kw)
    with pytest.raises(ParameterError, match="lam"):
        AdaptiveDeadbeatController(scm_approx, lam=math.nan)
    for kw, name in (
        (dict(max_iter=0), "max_iter"),
        (dict(max_iter=2.5), "max_iter"),
        (dict(ftol=-1e-6), "ftol"),
        (dict(ftol=math.nan), "ftol"),
        (dict(atol=-1e-10), "atol"),
        (dict(lm=LMOptions(), atol=1e-9), "lm"),
    ):
        with pytest.raises(ParameterError, match=name):
            FootholdPlanner(aslip_approx, **kw)
    with pytest.raises(ParameterError, match="n_scan"):
        stance_lc2(aslip_approx, (0.0, 1.5, 1.5), (1.8, 0.0, 0.0), 0.0, (1.5, 1.5), n_scan=4.5)
    with pytest.raises(ParameterError, match="iters"):
        stance_lc2(aslip_approx, (0.0, 1.5, 1.5), (1.8, 0.0, 0.0), 0.0, (1.5, 1.5), iters=-1)


def test_foothold_planner_refuses_a_map_it_cannot_plan_on():
    from slipkit.hopper import HopperApproxMap, HopperExactMap

    for m in (HopperApproxMap(), HopperExactMap()):
        with pytest.raises(ParameterError, match="planning_map = Hopper.*ground="):
            FootholdPlanner(m)


def test_records_and_shortcuts_are_the_same_settings(aslip_approx, scm_approx):
    a = ApexController(aslip_approx, n_scan=5, xatol=1e-5)
    b = ApexController(aslip_approx, scan=ScanOptions(5, 1e-5))
    assert a.scan == b.scan == (5, 1e-5) and a.lm == b.lm
    # the default LM settings follow reach_tol and n_scan (the search of the class docstring)
    assert a.lm == LMOptions(60, 1e-14, (1e-3 / 100) ** 2 * 1e-12, 10, (1e-3 / 100) ** 2)
    ua = a.control_for((0.0, 1.4, 1.5), (1.45, 1.6))
    ub = b.control_for((0.0, 1.4, 1.5), (1.45, 1.6))
    assert np.array_equal(ua, ub) and a.last_cost == b.last_cost
    d1 = DeadbeatController(scm_approx, n_scan=31)
    d2 = DeadbeatController(scm_approx, scan=ScanOptions(31, 1e-13))
    assert d1.control_for(0.6, 0.62) == d2.control_for(0.6, 0.62)
    f1 = FootholdPlanner(aslip_approx, max_iter=10)
    f2 = FootholdPlanner(aslip_approx, lm=LMOptions(10, 1e-5, 1e-10))
    F = np.array([0.9, 1.6, 2.3])
    assert np.array_equal(f1.plan((0.0, 1.5, 1.4), F), f2.plan((0.0, 1.5, 1.4), F))


def test_an_lm_record_is_what_the_compiled_solve_uses(aslip_approx):
    """A one-iteration, one-start LM plans worse than the default search: the record reaches the kernel."""
    tgt = (1.45, 1.6)
    full = ApexController(aslip_approx, solver="lm")
    one = ApexController(aslip_approx, solver="lm", lm=LMOptions(max_iter=1, ftol=0.0, atol=0.0, n_starts=1))
    full.control_for((0.0, 1.4, 1.5), tgt)  # reaches it (planned J ~1e-9 %)
    one._polish = lambda apex, tgt, u, c: (u, c)  # type: ignore[method-assign]  # the LM's own plan
    one.control_for((0.0, 1.4, 1.5), tgt)
    assert full.last_reachable and one.last_cost > 100 * max(full.last_cost, 1e-9)


def test_solver_options_record():
    o = SolverOptions(1e-10, 1e-12, 1e-3, 0.02, 1000, 0, -1)
    assert o._fields == ("rtol", "atol", "h0", "hmax", "max_steps", "max_restarts", "n_err")
    assert Workspace._fields == ("W", "G", "rec", "segs", "cnt")


def test_the_optimisers_have_the_same_identity_in_every_process():
    """numba keys a cached closure on a pickle of what it closes over: a per-process identity would miss the cache."""
    code = (
        "import hashlib; from numba.core.serialize import dumps; "
        "from slipkit.aslip import _planning as planning; from slipkit.control import _kernels as control_kernels; "
        "lm, solve = control_kernels._solvers(planning.apex_rows_args); "
        "cv = lambda f: dumps(tuple(c.cell_contents for c in f.py_func.__closure__)); "
        "print(hashlib.sha1(cv(lm) + cv(solve)).hexdigest())"
    )
    out = [
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in "ab"
    ]
    assert out[0] == out[1] and len(out[0].strip()) == 40
