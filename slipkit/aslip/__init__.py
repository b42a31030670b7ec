"""Active SLIP: the planar SLIP with a series leg actuator (seeds/001).

Public names
------------
AslipParams, ActiveApex, AslipControl   parameters (Table I), apex state, control
AslipExactMap                           exact map (PFL closed-form leg length + compiled DOP853)
AslipStep, AslipStepBatch               results
"""
from .maps import AslipExactMap, AslipStep, AslipStepBatch
from .params import ActiveApex, AslipControl, AslipParams

__all__ = ["AslipParams", "ActiveApex", "AslipControl", "AslipExactMap", "AslipStep", "AslipStepBatch"]
