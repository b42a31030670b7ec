"""Foothold planning (eq. 19), the compiled planning path, and the closed loop on terrain.

Piovan & Byl 2016, Sec. V-C and VI-A to VI-C.
"""

import dataclasses
import math

import numpy as np
import pytest

from slipkit import ParameterError, StepStatus
from slipkit.aslip import AslipApproxMap, AslipExactMap
from slipkit.control import AdaptiveApexController, ApexController, FootholdPlanner, run_footholds, run_jumps
from slipkit.control import _kernels as kernels
from slipkit.control.apex import recourse_rows, stance_lc2, touchdown_replan
from slipkit.maps import SupportsCompiledPlanning
from slipkit.terrain import Band, band_for, flat, rough, step

DEG = math.pi / 180

#: the compiled planning path's methods (SupportsCompiledPlanning)
_COMPILED = (
    "apex_problem",
    "apex_residuals",
    "sequence_problem",
    "sequence_residuals",
    "stance_lc2",
    "touchdown_problem",
)


class Proxy:
    """A planning map without its compiled planning path: the controllers take the generic path."""

    def __init__(self, m):
        self._m = m

    def __getattr__(self, k):
        if k in _COMPILED:
            raise AttributeError(k)
        return getattr(self._m, k)


def paper_foothold(x, y, dx, th, h, ell0=1.0, g=9.81):
    """docs/paper-notes.md's corrected V-C formula on ground h."""
    return x + dx * math.sqrt(2.0 * (y - h - ell0 * math.sin(th)) / g) - ell0 * math.cos(th)


@pytest.mark.parametrize("h", [0.0, 0.31, -0.42])
def test_foothold_formula_matches_the_exact_map_and_the_compiled_landing(h):
    m = AslipExactMap(saturation=True)
    rng = np.random.default_rng(1)
    terr = flat(h)
    for _ in range(20):
        x, y, dx, th = rng.uniform(-1, 1), rng.uniform(1.1, 2.4) + h, rng.uniform(0.5, 3.0), rng.uniform(92, 130) * DEG
        s = m.step((x, y, dx), (th, 0.01, -0.01), ground=h)
        xf = paper_foothold(x, y, dx, th, h)
        assert s.foot_x == pytest.approx(xf, abs=1e-12)
        code, hh, xl = kernels.landing(x, y, dx, th, 1.0, 9.81, terr.edges, terr.heights)
        assert code == kernels.LAND_OK and hh == h and xl == pytest.approx(xf, abs=1e-12)
        assert terr.landing(x, y, dx, th, 1.0, 9.81).x_foot == pytest.approx(xf, abs=1e-12)


def test_compiled_landing_equals_python_landing_on_rough_terrain():
    t = rough(15.0, seed=3, heights=(-0.3, 0.3))
    rng = np.random.default_rng(2)
    for _ in range(300):
        x, y, dx, th = rng.uniform(0, 12), rng.uniform(1.0, 2.5), rng.uniform(0.5, 3.0), rng.uniform(90, 135) * DEG
        py = t.landing(x, y, dx, th, 1.0, 9.81)
        code, h, xf = kernels.landing(x, y, dx, th, 1.0, 9.81, t.edges, t.heights)
        want = kernels.LAND_NOT_CLEAR if not py.clear else (kernels.LAND_TRIPPED if py.tripped else kernels.LAND_OK)
        assert code == want and h == py.h
        if code != kernels.LAND_NOT_CLEAR:
            assert xf == pytest.approx(py.x_foot, abs=1e-12)


def _rollout(m, start, U, terrain):
    """Feet, grounds and apexes of a control sequence on map m, by scalar steps."""
    a, feet, hs, apexes = start, [], [], []
    for u in U:
        land = terrain.landing(a[0], a[1], a[2], u[0], 1.0, 9.81)
        s = m.step(a, u, ground=land.h)
        assert s.ok
        feet.append(s.foot_x)
        hs.append(land.h)
        a = tuple(s.apex)
        apexes.append(a)
    return np.array(feet), np.array(hs), np.array(apexes)


def test_compiled_residuals_equal_the_generic_rollout():
    pm = AslipApproxMap(method="improved")
    terr = rough(10.0, seed=1, heights=(0.0, 0.15))
    F = np.cumsum(np.full(20, 0.7))
    N = 3
    comp = FootholdPlanner(pm, horizon=N, skip=True)
    gen = FootholdPlanner(pm, horizon=N, skip=True)
    gen._compiled = False  # force the step_batch rollout
    rng = np.random.default_rng(0)
    U = np.stack(
        [rng.uniform(97, 104, (200, N)) * DEG, rng.uniform(-0.03, 0.03, (200, N)), rng.uniform(-0.03, 0.03, (200, N))],
        axis=-1,
    ).reshape(200, 3 * N)
    Rc, nc = comp.residuals((0.0, 1.5, 1.4), U, F, -1, 1.4, terr)
    Rg, ng = gen.residuals((0.0, 1.5, 1.4), U, F, -1, 1.4, terr)
    assert np.array_equal(nc, ng)
    assert (nc == N).sum() >= 5
    np.testing.assert_allclose(Rc, Rg, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(comp.last_ends, gen.last_ends, rtol=1e-12, atol=1e-12)
    # the residuals are eq. (19) of the scalar rollout
    ok = np.flatnonzero(nc == N)[0]
    feet, hs, ap = _rollout(pm, (0.0, 1.5, 1.4), U[ok].reshape(N, 3), terr)
    jj, jp = [], -1
    for f in feet:  # skip: nearest foothold after the last aimed
        cands = np.arange(jp + 1, len(F))
        jp = int(cands[np.argmin(np.abs(F[cands] - f))])
        jj.append(jp)
    np.testing.assert_allclose(Rc[ok, :N], feet - F[jj], atol=1e-12)
    np.testing.assert_allclose(Rc[ok, N : 2 * N], math.sqrt(0.8) * (ap[:, 1] - hs - 1.4), atol=1e-12)
    assert Rc[ok, 2 * N] == pytest.approx(ap[-1, 2] - ap[-2, 2], abs=1e-12)
    # the compiled least squares (control's solve_box on the map's sequence_problem) is lm_box's algorithm:
    # the same plan from the same start
    uc = comp.plan((0.0, 1.5, 1.4), F, -1, 1.4, terr)
    ug = gen.plan((0.0, 1.5, 1.4), F, -1, 1.4, terr)
    np.testing.assert_allclose(uc, ug, atol=1e-7)
    assert comp.last_cost == pytest.approx(gen.last_cost, rel=1e-5, abs=1e-12)


@pytest.mark.parametrize("N", [1, 3])
def test_planner_finds_a_known_optimum_of_eq19(N):
    """Footholds and heights made by a known sequence: J_N^f = 0 is the optimum, the planner must get near it."""
    pm = AslipApproxMap(method="improved")
    start = (0.0, 1.45, 1.3)
    U = np.array([[98 * DEG, 0.01, 0.0], [97 * DEG, 0.0, 0.01], [98 * DEG, -0.01, 0.0]])[:N]
    feet, hs, ap = _rollout(pm, start, U, flat())
    pl = FootholdPlanner(pm, horizon=N, w_y=0.0, w_xd=0.0)
    J0 = float(np.sum(pl.residuals(start, np.tile([95 * DEG, 0.0, 0.0], N)[None], feet, -1, 1.4, flat())[0] ** 2))
    got = pl.plan(start, feet, -1, 1.4)
    assert J0 > 1e-3
    assert pl.last_cost < 1e-8 * J0 + 1e-10
    R, nf = pl.residuals(start, got[None], feet, -1, 1.4, flat())
    assert nf[0] == N and float(R[0] @ R[0]) == pytest.approx(pl.last_cost, abs=1e-15)
    # with the height term, the height of the known sequence is the target: still a zero-cost optimum for N = 1
    if N == 1:
        pl2 = FootholdPlanner(pm, horizon=1, w_y=0.8, w_xd=0.0)
        pl2.plan(start, feet, -1, float(ap[0, 1]))
        assert pl2.last_cost < 1e-10


def test_run_footholds_hits_footholds_on_the_exact_plant():
    pm = AslipApproxMap(method="improved")
    F = 0.6 + np.cumsum(np.random.default_rng(5).uniform(0.6, 0.9, 40))
    log = run_footholds(AslipExactMap(saturation=True), FootholdPlanner(pm, horizon=3), (0.0, 1.4, 1.2), F, 1.4, 15)
    assert len(log.error) == 15 and all(s == StepStatus.OK for s in log.status)
    assert np.mean(log.error[5:]) < 0.05
    assert np.array_equal(log.aimed, np.arange(15))  # no skipping: each jump aims at the next foothold
    assert np.all(log.plan_time > 0)


def test_stance_update_never_makes_the_planned_cost_worse():
    plant = AslipExactMap(saturation=True)
    pm = AslipApproxMap(method="improved")
    for dh in (-0.5, -0.2, 0.2, 0.5):
        log = run_jumps(
            plant, ApexController(pm), (0.0, 1.7, 1.5), (1.7, 1.5), 4, terrain=step(1.0, dh), stance_update=True
        )
        assert np.all(log.updated_cost <= log.touchdown_cost)
    # direct, compiled and generic paths, random touchdowns
    rng = np.random.default_rng(4)

    improved = 0
    for _ in range(25):
        a = (0.0, rng.uniform(1.2, 2.3), rng.uniform(0.8, 2.5))
        u = (rng.uniform(95, 115) * DEG, rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05))
        h = rng.uniform(-0.5, 0.3)
        tgt = (a[1], a[2])
        assert isinstance(pm, SupportsCompiledPlanning) and not isinstance(Proxy(pm), SupportsCompiledPlanning)
        for mm in (pm, Proxy(pm)):
            l2, j0, j1 = stance_lc2(mm, a, u, h, tgt)
            assert j1 <= j0
            if math.isfinite(j1):
                s = pm.step(a, (u[0], u[1], l2), ground=h)
                assert 100 * math.hypot(s.apex[1] - h - tgt[0], s.apex[2] - tgt[1]) == pytest.approx(j1, abs=1e-9)
            improved += j1 < j0 - 1e-6
    assert improved >= 5


def test_flat_terrain_run_equals_the_flat_run():
    plant = AslipExactMap()
    pm = AslipApproxMap(method="improved")
    a = run_jumps(plant, ApexController(pm), (0.0, 1.5, 1.6), (1.5, 1.6), 3)
    # the paper's planner (no error band: by default an unknown terrain is planned against ±ℓ0/2)
    b = run_jumps(plant, ApexController(pm), (0.0, 1.5, 1.6), (1.5, 1.6), 3, terrain=flat(0.0), band=None)
    np.testing.assert_array_equal(a.apex, b.apex)
    np.testing.assert_array_equal(a.cost, b.cost)
    # the same run on ground 0.4 is the flat run shifted
    c = run_jumps(plant, ApexController(pm), (0.0, 1.9, 1.6), (1.5, 1.6), 3, terrain=flat(0.4), band=None)
    np.testing.assert_allclose(c.apex[:, 1] - 0.4, a.apex[:, 1], atol=1e-8)
    np.testing.assert_allclose(c.cost, a.cost, atol=1e-6)
    assert np.all(c.ground == 0.4) and len(c.foot_x) == 3


def test_estimate_is_used_for_planning():
    plant = AslipExactMap(saturation=True)
    pm = AslipApproxMap(method="improved")
    terr = step(1.0, -0.3)
    known = run_jumps(plant, ApexController(pm), (0.0, 1.6, 1.4), (1.6, 1.4), 3, terrain=terr, estimate=terr)
    blind = run_jumps(plant, ApexController(pm), (0.0, 1.6, 1.4), (1.6, 1.4), 3, terrain=terr)
    assert known.ground_plan[1] == -0.3 and blind.ground_plan[1] == 0.0
    assert known.cost[1] < blind.cost[1]


def test_bad_terrain_and_planner_arguments_raise_naming_them():
    pm = AslipApproxMap()
    plant = AslipExactMap()
    for kw, name in (
        (dict(terrain=0.5), "terrain"),
        (dict(estimate="flat"), "estimate"),
        (dict(stance_update=1), "stance_update"),
    ):
        with pytest.raises(ParameterError, match=name):
            run_jumps(plant, ApexController(pm), (0.0, 1.5, 1.5), (1.5, 1.5), 1, **kw)
    for kw, name in (
        (dict(horizon=0), "horizon"),
        (dict(horizon=2.0), "horizon"),
        (dict(w_y=-1.0), "w_y"),
        (dict(w_xd=math.nan), "w_xd"),
        (dict(skip="yes"), "skip"),
        (dict(theta_bounds=(2.0, 1.0)), "theta_bounds"),
    ):
        with pytest.raises(ParameterError, match=name):
            FootholdPlanner(pm, **kw)
    with pytest.raises(ParameterError, match="planning_map"):
        FootholdPlanner(object())
    pl = FootholdPlanner(pm, horizon=1)
    with pytest.raises(ParameterError, match="footholds"):
        pl.plan((0.0, 1.5, 1.5), [1.0, 0.5])
    with pytest.raises(ParameterError, match="terrain"):
        pl.plan((0.0, 1.5, 1.5), [1.0, 1.5], terrain=0.2)
    with pytest.raises(ParameterError, match="planner"):
        run_footholds(plant, "planner", (0.0, 1.5, 1.5), [1.0], 1.4, 1)
    with pytest.raises(ParameterError, match="n_jumps"):
        run_footholds(plant, pl, (0.0, 1.5, 1.5), [1.0], 1.4, -1)
    with pytest.raises(ParameterError, match="y_des"):
        run_footholds(plant, pl, (0.0, 1.5, 1.5), [1.0], math.nan, 1)


def test_lm_apex_controller_plans_at_least_as_well_as_nelder_mead():
    pm = AslipApproxMap(method="improved")
    for y, dx, ty, tdx in ((1.4, 1.5, 1.45, 1.6), (1.8, 2.2, 1.7, 2.0), (1.2, 0.9, 1.25, 1.0)):
        nm = ApexController(pm, solver="nelder-mead")
        lm = ApexController(pm)  # the default on a map with the compiled path
        assert lm.solver == "lm"
        u_nm = nm.control_for((0.0, y, dx), (ty, tdx))
        u_lm = lm.control_for((0.0, y, dx), (ty, tdx))
        assert lm.last_reachable and lm.last_cost <= max(nm.last_cost, 1e-8)
        s = pm.step((0.0, y, dx), u_lm)
        assert 100 * math.hypot(s.apex[1] - ty, s.apex[2] - tdx) == pytest.approx(lm.last_cost, abs=1e-9)
        assert np.all(u_lm >= lm._lo) and np.all(u_lm <= lm._hi) and u_nm.shape == u_lm.shape
    with pytest.raises(ParameterError, match="solver"):
        ApexController(pm, solver="bfgs")
    # a map without the compiled path keeps Nelder–Mead as the default
    assert ApexController(AslipExactMap()).solver == "nelder-mead"


def test_warm_start_keeps_the_operating_point_on_the_curve_of_exact_plans():
    """warm_start: the next plan reaches the target at least as near the previous plan as the scan's plan does."""
    pm = AslipApproxMap(method="improved")
    assert AdaptiveApexController(pm).warm_start and not ApexController(pm).warm_start
    warm, scan = ApexController(pm, warm_start=True), ApexController(pm)
    w = warm._hi - warm._lo
    u1 = warm.control_for((0.0, 1.2, 1.0), (1.2, 1.0))
    for dy in (0.01, -0.02, 0.03):  # nearby states: the plan moves along the curve
        u2 = warm.control_for((0.0, 1.2 + dy, 1.0), (1.2, 1.0))
        us = scan.control_for((0.0, 1.2 + dy, 1.0), (1.2, 1.0))
        assert warm.last_reachable and scan.last_reachable
        assert np.max(np.abs(u2 - u1) / w) <= np.max(np.abs(us - u1) / w) + 1e-9
        u1 = u2
    with pytest.raises(ParameterError, match="warm_start"):
        ApexController(pm, warm_start="yes")


def test_compiled_apex_solve_is_the_generic_lm_algorithm():
    """ApexController(solver="lm"): one compiled call on the approximate map, the same plan through step_batch."""
    pm = AslipApproxMap(method="improved")
    for y, dx, ty, tdx in ((1.4, 1.5, 1.45, 1.6), (2.1, 0.8, 2.0, 1.0), (1.3, 2.6, 1.35, 2.4), (1.5, 1.5, 3.0, 0.5)):
        comp = ApexController(pm, solver="lm")
        gen = ApexController(pm, solver="lm")
        gen._compiled = gen._apex_compiled = False  # force the step_batch path
        uc = comp.control_for((0.0, y, dx), (ty, tdx))
        ug = gen.control_for((0.0, y, dx), (ty, tdx))
        # rounding (Cholesky vs LAPACK) moves the end point along the curve of exact plans by up to ~1e-4
        np.testing.assert_allclose(uc, ug, atol=1e-3)
        assert comp.last_reachable == gen.last_reachable
        assert comp.last_cost == pytest.approx(gen.last_cost, rel=1e-6, abs=1e-9)
    assert not comp.last_reachable  # the last target is out of reach of one jump


def test_touchdown_replan_survives_the_fig19_drop_without_a_band():
    plant = AslipExactMap(saturation=True)
    pm = AslipApproxMap(method="improved")
    runs = {}
    for upd in (True, "touchdown"):
        runs[upd] = run_jumps(
            plant,
            ApexController(pm),
            (0.0, 2.0, 1.3),
            (2.0, 1.3),
            5,
            terrain=step(1e-6, -0.6),
            stance_update=upd,
            band=None,
        )
    assert runs[True].status[0] == StepStatus.SPRING_BOTTOM_OUT  # docs/paper-notes.md's prediction
    td = runs["touchdown"]
    assert all(s == StepStatus.OK for s in td.status) and td.cost[-1] < 1.0
    # θ_TD is the flight plan's; the stance controls were re-chosen at the first touchdown
    assert td.touchdown_cost[0] == math.inf and math.isfinite(td.updated_cost[0])
    assert td.lc1_update[0] == td.controls[0, 1] and td.lc2_update[0] == td.controls[0, 2]


def test_touchdown_replan_never_makes_the_planned_cost_worse_and_matches_the_generic_path():
    pm = AslipApproxMap(method="improved")

    rng = np.random.default_rng(11)
    improved = 0
    for _ in range(30):
        a = (0.0, rng.uniform(1.2, 2.3), rng.uniform(0.8, 2.5))
        u = (rng.uniform(95, 115) * DEG, rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05))
        h = rng.uniform(-0.6, 0.3)
        tgt = (a[1], a[2])
        ue, j0, j1 = touchdown_replan(pm, a, u, h, tgt)
        ug, g0, g1 = touchdown_replan(Proxy(pm), a, u, h, tgt)
        assert j1 <= j0 and g1 <= g0 and ue[0] == u[0] and ug[0] == u[0]
        assert j0 == pytest.approx(g0, abs=1e-9) or (math.isinf(j0) and math.isinf(g0))
        # the LM refines the scan: never worse than the generic path's scan of the same grid
        assert j1 <= g1 + 1e-9
        if math.isfinite(j1):
            s = pm.step(a, ue, ground=h)
            assert 100 * math.hypot(s.apex[1] - h - tgt[0], s.apex[2] - tgt[1]) == pytest.approx(j1, abs=1e-6)
        improved += j1 < j0 - 1e-6
    assert improved >= 10


def test_band_plans_survive_every_band_height():
    pm = AslipApproxMap(method="improved")
    ctl = ApexController(pm)
    band = Band(0.4, 0.2)
    for a in ((0.0, 1.6, 1.5), (0.0, 1.3, 2.2), (0.0, 2.0, 1.0)):
        for rec in ((), (2,), (1, 2)):
            u = ctl.control_for(a, (a[1], a[2]), band=band, recourse=rec)
            if not ctl.last_band_ok:
                continue
            rows = recourse_rows(ctl._lo, ctl._hi, rec)
            for off in band.offsets():
                if a[1] - off < pm.params.ell0 * math.sin(u[0]):
                    continue  # no landing: the foot at the apex is below that height
                tries = [u] + [np.where(np.isnan(r), u, r) for r in rows]
                # survives with the planner's bottom-out margin, on the planning map
                safe = AslipApproxMap(
                    dataclasses.replace(pm.params, ellk_min=pm.params.ellk_min + pm.bottom_out_margin),
                    method="improved",
                )
                assert any(safe.step(a, t, ground=off).ok for t in tries), (a, rec, off)
    # an unknown terrain's band is half a leg length; an estimate's is its error
    assert band_for(None, 1.0) == Band(0.5, 0.5)
    assert band_for(step(1.0, 0.2).perturbed(0.05, seed=3), 1.0) == Band(0.05, 0.05)
    assert Band(0.0, 0.0).offsets().size == 0


def test_adaptive_control_learns_against_the_executed_control():
    # after an unexpected 0.5 m drop the paper's literal update winds the commanded height down by
    # ~0.3 m and a later jump fails; learning the planning map's error on the executed jump converges
    plant = AslipExactMap(saturation=True)
    pm = AslipApproxMap(method="improved")
    for upd in (True, "touchdown"):
        kw = dict(terrain=step(1e-6, -0.5), stance_update=upd, band=None)
        ex = run_jumps(plant, AdaptiveApexController(pm), (0.0, 1.0, 1.75), (1.0, 1.75), 12, **kw)
        lit = run_jumps(plant, AdaptiveApexController(pm, learn="target"), (0.0, 1.0, 1.75), (1.0, 1.75), 12, **kw)
        plain = run_jumps(plant, ApexController(pm), (0.0, 1.0, 1.75), (1.0, 1.75), 12, **kw)
        assert len(ex.cost) == 12 and ex.cost[-1] < 0.05 and ex.cost[-1] < plain.cost[-1]
        assert len(lit.cost) < 12  # the literal eqs. 17-18 fail here (a documented finding)


def test_robust_planning_arguments_raise_naming_them():
    pm = AslipApproxMap(method="improved")
    plant = AslipExactMap()
    ctl = ApexController(pm)
    for kw, name in (
        (dict(band=0.5), "band"),
        (dict(band=Band(0.2, 0.2), recourse=(3,)), "recourse"),
        (dict(band=Band(0.2, 0.2), recourse="lc2"), "recourse"),
    ):
        with pytest.raises(ParameterError, match=name):
            ctl.control_for((0.0, 1.5, 1.5), (1.5, 1.5), **kw)
    with pytest.raises(ParameterError, match="band"):
        ApexController(pm, solver="nelder-mead").control_for((0.0, 1.5, 1.5), (1.5, 1.5), band=Band(0.2, 0.2))
    with pytest.raises(ParameterError, match="band"):
        ApexController(AslipExactMap(), solver="lm").control_for((0.0, 1.5, 1.5), (1.5, 1.5), band=Band(0.2, 0.2))
    for kw, name in ((dict(stance_update="both"), "stance_update"), (dict(band="none"), "band")):
        with pytest.raises(ParameterError, match=name):
            run_jumps(plant, ApexController(pm), (0.0, 1.5, 1.5), (1.5, 1.5), 1, terrain=flat(), **kw)
    for kw, name in ((dict(band_slack=-1.0), "band_slack"), (dict(band_slack=math.nan), "band_slack")):
        with pytest.raises(ParameterError, match=name):
            ApexController(pm, **kw)
    with pytest.raises(ParameterError, match="learn"):
        AdaptiveApexController(pm, learn="bias")
    for kw, name in ((dict(below=-0.1, above=0.0), "below"), (dict(below=0.1, above=math.inf), "above")):
        with pytest.raises(ParameterError, match=name):
            Band(**kw)
    with pytest.raises(ParameterError, match="error"):
        flat().__class__([], [0.0], error=-1.0)
    with pytest.raises(ParameterError, match="error"):
        flat().__class__([], [0.0], error=True)
    with pytest.raises(ParameterError, match="below"):
        Band(True, 0.5)
    assert flat().__class__([], [0.0], error=np.int64(1)).error == 1.0
    for kw, name in (
        (dict(control=(1.7, 0.0)), "control"),
        (dict(target=(1.5,)), "target"),
        (dict(ground=math.nan), "ground"),
    ):
        args = dict(apex=(0.0, 1.5, 1.5), control=(1.7, 0.0, 0.0), ground=0.0, target=(1.5, 1.5))
        args.update(kw)
        with pytest.raises(ParameterError, match=name):
            touchdown_replan(pm, args["apex"], args["control"], args["ground"], args["target"])
    # a hard band no plan survives: the plan ignores it and says so
    hard = ApexController(pm, band_slack=math.inf)
    hard.control_for((0.0, 1.2, 1.0), (1.2, 1.0), band=Band(5.0, 0.0))
    assert hard.last_band_ok is False and math.isfinite(hard.last_cost)
    # "auto" gives a band only to a controller that can plan one; a flat run with an explicit band is a terrain run
    nm = run_jumps(
        plant, ApexController(pm, solver="nelder-mead"), (0.0, 1.5, 1.5), (1.5, 1.5), 1, terrain=step(1e-6, -0.2)
    )
    assert len(nm.cost) == 1
    banded = run_jumps(plant, ApexController(pm), (0.0, 1.5, 1.5), (1.5, 1.5), 1, band=Band(0.2, 0.0))
    assert banded.band_ok == [True]


def _fd_rows(u0, N, rng, n_random=12):
    """A base sequence, its 3N one-column perturbations (a Jacobian's rows) and random rows."""
    U = np.repeat(np.asarray(u0, float)[None], 3 * N + 1, axis=0)
    U[1 + np.arange(3 * N), np.arange(3 * N)] += 1e-6
    lo, hi = np.tile([97 * DEG, -0.03, -0.03], N), np.tile([104 * DEG, 0.03, 0.03], N)
    return np.vstack([U, rng.uniform(lo, hi, (n_random, 3 * N))])


@pytest.mark.parametrize("N", [1, 2, 4])
def test_prefix_sharing_rows_equal_full_rollouts_bit_for_bit(N):
    """The planner's rows start a row that shares its first jumps with row 0 from row 0's state: the same numbers."""
    from slipkit.aslip import _planning as planning

    pm = AslipApproxMap(method="improved")
    terr = rough(12.0, seed=2, heights=(0.0, 0.15))
    F = 0.55 + np.cumsum(np.full(12, 0.7))
    rng = np.random.default_rng(N)
    for base in ([100 * DEG, 0.01, -0.01], [96 * DEG, 0.03, 0.0], [125 * DEG, 0.0, 0.0]):  # feasible ... failing
        U = _fd_rows(np.tile(base, N), N, rng)
        # a row that differs from row 0 only after its first jump, and one equal to row 0
        U = np.vstack([U, U[0], np.concatenate([U[0, :3], U[-1, 3:]])])
        for skip in (False, True):
            prob = pm.sequence_problem((0.0, 1.5, 1.4), N, terr, F, -1, skip, 1.4, 0.8, 1.0)
            prob = prob._replace(args=prob.args[:-2] + (pm._recs(len(U)), np.empty((len(U), 4))), max_rows=len(U))
            R, nf = prob.residuals(U)
            R0, nf0, XE0 = pm.sequence_residuals((0.0, 1.5, 1.4), U, N, terr, F, -1, skip, 1.4, 0.8, 1.0)
            assert np.array_equal(R, R0) and np.array_equal(nf, nf0) and np.array_equal(prob.args[-1], XE0)
            # and the rows are the shipped kernel's (one full rollout per row)
            recs = pm._recs(len(U))
            R1, nf1, XE1 = np.empty_like(R), np.empty_like(nf), np.empty((len(U), 4))
            m, only = pm._plan_method()
            planning.foothold_rows(
                0.0, 1.5, 1.4, U, N, pm._P, m, only, terr.edges, terr.heights, F, -1, skip, 1.4,
                math.sqrt(0.8), 1.0, recs, R1, nf1, XE1,
            )  # fmt: skip
            assert np.array_equal(R, R1) and np.array_equal(nf, nf1)
    assert nf.min() < N  # the failing base is exercised


def test_exact_map_planner_is_compiled_and_equals_the_step_batch_rollout():
    """The numeric (exact-map) planner rolls out the exact map's compiled stride: step_batch's numbers bit for bit."""
    plant = AslipExactMap(saturation=True)
    pe = AslipExactMap(saturation=True, track_work=False)
    pl = FootholdPlanner(pe, horizon=2)
    assert pl._compiled and not isinstance(pe, SupportsCompiledPlanning)  # no eq. (16) path: the apex controller's
    F = 0.55 + np.cumsum(np.full(10, 0.7))
    terr = rough(10.0, seed=4, heights=(0.0, 0.15))
    base = FootholdPlanner(AslipApproxMap(method="improved"), horizon=2).plan((0.0, 1.4, 1.2), F).ravel()
    U = _fd_rows(base, 2, np.random.default_rng(3))
    U[-12:] = base + np.random.default_rng(4).uniform(-1, 1, (12, 6)) * np.tile([1 * DEG, 0.005, 0.005], 2)
    U = np.clip(U, np.tile([90 * DEG, -0.05, -0.05], 2), np.tile([135 * DEG, 0.05, 0.05], 2))
    for ter in (flat(), terr):
        Rc, nc = pl.residuals((0.0, 1.4, 1.2), U, F, -1, 1.4, ter)
        XEc = pl.last_ends.copy()
        R, nf, XE = np.empty_like(Rc), np.empty_like(nc), np.empty((len(U), 4))
        Rg, ng = pl._residuals_py(0.0, 1.4, 1.2, U, 2, F, -1, 1.4, ter, R, nf, XE, math.sqrt(0.8), 1.0)  # step_batch
        assert np.array_equal(Rc, Rg) and np.array_equal(nc, ng) and np.array_equal(XEc, XE)
        assert (nc == 2).sum() >= 5
    log = run_footholds(plant, pl, (0.0, 1.4, 1.2), F, 1.4, 3)
    assert len(log.error) == 3 and np.all(log.error[1:] < 0.05)


def test_generic_path_still_plans_on_a_map_without_compiled_rollouts():
    plant = AslipExactMap(saturation=True)
    pl = FootholdPlanner(AslipExactMap(saturation=True, track_work=False), horizon=2)
    pl._compiled = False  # the step_batch rollout (a map without sequence_problem)
    F = 0.55 + np.cumsum(np.full(10, 0.7))
    log = run_footholds(plant, pl, (0.0, 1.4, 1.2), F, 1.4, 3)
    assert len(log.error) == 3 and np.all(log.error[1:] < 0.05)


def _planning_cases(pm, N, n=6):
    """(state, aimed index, warm start) of n consecutive plans of a foothold run on the exact plant."""
    plant = AslipExactMap(saturation=True)
    F = 0.55 + np.cumsum(np.random.default_rng(7).uniform(0.3, 1.0, 30))
    pl = FootholdPlanner(pm, horizon=N)
    log = run_footholds(plant, pl, (0.0, 1.4, 1.0), F, 1.4, n + 1)
    pl.reset()
    out = []
    for k in range(1, n + 1):
        pl.plan(log.apex[k - 1], F, int(log.aimed[k - 2]) if k > 1 else -1, 1.4)
        w = pl._warm
        out.append((log.apex[k], int(log.aimed[k - 1]), np.concatenate([w[3:], w[-3:]])))
    return F, out


@pytest.mark.parametrize("N", [2, 6])
def test_faster_planner_solves_the_same_problem_at_least_as_well(N):
    """The planner's optimiser against the one it replaced, from the same warm starts on the same eq. (19).

    With the earlier settings (ftol 1e-6) the prefix-sharing rows give the earlier plan bit for bit (the same
    residuals).  With the planner's ftol 1e-5 the cost is never more than 1 % or 1 mm² above the earlier
    plan's (the looser ftol stops a crawl at small costs a little earlier; 1 mm² is a twentieth of the square
    of the paper's 0.45 cm error), and over the cases the executed jump's foothold and height are at least as
    close to a converged plan's as the earlier optimiser's (+ 0.1 mm a case).
    """
    from slipkit.aslip import _planning as planning
    from slipkit.control.options import LMOptions
    from slipkit.maps import ResidualProblem

    pm = AslipApproxMap(method="improved")
    F, cases = _planning_cases(pm, N)
    pl = FootholdPlanner(pm, horizon=N)
    box = (pl._LO, pl._W)
    old = LMOptions(30, 1e-6, 1e-10)
    dev_new, dev_old = [], []
    for st, jp, u0 in cases:
        prob = pm.sequence_problem(st, N, flat(), F, jp, False, 1.4, 0.8, 1.0)
        # the earlier problem: the full-rollout rows of the planning kernel, same arguments
        m, only = pm._plan_method()
        a = prob.args
        legacy = ResidualProblem(
            planning.foothold_rows_args,
            (a[0], a[1], a[2], N, pm._P, m, only, a[7], a[8], a[9], a[10], a[11], a[12], a[13], a[14], a[15], a[16]),
            prob.n_res, prob.n_u, prob.max_rows,
        )  # fmt: skip
        R, nf = prob.residuals(u0[None])
        c0 = float(R[0] @ R[0])
        u_old, c_old, _ = kernels.solve_box(legacy, u0, c0, box, old)
        u_same, c_same, _ = kernels.solve_box(prob, u0, c0, box, old)
        assert np.array_equal(u_old, u_same) and c_old == c_same
        u_new, c_new, _ = kernels.solve_box(prob, u0, c0, box, pl.lm)
        assert c_new <= c_old + max(0.01 * c_old, 1e-6)
        # a converged reference (many iterations, tight tolerance) for the executed control
        u_ref, c_ref, _ = kernels.solve_box(prob, u0, c0, box, LMOptions(2000, 1e-12, 1e-14))
        assert c_ref <= min(c_new, c_old) + 1e-15
        # the executed jump's foothold distance and weighted height (ℓ_c2 itself is nearly free: the cost is flat in
        # it where the rate limit holds the actuator, so its value is not a measure)
        Rs, _ = prob.residuals(np.vstack([u_new, u_old, u_ref]))
        dev_new.append(np.abs(Rs[0, [0, N]] - Rs[2, [0, N]]))
        dev_old.append(np.abs(Rs[1, [0, N]] - Rs[2, [0, N]]))
    # over the cases (one case alone may go either way by a fraction of a millimetre)
    assert np.sum(dev_new) <= np.sum(dev_old) + 1e-4 * len(cases), (dev_new, dev_old)
