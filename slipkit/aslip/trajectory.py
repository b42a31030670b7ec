"""Time series of one active-SLIP jump (for plots and animation)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..maps import StepStatus
from . import _approx as KA
from . import _kernels as K
from .maps import AslipApproxMap, AslipExactMap, AslipStep, YuLiCaiMap

__all__ = ["AslipTrajectory", "trajectory"]


@dataclass(frozen=True)
class AslipTrajectory:
    """One jump sampled in time; ``t`` from the starting apex.  Flight rows have ℓ = ℓ0, force 0."""

    t: np.ndarray            #: time from the apex [s]
    x: np.ndarray            #: body x [m]
    y: np.ndarray            #: body y [m]
    ell: np.ndarray          #: leg length [m]
    theta: np.ndarray        #: leg angle [rad]
    l_act: np.ndarray        #: actuator length ℓ_act [m]
    l_c: np.ndarray          #: ℓ_c part of the actuator [m]
    spring_force: np.ndarray  #: k (ℓ0 + ℓ_act - ℓ) [N], > 0 pushing
    phase: np.ndarray        #: 0 descent, 1 stance, 2 ascent
    step: AslipStep          #: the jump's events and next apex


def trajectory(map_: AslipExactMap | AslipApproxMap, apex, control, n: int = 200) -> AslipTrajectory:
    """Sample one jump of ``map_`` (exact, or an approximate PFL map).

    Parameters
    ----------
    map_ : AslipExactMap or AslipApproxMap
        The map whose jump to sample.
    apex : tuple of float
        Starting apex (x, y, ẋ).
    control : tuple of float
        (θ_TD, ℓ_c1, ℓ_c2).
    n : int, optional
        Samples per phase.

    Raises
    ------
    ValueError
        If the jump fails, or for the Yu–Li–Cai map (no stance trajectory is kept).
    """
    if isinstance(map_, YuLiCaiMap):
        raise ValueError("trajectory() needs an AslipExactMap or an AslipApproxMap")
    st = map_.step(apex, control)
    if st.status is not StepStatus.OK:
        raise ValueError(f"the jump fails: {st.status.name} ({st.status.message})")
    p = map_.params
    s, u = map_._validate(apex, control)
    ts = np.linspace(0.0, st.t_takeoff, n)
    if map_.is_exact:
        o = K.stance_samples(s[0], s[1], s[2], u[0], u[1], u[2], map_._P, map_._act, map_._sat,
                             map_.fast, map_.track_work, map_.rtol, map_.atol, ts, map_._nz)
    else:
        o = KA.approx_samples(s[0], s[1], s[2], u[0], u[1], u[2], map_._P, map_._m, map_._only, ts)
    l, th, la, lc = (o[:, K.O_SL].copy(), o[:, K.O_STH].copy(), o[:, K.O_SLA].copy(), o[:, K.O_SLC].copy())
    # samples at (or, by round-off, after) take-off: the run ended at take-off before reaching them
    done = o[:, K.O_STATUS] != K.SAMPLED
    for i in np.flatnonzero(done):
        l[i], th[i] = o[i, K.O_LTO], o[i, K.O_THTO]
        la[i] = l[i] - p.ell0          # the spring is at rest at take-off
        lc[i] = lc[i - 1] if i > 0 else 0.0
    g = p.g
    t_d = np.linspace(0.0, st.t_touchdown, n, endpoint=False)
    x_to, y_to, dx_to, dy_to = st.takeoff
    t_a = np.linspace(0.0, dy_to / g, n + 1)[1:]
    xs = np.concatenate([s[0] + s[2] * t_d, st.foot_x + l * np.cos(th), x_to + dx_to * t_a])
    ys = np.concatenate([s[1] - 0.5 * g * t_d ** 2, l * np.sin(th), y_to + dy_to * t_a - 0.5 * g * t_a ** 2])
    zeros = np.zeros(n)
    ell = np.concatenate([np.full(n, p.ell0), l, np.full(n, p.ell0)])
    theta = np.concatenate([np.full(n, u[0]), th, np.full(n, st.theta_takeoff)])
    l_act = np.concatenate([np.full(n, st.l_nl_td if map_.actuation != "none" else 0.0), la, zeros])
    l_c = np.concatenate([zeros, lc, zeros])
    force = p.k * (p.ell0 + l_act - ell)
    force[2 * n:] = 0.0
    force[:n] = p.k * l_act[:n]      # pre-load held in flight
    return AslipTrajectory(t=np.concatenate([t_d, st.t_touchdown + ts, st.t_touchdown + st.t_takeoff + t_a]),
                           x=xs, y=ys, ell=ell, theta=theta, l_act=l_act, l_c=l_c, spring_force=force,
                           phase=np.concatenate([np.zeros(n, int), np.ones(n, int), np.full(n, 2)]), step=st)
