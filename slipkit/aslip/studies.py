"""Active-SLIP paper studies (seeds/001): Sections II-IV and the timing of Section V."""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..plotting import figure
from ..studies.base import StudyResult, register
from .maps import AslipApproxMap, AslipExactMap, SensorNoise, YuLiCaiMap
from .params import AslipParams
from .symmetry import symmetric_touchdown_angle
from .trajectory import trajectory

DEG = math.pi / 180.0
SEED = 20130506


def _pd(p: AslipParams) -> dict:
    d = dataclasses.asdict(p)
    d["gamma"] = p.gamma
    return d


def _fig6_params() -> AslipParams:
    """Fig. 6/8 caption: M = 10 kg, k = 1962 N/m, ℓ0 = 1 m (γ = 20), v_c = 0.5 m/s."""
    return AslipParams(M=10.0, k=1962.0)


def _sample(n: int, rng: np.random.Generator, y=(1.0, 1.8), dx=(0.5, 3.0), th=(90.0, 135.0), lc=0.05):
    S = np.column_stack([np.zeros(n), rng.uniform(*y, n), rng.uniform(*dx, n)])
    U = np.column_stack([np.radians(rng.uniform(*th, n)), rng.uniform(-lc, lc, n), rng.uniform(-lc, lc, n)])
    return S, U


def percentage_errors(exact, approx, ell0: float = 1.0, tau: float = 1.0) -> dict:
    """Mean/std of PE_x, PE_y, PE_ẋ (eq. 13) over the jumps where both maps succeed, and failure counts.

    Parameters
    ----------
    exact, approx : AslipStepBatch
        Results of the same inputs.
    ell0, tau : float
        Length and time scales of eq. (13).
    """
    both = exact.ok & approx.ok
    d = np.abs(exact.apex.data[both] - approx.apex.data[both])
    pe = 100.0 * d / ell0
    pe[:, 2] *= tau
    disagree = exact.ok != approx.ok
    return dict(mean=pe.mean(axis=0) if both.any() else np.full(3, np.nan),
                std=pe.std(axis=0) if both.any() else np.full(3, np.nan),
                n_compared=int(both.sum()), n_status_disagree=int(disagree.sum()),
                exact_status=exact.status_counts(), approx_status=approx.status_counts())


# ------------------------------------------------------------ leg length (5)/(6)
def _plot_leglength(res: StudyResult):
    fig, ax = figure(1, 2, width=11, height=4)
    t = res.tables["by_gamma"]
    ax[0].semilogy(t["gamma"], np.maximum(t["max_error"], 1e-17), "o-")
    ax[0].set_xlabel("γ")
    ax[0].set_ylabel("max |ℓ_closed form - ℓ_integrated| [m]")
    ax[0].set_title("closed form (5)/(6) vs integration of (3) under PFL")
    e = res.tables["example"]
    ax[1].plot(e["t"], e["l_act"], label="ℓ_act = ℓ_nl + ℓ_c")
    ax[1].plot(e["t"], e["l_c"], label="ℓ_c")
    ax[1].plot(e["t"], e["l_act"] - e["l_c"], label="ℓ_nl")
    ax[1].set_xlabel("time from touchdown [s]")
    ax[1].set_ylabel("[m]")
    ax[1].legend()
    ax[1].set_title("actuator during stance (Figs. 4-5)")
    return fig


@register("aslip-leglength", "Closed-form leg length under PFL vs integration", "seeds/001 Sec. III-A, eqs. (5)-(6), Figs. 4-5",
          _plot_leglength)
def aslip_leglength(quick: bool = False) -> StudyResult:
    gammas = [10, 20, 50, 100, 200] if not quick else [20, 200]
    n = 40 if quick else 300
    rng = np.random.default_rng(SEED)
    res = StudyResult("aslip-leglength", seed=SEED, params=_pd(AslipParams()),
                      config=dict(gammas=gammas, n_per_gamma=n, samples_per_stance=60, rtol=1e-12))
    errs = []
    for gm in gammas:
        p = AslipParams.from_gamma(gm)
        fast = AslipExactMap(p, rtol=1e-12)
        full = AslipExactMap(p, rtol=1e-12, fast=False)
        S, U = _sample(4 * n, rng)
        ok = fast.step_batch(S, U).ok
        worst = 0.0
        for i in np.flatnonzero(ok)[:n]:
            a = trajectory(fast, S[i], U[i], n=60)
            b = trajectory(full, S[i], U[i], n=60)
            worst = max(worst, float(np.max(np.abs(a.ell - b.ell))))
        errs.append(worst)
    res.tables["by_gamma"] = dict(gamma=np.array(gammas, float), max_error=np.array(errs))
    tr = trajectory(AslipExactMap(AslipParams()), (0.0, 1.4, 2.0), (103 * DEG, 0.03, -0.02), n=200)
    st = tr.phase == 1
    res.tables["example"] = dict(t=tr.t[st] - tr.step.t_touchdown, ell=tr.ell[st], l_act=tr.l_act[st], l_c=tr.l_c[st])
    res.compare("max leg-length error, closed form vs integration of (3)", "exact (“(5) and (6) are exact solutions”)",
                f"{max(errs):.1e} m", "PAPER-NOTES: ~1e-10; integration at rtol 1e-12")
    res.decisions += ["Signed ℓ_c ramp from its current value, local time per segment (PAPER-NOTES).",
                      "Example: apex (0, 1.4, 2), θ_TD = 103°, ℓ_c1 = 0.03 m, ℓ_c2 = -0.02 m, Table I, γ = 20."]
    return res


# --------------------------------------------------------------- Figs. 6-7
def _plot_reachable(res: StudyResult):
    fig = figure(1, 1, width=12, height=4.2)[0]
    fig.clf()
    a1 = fig.add_subplot(1, 3, 1)
    a2 = fig.add_subplot(1, 3, 2, projection="3d")
    a3 = fig.add_subplot(1, 3, 3, projection="3d")
    g = res.tables["fig6"]
    n = int(round(math.sqrt(len(g["lc1"]))))
    Y = np.asarray(g["y"]).reshape(n, n)
    X = np.asarray(g["dx"]).reshape(n, n)
    XX = np.asarray(g["x"]).reshape(n, n)
    for i in range(n):
        a1.plot(X[i], Y[i], "b-", lw=0.8)
        a1.plot(X[:, i], Y[:, i], "r:", lw=0.8)
        a2.plot(XX[i], Y[i], X[i], "b-", lw=0.6)
        a2.plot(XX[:, i], Y[:, i], X[:, i], "r:", lw=0.6)
    mid = n // 2
    a1.plot(X[mid], Y[mid], "k-", lw=1.5)
    a1.plot(X[:, mid], Y[:, mid], "k-", lw=1.5)
    a1.set_xlabel("ẋ [m/s]")
    a1.set_ylabel("y [m]")
    a1.set_title("Fig. 6(a): one-jump reachable {y, ẋ}")
    a2.set_xlabel("x")
    a2.set_ylabel("y")
    a2.set_zlabel("ẋ")
    a2.set_title("Fig. 6(b)")
    f7 = res.tables["fig7"]
    sc = a3.scatter(f7["x"], f7["y"], f7["dx"], c=np.degrees(f7["theta_td"]), s=1, cmap="viridis")
    fig.colorbar(sc, ax=a3, shrink=0.6, label="θ_TD [deg]")
    a3.set_title("Fig. 7: varying θ_TD")
    return fig


@register("aslip-reachable", "Apex states reachable in one jump", "seeds/001 Figs. 6-7", _plot_reachable)
def aslip_reachable(quick: bool = False) -> StudyResult:
    p6 = _fig6_params()
    n = 11 if quick else 21
    lc = np.linspace(-0.05, 0.05, n)
    L1, L2 = np.meshgrid(lc, lc, indexing="ij")
    m = AslipExactMap(p6)
    S = np.tile([0.0, 1.4, 2.0], (n * n, 1))
    U = np.column_stack([np.full(n * n, 103 * DEG), L1.ravel(), L2.ravel()])
    b = m.step_batch(S, U)
    res = StudyResult("aslip-reachable", params=_pd(p6),
                      config=dict(apex=[0, 1.4, 2.0], theta_td_deg=103, lc_grid=n, fig7_theta_deg=[85, 170]))
    A = b.apex.filled(np.nan)
    res.tables["fig6"] = dict(lc1=L1.ravel(), lc2=L2.ravel(), x=A[:, 0], y=A[:, 1], dx=A[:, 2], status=b.status)
    # Fig. 7: θ_TD in [85°, 170°], ℓ_c in ±0.05 ℓ0, γ = 20, apex {0, 1.4 ℓ0, 2 ℓ0/τ}
    p7 = AslipParams()
    nt = 18 if quick else 86
    nl = 7 if quick else 11
    th = np.radians(np.linspace(85, 170, nt))
    lcs = np.linspace(-0.05, 0.05, nl)
    T, A1, A2 = np.meshgrid(th, lcs, lcs, indexing="ij")
    U7 = np.column_stack([T.ravel(), A1.ravel(), A2.ravel()])
    b7 = AslipExactMap(p7).step_batch(np.tile([0.0, 1.4, 2.0], (len(U7), 1)), U7)
    ok = b7.ok
    res.tables["fig7"] = dict(theta_td=U7[ok, 0], lc1=U7[ok, 1], lc2=U7[ok, 2], x=b7.apex.data[ok, 0],
                              y=b7.apex.data[ok, 1], dx=b7.apex.data[ok, 2])
    res.extras["fig6_status"] = b.status_counts()
    res.extras["fig7_status"] = b7.status_counts()
    y, dx = A[:, 1], A[:, 2]
    res.compare("Fig. 6 reachable y range [m]", "(figure only)", f"{np.nanmin(y):.3f} … {np.nanmax(y):.3f}")
    res.compare("Fig. 6 reachable ẋ range [m/s]", "(figure only)", f"{np.nanmin(dx):.3f} … {np.nanmax(dx):.3f}")
    th_ok = np.degrees(U7[ok, 0])
    res.compare("Fig. 7 θ_TD with a successful jump [deg]", "85 … 170 shown",
                f"{th_ok.min():.0f} … {th_ok.max():.0f} ({ok.sum()} of {len(ok)} jumps succeed)",
                "the others reverse or fail: counted in result.json")
    res.decisions += ["Fig. 6 with the caption's M = 10 kg, k = 1962 N/m (γ = 20); θ_TD = 103° (> 90°: foot ahead).",
                      "Fig. 7's caption range ℓ_c ∈ [-0.05 ℓ0, 0.5 ℓ0] is read as ±0.05 ℓ0 (Table I's ℓ_c bound).",
                      "Unsaturated PFL actuator (the caption's ±0.05 m is the ℓ_c bound)."]
    return res


# ------------------------------------------------------------------- Fig. 8
def _plot_energy(res: StudyResult):
    fig, ax = figure(1, 1, width=6, height=5)
    t = res.tables["grid"]
    n = int(round(math.sqrt(len(t["lc1"]))))
    cs = ax.contourf(np.asarray(t["lc1"]).reshape(n, n), np.asarray(t["lc2"]).reshape(n, n),
                     np.asarray(t["dE"]).reshape(n, n), 20, cmap="RdBu_r")
    fig.colorbar(cs, ax=ax, label="ΔE = E_a,2 - E_a,1 [J]")
    ax.set_xlabel("ℓ_c1 [m]")
    ax.set_ylabel("ℓ_c2 [m]")
    ax.set_title("Fig. 8: energy change over one jump")
    return fig


@register("aslip-energy", "Apex energy change over (ℓ_c1, ℓ_c2)", "seeds/001 eq. (11), Fig. 8", _plot_energy)
def aslip_energy(quick: bool = False) -> StudyResult:
    p = _fig6_params()
    n = 15 if quick else 41
    lc = np.linspace(-0.05, 0.05, n)
    L1, L2 = np.meshgrid(lc, lc, indexing="ij")
    U = np.column_stack([np.full(n * n, 103 * DEG), L1.ravel(), L2.ravel()])
    b = AslipExactMap(p).step_batch(np.tile([0.0, 1.4, 2.0], (n * n, 1)), U)
    E1 = p.M * p.g * 1.4 + 0.5 * p.M * 2.0 ** 2
    A = b.apex.filled(np.nan)
    dE = p.M * p.g * A[:, 1] + 0.5 * p.M * A[:, 2] ** 2 - E1
    res = StudyResult("aslip-energy", params=_pd(p), config=dict(apex=[0, 1.4, 2.0], theta_td_deg=103, grid=n))
    res.tables["grid"] = dict(lc1=L1.ravel(), lc2=L2.ravel(), dE=dE, work_signed=b.work_signed.filled(np.nan))
    imax, imin = int(np.nanargmax(dE)), int(np.nanargmin(dE))
    res.compare("largest increase at (ℓ_c1, ℓ_c2)", "ℓ_c1 < 0, ℓ_c2 > 0",
                f"({L1.ravel()[imax]:+.3f}, {L2.ravel()[imax]:+.3f}) m, ΔE = {dE[imax]:+.2f} J")
    res.compare("largest decrease at (ℓ_c1, ℓ_c2)", "ℓ_c1 > 0, ℓ_c2 < 0",
                f"({L1.ravel()[imin]:+.3f}, {L2.ravel()[imin]:+.3f}) m, ΔE = {dE[imin]:+.2f} J")
    res.compare("ΔE = pre-load + ∫P_act dt (energy budget)", "—",
                f"max mismatch {np.nanmax(np.abs(dE - res.tables['grid']['work_signed'])):.1e} J")
    res.decisions += ["Fig. 8 uses Fig. 6's caption parameters (M = 10 kg, k = 1962 N/m), θ_TD = 103°."]
    return res


# ------------------------------------------------------------------- Fig. 9
def _plot_feasibility(res: StudyResult):
    fig, axs = figure(2, 2, width=11, height=8.5)
    ax = axs.ravel()
    for j, key in enumerate(("a", "b", "a10", "b10")):
        t = res.tables[f"alloc_{key}"]
        ny, nx = res.extras["grid_shape"]
        G = np.asarray(t["min_gamma"]).reshape(ny, nx)
        cs = ax[j].pcolormesh(np.asarray(t["dx"]).reshape(ny, nx), np.asarray(t["y"]).reshape(ny, nx),
                              np.where(np.isfinite(G), G, np.nan), cmap="inferno_r", shading="nearest",
                              vmin=0, vmax=max(res.config["gammas"]))
        fig.colorbar(cs, ax=ax[j], label="smallest feasible γ")
        ax[j].set_xlabel("ẋ_a [m/s]")
        ax[j].set_ylabel("y_a [m]")
        ax[j].set_title(res.extras[f"label_{key}"])
    return fig


def lnl_demand(m: AslipExactMap, S: np.ndarray, U: np.ndarray, n: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """max |ℓ_nl| and max |v_nl| over the stance of each jump (NaN where the jump fails).

    Parameters
    ----------
    m : AslipExactMap
        Map with PFL actuation.
    S, U : ndarray
        (N, 3) apex states and controls.
    n : int
        Samples per stance.
    """
    out_l = np.full(len(S), np.nan)
    out_v = np.full(len(S), np.nan)
    for i in range(len(S)):
        try:
            tr = trajectory(m, S[i], U[i], n=n)
        except ValueError:
            continue
        st = tr.phase == 1
        tt = tr.t[st]
        lnl = tr.l_act[st] - tr.l_c[st]
        out_l[i] = np.max(np.abs(lnl))
        out_v[i] = np.max(np.abs(np.gradient(lnl, tt)))
    return out_l, out_v


@register("aslip-feasibility", "Apex states whose symmetric jump fits the actuator allocation",
          "seeds/001 Sec. IV-A, Fig. 9", _plot_feasibility)
def aslip_feasibility(quick: bool = False) -> StudyResult:
    gammas = [10, 20, 40, 100, 200]
    ny, nx = (6, 6) if quick else (16, 16)
    ys = np.linspace(1.0, 2.5, ny)
    dxs = np.linspace(0.5, 3.0, nx)
    Y, X = np.meshgrid(ys, dxs, indexing="ij")
    S = np.column_stack([np.zeros(ny * nx), Y.ravel(), X.ravel()])
    # as printed, and a tenth of it (ℓ_nl ≈ ℓ0/γ, so the printed 0.5 ℓ0 never binds for γ >= 20)
    allocs = {"a": (0.5, 0.5), "b": (0.4, 0.3), "a10": (0.05, 0.05), "b10": (0.04, 0.03)}
    res = StudyResult("aslip-feasibility", params=_pd(AslipParams()),
                      config=dict(gammas=gammas, grid=[ny, nx], allocations=allocs, samples_per_stance=40))
    res.extras["grid_shape"] = [ny, nx]
    min_g = {k: np.full(ny * nx, np.inf) for k in allocs}
    frac = {k: [] for k in allocs}
    for gm in sorted(gammas, reverse=True):
        p = AslipParams.from_gamma(gm)
        m = AslipExactMap(p, actuation="pfl_only")
        th = symmetric_touchdown_angle(m, S)
        U = np.column_stack([th.filled(math.pi / 2), np.zeros(len(S)), np.zeros(len(S))])
        lmax, vmax = lnl_demand(m, S, U)
        lmax[np.ma.getmaskarray(th)] = np.nan
        for k, (la, va) in allocs.items():
            feas = (lmax <= la * p.ell0) & (vmax <= va * p.ell0)
            min_g[k] = np.where(feas, gm, min_g[k])
            frac[k].append(float(feas.mean()))
    for k, (la, va) in allocs.items():
        res.tables[f"alloc_{k}"] = dict(y=Y.ravel(), dx=X.ravel(), min_gamma=min_g[k])
        res.extras[f"label_{k}"] = f"Fig. 9({k}): ℓ_nl ≤ {la} ℓ0, v_nl ≤ {va} ℓ0/τ"
        res.extras[f"feasible_fraction_{k}"] = dict(zip(sorted(gammas, reverse=True), frac[k]))
        fr = dict(zip(sorted(gammas, reverse=True), frac[k]))
        res.compare(f"feasible fraction of the grid, ℓ_nl ≤ {la} ℓ0, v_nl ≤ {va} ℓ0/τ",
                    "works well for γ ≥ 100; small for γ ≤ 10", ", ".join(f"γ={g}: {fr[g]:.2f}" for g in gammas),
                    "as printed" if k in ("a", "b") else "a tenth of the printed allocation")
    res.decisions += [
        "A symmetric jump: θ_TD such that θ(t_bottom) = π/2 under PFL with ℓ_c ≡ 0 (batched bisection). Take-off "
        "happens when the pre-loaded spring unloads, so ℓ(TO) ≠ ℓ0 and the apex changes even then.",
        "Allocations as printed in the caption (0.5 ℓ0, 0.5 ℓ0/τ and 0.4 ℓ0, 0.3 ℓ0/τ) and a tenth of them: "
        "ℓ_nl is about ℓ0/γ, so the printed values never bind for γ ≥ 20 and cannot give the paper's 'γ ≥ 100' "
        "picture; the tenfold smaller reading is shown beside it as a finding, not a correction. v_nl by finite "
        "differences of ℓ_nl over 40 stance samples; bottom-out or reversal = infeasible."]
    return res


# --------------------------------------------------------------- Figs. 10-11
def _plot_errors(res: StudyResult):
    fig, ax = figure(2, 3, width=13, height=7, sharex=True)
    names = ("PE_x", "PE_y", "PE_ẋ")
    f10 = res.tables["fig10"]
    for j in range(3):
        for kind, mk in (("sym", "-"), ("nonsym", "--")):
            ax[0, j].plot(f10["gamma"], f10[f"ylc_{kind}_{j}"], "b*" + mk, label=f"Yu–Li–Cai ({kind})")
            ax[0, j].plot(f10["gamma"], f10[f"pfl_{kind}_{j}"], "rD" + mk, label=f"PFL approx. ({kind})")
        ax[0, j].set_title(f"Fig. 10: {names[j]} [%]")
        f11 = res.tables["fig11"]
        for meth, c in (("paper", "tab:red"), ("improved", "tab:green")):
            ax[1, j].errorbar(f11["gamma"], f11[f"{meth}_mean_{j}"], yerr=f11[f"{meth}_std_{j}"], fmt="o-", color=c,
                              capsize=2, label=meth)
        ax[1, j].set_title(f"Fig. 11: {names[j]} [%], with actuation")
        ax[1, j].set_xlabel("γ")
    ax[0, 0].legend(fontsize=7)
    ax[1, 0].legend(fontsize=7)
    return fig


def errors_by_gamma(gammas, n: int, rng: np.random.Generator, saturation: bool) -> dict:
    """Fig. 11: PE of both approximate methods against the exact map for each γ."""
    out = {m: [] for m in ("paper", "improved")}
    for gm in gammas:
        p = AslipParams.from_gamma(gm)
        S, U = _sample(n, rng)
        ex = AslipExactMap(p, saturation=saturation).step_batch(S, U)
        for meth in out:
            out[meth].append(percentage_errors(ex, AslipApproxMap(p, method=meth).step_batch(S, U), p.ell0))
    return out


@register("aslip-errors", "Approximation errors vs γ: Yu–Li–Cai, paper, improved", "seeds/001 Sec. IV-B, Figs. 10-11",
          _plot_errors)
def aslip_errors(quick: bool = False) -> StudyResult:
    rng = np.random.default_rng(SEED)
    g10 = [20, 100, 200] if quick else [20, 40, 60, 80, 100, 120, 140, 160, 180, 200]
    n10 = 300 if quick else 2000
    g11 = [20, 50, 100, 200] if quick else [20, 30, 50, 75, 100, 150, 200]
    n11 = 2000 if quick else 60000
    n_sat = 500 if quick else 6000     # the saturated exact map integrates the full state (about 10x slower)
    res = StudyResult("aslip-errors", seed=SEED, params=_pd(AslipParams()),
                      config=dict(fig10=dict(gammas=g10, n=n10, y=[1, 2.5], dx=[0.3, 3], theta_deg=[85, 150],
                                             actuator_limits=[0.05, 0.5]),
                                  fig11=dict(gammas=g11, n_per_gamma=n11, y=[1, 1.8], dx=[0.5, 3], theta_deg=[90, 135],
                                             lc=[-0.05, 0.05], saturation="both (reported)",
                                             n_per_gamma_saturated=n_sat)))
    f10: dict[str, list] = {"gamma": g10}
    for gm in g10:
        p = AslipParams.from_gamma(gm)
        psat = dataclasses.replace(p, lact_max=0.05, vact_max=0.5)
        S, U = _sample(n10, rng, y=(1.0, 2.5), dx=(0.3, 3.0), th=(85.0, 150.0), lc=0.0)
        for kind in ("sym", "nonsym"):
            Up, Uy = U.copy(), U.copy()
            if kind == "sym":
                th_p = symmetric_touchdown_angle(AslipExactMap(p, actuation="pfl_only"), S, 85 * DEG, 150 * DEG, iters=40)
                th_y = symmetric_touchdown_angle(AslipExactMap(p, actuation="none"), S, 85 * DEG, 150 * DEG, iters=40)
                keep = ~(np.ma.getmaskarray(th_p) | np.ma.getmaskarray(th_y))
                Up, Uy, Ss = Up[keep], Uy[keep], S[keep]
                Up[:, 0], Uy[:, 0] = th_p.data[keep], th_y.data[keep]
            else:
                Ss = S
            ylc = percentage_errors(AslipExactMap(p, actuation="none").step_batch(Ss, Uy), YuLiCaiMap(p).step_batch(Ss, Uy))
            approx = AslipApproxMap(p, actuation="pfl_only").step_batch(Ss, Up)
            pfl = percentage_errors(AslipExactMap(p, actuation="pfl_only").step_batch(Ss, Up), approx)
            pfl_sat = percentage_errors(AslipExactMap(psat, actuation="pfl_only", saturation=True).step_batch(Ss, Up),
                                        approx)
            for j in range(3):
                f10.setdefault(f"ylc_{kind}_{j}", []).append(ylc["mean"][j])
                f10.setdefault(f"pfl_{kind}_{j}", []).append(pfl["mean"][j])
                f10.setdefault(f"pflsat_{kind}_{j}", []).append(pfl_sat["mean"][j])
            res.extras.setdefault("fig10_counts", {})[f"{gm}_{kind}"] = dict(ylc=ylc["n_compared"], pfl=pfl["n_compared"])
    res.tables["fig10"] = {k: np.asarray(v, float) for k, v in f10.items()}
    t0 = time.perf_counter()
    unsat = errors_by_gamma(g11, n11, rng, saturation=False)
    sat = errors_by_gamma(g11, min(n11, n_sat), rng, saturation=True)
    res.extras["fig11_seconds"] = time.perf_counter() - t0
    f11: dict[str, list] = {"gamma": g11}
    for meth in ("paper", "improved"):
        for j in range(3):
            f11[f"{meth}_mean_{j}"] = [r["mean"][j] for r in unsat[meth]]
            f11[f"{meth}_std_{j}"] = [r["std"][j] for r in unsat[meth]]
            f11[f"{meth}_sat_mean_{j}"] = [r["mean"][j] for r in sat[meth]]
        f11[f"{meth}_n_compared"] = [r["n_compared"] for r in unsat[meth]]
        f11[f"{meth}_status_disagree"] = [r["n_status_disagree"] for r in unsat[meth]]
    res.tables["fig11"] = {k: np.asarray(v, float) for k, v in f11.items()}
    res.extras["fig11_failures_exact"] = {str(g): unsat["paper"][i]["exact_status"] for i, g in enumerate(g11)}
    res.extras["fig11_failures_paper"] = {str(g): unsat["paper"][i]["approx_status"] for i, g in enumerate(g11)}
    res.extras["fig11_failures_improved"] = {str(g): unsat["improved"][i]["approx_status"] for i, g in enumerate(g11)}
    i20, i200 = 0, len(g11) - 1
    for gi, gm in ((i20, g11[i20]), (i200, g11[i200])):
        pm = unsat["paper"][gi]["mean"]
        im = unsat["improved"][gi]["mean"]
        res.compare(f"mean PE_x, PE_y, PE_ẋ [%] at γ = {gm}, paper method", "Fig. 11 (bars)",
                    f"{pm[0]:.2f}, {pm[1]:.2f}, {pm[2]:.2f}", "PAPER-NOTES: 5.8, 1.9, 15 (γ=20); 1.7, 0.2, 4 (γ=200)")
        res.compare(f"mean PE_x, PE_y, PE_ẋ [%] at γ = {gm}, improved", "—",
                    f"{im[0]:.2f}, {im[1]:.2f}, {im[2]:.2f}",
                    f"{pm[0] / im[0]:.1f}x, {pm[1] / im[1]:.1f}x, {pm[2] / im[2]:.1f}x smaller")
        ps = sat["paper"][gi]["mean"]
        res.compare(f"… with Table I saturation in the exact map, γ = {gm}, paper / improved", "Fig. 11 caption",
                    f"{ps[0]:.2f}, {ps[1]:.2f}, {ps[2]:.2f} / " + ", ".join(f"{v:.2f}" for v in sat['improved'][gi]['mean']))
    ex20 = unsat["paper"][i20]["exact_status"]
    n_tot = sum(ex20.values())
    res.compare(f"failed jumps at γ = {g11[i20]} (exact map)", "not reported",
                f"{1 - ex20.get('OK', 0) / n_tot:.2f} of {n_tot}: " + ", ".join(f"{k} {v}" for k, v in ex20.items() if k != "OK"),
                "counted by type, never dropped silently")
    res.compare("stances where exact and approximate statuses disagree (γ = 20, paper / improved)", "—",
                f"{unsat['paper'][i20]['n_status_disagree']} / {unsat['improved'][i20]['n_status_disagree']}")
    for kind in ("sym", "nonsym"):
        for gi in (0, len(g10) - 1):
            ylc_v = [f10[f"ylc_{kind}_{j}"][gi] for j in range(3)]
            pfl_v = [f10[f"pfl_{kind}_{j}"][gi] for j in range(3)]
            sat_v = [f10[f"pflsat_{kind}_{j}"][gi] for j in range(3)]
            res.compare(f"Fig. 10 {kind}, γ = {g10[gi]}: PE_x, PE_y, PE_ẋ [%] Yu–Li–Cai / PFL approx.",
                        "PFL much smaller, especially at low γ",
                        ", ".join(f"{a:.2f}/{b:.2f}" for a, b in zip(ylc_v, pfl_v)),
                        "PFL vs an exact map saturating at 0.05 ℓ0, 0.5 ℓ0/τ: " + ", ".join(f"{c:.2f}" for c in sat_v))
    res.decisions += [
        "PE (eq. 13) per jump, then mean and std over the jumps where both maps succeed; failures are counted by "
        "type and the jumps where only one map fails are counted separately (result.json).",
        "Fig. 11 is computed twice: against the ideal-PFL exact map (the approximation's own error, the numbers "
        "PAPER-NOTES quotes) and against the exact map with Table I saturation (the caption's set-up) on a "
        "6,000-state subsample per γ (the saturated map integrates the full state).",
        "Fig. 10: PFL approximation with ℓ_c ≡ 0 against the ideal-PFL exact map (plotted), and against the exact "
        "map with the caption's limits (0.05 ℓ0, 0.5 ℓ0/τ, saturating; in the table); Yu–Li–Cai against the "
        "passive exact map. Symmetric = θ(t_bottom) = π/2 for each model.",
        f"Random states from a fixed seed ({SEED}); full Fig. 11 size is 60,000 initial conditions per γ."]
    return res


# ----------------------------------------------------------------- Fig. 12
def _plot_noise(res: StudyResult):
    fig, ax = figure(1, 3, width=13, height=4)
    t = res.tables["noise"]
    names = ("PE_x", "PE_y", "PE_ẋ")
    for j in range(3):
        for meth, c in (("paper", "tab:red"), ("improved", "tab:green")):
            ax[j].plot(t["gamma"], t[f"{meth}_clean_{j}"], "*-", color=c, label=f"{meth}, perfect sensing")
            ax[j].plot(t["gamma"], t[f"{meth}_noisy_{j}"], "D:", color=c, label=f"{meth}, noisy sensors")
        ax[j].set_xlabel("γ")
        ax[j].set_title(f"Fig. 12: mean {names[j]} [%]")
    ax[0].legend(fontsize=7)
    return fig


@register("aslip-noise", "Approximation errors with sensor noise", "seeds/001 Sec. IV-C, Fig. 12", _plot_noise)
def aslip_noise(quick: bool = False) -> StudyResult:
    rng = np.random.default_rng(SEED + 12)
    gammas = [20, 100, 200] if quick else [20, 30, 50, 75, 100, 150, 200]
    n = 400 if quick else 60000
    noise = SensorNoise(sigma_theta=0.1, sigma_thetadot=0.1, sigma_ell=0.01, period=1e-3, seed=SEED)
    res = StudyResult("aslip-noise", seed=SEED, params=_pd(AslipParams()),
                      config=dict(gammas=gammas, n_per_gamma=n, apex_noise="uniform ±1 % of each value",
                                  pfl_noise=dataclasses.asdict(noise), y=[1, 1.8], dx=[0.5, 3], theta_deg=[90, 135]))
    cols: dict[str, list] = {"gamma": gammas}
    for gm in gammas:
        p = AslipParams.from_gamma(gm)
        S, U = _sample(n, rng)
        S_seen = S * (1.0 + rng.uniform(-0.01, 0.01, S.shape))
        clean = AslipExactMap(p).step_batch(S, U)
        noisy = AslipExactMap(p, sensor_noise=noise).step_batch(S, U)
        for meth in ("paper", "improved"):
            am = AslipApproxMap(p, method=meth)
            e_clean = percentage_errors(clean, am.step_batch(S, U), p.ell0)
            e_noisy = percentage_errors(noisy, am.step_batch(S_seen, U), p.ell0)
            for j in range(3):
                cols.setdefault(f"{meth}_clean_{j}", []).append(e_clean["mean"][j])
                cols.setdefault(f"{meth}_noisy_{j}", []).append(e_noisy["mean"][j])
            res.extras.setdefault("failures_noisy_exact", {})[str(gm)] = noisy.status_counts()
    res.tables["noise"] = {k: np.asarray(v, float) for k, v in cols.items()}
    for gi in (0, len(gammas) - 1):
        for meth in ("paper", "improved"):
            c = [cols[f"{meth}_clean_{j}"][gi] for j in range(3)]
            z = [cols[f"{meth}_noisy_{j}"][gi] for j in range(3)]
            res.compare(f"γ = {gammas[gi]}, {meth}: mean PE_x, PE_y, PE_ẋ [%] clean → noisy",
                        "noise degrades, accuracy stays good", ", ".join(f"{a:.2f}→{b:.2f}" for a, b in zip(c, z)))
    res.decisions += [
        "The plant runs the PFL law from θ, θ̇, ℓ sampled at 1000 Hz with Gaussian noise (σ = 0.1, 0.1, 0.01) and "
        "a zero-order hold of ℓ_nl (ℓ_c stays continuous); the approximation predicts from the apex seen with "
        "uniform ±1 % noise on each coordinate (x = 0 stays 0). Seeds fixed; row i uses seed + i.",
        "The ideal-sensing curve uses the ideal (continuous) PFL law."]
    return res


# ----------------------------------------------------------------- Fig. 13
def _plot_cot(res: StudyResult):
    fig, ax = figure(1, 2, width=11, height=4.5)
    a = res.tables["fig13a"]
    ny, nx = res.extras["shape_a"]
    cs = ax[0].pcolormesh(np.asarray(a["dx"]).reshape(ny, nx), np.asarray(a["y"]).reshape(ny, nx),
                          np.asarray(a["cot"]).reshape(ny, nx), shading="nearest", cmap="viridis")
    fig.colorbar(cs, ax=ax[0], label="cost of transport")
    ax[0].set_xlabel("ẋ_a [m/s]")
    ax[0].set_ylabel("y_a [m]")
    ax[0].set_title("Fig. 13(a): symmetric jumps, ℓ_c = 0")
    b = res.tables["fig13b"]
    n = int(round(math.sqrt(len(b["lc1"]))))
    cs = ax[1].contourf(np.asarray(b["lc1"]).reshape(n, n), np.asarray(b["lc2"]).reshape(n, n),
                        np.asarray(b["cot"]).reshape(n, n), 20)
    fig.colorbar(cs, ax=ax[1], label="cost of transport")
    ax[1].set_xlabel("ℓ_c1 [m]")
    ax[1].set_ylabel("ℓ_c2 [m]")
    ax[1].set_title("Fig. 13(b): y_a = 1.3, ẋ_a = 2, θ_TD = 102°")
    return fig


def cost_of_transport(p: AslipParams, S: np.ndarray, b) -> np.ndarray:
    """cot = W_act,tot / (M g d) per jump (eq. 15), d = apex-to-apex distance; masked where it failed.

    Parameters
    ----------
    p : AslipParams
        Parameters (M, g).
    S : ndarray
        (N, 3) starting apexes.
    b : AslipStepBatch
        The jumps.
    """
    d = b.apex[:, 0] - S[:, 0]
    return b.work_abs / (p.M * p.g * d)


@register("aslip-cot", "Cost of transport of PFL and of the two-element strategy", "seeds/001 Sec. IV-D, eq. (15), Fig. 13",
          _plot_cot)
def aslip_cot(quick: bool = False) -> StudyResult:
    p = AslipParams()
    ny, nx = (8, 8) if quick else (31, 31)
    Y, X = np.meshgrid(np.linspace(1.0, 2.5, ny), np.linspace(0.5, 3.0, nx), indexing="ij")
    S = np.column_stack([np.zeros(ny * nx), Y.ravel(), X.ravel()])
    m = AslipExactMap(p, actuation="pfl_only")
    th = symmetric_touchdown_angle(m, S)
    U = np.column_stack([th.filled(math.pi / 2), np.zeros(len(S)), np.zeros(len(S))])
    b = m.step_batch(S, U)
    cot_a = cost_of_transport(p, S, b)
    cot_a = np.ma.MaskedArray(cot_a.filled(0.0), mask=np.ma.getmaskarray(cot_a) | np.ma.getmaskarray(th))
    n = 11 if quick else 41
    lc = np.linspace(-0.05, 0.05, n)
    L1, L2 = np.meshgrid(lc, lc, indexing="ij")
    Sb = np.tile([0.0, 1.3, 2.0], (n * n, 1))
    bb = AslipExactMap(p).step_batch(Sb, np.column_stack([np.full(n * n, 102 * DEG), L1.ravel(), L2.ravel()]))
    cot_b = cost_of_transport(p, Sb, bb)
    res = StudyResult("aslip-cot", params=_pd(p), config=dict(grid_a=[ny, nx], grid_b=n, theta_b_deg=102))
    res.extras["shape_a"] = [ny, nx]
    res.tables["fig13a"] = dict(y=Y.ravel(), dx=X.ravel(), cot=cot_a.filled(np.nan))
    res.tables["fig13b"] = dict(lc1=L1.ravel(), lc2=L2.ravel(), cot=cot_b.filled(np.nan))
    res.compare("Fig. 13(a) max cost of transport (PFL only, symmetric jumps)", "< 0.21",
                f"{cot_a.max():.3f} (median {np.ma.median(cot_a):.3f}; {cot_a.count()} of {len(S)} jumps)")
    res.compare("Fig. 13(b) max cost of transport (PFL + ℓ_c1, ℓ_c2)", "< 0.26",
                f"{cot_b.max():.3f} (min {cot_b.min():.3f}; {cot_b.count()} of {n * n} jumps)")
    res.decisions += [
        "W_act,tot = ∫|P_act| dt + k ℓ_nl,TD²/2 (unsigned power, plus the pre-load put in during flight), "
        "P_act = -k(ℓ_k - ℓ_k0) ℓ̇_act; d = the apex-to-apex distance.",
        "Fig. 13(b)'s θ_TD = 78° is in the paper's other angle convention: 180° - 78° = 102° here.",
        "Table I parameters (γ = 20); unsaturated PFL."]
    return res


# ---------------------------------------------------------------- timing
def _plot_timing(res: StudyResult):
    fig, ax = figure(1, 1, width=7, height=4)
    t = res.tables["timing"]
    ax.barh(t["method"], t["seconds_per_stance"], color="tab:blue")
    ax.set_xscale("log")
    ax.set_xlabel("seconds per stance (log)")
    ax.set_title("Per-stance time (measured in one run)")
    return fig


@register("aslip-timing", "Per-stance time: approximate vs exact vs solve_ivp", "seeds/001 Sec. V (timing)", _plot_timing)
def aslip_timing(quick: bool = False) -> StudyResult:
    import sys
    from pathlib import Path
    rng = np.random.default_rng(SEED)
    n = 2000 if quick else 60000
    n_ivp = 20 if quick else 200
    p = AslipParams()
    S, U = _sample(n, rng)
    rows = []

    def timed(fn, reps=3):
        fn()
        best = math.inf
        for _ in range(reps):
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        return best
    for label, m in (("approximate, paper (batch)", AslipApproxMap(p)),
                     ("approximate, improved (batch)", AslipApproxMap(p, method="improved")),
                     ("exact, compiled (batch)", AslipExactMap(p))):
        rows.append((label, timed(lambda: m.step_batch(S, U)) / n))
    ex = AslipExactMap(p)
    k = min(n, 2000)
    rows.append(("exact, compiled (scalar step)", timed(lambda: [ex.step(S[i], U[i]) for i in range(k)], 1) / k))
    ivp_t = math.nan
    ref_dir = Path(__file__).resolve().parents[2] / "tests"
    if (ref_dir / "reference" / "aslip_reference.py").exists():
        sys.path.insert(0, str(ref_dir))
        from reference.aslip_reference import reference_jump
        t0 = time.perf_counter()
        for i in range(n_ivp):
            reference_jump(S[i], U[i], M=p.M, ell0=p.ell0, k=p.k, v_c=p.v_c, g=p.g, rtol=1e-10, atol=1e-12)
        ivp_t = (time.perf_counter() - t0) / n_ivp
        rows.append(("solve_ivp DOP853 rtol 1e-10 (Python)", ivp_t))
    res = StudyResult("aslip-timing", seed=SEED, params=_pd(p), config=dict(n=n, n_solve_ivp=n_ivp, cores=2))
    res.tables["timing"] = dict(method=np.array([r[0] for r in rows]), seconds_per_stance=np.array([r[1] for r in rows]))
    d = dict(rows)
    res.compare("approximate map, per stance", "9.42e-5 s (Matlab, i7)", f"{d['approximate, paper (batch)']:.2e} s")
    res.compare("exact map, per stance", "0.0259 s (ode45)", f"{d['exact, compiled (batch)']:.2e} s (compiled, batched)")
    if not math.isnan(ivp_t):
        res.compare("solve_ivp per stance", "0.0259 s (ode45)", f"{ivp_t:.2e} s")
        res.compare("speed-up approximate vs numerical", "> 250x",
                    f"{ivp_t / d['approximate, paper (batch)']:,.0f}x vs solve_ivp; "
                    f"{d['exact, compiled (batch)'] / d['approximate, paper (batch)']:.0f}x vs our compiled exact map")
    res.decisions += ["Times are minima over repeats after a warm-up (compilation excluded), on this machine's "
                      "2 cores; solve_ivp is the independent reference of the test-suite (tests/reference), timed per "
                      "stance in Python — it is only available from a source checkout, elsewhere its row is omitted."]
    return res


# --------------------------------------------------------------- Figs. 14-15
def _plot_adaptive(res: StudyResult):
    fig, axs = figure(3, 4, width=14, height=9.5)
    t = res.tables["fig14"]
    ny, nx = res.extras["shape"]
    for r, meth in enumerate(("paper", "improved")):
        for c, n in enumerate((1, 3, 6, 9)):
            J = np.asarray(t[f"{meth}_J{n}"]).reshape(ny, nx)
            cs = axs[r, c].pcolormesh(np.asarray(t["dx"]).reshape(ny, nx), np.asarray(t["y"]).reshape(ny, nx),
                                      np.log10(np.maximum(J, 1e-4)), shading="nearest", cmap="magma", vmin=-4, vmax=2)
            axs[r, c].set_title(f"{meth}: J after {n} jump{'s' if n > 1 else ''}", fontsize=9)
            axs[r, c].set_xlabel("ẋ [m/s]")
        axs[r, 0].set_ylabel("y [m]")
    fig.colorbar(cs, ax=axs[:2, :], label="log10 J [%] (eq. 16); white = failed")
    cases = [k for k in res.tables if k.startswith("fig15_")]
    for c, key in enumerate(cases[:3]):
        f = res.tables[key]
        ax = axs[2, c]
        ax.semilogy(f["jump"], np.maximum(np.abs(f["dy"]), 1e-12), "o-", ms=3, label="|Δy| [m]")
        ax.semilogy(f["jump"], np.maximum(np.abs(f["ddx"]), 1e-12), "s-", ms=3, label="|Δẋ| [m/s]")
        ax.semilogy(f["jump"], np.maximum(f["J"], 1e-12), "k^-", ms=3, label="J [%]")
        ax.set_title("Fig. 15: {" + key[6:].replace("_", ", ") + "}", fontsize=9)
        ax.set_xlabel("jump")
    axs[2, 0].legend(fontsize=7)
    axs[2, 3].axis("off")
    return fig


@register("aslip-adaptive", "Adaptive apex control on flat terrain", "seeds/001 Sec. V-A/B, eqs. (16)-(18), Figs. 14-15",
          _plot_adaptive)
def aslip_adaptive(quick: bool = False) -> StudyResult:
    from ..control import AdaptiveApexController, run_jumps
    p = AslipParams()
    ny, nx = (3, 3) if quick else (8, 8)
    Y, X = np.meshgrid(np.linspace(1.15, 2.5, ny), np.linspace(0.5, 3.0, nx), indexing="ij")
    plant = AslipExactMap(p)
    res = StudyResult("aslip-adaptive", params=_pd(p),
                      config=dict(grid=[ny, nx], y=[1.15, 2.5], dx=[0.5, 3.0], sigma=[0.8, 0.8], jumps=9,
                                  theta_bounds_deg=[90, 135], plant="exact map (ideal PFL)",
                                  start="initial apex = desired apex (the controller must hold it)"))
    res.extras["shape"] = [ny, nx]
    cols: dict[str, np.ndarray] = dict(y=Y.ravel(), dx=X.ravel())
    for meth in ("paper", "improved"):
        planner = AslipApproxMap(p, method=meth)
        J = np.full((ny * nx, 9), np.nan)
        fails = 0
        for i, (y, dx) in enumerate(zip(Y.ravel(), X.ravel())):
            log = run_jumps(plant, AdaptiveApexController(planner), (0.0, y, dx), (y, dx), 9)
            J[i, :len(log.cost)] = log.cost
            fails += int(len(log.cost) < 9)
        for n in (1, 3, 6, 9):
            cols[f"{meth}_J{n}"] = J[:, n - 1]
        res.extras[f"{meth}_failed_runs"] = fails
        j1, j9 = J[:, 0], J[:, 8]
        held = np.isfinite(j9) & (j9 < 1.0)
        res.compare(f"max J after 1 jump → after 9 jumps [%], planning on the {meth} map", "≈ 70 → ≈ 0.3 (Fig. 14)",
                    f"{np.nanmax(j1):.2f} → {np.nanmax(j9):.3g} (median {np.nanmedian(j9):.2g}); "
                    f"{held.sum()} of {ny * nx} states held within 1 %",
                    f"{fails} runs stop on a failed jump; the grid corners are outside the set a jump can hold "
                    "with θ_TD ∈ [90°, 135°], |ℓ_c| ≤ 0.05 m")
    for y, dx in ((2.4, 2.8), (1.8, 1.6), (1.3, 0.8)):
        log = run_jumps(plant, AdaptiveApexController(AslipApproxMap(p, method="improved")), (0.0, y, dx), (y, dx), 9)
        res.tables[f"fig15_{y}_{dx}"] = dict(jump=np.arange(1, len(log.cost) + 1), J=log.cost,
                                             dy=log.apex[1:, 1] - y, ddx=log.apex[1:, 2] - dx)
        res.compare(f"Fig. 15 case {{{y}, {dx}}}: J after jumps 1, 9 [%] (improved planner)", "errors converge to zero",
                    f"{log.cost[0]:.3g}, {log.cost[-1]:.2g}" if len(log.cost) == 9 else f"stopped: {log.status[-1].name}")
    res.tables["fig14"] = cols
    res.decisions += [
        "Controller: batched coarse scan (9 x 9 x 9 over θ_TD ∈ [90°, 135°], ℓ_c1, ℓ_c2 ∈ ±0.05 m) plus the previous "
        "solution as warm start, then bounded Nelder–Mead on eq. (16); a planned failure costs 1e3.",
        "Adaptive update (eqs. 17-18, σ1 = σ2 = 0.8) from the first observed jump on; the plant is the exact map.",
        "Fig. 14's grid is not given: initial = desired apex on y ∈ [1.15, 2.5] m, ẋ ∈ [0.5, 3] m/s, γ = 20."]
    return res
