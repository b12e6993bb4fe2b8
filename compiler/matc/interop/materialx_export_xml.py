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


@dataclass(frozen=True)
class Value:
    """What a MaterialX input reads: a node, an interface input or a literal."""

    type: str
    node: str = ""
    interface: str = ""
    literal: tuple[float, ...] = ()
    text: str = ""  # a filename

    @property
    def width(self) -> int:
        return WIDTHS.get(self.type, 1)


@dataclass(frozen=True)
class Element:
    category: str  # the MaterialX node (`add`, `image`, `standard_surface`)
    name: str
    type: str
    inputs: tuple[tuple[str, Value], ...] = ()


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
    elif value.interface:
        attributes["interfacename"] = value.interface
    else:
        attributes["value"] = _literal_text(value)
    ET.SubElement(parent, "input", attributes)


def document(
    material: ir.Material,
    elements: Sequence[Element],
    outputs: Sequence[tuple[str, Value]],
    surface: tuple[str, Sequence[tuple[str, Value]]],
    version: str,
) -> str:
    """The document: the nodegraph (params, elements, outputs), the surface
    shader (its node and inputs) and the surfacematerial."""
    name = material.name
    root = ET.Element("materialx", {"version": MATERIALX_VERSION})
    root.append(ET.Comment(f" matc {version}: material {name} "))
    nodegraph = ET.SubElement(root, "nodegraph", {"name": f"NG_{name}"})
    for param in material.params:
        default = material.nodes[param.node].value
        _input(nodegraph, param.name, Value(vector_type(param.width), literal=default))
    for element in elements:
        node = ET.SubElement(
            nodegraph, element.category, {"name": element.name, "type": element.type}
        )
        for input_name, value in element.inputs:
            _input(node, input_name, value)
    for output, value in outputs:
        attributes = {"name": output, "type": value.type, "nodename": value.node}
        ET.SubElement(nodegraph, "output", attributes)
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
