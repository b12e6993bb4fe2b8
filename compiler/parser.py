"""Parse .mat text into a syntax tree; parsing never fails.

The grammar is grammar/mat.lark (LALR, basic lexer, cached). Lark's errors turn
into diagnostics here and nowhere else. Recovery works at statement boundaries:
after an unexpected token the parser skips to the next token that can start a
statement (`name =`, a keyword, `}`), pops its stack to the nearest state that
accepts it, and goes on; so one run reports every broken statement and keeps
every good one.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import cache
from importlib import resources
from typing import Any

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import Lexer
from lark.parsers.lalr_analysis import Shift
from matc import syntax as ast
from matc.diagnostics import Diagnostic
from matc.parser_fast import parse_fast
from matc.source import Source, Span

# Terminals that carry meaning; every other token is punctuation or a keyword.
_VALUE_TERMINALS = frozenset({"NAME", "NUMBER", "HEX_COLOR", "STRING"})
_KEYWORD_SYNC = frozenset({"MATERIAL", "SHADING", "BLEND", "PARAM", "OUTPUT", "RBRACE"})
_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "HEX_COLOR": "a colour",
    "STRING": "a string",
    "$END": "end of file",
}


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


_BUILDERS: dict[str, Callable[[list[Any], Span], Any]] = {
    "start": lambda kids, span: ast.File(tuple(kids), (), span),
    "material": _material,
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


class _CommentSink:
    """The lexer is built once, at load time; the parse in progress points it at
    its own list of comments."""

    current: list[ast.Comment] = []


class _MatLexer(Lexer):
    """The grammar's own terminals, matched by one compiled pattern.

    Lark's basic lexer tries every terminal at every position and counts lines
    as it goes; this one makes one `re` match per token from the same terminal
    definitions, reports comments to the sink, and leaves line numbers to the
    diagnostics (which compute them from offsets). Behaviour is the basic
    lexer's: keywords are names that the grammar spells as strings."""

    __future_interface__ = 2  # lex(lexer_state, parser_state), as Lark's own lexers

    def __init__(self, conf: Any) -> None:
        strings = {t.pattern.value: t.name for t in conf.terminals if t.pattern.type == "str"}
        regexps = {t.name: t.pattern.to_regexp() for t in conf.terminals if t.pattern.type == "re"}
        self.ignored = frozenset(conf.ignore)
        self.keywords = {value: name for value, name in strings.items() if value.isidentifier()}
        self.symbols = {value: name for value, name in strings.items() if not value.isidentifier()}
        order = sorted(regexps, key=lambda n: (n not in self.ignored, n == "NAME"))
        symbols = sorted(self.symbols, key=len, reverse=True)
        alternatives = {name: f"(?P<{name}>{regexps[name]})" for name in order}
        alternatives["SYMBOL"] = "(?P<SYMBOL>" + "|".join(re.escape(s) for s in symbols) + ")"
        self.pattern = re.compile("|".join(alternatives.values()))
        # The fast path's: a token with the whitespace before it, so that whitespace
        # takes no match of its own (only whitespace is left where it fails at the end).
        # NAME, the commonest token, is tried first: no other terminal begins with a
        # letter or "_", so the order changes no match (and saves 15% of the matching).
        self.space = re.compile(regexps["WS"])
        spaced = sorted((name for name in alternatives if name != "WS"), key=lambda n: n != "NAME")
        self.spaced_pattern = re.compile(
            f"(?:{regexps['WS']})?(?:" + "|".join(alternatives[name] for name in spaced) + ")"
        )

    def lex(self, state: Any, parser_state: Any) -> Iterator[Token]:
        text: str = state.text.text
        counter = state.line_ctr
        match, ignored = self.pattern.match, self.ignored
        while counter.char_pos < len(text):
            pos = counter.char_pos
            found = match(text, pos)
            if found is None:
                line = text.count("\n", 0, pos) + 1
                column = pos - text.rfind("\n", 0, pos)
                raise UnexpectedCharacters(text, pos, line, column)  # type: ignore[no-untyped-call]
            kind, value, end = found.lastgroup or "", found.group(), found.end()
            counter.char_pos = end
            if kind in ignored:
                if kind != "WS":
                    _CommentSink.current.append(ast.Comment(value, Span(pos, end)))
                continue
            if kind == "NAME":
                kind = self.keywords.get(value, "NAME")
            elif kind == "SYMBOL":
                kind = self.symbols[value]
            token = Token(kind, value, pos, 0, 0, 0, 0, end)
            state.last_token = token
            yield token


@cache
def _lark() -> Lark:
    grammar = resources.files("matc.grammar").joinpath("mat.lark").read_text(encoding="utf-8")
    return Lark(
        grammar,
        parser="lalr",
        lexer=_MatLexer,
        keep_all_tokens=True,
        maybe_placeholders=True,
        transformer=_TreeBuilder(),
        cache=True,
    )


def keywords() -> frozenset[str]:
    """The reserved words of the language, read from the grammar."""
    words = {t.pattern.value for t in _lark().terminals if t.pattern.type == "str"}
    return frozenset(w for w in words if w.isidentifier())


def _describe(terminal: str) -> str:
    if terminal in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[terminal]
    try:
        return f"'{_lark().get_terminal(terminal).pattern.value}'"
    except KeyError:
        return terminal.lower()


class _Recovery:
    """The on_error handler: records a diagnostic and resynchronises the parser."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.diagnostics: list[Diagnostic] = []
        # Bindings dropped with a syntax error: later stages do not report them unknown.
        self.broken_names: set[str] = set()

    def __call__(self, error: UnexpectedInput) -> bool:
        if isinstance(error, UnexpectedCharacters):
            self._unexpected_character(error.pos_in_stream or 0)
            return True
        assert isinstance(error, UnexpectedToken)
        self._unexpected_token(error)
        parser = error.interactive_parser
        if error.token.type == "$END":
            return self._close_at_end(parser)
        return self._resynchronise(parser, error.token)

    def _unexpected_character(self, pos: int) -> None:
        last = self.diagnostics[-1] if self.diagnostics else None
        if last is not None and last.code == "E002" and last.span.end == pos:
            self.diagnostics[-1] = Diagnostic("E002", Span(last.span.start, pos + 1), last.message)
            return
        char = self.text[pos : pos + 1]
        self.diagnostics.append(
            Diagnostic("E002", Span(pos, pos + 1), f"unexpected character {char!r}")
        )

    def _unexpected_token(self, error: UnexpectedToken) -> None:
        token = error.token
        expected = sorted({_describe(t) for t in error.expected if not t.startswith("__")})
        if token.type == "$END":
            found, span = "end of file", Span(len(self.text), len(self.text))
        else:
            start = token.start_pos or 0
            found, span = f"'{token}'", Span(start, start + len(token))
        notes = ("expected one of: " + ", ".join(expected),) if expected else ()
        self.diagnostics.append(Diagnostic("E001", span, f"unexpected {found}", notes))

    def _incomplete(self, last: Token, name: Token) -> None:
        """Say what is really wrong when a statement stops after an operator."""
        start = last.start_pos or 0
        self.diagnostics[-1] = Diagnostic(
            "E001",
            Span(start, start + len(last)),
            f"expected a value after '{last}'",
            (f"'{name}' on the next line starts a new statement",),
        )

    def _tokens(self, parser: Any) -> Any:
        """The tokens after the error, skipping (and reporting) bad characters."""
        lexer_state = parser.lexer_thread.state
        while True:
            try:
                yield from parser.lexer_thread.lex(parser.parser_state)
                return
            except UnexpectedCharacters as bad:
                self._unexpected_character(bad.pos_in_stream or 0)
                pos = lexer_state.line_ctr.char_pos
                lexer_state.line_ctr.feed(self.text[pos : pos + 1])

    def _resynchronise(self, parser: Any, bad: Token) -> bool:
        stream = self._tokens(parser)
        values = parser.parser_state.value_stack
        if bad.type == "EQUAL" and values and _is_token(values[-1], "NAME"):
            # `y = 3 +` then `z = ...`: the name was taken as an operand; give it back.
            name = values[-1]
            parser.parser_state.state_stack.pop()
            values.pop()
            if values and isinstance(values[-1], Token) and values[-1].type != "EQUAL":
                self._incomplete(values[-1], name)
            if self._place(parser, [name, bad]):
                return True
        token: Token | None = bad
        while token is not None:
            following: Token | None = next(stream, None)
            sync = _sync_sequence(token, following)
            if sync is not None and self._place(parser, sync):
                if len(sync) == 2 or following is None:
                    return True
                try:  # the token read ahead while looking at `token`
                    parser.feed_token(following)
                    return True
                except UnexpectedToken as error:
                    self._unexpected_token(error)
            token = following
        return self._close_at_end(parser)

    def _close_at_end(self, parser: Any) -> bool:
        """End of file inside a block: close what is open, keeping a complete
        last statement (depth 0) before dropping a partial one."""
        conf = parser.parser_state.parse_conf
        for depth in [0, *_boundary_depths(parser)]:
            states = parser.parser_state.state_stack[: len(parser.parser_state.state_stack) - depth]
            for closers in range(4):
                if _simulate(conf, list(states), ["RBRACE"] * closers + ["$END"]):
                    self._pop(parser, depth)
                    for _ in range(closers):
                        end = len(self.text)
                        parser.feed_token(Token("RBRACE", "}", end, 0, 0, 0, 0, end))
                    return True
        return False

    def _place(self, parser: Any, sync: list[Token]) -> bool:
        """Pop the parser to the nearest statement boundary that accepts `sync`
        (closing a block first if that is what it takes), then feed it."""
        conf = parser.parser_state.parse_conf
        types = [t.type for t in sync]
        for depth in _boundary_depths(parser):
            states = parser.parser_state.state_stack[: len(parser.parser_state.state_stack) - depth]
            for prefix in ([], ["RBRACE"]):
                if _simulate(conf, list(states), prefix + types):
                    self._pop(parser, depth)
                    for _ in prefix:
                        parser.feed_token(Token.new_borrow_pos("RBRACE", "}", sync[0]))
                    for tok in sync:
                        parser.feed_token(tok)
                    return True
        return False

    def _pop(self, parser: Any, depth: int) -> None:
        """Drop the partial statement on top of the stack, remembering its name."""
        state = parser.parser_state
        if not depth:
            return
        dropped = state.value_stack[-depth:]
        for first, second in zip(dropped, dropped[1:], strict=False):
            if _is_token(first, "NAME") and _is_token(second, "EQUAL"):
                self.broken_names.add(str(first))
        del state.state_stack[-depth:]
        del state.value_stack[-depth:]


def _is_token(value: Any, kind: str) -> bool:
    return isinstance(value, Token) and value.type == kind


def _boundary_depths(parser: Any) -> list[int]:
    """Pop depths, nearest first, at which the parser sits between statements:
    a state that shifts both a name and '}' (inside a material or an output
    block) or shifts 'material' (top level)."""
    stack = parser.parser_state.state_stack
    table = parser.parser_state.parse_conf.states
    depths = []
    for depth in range(len(stack)):
        actions = table[stack[len(stack) - 1 - depth]]
        if _shifts(actions, "MATERIAL") or (
            _shifts(actions, "NAME") and _shifts(actions, "RBRACE")
        ):
            depths.append(depth)
    return depths


def _shifts(actions: dict[str, Any], token_type: str) -> bool:
    action = actions.get(token_type)
    return action is not None and action[0] is Shift


def _sync_sequence(token: Token, following: Token | None) -> list[Token] | None:
    """The tokens that restart a statement at `token`, if it starts one."""
    if token.type in _KEYWORD_SYNC:
        return [token]
    if token.type == "NAME" and following is not None and following.type == "EQUAL":
        return [token, following]
    return None


def _simulate(conf: Any, states: list[Any], token_types: list[str]) -> bool:
    """Run the LALR automaton on `states` without building values."""
    table = conf.states
    for token_type in token_types:
        while True:
            action = table[states[-1]].get(token_type)
            if action is None:
                return False
            kind, arg = action
            if kind is Shift:
                if token_type == "$END":
                    return False
                states.append(arg)
                break
            size = len(arg.expansion)
            if size:
                del states[-size:]
            goto = table[states[-1]].get(arg.origin.name)
            if goto is None:
                return False
            states.append(goto[1])
            if token_type == "$END" and states[-1] == conf.end_state:
                return True
    return True


@cache
def _lexer() -> _MatLexer:
    return _MatLexer(_lark().lexer_conf)


def _tokens(text: str) -> tuple[list[tuple[str, str, int, int]], list[ast.Comment]] | None:
    """(kind, text, start, end) of every token, and the comments; None at a
    character no terminal matches (Lark then reports it)."""
    lexer = _lexer()
    match, ignored, keywords, symbols = (
        lexer.spaced_pattern.match,
        lexer.ignored,
        lexer.keywords,
        lexer.symbols,
    )
    tokens: list[tuple[str, str, int, int]] = []
    comments: list[ast.Comment] = []
    pos, size = 0, len(text)
    while pos < size:
        found = match(text, pos)
        if found is None:
            return (tokens, comments) if lexer.space.fullmatch(text, pos) else None
        kind = found.lastgroup or ""
        start, pos = found.start(kind), found.end()
        value = text[start:pos]
        if kind == "NAME":
            tokens.append((keywords.get(value, "NAME"), value, start, pos))
        elif kind in ignored:
            comments.append(ast.Comment(value, Span(start, pos)))
        else:
            tokens.append((symbols[value] if kind == "SYMBOL" else kind, value, start, pos))
    return tokens, comments


def parse(source: Source) -> ParseResult:
    """Parse one source; returns the tree (possibly partial) and its diagnostics.
    A file without syntax errors takes the fast path (matc.parser_fast), which
    builds the same tree; anything else goes through Lark and its recovery."""
    lexed = _tokens(source.text)
    if lexed is not None:
        materials = parse_fast(lexed[0])
        if materials is not None:
            return ParseResult(ast.File(materials, tuple(lexed[1]), Span(0, len(source.text))), ())
    return _parse_with_lark(source)


def _parse_with_lark(source: Source) -> ParseResult:
    recovery = _Recovery(source.text)
    comments: list[ast.Comment] = []
    _CommentSink.current = comments
    tree: object
    try:
        tree = _lark().parse(source.text, on_error=recovery)
    except UnexpectedInput as error:  # recovery gave up: keep what we have
        recovery.diagnostics.append(
            Diagnostic("E001", Span(len(source.text), len(source.text)), f"cannot parse: {error}")
        )
        tree = ast.File((), (), Span(0, len(source.text)))
    finally:
        _CommentSink.current = []
    if not isinstance(tree, ast.File):
        tree = ast.File((), (), Span(0, len(source.text)))
    tree = ast.File(tree.materials, tuple(comments), Span(0, len(source.text)))
    return ParseResult(tree, tuple(recovery.diagnostics), frozenset(recovery.broken_names))
