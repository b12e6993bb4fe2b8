"""The browser viewer in headless Chromium (not a test): frames per second on
the teapot at 800 x 600, and the latency from saving the .mat file to the
first frame drawn with the new shader.

    .venv/bin/python bench/viewer.py [--seconds 3] [--saves 15]

FPS: `matcViewer.measureFps` redraws through the real draw path in a
requestAnimationFrame loop; a one-colour unlit material on the same mesh is the
baseline measured in the same run (its ratio says what the material costs
over the mesh and the rasteriser). WebGL runs on SwiftShader (the CPU), so the
figures say little of a real GPU.

Latency: each save rewrites the file (a param default changes, so the page
must recompile and relink); the page stamps, with Date.now(), the document's
arrival and the first frame of the new program. Split into: save -> document
on the page (server poll + recompile + SSE), and document -> new frame
(WebGL compile, link, draw). The compile alone (compile_for_view +
view_document in this process) is the baseline. Target: 100 ms save to frame.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from browser import CHROMIUM, launch  # noqa: E402
from matc.view.payload import compile_for_view, view_document  # noqa: E402
from matc.view.server import LiveMaterial, ViewServer, watch  # noqa: E402

BASELINE = "material Flat {\n    shading unlit\n    output { color = #808080 }\n}\n"


def start(path: Path) -> tuple[ViewServer, threading.Event]:
    live = LiveMaterial(str(path))
    server = ViewServer(live, "127.0.0.1", 0)
    stop = threading.Event()
    threading.Thread(target=server.serve_forever, daemon=True).start()
    threading.Thread(target=watch, args=(live, stop, lambda _: None), daemon=True).start()
    return server, stop


def open_viewer(context: Any, server: ViewServer, query: str) -> Any:
    page = context.new_page()
    page.set_viewport_size({"width": 1280, "height": 800})
    page.goto(server.url + query)
    page.wait_for_function("window.matcViewer && window.matcViewer.ready", timeout=60_000)
    return page


def fps(page: Any, seconds: float) -> dict[str, float]:
    result: dict[str, float] = page.evaluate(f"window.matcViewer.measureFps({seconds * 1000})")
    return result


def save_latencies(page: Any, path: Path, text: str, saves: int) -> list[tuple[float, float]]:
    """(save -> document, save -> frame) in ms for each save."""
    out = []
    for index in range(saves):
        generation = page.evaluate("window.matcViewer.programs")
        edited = text.replace("vec4(1, 0, 0, 1)", f"vec4(1, {index % 10 / 10}, 0, 1)")
        if edited == text:
            raise SystemExit("the example no longer has the param this benchmark edits")
        temporary = path.with_suffix(".tmp")
        temporary.write_text(edited if index % 2 == 0 else text)
        saved = time.time() * 1000
        os.replace(temporary, path)
        page.wait_for_function(
            f"window.matcViewer.programs > {generation} && window.matcViewer.log.some("
            f"e => e.kind === 'frame' && e.generation > {generation})",
            timeout=30_000,
        )
        log = page.evaluate("window.matcViewer.log")
        document = min(e["at"] for e in log if e["kind"] == "document" and e["at"] >= saved - 1)
        frame = min(e["at"] for e in log if e["kind"] == "frame" and e["generation"] > generation)
        out.append((document - saved, frame - saved))
        time.sleep(0.15)  # let the page settle before the next save
    return out


def compile_ms(path: Path, runs: int = 15) -> float:
    samples = []
    for _ in range(runs):
        started = time.perf_counter()
        source, compilation = compile_for_view(str(path))
        json.dumps(view_document(source, compilation, lambda a, p: p))
        samples.append((time.perf_counter() - started) * 1000)
    return statistics.median(samples)


def _summary(values: list[float]) -> str:
    ordered = sorted(values)
    p95 = ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]
    return f"median {statistics.median(ordered):6.1f}  p95 {p95:6.1f}  max {ordered[-1]:6.1f}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=3.0, help="per FPS measurement")
    parser.add_argument("--saves", type=int, default=15)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="matc-bench-viewer-"))
    shutil.copytree(ROOT / "examples" / "textures", folder / "textures")
    masks = (ROOT / "examples" / "masks.mat").read_text()
    (folder / "masks.mat").write_text(masks)
    (folder / "flat.mat").write_text(BASELINE)
    profile = tempfile.mkdtemp(prefix="matc-chromium-")
    try:
        with sync_playwright() as playwright:
            context = launch(playwright, profile)
            print(f"browser: {CHROMIUM} {context.browser.version if context.browser else ''}")
            print(f"{os.cpu_count()} CPUs; WebGL2 on SwiftShader\n")
            print("Frames per second, teapot, 800 x 600 canvas")
            print(f"{'material':<22} {'aa':>3} {'fps':>7} {'ms/frame':>9} {'vs flat':>8}")
            servers = {}
            for name in ("flat", "masks"):
                servers[name] = start(folder / f"{name}.mat")
            for aa in (0, 1):
                rates = {}
                for name, (server, _) in servers.items():
                    page = open_viewer(context, server, f"?size=800x600&mesh=teapot&aa={aa}")
                    result = fps(page, args.seconds)
                    rates[name] = result["fps"]
                    page.close()
                for name, rate in rates.items():
                    label = "Flat (baseline)" if name == "flat" else "RedWood (masks.mat)"
                    ratio = rate / rates["flat"]
                    print(f"{label:<22} {aa:>3} {rate:>7.1f} {1000 / rate:>9.1f} {ratio:>7.2f}x")

            print(f"\nSave -> new frame, masks.mat, {args.saves} saves (target 100 ms)")
            server, _ = servers["masks"]
            page = open_viewer(context, server, "?size=800x600&mesh=teapot")
            latencies = save_latencies(page, folder / "masks.mat", masks, args.saves)
            page.close()
            to_document = [d for d, _ in latencies]
            to_frame = [f for _, f in latencies]
            print(f"  save -> document on the page  {_summary(to_document)} ms")
            print(f"  save -> first new frame       {_summary(to_frame)} ms")
            baseline = compile_ms(folder / "masks.mat")
            print(f"  baseline: compile + document in-process, median {baseline:.1f} ms")
            verdict = "PASS" if statistics.median(to_frame) < 100 else "FAIL"
            print(f"  median save -> frame under 100 ms: {verdict}")
            context.close()
            for server, stop in servers.values():
                stop.set()
                server.shutdown()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
