"""Compile-time benchmarks for matc (a benchmark script, not a test).

    .venv/bin/python bench/compile.py             # full run (a few minutes at most)
    .venv/bin/python bench/compile.py --quick     # smoke run: fewer repeats, sizes up to 10,000
    .venv/bin/python bench/compile.py --profile   # also cProfile the 10,000 and 100,000 cases

Three parts, each printed as a table (see bench/README.md):

1. examples: every examples/*.mat, time split by stage (parse, check = resolve +
   check, passes, codegen = GLSL + manifest), median of warm runs, in ms.
2. scaling: generated materials of 100 .. 100,000 IR nodes; per-stage time, total,
   time per node and time spent in the cyclic GC. Targets: time per node at
   100,000 within 1.5x of 1,000 (linear), and 1,000 nodes under 50 ms warm.
3. cold start: `matc build examples/basic.mat -o DIR` as a whole process against
   300 ms, beside `python -c pass`, and where start-up goes (`-X importtime`).

Targets print PASS or FAIL; the exit status is always 0.
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import gc
import os
import pstats
import random
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from matc import __version__
from matc.backends.glsl import generate
from matc.backends.glsl.manifest import GlslManifestTarget
from matc.backends.manifest import Manifest
from matc.check import CheckOptions, check
from matc.diagnostics import Diagnostic, sort_diagnostics
from matc.driver import compile_source
from matc.imports import ImportOptions, load_program, search_path
from matc.ir import TypedMaterial
from matc.passes import PassOptions, optimise
from matc.resolve import resolve
from matc.syntax.parser import parse
from matc.syntax.source import Source

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
# Synthetic sources claim a path inside examples/ (the file is never written), so
# their texture paths resolve against the real example textures.
SYNTHETIC_PATH = str(EXAMPLES / "synthetic.mat")
STAGES = ("parse", "check", "passes", "codegen")

LINEAR_RATIO = 1.5  # time per node at 100,000 vs 1,000
SMALL_SIZE, SMALL_BUDGET_MS = 1_000, 50.0  # warm
LARGE_SIZE = 100_000
Clock = Callable[[], float]  # time.perf_counter (wall) or, with --cpu, time.process_time
COLD_BUDGET_MS = 300.0  # `matc build examples/basic.mat`, whole process


# ---------------------------------------------------------------------------
# Time spent in the cyclic garbage collector
# ---------------------------------------------------------------------------


class GcClock:
    """Adds up the wall time of every collection (gc.callbacks) while running."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.collections = [0, 0, 0]
        self._started = 0.0
        self._running = False

    def _callback(self, phase: str, info: dict[str, int]) -> None:
        if not self._running:
            return
        if phase == "start":
            self._started = time.perf_counter()
        else:
            self.seconds += time.perf_counter() - self._started
            self.collections[info["generation"]] += 1

    @contextmanager
    def running(self) -> Iterator[None]:
        self.seconds, self.collections = 0.0, [0, 0, 0]
        self._running = True
        try:
            yield
        finally:
            self._running = False


GC_CLOCK = GcClock()
gc.callbacks.append(GC_CLOCK._callback)


# ---------------------------------------------------------------------------
# One compile, stage by stage: the calls of matc.driver.compile_source, plus the
# manifest that `matc build` writes
# ---------------------------------------------------------------------------


@dataclass
class Run:
    times: dict[str, float]  # seconds: per stage, "total", "gc"
    nodes: int  # IR nodes after resolve, all materials
    lean_nodes: int  # IR nodes after the passes
    diagnostics: tuple[Diagnostic, ...]
    gc_collections: tuple[int, int, int] = (0, 0, 0)


def compile_staged(source: Source, out_dir: str, clock: Clock = time.perf_counter) -> Run:
    t0 = clock()
    parsed = parse(source)
    t1 = clock()
    directory = os.path.dirname(source.path) if source.path else None
    broken = frozenset(parsed.broken_names)
    # The program: the file and what it imports (examples call std/ nodes).
    program = load_program(parsed.tree, source, broken, ImportOptions(search_path()))
    resolved = resolve(parsed.tree, directory, broken, program)
    results = [check(m, CheckOptions()) for m in resolved.materials]
    diagnostics = [*parsed.diagnostics, *program.diagnostics, *resolved.diagnostics]
    for result in results:
        diagnostics.extend(result.diagnostics)
    diagnostics = sort_diagnostics(diagnostics)
    t2 = clock()
    typed = [r.typed for r in results]
    if not typed or any(t is None for t in typed):
        shown = "; ".join(f"{d.code} {d.message}" for d in diagnostics[:3])
        raise SystemExit(f"{source.path} does not compile: {shown}")
    leans: list[TypedMaterial] = [optimise(t, PassOptions()) for t in typed if t is not None]
    t3 = clock()
    for lean in leans:
        shaders = generate(lean, program.sources, __version__)
        target = GlslManifestTarget()
        Manifest(lean, shaders.interface, source.path, __version__, target).text(out_dir)
    t4 = clock()
    return Run(
        {"parse": t1 - t0, "check": t2 - t1, "passes": t3 - t2, "codegen": t4 - t3},
        sum(len(m.nodes) for m in resolved.materials),
        sum(len(lean.ir.nodes) for lean in leans),
        tuple(diagnostics),
    )


def measure(
    make_source: Callable[[], Source],
    repeats: int,
    out_dir: str,
    use_gc: bool,
    clock: Clock = time.perf_counter,
) -> Run:
    """Medians over `repeats` warm runs, after one untimed run. A fresh Source
    each run, so nothing cached on it (line starts) carries over; a full
    collection before each run, so no run pays for the garbage of the last."""
    compile_staged(make_source(), out_dir)
    samples: list[Run] = []
    for _ in range(repeats):
        source = make_source()
        gc.collect()
        if not use_gc:
            gc.disable()
        try:
            with GC_CLOCK.running():
                run = compile_staged(source, out_dir, clock)
        finally:
            gc.enable()
        run.times["total"] = sum(run.times[s] for s in STAGES)
        run.times["gc"] = GC_CLOCK.seconds
        run.gc_collections = (*GC_CLOCK.collections,)  # type: ignore[assignment]
        samples.append(run)
    keys = (*STAGES, "total", "gc")
    median = {k: statistics.median(r.times[k] for r in samples) for k in keys}
    median["best"] = min(r.times["total"] for r in samples)
    last = samples[-1]
    return Run(median, last.nodes, last.lean_nodes, last.diagnostics, last.gc_collections)


def driver_total(
    source_text: str, path: str, repeats: int, clock: Clock = time.perf_counter
) -> float:
    """compile_source end to end (no manifest), median seconds: a cross-check."""
    compile_source(Source(path, source_text))
    times = []
    for _ in range(repeats):
        source = Source(path, source_text)
        gc.collect()
        start = clock()
        compile_source(source)
        times.append(clock() - start)
    return statistics.median(times)


# ---------------------------------------------------------------------------
# Synthetic materials
# ---------------------------------------------------------------------------

COLOR_MAPS = (
    "textures/wood.png",
    "textures/stone_diffuse.png",
    "textures/checker.png",
    "textures/leaf_diffuse.png",
    "textures/mask.png",
    "textures/stone_specular.png",
)
NORMAL_MAP = "textures/stone_normal.png"
SWIZZLES = {
    1: ("r", "x"),
    2: ("r", "g", "xy", "yx"),
    3: ("r", "b", "rg", "rgb", "bgr"),
    4: ("r", "a", "rg", "rgb", "bgr", "rgba", "gbr", "xyz"),
}


class Generator:
    """.mat text of about `target` IR nodes (counted as resolve makes them).

    Leaves are textures (some at scaled texture coordinates), float and colour
    constants, vec3 literals and two params; inner nodes are infix and called
    math, multiply-add, guarded divide, lerp (positional and named), clamp (with
    and without bounds), swizzles and unary nodes. Each binding reads first the
    oldest bindings nobody reads yet and otherwise one of the last 48, so every
    binding reaches the output through a realistic, local DAG; what is left
    unread at the end is summed pairwise into `color`. Widths are tracked so
    swizzles are valid and nothing narrows: no errors, no warnings."""

    def __init__(self, target: int, seed: int) -> None:
        self.target = target
        self.rng = random.Random(seed)
        self.lines: list[str] = []
        self.widths: dict[str, int] = {}
        self.order: list[str] = []
        self.pending: list[str] = []  # bound and not read yet, oldest first
        self.pending_at = 0
        self.nodes = 0

    def bind(self, prefix: str, expr: str, width: int, nodes: int, read: bool = False) -> str:
        """A binding; `read`: the caller reads it at once (it is not pending)."""
        name = f"{prefix}{len(self.order)}"
        self.lines.append(f"    {name} = {expr}")
        self.widths[name] = width
        self.order.append(name)
        if not read:
            self.pending.append(name)
        self.nodes += nodes
        return name

    def operand(self) -> str:
        if self.pending_at < len(self.pending):
            self.pending_at += 1
            return self.pending[self.pending_at - 1]
        return self.rng.choice(self.order[-48:])

    def number(self) -> str:
        return f"{self.rng.uniform(0.05, 0.95):.3f}"

    def leaf(self) -> None:
        rng = self.rng
        roll = rng.random()
        if roll < 0.35:  # texture + its default texcoord
            self.bind("tex", f'texture("{rng.choice(COLOR_MAPS)}")', 4, 2)
        elif roll < 0.55:  # texcoord, const, multiply; then the texture
            uv = self.bind("uv", f"texcoord() * {rng.randint(2, 16)}", 2, 3, read=True)
            self.bind("tex", f'texture("{rng.choice(COLOR_MAPS)}", uv: {uv})', 4, 1)
        elif roll < 0.8:
            self.bind("k", self.number(), 1, 1)
        elif roll < 0.92:
            self.bind("col", f"#{rng.randrange(1 << 24):06x}", 3, 1)
        else:
            self.bind("v", f"vec3({self.number()}, {self.number()}, {self.number()})", 3, 4)

    def inner(self) -> None:
        rng, w = self.rng, self.widths
        roll = rng.random()
        if roll < 0.30:
            a, b = self.operand(), self.operand()
            op = rng.choice(("+", "-", "*", "*", "+"))
            self.bind("n", f"{a} {op} {b}", max(w[a], w[b]), 1)
        elif roll < 0.42:
            a, b = self.operand(), self.operand()
            call = rng.choice(("add", "multiply", "max", "min", "subtract"))
            self.bind("n", f"{call}({a}, {b})", max(w[a], w[b]), 1)
        elif roll < 0.52:  # const, multiply, add
            a, b = self.operand(), self.operand()
            self.bind("n", f"{a} * {self.number()} + {b}", max(w[a], w[b]), 3)
        elif roll < 0.56:  # const, add, divide
            a, b = self.operand(), self.operand()
            self.bind("n", f"{a} / ({b} + 1)", max(w[a], w[b]), 3)
        elif roll < 0.68:  # swizzle, lerp
            a, b, t = self.operand(), self.operand(), self.operand()
            blend = f"{t}.{rng.choice(SWIZZLES[w[t]][:2])}"
            if rng.random() < 0.5:
                self.bind("mix", f"lerp({a}, {b}, {blend})", max(w[a], w[b]), 2)
            else:
                self.bind("mix", f"lerp(x: {a}, y: {b}, t: {blend})", max(w[a], w[b]), 2)
        elif roll < 0.78:  # clamp and two consts (defaults or given)
            a = self.operand()
            if rng.random() < 0.5:
                self.bind("sat", f"clamp({a})", w[a], 3)
            else:
                lo = rng.uniform(0.0, 0.3)
                self.bind("sat", f"clamp({a}, {lo:.2f}, {lo + 0.6:.2f})", w[a], 3)
        elif roll < 0.94:
            a = self.operand()
            swizzle = rng.choice(SWIZZLES[w[a]])
            self.bind("s", f"{a}.{swizzle}", len(swizzle), 1)
        else:
            a = self.operand()
            unary = rng.choice(("-{} + 1", "abs({})", "sqrt({})"))
            self.bind("u", unary.format(a), w[a], 3 if unary[0] == "-" else 1)

    def material(self) -> str:
        header = [
            "// Generated by bench/compile.py: a synthetic material for compile-time scaling.",
            f"material Synthetic{self.target} {{",
            "    shading blinn_phong",
            "    param tint: vec4 = vec4(1, 0.9, 0.8, 1)",
            "    param gloss: float = 32",
            "",
        ]
        self.nodes = 2  # the params
        self.bind("p", "tint * 1", 4, 2)
        ending = 2 + 3  # the normal map and the specular term
        while self.nodes < self.target - ending - len(self.unread()):
            if len(self.order) % 40 == 0:
                self.lines.append(f"    // section {len(self.order) // 40}")
            if self.rng.random() < 0.22 or len(self.order) < 4:
                self.leaf()
            else:
                self.inner()
        rest = self.unread()
        while len(rest) > 1:  # what nobody read yet, summed pairwise
            joined = [
                self.bind("fin", f"{a} + {b}", max(self.widths[a], self.widths[b]), 1)
                for a, b in zip(rest[::2], rest[1::2], strict=False)
            ]
            rest = joined + ([rest[-1]] if len(rest) % 2 else [])
        final = rest[0]
        bumps = self.bind("bumps", f'texture("{NORMAL_MAP}")', 4, 2)
        shine = self.bind("shine", f"{final}.r * 0.5", 1, 3)
        out = [
            "",
            "    output {",
            f"        color = {final}",
            f"        specular = {shine}",
            "        shininess = gloss",
            f"        normal = {bumps}",
            "    }",
            "}",
        ]
        return "\n".join(header + self.lines + out) + "\n"

    def unread(self) -> list[str]:
        return self.pending[self.pending_at :]


def synthetic(target: int, seed: int = 1) -> str:
    return Generator(target, seed).material()


def synthetic_source(text: str) -> Callable[[], Source]:
    return lambda: Source(SYNTHETIC_PATH, text)


# ---------------------------------------------------------------------------
# Printing
# ---------------------------------------------------------------------------


def table(title: str, headers: list[str], rows: list[list[str]]) -> None:
    """First column left-aligned, the others right-aligned."""
    widths = [max([len(h), *(len(r[i]) for r in rows)]) for i, h in enumerate(headers)]

    def line(cells: list[str]) -> str:
        return "  ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ).rstrip()

    print(f"\n{title}" if title else "")
    print(line(headers))
    print(line(["-" * w for w in widths]))
    for row in rows:
        print(line(row))


def ms(seconds: float, digits: int = 1) -> str:
    return f"{seconds * 1e3:.{digits}f}"


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def counts(diagnostics: tuple[Diagnostic, ...]) -> str:
    errors = sum(d.is_error for d in diagnostics)
    return f"{errors}/{len(diagnostics) - errors}"


# ---------------------------------------------------------------------------
# 1. The examples
# ---------------------------------------------------------------------------


def bench_examples(repeats: int, out_dir: str, use_gc: bool, clock: Clock) -> None:
    rows = []
    for path in sorted(EXAMPLES.glob("*.mat")):
        text = path.read_text(encoding="utf-8")
        if not parse(Source(str(path), text)).tree.materials:
            continue  # a file of scenes only (examples/scenes.mat): nothing to build
        make = functools.partial(Source, str(path), text)
        run = measure(make, repeats, out_dir, use_gc, clock)
        driver = driver_total(text, str(path), repeats, clock)
        rows.append(
            [path.name, str(run.nodes)]
            + [ms(run.times[s], 3) for s in STAGES]
            + [ms(run.times["total"], 3), ms(driver, 3), counts(run.diagnostics)]
        )
    table(
        f"1. Examples: compile time by stage in ms, median of {repeats} warm runs "
        "(driver = compile_source end to end, no manifest)",
        ["example", "nodes", *STAGES, "total", "driver", "err/warn"],
        rows,
    )


# ---------------------------------------------------------------------------
# 2. Scaling
# ---------------------------------------------------------------------------


def bench_scaling(
    sizes: list[int], repeats: dict[int, int], out_dir: str, use_gc: bool, clock: Clock
) -> None:
    runs: dict[int, Run] = {}
    rows = []
    for size in sizes:
        text = synthetic(size)
        run = measure(synthetic_source(text), repeats[size], out_dir, use_gc, clock)
        runs[size] = run
        rows.append(
            [f"{size:,}", f"{run.nodes:,}", f"{run.lean_nodes:,}", f"{text.count(chr(10)):,}"]
            + [ms(run.times[s]) for s in STAGES]
            + [
                ms(run.times["total"]),
                ms(run.times["best"]),
                f"{run.times['total'] / run.nodes * 1e6:.1f}",
                ms(run.times["gc"]),
                str(repeats[size]),
                counts(run.diagnostics),
            ]
        )
    table(
        "2. Synthetic materials: compile time by stage in ms, median of warm runs "
        f"(GC {'on' if use_gc else 'off'}; us/node = total / IR nodes after resolve; "
        "best = fastest run; gc = time inside the cyclic GC)",
        ["size", "IR nodes", "after passes", "lines", *STAGES]
        + ["total", "best", "us/node", "gc", "runs", "err/warn"],
        rows,
    )
    table(
        "   The same per node, in us (gc: collections of generation 0/1/2 in the last run)",
        ["size", *STAGES, "total", "gc", "collections"],
        [
            [f"{size:,}"]
            + [f"{run.times[k] / run.nodes * 1e6:.1f}" for k in (*STAGES, "total", "gc")]
            + ["/".join(map(str, run.gc_collections))]
            for size, run in runs.items()
        ],
    )

    def per_node(size: int, key: str = "total") -> float:
        return runs[size].times[key] / runs[size].nodes

    print()
    if SMALL_SIZE in runs:
        small = runs[SMALL_SIZE].times["total"] * 1e3
        print(
            f"   target: {SMALL_SIZE:,} nodes under {SMALL_BUDGET_MS:.0f} ms warm: "
            f"{small:.1f} ms  {verdict(small < SMALL_BUDGET_MS)}"
        )
    largest = max(runs)
    if SMALL_SIZE in runs and largest > SMALL_SIZE:
        ratio = per_node(largest) / per_node(SMALL_SIZE)
        note = "" if largest == LARGE_SIZE else f"  (quick run: the target is {LARGE_SIZE:,})"
        print(
            f"   target: time per node at {largest:,} vs {SMALL_SIZE:,} within "
            f"{LINEAR_RATIO}x (linear): {ratio:.2f}x  {verdict(ratio <= LINEAR_RATIO)}{note}"
        )
        by_stage = [
            f"{k} {per_node(largest, k) / per_node(SMALL_SIZE, k):.2f}x"
            for k in STAGES
            if per_node(SMALL_SIZE, k) > 0
        ]
        print("   ratio by stage: " + ", ".join(by_stage))
        if use_gc:
            without = {
                k: runs[k].times["total"] - runs[k].times["gc"] for k in (SMALL_SIZE, largest)
            }
            ratio = (without[largest] / runs[largest].nodes) / (
                without[SMALL_SIZE] / runs[SMALL_SIZE].nodes
            )
            share = runs[largest].times["gc"] / runs[largest].times["total"]
            print(
                f"   less the time inside the GC: {ratio:.2f}x "
                f"(the GC is {share:.0%} of the {largest:,}-node compile)"
            )


def bench_gc_off(sizes: list[int], repeats: dict[int, int], out_dir: str, clock: Clock) -> None:
    """The scaling run once more with the cyclic GC disabled: what is left is the
    compiler's own algorithmic cost."""
    rows = []
    runs = {}
    for size in sizes:
        source = synthetic_source(synthetic(size))
        run = measure(source, repeats[size], out_dir, use_gc=False, clock=clock)
        runs[size] = run
        rows.append(
            [f"{size:,}"]
            + [f"{run.times[k] / run.nodes * 1e6:.1f}" for k in (*STAGES, "total")]
            + [ms(run.times["total"]), str(repeats[size])]
        )
    table(
        "   GC disabled inside the timed runs: per node in us",
        ["size", *STAGES, "total", "total ms", "runs"],
        rows,
    )
    largest = max(runs)
    if SMALL_SIZE in runs and largest > SMALL_SIZE:
        ratio = (runs[largest].times["total"] / runs[largest].nodes) / (
            runs[SMALL_SIZE].times["total"] / runs[SMALL_SIZE].nodes
        )
        small = runs[SMALL_SIZE].times["total"] * 1e3
        print(
            f"\n   GC off: {largest:,} vs {SMALL_SIZE:,} per node {ratio:.2f}x "
            f"({verdict(ratio <= LINEAR_RATIO)} against {LINEAR_RATIO}x); "
            f"{SMALL_SIZE:,} nodes {small:.1f} ms ({verdict(small < SMALL_BUDGET_MS)} "
            f"against {SMALL_BUDGET_MS:.0f} ms)"
        )


# ---------------------------------------------------------------------------
# Profiles (--profile)
# ---------------------------------------------------------------------------

ProfileRow = tuple[int, float, float]  # calls, own seconds, cumulative seconds
Where = tuple[str, int, str]  # file, line, function


def profile_once(size: int, out_dir: str) -> dict[Where, ProfileRow]:
    """One profiled compile, GC disabled: cProfile would charge each collection
    to whichever function happened to allocate (the GC is measured above)."""
    make = synthetic_source(synthetic(size))
    compile_staged(make(), out_dir)
    source = make()
    gc.collect()
    gc.disable()
    profiler = cProfile.Profile()
    try:
        profiler.enable()
        compile_staged(source, out_dir)
        profiler.disable()
    finally:
        gc.enable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    return {key: (value[1], value[2], value[3]) for key, value in stats.items()}


def where(key: Where) -> str:
    file, line, function = key
    for anchor in (str(ROOT) + os.sep, "site-packages" + os.sep):
        if anchor in file:
            file = file.split(anchor, 1)[1]
    return function if file == "~" else f"{file}:{line}({function})"


def bench_profile(sizes: list[int], out_dir: str, top: int = 20) -> None:
    profiles = {size: profile_once(size, out_dir) for size in sizes}
    for size, stats in profiles.items():
        ranked = sorted(stats.items(), key=lambda item: -item[1][2])
        rows: list[list[str]] = []
        last = -1.0
        for key, (calls, own, cumulative) in ranked:
            if key[2] in ("compile_staged", "<listcomp>", "<genexpr>") or "disable" in key[2]:
                continue
            if abs(cumulative - last) <= 0.005 * last and own < 0.001:
                continue  # a wrapper around the row above (lark's parse chain)
            rows.append([where(key), f"{calls:,}", ms(own), ms(cumulative)])
            last = cumulative
            if len(rows) == top:
                break
        table(
            f"   cProfile, {size:,} nodes, GC off, top {top} by cumulative time "
            "(profiled, so several times slower)",
            ["function", "calls", "own ms", "cum ms"],
            rows,
        )
    if len(sizes) < 2:
        return
    small, large = min(sizes), max(sizes)
    growth = []
    for key, (calls, own, _cumulative) in profiles[large].items():
        before = profiles[small].get(key)
        if before is None or before[1] < 0.002:
            continue
        factor = (own / large) / (before[1] / small)
        growth.append((factor, key, before, (calls, own)))
    growth.sort(key=lambda item: -item[0])
    table(
        f"   Own time per node, {large:,} vs {small:,} nodes: the functions that grow most "
        "(1.0 = linear)",
        ["function", "growth", f"calls {small:,}", f"calls {large:,}", "own ms", "own ms"],
        [
            [where(key), f"{factor:.2f}x", f"{b[0]:,}", f"{a[0]:,}", ms(b[1]), ms(a[1])]
            for factor, key, b, a in growth[:10]
        ],
    )


# ---------------------------------------------------------------------------
# 3. Cold start
# ---------------------------------------------------------------------------

# Inside one process: how long the import, the grammar and the build take.
INSIDE = """\
import sys, time
t0 = time.perf_counter()
import matc.cli
t1 = time.perf_counter()
try:  # what a build loads of the grammar: the saved terminal table (no Lark)
    from matc.syntax.lexer import scanner
    scanner()
except ImportError:  # an older tree (a base run for comparison): Lark's cache
    try:
        from matc.syntax.lexer import grammar
        grammar()
    except ImportError:
        from matc.syntax.parser import _lark
        _lark()
t2 = time.perf_counter()
status = matc.cli.main(["build", "examples/basic.mat", "-o", sys.argv[1]])
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, status)
"""


def bytecode_note() -> str:
    """Whether a fresh process finds matc's modules compiled already."""
    import importlib.util

    import matc

    cached = os.path.exists(importlib.util.cache_from_source(matc.__file__))
    flag = os.environ.get("PYTHONDONTWRITEBYTECODE")
    return (
        f"PYTHONDONTWRITEBYTECODE={flag or '(unset)'}, "
        f"matc's bytecode {'is' if cached else 'is NOT'} cached beside its sources"
        + ("" if cached else ": every start compiles matc's modules from source")
    )


def cold_env(kind: str, prefix: str) -> dict[str, str]:
    env = dict(os.environ)
    if kind == "bytecode cached":  # a private cache, so nothing is written into the tree
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = prefix
    return env


def bench_cold(runs: int) -> None:
    python = sys.executable
    matc = Path(python).parent / "matc"
    if not matc.exists():
        print(f"\n3. Cold start: skipped, there is no {matc}")
        return
    kinds = ("as configured", "bytecode cached")
    labels = ("python -c pass", "python -c 'import matc.cli'", "matc build examples/basic.mat")
    samples: dict[tuple[str, str], list[float]] = {(k, n): [] for k in kinds for n in labels}
    inside: dict[str, list[list[float]]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory(prefix="matc-bench-") as scratch:
        out_dir, prefix = os.path.join(scratch, "out"), os.path.join(scratch, "pycache")
        commands = dict(
            zip(
                labels,
                (
                    [python, "-c", "pass"],
                    [python, "-c", "import matc.cli"],
                    [str(matc), "build", "examples/basic.mat", "-o", out_dir],
                ),
                strict=True,
            )
        )
        inside_command = [python, "-c", INSIDE, out_dir]
        envs = {k: cold_env(k, prefix) for k in kinds}
        for env in envs.values():  # warm the OS caches, lark's grammar cache and the pycache
            for command in [*commands.values(), inside_command]:
                subprocess.run(command, cwd=ROOT, env=env, check=True, capture_output=True)
        for _ in range(runs):  # interleaved, so drift hits every command alike
            for kind, env in envs.items():
                for label, command in commands.items():
                    start = time.perf_counter()
                    subprocess.run(command, cwd=ROOT, env=env, check=True, capture_output=True)
                    samples[kind, label].append(time.perf_counter() - start)
                done = subprocess.run(
                    inside_command, cwd=ROOT, env=env, check=True, capture_output=True, text=True
                )
                inside[kind].append([float(x) for x in done.stdout.split()[:3]])
        print(f"\n3. Cold start: whole processes, median of {runs} runs (after one untimed run)")
        print(f"   environment: {bytecode_note()}")
        print("   'bytecode cached': the same with a private PYTHONPYCACHEPREFIX, filled by the")
        print("   untimed run, as an installed matc would have")
        table(
            "",
            ["process", *(f"{k} ms" for k in kinds), "min / max (as configured)"],
            [
                [label]
                + [ms(statistics.median(samples[k, label])) for k in kinds]
                + [f"{ms(min(samples[kinds[0], label]))} / {ms(max(samples[kinds[0], label]))}"]
                for label in labels
            ],
        )
        print()
        for kind in kinds:
            base, build = (statistics.median(samples[kind, label]) for label in labels[::2])
            parts = [statistics.median(column) for column in zip(*inside[kind], strict=True)]
            rest = build - base - sum(parts)
            print(
                f"   {kind}: interpreter {ms(base, 0)} ms + import matc.cli {ms(parts[0], 0)} ms"
                f" + grammar {ms(parts[1], 0)} ms + build {ms(parts[2], 0)} ms"
                f" + the rest (exit, noise) {ms(rest, 0)} ms"
            )
        for kind in kinds:
            build = statistics.median(samples[kind, labels[2]])
            print(
                f"   target ({kind}): matc build examples/basic.mat under "
                f"{COLD_BUDGET_MS:.0f} ms: {ms(build, 0)} ms  "
                f"{verdict(build * 1e3 < COLD_BUDGET_MS)}"
            )
        importtime(python, {k: envs[k] for k in kinds})


def importtime(python: str, envs: dict[str, dict[str, str]], top: int = 8) -> None:
    """`-X importtime` grouped by top-level package, and the heaviest imports."""
    grouped: dict[str, dict[str, list[float]]] = {}
    entry_points: dict[str, tuple[int, str]] = {}  # package -> its biggest way in
    heaviest: list[tuple[int, int, str, str]] = []
    totals: dict[str, float] = {}
    for kind, env in envs.items():
        entries, parents = _importtime(python, env)
        totals[kind] = sum(own for own, _c, _d, _n in entries)
        for index, (own, cumulative, _depth, name) in enumerate(entries):
            package = _group(name)
            total = grouped.setdefault(package, {}).setdefault(kind, [0.0, 0])
            total[0] += own
            total[1] += 1
            parent = parents.get(index)
            if kind == "bytecode cached" and (parent is None or _group(parent) != package):
                best = entry_points.get(package)
                if best is None or cumulative > best[0]:
                    entry_points[package] = (cumulative, parent or "(top level)")
        if kind == "bytecode cached":
            heaviest = sorted(
                ((c, o, n, parents.get(i, "")) for i, (o, c, _d, n) in enumerate(entries)),
                reverse=True,
            )[:top]
    kinds = list(envs)
    table(
        "   python -X importtime -c 'import matc.cli', fastest of 3 runs per module, by package "
        "(own times summed; total "
        + ", ".join(f"{k} {totals[k] / 1e3:.0f} ms" for k in kinds)
        + ")",
        ["package", *(f"{k} ms" for k in kinds), "modules", "biggest import from"],
        [
            [package]
            + [f"{by_kind.get(k, [0.0])[0] / 1e3:.1f}" for k in kinds]
            + [str(int(by_kind[kinds[-1]][1])), entry_points.get(package, (0, ""))[1]]
            for package, by_kind in sorted(
                grouped.items(), key=lambda item: -item[1].get(kinds[-1], [0.0])[0]
            )
        ],
    )
    table(
        f"   The {top} heaviest imports, bytecode cached (cumulative: with what they import)",
        ["module", "cumulative ms", "own ms", "imported by"],
        [[n, f"{c / 1e3:.1f}", f"{o / 1e3:.1f}", p] for c, o, n, p in heaviest],
    )


def _group(module: str) -> str:
    package = module.split(".")[0]
    if package.startswith("__editable__"):
        return "(editable-install finder)"
    if package in ("matc", "numpy", "lark", "PIL"):
        return package
    return "(standard library, site)"


def _importtime(
    python: str, env: dict[str, str], runs: int = 3
) -> tuple[list[tuple[int, int, int, str]], dict[int, str]]:
    """(own us, cumulative us, depth, module) per import, children before their
    parent, the fastest of `runs` runs module by module; and each one's importer."""
    tries = [_importtime_once(python, env) for _ in range(runs)]
    fastest: dict[str, tuple[int, int]] = {}
    for entries in tries:
        for own, cumulative, _depth, name in entries:
            old = fastest.get(name, (own, cumulative))
            fastest[name] = (min(old[0], own), min(old[1], cumulative))
    entries = [(*fastest[name], depth, name) for _o, _c, depth, name in tries[0]]
    parents: dict[int, str] = {}
    waiting: list[int] = []  # entries whose importer has not been printed yet
    for index, (_own, _cumulative, depth, name) in enumerate(entries):
        while waiting and entries[waiting[-1]][2] > depth:
            parents[waiting.pop()] = name
        waiting.append(index)
    return entries, parents


def _importtime_once(python: str, env: dict[str, str]) -> list[tuple[int, int, int, str]]:
    done = subprocess.run(
        [python, "-X", "importtime", "-c", "import matc.cli"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    entries = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        own, cumulative, name = line[len("import time:") :].split("|", 2)
        depth = (len(name) - len(name.lstrip(" "))) // 2
        entries.append((int(own), int(cumulative), depth, name.strip()))
    return entries


# ---------------------------------------------------------------------------


def main() -> int:
    parser = argparse.ArgumentParser(description="matc compile-time benchmarks (not a test)")
    parser.add_argument(
        "--quick", action="store_true", help="smoke run: fewer repeats, sizes up to 10,000"
    )
    parser.add_argument(
        "--with-gc",
        action="store_true",
        help="keep the cyclic GC on in the timed runs (matc's driver pauses it while compiling)",
    )
    parser.add_argument(
        "--profile", action="store_true", help="cProfile the 10,000 and 100,000 node compiles"
    )
    parser.add_argument("--only", choices=("examples", "scaling", "cold"), help="one benchmark")
    parser.add_argument(
        "--cpu",
        action="store_true",
        help="time the warm compiles in this process's CPU time, not wall time (a busy machine)",
    )
    args = parser.parse_args()
    clock: Clock = time.process_time if args.cpu else time.perf_counter

    if args.quick:
        sizes = [100, 1_000, 10_000]
        repeats = {100: 5, 1_000: 5, 10_000: 2}
        example_repeats, cold_runs = 5, 3
    else:
        sizes = [100, 1_000, 10_000, 100_000]
        repeats = {100: 31, 1_000: 15, 10_000: 5, 100_000: 3}
        example_repeats, cold_runs = 21, 7
    use_gc = args.with_gc  # by default, time the stages as the driver runs them

    print(
        f"matc {__version__} compile benchmarks: Python {sys.version.split()[0]}, "
        f"{os.cpu_count()} CPUs, {'quick' if args.quick else 'full'} run, "
        f"GC {'on' if use_gc else 'paused, as matc.driver runs the stages'} in the timed runs, "
        f"{'CPU' if args.cpu else 'wall'} time"
    )
    print(f"load average at the start: {load()}")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="matc-bench-") as out_dir:
        if args.only in (None, "examples"):
            guarded("examples", bench_examples, example_repeats, out_dir, use_gc, clock)
        if args.only in (None, "scaling"):
            guarded("scaling", bench_scaling, sizes, repeats, out_dir, use_gc, clock)
            if use_gc:
                fewer = {size: max(2, count // 2) for size, count in repeats.items()}
                guarded("scaling, GC off", bench_gc_off, sizes, fewer, out_dir, clock)
            if args.profile:
                guarded("profile", bench_profile, [s for s in sizes if s >= 10_000], out_dir)
    if args.only in (None, "cold"):
        guarded("cold start", bench_cold, cold_runs)
    print(f"\nfinished in {time.perf_counter() - started:.0f} s; load average at the end: {load()}")
    if max(os.getloadavg()) > 0.5 * (os.cpu_count() or 1) + 0.5:
        print("note: other processes were busy during the run; expect inflated, noisy times")
    return 0


def guarded(name: str, bench: Callable[..., None], *args: object) -> None:
    """Run one benchmark; a failure is reported, and the others still run."""
    try:
        bench(*args)
    except (Exception, SystemExit) as error:  # a benchmark, not a test: always exit 0
        detail = error.stderr if isinstance(error, subprocess.CalledProcessError) else ""
        print(f"\n[{name}] did not run to the end: {error} {detail or ''}".rstrip())


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


if __name__ == "__main__":
    sys.exit(main())
