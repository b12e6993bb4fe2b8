"""HLSL's literal syntax: float literals, constant vectors, promotion.

A float literal is the shortest decimal that reads back as the same 32-bit
float. HLSL has no literal for an infinity or NaN (`1.#INF` is MSVC's printing,
which only some compilers read back), so a non-finite constant is the float
of its bits: `asfloat(0x7f800000u)` (+inf). A vector constructor takes every
component (SM5 compilers refuse `float3(x)`), and a scalar is promoted by an
explicit cast, `(float3)x`: no implicit conversion is left to the compiler."""

from __future__ import annotations

import math

import numpy as np

from matc.ir.types import pad_value

_BITS = {math.inf: "0x7f800000u", -math.inf: "0xff800000u"}
NAN_BITS = "0x7fc00000u"


def hlsl_type(width: int) -> str:
    return "float" if width == 1 else f"float{width}"


def bool_type(width: int) -> str:
    return "bool" if width == 1 else f"bool{width}"


def hlsl_float(value: float) -> str:
    """The shortest HLSL literal that reads back as the same 32-bit float; the
    float of its bits where the value is not finite."""
    single = np.float32(value)
    if not np.isfinite(single):
        bits = NAN_BITS if np.isnan(single) else _BITS[float(single)]
        return f"asfloat({bits})"
    positional = np.format_float_positional(single, unique=True, trim="0")
    scientific = np.format_float_scientific(single, unique=True, trim="0", exp_digits=1)
    return positional if len(positional) <= len(scientific) else scientific


def hlsl_constant(values: tuple[float, ...]) -> str:
    literals = [hlsl_float(v) for v in values]
    if len(values) == 1:
        return literals[0]
    return f"{hlsl_type(len(values))}({', '.join(literals)})"


def promote_hlsl(expr: str, width_from: int, to_width: int) -> str:
    """HLSL text that promotes `expr` (already an atom) to `to_width`: a scalar
    by a cast (parenthesised: an atom), a vector padded as the language pads."""
    if width_from == to_width:
        return expr
    target = hlsl_type(to_width)
    if width_from == 1:
        return f"(({target}){expr})"
    pads = ", ".join(hlsl_float(pad_value(width_from, i)) for i in range(width_from, to_width))
    return f"{target}({expr}, {pads})"


def splat(width: int, literal: str) -> str:
    """A literal at `width`, every component written."""
    return literal if width == 1 else f"{hlsl_type(width)}({', '.join([literal] * width)})"
