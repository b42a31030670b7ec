"""Controllers that plan on one return map and run on another.

Their search settings are records (:mod:`slipkit.control.options`): ``LMOptions`` for the
projected Levenberg–Marquardt and its multi-start, ``ScanOptions`` for a scan of the control
box, e.g. ``FootholdPlanner(m, horizon=3, lm=LMOptions(max_iter=40, ftol=1e-8, atol=1e-12))``
or ``DeadbeatController(m, scan=ScanOptions(n_scan=61, xtol=1e-12))``; the old keywords
(``max_iter=``, ``n_scan=`` ...) set the same fields.  On a map with a compiled planning path
the map states the residuals (:class:`slipkit.maps.ResidualProblem`) and the optimisers here
solve them in one compiled call.
"""

from .apex import AdaptiveApexController, ApexController, JumpLog, apex_cost, run_jumps, touchdown_replan
from .deadbeat import AdaptiveDeadbeatController, DeadbeatController, StrideLog, run_strides
from .footholds import FootholdLog, FootholdPlanner, run_footholds
from .options import LMOptions, ScanOptions

__all__ = [
    "DeadbeatController",
    "AdaptiveDeadbeatController",
    "StrideLog",
    "run_strides",
    "ApexController",
    "AdaptiveApexController",
    "JumpLog",
    "run_jumps",
    "touchdown_replan",
    "apex_cost",
    "FootholdPlanner",
    "FootholdLog",
    "run_footholds",
    "LMOptions",
    "ScanOptions",
]
