"""Image-based light drawn by wgpu (lavapipe), the three targets it runs: the
WGSL module, the HLSL file (glslang's SPIR-V) and the vulkan target's SPIR-V,
each with the environment's real cube map bound (the bytes of the data file a
build writes, every mip, RGBA16F, trilinear) and a turned EnvironmentMatrix,
on the quad of tests/test_scene_shaders.py, against the float64 reference
(matc.reference.image_light: the split sum from the cube as the GPU reads
it). Every pbr example in std's Studio and StudioSun and examples/scenes.mat's
Sky, then the extremes (roughness 0 and 1, a grazing view, intensity 0 and
1e30, exposure +-20 stops). The worst error is reported in 8-bit steps
(`pytest -s` prints them). And #15's gap: textured and masked materials in
scenes drawn by wgpu (WGSL, HLSL) against the reference. Runs in a process of
its own (the Makefile's WGPU_TESTS)."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLE_SCENES, example_files
from fragment_harness import load_images, report_error
from hlsl_fragment_harness import hlsl_spirv
from scene_cases import SCENES as TEST_SCENES
from scene_cases import build_file, build_source
from test_scene_shaders import SIZE, _matrices, quad_fragments
from wgpu_harness import Texture, render_spirv, render_wgsl
from wgsl_fragment_harness import pack_uniforms

from matc.backends.glsl.spirv import compile_spirv
from matc.backends.glsl.target import ATTRIBUTE_LOCATIONS, texture_bindings, uniform_blocks
from matc.backends.hlsl.writer import HlslOptions
from matc.backends.hlsl.writer import generate as generate_hlsl
from matc.backends.shader_interface import Interface
from matc.backends.wgsl import WgslOptions
from matc.backends.wgsl import generate as generate_wgsl
from matc.driver import CompileOptions, MaterialBuild, analyse, load
from matc.environment import Prefiltered, blob, prefiltered, rotation_matrix
from matc.ir.scene import Scene, SceneValue
from matc.reference import Scene as Host
from matc.reference import shade
from matc.syntax.source import Source

SOURCE = Source("example.mat", "")
STEP = 1.0 / 255.0
# Half an 8-bit step for float32 against float64, and what the cube lookup
# adds: lavapipe filters with 8-bit weights (1/256 of a texel difference), as
# llvmpipe does in tests/test_ibl_gpu.py's bound for GL.
BOUND = 1.5 * STEP
QUAD = {
    "VertexPosition": [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
    "VertexTexCoord": [(0, 0), (1, 0), (0, 1), (1, 0), (1, 1), (0, 1)],
    "VertexNormal": [(0, 0, 1)] * 6,
    "VertexTangent": [(1, 0, 0, 1)] * 6,
}
TARGETS = ("wgsl", "hlsl", "vulkan")


def _scenes() -> dict[str, Scene]:
    source, problem = load(str(EXAMPLE_SCENES))
    assert problem is None
    names = ("Studio", "StudioSun", "Sky")
    analysis = analyse(source, CompileOptions(scenes=names))
    assert not analysis.has_errors, analysis.diagnostics
    found = {scene.name: scene for scene in analysis.scenes}
    return {name: found[name] for name in names}


SCENES = _scenes()


def _view() -> np.ndarray:
    """A turned camera's world-to-eye rotation (yaw 35, pitch 25 degrees)."""
    yaw, pitch = np.radians(35.0), np.radians(25.0)
    turn = np.array(
        [[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]], float
    )
    tilt = np.array(
        [[1, 0, 0], [0, np.cos(pitch), -np.sin(pitch)], [0, np.sin(pitch), np.cos(pitch)]], float
    )
    result: np.ndarray = tilt @ turn
    return result


def environment_matrix(scene: Scene) -> np.ndarray:
    """EnvironmentMatrix for _view(): its inverse, then the rotation about +Y."""
    assert scene.environment is not None
    result: np.ndarray = rotation_matrix(scene.environment.get("rotation").value[0]) @ _view().T
    return result


def made(scene: Scene) -> Prefiltered:
    assert scene.environment is not None
    return prefiltered(scene.environment, scene.source_dir)


def _values(interface: Interface, scene: Scene) -> dict[str, Any]:
    """The matrices, EnvironmentMatrix, every other uniform at its default."""
    values: dict[str, Any] = dict(_matrices())
    for name, _, default, _ in interface.fragment_light:
        if default:
            values[name] = default
    for param in interface.params:
        values[param.name] = param.default
    if interface.environment is not None:
        values[interface.environment.matrix] = environment_matrix(scene)
    return values


def _vertices(interface: Interface, fixed: bool = False) -> dict[int, np.ndarray]:
    """The quad's attributes at their locations (`fixed`: vulkan's, per name)."""
    return {
        ATTRIBUTE_LOCATIONS[name] if fixed else location: np.array(QUAD[name], dtype=np.float32)
        for location, (name, _) in enumerate(interface.attributes)
    }


def _textures(
    interface: Interface, pairs: list[tuple[int, int]], cube: tuple[int, int] | None, build: Any
) -> list[Texture]:
    """The material's images at their bindings, then the cube map at its own."""
    out = []
    if interface.samplers:
        paths = {
            s.path: Path(disk) for s, disk in zip(interface.samplers, build.textures, strict=True)
        }
        images = load_images(paths)
        for sampler, (texture, binding) in zip(interface.samplers, pairs, strict=True):
            image = images[sampler.path]
            srgb = sampler.space == "srgb"  # the host's format decodes it (T's spaces): 8 bits
            if srgb:
                image = np.round(np.asarray(image) * 255.0).astype(np.uint8)
            out.append(Texture(image, texture, binding, srgb=srgb))
    plan = interface.scene
    if interface.environment is not None and cube is not None:
        assert plan is not None
        data = made(plan.scene)
        faces = (data.size, data.level_count)
        out.append(Texture(blob.encode(data), cube[0], cube[1], cube=faces))
    return out


def _rows(image: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(image[::-1]).reshape(-1, 4)  # wgpu's row 0 is the top


def draw(build: MaterialBuild, target: str) -> np.ndarray:
    """The build's material through `target`'s shaders, drawn by wgpu."""
    plan = build.shaders.interface.scene
    assert plan is not None
    scene = plan.scene
    if target == "vulkan":
        return _draw_vulkan(build, scene)
    if target == "wgsl":
        module = generate_wgsl(build.material, SOURCE, "", WgslOptions(scene=plan))
    else:
        module = generate_hlsl(build.material, SOURCE, "", HlslOptions(scene=plan))  # type: ignore[assignment]
    interface, layout = module.interface, module.layout
    pairs = [(t.texture_binding, t.sampler_binding) for t in layout.textures]
    textures = _textures(interface, pairs, layout.environment, build)
    uniforms = pack_uniforms(module, _values(interface, scene))
    vertices = _vertices(interface)
    if target == "wgsl":
        image = render_wgsl(module.text, uniforms, textures, size=(SIZE, SIZE), vertices=vertices)
    else:
        image = render_spirv(
            hlsl_spirv(module.text, "vs_main", "vertex"),
            hlsl_spirv(module.text, "fs_main", "fragment"),
            uniforms,
            textures,
            size=(SIZE, SIZE),
            vertices=vertices,
            vertex_entry="vs_main",
            fragment_entry="fs_main",
        )
    return _rows(image)


def _pack(members: Any, values: dict[str, Any], size: int) -> bytes:
    data = bytearray(size)
    for member in members:
        if member.name not in values:
            continue
        value = np.asarray(values[member.name], dtype=np.float32)
        if value.ndim == 2:  # std140: a matrix's columns 16 bytes apart
            for c in range(value.shape[1]):
                column = value[:, c]
                struct.pack_into(f"<{len(column)}f", data, member.offset + 16 * c, *column)
        else:
            flat = value.reshape(-1)
            struct.pack_into(f"<{len(flat)}f", data, member.offset, *flat)
    return bytes(data)


def _draw_vulkan(build: MaterialBuild, scene: Scene) -> np.ndarray:
    interface = build.shaders.interface
    values = _values(interface, scene)
    blocks = {b.binding: _pack(b.members, values, b.size) for b in uniform_blocks(interface)}
    pairs = [texture_bindings(s.unit) for s in interface.samplers]
    cube = None if interface.environment is None else texture_bindings(interface.environment.unit)
    image = render_spirv(
        compile_spirv(build.shaders.vertex, "vertex"),
        compile_spirv(build.shaders.fragment, "fragment"),
        blocks,
        _textures(interface, pairs, cube, build),
        size=(SIZE, SIZE),
        vertices=_vertices(interface, fixed=True),
    )
    return _rows(image)


def reference(build: MaterialBuild) -> tuple[np.ndarray, np.ndarray]:
    """The float64 colour of each quad fragment and whether it is kept (a mask)."""
    plan = build.shaders.interface.scene
    assert plan is not None
    scene = plan.scene
    images: dict[str, np.ndarray] = {}
    if build.shaders.interface.samplers:
        paths = {
            s.path: Path(disk)
            for s, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
        }
        images = load_images(paths)
    environment = made(scene) if scene.environment is not None else None
    matrix = environment_matrix(scene) if scene.environment is not None else None
    host = Host(textures=images, scene=scene, environment=environment, environment_matrix=matrix)
    colour, kept = shade(build.material, quad_fragments(), host)
    return colour, np.asarray(kept, dtype=bool)


@pytest.fixture(scope="module")
def worst() -> Iterator[dict[str, float]]:
    found: dict[str, float] = {}
    yield found
    print("\nworst error in 8-bit steps (wgpu on lavapipe vs float64):")
    for label, error in sorted(found.items()):
        print(f"  {label:60s} {error / STEP:6.3f}")


def _check(label: str, gpu: np.ndarray, ref: np.ndarray, worst: dict[str, float]) -> None:
    assert np.isfinite(gpu).all(), label
    report = report_error(gpu, ref)
    worst[label] = report["max_all"]
    assert report["max_all"] <= BOUND, (label, report["max_all"] / STEP, report)


def _pbr_builds(scene: Scene, target: str) -> list[tuple[str, MaterialBuild]]:
    out = []
    glsl = "vulkan" if target == "vulkan" else "glsl400"
    for path in example_files():
        for build in build_file(path, scene, glsl):
            if build.material.ir.shading == "pbr" and build.material.ir.blend != "masked":
                out.append((f"{path.name}:{build.material.ir.name}", build))
    return out


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("scene", list(SCENES))
def test_pbr_examples_match_the_reference(scene: str, target: str, worst: dict[str, float]) -> None:
    builds = _pbr_builds(SCENES[scene], target)
    assert len(builds) >= 4
    for label, build in builds:
        assert build.shaders.interface.environment is not None, label
        _check(f"{scene} {target} {label}", draw(build, target), reference(build)[0], worst)


EXTREMES = """
material Mirror {
    shading pbr
    output {
        base_color = vec3(0.95, 0.64, 0.54)
        metallic = 1
        roughness = 0
    }
}
material Rough {
    shading pbr
    output {
        base_color = vec3(0.8, 0.2, 0.1)
        metallic = 0
        roughness = 1
        occlusion = 0.5
    }
}
material Grazing {
    shading pbr
    output {
        base_color = vec3(0.5)
        metallic = 0.5
        roughness = 0.4
        normal = vec3(0.5 + 0.49 * texcoord().x, 0.5, 0.51)
    }
}
"""


def _with(scene: Scene, intensity: float, exposure: float) -> Scene:
    assert scene.environment is not None
    values = dict(scene.environment.values)
    values["intensity"] = SceneValue((intensity,))
    environment = replace(scene.environment, values=tuple(values.items()))
    return replace(scene, environment=environment, exposure=SceneValue((exposure,), True))


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize(
    ("intensity", "exposure"), [(1.0, 0.0), (1e30, 0.0), (1.0, 20.0), (1.0, -20.0), (0.0, 0.0)]
)
def test_extremes_match_the_reference(
    intensity: float, exposure: float, target: str, worst: dict[str, float]
) -> None:
    scene = _with(SCENES["Studio"], intensity, exposure)
    glsl = "vulkan" if target == "vulkan" else "glsl400"
    for build in build_source(Source("extremes.mat", EXTREMES), scene, glsl):
        label = f"extreme {target} {build.material.ir.name} x{intensity:g} {exposure:+g} stops"
        _check(label, draw(build, target), reference(build)[0], worst)


# ---- #15's gap: textured and masked materials in scenes, drawn by wgpu ----


def _textured_or_masked(scene: Scene) -> list[tuple[str, MaterialBuild]]:
    out = []
    for path in example_files():
        for build in build_file(path, scene):
            if build.shaders.interface.samplers or build.material.ir.blend == "masked":
                out.append((f"{path.name}:{build.material.ir.name}", build))
    return out


@pytest.mark.parametrize("target", ("wgsl", "hlsl"))
@pytest.mark.parametrize("scene", ["OneSun", "TwoLampsSpot", "NoTangents", "Studio"])
def test_textured_and_masked_materials_in_scenes(
    scene: str, target: str, worst: dict[str, float]
) -> None:
    chosen = SCENES[scene] if scene in SCENES else TEST_SCENES[scene]
    builds = _textured_or_masked(chosen)
    # an unlit scene (no lights) leaves Blinn-Phong's textures out: two are left
    assert len(builds) >= (2 if scene == "Studio" else 5)
    for label, build in builds:
        gpu, (ref, kept) = draw(build, target), reference(build)
        # a discarded fragment keeps the clear colour (-1), where the reference drops it
        assert (gpu[~kept] == -1.0).all(), label
        _check(f"{scene} {target} {label}", gpu[kept], ref[kept], worst)
