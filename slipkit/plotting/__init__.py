"""Figure helpers (matplotlib, Agg backend).  Plotting never integrates: it draws study data."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["figure", "save_figure", "plt"]


def figure(nrows: int = 1, ncols: int = 1, width: float = 6.4, height: float = 4.0, **kw: Any) -> tuple[Any, Any]:
    """A figure and its axes with slipkit's defaults."""
    fig, ax = plt.subplots(nrows, ncols, figsize=(width, height), constrained_layout=True, **kw)
    return fig, ax


def save_figure(fig: Any, path: Path | str) -> Path:
    """Save ``fig`` as PNG and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
