"""Compiled integration machinery shared by the models.

``integrate`` (DOP853 with event location) and ``rk_step`` live in
:mod:`slipkit.integrate._kernels`; they take numba-compiled vector fields and
guards as arguments.  :mod:`slipkit.integrate.roots` has compiled scalar root
finders used for closed-form event times.
"""
from ._kernels import EVENT, MAX_STEPS, REACHED_END, STEP_UNDERFLOW, WS_ROWS, Integrator, make_integrator

__all__ = ["make_integrator", "Integrator", "WS_ROWS", "REACHED_END", "EVENT", "MAX_STEPS", "STEP_UNDERFLOW"]
