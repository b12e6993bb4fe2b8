"""How the WGSL module is bound: one uniform struct for the engine's matrices,
the light and the material's params (group 0, binding 0, WGSL's uniform
layout), then each texture and its sampler (WGSL has no combined sampler) at
the next two bindings. The manifest lists each member's offset, so a host packs
the buffer without reading the WGSL. The offsets are the shared layout's
(matc.backends.layout), as the HLSL backend's packoffsets.

WGSL's uniform layout for these members is std140's: f32 aligns to 4, vec2f to
8, vec3f and vec4f to 16 (a vec3f is 12 bytes, so an f32 after it packs into
its last 4), mat3x3f is three columns of 16 bytes (48), mat4x4f 64; the
struct's size rounds up to 16."""

from __future__ import annotations

from matc.backends.layout import Layout, Member, TextureBinding
from matc.backends.layout import plan_layout as plan_std140
from matc.backends.shader_interface import Interface
from matc.backends.wgsl.literals import wgsl_constant

UNIFORM_GROUP = 0
UNIFORM_BINDING = 0

WGSL_TYPES = {
    "float": "f32",
    "vec2": "vec2f",
    "vec3": "vec3f",
    "vec4": "vec4f",
    "mat3": "mat3x3f",
    "mat4": "mat4x4f",
}

__all__ = ["Layout", "Member", "TextureBinding", "plan_layout"]


def plan_layout(interface: Interface, textures: tuple[tuple[str, str], ...]) -> Layout:
    """The uniform struct's members (matc.backends.layout: std140's offsets, the
    defaults in WGSL) and the texture bindings; `textures` holds each sampler's
    (texture, sampler) WGSL names in the interface's order."""
    return plan_std140(interface, textures, wgsl_constant)
