"""Constant folding: a node whose arguments are all constants becomes a constant.

Before:  %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = multiply (%0, %1)
After:   %0 = const (2.0,) ; %1 = const (3.0,) ; %2 = const (6.0,)

Values come from the reference evaluator (float64), so folding computes exactly
what the reference does. A result that is not finite in 32-bit floats is left
unfolded (GLSL has no literal for it; the GPU computes it as it would anyway).
Params never fold: the host may set them. Besides, a constant that decides the
result alone folds the node whatever its other argument (`x / 0`, `mod(x, 0)`,
`power(x, 0)`, `x * 0`), as the node library defines them; drivers would fold
these anyway and leave the other argument's inputs inactive. A conditional whose
constant condition picks the same branch in every component is that branch
(promoted to its width), so the other branch is left out:

Before:  %0 = const (1.0,) ; %1 = const (0.0,) ; %2 = param a ; %3 = param b
         %4 = ifgreater (%0, %1, %2, %3)           output color = %4
After:   %2 = param a                              output color = %2
"""

from __future__ import annotations

from dataclasses import replace

from matc import ir
from matc.evaluate import decision, folded_values
from matc.ir.nodes import NODES
from matc.ir.types import FloatArray
from matc.passes.promote import lower_promotes

# The nodes whose constants may pick one of their other arguments (conditionals).
_CHOOSERS = frozenset(n.name for n in NODES if n.chooses)


def fold(material: ir.TypedMaterial) -> ir.TypedMaterial:
    values = folded_values(material.ir.nodes)
    forwarded: list[ir.Node] = []  # the conditionals made promotes of their branch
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
        else _forwarded(node, values, forwarded)
        if node.op in _CHOOSERS
        else node
        for node, value in zip(material.ir.nodes, values, strict=True)
    )
    folded = ir.TypedMaterial(replace(material.ir, nodes=nodes))
    # a forwarded node is a promote of its branch, lowered as a custom node's port
    return lower_promotes(folded) if forwarded else folded


def _forwarded(node: ir.Node, values: list[FloatArray | None], made: list[ir.Node]) -> ir.Node:
    """The conditional as a promote of the branch its constant condition picks
    (appended to `made`)."""
    found = decision(node, values)
    if found is None or found.chosen is None:
        return node
    made.append(
        replace(node, op=ir.PROMOTE, args=(node.args[found.chosen],), attr="", arg_spans=())
    )
    return made[-1]
