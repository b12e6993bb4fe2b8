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

from matc import ir
from matc.evaluate import folded_values


def fold(material: ir.TypedMaterial) -> ir.TypedMaterial:
    values = folded_values(material.ir.nodes)
    nodes = tuple(
        replace(
            node,
            op=ir.CONST,
            args=(),
            value=tuple(float(v) for v in value.reshape(-1)),
            attr="",
            arg_spans=(),
        )
        if value is not None and node.op != ir.CONST
        else node
        for node, value in zip(material.ir.nodes, values, strict=True)
    )
    return ir.TypedMaterial(replace(material.ir, nodes=nodes))
