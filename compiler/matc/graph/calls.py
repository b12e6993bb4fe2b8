"""What the graph reads about custom-node calls: which IR nodes are a call's
ports and outputs (its `promote` nodes), which nodes only compute a port's
default, where each node is drawn, and, from the program's syntax trees, each
definition (its ports' defaults, its `///` doc) and the name a call is bound to;
and a definition as the graph keeps it (`definition_of`).

Before:  t = TintBlend(s.rgb, amount: k)   (IR: %12 = promote (%9) call 1 ...
                                             %17 't' = promote (%16) call 1)
After:   ports {12: (1, 'base'), ...}, outputs {17: (1, '')}, placed[17] = -1
         (the call node stands for its result, at the material's level)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from matc import ir
from matc.graph.model import DefinitionPort, GraphDefinition
from matc.syntax import tree as ast
from matc.syntax.printer import expression, statement
from matc.syntax.source import NO_SPAN, SourceMap, Span

MATERIAL = -1  # the level of what is drawn in the material itself


@dataclass(frozen=True)
class CallIndex:
    """The calls of one material, as the graph builder needs them."""

    ports: Mapping[int, tuple[int, str]]  # a port's promote -> (call, port)
    outputs: Mapping[int, tuple[int, str]]  # an output's promote -> (call, output; "" single)
    representative: Mapping[int, int]  # call -> its first output's promote
    defaults: frozenset[int]  # the nodes that only compute a port left to its default
    placed: tuple[int, ...]  # per node: the call whose inside it is drawn in (-1: none)

    def defaulted(self, call: int, promote: int, nodes: tuple[ir.Node, ...]) -> bool:
        """Whether a port's value is its default (computed inside the call)."""
        return nodes[nodes[promote].args[0]].call == call


def call_index(material: ir.Material) -> CallIndex:
    nodes = material.nodes
    ports = {p: (k, name) for k, c in enumerate(material.calls) for name, p in c.ports}
    outputs = {p: (k, name) for k, c in enumerate(material.calls) for name, p in c.outputs}
    representative = {k: c.outputs[0][1] for k, c in enumerate(material.calls) if c.outputs}
    placed = [node.call for node in nodes]
    for promote, (k, _) in (*ports.items(), *outputs.items()):
        placed[promote] = material.calls[k].parent  # a call's ends stand outside it
    defaults: set[int] = set()
    for promote, (k, _) in ports.items():
        if nodes[nodes[promote].args[0]].call == k:
            defaults |= _default_nodes(nodes, nodes[promote].args[0], k, ports)
    return CallIndex(ports, outputs, representative, frozenset(defaults), tuple(placed))


def _default_nodes(
    nodes: tuple[ir.Node, ...], start: int, call: int, ports: Mapping[int, tuple[int, str]]
) -> set[int]:
    """The nodes of a port's default expression: the call's own, up to its ports."""
    found: set[int] = set()
    stack = [start]
    while stack:
        index = stack.pop()
        if index in found or index in ports or nodes[index].call != call:
            continue
        found.add(index)
        stack.extend(nodes[index].args)
    return found


@dataclass(frozen=True)
class Definitions:
    """The program's custom-node definitions by the span of their name, and the
    binding name of every call written as `name = Node(...)`, by its span."""

    by_span: Mapping[Span, ast.NodeDef]
    bound: Mapping[Span, str]


def definitions(trees: Iterable[ast.File]) -> Definitions:
    by_span: dict[Span, ast.NodeDef] = {}
    bound: dict[Span, str] = {}
    for tree in trees:
        for item in tree.items:
            if isinstance(item, ast.NodeDef):
                by_span[item.name.span] = item
            if isinstance(item, ast.NodeDef | ast.Material):
                for stmt in item.statements:
                    if isinstance(stmt, ast.Binding) and isinstance(stmt.value, ast.Call):
                        bound[stmt.value.span] = stmt.name.text
    return Definitions(by_span, bound)


def definition_of(files: SourceMap, node: ast.NodeDef) -> GraphDefinition:
    """A node definition as the graph keeps it (the body as fmt writes it)."""
    ports = tuple(
        DefinitionPort(
            p.name.text, p.type.text, None if p.default is None else expression(p.default)
        )
        for p in node.ports
    )
    outputs = tuple((o.name.text, o.type.text) for o in node.outputs)
    body = tuple("\n".join(statement(s)) for s in node.statements)
    result = node.result.text if node.result is not None else None
    line = line_in(files, node.name.span)
    return GraphDefinition(node.name.text, ports, result, outputs, body, node.doc, line)


def line_in(files: SourceMap, span: Span) -> int:
    """The line a span starts at, in its own file (0: no span)."""
    if span == NO_SPAN:
        return 0
    holder, offset = files.locate(span.start)
    return holder.line_col(offset)[0]
