"""Symmetric stances: the touchdown angle that puts the leg vertical at the bottom."""
from __future__ import annotations

import math

import numpy as np

from .maps import AslipMapBase

__all__ = ["symmetric_touchdown_angle"]


def symmetric_touchdown_angle(map_: AslipMapBase, apex: np.ndarray, lo: float = math.radians(90.0),
                              hi: float = math.radians(150.0), iters: int = 60) -> np.ma.MaskedArray:
    """θ_TD per apex row such that θ(t_bottom) = π/2 (a symmetric stance), by batched bisection.

    With the leg length symmetric about the bottom (passive SLIP, or PFL with ℓ_c ≡ 0)
    θ(t_bottom) = π/2 makes the whole stance symmetric (θ_TO = π - θ_TD).  θ(t_bottom)
    increases with θ_TD; rows with no sign change in [lo, hi] (or whose stance fails
    before the bottom at both ends) are masked.  All rows advance together, one
    ``step_batch`` per iteration.

    Parameters
    ----------
    map_ : AslipMapBase
        Map used to evaluate θ at the bottom (exact or approximate).
    apex : ndarray
        (N, 3) apex states.
    lo, hi : float
        Bracket of touchdown angles [rad].
    iters : int
        Bisection iterations (60 reaches double precision).
    """
    S = np.asarray(apex, dtype=float).reshape(-1, 3)
    n = S.shape[0]

    def g(th):
        b = map_.step_batch(S, np.column_stack([th, np.zeros(n), np.zeros(n)]))
        tb = b.theta_bottom
        val = np.where(np.ma.getmaskarray(tb), np.inf, tb.filled(0.0) - math.pi / 2)  # no bottom: leg too steep
        return val
    a = np.full(n, lo)
    c = np.full(n, hi)
    ga, gc = g(a), g(c)
    ok = (ga < 0) & (gc > 0)
    for _ in range(iters):
        m = 0.5 * (a + c)
        gm = g(m)
        left = gm > 0
        c = np.where(left, m, c)
        a = np.where(left, a, m)
    th = 0.5 * (a + c)
    return np.ma.MaskedArray(np.where(ok, th, 0.0), mask=~ok)
