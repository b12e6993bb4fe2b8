"""Custom nodes in the editor: the `node` definitions a document can call (its
own, its imports', the standard library's), as completion snippets, hover and
signature help from their `///` docs, go to definition into the file that
holds one (imported or in std/), and hover of a body's ports and bindings.

Which definition a name calls is the compiler's answer
(matc.resolve.custom.custom_scopes over the analysis's program), so the editor
and `matc build` cannot disagree. Spans of a definition are program spans
(matc.syntax.source.SourceMap): lsp/matc_lsp/convert.py turns them into the
holder's URI.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Iterable
from dataclasses import dataclass

from lsprotocol import types

from matc.driver import Analysis
from matc.imports import STD_PREFIX, Program, std_directory
from matc.resolve.custom import CustomNode, custom_scopes
from matc.syntax import tree as ast
from matc.syntax.source import Span
from matc_lsp import names
from matc_lsp.convert import file_uri, lsp_location

GENERIC_NOTE = "`any`: as wide as the call's widest generic argument"


def scope(analysis: Analysis) -> dict[str, CustomNode]:
    """The custom nodes the document's text can call, by name."""
    if analysis.program is None:
        return {}
    return custom_scopes(analysis.program).of(0)


def holder_path(analysis: Analysis, node: CustomNode) -> str:
    """The path of the file that defines `node` (as the analysis read it)."""
    assert analysis.program is not None  # a node in scope comes from a program
    return analysis.program.files[node.file].source.path


def node_doc(analysis: Analysis, node: CustomNode) -> str:
    """Markdown: the signature, the `///` doc and the file that defines it."""
    where = "" if node.file == 0 else f"\n\nfrom `{display(holder_path(analysis, node))}`"
    generic = f"\n\n{GENERIC_NOTE}" if any(p.width == 0 for p in node.ports) else ""
    doc = f"\n\n{node.doc}" if node.doc else ""
    return f"**{node.signature()}**{doc}{generic}{where}"


def is_std(path: str) -> bool:
    """Whether the file is one of the standard library's (inside the package)."""
    folder = os.path.realpath(std_directory())
    return os.path.dirname(os.path.realpath(path)) == folder


def display(path: str) -> str:
    """A std/ file as its import names it; any other by its path."""
    return STD_PREFIX + os.path.basename(path) if is_std(path) else path


def completion_items(analysis: Analysis) -> list[types.CompletionItem]:
    """One snippet per callable custom node: its ports without a default as placeholders."""
    out = []
    for name, node in sorted(scope(analysis).items()):
        required = [p.name for p in node.ports if p.default is None]
        placeholders = ", ".join(f"${{{i + 1}:{p}}}" for i, p in enumerate(required))
        out.append(
            types.CompletionItem(
                label=name,
                kind=types.CompletionItemKind.Function,
                detail=node.signature(),
                documentation=types.MarkupContent(
                    kind=types.MarkupKind.Markdown, value=node_doc(analysis, node)
                ),
                insert_text=f"{name}({placeholders})",
                insert_text_format=types.InsertTextFormat.Snippet,
            )
        )
    return out


def port_labels(analysis: Analysis, node: ast.NodeDef) -> list[str]:
    """Each port as written in the definition (`amount: float = 0.5`)."""
    sources = analysis.sources
    out = []
    for port in node.ports:
        source = sources.file_of(port.span)
        local = sources.local(port.span)
        out.append(" ".join(source.text[local.start : local.end].split()))
    return out


@dataclass(frozen=True)
class Called:
    """A custom node's name under the cursor: at a call, or its definition's name."""

    node: CustomNode
    span: Span  # the name's span in the main file


def called_at(analysis: Analysis, offset: int) -> Called | None:
    """Only the statement around the cursor is walked (hover runs on every
    mouse move, and a file may hold 10,000 bindings)."""
    near = [i for i in _names_near(analysis.tree, offset) if i.span.start <= offset <= i.span.end]
    if not near:
        return None
    nodes = scope(analysis)
    found = nodes.get(near[0].text)
    return None if found is None else Called(found, near[0].span)


def _names_near(tree: ast.File, offset: int) -> list[ast.Ident]:
    """The node names (definitions' and callees') of the statement at `offset`."""
    out: list[ast.Ident] = []
    for item in tree.items:
        if item.span.start <= offset <= item.span.end:
            if isinstance(item, ast.NodeDef):
                out.append(item.name)
            out += _callees(_statements_at(_statements(item), offset))
    return out


def _statements_at(statements: tuple[ast.Statement, ...], offset: int) -> tuple[ast.Statement, ...]:
    """The statement ending at or after `offset` and the next (in source order: bisected)."""
    first = bisect.bisect_left(statements, offset, key=_end)
    return tuple(s for s in statements[first : first + 2] if s.span.start <= offset)


def _end(stmt: ast.Statement) -> int:
    return stmt.span.end


def _node_names(tree: ast.File) -> list[ast.Ident]:
    """The callee of every call written by name, and every definition's name."""
    out = [d.name for d in tree.nodes]
    for item in tree.items:
        out += _callees(_statements(item))
    return out


def _callees(statements: Iterable[ast.Statement]) -> list[ast.Ident]:
    out = []
    for stmt in statements:
        for value in ast.statement_exprs(stmt):
            out += [
                e.callee
                for e in ast.walk_exprs(value)
                if isinstance(e, ast.Call) and e.operator is None
            ]
    return out


def _statements(item: ast.Item) -> tuple[ast.Statement, ...]:
    if isinstance(item, ast.Scene):
        # a scene's values may call custom nodes: each statement's fields as an output's
        return tuple(
            ast.Output(s.fields if isinstance(s, ast.SceneLight) else (s,), s.span)
            for s in item.statements
        )
    return () if isinstance(item, ast.Import) else item.statements


def calls_of(tree: ast.File, name: str) -> list[Span]:
    """Where the file calls a node named `name`."""
    defined = {d.name.span for d in tree.nodes}
    return [i.span for i in _node_names(tree) if i.text == name and i.span not in defined]


def definition(analysis: Analysis, offset: int, uri: str) -> types.Location | None:
    """The definition of the custom node under the cursor, or the file an
    import's path names."""
    called = called_at(analysis, offset)
    if called is not None:
        return lsp_location(analysis.sources, called.node.definition.name.span, uri)
    return _imported_file(analysis.program, offset) if analysis.program else None


def _imported_file(program: Program, offset: int) -> types.Location | None:
    """The start of the file whose import path is under the cursor."""
    for statement, target in program.main.imports:
        if target >= 0 and statement.path.span.start <= offset <= statement.path.span.end:
            start = types.Position(line=0, character=0)
            path = program.files[target].source.path
            return types.Location(uri=file_uri(path), range=types.Range(start=start, end=start))
    return None


def port_at(tree: ast.File, offset: int) -> tuple[ast.NodeDef, ast.Port, Span] | None:
    """A port of a node defined in this file where it is declared or read in
    the body: the node, the port and the name's span under the cursor."""
    for node in tree.nodes:
        if node.span.start <= offset <= node.span.end:
            for ident in _port_idents(node):
                if ident.span.start <= offset <= ident.span.end:
                    ports = [p for p in node.ports if p.name.text == ident.text]
                    return (node, ports[0], ident.span) if ports else None
    return None


def _port_idents(node: ast.NodeDef) -> list[ast.Ident]:
    """The ports' names and every name the body reads."""
    out = [p.name for p in node.ports]
    for stmt in node.statements:
        for value in ast.statement_exprs(stmt):
            out += [e.ident for e in ast.walk_exprs(value) if isinstance(e, ast.Name)]
    return out


def hover(analysis: Analysis, offset: int) -> tuple[Span, str] | None:
    """A custom node's signature and doc at a call or its name; a port's type in a body."""
    called = called_at(analysis, offset)
    if called is not None:
        return called.span, node_doc(analysis, called.node)
    found = port_at(analysis.tree, offset)
    if found is None:
        return _body_binding(analysis, offset)
    node, port, span = found
    label = port_labels(analysis, node)[node.ports.index(port)]
    return span, f"**port {label}** of node {node.name.text}"


MAX_SHOWN = 80  # characters of a binding's value a hover shows


def _body_binding(analysis: Analysis, offset: int) -> tuple[Span, str] | None:
    """A binding of a node's body (bound or read there): its value as written."""
    found = names.ident_at(analysis.tree, offset)
    if found is None or not isinstance(found[0], ast.NodeDef):
        return None
    node, ident = found
    bound = [s for s in node.statements if isinstance(s, ast.Binding) and s.name.text == ident.text]
    if not bound:
        return None
    span = bound[0].value.span
    value = " ".join(analysis.source.text[span.start : span.end].split())
    shown = value if len(value) <= MAX_SHOWN else value[: MAX_SHOWN - 1] + "…"
    return ident.span, f"**{ident.text}** = `{shown}` — a binding of node {node.name.text}"
