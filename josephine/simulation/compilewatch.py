"""What the solver's log says about numba compiling its kernels.

The kernels compile on their first call, tens of seconds for a scene, and numba caches them
beside the sources (`__pycache__/*.nbi`, `*.nbc`): later runs load them in a fraction of a
second. Whether the cache holds a kernel is known only when it is called, so the log is told
by numba itself: its `numba:compile` event (numba.core.event) starts only when a kernel is
compiled, not when it is loaded from the cache. A run that compiles nothing says nothing.
"""

from __future__ import annotations

import time as wallclock

from numba.core import event

COMPILE_EVENT = "numba:compile"


class CompileWatch(event.Listener):
    """Logs a line when the first kernel starts compiling, and the seconds spent compiling when
    asked (`report`). Compilations nest (a kernel compiles those it calls): the outermost
    ones are timed. `install` it before the time loop, `remove` it after."""

    def __init__(self, log):
        self.log = log
        self.depth = 0
        self.started = 0.0
        self.seconds = 0.0  # compiling since the last report
        self.announced = False

    def on_start(self, ev) -> None:
        if self.depth == 0:
            self.started = wallclock.perf_counter()
            if not self.announced:
                self.log("Compiling kernels (once: numba caches them for the next runs)...")
                self.announced = True
        self.depth += 1

    def on_end(self, ev) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.seconds += wallclock.perf_counter() - self.started

    def report(self) -> None:
        """Log the time spent compiling since the last report, if any."""
        if self.seconds > 0.0:
            self.log(f"Compiled kernels in {self.seconds:.1f} s\n")
            self.seconds = 0.0

    def install(self) -> None:
        event.register(COMPILE_EVENT, self)

    def remove(self) -> None:
        event.unregister(COMPILE_EVENT, self)
