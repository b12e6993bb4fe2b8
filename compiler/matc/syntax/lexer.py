"""The one lexer of .mat text, built from the terminals of grammar/matc_grammar/mat.lark.

The grammar defines every terminal once; this module compiles them into one
`re` pattern (a token with the whitespace before it, so whitespace takes no
match of its own) and lexes a whole file at once. Both parsers read its tokens:
the fast path (matc.syntax.parser_fast) and Lark, which is given them one by one
(matc.syntax.recovery), so the two can never disagree about a token. Line numbers are
left to the diagnostics, which compute them from offsets.

The terminals come from grammar/matc_grammar/terminals.json, Lark's reading of
the grammar saved beside it with the grammar's checksum (tests/test_cold_start.py
holds it to Lark's; `--update-golden` rewrites it): importing Lark and loading
its parser from cache cost a start more than the whole compile of an example,
and a file without a syntax error needs nothing else of Lark. Where the
checksum is not the grammar's (the grammar was edited), the terminals are
read through Lark, as before; nothing is ever written at run time, so a
read-only installation is fine.
"""

from __future__ import annotations

import json
import os
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING

import matc_grammar
from matc.syntax import tree as ast
from matc.syntax.source import Span

if TYPE_CHECKING:
    from lark import Lark

# (terminal, text, start, end): the tokens both parsers read.
RawToken = tuple[str, str, int, int]

# The keywords that begin a statement; with a name (`name =`) and '}', they are
# where recovery starts again and where the fast path expects a statement.
STATEMENT_KEYWORDS = frozenset({"SHADING", "BLEND", "PARAM", "OUTPUT", "RETURN"})
# The keywords that begin an item of the file: a material, a node, a scene, an import.
ITEM_KEYWORDS = frozenset({"MATERIAL", "NODE", "SCENE", "IMPORT"})


@dataclass(frozen=True)
class Lexed:
    tokens: list[RawToken]
    comments: tuple[ast.Comment, ...]
    bad: tuple[int, ...]  # offsets of characters that no terminal matches


@dataclass(frozen=True)
class TerminalTable:
    """The grammar's terminals: those spelled as strings by their text, the
    others as regular expressions, in the grammar's order, and the ignored ones."""

    strings: Mapping[str, str]  # text -> terminal name
    patterns: Mapping[str, str]  # terminal name -> regular expression
    ignore: tuple[str, ...]


class Scanner:
    """The grammar's terminals as one pattern. Keywords are names the grammar
    spells as strings (so `materials` is a name), as in Lark's own lexers."""

    def __init__(self, terminals: TerminalTable) -> None:
        strings, regexps = terminals.strings, terminals.patterns
        self.ignored = frozenset(terminals.ignore)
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


GRAMMAR_FILE = "mat.lark"
TERMINALS_FILE = "terminals.json"


def _grammar_path(name: str) -> str:
    # A plain path, as importlib.resources gives for a package installed as
    # files (this one always is: pyproject.toml's packages), without its import.
    return os.path.join(os.path.dirname(matc_grammar.__file__), name)


def grammar_text() -> str:
    with open(_grammar_path(GRAMMAR_FILE), encoding="utf-8") as file:
        return file.read()


def checksum(text: str) -> str:
    """What ties terminals.json to the grammar text it was read from."""
    return f"crc32:{zlib.crc32(text.encode('utf-8')):08x}"


def table_json(terminals: TerminalTable, text: str) -> str:
    """terminals.json's text: deterministic, one terminal a line."""
    data = {
        "grammar": checksum(text),
        "strings": dict(terminals.strings),
        "patterns": dict(terminals.patterns),
        "ignore": list(terminals.ignore),
    }
    return json.dumps(data, indent=1, ensure_ascii=True) + "\n"


def _saved_terminals(text: str) -> TerminalTable | None:
    try:
        with open(_grammar_path(TERMINALS_FILE), encoding="utf-8") as file:
            data = json.load(file)
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("grammar") != checksum(text):
        return None  # another grammar's table (or not a table): ask Lark
    return TerminalTable(data["strings"], data["patterns"], tuple(data["ignore"]))


@cache
def terminals() -> TerminalTable:
    """The grammar's terminals: saved, or read through Lark if the grammar changed."""
    text = grammar_text()
    saved = _saved_terminals(text)
    if saved is not None:
        return saved
    from matc.syntax.parser_lark import terminal_table

    return terminal_table(grammar())


@cache
def grammar() -> Lark:
    """The grammar with Lark's plain trees: recovery's parser, the printer's
    precedence (imports Lark: matc.syntax.parser_lark)."""
    from matc.syntax.parser_lark import load

    return load()


@cache
def scanner() -> Scanner:
    return Scanner(terminals())


def lex(text: str) -> Lexed:
    return scanner().lex(text)


def keywords() -> frozenset[str]:
    """The reserved words of the language, read from the grammar."""
    return frozenset(scanner().keywords)
