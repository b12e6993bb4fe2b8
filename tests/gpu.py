"""Render generated shaders headless (moderngl, EGL) and read back float32.

A full-screen quad in clip space (MVP = identity), with the mesh attributes a
material may ask for; pixel (i, j) sees TexCoord at the pixel centre.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from shader_tools import glslang_errors

from matc.backends.glsl import Shaders

QUAD = {
    "VertexPosition": ("3f", [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (1, 1, 0)]),
    "VertexTexCoord": ("2f", [(0, 0), (1, 0), (0, 1), (1, 1)]),
    "VertexNormal": ("3f", [(0, 0, 1)] * 4),
    "VertexTangent": ("4f", [(1, 0, 0, 1)] * 4),
}
IDENTITY = {"MVP": np.eye(4), "ModelViewMatrix": np.eye(4), "NormalMatrix": np.eye(3)}


def render(
    ctx: Any,
    shaders: Shaders,
    uniforms: dict[str, Any] | None = None,
    size: tuple[int, int] = (1, 1),
) -> np.ndarray:
    """The RGBA float32 image, rows bottom to top as GL reads them. The shaders
    pass glslangValidator first: every shader a test generates is validated."""
    return render_each(ctx, shaders, [uniforms or {}], size)[0]


def render_each(
    ctx: Any,
    shaders: Shaders,
    uniform_sets: Sequence[Mapping[str, Any]],
    size: tuple[int, int] = (1, 1),
) -> list[np.ndarray]:
    """render's image for each set of uniforms (every set names the same ones),
    the shaders validated and linked once (KeptProgram)."""
    program = KeptProgram(ctx, shaders)
    try:
        return [program.draw(uniforms, size) for uniforms in uniform_sets]
    finally:
        program.release()


class KeptProgram:
    """Shaders validated by glslangValidator and linked once, then drawn with
    many sets of uniforms: the validator's process and the link are most of a
    one-pixel draw, and an edge or random-input test draws one shader per case.
    Every draw sets the same uniforms (a uniform keeps the last value written)."""

    def __init__(self, ctx: Any, shaders: Shaders) -> None:
        tool = shutil.which("glslangValidator")
        assert tool, "glslangValidator is missing: run scripts/setup.sh"
        assert glslang_errors(tool, shaders.fragment, shaders.vertex) == ""
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=shaders.vertex, fragment_shader=shaders.fragment)
        self.attributes = {name: name for name, _ in shaders.interface.attributes}
        self.names: frozenset[str] | None = None  # the uniforms the first draw set

    def draw(self, uniforms: Mapping[str, Any], size: tuple[int, int] = (1, 1)) -> np.ndarray:
        assert self.names in (None, frozenset(uniforms)), "each draw sets the same uniforms"
        self.names = frozenset(uniforms)
        values = {**IDENTITY, **uniforms}
        for name in self.program:
            if name in values:
                value = np.asarray(values[name], dtype="f4")
                self.program[name].write(value.T.tobytes() if value.ndim == 2 else value.tobytes())
        return _draw(self.ctx, self.program, self.attributes, size)

    def release(self) -> None:
        self.program.release()


def draw_quad(
    ctx: Any, program: Any, attributes: Mapping[str, str], size: tuple[int, int]
) -> np.ndarray:
    """`program` on the quad, RGBA float32, rows bottom to top as GL reads them.
    `attributes` maps each vertex input the program reads to the QUAD attribute
    that feeds it. The draw releases the program and all it made."""
    try:
        return _draw(ctx, program, attributes, size)
    finally:
        program.release()


def _draw(
    ctx: Any, program: Any, attributes: Mapping[str, str], size: tuple[int, int]
) -> np.ndarray:
    """draw_quad's image, the program kept (all else the draw made released)."""
    buffers, content = [], []
    for name, ours in attributes.items():
        if name not in program:  # declared, read by nothing: the linker dropped it
            continue
        layout, data = QUAD[ours]
        buffer = ctx.buffer(np.array(data, dtype="f4").tobytes())
        buffers.append(buffer)
        content.append((buffer, layout, name))
    target = ctx.framebuffer(color_attachments=[ctx.texture(size, 4, dtype="f4")])
    vertex_array = ctx.vertex_array(program, content)
    try:
        target.use()
        target.clear(0.0, 0.0, 0.0, 0.0)
        vertex_array.render(mode=ctx.TRIANGLE_STRIP)
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4")
        return pixels.reshape(size[1], size[0], 4)
    finally:
        vertex_array.release()
        target.release()
        for buffer in buffers:
            buffer.release()
