"""A big material in the preview's driver (not a test): issue 16, target 4's
`matc preview` half. For bench/peers.py's graphs of N nodes, matc's GLSL 4.00
shaders and MaterialX ShaderGen's GLSL for the same graph are each handed to
the GL driver that `matc preview` uses (moderngl on EGL: Mesa's llvmpipe here):

    .venv/bin/python bench/preview_link.py [--sizes 1000,10000] [--peer-sizes 1000]

Per row: generate (text to shaders, in this process: matc's compile_source,
or MaterialX's readFromXmlString + generate), link (`ctx.program`: compile and
link both stages) and first draw (one 512 x 512 draw of a triangle that covers
the target with the new program, then a read back of one pixel; Mesa compiles
the fragment shader's machine code at its first draw). For matc also `matc
preview`'s own render (`Renderer.render` on the sphere at 512 x 512: link,
textures, draw and read back, as the command does). Wall time of one run each,
after an untimed 100-node warm-up; MaterialX's 10,000-node shader can take
minutes to link, so --peer-sizes picks which sizes it runs at. Mesa's
on-disk shader cache is turned off, so every link is a real one.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from matc.driver import compile_source  # noqa: E402
from matc.preview.render import Renderer, View  # noqa: E402
from matc.preview.session import built_materials  # noqa: E402
from matc.syntax.source import Source  # noqa: E402

SIZE = 512


def peers() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_peers", ROOT / "bench" / "peers.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_peers"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def ms(action: Callable[[], Any]) -> tuple[float, Any]:
    started = time.perf_counter()
    result = action()
    return (time.perf_counter() - started) * 1000, result


def link_and_draw(ctx: Any, vertex: str, fragment: str) -> tuple[float, float]:
    """ms to link the program, and ms of its first draw over the target + read back."""
    link, program = ms(lambda: ctx.program(vertex_shader=vertex, fragment_shader=fragment))
    target = ctx.simple_framebuffer((SIZE, SIZE))
    position = next(n for n in program if n in ("VertexPosition", "i_position"))
    corners = np.array([[-1, -1, 0], [3, -1, 0], [-1, 3, 0]], dtype="f4")
    buffer = ctx.buffer(corners.tobytes())
    array = ctx.vertex_array(program, [(buffer, "3f", position)])

    def draw() -> bytes:
        target.use()
        array.render()
        data: bytes = target.read(viewport=(0, 0, 1, 1))
        return data

    first, _ = ms(draw)
    for thing in (array, buffer, target, program):
        thing.release()
    return link, first


def matc_row(renderer: Renderer, text: str) -> list[float]:
    generate, compilation = ms(lambda: compile_source(Source(peers_path(), text)))
    assert compilation.ok, [d.message for d in compilation.diagnostics[:3]]
    built = built_materials(compilation)[0]
    link, first = link_and_draw(renderer.ctx, built.vertex, built.fragment)
    render, rendered = ms(lambda: renderer.render(built, View(mesh="sphere", size=SIZE)))
    assert rendered.driver_log is None, rendered.driver_log
    return [generate, link, first, render]


def peer_row(renderer: Renderer, peer: Any, text: str) -> list[float]:
    import MaterialX.PyMaterialXGenShader as mx_gen  # type: ignore[import-untyped]

    generate, shader = ms(lambda: peer.shader(text))
    vertex = str(shader.getSourceCode(mx_gen.VERTEX_STAGE))
    fragment = str(shader.getSourceCode(mx_gen.PIXEL_STAGE))
    link, first = link_and_draw(renderer.ctx, vertex, fragment)
    return [generate, link, first]


def peers_path() -> str:
    path: str = sys.modules["bench_peers"].MAT_PATH
    return path


def main() -> int:
    # Mesa keeps compiled shaders on disk: a second run would time its cache.
    os.environ["MESA_SHADER_CACHE_DISABLE"] = "true"
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="1000,10000")
    parser.add_argument("--peer-sizes", default="1000", help="'' runs no MaterialX row")
    parser.add_argument("--graph", default="chain", choices=("chain", "mixed"))
    args = parser.parse_args()
    module = peers()
    renderer = Renderer()
    print(f"GL: {renderer.ctx.info['GL_RENDERER']}; {args.graph} graphs; ms, one run each")
    print(
        f"{'nodes':>7} {'shaders of':<10} {'generate':>9} {'link':>9} {'1st draw':>9} {'render':>9}"
    )
    peer = Generator(module) if args.peer_sizes else None
    matc_row(renderer, module.GRAPHS[args.graph](100).mat_text())  # warm
    peer_sizes = {int(s) for s in args.peer_sizes.split(",") if s}
    for size in (int(s) for s in args.sizes.split(",")):
        graph = module.GRAPHS[args.graph](size)
        row = matc_row(renderer, graph.mat_text())
        print(f"{size:>7,} {'matc':<10} " + " ".join(f"{v:>9.0f}" for v in row), flush=True)
        if peer is not None and size in peer_sizes:
            row = peer_row(renderer, peer, graph.mtlx_text())
            print(
                f"{size:>7,} {'MaterialX':<10} " + " ".join(f"{v:>9.0f}" for v in row), flush=True
            )
    return 0


def print_row(size: int, who: str, values: list[float]) -> None:
    print(f"{size:>7,} {who:<10} " + " ".join(f"{v:>9.0f}" for v in values), flush=True)


class Generator:
    """bench/peers.py's warm MaterialX generator, keeping the whole shader (both stages)."""

    def __init__(self, module: ModuleType) -> None:
        self.peer = module.MaterialX()

    def shader(self, text: str) -> Any:
        import MaterialX as mx

        peer = self.peer
        document = mx.createDocument()
        mx.readFromXmlString(document, text)
        document.setDataLibrary(peer.library)
        output = document.getNodeGraph("G").getOutput("out")
        return peer.generator.generate("G", output, peer.context)


if __name__ == "__main__":
    sys.exit(main())
