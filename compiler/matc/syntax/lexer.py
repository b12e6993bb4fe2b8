"""The one lexer of .mat text, built from the terminals of grammar/matc_grammar/mat.lark.

The grammar defines every terminal once; this module compiles them into one
`re` pattern (a token with the whitespace before it, so whitespace takes no
match of its own) and lexes a whole file at once. Both parsers read its tokens:
the fast path (matc.syntax.parser_fast) and Lark, which is given them one by one
(matc.syntax.recovery), so the two can never disagree about a token. Line numbers are
left to the diagnostics, which compute them from offsets.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from functools import cache
from importlib import resources

from lark import Lark, Token, Transformer
from lark.lexer import Lexer, TerminalDef

from matc.syntax import tree as ast
from matc.syntax.source import Span

# (terminal, text, start, end): the tokens both parsers read.
RawToken = tuple[str, str, int, int]

# The keywords that begin a statement; with a name (`name =`) and '}', they are
# where recovery starts again and where the fast path expects a statement.
STATEMENT_KEYWORDS = frozenset({"SHADING", "BLEND", "PARAM", "OUTPUT", "RETURN"})
# The keywords that begin an item of the file: a material, a node, an import.
ITEM_KEYWORDS = frozenset({"MATERIAL", "NODE", "IMPORT"})


@dataclass(frozen=True)
class Lexed:
    tokens: list[RawToken]
    comments: tuple[ast.Comment, ...]
    bad: tuple[int, ...]  # offsets of characters that no terminal matches


class Scanner:
    """The grammar's terminals as one pattern. Keywords are names the grammar
    spells as strings (so `materials` is a name), as in Lark's own lexers."""

    def __init__(self, terminals: Collection[TerminalDef], ignore: Collection[str]) -> None:
        strings = {t.pattern.value: t.name for t in terminals if t.pattern.type == "str"}
        regexps = {t.name: t.pattern.to_regexp() for t in terminals if t.pattern.type == "re"}
        self.ignored = frozenset(ignore)
        self.keywords = {value: name for value, name in strings.items() if value.isidentifier()}
        self.symbols = {value: name for value, name in strings.items() if not value.isidentifier()}
        # Ignored terminals (comments) before the others, so `//` is never two
        # slashes; NAME, the commonest token, first of all: no other terminal
        # begins with a letter or "_", so the order changes no match.
        order = sorted(regexps, key=lambda n: (n != "NAME", n not in self.ignored))
        alternatives = [f"(?P<{name}>{regexps[name]})" for name in order if name != "WS"]
        symbols = sorted(self.symbols, key=len, reverse=True)
        alternatives.append("(?P<SYMBOL>" + "|".join(re.escape(s) for s in symbols) + ")")
        self.space = re.compile(regexps["WS"])
        self.pattern = re.compile(f"(?:{regexps['WS']})?(?:" + "|".join(alternatives) + ")")

    def lex(self, text: str) -> Lexed:
        match, ignored, keywords, symbols = (
            self.pattern.match,
            self.ignored,
            self.keywords,
            self.symbols,
        )
        tokens: list[RawToken] = []
        comments: list[ast.Comment] = []
        bad: list[int] = []
        pos, size = 0, len(text)
        while pos < size:
            found = match(text, pos)
            if found is None:  # only whitespace, or a character nothing matches
                space = self.space.match(text, pos)
                pos = space.end() if space else pos
                if pos < size:
                    bad.append(pos)
                    pos += 1
                continue
            kind = found.lastgroup or ""
            start, pos = found.start(kind), found.end()
            value = text[start:pos]
            if kind == "NAME":
                tokens.append((keywords.get(value, "NAME"), value, start, pos))
            elif kind in ignored:
                comments.append(ast.Comment(value, Span(start, pos)))
            else:
                tokens.append((symbols[value] if kind == "SYMBOL" else kind, value, start, pos))
        return Lexed(tokens, tuple(comments), tuple(bad))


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
    text = resources.files("matc_grammar").joinpath("mat.lark").read_text(encoding="utf-8")
    return Lark(
        text,
        parser="lalr",
        lexer=TokenFeed,
        keep_all_tokens=True,
        maybe_placeholders=True,
        transformer=transformer,
        cache=True,
    )


@cache
def grammar() -> Lark:
    """The grammar with Lark's plain trees: the terminals, and recovery's parser."""
    return load()


@cache
def scanner() -> Scanner:
    lark = grammar()
    return Scanner(lark.terminals, lark.lexer_conf.ignore)


def lex(text: str) -> Lexed:
    return scanner().lex(text)


def keywords() -> frozenset[str]:
    """The reserved words of the language, read from the grammar."""
    return frozenset(scanner().keywords)
