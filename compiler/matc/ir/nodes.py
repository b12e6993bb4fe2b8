"""The node library: one table that every stage reads.

Each NodeDef says what a node is called, its ports (with types and defaults), its
documentation and its result at the edges of its domain, and how the float64
reference evaluator computes it: semantics only. The checker, the constant
folder, the evaluator, the graph view, the language server and docs/language.md
take their facts from here; how a target writes a node is that backend's own
table (matc.backends.glsl.implementations), and tests/test_node_library.py holds
every backend's table to this one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from functools import cached_property

import numpy as np
import numpy.typing as npt

from matc.ir import kinds, noise
from matc.ir.types import FLOAT32_MIN_NORMAL, FloatArray, promote_array, type_name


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


@dataclass(frozen=True)
class Shape:
    """How a node's widths relate, read by check (the widths), evaluate (the
    promotion), narrow (which components a node reads) and every backend.

    The operand width is the widest generic argument's: every generic argument
    is promoted to it, and a fixed port takes its own width. The result is the
    operand width, or `width` where the shape gives one. An elementwise node
    computes component i of its result from component i of each generic
    argument, so it narrows; any other node reads its arguments whole."""

    name: str
    width: int = 0  # the result's width; 0: the operand width
    elementwise: bool = False

    def result(self, operand: int) -> int:
        """The result's width over arguments promoted to `operand` components."""
        return self.width or operand

    def reads(self, port: Port, read: int, arg_width: int) -> int:
        """How many leading components of an argument at `port` (`arg_width`
        wide) the node reads where its users read `read` of its result."""
        if self.elementwise and port.kind is PortKind.GENERIC:
            return min(arg_width, read)
        return arg_width


# Result as wide as the widest generic argument, component i from component i.
ELEMENTWISE = Shape("elementwise", elementwise=True)
# Generic arguments promoted to the widest, every component read; a float result.
REDUCTION = Shape("reduction", width=1)
# Result as wide as the widest generic argument, each component computed from
# every component (normalize, reflect): it does not narrow, it is cut.
VECTOR = Shape("vector")


def fixed(width: int) -> Shape:
    """A result of its own width (a texture's vec4, texcoord's vec2)."""
    return Shape(f"fixed {type_name(width)}", width=width)


def operand_width(ports: Sequence[Port], widths: Sequence[int]) -> int:
    """The width the generic arguments are promoted to: the widest of them."""
    generic = (w for p, w in zip(ports, widths, strict=True) if p.kind is PortKind.GENERIC)
    return max(generic, default=1)


def port_width(port: Port, operand: int) -> int:
    """The width an argument at `port` is promoted to."""
    return port.width if port.kind is PortKind.FIXED else operand


class Category(Enum):
    """What the graph view and the language server call the node."""

    CONSTANT = "constant"
    INPUT = "input"
    TEXTURE = "texture"
    MATH = "math"
    VECTOR = "vector"


Evaluate = Callable[..., FloatArray]


@dataclass(frozen=True)
class Decision:
    """A node's value decided by constant arguments whatever the others are: the
    folder folds it, and the other inputs are left out."""

    value: FloatArray | None  # None: the value is argument `chosen`'s, not a constant
    by: tuple[int, ...] = ()  # the positions whose constant absorbs the rest (the 0 of x * 0)
    # the position of the argument the node's value is (promoted to its width):
    # a conditional whose constant condition picks a branch; the folder forwards it
    chosen: int | None = None


# (the node's width, each argument's constant value or None) -> the decision, if any
Decide = Callable[[int, Sequence["FloatArray | None"]], Decision | None]


def absorbing(port: int | None, value: float, result: float) -> Decide:
    """The rule of a constant argument that decides the result alone: where that
    argument (any, for None) is `value` in every component, the node is `result`."""

    def decide(width: int, args: Sequence[FloatArray | None]) -> Decision | None:
        positions = range(len(args)) if port is None else [port]
        by = tuple(p for p in positions if _all_equal(args[p], width, value))
        return Decision(np.full(width, result), by) if by else None

    return decide


def _all_equal(arg: FloatArray | None, width: int, value: float) -> bool:
    return arg is not None and arg.shape[-1] in (1, width) and bool((arg == value).all())


def _decide_lerp(width: int, args: Sequence[FloatArray | None]) -> Decision | None:
    """x * (1 - t) + y * t is x at t = 0 and y at t = 1 (towards a constant end)."""
    x, y, t = args
    if t is None:
        return None
    t = promote_array(t, width)  # a narrower t's padding takes part: vec2(1, 1) is (1, 1, 0)
    for end, chosen in ((0.0, x), (1.0, y)):
        if chosen is not None and bool((t == end).all()):
            return Decision(promote_array(chosen, width))
    return None


def _decide_clamp(width: int, args: Sequence[FloatArray | None]) -> Decision | None:
    """min(max(x, lo), hi) is hi wherever lo >= hi."""
    lo, hi = args[1], args[2]
    if lo is None or hi is None:
        return None
    lo, hi = promote_array(lo, width), promote_array(hi, width)
    return Decision(hi) if bool((lo >= hi).all()) else None


Compare = Callable[..., npt.NDArray[np.bool_]]  # the condition's arguments -> where it holds

# select's mask picks its first branch where it is above one half.
SELECT_THRESHOLD = 0.5


def _above_half(mask: FloatArray) -> npt.NDArray[np.bool_]:
    return mask > SELECT_THRESHOLD


def _decide_pick(compare: Compare, condition: int) -> Decide:
    """A conditional's rule: where its first `condition` arguments are constants
    and `compare` of them comes out the same in every component, the node is
    the branch that picks (the next argument where it holds, else the one
    after), a constant where that branch is one: the folder forwards it."""

    def decide(width: int, args: Sequence[FloatArray | None]) -> Decision | None:
        known = [a for a in args[:condition] if a is not None]
        if len(known) < condition:
            return None
        with np.errstate(invalid="ignore"):
            holds = compare(*(promote_array(a, width) for a in known))
        for outcome, branch in ((True, condition), (False, condition + 1)):
            if bool((holds == outcome).all()):
                value = args[branch]
                constant = None if value is None else promote_array(value, width)
                return Decision(constant, tuple(range(condition)), chosen=branch)
        return None

    return decide


def _pick(compare: Compare, condition: int) -> Evaluate:
    """The conditional's reference: the branch each component's comparison picks
    (a selection: an infinite or NaN branch not picked never reaches the result)."""

    def evaluate(*args: FloatArray) -> FloatArray:
        with np.errstate(invalid="ignore"):
            holds = compare(*args[:condition])
        result: FloatArray = np.where(holds, args[condition], args[condition + 1])
        return result

    return evaluate


@dataclass(frozen=True)
class NodeDef:
    name: str
    ports: tuple[Port, ...]
    doc: str
    edges: str  # the result at the edges, in the words the reference uses
    evaluate: Evaluate | None  # None: a source whose value comes from outside
    shape: Shape = ELEMENTWISE
    category: Category = Category.MATH
    operator: str | None = None  # infix/prefix sugar, if any
    callable: bool = True  # False for nodes only literals and names create
    arity_variadic: bool = False  # vec2/vec3/vec4 constructors
    decide: Decide | None = None  # constants that decide the value alone
    # the decide rule may make the node one of its arguments (a conditional's
    # branch, Decision.chosen), which the folder forwards
    chooses: bool = False
    examples: tuple[str, ...] = field(default_factory=tuple)

    @property
    def result_width(self) -> int | None:
        """The result's width where the shape fixes it, else None."""
        return self.shape.width or None

    @cached_property
    def fixed_widths(self) -> tuple[int, ...]:
        """Each value port's width if it is fixed, else 0 (a generic port takes the
        operand width): what check and the backends read per node, precomputed."""
        return tuple(p.width if p.kind is PortKind.FIXED else 0 for p in self.value_ports)

    @cached_property
    def value_ports(self) -> tuple[Port, ...]:
        """The ports that take a value (not a file path): the node's arguments."""
        return tuple(p for p in self.ports if p.kind is not PortKind.PATH)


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


FRACT_INTEGER_LIMIT = 8388608.0  # 2^23: every 32-bit float this large is an integer


def _fract(x: FloatArray) -> FloatArray:
    with np.errstate(all="ignore"):
        return np.where(np.abs(x) < FRACT_INTEGER_LIMIT, x - np.floor(x), 0.0)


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
    """The value, with what would round to +-inf in 32 bits made +-inf and what
    would round to 0 (below half the least subnormal, 2^-150) made a zero of its
    sign: float64 precision, float32 range, so overflow and underflow happen
    where the GPU's do (power(86.6, -66) is 0 there, so normalize of it is 0,
    not sign(1e-128) = 1)."""
    array = np.asarray(value, dtype=np.float64)
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        narrow = array.astype(np.float32)
    # The 32-bit rounding keeps the sign: where it is ±0 or ±inf, that is the
    # value (also where the value already was); NaN stays NaN. 4 us a call
    # against 5.5 for the overflow test alone before: fold calls it per node.
    result: FloatArray = np.where((narrow == 0.0) | np.isinf(narrow), narrow, array)
    return result


def _lerp(x: FloatArray, y: FloatArray, t: FloatArray) -> FloatArray:
    """matc_lerp, step by step in the float32 range (see _lerp_body)."""
    r = float32_range
    with np.errstate(all="ignore"):
        a, b = x * (1.0 - t), y * t
        huge = (np.abs(a) > LERP_HUGE) | (np.abs(b) > LERP_HUGE)  # a NaN term is never huge
        scaled = (r(r(x * LERP_DOWN) * (1.0 - t)) + r(r(y * LERP_DOWN) * t)) * LERP_UP
        offset = x + r(t * r(y - x))
        result: FloatArray = np.where(huge, np.where(np.isnan(scaled), offset, scaled), a + b)
    return result


def _clamp(x: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    return np.minimum(np.maximum(x, lo), hi)


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """The sum of the products, each product in the float32 range (so 1e20 * 1e20
    overflows where the GPU's does), the sum in float64 rounded to that range."""
    r = float32_range
    with np.errstate(all="ignore"):
        return r(np.sum(r(a * b), axis=-1, keepdims=True))


# length's helpers sum the squares again at 2^-80 (or 2^80) of the vector's
# size where their sum is past LENGTH_HUGE (or under LENGTH_TINY, where squares
# flushed to 0 would be more than 2^-23 of it), and scale the root back: a
# power of two is exact, so the result is the length wherever it is in range.
LENGTH_HUGE, LENGTH_TINY = 1.0e38, 1.0e-30
LENGTH_DOWN, LENGTH_UP = 2.0**-80, 2.0**80


def _length(x: FloatArray) -> FloatArray:
    """sqrt(x.x^2 + x.y^2 + ...) of the components scaled by the largest size
    (so no square overflows or underflows, even in float64), rounded to the
    float32 range: inf only where the length itself is past it."""
    r = float32_range
    with np.errstate(all="ignore"):
        size = np.max(np.abs(x), axis=-1, keepdims=True)  # NaN where a component is
        scale = np.where((size > 0.0) & np.isfinite(size), size, 1.0)
        return r(scale * np.sqrt(np.sum(np.square(x / scale), axis=-1, keepdims=True)))


def _distance(a: FloatArray, b: FloatArray) -> FloatArray:
    """length(a - b), the difference in the float32 range: a component past it
    is ±inf on the GPU too, and so is the distance, which is at least as large."""
    with np.errstate(all="ignore"):
        return _length(float32_range(a - b))


def _normalize(x: FloatArray) -> FloatArray:
    """x / length(x), of the components scaled by the largest size (so nothing
    overflows or underflows); where a component is infinite, the direction of
    the infinite components (each ±1, the others 0); 0 at zero length; NaN where
    a component is NaN (and no component is infinite)."""
    with np.errstate(all="ignore"):
        infinite = np.isinf(x)
        x = np.where(infinite.any(axis=-1, keepdims=True), np.where(infinite, np.sign(x), 0.0), x)
        size = np.max(np.abs(x), axis=-1, keepdims=True)  # NaN where a component is
        scaled = x / np.where((size > 0.0) & np.isfinite(size), size, 1.0)
        norm = np.sqrt(np.sum(np.square(scaled), axis=-1, keepdims=True))
        return np.where(norm == 0.0, 0.0, scaled / np.where(norm == 0.0, 1.0, norm))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """The cross product of two vec3s, IEEE (in float64: the GPU's may overflow sooner)."""
    with np.errstate(all="ignore"):
        result: FloatArray = np.cross(a, b)
    return result


def _reflect(i: FloatArray, n: FloatArray) -> FloatArray:
    """GLSL's i - 2 * dot(n, i) * n."""
    with np.errstate(all="ignore"):
        result: FloatArray = i - 2.0 * np.sum(n * i, axis=-1, keepdims=True) * n
    return result


def _refract(i: FloatArray, n: FloatArray, eta: FloatArray) -> FloatArray:
    """GLSL's formula: k = 1 - eta^2 (1 - dot(n, i)^2); 0 where k < 0, else
    eta * i - (eta * dot(n, i) + sqrt(k)) * n."""
    with np.errstate(all="ignore"):
        d = np.sum(n * i, axis=-1, keepdims=True)
        k = 1.0 - eta * eta * (1.0 - d * d)
        bent = eta * i - (eta * d + np.sqrt(np.maximum(k, 0.0))) * n
        return np.where(k < 0.0, 0.0, bent)


# The colour conversions read and write RGB; a vec4's alpha passes through,
# a float or vec2 is converted promoted to a vec3 (a vec2 padded with 0) and
# the result cut to its width (so the MaterialX color3 and color4 forms are one node).
HSV_GREY = 0.0001  # hsvtorgb: a saturation below this is grey (MaterialX's)


def _on_rgb(convert: Callable[[FloatArray], FloatArray]) -> Evaluate:
    def evaluate(x: FloatArray) -> FloatArray:
        width = x.shape[-1]
        rgb = promote_array(x, 3) if width < 3 else x[..., :3]
        with np.errstate(all="ignore"):
            result = float32_range(convert(rgb))
        if width == 4:
            return np.concatenate([result, x[..., 3:]], axis=-1)
        return result[..., :width]

    return evaluate


def _rgb_to_hsv(c: FloatArray) -> FloatArray:
    """MaterialX's mx_rgbtohsv (Foley & van Dam) in float64: v the largest
    component, s the chroma over it (0 unless it is positive), h by the sector
    of the largest component, in [0, 1)."""
    r, g, b = c[..., 0:1], c[..., 1:2], c[..., 2:3]
    top, delta = np.max(c, axis=-1, keepdims=True), np.ptp(c, axis=-1, keepdims=True)
    s = np.where(top > 0.0, delta / np.where(top > 0.0, top, 1.0), 0.0)
    safe = np.where(delta > 0.0, delta, 1.0)
    h = np.where(
        r >= top, (g - b) / safe, np.where(g >= top, 2.0 + (b - r) / safe, 4.0 + (r - g) / safe)
    )
    h = h / 6.0
    h = np.where(s > 0.0, np.where(h < 0.0, h + 1.0, h), 0.0)
    return np.concatenate([h, s, top], axis=-1)


def _hsv_to_rgb(c: FloatArray) -> FloatArray:
    """MaterialX's mx_hsvtorgb (Foley & van Dam): the hue wraps (as fract: 0
    where no fraction is left), six sectors, grey below a saturation of 0.0001."""
    h, s, v = c[..., 0:1], c[..., 1:2], c[..., 2:3]
    h6 = 6.0 * _fract(h)
    h6 = np.where(h6 >= 6.0, 0.0, h6)  # x - floor(x) rounds to 1 for a tiny negative x
    sector, f = np.floor(h6), h6 - np.floor(h6)
    p, q, t = v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f))
    sectors = [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)]
    rgb = np.concatenate(sectors[5], axis=-1)
    for index in range(4, -1, -1):
        rgb = np.where(sector < index + 1, np.concatenate(sectors[index], axis=-1), rgb)
    return np.where(s < HSV_GREY, np.concatenate([v, v, v], axis=-1), rgb)


# ---- issue 13's math primitives ----


def _step(edge: FloatArray, x: FloatArray) -> FloatArray:
    """1 where x >= edge, else 0: a comparison, so also 0 where either is NaN."""
    with np.errstate(invalid="ignore"):
        return np.where(x >= edge, 1.0, 0.0)


def _log2(x: FloatArray) -> FloatArray:
    return np.log2(np.maximum(x, FLOAT32_MIN_NORMAL))


def _float32_ranged(op: Callable[[FloatArray], FloatArray]) -> Evaluate:
    """A float64 numpy function whose result is rounded to the float32 range
    (exp(89) is +inf, as on the GPU); quiet about overflow and NaN."""

    def evaluate(x: FloatArray) -> FloatArray:
        with np.errstate(all="ignore"):
            return float32_range(op(x))

    return evaluate


def _clamped(op: Callable[[FloatArray], FloatArray]) -> Evaluate:
    """op of x clamped to [-1, 1] first (asin, acos)."""

    def evaluate(x: FloatArray) -> FloatArray:
        return op(np.clip(x, -1.0, 1.0))

    return evaluate


def _atan2(y: FloatArray, x: FloatArray) -> FloatArray:
    """IEEE atan2, with 0 where y and x are both zero (of any sign)."""
    with np.errstate(all="ignore"):
        return np.where((y == 0.0) & (x == 0.0), 0.0, np.arctan2(y, x))


def _smoothstep(edge0: FloatArray, edge1: FloatArray, x: FloatArray) -> FloatArray:
    """t * t * (3 - 2t) of t = clamp((x - edge0) / (edge1 - edge0)), 0 where the
    edges are equal: float64 holds every difference of 32-bit floats, as the
    helpers' halving does where a 32-bit difference overflows."""
    t = np.clip(_divide(x - edge0, edge1 - edge0), 0.0, 1.0)  # NaN stays NaN
    result: FloatArray = t * t * (3.0 - 2.0 * t)
    return result


# sin's and cos's edges text (a GPU reduces the angle in 32 bits).
_PERIODIC = (
    "In [-1, 1] for finite x. A GPU reduces x to one period in 32-bit floats: the result "
    "is within 2^-11 of {name}(x) for |x| <= 2^16 (65536), and past that only somewhere in "
    "[-1, 1] (llvmpipe gives ±1 from about 1e8 on). {name}(±inf) is NaN, which the final "
    "colour maps to 0."
)


def _arith(op: Callable[..., FloatArray]) -> Evaluate:
    """An IEEE numpy operation, quiet about overflow (the result says it)."""

    def evaluate(*args: FloatArray) -> FloatArray:
        with np.errstate(all="ignore"):
            return op(*args)

    return evaluate


_A, _B = Port("a", doc="first operand"), Port("b", doc="second operand")
_X, _Y = Port("x"), Port("y")


def _math(
    name: str,
    ports: tuple[Port, ...],
    doc: str,
    edges: str,
    evaluate: Evaluate,
    **extra: object,
) -> NodeDef:
    return NodeDef(name, ports, doc, edges, evaluate, **extra)  # type: ignore[arg-type]


# ---- procedural noise (matc.ir.noise: MaterialX's algorithms and hashing) ----

_COORDINATES = (
    "Each coordinate component that is NaN is taken as 0, and every other one is clamped "
    "to [-2^23, 2^23] (±inf included) before its cell is found, so the integer conversion "
    "is defined on every target; past 2^23 no 32-bit float has a fraction left."
)
_TEXCOORD = Port(
    "texcoord", PortKind.FIXED, 2, kinds.TEXCOORD, doc="the 2D point (the texture coordinates)"
)
_POSITION = Port("position", PortKind.FIXED, 3, doc="the 3D point")
_AMPLITUDE = Port("amplitude", default=1.0, doc="what the noise is multiplied by")
_JITTER = Port(
    "jitter", PortKind.FIXED, 1, 1.0, doc="how far each feature point strays (0: a grid)"
)


def _perlin_node(name: str, point: Port, offset: tuple[float, ...]) -> NodeDef:
    moved = ", ".join(f"{v:g}" for v in offset)
    return NodeDef(
        name,
        (point, _AMPLITUDE, Port("pivot", default=0.0, doc="what is added after")),
        f"Perlin gradient noise of the {point.name} (MaterialX's {name}, its "
        "mx_perlin_noise with its lookup3 hashing), times amplitude plus pivot; as wide as "
        "the wider of amplitude and pivot. A float is the float noise, a vec2 and a vec3 "
        "the vec3 noise (cut to 2), a vec4 the vec3 noise and the float noise of the "
        f"point moved by ({moved}). The noise is about [-1, 1], 0 at every integer point.",
        f"{_COORDINATES} IEEE through noise * amplitude + pivot: overflow gives ±inf, "
        "and an infinite amplitude ±inf, or NaN at a lattice point, where the noise is 0.",
        noise.perlin_node,
        shape=VECTOR,
    )


def _cell_node(name: str, point: Port) -> NodeDef:
    return NodeDef(
        name,
        (point,),
        f"Cell noise (MaterialX's {name}, mx_cell_noise_float): one value in [0, 1] per "
        f"integer cell of the {point.name}, the cell's lookup3 hash as a 32-bit float over "
        "2^32.",
        f"{_COORDINATES} Always in [0, 1].",
        noise.cell,
        shape=fixed(1),
    )


def _worley_node(name: str, point: Port) -> NodeDef:
    return NodeDef(
        name,
        (point, _JITTER),
        f"Worley (Voronoi) noise (MaterialX's {name}, style distance, its default "
        "Euclidean metric): (F1, F2), the distances from the point to the nearest and the "
        "second-nearest feature point, one per integer cell, placed in its cell by the "
        "cell's hash scaled by jitter about the centre. Take .x for MaterialX's float "
        "result.",
        f"{_COORDINATES} Only the cells around the point's own are searched (MaterialX's "
        "rule), so a jitter above 1 may miss a nearer point. A distance that is NaN or "
        "past 1000 (an infinite or NaN jitter) is never the nearest: with none found a "
        "distance is 1000.",
        noise.worley,
        shape=fixed(2),
    )


def _fractal_node(name: str, point: Port, offset: tuple[float, ...]) -> NodeDef:
    moved = ", ".join(f"{v:g}" for v in offset)
    return NodeDef(
        name,
        (
            point,
            _AMPLITUDE,
            Port("octaves", PortKind.FIXED, 1, 3.0, doc="how many noises are summed, 1-16"),
            Port("lacunarity", PortKind.FIXED, 1, 2.0, doc="each octave's frequency factor"),
            Port("diminish", PortKind.FIXED, 1, 0.5, doc="each octave's amplitude factor"),
        ),
        f"Fractal noise (MaterialX's {name}, mx_fractal_noise): the sum over the octaves "
        "of the Perlin noise of the point, the first at amplitude 1, each next one at "
        "the point times lacunarity and the amplitude times diminish; the sum times "
        "amplitude, as wide as amplitude. A float is the float sum, a vec2 two float sums "
        f"(the second of the point moved by ({moved})), a vec3 the vec3 sum, a vec4 the "
        "vec3 sum and the moved float sum. octaves is floored and clamped to [1, 16] (the "
        "language has no integer type): 0, negative and NaN octaves are 1.",
        f"{_COORDINATES} The rule holds at every octave, so a point that lacunarity "
        "carries past 2^23 stays at the clamp (a NaN lacunarity makes the point 0). A NaN "
        "diminish is 0, and diminish, each octave's amplitude, each term and the running "
        "sum are clamped to ±1e38, so the sum is finite for every input; the product with "
        "amplitude is IEEE's: overflow gives ±inf, and an infinite or NaN amplitude ±inf "
        "or NaN.",
        noise.fractal_node,
        shape=VECTOR,
    )


_PROCEDURAL: tuple[NodeDef, ...] = (
    _perlin_node("noise2d", _TEXCOORD, noise.NOISE_OFFSET_2D),
    _perlin_node("noise3d", _POSITION, noise.NOISE_OFFSET_3D),
    _cell_node("cellnoise2d", _TEXCOORD),
    _cell_node("cellnoise3d", _POSITION),
    _worley_node("worleynoise2d", _TEXCOORD),
    _worley_node("worleynoise3d", _POSITION),
    _fractal_node("fractal2d", _TEXCOORD, noise.FRACTAL_OFFSET_2D),
    _fractal_node("fractal3d", _POSITION, noise.FRACTAL_OFFSET_3D),
)


NODES: tuple[NodeDef, ...] = (
    _math(
        "add",
        (_A, _B),
        "a + b, component by component.",
        "IEEE: overflow gives ±inf.",
        _arith(np.add),
        operator="+",
    ),
    _math(
        "subtract",
        (_A, _B),
        "a - b, component by component.",
        "IEEE: overflow gives ±inf.",
        _arith(np.subtract),
        operator="-",
    ),
    _math(
        "multiply",
        (_A, _B),
        "a * b, component by component.",
        "A constant 0 operand gives 0 whatever the other one is (the other is not "
        "read); otherwise IEEE: overflow gives ±inf, and 0 * inf is NaN, which the "
        "final colour maps to 0.",
        _arith(np.multiply),
        operator="*",
        decide=absorbing(None, 0.0, 0.0),
    ),
    _math(
        "divide",
        (_A, _B),
        "a / b, component by component.",
        "Where b is 0 (either sign) the result is 0; otherwise IEEE: overflow (a "
        "quotient beyond the 32-bit range) gives ±inf.",
        _divide,
        operator="/",
        decide=absorbing(1, 0.0, 0.0),
    ),
    _math(
        "negate",
        (_X,),
        "-x.",
        "Exact; -0 for 0.",
        _arith(np.negative),
        operator="-",
    ),
    _math(
        "power",
        (Port("x", doc="base"), Port("y", doc="exponent")),
        "x raised to y.",
        "For x > 0, x^y. For x <= 0 (negative bases, ±0): 1 where y is 0, else 0. "
        "Overflow gives +inf. Subnormal x may be read as 0 by a GPU.",
        _power,
        decide=absorbing(1, 0.0, 1.0),
    ),
    _math("sqrt", (_X,), "Square root.", "Negative x gives 0.", _sqrt),
    _math(
        "log",
        (_X,),
        "Natural logarithm.",
        "x is clamped to the smallest normal float first, so log(0) and log of a "
        "negative x give -87.33655 (finite).",
        _log,
    ),
    _math(
        "min",
        (_X, _Y),
        "The smaller of x and y.",
        "min(-0, +0) may be either zero.",
        _arith(np.minimum),
    ),
    _math(
        "max",
        (_X, _Y),
        "The larger of x and y.",
        "max(-0, +0) may be either zero.",
        _arith(np.maximum),
    ),
    _math(
        "sign",
        (_X,),
        "-1, 0 or 1 by the sign of x.",
        "sign(+0) = sign(-0) = 0.",
        _arith(np.sign),
    ),
    _math("abs", (_X,), "Absolute value.", "abs(-0) = 0.", _arith(np.abs)),
    _math(
        "fract",
        (_X,),
        "The fractional part x - floor(x), in [0, 1).",
        "Where |x| >= 2^23 (8388608), where every 32-bit float is an integer, and where x "
        "is ±inf or NaN, the result is 0. A negative x so close to 0 that x - floor(x) "
        "rounds to 1 gives 1; a subnormal x may be read as 0 by a GPU.",
        _fract,
    ),
    _math(
        "mod",
        (_X, _Y),
        "x modulo y, with the sign of y: x - y * floor(x / y).",
        "Where y is 0 the result is 0, and also where |x / y| >= 2^24 (16777216), "
        "where a 32-bit quotient has no fraction left to give.",
        _mod,
        decide=absorbing(1, 0.0, 0.0),
    ),
    _math(
        "clamp",
        (_X, Port("min", default=0.0), Port("max", default=1.0)),
        "x limited to [min, max]; clamp(x) saturates to [0, 1].",
        "Computed as min(max(x, min), max): when min > max the result is max.",
        _clamp,
        decide=_decide_clamp,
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
        _lerp,
        decide=_decide_lerp,
    ),
    _math(
        "dot",
        (_A, _B),
        "The dot product a.x * b.x + a.y * b.y + ...: a float. The arguments are promoted "
        "to the wider one's width, so dot(2, v) is 2 * (v.x + v.y + v.z).",
        "IEEE: a product or the sum that overflows gives ±inf; inf * 0, and products that "
        "overflow with opposite signs, give NaN, which the final colour maps to 0.",
        _dot,
        shape=REDUCTION,
    ),
    _math(
        "length",
        (Port("x", doc="the vector"),),
        "The length sqrt(x.x * x.x + x.y * x.y + ...): a float; of a float, abs(x).",
        "Defined everywhere and never overflowing on the way: where the squares would "
        "overflow or underflow the 32-bit range, the vector is scaled by a power of two "
        "first, so length(vec2(3e20, 4e20)) = 5e20 and length(vec2(3e-30, 4e-30)) = 5e-30. "
        "+inf only where the length itself is past the range (a component is ±inf, or "
        "length(vec2(3e38, 3e38))); NaN where a component is NaN, which the final colour "
        "maps to 0. A subnormal component may be read as 0 by a GPU.",
        _length,
        shape=REDUCTION,
    ),
    _math(
        "distance",
        (Port("a", doc="one point"), Port("b", doc="the other point")),
        "The distance between the points a and b, length(a - b): a float; of floats, abs(a - b).",
        "As length of a - b, never overflowing on the way: distance(vec2(3e20, 0), "
        "vec2(0, -4e20)) = 5e20. +inf only where the distance itself is past the range "
        "(distance(3e38, -3e38), an infinite component); NaN where a component is NaN or "
        "both are the same infinity (inf - inf), which the final colour maps to 0.",
        _distance,
        shape=REDUCTION,
    ),
    _math(
        "normalize",
        (Port("x", doc="the vector"),),
        "x scaled to length 1, x / length(x), as wide as x; of a float, its sign (-1, 0 or 1).",
        "Defined everywhere, never overflowing on the way: the vector is scaled by a power of "
        "two first where its squares would overflow or underflow the 32-bit range, so "
        "normalize(vec2(3e20, 4e20)) = (0.6, 0.8) and normalize(vec2(3e-30, 4e-30)) = (0.6, "
        "0.8). The zero vector gives the zero vector. Where a component is ±inf the result is "
        "the direction of the infinite components alone (each ±1, the rest 0, normalized): "
        "normalize(vec3(inf, 5, -inf)) = (0.7071, 0, -0.7071). NaN where a component is NaN "
        "and none is infinite, which the final colour maps to 0. A subnormal component may be "
        "read as 0 by a GPU.",
        _normalize,
        shape=VECTOR,
    ),
    _math(
        "cross",
        (
            Port("a", PortKind.FIXED, 3, doc="the first vec3"),
            Port("b", PortKind.FIXED, 3, doc="the second vec3"),
        ),
        "The cross product a × b of two vec3s: a vec3 at right angles to both. A float "
        "splats (cross(s, v) = s * (v.z - v.y, v.x - v.z, v.y - v.x)) and a vec2 is padded "
        "with 0 (so cross of two vec2s is (0, 0, the 2D cross product)); a vec4 is E022: "
        "pick .xyz.",
        "IEEE: a product that overflows gives ±inf; inf * 0, and products that overflow with "
        "the same sign in a difference (inf - inf), give NaN, which the final colour maps to "
        "0. The reference computes in float64, so where a GPU's product overflows and the "
        "reference's does not they differ.",
        _cross,
        shape=fixed(3),
    ),
    _math(
        "reflect",
        (
            Port("i", doc="the incident direction"),
            Port("n", doc="the surface normal, expected normalised"),
        ),
        "The direction i reflected about the plane with normal n: i - 2 * dot(n, i) * n "
        "(GLSL's reflect), as wide as the wider argument. n is not normalised by the node: "
        "a normal of length other than 1 scales the change (normalize(n) first).",
        "IEEE through GLSL's formula: finite for finite arguments while dot(n, i) * n stays "
        "in the 32-bit range; where a term overflows a GPU gives ±inf (NaN where an overflow "
        "meets a 0 component of n, or inf - inf), which the final colour maps to 0, while "
        "the reference computes in float64.",
        _reflect,
        shape=VECTOR,
    ),
    _math(
        "refract",
        (
            Port("i", doc="the incident direction, expected normalised"),
            Port("n", doc="the surface normal, expected normalised"),
            Port("eta", PortKind.FIXED, 1, doc="the ratio of indices of refraction"),
        ),
        "The direction i refracted through the surface with normal n and index ratio eta "
        "(GLSL's refract): with k = 1 - eta * eta * (1 - dot(n, i)^2), eta * i - (eta * "
        "dot(n, i) + sqrt(k)) * n, as wide as the wider of i and n; eta is a float. i and n "
        "are expected normalised (the formula assumes it; the node does not normalise them).",
        "Total internal reflection (k < 0) gives the zero vector, as GLSL's: "
        "refract(vec2(0.8, -0.6), vec2(0, 1), 1.5) = (0, 0). eta = 0 gives -n; eta = 1 "
        "gives i where i and n are normalised and dot(n, i) <= 0. IEEE elsewhere: where a "
        "term overflows the 32-bit range (eta or dot(n, i) past about 1e19) a GPU gives "
        "±inf or NaN, which the final colour maps to 0, while the reference computes in "
        "float64.",
        _refract,
        shape=VECTOR,
    ),
    *(
        _math(
            name,
            (
                Port("value1", doc="the value compared"),
                Port("value2", doc="what it is compared with"),
                Port("in1", doc=f"the result where value1 {op} value2"),
                Port("in2", doc="the result elsewhere"),
            ),
            f"in1 where value1 {op} value2, else in2 (MaterialX's {name}), component by "
            "component. All four ports are generic: a float condition (MaterialX's value1 and "
            "value2 are floats) picks whole vectors, a vector one picks each component, and "
            "narrower arguments are promoted as everywhere.",
            f"A selection, exact: the branch not picked never reaches the result, so an "
            f"infinite or NaN branch is harmless where the other is picked (a blend would give "
            f"NaN there). {nan} Where value1 and value2 are constants that pick the same branch "
            f"in every component, the folder makes the node that branch and leaves the other "
            f"out of the shader. A subnormal value1 or value2 may be read as 0 by a GPU, which "
            f"can change the comparison.",
            _pick(compare, 2),
            decide=_decide_pick(compare, 2),
            chooses=True,
        )
        for name, op, compare, nan in (
            (
                "ifgreater",
                ">",
                np.greater,
                "Where value1 or value2 is NaN the comparison is false: in2.",
            ),
            (
                "ifgreatereq",
                ">=",
                np.greater_equal,
                "Where value1 or value2 is NaN the comparison is false: in2.",
            ),
            (
                "ifequal",
                "==",
                np.equal,
                "0 equals -0, and NaN equals nothing, itself included: in2.",
            ),
        )
    ),
    _math(
        "select",
        (
            Port("mask", doc="picks a where above 0.5"),
            Port("a", doc="the result where mask > 0.5"),
            Port("b", doc="the result elsewhere"),
        ),
        "a where mask > 0.5, else b, component by component: a float mask picks whole "
        "vectors, a vector mask each component (a 0/1 mask from step picks exactly).",
        "A selection, exact, never a blend: the branch not picked never reaches the result, "
        "so select(1, x, inf) = x where lerp(x, inf, 0) would be NaN. mask = 0.5 exactly "
        "gives b, and so does a NaN mask (the comparison is false). Where mask is a constant "
        "that picks the same branch in every component, the folder makes the node that "
        "branch and leaves the other out of the shader. A subnormal mask is below 0.5 "
        "either way.",
        _pick(_above_half, 1),
        decide=_decide_pick(_above_half, 1),
        chooses=True,
    ),
    _math(
        "rgbtohsv",
        (Port("in", doc="the colour (RGB; a vec4's alpha is kept)"),),
        "The colour as hue, saturation and value (MaterialX's rgbtohsv, Foley & van Dam): "
        "v is the largest component, s the chroma (largest - smallest) over v, h the hue "
        "in [0, 1) (0 red, 1/3 green, 2/3 blue). A vec4's alpha passes through; a float "
        "or vec2 is converted as the vec3 it promotes to, the result cut to its width.",
        "Defined for every finite colour, negative and > 1 components too: where v <= 0, "
        "or all components are equal, s and h are 0 (rgbtohsv(-1, -2, -3) = (0, 0, -1)); s "
        "may exceed 1 where a component is negative (rgbtohsv(2, -1, 0) = (17/18, 1.5, 2)). "
        "The differences are taken of the halves, so none overflows: rgbtohsv(3e38, -3e38, "
        "0) = (11/12, 2, 3e38). A ±inf component gives NaN (inf / inf), which the final "
        "colour maps to 0; a NaN component an unspecified value (GLSL's min and max leave "
        "NaN open); a component below 2^-125 may be read as 0 by a GPU.",
        _on_rgb(_rgb_to_hsv),
        shape=VECTOR,
    ),
    _math(
        "hsvtorgb",
        (Port("in", doc="hue, saturation, value (a vec4's alpha is kept)"),),
        "The colour of a hue, saturation and value (MaterialX's hsvtorgb, Foley & van Dam), "
        "rgbtohsv's inverse. A vec4's alpha passes through; a float or vec2 is converted as "
        "the vec3 it promotes to, the result cut to its width.",
        "Defined at every input: the hue wraps (hsvtorgb(1.25, 1, 1) = hsvtorgb(0.25, 1, 1) "
        "= (0.5, 1, 0)), as fract: ±inf, NaN and |h| >= 2^23 are hue 0, and a tiny negative "
        "hue whose fraction rounds to 1 is hue 0 too (MaterialX's gives magenta there); a "
        "saturation below 0.0001 (negative too) gives the grey (v, v, v); s > 1 and negative "
        "v give out-of-gamut colours by the same formula (hsvtorgb(0, 2, 1) = (1, -1, -1)). "
        "IEEE where v * (1 - s) overflows, which gives ±inf.",
        _on_rgb(_hsv_to_rgb),
        shape=VECTOR,
    ),
    _math(
        "floor",
        (_X,),
        "The largest integer not above x.",
        "Exact: an integer x (every x with |x| >= 2^23) is itself, ±inf stays ±inf; "
        "floor(-0.5) = -1.",
        _arith(np.floor),
    ),
    _math(
        "ceil",
        (_X,),
        "The smallest integer not below x.",
        "Exact: an integer x (every x with |x| >= 2^23) is itself, ±inf stays ±inf; "
        "ceil(-0.5) is 0 (its sign may be either).",
        _arith(np.ceil),
    ),
    _math(
        "trunc",
        (_X,),
        "x rounded towards 0: its integer part.",
        "Exact: an integer x (every x with |x| >= 2^23) is itself, ±inf stays ±inf; "
        "trunc(-0.5) is 0 (its sign may be either).",
        _arith(np.trunc),
    ),
    _math(
        "round",
        (_X,),
        "x rounded to the nearest integer; halfway cases to the even one.",
        "Exact. Halfway cases round to the even integer on every target (GLSL's "
        "roundEven, WGSL's and HLSL's round): round(0.5) = 0, round(1.5) = 2, "
        "round(2.5) = 2, round(-0.5) = 0; an integer x (every x with |x| >= 2^23) is "
        "itself, ±inf stays ±inf.",
        _arith(np.rint),
    ),
    _math(
        "step",
        (Port("edge", doc="the threshold"), Port("x", doc="the value compared")),
        "1 where x >= edge, else 0.",
        "Exact: step(edge, edge) = 1 (x equal to the edge is past it); 0 where x or "
        "edge is NaN (the comparison is false).",
        _step,
    ),
    _math(
        "exp",
        (_X,),
        "e raised to x.",
        "Overflow gives +inf (x above 88.72), which the final colour maps to 1; "
        "exp(-inf) = 0, and a result below the normal range (x below -87.34) may be 0 on "
        "a GPU.",
        _float32_ranged(np.exp),
    ),
    _math(
        "exp2",
        (_X,),
        "2 raised to x.",
        "Overflow gives +inf (x of 128 and above), which the final colour maps to 1; "
        "exp2(-inf) = 0, and a result below the normal range (x below -126) may be 0 on "
        "a GPU.",
        _float32_ranged(np.exp2),
    ),
    _math(
        "log2",
        (_X,),
        "Base-2 logarithm.",
        "x is clamped to the smallest normal float first, so log2(0) and log2 of a "
        "negative x give -126 (finite).",
        _log2,
    ),
    _math(
        "sin",
        (Port("x", doc="the angle in radians"),),
        "Sine of x (radians).",
        _PERIODIC.format(name="sin"),
        _arith(np.sin),
    ),
    _math(
        "cos",
        (Port("x", doc="the angle in radians"),),
        "Cosine of x (radians).",
        _PERIODIC.format(name="cos"),
        _arith(np.cos),
    ),
    _math(
        "tan",
        (Port("x", doc="the angle in radians"),),
        "Tangent of x (radians): sin(x) / cos(x).",
        "Finite for finite x: no 32-bit float is a pole (tan(1.5707964) = -22877332). "
        "Near a pole, where cos(x) is within a GPU's error of 0, a GPU may give any large "
        "value of either sign, ±inf included; past |x| = 2^16 (65536) any value, as sin and "
        "cos. tan(±inf) is NaN, which the final colour maps to 0.",
        _arith(np.tan),
    ),
    _math(
        "asin",
        (_X,),
        "Arcsine of x, in [-π/2, π/2].",
        "x is clamped to [-1, 1] first, so asin(2) = π/2 and asin(-2) = -π/2 (GLSL leaves "
        "|x| > 1 undefined).",
        _clamped(np.arcsin),
    ),
    _math(
        "acos",
        (_X,),
        "Arccosine of x, in [0, π].",
        "x is clamped to [-1, 1] first, so acos(2) = 0 and acos(-2) = π (GLSL leaves "
        "|x| > 1 undefined).",
        _clamped(np.arccos),
    ),
    _math(
        "atan2",
        (Port("y", doc="the vertical component"), Port("x", doc="the horizontal component")),
        "The angle of the point (x, y) from the +x axis, in [-π, π]: atan(y / x) in the "
        "point's quadrant.",
        "atan2(0, 0) = 0, for zeros of either sign (GLSL leaves it undefined). Where y or x "
        "is ±inf the angle is IEEE's (atan2(inf, inf) = π/4, atan2(1, -inf) = π): the "
        "helper replaces an infinite argument by ±1 and a finite one beside it by ±0. On "
        "the negative x axis (y = ±0) the angle may be π or -π, the same direction.",
        _atan2,
    ),
    _math(
        "smoothstep",
        (
            Port("edge0", doc="where the curve starts (0)"),
            Port("edge1", doc="where it ends (1)"),
            _X,
        ),
        "For edge0 < edge1: 0 at and below edge0, 1 at and above edge1, and the smooth "
        "Hermite curve t * t * (3 - 2t) between, with t = clamp((x - edge0) / (edge1 - edge0)).",
        "Defined for every order of the edges: where edge0 > edge1 the curve falls (1 at "
        "and below edge1, 0 at and above edge0: smoothstep(1, 0, x) = 1 - smoothstep(0, "
        "1, x)), and where edge0 = edge1 the result is 0 (the division's rule; GLSL leaves "
        "edge0 >= edge1 undefined). Huge edges are fine: where x - edge0 or edge1 - edge0 "
        "is past the 32-bit range, the helper takes both differences of the halves (exact "
        "above the subnormals), so smoothstep(-3e38, 3e38, 0) = 0.5. An infinite argument follows "
        "IEEE through the quotient: smoothstep(0, 1, inf) = 1, smoothstep(0, inf, x) = 0 "
        "for finite x, and NaN where it is inf / inf (edge0 = -inf with a finite edge1), "
        "which the final colour maps to 0.",
        _smoothstep,
    ),
    *_PROCEDURAL,
    NodeDef(
        kinds.TEXTURE,
        (
            Port("file", PortKind.PATH, doc="image path, relative to the .mat file"),
            Port("uv", PortKind.FIXED, 2, kinds.TEXCOORD, doc="texture coordinates"),
        ),
        "Samples an image at the surface's texture coordinates (or at `uv`): vec4 RGBA. "
        "Named options (matc.ir.texture): space, wrap, filter, default, lod or bias.",
        "Coordinates wrap (repeat) unless `wrap:` says clamp or mirror; filtering is "
        "trilinear with mipmaps unless `filter:` says linear or nearest (level 0 only). "
        "Images without alpha read A = 1.",
        None,
        shape=fixed(4),
        category=Category.TEXTURE,
    ),
    NodeDef(
        kinds.TEXCOORD,
        (),
        "The surface's texture coordinates (vec2).",
        "Mesh data, as given.",
        None,
        shape=fixed(2),
        category=Category.INPUT,
    ),
    *(
        NodeDef(
            kinds.vector(n),
            (),
            f"A {type_name(n)} from components: {n} floats, "
            f"or values whose widths add up to {n}, or one float for every component.",
            "Exact.",
            None,
            shape=fixed(n),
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
        None,
        category=Category.CONSTANT,
        callable=False,
    ),
    NodeDef(
        kinds.PARAM,
        (),
        "A uniform the host may set; it has a default.",
        "As set by the host.",
        None,
        category=Category.INPUT,
        callable=False,
    ),
    NodeDef(
        kinds.SWIZZLE,
        (),
        "Components of a value: the R, G, B, A outputs (`.r`, `.rgb`, ...).",
        "Exact.",
        None,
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
    "atan": "atan2",  # GLSL's two-argument atan(y, x)
    "roundEven": "round",
}


def lookup(name: str) -> NodeDef | None:
    return CALLABLE.get(name)


def is_pure(node: NodeDef) -> bool:
    """A node whose value depends only on its arguments (so it can be folded)."""
    return node.evaluate is not None
