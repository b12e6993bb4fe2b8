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

Each node carries `id` (from matc.graph.build: derived from binding names), a
`class` (`matc-node`, `live` or `unused`, `kind-KIND`) and a tooltip (kind,
name, type, `file:line`), which Graphviz writes into the SVG.

Image paths (texture thumbnails, per-node previews) are written relative to
`DotOptions.base_dir`: Graphviz must run there (the CLI runs it in the output's
folder), and an SVG finds them beside itself. The text depends only on the
graph and the options, so the same input gives byte-identical DOT.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping
from dataclasses import dataclass, field

from matc import ir
from matc.driver import Compilation
from matc.graph.build import graph_of
from matc.graph.model import (
    MAIN,
    RGBA,
    VALUE,
    Edge,
    Graph,
    GraphMaterial,
    GraphNode,
    InPort,
    component_index,
)
from matc.ir.nodes import BY_NAME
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
    MAIN: "#474c5a",
}
# The output ports: the value, and the R, G, B, A components.
PORT_COLOURS = {VALUE: "#dcdcdc", "r": "#ff5f5f", "g": "#5fd35f", "b": "#6395ff", "a": "#b8b8b8"}
FADE = "66"  # alpha of everything in a node left out of the shader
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
    index = component_index(port)
    if index < 0 or node.width <= 1:
        return "out"
    return f"out_{RGBA[index]}"


class _Material:
    def __init__(self, material: GraphMaterial, options: DotOptions) -> None:
        self.m = material
        self.options = options
        self.by_id = {n.id: n for n in material.nodes}
        self.connected = {(e.target, e.target_port) for e in material.edges}
        self.shown = {
            n.id for n in material.nodes if n.live or options.include_unused or n.kind == MAIN
        }
        self.drawn_edges = [e for e in material.edges if self.draws(e)]
        self.fed = {(e.target, e.target_port) for e in self.drawn_edges}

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
        out = [
            f"  subgraph {_q('cluster_' + m.name)} {{",
            f"    graph [id={_q(m.name)}, label=<{label}>, labeljust=l, "
            f"color={_q(CLUSTER)}, style=rounded, margin=12];",
        ]
        for node in m.nodes:
            if node.id in self.shown:
                out.append(self.node(node))
        out.append("  }")
        out.extend(self.edge(edge) for edge in self.drawn_edges)
        return out

    # ---- nodes ----

    def tooltip(self, node: GraphNode) -> str:
        where = f"{self.options.source_name or 'line'}:{node.line}" if node.line else ""
        if node.kind == MAIN:
            head = f"output of material {self.m.name} ({self.m.shading}, {self.m.blend})"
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
        live = node.live
        style = "rounded" if live else "rounded,dashed"
        category = "param" if node.kind == ir.PARAM else _category(node)
        header = self.colour(HEADERS[category], live)
        rows = [
            f'<TR><TD COLSPAN="4" STYLE="rounded" BGCOLOR="{header}" ALIGN="LEFT" CELLPADDING="4">'
            f"{self.title(node)}</TD></TR>"
        ]
        rows += self.port_rows(node)
        rows += self.detail_rows(node)
        table = (
            f'<TABLE BORDER="1" STYLE="{style}" COLOR="{self.colour(BORDER, live)}" '
            f'CELLBORDER="0" CELLSPACING="0" CELLPADDING="2" '
            f'BGCOLOR="{self.colour(BODY, live)}">' + "".join(rows) + "</TABLE>"
        )
        classes = f"matc-node {'live' if live else 'unused'} kind-{node.kind}"
        return (
            f"    {_q(node.id)} [id={_q(node.id)}, class={_q(classes)}, "
            f"tooltip={_q(self.tooltip(node))}, label=<{table}>];"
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
                colour = self.colour(PORT_COLOURS[port], live)
                text = _type(node.width) if port == VALUE else port.upper()
                label_colour = self.colour(DIM, live) if port == VALUE else colour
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
        live = node.live and (port.live or node.kind != MAIN)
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
        key = RGBA[index] if index >= 0 and tail.width > 1 else VALUE
        colour = PORT_COLOURS[key] if edge.live else PORT_COLOURS[key] + FADE
        style = "" if edge.live else ", style=dashed"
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
    return BY_NAME[node.kind].category.value


def dot_text(
    compilation: Compilation,
    out_dir: str,
    *,
    rankdir: str = "LR",
    include_unused: bool = False,
    previews: dict[str, str] | None = None,
) -> str:
    """The DOT `matc graph` writes into `out_dir` (image paths start there)."""
    graph = graph_of(compilation, out_dir)
    options = DotOptions(
        rankdir=rankdir,
        include_unused=include_unused,
        base_dir=out_dir,
        previews=previews or {},
        source_name=os.path.basename(compilation.analysis.source.path),
    )
    return to_dot(graph, options)
