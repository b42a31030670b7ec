"""The records the planar-hopper maps take (declared in ``model.py``, read by generic tools such as sweeps)."""

from ..models import ModelInputs
from .params import HopperApex, HopperControl, HopperParams

# the upright, leg-at-rest apex by default (HopperApex's own defaults), leg at its rest length
INPUTS = ModelInputs(
    HopperParams,
    HopperApex,
    HopperControl,
    {
        **{f"state.{k}": v for k, v in HopperApex._field_defaults.items()},
        "state.x": 0.0,
        "state.ell": "params.ell0",
        "control.lc1": 0.0,
        "control.lc2": 0.0,
    },
)
