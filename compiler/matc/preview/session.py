"""What `matc preview` does between the compiler and the renderer: build a
material in memory exactly as `matc build` would (or read a built one from its
manifest), render views of it, and map a driver's log back to .mat lines."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from matc.driver import Compilation, MaterialBuild
from matc.ir.shading import OutputStage
from matc.preview.environment import Environment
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
    data = build.manifest.data(folder)
    return BuiltMaterial(
        build.shaders.vertex,
        build.shaders.fragment,
        data,
        folder,
        camera=plan.scene.camera if plan is not None else "perspective",
        scene_uniforms={u.name: u.default for u in interface.scene_uniforms},
        environment=environment_of(data, lambda layout: _prefiltered_bytes(plan, layout)),
    )


def _prefiltered_bytes(plan: Any, layout: dict[str, Any]) -> bytes:
    """The data file a build writes for the plan's environment, made (or taken
    from the cache) as the manifest's layout says it was."""
    from matc.environment import blob, prefiltered

    environment = plan.scene.environment
    made = prefiltered(
        environment,
        plan.scene.source_dir or ".",
        size=int(layout["face_size"]),
        samples=int(layout["prefilter"]["samples"]),
    )
    return blob.encode(made)


def built_from_manifest(path: str) -> BuiltMaterial:
    """A material as `matc build` left it on disk: NAME.json beside its shaders
    (and a scene's environment data, SCENE.environment.bin)."""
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

    def on_disk(layout: dict[str, Any]) -> bytes:
        from matc.preview.environment import read_data

        return read_data(folder, str(scene.get("name", "")), layout)

    return BuiltMaterial(
        vertex,
        fragment,
        data,
        folder,
        camera=camera,
        scene_uniforms=uniforms,
        environment=environment_of(data, on_disk),
    )


def manifest_scene_uniforms(scene: dict[str, Any]) -> dict[str, tuple[float, ...]]:
    """Each dynamic value's uniform and the value written, from a manifest's
    `scene` (a light's field, the ambient, the environment's intensity, the
    exposure: each with `uniform` and `default`)."""
    entries = [field for light in scene.get("lights", ()) for field in light["fields"].values()]
    entries.append(scene.get("ambient"))  # None where the scene has no ambient term
    entries.append(scene.get("environment", {}).get("intensity"))
    entries.append(scene.get("output_stage", {}).get("exposure"))
    return {
        entry["uniform"]: tuple(float(x) for x in entry["default"])
        for entry in entries
        if isinstance(entry, dict) and "uniform" in entry
    }


def environment_of(
    manifest: dict[str, Any], data: Callable[[dict[str, Any]], bytes]
) -> Environment | None:
    """What the preview binds of the manifest's scene environment (None where
    its shaders have none): `data` gives the data file's bytes for its layout."""
    scene = manifest.get("scene")
    entry = scene.get("environment") if isinstance(scene, dict) else None
    if not isinstance(entry, dict):
        return None
    assert isinstance(scene, dict)
    layout = entry["data"]
    return Environment(
        data(layout),
        layout,
        matrix_uniform=str(entry["matrix"]["uniform"]),
        sampler=str(entry["specular"]["name"]),
        unit=int(entry["specular"]["unit"]),
        rotation=float(entry["rotation"]["degrees"][0]),
        intensity=_written(entry["intensity"]),
        exposure=_written(scene.get("output_stage", {}).get("exposure", {"value": [0.0]})),
        stage=manifest_stage(manifest),
    )


def with_exposure(material: BuiltMaterial, stops: float) -> BuiltMaterial | None:
    """The material with its dynamic exposure's uniform (SceneExposure) at
    `stops`, the background's too; None where the shaders have no such uniform."""
    scene = material.manifest.get("scene")
    entry = scene.get("output_stage", {}).get("exposure") if isinstance(scene, dict) else None
    if not isinstance(entry, dict) or "uniform" not in entry:
        return None
    uniforms = material.scene_uniforms | {str(entry["uniform"]): (stops,)}
    env = material.environment
    env = None if env is None else replace(env, exposure=stops)
    return replace(material, scene_uniforms=uniforms, environment=env)


def with_environment_rotation(material: BuiltMaterial, degrees: float) -> BuiltMaterial | None:
    """The material with its environment turned `degrees` about +Y (in
    EnvironmentMatrix); None where the shaders have no environment."""
    if material.environment is None:
        return None
    return replace(material, environment=replace(material.environment, rotation=degrees))


def _written(entry: dict[str, Any]) -> float:
    """A manifest value's number: a constant's, or a uniform's default."""
    return float(entry["value" if "value" in entry else "default"][0])


def manifest_stage(manifest: dict[str, Any]) -> OutputStage:
    """The output stage the shaders write, as the manifest reports it (the
    scene's output_stage entry, else the pbr entry's)."""
    scene = manifest.get("scene")
    entry = scene.get("output_stage") if isinstance(scene, dict) else None
    if not isinstance(entry, dict):
        entry = manifest.get("pbr") or {}
    tonemap, encoding = entry.get("tonemap", "none"), entry.get("encoding", "linear")
    return OutputStage(
        None if tonemap == "none" else str(tonemap), None if encoding == "linear" else str(encoding)
    )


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
