"""Image-based light on GL (moderngl, Mesa llvmpipe: GL 4.00 shaders) against
the float64 reference (matc.reference.image_light: the split sum the shaders
compute, from the cube map as the GPU reads it) for every example material in
the environment scenes (std's Studio and StudioSun, examples/scenes.mat's Sky,
a sky read from examples/environments/sky.hdr), fragment by fragment, and at
the extremes (roughness 0 and 1, grazing views, an environment of intensity 0
and 1e30, exposure -20 and +20 stops, NaN colours).

The fragments are tests/fragment_harness.py's points (test_scene_reference_gpu's
shell about the preview's mesh centre); the cube map is bound by the preview's
own code (matc.preview.environment.upload, from the bytes of the data file a
build writes) and EnvironmentMatrix is the preview's for a turned orbit
camera, so what is checked is what `matc preview --scene` draws.

Then the approximation itself: the split sum's image against the Monte Carlo
integral of the same BRDF under the environment's own radiance
(matc.reference.ibl.monte_carlo, float64, no split sum), in 8-bit steps of the
final (tone-mapped, encoded) colour, for prefilters of 16 to 1024 samples a
texel, beside each prefilter's time and the draw's: the user's "error against
run time". `pytest -s` prints both tables.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLE_SCENES, EXAMPLES
from fragment_harness import f32, load_images, run_fragments, units
from test_scene_reference_gpu import MATERIALS, scene_build, scene_fragments

from matc import ir
from matc.driver import CompileOptions, MaterialBuild, analyse, load
from matc.environment import Prefiltered, blob, prefiltered
from matc.ir.scene import Scene, SceneValue
from matc.preview import environment as preview_environment
from matc.reference import Fragments, colour, pbr_surface, shade
from matc.reference import Scene as Host
from matc.reference import fields as reference_fields
from matc.reference.ibl import monte_carlo
from matc.scene import Camera

IBL_SCENE_NAMES = ("Studio", "StudioSun", "Sky", "StudioOpaque")
CAMERA = Camera(yaw=35.0, pitch=25.0)  # a turned orbit camera: EnvironmentMatrix is not trivial
COUNT = 1024
# The bound, 1.5 8-bit steps: float32 against float64 is within 1e-4 steps
# almost everywhere (p99); what is left is the cube lookup where the reference's
# seamless filter (matc.environment.cube) and llvmpipe's differ, at a face's
# corner texels on the 4 x 4 mip a roughness of 1 reads: 0.9 steps measured on
# a metal, 1.3 at grazing views (the table `pytest -s` prints).
STEP = 1.0 / 255.0
BOUND = 1.5 * STEP


def ibl_scenes() -> dict[str, Scene]:
    """std's Studio and StudioSun and examples/scenes.mat's Sky, as resolved."""
    source, problem = load(str(EXAMPLE_SCENES))
    assert problem is None
    analysis = analyse(source, CompileOptions(scenes=IBL_SCENE_NAMES))
    assert not analysis.has_errors, analysis.diagnostics
    found = {scene.name: scene for scene in analysis.scenes}
    return {name: found[name] for name in IBL_SCENE_NAMES}


SCENES = ibl_scenes()
PBR_MATERIALS = [m for m in MATERIALS if m[2].ir.shading == "pbr"]


def made(scene: Scene, **options: int) -> Prefiltered:
    assert scene.environment is not None
    return prefiltered(scene.environment, scene.source_dir or ".", **options)


def bound_environment(data: Prefiltered, build: MaterialBuild, rotation: float) -> Any:
    """The preview's Environment for the build's names (the cube map's bytes
    as a build writes them)."""
    names = build.shaders.interface.environment
    assert names is not None
    return preview_environment.Environment(
        blob.encode(data),
        blob.layout(data),
        matrix_uniform=names.matrix,
        sampler=names.specular,
        unit=names.unit,
        rotation=rotation,
        intensity=1.0,
        exposure=0.0,
        stage=ir.shading.OutputStage(),
    )


class Bound:
    """The GL context as run_fragments sees it: each program it makes gets
    the environment's cube map at its unit and EnvironmentMatrix (what the
    preview's renderer does), everything else is the context's own."""

    def __init__(self, ctx: Any, environment: Any, matrix: np.ndarray) -> None:
        self._ctx, self._environment, self._matrix = ctx, environment, matrix
        self.textures: list[Any] = []

    def program(self, **shaders: str) -> Any:
        program = self._ctx.program(**shaders)
        env = self._environment
        texture = preview_environment.upload(self._ctx, env)
        self.textures.append(texture)
        if env.sampler in program:
            program[env.sampler].value = env.unit
        if env.matrix_uniform in program:
            program[env.matrix_uniform].write(np.asarray(self._matrix.T, dtype="f4").tobytes())
        return program

    def __getattr__(self, name: str) -> Any:
        return getattr(self._ctx, name)

    def release(self) -> None:
        for texture in self.textures:
            texture.release()


def draw(
    gl: Any,
    build: MaterialBuild,
    scene: Scene,
    fragments: Fragments,
    data: Prefiltered,
    params: dict[str, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The GPU's RGBA, the reference's and the fragments both keep. A build
    without image-based light (Blinn-Phong, unlit, an intensity of 0) binds
    nothing of the environment."""
    assert scene.environment is not None
    rotation = scene.environment.get("rotation").value[0]
    matrix = preview_environment.matrix(CAMERA, rotation)
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    host = Host(
        params=params or {},
        textures=load_images(paths),
        scene=scene,
        environment=data,
        environment_matrix=matrix,
    )
    context = gl
    if build.shaders.interface.environment is not None:
        context = Bound(gl, bound_environment(data, build, rotation), matrix)
    try:
        gpu, written = run_fragments(context, build.shaders, fragments, host)
    finally:
        if isinstance(context, Bound):
            context.release()
    ref, kept = shade(build.material, fragments, host)
    return gpu, ref, written & kept


@pytest.fixture(scope="module")
def error_table() -> Iterator[dict[str, list[float]]]:
    errors: dict[str, list[float]] = {}
    yield errors
    print("\n\nImage-based light on GL against the float64 reference (8-bit steps)")
    print(f"{'case':28} {'max':>9} {'p99':>9}")
    for name, values in errors.items():
        worst, p99 = max(values), float(np.percentile(values, 99))
        print(f"{name:28} {worst * 255:9.4f} {p99 * 255:9.4f}")


def _record(table: dict[str, list[float]], name: str, gpu: Any, ref: Any, both: Any) -> float:
    per_fragment = np.abs(gpu[both] - ref[both]).max(axis=1)
    table.setdefault(name, []).extend(per_fragment.tolist())
    return float(per_fragment.max()) if per_fragment.size else 0.0


def test_the_environment_scenes_light_pbr_with_the_environment() -> None:
    for scene in SCENES.values():
        assert scene.environment is not None
    _, analysis, typed = PBR_MATERIALS[0]
    build = scene_build(analysis, typed, SCENES["Studio"])
    assert build.shaders.interface.environment is not None


CASES = [(label, name) for label, _, _ in MATERIALS for name in IBL_SCENE_NAMES]


@pytest.mark.parametrize(("label", "scene_name"), CASES)
def test_example_in_environment_matches_reference(
    label: str, scene_name: str, gl: Any, error_table: dict[str, list[float]]
) -> None:
    _, analysis, typed = next(m for m in MATERIALS if m[0] == label)
    scene = SCENES[scene_name]
    build = scene_build(analysis, typed, scene)
    fragments = scene_fragments(np.random.default_rng(sum(label.encode()) + 14), COUNT)
    gpu, ref, both = draw(gl, build, scene, fragments, made(scene))
    assert np.isfinite(gpu).all() and np.isfinite(ref).all()
    worst = _record(error_table, scene_name, gpu, ref, both)
    assert worst <= BOUND, f"{label} in {scene_name}: {worst * 255:.3f} steps"


# ---- the extremes ----

EXTREME = """material Extreme {
    shading pbr
    param base: vec3 = vec3(0.9, 0.6, 0.3)
    param roughness: float = 0.5
    param metallic: float = 0
    output { base_color = base  metallic = metallic  roughness = roughness }
}
"""


def _extreme() -> tuple[Any, ir.TypedMaterial]:
    from matc.syntax.source import Source

    analysis = analyse(Source(str(EXAMPLES / "extreme.mat"), EXTREME))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    return analysis, typed


def grazing_fragments(rng: np.random.Generator, count: int) -> Fragments:
    """Points on the mesh's shell whose normal is nearly perpendicular to the
    view (n.v from -1e-2 to 1e-2), some exactly."""
    base = scene_fragments(rng, count)
    view = -base.position / np.linalg.norm(base.position, axis=1, keepdims=True)
    side = np.cross(view, units(rng, count))
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    tilt = rng.uniform(-1e-2, 1e-2, (count, 1))
    tilt[: count // 8] = 0.0
    normal = side + tilt * view
    return replace(base, normal=f32(normal))


def _environment(scene: Scene, intensity: float, dynamic: bool = False) -> Scene:
    assert scene.environment is not None
    written = SceneValue((intensity,), dynamic=dynamic)  # dynamic: EnvironmentIntensity
    values = dict(scene.environment.values) | {"intensity": written}
    return replace(scene, environment=replace(scene.environment, values=tuple(values.items())))


EXTREMES = {
    "roughness 0": ({"roughness": (0.0,)}, {}),
    "roughness 1": ({"roughness": (1.0,)}, {}),
    "metal, roughness 0": ({"roughness": (0.0,), "metallic": (1.0,)}, {}),
    "metal, roughness 1": ({"roughness": (1.0,), "metallic": (1.0,)}, {}),
    "NaN colour": ({"base": (float("nan"), 0.5, float("nan"))}, {}),
    "intensity 0": ({}, {"intensity": 0.0}),
    "intensity 1e30": ({}, {"intensity": 1e30}),
    "dynamic intensity 0.3": ({}, {"dynamic intensity": 0.3}),
    "exposure -20": ({}, {"exposure": -20.0}),
    "exposure +20": ({}, {"exposure": 20.0}),
}


@pytest.mark.parametrize("case", list(EXTREMES))
@pytest.mark.parametrize("grazing", [False, True], ids=["shell", "grazing"])
def test_extremes_match_reference(
    case: str, grazing: bool, gl: Any, error_table: dict[str, list[float]]
) -> None:
    params, changes = EXTREMES[case]
    analysis, typed = _extreme()
    scene = SCENES["Studio"]
    if "intensity" in changes:
        scene = _environment(scene, changes["intensity"])
    if "dynamic intensity" in changes:
        scene = _environment(scene, changes["dynamic intensity"], dynamic=True)
    if "exposure" in changes:
        scene = replace(scene, exposure=SceneValue((changes["exposure"],), dynamic=True))
    build = scene_build(analysis, typed, scene)
    rng = np.random.default_rng(len(case))
    fragments = (grazing_fragments if grazing else scene_fragments)(rng, 512)
    values = {p.param: params.get(p.param, p.default) for p in build.shaders.interface.params}
    gpu, ref, both = draw(gl, build, scene, fragments, made(_environment(scene, 1.0)), values)
    assert np.isfinite(gpu).all() and np.isfinite(ref).all(), case
    worst = _record(error_table, f"{case}{' (grazing)' if grazing else ''}", gpu, ref, both)
    assert worst <= BOUND, f"{case}: {worst * 255:.3f} steps"
    if "dynamic intensity" in changes:  # a uniform, at the value written
        assert "uniform float EnvironmentIntensity = 0.3;" in build.shaders.fragment
    if case == "intensity 0":  # no term at all: the material is black
        assert build.shaders.interface.environment is None
        np.testing.assert_array_equal(gpu[both, :3], 0.0)


# ---- the split sum against the integral: error against run time ----

CHART = EXAMPLES / "pbr_chart.mat"
PREFILTER_SAMPLES = (16, 64, 256)  # 1024: 18 s of prefilter for 0.05 steps (docs)
MC_SAMPLES = 4096


def chart_surfaces() -> tuple[Any, ir.TypedMaterial, list[dict[str, tuple[float, ...]]]]:
    source, problem = load(str(CHART))
    assert problem is None
    analysis = analyse(source)
    typed = analysis.typed[0]
    assert typed is not None
    grid = [{"roughness": (r,), "metallic": (m,)} for m in (0.0, 1.0) for r in (0.0, 0.2, 0.5, 1.0)]
    return analysis, typed, grid


def facing_fragments(rng: np.random.Generator, count: int) -> Fragments:
    """test_scene_reference_gpu's shell, every normal turned to face the eye:
    what a closed mesh shows (a back face's split sum and integral disagree
    by construction: the shader clamps n.v, the integral sees no hemisphere)."""
    base = scene_fragments(rng, count)
    assert base.position is not None
    away = np.sum(base.normal * -base.position, axis=1, keepdims=True) < 0.0
    return replace(base, normal=f32(np.where(away, -base.normal, base.normal)))


def test_split_sum_against_the_integral_by_prefilter_samples(
    gl: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The GPU's split sum and the float64 Monte Carlo integral (no split
    sum, the environment's own radiance) on the chart's roughness x metallic
    grid in Studio, in 8-bit steps of the final colour (ACES, sRGB), for each
    prefilter sample count: its cold prefilter time (no cache) and the draw's
    (compile, bind, 256 fragments x 8 surfaces). More samples hardly help: the
    split sum's own error (its N = V = R lobe, the cube's resolution at low
    roughness, the SH's nine terms) is most of it (docs/language.md, "How close
    the split sum is", measures the same in float64)."""
    from matc.environment import radiance
    from matc.reference.image_light import view_matrix

    analysis, typed, grid = chart_surfaces()
    scene = SCENES["Studio"]
    environment = scene.environment
    assert environment is not None
    build = scene_build(analysis, typed, scene)
    fragments = facing_fragments(np.random.default_rng(7), 256)
    plan = build.manifest.interface.scene
    assert plan is not None
    matrix = preview_environment.matrix(CAMERA, environment.get("rotation").value[0])
    assert np.allclose(matrix, view_matrix(scene, _view_rotation()))
    n, v = _unit_normals_and_views(fragments)
    truths = []
    for cell in grid:
        host = Host(scene=scene, params=cell, environment_matrix=matrix)
        surface = pbr_surface(reference_fields(build.material, fragments, host))
        integral = monte_carlo(
            surface,
            n @ matrix.T,
            v @ matrix.T,
            lambda d: radiance(environment, scene.source_dir or ".", d),
            samples=MC_SAMPLES,
        )
        truths.append(_final(integral, scene, plan.output))
    rows = []
    for samples in PREFILTER_SAMPLES:
        monkeypatch.setenv("MATC_CACHE_DIR", str(tmp_path / str(samples)))  # cold: no cache
        start = time.perf_counter()
        data = made(scene, samples=samples)
        prefilter_ms = (time.perf_counter() - start) * 1e3
        errors, draw_ms = [], 0.0
        for cell, truth in zip(grid, truths, strict=True):
            start = time.perf_counter()
            gpu, _, both = draw(gl, build, scene, fragments, data, cell)
            draw_ms += (time.perf_counter() - start) * 1e3
            errors.extend(np.abs(gpu[both, :3] - truth[both]).max(axis=1).tolist())
        found = np.array(errors) * 255.0
        rows.append((samples, prefilter_ms, draw_ms / len(grid), found))
    print("\n\nSplit sum (GPU) against the Monte Carlo integral (float64, 4096 samples), Studio")
    print(f"{'samples':>8} {'prefilter ms':>13} {'draw ms':>8} {'mean':>7} {'p99':>7} {'max':>7}")
    for samples, prefilter_ms, draw_ms, found in rows:
        steps = f"{found.mean():7.2f} {np.percentile(found, 99):7.2f} {found.max():7.2f}"
        print(f"{samples:8d} {prefilter_ms:13.0f} {draw_ms:8.1f} {steps}")
    means = [found.mean() for *_, found in rows]
    assert means[-1] <= means[0] + 0.5  # more samples never err more (within half a step)
    assert means[PREFILTER_SAMPLES.index(64)] <= 12.0  # the default's, as E's float64 table


def _view_rotation() -> np.ndarray:
    from matc.preview.render import model_view

    return model_view(CAMERA)[:3, :3]


def _unit_normals_and_views(fragments: Fragments) -> tuple[np.ndarray, np.ndarray]:
    n = fragments.normal / np.linalg.norm(fragments.normal, axis=1, keepdims=True)
    assert fragments.position is not None
    v = -fragments.position / np.linalg.norm(fragments.position, axis=1, keepdims=True)
    return n, v


def _final(lit: np.ndarray, scene: Scene, stage: Any) -> np.ndarray:
    from matc.reference import lights

    exposed = lights.exposed(lit, scene)
    return np.clip(colour.output_stage(exposed, stage.tonemap, stage.encoding), 0.0, 1.0)
