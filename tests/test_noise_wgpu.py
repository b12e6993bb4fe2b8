"""The procedural noises on the wgpu targets (WGSL through naga, HLSL through
glslang's SPIR-V, vulkan's GLSL 4.50 through glslang; lavapipe draws) against
the float64 reference, at the points and tolerances of tests/test_noise.py:
ordinary points over many cells and the edge coordinates (NaN, ±inf, 1e30,
-3e38, 2^23). Cell noise, the hash's top 24 bits, must be exact, and WGSL's
u32 and HLSL's uint lookup3 equal numpy's in every bit. Runs in a process of its own, as the
Makefile's WGPU_TESTS do."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from gpu_target_cases import focus
from hlsl_fragment_harness import hlsl_spirv
from test_noise import (
    CASES,
    HASH_GRIDS,
    TOLERANCE,
    _call,
    _case_id,
    _material,
    _points,
    _width,
    reference,
)
from test_target_hlsl import HLSL
from test_target_vulkan import run_fragments_vulkan
from test_target_wgsl import WGSL
from wgpu_harness import render_spirv, render_wgsl

from matc.backends.helpers import HelperUses
from matc.backends.hlsl import noise as hlsl_noise
from matc.backends.hlsl.helpers import signature as hlsl_signature
from matc.backends.wgsl import noise as wgsl_noise
from matc.backends.wgsl.helpers import signature
from matc.driver import analyse, preview_shaders
from matc.ir import noise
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


# ---- WGSL's u32 lookup3 against numpy's, bit for bit ----

HASH_SIDE = 64


def _wgsl_hash_module(origin: tuple[int, int, int], stride: int) -> str:
    uses = HelperUses()
    for helper in (wgsl_noise.HASH2, wgsl_noise.HASH3):
        uses.use(helper, 1)
    helpers = [
        line
        for helper, width in uses.ordered()
        for line in (signature(helper, width), f"    {helper.body(width)}", "}")
    ]
    x, y, z = origin
    return "\n".join(
        [
            *helpers,
            "@vertex fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {",
            "    var corners = array(vec2f(-1.0, -3.0), vec2f(3.0, 1.0), vec2f(-1.0, 1.0));",
            "    return vec4f(corners[i], 0.0, 1.0);",
            "}",
            "@fragment fn fs_main(@builtin(position) at: vec4f) -> @location(0) vec4f {",
            "    let pixel = vec2i(at.xy);",
            f"    let cell = vec3i({x}, {y}, {z}) + vec3i(pixel, pixel.x - pixel.y) * {stride};",
            "    let h2 = matc_hash2_f32(cell.xy);",
            "    let h3 = matc_hash3_f32(cell);",
            "    let low = vec2f(f32(h2 & 0xffffu), f32(h3 & 0xffffu));",
            "    return vec4f(low.x, f32(h2 >> 16u), low.y, f32(h3 >> 16u));",
            "}",
        ]
    )


@pytest.mark.parametrize("grid", HASH_GRIDS, ids=lambda g: str(g[0]))
def test_wgsl_hash_is_numpys_bit_for_bit(grid: tuple[tuple[int, int, int], int]) -> None:
    """mx_hash_int of 2 and 3 ints in WGSL's u32 on 4096 cells: each half-word
    of every hash as numpy's (a float holds 16 bits exactly)."""
    origin, stride = grid
    image = render_wgsl(_wgsl_hash_module(origin, stride), size=(HASH_SIDE, HASH_SIDE))
    _assert_hashes(image, origin, stride)


def _assert_hashes(image: np.ndarray, origin: tuple[int, int, int], stride: int) -> None:
    """Pixel (x, y) holds hash2 and hash3 of its cell as (low, high) half-words."""
    halves = image.astype(np.uint32)
    y, x = np.mgrid[0:HASH_SIDE, 0:HASH_SIDE].astype(np.int64)
    cell = [origin[0] + x * stride, origin[1] + y * stride, origin[2] + (x - y) * stride]
    for (low, high), want in (
        ((0, 1), noise.hash_int(cell[0], cell[1])),
        ((2, 3), noise.hash_int(*cell)),
    ):
        assert np.array_equal(halves[..., low] | (halves[..., high] << 16), want)


def _hlsl_hash_source(origin: tuple[int, int, int], stride: int) -> str:
    uses = HelperUses()
    for helper in (hlsl_noise.HASH2, hlsl_noise.HASH3):
        uses.use(helper, 1)
    helpers = [
        line
        for helper, width in uses.ordered()
        for line in (hlsl_signature(helper, width), f"    {helper.body(width)}", "}")
    ]
    x, y, z = origin
    return "\n".join(
        [
            *helpers,
            "float4 vs_main(uint i : SV_VertexID) : SV_Position {",
            "    float2 corners[3] = { float2(-1.0, -3.0), float2(3.0, 1.0), float2(-1.0, 1.0) };",
            "    return float4(corners[i], 0.0, 1.0);",
            "}",
            "float4 fs_main(float4 at : SV_Position) : SV_Target {",
            "    int2 pixel = int2(at.xy);",
            f"    int3 cell = int3({x}, {y}, {z}) + int3(pixel, pixel.x - pixel.y) * {stride};",
            "    uint h2 = matc_hash2(cell.xy);",
            "    uint h3 = matc_hash3(cell);",
            "    float2 low = float2((float)(h2 & 0xffffu), (float)(h3 & 0xffffu));",
            "    return float4(low.x, (float)(h2 >> 16u), low.y, (float)(h3 >> 16u));",
            "}",
        ]
    )


@pytest.mark.parametrize("grid", HASH_GRIDS, ids=lambda g: str(g[0]))
def test_hlsl_hash_is_numpys_bit_for_bit(grid: tuple[tuple[int, int, int], int]) -> None:
    """The same in HLSL's uint (through glslang's SPIR-V)."""
    origin, stride = grid
    source = _hlsl_hash_source(origin, stride)
    vert = hlsl_spirv(source, "vs_main", "vertex")
    frag = hlsl_spirv(source, "fs_main", "fragment")
    image = render_spirv(
        vert, frag, size=(HASH_SIDE, HASH_SIDE), vertex_entry="vs_main", fragment_entry="fs_main"
    )
    _assert_hashes(image, origin, stride)
