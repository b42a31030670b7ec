"""
A parameter sweep on Dask, resumed
==================================

:mod:`slipkit.sweep` (the ``sweep`` extra: ``pip install -e ".[sweep]"``) runs every row of a
TOML spec through a registered return map, in chunks of one compiled ``step_batch`` call each,
and writes each finished chunk atomically as a Parquet file with a manifest.  A run that is
stopped (here: on purpose, after one chunk) resumes where it stopped and ends with every row
exactly once, bit for bit as a serial run.  :func:`slipkit.sweep.load` returns the rows as a
:class:`pyarrow.Table` in row order.

The spec below is a small cousin of ``examples/sweep-aslip.toml`` (106,641 rows, the one to run
from the command line with ``slipkit sweep``): one jump of the active SLIP's exact map from apex
heights 1.0–1.8 m at 2 m/s under touchdown angles 95°–125°, 41 × 61 = 2,501 rows in chunks of
1,024.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from slipkit import sweep
from slipkit.status import StepStatus

spec = sweep.parse_spec("""
map = "aslip-exact"
chunk_rows = 1024
[options]
actuation = "pfl"
[state]
x = 0.0
dx = 2.0
[control]
lc1 = 0.0
lc2 = 0.0
[axes.state]
y = { linspace = [1.0, 1.8, 41] }
[axes.control]
theta_td = { linspace = [95.0, 125.0, 61], deg = true }
""")
print(spec.n_rows, "rows in", len(spec.chunks), "chunks")

# %%
# Run it twice into one folder: a run stopped after one chunk, then the same call again, on a
# Dask ``LocalCluster`` whose workers are threads of this process (``in_process=True``; drop it
# for worker processes, or pass ``scheduler="tcp://host:8786"`` for an existing cluster).
tmp = Path(tempfile.mkdtemp())
first = sweep.run(spec, tmp / "dask", in_process=True, workers=1, max_chunks=1)
second = sweep.run(spec, tmp / "dask", in_process=True, workers=1)
print(
    "first run computed chunks",
    first.computed,
    "; the rerun skipped",
    second.skipped,
    "and computed",
    sorted(second.computed),
)

# %%
# The reference: the same spec serially, without Dask.  The resumed table equals it exactly.
serial = sweep.run(spec, tmp / "serial", serial=True)
t = sweep.load(tmp / "dask")
print("identical to the serial run:", t.equals(sweep.load(tmp / "serial")))
print(t.num_rows, "rows; columns:", t.column_names[:9], "...")

# %%
# The rows are in C order of the axes (height outermost), so the next apex height reshapes onto
# the grid.  Where the jump fails the output is null (never NaN) and the status says why.
y = np.unique(t["state.y"].to_numpy())
theta = np.degrees(np.unique(t["control.theta_td"].to_numpy()))
status = t["status"].to_numpy().reshape(len(y), len(theta))
apex_y = t["apex.y"].to_numpy(zero_copy_only=False).astype(float).reshape(status.shape)
ok = status == int(StepStatus.OK)
print({StepStatus(int(c)).name: int((status == c).sum()) for c in np.unique(status)})

dy = np.where(ok, apex_y - y[:, None], np.nan)
lim = np.nanmax(np.abs(dy))
fig, ax = plt.subplots(figsize=(6, 4))
im = ax.pcolormesh(theta, y, dy, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="nearest")
ax.contourf(theta, y, (~ok).astype(float), levels=[0.5, 1.5], colors="0.8")
fig.colorbar(im, ax=ax, label="next apex height − apex height [m]")
ax.set_xlabel("touchdown angle θ_TD [deg]")
ax.set_ylabel("apex height y [m]")
ax.set_title("one passive jump at ẋ = 2 m/s (grey: failed jump)")
fig.tight_layout()
