"""The return-map contract shared by every model, exact or approximate.

A *return map* takes the state at one Poincaré section (the apex) and a control,
and returns the state at the next apex together with the event times of the
stride and a typed :class:`StepStatus`.  Exact and approximate maps implement
the same contract, so every controller and analysis in :mod:`slipkit.control`
and :mod:`slipkit.analysis` runs on either.

Implementer's contract (subclass :class:`ReturnMap`):

1. Set the class attributes ``map_id`` (registry id) and ``is_exact``.
2. Implement ``_validate(state, control)``: return the normalised inputs or raise
   :class:`~slipkit.errors.ParameterError` naming the argument.
3. Implement ``_step(state, control) -> Step`` for one validated stride.
4. Implement ``_step_batch(states, controls) -> StepBatch`` (compiled or
   vectorised); row ``i`` must equal ``step(states[i], controls[i])``.
5. Implement ``sample_inputs(n, rng)``: valid inputs drawn from the paper's
   ranges (used by :func:`check_return_map`).
6. Physical failures are statuses; numerical failures are the codes >= 100.
   Neither is ever a NaN: a failed scalar step reports ``None`` for the
   quantities it could not compute, a failed batch row is masked.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from .errors import ParameterError
from .outputs import Step, StepBatch, masked
from .status import StepStatus

__all__ = ["StepStatus", "Step", "StepBatch", "ReturnMap", "SupportsJacobian", "SupportsTracking",
           "register_map", "registry", "check_return_map", "masked"]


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
    * ``tracked_scales`` -> (m,) scales that make the tracked outputs dimensionless in a cost.
    """

    def control_bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    def tracked(self, batch: Any) -> np.ndarray: ...

    @property
    def tracked_scales(self) -> np.ndarray: ...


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


def check_return_map(map_: ReturnMap, n: int = 64, seed: int = 0) -> dict[str, Any]:
    """Check that a map honours the contract; raise ``AssertionError`` if not.

    Checks determinism, batch == scalar, finite outputs for OK strides, typed
    statuses, a ``ParameterError`` on a NaN state and, for maps with a scalar
    state, a fixed-point round trip.  Returns a summary.

    Parameters
    ----------
    map_ : ReturnMap
        The map to check.
    n : int, optional
        Number of sampled inputs.
    seed : int, optional
        Seed of the sampler.
    """
    rng = np.random.default_rng(seed)
    states, controls = map_.sample_inputs(n, rng)
    batch = map_.step_batch(states, controls)
    again = map_.step_batch(states, controls)
    assert np.array_equal(batch.status, again.status), "batch is not deterministic (status)"
    for name in batch.field_names:
        a, b = getattr(batch, name), getattr(again, name)
        assert np.array_equal(a.filled(0), b.filled(0)), f"batch field {name} not deterministic"
        assert np.all(np.isfinite(a.filled(0.0))), f"batch field {name} has non-finite values"
    for i in range(n):
        one = map_.step(states[i], controls[i])
        assert isinstance(one.status, StepStatus), f"row {i}: status is not a StepStatus"
        row = batch.row(i)
        assert one.status == row["status"], f"row {i}: scalar {one.status!r} != batch {row['status']!r}"
        for name, val in row.items():
            if name == "status" or not hasattr(one, name):
                continue
            sv = getattr(one, name)
            if val is None or sv is None:
                assert (val is None) == (sv is None), f"row {i}: {name} scalar {sv} vs batch {val}"
                continue
            assert np.allclose(sv, val, rtol=1e-12, atol=1e-13), f"row {i}: {name} scalar {sv} != batch {val}"
        if one.ok:
            assert one.state is not None
    fixed_point = None
    if np.ndim(states[0]) == 0:
        # fixed-point round trip (scalar maps): a fixed point found by the analysis maps onto itself
        from .analysis import scalar_fixed_points
        lo, hi = float(np.min(states)), float(np.max(states))
        for fp in scalar_fixed_points(map_, controls[0], lo, hi + (hi - lo), n=200):
            back = map_.step(fp.state, controls[0])
            assert back.ok and abs(float(back.state) - fp.state) <= 1e-9 * max(1.0, abs(fp.state)), \
                f"fixed point {fp.state} does not map onto itself"
            fixed_point = fp.state
    bad = np.array(states[0], dtype=float, copy=True)
    bad.flat[-1] = np.nan
    try:
        map_.step(bad if bad.ndim else float(bad), controls[0])
    except ParameterError:
        pass
    else:
        raise AssertionError("a NaN state did not raise ParameterError")
    return {"n": n, "status_counts": batch.status_counts(), "fixed_point": fixed_point}
