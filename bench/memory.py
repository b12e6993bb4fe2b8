"""Peak memory of a compile (not a test): issue 16's target 7, compile side.

    .venv/bin/python bench/memory.py [--sizes 1000,10000,100000] [--top 0]

Each size is bench/compile.py's synthetic material of that many IR nodes,
compiled by `matc.driver.compile_source` (GLSL 4.00, its manifest text read)
in a process of its own, so nothing another size allocated is counted. The
child prints its peak resident set (`ru_maxrss`) after importing matc and
reading the text, and again after the compile; the difference is the
compile's, and per node it should stay flat as the size grows. With --top N
the child also runs the compile again under tracemalloc and lists the N
source lines that held the most memory at the peak (slow: several times the
compile).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SYNTHETIC_PATH = str(ROOT / "examples" / "synthetic.mat")  # never written: textures resolve


def synthetic(size: int) -> str:
    """bench/compile.py's synthetic material of `size` IR nodes."""
    spec = importlib.util.spec_from_file_location("bench_compile", ROOT / "bench" / "compile.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_compile"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    text: str = module.synthetic(size)
    return text


def peak_kib() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux


def child(text_path: str, top: int) -> None:
    """In the measured process: the compile's peak, as one JSON line."""
    from matc.driver import compile_source
    from matc.syntax.source import Source

    text = Path(text_path).read_text()
    before = peak_kib()
    compilation = compile_source(Source(SYNTHETIC_PATH, text))
    assert compilation.ok, "the synthetic material does not compile"
    compilation.builds[0].manifest.text(os.path.dirname(SYNTHETIC_PATH))
    nodes = len(compilation.analysis.checked[0].nodes)
    result: dict[str, object] = {"nodes": nodes, "before": before, "after": peak_kib()}
    if top:
        result["top"] = traced(text, top)
    print(json.dumps(result))


def traced(text: str, top: int) -> list[str]:
    import tracemalloc

    from matc.driver import compile_source
    from matc.syntax.source import Source

    tracemalloc.start()
    compilation = compile_source(Source(SYNTHETIC_PATH, text))
    snapshot = tracemalloc.take_snapshot()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del compilation
    held = sum(stat.size for stat in snapshot.statistics("filename"))
    lines = [
        f"tracemalloc: peak {peak / 2**20:.1f} MiB, held with the result"
        f" {held / 2**20:.1f} MiB; by line:"
    ]
    for stat in snapshot.statistics("lineno")[:top]:
        frame = stat.traceback[0]
        where = os.path.relpath(frame.filename, ROOT)
        lines.append(
            f"  {stat.size / 2**20:7.1f} MiB  {stat.count:>8,} blocks  {where}:{frame.lineno}"
        )
    return lines


def measure(size: int, top: int, folder: str) -> dict[str, Any]:
    text_path = os.path.join(folder, f"synthetic{size}.mat")
    Path(text_path).write_text(synthetic(size))
    command = [sys.executable, __file__, "--child", text_path, "--top", str(top)]
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="1000,10000,100000")
    parser.add_argument("--top", type=int, default=0, help="list the N lines holding most")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.top)
        return 0
    print("Peak RSS of compile_source (GLSL 4.00), one process per size")
    print(f"{'nodes':>8} {'start MiB':>10} {'peak MiB':>9} {'compile MiB':>12} {'KiB/node':>9}")
    with tempfile.TemporaryDirectory() as folder:
        for size in (int(s) for s in args.sizes.split(",")):
            result = measure(size, args.top, folder)
            nodes, before, after = (int(result[k]) for k in ("nodes", "before", "after"))
            print(
                f"{nodes:>8,} {before / 1024:>10.1f} {after / 1024:>9.1f}"
                f" {(after - before) / 1024:>12.1f} {(after - before) / nodes:>9.2f}"
            )
            for line in result.get("top", []):
                print(f"    {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
