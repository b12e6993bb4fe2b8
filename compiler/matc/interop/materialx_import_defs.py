"""MaterialX node definitions (`<nodedef>`) as data: the ones a document holds
and those of MaterialX's own libraries, which `matc import` reads for the
inputs a document leaves at their defaults (MaterialX writes only what
differs) and for the order of a node's inputs (materialx_names pairs them
with ports by position). The libraries are the `materialx` package's data
files (`pip install 'matc[materialx]'`), read with this package's own XML
reader; the package is never imported.

    NodeDef("ND_multiply_float", "multiply", "float",
            (DefInput("in1", "float", "0.0"), DefInput("in2", "float", "1.0")), (("out", "float"),))
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Iterable
from dataclasses import dataclass

from matc.interop.materialx_import_xml import Element, XmlError, read_xml
from matc.syntax.source import Span

# The library files that define what `matc import` reads: the standard library
# and the surface shaders it maps (materialx_import_shading).
LIBRARY_FILES = (
    "stdlib/stdlib_defs.mtlx",
    "bxdf/standard_surface.mtlx",
    "bxdf/usd_preview_surface.mtlx",
    "bxdf/gltf_pbr.mtlx",
    "bxdf/open_pbr_surface.mtlx",
    "bxdf/disney_principled.mtlx",
)


# The nodegraphs that implement standard nodes (and glTF's texture nodes).
GRAPH_FILES = ("stdlib/stdlib_ng.mtlx", "bxdf/gltf_pbr.mtlx")
NOWHERE = Span(-1, -1)  # the span of an element of MaterialX's library


@dataclass(frozen=True)
class DefInput:
    name: str
    type: str
    value: str | None = None  # None: no value (a geometric default, or nothing)
    geomprop: str = ""  # defaultgeomprop: UV0, Nworld, ...


@dataclass(frozen=True)
class NodeDef:
    name: str  # ND_add_float
    node: str  # add
    type: str  # the output's type, or "multioutput"
    inputs: tuple[DefInput, ...]
    outputs: tuple[tuple[str, str], ...]  # (name, type)
    span_start: int = -1  # where a document's own nodedef starts; -1: a library's
    default_version: bool = False  # isdefaultversion: the one a node without `version` means

    def input(self, name: str) -> DefInput | None:
        return next((i for i in self.inputs if i.name == name), None)


Library = dict[str, list[NodeDef]]  # MaterialX node name -> its definitions


def definitions(elements: Iterable[Element], own: bool = False) -> list[NodeDef]:
    """The nodedefs among `elements`, inherited inputs merged in."""
    found = {e.get("name"): e for e in elements if e.tag == "nodedef"}
    return [_nodedef(e, found, own) for e in found.values()]


def _nodedef(element: Element, found: dict[str, Element], own: bool) -> NodeDef:
    inputs: dict[str, DefInput] = {}
    seen: set[str] = set()
    chain: list[Element] = []
    current: Element | None = element
    while current is not None and current.get("name") not in seen:  # a bounded walk
        seen.add(current.get("name"))
        chain.append(current)
        current = found.get(current.get("inherit"))
    for link in reversed(chain):  # the base's inputs first, overridden by the heir's
        for child in link.children:
            if child.tag == "input":
                inputs[child.get("name")] = _def_input(child)
    own_outputs = (
        tuple((c.get("name"), c.get("type")) for c in link.children if c.tag == "output")
        for link in chain
    )
    outputs = next((o for o in own_outputs if o), ())  # the nearest link's outputs
    type_ = outputs[0][1] if len(outputs) == 1 else ("multioutput" if outputs else "")
    start = element.span.start if own else -1
    default = element.get("isdefaultversion") == "true"
    name, node = element.get("name"), element.get("node")
    return NodeDef(name, node, type_, tuple(inputs.values()), outputs, start, default)


def _def_input(element: Element) -> DefInput:
    value = element.attrs.get("value")
    return DefInput(element.get("name"), element.get("type"), value, element.get("defaultgeomprop"))


def library_folder() -> str | None:
    """The installed `materialx` package's libraries folder, found without
    importing the package; None when it is not installed."""
    try:
        spec = importlib.util.find_spec("MaterialX")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    folder = os.path.join(list(spec.submodule_search_locations)[0], "libraries")
    return folder if os.path.isdir(folder) else None


def installed_library() -> Library | None:
    """MaterialX's own definitions, by node name; None without the package."""
    folder = library_folder()
    if folder is None:
        return None
    library: Library = {}
    for name in LIBRARY_FILES:
        try:
            with open(os.path.join(folder, name), encoding="utf-8") as handle:
                root = read_xml(handle.read())
        except (OSError, UnicodeDecodeError, XmlError):
            continue  # a library file missing or broken: its nodes are unknown
        for definition in definitions(root.children):
            library.setdefault(definition.node, []).append(definition)
    return library


def installed_graphs() -> dict[str, Element]:
    """MaterialX's own nodegraph implementations (stdlib_ng.mtlx), by the
    nodedef each implements; their elements carry no span (-1: not in the
    document, so a diagnostic about one is placed at the node that uses it)."""
    folder = library_folder()
    graphs: dict[str, Element] = {}
    for name in GRAPH_FILES if folder is not None else ():
        try:
            with open(os.path.join(str(folder), name), encoding="utf-8") as handle:
                root = read_xml(handle.read())
        except (OSError, UnicodeDecodeError, XmlError):
            continue
        graphs.update((e.get("nodedef"), e) for e in root.children if e.tag == "nodegraph")
    stack = list(graphs.values())
    while stack:
        element = stack.pop()
        element.span = NOWHERE
        stack.extend(element.children)
    return graphs


def pick(candidates: list[NodeDef], type_: str, given: dict[str, str]) -> NodeDef | None:
    """The definition of a node of output `type_` whose inputs best match the
    given ones (name -> type): MaterialX's typed variants (ND_add_color3,
    ND_add_color3FA) differ by their inputs' types."""
    typed = [d for d in candidates if d.type == type_] or candidates
    if not typed:
        return None

    def fit(definition: NodeDef) -> int:
        own = {i.name: i.type for i in definition.inputs}
        return sum(1 if own.get(n) == t else -2 if n not in own else 0 for n, t in given.items())

    return max(typed, key=lambda d: (fit(d), d.default_version))
