"""The WGSL implementation of every node of the library (matc.ir.nodes): a
template over the argument expressions, `{0}`, `{1}`, ..., each already
promoted to the width its port takes (WGSL's built-ins take no scalar beside a
vector, its operators do); how tightly the result binds; and the guarded
helper it calls, where WGSL leaves a result undefined. The structural nodes
(const, param, swizzle, the vector constructors) are written by the writer
itself: their templates say the form. tests/test_node_library.py holds this
table to the node library: every node has an implementation here.
"""

from __future__ import annotations

from matc import ir
from matc.backends.expressions import (
    PREC_ATOM,
    PREC_PRODUCT,
    PREC_SUM,
    PREC_UNARY,
    Implementation,
)
from matc.backends.textures import TextureCalls
from matc.backends.wgsl import helpers, noise
from matc.backends.wgsl.helpers import Helper

__all__ = [
    "IMPLEMENTATIONS",
    "PREC_ATOM",
    "PREC_PRODUCT",
    "PREC_SUM",
    "PREC_UNARY",
    "Implementation",
]


def _call(name: str) -> Implementation:
    return Implementation(f"{name}({{0}})")


def _call2(name: str) -> Implementation:
    return Implementation(f"{name}({{0}}, {{1}})")


def _guarded(helper: Helper) -> Implementation:
    args = ", ".join(f"{{{i}}}" for i in range(len(helper.params)))
    return Implementation(f"{{helper}}({args})", helper=helper)


IMPLEMENTATIONS: dict[str, Implementation] = {
    "add": Implementation("{0} + {1}", PREC_SUM),
    "subtract": Implementation("{0} - {1}", PREC_SUM),
    "multiply": Implementation("{0} * {1}", PREC_PRODUCT),
    "divide": _guarded(helpers.DIVIDE),
    "negate": Implementation("-{0}", PREC_UNARY),
    "power": _guarded(helpers.POWER),
    "sqrt": _guarded(helpers.SQRT),
    "log": _guarded(helpers.LOG),
    "floor": _call("floor"),  # exact, as the node: ±inf stays ±inf
    "ceil": _call("ceil"),
    "trunc": _call("trunc"),
    "round": _call("round"),  # halfway to even, as WGSL defines it
    "step": _guarded(helpers.STEP),
    "exp": _call("exp"),  # IEEE, as the node: +inf past the range
    "exp2": _call("exp2"),
    "log2": _guarded(helpers.LOG2),
    "sin": _call("sin"),  # within the GPU's bound: see the node's edges
    "cos": _call("cos"),
    "tan": _call("tan"),
    "asin": _guarded(helpers.ASIN),
    "acos": _guarded(helpers.ACOS),
    "atan2": _guarded(helpers.ATAN2),
    "smoothstep": _guarded(helpers.SMOOTHSTEP),  # not the built-in: edges below
    "min": _call2("min"),
    "max": _call2("max"),
    "sign": _call("sign"),
    "abs": _call("abs"),
    "fract": _guarded(helpers.FRACT),
    "mod": _guarded(helpers.MOD),
    "clamp": Implementation("min(max({0}, {1}), {2})"),
    "lerp": _guarded(helpers.LERP),
    # a reduction; WGSL's dot takes vectors only: of two floats, their product
    "dot": Implementation("dot({0}, {1})", scalar=Implementation("{0} * {1}", PREC_PRODUCT)),
    "length": _guarded(helpers.LENGTH),  # the built-in overflows where the squares do
    "distance": _guarded(helpers.DISTANCE),  # matc_length of a - b
    "normalize": _guarded(helpers.NORMALIZE),  # the built-in is undefined at 0, overflows
    # selections, not blends: the branch not picked never reaches the result
    "ifgreater": _guarded(helpers.IFGREATER),
    "ifgreatereq": _guarded(helpers.IFGREATEREQ),
    "ifequal": _guarded(helpers.IFEQUAL),
    "select": _guarded(helpers.SELECT),
    "rgbtohsv": _guarded(helpers.RGBTOHSV),  # MaterialX's formulas (no built-in)
    "hsvtorgb": _guarded(helpers.HSVTORGB),
    "cross": _call2("cross"),  # IEEE, as the node (always of vec3s)
    # GLSL's formulas; the built-ins take vectors only: of floats, the x of the
    # vec2s (x, 0), which is the same formula
    "reflect": Implementation(
        "reflect({0}, {1})", scalar=Implementation("reflect(vec2f({0}, 0.0), vec2f({1}, 0.0)).x")
    ),
    "refract": Implementation(
        "refract({0}, {1}, {2})",
        scalar=Implementation("refract(vec2f({0}, 0.0), vec2f({1}, 0.0), {2}).x"),
    ),
    # MaterialX's noises, its lookup3 hash in u32 (matc.backends.wgsl.noise)
    "noise2d": _guarded(noise.NOISE2D),
    "noise3d": _guarded(noise.NOISE3D),
    "cellnoise2d": _guarded(noise.CELLNOISE2D),
    "cellnoise3d": _guarded(noise.CELLNOISE3D),
    "worleynoise2d": _guarded(noise.WORLEYNOISE2D),
    "worleynoise3d": _guarded(noise.WORLEYNOISE3D),
    "fractal2d": _guarded(noise.FRACTAL2D),
    "fractal3d": _guarded(noise.FRACTAL3D),
    ir.TEXTURE: Implementation("textureSample({texture}, {sampler}, {0})"),
    ir.TEXCOORD: Implementation("varyings.TexCoord"),
    **{v: Implementation(f"{v}f({{args}})") for v in ir.VECTORS},
    ir.CONST: Implementation("{value}"),
    ir.PARAM: Implementation("uniforms.{name}"),
    ir.SWIZZLE: Implementation("{0}.{components}"),
}

# A texture with a level of detail (`lod:`, `bias:`; matc.backends.textures):
# its call, {level} the amount. Bias, as the plain call, takes implicit
# derivatives: only in uniform control flow, which every texture call is in
# (matc writes no branch around one).
TEXTURE_CALLS = TextureCalls(
    lod="textureSampleLevel({texture}, {sampler}, {0}, {level})",
    bias="textureSampleBias({texture}, {sampler}, {0}, {level})",
)
