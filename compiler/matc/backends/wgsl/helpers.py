"""WGSL helper functions for the guarded nodes: where WGSL leaves a result
undefined or indeterminate (x / 0, pow of a base <= 0, sqrt and log out of
their domain) or computes it another way (mix), each helper gives the result
the node library defines (matc.ir.nodes: the `edges` text and the
reference), as the GLSL helpers do. WGSL has no overloads: a helper is written
once per width used, its name ending in the type (`matc_divide_vec3f`). WGSL
has no isnan either: `matc_isnan` tests the bits (an integer comparison, which
no float optimisation may rewrite)."""

from __future__ import annotations

from dataclasses import dataclass

from matc.backends import helpers as shared
from matc.backends.wgsl.literals import splat, wgsl_float, wgsl_type
from matc.ir.nodes import (
    FRACT_INTEGER_LIMIT,
    HSV_GREY,
    LENGTH_DOWN,
    LENGTH_HUGE,
    LENGTH_TINY,
    LENGTH_UP,
    LERP_DOWN,
    LERP_HUGE,
    LERP_UP,
    MOD_HUGE_DIVISOR,
    MOD_QUOTIENT_LIMIT,
    SELECT_THRESHOLD,
)
from matc.ir.types import FLOAT32_MIN_NORMAL


@dataclass(frozen=True)
class Helper(shared.Helper):
    """A WGSL helper function, written once per width `w` it is called at."""

    def at(self, width: int) -> str:
        """The name at `width` (WGSL has no overloads): f"{name}_{wgsl_type(width)}",
        at its own width where it has one (noise's hash: matc_hash2_f32)."""
        return f"{self.name}_{wgsl_type(self.width or width)}"


def _zero(w: int) -> str:
    return splat(w, "0.0")


def _one(w: int) -> str:
    return splat(w, "1.0")


def _bool_type(w: int) -> str:
    return "bool" if w == 1 else f"vec{w}<bool>"


ISNAN = Helper(
    "matc_isnan",
    ("x",),
    "whether x is NaN, from its bits (WGSL has no isnan)",
    lambda w: (
        "return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;"
        if w == 1
        else f"return (bitcast<vec{w}u>(x) & vec{w}u(0x7fffffffu)) > vec{w}u(0x7f800000u);"
    ),
    returns_bool=True,
)

DIVIDE = Helper(
    "matc_divide",
    ("a", "b"),
    "a / b, and 0 where b is 0 (WGSL leaves x / 0 indeterminate)",
    lambda w: f"return select(a / b, {_zero(w)}, b == {_zero(w)});",
)


def _mod_body(w: int) -> str:
    """x - y * floor(x / y), as GLSL's mod, made total: 0 where y is 0 or the
    quotient is past 2^24; y * fract(x / y) where |y| is so large that y * floor
    would overflow; and the sign of y where the quotient underflowed to 0."""
    z = _zero(w)
    limit = splat(w, wgsl_float(MOD_QUOTIENT_LIMIT))
    huge = splat(w, wgsl_float(MOD_HUGE_DIVISOR))
    return (
        "let q = x / y;  // inf or NaN where y is 0\n"
        f"    var r = select(x - y * floor(q), y * fract(q), abs(y) > {huge});\n"
        f"    r = select(r, r + y, sign(r) * sign(y) < {z});\n"
        f"    r = select(r, {z}, !(abs(q) < {limit}));\n"
        f"    return select(r, {z}, y == {z});"
    )


MOD = Helper(
    "matc_mod",
    ("x", "y"),
    "x - y * floor(x / y); 0 where y is 0 or |x / y| >= 2^24",
    _mod_body,
)
POWER = Helper(
    "matc_power",
    ("x", "y"),
    "pow(x, y) for x > 0; for x <= 0: 1 where y is 0, else 0 (WGSL's pow is undefined there)",
    lambda w: (
        f"let at_zero = select({_zero(w)}, {_one(w)}, y == {_zero(w)});\n"
        f"    return select(at_zero, pow(abs(x), y), x > {_zero(w)});"
    ),
)
FRACT = Helper(
    "matc_fract",
    ("x",),
    "x - floor(x); 0 where |x| >= 2^23 or x is not finite",
    lambda w: (
        f"return select({_zero(w)}, x - floor(x), "
        f"abs(x) < {splat(w, wgsl_float(FRACT_INTEGER_LIMIT))});"
    ),
)
SQRT = Helper(
    "matc_sqrt",
    ("x",),
    "sqrt(x), and 0 for x < 0",
    lambda w: f"return sqrt(max(x, {_zero(w)}));",
)


def _clamped_log(name: str, at_zero: str) -> Helper:
    """WGSL's log or log2 (undefined for x <= 0) of x clamped to the smallest
    normal float: at_zero, the node's documented value for x <= 0."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x), with x clamped to the smallest normal float ({name}(x <= 0) = {at_zero})",
        lambda w: f"return {name}(max(x, {splat(w, wgsl_float(FLOAT32_MIN_NORMAL))}));",
    )


LOG = _clamped_log("log", "-87.33655")
LOG2 = _clamped_log("log2", "-126")
# The built-in step may be lowered to SPIR-V's Step (1 unless x < edge, so a NaN
# may give 1): the node's x >= edge is written out (false for NaN).
STEP = Helper(
    "matc_step",
    ("edge", "x"),
    "1 where x >= edge, else 0 (also 0 where either is NaN)",
    lambda w: f"return select({_zero(w)}, {_one(w)}, x >= edge);",
)


def _lerp_body(w: int) -> str:
    """As the GLSL helper: where a term overflows while the result may be in
    range, the terms again at 2^-64 of their size (exact) and the sum scaled
    back; where even those overflow with opposite signs, x + t * (y - x)."""
    o = _one(w)
    limit = splat(w, wgsl_float(LERP_HUGE))
    down, up = wgsl_float(LERP_DOWN), wgsl_float(LERP_UP)
    return (
        f"let a = x * ({o} - t);\n"
        "    let b = y * t;\n"
        f"    let huge = (abs(a) > {limit}) | (abs(b) > {limit});  // a NaN term is never huge\n"
        "    if (!any(huge)) { return a + b; }  // the common case: nothing more to do\n"
        f"    var scaled = (x * {down} * ({o} - t) + y * {down} * t) * {up};\n"
        f"    scaled = select(scaled, x + t * (y - x), {ISNAN.at(w)}(scaled));\n"
        "    return select(a + b, scaled, huge);"
    )


LERP = Helper(
    "matc_lerp",
    ("x", "y", "t"),
    "x * (1 - t) + y * t (not mix, which may compute x + t * (y - x)); where a term "
    "overflows, the same at 2^-64 of the size, scaled back",
    _lerp_body,
    needs=(ISNAN,),
)


def _length_body(w: int) -> str:
    """As the GLSL helper: sqrt(dot(x, x)), and where the squares overflow or
    underflow, the same at 2^-80 (or 2^80) of the size, scaled back (exact)."""
    if w == 1:
        return "return abs(x);"
    huge, tiny = wgsl_float(LENGTH_HUGE), wgsl_float(LENGTH_TINY)
    down, up = wgsl_float(LENGTH_DOWN), wgsl_float(LENGTH_UP)
    return (
        "let d = dot(x, x);  // inf or NaN where a component is\n"
        f"    if (d > {huge}) {{ return length(x * {down}) * {up}; }}\n"
        f"    if (d < {tiny}) {{ return length(x * {up}) * {down}; }}\n"
        "    return sqrt(d);"
    )


LENGTH = Helper(
    "matc_length",
    ("x",),
    "sqrt(dot(x, x)) without overflow or underflow in the squares",
    _length_body,
    reduces=True,
)


def _unit_clamped(name: str) -> Helper:
    """WGSL's asin or acos (undefined for |x| > 1) of x clamped to [-1, 1]."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x) of x clamped to [-1, 1] (WGSL leaves |x| > 1 undefined)",
        lambda w: f"return {name}(clamp(x, {splat(w, '-1.0')}, {_one(w)}));",
    )


ASIN = _unit_clamped("asin")
ACOS = _unit_clamped("acos")


def _is_infinite(w: int, v: str) -> str:
    """Whether v is ±inf, from its bits (WGSL has no isinf)."""
    if w == 1:
        return f"(bitcast<u32>({v}) & 0x7fffffffu) == 0x7f800000u"
    return f"(bitcast<vec{w}u>({v}) & vec{w}u(0x7fffffffu)) == vec{w}u(0x7f800000u)"


def _atan2_body(w: int) -> str:
    """As the GLSL helper: atan2(y, x), 0 at (0, 0), and where y or x is
    infinite the angle of (±1 or ±0, ±1 or ±0), IEEE's atan2 there."""
    z, o = _zero(w), _one(w)
    return (
        f"let iy = select({z}, {o}, {_is_infinite(w, 'y')});\n"
        f"    let ix = select({z}, {o}, {_is_infinite(w, 'x')});\n"
        f"    let either = iy + ix > {z};\n"
        "    let a = atan2(select(y, sign(y) * iy, either), select(x, sign(x) * ix, either));\n"
        f"    return select(a, {z}, abs(y) + abs(x) == {z});"
    )


ATAN2 = Helper(
    "matc_atan2",
    ("y", "x"),
    "atan2(y, x); 0 at (0, 0), IEEE's angle where y or x is infinite",
    _atan2_body,
)

# The identity, never folded: an operation whose operands are all constants reads
# its first one through it, so that naga does not evaluate it at compile time (in
# abstract precision, refusing an inf or NaN result) but the GPU does, in f32.
RUNTIME = Helper(
    "matc_runtime",
    ("x",),
    "x, computed at run time (naga folds constant expressions in abstract precision)",
    lambda w: "return x;",
)


def signature(helper: shared.Helper, width: int) -> str:
    if helper.declaration is not None:  # its own parameter types (noise)
        return f"{helper.declaration(width)} {{"
    t = wgsl_type(width)
    params = ", ".join(f"{p}: {t}" for p in helper.params)
    result = _bool_type(width) if helper.returns_bool else wgsl_type(helper.result_width(width))
    return f"fn {helper.at(width)}({params}) -> {result} {{"


def _smoothstep_body(w: int) -> str:
    """As the GLSL helper: the curve of clamp((x - edge0) / (edge1 - edge0)), 0
    where the edges are equal, the differences of the halves where one overflows."""
    z, o = _zero(w), _one(w)
    return (
        f"let over = ({_is_infinite(w, 'x - edge0')}) | ({_is_infinite(w, 'edge1 - edge0')});\n"
        "    let n = select(x - edge0, x * 0.5 - edge0 * 0.5, over);\n"
        "    let d = select(edge1 - edge0, edge1 * 0.5 - edge0 * 0.5, over);\n"
        f"    let s = clamp(select(n / d, {z}, d == {z}), {z}, {o});\n"
        "    return s * s * (3.0 - 2.0 * s);"
    )


SMOOTHSTEP = Helper(
    "matc_smoothstep",
    ("edge0", "edge1", "x"),
    "the Hermite curve of clamp((x - edge0) / (edge1 - edge0)); 0 where the edges are "
    "equal, any order of edges, no overflow in the differences",
    _smoothstep_body,
)


# matc_length's body over x = a - b (written out: a helper is declared before
# the helpers it calls only by name order). The difference is IEEE's: a component
# past the range is ±inf, and so is the distance, which is at least as large.
DISTANCE = Helper(
    "matc_distance",
    ("a", "b"),
    "length(a - b) without overflow or underflow in the squares",
    lambda w: "let x = a - b;\n    " + _length_body(w),
    reduces=True,
)


def _normalize_body(w: int) -> str:
    """As the GLSL helper: the zero vector at 0, the infinite components'
    direction where one is infinite, matc_length's scaling of the squares."""
    if w == 1:
        return (
            f"if (x == 0.0 || {_is_infinite(1, 'x')}) {{ return sign(x); }}\n"
            "    return x / abs(x);  // NaN stays NaN"
        )
    z = _zero(w)
    huge, tiny = wgsl_float(LENGTH_HUGE), wgsl_float(LENGTH_TINY)
    down, up = wgsl_float(LENGTH_DOWN), wgsl_float(LENGTH_UP)
    return (
        f"let infinite = {_is_infinite(w, 'x')};\n"
        f"    var y = select(x, select({z}, sign(x), infinite), any(infinite));\n"
        "    var d = dot(y, y);  // NaN where a component is\n"
        f"    if (d > {huge}) {{ y = y * {down}; }} else if (d < {tiny}) {{ y = y * {up}; }}\n"
        "    d = dot(y, y);\n"
        f"    if (d == 0.0) {{ return {z}; }}\n"
        "    return y / sqrt(d);"
    )


NORMALIZE = Helper(
    "matc_normalize",
    ("x",),
    "x / length(x); 0 at 0, the infinite components' direction, no overflow in the squares",
    _normalize_body,
)


def _pick(node: str, params: tuple[str, ...], operator: str) -> Helper:
    """As the GLSL helper: the branch after the compared parameters where the
    comparison holds, else the last, component by component (a selection);
    select's one compared parameter, its mask, against 0.5."""
    *compared, true, false = params
    half = wgsl_float(SELECT_THRESHOLD)

    def body(w: int) -> str:
        right = compared[1] if len(compared) > 1 else splat(w, half)
        return f"return select({false}, {true}, {compared[0]} {operator} {right});"

    condition = f"{compared[0]} {operator} {compared[1] if len(compared) > 1 else half}"
    return Helper(f"matc_{node}", params, f"{true} where {condition}, else {false}", body)


_COMPARED = ("value1", "value2", "in1", "in2")
IFGREATER = _pick("ifgreater", _COMPARED, ">")
IFGREATEREQ = _pick("ifgreatereq", _COMPARED, ">=")
IFEQUAL = _pick("ifequal", _COMPARED, "==")
SELECT = _pick("select", ("mask", "a", "b"), ">")


# The colour conversions (matc.ir.nodes: MaterialX's Foley & van Dam formulas),
# written at the node's width: the RGB of a vec4 (its alpha passed through), or
# the vec3 a float or vec2 promotes to, the result cut to the width.
def _on_rgb(w: int, body: str) -> str:
    rgb = {1: "vec3f(x)", 2: "vec3f(x, 0.0)", 3: "x", 4: "x.rgb"}[w]
    out = {1: "c.x", 2: "c.xy", 3: "c", 4: "vec4f(c, x.a)"}[w]
    return f"var c = {rgb};\n    {body}\n    return {out};"


def _rgb_to_hsv_body(w: int) -> str:
    """As the GLSL helper: differences of halves, so none overflows."""
    return _on_rgb(
        w,
        "let top = max(c.r, max(c.g, c.b));\n"
        "    let delta = top * 0.5 - min(c.r, min(c.g, c.b)) * 0.5;  // half the chroma\n"
        "    let half_c = c * 0.5;\n"
        "    var s = 0.0;\n"
        "    if (top > 0.0) { s = delta / (top * 0.5); }\n"
        "    var h = 0.0;\n"
        "    if (s > 0.0) {\n"
        "        if (c.r >= top) { h = (half_c.g - half_c.b) / delta; }\n"
        "        else if (c.g >= top) { h = 2.0 + (half_c.b - half_c.r) / delta; }\n"
        "        else { h = 4.0 + (half_c.r - half_c.g) / delta; }\n"
        "        h = h / 6.0;\n"
        "        if (h < 0.0) { h = h + 1.0; }\n"
        "    }\n"
        "    c = vec3f(h, s, top);",
    )


def _hsv_to_rgb_body(w: int) -> str:
    """As the GLSL helper: the hue wrapped as matc_fract, six sectors, grey below 0.0001."""
    limit, grey = wgsl_float(FRACT_INTEGER_LIMIT), wgsl_float(HSV_GREY)
    return _on_rgb(
        w,
        f"var h = select(0.0, 6.0 * (c.x - floor(c.x)), abs(c.x) < {limit});\n"
        "    if (h >= 6.0) { h = 0.0; }\n"
        "    let sector = floor(h);\n"
        "    let f = h - sector;\n"
        "    let s = c.y;\n"
        "    let v = c.z;\n"
        "    let p = v * (1.0 - s);\n"
        "    let q = v * (1.0 - s * f);\n"
        "    let t = v * (1.0 - s * (1.0 - f));\n"
        "    if (sector < 1.0) { c = vec3f(v, t, p); }\n"
        "    else if (sector < 2.0) { c = vec3f(q, v, p); }\n"
        "    else if (sector < 3.0) { c = vec3f(p, v, t); }\n"
        "    else if (sector < 4.0) { c = vec3f(p, q, v); }\n"
        "    else if (sector < 5.0) { c = vec3f(t, p, v); }\n"
        "    else { c = vec3f(v, p, q); }\n"
        f"    if (s < {grey}) {{ c = vec3f(v); }}",
    )


RGBTOHSV = Helper(
    "matc_rgbtohsv",
    ("x",),
    "MaterialX's rgbtohsv, no overflow in the differences",
    _rgb_to_hsv_body,
)
HSVTORGB = Helper(
    "matc_hsvtorgb", ("x",), "MaterialX's hsvtorgb; the hue wraps as fract", _hsv_to_rgb_body
)
