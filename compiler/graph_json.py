"""A material as a node graph: built from the checked IR, written as JSON
(`matc graph --format json`), read back and printed as `.mat` text
(`matc import`); `matc.backends.dot` draws the same graph.

The graph is the node editor's view of the IR (`build_graph`):

- every binding, param, call, operator, literal and swizzle of the source is a
  node; operator sugar is the node it stands for (`a * b` is `multiply`);
- the main node (`output`) has one input per field of the shading model;
- an edge runs from an output port (`value`, or a component `r g b a`, which
  an edge may also call `x y z w`, as the text did) to an input port;
- a swizzle that picks one component, is anonymous and reads a node that is
  drawn is not a node but an edge from that component port (`wood.r` is the
  edge `wood:r -> ...`); other swizzles (`.rgb`, `.bgr`, a named `.r`) are
  small nodes, so a reordering or a narrowing is seen where it happens;
- a port left out of a call (`clamp(x)`, `texture("a.png")`) is not connected:
  it shows its default (`min = 0`, `uv = texcoord`), as in a node editor;
- the nodes of param defaults and of the masked cutoff are not drawn: they are
  compiled into values, shown on the param and the main node;
- `live` says whether a node is in the shader (matc.liveness, the definition
  the dead-node pass uses: reached from a field that changes the output, not
  through an absorbed operand).

Node ids are derived from binding names: `Material.name` for a binding or a
param, `Material.output` for the main node, and `Material.owner.kind_k` for an
anonymous node (its owner is the binding or `output.field` whose expression it
was written in, k counts that kind in it), so ids stay put when other
bindings are edited.

JSON (`version` 1): `{"format": "matc-graph", "version": 1, "materials": [...]}`;
each material has `name`, `settings` (`shading`, `blend`, `cutoff`), `nodes`
(in topological order), `edges` (port to port, in the order of the nodes that
read them, then the main node's in field order), `bindings` (name -> node, in
source order: this keeps aliases such as `b = a` and the order in which the
text named them) and `outputs`. `matc import` reads `name`, `settings`,
`bindings`, and of nodes `id`, `kind`, `name`, `type` (params), `value`
(constants), `default` (params), `file` (textures), `components` (swizzles)
and `argument_order` (the order a call's arguments were written in, when it is
not the port order), and of edges `from`, `from_port`, `to`, `to_port`.
`live`, `line`, `category`, `operator`, port lists and types are written for
readers and not read back (`outputs`, when present, must agree with the edges
into the main node). There are no positions: matc lays the graph out with
Graphviz every time.
"""

from __future__ import annotations

import heapq
import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from matc import ir
from matc import syntax as ast
from matc.diagnostics import did_you_mean
from matc.evaluate import absorbed, folded_values
from matc.liveness import effective_reads, unneeded_fields
from matc.nodes import ALIASES, BY_NAME, PortKind
from matc.printer import format_material
from matc.shading import BLEND_MODES, DEFAULT_BLEND, DEFAULT_SHADING, SHADING_MODELS
from matc.source import NO_SPAN, Source, Span
from matc.types import TYPE_NAMES, WIDTHS, FloatArray

FORMAT = "matc-graph"
VERSION = 1
MAIN = "output"  # the main node's kind; a keyword, so no binding can take its name
VALUE = "value"  # a node's whole value, as an output port
RGBA = "rgba"
XYZW = "xyzw"
SWIZZLE_IN = "in"
KEYWORDS = frozenset({"material", "shading", "blend", "param", "output"})
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_COMPONENTS = re.compile(r"(?:[rgba]{1,4}|[xyzw]{1,4})\Z")
VECTORS = ("vec2", "vec3", "vec4")


# ---- the graph ----


@dataclass(frozen=True)
class InPort:
    name: str
    width: int  # the type the port takes (0: as wide as what arrives)
    arriving: int = 0  # the width of what is connected (0: nothing)
    default: tuple[float, ...] | str | None = None  # what it reads unconnected
    live: bool = True  # main node: whether the field changes the output


@dataclass(frozen=True)
class GraphNode:
    id: str
    kind: str  # a node of matc.nodes, or "output" for the main node
    width: int
    name: str | None = None
    aliases: tuple[str, ...] = ()
    line: int = 0
    live: bool = True
    inputs: tuple[InPort, ...] = ()
    value: tuple[float, ...] = ()  # const: its components; param: its default
    attr: str = ""  # texture: the file as written; swizzle: the components
    argument_order: tuple[str, ...] | None = None  # as written, when not the port order
    index: int = -1  # the node in the checked IR (not in JSON; -1: the main node)

    @property
    def outputs(self) -> tuple[str, ...]:
        if self.kind == MAIN:
            return ()
        return (VALUE, *RGBA[: self.width]) if self.width > 1 else (VALUE,)

    @property
    def title(self) -> str:
        return self.name or self.kind


@dataclass(frozen=True)
class Edge:
    source: str
    source_port: str  # "value", or a component letter (r g b a, or x y z w)
    target: str
    target_port: str
    width: int = 0  # of the value carried
    live: bool = True


@dataclass(frozen=True)
class GraphMaterial:
    name: str
    shading: str
    blend: str
    cutoff: float | None
    nodes: tuple[GraphNode, ...]
    edges: tuple[Edge, ...]
    bindings: tuple[tuple[str, str], ...]  # (name, node id), in source order
    line: int = 0
    source_dir: str | None = None  # where texture paths start (not in JSON)

    @property
    def main_id(self) -> str:
        return f"{self.name}.{MAIN}"


@dataclass(frozen=True)
class Graph:
    source: str  # the .mat file, as the reader should find it
    materials: tuple[GraphMaterial, ...]


def deciding(node: ir.Node, values: Sequence[FloatArray | None]) -> list[int]:
    """The arguments that decide an absorbed node alone (the 0 of `x * 0`)."""
    definition = BY_NAME.get(node.op)
    rule = definition.absorbing if definition is not None else None
    if rule is None:
        return []
    positions = range(len(node.args)) if rule.port is None else [rule.port]
    out = []
    for position in positions:
        value = values[node.args[position]]
        fits = value is not None and value.shape[-1] in (1, node.width)
        if fits and value is not None and bool((value == rule.value).all()):
            out.append(node.args[position])
    return out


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


def component_index(port: str) -> int:
    """0-3 for a component port (r/x .. a/w); -1 for the value."""
    if port in RGBA:
        return RGBA.index(port)
    if port in XYZW:
        return XYZW.index(port)
    return -1


def value_ports(kind: str) -> list[str]:
    return [p.name for p in BY_NAME[kind].ports if p.kind is not PortKind.PATH]


# ---- IR -> graph ----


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
        # Arguments the resolver filled in from a port default (not written).
        self.defaulted: set[int] = set()
        self.filled: list[set[int]] = [set() for _ in nodes]  # per node: defaulted ports
        for index, node in enumerate(nodes):
            if not self.in_graph[index] or node.op in (*VECTORS, "swizzle", ir.ERROR):
                continue
            if node.op in BY_NAME and node.arg_spans:
                for port, (arg, span) in enumerate(zip(node.args, node.arg_spans, strict=True)):
                    if span == node.span and nodes[arg].span == node.span:
                        self.defaulted.add(arg)
                        self.filled[index].add(port)
        self.edge_swizzle = [False] * len(nodes)
        for index, node in enumerate(nodes):
            if (
                node.op == "swizzle"
                and len(node.attr) == 1
                and node.name is None
                and not self.edge_swizzle[node.args[0]]
            ):
                self.edge_swizzle[index] = True
        self.drawn = [
            self.in_graph[i] and not self.edge_swizzle[i] and i not in self.defaulted
            for i in range(len(nodes))
        ]
        self.ids = self._ids()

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
            order = self._argument_order(index, node)
            graph_nodes.append(
                GraphNode(
                    self.ids[index],
                    node.op,
                    node.width,
                    node.name,
                    tuple(aliases.get(index, ())),
                    self._line(node.span),
                    self.live[index],
                    inputs,
                    node.value if node.op in ("const", "param") else (),
                    node.attr if node.op in ("texture", "swizzle") else "",
                    order,
                    index,
                )
            )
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

    def _inputs(
        self, index: int, node: ir.Node
    ) -> tuple[tuple[InPort, ...], list[tuple[str, int]]]:
        nodes = self.nodes
        connected: list[tuple[str, int]] = []
        if node.op in ("const", "param", "texcoord"):
            return (), connected
        if node.op == "swizzle":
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
        value = [p for p in definition.ports if p.kind is not PortKind.PATH]
        for position, (port, arg) in enumerate(zip(value, node.args, strict=True)):
            wanted = port.width if port.kind is PortKind.FIXED else node.width
            if position in self.filled[index]:
                default = port.default
                shown = (float(default),) if isinstance(default, int | float) else default
                ports.append(InPort(port.name, wanted, 0, shown))
                continue
            ports.append(InPort(port.name, wanted, nodes[arg].width))
            connected.append((port.name, arg))
        return tuple(ports), connected

    def _argument_order(self, index: int, node: ir.Node) -> tuple[str, ...] | None:
        if node.op not in BY_NAME or node.op in (*VECTORS, "swizzle") or not node.arg_spans:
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


# ---- graph -> JSON ----


def _type(width: int) -> str | None:
    return TYPE_NAMES.get(width)


def node_json(node: GraphNode) -> dict[str, object]:
    data: dict[str, object] = {"id": node.id, "kind": node.kind}
    if node.kind == MAIN:
        data["category"] = MAIN
    else:
        data["category"] = BY_NAME[node.kind].category.value
        if BY_NAME[node.kind].operator is not None:
            data["operator"] = BY_NAME[node.kind].operator
        data["type"] = _type(node.width)
    if node.name is not None:
        data["name"] = node.name
    if node.aliases:
        data["aliases"] = list(node.aliases)
    if node.kind == "const":
        data["value"] = list(node.value)
    if node.kind == "param":
        data["uniform"] = True
        data["default"] = list(node.value)
    if node.kind == "texture":
        data["file"] = node.attr
    if node.kind == "swizzle":
        data["components"] = node.attr
    if node.argument_order is not None:
        data["argument_order"] = list(node.argument_order)
    data["line"] = node.line
    data["live"] = node.live
    inputs = []
    for port in node.inputs:
        entry: dict[str, object] = {"port": port.name, "type": _type(port.width)}
        if port.default is not None and not port.arriving:
            entry["default"] = port.default if isinstance(port.default, str) else list(port.default)
        if node.kind == MAIN:
            entry["live"] = port.live
        inputs.append(entry)
    data["inputs"] = inputs
    data["outputs"] = [
        {"port": port, "type": _type(node.width if port == VALUE else 1)} for port in node.outputs
    ]
    return data


def material_json(m: GraphMaterial) -> dict[str, object]:
    main = m.main_id
    return {
        "name": m.name,
        "line": m.line,
        "settings": {"shading": m.shading, "blend": m.blend, "cutoff": m.cutoff},
        "nodes": [node_json(n) for n in m.nodes],
        "edges": [
            {
                "from": e.source,
                "from_port": e.source_port,
                "to": e.target,
                "to_port": e.target_port,
                "type": _type(e.width),
                "live": e.live,
            }
            for e in m.edges
        ],
        "bindings": [{"name": name, "node": node} for name, node in m.bindings],
        "outputs": [
            {"field": e.target_port, "node": e.source, "port": e.source_port, "live": e.live}
            for e in m.edges
            if e.target == main
        ],
    }


def to_json(graph: Graph, generator: str = "") -> str:
    data: dict[str, object] = {"format": FORMAT, "version": VERSION}
    if generator:
        data["generator"] = generator
    data["source"] = graph.source
    data["materials"] = [material_json(m) for m in graph.materials]
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


# ---- JSON -> graph ----


class GraphError(Exception):
    """What is wrong with a JSON graph, each problem with where it is (a JSON
    path such as `materials[0].nodes[3].kind`, or the material and node id)."""

    def __init__(self, problems: list[str], line_col: tuple[int, int] | None = None) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems
        self.line_col = line_col  # for invalid JSON: where the parser stopped

    @property
    def located(self) -> list[tuple[str, str]]:
        """(":LINE:COL" or "", message) pairs, for `FILE<where>: error: message`."""
        where = f":{self.line_col[0]}:{self.line_col[1]}" if self.line_col else ""
        return [(where, problem) for problem in self.problems]


@dataclass
class _Reader:
    problems: list[str] = field(default_factory=list)

    def problem(self, where: str, message: str) -> None:
        self.problems.append(f"{where}: {message}" if where else message)

    def mapping(self, value: object, where: str) -> dict[str, object] | None:
        if isinstance(value, dict):
            return value
        self.problem(where, f"expected an object, found {_json_kind(value)}")
        return None

    def sequence(self, value: object, where: str) -> list[object] | None:
        if isinstance(value, list):
            return value
        self.problem(where, f"expected a list, found {_json_kind(value)}")
        return None

    def string(self, value: object, where: str) -> str | None:
        if isinstance(value, str):
            return value
        self.problem(where, f"expected a string, found {_json_kind(value)}")
        return None

    def name(self, value: object, where: str) -> str | None:
        text = self.string(value, where)
        if text is None:
            return None
        if not _IDENT.match(text) or text in KEYWORDS:
            why = "a keyword" if text in KEYWORDS else "not a name (letters, digits, _)"
            self.problem(where, f"{text!r} is {why}")
            return None
        return text

    def number(self, value: object, where: str) -> float | None:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.problem(where, f"expected a number, found {_json_kind(value)}")
            return None
        number = float(value)
        if not math.isfinite(number):
            self.problem(where, "expected a finite number")
            return None
        return number

    def numbers(self, value: object, where: str, low: int, high: int) -> tuple[float, ...] | None:
        items = self.sequence(value, where)
        if items is None:
            return None
        if not low <= len(items) <= high:
            self.problem(where, f"expected {low} to {high} numbers, found {len(items)}")
            return None
        out = [self.number(item, f"{where}[{i}]") for i, item in enumerate(items)]
        if any(v is None for v in out):
            return None
        return tuple(v for v in out if v is not None)


def _json_kind(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    return "an object"


def from_json(text: str) -> Graph:
    """The graph a JSON text describes; GraphError lists every problem found."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise GraphError([f"invalid JSON: {error.msg}"], (error.lineno, error.colno)) from None
    except RecursionError:
        raise GraphError(["invalid JSON: nested too deeply"]) from None
    reader = _Reader()
    top = reader.mapping(data, "")
    if top is None:
        raise GraphError(reader.problems)
    if top.get("format", FORMAT) != FORMAT:
        reader.problem("format", f"expected {FORMAT!r}, found {top.get('format')!r}")
    version = top.get("version", VERSION)
    if version != VERSION:
        reader.problem("version", f"this matc reads version {VERSION}, found {version!r}")
    source = top.get("source", "")
    materials = reader.sequence(top.get("materials"), "materials")
    out: list[GraphMaterial] = []
    seen: set[str] = set()
    for index, item in enumerate(materials or []):
        material = _read_material(reader, item, f"materials[{index}]")
        if material is None:
            continue
        if material.name in seen:
            reader.problem(f"materials[{index}].name", f"material {material.name!r} appears twice")
        seen.add(material.name)
        out.append(material)
    if materials is not None and not materials:
        reader.problem("materials", "the graph has no material")
    if reader.problems:
        raise GraphError(reader.problems)
    return Graph(source if isinstance(source, str) else "", tuple(out))


def _read_material(reader: _Reader, item: object, where: str) -> GraphMaterial | None:
    data = reader.mapping(item, where)
    if data is None:
        return None
    before = len(reader.problems)
    name = reader.name(data.get("name"), f"{where}.name")
    settings = reader.mapping(data.get("settings", {}), f"{where}.settings") or {}
    shading = settings.get("shading", DEFAULT_SHADING)
    if not isinstance(shading, str) or shading not in SHADING_MODELS:
        hint = did_you_mean(str(shading), SHADING_MODELS)
        reader.problem(
            f"{where}.settings.shading",
            f"unknown shading model {shading!r}" + (f" (did you mean {hint!r}?)" if hint else ""),
        )
        shading = DEFAULT_SHADING
    blend = settings.get("blend", DEFAULT_BLEND)
    if not isinstance(blend, str) or blend not in BLEND_MODES:
        reader.problem(f"{where}.settings.blend", f"unknown blend mode {blend!r}")
        blend = DEFAULT_BLEND
    cutoff: float | None = None
    if blend == "masked":
        raw = settings.get("cutoff")
        cutoff = (
            BLEND_MODES["masked"][1]
            if raw is None
            else reader.number(raw, f"{where}.settings.cutoff")
        )
    assert isinstance(shading, str) and isinstance(blend, str)
    nodes = _read_nodes(reader, data.get("nodes"), f"{where}.nodes")
    by_id = {n.id: n for n in nodes}
    edges = _read_edges(reader, data.get("edges"), f"{where}.edges", by_id)
    bindings = _read_bindings(reader, data.get("bindings"), f"{where}.bindings", nodes, by_id)
    mains = [n for n in nodes if n.kind == MAIN]
    if len(mains) > 1:
        reader.problem(f"{where}.nodes", "more than one main node (kind 'output')")
    if "outputs" in data:
        _check_outputs(reader, data["outputs"], f"{where}.outputs", edges, mains)
    if len(reader.problems) > before or name is None:
        return None
    if not mains:  # no fields bound: every field takes its default
        nodes.append(GraphNode(f"{name}.{MAIN}", MAIN, 0))
    return GraphMaterial(name, shading, blend, cutoff, tuple(nodes), tuple(edges), bindings)


def _read_nodes(reader: _Reader, value: object, where: str) -> list[GraphNode]:
    items = reader.sequence(value, where)
    nodes: list[GraphNode] = []
    ids: set[str] = set()
    for index, item in enumerate(items or []):
        at = f"{where}[{index}]"
        data = reader.mapping(item, at)
        if data is None:
            continue
        node_id = reader.string(data.get("id"), f"{at}.id")
        kind = reader.string(data.get("kind"), f"{at}.kind")
        if node_id is None or kind is None:
            continue
        at = f"{where}[{index}] ({node_id})"
        if node_id in ids:
            reader.problem(at, f"the id {node_id!r} is used twice")
            continue
        ids.add(node_id)
        if kind != MAIN and (kind not in BY_NAME or kind == ir.ERROR):
            hint = ALIASES.get(kind) or did_you_mean(kind, [*BY_NAME, MAIN])
            reader.problem(
                f"{at}.kind",
                f"unknown node kind {kind!r}" + (f" (did you mean {hint!r}?)" if hint else ""),
            )
            continue
        name = None
        if data.get("name") is not None:
            name = reader.name(data["name"], f"{at}.name")
        if kind == "param" and name is None:
            reader.problem(at, "a param needs a name")
            continue
        width = 0
        value_: tuple[float, ...] = ()
        attr = ""
        if kind == "const":
            value_ = reader.numbers(data.get("value"), f"{at}.value", 1, 4) or ()
            width = len(value_)
        elif kind == "param":
            type_name = data.get("type")
            if not isinstance(type_name, str) or type_name not in WIDTHS:
                reader.problem(
                    f"{at}.type", f"a param type is float, vec2, vec3 or vec4, not {type_name!r}"
                )
                continue
            width = WIDTHS[str(type_name)]
            raw = data.get("default")
            value_ = (0.0,) * width
            if raw is not None:
                value_ = reader.numbers(raw, f"{at}.default", width, width) or value_
        elif kind == "texture":
            path = reader.string(data.get("file"), f"{at}.file")
            if path is not None and (not path or '"' in path or "\n" in path or "\r" in path):
                reader.problem(
                    f"{at}.file", "a file path cannot be empty or hold quotes or line ends"
                )
            attr = path or ""
        elif kind == "swizzle":
            components = reader.string(data.get("components"), f"{at}.components")
            if components is not None and not _COMPONENTS.match(components):
                reader.problem(
                    f"{at}.components",
                    f"{components!r} is not a swizzle (1 to 4 of r g b a, or of x y z w)",
                )
            attr = components or ""
        order = None
        if data.get("argument_order") is not None:
            raw_order = reader.sequence(data["argument_order"], f"{at}.argument_order") or []
            names = [reader.string(p, f"{at}.argument_order") for p in raw_order]
            order = tuple(p for p in names if p is not None)
            if kind in (*VECTORS, "swizzle", MAIN) or kind not in BY_NAME:
                reader.problem(f"{at}.argument_order", f"{kind} takes its inputs in order")
            else:
                ports = value_ports(kind)
                wrong = [p for p in order if p not in ports]
                if wrong or len(set(order)) != len(order):
                    reader.problem(
                        f"{at}.argument_order",
                        f"expected each of {', '.join(ports)} at most once",
                    )
        nodes.append(GraphNode(node_id, kind, width, name, (), 0, True, (), value_, attr, order))
    return nodes


def _read_edges(
    reader: _Reader, value: object, where: str, by_id: dict[str, GraphNode]
) -> list[Edge]:
    items = reader.sequence(value, where) or []
    edges: list[Edge] = []
    taken: set[tuple[str, str]] = set()
    for index, item in enumerate(items):
        at = f"{where}[{index}]"
        data = reader.mapping(item, at)
        if data is None:
            continue
        tail = reader.string(data.get("from"), f"{at}.from")
        head = reader.string(data.get("to"), f"{at}.to")
        tail_port = reader.string(data.get("from_port", VALUE), f"{at}.from_port")
        head_port = reader.string(data.get("to_port"), f"{at}.to_port")
        if None in (tail, head, tail_port, head_port):
            continue
        assert tail is not None and head is not None
        assert tail_port is not None and head_port is not None
        bad = False
        for end, node_id in (("from", tail), ("to", head)):
            if node_id not in by_id:
                hint = did_you_mean(node_id, list(by_id))
                reader.problem(
                    f"{at}.{end}",
                    f"no node has the id {node_id!r}"
                    + (f" (did you mean {hint!r}?)" if hint else ""),
                )
                bad = True
        if bad:
            continue
        if by_id[tail].kind == MAIN:
            reader.problem(f"{at}.from", "the main node has no outputs")
            continue
        if tail_port != VALUE and component_index(tail_port) < 0:
            reader.problem(
                f"{at}.from_port",
                f"{tail_port!r} is not an output port (value, r, g, b, a, or x, y, z, w)",
            )
            continue
        if (head, head_port) in taken:
            reader.problem(f"{at}", f"{head}:{head_port} is connected twice")
            continue
        taken.add((head, head_port))
        edges.append(Edge(tail, tail_port, head, head_port))
    return edges


def _read_bindings(
    reader: _Reader,
    value: object,
    where: str,
    nodes: list[GraphNode],
    by_id: dict[str, GraphNode],
) -> tuple[tuple[str, str], ...]:
    if value is None:
        return tuple((n.name, n.id) for n in nodes if n.name is not None and n.kind != "param")
    items = reader.sequence(value, where) or []
    out: list[tuple[str, str]] = []
    for index, item in enumerate(items):
        at = f"{where}[{index}]"
        data = reader.mapping(item, at)
        if data is None:
            continue
        name = reader.name(data.get("name"), f"{at}.name")
        node = reader.string(data.get("node"), f"{at}.node")
        if name is None or node is None:
            continue
        if node not in by_id or by_id[node].kind == MAIN:
            reader.problem(f"{at}.node", f"no node has the id {node!r}")
            continue
        out.append((name, node))
    bound = set(out)
    for node_ in nodes:
        if node_.name is not None and node_.kind != "param" and (node_.name, node_.id) not in bound:
            reader.problem(
                where,
                f"node {node_.id!r} is named {node_.name!r}, but no binding gives it that name",
            )
    return tuple(out)


def _check_outputs(
    reader: _Reader, value: object, where: str, edges: list[Edge], mains: list[GraphNode]
) -> None:
    items = reader.sequence(value, where)
    if items is None or not mains:
        return
    main = mains[0].id
    wanted = [(e.target_port, e.source, e.source_port) for e in edges if e.target == main]
    given = []
    for index, item in enumerate(items):
        data = reader.mapping(item, f"{where}[{index}]")
        if data is not None:
            given.append((data.get("field"), data.get("node"), data.get("port", VALUE)))
    if given != wanted:
        reader.problem(
            where,
            "does not agree with the edges into the main node "
            "(edit both, or leave `outputs` out: the edges decide)",
        )


# ---- graph -> .mat text ----


def number_text(value: float, atom: bool = False) -> str:
    """A non-negative number as .mat reads it back exactly; `atom`: safe before
    `.components` (`1.0.r`, never `1.r`, which lexes as `1.` `r`)."""
    if value == int(value) and abs(value) < 1e15:
        return f"{int(value)}.0" if atom else str(int(value))
    return repr(value)


def _number(value: float) -> ast.Expr:
    literal = ast.Number(number_text(abs(value)))
    if value < 0 or math.copysign(1.0, value) < 0:
        return ast.Call(ast.Ident("negate"), (ast.Argument(None, literal),), "-")
    return literal


def hex_colour(values: tuple[float, ...]) -> str | None:
    """`#rrggbb(aa)` when every component is exactly a byte / 255, as a colour reads."""
    if len(values) not in (3, 4):
        return None
    digits = []
    for value in values:
        byte = round(value * 255.0)
        if not 0 <= byte <= 255 or byte / 255.0 != value or math.copysign(1.0, value) < 0:
            return None
        digits.append(f"{byte:02x}")
    return "#" + "".join(digits)


def constant_expr(values: tuple[float, ...], colours: bool = True) -> ast.Expr:
    """A constant: a number, a #colour (a literal colour reads as one const node,
    as the original did), or a vector constructor of numbers."""
    if len(values) == 1:
        return _number(values[0])
    colour = hex_colour(values) if colours else None
    if colour is not None:
        return ast.HexColor(colour)
    parts = tuple(ast.Argument(None, _number(v)) for v in values)
    return ast.Call(ast.Ident(f"vec{len(values)}"), parts)


def _atom_safe(expr: ast.Expr) -> ast.Expr:
    """A base for `.components` that prints back as the same tokens."""
    if isinstance(expr, ast.Number) and not re.search(r"[.eE]", expr.text):
        return ast.Number(expr.text + ".0")
    return expr


def to_mat(graph: Graph) -> str:
    """Formatted .mat text of every material of the graph (GraphError if the
    graph cannot be written as text: a cycle, a missing input)."""
    return "\n".join(format_material(material_syntax(m)) for m in graph.materials)


def material_syntax(m: GraphMaterial) -> ast.Material:
    return _Writer(m).run()


class _Writer:
    def __init__(self, m: GraphMaterial) -> None:
        self.m = m
        self.by_id = {n.id: n for n in m.nodes}
        self.main = next(n for n in m.nodes if n.kind == MAIN)
        self.incoming: dict[str, dict[str, Edge]] = {}
        self.uses: dict[str, int] = {}
        for edge in m.edges:
            self.incoming.setdefault(edge.target, {})[edge.target_port] = edge
            self.uses[edge.source] = self.uses.get(edge.source, 0) + 1
        self.problems: list[str] = []
        self.primary: dict[str, str] = {}
        for node in m.nodes:
            if node.name is not None:
                self.primary[node.id] = node.name
        for name, node_id in m.bindings:
            self.primary.setdefault(node_id, name)
        taken = set(self.primary.values()) | {name for name, _ in m.bindings}
        self.fresh: list[str] = []  # nodes that need a made-up binding, in node order
        for node in m.nodes:
            if node.kind in (MAIN, "param") or node.id in self.primary:
                continue
            if self.uses.get(node.id, 0) != 1:
                stem, counter = node.kind, 1
                while f"{stem}_{counter}" in taken:
                    counter += 1
                taken.add(f"{stem}_{counter}")
                self.primary[node.id] = f"{stem}_{counter}"
                self.fresh.append(node.id)
        self.exprs: dict[str, ast.Expr] = {}

    def fail(self, node: GraphNode, message: str) -> None:
        self.problems.append(f"{self.m.name}: node {node.id!r} ({node.kind}): {message}")

    def run(self) -> ast.Material:
        for node_id in self._order():
            self.exprs[node_id] = self._expression(self.by_id[node_id])
        self._check_main()
        if self.problems:
            raise GraphError(self.problems)
        m = self.m
        statements: list[ast.Statement] = []
        if m.shading != DEFAULT_SHADING:
            statements.append(ast.Shading(ast.Ident(m.shading)))
        if m.blend != DEFAULT_BLEND:
            cutoff = (_number(m.cutoff if m.cutoff is not None else 0.5),)
            statements.append(
                ast.Blend(ast.Ident(m.blend), cutoff if m.blend == "masked" else None)
            )
        for node in m.nodes:
            if node.kind == "param":
                assert node.name is not None
                default = None
                if any(v != 0.0 or math.copysign(1.0, v) < 0 for v in node.value):
                    # A default is a value, not a node: #colours only where they read better.
                    whole = all(v == int(v) for v in node.value)
                    default = constant_expr(node.value, colours=not whole)
                statements.append(
                    ast.Param(ast.Ident(node.name), ast.Ident(TYPE_NAMES[node.width]), default)
                )
        for node_id in self.fresh:
            statements.append(ast.Binding(ast.Ident(self.primary[node_id]), self.exprs[node_id]))
        for name, node_id in m.bindings:
            if self.primary.get(node_id) == name and self.by_id[node_id].kind != "param":
                statements.append(ast.Binding(ast.Ident(name), self.exprs[node_id]))
            else:
                statements.append(
                    ast.Binding(ast.Ident(name), ast.Name(ast.Ident(self.primary[node_id])))
                )
        fields = [
            ast.Field(ast.Ident(edge.target_port), self._ref(edge))
            for edge in m.edges
            if edge.target == self.main.id
        ]
        statements.append(ast.Output(tuple(fields)))
        return ast.Material(ast.Ident(m.name), tuple(statements))

    def _check_main(self) -> None:
        model = SHADING_MODELS[self.m.shading]
        for port in self.incoming.get(self.main.id, {}):
            if model.field(port) is None:
                names = [f.name for f in model.fields]
                hint = did_you_mean(port, names)
                self.fail(
                    self.main,
                    f"{port!r} is not an output of shading {self.m.shading} "
                    f"({', '.join(names)})" + (f"; did you mean {hint!r}?" if hint else ""),
                )

    def _order(self) -> list[str]:
        """The nodes, arguments first (Kahn's algorithm, the listed order kept
        where the edges allow)."""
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
        if len(order) < len(nodes):
            stuck = sorted((i for i, c in waiting.items() if c > 0), key=position.__getitem__)
            raise GraphError(
                [
                    f"{self.m.name}: the edges make a cycle through {', '.join(map(repr, stuck))}: "
                    "a node cannot feed itself, directly or through others"
                ]
            )
        return order

    def _ref(self, edge: Edge) -> ast.Expr:
        source = self.by_id[edge.source]
        name = self.primary.get(source.id) if source.kind != "param" else source.name
        base: ast.Expr = ast.Name(ast.Ident(name)) if name else self.exprs[source.id]
        if edge.source_port == VALUE:
            return base
        return ast.Component(_atom_safe(base), ast.Ident(edge.source_port))

    def _expression(self, node: GraphNode) -> ast.Expr:
        inputs = self.incoming.get(node.id, {})
        if node.kind == "const":
            self._no_inputs(node, inputs)
            return constant_expr(node.value)
        if node.kind == "param":
            self._no_inputs(node, inputs)
            assert node.name is not None
            return ast.Name(ast.Ident(node.name))
        if node.kind == "texcoord":
            self._no_inputs(node, inputs)
            return ast.Call(ast.Ident("texcoord"), ())
        if node.kind == "swizzle":
            if set(inputs) != {SWIZZLE_IN}:
                self.fail(node, f"a swizzle reads one input, '{SWIZZLE_IN}'")
                return ast.Number("0")
            return ast.Component(_atom_safe(self._ref(inputs[SWIZZLE_IN])), ast.Ident(node.attr))
        if node.kind in VECTORS:
            return self._vector(node, inputs)
        return self._call(node, inputs)

    def _no_inputs(self, node: GraphNode, inputs: dict[str, Edge]) -> None:
        if inputs:
            self.fail(node, f"{node.kind} has no inputs (found {', '.join(sorted(inputs))})")

    def _vector(self, node: GraphNode, inputs: dict[str, Edge]) -> ast.Expr:
        size = int(node.kind[-1])
        wanted = RGBA[:size]
        ports = sorted(inputs, key=lambda p: RGBA.find(p[:1]) if p[:1] else 9)
        if "".join(ports) != wanted and not (len(ports) == 1 and ports[0] == wanted):
            self.fail(
                node,
                f"the inputs of {node.kind} are runs of {' '.join(wanted)} that fill it in order "
                f"(e.g. {wanted} alone, or {wanted[:-1]} and {wanted[-1]}); found "
                f"{', '.join(ports) or 'none'}",
            )
            return ast.Number("0")
        return ast.Call(
            ast.Ident(node.kind), tuple(ast.Argument(None, self._ref(inputs[p])) for p in ports)
        )

    def _call(self, node: GraphNode, inputs: dict[str, Edge]) -> ast.Expr:
        definition = BY_NAME[node.kind]
        ports = value_ports(node.kind)
        unknown = [p for p in inputs if p not in ports]
        if unknown:
            self.fail(
                node,
                f"{node.kind} has no input {unknown[0]!r} ({node.kind}({', '.join(ports)}))",
            )
            return ast.Number("0")
        defaults = {p.name: p.default for p in definition.ports}
        missing = [p for p in ports if p not in inputs and defaults[p] is None]
        if missing:
            self.fail(node, f"input {missing[0]!r} of {node.kind} is not connected")
            return ast.Number("0")
        written = list(node.argument_order or [p for p in ports if p in inputs])
        if set(written) != set(inputs):
            self.fail(node, "argument_order must list exactly the connected inputs")
            return ast.Number("0")
        everything = [p.name for p in definition.ports]  # with the path port
        args: list[ast.Argument] = []
        if node.kind == "texture":
            written = ["file", *written]
        positional = True
        for position, port in enumerate(written):
            if port == "file":
                value: ast.Expr = ast.String(node.attr)
            else:
                value = self._ref(inputs[port])
            positional = positional and position < len(everything) and everything[position] == port
            args.append(ast.Argument(None if positional else ast.Ident(port), value))
        if (
            definition.operator is not None
            and written == ports
            and all(a.name is None for a in args)
        ):
            return ast.Call(ast.Ident(node.kind), tuple(args), definition.operator)
        return ast.Call(ast.Ident(node.kind), tuple(args))
