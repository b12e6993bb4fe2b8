"""`matc view` at 100, 1,000 and 10,000 nodes (not a test): save -> the new
document on the page's event stream, and with --browser save -> the first
frame drawn with the new shader (headless Chromium, SwiftShader). Issue 16's
target 4: the 10,000-node figure within 2x of the 100-node one.

    .venv/bin/python bench/view_scaling.py [--saves 9] [--sizes 100,1000,10000] [--browser]

Each material is bench/compile.py's synthetic one of that many IR nodes, in a
folder of its own beside a copy of the example textures. Each save rewrites the
file atomically with one constant changed (`p0 = tint * 1` becomes
`* 1.0009765625`, `* 1.001953125`, ...: a new value each save), so every save
changes the fragment shader and the page must compile and link a program it
has not seen. Without --browser the page is a plain HTTP client of
/events in this process: the time is from just before the rename to the
arrival of the whole `document` event (the server's poll, the recompile, the
JSON, the write), in wall time and in this process's CPU time (a busy shared
machine stretches the first, barely the second). `rebuild cpu` is the server's
rebuild alone, called in this process (CPU time), the part the compile
dominates. All figures are medians.
"""

from __future__ import annotations

import argparse
import http.client
import importlib.util
import json
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from matc.view.server import LiveMaterial, ViewServer  # noqa: E402

EDITED = "p0 = tint * 1\n"
Series = tuple[list[float], list[float]]  # two figures per save, ms


def synthetic(size: int) -> str:
    """bench/compile.py's synthetic material of `size` IR nodes."""
    spec = importlib.util.spec_from_file_location("bench_compile", ROOT / "bench" / "compile.py")
    assert spec is not None and spec.loader is not None
    module = sys.modules.get("bench_compile") or importlib.util.module_from_spec(spec)
    if "bench_compile" not in sys.modules:
        sys.modules["bench_compile"] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
    text: str = module.synthetic(size)
    if EDITED not in text:
        raise SystemExit("the synthetic material no longer has the line this benchmark edits")
    return text


class Events:
    """A page's event stream: the perf_counter time each document arrived, by generation."""

    def __init__(self, server: ViewServer) -> None:
        host, port = str(server.server_address[0]), int(server.server_address[1])
        self.connection = http.client.HTTPConnection(host, port, timeout=120)
        self.connection.request("GET", "/events")
        self.response = self.connection.getresponse()
        self.arrived: dict[int, float] = {}
        self.seen = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        try:
            for line in self.response.fp:
                if line.startswith(b"data: "):
                    at = time.perf_counter()
                    generation = int(json.loads(line[6:])["generation"])
                    with self.seen:
                        self.arrived[generation] = at
                        self.seen.notify_all()
        except (OSError, ValueError):
            return  # the server stopped

    def wait(self, generation: int, timeout: float = 120.0) -> float:
        with self.seen:
            if not self.seen.wait_for(lambda: generation in self.arrived, timeout):
                raise SystemExit(f"no document {generation} within {timeout} s")
            return self.arrived[generation]

    def close(self) -> None:
        self.connection.close()


def save(path: Path, text: str) -> float:
    """Write `text` over `path` atomically; the time just before the rename."""
    temporary = path.with_suffix(".tmp")
    temporary.write_text(text)
    saved = time.perf_counter()
    os.replace(temporary, path)
    return saved


def edited(text: str, index: int) -> str:
    """The text with the edited line's constant unique to this save: never a
    shader the page (which keeps every program it linked) or the driver has seen."""
    return text.replace(EDITED, f"p0 = tint * {1 + (index + 1) / 1024}\n", 1)


def to_document(server: ViewServer, path: Path, text: str, saves: int) -> Series:
    """ms from each save to its document on the event stream: wall time, and the
    CPU time this process (server and client threads) spent meanwhile."""
    events = Events(server)
    events.wait(server.live.snapshot.generation)
    wall, cpu = [], []
    for index in range(saves):
        generation = server.live.snapshot.generation + 1
        started = time.process_time()
        saved = save(path, edited(text, index))
        wall.append((events.wait(generation) - saved) * 1000)
        cpu.append((time.process_time() - started) * 1000)
        time.sleep(0.1)  # the next save is a new mtime
    events.close()
    return wall, cpu


def rebuild_ms(live: LiveMaterial, runs: int) -> float:
    samples = []
    for _ in range(runs):
        started = time.process_time()
        live.rebuild()
        samples.append((time.process_time() - started) * 1000)
    return statistics.median(samples)


def to_frame(context: Any, server: ViewServer, path: Path, text: str, saves: int) -> Series:
    """ms from each save to the page's first frame with the new program, and
    from the document's arrival on the page to that frame (the page's Date.now())."""
    from browser import until

    page = context.new_page()
    page.goto(server.url + "?size=400x300")
    until(page, "window.matcViewer && window.matcViewer.ready", 300)
    out, drawing = [], []
    for index in range(saves):
        generation = page.evaluate("window.matcViewer.programs")
        saved = page.evaluate("Date.now()")
        save(path, edited(text, index))
        until(
            page,
            f"window.matcViewer.log.some(e => e.kind === 'frame' && e.generation > {generation})",
            300,
        )
        log = page.evaluate("window.matcViewer.log")
        frame = min(e["at"] for e in log if e["kind"] == "frame" and e["generation"] > generation)
        arrived = min(e["at"] for e in log if e["kind"] == "document" and e["at"] >= saved)
        out.append(frame - saved)
        drawing.append(frame - arrived)
        time.sleep(0.2)
    page.close()
    return out, drawing


def median(values: list[float]) -> float:
    return statistics.median(values)


def row(size: int, values: dict[str, float]) -> str:
    return f"{size:>7,} " + " ".join(f"{v:>14.1f}" for v in values.values())


def ratios(results: dict[int, dict[str, float]], sizes: list[int]) -> None:
    smallest = sizes[0]
    for size in sizes[1:]:
        for name, value in results[size].items():
            ratio = value / results[smallest][name]
            verdict = "PASS" if ratio <= 2.0 else "FAIL"
            print(
                f"  {name} {size:,} / {smallest:,} nodes: {ratio:5.1f}x  (target <= 2x) {verdict}"
            )


def run(
    sizes: list[int],
    saves: int,
    folder: Path,
    browser: Callable[[ViewServer, Path, str], Series] | None,
) -> None:
    results: dict[int, dict[str, float]] = {}
    for size in sizes:
        place = folder / f"n{size}"
        place.mkdir()
        (place / "textures").symlink_to(folder / "textures")
        path, text = place / "synthetic.mat", synthetic(size)
        path.write_text(text)
        server = ViewServer(LiveMaterial(str(path)), "127.0.0.1", 0).start()
        wall, cpu = to_document(server, path, text, saves)
        values = {"save->document": median(wall), "(its cpu)": median(cpu)}
        if browser is not None:
            frames, drawing = browser(server, path, text)
            values["save->frame"] = median(frames)
            values["doc->frame"] = median(drawing)
        server.stop()
        values["rebuild cpu"] = rebuild_ms(LiveMaterial(str(path)), saves)
        results[size] = values
        print(row(size, values), flush=True)
    ratios(results, sizes)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--saves", type=int, default=9)
    parser.add_argument("--sizes", default="100,1000,10000")
    parser.add_argument("--browser", action="store_true", help="also save -> frame in Chromium")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    folder = Path(tempfile.mkdtemp(prefix="matc-bench-view-"))
    shutil.copytree(ROOT / "examples" / "textures", folder / "textures")
    columns = [
        "save->document",
        "(its cpu)",
        *(["save->frame", "doc->frame"] if args.browser else []),
        "rebuild cpu",
    ]
    print(f"matc view, medians of {args.saves} saves, ms ({os.cpu_count()} CPUs)")
    print(f"{'nodes':>7} " + " ".join(f"{c:>14}" for c in columns))
    try:
        if not args.browser:
            run(sizes, args.saves, folder, None)
            return 0
        from browser import launch
        from playwright.sync_api import sync_playwright

        with sync_playwright() as playwright:
            context = launch(playwright, str(folder / "profile"))

            def frames(server: ViewServer, path: Path, text: str) -> Series:
                return to_frame(context, server, path, text, args.saves)

            run(sizes, args.saves, folder, frames)
            context.close()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
