"""Where each drawn node of `matc.showGraph`'s SVG is written, so an editor can
reveal a node's line when it is clicked.

The ids are the SVG group ids `matc graph` writes (`Material.binding`,
`Material.output`, a material's cluster is `Material`): both come from
`analysis_graph` over the same analysis. Lines and characters are
0-based, characters in UTF-16 code units, as LSP counts them.
"""

from __future__ import annotations

from typing import TypedDict

from matc import ir
from matc.driver import Analysis
from matc.graph.build import analysis_graph
from matc.graph.model import GraphNode
from matc.syntax.source import NO_SPAN, Span
from matc_lsp.convert import lsp_position


class NodeLocation(TypedDict):
    id: str
    line: int
    character: int


class GraphView(TypedDict):
    svg: str
    nodes: list[NodeLocation]


def graph_view(svg: str, analysis: Analysis) -> GraphView:
    """The SVG with the location of every node and material cluster it draws."""
    return {"svg": svg, "nodes": node_locations(analysis)}


def node_locations(analysis: Analysis) -> list[NodeLocation]:
    graph = analysis_graph(analysis)  # the ids dot_text gives (a call's, from the tree)
    out: list[NodeLocation] = []
    for drawn, material in zip(graph.materials, analysis.checked, strict=True):
        out.append(_location(analysis, drawn.name, material.name_span))
        for node in drawn.nodes:
            out.append(_location(analysis, node.id, _span(node, material)))
    return out


def _span(node: GraphNode, material: ir.Material) -> Span:
    if node.custom:  # a call: where it is written (its index is its result, in the body)
        span = material.calls[material.nodes[node.index].call].span
    elif node.index >= 0:
        span = material.nodes[node.index].span
    else:  # the main node: where its first field is bound, as its tooltip says
        span = material.output_spans[0][1] if material.output_spans else NO_SPAN
    return material.name_span if span == NO_SPAN else span


def _location(analysis: Analysis, ident: str, span: Span) -> NodeLocation:
    position = lsp_position(analysis.source, span.start)
    return {"id": ident, "line": position.line, "character": position.character}
