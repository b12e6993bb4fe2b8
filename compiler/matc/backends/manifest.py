"""The manifest NAME.json: everything an engine needs to bind the material
without reading its GLSL. Written from the same interface plan as the shaders.

The driver builds one `Manifest` per compiled material (`MaterialBuild.manifest`)
and every reader takes it from there: `matc build` writes it, the preview and
the graph's node previews render from its data, the viewer's programs list its
uniforms. Nothing is computed until it is read, so a compile that never writes
a manifest (the language server, the viewer's own document) pays nothing for it.
Its paths depend on where it lands, so they are made relative then (`data`, `text`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any

from matc import ir
from matc.backends.glsl import DEFAULT_TARGET, TARGETS
from matc.backends.glsl.target import (
    ATTRIBUTE_LOCATIONS,
    SET,
    VARYING_LOCATIONS,
    sampler_object,
    texture_bindings,
    uniform_blocks,
)
from matc.backends.shader_interface import LIGHT_DIRECTION, Interface
from matc.ir.types import type_name

VERTEX_UNIFORM_MEANING = {
    "MVP": "projection * view * model",
    "ModelViewMatrix": "view * model",
    "NormalMatrix": "inverse transpose of the upper 3x3 of ModelViewMatrix",
    "LightDirStatic": LIGHT_DIRECTION[3],
}


def param_uniforms(interface: Interface) -> list[dict[str, object]]:
    """The material's params as uniforms, with their defaults (the host sets them)."""
    return [
        {"name": p.name, "param": p.param, "type": type_name(p.width), "default": list(p.default)}
        for p in interface.params
    ]


@dataclass(frozen=True)
class Manifest:
    """One material's manifest, for the GLSL dialect its shaders were written in."""

    material: ir.TypedMaterial  # after the passes, as the shaders were written from it
    interface: Interface
    source_path: str  # the .mat file
    version: str  # matc's, for "generator"
    target: str = DEFAULT_TARGET

    @property
    def uniforms(self) -> list[dict[str, object]]:
        """The params the host sets, with their defaults."""
        return param_uniforms(self.interface)

    @property
    def engine_uniforms(self) -> list[dict[str, str]]:
        """The scene's uniforms (matrices, light) the shaders read, vertex stage first."""
        direction, _, direction_default, _ = LIGHT_DIRECTION
        engine: list[dict[str, str]] = [
            {"name": n, "type": t, "stage": "vertex", "meaning": VERTEX_UNIFORM_MEANING[n]}
            | ({"default": direction_default} if n == direction else {})
            for n, t in self.interface.vertex_uniforms
        ]
        engine += [
            {"name": n, "type": t, "stage": "fragment", "default": d, "meaning": doc}
            for n, t, d, doc in self.interface.fragment_light
        ]
        return engine

    def text(self, out_dir: str) -> str:
        """NAME.json as `matc build` writes it into `out_dir`."""
        return json.dumps(self.data(out_dir), indent=2) + "\n"

    def data(self, out_dir: str) -> dict[str, Any]:
        """The manifest's fields; paths are relative to `out_dir` (where it lands), with '/'."""
        m = self.material.ir
        interface = self.interface
        data = {
            "generator": f"matc {self.version}",
            "material": m.name,
            "source": self._relative(os.path.basename(self.source_path), out_dir),
            "shading": m.shading,
            "lighting_space": None
            if not interface.lit
            else ("tangent" if interface.normal_map else "eye"),
            "blend": {"mode": m.blend, **({"cutoff": m.cutoff} if m.blend == "masked" else {})},
            "shaders": self._shaders(),
            "uniforms": self.uniforms,
            "samplers": self._samplers(out_dir),
            "engine_uniforms": self.engine_uniforms,
            "attributes": [{"name": n, "type": t} for n, t in interface.attributes],
            "varyings": [{"name": n, "type": t} for n, t in interface.varyings],
            "outputs": [{"name": "FragColor", "type": "vec4", "location": 0}],
        }
        if TARGETS[self.target].explicit_layout:
            data["bindings"] = self._bindings()
        return data

    def _bindings(self) -> dict[str, object]:
        """How the vulkan target binds each uniform, texture and sampler (descriptor set,
        binding, std140 member offsets) and where each input and output is (location)."""
        interface = self.interface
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
        return {
            "uniform_blocks": blocks,
            "textures": textures,
            "samplers": samplers,
            "attributes": [
                {"name": n, "location": ATTRIBUTE_LOCATIONS[n]} for n, _ in interface.attributes
            ],
            "varyings": [
                {"name": n, "location": VARYING_LOCATIONS[n]} for n, _ in interface.varyings
            ],
        }

    def _shaders(self) -> dict[str, object]:
        name = self.material.ir.name
        target = TARGETS[self.target]
        return {
            "vertex": f"{name}.vert",
            "fragment": f"{name}.frag",
            "glsl_version": target.manifest_version,
            # GLSL ES has no uniform initialisers: the host sets every default listed here.
            "uniform_defaults_in_shader": target.uniform_initialisers,
        } | (
            {"spirv": {"vertex": f"{name}.vert.spv", "fragment": f"{name}.frag.spv"}}
            if target.explicit_layout
            else {}
        )

    def _samplers(self, out_dir: str) -> list[dict[str, object]]:
        return [
            {
                "name": s.name,
                "unit": s.unit,
                "texture": self._relative(s.path, out_dir),
                "wrap": "repeat",
                "filter": "trilinear",
                "color_space": "as stored",
            }
            for s in self.interface.samplers
        ]

    def _relative(self, path: str, out_dir: str) -> str:
        """A path the .mat file names, from `out_dir`."""
        base = self.material.ir.source_dir or "."
        return os.path.relpath(os.path.join(base, path), out_dir).replace(os.sep, "/")
