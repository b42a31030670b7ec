"""Independent active-SLIP reference with actuator saturation: plain ``scipy.integrate.solve_ivp``.

Shares no code with slipkit.  Written from the paper (Piovan & Byl 2016, eq. 2-4, Table I),
docs/paper-notes.md and the saturation law stated in the ``AslipExactMap`` docstring and in
docs/decisions.md:

* ℓ_act is a state; ℓ̇_act = clip(ṙ + G (r - ℓ_act), ±vact_max) with
  r = clip(ℓ_nl + ℓ_c, ±lact_max), ṙ = 0 while r is clipped, G = 40 ω (ω = √(k/M)),
  and ℓ_act held at ±lact_max (it never moves beyond the position limit);
* ℓ_nl = M/k (g sin θ - ℓ θ̇²) (eq. 4), ℓ_c the signed ramp at v_c: from 0 toward
  ℓ_c1 at touchdown, from wherever it is toward ℓ_c2 at the bottom (ℓ̇ crossing 0
  upward); take-off before the bottom is allowed (the spring may unload first);
* at touchdown ℓ = ℓ0 and the actuator is pre-positioned: ℓ_act(TD) = ℓ_nl,TD
  (clipped to ±lact_max, which never binds in the Table I box for γ >= 10);
* take-off when δ = ℓ - ℓ0 - ℓ_act crosses 0 upward.

Every discontinuity of the right-hand side is located as an event and the
integration restarts there with the new mode, so no step straddles a switch:
the position clip of r (ℓ_nl + ℓ_c = ±lact_max), the rate clip
(ṙ + G(r - ℓ_act) = ±vact_max), the position hold of ℓ_act, the end of an ℓ_c
ramp, the bottom, and the sign changes of ℓ̇_act (a kink of |P_act| in the
work integral).  A bottom-out is also checked at every minimum of δ (δ̇ crossing 0
upward, a non-terminal event): solve_ivp compares event signs only at step ends and would
miss a δ that dips past the threshold and back inside one step.  Statuses are the
names of slipkit's ``StepStatus`` (strings, so that nothing is imported from slipkit),
plus ``"REFERENCE_FAILED"`` when the reference itself gives up (segment cap) -- that is counted apart by the tests.

Status rules (docs/decisions.md): apex at or below ℓ0 sin θ_TD -> APEX_BELOW_TOUCHDOWN;
ℓ_nl,TD < 0 -> SPRING_TENSION_AT_TOUCHDOWN; passive leg with ℓ̇_TD >= 0 ->
LEG_FORCE_NONPOSITIVE; ẋ crossing 0 downward -> NEGATIVE_FORWARD_SPEED; spring length
ℓ_k = ℓ_k0 + δ below ℓ_k,min -> SPRING_BOTTOM_OUT; no take-off within 4 natural
periods (2π/ω each) or y crossing 0 -> NO_LIFTOFF; ẏ <= 0 at take-off ->
LIFTOFF_VELOCITY_NONPOSITIVE.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12
ATOL = 1e-12
#: cap on restarts (mode switches); a stance has at most a few dozen
MAX_SEGMENTS = 2000
#: a restart closer than TINY to the previous one makes no progress; more than MAX_STALLS in a row
#: means the reference chatters on a switch, and it gives up (REFERENCE_FAILED, counted by the tests)
TINY = 1e-13
MAX_STALLS = 20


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


def saturated_jump(
    apex,
    control,
    M=80.0,
    ell0=1.0,
    ellk0=0.5,
    ellk_min=0.05,
    k=15696.0,
    v_c=0.5,
    lact_max=0.1,
    vact_max=1.0,
    g=9.81,
    actuation="pfl",
    gain=None,
    rtol=RTOL,
    atol=ATOL,
    max_periods=4.0,
    dense=False,
):
    """One jump of the saturated active SLIP.

    Returns a dict with ``status`` (StepStatus name) and, where defined, ``apex``
    (x, y, ẋ), ``t_touchdown``, ``t_bottom``, ``theta_bottom``, ``t_takeoff``,
    ``takeoff`` (x, y, ẋ, ẏ), ``theta_takeoff``, ``foot_x``, ``work_abs``,
    ``work_signed``, ``preload_energy``, ``l_nl_td``, and diagnostics
    ``segments`` and ``switches`` (a count per kind of mode switch).  With ``dense=True``,
    ``out["dense"]`` is a function of the touchdown-clock time returning the state
    (ℓ, ℓ̇, θ, θ̇, ℓ_act, W_abs, W_signed) over the stance (for diagnostics).
    """
    x_a, y_a, dx_a = map(float, apex)
    th_td, lc1, lc2 = map(float, control)
    if actuation in ("pfl_only", "none"):
        lc1 = lc2 = 0.0
    passive = actuation == "none"
    om = math.sqrt(k / M)
    G = 40.0 * om if gain is None else gain
    L, V = lact_max, vact_max
    out = dict(status=None, switches=dict(pos=0, rate=0, hold=0, kink=0, ramp=0), segments=0)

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
    l_nl_td = 0.0 if passive else M / k * (g * math.sin(th_td) - ell0 * thd0**2)
    out.update(t_touchdown=tf, foot_x=x_foot, l_nl_td=l_nl_td)
    if not passive and l_nl_td < 0.0:
        out["status"] = "SPRING_TENSION_AT_TOUCHDOWN"
        return out
    if passive and ld0 >= 0.0:
        out["status"] = "LEG_FORCE_NONPOSITIVE"
        return out
    out["preload_energy"] = 0.5 * k * l_nl_td**2
    t_max = max_periods * 2.0 * math.pi / om

    # ---- the law, as functions of (t, z, mode)
    def lnl(z):
        l, th, thd = z[0], z[2], z[3]
        return M / k * (g * math.sin(th) - l * thd * thd)

    def lnl_dot(z):
        l, ld, th, thd = z[0], z[1], z[2], z[3]
        thdd = (-2.0 * ld * thd - g * math.cos(th)) / l
        return M / k * (g * math.cos(th) * thd - ld * thd * thd - 2.0 * l * thd * thdd)

    # pc: position clip of r (-1, 0, +1); rc: rate clip (-1, 0, +1); hold: ℓ_act held at ∓/±L;
    # knext: direction of the next sign change of the rate command u (0 = either; after a crossing
    # the next one must come back, so a restart exactly on u = 0 cannot re-detect the same root)
    seg = dict(lc=None, lcd=None, t_end=0.0, pc=0, rc=0, hold=0, phase=0, knext=0)

    def q_of(t, z):
        return lnl(z) + seg["lc"](t)

    def r_rdot(t, z):
        if seg["pc"] != 0:
            return seg["pc"] * L, 0.0
        return q_of(t, z), lnl_dot(z) + seg["lcd"](t)

    def law_u(t, z):  # unclipped rate command
        r, rd = r_rdot(t, z)
        return rd + G * (r - z[4])

    def law_v(t, z):  # rate command after the rate clip (before the position hold)
        rc = seg["rc"]
        return rc * V if rc != 0 else law_u(t, z)

    def act_rate(t, z):
        if passive:
            return 0.0
        if seg["hold"] != 0:
            return 0.0
        return law_v(t, z)

    def rhs(t, z):
        l, ld, th, thd, a = z[0], z[1], z[2], z[3], z[4]
        delta = l - ell0 - a
        ad = act_rate(t, z)
        p_act = -k * delta * ad
        return [
            ld,
            -k / M * delta - g * math.sin(th) + l * thd * thd,
            thd,
            (-2.0 * ld * thd - g * math.cos(th)) / l,
            ad,
            abs(p_act),
            p_act,
        ]

    # ---- event functions
    def ev(fun, direction, kind):
        fun.terminal, fun.direction, fun.kind = True, direction, kind
        return fun

    def e_bottom(t, z):
        return z[1]

    def e_takeoff(t, z):
        return z[0] - ell0 - z[4]

    def e_reverse(t, z):
        return z[1] * math.cos(z[2]) - z[0] * z[3] * math.sin(z[2])

    def e_bottomout(t, z):
        return (z[0] - ell0 - z[4]) - (ellk_min - ellk0)

    def e_ground(t, z):
        return z[0] * math.sin(z[2])

    def e_dmin(t, z):
        # δ̇ = ℓ̇ - ℓ̇_act crossing 0 upward: a minimum of δ.  solve_ivp sees a sign change of an event
        # function only between step ends, so a δ that dips below the bottom-out threshold and back
        # inside one step is missed by e_bottomout; the minimum is a simple root (non-terminal) and is
        # checked against the threshold after the solve
        return z[1] - act_rate(t, z)

    e_dmin.terminal, e_dmin.direction = False, 1

    def e_qhi(t, z):
        return q_of(t, z) - L

    def e_qlo(t, z):
        return q_of(t, z) + L

    def e_uhi(t, z):
        return law_u(t, z) - V

    def e_ulo(t, z):
        return law_u(t, z) + V

    def e_ahi(t, z):
        return z[4] - L

    def e_alo(t, z):
        return z[4] + L

    def e_v(t, z):
        return law_v(t, z)

    def e_kink(t, z):
        return law_u(t, z)

    def choose_modes(t, z):
        """Modes from the state at a segment start (after a ramp end, the bottom or a pos-clip switch)."""
        if passive:
            return
        q = q_of(t, z)
        if seg["pc"] == 0:
            if q > L:
                seg["pc"] = 1
            elif q < -L:
                seg["pc"] = -1
        u = law_u(t, z)
        seg["rc"] = 1 if u > V else (-1 if u < -V else 0)
        a, v = z[4], law_v(t, z)
        if seg["hold"] == 0:
            if a >= L and v > 0 and seg["pc"] != 1:
                seg["hold"] = 1
            elif a <= -L and v < 0 and seg["pc"] != -1:
                seg["hold"] = -1
        elif seg["hold"] * v <= 0 or seg["hold"] == seg["pc"]:
            seg["hold"] = 0

    def events_for():
        evs = [
            ev(e_takeoff, 1, "takeoff"),
            ev(e_reverse, -1, "reverse"),
            ev(e_bottomout, -1, "bottomout"),
            ev(e_ground, -1, "ground"),
        ]
        evs.append(e_dmin)
        if seg["phase"] == 0:
            evs.append(ev(e_bottom, 1, "bottom"))
        if passive:
            return evs
        pc, rc, hold = seg["pc"], seg["rc"], seg["hold"]
        if pc == 0:
            evs += [ev(e_qhi, 1, "pos_on+"), ev(e_qlo, -1, "pos_on-")]
        elif pc == 1:
            evs.append(ev(e_qhi, -1, "pos_off"))
        else:
            evs.append(ev(e_qlo, 1, "pos_off"))
        if hold == 0:
            if rc == 0:
                evs += [ev(e_uhi, 1, "rate_on+"), ev(e_ulo, -1, "rate_on-")]
                if pc == 0:  # with r clipped, u = G(±L - ℓ_act) keeps its sign
                    evs.append(ev(e_kink, seg["knext"], "kink"))
            elif rc == 1:
                evs.append(ev(e_uhi, -1, "rate_off"))
            else:
                evs.append(ev(e_ulo, 1, "rate_off"))
            # the hold can only bind where the law could push ℓ_act past the limit (not while r itself
            # is clipped at that limit: there ℓ̇_act = clip(G(±L - ℓ_act)) keeps ℓ_act inside)
            if pc != 1:
                evs.append(ev(e_ahi, 1, "hold_on+"))
            if pc != -1:
                evs.append(ev(e_alo, -1, "hold_on-"))
        else:
            if rc == 0:
                evs += [ev(e_uhi, 1, "rate_on+"), ev(e_ulo, -1, "rate_on-")]
            elif rc == 1:
                evs.append(ev(e_uhi, -1, "rate_off"))
            else:
                evs.append(ev(e_ulo, 1, "rate_off"))
            evs.append(ev(e_v, -hold, "hold_off"))
        return evs

    a0 = 0.0 if passive else max(-L, min(L, l_nl_td))
    z = np.array([ell0, ld0, th_td, thd0, a0, 0.0, 0.0])
    t = 0.0
    lc, lcd, t_end = _ramp(0.0, lc1, 0.0, v_c)
    seg.update(lc=lc, lcd=lcd, t_end=t_end)
    choose_modes(t, z)
    takeoff = None
    stalls = 0
    pieces = []
    if dense:

        def dense_fun(tt):
            for t0, f in reversed(pieces):
                if tt >= t0:
                    return f(tt)
            return pieces[0][1](tt)

        out["dense"] = dense_fun
    while True:
        out["segments"] += 1
        if out["segments"] > MAX_SEGMENTS:
            out["status"] = "REFERENCE_FAILED"
            return out
        t_stop = seg["t_end"] if seg["t_end"] > t else t_max
        t_stop = min(t_stop, t_max)
        if t_stop <= t:
            out["status"] = "NO_LIFTOFF"
            return out
        evs = events_for()
        # the tracking term G (r - ℓ_act) is stiff (G = 40 ω): where it acts, keep the explicit steps
        # inside DOP853's stability interval (|h λ| = 2 < ~6), or ℓ_act rings around r at the 1e-9 level
        stiff = not passive and seg["rc"] == 0 and seg["hold"] == 0 and G > 0
        sol = solve_ivp(
            rhs,
            (t, t_stop),
            z,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=evs,
            dense_output=dense,
            max_step=2.0 / G if stiff else math.inf,
        )
        if sol.status == -1:
            out["status"] = "REFERENCE_FAILED"
            return out
        if dense:
            pieces.append((t, sol.sol))
        # the first event that fired (the earliest)
        hit, t_hit = None, math.inf
        for e, te in zip(evs, sol.t_events):
            if e is not e_dmin and te.size and te[0] < t_hit:
                hit, t_hit = e, te[0]
        if e_dmin in evs:
            j = evs.index(e_dmin)
            for te, ze in zip(sol.t_events[j], sol.y_events[j]):
                if te <= t_hit and (ze[0] - ell0 - ze[4]) - (ellk_min - ellk0) <= 0.0:
                    out["status"] = "SPRING_BOTTOM_OUT"  # a dip below the threshold between two step ends
                    return out
        if hit is not None and t_hit - t <= TINY:
            stalls += 1
            if stalls > MAX_STALLS:
                out["status"] = "REFERENCE_FAILED"
                return out
        else:
            stalls = 0
        if hit is None:
            t, z = sol.t[-1], sol.y[:, -1].copy()
            if t >= t_max:
                out["status"] = "NO_LIFTOFF"
                return out
            # the ramp ended: ℓ̇_c jumps to 0
            out["switches"]["ramp"] += 1
            lc_end = seg["lc"](t)
            seg["lc"], seg["lcd"] = (lambda tt, c=lc_end: c), (lambda tt: 0.0)
            seg["t_end"] = -math.inf
            seg["knext"] = 0
            choose_modes(t, z)
            continue
        j = evs.index(hit)
        t = float(t_hit)
        z = np.array(sol.y_events[j][0], dtype=float)
        kind = hit.kind
        if kind == "takeoff":
            takeoff = (t, z)
            break
        if kind == "reverse":
            out["status"] = "NEGATIVE_FORWARD_SPEED"
            return out
        if kind == "bottomout":
            out["status"] = "SPRING_BOTTOM_OUT"
            return out
        if kind == "ground":
            out["status"] = "NO_LIFTOFF"
            return out
        if kind == "bottom":
            out["t_bottom"], out["theta_bottom"] = t, float(z[2])
            seg["phase"] = 1
            c_now = seg["lc"](t)
            lc, lcd, t_end = _ramp(c_now, lc2, t, v_c)
            seg.update(lc=lc, lcd=lcd, t_end=t_end, knext=0)
            choose_modes(t, z)
            continue
        if kind.startswith("pos"):
            out["switches"]["pos"] += 1
            if kind == "pos_on+":
                seg["pc"] = 1
            elif kind == "pos_on-":
                seg["pc"] = -1
            else:
                seg["pc"] = 0
            if seg["hold"] == seg["pc"]:
                seg["hold"] = 0
            seg["knext"] = 0
            u = law_u(t, z)
            seg["rc"] = 1 if u > V else (-1 if u < -V else 0)
            if seg["hold"] != 0 and seg["hold"] * law_v(t, z) <= 0:
                seg["hold"] = 0
            continue
        if kind.startswith("rate"):
            out["switches"]["rate"] += 1
            seg["rc"] = {"rate_on+": 1, "rate_on-": -1, "rate_off": 0}[kind]
            seg["knext"] = 0
            continue
        if kind.startswith("hold"):
            out["switches"]["hold"] += 1
            if kind == "hold_on+":
                seg["hold"], z[4] = 1, L
            elif kind == "hold_on-":
                seg["hold"], z[4] = -1, -L
            else:
                # the held law value v crossed 0 toward the inside; with no rate clip v = u
                seg["knext"] = seg["hold"] if seg["rc"] == 0 else 0
                seg["hold"] = 0
            continue
        if kind == "kink":
            out["switches"]["kink"] += 1
            prev = sol.y[:, -2] if sol.t.size >= 2 else z
            t_prev = sol.t[-2] if sol.t.size >= 2 else t
            seg["knext"] = -1 if law_u(t_prev, prev) < 0 else 1
            continue
        raise AssertionError(kind)

    t, z = takeoff
    l, ld, th, thd = z[0], z[1], z[2], z[3]
    x, y = x_foot + l * math.cos(th), l * math.sin(th)
    vx = ld * math.cos(th) - l * thd * math.sin(th)
    vy = ld * math.sin(th) + l * thd * math.cos(th)
    out.update(
        t_takeoff=t,
        takeoff=(x, y, vx, vy),
        theta_takeoff=float(th),
        work_abs=float(z[5]) + out["preload_energy"],
        work_signed=float(z[6]) + out["preload_energy"],
    )
    if vy <= 0.0:
        out["status"] = "LIFTOFF_VELOCITY_NONPOSITIVE"
        return out
    out["apex"] = (x + vx * vy / g, y + vy * vy / (2.0 * g), vx)
    out["status"] = "OK"
    return out
