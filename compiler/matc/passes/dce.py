"""Dead nodes: keep only what the main node reaches, given what the scene needs.

First the fields the lighting can do without are dropped: alpha under opaque
blending; specular and shininess when specular is the constant 0 (no specular
term, so no view vector either); and with a black diffuse colour besides, the
lighting itself (the material becomes unlit: every lit term would be 0).
Then every node the remaining fields do not reach is removed and the rest
renumbered, order kept.

Before:  %0 = const (0.0,) ; %1 = const (40.0,)   output specular = %0, shininess = %1
After:   (no nodes)                               (no specular, no shininess)
"""

from __future__ import annotations

from dataclasses import replace

from matc import ir
from matc.evaluate import folded_values
from matc.ir.types import FloatArray, all_fit_float32
from matc.liveness import decided_value, lighting_adds_nothing, unneeded_fields
from matc.passes.cse import renumbered


def dce(material: ir.TypedMaterial) -> ir.TypedMaterial:
    m = material.ir
    values = folded_values(m.nodes)
    # Constants that decide a node (x * 0 is 0) are the language's rule, not an
    # optimisation: the node becomes that constant at -O0 too.
    nodes = tuple(_decided_constant(i, node, values) for i, node in enumerate(m.nodes))
    unneeded = unneeded_fields(m, values)
    lean = replace(m, nodes=nodes, outputs=tuple((f, n) for f, n in m.outputs if f not in unneeded))
    if lighting_adds_nothing(m, values):
        lean = replace(lean, shading="unlit")
    live = ir.reachable(lean.nodes, [node for _, node in lean.outputs])
    remap: list[int] = []
    kept: list[ir.Node] = []
    for node, alive in zip(lean.nodes, live, strict=True):
        remap.append(len(kept) if alive else -1)
        if alive:
            kept.append(ir.with_args(node, tuple([remap[a] for a in node.args])))  # (see cse)
    return ir.TypedMaterial(renumbered(lean, tuple(kept), remap))


def _decided_constant(index: int, node: ir.Node, values: list[FloatArray | None]) -> ir.Node:
    value = decided_value(index, node, values) if node.op != ir.CONST else None
    if value is None or not all_fit_float32(value):
        return node
    return replace(
        node, op=ir.CONST, args=(), value=tuple(float(v) for v in value), attr="", arg_spans=()
    )
