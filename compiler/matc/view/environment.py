"""A written scene's environment in the viewer: what the page binds for
image-based light (a pbr material in a scene with `environment:`).

A program built in such a scene carries, beside its uniforms,

    "environment": {"sampler", "unit", "matrix",      # the names the shaders declare
                    "rotation": degrees, "intensity", "exposure",   # as built
                    "url": "environment/SCENE.bin",   # the data, served by the page's host
                    "mips": [{"size", "offset", "face_bytes"}], "bytes",
                    "background": {"vertex", "fragment"}}   # GLSL ES 3.00

all read from the manifest's `scene.environment` and `scene.output_stage`
entries (what any host reads; matc.backends.scene_environment writes them).
The page uploads the data (RGBA16F, mip-major, faces +X..-Z: the file
`matc build` writes, matc.environment.blob) into a cube texture with its
mips, sets EnvironmentMatrix from its orbit camera and the rotation control
every frame (matc.preview.environment.matrix's formula: the environment's
rotation about +Y after the view's rotation undone), and may draw the
environment behind the mesh: the cube's level 0 along each pixel's view ray,
times the intensity and 2^exposure, through the output stage the material's
shaders write (the backend's own text, matc.backends.glsl.lighting), as
`matc preview` draws its background.

The data is made only for a scene the page's file compiled (the server's
SceneBuilds), from that compile's scene, never from a name or path in a
request: a .mat file is untrusted input.
"""

from __future__ import annotations

from typing import Any

from matc.backends.glsl import background
from matc.driver import MaterialBuild
from matc.ir.scene import Scene
from matc.ir.shading import OutputStage

ROUTE = "environment/"  # the page's URL of a scene's data: environment/SCENE.bin
SUFFIX = ".bin"


def url(scene: str) -> str:
    return f"{ROUTE}{scene}{SUFFIX}"


def program_environment(build: MaterialBuild, data_url: str) -> dict[str, Any] | None:
    """What the page binds for the build's image-based light; None where its
    shaders have none."""
    if build.shaders.interface.environment is None:
        return None
    manifest = build.manifest.data(".")
    scene = manifest["scene"]
    entry = scene["environment"]
    layout = entry["data"]
    names = build.shaders.interface.environment
    return {
        "sampler": names.specular,
        "unit": names.unit,
        "matrix": names.matrix,
        "rotation": float(entry["rotation"]["degrees"][0]),
        "intensity": _written(entry["intensity"]),
        "exposure": _written(scene.get("output_stage", {}).get("exposure", {"value": [0.0]})),
        "url": data_url,
        "mips": [
            {k: int(mip[k]) for k in ("size", "offset", "face_bytes")} for mip in layout["mips"]
        ],
        "bytes": int(layout["bytes"]),
        "background": {
            "vertex": background.background_vertex("glsl300es"),
            "fragment": background.background_fragment("glsl300es", _stage(manifest)),
        },
    }


def _written(entry: dict[str, Any]) -> float:
    """A manifest value's number: a constant's, or a uniform's starting value."""
    return float(entry["value" if "value" in entry else "default"][0])


def _stage(manifest: dict[str, Any]) -> OutputStage:
    """The output stage the shaders write, as the manifest reports it."""
    entry = manifest["scene"].get("output_stage") or manifest.get("pbr") or {}
    tonemap, encoding = entry.get("tonemap", "none"), entry.get("encoding", "linear")
    return OutputStage(
        None if tonemap == "none" else str(tonemap), None if encoding == "linear" else str(encoding)
    )


def environment_bytes(scene: Scene, layout_of: dict[str, Any] | None = None) -> bytes:
    """The data file `matc build --scene` writes for the scene's environment
    (from matc.environment's cache where it holds it), at the size and sample
    count the shaders were built with (`layout_of`: a manifest's data entry;
    None: the defaults, as the build uses)."""
    from matc import environment as env

    assert scene.environment is not None
    size = int(layout_of["face_size"]) if layout_of else env.DEFAULT_SIZE
    samples = int(layout_of["prefilter"]["samples"]) if layout_of else env.DEFAULT_SAMPLES
    made = env.prefiltered(scene.environment, scene.source_dir, size=size, samples=samples)
    (data,) = env.environment_files(scene.name, made).values()
    return data
