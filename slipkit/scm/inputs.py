"""The records the SLIP-SCM maps take (declared in ``model.py``, read by generic tools such as sweeps)."""

from ..models import ModelInputs
from .params import ScmApex, ScmControl, ScmParams

# step_batch(y, theta2): one state field, one control field, one-dimensional arrays
INPUTS = ModelInputs(ScmParams, ScmApex, ScmControl, {}, scalar=True)
