"""Lark's side of parsing: the grammar (grammar/matc_grammar/mat.lark) as Lark's
LALR parser, fed matc.syntax.lexer's tokens, and Lark building the syntax tree
itself, the reference tests/test_parser.py holds the fast path to.

Only what needs Lark imports this module: recovery from a syntax error
(matc.syntax.recovery), the printer's operator precedence, the tests, and
the regeneration of the terminal table the lexer reads
(grammar/matc_grammar/terminals.json, `terminal_table`). A file without a
syntax error is lexed and parsed without Lark (Lark's import and its grammar
from cache cost more than lexing and parsing a 1,000-node file).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from functools import cache
from typing import Any

from lark import Lark, Token, Transformer
from lark.lexer import Lexer

from matc.syntax import tree as ast
from matc.syntax.lexer import RawToken, TerminalTable, grammar_text
from matc.syntax.source import Span

# Terminals that carry meaning; every other token is punctuation or a keyword.
_VALUE_TERMINALS = frozenset({"NAME", "NUMBER", "HEX_COLOR", "STRING"})


class TokenFeed(Lexer):
    """What Lark is given instead of text: the tokens of `lex`, as Lark tokens.
    (Lark's documented custom-lexer interface; it never sees the text.)"""

    def __init__(self, conf: object) -> None:
        pass

    def lex(self, data: list[Token]) -> Iterator[Token]:  # type: ignore[override]
        return iter(data)


def token(raw: RawToken) -> Token:
    kind, value, start, end = raw
    return Token(kind, value, start, 0, 0, 0, 0, end)


def load(transformer: Transformer[Token, object] | None = None) -> Lark:
    """The grammar as Lark's LALR parser, fed by `TokenFeed` (loaded from Lark's
    cache after the first run; the transformer is not part of the cache)."""
    return Lark(
        grammar_text(),
        parser="lalr",
        lexer=TokenFeed,
        keep_all_tokens=True,
        maybe_placeholders=True,
        transformer=transformer,
        cache=True,
    )


def terminal_table(lark: Lark) -> TerminalTable:
    """The grammar's terminals as matc.syntax.lexer's Scanner reads them, in
    the grammar's order: strings by their text, patterns as regular expressions."""
    terminals = lark.terminals
    return TerminalTable(
        strings={t.pattern.value: t.name for t in terminals if t.pattern.type == "str"},
        patterns={t.name: t.pattern.to_regexp() for t in terminals if t.pattern.type == "re"},
        ignore=tuple(lark.lexer_conf.ignore),
    )


# ---- Lark's own tree builder: the reference of the fast path ----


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


def _shading(kids: list[Any], span: Span) -> ast.Shading:
    options = tuple(_ident(kid) for kid in kids[1]) if len(kids) > 1 else ()
    return ast.Shading(_ident(kids[0]), span, options)


def _param(kids: list[Any], span: Span) -> ast.Param:
    default = kids[2] if len(kids) > 2 else None
    return ast.Param(_ident(kids[0]), _ident(kids[1]), default, span)


def _material(kids: list[Any], span: Span) -> ast.Material:
    return ast.Material(_ident(kids[0]), tuple(kids[1:]), span)


def _scene_light(kids: list[Any], span: Span) -> ast.SceneLight:
    names = [kid for kid in kids if isinstance(kid, Token)]
    fields = tuple(kid for kid in kids if not isinstance(kid, Token))
    words = tuple(_ident(word) for word in names[:-2])
    last = names[-1]
    kind: ast.Ident | ast.String = _ident(last)
    if last.type == "STRING":  # the environment's file
        kind = ast.String(str(last)[1:-1], Span(last.start_pos or 0, last.end_pos or 0))
    return ast.SceneLight(words, _ident(names[-2]), kind, fields, span)


def _scene_output(kids: list[Any], span: Span) -> ast.Field:
    """`output = ...` in a scene: the setting whose name is a keyword."""
    name = ast.Ident("output", Span(span.start, span.start + len("output")))
    return ast.Field(name, kids[0], span)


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
    "scene": lambda kids, span: ast.Scene(_ident(kids[0]), tuple(kids[1:]), span),
    "scene_light": _scene_light,
    "scene_output": _scene_output,
    "shading": _shading,
    "shading_options": lambda kids, span: kids,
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


def build_with_lark(tokens: list[RawToken]) -> tuple[ast.Item, ...]:
    tree = _reference().parse([token(raw) for raw in tokens])
    assert isinstance(tree, ast.File)
    return tree.items
