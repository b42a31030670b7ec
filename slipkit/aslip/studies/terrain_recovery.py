"""aslip-terrain-recovery: recovery from unexpected terrain steps, with and without the in-stance update
(Sec. VI-A, Figs. 18-19)."""

from __future__ import annotations

from collections import Counter

import numpy as np

from ...plotting import figure
from ...studies.base import StudyResult, register
from ..maps import AslipApproxMap, AslipExactMap
from ..params import AslipParams
from .helpers import SEED, params_dict

STEPS = (-0.5, -0.2, 0.2, 0.5)
MAX_JUMPS = 15
#: controllers of the grid: the paper's (V-A) without and with its in-stance ℓ_c2 update (VI-A), and the library's
#: robust one: V-B learning on the executed control, the touchdown re-plan of (ℓ_c1, ℓ_c2), the error band
VARIANTS = {
    "plain": "paper V-A, no update",
    "update": "paper V-A + ℓ_c2 update (VI-A)",
    "robust": "adaptive + touchdown re-plan + error band",
}
#: (controller class name, stance_update, band) per variant
SETUP: dict[str, tuple[str, bool | str, str | None]] = {
    "plain": ("plain", False, None),
    "update": ("plain", True, None),
    "robust": ("adaptive", "touchdown", "auto"),
}
#: the step's edge, just ahead of the start apex: every first landing is on the new ground (the foot is ahead of
#: the hip for θ_TD >= 90°), and the controller, which plans on the last touchdown ground, does not expect it
EDGE = 1e-6

#: Fig. 18's colour bar tops at 8 jumps
FIG18_WORST = 8
#: the share of the valid cells the robust controller must recover within FIG18_WORST jumps
RECOVER_SHARE = 0.95
#: the control grid (θ_TD x ℓ_c1 x ℓ_c2 over Table I's box) on which a failing cell's first landing is tested
SURVIVAL_GRID = (46, 11, 11)
#: random starts (y, ẋ) in Table I's box with unexpected steps U(STEP_RANGE) [m] (full run; quick: 6)
N_RANDOM = 60
STEP_RANGE = (-0.6, 0.3)


def make_controller(kind: str, pm):
    """A fresh controller of the variant ``kind`` ("plain": ApexController, "adaptive": AdaptiveApexController)."""
    from ...control import AdaptiveApexController, ApexController

    return (AdaptiveApexController if kind == "adaptive" else ApexController)(pm, solver="lm")


def recovery_jumps(cost: np.ndarray, n_planned: int) -> int | None:
    """Jumps until eq. (16) is within 1 % (the first jump with J <= 1 %), None if never (or the run failed first)."""
    hit = np.flatnonzero(cost <= 1.0)
    return int(hit[0]) + 1 if hit.size else None


def fig19_reason(stop: str | None, n_done: int, k: int | None, variant: str) -> str:
    """Why Fig. 19's run missed "within 1 % in 5 jumps", from what the run did.

    Parameters
    ----------
    stop : str or None
        The status that ended the run (None: it ran all its jumps).
    n_done : int
        Jumps completed.
    k : int or None
        Jumps to J <= 1 % (None: never).
    variant : str
        The controller variant (a key of ``VARIANTS``).
    """
    if stop is not None and k is None:
        why = f"jump {n_done + 1} ended in {stop}"
        if stop == "SPRING_BOTTOM_OUT" and variant == "update":
            why += (
                " (landing 0.6 m lower than planned; the ℓ_c2 update cannot help: the bottom-out comes before the "
                "bottom)"
            )
        return why
    if k is None:
        return f"J stays above 1 % over all {n_done} jumps"
    return f"J reaches 1 % only after {k} jumps"


def classify_failure(plant, pm, y: float, dx: float, dh: float, quick: bool = False) -> dict:
    """Why a cell does not recover: outside the capture basin, or a controller's limit, from computed facts.

    1. The first landing (from the apex y m above the old ground onto the new one, Δh lower / higher) on a
       grid of Table I's control box (:data:`SURVIVAL_GRID`), through the viability tools' transition map
       on the plant: no surviving control means no controller could (the start is outside every capture
       basin: the first jump fails whatever is done).
    2. Else a controller that knows the step (the same robust controller, planning on the true terrain) is
       run: recovering within ``FIG18_WORST`` jumps shows the cell inside the capture basin.  The start
       apex is the target, so a memoryless controller blind to the step applies at it one control that
       must both survive the drop (the first jump) and hold the target once back at it on the new ground
       (J <= 1 %); if no surviving control has a planned expected-ground cost <= 1 %, no such controller
       can recover the cell: the missing knowledge ("information").  A surviving control that holds the
       target while the controller misses the cell is a planner defect ("planner").  When the informed
       controller does not recover either, the grid cannot tell ("undetermined").

    Returns a dict: ``verdict`` ("outside", "information", "planner", "undetermined"), ``survivors`` (of the grid),
    ``informed_jumps`` (None if not run / not recovered), ``best_tracking`` [%] (least expected-ground cost
    of a survivor) and ``text``.
    """
    from ...control import run_jumps
    from ...terrain import step
    from ...viability import transition_map

    nt, n1, n2 = (max(6, v // 3) for v in SURVIVAL_GRID) if quick else SURVIVAL_GRID
    lo, hi = (np.asarray(b, dtype=float).reshape(-1) for b in pm.control_bounds())
    grids = dict(
        theta_td=np.linspace(lo[0], hi[0], nt), lc1=np.linspace(lo[1], hi[1], n1), lc2=np.linspace(lo[2], hi[2], n2)
    )
    # the landing as the plant does it: apex (0, y) above the old ground 0, landing on dh
    # a grid needs two nodes per axis: the cell's start and a point 1 µm beside it (its row is read)
    tm = transition_map(
        plant,
        {"y": [y, y + 1e-6], "dx": [dx, dx + 1e-6]},
        grids,
        fixed={"x": 0.0},
        binning="nearest",
        outside="clip",
        step_kwargs=dict(ground=dh),
    )
    alive = np.asarray(tm.status).reshape(4, -1)[0] == 0  # the start node: which controls the plant survives
    n_alive = int(alive.sum())
    out: dict = dict(survivors=n_alive, grid=int(alive.size), informed_jumps=None, best_tracking=None)
    if n_alive == 0:
        out["verdict"] = "outside"
        out["text"] = f"no control of a {nt}x{n1}x{n2} grid of the box survives the first landing: outside the basin"
        return out
    T, L1, L2 = np.meshgrid(grids["theta_td"], grids["lc1"], grids["lc2"], indexing="ij")
    U = np.column_stack([T.ravel(), L1.ravel(), L2.ravel()])[alive]
    b = pm.step_batch(np.tile([0.0, y, dx], (len(U), 1)), U, ground=0.0)
    A = b.values("apex")
    J = np.where(b.ok, 100.0 * np.hypot(A[:, 1] - y, A[:, 2] - dx), np.inf)
    out["best_tracking"] = float(J.min())
    terr = step(EDGE, dh)
    kind, _, _ = SETUP["robust"]
    log = run_jumps(
        plant,
        make_controller(kind, pm),
        (0.0, y, dx),
        (y, dx),
        MAX_JUMPS,
        terrain=terr,
        estimate=terr,
        stance_update="touchdown",
        band=None,
    )
    k = recovery_jumps(log.cost, MAX_JUMPS)
    out["informed_jumps"] = k
    if k is None or k > FIG18_WORST:
        out["verdict"] = "undetermined"
        out["text"] = (
            f"{n_alive} controls survive the landing, but the controller that knows the step does not recover "
            "either: the grid cannot tell whether any controller could"
        )
    elif out["best_tracking"] > 1.0:
        out["verdict"] = "information"
        out["text"] = (
            f"inside the basin (knowing the step, the controller recovers in {k} jumps), but none of the {n_alive} "
            f"controls that survive the landing holds the target on the expected ground (least J "
            f"{out['best_tracking']:.1f} %): no memoryless controller blind to the step can"
        )
    else:
        out["verdict"] = "planner"
        out["text"] = (
            f"a control survives the landing and holds the target on the expected ground (J "
            f"{out['best_tracking']:.2f} %), and knowing the step the controller recovers in {k} jumps: a planner "
            "defect"
        )
    return out


def _plot(res: StudyResult):
    fig, axs = figure(4, 4, width=15, height=13)
    ny, nx = res.extras["shape"]
    g = res.tables["fig18"]
    Y = np.asarray(g["y"]).reshape(ny, nx)
    X = np.asarray(g["dx"]).reshape(ny, nx)
    for r, upd in enumerate(VARIANTS):
        for c, dh in enumerate(STEPS):
            n = np.asarray(g[f"{upd}_{dh:+.1f}"], dtype=float).reshape(ny, nx)
            cs = axs[r, c].pcolormesh(X, Y, n, shading="nearest", cmap="viridis", vmin=1, vmax=MAX_JUMPS)
            axs[r, c].set_title(f"Δh = {dh:+.1f} m, {VARIANTS[upd]}", fontsize=8)
            axs[r, c].set_xlabel("ẋ [m/s]")
        axs[r, 0].set_ylabel("y [m]")
    fig.colorbar(cs, ax=axs[:3, :], label="jumps to J <= 1 % (white: failed / not recovered / blank cell)")
    for c, upd in enumerate(VARIANTS):
        f = res.tables[f"fig19_{upd}"]
        ax = axs[3, c]
        if len(f["jump"]) == 0:  # no completed jump: say why on the axes instead of empty axes
            stop = res.extras.get(f"fig19_{upd}_stop", {})
            ax.text(
                0.5,
                0.5,
                f"no jump completed:\njump {stop.get('jump', 1)} ended in\n{stop.get('status', 'a failure')}",
                ha="center",
                va="center",
                transform=ax.transAxes,
                fontsize=9,
            )
            ax.set_title(f"Fig. 19: y = 2, ẋ = 1.3, drop 0.6 m ({upd})", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        ax.semilogy(f["jump"], np.maximum(f["PE_y"], 1e-4), "ro-", ms=3, label="PE_y [%]")
        ax.semilogy(f["jump"], np.maximum(f["PE_xd"], 1e-4), "bD-", ms=3, label="PE_ẋ [%]")
        ax.axhline(1.0, color="k", ls=":", lw=0.8)
        ax.set_title(f"Fig. 19: y = 2, ẋ = 1.3, drop 0.6 m ({upd})", fontsize=9)
        ax.set_xlabel("jump")
        ax.legend(fontsize=7)
    f = res.tables["fig19_robust"]
    ax = axs[3, 3]
    ax.plot(f["foot_x"], f["ground"], "rx", label="foot")
    ax.plot(f["apex_x"], f["apex_y"], "b.:", label="apex")
    ax.set_title("Fig. 19(a): apexes and footholds (robust)", fontsize=9)
    ax.legend(fontsize=7)
    return fig


def _run_cell(plant, pm, variant: str, y: float, dx: float, dh: float):
    from ...control import run_jumps
    from ...terrain import step

    kind, upd, band = SETUP[variant]
    return run_jumps(
        plant,
        make_controller(kind, pm),
        (0.0, y, dx),
        (y, dx),
        MAX_JUMPS,
        terrain=step(EDGE, dh),
        stance_update=upd,
        band=band,
    )


@register(
    "aslip-terrain-recovery",
    "Recovery from unexpected terrain steps (in-stance update, touchdown re-plan, error band)",
    "Piovan & Byl 2016 Sec. VI-A, Figs. 18-19",
    _plot,
)
def aslip_terrain_recovery(quick: bool = False) -> StudyResult:
    from ...studies.base import proportion_interval

    p = AslipParams()
    plant = AslipExactMap(p, saturation=True)
    pm = AslipApproxMap(p, method="improved")
    ny, nx = (3, 3) if quick else (7, 7)
    Y, X = np.meshgrid(np.linspace(1.0, 2.5, ny), np.linspace(0.5, 3.0, nx), indexing="ij")
    res = StudyResult(
        "aslip-terrain-recovery",
        params=params_dict(p),
        seed=SEED,
        config=dict(
            grid=[ny, nx],
            y=[1.0, 2.5],
            dx=[0.5, 3.0],
            steps=list(STEPS),
            max_jumps=MAX_JUMPS,
            variants=VARIANTS,
            planner="improved approximate map, solver='lm'",
            plant="exact map with actuator saturation",
            target="initial apex (y, ẋ) relative to the new ground",
            blank="cells whose start apex is below ℓ0 above the raised ground",
            survival_grid=list(SURVIVAL_GRID),
            random_starts=6 if quick else N_RANDOM,
            random_steps=list(STEP_RANGE),
        ),
    )
    res.extras["shape"] = [ny, nx]
    cols: dict[str, np.ndarray] = dict(y=Y.ravel(), dx=X.ravel())
    worst, counts = {}, {}
    steady: dict[str, list[float]] = {v: [] for v in VARIANTS}
    robust_fail: list[tuple[float, float, float, str]] = []  # (y, ẋ, Δh, how) of the robust controller's misses
    times: list[float] = []
    for variant in VARIANTS:
        for dh in STEPS:
            n_rec = np.full(ny * nx, np.nan)
            fails: Counter[str] = Counter()
            blank, never = 0, 0
            for i, (y, dx) in enumerate(zip(Y.ravel(), X.ravel())):
                if y - dh < p.ell0:
                    blank += 1  # the leg has no room to swing over the raised ground (Fig. 18(c, d))
                    continue
                log = _run_cell(plant, pm, variant, float(y), float(dx), dh)
                k = recovery_jumps(log.cost, MAX_JUMPS)
                if len(log.cost) < MAX_JUMPS:
                    fails[log.status[-1].name] += 1
                if k is not None:
                    n_rec[i] = k
                elif len(log.cost) == MAX_JUMPS:
                    never += 1
                    steady[variant].append(float(np.median(log.cost[-5:])))
                if variant == "robust":
                    times += list(log.update_time)
                    if k is None or k > FIG18_WORST:
                        how = log.status[-1].name if len(log.cost) < MAX_JUMPS else "not within 1 %"
                        robust_fail.append((float(y), float(dx), dh, how))
            cols[f"{variant}_{dh:+.1f}"] = n_rec
            worst[(variant, dh)] = np.nanmax(n_rec) if np.isfinite(n_rec).any() else None
            counts[(variant, dh)] = (int(np.isfinite(n_rec).sum()), blank, never, dict(fails))
            res.extras[f"{variant}_{dh:+.1f}"] = dict(
                recovered=int(np.isfinite(n_rec).sum()),
                blank=blank,
                not_recovered=never,
                failures=dict(fails),
                worst=worst[(variant, dh)],
                median=float(np.nanmedian(n_rec)) if np.isfinite(n_rec).any() else None,
            )
    res.tables["fig18"] = cols
    res.extras["steady_J_not_recovered"] = steady
    for dh in STEPS:
        a, b, c = (counts[(v, dh)] for v in VARIANTS)
        cells = ny * nx - b[1]
        wb = worst[("update", dh)]
        why = (
            [
                f"{cells - b[0]} of {cells} cells do not recover with the paper's update (failures: {b[3] or 'none'}; "
                f"not within 1 % after {MAX_JUMPS} jumps: {b[2]})"
            ]
            if b[0] < cells
            else []
        ) + ([f"the slowest recovery takes {wb:g} jumps"] if wb is not None and wb > FIG18_WORST else [])
        res.check(
            f"Δh = {dh:+.1f} m: worst jumps to 1 % (plain → + ℓ_c2 update → robust)",
            f"<= {FIG18_WORST} (Fig. 18)",
            f"{worst[('plain', dh)]} → {wb} → {worst[('robust', dh)]}; recovered "
            f"{a[0]} → {b[0]} → {c[0]} of {cells} cells",
            holds=not why and b[0] > 0,
            criterion=f"with the paper's ℓ_c2 update (Sec. VI-A) every cell recovers, in <= {FIG18_WORST} jumps",
            why_not="; ".join(why) or "no cell recovers",
            note=f"failures {a[3] or 'none'} → {b[3] or 'none'} → {c[3] or 'none'}; not within 1 % after "
            f"{MAX_JUMPS} jumps: {a[2]} → {b[2]} → {c[2]}; {a[1]} blank cells",
        )
    # the robust controller over the whole of Fig. 18, its misses classified (capture basin / knowledge / defect)
    n_valid = sum(ny * nx - counts[("robust", dh)][1] for dh in STEPS)
    n_fast = n_valid - len(robust_fail)
    classes: list[dict] = []
    for y_m, dx_m, dh_m, how in robust_fail:
        facts = classify_failure(plant, pm, y_m, dx_m, dh_m, quick)
        classes.append(dict(y=y_m, dx=dx_m, dh=dh_m, outcome=how, **facts))
    res.extras["robust_misses"] = classes
    res.tables["robust_misses"] = {
        k: np.asarray([m[k] for m in classes], dtype=object)
        for k in ("y", "dx", "dh", "outcome", "verdict", "survivors", "best_tracking")
    }
    by = Counter(c["verdict"] for c in classes)
    share = n_fast / n_valid if n_valid else float("nan")
    defects = [c for c in classes if c["verdict"] == "planner"]
    info = [c for c in classes if c["verdict"] == "information"]
    why = []
    if share < RECOVER_SHARE:
        why.append(f"{n_fast} of {n_valid} cells ({share:.1%}) recover within {FIG18_WORST} jumps")
    if info:
        why.append(
            f"{len(info)} miss(es) inside the capture basin (knowing the step, the controller recovers) but no control "
            "that survives the landing holds the target on the expected ground, so no memoryless controller blind to "
            "the step can recover them: "
            + "; ".join(f"(y {c['y']:g}, ẋ {c['dx']:.2f}, Δh {c['dh']:+.1f})" for c in info[:6])
        )
    undetermined = [c for c in classes if c["verdict"] == "undetermined"]
    if undetermined:
        why.append(f"{len(undetermined)} miss(es) the grid cannot decide (the informed controller fails too)")
    if defects:
        why.append(
            f"{len(defects)} planner defect(s): "
            + "; ".join(f"(y {c['y']:g}, ẋ {c['dx']:.2f}, Δh {c['dh']:+.1f}): {c['text']}" for c in defects[:4])
        )
    res.check(
        f"robust controller (beyond the paper): cells recovering within {FIG18_WORST} jumps, the rest classified",
        f"every cell within {FIG18_WORST} jumps (Fig. 18)",
        f"{n_fast} of {n_valid} ({share:.1%}); misses: outside the capture basin {by.get('outside', 0)}, "
        f"needs knowledge of the step {by.get('information', 0)}, planner defects {by.get('planner', 0)}, "
        f"undetermined {by.get('undetermined', 0)}",
        holds=share >= RECOVER_SHARE and not defects and not info and not undetermined,
        criterion=f">= {RECOVER_SHARE:.0%} of the valid cells recover within {FIG18_WORST} jumps and every other "
        "cell is outside the capture basin (no control survives its first landing)",
        why_not="; ".join(why),
        note="misses: "
        + (
            "; ".join(
                f"(y {c['y']:g}, ẋ {c['dx']:.2f}, Δh {c['dh']:+.1f}) {c['outcome']}: {c['verdict']}" for c in classes
            )
            or "none"
        ),
    )
    # steps and drops not in the grid: random starts in Table I's box, steps U(STEP_RANGE)
    rng = np.random.default_rng(SEED)
    n_rand = 6 if quick else N_RANDOM
    rand_ok, rand_valid, rand_rows = 0, 0, []
    while rand_valid < n_rand:
        y_r, dx_r, dh_r = (float(v) for v in (rng.uniform(1.0, 2.5), rng.uniform(0.5, 3.0), rng.uniform(*STEP_RANGE)))
        if y_r - dh_r < p.ell0:
            continue
        rand_valid += 1
        log = _run_cell(plant, pm, "robust", y_r, dx_r, dh_r)
        k = recovery_jumps(log.cost, MAX_JUMPS)
        good = k is not None and k <= FIG18_WORST
        rand_ok += int(good)
        rand_rows.append((y_r, dx_r, dh_r, k if k is not None else -1))
    res.tables["random_starts"] = {
        name: np.asarray([r[i] for r in rand_rows], dtype=float) for i, name in enumerate(("y", "dx", "dh", "jumps"))
    }
    iv_r, iv_g = proportion_interval(rand_ok, rand_valid), proportion_interval(n_fast, n_valid)
    res.check_interval(
        f"random starts and steps U{STEP_RANGE} m (robust): share recovering within {FIG18_WORST} jumps",
        "as well as the grid's cells",
        f"{rand_ok} of {rand_valid}: {iv_r.text('.2f')}; the grid: {iv_g.text('.2f')}",
        interval=iv_r,
        at_least=iv_g.low,
        criterion="the random starts' share (Wilson interval) lies above the low end of the grid's share's interval",
        why_not="the random starts recover less often than the grid's cells",
        note="jumps to 1 % per start in the table random_starts (-1: not recovered)",
    )
    # Fig. 19: y = 2 m, ẋ = 1.3 m/s, unforeseen drop of 0.6 m
    for variant in VARIANTS:
        log = _run_cell(plant, pm, variant, 2.0, 1.3, -0.6)
        n = len(log.cost)
        rel_y = log.apex[1 : n + 1, 1] - log.ground[:n]
        res.tables[f"fig19_{variant}"] = dict(
            jump=np.arange(1, n + 1),
            PE_y=100 * np.abs(rel_y - 2.0) / 2.0,
            PE_xd=100 * np.abs(log.apex[1 : n + 1, 2] - 1.3) / 1.3,
            J=log.cost,
            foot_x=log.foot_x[:n],
            ground=log.ground[:n],
            apex_x=log.apex[1 : n + 1, 0],
            apex_y=log.apex[1 : n + 1, 1],
        )
        if n < MAX_JUMPS:  # why the run stopped (the plot says so where no jump completed)
            res.extras[f"fig19_{variant}_stop"] = dict(jump=n + 1, status=log.status[-1].name)
        k = recovery_jumps(log.cost, MAX_JUMPS)
        res.check(
            f"Fig. 19 (y = 2, ẋ = 1.3, drop 0.6 m), {VARIANTS[variant]}",
            "within 1 % in 5 jumps",
            (f"within 1 % after {k} jumps" if k else "not within 1 %")
            + (f"; stopped at jump {n + 1}: {log.status[-1].name}" if n < MAX_JUMPS else ""),
            holds=k is not None and k <= 5,
            criterion="eq. (16) <= 1 % within 5 jumps",
            why_not=fig19_reason(log.status[-1].name if n < MAX_JUMPS else None, n, k, variant),
            note="no per-case setting: the unknown terrain's default error band (±ℓ0/2)" if variant == "robust" else "",
        )
    t = np.asarray(times, dtype=float)[1:]  # the first call may compile (a cold cache): left out
    if t.size:
        res.ours_only(
            "touchdown re-plan time per jump (robust controller) [ms]",
            f"median {1e3 * np.median(t):.2f}, 95th percentile {1e3 * np.percentile(t, 95):.2f}, 99th "
            f"{1e3 * np.percentile(t, 99):.2f} over {t.size} jumps",
            "the paper's in-stance ℓ_c2 search takes 0.01 s on average (Sec. VI-A); ours runs at touchdown, before "
            "the ℓ_c1 ramp starts (timed on this machine, under whatever load it had; the first call, which may "
            "compile, left out)",
            paper="0.01 s (ℓ_c2 only)",
        )
    res.decisions += [
        "Fig. 18's grid: y ∈ [1, 2.5] m × ẋ ∈ [0.5, 3] m/s (Table I), start apex = the target relative to the "
        "new ground; the step's edge is just ahead of the start apex, so the first landing is on the new ground "
        "and the controller (planning on the last touchdown ground) does not expect it.",
        "Recovery = the first jump whose eq. (16) cost is <= 1 %; the controllers plan on the improved approximate "
        "map with the compiled Levenberg–Marquardt solver; the plant has actuator saturation.",
        "Three controllers: the paper's V-A without and with its in-stance ℓ_c2 update (the faithful rows), and "
        "the robust one beyond the paper: V-B learning the planning map's error on the executed control, the "
        "touchdown re-plan of ℓ_c1 and ℓ_c2 (θ_TD fixed) and planning against the unknown terrain's error band "
        "(±ℓ0/2, see docs/decisions.md).",
        "Blank cells (Δh > 0): the start apex is less than ℓ0 above the raised ground (no room for the leg).",
        "A robust miss is classified from computed facts: the first landing on a "
        f"{SURVIVAL_GRID[0]}x{SURVIVAL_GRID[1]}x{SURVIVAL_GRID[2]} grid of the control box through the viability "
        "tools' transition map (no survivor: outside every capture basin), then a run of the same controller "
        "knowing the step (recovers: inside the basin) and the least expected-ground cost of the survivors "
        "(above 1 %: no memoryless controller blind to the step can both survive the drop and hold the target).",
    ]
    return res
