"""Parse .mat text into a syntax tree; parsing never fails.

One lexer (matc.syntax.lexer, the grammar's terminals) gives the tokens. A file
without a syntax error takes the fast path (matc.syntax.parser_fast, a recursive
descent that builds exactly Lark's tree); any other file goes through
matc.syntax.recovery, where Lark's LALR parser (grammar/matc_grammar/mat.lark) reports the errors
and decides which tokens to keep, and the tree is built from those. Lark's
errors turn into diagnostics there and nowhere else.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer

from matc.diagnostics import Diagnostic
from matc.syntax import tree as ast
from matc.syntax.lexer import Lexed, RawToken, grammar, lex, load, token
from matc.syntax.lexer import keywords as keywords
from matc.syntax.parser_fast import parse_fast
from matc.syntax.recovery import recover
from matc.syntax.source import Source, Span

# Terminals that carry meaning; every other token is punctuation or a keyword.
_VALUE_TERMINALS = frozenset({"NAME", "NUMBER", "HEX_COLOR", "STRING"})


@dataclass(frozen=True)
class ParseResult:
    tree: ast.File
    diagnostics: tuple[Diagnostic, ...]
    broken_names: frozenset[str] = frozenset()  # bindings dropped with a syntax error


def _edge(child: Any, start: bool) -> int | None:
    if isinstance(child, Token):
        return child.start_pos if start else child.end_pos
    span = getattr(child, "span", None)
    return None if span is None else (span.start if start else span.end)


def _span_of(children: Sequence[Any]) -> Span:
    """Children come in source order: the span runs from the first to the last."""
    start = end = None
    for child in children:
        start = _edge(child, True)
        if start is not None:
            break
    if start is None:
        return Span(0, 0)
    for child in reversed(children):
        end = _edge(child, False)
        if end is not None:
            break
    return Span(start, max(start, end if end is not None else start))


def _ident(token: Token) -> ast.Ident:
    return ast.Ident(str(token), Span(token.start_pos or 0, token.end_pos or 0))


class _BlendArgs(tuple):  # type: ignore[type-arg]
    """The parenthesised arguments of `blend mode(...)`, before they join the Blend."""

    span: Span


def _with_spans(build: Callable[[list[Any], Span], Any]) -> Callable[[list[Any]], Any]:
    """The one wrapper that gives every tree node its span: the cover of all its
    tokens (punctuation included), then drops punctuation before building."""

    def callback(children: list[Any]) -> Any:
        span = _span_of(children)
        kept = [
            c
            for c in children
            if c is not None and not (isinstance(c, Token) and c.type not in _VALUE_TERMINALS)
        ]
        return build(kept, span)

    return callback


def _operator_call(node: str, symbol: str) -> Callable[[list[Any], Span], ast.Call]:
    def build(kids: list[Any], span: Span) -> ast.Call:
        args = tuple(ast.Argument(None, kid, kid.span) for kid in kids)
        return ast.Call(ast.Ident(node, span), args, symbol, span)

    return build


def _call(kids: list[Any], span: Span) -> ast.Call:
    return ast.Call(_ident(kids[0]), tuple(kids[1:]), None, span)


def _argument(kids: list[Any], span: Span) -> ast.Argument:
    if len(kids) == 2:
        return ast.Argument(_ident(kids[0]), kids[1], span)
    return ast.Argument(None, kids[0], span)


def _blend(kids: list[Any], span: Span) -> ast.Blend:
    args = tuple(kids[1]) if len(kids) > 1 else None
    return ast.Blend(_ident(kids[0]), args, span)


def _blend_args(kids: list[Any], span: Span) -> _BlendArgs:
    args = _BlendArgs(kids)
    args.span = span
    return args


def _param(kids: list[Any], span: Span) -> ast.Param:
    default = kids[2] if len(kids) > 2 else None
    return ast.Param(_ident(kids[0]), _ident(kids[1]), default, span)


def _material(kids: list[Any], span: Span) -> ast.Material:
    return ast.Material(_ident(kids[0]), tuple(kids[1:]), span)


class _Result(tuple):  # type: ignore[type-arg]
    """A node's `-> type` (one Ident) or `-> (name: type, ...)` (NodeOutputs),
    before they join the NodeDef."""

    span: Span


def _result(kids: list[Any], span: Span) -> _Result:
    result = _Result(_ident(k) if isinstance(k, Token) else k for k in kids)
    result.span = span
    return result


def _node_def(kids: list[Any], span: Span) -> ast.NodeDef:
    at = next(i for i, kid in enumerate(kids) if isinstance(kid, _Result))
    result = kids[at]
    single = result[0] if isinstance(result[0], ast.Ident) else None
    outputs = () if single is not None else tuple(result)
    ports = tuple(kids[1:at])
    return ast.NodeDef(_ident(kids[0]), ports, single, outputs, tuple(kids[at + 1 :]), span)


def _port(kids: list[Any], span: Span) -> ast.Port:
    default = kids[2] if len(kids) > 2 else None
    return ast.Port(_ident(kids[0]), _ident(kids[1]), default, span)


def _import(kids: list[Any], span: Span) -> ast.Import:
    path = kids[0]
    string_span = Span(path.start_pos or 0, path.end_pos or 0)
    return ast.Import(ast.String(str(path)[1:-1], string_span), span)


_BUILDERS: dict[str, Callable[[list[Any], Span], Any]] = {
    "start": lambda kids, span: ast.File(tuple(kids), (), span),
    "material": _material,
    "node_def": _node_def,
    "port": _port,
    "single_result": _result,
    "named_results": _result,
    "node_output": lambda kids, span: ast.NodeOutput(_ident(kids[0]), _ident(kids[1]), span),
    "return_value": lambda kids, span: ast.Return(kids[0], None, span),
    "return_fields": lambda kids, span: ast.Return(None, tuple(kids), span),
    "import_": _import,
    "shading": lambda kids, span: ast.Shading(_ident(kids[0]), span),
    "blend": _blend,
    "blend_args": _blend_args,
    "param": _param,
    "binding": lambda kids, span: ast.Binding(_ident(kids[0]), kids[1], span),
    "output": lambda kids, span: ast.Output(tuple(kids), span),
    "field": lambda kids, span: ast.Field(_ident(kids[0]), kids[1], span),
    "add": _operator_call("add", "+"),
    "subtract": _operator_call("subtract", "-"),
    "multiply": _operator_call("multiply", "*"),
    "divide": _operator_call("divide", "/"),
    "negate": _operator_call("negate", "-"),
    "component": lambda kids, span: ast.Component(kids[0], _ident(kids[1]), span),
    "number": lambda kids, span: ast.Number(str(kids[0]), span),
    "hex_color": lambda kids, span: ast.HexColor(str(kids[0]), span),
    "string": lambda kids, span: ast.String(str(kids[0])[1:-1], span),
    "name": lambda kids, span: ast.Name(_ident(kids[0]), span),
    # Parentheses leave no node, but their span is the expression's (so a comment
    # after `x = (1)` still trails its statement).
    "group": lambda kids, span: replace(kids[0], span=span),
    "call": _call,
    "argument": _argument,
}


class _TreeBuilder(Transformer):  # type: ignore[type-arg]
    pass


for _rule, _build in _BUILDERS.items():
    setattr(_TreeBuilder, _rule, staticmethod(_with_spans(_build)))


@cache
def _reference() -> Lark:
    """Lark building the tree itself: the reference the fast path is held to."""
    return load(_TreeBuilder())


def _build_with_lark(tokens: list[RawToken]) -> tuple[ast.Item, ...]:
    tree = _reference().parse([token(raw) for raw in tokens])
    assert isinstance(tree, ast.File)
    return tree.items


def _tree_of(tokens: list[RawToken]) -> tuple[ast.Item, ...]:
    """The tree of tokens Lark accepted: the fast path's, unless it gives up
    (nesting deeper than Python's recursion limit); then Lark's own."""
    items = parse_fast(tokens)
    return items if items is not None else _build_with_lark(tokens)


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
