"""Hypothesis strategies built from the parameter dataclasses' metadata.

The metadata ranges are the *validity* ranges (often (0, inf)); the strategies
draw from physically typical sub-ranges named here, and every draw is passed
through the dataclass, so an invalid combination is rejected by the same
validation a user meets.
"""

import math

from hypothesis import assume
from hypothesis import strategies as st

from slipkit.errors import ParameterError
from slipkit.scm import ScmParams

# typical ranges for the SLIP-SCM draws (name: (lo, hi))
SCM_TYPICAL = dict(
    k=(800.0, 5000.0),
    d=(0.0, 30.0),
    m=(1.0, 6.0),
    l1=(0.05, 0.1),
    theta1=(math.radians(25), math.radians(80)),
    omega=(3.0, 150.0),
)


@st.composite
def scm_params(draw, damping=True, equal_links=None):
    kw = {name: draw(st.floats(*SCM_TYPICAL[name], allow_nan=False)) for name in ("k", "m", "theta1", "omega")}
    kw["d"] = draw(st.floats(*SCM_TYPICAL["d"])) if damping else 0.0
    eq = draw(st.booleans()) if equal_links is None else equal_links
    kw["l1"] = 0.1 if eq else draw(st.floats(*SCM_TYPICAL["l1"]))
    try:
        return ScmParams(**kw)
    except ParameterError:
        assume(False)


from slipkit.aslip import AslipParams  # noqa: E402


@st.composite
def aslip_case(draw, gamma=(10.0, 200.0)):
    """(params, apex, control) from the paper's sampling ranges (Fig. 11; γ ∈ [10, 200])."""
    p = AslipParams.from_gamma(draw(st.floats(*gamma)))
    apex = (draw(st.floats(-2.0, 2.0)), draw(st.floats(1.0, 1.8)), draw(st.floats(0.5, 3.0)))
    ctl = (math.radians(draw(st.floats(90.0, 135.0))), draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.05, 0.05)))
    return p, apex, ctl
