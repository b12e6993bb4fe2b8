"""A surface shader's inputs as a `.mat` material's shading model, blend mode
and output fields, by materialx_import_shading's table.

    <gltf_pbr> base_color nodegraph="NG" output="out", roughness 0.5, alpha_mode 1
      ->  (["shading pbr", "blend masked(0.5)"], [("base_color", "tex"), ("roughness", "0.5")])

A field whose inputs are all values (given or the definition's defaults) is
computed here, by matc's own evaluator, and written as one constant, or left
out where it is the field's default; a field that reads a connection is
written as the table's expression.
"""

from __future__ import annotations

import numpy as np

from matc.driver import CompileOptions, analyse
from matc.interop.materialx_import_defs import pick
from matc.interop.materialx_import_nodes import Block
from matc.interop.materialx_import_shading import NORMAL_MAP, Shader, template_inputs
from matc.interop.materialx_import_text import Context, Region, value_text
from matc.interop.materialx_import_xml import Element
from matc.ir.shading import DEFAULT_SHADING, SHADING_MODELS
from matc.ir.types import pad_value
from matc.reference import Fragments, evaluate_nodes
from matc.syntax.printer import expression
from matc.syntax.source import Source
from matc.syntax.unparse import constant

Fields = list[tuple[str, str]]


class SurfaceWriter:
    def __init__(self, context: Context, block: Block, shader: Element, entry: Shader) -> None:
        self.c = context
        self.top: Region = context.regions[""]
        self.block = block
        self.shader = shader
        self.entry = entry
        self.given = {c.get("name"): c for c in shader.children if c.tag == "input"}
        self.definition = pick(context.library.get(shader.tag, []), shader.get("type"), {})

    def run(self) -> tuple[list[str], Fields]:
        self._report_unread()
        model = SHADING_MODELS[self.entry.shading]
        settings = [f"shading {model.name}"] if model.name != DEFAULT_SHADING else []
        blend = self._blend()
        fields: Fields = []
        for field, template in self.entry.fields:
            if field == "alpha" and not blend:
                continue  # opaque: alpha has no effect
            text = self._fill(field, template)
            if text is not None:
                fields.append((field, text))
        normal = self._normal()
        if normal is not None:
            fields.append(("normal", normal))
        return settings + blend, fields

    def _report_unread(self) -> None:
        read = self.entry.inputs() - set(self.entry.at_default)
        model = self.entry.shading
        for name, child in self.given.items():
            if name in read or self.block.at_default(child, self.definition):
                continue
            what = f"input '{name}' of <{self.shader.tag} name=\"{self.shader.get('name')}\">"
            lobe = self.entry.lobe(name)
            if lobe:
                self.c.report("W005", child, f"{what} is dropped: {model} has no {lobe} lobe")
            else:
                self.c.report("E044", child, f"{what} is not imported: {model} has nothing for it")

    def _input(self, name: str) -> tuple[str | None, bool]:
        """What input `name` is (its connection or value, else its default), and
        whether that is a value."""
        child = self.given.get(name)
        if child is not None:
            return self.block.connection(self.top, child), "value" in child.attrs
        own = self.definition.input(name) if self.definition is not None else None
        if own is None or own.value is None:
            return None, True
        return value_text(own.type, own.value), True

    def _fill(self, field: str, template: str) -> str | None:
        names = template_inputs(template)
        read = {n: self._input(n) for n in names}
        missing = [n for n, (text, _) in read.items() if text is None]
        if missing:
            what = f"input {', '.join(missing)} of <{self.shader.tag}>"
            self.c.report(
                "E044", self.shader, f"{what} has no value or default: {field} is left out"
            )
            return None
        if not all(is_value for _, is_value in read.values()):
            return _unit_factors_dropped(template, read).format(
                **{n: f"({t})" for n, (t, _) in read.items()}
            )
        text = template.format(**{n: f"({t})" for n, (t, _) in read.items()})
        return self._constant(field, text)

    def _constant(self, field: str, text: str) -> str | None:
        """The field's value as one constant; None where it is the field's default."""
        value = constant_value(text)
        if value is None:
            return text
        spec = SHADING_MODELS[self.entry.shading].field(field)
        if spec is not None and _read(value, spec.width) == _read(spec.default, spec.width):
            return None
        return expression(constant(value, colours=True))

    def _blend(self) -> list[str]:
        entry, given = self.entry, self.given
        if entry.alpha_mode and entry.alpha_mode in given:
            mode = given[entry.alpha_mode].get("value")
            if mode == "1":
                cutoff = self._input(entry.mask_cutoff)[0] or "0.5"
                return [f"blend masked({cutoff})"]
            return ["blend translucent"] if mode == "2" else []
        if entry.cutoff and entry.cutoff in given:
            cutoff = self._input(entry.cutoff)[0] or "0"
            if cutoff not in ("0", "-0"):
                return [f"blend masked({cutoff})"]
        opacity = given.get(entry.opacity) if entry.opacity else None
        if opacity is not None and not self.block.at_default(opacity, self.definition):
            return ["blend translucent"]
        return []

    def _normal(self) -> str | None:
        entry = self.entry
        if entry.tangent_normal and entry.tangent_normal in self.given:
            value = self._input(entry.tangent_normal)[0]
            return None if value is None else f"({value}) * 0.5 + 0.5"
        child = self.given.get(entry.normal) if entry.normal else None
        if child is None:
            return None
        region, node = self._node_behind(child)
        inside = self.block.graph_of(region, node) if node is not None else None
        if node is not None and node.tag != NORMAL_MAP and inside is not None:
            region, node = self._normal_map_in(inside)  # glTF's normal map node
        if node is None or node.tag != NORMAL_MAP:
            what = f"input '{entry.normal}' of <{self.shader.tag}>"
            self.c.report("E044", child, f"{what} is imported only from a <{NORMAL_MAP}> node")
            return None
        inputs = {c.get("name"): c for c in node.children if c.tag == "input"}
        self.c.anchor = self.block.anchors.get(region.name)
        texel = self.block.connection(region, inputs["in"]) if "in" in inputs else None
        scale = self.block.connection(region, inputs["scale"]) if "scale" in inputs else None
        self.c.anchor = None
        if texel is None or scale is None:
            return texel
        self.c.imports.add("std/normal.mat")
        return f"normal_strength({texel}, {scale})"

    def _normal_map_in(self, graph: Region) -> tuple[Region, Element | None]:
        """The node MaterialX's own graph of a node gives as its output."""
        output = next(iter(graph.outputs.values()), None)
        return graph, graph.nodes.get(output.get("nodename")) if output is not None else None

    def _node_behind(self, child: Element) -> tuple[Region, Element | None]:
        """The node an input connects to, through a nodegraph's output."""
        graph = self.c.regions.get(child.get("nodegraph"))
        if graph is not None and graph.name:
            wanted = child.get("output") or next(iter(graph.outputs), "")
            output = graph.outputs.get(wanted)
            return graph, graph.nodes.get(output.get("nodename")) if output is not None else None
        return self.top, self.top.nodes.get(child.get("nodename"))


def _unit_factors_dropped(template: str, read: dict[str, tuple[str | None, bool]]) -> str:
    """`{c} * {w}` as `{c}` where the weight w is the value 1 (emission 1, base 1)."""
    for name, (text, is_value) in read.items():
        if is_value and text is not None and constant_value(text) == (1.0,):
            template = template.replace(f" * {{{name}}}", "")
    return template


def _read(value: tuple[float, ...], width: int) -> tuple[float, ...]:
    """What a field of `width` components reads of a value (promoted, then cut)."""
    if len(value) == 1:
        return value * width  # a float splats
    padded = value + tuple(pad_value(len(value), i) for i in range(len(value), width))
    return padded[:width]


def constant_value(text: str) -> tuple[float, ...] | None:
    """The value of a `.mat` expression of constants, by matc's evaluator (the
    one the folder uses); None where it is not one."""
    source = Source("<field>", f"material K {{\n shading unlit\n output {{ color = {text} }}\n}}\n")
    analysis = analyse(source, CompileOptions(check_files=False))
    typed = analysis.typed[0] if analysis.typed else None
    if typed is None or any(d.is_error for d in analysis.diagnostics):
        return None
    one = np.zeros((1, 3))
    fragments = Fragments(np.zeros((1, 2)), one, one, one)
    values = evaluate_nodes(typed, fragments)[dict(typed.ir.outputs)["color"]]
    return tuple(float(v) for v in values[0])
