"""Each guarded node gives its documented result at the edges, on the GPU
(Mesa llvmpipe in CI) and in the float64 reference alike; and whatever the
inputs, the final colour of a lit material is finite and in [0, 1]."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from gpu import render, render_each

from matc.backends.glsl import Shaders, generate
from matc.driver import analyse, preview_shaders
from matc.evaluate import apply
from matc.ir import Node
from matc.ir.nodes import BY_NAME
from matc.ir.types import FLOAT32_MAX, FLOAT32_MIN_NORMAL
from matc.passes import optimise
from matc.syntax.source import Source

LOG_OF_ZERO = math.log(FLOAT32_MIN_NORMAL)

# (node, arguments, the documented result)
EDGES: list[tuple[str, tuple[float, ...], float]] = [
    ("divide", (1.0, 0.0), 0.0),
    ("divide", (-1.0, -0.0), 0.0),
    ("divide", (0.0, 0.0), 0.0),
    ("divide", (6.0, -3.0), -2.0),
    ("mod", (5.0, 0.0), 0.0),
    ("mod", (-1.0, 3.0), 2.0),
    ("mod", (5.5, 2.0), 1.5),
    ("mod", (1.0, -3.0), -2.0),
    ("power", (-2.0, 3.0), 0.0),
    ("power", (-2.0, 0.0), 1.0),
    ("power", (0.0, 0.0), 1.0),
    ("power", (-0.0, -1.0), 0.0),
    ("power", (0.0, 2.0), 0.0),
    ("power", (2.0, 10.0), 1024.0),
    ("power", (0.25, 0.5), 0.5),
    ("sqrt", (-4.0,), 0.0),
    ("sqrt", (-0.0,), 0.0),
    ("sqrt", (9.0,), 3.0),
    ("log", (0.0,), LOG_OF_ZERO),
    ("log", (-1.0,), LOG_OF_ZERO),
    ("log", (-0.0,), LOG_OF_ZERO),
    ("log", (1.0,), 0.0),
    ("sign", (-0.0,), 0.0),
    ("sign", (0.0,), 0.0),
    ("sign", (-3.0,), -1.0),
    ("sign", (1e-30,), 1.0),
    ("clamp", (0.5, 1.0, 0.0), 0.0),  # min > max: max
    ("clamp", (2.0, 0.0, 1.0), 1.0),
    ("clamp", (-2.0, 0.0, 1.0), 0.0),
    ("lerp", (0.0, 10.0, 1.5), 15.0),  # t outside [0, 1] extrapolates
    ("lerp", (0.0, 10.0, -0.5), -5.0),
    ("abs", (-0.0,), 0.0),
    ("abs", (-2.5,), 2.5),
    ("fract", (2.75,), 0.75),
    ("fract", (-0.25,), 0.75),
    ("fract", (-1e-30,), 1.0),  # 1 - 1e-30 rounds to 1
    ("fract", (8388607.5,), 0.5),  # the largest 32-bit floats with a fraction
    ("fract", (8388608.0,), 0.0),
    ("fract", (-1e30,), 0.0),
    ("fract", (math.inf,), 0.0),
    ("fract", (-math.inf,), 0.0),
    ("min", (-0.0, 1.0), 0.0),
    ("max", (3.0, -1e30), 3.0),
    ("negate", (0.0,), 0.0),
    ("add", (1e30, 1e30), 2e30),
    ("subtract", (1.0, 3.0), -2.0),
    ("multiply", (1e30, 1e30), math.inf),  # overflow is IEEE's
    ("floor", (-0.5,), -1.0),
    ("floor", (2.0,), 2.0),
    ("floor", (-math.inf,), -math.inf),
    ("floor", (8388609.0,), 8388609.0),  # past 2^23: already an integer
    ("ceil", (0.25,), 1.0),
    ("ceil", (-1.5,), -1.0),
    ("ceil", (math.inf,), math.inf),
    ("trunc", (-1.75,), -1.0),
    ("trunc", (1.75,), 1.0),
    ("trunc", (-math.inf,), -math.inf),
    ("round", (0.5,), 0.0),  # halfway cases to the even integer
    ("round", (1.5,), 2.0),
    ("round", (2.5,), 2.0),
    ("round", (-0.5,), 0.0),
    ("round", (-2.5,), -2.0),
    ("round", (0.49999997,), 0.0),  # floor(x + 0.5) would give 1
    ("round", (8388609.0,), 8388609.0),  # and 8388610 here
    ("round", (math.inf,), math.inf),
    ("step", (1.0, 1.0), 1.0),  # at the edge: past it
    ("step", (1.0, 0.99999994), 0.0),
    ("step", (-0.0, 0.0), 1.0),
    ("step", (math.nan, 1.0), 0.0),  # a comparison with NaN is false
    ("step", (0.0, math.nan), 0.0),
    ("step", (-math.inf, -3e38), 1.0),
    ("exp", (0.0,), 1.0),
    ("exp", (89.0,), math.inf),  # past the float32 range
    ("exp", (-math.inf,), 0.0),
    ("exp", (-200.0,), 0.0),
    ("exp2", (10.0,), 1024.0),
    ("exp2", (128.0,), math.inf),
    ("exp2", (-math.inf,), 0.0),
    ("exp2", (-126.0,), FLOAT32_MIN_NORMAL),
    ("log2", (0.0,), -126.0),
    ("log2", (-1.0,), -126.0),
    ("log2", (-0.0,), -126.0),
    ("log2", (8.0,), 3.0),
    ("asin", (2.0,), math.pi / 2),  # clamped to [-1, 1]
    ("asin", (-1e30,), -math.pi / 2),
    ("asin", (-math.inf,), -math.pi / 2),
    ("asin", (0.0,), 0.0),
    ("acos", (2.0,), 0.0),
    ("acos", (-2.0,), math.pi),
    ("acos", (math.inf,), 0.0),
    ("acos", (1.0,), 0.0),
    ("atan2", (0.0, 0.0), 0.0),  # GLSL leaves it undefined (llvmpipe: 3π/4)
    ("atan2", (-0.0, 0.0), 0.0),
    ("atan2", (0.0, -0.0), 0.0),
    ("atan2", (-0.0, -0.0), 0.0),
    ("atan2", (math.inf, math.inf), math.pi / 4),  # IEEE's angles at infinity
    ("atan2", (-math.inf, math.inf), -math.pi / 4),
    ("atan2", (math.inf, -math.inf), 0.75 * math.pi),
    ("atan2", (math.inf, 3e38), math.pi / 2),
    ("atan2", (1.0, math.inf), 0.0),
    ("atan2", (-1.0, 0.0), -math.pi / 2),
    ("atan2", (1e30, 1e-30), math.pi / 2),
    ("atan2", (3e38, 3e38), math.pi / 4),
    ("sin", (0.0,), 0.0),
    ("sin", (math.pi / 2,), 1.0),
    ("cos", (0.0,), 1.0),
    ("cos", (math.pi,), -1.0),
    ("tan", (0.0,), 0.0),
    ("tan", (math.pi / 4,), 1.0),
    ("smoothstep", (0.0, 1.0, 0.25), 0.15625),
    ("smoothstep", (1.0, 0.0, 0.25), 0.84375),  # reversed edges: GLSL leaves them undefined
    ("smoothstep", (1.0, 0.0, 2.0), 0.0),
    ("smoothstep", (0.5, 0.5, 0.7), 0.0),  # equal edges: 0
    ("smoothstep", (0.5, 0.5, 0.2), 0.0),
    ("smoothstep", (-3e38, 3e38, 0.0), 0.5),  # edge1 - edge0 overflows float32
    ("smoothstep", (3e38, -3e38, 1e38), 7.0 / 27.0),
    ("smoothstep", (-3e38, -3e38, 3e38), 0.0),  # x - edge0 overflows, the edges are equal
    ("smoothstep", (-FLOAT32_MAX, FLOAT32_MAX, FLOAT32_MAX), 1.0),
    ("smoothstep", (0.0, 1.0, math.inf), 1.0),
    ("smoothstep", (0.0, 1.0, -math.inf), 0.0),
    ("smoothstep", (0.0, math.inf, 5.0), 0.0),
    ("ifgreater", (1.0, 0.0, 2.0, 3.0), 2.0),
    ("ifgreater", (0.0, 0.0, 2.0, 3.0), 3.0),  # not greater: in2
    ("ifgreater", (math.nan, 0.0, 2.0, 3.0), 3.0),  # a comparison with NaN is false
    ("ifgreater", (1.0, 0.0, 2.0, math.inf), 2.0),  # the branch not picked: never a blend
    ("ifgreater", (-0.0, 0.0, 2.0, 3.0), 3.0),
    ("ifgreater", (math.inf, 3e38, -math.inf, 3.0), -math.inf),
    ("ifgreater", (0.0, math.nan, 2.0, 3.0), 3.0),
    ("ifgreatereq", (0.0, 0.0, 2.0, 3.0), 2.0),  # equal: in1
    ("ifgreatereq", (-0.0, 0.0, 2.0, 3.0), 2.0),
    ("ifgreatereq", (-1.0, 0.0, 2.0, 3.0), 3.0),
    ("ifgreatereq", (math.nan, math.nan, 2.0, 3.0), 3.0),
    ("ifgreatereq", (-math.inf, 3e38, math.nan, 1e30), 1e30),
    ("ifequal", (0.0, -0.0, 2.0, 3.0), 2.0),  # 0 equals -0
    ("ifequal", (1.0, 1.0000001, 2.0, 3.0), 3.0),
    ("ifequal", (math.nan, math.nan, 2.0, 3.0), 3.0),  # NaN equals nothing
    ("ifequal", (math.inf, math.inf, 2.0, math.nan), 2.0),
    ("select", (1.0, 2.0, 3.0), 2.0),
    ("select", (0.5, 2.0, 3.0), 3.0),  # exactly one half: b
    ("select", (0.50000006, 2.0, 3.0), 2.0),
    ("select", (math.nan, 2.0, 3.0), 3.0),  # the comparison is false
    ("select", (1.0, -5.0, math.inf), -5.0),  # lerp(-5, inf, 0) would be NaN
    ("select", (-math.inf, math.inf, -3e38), -3e38),
]


# Relative tolerances where GPUs approximate (docs/language.md's table says why):
# pow and log, and the trigonometry, held to 2^-11 as Vulkan holds sin and cos.
EDGE_TOLERANCE = {"power": 2e-5, "log": 2e-5, **dict.fromkeys(("sin", "cos", "tan"), 2.0**-11)}
EDGE_TOLERANCE |= dict.fromkeys(("asin", "acos", "atan2"), 2.0**-11)


def _node_material(node: str, type_name: str) -> str:
    arity = len(BY_NAME[node].ports)
    params = "\n".join(f"    param {p}: {type_name}" for p in "abcd"[:arity])
    call = f"{node}({', '.join('abcd'[:arity])})"
    return f"material Edge {{\n{params}\n    v = {call}\n    output {{ color = 1 }}\n}}\n"


def focus_shaders(text: str) -> Shaders:
    """Shaders that write binding `v` of the material in `text`: all of its
    components, unclamped (the edge modules read every one back)."""
    analysis = analyse(Source("edge.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    shaders = preview_shaders(typed, "v", analysis.source)
    assert shaders is not None
    return shaders


def _close(got: float, want: float, relative: float) -> bool:
    if math.isinf(want):
        return got == want
    return abs(got - want) <= relative * max(1.0, abs(want))


@pytest.mark.parametrize("node", sorted({case[0] for case in EDGES}))
def test_edges_on_gpu_and_reference(node: str, gl: Any) -> None:
    cases = [(args, want) for name, args, want in EDGES if name == node]
    tolerance = EDGE_TOLERANCE.get(node, 1e-6)
    scalar = focus_shaders(_node_material(node, "float"))
    vector = focus_shaders(_node_material(node, "vec4"))
    four = []  # the vec4 shader's uniforms: four cases a draw, one in each lane
    for start in range(0, len(cases), 4):
        columns = list(zip(*[args for args, _ in cases[start : start + 4]], strict=True))
        four.append(
            {
                p: tuple(col) + (0.0,) * (4 - len(col))
                for p, col in zip("abcd", columns, strict=False)
            }
        )
    lanes = [float(v) for image in render_each(gl, vector, four) for v in image[0, 0]]
    one = [dict(zip("abcd", args, strict=False)) for args, _ in cases]
    singles = [float(image[0, 0, 0]) for image in render_each(gl, scalar, one)]
    for case, (args, want) in enumerate(cases):
        for got in (lanes[case], singles[case], apply_reference(node, args)):
            assert _close(got, want, tolerance), f"{node}{args}: got {got}, want {want}"


def apply_reference(node: str, args: tuple[float, ...]) -> float:
    values = [np.array([np.float32(a)], dtype=np.float64) for a in args]
    result = apply(Node(node, tuple(range(len(args))), 1), values)
    assert result is not None
    with np.errstate(over="ignore"):  # an overflow to inf is the documented result
        return float(np.float32(result[0]))


LIT = """
material Extreme {
    param color: vec4 = vec4(1)
    param spec: vec3 = vec3(1)
    param shine: float = 32
    param bump: vec3 = vec3(0.5, 0.5, 1)
    output {
        color = color * color
        specular = spec
        shininess = shine
        normal = bump
    }
}
"""

EXTREMES = [
    {"color": (1e30, -1e30, 0.0, 1.0)},  # squares overflow to inf
    {"shine": 0.0},
    {"shine": 1.0},
    {"shine": 1e4},
    {"shine": -5.0},
    {"bump": (0.5, 0.5, 0.5)},  # a zero-length normal texel
    {"bump": (7.0, -3.0, 100.0)},  # far from unit
    {"LightDirStatic": (0.0, 0.0, 0.0)},  # no light direction
    {"LightDirStatic": (1.0, 0.0, 0.0)},  # grazing
    {"LightDirStatic": (0.0, 0.0, -1.0)},  # from behind
    {"LightColor": (1e38, 1e38, 1e38), "LightDiffuseIntensity": 1e38},
    {"spec": (1e30, 0.0, -1e30), "shine": 1e-30},
]


@pytest.mark.parametrize("uniforms", EXTREMES, ids=lambda u: ",".join(u))
def test_final_colour_is_always_finite(uniforms: dict[str, Any], gl: Any) -> None:
    analysis = analyse(Source("extreme.mat", LIT))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    shaders = generate(optimise(typed), analysis.source)
    image = render(gl, shaders, uniforms, size=(8, 8))
    assert np.isfinite(image).all()
    assert (image >= 0.0).all() and (image <= 1.0).all()
