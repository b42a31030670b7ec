"""Trajectories come from the step's own run: they end where the step says, in every dispatch branch."""

import math

import numpy as np
import pytest

from slipkit.aslip import AslipApproxMap, AslipExactMap, AslipParams, SensorNoise
from slipkit.aslip import trajectory as aslip_trajectory
from slipkit.scm import ScmApproxMap, ScmExactMap, ScmParams
from slipkit.scm import trajectory as scm_trajectory

DEG = math.pi / 180
P20 = AslipParams.from_gamma(20)
ASLIP_BRANCHES = {
    "pfl closed-form leg": AslipExactMap(P20),
    "pfl full state": AslipExactMap(P20, fast=False),
    "pfl_only": AslipExactMap(P20, actuation="pfl_only"),
    "passive": AslipExactMap(P20, actuation="none"),
    "saturated": AslipExactMap(P20, saturation=True),
    "sensor noise": AslipExactMap(P20, sensor_noise=SensorNoise(seed=3)),
    "no work tracking": AslipExactMap(P20, track_work=False),
    "approx paper": AslipApproxMap(P20),
    "approx improved": AslipApproxMap(P20, method="improved"),
}


@pytest.mark.parametrize("branch", sorted(ASLIP_BRANCHES))
def test_aslip_trajectory_matches_its_step(branch):
    m = ASLIP_BRANCHES[branch]
    apex, ctl = (0.3, 1.4, 2.0), (103 * DEG, 0.03, -0.02)
    tr = aslip_trajectory(m, apex, ctl, n=60)
    s = tr.step
    assert s == m.step(apex, ctl)  # the recorded run is the step
    st = tr.phase == 1
    # touchdown: the first stance sample is the foot at ℓ0, θ_TD
    assert tr.x[st][0] == pytest.approx(s.foot_x + P20.ell0 * math.cos(ctl[0]), abs=1e-9)
    assert tr.y[st][0] == pytest.approx(P20.ell0 * math.sin(ctl[0]), abs=1e-9)
    # take-off: the last stance sample is the take-off state
    assert tr.x[st][-1] == pytest.approx(s.takeoff[0], abs=1e-9)
    assert tr.y[st][-1] == pytest.approx(s.takeoff[1], abs=1e-9)
    assert tr.theta[st][-1] == pytest.approx(s.theta_takeoff, abs=1e-9)
    # the next apex
    assert (tr.x[-1], tr.y[-1]) == pytest.approx((s.apex.x, s.apex.y), abs=1e-9)
    assert tr.t[-1] == pytest.approx(s.t_touchdown + s.t_takeoff + s.takeoff[3] / P20.g, abs=1e-12)
    assert np.all(np.diff(tr.t) >= 0)
    # continuity of the body path
    assert np.max(np.abs(np.diff(tr.y))) < 0.05 and np.max(np.abs(np.diff(tr.x))) < 0.05


SCM_BRANCHES = {
    "closed form (l1 = l2)": ScmExactMap(ScmParams()),
    "numeric (forced)": ScmExactMap(ScmParams(), numeric=True),
    "numeric (l1 != l2)": ScmExactMap(ScmParams(l1=0.08)),
    "resonance (d = 0, omega = w0)": ScmExactMap(ScmParams(d=0.0, omega=math.sqrt(2500.0 / 3.0))),
    "retracting crank": ScmExactMap(ScmParams()),
    "approximate": ScmApproxMap(ScmParams()),
}


@pytest.mark.parametrize("branch", sorted(SCM_BRANCHES))
def test_scm_trajectory_matches_its_step(branch):
    m = SCM_BRANCHES[branch]
    th2 = 48 * DEG if branch == "retracting crank" else 24 * DEG
    tr = scm_trajectory(m, 0.6, th2, n=80)
    s = tr.step
    assert s == m.step(0.6, th2)
    st = tr.phase == 1
    assert tr.y[st][0] == pytest.approx(m.params.y_touchdown, abs=1e-12)
    assert tr.y[st][-1] == pytest.approx(s.y_liftoff, abs=1e-9)
    assert tr.ydot[st][-1] == pytest.approx(s.v_liftoff, abs=1e-8)
    assert tr.theta[st][-1] == pytest.approx(s.theta_lock, abs=1e-12)
    assert tr.y[-1] == pytest.approx(s.apex, abs=1e-9)
    assert abs(tr.ydot[-1]) < 1e-9
