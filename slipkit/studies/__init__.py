"""Study registry, reproducible output and the report."""

from .base import Comparison, Study, StudyResult, Verdict, get_study, register, run_study, studies
from .report import reproduce

__all__ = [
    "Verdict",
    "Comparison",
    "Study",
    "StudyResult",
    "register",
    "studies",
    "get_study",
    "run_study",
    "reproduce",
]
