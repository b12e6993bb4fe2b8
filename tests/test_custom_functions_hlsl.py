"""Custom nodes as functions on the hlsl target (tests/custom_function_cases.py's
cases): the goldens (tests/golden/hlsl/custom_*), accepted by glslang's HLSL
front end (and its SPIR-V by spirv-val), and each case drawn through wgpu on
lavapipe against the float64 reference at -O and -O0. A wgpu module: run in a
pytest process of its own (Makefile)."""

from __future__ import annotations

from custom_function_cases import FunctionCases, one_file
from test_target_hlsl import HLSL


class TestHlslFunctions(FunctionCases):
    # the binding `inverse`, named apart from the node it calls
    target = one_file(HLSL, renamed="float3 inverse_2 = inverse(c1) + inverse(c2);")
