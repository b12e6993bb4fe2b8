"""GLSL's literal syntax: float literals, constant vectors and promotion written
as constructors. The values are the language's (matc.ir.types.pad_value); only
their spelling is GLSL's."""

from __future__ import annotations

import numpy as np

from matc.ir.types import pad_value, type_name


def glsl_float(value: float) -> str:
    """The shortest GLSL literal that reads back as the same 32-bit float."""
    single = np.float32(value)
    positional = np.format_float_positional(single, unique=True, trim="0")
    scientific = np.format_float_scientific(single, unique=True, trim="0", exp_digits=1)
    return positional if len(positional) <= len(scientific) else scientific


def glsl_constant(values: tuple[float, ...]) -> str:
    literals = [glsl_float(v) for v in values]
    if len(values) == 1:
        return literals[0]
    if len(set(literals)) == 1:
        return f"{type_name(len(values))}({literals[0]})"
    return f"{type_name(len(values))}({', '.join(literals)})"


def promote_glsl(expr: str, width_from: int, to_width: int) -> str:
    """GLSL text that promotes `expr` (already an atom) to `to_width`."""
    if width_from == to_width:
        return expr
    target = type_name(to_width)
    if width_from == 1:
        return f"{target}({expr})"
    pads = ", ".join(glsl_float(pad_value(width_from, i)) for i in range(width_from, to_width))
    return f"{target}({expr}, {pads})"


def zero(width: int) -> str:
    return "0.0" if width == 1 else f"{type_name(width)}(0.0)"


def one(width: int) -> str:
    return "1.0" if width == 1 else f"{type_name(width)}(1.0)"


def equal(width: int, a: str, b: str) -> str:
    return f"{a} == {b}" if width == 1 else f"equal({a}, {b})"


def greater(width: int, a: str, b: str) -> str:
    return f"{a} > {b}" if width == 1 else f"greaterThan({a}, {b})"
