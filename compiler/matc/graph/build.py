"""IR -> graph: the checked IR of each material as the node graph of
matc.graph.model (what is a node, an edge, which ports show defaults, which
nodes are live, and the ids).

Before:  red = tint * wood.r            (IR: %3 = swizzle 'r' (%1); %4 = multiply (%0, %3))
After:   nodes RedWood.tint, RedWood.wood, RedWood.red;
         edges RedWood.tint:value -> RedWood.red:a, RedWood.wood:r -> RedWood.red:b
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence

from matc import ir
from matc.driver import Compilation
from matc.evaluate import absorbed, decision, folded_values
from matc.graph.model import (
    MAIN,
    RGBA,
    SWIZZLE_IN,
    VALUE,
    VECTORS,
    Edge,
    Graph,
    GraphMaterial,
    GraphNode,
    InPort,
    value_ports,
)
from matc.ir.nodes import BY_NAME, operand_width, port_width
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import FloatArray
from matc.liveness import effective_reads, unneeded_fields
from matc.syntax.source import NO_SPAN, Source, Span


def deciding(node: ir.Node, values: Sequence[FloatArray | None]) -> list[int]:
    """The arguments that decide an absorbed node alone (the 0 of `x * 0`)."""
    found = decision(node, values)
    return [node.args[p] for p in found.by] if found is not None else []


def drawn_live(material: ir.Material, values: Sequence[FloatArray | None]) -> list[bool]:
    """What the shader keeps: matc.liveness.effective_reads (reached from a
    field that changes the output, not through an absorbed operand), and also
    the constant that absorbs (`x * 0` is the constant 0: its 0 is live, x not)."""
    live = effective_reads(material, values)
    for index in range(len(material.nodes) - 1, -1, -1):  # arguments come first
        if not live[index]:
            continue
        node = material.nodes[index]
        if absorbed(node, values):
            for arg in deciding(node, values):
                live[arg] = True
        else:
            for arg in node.args:
                live[arg] = True
    return live


def build_graph(source: Source, materials: Iterable[ir.Material], shown_source: str = "") -> Graph:
    return Graph(shown_source or source.path, tuple(build_material(source, m) for m in materials))


def build_material(source: Source, m: ir.Material) -> GraphMaterial:
    return _Builder(source, m).run()


class _Builder:
    def __init__(self, source: Source, material: ir.Material) -> None:
        self.source = source
        self.m = material
        nodes = material.nodes
        self.nodes = nodes
        roots = [n for _, n in material.outputs]
        roots += [b.node for b in material.bindings] + [p.node for p in material.params]
        self.in_graph = ir.reachable(nodes, roots)
        values = folded_values(nodes)
        self.unneeded = unneeded_fields(material, values)
        self.live = drawn_live(material, values)
        self.defaulted, self.filled = self._defaulted()
        self.edge_swizzle = self._edge_swizzles()
        self.drawn = [
            self.in_graph[i] and not self.edge_swizzle[i] and i not in self.defaulted
            for i in range(len(nodes))
        ]
        self.ids = self._ids()

    def _defaulted(self) -> tuple[set[int], list[set[int]]]:
        """The arguments the resolver filled in from a port default (not written:
        they have the call's span), and per node the ports they fill."""
        nodes = self.nodes
        defaulted: set[int] = set()
        filled: list[set[int]] = [set() for _ in nodes]
        for index, node in enumerate(nodes):
            if not self.in_graph[index] or node.op in (*VECTORS, ir.SWIZZLE, ir.ERROR):
                continue
            if node.op in BY_NAME and node.arg_spans:
                for port, (arg, span) in enumerate(zip(node.args, node.arg_spans, strict=True)):
                    if span == node.span and nodes[arg].span == node.span:
                        defaulted.add(arg)
                        filled[index].add(port)
        return defaulted, filled

    def _edge_swizzles(self) -> list[bool]:
        """The anonymous one-component swizzles of a drawn node: edges from a port."""
        edge_swizzle = [False] * len(self.nodes)
        for index, node in enumerate(self.nodes):
            if (
                node.op == ir.SWIZZLE
                and len(node.attr) == 1
                and node.name is None
                and not edge_swizzle[node.args[0]]
            ):
                edge_swizzle[index] = True
        return edge_swizzle

    def _line(self, span: Span) -> int:
        return 0 if span == NO_SPAN else self.source.line_col(span.start)[0]

    def _ids(self) -> list[str]:
        m, nodes = self.m, self.nodes
        owner: list[str | None] = [None] * len(nodes)
        for field_name, root in m.outputs:
            if nodes[root].name is None and owner[root] is None:
                owner[root] = f"{MAIN}.{field_name}"
        for index in range(len(nodes) - 1, -1, -1):
            own = nodes[index].name or owner[index]
            if own is None:
                continue
            for arg in nodes[index].args:
                if owner[arg] is None and nodes[arg].name is None:
                    owner[arg] = own
        ids = [""] * len(nodes)
        counts: dict[tuple[str, str], int] = {}
        for index, node in enumerate(nodes):
            if not self.drawn[index]:
                continue
            if node.name is not None:
                ids[index] = f"{m.name}.{node.name}"
                continue
            own = owner[index] or "unowned"
            count = counts[(own, node.op)] = counts.get((own, node.op), 0) + 1
            ids[index] = f"{m.name}.{own}.{node.op}_{count}"
        return ids

    def source_of(self, arg: int) -> tuple[str, str]:
        """The drawn node and output port an argument comes from."""
        node = self.nodes[arg]
        if self.edge_swizzle[arg]:
            return self.ids[node.args[0]], node.attr
        return self.ids[arg], VALUE

    def run(self) -> GraphMaterial:
        m, nodes = self.m, self.nodes
        aliases: dict[int, list[str]] = {}
        for binding in m.bindings:
            if nodes[binding.node].name != binding.name:
                aliases.setdefault(binding.node, []).append(binding.name)
        graph_nodes: list[GraphNode] = []
        edges: list[Edge] = []
        for index, node in enumerate(nodes):
            if not self.drawn[index]:
                continue
            inputs, connected = self._inputs(index, node)
            graph_nodes.append(self._node(index, node, inputs, tuple(aliases.get(index, ()))))
            for port, arg in connected:
                tail, tail_port = self.source_of(arg)
                live = self.live[index] and self.live[arg]
                edges.append(Edge(tail, tail_port, self.ids[index], port, nodes[arg].width, live))
        graph_nodes.append(self._main())
        for field_name, root in m.outputs:
            tail, tail_port = self.source_of(root)
            live = field_name not in self.unneeded and self.live[root]
            edges.append(
                Edge(tail, tail_port, f"{m.name}.{MAIN}", field_name, nodes[root].width, live)
            )
        bindings = tuple((b.name, self.ids[b.node]) for b in m.bindings)
        cutoff = float(m.cutoff) if m.blend == "masked" and m.cutoff is not None else None
        return GraphMaterial(
            m.name,
            m.shading,
            m.blend,
            cutoff,
            tuple(graph_nodes),
            tuple(edges),
            bindings,
            self._line(m.name_span),
            m.source_dir,
        )

    def _node(
        self, index: int, node: ir.Node, inputs: tuple[InPort, ...], aliases: tuple[str, ...]
    ) -> GraphNode:
        return GraphNode(
            self.ids[index],
            node.op,
            node.width,
            node.name,
            aliases,
            self._line(node.span),
            self.live[index],
            inputs,
            node.value if node.op in (ir.CONST, ir.PARAM) else (),
            node.attr if node.op in (ir.TEXTURE, ir.SWIZZLE) else "",
            self._argument_order(index, node),
            index,
        )

    def _inputs(
        self, index: int, node: ir.Node
    ) -> tuple[tuple[InPort, ...], list[tuple[str, int]]]:
        nodes = self.nodes
        connected: list[tuple[str, int]] = []
        if node.op in (ir.CONST, ir.PARAM, ir.TEXCOORD):
            return (), connected
        if node.op == ir.SWIZZLE:
            base = nodes[node.args[0]]
            connected.append((SWIZZLE_IN, node.args[0]))
            return (InPort(SWIZZLE_IN, base.width, base.width),), connected
        if node.op in VECTORS:
            ports = []
            offset = 0
            for arg in node.args:
                width = nodes[arg].width
                span = node.width if len(node.args) == 1 else width
                name = RGBA[offset : offset + span]
                offset += span
                ports.append(InPort(name, span, width))
                connected.append((name, arg))
            return tuple(ports), connected
        definition = BY_NAME[node.op]
        ports = []
        value = definition.value_ports
        operand = operand_width(value, [nodes[a].width for a in node.args])
        for position, (port, arg) in enumerate(zip(value, node.args, strict=True)):
            wanted = port_width(port, operand)
            if position in self.filled[index]:
                default = port.default
                shown = (float(default),) if isinstance(default, int | float) else default
                ports.append(InPort(port.name, wanted, 0, shown))
                continue
            ports.append(InPort(port.name, wanted, nodes[arg].width))
            connected.append((port.name, arg))
        return tuple(ports), connected

    def _argument_order(self, index: int, node: ir.Node) -> tuple[str, ...] | None:
        if node.op not in BY_NAME or node.op in (*VECTORS, ir.SWIZZLE) or not node.arg_spans:
            return None
        ports = value_ports(node.op)
        written = [
            (span.start, position)
            for position, span in enumerate(node.arg_spans)
            if position not in self.filled[index]
        ]
        order = [ports[position] for _, position in sorted(written)]
        in_port_order = [ports[position] for _, position in written]
        return tuple(order) if order != in_port_order else None

    def _main(self) -> GraphNode:
        m = self.m
        bound = dict(m.outputs)
        inputs = []
        for output in SHADING_MODELS[m.shading].fields:
            node = bound.get(output.name)
            inputs.append(
                InPort(
                    output.name,
                    output.width,
                    self.nodes[node].width if node is not None else 0,
                    output.default,
                    output.name not in self.unneeded,
                )
            )
        spans = [span for _, span in m.output_spans]
        line = self._line(spans[0]) if spans else self._line(m.name_span)
        return GraphNode(f"{m.name}.{MAIN}", MAIN, 0, None, (), line, True, tuple(inputs))


def graph_of(compilation: Compilation, out_dir: str) -> Graph:
    """The graph of every compiled material; `source` is the .mat file as
    seen from `out_dir` (where the JSON lands)."""
    source = compilation.analysis.source
    shown = os.path.relpath(source.path, out_dir).replace(os.sep, "/")
    return build_graph(source, compilation.analysis.checked, shown)
