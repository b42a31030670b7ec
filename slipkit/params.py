"""Self-validating parameter records.

Every model's parameters are a frozen dataclass whose fields carry their unit,
allowed range and source in the field metadata (see ``param``).  That one place
feeds validation (:func:`check_ranges`), the parameter tables in docstrings
(:func:`param_table`) and the hypothesis strategies of the test-suite.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from .errors import ParameterError

__all__ = ["param", "check_ranges", "check_value", "param_table"]


def param(default: float, *, unit: str, range: tuple[float, float], source: str,
          closed: str = "()", doc: str = "") -> Any:
    """A dataclass field with physical metadata.

    ``closed`` says which ends of ``range`` are allowed: "()" open, "[]" closed,
    "[)" or "(]" half-open.
    """
    return dataclasses.field(default=default, metadata=dict(
        unit=unit, range=range, closed=closed, source=source, doc=doc))


def _fmt_range(lo: float, hi: float, closed: str) -> str:
    def f(v: float) -> str:
        if v == math.inf:
            return "inf"
        if v == -math.inf:
            return "-inf"
        if abs(v - math.pi / 2) < 1e-15:
            return "pi/2"
        if abs(v - math.pi) < 1e-15:
            return "pi"
        return f"{v:g}"
    return f"{closed[0]}{f(lo)}, {f(hi)}{closed[1]}"


def check_value(name: str, value: Any, lo: float, hi: float, closed: str = "()",
                unit: str = "", where: str = "", hint: str = "") -> float:
    """Return ``float(value)`` or raise :class:`ParameterError` naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a real number{_where(where)}") from None
    u = f" {unit}" if unit else ""
    rng = _fmt_range(lo, hi, closed)
    if not math.isfinite(v) and not (v == hi == math.inf and closed[1] == "]"):
        raise ParameterError(f"{name} = {v}{u} is not finite; allowed {rng}{_where(where)}{_hint(hint)}")
    ok_lo = v >= lo if closed[0] == "[" else v > lo
    ok_hi = v <= hi if closed[1] == "]" else v < hi
    if not (ok_lo and ok_hi):
        raise ParameterError(f"{name} = {v:g}{u} is outside {rng}{_where(where)}{_hint(hint)}")
    return v


def _where(where: str) -> str:
    return f" ({where})" if where else ""


def _hint(hint: str) -> str:
    return f"; {hint}" if hint else ""


def check_ranges(obj: Any) -> None:
    """Validate every field of a parameter dataclass against its metadata."""
    cls = type(obj).__name__
    for f in dataclasses.fields(obj):
        md = f.metadata
        if "range" not in md:
            continue
        lo, hi = md["range"]
        v = check_value(f.name, getattr(obj, f.name), lo, hi, md.get("closed", "()"),
                        md.get("unit", ""), f"{cls}, {md.get('source', '')}".rstrip(", "))
        object.__setattr__(obj, f.name, v)


def param_table(cls: type) -> str:
    """A plain-text table of a parameter dataclass (for docstrings and reports)."""
    rows = ["name | default | unit | range | source", "---|---|---|---|---"]
    for f in dataclasses.fields(cls):
        md = f.metadata
        if "range" not in md:
            continue
        rows.append(f"{f.name} | {f.default:g} | {md['unit']} | "
                    f"{_fmt_range(*md['range'], md.get('closed', '()'))} | {md['source']}")
    return "\n".join(rows)
