"""The HLSL backend (Shader Model 5, for Direct3D 11 and 12): one file per
material with the entry points `vs_main` and `fs_main`.

`implementations` holds each node's HLSL (template, precedence, guarded helper,
from `helpers`), `literals` HLSL's literal syntax, `names` its reserved words,
`lighting` the lighting code per shading model, and `writer` the file's
writer; which nodes are named and in which order is the shared plan's
(matc.backends.plan), the interface's names and the cbuffer's offsets the
shared `renaming` and `layout` (the same std140 bytes as the wgsl target's
uniform buffer, by packoffset).
"""

from __future__ import annotations

from matc.backends import HLSL
from matc.backends.hlsl.writer import (
    FRAGMENT_ENTRY,
    VERTEX_ENTRY,
    HlslOptions,
    HlslShader,
    generate,
)

TARGET = HLSL

__all__ = ["FRAGMENT_ENTRY", "TARGET", "VERTEX_ENTRY", "HlslOptions", "HlslShader", "generate"]
