"""SLIP-SCM paper studies (seeds/000): Fig. 2, Sec. III-C / Fig. 3, Sec. IV-A / Fig. 5, Sec. IV-B / Figs. 6-7."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy import optimize

from ..analysis import map_jacobian, scalar_fixed_points
from ..control import AdaptiveDeadbeatController, DeadbeatController, run_strides
from ..plotting import figure
from ..studies.base import StudyResult, register
from .maps import ScmApproxMap, ScmExactMap
from .params import ScmParams
from .trajectory import trajectory

DEG = math.pi / 180.0
SLOW_OMEGA = 4.84   # PAPER-NOTES: puts the Fig. 3 knee at 32° (θ1 = 45°)


def _params_dict(p: ScmParams) -> dict:
    return dataclasses.asdict(p)


# --------------------------------------------------------------------- Fig. 2
def _plot_stride(res: StudyResult):
    fig, ax = figure(3, 1, height=7.0, sharex=True)
    for name, style in (("exact", "-"), ("approx", "--")):
        t = res.tables[name]
        lab = "exact $f$" if name == "exact" else r"approximate $\hat{f}$"
        ax[0].plot(t["t"], t["y"], style, label=lab)
        ax[1].plot(t["t"], t["ydot"], style, label=lab)
        ax[2].plot(t["t"], np.degrees(t["theta"]), style, label=lab)
    ax[0].set_ylabel("y [m]")
    ax[1].set_ylabel("ẏ [m/s]")
    ax[2].set_ylabel("crank θ [deg]")
    ax[2].set_xlabel("time from apex [s]")
    ax[0].legend()
    ax[0].set_title("SLIP-SCM: one stride (paper Fig. 2)")
    return fig


@register("scm-stride", "One stride, exact vs approximate", "seeds/000 Fig. 2", _plot_stride)
def scm_stride(quick: bool = False) -> StudyResult:
    p = ScmParams()
    y0, th2 = 0.6, 24.0 * DEG
    res = StudyResult("scm-stride", params=_params_dict(p), config=dict(y_apex=y0, theta2_deg=24.0))
    for name, mp in (("exact", ScmExactMap(p)), ("approx", ScmApproxMap(p))):
        tr = trajectory(mp, y0, th2, n=100 if quick else 400)
        res.tables[name] = dict(t=tr.t, y=tr.y, ydot=tr.ydot, theta=tr.theta, phase=tr.phase)
        res.extras[name] = dict(apex=tr.step.apex, v_liftoff=tr.step.v_liftoff, t_bottom=tr.step.t_bottom,
                                t_liftoff=tr.step.t_liftoff)
    ex, ap = res.extras["exact"], res.extras["approx"]
    res.compare("next apex [m]", "(figure only)", f"exact {ex['apex']:.4f}, f̂ {ap['apex']:.4f}",
                f"E_ap = {100 * abs(ex['apex'] - ap['apex']) / ex['apex']:.2f} %")
    res.compare("lift-off velocity [m/s]", "(figure only)", f"exact {ex['v_liftoff']:.4f}, f̂ {ap['v_liftoff']:.4f}")
    res.decisions += ["Initial apex 0.6 m and θ2 = 24° (the paper does not give Fig. 2's inputs).",
                      "θ1 = 45°, |ω| = 74.32 rad/s (PAPER-NOTES calibration); f̂ with converged lift-off time."]
    return res


# --------------------------------------------------------------------- Fig. 3
def _accuracy_grid(p: ScmParams, n: int):
    ya = np.linspace(0.4, 0.8, n)
    th = np.linspace(15.0, 45.0, n) * DEG
    Y, T = np.meshgrid(ya, th, indexing="ij")
    return Y.ravel(), T.ravel(), th


def accuracy(p: ScmParams, newton_steps: int | None, n: int = 100) -> dict:
    """E_ap and E_lv (eq. 14) over the n x n grid of Table II for one setting."""
    Y, T, th = _accuracy_grid(p, n)
    ex = ScmExactMap(p).step_batch(Y, T)
    ap = ScmApproxMap(p, newton_steps=newton_steps).step_batch(Y, T)
    both = ex.ok & ap.ok
    e_ap = (100.0 * np.abs(ex.apex - ap.apex) / ex.apex).filled(0.0)
    e_lv = (100.0 * np.abs(ex.v_liftoff - ap.v_liftoff) / ex.v_liftoff).filled(0.0)
    reached = ex.crank_reached.filled(False)
    e_ap2 = np.where(both, e_ap, np.nan).reshape(n, n)
    e_lv2 = np.where(both, e_lv, np.nan).reshape(n, n)
    return dict(theta2=th, E_ap=e_ap[both], E_lv=e_lv[both],
                ap_mean_by_theta=np.nanmean(e_ap2, axis=0), ap_std_by_theta=np.nanstd(e_ap2, axis=0),
                lv_mean_by_theta=np.nanmean(e_lv2, axis=0), lv_std_by_theta=np.nanstd(e_lv2, axis=0),
                reached_fraction=reached.reshape(n, n).mean(axis=0),
                failures=dict(exact=ex.status_counts(), approx=ap.status_counts(), n_compared=int(both.sum())))


_SETTINGS = (("default motor, converged lift-off", 74.32, None), ("default motor, one Newton step", 74.32, 1),
             ("slow motor, converged lift-off", SLOW_OMEGA, None), ("slow motor, one Newton step", SLOW_OMEGA, 1))


def _plot_accuracy(res: StudyResult):
    fig, ax = figure(2, 2, width=10, height=6.5, sharex=True)
    for j, (label, om, ns) in enumerate(_SETTINGS):
        t = res.tables[f"setting{j}"]
        a = ax[0 if om != SLOW_OMEGA else 1]
        th = np.degrees(t["theta2"])
        style = "o-" if ns is None else "s--"
        a[0].errorbar(th, t["ap_mean"], yerr=t["ap_std"], fmt=style, ms=2, capsize=1, lw=0.8, label=label)
        a[1].errorbar(th, t["lv_mean"], yerr=t["lv_std"], fmt=style, ms=2, capsize=1, lw=0.8, label=label)
        unreached = t["reached_fraction"] < 0.5
        if ns is None and np.any(unreached):
            for b in a:
                b.fill_between(th, 0, 1, where=unreached, transform=b.get_xaxis_transform(), color="0.85",
                               zorder=0, label="motor cannot reach θ2")
    for i, mot in enumerate(("|ω| = 74.32 rad/s", f"|ω| = {SLOW_OMEGA} rad/s")):
        ax[i][0].set_ylabel(f"E_ap [%]  ({mot})")
        ax[i][1].set_ylabel(f"E_lv [%]  ({mot})")
        ax[i][0].legend(fontsize=7)
    for b in ax[1]:
        b.set_xlabel("θ2 [deg]")
    fig.suptitle("SLIP-SCM prediction error vs θ2 (paper Fig. 3): mean ± std over y_a ∈ [0.4, 0.8] m")
    return fig


@register("scm-accuracy", "Accuracy of f̂ over the 100 x 100 grid", "seeds/000 Sec. III-C, eq. (15), Fig. 3",
          _plot_accuracy)
def scm_accuracy(quick: bool = False) -> StudyResult:
    n = 100   # the full grid runs in well under a second: quick mode keeps it
    res = StudyResult("scm-accuracy", params=_params_dict(ScmParams()),
                      config=dict(grid=f"{n} x {n}", y_apex=[0.4, 0.8], theta2_deg=[15, 45],
                                  settings=[dict(label=l, omega=o, newton_steps=s) for l, o, s in _SETTINGS]))
    for j, (label, om, ns) in enumerate(_SETTINGS):
        p = ScmParams(omega=om)
        a = accuracy(p, ns, n)
        res.tables[f"setting{j}"] = dict(theta2=a["theta2"], ap_mean=a["ap_mean_by_theta"], ap_std=a["ap_std_by_theta"],
                                         lv_mean=a["lv_mean_by_theta"], lv_std=a["lv_std_by_theta"],
                                         reached_fraction=a["reached_fraction"])
        knee = a["theta2"][a["reached_fraction"] >= 0.5]
        knee_txt = f"{np.degrees(knee.min()):.1f}°" if knee.size else "none"
        res.extras[label] = dict(E_ap_mean=float(a["E_ap"].mean()), E_ap_std=float(a["E_ap"].std()),
                                 E_lv_mean=float(a["E_lv"].mean()), E_lv_std=float(a["E_lv"].std()),
                                 knee_deg=knee_txt, failures=a["failures"])
        e = res.extras[label]
        res.compare(f"E_ap, E_lv [%] — {label}", "1.31 ± 1.05, 1.93 ± 1.44",
                    f"{e['E_ap_mean']:.2f} ± {e['E_ap_std']:.2f}, {e['E_lv_mean']:.2f} ± {e['E_lv_std']:.2f}",
                    f"crank reaches θ2 for θ2 ≥ {knee_txt} (paper knee: 32°)")
    res.decisions += [
        "θ1 and |ω| are not in the paper: θ1 = 45° and |ω| = 74.32 rad/s reproduce eq. (15); at that speed the "
        "crank always reaches θ2, so there is no 32° knee. |ω| = 4.84 rad/s puts the knee at 32° but gives errors "
        "of several percent: no single pair reproduces both, so both are shown.",
        "E_lv is the error of the lift-off velocity (eq. 14 prints y_lo). Mean ± population std (ddof = 0).",
        "Grid: y_a and θ2 linspaced with both ends included (100 x 100); the shaded band is where the crank "
        "fails to reach θ2 for most apex heights.",
        "quick mode runs the full grid (80,000 strides take well under a second)."]
    return res


# --------------------------------------------------------------------- Fig. 5
def deadbeat_reference(n: int) -> np.ndarray:
    """Sinusoidal apex reference: 0.6 + 0.1 sin(2π n / 25) m (Fig. 5's is not given)."""
    return 0.6 + 0.1 * np.sin(2.0 * np.pi * np.arange(1, n + 1) / 25.0)


def _plot_deadbeat(res: StudyResult):
    fig, ax = figure(2, 1, height=6.0, sharex=True)
    t = res.tables["tracking"]
    n = np.arange(1, len(t["target"]) + 1)
    ax[0].plot(n, t["target"], "k-", lw=2, label="reference y*")
    for key, lab in (("plan_approx", r"dead-beat on $\hat{f}$ (approximate)"), ("plan_exact", "dead-beat on $f$ (exact)"),
                     ("adaptive", r"adaptive bias-corrected, on $\hat{f}$")):
        ax[0].plot(n, t[key], ".", ms=4, label=lab)
        ax[1].semilogy(n, np.maximum(100 * np.abs(t[key] - t["target"]) / t["target"], 1e-14), ".-", ms=3, lw=0.6, label=lab)
    ax[1].axhline(9.5e-3, color="r", ls=":", label="paper: 9.5e-3 %")
    ax[0].set_ylabel("apex [m]")
    ax[1].set_ylabel("tracking error [%]")
    ax[1].set_xlabel("hop")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    ax[0].set_title("SLIP-SCM dead-beat apex tracking, exact plant (paper Fig. 5)")
    return fig


@register("scm-deadbeat", "Dead-beat apex tracking of a sinusoid", "seeds/000 Sec. IV-A, Fig. 5", _plot_deadbeat)
def scm_deadbeat(quick: bool = False) -> StudyResult:
    p = ScmParams()
    n = 30 if quick else 100
    ref = deadbeat_reference(n)
    plant = ScmExactMap(p)
    res = StudyResult("scm-deadbeat", params=_params_dict(p),
                      config=dict(hops=n, start=0.6, reference="0.6 + 0.1 sin(2 pi n / 25) m",
                                  bounds_deg=[15, 45], adaptive_lambda=0.7, warmup=10))
    cols = dict(target=ref)
    for key, ctl in (("plan_approx", DeadbeatController(ScmApproxMap(p))),
                     ("plan_exact", DeadbeatController(plant)),
                     ("adaptive", AdaptiveDeadbeatController(ScmApproxMap(p)))):
        log = run_strides(plant, ctl, 0.6, ref)
        e = log.tracking_error_percent
        cols[key] = log.states[1:]
        res.extras[key] = dict(mean=float(e.mean()), max=float(e.max()), mean_after_warmup=float(e[10:].mean()),
                               strides=len(e))
    res.tables["tracking"] = cols
    lab = {"plan_approx": "plan on f̂", "plan_exact": "plan on exact f", "adaptive": "adaptive, plan on f̂"}
    for key, x in res.extras.items():
        res.compare(f"mean tracking error [%] — {lab[key]}", "9.5e-3",
                    f"{x['mean']:.3g} (max {x['max']:.3g}; after hop 10: {x['mean_after_warmup']:.3g})")
    res.decisions += [
        "Reference 0.6 + 0.1 sin(2πn/25) m from a 0.6 m start (Fig. 5's reference is not given); θ2 ∈ [15°, 45°].",
        "Eq. (16) uses the current apex: θ2* = argmin |f̂(y_n, θ2) - y*|, solved by a batched scan and brentq.",
        "A pure f̂ dead-beat inherits f̂'s one-step bias (1-3 %); the paper's 9.5e-3 % is not reached that way. "
        "The adaptive controller learns a local quadratic model of f̂'s error by RLS (λ = 0.7) and still plans on f̂."]
    return res


# ------------------------------------------------------------------ Figs. 6-7
def _fixed_point_row(mp, th):
    """Fixed point above touchdown height (largest one), df/dy and df/dθ2, or None."""
    y_td = mp.params.y_touchdown
    grid = y_td + np.geomspace(1e-6, 2.0 - y_td, 300)    # dense near touchdown, where low fixed points sit
    fps = [f for f in scalar_fixed_points(mp, th, 0.0, 0.0, grid=grid) if f.converged]
    if not fps:
        return None
    fp = max(fps, key=lambda f: f.state)
    jy, ju = map_jacobian(mp, fp)
    return fp.state, float(jy[0, 0]), float(ju[0, 0])


def _threshold(mp, level: float, lo_deg: float, hi_deg: float) -> float | None:
    """θ2 [deg] at which the fixed point falls to ``level`` (bisection on θ2)."""
    def g(d):
        r = _fixed_point_row(mp, d * DEG)
        return (r[0] if r else mp.params.y_touchdown) - level
    if g(lo_deg) * g(hi_deg) > 0:
        return None
    return optimize.brentq(g, lo_deg, hi_deg, xtol=1e-6)


def _plot_stability(res: StudyResult):
    fig, ax = figure(3, 1, height=8.0, sharex=True)
    for name, style in (("exact", "o-"), ("approx", "s--")):
        t = res.tables[name]
        lab = "exact $f$" if name == "exact" else r"approximate $\hat{f}$"
        th = np.degrees(t["theta2"])
        ax[0].plot(th, t["fixed_point"], style, ms=3, label=lab)
        ax[1].plot(th, t["dfdtheta"], style, ms=3, label=lab)
        ax[2].plot(th, t["dfdy"], style, ms=3, label=lab)
    ax[0].axhspan(0.4, 0.8, color="0.92", zorder=0, label="range of interest")
    ax[0].set_ylabel("fixed point y* [m]")
    ax[1].set_ylabel("df/dθ2 [m/rad]  (eq. 17)")
    ax[2].set_ylabel("eigenvalue df/dy")
    ax[2].axhline(1.0, color="r", ls=":")
    ax[2].set_xlabel("θ2 [deg]")
    ax[0].legend(fontsize=7)
    ax[0].set_title("SLIP-SCM fixed points and stability (paper Figs. 6-7)")
    return fig


@register("scm-stability", "Fixed points, eigenvalue and input gain vs θ2", "seeds/000 Sec. IV-B, Figs. 6-7",
          _plot_stability)
def scm_stability(quick: bool = False) -> StudyResult:
    p = ScmParams()
    ths = np.linspace(15.0, 45.0, 11 if quick else 61) * DEG
    res = StudyResult("scm-stability", params=_params_dict(p),
                      config=dict(theta2_deg=[15, 45], n=len(ths), jacobian="central differences, step eps^(1/3)·|x|"))
    for name, mp in (("exact", ScmExactMap(p)), ("approx", ScmApproxMap(p))):
        rows = [_fixed_point_row(mp, th) for th in ths]
        keep = np.array([r is not None for r in rows])
        arr = np.array([r for r in rows if r is not None]).reshape(-1, 3)
        res.tables[name] = dict(theta2=ths[keep], fixed_point=arr[:, 0], dfdy=arr[:, 1], dfdtheta=arr[:, 2])
        at24 = _fixed_point_row(mp, 24.0 * DEG)
        t04 = _threshold(mp, 0.4, 15.0, 45.0)
        tdead = _threshold(mp, p.y_touchdown + 1e-4, 30.0, 45.0)
        inside = arr[(arr[:, 0] >= 0.4) & (arr[:, 0] <= 0.8)]
        res.extras[name] = dict(at24=at24, theta_no_fp_in_range_deg=t04, theta_no_hopping_deg=tdead,
                                dfdy_range_in_interest=[float(inside[:, 1].min()), float(inside[:, 1].max())],
                                dfdy_range_all=[float(arr[:, 1].min()), float(arr[:, 1].max())])
    ex, ap = res.extras["exact"], res.extras["approx"]
    res.compare("θ2 = 24°: fixed point [m], df/dy (exact)", "stable (|λ| < 1)",
                f"{ex['at24'][0]:.4f}, {ex['at24'][1]:.4f}", "PAPER-NOTES: 0.625, 0.743")
    res.compare("θ2 = 24°: fixed point [m], df/dy (f̂)", "stable (|λ| < 1)",
                f"{ap['at24'][0]:.4f}, {ap['at24'][1]:.4f}", "PAPER-NOTES: 0.578, 0.721")
    res.compare("df/dy over fixed points in [0.4, 0.8] m (exact)", "inside the unit disk",
                f"{ex['dfdy_range_in_interest'][0]:.3f} … {ex['dfdy_range_in_interest'][1]:.3f}",
                f"all fixed points for θ2 in [15°, 45°]: {ex['dfdy_range_all'][0]:.3f} … {ex['dfdy_range_all'][1]:.3f} "
                "(PAPER-NOTES: about 0.66-0.83)")
    for name, x in (("exact", ex), ("f̂", ap)):
        a = x["theta_no_fp_in_range_deg"]
        b = x["theta_no_hopping_deg"]
        res.compare(f"θ2 above which no fixed point in [0.4, 0.8] m ({name})", "“after a certain degree”",
                    f"{a:.2f}°" if a else "n/a", "PAPER-NOTES (exact): ≈ 35.5°")
        res.compare(f"θ2 above which hopping dies out ({name})", "—", f"{b:.2f}°" if b else "n/a",
                    "PAPER-NOTES (exact): ≈ 40.5°")
    res.decisions += [
        "Eq. (17) is the input gain df/dθ2 [m/rad], not an eigenvalue; the eigenvalue of the 1-D map is df/dy "
        "at the fixed point (Fig. 7). Both by central differences.",
        "Fixed points are searched above the touchdown height up to 2 m; where several exist the highest is used.",
        "Near touchdown height the exact stride ends in NO_LIFTOFF (too little compression for the spring to "
        "re-extend): the hopping dies out where the last fixed point disappears."]
    return res
