"""Where numba caches slipkit's compiled kernels: one folder per model, keyed by what it can call.

numba keys a cached function on its own source file only: a kernel that calls a compiled
function defined in *another* file (every model calls the shared integrator of
``slipkit/integrate/_kernels.py``) keeps its stale machine code when only that other file
changes.  slipkit therefore gives numba a cache *locator* (the hook numba asks where a
function's cache lives, see ``numba.core.caching``) that files each kernel source under a
folder named after a hash of everything that source can call:

================  ===================================================================
owner             files hashed into its key
================  ===================================================================
``_shared``       the shared machinery's kernel files (:data:`SHARED_KERNEL_DIRS`,
                  :data:`SHARED_KERNEL_FILES`)
``<model>``       the shared ones, the model's declared ``kernels=`` (its ``model.py``)
                  and those of every model it declares in ``depends=`` (transitively)
``_external``     the shared ones and every model's: any other source (a user's own
                  model, a test, a benchmark) may call any slipkit kernel
================  ===================================================================

A source file belongs to the owner whose key files list it; any other file inside a model
package belongs to that model, any other file to ``_external``.  So an edit to
``slipkit/scm/_kernels.py`` starts fresh SLIP-SCM (and ``_external``) caches and leaves the
active SLIP's and the hopper's compiled code in place, while an edit to the integrator
starts every cache afresh.  ``tests/test_models.py`` checks that every file a kernel file
imports is among its owner's key files.

Layout: ``$XDG_CACHE_HOME/slipkit`` (default ``~/.cache/slipkit``), then one folder per
source checkout (``<folder name>-<hash of the package path>``: two checkouts never share
or prune each other's live caches), then ``<owner>-<key>``, then numba's own per-source-folder
subfolders.  Outside the source tree and out of git.

Pruning: when slipkit is imported, a checkout's ``<owner>-<key>`` folders whose key is no
longer current, and not written to for :data:`PRUNE_AFTER` seconds, are removed; so are,
after :data:`ORPHAN_AFTER` seconds unused, the single-hash ``numba-<hash>`` folders of
slipkit's earlier layout and the folders of checkouts whose source path no longer exists.  Only
folders carrying slipkit's marker file (or the earlier layout's exact name) are touched.
Two processes may start at once: a folder is first renamed to a unique ``.trash-*`` name
(atomic: one process wins, the other skips it) and then deleted; a process still running
older code recreates its folder when it next saves (numba re-creates a missing cache folder
before writing) and only loses its cached code.

A user's own ``NUMBA_CACHE_DIR`` (or ``NUMBA_CACHE_LOCATOR_CLASSES``) is respected: slipkit
then installs no locator and prunes nothing.

Symbol names (numba/numba#10486): numba names a compiled function's machine code after its
module, qualified name, argument types and a *per-process counter* (the ``v<uid>`` tag of the
mangled name), and a cached kernel carries, as weak (``linkonce_odr``) definitions under those
names, every compiled function it calls.  A process that loads two cached kernels defining the
same name keeps the first definition and binds both to it.  Two *different* functions get the
same name when they are distinct closures of one factory (same module, qualified name and
argument types: ``make_integrator``'s ``rk_step`` over the hopper's vector field and over the
SLIP-SCM's) compiled in two processes whose counters happened to agree (a deterministic import
and compile order makes that the rule, not the exception).  The hopper's cached
``stride_record`` then integrated the SLIP-SCM's vector field once a SLIP-SCM kernel had been
loaded first.  slipkit therefore replaces numba's counter with one offset by a random 64-bit
base drawn per process (and again in a forked child), :class:`_ProcessUniqueIds`, installed
even when the user chose numba's cache folder; and every key hashes :data:`CACHE_FORMAT`, so
caches written with the counter's names are never read.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.abc
import importlib.util
import itertools
import os
import re
import secrets
import shutil
import sys
import time
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

#: the shared machinery's compiled code (every model's kernels call into it and compile in
#: the status codes and the output layouts as constants), and the modules those import
SHARED_KERNEL_DIRS = ("integrate",)
SHARED_KERNEL_FILES = (
    "status.py",
    "outputs.py",
    "control/_kernels.py",
    "params.py",
    "errors.py",
    "_stable_identity.py",
)
# (_stable_identity.py: control/_kernels.py takes stable_identity from it, which decides the optimisers' cache keys)

#: hashed into every key: a cache written under another format is never read.  2: symbol names
#: drawn from :class:`_ProcessUniqueIds` (format 1's per-process counter made the names of two
#: closures of one factory, compiled in two processes, collide: see the module docstring)
CACHE_FORMAT = 2

SHARED = "_shared"
EXTERNAL = "_external"
#: the file that marks a folder as made by slipkit (only such folders are ever pruned)
MARKER = ".slipkit-numba-cache"
#: a stale key folder is removed once nothing has been written to it for this long [s]
PRUNE_AFTER = 600.0
#: a checkout folder whose source path is gone is removed after this long unused [s]
ORPHAN_AFTER = 7 * 86400.0

_ROOT = Path(__file__).resolve().parent
_KEY_DIR = re.compile(r"^(?P<owner>[A-Za-z0-9_]+)-(?P<key>[0-9a-f]{12})$")
_LEGACY_DIR = re.compile(r"^numba-[0-9a-f]{12}$")

Reader = Callable[[Path], bytes]


def _read(p: Path) -> bytes:
    return p.read_bytes() if p.exists() else b""


def shared_kernel_files() -> list[Path]:
    """The shared machinery's kernel files (absolute, sorted)."""
    files = sorted(f for d in SHARED_KERNEL_DIRS for f in (_ROOT / d).glob("*.py"))
    return files + [_ROOT / f for f in SHARED_KERNEL_FILES]


def model_key_files() -> dict[str, list[Path]]:
    """Per model: its declared kernel files and those of the models it depends on (transitively)."""
    from .models import declared_models  # reads model.py sources: imports no model package

    declared = declared_models()
    out: dict[str, list[Path]] = {}
    for name in declared:
        seen: list[str] = []
        todo = [name]
        while todo:
            m = todo.pop()
            if m in seen or m not in declared:
                continue
            seen.append(m)
            todo += declared[m].depends
        out[name] = sorted({f for m in seen for f in declared[m].kernels})
    return out


def key_files() -> dict[str, list[Path]]:
    """Per owner (``_shared``, each model, ``_external``): the files its cache key hashes."""
    shared = shared_kernel_files()
    models = model_key_files()
    out = {SHARED: shared}
    out.update({name: shared + files for name, files in models.items()})
    out[EXTERNAL] = shared + sorted({f for files in models.values() for f in files})
    return out


def _digest(files: Iterable[Path], read: Reader) -> str:
    h = hashlib.sha1(f"slipkit numba cache format {CACHE_FORMAT}\0".encode())
    for p in files:
        h.update(p.relative_to(_ROOT).as_posix().encode())
        h.update(b"\0")
        h.update(read(p))
        h.update(b"\0")
    return h.hexdigest()[:12]


def cache_keys(read: Reader = _read) -> dict[str, str]:
    """Per owner: the cache key (12 hex digits of a hash of its key files' paths and contents).

    ``read`` returns a file's bytes (tests pass one that simulates an edit).
    """
    return _keys(key_files(), read)


def _keys(files: dict[str, list[Path]], read: Reader) -> dict[str, str]:
    seen: dict[Path, bytes] = {}

    def once(p: Path) -> bytes:  # the shared files key every owner: read each file once
        if p not in seen:
            seen[p] = read(p)
        return seen[p]

    return {owner: _digest(fs, once) for owner, fs in files.items()}


def kernel_files() -> list[Path]:
    """Every file that keys some cache: the shared machinery's plus every model's declared ones."""
    return key_files()[EXTERNAL]


def owner_of(
    path: str | os.PathLike[str], models: Iterable[str] | None = None, shared: Iterable[Path] | None = None
) -> str:
    """The owner whose cache folder holds the compiled functions of the source ``path``.

    ``_shared`` for a shared kernel file (``shared``, default :func:`shared_kernel_files`), the
    model for any file in a model package (``models``: the model names, default
    :func:`slipkit.models.discover`), else ``_external``.
    """
    from .models import discover

    p = Path(path).resolve()
    if p in set(shared_kernel_files() if shared is None else shared):
        return SHARED
    try:
        rel = p.relative_to(_ROOT)
    except ValueError:
        return EXTERNAL
    names = set(discover() if models is None else models)
    if len(rel.parts) > 1 and rel.parts[0] in names:
        return rel.parts[0]
    return EXTERNAL


def checkout_name(root: Path = _ROOT) -> str:
    """The folder of one source checkout under the cache base: ``<parent folder>-<hash of the path>``."""
    tag = re.sub(r"[^A-Za-z0-9_.-]", "_", root.parent.name)[:40] or "root"
    return f"{tag}-{hashlib.sha1(str(root).encode()).hexdigest()[:8]}"


def cache_base() -> Path:
    """``$XDG_CACHE_HOME/slipkit`` (default ``~/.cache/slipkit``)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "slipkit"


def _last_write(folder: Path) -> float:
    """Newest mtime of ``folder`` and its direct entries (numba writes one level down)."""
    newest = folder.stat().st_mtime
    with contextlib.suppress(OSError):
        for e in folder.iterdir():
            with contextlib.suppress(OSError):
                newest = max(newest, e.stat().st_mtime)
    return newest


def _remove(folder: Path) -> bool:
    """Rename ``folder`` to a unique trash name (atomic: one process wins), then delete it."""
    trash = folder.with_name(f".trash-{uuid.uuid4().hex[:12]}")
    try:
        folder.rename(trash)
    except OSError:
        return False  # gone already (another process pruned it) or not ours to move
    shutil.rmtree(trash, ignore_errors=True)
    return True


def prune(
    base: Path, checkout: str, current: set[str], *, now: float | None = None, source: Path = _ROOT
) -> list[Path]:
    """Remove slipkit's stale cache folders under ``base``; return the ones removed.

    ``current``: the ``<owner>-<key>`` folder names in use by this checkout.  Removed: this
    checkout's marked key folders not in ``current`` and idle for :data:`PRUNE_AFTER`;
    ``base/numba-<hash>`` folders of the earlier layout (shared by every checkout, so possibly
    in use by one that runs older code) and marked checkout folders whose recorded source path
    is gone, both idle for :data:`ORPHAN_AFTER`; leftover ``.trash-*`` folders.
    """
    now = time.time() if now is None else now
    removed: list[Path] = []

    def idle(folder: Path, age: float) -> bool:
        try:
            return now - _last_write(folder) >= age
        except OSError:
            return False

    mine = base / checkout
    for d in _entries(mine):
        if d.name.startswith(".trash-"):
            shutil.rmtree(d, ignore_errors=True)
        elif _KEY_DIR.match(d.name) and d.name not in current and (d / MARKER).exists() and idle(d, PRUNE_AFTER):
            if _remove(d):
                removed.append(d)
    for d in _entries(base):
        if d.name == checkout:
            continue
        if d.name.startswith(".trash-"):
            shutil.rmtree(d, ignore_errors=True)
        elif _LEGACY_DIR.match(d.name) and idle(d, ORPHAN_AFTER):
            if _remove(d):
                removed.append(d)
        elif (d / MARKER).exists():
            try:
                src = Path((d / MARKER).read_text().strip())
            except OSError:
                continue
            if src.is_absolute() and not (src / "__init__.py").exists() and idle(d, ORPHAN_AFTER):
                if _remove(d):
                    removed.append(d)
    return removed


def _entries(folder: Path) -> list[Path]:
    try:
        return [d for d in folder.iterdir() if d.is_dir() and not d.is_symlink()]
    except OSError:
        return []


def _mark(folder: Path, text: str) -> None:
    """Create ``folder`` with slipkit's marker file and touch it (its mtime says when it was last used)."""
    folder.mkdir(parents=True, exist_ok=True)
    marker = folder / MARKER
    if not marker.exists():
        marker.write_text(text + "\n")
    os.utime(folder)


#: owner -> its cache folder, set by :func:`configure` (None: slipkit's locator is not active)
_FOLDERS: dict[str, str] | None = None
#: source file -> its cache folder (numba asks once per compiled function: hundreds of times per import)
_FOLDER_OF: dict[str, str] = {}
_SHARED_FILES: frozenset[Path] = frozenset()


def folder_of(py_file: str) -> str | None:
    """The cache folder of the source ``py_file`` (None when slipkit's locator is not active)."""
    if _FOLDERS is None:
        return None
    if py_file not in _FOLDER_OF:
        models = [o for o in _FOLDERS if o not in (SHARED, EXTERNAL)]
        _FOLDER_OF[py_file] = _FOLDERS[owner_of(py_file, models, _SHARED_FILES)]
    return _FOLDER_OF[py_file]


def _locator_class() -> type:
    from numba.core import caching

    # numba's locator bases (0.68): the source-file stamp and the abstract locator interface
    base: Any = caching._SourceFileBackedLocatorMixin
    abstract: Any = caching._CacheLocator

    class SlipkitCacheLocator(base, abstract):
        """Files a function's cache under ``<checkout folder>/<owner>-<key>/`` (see the module)."""

        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            folder = folder_of(py_file)
            assert folder is not None
            self._cache_path = os.path.join(folder, self.get_suitable_cache_subpath(py_file))

        def get_cache_path(self) -> str:
            return self._cache_path

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            from numba.core import config

            # numba.config's settings are set at run time from the environment: invisible to the type checker
            if folder_of(py_file) is None or config.CACHE_DIR:  # type: ignore[attr-defined]
                return None  # not configured, or a cache folder chosen at run time: numba's own locators
            return super().from_function(py_func, py_file)

    return SlipkitCacheLocator


def configure() -> None:
    """Choose slipkit's cache folders and prune stale ones (unless the user chose a cache); install the locator.

    Imports no numba: the locator is installed into numba's cache machinery when that is first
    imported (:func:`_install_when_loaded`), so ``import slipkit`` stays light and every kernel
    module's ``cache=True`` decorators still find the locator.
    """
    global _FOLDERS, _SHARED_FILES
    if os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES"):
        _install_when_loaded()  # the process-unique symbol names only: numba's cache is cached code too
        return
    base = cache_base()
    checkout = checkout_name()
    files = key_files()
    keys = _keys(files, _read)
    names = {owner: f"{owner}-{key}" for owner, key in keys.items()}
    try:
        _mark(base / checkout, str(_ROOT))
        for name in names.values():
            _mark(base / checkout / name, str(_ROOT))
    except OSError:
        _install_when_loaded()
        return  # read-only home: numba's default (next to the sources) applies
    with contextlib.suppress(OSError):
        prune(base, checkout, set(names.values()))
    _SHARED_FILES = frozenset(files[SHARED])
    _FOLDER_OF.clear()
    _FOLDERS = {owner: str(base / checkout / name) for owner, name in names.items()}
    _install_when_loaded()


_CACHING = "numba.core.caching"


class _ProcessUniqueIds:
    """Stands in for numba's ``FunctionIdentity._unique_ids`` counter: ids unique across processes.

    numba draws the ``v<uid>`` tag of every mangled name with ``next()`` on it.  Here the tag is
    a counter (unique within the process, as numba's) plus a random 64-bit base drawn per
    process and again in a forked child (which inherits the counter), so two processes never
    give two functions the same name (see the module docstring).
    """

    def __init__(self) -> None:
        self._count = itertools.count(1)
        self._base = 0
        self._redraw()
        os.register_at_fork(after_in_child=self._redraw)

    def _redraw(self) -> None:
        self._base = secrets.randbits(64) << 20

    def __iter__(self) -> _ProcessUniqueIds:
        return self

    def __next__(self) -> int:
        return self._base + next(self._count)


def _install_unique_ids() -> None:
    """Replace numba's per-process function id counter by a :class:`_ProcessUniqueIds` (once)."""
    from numba.core.bytecode import FunctionIdentity

    ids: Any = FunctionIdentity._unique_ids
    if type(ids).__name__ != _ProcessUniqueIds.__name__:  # by name: survives a reload of this module
        FunctionIdentity._unique_ids = _ProcessUniqueIds()  # type: ignore[assignment]


def _install() -> None:
    """Make numba's symbol names process-unique; put slipkit's locator first in numba's list (once each)."""
    _install_unique_ids()
    if _FOLDERS is None:
        return  # the user chose numba's cache (or none could be made): numba's own locators
    caching = sys.modules[_CACHING]
    locators: list[Any] = caching.CacheImpl._locator_classes
    if not any(getattr(c, "__name__", "") == "SlipkitCacheLocator" for c in locators):
        locators.insert(0, _locator_class())


class _AfterImport(importlib.abc.MetaPathFinder):
    """Runs :func:`_install` right after ``numba.core.caching`` is executed (before any kernel is decorated)."""

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname != _CACHING:
            return None
        with contextlib.suppress(ValueError):
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        loader = spec.loader
        run = loader.exec_module

        def exec_module(module: Any) -> None:
            run(module)
            _install()

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def _install_when_loaded() -> None:
    if _CACHING in sys.modules:
        _install()
    elif not any(isinstance(f, _AfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _AfterImport())
