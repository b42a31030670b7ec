"""The return-map contract shared by every model, exact or approximate.

A *return map* takes the state at one Poincaré section (the apex) and a control,
and returns the state at the next apex together with the event times of the
stride and a typed :class:`StepStatus`.  Exact and approximate maps implement
the same contract, so every controller and analysis in :mod:`slipkit.control`
and :mod:`slipkit.analysis` runs on either.

Every map of slipkit is a :class:`KernelMap`: it declares its inputs
(:class:`~slipkit.inputs.InputSpec`) and outputs (:class:`~slipkit.outputs.OutputSpec`)
and implements the kernel call ``_rows``; validation, broadcasting, the scalar and batch
paths, ``sample_inputs`` and :class:`SupportsTracking` come from the declarations
(``docs/architecture.md``, ``docs/conventions.md``).  :class:`ReturnMap` is the abstract
contract a hand-written map may implement instead:

1. Set the class attributes ``map_id`` (registry id) and ``is_exact``.
2. Implement ``_validate(state, control)``: return the normalised inputs or raise
   :class:`~slipkit.errors.ParameterError` naming the argument.
3. Implement ``_step(state, control) -> Step`` for one validated stride.
4. Implement ``_step_batch(states, controls) -> StepBatch`` (compiled or
   vectorised); row ``i`` must equal ``step(states[i], controls[i])``.
5. Implement ``sample_inputs(n, rng)``: valid inputs drawn from the paper's
   ranges (used by :func:`slipkit.conformance.check_return_map`).
6. Physical failures are statuses; numerical failures are the codes >= 100.
   Neither is ever a NaN: a failed scalar step reports ``None`` for the
   quantities it could not compute, a failed batch row is masked.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar, NamedTuple, Protocol, cast, runtime_checkable

import numpy as np

from .errors import ParameterError, ParameterTypeError
from .inputs import Extra, InputSpec
from .outputs import Step, StepBatch, masked
from .params import check_int, check_value
from .status import StepStatus

__all__ = [
    "StepStatus",
    "Step",
    "StepBatch",
    "ReturnMap",
    "KernelMap",
    "as_rows",
    "SupportsJacobian",
    "SupportsTracking",
    "TrackingMap",
    "TerrainTrackingMap",
    "LegParams",
    "SupportsCompiledPlanning",
    "SupportsCompiledApexPlanning",
    "SupportsCompiledSequencePlanning",
    "ResidualProblem",
    "register_map",
    "registry",
    "masked",
]


class ReturnMap(ABC):
    """Apex-to-apex map ``P(state, control) -> next state`` (see module docstring)."""

    map_id: ClassVar[str]
    is_exact: ClassVar[bool]

    def step(self, state: Any, control: Any) -> Step:
        """One stride from ``state`` under ``control``.

        Parameters
        ----------
        state : Any
            The apex state (model-specific record or tuple).
        control : Any
            The stride's control (model-specific record or tuple).
        """
        s, u = self._validate(state, control)
        return self._step(s, u)

    def step_batch(self, states: Any, controls: Any) -> StepBatch:
        """A batch of independent strides; row ``i`` equals ``step(states[i], controls[i])``.

        Parameters
        ----------
        states : array_like
            One state per row.
        controls : array_like
            One control per row.
        """
        s, u = self._validate_batch(states, controls)
        return self._step_batch(s, u)

    @abstractmethod
    def _validate(self, state: Any, control: Any) -> tuple[Any, Any]: ...

    @abstractmethod
    def _validate_batch(self, states: Any, controls: Any) -> tuple[np.ndarray, np.ndarray]: ...

    @abstractmethod
    def _step(self, state: Any, control: Any) -> Step: ...

    @abstractmethod
    def _step_batch(self, states: np.ndarray, controls: np.ndarray) -> StepBatch: ...

    @abstractmethod
    def sample_inputs(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``n`` valid (states, controls) drawn from the paper's ranges.

        Parameters
        ----------
        n : int
            Number of samples.
        rng : numpy.random.Generator
            Random source.
        """


def as_rows(name: str, a: Any, width: int) -> np.ndarray:
    """``a`` as a C-contiguous (N, width) float array; (width,) is one row.

    Wrong types (strings, bools, complex, objects) raise :class:`ParameterTypeError`,
    other shapes :class:`ParameterError`: nothing is silently reshaped or truncated.

    Parameters
    ----------
    name : str
        Argument name (for the message).
    a : array_like
        The rows.
    width : int
        Entries per row.
    """
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        why = "bools are not numbers" if arr.dtype.kind == "b" else "no strings, complex or objects"
        raise ParameterTypeError(f"{name} must hold real numbers, got dtype {arr.dtype} ({why})", argument=name)
    if arr.ndim == 1 and arr.shape[0] == width:
        arr = arr.reshape(1, width)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ParameterError(f"{name} has shape {arr.shape}; expected (N, {width}) or ({width},)", argument=name)
    return np.ascontiguousarray(arr, dtype=np.float64)


_F8 = np.dtype(np.float64)
#: an extra not given (``None`` is a value: the default only for an extra whose declared default is None)
_MISSING = object()


def _inside(e: Extra, v: float) -> bool:
    """Whether the float ``v`` lies in the extra's declared range (NaN never does)."""
    lo_ok = v > e.lo if e.closed[0] == "(" else v >= e.lo
    hi_ok = v < e.hi if e.closed[1] == ")" else v <= e.hi
    return lo_ok and hi_ok and math.isfinite(v)


def _fmt_range(lo: float, hi: float, closed: str) -> str:
    return f"{closed[0]}{lo:g}, {hi:g}{closed[1]}"


class KernelMap(ReturnMap):
    """A return map backed by compiled row kernels, with its inputs and outputs declared once.

    Every map of slipkit is one (see ``docs/architecture.md`` and ``docs/conventions.md``).
    A subclass sets

    * ``map_id``, ``is_exact``;
    * ``outputs``: the :class:`~slipkit.outputs.OutputSpec` (its step and batch classes generated);
    * ``inputs``: the :class:`~slipkit.inputs.InputSpec` (state and control fields, extras such
      as ``ground``, tracked outputs);

    and implements ``_rows(S, U, X, out, serial)``, which fills the output records ``out`` for
    validated rows of states ``S`` (N, state_dim) and controls ``U`` (N, control_dim); ``X`` holds
    the declared extras in order (each a float or int for every row, or an (N,) array) and
    ``serial`` says whether the batch is below ``serial_below`` rows (run the serial kernel: a thread
    launch costs more than a few strides).  Optionally ``_one(s, u, X, rec)`` is the scalar kernel
    call on lists of floats (default: ``_rows`` on one-row arrays), ``_check(S, U)`` adds
    cross-field checks, and ``_extra_default(name)`` gives an extra's map-dependent default.

    From the declaration come validation (a :class:`~slipkit.errors.ParameterError` whose
    ``argument`` names the field, e.g. ``"state.y"``, and ``row`` the batch row), broadcasting
    (one state or one control row against many), the one-dimensional rule (a map with one state
    and one control field accepts scalars, (N,) arrays and (N, 1) columns alike),
    ``sample_inputs``, and :class:`SupportsTracking` (``control_bounds`` from the controls'
    planning ranges, ``tracked``/``tracked_state``/``tracked_scales`` from the declared tracked
    fields; every state field, unit scale, when none are declared).

    Parameters
    ----------
    params : optional
        The model's parameter record (``inputs.params``; its default when None).  A map whose
        ``inputs.params`` is None takes none.
    """

    outputs: ClassVar[Any]
    inputs: ClassVar[InputSpec]
    #: batches smaller than this run the serial kernel.  Each map sets it so that a threaded batch
    #: holds a few milliseconds of serial work: on a busy machine a thread launch can wait a
    #: scheduler slice for its core, and a batch shorter than that ran slower on 2 threads than on 1
    #: (``benchmarks/bench_threads.py``): ~256 rows for strides of ~10 µs, ~64 for ~100 µs.
    serial_below: ClassVar[int] = 32
    _disabled: frozenset = frozenset()
    params: Any = None
    #: per group: (width, lower bounds, upper bounds, {short width: default tail}) of the scalar path
    _fast: dict[str, tuple[int, list[float], list[float], dict[int, list[float]]]] | None = None
    _nx: int = 0

    def __init__(self, params: Any = None) -> None:
        ptype = self.inputs.params
        if ptype is not None:
            if params is None:
                params = ptype()
            if not isinstance(params, ptype):
                raise ParameterError(f"params = {params!r} is not a {ptype.__name__}", argument="params")
        self.params = params
        self._bind()

    # -- the resolved declaration ------------------------------------------------------------
    def _bind(self) -> dict[str, Any]:
        """Resolve the declared bounds for ``self.params`` (done once, at the first call if not in __init__)."""
        spec = self.inputs
        b = spec.bounds(self.params)
        tail = {w: b["state_default"][w:].tolist() for w in spec.short}
        d: dict[str, Any] = dict(
            b,
            sw=spec.state_dim,
            cw=spec.control_dim,
            one=spec.one_dimensional,
            s_lo=b["state_in_lo"].tolist(),
            s_hi=b["state_in_hi"].tolist(),
            u_lo=b["control_in_lo"].tolist(),
            u_hi=b["control_in_hi"].tolist(),
            tail=tail,
            extras=spec.extras,
            n_extras=len(spec.extras),
            tracked=np.array(spec.tracked_index or range(spec.state_dim), dtype=np.int64),
            scales=b["scales"] if spec.tracked else np.ones(spec.state_dim),
        )
        self.__dict__["_decl"] = d
        self._nx = len(spec.extras)
        self._fast = {"state": (d["sw"], d["s_lo"], d["s_hi"], tail), "control": (d["cw"], d["u_lo"], d["u_hi"], {})}
        return d

    @property
    def _d(self) -> dict[str, Any]:
        d = self.__dict__.get("_decl")
        return d if d is not None else self._bind()

    # -- scalar inputs ----------------------------------------------------------------------
    def _scalar_row(self, group: str, value: Any) -> Sequence[float]:
        """One state or control as a sequence of floats in range (read only), or a ParameterError naming the field."""
        fast = self._fast
        if fast is None:
            self._bind()
            fast = cast(dict, self._fast)
        w, lo, hi, tail = fast[group]
        t = type(value)
        if t is float or t is np.float64:
            if w == 1 and lo[0] <= value <= hi[0]:
                return [float(value)]
            v: Any = [value] if w == 1 else value
        elif t is tuple or t is list or isinstance(value, tuple):
            v = value
        elif t is np.ndarray:
            # one record: a 0-d array (1-D maps), a 1-d row, or a single row of a 2-d array
            v = value.reshape(-1).tolist() if value.ndim <= 1 or value.shape[0] == 1 else value.tolist()
        else:
            v = [value] if w == 1 else value
        if isinstance(v, (tuple, list)):
            n = len(v)
            if n != w and n in tail:
                v = [*v, *tail[n]]
                n = w
            if n == w:
                for x, a, z in zip(v, lo, hi):
                    if not (isinstance(x, float) and a <= x <= z):  # numpy float64 is a float
                        return self._scalar_row_slow(group, v)
                return v  # the caller's own sequence: the kernel calls only read it (no copy on the lean path)
        spec = self.inputs
        names = spec.state_names if group == "state" else spec.control_names
        widths = (w, *spec.short) if group == "state" else (w,)
        rec = spec.state if group == "state" else spec.control
        raise ParameterError(
            f"{group} = {value!r} must be {' or '.join(map(str, widths))} numbers ({rec.__name__}: {', '.join(names)})",
            argument=group,
        )

    def _scalar_row_slow(self, group: str, v: Sequence[Any]) -> list[float]:
        spec = self.inputs
        d = self._d
        fields = spec.state_fields if group == "state" else spec.control_fields
        labels = spec.state_labels if group == "state" else spec.control_labels
        lo, hi = d[f"{group}_lo"], d[f"{group}_hi"]
        out = []
        for x, f, lab, a, z in zip(v, fields, labels, lo, hi):
            try:
                out.append(check_value(lab, x, float(a), float(z), f.closed, f.unit, spec.where, f.hint))
            except ParameterError as e:
                e.argument = f"{group}.{f.name}"
                raise
        return out

    def _defaults(self) -> tuple:
        """The extras' values when none is given (resolved once: a map's own defaults are set in its __init__)."""
        x = self.__dict__.get("_xdef")
        if x is None:
            x = self.__dict__["_xdef"] = tuple(self._extra_default(e.name) for e in self.inputs.extras)
        return x

    def _scalar_extras(self, extras: dict[str, Any]) -> tuple:
        d = self._d
        if not extras:
            return self._defaults()
        X = []
        for e in d["extras"]:
            v = extras.pop(e.name, _MISSING)
            if v is _MISSING or (v is None and e.default is None):  # None means "the default" only where it is
                X.append(self._extra_default(e.name))
                continue
            self._refuse(e.name)
            X.append(v if e.kind == "f" and type(v) is float and _inside(e, v) else self._extra_value(e, v))
        if extras:
            self._unknown_extras(extras)
        return tuple(X)

    def _extra_value(self, e: Extra, v: Any) -> Any:
        if e.kind == "f":
            return check_value(e.name, v, e.lo, e.hi, e.closed, e.unit, self.inputs.where)
        return check_int(e.name, v, e.lo, e.hi, self.inputs.where)

    def _unknown_extras(self, extras: dict[str, Any]) -> None:
        allowed = self.inputs.extra_names
        name = sorted(extras)[0]
        raise ParameterError(
            f"{name} = {extras[name]!r}: {type(self).__name__} takes "
            + (f"the keyword inputs {', '.join(allowed)}" if allowed else "no keyword inputs"),
            argument=name,
        )

    def _refuse(self, name: str) -> None:
        """Raise if this map instance takes no value for its declared extra ``name`` (none refused by default)."""

    def _extra_default(self, name: str) -> Any:
        """The value of extra ``name`` when not given (the declared default; maps override for their own)."""
        for e in self.inputs.extras:
            if e.name == name:
                return e.default
        raise KeyError(name)

    # -- batch inputs -----------------------------------------------------------------------
    def _batch_rows(self, group: str, a: Any) -> np.ndarray:
        d = self._d
        w = d["sw"] if group == "state" else d["cw"]
        if type(a) is np.ndarray and a.ndim == 2 and a.shape[1] == w and a.dtype == _F8 and a.flags.c_contiguous:
            return a
        arr = np.asarray(a)
        if arr.dtype.kind not in "fiu":
            why = "bools are not numbers" if arr.dtype.kind == "b" else "no strings, complex or objects"
            raise ParameterTypeError(f"{group} must hold real numbers, got dtype {arr.dtype} ({why})", argument=group)
        if w == 1 and arr.ndim <= 1:
            arr = arr.reshape(-1, 1)  # one-dimensional maps: a scalar is one row, an (N,) array N rows
        elif arr.ndim == 1:
            arr = arr.reshape(1, -1)
        if group == "state" and arr.ndim == 2 and arr.shape[1] in d["tail"]:
            full = np.empty((arr.shape[0], w))
            full[:, : arr.shape[1]] = arr
            full[:, arr.shape[1] :] = d["tail"][arr.shape[1]]
            arr = full
        if arr.ndim != 2 or arr.shape[1] != w:
            spec = self.inputs
            widths = (w, *spec.short) if group == "state" else (w,)
            shapes = " or ".join(f"(N, {k})" for k in widths)
            one = ", a scalar or (N,)" if w == 1 else f" or ({w},)"
            raise ParameterError(f"{group} has shape {np.shape(a)}; expected {shapes}{one}", argument=group)
        return np.ascontiguousarray(arr, dtype=np.float64)

    def _range_error(self, group: str, A: np.ndarray) -> None:
        """Raise naming the first row and field of ``A`` outside its declared range (NaN included)."""
        spec = self.inputs
        d = self._d
        inside = (A >= d[f"{group}_in_lo"]) & (A <= d[f"{group}_in_hi"])
        if inside.all():
            return
        i, j = (int(v[0]) for v in np.nonzero(~inside))
        f = (spec.state_fields if group == "state" else spec.control_fields)[j]
        lab = (spec.state_labels if group == "state" else spec.control_labels)[j]
        v = float(A[i, j])
        u = f" {f.unit}" if f.unit else ""
        rng = _fmt_range(float(d[f"{group}_lo"][j]), float(d[f"{group}_hi"][j]), f.closed)
        what = "is not finite; allowed" if not math.isfinite(v) else "is outside"
        raise ParameterError(
            f"{lab}[{i}] = {v!r}{u} {what} {rng} ({spec.where}){'; ' + f.hint if f.hint else ''}",
            argument=f"{group}.{f.name}",
            row=i,
        )

    def _batch_extras(self, extras: dict[str, Any], n: int) -> tuple:
        d = self._d
        if not extras:
            return self._defaults()
        said = {}
        if "seeds" in extras and "seed" not in extras:
            extras["seed"] = extras.pop("seeds")  # the plural spelling of the batch's per-row seeds
            said["seed"] = "seeds"
        X = []
        for e in d["extras"]:
            v = extras.pop(e.name, _MISSING)
            name = said.get(e.name, e.name)
            if v is _MISSING or (v is None and e.default is None):
                X.append(self._extra_default(e.name))
                continue
            self._refuse(e.name)
            if e.kind == "f" and type(v) is float and _inside(e, v):
                X.append(v)
                continue
            if np.ndim(v) == 0:
                X.append(self._extra_value(e, v.item() if isinstance(v, np.ndarray) else v))
                continue
            arr = np.asarray(v)
            if arr.dtype.kind not in ("fiu" if e.kind == "f" else "iu"):
                what = "real numbers" if e.kind == "f" else "integers"
                raise ParameterTypeError(f"{name} must hold {what}, got dtype {arr.dtype}", argument=e.name)
            if arr.shape != (n,):
                raise ParameterError(
                    f"{name} has shape {arr.shape}; expected a scalar or ({n},) (one per row)", argument=e.name
                )
            if e.kind == "i" and arr.dtype.kind == "u" and arr.size and arr.max() > np.iinfo(np.int64).max:
                i = int(np.argmax(arr))  # checked before the cast to int64 (which would wrap it)
                raise ParameterError(
                    f"{name}[{i}] = {arr[i].item()!r} is outside [{int(e.lo)}, {int(e.hi)}]", argument=e.name, row=i
                )
            arr = np.ascontiguousarray(arr, dtype=np.float64 if e.kind == "f" else np.int64)
            lo_ok = arr > e.lo if e.closed[0] == "(" else arr >= e.lo
            hi_ok = arr < e.hi if e.closed[1] == ")" else arr <= e.hi
            good = lo_ok & hi_ok & (np.isfinite(arr) if e.kind == "f" else True)
            if not good.all():
                i = int(np.flatnonzero(~good)[0])
                u = f" {e.unit}" if e.unit else ""
                lo, hi = (f"{int(b)}" if e.kind == "i" else f"{b:g}" for b in (e.lo, e.hi))
                raise ParameterError(
                    f"{name}[{i}] = {arr[i].item()!r}{u} is outside {e.closed[0]}{lo}, {hi}{e.closed[1]}",
                    argument=e.name,
                    row=i,
                )
            X.append(arr)
        if extras:
            self._unknown_extras(extras)
        return tuple(X)

    # -- the contract -------------------------------------------------------------------------
    def _validate(self, state: Any, control: Any) -> tuple[np.ndarray, np.ndarray]:
        """One state and one control as (1, state_dim) and (1, control_dim) arrays."""
        s = self._scalar_row("state", state)
        u = self._scalar_row("control", control)
        S, U = np.array([s]), np.array([u])
        self._check(S, U)
        return S, U

    def _validate_batch(self, states: Any, controls: Any) -> tuple[np.ndarray, np.ndarray]:
        d = self._d
        S = self._batch_rows("state", states)
        U = self._batch_rows("control", controls)
        n, m = S.shape[0], U.shape[0]
        if n != m:
            if m == 1:
                U = np.ascontiguousarray(np.broadcast_to(U, (n, d["cw"])))
            elif n == 1:
                S = np.ascontiguousarray(np.broadcast_to(S, (m, d["sw"])))
            else:
                raise ParameterError(
                    f"state has {n} rows but control has {m}; they must match (or one of them be one row)",
                    argument="control",
                )
        if S.shape[0] == 1:
            s, u = S[0].tolist(), U[0].tolist()
            if all(a <= x <= z for x, a, z in zip(s, d["s_lo"], d["s_hi"])) and all(
                a <= x <= z for x, a, z in zip(u, d["u_lo"], d["u_hi"])
            ):
                self._check(S, U)
                return S, U
        elif ((S >= d["state_in_lo"]) & (S <= d["state_in_hi"])).all() and (
            (U >= d["control_in_lo"]) & (U <= d["control_in_hi"])
        ).all():
            self._check(S, U)
            return S, U
        self._range_error("state", S)
        self._range_error("control", U)
        self._check(S, U)
        return S, U

    def _check(self, S: np.ndarray, U: np.ndarray) -> None:
        """Cross-field checks of validated rows (raise ParameterError); none by default."""

    def step(self, state: Any, control: Any, **extras: Any) -> Step:
        """One stride from ``state`` under ``control`` (see the map's declared inputs).

        Parameters
        ----------
        state : Any
            The state: a record, a sequence of its fields, or (one-dimensional maps) a number.
        control : Any
            The control, likewise.
        **extras : Any
            The map's declared keyword inputs (``ground``, ``seed``, ...).
        """
        s = self._scalar_row("state", state)
        u = self._scalar_row("control", control)
        X = self._scalar_extras(extras) if extras else (self._defaults() if self._nx else ())
        spec = self.outputs
        rec, flat, ints = spec.scratch()
        spec.reset_scratch(flat)
        self._one(s, u, X, rec)
        return spec.step_from_scratch(spec.step_cls, flat, ints, self._disabled)

    def step_batch(self, states: Any, controls: Any, **extras: Any) -> StepBatch:
        """A batch of independent strides; row ``i`` equals ``step(states[i], controls[i], ...)``.

        Parameters
        ----------
        states : array_like
            (N, state_dim) rows (one row broadcasts; one-dimensional maps also take (N,)).
        controls : array_like
            (N, control_dim) rows, or one row for every state.
        **extras : Any
            The map's declared keyword inputs, each a scalar for every row or one per row (N,).
        """
        S, U = self._validate_batch(states, controls)
        n = S.shape[0]
        X = self._batch_extras(extras, n) if (extras or self._nx) else ()
        out = self.outputs.new(n)
        self._rows(S, U, X, out, n < self.serial_below)
        return self.outputs.batch_cls(out, self._disabled)

    def _one(self, s: Sequence[float], u: Sequence[float], X: tuple, rec: np.ndarray) -> None:
        """The scalar kernel call on the one-record scratch array ``rec`` (default: ``_rows`` on one row)."""
        S, U = np.array([s]), np.array([u])
        self._check(S, U)
        self._rows(S, U, X, rec, True)

    def _rows(self, S: np.ndarray, U: np.ndarray, X: tuple, out: np.ndarray, serial: bool) -> None:
        raise NotImplementedError

    def _step(self, state: Any, control: Any) -> Step:
        return self.step(state, control)

    def _step_batch(self, states: Any, controls: Any) -> StepBatch:
        return self.step_batch(states, controls)

    def sample_inputs(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``n`` valid (states, controls) rows, (n, state_dim) and (n, control_dim), from the declared sampling ranges.

        Parameters
        ----------
        n : int
            Number of samples.
        rng : numpy.random.Generator
            Random source.
        """
        return self.inputs.sample(n, rng, self.params)

    # -- SupportsTracking from the declaration --------------------------------------------------
    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The planning box of one control: each control field's declared planning range."""
        d = self._d
        return d["plan_lo"].copy(), d["plan_hi"].copy()

    def tracked(self, batch: StepBatch) -> np.ndarray:
        """(N, m) plain array of the tracked fields of the next state, 0 where the stride failed.

        Parameters
        ----------
        batch : StepBatch
            Result of :meth:`step_batch`.
        """
        v = batch.values("apex")
        return v.reshape(-1, 1) if v.ndim == 1 else v[:, self._d["tracked"]]

    def tracked_state(self, state: Any) -> np.ndarray:
        """(m,) the tracked fields of one state.

        Parameters
        ----------
        state : Any
            A state (as :meth:`step` takes it).
        """
        return np.array(self._scalar_row("state", state))[self._d["tracked"]]

    @property
    def tracked_scales(self) -> np.ndarray:
        """(m,) scales of the tracked fields (the declared ones; 1 when none are declared)."""
        return self._d["scales"].copy()


@runtime_checkable
class SupportsJacobian(Protocol):
    """A map that provides its own Jacobian with respect to state and control."""

    def jacobian(self, state: Any, control: Any) -> tuple[np.ndarray, np.ndarray]: ...


@runtime_checkable
class SupportsTracking(Protocol):
    """What a model tells a controller: its control box, the apex outputs tracked and their scales.

    Controllers in :mod:`slipkit.control` read these instead of model-specific fields.

    * ``control_bounds()`` -> (lo, hi): arrays of the planning box of one control;
    * ``tracked(batch)`` -> (N, m) plain array of the tracked outputs of the next apex
      (active SLIP: (y, ẋ); SLIP-SCM: y), 0 where the stride failed;
    * ``tracked_scales`` -> (m,) scales that make the tracked outputs dimensionless in a cost;
    * ``tracked_state(state)`` -> (m,) the tracked outputs of one state (the apex reached).
    """

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    def tracked(self, batch: Any) -> np.ndarray: ...

    def tracked_state(self, state: Any) -> np.ndarray: ...

    @property
    def tracked_scales(self) -> np.ndarray: ...


class TrackingMap(SupportsTracking, Protocol):
    """A return map that implements :class:`SupportsTracking`: the map the controllers take.

    A static type (a :class:`ReturnMap` that is also :class:`SupportsTracking`); the
    controllers check :class:`SupportsTracking` at run time.
    """

    def step(self, state: Any, control: Any) -> Step:
        """One stride (:meth:`ReturnMap.step`).

        Parameters
        ----------
        state : Any
            The apex state.
        control : Any
            The stride's control.
        """
        ...

    def step_batch(self, states: Any, controls: Any) -> StepBatch:
        """A batch of independent strides (:meth:`ReturnMap.step_batch`).

        Parameters
        ----------
        states : array_like
            One state per row.
        controls : array_like
            One control per row.
        """
        ...


class LegParams(Protocol):
    """The parameters a terrain run reads from a map: leg length and gravity (for the touchdown point)."""

    @property
    def ell0(self) -> float:
        """Rest leg length [m]."""
        ...

    @property
    def g(self) -> float:
        """Gravity [m/s²]."""
        ...


class TerrainTrackingMap(TrackingMap, Protocol):
    """A tracking map whose strides land on (and take off from) a given ground height (the active-SLIP maps).

    What the terrain runs of :mod:`slipkit.control` need: ``step(state, control, ground=h)``
    and ``step_batch(states, controls, ground=h)`` (``h`` a float, for the batch also one per
    row), and ``params`` with the leg length ``ell0`` and gravity ``g`` that locate the
    touchdown on the terrain.  A static type, like :class:`TrackingMap`.
    """

    @property
    def params(self) -> LegParams:
        """The model parameters (at least ``ell0`` and ``g``)."""
        ...

    def step(self, state: Any, control: Any, *, ground: float = 0.0) -> Step:
        """One stride landing on (and taking off from) the ground height ``ground``.

        Parameters
        ----------
        state : Any
            The apex state, world coordinates.
        control : Any
            The stride's control.
        ground : float, optional
            Ground height [m] (default 0); every height output is in world coordinates.
        """
        ...

    def step_batch(self, states: Any, controls: Any, *, ground: Any = 0.0) -> StepBatch:
        """A batch of strides, each on the ground height ``ground``.

        Parameters
        ----------
        states : array_like
            One state per row, world coordinates.
        controls : array_like
            One control per row.
        ground : float or array_like, optional
            Ground height [m] for every row, or one per row (default 0).
        """
        ...


class ResidualProblem(NamedTuple):
    """A planning problem as a map states it: a compiled residual kernel and its argument record.

    ``rows(U, args, R, ok)`` fills the residual rows ``R`` (B, ``n_res``) and a failure code
    per row ``ok`` (B,) for the control rows ``U`` (B, ``n_u``); ``args`` is everything else
    the rollout needs (start state, target, parameters, scratch records), one tuple numba
    takes as one argument.  The optimisers of :mod:`slipkit.control` (the multi-start
    projected Levenberg–Marquardt, the box LM) are compiled on ``rows`` and minimise Σ r²
    with no Python call per evaluation; the map states the problem, the controller solves it.
    """

    rows: Any
    args: tuple
    n_res: int
    n_u: int
    #: the largest batch of control rows ``args`` has scratch for (the kernel does not check)
    max_rows: int

    def residuals(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R, ok) of the control rows ``U`` (B, n_u), B <= ``max_rows``: one call of the compiled ``rows``."""
        U = np.ascontiguousarray(U, dtype=float).reshape(-1, self.n_u)
        if U.shape[0] > self.max_rows:
            raise ParameterError(f"U has {U.shape[0]} rows; this problem has scratch for max_rows = {self.max_rows}")
        R = np.empty((U.shape[0], self.n_res))
        ok = np.empty(U.shape[0], dtype=np.int64)
        self.rows(U, self.args, R, ok)
        return R, ok


@runtime_checkable
class SupportsCompiledApexPlanning(Protocol):
    """The one-jump part of :class:`SupportsCompiledPlanning`: eq. (16) residuals as a compiled problem.

    What :class:`slipkit.control.ApexController` (``solver="lm"``) needs to plan with no Python per
    map call, on flat ground (``ground`` 0 and no ``band`` are all a map without terrain has to
    take; it raises :class:`~slipkit.errors.ParameterError` on others).  Implemented by the
    active-SLIP approximate maps (inside :class:`SupportsCompiledPlanning`) and by the hopper's
    approximate map (:class:`slipkit.hopper.HopperApproxMap`, whose apex is its 9-number record or
    the COM's (x, y, ẋ)).  The methods are those of :class:`SupportsCompiledPlanning`.
    """

    def apex_problem(
        self,
        apex: Any,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        max_rows: int = 32,
        safe: bool = False,
    ) -> ResidualProblem: ...

    def apex_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        safe: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]: ...


@runtime_checkable
class SupportsCompiledSequencePlanning(Protocol):
    """The horizon part of :class:`SupportsCompiledPlanning`: eq. (19) over N jumps as a compiled problem.

    What :class:`slipkit.control.FootholdPlanner` needs to plan with no Python per map call:
    ``sequence_problem`` and ``sequence_residuals`` as described in
    :class:`SupportsCompiledPlanning`.  Implemented by the active-SLIP approximate maps and by
    the exact map (:class:`slipkit.aslip.AslipExactMap`, its compiled stride rolled out jump by
    jump: the numeric planner), which has no compiled one-jump (eq. 16) path.
    """

    def sequence_problem(
        self,
        apex: Any,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> ResidualProblem: ...

    def sequence_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@runtime_checkable
class SupportsCompiledPlanning(SupportsCompiledApexPlanning, Protocol):
    """A map with a compiled planning path: many candidate controls per call, no Python per map call.

    A capability, not a requirement: the controllers of :mod:`slipkit.control` use it
    when the planning map has it (``isinstance(m, SupportsCompiledPlanning)``) and
    otherwise fall back to ``step_batch``.  Implemented by the active-SLIP approximate
    maps (:mod:`slipkit.aslip.maps`); the exact map has only the horizon part
    (:class:`SupportsCompiledSequencePlanning`, for the foothold planner).  The map states residuals
    and rollouts; the optimisers live in :mod:`slipkit.control` (compiled on the map's
    residual kernel, :func:`slipkit.control._kernels.solve_starts` and
    :func:`~slipkit.control._kernels.solve_box`).  Conventions: apex states
    (x, y, ẋ) in world coordinates, a jump lands on (and takes off from) the ground
    ``ground``; targets (y_des above that ground, ẋ_des); residuals are dimensionless
    (divided by ``tracked_scales``; eq. 16 is J = 100 ``|r|``), a failed jump's are
    :data:`slipkit.control._kernels.FAIL_RES`.

    * ``apex_problem(apex, target, ground=0.0, band=None, recourse=None) -> ResidualProblem``:
      eq. (16) residual rows (B, 2) and ok (B,) int for control rows U (B, 3); with a ``band``
      (height offsets [m]) a row also fails unless its jump survives a landing on every
      ``ground + band[k]``, re-choosing the controls of a ``recourse`` row (Q, 3; NaN: keep
      the planned value) at touchdown if needed; with a band or ``safe``, with the map's
      robust-planning margins.  ``apex_residuals(apex, U, target, ground, band, recourse,
      safe) -> (R, ok)`` evaluates it once.
    * ``touchdown_problem(apex, theta_td, ground, target, max_rows, safe=True) -> ResidualProblem``:
      eq. (16) residual rows (B, 2) of the stance controls (B, 2) with θ_TD fixed, landing on
      ``ground`` (the touchdown re-plan); ``safe``: with the map's robust-planning margins.
    * ``sequence_problem(apex, horizon, terrain, footholds, j_prev, skip, y_des, w_y, w_xd)
      -> ResidualProblem``: eq. (19) residual rows (B, 2N + 1) of control sequences (B, 3N)
      on a :class:`~slipkit.terrain.Piecewise` terrain, the failure code of a row its first
      failing jump (N: none).  ``sequence_residuals(apex, U, horizon, terrain, footholds,
      j_prev, skip, y_des, w_y, w_xd) -> (R, nfail, ends)`` is the batched rollout (all
      threads for large batches), with each row's last apex and last aimed foothold (B, 4).
    * ``stance_lc2(apex, control, ground, target, n_scan, iters) -> (ℓ_c2, J_before, J_after)``:
      the in-stance ℓ_c2 update of Sec. VI-A (J in %, never worse than the planned ℓ_c2).
    """

    def apex_problem(
        self,
        apex: Any,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        max_rows: int = 32,
        safe: bool = False,
    ) -> ResidualProblem: ...

    def apex_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        target: Any,
        ground: float = 0.0,
        band: Any = None,
        recourse: Any = None,
        safe: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]: ...

    def sequence_problem(
        self,
        apex: Any,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> ResidualProblem: ...

    def sequence_residuals(
        self,
        apex: Any,
        U: np.ndarray,
        horizon: int,
        terrain: Any,
        footholds: np.ndarray,
        j_prev: int,
        skip: bool,
        y_des: float,
        w_y: float,
        w_xd: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def stance_lc2(
        self, apex: Any, control: Any, ground: float, target: Any, n_scan: int, iters: int
    ) -> tuple[float, float, float]: ...

    def touchdown_problem(
        self, apex: Any, theta_td: float, ground: float, target: Any, max_rows: int = 64, safe: bool = True
    ) -> ResidualProblem: ...


_REGISTRY: dict[str, type[ReturnMap]] = {}


def register_map(cls: type[ReturnMap]) -> type[ReturnMap]:
    """Class decorator: add a map to the registry under ``cls.map_id``."""
    if cls.map_id in _REGISTRY and _REGISTRY[cls.map_id] is not cls:
        raise ValueError(f"map id {cls.map_id!r} registered twice")
    _REGISTRY[cls.map_id] = cls
    return cls


def registry() -> dict[str, type[ReturnMap]]:
    """All registered maps by id (the maps every model package declares in its ``model.py``)."""
    from .models import model_specs

    for spec in model_specs():
        for cls in spec.map_classes():
            register_map(cls)
    return dict(_REGISTRY)
