"""Custom nodes: the signatures of the `node` definitions each file can call.

A file sees its own nodes and those of the files it imports directly (an
import does not pass on what the imported file imports). Reported here, once
per program: a node defined twice in a file, a node named like a built-in, a
name two imports both define or a local node shadowing an import (at the
`import` line, the other definition as a related note), a port or output type
that is not a type, a port or output named twice, and recursion (a node that
calls itself, directly or through others: the cycle is named).

The bodies are lowered by matc.resolve at each call (inlined); this module
only says which definition a name calls.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from matc.diagnostics import Diagnostic, Related, did_you_mean
from matc.imports import Program
from matc.ir import kinds
from matc.ir.nodes import BY_NAME
from matc.ir.types import WIDTHS
from matc.resolve.order import cycle_path, strongly_connected
from matc.syntax import tree as ast
from matc.syntax.source import Span

GENERIC = "any"  # a port (or result) type: as wide as the call's widest generic argument
PORT_TYPES = (*WIDTHS, GENERIC)


@dataclass(frozen=True)
class CustomPort:
    name: str
    width: int  # 0: generic
    default: ast.Expr | None


@dataclass(frozen=True)
class CustomNode:
    """A node definition as its callers see it."""

    name: str
    file: int  # its file's index in Program.files
    definition: ast.NodeDef
    ports: tuple[CustomPort, ...]
    outputs: tuple[tuple[str, int], ...]  # (name, width; 0: generic); ("", w) for one result
    broken: bool = False  # recursive: calls are poisoned (the cycle is reported)

    @property
    def single(self) -> bool:
        return self.definition.result is not None

    @property
    def doc(self) -> str:
        return self.definition.doc

    @property
    def port_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.ports)

    def signature(self) -> str:
        """`Name(port: type = default, ...) -> type`, as the language server shows it."""
        from matc.syntax.printer import node_header

        return node_header(self.definition).removeprefix("node ").removesuffix(" {")


@dataclass(frozen=True)
class Scopes:
    """For each file of the program, the custom nodes its text can call."""

    by_file: tuple[dict[str, CustomNode], ...]
    diagnostics: tuple[Diagnostic, ...]

    def of(self, file: int) -> dict[str, CustomNode]:
        return self.by_file[file]


def custom_scopes(program: Program) -> Scopes:
    builder = _ScopeBuilder(program)
    local = [builder.local_nodes(i) for i in range(len(program.files))]
    scopes = [builder.scope(i, local) for i in range(len(program.files))]
    broken = builder.recursion(scopes)
    if broken:
        scopes = [
            {n: _broken(c) if (c.file, c.name) in broken else c for n, c in s.items()}
            for s in scopes
        ]
    return Scopes(tuple(scopes), tuple(dict.fromkeys(builder.diagnostics)))


def _broken(node: CustomNode) -> CustomNode:
    return replace(node, broken=True)


@dataclass
class _ScopeBuilder:
    program: Program
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def error(self, code: str, span: Span, message: str, **extra: object) -> None:
        self.diagnostics.append(Diagnostic(code, span, message, **extra))  # type: ignore[arg-type]

    def local_nodes(self, file: int) -> dict[str, CustomNode]:
        nodes: dict[str, CustomNode] = {}
        for definition in self.program.files[file].tree.nodes:
            name = definition.name.text
            if name in BY_NAME or name == kinds.PROMOTE:  # the library's, structural ones too
                self.error(
                    "E036",
                    definition.name.span,
                    f"'{name}' is a built-in node: a custom node cannot take its name",
                    notes=("pick another name; built-in nodes are listed in docs/language.md",),
                )
                continue
            if name in nodes:
                self.error(
                    "E036",
                    definition.name.span,
                    f"node '{name}' is defined twice",
                    related=(Related(nodes[name].definition.name.span, "first defined here"),),
                )
                continue
            nodes[name] = self.signature(file, definition)
        return nodes

    def signature(self, file: int, definition: ast.NodeDef) -> CustomNode:
        ports: list[CustomPort] = []
        seen: dict[str, Span] = {}
        for port in definition.ports:
            self._unique(port.name, seen, "port")
            ports.append(CustomPort(port.name.text, self._width(port.type), port.default))
        if definition.result is not None:
            outputs: tuple[tuple[str, int], ...] = (("", self._width(definition.result)),)
        else:
            named: dict[str, Span] = {}
            for output in definition.outputs:
                self._unique(output.name, named, "output")
            outputs = tuple((o.name.text, self._width(o.type)) for o in definition.outputs)
        return CustomNode(definition.name.text, file, definition, tuple(ports), outputs)

    def _unique(self, name: ast.Ident, seen: dict[str, Span], what: str) -> None:
        if name.text in seen:
            self.error(
                "E010",
                name.span,
                f"{what} '{name.text}' is named twice",
                related=(Related(seen[name.text], "first named here"),),
            )
        seen.setdefault(name.text, name.span)

    def _width(self, type_name: ast.Ident) -> int:
        if type_name.text in WIDTHS:
            return WIDTHS[type_name.text]
        if type_name.text != GENERIC:
            self.error(
                "E025",
                type_name.span,
                f"unknown type '{type_name.text}'",
                notes=(
                    f"port types: {', '.join(PORT_TYPES)} "
                    "(any: as wide as the call's widest generic argument)",
                ),
                suggestion=did_you_mean(type_name.text, PORT_TYPES),
            )
        return 0

    def scope(self, file: int, local: list[dict[str, CustomNode]]) -> dict[str, CustomNode]:
        """The file's own nodes, then each directly imported file's (conflicts
        are reported at the import line)."""
        scope = dict(local[file])
        origin: dict[str, ast.Import] = {}
        for statement, target in self.program.files[file].imports:
            if target < 0:
                continue
            for name, node in local[target].items():
                self._add_imported(scope, origin, statement, name, node, local[file])
        return scope

    def _add_imported(
        self,
        scope: dict[str, CustomNode],
        origin: dict[str, ast.Import],
        statement: ast.Import,
        name: str,
        node: CustomNode,
        own: dict[str, CustomNode],
    ) -> None:
        if name in own:
            self.error(
                "E036",
                statement.span,
                f"'{name}' from '{statement.path.value}' is shadowed by this file's own node",
                notes=("rename one of them: a name means one node in a file",),
                related=(
                    Related(own[name].definition.name.span, "this file's node"),
                    Related(node.definition.name.span, "the imported node"),
                ),
            )
            return
        known = scope.get(name)
        if known is None:
            scope[name] = node
            origin[name] = statement
            return
        if known is node:
            return  # the same file imported twice
        self.error(
            "E036",
            statement.span,
            f"'{name}' is defined by two imports: '{origin[name].path.value}' and "
            f"'{statement.path.value}'",
            related=(
                Related(known.definition.name.span, "one definition"),
                Related(node.definition.name.span, "the other"),
            ),
        )

    def recursion(self, scopes: list[dict[str, CustomNode]]) -> set[tuple[int, str]]:
        """Report every cycle of calls between custom nodes; their keys."""
        graph: dict[tuple[int, str], list[tuple[int, str]]] = {}
        nodes: dict[tuple[int, str], CustomNode] = {}
        for scope in scopes:
            for node in scope.values():
                key = (node.file, node.name)
                if key in nodes:
                    continue
                nodes[key] = node
                own_scope = scopes[node.file]
                graph[key] = [
                    (own_scope[c].file, c) for c in _callees(node.definition) if c in own_scope
                ]
        keys = sorted(graph, key=lambda k: (k[0], nodes[k].definition.span.start))
        broken: set[tuple[int, str]] = set()
        for component in strongly_connected(keys, graph):
            first = component[0]
            if len(component) == 1 and first not in graph[first]:
                continue
            members = sorted(component, key=lambda k: nodes[k].definition.span.start)
            path = cycle_path(members, graph)
            names = [n for _, n in path]
            self.error(
                "E037",
                nodes[members[0]].definition.name.span,
                "recursion: " + " -> ".join([*names, names[0]]),
                notes=("a custom node cannot call itself, directly or through others",),
                related=tuple(
                    Related(nodes[k].definition.name.span, f"'{k[1]}' is on the cycle")
                    for k in path
                ),
            )
            broken.update(component)
        return broken


def _callees(definition: ast.NodeDef) -> list[str]:
    """The names this definition's body and port defaults call, in order."""
    exprs: list[ast.Expr] = [p.default for p in definition.ports if p.default is not None]
    for statement in definition.statements:
        exprs.extend(ast.statement_exprs(statement))
    called: dict[str, None] = {}
    for expr in exprs:
        for inner in ast.walk_exprs(expr):
            if isinstance(inner, ast.Call):
                called[inner.callee.text] = None
    return list(called)
