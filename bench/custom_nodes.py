"""Custom nodes: what a call costs (a benchmark script, not a test).

    .venv/bin/python bench/custom_nodes.py            # 15 timed runs each
    .venv/bin/python bench/custom_nodes.py --runs 5

Two parts (issue 12's measures), each printed as a table:

1. compile time: a material that calls a 50-binding custom node 100 times
   (each call at other inputs, so the optimiser merges none) against its
   hand-inlined twin (the same bindings written out 100 times), in the same
   run, alternating, median of warm `matc.driver.compile_source` runs (GLSL
   4.00, its manifest untouched). Target: the calls within 1.2x of the twin.
2. fragment-shader size, bytes and lines, of the calls' build with the
   function emission on (one function, 100 calls) and off
   (GlslOptions(functions=False): every call inline), and the twin's.

Prints PASS or FAIL for the target; the exit status is always 0.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time

from matc.backends.glsl import GlslOptions, generate
from matc.driver import Compilation, compile_source
from matc.syntax.source import Source

BINDINGS = 50
CALLS = 100
RATIO = 1.2  # the calls' compile time vs the twin's


def _body(x: str, y: str, prefix: str) -> list[str]:
    """The node's bindings over inputs `x`, `y`, each binding named prefix+k."""
    lines = []
    for k in range(BINDINGS):
        a = f"{prefix}{k - 1}" if k else x
        b = f"{prefix}{k - 2}" if k > 1 else y
        op = ("{a} * 1.01 + {b}", "lerp({a}, {b}, 0.25)", "{a} - {b} * 0.5", "clamp({a} + {b})")
        lines.append(f"{prefix}{k} = " + op[k % len(op)].format(a=a, b=b))
    return lines


def called() -> str:
    body = "\n".join(f"    {line}" for line in _body("x", "y", "b"))
    node = f"node Big(x: float, y: float) -> float {{\n{body}\n    return b{BINDINGS - 1}\n}}\n"
    calls = [f"    v{i} = Big(p + {i}.5, p * {i}.25)" for i in range(CALLS)]
    return node + _material(calls)


def inlined() -> str:
    lines = []
    for i in range(CALLS):
        lines += _body(f"(p + {i}.5)", f"(p * {i}.25)", f"c{i}_b")
        lines.append(f"v{i} = c{i}_b{BINDINGS - 1}")
    return _material([f"    {line}" for line in lines])


def _material(lines: list[str]) -> str:
    total = " + ".join(f"v{i}" for i in range(CALLS))
    head = "material M {\n    shading unlit\n    param p: float = 0.5\n"
    return head + "\n".join(lines) + f"\n    output {{ color = vec3({total}) * 0.001 }}\n}}\n"


def _compiled(text: str) -> Compilation:
    compilation = compile_source(Source("bench.mat", text))
    assert compilation.ok, compilation.diagnostics[:3]
    return compilation


def _timed(text: str) -> float:
    gc.collect()
    start = time.perf_counter()
    _compiled(text)
    return time.perf_counter() - start


def compile_times(runs: int) -> dict[str, list[float]]:
    """Alternating warm runs of both, so load on the machine falls on both alike."""
    texts = {"100 calls": called(), "hand-inlined": inlined()}
    times: dict[str, list[float]] = {name: [] for name in texts}
    for text in texts.values():
        _compiled(text)  # warm
    for _ in range(runs):
        for name, text in texts.items():
            times[name].append(_timed(text))
    return times


def sizes() -> list[tuple[str, str]]:
    """(label, fragment shader) for the size table."""
    build = _compiled(called()).builds[0]
    source = Source("bench.mat", "")
    off = generate(build.material, source, options=GlslOptions(functions=False))
    twin = _compiled(inlined()).builds[0]
    return [
        ("100 calls, functions on", build.shaders.fragment),
        ("100 calls, functions off", off.fragment),
        ("hand-inlined", twin.shaders.fragment),
    ]


def _table(header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(row: list[str]) -> str:
        cells = zip(row, widths, strict=True)
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(cells))

    print(line(header))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print(line(row))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    runs = parser.parse_args().runs
    print(f"1. Compile time, ms: a {BINDINGS}-binding node called {CALLS} times vs its twin")
    times = compile_times(runs)
    medians = {name: statistics.median(t) * 1000 for name, t in times.items()}
    _table(
        ["material", "median", "best", "runs"],
        [
            [name, f"{medians[name]:.1f}", f"{min(t) * 1000:.1f}", str(len(t))]
            for name, t in times.items()
        ],
    )
    ratio = medians["100 calls"] / medians["hand-inlined"]
    verdict = "PASS" if ratio <= RATIO else "FAIL"
    print(f"   target: the calls within {RATIO}x of the twin: {ratio:.2f}x  {verdict}")
    print()
    print("2. Fragment-shader size")
    _table(
        ["shader", "bytes", "lines"],
        [[label, str(len(text.encode())), str(text.count("\n"))] for label, text in sizes()],
    )


if __name__ == "__main__":
    main()
