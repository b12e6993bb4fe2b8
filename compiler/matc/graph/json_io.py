"""The graph as JSON (`matc graph --format json`) and back (`matc import`).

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

Custom nodes: a call is a node whose `kind` is the custom node's name
(`category` `custom`, `doc`, and `argument_order` always: `matc import` may
not know the node's ports, which live in an imported file); an edge from one
of its named outputs has that output as `from_port`. `definitions` holds the
file's own node definitions (`name`, `doc`, `ports` with `name`, `type` and
`default`, `result` or `outputs`, and the `body`: one statement per string, as
fmt writes it) and `imports` the file's import paths as written; `matc import`
reads both back. What a call holds inside is drawn (`--expand`) but not
written: the definitions say it.

`from_json` checks the document's structure only: the types of fields, the
keys a graph needs, that ids and ports referred to exist and each input is
connected once, names and file paths that `.mat` text can spell. What the
graph means (node kinds, ports and arity, types, cycles, shading fields) is
the ordinary analysis's to judge: `matc import` resolves and checks the syntax
tree matc.graph.to_mat builds, located in the JSON by `json_spans`.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from matc import ir
from matc.graph.model import (
    IN_ORDER,
    MAIN,
    RGBA,
    SWIZZLE_IN,
    VALUE,
    VECTORS,
    DefinitionPort,
    Edge,
    Graph,
    GraphDefinition,
    GraphEnvironment,
    GraphError,
    GraphMaterial,
    GraphNode,
    JsonPath,
    Problem,
    component_index,
    vector_order,
)
from matc.ir.nodes import BY_NAME
from matc.ir.shading import DEFAULT_BLEND, DEFAULT_SHADING
from matc.ir.texture import decode, options_data, options_from_data
from matc.ir.types import TYPE_NAMES, WIDTHS
from matc.syntax.parser import keywords
from matc.syntax.source import Span

FORMAT = "matc-graph"
VERSION = 1
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


# ---- graph -> JSON ----


def _type(width: int) -> str | None:
    return TYPE_NAMES.get(width)


def node_json(node: GraphNode) -> dict[str, object]:
    data: dict[str, object] = {"id": node.id, "kind": node.kind}
    if node.kind == MAIN:
        data["category"] = MAIN
    elif node.custom:
        data["category"] = "custom"
        if node.doc:
            data["doc"] = node.doc
        if not node.named_outputs:
            data["type"] = _type(node.width)
    else:
        data["category"] = BY_NAME[node.kind].category.value
        if BY_NAME[node.kind].operator is not None:
            data["operator"] = BY_NAME[node.kind].operator
        data["type"] = _type(node.width)
    if node.name is not None:
        data["name"] = node.name
    if node.aliases:
        data["aliases"] = list(node.aliases)
    if node.kind == ir.CONST:
        data["value"] = list(node.value)
    if node.kind == ir.PARAM:
        data["uniform"] = True
        data["default"] = list(node.value)
    if node.kind == ir.TEXTURE:
        data["file"] = node.attr
        if node.value:  # its options (T: matc.ir.texture), only where written
            data["options"] = options_data(decode(node.value))
    if node.kind == ir.SWIZZLE:
        data["components"] = node.attr
    if node.argument_order is not None:
        data["argument_order"] = list(node.argument_order)
    data["line"] = node.line
    data["live"] = node.live
    if not node.in_scene:  # only drawn for a scene (material "scene"): graphs read as before
        data["in_scene"] = False
    inputs = []
    for port in node.inputs:
        entry: dict[str, object] = {"port": port.name, "type": _type(port.width)}
        if port.default is not None and not port.arriving:
            entry["default"] = port.default if isinstance(port.default, str) else list(port.default)
        if node.kind == MAIN:
            entry["live"] = port.live
            if not port.in_scene:
                entry["in_scene"] = False
        inputs.append(entry)
    data["inputs"] = inputs
    if node.named_outputs:
        outputs = [{"port": p, "type": _type(node.output_width(p))} for p in node.outputs]
    else:  # the width written out: the loop over every node's ports
        outputs = [
            {"port": p, "type": _type(node.width if p == VALUE else 1)} for p in node.outputs
        ]
    data["outputs"] = outputs
    return data


def definition_json(definition: GraphDefinition) -> dict[str, object]:
    data: dict[str, object] = {"name": definition.name, "line": definition.line}
    if definition.doc:
        data["doc"] = definition.doc
    ports = []
    for port in definition.ports:
        entry: dict[str, object] = {"name": port.name, "type": port.type}
        if port.default is not None:
            entry["default"] = port.default
        ports.append(entry)
    data["ports"] = ports
    if definition.result is not None:
        data["result"] = definition.result
    else:
        data["outputs"] = [{"name": name, "type": type_} for name, type_ in definition.outputs]
    data["body"] = list(definition.body)
    return data


def _settings_json(m: GraphMaterial) -> dict[str, object]:
    settings: dict[str, object] = {"shading": m.shading, "blend": m.blend, "cutoff": m.cutoff}
    if m.options:  # only where set: graphs without them read as before
        settings["options"] = list(m.options)
    return settings


def environment_json(environment: GraphEnvironment) -> dict[str, object]:
    return {
        "source": environment.source,
        "fields": [
            {"name": name, "value": value, "dynamic": dynamic}
            for name, value, dynamic in environment.fields
        ],
    }


def material_json(m: GraphMaterial) -> dict[str, object]:
    main = m.main_id
    scene: dict[str, object] = {"scene": m.scene} if m.scene else {}  # what in_scene is for
    if m.environment is not None:  # the scene's, lighting the main node (import ignores it)
        scene["environment"] = environment_json(m.environment)
    return {
        "name": m.name,
        "line": m.line,
        **scene,
        "settings": _settings_json(m),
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
    if graph.imports:
        data["imports"] = list(graph.imports)
    if graph.definitions:
        data["definitions"] = [definition_json(d) for d in graph.definitions]
    data["materials"] = [material_json(m) for m in graph.materials]
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


# ---- JSON -> graph: the structure ----


@dataclass
class _Reader:
    keywords: frozenset[str]
    problems: list[Problem] = field(default_factory=list)

    def problem(self, where: JsonPath, message: str) -> None:
        self.problems.append(Problem(where, message))

    # The readers take the container's path and the key apart: the path of the
    # value is only built for a problem (a graph has thousands of fields).
    def _problem(self, at: JsonPath, key: str | int | None, message: str) -> None:
        self.problem(at if key is None else (*at, key), message)

    def mapping(
        self, value: object, at: JsonPath, key: str | int | None = None
    ) -> dict[str, object] | None:
        if isinstance(value, dict):
            return value
        self._problem(at, key, f"expected an object, found {_json_kind(value)}")
        return None

    def sequence(
        self, value: object, at: JsonPath, key: str | int | None = None
    ) -> list[object] | None:
        if isinstance(value, list):
            return value
        self._problem(at, key, f"expected a list, found {_json_kind(value)}")
        return None

    def string(self, value: object, at: JsonPath, key: str | int | None = None) -> str | None:
        if isinstance(value, str):
            return value
        self._problem(at, key, f"expected a string, found {_json_kind(value)}")
        return None

    def name(self, value: object, at: JsonPath, key: str | int | None = None) -> str | None:
        """A name `.mat` text can spell: letters, digits, _, and not a keyword."""
        text = self.string(value, at, key)
        if text is None:
            return None
        if not _IDENT.match(text) or text in self.keywords:
            why = "a keyword" if text in self.keywords else "not a name (letters, digits, _)"
            self._problem(at, key, f"{text!r} is {why}")
            return None
        return text

    def number(self, value: object, at: JsonPath, key: str | int | None = None) -> float | None:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self._problem(at, key, f"expected a number, found {_json_kind(value)}")
            return None
        number = float(value)
        if not math.isfinite(number):  # Python's JSON reads NaN and Infinity
            self._problem(at, key, "expected a finite number")
            return None
        return number

    def numbers(
        self, value: object, at: JsonPath, key: str | int | None = None
    ) -> tuple[float, ...] | None:
        """1 to 4 numbers: a value of one of the language's types."""
        items = self.sequence(value, at, key)
        if items is None:
            return None
        if not 1 <= len(items) <= 4:
            self._problem(at, key, f"expected 1 to 4 numbers, found {len(items)}")
            return None
        where = at if key is None else (*at, key)
        out = [self.number(item, where, i) for i, item in enumerate(items)]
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


def _load(text: str) -> object:
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        problem = Problem((), f"invalid JSON: {error.msg}")
        raise GraphError([problem], (error.lineno, error.colno)) from None
    except RecursionError:
        raise GraphError([Problem((), "invalid JSON: nested too deeply")]) from None


def from_json(text: str) -> Graph:
    """The graph a JSON text describes; GraphError lists every structural problem."""
    reader = _Reader(keywords())
    top = reader.mapping(_load(text), ())
    if top is None:
        raise GraphError(reader.problems)
    if top.get("format", FORMAT) != FORMAT:
        reader.problem(("format",), f"expected {FORMAT!r}, found {top.get('format')!r}")
    version = top.get("version", VERSION)
    if version != VERSION:
        reader.problem(("version",), f"this matc reads version {VERSION}, found {version!r}")
    materials = reader.sequence(top.get("materials"), ("materials",))
    if materials is not None and not materials:
        reader.problem(("materials",), "the graph has no material")
    out = [_read_material(reader, item, ("materials", i)) for i, item in enumerate(materials or [])]
    imports = _read_imports(reader, top.get("imports", []))
    items = reader.sequence(top.get("definitions", []), ("definitions",)) or []
    defined = [_read_definition(reader, item, ("definitions", i)) for i, item in enumerate(items)]
    if reader.problems:
        raise GraphError(reader.problems)
    source = top.get("source", "")
    return Graph(
        source if isinstance(source, str) else "",
        tuple(m for m in out if m),
        tuple(d for d in defined if d),
        imports,
    )


def _read_imports(reader: _Reader, value: object) -> tuple[str, ...]:
    out = []
    for index, item in enumerate(reader.sequence(value, ("imports",)) or []):
        path = reader.string(item, ("imports",), index)
        if path is not None and (not path or '"' in path or "\n" in path or "\r" in path):
            reader.problem(("imports", index), "an import path cannot be empty or hold quotes")
        elif path is not None:
            out.append(path)
    return tuple(out)


def _read_definition(reader: _Reader, item: object, at: JsonPath) -> GraphDefinition | None:
    """A node definition's fields; the parser and resolve judge its text."""
    data = reader.mapping(item, at)
    if data is None:
        return None
    before = len(reader.problems)
    name = reader.name(data.get("name"), at, "name")
    doc = reader.string(data.get("doc", ""), at, "doc") or ""
    ports = [
        _read_port(reader, p, (*at, "ports", i))
        for i, p in enumerate(reader.sequence(data.get("ports", []), at, "ports") or [])
    ]
    result = None if data.get("result") is None else reader.string(data["result"], at, "result")
    outputs = []
    for i, o in enumerate(reader.sequence(data.get("outputs", []), at, "outputs") or []):
        where = (*at, "outputs", i)
        entry = reader.mapping(o, where) or {}
        out_name = reader.name(entry.get("name"), where, "name")
        out_type = reader.string(entry.get("type"), where, "type")
        if out_name is not None and out_type is not None:
            outputs.append((out_name, out_type))
    if (result is None) == (not outputs):
        reader.problem(at, "a definition has a `result` type or a list of `outputs`")
    body = [
        reader.string(b, (*at, "body"), i)
        for i, b in enumerate(reader.sequence(data.get("body"), at, "body") or [])
    ]
    if len(reader.problems) > before or name is None:
        return None
    return GraphDefinition(
        name,
        tuple(p for p in ports if p is not None),
        result,
        tuple(outputs),
        tuple(b for b in body if b is not None),
        doc,
    )


def _read_port(reader: _Reader, item: object, at: JsonPath) -> DefinitionPort | None:
    data = reader.mapping(item, at)
    if data is None:
        return None
    name = reader.name(data.get("name"), at, "name")
    type_ = reader.string(data.get("type"), at, "type")
    default = None if data.get("default") is None else reader.string(data["default"], at, "default")
    if name is None or type_ is None:
        return None
    return DefinitionPort(name, type_, default)


def _read_material(reader: _Reader, item: object, where: JsonPath) -> GraphMaterial | None:
    data = reader.mapping(item, where)
    if data is None:
        return None
    before = len(reader.problems)
    name = reader.name(data.get("name"), where, "name")
    settings = data.get("settings", {})
    shading, blend, cutoff = _read_settings(reader, settings, (*where, "settings"))
    options = _read_options(reader, settings, (*where, "settings"))
    nodes = _read_nodes(reader, data.get("nodes"), (*where, "nodes"))
    by_id = {node.id: node for node in nodes}
    edges = _read_edges(reader, data.get("edges"), (*where, "edges"), by_id)
    bindings = _read_bindings(reader, data.get("bindings"), (*where, "bindings"), nodes, by_id)
    mains = [n for n in nodes if n.kind == MAIN]
    if len(mains) > 1:
        reader.problem((*where, "nodes"), "more than one main node (kind 'output')")
    if "outputs" in data:
        _check_outputs(reader, data["outputs"], (*where, "outputs"), edges, mains)
    _check_inputs(reader, (*where, "nodes"), nodes, edges)
    if len(reader.problems) > before or name is None:
        return None
    if not mains:  # no fields bound: every field takes its default
        nodes.append(GraphNode(f"{name}.{MAIN}", MAIN, 0))
    return GraphMaterial(
        name, shading, blend, cutoff, tuple(nodes), tuple(edges), bindings, options=options
    )


def _read_settings(
    reader: _Reader, value: object, where: JsonPath
) -> tuple[str, str, float | None]:
    """Shading, blend and cutoff as written (resolve judges the names)."""
    settings = reader.mapping(value, where) or {}
    shading = reader.string(settings.get("shading", DEFAULT_SHADING), where, "shading")
    blend = reader.string(settings.get("blend", DEFAULT_BLEND), where, "blend")
    raw = settings.get("cutoff")
    cutoff = None if raw is None else reader.number(raw, where, "cutoff")
    return shading or DEFAULT_SHADING, blend or DEFAULT_BLEND, cutoff


def _read_options(reader: _Reader, settings: object, where: JsonPath) -> tuple[str, ...]:
    """The shading's options as written (resolve judges the names)."""
    if not isinstance(settings, dict) or "options" not in settings:
        return ()
    items = reader.sequence(settings["options"], (*where, "options")) or []
    names = [reader.string(item, (*where, "options"), i) for i, item in enumerate(items)]
    return tuple(n for n in names if n)


def _read_nodes(reader: _Reader, value: object, where: JsonPath) -> list[GraphNode]:
    nodes: list[GraphNode] = []
    ids: set[str] = set()
    for index, item in enumerate(reader.sequence(value, where) or []):
        node = _read_node(reader, item, (*where, index))
        if node is None:
            continue
        if node.id in ids:
            reader.problem((*where, index, "id"), f"the id {node.id!r} is used twice")
            continue
        ids.add(node.id)
        nodes.append(node)
    return nodes


def _read_node(reader: _Reader, item: object, at: JsonPath) -> GraphNode | None:
    data = reader.mapping(item, at)
    if data is None:
        return None
    node_id = reader.string(data.get("id"), at, "id")
    kind = reader.string(data.get("kind"), at, "kind")
    name = None if data.get("name") is None else reader.name(data["name"], at, "name")
    if node_id is None or kind is None:
        return None
    if kind == ir.PARAM and data.get("name") is None:
        reader.problem(at, "a param needs a name")
    width, value, attr, type_text = _KIND_FIELDS.get(kind, _no_fields)(reader, data, at)
    order = _read_order(reader, data, at, kind)
    return GraphNode(
        node_id, kind, width, name, (), 0, True, (), value, attr, order, type_text=type_text
    )


_Fields = tuple[int, tuple[float, ...], str, str]  # width, value, attr, type as written


def _no_fields(reader: _Reader, data: dict[str, object], at: JsonPath) -> _Fields:
    return 0, (), "", ""


def _const_fields(reader: _Reader, data: dict[str, object], at: JsonPath) -> _Fields:
    value = reader.numbers(data.get("value"), at, "value") or ()
    return len(value), value, "", ""


def _param_fields(reader: _Reader, data: dict[str, object], at: JsonPath) -> _Fields:
    type_text = reader.string(data.get("type"), at, "type") or ""
    raw = data.get("default")
    default = () if raw is None else reader.numbers(raw, at, "default") or ()
    return WIDTHS.get(type_text, 0), default, "", type_text


def _texture_fields(reader: _Reader, data: dict[str, object], at: JsonPath) -> _Fields:
    path = reader.string(data.get("file"), at, "file")
    if path is not None and (not path or '"' in path or "\n" in path or "\r" in path):
        reader.problem((*at, "file"), "a file path cannot be empty or hold quotes or line ends")
    options = options_from_data(data.get("options", {}))  # T's texture options
    if isinstance(options, str):
        reader.problem((*at, "options"), options)
        return 0, (), path or "", ""
    return 0, options.encode(), path or "", ""


def _swizzle_fields(reader: _Reader, data: dict[str, object], at: JsonPath) -> _Fields:
    components = reader.string(data.get("components"), at, "components")
    if components is not None and not components.isalpha():
        reader.problem((*at, "components"), f"{components!r} is not a swizzle (letters)")
    return 0, (), components or "", ""


_KIND_FIELDS: dict[str, Callable[[_Reader, dict[str, object], JsonPath], _Fields]] = {
    ir.CONST: _const_fields,
    ir.PARAM: _param_fields,
    ir.TEXTURE: _texture_fields,
    ir.SWIZZLE: _swizzle_fields,
}


def _read_order(
    reader: _Reader, data: dict[str, object], at: JsonPath, kind: str
) -> tuple[str, ...] | None:
    if data.get("argument_order") is None:
        return None
    where = (*at, "argument_order")
    items = reader.sequence(data["argument_order"], where) or []
    names = [reader.string(p, where, i) for i, p in enumerate(items)]
    if kind in IN_ORDER:
        reader.problem(where, f"{kind} takes its inputs in order")
    return tuple(p for p in names if p is not None)


def _read_edges(
    reader: _Reader, value: object, where: JsonPath, by_id: dict[str, GraphNode]
) -> list[Edge]:
    edges: list[Edge] = []
    taken: set[tuple[str, str]] = set()
    for index, item in enumerate(reader.sequence(value, where) or []):
        edge = _read_edge(reader, item, (*where, index), by_id)
        if edge is None:
            continue
        if (edge.target, edge.target_port) in taken:
            reader.problem((*where, index), f"{edge.target}:{edge.target_port} is connected twice")
            continue
        taken.add((edge.target, edge.target_port))
        edges.append(edge)
    return edges


def _read_edge(
    reader: _Reader, item: object, at: JsonPath, by_id: dict[str, GraphNode]
) -> Edge | None:
    data = reader.mapping(item, at)
    if data is None:
        return None
    tail = reader.string(data.get("from"), at, "from")
    head = reader.string(data.get("to"), at, "to")
    tail_port = reader.string(data.get("from_port", VALUE), at, "from_port")
    head_port = reader.string(data.get("to_port"), at, "to_port")
    if tail is None or head is None or tail_port is None or head_port is None:
        return None
    before = len(reader.problems)
    for end, node_id in (("from", tail), ("to", head)):
        if node_id not in by_id:
            reader.problem((*at, end), f"no node has the id {node_id!r}")
    if tail in by_id and by_id[tail].kind == MAIN:
        reader.problem((*at, "from"), "the main node has no outputs")
    custom = tail in by_id and by_id[tail].kind not in BY_NAME and by_id[tail].kind != MAIN
    named = custom and _IDENT.match(tail_port) is not None  # a named output: resolve judges it
    if tail_port != VALUE and component_index(tail_port) < 0 and not named:
        reader.problem(
            (*at, "from_port"),
            f"{tail_port!r} is not an output port (value, r, g, b, a, or x, y, z, w)",
        )
    return Edge(tail, tail_port, head, head_port) if len(reader.problems) == before else None


def _read_bindings(
    reader: _Reader,
    value: object,
    where: JsonPath,
    nodes: list[GraphNode],
    by_id: dict[str, GraphNode],
) -> tuple[tuple[str, str], ...]:
    if value is None:
        return tuple((n.name, n.id) for n in nodes if n.name is not None and n.kind != ir.PARAM)
    out: list[tuple[str, str]] = []
    for index, item in enumerate(reader.sequence(value, where) or []):
        at = (*where, index)
        data = reader.mapping(item, at)
        if data is None:
            continue
        name = reader.name(data.get("name"), at, "name")
        node = reader.string(data.get("node"), at, "node")
        if name is None or node is None:
            continue
        if node not in by_id or by_id[node].kind == MAIN:
            reader.problem((*at, "node"), f"no node has the id {node!r}")
            continue
        out.append((name, node))
    bound = set(out)
    for node_ in nodes:
        if (
            node_.name is not None
            and node_.kind != ir.PARAM
            and (node_.name, node_.id) not in bound
        ):
            reader.problem(
                where,
                f"node {node_.id!r} is named {node_.name!r}, but no binding gives it that name",
            )
    return tuple(out)


def _check_outputs(
    reader: _Reader, value: object, where: JsonPath, edges: list[Edge], mains: list[GraphNode]
) -> None:
    items = reader.sequence(value, where)
    if items is None or not mains:
        return
    main = mains[0].id
    wanted = [(e.target_port, e.source, e.source_port) for e in edges if e.target == main]
    given = []
    for index, item in enumerate(items):
        data = reader.mapping(item, where, index)
        if data is not None:
            given.append((data.get("field"), data.get("node"), data.get("port", VALUE)))
    if given != wanted:
        reader.problem(
            where,
            "does not agree with the edges into the main node "
            "(edit both, or leave `outputs` out: the edges decide)",
        )


def _check_inputs(
    reader: _Reader, where: JsonPath, nodes: list[GraphNode], edges: list[Edge]
) -> None:
    """The inputs of the graph's own kinds (a const has none, a swizzle reads
    `in`, a vector's ports are runs of its components) and `argument_order`."""
    checked = {n.id for n in nodes if n.kind in _OWN_INPUTS or n.argument_order is not None}
    incoming: dict[str, list[str]] = {}
    for edge in edges:
        if edge.target in checked:
            incoming.setdefault(edge.target, []).append(edge.target_port)
    for index, node in enumerate(nodes):
        if node.id in checked:
            problem = _inputs_problem(node, incoming.get(node.id, []))
            if problem is not None:
                reader.problem((*where, index), problem)


_OWN_INPUTS = frozenset({ir.CONST, ir.PARAM, ir.SWIZZLE, *VECTORS})


def _inputs_problem(node: GraphNode, ports: list[str]) -> str | None:
    if node.kind in (ir.CONST, ir.PARAM) and ports:
        return f"{node.kind} has no inputs (found {', '.join(sorted(ports))})"
    if node.kind == ir.SWIZZLE and ports != [SWIZZLE_IN]:
        return f"a swizzle reads one input, '{SWIZZLE_IN}'"
    if node.kind in VECTORS:
        wanted = RGBA[: int(node.kind[-1])]
        if "".join(vector_order(ports)) != wanted:
            return (
                f"the inputs of {node.kind} are runs of {' '.join(wanted)} that fill it in "
                f"order (e.g. {wanted} alone, or {wanted[:-1]} and {wanted[-1]}); found "
                f"{', '.join(ports) or 'none'}"
            )
    if node.argument_order is not None and sorted(node.argument_order) != sorted(ports):
        return "argument_order must list each connected input once"
    return None


# ---- where each value is in the JSON text ----

_TOKEN = re.compile(
    r'[ \t\n\r]*(?:("(?:[^"\\]|\\.)*")|([{\[])|([}\]])|([,:])|([^ \t\n\r,:{}\[\]"]+))', re.S
)


def json_spans(text: str) -> dict[JsonPath, Span]:
    """The span of every value of a JSON text (that json.loads took), by path:
    what a diagnostic about the graph points at. Iterative, for any depth."""
    spans: dict[JsonPath, Span] = {}
    stack: list[tuple[JsonPath, int, bool]] = []  # (path, start, is an object)
    keys: list[str | int] = []  # per open container: the next key or index
    expect_key = False
    for match in _TOKEN.finditer(text):
        string, opening, closing, punctuation, scalar = match.groups()
        start, end = match.start(match.lastindex or 0), match.end()
        if punctuation == ",":
            if stack[-1][2]:
                expect_key = True
            else:
                keys[-1] = int(keys[-1]) + 1
            continue
        if punctuation == ":":
            continue
        if string is not None and expect_key:
            keys[-1] = json.loads(string) if "\\" in string else string[1:-1]
            expect_key = False
            continue
        if closing is not None:
            path, opened, _ = stack.pop()
            keys.pop()
            spans[path] = Span(opened, end)
            expect_key = False  # `{}` closes still expecting one
            continue
        path = (*stack[-1][0], keys[-1]) if stack else ()
        if opening is not None:
            stack.append((path, start, opening == "{"))
            keys.append(0)
            expect_key = opening == "{"
            continue
        spans[path] = Span(start, end)
    return spans
