"""Open documents whose lines are LSP's: they end at "\\n", "\\r\\n" or "\\r" only.

pygls splits a document with `str.splitlines`, which also breaks at "\\x0b",
"\\x0c", "\\x1c"-"\\x1e", "\\x85", "\\u2028" and "\\u2029": an incremental change
after one of those lands on the wrong line, and the server's text drifts from
the editor's. Here every change is applied through matc.syntax.source's definition of
a line (the compiler's diagnostics use the same), and a character past the end
of a line means the end of that line, as LSP says.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any

from lsprotocol import types
from pygls.protocol import LanguageServerProtocol, lsp_method
from pygls.workspace import TextDocument, Workspace

from matc.syntax.source import Source
from matc_lsp.convert import UNTITLED, offset_of
from matc_lsp.incremental import Edit, edited


class LspLinesDocument(TextDocument):
    """A pygls document with LSP's lines and LSP's clamping of positions, and its
    text as a matc Source whose line table follows each change (`matc_source`)."""

    _matc_source: Source | None = None

    @property
    def lines(self) -> Sequence[str]:
        text = self.source
        starts = self.matc_source().line_starts()
        ends = [*starts[1:], len(text)]
        return tuple(text[a:b] for a, b in zip(starts, ends, strict=True) if b > a)

    def matc_source(self) -> Source:
        """The text as the compiler reads it (one line table per text, not per request)."""
        known = self._matc_source
        if known is None or known.text is not self.source:
            known = Source(self.path or UNTITLED, self.source)
            self._matc_source = known
        return known

    def _apply_incremental_change(self, change: types.TextDocumentContentChangePartial) -> None:
        before = self.matc_source()
        start, end, text = apply_change(before, change.range, change.text)
        self._source = text
        self._matc_source = edited(before, text, Edit(start, end, start + len(change.text)))


def apply_change(source: Source, where: types.Range, new: str) -> tuple[int, int, str]:
    """The offsets the LSP range `where` (UTF-16 characters) covers in `source`,
    and its text with them replaced by `new`."""
    start = offset_of(source, where.start)
    end = max(start, offset_of(source, where.end))
    return start, end, source.text[:start] + new + source.text[end:]


class LspLinesWorkspace(Workspace):
    """A pygls workspace whose text documents are LspLinesDocuments."""

    def _create_text_document(
        self,
        doc_uri: str,
        source: str | None = None,
        version: int | None = None,
        language_id: str | None = None,
    ) -> TextDocument:
        return LspLinesDocument(
            doc_uri,
            source=source,
            version=version,
            language_id=language_id,
            sync_kind=self._sync_kind,
            position_codec=self.position_codec,
        )


class LspLinesProtocol(LanguageServerProtocol):
    """pygls's protocol, with an LspLinesWorkspace once the client initialises,
    and always UTF-16 positions (lsp/matc_lsp/convert.py counts in UTF-16 units)."""

    @lsp_method(types.INITIALIZE)
    def lsp_initialize(
        self, params: types.InitializeParams
    ) -> Generator[Any, Any, types.InitializeResult]:
        if params.capabilities.general is not None:
            # pygls would pick the client's first choice (Neovim offers utf-8 first);
            # without a list it takes UTF-16, which every client must support.
            params.capabilities.general.position_encodings = None
        result: types.InitializeResult = yield from super().lsp_initialize(params)
        old = self.workspace  # pygls builds it from the params; nothing is open yet
        self._workspace = LspLinesWorkspace(
            old.root_uri,
            self._server._text_document_sync_kind,
            list(old.folders.values()),
            old.position_encoding,
        )
        return result
