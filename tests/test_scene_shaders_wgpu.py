"""Shaders specialised to a written scene (issue #15), the one-file targets: every
example material in every test scene gives a WGSL module naga accepts and an
HLSL file glslang compiles (both entry points); the WGSL module, drawn by wgpu
(lavapipe) on the quad of tests/test_scene_shaders.py, matches the float64
reference in every scene, and so does the HLSL (glslang's SPIR-V, drawn by
wgpu); the manifest's uniforms are the WGSL module's. Runs
in a process of its own (the Makefile's WGPU_TESTS)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES
from fragment_harness import report_error
from hlsl_fragment_harness import hlsl_spirv, validate_hlsl
from scene_cases import SCENES, build_file, build_source, example_builds
from test_scene_shaders import SIZE, TOLERANCE, _matrices, _reference
from wgpu_harness import render_spirv, render_wgsl, validate_wgsl
from wgsl_fragment_harness import pack_uniforms

from matc.backends.hlsl.writer import HlslOptions, HlslShader
from matc.backends.hlsl.writer import generate as generate_hlsl
from matc.backends.shader_interface import Interface
from matc.backends.wgsl import WgslModule, WgslOptions
from matc.backends.wgsl import generate as generate_wgsl
from matc.backends.wgsl.output import material_files
from matc.driver import MaterialBuild
from matc.syntax.source import Source

SOURCE = Source("example.mat", "")  # line comments only: the text is not read back


def _wgsl(build: MaterialBuild) -> WgslModule:
    options = WgslOptions(scene=build.shaders.interface.scene)
    return generate_wgsl(build.material, SOURCE, "", options)


@pytest.mark.parametrize("scene", list(SCENES))
def test_every_example_validates(scene: str) -> None:
    for label, build in example_builds(scene):
        plan = build.shaders.interface.scene
        assert validate_wgsl(_wgsl(build).text) == [], label
        hlsl = generate_hlsl(build.material, SOURCE, "", HlslOptions(scene=plan))
        assert validate_hlsl(hlsl.text) == [], label


QUAD = {  # two triangles over clip space, the attributes of tests/gpu.py's quad
    "VertexPosition": [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
    "VertexTexCoord": [(0, 0), (1, 0), (0, 1), (1, 0), (1, 1), (0, 1)],
    "VertexNormal": [(0, 0, 1)] * 6,
    "VertexTangent": [(1, 0, 0, 1)] * 6,
}


def _values(interface: Interface) -> dict[str, Any]:
    """The matrices, and every uniform at its default (the host sets each)."""
    values: dict[str, Any] = dict(_matrices())
    for name, _, default, _ in interface.fragment_light:
        values[name] = default
    for uniform in interface.vertex_scene_uniforms:  # a tangent-space scene's directions
        values[uniform.name] = uniform.default
    for param in interface.params:
        values[param.name] = param.default
    return values


def _vertices(interface: Interface) -> dict[int, np.ndarray]:
    return {
        location: np.array(QUAD[name], dtype=np.float32)
        for location, (name, _) in enumerate(interface.attributes)
    }


def draw_wgsl(module: WgslModule) -> np.ndarray:
    """The module's own stages on the quad, (SIZE * SIZE, 4), rows bottom first."""
    uniforms = pack_uniforms(module, _values(module.interface))
    vertices = _vertices(module.interface)
    image = render_wgsl(module.text, uniforms, size=(SIZE, SIZE), vertices=vertices)
    return np.ascontiguousarray(image[::-1]).reshape(-1, 4)  # wgpu's row 0 is the top


def draw_hlsl(shader: HlslShader) -> np.ndarray:
    """The shader's entry points through glslang's SPIR-V, drawn as draw_wgsl."""
    image = render_spirv(
        hlsl_spirv(shader.text, "vs_main", "vertex"),
        hlsl_spirv(shader.text, "fs_main", "fragment"),
        pack_uniforms(shader, _values(shader.interface)),  # type: ignore[arg-type]  # one Layout
        size=(SIZE, SIZE),
        vertices=_vertices(shader.interface),
        vertex_entry="vs_main",
        fragment_entry="fs_main",
    )
    return np.ascontiguousarray(image[::-1]).reshape(-1, 4)


def _drawable(scene: str) -> list[tuple[str, MaterialBuild]]:
    """The examples without textures, a mask or a cube map (those:
    tests/test_ibl_shaders_wgpu.py and the targets' own harnesses)."""
    return [
        (label, build)
        for label, build in example_builds(scene)
        if not build.shaders.interface.samplers
        and build.material.ir.blend != "masked"
        and build.shaders.interface.environment is None
    ]


@pytest.mark.parametrize("scene", list(SCENES))
def test_wgsl_draws_match_the_reference(scene: str) -> None:
    drawn = _drawable(scene)
    assert len(drawn) >= 3
    for label, build in drawn:
        report = report_error(draw_wgsl(_wgsl(build)), _reference(build, SCENES[scene]))
        assert report["max_all"] <= TOLERANCE, (label, report)


@pytest.mark.parametrize("scene", list(SCENES))
def test_hlsl_draws_match_the_reference(scene: str) -> None:
    for label, build in _drawable(scene):
        plan = build.shaders.interface.scene
        shader = generate_hlsl(build.material, SOURCE, "", HlslOptions(scene=plan))
        report = report_error(draw_hlsl(shader), _reference(build, SCENES[scene]))
        assert report["max_all"] <= TOLERANCE, (label, report)


# A normal map without a texture (the modules are drawn without any), so that
# a scene of directional lights on mesh tangents is lit in tangent space here.
BUMPED = Source(
    "bumped.mat",
    """
material Bumped {
    output {
        color = vec3(0.6, 0.5, 0.4)
        specular = vec3(0.5)
        shininess = 24
        normal = vec3(0.5 + 0.3 * sin(texcoord().x * 9), 0.5 + 0.25 * cos(texcoord().y * 7), 0.9)
    }
}
""",
)


@pytest.mark.parametrize("scene", ["OneSun", "SunAmbient", "Ortho", "TwoSuns", "TwoLampsSpot"])
def test_a_normal_map_in_tangent_space_matches_the_reference(scene: str) -> None:
    """WGSL and HLSL light a normal map in tangent space where the scene's
    lights are all directional (eye space beside point and spot lights), and
    both match the reference."""
    (build,) = build_source(BUMPED, SCENES[scene])
    plan = build.shaders.interface.scene
    module = _wgsl(build)
    shader = generate_hlsl(build.material, SOURCE, "", HlslOptions(scene=plan))
    tangent = scene != "TwoLampsSpot"
    assert module.interface.tangent_space == tangent == shader.interface.tangent_space
    assert ("varyings.ViewDirTan = " in module.text) == tangent
    assert validate_wgsl(module.text) == [] and validate_hlsl(shader.text) == []
    reference = _reference(build, SCENES[scene])
    assert reference[:, :3].max() > 0.05  # lit: the comparison sees something
    for label, image in (("wgsl", draw_wgsl(module)), ("hlsl", draw_hlsl(shader))):
        report = report_error(image, reference)
        assert report["max_all"] <= TOLERANCE, (label, report)


def test_manifest_names_the_modules_uniforms() -> None:
    build = build_file(EXAMPLES / "pbr.mat", SCENES["Dynamic"])[0]
    files = material_files(build.material, build.manifest, SOURCE, ".", "")
    module = files["./PbrGold.wgsl"]
    for light in ("Light_lamp_position", "Light_spot_cone", "SceneAmbient"):
        assert f"{light}: " in module
        assert f"uniforms.{light}" in module
    manifest = json.loads(files["./PbrGold.json"])  # build's _stemmed names it PbrGold.Dynamic
    assert manifest["scene"]["name"] == "Dynamic"
    assert manifest["shaders"]["module"] == "PbrGold.Dynamic.wgsl"
