"""Custom nodes as functions on the hlsl target (tests/test_custom_functions.py's
cases): the goldens (tests/golden/hlsl/custom_*), accepted by glslang's HLSL
front end (and its SPIR-V by spirv-val), and each case drawn through wgpu on
lavapipe against the float64 reference at -O and -O0. A wgpu module: run in a
pytest process of its own (Makefile)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import GOLDEN
from gpu_target_cases import build_drawer
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import CustomProgram, custom_programs
from test_custom_functions import (
    CASES,
    CLASHES,
    check_case_against_reference,
    check_golden,
    check_random_program,
    compile_case,
    compile_case_text,
)
from test_target_hlsl import HLSL

from matc import __version__


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden_and_valid(case: str, tmp_path: Path, update_golden: bool) -> None:
    build, sources = compile_case(tmp_path, case)
    text = HLSL.generate(build.material, sources, __version__).text
    check_golden(GOLDEN / "hlsl" / f"custom_{case}.hlsl", text, update_golden)
    assert HLSL.problems(text) == []
    HLSL.check_golden(text)


@pytest.mark.parametrize("case", sorted(CASES))
def test_matches_the_reference(case: str, tmp_path: Path) -> None:
    check_case_against_reference(case, build_drawer(HLSL), "hlsl", tmp_path)


@settings(
    max_examples=10, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(program=custom_programs(), libraries=st.booleans())
def test_random_programs_draw_the_reference_with_their_functions(
    program: CustomProgram, libraries: bool
) -> None:
    """test_custom_functions' property on the hlsl target."""
    check_random_program(program, libraries, build_drawer(HLSL), "hlsl")


def test_functions_are_named_apart_from_reserved_words_and_bindings() -> None:
    build, sources = compile_case_text(CLASHES)
    text = HLSL.generate(build.material, sources).text
    assert HLSL.problems(text) == []
