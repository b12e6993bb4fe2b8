"""A scene's image-based light and output stage in the shaders (issues #14, #15;
matc.backends.scene_environment): every example material in scenes with an
environment, an exposure and an output stage validates on the GLSL targets
(glslang; SPIR-V through spirv-val), the image-based term is written only
where it is read (pbr, a nonzero intensity), its constants are folded where
the scene's values are constant and uniforms where dynamic, and the manifest
says what the host binds and must not redo. The draws are
tests/test_ibl_shaders_gl.py's and tests/test_ibl_shaders_wgpu.py's."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest
from conftest import EXAMPLES, example_files
from shader_tools import glslang_errors
from test_scene_shaders import _spirv_errors

from matc import driver
from matc.backends.glsl.spirv import compile_spirv
from matc.driver import CompileOptions, MaterialBuild, load
from matc.ir.scene import Environment, Scene, SceneValue
from matc.ir.shading import OutputStage
from matc.passes import optimise
from matc.specialise import specialise
from matc.syntax.source import Source

ACES_SRGB = OutputStage("aces", "srgb")


def ibl_scene(
    intensity: float = 1.0,
    dynamic: bool = False,
    exposure: float = 0.0,
    exposure_dynamic: bool = False,
    stage: OutputStage = ACES_SRGB,
    rotation: float = 0.0,
) -> Scene:
    """std's Studio, with its values as given: the studio environment, no lights."""
    values = (
        ("intensity", SceneValue((intensity,), dynamic)),
        ("rotation", SceneValue((rotation,), dynamic)),
    )
    scene = Scene(
        "Studio",
        environment=Environment("studio", values),
        exposure=SceneValue((exposure,), exposure_dynamic),
    )
    return replace(scene, output=replace(scene.output, stage=stage))


def builds(source: Source, scene: Scene, target: str = "glsl400") -> list[MaterialBuild]:
    """Each material of `source` built in `scene` for `target`."""
    analysis = driver.analyse(source, CompileOptions(target=target))
    assert not analysis.has_errors, analysis.diagnostics
    out = []
    for typed in analysis.typed:
        assert typed is not None
        specialised = specialise(typed, scene)
        assert specialised.ok, specialised.diagnostics
        plan = specialised.plan
        lean = optimise(specialised.material)
        out.append(driver._build(lean, analysis.sources, target, plan=plan))
    return out


def file_builds(name: str, scene: Scene, target: str = "glsl400") -> list[MaterialBuild]:
    source, problem = load(str(EXAMPLES / name))
    assert problem is None
    return builds(source, scene, target)


SCENES = {
    "constant": ibl_scene(),
    "dynamic": ibl_scene(dynamic=True, exposure_dynamic=True),
    "dark": ibl_scene(intensity=0.0, exposure=2.0, stage=OutputStage("neutral", None)),
    "huge": ibl_scene(intensity=1e30, exposure=-3.0, stage=OutputStage(None, "srgb")),
}


@pytest.mark.parametrize("target", ["glsl400", "glsl300es", "vulkan"])
@pytest.mark.parametrize("scene", list(SCENES))
def test_every_example_validates(scene: str, target: str, glslang: str) -> None:
    for path in example_files():
        for build in file_builds(path.name, SCENES[scene], target):
            shaders, label = build.shaders, f"{path.name}:{build.material.ir.name}"
            if target == "vulkan":
                for stage in ("fragment", "vertex"):
                    spirv = compile_spirv(getattr(shaders, stage), stage)
                    assert _spirv_errors(spirv) == "", f"{label} {stage}"
            else:
                assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == "", label


PBR = """
material Gold {
    shading pbr
    output {
        base_color = vec3(1.0, 0.77, 0.34)
        metallic = 1
        roughness = 0.3
    }
}
material Chalk {
    shading blinn_phong
    output {
        color = vec3(0.9)
        specular = vec3(0.1)
        shininess = 8
    }
}
material Glow {
    shading unlit
    output {
        color = vec3(2, 1, 0.5)
    }
}
"""


def _fragments(scene: Scene, target: str = "glsl400") -> dict[str, str]:
    found = builds(Source("ibl.mat", PBR), scene, target)
    return {b.material.ir.name: b.shaders.fragment for b in found}


def test_only_pbr_reads_the_environment() -> None:
    text = _fragments(SCENES["constant"])
    assert "textureLod(EnvironmentSpecular" in text["Gold"]
    assert "uniform mat3 EnvironmentMatrix;" in text["Gold"]
    assert "uniform samplerCube EnvironmentSpecular;" in text["Gold"]
    for name in ("Chalk", "Glow"):  # blinn_phong and unlit ignore it
        assert "Environment" not in text[name], name
    # the uniform ambient term is replaced, and the scene is lit in eye space
    assert "ambient" not in text["Gold"].split("vec3 matc_pbr(")[1]
    assert "Lighting: pbr in scene Studio (0 lights), eye space" in text["Gold"]


def test_constant_intensity_is_folded_and_dynamic_is_a_uniform() -> None:
    constant = _fragments(ibl_scene(intensity=2.0))["Gold"]
    assert "EnvironmentIntensity" not in constant
    assert ".rgb * 2.0;" in constant  # the specular lobe; the SH's constants carry it
    dynamic = _fragments(ibl_scene(intensity=2.0, dynamic=True))["Gold"]
    assert "uniform float EnvironmentIntensity = 2.0;" in dynamic
    assert "* occlusion * EnvironmentIntensity;" in dynamic


def test_intensity_zero_writes_no_environment() -> None:
    text = _fragments(ibl_scene(intensity=0.0))["Gold"]
    assert "Environment" not in text
    assert "image-based" not in text


def test_exposure_is_folded_a_uniform_or_absent() -> None:
    assert "exp2" not in _fragments(ibl_scene(exposure=0.0))["Gold"]
    folded = _fragments(ibl_scene(exposure=1.0))
    for name in ("Gold", "Chalk", "Glow"):  # every shading model
        assert "matc_output_stage(" in folded[name], name
        assert " * 2.0)" in folded[name].split("void main()")[1], name
    dynamic = _fragments(ibl_scene(exposure=-1.0, exposure_dynamic=True))
    for name in ("Gold", "Chalk", "Glow"):
        assert "uniform float SceneExposure = -1.0;" in dynamic[name], name
        assert "* exp2(SceneExposure))" in dynamic[name], name


def test_huge_values_fold_to_finite_literals() -> None:
    text = _fragments(ibl_scene(intensity=1e30, exposure=1e30))["Gold"]
    assert not re.search(r"\b(inf|nan)\b", text)
    assert "3.4028235e+38" in text  # 2^exposure at float32's largest


def test_the_scenes_stage_is_written_for_every_model() -> None:
    text = _fragments(ibl_scene(stage=OutputStage("neutral", "srgb")))
    for name in ("Gold", "Chalk", "Glow"):
        assert "Output stage: neutral tone map, srgb output" in text[name], name
    none = _fragments(ibl_scene(stage=OutputStage()))
    for name in ("Chalk", "Glow"):
        assert "matc_output_stage" not in none[name], name


def test_vulkan_binds_the_cube_after_the_textures() -> None:
    text = _fragments(SCENES["constant"], "vulkan")["Gold"]
    assert "layout(set = 0, binding = 2) uniform textureCube EnvironmentSpecular;" in text
    assert "samplerCube(EnvironmentSpecular, matc_sampler0)" in text
    source, _ = load(str(EXAMPLES / "pbr_textured.mat"))
    textured = builds(source, SCENES["constant"], "vulkan")[0]
    bindings = textured.manifest.data(".")["bindings"]
    cube = next(t for t in bindings["textures"] if t["type"] == "textureCube")
    units = len(textured.shaders.interface.samplers)
    assert cube["binding"] == 2 + 2 * units
    assert f"matc_sampler{units})" in textured.shaders.fragment


def test_manifest_says_what_to_bind_and_what_not_to_redo() -> None:
    gold = builds(Source("ibl.mat", PBR), SCENES["dynamic"])[0]
    scene = gold.manifest.data(".")["scene"]
    environment = scene["environment"]
    assert environment["source"] == "studio"
    assert environment["intensity"] == {"uniform": "EnvironmentIntensity", "default": [1.0]}
    assert environment["matrix"]["uniform"] == "EnvironmentMatrix"
    assert environment["specular"]["name"] == "EnvironmentSpecular"
    data = environment["data"]
    assert data["file"] == "Studio.environment.bin"
    assert len(data["mips"]) == data["mip_levels"]
    assert len(data["sh"]["coefficients"]) == 9
    stage = scene["output_stage"]
    assert stage["exposure"] == {"uniform": "SceneExposure", "default": [0.0]}
    assert (stage["tonemap"], stage["encoding"]) == ("aces", "srgb")
    assert "must not" in stage["host"]
    engine = {u["name"]: u for u in gold.manifest.data(".")["engine_uniforms"]}
    assert engine["EnvironmentMatrix"]["type"] == "mat3"
    assert "default" not in engine["EnvironmentMatrix"]  # the host sets it each frame


def test_a_scene_without_environment_has_no_new_manifest_fields() -> None:
    plain = Scene("Plain", ambient=SceneValue((0.1, 0.1, 0.1)))
    for build in builds(Source("ibl.mat", PBR), plain):
        scene = build.manifest.data(".")["scene"]
        assert "environment" not in scene and "output_stage" not in scene


OWN_STAGE = """
material Toned {
    shading pbr(neutral)
    output {
        base_color = vec3(0.8)
        roughness = 0.5
    }
}
"""


def test_the_scenes_stage_wins_over_the_materials_own() -> None:
    (own,) = builds(Source("own.mat", OWN_STAGE), ibl_scene(stage=OutputStage()))
    assert "Output stage: neutral tone map, linear output" in own.shaders.fragment
    assert own.manifest.data(".")["pbr"]["tonemap"] == "neutral"
    (scene,) = builds(Source("own.mat", OWN_STAGE), ibl_scene(stage=ACES_SRGB))
    assert "Output stage: aces tone map, srgb output" in scene.shaders.fragment
    assert "neutral" not in scene.shaders.fragment.split("Output stage")[1]
    pbr_entry = scene.manifest.data(".")["pbr"]
    assert (pbr_entry["tonemap"], pbr_entry["encoding"]) == ("aces", "srgb")  # what was written
