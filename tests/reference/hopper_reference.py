"""Independent reference of one planar-hopper jump: plain scipy ``solve_ivp``, no slipkit code.

Written from the model description (Piovan & Byl 2016 Fig. 22; docs/paper-notes.md "Planar hopper";
slipkit's docs/decisions.md for the controllers the paper leaves open), with the equations
of motion derived by hand from the Lagrangian (not the sympy-generated code):

Flight, q = (x, y, φ, θ, ℓ), r = ℓ - ℓ_l, s = sin θ, c = cos θ:
    (M+m) ẍ + m r s θ̈ - m c ℓ̈ + m (2 ℓ̇ θ̇ s + r θ̇² c) = 0
    (M+m) ÿ - m r c θ̈ - m s ℓ̈ + m (r θ̇² s - 2 ℓ̇ θ̇ c) = -(M+m) g
    J φ̈ = τ
    m r s ẍ - m r c ÿ + (m r² + J_l) θ̈ + 2 m r ℓ̇ θ̇ - m g r c = -τ
    -m c ẍ - m s ÿ + m ℓ̈ - m r θ̇² - m g s = F
Stance (foot pinned), I_s = M ℓ² + m ℓ_l² + J_l:
    I_s θ̈ + 2 M ℓ ℓ̇ θ̇ + (M ℓ + m ℓ_l) g c = -τ,   M ℓ̈ - M ℓ θ̇² + M g s = F,   J φ̈ = τ.
Touchdown: the general impulse solution [M -Jᵀ; J 0] of the foot's plastic impact (numpy).
Events by ``solve_ivp`` (terminal, then restarted), including the kinks of the saturations.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-11
ATOL = 1e-12


class Ref:
    def __init__(
        self,
        M=10.0,
        m=1.0,
        J=10.0,
        J_l=1.0,
        ell0=1.0,
        ell_l=0.5,
        ellk0=0.5,
        ellk_min=0.05,
        k=1962.0,
        v_c=0.5,
        u_max=20.0,
        tau_max=50.0,
        b=50.0,
        f=5.0,
        kappa=68.8,
        m_eff=10.0,
        g=9.81,
        kp_flight=750.0,
        kd_flight=60.0,
        omega_leg=40.0,
        retract=0.1,
        omega_act=80.0,
        kp_att=120.0,
        kd_att=35.0,
        kff_att=1.0,
        actuator="pid",
    ):
        self.__dict__.update(locals())
        del self.__dict__["self"]

    # ---------------------------------------------------------------- flight
    def mass_flight(self, q):
        M, m, J, Jl, ll = self.M, self.m, self.J, self.J_l, self.ell_l
        x, y, phi, th, l = q
        r = l - ll
        s, c = math.sin(th), math.cos(th)
        A = np.zeros((5, 5))
        A[0, 0] = A[1, 1] = M + m
        A[2, 2] = J
        A[3, 3] = m * r * r + Jl
        A[4, 4] = m
        A[0, 3] = A[3, 0] = m * r * s
        A[1, 3] = A[3, 1] = -m * r * c
        A[0, 4] = A[4, 0] = -m * c
        A[1, 4] = A[4, 1] = -m * s
        return A

    def bias_flight(self, q, qd, tau):
        """Right-hand side without F: A q̈ = b + e_ℓ F."""
        M, m, ll, g = self.M, self.m, self.ell_l, self.g
        x, y, phi, th, l = q
        xd, yd, phid, thd, ld = qd
        r = l - ll
        s, c = math.sin(th), math.cos(th)
        return np.array(
            [
                -m * (2 * ld * thd * s + r * thd * thd * c),
                -(M + m) * g - m * (r * thd * thd * s - 2 * ld * thd * c),
                tau,
                -tau - 2 * m * r * ld * thd + m * g * r * c,
                m * r * thd * thd + m * g * s,
            ]
        )

    def flight_rhs(self, t, z, up, th_td):
        q, qd = z[:5], z[5:]
        tau = min(max(-self.kp_flight * (th_td - q[3]) + self.kd_flight * qd[3], -self.tau_max), self.tau_max)
        w = self.omega_leg
        lref = self.ell0 - (self.retract if up else 0.0)
        a_l = w * w * (lref - q[4]) - 2 * w * qd[4]
        A = self.mass_flight(q)
        b = self.bias_flight(q, qd, tau) - A[:, 4] * a_l
        A2 = A.copy()
        A2[:, 4] = 0.0
        A2[4, 4] = -1.0
        sol = np.linalg.solve(A2, b)
        qdd = np.r_[sol[:4], a_l]
        return np.r_[qd, qdd]

    def com(self, z):
        M, m, ll = self.M, self.m, self.ell_l
        x, y, phi, th, l, xd, yd, phid, thd, ld = z
        r = l - ll
        s, c = math.sin(th), math.cos(th)
        xl, yl = x - r * c, y - r * s
        vxl, vyl = xd - ld * c + r * thd * s, yd - ld * s - r * thd * c
        return np.array([(M * x + m * xl), (M * y + m * yl), (M * xd + m * vxl), (M * yd + m * vyl)]) / (M + m)

    # ---------------------------------------------------------------- stance
    def stance_parts(self, z, lc_rate):
        M, m, J, Jl, ll, g, k = self.M, self.m, self.J, self.J_l, self.ell_l, self.g, self.k
        th, l, phi, thd, ld, phid, la, lad, ie, lc = z
        s, c = math.sin(th), math.cos(th)
        lnl = M / k * (g * s - l * thd * thd)
        if self.actuator == "ideal":
            la = lnl + lc
        F = k * (self.ell0 + la - l)
        thdd_slip = -(2 * ld * thd + g * c) / l
        tu = -((m * ll * ll + Jl) * thdd_slip + m * ll * g * c) + self.tau_c
        tau = min(max(tu, -self.tau_max), self.tau_max)
        Is = M * l * l + m * ll * ll + Jl
        thdd = (-tau - 2 * M * l * ld * thd - (M * l + m * ll) * g * c) / Is
        ldd = (F + M * l * thd * thd - M * g * s) / M
        phidd = tau / J
        uu = u = ladd = e = 0.0
        if self.actuator == "pid":
            lnld = M / k * (g * c * thd - ld * thd * thd - 2 * l * thd * thdd)
            e = lnl + lc - la
            ed = lnld + lc_rate - lad
            w = self.omega_act
            a = 3 * w * w * e + 3 * w * ed + w**3 * ie
            sg = math.tanh(lad / 0.01)
            uu = -(self.m_eff * (a + self.f * sg) + self.b * lad) / self.kappa
            u = min(max(uu, -self.u_max), self.u_max)
            ladd = (-self.b * lad - self.kappa * u) / self.m_eff - self.f * sg
        ay_b = (ldd - l * thd * thd) * s + (l * thdd + 2 * ld * thd) * c
        ay_l = ll * (-thd * thd * s + thdd * c)
        Ry = M * ay_b + m * ay_l + (M + m) * g
        return dict(thdd=thdd, ldd=ldd, phidd=phidd, ladd=ladd, e=e, la=la, tu=tu, uu=uu, Ry=Ry)

    def stance_rhs(self, t, z, lc_rate):
        d = self.stance_parts(z, lc_rate)
        pid = self.actuator == "pid"
        return np.array(
            [
                z[3],
                z[4],
                z[5],
                d["thdd"],
                d["ldd"],
                d["phidd"],
                z[7] if pid else 0.0,
                d["ladd"] if pid else 0.0,
                d["e"] if pid else 0.0,
                lc_rate,
            ]
        )

    # ---------------------------------------------------------------- one jump
    def jump(self, com_apex, th_td, lc1, lc2):
        """Apex (COM x, y, ẋ; upright, leg vertical at ℓ0, at rest) -> (status, next COM apex (x, y, ẋ), info)."""
        M, m, ll, g, ell0 = self.M, self.m, self.ell_l, self.g, self.ell0
        mu = m / (M + m)
        xa, ya, dxa = com_apex
        z = np.array([xa, ya + mu * (ell0 - ll), 0.0, math.pi / 2, ell0, dxa, 0.0, 0.0, 0.0, 0.0])
        t = 0.0

        def run_flight(z, t, up, t_end, stop_events):
            tsat = lambda tt, zz, *_: abs(-self.kp_flight * (th_td - zz[3]) + self.kd_flight * zz[8]) - self.tau_max
            on = tsat(t, z) > 0
            while True:
                evs = list(stop_events)
                # a kink of the saturation: the next crossing is the opposite of the current side
                tsat.terminal, tsat.direction = True, (-1 if on else 1)
                sol = solve_ivp(
                    self.flight_rhs,
                    (t, t_end),
                    z,
                    method="DOP853",
                    rtol=RTOL,
                    atol=ATOL,
                    events=evs + [tsat],
                    args=(up, th_td),
                )
                z, t = sol.y[:, -1], sol.t[-1]
                hit = [i for i, te in enumerate(sol.t_events) if len(te)]
                if not hit:
                    return "end", z, t
                i = hit[0]
                if i < len(evs):
                    return i, sol.y_events[i][0], sol.t_events[i][0]
                z, t = sol.y_events[i][0], sol.t_events[i][0]
                on = not on

        foot_y = lambda tt, zz, *_: zz[1] - zz[4] * math.sin(zz[3])
        foot_y.terminal = True
        foot_y.direction = -1
        what, z, t = run_flight(z, t, False, 10.0, [foot_y])
        if what != 0:
            return "no touchdown", None, {}
        t_td = t
        th_real = z[3]
        # plastic impact: general impulse solution
        q = z[:5]
        A = self.mass_flight(q)
        s, c = math.sin(q[3]), math.cos(q[3])
        Jc = np.array([[1, 0, 0, q[4] * s, -c], [0, 1, 0, -q[4] * c, -s]])
        K = np.zeros((7, 7))
        K[:5, :5] = A
        K[:5, 5:] = -Jc.T
        K[5:, :5] = Jc
        qd_post = np.linalg.solve(K, np.r_[A @ z[5:], 0, 0])[:5]
        foot_x = q[0] - q[4] * c
        th, l, phi = q[3], q[4], q[2]
        vr = qd_post[0] * c + qd_post[1] * s  # the body's velocity relative to the pinned foot
        thd = qd_post[3]
        ld = qd_post[4]
        assert abs(vr - ld) < 1e-9  # consistent: the foot is at rest
        lnl = M / self.k * (g * s - l * thd * thd)
        zs = np.array([th, l, phi, thd, ld, qd_post[2], lnl, 0.0, 0.0, 0.0])
        # constant attitude torque of the stance: the leg's swing momentum returned over a half period (divided by
        # the body's share M l^2 / (M l^2 + I_l) of a torque while the hip cancels the leg's inertia), plus a PD
        i_rel = self.J_l + M * self.m / (M + self.m) * (l - self.ell_l) ** 2
        t_half = math.pi * math.sqrt(M / self.k)
        share = M * l * l / (M * l * l + self.m * self.ell_l**2 + self.J_l)
        ff = -i_rel * thd / t_half / share
        self.tau_c = self.kff_att * ff - self.kp_att * phi - self.kd_att * qd_post[2]
        lc_rate = math.copysign(self.v_c, lc1) if lc1 != 0 else 0.0
        target = lc1
        pre = ld < 0
        if not pre:
            target = lc2
            lc_rate = math.copysign(self.v_c, lc2) if lc2 != 0 else 0.0
        if self.actuator == "pid":
            d = self.stance_parts(zs, lc_rate)
            zs[7] = M / self.k * (g * c * thd - ld * thd * thd - 2 * l * thd * d["thdd"])
        t_bottom = None
        t_max = t + 4 * 2 * math.pi * math.sqrt(M / self.k)
        d0 = self.stance_parts(zs, lc_rate)
        ts_on = abs(d0["tu"]) > self.tau_max
        is_on = abs(d0["uu"]) > self.u_max
        while True:
            la_of = lambda zz: self.stance_parts(zz, lc_rate)["la"]
            ev_bottom = lambda tt, zz, *_: zz[4] if pre else 1.0
            ev_bottom.terminal, ev_bottom.direction = True, 1
            ev_to = lambda tt, zz, *_: zz[1] - ell0 - la_of(zz)
            ev_to.terminal, ev_to.direction = True, 1
            ev_ramp = lambda tt, zz, *_: ((zz[9] - target) * math.copysign(1, lc_rate)) if lc_rate != 0 else -1.0
            ev_ramp.terminal, ev_ramp.direction = True, 1
            ev_ts = lambda tt, zz, *_: abs(self.stance_parts(zz, lc_rate)["tu"]) - self.tau_max
            ev_ts.terminal, ev_ts.direction = True, (-1 if ts_on else 1)
            ev_is = lambda tt, zz, *_: (
                (abs(self.stance_parts(zz, lc_rate)["uu"]) - self.u_max) if self.actuator == "pid" else -1.0
            )
            ev_is.terminal, ev_is.direction = True, (-1 if is_on else 1)
            ev_rev = lambda tt, zz, *_: zz[4] * math.cos(zz[0]) - zz[1] * zz[3] * math.sin(zz[0])
            ev_rev.terminal, ev_rev.direction = True, -1
            sol = solve_ivp(
                self.stance_rhs,
                (t, t_max),
                zs,
                method="DOP853",
                rtol=RTOL,
                atol=ATOL,
                events=[ev_bottom, ev_to, ev_ramp, ev_ts, ev_is, ev_rev],
                args=(lc_rate,),
            )
            hit = [i for i, te in enumerate(sol.t_events) if len(te)]
            if not hit:
                return "no liftoff", None, {}
            i = hit[0]
            zs, t = sol.y_events[i][0].copy(), sol.t_events[i][0]
            if i == 0:
                pre = False
                t_bottom = t - t_td
                target = lc2
                dd = lc2 - zs[9]
                lc_rate = 0.0 if dd == 0 else math.copysign(self.v_c, dd)
            elif i == 1:
                break
            elif i == 2:
                zs[9] = target
                lc_rate = 0.0
            elif i == 3:
                ts_on = not ts_on
            elif i == 4:
                is_on = not is_on
            elif i == 5:
                return "reversal", None, {}
        t_to = t
        th, l, phi, thd, ld, phid = zs[:6]
        s, c = math.sin(th), math.cos(th)
        z = np.array([foot_x + l * c, l * s, phi, th, l, ld * c - l * thd * s, ld * s + l * thd * c, phid, thd, ld])
        vyc = self.com(z)[3]
        if vyc <= 0:
            return "no apex", None, {}
        scuff = lambda tt, zz, *_: zz[1] - zz[4] * math.sin(zz[3]) + 1e-9
        scuff.terminal, scuff.direction = True, -1
        what, z, t = run_flight(z, t, True, t + vyc / g, [scuff])
        if what != "end":
            return "scuff", None, {}
        cm = self.com(z)
        return (
            "ok",
            np.array([cm[0], cm[1], cm[2]]),
            dict(
                t_touchdown=t_td,
                t_bottom=t_bottom,
                t_takeoff=t_to - t_td,
                theta_touchdown=th_real,
                phi=z[2],
                theta=z[3],
                ell=z[4],
            ),
        )
