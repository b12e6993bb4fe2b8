"""The reductions of the node library (`dot`, `length`), on the GPU (Mesa
llvmpipe in CI) against the float64 reference: the documented edges, a
property over extreme vec4 inputs, promotion, and what the checker, folder and
narrowing make of a node whose result is a float computed from every component.

The elementwise nodes run a case per lane (tests/test_node_edges_property.py);
a reduction reads every lane, so here four cases are four nodes of one shader:
`v = vec4(dot(a0, b0), ..., dot(a3, b3))` (`lanes_material`). The target
modules (tests/test_target_*.py) run the same materials and LENGTH_EDGES.

The tolerance of dot is 2^-21 of the sum of the products' sizes: the products
cancel, and a GPU may sum them in any order or fuse a multiply and an add.
Where the positive or the negative products' sizes add up past the float
range (or a product is infinite), a partial sum may overflow and the order
decides between ±inf, NaN and a finite value, so anything is accepted there;
elsewhere the GPU's value is finite. The final colour is finite either way.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np
import pytest
from gpu import IDENTITY, QUAD, render
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from shader_tools import glslang_errors

from matc import ir
from matc.backends.glsl import generate
from matc.driver import analyse, compile_source, preview_shaders
from matc.evaluate import apply, constant_values
from matc.ir.nodes import BY_NAME, NODES, REDUCTION, is_pure
from matc.ir.types import FLOAT32_MAX, FLOAT32_MIN_NORMAL, type_name
from matc.passes import optimise
from matc.syntax.source import Source

TINY = FLOAT32_MIN_NORMAL
Vec = tuple[float, ...]
Case = tuple[Vec, Vec]
Lane = tuple[Vec, ...]  # one case of a reduction: a value per port

REDUCTIONS = sorted(n.name for n in NODES if is_pure(n) and n.shape is REDUCTION)

# (a, b, the documented dot(a, b)), as vec4s
EDGES: list[tuple[Vec, Vec, float]] = [
    ((1.0, 2.0, 3.0, 0.0), (4.0, 5.0, 6.0, 0.0), 32.0),
    ((1.0, 2.0, 3.0, 4.0), (1.0, 1.0, 1.0, 1.0), 10.0),
    ((3e38, 3e38, 0.0, 0.0), (1.0, -1.0, 0.0, 0.0), 0.0),  # large, in range, exact
    ((1e20, 1e20, 1e20, 0.0), (1e20, 1e20, 1e20, 0.0), math.inf),  # the products overflow
    ((2e19, 0.0, 0.0, 0.0), (-2e19, 0.0, 0.0, 0.0), -math.inf),  # 4e38 is past the range
    ((2e38, 2e38, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0), math.inf),  # the sum overflows
    ((-0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), 0.0),
]
# (a, b): inf * 0, and products that overflow with opposite signs: NaN in the
# reference (IEEE); the final colour maps it to 0.
NAN_EDGES: list[tuple[Vec, Vec]] = [
    ((math.inf, 1.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0)),
    ((2e19, 2e19, 0.0, 0.0), (2e19, -2e19, 0.0, 0.0)),
]

# (x, the documented length(x)); a 1-tuple is a float, whose length is its size
LENGTH_EDGES: list[tuple[Vec, float]] = [
    ((0.0, 0.0, 0.0, 0.0), 0.0),
    ((-0.0, 0.0, -0.0, 0.0), 0.0),
    ((3.0, -4.0, 0.0, 0.0), 5.0),  # negative components
    ((-2.0, -2.0, -2.0, -2.0), 4.0),
    ((3e20, -4e20, 0.0, 0.0), 5e20),  # the squares overflow, the length does not
    ((-3e38, 0.0, 0.0, 0.0), 3e38),  # huge
    ((3e-30, 4e-30, 0.0, 0.0), 5e-30),  # the squares underflow, the length does not
    ((3e38, -3e38, 0.0, 0.0), math.inf),  # the length is past the range
    ((-math.inf, 1.0, 0.0, 0.0), math.inf),
    ((-3.0,), 3.0),
    ((-0.0,), 0.0),
    ((-3e38,), 3e38),
    ((-math.inf,), math.inf),
]
# (a, b, the documented distance(a, b)); 1-tuples are floats
DISTANCE_EDGES: list[tuple[Vec, Vec, float]] = [
    ((0.0, 0.0, 0.0, 0.0), (3.0, 4.0, 0.0, 0.0), 5.0),
    ((1.0, 2.0, 3.0, 4.0), (1.0, 2.0, 3.0, 4.0), 0.0),
    ((3e20, 0.0, 0.0, 0.0), (0.0, -4e20, 0.0, 0.0), 5e20),  # the squares overflow
    ((1e-30, 0.0, 0.0, 0.0), (-2e-30, 4e-30, 0.0, 0.0), 5e-30),  # the squares underflow
    ((3e38, 0.0, 0.0, 0.0), (-3e38, 0.0, 0.0, 0.0), math.inf),  # the difference is past the range
    ((-math.inf, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), math.inf),
    ((2.0,), (-3.0,), 5.0),
    ((-0.0,), (0.0,), 0.0),
    ((3e38,), (-3e38,), math.inf),
]
# Each reduction's edges as (one lane: a value per port, the documented result).
REDUCTION_EDGES: dict[str, list[tuple[Lane, float]]] = {
    "length": [((x,), want) for x, want in LENGTH_EDGES],
    "distance": [((a, b), want) for a, b, want in DISTANCE_EDGES],
}
# a NaN component: NaN in the reference (and beside an inf); the final colour maps it to 0
LENGTH_NAN_EDGES: list[Vec] = [(math.nan, 1.0, 0.0, 0.0), (math.inf, math.nan, 0.0, 0.0)]


def lanes_material(node: str, type_name: str = "vec4") -> str:
    """`v = vec4(node(a0, b0), ..., node(a3, b3))` over params of `type_name`
    (named by the port and the lane): four cases in one shader."""
    ports = [p.name for p in BY_NAME[node].value_ports]
    params = "".join(f"    param {p}{lane}: {type_name}\n" for p in ports for lane in range(4))
    calls = ", ".join(f"{node}({', '.join(f'{p}{lane}' for p in ports)})" for lane in range(4))
    return f"material Lanes {{\n{params}    v = vec4({calls})\n    output {{ color = 1 }}\n}}\n"


def lane_params(node: str, cases: Sequence[Lane]) -> dict[str, Vec]:
    """lanes_material's params for up to four cases (zeros in the lanes left over)."""
    ports = [p.name for p in BY_NAME[node].value_ports]
    width = len(cases[0][0])
    padded = [*cases, *[((0.0,) * width,) * len(ports)] * (4 - len(cases))]
    return {f"{p}{lane}": case[i] for lane, case in enumerate(padded) for i, p in enumerate(ports)}


def test_the_reductions_are_tested() -> None:
    assert REDUCTIONS == ["distance", "dot", "length"]


class Lanes:
    """lanes_material of one node compiled once, rendered raw on a 1x1 target."""

    def __init__(self, ctx: Any, node: str, type_name: str = "vec4") -> None:
        analysis = analyse(Source("lanes.mat", lanes_material(node, type_name)))
        assert not analysis.has_errors, analysis.diagnostics
        typed = analysis.typed[0]
        assert typed is not None
        shaders = preview_shaders(typed, "v", analysis.source)
        assert shaders is not None
        tool = shutil.which("glslangValidator")
        assert tool, "glslangValidator is missing: run scripts/setup.sh"
        assert glslang_errors(tool, shaders.fragment, shaders.vertex) == ""
        self.ctx, self.node = ctx, node
        self.program = ctx.program(vertex_shader=shaders.vertex, fragment_shader=shaders.fragment)
        self.buffers, content = [], []
        for name, _ in shaders.interface.attributes:
            layout, data = QUAD[name]
            buffer = ctx.buffer(np.array(data, dtype="f4").tobytes())
            self.buffers.append(buffer)
            content.append((buffer, layout, name))
        for name in self.program:
            if name in IDENTITY:
                self.program[name].write(np.asarray(IDENTITY[name], dtype="f4").T.tobytes())
        self.target = ctx.framebuffer(color_attachments=[ctx.texture((1, 1), 4, dtype="f4")])
        self.vertex_array = ctx.vertex_array(self.program, content)

    def __call__(self, cases: Sequence[Lane]) -> list[float]:
        got: list[float] = []
        self.target.use()
        for start in range(0, len(cases), 4):
            chunk = list(cases[start : start + 4])
            for name, value in lane_params(self.node, chunk).items():
                self.program[name].write(np.array(value, dtype="f4").tobytes())
            self.target.clear(0.0, 0.0, 0.0, 0.0)
            self.vertex_array.render(mode=self.ctx.TRIANGLE_STRIP)
            pixel = np.frombuffer(self.target.read(components=4, dtype="f4"), dtype="f4")
            got.extend(float(v) for v in pixel[: len(chunk)])
        return got

    def release(self) -> None:
        for resource in (self.vertex_array, self.target, self.program, *self.buffers):
            resource.release()


@pytest.fixture(scope="module")
def dots(gl: Any) -> Iterator[Lanes]:
    program = Lanes(gl, "dot")
    yield program
    program.release()


@pytest.fixture(scope="module")
def lengths(gl: Any) -> Iterator[Lanes]:
    program = Lanes(gl, "length")
    yield program
    program.release()


def reference(a: Vec, b: Vec) -> float:
    """The reference's dot of float32 inputs, rounded to float32."""
    values = [np.array([np.float32(x) for x in v], dtype=np.float64) for v in (a, b)]
    result = apply(ir.Node("dot", (0, 1), 1), values)
    assert result is not None and result.shape == (1,)
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.float32(result[0]))


def test_dot_edges_on_gpu_and_reference(dots: Lanes) -> None:
    got = dots([(a, b) for a, b, _ in EDGES])
    for (a, b, want), value in zip(EDGES, got, strict=True):
        for result in (value, reference(a, b)):
            assert result == want, f"dot({a}, {b}): got {result}, want {want}"


def test_dot_nan_edges_in_the_reference() -> None:
    for a, b in NAN_EDGES:
        assert math.isnan(reference(a, b)), (a, b)


LIT_DOT = """material Dotted {
    param a: vec4 = vec4(1)
    param b: vec4 = vec4(1)
    output { color = dot(a, b) }
}
"""


@pytest.mark.parametrize(("a", "b"), NAN_EDGES)
def test_final_colour_is_finite_where_dot_is_nan(a: Vec, b: Vec, gl: Any) -> None:
    analysis = analyse(Source("dotted.mat", LIT_DOT))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    image = render(gl, generate(optimise(typed), analysis.source), {"a": a, "b": b}, (4, 4))
    assert np.isfinite(image).all() and (image >= 0.0).all() and (image <= 1.0).all()


def length_reference(x: Vec) -> float:
    """The reference's length of float32 components, rounded to float32."""
    return reduction_reference("length", (x,))


def reduction_reference(node: str, lane: Lane) -> float:
    """The reference's reduction of float32 components, rounded to float32."""
    values = [np.array([np.float32(v) for v in x], dtype=np.float64) for x in lane]
    result = apply(ir.Node(node, tuple(range(len(lane))), 1), values)
    assert result is not None and result.shape == (1,)
    with np.errstate(over="ignore", invalid="ignore"):
        return float(np.float32(result[0]))


def length_close(got: float, want: float) -> bool:
    """Within 2^-20 of the documented value (a sum of squares never cancels)."""
    if math.isinf(want) or want == 0.0:
        return got == want
    return abs(got - want) <= 2.0**-20 * abs(want)


# (node, type name, up to four cases) -> lanes_material's value on a target, a
# float per case
Run = Callable[[str, str, Sequence[Lane]], list[float]]


def check_reduction_edges(node: str, run: Run) -> None:
    """REDUCTION_EDGES[node] on a target, a lanes_material per width, and in the
    reference (length's bound holds for distance: a - b is rounded once)."""
    edges = REDUCTION_EDGES[node]
    for width in sorted({len(lane[0]) for lane, _ in edges}):
        cases = [(lane, want) for lane, want in edges if len(lane[0]) == width]
        got = [
            value
            for start in range(0, len(cases), 4)
            for value in run(node, type_name(width), [c for c, _ in cases[start : start + 4]])
        ]
        for (lane, want), value in zip(cases, got, strict=True):
            for result in (value, reduction_reference(node, lane)):
                assert length_close(result, want), f"{node}{lane}: got {result}, want {want}"


@pytest.mark.parametrize("node", sorted(REDUCTION_EDGES))
def test_reduction_edges_on_gpu_and_reference(node: str, gl: Any) -> None:
    def run(node: str, type_name: str, cases: Sequence[Lane]) -> list[float]:
        program = Lanes(gl, node, type_name)
        try:
            return program(cases)
        finally:
            program.release()

    check_reduction_edges(node, run)


def test_length_nan_edges_in_the_reference() -> None:
    for x in LENGTH_NAN_EDGES:
        assert math.isnan(length_reference(x)), x


LIT_LENGTH = """material Long {
    param a: vec4 = vec4(1)
    output { color = length(a) }
}
"""


@pytest.mark.parametrize("x", LENGTH_NAN_EDGES)
def test_final_colour_is_finite_where_length_is_nan(x: Vec, gl: Any) -> None:
    analysis = analyse(Source("long.mat", LIT_LENGTH))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    image = render(gl, generate(optimise(typed), analysis.source), {"a": x}, (4, 4))
    assert np.isfinite(image).all() and (image >= 0.0).all() and (image <= 1.0).all()


# ---- the property: any vec4s, extreme ones often ----

SPECIALS = (0.0, -0.0, 1e-40, -1e-30, 1e-20, 1e19, -2e19, 1e30, -3e38, FLOAT32_MAX, 1.0, -1.5)
VALUE = st.one_of(
    st.sampled_from(SPECIALS), st.floats(width=32, allow_nan=False, allow_infinity=False)
)
VEC4 = st.tuples(VALUE, VALUE, VALUE, VALUE)


def _flushed(v: Vec) -> Vec:
    return tuple(math.copysign(0.0, x) if 0.0 < abs(x) < TINY else x for x in v)


def _sizes(a: Vec, b: Vec) -> tuple[float, float]:
    """The sums of the positive and of the negative products' sizes, in float64
    (inf where a product is): every partial sum, in any order, lies between."""
    products = [float(np.float32(x)) * float(np.float32(y)) for x, y in zip(a, b, strict=True)]
    positive = sum(p for p in products if p > 0.0)
    negative = -sum(p for p in products if p < 0.0)
    return positive, negative


def accepts(a: Vec, b: Vec, got: float) -> bool:
    variants = {(a, b), (_flushed(a), b), (a, _flushed(b)), (_flushed(a), _flushed(b))}
    sizes = [_sizes(x, y) for x, y in variants]
    if any(not max(size) < FLOAT32_MAX for size in sizes):
        return True  # a partial sum may overflow: the order decides ±inf, NaN or finite
    if not math.isfinite(got):
        return False  # no order overflows: the GPU's value is finite
    allowed = 2.0**-21 * max(sum(size) for size in sizes) + 4 * TINY  # products flushed
    return any(abs(got - reference(x, y)) <= allowed for x, y in variants)


@settings(
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(cases=st.lists(st.tuples(VEC4, VEC4), min_size=4, max_size=4))
@example(cases=[((3e38, -3e38, 1.0, 0.0), (1.0, 1.0, 1.0, 0.0))] * 4)  # cancelling
@example(cases=[((1e-40, 1e30, 0.0, 0.0), (1e30, 1e-40, 0.0, 0.0))] * 4)  # subnormal inputs
def test_dot_matches_reference(cases: list[Case], dots: Lanes) -> None:
    for (a, b), got in zip(cases, dots(cases), strict=True):
        assert accepts(a, b, got), f"dot({a}, {b}): GPU {got}, reference {reference(a, b)}"


def _exact_length(x: Vec) -> float:
    return math.hypot(*(float(np.float32(v)) for v in x))


def length_accepts(x: Vec, got: float) -> bool:
    """Within 2^-20 of the reference's length of x or of x with its subnormal
    components flushed; past the range (or within 2^-20 of its end) inf too."""
    if _exact_length(x) >= FLOAT32_MAX * (1.0 - 2.0**-20):
        return math.isinf(got) or abs(got - FLOAT32_MAX) <= 2.0**-20 * FLOAT32_MAX
    if not math.isfinite(got):
        return False  # the length is in range: the GPU's value is finite
    wants = [length_reference(v) for v in (x, _flushed(x))]
    return any(abs(got - want) <= 2.0**-20 * want + 2 * TINY for want in wants)


@settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(cases=st.lists(VEC4, min_size=4, max_size=4))
@example(cases=[(3e38, 1e38, 1.0, 0.0), (1e-40, 1e-20, 0.0, 0.0), (1e19, 1e19, 1e19, 1e19)] * 2)
def test_length_matches_reference(cases: list[Vec], lengths: Lanes) -> None:
    for x, got in zip(cases, lengths([(x,) for x in cases]), strict=True):
        assert length_accepts(x, got), f"length{x}: GPU {got}, reference {length_reference(x)}"


# ---- promotion, folding, narrowing ----


def _compiled(text: str) -> str:
    result = compile_source(Source("r.mat", text))
    assert not result.analysis.has_errors, result.analysis.diagnostics
    (built,) = result.builds
    return built.shaders.fragment


def test_a_float_is_promoted_to_the_other_argument() -> None:
    text = "material P {\n    param a: vec3\n    output { color = dot(2, a) }\n}\n"
    assert "dot(vec3(2.0), a)" in _compiled(text)


def test_dot_of_constants_folds_and_pads_as_promotion_does() -> None:
    # vec2(1, 2) as a vec4 is (1, 2, 0, 1): the 1 meets the 4
    text = "material F {\n    output { color = dot(vec2(1, 2), vec4(1, 1, 3, 4)) * 0.1 }\n}\n"
    analysis = analyse(Source("f.mat", text))
    typed = analysis.typed[0]
    assert typed is not None
    nodes = typed.ir.nodes
    values = constant_values(nodes)
    (dot,) = [v for n, v in zip(nodes, values, strict=True) if n.op == "dot"]
    assert dot is not None and dot.tolist() == [7.0]
    main = _compiled(text).split("void main()")[1]
    assert "dot(" not in main.split("// Main node")[0]  # folded: no dot node left


def test_narrowing_leaves_what_dot_reads_whole() -> None:
    """The sum is read as rgb by the multiply and whole by the dot: it stays a vec4."""
    text = "material N {\n    param t: vec4\n    output { color = dot(t, t + 1) * (t + 1) }\n}\n"
    fragment = _compiled(text)
    assert "vec4 add_value = t + 1.0;" in fragment
    assert "dot(t, add_value) * add_value.rgb" in fragment


def test_dot_of_a_wider_value_where_a_float_is_wanted_is_a_float() -> None:
    text = (
        "material W {\n    param t: vec4\n    output { shininess = dot(t, t)  specular = 1 }\n}\n"
    )
    analysis = analyse(Source("w.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    assert [n.width for n in typed.ir.nodes if n.op == "dot"] == [1]
