"""Promotion at custom-node ports: every `promote` node becomes plain IR.

A call's ports and result were lowered as `promote` nodes (matc.resolve), so
the checker could type them; after it, one that changes nothing is its
argument, and one that widens is a vector constructor with the padding that
promotion gives (ir.types: a float splats; a vec2 or vec3 is padded with 0,
alpha with 1). Runs first and always (at -O0 too): no later pass and no
backend meets a `promote`, so a call costs nothing a hand-written copy would
not.

Before:  %0 = param k : float ; %1 = promote (%0) : vec3 ; %2 = texcoord : vec2
         %3 = promote (%2) : vec2
After:   %0 = param k : float ; %1 = vec3 (%0) : vec3 ; %2 = texcoord : vec2
"""

from __future__ import annotations

from matc import ir
from matc.ir.types import pad_value
from matc.passes.cse import renumbered


def lower_promotes(material: ir.TypedMaterial) -> ir.TypedMaterial:
    nodes = material.ir.nodes
    if not any(node.op == ir.PROMOTE for node in nodes):
        return material
    kept: list[ir.Node] = []
    remap: list[int] = []
    for node in nodes:
        args = tuple(remap[a] for a in node.args)
        if node.op != ir.PROMOTE:
            remap.append(len(kept))
            kept.append(ir.with_args(node, args))
            continue
        value = args[0]
        if kept[value].width == node.width:
            if node.name is not None and kept[value].name is None:
                kept[value] = ir.with_name(kept[value], node.name)
            remap.append(value)
            continue
        remap.append(_widen(kept, node, value))
    return ir.TypedMaterial(renumbered(material.ir, tuple(kept), remap))


def _widen(kept: list[ir.Node], node: ir.Node, value: int) -> int:
    """Append the constructor that promotes `value` to the node's width."""
    width, have = node.width, kept[value].width
    args = [value]
    if have > 1:
        for index in range(have, width):
            constant = ir.Node(
                ir.CONST, (), 1, node.span, value=(pad_value(have, index),), call=node.call
            )
            kept.append(constant)
            args.append(len(kept) - 1)
    constructor = ir.Node(
        ir.vector(width),
        tuple(args),
        width,
        node.span,
        node.name,
        arg_spans=(node.span,) * len(args),
        call=node.call,
    )
    kept.append(constructor)
    return len(kept) - 1
