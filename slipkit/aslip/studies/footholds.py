"""aslip-footholds: landing on feasible footholds on uneven terrain, skipping allowed (Sec. VI-C, Fig. 21)."""

from __future__ import annotations

from collections import Counter

import numpy as np

from ...plotting import figure
from ...studies.base import StudyResult, mean_interval, register
from ...terrain import rough
from ..maps import AslipApproxMap, AslipExactMap
from ..params import AslipParams
from .foothold_horizon import desired_footholds
from .helpers import SEED, params_dict

START = (0.0, 1.4, 1.2)
Y_DES = 1.4
N = 4
HEIGHTS = (0.0, 0.2)
WIDTHS = (1.0, 2.5)


def _plot(res: StudyResult):
    fig, axs = figure(2, 1, width=13, height=8)
    t = res.tables["terrain"]
    f = res.tables["fig21"]
    ax = axs[0]
    ax.step(t["x"], t["h"], where="post", color="g", label="terrain")
    d = res.tables["desired"]
    ax.plot(d["x"], d["h"], "o", mfc="w", mec="k", label="desired footholds")
    ax.plot(f["foot_x"], f["ground"], "rx", label="actual foothold")
    ax.plot(f["apex_x"], f["apex_y"], "b.:", label="apex")
    ax.set_xlim(0, max(f["apex_x"]) + 1 if len(f["apex_x"]) else 10)
    ax.legend(fontsize=7)
    ax.set_title("Fig. 21(a)", fontsize=9)
    ax = axs[1]
    j = np.asarray(f["jump"])
    ax.bar(j - 0.27, 100 * np.asarray(f["error"]), width=0.27, color="tab:red", label="foothold error [cm]")
    ax.bar(j, f["xdot"], width=0.27, color="goldenrod", label="ẋ [m/s]")
    ax.bar(j + 0.27, f["y_rel"], width=0.27, color="tab:green", label="apex above terrain [m]")
    ax.axhline(Y_DES, color="b", ls=":", lw=0.8)
    ax.set_xlabel("step")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 21(b)", fontsize=9)
    return fig


@register(
    "aslip-footholds", "Hopping on feasible footholds on uneven terrain", "Piovan & Byl 2016 Sec. VI-C, Fig. 21", _plot
)
def aslip_footholds(quick: bool = False) -> StudyResult:
    from ...control import FootholdPlanner, run_footholds

    p = AslipParams()
    plant = AslipExactMap(p, saturation=True)
    n_steps = 20 if quick else 50
    seeds = [SEED] if quick else [SEED + i for i in range(6)]
    res = StudyResult(
        "aslip-footholds",
        params=params_dict(p),
        seed=SEED,
        config=dict(
            spacing_m=[0.6, 1.2],
            w_y=0.8,
            w_xd=1.0,
            horizon=N,
            steps=n_steps,
            skip=True,
            y_des=Y_DES,
            start=list(START),
            terrain_heights=list(HEIGHTS),
            terrain_widths=list(WIDTHS),
            terrains=len(seeds),
            planner="FootholdPlanner(improved approximate map), knows the terrain",
            plant="exact map with actuator saturation",
        ),
    )
    errs: list[np.ndarray] = []
    y_rels: list[np.ndarray] = []
    times: list[float] = []
    fails: Counter[str] = Counter()
    skipped = 0
    for k, sd in enumerate(seeds):
        rng = np.random.default_rng(sd)
        terr = rough(1.3 * n_steps + 10, seed=sd, width=WIDTHS, heights=HEIGHTS, start=1.5)
        F = desired_footholds(START, 2 * n_steps + 10, rng, 0.6, 1.2)
        pl = FootholdPlanner(AslipApproxMap(p, method="improved"), horizon=N, w_y=0.8, w_xd=1.0, skip=True)
        log = run_footholds(plant, pl, START, F, Y_DES, n_steps, terr)
        n = len(log.error)
        if n < n_steps:
            fails[log.status[-1].name] += 1
        errs.append(log.error)
        y_rels.append(log.apex[1 : n + 1, 1] - log.ground)
        times += list(log.plan_time)
        skipped += int(np.sum(np.diff(np.concatenate([[-1], log.aimed])) - 1))
        if k == 0:
            res.tables["fig21"] = dict(
                jump=np.arange(1, n + 1),
                foot_x=log.foot_x,
                ground=log.ground,
                error=log.error,
                aimed=log.aimed,
                xdot=log.apex[1 : n + 1, 2],
                y_rel=log.apex[1 : n + 1, 1] - log.ground,
                apex_x=log.apex[1 : n + 1, 0],
                apex_y=log.apex[1 : n + 1, 1],
            )
            xs = np.concatenate([[0.0], terr.edges])
            res.tables["terrain"] = dict(x=xs, h=terr.height(xs))
            upto = F[F <= (log.foot_x[-1] if n else F[0]) + 1.5]
            res.tables["desired"] = dict(x=upto, h=terr.height(upto))
            first = log
    e0 = errs[0]
    allerr = np.concatenate(errs)
    res.extras.update(failures=dict(fails), skipped_footholds=skipped, median_plan_time_s=float(np.median(times)))
    iv_e = mean_interval(100 * np.asarray(allerr, float))
    res.check_interval(
        f"mean foothold error over {n_steps} steps, N = 4, skipping allowed [cm]",
        "2.05",
        f"{100 * np.mean(e0):.2f} (first terrain, {len(e0)} steps); {iv_e.text('.2f')} over {len(seeds)} terrain(s)",
        interval=iv_e,
        at_most=2.05 * 1.25,
        criterion="ours (all terrains) <= the paper's + 25 % (steps taken as independent)",
        why_not=f"larger foothold errors: the whole interval lies above {2.05 * 1.25:.4g} cm",
        note=f"{skipped} desired footholds skipped; failed runs: {dict(fails) or 'none'}; median planning time "
        f"{1e3 * np.median(times):.1f} ms (paper's budget 0.05 s)",
    )
    y_rel = np.concatenate(y_rels)
    iv_y = mean_interval(y_rel)
    lo_y, hi_y = 0.95 * Y_DES, 1.05 * Y_DES
    side = "below" if iv_y.estimate < Y_DES else "above"
    res.check_interval(
        "mean apex height above the terrain [m]",
        f"≈ y_des = {Y_DES}",
        f"{iv_y.text('.3f')}, range [{np.min(y_rel):.3f}, {np.max(y_rel):.3f}] over {len(seeds)} terrain(s)"
        if len(y_rel)
        else "-",
        interval=iv_y,
        at_least=lo_y,
        at_most=hi_y,
        criterion="mean within 5 % of y_des (apexes taken as independent)",
        why_not=f"the whole interval lies {side} [{lo_y:.3f}, {hi_y:.3f}] m: the height is traded against "
        "the foothold error",
        note="w_y = 0.8 trades height against foothold error",
    )
    res.decisions += [
        f"Uneven terrain: blocks U{WIDTHS} m wide, heights U{HEIGHTS} m (not given); desired footholds from where "
        "the start apex lands with θ_TD = 100°, spacings U(0.6, 1.2) m; the planner knows the terrain.",
        "Skipping: a jump's error is the distance to the nearest desired foothold after the one the previous jump "
        "aimed at (footholds are never revisited).",
    ]
    del first
    return res
