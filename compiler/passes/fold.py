"""Constant folding: a node whose arguments are all constants becomes a constant.

Before:  %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = multiply (%0, %1)
After:   %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = const (6.0,)

Values come from the reference evaluator (float64), so folding computes exactly
what the reference does. A result that is not finite in 32-bit floats is left
unfolded (GLSL has no literal for it; the GPU computes it as it would anyway).
Params never fold: the host may set them. Besides, a constant that decides the
result alone folds the node whatever its other argument (`x / 0`, `mod(x, 0)`,
`power(x, 0)`, `x * 0`), as the node library defines them; drivers would fold
these anyway and leave the other argument's inputs inactive.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from matc import ir
from matc.evaluate import apply
from matc.liveness import absorbed
from matc.nodes import BY_NAME
from matc.types import FloatArray, fits_float32


def fold(material: ir.TypedMaterial) -> ir.TypedMaterial:
    nodes = list(material.ir.nodes)
    values: list[FloatArray | None] = []  # constants so far (the folded nodes)
    for index, node in enumerate(nodes):
        value = _value(node, values)
        if node.op != "const" and value is not None:
            nodes[index] = replace(
                node,
                op="const",
                args=(),
                value=tuple(float(v) for v in value.reshape(-1)),
                attr="",
                arg_spans=(),
            )
        values.append(value)
    return ir.TypedMaterial(replace(material.ir, nodes=tuple(nodes)))


def _value(node: ir.Node, values: list[FloatArray | None]) -> FloatArray | None:
    """The node's constant value, if it has one that fits a GLSL literal."""
    if node.op == "const":
        return np.array(node.value, dtype=np.float64)
    if absorbed(node, values):
        rule = BY_NAME[node.op].absorbing
        assert rule is not None
        return np.full(node.width, rule.result)
    args = [values[a] for a in node.args]
    if any(a is None for a in args) or node.op == ir.ERROR:
        return None
    computed = apply(node, [a for a in args if a is not None])
    return computed if computed is not None and _representable(computed) else None


def _representable(value: FloatArray) -> bool:
    return all(fits_float32(float(v)) for v in value.reshape(-1))
