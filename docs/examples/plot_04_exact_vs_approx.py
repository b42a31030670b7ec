"""
Exact and approximate maps
==========================

Every model has an exact map and one or more fast approximate maps, all with the same
contract: ``step`` for one stride, ``step_batch`` for many (compiled, row ``i`` equal to
``step(states[i], controls[i])``).  Here the active SLIP's two approximations — the paper's
(with the corrected δ̃) and the improved one — are compared with the exact map on a batch of
random apex states and controls drawn from the paper's ranges.
"""

import time

import matplotlib.pyplot as plt
import numpy as np

from slipkit.aslip import AslipApproxMap, AslipExactMap, AslipParams

p = AslipParams.from_gamma(20)  # a soft leg: the approximations are tested hardest
exact = AslipExactMap(p)
S, U = exact.sample_inputs(2000, np.random.default_rng(0))  # Fig. 11's ranges

exact.step_batch(S[:64], U[:64])  # first call loads the compiled kernels
t0 = time.perf_counter()
ref = exact.step_batch(S, U)
t_exact = time.perf_counter() - t0
print(f"exact map: {len(S)} jumps in {t_exact:.2f} s, {ref.ok.mean():.0%} succeed")

# %%
# Failures are statuses, not NaNs: ``ok`` marks the rows that completed, and ``values`` gives
# a plain array (0 where undefined).  The error is taken on rows where both maps succeed.
fig, ax = plt.subplots(figsize=(6, 3.5))
for method, colour in (("paper", "tab:orange"), ("improved", "tab:blue")):
    approx = AslipApproxMap(p, method=method)
    approx.step_batch(S[:64], U[:64])  # first call loads the compiled kernels
    t0 = time.perf_counter()
    b = approx.step_batch(S, U)
    dt = time.perf_counter() - t0
    both = ref.ok & b.ok
    err = np.abs(b.values("apex")[both, 1] - ref.values("apex")[both, 1])
    print(f"{method:9s}: {dt * 1e6 / len(S):.2f} µs per jump, median |Δy| = {np.median(err) * 1e3:.2f} mm")
    ax.hist(np.log10(np.maximum(err, 1e-9)), bins=40, alpha=0.6, color=colour, label=method)
ax.set_xlabel("log10 |apex height error| [m]")
ax.set_ylabel("jumps")
ax.set_title("approximate vs exact, γ = 20")
ax.legend()
fig.tight_layout()
