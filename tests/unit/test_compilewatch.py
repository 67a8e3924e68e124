"""The solver's log says when numba compiles kernels, and how long it took; kernels already
compiled (or loaded from the cache) say nothing (josephine.simulation.compilewatch)."""

from __future__ import annotations

import numpy as np
from numba import njit

from josephine.simulation.compilewatch import CompileWatch


def test_compiling_is_announced_once_and_timed_and_compiled_kernels_are_silent():
    @njit
    def inner(a):
        return 2.0 * a

    @njit
    def outer(a):  # compiles `inner` inside its own compilation
        return inner(a).sum()

    lines = []
    watch = CompileWatch(lines.append)
    watch.install()
    try:
        assert outer(np.ones(3)) == 6.0
        watch.report()
        compiled = list(lines)
        outer(np.ones(4))  # the same types: nothing compiles
        watch.report()
        assert lines == compiled
        outer(np.ones(4, np.int64))  # new types compile again: timed, not announced again
        watch.report()
    finally:
        watch.remove()
    assert compiled[0] == "Compiling kernels (once: numba caches them for the next runs)..."
    assert len(compiled) == 2 and compiled[1].startswith("Compiled kernels in ")
    seconds = float(compiled[1].split()[3])
    assert seconds > 0.0
    assert len(lines) == 3 and lines[2].startswith("Compiled kernels in ")
    inner(np.ones(2, np.float32))  # removed: compiling is not logged any more
    assert len(lines) == 3
