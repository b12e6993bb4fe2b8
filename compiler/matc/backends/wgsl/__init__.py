"""The WGSL backend (WebGPU): one module per material with the entry points
`vs_main` and `fs_main`.

`implementations` holds each node's WGSL (template, precedence, guarded helper,
from `helpers`), `literals` WGSL's literal syntax, `names` its reserved words,
`lighting` the lighting code per shading model, `layout` the uniform struct and
the bindings, and `writer` the module's writer; which nodes are named and in
which order is the shared plan's (matc.backends.plan), as for GLSL.
"""

from __future__ import annotations

from matc.backends import WGSL
from matc.backends.wgsl.writer import (
    FRAGMENT_ENTRY,
    VERTEX_ENTRY,
    WgslModule,
    WgslOptions,
    generate,
)

TARGET = WGSL

__all__ = ["FRAGMENT_ENTRY", "TARGET", "VERTEX_ENTRY", "WgslModule", "WgslOptions", "generate"]
