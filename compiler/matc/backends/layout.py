"""The uniform buffer's byte layout every target with one buffer shares: the
engine's matrices, the light and the material's params in one block, each
member at std140's offset, and each texture's and sampler's binding after it.
WGSL's uniform layout is std140 for these members; HLSL's cbuffer packing is
not (it packs a float after a float3, and a float3 after a float, into one
register), so the HLSL backend writes each member's `packoffset` from this
layout: one set of offsets, in every manifest, for every target.

std140 for these members: float aligns to 4, vec2 to 8, vec3 and vec4 to 16 (a
vec3 is 12 bytes, so a float after it packs into its last 4), mat3 is three
columns of 16 bytes (48), mat4 64; the block's size rounds up to 16."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from matc.backends.shader_interface import LIGHT_DIRECTION, Interface, UniformParam
from matc.scene import UNSET

# (size, alignment) in bytes, by the manifest's (GLSL's) type names
SIZES = {
    "float": (4, 4),
    "vec2": (8, 8),
    "vec3": (12, 16),
    "vec4": (16, 16),
    "mat3": (48, 16),
    "mat4": (64, 16),
}


@dataclass(frozen=True)
class Member:
    name: str
    glsl_type: str  # as the manifest's other fields spell types
    offset: int
    size: int
    default: str | None  # the target's text of the value the host should set, if any
    doc: str


@dataclass(frozen=True)
class TextureBinding:
    texture: str  # the texture variable
    sampler: str  # its sampler
    texture_binding: int
    sampler_binding: int
    path: str  # as the .mat file writes it
    unit: int  # the GLSL sampler unit (the manifest's "samplers" order)


@dataclass(frozen=True)
class Layout:
    members: tuple[Member, ...]
    size: int  # the uniform buffer's bytes (a multiple of 16)
    textures: tuple[TextureBinding, ...]
    # a scene's image-based light: the cube map's texture and sampler bindings
    # (after the textures'), or None
    environment: tuple[int, int] | None = None


Constant = Callable[[tuple[float, ...]], str]


def _raw(interface: Interface, constant: Constant) -> list[tuple[str, str, str | None, str]]:
    """(name, GLSL type, default, doc) of every member, vertex stage first."""
    direction, _, _, direction_doc = LIGHT_DIRECTION
    out: list[tuple[str, str, str | None, str]] = []
    scene = {u.name: u for u in interface.vertex_scene_uniforms}  # a dynamic direction
    for name, kind in interface.vertex_uniforms:
        if name in scene:
            out.append((name, kind, constant(scene[name].default), scene[name].doc))
            continue
        default = _light_default(name, constant)
        out.append((name, kind, default, direction_doc if name == direction else ""))
    for name, kind, values, doc in interface.fragment_light:  # the seed's or a scene's
        out.append((name, kind, constant(tuple(values)) if values else None, doc))
    for p in interface.params:
        out.append((p.name, _glsl_type(p.width), constant(p.default), _param_doc(p)))
    return out


def _light_default(name: str, constant: Constant) -> str | None:
    values = {
        "LightColor": UNSET.light.color,
        "LightDiffuseIntensity": (UNSET.light.diffuse,),
        "LightAmbientIntensity": (UNSET.ambient.intensity,),
        "LightDirStatic": UNSET.light.direction,
    }
    value = values.get(name)
    return None if value is None else constant(tuple(value))


def _glsl_type(width: int) -> str:
    return "float" if width == 1 else f"vec{width}"


def _param_doc(p: UniformParam) -> str:
    return f"param {p.param}, line {p.line}"


def plan_layout(
    interface: Interface, textures: tuple[tuple[str, str], ...], constant: Constant
) -> Layout:
    """The uniform block's members (defaults written by `constant`) and the
    texture bindings: the block at binding 0, then each texture and its sampler
    at the next two; `textures` holds each sampler's (texture, sampler) names in
    the interface's order."""
    members, offset, align_max = [], 0, 16
    for name, kind, default, doc in _raw(interface, constant):
        size, align = SIZES[kind]
        offset = -(-offset // align) * align
        members.append(Member(name, kind, offset, size, default, doc))
        offset += size
        align_max = max(align_max, align)
    size = -(-offset // align_max) * align_max
    bindings = tuple(
        TextureBinding(texture, sampler, 1 + 2 * i, 2 + 2 * i, s.path, s.unit)
        for i, (s, (texture, sampler)) in enumerate(zip(interface.samplers, textures, strict=True))
    )
    cube = None
    if interface.environment is not None:
        cube = (1 + 2 * len(bindings), 2 + 2 * len(bindings))
    return Layout(tuple(members), size, bindings, cube)
