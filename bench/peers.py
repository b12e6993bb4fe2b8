"""matc against MaterialX's ShaderGen on the same graphs (issue 16, target 1).

    .venv/bin/python bench/peers.py              # 1,000 and 10,000 nodes, chain and mixed
    .venv/bin/python bench/peers.py --rounds 5   # fewer rounds (noisier)
    .venv/bin/python bench/peers.py --sizes 1000 --graphs chain

Each graph is built twice from one list of steps: as a `.mat` material and as a
MaterialX document (a node graph whose output is the colour). Two graphs:

- chain: a texture feeding N alternating add- and multiply-by-constant nodes;
- mixed: textures (some at scaled texture coordinates), lerps whose blend is one
  channel of an earlier value (a swizzle; MaterialX's `extract`), products and
  sums of two values, products with float params (MaterialX's node-graph
  inputs) and sums and products with constants. Every step reads the step
  before it (a texture is added to it or multiplied into it at once), so every
  node reaches the output.

N counts MaterialX's nodes (its `image`, `mix`, `extract`, ... elements). One
round times each peer once, from text to fragment shader, in alternating order:
MaterialX `readFromXmlString` into a new document that shares the loaded standard
library, then `GlslShaderGenerator.generate` with one warm `GenContext`; matc
`matc.driver.compile_source` on a new `Source` (its fragment shader, as
`matc build` would write it, for the default glsl400 target). Both run in this
process, warm (one untimed run each first), after `gc.collect()`, timed in wall
time (with --cpu, this process's CPU time: steadier on a busy machine). The table
gives the medians, the time per node and the ratio matc / MaterialX; the target
is a ratio <= 1 (PASS). The exit status is always 0.
"""

from __future__ import annotations

import argparse
import gc
import random
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import MaterialX as mx  # type: ignore[import-untyped]
import MaterialX.PyMaterialXGenGlsl as mx_glsl  # type: ignore[import-untyped]
import MaterialX.PyMaterialXGenShader as mx_gen  # type: ignore[import-untyped]

from matc.driver import compile_source
from matc.syntax.source import Source

ROOT = Path(__file__).resolve().parent.parent
# The .mat text claims a path in examples/ (never written) so its textures resolve.
MAT_PATH = str(ROOT / "examples" / "peers.mat")
TEXTURES = ("textures/wood.png", "textures/stone_diffuse.png", "textures/checker.png")
CHANNELS = "rgb"  # a swizzle's letter; MaterialX's extract index is its position


# ---------------------------------------------------------------------------
# One graph, written both ways
# ---------------------------------------------------------------------------


@dataclass
class Graph:
    """Bindings of a `.mat` material and the matching MaterialX elements."""

    name: str
    mat: list[str] = field(default_factory=list)  # binding lines
    params: list[str] = field(default_factory=list)  # `param` lines
    mtlx: list[str] = field(default_factory=list)  # node elements
    inputs: list[str] = field(default_factory=list)  # node-graph <input> elements
    nodes: int = 0  # MaterialX nodes
    last: str = ""

    def node(self, name: str, mat: str, element: str, count: int = 1) -> str:
        self.mat.append(f"    {name} = {mat}")
        self.mtlx.append(f"  {element}")
        self.nodes += count
        self.last = name
        return name

    def texture(self, name: str, path: str, scale: int | None) -> str:
        file = f'<input name="file" type="filename" value="{path}"/>'
        if scale is None:
            image = f'<image name="{name}" type="color3">{file}</image>'
            return self.node(name, f'texture("{path}").rgb', image)
        self.mtlx.append(f'  <texcoord name="{name}_uv0" type="vector2"/>')
        self.mtlx.append(
            f'  <multiply name="{name}_uv" type="vector2">'
            f'<input name="in1" type="vector2" nodename="{name}_uv0"/>'
            f'<input name="in2" type="float" value="{scale}"/></multiply>'
        )
        texcoord = f'<input name="texcoord" type="vector2" nodename="{name}_uv"/>'
        image = f'<image name="{name}" type="color3">{file}{texcoord}</image>'
        return self.node(name, f'texture("{path}", uv: texcoord() * {scale}).rgb', image, 3)

    def binary(self, name: str, op: str, a: str, b: str) -> str:
        """a (+ or *) b, b a colour binding."""
        node = "add" if op == "+" else "multiply"
        element = (
            f'<{node} name="{name}" type="color3">'
            f'<input name="in1" type="color3" nodename="{a}"/>'
            f'<input name="in2" type="color3" nodename="{b}"/></{node}>'
        )
        return self.node(name, f"{a} {op} {b}", element)

    def scalar(self, name: str, op: str, a: str, value: float | str) -> str:
        """a (+ or *) a float: a constant, or a param given by its name."""
        node = "add" if op == "+" else "multiply"
        nodedef = "ND_add_color3FA" if op == "+" else "ND_multiply_color3FA"
        if isinstance(value, str):
            in2, text = f'interfacename="{value}"', value
        else:
            in2, text = f'value="{value}"', f"{value}"
        element = (
            f'<{node} name="{name}" type="color3" nodedef="{nodedef}">'
            f'<input name="in1" type="color3" nodename="{a}"/>'
            f'<input name="in2" type="float" {in2}/></{node}>'
        )
        return self.node(name, f"{a} {op} {text}", element)

    def lerp(self, name: str, a: str, b: str, t: str, channel: int) -> str:
        """lerp(a, b, t.channel): MaterialX's mix(fg = b, bg = a, mix = extract)."""
        self.mtlx.append(
            f'  <extract name="{name}_t" type="float">'
            f'<input name="in" type="color3" nodename="{t}"/>'
            f'<input name="index" type="integer" value="{channel}"/></extract>'
        )
        element = (
            f'<mix name="{name}" type="color3">'
            f'<input name="fg" type="color3" nodename="{b}"/>'
            f'<input name="bg" type="color3" nodename="{a}"/>'
            f'<input name="mix" type="float" nodename="{name}_t"/></mix>'
        )
        return self.node(name, f"lerp({a}, {b}, {t}.{CHANNELS[channel]})", element, 2)

    def param(self, name: str, value: float) -> str:
        self.params.append(f"    param {name}: float = {value}")
        self.inputs.append(f'  <input name="{name}" type="float" value="{value}"/>')
        return name

    def mat_text(self) -> str:
        head = [f"material {self.name} {{", "    shading unlit", *self.params, ""]
        tail = ["", "    output {", f"        color = {self.last}", "    }", "}"]
        return "\n".join(head + self.mat + tail) + "\n"

    def mtlx_text(self) -> str:
        output = f'  <output name="out" type="color3" nodename="{self.last}"/>'
        body = [*self.inputs, *self.mtlx, output]
        head = ['<?xml version="1.0"?>', '<materialx version="1.39">', '<nodegraph name="G">']
        return "\n".join([*head, *body, "</nodegraph>", "</materialx>"]) + "\n"


def chain(size: int) -> Graph:
    """A texture, then `size` nodes alternating + and * by a constant."""
    graph = Graph(f"Chain{size}")
    graph.nodes = -1  # the texture is not one of the `size`
    value = graph.texture("n0", TEXTURES[0], None)
    for i in range(1, size + 1):
        op = "+" if i % 2 else "*"
        constant = 0.125 if op == "+" else 0.75
        value = graph.scalar(f"n{i}", op, value, constant)
    return graph


def mixed(size: int, seed: int = 16) -> Graph:
    """Textures, lerps with a swizzled blend, params and constants, about `size` nodes."""
    rng = random.Random(seed)
    graph = Graph(f"Mixed{size}")
    values = [graph.texture("n0", TEXTURES[0], None)]
    while graph.nodes < size:
        name, prev = f"n{len(values)}", values[-1]
        recent = values[-32:]
        roll = rng.random()
        if roll < 0.15:  # a texture, multiplied into or added to the value so far
            scale = rng.choice((None, None, 2, 4))
            texture = graph.texture(f"t{len(values)}", rng.choice(TEXTURES), scale)
            value = graph.binary(name, rng.choice("+*"), prev, texture)
        elif roll < 0.40:
            value = graph.lerp(name, prev, rng.choice(recent), rng.choice(recent), rng.randrange(3))
        elif roll < 0.60:
            value = graph.binary(name, rng.choice("+*"), prev, rng.choice(recent))
        elif roll < 0.70:
            param = graph.param(f"p{len(graph.params)}", round(rng.uniform(0.5, 1.5), 3))
            value = graph.scalar(name, "*", prev, param)
        else:
            op = rng.choice("+*")
            constant = round(rng.uniform(0.05, 0.3) if op == "+" else rng.uniform(0.6, 0.99), 3)
            value = graph.scalar(name, op, prev, constant)
        values.append(value)
    return graph


GRAPHS: dict[str, Callable[[int], Graph]] = {"chain": chain, "mixed": mixed}


# ---------------------------------------------------------------------------
# The two peers: text in, fragment shader out
# ---------------------------------------------------------------------------


class MaterialX:
    """ShaderGen's GLSL generator with one warm context and the standard library loaded once."""

    def __init__(self) -> None:
        search = mx.getDefaultDataSearchPath()
        self.library = mx.createDocument()
        mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, self.library)
        self.generator = mx_glsl.GlslShaderGenerator.create()
        self.context = mx_gen.GenContext(self.generator)
        self.context.registerSourceCodeSearchPath(search)

    def fragment(self, text: str) -> str:
        document = mx.createDocument()
        mx.readFromXmlString(document, text)
        document.setDataLibrary(self.library)
        output = document.getNodeGraph("G").getOutput("out")
        shader = self.generator.generate("G", output, self.context)
        return str(shader.getSourceCode(mx_gen.PIXEL_STAGE))


def matc_fragment(text: str) -> str:
    compilation = compile_source(Source(MAT_PATH, text))
    if not compilation.ok:
        shown = "; ".join(f"{d.code} {d.message}" for d in compilation.diagnostics[:3])
        raise SystemExit(f"the .mat text does not compile: {shown}")
    return compilation.builds[0].shaders.fragment


Clock = Callable[[], float]  # time.perf_counter (wall) or, with --cpu, time.process_time


def timed(run: Callable[[str], str], text: str, clock: Clock) -> float:
    gc.collect()
    start = clock()
    run(text)
    return clock() - start


@dataclass
class Result:
    graph: str
    nodes: int
    matc: float  # median seconds
    materialx: float

    @property
    def ratio(self) -> float:
        return self.matc / self.materialx


def compare(graph: Graph, rounds: int, peer: MaterialX, clock: Clock) -> Result:
    """Interleaved rounds, the order swapped every round, after one warm-up each."""
    mat, xml = graph.mat_text(), graph.mtlx_text()
    runs: dict[str, tuple[Callable[[str], str], str]] = {
        "matc": (matc_fragment, mat),
        "materialx": (peer.fragment, xml),
    }
    times: dict[str, list[float]] = {name: [] for name in runs}
    for run, text in runs.values():
        run(text)
    for index in range(rounds):
        order = list(runs) if index % 2 == 0 else list(reversed(runs))
        for name in order:
            times[name].append(timed(*runs[name], clock))
    medians = {name: statistics.median(samples) for name, samples in times.items()}
    return Result(graph.name, graph.nodes, medians["matc"], medians["materialx"])


def print_table(results: list[Result]) -> None:
    headers = ("graph", "nodes", "matc ms", "mtlx ms", "matc us/node", "mtlx us/node", "ratio", "")
    rows = [
        (
            r.graph,
            f"{r.nodes:,}",
            f"{r.matc * 1e3:.1f}",
            f"{r.materialx * 1e3:.1f}",
            f"{r.matc / r.nodes * 1e6:.1f}",
            f"{r.materialx / r.nodes * 1e6:.1f}",
            f"{r.ratio:.2f}",
            "PASS" if r.ratio <= 1.0 else "FAIL",
        )
        for r in results
    ]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(headers)]
    for cells in (headers, tuple("-" * w for w in widths), *rows):
        print("  ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True)).rstrip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000])
    parser.add_argument("--graphs", nargs="+", choices=sorted(GRAPHS), default=sorted(GRAPHS))
    parser.add_argument(
        "--cpu", action="store_true", help="this process's CPU time, not wall time (a busy machine)"
    )
    args = parser.parse_args()
    clock: Clock = time.process_time if args.cpu else time.perf_counter
    peer = MaterialX()
    kind = "CPU" if args.cpu else "wall"
    print(f"MaterialX {mx.__version__}; {args.rounds} interleaved rounds, medians of {kind} time")
    results = [
        compare(GRAPHS[name](size), args.rounds, peer, clock)
        for name in args.graphs
        for size in args.sizes
    ]
    print_table(results)


if __name__ == "__main__":
    main()
