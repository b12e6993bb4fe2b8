"""The vector nodes of the node library (`normalize`, `cross`, `reflect`,
`refract`): a result as wide as a vector whose every component is computed
from every component of the arguments. On the GPU (Mesa llvmpipe in CI) and in
the float64 reference, each documented edge is one draw whose whole value is
read back, every component compared (an elementwise node's harness reads one
lane per case, which would miss a component computed wrong); the target
modules (tests/test_target_*.py) run the same cases through `check_vector_edges`.
Also what check, narrow and the writers make of the shapes: a vector node is
cut, never narrowed, and cross's fixed vec3 ports promote and refuse as
documented.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np
import pytest
from gpu import KeptProgram, render
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_node_edges_gpu import focus_shaders
from test_noise import NOISES

from matc import ir
from matc.driver import analyse, compile_source
from matc.evaluate import apply
from matc.ir.nodes import BY_NAME, NODES, VECTOR, fixed, is_pure, operand_width
from matc.ir.types import type_name
from matc.syntax.source import Source

Vec = tuple[float, ...]
Args = tuple[Vec, ...]  # a value per port; a 1-tuple is a float

INF, NAN = math.inf, math.nan
R = math.sqrt(0.5)
TIR = (0.0, 0.0)  # total internal reflection: the zero vector

# node -> [(the arguments, the documented result)]
VECTOR_EDGES: dict[str, list[tuple[Args, Vec]]] = {
    "normalize": [
        (((3.0, 4.0, 0.0),), (0.6, 0.8, 0.0)),
        (((0.0, 0.0, 0.0),), (0.0, 0.0, 0.0)),  # zero length: the zero vector
        (((-0.0, 0.0, -0.0, 0.0),), (0.0, 0.0, 0.0, 0.0)),
        (((3e20, -4e20, 0.0, 0.0),), (0.6, -0.8, 0.0, 0.0)),  # the squares overflow
        (((3e-30, 4e-30),), (0.6, 0.8)),  # the squares underflow
        (((3e38, 3e38),), (R, R)),  # their sum is past the range
        (((INF, 5.0, -INF),), (R, 0.0, -R)),  # the infinite components' direction
        (((-INF, 1.0, 0.0, 0.0),), (-1.0, 0.0, 0.0, 0.0)),
        (((-2.5,),), (-1.0,)),  # of a float: its sign
        (((0.0,),), (0.0,)),
        (((INF,),), (1.0,)),
        (((-3e38,),), (-1.0,)),
    ],
    "cross": [
        (((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), (0.0, 0.0, 1.0)),
        (((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), (-3.0, 6.0, -3.0)),
        (((1.0, 0.0), (0.0, 1.0)), (0.0, 0.0, 1.0)),  # vec2s are padded with 0
        (((2.0,), (3.0,)), (0.0, 0.0, 0.0)),  # floats splat: parallel
        (((2.0,), (1.0, 2.0, 3.0)), (2.0, -4.0, 2.0)),  # s * (z - y, x - z, y - x)
        (((1e20, 0.0, 0.0), (0.0, 1e20, 0.0)), (0.0, 0.0, INF)),  # IEEE overflow
    ],
    "reflect": [
        (((1.0, -1.0), (0.0, 1.0)), (1.0, 1.0)),
        (((0.6, -0.8, 0.0), (0.0, 1.0, 0.0)), (0.6, 0.8, 0.0)),
        (((1.0, 2.0, 3.0, 4.0), (0.0, 0.0, 0.0, 0.0)), (1.0, 2.0, 3.0, 4.0)),  # no normal
        (((0.0, -1.0, 0.0), (0.0, 2.0, 0.0)), (0.0, 7.0, 0.0)),  # n is not normalised
        (((-2.0,), (1.0,)), (2.0,)),  # floats: i - 2 n i n
        (((3.0,), (0.0,)), (3.0,)),
    ],
    "refract": [
        (((0.8, -0.6), (0.0, 1.0), (1.5,)), TIR),  # k < 0
        (((0.6, -0.8), (0.0, 1.0), (1.0,)), (0.6, -0.8)),  # eta = 1: i itself
        (((0.6, -0.8), (0.0, 1.0), (0.0,)), (0.0, -1.0)),  # eta = 0: -n
        (((0.6, -0.8, 0.0), (0.0, 1.0, 0.0), (0.5,)), (0.3, -math.sqrt(0.91), 0.0)),
        (((0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 1.0, 0.0), (1.25,)), (0.0, 0.0, -1.0, 0.0)),
        (((-1.0,), (1.0,), (0.5,)), (-1.0,)),  # floats: dot(n, i) = -1, k = 1
        (((0.5,), (1.0,), (2.0,)), (0.0,)),  # k = 1 - 4 * 0.75 < 0
    ],
    "rgbtohsv": [
        (((1.0, 0.0, 0.0),), (0.0, 1.0, 1.0)),
        (((0.0, 1.0, 0.0),), (1.0 / 3.0, 1.0, 1.0)),
        (((0.0, 0.0, 1.0),), (2.0 / 3.0, 1.0, 1.0)),
        (((1.0, 0.0, 1.0),), (5.0 / 6.0, 1.0, 1.0)),
        (((2.0, 1.0, 0.0),), (1.0 / 12.0, 1.0, 2.0)),  # > 1
        (((0.5, 0.5, 0.5),), (0.0, 0.0, 0.5)),  # grey: no hue, no saturation
        (((0.0, 0.0, 0.0),), (0.0, 0.0, 0.0)),
        (((-1.0, -2.0, -3.0),), (0.0, 0.0, -1.0)),  # v <= 0: s and h are 0
        (((2.0, -1.0, 0.0),), (17.0 / 18.0, 1.5, 2.0)),  # a negative component: s > 1
        (((3e38, -3e38, 0.0),), (11.0 / 12.0, 2.0, 3e38)),  # the chroma overflows
        (((1.0, 0.0, 0.0, 0.25),), (0.0, 1.0, 1.0, 0.25)),  # alpha passes through
        (((0.5,),), (0.0,)),  # a float: grey's hue
        (((1.0, 0.5),), (1.0 / 12.0, 1.0)),  # a vec2: (1, 0.5, 0)
    ],
    "hsvtorgb": [
        (((0.0, 1.0, 1.0),), (1.0, 0.0, 0.0)),
        (((1.0 / 3.0, 1.0, 1.0),), (0.0, 1.0, 0.0)),
        (((0.5, 1.0, 0.5),), (0.0, 0.5, 0.5)),
        (((1.25, 1.0, 1.0),), (0.5, 1.0, 0.0)),  # the hue wraps
        (((-0.75, 1.0, 1.0),), (0.5, 1.0, 0.0)),
        (((0.3, 0.0, 0.7),), (0.7, 0.7, 0.7)),  # no saturation: grey
        (((0.3, -1.0, 0.7),), (0.7, 0.7, 0.7)),
        (((0.0, 2.0, 1.0),), (1.0, -1.0, -1.0)),  # s > 1: out of gamut
        (((INF, 1.0, 1.0),), (1.0, 0.0, 0.0)),  # no fraction left: hue 0
        (((-1e-9, 1.0, 1.0),), (1.0, 0.0, 0.0)),  # the fraction rounds to 1: hue 0
        (((16777216.5, 1.0, 2.0),), (2.0, 0.0, 0.0)),  # an integer: hue 0
        (((0.0, 1.0, 1.0, 0.5),), (1.0, 0.0, 0.0, 0.5)),  # alpha passes through
    ],
}
# NaN in a component (and no infinite one): NaN in every component of the reference
NAN_EDGES: list[tuple[str, Args]] = [
    ("normalize", ((NAN, 1.0, 0.0),)),
    ("normalize", ((NAN,),)),
]
# The documented result within 2^-20 of its size (at least 1): the formulas
# are a few correctly rounded operations and a square root (docs/language.md).
TOLERANCE = 2.0**-20

# The procedural noises (vector-shaped too) have their edges in tests/test_noise.py.
NOISE_NODES = {f"{family}{d}" for family in NOISES for d in ("2d", "3d")}
VECTOR_NODES = sorted(
    n.name
    for n in NODES
    if is_pure(n) and n.shape in (VECTOR, fixed(3)) and n.name not in NOISE_NODES
)


def test_the_vector_nodes_are_tested() -> None:
    assert sorted(VECTOR_EDGES) == VECTOR_NODES
    assert VECTOR_NODES == ["cross", "hsvtorgb", "normalize", "reflect", "refract", "rgbtohsv"]


def vector_material(node: str, args: Args) -> str:
    """`v = node(a, b, c)` over params as wide as the case's arguments."""
    names = "abc"[: len(args)]
    params = "".join(
        f"    param {p}: {type_name(len(a))}\n" for p, a in zip(names, args, strict=True)
    )
    call = f"{node}({', '.join(names)})"
    return f"material Vector {{\n{params}    v = {call}\n    output {{ color = 1 }}\n}}\n"


def vector_params(args: Args) -> dict[str, Vec]:
    return dict(zip("abc", args, strict=False))


def reference(node: str, args: Args) -> list[float]:
    """The reference's value of float32 arguments, rounded to float32."""
    values = [np.array([np.float32(v) for v in a], dtype=np.float64) for a in args]
    definition = BY_NAME[node]
    width = definition.shape.result(operand_width(definition.ports, [len(a) for a in args]))
    result = apply(ir.Node(node, tuple(range(len(args))), width), values)
    assert result is not None and result.shape == (width,)
    with np.errstate(over="ignore", invalid="ignore"):
        return [float(np.float32(v)) for v in result]


def close(got: float, want: float) -> bool:
    if math.isinf(want):
        return got == want
    return abs(got - want) <= TOLERANCE * max(1.0, abs(want))


# (the material's text, its params) -> the binding v's first four components on a target
Run = Callable[[str, dict[str, Vec]], Sequence[float]]


def check_vector_edges(node: str, run: Run) -> list[float]:
    """VECTOR_EDGES[node] on a target, every component of each case, and in the
    reference; the worst error against the documented result, per case."""
    errors = []
    for args, want in VECTOR_EDGES[node]:
        got = list(run(vector_material(node, args), vector_params(args)))[: len(want)]
        for result in (got, reference(node, args)):
            assert len(result) == len(want)
            assert all(close(g, w) for g, w in zip(result, want, strict=True)), (
                f"{node}{args}: got {result}, want {want}"
            )
        errors.append(
            max(0.0 if math.isinf(w) else abs(g - w) for g, w in zip(got, want, strict=True))
        )
    return errors


@pytest.mark.parametrize("node", sorted(VECTOR_EDGES))
def test_vector_edges_on_gpu_and_reference(node: str, gl: Any) -> None:
    def run(text: str, params: dict[str, Vec]) -> list[float]:
        return [float(v) for v in render(gl, focus_shaders(text), params)[0, 0]]

    check_vector_edges(node, run)


@pytest.mark.parametrize(("node", "args"), NAN_EDGES)
def test_nan_edges_in_the_reference(node: str, args: Args) -> None:
    assert all(math.isnan(v) for v in reference(node, args))


def _lean(text: str) -> ir.Material:
    result = compile_source(Source("m.mat", text))
    assert result.ok, result.diagnostics
    (built,) = result.builds
    return built.material.ir


def test_a_vector_node_is_cut_not_narrowed() -> None:
    """normalize(v).x reads every component of v: the node stays a vec3, cut after."""
    text = "material M {\n    param v: vec3\n    output { color = normalize(v).x }\n}\n"
    nodes = _lean(text).nodes
    normalize = next(n for n in nodes if n.op == "normalize")
    assert normalize.width == 3 and nodes[normalize.args[0]].width == 3


def test_cross_takes_vec3s() -> None:
    """A float splats, a vec2 pads with 0, a vec4 is E022 (narrowing is never implicit)."""
    ok = "material M {\n    param a: vec2\n    output { color = cross(a, 2) }\n}\n"
    assert not analyse(Source("m.mat", ok)).has_errors
    wide = "material M {\n    param a: vec4\n    output { color = cross(a, a) }\n}\n"
    codes = [d.code for d in analyse(Source("m.mat", wide)).diagnostics]
    assert codes == ["E022"]


def test_refract_takes_a_float_eta() -> None:
    wide = "material M {\n    param a: vec3\n    output { color = refract(a, a, a) }\n}\n"
    codes = [d.code for d in analyse(Source("m.mat", wide)).diagnostics]
    assert codes == ["E022"]


# ---- random inputs: every component against the reference ----

COMPONENT = st.floats(-1e3, 1e3, width=32)
VEC3 = st.tuples(COMPONENT, COMPONENT, COMPONENT)


def _unit(v: Vec) -> Vec:
    size = math.sqrt(sum(c * c for c in v))
    return tuple(c / size for c in v) if size > 1e-3 else (0.0, 0.0, 1.0)


def _size(v: Vec) -> float:
    return math.sqrt(sum(c * c for c in v))


def random_bound(node: str, args: Args) -> float | None:
    """The allowed error per component of a random case (docs/language.md's
    table); None where the case is too near refract's k = 0, where the square
    root magnifies any rounding (and the result jumps to 0 past it)."""
    if node == "normalize":
        return TOLERANCE
    size = max(1.0, *(abs(c) for c in args[0]))
    if node == "rgbtohsv":  # the chroma's ratios: a division and a few differences
        return 2.0**-18 * size
    if node == "hsvtorgb":  # v (1 - s f): the hue's fraction and two products round
        return 2.0**-17 * size * (1.0 + abs(args[0][1]))
    if node == "cross":  # each component a difference of two products
        return 2.0**-21 * _size(args[0]) * _size(args[1])
    i, n = args[0], args[1]
    if node == "reflect":  # i - 2 dot(n, i) n: cancels where i and the change are alike
        return 2.0**-20 * _size(i) * (1.0 + 2.0 * _size(n) ** 2)
    eta = args[2][0]
    d = sum(a * b for a, b in zip(n, i, strict=True))
    k = 1.0 - eta * eta * (1.0 - d * d)
    return None if abs(k) < 1e-2 else 2.0**-16


@st.composite
def random_case(draw: st.DrawFn, node: str) -> Args:
    if node == "normalize":
        return (draw(VEC3),)
    if node == "rgbtohsv":
        colour = st.floats(-2.0, 3.0, width=32)
        return (draw(st.tuples(colour, colour, colour)),)
    if node == "hsvtorgb":
        hue, s, v = (
            st.floats(lo, hi, width=32) for lo, hi in ((-3.0, 3.0), (0.0, 1.5), (-1.0, 3.0))
        )
        return ((draw(hue), draw(s), draw(v)),)
    if node in ("cross", "reflect"):
        return (draw(VEC3), draw(VEC3))
    eta = draw(st.floats(0.25, 2.5, width=32))
    return (_unit(draw(VEC3)), _unit(draw(VEC3)), (eta,))


RANDOM = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@pytest.fixture(scope="module")
def programs(gl: Any) -> Iterator[Callable[[str], KeptProgram]]:
    """Each material text's program, validated and linked at its first use:
    a node's random cases are one text (params of fixed widths), so the
    examples differ in uniforms only."""
    kept: dict[str, KeptProgram] = {}

    def program(text: str) -> KeptProgram:
        if text not in kept:
            kept[text] = KeptProgram(gl, focus_shaders(text))
        return kept[text]

    yield program
    for each in kept.values():
        each.release()


@pytest.mark.parametrize("node", sorted(VECTOR_EDGES))
@RANDOM
@given(data=st.data())
def test_vector_nodes_match_the_reference_on_random_inputs(
    node: str, data: st.DataObject, programs: Callable[[str], KeptProgram]
) -> None:
    args = data.draw(random_case(node))
    bound = random_bound(node, args)
    if bound is None:
        return
    image = programs(vector_material(node, args)).draw(vector_params(args))
    got = [float(v) for v in image[0, 0]]
    want = reference(node, args)
    errors = [abs(g - w) for g, w in zip(got, want, strict=False)]
    assert max(errors) <= bound, f"{node}{args}: GPU {got[: len(want)]}, reference {want}"
