"""Constant folding: a node whose arguments are all constants becomes a constant.

Before:  %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = multiply (%0, %1)
After:   %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = const (6.0,)

Values come from the reference evaluator (float64), so folding computes exactly
what the reference does. A result that is not finite in 32-bit floats is left
unfolded (GLSL has no literal for it; the GPU computes it as it would anyway).
Params never fold: the host may set them.
"""

from __future__ import annotations

from dataclasses import replace

from matc import ir
from matc.evaluate import constant_values
from matc.types import FloatArray, fits_float32


def fold(material: ir.TypedMaterial) -> ir.TypedMaterial:
    nodes = material.ir.nodes
    values = constant_values(nodes)
    folded = []
    for node, value in zip(nodes, values, strict=True):
        if node.op != "const" and value is not None and _representable(value):
            node = replace(node, op="const", args=(), value=tuple(float(v) for v in value), attr="")
        folded.append(node)
    return ir.TypedMaterial(replace(material.ir, nodes=tuple(folded)))


def _representable(value: FloatArray) -> bool:
    return all(fits_float32(float(v)) for v in value.reshape(-1))
