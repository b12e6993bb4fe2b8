"""The node library: one table that every stage reads.

Each NodeDef says what a node is called, its ports (with types and defaults), its
documentation and its result at the edges of its domain, how it lowers to GLSL
and how the float64 reference evaluator computes it. The checker, the constant
folder, the GLSL backend, the evaluator, the graph view, the language server and
docs/language.md all take their facts from here; adding a node is one entry.

GLSL lowering is a template over the argument expressions, `{0}`, `{1}`, ...,
each already promoted to the node's type. `precedence` says how tightly the
result binds, so the backend knows when an inlined argument needs parentheses.
Guarded nodes call a helper function (`matc_*`), emitted once per type used.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from matc.ir import kinds
from matc.ir.types import FLOAT32_MIN_NORMAL, FloatArray, glsl_float, type_name


class PortKind(Enum):
    GENERIC = "generic"  # takes the node's type; narrower values are promoted
    FIXED = "fixed"  # a fixed type (`width`); narrower values are promoted
    PATH = "path"  # a file path: a string literal


@dataclass(frozen=True)
class Port:
    name: str
    kind: PortKind = PortKind.GENERIC
    width: int = 0  # for FIXED ports
    default: float | str | None = None  # None: required; a str names a source node
    doc: str = ""


class Category(Enum):
    """What the graph view and the language server call the node."""

    CONSTANT = "constant"
    INPUT = "input"
    TEXTURE = "texture"
    MATH = "math"
    VECTOR = "vector"


Evaluate = Callable[..., FloatArray]


@dataclass(frozen=True)
class Helper:
    """A GLSL helper function, generic over the width `T` it is emitted for."""

    name: str
    doc: str
    body: Callable[[int], str]  # width -> the statements inside the braces


@dataclass(frozen=True)
class Absorbing:
    """A constant argument that decides the result alone: the node then needs no
    other input (the folder folds it, and its other inputs are left out)."""

    port: int | None  # which argument (None: any)
    value: float  # when that argument is this constant in every component
    result: float  # the node's value


@dataclass(frozen=True)
class NodeDef:
    name: str
    ports: tuple[Port, ...]
    doc: str
    edges: str  # the result at the edges, in the words the reference uses
    glsl: str  # template over promoted argument expressions
    evaluate: Evaluate | None  # None: a source whose value comes from outside
    precedence: int = 100
    result_width: int | None = None  # None: the widest generic argument
    category: Category = Category.MATH
    operator: str | None = None  # infix/prefix sugar, if any
    helper: Helper | None = None
    callable: bool = True  # False for nodes only literals and names create
    arity_variadic: bool = False  # vec2/vec3/vec4 constructors
    absorbing: Absorbing | None = None
    examples: tuple[str, ...] = field(default_factory=tuple)


# Precedence of GLSL forms: postfix and calls bind tightest.
PREC_ATOM = 100
PREC_UNARY = 30
PREC_PRODUCT = 20
PREC_SUM = 10


def _eq(width: int, a: str, b: str) -> str:
    return f"{a} == {b}" if width == 1 else f"equal({a}, {b})"


def _gt(width: int, a: str, b: str) -> str:
    return f"{a} > {b}" if width == 1 else f"greaterThan({a}, {b})"


def _zero(width: int) -> str:
    return "0.0" if width == 1 else f"{type_name(width)}(0.0)"


def _one(width: int) -> str:
    return "1.0" if width == 1 else f"{type_name(width)}(1.0)"


# ---- reference implementations (float64, arrays with the component axis last) ----


def _divide(a: FloatArray, b: FloatArray) -> FloatArray:
    with np.errstate(all="ignore"):
        return np.where(b == 0.0, 0.0, a / np.where(b == 0.0, 1.0, b))


MOD_QUOTIENT_LIMIT = 16777216.0  # 2^24: a float32 quotient this big is an integer
MOD_HUGE_DIVISOR = 1.0e37  # past this, y * floor(x / y) can overflow 32-bit floats


def _mod(x: FloatArray, y: FloatArray) -> FloatArray:
    with np.errstate(all="ignore"):
        safe = np.where(y == 0.0, 1.0, y)
        quotient = x / safe
        undefined = (y == 0.0) | ~(np.abs(quotient) < MOD_QUOTIENT_LIMIT)
        return np.where(undefined, 0.0, x - safe * np.floor(quotient))


def _power(x: FloatArray, y: FloatArray) -> FloatArray:
    with np.errstate(all="ignore"):
        positive = np.power(np.where(x > 0.0, x, 1.0), y)
    return np.where(x > 0.0, positive, np.where(y == 0.0, 1.0, 0.0))


def _sqrt(x: FloatArray) -> FloatArray:
    return np.sqrt(np.maximum(x, 0.0))


def _log(x: FloatArray) -> FloatArray:
    return np.log(np.maximum(x, FLOAT32_MIN_NORMAL))


# lerp's terms are computed again at 2^-64 of their size where one is past
# LERP_HUGE (or overflowed). Scaling by a power of two is exact, so below the
# overflow either way gives the same value: the threshold only has to be under
# the float maximum, and 1e38 is a literal every GLSL compiler reads (ANGLE
# rejects 3.4028235e38, which is past the maximum before it is rounded).
LERP_HUGE = 1.0e38
LERP_DOWN, LERP_UP = 2.0**-64, 2.0**64


def float32_range(value: FloatArray) -> FloatArray:
    """The value, with what would round to +-inf in 32 bits made +-inf: float64
    precision, float32 range, so overflow happens where the GPU's does."""
    array = np.asarray(value, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        overflow = np.isinf(array.astype(np.float32)) & np.isfinite(array)
    result: FloatArray = np.where(overflow, np.copysign(np.inf, array), array)
    return result


def _lerp(x: FloatArray, y: FloatArray, t: FloatArray) -> FloatArray:
    """matc_lerp, step by step in the float32 range (see _lerp_body)."""
    r = float32_range
    with np.errstate(all="ignore"):
        a, b = x * (1.0 - t), y * t
        huge = np.maximum(np.abs(a), np.abs(b)) > LERP_HUGE
        scaled = (r(r(x * LERP_DOWN) * (1.0 - t)) + r(r(y * LERP_DOWN) * t)) * LERP_UP
        offset = x + r(t * r(y - x))
        result: FloatArray = np.where(huge, np.where(np.isnan(scaled), offset, scaled), a + b)
    return result


def _clamp(x: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    return np.minimum(np.maximum(x, lo), hi)


def _arith(op: Callable[..., FloatArray]) -> Evaluate:
    """An IEEE numpy operation, quiet about overflow (the result says it)."""

    def evaluate(*args: FloatArray) -> FloatArray:
        with np.errstate(all="ignore"):
            return op(*args)

    return evaluate


# ---- GLSL helpers for the guarded nodes ----

_DIVIDE = Helper(
    "matc_divide",
    "a / b, and 0 where b is 0 (GLSL leaves x / 0 undefined)",
    lambda w: f"return mix(a / b, {_zero(w)}, {_eq(w, 'b', _zero(w))});",
)


def _mod_body(w: int) -> str:
    """x - y * floor(x / y), as GLSL's mod, made total: 0 where y is 0 or the
    quotient is past 2^24; y * fract(x / y) where |y| is so large that y * floor
    would overflow; and the sign of y where the quotient underflowed to 0."""
    t, zero = type_name(w), _zero(w)
    limit, huge = glsl_float(MOD_QUOTIENT_LIMIT), glsl_float(MOD_HUGE_DIVISOR)
    if w == 1:
        return (
            "float q = x / y;  // inf or NaN where y is 0\n"
            f"    if (y == 0.0 || !(abs(q) < {limit})) return 0.0;\n"
            f"    float r = abs(y) > {huge} ? y * fract(q) : x - y * floor(q);\n"
            "    return sign(r) * sign(y) < 0.0 ? r + y : r;"
        )
    return (
        f"{t} q = x / y;  // inf or NaN where y is 0\n"
        f"    {t} r = mix(x - y * floor(q), y * fract(q), greaterThan(abs(y), {t}({huge})));\n"
        f"    r = mix(r, r + y, lessThan(sign(r) * sign(y), {zero}));\n"
        f"    r = mix(r, {zero}, not(lessThan(abs(q), {t}({limit}))));\n"
        f"    return mix(r, {zero}, equal(y, {zero}));"
    )


_MOD = Helper(
    "matc_mod",
    "x - y * floor(x / y); 0 where y is 0 or |x / y| >= 2^24",
    _mod_body,
)
_POWER = Helper(
    "matc_power",
    "pow(x, y) for x > 0; for x <= 0: 1 where y is 0, else 0",
    lambda w: (
        f"{type_name(w)} at_zero = mix({_zero(w)}, {_one(w)}, {_eq(w, 'y', _zero(w))});\n"
        f"    return mix(at_zero, pow(abs(x), y), "
        f"{_gt(w, 'x', _zero(w))});"
    ),
)
_SQRT = Helper("matc_sqrt", "sqrt(x), and 0 for x < 0", lambda w: "return sqrt(max(x, 0.0));")
_LOG = Helper(
    "matc_log",
    "log(x), with x clamped to the smallest normal float (log(x <= 0) = -87.33655)",
    lambda w: f"return log(max(x, {glsl_float(FLOAT32_MIN_NORMAL)}));",
)


def _lerp_body(w: int) -> str:
    """Where a term overflows while the result may be in range (lerp(3e38,
    2e38, 2) = 1e38, though y * t = 4e38), the terms are computed again at
    2^-64 of their size (exact: a power of two) and the sum scaled back. Where
    even those overflow, with opposite signs (|t| past 2^64, x and y close),
    their sum is NaN and x + t * (y - x) is the value (it cannot be NaN there)."""
    t, one = type_name(w), _one(w)
    limit, down, up = glsl_float(LERP_HUGE), glsl_float(LERP_DOWN), glsl_float(LERP_UP)
    if w == 1:
        flag, huge, anywhere = "bool", f"max(abs(a), abs(b)) > {limit}", "huge"
    else:
        flag, huge = f"bvec{w}", f"greaterThan(max(abs(a), abs(b)), {t}({limit}))"
        anywhere = "any(huge)"
    return (
        f"{t} a = x * ({one} - t);\n"
        f"    {t} b = y * t;\n"
        f"    {flag} huge = {huge};\n"
        f"    if (!{anywhere}) return a + b;  // the common case: nothing more to do\n"
        f"    {t} scaled = (x * {down} * ({one} - t) + y * {down} * t) * {up};\n"
        f"    scaled = mix(scaled, x + t * (y - x), isnan(scaled));\n"
        f"    return mix(a + b, scaled, huge);"
    )


# GLSL's mix may compute x + t * (y - x), which overflows where y - x does and
# cancels x away (mix(1e30, 1, 1) can be 0): the language defines lerp as the
# two products, the way the reference computes it.
_LERP = Helper(
    "matc_lerp",
    "x * (1 - t) + y * t (not mix, which may compute x + t * (y - x)); where a term "
    "overflows, the same at 2^-64 of the size, scaled back",
    _lerp_body,
)

HELPER_PARAMS = {
    "matc_lerp": ("x", "y", "t"),
    "matc_divide": ("a", "b"),
    "matc_mod": ("x", "y"),
    "matc_power": ("x", "y"),
    "matc_sqrt": ("x",),
    "matc_log": ("x",),
}

_A, _B = Port("a", doc="first operand"), Port("b", doc="second operand")
_X, _Y = Port("x"), Port("y")


def _math(
    name: str,
    ports: tuple[Port, ...],
    doc: str,
    edges: str,
    glsl: str,
    evaluate: Evaluate,
    **extra: object,
) -> NodeDef:
    return NodeDef(name, ports, doc, edges, glsl, evaluate, **extra)  # type: ignore[arg-type]


NODES: tuple[NodeDef, ...] = (
    _math(
        "add",
        (_A, _B),
        "a + b, component by component.",
        "IEEE: overflow gives ±inf.",
        "{0} + {1}",
        _arith(np.add),
        precedence=PREC_SUM,
        operator="+",
    ),
    _math(
        "subtract",
        (_A, _B),
        "a - b, component by component.",
        "IEEE: overflow gives ±inf.",
        "{0} - {1}",
        _arith(np.subtract),
        precedence=PREC_SUM,
        operator="-",
    ),
    _math(
        "multiply",
        (_A, _B),
        "a * b, component by component.",
        "A constant 0 operand gives 0 whatever the other one is (the other is not "
        "read); otherwise IEEE: overflow gives ±inf, and 0 * inf is NaN, which the "
        "final colour maps to 0.",
        "{0} * {1}",
        _arith(np.multiply),
        precedence=PREC_PRODUCT,
        operator="*",
        absorbing=Absorbing(None, 0.0, 0.0),
    ),
    _math(
        "divide",
        (_A, _B),
        "a / b, component by component.",
        "Where b is 0 (either sign) the result is 0; otherwise IEEE: overflow (a "
        "quotient beyond the 32-bit range) gives ±inf.",
        "matc_divide({0}, {1})",
        _divide,
        operator="/",
        helper=_DIVIDE,
        absorbing=Absorbing(1, 0.0, 0.0),
    ),
    _math(
        "negate",
        (_X,),
        "-x.",
        "Exact; -0 for 0.",
        "-{0}",
        _arith(np.negative),
        precedence=PREC_UNARY,
        operator="-",
    ),
    _math(
        "power",
        (Port("x", doc="base"), Port("y", doc="exponent")),
        "x raised to y.",
        "For x > 0, x^y. For x <= 0 (negative bases, ±0): 1 where y is 0, else 0. "
        "Overflow gives +inf. Subnormal x may be read as 0 by a GPU.",
        "matc_power({0}, {1})",
        _power,
        helper=_POWER,
        absorbing=Absorbing(1, 0.0, 1.0),
    ),
    _math(
        "sqrt", (_X,), "Square root.", "Negative x gives 0.", "matc_sqrt({0})", _sqrt, helper=_SQRT
    ),
    _math(
        "log",
        (_X,),
        "Natural logarithm.",
        "x is clamped to the smallest normal float first, so log(0) and log of a "
        "negative x give -87.33655 (finite).",
        "matc_log({0})",
        _log,
        helper=_LOG,
    ),
    _math(
        "min",
        (_X, _Y),
        "The smaller of x and y.",
        "min(-0, +0) may be either zero.",
        "min({0}, {1})",
        _arith(np.minimum),
    ),
    _math(
        "max",
        (_X, _Y),
        "The larger of x and y.",
        "max(-0, +0) may be either zero.",
        "max({0}, {1})",
        _arith(np.maximum),
    ),
    _math(
        "sign",
        (_X,),
        "-1, 0 or 1 by the sign of x.",
        "sign(+0) = sign(-0) = 0.",
        "sign({0})",
        _arith(np.sign),
    ),
    _math("abs", (_X,), "Absolute value.", "abs(-0) = 0.", "abs({0})", _arith(np.abs)),
    _math(
        "mod",
        (_X, _Y),
        "x modulo y, with the sign of y: x - y * floor(x / y).",
        "Where y is 0 the result is 0, and also where |x / y| >= 2^24 (16777216), "
        "where a 32-bit quotient has no fraction left to give.",
        "matc_mod({0}, {1})",
        _mod,
        helper=_MOD,
        absorbing=Absorbing(1, 0.0, 0.0),
    ),
    _math(
        "clamp",
        (_X, Port("min", default=0.0), Port("max", default=1.0)),
        "x limited to [min, max]; clamp(x) saturates to [0, 1].",
        "Computed as min(max(x, min), max): when min > max the result is max.",
        "min(max({0}, {1}), {2})",
        _clamp,
    ),
    _math(
        "lerp",
        (_X, _Y, Port("t", doc="blend factor")),
        "Linear blend x * (1 - t) + y * t.",
        "t outside [0, 1] extrapolates (it is not clamped). Where a term overflows, both "
        "are computed again at 2^-64 of their size and the sum scaled back (where even "
        "those overflow, with opposite signs, as x + t * (y - x)), so a result in range "
        "is not lost to an overflowing term: lerp(3e38, 2e38, 2) = 1e38. A result beyond "
        "the range gives ±inf.",
        "matc_lerp({0}, {1}, {2})",
        _lerp,
        helper=_LERP,
    ),
    NodeDef(
        kinds.TEXTURE,
        (
            Port("file", PortKind.PATH, doc="image path, relative to the .mat file"),
            Port("uv", PortKind.FIXED, 2, kinds.TEXCOORD, doc="texture coordinates"),
        ),
        "Samples an image at the surface's texture coordinates (or at `uv`): vec4 RGBA.",
        "Coordinates wrap (repeat); filtering is trilinear with mipmaps. Images "
        "without alpha read A = 1.",
        "texture({sampler}, {0})",
        None,
        result_width=4,
        category=Category.TEXTURE,
    ),
    NodeDef(
        kinds.TEXCOORD,
        (),
        "The surface's texture coordinates (vec2).",
        "Mesh data, as given.",
        "TexCoord",
        None,
        result_width=2,
        category=Category.INPUT,
    ),
    *(
        NodeDef(
            kinds.vector(n),
            (),
            f"A {type_name(n)} from components: {n} floats, "
            f"or values whose widths add up to {n}, or one float for every component.",
            "Exact.",
            f"{kinds.vector(n)}({{args}})",
            None,
            result_width=n,
            category=Category.VECTOR,
            arity_variadic=True,
        )
        for n in kinds.VECTOR_WIDTHS
    ),
    NodeDef(
        kinds.CONST,
        (),
        "A constant (a number, a vector literal or a #colour).",
        "Exact.",
        "{value}",
        None,
        category=Category.CONSTANT,
        callable=False,
    ),
    NodeDef(
        kinds.PARAM,
        (),
        "A uniform the host may set; it has a default.",
        "As set by the host.",
        "{name}",
        None,
        category=Category.INPUT,
        callable=False,
    ),
    NodeDef(
        kinds.SWIZZLE,
        (),
        "Components of a value: the R, G, B, A outputs (`.r`, `.rgb`, ...).",
        "Exact.",
        "{0}.{components}",
        None,
        precedence=PREC_ATOM,
        category=Category.VECTOR,
        callable=False,
    ),
)

BY_NAME: dict[str, NodeDef] = {node.name: node for node in NODES}
CALLABLE: dict[str, NodeDef] = {node.name: node for node in NODES if node.callable}

# Names users bring from GLSL, HLSL and other node editors, for "did you mean".
ALIASES = {
    "pow": "power",
    "mix": "lerp",
    "mul": "multiply",
    "sub": "subtract",
    "div": "divide",
    "neg": "negate",
    "fmod": "mod",
    "ln": "log",
    "saturate": "clamp",
    "tex": "texture",
    "sample": "texture",
    "texture2D": "texture",
    "uv": "texcoord",
    "float4": "vec4",
    "float3": "vec3",
    "float2": "vec2",
    "minimum": "min",
    "maximum": "max",
}


def lookup(name: str) -> NodeDef | None:
    return CALLABLE.get(name)


def is_pure(node: NodeDef) -> bool:
    """A node whose value depends only on its arguments (so it can be folded)."""
    return node.evaluate is not None
