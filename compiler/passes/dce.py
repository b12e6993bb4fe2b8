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
from matc.check import ignored_fields
from matc.evaluate import constant_values
from matc.passes.cse import renumbered


def dce(material: ir.TypedMaterial) -> ir.TypedMaterial:
    lean = replace(material.ir, outputs=needed_outputs(material.ir))
    if _black_without_highlights(lean):
        lean = replace(
            lean,
            shading="unlit",
            outputs=tuple((f, n) for f, n in lean.outputs if f in ("color", "alpha")),
        )
    live = ir.reachable(lean.nodes, [node for _, node in lean.outputs])
    remap: list[int] = []
    kept: list[ir.Node] = []
    for node, alive in zip(lean.nodes, live, strict=True):
        remap.append(len(kept) if alive else -1)
        if alive:
            kept.append(replace(node, args=tuple(remap[a] for a in node.args)))
    return ir.TypedMaterial(renumbered(lean, tuple(kept), remap))


def needed_outputs(material: ir.Material) -> tuple[tuple[str, int], ...]:
    fields = dict(material.outputs)
    drop = set(ignored_fields(material))
    specular = fields.get("specular")
    if specular is None or _is_zero(material, specular, 3):
        drop |= {"specular", "shininess"}
    return tuple((name, node) for name, node in material.outputs if name not in drop)


def _is_zero(material: ir.Material, node: int, components: int) -> bool:
    """Whether a node is the constant 0 in its first components, folded or not
    (so -O0 leaves out the same terms; the driver would fold them anyway)."""
    value = constant_values(material.nodes[: node + 1])[node]
    return value is not None and bool((value[:components] == 0.0).all())


def _black_without_highlights(material: ir.Material) -> bool:
    """A black diffuse colour and no specular term: lighting adds nothing (every
    term is a product with a zero), so no light, normal or view is needed."""
    fields = dict(material.outputs)
    color = fields.get("color")
    return (
        material.shading != "unlit"
        and "specular" not in fields
        and color is not None
        and _is_zero(material, color, 3)
    )
