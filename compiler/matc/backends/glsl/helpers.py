"""GLSL helper functions for the guarded nodes: where GLSL leaves a result
undefined (x / 0, mod by 0, pow of a negative base, sqrt and log out of their
domain) or computes it another way (mix), each helper gives the result the node
library defines (matc.ir.nodes: the `edges` text and the reference). A helper
is generic over the width `T` it is emitted for, once per width used."""

from __future__ import annotations

from matc.backends.glsl.literals import equal, glsl_float, greater, one, zero
from matc.backends.helpers import Helper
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
from matc.ir.types import FLOAT32_MIN_NORMAL, type_name

DIVIDE = Helper(
    "matc_divide",
    ("a", "b"),
    "a / b, and 0 where b is 0 (GLSL leaves x / 0 undefined)",
    lambda w: f"return mix(a / b, {zero(w)}, {equal(w, 'b', zero(w))});",
)


def _mod_body(w: int) -> str:
    """x - y * floor(x / y), as GLSL's mod, made total: 0 where y is 0 or the
    quotient is past 2^24; y * fract(x / y) where |y| is so large that y * floor
    would overflow; and the sign of y where the quotient underflowed to 0."""
    t, z = type_name(w), zero(w)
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
        f"    r = mix(r, r + y, lessThan(sign(r) * sign(y), {z}));\n"
        f"    r = mix(r, {z}, not(lessThan(abs(q), {t}({limit}))));\n"
        f"    return mix(r, {z}, equal(y, {z}));"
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
    "pow(x, y) for x > 0; for x <= 0: 1 where y is 0, else 0",
    lambda w: (
        f"{type_name(w)} at_zero = mix({zero(w)}, {one(w)}, {equal(w, 'y', zero(w))});\n"
        f"    return mix(at_zero, pow(abs(x), y), "
        f"{greater(w, 'x', zero(w))});"
    ),
)
# GLSL's fract(inf) is NaN (inf - inf) and past 2^23 it depends on floor's
# rounding of an integer; x - floor(x) is written out, 0 where no fraction is left.
FRACT = Helper(
    "matc_fract",
    ("x",),
    "x - floor(x); 0 where |x| >= 2^23 or x is not finite",
    lambda w: (
        f"return abs(x) < {glsl_float(FRACT_INTEGER_LIMIT)} ? x - floor(x) : 0.0;"
        if w == 1
        else f"return mix({zero(w)}, x - floor(x), "
        f"lessThan(abs(x), {type_name(w)}({glsl_float(FRACT_INTEGER_LIMIT)})));"
    ),
)
SQRT = Helper(
    "matc_sqrt", ("x",), "sqrt(x), and 0 for x < 0", lambda w: "return sqrt(max(x, 0.0));"
)


def _clamped_log(name: str, at_zero: str) -> Helper:
    """GLSL's log or log2 (undefined for x <= 0) of x clamped to the smallest
    normal float: at_zero, the node's documented value for x <= 0."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x), with x clamped to the smallest normal float ({name}(x <= 0) = {at_zero})",
        lambda w: f"return {name}(max(x, {glsl_float(FLOAT32_MIN_NORMAL)}));",
    )


LOG = _clamped_log("log", "-87.33655")
LOG2 = _clamped_log("log2", "-126")
# GLSL's step is 1 unless x < edge, so a NaN may give 1 or 0 as the compiler
# orders the comparison: the node's x >= edge is written out (false for NaN).
STEP = Helper(
    "matc_step",
    ("edge", "x"),
    "1 where x >= edge, else 0 (also 0 where either is NaN)",
    lambda w: (
        "return x >= edge ? 1.0 : 0.0;"
        if w == 1
        else f"return {type_name(w)}(greaterThanEqual(x, edge));"
    ),
)


def _lerp_body(w: int) -> str:
    """Where a term overflows while the result may be in range (lerp(3e38,
    2e38, 2) = 1e38, though y * t = 4e38), the terms are computed again at
    2^-64 of their size (exact: a power of two) and the sum scaled back. Where
    even those overflow, with opposite signs (|t| past 2^64, x and y close),
    their sum is NaN and x + t * (y - x) is the value (it cannot be NaN there).
    A term is huge where its own |term| is past the limit, so a NaN term never is
    (not max(|a|, |b|): GLSL leaves max with a NaN operand undefined)."""
    t, o = type_name(w), one(w)
    limit, down, up = glsl_float(LERP_HUGE), glsl_float(LERP_DOWN), glsl_float(LERP_UP)
    if w == 1:
        flag, huge, anywhere = "bool", f"abs(a) > {limit} || abs(b) > {limit}", "huge"
    else:  # bvecN has no ||: the flags as 0/1, summed, nonzero where either is set
        over = [f"{t}(greaterThan(abs({v}), {t}({limit})))" for v in "ab"]
        flag, huge = f"bvec{w}", f"bvec{w}({over[0]} + {over[1]})"
        anywhere = "any(huge)"
    return (
        f"{t} a = x * ({o} - t);\n"
        f"    {t} b = y * t;\n"
        f"    {flag} huge = {huge};\n"
        f"    if (!{anywhere}) return a + b;  // the common case: nothing more to do\n"
        f"    {t} scaled = (x * {down} * ({o} - t) + y * {down} * t) * {up};\n"
        f"    scaled = mix(scaled, x + t * (y - x), isnan(scaled));\n"
        f"    return mix(a + b, scaled, huge);"
    )


# GLSL's mix may compute x + t * (y - x), which overflows where y - x does and
# cancels x away (mix(1e30, 1, 1) can be 0): the language defines lerp as the
# two products, the way the reference computes it.
LERP = Helper(
    "matc_lerp",
    ("x", "y", "t"),
    "x * (1 - t) + y * t (not mix, which may compute x + t * (y - x)); where a term "
    "overflows, the same at 2^-64 of the size, scaled back",
    _lerp_body,
)


def _length_body(w: int) -> str:
    """sqrt(dot(x, x)), which overflows where the squares do (length(vec2(3e20,
    4e20)) is 5e20) and loses the squares that underflow: there, the same at
    2^-80 (or 2^80) of the size, scaled back (exact: a power of two)."""
    if w == 1:
        return "return abs(x);"
    huge, tiny = glsl_float(LENGTH_HUGE), glsl_float(LENGTH_TINY)
    down, up = glsl_float(LENGTH_DOWN), glsl_float(LENGTH_UP)
    return (
        "float d = dot(x, x);  // inf or NaN where a component is\n"
        f"    if (d > {huge}) return length(x * {down}) * {up};\n"
        f"    if (d < {tiny}) return length(x * {up}) * {down};\n"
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
    """GLSL's asin or acos (undefined for |x| > 1) of x clamped to [-1, 1]."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x) of x clamped to [-1, 1] (GLSL leaves |x| > 1 undefined)",
        lambda w: f"return {name}(clamp(x, -1.0, 1.0));",
    )


ASIN = _unit_clamped("asin")
ACOS = _unit_clamped("acos")


def _atan2_body(w: int) -> str:
    """atan(y, x), which GLSL leaves undefined at (0, 0) (llvmpipe gives 3π/4) and
    says nothing of at infinities: 0 at (0, 0), and where y or x is infinite the
    angle of (±1 or ±0, ±1 or ±0), IEEE's atan2 there."""
    t, z = type_name(w), zero(w)
    return (
        f"{t} iy = {t}(isinf(y));\n"
        f"    {t} ix = {t}(isinf(x));\n"
        f"    {'bool' if w == 1 else f'bvec{w}'} either = {greater(w, 'iy + ix', z)};\n"
        f"    {t} a = atan(mix(y, sign(y) * iy, either), mix(x, sign(x) * ix, either));\n"
        f"    return mix(a, {z}, {equal(w, 'abs(y) + abs(x)', z)});"
    )


ATAN2 = Helper(
    "matc_atan2",
    ("y", "x"),
    "atan(y, x); 0 at (0, 0), IEEE's angle where y or x is infinite",
    _atan2_body,
)


def _smoothstep_body(w: int) -> str:
    """GLSL's smoothstep leaves edge0 >= edge1 undefined and overflows in x - edge0
    for huge edges: t = clamp((x - edge0) / (edge1 - edge0)) is written out, 0
    where the edges are equal, and where a difference overflows both are taken
    of the halves (exact above the subnormals; a 32-bit float's half never
    overflows), so only a quotient of infinities is NaN."""
    t, z = type_name(w), zero(w)
    return (
        f"{t} n = x - edge0;\n"
        f"    {t} d = edge1 - edge0;\n"
        f"    {'bool' if w == 1 else f'bvec{w}'} over = "
        f"{greater(w, f'{t}(isinf(n)) + {t}(isinf(d))', z)};\n"
        "    n = mix(n, x * 0.5 - edge0 * 0.5, over);\n"
        "    d = mix(d, edge1 * 0.5 - edge0 * 0.5, over);\n"
        f"    {t} s = clamp(mix(n / d, {z}, {equal(w, 'd', z)}), 0.0, 1.0);\n"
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
    lambda w: f"{type_name(w)} x = a - b;\n    " + _length_body(w),
    reduces=True,
)


def _normalize_body(w: int) -> str:
    """x / length(x), which GLSL leaves undefined at 0 and computes through the
    squares (0 or NaN where they overflow or underflow): the zero vector at 0,
    the infinite components' direction where one is infinite, and matc_length's
    scaling by a power of two (exact) where the squares leave the range."""
    if w == 1:
        return "return x == 0.0 || isinf(x) ? sign(x) : x / abs(x);  // NaN stays NaN"
    t, z = type_name(w), zero(w)
    huge, tiny = glsl_float(LENGTH_HUGE), glsl_float(LENGTH_TINY)
    down, up = glsl_float(LENGTH_DOWN), glsl_float(LENGTH_UP)
    return (
        f"{t} y = any(isinf(x)) ? mix({z}, sign(x), isinf(x)) : x;\n"
        "    float d = dot(y, y);  // NaN where a component is\n"
        f"    if (d > {huge}) y *= {down};\n"
        f"    else if (d < {tiny}) y *= {up};\n"
        "    d = dot(y, y);\n"
        f"    return d == 0.0 ? {z} : y / sqrt(d);"
    )


NORMALIZE = Helper(
    "matc_normalize",
    ("x",),
    "x / length(x); 0 at 0, the infinite components' direction, no overflow in the squares",
    _normalize_body,
)


def _pick(node: str, params: tuple[str, ...], operator: str, function: str) -> Helper:
    """A conditional: the branch after the compared parameters where the
    comparison holds, else the last, component by component: a selection (the
    branch not picked never reaches the result, where a blend would take NaN
    from an infinite one; a NaN compared is false). select has one compared
    parameter, its mask, compared with 0.5 (matc.ir.nodes.SELECT_THRESHOLD)."""
    *compared, true, false = params
    half = glsl_float(SELECT_THRESHOLD)

    def body(w: int) -> str:
        right = (
            compared[1] if len(compared) > 1 else (half if w == 1 else f"{type_name(w)}({half})")
        )
        if w == 1:
            return f"return {compared[0]} {operator} {right} ? {true} : {false};"
        return f"return mix({false}, {true}, {function}({compared[0]}, {right}));"

    condition = f"{compared[0]} {operator} {compared[1] if len(compared) > 1 else half}"
    return Helper(f"matc_{node}", params, f"{true} where {condition}, else {false}", body)


_COMPARED = ("value1", "value2", "in1", "in2")
IFGREATER = _pick("ifgreater", _COMPARED, ">", "greaterThan")
IFGREATEREQ = _pick("ifgreatereq", _COMPARED, ">=", "greaterThanEqual")
IFEQUAL = _pick("ifequal", _COMPARED, "==", "equal")
SELECT = _pick("select", ("mask", "a", "b"), ">", "greaterThan")


# The colour conversions (matc.ir.nodes: MaterialX's Foley & van Dam formulas),
# written at the node's width: the RGB of a vec4 (its alpha passed through), or
# the vec3 a float or vec2 promotes to, the result cut to the width.
def _on_rgb(w: int, body: str) -> str:
    rgb = {1: "vec3(x)", 2: "vec3(x, 0.0)", 3: "x", 4: "x.rgb"}[w]
    out = {1: "c.x", 2: "c.xy", 3: "c", 4: "vec4(c, x.a)"}[w]
    return f"vec3 c = {rgb};\n    {body}\n    return {out};"


def _rgb_to_hsv_body(w: int) -> str:
    """Largest and smallest component, the chroma and the hue's differences of
    halves (none overflows; the ratios are the same)."""
    return _on_rgb(
        w,
        "float top = max(c.r, max(c.g, c.b));\n"
        "    float delta = top * 0.5 - min(c.r, min(c.g, c.b)) * 0.5;  // half the chroma\n"
        "    vec3 half_c = c * 0.5;\n"
        "    float s = top > 0.0 ? delta / (top * 0.5) : 0.0;\n"
        "    float h = 0.0;\n"
        "    if (s > 0.0) {\n"
        "        if (c.r >= top) h = (half_c.g - half_c.b) / delta;\n"
        "        else if (c.g >= top) h = 2.0 + (half_c.b - half_c.r) / delta;\n"
        "        else h = 4.0 + (half_c.r - half_c.g) / delta;\n"
        "        h = h / 6.0;\n"
        "        if (h < 0.0) h += 1.0;\n"
        "    }\n"
        "    c = vec3(h, s, top);",
    )


def _hsv_to_rgb_body(w: int) -> str:
    """The hue wrapped as matc_fract does (0 where no fraction is left, and where
    a tiny negative hue's fraction rounds to 1), six sectors, grey below 0.0001."""
    limit, grey = glsl_float(FRACT_INTEGER_LIMIT), glsl_float(HSV_GREY)
    return _on_rgb(
        w,
        f"float h = abs(c.x) < {limit} ? 6.0 * (c.x - floor(c.x)) : 0.0;\n"
        "    if (h >= 6.0) h = 0.0;\n"
        "    float sector = floor(h);\n"
        "    float f = h - sector;\n"
        "    float s = c.y;\n"
        "    float v = c.z;\n"
        "    float p = v * (1.0 - s);\n"
        "    float q = v * (1.0 - s * f);\n"
        "    float t = v * (1.0 - s * (1.0 - f));\n"
        "    c = sector < 1.0 ? vec3(v, t, p) : sector < 2.0 ? vec3(q, v, p)\n"
        "        : sector < 3.0 ? vec3(p, v, t) : sector < 4.0 ? vec3(p, q, v)\n"
        "        : sector < 5.0 ? vec3(t, p, v) : vec3(v, p, q);\n"
        f"    if (s < {grey}) c = vec3(v);",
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


def signature(helper: Helper, width: int) -> str:
    """The helper's first line at `width`: its own where it declares one (noise's
    position and hash), else every parameter and the result of that width."""
    if helper.declaration is not None:
        return f"{helper.declaration(width)} {{"
    t = type_name(width)
    params = ", ".join(f"{t} {p}" for p in helper.params)
    return f"{type_name(helper.result_width(width))} {helper.name}({params}) {{"
