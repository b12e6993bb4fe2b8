"""The manifest of the hlsl target: the GLSL manifest's fields (matc.backends.
manifest: the same interface plan), with the shader's names and how it is
bound: the cbuffer's register, size and each member's offset and packoffset
(the shared std140 layout: the same bytes as the wgsl target's buffer), each
Texture2D's register tN and SamplerState's sN (in register space 0: binding N
of set 0 through SPIR-V), and each attribute's and varying's semantic. A
cbuffer has no initialisers: every default listed is the host's to set (a
list of floats, each at its member's offset)."""

from __future__ import annotations

from typing import Any

from matc.backends.hlsl.writer import (
    FRAGMENT_ENTRY,
    FRAGMENT_PROFILE,
    HLSL_TYPES,
    UNIFORM_REGISTER,
    VERTEX_ENTRY,
    VERTEX_PROFILE,
    HlslShader,
    packoffset,
)
from matc.backends.manifest import Manifest, one_file_manifest


def hlsl_manifest_data(manifest: Manifest, shader: HlslShader, out_dir: str) -> dict[str, Any]:
    shaders = {
        "module": f"{manifest.stem}.hlsl",
        "language": "hlsl",
        "vertex_entry": VERTEX_ENTRY,
        "vertex_profile": VERTEX_PROFILE,
        "fragment_entry": FRAGMENT_ENTRY,
        "fragment_profile": FRAGMENT_PROFILE,
        "uniform_defaults_in_shader": False,
    }
    interface, layout = shader.interface, shader.layout
    return one_file_manifest(manifest, interface, layout, out_dir, shaders, _bindings(shader))


def _bindings(shader: HlslShader) -> dict[str, Any]:
    layout, interface = shader.layout, shader.interface
    return {
        "uniform_blocks": [
            {
                "name": "Uniforms",
                "type": "cbuffer",
                "stage": "both",
                "register": UNIFORM_REGISTER,
                "binding": 0,
                "layout": "std140 offsets, by packoffset",
                "size": layout.size,
                "members": [
                    {
                        "name": m.name,
                        "type": m.glsl_type,
                        "hlsl_type": HLSL_TYPES[m.glsl_type],
                        "offset": m.offset,
                        "packoffset": packoffset(m.offset),
                    }
                    for m in layout.members
                ],
            }
        ],
        "textures": [
            {
                "name": t.texture,
                "register": f"t{t.texture_binding}",
                "binding": t.texture_binding,
                "type": "Texture2D",
            }
            for t in layout.textures
        ]
        + _cube_texture(shader),
        "samplers": [
            {
                "name": t.sampler,
                "texture": t.texture,
                "register": f"s{t.sampler_binding}",
                "binding": t.sampler_binding,
            }
            for t in layout.textures
        ]
        + _cube_sampler(shader),
        "attributes": [
            {"name": n, "semantic": f"TEXCOORD{i}", "location": i}
            for i, (n, _) in enumerate(interface.attributes)
        ],
        "varyings": [
            {"name": n, "semantic": f"TEXCOORD{i}", "location": i}
            for i, (n, _) in enumerate(interface.varyings)
        ],
    }


def _cube_texture(shader: HlslShader) -> list[dict[str, Any]]:
    """A scene's environment cube map (after the textures), or nothing."""
    names, cube = shader.interface.environment, shader.layout.environment
    if names is None or cube is None:
        return []
    return [
        {
            "name": names.specular,
            "register": f"t{cube[0]}",
            "binding": cube[0],
            "type": "TextureCube",
        }
    ]


def _cube_sampler(shader: HlslShader) -> list[dict[str, Any]]:
    names, cube = shader.interface.environment, shader.layout.environment
    if names is None or cube is None:
        return []
    register = f"s{cube[1]}"
    return [
        {"name": names.sampler, "texture": names.specular, "register": register, "binding": cube[1]}
    ]
