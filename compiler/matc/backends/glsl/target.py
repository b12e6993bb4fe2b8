"""The GLSL dialects this backend writes, as `--target` names them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from matc import backends
from matc.backends.glsl.literals import glsl_constant
from matc.backends.manifest import vertex_meaning
from matc.ir.types import type_name

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


@dataclass(frozen=True)
class Target:
    """A GLSL dialect. The two differ only in their header, in uniform
    initialisers, which GLSL ES does not have, and in how they keep the driver
    from rewriting arithmetic; the node templates are common.

    Vulkan's GLSL 4.50 (`explicit_layout`) has no loose uniforms: the uniforms
    are std140 blocks at explicit set/binding numbers, each texture is a
    `texture2D` with its own `sampler` (naga, which wgpu runs SPIR-V through,
    refuses combined image samplers), and every input and output has its
    location. It is compiled to SPIR-V (matc.backends.glsl.spirv).

    Drivers reassociate and simplify float arithmetic unless told not to (Mesa
    turns `s * s - s * s` into 0 where it is NaN, and 200 products by 1.5636
    into one by +inf). GLSL 4.00 has `precise`: on every local and on the
    output, it makes the driver compute them as written. GLSL ES 3.00 has no
    `precise`: an `invariant` output is what Mesa honours the same way for
    whatever contributes to it (docs/language.md, "Exact arithmetic")."""

    name: str  # as --target spells it
    version_line: str
    manifest_version: int | str
    precision: tuple[str, ...]  # default precision statements
    uniform_initialisers: bool
    local_qualifier: str  # in front of every local of main
    output_declaration: str
    explicit_layout: bool = False  # Vulkan GLSL: blocks, set/binding/location, separate samplers
    reserved: frozenset[str] = frozenset()  # words of this dialect beyond names.GLSL_RESERVED


# GL_KHR_vulkan_glsl's types: what a generated name must not be in Vulkan GLSL
VULKAN_RESERVED = frozenset(
    ["sampler", "samplerShadow"]
    + [
        f"{prefix}{base}{kind}"
        for prefix in ("", "i", "u")
        for base, kinds in (
            ("texture", ("1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray", "Buffer")),
            ("texture", ("2DMS", "2DMSArray", "CubeArray")),
            ("subpassInput", ("", "MS")),
        )
        for kind in kinds
    ]
)

TARGETS = {
    target.name: target
    for target in (
        Target(
            "glsl400",
            "#version 400",
            400,
            (),
            True,
            "precise ",
            "layout(location = 0) precise out vec4 FragColor;",
        ),
        # highp samplers: lowp/mediump texels would round (Mesa lowers them to 16 bits)
        Target(
            "glsl300es",
            "#version 300 es",
            "300 es",
            ("precision highp float;", "precision highp sampler2D;"),
            False,
            "",
            # ANGLE (WebGL2) refuses `invariant` and `layout` in one declaration
            "layout(location = 0) out vec4 FragColor;\ninvariant FragColor;",
        ),
        Target(
            "vulkan",
            "#version 450",
            450,
            (),
            False,
            "precise ",
            "layout(location = 0) precise out vec4 FragColor;",
            explicit_layout=True,
            reserved=VULKAN_RESERVED,
        ),
    )
}
DEFAULT_TARGET = backends.DEFAULT_TARGET  # named there for the command line

# ---- Vulkan's explicit layout: one fact for the shaders and the manifest ----

SET = 0  # every binding is in descriptor set 0
# Fixed locations per name (not per material), so one mesh layout serves every material.
ATTRIBUTE_LOCATIONS = {
    "VertexPosition": 0,
    "VertexTexCoord": 1,
    "VertexNormal": 2,
    "VertexTangent": 3,
}
VARYING_LOCATIONS = {
    "TexCoord": 0,
    "Normal": 1,
    "ViewDir": 2,
    "LightDirStaticTan": 3,
    "ViewDirTan": 4,
    "Tangent": 5,  # a written scene's (eye space)
    "EyePosition": 6,
}
FIRST_LIGHT_LOCATION = 7  # a scene lit in tangent space: its lights' varyings, in order


def varying_locations(interface: Interface) -> dict[str, int]:
    """Each varying's location: VARYING_LOCATIONS's, then a tangent-space
    scene's lights' from FIRST_LIGHT_LOCATION."""
    lights = enumerate(interface.light_varyings, FIRST_LIGHT_LOCATION)
    return {**VARYING_LOCATIONS, **{name: location for location, name in lights}}


VERTEX_BLOCK, VERTEX_BINDING = "matc_vertex_uniforms", 0  # matrices (and the light's direction)
MATERIAL_BLOCK, MATERIAL_BINDING = "matc_material_uniforms", 1  # light and params
FIRST_TEXTURE_BINDING = 2  # texture i at 2 + 2i, its sampler at 3 + 2i

# std140 base alignment and size, in bytes, of each type a block holds (a matrix
# is an array of vec4-aligned columns)
_STD140 = {"float": (4, 4), "vec2": (8, 8), "vec3": (16, 12), "vec4": (16, 16)}
_STD140 |= {"mat3": (16, 48), "mat4": (16, 64)}


@dataclass(frozen=True)
class Member:
    name: str
    type: str
    offset: int  # std140, in bytes from the block's start
    default: str | None  # GLSL text, or None where the host must always set it
    doc: str


@dataclass(frozen=True)
class Block:
    name: str
    stage: str  # "vertex" or "fragment": the stage that declares it
    binding: int
    members: tuple[Member, ...]
    size: int  # bytes, rounded up to 16 (std140)


def std140(types: Sequence[str]) -> tuple[list[int], int]:
    """Each member's std140 offset and the block's size."""
    offsets, end = [], 0
    for kind in types:
        align, size = _STD140[kind]
        offset = -(-end // align) * align
        offsets.append(offset)
        end = offset + size
    return offsets, -(-end // 16) * 16


def _block(
    name: str, stage: str, binding: int, rows: Sequence[tuple[str, str, str | None, str]]
) -> Block:
    offsets, size = std140([kind for _, kind, _, _ in rows])
    members = tuple(
        Member(n, kind, offset, default, doc)
        for (n, kind, default, doc), offset in zip(rows, offsets, strict=True)
    )
    return Block(name, stage, binding, members, size)


def uniform_blocks(interface: Interface) -> tuple[Block, ...]:
    """The vulkan target's uniform blocks: the vertex stage's matrices at binding 0,
    the fragment stage's light and params at binding 1 (absent when empty)."""
    known = interface.vertex_defaults
    vertex = [
        (
            n,
            t,
            glsl_constant(known[n][0]) if n in known else None,
            vertex_meaning(interface, n),
        )
        for n, t in interface.vertex_uniforms
    ]
    fragment = [
        (n, t, glsl_constant(d) if d else None, doc) for n, t, d, doc in interface.fragment_light
    ]
    fragment += [
        (p.name, type_name(p.width), glsl_constant(p.default), f"param {p.param}, line {p.line}")
        for p in interface.params
    ]
    blocks = [_block(VERTEX_BLOCK, "vertex", VERTEX_BINDING, vertex)]
    if fragment:
        blocks.append(_block(MATERIAL_BLOCK, "fragment", MATERIAL_BINDING, fragment))
    return tuple(blocks)


def texture_bindings(unit: int) -> tuple[int, int]:
    """The bindings of texture `unit` and of its sampler."""
    return FIRST_TEXTURE_BINDING + 2 * unit, FIRST_TEXTURE_BINDING + 2 * unit + 1


def sampler_object(unit: int) -> str:
    """The name of texture `unit`'s sampler (matc_ is reserved: no user name is one)."""
    return f"matc_sampler{unit}"
