"""The text of a MaterialX document (`matc build --target mtlx`): the values
and elements matc.interop.materialx_export builds, written with xml.etree,
two-space indented, attributes in a fixed order, so the same material is the
same bytes."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass

from matc import ir
from matc.interop.materialx_names import WIDTHS
from matc.syntax.unparse import number_text

MATERIALX_VERSION = "1.39"


def vector_type(width: int) -> str:
    return "float" if width == 1 else f"vector{width}"


class Names:
    """Unique element names within the document, in the order asked."""

    def __init__(self) -> None:
        self.taken: set[str] = set()
        self.counters: dict[str, int] = {}

    def fresh(self, stem: str) -> str:
        name = stem
        while name in self.taken:
            self.counters[stem] = self.counters.get(stem, 0) + 1
            name = f"{stem}_{self.counters[stem]}"
        self.taken.add(name)
        return name


@dataclass(frozen=True)
class Value:
    """What a MaterialX input reads: a node, an interface input or a literal."""

    type: str
    node: str = ""
    interface: str = ""
    literal: tuple[float, ...] = ()
    text: str = ""  # a filename, or a string input's value
    colorspace: str = ""  # a file's colour space attribute (T: the texture's space)
    output: str = ""  # which output of a node of several (a custom node's)

    @property
    def width(self) -> int:
        return WIDTHS.get(self.type, 1)


@dataclass(frozen=True)
class Element:
    category: str  # the MaterialX node (`add`, `image`, `standard_surface`)
    name: str
    type: str
    inputs: tuple[tuple[str, Value], ...] = ()
    nodedef: str = ""  # an instance of a custom node: its nodedef, named


@dataclass
class Definition:
    """One custom node at one set of types and one body: its `nodedef`
    (ND_matc_NAME_TYPE) and the `nodegraph` (NG_matc_NAME_TYPE) that implements it."""

    stem: str  # matc_NAME_TYPE, unique in the document and apart from MaterialX's names
    node: str  # the custom node's name
    inputs: tuple[tuple[str, str], ...]  # each port the body reads and its type
    elements: tuple[Element, ...]
    results: tuple[tuple[str, Value], ...]  # each output ("out" for one result)
    defaults: dict[str, tuple[float, ...]]  # the ports' defaults, where a call took one

    @property
    def name(self) -> str:
        return f"ND_{self.stem}"

    @property
    def type(self) -> str:
        """An instance's type: its one output's, or multioutput."""
        return self.results[0][1].type if len(self.results) == 1 else "multioutput"


def _literal_text(value: Value) -> str:
    if value.text:
        return value.text
    if value.type == "integer":
        return str(int(value.literal[0]))
    return ", ".join(_number(v) for v in value.literal)


def _number(value: float) -> str:
    return "-" + number_text(-value) if value < 0 else number_text(value)


def _input(parent: ET.Element, name: str, value: Value) -> None:
    attributes = {"name": name, "type": value.type}
    if value.node:
        attributes["nodename"] = value.node
        if value.output:
            attributes["output"] = value.output
    elif value.interface:
        attributes["interfacename"] = value.interface
    else:
        attributes["value"] = _literal_text(value)
    if value.colorspace:
        attributes["colorspace"] = value.colorspace
    ET.SubElement(parent, "input", attributes)


def _elements(parent: ET.Element, elements: Sequence[Element]) -> None:
    for element in elements:
        attributes = {"name": element.name, "type": element.type}
        if element.nodedef:
            attributes["nodedef"] = element.nodedef
        node = ET.SubElement(parent, element.category, attributes)
        for input_name, value in element.inputs:
            _input(node, input_name, value)


def _outputs(parent: ET.Element, outputs: Sequence[tuple[str, Value]]) -> None:
    for output, value in outputs:
        attributes = {"name": output, "type": value.type, "nodename": value.node}
        if value.output:
            attributes["output"] = value.output
        ET.SubElement(parent, "output", attributes)


def _definition(root: ET.Element, definition: Definition) -> None:
    nodedef = ET.SubElement(root, "nodedef", {"name": definition.name, "node": definition.node})
    for port, type_ in definition.inputs:
        zeros = (0.0,) * WIDTHS.get(type_, 1)
        default = definition.defaults.get(port, zeros)
        _input(nodedef, port, Value(type_, literal=default))
    for output, value in definition.results:
        ET.SubElement(nodedef, "output", {"name": output, "type": value.type})
    attributes = {"name": f"NG_{definition.stem}", "nodedef": definition.name}
    nodegraph = ET.SubElement(root, "nodegraph", attributes)
    _elements(nodegraph, definition.elements)
    _outputs(nodegraph, definition.results)


def document(
    material: ir.Material,
    elements: Sequence[Element],
    outputs: Sequence[tuple[str, Value]],
    surface: tuple[str, Sequence[tuple[str, Value]]],
    version: str,
    definitions: Sequence[Definition] = (),
) -> str:
    """The document: each custom node's nodedef and nodegraph (callees
    first), the material's nodegraph (params, elements, outputs), the surface
    shader (its node and inputs) and the surfacematerial."""
    name = material.name
    root = ET.Element("materialx", {"version": MATERIALX_VERSION})
    root.append(ET.Comment(f" matc {version}: material {name} "))
    for definition in definitions:
        _definition(root, definition)
    nodegraph = ET.SubElement(root, "nodegraph", {"name": f"NG_{name}"})
    for param in material.params:
        default = material.nodes[param.node].value
        _input(nodegraph, param.name, Value(vector_type(param.width), literal=default))
    _elements(nodegraph, elements)
    _outputs(nodegraph, outputs)
    shader = ET.SubElement(root, surface[0], {"name": f"SR_{name}", "type": "surfaceshader"})
    for input_name, value in surface[1]:
        if value.node:
            attributes = {"name": input_name, "type": value.type}
            attributes |= {"nodegraph": f"NG_{name}", "output": value.node}
            ET.SubElement(shader, "input", attributes)
        else:
            _input(shader, input_name, value)
    material_element = ET.SubElement(root, "surfacematerial", {"name": name, "type": "material"})
    _input(material_element, "surfaceshader", Value("surfaceshader", node=f"SR_{name}"))
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
