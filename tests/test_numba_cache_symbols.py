"""Cached kernels compiled in different processes never share a symbol name (numba/numba#10486).

A cached kernel carries every compiled function it calls as a weak definition named after its
module, qualified name, argument types and numba's function id; a process that loads two cached
kernels defining one name binds both to the first.  With numba's per-process counter, two
closures of one factory compiled in two processes got the same name: the hopper's cached
``stride_record`` then ran the SLIP-SCM's vector field.  Here the same situation is built in a
temporary cache: two processes each compile one closure of a factory, a third loads both.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import slipkit
from slipkit import _numba_cache as cache

ROOT = Path(slipkit.__file__).resolve().parent

# two closures of one factory (same module, qualified name and argument types), each called by
# its own cached kernel; the closure is big enough that LLVM keeps it out of line (a weak symbol)
FACTORY = textwrap.dedent(
    """
    import sys

    import numpy as np
    from numba import njit

    import slipkit  # noqa: F401  (slipkit's cache set-up)


    @njit(cache=True)
    def one(x):
        return x + 1.0


    @njit(cache=True)
    def two(x):
        return x + 2.0


    def make(f):
        @njit(cache=True)
        def inner(y, n):
            s = 0.0
            for i in range(n):
                for j in range(y.shape[0]):
                    y[j] = f(y[j]) * 0.5 + f(s) * 0.25
                    s += y[j] / (1.0 + i)
                    if s > 1e6:
                        s = f(s) - 1e6
            return s

        return inner


    inner_one = make(one)
    inner_two = make(two)


    @njit(cache=True)
    def call_one(y, n):
        return inner_one(y, n) + inner_one(y, n + 1)


    @njit(cache=True)
    def call_two(y, n):
        return inner_two(y, n) + inner_two(y, n + 1)


    if __name__ == "__main__":
        calls = {"1": call_one, "2": call_two}
        print(" ".join(repr(calls[w](np.ones(3), 3)) for w in sys.argv[1]))
    """
)


def _run(tmp_path: Path, which: str) -> list[float]:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "xdg")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT.parent), str(tmp_path)])
    out = subprocess.run(
        [sys.executable, str(tmp_path / "factory_kernels.py"), which],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    return [float(v) for v in out.stdout.split()]


def test_closures_of_one_factory_cached_by_two_processes_keep_their_own_code(tmp_path):
    (tmp_path / "factory_kernels.py").write_text(FACTORY)
    (r1,) = _run(tmp_path, "1")  # this process compiles and caches call_one (and inner over one)
    (r2,) = _run(tmp_path, "2")  # this one call_two (and inner over two): same counter, same name
    assert r1 != r2
    # both read back from the cache into one process, in either order
    assert _run(tmp_path, "12") == [r1, r2]
    assert _run(tmp_path, "21") == [r2, r1]


def test_function_ids_are_unique_within_and_across_processes(tmp_path):
    from numba.core.bytecode import FunctionIdentity

    ids = FunctionIdentity._unique_ids
    assert type(ids).__name__ == "_ProcessUniqueIds"
    mine = [next(ids) for _ in range(1000)]
    assert len(set(mine)) == len(mine)
    script = "import slipkit, numba.core.bytecode as b; print(next(b.FunctionIdentity._unique_ids))"
    env = {**os.environ, "PYTHONPATH": str(ROOT.parent), "XDG_CACHE_HOME": str(tmp_path)}
    others = {int(subprocess.check_output([sys.executable, "-c", script], env=env, text=True)) for _ in range(2)}
    assert len(others) == 2 and not others & set(mine)
    if hasattr(os, "fork"):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child inherits the counter: it must draw a new base
            try:
                os.write(w, str(next(ids)).encode())
            finally:
                os._exit(0)
        os.close(w)
        child = int(os.read(r, 100))
        os.waitpid(pid, 0)
        after = next(ids)
        assert abs(child - after) > 1 << 20


def test_the_cache_format_keys_every_cache(monkeypatch):
    before = cache.cache_keys()
    monkeypatch.setattr(cache, "CACHE_FORMAT", cache.CACHE_FORMAT + 1)
    after = cache.cache_keys()
    assert all(before[owner] != after[owner] for owner in before)
