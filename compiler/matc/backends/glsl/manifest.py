"""What the manifest (matc.backends.manifest) says about shaders this backend
wrote, by dialect: the shader files and GLSL version, how a default is spelled
(GLSL's literals), and how the vulkan target binds each uniform block, texture,
sampler, attribute and varying."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from matc.backends.glsl.literals import glsl_constant
from matc.backends.glsl.target import (
    ATTRIBUTE_LOCATIONS,
    DEFAULT_TARGET,
    SET,
    TARGETS,
    sampler_object,
    texture_bindings,
    uniform_blocks,
    varying_locations,
)

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


@dataclass(frozen=True)
class GlslManifestTarget:
    """A GLSL dialect's facts for the manifest (matc.backends.manifest.ManifestTarget)."""

    name: str = DEFAULT_TARGET  # a key of TARGETS

    def constant(self, values: tuple[float, ...]) -> str:
        return glsl_constant(values)

    def shaders(self, material: str) -> dict[str, object]:
        target = TARGETS[self.name]
        return {
            "vertex": f"{material}.vert",
            "fragment": f"{material}.frag",
            "glsl_version": target.manifest_version,
            # GLSL ES has no uniform initialisers: the host sets every default listed here.
            "uniform_defaults_in_shader": target.uniform_initialisers,
        } | (
            {"spirv": {"vertex": f"{material}.vert.spv", "fragment": f"{material}.frag.spv"}}
            if target.explicit_layout
            else {}
        )

    def environment_binding(self, interface: Interface) -> dict[str, Any]:
        """A scene's cube map: Vulkan's set and bindings; the GL dialects bind it by name."""
        names = interface.environment
        if names is None or not TARGETS[self.name].explicit_layout:
            return {}
        texture, sampler = texture_bindings(names.unit)
        return {
            "set": SET,
            "binding": texture,
            "sampler": sampler_object(names.unit),
            "sampler_binding": sampler,
        }

    def bindings(self, interface: Interface) -> dict[str, object] | None:
        """How the vulkan target binds each uniform, texture and sampler (descriptor set,
        binding, std140 member offsets) and where each input and output is (location);
        None for the GL dialects (the host binds by name)."""
        if not TARGETS[self.name].explicit_layout:
            return None
        blocks = [
            {
                "name": b.name,
                "stage": b.stage,
                "set": SET,
                "binding": b.binding,
                "layout": "std140",
                "size": b.size,
                "members": [
                    {"name": m.name, "type": m.type, "offset": m.offset} for m in b.members
                ],
            }
            for b in uniform_blocks(interface)
        ]
        textures, samplers = [], []
        for s in interface.samplers:
            texture, sampler = texture_bindings(s.unit)
            textures.append({"name": s.name, "set": SET, "binding": texture, "type": "texture2D"})
            samplers.append(
                {"name": sampler_object(s.unit), "texture": s.name, "set": SET, "binding": sampler}
            )
        if interface.environment is not None:  # a scene's image-based light
            cube = self.environment_binding(interface)
            name = interface.environment.specular
            textures.append(
                {"name": name, "set": SET, "binding": cube["binding"], "type": "textureCube"}
            )
            samplers.append(
                {
                    "name": cube["sampler"],
                    "texture": name,
                    "set": SET,
                    "binding": cube["sampler_binding"],
                }
            )
        locations = varying_locations(interface)
        return {
            "uniform_blocks": blocks,
            "textures": textures,
            "samplers": samplers,
            "attributes": [
                {"name": n, "location": ATTRIBUTE_LOCATIONS[n]} for n, _ in interface.attributes
            ],
            "varyings": [{"name": n, "location": locations[n]} for n, _ in interface.varyings],
        }
