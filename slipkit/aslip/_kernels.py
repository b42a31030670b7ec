"""Compiled kernels of the active-SLIP exact map: one stride on the shared hybrid driver.

apex → ballistic descent (closed form) → touchdown → stance on the hybrid driver
(:mod:`slipkit.aslip._systems`: ``FAST`` under ideal PFL, ``FULL`` otherwise) →
take-off → ballistic ascent (closed form) → next apex.  The kernels write the
record of :data:`slipkit.aslip._outputs.OUTPUTS` by field name.  With record
buffers, the same run keeps its dense output and its closed-form segments, from
which :func:`slipkit.aslip.trajectory` samples the jump.

Actuation (``act``): ACT_NONE passive SLIP, ACT_PFL ℓ_act = ℓ_nl + ℓ_c (eq. 4 and
the two-element ℓ_c schedule), ACT_PFL_ONLY ℓ_c ≡ 0.  Actuator (``sat``):
SAT_NONE ideal, SAT_LIMITS rate/position-limited state, SAT_NOISY the PFL law
sampled from noisy measurements (``nz = (σ_θ, σ_θ̇, σ_ℓ, period)``, seeded per row).

ℓ_c schedule (see docs/paper-notes.md): ℓ_c(TD) = 0, signed ramp at v_c toward ℓ_c1; at the
bottom (ℓ̇ crosses 0 upward) the target becomes ℓ_c2 and the ramp restarts from
wherever ℓ_c has got to.  The actuator is pre-positioned in flight: ℓ_act(TD) =
ℓ_nl,TD (the spring is pre-loaded), so the stance starts with δ = -ℓ_nl,TD.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..integrate import WS_ROWS
from ..integrate.hybrid import (
    R_MAX_RESTARTS,
    R_MAX_STEPS,
    R_STOPPED,
    R_TERMINAL,
    R_UNDERFLOW,
    SolverOptions,
    Workspace,
    append_segment,
)
from ..status import StepStatus as Status
from . import _systems as systems
from ._closed import begin_stride, l_nl, seg_eval, takeoff_to_apex
from ._outputs import ACT_NONE, ACT_PFL_ONLY, OUTPUTS, SAT_LIMITS, SAT_NOISY, SAT_NONE
from .params import N_PARAMS, PARAM

__all__ = ["stride", "stride_one", "stride_rows", "stride_rows_par", "stride_record", "OUTPUTS"]

MAX_STEPS = 100000
MAX_RESTARTS = 256
#: max step (π/ω)/HMAX_DIV: a guard without rates cannot cross twice in a step unseen.  In the passive and the
#: fast PFL stances every guard that can graze reports its rate, so the cap is not needed there for the events;
#: it is kept because it is cheaper at equal accuracy: at loose rtol the capped (more, even) steps are far more
#: accurate than the tolerance asks (2e-9 at rtol 1e-6, ~10 steps a stance) and, per step, more accurate than
#: the uncapped ones (5 steps, 1e-6 at rtol 1e-6; 8.5 steps, 2e-8 at rtol 1e-8) -- benchmarks/RESULTS-floor.md
HMAX_DIV = 8.0
_TWO_PI = 2.0 * math.pi


@njit(cache=True, error_model="numpy")
def _status_of_run(code, ev):
    """Status of a stance that ended with driver code ``code`` and event ``ev`` (not a take-off)."""
    if code == R_MAX_STEPS or code == R_MAX_RESTARTS:
        return Status.MAX_STEPS
    if code == R_UNDERFLOW:
        return Status.SOLVER_FAILED
    if code == R_STOPPED:
        if ev == systems.STOP_BOTTOM_OUT:
            return Status.SPRING_BOTTOM_OUT
        return Status.NO_LIFTOFF
    if ev == systems.G_REVERSAL:
        return Status.NEGATIVE_FORWARD_SPEED
    if ev == systems.G_BOTTOM_OUT:
        return Status.SPRING_BOTTOM_OUT
    return Status.NO_LIFTOFF  # ground


@njit(cache=True, error_model="numpy")
def _is_takeoff(code, ev):
    return (code == R_TERMINAL and ev == systems.G_TAKEOFF) or (code == R_STOPPED and ev == systems.STOP_TAKEOFF_SAMPLE)


@njit(cache=True, error_model="numpy")
def _flight_down(p, a, x_a, y_a, dx_a, th_td, la, tf, segs, cnt):
    if segs.shape[0] > 0:
        p[a] = x_a
        p[a + 1] = y_a
        p[a + 2] = dx_a
        p[a + 3] = th_td
        p[a + 4] = la
        p[a + 5] = -tf
        append_segment(segs, cnt, systems.SEG_FLIGHT_DOWN, -tf, 0.0, p)


@njit(cache=True, error_model="numpy")
def _flight_up(p, a, out, g, segs, cnt):
    if segs.shape[0] > 0:
        t0 = out.t_takeoff
        for i in range(4):
            p[a + i] = out.takeoff[i]
        p[a + 4] = out.theta_takeoff
        p[a + 5] = t0
        append_segment(segs, cnt, systems.SEG_FLIGHT_UP, t0, t0 + out.takeoff[3] / g, p)


@njit(cache=True, error_model="numpy")
def stride(x_a, y_a, dx_a, th_td, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz, seed, out, rec, segs, cnt):
    """One apex-to-apex jump; fills the record ``out`` and returns the status.

    ``rec``, ``segs``, ``cnt``: record buffers of the run (0 rows: no recording).
    """
    M = P[PARAM.M]
    ell0 = P[PARAM.ell0]
    k = P[PARAM.k]
    lact_max = P[PARAM.lact_max]
    g = P[PARAM.g]
    code, tf, x_f, ld0, thd0 = begin_stride(out, x_a, y_a, dx_a, th_td, P)
    if code != Status.OK:
        return code
    w = math.sqrt(k / M)
    if act == ACT_PFL_ONLY or act == ACT_NONE:
        lc1 = 0.0
        lc2 = 0.0
    la0 = 0.0
    if act != ACT_NONE:
        la0 = l_nl(th_td, thd0, ell0, P)
        out.l_nl_td = la0
        if la0 < 0.0:
            out.status = Status.SPRING_TENSION_AT_TOUCHDOWN
            return Status.SPRING_TENSION_AT_TOUCHDOWN
        if sat == SAT_LIMITS and la0 > lact_max:
            la0 = lact_max
        if sat == SAT_NOISY:
            np.random.seed(seed)
            la0 = l_nl(
                th_td + nz[0] * np.random.randn(), thd0 + nz[1] * np.random.randn(), ell0 + nz[2] * np.random.randn(), P
            )
            if la0 <= 0.0:
                # the first (noisy) sample puts the spring at rest or in tension at once: as at any sample
                # instant (δ jumps to >= 0), the foot leaves right away; the body keeps its energy, the
                # pre-load goes back to the actuator (signed 0, unsigned ½k(ℓ_nl,TD² + la0²))
                e_exact = 0.5 * k * out.l_nl_td * out.l_nl_td
                out.preload_energy = e_exact
                out.work_abs = 2.0 * e_exact + 0.5 * k * la0 * la0
                out.work_signed = 0.0
                st = takeoff_to_apex(out, 0.0, ell0, ld0, th_td, thd0, x_f, g)  # falling: never OK
                out.status = st
                return st
    e_pre = 0.5 * k * la0 * la0
    w_abs0 = e_pre
    if sat == SAT_NOISY:
        # the actuator is pre-positioned in flight to the exact ℓ_nl,TD (the flight is ballistic and known);
        # at touchdown the sampled law takes over with the first noisy sample: an impulsive jump of ℓ_act,
        # whose work ½k(la0² - ℓ_nl,TD²) on the spring is booked (signed and unsigned)
        e_exact = 0.5 * k * out.l_nl_td * out.l_nl_td
        w_abs0 = e_exact + abs(e_pre - e_exact)
        e_pre_out = e_exact
    else:
        e_pre_out = e_pre
    out.preload_energy = e_pre_out
    # the leg must load just after touchdown: δ(0) = -ℓ_act(0) < 0, or = 0 and falling
    if la0 == 0.0 and ld0 >= 0.0:
        out.status = Status.LEG_FORCE_NONPOSITIVE
        return Status.LEG_FORCE_NONPOSITIVE
    if not (math.isfinite(tf) and math.isfinite(x_f) and math.isfinite(e_pre) and math.isfinite(w) and w > 0.0):
        out.status = Status.NONFINITE
        return Status.NONFINITE
    t_max = 4.0 * _TWO_PI / w
    h0 = 0.2 / w
    hmax = (math.pi / w) / HMAX_DIV
    pre_bottom = ld0 < 0.0
    opts = SolverOptions(rtol, atol, h0, hmax, MAX_STEPS, MAX_RESTARTS, -1)
    if act == ACT_NONE:
        p = np.zeros(systems.N_PASSIVE_P)
        for i in range(N_PARAMS):
            p[systems.S_M + i] = P[i]
        p[0] = systems.PASSIVE_COMPRESSION if pre_bottom else systems.PASSIVE_DECOMPRESSION
        p[systems.S_TMAX] = t_max
        p[1] = t_max
        p[systems.S_TB] = -1.0 if pre_bottom else 0.0
        p[systems.S_THB] = th_td
        p[systems.S_FOOT] = x_f
        _flight_down(p, systems.S_FL, x_a, y_a, dx_a, th_td, 0.0, tf, segs, cnt)
        z = np.array([ell0, ld0, th_td, thd0])
        wsp = Workspace(np.empty((WS_ROWS, 4)), np.empty((3, systems.N_PASSIVE_G)), rec, segs, cnt)
        rc, ev, t1, hn, ns = systems.run_passive(p, 0.0, z, opts, wsp)
        t_b = p[systems.S_TB]
        th_b = p[systems.S_THB]
        if _is_takeoff(rc, ev):
            st = takeoff_to_apex(out, t1, z[0], z[1], z[2], z[3], x_f, g)
        else:
            st = _status_of_run(rc, ev)
        wa, ws = 0.0, 0.0
        a_fl = systems.S_FL
    elif fast and sat == SAT_NONE:
        p = np.zeros(systems.N_FAST_P)
        for i in range(N_PARAMS):
            p[systems.F_M + i] = P[i]
        p[systems.F_MODE] = systems.FAST_STANCE_WORK if work else systems.FAST_STANCE
        p[systems.F_W] = w
        p[systems.F_TMAX] = t_max
        p[systems.F_LC2] = lc2
        p[systems.F_TARGET] = lc1 if pre_bottom else lc2
        p[systems.F_PRE] = 1.0 if pre_bottom else 0.0
        p[systems.F_TB] = -1.0 if pre_bottom else 0.0
        p[systems.F_THB] = th_td
        p[systems.F_FOOT] = x_f
        _flight_down(p, systems.F_FL, x_a, y_a, dx_a, th_td, la0, tf, segs, cnt)
        systems.fast_plan(p, 0.0, ell0, ld0, 0.0)
        z = np.array([th_td, thd0, e_pre, e_pre])
        wsp = Workspace(np.empty((WS_ROWS, 4)), np.empty((3, systems.N_FAST_G)), rec, segs, cnt)
        rc, ev, t1, hn, ns = systems.run_fast(p, 0.0, z, opts, wsp)
        t_b = p[systems.F_TB]
        th_b = p[systems.F_THB]
        if _is_takeoff(rc, ev):
            l1, ld1, ldd1 = seg_eval(
                t1 - p[systems.F_TSEG], p[systems.F_R0], p[systems.F_U], p[systems.F_A], p[systems.F_B], w
            )
            st = takeoff_to_apex(out, t1, l1, ld1, z[0], z[1], x_f, g)
        else:
            st = _status_of_run(rc, ev)
        wa, ws = z[2], z[3]
        a_fl = systems.F_FL
    else:
        p = np.zeros(systems.N_FULL_P)
        for i in range(N_PARAMS):
            p[systems.U_M + i] = P[i]
        base = systems.FULL_COMPRESSION_SAT if sat == SAT_LIMITS else systems.FULL_COMPRESSION
        p[systems.U_MODE] = base if pre_bottom else base + 1
        p[systems.U_W] = w
        p[systems.U_TMAX] = t_max
        p[systems.U_LC2] = lc2
        p[systems.U_TARGET] = lc1 if pre_bottom else lc2
        p[systems.U_ACT] = act
        p[systems.U_SAT] = sat
        p[systems.U_GAIN] = 40.0 * w
        p[systems.U_HELD] = la0
        p[systems.U_WORK] = 1.0 if work else 0.0
        p[systems.U_TB] = -1.0 if pre_bottom else 0.0
        p[systems.U_THB] = th_td
        p[systems.U_FOOT] = x_f
        p[systems.U_NEXT] = nz[3] if sat == SAT_NOISY else math.inf
        p[systems.U_PERIOD] = nz[3]
        p[systems.U_SIGTH] = nz[0]
        p[systems.U_SIGTHD] = nz[1]
        p[systems.U_SIGL] = nz[2]
        _flight_down(p, systems.U_FL, x_a, y_a, dx_a, th_td, la0, tf, segs, cnt)
        systems.full_schedule(p, 0.0)
        z = np.array([ell0, ld0, th_td, thd0, la0, w_abs0, e_pre])
        if sat == SAT_LIMITS:
            # touchdown: ℓ_act = ℓ_nl,TD clipped to ±ℓ_max; start tracking and settle the regime from there
            systems.set_regime(p, systems.REG_TRACK, 0.0, la0, la0, z)
            systems.settle_regime(p, 0.0, z)
        # saturated: the tracking transient e0 exp(-G t) (G = 40 ω) sits in the work integrand; error-control the
        # work quadratures too (otherwise off by ~1e-4 where a clip switch starts a transient) -- when the work is
        # an output: without work tracking nothing reads them, and controlling them only shortens the steps
        # (the state ℓ, ℓ̇, θ, θ̇ is error-controlled either way)
        n_err = 7 if (sat == SAT_LIMITS and work) else 4
        wsp = Workspace(np.empty((WS_ROWS, 7)), np.empty((3, systems.N_FULL_G)), rec, segs, cnt)
        rc, ev, t1, hn, ns = systems.run_full(
            p, 0.0, z, SolverOptions(rtol, atol, h0, hmax, MAX_STEPS, MAX_RESTARTS, n_err), wsp
        )
        t_b = p[systems.U_TB]
        th_b = p[systems.U_THB]
        if _is_takeoff(rc, ev):
            st = takeoff_to_apex(out, t1, z[0], z[1], z[2], z[3], x_f, g)
        else:
            st = _status_of_run(rc, ev)
        wa, ws = z[5], z[6]
        a_fl = systems.U_FL
    if t_b >= 0.0:
        out.reached_bottom = 1.0
        out.t_bottom = t_b
        out.theta_bottom = th_b
    out.work_abs = wa
    out.work_signed = ws
    if st == Status.OK and not (
        math.isfinite(wa) and math.isfinite(ws) and math.isfinite(out.apex[0]) and math.isfinite(out.apex[1])
    ):
        st = Status.NONFINITE
    if st == Status.OK or st == Status.LIFTOFF_VELOCITY_NONPOSITIVE:
        _flight_up(p, a_fl, out, g, segs, cnt)
    out.status = st
    return st


@njit(cache=True, error_model="numpy")
def stride_rows(S_, U, seeds, P, act, sat, fast, work, rtol, atol, nz, out):
    """Rows of jumps, serial (small batches: no thread launch); row i uses seed seeds[i]."""
    rec = np.zeros((0, 1))
    segs = np.zeros((0, 1))
    cnt = np.zeros(3, dtype=np.int64)
    for i in range(S_.shape[0]):
        stride(
            S_[i, 0],
            S_[i, 1],
            S_[i, 2],
            U[i, 0],
            U[i, 1],
            U[i, 2],
            P,
            act,
            sat,
            fast,
            work,
            rtol,
            atol,
            nz,
            seeds[i],
            out[i],
            rec,
            segs,
            cnt,
        )
    return out


@njit(cache=True, error_model="numpy", parallel=True)
def stride_rows_par(S_, U, seeds, P, act, sat, fast, work, rtol, atol, nz, out):
    """Rows of jumps on all threads (``stride_rows`` in parallel)."""
    rec = np.zeros((0, 1))
    segs = np.zeros((0, 1))
    cnt = np.zeros(3, dtype=np.int64)
    for i in prange(S_.shape[0]):
        stride(
            S_[i, 0],
            S_[i, 1],
            S_[i, 2],
            U[i, 0],
            U[i, 1],
            U[i, 2],
            P,
            act,
            sat,
            fast,
            work,
            rtol,
            atol,
            nz,
            seeds[i],
            out[i],
            rec,
            segs,
            cnt,
        )
    return out


@njit(cache=True, error_model="numpy")
def stride_one(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz, seed, out):
    """One jump into the one-record array ``out`` (the scalar ``step``)."""
    rec = np.zeros((0, 1))
    segs = np.zeros((0, 1))
    cnt = np.zeros(3, dtype=np.int64)
    return stride(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz, seed, out[0], rec, segs, cnt)


@njit(cache=True, error_model="numpy")
def stride_record(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz, seed, out, rec, segs, cnt):
    """One jump with its run recorded (dense output + closed-form segments) for trajectories."""
    return stride(x, y, dx, th, lc1, lc2, P, act, sat, fast, work, rtol, atol, nz, seed, out[0], rec, segs, cnt)
