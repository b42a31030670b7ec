"""The records the active-SLIP maps take (declared in ``model.py``, read by generic tools such as sweeps)."""

from ..models import ModelInputs
from .params import ActiveApex, AslipControl, AslipParams

INPUTS = ModelInputs(AslipParams, ActiveApex, AslipControl, {"state.x": 0.0, "control.lc1": 0.0, "control.lc2": 0.0})
