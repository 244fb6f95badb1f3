"""Noticing numba compiling the kernels (a first run only), to say so and time it.

The kernels are ``@njit(cache=True)``: the first run on a machine compiles them (about two
CPU minutes, see ``benchmarks/bench_first_run.py``) and writes them beside the sources
(``__pycache__``, or ``$NUMBA_CACHE_DIR``); later runs load them in a few seconds.
:class:`CompileWatch` listens to numba's ``numba:compile`` event, which fires only for a real
compilation (not for a cache load), so a command can say what is happening the moment
compiling starts and report its total afterwards.
"""

from __future__ import annotations

import time
from typing import Callable

from numba.core import event

__all__ = ["CompileWatch", "FIRST_RUN_COMPILE_S"]

#: Compile time of README command 1 on a fresh install [CPU s] (benchmarks/README.md: 129 CPU-s
#: on the project's AMD EPYC test machine); what the first-run notice quotes.
FIRST_RUN_COMPILE_S = 130


class CompileWatch(event.Listener):
    """Context manager: calls ``on_first()`` when numba starts its first compilation inside
    the ``with`` block and accumulates the wall time spent compiling (:attr:`seconds`;
    nested compilations counted once)."""

    def __init__(self, on_first: Callable[[], None] | None = None):
        self.on_first = on_first
        self.seconds = 0.0
        self.compilations = 0
        self._depth = 0
        self._t0 = 0.0

    def on_start(self, ev) -> None:
        if self._depth == 0:
            if self.compilations == 0 and self.on_first is not None:
                self.on_first()
            self._t0 = time.perf_counter()
        self._depth += 1
        self.compilations += 1

    def on_end(self, ev) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._t0

    def __enter__(self) -> "CompileWatch":
        event.register("numba:compile", self)
        return self

    def __exit__(self, *exc) -> bool:
        event.unregister("numba:compile", self)
        return False
