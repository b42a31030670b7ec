"""
A fixed point and its eigenvalue
================================

Hopping in place at a constant crank target θ2 settles on a *fixed point* of the apex map,
y* = P(y*, θ2).  It is stable when the eigenvalue of ∂P/∂y there has modulus below one.
:func:`~slipkit.analysis.find_fixed_point` works on any return map and returns a record that
:func:`~slipkit.analysis.map_jacobian` and :func:`~slipkit.analysis.eigenvalues` accept.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

from slipkit.analysis import eigenvalues, find_fixed_point
from slipkit.scm import ScmApproxMap, ScmExactMap, ScmParams

p = ScmParams()
exact = ScmExactMap(p)
fp = find_fixed_point(exact, math.radians(24), 0.6, bracket=(0.35, 1.0))
lam = eigenvalues(exact, fp)
print(f"y* = {fp.state:.4f} m, residual {fp.residual:.1e}, eigenvalue {lam[0].real:.4f}")

# %%
# The map y -> P(y) crosses the diagonal at the fixed point; its slope there is the eigenvalue.
ys = np.linspace(0.45, 0.9, 200)
b = exact.step_batch(ys, math.radians(24))
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8, 3.5))
ax1.plot(ys, b.values("apex"), label="P(y)")
ax1.plot(ys, ys, "k:", label="y")
ax1.plot(fp.state, fp.state, "ro")
ax1.set_xlabel("apex y_n [m]")
ax1.set_ylabel("apex y_{n+1} [m]")
ax1.legend(fontsize=8)

# %%
# Over the crank targets the paper studies, exact and approximate maps agree on the fixed
# point and on its stability.
thetas = np.radians(np.linspace(15, 45, 13))
for m, style in ((exact, "b.-"), (ScmApproxMap(p), "r+--")):
    fps = [find_fixed_point(m, th, 0.6, bracket=(0.35, 2.0)) for th in thetas]
    ok = [f.converged for f in fps]  # above ~41° the hopper settles below its touchdown height: none
    lams = [eigenvalues(m, f)[0].real for f in fps if f.converged]
    ax2.plot(np.degrees(thetas[ok]), lams, style, label=type(m).__name__)
    print(type(m).__name__, "fixed points found for", sum(ok), "of", len(thetas), "crank targets")
ax2.set_xlabel("θ2 [deg]")
ax2.set_ylabel("eigenvalue of ∂P/∂y")
ax2.legend(fontsize=8)
fig.tight_layout()
