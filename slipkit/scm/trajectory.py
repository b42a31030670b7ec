"""Time series of one SLIP-SCM stride (paper Fig. 2)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..maps import StepStatus
from . import _kernels as K
from .maps import ScmApproxMap, ScmExactMap, ScmStep

__all__ = ["trajectory", "ScmTrajectory"]


@dataclass(frozen=True)
class ScmTrajectory:
    """One stride sampled in time.  ``t`` runs from the starting apex (t = 0)."""

    t: np.ndarray         #: time from the starting apex [s]
    y: np.ndarray         #: body height [m]
    ydot: np.ndarray      #: vertical velocity [m/s]
    theta: np.ndarray     #: crank angle [rad]
    phase: np.ndarray     #: 0 descent, 1 stance, 2 ascent
    step: ScmStep         #: the stride's events and next apex


def trajectory(map_: ScmExactMap | ScmApproxMap, y_apex: float, theta2: float,
               n: int = 400) -> ScmTrajectory:
    """Sample one stride of ``map_`` from ``y_apex`` with crank target ``theta2``.

    The crank angle is θ1 in the descent; in stance it follows the map's model
    (exact: moves at |ω| and locks; approximate: jumps to θ2 at touchdown);
    after lift-off it is shown at its locked value (the massless leg is reset
    to θ1 before the next touchdown).

    Parameters
    ----------
    map_ : ScmExactMap or ScmApproxMap
        The map whose stride to sample.
    y_apex : float
        Starting apex height [m].
    theta2 : float
        Crank target [rad].
    n : int, optional
        Number of samples in each of the three phases.

    Raises
    ------
    ValueError
        If the stride does not complete (its status is not OK).
    """
    st = map_.step(y_apex, theta2)
    if st.status is not StepStatus.OK:
        raise ValueError(f"the stride fails: {st.status.name} ({st.status.message})")
    p = map_.params
    P = p._kernel_args()
    y_td = p.y_touchdown
    v_td = -p.g * st.t_touchdown
    # descent
    t_d = np.linspace(0.0, st.t_touchdown, n, endpoint=False)
    y_d = y_apex - 0.5 * p.g * t_d ** 2
    v_d = -p.g * t_d
    th_d = np.full(n, p.theta1)
    # stance
    ts = np.linspace(0.0, st.t_liftoff, n)
    if map_.is_exact:
        om = math.copysign(p.omega, theta2 - p.theta1)
        t1 = st.t_bottom if not st.crank_reached else abs(theta2 - p.theta1) / p.omega
        t1 = min(t1, st.t_liftoff)
        closed = p.l1 == p.l2 and not getattr(map_, "_method", 0) == K.EXACT_NUMERIC
        z1 = K.phase1_samples(np.concatenate([ts[ts < t1], [t1]]), y_td, v_td, om, P, closed,
                              map_.rtol, map_.atol)
        y1, v1 = z1[-1]
        z2 = K.phase2_samples(ts[ts >= t1] - t1, y1, v1, p.r(st.theta_lock), P)
        z = np.vstack([z1[:-1], z2])
        th_s = np.where(ts < t1, p.theta1 + om * ts, st.theta_lock)
    else:
        z = K.phase2_samples(ts, y_td, v_td, p.r(theta2), P)
        th_s = np.full(n, theta2)
    # ascent
    t_flight_up = st.v_liftoff / p.g
    t_a = np.linspace(0.0, t_flight_up, n + 1)[1:]
    y_a = st.y_liftoff + st.v_liftoff * t_a - 0.5 * p.g * t_a ** 2
    v_a = st.v_liftoff - p.g * t_a
    t_all = np.concatenate([t_d, st.t_touchdown + ts, st.t_touchdown + st.t_liftoff + t_a])
    return ScmTrajectory(
        t=t_all, y=np.concatenate([y_d, z[:, 0], y_a]), ydot=np.concatenate([v_d, z[:, 1], v_a]),
        theta=np.concatenate([th_d, th_s, np.full(n, st.theta_lock)]),
        phase=np.concatenate([np.zeros(n, int), np.ones(n, int), np.full(n, 2)]), step=st)
