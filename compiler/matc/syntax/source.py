"""Source text and spans.

A span is a pair of character offsets into one source text; line and column are
computed only when a message is printed (1-based line, 1-based column counted in
characters).

A line ends at "\n", "\r\n" or a lone "\r", as LSP counts lines, so `matc check`
and an editor name the same line. Nothing else ends one: not the form feed,
vertical tab, NEL or the Unicode separators that Python's `str.splitlines` takes.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass, field
from itertools import accumulate

from matc.quick_init import quick_init

LINE_BREAK = re.compile(r"\r\n?|\n")


def line_starts(text: str) -> list[int]:
    """The offset at which each line of `text` begins (the first is 0)."""
    if "\r" in text:
        return [0, *(m.end() for m in LINE_BREAK.finditer(text))]
    # Only "\n" breaks lines: summing line lengths is 3x faster than matching.
    return [0, *accumulate(len(line) + 1 for line in text.split("\n")[:-1])]


@quick_init
@dataclass(frozen=True, slots=True)
class Span:
    """Half-open character range [start, end) in a source text."""

    start: int
    end: int

    def cover(self, other: Span) -> Span:
        return Span(min(self.start, other.start), max(self.end, other.end))


NO_SPAN = Span(0, 0)


@dataclass(frozen=True)
class Source:
    """One source file: its display path and its text."""

    path: str
    text: str
    _line_starts: list[int] = field(default_factory=list, init=False, repr=False, compare=False)

    def line_starts(self) -> list[int]:
        if not self._line_starts:
            self._line_starts.extend(line_starts(self.text))
        return self._line_starts

    def line_col(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of a character offset."""
        starts = self.line_starts()
        line = bisect.bisect_right(starts, offset) - 1
        return line + 1, offset - starts[line] + 1

    def line_text(self, line: int) -> str:
        """The text of a 1-based line, without its line break."""
        starts = self.line_starts()
        begin = starts[line - 1]
        if line >= len(starts):
            return self.text[begin:]
        # A line holds no "\r" or "\n" but its break ("\n", "\r\n" or "\r").
        return self.text[begin : starts[line]].rstrip("\r\n")

    def location(self, span: Span) -> str:
        line, col = self.line_col(span.start)
        return f"{self.path}:{line}:{col}"


# Imported files' spans lie above every main file's offsets: the main file is
# at 0, each imported file at its own base (matc.imports), so a span says which
# file it is in and the IR needs no file field.
IMPORTED_BASE = 1 << 40


@dataclass(frozen=True)
class SourceMap:
    """The main source and the imported ones, each at its base offset: where
    a span of the whole program is (file, line, column)."""

    main: Source
    imported: tuple[tuple[int, Source], ...] = ()  # (base, source), bases ascending

    def locate(self, offset: int) -> tuple[Source, int]:
        """The file that holds a program offset, and the offset inside it."""
        if offset < IMPORTED_BASE or not self.imported:
            return self.main, offset
        bases = [base for base, _ in self.imported]
        index = bisect.bisect_right(bases, offset) - 1
        if index < 0:
            return self.main, offset
        base, source = self.imported[index]
        return source, offset - base

    def file_of(self, span: Span) -> Source:
        return self.locate(span.start)[0]

    def local(self, span: Span) -> Span:
        """The span as offsets into its own file's text."""
        source, start = self.locate(span.start)
        return Span(start, start + (span.end - span.start))

    def location(self, span: Span) -> str:
        source, start = self.locate(span.start)
        return source.location(Span(start, start))


def source_map(source: Source | SourceMap) -> SourceMap:
    return source if isinstance(source, SourceMap) else SourceMap(source)
