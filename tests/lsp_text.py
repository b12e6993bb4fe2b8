"""Positions as LSP counts them, for the language-server tests: lines end at
"\\n", "\\r\\n" or a lone "\\r", characters are UTF-16 code units. One copy, so
every test converts (and applies edits) the same way."""

from __future__ import annotations

import bisect
import re
from collections.abc import Sequence

from lsprotocol import types


def utf16(text: str) -> int:
    return len(text.encode("utf-16-le")) // 2


def line_starts(text: str) -> list[int]:
    """Where LSP's lines begin: after each "\\n", "\\r\\n" and lone "\\r"."""
    return [0, *(m.end() for m in re.finditer(r"\r\n|\r|\n", text))]


def position(text: str, offset: int) -> types.Position:
    starts = line_starts(text)
    line = bisect.bisect_right(starts, offset) - 1
    return types.Position(line=line, character=utf16(text[starts[line] : offset]))


def offset(text: str, at: types.Position) -> int:
    """The character offset of an LSP position (past a line's end: its end)."""
    starts = line_starts(text)
    start = starts[at.line]
    end = starts[at.line + 1] if at.line + 1 < len(starts) else len(text)
    line = text[start:end].rstrip("\r\n")
    units = 0
    for index, char in enumerate(line):
        if units >= at.character:
            return start + index
        units += utf16(char)
    return start + len(line)


def apply_edits(text: str, edits: Sequence[types.TextEdit]) -> str:
    spans = sorted(
        ((offset(text, e.range.start), offset(text, e.range.end), e.new_text) for e in edits),
        reverse=True,
    )
    for start, end, new in spans:
        text = text[:start] + new + text[end:]
    return text


def editor_capabilities(
    general: types.GeneralClientCapabilities | None = None,
) -> types.ClientCapabilities:
    """What VS Code says it reads: Markdown (then plain text) in hovers, completion
    documentation and signature help; snippets. A client that says nothing gets
    plain strings and plain insert texts (tests/test_lsp_capabilities.py)."""
    formats = [types.MarkupKind.Markdown, types.MarkupKind.PlainText]
    return types.ClientCapabilities(
        general=general,
        text_document=types.TextDocumentClientCapabilities(
            hover=types.HoverClientCapabilities(content_format=formats),
            completion=types.CompletionClientCapabilities(
                completion_item=types.ClientCompletionItemOptions(
                    documentation_format=formats, snippet_support=True
                )
            ),
            signature_help=types.SignatureHelpClientCapabilities(
                signature_information=types.ClientSignatureInformationOptions(
                    documentation_format=formats
                )
            ),
        ),
    )
