"""Studies: a function that produces data, a function that draws it, an id.

``run(quick) -> StudyResult`` computes; ``plot(result) -> Figure`` draws;
:func:`run_study` writes ``<out>/<id>/`` with one CSV per table, ``result.json``
(parameters, configuration, seed, library version, the paper-vs-ours table and
the decisions) and ``figure.png``.  ``result.json`` is strict JSON: a NaN or
infinity anywhere in it is written as ``null``.
"""
from __future__ import annotations

import csv
import json
import math
import inspect
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .._version import __version__
from ..errors import ParameterError

__all__ = ["Comparison", "StudyResult", "Study", "register", "studies", "get_study", "run_study", "jsonable"]


@dataclass
class Comparison:
    """One line of the paper-vs-ours table."""

    quantity: str
    paper: str
    ours: str
    note: str = ""


@dataclass
class StudyResult:
    """Everything a study produced (data first; the figure is drawn from it)."""

    study_id: str
    tables: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    comparisons: list[Comparison] = field(default_factory=list)
    decisions: list[str] = field(default_factory=list)
    params: dict[str, Any] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)
    seed: int | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    elapsed_s: float = 0.0

    def compare(self, quantity: str, paper: str, ours: str, note: str = "") -> None:
        self.comparisons.append(Comparison(quantity, paper, ours, note))

    def write(self, folder: Path) -> list[Path]:
        """Write the tables (CSV) and metadata (JSON) into ``folder``."""
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, cols in self.tables.items():
            p = folder / f"{name}.csv"
            keys = list(cols)
            arrs = [np.asarray(cols[k]) for k in keys]
            n = max(len(a) for a in arrs) if arrs else 0
            with p.open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(keys)
                for i in range(n):
                    w.writerow([_cell(a[i]) if i < len(a) else "" for a in arrs])
            paths.append(p)
        meta = dict(study=self.study_id, slipkit_version=__version__, python=platform.python_version(),
                    numpy=np.__version__, seed=self.seed, params=self.params, config=self.config,
                    elapsed_s=self.elapsed_s, extras=self.extras,
                    comparisons=[c.__dict__ for c in self.comparisons], decisions=self.decisions)
        p = folder / "result.json"
        p.write_text(json.dumps(jsonable(meta), indent=2, allow_nan=False))
        paths.append(p)
        return paths


def _cell(v: Any) -> Any:
    if isinstance(v, (np.floating, float)):
        return repr(float(v))
    if isinstance(v, np.generic):
        return v.item()
    return v


def jsonable(v: Any) -> Any:
    """``v`` made strict-JSON serialisable, recursively: NaN and ±inf become None (``null``).

    numpy arrays become (nested) lists, numpy scalars Python scalars, tuples lists,
    dict keys strings or plain numbers; any other object its ``str``.

    Parameters
    ----------
    v : object
        Value to convert (dicts, lists, tuples, numpy arrays and scalars are walked).
    """
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())          # masked entries of a MaskedArray become None
    if isinstance(v, np.generic):
        return jsonable(v.item())
    if isinstance(v, float):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, int):
        return int(v)
    if isinstance(v, dict):
        return {_json_key(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    return str(v)


def _json_key(k: Any) -> Any:
    if isinstance(k, np.generic):
        k = k.item()
    if k is None or isinstance(k, (bool, str)):
        return k
    if isinstance(k, int):
        return int(k)
    if isinstance(k, float):
        return float(k) if math.isfinite(k) else str(k)
    return str(k)


@dataclass(frozen=True)
class Study:
    """A registered study."""

    study_id: str
    title: str
    source: str                                   #: the paper figure / section reproduced
    run: Callable[[bool], StudyResult]
    plot: Callable[[StudyResult], Any]


_STUDIES: dict[str, Study] = {}


def register(study_id: str, title: str, source: str, plot: Callable[[StudyResult], Any]):
    """Decorator registering ``run(quick) -> StudyResult`` as a study.

    Parameters
    ----------
    study_id : str
        Registry id (CLI name).
    title : str
        One-line title.
    source : str
        The paper section / figure reproduced.
    plot : callable
        ``plot(result) -> Figure``.
    """
    def deco(run: Callable[[bool], StudyResult]) -> Callable[[bool], StudyResult]:
        if study_id in _STUDIES:
            raise ValueError(f"study {study_id!r} registered twice")
        _STUDIES[study_id] = Study(study_id, title, source, run, plot)
        return run
    return deco


def studies() -> dict[str, Study]:
    """All registered studies by id: model by model (``ModelSpec.order``), each model's in registration order.

    The order does not depend on which study module happened to be imported first;
    studies registered outside a model package come last.
    """
    from ..models import model_specs
    specs = model_specs()
    for spec in specs:
        spec.import_studies()

    def rank(st: Study) -> int:
        mod = getattr(st.run, "__module__", "") or ""
        for i, spec in enumerate(specs):
            if mod == spec.package or mod.startswith(spec.package + "."):
                return i
        return len(specs)
    return {st.study_id: st for st in sorted(_STUDIES.values(), key=rank)}   # sorted() is stable


def get_study(study_id: str) -> Study:
    """The study registered as ``study_id`` (KeyError lists the known ids).

    Parameters
    ----------
    study_id : str
        Registered id.
    """
    all_ = studies()
    if study_id not in all_:
        raise KeyError(f"unknown study {study_id!r}; known: {', '.join(all_)}")
    return all_[study_id]


def takes_paper_size(st: Study) -> bool:
    """Whether the study's ``run`` takes ``paper_size`` (a larger, paper-sized full mode)."""
    return "paper_size" in inspect.signature(st.run).parameters


def run_study(study_id: str, out: Path | str, quick: bool = False,
              paper_size: bool = False) -> tuple[StudyResult, Path]:
    """Run one study, write its data and figure under ``out/<id>/``; return (result, folder).

    Parameters
    ----------
    study_id : str
        Registered id (``slipkit study list``).
    out : path
        Output folder.
    quick : bool
        Smaller sample sizes (tests and CI).
    paper_size : bool
        The paper's full sample sizes where the default full mode is smaller to keep
        ``slipkit reproduce`` within its time budget (passed to studies whose ``run``
        takes ``paper_size``; the others ignore it).  Not with ``quick``.
    """
    st = get_study(study_id)
    if quick and paper_size:
        raise ParameterError("quick and paper_size exclude each other")
    t0 = time.perf_counter()
    res = st.run(quick, paper_size=True) if paper_size and takes_paper_size(st) else st.run(quick)
    res.elapsed_s = time.perf_counter() - t0
    res.config.setdefault("quick", quick)
    folder = Path(out) / study_id
    res.write(folder)
    from ..plotting import save_figure
    fig = st.plot(res)
    save_figure(fig, folder / "figure.png")
    return res, folder
