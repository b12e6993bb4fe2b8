"""Custom nodes as functions on the vulkan target (tests/custom_function_cases.py's
cases): the goldens (tests/golden/vulkan/custom_*), SPIR-V from glslang that
spirv-val accepts, and each case drawn through naga and lavapipe (wgpu)
against the float64 reference at -O and -O0. A wgpu module: run in a pytest
process of its own (Makefile)."""

from __future__ import annotations

from custom_function_cases import FunctionCases, FunctionTarget, Shaders
from test_target_vulkan import _validate, draw_vulkan, spirv_val_tool

from matc.backends.glsl.spirv import compile_spirv
from matc.driver import MaterialBuild
from matc.syntax.source import SourceMap

STAGES = {"frag": "fragment", "vert": "vertex"}  # a golden's suffix -> its stage


def _shaders(build: MaterialBuild, sources: SourceMap) -> Shaders:
    return {"frag": build.shaders.fragment, "vert": build.shaders.vertex}


def _check(shaders: Shaders) -> None:
    tool = spirv_val_tool()
    for suffix, stage in STAGES.items():
        assert _validate(tool, compile_spirv(shaders[suffix], stage)) == ""


class TestVulkanFunctions(FunctionCases):
    # the node `inverse`, named apart from GLSL's built-in inverse()
    target = FunctionTarget(
        "vulkan", "vulkan", _shaders, _check, draw_vulkan, renamed="vec3 inverse_(vec3 x) {"
    )
