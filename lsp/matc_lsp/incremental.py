"""Reusing a finished analysis for a newer text of the same document.

The server keeps the last finished analysis of each document (its base). A
newer text differs from the base's by one replaced region (`Edit`, found from
the common prefix and suffix, so any number of edits since the base count as
one). When the edit keeps the meaning (`same_meaning`: the region's lines lex
to the same tokens, only whitespace or non-doc comments changed), a full
analysis of the new text would be the base's with every position past the
region moved by the edit's length: a `Translation` moves diagnostics, hovers
and completions between the two texts instead of analysing 10,000 nodes
again. Otherwise the same translation gives an answer from the base while the
new text is analysed (off the event loop: matc_lsp.background).

Positions in the region itself have no counterpart in the base; they are the
caller's to handle (`Translation.to_old` returns None).
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from attrs import evolve
from lsprotocol import types

from matc.syntax.lexer import Lexed, lex
from matc.syntax.source import Source
from matc_lsp.convert import lsp_position, offset_of

# Past this many characters of changed lines the region is lexed no more: a
# fresh analysis costs less than comparing most of the file.
MAX_REGION = 4_000


@dataclass(frozen=True)
class Edit:
    """Old text [start, old_end) became new text [start, new_end)."""

    start: int
    old_end: int
    new_end: int

    @property
    def delta(self) -> int:
        return self.new_end - self.old_end

    def start_to_new(self, offset: int) -> int:
        """Where something starting at old `offset` starts now (after an insertion there)."""
        return offset + self.delta if offset >= self.old_end else min(offset, self.start)

    def end_to_new(self, offset: int) -> int:
        """Where something ending at old `offset` ends now (before an insertion there)."""
        return offset if offset <= self.start else max(offset + self.delta, self.start)

    def to_old(self, offset: int) -> int | None:
        """The base's offset of a new offset; None at or inside the region."""
        if offset < self.start:
            return offset
        return offset - self.delta if offset > self.new_end else None


def edit_between(old: str, new: str) -> Edit:
    """The one region that differs: the longest common prefix, then suffix."""
    limit = min(len(old), len(new))
    prefix = _common(limit, lambda a, b: old[a:b] == new[a:b])
    n, m = len(old), len(new)
    suffix = _common(limit - prefix, lambda a, b: old[n - b : n - a] == new[m - b : m - a])
    return Edit(prefix, n - suffix, m - suffix)


def _common(limit: int, same: Callable[[int, int], bool]) -> int:
    """The largest k <= limit whose first k characters agree, `same(a, b)` saying
    whether characters a to b do. Galloping, then a binary search, each probe
    comparing only the characters not known to agree: the cost follows the
    answer (one pass over it), not the text's length per step."""
    low, step = 0, 64
    while low + step <= limit and same(low, low + step):
        low, step = low + step, step * 2
    high = min(limit, low + step)
    while low < high:
        middle = (low + high + 1) // 2
        if same(low, middle):
            low = middle
        else:
            high = middle - 1
    return low


def edited(source: Source, text: str, edit: Edit) -> Source:
    """`source` after `edit` (its new text `text`), its line table made from the
    old one: the lines before the edit kept, those after moved, only the
    edited ones found again (a keystroke in 10,000 lines does not split them
    all). A text with a "\\r" anywhere is split anew: an edit may join or part
    a "\\r\\n"."""
    new = Source(source.path, text)
    if "\r" in text or "\r" in source.text:
        return new
    starts = source.line_starts()
    kept = bisect.bisect_right(starts, edit.start)
    moved = bisect.bisect_right(starts, edit.old_end)
    region = text[edit.start : edit.new_end]
    inside = [edit.start + m.end() for m in re.finditer("\n", region)]
    after = starts[moved:] if not edit.delta else [s + edit.delta for s in starts[moved:]]
    # Source fills its table on first use; filled here, it is never split.
    new._line_starts.extend([*starts[:kept], *inside, *after])
    return new


def _line_bounds(text: str, start: int, end: int) -> tuple[int, int]:
    """The whole lines around [start, end)."""
    first = max(text.rfind("\n", 0, start), text.rfind("\r", 0, start)) + 1
    ends = [i for i in (text.find("\n", end), text.find("\r", end)) if i >= 0]
    return first, min(ends) if ends else len(text)


def same_meaning(old: str, new: str, edit: Edit) -> bool:
    """Whether the edit changed only whitespace or comments that are no node's
    documentation: the lines it touches lex to the same tokens. A block comment
    may run across lines, so a region near one is never judged here."""
    first, last = _line_bounds(old, edit.start, edit.old_end)
    if last - first > MAX_REGION:
        return False
    before, after = old[first:last], new[first : last + edit.delta]
    if any(mark in text for text in (before, after) for mark in ("/*", "*/")):
        return False
    old_lexed, new_lexed = lex(before), lex(after)
    if old_lexed.bad or new_lexed.bad:  # characters no token matches: one error per run of them
        return False
    return _meaning(old_lexed) == _meaning(new_lexed)


def _meaning(lexed: Lexed) -> tuple[object, ...]:
    tokens = tuple((kind, value) for kind, value, _, _ in lexed.tokens)
    docs = tuple(c.text for c in lexed.comments if c.text.startswith("///"))
    return tokens, docs


@dataclass(frozen=True)
class Translation:
    """LSP positions and ranges between the base's text and the new one."""

    old: Source
    new: Source
    edit: Edit

    @staticmethod
    def between(old: Source, new: Source) -> Translation:
        return Translation(old, new, edit_between(old.text, new.text))

    def to_old(self, position: types.Position) -> types.Position | None:
        """The base's position of a new one; None from the region to the end of
        its last line (completion reads the line before the cursor: whether a
        statement begins there, or a setting)."""
        offset = offset_of(self.new, position)
        if self.edit.start <= offset <= _line_bounds(self.new.text, offset, self.edit.new_end)[1]:
            return None
        old = self.edit.to_old(offset)
        return None if old is None else lsp_position(self.old, old)

    def range_to_new(self, where: types.Range) -> types.Range:
        start = self.edit.start_to_new(offset_of(self.old, where.start))
        end = max(start, self.edit.end_to_new(offset_of(self.old, where.end)))
        return types.Range(start=lsp_position(self.new, start), end=lsp_position(self.new, end))

    def diagnostics(self, found: Sequence[types.Diagnostic], uri: str) -> list[types.Diagnostic]:
        """The base's published diagnostics at their places in the new text (related
        information in other files stays where it is)."""
        return [self._diagnostic(d, uri) for d in found]

    def _diagnostic(self, diagnostic: types.Diagnostic, uri: str) -> types.Diagnostic:
        related = [
            evolve(r, location=evolve(r.location, range=self.range_to_new(r.location.range)))
            if r.location.uri == uri
            else r
            for r in diagnostic.related_information or ()
        ]
        return evolve(
            diagnostic,
            range=self.range_to_new(diagnostic.range),
            related_information=related if diagnostic.related_information is not None else None,
        )

    def hover(self, found: types.Hover | None) -> types.Hover | None:
        if found is None or found.range is None:
            return found
        return evolve(found, range=self.range_to_new(found.range))

    def completion(self, found: types.CompletionList) -> types.CompletionList:
        items = [self._item(item) for item in found.items]
        return evolve(found, items=items)

    def _item(self, item: types.CompletionItem) -> types.CompletionItem:
        edit = item.text_edit
        if isinstance(edit, types.TextEdit):
            return evolve(item, text_edit=evolve(edit, range=self.range_to_new(edit.range)))
        if isinstance(edit, types.InsertReplaceEdit):
            moved = evolve(
                edit,
                insert=self.range_to_new(edit.insert),
                replace=self.range_to_new(edit.replace),
            )
            return evolve(item, text_edit=moved)
        return item
