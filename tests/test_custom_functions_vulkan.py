"""Custom nodes as functions on the vulkan target (tests/test_custom_functions.py's
cases): the goldens (tests/golden/vulkan/custom_*), SPIR-V from glslang that
spirv-val accepts, and each case drawn through naga and lavapipe (wgpu)
against the float64 reference at -O and -O0. A wgpu module: run in a pytest
process of its own (Makefile)."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest
from conftest import GOLDEN
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import CustomProgram, custom_programs
from test_custom_functions import (
    CASES,
    build_case,
    check_case_against_reference,
    check_golden,
    check_random_program,
)
from test_target_vulkan import _validate, run_fragments_vulkan

from matc.backends.glsl.spirv import compile_spirv


@pytest.fixture(scope="module")
def spirv_val() -> str:
    tool = shutil.which("spirv-val")
    assert tool, "spirv-val is missing: run scripts/setup.sh (Debian package spirv-tools)"
    return tool


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden_and_valid(case: str, tmp_path: Path, spirv_val: str, update_golden: bool) -> None:
    shaders = build_case(tmp_path, case, "vulkan").shaders
    for stage, text in (("frag", shaders.fragment), ("vert", shaders.vertex)):
        check_golden(GOLDEN / "vulkan" / f"custom_{case}.{stage}", text, update_golden)
    assert _validate(spirv_val, compile_spirv(shaders.fragment, "fragment")) == ""
    assert _validate(spirv_val, compile_spirv(shaders.vertex, "vertex")) == ""


@pytest.mark.parametrize("case", sorted(CASES))
def test_matches_the_reference(case: str, tmp_path: Path) -> None:
    def run(build: Any, fragments: Any, scene: Any) -> Any:
        return run_fragments_vulkan(build.shaders, fragments, scene)

    check_case_against_reference(case, run, "vulkan", tmp_path)


def _run(build: Any, fragments: Any, scene: Any) -> Any:
    return run_fragments_vulkan(build.shaders, fragments, scene)


@settings(
    max_examples=10, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(program=custom_programs(), libraries=st.booleans())
def test_random_programs_draw_the_reference_with_their_functions(
    program: CustomProgram, libraries: bool
) -> None:
    """test_custom_functions' property on the vulkan target."""
    check_random_program(program, libraries, _run, "vulkan")
