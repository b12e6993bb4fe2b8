"""The manifest of the wgsl target: the GLSL manifest's fields (matc.backends.
manifest: the same interface plan), with the module's names and how the module
is bound: the uniform struct's group, binding, size and each member's offset,
each texture's and sampler's binding, and each attribute's and varying's
location. WGSL has no uniform initialisers: every default listed is the host's
to set (a list of floats, each at its member's offset)."""

from __future__ import annotations

from typing import Any

from matc.backends.manifest import Manifest, one_file_manifest
from matc.backends.wgsl.layout import UNIFORM_BINDING, UNIFORM_GROUP, WGSL_TYPES
from matc.backends.wgsl.writer import FRAGMENT_ENTRY, VERTEX_ENTRY, WgslModule


def wgsl_manifest_data(manifest: Manifest, module: WgslModule, out_dir: str) -> dict[str, Any]:
    shaders = {
        "module": f"{manifest.stem}.wgsl",
        "language": "wgsl",
        "vertex_entry": VERTEX_ENTRY,
        "fragment_entry": FRAGMENT_ENTRY,
        "uniform_defaults_in_shader": False,
    }
    interface, layout = module.interface, module.layout
    return one_file_manifest(manifest, interface, layout, out_dir, shaders, _bindings(module))


def _bindings(module: WgslModule) -> dict[str, Any]:
    layout, interface = module.layout, module.interface
    return {
        "uniform_blocks": [
            {
                "name": "uniforms",
                "type": "Uniforms",
                "stage": "both",
                "group": UNIFORM_GROUP,
                "binding": UNIFORM_BINDING,
                "layout": "wgsl uniform (std140 for these members)",
                "size": layout.size,
                "members": [
                    {
                        "name": m.name,
                        "type": m.glsl_type,
                        "wgsl_type": WGSL_TYPES[m.glsl_type],
                        "offset": m.offset,
                    }
                    for m in layout.members
                ],
            }
        ],
        "textures": [
            {
                "name": t.texture,
                "group": UNIFORM_GROUP,
                "binding": t.texture_binding,
                "type": "texture_2d<f32>",
            }
            for t in layout.textures
        ]
        + _cube_texture(module),
        "samplers": [
            {
                "name": t.sampler,
                "texture": t.texture,
                "group": UNIFORM_GROUP,
                "binding": t.sampler_binding,
            }
            for t in layout.textures
        ]
        + _cube_sampler(module),
        "attributes": [{"name": n, "location": i} for i, (n, _) in enumerate(interface.attributes)],
        "varyings": [{"name": n, "location": i} for i, (n, _) in enumerate(interface.varyings)],
    }


def _cube_texture(module: WgslModule) -> list[dict[str, Any]]:
    """A scene's environment cube map (after the textures), or nothing."""
    names, cube = module.interface.environment, module.layout.environment
    if names is None or cube is None:
        return []
    return [
        {
            "name": names.specular,
            "group": UNIFORM_GROUP,
            "binding": cube[0],
            "type": "texture_cube<f32>",
        }
    ]


def _cube_sampler(module: WgslModule) -> list[dict[str, Any]]:
    names, cube = module.interface.environment, module.layout.environment
    if names is None or cube is None:
        return []
    return [
        {
            "name": names.sampler,
            "texture": names.specular,
            "group": UNIFORM_GROUP,
            "binding": cube[1],
        }
    ]
