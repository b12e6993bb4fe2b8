"""How the WGSL module is bound: one uniform struct for the engine's matrices,
the light and the material's params (group 0, binding 0, WGSL's uniform
layout), then each texture and its sampler (WGSL has no combined sampler) at
the next two bindings. The manifest lists each member's offset, so a host packs
the buffer without reading the WGSL.

WGSL's uniform layout for these members is std140's: f32 aligns to 4, vec2f to
8, vec3f and vec4f to 16 (a vec3f is 12 bytes, so an f32 after it packs into
its last 4), mat3x3f is three columns of 16 bytes (48), mat4x4f 64; the
struct's size rounds up to 16."""

from __future__ import annotations

from dataclasses import dataclass

from matc.backends.shader_interface import LIGHT_DIRECTION, Interface, UniformParam
from matc.backends.wgsl.literals import wgsl_constant
from matc.scene import UNSET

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
# (size, alignment) in bytes
_SIZES = {
    "f32": (4, 4),
    "vec2f": (8, 8),
    "vec3f": (12, 16),
    "vec4f": (16, 16),
    "mat3x3f": (48, 16),
    "mat4x4f": (64, 16),
}


@dataclass(frozen=True)
class Member:
    name: str
    glsl_type: str  # as the manifest's other fields spell types
    offset: int
    size: int
    default: str | None  # WGSL text of the value the host should set, if any
    doc: str

    @property
    def type(self) -> str:
        return WGSL_TYPES[self.glsl_type]


@dataclass(frozen=True)
class TextureBinding:
    texture: str  # the texture_2d<f32> variable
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


def _raw(interface: Interface) -> list[tuple[str, str, str | None, str]]:
    """(name, GLSL type, default, doc) of every member, vertex stage first."""
    direction, _, _, direction_doc = LIGHT_DIRECTION
    out: list[tuple[str, str, str | None, str]] = []
    for name, kind in interface.vertex_uniforms:
        default = _light_default(name)
        out.append((name, kind, default, direction_doc if name == direction else ""))
    for name, kind, _, doc in interface.fragment_light:
        out.append((name, kind, _light_default(name), doc))
    for p in interface.params:
        out.append((p.name, _glsl_type(p.width), wgsl_constant(p.default), _param_doc(p)))
    return out


def _light_default(name: str) -> str | None:
    values = {
        "LightColor": UNSET.light.color,
        "LightDiffuseIntensity": (UNSET.light.diffuse,),
        "LightAmbientIntensity": (UNSET.ambient.intensity,),
        "LightDirStatic": UNSET.light.direction,
    }
    value = values.get(name)
    return None if value is None else wgsl_constant(tuple(value))


def _glsl_type(width: int) -> str:
    return "float" if width == 1 else f"vec{width}"


def _param_doc(p: UniformParam) -> str:
    return f"param {p.param}, line {p.line}"


def plan_layout(interface: Interface, textures: tuple[tuple[str, str], ...]) -> Layout:
    """The uniform struct's members and the texture bindings; `textures` holds
    each sampler's (texture, sampler) WGSL names in the interface's order."""
    members, offset, align_max = [], 0, 16
    for name, kind, default, doc in _raw(interface):
        size, align = _SIZES[WGSL_TYPES[kind]]
        offset = -(-offset // align) * align
        members.append(Member(name, kind, offset, size, default, doc))
        offset += size
        align_max = max(align_max, align)
    size = -(-offset // align_max) * align_max
    bindings = tuple(
        TextureBinding(texture, sampler, 1 + 2 * i, 2 + 2 * i, s.path, s.unit)
        for i, (s, (texture, sampler)) in enumerate(zip(interface.samplers, textures, strict=True))
    )
    return Layout(tuple(members), size, bindings)
