"""Graph -> syntax tree: what `matc import` analyses and, when the analysis
finds no error, prints with fmt's printer (matc.syntax.printer.format_material).

The tree is written as a person would: named nodes and bindings become
bindings (aliases `b = a` kept, in the graph's binding order), an anonymous
node used once is written inline, one used more than once gets a made-up
binding (`multiply_1`), operator nodes are operators where the arguments are
in port order, and a call's arguments keep the order they were written in.
Nothing is judged here: an unknown kind is a call of an unknown node, a
missing input a missing argument, a cycle bindings that name each other, and
resolve and check report them. Each syntax node takes the span of the JSON
value it came from (`json_spans`), so their diagnostics point into the JSON.

Before:  nodes RedWood.tint (param), RedWood.wood (texture), RedWood.red (multiply);
         edges RedWood.tint -> RedWood.red:a, RedWood.wood:r -> RedWood.red:b
After:   param tint: vec4 ... ; red = tint * wood.r

The file's imports and node definitions come first (`head_text`: the text
they stand for, which the parser reads and fmt's printer writes back); a call
of a custom node is a call of that name with named arguments (the graph may
not know the order of ports defined in an imported file).
"""

from __future__ import annotations

import heapq
import math
import re
from collections.abc import Mapping

from matc import ir
from matc.graph.model import (
    MAIN,
    SWIZZLE_IN,
    VALUE,
    VECTORS,
    Edge,
    Graph,
    GraphDefinition,
    GraphMaterial,
    GraphNode,
    JsonPath,
    value_ports,
    vector_order,
)
from matc.ir.nodes import BY_NAME
from matc.ir.shading import BLEND_MODES, DEFAULT_BLEND, DEFAULT_SHADING
from matc.ir.types import TYPE_NAMES
from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.printer import format_file, format_material
from matc.syntax.source import NO_SPAN, Source, Span
from matc.syntax.unparse import constant, fresh_name, number, texture_option_arguments

Spans = Mapping[JsonPath, Span]


def to_mat(graph: Graph) -> str:
    """Formatted .mat text of the graph: its imports, node definitions and materials."""
    head = head_source(graph, "")
    return written_text(head, parse(head).tree, graph_syntax(graph))


def written_text(head: Source, parsed: ast.File, tree: ast.File) -> str:
    """The .mat text of a graph: the head as fmt writes it, then the materials."""
    parts = [format_file(parsed, head.text)] if parsed.items else []
    parts += [format_material(m) for m in tree.materials]
    return "\n".join(parts)


def head_source(graph: Graph, path: str) -> Source:
    """The graph's imports and node definitions, as a source for the parser."""
    return Source(path, head_text(graph))


def head_text(graph: Graph) -> str:
    """The imports and node definitions of a graph as text for the parser."""
    lines = [f'import "{path}"' for path in graph.imports]
    for definition in graph.definitions:
        lines += ["", *_definition_lines(definition)]
    return "\n".join(lines) + "\n" if lines else ""


def _definition_lines(definition: GraphDefinition) -> list[str]:
    doc = [f"/// {line}".rstrip() for line in definition.doc.splitlines()]
    ports = ", ".join(
        f"{p.name}: {p.type}" + (f" = {p.default}" if p.default is not None else "")
        for p in definition.ports
    )
    outputs = ", ".join(f"{name}: {type_}" for name, type_ in definition.outputs)
    result = definition.result if definition.result is not None else f"({outputs})"
    body = [f"    {line}" for statement in definition.body for line in statement.splitlines()]
    return [*doc, f"node {definition.name}({ports}) -> {result} {{", *body, "}"]


def graph_syntax(graph: Graph, spans: Spans | None = None) -> ast.File:
    """The syntax tree of the graph's materials; `spans` (json_spans of the JSON
    it was read from) locates each syntax node in the JSON."""
    located = spans or {}
    return ast.File(
        tuple(_Writer(m, ("materials", i), located).run() for i, m in enumerate(graph.materials))
    )


def _or(span: Span, fallback: Span) -> Span:
    """`span`, or `fallback` where the JSON has no such value."""
    return span if span is not NO_SPAN else fallback  # `at` gives NO_SPAN itself


def _atom_safe(expr: ast.Expr) -> ast.Expr:
    """A number read through `.components` is written with a point (`(1.0).rrrr`),
    as matc has always written it."""
    if isinstance(expr, ast.Number) and not re.search(r"[.eE]", expr.text):
        return ast.Number(expr.text + ".0", expr.span)
    return expr


class _Writer:
    def __init__(self, m: GraphMaterial, where: JsonPath, spans: Spans) -> None:
        self.m = m
        self.where = where
        self.spans = spans
        self.position = {n.id: j for j, n in enumerate(m.nodes)}
        self.by_id = {n.id: n for n in m.nodes}
        self.main = next(n for n in m.nodes if n.kind == MAIN)
        self.incoming: dict[str, dict[str, int]] = {}  # node -> port -> edge index
        self.uses: dict[str, int] = {}
        for index, edge in enumerate(m.edges):
            self.incoming.setdefault(edge.target, {})[edge.target_port] = index
            self.uses[edge.source] = self.uses.get(edge.source, 0) + 1
        self.primary: dict[str, str] = {n.id: n.name for n in m.nodes if n.name is not None}
        for name, node_id in m.bindings:
            self.primary.setdefault(node_id, name)
        self.taken = set(self.primary.values()) | {name for name, _ in m.bindings}
        self.fresh: list[str] = []  # nodes that need a made-up binding, in node order
        for node in m.nodes:
            named = node.kind in (MAIN, ir.PARAM) or node.id in self.primary
            if not named and self.uses.get(node.id, 0) != 1:
                self._name_fresh(node)
        self.exprs: dict[str, ast.Expr] = {}

    def _name_fresh(self, node: GraphNode) -> None:
        self.primary[node.id] = fresh_name(node.kind, self.taken)
        self.fresh.append(node.id)

    def at(self, *keys: str | int) -> Span:
        """The span of a value of this material's JSON (NO_SPAN: not in it)."""
        if not self.spans:  # to_mat: no JSON text to point into
            return NO_SPAN
        return self.spans.get((*self.where, *keys), NO_SPAN)

    def node_at(self, node: GraphNode, *keys: str) -> Span:
        if not self.spans:
            return NO_SPAN
        return self.spans.get((*self.where, "nodes", self.position[node.id], *keys), NO_SPAN)

    def run(self) -> ast.Material:
        order, stuck = self._order()
        for node_id in stuck:  # on or after a cycle: bindings, so resolve reports it
            if node_id not in self.primary:
                self._name_fresh(self.by_id[node_id])
        self.fresh.sort(key=self.position.__getitem__)
        for node_id in order + stuck:
            self.exprs[node_id] = self._expression(self.by_id[node_id])
        statements = [*self._settings(), *self._params(), *self._bindings(), self._output()]
        return ast.Material(ast.Ident(self.m.name, self.at("name")), tuple(statements), self.at())

    def _settings(self) -> list[ast.Statement]:
        m = self.m
        out: list[ast.Statement] = []
        if m.shading != DEFAULT_SHADING or m.options:
            span = self.at("settings", "shading")
            options = tuple(ast.Ident(o, self.at("settings", "options")) for o in m.options)
            out.append(ast.Shading(ast.Ident(m.shading, span), span, options))
        if m.blend != DEFAULT_BLEND:
            span = self.at("settings", "blend")
            takes_cutoff, default = BLEND_MODES.get(m.blend, (False, None))
            args = None
            if takes_cutoff:
                cutoff = m.cutoff if m.cutoff is not None else float(default or 0.0)
                args = (number(cutoff, self.at("settings", "cutoff")),)
            out.append(ast.Blend(ast.Ident(m.blend, span), args, span))
        return out

    def _params(self) -> list[ast.Statement]:
        out: list[ast.Statement] = []
        for node in self.m.nodes:
            if node.kind != ir.PARAM:
                continue
            assert node.name is not None
            default = None
            if any(v != 0.0 or math.copysign(1.0, v) < 0 for v in node.value):
                # A default is a value, not a node: #colours only where they read better.
                whole = all(v == int(v) for v in node.value)
                default = constant(
                    node.value, colours=not whole, span=self.node_at(node, "default")
                )
            type_text = node.type_text or TYPE_NAMES[node.width]
            name = ast.Ident(node.name, self.node_at(node, "name"))
            type_ = ast.Ident(type_text, self.node_at(node, "type"))
            out.append(ast.Param(name, type_, default, self.node_at(node)))
        return out

    def _bindings(self) -> list[ast.Statement]:
        out: list[ast.Statement] = []
        for node_id in self.fresh:
            span = self.node_at(self.by_id[node_id])
            made_up = ast.Ident(self.primary[node_id], span)
            out.append(ast.Binding(made_up, self.exprs[node_id], span))
        for index, (name, node_id) in enumerate(self.m.bindings):
            node = self.by_id[node_id]
            span = _or(self.at("bindings", index), self.node_at(node))
            ident = ast.Ident(name, _or(self.at("bindings", index, "name"), span))
            value: ast.Expr
            if self.primary.get(node_id) == name and node.kind != ir.PARAM:
                value = self.exprs[node_id]
            else:
                target = _or(self.at("bindings", index, "node"), span)
                value = ast.Name(ast.Ident(self.primary[node_id], target), target)
            out.append(ast.Binding(ident, value, span))
        return out

    def _output(self) -> ast.Output:
        fields = []
        for index, edge in enumerate(self.m.edges):
            if edge.target == self.main.id:
                span = self.at("edges", index)
                name = ast.Ident(edge.target_port, self.at("edges", index, "to_port"))
                fields.append(ast.Field(name, self._ref(index), span))
        return ast.Output(tuple(fields), self.node_at(self.main))

    def _order(self) -> tuple[list[str], list[str]]:
        """The nodes, arguments first (Kahn's algorithm, the listed order kept
        where the edges allow), and those a cycle holds up, in listed order."""
        nodes = [n for n in self.m.nodes if n.kind != MAIN]
        position = {n.id: i for i, n in enumerate(nodes)}
        waiting = {n.id: 0 for n in nodes}
        readers: dict[str, list[str]] = {}
        for edge in self.m.edges:
            if edge.target in waiting:
                waiting[edge.target] += 1
                readers.setdefault(edge.source, []).append(edge.target)
        ready = [position[i] for i, count in waiting.items() if count == 0]
        heapq.heapify(ready)
        order: list[str] = []
        while ready:
            node_id = nodes[heapq.heappop(ready)].id
            order.append(node_id)
            for reader in readers.get(node_id, []):
                waiting[reader] -= 1
                if waiting[reader] == 0:
                    heapq.heappush(ready, position[reader])
        stuck = sorted((i for i, c in waiting.items() if c > 0), key=position.__getitem__)
        return order, stuck

    def _ref(self, index: int) -> ast.Expr:
        """What an edge carries: the source by name, or its expression inline,
        then the component the edge takes."""
        edge: Edge = self.m.edges[index]
        span = self.at("edges", index)
        source = self.by_id[edge.source]
        name = self.primary.get(source.id) if source.kind != ir.PARAM else source.name
        base = ast.Name(ast.Ident(name, span), span) if name else self.exprs[source.id]
        if edge.source_port == VALUE:
            return base
        port = ast.Ident(edge.source_port, _or(self.at("edges", index, "from_port"), span))
        return ast.Component(_atom_safe(base), port, span)

    def _expression(self, node: GraphNode) -> ast.Expr:
        span = self.node_at(node)
        if node.kind == ir.CONST:
            return constant(node.value, colours=True, span=_or(self.node_at(node, "value"), span))
        if node.kind == ir.PARAM:
            assert node.name is not None
            return ast.Name(ast.Ident(node.name, span), span)
        if node.kind == ir.SWIZZLE:
            base = _atom_safe(self._ref(self.incoming[node.id][SWIZZLE_IN]))
            components = ast.Ident(node.attr, _or(self.node_at(node, "components"), span))
            return ast.Component(base, components, span)
        inputs = self.incoming.get(node.id, {})
        callee = ast.Ident(node.kind, _or(self.node_at(node, "kind"), span))
        if node.kind in VECTORS:
            args = tuple(ast.Argument(None, self._ref(inputs[p])) for p in vector_order(inputs))
            return ast.Call(callee, args, None, span)
        return self._call(node, callee, inputs, span)

    def _call(
        self, node: GraphNode, callee: ast.Ident, inputs: dict[str, int], span: Span
    ) -> ast.Expr:
        """A call: positional while the arguments are in port order, then named;
        operator sugar when every port is given, in order."""
        definition = BY_NAME.get(node.kind)
        ports = value_ports(node.kind) if definition is not None else []
        written = list(node.argument_order or [p for p in ports if p in inputs])
        if len(written) < len(inputs):  # ports the node lacks: resolve names them
            written += sorted(p for p in inputs if p not in written)
        everything = [p.name for p in definition.ports] if definition is not None else []
        if node.kind == ir.TEXTURE:
            written = ["file", *written]
        args: list[ast.Argument] = []
        positional = True
        for position, port in enumerate(written):
            positional = positional and position < len(everything) and everything[position] == port
            args.append(self._argument(node, port, inputs, None if positional else port))
        if node.kind == ir.TEXTURE:  # its options after the ports (T)
            args += texture_option_arguments(node.value, span)
        if (
            definition is not None
            and definition.operator is not None
            and written == ports
            and positional
        ):
            return ast.Call(callee, tuple(args), definition.operator, span)
        return ast.Call(callee, tuple(args), None, span)

    def _argument(
        self, node: GraphNode, port: str, inputs: dict[str, int], name: str | None
    ) -> ast.Argument:
        if port == "file":
            file_span = self.node_at(node, "file")
            value: ast.Expr = ast.String(node.attr, file_span)
            name_span = file_span
        else:
            value = self._ref(inputs[port])
            name_span = self.at("edges", inputs[port], "to_port")
        ident = ast.Ident(name, name_span) if name is not None else None
        return ast.Argument(ident, value, value.span)
