"""Common subexpressions: nodes that compute the same thing become one node.

Before:  %2 = multiply (%0, %1) ; a   %3 = multiply (%0, %1) ; b   %4 = add (%2, %3)
After:   %2 = multiply (%0, %1) ; a   %3 = add (%2, %2)

Two nodes are the same when kind, type, attributes, values and (already merged)
arguments are. The first node in source order keeps its name; the IR's bindings
are pointed at the survivor. One sweep suffices because arguments come first.
"""

from __future__ import annotations

import math
from dataclasses import replace

from matc import ir


def cse(material: ir.TypedMaterial) -> ir.TypedMaterial:
    nodes = material.ir.nodes
    canonical: dict[tuple[object, ...], int] = {}
    remap: list[int] = []
    kept: list[ir.Node] = []
    for node in nodes:
        args = tuple([remap[a] for a in node.args])  # (a list: faster than a generator)
        # Params are distinct by name; everything else by what it computes.
        key = (
            node.op,
            args,
            node.width,
            _signed(node.value) if node.value else (),  # (most nodes have no value)
            node.attr,
            node.name if node.op == ir.PARAM else None,
        )
        survivor = canonical.setdefault(key, len(kept))  # (one hash of the key, not two)
        remap.append(survivor)
        if survivor < len(kept):  # the same as an earlier node
            if kept[survivor].name is None and node.name is not None:
                kept[survivor] = replace(kept[survivor], name=node.name, span=node.span)
            continue
        kept.append(ir.with_args(node, args))
    return ir.TypedMaterial(renumbered(material.ir, tuple(kept), remap))


def _signed(value: tuple[float, ...]) -> tuple[tuple[float, float], ...]:
    """The components with their signs: -0.0 is not 0.0."""
    return tuple((v, math.copysign(1.0, v)) for v in value)


def renumbered(material: ir.Material, nodes: tuple[ir.Node, ...], remap: list[int]) -> ir.Material:
    """The material with new nodes, every reference mapped through `remap`
    (-1 drops a reference: a binding or param whose node is gone)."""
    return replace(
        material,
        nodes=nodes,
        outputs=tuple((field, remap[n]) for field, n in material.outputs),
        bindings=tuple(
            b if remap[b.node] == b.node else ir.Binding(b.name, remap[b.node], b.span, b.name_span)
            for b in material.bindings
            if remap[b.node] >= 0
        ),
        params=tuple(
            replace(p, node=remap[p.node], default=None)
            for p in material.params
            if remap[p.node] >= 0
        ),
        calls=tuple(_renumbered_call(c, remap) for c in material.calls),
    )


def _renumbered_call(call: ir.CallSite, remap: list[int]) -> ir.CallSite:
    """A call site's ports and outputs through `remap` (-1: gone); its bindings
    whose nodes are gone are dropped."""
    return replace(
        call,
        ports=tuple((name, remap[n] if n >= 0 else -1) for name, n in call.ports),
        outputs=tuple((name, remap[n] if n >= 0 else -1) for name, n in call.outputs),
        bindings=tuple(replace(b, node=remap[b.node]) for b in call.bindings if remap[b.node] >= 0),
    )
