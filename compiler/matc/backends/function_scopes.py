"""Writing a fragment stage's scopes: the entry point's and each custom node's
function (matc.backends.functions plans which), the same in every target.

A writer walks the main scope's steps; a call planned as a function writes the
function's body the first time one is reached (from that call's members, its
inputs bound to the parameters' names, each nested call the same way), then
stands as one call in the scope that reached it. The target gives only its
text: a value's spelling, locals, the function's head and its calls.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Generic, TypeVar

from matc import ir
from matc.backends.functions import MAIN, Function, Group, Plan
from matc.backends.names import Namer, comment_text
from matc.backends.plan import How, Placement, line_comment, located, origin
from matc.syntax.source import SourceMap

V = TypeVar("V")
INDENT = "    "


@dataclass(frozen=True)
class Declared:
    """A function as its target writes it: allocated names, body lines."""

    function: Function
    name: str
    parameters: tuple[str, ...]
    results: tuple[str, ...]  # the outputs' names when there are several
    struct: str  # the struct that holds them, where the target returns one ("" if not)
    body: tuple[str, ...]
    returned: str  # the single result's expression ("" with several)
    returned_at: str  # its line comment


class FunctionScopes(ABC, Generic[V]):
    """The walk over scopes; `values` holds each node's value in the scope written."""

    m: ir.Material
    sources: SourceMap
    names: Namer
    plan: tuple[Placement, ...]
    functions: Plan
    values: list[V]
    body: list[str]
    function_lines: list[str]
    scopes: _Names
    # whether a function with several outputs returns a struct (WGSL) rather
    # than setting out parameters: its name is taken with the globals
    result_structs: ClassVar[bool] = False

    # ---- what each target writes ----

    @abstractmethod
    def _node(self, index: int, node: ir.Node) -> V: ...

    @abstractmethod
    def _expression(self, node: ir.Node) -> V: ...

    @abstractmethod
    def _named(self, name: str) -> V:
        """The value of a local or parameter."""

    @abstractmethod
    def _text(self, value: V) -> str: ...

    @abstractmethod
    def _local_line(self, name: str, width: int, text: str) -> str: ...

    @abstractmethod
    def _output_line(self, name: str, width: int, text: str) -> str:
        """A function's output, one of several, set to its value."""

    @abstractmethod
    def _function(self, declared: Declared) -> list[str]:
        """The function's text, from its head to its closing brace."""

    @abstractmethod
    def _several(
        self, name: str, args: list[str], function: Function, outputs: tuple[str, ...]
    ) -> tuple[list[str], list[V]]:
        """A call of a function with several outputs (named `outputs` in it):
        its lines (names from `self.names`), and each output's value after them."""

    # ---- the walk ----

    def _walk(self, scope: int = MAIN, outputs: tuple[str, ...] = ()) -> None:
        if not self.functions.groups:
            values, write = self.values, self._node  # the common case: one scope
            for index, node in enumerate(self.m.nodes):
                values[index] = write(index, node)
            return
        if scope == MAIN:
            self.scopes = _Names(self.names, self.plan, self.functions, self.result_structs)
        group = None if scope == MAIN else self.functions.groups[scope]
        nodes = self.m.nodes
        for step in self.functions.steps(scope):
            if step.call >= 0:
                self._invoke(step.call)
            elif group is not None and step.node in group.results:
                self._result(group, step.node, outputs)
            else:
                self.values[step.node] = self._node(step.node, nodes[step.node])

    def _constant_name(self, index: int, placement: Placement) -> str:
        """A named constant's name (taken with the globals where there are functions)."""
        if self.functions.groups:
            return self.scopes.constants[index]
        return self.names.allocate(placement.wanted)

    def _result(self, group: Group, index: int, outputs: tuple[str, ...]) -> None:
        """A member read outside: an output set, or the value returned."""
        node = self.m.nodes[index]
        value = self._expression(node)
        position = group.results.index(index)
        at = line_comment(*located(self.sources, node.span))
        if outputs:
            self.body.append(
                self._output_line(outputs[position], node.width, self._text(value)) + at
            )
            value = self._named(outputs[position])
        elif group.read_inside[position]:
            function = self.functions.functions[self.functions.function_of[group.call]]
            name = self.names.allocate(function.results[position])
            self.body.append(self._local_line(name, node.width, self._text(value)) + at)
            value = self._named(name)
        self.values[index] = value

    def _invoke(self, call: int) -> None:
        number = self.functions.function_of[call]
        name = self.scopes.functions[number]
        if number not in self.scopes.defined:
            self._define(number, call)
        group = self.functions.groups[call]
        function = self.functions.functions[number]
        args = [self._text(self.values[i]) for i in group.inputs]
        at = line_comment(*located(self.sources, self.m.calls[call].span))
        if len(group.results) > 1:
            lines, values = self._several(name, args, function, self.scopes.outputs[number])
            self.body += [*lines[:-1], lines[-1] + at]
            for index, value in zip(group.results, values, strict=True):
                self.values[index] = value
            return
        result = self.m.nodes[group.results[0]]
        text = f"{name}({', '.join(args)})"
        if self.plan[group.results[0]].how is How.INLINE:
            self.values[group.results[0]] = self._named(text)  # read once: in place
            return
        local = self.names.allocate(result.name or f"{function.node}_value")
        self.body.append(self._local_line(local, result.width, text) + at)
        self.values[group.results[0]] = self._named(local)

    def _define(self, number: int, call: int) -> None:
        """Write the function's text from this call's members."""
        function = self.functions.functions[number]
        group = self.functions.groups[call]
        self.scopes.defined.add(number)
        saved_names, self.names = self.names, self.scopes.local()
        parameters = tuple(self.names.allocate(p) for p in function.parameters)
        several = len(group.results) > 1
        outputs = tuple(self.names.allocate(r) for r in function.results) if several else ()
        self.scopes.outputs[number] = outputs
        saved_body, saved_values = self.body, [self.values[i] for i in group.inputs]
        self.body = []
        for index, parameter in zip(group.inputs, parameters, strict=True):
            self.values[index] = self._named(parameter)
        self._walk(call, outputs)
        self._nested_outputs(group, outputs)
        returned = "" if several else self._text(self.values[group.results[0]])
        node = self.m.nodes[group.results[-1]]
        declared = Declared(
            function,
            self.scopes.functions[number],
            parameters,
            outputs,
            self.scopes.structs[number],
            tuple(self.body),
            returned,
            line_comment(*located(self.sources, node.span)),
        )
        self.body = saved_body
        for index, value in zip(group.inputs, saved_values, strict=True):
            self.values[index] = value
        self.function_lines += ["", *self._comment(function), *self._function(declared)]
        self.names = saved_names

    def _nested_outputs(self, group: Group, outputs: tuple[str, ...]) -> None:
        """Set the outputs a nested call gives (its result is one of this
        function's, so the walk met no node of this scope to set it at)."""
        for index, output in zip(group.results, outputs, strict=False):
            text = self._text(self.values[index])
            if text != output:
                node = self.m.nodes[index]
                self.body.append(self._output_line(output, node.width, text))

    def _comment(self, function: Function) -> list[str]:
        """The node's /// doc, then where it is defined."""
        doc = [f"// {comment_text(line)}".rstrip() for line in function.doc.splitlines()]
        file, line = located(self.sources, function.definition)
        return [*doc, f"// node {comment_text(function.node)}, {origin(file)}:{line}"]


class _Names:
    """The names of a file with functions: the globals (the interface's, the
    named constants', the functions') are taken before any scope's, and each
    function's parameters and locals start from them alone, so neither a
    function nor the entry point bends its names around another's."""

    def __init__(
        self, names: Namer, plan: tuple[Placement, ...], functions: Plan, structs: bool
    ) -> None:
        self.constants = {
            index: names.allocate(p.wanted) for index, p in enumerate(plan) if p.how is How.CONSTANT
        }
        self.functions = [names.allocate(f.wanted) for f in functions.functions]
        self.structs = [
            names.allocate(f"{name}_result") if structs and len(f.results) > 1 else ""
            for name, f in zip(self.functions, functions.functions, strict=True)
        ]
        self.outputs: dict[int, tuple[str, ...]] = {}  # each function's outputs' names
        self.defined: set[int] = set()
        self.globals = frozenset(names.taken)
        self.reserved, self.prefixes = names.reserved, names.prefixes

    def local(self) -> Namer:
        """A namer for one function's scope."""
        namer = Namer(reserved=self.reserved, reserved_prefixes=self.prefixes)
        namer.taken.update(self.globals)
        return namer


class OutParameters(FunctionScopes[V]):
    """Functions as the C-like targets write them (GLSL, HLSL): `T name(T a, ...)`,
    several outputs as out parameters into locals the caller declares."""

    @abstractmethod
    def _type(self, width: int) -> str: ...

    def _qualifier(self) -> str:
        """In front of each local and out parameter (GLSL's `precise `)."""
        return ""

    def _output_line(self, name: str, width: int, text: str) -> str:
        return f"{INDENT}{name} = {text};"

    def _function(self, declared: Declared) -> list[str]:
        function = declared.function
        params = [
            f"{self._type(w)} {p}"
            for p, w in zip(declared.parameters, function.widths, strict=True)
        ]
        if declared.results:
            params += [
                f"{self._qualifier()}out {self._type(w)} {r}"
                for r, w in zip(declared.results, function.result_widths, strict=True)
            ]
            return [f"void {declared.name}({', '.join(params)}) {{", *declared.body, "}"]
        width = function.result_widths[0]
        head = f"{self._type(width)} {declared.name}({', '.join(params)}) {{"
        body = list(declared.body)
        tail = f"{INDENT}return {declared.returned};{declared.returned_at}"
        if self._qualifier() and not declared.returned.isidentifier():
            # Mesa refuses a precise return type: the result is a precise local
            local = self.names.allocate(function.results[0])
            body.append(self._local_line(local, width, declared.returned) + declared.returned_at)
            tail = f"{INDENT}return {local};"
        return [head, *body, tail, "}"]

    def _several(
        self, name: str, args: list[str], function: Function, outputs: tuple[str, ...]
    ) -> tuple[list[str], list[V]]:
        locals_ = [self.names.allocate(f"{function.node}_{r}") for r in function.results]
        lines = [
            f"{INDENT}{self._qualifier()}{self._type(w)} {local};"
            for local, w in zip(locals_, function.result_widths, strict=True)
        ]
        lines.append(f"{INDENT}{name}({', '.join([*args, *locals_])});")
        return lines, [self._named(local) for local in locals_]


def function_section(lines: list[str]) -> list[str]:
    """The custom nodes' functions, as a section of the file."""
    if not lines:
        return []
    return ["", "// ---- Custom nodes: one function per node used more than once ----", *lines[1:]]
