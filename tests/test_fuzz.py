"""Fuzz tests (the reliability review): wide and adversarial inputs for every map and option.

Each hypothesis example draws wide parameters (far outside the paper's boxes, but
accepted by the parameter classes) and a seed; the seed generates a batch of
``ROWS`` rows that mix wide ranges with edge values (touchdown height exactly and
one ulp above, ẋ = 0, θ_TD = π/2 and next to 0 and π, ℓ_c at its bounds, denormals,
...).  :func:`fuzz_batch` then checks, and *counts* by kind (``FAILURE_KINDS``):

* ``refused``: a batch of rows drawn inside the declared ranges refused with ``ParameterError`` (its
  rows are counted, none of them checked);
* ``exception``: an exception other than ``ParameterError`` / ``TypeError`` (counted per row whose
  scalar step raises; the checks below then run on the other rows);
* ``silent_exception``: a batch call that returned normally although one of its rows raises
  (its rows cannot be trusted: the reliability review, finding 1);
* ``bad_status``: a status code that is not a ``StepStatus`` (uninitialised output);
* ``ok_nonfinite``: an OK row with a non-finite field, or a field an OK row must have, masked;
* ``ok_impossible``: an OK row that cannot be (next apex or take-off below the ground,
  θ_takeoff outside (0, π), t_takeoff <= 0, ẏ_TO <= 0, |work| > 1e3 x the jump's energy
  scale, a stance status for an apex below touchdown or the other way round ...);
* ``ok_inconsistent``: an OK row breaking an exact identity of the model (ballistic flight
  from take-off to apex, the touchdown closed form, the exact map's energy budget);
* ``nan_unmasked``: a non-finite value in an unmasked field of any row;
* ``batch_scalar``: ``step(states[i], controls[i])`` differs from row i (on a subset);
* ``nondeterministic``: two identical batch calls differ;
* ``threads``: 1 numba thread differs from 2.

The same engine runs ``benchmarks/fuzz.py`` (10^6 rows per map).  The last part holds
the bad-input cases of the reliability review items 1, 4 and 6.  Many of these fail on 667efa0 (the maps
are being fixed); nothing is marked xfail.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter

import numba
import numpy as np
import pytest
from hypothesis import Phase, given, settings
from hypothesis import strategies as st

from slipkit import ParameterError, StepStatus
from slipkit.aslip import AslipApproxMap, AslipExactMap, AslipParams, SensorNoise
from slipkit.conformance import check_return_map
from slipkit.hopper import HopperApex, HopperApproxMap, HopperExactMap, HopperParams
from slipkit.maps import registry
from slipkit.scm import ScmApproxMap, ScmExactMap, ScmParams
from slipkit.testing import wide_inputs, wide_params

FAILURE_KINDS = (
    "refused",
    "exception",
    "silent_exception",
    "bad_status",
    "ok_nonfinite",
    "ok_impossible",
    "ok_inconsistent",
    "nan_unmasked",
    "batch_scalar",
    "nondeterministic",
    "threads",
)
#: failures that a kernel exception inside a batch typically leaves behind (garbage rows)
SERIOUS_KINDS = ("bad_status", "ok_nonfinite", "ok_impossible", "nan_unmasked", "nondeterministic", "threads")
ROWS = 64  # rows per hypothesis example (x 40 examples: ~2,500 rows per map and option)
SCALAR_ROWS = 12  # rows of each batch re-run one by one
# ballistic flight and touchdown closed forms: the maps evaluate the same formulas, round-off only
IDENTITY_RTOL = 1e-9
# energy budget of the exact active-SLIP maps (work quadrature ~1e-5 relative, docs/decisions.md)
BUDGET_RTOL = 1e-4
# "absurd" actuator work: more than this many times the jump's energy scale
WORK_ABSURD = 1e3
#: an approximate active-SLIP OK row's |W_signed - ΔE| as a fraction of E_apex + E_takeoff (the map's validity bar)
APPROX_BUDGET = 0.25
_VALID = {int(s) for s in StepStatus}
_ALLOWED = (ParameterError, TypeError)


# ------------------------------------------------------------------------------ the maps
def _aslip(cls, **kw):
    return "aslip", (lambda p: cls(p, **kw))


def _scm(cls, **kw):
    return "scm", (lambda p: cls(p, **kw))


def _hopper(cls, **kw):
    return "hopper", (lambda p: cls(p, **kw))


#: every registered map with its defaults (from the registry: a new model is fuzzed with no edit here), plus
#: every option of ours; the models below have hand-made wide generators and physics checks, any other model is
#: fuzzed on the generic ones built from its declarations (slipkit.testing)
CONFIGS = {}
PARAMS_OF = {}
INPUTS_OF = {}
for _mid, _cls in sorted(registry().items()):
    CONFIGS[_mid] = (_cls.inputs.model, (lambda p, c=_cls: c(p)))
    PARAMS_OF[_cls.inputs.model] = _cls.inputs.params
    INPUTS_OF.setdefault(_cls.inputs.model, _cls.inputs)  # state and control fields: the same for every map
CONFIGS.update(
    {
        "aslip-exact[pfl_only]": _aslip(AslipExactMap, actuation="pfl_only"),
        "aslip-exact[none]": _aslip(AslipExactMap, actuation="none"),
        "aslip-exact[saturation]": _aslip(AslipExactMap, saturation=True),
        "aslip-exact[pfl_only,saturation]": _aslip(AslipExactMap, actuation="pfl_only", saturation=True),
        "aslip-exact[fast=False]": _aslip(AslipExactMap, fast=False),
        "aslip-exact[none,fast=False]": _aslip(AslipExactMap, actuation="none", fast=False),
        "aslip-exact[track_work=False]": _aslip(AslipExactMap, track_work=False),
        "aslip-exact[sensor_noise]": _aslip(AslipExactMap, sensor_noise=SensorNoise(seed=12345)),
        "aslip-exact[pfl_only,sensor_noise]": _aslip(AslipExactMap, actuation="pfl_only", sensor_noise=SensorNoise()),
        "aslip-approx[improved]": _aslip(AslipApproxMap, method="improved"),
        "aslip-approx[pfl_only]": _aslip(AslipApproxMap, actuation="pfl_only"),
        "aslip-approx[improved,pfl_only]": _aslip(AslipApproxMap, method="improved", actuation="pfl_only"),
        "scm-exact[numeric]": _scm(ScmExactMap, numeric=True),
        "scm-approx[newton_steps=1]": _scm(ScmApproxMap, newton_steps=1),
        "scm-approx[newton_steps=3]": _scm(ScmApproxMap, newton_steps=3),
        "hopper-exact[hip=attitude]": _hopper(HopperExactMap, hip="attitude"),
        "hopper-exact[hip=none]": _hopper(HopperExactMap, hip="none"),
        "hopper-exact[sea=reaction]": _hopper(HopperExactMap, sea="reaction"),
        "hopper-exact[actuator=ideal]": _hopper(HopperExactMap, actuator="ideal"),
        "hopper-exact[actuator=frozen]": _hopper(HopperExactMap, actuator="frozen"),
        "hopper-approx[impact=paper]": _hopper(HopperApproxMap, impact="paper"),
        "hopper-approx[method=paper]": _hopper(HopperApproxMap, method="paper"),
        "hopper-approx[attitude=False]": _hopper(HopperApproxMap, attitude=False),
    }
)
#: the hopper's exact map simulates ~1 ms per jump (each example also re-runs its batch for determinism and
#: threads): its hypothesis examples are fewer and smaller (CI time); benchmarks/fuzz.py runs the long fuzz
HOPPER_EXAMPLES = 4
HOPPER_ROWS = 32


def make_map(name, params):
    """The map of configuration ``name`` on ``params`` (None: the model's defaults)."""
    model, factory = CONFIGS[name]
    if params is None:
        params = PARAMS_OF[model]()
    return factory(params)


# ---------------------------------------------------------------------- wide parameters
def _logu(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def wide_aslip_params(rng):
    """Active-SLIP parameters far outside Table I (but accepted), or None if rejected."""
    ell0 = _logu(rng, 0.05, 20.0)
    M = _logu(rng, 0.05, 2000.0)
    g = _logu(rng, 0.05, 100.0) if rng.random() < 0.8 else 9.81
    gamma = _logu(rng, 0.5, 2e4) if rng.random() < 0.85 else rng.choice([1.0, 2.0, 10.0, 20.0, 200.0])
    ellk0 = ell0 * rng.uniform(0.02, 0.98)
    kw = dict(
        M=M,
        ell0=ell0,
        ellk0=ellk0,
        ellk_min=ellk0 * rng.choice([0.0, rng.uniform(0, 0.99), 0.1]),
        k=gamma * M * g / ell0,
        v_c=_logu(rng, 1e-4, 50.0) * ell0,
        lc_max=ell0 * rng.choice([0.0, _logu(rng, 1e-4, 0.5), 0.05]),
        lact_max=ell0 * _logu(rng, 1e-3, 2.0),
        vact_max=ell0 * _logu(rng, 1e-3, 50.0),
        g=g,
    )
    try:
        return AslipParams(**kw)
    except ParameterError:
        return None


def wide_scm_params(rng):
    """SLIP-SCM parameters far outside Table II (but accepted), or None if rejected."""
    m = _logu(rng, 0.05, 200.0)
    k = _logu(rng, 10.0, 1e6)
    l2 = _logu(rng, 0.01, 1.0)
    kw = dict(
        k=k,
        m=m,
        d=rng.choice([0.0, rng.uniform(0, 0.99) * 2 * math.sqrt(m * k)]),
        l0=_logu(rng, 0.01, 2.0),
        l1=l2 * rng.choice([1.0, rng.uniform(0.05, 1.0)]),
        l2=l2,
        g=_logu(rng, 0.05, 100.0) if rng.random() < 0.8 else 9.81,
        theta1=rng.choice([rng.uniform(0, math.pi / 2), math.radians(45), 0.0, math.pi / 2 - 1e-9]),
        omega=_logu(rng, 0.05, 5000.0),
    )
    try:
        return ScmParams(**kw)
    except ParameterError:
        return None


def wide_hopper_params(rng):
    """Planar-hopper parameters around and far from Table II (but accepted), or None if rejected.

    Drawn in proportion (masses, inertias and lengths scaled together, γ = kℓ0/Mg in [2, 200]) so
    that most rows still reach a stance: the point is the kernels' behaviour on every branch.
    """
    ell0 = _logu(rng, 0.2, 5.0)
    M = _logu(rng, 0.5, 500.0)
    m = M * _logu(rng, 1e-3, 1.0)
    g = _logu(rng, 0.5, 50.0) if rng.random() < 0.7 else 9.81
    gamma = _logu(rng, 2.0, 200.0)
    ellk0 = ell0 * rng.uniform(0.05, 0.95)
    kw = dict(
        M=M,
        m=m,
        J=M * ell0**2 * _logu(rng, 0.01, 10.0),
        J_l=m * ell0**2 * rng.choice([0.0, _logu(rng, 1e-3, 1.0)]),
        ell0=ell0,
        ell_l=ell0 * rng.uniform(0.0, 0.95),
        ellk0=ellk0,
        ellk_min=ellk0 * rng.choice([0.0, rng.uniform(0, 0.9)]),
        k=gamma * M * g / ell0,
        v_c=_logu(rng, 1e-2, 20.0) * ell0,
        lc_max=ell0 * rng.choice([0.0, _logu(rng, 1e-3, 0.2)]),
        u_max=_logu(rng, 0.1, 1e3),
        tau_max=M * g * ell0 * _logu(rng, 0.01, 10.0),
        g=g,
        b=rng.choice([0.0, _logu(rng, 1.0, 500.0)]),
        f=rng.choice([0.0, _logu(rng, 0.1, 50.0)]),
        kp_att=rng.choice([0.0, 40.0, _logu(rng, 1.0, 1e3)]),
        kd_att=rng.choice([0.0, 20.0, _logu(rng, 1.0, 1e3)]),
        retract=ell0 * rng.choice([0.0, 0.1, rng.uniform(0.0, 0.5)]),
    )
    try:
        return HopperParams(**kw)
    except ParameterError:
        return None


# ---------------------------------------------------------------------------- wide rows
def _mix(rng, n, choices):
    """Per row, one of the generators in ``choices`` [(weight, fn(n) -> array)], picked at random."""
    w = np.array([c[0] for c in choices], float)
    pick = rng.choice(len(choices), size=n, p=w / w.sum())
    out = np.empty(n)
    for j, (_, fn) in enumerate(choices):
        m = pick == j
        if m.any():
            out[m] = np.broadcast_to(fn(int(m.sum())), (int(m.sum()),))
    return out


def aslip_rows(p, n, rng):
    """(S, U): wide apex states and controls, with edge values, all finite and inside the control box."""
    l0, lm = p.ell0, p.lc_max
    th = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(1e-6, math.pi - 1e-6, k)),
            (3, lambda k: np.radians(rng.uniform(90, 135, k))),
            (1, lambda k: math.pi / 2),
            (0.3, lambda k: 1e-12),
            (0.3, lambda k: math.pi - 1e-12),
            (0.3, lambda k: np.nextafter(math.pi / 2, 4.0)),
            (0.3, lambda k: math.radians(135.0)),
        ],
    )
    y_td = l0 * np.sin(th)
    y = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(0.0, 3.0, k) * l0),
            (2, lambda k: rng.uniform(1.0, 1.8, k) * l0),
            (1, lambda k: np.exp(rng.uniform(np.log(1e-6), np.log(1e3), k)) * l0),
            (0.3, lambda k: -rng.uniform(0, 2, k) * l0),
            (0.3, lambda k: 0.0),
            (0.2, lambda k: 1e6 * l0),
        ],
    )
    # touchdown height exactly, one ulp above, a hair above
    edge = rng.random(n)
    y = np.where(edge < 0.05, y_td, y)
    y = np.where((edge >= 0.05) & (edge < 0.10), np.nextafter(y_td, np.inf), y)
    y = np.where((edge >= 0.10) & (edge < 0.13), y_td + 1e-9 * l0, y)
    dx = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(-2.0, 15.0, k) * math.sqrt(p.g * l0)),
            (2, lambda k: rng.uniform(0.5, 3.0, k)),
            (1, lambda k: 0.0),
            (0.5, lambda k: 1e-12),
            (0.3, lambda k: -1e-12),
            (0.3, lambda k: 1e3),
            (0.3, lambda k: -50.0),
        ],
    )
    x = _mix(rng, n, [(4, lambda k: 0.0), (2, lambda k: rng.uniform(-1e3, 1e3, k)), (0.3, lambda k: 1e9)])

    def lc(k):
        return _mix(
            rng,
            k,
            [
                (4, lambda j: rng.uniform(-lm, lm, j)),
                (1, lambda j: lm),
                (1, lambda j: -lm),
                (1, lambda j: 0.0),
                (0.3, lambda j: 5e-324),
                (0.3, lambda j: -lm * (1 - 1e-16)),
            ],
        )

    U = np.column_stack([th, np.clip(lc(n), -lm, lm), np.clip(lc(n), -lm, lm)])
    S = np.column_stack([x, y, dx])
    # half the rows from the paper's box in the model's own units (Froude-scaled speed), mostly valid jumps
    box = rng.random(n) < 0.5
    nb = int(box.sum())
    froude = math.sqrt(p.g * l0 / 9.81)
    S[box] = np.column_stack([np.zeros(nb), rng.uniform(1.0, 1.8, nb) * l0, rng.uniform(0.5, 3.0, nb) * froude])
    U[box] = np.column_stack([np.radians(rng.uniform(90, 135, nb)), rng.uniform(-lm, lm, nb), rng.uniform(-lm, lm, nb)])
    return S, U


def scm_rows(p, n, rng):
    """(y_apex, θ2) as (N, 1) columns: wide apex heights and crank targets with edge values."""
    y_td, t1 = p.y_touchdown, p.theta1
    y = _mix(
        rng,
        n,
        [
            (4, lambda k: y_td + rng.uniform(0.0, 1.0, k) * p.l_rest),
            (2, lambda k: y_td + np.exp(rng.uniform(np.log(1e-12), np.log(1e3), k))),
            (0.5, lambda k: y_td),
            (0.5, lambda k: np.nextafter(y_td, np.inf)),
            (0.5, lambda k: y_td - rng.uniform(0, 1, k)),
            (0.2, lambda k: 0.0),
            (0.2, lambda k: 1e6),
        ],
    )
    th = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(0.0, math.pi / 2, k)),
            (1, lambda k: 0.0),
            (1, lambda k: math.pi / 2),
            (1, lambda k: t1),
            (0.5, lambda k: np.nextafter(t1, -1.0)),
            (0.5, lambda k: np.nextafter(t1, 4.0)),
            (0.5, lambda k: rng.uniform(0.26, 0.79, k)),
        ],
    )
    return y.reshape(-1, 1), np.clip(th, 0.0, math.pi / 2).reshape(-1, 1)  # (N, 1) columns: the 1-D maps' rule


def hopper_y_touchdown(p, th):
    """COM height at which the upright hopper, leg at rest at θ_TD and ℓ0, touches the ground."""
    mu = p.m / (p.M + p.m)
    return (p.ell0 - mu * (p.ell0 - p.ell_l)) * np.sin(th)


def hopper_rows(p, n, rng):
    """(S (n, 9) HopperApex rows, U (n, 3)): wide COM apexes and internal states with edge values, valid controls."""
    l0, lm = p.ell0, p.lc_max
    th = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(1e-6, math.pi - 1e-6, k)),
            (4, lambda k: np.radians(rng.uniform(90, 125, k))),
            (1, lambda k: math.pi / 2),
            (0.3, lambda k: 1e-12),
            (0.3, lambda k: math.pi - 1e-12),
        ],
    )
    y_td = hopper_y_touchdown(p, th)
    y = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(0.0, 3.0, k) * l0),
            (3, lambda k: rng.uniform(1.1, 1.6, k) * l0),
            (0.5, lambda k: np.exp(rng.uniform(np.log(1e-6), np.log(1e2), k)) * l0),
            (0.3, lambda k: -rng.uniform(0, 2, k) * l0),
            (0.2, lambda k: 0.0),
        ],
    )
    edge = rng.random(n)
    y = np.where(edge < 0.04, y_td, y)
    y = np.where((edge >= 0.04) & (edge < 0.08), np.nextafter(y_td, np.inf), y)
    froude = math.sqrt(p.g * l0)
    dx = _mix(
        rng,
        n,
        [
            (4, lambda k: rng.uniform(-1.0, 5.0, k) * froude),
            (3, lambda k: rng.uniform(0.2, 0.8, k) * froude),
            (1, lambda k: 0.0),
            (0.3, lambda k: 1e-12),
            (0.3, lambda k: -1e-12),
        ],
    )
    x = _mix(rng, n, [(4, lambda k: 0.0), (1, lambda k: rng.uniform(-1e3, 1e3, k))])

    def lc(k):
        return _mix(
            rng, k, [(4, lambda j: rng.uniform(-lm, lm, j)), (1, lambda j: lm), (1, lambda j: -lm), (1, lambda j: 0.0)]
        )

    U = np.column_stack([th, np.clip(lc(n), -lm, lm), np.clip(lc(n), -lm, lm)])
    S = np.array([HopperApex.from_com(0.0, 0.0, 0.0, l0)] * n, dtype=float).reshape(n, 9)
    S[:, 0], S[:, 1], S[:, 2] = x, y, dx
    # a quarter of the rows with an internal state off the upright, leg-at-rest one (as the simulator's apexes)
    off = rng.random(n) < 0.25
    k = int(off.sum())
    S[off, 3] = rng.uniform(-0.6, 0.6, k)
    S[off, 4] = rng.uniform(-3.0, 3.0, k)
    S[off, 5] = math.pi / 2 + rng.uniform(-0.6, 0.6, k)
    S[off, 6] = rng.uniform(-5.0, 5.0, k)
    S[off, 7] = l0 * rng.uniform(0.6, 1.0, k)
    S[off, 8] = rng.uniform(-1.0, 1.0, k) * froude
    # half the rows from the study's box (upright), mostly valid jumps
    box = rng.random(n) < 0.5
    nb = int(box.sum())
    S[box, :3] = np.column_stack([np.zeros(nb), rng.uniform(1.15, 1.5, nb) * l0, rng.uniform(0.15, 0.6, nb) * froude])
    S[box, 3:] = np.array(HopperApex.from_com(0.0, 0.0, 0.0, l0)[3:])
    U[box] = np.column_stack([np.radians(rng.uniform(90, 120, nb)), rng.uniform(-lm, lm, nb), rng.uniform(-lm, lm, nb)])
    return np.ascontiguousarray(S), np.ascontiguousarray(U)


ROW_GENERATORS = {"aslip": aslip_rows, "scm": scm_rows, "hopper": hopper_rows}
WIDE_PARAMS = {"aslip": wide_aslip_params, "scm": wide_scm_params, "hopper": wide_hopper_params}


def rows_for(model, p, n, rng, name=None):
    """Wide rows for the model's maps: its hand-made generator, else the declared inputs' (``name``: the config).

    The hand-made generators' far values (an apex at 10^6 ℓ0, say) are pulled in to the declared
    allowed range: a row outside it is refused before any compute, and one such row made the map
    refuse its whole batch, which then checked nothing (``refused`` counts any batch still refused).
    """
    if model in ROW_GENERATORS:
        S, U = ROW_GENERATORS[model](p, n, rng)
        b = INPUTS_OF[model].bounds(p)
        S = np.clip(S, b["state_in_lo"], b["state_in_hi"])
        U = np.clip(U, b["control_in_lo"], b["control_in_hi"])
        return S, U
    return wide_inputs(make_map(name, p), n, rng)


def params_for(model, rng):
    if model in WIDE_PARAMS:
        return WIDE_PARAMS[model](rng)
    return wide_params(PARAMS_OF[model], rng)


# --------------------------------------------------------------------------- the checks
def _fields(batch):
    return {name: getattr(batch, name) for name in batch.field_names}


def _same_batch(a, b):
    """Bitwise-equal batches (NaN == NaN: an unmasked NaN is counted apart, as nan_unmasked)."""
    if not np.array_equal(a.status, b.status):
        return False
    for name, v in _fields(a).items():
        w = getattr(b, name)
        x, y = np.asarray(v.filled(0)), np.asarray(w.filled(0))
        nan = x.dtype.kind == "f"
        if not (np.array_equal(np.ma.getmaskarray(v), np.ma.getmaskarray(w)) and np.array_equal(x, y, equal_nan=nan)):
            return False
    return True


def _col(batch, name, j=None):
    v = getattr(batch, name)
    d = np.asarray(v.data, float)
    m = np.ma.getmaskarray(v)
    if j is not None:
        d, m = d[:, j], m[:, j]
    return d, ~m


def _aslip_checks(m, S, U, b, ok, flag):
    p = m.params
    g = p.g
    y_td = p.ell0 * np.sin(U[:, 0])
    below = S[:, 1] <= y_td
    st = b.status
    flag(
        "ok_impossible",
        below & (st != StepStatus.APEX_BELOW_TOUCHDOWN),
        "stance status for an apex at or below touchdown",
    )
    flag("ok_impossible", ~below & (st == StepStatus.APEX_BELOW_TOUCHDOWN), "APEX_BELOW_TOUCHDOWN above touchdown")
    A = np.asarray(b.apex.data, float)
    T = np.asarray(b.takeoff.data, float)
    for name in ("apex", "takeoff", "t_touchdown", "t_takeoff", "theta_takeoff", "foot_x", "preload_energy", "l_nl_td"):
        mask = np.ma.getmaskarray(getattr(b, name))
        if mask.ndim == 2:
            mask = mask.any(axis=1)
        flag("ok_nonfinite", ok & mask, f"{name} masked on an OK row")
    fin = lambda a: np.all(np.isfinite(a), axis=-1) if a.ndim == 2 else np.isfinite(a)  # noqa: E731
    for name, val in _fields(b).items():
        d = np.asarray(val.data, float)
        flag("ok_nonfinite", ok & ~fin(d), f"{name} not finite on an OK row")
    with np.errstate(all="ignore"):
        flag("ok_impossible", ok & ~(A[:, 1] > 0), "next apex at or below the ground")
        flag("ok_impossible", ok & ~(T[:, 1] > 0), "take-off at or below the ground")
        flag("ok_impossible", ok & ~(T[:, 3] > 0), "take-off vertical velocity <= 0 on an OK row")
        th_to = np.asarray(b.theta_takeoff.data, float)
        flag("ok_impossible", ok & ~((th_to > 0) & (th_to < math.pi)), "theta_takeoff outside (0, pi)")
        tto = np.asarray(b.t_takeoff.data, float)
        flag("ok_impossible", ok & ~(tto > 0), "t_takeoff <= 0")
        ttd = np.asarray(b.t_touchdown.data, float)
        flag("ok_impossible", ok & ~(ttd >= 0), "t_touchdown < 0")
        tb, hb = _col(b, "t_bottom")
        flag("ok_impossible", ok & hb & ~((tb >= 0) & (tb <= tto * (1 + 1e-12))), "t_bottom outside [0, t_takeoff]")
        thb, hthb = _col(b, "theta_bottom")
        flag("ok_impossible", ok & hthb & ~((thb > 0) & (thb < math.pi)), "theta_bottom outside (0, pi)")
        if not m.is_exact:
            # a defined bottom of an approximate stance lies above the ground whatever the row's status
            flag(
                "ok_impossible",
                hthb & ~((thb > 0) & (thb < math.pi)),
                "approximate: defined theta_bottom outside (0, pi)",
            )
        E0 = p.M * g * np.abs(S[:, 1]) + 0.5 * p.M * S[:, 2] ** 2
        E1 = p.M * g * A[:, 1] + 0.5 * p.M * A[:, 2] ** 2
        pre = np.asarray(b.preload_energy.data, float)
        scale = E0 + p.M * g * p.ell0 + np.abs(pre) + 0.5 * p.k * p.ell0**2
        if not np.all(np.ma.getmaskarray(b.work_abs)):
            wa, hw = _col(b, "work_abs")
            ws, _ = _col(b, "work_signed")
            flag(
                "ok_impossible",
                ok & hw & ~(np.abs(wa) <= WORK_ABSURD * scale),
                "|work_abs| absurd for the jump's energy",
            )
            flag(
                "ok_impossible",
                ok & hw & ~(np.abs(ws) <= WORK_ABSURD * scale),
                "|work_signed| absurd for the jump's energy",
            )
            flag("ok_impossible", ok & hw & ~(wa >= np.abs(ws) * (1 - 1e-3) - 1e-9 * scale), "work_abs < |work_signed|")
            if m.is_exact:
                flag(
                    "ok_inconsistent",
                    ok & hw & ~(np.abs(E1 - E0 - ws) <= BUDGET_RTOL * scale),
                    "exact map: work_signed != ΔE between the apexes",
                )
            else:
                # the approximation's own energy books: within APPROX_BUDGET of the two energies (<= 15 % measured)
                e0 = p.M * g * S[:, 1] + 0.5 * p.M * S[:, 2] ** 2
                e1 = p.M * g * T[:, 1] + 0.5 * p.M * (T[:, 2] ** 2 + T[:, 3] ** 2)
                flag(
                    "ok_inconsistent",
                    ok & hw & ~(np.abs(e1 - e0 - ws) <= APPROX_BUDGET * (np.abs(e0) + np.abs(e1))),
                    "approximate map: work_signed far from the jump's energy change",
                )
        # ballistic flight take-off -> apex, touchdown closed form
        apex_x = T[:, 0] + T[:, 2] * T[:, 3] / g
        apex_y = T[:, 1] + T[:, 3] ** 2 / (2 * g)
        rel = lambda a, b_, s: np.abs(a - b_) <= IDENTITY_RTOL * (np.abs(b_) + s)  # noqa: E731
        good = (
            rel(A[:, 0], apex_x, p.ell0 + np.abs(T[:, 0])) & rel(A[:, 1], apex_y, p.ell0) & rel(A[:, 2], T[:, 2], 1.0)
        )
        flag("ok_inconsistent", ok & ~good, "next apex is not the ballistic apex of the take-off state")
        td, htd = _col(b, "t_touchdown")
        fx, _ = _col(b, "foot_x")
        t_fall = np.sqrt(np.maximum(2 * (S[:, 1] - y_td) / g, 0.0))
        x_foot = S[:, 0] + S[:, 2] * t_fall - p.ell0 * np.cos(U[:, 0])
        good = rel(td, t_fall, 1e-9) & rel(fx, x_foot, p.ell0 + np.abs(S[:, 0]))
        flag("ok_inconsistent", htd & ~good, "t_touchdown / foot_x differ from the fall's closed form")


def _scm_checks(m, S, U, b, ok, flag):
    y, th = S[:, 0], U[:, 0]
    p = m.params
    y_td = p.y_touchdown
    st = b.status
    below = y <= y_td
    flag(
        "ok_impossible",
        below & (st != StepStatus.APEX_BELOW_TOUCHDOWN),
        "stance status for an apex at or below touchdown",
    )
    flag("ok_impossible", ~below & (st == StepStatus.APEX_BELOW_TOUCHDOWN), "APEX_BELOW_TOUCHDOWN above touchdown")
    for name, val in _fields(b).items():
        d = np.asarray(val.data, float)
        flag("ok_nonfinite", ok & ~np.isfinite(d), f"{name} not finite on an OK row")
        flag("ok_nonfinite", ok & np.ma.getmaskarray(val), f"{name} masked on an OK row")
    with np.errstate(all="ignore"):
        a = np.asarray(b.apex.data, float)
        ylo = np.asarray(b.y_liftoff.data, float)
        vlo = np.asarray(b.v_liftoff.data, float)
        flag("ok_impossible", ok & ~(a >= y_td), "OK but the next apex is below touchdown height")
        flag("ok_impossible", ok & ~(ylo > 0), "lift-off at or below the ground")
        flag("ok_impossible", ok & ~(vlo > 0), "lift-off velocity <= 0 on an OK row")
        tb, tlo = np.asarray(b.t_bottom.data, float), np.asarray(b.t_liftoff.data, float)
        flag("ok_impossible", ok & ~((tb > 0) & (tlo > tb)), "not 0 < t_bottom < t_liftoff")
        # any row: a defined bottom was reached after touchdown (a spring coiling before it has none)
        flag("ok_impossible", b.defined("t_bottom") & ~(tb > 0), "t_bottom defined but <= 0")
        tl = np.asarray(b.theta_lock.data, float)
        lo, hi = np.minimum(p.theta1, th), np.maximum(p.theta1, th)
        flag("ok_impossible", ok & ~((tl >= lo - 1e-12) & (tl <= hi + 1e-12)), "theta_lock outside [θ1, θ2]")
        ballistic = ylo + vlo**2 / (2 * p.g)
        flag(
            "ok_inconsistent",
            ok & ~(np.abs(a - ballistic) <= IDENTITY_RTOL * (np.abs(a) + p.l_rest)),
            "next apex is not y_lo + v_lo²/2g",
        )
        td, htd = _col(b, "t_touchdown")
        t_fall = np.sqrt(np.maximum(2 * (y - y_td) / p.g, 0.0))
        flag(
            "ok_inconsistent",
            htd & ~(np.abs(td - t_fall) <= IDENTITY_RTOL * (t_fall + 1e-9)),
            "t_touchdown differs from the fall's closed form",
        )


#: the exact hopper's COM flight take-off -> apex is integrated (rtol 1e-10), not closed form: a looser identity
HOPPER_EXACT_RTOL = 1e-7


def _hopper_checks(m, S, U, b, ok, flag):
    p = m.params
    g = p.g
    st = b.status
    for name, val in _fields(b).items():
        d = np.asarray(val.data, float)
        fin = np.all(np.isfinite(d), axis=1) if d.ndim == 2 else np.isfinite(d)
        msk = np.ma.getmaskarray(val)
        msk = msk.any(axis=1) if msk.ndim == 2 else msk
        flag("ok_nonfinite", ok & ~fin, f"{name} not finite on an OK row")
        if name != "t_bottom":  # defined only if the stance reached its leg-length minimum before take-off
            flag("ok_nonfinite", ok & msk, f"{name} masked on an OK row")
    A = np.asarray(b.apex.data, float)
    T = np.asarray(b.takeoff.data, float)
    with np.errstate(all="ignore"):
        if not m.is_exact:
            # the approximate touchdown is the closed-form fall of the upright, leg-at-rest hopper
            below = S[:, 1] <= hopper_y_touchdown(p, U[:, 0])
            flag(
                "ok_impossible",
                below & (st != StepStatus.APEX_BELOW_TOUCHDOWN),
                "stance status for an apex at or below touchdown",
            )
            flag(
                "ok_impossible",
                ~below & (st == StepStatus.APEX_BELOW_TOUCHDOWN),
                "APEX_BELOW_TOUCHDOWN above touchdown",
            )
            flag("ok_impossible", ok & ~(A[:, 2] > 0), "OK with a non-positive forward speed")
        flag("ok_impossible", ok & ~(A[:, 1] > 0), "next apex at or below the ground")
        flag("ok_impossible", ok & ~(T[:, 3] > 0), "take-off vertical COM velocity <= 0 on an OK row")
        flag("ok_impossible", ok & ~(T[:, 1] > 0), "take-off COM at or below the ground")
        tto = np.asarray(b.t_takeoff.data, float)
        flag("ok_impossible", ok & ~(tto > 0), "t_takeoff <= 0")
        ttd = np.asarray(b.t_touchdown.data, float)
        flag("ok_impossible", ok & ~(ttd >= 0), "t_touchdown < 0")
        tb, hb = _col(b, "t_bottom")
        flag("ok_impossible", ok & hb & ~((tb >= 0) & (tb <= tto * (1 + 1e-12))), "t_bottom outside [0, t_takeoff]")
        tap = np.asarray(b.t_apex.data, float)
        flag("ok_impossible", ok & ~(tap > tto), "t_apex <= t_takeoff")
        for name in ("n_torque_sat", "n_current_sat"):
            v = np.asarray(getattr(b, name).data, float)
            flag(
                "ok_impossible",
                ~np.ma.getmaskarray(getattr(b, name)) & ~((v >= 0) & (v == np.round(v))),
                f"{name} not a count",
            )
        # the COM is ballistic from take-off to the apex
        rtol = HOPPER_EXACT_RTOL if m.is_exact else IDENTITY_RTOL
        apex_x = T[:, 0] + T[:, 2] * T[:, 3] / g
        apex_y = T[:, 1] + T[:, 3] ** 2 / (2 * g)
        rel = lambda a, b_, s: np.abs(a - b_) <= rtol * (np.abs(b_) + s)  # noqa: E731
        sc = p.ell0 + T[:, 3] ** 2 / g
        good = (
            rel(A[:, 0], apex_x, sc + np.abs(T[:, 0]))
            & rel(A[:, 1], apex_y, sc)
            & rel(A[:, 2], T[:, 2], math.sqrt(g * p.ell0))
        )
        flag("ok_inconsistent", ok & ~good, "next apex is not the ballistic COM apex of the take-off state")
        # impact: never gains energy
        loss = np.asarray(b.impact_loss.data, float)
        hl = ~np.ma.getmaskarray(b.impact_loss)
        E = (p.M + p.m) * (0.5 * S[:, 2] ** 2 + g * np.abs(S[:, 1])) + p.M * g * p.ell0
        flag("ok_impossible", ok & hl & ~(loss >= -1e-9 * E), "the touchdown impact gained energy")


def _scalar_vs_row(m, s, u, row):
    """None if ``m.step(s, u)`` equals the batch row, else a description (check_return_map's tolerance)."""
    one = m.step(s, u)
    if one.status != row["status"]:
        return f"status scalar {one.status.name} != batch {row['status'].name}"
    for name, val in row.items():
        if name == "status" or not hasattr(one, name):
            continue
        sv = getattr(one, name)
        if (val is None) != (sv is None):
            return f"{name}: scalar {sv!r} vs batch {val!r}"
        if val is not None and not np.allclose(
            np.asarray(sv, float), np.asarray(val, float), rtol=1e-12, atol=1e-13, equal_nan=True
        ):
            return f"{name}: scalar {sv!r} != batch {val!r}"
    return None


class FuzzReport:
    """Counts of failures by kind over fuzzed batches, with the first examples of each."""

    def __init__(self):
        self.rows = 0
        self.ok = 0
        self.rejected = 0
        self.counts = Counter()
        self.examples: dict[str, list] = {}
        self.statuses = Counter()
        self.scanned = False  # whether the rows were re-run one by one to find those that raise
        self.culprits = 0  # rows found that raise alone

    def add(self, kind, n, example):
        if n:
            self.counts[kind] += int(n)
            ex = self.examples.setdefault(kind, [])
            if len(ex) < 3:
                ex.append(example)

    def merge_counts_only(self, other):
        """Add ``other``'s failure counts and examples (not its rows)."""
        self.counts.update(other.counts)
        for k, v in other.examples.items():
            ex = self.examples.setdefault(k, [])
            ex[:0] = v[: max(0, 3 - len(ex))]

    def merge(self, other):
        self.scanned = self.scanned or other.scanned
        self.culprits += other.culprits
        self.rows += other.rows
        self.ok += other.ok
        self.rejected += other.rejected
        self.counts.update(other.counts)
        self.statuses.update(other.statuses)
        for k, v in other.examples.items():
            ex = self.examples.setdefault(k, [])
            ex.extend(v[: max(0, 3 - len(ex))])

    @property
    def clean(self):
        return not any(self.counts[k] for k in FAILURE_KINDS)

    def describe(self):
        lines = [
            f"rows {self.rows}, OK {self.ok}, rejected (ParameterError/TypeError) {self.rejected}",
            "failures: " + ", ".join(f"{k} {self.counts[k]}" for k in FAILURE_KINDS if self.counts[k]),
        ]
        for k in FAILURE_KINDS:
            for e in self.examples.get(k, []):
                lines.append(f"  {k}: {e}")
        return "\n".join(lines)


def _threads(n):
    n = max(1, min(n, numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)


def fuzz_batch(m, S, U, rng=None, scalar_rows=SCALAR_ROWS, determinism=True, threads=True, scan=True) -> FuzzReport:
    """Run every check on one batch of map ``m``; a :class:`FuzzReport`.

    If ``step_batch`` raises, or (with ``scan``; ``scan="serious"``: only with a failure in
    ``SERIOUS_KINDS``) returns a batch with failures, the rows whose scalar step raises are found
    and counted as ``exception``; a batch that returned normally
    although one of its rows raises counts once as ``silent_exception`` (its other rows cannot be
    trusted, the reliability review, finding 1), and the checks are re-run on the rows that do not raise.
    """
    n = len(S)
    desc = _describer(m, S, U)
    rep, exc = _fuzz_once(m, S, U, rng, scalar_rows, determinism, threads, desc)
    if scan == "serious":  # only failures that the debris of a kernel exception typically leaves
        scan = any(rep.counts[k] for k in SERIOUS_KINDS)
    if exc is None and (rep.clean or not scan):
        return rep
    bad, why = _culprits(m, S, U)
    if not bad.any() or bad.all():
        if exc is not None:
            alone = "no row raises alone" if not bad.any() else "every row raises"
            rep.add("exception", n, f"step_batch raised {exc}; {alone} (first row {desc(0)})")
        rep.scanned = True
        return rep
    i = int(np.flatnonzero(bad)[0])
    out = fuzz_batch(
        m, S[~bad], U[~bad], rng=rng, scalar_rows=scalar_rows, determinism=determinism, threads=threads, scan=False
    )
    out.rows = n
    out.add(
        "exception",
        int(bad.sum()),
        f"the scalar step of {int(bad.sum())} of {n} rows raises, e.g. {why} at "
        f"{desc(i)}" + (f" (step_batch raised {exc})" if exc else ""),
    )
    if exc is None:
        first = next((f"{k}: {v[0]}" for k in FAILURE_KINDS for v in [rep.examples.get(k, [])] if v), "")
        out.add(
            "silent_exception",
            1,
            f"step_batch returned normally although {int(bad.sum())} of its {n} rows "
            f"raise alone; it reported {first[:300]}",
        )
    out.scanned = True
    out.culprits = int(bad.sum())
    return out


def _describer(m, S, U):
    return lambda i: (
        f"{type(m).__name__}({_opts(m)}) params={_pshort(m.params)} "
        f"state={S[i].tolist() if np.ndim(S[i]) else float(S[i])!r} control="
        f"{U[i].tolist() if np.ndim(U[i]) else float(U[i])!r}"
    )


def _fuzz_once(m, S, U, rng, scalar_rows, determinism, threads, desc):
    """The checks of one batch call: (report, None), or (empty report, "Type: message") if step_batch raised."""
    rep = FuzzReport()
    n = len(S)
    rep.rows = n
    model = m.inputs.model
    n_thr = numba.get_num_threads()
    try:
        _threads(2)
        try:
            b = m.step_batch(S, U)
        except _ALLOWED as e:
            rep.rejected = n
            rep.statuses[f"rejected:{type(e).__name__}"] += n
            rep.add("refused", n, f"step_batch refused rows drawn inside the declared ranges: {e}")
            return rep, None
        except Exception as e:  # noqa: BLE001
            return rep, f"{type(e).__name__}: {e}"
        st = np.asarray(b.status)
        valid = np.isin(st, list(_VALID))
        if not valid.all():
            rep.add(
                "bad_status", int((~valid).sum()), f"code {st[~valid][0]} at {desc(int(np.flatnonzero(~valid)[0]))}"
            )
        ok = st == StepStatus.OK
        rep.ok = int(ok.sum())
        for c, k in zip(*np.unique(st, return_counts=True)):
            rep.statuses[StepStatus(int(c)).name if int(c) in _VALID else f"code {c}"] += int(k)

        def flag(kind, mask, what):
            mask = np.asarray(mask, bool)
            if mask.any():
                i = int(np.flatnonzero(mask)[0])
                rep.add(kind, int(mask.sum()), f"{what}: row {i}, status {st[i]}, {desc(i)}")

        # NaN / inf in an unmasked field, any status
        for name, val in _fields(b).items():
            d = np.asarray(val.data, float)
            bad = np.ma.getmaskarray(val) == False  # noqa: E712
            bad = bad & ~np.isfinite(d)
            if bad.ndim == 2:
                bad = bad.any(axis=1)
            flag("nan_unmasked", bad, f"{name} not finite and unmasked")
        checks = {"aslip": _aslip_checks, "scm": _scm_checks, "hopper": _hopper_checks}.get(model)
        if checks is not None:  # the model's physics checks (others: the contract's checks below only)
            checks(m, S, U, b, ok, flag)
        # batch == scalar on a subset (OK rows first, then the others)
        if scalar_rows:
            rng = rng if rng is not None else np.random.default_rng(0)
            idx = np.concatenate(
                [
                    rng.permutation(np.flatnonzero(ok & valid))[: scalar_rows // 2],
                    rng.permutation(np.flatnonzero(~ok & valid)),
                ]
            )[:scalar_rows]
            for i in idx:
                i = int(i)
                try:
                    why = _scalar_vs_row(m, S[i], U[i], b.row(i))
                except _ALLOWED as e:
                    why = f"scalar step raised {type(e).__name__}: {e}"
                except Exception as e:  # noqa: BLE001
                    rep.add("exception", 1, f"step raised {type(e).__name__}: {e} at {desc(i)}")
                    continue
                if why:
                    rep.add("batch_scalar", 1, f"{why} at row {i}, {desc(i)}")
        if determinism:
            try:
                again = m.step_batch(S, U)
                if not _same_batch(b, again):
                    i = int(np.flatnonzero(b.status != again.status)[0]) if np.any(b.status != again.status) else -1
                    rep.add("nondeterministic", 1, f"two identical calls differ (first status difference row {i})")
            except Exception as e:  # noqa: BLE001
                rep.add("nondeterministic", 1, f"second call raised {type(e).__name__}: {e}")
        if threads:
            try:
                _threads(1)
                one = m.step_batch(S, U)
                if not _same_batch(b, one):
                    rep.add("threads", 1, "1 thread differs from 2 threads")
            except Exception as e:  # noqa: BLE001
                rep.add("threads", 1, f"1-thread call raised {type(e).__name__}: {e}")
    finally:
        numba.set_num_threads(n_thr)
    return rep, None


def _culprits(m, S, U):
    """Rows whose scalar step raises (what made a batch raise), and the first exception."""
    bad = np.zeros(len(S), bool)
    why = ""
    for i in range(len(S)):
        try:
            m.step(S[i], U[i])
        except _ALLOWED:
            continue
        except Exception as e:  # noqa: BLE001
            bad[i] = True
            why = why or f"{type(e).__name__}: {e}"
    return bad, why


def _opts(m):
    keys = (
        "actuation",
        "saturation",
        "fast",
        "track_work",
        "method",
        "newton_steps",
        "sensor_noise",
        "_method",
        "hip",
        "sea",
        "actuator",
        "impact",
        "attitude",
    )
    return ", ".join(f"{k}={getattr(m, k)!r}" for k in keys if hasattr(m, k))


def _pshort(p):
    return "(" + ", ".join(f"{f.name}={getattr(p, f.name):.6g}" for f in dataclasses.fields(p)) + ")"


def fuzz_config(name, seed, rows, params="wide", **kw) -> FuzzReport:
    """Fuzz configuration ``name`` on ``rows`` rows from ``seed`` ("wide" drawn parameters or the defaults)."""
    model, _ = CONFIGS[name]
    rng = np.random.default_rng(seed)
    p = params_for(model, rng) if params == "wide" else None
    rep = FuzzReport()
    if params == "wide" and p is None:
        return rep
    try:
        m = make_map(name, p)
    except _ALLOWED:
        return rep
    S, U = rows_for(model, m.params, rows, rng, name)
    return fuzz_batch(m, S, U, rng=rng, **kw)


# ================================================================ the property tests
@pytest.mark.parametrize("name", sorted(n for n in CONFIGS if CONFIGS[n][0] != "hopper"))
@given(seed=st.integers(0, 2**63 - 1), defaults=st.booleans())
@settings(deadline=None, phases=(Phase.explicit, Phase.reuse, Phase.generate))  # a smaller seed is no simpler batch
def test_fuzz_wide(name, seed, defaults):
    """Wide parameters (or the defaults) and wide / edge rows: no failure of any kind."""
    rep = fuzz_config(name, seed, ROWS, params="default" if defaults else "wide")
    assert rep.clean, rep.describe()


@pytest.mark.parametrize("name", sorted(n for n in CONFIGS if CONFIGS[n][0] == "hopper"))
@given(seed=st.integers(0, 2**63 - 1), defaults=st.booleans())
@settings(deadline=None, max_examples=HOPPER_EXAMPLES, phases=(Phase.explicit, Phase.reuse, Phase.generate))
def test_fuzz_wide_hopper(name, seed, defaults):
    """The hopper maps (exact and approximate, every option): wide parameters or Table II, wide / edge rows."""
    rep = fuzz_config(name, seed, HOPPER_ROWS, params="default" if defaults else "wide")
    assert rep.clean, rep.describe()


#: accepted extreme parameters (the reliability review, finding 4: exceptions or inf output on 667efa0)
EXTREME_ASLIP = [
    dict(k=5e-324),
    dict(k=1e300),
    dict(g=1e308),
    dict(g=1e-300),
    dict(M=1e-300),
    dict(M=1e300),
    dict(v_c=1e-300),
    dict(v_c=1e300),
    dict(ell0=1e-200, ellk0=5e-201, ellk_min=1e-201, lc_max=1e-202),
    dict(lact_max=1e-300),
    dict(vact_max=1e-300),
    dict(lc_max=0.0),
    dict(ellk_min=0.0),
]
EXTREME_SCM = [
    dict(k=5e-324, d=0.0),
    dict(k=1e300),
    dict(m=1e-300),
    dict(m=1e300),
    dict(g=1e308),
    dict(g=1e-300),
    dict(omega=1e-300),
    dict(omega=1e300),
    dict(theta1=0.0),
    dict(theta1=math.pi / 2),
    dict(l1=1e-300),
    dict(l0=1e-300),
    dict(d=0.0),
]


def _extreme_cases():
    for kw in EXTREME_ASLIP:
        for name in (
            "aslip-exact",
            "aslip-exact[saturation]",
            "aslip-exact[none]",
            "aslip-approx",
            "aslip-approx[improved]",
            "aslip-yulicai",
        ):
            yield name, kw
    for kw in EXTREME_SCM:
        for name in ("scm-exact", "scm-exact[numeric]", "scm-approx", "scm-approx[newton_steps=1]"):
            yield name, kw


@pytest.mark.parametrize(
    "name,kw",
    list(_extreme_cases()),
    ids=lambda v: v if isinstance(v, str) else ",".join(f"{a}={b:g}" for a, b in v.items()),
)
def test_fuzz_extreme_accepted_parameters(name, kw):
    """Parameters the classes accept at their extremes: rejected with ParameterError, or fuzz-clean."""
    model, _ = CONFIGS[name]
    try:
        p = (AslipParams if model == "aslip" else ScmParams)(**kw)
        m = make_map(name, p)
    except _ALLOWED:
        return
    except Exception as e:  # noqa: BLE001
        pytest.fail(f"{name} {kw}: constructing raised {type(e).__name__}: {e}")
    rng = np.random.default_rng(1)
    S1, U1 = m.sample_inputs(16, rng)
    S2, U2 = rows_for(model, p, 16, rng)
    rep = fuzz_batch(m, np.concatenate([S1, S2]), np.concatenate([U1, U2]), rng=rng, scalar_rows=6)
    assert rep.clean, rep.describe()


# ================================================= the reliability review, finding 1: kernels must never raise
def test_scm_theta1_at_pi_over_2_exact_strides():
    """ScmParams(theta1=π/2) is inside its documented closed range; exact strides must not raise."""
    p = ScmParams(theta1=math.pi / 2)
    for m in (ScmExactMap(p), ScmExactMap(p, numeric=True)):
        y = np.linspace(p.y_touchdown + 0.01, p.y_touchdown + 0.5, 96)
        th = np.linspace(0.1, math.pi / 2, 96)
        for i in (0, 40, 95):
            s = m.step(y[i], th[i])  # ZeroDivisionError on 667efa0
            assert isinstance(s.status, StepStatus)
        rep = fuzz_batch(m, y[:, None], th[:, None], scalar_rows=8)
        assert rep.clean, rep.describe()


@pytest.mark.parametrize("gamma", [1.0, 1.5, 2.0])
@pytest.mark.parametrize(
    "name",
    [
        "aslip-exact",
        "aslip-exact[none]",
        "aslip-exact[fast=False]",
        "aslip-exact[saturation]",
        "aslip-exact[sensor_noise]",
        "aslip-approx",
        "aslip-yulicai",
    ],
)
def test_vertical_drop_on_a_soft_spring(name, gamma):
    """θ_TD = π/2, ẋ = 0 on a soft spring: no exception, a typed status, a sane row."""
    m = make_map(name, AslipParams.from_gamma(gamma))
    S = np.array([[0.0, y, 0.0] for y in (1.0 + 1e-9, 1.05, 1.2, 1.5, 2.0, 3.0)])
    U = np.array([math.pi / 2, 0.0, 0.0])
    for s in S:
        st_ = m.step(s, U).status  # raises on 667efa0 for the exact maps at γ <= 2
        assert isinstance(st_, StepStatus)
    rep = fuzz_batch(m, S, np.repeat(U[None, :], len(S), axis=0), scalar_rows=6)
    assert rep.clean, rep.describe()


# ====================================== the reliability review, finding 4: bad inputs of map calls are rejected
def _rejects(fn):
    try:
        fn()
    except _ALLOWED:
        return True
    return False


BAD_CALLS = {
    "scm step with a 2-tuple apex (silently truncated)": lambda: ScmExactMap().step((0.6, 99.0), 0.4),
    "scm step with a 2-tuple control": lambda: ScmExactMap().step(0.6, (0.4, 99.0)),
    "scm step_batch with a (3, 2) apex array (reshaped to 6 rows)": lambda: ScmExactMap().step_batch(
        np.ones((3, 2)), 0.4
    ),
    "aslip step_batch with a (3, 2) apex array (reshaped to 2 rows)": lambda: AslipExactMap().step_batch(
        np.ones((3, 2)), np.array([1.8, 0.0, 0.0])
    ),
    "aslip step_batch with a (2, 2, 3) apex array": lambda: AslipExactMap().step_batch(
        np.ones((2, 2, 3)), np.array([1.8, 0.0, 0.0])
    ),
    "aslip step_batch with (4, 3) apex and (2, 3) control": lambda: AslipExactMap().step_batch(
        np.ones((4, 3)), np.ones((2, 3))
    ),
    "aslip step with a (3, 1) apex": lambda: AslipExactMap().step(np.array([[0.0], [1.4], [2.0]]), (1.8, 0.0, 0.0)),
    "scm step with a string apex": lambda: ScmExactMap().step("0.6", 0.4),
    "scm step with a bool apex": lambda: ScmExactMap().step(True, 0.4),
    "scm step with a complex apex": lambda: ScmExactMap().step(0.6 + 0j, 0.4),
    "scm step with a bool control": lambda: ScmExactMap().step(0.6, False),
    "aslip step with a string in the apex": lambda: AslipExactMap().step((0.0, "1.4", 2.0), (1.8, 0.0, 0.0)),
    "aslip step with a bool in the apex": lambda: AslipExactMap().step((0.0, 1.4, True), (1.8, 0.0, 0.0)),
    "aslip step with a complex in the control": lambda: AslipExactMap().step((0.0, 1.4, 2.0), (1.8 + 0j, 0.0, 0.0)),
    "aslip step_batch with a string array": lambda: AslipExactMap().step_batch(
        np.array([["0", "1.4", "2"]]), np.array([1.8, 0.0, 0.0])
    ),
    "aslip step_batch with a bool array": lambda: AslipExactMap().step_batch(
        np.ones((2, 3), bool), np.array([1.8, 0.0, 0.0])
    ),
    "scm step_batch with a complex array": lambda: ScmExactMap().step_batch(np.array([0.6 + 0j, 0.7]), 0.4),
    "AslipExactMap(saturation='no') (truthy string turns saturation on)": lambda: AslipExactMap(saturation="no"),
    "AslipExactMap(fast='no')": lambda: AslipExactMap(fast="no"),
    "AslipExactMap(track_work='no')": lambda: AslipExactMap(track_work="no"),
    "ScmExactMap(numeric='no')": lambda: ScmExactMap(numeric="no"),
    "AslipExactMap(sensor_noise=0.1) (AttributeError)": lambda: AslipExactMap(sensor_noise=0.1),
    "AslipExactMap(params=...) of the wrong model": lambda: AslipExactMap(ScmParams()),
    "ScmApproxMap(newton_steps=10**12) (hangs)": lambda: ScmApproxMap(newton_steps=10**12),
    "ScmApproxMap(newton_steps=2.0)": lambda: ScmApproxMap(newton_steps=2.0),
    "AslipExactMap(sensor_noise=SensorNoise(seed=nan))": lambda: AslipExactMap(
        sensor_noise=SensorNoise(seed=float("nan"))
    ),
    "AslipExactMap(sensor_noise=SensorNoise(seed=-1))": lambda: AslipExactMap(sensor_noise=SensorNoise(seed=-1)),
    "AslipExactMap(sensor_noise=SensorNoise(seed=1.5))": lambda: AslipExactMap(sensor_noise=SensorNoise(seed=1.5)),
}


@pytest.mark.parametrize("what", list(BAD_CALLS))
def test_bad_input_is_rejected(what):
    """The reliability review, finding 4: a ParameterError (or TypeError for a wrong type), never a silent guess."""
    try:
        BAD_CALLS[what]()
    except _ALLOWED:
        return
    except Exception as e:  # noqa: BLE001
        pytest.fail(f"{what}: raised {type(e).__name__}: {e} (want ParameterError / TypeError)")
    pytest.fail(f"{what}: accepted")


def test_newton_steps_is_bounded_without_hanging():
    """A huge newton_steps must be refused at construction (calling it would hang on 667efa0)."""
    with pytest.raises(ParameterError):
        ScmApproxMap(newton_steps=10**12)


# ================================== the reliability review, finding 6: the contract holds with sensor noise
@pytest.mark.parametrize(
    "noise", [SensorNoise(), SensorNoise(seed=7), SensorNoise(0.0, 0.0, 0.0)], ids=["default", "seed7", "noiseless"]
)
def test_check_return_map_with_sensor_noise(noise):
    check_return_map(AslipExactMap(sensor_noise=noise), n=32, seed=3)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_check_return_map_every_option(name):
    check_return_map(make_map(name, None), n=24, seed=11)
