"""aslip-mfpt: mean first-passage time to failure of the apex controllers against terrain roughness.

After Byl & Tedrake ("Metastable walking machines", IJRR 2009): each landing is on ground a
height h higher than the last, h ~ U(-r, r) independently; the controller plans on flat ground
(it does not know h; with the in-stance update of Sec. VI-A it re-chooses ℓ_c2 when the touchdown
reveals h).  Planner: the improved approximate map; plant: the exact map with Table I's actuator
limits.  The apex state (y above the last ground, ẋ) is meshed; the chain's MFPT (per node, and
1 / (1 - λ)) is checked against Monte-Carlo runs of the same controller from the target apex.
A second disturbance axis: the controller plans on an apex observed with a normal sensor error
(sd of y and of ẋ) while the jump runs from the true one, on the same rough terrain.
The paper reports no MFPT: every row is ours.
"""

from __future__ import annotations

import math

import numpy as np

from ...plotting import figure
from ...studies.base import Interval, StudyResult, register
from ..maps import AslipApproxMap, AslipExactMap
from ..params import AslipParams
from .helpers import SEED, params_dict

TARGET = (1.5, 2.0)
Y_RANGE = (1.2, 1.8)
DX_RANGE = (1.4, 2.6)
#: the claim: the chain's MFPT within this fraction of the Monte-Carlo one (where MC's MFPT <= MFPT_CHECKED)
AGREEMENT = 0.2
#: MFPT up to which the chain is checked against Monte Carlo (the target's bound)
MFPT_CHECKED = 1e4
#: failures a Monte-Carlo cell needs to enter the check at all (fewer: reported, not checked)
MIN_FAILURES = 20
#: the sensor-error panel: the landing-height roughness under it, and the error levels (sd y [m], sd ẋ [m/s])
SENSOR_ROUGHNESS = 0.25
SENSOR_LEVELS = ((0.02, 0.05), (0.04, 0.1))


def _config(quick: bool, paper_size: bool = False) -> dict:
    """Sizes of the run.

    A Monte-Carlo run costs one controller plan per stride (~1.5 ms on this 2-core machine), so a cell's
    cost is runs x MFPT strides.  Monte Carlo runs in the cells whose chain MFPT is at most ``mc_mfpt``,
    with ``mc_strides / MFPT`` runs (at least ``min_runs``, at most ``max_runs``): every such cell
    costs about the same, and the cheap (short-lived) cells get the many runs a 20 % decision needs
    (the interval's relative half-width is about 2 / sqrt(failures)).  The default checks the short-lived
    cells (chain MFPT <= 20), where a few hundred runs decide; ``paper_size`` checks up to MFPT 200 with
    four times the strides per cell.
    """
    if quick:
        return dict(
            ny=4,
            nx=4,
            roughness=[0.3],
            samples=4,
            mc_mfpt=200.0,
            mc_strides=32,
            min_runs=4,
            max_runs=4,
            max_steps=8,
            n_scan=5,
            warmup=3,
            sensor=[SENSOR_LEVELS[0]],
            n_sensor=2,
            sensor_controllers=["plain"],
        )
    return dict(
        ny=25,
        nx=25,
        roughness=[0.1, 0.2, 0.25, 0.3, 0.35, 0.4],
        samples=24,
        mc_mfpt=200.0 if paper_size else 20.0,
        mc_strides=12000 if paper_size else 3000,
        min_runs=120 if paper_size else 40,
        max_runs=2000 if paper_size else 500,
        max_steps=2000,
        n_scan=5,
        warmup=10,
        sensor=list(SENSOR_LEVELS),
        n_sensor=3,
        sensor_controllers=["plain"],
    )


def _runs(cfg: dict, chain_mfpt: float) -> int:
    """Monte-Carlo runs of a cell whose chain MFPT is ``chain_mfpt`` (0: no Monte Carlo there)."""
    if not chain_mfpt <= cfg["mc_mfpt"]:
        return 0
    return int(min(cfg["max_runs"], max(cfg["min_runs"], math.ceil(cfg["mc_strides"] / max(chain_mfpt, 1.0)))))


def _ratio(chain: float, mc_mfpt: float, ci: tuple[float, float], failures: int) -> Interval:
    """chain / MC with its interval from MC's (the chain is a number; MC's MFPT has the interval)."""
    return Interval(chain / mc_mfpt, chain / ci[1], chain / ci[0], failures)


def _plot(res: StudyResult):
    fig, axs = figure(1, 3, width=17, height=4.6)
    t = res.tables["mfpt"]
    ax = axs[0]
    names = list(dict.fromkeys(t["controller"]))
    colors = dict(zip(names, ["tab:blue", "tab:green", "tab:red", "tab:purple"]))
    for nm in names:
        sel = np.asarray(t["controller"]) == nm
        r = np.asarray(t["roughness"], dtype=float)[sel]
        ax.semilogy(r, np.asarray(t["chain_at_start"], dtype=float)[sel], "o-", color=colors[nm], label=f"{nm}: chain")
        mc = np.asarray(t["monte_carlo"], dtype=float)[sel]
        lo = np.asarray(t["mc_lo"], dtype=float)[sel]
        hi = np.asarray(t["mc_hi"], dtype=float)[sel]
        ok = np.isfinite(mc)
        if ok.any():
            ax.errorbar(
                r[ok],
                mc[ok],
                yerr=[mc[ok] - lo[ok], np.minimum(hi[ok], 1e9) - mc[ok]],
                fmt="x",
                color=colors[nm],
                capsize=3,
                label=f"{nm}: Monte Carlo",
            )
    ax.set_xlabel("terrain roughness r [m] (landing height change U(-r, r))")
    ax.set_ylabel("mean first-passage time [strides]")
    ax.set_title("MFPT from the target apex, chain vs Monte Carlo", fontsize=9)
    ax.legend(fontsize=6)
    ax = axs[1]
    for nm in names:
        sel = np.asarray(t["controller"]) == nm
        ax.semilogy(
            np.asarray(t["roughness"], dtype=float)[sel],
            np.asarray(t["metastable"], dtype=float)[sel],
            "s--",
            color=colors[nm],
            label=nm,
        )
    ax.set_xlabel("roughness r [m]")
    ax.set_ylabel("1 / (1 - λ) [strides]")
    ax.set_title("metastable MFPT (Byl & Tedrake's eigenvalue form)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axs[2]
    ts = res.tables.get("sensor")
    if ts is not None and len(ts["controller"]):
        for nm in dict.fromkeys(ts["controller"]):
            sel = np.asarray(ts["controller"]) == nm
            sd = np.asarray(ts["sd_y"], dtype=float)[sel]
            ax.semilogy(
                sd, np.asarray(ts["chain_at_start"], dtype=float)[sel], "o-", color=colors.get(nm), label=f"{nm}: chain"
            )
            mc = np.asarray(ts["monte_carlo"], dtype=float)[sel]
            lo = np.asarray(ts["mc_lo"], dtype=float)[sel]
            hi = np.asarray(ts["mc_hi"], dtype=float)[sel]
            ok = np.isfinite(mc)
            if ok.any():
                ax.errorbar(
                    sd[ok],
                    mc[ok],
                    yerr=[mc[ok] - lo[ok], np.minimum(hi[ok], 1e9) - mc[ok]],
                    fmt="x",
                    color=colors.get(nm),
                    capsize=3,
                    label=f"{nm}: Monte Carlo",
                )
        ax.set_xlabel("sensor error sd of y [m] (sd of ẋ = 2.5 x)")
        ax.legend(fontsize=7)
    ax.set_ylabel("mean first-passage time [strides]")
    ax.set_title(f"planning on a wrong apex, roughness {SENSOR_ROUGHNESS:g} m", fontsize=9)
    return fig


@register(
    "aslip-mfpt",
    "Mean first-passage time of the apex controllers against terrain roughness (chain vs Monte Carlo)",
    "beyond the paper (MFPT after Byl & Tedrake 2009)",
    _plot,
)
def aslip_mfpt(quick: bool = False, paper_size: bool = False) -> StudyResult:
    from ...control import AdaptiveApexController, ApexController, run_jumps
    from ...viability import ControllerPolicy, GroundNoise, ObservationNoise, markov_chain, mfpt, monte_carlo_fpt

    cfg = _config(quick, paper_size)
    p = AslipParams()
    pm = AslipApproxMap(p, method="improved")
    plant = AslipExactMap(p, saturation=True, track_work=False)
    states = {"y": np.linspace(*Y_RANGE, cfg["ny"]), "dx": np.linspace(*DX_RANGE, cfg["nx"])}
    res = StudyResult(
        "aslip-mfpt",
        params=params_dict(p),
        seed=SEED,
        config=dict(
            cfg,
            paper_size=paper_size,
            target=list(TARGET),
            y=list(Y_RANGE),
            dx=list(DX_RANGE),
            planner="AslipApproxMap('improved'), lm",
            plant="AslipExactMap(saturation=True)",
            disturbance="landing height change U(-r, r), independent; sensor panel: + normal error of the "
            f"observed (y, ẋ), r = {SENSOR_ROUGHNESS:g} m",
        ),
    )
    plain = ApexController(pm, solver="lm", n_scan=cfg["n_scan"])
    adaptive = AdaptiveApexController(pm, solver="lm", n_scan=cfg["n_scan"])
    # the adaptive controller learns the planning map's bias on flat ground first; the chain freezes it
    run_jumps(plant, adaptive, (0.0, TARGET[0], TARGET[1]), TARGET, cfg["warmup"])
    res.extras["adaptive_commanded_target"] = list(adaptive.commanded or TARGET)
    ctrls = [
        ("plain", plain, False),
        ("plain + update", plain, True),
        ("adaptive", adaptive, False),
        ("adaptive + update", adaptive, True),
    ]
    rows: dict[str, list] = {
        k: []
        for k in (
            "controller",
            "roughness",
            "chain_at_start",
            "metastable",
            "eigenvalue",
            "monte_carlo",
            "mc_lo",
            "mc_hi",
            "mc_failures",
            "mc_runs",
            "relative_difference",
        )
    }
    checked: list[tuple[str, float, Interval]] = []
    planned: dict[int, np.ndarray] = {}
    start = np.array([0.0, TARGET[0], TARGET[1]])
    for name, ctl, upd in ctrls:
        pol = ControllerPolicy(ctl, TARGET, stance_update=upd)
        for k, r in enumerate(cfg["roughness"]):
            dist = GroundNoise(float(r))
            ch = markov_chain(plant, states, pol, dist, n_samples=cfg["samples"], controls=planned.get(id(ctl)))
            planned[id(ctl)] = ch.controls
            mf = mfpt(ch)
            at = mf.at(ch, start[1:])
            n_runs = _runs(cfg, at)
            if n_runs:
                mc = monte_carlo_fpt(
                    plant,
                    pol,
                    start,
                    dist,
                    n_runs=n_runs,
                    max_steps=cfg["max_steps"],
                    seed=SEED + 100 * k,
                    within=ch,
                )
                nf, mc_m, mc_ci = int(mc.failed.sum()), mc.mfpt, mc.ci
            else:  # beyond the Monte-Carlo budget: chain only
                nf, mc_m, mc_ci = 0, math.nan, (math.nan, math.nan)
            rel = abs(at - mc_m) / mc_m if math.isfinite(mc_m) and math.isfinite(at) else math.nan
            rows["controller"].append(name)
            rows["roughness"].append(float(r))
            rows["chain_at_start"].append(at)
            rows["metastable"].append(mf.metastable)
            rows["eigenvalue"].append(mf.eigenvalue)
            rows["monte_carlo"].append(mc_m)
            rows["mc_lo"].append(mc_ci[0])
            rows["mc_hi"].append(mc_ci[1])
            rows["mc_failures"].append(nf)
            rows["mc_runs"].append(n_runs)
            rows["relative_difference"].append(rel)
            if nf >= MIN_FAILURES and mc_m <= MFPT_CHECKED:
                checked.append((f"{name} r={float(r):g}", at, _ratio(at, mc_m, mc_ci, nf)))
    res.tables["mfpt"] = {k: np.asarray(v) for k, v in rows.items()}
    srows: dict[str, list] = {
        k: []
        for k in (
            "controller",
            "sd_y",
            "sd_dx",
            "chain_at_start",
            "metastable",
            "monte_carlo",
            "mc_lo",
            "mc_hi",
            "mc_failures",
            "mc_runs",
            "relative_difference",
        )
    }
    by_name = {name: (ctl, upd) for name, ctl, upd in ctrls}
    for name in cfg["sensor_controllers"]:
        ctl, upd = by_name[name]
        pol = ControllerPolicy(ctl, TARGET, stance_update=upd)
        for k, (sd_y, sd_dx) in enumerate(cfg["sensor"]):
            sdist = (GroundNoise(SENSOR_ROUGHNESS), ObservationNoise({"y": float(sd_y), "dx": float(sd_dx)}))
            ch = markov_chain(plant, states, pol, sdist, n_samples=cfg["samples"], n_sensor=cfg["n_sensor"])
            mf = mfpt(ch)
            at = mf.at(ch, start[1:])
            n_runs = _runs(cfg, at)
            if n_runs:
                mc = monte_carlo_fpt(
                    plant,
                    pol,
                    start,
                    sdist,
                    n_runs=n_runs,
                    max_steps=cfg["max_steps"],
                    seed=SEED + 7 + k,
                    within=ch,
                )
                nf, mc_m, mc_ci = int(mc.failed.sum()), mc.mfpt, mc.ci
            else:
                nf, mc_m, mc_ci = 0, math.nan, (math.nan, math.nan)
            rel = abs(at - mc_m) / mc_m if math.isfinite(mc_m) and math.isfinite(at) else math.nan
            for key, v in (
                ("controller", name),
                ("sd_y", float(sd_y)),
                ("sd_dx", float(sd_dx)),
                ("chain_at_start", at),
                ("metastable", mf.metastable),
                ("monte_carlo", mc_m),
                ("mc_lo", mc_ci[0]),
                ("mc_hi", mc_ci[1]),
                ("mc_failures", nf),
                ("mc_runs", n_runs),
                ("relative_difference", rel),
            ):
                srows[key].append(v)
            if nf >= MIN_FAILURES and mc_m <= MFPT_CHECKED:
                label = f"{name}, sensor sd {sd_y:g}/{sd_dx:g} r={SENSOR_ROUGHNESS:g}"
                checked.append((label, at, _ratio(at, mc_m, mc_ci, nf)))
    res.tables["sensor"] = {k: np.asarray(v) for k, v in srows.items()}
    mfpt_row = dict(
        quantity="MFPT from the chain vs Monte Carlo (same controller, same disturbances), chain / MC",
        paper=f"within {100 * AGREEMENT:g} % where MFPT <= 1e4 (the target)",
        ours="; ".join(
            f"{lab}: {at:.3g} vs MC {at / iv.estimate:.3g}, ratio {iv.text('.3f')}" for lab, at, iv in checked
        ),
        criterion=f"{1 - AGREEMENT:g} <= chain / MC <= {1 + AGREEMENT:g} at every cell with Monte Carlo "
        f"(>= {MIN_FAILURES} failures, MFPT <= 1e4)",
        note=f"{len(rows['controller'])} roughness cells + {len(srows['controller'])} sensor-error cells; Monte "
        f"Carlo where the chain's MFPT <= {cfg['mc_mfpt']:g}, {cfg['mc_strides']} strides' worth of runs per cell "
        f"({cfg['min_runs']}-{cfg['max_runs']} runs of <= {cfg['max_steps']} strides, from the target; the "
        "controller plans cost ~ms each)"
        + ("" if paper_size or quick else "; `--paper-size` checks up to MFPT 200 with 4x the runs")
        + "; the chain-vs-MC agreement at MFPT up to ~60 on a fast feedback policy is in "
        "benchmarks/bench_viability.py",
    )
    if checked:
        res.check_interval(
            **mfpt_row,
            interval=[iv for _, _, iv in checked],
            at_least=1 - AGREEMENT,
            at_most=1 + AGREEMENT,
            why_not="the chain's discretisation (grid, quadrature) misses the continuous runs by more than "
            f"{100 * AGREEMENT:g} % somewhere",
        )
    else:
        res.undecided(**mfpt_row, why=f"no cell has {MIN_FAILURES} Monte-Carlo failures")
    for i, name in enumerate(srows["controller"]):
        res.ours_only(
            f"MFPT of '{name}' at roughness {SENSOR_ROUGHNESS:g} m planning on an apex observed with sd "
            f"({srows['sd_y'][i]:g} m, {srows['sd_dx'][i]:g} m/s) (chain, from the target) [strides]",
            f"{srows['chain_at_start'][i]:.3g}",
        )
    for name, _, _ in ctrls:
        sel = [i for i, c in enumerate(rows["controller"]) if c == name]
        res.ours_only(
            f"MFPT of '{name}' against roughness (chain, from the target apex) [strides]",
            ", ".join(f"r={rows['roughness'][i]:g}: {rows['chain_at_start'][i]:.3g}" for i in sel),
        )
    res.decisions += [
        "the controllers are memoryless policies in the chain: no warm start (reset before each plan); the adaptive "
        "one with its target adapted on flat ground, then frozen (the Monte Carlo uses the same frozen policy).",
        "a next apex outside the chain's grid counts as failure, in the chain and in the Monte Carlo alike.",
        "the sensor error is drawn afresh per stride (normal, independent per field; 3 Gauss-Hermite nodes per field "
        "in the chain): the plan and the in-stance update use the observed apex, the jump runs from the true one.",
        f"a Monte-Carlo cell enters the check only with >= {MIN_FAILURES} failures; it is decided on the interval "
        "of chain / MC from the censored estimate's chi-square interval (relative half-width ~2/sqrt(failures)): "
        "a cell whose interval straddles a 20 % bound is not decided at this size.",
        "Monte-Carlo runs per cell from a stride budget (runs ~ budget / MFPT): the short-lived cells, cheap per "
        "run, get the many runs a decision needs; the long-lived ones (MFPT above the budget's bound) are chain only.",
    ]
    return res
