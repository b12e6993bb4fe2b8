"""The GLSL backend: desktop GLSL 4.00 and GLSL ES 3.00 (WebGL2).

`target` holds the dialects, `implementations` each node's GLSL (template,
precedence, guarded helper, from `helpers`), `literals` GLSL's literal syntax,
`names` its reserved words, `lighting` the lighting code per shading model and
`writer` the fragment and vertex writers.
"""

from __future__ import annotations

from matc.backends.glsl.target import DEFAULT_TARGET, TARGETS, Target
from matc.backends.glsl.writer import GlslOptions, Shaders, generate, write_vertex

__all__ = [
    "DEFAULT_TARGET",
    "TARGETS",
    "GlslOptions",
    "Shaders",
    "Target",
    "generate",
    "write_vertex",
]
