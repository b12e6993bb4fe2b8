"""Written scenes on GL (moderngl, Mesa llvmpipe through EGL in CI) against the
float64 reference (matc.reference.lights): every example material in every
example scene (examples/scenes.mat), fragment by fragment.

Each material is specialised to the scene and built as `matc build --scene`
builds it (specialise, the passes, the backend with the plan); its fragment
shader runs in the fragment harness on random fragments around the preview's
mesh (points within a shell about the centre (0, 0, -3.5), normals of every
direction, mostly facing the eye, tangents of either handedness) and the
reference shades the same float32 inputs. The harness draws points, whose
screen-space derivatives are 0: without mesh tangents (NoTangents) the
derivatives frame is then none and a normal map leaves the mesh normal, on
both sides; test_scene_quad_* draws the whole program (vertex stage included)
on a quad whose derivatives are known, so that frame is compared too.

The bound: half an 8-bit step (2e-3, test_reference.py's TOLERANCE, which
justifies it for float32 against float64 and GPU pow/inversesqrt), plus the
highlight's conditioning for the shininess (highlight_tolerance), times the
largest radiance a light brings to the fragments (a relative error of the
lighting scales with it; the example scenes' lights bring at most ~3).
`pytest -s` prints each scene's max and p99 error in 8-bit steps.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLE_SCENES, example_files
from fragment_harness import f32, load_images, report_error, run_fragments, units
from gpu import draw_quad
from test_reference import FLOAT32_EPSILON, TOLERANCE
from test_scene_reference import STIFF, STIFF_TEXTS, stiff_fragments
from texture_harness import gl_texture

from matc import ir
from matc.driver import CompileOptions, MaterialBuild, _build, analyse, load
from matc.ir.scene import Light, Scene, SceneOutput, SceneValue
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, lights, shade
from matc.reference import Scene as Host
from matc.specialise import specialise
from matc.syntax.source import Source

SCENE_NAMES = ("OneSun", "SunAmbient", "TwoLampsSpot", "Ortho", "NoTangents")
# The example scenes with an environment: tests/test_ibl_gpu.py draws them (it binds the cube map).
ENVIRONMENT_SCENE_NAMES = ("Sky", "StudioOpaque")
CENTRE = np.array([0.0, 0.0, -3.5])  # the preview's mesh centre, eye space
COUNT = 2048


def example_scenes() -> dict[str, Scene]:
    source, problem = load(str(EXAMPLE_SCENES))
    assert problem is None
    analysis = analyse(source)
    assert not analysis.has_errors, analysis.diagnostics
    return {scene.name: scene for scene in analysis.scenes}


SCENES = example_scenes()


def materials() -> list[tuple[str, Any, ir.TypedMaterial]]:
    out = []
    for path in example_files():
        source, problem = load(str(path))
        assert problem is None
        analysis = analyse(source)
        assert not analysis.has_errors, analysis.diagnostics
        out += [(f"{path.name}:{t.ir.name}", analysis, t) for t in analysis.typed if t is not None]
    return out


MATERIALS = materials()


def scene_build(analysis: Any, typed: ir.TypedMaterial, scene: Scene) -> MaterialBuild:
    """The material as `matc build --scene` builds it (GLSL 4.00)."""
    specialised = specialise(typed, scene)
    assert specialised.ok, specialised.diagnostics
    lean = optimise(specialised.material, PassOptions())
    return _build(lean, analysis.sources, "glsl400", plan=specialised.plan)


def host(build: MaterialBuild, scene: Scene) -> Host:
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return Host(textures=load_images(paths), scene=scene)


def scene_fragments(rng: np.random.Generator, count: int) -> Fragments:
    """Points in a shell about the mesh's centre (radius 0.6 to 1.4), normals
    near the outward direction (a third of them anywhere), most facing the eye,
    view -p, unit tangents perpendicular-ish to the normal with w = +-1, uvs
    mostly in [0, 1]."""
    outward = units(rng, count)
    position = CENTRE + outward * rng.uniform(0.6, 1.4, (count, 1))
    normal = outward + 0.3 * units(rng, count)
    anywhere = rng.random(count) < 0.3
    normal[anywhere] = units(rng, int(anywhere.sum()))
    towards_eye = np.sum(normal * -position, axis=1) < 0.0
    flip = towards_eye & (rng.random(count) < 0.7)
    normal[flip] *= -1.0
    normal *= rng.uniform(0.5, 2.0, (count, 1))
    tangent = np.cross(normal, units(rng, count))
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    sign = rng.choice([-1.0, 1.0], size=(count, 1))
    uv = rng.uniform(-0.5, 1.5, (count, 2))
    p = f32(position)
    return Fragments(
        f32(uv),
        f32(normal),
        np.zeros((count, 3)),
        -p,
        p,
        f32(np.concatenate([tangent, sign], axis=1)),
        np.zeros((count, 10)),
    )


def bound(typed: ir.TypedMaterial, scene: Scene, fragments: Fragments) -> float:
    """TOLERANCE plus the highlight's conditioning (shininess x 4 float32
    roundings), scaled by the brightest light's largest radiance (at least 1):
    an absolute error of n.l or of the highlight grows with it. Past 1 /
    TOLERANCE (500) an LDR output saturates to 1 wherever n.l is more than
    ~1 / radiance, on both sides, and the scale is 1 again (the stiff cases'
    1e30 and 1e34)."""
    n = np.array(np.broadcast_to((0.0, 0.0, 1.0), fragments.normal.shape))
    radiances = [
        float(lights.incident(light, fragments.position, n).radiance.max())
        for light in scene.lights
    ]
    brightest = max([1.0, *radiances])
    if brightest > 1.0 / TOLERANCE and not scene.output.hdr:
        brightest = 1.0
    shininess = _constant_shininess(typed)
    return (TOLERANCE + shininess * 4.0 * FLOAT32_EPSILON) * brightest


def _constant_shininess(typed: ir.TypedMaterial) -> float:
    """The shininess where a constant sets it (the examples' do), else 256."""
    node = dict(typed.ir.outputs).get("shininess")
    if node is None:
        return 0.0
    value = typed.ir.nodes[node].value
    return float(value[0]) if value else 256.0


@pytest.fixture(scope="module")
def error_table() -> Iterator[dict[str, list[float]]]:
    errors: dict[str, list[float]] = {}
    yield errors
    print("\n\nScenes on GL against the float64 reference (8-bit steps, all examples)")
    print(f"{'scene':20} {'max':>9} {'p99':>9}")
    for name, values in errors.items():
        worst, p99 = max(values), float(np.percentile(values, 99))
        print(f"{name:20} {worst * 255:9.4f} {p99 * 255:9.4f}")


CASES = [(label, name) for label, _, _ in MATERIALS for name in SCENE_NAMES]


def test_the_example_scenes_are_the_five_and_the_environments() -> None:
    assert tuple(SCENES) == SCENE_NAMES + ENVIRONMENT_SCENE_NAMES


@pytest.mark.parametrize(("label", "scene_name"), CASES)
def test_example_in_scene_matches_reference(
    label: str, scene_name: str, gl: Any, error_table: dict[str, list[float]]
) -> None:
    _, analysis, typed = next(m for m in MATERIALS if m[0] == label)
    scene = SCENES[scene_name]
    build = scene_build(analysis, typed, scene)
    fragments = scene_fragments(np.random.default_rng(sum(label.encode())), COUNT)
    options = host(build, scene)
    gpu, written = run_fragments(gl, build.shaders, fragments, options)
    ref, kept = shade(build.material, fragments, options)
    assert np.isfinite(gpu).all() and np.isfinite(ref).all()
    both = written & kept
    assert (written == kept).sum() >= COUNT - 2  # a cutoff within rounding may go either way
    report = report_error(gpu, ref, both)
    limit = bound(typed, scene, fragments)
    worst = report["worst_fragment"]
    assert report["max_all"] <= limit, (
        f"{label} in {scene_name}: max error {report['max_all']:.3g} > {limit:.3g} at "
        f"fragment {worst}: gpu {gpu[worst]}, reference {ref[worst]}"
    )
    per_fragment = np.abs(gpu[both] - ref[both]).max(axis=1)
    error_table.setdefault(scene_name, []).extend(per_fragment.tolist())


# ---- the whole program on a quad: the vertex stage and the derivatives frame ----

# Pixels across and up. Not square, so no pixel centre lies on a line x = k y
# (mod(uv.x, uv.y)'s edges in math_nodes.mat: 40 (i + 1/2) = 48 k (j + 1/2) has
# no whole solution, one side even, the other odd), nor on x = m / 10.
QUAD_SIZE = (48, 40)
QUAD_DEPTH = 2.5  # the quad's centre's eye-space z: in front of the eye, lit by every light


def _turn() -> np.ndarray:
    """The quad's ModelView rotation (25 degrees about y, then 15 about x), so
    its normal, tangent and derivatives are not the axes."""
    a, b = np.radians(25.0), np.radians(15.0)
    about_y = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    about_x = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    turned: np.ndarray = about_x @ about_y
    return turned


TURN = _turn()


def quad_fragments(size: tuple[int, int]) -> Fragments:
    """What each pixel of gpu.QUAD sees with MVP the identity and ModelView
    TURN then a push to z = -QUAD_DEPTH (NormalMatrix TURN): p = TURN (x, y, 0)
    - (0, 0, 2.5) for the pixel centre (x, y) in clip units, uv = the centre in
    [0, 1]^2, normal TURN z, tangent TURN x; across a pixel p changes by TURN
    (2 / width, 0, 0) (or (0, 2 / height, 0)) and uv by 1 / width (1 / height)."""
    width, height = size
    u, v = np.meshgrid((np.arange(width) + 0.5) / width, (np.arange(height) + 0.5) / height)
    uv = np.stack([u.reshape(-1), v.reshape(-1)], axis=1)  # rows bottom first, as GL reads
    count = width * height
    flat = np.concatenate([uv * 2.0 - 1.0, np.zeros((count, 1))], axis=1)
    position = flat @ TURN.T + np.array([0.0, 0.0, -QUAD_DEPTH])
    dx, dy = 1.0 / width, 1.0 / height
    dp_dx, dp_dy = TURN @ (2 * dx, 0.0, 0.0), TURN @ (0.0, 2 * dy, 0.0)
    derivatives = np.concatenate([dp_dx, dp_dy, (dx, 0.0), (0.0, dy)])
    return Fragments.make(
        count,
        texcoord=f32(uv),
        normal=f32(TURN[:, 2]),
        position=f32(position),
        tangent=f32((*TURN[:, 0], 1.0)),
        derivatives=f32(derivatives),
    )


def draw_program(gl: Any, build: MaterialBuild, options: Host, size: tuple[int, int]) -> np.ndarray:
    """The build's own vertex and fragment shaders on the quad, RGBA (W H, 4),
    its textures at level 0 (LINEAR, REPEAT), as the reference samples."""
    shaders = build.shaders
    program = gl.program(vertex_shader=shaders.vertex, fragment_shader=shaders.fragment)
    model_view = np.eye(4)
    model_view[:3, :3] = TURN
    model_view[2, 3] = -QUAD_DEPTH
    values = {"MVP": np.eye(4), "ModelViewMatrix": model_view, "NormalMatrix": TURN}
    for name, value in values.items():
        if name in program:
            data = np.asarray(value, dtype="f4")
            program[name].write(data.T.tobytes())
    textures = []
    for sampler in shaders.interface.samplers:
        texture = gl_texture(gl, options.textures[sampler.path], sampler, level_zero=True)
        texture.use(location=sampler.unit)
        textures.append(texture)
        if sampler.name in program:
            program[sampler.name].value = sampler.unit
    try:
        attributes = {name: name for name, _ in shaders.interface.attributes}
        pixels = draw_quad(gl, program, attributes, size)
    finally:
        for texture in textures:
            texture.release()
    return np.asarray(pixels, dtype=np.float64).reshape(-1, 4)


NUDGE = 1e-6  # in uv: 16 float32 ulps at 1, more than the interpolator errs


def settled(
    build: MaterialBuild, fragments: Fragments, options: Host, ref: np.ndarray, limit: float
) -> np.ndarray:
    """The pixels whose reference colour holds within `limit` when the uv moves
    by NUDGE: elsewhere a discontinuity (floor, step, a comparison) lies within
    the interpolator's rounding of the uv, and either side of it is right
    (the quad's inputs are interpolated, not given: the harness's are exact)."""
    steady = np.ones(fragments.count, dtype=bool)
    for du in ((NUDGE, 0.0), (-NUDGE, 0.0), (0.0, NUDGE), (0.0, -NUDGE)):
        moved = replace(fragments, texcoord=fragments.texcoord + np.array(du))
        nudged, _ = shade(build.material, moved, options)
        steady &= np.abs(nudged - ref).max(axis=1) <= limit
    return steady


@pytest.mark.parametrize(("label", "scene_name"), CASES)
def test_scene_quad_matches_reference(
    label: str, scene_name: str, gl: Any, error_table: dict[str, list[float]]
) -> None:
    _, analysis, typed = next(m for m in MATERIALS if m[0] == label)
    scene = SCENES[scene_name]
    build = scene_build(analysis, typed, scene)
    options = host(build, scene)
    fragments = quad_fragments(QUAD_SIZE)
    gpu = draw_program(gl, build, options, QUAD_SIZE)
    ref, kept = shade(build.material, fragments, options)
    written = gpu[:, 3] > 0.0  # cleared to 0; every kept fragment of the examples has alpha > 0
    assert (written == kept).mean() >= 0.99  # a cutoff within rounding may go either way
    limit = bound(typed, scene, fragments)
    steady = settled(build, fragments, options, ref, limit)
    assert steady.mean() >= 0.95, f"{(~steady).sum()} pixels sit on an edge"
    both = written & kept & steady
    report = report_error(gpu, ref, both)
    worst = report["worst_fragment"]
    assert report["max_all"] <= limit, (
        f"{label} in {scene_name} (quad): max error {report['max_all']:.3g} > {limit:.3g} at "
        f"pixel {worst}: gpu {gpu[worst]}, reference {ref[worst]}"
    )
    per_pixel = np.abs(gpu[both] - ref[both]).max(axis=1)
    error_table.setdefault(f"{scene_name} (quad)", []).extend(per_pixel.tolist())


def test_the_comparison_has_teeth(gl: Any) -> None:
    """The basic example's normal-mapped stone: a reference missing one light,
    or one whose derivatives frame is turned 90 degrees, is far outside the bound."""
    _, analysis, typed = next(m for m in MATERIALS if m[0] == "basic.mat:Stone")
    scene = SCENES["TwoLampsSpot"]
    build = scene_build(analysis, typed, scene)
    fragments = scene_fragments(np.random.default_rng(2), 512)
    options = host(build, scene)
    gpu, _ = run_fragments(gl, build.shaders, fragments, options)
    right, _ = shade(build.material, fragments, options)
    assert report_error(gpu, right)["max_all"] <= bound(typed, scene, fragments)
    no_spot = replace(options, scene=replace(scene, lights=scene.lights[:2]))
    wrong, _ = shade(build.material, fragments, no_spot)
    assert report_error(gpu, wrong)["max_all"] > 20 * TOLERANCE

    scene = SCENES["NoTangents"]
    build = scene_build(analysis, typed, scene)
    assert "VertexTangent" not in build.shaders.vertex  # the derivatives frame
    options = host(build, scene)
    quad = quad_fragments(QUAD_SIZE)
    gpu = draw_program(gl, build, options, QUAD_SIZE)
    right, _ = shade(build.material, quad, options)
    assert report_error(gpu, right)["max_all"] <= bound(typed, scene, quad)
    assert quad.derivatives is not None
    d = quad.derivatives
    turned = np.concatenate([d[:, 3:6], -d[:, 0:3], d[:, 6:]], axis=1)  # dp/dx -> dp/dy
    wrong, _ = shade(build.material, replace(quad, derivatives=turned), options)
    assert report_error(gpu, wrong)["max_all"] > 20 * TOLERANCE


# ---- the stiff cases, and the outputs the example scenes do not have ----


def text_build(text: str, scene: Scene) -> tuple[ir.TypedMaterial, MaterialBuild]:
    analysis = analyse(Source("stiff.mat", text), CompileOptions(check_files=False))
    typed = analysis.typed[0]
    assert typed is not None, analysis.diagnostics
    return typed, scene_build(analysis, typed, scene)


def check_against_reference(
    gl: Any, typed: ir.TypedMaterial, build: MaterialBuild, fragments: Fragments, scene: Scene
) -> tuple[np.ndarray, np.ndarray]:
    options = Host(scene=scene)
    gpu, written = run_fragments(gl, build.shaders, fragments, options)
    ref, kept = shade(build.material, fragments, options)
    assert np.isfinite(gpu).all() and np.isfinite(ref).all()
    assert (written == kept).all()
    report = report_error(gpu, ref, kept)
    limit = bound(typed, scene, fragments)
    worst = report["worst_fragment"]
    assert report["max_all"] <= limit, (
        f"max error {report['max_all']:.3g} > {limit:.3g} at {worst}: "
        f"gpu {gpu[worst]}, reference {ref[worst]}"
    )
    return gpu, ref


@pytest.mark.parametrize("case", sorted(STIFF))
@pytest.mark.parametrize("name", sorted(STIFF_TEXTS))
def test_stiff_cases_agree_with_the_gpu(case: str, name: str, gl: Any) -> None:
    """A light at the shaded point, intensity 1e30, grazing light, a light
    behind, a spot with cone = inner, shininess 1e6, roughness 0 and zero
    normals: finite on both sides, and the same (test_scene_reference.py)."""
    scene = Scene("Stiff", (STIFF[case],), SceneValue((0.1, 0.1, 0.1)))
    typed, build = text_build(STIFF_TEXTS[name], scene)
    gpu, _ = check_against_reference(gl, typed, build, stiff_fragments(), scene)
    assert (gpu[:, :3] >= 0.0).all() and (gpu[:, :3] <= 1.0).all()


def test_hdr_and_no_alpha_outputs_agree_with_the_gpu(gl: Any) -> None:
    """output = hdr keeps colours above 1 (up to 65504) on both sides;
    output = ldr(no_alpha) discards nothing and writes alpha 1."""
    lamp = Light("a", "point", (("position", SceneValue((0.0, 0.0, 1.0))),) + _intensity(40.0))
    hdr = Scene("Hdr", (lamp,), SceneValue((0.5, 0.5, 0.5)), output=SceneOutput(hdr=True))
    typed, build = text_build(STIFF_TEXTS["glossy"], hdr)
    gpu, _ = check_against_reference(gl, typed, build, stiff_fragments(), hdr)
    assert gpu[:, :3].max() > 4.0 and gpu[:, :3].max() <= lights.HDR_MAX
    clip = "material C { blend masked(0.5)\noutput { color = vec3(1.0)\nalpha = 0.25 } }"
    flat = Scene("Flat", (lamp,), output=SceneOutput(alpha=False))
    typed, build = text_build(clip, flat)
    gpu, _ = check_against_reference(gl, typed, build, stiff_fragments(), flat)
    assert (gpu[:, 3] == 1.0).all()


def _intensity(value: float) -> tuple[tuple[str, SceneValue], ...]:
    return (("intensity", SceneValue((value,))),)
