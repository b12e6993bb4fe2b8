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

A one-file target (wgsl, hlsl) writes the GLSL manifest's fields with its own
shader's names, files and bindings (`one_file_manifest`), and every default as
numbers: its host packs them into the one uniform buffer, where a literal of
any shading language would have to be parsed first.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from matc import ir
from matc.backends.layout import Layout
from matc.backends.shader_interface import LIGHT_DIRECTION, Interface
from matc.ir.shading import OutputStage
from matc.ir.types import type_name
from matc.reference import pbr

if TYPE_CHECKING:
    from matc.specialise import ScenePlan

T = TypeVar("T")

VERTEX_UNIFORM_MEANING = {
    "MVP": "projection * view * model",
    "ModelViewMatrix": "view * model",
    "NormalMatrix": "inverse transpose of the upper 3x3 of ModelViewMatrix",
    "LightDirStatic": LIGHT_DIRECTION[3],
}


def vertex_meaning(interface: Interface, name: str) -> str:
    """What a vertex-stage uniform holds: a matrix's, the light's direction's."""
    if name in VERTEX_UNIFORM_MEANING:
        return VERTEX_UNIFORM_MEANING[name]
    return interface.vertex_defaults[name][1]


def param_uniforms(interface: Interface) -> list[dict[str, object]]:
    """The material's params as uniforms, with their defaults (the host sets them)."""
    return [
        {"name": p.name, "param": p.param, "type": type_name(p.width), "default": list(p.default)}
        for p in interface.params
    ]


def engine_uniforms(
    interface: Interface, default: Callable[[tuple[float, ...]], T]
) -> list[dict[str, str | T]]:
    """The scene's uniforms (matrices, light) the shaders read, vertex stage first;
    the light's with its `default` (the matrices have none)."""
    known = interface.vertex_defaults
    engine: list[dict[str, str | T]] = [
        {"name": n, "type": t, "stage": "vertex", "meaning": vertex_meaning(interface, n)}
        | ({"default": default(known[n][0])} if n in known else {})
        for n, t in interface.vertex_uniforms
    ]
    engine += [  # a default () is none: the host sets it each frame
        {"name": n, "type": t, "stage": "fragment"}
        | ({"default": default(d)} if d else {})
        | {"meaning": doc}
        for n, t, d, doc in interface.fragment_light
    ]
    return engine


def one_file_manifest(
    manifest: Manifest,
    interface: Interface,
    layout: Layout,
    out_dir: str,
    shaders: dict[str, object],
    bindings: dict[str, object],
) -> dict[str, Any]:
    """The manifest of a one-file target (wgsl, hlsl): the GLSL manifest's fields,
    with the shader's `interface` (its names), its `shaders` and `bindings`,
    each sampler named after its texture, and every default as numbers (a list
    of floats, as the params' defaults): the host writes them into the one
    uniform buffer at `layout`'s offsets, and the shader's syntax is no help there."""
    data = manifest.fields(out_dir, list)
    data.pop("bindings", None)
    data["shaders"] = shaders
    data["uniforms"] = param_uniforms(interface)
    for sampler in data["samplers"]:  # the shader's texture at the same unit
        binding = next(t for t in layout.textures if t.unit == sampler["unit"])
        sampler["name"] = binding.texture
    data["bindings"] = bindings
    environment = data.get("scene", {}).get("environment")
    if environment is not None and layout.environment is not None:  # the module's bindings
        assert interface.environment is not None
        for key in ("set", "binding", "sampler", "sampler_binding"):
            environment["specular"].pop(key, None)
        texture, sampler = layout.environment
        environment["specular"] |= {
            "name": interface.environment.specular,
            "binding": texture,
            "sampler": interface.environment.sampler,
            "sampler_binding": sampler,
        }
    return data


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

    def environment_binding(self, interface: Interface) -> dict[str, object]:
        """How a scene's environment cube map is bound (set, binding; none by name)."""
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
    def stem(self) -> str:
        """What the shader files are named: NAME, or NAME.SCENE for a scene's variant."""
        name = self.material.ir.name
        plan = self.interface.scene
        if plan is None:
            return name
        from matc.ir.scene import variant_name  # (cold start: loaded for a scene)

        return variant_name(name, plan.scene.name)

    @property
    def uniforms(self) -> list[dict[str, object]]:
        """The params the host sets, with their defaults."""
        return param_uniforms(self.interface)

    @property
    def engine_uniforms(self) -> list[dict[str, str]]:
        """The scene's uniforms (matrices, light) the shaders read, vertex stage first,
        with the light's defaults as the target spells them."""
        return engine_uniforms(self.interface, self.target.constant)

    def text(self, out_dir: str) -> str:
        """NAME.json as `matc build` writes it into `out_dir`."""
        return json.dumps(self.data(out_dir), indent=2) + "\n"

    def data(self, out_dir: str) -> dict[str, Any]:
        """The manifest's fields; paths are relative to `out_dir` (where it lands), with '/'."""
        return self.fields(out_dir, self.target.constant)

    def fields(
        self, out_dir: str, default: Callable[[tuple[float, ...]], object]
    ) -> dict[str, Any]:
        """`data`, with the light's defaults written by `default`."""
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
            "shaders": self.target.shaders(self.stem),
            "uniforms": self.uniforms,
            "samplers": self._samplers(out_dir),
            "engine_uniforms": engine_uniforms(interface, default),
            "attributes": [{"name": n, "type": t} for n, t in interface.attributes],
            "varyings": [{"name": n, "type": t} for n, t in interface.varyings],
            "outputs": [{"name": "FragColor", "type": "vec4", "location": 0}],
        }
        if interface.scene is not None:  # a written scene's variant
            from matc.backends.scene_lighting import manifest_entry  # (cold start)

            space = "tangent" if interface.tangent_space else "eye"
            data["lighting_space"] = space if interface.lit else None
            scene = manifest_entry(interface.scene, interface.scene_uniforms)
            data["scene"] = scene | self._scene_fields()
        if m.shading == "pbr":  # what the host needs to know of the model; it binds nothing
            entry = pbr.manifest_entry(self._stage())
            if interface.scene is not None:  # the scene's light, not the seed's uniforms
                entry |= _scene_light_text(interface.scene)
            data["pbr"] = entry
        bindings = self.target.bindings(interface)
        if bindings is not None:
            data["bindings"] = bindings
        return data

    def _stage(self) -> OutputStage:
        """The output stage the shaders write (a scene's, else the material's)."""
        if self.interface.scene is None:
            return self.material.ir.output_stage
        from matc.backends.scene_environment import output_stage

        return output_stage(self.material.ir, self.interface.scene)

    def _scene_fields(self) -> dict[str, object]:
        """A scene's environment and output stage (matc.backends.scene_environment)."""
        plan = self.interface.scene
        assert plan is not None
        written = plan.scene.output.stage.active or plan.exposure
        if self.interface.environment is None and not written:
            return {}
        from matc.backends.scene_environment import manifest_fields

        binding = self.target.environment_binding(self.interface)
        return manifest_fields(self.material.ir, self.interface, binding)

    def _samplers(self, out_dir: str) -> list[dict[str, object]]:
        from matc.ir.texture import MANIFEST_SPACES  # (loaded: the interface planned them)

        return [
            {
                "name": s.name,
                "unit": s.unit,
                "texture": self._relative(s.path, out_dir),
                "wrap": s.options.wrap,
                "filter": s.options.filter,
                "color_space": MANIFEST_SPACES[s.space],  # the host's format (T's textures)
            }
            | ({"default": list(s.options.default)} if s.options.default is not None else {})
            for s in self.interface.samplers
        ]

    def _relative(self, path: str, out_dir: str) -> str:
        """A path the .mat file names, from `out_dir`."""
        base = self.material.ir.source_dir or "."
        return os.path.relpath(os.path.join(base, path), out_dir).replace(os.sep, "/")


def _scene_light_text(plan: ScenePlan) -> dict[str, str]:
    """The pbr entry's direct_light and ambient in a scene's variant: what the
    scene lights it with (its `scene` entry names the values and uniforms)."""
    direct = "each of scene.lights: its radiance x the BRDF" if plan.lights else "none"
    if plan.environment:
        ambient = "the image-based light of scene.environment (split sum)"
    elif plan.ambient:
        ambient = "uniform environment of radiance scene.ambient (split sum)"
    else:
        ambient = "none"
    return {"direct_light": direct, "ambient": ambient}
