"""The node graph as Graphviz DOT: what `matc graph` draws.

Nodes look like a node editor's: a title bar (kind and binding name, coloured
by the node's category), input sockets on the left with their names and types,
output sockets on the right (the value, then its R G B A components in the
origin thesis's port colours), constants with their values, params marked as
uniforms with their defaults, textures with a thumbnail of their image, and
the main node with every field of its shading model (an unbound field shows
its default; a bound field that cannot change the output says so). Every edge
runs from the exact output port to the exact input port (`tail:port ->
head:port`); what the graph model makes an edge or a node is described in
matc.graph.model. Nodes left out of the shader are faded and dashed, and only
drawn on request.

A call of a custom node is one node titled with the node's name (its ports
as inputs, its result or named outputs as outputs, its `///` doc as the
tooltip); `DotOptions.expand` (node names) or `expand_all` draws what a call
holds instead, as a nested cluster: its body's nodes between its boundary
points (one per port, one per output), into which the call's edges run.

Each node carries `id` (from matc.graph.build: derived from binding names), a
`class` (`matc-node`, `live`, `unused` or, drawn for a scene, `scene-unused`,
`kind-KIND`) and a tooltip (kind, name, type, `file:line`), which Graphviz
writes into the SVG. Drawn for a scene (`matc graph --scene S`), what the
material's shader keeps but S's does not is greyed as the unused are, and the
material's label says so.

Image paths (texture thumbnails, per-node previews) are written relative to
`DotOptions.base_dir`: Graphviz must run there (the CLI runs it in the output's
folder), and an SVG finds them beside itself. The text depends only on the
graph and the options, so the same input gives byte-identical DOT.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from matc import ir
from matc.driver import Compilation
from matc.graph.build import graph_of
from matc.graph.model import (
    MAIN,
    PORT,
    RESULT,
    RGBA,
    SWIZZLE_IN,
    VALUE,
    Edge,
    Graph,
    GraphCall,
    GraphEnvironment,
    GraphMaterial,
    GraphNode,
    InPort,
    component_index,
    port_point,
    result_point,
)
from matc.ir.nodes import BY_NAME
from matc.ir.scene import ENVIRONMENT_SOURCES, Scene
from matc.ir.types import TYPE_NAMES
from matc.syntax.unparse import hex_colour

BACKGROUND = "#1d1f23"
CLUSTER = "#3a3d45"
BODY = "#2a2c32"
BORDER = "#555964"
TEXT = "#e8e8e8"
DIM = "#9b9ea6"
HEADERS = {
    "constant": "#5f4a86",
    "input": "#8a3d3d",
    "param": "#2e7548",
    "texture": "#95561b",
    "math": "#2d5b8a",
    "vector": "#66622a",
    "custom": "#6b3f6e",
    "port": "#3f4450",
    MAIN: "#474c5a",
}
CALL_CLUSTER = "#7a5a7d"
# The output ports: the value, and the R, G, B, A components.
PORT_COLOURS = {VALUE: "#dcdcdc", "r": "#ff5f5f", "g": "#5fd35f", "b": "#6395ff", "a": "#b8b8b8"}
FADE = "66"  # alpha of everything in a node left out of the shader
ENVIRONMENT_PORT = "environment"  # the main node's row a scene's environment arrives at
SOCKET = "\u25cf"  # a filled circle
OPEN_SOCKET = "\u25cb"  # an empty one: nothing connected
THUMBNAIL = 40
PREVIEW = 48


@dataclass(frozen=True)
class DotOptions:
    rankdir: str = "LR"
    include_unused: bool = False
    base_dir: str = "."  # image paths are written relative to this folder
    previews: Mapping[str, str] = field(default_factory=dict)  # node id -> image file
    source_name: str = ""  # the .mat file, as tooltips name it
    thumbnails: bool = True  # texture nodes show their image
    expand: frozenset[str] = frozenset()  # custom nodes whose calls are drawn inside out
    expand_all: bool = False  # every call drawn inside out


def to_dot(graph: Graph, options: DotOptions = DotOptions()) -> str:
    lines = [
        "digraph matc {",
        f"  graph [rankdir={options.rankdir}, bgcolor={_q(BACKGROUND)}, pad=0.3, "
        f"nodesep=0.2, ranksep=0.5, fontname=Helvetica, fontsize=12, fontcolor={_q(TEXT)}, "
        "newrank=true];",
        f"  node [shape=plain, fontname=Helvetica, fontsize=10, fontcolor={_q(TEXT)}];",
        "  edge [arrowsize=0.5, penwidth=1.4];",
    ]
    for material in graph.materials:
        lines.extend(_Material(material, options).lines())
    lines.append("}")
    return "\n".join(lines) + "\n"


def _q(text: str) -> str:
    """A DOT quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _h(text: str) -> str:
    return html.escape(text, quote=True)


def _font(text: str, colour: str, size: int = 0, bold: bool = False) -> str:
    body = f"<B>{text}</B>" if bold else text
    point = f' POINT-SIZE="{size}"' if size else ""
    return f'<FONT COLOR="{colour}"{point}>{body}</FONT>'


def short_number(value: float) -> str:
    """A number as a label shows it (the tooltip and the JSON have all digits)."""
    if value == int(value) and abs(value) < 1e6:
        return str(int(value)) if value or str(value)[0] != "-" else "-0"
    return f"{value:.4g}"


def values_text(values: tuple[float, ...]) -> str:
    return ", ".join(short_number(v) for v in values)


def _colour_of(values: tuple[float, ...]) -> str | None:
    """The swatch of a vec3/vec4 whose components are all in [0, 1]."""
    if len(values) < 3 or not all(0.0 <= v <= 1.0 for v in values[:3]):
        return None
    return "#" + "".join(f"{round(v * 255):02x}" for v in values[:3])


def _type(width: int) -> str:
    return TYPE_NAMES.get(width, "?")


def dot_port(node: GraphNode, port: str) -> str:
    """The DOT port of an output port of the graph model."""
    if node.named_outputs:
        return f"out_{port}"
    index = component_index(port)
    if index < 0 or node.width <= 1:
        return "out"
    return f"out_{RGBA[index]}"


class _Material:
    def __init__(self, material: GraphMaterial, options: DotOptions) -> None:
        self.m = material
        self.options = options
        self.expanded = _expanded(material.calls, options)
        inside = [c for c in material.calls if c.id in self.expanded]
        nodes = [*material.nodes, *(n for c in inside for n in c.nodes)]
        self.by_id = {n.id: n for n in nodes}
        edges = list(material.edges)
        if inside:
            edges = [self.rerouted(e) for e in (*edges, *(e for c in inside for e in c.edges))]
        self.connected = {(e.target, e.target_port) for e in edges}
        self.shown = {
            n.id
            for n in nodes
            if (n.live or options.include_unused or n.kind == MAIN) and n.id not in self.expanded
        }
        # live in the material, not in the scene drawn for: greyed (GraphNode.in_scene)
        self.greyed = {n.id for n in nodes if not n.in_scene}
        self.drawn_edges = [e for e in edges if self.draws(e)]
        self.fed = {(e.target, e.target_port) for e in self.drawn_edges}

    def rerouted(self, edge: Edge) -> Edge:
        """An edge of an expanded call runs to its boundary points instead."""
        if edge.target in self.expanded:
            edge = replace(edge, target=port_point(edge.target, edge.target_port))
            edge = replace(edge, target_port=SWIZZLE_IN)
        if edge.source in self.expanded:
            call = self.by_id[edge.source]
            if call.named_outputs:
                edge = replace(edge, source=result_point(edge.source, edge.source_port))
                edge = replace(edge, source_port=VALUE)
            else:
                edge = replace(edge, source=result_point(edge.source, ""))
        return edge

    def draws(self, edge: Edge) -> bool:
        drawn = edge.source in self.shown and edge.target in self.shown
        return drawn and (edge.live or self.options.include_unused)

    def colour(self, colour: str, live: bool) -> str:
        return colour if live else colour + FADE

    def lines(self) -> list[str]:
        m = self.m
        source = self.options.source_name
        label = _font(f"material {_h(m.name)}", TEXT, 14, bold=True)
        if source:
            label += "  " + _font(_h(f"{source}:{m.line}" if m.line else source), DIM, 10)
        if m.scene:  # the legend: what the grey means
            label += "<BR/>" + _font(
                _h(f"in scene {m.scene}: greyed nodes are not needed"), DIM, 10
            )
        out = [
            f"  subgraph {_q('cluster_' + m.name)} {{",
            f"    graph [id={_q(m.name)}, label=<{label}>, labeljust=l, "
            f"color={_q(CLUSTER)}, style=rounded, margin=12];",
        ]
        for node in m.nodes:
            if node.id in self.shown:
                out.append(self.node(node))
        if m.environment is not None:
            out.append(self.environment_node(m.environment))
        out.extend(self.clusters("", "    "))
        out.append("  }")
        out.extend(self.edge(edge) for edge in self.drawn_edges)
        if m.environment is not None:
            out.append(self.environment_edge(m.environment))
        return out

    # ---- the scene's environment: an input of the main node (GraphEnvironment) ----

    def environment_node(self, environment: GraphEnvironment) -> str:
        source = environment.source
        shown = source if source in ENVIRONMENT_SOURCES else f'"{source}"'
        rows = [
            f'<TR><TD COLSPAN="2" STYLE="rounded" BGCOLOR="{HEADERS["input"]}" ALIGN="LEFT" '
            f'CELLPADDING="4">{_font("environment", "#d0d0d0", 9)} '
            f"{_font(_h(shown), '#ffffff', bold=True)}</TD></TR>"
        ]
        for row, (name, value, dynamic) in enumerate(environment.fields):
            text = f"{name} = {short_number(value)}" + (" (dynamic)" if dynamic else "")
            socket = _font(SOCKET, PORT_COLOURS[VALUE]) if row == 0 else ""
            cells = f'<TD ALIGN="LEFT">{_font(_h(text), DIM, 8)}</TD>'
            cells += f'<TD PORT="out_value">{socket}</TD>' if row == 0 else "<TD></TD>"
            rows.append(f"<TR>{cells}</TR>")
        table = (
            f'<TABLE BORDER="1" STYLE="rounded" COLOR="{BORDER}" CELLBORDER="0" '
            f'CELLSPACING="0" CELLPADDING="2" BGCOLOR="{BODY}">' + "".join(rows) + "</TABLE>"
        )
        ident = environment.id(self.m.name)
        tip = f"environment {shown} of scene {self.m.scene}: image-based light of the pbr model"
        return (
            f"    {_q(ident)} [id={_q(ident)}, class={_q('matc-node live kind-environment')}, "
            f"tooltip={_q(tip)}, label=<{table}>];"
        )

    def environment_edge(self, environment: GraphEnvironment) -> str:
        source, main = environment.id(self.m.name), self.m.main_id
        tip = f"the environment of scene {self.m.scene} \u2192 {self.m.name}: image-based light"
        return (
            f"  {_q(source)}:out_value -> {_q(main)}:in_{ENVIRONMENT_PORT} "
            f"[id={_q(source + '--' + main)}, color={_q(PORT_COLOURS[VALUE])}, tooltip={_q(tip)}];"
        )

    def environment_row(self) -> str:
        """The main node's row the environment arrives at."""
        label = _font(ENVIRONMENT_PORT, TEXT) + " " + _font("image-based light", DIM, 8)
        socket = _font(SOCKET, "#c8c8c8")
        return (
            f'<TR><TD PORT="in_{ENVIRONMENT_PORT}">{socket}</TD>'
            f'<TD ALIGN="LEFT">{label}</TD><TD></TD><TD></TD></TR>'
        )

    def clusters(self, parent: str, indent: str) -> list[str]:
        """The expanded calls whose parent is `parent`, each a nested cluster."""
        out = []
        for call in self.m.calls:
            if call.parent != parent or call.id not in self.expanded:
                continue
            node = self.by_id[call.id]
            label = _font("node", DIM, 9) + " " + _font(_h(call.node), TEXT, 12, bold=True)
            if node.name:
                label += " " + _font(_h("= " + node.name), DIM, 10)
            tip = " \u2014 ".join(p for p in (f"node {call.node}", node.doc) if p)
            out.append(f"{indent}subgraph {_q('cluster_' + call.id)} {{")
            out.append(
                f"{indent}  graph [id={_q(call.id)}, label=<{label}>, labeljust=l, "
                f'tooltip={_q(tip)}, color={_q(CALL_CLUSTER)}, style="rounded,dashed", '
                "margin=10];"
            )
            out.extend(
                f"{indent}  {self.node(n).lstrip()}" for n in call.nodes if n.id in self.shown
            )
            out.extend(self.clusters(call.id, indent + "  "))
            out.append(f"{indent}}}")
        return out

    # ---- nodes ----

    def tooltip(self, node: GraphNode) -> str:
        where = (
            f"{node.file or self.options.source_name or 'line'}:{node.line}" if node.line else ""
        )
        if node.kind == MAIN:
            head = f"output of material {self.m.name} ({self.m.shading}, {self.m.blend})"
        elif node.kind in (PORT, RESULT):
            side = "port" if node.kind == PORT else "output"
            head = f"{side} {node.name or 'result'} : {_type(node.width)}"
        elif node.custom:
            names = " = ".join(_names(node))
            types = ", ".join(f"{n}: {_type(w)}" for n, w in node.named_outputs)
            head = f"node {node.kind} {names}".strip() + f" : {types or _type(node.width)}"
            if node.doc:
                head += f" \u2014 {node.doc}"
        else:
            names = " = ".join(_names(node))
            head = f"{node.kind} {names}".strip() + f" : {_type(node.width)}"
            if node.kind == ir.CONST:
                head += f" = {', '.join(repr(v) for v in node.value)}"
            if node.kind == ir.PARAM:
                head += f" (uniform; default {', '.join(repr(v) for v in node.value)})"
            if node.kind == ir.TEXTURE:
                head += f" ({node.attr})"
        parts = [head, where]
        if not node.live:
            parts.append("not in the shader")
        return " \u2014 ".join(p for p in parts if p)

    def node(self, node: GraphNode) -> str:
        if node.id in self.greyed:  # drawn as a node the shader leaves out
            greyed = replace(node, live=False)
            tip = self.tooltip(node) + f" \u2014 not needed in scene {self.m.scene}"
            return self.drawn(greyed, tip, "scene-unused")
        return self.drawn(node, self.tooltip(node), "live" if node.live else "unused")

    def drawn(self, node: GraphNode, tooltip: str, state: str) -> str:
        live = node.live
        style = "rounded" if live else "rounded,dashed"
        category = "param" if node.kind == ir.PARAM else _category(node)
        header = self.colour(HEADERS[category], live)
        rows = [
            f'<TR><TD COLSPAN="4" STYLE="rounded" BGCOLOR="{header}" ALIGN="LEFT" CELLPADDING="4">'
            f"{self.title(node)}</TD></TR>"
        ]
        rows += self.port_rows(node)
        if node.kind == MAIN and self.m.environment is not None:
            rows.append(self.environment_row())
        rows += self.detail_rows(node)
        table = (
            f'<TABLE BORDER="1" STYLE="{style}" COLOR="{self.colour(BORDER, live)}" '
            f'CELLBORDER="0" CELLSPACING="0" CELLPADDING="2" '
            f'BGCOLOR="{self.colour(BODY, live)}">' + "".join(rows) + "</TABLE>"
        )
        kind = (
            node.kind if not node.custom and node.kind not in (PORT, RESULT) else _kind_class(node)
        )
        classes = f"matc-node {state} kind-{kind}"
        return (
            f"    {_q(node.id)} [id={_q(node.id)}, class={_q(classes)}, "
            f"tooltip={_q(tooltip)}, label=<{table}>];"
        )

    def title(self, node: GraphNode) -> str:
        white = self.colour("#ffffff", node.live)
        soft = self.colour("#d0d0d0", node.live)
        if node.kind == MAIN:
            settings = self.m.shading + " \u00b7 " + self.m.blend
            if self.m.cutoff is not None:
                settings += f"({short_number(self.m.cutoff)})"
            return (
                _font("output", soft, 9)
                + " "
                + _font(_h(self.m.name), white, bold=True)
                + "<BR/>"
                + _font(_h(settings), soft, 8)
            )
        if node.kind in (PORT, RESULT):
            side = "in" if node.kind == PORT else "out"
            return _font(side, soft, 9) + " " + _font(_h(node.name or "result"), white, bold=True)
        if node.kind == ir.SWIZZLE:
            return (
                _font("swizzle", soft, 9)
                + " "
                + _font(
                    _h(f"{node.name + ' = ' if node.name else ''}.{node.attr}"), white, bold=True
                )
            )
        names = _names(node)
        if not names:
            return _font(_h(node.kind), white, bold=True)
        kind = node.kind + (" \u00b7 uniform" if node.kind == ir.PARAM else "")
        return _font(_h(kind), soft, 9) + " " + _font(_h(" = ".join(names)), white, bold=True)

    def port_rows(self, node: GraphNode) -> list[str]:
        live = node.live
        inputs = list(node.inputs)
        outputs = list(node.outputs)
        first_left = self.value_label(node)
        count = max(len(inputs), len(outputs), 1 if first_left else 0)
        rows = []
        for row in range(count):
            cells = []
            if row < len(inputs):
                cells += self.input_cells(node, inputs[row])
            elif row == 0 and first_left:
                cells += ["<TD></TD>", f'<TD ALIGN="LEFT">{first_left}</TD>']
            else:
                cells += ["<TD></TD>", "<TD></TD>"]
            if row < len(outputs):
                port = outputs[row]
                colour = self.colour(PORT_COLOURS[port if port in PORT_COLOURS else VALUE], live)
                text = _type(node.width) if port == VALUE else port.upper()
                label_colour = self.colour(DIM, live) if port == VALUE else colour
                if node.named_outputs:
                    text = f"{_h(port)} {_type(node.output_width(port))}"
                    label_colour = self.colour(TEXT, live)
                cells.append(f'<TD ALIGN="RIGHT">{_font(text, label_colour, 9)}</TD>')
                cells.append(f'<TD PORT="{dot_port(node, port)}">{_font(SOCKET, colour)}</TD>')
            else:
                cells += ["<TD></TD>", "<TD></TD>"]
            rows.append("<TR>" + "".join(cells) + "</TR>")
        return rows

    def value_label(self, node: GraphNode) -> str:
        live = node.live
        if node.kind == ir.CONST:
            text = hex_colour(node.value) or values_text(node.value)
            return _font(_h(text), self.colour(TEXT, live), bold=True)
        if node.kind == ir.PARAM:
            return _font("= " + _h(values_text(node.value)), self.colour(TEXT, live))
        return ""

    def input_cells(self, node: GraphNode, port: InPort) -> list[str]:
        live = node.live and (port.live and port.in_scene or node.kind != MAIN)
        wired = (node.id, port.name) in self.connected
        dim = self.colour(DIM, live)
        name = _font(_h(port.name), self.colour(TEXT, live))
        if wired:
            kind = _type(port.width)
            if port.arriving and port.arriving != port.width and node.kind != MAIN:
                kind = f"{_type(port.arriving)}\u2192{kind}"
            label = f"{name} {_font(kind, dim, 8)}"
            if node.kind == MAIN and not port.live:
                label += " " + _font("(no effect)", dim, 8)
            elif node.kind == MAIN and not port.in_scene:
                label += " " + _font(_h(f"(not in {self.m.scene})"), dim, 8)
            elif (node.id, port.name) not in self.fed:  # what feeds it is not drawn
                label += " " + _font("(left out)", dim, 8)
            socket = _font(SOCKET, self.colour("#c8c8c8", live))
        else:
            default = port.default
            if isinstance(default, tuple):
                shown = default[: port.width] if node.kind == MAIN else default
                text = values_text(shown)
            else:
                text = default or "?"
            label = f"{name} {_font(_h('= ' + text), dim, 8)}"
            socket = _font(OPEN_SOCKET, dim)
        return [
            f'<TD PORT="in_{port.name}">{socket}</TD>',
            f'<TD ALIGN="LEFT">{label}</TD>',
        ]

    def detail_rows(self, node: GraphNode) -> list[str]:
        rows = []
        if node.kind in (ir.CONST, ir.PARAM):
            swatch = _colour_of(node.value)
            if swatch is not None:
                rows.append(
                    '<TR><TD COLSPAN="4" CELLPADDING="3"><TABLE BORDER="0" CELLPADDING="0" '
                    f'CELLSPACING="0"><TR><TD BGCOLOR="{self.colour(swatch, node.live)}" '
                    'HEIGHT="6"></TD></TR></TABLE></TD></TR>'
                )
        images = []
        if node.kind == ir.TEXTURE:
            path = os.path.join(self.m.source_dir or ".", node.attr)
            if self.options.thumbnails:
                images.append(self.image(path, THUMBNAIL))
        if node.id in self.options.previews:
            images.append(self.image(self.options.previews[node.id], PREVIEW))
        if images:
            cells = "".join(images)
            rows.append(
                f'<TR><TD COLSPAN="4"><TABLE BORDER="0" CELLSPACING="2" CELLPADDING="0">'
                f"<TR>{cells}</TR></TABLE></TD></TR>"
            )
        if node.kind == ir.TEXTURE:
            name = os.path.basename(node.attr)
            rows.append(
                f'<TR><TD COLSPAN="4" ALIGN="LEFT">'
                f"{_font(_h(name), self.colour(DIM, node.live), 8)}</TD></TR>"
            )
        return rows

    def image(self, path: str, size: int) -> str:
        relative = os.path.relpath(path, self.options.base_dir).replace(os.sep, "/")
        return (
            f'<TD FIXEDSIZE="TRUE" WIDTH="{size}" HEIGHT="{size}">'
            f'<IMG SRC="{_h(relative)}" SCALE="TRUE"/></TD>'
        )

    # ---- edges ----

    def edge(self, edge: Edge) -> str:
        tail = self.by_id[edge.source]
        port = dot_port(tail, edge.source_port)
        index = component_index(edge.source_port)
        key = RGBA[index] if index >= 0 and tail.width > 1 and not tail.named_outputs else VALUE
        live = edge.live and edge.source not in self.greyed
        colour = PORT_COLOURS[key] if live else PORT_COLOURS[key] + FADE
        style = "" if live else ", style=dashed"
        head = self.by_id[edge.target]
        tip = f"{tail.title}.{edge.source_port} \u2192 {head.title}.{edge.target_port}"
        tip += f" : {_type(edge.width)}"
        ident = f"{edge.source}-{edge.source_port}--{edge.target}-{edge.target_port}"
        return (
            f"  {_q(edge.source)}:{port} -> {_q(edge.target)}:in_{edge.target_port} "
            f"[id={_q(ident)}, color={_q(colour)}, tooltip={_q(tip)}{style}];"
        )


def _names(node: GraphNode) -> list[str]:
    return [n for n in (node.name, *node.aliases) if n]


def _category(node: GraphNode) -> str:
    if node.kind == MAIN:
        return MAIN
    if node.custom:
        return "custom"
    if node.kind in (PORT, RESULT):
        return "port"
    return BY_NAME[node.kind].category.value


def _kind_class(node: GraphNode) -> str:
    """`kind-port-in`, `kind-NAME custom`: classes an SVG's stylesheet can name."""
    return node.kind.replace(":", "-") + (" custom" if node.custom else "")


def _expanded(calls: tuple[GraphCall, ...], options: DotOptions) -> set[str]:
    """The calls drawn inside out: those asked for whose parents are too."""
    out: set[str] = set()
    for call in calls:  # outermost first
        asked = options.expand_all or call.node in options.expand
        if asked and (not call.parent or call.parent in out):
            out.add(call.id)
    return out


def dot_text(
    compilation: Compilation,
    out_dir: str,
    *,
    rankdir: str = "LR",
    include_unused: bool = False,
    previews: dict[str, str] | None = None,
    expand: frozenset[str] = frozenset(),
    expand_all: bool = False,
    scene: Scene | None = None,
) -> str:
    """The DOT `matc graph` writes into `out_dir` (image paths start there);
    with a scene, the nodes its shaders leave out greyed."""
    graph = graph_of(compilation, out_dir, scene)
    options = DotOptions(
        rankdir=rankdir,
        include_unused=include_unused,
        base_dir=out_dir,
        previews=previews or {},
        source_name=os.path.basename(compilation.analysis.source.path),
        expand=expand,
        expand_all=expand_all,
    )
    return to_dot(graph, options)
