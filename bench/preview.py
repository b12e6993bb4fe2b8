"""Preview render times (not a test): a 512 x 512 sphere of every example
material after start-up, against the 150 ms target, and the start-up of
`matc preview` as a whole process, reported separately.

    .venv/bin/python bench/preview.py [--runs 7] [--size 512]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from matc.driver import compile_source, load  # noqa: E402
from matc.preview.render import Renderer, View  # noqa: E402
from matc.preview.session import built_materials  # noqa: E402


def median_ms(action: object, runs: int) -> tuple[float, float]:
    assert callable(action)
    action()  # warm: shader compile caches, texture decode cache
    samples = []
    for _ in range(runs):
        started = time.perf_counter()
        action()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples) * 1000, min(samples) * 1000


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--size", type=int, default=512)
    args = parser.parse_args()
    started = time.perf_counter()
    renderer = Renderer()
    context_ms = (time.perf_counter() - started) * 1000
    print(
        f"GL: {renderer.ctx.info['GL_RENDERER']} ({renderer.ctx.info['GL_VERSION']}); "
        f"context created in {context_ms:.0f} ms"
    )
    print(
        f"\n{args.size} x {args.size} sphere, median of {args.runs} renders after one warm-up "
        "(program link, texture upload, draw, read back; target 150 ms)"
    )
    print(f"{'material':<14} {'median ms':>9} {'best ms':>8}  target")
    for path in sorted((ROOT / "examples").glob("*.mat")):
        source, _ = load(str(path))
        view = View(mesh="sphere", size=args.size)
        for material in built_materials(compile_source(source)):
            median, best = median_ms(lambda m=material, v=view: renderer.render(m, v), args.runs)
            verdict = "PASS" if median < 150 else "FAIL"
            print(f"{material.manifest['material']:<14} {median:>9.1f} {best:>8.1f}  {verdict}")
    with tempfile.TemporaryDirectory() as folder:
        matc = str(Path(sys.executable).parent / "matc")
        command = [
            matc,
            "preview",
            str(ROOT / "examples" / "masks.mat"),
            "-o",
            os.path.join(folder, "p.png"),
            "--size",
            str(args.size),
        ]
        baseline = [sys.executable, "-c", "pass"]
        whole, _ = median_ms(lambda: subprocess.run(command, check=True), 5)
        python, _ = median_ms(lambda: subprocess.run(baseline, check=True), 5)
    print(
        f"\nwhole process `matc preview masks.mat --size {args.size}`: {whole:.0f} ms "
        f"(python -c pass: {python:.0f} ms; the rest is imports, EGL context, compile, render)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
