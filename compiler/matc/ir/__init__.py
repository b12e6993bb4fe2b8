"""The graph IR: one material as an immutable list of nodes. Beside it, the
language's tables: `types` (widths, promotion), `nodes` (the node library) and
`shading` (the shading models).

Architecture invariants:
- `nodes` is in topological order: a node's arguments come before it, so every
  pass is one sweep and no pass needs recursion.
- A node is referred to by its index in `nodes`. Passes build new lists and
  renumber; nothing holds an index across passes.
- `width` is 0 until the checker has run; `TypedMaterial` is the checker's
  receipt, and only it reaches the passes and the backends.
- Node kinds are the names of the node library (matc.ir.nodes), plus "error" for a
  node whose diagnostics were already reported (it poisons its users quietly);
  the structural ones are named in `kinds` (CONST, PARAM, SWIZZLE, TEXTURE,
  TEXCOORD, VECTORS, PROMOTE), re-exported here.
- A custom node's call is inlined by resolve: its body's nodes are ordinary
  nodes that carry the call's index (`Node.call`, into `Material.calls`), so
  every pass sees through calls and the backends can still write a function.

Printed by `dump()` in a stable text form for debugging and golden tests:

    %0 = texture "textures/wood.png" (%1) : vec4   ; wood @ 8
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from matc.ir.kinds import CONST, PARAM, PROMOTE, SWIZZLE, TEXCOORD, TEXTURE, VECTORS, vector
from matc.ir.shading import OutputStage
from matc.ir.types import TYPE_NAMES
from matc.quick_init import quick_init
from matc.syntax.source import NO_SPAN, Span


@quick_init
@dataclass(frozen=True, slots=True)
class Node:
    op: str
    args: tuple[int, ...] = ()
    width: int = 0
    span: Span = NO_SPAN
    name: str | None = None  # the binding that names it, if any
    value: tuple[float, ...] = ()  # const: its components; param: its default
    attr: str = ""  # swizzle: components; texture: file path; param: its name
    # Where each argument was written at this use (a name's node has its own span).
    arg_spans: tuple[Span, ...] = ()
    # The custom-node call (an index into Material.calls) whose body made this
    # node, innermost first; -1: the material's own.
    call: int = -1


def with_width(node: Node, width: int) -> Node:
    """The node with its inferred type (built directly: the checker does this
    for nearly every node, and dataclasses.replace is several times slower)."""
    return Node(
        node.op,
        node.args,
        width,
        node.span,
        node.name,
        node.value,
        node.attr,
        node.arg_spans,
        node.call,
    )


def with_args(node: Node, args: tuple[int, ...]) -> Node:
    """The node reading other arguments (itself when they are the same): passes
    renumber every node, and most keep their arguments."""
    if args == node.args:
        return node
    return Node(
        node.op,
        args,
        node.width,
        node.span,
        node.name,
        node.value,
        node.attr,
        node.arg_spans,
        node.call,
    )


def with_name(node: Node, name: str) -> Node:
    return replace(node, name=name)


def with_call(node: Node, call: int) -> Node:
    """The node marked as made by a call's body (built directly: resolve marks
    every node a call makes)."""
    return Node(
        node.op,
        node.args,
        node.width,
        node.span,
        node.name,
        node.value,
        node.attr,
        node.arg_spans,
        call,
    )


@quick_init
@dataclass(frozen=True, slots=True)
class Binding:
    """`name = ...` in the source: which node it names and where."""

    name: str
    node: int
    span: Span
    name_span: Span


@quick_init
@dataclass(frozen=True, slots=True)
class ParamDecl:
    name: str
    node: int
    width: int
    default: int | None  # the node of the default expression, if written
    span: Span
    name_span: Span


@dataclass(frozen=True)
class CallSite:
    """One call of a custom node, inlined: its nodes carry its index (Node.call).
    What the diagram, the previews and the backends' functions read."""

    node: str  # the custom node's name
    span: Span  # the call, where it was written
    parent: int  # the call whose body holds this one; -1: the material's
    ports: tuple[tuple[str, int], ...]  # each port and the node of its value (promoted)
    outputs: tuple[tuple[str, int], ...]  # each output ("" for a single result) and its node
    bindings: tuple[Binding, ...]  # the body's bindings at this call
    definition: Span = NO_SPAN  # the node's name in its definition
    doc: str = ""  # the node's /// comment (the backends' functions carry it)


@dataclass(frozen=True)
class Material:
    name: str
    span: Span
    name_span: Span
    shading: str
    blend: str
    cutoff: float | int | None  # a number, or (before checking) the node that gives it
    nodes: tuple[Node, ...]
    outputs: tuple[tuple[str, int], ...]  # bound main-node fields, in source order
    output_spans: tuple[tuple[str, Span], ...]  # each bound field's `name = value`
    bindings: tuple[Binding, ...]
    params: tuple[ParamDecl, ...]
    source_dir: str | None  # textures resolve relative to it
    cutoff_span: Span = NO_SPAN  # where the cutoff was written
    calls: tuple[CallSite, ...] = ()  # the custom-node calls inlined, outermost first
    output_stage: OutputStage = OutputStage()  # pbr's tone map and encoding


@dataclass(frozen=True)
class TypedMaterial:
    """A material the checker accepted: every live node has a width, the cutoff
    is a number and every param has its default value."""

    ir: Material


ERROR = "error"
__all__ = [
    "CONST",
    "PARAM",
    "PROMOTE",
    "SWIZZLE",
    "TEXCOORD",
    "TEXTURE",
    "VECTORS",
    "vector",
    "ERROR",
    "Node",
    "Binding",
    "ParamDecl",
    "Material",
    "TypedMaterial",
    "with_width",
    "with_args",
    "with_name",
    "with_call",
    "CallSite",
    "users_count",
    "reachable",
    "dump",
]


def users_count(nodes: tuple[Node, ...], roots: list[int]) -> list[int]:
    """How many times each node is read (by nodes and by the given roots)."""
    counts = [0] * len(nodes)
    for node in nodes:
        for arg in node.args:
            counts[arg] += 1
    for root in roots:
        counts[root] += 1
    return counts


def reachable(nodes: tuple[Node, ...], roots: list[int]) -> list[bool]:
    """Which nodes the roots read, directly or through others."""
    live = [False] * len(nodes)
    for root in roots:
        live[root] = True
    for index in range(len(nodes) - 1, -1, -1):
        if live[index]:
            for arg in nodes[index].args:
                live[arg] = True
    return live


def dump(material: Material) -> str:
    lines = [f"material {material.name} ({material.shading}, {material.blend})"]
    for index, node in enumerate(material.nodes):
        args = ", ".join(f"%{a}" for a in node.args)
        detail = " ".join(
            part
            for part in (
                repr(node.attr) if node.attr else "",
                repr(node.value) if node.value else "",
                f"({args})" if args else "",
            )
            if part
        )
        width = TYPE_NAMES.get(node.width, "?")
        name = f"   ; {node.name}" if node.name else ""
        lines.append(f"  %{index} = {node.op} {detail} : {width}{name}".replace("  :", " :"))
    lines.extend(f"  output {field} = %{node}" for field, node in material.outputs)
    return "\n".join(lines)
