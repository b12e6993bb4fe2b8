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
from dataclasses import replace

from matc import ir
from matc.driver import Analysis, Compilation
from matc.evaluate import absorbed, decision, folded_values
from matc.graph.calls import MATERIAL, Definitions, call_index, definition_of, definitions, line_in
from matc.graph.model import (
    MAIN,
    PORT,
    RESULT,
    RGBA,
    SWIZZLE_IN,
    VALUE,
    VECTORS,
    Edge,
    Graph,
    GraphCall,
    GraphEnvironment,
    GraphMaterial,
    GraphNode,
    InPort,
    port_point,
    result_point,
    value_ports,
)
from matc.ir.nodes import BY_NAME, operand_width, port_width
from matc.ir.scene import ENVIRONMENT_FIELDS, Scene
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import FloatArray
from matc.liveness import effective_reads, unneeded_fields
from matc.specialise import specialise
from matc.syntax import tree as ast
from matc.syntax.printer import expression
from matc.syntax.source import IMPORTED_BASE, NO_SPAN, Source, SourceMap, Span, source_map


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


def build_graph(
    source: Source | SourceMap,
    materials: Iterable[ir.Material],
    shown_source: str = "",
    tree: ast.File | None = None,
    trees: Sequence[ast.File] = (),
    scene: Scene | None = None,
) -> Graph:
    """The graph of the materials; `tree` (the file's syntax tree) gives its
    node definitions and imports, `trees` (every file of the program, the
    file's own first) the definitions its calls are drawn from; with a
    `scene`, which nodes that scene's shaders keep (GraphNode.in_scene)."""
    files = source_map(source)
    known = definitions(trees or ([tree] if tree is not None else []))
    drawn = tuple(_in_scene(_Builder(files, m, known).run(), m, scene) for m in materials)
    own = tuple(definition_of(files, d) for d in tree.nodes) if tree is not None else ()
    imports = tuple(i.path.value for i in tree.imports) if tree is not None else ()
    return Graph(shown_source or files.main.path, drawn, own, imports)


def build_material(source: Source, m: ir.Material) -> GraphMaterial:
    return _Builder(source_map(source), m, definitions(())).run()


class _Builder:
    def __init__(self, files: SourceMap, material: ir.Material, known: Definitions) -> None:
        self.files = files
        self.m = material
        self.known = known
        nodes = material.nodes
        self.nodes = nodes
        self.calls = call_index(material)
        roots = [n for _, n in material.outputs]
        roots += [b.node for b in material.bindings] + [p.node for p in material.params]
        self.in_graph = self._reached(roots)
        values = folded_values(nodes)
        self.unneeded = unneeded_fields(material, values)
        self.live = drawn_live(material, values)
        self.defaulted, self.filled = self._defaulted()
        self.defaulted |= self.calls.defaults
        self.edge_swizzle = self._edge_swizzles()
        self.drawn = [
            self.in_graph[i]
            and not self.edge_swizzle[i]
            and i not in self.defaulted
            and nodes[i].op != ir.PROMOTE
            for i in range(len(nodes))
        ]
        self.call_drawn = [any(self.in_graph[p] for _, p in c.outputs) for c in material.calls]
        self.call_ids, self.ids = self._ids()

    def _reached(self, roots: list[int]) -> list[bool]:
        """What the graph holds: what the roots read, and every argument written
        in a call that is (its body may not read a port, the text still gives it)."""
        calls = self.m.calls
        while True:
            reached = ir.reachable(self.nodes, roots)
            more = [
                p
                for c in calls
                if any(reached[o] for _, o in c.outputs)
                for _, p in c.ports
                if not reached[p]
            ]
            if not more:
                return reached
            roots = roots + more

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
        """The anonymous one-component swizzles of a node drawn with component
        ports (not a call's port or named output): edges from a port."""
        edge_swizzle = [False] * len(self.nodes)
        outputs = self.calls.outputs
        for index, node in enumerate(self.nodes):
            if node.op != ir.SWIZZLE or len(node.attr) != 1 or node.name is not None:
                continue
            base = node.args[0]
            named_output = base in outputs and outputs[base][1] != ""
            if not edge_swizzle[base] and base not in self.calls.ports and not named_output:
                edge_swizzle[index] = True
        return edge_swizzle

    def _line(self, span: Span) -> int:
        if span.start < IMPORTED_BASE and span != NO_SPAN:  # the file's own: most nodes
            return self.files.main.line_col(span.start)[0]
        return line_in(self.files, span)

    def _owners(self) -> list[str | None]:
        """Each anonymous node's owner: the binding or field (`output.color`, a
        call's `out` or `out.name`) whose expression it was written in, at its level."""
        m, nodes, placed = self.m, self.nodes, self.calls.placed
        owner: list[str | None] = [None] * len(nodes)
        for field_name, root in m.outputs:
            if nodes[root].name is None and owner[root] is None:
                owner[root] = f"{MAIN}.{field_name}"
        for call in m.calls:
            for name, promote in call.outputs:
                inner = nodes[promote].args[0]
                if nodes[inner].name is None and owner[inner] is None:
                    owner[inner] = f"out.{name}" if name else "out"
        first = {p: k for k, p in self.calls.representative.items()}
        ports = self.calls.ports
        for index in range(len(nodes) - 1, -1, -1):
            node = nodes[index]
            named = node.name if index not in ports else None  # a body's alias of its port
            args = node.args
            if node.op == ir.PROMOTE:
                args = args[:1]  # the others only give a generic result its width
                if index in first:  # the call node: its ports are its arguments too
                    named = self.call_name(first[index])
                    args = (*args, *(p for _, p in m.calls[first[index]].ports))
            own = named or owner[index]
            if own is None:
                continue
            for arg in args:
                same = placed[arg] == placed[index]
                if same and owner[arg] is None and nodes[arg].name is None:
                    owner[arg] = own
        return owner

    def _ids(self) -> tuple[list[str], list[str]]:
        m, nodes = self.m, self.nodes
        owner = self._owners()
        counts: dict[tuple[int, str, str], int] = {}
        call_ids = [""] * len(m.calls)

        def made(level: int, name: str | None, own: str | None, kind: str) -> str:
            prefix = f"{m.name}." if level < 0 else f"{call_ids[level]}/"
            if name is not None:
                return prefix + name
            key = (level, own or "unowned", kind)
            count = counts[key] = counts.get(key, 0) + 1
            return f"{prefix}{key[1]}.{kind}_{count}"

        for k, call in enumerate(m.calls):  # outermost first: a parent's id comes first
            if self.call_drawn[k]:
                first = self.calls.representative[k]
                name = self.call_name(k)
                call_ids[k] = made(call.parent, name, owner[first], call.node)
        ids = [""] * len(nodes)
        prefixes = [f"{m.name}.", *(f"{c}/" for c in call_ids)]  # by level + 1
        for index, node in enumerate(nodes):  # made(), inline: the loop over every node
            if not self.drawn[index]:
                continue
            if node.name is not None:
                ids[index] = prefixes[node.call + 1] + node.name
                continue
            key = (node.call, owner[index] or "unowned", node.op)
            count = counts[key] = counts.get(key, 0) + 1
            ids[index] = f"{prefixes[node.call + 1]}{key[1]}.{node.op}_{count}"
        return call_ids, ids

    def call_name(self, k: int) -> str | None:
        """The name a call's result is bound to (`t = TintBlend(...)`)."""
        call = self.m.calls[k]
        first = self.calls.representative[k]
        return self.nodes[first].name or self.known.bound.get(call.span)

    def source_of(self, arg: int) -> tuple[str, str]:
        """The drawn node and output port an argument comes from."""
        node = self.nodes[arg]
        if self.edge_swizzle[arg]:
            base = node.args[0]
            return self.ids[base] or self.source_of(base)[0], node.attr
        if arg in self.calls.outputs:
            k, name = self.calls.outputs[arg]
            return self.call_ids[k], name or VALUE
        if arg in self.calls.ports:
            k, name = self.calls.ports[arg]
            return port_point(self.call_ids[k], name), VALUE
        return self.ids[arg], VALUE

    def _edge(self, arg: int, target: str, port: str, live: bool) -> Edge:
        tail, tail_port = self.source_of(arg)
        return Edge(tail, tail_port, target, port, self.nodes[arg].width, live and self.live[arg])

    def run(self) -> GraphMaterial:
        m, nodes = self.m, self.nodes
        aliases: dict[int, list[str]] = {}
        for binding in m.bindings:
            if nodes[binding.node].name != binding.name:
                aliases.setdefault(binding.node, []).append(binding.name)
        levels: dict[int, tuple[list[GraphNode], list[Edge]]] = {
            k: ([], []) for k in range(-1, len(m.calls))
        }
        first = {p: k for k, p in self.calls.representative.items()}
        for index, node in enumerate(nodes):
            if index in self.calls.ports and self.call_drawn[self.calls.ports[index][0]]:
                self._port_point(index, levels)
            if index in self.calls.outputs and self.call_drawn[self.calls.outputs[index][0]]:
                self._result_point(index, levels)
            if index in first and self.call_drawn[first[index]]:
                self._call_node(first[index], tuple(aliases.get(index, ())), levels)
            if not self.drawn[index]:
                continue
            inputs, connected = self._inputs(index, node)
            drawn, edges = levels[node.call]
            drawn.append(self._node(index, node, inputs, tuple(aliases.get(index, ()))))
            head, live = self.ids[index], self.live[index]
            for port, arg in connected:  # _edge, inline: the loop over every node
                tail, tail_port = self.source_of(arg)
                width = nodes[arg].width
                edges.append(Edge(tail, tail_port, head, port, width, live and self.live[arg]))
        graph_nodes, edges = levels[MATERIAL]
        graph_nodes.append(self._main())
        for field_name, root in m.outputs:
            live = field_name not in self.unneeded
            edges.append(self._edge(root, f"{m.name}.{MAIN}", field_name, live))
        cutoff = float(m.cutoff) if m.blend == "masked" and m.cutoff is not None else None
        return GraphMaterial(
            m.name,
            m.shading,
            m.blend,
            cutoff,
            tuple(graph_nodes),
            tuple(edges),
            self._bindings(),
            self._line(m.name_span),
            m.source_dir,
            self._graph_calls(levels),
            m.output_stage.options,
        )

    def _bindings(self) -> tuple[tuple[str, str], ...]:
        """The material's bindings and the calls bound by name that have no
        node of that name (a node with named outputs), in source order."""
        m, ids = self.m, self.ids
        found = [(b.span.start, b.name, ids[b.node] or self.node_id(b.node)) for b in m.bindings]
        if not m.calls:
            return tuple((name, node) for _, name, node in found)
        for k, call in enumerate(m.calls):
            name = self.known.bound.get(call.span)
            first = self.calls.representative.get(k)
            unnamed = first is not None and self.nodes[first].name is None
            if call.parent < 0 and self.call_drawn[k] and name and unnamed:
                found.append((call.span.start, name, self.call_ids[k]))
        return tuple((name, node) for _, name, node in sorted(found, key=lambda f: f[0]))

    def node_id(self, index: int) -> str:
        """The drawn node an IR node is, or stands for (a call's result)."""
        if index in self.calls.outputs:
            return self.call_ids[self.calls.outputs[index][0]]
        return self.source_of(index)[0] if self.edge_swizzle[index] else self.ids[index]

    def _graph_calls(
        self, levels: dict[int, tuple[list[GraphNode], list[Edge]]]
    ) -> tuple[GraphCall, ...]:
        out = []
        for k, call in enumerate(self.m.calls):
            if self.call_drawn[k]:
                nodes, edges = levels[k]
                parent = self.call_ids[call.parent] if call.parent >= 0 else ""
                out.append(
                    GraphCall(self.call_ids[k], call.node, parent, tuple(nodes), tuple(edges))
                )
        return tuple(out)

    def _definition(self, k: int) -> ast.NodeDef | None:
        return self.known.by_span.get(self.m.calls[k].definition)

    def _call_node(
        self,
        k: int,
        aliases: tuple[str, ...],
        levels: dict[int, tuple[list[GraphNode], list[Edge]]],
    ) -> None:
        """A call drawn as one node: its ports as inputs, its result as outputs."""
        call, nodes = self.m.calls[k], self.nodes
        definition = self._definition(k)
        call_id = self.call_ids[k]
        live = any(self.live[p] for _, p in call.outputs)
        inputs = []
        _, edges = levels[call.parent]
        for name, promote in call.ports:
            inputs.append(self._port_in(k, name, promote, name))
            if not self.calls.defaulted(k, promote, nodes):
                arg = nodes[promote].args[0]
                edges.append(self._edge(arg, call_id, name, live and self.live[promote]))
        given = [
            (nodes[p].span.start, n) for n, p in call.ports if not self.calls.defaulted(k, p, nodes)
        ]
        named = tuple((n, nodes[p].width) for n, p in call.outputs if n)
        single = 0 if named else nodes[call.outputs[0][1]].width
        levels[call.parent][0].append(
            GraphNode(
                call_id,
                call.node,
                single,
                self.call_name(k),
                aliases,
                self._line(call.span),
                live,
                tuple(inputs),
                argument_order=tuple(n for _, n in sorted(given)),
                index=self.calls.representative[k],
                custom=True,
                named_outputs=named,
                doc=definition.doc if definition is not None else "",
            )
        )

    def _port_in(self, k: int, name: str, promote: int, port: str) -> InPort:
        """A call's port as an input: what arrives, or the default it shows."""
        nodes = self.nodes
        width = nodes[promote].width
        if not self.calls.defaulted(k, promote, nodes):
            return InPort(port, width, nodes[nodes[promote].args[0]].width)
        definition = self._definition(k)
        written = {p.name.text: p.default for p in definition.ports} if definition else {}
        default = written.get(name)
        return InPort(port, width, 0, expression(default) if default is not None else None)

    def _port_point(
        self, promote: int, levels: dict[int, tuple[list[GraphNode], list[Edge]]]
    ) -> None:
        k, name = self.calls.ports[promote]
        point = port_point(self.call_ids[k], name)
        inputs = (self._port_in(k, name, promote, SWIZZLE_IN),)
        levels[k][0].append(self._point(PORT, point, promote, name, inputs))

    def _result_point(
        self, promote: int, levels: dict[int, tuple[list[GraphNode], list[Edge]]]
    ) -> None:
        k, name = self.calls.outputs[promote]
        node = self.nodes[promote]
        point = result_point(self.call_ids[k], name)
        inputs = (InPort(SWIZZLE_IN, node.width, self.nodes[node.args[0]].width),)
        drawn, edges = levels[k]
        drawn.append(self._point(RESULT, point, promote, name or None, inputs))
        edges.append(self._edge(node.args[0], point, SWIZZLE_IN, self.live[promote]))

    def _point(
        self, kind: str, point: str, promote: int, name: str | None, inputs: tuple[InPort, ...]
    ) -> GraphNode:
        """A call's boundary point: where a port's value enters or an output leaves."""
        node = self.nodes[promote]
        line, live, file = self._line(node.span), self.live[promote], self._file(node.span)
        return GraphNode(point, kind, node.width, name, (), line, live, inputs, file=file)

    def _file(self, span: Span) -> str:
        """The name of the file holding an imported body's node ("": the graph's own)."""
        if span.start < IMPORTED_BASE:
            return ""
        return os.path.basename(self.files.file_of(span).path)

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
            node.value if node.op in (ir.CONST, ir.PARAM, ir.TEXTURE) else (),  # T: options
            node.attr if node.op in (ir.TEXTURE, ir.SWIZZLE) else "",
            self._argument_order(index, node),
            index,
            file=self._file(node.span) if node.span.start >= IMPORTED_BASE else "",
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


def _in_scene(drawn: GraphMaterial, m: ir.Material, scene: Scene | None) -> GraphMaterial:
    """The graph with each node's and main-node port's in_scene flag for `scene`:
    live in the specialised material (its nodes are the checked material's, so
    indices hold), as the graph's own liveness reads it (drawn_live)."""
    if scene is None:
        return drawn
    planned = specialise(ir.TypedMaterial(m), scene)
    specialised = planned.material.ir
    live = drawn_live(specialised, folded_values(specialised.nodes))
    kept = {name for name, _ in specialised.outputs}
    bound = dict(m.outputs)

    def flagged(node: GraphNode) -> GraphNode:
        if node.kind == MAIN:
            inputs = tuple(
                replace(p, in_scene=p.name in kept or p.name not in bound) for p in node.inputs
            )
            return replace(node, inputs=inputs)
        # a call's node stands for its representative (its result's node)
        return replace(node, in_scene=node.index < 0 or live[node.index])

    calls = tuple(replace(c, nodes=tuple(flagged(n) for n in c.nodes)) for c in drawn.calls)
    nodes = tuple(flagged(n) for n in drawn.nodes)
    environment = _environment(scene) if planned.plan.environment else None
    return replace(drawn, nodes=nodes, calls=calls, scene=scene.name, environment=environment)


def _environment(scene: Scene) -> GraphEnvironment | None:
    """The scene's environment as the diagram shows it: its source and fields."""
    if scene.environment is None:
        return None
    fields = tuple(
        (spec.name, float(value.value[0]), value.dynamic)
        for spec in ENVIRONMENT_FIELDS
        for value in (scene.environment.get(spec.name),)
    )
    return GraphEnvironment(scene.environment.source, fields)


def analysis_graph(analysis: Analysis, shown_source: str = "", scene: Scene | None = None) -> Graph:
    """The graph of an analysis: its checked materials, the file's node
    definitions and imports, calls drawn from every file of the program."""
    trees = [f.tree for f in analysis.program.files] if analysis.program else [analysis.tree]
    return build_graph(
        analysis.sources, analysis.checked, shown_source, analysis.tree, trees, scene
    )


def graph_of(compilation: Compilation, out_dir: str, scene: Scene | None = None) -> Graph:
    """The graph of every compiled material; `source` is the .mat file as
    seen from `out_dir` (where the JSON lands)."""
    source = compilation.analysis.source
    shown = os.path.relpath(source.path, out_dir).replace(os.sep, "/")
    return analysis_graph(compilation.analysis, shown, scene)
