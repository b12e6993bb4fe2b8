"""Where each node of a checked material lives for `--target mtlx`: in the
material's own nodegraph, or in the body of a custom-node call, which is
written as a MaterialX `nodedef` and its `nodegraph` (matc.interop.materialx_export).

The IR has every call inlined: a body's nodes carry the innermost call's index
(`Node.call`) and `Material.calls[i].parent` says which call holds call i. A
*scope* is the material (-1) or one call; a node belongs to the scope of its
call, or, through its call's parents, to a *child* call of a scope (a call
whose parent is the scope), which that scope writes as one node, an instance:

    node twice(x: any) -> any { t = x + x  return t }
    c = twice(uv.x)          ->  nodes: uv (-1), uv.x (-1), t = add (call 0)
                                 the material's scope: uv, uv.x and call 0's instance

A port's value is the argument's node (outside the call) or, where the checker
promoted the argument or the call took the port's default, a node of the
call's own (`vec3(uv.x)`, `0.5`, `texcoord()`): such a node, with what it reads
inside the call, is *hoisted*: the caller computes it and passes it as the
input, so the body reads every port as its interface input. A default that
calls another custom node stays in the body (that port is then no input).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from matc import ir
from matc.diagnostics import Diagnostic
from matc.interop.materialx_export_xml import Definition, Element, Names, Value, vector_type
from matc.interop.materialx_names import BY_MATC, Name

OWN = -1  # child_call's answer for a node of the scope itself


def child_call(calls: tuple[ir.CallSite, ...], call: int, scope: int) -> int | None:
    """The call directly in `scope` whose body holds a node of call `call`:
    OWN where `call` is the scope itself, None where it lies outside."""
    child = OWN
    while call != scope:
        if call == -1:
            return None
        child, call = call, calls[call].parent
    return child


@dataclass(frozen=True)
class Ports:
    """A call's inputs as its body reads them: each port's node and name (the
    first port of a node names it), and the nodes the caller computes."""

    names: dict[int, str]
    hoisted: frozenset[int]


def call_ports(material: ir.Material, index: int) -> Ports:
    call = material.calls[index]
    names: dict[int, str] = {}
    hoisted: set[int] = set()
    for name, node in call.ports:
        if node < 0:
            continue
        if child_call(material.calls, material.nodes[node].call, index) is None:
            names.setdefault(node, name)  # the argument itself
            continue
        computed = _inside(material, node, index)
        if computed is not None:
            names.setdefault(node, name)
            hoisted |= computed
    return Ports(names, frozenset(hoisted))


def _inside(material: ir.Material, node: int, index: int) -> set[int] | None:
    """The call's own nodes a port's value reads (itself included), or None
    where one of them lies in a call the body makes (it stays in the body)."""
    found: set[int] = set()
    stack = [node]
    while stack:
        at = stack.pop()
        if at in found:
            continue
        owner = child_call(material.calls, material.nodes[at].call, index)
        if owner is None:
            continue  # the caller's: an argument the promotion reads
        if owner != OWN:
            return None
        found.add(at)
        stack.extend(material.nodes[at].args)
    return found


def children(material: ir.Material) -> dict[int, list[int]]:
    """Each scope's child calls, in call order."""
    found: dict[int, list[int]] = {}
    for index, call in enumerate(material.calls):
        found.setdefault(call.parent, []).append(index)
    return found


class Body(Protocol):
    """What writes one call's nodegraph (materialx_export's graph)."""

    elements: list[Element]
    problems: list[Diagnostic]

    def body(self, outputs: list[tuple[str, int]]) -> tuple[tuple[str, Value], ...]: ...


BodyWriter = Callable[["Definitions", int, dict[int, str]], Body]


class Definitions:
    """The document's custom-node definitions, each written once (by its
    node, types and body), callees before their callers."""

    def __init__(self, material: ir.Material, out_dir: str, body: BodyWriter) -> None:
        self.m = material
        self.out_dir = out_dir
        self.body = body  # the writer of one call's nodegraph
        self.names = Names()  # the definitions' stems, apart from the material's
        self.names.taken.add(material.name)
        self.written: list[Definition] = []
        self.problems: list[Diagnostic] = []
        self.children = children(material)
        self.ports = [call_ports(material, i) for i in range(len(material.calls))]
        self.mapped = _mapped_calls(material, self.ports)
        self._by_call: dict[int, Definition] = {}
        self._by_key: dict[tuple[object, ...], Definition] = {}

    def definition(self, index: int) -> Definition:
        """Call `index`'s definition (written the first time its node, types
        and body are seen)."""
        if index not in self._by_call:
            self._by_call[index] = self._defined(index)
        return self._by_call[index]

    def _defined(self, index: int) -> Definition:
        call = self.m.calls[index]
        ports = self.ports[index]
        graph = self.body(self, index, ports.names)
        results = graph.body([(name or "out", node) for name, node in call.outputs if node >= 0])
        self.problems += graph.problems
        inputs = tuple(
            (name, vector_type(self.m.nodes[node].width))
            for name, node in call.ports
            if ports.names.get(node) == name
        )
        key = (call.node, inputs, tuple(graph.elements), tuple(results))
        found = self._by_key.get(key)
        if found is None:
            stem = self.names.fresh(f"matc_{call.node}_{_type_stem(results)}")
            found = Definition(stem, call.node, inputs, tuple(graph.elements), results, {})
            self._by_key[key] = found
            self.written.append(found)
        for name, node in call.ports:  # a default the call took: a constant of its own
            taken = self.m.nodes[node] if node >= 0 else None
            if taken is not None and taken.op == ir.CONST and taken.call == index:
                found.defaults.setdefault(name, taken.value)
        return found


def _type_stem(results: tuple[tuple[str, Value], ...]) -> str:
    return results[0][1].type if len(results) == 1 else "multioutput"


def _mapped_calls(material: ir.Material, ports: list[Ports]) -> dict[int, Name]:
    """The custom-node calls written as one MaterialX node, by call: a std
    node the table maps, with one result that is still computed (a result the
    language decided to a constant is that constant) and every port an input
    (none a default that calls another node)."""
    mapped: dict[int, Name] = {}
    for index, call in enumerate(material.calls):
        entry = BY_MATC.get(call.node)
        if entry is None or len(call.outputs) != 1 or call.outputs[0][1] < 0:
            continue
        result = material.nodes[call.outputs[0][1]]
        inputs = all(node in ports[index].names for _, node in call.ports if node >= 0)
        inside = child_call(material.calls, result.call, index) is not None
        if result.op != ir.CONST and inputs and inside:
            mapped[index] = entry
    return mapped
