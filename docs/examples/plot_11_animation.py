"""
Animating a run
===============

:func:`slipkit.animate.animate` (``slipkit animate MODEL --out FILE`` on the command line) writes
a GIF (Pillow, which comes with matplotlib) or an MP4 (when ffmpeg is on PATH) of a run drawn
from the trajectory API — the samples of the step's own recorded run, so the animation shows
exactly what the map computed.  Here two jumps of the active SLIP, each planned by the apex
controller, written to ``aslip.gif`` in the working directory (the gallery embeds it below).
"""

import matplotlib.pyplot as plt
import numpy as np

from slipkit.animate import animate, scene
from slipkit.plotting.animation import draw_frame

res = animate("aslip", "aslip.gif", jumps=2)
print(f"{res.path}: {res.frames} frames, {res.jumps} jumps, {res.path.stat().st_size / 1e3:.0f} kB")

# %%
# The frames behind it, without drawing them all: :func:`~slipkit.animate.scene` returns them,
# :func:`~slipkit.plotting.animation.draw_frame` draws one.  A strip of eight frames across the
# two jumps: flight, touchdown, the stance (actuator and spring; the spring red under load) and
# take-off.  Descent, stance and ascent get the same number of frames, so the short stance is
# shown in slow motion.
sc = scene("aslip", jumps=2, frames_per_jump=24)
fig, axes = plt.subplots(2, 4, figsize=(8, 4.2))
for ax, i in zip(axes.flat, np.linspace(0, sc.n - 1, 8).round().astype(int)):
    draw_frame(ax, sc, i)
    ax.set_title(f"t = {sc.t[i]:.2f} s", fontsize=8)
fig.tight_layout()
