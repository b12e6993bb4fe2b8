"""Narrowing: compute only the components someone reads.

Demand flows back from the main node (color, specular and normal read three
components, shininess and alpha one): each node needs the leading components
its users read, as the node library's shapes say: an elementwise node whose
users read fewer components than it has is rewritten to compute only those (a
reduction such as dot reads its arguments whole); a constant is cut; a swizzle
keeps the components asked of it. Values that cannot narrow (texture samples,
params, texture coordinates, vector constructors, reductions) are cut by a
swizzle where a narrower user reads them; one that no user reads demands
nothing of its arguments (it is left at width 0 for dce).

Before:  %0 = param tint : vec4 ; %2 = multiply (%0, %1 wood.r) : vec4   output color = %2
After:   %0 = param tint : vec4 ; %3 = swizzle 'rgb' (%0) : vec3
         %4 = multiply (%3, %1) : vec3                                     output color = %4
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

from matc import ir
from matc.ir.nodes import BY_NAME
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import parse_swizzle
from matc.passes.cse import renumbered


def narrow(material: ir.TypedMaterial) -> ir.TypedMaterial:
    m = material.ir
    need = _demand(m)
    nodes: list[ir.Node] = []
    remap: list[int] = []
    cuts: dict[tuple[int, int], int] = {}  # (new index, width) -> its swizzle

    def cut(index: int, width: int) -> int:
        """The new node `index` cut to `width` components."""
        if nodes[index].width <= width or width <= 0:
            return index
        if (index, width) not in cuts:
            nodes.append(
                ir.Node(ir.SWIZZLE, (index,), width, nodes[index].span, attr="rgba"[:width])
            )
            cuts[(index, width)] = len(nodes) - 1
        return cuts[(index, width)]

    for old, node in enumerate(m.nodes):
        args = [remap[a] for a in node.args]
        width = _kept(node, need[old])
        if width == node.width:
            pass  # read whole: nothing to narrow
        elif node.op == ir.CONST:
            node = replace(node, width=width, value=node.value[:width])
        elif node.op == ir.SWIZZLE:
            node = replace(node, width=width, attr=node.attr[:width])
        elif node.op in CONSTRUCTORS:
            node, args = _narrow_constructor(node, args, width, nodes, cut)
        elif _narrowable(node):
            shape, ports = BY_NAME[node.op].shape, BY_NAME[node.op].value_ports
            args = [
                cut(a, shape.reads(port, width, nodes[a].width))
                for port, a in zip(ports, args, strict=True)
            ]
            node = replace(node, width=width)
        else:  # read by no one (a texture, a reduction): width 0 until dce drops it
            node = replace(node, width=0)
        if node.op == ir.SWIZZLE and nodes[args[0]].op in CONSTRUCTORS:
            node, args = _through_constructor(node, nodes[args[0]], args, nodes)
        nodes.append(ir.with_args(node, tuple(args)))
        remap.append(len(nodes) - 1)
    # A field reads its first components; cut a wider value the same way.
    outputs = tuple((f, cut(remap[n], _reads(m, f, m.nodes[n].width))) for f, n in m.outputs)
    lean = renumbered(m, tuple(nodes), remap)
    return ir.TypedMaterial(replace(lean, outputs=outputs))


def _reads(m: ir.Material, field: str, width: int) -> int:
    spec = SHADING_MODELS[m.shading].field(field)
    return min(width, spec.width) if spec is not None else width


CONSTRUCTORS = ir.VECTORS  # (named here: the rules below read them often)
_STRUCTURAL = frozenset({ir.CONST, ir.SWIZZLE, *CONSTRUCTORS})  # always narrowable


def _narrow_constructor(
    node: ir.Node,
    args: list[int],
    width: int,
    nodes: list[ir.Node],
    cut: Callable[[int, int], int],
) -> tuple[ir.Node, list[int]]:
    """vecN(...) keeping the arguments that give its first `width` components
    (cutting the last one); one component left is that component itself."""
    if len(args) == 1 and nodes[args[0]].width == 1:  # a splat
        kept = args
    else:
        kept, total = [], 0
        for arg in args:
            if total >= width:
                break
            take = min(nodes[arg].width, width - total)
            kept.append(cut(arg, take))
            total += take
    whole = len(kept) == 1 and nodes[kept[0]].width == width
    if width == 1 or whole:  # one argument gives it all: an identity swizzle of it
        return replace(node, op=ir.SWIZZLE, width=width, attr="rgba"[:width], arg_spans=()), kept[
            :1
        ]
    return replace(node, op=ir.vector(width), width=width, arg_spans=()), kept


def _through_constructor(
    node: ir.Node, built: ir.Node, args: list[int], nodes: list[ir.Node]
) -> tuple[ir.Node, list[int]]:
    """`vec3(uv, k).b` is `k`: components that all come from one argument of a
    vector constructor are read from that argument, so the others (and what
    only they read) are left out."""
    sources: list[tuple[int, int]] = []  # per component of `built`: (argument, index)
    for arg in built.args:
        width = nodes[arg].width
        splat = len(built.args) == 1 and width == 1
        sources += [(arg, 0)] * built.width if splat else [(arg, i) for i in range(width)]
    picked = [sources[i] for i in parse_swizzle(node.attr) or ()]
    if not picked or len({arg for arg, _ in picked}) != 1:
        return node, args
    attr = "".join("rgba"[index] for _, index in picked)
    return replace(node, attr=attr, arg_spans=()), [picked[0][0]]


def _narrowable(node: ir.Node) -> bool:
    if node.op in _STRUCTURAL:
        return True
    definition = BY_NAME.get(node.op)
    return (
        definition is not None and definition.shape.elementwise and definition.evaluate is not None
    )


def _kept(node: ir.Node, need: int) -> int:
    """The node's width after narrowing, where its users read `need` components:
    those, where it narrows; all of them where it does not, unless no one reads
    it (0), so that a node left for dce demands nothing of its arguments."""
    if _narrowable(node) or (need == 0 and node.args):
        return need
    return node.width


def _demand(m: ir.Material) -> list[int]:
    """How many leading components of each node its users read."""
    need = [0] * len(m.nodes)
    for field, root in m.outputs:
        need[root] = max(need[root], _reads(m, field, m.nodes[root].width))
    for index in range(len(m.nodes) - 1, -1, -1):
        node = m.nodes[index]
        width = _kept(node, need[index])
        if width == 0:
            continue
        widths = [m.nodes[a].width for a in node.args]
        for position, arg in enumerate(node.args):
            demand = _arg_demand(node, position, width, widths[position], widths)
            need[arg] = max(need[arg], demand)
    return need


def _arg_demand(
    node: ir.Node, position: int, width: int, arg_width: int, widths: Sequence[int] = ()
) -> int:
    if node.op == ir.SWIZZLE:
        indices = parse_swizzle(node.attr[:width]) or (arg_width - 1,)
        return max(indices) + 1
    if node.op in CONSTRUCTORS:
        if len(node.args) == 1 and arg_width == 1:
            return 1  # a splat reads its float whatever is kept
        offset = sum(widths[:position])  # the components before this argument
        return max(0, min(arg_width, width - offset))
    definition = BY_NAME.get(node.op)
    if definition is None:
        return arg_width
    return definition.shape.reads(definition.value_ports[position], width, arg_width)
