"""The float64 reference evaluator of the node semantics.

Every value is an array whose last axis holds the components (width 1..4); the
leading axes are fragments (or nothing, for constants). The node library gives
each node's arithmetic; this module adds what is the same for all of them:
promotion of arguments (to the width the node's shape gives them), swizzles and
vector constructors. Constant folding uses
`constant_values`, so the folder and the reference can never disagree.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from matc import ir
from matc.ir.nodes import BY_NAME, Decision, operand_width, port_width
from matc.ir.types import FloatArray, all_fit_float32, parse_swizzle, promote_array


def apply(node: ir.Node, args: Sequence[FloatArray]) -> FloatArray | None:
    """The value of a node from its argument values; None for a source node
    (param, texture, texcoord) whose value comes from outside."""
    if node.op == ir.CONST:
        return np.array(node.value, dtype=np.float64)
    if node.op == ir.SWIZZLE:
        indices = parse_swizzle(node.attr)
        assert indices is not None
        return args[0][..., list(indices)]
    if node.op == ir.PROMOTE:  # a custom node's port: the other arguments only widen it
        return promote_array(args[0], node.width)
    if node.op in ir.VECTORS:
        if len(args) == 1 and args[0].shape[-1] == 1:
            return promote_array(args[0], node.width)
        lead = np.broadcast_shapes(*(a.shape[:-1] for a in args))
        return np.concatenate([np.broadcast_to(a, lead + a.shape[-1:]) for a in args], axis=-1)
    definition = BY_NAME.get(node.op)
    if definition is None or definition.evaluate is None:
        return None
    operand = operand_width(definition.ports, [a.shape[-1] for a in args])
    promoted = [
        promote_array(value, port_width(port, operand))
        for port, value in zip(definition.ports, args, strict=True)
    ]
    return definition.evaluate(*promoted)


def constant_values(nodes: Sequence[ir.Node]) -> list[FloatArray | None]:
    """The value of every node that depends on constants only, in one sweep."""
    values: list[FloatArray | None] = []
    for node in nodes:
        if node.op == ir.ERROR or node.width == 0:
            values.append(None)
            continue
        args = [values[a] for a in node.args]
        if any(a is None for a in args):
            values.append(None)
            continue
        values.append(apply(node, [a for a in args if a is not None]))
    return values


def decision(node: ir.Node, values: Sequence[FloatArray | None]) -> Decision | None:
    """What the node library's `decide` rule makes of the node's constant
    arguments (x * 0, x / 0, mod(x, 0), power(x, 0), clamp with constant
    min >= max, lerp with t = 0 or 1 towards a constant end), else None. A node
    of width 0 has no value: narrowing leaves a node that no one reads at width
    0 over arguments of their own widths, until dce drops it."""
    definition = BY_NAME.get(node.op)
    if definition is None or definition.decide is None or node.width == 0:
        return None
    return definition.decide(node.width, [values[a] for a in node.args])


def decided(node: ir.Node, values: Sequence[FloatArray | None]) -> FloatArray | None:
    """The node's value where constant arguments decide it whatever the others are."""
    found = decision(node, values)
    return found.value if found is not None else None


# The nodes with a `decide` rule (the rest need every argument constant).
_DECIDERS = frozenset(n.name for n in BY_NAME.values() if n.decide is not None)


def absorbed(node: ir.Node, values: Sequence[FloatArray | None]) -> bool:
    """Whether constants decide the node's value by themselves."""
    return node.op in _DECIDERS and decided(node, values) is not None


def folded_values(nodes: Sequence[ir.Node]) -> list[FloatArray | None]:
    """What the constant folder makes of every node: its value where it depends
    on constants only, or where an absorbing constant decides it (x * 0), and
    the result fits a 32-bit literal. The checker and the passes judge which
    fields and nodes matter by these values, so they agree with the folder."""
    values: list[FloatArray | None] = []
    for node in nodes:
        values.append(_folded(node, values))
    return values


def _folded(node: ir.Node, values: list[FloatArray | None]) -> FloatArray | None:
    if node.op == ir.CONST:
        return np.array(node.value, dtype=np.float64)
    if node.op == ir.ERROR or node.width == 0 or not node.args:
        return None  # a source (param, texcoord) or a node already reported
    known = [v for v in (values[a] for a in node.args) if v is not None]
    if len(known) < len(node.args):
        return decided(node, values) if node.op in _DECIDERS else None
    computed = apply(node, known)
    if computed is None or not all_fit_float32(computed):
        return None
    return computed
