"""`shading pbr` on GL (moderngl, Mesa llvmpipe through EGL in CI) against the
float64 reference (matc.reference.pbr), fragment by fragment.

The examples (examples/pbr.mat: a metal and a dielectric) on random fragments
at roughness 0, 0.5 and 1, in eye space and in tangent space (a normal map),
and the edges: roughness 0 near the highlight's peak, grazing and back-facing
views, lights behind the surface, normal-map texels that unpack to nothing,
fields far out of range, NaN and infinities. Tolerance: half an 8-bit step
(tests/test_reference.py's TOLERANCE, 2e-3); measured on llvmpipe, the largest
error is 0.0012 8-bit steps (5e-6), on the dielectric example at roughness 0.
`pytest -s` prints the error table. (Every target draws the examples against
the reference in test_reference.py and test_target_{wgsl,hlsl,vulkan}.py too.)
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from fragment_harness import f32, report_error, run_fragments, units
from test_pbr import EDGE, EDGE_MATERIAL

from matc.driver import CompileOptions, MaterialBuild, compile_source, load
from matc.reference import Fragments, Scene, shade
from matc.syntax.source import Source

TOLERANCE = 2e-3  # half an 8-bit step (1/510), rounded up
COUNT = 2048


def random_fragments(rng: np.random.Generator, count: int) -> Fragments:
    """Normals, lights and views in every direction and of any length (most
    lights and views turned to the normal's side), a few grazing views."""
    normal = units(rng, count)
    light, view = units(rng, count), units(rng, count)
    for vectors in (light, view):
        behind = np.sum(vectors * normal, axis=1) < 0.0
        flip = behind & (rng.random(count) < 0.75)
        vectors[flip] *= -1.0
    grazing = rng.random(count) < 0.05
    side = np.cross(normal[grazing], units(rng, int(grazing.sum())))
    view[grazing] = side / np.linalg.norm(side, axis=1, keepdims=True)
    normal *= rng.uniform(0.25, 4.0, (count, 1))
    light *= rng.uniform(0.5, 2.0, (count, 1))
    view *= rng.uniform(0.1, 20.0, (count, 1))
    uv = rng.uniform(0.0, 1.0, (count, 2))
    return Fragments(f32(uv), f32(normal), f32(light), f32(view))


@pytest.fixture(scope="module")
def error_table() -> Iterator[list[str]]:
    rows: list[str] = []
    yield rows
    print("\n\npbr on GL against the float64 reference: max error, RMS (8-bit steps)")
    print("\n".join(rows))


def check(
    gl: Any, build: MaterialBuild, fragments: Fragments, scene: Scene, table: list[str], label: str
) -> None:
    gpu, written = run_fragments(gl, build.shaders, fragments, scene)
    ref, kept = shade(build.material, fragments, scene)
    assert written.all() and kept.all()
    assert np.isfinite(gpu).all() and (gpu >= 0.0).all() and (gpu <= 1.0).all()
    report = report_error(gpu, ref)
    worst = report["worst_fragment"]
    assert report["max_all"] <= TOLERANCE, (
        f"{label}: max error {report['max_all']:.3g} at fragment {worst}: "
        f"gpu {gpu[worst]}, reference {ref[worst]}"
    )
    table.append(f"{label:44} {max(report['max_8bit']):8.4f} {max(report['rms_8bit']):8.4f}")


def example_builds() -> dict[str, MaterialBuild]:
    source, problem = load("examples/pbr.mat")
    assert problem is None
    compiled = compile_source(source)
    assert compiled.ok, compiled.diagnostics
    return {b.material.ir.name: b for b in compiled.builds}


EXAMPLES = example_builds()


@pytest.mark.parametrize("roughness", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_example(name: str, roughness: float, gl: Any, error_table: list[str]) -> None:
    fragments = random_fragments(np.random.default_rng(int(roughness * 10) + len(name)), COUNT)
    scene = Scene(params={"roughness": (roughness,)})
    check(gl, EXAMPLES[name], fragments, scene, error_table, f"{name}, roughness {roughness}")


# ---- the edges, in eye space and in tangent space (a normal map) ----
# (test_pbr.py's edge material, which the reference alone draws there too)

SPACES = {
    "eye": EDGE_MATERIAL,
    "tangent": EDGE.format(bumps='bumps = texture("n.png")', normal="normal = bumps"),
}
INF, NAN = math.inf, math.nan
UP, SIDE, BACK = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 0.3, -1.0)


def near_peak(count: int, spread: float) -> tuple[np.ndarray, np.ndarray]:
    """Lights and views a little off the normal: n.h within ~spread of 1."""
    rng = np.random.default_rng(5)
    light = np.array(UP) + rng.normal(0.0, spread, (count, 3)) * (1, 1, 0)
    view = np.array(UP) + rng.normal(0.0, spread, (count, 3)) * (1, 1, 0)
    return f32(light), f32(view)


VIEWS = [UP, SIDE, (1.0, 0.0, 1e-6), BACK, (0.0, -0.6, -0.8), (0.3, 0.2, 0.9)]
LIGHTS = [UP, UP, UP, UP, BACK, (0.0, 0.6, 0.8)]
PEAK = near_peak(256, 0.01)
# label -> (params, normal-map texel, lights, views)
EdgeCase = tuple[dict[str, tuple[float, ...]], tuple[float, float, float], Any, Any]
EDGES: dict[str, EdgeCase] = {
    "roughness 0 near the peak": ({"rough": (0.0,)}, (0.5, 0.5, 1.0), *PEAK),
    "roughness 0, metal, near the peak": (
        {"rough": (0.0,), "metal": (1.0,)},
        (0.5, 0.5, 1.0),
        *PEAK,
    ),
    "roughness 1, metal": ({"rough": (1.0,), "metal": (1.0,)}, (0.5, 0.5, 1.0), LIGHTS, VIEWS),
    "grazing and back-facing views": ({}, (0.5, 0.5, 1.0), LIGHTS, VIEWS),
    "light behind": ({}, (0.5, 0.5, 1.0), [BACK, (0.0, 0.0, -1.0)] * 3, VIEWS),
    "light and view opposite": (
        {},
        (0.5, 0.5, 1.0),
        [(0.0, 0.6, 0.8)] * 2,
        [(0.0, -0.6, -0.8)] * 2,
    ),
    "zero-length normal texel": ({}, (0.5, 0.5, 0.5), LIGHTS, VIEWS),
    "tilted normal texel": ({}, (0.9, 0.2, 0.6), LIGHTS, VIEWS),
    "base colour > 1": ({"base": (4.0, 1e30, 2.0)}, (0.5, 0.5, 1.0), LIGHTS, VIEWS),
    "base colour < 0": ({"base": (-1.0, -1e30, 0.5)}, (0.5, 0.5, 1.0), LIGHTS, VIEWS),
    "NaN fields": (
        {"base": (NAN, 0.5, 0.5), "metal": (NAN,), "rough": (NAN,), "ao": (NAN,), "index": (NAN,)},
        (0.5, 0.5, 1.0),
        LIGHTS,
        VIEWS,
    ),
    "infinite emissive": ({"glow": (INF, -INF, 0.5)}, (0.5, 0.5, 1.0), LIGHTS, VIEWS),
    "infinite ior, no specular": (
        {"index": (INF,), "spec": (0.0,)},
        (0.5, 0.5, 1.0),
        LIGHTS,
        VIEWS,
    ),
    "roughness and metallic out of range": (
        {"rough": (-3.0,), "metal": (7.0,)},
        (0.5, 0.5, 1.0),
        LIGHTS,
        VIEWS,
    ),
}
CASES = [
    (label, space)
    for label, (_, texel, _, _) in EDGES.items()
    for space in SPACES
    if space == "tangent" or texel == (0.5, 0.5, 1.0)
]


def edge_build(space: str) -> MaterialBuild:
    compiled = compile_source(Source("edge.mat", SPACES[space]), CompileOptions(check_files=False))
    assert compiled.ok, compiled.diagnostics
    return compiled.builds[0]


@pytest.mark.parametrize(("label", "space"), CASES)
def test_edge(label: str, space: str, gl: Any, error_table: list[str]) -> None:
    params, texel, lights, views = EDGES[label]
    lights, views = f32(lights), f32(views)
    fragments = Fragments.make(len(lights), texcoord=(0.25, 0.75), light_dir=lights, view_dir=views)
    image = np.empty((2, 2, 4))
    image[...] = (*texel, 1.0)
    scene = Scene(params=params, textures={"n.png": image})
    check(gl, edge_build(space), fragments, scene, error_table, f"{space}: {label}")


def test_the_comparison_has_teeth(gl: Any) -> None:
    """A reference a little off (roughness 0.55 for 0.5, or the view flipped)
    is far outside the tolerance."""
    build = EXAMPLES["PbrGold"]
    fragments = random_fragments(np.random.default_rng(1), 256)
    gpu, _ = run_fragments(gl, build.shaders, fragments, Scene(params={"roughness": (0.5,)}))
    ref, _ = shade(build.material, fragments, Scene(params={"roughness": (0.55,)}))
    assert report_error(gpu, ref)["max_all"] > 5 * TOLERANCE
    flipped = Fragments(
        fragments.texcoord, fragments.normal, fragments.light_dir, -fragments.view_dir
    )
    ref, _ = shade(build.material, flipped, Scene(params={"roughness": (0.5,)}))
    assert report_error(gpu, ref)["max_all"] > 20 * TOLERANCE
