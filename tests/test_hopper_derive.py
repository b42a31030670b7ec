"""The checked-in generated equations are exactly what the sympy derivation produces (they cannot drift)."""

from __future__ import annotations

from pathlib import Path

import pytest

sympy = pytest.importorskip("sympy", reason="sympy (test extra) regenerates the hopper's equations")


def test_generated_module_is_reproducible_from_the_derivation():
    from slipkit.hopper import _generated
    from slipkit.hopper.derive import generate

    assert generate() == Path(_generated.__file__).read_text(), (
        "slipkit/hopper/_generated.py drifted from the derivation: run python -m slipkit.hopper.derive"
    )


def test_derivation_gives_the_stance_leg_length_equation_of_slip():
    """Symbolically: the stance ℓ row is M ℓ̈ = F + M ℓ θ̇² - M g sin θ (no leg mass, inertia or torque in it)."""
    from slipkit.hopper.derive import derive

    ex = derive()
    s = ex["_symbols"]
    q, qd = sympy.IndexedBase("q"), sympy.IndexedBase("qd")
    Mm, f = ex["stance_mass"], ex["stance_forcing"]
    assert sympy.simplify(Mm[1, 0]) == 0 and sympy.simplify(Mm[1, 2]) == 0 and sympy.simplify(Mm[1, 1] - s["M"]) == 0
    expect = s["F"] + s["M"] * q[1] * qd[0] ** 2 - s["M"] * s["g"] * sympy.sin(q[0])
    assert sympy.simplify(f[1] - expect) == 0
