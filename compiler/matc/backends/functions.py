"""Which custom-node calls a backend writes as one function, target-neutral.

Resolve inlined every call and the passes optimised across call boundaries
(folding, CSE, narrowing), so two calls of one node need not compute the same
thing any more. After the passes each call's live nodes (its members: the
nodes whose call chain holds it, less constants, params and texture
coordinates, which any scope writes alike) are compared in a canonical form:
op, width, attr and value of each member, its arguments as members by
position, constants by value and inputs (values entering from outside) by
first use, the nested calls by first appearance, and which members are read
outside (its results). Calls of one node with the same form are one function
when there are two or more of them; a call that is alone, or whose members an
outside node reads before its last member (a CSE'd value it shares), stays
inline.

    x = screen(a, b)  y = screen(c, d)  ->  float screen(float a, float b) {...}
                                             x = screen(a, b); y = screen(c, d)

A writer walks a scope's steps (`Plan.steps`): the main scope's nodes, or a
function's members, with each call written as a function standing at its
last member. A function's body is written from the first call reached, so
the order is the order of use and callees come before their callers.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

from matc import ir
from matc.ir.types import type_name
from matc.syntax.source import Span

# Kinds no function holds: written once where they are (constants, params) or
# passed in (a texture coordinate, which WGSL and HLSL read from fs_main's input).
OUTSIDE = frozenset({ir.CONST, ir.PARAM, ir.TEXCOORD})
MAIN = -1  # the scope of the material's own nodes


@dataclass(frozen=True)
class Group:
    """One call's nodes after the passes."""

    call: int
    members: tuple[int, ...]  # node indices, in order
    inputs: tuple[int, ...]  # nodes read from outside, by first use
    results: tuple[int, ...]  # members read outside, in order
    read_inside: tuple[bool, ...]  # per result: whether a member reads it too

    @property
    def at(self) -> int:
        """Where the call stands: its last member."""
        return self.members[-1]


@dataclass(frozen=True)
class Function:
    """One function: what each target declares (names are wanted, not allocated)."""

    wanted: str  # the node's name, with a width suffix when it has several forms
    node: str  # the custom node's name
    doc: str  # its /// comment
    definition: Span  # its name in its definition
    parameters: tuple[str, ...]  # one per input
    widths: tuple[int, ...]  # each parameter's
    results: tuple[str, ...]  # one per result
    result_widths: tuple[int, ...]


class Step(NamedTuple):
    """A scope's next thing to write: a node, or a call written as a function."""

    node: int  # the node's index; -1 for a call
    call: int  # the call's index; -1 for a node


@dataclass(frozen=True)
class Plan:
    material: ir.Material
    groups: dict[int, Group]  # the calls written as functions, by call index
    function_of: dict[int, int]  # call index -> index into functions
    functions: tuple[Function, ...]  # in material order of first call
    chains: tuple[tuple[int, ...], ...]  # per node: its calls, outermost first

    def __bool__(self) -> bool:
        return bool(self.groups)

    def steps(self, scope: int = MAIN) -> Iterator[Step]:
        """What to write in a scope (MAIN, or a call written as a function), in order."""
        nodes = self.material.nodes
        indices = range(len(nodes)) if scope == MAIN else self.groups[scope].members
        for index in indices:
            inner = MAIN if nodes[index].op in OUTSIDE else self._inner(index, scope)
            if inner == MAIN:
                yield Step(index, -1)
            elif index == self.groups[inner].at:
                yield Step(-1, inner)

    def _inner(self, index: int, scope: int) -> int:
        """The outermost call written as a function that holds the node within `scope`."""
        chain = self.chains[index]
        start = 0 if scope == MAIN else chain.index(scope) + 1
        return next((c for c in chain[start:] if c in self.groups), MAIN)


def plan_functions(material: ir.Material, enabled: bool = True) -> Plan:
    """Which calls of `material` (after its passes) are written as functions."""
    if not enabled or not material.calls:
        return Plan(material, {}, {}, (), ())
    chains = _chains(material)
    groups = _groups(material, chains)
    keyed: dict[tuple[object, ...], list[Group]] = {}
    for group in groups:
        keyed.setdefault(_key(material, group, chains), []).append(group)
    shared = [same for same in keyed.values() if len(same) > 1]
    shared.sort(key=lambda same: same[0].at)
    functions = _functions(material, [same[0] for same in shared])
    return Plan(
        material,
        {g.call: g for same in shared for g in same},
        {g.call: index for index, same in enumerate(shared) for g in same},
        functions,
        chains,
    )


def _chains(material: ir.Material) -> tuple[tuple[int, ...], ...]:
    calls = material.calls
    by_call: dict[int, tuple[int, ...]] = {MAIN: ()}
    for index, site in enumerate(calls):  # outermost first: a parent comes before
        by_call[index] = (*by_call.get(site.parent, ()), index)
    return tuple(by_call.get(node.call, ()) for node in material.nodes)


def _groups(material: ir.Material, chains: tuple[tuple[int, ...], ...]) -> list[Group]:
    """Each call's group, for the calls that can stand as one function."""
    members: dict[int, list[int]] = {}
    for index, node in enumerate(material.nodes):
        if node.op not in OUTSIDE:
            for call in chains[index]:
                members.setdefault(call, []).append(index)
    readers = _readers(material)
    groups = (_group(material, readers, call, tuple(m)) for call, m in sorted(members.items()))
    return [g for g in groups if g is not None]


def _readers(material: ir.Material) -> list[list[int]]:
    """Per node, the nodes that read it; len(nodes) stands for the main node."""
    readers: list[list[int]] = [[] for _ in material.nodes]
    for index, node in enumerate(material.nodes):
        for arg in node.args:
            readers[arg].append(index)
    for _, output in material.outputs:
        readers[output].append(len(material.nodes))
    return readers


def _group(
    material: ir.Material, readers: list[list[int]], call: int, members: tuple[int, ...]
) -> Group | None:
    """None when an outside node reads a member before the call's last member:
    it could not wait for the call."""
    nodes = material.nodes
    inside = frozenset(members)
    last = members[-1]
    inputs: dict[int, None] = {}
    results: list[int] = []
    read_inside: list[bool] = []
    for index in members:
        for arg in nodes[index].args:
            if arg not in inside and nodes[arg].op != ir.CONST:
                inputs.setdefault(arg)
        outside = [r for r in readers[index] if r not in inside]
        if any(r < last for r in outside):
            return None
        if outside:
            results.append(index)
            read_inside.append(len(outside) < len(readers[index]))
    if not results:
        return None
    return Group(call, members, tuple(inputs), tuple(results), tuple(read_inside))


def _key(
    material: ir.Material, group: Group, chains: tuple[tuple[int, ...], ...]
) -> tuple[object, ...]:
    """The group's canonical form: equal for calls that compute the same from
    their inputs. An argument is a member by position (>= 0), an input by
    first use (< 0), or a constant's (width, value)."""
    nodes = material.nodes
    code: dict[int, object] = {m: position for position, m in enumerate(group.members)}
    code.update((n, -1 - position) for position, n in enumerate(group.inputs))
    results = frozenset(group.results)
    nested: dict[int, int] = {}
    site = material.calls[group.call]
    form: list[object] = [site.node, site.definition]
    for index in group.members:
        node = nodes[index]
        args = tuple(code[a] if a in code else (nodes[a].width, nodes[a].value) for a in node.args)
        chain = chains[index]
        path: tuple[int, ...] = ()
        if chain[-1] != group.call:  # inside a nested call: which one, by first appearance
            inner = chain[chain.index(group.call) + 1 :]
            path = tuple(nested.setdefault(c, len(nested)) for c in inner)
        form.append((node.op, node.width, node.attr, node.value, args, path, index in results))
    return tuple(form)


def _functions(material: ir.Material, firsts: list[Group]) -> tuple[Function, ...]:
    counts: dict[str, int] = {}
    for group in firsts:
        name = material.calls[group.call].node
        counts[name] = counts.get(name, 0) + 1
    return tuple(_function(material, g, counts[material.calls[g.call].node] > 1) for g in firsts)


def _function(material: ir.Material, group: Group, suffixed: bool) -> Function:
    site = material.calls[group.call]
    nodes = material.nodes
    widths = tuple(nodes[i].width for i in group.inputs)
    wanted = site.node
    if suffixed:  # a generic node at several widths: one function per signature
        wanted += "_" + "_".join(dict.fromkeys(type_name(w) for w in widths) or ("void",))
    return Function(
        wanted,
        site.node,
        site.doc,
        site.definition,
        _parameters(material, group),
        widths,
        _results(material, group),
        tuple(nodes[r].width for r in group.results),
    )


def _parameters(material: ir.Material, group: Group) -> tuple[str, ...]:
    """Each input's wanted name: the port it came in by, else its own name."""
    nodes = material.nodes
    by_input: dict[int, str] = {}
    for port, value in material.calls[group.call].ports:
        if value < 0:
            continue
        node = nodes[value]
        if node.op in ir.VECTORS and len(set(node.args)) == 1:  # the port widened its value
            value = node.args[0]
        by_input.setdefault(value, port)
    return tuple(by_input.get(i) or _own_name(nodes[i]) for i in group.inputs)


def _own_name(node: ir.Node) -> str:
    if node.name:
        return node.name
    return "texcoord" if node.op == ir.TEXCOORD else f"{node.op}_value"


def _results(material: ir.Material, group: Group) -> tuple[str, ...]:
    """Each result's wanted name: the output it is, else the value's kind."""
    by_node = {n: name for name, n in material.calls[group.call].outputs if n >= 0}
    nodes = material.nodes
    names = [by_node.get(r, f"{nodes[r].op}_value") for r in group.results]
    return tuple(name or "result" for name in names)  # "": the node's one result
