"""The custom-function tests every wgpu target passes (tests/test_custom_functions.py's
cases), written once.

A target's module (tests/test_custom_functions_<target>.py) subclasses
`FunctionCases` with its `FunctionTarget`: how it writes a case's shaders,
what its tools accept and how it draws a build; pytest collects the subclass
there, and each target's module runs in a process of its own (Makefile
WGPU_TESTS), as tests/gpu_target_cases.py's. What the cases hold: each case's
shaders match their goldens (tests/golden/<target>/custom_*, `pytest
--update-golden` rewrites them) and the target's tools accept them; each case,
and random custom programs, draw the float64 reference at -O and -O0 with
their functions; nodes named as the target's reserved words, and bindings
named as the nodes they call, are named apart.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import pytest
from conftest import GOLDEN
from gpu_target_cases import GpuTarget, build_drawer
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

from matc import __version__
from matc.driver import MaterialBuild
from matc.syntax.source import SourceMap

# the shaders of a build: the golden file's suffix (its ending after the dot) -> text
Shaders = dict[str, str]


@dataclass(frozen=True)
class FunctionTarget:
    """What the shared cases need to know of a target."""

    name: str  # as check_material and tests/golden/<name> spell it
    compiled_for: str  # the CompileOptions target a case is compiled for
    shaders: Callable[[MaterialBuild, SourceMap], Shaders]  # a build's, as the goldens hold them
    check: Callable[[Shaders], None]  # asserts that the target's tools accept the shaders
    draw: Callable[..., Any]  # (build, fragments, scene) -> (RGBA, written), for check_material
    renamed: str  # in CLASHES' shaders: a function or a local named apart


def one_file(target: GpuTarget, renamed: str) -> FunctionTarget:
    """A one-file target (wgsl, hlsl): its writer over the glsl400 build's lean IR."""

    def shaders(build: MaterialBuild, sources: SourceMap) -> Shaders:
        text = target.generate(build.material, sources, __version__).text
        return {target.extension.removeprefix("."): text}

    def check(shaders: Shaders) -> None:
        (text,) = shaders.values()
        assert target.problems(text) == []
        target.check_golden(text)

    return FunctionTarget(target.name, "glsl400", shaders, check, build_drawer(target), renamed)


class FunctionCases:
    """The shared tests; a subclass names its target."""

    target: ClassVar[FunctionTarget]

    @pytest.mark.parametrize("case", sorted(CASES))
    def test_golden_and_valid(self, case: str, tmp_path: Path, update_golden: bool) -> None:
        build, sources = compile_case(tmp_path, case, self.target.compiled_for)
        shaders = self.target.shaders(build, sources)
        for suffix, text in shaders.items():
            golden = GOLDEN / self.target.name / f"custom_{case}.{suffix}"
            check_golden(golden, text, update_golden)
        self.target.check(shaders)

    @pytest.mark.parametrize("case", sorted(CASES))
    def test_matches_the_reference(self, case: str, tmp_path: Path) -> None:
        check_case_against_reference(case, self.target.draw, self.target.name, tmp_path)

    @settings(
        max_examples=10,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(program=custom_programs(), libraries=st.booleans())
    def test_random_programs_draw_the_reference_with_their_functions(
        self, program: CustomProgram, libraries: bool
    ) -> None:
        """test_custom_functions' property on the target."""
        check_random_program(program, libraries, self.target.draw, self.target.name)

    def test_functions_are_named_apart_from_reserved_words_and_bindings(self) -> None:
        build, sources = compile_case_text(CLASHES, self.target.compiled_for)
        shaders = self.target.shaders(build, sources)
        assert any(self.target.renamed in text for text in shaders.values())
        self.target.check(shaders)
