"""Symmetric stances: the touchdown angle that puts the leg vertical at the bottom."""

from __future__ import annotations

import math

import numpy as np

from .maps import AslipMapBase

__all__ = ["symmetric_touchdown_angle"]


def symmetric_touchdown_angle(
    map_: AslipMapBase,
    apex: np.ndarray,
    lo: float = math.radians(90.0),
    hi: float = math.radians(150.0),
    iters: int = 40,
) -> np.ma.MaskedArray:
    """θ_TD per apex row such that θ(t_bottom) = π/2 (a symmetric stance), by a batched Illinois iteration.

    With the leg length symmetric about the bottom (passive SLIP, or PFL with ℓ_c ≡ 0)
    θ(t_bottom) = π/2 makes the whole stance symmetric (θ_TO = π - θ_TD).  θ(t_bottom)
    increases with θ_TD; rows with no sign change in [lo, hi] (or whose stance fails
    before the bottom at both ends) are masked.  All rows advance together, one
    ``step_batch`` (over the rows not yet converged) per iteration of a batched
    Illinois (regula falsi) iteration; a row stops when it has ``|θ_b - π/2| <= 1e-10`` (the integration tolerance).

    Parameters
    ----------
    map_ : AslipMapBase
        Map used to evaluate θ at the bottom (exact or approximate).
    apex : ndarray
        (N, 3) apex states.
    lo, hi : float
        Bracket of touchdown angles [rad].
    iters : int
        Maximum iterations.
    """
    S = np.asarray(apex, dtype=float).reshape(-1, 3)
    n = S.shape[0]

    def g(th: np.ndarray, rows: np.ndarray) -> np.ndarray:
        b = map_.step_batch(S[rows], np.column_stack([th, np.zeros(len(rows)), np.zeros(len(rows))]))
        tb = b.theta_bottom
        return np.where(np.ma.getmaskarray(tb), np.inf, tb.filled(0.0) - math.pi / 2)  # no bottom: leg too steep

    allr = np.arange(n)
    a = np.full(n, lo)
    c = np.full(n, hi)
    ga, gc = g(a, allr), g(c, allr)
    ok = (ga < 0) & (gc > 0)
    ga = np.where(ok, ga, -1.0)
    gc = np.where(ok, gc, 1.0)
    side = np.zeros(n)
    th = 0.5 * (a + c)
    active = np.flatnonzero(ok)
    for _ in range(iters):
        if active.size == 0:
            break
        A_, C_, GA, GC = a[active], c[active], ga[active], gc[active]
        # Illinois (regula falsi with halving); bisection while the upper end has no bottom (g = inf)
        fin = np.isfinite(GC)
        m = np.where(fin, (A_ * GC - C_ * GA) / np.where(fin, GC - GA, 1.0), 0.5 * (A_ + C_))
        m = np.where((m > A_) & (m < C_), m, 0.5 * (A_ + C_))
        gm = g(m, active)
        th[active] = m
        right = gm > 0
        sd = side[active]
        c[active] = np.where(right, m, C_)
        a[active] = np.where(right, A_, m)
        gc_new = np.where(right, gm, GC)
        ga_new = np.where(right, GA, gm)
        ga[active] = np.where(right & (sd == 1), 0.5 * ga_new, ga_new)
        gc[active] = np.where(~right & (sd == -1), 0.5 * gc_new, gc_new)
        side[active] = np.where(right, 1, -1)
        done = (np.abs(gm) <= 1e-10) | (c[active] - a[active] <= 1e-12)
        active = active[~done]
    return np.ma.MaskedArray(np.where(ok, th, 0.0), mask=~ok)
