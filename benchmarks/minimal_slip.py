"""A minimal hand-written passive-SLIP stance kernel: the floor the exact map is measured against.

Four states (ℓ, ℓ̇, θ, θ̇), one guard (take-off, ℓ = ℓ0 upward), the same compiled DOP853
(``slipkit.integrate.make_integrator``), no max step, no other failure checks, no
outputs but the next apex.  This is what a careful user would write by hand for one
case; ``bench_driver.py`` compares the library's passive map with it at the same rtol.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from slipkit.integrate import make_integrator


@njit(cache=True)
def _rhs(t, z, a, out):
    M, ell0, k, g = a
    out[0] = z[1]
    out[1] = -(k / M) * (z[0] - ell0) - g * math.sin(z[2]) + z[0] * z[3] * z[3]
    out[2] = z[3]
    out[3] = -2.0 * z[1] * z[3] / z[0] - g * math.cos(z[2]) / z[0]


@njit(cache=True)
def _ev(t, z, a, out):
    out[0] = z[0] - a[1]


_INT = make_integrator(_rhs, _ev)
_DIRS = np.array([1])


@njit(cache=True)
def jump(x, y, dx, th, M, ell0, k, g, rtol, atol):
    y_td = ell0 * math.sin(th)
    tf = math.sqrt(2.0 * (y - y_td) / g)
    dy = -g * tf
    xr = ell0 * math.cos(th)
    z0 = np.array([ell0, (xr * dx + y_td * dy) / ell0, th, (xr * dy - y_td * dx) / (ell0 * ell0)])
    w = math.sqrt(k / M)
    code, t, z, ev, ns, hn = _INT.integrate(
        1, _DIRS, 0.0, z0, 8.0 * math.pi / w, (M, ell0, k, g), rtol, atol, 0.2 / w, 100000
    )
    c, s = math.cos(z[2]), math.sin(z[2])
    vx = z[1] * c - z[0] * z[3] * s
    vy = z[1] * s + z[0] * z[3] * c
    return x + dx * tf - xr + z[0] * c + vx * vy / g, z[0] * s + vy * vy / (2.0 * g), vx


@njit(cache=True, parallel=True)
def jumps(S, U, M, ell0, k, g, rtol, atol):
    out = np.empty((S.shape[0], 3))
    for i in prange(S.shape[0]):
        a, b, c = jump(S[i, 0], S[i, 1], S[i, 2], U[i, 0], M, ell0, k, g, rtol, atol)
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
    return out
