"""`matc build --target mtlx`: a material as a MaterialX 1.39 document.

The document holds one `nodegraph` (NG_NAME) whose outputs feed a surface
shader (SR_NAME, matc.interop.materialx_export_surface's table) and a
`surfacematerial` (NAME):

    <nodegraph name="NG_Gold">
      <input name="base" type="vector3" value="0.831, 0.686, 0.216" />
      <multiply name="multiply" type="vector3"> ... </multiply>
      <output name="base_color" type="color3" nodename="convert" />
    </nodegraph>
    <standard_surface name="SR_Gold" type="surfaceshader">
      <input name="base_color" type="color3" nodegraph="NG_Gold" output="base_color" />

It is written from the checked material with only the language's own rules
applied (`-O0`: promotions at custom-node ports lowered, dead nodes left out,
no folding or sharing), so the user's bindings keep their names and their
structure, a constant stays where it was written and a std node call that
MaterialX has (screen, contrast, remap, safe_normalize) stays one node. Every
other custom-node call (std's or the user's) is an instance of that node,
written once per set of types and body as a `nodedef` (ND_matc_NAME_TYPE: its
ports as typed inputs with their defaults, its outputs) and the `nodegraph`
that implements it (NG_matc_NAME_TYPE: the body's nodes, at the call's types),
callees first (matc.interop.materialx_export_calls says which node is whose):

    <nodedef name="ND_matc_twice_float" node="twice"> <input name="x" .../> <output name="out" .../>
    <nodegraph name="NG_matc_twice_float" nodedef="ND_matc_twice_float"> <add name="t"> ...
    ... <twice name="twice" type="float" nodedef="ND_matc_twice_float"> <input name="x" .../>

Values are written as float and vector2-4 (a node MaterialX defines for
colours only as color3/color4, converted back), params as the nodegraph's
interface inputs, textures as `image` nodes with a `filename` input relative
to the output folder, swizzles and constructors as `extract`, `convert` and
`combine2-4` (1.39 has no swizzle node), and every promotion as a `convert`
(whose padding is the language's: a float splats, a vec2 or vec3 is padded
with 0 and alpha with 1). A node with no MaterialX counterpart is E040 at the
node; the material is then not written.

No MaterialX library is needed to write: names and inputs come from
matc.interop.materialx_names, the text from xml.etree.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from matc import ir
from matc.diagnostics import Diagnostic
from matc.interop.materialx_export_calls import OWN, Definitions, child_call
from matc.interop.materialx_export_surface import SURFACES, Conversion, SurfaceInput
from matc.interop.materialx_export_xml import Element, Names, Value, document, vector_type
from matc.interop.materialx_names import (
    BY_MATC,
    COLOUR3_ONLY,
    COLOUR_ONLY,
    COLOUR_RESULT,
    VECTOR3_ONLY,
    VECTORS_ONLY,
    WIDTHS,
    Name,
)
from matc.interop.materialx_texture import export_colour_space, export_inputs
from matc.ir.nodes import BY_NAME, PortKind, operand_width, port_width
from matc.ir.noise import octaves
from matc.ir.shading import SHADING_MODELS
from matc.ir.texture import options_of
from matc.ir.types import pad_value, parse_swizzle
from matc.passes import PassOptions, optimise


def colour_type(width: int) -> str:
    """The colour a value of `width` components is written as (a vec2 padded)."""
    return "float" if width == 1 else f"color{max(width, 3)}"


class Types(Enum):
    """The value types a MaterialX node's definitions take (materialx_names' sets)."""

    VECTOR = "float, vector2-4"
    COLOUR = "float, color3, color4"
    COLOUR_RESULT = "a colour from vectors and floats"
    COLOUR3_ONLY = "color3, color4"
    VECTORS_ONLY = "vector2-4"
    VECTOR3_ONLY = "vector3"


def types_of(materialx: str) -> Types:
    if materialx in COLOUR_ONLY:
        return Types.COLOUR
    if materialx in COLOUR_RESULT:
        return Types.COLOUR_RESULT
    if materialx in COLOUR3_ONLY:
        return Types.COLOUR3_ONLY
    if materialx in VECTOR3_ONLY:
        return Types.VECTOR3_ONLY
    return Types.VECTORS_ONLY if materialx in VECTORS_ONLY else Types.VECTOR


def padded_width(types: Types, width: int) -> int:
    """The width a generic operand of `width` is written at: MaterialX's
    vector-only nodes take a float or vec2 padded with 0 (which changes no
    component of the result they share: reflect of (x, 0, 0) is (reflect(x), 0, 0))."""
    if types is Types.VECTORS_ONLY:
        return max(width, 2)
    return 3 if types is Types.VECTOR3_ONLY else width


@dataclass(frozen=True)
class _Input:
    """One input of a node the table maps: its value, at `width` components."""

    name: str
    value: Value
    width: int
    generic: bool = True  # promoted to the operand width (padded where MaterialX wants)


@dataclass(frozen=True)
class Exported:
    """One material's document, or the E040s that stopped it."""

    text: str | None
    diagnostics: tuple[Diagnostic, ...] = ()


def export_material(material: ir.TypedMaterial, out_dir: str, version: str) -> Exported:
    """The MaterialX document of a checked material; texture paths are written
    relative to `out_dir`, where the document goes."""
    lean = optimise(material, PassOptions(optimise=False)).ir
    definitions = Definitions(lean, out_dir, _Graph)
    graph = _Graph(definitions)
    graph.build()
    problems = definitions.problems + graph.problems
    if problems:
        return Exported(None, tuple(dict.fromkeys(problems)))
    surface = (SURFACES[lean.shading].node, graph.surface)
    text = document(lean, graph.elements, graph.outputs, surface, version, definitions.written)
    return Exported(text)


class _Graph:
    """One nodegraph's elements: the material's (scope -1) or a custom-node
    call's body, whose ports (by node) are its interface inputs."""

    def __init__(
        self, definitions: Definitions, scope: int = -1, ports: dict[int, str] | None = None
    ) -> None:
        self.defs = definitions
        self.m = definitions.m
        self.out_dir = definitions.out_dir
        self.scope = scope
        self.ports = ports or {}
        self.names = Names()
        self.names.taken |= set(self.ports.values())
        self.elements: list[Element] = []
        self.outputs: list[tuple[str, Value]] = []
        self.surface: list[tuple[str, Value]] = []  # the shader's inputs
        self.problems: list[Diagnostic] = []
        self.values: dict[int, Value] = {}
        self.converted: dict[tuple[Value, str], Value] = {}
        self.sources: dict[tuple[str, int], Value] = {}
        self.instances: dict[int, dict[int, Value]] = {}
        self.hoisted: frozenset[int] = frozenset().union(
            *(definitions.ports[c].hoisted for c in definitions.children.get(scope, []))
        )

    def build(self) -> None:
        for param in self.m.params:
            self.names.fresh(param.name)
        model = SURFACES.get(self.m.shading)
        if model is None:
            message = f"shading {self.m.shading} has no MaterialX surface shader"
            self.problems.append(Diagnostic("E040", self.m.name_span, message))
            return
        outputs = {i.name: self.names.fresh(i.name) for i in model.inputs if i.field}
        self._walk([node for _, node in self.m.outputs])
        if not self.problems and not self.defs.problems:
            for surface_input in model.inputs:
                self._surface_input(surface_input, outputs.get(surface_input.name, ""))

    def body(self, outputs: list[tuple[str, int]]) -> tuple[tuple[str, Value], ...]:
        """A call's body: its outputs' values, each a node of the graph (a
        port or a constant passed through a `dot` or a `constant`)."""
        self._walk([node for _, node in outputs])
        results = []
        for name, node in outputs:
            value = self.convert(self.values[node], vector_type(self.m.nodes[node].width))
            if value.interface:
                value = self.emit("dot", value.type, [("in", value)])
            elif value.literal:
                value = self.emit("constant", value.type, [("value", value)])
            results.append((name, value))
        return tuple(results)

    # -- the scope

    def _owner(self, index: int) -> int | None:
        """OWN for the scope's own node (a port the scope's call hoists
        included), the child call whose body holds it, or None (outside)."""
        if index in self.hoisted:
            return OWN
        return child_call(self.m.calls, self.m.nodes[index].call, self.scope)

    def _reads(self, index: int) -> list[int]:
        if index in self.ports:
            return []
        owner = self._owner(index)
        if owner == OWN:
            return list(self.m.nodes[index].args)
        if owner is None:
            return []
        return list(self.defs.ports[owner].names)  # a child call reads its ports

    def _walk(self, roots: list[int]) -> None:
        """Each node the roots reach, in the material's order."""
        live: set[int] = set()
        stack = [root for root in roots if root >= 0]
        while stack:
            index = stack.pop()
            if index not in live:
                live.add(index)
                stack.extend(self._reads(index))
        for index in sorted(live):
            self.values[index] = self._value(index)

    def _value(self, index: int) -> Value:
        node = self.m.nodes[index]
        if index in self.ports:
            return Value(vector_type(node.width), interface=self.ports[index])
        owner = self._owner(index)
        if owner == OWN:
            return self._node(index, node)
        assert owner is not None, f"node {index} read outside its scope"
        if owner in self.defs.mapped:
            return self._call(node, self.m.calls[owner], self.defs.mapped[owner])
        return self._instance(owner)[index]

    def _instance(self, index: int) -> dict[int, Value]:
        """Call `index` as one node of its definition: its outputs, by node."""
        if index in self.instances:
            return self.instances[index]
        definition = self.defs.definition(index)
        call = self.m.calls[index]
        by_name = {name: node for node, name in self.defs.ports[index].names.items()}
        inputs = [(n, self.convert(self.values[by_name[n]], t)) for n, t in definition.inputs]
        name = self.names.fresh(call.node)
        element = Element(call.node, name, definition.type, tuple(inputs), definition.name)
        self.elements.append(element)
        types = dict(definition.results)
        several = len(definition.results) > 1
        outputs: dict[int, Value] = {}
        for output, node in call.outputs:
            output = output or "out"
            if node >= 0 and output in types:
                outputs.setdefault(
                    node, Value(types[output].type, node=name, output=output * several)
                )
        self.instances[index] = outputs
        return outputs

    # -- elements

    def emit(
        self, category: str, type_: str, inputs: list[tuple[str, Value]], stem: str = ""
    ) -> Value:
        name = self.names.fresh(stem or category)
        self.elements.append(Element(category, name, type_, tuple(inputs)))
        return Value(type_, node=name)

    def convert(self, value: Value, to: str, stem: str = "") -> Value:
        """The value as type `to`: promoted (the language's padding) or cut;
        one `convert` node per value and type."""
        if value.type == to:
            return value
        if value.literal:
            return Value(to, literal=_resized(value.literal, WIDTHS[to]))
        key = (value, to)
        if key not in self.converted:
            self.converted[key] = self.emit("convert", to, [("in", value)], stem)
        return self.converted[key]

    def extract(self, value: Value, index: int, stem: str = "") -> Value:
        """One component; one `extract` node per value and index."""
        if value.width == 1:
            return value
        if value.literal:
            return Value("float", literal=(value.literal[index],))
        key = (value, f"[{index}]")
        if key not in self.converted:
            inputs = [("in", value), ("index", _integer(index))]
            self.converted[key] = self.emit("extract", "float", inputs, stem)
        return self.converted[key]

    def combine(self, parts: list[Value], stem: str = "") -> Value:
        type_ = vector_type(len(parts))
        if all(p.literal for p in parts):
            return Value(type_, literal=tuple(p.literal[0] for p in parts))
        inputs = [(f"in{i + 1}", p) for i, p in enumerate(parts)]
        return self.emit(f"combine{len(parts)}", type_, inputs, stem)

    # -- the material's nodes

    def _node(self, index: int, node: ir.Node) -> Value:
        if node.op == ir.CONST:
            literal = Value(vector_type(node.width), literal=node.value)
            return (
                self.emit("constant", literal.type, [("value", literal)], node.name)
                if node.name
                else literal
            )
        if node.op == ir.PARAM:
            return Value(vector_type(node.width), interface=node.attr)
        if node.op == ir.SWIZZLE:
            return self._swizzle(node)
        if node.op in ir.VECTORS:
            return self._constructor(node)
        if node.op == ir.TEXTURE:
            return self._image(node)
        if node.op in _COMPOSED:
            return _COMPOSED[node.op](self, self.values[node.args[0]], node.name or "")
        entry = BY_MATC.get(node.op)
        if entry is None:
            self.problems.append(_no_counterpart(node.op, node))
            return Value(vector_type(node.width))
        return self._library(node, entry)

    def _swizzle(self, node: ir.Node) -> Value:
        source = self.values[node.args[0]]
        picked = parse_swizzle(node.attr) or ()
        if picked == tuple(range(source.width)):
            return source
        if len(picked) == 1:
            return self.extract(source, picked[0], node.name or "")
        if source.width == 1 or picked == tuple(range(len(picked))):  # a splat, or a cut
            return self.convert(source, vector_type(len(picked)), node.name or "")
        return self.combine([self.extract(source, i) for i in picked], node.name or "")

    def _constructor(self, node: ir.Node) -> Value:
        args = [self.values[a] for a in node.args]
        if len(args) == 1 and args[0].width == 1:
            return self.convert(args[0], vector_type(node.width), node.name or "")
        parts = [self.extract(a, i) for a in args for i in range(a.width)]
        return self.combine(parts, node.name or "")

    def _image(self, node: ir.Node) -> Value:
        base = self.m.source_dir or "."
        path = os.path.relpath(os.path.join(base, node.attr), self.out_dir).replace(os.sep, "/")
        options = options_of(node)  # the texture's options as image inputs (T)
        colour_space = export_colour_space(options.space)
        inputs = [("file", Value("filename", text=path, colorspace=colour_space))]
        if node.args:
            inputs.append(("texcoord", self.convert(self.values[node.args[0]], "vector2")))
        if options.lod is not None or options.bias is not None:
            what = "texture's lod" if options.lod is not None else "texture's bias"
            self.problems.append(_no_counterpart(what, node))
        for name, type_, text in export_inputs(options, "vector4"):
            inputs.append((name, Value(type_, text=text)))
        return self.emit("image", "vector4", inputs, node.name or "")

    def _library(self, node: ir.Node, entry: Name) -> Value:
        if not node.args and not node.name:  # texcoord: one node serves every texture
            key = (node.op, node.width)
            if key not in self.sources:
                self.sources[key] = self._entry(entry, [], node, False)
            return self.sources[key]
        definition = BY_NAME[node.op]
        operand = operand_width(definition.ports, [self.m.nodes[a].width for a in node.args])
        ports = {p.name: (p, a) for p, a in zip(definition.ports, node.args, strict=False)}
        inputs = []
        for materialx, port_name in entry.ports:
            if port_name in ports:
                port, arg = ports[port_name]
                generic = port.kind is PortKind.GENERIC
                width = port_width(port, operand)
                inputs.append(_Input(materialx, self.values[arg], width, generic))
        reduces = definition.shape.width == 1 and not definition.shape.elementwise
        return self._entry(entry, inputs, node, reduces)

    def _call(self, node: ir.Node, call: ir.CallSite, entry: Name) -> Value:
        ports = dict(call.ports)
        inputs = [
            _Input(materialx, self.values[ports[port]], self.m.nodes[ports[port]].width)
            for materialx, port in entry.ports
            if ports.get(port, -1) >= 0
        ]
        return self._entry(entry, inputs, node, False)

    def _entry(self, entry: Name, inputs: list[_Input], node: ir.Node, reduces: bool) -> Value:
        """A table entry's node over its inputs, as a value of the node's width
        (a reduction's float, or its operand's width)."""
        types = types_of(entry.materialx)
        inputs = [self._typed(entry, given, node) for given in inputs]
        operand = max([node.width, *(i.width for i in inputs if i.generic)])
        if padded_width(types, operand) < operand:
            self.problems.append(_no_counterpart(f"{node.op} of a vec{operand}", node))
            return Value(vector_type(node.width))
        inputs += [_Input(name, _float(value), operand) for name, value in entry.values]
        if entry.per_component and node.width > 1:
            return self._per_component(entry, inputs, node)
        written = [
            (i.name, i.value if i.value.type == "integer" else self._at(i, types, node.width))
            for i in inputs
        ]
        if reduces:
            type_ = "float"
        elif types in (Types.COLOUR, Types.COLOUR_RESULT):
            type_ = colour_type(node.width)
        elif types is Types.COLOUR3_ONLY:
            type_ = f"color{max(node.width, 3)}"
        else:
            type_ = vector_type(padded_width(types, node.width))
        value = self.emit(entry.materialx, type_, written, node.name or "")
        if node.width == 1 and value.width > 1:  # a float padded to a vector: its x
            return self.extract(value, 0)
        return self.convert(value, vector_type(node.width))

    def _typed(self, entry: Name, given: _Input, node: ir.Node) -> _Input:
        """An input MaterialX takes as a float (noise's pivot) or an integer
        (fractal's octaves, the count the .mat node makes of a constant)."""
        value = given.value
        if given.name in entry.floats:
            if value.width > 1:
                self.problems.append(_no_counterpart(f"{node.op} of a vector {given.name}", node))
            return _Input(given.name, value, 1, generic=False)
        if given.name in entry.integers:
            if not value.literal:
                what = f"{node.op}'s {given.name} other than a literal number"
                self.problems.append(_no_counterpart(what, node))
                return given
            count = int(octaves(np.array(value.literal[:1]))[0])
            return _Input(given.name, _integer(count), 1, generic=False)
        return given

    def _per_component(self, entry: Name, inputs: list[_Input], node: ir.Node) -> Value:
        """The node once per component over each input's component, combined."""
        parts = []
        for index in range(node.width):
            written = []
            for given in inputs:
                value = self.convert(given.value, vector_type(given.width))
                written.append((given.name, self.extract(value, index)))
            parts.append(self.emit(entry.materialx, "float", written))
        return self.combine(parts, node.name or "")

    def _at(self, given: _Input, types: Types, result: int) -> Value:
        """An input in the types the node takes: of a colour node, an input as
        wide as the result is a colour (screen's fg and bg, hsvadjust's in, not
        its vector3 amount), a float a float."""
        value, width = given.value, given.width
        if types is Types.COLOUR3_ONLY:  # a float splats, as it promotes to a vec3
            return self.convert(value, f"color{max(width, 3)}")
        if types is Types.COLOUR and width == result:
            return self.convert(self.convert(value, vector_type(width)), colour_type(width))
        value = self.convert(value, vector_type(width))
        padded = padded_width(types, width) if given.generic else width
        if padded > width:
            zeros = [Value("float", literal=(0.0,))] * (padded - width)
            return self.combine([self.extract(value, i) for i in range(width)] + zeros)
        return value

    # -- the surface shader's inputs

    def _surface_input(self, spec: SurfaceInput, output: str) -> None:
        bound = dict(self.m.outputs)
        if spec.blends and self.m.blend not in spec.blends or spec.needs not in (*bound, ""):
            return
        if not spec.field:
            self.surface.append((spec.name, Value(spec.type, literal=spec.value)))
            return
        value = self._field(spec)
        if value is None:
            return
        value = self.convert(self._converted(spec.conversion, value), spec.type)
        if value.interface:
            value = self.emit("dot", value.type, [("in", value)])
        if value.node:
            self.outputs.append((output, value))
            value = Value(value.type, node=output)
        self.surface.append((spec.name, value))

    def _field(self, spec: SurfaceInput) -> Value | None:
        """The field's value, its default where it is not bound; None for an
        unbound normal (MaterialX's default is the mesh normal, as matc's)."""
        bound = dict(self.m.outputs)
        if spec.field in bound:
            return self.values[bound[spec.field]]
        if spec.conversion is Conversion.NORMAL_MAP:
            return None
        field = SHADING_MODELS[self.m.shading].field(spec.field)
        assert field is not None, spec.field
        return Value(vector_type(len(field.default)), literal=field.default)

    def _converted(self, conversion: Conversion, value: Value) -> Value:
        if conversion is Conversion.ROUGHNESS:
            n = self.emit(
                "max", "float", [("in1", self.convert(value, "float")), ("in2", _float(0))]
            )
            n = self.emit("add", "float", [("in1", n), ("in2", _float(2))])
            n = self.emit("divide", "float", [("in1", _float(2)), ("in2", n)])
            return self.emit("power", "float", [("in1", n), ("in2", _float(0.25))], "roughness")
        if conversion is Conversion.NORMAL_MAP:
            texel = self.convert(value, "vector3")
            return self.emit("normalmap", "vector3", [("in", texel)])
        if conversion is Conversion.COVERAGE and self.m.blend == "masked":
            assert isinstance(self.m.cutoff, (int, float))
            inputs = [("value1", self.convert(value, "float")), ("value2", _float(self.m.cutoff))]
            inputs += [("in1", _float(1)), ("in2", _float(0))]
            return self.emit("ifgreatereq", "float", inputs, "coverage")
        return value


def _trunc(graph: _Graph, x: Value, stem: str) -> Value:
    """trunc(x) = sign(x) * floor(abs(x)): exact (trunc(-0.5) is -0 both ways)."""
    magnitude = graph.emit("floor", x.type, [("in", graph.emit("absval", x.type, [("in", x)]))])
    sign = graph.emit("sign", x.type, [("in", x)])
    return graph.emit("multiply", x.type, [("in1", sign), ("in2", magnitude)], stem)


def _log2(graph: _Graph, x: Value, stem: str) -> Value:
    """log2(x) = ln(x) / ln(2) (to within rounding: not bit for bit)."""
    natural = graph.emit("ln", x.type, [("in", x)])
    return graph.emit("divide", x.type, [("in1", natural), ("in2", _float(math.log(2)))], stem)


# The nodes MaterialX has none for, written as MaterialX nodes that compute
# them: node -> its writer over the (one) argument's value.
_COMPOSED: dict[str, Callable[[_Graph, Value, str], Value]] = {"trunc": _trunc, "log2": _log2}


def _float(value: float) -> Value:
    return Value("float", literal=(float(value),))


def _integer(value: int) -> Value:
    return Value("integer", literal=(float(value),))


def _resized(values: tuple[float, ...], width: int) -> tuple[float, ...]:
    """A literal promoted (a float splats; padding as ir.types) or cut."""
    if len(values) == 1:
        return values * width
    pads = tuple(pad_value(len(values), i) for i in range(len(values), width))
    return (values + pads)[:width]


def _no_counterpart(op: str, node: ir.Node) -> Diagnostic:
    notes = ("docs/materialx.md lists the nodes --target mtlx writes",)
    return Diagnostic("E040", node.span, f"{op} has no MaterialX counterpart", notes=notes)
