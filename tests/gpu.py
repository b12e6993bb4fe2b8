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
    the shaders validated and linked once: glslangValidator's process and the
    link are most of a one-pixel draw (an edge test draws one shader per case)."""
    assert len({frozenset(u) for u in uniform_sets}) <= 1, "each set sets the same uniforms"
    tool = shutil.which("glslangValidator")
    assert tool, "glslangValidator is missing: run scripts/setup.sh"
    assert glslang_errors(tool, shaders.fragment, shaders.vertex) == ""
    program = ctx.program(vertex_shader=shaders.vertex, fragment_shader=shaders.fragment)
    attributes = {name: name for name, _ in shaders.interface.attributes}
    try:
        images = []
        for uniforms in uniform_sets:
            values = {**IDENTITY, **uniforms}
            for name in program:
                if name in values:
                    value = np.asarray(values[name], dtype="f4")
                    program[name].write(value.T.tobytes() if value.ndim == 2 else value.tobytes())
            images.append(_draw(ctx, program, attributes, size))
        return images
    finally:
        program.release()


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
