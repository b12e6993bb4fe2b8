"""Error recovery: Lark's LALR automaton decides which tokens of a broken file
to keep, through its public interactive parser only.

The tokens of matc.syntax.lexer are fed one by one (`InteractiveParser.feed_token`).
At an unexpected token the recogniser records a diagnostic, skips to the next
token that can start a statement (`name =`, a keyword, `}`), goes back to the
nearest statement boundary that accepts it (closing a block first if that is
what it takes) and goes on; so one run reports every broken statement and
keeps every good one. What comes out is the list of tokens kept (plus any `}`
it had to add): a file of the grammar, from which matc.syntax.parser builds the tree.

Boundaries. Each open level (the file, a material's block, an output block)
keeps a copy of the parser taken where its current statement began. Going back
to a level is resuming from that copy; whether a level accepts a statement is
found by feeding copies. Copies share their values with the parser they came
from (`copy(deepcopy_values=False)`), and Lark extends the list of a repetition
in place, so the values this parser builds are never read: they are Lark's
plain trees, and the real tree is built afterwards from the tokens kept.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from itertools import pairwise

from lark import Lark
from lark.exceptions import UnexpectedToken
from lark.parsers.lalr_interactive_parser import InteractiveParser

from matc.diagnostics import Diagnostic
from matc.syntax.lexer import ITEM_KEYWORDS, STATEMENT_KEYWORDS, Lexed, RawToken
from matc.syntax.parser_lark import token
from matc.syntax.source import Span

_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "HEX_COLOR": "a colour",
    "STRING": "a string",
    "$END": "end of file",
}
_RESTARTS = STATEMENT_KEYWORDS | ITEM_KEYWORDS | {"RBRACE"}  # a statement (or block) again
_END: RawToken = ("$END", "", 0, 0)
# What follows a name that starts a statement: `=` (a binding, a field, a
# setting) or a name (a scene's `light NAME: ...`, which only a scene accepts).
_SECOND = frozenset({"EQUAL", "NAME"})


@dataclass(frozen=True)
class Recovered:
    tokens: list[RawToken] | None  # None: recovery gave up (it never has, so far)
    diagnostics: tuple[Diagnostic, ...]
    broken_names: frozenset[str]  # bindings dropped with a syntax error


@dataclass(frozen=True)
class _Level:
    boundary: InteractiveParser  # the parser where this level's current statement began
    start: int  # that statement's first token, as an index into the tokens kept
    opened: int  # the first token after the '{' that opened the level
    # The '}' is taken, but the block stays open to recovery until the next token
    # (as in the LALR stack: the block is reduced when the next token comes).
    closed: bool = False


def recover(lark: Lark, lexed: Lexed, text: str) -> Recovered:
    """Feed the tokens of a file to `lark`, recovering at every syntax error."""
    recogniser = _Recogniser(lark, text)
    kept = recogniser.run(lexed)
    return Recovered(kept, tuple(recogniser.diagnostics), frozenset(recogniser.broken_names))


def _copy(parser: InteractiveParser) -> InteractiveParser:
    """A parser that goes on independently (its values shared: see the docstring)."""
    copied: InteractiveParser = parser.copy(deepcopy_values=False)  # type: ignore[no-untyped-call]
    return copied


def _accepts(parser: InteractiveParser, tokens: list[RawToken]) -> bool:
    """Whether `parser` takes these tokens (a copy is fed; `parser` is left alone)."""
    probe = _copy(parser)
    try:
        for raw in tokens:
            if raw[0] == "$END":
                probe.feed_eof()  # type: ignore[no-untyped-call]
            else:
                probe.feed_token(token(raw))
    except UnexpectedToken:
        return False
    return True


class _Recogniser:
    def __init__(self, lark: Lark, text: str) -> None:
        self.lark = lark
        self.text = text
        self.diagnostics: list[Diagnostic] = []
        self.broken_names: set[str] = set()
        self.kept: list[RawToken] = []  # the tokens the parser has taken, in order
        self.parser = lark.parse_interactive()
        self.levels = [_Level(_copy(self.parser), 0, 0)]

    def run(self, lexed: Lexed) -> list[RawToken] | None:
        stream = self._stream(lexed)
        for raw in stream:
            try:
                self._feed(raw)
            except UnexpectedToken as error:
                self._unexpected_token(error)
                if not self._resynchronise(raw, stream):
                    self._give_up(error)
                    return None
        try:
            self.parser.feed_eof()  # type: ignore[no-untyped-call]
        except UnexpectedToken as error:
            self._unexpected_token(error)
            if not self._close_at_end():
                self._give_up(error)
                return None
        return self.kept

    def _give_up(self, error: UnexpectedToken) -> None:
        end = len(self.text)
        self.diagnostics.append(Diagnostic("E001", Span(end, end), f"cannot parse: {error}"))

    # ---- feeding ----

    def _stream(self, lexed: Lexed) -> Iterator[RawToken]:
        """The tokens, reporting each bad character as it is passed (so the
        diagnostics come in the order the parser meets them)."""
        bad = iter(lexed.bad)
        pending = next(bad, None)
        for raw in lexed.tokens:
            while pending is not None and pending < raw[2]:
                self._unexpected_character(pending)
                pending = next(bad, None)
            yield raw
        while pending is not None:
            self._unexpected_character(pending)
            pending = next(bad, None)

    def _feed(self, raw: RawToken) -> None:
        """Feed one token (raises UnexpectedToken), keeping the levels up to date."""
        kind = raw[0]
        boundary = _copy(self.parser) if self._starts(kind) else None
        self.parser.feed_token(token(raw))
        self.kept.append(raw)
        if self.levels[-1].closed:
            self.levels.pop()
        if boundary is not None:
            here = _Level(boundary, len(self.kept) - 1, self.levels[-1].opened, kind == "RBRACE")
            self.levels[-1] = here
        if kind == "LBRACE":
            after = len(self.kept)
            self.levels.append(_Level(_copy(self.parser), after, after))

    def _starts(self, kind: str) -> bool:
        """Whether a token of this kind, if taken now, starts a statement (or
        ends a block): a keyword or '}' always does; a name does where the
        parser could close the block."""
        if kind in _RESTARTS:
            return True
        if kind != "NAME":
            return False
        choices = self.parser.choices()  # type: ignore[no-untyped-call]
        if "RBRACE" not in choices:  # (a quick no: the full answer takes a copy)
            return False
        return _accepts(self.parser, [("RBRACE", "}", 0, 0)])

    # ---- diagnostics ----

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
        found_token = error.token
        expected = sorted({self._describe(t) for t in error.expected if not t.startswith("__")})
        if found_token.type == "$END":
            found, span = "end of file", Span(len(self.text), len(self.text))
        else:
            start = found_token.start_pos or 0
            found, span = f"'{found_token}'", Span(start, start + len(found_token))
        notes = ("expected one of: " + ", ".join(expected),) if expected else ()
        self.diagnostics.append(Diagnostic("E001", span, f"unexpected {found}", notes))

    def _describe(self, terminal: str) -> str:
        if terminal in _WORDS:
            return _WORDS[terminal]
        try:
            return f"'{self.lark.get_terminal(terminal).pattern.value}'"
        except KeyError:
            return terminal.lower()

    def _incomplete(self, last: RawToken, name: RawToken) -> None:
        """Say what is really wrong when a statement stops after an operator."""
        start = last[2]
        self.diagnostics[-1] = Diagnostic(
            "E001",
            Span(start, start + len(last[1])),
            f"expected a value after '{last[1]}'",
            (f"'{name[1]}' on the next line starts a new statement",),
        )

    # ---- recovery ----

    def _resynchronise(self, bad: RawToken, stream: Iterator[RawToken]) -> bool:
        kept = self.kept
        if bad[0] == "EQUAL" and kept and kept[-1][0] == "NAME":
            # `y = 3 +` then `z = ...`: the name was taken as an operand; give it back.
            # (A name not at a boundary sits on a token: the operator, if not '='.)
            name = kept[-1]
            if len(kept) > 1 and kept[-2][0] != "EQUAL":
                self._incomplete(kept[-2], name)
            if self._place([name, bad]):
                return True
        current: RawToken | None = bad
        depth = 0  # the '{' skipped and not yet closed: `light a point { x = 1 }`
        while current is not None:
            following = next(stream, None)
            depth += current[0] == "LBRACE"
            if depth and current[0] == "RBRACE":  # closes a skipped block, not a kept one
                depth -= 1
                current = following
                continue
            # Inside a skipped block only a keyword restarts: its `name =` belong to it.
            sync = _sync_sequence(current, following)
            if depth and sync is not None and len(sync) == 2:
                sync = None
            if sync is not None and self._place(sync):
                if len(sync) == 2 or following is None:
                    return True
                try:  # the token read ahead while looking at `current`
                    self._feed(following)
                    return True
                except UnexpectedToken as error:
                    self._unexpected_token(error)
            current = following
        return self._close_at_end()

    def _place(self, sync: list[RawToken]) -> bool:
        """Go back to the nearest boundary that accepts `sync` (closing a block
        first if that is what it takes), then feed it."""
        close = ("RBRACE", "}", sync[0][2], sync[0][3])
        for index in reversed(range(len(self.levels))):
            for tokens in (sync, [close, *sync]):
                if _accepts(self.levels[index].boundary, tokens):
                    self._back_to(index)
                    for raw in tokens:
                        self._feed(raw)
                    return True
        return False

    def _close_at_end(self) -> bool:
        """End of file inside a block: close what is open, keeping a complete
        last statement (where the parser is) before dropping a partial one."""
        end = len(self.text)
        close = ("RBRACE", "}", end, end)
        boundaries = [self.parser, *(level.boundary for level in reversed(self.levels))]
        for depth, parser in enumerate(boundaries):
            for closers in range(4):
                if _accepts(parser, [close] * closers + [_END]):
                    if depth:
                        self._back_to(len(self.levels) - depth)
                    for _ in range(closers):
                        self._feed(close)
                    return True
        return False

    def _back_to(self, index: int) -> None:
        """Resume from level `index`'s boundary, remembering the bindings dropped."""
        levels = self.levels
        for inner in range(index, len(levels)):
            end = levels[inner + 1].opened if inner + 1 < len(levels) else len(self.kept)
            statement = self.kept[levels[inner].start : end]
            self.broken_names.update(a[1] for a, b in pairwise(statement) if _is_binding(a, b))
        level = levels[index]
        self.parser = _copy(level.boundary)
        del self.kept[level.start :]
        del levels[index + 1 :]
        levels[index] = replace(level, closed=False)  # back before its '}', if it had one


def _is_binding(first: RawToken, second: RawToken) -> bool:
    return first[0] == "NAME" and second[0] == "EQUAL"


def _sync_sequence(current: RawToken, following: RawToken | None) -> list[RawToken] | None:
    """The tokens that restart a statement at `current`, if it starts one."""
    if current[0] in _RESTARTS:
        return [current]
    if current[0] == "NAME" and following is not None and following[0] in _SECOND:
        return [current, following]
    return None
