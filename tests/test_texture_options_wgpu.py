"""The texture options on WebGPU (wgpu: naga and lavapipe in CI), WGSL and
HLSL (through glslang's HLSL front end) (T): the lod and bias calls pass the
real validators, and wrap, filter, sRGB and a missing file's default read
what the float64 reference reads, each case a value only the option gives.
(The harness's textures have one level: the lod itself is drawn on GL,
tests/test_texture_options_gpu.py.) Runs in a process of its own (the
Makefile's WGPU_TESTS)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hlsl_fragment_harness import run_hlsl_fragments, validate_hlsl
from PIL import Image
from wgpu_harness import validate_wgsl
from wgsl_fragment_harness import run_wgsl_fragments

from matc.backends.hlsl.writer import generate as generate_hlsl
from matc.backends.wgsl.writer import generate as generate_wgsl
from matc.driver import CompileOptions, MaterialBuild, compile_source
from matc.reference import Fragments, Scene, shade
from matc.syntax.source import Source

TOLERANCE = 2e-3  # half an 8-bit step (tests/test_reference.py's)
ROW = np.array([0, 85, 170, 255], dtype=np.uint8)


def _row_image() -> np.ndarray:
    image = np.zeros((1, 4, 4), dtype=np.uint8)
    image[0, :, 0] = ROW
    image[0, :, 3] = 255
    return image


def _build(tmp_path: Path, *calls: str) -> tuple[MaterialBuild, Source]:
    bindings = "\n".join(f"    t{i} = {c}" for i, c in enumerate(calls))
    total = " + ".join(f"t{i}" for i in range(len(calls)))
    output = f"    output {{ color = ({total}).rgb }}"
    text = f"material M {{\n    shading unlit\n{bindings}\n{output}\n}}\n"
    Image.fromarray(_row_image()[::-1]).save(tmp_path / "t.png")
    source = Source(str(tmp_path / "m.mat"), text)
    compilation = compile_source(source, CompileOptions())
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    return compilation.builds[0], source


Draw = Callable[[MaterialBuild, Source, Fragments, Scene], np.ndarray]


def _wgsl(build: MaterialBuild, source: Source, fragments: Fragments, scene: Scene) -> np.ndarray:
    return run_wgsl_fragments(generate_wgsl(build.material, source), fragments, scene)[0]


def _hlsl(build: MaterialBuild, source: Source, fragments: Fragments, scene: Scene) -> np.ndarray:
    return run_hlsl_fragments(generate_hlsl(build.material, source), fragments, scene)[0]


DRAWS = [pytest.param(_wgsl, id="wgsl"), pytest.param(_hlsl, id="hlsl")]


def test_lod_and_bias_calls_pass_the_validators(tmp_path: Path) -> None:
    build, source = _build(
        tmp_path, 'texture("t.png", lod: 1.5)', 'texture("t.png", texcoord() * 2, bias: -1)'
    )
    module = generate_wgsl(build.material, source)
    assert "textureSampleLevel(" in module.text and "textureSampleBias(" in module.text
    assert validate_wgsl(module.text) == []
    shader = generate_hlsl(build.material, source)
    assert ".SampleLevel(" in shader.text and ".SampleBias(" in shader.text
    assert validate_hlsl(shader.text) == []


@pytest.mark.parametrize("draw", DRAWS)
@pytest.mark.parametrize(
    ("call", "uv", "expected"),
    [
        ('texture("t.png")', 1.5, (85 + 170) / 2 / 255),  # repeat: u 0.5
        ('texture("t.png", wrap: "clamp")', 1.5, 1.0),  # the last texel
        ('texture("t.png", wrap: "mirror", filter: "nearest")', 1.125, 1.0),  # texel 3 mirrored
        ('texture("t.png", filter: "nearest")', 0.25, 85 / 255),  # texel 1, not the mix
        ('texture("t.png", filter: "linear")', 0.25, 85 / 2 / 255),
        ('texture("t.png", wrap: "clamp", space: "srgb")', 1.5, 1.0),
        ('texture("t.png", wrap: "clamp", space: "srgb")', 0.375, 0.0908),  # 85/255 decoded
        ('texture("gone.png", default: vec4(0.25, 0.5, 0.75, 1))', 0.3, 0.25),
    ],
)
def test_options_read_what_the_reference_reads(
    tmp_path: Path, draw: Any, call: str, uv: float, expected: float
) -> None:
    build, source = _build(tmp_path, call)
    count = 1
    up = np.tile([0.0, 0.0, 1.0], (count, 1))
    fragments = Fragments(np.array([[uv, 0.5]]), up, up, up)
    scene = Scene(textures={"t.png": _row_image()})
    gpu = draw(build, source, fragments, scene)
    reference, _ = shade(build.material, fragments, scene)
    assert gpu[0, 0] == pytest.approx(expected, abs=TOLERANCE)
    assert np.abs(gpu - reference).max() <= TOLERANCE
