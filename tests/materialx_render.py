"""MaterialX's own tools over an exported document: its validator, its GLSL
generator (MaterialX.PyMaterialXGenGlsl) and a draw of what it generates on the
same full-screen quad tests/gpu.py draws matc's shaders on."""

from __future__ import annotations

from functools import cache
from typing import Any

import MaterialX as mx
import MaterialX.PyMaterialXGenGlsl as mx_glsl
import MaterialX.PyMaterialXGenShader as mx_shader
import numpy as np
from gpu import draw_quad

from matc.interop import materialx_import
from matc.interop.materialx_import import Imported
from matc.interop.materialx_import_defs import installed_graphs, installed_library


@cache
def _library() -> Any:
    library = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), library)
    return library


@cache
def _installed() -> tuple[Any, Any]:
    """MaterialX's installed definitions and nodegraphs, as matc's import reads them."""
    return installed_library(), installed_graphs()


def import_materialx(text: str, path: str, *library: Any, **options: Any) -> Imported:
    """matc's import, what it reads of the installed package when given no
    library (the definitions and the nodegraphs) read once for the process:
    reading them is ~0.2 s a call, most of a small document's import."""
    if not library and "library" not in options:
        installed, graphs = _installed()
        options = {"library": installed, "graphs": graphs, **options}
    return materialx_import.import_materialx(text, path, *library, **options)


def read(text: str) -> Any:
    """The document, over MaterialX's standard library."""
    document = mx.createDocument()
    mx.readFromXmlString(document, text)
    document.setDataLibrary(_library())
    return document


def problems(text: str) -> str:
    """What MaterialX's `validate()` says of the document ("" when it accepts it)."""
    valid, message = read(text).validate()
    assert valid == (message == ""), message
    return str(message)


def generated_glsl(text: str, graph: str, output: str) -> tuple[str, str]:
    """MaterialX's GLSL (vertex, fragment) that writes one nodegraph output."""
    document = read(text)
    generator = mx_glsl.GlslShaderGenerator.create()
    context = mx_shader.GenContext(generator)
    context.registerSourceCodeSearchPath(mx.getDefaultDataSearchPath())
    element = document.getNodeGraph(graph).getOutput(output)
    shader = generator.generate(output, element, context)
    vertex = shader.getSourceCode(mx_shader.VERTEX_STAGE)
    return vertex, shader.getSourceCode(mx_shader.PIXEL_STAGE)


def draw(ctx: Any, vertex: str, fragment: str, size: tuple[int, int]) -> np.ndarray:
    """MaterialX's shader on the quad (its matrices' defaults are the identity),
    RGBA float32, rows bottom to top."""
    program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
    inputs = {"i_position": "VertexPosition", "i_texcoord_0": "VertexTexCoord"}
    attributes = {name: ours for name, ours in inputs.items() if name in program}
    return draw_quad(ctx, program, attributes, size)
