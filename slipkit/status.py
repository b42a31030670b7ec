"""Typed outcome of one stride, shared by every model and every kernel.

Kernels use :class:`StepStatus` members directly (numba compiles ``IntEnum``
members as integer constants), so there is no mirror of the codes to keep in
sync.  Codes < 100 are physical failures (results), >= 100 numerical ones (bugs
to report or limits of an approximation); ``NOT_COMPUTED`` is the code every
output row starts with, so a row a kernel did not finish can never read as OK.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = ["StepStatus"]


class StepStatus(IntEnum):
    """Outcome of one stride.  Codes < 100 are physical, >= 100 numerical."""

    OK = 0
    #: the starting apex is at or below the touchdown height (no flight phase)
    APEX_BELOW_TOUCHDOWN = 1
    #: the leg force never returns to zero after the bottom (no lift-off / take-off)
    NO_LIFTOFF = 2
    #: vertical velocity <= 0 at lift-off / take-off: no apex follows
    LIFTOFF_VELOCITY_NONPOSITIVE = 3
    #: the next apex lies below the next touchdown height
    NEXT_APEX_BELOW_TOUCHDOWN = 4
    #: the leg would pull (force <= 0) just after touchdown or during compression
    LEG_FORCE_NONPOSITIVE = 5
    #: the forward velocity reached zero during stance (the hopper falls back)
    NEGATIVE_FORWARD_SPEED = 6
    #: the spring compressed below its minimum length
    SPRING_BOTTOM_OUT = 7
    #: the actuator would have to pre-load the spring in tension at touchdown
    SPRING_TENSION_AT_TOUCHDOWN = 8
    #: the body tipped past its allowed angle (planar hopper)
    BODY_TIPPED = 9
    #: the foot touched the ground during the flight after take-off (planar hopper)
    FOOT_SCUFF = 10
    #: the flight did not end in a touchdown within its time limit
    NO_TOUCHDOWN = 11
    #: the integrator hit its step limit
    MAX_STEPS = 100
    #: the integrator failed (step size underflow)
    SOLVER_FAILED = 101
    #: a non-finite value arose in the computation (a bug to report, never an OK row)
    NONFINITE = 102
    #: an approximate map was asked for a jump outside its domain of validity
    #: (its result would be physically impossible: below the ground, θ outside (0, π), ...)
    OUTSIDE_VALIDITY = 103
    #: the kernel never finished this row (every output row starts with this code)
    NOT_COMPUTED = 199

    @property
    def message(self) -> str:
        return _MESSAGES[self]

    @property
    def physical(self) -> bool:
        return 0 < self.value < 100


_MESSAGES = {
    StepStatus.OK: "stride completed",
    StepStatus.APEX_BELOW_TOUCHDOWN: "apex at or below touchdown height: the leg cannot swing into place",
    StepStatus.NO_LIFTOFF: "the leg force does not return to zero after the bottom",
    StepStatus.LIFTOFF_VELOCITY_NONPOSITIVE: "vertical velocity <= 0 at lift-off: no apex follows",
    StepStatus.NEXT_APEX_BELOW_TOUCHDOWN: "the next apex is below the touchdown height",
    StepStatus.LEG_FORCE_NONPOSITIVE: "the leg force is <= 0 after touchdown (the leg would pull)",
    StepStatus.NEGATIVE_FORWARD_SPEED: "forward velocity reached zero during stance",
    StepStatus.SPRING_BOTTOM_OUT: "the spring bottomed out (shorter than its minimum length)",
    StepStatus.SPRING_TENSION_AT_TOUCHDOWN: "the actuator would pre-load the spring in tension at touchdown",
    StepStatus.BODY_TIPPED: "the body tipped past its allowed angle",
    StepStatus.FOOT_SCUFF: "the foot touched the ground in the flight after take-off",
    StepStatus.NO_TOUCHDOWN: "the flight did not end in a touchdown within its time limit",
    StepStatus.MAX_STEPS: "integrator step limit reached",
    StepStatus.SOLVER_FAILED: "integrator failed (step size underflow)",
    StepStatus.NONFINITE: "a non-finite value arose in the computation",
    StepStatus.OUTSIDE_VALIDITY: "outside the approximate map's domain of validity (its result would be impossible)",
    StepStatus.NOT_COMPUTED: "the kernel did not finish this row",
}
