"""`matc graph` timings (a benchmark script, not a test).

    .venv/bin/python bench/graph.py [--runs 5] [--sizes 10,100,1000]

For synthetic materials of about 10, 100 and 1,000 drawn nodes (bench/compile.py's
generator: textures, constants, params, infix and called math, lerp, clamp,
swizzles; its size is tuned until the diagram has the wanted number of nodes),
it prints the median time of

- graph: the node graph from the checked IR (matc.graph.build.build_graph),
- DOT: the DOT text from the graph (matc.graph.dot.to_dot),
- JSON: the JSON text (to_json), and import: JSON -> .mat text (from_json + to_mat),
- layout: `dot -Tsvg` as a process (layout and SVG rendering; what `matc graph
  -o out.svg` waits for), and `dot -Tpng` once,

with the compile itself (compile_source) beside them for scale. Every timed run
comes after one untimed run. It always exits 0; when Graphviz is missing the
layout columns say so.
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from matc.driver import compile_source  # noqa: E402
from matc.graph.build import build_graph  # noqa: E402
from matc.graph.dot import DotOptions, to_dot  # noqa: E402
from matc.graph.json_io import from_json, to_json  # noqa: E402
from matc.graph.to_mat import to_mat  # noqa: E402
from matc.syntax.source import Source  # noqa: E402

SYNTHETIC_PATH = str(ROOT / "examples" / "synthetic.mat")  # never written


def _generator() -> Callable[[int, int], str]:
    spec = importlib.util.spec_from_file_location("bench_compile", ROOT / "bench" / "compile.py")
    assert spec is not None and spec.loader is not None
    module = sys.modules.get("bench_compile") or importlib.util.module_from_spec(spec)
    if "bench_compile" not in sys.modules:
        sys.modules["bench_compile"] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
    synthetic: Callable[[int, int], str] = module.synthetic
    return synthetic


def material_of_size(drawn: int, seed: int = 1) -> tuple[str, int, int]:
    """.mat text whose diagram has about `drawn` nodes: (text, IR nodes, drawn nodes)."""
    synthetic = _generator()
    target = max(8, drawn * 3 // 2)
    best: tuple[str, int, int] | None = None
    for _ in range(6):
        text = synthetic(target, seed)
        compilation = compile_source(Source(SYNTHETIC_PATH, text))
        if not compilation.ok:
            raise RuntimeError("the synthetic material does not compile")
        material = compilation.analysis.checked[0]
        count = sum(
            len(m.nodes) for m in build_graph(compilation.analysis.source, [material]).materials
        )
        if best is None or abs(count - drawn) < abs(best[2] - drawn):
            best = (text, len(material.nodes), count)
        if abs(count - drawn) <= max(1, drawn // 20):
            break
        target = max(8, round(target * drawn / max(count, 1)))
    assert best is not None
    return best


def median_ms(action: Callable[[], object], runs: int) -> float:
    action()
    samples = []
    for _ in range(runs):
        started = time.perf_counter()
        action()
        samples.append(time.perf_counter() - started)
    return statistics.median(samples) * 1000


def run_dot(dot: str, form: str, text: str) -> None:
    done = subprocess.run(
        [dot, f"-T{form}"], input=text.encode(), capture_output=True, cwd=ROOT, check=False
    )
    if done.returncode != 0:
        raise RuntimeError(done.stderr.decode(errors="replace").strip()[-200:])


def row(size: int, runs: int, dot: str | None) -> str:
    text, ir_nodes, drawn = material_of_size(size)
    compilation = compile_source(Source(SYNTHETIC_PATH, text))
    source, checked = compilation.analysis.source, compilation.analysis.checked
    graph = build_graph(source, checked)
    options = DotOptions(base_dir=str(ROOT), source_name="synthetic.mat")
    dot_text = to_dot(graph, options)
    json_text = to_json(graph)
    edges = sum(len(m.edges) for m in graph.materials)
    times = [
        median_ms(lambda: compile_source(Source(SYNTHETIC_PATH, text)), runs),
        median_ms(lambda: build_graph(source, checked), runs),
        median_ms(lambda: to_dot(graph, options), runs),
        median_ms(lambda: to_json(graph), runs),
        median_ms(lambda: to_mat(from_json(json_text)), runs),
    ]
    cells = [f"{times[0]:>8.1f}"] + [f"{t:>7.1f}" for t in times[1:]]
    if dot:
        layout_runs = runs if size <= 200 else max(1, runs // 3)
        svg = median_ms(lambda: run_dot(dot, "svg", dot_text), layout_runs)
        started = time.perf_counter()
        run_dot(dot, "png", dot_text)
        png = (time.perf_counter() - started) * 1000
        layout = f"{svg:>10.0f} {png:>10.0f}"
    else:
        layout = f"{'no dot':>10} {'no dot':>10}"
    size_kib = len(dot_text.encode()) / 1024
    return (
        f"{drawn:>6} {ir_nodes:>6} {edges:>6} " + " ".join(cells) + f" {layout}  {size_kib:>7.1f}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--sizes", default="10,100,1000")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    dot = shutil.which("dot")
    version = "missing"
    if dot:
        done = subprocess.run([dot, "-V"], capture_output=True, text=True, check=False)
        version = (done.stderr or done.stdout).strip()
    print(f"Graphviz: {version}")
    print(f"median of {args.runs} warm runs, ms (layout: one process per run)")
    header = (
        f"{'nodes':>6} {'IR':>6} {'edges':>6} {'compile':>8} {'graph':>7} {'DOT':>7} "
        f"{'JSON':>7} {'import':>7} {'dot -Tsvg':>10} {'dot -Tpng':>10}  DOT KiB"
    )
    print(header)
    print("-" * len(header))
    for size in sizes:
        try:
            print(row(size, args.runs, dot))
        except Exception as error:  # a benchmark reports, it does not fail
            print(f"{size:>6}  failed: {type(error).__name__}: {error}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
