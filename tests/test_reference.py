"""The float64 reference (matc.reference) against the GPU, fragment by fragment.

Each example material's generated fragment shader runs in the fragment harness
(Mesa llvmpipe in CI) on random fragments; the reference shades the same
fragments; colours and kept masks must agree. Then targeted edge cases on small
materials: zero-length normal texel, grazing light, light and view opposite,
shininess 0, 1 and 10,000, a zero light direction. `pytest -s` prints the
error table.

Inputs are rounded to float32 before either side sees them, so both shade the
very same numbers and only the arithmetic differs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import example_files
from fragment_harness import f32, load_images, report_error, run_fragments, units
from gpu import render

from matc.backends.shader_interface import LIGHT_UNIFORMS
from matc.driver import CompileOptions, MaterialBuild, compile_source, load
from matc.reference import Fragments, Scene, fields, shade
from matc.syntax.source import Source

# Tolerance, linear units. Half an 8-bit step (1/510 = 1.96e-3), rounded up:
# a GPU within it writes the same or the adjacent 8-bit value. What it covers:
# - float32 against float64: inputs are the same (rounded to float32 first), and
#   each float32 operation adds up to 6e-8 relative; a dozen of them in the
#   lighting gives ~1e-6 (measured on llvmpipe: <= 4e-6 without a highlight).
# - GPU pow, inversesqrt and normalize: GLSL allows a few ULP (pow is exp2(y *
#   log2(x)), so its relative error grows with y); the highlight n_dot_h^s
#   turns a relative error e of n_dot_h into s * e, ~1.3e-5 for the Glass
#   example's shininess 200 (measured). `highlight_tolerance` adds that term
#   where the shininess is large (10,000 in the edge cases).
# - bilinear weights: textures are uploaded as float32, and llvmpipe filters
#   them with float weights (~1e-6). Hardware that keeps 8 fractional bits of
#   weight (or llvmpipe on 8-bit textures, measured up to 4 8-bit steps on the
#   normal-mapped example) needs more: that is not what this test measures.
TOLERANCE = 2e-3
FLOAT32_EPSILON = float(np.finfo(np.float32).eps)


def highlight_tolerance(shininess: float) -> float:
    """TOLERANCE plus the highlight's conditioning: x^s amplifies a relative
    error of x by s; n_dot_h carries ~4 float32 roundings (normalize twice, dot,
    pow's log2), and specular and light are at most 1 in these tests."""
    return TOLERANCE + max(shininess, 0.0) * 4.0 * FLOAT32_EPSILON


COUNT = 4096  # fragments per example material
MASK_BAND = 1e-5  # alpha this close to the cutoff may go either way in float32
UP = (0.0, 0.0, 1.0)
SLANT = (0.0, 0.6, 0.8)


def _facing(vectors: np.ndarray, normals: np.ndarray, flip: np.ndarray) -> np.ndarray:
    """Vectors turned into the normal's hemisphere where `flip` is set."""
    behind = np.sum(vectors * normals, axis=1, keepdims=True) < 0.0
    return np.where(behind & flip[:, None], -vectors, vectors)


def random_fragments(rng: np.random.Generator, count: int) -> Fragments:
    """Texture coordinates mostly in [0, 1]^2, some outside (repeat); normals,
    light and view directions in all directions and not unit length (three in
    four lights and views turned to the normal's side, so most fragments are
    lit and many have a highlight); a few grazing lights and views."""
    uv = rng.uniform(0.0, 1.0, (count, 2))
    outside = rng.random(count) < 0.15
    uv[outside] = rng.uniform(-3.0, 4.0, (int(outside.sum()), 2))
    normal = units(rng, count)
    light = _facing(units(rng, count), normal, rng.random(count) < 0.75)
    view = _facing(units(rng, count), normal, rng.random(count) < 0.75)
    # Grazing lights: perpendicular to the normal, tilted 1e-3 to either side so
    # that the sign of n . l (it gates the highlight) survives float32.
    grazing = np.flatnonzero(rng.random(count) < 0.04)
    tangent = np.cross(normal[grazing], units(rng, len(grazing)))
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    tilt = rng.choice([-1e-3, 1e-3], size=(len(grazing), 1))
    light[grazing] = tangent + tilt * normal[grazing]
    # Exactly grazing where float32 keeps it exact: n = z, l in the xy plane.
    exact = grazing[: len(grazing) // 4]
    normal[exact] = (0.0, 0.0, 1.0)
    light[exact, 2] = 0.0
    # Grazing views, perpendicular to the normal.
    sideways = np.flatnonzero(rng.random(count) < 0.03)
    side = np.cross(normal[sideways], units(rng, len(sideways)))
    view[sideways] = side / np.linalg.norm(side, axis=1, keepdims=True)
    # Not unit: interpolated normals shrink, light and view vectors are whatever
    # length the vertex stage gives (the view is the vector to the eye).
    normal *= rng.uniform(0.25, 4.0, (count, 1))
    light *= rng.uniform(0.5, 2.0, (count, 1))
    view *= rng.uniform(0.1, 20.0, (count, 1))
    return Fragments(f32(uv), f32(normal), f32(light), f32(view))


def _example_builds() -> list[tuple[str, MaterialBuild]]:
    builds = []
    for path in example_files():
        source, problem = load(str(path))
        assert problem is None
        compiled = compile_source(source)
        assert compiled.ok, compiled.diagnostics
        builds += [(f"{path.name}:{b.material.ir.name}", b) for b in compiled.builds]
    return builds


EXAMPLES = _example_builds()


def _scene(build: MaterialBuild) -> Scene:
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return Scene(textures=load_images(paths))


@pytest.fixture(scope="module")
def error_table() -> Iterator[list[str]]:
    rows: list[str] = []
    yield rows
    head = f"{'material':30} {'kept':>9}  {'max error, 8-bit steps R G B A':35}  RMS, 8-bit steps"
    print("\n\nGPU (fragment harness) against the float64 reference\n" + head)
    print("\n".join(rows))


def _row(label: str, kept: int, count: int, report: dict[str, Any]) -> str:
    worst = " ".join(f"{v:7.1e}" for v in report["max_8bit"])
    rms = " ".join(f"{v:7.1e}" for v in report["rms_8bit"])
    return f"{label:30} {kept:4}/{count:<4}  {worst}  {rms}"


def _check(
    gl: Any,
    build: MaterialBuild,
    fragments: Fragments,
    scene: Scene,
    tolerance: float = TOLERANCE,
) -> tuple[dict[str, Any], np.ndarray]:
    """Run both sides; assert finite output, equal masks and the tolerance."""
    gpu, written = run_fragments(gl, build.shaders, fragments, scene)
    ref, kept = shade(build.material, fragments, scene)
    assert np.isfinite(gpu).all()
    assert np.isfinite(ref).all() and (ref >= 0.0).all() and (ref <= 1.0).all()
    settled = np.ones(fragments.count, dtype=bool)
    if build.material.ir.blend == "masked":
        alpha = fields(build.material, fragments, scene)["alpha"][:, 0]
        cutoff = float(np.float32(build.material.ir.cutoff or 0.0))
        settled = ~(np.abs(alpha - cutoff) < MASK_BAND)
    disagree = np.flatnonzero((written != kept) & settled)
    assert len(disagree) == 0, f"kept masks differ at fragments {disagree[:10]}"
    both = written & kept
    report = report_error(gpu, ref, both)
    worst = report["worst_fragment"]
    assert report["max_all"] <= tolerance, (
        f"max error {report['max_all']:.3g} > {tolerance:.3g} at fragment {worst}: "
        f"gpu {gpu[worst]}, reference {ref[worst]}, "
        f"inputs {[getattr(fragments, f.name)[worst] for f in dataclasses.fields(fragments)]}"
    )
    return report, kept


@pytest.mark.parametrize(("label", "build"), EXAMPLES, ids=[label for label, _ in EXAMPLES])
def test_example_matches_reference(
    label: str, build: MaterialBuild, gl: Any, error_table: list[str]
) -> None:
    seed = sum(label.encode())  # one fixed stream per material
    fragments = random_fragments(np.random.default_rng(seed), COUNT)
    report, kept = _check(gl, build, fragments, _scene(build))
    error_table.append(_row(label, int(kept.sum()), COUNT, report))
    if build.material.ir.blend == "masked":
        assert 0 < kept.sum() < COUNT  # the cutoff cuts
    assert report["count"] > 0


def test_harness_sees_a_wrong_reference(gl: Any) -> None:
    """The comparison has teeth: half a texel off, or a flipped view, fails."""
    build = dict(EXAMPLES)["basic.mat:Stone"]
    fragments = random_fragments(np.random.default_rng(7), 512)
    scene = _scene(build)
    gpu, _ = run_fragments(gl, build.shaders, fragments, scene)
    for wrong in (
        dataclasses.replace(fragments, texcoord=fragments.texcoord + 0.5 / 256),
        dataclasses.replace(fragments, view_dir=-fragments.view_dir),
    ):
        ref, _ = shade(build.material, wrong, scene)
        assert report_error(gpu, ref)["max_all"] > 20 * TOLERANCE


def test_harness_agrees_with_the_real_vertex_stage(gl: Any) -> None:
    """The harness feeds the fragment shader what the generated vertex shader
    would: on the test quad (identity matrices, normal +z, light +z) pixel
    centre p sees Normal = (0, 0, 1) and ViewDir = -p."""
    build = dict(EXAMPLES)["materials.mat:Gold"]
    size = 16
    quad = render(gl, build.shaders, {"LightDirStatic": (0.3, 0.4, 0.8)}, size=(size, size))
    centres = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(centres, centres)  # row j = y, as GL reads back
    position = np.stack([x.ravel(), y.ravel(), np.zeros(size * size)], axis=-1)
    fragments = Fragments.make(
        size * size, normal=UP, light_dir=f32((0.3, 0.4, 0.8)), view_dir=f32(-position)
    )
    gpu, written = run_fragments(gl, build.shaders, fragments)
    assert written.all()
    # The quad interpolates the view vector: a few float32 roundings apart.
    assert np.abs(gpu - quad.reshape(-1, 4)).max() <= 1e-4
    ref, _ = shade(build.material, fragments)
    assert np.abs(gpu - ref).max() <= TOLERANCE


# ---- Edge cases, on small materials ----

EDGE_TANGENT = """
material EdgeTangent {
    param base: vec3 = vec3(0.6)
    param spec: vec3 = vec3(1)
    param shine: float = 32
    bumps = texture("flat.png")
    output {
        color = base
        specular = spec
        shininess = shine
        normal = bumps
    }
}
"""
EDGE_EYE = """
material EdgeEye {
    param base: vec3 = vec3(0.6)
    param spec: vec3 = vec3(1)
    param shine: float = 32
    output {
        color = base
        specular = spec
        shininess = shine
    }
}
"""


def _edge_build(text: str) -> MaterialBuild:
    compiled = compile_source(Source("edge.mat", text), CompileOptions(check_files=False))
    assert compiled.ok, compiled.diagnostics
    return compiled.builds[0]


def _flat_normal_map(texel: tuple[float, float, float]) -> np.ndarray:
    image = np.empty((2, 2, 4))
    image[...] = (*texel, 1.0)
    return image


# A spread of views, from head-on to grazing.
VIEWS = [UP, (0.3, 0.0, 1.0), (0.0, -0.6, 0.8), (1.0, 1.0, 0.2), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)]


def _near_peak(count: int, spread: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Lights and views a little off the normal +z: n_dot_h within ~spread of 1."""
    rng = np.random.default_rng(seed)
    light = np.array(UP) + rng.normal(0.0, spread, (count, 3)) * (1, 1, 0)
    view = np.array(UP) + rng.normal(0.0, spread, (count, 3)) * (1, 1, 0)
    return f32(light), f32(view)


# label -> (params, texel of the normal map, light dirs, view dirs)
EdgeCase = tuple[dict[str, tuple[float, ...]], tuple[float, float, float], Any, Any]
PEAK_LIGHT, PEAK_VIEW = _near_peak(256, 0.01, 11)
EDGES: dict[str, EdgeCase] = {
    "zero-length normal texel": ({}, (0.5, 0.5, 0.5), [SLANT] * 6, VIEWS),
    "grazing light": ({}, (0.5, 0.5, 1.0), [(1.0, 0.0, 0.0), (0.6, 0.8, 0.0)] * 3, VIEWS),
    "nearly grazing light": ({}, (0.5, 0.5, 1.0), [(1.0, 0.0, 1e-3), (1.0, 0.0, -1e-3)] * 3, VIEWS),
    "light and view opposite": (
        {},
        (0.5, 0.5, 1.0),
        [SLANT, (0.6, 0.0, 0.8), (0.3, 0.4, -0.2)],
        # -l exactly, and -2l (a power of two: the same unit vector in float32)
        [(0.0, -0.6, -0.8), (-1.2, 0.0, -1.6), (-0.3, -0.4, 0.2)],
    ),
    "shininess 0": ({"shine": (0.0,)}, (0.5, 0.5, 1.0), [SLANT] * 6, VIEWS),
    "shininess 1": ({"shine": (1.0,)}, (0.5, 0.5, 1.0), [SLANT] * 6, VIEWS),
    "shininess 10000": ({"shine": (1e4,)}, (0.5, 0.5, 1.0), [SLANT, UP] * 3, VIEWS),
    "shininess 10000 near the peak": ({"shine": (1e4,)}, (0.5, 0.5, 1.0), PEAK_LIGHT, PEAK_VIEW),
    "negative shininess": ({"shine": (-5.0,)}, (0.5, 0.5, 1.0), [SLANT] * 6, VIEWS),
    "zero light direction": ({}, (0.5, 0.5, 1.0), [(0.0, 0.0, 0.0)] * 6, VIEWS),
    # |l|^2 would overflow float32: normalize_or scales by the largest component first.
    "light direction 1e20 long": ({}, (0.5, 0.5, 1.0), [(0.0, 0.0, 1e20)] * 6, VIEWS),
    "far-from-unit normal texel": ({}, (7.0, -3.0, 100.0), [SLANT] * 6, VIEWS),
}


# A normal texel only means something with a normal map (tangent space).
SPACES = [
    (label, space)
    for label, (_, texel, _, _) in EDGES.items()
    for space in ("tangent", "eye")
    if space == "tangent" or texel == (0.5, 0.5, 1.0)
]


@pytest.mark.parametrize(("label", "space"), SPACES)
def test_edge_case(label: str, space: str, gl: Any, error_table: list[str]) -> None:
    params, texel, light, view = EDGES[label]
    build = _edge_build(EDGE_TANGENT if space == "tangent" else EDGE_EYE)
    light, view = f32(light), f32(view)
    count = len(light)
    fragments = Fragments.make(count, texcoord=(0.25, 0.75), light_dir=light, view_dir=view)
    scene = Scene(params=params, textures={"flat.png": _flat_normal_map(texel)})
    tolerance = highlight_tolerance(params.get("shine", (32.0,))[0])
    report, kept = _check(gl, build, fragments, scene, tolerance)
    assert kept.all()
    error_table.append(_row(f"{space}: {label}"[:30], count, count, report))


def test_edge_lights_overflowing(gl: Any) -> None:
    """Light colour and intensity near the float32 maximum: products overflow to
    inf, inf * 0 is NaN, and the final colour is still finite and in [0, 1]
    on both sides (the reference overflows where float32 does)."""
    build = _edge_build(EDGE_EYE)
    count = len(VIEWS)
    light = f32([SLANT, (0.0, 0.0, -1.0)] * 3)
    fragments = Fragments.make(count, light_dir=light, view_dir=f32(VIEWS))
    for scene in (
        Scene(light_color=(1e38, 1e38, 1e38), diffuse_intensity=1e38),
        Scene(light_color=(1e38, 0.0, 1.0), ambient_intensity=1e38),
        Scene(params={"spec": (1e30, 0.0, -1e30), "shine": (1e-30,)}),
    ):
        _check(gl, build, fragments, scene)


# ---- Ill-conditioned points: where float32 and float64 may round to different
# sides of a step, the two can differ (docs/language.md says where); what holds
# there is the guarantee that both give a finite colour in [0, 1].


def _finite_both(gl: Any, build: MaterialBuild, fragments: Fragments, scene: Scene) -> None:
    gpu, written = run_fragments(gl, build.shaders, fragments, scene)
    ref, kept = shade(build.material, fragments, scene)
    for image in (gpu[written], ref[kept]):
        assert np.isfinite(image).all() and (image >= 0.0).all() and (image <= 1.0).all()


def test_nearly_opposite_light_and_view_stays_finite(gl: Any) -> None:
    """l = (0, 0.6, 0.8) and v = (0, -6, -8) (float32 inputs, so 0.6 / 0.8 is not
    exactly 3 / 4): nearly opposite. On llvmpipe the float32 normalisations
    cancel exactly, l + v = 0, and the half vector falls back to n: highlight 1,
    colour 1. In float64, l + v is the inputs' true residue, |l + v|^2 ~ 2e-16,
    far above the threshold (1e-15 on the largest component), so it is normalised into a half vector
    perpendicular to n: highlight 0, colour 0.6. Inputs a rounding apart
    give highlight 0 or 1; the absolute threshold only catches exact cancels."""
    build = _edge_build(EDGE_EYE)
    light, view = f32((0.0, 0.6, 0.8)), f32((0.0, -6.0, -8.0))
    fragments = Fragments.make(1, light_dir=light, view_dir=view)
    _finite_both(gl, build, fragments, Scene())


def test_nan_shininess_stays_finite(gl: Any) -> None:
    """shininess = s * s - s * s overflows to inf - inf = NaN. The shader's
    max(shininess, 0.0) gives 0 on llvmpipe (GLSL leaves NaN undefined), so the
    highlight is pow(x, 0) = 1; the reference's max keeps NaN: black."""
    build = _edge_build(
        "material S {\n    param s: float = 1e30\n"
        "    output { color = vec3(0.2)\n specular = 1\n shininess = s * s - s * s }\n}\n"
    )
    fragments = Fragments.make(1, light_dir=f32(SLANT), view_dir=f32((0.3, 0.0, 1.0)))
    _finite_both(gl, build, fragments, Scene())


def test_exactly_grazing_light_stays_finite(gl: Any) -> None:
    """l perpendicular to n up to float32 rounding: n . l is -6.4e-9 in float64
    (no highlight: ambient 0.12) and positive in llvmpipe's float32 (highlight
    0.707 with shininess 1 and v = n). Not a bug of either side: the gate is a
    step, and which side a grazing light falls on is a rounding."""
    build = _edge_build(EDGE_EYE)
    normal = f32((0.773468, 0.57839906, 0.2592329))
    light = f32((0.59680116, -0.52682555, -0.60521334))
    fragments = Fragments.make(1, normal=normal, light_dir=light, view_dir=normal)
    _finite_both(gl, build, fragments, Scene(params={"shine": (1.0,)}))


def test_scene_defaults_are_the_shaders() -> None:
    """Scene() holds the defaults the fragment shader declares for the light."""
    declared = {name: default for name, _, default, _ in LIGHT_UNIFORMS}
    scene = Scene()
    assert declared["LightColor"] == (1.0, 1.0, 1.0) and scene.light_color == (1.0, 1.0, 1.0)
    assert declared["LightDiffuseIntensity"] == (scene.diffuse_intensity,)
    assert declared["LightAmbientIntensity"] == (scene.ambient_intensity,)


def test_the_float32_range_underflows_to_a_signed_zero() -> None:
    """What rounds to 0 in 32 bits is 0 in the reference, as on the GPU: the
    GL random-materials property found shininess = normalize(power(86.6, -66)),
    1e-128 in float64 (normalize: sign, 1) but 0 on the GPU (normalize: 0)."""
    from matc.reference import float32_range

    values = float32_range(np.array([1e-128, -1e-128, 2.0**-149, 1e-30, 0.0]))
    assert values.tolist() == [0.0, 0.0, 2.0**-149, 1e-30, 0.0]
    assert np.signbit(values[1]) and not np.signbit(values[0])
