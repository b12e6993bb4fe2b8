"""The cyclic garbage collector, kept off the analyses the server holds.

An analysis of 10,000 nodes is ~400,000 tracked objects with next to no cycles
among them. Left to the collector, the young generation is collected right
after the analysis is built (~13 ms, inside the request that asked for it), and
each later collection of an older generation walks it again (~40 ms every tenth
analysis). So an analysis is built with the collector paused and the heap is
then frozen (`gc.freeze`: out of every generation, still freed by reference
counting); the collector keeps collecting what the server allocates between
analyses. Once no message has come for `IDLE_SECONDS`, the heap is unfrozen,
collected in full (cycles frozen meanwhile are freed then) and frozen again.
"""

from __future__ import annotations

import asyncio
import gc
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

# Longer than the diagnostics' debounce, so the full collection waits for a pause
# in typing rather than falling between a keystroke and its diagnostics.
IDLE_SECONDS = 2.0


def built_frozen(build: Callable[[], T]) -> T:
    """`build()` with the cyclic collector paused, then the heap frozen."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        return build()
    finally:
        gc.freeze()
        if was_enabled:
            gc.enable()


class IdleCollector:
    """Collects the whole heap once the server has been idle for `delay` seconds."""

    def __init__(self, delay: float = IDLE_SECONDS) -> None:
        self._delay = delay
        self._timer: asyncio.TimerHandle | None = None

    def active(self) -> None:
        """A message came: the collection waits for the next pause."""
        if self._timer is not None:
            self._timer.cancel()
        self._timer = asyncio.get_running_loop().call_later(self._delay, self._collect)

    def _collect(self) -> None:
        self._timer = None
        gc.unfreeze()
        gc.collect()
        gc.freeze()
