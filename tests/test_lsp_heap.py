"""The language server's handling of the cyclic collector (lsp/matc_lsp/heap.py)."""

from __future__ import annotations

import asyncio
import gc

from matc_lsp.heap import IdleCollector, built_frozen


def test_an_analysis_is_built_without_the_collector_and_then_frozen() -> None:
    seen: list[bool] = []

    def build() -> list[object]:
        seen.append(gc.isenabled())
        return [[] for _ in range(1000)]

    try:
        assert gc.isenabled()
        built = built_frozen(build)
        assert seen == [False] and gc.isenabled()
        assert gc.get_count()[0] < 100 and gc.get_freeze_count() >= len(built)
    finally:
        gc.unfreeze()


def test_the_idle_collector_waits_for_a_pause() -> None:
    def full_collections() -> int:
        return int(gc.get_stats()[2]["collections"])

    async def session() -> None:
        collector = IdleCollector(delay=0.2)
        before = full_collections()
        collector.active()
        await asyncio.sleep(0.1)
        collector.active()  # activity puts the collection off
        await asyncio.sleep(0.1)
        assert full_collections() == before
        await asyncio.sleep(0.25)
        assert full_collections() == before + 1
        assert gc.get_freeze_count() > 0  # collected, then frozen again

    try:
        asyncio.run(session())
    finally:
        gc.unfreeze()
