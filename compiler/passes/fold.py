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
from matc.types import FloatArray, fits_float32


def fold(material: ir.TypedMaterial) -> ir.TypedMaterial:
    nodes = list(material.ir.nodes)
    for index, node in enumerate(nodes):
        if node.op == "const":
            continue
        args = [nodes[a] for a in node.args]
        value = _absorbed(node, args)
        if value is None and all(a.op == "const" for a in args):
            computed = apply(node, [np.array(a.value) for a in args])
            if computed is not None and _representable(computed):
                value = tuple(float(v) for v in computed.reshape(-1))
        if value is not None:
            nodes[index] = replace(node, op="const", args=(), value=value, attr="", arg_spans=())
    return ir.TypedMaterial(replace(material.ir, nodes=tuple(nodes)))


# A constant argument that fixes the result whatever the other one is, by the
# node's documented rule: x / 0 = 0, mod(x, 0) = 0, power(x, 0) = 1, and x * 0 =
# 0 (for finite x; GLSL promises no IEEE infinities, and drivers fold it too).
_ABSORBING = {
    "divide": (1, 0.0, 0.0),
    "mod": (1, 0.0, 0.0),
    "power": (1, 0.0, 1.0),
    "multiply": (None, 0.0, 0.0),
}


def _absorbed(node: ir.Node, args: list[ir.Node]) -> tuple[float, ...] | None:
    rule = _ABSORBING.get(node.op)
    if rule is None:
        return None
    position, absorbing, result = rule
    candidates = range(len(args)) if position is None else [position]
    for i in candidates:
        arg = args[i]
        if (
            arg.op == "const"
            and all(v == absorbing for v in arg.value)
            and (arg.width == node.width or arg.width == 1)
        ):
            return (result,) * node.width
    return None


def _representable(value: FloatArray) -> bool:
    return all(fits_float32(float(v)) for v in value.reshape(-1))
