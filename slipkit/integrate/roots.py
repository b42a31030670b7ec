"""The one compiled bracketing root finder (Illinois) every kernel uses.

``make_illinois(f)`` specialises the finder to a numba-compiled ``f(x, args)``
(a closure, so numba's on-disk cache keeps working: a function passed as an
argument would be a dynamic global).  The finder keeps a bracket ``[a, b]``
whose ``b`` end is on the far side of the crossing: ``f(b) >= 0`` when
``f(a) < 0``, ``f(b) <= 0`` when ``f(a) > 0`` (so an exact zero counts as
crossed, the directional trigger rule of :mod:`slipkit.integrate`).

It returns ``(a, b, fa, fb)``; event location takes ``b`` (the first point known
to be past the crossing), closed-form event times take whichever end has the
smaller ``|f|``.
"""

from __future__ import annotations

from numba import njit

__all__ = ["make_illinois", "closest"]

MAX_ITER = 200


def make_illinois(f):
    """Compile an Illinois (modified regula falsi) finder for ``f(x, args)``.

    The returned ``illinois(a, b, fa, fb, args, xtol)`` needs ``fa`` and ``fb``
    on opposite sides (``fb`` may be 0) and stops when ``b - a <= xtol`` or after
    200 iterations.
    """

    @njit(cache=True, error_model="numpy")
    def illinois(a, b, fa, fb, args, xtol):
        neg = fa < 0.0  # the b side is "f >= 0" when fa < 0, "f <= 0" otherwise
        side = 0
        for _ in range(MAX_ITER):
            if b - a <= xtol:
                break
            x = (a * fb - b * fa) / (fb - fa)
            if not (a < x < b):
                x = 0.5 * (a + b)
            fx = f(x, args)
            if fx != fx:  # NaN: give up (the caller sees a NaN bracket end)
                b = x
                fb = fx
                break
            if (fx >= 0.0) if neg else (fx <= 0.0):
                b = x
                fb = fx
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a = x
                fa = fx
                if side == 1:
                    fb *= 0.5
                side = 1
        return a, b, fa, fb

    return illinois


@njit(cache=True)
def closest(a, b, fa, fb):
    """The bracket end with the smaller ``|f|`` (ties: b)."""
    return b if abs(fb) <= abs(fa) else a
