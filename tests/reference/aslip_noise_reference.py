"""Independent active-SLIP reference with a sampled, noisy PFL law: plain ``scipy.integrate.solve_ivp``.

Shares no code with slipkit.  Written from the paper (Piovan & Byl 2016 Sec. IV-C, Fig. 12),
docs/decisions.md and the ``SensorNoise`` / ``AslipExactMap`` docstrings:

* the controller samples θ, θ̇, ℓ at t_j = j·period on the touchdown clock
  (j = 0, 1, ...), adds zero-mean Gaussian noise (σ_θ, σ_θ̇, σ_ℓ), evaluates
  ℓ_nl = M/k (g sin θ_m - ℓ_m θ̇_m²) (eq. 4) and holds it until the next sample
  (zero-order hold); ℓ_c is continuous (the signed ramp of docs/paper-notes.md, target
  ℓ_c1 until the bottom, ℓ_c2 after); ℓ_act = ℓ_nl,held + ℓ_c;
* at touchdown the actuator is pre-positioned in flight to the exact
  ℓ_nl,TD (so δ(0) = -ℓ_nl,TD); the sample at t = 0 then replaces it;
* between samples the full state (ℓ, ℓ̇, θ, θ̇) is integrated; a jump of
  δ = ℓ - ℓ0 - ℓ_act across a guard at a sample instant is a take-off
  (δ jumps to >= 0) or a bottom-out (ℓ_k0 + δ < ℓ_k,min) at that instant.

The documentation does not fix the random stream (generator, draw order), so this
reference draws its own noise from ``noise_rng`` (a ``numpy.random.Generator``;
per sample three standard normals in the order θ, θ̇, ℓ): with σ = 0 it must match
slipkit to integration accuracy, with σ > 0 only in distribution.

The actuator work includes the instantaneous jumps of ℓ_act at the samples
(∫ -kδ dℓ_act over a jump = k (δ_after² - δ_before²)/2; to δ = 0 when the jump is a take-off), so that
work_signed = ΔE between the apexes (E = M g y + M ẋ²/2) holds for this law too.

Statuses as in ``aslip_saturated_reference`` (StepStatus names as strings).
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12
ATOL = 1e-12


def _ramp(c0, target, t0, v_c):
    """Signed ramp from c0 at t0 toward target at speed v_c: (value(t), rate(t), t_end).

    The functions are the *segment's* formulas, without a switch at t_end: the caller stops the
    integration at t_end and installs the constant (so that neither the last stage of a step
    ending at t_end nor an event function evaluated there sees the next segment's rate).
    """
    if target == c0 or not v_c > 0:
        return (lambda t: c0), (lambda t: 0.0), t0
    sgn = 1.0 if target > c0 else -1.0
    t_end = t0 + abs(target - c0) / v_c
    if not t_end > t0:  # a ramp shorter than the clock's resolution (ℓ_c1 = 1e-298, say)
        return (lambda t: target), (lambda t: 0.0), t0
    return (lambda t: c0 + sgn * v_c * (t - t0)), (lambda t: sgn * v_c), t_end


def noisy_jump(
    apex,
    control,
    M=80.0,
    ell0=1.0,
    ellk0=0.5,
    ellk_min=0.05,
    k=15696.0,
    v_c=0.5,
    g=9.81,
    actuation="pfl",
    sigma_theta=0.1,
    sigma_thetadot=0.1,
    sigma_ell=0.01,
    period=1e-3,
    noise_rng=None,
    rtol=RTOL,
    atol=ATOL,
    max_periods=4.0,
):
    """One jump under the sampled PFL law; a dict like ``saturated_jump``'s."""
    x_a, y_a, dx_a = map(float, apex)
    th_td, lc1, lc2 = map(float, control)
    if actuation == "pfl_only":
        lc1 = lc2 = 0.0
    if noise_rng is None:
        noise_rng = np.random.default_rng(0)
    om = math.sqrt(k / M)
    out = dict(status=None, samples=0)
    y_td = ell0 * math.sin(th_td)
    if y_a <= y_td:
        out["status"] = "APEX_BELOW_TOUCHDOWN"
        return out
    tf = math.sqrt(2.0 * (y_a - y_td) / g)
    vx, vy = dx_a, -g * tf
    xr = ell0 * math.cos(th_td)
    x_foot = x_a + dx_a * tf - xr
    ld0 = (xr * vx + y_td * vy) / ell0
    thd0 = (xr * vy - y_td * vx) / ell0**2
    l_nl_td = M / k * (g * math.sin(th_td) - ell0 * thd0**2)
    out.update(t_touchdown=tf, foot_x=x_foot, l_nl_td=l_nl_td)
    if l_nl_td < 0.0:
        out["status"] = "SPRING_TENSION_AT_TOUCHDOWN"
        return out
    out["preload_energy"] = 0.5 * k * l_nl_td**2
    t_max = max_periods * 2.0 * math.pi / om
    dmin = ellk_min - ellk0

    seg = dict(H=l_nl_td, lc=None, lcd=None, t_end=0.0, phase=0)

    def act(t):
        return seg["H"] + seg["lc"](t)

    def rhs(t, z):
        l, ld, th, thd = z[0], z[1], z[2], z[3]
        delta = l - ell0 - act(t)
        p_act = -k * delta * seg["lcd"](t)
        return [
            ld,
            -k / M * delta - g * math.sin(th) + l * thd * thd,
            thd,
            (-2.0 * ld * thd - g * math.cos(th)) / l,
            abs(p_act),
            p_act,
        ]

    def e_bottom(t, z):
        return z[1]

    e_bottom.terminal, e_bottom.direction = True, 1

    def e_takeoff(t, z):
        return z[0] - ell0 - act(t)

    e_takeoff.terminal, e_takeoff.direction = True, 1

    def e_reverse(t, z):
        return z[1] * math.cos(z[2]) - z[0] * z[3] * math.sin(z[2])

    e_reverse.terminal, e_reverse.direction = True, -1

    def e_bottomout(t, z):
        return z[0] - ell0 - act(t) - dmin

    e_bottomout.terminal, e_bottomout.direction = True, -1

    def e_ground(t, z):
        return z[0] * math.sin(z[2])

    e_ground.terminal, e_ground.direction = True, -1

    def e_dmin(t, z):
        # a minimum of δ (δ̇ crossing 0 upward, non-terminal): checked against the bottom-out threshold
        # after the solve, since solve_ivp misses a dip past it and back between two step ends
        return z[1] - seg["lcd"](t)

    e_dmin.terminal, e_dmin.direction = False, 1

    def sample(z):
        n = noise_rng.standard_normal(3)
        th_m = z[2] + sigma_theta * n[0]
        thd_m = z[3] + sigma_thetadot * n[1]
        l_m = z[0] + sigma_ell * n[2]
        out["samples"] += 1
        return M / k * (g * math.sin(th_m) - l_m * thd_m * thd_m)

    z = np.array([ell0, ld0, th_td, thd0, 0.0, 0.0])
    t = 0.0
    lc, lcd, t_end = _ramp(0.0, lc1, 0.0, v_c)
    seg.update(lc=lc, lcd=lcd, t_end=t_end)
    j = 0  # index of the next sample instant
    takeoff = None
    while True:
        t_next = j * period
        if t >= t_next - 1e-15 * max(1.0, t_next):
            # sample instant: the held ℓ_nl jumps; a jump of δ across a guard ends the stance here
            d_before = z[0] - ell0 - act(t)
            seg["H"] = sample(z)
            d_after = z[0] - ell0 - act(t)
            # a jump to δ >= 0 is a take-off here: the spring unloads at δ = 0, so book the work to 0
            jw = 0.5 * k * (min(d_after, 0.0) ** 2 - d_before**2)
            z[4] += abs(jw)
            z[5] += jw
            j += 1
            if d_after >= 0.0:
                takeoff = (t, z)
                break
            if d_after < dmin:
                out["status"] = "SPRING_BOTTOM_OUT"
                return out
            continue
        t_stop = min(t_next, t_max)
        if seg["t_end"] > t:
            t_stop = min(t_stop, seg["t_end"])
        if t_stop <= t:
            out["status"] = "NO_LIFTOFF"
            return out
        evs = [e_takeoff, e_reverse, e_bottomout, e_ground, e_dmin] + ([e_bottom] if seg["phase"] == 0 else [])
        sol = solve_ivp(
            rhs, (t, t_stop), z, method="DOP853", rtol=rtol, atol=atol, events=evs, first_step=min(t_stop - t, period)
        )
        if sol.status == -1:
            out["status"] = "REFERENCE_FAILED"
            return out
        hit, t_hit = None, math.inf
        for i, te in enumerate(sol.t_events):
            if evs[i] is not e_dmin and te.size and te[0] < t_hit:
                hit, t_hit = i, te[0]
        for te, ze in zip(sol.t_events[4], sol.y_events[4]):
            if te <= t_hit and ze[0] - ell0 - act(te) - dmin <= 0.0:
                out["status"] = "SPRING_BOTTOM_OUT"  # a dip below the threshold between two step ends
                return out
        if hit is None:
            t, z = float(sol.t[-1]), sol.y[:, -1].copy()
            if t >= t_max:
                out["status"] = "NO_LIFTOFF"
                return out
            # a ramp end (install the constant) and/or a sample instant (land exactly on the grid)
            if t == seg["t_end"]:
                c_end = seg["lc"](t)
                seg.update(lc=lambda tt, c=c_end: c, lcd=lambda tt: 0.0, t_end=-math.inf)
            if abs(t - t_next) <= 1e-15 * max(1.0, t_next):
                t = t_next
            continue
        t = float(t_hit)
        z = np.array(sol.y_events[hit][0], dtype=float)
        ev = evs[hit]
        if ev is e_takeoff:
            takeoff = (t, z)
            break
        if ev is e_reverse:
            out["status"] = "NEGATIVE_FORWARD_SPEED"
            return out
        if ev is e_bottomout:
            out["status"] = "SPRING_BOTTOM_OUT"
            return out
        if ev is e_ground:
            out["status"] = "NO_LIFTOFF"
            return out
        # the bottom: switch the ℓ_c target
        out["t_bottom"], out["theta_bottom"] = t, float(z[2])
        seg["phase"] = 1
        lc, lcd, t_end = _ramp(seg["lc"](t), lc2, t, v_c)
        seg.update(lc=lc, lcd=lcd, t_end=t_end)

    t, z = takeoff
    l, ld, th, thd = z[0], z[1], z[2], z[3]
    x, y = x_foot + l * math.cos(th), l * math.sin(th)
    vx = ld * math.cos(th) - l * thd * math.sin(th)
    vy = ld * math.sin(th) + l * thd * math.cos(th)
    out.update(
        t_takeoff=t,
        takeoff=(x, y, vx, vy),
        theta_takeoff=float(th),
        work_abs=float(z[4]) + out["preload_energy"],
        work_signed=float(z[5]) + out["preload_energy"],
    )
    if vy <= 0.0:
        out["status"] = "LIFTOFF_VELOCITY_NONPOSITIVE"
        return out
    out["apex"] = (x + vx * vy / g, y + vy * vy / (2.0 * g), vx)
    out["status"] = "OK"
    return out
