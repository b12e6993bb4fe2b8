"""Custom nodes as functions on the wgsl target (tests/custom_function_cases.py's
cases): the goldens (tests/golden/wgsl/custom_*), valid for naga (inside
wgpu), and each case drawn on lavapipe against the float64 reference at -O
and -O0. A wgpu module: run in a pytest process of its own (Makefile)."""

from __future__ import annotations

from custom_function_cases import FunctionCases, one_file
from test_target_wgsl import WGSL


class TestWgslFunctions(FunctionCases):
    # the node `uniforms`, named apart from the module's uniform block
    target = one_file(WGSL, renamed="fn uniforms_(x: vec3f) -> vec3f {")
