"""Controllers that plan on one return map and run on another."""
from .deadbeat import AdaptiveDeadbeatController, DeadbeatController, StrideLog, run_strides

__all__ = ["DeadbeatController", "AdaptiveDeadbeatController", "StrideLog", "run_strides"]
