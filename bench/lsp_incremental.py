"""The language server after an edit, at 100 and 10,000 nodes in one run, and
its memory (a benchmark script, not a test).

    .venv/bin/python bench/lsp_incremental.py            # latency, both sizes
    .venv/bin/python bench/lsp_incremental.py --quick    # fewer repeats
    .venv/bin/python bench/lsp_incremental.py --memory   # server RSS (100 files, 1,000 cycles)

Starts `matc lsp --stdio` as bench/lsp.py does (debounce 0, so a latency is the
server's own), on bench/compile.py's `synthetic(n)`, and measures per size:

- diagnostics: from a didChange to the publishDiagnostics of that version, for
  an edit that keeps the meaning (a character typed into and erased from the
  first line's comment) and for one inside a binding (a constant's last digit
  changed, so the file is analysed again);
- hover after edit: a hover sent right after each such didChange;
- completion: on a current analysis, and right after an edit.

Prints medians and p95s, and the ratio of 10,000 nodes to 100 for each.
Targets: diagnostics and hover after an edit at 10,000 nodes within 2x of 100
nodes; completion p95 at 10,000 nodes at most 10 ms. PASS or FAIL per row; the
exit status is always 0.

`--memory` opens 100 documents of 1,000 nodes, then types and undoes a
constant's digit 1,000 times in one of them (each version's diagnostics
awaited), and prints the server's resident set size (VmRSS) after opening and
after 100, 500 and 1,000 cycles, and after a pause of 3 s each time (the
server collects its heap once idle: while edits keep coming, cyclic garbage
waits). Target: no growth from the first pause to the last (within 5%).
"""

from __future__ import annotations

import argparse
import asyncio
import re
import statistics
import sys
import time
from pathlib import Path

from lsprotocol import types

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compile import SYNTHETIC_PATH, synthetic, table, verdict  # noqa: E402

from lsp import Bench, _use_near_middle, p95  # noqa: E402

SIZES = (100, 10_000)
RATIO_TARGET = 2.0
COMPLETION_P95_MS = 10.0
IDLE_S = 3.0  # longer than matc_lsp.heap.IDLE_SECONDS
CONSTANT = re.compile(r"^\s*k\d+ = \d\.(\d+)$")


class Edits(Bench):
    """bench/lsp.py's client, with debounce 0 and edits anywhere."""

    async def start(self) -> None:
        await self.client.start_io(sys.executable, "-m", "matc", "lsp", "--stdio")
        await self.client.initialize_async(
            types.InitializeParams(
                capabilities=types.ClientCapabilities(),
                initialization_options={"debounce_ms": 0},
            )
        )
        self.client.initialized(types.InitializedParams())

    def open(self, uri: str, text: str) -> None:
        self.client.text_document_did_open(
            types.DidOpenTextDocumentParams(
                text_document=types.TextDocumentItem(
                    uri=uri, language_id="mat", version=1, text=text
                )
            )
        )

    def replace(self, uri: str, version: int, line: int, start: int, end: int, new: str) -> None:
        where = types.Range(
            start=types.Position(line=line, character=start),
            end=types.Position(line=line, character=end),
        )
        self.client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangePartial(range=where, text=new)],
            )
        )

    def rss_kib(self) -> int:
        server = self.client._server  # the subprocess pygls started
        assert server is not None
        status = Path(f"/proc/{server.pid}/status").read_text()
        found = re.search(r"VmRSS:\s+(\d+) kB", status)
        return int(found.group(1)) if found else 0


def _constant_line(text: str) -> tuple[int, int]:
    """The line of a constant binding near the middle, and its last digit's column."""
    lines = text.split("\n")
    middle = len(lines) // 2
    for distance in range(len(lines)):
        for index in (middle - distance, middle + distance):
            if 0 <= index < len(lines) and CONSTANT.match(lines[index]):
                return index, len(lines[index]) - 1
    raise ValueError("no constant binding")


class Document:
    """One open document and the two edits, each undone by the next."""

    def __init__(self, bench: Edits, n: int) -> None:
        self.bench, self.text = bench, synthetic(n)
        self.uri = Path(SYNTHETIC_PATH).with_name(f"bench_incremental_{n}.mat").as_uri()
        self.comment_end = len(self.text.split("\n")[0])
        self.constant, self.digit = _constant_line(self.text)
        self.version = 1
        self.digit_text = self.text.split("\n")[self.constant][self.digit]

    def comment_edit(self) -> None:
        self.version += 1
        if self.version % 2 == 0:
            self.bench.replace(self.uri, self.version, 0, self.comment_end, self.comment_end, "x")
        else:
            end = self.comment_end + 1
            self.bench.replace(self.uri, self.version, 0, self.comment_end, end, "")

    def binding_edit(self) -> None:
        self.version += 1
        digit = self.digit_text if self.version % 2 else str((int(self.digit_text) + 1) % 10)
        line, column = self.constant, self.digit
        self.bench.replace(self.uri, self.version, line, column, column + 1, digit)


async def measure(bench: Edits, n: int, repeats: int) -> dict[str, list[float]]:
    doc = Document(bench, n)
    bench.open(doc.uri, doc.text)
    await bench.wait_published(doc.uri, 1, timeout=120)
    at = _use_near_middle(doc.text)
    out: dict[str, list[float]] = {}
    for kind, edit in (("comment", doc.comment_edit), ("binding", doc.binding_edit)):
        out[f"diagnostics, {kind} edit"] = []
        out[f"hover after {kind} edit"] = []
        for _ in range(repeats):
            sent = time.perf_counter()
            edit()
            out[f"hover after {kind} edit"].append(await bench.request("hover", doc.uri, at))
            got = await bench.wait_published(doc.uri, doc.version, timeout=120)
            out[f"diagnostics, {kind} edit"].append(got - sent)
    out["completion"] = [await bench.request("completion", doc.uri, at) for _ in range(repeats)]
    out["completion after edit"] = []
    for _ in range(repeats):
        doc.binding_edit()
        out["completion after edit"].append(await bench.request("completion", doc.uri, at))
        await bench.wait_published(doc.uri, doc.version, timeout=120)
    bench.client.text_document_did_close(
        types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=doc.uri))
    )
    return out


def _goal(name: str, ratio: float, big: list[float]) -> tuple[str, bool | None]:
    if name.startswith(("diagnostics", "hover after")):
        return f"ratio <= {RATIO_TARGET:g}", ratio <= RATIO_TARGET
    if name == "completion":
        return f"p95 <= {COMPLETION_P95_MS:g} ms", p95(big) * 1e3 <= COMPLETION_P95_MS
    return "", None


async def latency(quick: bool) -> None:
    bench = Edits()
    await bench.start()
    try:
        results = {n: await measure(bench, n, 8 if quick else 20) for n in SIZES}
    finally:
        await bench.stop()
    small, big = results[SIZES[0]], results[SIZES[1]]
    rows = []
    for name in small:
        ratio = statistics.median(big[name]) / statistics.median(small[name])
        goal, ok = _goal(name, ratio, big[name])
        rows.append(
            [
                name,
                f"{statistics.median(small[name]) * 1e3:.1f}",
                f"{statistics.median(big[name]) * 1e3:.1f}",
                f"{p95(big[name]) * 1e3:.1f}",
                f"{ratio:.1f}x",
                goal,
                "" if ok is None else verdict(ok),
            ]
        )
    table(
        "LSP after an edit over stdio, ms (debounce 0; medians, p95 at 10,000)",
        ["measure", "100 med", "10,000 med", "10,000 p95", "ratio", "target", ""],
        rows,
    )


async def memory(files: int = 100, nodes: int = 1_000, cycles: int = 1_000) -> None:
    bench = Edits()
    await bench.start()
    rows = []
    try:
        docs = []
        for index in range(files):
            doc = Document(bench, nodes)
            doc.uri = doc.uri.replace(".mat", f"_{index}.mat")
            bench.open(doc.uri, doc.text)
            docs.append(doc)
        for doc in docs:
            await bench.wait_published(doc.uri, 1, timeout=300)
        rows.append([f"{files} open files of {nodes:,} nodes", f"{bench.rss_kib() / 1024:.0f}"])
        opened = await _idle_rss(bench)
        rows.append(
            [f"  then idle {IDLE_S:g} s (the server collects its heap)", f"{opened / 1024:.0f}"]
        )
        doc = docs[0]
        for cycle in range(1, cycles + 1):
            for _ in range(2):  # type the digit, then undo it
                doc.binding_edit()
                await bench.wait_published(doc.uri, doc.version, timeout=60)
            if cycle in (100, 500, cycles):
                rows.append([f"after {cycle:,} edit/undo cycles", f"{bench.rss_kib() / 1024:.0f}"])
        last = await _idle_rss(bench)
        rows.append([f"  then idle {IDLE_S:g} s", f"{last / 1024:.0f}"])
    finally:
        await bench.stop()
    growth = last / opened - 1
    rows.append([f"growth over the cycles: {growth:+.1%}", verdict(growth <= 0.05)])
    table("Language server memory (VmRSS, MiB)", ["state", "MiB"], rows)


async def _idle_rss(bench: Edits) -> int:
    """The RSS once the server has been idle long enough to collect its heap
    (matc_lsp.heap: while messages keep coming, cycles wait for a pause)."""
    await asyncio.sleep(IDLE_S)
    return bench.rss_kib()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--memory", action="store_true", help="RSS instead of latency")
    args = parser.parse_args()
    asyncio.run(memory() if args.memory else latency(args.quick))
    return 0


if __name__ == "__main__":
    sys.exit(main())
