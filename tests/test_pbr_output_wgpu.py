"""pbr's output stage on the wgpu targets (WGSL, HLSL through glslang's SPIR-V,
vulkan's GLSL 4.50 through glslang) against the float64 reference: the cases of
tests/test_pbr_output.py (every option, HDR 0..4, the darks, 0, 1, 1e6,
infinite, negative and NaN inputs). Runs in a process of its own, as the
Makefile's WGPU_TESTS do (wgpu and moderngl's EGL do not share one).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from fragment_harness import report_error
from test_pbr_gpu import TOLERANCE
from test_pbr_output import CASES, OPTIONS, stage_build, stage_fragments
from test_target_hlsl import HLSL
from test_target_vulkan import run_fragments_vulkan
from test_target_wgsl import WGSL

from matc.reference import Fragments, Scene, shade
from matc.syntax.source import Source

Draw = Callable[[str, Fragments, Scene], tuple[np.ndarray, np.ndarray]]


def _generated(target: Any) -> Draw:
    def draw(options: str, fragments: Fragments, scene: Scene) -> Any:
        shader = target.generate(stage_build(options).material, Source("m.mat", ""))
        return target.draw(shader, fragments, scene)

    return draw


def _vulkan(options: str, fragments: Fragments, scene: Scene) -> Any:
    return run_fragments_vulkan(stage_build(options, "vulkan").shaders, fragments, scene)


DRAWS: dict[str, Draw] = {"wgsl": _generated(WGSL), "hlsl": _generated(HLSL), "vulkan": _vulkan}


def four_lights(fragments: Fragments) -> Fragments:
    """The vulkan harness draws once per light direction: four of them, over all."""
    lights = np.resize(fragments.light_dir[:4], fragments.light_dir.shape)
    return replace(fragments, light_dir=lights)


@pytest.mark.parametrize("label", CASES)
@pytest.mark.parametrize("options", OPTIONS)
@pytest.mark.parametrize("target", sorted(DRAWS))
def test_target_draws_the_reference(target: str, options: str, label: str) -> None:
    build = stage_build(options)
    fragments = four_lights(stage_fragments(label))
    scene = Scene(params=CASES[label])
    gpu, written = DRAWS[target](options, fragments, scene)
    ref, _ = shade(build.material, fragments, scene)
    assert written.all()
    assert np.isfinite(gpu).all() and (gpu >= 0.0).all() and (gpu <= 1.0).all()
    error = report_error(gpu, ref)["max_all"]
    assert error <= TOLERANCE, f"{target}, {options}, {label}: {error:.3g}"
