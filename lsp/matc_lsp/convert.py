"""Compiler data to LSP types, and LSP positions to offsets. LSP counts
characters in UTF-16 code units; the compiler's spans count Python characters
(code points). Lines and characters here are 0-based, as LSP's. A span of a
program (matc.syntax.source.SourceMap) may lie in an imported file: it becomes
that file's URI and a range in its text (`lsp_location`)."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence

from lsprotocol import types
from pygls.uris import from_fs_path

from matc.diagnostics import Diagnostic, Severity
from matc.syntax.source import Source, SourceMap, Span, source_map

UNTITLED = "untitled.mat"  # the path a document without one is analysed under


def _utf16(text: str) -> int:
    return len(text.encode("utf-16-le")) // 2


def lsp_position(source: Source, offset: int) -> types.Position:
    line, column = source.line_col(min(offset, len(source.text)))
    before = source.line_text(line)[: column - 1] if source.text else ""
    return types.Position(line=line - 1, character=_utf16(before))


def lsp_range(source: Source, span: Span) -> types.Range:
    return types.Range(start=lsp_position(source, span.start), end=lsp_position(source, span.end))


def offset_of(source: Source, position: types.Position) -> int:
    """The character offset of an LSP position (clamped into the text)."""
    starts = source.line_starts()
    if position.line >= len(starts):
        return len(source.text)
    text = source.line_text(position.line + 1)
    units = 0
    for index, char in enumerate(text):
        if units >= position.character:
            return starts[position.line] + index
        units += _utf16(char)
    return starts[position.line] + len(text)


def file_uri(path: str) -> str:
    """The `file:` URI of a path (an imported file's, as editors open it)."""
    return from_fs_path(os.path.abspath(path)) or path


def lsp_location(sources: SourceMap, span: Span, main_uri: str) -> types.Location:
    """Where a program span is: `main_uri` for the main file, else the imported file's URI."""
    source, start = sources.locate(span.start)
    local = Span(start, start + (span.end - span.start))
    uri = main_uri if source is sources.main else file_uri(source.path)
    return types.Location(uri=uri, range=lsp_range(source, local))


def to_lsp_diagnostic(
    source: Source | SourceMap, diagnostic: Diagnostic, uri: str
) -> types.Diagnostic:
    """A diagnostic of the main file (its notes may point into imported files)."""
    sources = source_map(source)
    severity = (
        types.DiagnosticSeverity.Error
        if diagnostic.severity is Severity.ERROR
        else types.DiagnosticSeverity.Warning
    )
    related = [
        types.DiagnosticRelatedInformation(
            location=lsp_location(sources, r.span, uri), message=r.message
        )
        for r in diagnostic.related
    ]
    message = diagnostic.message
    if diagnostic.suggestion is not None:
        message += f" (did you mean '{diagnostic.suggestion}'?)"
    return types.Diagnostic(
        range=lsp_range(sources.main, diagnostic.span),
        message=message,
        severity=severity,
        code=diagnostic.code,
        source="matc",
        related_information=related or None,
        tags=[types.DiagnosticTag.Unnecessary] if diagnostic.unnecessary else None,
    )


def markup_for(
    content: types.MarkupContent, formats: Sequence[types.MarkupKind] | None
) -> types.MarkupContent | str:
    """`content` as the client can read it. Our Markdown reads well as plain
    text, so a client that did not name Markdown gets the same words: as
    plaintext markup if it named that, else as a bare string (LSP's oldest form)."""
    if content.kind != types.MarkupKind.Markdown or types.MarkupKind.Markdown in (formats or []):
        return content
    if types.MarkupKind.PlainText in (formats or []):
        return types.MarkupContent(kind=types.MarkupKind.PlainText, value=content.value)
    return content.value


_PLACEHOLDER = re.compile(r"\$\{\d+:([^}]*)\}|\$\d+")


def plain_insert(item: types.CompletionItem) -> types.CompletionItem:
    """A snippet completion for a client without snippets: the text with each
    placeholder's default written out (`multiply(a, b)`)."""
    if item.insert_text_format != types.InsertTextFormat.Snippet or item.insert_text is None:
        return item
    item.insert_text = _PLACEHOLDER.sub(lambda m: m.group(1) or "", item.insert_text)
    item.insert_text_format = types.InsertTextFormat.PlainText
    return item
