"""The manifest NAME.json: everything an engine needs to bind the material
without reading its GLSL. Written from the same interface plan as the shaders,
with what only the backend that wrote them knows (`ManifestTarget`: the shader
files, how a default is spelled, the bindings) from that backend.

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
from typing import Any, Protocol

from matc import ir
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


class ManifestTarget(Protocol):
    """What the backend that wrote the shaders tells the manifest
    (matc.backends.glsl.manifest.GlslManifestTarget for the GLSL dialects)."""

    @property
    def name(self) -> str:
        """The target, as --target spells it."""
        ...

    def constant(self, values: tuple[float, ...]) -> str:
        """A default as the manifest spells it."""
        ...

    def shaders(self, material: str) -> dict[str, object]:
        """The "shaders" field: the files and their language's version."""
        ...

    def bindings(self, interface: Interface) -> dict[str, object] | None:
        """The "bindings" field, or None where the host binds by name."""
        ...


@dataclass(frozen=True)
class Manifest:
    """One material's manifest, for the target its shaders were written for."""

    material: ir.TypedMaterial  # after the passes, as the shaders were written from it
    interface: Interface
    source_path: str  # the .mat file
    version: str  # matc's, for "generator"
    target: ManifestTarget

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
            | ({"default": self.target.constant(direction_default)} if n == direction else {})
            for n, t in self.interface.vertex_uniforms
        ]
        engine += [
            {
                "name": n,
                "type": t,
                "stage": "fragment",
                "default": self.target.constant(d),
                "meaning": doc,
            }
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
            "shaders": self.target.shaders(m.name),
            "uniforms": self.uniforms,
            "samplers": self._samplers(out_dir),
            "engine_uniforms": self.engine_uniforms,
            "attributes": [{"name": n, "type": t} for n, t in interface.attributes],
            "varyings": [{"name": n, "type": t} for n, t in interface.varyings],
            "outputs": [{"name": "FragColor", "type": "vec4", "location": 0}],
        }
        bindings = self.target.bindings(interface)
        if bindings is not None:
            data["bindings"] = bindings
        return data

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
