"""The viewer's written scenes: the ones a file sees, and its materials built in one.

The page's scene picker lists `Analysis.scenes` (the file's own, then its
imports'), and the default (no scene: the seed's one light, which the page's
light controls drive). Picking one rebuilds the file's materials in it, from
the analysis the page's document came from (the same text, never read again):

    analysis -> specialise(typed, scene) -> passes -> _build(plan=) (glsl300es)

as `matc build --scene S` does (matc.variants: a scene's mesh file read for
what it holds, each material specialised; the driver's passes and build).

A dynamic field of the scene is a uniform of the program (its name, light,
field, type and starting value in the program's `scene_uniforms`), which the
page sets every frame: moving a dynamic light rebuilds nothing. The document
describes each scene in the page's terms:

    "scenes": [{"name", "camera", "ambient": {"value", "dynamic"},
                "exposure": {"value", "dynamic"},
                "environment": {"source", "fields": [FIELD]} | null,
                "lights": [{"name", "kind", "dynamic", "fields": [FIELD]}]}]
    FIELD = {"name", "value", "dynamic", "color", "low", "high"}
    "scene_name": NAME | null      # the scene this document's programs were built in
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from typing import Any

from matc.diagnostics import sort_diagnostics
from matc.driver import Compilation, MaterialBuild, _build, no_cyclic_gc
from matc.ir.scene import (
    ENVIRONMENT_FIELDS,
    LIGHT_KINDS,
    Environment,
    Light,
    LightField,
    Mesh,
    Scene,
    SceneValue,
)
from matc.passes import PassOptions, optimise
from matc.variants import specialise_all, with_mesh_files

# A written scene's own mesh file in the page: boot.meshes["scene:NAME"] of an
# exported page (served: mesh/file.bin?scene=NAME); viewer.js's SCENE_MESH.
SCENE_MESH = "scene:"


def find_scene(compilation: Compilation, name: str) -> Scene | None:
    """The scene of that exact name that the compiled file sees (a page's
    request names one; nothing else is looked up)."""
    return next((s for s in compilation.analysis.scenes if s.name == name), None)


def build_in_scene(
    compilation: Compilation, scene: Scene, target: str, mesh: Mesh | None = None
) -> Compilation:
    """The file's materials specialised to the scene (to `mesh` in place of
    the scene's own: the page draws the user's mesh file, `matc view --mesh`);
    the scene's errors (a mesh without what a material reads, a mesh file that
    cannot be read) make it a compilation with no builds."""
    analysis = compilation.analysis
    if analysis.has_errors:
        return compilation
    builds: list[MaterialBuild] = []
    with no_cyclic_gc():
        scenes, found = with_mesh_files((scene,))
        if mesh is not None:
            scenes = tuple(replace(s, mesh=mesh) for s in scenes)
        variants = specialise_all(analysis.typed, scenes)
        found += [d for v in variants for d in v.specialised.diagnostics]
        for variant in variants:
            if variant.specialised.ok:
                lean = optimise(variant.specialised.material, PassOptions())
                built = _build(lean, analysis.sources, target, plan=variant.specialised.plan)
                builds.append(replace(built, scene=variant.scene))
    every = dict.fromkeys([*analysis.diagnostics, *found])
    checked = replace(analysis, diagnostics=tuple(sort_diagnostics(every)))
    return Compilation(checked, () if checked.has_errors else tuple(builds))


def against_mesh_file(compilation: Compilation, mesh: Mesh) -> Compilation:
    """The default's compilation (no scene picked) checked against the user's
    mesh file (`matc view --mesh FILE`), as `matc preview --mesh FILE` checks
    it: E065/E066 where a material reads what the file lacks (a file without
    uvs under a texture), which would otherwise be drawn with uvs of 0; then no
    builds, as a compile with errors has none."""
    from matc.preview.mesh_files import seed_mesh_diagnostics  # only with a mesh file

    analysis = compilation.analysis
    if analysis.has_errors:
        return compilation
    found = seed_mesh_diagnostics(analysis.typed, mesh)
    if not found:
        return compilation
    every = dict.fromkeys([*analysis.diagnostics, *found])
    checked = replace(analysis, diagnostics=tuple(sort_diagnostics(every)))
    return Compilation(checked, () if checked.has_errors else compilation.builds)


def scene_mesh_buffer(scene: Scene) -> bytes | None:
    """The arrays of the mesh file the scene writes (`mesh = "model.glb"`) as
    the page uploads them (payload.pack_mesh of preview.mesh_files' read),
    never the file itself; None where it writes none, or where the file is
    outside the project or unreadable (matc.variants.with_mesh_files' E060-E064,
    which the scene's build reports: nothing is read past them)."""
    if scene.mesh.path is None:
        return None
    _, problems = with_mesh_files((scene,))
    if problems:
        return None
    from matc.view.payload import MeshFile, read_mesh_file  # (payload imports this module)

    found = read_mesh_file(os.path.join(scene.source_dir or "", scene.mesh.path))
    return found.buffer if isinstance(found, MeshFile) else None


def scene_uniforms(build: MaterialBuild) -> list[dict[str, Any]]:
    """The program's uniforms that the scene's dynamic fields became (the page sets them)."""
    return [
        {
            "name": u.name,
            "light": u.light,
            "field": u.field,
            "type": u.type,
            "default": [float(v) for v in u.default],
        }
        for u in build.shaders.interface.scene_uniforms
    ]


def scene_list(scenes: tuple[Scene, ...]) -> list[dict[str, Any]]:
    return [
        {
            "name": scene.name,
            "camera": scene.camera,
            "ambient": _value(scene.ambient),
            "exposure": _value(scene.exposure),
            "environment": _environment(scene.environment),
            "lights": [_light(light) for light in scene.lights],
            # `mesh = "model.glb"`: the page draws it (mesh/file.bin?scene=NAME), by base name
            "mesh_file": None if scene.mesh.path is None else os.path.basename(scene.mesh.path),
        }
        for scene in scenes
    ]


def _value(value: SceneValue) -> dict[str, Any]:
    return {"value": [float(v) for v in value.value], "dynamic": value.dynamic}


def _environment(environment: Environment | None) -> dict[str, Any] | None:
    """The environment's fields in the page's terms (a dynamic intensity is the
    uniform its slider sets; the rotation is always the page's, EnvironmentMatrix)."""
    if environment is None:
        return None
    fields = [_spec(environment.get(spec.name), spec) for spec in ENVIRONMENT_FIELDS]
    return {"source": environment.source, "fields": fields}


def _light(light: Light) -> dict[str, Any]:
    fields = [_field(light, spec) for spec in LIGHT_KINDS[light.kind].fields]
    return {"name": light.name, "kind": light.kind, "dynamic": light.dynamic, "fields": fields}


def _field(light: Light, spec: LightField) -> dict[str, Any]:
    return _spec(light.get(spec.name), spec)


def _spec(value: SceneValue, spec: LightField) -> dict[str, Any]:
    """A field as the page's control reads it: its range from the table (None
    where unbounded, JSON having no infinity)."""
    return {
        "name": spec.name,
        "value": [float(v) for v in value.value],
        "dynamic": value.dynamic,
        "color": spec.name == "color",
        "low": spec.low if math.isfinite(spec.low) else None,
        "high": spec.high if math.isfinite(spec.high) else None,
    }
