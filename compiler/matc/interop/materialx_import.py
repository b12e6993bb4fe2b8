"""A MaterialX document (`.mtlx`) as `.mat` text: `matc import FILE.mtlx`.

    import_materialx(text, "wood.mtlx")  ->  Imported(text=".mat text", diagnostics=(...), source)

What becomes what (docs/materialx.md has the whole table):
- a `<surfacematerial>` (or a surface shader no material uses) is a material,
  its shader's inputs mapped onto `pbr`'s or `unlit`'s fields
  (materialx_import_shading, materialx_import_surface); the nodegraphs and
  nodes it reaches are its bindings (materialx_import_nodes), a nodegraph's
  interface inputs its params; a standard node `.mat` has no node for but
  MaterialX builds as a nodegraph (tiledimage) is written through that graph;
- a nodegraph nothing uses is an unlit material showing its first output;
- a `<nodedef>` with a nodegraph implementation is a custom node
  (`node name(port: type = default, ...) -> type`), its inputs the ports;
- whatever is not imported (a node, a type, an input, a connection to nothing,
  a cycle) is a diagnostic at its element, with a placeholder in its place
  (a param or constant of its type, after a comment), and the rest is imported.

The text is then analysed as any `.mat` file (so every rule of the language
is judged in one place); an error there is reported at the MaterialX element
the statement came from, and then nothing is written. A document that is not
MaterialX (malformed XML, a DTD, too large, too deep) gives E041 and no text.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

from matc.diagnostics import Diagnostic, sort_diagnostics
from matc.driver import CompileOptions, analyse
from matc.interop.library import signatures
from matc.interop.materialx_import_defs import (
    Library,
    NodeDef,
    definitions,
    installed_graphs,
    installed_library,
    pick,
)
from matc.interop.materialx_import_nodes import Block
from matc.interop.materialx_import_shading import SHADERS
from matc.interop.materialx_import_surface import SurfaceWriter
from matc.interop.materialx_import_text import (
    NOT_NODES,
    Context,
    Custom,
    Region,
    file_text,
    region_of,
    safe_name,
    unported,
    value_text,
)
from matc.interop.materialx_import_xml import Element, XmlError, read_xml
from matc.interop.materialx_names import WIDTHS
from matc.ir.nodes import BY_NAME
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import type_name
from matc.syntax.lexer import keywords
from matc.syntax.printer import format_file
from matc.syntax.source import Source, Span
from matc.syntax.unparse import fresh_name

# Top-level elements that `.mat` has nothing for, each reported with why.
_GEOMETRY = ".mat materials do not see geometry"
NOT_IMPORTED: dict[str, str] = {
    **dict.fromkeys(("look", "collection", "geominfo", "propertyset", "variantset"), _GEOMETRY),
    **dict.fromkeys(("typedef", "unittypedef"), ".mat has its own types"),
    # another file named by an untrusted one is not opened: import that file itself
    "xi:include": "matc import reads no other file (import the included one on its own)",
}
MATERIAL = "surfacematerial"


@dataclass(frozen=True)
class Imported:
    """The `.mat` text ("" when nothing can be written) and the diagnostics,
    whose spans lie in `source` (the `.mtlx`)."""

    text: str
    diagnostics: tuple[Diagnostic, ...]
    source: Source

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.diagnostics)


Line = tuple[str, Span]  # a line of the `.mat` text and the element it came from


def import_materialx(
    text: str,
    path: str,
    library: Library | None = None,
    out_dir: str | None = None,
    graphs: dict[str, Element] | None = None,
) -> Imported:
    """`text` (the contents of the `.mtlx` at `path`) as `.mat` text; `library`
    is MaterialX's definitions (None: the installed `materialx` package's);
    `out_dir`, where the `.mat` goes: relative file names (relative to the
    `.mtlx`'s folder in MaterialX) are rewritten relative to it (None: as
    written); `graphs`, MaterialX's nodegraph implementations, written in
    place of a node `.mat` has none for (None: the installed package's where
    `library` is None too, else none)."""
    source = Source(path, text)
    try:
        root = read_xml(text)
    except XmlError as error:
        at = Span(error.offset, error.offset + 1)
        return Imported("", (Diagnostic("E041", at, error.message),), source)
    if root.tag != "materialx":
        message = f"not a MaterialX document: the root element is <{root.tag}>, not <materialx>"
        return Imported("", (Diagnostic("E041", root.span, message),), source)
    found = installed_library() if library is None else library
    if graphs is None:
        graphs = installed_graphs() if library is None else {}
    relocate = _relocation(path, out_dir)
    document = _Document(root, found if found is not None else {}, relocate, graphs)
    if not found:  # a note on every diagnostic: defaults may be what is missing
        note = "MaterialX's node definitions are not installed (pip install 'matc[materialx]')"
        document.notes.append(note)
    lines = document.lines()
    if not lines:
        message = "the document has no material, surface shader, nodegraph or nodedef to import"
        document.report("E042", root, message)
        return Imported("", tuple(document.diagnostics()), source)
    return _checked(source, lines, document.diagnostics())


def _unconnected(child: Element) -> bool:
    """A shader input of a material that names no shader: an empty value."""
    connections = ("nodename", "nodegraph", "output", "interfacename")
    return not child.get("value") and not any(child.get(a) for a in connections)


def _relocation(path: str, out_dir: str | None) -> Callable[[str], str]:
    if out_dir is None:
        return lambda name: name
    base = os.path.dirname(os.path.abspath(path))

    def relocate(name: str) -> str:
        if os.path.isabs(name):
            return name
        moved = os.path.relpath(os.path.join(base, name), os.path.abspath(out_dir))
        return moved.replace(os.sep, "/")

    return relocate


class _Document:
    def __init__(
        self,
        root: Element,
        library: Library,
        relocate: Callable[[str], str],
        graphs: dict[str, Element],
    ) -> None:
        self.root = root
        self.problems: dict[Diagnostic, None] = {}
        self.notes: list[str] = []
        self.keywords = keywords()
        self.own_defs = {d.name: d for d in definitions(root.children, own=True)}
        self.def_elements = {e.get("name"): e for e in root.children if e.tag == "nodedef"}
        self.regions = self._regions()
        self.implementations = self._implementations()
        self.customs: dict[str, Custom] = {}  # nodedef name -> custom node, as called
        merged = dict(library)
        self.context = Context(
            self.regions, merged, signatures(), self._custom, self.report, relocate, graphs
        )

    def report(self, code: str, element: Element, message: str) -> None:
        self.problems[Diagnostic(code, element.span, message, tuple(self.notes))] = None

    def diagnostics(self) -> list[Diagnostic]:
        return list(self.problems)

    # ---- the document's parts ----

    def _regions(self) -> dict[str, Region]:
        top = Region("", self.root)
        regions = {"": top}
        for element in self.root.children:
            if element.tag == "nodegraph":
                regions[element.get("name")] = region_of(element)
            elif element.tag == "output":
                top.outputs[element.get("name")] = element
            elif element.tag in NOT_IMPORTED:
                message = f"<{element.tag}> is not imported: {NOT_IMPORTED[element.tag]}"
                self.report("E042", element, message)
            elif element.tag not in NOT_NODES:
                top.nodes[element.get("name")] = element
        return regions

    def _implementations(self) -> dict[str, Region]:
        """nodedef name -> the nodegraph that implements it."""
        found = {r.element.get("nodedef"): r for r in self.regions.values() if r.name}
        for element in self.root.children:
            if element.tag == "implementation" and element.get("nodegraph") in self.regions:
                found[element.get("nodedef")] = self.regions[element.get("nodegraph")]
        found.pop("", None)
        names = [n for n in self.own_defs if n in found]  # the document's order
        for name in [n for n in names if not self._typed_outputs(self.own_defs[n])]:
            message = f"nodedef '{name}' has no output of a type .mat has: it is not imported"
            self.report("E043", self.def_elements[name], message)
            names.remove(name)
        return {name: found[name] for name in names}

    def _typed_outputs(self, definition: NodeDef) -> list[tuple[str, str]]:
        return [(o, t) for o, t in definition.outputs if t in WIDTHS]

    def _custom(self, element: Element) -> Custom | None:
        """The document's custom node a MaterialX node calls, if it is one."""
        candidates = [d for d in self.own_defs.values() if d.node == element.tag]
        candidates = [d for d in candidates if d.name in self.implementations]
        if element.get("nodedef") in self.implementations:
            candidates = [self.own_defs[element.get("nodedef")]]
        given = {c.get("name"): c.get("type") for c in element.children if c.tag == "input"}
        candidates = [d for d in candidates if d.type == element.get("type") and _takes(d, given)]
        definition = pick(candidates, element.get("type"), given)
        if definition is None:
            return None
        if definition.name not in self.customs:
            self.customs[definition.name] = Custom(self._custom_name(definition), definition)
        return self.customs[definition.name]

    def _custom_name(self, definition: NodeDef) -> str:
        alike = [d for d in self.own_defs.values() if d.node == definition.node]
        stem = definition.node if len(alike) == 1 else definition.name.removeprefix("ND_")
        name = safe_name(stem, self.keywords)
        if name in BY_NAME or name in self.context.signatures:
            return f"mx_{name}"  # a built-in's name is E036; a std node's would clash too
        return name

    # ---- the text ----

    def lines(self) -> list[Line]:
        for name in self.implementations:  # each custom node, called or not, in order
            definition = self.own_defs[name]
            self.customs[name] = Custom(self._custom_name(definition), definition)
        materials = self._materials()
        bodies: list[Line] = []
        done: set[str] = set()
        while len(done) < len(self.customs):  # a body may call customs not seen yet
            for name, custom in list(self.customs.items()):
                if name not in done:
                    done.add(name)
                    bodies += [("", Span(0, 0)), *self._custom_lines(custom)]
        imports = [(f'import "{p}"', Span(0, 0)) for p in sorted(self.context.imports)]
        return [*imports, *bodies, *materials]

    def _materials(self) -> list[Line]:
        out: list[Line] = []
        top = self.regions[""]
        shaders_used: set[str] = set()
        for element in top.nodes.values():
            if element.tag == MATERIAL:
                shader = self._shader_of(element)
                if shader is not None:
                    shaders_used.add(shader.get("name"))
                out += self._material(element, shader)
        for element in top.nodes.values():
            if element.tag in SHADERS and element.get("name") not in shaders_used:
                out += self._material(element, element)
        out += self._graph_materials()
        return out

    def _shader_of(self, material: Element) -> Element | None:
        """The material's surface shader; every other input it connects (a
        displacement shader), before or after it, is E044."""
        shader: Element | None = None
        for child in material.children:
            if child.tag != "input" or _unconnected(child):
                continue  # `value=""`: nothing there (OpenPBR's examples' displacement)
            if child.get("name") != "surfaceshader":
                self.report(
                    "E044", child, f"input '{child.get('name')}' of <{MATERIAL}> is not imported"
                )
            elif shader is None:
                shader = self.regions[""].nodes.get(child.get("nodename"))
                if shader is None:
                    self.report("E045", child, f"nodename '{child.get('nodename')}' names nothing")
        return shader

    def _material(self, element: Element, shader: Element | None) -> list[Line]:
        block = Block(self.context, set(), self.keywords, params=True)
        settings: list[str] = []
        fields: list[tuple[str, str]] = []
        if shader is not None:
            entry = SHADERS.get(shader.tag)
            if entry is None or entry.shading not in SHADING_MODELS:
                message = f"surface shader <{shader.tag}> is not imported: .mat maps "
                mapped = [n for n, e in SHADERS.items() if e.shading in SHADING_MODELS]
                self.report("E042", shader, message + ", ".join(mapped))
            else:
                settings, fields = SurfaceWriter(self.context, block, shader, entry).run()
        block.run()
        return self._material_lines(element, block, settings, fields)

    def _material_lines(
        self,
        element: Element,
        block: Block,
        settings: list[str],
        fields: list[tuple[str, str]],
        kept: list[Line] = [],  # noqa: B006 (read only)
    ) -> list[Line]:
        at = element.span
        name = safe_name(element.get("name"), self.keywords)
        lines: list[Line] = [
            ("", at),
            (f'/// MaterialX <{element.tag} name="{element.get("name")}">', at),
        ]
        lines.append((f"material {name} {{", at))
        lines += [(s, at) for s in settings] + [(p, at) for p in block.params]
        lines += self._bindings(block, params=True) + kept
        lines.append(("output {", at))
        lines += [(f"{field} = {text}", at) for field, text in fields]
        lines += [("}", at), ("}", at)]
        return lines

    def _bindings(self, block: Block, params: bool) -> list[Line]:
        out: list[Line] = []
        for key in sorted(block.exprs, key=block.order):
            element = block.origin(key)
            name = block.names[key]
            if key in block.notes:
                out.append((f"// {block.notes[key]}", element.span))
                if params:
                    width = WIDTHS.get(block.element(key).get("type"), 1)
                    out.append((f"param {name}: {type_name(width)}", element.span))
                    continue
            out.append((f"{name} = {block.exprs[key]}", element.span))
        return out

    def _graph_materials(self) -> list[Line]:
        """A nodegraph nothing uses nor implements: an unlit material of its first output."""
        used = {c.get("nodegraph") for e in self.root.children for c in _inputs(e)}
        implementing = {r.name for r in self.implementations.values()}
        out: list[Line] = []
        for region in self.regions.values():
            if not region.name or region.name in used | implementing or not region.outputs:
                continue
            block = Block(self.context, set(), self.keywords, params=True)
            shown = [(o, block.connection(region, o)) for o in region.outputs.values()]
            block.run()
            color = shown[0][1]
            fields = [("color", color)] if color is not None else []
            kept = self._kept_outputs(block, shown[1:])
            out += self._material_lines(region.element, block, ["shading unlit"], fields, kept)
        return out

    def _kept_outputs(self, block: Block, outputs: list[tuple[Element, str | None]]) -> list[Line]:
        """The outputs past the first, each a binding named after it (unused, so
        left out of the shader, but kept in the text)."""
        lines: list[Line] = []
        for element, text in outputs:
            if text is None:
                continue
            name = safe_name(element.get("name"), self.keywords)
            name = name if block.take(name) else fresh_name(name, block.taken)
            lines.append((f"{name} = {text}", element.span))
        return lines

    def _custom_lines(self, custom: Custom) -> list[Line]:
        definition = custom.definition
        element = self.def_elements[definition.name]
        region = self.implementations[definition.name]
        block = Block(self.context, set(), self.keywords, params=False)
        ports = self._ports(definition, element, region, block)
        outputs = self._typed_outputs(definition)
        results = [
            (o, block.connection(region, region.outputs[o]))
            for o, _ in outputs
            if o in region.outputs
        ]
        block.run()
        at = element.span
        head = f"node {custom.name}({', '.join(ports)}) -> {self._result(outputs)} {{"
        lines: list[Line] = [(f'/// MaterialX <nodedef name="{definition.name}">', at), (head, at)]
        lines += self._bindings(block, params=False)
        lines += self._return(results, element)
        lines.append(("}", at))
        return lines

    def _ports(
        self, definition: NodeDef, element: Element, region: Region, block: Block
    ) -> list[str]:
        ports = []
        for port in definition.inputs:
            name = safe_name(port.name, self.keywords)
            block.take(name)
            if port.type == "filename":  # a file is no port: the path is the node's
                given = Element(
                    "input", {"type": port.type, "value": port.value or ""}, [], element.span
                )
                block.interface[(region.name, port.name)] = file_text(self.context, region, given)
                continue
            if port.type not in WIDTHS:
                declared = Element("input", {"name": port.name}, [], element.span)
                text = unported(self.report, declared, port.type, port.value)
                block.interface[(region.name, port.name)] = text
                continue
            block.interface[(region.name, port.name)] = name
            default = value_text(port.type, port.value) if port.value is not None else None
            if port.geomprop == "UV0":  # the only geometric default .mat has a node for
                default = "texcoord()"
            default = default or value_text(port.type, ",".join(["0"] * WIDTHS[port.type]))
            ports.append(f"{name}: {type_name(WIDTHS[port.type])} = {default}")
        return ports

    def _result(self, outputs: list[tuple[str, str]]) -> str:
        if len(outputs) == 1:
            return type_name(WIDTHS[outputs[0][1]])
        named = (f"{safe_name(o, self.keywords)}: {type_name(WIDTHS[t])}" for o, t in outputs)
        return f"({', '.join(named)})"

    def _return(self, results: list[tuple[str, str | None]], element: Element) -> list[Line]:
        at = element.span
        texts = [(o, t if t is not None else "0") for o, t in results]
        if len(texts) == 1:
            return [(f"return {texts[0][1]}", at)]
        fields = " ".join(f"{safe_name(o, self.keywords)} = {t}" for o, t in texts)
        return [(f"return {{ {fields} }}", at)]


def _takes(definition: NodeDef, given: dict[str, str]) -> bool:
    """Whether the definition has every given input, of the given type (as
    MaterialX tells ND_noise2d_color3 from ND_noise2d_color3FA)."""
    own = {i.name: i.type for i in definition.inputs}
    return all(own.get(name) == type_ for name, type_ in given.items())


def _inputs(element: Element) -> list[Element]:
    """Every input below `element` (a node's, or a nodegraph's nodes')."""
    found = [c for c in element.children if c.tag == "input"]
    for child in element.children:
        found += [c for c in child.children if c.tag == "input"]
    return found


def _checked(source: Source, lines: list[Line], problems: list[Diagnostic]) -> Imported:
    """The text formatted by fmt after the analysis found no error; else the
    analysis's errors, at the elements their lines came from."""
    text = "\n".join(line for line, _ in lines) + "\n"
    analysis = analyse(Source("<import>", text), CompileOptions(check_files=False))
    errors = [d for d in analysis.diagnostics if d.is_error]
    origin = _Origins(text, lines)
    located = [origin.located(d) for d in errors]
    everything = tuple(sort_diagnostics(dict.fromkeys([*problems, *located])))
    if errors:
        return Imported("", everything, source)
    return Imported(format_file(analysis.tree, text), everything, source)  # the tree parsed once


class _Origins:
    def __init__(self, text: str, lines: list[Line]) -> None:
        self.source = Source("<import>", text)
        self.lines = lines

    def located(self, diagnostic: Diagnostic) -> Diagnostic:
        inside = min(diagnostic.span.start, len(self.source.text))  # not an imported std file
        line, _ = self.source.line_col(inside)
        text, span = self.lines[min(line, len(self.lines)) - 1]
        notes = (*diagnostic.notes, f"in the imported .mat: {text.strip()}")
        return Diagnostic(diagnostic.code, span, diagnostic.message, notes)
