"""WGSL's literal syntax: float literals, constant vectors, promotion.

naga evaluates a constant expression (literals alone, at any depth) in abstract
precision at compile time, and refuses one whose value is infinite, NaN or out
of f32's range ("cannot represent the abstract value", "Divide operation
overflowed"). So an infinite or NaN constant is written as a value the
compiler does not fold: `bitcast<f32>(0x7f800000u)` (+inf), and an operation
whose operands are all constants passes its first one through `matc_runtime`
(the writer's part), so that it is computed at run time in f32, as GLSL does."""

from __future__ import annotations

import math

import numpy as np

from matc.ir.types import pad_value

_BITS = {math.inf: "0x7f800000u", -math.inf: "0xff800000u"}
NAN_BITS = "0x7fc00000u"


def wgsl_type(width: int) -> str:
    return "f32" if width == 1 else f"vec{width}f"


def wgsl_float(value: float) -> str:
    """The shortest WGSL literal that reads back as the same 32-bit float; a
    bitcast of its bits where the value is not finite."""
    single = np.float32(value)
    if not np.isfinite(single):
        bits = NAN_BITS if np.isnan(single) else _BITS[float(single)]
        return f"bitcast<f32>({bits})"
    positional = np.format_float_positional(single, unique=True, trim="0")
    scientific = np.format_float_scientific(single, unique=True, trim="0", exp_digits=1)
    return positional if len(positional) <= len(scientific) else scientific


def wgsl_constant(values: tuple[float, ...]) -> str:
    literals = [wgsl_float(v) for v in values]
    if len(values) == 1:
        return literals[0]
    if len(set(literals)) == 1:
        return f"{wgsl_type(len(values))}({literals[0]})"
    return f"{wgsl_type(len(values))}({', '.join(literals)})"


def promote_wgsl(expr: str, width_from: int, to_width: int) -> str:
    """WGSL text that promotes `expr` (already an atom) to `to_width`."""
    if width_from == to_width:
        return expr
    target = wgsl_type(to_width)
    if width_from == 1:
        return f"{target}({expr})"
    pads = ", ".join(wgsl_float(pad_value(width_from, i)) for i in range(width_from, to_width))
    return f"{target}({expr}, {pads})"


def splat(width: int, literal: str) -> str:
    """A literal at `width` (WGSL's built-ins take no scalar beside a vector)."""
    return literal if width == 1 else f"{wgsl_type(width)}({literal})"
