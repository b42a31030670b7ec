"""Strides per second of the Gymnasium environments: ActiveSlipVectorEnv vs a loop of ActiveSlipEnv.

    python benchmarks/bench_envs.py [--sizes 1 64 1024 4096 16384] [--strides 40000]

One stride = one jump of the exact active-SLIP map (AslipExactMap, PFL, rtol 1e-10, no work
tracking).  Only ``env.step`` is timed (the policy is computed outside the timed region);
strides counted are the rows that jumped (a row autoresetting in a step does not jump).

Policies:
* ``hold``: (θ_sym, 0, 0), the symmetric touchdown angle of each row's apex (a neutral
  stance that repeats the apex, so nearly every row makes full-length jumps until the
  step limit; θ_sym recomputed, untimed, for the rows that reset);
* ``random``: uniform in the action box (most jumps fail early, and cost less).

Columns: vector strides/s (median of 3 runs), the same rows through a loop of the single
environment (``ActiveSlipEnv.step``), their ratio, and the bare ``step_batch`` call on the
same states (the floor the vector env adds its bookkeeping to).  Issue target: >= 50,000
strides/s for the vector env on this machine.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from _common import machine, table

from slipkit.aslip.symmetry import symmetric_touchdown_angle
from slipkit.envs import ActiveSlipEnv, ActiveSlipVectorEnv


def _hold(env_map, obs: np.ndarray) -> np.ndarray:
    th = symmetric_touchdown_angle(env_map, np.column_stack([np.zeros(len(obs)), obs[:, 0], obs[:, 1]]))
    return np.column_stack(
        [np.clip(th.filled(math.radians(100.0)), math.pi / 2, 3 * math.pi / 4), np.zeros(len(obs)), np.zeros(len(obs))]
    )


def run_vector(n: int, policy: str, n_steps: int, seed: int = 0) -> tuple[float, int, float]:
    """(seconds in env.step, strides, seconds in the bare step_batch of the same rows)."""
    env = ActiveSlipVectorEnv(n)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    lo, hi = env.single_action_space.low, env.single_action_space.high
    A = _hold(env.map, obs) if policy == "hold" else rng.uniform(lo, hi, (n, 3))
    t_env = t_map = 0.0
    strides = 0
    for _ in range(n_steps):
        jumping = ~env._autoreset
        S = np.column_stack([np.zeros(n), obs[:, 0], obs[:, 1]])[jumping]
        t0 = time.perf_counter()
        obs, r, te, tr, info = env.step(A)
        t_env += time.perf_counter() - t0
        strides += int(jumping.sum())
        t0 = time.perf_counter()
        env.map.step_batch(S, A[jumping])
        t_map += time.perf_counter() - t0
        if policy == "hold":
            reset = ~jumping
            if reset.any():  # rows that restarted this step: their new apex needs a new angle
                A[reset] = _hold(env.map, obs[reset])
        else:
            A = rng.uniform(lo, hi, (n, 3))
    return t_env, strides, t_map


def run_single(policy: str, n_strides: int, seed: int = 0) -> tuple[float, int]:
    env = ActiveSlipEnv()
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    lo, hi = env.action_space.low, env.action_space.high
    a = _hold(env.map, obs[None, :])[0] if policy == "hold" else rng.uniform(lo, hi)
    t = 0.0
    for _ in range(n_strides):
        t0 = time.perf_counter()
        obs, r, te, tr, info = env.step(a)
        t += time.perf_counter() - t0
        if te or tr:
            obs, _ = env.reset()
            if policy == "hold":
                a = _hold(env.map, obs[None, :])[0]
        if policy == "random":
            a = rng.uniform(lo, hi)
    return t, n_strides


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024, 4096, 16384])
    ap.add_argument("--strides", type=int, default=40000, help="about this many strides per measurement")
    ap.add_argument("--single", type=int, default=2000, help="strides of the single-env loop")
    args = ap.parse_args()
    print(machine())
    ActiveSlipVectorEnv(64).reset(seed=0)
    run_vector(64, "hold", 2)  # compile / load the kernels
    rows = []
    for policy in ("hold", "random"):
        ts, ns = run_single(policy, args.single)
        single = ns / ts
        rows.append([policy, "single env loop", f"{ns}", f"{ts:.3f}", f"{single:,.0f}", "1.0", "-"])
        for n in args.sizes:
            steps = max(3, args.strides // n)
            runs = [run_vector(n, policy, steps, seed=k) for k in range(3)]
            rates = [s / t for t, s, _ in runs]
            floor = [s / m for _, s, m in runs]
            i = int(np.argsort(rates)[1])
            t, s, _ = runs[i]
            rows.append(
                [
                    policy,
                    f"vector n={n}",
                    f"{s}",
                    f"{t:.3f}",
                    f"{rates[i]:,.0f}",
                    f"{rates[i] / single:.1f}",
                    f"{float(np.median(floor)):,.0f}",
                ]
            )
    print(
        table(rows, ["policy", "env", "strides", "time [s]", "strides/s", "x single loop", "bare step_batch strides/s"])
    )
    print("target: >= 50,000 strides/s (vector env, active SLIP, exact map); the machine may be shared: medians of 3")


if __name__ == "__main__":
    main()
