"""Parse .mat text into a syntax tree; parsing never fails.

One lexer (matc.syntax.lexer, the grammar's terminals) gives the tokens. A file
without a syntax error takes the fast path (matc.syntax.parser_fast, a recursive
descent that builds exactly Lark's tree); any other file goes through
matc.syntax.recovery, where Lark's LALR parser (grammar/matc_grammar/mat.lark) reports the errors
and decides which tokens to keep, and the tree is built from those. Lark's
errors turn into diagnostics there and nowhere else. So Lark is imported only
for a file with a syntax error (matc.syntax.parser_lark).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from matc.diagnostics import Diagnostic
from matc.syntax import tree as ast
from matc.syntax.lexer import Lexed, RawToken, grammar, lex
from matc.syntax.lexer import keywords as keywords
from matc.syntax.parser_fast import parse_fast
from matc.syntax.source import Source, Span


@dataclass(frozen=True)
class ParseResult:
    tree: ast.File
    diagnostics: tuple[Diagnostic, ...]
    broken_names: frozenset[str] = frozenset()  # bindings dropped with a syntax error


def _tree_of(tokens: list[RawToken]) -> tuple[ast.Item, ...]:
    """The tree of tokens Lark accepted: the fast path's, unless it gives up
    (nesting deeper than Python's recursion limit); then Lark's own."""
    items = parse_fast(tokens)
    return items if items is not None else _build_with_lark(tokens)


def _build_with_lark(tokens: list[RawToken]) -> tuple[ast.Item, ...]:
    from matc.syntax.parser_lark import build_with_lark  # Lark loads only here and in recovery

    return build_with_lark(tokens)


def parse(source: Source, base: int = 0) -> ParseResult:
    """Parse one source; returns the tree (possibly partial) and its diagnostics.
    With a `base`, every span is offset by it (an imported file's place in the
    program: matc.imports)."""
    lexed = lex(source.text)
    if not lexed.bad:
        tokens = (
            lexed.tokens
            if not base
            else [(k, v, s + base, e + base) for k, v, s, e in lexed.tokens]
        )
        items = parse_fast(tokens)
        if items is not None:
            if base:
                lexed = Lexed(tokens, ast.shifted(lexed.comments, base), lexed.bad)
            return ParseResult(_file(items, lexed, source.text, base), ())
    parsed = _parse_recovering(source, lexed, _tree_of)
    if not base:
        return parsed
    return ParseResult(
        ast.shifted(parsed.tree, base), ast.shifted(parsed.diagnostics, base), parsed.broken_names
    )


def _parse_with_lark(source: Source) -> ParseResult:
    """Lark alone, recovery and tree (the oracle of tests/test_parser.py)."""
    return _parse_recovering(source, lex(source.text), _build_with_lark)


def _parse_recovering(
    source: Source, lexed: Lexed, build: Callable[[list[RawToken]], tuple[ast.Item, ...]]
) -> ParseResult:
    from matc.syntax.recovery import recover  # only a file with a syntax error needs Lark

    recovered = recover(grammar(), lexed, source.text)
    items = () if recovered.tokens is None else build(recovered.tokens)
    tree = _file(items, lexed, source.text)
    return ParseResult(tree, recovered.diagnostics, recovered.broken_names)


def _file(items: tuple[ast.Item, ...], lexed: Lexed, text: str, base: int = 0) -> ast.File:
    docs = attach_docs(items, lexed.comments, text, base)
    return ast.File(docs, lexed.comments, Span(base, base + len(text)))


def attach_docs(
    items: tuple[ast.Item, ...], comments: tuple[ast.Comment, ...], text: str, base: int = 0
) -> tuple[ast.Item, ...]:
    """Each custom node with the `///` lines right above it (nothing but space
    between them) as its documentation, without the slashes. One sweep: items
    and comments both come in source order."""
    if not any(isinstance(item, ast.NodeDef) for item in items):
        return items
    docs = [c for c in comments if c.text.startswith("///")]
    out: list[ast.Item] = []
    after = 0  # the docs before this index lie before the previous item
    for item in items:
        if isinstance(item, ast.NodeDef):
            first = after
            while first < len(docs) and docs[first].span.end <= item.span.start:
                first += 1
            lines: list[str] = []
            end = item.span.start
            for comment in reversed(docs[after:first]):
                if text[comment.span.end - base : end - base].strip():
                    break
                lines.append(comment.text[3:].strip())
                end = comment.span.start
            after = first
            if lines:
                item = replace(item, doc="\n".join(reversed(lines)))
        out.append(item)
    return tuple(out)
