"""Semantic tokens (full): node names, bindings, params, components, numbers."""

from __future__ import annotations

from lsprotocol import types

from matc.syntax import tree as ast
from matc.syntax.source import Source, Span
from matc_lsp.convert import lsp_position

TOKEN_TYPES = ["function", "variable", "parameter", "property", "number"]
TOKEN_MODIFIERS = ["declaration"]
LEGEND = types.SemanticTokensLegend(token_types=TOKEN_TYPES, token_modifiers=TOKEN_MODIFIERS)

FUNCTION, VARIABLE, PARAMETER, PROPERTY, NUMBER = range(5)
DECLARATION = 1 << 0


def _tokens(tree: ast.File) -> list[tuple[Span, int, int]]:
    out: list[tuple[Span, int, int]] = []
    for material in tree.materials:
        params = {s.name.text for s in material.statements if isinstance(s, ast.Param)}
        for stmt in material.statements:
            if isinstance(stmt, ast.Param):
                out.append((stmt.name.span, PARAMETER, DECLARATION))
            elif isinstance(stmt, ast.Binding):
                out.append((stmt.name.span, VARIABLE, DECLARATION))
            for value in ast.statement_exprs(stmt):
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
