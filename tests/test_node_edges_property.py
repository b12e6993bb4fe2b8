"""Every pure node of the library, on the GPU (Mesa llvmpipe in CI), against the
float64 reference over extreme float32 inputs: ±0, subnormals, ±1e-30, ±1e30,
±3e38, the largest float, values next to ±1, small integers, the 2^24 limit of
`mod`, negative bases for `power`, zero and negative arguments for `log` and
`sqrt`, zero divisors, `clamp` with min > max, `lerp` with t outside [0, 1],
mixed with any finite 32-bit float.

Each node is compiled once with vec4 params `a`, `b`, `c` (`v = node(a, b, c)`,
the preview shader that writes `v` raw), so one 1x1 render runs four cases.

The property, for every case: the GPU value matches the reference (evaluate.apply
on the float32 inputs, rounded to float32) within the node's tolerance in
TOLERANCES below, where

- a subnormal input may be read as ±0 (GPUs may flush them; llvmpipe does): the
  reference at the input and at the input flushed are both accepted;
- a reference below the normal range may come back as 0 (flushed);
- where the reference is NaN anything goes (GLSL leaves NaN undefined; with
  finite inputs the float64 reference is never NaN, so this does not arise);
- a GPU ±inf is accepted only where the reference overflows float32 (or is
  within the tolerance of overflowing), and NaN never: where the reference is
  finite and in range the GPU value must be finite.

The bugs these properties found (lerp emitted as GLSL mix overflowing where the
documented x * (1 - t) + y * t does not; mod with the sign of x where x / y
underflows; mod overflowing in y * floor(x / y) for huge y) are fixed; the
regression tests at the end keep their reproducers.
"""

from __future__ import annotations

import itertools
import math
import shutil
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from gpu import IDENTITY, QUAD
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st
from shader_tools import glslang_errors

from matc.driver import analyse, preview_shaders
from matc.evaluate import apply
from matc.ir import Node
from matc.ir.nodes import BY_NAME, ELEMENTWISE, MOD_QUOTIENT_LIMIT, NODES, is_pure
from matc.ir.types import FLOAT32_MAX, FLOAT32_MIN_NORMAL
from matc.syntax.source import Source

TINY = FLOAT32_MIN_NORMAL  # 2^-126
OVERFLOW = 2.0**128 * (1.0 - 2.0**-25)  # a float64 at least this big rounds to float32 inf
LN2 = math.log(2.0)
EPS = 2.0**-23  # ulp(1) in float32

Case = tuple[float, ...]


def f32(value: float) -> float:
    with np.errstate(over="ignore"):
        return float(np.float32(value))


def ulp(value: float) -> float:
    """The float32 spacing at |value| (2^104 from 2^127 up, inf and beyond included)."""
    return float(np.spacing(np.float32(min(abs(value), 2.0**127))))


# ---- the tolerance of every node: allowed(args, reference) -> absolute error ----

Allowed = Callable[[Case, float], float]


@dataclass(frozen=True)
class Tolerance:
    bound: str  # in words
    reason: str
    allowed: Allowed


def _exact(args: Case, want: float) -> float:
    return 0.0


def _ulps(count: float) -> Allowed:
    return lambda args, want: count * ulp(want)


def _log2_error(x: float) -> float:
    """What GLSL allows log2(x) (and llvmpipe uses): absolute 2^-21 on [0.5, 2],
    3 ulp elsewhere."""
    return 2.0**-21 if 0.5 <= x <= 2.0 else 3.0 * EPS * abs(math.log2(x))


def _log(args: Case, want: float) -> float:
    (x,) = args
    return 2.0**-21 if 0.5 <= x <= 2.0 else 3.0 * ulp(want)


def _power(args: Case, want: float) -> float:
    x, y = args
    if x <= 0.0 or y == 0.0:
        return 0.0  # a selected constant (0 or 1), or exp2(0) = 1
    exponent = y * math.log2(x)
    error = abs(y) * _log2_error(x) + EPS / 2 * abs(exponent)  # of p = y * log2(x)
    if error > 127.0:
        return math.inf  # any value: GLSL's bound says nothing here
    # exp2 turns an error e of p into a factor 2^e, and adds (3 + 2|p|) ulp of its own.
    factor: float = 2.0**error
    return (factor * (1.0 + (3.0 + 2.0 * abs(exponent)) * EPS) - 1.0) * abs(want)


def _exp(args: Case, want: float) -> float:
    (x,) = args
    return (3.0 + 2.0 * abs(x)) * ulp(want)


def _log2(args: Case, want: float) -> float:
    (x,) = args
    return _log2_error(max(x, TINY))


TRIG_ERROR = 2.0**-11  # Vulkan's bound for sin and cos on [-π, π]
TRIG_REDUCED = 2.0**16  # past this, a 32-bit argument reduction may lose the phase


def _periodic(args: Case, want: float) -> float:
    (x,) = args
    return TRIG_ERROR if abs(x) <= TRIG_REDUCED else 2.0  # past it: any value in [-1, 1]


def _tan(args: Case, want: float) -> float:
    """sin(x) / cos(x) with each off by e: e(|s| + |c|) / (|c| (|c| - e)), and
    anything (±inf too) where |c| <= 2e."""
    (x,) = args
    e = _periodic(args, want)
    s, c = abs(math.sin(x)), abs(math.cos(x))
    return math.inf if c <= 2.0 * e else e * (s + c) / (c * (c - e))


def _mod(args: Case, want: float) -> float:
    x, y = args
    return 2.0 * ulp(max(abs(x), abs(y)))


def _lerp(args: Case, want: float) -> float:
    x, y, t = args
    terms = abs(x * (1.0 - t)) + abs(y * t) + abs(t * (y - x)) + abs(want)
    return 2.0**-22 * terms + 2.0 * TINY


_CORRECTLY_ROUNDED = (
    "GLSL 4.00 section 4.7.1: correctly rounded; float64 then float32 rounding is the "
    "same rounding for + - * (53 >= 2 * 24 + 2)"
)
_SELECTION = "picks one of its inputs: exact"
_INTEGRAL = "an integer of x (GLSL defines them so): nothing is rounded"

TOLERANCES: dict[str, Tolerance] = {
    "add": Tolerance("0 ulp", _CORRECTLY_ROUNDED, _exact),
    "subtract": Tolerance("0 ulp", _CORRECTLY_ROUNDED, _exact),
    "multiply": Tolerance("0 ulp", _CORRECTLY_ROUNDED, _exact),
    "negate": Tolerance(
        "0 ulp, sign of 0 too",
        "a sign flip: exact; edges: -0 for 0 (llvmpipe keeps subnormals here)",
        _exact,
    ),
    "abs": Tolerance(
        "0 ulp, sign of 0 too",
        "clears the sign: exact; abs(-0) = +0 (llvmpipe keeps subnormals here)",
        _exact,
    ),
    "sign": Tolerance("0 ulp", "-1, 0 or 1 by comparisons: exact", _exact),
    "fract": Tolerance(
        "0 ulp",
        "floor is exact and x - floor(x) one correctly rounded subtraction (the "
        "reference's, rounded to 32 bits, is the same); 0 past 2^23 is a selection",
        _exact,
    ),
    "min": Tolerance("0 ulp", _SELECTION + " (the sign of a zero result is free)", _exact),
    "max": Tolerance("0 ulp", _SELECTION + " (the sign of a zero result is free)", _exact),
    "clamp": Tolerance("0 ulp", _SELECTION + "; the reference is the same min(max())", _exact),
    "floor": Tolerance("0 ulp", _INTEGRAL, _exact),
    "ceil": Tolerance("0 ulp", _INTEGRAL + " (the sign of a zero result is free)", _exact),
    "trunc": Tolerance("0 ulp", _INTEGRAL + " (the sign of a zero result is free)", _exact),
    "round": Tolerance(
        "0 ulp", _INTEGRAL + "; halfway cases to even on every target and in numpy", _exact
    ),
    "step": Tolerance("0 ulp", "a comparison giving 0 or 1: exact", _exact),
    **{
        name: Tolerance("0 ulp", "a comparison picking one of its inputs: exact", _exact)
        for name in ("ifgreater", "ifgreatereq", "ifequal", "select")
    },
    "exp": Tolerance(
        "(3 + 2|x|) ulp",
        "GLSL's bound for exp and exp2; a GPU computes exp as exp2(x * log2(e)), whose "
        "product rounds: near 88 that is some 15 ulp on llvmpipe",
        _exp,
    ),
    "exp2": Tolerance("(3 + 2|x|) ulp", "GLSL's bound", _exp),
    "sin": Tolerance(
        "absolute 2^-11 for |x| <= 2^16, else only [-1, 1]",
        "Vulkan's bound on [-π, π] (GLSL gives none); a GPU reduces the angle in 32 bits, "
        "which loses the phase for large x (llvmpipe gives ±1 past about 1e8)",
        _periodic,
    ),
    "cos": Tolerance("absolute 2^-11 for |x| <= 2^16, else only [-1, 1]", "as sin", _periodic),
    "tan": Tolerance(
        "e(|sin x| + |cos x|) / (|cos x| (|cos x| - e)), e as sin's; any where |cos x| <= 2e",
        "GLSL: inherited from sin(x) / cos(x), whose errors the quotient magnifies near a pole",
        _tan,
    ),
    "asin": Tolerance(
        "absolute 2^-11",
        "Vulkan: inherited from atan2 (4096 ulp); llvmpipe's asin is 2.1e-4 off at 0.5",
        lambda args, want: TRIG_ERROR,
    ),
    "acos": Tolerance("absolute 2^-11", "as asin", lambda args, want: TRIG_ERROR),
    "atan2": Tolerance(
        "absolute 2^-11, as angles (modulo 2π)",
        "Vulkan allows 4096 ulp; on the negative x axis (y = ±0) π and -π are one angle",
        lambda args, want: TRIG_ERROR,
    ),
    "smoothstep": Tolerance(
        "absolute 2^-20",
        "t = clamp(n / d) from two correctly rounded differences and a 2.5 ulp division "
        "(3.5 ulp of t), through t² (3 - 2t), whose slope is at most 1.5, and its three "
        "roundings: under 8.2e-7",
        lambda args, want: 2.0**-20,
    ),
    "log2": Tolerance(
        "absolute 2^-21 for x in [0.5, 2], else 3 ulp",
        "GLSL's bound (log's, which llvmpipe computes through log2)",
        _log2,
    ),
    "divide": Tolerance(
        "2.5 ulp",
        "GLSL allows 2.5 ulp (for |b| in [2^-126, 2^126]; llvmpipe divides exactly "
        "everywhere, and the edges text promises IEEE, so the bound holds for every b); "
        "a subnormal quotient may flush to 0",
        _ulps(2.5),
    ),
    "sqrt": Tolerance(
        "3 ulp",
        "GLSL: inherited from 1 / inversesqrt (2 ulp, then a 2.5 ulp division); "
        "llvmpipe's sqrt is exact (correctly rounded)",
        _ulps(3.0),
    ),
    "log": Tolerance(
        "absolute 2^-21 for x in [0.5, 2], else 3 ulp",
        "GLSL's bound; llvmpipe needs its absolute part: just below 1 it computes "
        "-1 + log2(1.99999994), which cancels (log(1 - 2^-24) gives -1.03e-7, "
        "not -5.96e-8: 73% relative, 4.4e-8 absolute). Its worst: 1.5e-7 absolute on "
        "[0.5, 2] (0.31 of the bound), 2 ulp elsewhere (0.67)",
        _log,
    ),
    "power": Tolerance(
        "relative 2^e (1 + (3 + 2|p|) 2^-23) - 1, where p = y log2 x and "
        "e = |y| * (the log2 bound: 2^-21 absolute on [0.5, 2], else 3 ulp) + 2^-24 |p|; "
        "exact (0 or 1) for x <= 0 or y = 0",
        "GLSL's pow is exp2(y * log2(x)): log2's error times |y| is an error e of p, "
        "which exp2 turns into a factor 2^e, and exp2 adds (3 + 2|p|) ulp of its own. "
        "For x near 1 and a large y the bound is loose, as GLSL allows and llvmpipe "
        "needs: pow(1 - 2^-24, 1e7) is 0.356 on llvmpipe, 0.551 exactly (log2 cancels, "
        "as for log). Worst seen elsewhere: 0.62 of the bound (exp2's ulps)",
        _power,
    ),
    "mod": Tolerance(
        "2 ulp(max(|x|, |y|)), modulo |y|; exactly 0 where y is 0 or |x/y| >= 2^24",
        "x - y * floor(x / y) in float32: the rounded quotient may floor to the next "
        "integer (or, when it underflows, to 0), which moves the result by exactly y "
        "(mod(0.7, 0.1) is 0 on the GPU, 0.0999999 in float64), so results are compared "
        "modulo |y|; what is left is the rounding of y * n and of the subtraction "
        "(llvmpipe: 1 ulp at worst, 0.5 of the bound). A result below the normal range "
        "may flush to 0",
        _mod,
    ),
    "lerp": Tolerance(
        "2^-22 (|x(1-t)| + |y t| + |t(y-x)| + |result|) + 2^-125",
        "GLSL mix inherits the precision of x*(1-t) + y*t and llvmpipe computes "
        "x + t*(y-x): either way a few roundings of the intermediate terms, which "
        "cancel (lerp(1e30, 1, 1) is 0 on the GPU, 1 in the reference); an intermediate "
        "below the normal range may flush; where x*(1-t) or y*t overflows float32 the "
        "result may be non-finite (edges: IEEE, overflow gives ±inf). llvmpipe: 0.45 "
        "of the bound at worst",
        _lerp,
    ),
}

# The elementwise nodes, a case per lane; reductions (dot) read every lane:
# tests/test_node_edges_reduction.py holds them to the reference.
PURE = tuple(sorted(n.name for n in NODES if is_pure(n) and n.shape is ELEMENTWISE))
SIGN_OF_ZERO_EXACT = frozenset({"negate", "abs"})


# ---- the inputs ----

SPECIALS: tuple[float, ...] = (
    0.0,
    -0.0,
    1e-45,  # the smallest subnormal
    -1e-45,
    1e-40,
    -1e-40,
    TINY,
    -TINY,
    1e-30,
    -1e-30,
    1e30,
    -1e30,
    3e38,
    -3e38,
    FLOAT32_MAX,
    -FLOAT32_MAX,
    1.0,
    -1.0,
    1.0 + 1e-7,
    1.0 - 1e-7,
    1.0 - 2.0**-24,
    -1.0 - 1e-7,
    -1.0 + 1e-7,
    0.5,
    -0.5,
    0.1,
    2.0,
    -2.0,
    3.0,
    -3.0,
    10.0,
    -7.0,
    16777216.0,  # 2^24
    16777215.0,
    -16777216.0,
)
EXTRAS: dict[str, tuple[float, ...]] = {
    "power": (127.0, 128.0, 127.9, -126.0, -149.0, 1e7, -1e7, 0.25, 38.5),
    "mod": (0.3, 0.7, 33554432.0, 1e-7, 1e20),
    "lerp": (1.5, -0.5, 10.0, -1e30),
    "divide": (2.0**126, 2.0**127, 2.0**-126),
    "round": (1.5, 2.5, -2.5, 0.49999997, 8388609.0, 4194304.5),
    "exp": (88.0, 88.72, 88.73, -87.3, -103.0, 20.0),
    "exp2": (127.0, 127.9, 128.0, -126.0, -149.0, -150.0),
    "log2": (0.75, 1.5, 1024.0),
    "sin": (1.5707964, 3.1415927, 100.0, 1e4, 65536.0, 1e5, 1e8),
    "cos": (1.5707964, 3.1415927, 100.0, 1e4, 65536.0, 1e5, 1e8),
    "tan": (1.5707964, -1.5707964, 4.712389, 0.7853982, 1e4, 1e5),
    "asin": (0.9999999, -0.9999999, 0.7071068, 1.0000001),
    "acos": (0.9999999, -0.9999999, 0.7071068, 1.0000001),
}
# The ternary nodes' grid of specials (the full grid would be 42,875 cases).
TERNARY_SPECIALS: tuple[float, ...] = (
    0.0,
    -0.0,
    1e-40,
    -1e-30,
    1e30,
    -3e38,
    FLOAT32_MAX,
    1.0,
    -1.0,
    1.0 - 1e-7,
    0.5,
    2.0,
    -3.0,
    1.5,
    -0.5,
)


# For the conditionals' four ports: equal values of both signs, a subnormal that
# a GPU may flush to one of them, extremes and ordinary values (8^4 cases).
FOUR_SPECIALS: tuple[float, ...] = (0.0, -0.0, 1e-40, -3e38, FLOAT32_MAX, 1.0, 0.5, -2.0)


def _specials(node: str) -> tuple[float, ...]:
    return SPECIALS + EXTRAS.get(node, ())


def grid_specials(node: str) -> tuple[float, ...]:
    """The values of the grid test, fewer the more ports the node has."""
    arity = _arity(node)
    return _specials(node) if arity < 3 else TERNARY_SPECIALS if arity < 4 else FOUR_SPECIALS


def values(node: str) -> st.SearchStrategy[float]:
    return st.one_of(
        st.sampled_from(_specials(node)),
        st.floats(width=32, allow_nan=False, allow_infinity=False),
    )


def _arity(node: str) -> int:
    return len(BY_NAME[node].ports)


def _as_float32(case: Sequence[float]) -> Case:
    return tuple(f32(v) for v in case)


def _lerp_term_overflows(case: Case) -> bool:
    x, y, t = case
    return abs(x * f32(1.0 - t)) >= OVERFLOW or abs(y * t) >= OVERFLOW


def batches(node: str) -> st.SearchStrategy[list[Case]]:
    case = st.tuples(*[values(node)] * _arity(node))
    return st.lists(case, min_size=1, max_size=16)


# ---- the GPU: one program per node, four cases per render ----


def _node_material(node: str) -> str:
    names = "abcd"[: _arity(node)]
    params = "\n".join(f"    param {p}: vec4" for p in names)
    call = f"{node}({', '.join(names)})"
    return f"material Edge {{\n{params}\n    v = {call}\n    output {{ color = 1 }}\n}}\n"


class Lanes:
    """A node compiled once with vec4 params, rendered raw on a 1x1 target."""

    def __init__(self, ctx: Any, node: str) -> None:
        analysis = analyse(Source("edge.mat", _node_material(node)))
        assert not analysis.has_errors, analysis.diagnostics
        typed = analysis.typed[0]
        assert typed is not None
        shaders = preview_shaders(typed, "v", analysis.source)
        assert shaders is not None
        tool = shutil.which("glslangValidator")
        assert tool, "glslangValidator is missing: run scripts/setup.sh"
        assert glslang_errors(tool, shaders.fragment, shaders.vertex) == ""
        self.ctx, self.params = ctx, "abcd"[: _arity(node)]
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

    def __call__(self, cases: Sequence[Case]) -> list[float]:
        """The GPU's value for every case (float32 inputs)."""
        got: list[float] = []
        self.target.use()
        for start in range(0, len(cases), 4):
            chunk = list(cases[start : start + 4])
            chunk += [(0.0,) * len(self.params)] * (4 - len(chunk))
            for name, column in zip(self.params, zip(*chunk, strict=True), strict=True):
                if name in self.program:
                    self.program[name].write(np.array(column, dtype="f4").tobytes())
            self.target.clear(0.0, 0.0, 0.0, 0.0)
            self.vertex_array.render(mode=self.ctx.TRIANGLE_STRIP)
            pixel = np.frombuffer(self.target.read(components=4, dtype="f4"), dtype="f4")
            got.extend(float(v) for v in pixel[: min(4, len(cases) - start)])
        return got

    def release(self) -> None:
        self.vertex_array.release()
        self.target.release()
        self.program.release()
        for buffer in self.buffers:
            buffer.release()


@pytest.fixture(scope="module")
def lanes(gl: Any) -> Iterator[Callable[[str], Lanes]]:
    built: dict[str, Lanes] = {}

    def get(node: str) -> Lanes:
        if node not in built:
            built[node] = Lanes(gl, node)
        return built[node]

    yield get
    for program in built.values():
        program.release()


# ---- the reference and the verdict ----


def _flushed(value: float) -> float:
    return math.copysign(0.0, value) if 0.0 < abs(value) < TINY else value


def references(node: str, cases: Sequence[Case]) -> list[list[tuple[Case, float]]]:
    """For every case, (inputs, float64 reference) at the inputs and at every
    choice of its subnormal inputs flushed to ±0 (duplicates left out)."""
    arity = _arity(node)
    variants: list[list[tuple[Case, float]]] = [[] for _ in cases]
    for flush in itertools.product((False, True), repeat=arity):
        inputs = [
            tuple(_flushed(v) if f else v for v, f in zip(c, flush, strict=True)) for c in cases
        ]
        columns = [
            np.array([c[i] for c in inputs], dtype=np.float64).reshape(-1, 1) for i in range(arity)
        ]
        with np.errstate(all="ignore"):
            result = apply(Node(node, tuple(range(arity)), 1), columns)
        assert result is not None
        for index, (args, want) in enumerate(zip(inputs, result[:, 0], strict=True)):
            if all(args != seen for seen, _ in variants[index]):
                variants[index].append((args, float(want)))
    return variants


def _close(got: float, want: float, allowed: float) -> bool:
    want32 = f32(want)
    if got == want32:
        return True
    if math.isnan(got):
        return False
    if got == 0.0 and abs(want) < TINY + allowed:
        return True  # a result below the normal range, flushed
    if math.isinf(got):
        return (
            math.copysign(1.0, got) == math.copysign(1.0, want) and abs(want) + allowed >= OVERFLOW
        )
    return abs(got - (want32 if math.isfinite(want32) else want)) <= allowed


def _mod_accepts(args: Case, want: float, got: float) -> bool:
    x, y = args
    if y == 0.0:
        return got == 0.0  # edges: 0 where y is 0
    if not math.isfinite(got):
        return False  # |x mod y| < |y|: always finite
    quotient = abs(x / y)
    if quotient >= MOD_QUOTIENT_LIMIT * (1.0 + 2.0**-22):
        return got == 0.0  # edges: 0 where |x / y| >= 2^24 (beyond the quotient's rounding)
    allowed = _mod(args, want)
    if got == 0.0 and abs(want) < TINY:
        return True  # a result below the normal range, flushed
    # The result has the sign of y and is smaller than |y| in magnitude, except
    # where the float32 quotient underflows (bug 2: the GPU returns x itself).
    signed = got * math.copysign(1.0, y)
    if quotient >= TINY and not -allowed <= signed <= abs(y) + allowed:
        return False
    apart = abs(got - want) % abs(y)
    return min(apart, abs(y) - apart) <= allowed


def _angle_accepts(args: Case, want: float, got: float) -> bool:
    """atan2: within its tolerance as an angle, so π and -π are the same."""
    if not math.isfinite(got):
        return False
    apart = abs(got - want) % (2.0 * math.pi)
    return min(apart, 2.0 * math.pi - apart) <= TOLERANCES["atan2"].allowed(args, want)


def accepts(node: str, args: Case, want: float, got: float) -> bool:
    if math.isnan(want):
        return True  # GLSL leaves NaN undefined
    if node == "atan2":
        return _angle_accepts(args, want, got)
    if node in ("sin", "cos") and not abs(got) <= 1.0:
        return False  # edges: in [-1, 1] for finite x
    if node == "mod":
        return _mod_accepts(args, want, got)
    if node == "lerp" and not math.isfinite(got) and _lerp_term_overflows(args):
        return True  # an overflowing term of x*(1-t) + y*t: IEEE
    if not _close(got, want, TOLERANCES[node].allowed(args, want)):
        return False
    if node in SIGN_OF_ZERO_EXACT and got == 0.0 and f32(want) == 0.0:
        return math.copysign(1.0, got) == math.copysign(1.0, want)
    return True


def failures(node: str, cases: Sequence[Case], got: Sequence[float]) -> list[str]:
    problems = []
    for case, value, variants in zip(cases, got, references(node, cases), strict=True):
        if any(accepts(node, args, want, value) for args, want in variants):
            continue
        wants = ", ".join(f"{f32(want)!r} at {args}" for args, want in variants)
        finite = all(math.isfinite(f32(want)) for _, want in variants)
        kind = (
            "non-finite where the reference is finite: "
            if finite and not math.isfinite(value)
            else ""
        )
        problems.append(f"{kind}{node}{case} = {value!r} on the GPU; the reference: {wants}")
    return problems


def check(lanes: Callable[[str], Lanes], node: str, batch: Sequence[Sequence[float]]) -> None:
    cases = [_as_float32(c) for c in batch]
    problems = failures(node, cases, lanes(node)(cases))
    assert not problems, (
        f"{len(problems)} of {len(cases)} cases of {node} "
        f"(tolerance: {TOLERANCES[node].bound}):\n" + "\n".join(problems[:10])
    )


# ---- the tests ----

SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,  # the same examples on every run: CI is reproducible
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
# Regression properties: a few examples around each fixed bug.
REGRESSION = settings(SETTINGS, max_examples=10, phases=[Phase.explicit, Phase.generate])


def test_every_pure_node_has_a_tolerance() -> None:
    listed = "add subtract multiply divide negate power sqrt log min max sign abs fract mod "
    listed += "clamp lerp floor ceil trunc round step exp exp2 log2 sin cos tan asin acos atan2"
    listed += " smoothstep ifgreater ifgreatereq ifequal select"
    assert set(TOLERANCES) == set(PURE) == set(listed.split())


@pytest.mark.parametrize("node", PURE)
@SETTINGS
@given(data=st.data())
def test_node_matches_reference_at_the_edges(
    node: str, data: st.DataObject, lanes: Callable[[str], Lanes]
) -> None:
    check(lanes, node, data.draw(batches(node)))  # up to 16 cases: 4 renders


@pytest.mark.parametrize("node", PURE)
def test_node_on_the_grid_of_specials(node: str, lanes: Callable[[str], Lanes]) -> None:
    """Every combination of the special values (a smaller set for clamp and lerp)."""
    grid = list(itertools.product(grid_specials(node), repeat=_arity(node)))
    check(lanes, node, grid)


# ---- regressions: the bugs these properties found, fixed ----


@REGRESSION
@given(
    x=st.floats(-FLOAT32_MAX, f32(-2e38), width=32),
    y=st.floats(f32(2e38), FLOAT32_MAX, width=32),
    t=st.floats(0.0, 1.0, width=32),
)
@example(x=-3e38, y=3e38, t=0.5)
@example(x=-3e38, y=3e38, t=0.0)
@example(x=3.4e38, y=1e38, t=1.5)
def test_lerp_where_mix_overflows(
    x: float, y: float, t: float, lanes: Callable[[str], Lanes]
) -> None:
    check(lanes, "lerp", [(x, y, t)])


def test_mod_has_the_sign_of_y_where_the_quotient_underflows(
    lanes: Callable[[str], Lanes],
) -> None:
    cases = [_as_float32(c) for c in [(-1e-30, 1e30), (-1e-20, 1e20), (-1e-37, 10.0)]]
    got = lanes("mod")(cases)
    wants = [f32(variants[0][1]) for variants in references("mod", cases)]
    assert got == wants, f"mod{cases}: GPU {got}, reference {wants}"


@REGRESSION
@given(
    x=st.floats(f32(1.75e38), FLOAT32_MAX, width=32),
    y=st.floats(f32(-1.74e38), f32(-1.71e38), width=32),  # floor(x / y) = -2
)
@example(x=3e38, y=-2e38)
@example(x=FLOAT32_MAX, y=-1.7014118e38)
def test_mod_where_y_floor_overflows(x: float, y: float, lanes: Callable[[str], Lanes]) -> None:
    check(lanes, "mod", [(x, y)])
