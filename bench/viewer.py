"""The browser viewer in headless Chromium (not a test): frames per second on
the teapot at 800 x 600, and the latency from saving the .mat file to the
first frame drawn with the new shader.

    .venv/bin/python bench/viewer.py [--seconds 3] [--saves 15]

FPS: `matcViewer.measureFps` redraws through the real draw path in a
requestAnimationFrame loop; a one-colour unlit material on the same mesh is the
baseline measured in the same run (its ratio says what the material costs
over the mesh and the rasteriser). WebGL runs on SwiftShader (the CPU), so the
figures say little of a real GPU.

Agreement: each example material on each mesh, the page's first frame against
the moderngl preview (Mesa llvmpipe) of the same camera and light, at 256 x 256:
mean and largest |difference| in 8-bit steps and the share of pixels more than
2 steps off, beside the time of one synchronous draw + read back in each.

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
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from browser import CHROMIUM, launch, until  # noqa: E402

from matc.view.payload import compile_for_view, view_document  # noqa: E402
from matc.view.server import LiveMaterial, ViewServer  # noqa: E402

BASELINE = "material Flat {\n    shading unlit\n    output { color = #808080 }\n}\n"


def start(path: Path) -> ViewServer:
    return ViewServer(LiveMaterial(str(path)), "127.0.0.1", 0).start()


def open_viewer(context: Any, server: ViewServer, query: str) -> Any:
    page = context.new_page()
    page.set_viewport_size({"width": 1280, "height": 800})
    page.goto(server.url + query)
    until(page, "window.matcViewer && window.matcViewer.ready", 60)  # the page's CSP refuses eval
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
        until(
            page,
            f"window.matcViewer.programs > {generation} && window.matcViewer.log.some("
            f"e => e.kind === 'frame' && e.generation > {generation})",
            30,
        )
        log = page.evaluate("window.matcViewer.log")
        document = min(e["at"] for e in log if e["kind"] == "document" and e["at"] >= saved - 1)
        frame = min(e["at"] for e in log if e["kind"] == "frame" and e["generation"] > generation)
        out.append((document - saved, frame - saved))
        time.sleep(0.15)  # let the page settle before the next save
    return out


def agreement(context: Any, folder: Path) -> None:
    import base64

    import numpy as np

    from matc.driver import CompileOptions, compile_source, load
    from matc.preview.render import Renderer, View
    from matc.preview.session import built_materials

    renderer = Renderer()
    size = 256
    print(f"\nAgreement with the moderngl preview, {size} x {size}, 8-bit steps")
    print(
        f"{'material':<22} {'mesh':<9} {'mean':>6} {'max':>5} {'>2 steps':>9}"
        f" {'webgl ms':>9} {'mesa ms':>8}"
    )
    for path in sorted((ROOT / "examples").glob("*.mat")):
        source, _ = load(str(path))
        names = [m.name for m in compile_source(source).analysis.checked]
        server = start(folder / path.name)
        for name in names:
            built = built_materials(compile_source(source, CompileOptions(material=name)))[0]
            page = open_viewer(context, server, f"?size={size}x{size}&aa=0&material={name}")
            for mesh in ("sphere", "cube", "cylinder", "teapot", "plane"):
                page.evaluate(f"window.matcViewer.setMesh('{mesh}')")
                started = time.perf_counter()
                shot = page.evaluate("window.matcViewer.capture()")
                webgl_ms = (time.perf_counter() - started) * 1000
                webgl = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
                webgl = webgl.reshape(size, size, 4)[..., :3].astype(int)
                view = View(mesh=mesh, size=size)
                renderer.render(built, view)  # warm: program link and texture upload
                started = time.perf_counter()
                image = renderer.render(built, view).image
                mesa_ms = (time.perf_counter() - started) * 1000
                mesa = (np.clip(image, 0, 1) * 255 + 0.5).astype(int)[..., :3]
                difference = np.abs(webgl - mesa)
                print(
                    f"{name:<22} {mesh:<9} {difference.mean():>6.3f} {difference.max():>5d}"
                    f" {(difference.max(axis=2) > 2).mean():>8.2%}"
                    f" {webgl_ms:>9.1f} {mesa_ms:>8.1f}"
                )
            page.close()
        server.stop()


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
    parser.add_argument("--no-agreement", action="store_true", help="skip the pixel comparison")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="matc-bench-viewer-"))
    shutil.copytree(ROOT / "examples" / "textures", folder / "textures")
    for example in (ROOT / "examples").glob("*.mat"):
        shutil.copyfile(example, folder / example.name)
    masks = (ROOT / "examples" / "masks.mat").read_text()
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
                for name, server in servers.items():
                    page = open_viewer(context, server, f"?size=800x600&mesh=teapot&aa={aa}")
                    result = fps(page, args.seconds)
                    rates[name] = result["fps"]
                    page.close()
                for name, rate in rates.items():
                    label = "Flat (baseline)" if name == "flat" else "RedWood (masks.mat)"
                    ratio = rate / rates["flat"]
                    print(f"{label:<22} {aa:>3} {rate:>7.1f} {1000 / rate:>9.1f} {ratio:>7.2f}x")

            print(f"\nSave -> new frame, masks.mat, {args.saves} saves (target 100 ms)")
            server = servers["masks"]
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
            if not args.no_agreement:
                agreement(context, folder)
            context.close()
            for server in servers.values():
                server.stop()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
