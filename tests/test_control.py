"""Controllers: bounds and scales from the model, feasible beats failing, anti-windup, target checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from slipkit import ParameterError
from slipkit.aslip import AslipApproxMap, AslipExactMap, AslipParams
from slipkit.control import (
    AdaptiveApexController,
    AdaptiveDeadbeatController,
    ApexController,
    DeadbeatController,
    run_jumps,
    run_strides,
)
from slipkit.control.apex import FAIL_COST
from slipkit.maps import StepStatus, SupportsTracking
from slipkit.scm import ScmApproxMap, ScmExactMap

P20 = AslipParams.from_gamma(20)
START = (0.0, 1.4, 2.0)


@pytest.fixture(scope="module")
def planner() -> AslipApproxMap:
    return AslipApproxMap(P20, method="improved")


# ---------------------------------------------------------------- bounds and scales come from the model
class _NarrowApprox(AslipApproxMap):
    """An active-SLIP planning map with its own planning box and cost scales."""

    def control_bounds(self):
        return np.array([math.radians(95.0), -0.02, -0.03]), np.array([math.radians(120.0), 0.02, 0.03])

    @property
    def tracked_scales(self):
        return np.array([2.0, 0.5])


class _NarrowScm(ScmApproxMap):
    def control_bounds(self):
        return np.array([math.radians(20.0)]), np.array([math.radians(40.0)])


def test_apex_controller_takes_its_box_and_scales_from_the_map(planner):
    ctl = ApexController(planner)
    lo, hi = planner.control_bounds()
    assert ctl.bounds == [(lo[i], hi[i]) for i in range(3)]
    assert ctl.bounds[0] == (math.radians(90.0), math.radians(135.0))
    assert ctl.bounds[1] == (-P20.lc_max, P20.lc_max) == ctl.bounds[2]
    np.testing.assert_array_equal(ctl.scales, planner.tracked_scales)
    narrow = ApexController(_NarrowApprox(P20, method="improved"))
    assert narrow.bounds == [(math.radians(95.0), math.radians(120.0)), (-0.02, 0.02), (-0.03, 0.03)]
    np.testing.assert_array_equal(narrow.scales, [2.0, 0.5])
    assert np.all(narrow._grid.min(axis=0) == [math.radians(95.0), -0.02, -0.03])
    # an explicit θ_TD box still wins over the map's
    wide = ApexController(planner, theta_bounds=(math.radians(80.0), math.radians(140.0)))
    assert wide.bounds[0] == (math.radians(80.0), math.radians(140.0)) and wide.bounds[1] == ctl.bounds[1]
    with pytest.raises(ParameterError, match="theta_bounds"):
        ApexController(planner, theta_bounds=(2.0, 1.0))


def test_deadbeat_controller_takes_its_default_bounds_from_the_map():
    assert DeadbeatController(ScmApproxMap()).bounds == (math.radians(15.0), math.radians(45.0))
    assert DeadbeatController(_NarrowScm()).bounds == (math.radians(20.0), math.radians(40.0))
    assert AdaptiveDeadbeatController(_NarrowScm()).bounds == (math.radians(20.0), math.radians(40.0))
    assert DeadbeatController(_NarrowScm(), bounds=(0.3, 0.6)).bounds == (0.3, 0.6)  # explicit bounds win
    with pytest.raises(ParameterError, match="one control"):
        DeadbeatController(AslipApproxMap(P20))


def test_a_map_without_the_tracking_protocol_is_refused():
    class Bare:
        params = P20

    assert not isinstance(Bare(), SupportsTracking)
    for cls in (ApexController, AdaptiveApexController, DeadbeatController):
        with pytest.raises(ParameterError, match="SupportsTracking"):
            cls(Bare())


class _PlainBatch:
    """A batch with only ``status``, ``ok`` and raw rows: no masked arrays to read."""

    def __init__(self, status, raw):
        self.status, self.raw = status, raw

    @property
    def ok(self):
        return self.status == 0


class _ProtocolOnly:
    """Wraps a map; its batches can be read only through ``tracked`` (what the lean path uses)."""

    def __init__(self, inner):
        self.inner, self.calls = inner, 0

    def step_batch(self, states, controls):
        self.calls += 1
        b = self.inner.step_batch(states, controls)
        return _PlainBatch(np.asarray(b.status), self.inner.tracked(b))

    def control_bounds(self):
        return self.inner.control_bounds()

    def tracked(self, batch):
        return batch.raw

    def tracked_state(self, state):
        return self.inner.tracked_state(state)

    @property
    def tracked_scales(self):
        return self.inner.tracked_scales


def test_apex_controller_plans_through_the_protocol_only(planner):
    wrapped = _ProtocolOnly(planner)
    u = ApexController(wrapped).control_for(START, (1.45, 2.1))
    assert wrapped.calls > 10  # the scan, then one call per Nelder–Mead point
    np.testing.assert_array_equal(u, ApexController(planner, solver="nelder-mead").control_for(START, (1.45, 2.1)))


def test_deadbeat_controller_plans_through_the_protocol_only():
    m = ScmApproxMap()
    wrapped = _ProtocolOnly(m)
    wrapped.step = m.step  # brentq refines on the scalar map
    th = DeadbeatController(wrapped).control_for(0.6, 0.62)
    assert th == DeadbeatController(m).control_for(0.6, 0.62)


# ---------------------------------------------------------------- a feasible control beats a failing one
def test_apex_controller_prefers_a_feasible_control_when_the_target_is_out_of_reach(planner):
    ctl = ApexController(planner)
    target = (1.4, 15.0)  # 13 m/s faster in one jump: out of reach
    u = ctl.control_for(START, target)
    s = planner.step(START, u)
    assert s.ok, s.status  # the planned jump succeeds on the planner
    assert not np.allclose(u, ctl._centre)  # (it used to return the failing box centre)
    assert ctl.last_reachable is False
    # every feasible control costs more than FAIL_COST here: the cost is the distance to the reachable set
    assert FAIL_COST < ctl.last_cost < 2 * FAIL_COST
    assert ctl.last_cost == pytest.approx(100 * math.hypot(s.apex[1] - 1.4, s.apex[2] - 15.0), rel=1e-12)


def test_apex_controller_reports_a_reachable_target(planner):
    ctl = ApexController(planner)
    u = ctl.control_for(START, (1.45, 2.1))
    assert ctl.last_reachable is True and 0.0 <= ctl.last_cost <= ctl.reach_tol
    s = planner.step(START, u)
    assert 100 * math.hypot(s.apex[1] - 1.45, s.apex[2] - 2.1) == pytest.approx(ctl.last_cost, abs=1e-12)
    # a target beyond one jump but close to it: not reachable, small finite cost
    ctl.control_for(START, (1.4, 4.0))
    assert ctl.last_reachable is False and ctl.reach_tol < ctl.last_cost < FAIL_COST


def test_apex_controller_flags_a_plan_that_can_only_fail(planner):
    # from an apex below touchdown height every jump fails: the plan says so instead of a cost
    ctl = ApexController(planner)
    ctl.control_for((0.0, 0.5, 2.0), (1.4, 2.0))
    assert ctl.last_cost == math.inf and ctl.last_reachable is False


# ---------------------------------------------------------------- adaptive control: no windup
class _Recording(AdaptiveApexController):
    """Records the commanded target of every plan."""

    def __init__(self, m, learn="target"):
        super().__init__(m, learn=learn)
        self.history = []

    def control_for(self, state, target, **kw):
        u = super().control_for(state, target, **kw)
        self.history.append(self.commanded)
        return u


@pytest.mark.parametrize("saturation", [False, True], ids=["ideal-plant", "saturated-plant"])
def test_adaptive_apex_controller_does_not_wind_up_on_a_far_goal(planner, saturation):
    # (1.4, 2.0) -> (2.2, 3.5) takes several jumps; the adaptation used to integrate that transient
    # (commanded target up to (4.2, 4.3)) and end in SPRING_BOTTOM_OUT after 10-11 jumps, while the
    # plain controller holds the goal with the planner's ~6 % bias
    plant = AslipExactMap(P20, saturation=saturation)
    ctl = _Recording(planner)
    goal = (2.2, 3.5)
    log = run_jumps(plant, ctl, START, goal, 14)
    assert len(log.cost) == 14 and all(s is StepStatus.OK for s in log.status), log.status[-1]
    first = log.reachable.index(True)
    assert first >= 3  # the first jumps cannot reach the goal ...
    assert ctl.history[: first + 1] == [goal] * (first + 1)  # ... and the commanded target waits for them
    assert max(log.cost[-5:]) < 1.0  # then the adaptation removes the planner's bias
    assert np.all(np.abs(np.subtract(ctl.commanded, goal)) < 0.3)  # a bias correction, not a windup


@pytest.mark.parametrize("saturation", [False, True], ids=["ideal-plant", "saturated-plant"])
def test_adaptive_learning_on_the_executed_control_does_not_wind_up(planner, saturation):
    # the default form learns the planning map's error on each executed jump: during the transient the
    # commanded target moves by that error only (a bias estimate), never by the distance to the goal
    plant = AslipExactMap(P20, saturation=saturation)
    ctl = _Recording(planner, learn="executed")
    goal = (2.2, 3.5)
    log = run_jumps(plant, ctl, START, goal, 14)
    assert len(log.cost) == 14 and all(s is StepStatus.OK for s in log.status), log.status[-1]
    assert max(log.cost[-5:]) < 1.0
    assert np.all(np.abs(np.subtract(ctl.history, goal)) < 0.3)
    # the bias estimate is the map's error: the commanded target is the goal minus it
    assert ctl.commanded == pytest.approx(tuple(g - b for g, b in zip(goal, ctl.bias)), abs=1e-12)


def test_adaptive_apex_controller_holds_the_commanded_target_while_unreachable(planner):
    goal = (2.2, 3.5)
    ctl = AdaptiveApexController(planner, learn="target")
    ctl.control_for((0.0, 2.2, 3.5), goal)  # holding the goal is reachable: the paper's update
    assert ctl.last_reachable is True
    ctl.observe(None, None, (2.0, 2.1, 3.3))
    assert ctl.commanded == pytest.approx((2.2 + 0.8 * 0.1, 3.5 + 0.8 * 0.2), abs=1e-12)
    c = ctl.commanded
    ctl.control_for(START, goal)  # from (1.4, 2.0) the goal is out of reach
    assert ctl.last_reachable is False and ctl.commanded == c
    ctl.observe(None, None, (2.0, 1.3, 3.1))  # fell short in both: the update would push outward
    assert ctl.commanded == c
    ctl.observe(None, None, (2.0, 2.3, 3.2))  # y overshot: y moves back toward the goal, ẋ waits
    assert ctl.commanded == pytest.approx((c[0] - 0.8 * 0.1, c[1]), abs=1e-12)


# ---------------------------------------------------------------- targets and starts are checked up front
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_apex_controllers_reject_a_non_finite_target(planner, bad):
    for ctl in (ApexController(planner), AdaptiveApexController(planner)):
        with pytest.raises(ParameterError, match=r"target\[1\]"):
            ctl.control_for(START, (1.4, bad))
    with pytest.raises(ParameterError, match="target"):
        ApexController(planner).control_for(START, (1.4,))
    with pytest.raises(ParameterError, match=r"state\[1\]"):
        ApexController(planner).control_for((0.0, bad, 2.0), (1.4, 2.0))


class _Counting(ApexController):
    def __init__(self, m):
        super().__init__(m)
        self.calls = 0

    def control_for(self, state, target):
        self.calls += 1
        return super().control_for(state, target)


def test_run_jumps_checks_its_inputs_before_the_first_jump(planner):
    plant = AslipExactMap(P20)
    ctl = _Counting(planner)
    for kw, name in (
        (dict(target=(math.nan, 2.0)), r"target\[0\]"),
        (dict(start=(0.0, 1.4, math.inf)), r"start\[2\]"),
        (dict(n=2.5), "n = "),
        (dict(n=-1), "n = "),
    ):
        args = dict(start=START, target=(1.4, 2.0), n=2) | kw
        with pytest.raises(ParameterError, match=name):
            run_jumps(plant, ctl, **args)
    assert ctl.calls == 0


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_deadbeat_rejects_a_non_finite_target_before_running(bad):
    ctl = DeadbeatController(ScmApproxMap())
    with pytest.raises(ParameterError, match="target"):
        ctl.control_for(0.6, bad)
    with pytest.raises(ParameterError, match="state"):
        ctl.control_for(bad, 0.6)
    seen = []

    class Spy(DeadbeatController):
        def control_for(self, state, target):
            seen.append(target)
            return super().control_for(state, target)

    with pytest.raises(ParameterError, match=r"targets\[2\]"):
        run_strides(ScmExactMap(), Spy(ScmApproxMap()), 0.6, [0.62, 0.61, bad, 0.6])
    with pytest.raises(ParameterError, match="start"):
        run_strides(ScmExactMap(), Spy(ScmApproxMap()), bad, [0.62])
    with pytest.raises(ParameterError, match="targets"):
        run_strides(ScmExactMap(), Spy(ScmApproxMap()), 0.6, [[0.62, 0.6]])
    assert seen == []  # nothing ran: no half-finished log is lost
    log = run_strides(ScmExactMap(), ctl, 0.6, [0.62, 0.61])
    assert len(log.controls) == 2 and all(s is StepStatus.OK for s in log.status)


def test_the_apex_controllers_run_on_any_tracking_map():
    """Bounds, outputs and scales come from the model: the one-step and adaptive controllers run on SLIP-SCM."""
    from slipkit.scm import ScmApproxMap, ScmExactMap

    ctl = ApexController(ScmApproxMap())
    u = ctl.control_for(0.6, 0.62)
    assert ctl.last_reachable and ScmApproxMap().step(0.6, float(u[0])).apex == pytest.approx(0.62, abs=1e-7)
    log = run_jumps(ScmExactMap(), AdaptiveApexController(ScmApproxMap()), 0.6, (0.62,), 8)
    assert len(log.cost) == 8 and log.cost[-1] < 0.1 * log.cost[0]  # the adaptation removes f̂'s bias


@pytest.mark.parametrize("method", ["improved", "paper"])
def test_planning_rows_sharing_the_stance_before_the_bottom_equal_one_jump_per_row(method):
    # the scan shares the fall and the compression among rows of one (θ_TD, ℓ_c1): bitwise the per-row jumps
    from slipkit.aslip import _planning as planning_

    pm = AslipApproxMap(method=method)
    ctl = ApexController(pm)
    G = ctl._grid
    m, only = pm._plan_method()
    rng = np.random.default_rng(7)
    n_ok = 0
    for _ in range(6):
        y, dx, h = rng.uniform(1.1, 2.4), rng.uniform(0.6, 2.8), rng.uniform(-0.2, 0.2)
        R1, ok1 = np.empty((len(G), 2)), np.empty(len(G), dtype=np.int64)
        R2, ok2 = np.empty((len(G), 2)), np.empty(len(G), dtype=np.int64)
        planning_.apex_rows(0.0, y, dx, h, G, pm._P, m, only, 1.5, 1.5, 1.0, 1.0, pm._recs(len(G)), R1, ok1)
        args = (0.0, y, dx, h, np.zeros(0), np.zeros((0, 3)), pm._P, m, only, 1.5, 1.5, 1.0, 1.0, pm._recs(len(G)))
        planning_.apex_rows_args(G, args, R2, ok2)
        assert np.array_equal(ok1, ok2) and np.array_equal(R1, R2)
        n_ok += int(ok1.sum())
    assert 0 < n_ok < 6 * len(G)  # both successes and failures are covered
