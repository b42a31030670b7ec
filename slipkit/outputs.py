"""One output description per model: the kernels' record layout and every result derived from it.

A model declares its outputs once, as an :class:`OutputSpec` of :class:`Out`
fields.  From that one table come

* the numpy structured dtype the kernels write by field name (``out.t_takeoff = t``,
  ``out.apex[1] = y``; numba compiles record fields to fixed offsets);
* which field is defined for which :class:`~slipkit.status.StepStatus` (a lookup
  table over the status codes, plus an optional flag field the kernel sets, e.g.
  "the bottom was reached", and an optional map option, e.g. work tracking);
* the scalar result class (a frozen dataclass, ``None`` where undefined) and the
  batch result class (plain arrays plus ``ok`` first; masked arrays are built on
  demand, per field, when an attribute is read).

A model writes its two result classes as class statements and lets the spec fill
them in, so that type checkers see real classes (fields read as ``Any``)::

    @OUTPUTS.step_type
    class ScmStep(Step):
        '''One SLIP-SCM stride.'''

    @OUTPUTS.batch_type
    class ScmStepBatch(StepBatch):
        '''A batch of SLIP-SCM strides.'''
        __slots__ = ()

Every output row starts as ``StepStatus.NOT_COMPUTED`` (:meth:`OutputSpec.new`),
so a row that a kernel did not finish can never read as OK.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from .status import StepStatus

__all__ = ["Out", "OutputSpec", "Step", "StepBatch", "masked", "statuses_except", "N_CODES"]

#: size of the status lookup tables (codes are < 256)
N_CODES = 256
_STATUS = {int(s): s for s in StepStatus}
_NUMERICAL_UNDEFINED = (StepStatus.NOT_COMPUTED, StepStatus.NONFINITE)
#: a kernel's execution plan of one (status, disabled options, flags) key (see :meth:`OutputSpec._plan`)
_Plan = tuple[
    dict[str, Any], tuple[tuple[str, int], ...], tuple[tuple[str, int], ...], tuple[tuple[str, int, int, Any], ...]
]
_StepT = TypeVar("_StepT", bound="Step")
_BatchT = TypeVar("_BatchT", bound="StepBatch")


def statuses_except(*codes: StepStatus) -> frozenset[StepStatus]:
    """Every status but ``codes`` (and never NOT_COMPUTED or NONFINITE, where nothing is defined)."""
    return frozenset(StepStatus) - set(codes) - set(_NUMERICAL_UNDEFINED)


class Out(NamedTuple):
    """One output field of a model's stride record.

    Parameters
    ----------
    name : str
        Field name (kernel record field, result attribute).
    doc : str
        Meaning and unit.
    when : frozenset of StepStatus
        Statuses for which the field is defined.
    size : int
        1 for a scalar, n for an n-vector (a subarray field).
    kind : str
        ``"f"`` float, ``"b"`` bool (stored as 0.0 / 1.0).
    requires : str or None
        A bool field that must also be set (e.g. ``reached_bottom``).
    option : str or None
        A map option that must be on (maps pass the disabled ones).
    record : type or None
        NamedTuple class of a vector field's scalar value (e.g. ``ActiveApex``).
    hidden : bool
        Kernel-internal: in the record, not in the results.
    """

    name: str
    doc: str
    when: frozenset[StepStatus] = frozenset()
    size: int = 1
    kind: str = "f"
    requires: str | None = None
    option: str | None = None
    record: Any = None
    hidden: bool = False


def masked(values: np.ndarray, ok: np.ndarray) -> np.ma.MaskedArray:
    """Values of a batch field, masked where the stride failed (never NaN).

    Parameters
    ----------
    values : ndarray
        Raw kernel output.
    ok : ndarray of bool
        Where the value is defined (one per row; broadcast over a vector field's columns).
    """
    m = (
        ok
        if values.ndim == ok.ndim
        else np.broadcast_to(ok.reshape(ok.shape + (1,) * (values.ndim - ok.ndim)), values.shape)
    )
    data = np.where(m, values, 0.0) if values.dtype.kind == "f" else values
    return np.ma.MaskedArray(data, mask=~m)


@dataclass(frozen=True)
class Step:
    """Result of one stride.  Model classes are generated from their :class:`OutputSpec`."""

    status: StepStatus

    if TYPE_CHECKING:
        # the model's fields are generated from its OutputSpec: to a type checker they read as Any
        # (at run time they are dataclass fields and a missing name raises AttributeError as usual)
        def __getattr__(self, name: str) -> Any: ...

    @property
    def ok(self) -> bool:
        return self.status is StepStatus.OK

    @property
    def state(self) -> Any:
        """The next apex state (the ``apex`` field), or ``None`` when the stride failed."""
        return getattr(self, "apex", None) if self.ok else None


class StepBatch:
    """Result of a batch of strides: the kernel's record array plus lazily derived views.

    ``status`` (int codes) and ``ok`` are plain arrays; ``values(name)`` is a plain
    array (0 where undefined) and ``defined(name)`` its mask; reading a field as an
    attribute (``batch.apex``) gives a :class:`numpy.ma.MaskedArray`, masked where
    undefined, built on first use.

    Parameters
    ----------
    data : ndarray
        The kernel's output records (the model's ``OutputSpec.dtype``).
    disabled : frozenset of str, optional
        Map options that are off (their fields are undefined).
    """

    spec: ClassVar["OutputSpec"]
    __slots__ = ("data", "status", "disabled", "_cache")

    def __init__(self, data: np.ndarray, disabled: frozenset[str] = frozenset()) -> None:
        self.data = data
        self.status = data["status"]
        self.disabled = disabled
        self._cache: dict[str, Any] = {}

    @property
    def ok(self) -> np.ndarray:
        return self.status == StepStatus.OK

    def __len__(self) -> int:
        return len(self.status)

    @property
    def field_names(self) -> tuple[str, ...]:
        """Names of the result fields (besides ``status``)."""
        return self.spec.names

    def defined(self, name: str) -> np.ndarray:
        """Where field ``name`` is defined (bool array).

        Parameters
        ----------
        name : str
            Field name.
        """
        return self.spec.defined(name, self.data, self.disabled)

    def values(self, name: str) -> np.ndarray:
        """Plain array of field ``name``, 0 where undefined (no masked array built).

        Parameters
        ----------
        name : str
            Field name.
        """
        d = self.defined(name)
        v = self.data[name]
        if v.ndim > 1:
            d = d[:, None]
        return np.where(d, v, 0.0)

    def __getattr__(self, name: str) -> Any:
        spec = type(self).spec
        if name in spec.by_name and not spec.by_name[name].hidden:
            cache = self._cache
            if name not in cache:
                f = spec.by_name[name]
                d = self.defined(name)
                if f.kind == "b":
                    cache[name] = np.ma.MaskedArray(self.data[name] > 0.5, mask=~d)
                else:
                    cache[name] = masked(self.data[name], d)
            return cache[name]
        raise AttributeError(f"{type(self).__name__} has no field {name!r}")

    @property
    def state(self) -> np.ma.MaskedArray:
        """The next apex states (the ``apex`` field), masked where the stride failed."""
        return self.apex

    def row(self, i: int) -> dict[str, Any]:
        """Row ``i`` as a dict of Python scalars (``None`` where undefined).

        Parameters
        ----------
        i : int
            Row index.
        """
        step = self.spec.make_step(self.spec.step_cls, self.data[i : i + 1], self.disabled)
        out = {n: getattr(step, n) for n in self.spec.names}
        for n, v in out.items():
            if isinstance(v, tuple):
                out[n] = tuple(v)
        out["status"] = step.status
        return out

    def status_counts(self) -> dict[str, int]:
        """How many strides ended in each status (by name)."""
        codes, counts = np.unique(self.status, return_counts=True)
        return {StepStatus(int(c)).name: int(n) for c, n in zip(codes, counts)}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n={len(self)}, {self.status_counts()})"


class OutputSpec:
    """A model's stride outputs, declared once (see the module docstring).

    Parameters
    ----------
    model : str
        Model name (messages).
    fields : sequence of Out
        The fields, in record order.
    """

    def __init__(self, model: str, fields: Sequence[Out]) -> None:
        self.model = model
        self.fields = tuple(fields)
        self.by_name = {f.name: f for f in self.fields}
        if len(self.by_name) != len(self.fields) or "status" in self.by_name:
            raise ValueError(f"{model}: duplicate or reserved output field names")
        for f in self.fields:
            if f.requires is not None and (f.requires not in self.by_name or self.by_name[f.requires].kind != "b"):
                raise ValueError(f"{model}: field {f.name!r} requires {f.requires!r}, which is not a bool field")
        self.dtype = np.dtype(
            [("status", np.int64)]
            + [(f.name, np.float64, (f.size,)) if f.size > 1 else (f.name, np.float64) for f in self.fields]
        )
        self.names = tuple(f.name for f in self.fields if not f.hidden)
        self._lut: dict[str, np.ndarray] = {}
        for f in self.fields:
            lut = np.zeros(N_CODES, dtype=bool)
            for s in f.when:
                lut[int(s)] = True
            self._lut[f.name] = lut
        # flat float64 offsets of each field (the record viewed as float64; status is column 0)
        offsets = self.dtype.fields
        assert offsets is not None  # a structured dtype
        self._offset = {f.name: offsets[f.name][1] // 8 for f in self.fields}
        self._plans: dict[tuple[int, frozenset[str], tuple[bool, ...]], _Plan] = {}
        self._flag_offsets = tuple(self._offset[f.name] for f in self.fields if f.kind == "b")
        self._blank_flat = self.new(1).view(np.float64).copy()
        self._local = threading.local()
        self.step_cls: type[Step] = Step
        self.batch_cls: type[StepBatch] = StepBatch

    # -- kernel side -----------------------------------------------------------
    def new(self, n: int) -> np.ndarray:
        """``n`` zeroed output records with status NOT_COMPUTED."""
        out = np.zeros(n, dtype=self.dtype)
        out["status"] = StepStatus.NOT_COMPUTED
        return out

    # -- derived results -------------------------------------------------------
    def defined(self, name: str, data: np.ndarray, disabled: Iterable[str] = ()) -> np.ndarray:
        """Where field ``name`` of the records ``data`` is defined."""
        f = self.by_name[name]
        if f.option is not None and f.option in disabled:
            return np.zeros(len(data), dtype=bool)
        st = data["status"]
        d = self._lut[name][np.clip(st, 0, N_CODES - 1)]
        if f.requires is not None:
            d = d & (data[f.requires] > 0.5)
        return d

    def _attributes_doc(self) -> str:
        return "\n\nAttributes\n----------\n" + "\n".join(f"{f.name}\n    {f.doc}" for f in self.fields if not f.hidden)

    def step_type(self, cls: type[_StepT]) -> type[_StepT]:
        """Class decorator: make ``cls`` (a bare subclass of :class:`Step`) the scalar result dataclass.

        Adds every public field (``None`` where undefined) to ``cls`` as a frozen dataclass field,
        appends the fields' table to its docstring and sets ``__module__ = "slipkit"``.

        Parameters
        ----------
        cls : type
            A class statement deriving from :class:`Step`, with a docstring and no fields of its own.
        """
        if not issubclass(cls, Step) or cls.__dict__.get("__annotations__"):
            raise TypeError(f"{self.model}: {cls.__name__} must be a bare subclass of Step")
        cls.__annotations__ = {f.name: Any for f in self.fields if not f.hidden}
        for f in self.fields:
            if not f.hidden:
                setattr(cls, f.name, dataclasses.field(default=None))
        cls = dataclass(frozen=True)(cls)
        cls.__doc__ = (cls.__doc__ or "") + self._attributes_doc()
        cls.__module__ = "slipkit"
        self.step_cls = cls
        return cls

    def batch_type(self, cls: type[_BatchT]) -> type[_BatchT]:
        """Class decorator: bind ``cls`` (a bare subclass of :class:`StepBatch`) to this spec.

        Parameters
        ----------
        cls : type
            A class statement deriving from :class:`StepBatch`, with a docstring and
            ``__slots__ = ()`` (batches carry no per-instance dict).
        """
        if not issubclass(cls, StepBatch) or cls.__dict__.get("__slots__") != ():
            raise TypeError(f"{self.model}: {cls.__name__} must subclass StepBatch and set __slots__ = ()")
        cls.spec = self
        cls.__doc__ = (cls.__doc__ or "") + "  Every field is a masked array, (N,) or (N, n)." + self._attributes_doc()
        cls.__module__ = "slipkit"
        self.batch_cls = cls
        return cls

    def step_class(self, name: str, doc: str) -> type[Step]:
        """The scalar result dataclass built from a name (prefer the class decorator :meth:`step_type`,
        which type checkers understand)."""
        return self.step_type(type(name, (Step,), {"__doc__": doc}))

    def batch_class(self, name: str, doc: str) -> type[StepBatch]:
        """The batch result class built from a name (prefer the class decorator :meth:`batch_type`)."""
        return self.batch_type(type(name, (StepBatch,), {"__slots__": (), "__doc__": doc}))

    def _plan(self, code: int, disabled: frozenset[str], flags: tuple[bool, ...]) -> _Plan:
        key = (code, disabled, flags)
        plan = self._plans.get(key)
        if plan is None:
            fl = dict(zip([f.name for f in self.fields if f.kind == "b"], flags))
            floats: list[tuple[str, int]] = []
            bools: list[tuple[str, int]] = []
            vecs: list[tuple[str, int, int, Any]] = []
            for f in self.fields:
                if f.hidden or not self._lut[f.name][code]:
                    continue
                if f.option is not None and f.option in disabled:
                    continue
                if f.requires is not None and not fl[f.requires]:
                    continue
                off = self._offset[f.name]
                if f.size > 1:
                    vecs.append((f.name, off, off + f.size, f.record or tuple))
                elif f.kind == "b":
                    bools.append((f.name, off))
                else:
                    floats.append((f.name, off))
            base: dict[str, Any] = dict.fromkeys(self.names)
            base["status"] = _STATUS[code]
            plan = self._plans[key] = (base, tuple(floats), tuple(bools), tuple(vecs))
        return plan

    def scratch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A per-thread one-record buffer for scalar steps: (record array, its float64 view, int64 view).

        Reset it with :meth:`reset_scratch` before each kernel call.
        """
        loc = self._local
        buf = getattr(loc, "buf", None)
        if buf is None:
            flat = self._blank_flat.copy()
            buf = loc.buf = (flat.view(self.dtype), flat, flat.view(np.int64))
        return buf

    def reset_scratch(self, flat: np.ndarray) -> None:
        """Zero a scratch record (status NOT_COMPUTED)."""
        flat[:] = self._blank_flat

    def step_from_scratch(
        self, cls: type[_StepT], flat: np.ndarray, ints: np.ndarray, disabled: frozenset[str] = frozenset()
    ) -> _StepT:
        """The scalar result held in a scratch record (see :meth:`scratch`)."""
        return self._step(cls, int(ints[0]), flat.tolist(), disabled)

    def make_step(self, cls: type[_StepT], rec: np.ndarray, disabled: frozenset[str] = frozenset()) -> _StepT:
        """The scalar result of the one-record array ``rec``."""
        return self._step(cls, int(rec.view(np.int64)[0]), rec.view(np.float64).tolist(), disabled)

    def _step(self, cls: type[_StepT], code: int, vals: list[Any], disabled: frozenset[str]) -> _StepT:
        fo = self._flag_offsets
        flags = (vals[fo[0]] > 0.5,) if len(fo) == 1 else tuple(vals[o] > 0.5 for o in fo)
        base, floats, bools, vecs = self._plan(code, disabled, flags)
        d = base.copy()
        for name, off in floats:
            d[name] = vals[off]
        for name, off in bools:
            d[name] = vals[off] > 0.5
        for name, a, b, rec in vecs:
            d[name] = rec(vals[a:b]) if rec is tuple else rec(*vals[a:b])
        obj: _StepT = object.__new__(cls)
        obj.__dict__.update(d)
        return obj

    def make_batch(self, cls: type[_BatchT], data: np.ndarray, disabled: frozenset[str] = frozenset()) -> _BatchT:
        """The batch result of the records ``data``."""
        return cls(data, disabled)

    def table(self) -> str:
        """A plain-text table of the fields (for docstrings and docs)."""
        rows = ["field | size | defined for | doc", "---|---|---|---"]
        for f in self.fields:
            if f.hidden:
                continue
            when = (
                "all but " + ", ".join(sorted(s.name for s in statuses_except() - f.when))
                if len(f.when) > len(StepStatus) // 2
                else ", ".join(sorted(s.name for s in f.when))
            )
            extra = (f"; needs {f.requires}" if f.requires else "") + (f"; option {f.option}" if f.option else "")
            rows.append(f"{f.name} | {f.size} | {when}{extra} | {f.doc}")
        return "\n".join(rows)
