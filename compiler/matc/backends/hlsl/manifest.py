"""The manifest of the hlsl target: the GLSL manifest's fields (matc.backends.
manifest: the same interface plan), with the shader's names and how it is
bound: the cbuffer's register, size and each member's offset and packoffset
(the shared std140 layout: the same bytes as the wgsl target's buffer), each
Texture2D's register tN and SamplerState's sN (in register space 0: binding N
of set 0 through SPIR-V), and each attribute's and varying's semantic. A
cbuffer has no initialisers: every default listed is the host's to set."""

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
from matc.backends.manifest import Manifest, param_uniforms


def hlsl_manifest_data(manifest: Manifest, shader: HlslShader, out_dir: str) -> dict[str, Any]:
    data = manifest.data(out_dir)
    data.pop("bindings", None)
    name = manifest.material.ir.name
    data["shaders"] = {
        "module": f"{name}.hlsl",
        "language": "hlsl",
        "vertex_entry": VERTEX_ENTRY,
        "vertex_profile": VERTEX_PROFILE,
        "fragment_entry": FRAGMENT_ENTRY,
        "fragment_profile": FRAGMENT_PROFILE,
        "uniform_defaults_in_shader": False,
    }
    data["uniforms"] = param_uniforms(shader.interface)
    for sampler in data["samplers"]:  # the shader's texture at the same unit
        binding = next(t for t in shader.layout.textures if t.unit == sampler["unit"])
        sampler["name"] = binding.texture
    data["bindings"] = _bindings(shader)
    return data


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
        ],
        "samplers": [
            {
                "name": t.sampler,
                "texture": t.texture,
                "register": f"s{t.sampler_binding}",
                "binding": t.sampler_binding,
            }
            for t in layout.textures
        ],
        "attributes": [
            {"name": n, "semantic": f"TEXCOORD{i}", "location": i}
            for i, (n, _) in enumerate(interface.attributes)
        ],
        "varyings": [
            {"name": n, "semantic": f"TEXCOORD{i}", "location": i}
            for i, (n, _) in enumerate(interface.varyings)
        ],
    }
