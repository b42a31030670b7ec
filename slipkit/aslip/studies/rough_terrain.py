"""aslip-rough-terrain: hopping on rough terrain with faulty height estimates (Sec. VI-B, Fig. 20)."""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from ...plotting import figure
from ...studies.base import Interval, StudyResult, register
from ...terrain import rough
from ..maps import AslipApproxMap, AslipExactMap
from ..params import AslipParams
from .helpers import SEED, params_dict

TARGET = (1.5, 2.0)
#: landing heights U(-0.20, 0.26) m: |h| <= 0.26 m and neighbouring changes up to 0.46 m, Fig. 20's extremes
HEIGHTS = (-0.20, 0.26)
WIDTHS = (0.8, 2.0)
EST_ERROR = 0.05


#: "significantly smaller" (Sec. VI-B) read as: the update removes at least this share of the mean cost
GAIN = 0.25


def gain_interval(plain: np.ndarray, update: np.ndarray, level: float = 0.95) -> Interval:
    """Mean(update) - (1 - GAIN) mean(plain) with its Welch (unequal-variance Student-t) interval."""
    from scipy import stats

    a, b = np.asarray(plain, float), np.asarray(update, float)
    w = 1.0 - GAIN
    est = float(np.mean(b) - w * np.mean(a)) if a.size and b.size else float("nan")
    if a.size < 2 or b.size < 2:
        return Interval(est, -np.inf, np.inf, int(min(a.size, b.size)), level)
    va, vb = w * w * np.var(a, ddof=1) / a.size, np.var(b, ddof=1) / b.size
    se = float(np.sqrt(va + vb))
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1)) if se > 0 else float(a.size + b.size - 2)
    half = float(stats.t.ppf(0.5 + level / 2, df)) * se
    return Interval(est, est - half, est + half, int(min(a.size, b.size)), level)


def check_update_gain(
    res: StudyResult, plain: np.ndarray, update: np.ndarray, n_terrains: int, fails: dict[str, Counter[str]]
) -> None:
    """The ℓ_c2 update's gain: mean J with the update at most (1 - GAIN) x mean J without (Welch interval).

    Parameters
    ----------
    res : StudyResult
        Where the row goes.
    plain, update : arrays
        Per-jump costs (eq. 16) [%] without and with the update.
    n_terrains : int
        Terrains run (for the row's text).
    fails : dict
        Failure statuses without / with ("plain", "update").
    """
    jp = float(np.mean(plain)) if plain.size else float("nan")
    ju = float(np.mean(update)) if update.size else float("nan")
    iv = gain_interval(plain, update)
    res.check_interval(
        "mean J (eq. 16) per jump [%]: without → with the ℓ_c2 update",
        "significantly smaller with it",
        f"{jp:.2f} → {ju:.2f} over {n_terrains} terrain(s) ({plain.size} / {update.size} jumps)",
        interval=iv,
        at_most=0.0,
        criterion=f"mean J with the update - {1 - GAIN:g} x mean J without <= 0 (at least {GAIN:.0%} smaller)",
        why_not=f"the update gains {100 * (1 - ju / jp):.0f} % on these terrains" if jp > 0 else "no cost without it",
        note=f"with - {1 - GAIN:g} x without: {iv.text('.3f')} (Welch; jumps taken as independent); failed runs "
        f"without / with: {dict(fails['plain']) or 'none'} / {dict(fails['update']) or 'none'}",
    )


#: the controllers run on each terrain: the paper's (V-A) without and with its ℓ_c2 update, and the library's robust one
RUNS: dict[str, tuple[str, bool, bool | str, str | None]] = {
    "plain": ("paper V-A, no update", False, False, None),
    "update": ("paper V-A + ℓ_c2 update", False, True, None),
    "robust": ("adaptive + touchdown re-plan + error band", True, "touchdown", "auto"),
}


def fpt_interval(jumps: int, failures: int, level: float = 0.95) -> tuple[float, float, float]:
    """Mean jumps to failure with its interval, failures taken as a Poisson process in jumps (censored runs count).

    (estimate, low, high): jumps / failures with the chi-square interval of a Poisson rate; with no
    failure the estimate is inf and the interval [jumps / 3.0, inf] (2 jumps / χ²₀.₉₅(2): the 95 % one-sided bound).
    """
    from scipy import stats

    a = 1.0 - level
    if failures == 0:
        return math.inf, 2.0 * jumps / stats.chi2.ppf(1 - a, 2), math.inf
    lo = 2.0 * jumps / stats.chi2.ppf(1 - a / 2, 2 * failures + 2)
    hi = 2.0 * jumps / stats.chi2.ppf(a / 2, 2 * failures)
    return jumps / failures, lo, hi


def _plot(res: StudyResult):
    fig, axs = figure(2, 2, width=13, height=8)
    t = res.tables["terrain"]
    f = res.tables["fig20_update"]
    ax = axs[0, 0]
    ax.step(t["x"], t["h"], where="post", color="g", label="terrain")
    ax.step(t["x"], t["h_est"], where="post", color="g", ls=":", label="estimate")
    ax.plot(f["apex_x"], f["apex_y"], "b.:", label="apex")
    ax.plot(f["foot_x"], f["ground"], "rx", label="foot")
    ax.set_xlim(0, max(f["apex_x"]) + 1 if len(f["apex_x"]) else 10)
    ax.set_title("Fig. 20(a): trajectory (with the ℓ_c2 update)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axs[0, 1]
    ax.bar(f["jump"] - 0.2, f["PE_y"], width=0.4, color="tab:red", label="PE_y")
    ax.bar(f["jump"] + 0.2, f["PE_xd"], width=0.4, color="tab:blue", label="PE_ẋ")
    ax.set_title("Fig. 20(b): percentage errors per jump [%] (with update)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axs[1, 0]
    g = res.tables["fig20_plain"]
    r = res.tables["fig20_robust"]
    ax.semilogy(g["jump"], np.maximum(g["J"], 1e-4), "ko-", ms=3, label="without update")
    ax.semilogy(f["jump"], np.maximum(f["J"], 1e-4), "gs-", ms=3, label="with ℓ_c2 update")
    ax.semilogy(r["jump"], np.maximum(r["J"], 1e-4), "m^-", ms=3, label="robust (beyond the paper)")
    ax.set_title("Fig. 20(c): J (eq. 16) per jump [%]", fontsize=9)
    ax.set_xlabel("jump")
    ax.legend(fontsize=7)
    axs[1, 1].axis("off")
    return fig


@register(
    "aslip-rough-terrain", "Rough terrain with faulty height estimates", "Piovan & Byl 2016 Sec. VI-B, Fig. 20", _plot
)
def aslip_rough_terrain(quick: bool = False) -> StudyResult:
    from ...control import AdaptiveApexController, ApexController, run_jumps

    p = AslipParams()
    plant = AslipExactMap(p, saturation=True)
    pm = AslipApproxMap(p, method="improved")
    n_jumps = 15 if quick else 40
    seeds = [SEED] if quick else [SEED + i for i in range(8)]
    res = StudyResult(
        "aslip-rough-terrain",
        params=params_dict(p),
        seed=SEED,
        config=dict(
            target=list(TARGET),
            heights=list(HEIGHTS),
            widths=list(WIDTHS),
            estimate_error=EST_ERROR,
            jumps=n_jumps,
            terrains=len(seeds),
            planner="improved approximate map, solver='lm'",
            controllers={k: v[0] for k, v in RUNS.items()},
            plant="exact map with actuator saturation",
        ),
    )
    means: dict[str, list[float]] = {k: [] for k in RUNS}
    pes: dict[str, list[Any]] = {k: [] for k in RUNS}
    fails: dict[str, Counter[str]] = {k: Counter() for k in RUNS}
    risers = {k: 0 for k in RUNS}
    for k, sd in enumerate(seeds):
        terr = rough(2.5 * n_jumps + 10, seed=sd, width=WIDTHS, heights=HEIGHTS, start=1.0)
        est = terr.perturbed(EST_ERROR, seed=sd + 1)
        for name, (_, adaptive, upd, band) in RUNS.items():
            log = run_jumps(
                plant,
                (AdaptiveApexController if adaptive else ApexController)(pm, solver="lm"),
                (0.0, TARGET[0], TARGET[1]),
                TARGET,
                n_jumps,
                terrain=terr,
                estimate=est,
                stance_update=upd,
                band=band,
            )
            n = len(log.cost)
            if n < n_jumps:
                fails[name][log.status[-1].name] += 1
            means[name] += list(log.cost)
            risers[name] += log.risers
            pe_y = 100 * np.abs(log.apex[1 : n + 1, 1] - log.ground[:n] - TARGET[0]) / TARGET[0]
            pe_x = 100 * np.abs(log.apex[1 : n + 1, 2] - TARGET[1]) / TARGET[1]
            pes[name] += list(np.maximum(pe_y, pe_x))
            if k == 0:
                res.tables[f"fig20_{name}"] = dict(
                    jump=np.arange(1, n + 1),
                    PE_y=pe_y,
                    PE_xd=pe_x,
                    J=log.cost,
                    foot_x=log.foot_x[:n],
                    ground=log.ground[:n],
                    ground_plan=log.ground_plan[:n],
                    apex_x=log.apex[1 : n + 1, 0],
                    apex_y=log.apex[1 : n + 1, 1],
                )
                dh = np.abs(np.diff(np.concatenate([[0.0], log.ground[:n]])))
                res.extras["first_terrain"] = dict(
                    max_landing_height=float(np.max(np.abs(log.ground[:n]))),
                    max_height_change=float(dh.max()) if n else None,
                )
            if k == 0 and name == "plain":
                xs = np.concatenate([[0.0], terr.edges])
                res.tables["terrain"] = dict(x=xs, h=terr.height(xs), h_est=est.height(xs))
    for name in RUNS:
        res.extras[f"{name}_failures"] = dict(fails[name])
        res.extras[f"{name}_riser_landings"] = risers[name]
    # mean first-passage time to failure on these terrains: jumps per failure over every run (a run stops at its
    # failure; the others are censored at n_jumps)
    fpt_text = []
    for name in RUNS:
        n_f = sum(fails[name].values())
        n_j = len(means[name]) + n_f  # the completed jumps and the failed ones
        est_, lo, hi = fpt_interval(n_j, n_f)
        res.extras[f"{name}_mfpt"] = dict(jumps=n_j, failures=n_f, estimate=est_, low=lo, high=hi)
        fpt_text.append(
            f"{name}: {est_:.0f} [{lo:.0f}, {hi:.0f}]"
            if n_f
            else f"{name}: no failure in {n_j} jumps (>= {lo:.0f} at 95 %)"
        )
    res.ours_only(
        "mean first-passage time to failure on these terrains [jumps] (95 % interval)",
        "; ".join(fpt_text),
        f"{len(seeds)} terrain(s) x {n_jumps} jumps per controller; failures taken as a Poisson process in jumps "
        "(chi-square interval), runs stopped at their failure; " + ", ".join(f"{k} = {v[0]}" for k, v in RUNS.items()),
    )
    ft = res.extras["first_terrain"]
    mh, mc = ft["max_landing_height"], ft["max_height_change"]
    # not a verdict: the heights are drawn from the bounds we chose to match Fig. 20, so they cannot differ
    res.ours_only(
        "terrain: largest landing height, largest height change between landings [m]",
        f"{mh:.2f}, {mc:.2f} (first terrain)" if mc is not None else "no landing",
        f"set by our generator: blocks U{WIDTHS} m wide, heights U{HEIGHTS} m, chosen to give Fig. 20's extremes "
        "(the paper's generator is not given)",
        paper="0.26, 0.46 (Fig. 20)",
    )
    u = res.tables["fig20_update"]
    done = len(u["PE_y"]) > 0
    res.check(
        "PE_y, PE_ẋ per jump, with the ℓ_c2 update (first terrain) [%]",
        "both <= 4, PE_ẋ > PE_y on average",
        f"max {np.max(u['PE_y']):.2f}, {np.max(u['PE_xd']):.2f}; mean {np.mean(u['PE_y']):.2f}, "
        f"{np.mean(u['PE_xd']):.2f}"
        if done
        else "no jump completed",
        holds=bool(
            done and max(np.max(u["PE_y"]), np.max(u["PE_xd"])) <= 4.0 and np.mean(u["PE_xd"]) > np.mean(u["PE_y"])
        ),
        criterion="every PE <= 4 % and mean PE_ẋ > mean PE_y",
        why_not=(
            "no jump completed"
            if not done
            else "the bound holds but mean PE_ẋ <= mean PE_y: the terrain is not the paper's (first row)"
            if max(np.max(u["PE_y"]), np.max(u["PE_xd"])) <= 4.0
            else "some jump's PE exceeds 4 %"
        ),
        note=f"height estimates off by U(±{EST_ERROR}) m per block",
    )
    check_update_gain(res, np.asarray(means["plain"]), np.asarray(means["update"]), len(seeds), fails)
    jr = float(np.mean(means["robust"])) if means["robust"] else float("nan")
    res.ours_only(
        "mean J (eq. 16) per jump [%], robust controller (beyond the paper)",
        f"{jr:.2f} over {len(means['robust'])} jumps (without / with the paper's update: "
        f"{np.mean(means['plain']):.2f} / {np.mean(means['update']):.2f})",
        "V-B learning on the executed control, the touchdown re-plan of ℓ_c1 and ℓ_c2 and the estimate's error band "
        f"(±{EST_ERROR} m); failures {dict(fails['robust']) or 'none'}",
    )
    res.decisions += [
        f"Rough terrain: blocks U{WIDTHS} m wide with heights U{HEIGHTS} m (flat before x = 1 m); the estimate "
        f"is the terrain with every block off by U(±{EST_ERROR}) m (Fig. 20's estimate error is not given).",
        "The controller plans on the estimate's landing height, the plant lands on the true terrain (first "
        "touchdown of the fall); the target is 1.5 m above the ground of each jump and 2 m/s.",
        "A foot that meets a block's riser touches down on the riser's face (point foot), the jump's ground being "
        "the contact height there (slipkit.terrain); such landings are counted in extras.",
    ]
    return res
