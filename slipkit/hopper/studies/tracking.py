"""hopper-tracking: apex tracking of the planar hopper with the active-SLIP strategy (Sec. VI-D, Figs. 23-26)."""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ...plotting import figure
from ...studies.base import StudyResult, register
from ..maps import HopperApproxMap, HopperExactMap
from ..params import HopperApex, HopperParams
from ..trajectory import approx_stance, trajectory

SEED = 20130506
#: targets are kept in this box (the paper does not give one; docs/decisions.md)
Y_BOX = (1.15, 1.5)
DX_BOX = (0.8, 2.2)
START = (1.3, 1.5)


def targets(rng: np.random.Generator, n_jumps: int, every: int = 10) -> np.ndarray:
    """The target in force for each jump: every ``every`` jumps the previous one moves by U(±0.1 m), U(±0.3 m/s).

    Parameters
    ----------
    rng : numpy.random.Generator
        Random source.
    n_jumps : int
        Number of jumps.
    every : int, optional
        Jumps per target.
    """
    out = np.empty((n_jumps, 2))
    cur = np.array(START)
    for i in range(n_jumps):
        if i > 0 and i % every == 0:
            cur = cur + np.array([rng.uniform(-0.1, 0.1), rng.uniform(-0.3, 0.3)])
            cur = np.clip(cur, [Y_BOX[0], DX_BOX[0]], [Y_BOX[1], DX_BOX[1]])
        out[i] = cur
    return out


#: the planner of the approximate-map controllers: batched Levenberg-Marquardt (~0.3 ms per jump; Nelder-Mead
#: took ~21 ms for the same or worse tracking, docs/decisions.md), passed explicitly (the library default may change)
SOLVER = "lm"


def _controllers(p: HopperParams, quick: bool, solver: str = SOLVER):
    from ...control import AdaptiveApexController, ApexController
    out = {
        "approx, exact impact": lambda: ApexController(HopperApproxMap(p, impact="exact"), solver=solver),
        "approx, paper impact": lambda: ApexController(HopperApproxMap(p, impact="paper"), solver=solver),
        "approx, paper impact + V-B": lambda: AdaptiveApexController(HopperApproxMap(p, impact="paper"), solver=solver),
        "approx, exact impact + V-B": lambda: AdaptiveApexController(HopperApproxMap(p, impact="exact"), solver=solver),
    }
    if not quick:
        # the floor: planning on the simulator itself (Nelder-Mead from a 5^3 scan: one simulated jump per evaluation)
        out["reference (plans on the simulator)"] = lambda: ApexController(HopperExactMap(p), n_scan=5,
                                                                           solver="nelder-mead")
    return out


def run_tracking(plant: HopperExactMap, make_ctl, tg: np.ndarray, every: int = 10) -> dict:
    """Run one controller over the target sequence ``tg``; stops at the first failed jump.

    Parameters
    ----------
    plant : HopperExactMap
        The simulator.
    make_ctl : callable
        Builds the controller.
    tg : ndarray
        (n, 2) target in force per jump.
    every : int, optional
        Jumps per target.
    """
    apex = np.array(HopperApex.from_com(0.0, START[0], START[1], plant.params.ell0))
    # warm-up outside the timing (a throwaway controller): the first calls load or compile the numba kernels
    # (serial and parallel), which would otherwise be charged to the first jump (seconds)
    plant.step(apex, make_ctl().control_for(apex, tuple(tg[0])))
    ctl = make_ctl()
    apexes, controls, tgt, status = [apex], [], [], []
    t_plan, t_sim = [], []
    failed = None
    for k in range(0, len(tg), every):
        target = tuple(tg[k])
        for _ in range(min(every, len(tg) - k)):
            t0 = time.perf_counter()
            u = ctl.control_for(apexes[-1], target)
            t1 = time.perf_counter()
            s = plant.step(apexes[-1], u)
            t2 = time.perf_counter()
            t_plan.append(t1 - t0)
            t_sim.append(t2 - t1)
            status.append(s.status.name)
            if not s.ok:
                failed = s.status.name
                break
            nxt = np.array(s.apex)
            ctl.observe(apexes[-1], u, nxt)
            apexes.append(nxt)
            controls.append(u)
            tgt.append(target)
        if failed:
            break
    n = len(controls)
    return dict(apex=np.array(apexes), controls=np.array(controls).reshape(-1, 3), target=np.array(tgt).reshape(-1, 2),
                failed=failed, n=n, t_plan=float(np.median(t_plan)), t_sim=float(np.median(t_sim)),
                t_plan_mean=float(np.mean(t_plan)), t_sim_mean=float(np.mean(t_sim)))


def _demands(plant: HopperExactMap, apex: np.ndarray, controls: np.ndarray) -> tuple[float, float, float]:
    """Max ``|φ|`` [rad], max ``|τ_hip|`` [N m], max ``|R_x|/R_y`` over the jumps (from their trajectories)."""
    phi = tau = fr = 0.0
    for a, u in zip(apex[:-1], controls):
        tr = trajectory(plant, a, u, n=300)
        st = tr.mode == 1
        phi = max(phi, float(np.max(np.abs(tr.phi))))
        tau = max(tau, float(np.max(np.abs(tr.tau))))
        if st.any():
            fr = max(fr, float(np.max(np.abs(tr.R_x[st]) / np.maximum(tr.R_y[st], 1e-9))))
    return phi, tau, fr


def _plot(res: StudyResult):
    fig, axs = figure(3, 3, width=14, height=10)
    t = res.tables["fig23"]
    j = np.asarray(t["jump"])
    for c, (key, lab) in enumerate((("y", "apex y [m]"), ("dx", "apex ẋ [m/s]"))):
        ax = axs[0, c]
        ax.plot(j, t[f"target_{key}"], "k-", lw=1, label="target")
        ax.plot(j, t[key], "r.", ms=4, label="reached (approx, exact impact)")
        ax.set_xlabel("jump")
        ax.set_ylabel(lab)
    axs[0, 0].legend(fontsize=7)
    axs[0, 0].set_title("Fig. 23", fontsize=9)
    s = res.tables["stance"]
    ax = axs[0, 2]
    ax.plot(s["t"], s["theta_sim"], "b-", label="θ simulated")
    ax.plot(s["t"], s["theta_approx"], "b--", label="θ approx")
    ax2 = ax.twinx()
    ax2.plot(s["t"], s["dtheta_sim"], "g-")
    ax2.plot(s["t"], s["dtheta_approx"], "g--")
    ax.set_title("Fig. 24(a): θ (blue), θ̇ (green); dashed approx", fontsize=9)
    ax.set_xlabel("t from touchdown [s]")
    ax = axs[1, 0]
    ax.plot(s["t"], s["tau"], "k-")
    ax.set_title("Fig. 24(b): hip torque [N m]", fontsize=9)
    ax = axs[1, 1]
    ax.plot(s["t"], s["ell_act"], "k-", label="ℓ_act")
    ax.plot(s["t"], s["ell_ref"], "r--", label="ℓ_nl + ℓ_c")
    ax.plot(s["t"], s["ell_c"], "b:", label="ℓ_c")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 25: SEA [m]", fontsize=9)
    ax = axs[1, 2]
    ax.plot(s["t"], s["u"], "k-")
    ax.set_title("Fig. 25: current u [A]", fontsize=9)
    ax = axs[2, 0]
    ax.plot(s["xb_sim"], s["yb_sim"], "k-", label="simulated")
    ax.plot(s["xb_approx"], s["yb_approx"], "r--", label="approx")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 26(a): body path in stance [m]", fontsize=9)
    ax = axs[2, 1]
    ax.plot(s["t"], s["dx_sim"], "k-", label="simulated")
    ax.plot(s["t"], s["dx_approx"], "r--", label="approx")
    ax.set_title("Fig. 26(b): body forward speed in stance [m/s]", fontsize=9)
    axs[2, 2].axis("off")
    return fig


@register("hopper-tracking", "Planar hopper: apex tracking with the active-SLIP strategy",
          "seeds/001 Sec. VI-D, Appendix, Figs. 23-26", _plot)
def hopper_tracking(quick: bool = False) -> StudyResult:
    p = HopperParams()
    plant = HopperExactMap(p)
    n_jumps = 20 if quick else 100
    seeds = [SEED] if quick else [SEED, SEED + 1, SEED + 2]
    res = StudyResult("hopper-tracking", params=dataclasses.asdict(p) | {"gamma": p.gamma}, seed=SEED,
                      config=dict(jumps=n_jumps, seeds=seeds, every=10, start=START, y_box=Y_BOX, dx_box=DX_BOX,
                                  plant="HopperExactMap(hip='track', sea='printed', actuator='pid')"))
    rows: dict[str, list] = {k: [] for k in ("controller", "seed", "jumps", "failed", "mean_dy", "max_dy", "mean_ddx",
                                             "max_ddx", "mean_dy_settled", "mean_ddx_settled", "mean_J", "t_plan_ms", "t_sim_ms", "max_phi", "max_tau",
                                             "max_friction")}
    fig23 = None
    for name, make in _controllers(p, quick).items():
        for sd in seeds:
            tg = targets(np.random.default_rng(sd), n_jumps)
            r = run_tracking(plant, make, tg)
            d = np.abs(r["apex"][1:, 1:3] - r["target"])
            # settled: without the first jump after each target change (one jump may not reach a moved target)
            settled = d[np.arange(len(d)) % 10 != 0] if len(d) > 1 else d
            J = 100 * np.hypot(d[:, 0] / p.ell0, d[:, 1] / p.ell0)
            phi, tau, fr = _demands(plant, r["apex"], r["controls"]) if (not quick or name.startswith("approx, e")) \
                else (math.nan, math.nan, math.nan)
            for k, v in (("controller", name), ("seed", sd), ("jumps", r["n"]), ("failed", r["failed"] or ""),
                         ("mean_dy", d[:, 0].mean()), ("max_dy", d[:, 0].max()), ("mean_ddx", d[:, 1].mean()),
                         ("max_ddx", d[:, 1].max()), ("mean_dy_settled", settled[:, 0].mean()),
                         ("mean_ddx_settled", settled[:, 1].mean()), ("mean_J", J.mean()), ("t_plan_ms", 1e3 * r["t_plan"]),
                         ("t_sim_ms", 1e3 * r["t_sim"]), ("max_phi", phi), ("max_tau", tau), ("max_friction", fr)):
                rows[k].append(v)
            if fig23 is None and name.startswith("approx, exact"):
                fig23 = dict(jump=np.arange(1, r["n"] + 1), y=r["apex"][1:, 1], dx=r["apex"][1:, 2],
                             target_y=r["target"][:, 0], target_dx=r["target"][:, 1])
                r_fig = r
    res.tables["summary"] = {k: np.array(v) for k, v in rows.items()}
    res.tables["fig23"] = fig23
    # Figs. 24-26: one jump of the exact-impact run, simulated vs approximate
    a, u = r_fig["apex"][2], r_fig["controls"][2]
    tr = trajectory(plant, a, u, n=1500)
    st = tr.mode == 1
    t_td = tr.step.t_touchdown
    ts = tr.t[st] - t_td
    ap = approx_stance(HopperApproxMap(p, impact="exact"), a, u, ts)
    foot = tr.step.foot_x
    th_a = ap["theta"] + 0.0
    res.tables["stance"] = dict(
        t=ts, theta_sim=tr.theta[st], dtheta_sim=tr.dtheta[st], theta_approx=th_a, dtheta_approx=ap["dtheta"],
        tau=tr.tau[st], ell_act=tr.ell_act[st], ell_ref=tr.ell_nl[st] + tr.ell_c[st], ell_c=tr.ell_c[st], u=tr.u[st],
        xb_sim=tr.xb[st], yb_sim=tr.yb[st], xb_approx=foot + ap["ell"] * np.cos(th_a),
        yb_approx=ap["ell"] * np.sin(th_a),
        dx_sim=np.gradient(tr.xb[st], ts),
        dx_approx=ap["dell"] * np.cos(th_a) - ap["ell"] * ap["dtheta"] * np.sin(th_a))
    sm = res.tables["summary"]
    for name in _controllers(p, quick):
        sel = sm["controller"] == name
        failed = [f for f in sm["failed"][sel] if f]
        done = int(sm["jumps"][sel].sum())
        res.check(f"{name}: jumps done / failures over {len(seeds)} seed(s)", "100/100 jumps (Fig. 23)",
                  f"{done}/{n_jumps * len(seeds)}; failures: {failed or 'none'}",
                  holds=done == n_jumps * len(seeds) and not failed, criterion="every jump done, no failure",
                  why_not=f"failed jump(s): {failed}",
                  note="" if n_jumps == 100 else f"{n_jumps} jumps per seed here (quick)")
        dy, ddx = 1e3 * sm["mean_dy"][sel].mean(), 1e3 * sm["mean_ddx"][sel].mean()
        dy_w, ddx_w = 1e3 * sm["mean_dy"][sel].max(), 1e3 * sm["mean_ddx"][sel].max()   # worst seed
        met = ("met" if dy_w <= 1.0 and ddx_w <= 10.0 else "missed") + f" on every seed (worst seed {dy_w:.2f} mm, {ddx_w:.1f} mm/s)"
        res.figure_only(f"{name}: mean |Δy| [mm], mean |Δẋ| [mm/s] (max)",
                        f"{dy:.2f} ({1e3 * sm['max_dy'][sel].max():.1f}), {ddx:.1f} ({1e3 * sm['max_ddx'][sel].max():.0f})",
                        f"issue 9 target (≤ 1 mm, ≤ 10 mm/s, for the exact impact) {met}", paper="Fig. 23")
        res.ours_only(f"{name}: settled mean |Δy| [mm], |Δẋ| [mm/s] (first jump after each target change left out)",
                      f"{1e3 * sm['mean_dy_settled'][sel].mean():.2f}, {1e3 * sm['mean_ddx_settled'][sel].mean():.1f}",
                      paper="—")
        if np.isfinite(sm["max_phi"][sel]).all():
            res.ours_only(f"{name}: max |φ| [deg], max |τ_hip| [N m], max friction demand |R_x|/R_y",
                          f"{math.degrees(sm['max_phi'][sel].max()):.1f}, {sm['max_tau'][sel].max():.1f}, "
                          f"{sm['max_friction'][sel].max():.2f}", paper="not given")
        tp, ts_ = np.median(sm["t_plan_ms"][sel]), np.median(sm["t_sim_ms"][sel])
        res.ours_only(f"{name}: planning / simulation time per jump [ms] (median; kernels warmed up)",
                      f"{tp:.2f} / {ts_:.2f}",
                      "issue 9 target (controller ≤ 2 ms, simulator ≤ 5 ms) "
                      + ("met" if tp <= 2.0 and ts_ <= 5.0 else "missed"))
    res.decisions += [
        "Targets: start (1.3 m, 1.5 m/s); every 10 jumps the previous target moves by U(±0.1 m), U(±0.3 m/s), "
        f"clipped to y ∈ {Y_BOX} m, ẋ ∈ {DX_BOX} m/s (the paper gives no box); errors against the target in force.",
        "Plant: HopperExactMap defaults (hip 'track' + constant attitude torque, eq. 20 as printed, PID current loop, "
        "current and torque limits enforced and counted); planners: ApexController on HopperApproxMap (improved "
        f"angle method, solver={SOLVER!r}) with the paper's or the exact impact, with and without the V-B update "
        "(σ = 0.8), and a reference that plans on the simulator itself (5^3 scan + Nelder-Mead).",
        "Times: per-jump medians (planning = control_for, simulation = one HopperExactMap.step), after a warm-up "
        "jump outside the timing (the first call loads or compiles the numba kernels); the machine is shared, "
        "so the medians are the figures to compare.",
        "A run stops at its first failed jump (counted as a failure, not dropped).",
    ]
    return res
