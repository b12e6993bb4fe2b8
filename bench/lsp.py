"""Language-server latency over stdio (a benchmark script, not a test).

    .venv/bin/python bench/lsp.py            # 10, 1,000 and 10,000-node documents
    .venv/bin/python bench/lsp.py --quick    # fewer repeats

Starts `matc lsp --stdio` as a real client would (pygls' LanguageClient) and
measures, per generated document (bench/compile.py's `synthetic(n)`):

- diagnostics: from an incremental didChange to the publishDiagnostics of that
  version, minus the debounce delay (the server's default, 200 ms);
- completion, hover, definition, rename and formatting: request to response, on
  a document whose analysis is current (the steady state while reading code);
- hover after edit: a hover sent right after a didChange, before the debounce
  (answered from the last finished analysis, matc_lsp.background; the edit is
  in a comment, so that answer is exact: bench/lsp_incremental.py measures an
  edit inside a binding too) (informational).

Targets: diagnostics within 50 ms of the debounce at 1,000 nodes; completion and
hover p95 under 20 ms at 1,000 nodes; every request under 200 ms at 10,000.
Prints PASS or FAIL; the exit status is always 0.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import re
import statistics
import sys
import time
from pathlib import Path

from lsprotocol import types
from pygls.lsp.client import LanguageClient

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compile import EXAMPLES, SYNTHETIC_PATH, synthetic, table, verdict  # noqa: E402

DEBOUNCE_MS = 200
SIZES = (10, 1_000, 10_000)
REQUESTS = ("completion", "hover", "definition", "rename", "formatting")


def p95(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]


def _use_near_middle(text: str) -> types.Position:
    """A read of a binding (right of an `=`) near the middle of the document."""
    lines = text.splitlines()
    middle = len(lines) // 2
    for distance in range(len(lines)):
        for index in (middle - distance, middle + distance):
            if 0 <= index < len(lines):
                match = re.match(r"\s*\w+ = .*?\b([a-z]+\d+)\b", lines[index])
                if match:
                    return types.Position(line=index, character=match.start(1) + 1)
    return types.Position(line=0, character=0)


class Bench:
    def __init__(self) -> None:
        self.client = LanguageClient("matc-bench", "1")
        self.published: dict[tuple[str, int | None], float] = {}
        self.event = asyncio.Event()

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def _published(params: types.PublishDiagnosticsParams) -> None:
            self.published[(params.uri, params.version)] = time.perf_counter()
            self.event.set()

        @self.client.feature(types.WINDOW_LOG_MESSAGE)
        def _log(params: types.LogMessageParams) -> None:
            pass

    async def start(self) -> None:
        await self.client.start_io(sys.executable, "-m", "matc", "lsp", "--stdio")
        await self.client.initialize_async(
            types.InitializeParams(
                capabilities=types.ClientCapabilities(),
                root_uri=EXAMPLES.as_uri(),
                initialization_options={"debounce_ms": DEBOUNCE_MS},
            )
        )
        self.client.initialized(types.InitializedParams())

    async def stop(self) -> None:
        await self.client.shutdown_async(None)
        self.client.exit(None)
        await self.client.stop()

    async def wait_published(self, uri: str, version: int, timeout: float = 30) -> float:
        deadline = time.perf_counter() + timeout
        while (uri, version) not in self.published:
            self.event.clear()
            left = deadline - time.perf_counter()
            if left <= 0:
                raise TimeoutError(f"no diagnostics for {uri} version {version}")
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self.event.wait(), left)
        return self.published[(uri, version)]

    def change(self, uri: str, version: int) -> None:
        # type or erase one character at the end of the first (comment) line
        edit = (
            types.TextDocumentContentChangePartial(
                range=types.Range(
                    start=types.Position(line=0, character=200),
                    end=types.Position(line=0, character=200),
                ),
                text="x",
            )
            if version % 2 == 0
            else types.TextDocumentContentChangePartial(
                range=types.Range(
                    start=types.Position(line=0, character=self.first_line),
                    end=types.Position(line=0, character=self.first_line + 1),
                ),
                text="",
            )
        )
        self.client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[edit],
            )
        )

    async def request(self, name: str, uri: str, at: types.Position) -> float:
        doc = types.TextDocumentIdentifier(uri=uri)
        c = self.client
        start = time.perf_counter()
        if name == "completion":
            await c.text_document_completion_async(
                types.CompletionParams(text_document=doc, position=at)
            )
        elif name == "hover":
            await c.text_document_hover_async(types.HoverParams(text_document=doc, position=at))
        elif name == "definition":
            await c.text_document_definition_async(
                types.DefinitionParams(text_document=doc, position=at)
            )
        elif name == "rename":
            await c.text_document_rename_async(
                types.RenameParams(text_document=doc, position=at, new_name="renamed")
            )
        elif name == "formatting":
            await c.text_document_formatting_async(
                types.DocumentFormattingParams(
                    text_document=doc,
                    options=types.FormattingOptions(tab_size=4, insert_spaces=True),
                )
            )
        return time.perf_counter() - start

    async def size(self, n: int, repeats: int) -> dict[str, list[float]]:
        text = synthetic(n)
        self.first_line = len(text.splitlines()[0].encode("utf-16-le")) // 2
        uri = Path(SYNTHETIC_PATH).with_name(f"bench_lsp_{n}.mat").as_uri()
        self.client.text_document_did_open(
            types.DidOpenTextDocumentParams(
                text_document=types.TextDocumentItem(
                    uri=uri, language_id="mat", version=1, text=text
                )
            )
        )
        await self.wait_published(uri, 1)
        at = _use_near_middle(text)
        out: dict[str, list[float]] = {"diagnostics": [], "hover after edit": []}
        version = 1
        diag_repeats = max(3, repeats // 2)
        for _ in range(diag_repeats):
            version += 1
            sent = time.perf_counter()
            self.change(uri, version)
            got = await self.wait_published(uri, version)
            out["diagnostics"].append(got - sent - DEBOUNCE_MS / 1000)
        for name in REQUESTS:
            await self.request(name, uri, at)  # warm-up
            out[name] = [await self.request(name, uri, at) for _ in range(repeats)]
        for _ in range(diag_repeats):
            version += 1
            self.change(uri, version)
            out["hover after edit"].append(await self.request("hover", uri, at))
            await self.wait_published(uri, version)
        self.client.text_document_did_close(
            types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
        )
        return out


def target(n: int, name: str, times: list[float]) -> tuple[str, bool | None]:
    if n == 1_000 and name == "diagnostics":
        return "median < 50 ms", statistics.median(times) < 0.050
    if n == 1_000 and name in ("completion", "hover"):
        return "p95 < 20 ms", p95(times) < 0.020
    if n == 10_000 and name in REQUESTS:
        return "max < 200 ms", max(times) < 0.200
    return "", None


async def main_async(quick: bool) -> None:
    bench = Bench()
    await bench.start()
    rows = []
    try:
        for n in SIZES:
            repeats = 10 if quick else (30 if n < 10_000 else 15)
            results = await bench.size(n, repeats)
            for name, times in results.items():
                goal, ok = target(n, name, times)
                rows.append(
                    [
                        f"{n:,}",
                        name,
                        f"{statistics.median(times) * 1e3:.1f}",
                        f"{p95(times) * 1e3:.1f}",
                        f"{max(times) * 1e3:.1f}",
                        goal,
                        "" if ok is None else verdict(ok),
                    ]
                )
    finally:
        await bench.stop()
    table(
        f"LSP latency over stdio, ms (diagnostics exclude the {DEBOUNCE_MS} ms debounce)",
        ["nodes", "measure", "median", "p95", "max", "target", ""],
        rows,
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    asyncio.run(main_async(args.quick))
    return 0


if __name__ == "__main__":
    sys.exit(main())
