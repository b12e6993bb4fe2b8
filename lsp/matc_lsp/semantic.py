"""Semantic tokens (full): node names, bindings, params, components, numbers;
in a custom node, its name, its ports (as parameters) and its body."""

from __future__ import annotations

from lsprotocol import types

from matc.syntax import tree as ast
from matc.syntax.source import Source, Span
from matc_lsp.convert import lsp_position
from matc_lsp.names import Scope, scopes

TOKEN_TYPES = ["function", "variable", "parameter", "property", "number"]
TOKEN_MODIFIERS = ["declaration"]
LEGEND = types.SemanticTokensLegend(token_types=TOKEN_TYPES, token_modifiers=TOKEN_MODIFIERS)

FUNCTION, VARIABLE, PARAMETER, PROPERTY, NUMBER = range(5)
DECLARATION = 1 << 0


def _tokens(tree: ast.File) -> list[tuple[Span, int, int]]:
    out: list[tuple[Span, int, int]] = []
    for scope in scopes(tree):
        params = _declarations(scope, out)
        for stmt in scope.statements:
            if isinstance(stmt, ast.Param):
                out.append((stmt.name.span, PARAMETER, DECLARATION))
            elif isinstance(stmt, ast.Binding):
                out.append((stmt.name.span, VARIABLE, DECLARATION))
            for value in ast.statement_exprs(stmt):
                out += _expression_tokens(value, params)
    return out


def _declarations(scope: Scope, out: list[tuple[Span, int, int]]) -> set[str]:
    """A custom node's name and ports (declared); the names that are parameters
    there (a material's params, a node's ports)."""
    if isinstance(scope, ast.Material):
        return {s.name.text for s in scope.statements if isinstance(s, ast.Param)}
    out.append((scope.name.span, FUNCTION, DECLARATION))
    for port in scope.ports:
        out.append((port.name.span, PARAMETER, DECLARATION))
        if port.default is not None:
            out += _expression_tokens(port.default, set())
    return {p.name.text for p in scope.ports}


def _expression_tokens(value: ast.Expr, params: set[str]) -> list[tuple[Span, int, int]]:
    out: list[tuple[Span, int, int]] = []
    for expr in ast.walk_exprs(value):
        if isinstance(expr, ast.Call) and expr.operator is None:
            out.append((expr.callee.span, FUNCTION, 0))
        elif isinstance(expr, ast.Name):
            kind = PARAMETER if expr.ident.text in params else VARIABLE
            out.append((expr.ident.span, kind, 0))
        elif isinstance(expr, ast.Component):
            out.append((expr.components.span, PROPERTY, 0))
        elif isinstance(expr, ast.Number | ast.HexColor):
            out.append((expr.span, NUMBER, 0))
    return out


def semantic_tokens(source: Source, tree: ast.File) -> types.SemanticTokens:
    """Sorted, non-overlapping, single-line tokens, delta-encoded as LSP says."""
    text = source.text
    spans = sorted(_tokens(tree), key=lambda t: (t[0].start, t[0].end))
    data: list[int] = []
    last_line = last_char = 0
    last_end = -1
    for span, kind, modifiers in spans:
        if span.end <= span.start or span.start < last_end or span.end > len(text):
            continue  # empty (error recovery), overlapping or outside the text
        if "\n" in text[span.start : span.end]:
            continue
        start = lsp_position(source, span.start)
        end = lsp_position(source, span.end)
        delta_line = start.line - last_line
        delta_char = start.character - last_char if delta_line == 0 else start.character
        data += [delta_line, delta_char, end.character - start.character, kind, modifiers]
        last_line, last_char, last_end = start.line, start.character, span.end
    return types.SemanticTokens(data=data)
