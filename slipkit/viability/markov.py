"""Stochastic transitions and the mean first-passage time (MFPT) to failure of a given controller.

Byl & Tedrake ("Metastable walking machines", IJRR 2009): mesh the apex states, let a fixed
controller choose each node's action, draw the disturbance of the next stride (here: the height
change of the next landing), and the strides become a Markov chain with one absorbing state,
failure.  With Q the transient block of its transition matrix, the expected number of strides
to failure from node i solves (I - Q) m = 1, and the chain's largest eigenvalue λ < 1 of Q gives
the metastable MFPT 1 / (1 - λ) (the expected strides from the quasi-stationary distribution).

:func:`monte_carlo_fpt` runs the same controller on the same disturbances from a start state,
on the continuous plant, as the check of the chain.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import sparse
from scipy.sparse import linalg as spla

from ..errors import ParameterError
from ..status import StepStatus
from ._inputs import declared_inputs

__all__ = [
    "GroundNoise",
    "ObservationNoise",
    "ControllerPolicy",
    "MarkovChain",
    "MFPT",
    "MonteCarloFPT",
    "markov_chain",
    "mfpt",
    "monte_carlo_fpt",
]


@dataclass(frozen=True)
class GroundNoise:
    """The height of the next landing relative to the last one, drawn independently per stride.

    ``kind="uniform"``: on [-roughness, roughness]; ``"normal"``: standard deviation roughness.
    The state is measured from the ground last landed on (field ``height``), so the strides
    form a Markov chain in that state.

    Parameters
    ----------
    roughness : float
        Half-width (uniform) or standard deviation (normal) [m], >= 0.
    kind : str, optional
        "uniform" (default) or "normal".
    height : str, optional
        The state field measured from the ground (default "y").
    """

    roughness: float
    kind: str = "uniform"
    height: str = "y"

    def __post_init__(self) -> None:
        r = self.roughness
        if not isinstance(r, (int, float)) or isinstance(r, bool) or not math.isfinite(r) or r < 0:
            raise ParameterError(f"roughness = {r!r} must be a finite number >= 0 (m)")
        if self.kind not in ("uniform", "normal"):
            raise ParameterError(f"kind = {self.kind!r}; allowed 'uniform', 'normal'")

    def nodes(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` quadrature heights and weights (midpoints of equal-probability bins; Gauss–Hermite)."""
        if self.roughness == 0.0:
            return np.zeros(1), np.ones(1)
        if self.kind == "uniform":
            h = self.roughness * (2.0 * (np.arange(n) + 0.5) / n - 1.0)
            return h, np.full(n, 1.0 / n)
        x, w = np.polynomial.hermite_e.hermegauss(n)
        return self.roughness * x, w / w.sum()

    def quantile(self, u: np.ndarray) -> np.ndarray:
        """The height whose cumulative probability is ``u`` (in (0, 1)) [m]."""
        u = np.asarray(u, dtype=float)
        if self.kind == "uniform":
            return self.roughness * (2.0 * u - 1.0)
        from scipy.special import ndtri

        return self.roughness * ndtri(u)

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` independent heights [m]."""
        if self.kind == "uniform":
            return rng.uniform(-self.roughness, self.roughness, n)
        return rng.normal(0.0, self.roughness, n)


@dataclass(frozen=True)
class ObservationNoise:
    """An error of the apex the controller observes: it plans on the observed state, the jump runs from the true one.

    Per stride, the observed value of each named state field is the true one plus an independent
    error: ``kind="normal"``, standard deviation ``sigma[name]``; ``"uniform"``, on
    [-sigma[name], sigma[name]].  The error is drawn afresh every stride (no memory), so the
    strides stay a Markov chain in the true state.

    Parameters
    ----------
    sigma : mapping of str to float
        The observed state fields and their error scale (e.g. ``{"y": 0.02, "dx": 0.05}``), >= 0.
    kind : str, optional
        "normal" (default) or "uniform".
    """

    sigma: Mapping[str, float]
    kind: str = "normal"

    def __post_init__(self) -> None:
        if not isinstance(self.sigma, Mapping) or not self.sigma:
            raise ParameterError(f"sigma = {self.sigma!r} must be a non-empty mapping of state field -> error scale")
        for name, v in self.sigma.items():
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v < 0:
                raise ParameterError(f"sigma[{name!r}] = {v!r} must be a finite number >= 0")
        if self.kind not in ("uniform", "normal"):
            raise ParameterError(f"kind = {self.kind!r}; allowed 'uniform', 'normal'")

    @property
    def fields(self) -> tuple[str, ...]:
        return tuple(self.sigma)

    def nodes(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Tensor-product quadrature: errors (m, fields) and weights (m,), ``n`` nodes per field.

        Per field: Gauss–Hermite (normal) or the midpoints of ``n`` equal-probability bins
        (uniform); a field with zero scale gets one node.
        """
        axes, wts = [], []
        for v in self.sigma.values():
            if v == 0.0 or n == 1:
                axes.append(np.zeros(1))
                wts.append(np.ones(1))
            elif self.kind == "uniform":
                axes.append(v * (2.0 * (np.arange(n) + 0.5) / n - 1.0))
                wts.append(np.full(n, 1.0 / n))
            else:
                x, w = np.polynomial.hermite_e.hermegauss(n)
                axes.append(v * x)
                wts.append(w / w.sum())
        E = np.column_stack([m.ravel() for m in np.meshgrid(*axes, indexing="ij")])
        W = np.prod(np.column_stack([m.ravel() for m in np.meshgrid(*wts, indexing="ij")]), axis=1)
        return E, W

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` independent error rows (n, fields)."""
        s = np.array(list(self.sigma.values()), dtype=float)
        if self.kind == "uniform":
            return rng.uniform(-1.0, 1.0, (n, s.size)) * s
        return rng.normal(0.0, 1.0, (n, s.size)) * s


def _parts(disturbance: Any) -> tuple[GroundNoise, ObservationNoise | None]:
    """The landing-height and sensor parts of a disturbance (one of them, or a pair)."""
    items = disturbance if isinstance(disturbance, tuple) else (disturbance,)
    ground = [d for d in items if isinstance(d, GroundNoise)]
    sensor = [d for d in items if isinstance(d, ObservationNoise)]
    if not items or len(ground) + len(sensor) != len(items) or len(ground) > 1 or len(sensor) > 1:
        raise ParameterError(
            f"disturbance = {disturbance!r} must be a GroundNoise, a ObservationNoise, or a tuple of one of each"
        )
    return (ground[0] if ground else GroundNoise(0.0)), (sensor[0] if sensor else None)


class ControllerPolicy:
    """A controller as a memoryless policy: apex state -> control (and the touchdown update).

    ``plan(state)`` calls ``controller.control_for(state, target)`` after ``controller.reset()``
    (no warm start: the control is a function of the state alone, as a Markov chain needs); an
    adaptive controller plans toward the target it has adapted so far, frozen.  At the actual
    touchdown ground (``stance_update``, as in :func:`slipkit.control.run_jumps`): True or "lc2"
    re-chooses the plan's ℓ_c2 (:func:`slipkit.control.apex.stance_lc2`, the active SLIP's
    in-stance update), "touchdown" re-chooses ℓ_c1 and ℓ_c2
    (:func:`slipkit.control.apex.touchdown_replan`; the plans then keep the map's robust-planning
    margins).  With a ``band`` (:class:`slipkit.terrain.Band`) every plan is made against the
    error band, the update's controls as its recourse (:meth:`slipkit.control.ApexController.control_for`).

    Parameters
    ----------
    controller : ApexController
        The controller (it plans on its own map).
    target : tuple of float
        Its target (y_des above the ground, ẋ_des).
    stance_update : bool or str, optional
        False, True / "lc2" or "touchdown".
    band : Band, optional
        The landing heights every plan must survive (None: none).
    """

    def __init__(self, controller: Any, target: Any, stance_update: bool | str = False, band: Any = None) -> None:
        from ..control.apex import RECOURSE, _update_mode
        from ..terrain import Band

        if not hasattr(controller, "control_for"):
            raise ParameterError(f"controller = {controller!r} has no control_for(state, target)")
        mode = _update_mode(stance_update)
        if band is not None and not isinstance(band, Band):
            raise ParameterError(f"band = {band!r} must be a slipkit.terrain.Band or None")
        self.controller = controller
        self.target = tuple(float(v) for v in target)
        self.stance_update = stance_update
        self.mode = mode
        self.band = band
        self._plan_kw: dict[str, Any] = (
            dict(band=band, recourse=RECOURSE[mode], safe=mode == "touchdown")
            if (band is not None or mode == "touchdown")
            else {}
        )

    def plan(self, state: np.ndarray) -> np.ndarray:
        """The control for one apex state row (world frame of the last ground)."""
        c = self.controller
        if hasattr(c, "reset"):
            c.reset()
        return np.asarray(c.control_for(tuple(float(v) for v in state), self.target, **self._plan_kw), dtype=float)

    def plan_batch(self, states: np.ndarray) -> np.ndarray:
        """The controls for state rows (n, fields): one ``controller.control_for_batch(states, target)``
        call where the controller has it (a memoryless vectorised policy), else :meth:`plan` per row."""
        c = self.controller
        S = np.asarray(states, dtype=float)
        if hasattr(c, "control_for_batch"):
            return np.asarray(c.control_for_batch(S, self.target), dtype=float).reshape(S.shape[0], -1)
        return np.array([self.plan(s) for s in S], dtype=float).reshape(S.shape[0], -1)

    def touchdown(self, state: np.ndarray, control: np.ndarray, ground: float) -> np.ndarray:
        """The control executed when the touchdown reveals ``ground`` (the plan unless ``stance_update``)."""
        if not self.mode:
            return control
        from ..control.apex import stance_lc2, touchdown_replan

        u = np.array(control, dtype=float)
        aim = getattr(self.controller, "last_target", None)
        aim = self.target if aim is None else tuple(float(v) for v in aim)
        if self.mode == "touchdown":
            return touchdown_replan(self.controller.planning_map, state, u, float(ground), aim)[0]
        u[2] = stance_lc2(self.controller.planning_map, state, u, float(ground), aim)[0]
        return u


@dataclass
class MarkovChain:
    """A controller's stochastic transitions over meshed apex states, plus one absorbing failure state.

    ``P`` is (n + 1) x (n + 1), row-stochastic, in C order of the state grid, the last index
    being failure; ``controls`` are the nodes' planned controls ((nodes, sensor nodes, controls)
    under a sensor error); ``n_samples`` landing heights per row, ``refine`` bisection steps on
    them, ``n_sensor_nodes`` sensor-error nodes per node.
    """

    state_names: tuple[str, ...]
    state_grid: tuple[np.ndarray, ...]
    P: sparse.csr_matrix
    controls: np.ndarray
    fail_prob: np.ndarray
    disturbance: Any
    n_samples: int
    refine: int = 0
    n_sensor_nodes: int = 1

    @property
    def state_shape(self) -> tuple[int, ...]:
        return tuple(len(g) for g in self.state_grid)

    def node_index(self, point: Any) -> np.ndarray:
        """Multilinear weights of ``point`` (d coordinates) over the nodes (a probability vector)."""
        P = np.asarray(point, dtype=float).reshape(1, -1)
        cols, w, off = _linear_weights(P, self.state_grid)
        v = np.zeros(int(np.prod(self.state_shape)))
        if not off[0]:
            np.add.at(v, cols[0], w[0])
        return v


@dataclass
class MFPT:
    """Mean first-passage time to failure of a :class:`MarkovChain` [strides].

    ``per_state``: expected strides to failure from each node (inf where failure is unreachable);
    ``eigenvalue``: the largest eigenvalue λ of the transient block; ``metastable`` = 1 / (1 - λ);
    ``quasi_stationary``: the normalised left eigenvector (where long-lived runs spend their time).
    """

    per_state: np.ndarray
    eigenvalue: float
    metastable: float
    quasi_stationary: np.ndarray

    def at(self, chain: MarkovChain, point: Any) -> float:
        """The expected strides from a state ``point`` (interpolated over its cell's nodes)."""
        w = chain.node_index(point)
        if w.sum() == 0.0:
            return 0.0  # off the grid: the chain counts it as failed already
        m = self.per_state.ravel()[w > 0]
        return float(np.dot(w[w > 0], m)) if np.isfinite(m).all() else math.inf


#: the cumulative probability of the ends a refined landing-height quadrature evaluates (0 for a uniform
#: distribution would be its edge; a normal one's ends are then at about 6 standard deviations)
_U_END = 1e-9


def _linear_weights(C: np.ndarray, grid: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per row of C (n, d): flat node indices (n, 2^d), multilinear weights (n, 2^d), off-grid mask."""
    n, d = C.shape
    off = ~np.isfinite(C).all(axis=1)
    lo_idx = []
    frac = []
    for j in range(d):
        g = grid[j]
        v = C[:, j]
        off |= (v < g[0]) | (v > g[-1])
        v = np.clip(np.where(np.isfinite(v), v, g[0]), g[0], g[-1])
        c = np.clip(np.searchsorted(g, v, side="right") - 1, 0, len(g) - 2)
        lo_idx.append(c)
        frac.append((v - g[c]) / (g[c + 1] - g[c]))
    shape = tuple(len(g) for g in grid)
    cols = np.zeros((n, 2**d), dtype=np.int64)
    w = np.ones((n, 2**d))
    for k in range(2**d):
        flat = np.zeros(n, dtype=np.int64)
        for j in range(d):
            bit = (k >> (d - 1 - j)) & 1
            flat = flat * shape[j] + lo_idx[j] + bit
            w[:, k] *= frac[j] if bit else 1.0 - frac[j]
        cols[:, k] = flat
    return cols, w, off


def markov_chain(
    plant: Any,
    states: Mapping[str, Any],
    policy: ControllerPolicy,
    disturbance: Any,
    *,
    n_samples: int = 16,
    n_sensor: int = 3,
    refine: int = 0,
    fixed: Mapping[str, float] | None = None,
    binning: str = "linear",
    controls: np.ndarray | None = None,
) -> MarkovChain:
    """The Markov chain of ``policy`` on ``plant`` over a state grid, under ``disturbance``.

    Each node's control is planned once per sensor-error quadrature node, on the observed state
    (``policy.plan``); every (node, sensor node, landing-height node) is one row of a single
    ``step_batch(..., ground=h)`` call from the *true* node state; the next state, measured from
    the new ground, lands on the grid by multilinear weights over its cell's nodes
    (``binning="linear"``) or on its nearest node (``"nearest"``).  Failure, and a next state
    outside the grid, go to the absorbing failure state.

    With ``refine`` > 0 the landing heights are the midpoints of ``n_samples`` equal-probability
    bins, and wherever two neighbouring heights' fates differ (one survives, one fails or leaves
    the grid) the height where the fate changes is found by ``refine`` bisection steps (batched
    over every such pair; both ends of the distribution are evaluated too, so a fate change in
    the outer half-bins is found); each height then carries the probability up to the fate
    changes beside it instead of its bin's, so the failure probability of a node is resolved to
    2^-refine of a bin rather than to a whole bin.  A failure window narrower than a bin between
    two surviving heights stays unseen (more ``n_samples``).

    Parameters
    ----------
    plant : ReturnMap
        The map the strides run on (it must take ``ground=``; the active-SLIP maps).
    states : mapping of str to array_like
        Gridded state fields (e.g. ``{"y": ..., "dx": ...}``); the others from ``fixed`` / defaults.
    policy : ControllerPolicy
        The controller.
    disturbance : GroundNoise, ObservationNoise or tuple of both
        The landing-height distribution and/or the error of the observed apex.
    n_samples : int, optional
        Quadrature nodes of the landing height.
    n_sensor : int, optional
        Quadrature nodes per observed field of the sensor error.
    refine : int, optional
        Bisection steps on the landing height where the fate changes (0: plain quadrature).
    fixed : mapping, optional
        Values of the state fields not gridded.
    binning : {"linear", "nearest"}, optional
        How a next state is spread over the nodes.
    controls : ndarray, optional
        The planned controls, e.g. ``chain.controls`` of an earlier chain of the same policy,
        grid and sensor quadrature (the plans do not depend on the landing height): (n_nodes,
        control fields), or (n_nodes, sensor nodes, control fields) with a sensor error.
    """
    from .transition import _grids

    inp = declared_inputs(plant)
    if not isinstance(policy, ControllerPolicy):
        raise ParameterError(f"policy = {policy!r} must be a ControllerPolicy")
    ground, sensor = _parts(disturbance)
    if binning not in ("linear", "nearest"):
        raise ParameterError(f"binning = {binning!r}; allowed 'linear', 'nearest'")
    limits = (("n_samples", n_samples, 1, 10_000), ("n_sensor", n_sensor, 1, 64), ("refine", refine, 0, 40))
    for name, v, vmin, vmax in limits:
        if not isinstance(v, int) or isinstance(v, bool) or not vmin <= v <= vmax:
            raise ParameterError(f"{name} = {v!r} must be an integer in [{vmin}, {vmax}]")
    names, grid = _grids("states", states, inp.state)
    if ground.height not in names and (ground.roughness > 0 or sensor is None):
        raise ParameterError(f"the disturbance's height field {ground.height!r} must be gridded; got {names}")
    if sensor is not None:
        unknown = [f for f in sensor.fields if f not in inp.state]
        if unknown:
            raise ParameterError(f"sensor fields {unknown} are not state fields; allowed {inp.state}")
    fx = dict(fixed or {})
    mesh = dict(zip(names, (m.ravel() for m in np.meshgrid(*grid, indexing="ij"))))
    n_s = mesh[names[0]].size
    cols = []
    for f in inp.state:
        if f in mesh:
            cols.append(mesh[f])
        elif f in fx:
            cols.append(np.full(n_s, float(fx[f])))
        elif f in inp.defaults:
            cols.append(np.full(n_s, inp.defaults[f]))
        else:
            raise ParameterError(f"state field {f!r} is neither gridded nor fixed")
    S = np.column_stack(cols)
    if sensor is None:
        E, we = np.zeros((1, 0)), np.ones(1)
        obs_cols: list[int] = []
    else:
        E, we = sensor.nodes(n_sensor)
        obs_cols = [inp.state.index(f) for f in sensor.fields]
    n_e = we.size
    n_a = n_s * n_e  # planning rows: (node, sensor node)
    O = np.repeat(S, n_e, axis=0)
    if obs_cols:
        O[:, obs_cols] += np.tile(E, (n_s, 1))
    n_c = len(inp.control)
    if controls is None:
        U = policy.plan_batch(O).reshape(n_a, n_c)
    else:
        U = np.asarray(controls, dtype=float)
        want = (n_s, n_c) if sensor is None else (n_s, n_e, n_c)
        if U.shape != want:
            raise ParameterError(f"controls has shape {U.shape}; expected {want}")
        U = U.reshape(n_a, n_c)
    hcol = inp.state.index(ground.height)

    def run(a_idx: np.ndarray, hh: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Ua = U[a_idx]
        if policy.stance_update:
            Ua = np.array([policy.touchdown(O[a], Ua[m], hh[m]) for m, a in enumerate(a_idx)]).reshape(-1, n_c)
        batch = plant.step_batch(S[a_idx // n_e], Ua, ground=hh)
        ok = np.asarray(batch.status) == int(StepStatus.OK)
        nxt = np.asarray(batch.values("apex"), dtype=float).reshape(len(ok), -1)
        nxt[:, hcol] -= hh
        fields = dict(zip(inp.state, nxt.T))
        C = np.column_stack([fields[n] for n in names])
        C[~ok] = np.nan
        if binning == "linear":
            node, w, off = _linear_weights(C, grid)
        else:
            from .transition import _bin

            flat, off = _bin(C, grid, "nearest", "fail")
            node, w = flat[:, None], np.ones((len(flat), 1))
        return node, w, ok & ~off

    refined = bool(refine) and ground.roughness > 0
    if refined:  # the bins' midpoints, and both ends of the distribution (with no probability of their own)
        u = np.concatenate([[_U_END], (np.arange(n_samples) + 0.5) / n_samples, [1.0 - _U_END]])
        base = np.concatenate([[_U_END], np.arange(1, n_samples) / n_samples, [1.0 - _U_END]])
        h = ground.quantile(u)
    else:
        h, wq = ground.nodes(n_samples)
    nq = h.size
    A = np.repeat(np.arange(n_a), nq)
    node, w, good = run(A, np.tile(h, n_a))
    if refined:
        G = good.reshape(n_a, nq)
        a_i, k_i = np.nonzero(G[:, 1:] != G[:, :-1])
        lo, hi, g_lo = u[k_i], u[k_i + 1], G[a_i, k_i]
        for _ in range(refine if a_i.size else 0):
            mid = 0.5 * (lo + hi)
            gm = run(a_i, ground.quantile(mid))[2]
            same = gm == g_lo
            lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
        cuts = np.tile(base, (n_a, 1))
        cuts[a_i, k_i] = 0.5 * (lo + hi)
        edges = np.hstack([np.zeros((n_a, 1)), cuts, np.ones((n_a, 1))])
        mass = np.diff(edges, axis=1).ravel()
    else:
        mass = np.tile(wq, n_a)
    mass = mass * we[A % n_e]
    rows_s = A // n_e
    r_idx = np.repeat(rows_s[good], node.shape[1])
    c_idx = node[good].ravel()
    vals = (w[good] * mass[good, None]).ravel()
    fail = np.bincount(rows_s[~good], weights=mass[~good], minlength=n_s)
    r_idx = np.concatenate([r_idx, np.arange(n_s), [n_s]])
    c_idx = np.concatenate([c_idx, np.full(n_s, n_s), [n_s]])
    vals = np.concatenate([vals, fail, [1.0]])
    P = sparse.csr_matrix((vals, (r_idx, c_idx)), shape=(n_s + 1, n_s + 1))
    P.sum_duplicates()
    planned = U.reshape(n_s, n_c) if sensor is None else U.reshape(n_s, n_e, n_c)
    return MarkovChain(
        names, grid, P, planned, fail, disturbance, int(n_samples if refined else nq), int(refine), int(n_e)
    )


def _backward(Q: sparse.csc_matrix, seed: np.ndarray) -> np.ndarray:
    """Nodes from which some path of positive probability reaches a node of ``seed`` (seed included)."""
    out = seed.copy()
    frontier = seed.copy()
    while frontier.any():
        new = (Q @ frontier.astype(float) > 0) & ~out
        out |= new
        frontier = new
    return out


def mfpt(chain: MarkovChain) -> MFPT:
    """The mean first-passage time to failure of ``chain`` (per node, and Byl & Tedrake's 1 / (1 - λ)).

    Parameters
    ----------
    chain : MarkovChain
        From :func:`markov_chain`.
    """
    if not isinstance(chain, MarkovChain):
        raise ParameterError(f"chain = {chain!r} must be a MarkovChain")
    n = chain.P.shape[0] - 1
    Q = chain.P[:n, :n].tocsc()
    # nodes that can reach failure (backwards from the nodes with a failure probability) ...
    reach = _backward(Q, chain.fail_prob > 0)
    # ... and those that may stay forever (reach a node that never fails): their expectation is infinite
    finite = ~_backward(Q, ~reach)
    m = np.full(n, math.inf)
    if finite.any():
        idx = np.flatnonzero(finite)
        A = sparse.identity(idx.size, format="csc") - Q[idx][:, idx]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", spla.MatrixRankWarning)
            sol = spla.spsolve(A.tocsc(), np.ones(idx.size))
        # every transient node lives at least its one stride: a smaller (or non-finite) solution means
        # I - Q is singular to double precision (failure ~1e-15 per stride), i.e. beyond what a double
        # solve resolves: report those expectations as infinite rather than as noise
        m[idx] = np.where(np.isfinite(sol) & (sol >= 1.0 - 1e-9), sol, math.inf)
        if not (np.isfinite(m[idx]).all()):
            m[idx] = math.inf
    vals: Any = None
    vecs: Any = None
    if n > 200:  # the Perron root by Arnoldi (the transient block is non-negative: it is real and largest)
        try:
            vals, vecs = spla.eigs(Q.T.tocsr().astype(float), k=1, which="LR", tol=1e-12, maxiter=20 * n)
        except spla.ArpackNoConvergence:
            vals = None
    if vals is None:
        vals, vecs = np.linalg.eig(Q.T.toarray())
    k = int(np.argmax(vals.real))
    lam = float(vals[k].real)
    qs = np.abs(vecs[:, k].real)
    qs = qs / qs.sum() if qs.sum() > 0 else qs
    meta = 1.0 / (1.0 - lam) if lam < 1.0 else math.inf
    return MFPT(per_state=m.reshape(chain.state_shape), eigenvalue=lam, metastable=meta, quasi_stationary=qs)


@dataclass
class MonteCarloFPT:
    """First-passage times of closed-loop runs [strides, the failing one counted].

    ``steps`` per run (``max_steps`` if it never failed), ``failed`` per run; ``mfpt`` is the
    censored maximum-likelihood estimate (all strides run / failures: exact for geometric
    first-passage times, the metastable regime) with its 95 % interval ``ci``.
    """

    steps: np.ndarray
    failed: np.ndarray
    mfpt: float
    ci: tuple[float, float]


def monte_carlo_fpt(
    plant: Any,
    policy: ControllerPolicy,
    start: Any,
    disturbance: Any,
    *,
    n_runs: int = 100,
    max_steps: int = 1000,
    seed: int = 0,
    within: MarkovChain | None = None,
    adapt: bool = False,
) -> MonteCarloFPT:
    """Closed-loop runs of ``policy`` on ``plant`` under ``disturbance`` (landing heights, sensor errors).

    The runs advance together: per stride, one plan per live run on its observed state (the true
    state plus a drawn sensor error, if any; one ``control_for_batch`` call for all of them
    where the controller has it, e.g. a compiled feedback law), then one ``step_batch`` for all
    of them from their true states.  A run fails at a failed stride, or (``within``) when
    its state leaves the chain's grid, as the chain counts it.

    Parameters
    ----------
    plant : ReturnMap
        The plant (takes ``ground=``).
    policy : ControllerPolicy
        The controller (the same as the chain's).
    start : array_like
        The start apex (a full state row of the plant).
    disturbance : GroundNoise, ObservationNoise or tuple of both
        The landing-height distribution and/or the error of the observed apex.
    n_runs, max_steps : int, optional
        Runs, and strides per run at most.
    seed : int, optional
        Random seed.
    within : MarkovChain, optional
        Count leaving this chain's grid as failure.
    adapt : bool, optional
        Let an adaptive controller observe each stride (live adaptation; the chain freezes it;
        it observes the true states).
    """
    inp = declared_inputs(plant)
    ground, sensor = _parts(disturbance)
    for name, v, lo in (("n_runs", n_runs, 1), ("max_steps", max_steps, 1)):
        if not isinstance(v, int) or isinstance(v, bool) or v < lo:
            raise ParameterError(f"{name} = {v!r} must be an integer >= {lo}")
    x0 = np.asarray(start, dtype=float).reshape(-1)
    if x0.size != len(inp.state) or not np.isfinite(x0).all():
        raise ParameterError(f"start = {start!r} must be {len(inp.state)} finite numbers {inp.state}")
    rng = np.random.default_rng(seed)
    if sensor is not None and any(f not in inp.state for f in sensor.fields):
        raise ParameterError(f"sensor fields {sensor.fields} must be state fields; allowed {inp.state}")
    hcol = inp.state.index(ground.height)
    obs_cols = [inp.state.index(f) for f in sensor.fields] if sensor is not None else []
    X = np.tile(x0, (n_runs, 1))
    alive = np.ones(n_runs, dtype=bool)
    steps = np.zeros(n_runs, dtype=np.int64)
    if within is not None:
        gi = [inp.state.index(nm) for nm in within.state_names]
    for _ in range(max_steps):
        idx = np.flatnonzero(alive)
        if idx.size == 0:
            break
        O = X[idx].copy()
        if sensor is not None:
            O[:, obs_cols] += sensor.sample(idx.size, rng)
        U = policy.plan_batch(O)
        h = ground.sample(idx.size, rng)
        if policy.stance_update:
            U = np.array([policy.touchdown(O[k], U[k], h[k]) for k in range(idx.size)])
        b = plant.step_batch(X[idx], U, ground=h)
        ok = np.asarray(b.status) == int(StepStatus.OK)
        nxt = np.asarray(b.values("apex"), dtype=float).reshape(idx.size, -1)
        nxt[:, hcol] -= h
        if within is not None:
            for j, g in zip(gi, within.state_grid):
                ok &= (nxt[:, j] >= g[0]) & (nxt[:, j] <= g[-1])
        steps[idx] += 1
        if adapt:
            for k, i in enumerate(idx):
                if ok[k]:
                    policy.controller.observe(X[i], U[k], nxt[k])
        X[idx[ok]] = nxt[ok]
        alive[idx[~ok]] = False
    failed = ~alive
    nf = int(failed.sum())
    total = float(steps.sum())
    est = total / nf if nf else math.inf
    if nf:
        from scipy import stats

        lo = total / (stats.chi2.ppf(0.975, 2 * nf) / 2.0)
        hi = total / (stats.chi2.ppf(0.025, 2 * nf) / 2.0)
        ci = (float(lo), float(hi))
    else:
        ci = (total, math.inf)
    return MonteCarloFPT(steps=steps, failed=failed, mfpt=float(est), ci=ci)
