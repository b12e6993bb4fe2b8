"""The procedural noises on the wgpu targets (WGSL through naga, HLSL through
glslang's SPIR-V, vulkan's GLSL 4.50 through glslang; lavapipe draws) against
the float64 reference, at the points and tolerances of tests/test_noise.py:
ordinary points over many cells and the edge coordinates (NaN, ±inf, 1e30,
-3e38, 2^23). Cell noise, the hash's top 24 bits, must be exact. Runs in a
process of its own, as the Makefile's WGPU_TESTS do."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from gpu_target_cases import focus
from test_noise import CASES, TOLERANCE, _call, _case_id, _material, _points, _width, reference
from test_target_hlsl import HLSL
from test_target_vulkan import run_fragments_vulkan
from test_target_wgsl import WGSL

from matc.driver import analyse, preview_shaders
from matc.passes import PassOptions
from matc.reference import Fragments, Scene
from matc.syntax.source import Source

Z = 0.37
# The raw previews of these targets write a colour's RGB (alpha 1): a vec4's w
# is read through a swizzle, as the first of three.
RGB = [0, 1, 2]
W_FIRST = [3, 0, 1]


def _draw(target: str, text: str, fragments: Fragments, scene: Scene) -> Any:
    if target == "vulkan":
        analysis = analyse(Source("m.mat", text))
        typed = analysis.typed[0]
        assert typed is not None
        shaders = preview_shaders(typed, "v", analysis.source, target="vulkan")
        assert shaders is not None
        return run_fragments_vulkan(shaders, fragments, scene)
    gpu_target = {"wgsl": WGSL, "hlsl": HLSL}[target]
    shader, _ = focus(gpu_target, text, "v", PassOptions())
    return gpu_target.draw(shader, fragments, scene)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
@pytest.mark.parametrize("target", ["hlsl", "vulkan", "wgsl"])
def test_target_draws_the_reference(target: str, case: tuple[str, int, int]) -> None:
    family, dims, width = case
    uv = _points(300, dims * 10 + width)
    fragments = Fragments.make(len(uv), texcoord=uv)
    scene = Scene(params={"z": (Z,)})
    call, channels = _call(family, dims, width), RGB[: _width(family, width)]
    if width == 4:
        call, channels = f"{call}.wxy", W_FIRST
    gpu, written = _draw(target, _material(call), fragments, scene)
    assert written.all()
    want = reference(family, dims, width, uv, Z)[..., channels]
    error = np.abs(np.asarray(gpu)[:, : len(channels)].astype(np.float64) - want)
    assert error.max() <= TOLERANCE[family], (error.max(), uv[np.argmax(error.max(axis=-1))])
