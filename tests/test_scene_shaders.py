"""Shaders specialised to a written scene (`matc build --scene`, issue #15), GLSL
dialects: every example material in every test scene validates (glslangValidator
for glsl400 and glsl300es, SPIR-V through spirv-val for vulkan); drawn by Mesa
(moderngl) on a quad they match the float64 reference (matc.reference.lights);
the derivatives frame (a mesh without tangents) agrees with the mesh's tangent
frame where the tangents follow the uv; what a scene does not need is not in
the text (the leanness facts); the manifest lists the scene; golden files of a
few variants (tests/golden/scenes/, regenerated with --update-golden). The
WGSL and HLSL modules: tests/test_scene_shaders_wgpu.py.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES
from fragment_harness import load_images, report_error
from gpu import draw_quad
from scene_cases import SCENES, build_file, build_source, example_builds, light
from shader_tools import glslang_errors
from texture_harness import gl_texture

import matc
from matc.backends.glsl.spirv import compile_spirv
from matc.backends.hlsl.writer import HlslOptions
from matc.backends.hlsl.writer import generate as generate_hlsl
from matc.backends.wgsl import WgslOptions
from matc.backends.wgsl import generate as generate_wgsl
from matc.driver import MaterialBuild
from matc.ir.scene import Mesh, Scene, SceneValue
from matc.reference import Fragments, shade
from matc.reference import Scene as Host
from matc.syntax.source import Source

GOLDEN = Path(__file__).parent / "golden" / "scenes"
SIZE = 32  # the quad's pixels a side
EYE_DISTANCE = 2.0  # the quad lies at z = -2 in eye space (ModelViewMatrix)
TOLERANCE = 2e-3  # as tests/test_reference.py's: float32 against float64
GLSL_TARGETS = ("glsl400", "glsl300es", "vulkan")
CASES = [(scene, target) for scene in SCENES for target in GLSL_TARGETS]


# ---- every shader validates with its reference tool ----


def _spirv_errors(spirv: bytes) -> str:
    tool = shutil.which("spirv-val")
    assert tool, "spirv-val is missing: run scripts/setup.sh (Debian package spirv-tools)"
    with tempfile.NamedTemporaryFile(suffix=".spv") as file:
        file.write(spirv)
        file.flush()
        done = subprocess.run([tool, file.name], capture_output=True, text=True)
    return "" if done.returncode == 0 else done.stdout + done.stderr


@pytest.mark.parametrize(("scene", "target"), CASES, ids=[f"{s}-{t}" for s, t in CASES])
def test_every_example_validates(scene: str, target: str, glslang: str) -> None:
    builds = example_builds(scene, target)
    assert builds
    for label, build in builds:
        shaders = build.shaders
        if target == "vulkan":
            for stage in ("fragment", "vertex"):
                spirv = compile_spirv(getattr(shaders, stage), stage)
                assert _spirv_errors(spirv) == "", f"{label} {stage}"
        else:
            assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == "", label


# ---- GL draws against the float64 reference ----


def _matrices() -> dict[str, np.ndarray]:
    model_view = np.eye(4)
    model_view[2, 3] = -EYE_DISTANCE
    return {"MVP": np.eye(4), "ModelViewMatrix": model_view, "NormalMatrix": np.eye(3)}


def draw(ctx: Any, build: MaterialBuild, uniforms: dict[str, Any] | None = None) -> np.ndarray:
    """The build on the quad, (SIZE * SIZE, 4) rows bottom first."""
    shaders = build.shaders
    program = ctx.program(vertex_shader=shaders.vertex, fragment_shader=shaders.fragment)
    values = {**_matrices(), **(uniforms or {})}
    for name in program:
        if name in values:
            value = np.asarray(values[name], dtype="f4")
            program[name].write(value.T.tobytes() if value.ndim == 2 else value.tobytes())
    textures = []
    images = _images(build)
    for sampler in shaders.interface.samplers:
        texture = gl_texture(ctx, images[sampler.path], sampler, level_zero=True)  # (T's options)
        texture.use(location=sampler.unit)
        textures.append(texture)
        if sampler.name in program:
            program[sampler.name].value = sampler.unit
    try:
        # an attribute nothing reads (a lit model in a scene that lights nothing) is
        # not active in GL's program
        attributes = {name: name for name, _ in shaders.interface.attributes if name in program}
        pixels = draw_quad(ctx, program, attributes, (SIZE, SIZE))
    finally:
        for texture in textures:
            texture.release()
    return pixels.reshape(-1, 4)


def _images(build: MaterialBuild) -> dict[str, np.ndarray]:
    paths = {
        s.path: Path(disk)
        for s, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return load_images(paths)


def quad_fragments() -> Fragments:
    """What each pixel centre of the quad sees: the uv, the eye-space point
    (z = -2), the quad's normal and tangent, and the screen-space derivatives."""
    centres = (np.arange(SIZE) + 0.5) / SIZE
    u, v = np.meshgrid(centres, centres)  # rows bottom first, as GL reads them
    uv = np.stack([u.ravel(), v.ravel()], axis=-1)
    position = np.concatenate([uv * 2.0 - 1.0, np.full((SIZE * SIZE, 1), -EYE_DISTANCE)], axis=-1)
    step = 2.0 / SIZE  # dFdx(p).x, dFdy(p).y; the uv moves 1 / SIZE a pixel
    derivatives = (step, 0, 0, 0, step, 0, 1 / SIZE, 0, 0, 1 / SIZE)
    return Fragments.make(
        SIZE * SIZE,
        texcoord=uv,
        position=position,
        tangent=(1.0, 0.0, 0.0, 1.0),
        derivatives=derivatives,
    )


def _reference(build: MaterialBuild, scene: Scene) -> np.ndarray:
    host = Host(textures=_images(build), scene=scene)
    colour, _ = shade(build.material, quad_fragments(), host)
    return colour


def _compare(gpu: np.ndarray, ref: np.ndarray, label: str, tolerance: float = TOLERANCE) -> None:
    assert np.isfinite(gpu).all(), label
    report = report_error(gpu, ref)
    worst = report["worst_fragment"]
    assert report["max_all"] <= tolerance, (
        f"{label}: max error {report['max_all']:.3g} at fragment {worst}: "
        f"gpu {gpu[worst]}, reference {ref[worst]}"
    )


DRAWN = [scene for scene in SCENES]


@pytest.mark.parametrize("scene", DRAWN)
def test_examples_match_the_reference(scene: str, gl: Any) -> None:
    for label, build in example_builds(scene):
        if build.material.ir.blend == "masked" and SCENES[scene].output.alpha:
            continue  # discarded fragments: tests/test_reference.py's masks
        if build.shaders.interface.environment is not None:
            continue  # a cube map to bind: tests/test_ibl_gpu.py, tests/test_ibl_shaders_wgpu.py
        _compare(draw(gl, build), _reference(build, SCENES[scene]), f"{label} in {scene}")


def test_a_dynamic_field_is_a_uniform_the_host_sets(gl: Any) -> None:
    """Drawn at other values of its uniforms, the shader matches the reference
    shading the scene written with those values."""
    scene = SCENES["Dynamic"]
    build = build_file(EXAMPLES / "pbr.mat", scene)[0]
    moved = (-0.5, 0.2, -1.0)
    uniforms = {"Light_lamp_position": moved, "SceneAmbient": (0.2, 0.1, 0.0)}
    lamp = replace(
        scene.lights[0],
        values=tuple(
            (f, SceneValue(moved, True) if f == "position" else v)
            for f, v in scene.lights[0].values
        ),
    )
    written = replace(scene, lights=(lamp, *scene.lights[1:]), ambient=SceneValue((0.2, 0.1, 0.0)))
    _compare(draw(gl, build, uniforms), _reference(build, written), "moved lamp")
    assert not np.allclose(draw(gl, build), draw(gl, build, uniforms), atol=1e-2)


def _turned(yaw: float, tilt: float) -> dict[str, np.ndarray]:
    """The quad turned about z by `yaw` and about x by `tilt` (degrees), 2 units
    away: the eye-space point, normal and tangent all turn with it."""
    a, b = np.radians(yaw), np.radians(tilt)
    about_z = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    about_x = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    turn = about_x @ about_z
    model_view = np.eye(4)
    model_view[:3, :3] = turn
    model_view[2, 3] = -EYE_DISTANCE
    return {"ModelViewMatrix": model_view, "NormalMatrix": turn}


TURNS = [(0.0, 0.0), (30.0, 0.0), (-50.0, 35.0), (120.0, -60.0)]
# The largest difference measured between the two frames' images on the quad,
# over TURNS (docs/language.md, "Normal maps without mesh tangents").
DERIVATIVES_BOUND = 1e-5  # measured: 4.4e-6 at most (float32 rounding)


@pytest.mark.parametrize(("yaw", "tilt"), TURNS)
def test_derivatives_frame_agrees_with_the_tangent_frame(yaw: float, tilt: float, gl: Any) -> None:
    """A normal-mapped material on the quad (its tangents follow the uv), lit
    once through the mesh's tangents and once through the derivatives' frame."""
    with_tangents = SCENES["TwoLampsSpot"]
    without = replace(with_tangents, mesh=Mesh(frozenset({"texcoord", "normal"})))
    path = EXAMPLES / "basic.mat"
    (mesh,) = build_file(path, with_tangents)
    (derivatives,) = build_file(path, without)
    assert "VertexTangent" in mesh.shaders.vertex
    assert "VertexTangent" not in derivatives.shaders.vertex
    turned = _turned(yaw, tilt)
    report = report_error(draw(gl, mesh, turned), draw(gl, derivatives, turned))
    assert report["max_all"] <= DERIVATIVES_BOUND, report
    assert draw(gl, mesh, turned)[:, :3].max() > 0.05  # lit: the comparison sees something


def test_hdr_output_is_not_clamped_to_one(gl: Any) -> None:
    build = build_file(EXAMPLES / "pbr.mat", SCENES["HdrOpaque"])[0]
    gpu = draw(gl, build)
    assert gpu[:, :3].max() > 1.0
    _compare(gpu, _reference(build, SCENES["HdrOpaque"]), "hdr", tolerance=TOLERANCE * 8)


# ---- leanness: what the scene does not need is not in the shaders ----


def _text(build: MaterialBuild) -> str:
    return build.shaders.vertex + build.shaders.fragment


def _lit(scene: str) -> list[tuple[str, MaterialBuild]]:
    return [(label, b) for label, b in example_builds(scene) if b.material.ir.shading != "unlit"]


def test_no_view_vector_where_none_is_read() -> None:
    """Blinn-Phong without a specular field reads no view vector."""
    for label, build in _lit("OneSun"):
        plan = build.shaders.interface.scene
        assert plan is not None
        if plan.view == "none":
            assert not re.search(r"ViewDir|view_dir", _text(build)), label
    lambert = Source("lambert.mat", "material L { output { color = vec3(0.5) } }")
    (build,) = build_source(lambert, SCENES["OneSun"])
    assert not re.search(r"ViewDir|view_dir|ModelView|EyePosition", _text(build))
    assert "blinn_phong(vec3 diffuse, vec3 n) {" in build.shaders.fragment


def test_orthographic_camera_has_one_view_direction() -> None:
    """No view vector from the eye position: (0, 0, 1) as it is in eye space,
    or, lit in tangent space, turned into the frame per vertex."""
    for label, build in _lit("Ortho"):
        text = _text(build)
        assert "ModelViewMatrix" not in text and "to_eye" not in text, label
        assert "EyePosition" not in text, label  # only directional lights: no point needed
        if not build.shaders.interface.view:
            assert "ViewDir" not in text, label
        elif build.shaders.interface.tangent_space:
            assert "ViewDirTan = to_tangent * vec3(0.0, 0.0, 1.0);" in build.shaders.vertex, label
        else:
            assert "ViewDir" not in text, label
            assert "view_dir = vec3(0.0, 0.0, 1.0);" in build.shaders.fragment, label


def _normal_mapped(scene: str) -> list[tuple[str, MaterialBuild]]:
    return [(label, b) for label, b in _lit(scene) if "normal" in dict(b.material.ir.outputs)]


DIRECTIONAL = ("OneSun", "SunAmbient", "Ortho", "TwoSuns")


@pytest.mark.parametrize("scene", DIRECTIONAL)
def test_directional_lights_on_mesh_tangents_light_in_tangent_space(scene: str) -> None:
    """As the seed does: each light's direction (and the view vector) turned
    into the tangent frame per vertex, no frame built per fragment, no point."""
    builds = _normal_mapped(scene)
    assert builds
    for label, build in builds:
        interface, text = build.shaders.interface, _text(build)
        assert interface.tangent_space, label
        assert "EyePosition" not in text and "matc_tangent_to_eye" not in text, label
        assert "Tangent" not in dict(interface.varyings), label
        lights = SCENES[scene].lights
        assert len(interface.light_varyings) == len(lights), label
        for varying in interface.light_varyings:
            assert f"    {varying} = to_tangent * " in build.shaders.vertex, label
        # the seed's varyings, with one more per light beyond its one
        (seed,) = [
            b
            for b in build_file(EXAMPLES / label.split(":")[0], None)
            if b.material.ir.name == build.material.ir.name
        ]
        extra = len(lights) - 1
        assert len(interface.varyings) <= len(seed.shaders.interface.varyings) + extra, label
        data = json.loads(build.manifest.text("."))
        assert data["lighting_space"] == "tangent", label


@pytest.mark.parametrize("scene", ["TwoLampsSpot", "ThreeSuns"])
def test_a_point_light_or_many_suns_keep_eye_space(scene: str) -> None:
    """A point or spot light needs the shaded point; three suns would need a
    varying each in tangent space, more than eye space's Normal, Tangent and
    EyePosition."""
    for label, build in _normal_mapped(scene):
        interface = build.shaders.interface
        assert not interface.tangent_space and not interface.light_varyings, label
        assert "matc_tangent_to_eye" in build.shaders.fragment, label
        assert "EyePosition" in build.shaders.fragment, label
        assert len(interface.varyings) == 4, label  # TexCoord, Normal, Tangent, EyePosition


def test_a_dynamic_direction_is_read_by_the_vertex_stage(gl: Any) -> None:
    """Lit in tangent space, a dynamic direction is a vertex-stage uniform (the
    manifest says so, with its default); drawn at another value it matches
    the reference shading the scene written with that value."""
    scene = SCENES["TwoSuns"]
    build = build_file(EXAMPLES / "basic.mat", scene)[0]
    interface = build.shaders.interface
    assert ("Light_sun_direction", "vec3") in interface.vertex_uniforms
    assert all(n != "Light_sun_direction" for n, *_ in interface.fragment_light)
    assert "uniform vec3 Light_sun_direction = vec3(0.5, 0.7, 1.0);" in build.shaders.vertex
    engine = json.loads(build.manifest.text("."))["engine_uniforms"]
    (entry,) = [u for u in engine if u["name"] == "Light_sun_direction"]
    assert entry["stage"] == "vertex" and entry["default"] == "vec3(0.5, 0.7, 1.0)"
    vulkan = build_file(EXAMPLES / "basic.mat", scene, "vulkan")[0]
    assert "Light_sun_direction;" in vulkan.shaders.vertex
    assert "Light_sun_direction" not in vulkan.shaders.fragment
    moved = (-0.6, 0.3, 0.8)
    sun = replace(
        scene.lights[0],
        values=tuple(
            (f, SceneValue(moved, True) if f == "direction" else v)
            for f, v in scene.lights[0].values
        ),
    )
    written = replace(scene, lights=(sun, *scene.lights[1:]))
    uniforms = {"Light_sun_direction": moved}
    _compare(draw(gl, build, uniforms), _reference(build, written), "moved sun")
    assert not np.allclose(draw(gl, build), draw(gl, build, uniforms), atol=1e-2)


def _flat_and_unmapped(normal: str) -> tuple[Source, Source]:
    body = "color = vec3(0.6, 0.5, 0.4)\n specular = vec3(0.5)\n shininess = 24"
    # a param, so that nothing folds the texel (and the tangent) away
    param = f"param texel: vec3 = {normal}"
    mapped = Source("m.mat", f"material M {{ {param}\n output {{ {body}\n normal = texel }} }}")
    return mapped, Source("u.mat", f"material U {{ output {{ {body} }} }}")


@pytest.mark.parametrize("scene", ["TwoLampsSpot", "NoTangents"])
@pytest.mark.parametrize(
    "normal", ["vec3(0.5, 0.5, 0.5)", "vec3(0.5, 0.5, 0.503)", "vec3(0.5, 0.5, 1.0)"]
)
def test_an_eye_space_frame_unpacks_the_texel_itself(scene: str, normal: str, gl: Any) -> None:
    """The frame functions take the texel (no matc_unpack_normal), scaled by its
    largest component, not normalised: a texel within 2^-7 of 0.5 is +z and an
    unpacked +z, scaled or not, is the mesh normal, so each draws as the
    material without a normal map."""
    mapped, unmapped = _flat_and_unmapped(normal)
    (build,) = build_source(mapped, SCENES[scene])
    (plain,) = build_source(unmapped, SCENES[scene])
    assert "matc_unpack_normal" not in build.shaders.fragment
    assert "to_eye(texel, " in build.shaders.fragment  # the texel, as it is
    image = draw(gl, build)
    assert image[:, :3].max() > 0.05
    _compare(image, draw(gl, plain), f"{normal} in {scene}", 1e-5)
    _compare(image, _reference(build, SCENES[scene]), f"{normal} in {scene}")


def test_derivatives_path_reads_no_tangent() -> None:
    builds = [b for _, b in _lit("NoTangents") if "normal" in dict(b.material.ir.outputs)]
    assert builds
    for build in builds:
        assert "Tangent" not in build.shaders.vertex
        assert "dFdx" in build.shaders.fragment
        assert all(n != "VertexTangent" for n, _ in build.shaders.interface.attributes)


def test_constant_lights_have_no_uniforms() -> None:
    for label, build in example_builds("TwoLampsSpot"):
        text = _text(build)
        assert "Light_" not in text and "LightColor" not in text, label
        assert "LightDirStatic" not in text and "SceneAmbient" not in text, label


def test_nothing_is_written_for_an_absent_kind_or_ambient() -> None:
    for label, build in _lit("OneSun"):
        fragment = build.shaders.fragment
        assert "dist2" not in fragment and "attenuation" not in fragment, label  # no point light
        assert "total += " in fragment, label
        assert re.search(r"vec3 total = (vec3\(0\.0\)|emissive);", fragment), label  # no ambient
    for label, build in _lit("TwoLampsSpot"):
        fragment = build.shaders.fragment
        assert fragment.count("// light ") == 3, label
        assert fragment.count("float s = clamp((dot(-l, ") == 1, label  # one spot: one cone


def test_dynamic_fields_are_uniforms_with_their_defaults() -> None:
    build = build_file(EXAMPLES / "pbr.mat", SCENES["Dynamic"])[0]
    names = [n for n, *_ in build.shaders.interface.fragment_light]
    assert names == [
        "Light_lamp_position",
        "Light_lamp_color",
        "Light_lamp_range",
        "Light_spot_direction",
        "Light_spot_intensity",
        "Light_spot_cone",
        "Light_spot_inner",
        "Light_sun_direction",
        "SceneAmbient",
    ]
    assert "uniform vec3 Light_lamp_position = vec3(0.5, 1.0, -1.0);" in build.shaders.fragment


def test_a_light_named_like_a_reserved_word_is_safe(glslang: str) -> None:
    scene = Scene("Odd", (light("texture", "point", frozenset({"position"}), position=(0, 1, 0)),))
    for target in GLSL_TARGETS:
        build = build_file(EXAMPLES / "pbr.mat", scene, target)[0]
        if target != "vulkan":
            assert glslang_errors(glslang, build.shaders.fragment, build.shaders.vertex) == ""


def test_no_alpha_output_writes_no_cutoff_and_alpha_one() -> None:
    for label, build in example_builds("HdrOpaque"):
        fragment = build.shaders.fragment
        assert "discard" not in fragment, label
        assert re.search(r"FragColor = matc_hdr\(vec4\(\w+(\.rgb)?, 1\.0\)\);", fragment) or (
            "FragColor = matc_hdr(vec4(" in fragment and ", 1.0));" in fragment
        ), label
        assert "matc_saturate" not in fragment, label


# ---- the manifest ----


def test_manifest_lists_the_scene_its_lights_and_uniforms() -> None:
    build = build_file(EXAMPLES / "pbr.mat", SCENES["Dynamic"])[0]
    data = json.loads(build.manifest.text("."))
    scene = data["scene"]
    assert scene["name"] == "Dynamic" and data["lighting_space"] == "eye"
    # the variant's files, NAME.SCENE.* as matc build --scene writes them
    assert data["shaders"]["vertex"] == "PbrGold.Dynamic.vert"
    assert data["shaders"]["fragment"] == "PbrGold.Dynamic.frag"
    lamp = scene["lights"][0]
    assert lamp["name"] == "lamp" and lamp["kind"] == "point"
    assert lamp["fields"]["position"] == {"uniform": "Light_lamp_position", "default": [0.5, 1, -1]}
    assert lamp["fields"]["intensity"] == {"value": [3.0]}
    assert scene["ambient"] == {"uniform": "SceneAmbient", "default": [0.05, 0.05, 0.05]}
    engine = {u["name"] for u in data["engine_uniforms"]}
    assert "Light_lamp_position" in engine and "LightColor" not in engine
    assert [a["name"] for a in data["attributes"]] == ["VertexPosition", "VertexNormal"]
    constant = json.loads(build_file(EXAMPLES / "pbr.mat", SCENES["OneSun"])[0].manifest.text("."))
    assert constant["scene"]["ambient"] is None
    assert constant["scene"]["lights"][0]["fields"]["direction"] == {"value": [0.5, 0.7, 1.0]}


def test_no_scene_is_the_seed_build() -> None:
    """plan None: the manifest has no scene, the shaders the seed's uniforms."""
    build = build_file(EXAMPLES / "basic.mat", None)[0]
    assert "scene" not in json.loads(build.manifest.text("."))
    assert "LightDirStaticTan" in build.shaders.vertex


# ---- golden files of a few variants ----

GOLDEN_CASES = [
    ("basic.mat", "TwoLampsSpot", "glsl400"),
    ("basic.mat", "NoTangents", "glsl300es"),
    ("pbr.mat", "Dynamic", "vulkan"),
    ("materials.mat", "Ortho", "glsl400"),
    ("basic.mat", "Ortho", "vulkan"),  # tangent space: a constant view turned per vertex
]
# The one-file targets' text (tangent space: a dynamic direction read in vs_main).
ONE_FILE_GOLDEN_CASES = [("basic.mat", "TwoSuns", "wgsl"), ("basic.mat", "TwoSuns", "hlsl")]


@pytest.mark.parametrize(("example", "scene", "target"), GOLDEN_CASES)
def test_golden(example: str, scene: str, target: str, update_golden: bool) -> None:
    build = build_file(EXAMPLES / example, SCENES[scene], target)[0]
    stem = f"{Path(example).stem}.{scene}.{target}"
    files = {
        f"{stem}.frag": build.shaders.fragment,
        f"{stem}.vert": build.shaders.vertex,
        f"{stem}.json": build.manifest.text("."),
    }
    for name, text in files.items():
        path = GOLDEN / name
        if update_golden:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        assert path.read_text() == text, f"{name} differs: run pytest --update-golden"


@pytest.mark.parametrize(("example", "scene", "target"), ONE_FILE_GOLDEN_CASES)
def test_one_file_golden(example: str, scene: str, target: str, update_golden: bool) -> None:
    build = build_file(EXAMPLES / example, SCENES[scene])[0]
    plan = build.shaders.interface.scene
    source = Source(example, (EXAMPLES / example).read_text())
    if target == "wgsl":
        text = generate_wgsl(build.material, source, "", WgslOptions(scene=plan)).text
    else:
        text = generate_hlsl(build.material, source, "", HlslOptions(scene=plan)).text
    path = GOLDEN / f"{Path(example).stem}.{scene}.{target}"
    if update_golden:
        path.write_text(text)
    assert path.read_text() == text, f"{path.name} differs: run pytest --update-golden"


# ---- std's Default scene: what a build without --scene is ----


def _std_default() -> Scene:
    from matc.driver import analyse, load
    from matc.ir.scene import STD_SCENES

    source, problem = load(str(Path(matc.__file__).parent / STD_SCENES))
    assert problem is None
    return next(s for s in analyse(source).scenes if s.name == "Default")


def test_default_scene_draws_as_the_seed_build(gl: Any) -> None:
    """`--scene Default` is written by the generic path (eye space, its own
    uniform names), not as the seed's text: at the uniforms' defaults every
    example draws as the build without --scene does (docs/language.md)."""
    default = _std_default()
    for path in sorted(EXAMPLES.glob("*.mat")):
        for seed, generic in zip(build_file(path, None), build_file(path, default), strict=True):
            label = f"{path.name}:{seed.material.ir.name}"
            assert "LightColor" not in generic.shaders.fragment, label
            for view in ({}, _turned(30.0, 20.0)):
                report = report_error(draw(gl, seed, view), draw(gl, generic, view))
                assert report["max_all"] <= DEFAULT_BOUND, (label, report)


# measured: 4.4e-6 at most (basic.mat's normal map on the turned quad: tangent
# space against eye space), 0 elsewhere: float32 rounding only
DEFAULT_BOUND = 1e-5
