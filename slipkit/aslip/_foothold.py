"""Compiled eq. (19) rollouts of the active SLIP for the foothold planner (Piovan & Byl 2016 Sec. V-C).

The foothold planner's least squares evaluates control sequences of N jumps; here are the
one-jump kernels it rolls out with, in the form of the shared factory
:func:`slipkit.control._kernels.make_sequence_rows` (``jump(x, y, ẋ, θ_TD, ℓ_c1, ℓ_c2, h,
jargs, rec)``), and the residual rows made from them:

* :func:`approx_jump` and :data:`approx_rows` — the approximate maps' jump
  (:func:`slipkit.aslip._planning.jump`), ``jargs`` = (P, method, only_nl);
* :func:`exact_jump` and :data:`exact_rows` — the exact map's stride
  (:func:`slipkit.aslip._kernels.stride`, compiled DOP853 with event location) on ground h,
  ``jargs`` = (P, actuation, saturation, fast, track_work, rtol, atol, noise, seed, and the
  three empty run-recording buffers).  It is the stride ``AslipExactMap.step_batch`` runs,
  with the same ground shift (y - h in, h added to the apex height out), so a rollout gives
  the map's results bit for bit, without a Python call per jump: the numeric (exact-map)
  planner of Fig. 17 in compiled code.

Both rows share the rollout of the controls a row has in common with row 0, so a
forward-difference Jacobian of eq. (19) costs about half the jumps of full rollouts.
"""

from __future__ import annotations

from typing import Any

from numba import njit

from ..control._kernels import make_sequence_rows
from . import _kernels as kernels
from ._planning import jump as _approx_jump

__all__ = ["approx_jump", "exact_jump", "approx_rows", "exact_rows"]


@njit(cache=True, error_model="numpy")
def approx_jump(x: float, y: float, dx: float, th: float, l1: float, l2: float, h: float, jargs: Any, rec: Any) -> Any:
    """(status, x', y', ẋ', foot_x) of one approximate jump on ground h; ``jargs`` = (P, method, only_nl)."""
    P, method, only_nl = jargs
    return _approx_jump(x, y, dx, th, l1, l2, h, P, method, only_nl, rec)


@njit(cache=True, error_model="numpy")
def exact_jump(x: float, y: float, dx: float, th: float, l1: float, l2: float, h: float, jargs: Any, rec: Any) -> Any:
    """(status, x', y', ẋ', foot_x) of one exact jump on ground h (the exact map's stride from y - h)."""
    P, act, sat, fast, work, rtol, atol, nz, seed, run_rec, segs, cnt = jargs
    yh = y - h
    st = kernels.stride(x, yh, dx, th, l1, l2, P, act, sat, fast, work, rtol, atol, nz, seed, rec, run_rec, segs, cnt)
    if st != 0:
        return st, 0.0, 0.0, 0.0, rec.foot_x
    return 0, rec.apex[0], rec.apex[1] + h, rec.apex[2], rec.foot_x


#: eq. (19) residual rows on the approximate maps (``rows(U, args, R, nfail)``, see ``make_sequence_rows``)
approx_rows = make_sequence_rows(approx_jump)
#: eq. (19) residual rows on the exact map
exact_rows = make_sequence_rows(exact_jump)
