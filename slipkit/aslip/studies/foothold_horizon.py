"""aslip-foothold-horizon: foothold error and planning time vs horizon N (Sec. V-C, eq. 19, Figs. 16-17)."""

from __future__ import annotations

import math
import os
import time
from collections import Counter
from typing import Any

import numpy as np

from ...plotting import figure
from ...studies.base import Interval, StudyResult, mean_interval, register
from ..maps import AslipApproxMap, AslipExactMap
from ..params import AslipParams
from .helpers import DEG, SEED, params_dict

#: the start apex of every foothold run (Fig. 17 does not give it) and the desired apex height (Fig. 21's)
START = (0.0, 1.4, 1.0)
Y_DES = 1.4

#: an error or time the paper prints counts as reproduced when ours is at most this much larger
ERROR_BAND = 0.25


#: jumps per (map, N) of the full run: the paper's 10,000 (Sec. V-C), and of the numeric (exact-map) planner
FULL_JUMPS = 10000
FULL_JUMPS_EXACT = 1000


def diff_interval(a: Any, b: Any, level: float = 0.95) -> Interval:
    """mean(b) - mean(a) with its Welch confidence interval (two independent samples; NaNs dropped).

    With fewer than two samples on either side the interval is unbounded: nothing can be decided.

    Parameters
    ----------
    a, b : array_like
        The two samples.
    level : float
        Two-sided confidence level in (0, 1).
    """
    from scipy import stats

    x, y = (np.asarray(v, dtype=float).ravel() for v in (a, b))
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    n = min(x.size, y.size)
    if n == 0:
        return Interval(float("nan"), -math.inf, math.inf, 0, level)
    d = float(y.mean() - x.mean())
    if n < 2:
        return Interval(d, -math.inf, math.inf, n, level)
    vx, vy = float(x.var(ddof=1)) / x.size, float(y.var(ddof=1)) / y.size
    se = math.sqrt(vx + vy)
    if se == 0.0:
        return Interval(d, d, d, n, level)
    dof = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    half = float(stats.t.ppf(0.5 + level / 2, dof)) * se
    return Interval(d, d - half, d + half, n, level)


def check_exact_n2(res: StudyResult, errors: np.ndarray, note: str = "") -> None:
    """The exact-map planner's N = 2 row: its mean error (95 % interval) against the paper's 3.64 cm + the band.

    Parameters
    ----------
    res : StudyResult
        Where the row goes.
    errors : array
        Per-jump foothold errors [m] of the exact-map planner at N = 2.
    note : str
        How many jumps were run and why (prepended to the row's note).
    """
    iv = mean_interval(100 * np.asarray(errors, float))
    bound = 3.64 * (1 + ERROR_BAND)
    res.check_interval(
        "mean foothold error, numeric (exact-map) planner, N = 2 [cm]",
        "3.64 (10,000 jumps)",
        f"{iv.text('.2f')}" if iv.n else "no jump was run",
        interval=iv,
        at_most=bound,
        criterion=f"ours <= the paper's + {ERROR_BAND:.0%}",
        why_not=f"a larger error: the whole interval lies above {bound:.4g} cm" if iv.n >= 2 else "",
        note=note + "the exact-map planner rolls out the exact map's compiled stride; it plans on the plant's own "
        "model, so its error is the horizon's alone",
    )


def check_horizons(
    res: StudyResult, improved: dict[int, np.ndarray], paper6: np.ndarray, size_note: str = ""
) -> tuple[int, float]:
    """The approximate planner's rows: N = 6 against the paper's 0.45 cm (95 % interval), and the error vs N.

    Parameters
    ----------
    res : StudyResult
        Where the rows go.
    improved : dict
        Per-jump foothold errors [m] of the improved-map planner by horizon N (must hold N = 6).
    paper6 : array
        Per-jump errors [m] of the faithful (paper) map's planner at N = 6 (shown beside).
    size_note : str
        How many jumps were run, and why (note of the N = 6 row).

    Returns
    -------
    (N, error [m])
        The best horizon and its mean error.
    """
    means = {N: float(np.mean(e)) for N, e in improved.items() if len(e)}
    best = min(means.items(), key=lambda v: v[1]) if means else (6, float("nan"))
    iv = mean_interval(100 * np.asarray(improved[6], float))
    bound = 0.45 * (1 + ERROR_BAND)
    if best[0] != 6:
        why = f"N = 6 is past this planner's best horizon (N = {best[0]}: {100 * best[1]:.3f} cm, next row)"
    else:
        why = f"N = 6 is this planner's best horizon, and its error is still above {bound:.4g} cm"
    pa = f"{100 * np.mean(paper6):.2f}" if len(paper6) else "n/a"
    res.check_interval(
        "mean foothold error, approximate planner, N = 6 [cm]",
        "0.45 (10,000 jumps)",
        f"improved {iv.text('.3f')}; paper {pa} over {len(paper6)} jumps",
        interval=iv,
        at_most=bound,
        criterion=f"improved map's error <= the paper's + {ERROR_BAND:.0%}",
        why_not=why,
        note=size_note + "the faithful (paper) map's 10-20 % low-speed ẋ errors compound over the horizon "
        "(see docs/paper-notes.md); the interval takes the jumps as independent",
    )
    Ns = sorted(means)
    by_n = [means[N] for N in Ns]
    ours = ", ".join(f"N={N}: {100 * e:.3f}" for N, e in zip(Ns, by_n)) + f" cm; best N = {best[0]}"
    criterion = "the mean error never grows with N (each step's change of the mean <= 0)"
    if len(Ns) < 2:
        res.undecided(
            "error vs horizon, improved map",
            "decreases with N (Figs. 16-17)",
            ours,
            criterion=criterion,
            why="fewer than two horizons completed a jump",
        )
        return best
    # the change of the mean error from each horizon to the next, in cm, with its Welch interval
    steps = [
        (a, b, diff_interval(100 * np.asarray(improved[a]), 100 * np.asarray(improved[b]))) for a, b in zip(Ns, Ns[1:])
    ]
    grows = [(a, b, iv) for a, b, iv in steps if iv.low > 0.0]
    open_ = [(a, b, iv) for a, b, iv in steps if iv.low <= 0.0 < iv.high]
    why_h = ""
    if grows:
        why_h = "it grows at " + "; ".join(
            f"N = {a} → {b}: {100 * means[a]:.3f} → {100 * means[b]:.3f} cm (change {iv.text('+.3f')})"
            for a, b, iv in grows
        )
        if all(a >= best[0] for a, *_ in grows):
            why_h += (
                f" (only beyond the best N = {best[0]}: eq. (19) trades the first jump's foothold, the only one "
                "executed, against the heights and footholds of later jumps)"
            )
    note = ""
    if open_ and not grows:
        note = "equal within the sample at " + ", ".join(f"N = {a} → {b}" for a, b, _ in open_)
    res.check_interval(
        "error vs horizon, improved map",
        "decreases with N (Figs. 16-17)",
        ours,
        interval=[iv for _, _, iv in steps],
        at_most=0.0,
        criterion=criterion,
        why_not=why_h,
        note=note,
    )
    return best


def desired_footholds(start, n, rng, lo, hi, ell0=1.0, g=9.81):
    """n desired footholds: the first where ``start`` lands with θ_TD = 100° (reachable), then spacings U(lo, hi)."""
    x, y, dx = start
    f0 = x + dx * math.sqrt(2.0 * (y - ell0 * math.sin(100 * DEG)) / g) - ell0 * math.cos(100 * DEG)
    return f0 + np.concatenate([[0.0], np.cumsum(rng.uniform(lo, hi, n - 1))])


def foothold_segments(plant, planner, n_jumps, seg, rng, lo, hi, terrain=None, y_des=Y_DES):
    """``n_jumps`` jumps in segments of ``seg`` (fresh footholds and start each segment; a failed jump ends its
    segment).  Returns (errors [m], plan times [s], Counter of failure statuses, the first segment's log)."""
    from ...control import run_footholds

    errs, times, first = [], [], None
    fails: Counter[str] = Counter()
    done = 0
    while done < n_jumps:
        k = min(seg, n_jumps - done)
        F = desired_footholds(START, k + planner.horizon + 3, rng, lo, hi)
        log = run_footholds(plant, planner, START, F, y_des, k, terrain)
        first = first or log
        errs += list(log.error)
        times += list(log.plan_time)
        if len(log.error) < k:
            fails[log.status[-1].name] += 1
            done += len(log.error) + 1
        else:
            done += k
    return np.array(errs), np.array(times), fails, first


def _plot(res: StudyResult):
    fig, axs = figure(1, 3, width=15, height=4.2)
    t = res.tables["fig17"]
    Ns = np.unique(t["N"])
    for k, (meth, c) in enumerate((("exact", "tab:blue"), ("paper", "tab:orange"), ("improved", "tab:green"))):
        sel = np.asarray(t["map"]) == meth
        if not sel.any():
            continue
        N = np.asarray(t["N"])[sel]
        axs[0].bar(N + (k - 1) * 0.27, np.asarray(t["mean_error_cm"])[sel], width=0.27, color=c, label=meth)
        axs[1].bar(N + (k - 1) * 0.27, 1e3 * np.asarray(t["mean_plan_time_s"])[sel], width=0.27, color=c, label=meth)
    axs[0].set_yscale("log")
    axs[0].set_xlabel("horizon N")
    axs[0].set_ylabel("mean foothold error [cm]")
    axs[0].set_xticks(Ns)
    axs[0].legend(fontsize=8)
    axs[0].set_title("Fig. 17(a)", fontsize=9)
    axs[1].set_yscale("log")
    axs[1].axhline(50, color="k", ls=":", lw=0.8)
    axs[1].set_xlabel("horizon N")
    axs[1].set_ylabel("mean planning time [ms] (paper 50 ms dotted)")
    axs[1].set_title("Fig. 17(b)", fontsize=9)
    f = res.tables["fig16"]
    j = np.asarray(f["jump"])
    axs[2].bar(j - 0.2, np.asarray(f["N3_error_cm"]), width=0.4, color="tab:green", label="N = 3")
    axs[2].bar(j + 0.2, np.asarray(f["N5_error_cm"]), width=0.4, color="k", label="N = 5")
    axs[2].set_xlabel("jump")
    axs[2].set_ylabel("foothold error [cm]")
    axs[2].set_title("Fig. 16 (improved planning map)", fontsize=9)
    axs[2].legend(fontsize=8)
    return fig


def _run(job: tuple[str, int, int, int, int]) -> tuple[np.ndarray, np.ndarray, dict[str, int], float]:
    """One (map, N) run of the study: ``job`` = (map, N, jumps, segment, seed) -> (errors, plan times, failures, wall).

    A module-level function of plain arguments, so a worker process can run it; the result depends only
    on ``job`` (the seed fixes the footholds), never on which process ran it.
    """
    from ...control import FootholdPlanner

    meth, N, n, seg, seed = job
    t0 = time.perf_counter()
    p = AslipParams()
    plant = AslipExactMap(p, saturation=True)
    pm = AslipExactMap(p, saturation=True, track_work=False) if meth == "exact" else AslipApproxMap(p, method=meth)
    pl = FootholdPlanner(pm, horizon=N)
    e, t, fails, _ = foothold_segments(plant, pl, n, SEGMENT, np.random.default_rng(seed), 0.3, 1.0)
    return e, t, dict(fails), time.perf_counter() - t0


#: jumps per segment (fresh footholds and start)
SEGMENT = 100


def _workers(n_jobs: int, quick: bool) -> int:
    """Processes for the (map, N) runs: one in quick mode, else up to two (the reproduce machine's cores)."""
    if quick or n_jobs < 2:
        return 1
    return max(1, min(2, os.cpu_count() or 1, n_jobs))


def _run_all(jobs: list[tuple[str, int, int, int, int]], workers: int) -> list[Any]:
    """The runs' results in the order of ``jobs``, on ``workers`` processes (spawned: numba's threads do not fork)."""
    if workers <= 1:
        return [_run(j) for j in jobs]
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    # the longest runs first, so the two processes finish together
    order = sorted(range(len(jobs)), key=lambda k: -(jobs[k][2] * (40 if jobs[k][0] == "exact" else jobs[k][1] ** 2)))
    out: list[Any] = [None] * len(jobs)
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as ex:
        futs = {k: ex.submit(_run, jobs[k]) for k in order}
        for k, f in futs.items():
            out[k] = f.result()
    return out


@register(
    "aslip-foothold-horizon",
    "Foothold planning: error and planning time vs horizon",
    "Piovan & Byl 2016 Sec. V-C, eq. (19), Figs. 16-17",
    _plot,
)
def aslip_foothold_horizon(quick: bool = False, paper_size: bool = False) -> StudyResult:
    """Figs. 16-17: per (map, N) the foothold error and planning time; full mode is the paper's 10,000 jumps."""
    from ...control import FootholdPlanner

    t_start = time.perf_counter()
    p = AslipParams()
    plant = AslipExactMap(p, saturation=True)
    horizons = (1, 2, 3, 4, 5, 6)
    # full mode (and --paper-size, the same): the paper's 10,000 jumps per approximate map and N, and 1,000 for
    # the numeric (exact-map) planner at N = 1 and 2 (the paper runs it at N = 2 only: a larger N does not fit
    # its 0.5 s stride); quick mode a few jumps, whose verdicts the intervals leave open
    if quick:
        n_jumps = {"improved": 20, "paper": 20}
        exact_cfg = {2: 4}
    else:
        n_jumps = {"improved": FULL_JUMPS, "paper": FULL_JUMPS}
        exact_cfg = {1: FULL_JUMPS_EXACT, 2: FULL_JUMPS_EXACT}
    jobs = [(meth, N, n_jumps[meth], SEGMENT, SEED + N) for meth in ("paper", "improved") for N in horizons]
    jobs += [("exact", N, n, SEGMENT, SEED + N) for N, n in exact_cfg.items()]
    workers = _workers(len(jobs), quick)
    res = StudyResult(
        "aslip-foothold-horizon",
        params=params_dict(p),
        seed=SEED,
        config=dict(
            terrain="flat",
            spacing_ell0=[0.3, 1.0],
            start=list(START),
            y_des=Y_DES,
            w_y=0.8,
            w_xd=1.0,
            skip=False,
            horizons=list(horizons),
            jumps_per_N=n_jumps,
            jumps_exact_planner=exact_cfg,
            segment=SEGMENT,
            plant="exact map with actuator saturation",
            paper_size=paper_size,
            first_foothold="where the start apex lands with θ_TD = 100°",
            planner_lm=dict(FootholdPlanner.DEFAULT_LM._asdict()),
            processes=workers,
        ),
    )
    rows: dict[str, list[Any]] = dict(
        map=[],
        N=[],
        jumps=[],
        mean_error_cm=[],
        mean_error_low_cm=[],
        mean_error_high_cm=[],
        median_error_cm=[],
        mean_plan_time_s=[],
        median_plan_time_s=[],
        failed_segments=[],
        wall_s=[],
    )
    summary = {}
    for (meth, N, *_), (e, t, fails, wall) in zip(jobs, _run_all(jobs, workers)):
        summary[(meth, N)] = (e, t, fails, wall)
    for (meth, N), (e, t, fails, wall) in sorted(summary.items(), key=lambda kv: (kv[0][0] != "exact", kv[0])):
        iv = mean_interval(100 * np.asarray(e, float))
        rows["map"].append(meth)
        rows["N"].append(N)
        rows["jumps"].append(len(e))
        rows["mean_error_cm"].append(iv.estimate)
        rows["mean_error_low_cm"].append(iv.low)
        rows["mean_error_high_cm"].append(iv.high)
        rows["median_error_cm"].append(100 * float(np.median(e)) if len(e) else float("nan"))
        rows["mean_plan_time_s"].append(float(np.mean(t)) if len(t) else float("nan"))
        rows["median_plan_time_s"].append(float(np.median(t)) if len(t) else float("nan"))
        rows["failed_segments"].append(sum(fails.values()))
        rows["wall_s"].append(wall)
        res.extras[f"failures_{meth}_N{N}"] = dict(fails)
    res.tables["fig17"] = {k: np.array(v) for k, v in rows.items()}
    # Fig. 16: per-jump errors over one 100-jump segment (20 in quick mode), improved map, N = 3 and 5
    n16 = 20 if quick else 100
    f16 = {}
    for N in (3, 5):
        pl = FootholdPlanner(AslipApproxMap(p, method="improved"), horizon=N)
        e, _, fails, _ = foothold_segments(plant, pl, n16, n16, np.random.default_rng(SEED), 0.3, 1.0)
        f16[N] = np.pad(100 * e, (0, n16 - len(e)), constant_values=np.nan)
    res.tables["fig16"] = dict(jump=np.arange(1, n16 + 1), N3_error_cm=f16[3], N5_error_cm=f16[5])
    ex2 = summary.get(("exact", 2))
    im6, pa6 = summary[("improved", 6)], summary[("paper", 6)]
    n_ex2 = len(ex2[0]) if ex2 is not None else 0
    at_paper = n_jumps["improved"] >= 10000 and n_jumps["paper"] >= 10000
    check_exact_n2(
        res,
        ex2[0] if ex2 is not None else np.zeros(0),
        f"{n_ex2:,} jumps (the paper ran 10,000{'; a quick run' if quick else ''}); ",
    )
    size_note = f"{n_jumps['improved']:,} / {n_jumps['paper']:,} jumps per N on the improved / paper map" + (
        " (the paper's size); " if at_paper else " (a quick run; the full run has the paper's 10,000); "
    )
    check_horizons(res, {N: summary[("improved", N)][0] for N in horizons}, pa6[0], size_note)
    # planning time per jump: the mean, with its interval, against the paper's budget
    budget = 50 * (1 + ERROR_BAND)
    iv6 = mean_interval(1e3 * np.asarray(im6[1], float))
    res.check_interval(
        "mean planning time per jump, approximate (improved) planner, N = 6 [ms]",
        "≈ 50",
        f"{iv6.text('.2f')}; median {1e3 * float(np.median(im6[1])):.2f}" if iv6.n else "no jump was run",
        interval=iv6,
        at_most=budget,
        criterion=f"<= 50 ms + {ERROR_BAND:.0%}",
        why_not=f"slower planning on this machine: the whole interval lies above {budget:.4g} ms",
        note=f"{workers} process(es) on a {os.cpu_count()}-core machine; the compiled least squares with "
        "prefix-sharing rollouts (one call = costs and Jacobian)",
    )
    t2 = 1e3 * np.asarray(ex2[1], float) if ex2 is not None else np.zeros(0)
    iv2 = mean_interval(t2)
    res.check_interval(
        "mean planning time per jump, numeric (exact-map) planner, N = 2 [ms]",
        "numeric only N = 2 fits t << 0.5 s",
        f"{iv2.text('.1f')}; median {float(np.median(t2)):.1f}" if iv2.n else "no jump was run",
        interval=iv2,
        at_most=500.0,
        criterion="< 500 ms (the stride the plan must fit in)",
        why_not="slower planning on this machine: the whole interval lies above 500 ms",
        note="the exact map's compiled stride rolled out jump by jump",
    )
    fails_tot = {k: sum(v[2].values()) for k, v in summary.items()}
    res.ours_only(
        "failed segments (a jump failed on the plant), by map and N",
        ", ".join(f"{m} N={n}: {c}" for (m, n), c in sorted(fails_tot.items()) if c) or "none",
        "statuses in extras; a failure ends a 100-jump segment, the next starts afresh",
    )
    res.extras["wall_s"] = time.perf_counter() - t_start
    res.extras["runs_cpu_s"] = float(sum(v[3] for v in summary.values()))
    res.decisions += [
        "Fig. 17's set-up is not given: start apex (0, 1.4 m, 1.0 m/s), y_des = 1.4 m (Fig. 21's value), "
        "w_y = 0.8, w_ẋ = 1 (Fig. 21's), no skipping (each jump aims at the next foothold); the first desired "
        "foothold is where the start apex lands with θ_TD = 100°, then spacings U(0.3, 1.0) ℓ0.",
        "Runs are 100-jump segments with fresh footholds; a failed jump ends its segment and is counted by status. "
        f"This run: {n_jumps['improved']:,} jumps per N on the improved map, {n_jumps['paper']:,} on the paper map, "
        + ", ".join(f"{n:,} for the exact-map planner at N = {N}" for N, n in exact_cfg.items())
        + (" (the paper's 10,000 per approximate map and N; --paper-size is the same run)." if at_paper else "."),
        "Optimiser: projected Levenberg–Marquardt on eq. (19) with a forward-difference Jacobian, receding "
        "horizon, shifted warm start (a shifted plan failing at a later jump is repaired greedily from there); "
        "cold starts from a greedy sequence and a constant-control scan.",
        "Every verdict is decided on a 95 % confidence interval of a mean (the jumps taken as independent); the "
        "trend in N on the intervals of the change of the mean from each N to the next (Welch).",
    ]
    return res
