"""What matc import's node writer (materialx_import_nodes) works on and
writes: the document's regions (a nodegraph, or the top level) and the state
one document's blocks share (`Context`), then the `.mat` text of MaterialX's
names, values, file names, calls and conversions.

    safe_name("my-node")  ->  "my_node"
    value_text("color3", "1, 0, 0")  ->  "#ff0000"
    call_text(remap, {"x": "u", "from_min": "0", "from_max": "0.5"})  ->  "remap(u, 0, 0.5)"
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from matc.interop.library import Signature
from matc.interop.materialx_import_defs import NodeDef
from matc.interop.materialx_import_xml import Element
from matc.interop.materialx_names import WIDTHS
from matc.ir.nodes import BY_NAME
from matc.syntax.printer import expression
from matc.syntax.unparse import constant

NUMBERS = {"integer": {}, "boolean": {"true": "1", "false": "0"}}  # values read as numbers
# Elements of a nodegraph (or the document) that are not nodes.
NOT_NODES = frozenset({"nodedef", "nodegraph", "implementation", "input", "output", "backdrop"})
Key = tuple[str, str]  # (region: a nodegraph's name, "" for the document; node name)
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
SWIZZLE = re.compile(r"[rgba]{1,4}|[xyzw]{1,4}")


@dataclass
class Region:
    """A nodegraph (or the document's top level): its nodes, outputs and interface."""

    name: str
    element: Element
    nodes: dict[str, Element] = field(default_factory=dict)
    outputs: dict[str, Element] = field(default_factory=dict)
    interface: dict[str, Element] = field(default_factory=dict)


@dataclass(frozen=True)
class Custom:
    """A custom node a MaterialX node calls: its `.mat` name and definition."""

    name: str
    definition: NodeDef


Report = Callable[[str, Element, str], None]  # (code, element, message)


class Context:
    """What every block of one document shares: the regions, the definitions
    (the document's and MaterialX's), the language's signatures, the imports
    taken and the report function."""

    def __init__(
        self,
        regions: dict[str, Region],
        library: dict[str, list[NodeDef]],
        signatures: dict[str, Signature],
        customs: Callable[[Element], Custom | None],
        report: Report,
        relocate: Callable[[str], str],
        graphs: dict[str, Element],
    ) -> None:
        self.relocate = relocate  # a file name as the document means it -> as the .mat must
        self.regions = regions
        self.library = library
        self.graphs = graphs  # MaterialX's nodegraph implementations, by nodedef
        self.signatures = signatures
        self.customs = customs
        self._report = report
        self.anchor: Element | None = None  # the document's node a library graph stands in
        self.imports: set[str] = set()

    def report(self, code: str, element: Element, message: str) -> None:
        """A diagnostic at `element`, or, for an element of MaterialX's own
        graphs, at the document's node being written through it."""
        if element.span.start < 0 and self.anchor is not None:
            element = self.anchor
        self._report(code, element, message)


def safe_name(name: str, keywords: frozenset[str]) -> str:
    """A MaterialX name as a `.mat` name: other characters become `_`."""
    text = re.sub(r"[^A-Za-z0-9_]", "_", name) or "n"
    text = "n_" + text if text[0].isdigit() else text
    return text + "_" if text in keywords else text


def value_text(type_: str, value: str) -> str | None:
    """A MaterialX value of a type `.mat` has, as a `.mat` constant (None: not
    one); an integer or boolean value is a number (`true` 1), for ports that
    take one (a node or param of such a type is still not imported)."""
    if type_ in NUMBERS:
        number = NUMBERS[type_].get(value.strip().lower(), value)
        return number if re.fullmatch(r"-?[0-9]+", number) else None
    width = WIDTHS.get(type_)
    try:
        parts = tuple(float(p) for p in value.split(","))
    except ValueError:
        return None
    if width is None or len(parts) != width or not all(math.isfinite(p) for p in parts):
        return None
    return expression(constant(parts, colours=type_.startswith("color")))


def unported(report: Report, at: Element, type_: str, value: str | None) -> str | None:
    """An interface input of a type no param or port has: its value as a
    constant where it is a number, else nothing (reported once, here)."""
    text = value_text(type_, value) if value is not None else None
    what = f"interface input '{at.get('name')}' of type '{type_}'"
    used = f": its value {text} is used as a constant" if text is not None else ""
    report("E043", at, f"{what} cannot be a param or port{used}")
    return text


def file_text(context: Context, region: Region, element: Element) -> str | None:
    """A file name as a `.mat` string, after the `fileprefix` of the document
    and of the nodegraph (None, reported, where it cannot be one)."""
    value = element.get("value")
    prefix = context.regions[""].element.get("fileprefix")
    prefix += region.element.get("fileprefix") if region.name else ""
    path = context.relocate(prefix + value) if value else ""
    if re.search(r'["\r\n]', path) or not path:
        context.report("E043", element, f"file name {value!r} cannot be a .mat string")
        return None
    return f'"{path}"'


def paren(text: str) -> str:
    """Parenthesised unless a name: fmt's printer drops what the tree does not need."""
    return text if IDENT.fullmatch(text) else f"({text})"


def same_value(a: str, b: str) -> bool:
    try:
        return [float(x) for x in a.split(",")] == [float(x) for x in b.split(",")]
    except ValueError:
        return a.strip() == b.strip()


def call_text(signature: Signature, by_port: dict[str, str]) -> str:
    """A call, positional while the ports come in order, then named; a node
    with operator sugar given both operands as the operator."""
    node = BY_NAME.get(signature.name)
    ports = [p for p, _ in signature.ports]
    if (
        node is not None
        and node.operator is not None
        and list(by_port)
        and set(by_port) == set(ports)
    ):
        operands = [paren(by_port[p]) for p in ports]
        if len(operands) == 2:
            return f"{operands[0]} {node.operator} {operands[1]}"
        return f"{node.operator}{operands[0]}"
    args: list[str] = []
    positional = True
    for port in ports:
        if port not in by_port:
            positional = False
            continue
        args.append(by_port[port] if positional else f"{port}: {by_port[port]}")
    return f"{signature.name}({', '.join(args)})"


def required(node: str, by_port: dict[str, str]) -> list[str]:
    """A primitive's ports without a default that are not given."""
    definition = BY_NAME.get(node)
    ports = definition.ports if definition is not None else ()
    return [p.name for p in ports if p.default is None and p.name not in by_port]


def cut(call: str, result: int, width: int) -> str:
    """A call of a fixed result wider than the MaterialX node's type (texture's
    vec4 for an image of color3) cut to that type's components."""
    if not 0 < width < result:
        return call
    return f"{call}.{'rgba'[:width]}"


def conversion(value: str, element: Element) -> str:
    """MaterialX's convert: a float splats, a colour gains alpha 1, a vector pads
    with 0 (and 1 for w, as MaterialX's graphs do), a wider value is cut."""
    width = WIDTHS[element.get("type")]
    source = width_of_input(element)
    if source is None or source == width:
        return value
    if source == 1:
        return f"{paren(value)}.{'r' * width}"
    if source > width:
        return f"{paren(value)}.{'xyzw'[:width]}"
    pad = {(2, 3): "0", (2, 4): "0, 1", (3, 4): "1"}[(source, width)]
    return f"vec{width}({value}, {pad})"


def width_of_input(element: Element) -> int | None:
    for child in element.children:
        if child.tag == "input" and child.get("name") == "in":
            return WIDTHS.get(child.get("type"))
    return None


def region_of(element: Element, name: str | None = None) -> Region:
    """A nodegraph's nodes, outputs and interface inputs (named `name`, or its own name)."""
    region = Region(element.get("name") if name is None else name, element)
    for child in element.children:
        if child.tag == "input":
            region.interface[child.get("name")] = child
        elif child.tag == "output":
            region.outputs[child.get("name")] = child
        elif child.tag not in NOT_NODES:
            region.nodes[child.get("name")] = child
    return region
