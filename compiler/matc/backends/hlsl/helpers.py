"""HLSL helper functions for the guarded nodes: where HLSL leaves a result
undefined or computes it another way (x / 0, pow of a base <= 0, sqrt and log
out of their domain, lerp, which may compute x + t * (y - x)), each helper
gives the result the node library defines (matc.ir.nodes: the `edges` text
and the reference), as the GLSL and WGSL helpers do. HLSL overloads: a helper
is written once per width used (matc.backends.helpers), each under the same
name. `matc_isnan` tests the bits (an integer comparison, which no float
optimisation may rewrite, where a fast-math isnan may be folded to false).
Selections are the conditional operator on vectors (component-wise in SM5);
`sign` returns ints in HLSL, so its result is cast back to float."""

from __future__ import annotations

from matc.backends.helpers import Helper
from matc.backends.hlsl.literals import bool_type, hlsl_float, hlsl_type, splat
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


def _zero(w: int) -> str:
    return splat(w, "0.0")


def _one(w: int) -> str:
    return splat(w, "1.0")


ISNAN = Helper(
    "matc_isnan",
    ("x",),
    "whether x is NaN, from its bits (not isnan, which fast math may fold to false)",
    lambda w: "return (asuint(x) & 0x7fffffffu) > 0x7f800000u;",
    returns_bool=True,
)

DIVIDE = Helper(
    "matc_divide",
    ("a", "b"),
    "a / b, and 0 where b is 0 (HLSL leaves x / 0 to the hardware)",
    lambda w: f"return (b == {_zero(w)}) ? {_zero(w)} : a / b;",
)


def _mod_body(w: int) -> str:
    """x - y * floor(x / y), as GLSL's mod (not HLSL's fmod, which truncates),
    made total: as the WGSL helper."""
    t, z = hlsl_type(w), _zero(w)
    limit = splat(w, hlsl_float(MOD_QUOTIENT_LIMIT))
    huge = splat(w, hlsl_float(MOD_HUGE_DIVISOR))
    return (
        f"{t} q = x / y;  // inf or NaN where y is 0\n"
        f"    {t} r = (abs(y) > {huge}) ? y * frac(q) : x - y * floor(q);\n"
        f"    r = (({t})sign(r) * ({t})sign(y) < {z}) ? r + y : r;\n"
        f"    r = !(abs(q) < {limit}) ? {z} : r;\n"
        f"    return (y == {z}) ? {z} : r;"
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
    "pow(x, y) for x > 0; for x <= 0: 1 where y is 0, else 0 (HLSL's pow is undefined there)",
    lambda w: (
        f"{hlsl_type(w)} at_zero = (y == {_zero(w)}) ? {_one(w)} : {_zero(w)};\n"
        f"    return (x > {_zero(w)}) ? pow(abs(x), y) : at_zero;"
    ),
)
FRACT = Helper(
    "matc_fract",
    ("x",),
    "x - floor(x); 0 where |x| >= 2^23 or x is not finite",
    lambda w: (
        f"return (abs(x) < {splat(w, hlsl_float(FRACT_INTEGER_LIMIT))})"
        f" ? x - floor(x) : {_zero(w)};"
    ),
)
SQRT = Helper(
    "matc_sqrt",
    ("x",),
    "sqrt(x), and 0 for x < 0",
    lambda w: f"return sqrt(max(x, {_zero(w)}));",
)


def _clamped_log(name: str, at_zero: str) -> Helper:
    """HLSL's log or log2 (undefined for x <= 0) of x clamped to the smallest
    normal float: at_zero, the node's documented value for x <= 0."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x), with x clamped to the smallest normal float ({name}(x <= 0) = {at_zero})",
        lambda w: f"return {name}(max(x, {splat(w, hlsl_float(FLOAT32_MIN_NORMAL))}));",
    )


LOG = _clamped_log("log", "-87.33655")
LOG2 = _clamped_log("log2", "-126")
# The built-in step may be lowered to SPIR-V's Step (1 unless x < edge, so a NaN
# may give 1): the node's x >= edge is written out (false for NaN).
STEP = Helper(
    "matc_step",
    ("edge", "x"),
    "1 where x >= edge, else 0 (also 0 where either is NaN)",
    lambda w: f"return (x >= edge) ? {_one(w)} : {_zero(w)};",
)


def _lerp_body(w: int) -> str:
    """As the GLSL and WGSL helpers: where a term overflows while the result may
    be in range, the terms again at 2^-64 of their size (exact) and the sum
    scaled back; where even those overflow with opposite signs, x + t * (y - x)."""
    t, o = hlsl_type(w), _one(w)
    limit = splat(w, hlsl_float(LERP_HUGE))
    down, up = hlsl_float(LERP_DOWN), hlsl_float(LERP_UP)
    if w == 1:
        huge = f"abs(a) > {limit} || abs(b) > {limit}"
    else:  # || on vectors is not per component everywhere: the flags as 0/1, summed
        over = [f"({t})(abs({v}) > {limit})" for v in "ab"]
        huge = f"({bool_type(w)})({over[0]} + {over[1]})"
    return (
        f"{t} a = x * ({o} - t);\n"
        f"    {t} b = y * t;\n"
        f"    {bool_type(w)} huge = {huge};  // a NaN term is never huge\n"
        f"    if (!{'huge' if w == 1 else 'any(huge)'}) {{ return a + b; }}"
        "  // the common case: nothing more to do\n"
        f"    {t} scaled = (x * {down} * ({o} - t) + y * {down} * t) * {up};\n"
        f"    scaled = {ISNAN.name}(scaled) ? x + t * (y - x) : scaled;\n"
        "    return huge ? scaled : a + b;"
    )


LERP = Helper(
    "matc_lerp",
    ("x", "y", "t"),
    "x * (1 - t) + y * t (not HLSL's lerp, which may compute x + t * (y - x)); where a"
    " term overflows, the same at 2^-64 of the size, scaled back",
    _lerp_body,
    needs=(ISNAN,),
)


def _length_body(w: int) -> str:
    """As the GLSL helper: sqrt(dot(x, x)), and where the squares overflow or
    underflow, the same at 2^-80 (or 2^80) of the size, scaled back (exact)."""
    if w == 1:
        return "return abs(x);"
    huge, tiny = hlsl_float(LENGTH_HUGE), hlsl_float(LENGTH_TINY)
    down, up = hlsl_float(LENGTH_DOWN), hlsl_float(LENGTH_UP)
    return (
        "float d = dot(x, x);  // inf or NaN where a component is\n"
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
    """HLSL's asin or acos (undefined for |x| > 1) of x clamped to [-1, 1]."""
    return Helper(
        f"matc_{name}",
        ("x",),
        f"{name}(x) of x clamped to [-1, 1] (HLSL leaves |x| > 1 undefined)",
        lambda w: f"return {name}(clamp(x, -1.0, 1.0));",
    )


ASIN = _unit_clamped("asin")
ACOS = _unit_clamped("acos")


def _is_infinite(v: str) -> str:
    """Whether v is ±inf, from its bits (not isinf, which fast math may fold)."""
    return f"(asuint({v}) & 0x7fffffffu) == 0x7f800000u"


def _atan2_body(w: int) -> str:
    """As the GLSL helper: atan2(y, x), 0 at (0, 0), and where y or x is
    infinite the angle of (±1 or ±0, ±1 or ±0), IEEE's atan2 there."""
    t, z, o = hlsl_type(w), _zero(w), _one(w)
    return (
        f"{t} iy = {_is_infinite('y')} ? {o} : {z};\n"
        f"    {t} ix = {_is_infinite('x')} ? {o} : {z};\n"
        f"    {bool_type(w)} either = iy + ix > {z};\n"
        f"    {t} a = atan2(either ? ({t})sign(y) * iy : y, either ? ({t})sign(x) * ix : x);\n"
        f"    return (abs(y) + abs(x) == {z}) ? {z} : a;"
    )


ATAN2 = Helper(
    "matc_atan2",
    ("y", "x"),
    "atan2(y, x); 0 at (0, 0), IEEE's angle where y or x is infinite",
    _atan2_body,
)

# The identity, never folded: an operation whose operands are all constants reads
# its first one through it, so that it is computed at run time in f32, not folded
# by the HLSL compiler in its own precision (glslang folds 3e38 * 10 into an
# infinite constant, which naga, on the tests' path to the GPU, refuses).
RUNTIME = Helper(
    "matc_runtime",
    ("x",),
    "x, computed at run time (compilers fold constant expressions in their own precision)",
    lambda w: "return x;",
)


def signature(helper: Helper, width: int) -> str:
    if helper.declaration is not None:  # its own parameter types (noise)
        return f"{helper.declaration(width)} {{"
    t = hlsl_type(width)
    params = ", ".join(f"{t} {p}" for p in helper.params)
    result = bool_type(width) if helper.returns_bool else hlsl_type(helper.result_width(width))
    return f"{result} {helper.name}({params}) {{"


def _smoothstep_body(w: int) -> str:
    """As the GLSL helper: the curve of clamp((x - edge0) / (edge1 - edge0)), 0
    where the edges are equal, the differences of the halves where one overflows."""
    t, z, o = hlsl_type(w), _zero(w), _one(w)
    return (
        f"{t} n = x - edge0;\n"
        f"    {t} d = edge1 - edge0;\n"
        f"    {bool_type(w)} over = ({_is_infinite('n')} ? {o} : {z}) + "
        f"({_is_infinite('d')} ? {o} : {z}) > {z};\n"
        "    n = over ? x * 0.5 - edge0 * 0.5 : n;\n"
        "    d = over ? edge1 * 0.5 - edge0 * 0.5 : d;\n"
        f"    {t} s = clamp(d == {z} ? {z} : n / d, 0.0, 1.0);\n"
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
    lambda w: f"{hlsl_type(w)} x = a - b;\n    " + _length_body(w),
    reduces=True,
)


def _normalize_body(w: int) -> str:
    """As the GLSL helper: the zero vector at 0, the infinite components'
    direction where one is infinite, matc_length's scaling of the squares."""
    if w == 1:
        return (
            f"if (x == 0.0 || {_is_infinite('x')}) {{ return (float)sign(x); }}\n"
            "    return x / abs(x);  // NaN stays NaN"
        )
    t, z = hlsl_type(w), _zero(w)
    huge, tiny = hlsl_float(LENGTH_HUGE), hlsl_float(LENGTH_TINY)
    down, up = hlsl_float(LENGTH_DOWN), hlsl_float(LENGTH_UP)
    return (
        f"{bool_type(w)} infinite = {_is_infinite('x')};\n"
        f"    {t} y = any(infinite) ? (infinite ? ({t})sign(x) : {z}) : x;\n"
        "    float d = dot(y, y);  // NaN where a component is\n"
        f"    if (d > {huge}) {{ y *= {down}; }} else if (d < {tiny}) {{ y *= {up}; }}\n"
        "    d = dot(y, y);\n"
        f"    return d == 0.0 ? {z} : y / sqrt(d);"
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
    half = hlsl_float(SELECT_THRESHOLD)

    def body(w: int) -> str:
        right = compared[1] if len(compared) > 1 else splat(w, half)
        return f"return ({compared[0]} {operator} {right}) ? {true} : {false};"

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
    rgb = {1: "float3(x, x, x)", 2: "float3(x, 0.0)", 3: "x", 4: "x.rgb"}[w]
    out = {1: "c.x", 2: "c.xy", 3: "c", 4: "float4(c, x.a)"}[w]
    return f"float3 c = {rgb};\n    {body}\n    return {out};"


def _rgb_to_hsv_body(w: int) -> str:
    """As the GLSL helper: differences of halves, so none overflows."""
    return _on_rgb(
        w,
        "float top = max(c.r, max(c.g, c.b));\n"
        "    float delta = top * 0.5 - min(c.r, min(c.g, c.b)) * 0.5;  // half the chroma\n"
        "    float3 half_c = c * 0.5;\n"
        "    float s = top > 0.0 ? delta / (top * 0.5) : 0.0;\n"
        "    float h = 0.0;\n"
        "    if (s > 0.0) {\n"
        "        if (c.r >= top) { h = (half_c.g - half_c.b) / delta; }\n"
        "        else if (c.g >= top) { h = 2.0 + (half_c.b - half_c.r) / delta; }\n"
        "        else { h = 4.0 + (half_c.r - half_c.g) / delta; }\n"
        "        h = h / 6.0;\n"
        "        if (h < 0.0) { h += 1.0; }\n"
        "    }\n"
        "    c = float3(h, s, top);",
    )


def _hsv_to_rgb_body(w: int) -> str:
    """As the GLSL helper: the hue wrapped as matc_fract, six sectors, grey below 0.0001."""
    limit, grey = hlsl_float(FRACT_INTEGER_LIMIT), hlsl_float(HSV_GREY)
    return _on_rgb(
        w,
        f"float h = abs(c.x) < {limit} ? 6.0 * (c.x - floor(c.x)) : 0.0;\n"
        "    if (h >= 6.0) { h = 0.0; }\n"
        "    float sector = floor(h);\n"
        "    float f = h - sector;\n"
        "    float s = c.y;\n"
        "    float v = c.z;\n"
        "    float p = v * (1.0 - s);\n"
        "    float q = v * (1.0 - s * f);\n"
        "    float t = v * (1.0 - s * (1.0 - f));\n"
        "    if (sector < 1.0) { c = float3(v, t, p); }\n"
        "    else if (sector < 2.0) { c = float3(q, v, p); }\n"
        "    else if (sector < 3.0) { c = float3(p, v, t); }\n"
        "    else if (sector < 4.0) { c = float3(p, q, v); }\n"
        "    else if (sector < 5.0) { c = float3(t, p, v); }\n"
        "    else { c = float3(v, p, q); }\n"
        f"    if (s < {grey}) {{ c = float3(v, v, v); }}",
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
