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

Demand is of leading components, so first a swizzle that reads others of an
elementwise node it alone reads is pushed through it, onto each generic
argument (`min(a, b).b` is `min(a.b, b.b)`): the node then computes only the
components read, and a component that only promotion gives (a vec2's padding
0, alpha 1: ir.types) is that constant, so the argument, and what only it
reads, is left out; a node whose arguments became constants is folded. The
nodes pushing makes are appended and swept before the swizzle they replace, so
the one renumbering sweep below stays the only one (an explicit stack pushes
through chains: no recursion).

Before:  %0 = param k : vec3 ; %1 = texcoord : vec2 ; %2 = min (%0, %1) : vec3
         %3 = swizzle 'b' (%2) : float
After:   %0 = param k : vec3 ; %1 = texcoord : vec2 ; %2 = min (%0, %1) : vec3
         %4 = swizzle 'b' (%0) : float ; %5 = const (0.0,) : float
         %6 = min (%4, %5) : float                  (%1 and %2 are left to dce)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from functools import cache

from matc import ir
from matc.evaluate import folded_values
from matc.ir.nodes import BY_NAME, PortKind
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import pad_value, parse_swizzle
from matc.passes.cse import renumbered


def narrow(material: ir.TypedMaterial) -> ir.TypedMaterial:
    m = material.ir
    given, order, aliases = _pushed_swizzles(m)
    need = _demand(m, given, order)
    nodes: list[ir.Node] = []
    remap: list[int] = [0] * len(given)  # by the index in `given`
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

    for old in order:
        node = given[old]
        args = [remap[a] for a in node.args]
        if old in aliases:  # a swizzle pushed: what it was pushed into
            remap[old] = args[0]
            continue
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
            node = ir.with_width(node, width)  # (most nodes of a vec4 chain read as vec3)
        else:  # read by no one (a texture, a reduction): width 0 until dce drops it
            node = replace(node, width=0)
        if node.op == ir.SWIZZLE and nodes[args[0]].op in CONSTRUCTORS:
            node, args = _through_constructor(node, nodes[args[0]], args, nodes)
        nodes.append(ir.with_args(node, tuple(args)))
        remap[old] = len(nodes) - 1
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
    picked = [sources[i] for i in _indices(node.attr) or ()]
    if not picked or len({arg for arg, _ in picked}) != 1:
        return node, args
    attr = "".join("rgba"[index] for _, index in picked)
    return replace(node, attr=attr, arg_spans=()), [picked[0][0]]


def _narrowable(node: ir.Node) -> bool:
    return node.op in _STRUCTURAL or node.op in _ELEMENTWISE


def _kept(node: ir.Node, need: int) -> int:
    """The node's width after narrowing, where its users read `need` components:
    those, where it narrows; all of them where it does not, unless no one reads
    it (0), so that a node left for dce demands nothing of its arguments."""
    if _narrowable(node) or (need == 0 and node.args):
        return need
    return node.width


def _demand(m: ir.Material, given: Sequence[ir.Node], order: Sequence[int]) -> list[int]:
    """How many leading components of each node its users read (`given` in
    `order`, users last)."""
    need = [0] * len(given)
    for field, root in m.outputs:
        need[root] = max(need[root], _reads(m, field, given[root].width))
    for index in reversed(order):
        node = given[index]
        width = _kept(node, need[index])
        if width == 0:
            continue
        widths = [given[a].width for a in node.args]
        for position, arg in enumerate(node.args):
            demand = _arg_demand(node, position, width, widths[position], widths)
            need[arg] = max(need[arg], demand)
    return need


def _arg_demand(
    node: ir.Node, position: int, width: int, arg_width: int, widths: Sequence[int] = ()
) -> int:
    if node.op == ir.SWIZZLE:
        indices = _indices(node.attr[:width]) or (arg_width - 1,)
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


def _pushed_swizzles(m: ir.Material) -> tuple[Sequence[ir.Node], Sequence[int], set[int]]:
    """The nodes with each swizzle that reads other than leading components
    of an elementwise node, its only reader, pushed through it onto the node's
    arguments (and on, through elementwise nodes they alone read), a node
    whose arguments became constants folded as fold would; the order to read
    them in (the nodes pushing made, appended, come before the swizzle); the
    swizzles pushed, now read as the node that replaces them. The nodes no
    longer read are left for dce."""
    source = m.nodes
    unchanged: tuple[Sequence[ir.Node], Sequence[int], set[int]] = (
        source,
        range(len(source)),
        set(),
    )
    candidates = [
        i for i, n in enumerate(source) if n.op == ir.SWIZZLE and _elementwise(source[n.args[0]])
    ]
    if not candidates:
        return unchanged
    readers = ir.users_count(source, [n for _, n in m.outputs])
    once = [count == 1 for count in readers]  # per node: whether one node alone reads it
    nodes = list(source)
    order: list[int] = []
    aliases: set[int] = set()
    made: dict[tuple[object, ...], int] = {}  # the nodes pushing made, by what they compute
    for index in candidates:
        swizzle = nodes[index]
        if not _pushes(swizzle.attr, swizzle.args[0], nodes, once):
            continue
        start = len(nodes)
        pushed = _push(swizzle, nodes, once, made)
        once[pushed] = once[index] and pushed >= start  # (or made before, for another)
        order += range(order[-1] + 1 if order else 0, index)
        order += range(start, len(nodes))  # (the nodes before it were made by earlier pushes)
        nodes[index] = ir.Node(
            ir.SWIZZLE, (pushed,), swizzle.width, swizzle.span, attr="rgba"[: swizzle.width]
        )
        order.append(index)
        aliases.add(index)
    if not aliases:
        return unchanged
    order += range(order[-1] + 1, len(source))
    return nodes, order, aliases


def _made(
    node: ir.Node, nodes: list[ir.Node], once: list[bool], made: dict[tuple[object, ...], int]
) -> int:
    """Append a node pushing made (folded, where its arguments are constants,
    and once only): its index."""
    if node.op != ir.CONST and any(nodes[a].op == ir.CONST for a in node.args):
        known = [
            nodes[a] if nodes[a].op == ir.CONST else ir.Node(ir.PARAM, (), nodes[a].width)
            for a in node.args
        ]
        value = folded_values([*known, ir.with_args(node, tuple(range(len(known))))])[-1]
        if value is not None:
            values = tuple(float(v) for v in value.reshape(-1))
            node = ir.Node(ir.CONST, (), node.width, node.span, node.name, values)
    signs = tuple((v, math.copysign(1.0, v)) for v in node.value)  # -0.0 is not 0.0
    key = (node.op, node.args, node.width, signs, node.attr, node.name)
    if key not in made:
        nodes.append(node)
        once.append(True)
        made[key] = len(nodes) - 1
    return made[key]


def _pushes(attr: str, index: int, nodes: list[ir.Node], once: list[bool]) -> bool:
    """Whether swizzle `attr` of `target` pushes through it: `target` is an
    elementwise node only it reads, and pushing computes fewer components or
    reads a generic argument's padding only, with every generic argument given
    by a swizzle of it, a constant or (a float) itself."""
    target = nodes[index]
    if not once[index] or not _elementwise(target):
        return False
    indices = _indices(attr)
    if indices is None:
        return False
    fewer = len(indices) < max(indices) + 1
    padding = False
    wide = False
    for port, arg in zip(BY_NAME[target.op].value_ports, target.args, strict=True):
        if port.kind is not PortKind.GENERIC:
            continue
        width = nodes[arg].width
        if width == 1 or nodes[arg].op == ir.CONST:
            wide = wide or len(indices) == 1 or nodes[arg].op == ir.CONST
            continue
        real = [i < width for i in indices]
        if all(real):
            wide = True
        elif not any(real):
            padding = wide = True
        else:
            return False  # both its components and padding: a constructor; not pushed
    return wide and (fewer or padding)


_indices = cache(parse_swizzle)  # (a few distinct swizzles, read for each one pushed)


# The elementwise nodes that compute (the evaluator has them), by kind.
_ELEMENTWISE = frozenset(
    name for name, d in BY_NAME.items() if d.shape.elementwise and d.evaluate is not None
)


def _elementwise(node: ir.Node) -> bool:
    return node.op in _ELEMENTWISE


def _push(
    swizzle: ir.Node, nodes: list[ir.Node], once: list[bool], made: dict[tuple[object, ...], int]
) -> int:
    """Append swizzle `swizzle` of the elementwise node it reads pushed through
    it (and through the elementwise nodes below that pushes in turn, by an
    explicit stack, not recursion); the index of the node that replaces it."""
    # A task: (swizzle attr, the node it reads, the slot in `results` it
    # fills, False); then (_, its index in `pending`, that slot, True) builds it.
    store = (nodes, once, made)
    results: list[int] = [-1]
    stack: list[tuple[str, int, int, bool]] = [(swizzle.attr, swizzle.args[0], 0, False)]
    pending: list[tuple[ir.Node, list[int], list[int]]] = []  # built after its args
    while stack:
        attr, target, slot, built = stack.pop()
        if built:  # the args of pending[target] are in results: build it
            ready, reads, fills = pending[target]
            final = [results[f] if f >= 0 else a for a, f in zip(reads, fills, strict=True)]
            results[slot] = _made(ir.with_args(ready, tuple(final)), nodes, once, made)
            continue
        indices = _indices(attr) or ()
        width = len(indices)
        source = nodes[target]
        name = swizzle.name if slot == 0 else None
        node = ir.Node(source.op, source.args, width, swizzle.span, name, attr=source.attr)
        args: list[int] = []
        slots: list[int] = []
        tasks: list[tuple[str, int, int, bool]] = []
        for port, arg in zip(BY_NAME[source.op].value_ports, source.args, strict=True):
            given = nodes[arg]
            if port.kind is not PortKind.GENERIC or given.width == 1 and given.op != ir.CONST:
                args.append(arg)
                slots.append(-1)
                continue
            if given.op == ir.CONST or all(i >= given.width for i in indices):
                values = tuple(
                    given.value[i if given.width > 1 else 0]
                    if i < given.width or given.width == 1
                    else pad_value(given.width, i)
                    for i in indices
                )
                args.append(_made(ir.Node(ir.CONST, (), width, given.span, value=values), *store))
                slots.append(-1)
                continue
            part = "".join("rgba"[i] for i in indices)
            if part == "rgba"[: given.width]:  # all of it, in order
                args.append(arg)
                slots.append(-1)
            elif _pushes(part, arg, nodes, once):
                results.append(-1)
                args.append(arg)
                slots.append(len(results) - 1)
                tasks.append((part, arg, len(results) - 1, False))
            else:
                args.append(
                    _made(ir.Node(ir.SWIZZLE, (arg,), width, given.span, attr=part), *store)
                )
                slots.append(-1)
        pending.append((node, args, slots))
        stack.append(("", len(pending) - 1, slot, True))
        stack.extend(tasks)
    return results[0]
