"""Studies: a function that produces data, a function that draws it, an id.

``run(quick) -> StudyResult`` computes; ``plot(result) -> Figure`` draws;
:func:`run_study` writes ``<out>/<id>/`` with one CSV per table, ``result.json``
(parameters, configuration, seed, library version, the paper-vs-ours table and
the decisions) and ``figure.png``.

The paper-vs-ours table is a list of :class:`Comparison` records, each with a
:class:`Verdict`.  A study states the verdict through one of three calls, so the
mark in the report is never hand-written:

* :meth:`StudyResult.check` — the paper gives a number or a claim we can test:
  the study passes ``holds=`` computed from its own numbers (e.g.
  ``abs(ours - 1.31) <= 0.1 * 1.31``) and ``criterion=`` saying what was tested;
  a ``differs`` verdict needs a ``note`` giving the reason;
* :meth:`StudyResult.check_interval` — the claim is about a mean (or another
  estimate) of a sample: the study passes the estimate's confidence interval and the
  region the claim allows (``at_most=`` / ``at_least=``); the verdict is
  ``reproduced`` when the whole interval lies inside that region, ``differs`` when
  it lies wholly outside, and ``not decided at this size`` when the interval
  straddles the bound (:func:`mean_interval` gives a Student-t interval);
* :meth:`StudyResult.figure_only` — the paper shows the quantity only in a figure
  (no number to compare with);
* :meth:`StudyResult.ours_only` — a number the paper does not report (a check of
  our own: an energy budget, failure counts, ...).

``result.json`` is strict JSON: a NaN or infinity anywhere in it is written as ``null``.
"""

from __future__ import annotations

import csv
import inspect
import json
import math
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .._version import __version__
from ..errors import ParameterError
from ..params import did_you_mean

__all__ = [
    "Verdict",
    "Comparison",
    "Interval",
    "mean_interval",
    "paired_interval",
    "StudyResult",
    "Study",
    "register",
    "studies",
    "get_study",
    "run_study",
    "jsonable",
]

#: a study's ``run`` (see :class:`Study`); ``register`` hands it back unchanged
_RunT = TypeVar("_RunT", bound="Callable[..., StudyResult]")


class Verdict(str, Enum):  # noqa: UP042 -- not StrEnum: str() / format() of a member stay "Verdict.X" (unchanged)
    """How one of our numbers stands against the paper's (the mark in the report)."""

    REPRODUCED = "reproduced"  #: the paper's number or claim holds for ours, by the stated criterion
    DIFFERS = "differs"  #: it does not; the comparison's note says why
    #: the sample is too small to tell: the estimate's confidence interval straddles the claim's bound
    UNDECIDED = "not decided at this size"
    FIGURE_ONLY = "figure only"  #: the paper shows it only in a figure: no number to compare with
    OURS_ONLY = "ours only"  #: the paper reports no such number (a check of our own)


@dataclass
class Comparison:
    """One line of the paper-vs-ours table.

    ``criterion`` says how the verdict was computed (for ``reproduced`` / ``differs``);
    ``note`` is context, and for ``differs`` the reason.
    """

    quantity: str
    paper: str
    ours: str
    note: str = ""
    verdict: Verdict = field(kw_only=True)
    criterion: str = field(default="", kw_only=True)

    def __post_init__(self) -> None:
        self.verdict = Verdict(self.verdict)
        if self.verdict in (Verdict.REPRODUCED, Verdict.DIFFERS, Verdict.UNDECIDED) and not self.criterion:
            raise ValueError(
                f"comparison {self.quantity!r}: a {self.verdict.value!r} verdict needs the criterion tested"
            )
        if self.verdict in (Verdict.DIFFERS, Verdict.UNDECIDED) and not self.note:
            raise ValueError(
                f"comparison {self.quantity!r}: a {self.verdict.value!r} verdict needs a note giving the reason"
            )

    def as_dict(self) -> dict[str, str]:
        """The record as plain strings (``result.json``)."""
        return dict(
            quantity=self.quantity,
            paper=self.paper,
            ours=self.ours,
            verdict=self.verdict.value,
            criterion=self.criterion,
            note=self.note,
        )


@dataclass(frozen=True)
class Interval:
    """An estimate with its two-sided confidence interval ``[low, high]`` at ``level``, from ``n`` samples."""

    estimate: float
    low: float
    high: float
    n: int
    level: float = 0.95

    def text(self, fmt: str = ".3g", scale: float = 1.0) -> str:
        """``"0.442 [0.401, 0.483] (95 %, n = 2000)"``: the estimate and its interval, each times ``scale``."""
        e, lo, hi = (scale * v for v in (self.estimate, self.low, self.high))
        return f"{e:{fmt}} [{lo:{fmt}}, {hi:{fmt}}] ({100 * self.level:g} %, n = {self.n})"


def mean_interval(samples: Any, level: float = 0.95) -> Interval:
    """The mean of ``samples`` with its Student-t confidence interval (NaNs dropped).

    The samples are taken as independent draws; with fewer than two the interval is
    unbounded (``-inf, inf``): nothing can be decided from it.

    Parameters
    ----------
    samples : array_like
        The values whose mean is estimated.
    level : float
        Two-sided confidence level in (0, 1).
    """
    from scipy import stats

    if not 0.0 < level < 1.0:
        raise ParameterError(f"level = {level!r} must lie in (0, 1)", argument="level")
    x = np.asarray(samples, dtype=float).ravel()
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n == 0:
        return Interval(float("nan"), -math.inf, math.inf, 0, level)
    m = float(x.mean())
    if n < 2:
        return Interval(m, -math.inf, math.inf, n, level)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * float(x.std(ddof=1)) / math.sqrt(n)
    return Interval(m, m - half, m + half, n, level)


def proportion_interval(successes: int, n: int, level: float = 0.95) -> Interval:
    """The share ``successes / n`` with its Wilson score interval (the trials taken as independent).

    With no trial the interval is [0, 1] and the estimate NaN: nothing can be decided from it.

    Parameters
    ----------
    successes, n : int
        Successes and trials (0 <= successes <= n).
    level : float
        Two-sided confidence level in (0, 1).
    """
    from scipy import stats

    if not 0.0 < level < 1.0:
        raise ParameterError(f"level = {level!r} must lie in (0, 1)", argument="level")
    k, n = int(successes), int(n)
    if not 0 <= k <= n:
        raise ParameterError(f"successes = {k} must lie in [0, n = {n}]", argument="successes")
    if n == 0:
        return Interval(float("nan"), 0.0, 1.0, 0, level)
    z = float(stats.norm.ppf(0.5 + level / 2))
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return Interval(p, max(0.0, mid - half), min(1.0, mid + half), n, level)


def paired_interval(a: Any, b: Any, level: float = 0.95) -> Interval:
    """The mean of ``b - a`` over pairs (the same inputs run two ways) with its Student-t interval.

    Parameters
    ----------
    a, b : array_like
        Equal-length samples; pairs where either is NaN are dropped.
    level : float
        Two-sided confidence level in (0, 1).
    """
    xa, xb = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    if xa.shape != xb.shape:
        raise ParameterError(f"paired samples of different lengths {xa.size} and {xb.size}", argument="b")
    return mean_interval(xb - xa, level)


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

    def check(
        self, quantity: str, paper: str, ours: str, *, holds: Any, criterion: str, note: str = "", why_not: str = ""
    ) -> Comparison:
        """Add a comparison whose verdict is ``holds`` (computed by the study from its numbers).

        Parameters
        ----------
        quantity, paper, ours : str
            The row: what is compared, the paper's value or claim, ours.
        holds : bool
            Whether the paper's value or claim holds for ours by ``criterion``.
        criterion : str
            What was tested (e.g. "within 10 % of the paper's mean").
        note : str, optional
            Context, shown in either case.
        why_not : str, optional
            The reason when ``holds`` is false (prepended to ``note``); a difference
            without any reason raises ``ValueError``.
        """
        if not isinstance(holds, (bool, np.bool_)):
            raise TypeError(f"holds = {holds!r} must be a bool computed from the study's numbers")
        ok = bool(holds)
        text = note if ok else "; ".join(t for t in (why_not, note) if t)
        return self._add(
            Comparison(
                quantity, paper, ours, text, criterion=criterion, verdict=Verdict.REPRODUCED if ok else Verdict.DIFFERS
            )
        )

    def check_interval(
        self,
        quantity: str,
        paper: str,
        ours: str,
        *,
        interval: Interval | list[Interval],
        criterion: str,
        at_most: float | None = None,
        at_least: float | None = None,
        note: str = "",
        why_not: str = "",
    ) -> Comparison:
        """Add a comparison decided by a confidence interval against the region the claim allows.

        The claim is ``at_least <= value <= at_most`` (either bound may be absent), for one
        value or for each of several.  The verdict is ``reproduced`` when every interval lies
        inside that region, ``differs`` when some interval lies wholly outside it, and ``not
        decided at this size`` otherwise (an interval straddles a bound): the sample cannot
        tell, and the note says which.

        Parameters
        ----------
        quantity, paper, ours : str
            The row: what is compared, the paper's value or claim, ours.
        interval : Interval or list of Interval
            Our estimate(s) and confidence interval(s) (:func:`mean_interval`); several
            share the criterion (e.g. the three coordinates of one error).
        criterion : str
            What was tested (e.g. "mean error <= 0.5625 cm").
        at_most, at_least : float, optional
            The claim's bounds (at least one).
        note : str, optional
            Context, shown in every case.
        why_not : str, optional
            The reason when the interval lies outside the claim (prepended to ``note``).
        """
        if at_most is None and at_least is None:
            raise ValueError(f"comparison {quantity!r}: check_interval needs at_most or at_least")
        ivs = [interval] if isinstance(interval, Interval) else list(interval)
        if not ivs:
            raise ValueError(f"comparison {quantity!r}: check_interval needs at least one interval")
        for iv in ivs:
            if math.isnan(iv.low) or math.isnan(iv.high) or iv.low > iv.high:
                raise ValueError(f"comparison {quantity!r}: {iv!r} is not a confidence interval")

        def inside(iv: Interval) -> bool:
            return (at_most is None or iv.high <= at_most) and (at_least is None or iv.low >= at_least)

        def outside(iv: Interval) -> bool:
            return (at_most is not None and iv.low > at_most) or (at_least is not None and iv.high < at_least)

        sizes = sorted({iv.n for iv in ivs})
        size = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        crit = f"{criterion}, on the {100 * ivs[0].level:g} % confidence interval ({size} samples)"
        if all(inside(iv) for iv in ivs):
            return self._add(Comparison(quantity, paper, ours, note, criterion=crit, verdict=Verdict.REPRODUCED))
        if any(outside(iv) for iv in ivs):
            text = "; ".join(t for t in (why_not, note) if t) or "the interval lies outside the claim"
            return self._add(Comparison(quantity, paper, ours, text, criterion=crit, verdict=Verdict.DIFFERS))
        bound = " and ".join(
            f"{name} {v:.4g}" for name, v in (("at least", at_least), ("at most", at_most)) if v is not None
        )
        open_ = [iv for iv in ivs if not inside(iv)]
        why = "not decided at this size: " + "; ".join(
            f"the interval [{iv.low:.4g}, {iv.high:.4g}] straddles the claim ({bound})"
            if iv.n >= 2
            else f"{iv.n} sample(s), no interval"
            for iv in open_
        )
        text = "; ".join(t for t in (why, note) if t)
        return self._add(Comparison(quantity, paper, ours, text, criterion=crit, verdict=Verdict.UNDECIDED))

    def undecided(
        self, quantity: str, paper: str, ours: str, *, criterion: str, why: str, note: str = ""
    ) -> Comparison:
        """Add a comparison the run cannot decide (too few samples for the criterion).

        Parameters
        ----------
        quantity, paper, ours : str
            The row.
        criterion : str
            What would have been tested.
        why : str
            Why it cannot be decided at this size (shown after "not decided at this size: ").
        note : str, optional
            Context.
        """
        text = "; ".join(t for t in (f"not decided at this size: {why}", note) if t)
        return self._add(Comparison(quantity, paper, ours, text, criterion=criterion, verdict=Verdict.UNDECIDED))

    def figure_only(self, quantity: str, ours: str, note: str = "", paper: str = "(figure only)") -> Comparison:
        """Add a row the paper shows only in a figure (no number to compare with).

        Parameters
        ----------
        quantity, ours : str
            What is shown, and our value.
        note : str, optional
            Context.
        paper : str, optional
            What the paper shows (default "(figure only)").
        """
        return self._add(Comparison(quantity, paper, ours, note, verdict=Verdict.FIGURE_ONLY))

    def ours_only(self, quantity: str, ours: str, note: str = "", paper: str = "not reported") -> Comparison:
        """Add a row of our own (the paper reports no such number).

        Parameters
        ----------
        quantity, ours : str
            What is measured, and our value.
        note : str, optional
            Context.
        paper : str, optional
            What the paper says (default "not reported").
        """
        return self._add(Comparison(quantity, paper, ours, note, verdict=Verdict.OURS_ONLY))

    def _add(self, c: Comparison) -> Comparison:
        self.comparisons.append(c)
        return c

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
        meta = dict(
            study=self.study_id,
            slipkit_version=__version__,
            python=platform.python_version(),
            numpy=np.__version__,
            seed=self.seed,
            params=self.params,
            config=self.config,
            elapsed_s=self.elapsed_s,
            extras=self.extras,
            comparisons=[c.as_dict() for c in self.comparisons],
            decisions=self.decisions,
        )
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
        return jsonable(v.tolist())  # masked entries of a MaskedArray become None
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
    source: str  #: the paper figure / section reproduced
    #: ``run(quick)``, or ``run(quick, paper_size=False)`` for a study with a paper-sized mode
    #: (:func:`takes_paper_size`)
    run: Callable[..., StudyResult]
    plot: Callable[[StudyResult], Any]


_STUDIES: dict[str, Study] = {}


def register(study_id: str, title: str, source: str, plot: Callable[[StudyResult], Any]) -> Callable[[_RunT], _RunT]:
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

    def deco(run: _RunT) -> _RunT:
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

    return {st.study_id: st for st in sorted(_STUDIES.values(), key=rank)}  # sorted() is stable


def get_study(study_id: str) -> Study:
    """The study registered as ``study_id`` (KeyError lists the known ids).

    Parameters
    ----------
    study_id : str
        Registered id.
    """
    all_ = studies()
    if study_id not in all_:
        raise KeyError(f"unknown study {study_id!r}{did_you_mean(study_id, all_)}; known: {', '.join(all_)}")
    return all_[study_id]


def takes_paper_size(st: Study) -> bool:
    """Whether the study's ``run`` takes ``paper_size`` (a larger, paper-sized full mode)."""
    return "paper_size" in inspect.signature(st.run).parameters


def run_study(
    study_id: str, out: Path | str, quick: bool = False, paper_size: bool = False
) -> tuple[StudyResult, Path]:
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
