"""Where numba caches slipkit's compiled kernels.

numba keys a cached function on its own source file only: a kernel that calls
a compiled function defined in *another* file (every model calls the shared
integrator of ``slipkit/integrate/_kernels.py``) keeps its stale machine code
when only that other file changes.  To make that impossible, slipkit points
numba's cache at a folder named after a hash of all kernel sources, so any
change to any kernel starts a fresh cache.  A user's own ``NUMBA_CACHE_DIR``
is respected.  The folder is ``$XDG_CACHE_HOME/slipkit`` (default ``~/.cache``),
outside the source tree and out of git.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: the shared machinery's compiled code (every model's kernels call into it, and compiles in
#: the status codes and the output layouts as constants)
SHARED_KERNEL_DIRS = ("integrate",)
SHARED_KERNEL_FILES = ("status.py", "outputs.py", "control/_kernels.py")


def kernel_files() -> list[Path]:
    """The shared machinery's kernel files plus every model's declared ones (``model.py``)."""
    from .models import declared_kernel_files  # reads model.py sources: imports no model package

    root = Path(__file__).resolve().parent
    files = sorted(f for d in SHARED_KERNEL_DIRS for f in (root / d).glob("*.py"))
    files += [root / f for f in SHARED_KERNEL_FILES]
    return files + declared_kernel_files()


def kernel_hash() -> str:
    """Hash of the kernel sources (12 hex digits)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha1()
    for p in kernel_files():
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes() if p.exists() else b"")
    return h.hexdigest()[:12]


def configure() -> None:
    """Point numba's cache at a folder keyed by the kernel sources (unless the user chose one)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "slipkit"
    folder = base / f"numba-{kernel_hash()}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return  # read-only home: numba's default (next to the sources) applies
    # numba.config's settings are set at run time from the environment: invisible to the type checker
    numba.config.CACHE_DIR = str(folder)  # type: ignore[attr-defined]
