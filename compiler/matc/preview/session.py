"""What `matc preview` does between the compiler and the renderer: build a
material in memory exactly as `matc build` would (or read a built one from its
manifest), render views of it, and map a driver's log back to .mat lines."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from matc.driver import Compilation, MaterialBuild
from matc.preview.render import BuiltMaterial, FloatImage, Renderer, View

SHEET_MESHES = ("sphere", "cube", "cylinder", "teapot")
# The pbr chart (`--sheet` on a pbr material with float params named these):
# roughness over CHART_COLUMNS steps 0..1 left to right, a row per metallic value.
CHART_PARAMS = ("roughness", "metallic")
CHART_COLUMNS = 6
CHART_METALLIC = (0.0, 1.0)


def built_materials(compilation: Compilation) -> list[BuiltMaterial]:
    """The shaders and manifest `matc build` would write, for each material."""
    return [built_material(build) for build in compilation.builds]


def built_material(build: MaterialBuild) -> BuiltMaterial:
    """One build, ready for the renderer. The manifest is written as if beside
    the .mat file, so its paths start there."""
    folder = os.path.dirname(build.manifest.source_path) or "."
    interface = build.manifest.interface
    plan = interface.scene  # a written scene's (`--scene`), or None: the seed's
    return BuiltMaterial(
        build.shaders.vertex,
        build.shaders.fragment,
        build.manifest.data(folder),
        folder,
        camera=plan.scene.camera if plan is not None else "perspective",
        scene_uniforms={u.name: u.default for u in interface.scene_uniforms},
    )


def built_from_manifest(path: str) -> BuiltMaterial:
    """A material as `matc build` left it on disk: NAME.json beside its shaders."""
    with open(path, encoding="utf-8") as handle:
        data = json.load(handle)
    folder = os.path.dirname(path) or "."
    shaders = data["shaders"]
    with open(os.path.join(folder, shaders["vertex"]), encoding="utf-8") as handle:
        vertex = handle.read()
    with open(os.path.join(folder, shaders["fragment"]), encoding="utf-8") as handle:
        fragment = handle.read()
    scene = data.get("scene")  # a scene's variant: its camera and dynamic fields
    if not isinstance(scene, dict):
        return BuiltMaterial(vertex, fragment, data, folder)
    camera = str(scene.get("camera", "perspective"))
    uniforms = manifest_scene_uniforms(scene)
    return BuiltMaterial(vertex, fragment, data, folder, camera=camera, scene_uniforms=uniforms)


def manifest_scene_uniforms(scene: dict[str, Any]) -> dict[str, tuple[float, ...]]:
    """Each dynamic field's uniform and the value written, from a manifest's
    `scene` (a light's field, or the ambient, with `uniform` and `default`)."""
    entries = [field for light in scene.get("lights", ()) for field in light["fields"].values()]
    entries.append(scene.get("ambient"))  # None where the scene has no ambient term
    return {
        entry["uniform"]: tuple(float(x) for x in entry["default"])
        for entry in entries
        if isinstance(entry, dict) and "uniform" in entry
    }


def render_views(
    renderer: Renderer,
    material: BuiltMaterial,
    view: View,
    *,
    sheet: bool = False,
    turntable: int = 0,
) -> tuple[list[FloatImage], str | None]:
    """One image, the four meshes side by side, or turntable frames about Y."""
    if turntable:
        frames = []
        log = None
        for index in range(turntable):
            camera = replace(view.camera, yaw=view.camera.yaw + 360.0 * index / turntable)
            rendered = renderer.render(material, replace(view, camera=camera))
            frames.append(rendered.image)
            log = log or rendered.driver_log
        return frames, log
    chart = chart_cells(material) if sheet else None
    if chart is not None:  # the pbr chart: one program, the params set per sphere
        rendered = renderer.render_cells(material, view, chart, columns=CHART_COLUMNS)
        return [rendered.image], rendered.driver_log
    if sheet:
        parts = [renderer.render(material, replace(view, mesh=mesh)) for mesh in SHEET_MESHES]
        image = np.concatenate([p.image for p in parts], axis=1)
        return [image], next((p.driver_log for p in parts if p.driver_log), None)
    rendered = renderer.render(material, view)
    return [rendered.image], rendered.driver_log


def chart_cells(material: BuiltMaterial) -> list[dict[str, tuple[float, ...]]] | None:
    """The pbr chart's spheres, each its params' uniforms (roughness j / (COLUMNS
    - 1), metallic of its row), where the material is pbr and has float params
    named `roughness` and `metallic` the build kept; else None (the sheet of meshes)."""
    manifest = material.manifest
    floats = {
        u["param"]: u["name"] for u in manifest["uniforms"] if "param" in u and u["type"] == "float"
    }
    if manifest.get("shading") != "pbr" or not all(p in floats for p in CHART_PARAMS):
        return None
    roughness, metallic = (floats[p] for p in CHART_PARAMS)
    last = CHART_COLUMNS - 1
    return [
        {roughness: (j / last,), metallic: (m,)}
        for m in CHART_METALLIC
        for j in range(CHART_COLUMNS)
    ]


_LOG_LINE = re.compile(r"^\s*(\d+):(\d+)\((\d+)\):\s*(.*)$")
_ORIGIN = re.compile(r"//\s*(\S+\.mat):(\d+)\s*$")


def explain_driver_log(log: str, fragment: str, vertex: str) -> list[str]:
    """Each `0:LINE(COL): message` of the driver, with the .mat line the
    generated line came from (its `// file.mat:N` comment, or the nearest one
    above it)."""
    stage_lines = {"fragment": fragment.splitlines(), "vertex": vertex.splitlines()}
    stage = "fragment"
    out = []
    for raw in log.splitlines():
        lowered = raw.lower()
        if "vertex" in lowered and "shader" in lowered:
            stage = "vertex"
        elif "fragment" in lowered and "shader" in lowered:
            stage = "fragment"
        match = _LOG_LINE.match(raw)
        if not match:
            if raw.strip():
                out.append(raw.strip())
            continue
        line = int(match.group(2))
        out.append(
            f"{stage} shader line {line}{_origin(stage_lines[stage], line)}: {match.group(4)}"
        )
    return out


def _origin(lines: Sequence[str], line: int) -> str:
    for index in range(min(line, len(lines)) - 1, -1, -1):
        found = _ORIGIN.search(lines[index])
        if found:
            return f" (from {found.group(1)}:{found.group(2)})"
    return ""
