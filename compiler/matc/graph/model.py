"""The node graph of a material: the editor's view of the checked IR.

`matc.graph.build` makes it from the IR, `matc.graph.json_io` writes and reads
it as JSON, `matc.graph.to_mat` turns it into a syntax tree (and so `.mat`
text) and `matc.graph.dot` draws it. What the graph holds:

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
  through an absorbed operand); drawn for a scene (`matc graph --scene S`),
  `in_scene` whether it is in that scene's shader too (matc.specialise: the
  same walk, after the fields the scene cannot use are removed).

Custom nodes: a call is one node (`custom`), titled with the custom node's
name, its inputs the node's ports and its outputs its result (`value` and the
components) or its named outputs. What a call holds inside is a `GraphCall`:
its boundary points (a `PORT` point per port, a `RESULT` point per output),
the body's nodes and the calls nested in it, and the edges between them; the
diagram draws it as a cluster on request. The file's own node definitions and
its imports travel with the graph (`GraphDefinition`, `Graph.imports`), so
`matc import` writes them back.

Node ids are derived from binding names: `Material.name` for a binding or a
param, `Material.output` for the main node, and `Material.owner.kind_k` for an
anonymous node (its owner is the binding or `output.field` whose expression it
was written in, k counts that kind in it), so ids stay put when other
bindings are edited. Inside a call the prefix is the call's id and a slash
(`Material.t/tinted`, `Material.t/out.multiply_1`); its points are
`CALL/in.PORT` and `CALL/out` (`CALL/out.NAME` for a named output).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from matc import ir
from matc.ir.nodes import BY_NAME, PortKind

MAIN = "output"  # the main node's kind; a keyword, so no binding can take its name
VALUE = "value"  # a node's whole value, as an output port
RGBA = "rgba"
XYZW = "xyzw"
SWIZZLE_IN = "in"
# A call's boundary points: kinds no custom node can be called (not names).
PORT = "port:in"
RESULT = "port:out"
BOUNDARY = frozenset({PORT, RESULT})
VECTORS = ir.VECTORS
# Kinds that are the graph's own, not calls of the node library: they have no
# argument list to reorder (a vector's ports are runs of its components).
IN_ORDER = frozenset({MAIN, ir.CONST, ir.PARAM, ir.SWIZZLE, *VECTORS})


@dataclass(frozen=True)
class InPort:
    name: str
    width: int  # the type the port takes (0: as wide as what arrives)
    arriving: int = 0  # the width of what is connected (0: nothing)
    default: tuple[float, ...] | str | None = None  # what it reads unconnected
    live: bool = True  # main node: whether the field changes the output
    in_scene: bool = True  # main node, drawn for a scene: whether the scene's shaders read it


@dataclass(frozen=True)
class GraphNode:
    id: str
    kind: str  # a node of matc.ir.nodes, or "output" for the main node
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
    type_text: str = ""  # param, read from JSON: its type as written (resolve judges it)
    custom: bool = False  # a call of a custom node (`kind` is its name)
    named_outputs: tuple[tuple[str, int], ...] = ()  # a custom node's outputs and widths
    doc: str = ""  # a call: the custom node's `///` documentation
    file: str = ""  # the file `line` is in, when not the graph's own (a body imported)
    # Drawn for a scene (GraphMaterial.scene): False where the material's shader
    # keeps the node but the scene's does not (matc.specialise)
    in_scene: bool = True

    @property
    def outputs(self) -> tuple[str, ...]:
        if self.kind == MAIN:
            return ()
        if self.named_outputs:
            return tuple(name for name, _ in self.named_outputs)
        return (VALUE, *RGBA[: self.width]) if self.width > 1 else (VALUE,)

    def output_width(self, port: str) -> int:
        """The width an output port carries."""
        if self.named_outputs:
            return dict(self.named_outputs).get(port, 0)
        return self.width if port == VALUE else 1

    @property
    def title(self) -> str:
        if self.kind == RESULT and self.name is None:
            return "result"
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
class GraphCall:
    """What one call of a custom node holds: drawn as a cluster when expanded."""

    id: str  # the call node's id
    node: str  # the custom node's name
    parent: str  # the call whose inside holds this one ("": the material)
    nodes: tuple[GraphNode, ...]  # its boundary points, body nodes and nested calls
    edges: tuple[Edge, ...]


def port_point(call: str, port: str) -> str:
    """The id of a call's boundary point for one of its ports."""
    return f"{call}/in.{port}"


def result_point(call: str, output: str) -> str:
    """The id of a call's boundary point for its result ("") or a named output."""
    return f"{call}/out.{output}" if output else f"{call}/out"


@dataclass(frozen=True)
class GraphEnvironment:
    """A scene's environment, drawn for a scene (`matc graph --scene S`) whose
    plan lights the pbr main node with it (ScenePlan.environment): an input of
    the main node. Not part of the graph's structure: `matc import` ignores it."""

    source: str  # "studio", or the file as the scene writes it
    fields: tuple[tuple[str, float, bool], ...]  # (name, value, dynamic), the table's order

    def id(self, material: str) -> str:
        """Its node's id: `/` is in no material's node id (`M.name`, `M.call/name`)."""
        return f"{material}/environment"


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
    calls: tuple[GraphCall, ...] = ()  # what each call holds (not in JSON)
    options: tuple[str, ...] = ()  # the shading's options (pbr's output stage), as written
    scene: str = ""  # the scene the nodes' in_scene flags are for ("": none)
    environment: GraphEnvironment | None = None  # the scene's, where it lights this material

    @property
    def main_id(self) -> str:
        return f"{self.name}.{MAIN}"


@dataclass(frozen=True)
class DefinitionPort:
    name: str
    type: str  # as written: float ... vec4, or any
    default: str | None = None  # the default's expression, as fmt writes it


@dataclass(frozen=True)
class GraphDefinition:
    """A custom node the file defines: its signature and its body as fmt
    writes it (one text per statement), what `matc import` writes back."""

    name: str
    ports: tuple[DefinitionPort, ...]
    result: str | None  # its type; None: named outputs
    outputs: tuple[tuple[str, str], ...]  # each named output and its type
    body: tuple[str, ...]
    doc: str = ""
    line: int = 0


@dataclass(frozen=True)
class Graph:
    source: str  # the .mat file, as the reader should find it
    materials: tuple[GraphMaterial, ...]
    definitions: tuple[GraphDefinition, ...] = ()
    imports: tuple[str, ...] = ()  # the file's import paths, as written


class GraphError(Exception):
    """What is wrong with the structure of a JSON graph: each problem with where
    it is (the path of keys and indices into the JSON document)."""

    def __init__(self, problems: list[Problem], line_col: tuple[int, int] | None = None) -> None:
        super().__init__("\n".join(map(str, problems)))
        self.problems = problems
        self.line_col = line_col  # for invalid JSON: where the parser stopped


JsonPath = tuple[str | int, ...]


@dataclass(frozen=True)
class Problem:
    where: JsonPath
    message: str

    def __str__(self) -> str:
        return f"{path_text(self.where)}: {self.message}" if self.where else self.message


def path_text(path: JsonPath) -> str:
    """`materials[0].nodes[3].kind`: how messages name a place in the JSON."""
    out = ""
    for key in path:
        out += f"[{key}]" if isinstance(key, int) else (f".{key}" if out else key)
    return out


def component_index(port: str) -> int:
    """0-3 for a component port (r/x .. a/w); -1 for the value."""
    if port in RGBA:
        return RGBA.index(port)
    if port in XYZW:
        return XYZW.index(port)
    return -1


def vector_order(ports: Iterable[str]) -> list[str]:
    """A vector's input ports in component order (each is a run: `rg`, `b`)."""
    return sorted(ports, key=lambda p: RGBA.find(p[:1]) if p[:1] else 9)


def value_ports(kind: str) -> list[str]:
    return [p.name for p in BY_NAME[kind].ports if p.kind is not PortKind.PATH]
