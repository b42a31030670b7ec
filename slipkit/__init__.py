"""slipkit — spring-mass (SLIP-family) hopping models.

Everyday names
--------------
ParameterError, StepStatus             errors and stride statuses (:mod:`slipkit.maps`)
ScmParams, ScmExactMap, ScmApproxMap   SLIP-SCM vertical hopper (:mod:`slipkit.scm`)
AslipParams, AslipExactMap,            active SLIP (:mod:`slipkit.aslip`)
AslipApproxMap

Subpackages
-----------
slipkit.maps          the return-map contract, statuses, registry, conformance check
slipkit.integrate     compiled DOP853 with event location
slipkit.control       dead-beat and adaptive controllers, closed-loop runs
slipkit.analysis      fixed points, Jacobians, stability
slipkit.studies       study registry, data/figure output, the report
slipkit.scm           SLIP-SCM model, maps and studies
slipkit.aslip         active SLIP model, maps and studies
"""
from ._version import __version__
from .errors import ParameterError
from .maps import StepStatus
from .aslip import AslipApproxMap, AslipExactMap, AslipParams
from .scm import ScmApproxMap, ScmExactMap, ScmParams

__all__ = ["__version__", "ParameterError", "StepStatus", "ScmParams", "ScmExactMap", "ScmApproxMap",
           "AslipParams", "AslipExactMap", "AslipApproxMap"]
