"""The matc language server (pygls 2): handlers only wire LSP to the compiler.

Every handler is a few lines that call the compiler's API (matc.driver.analyse)
and convert at this boundary (lsp/convert.py); the compiler never imports pygls.
Diagnostics are debounced per document and carry its version, so a stale
analysis is never published.
"""

from __future__ import annotations

import asyncio
from typing import Any

from lsprotocol import types
from matc import __version__
from matc_lsp import features
from matc_lsp.convert import to_lsp_diagnostic
from pygls.lsp.server import LanguageServer

DEBOUNCE_SECONDS = 0.2

server = LanguageServer("matc", __version__)
_pending: dict[str, asyncio.Task[None]] = {}


def _schedule(ls: LanguageServer, uri: str, delay: float) -> None:
    """Analyse `uri` after `delay`, cancelling an analysis still waiting."""
    waiting = _pending.pop(uri, None)
    if waiting is not None:
        waiting.cancel()
    _pending[uri] = asyncio.ensure_future(_publish_later(ls, uri, delay))


async def _publish_later(ls: LanguageServer, uri: str, delay: float) -> None:
    await asyncio.sleep(delay)
    document = ls.workspace.get_text_document(uri)
    version = document.version
    analysis = features.analysis_of(document.path, document.source)
    if ls.workspace.get_text_document(uri).version != version:
        return  # edited meanwhile: the next analysis will publish
    diagnostics = [to_lsp_diagnostic(analysis.source, d, uri) for d in analysis.diagnostics]
    ls.text_document_publish_diagnostics(
        types.PublishDiagnosticsParams(uri=uri, version=version, diagnostics=diagnostics)
    )


@server.feature(types.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: LanguageServer, params: types.DidOpenTextDocumentParams) -> None:
    """Diagnostics at once for a newly opened document."""
    _schedule(ls, params.text_document.uri, 0.0)


@server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: LanguageServer, params: types.DidChangeTextDocumentParams) -> None:
    """Diagnostics once typing pauses."""
    _schedule(ls, params.text_document.uri, DEBOUNCE_SECONDS)


@server.feature(types.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: LanguageServer, params: types.DidSaveTextDocumentParams) -> None:
    """Diagnostics again on save (texture files may have appeared)."""
    _schedule(ls, params.text_document.uri, 0.0)


@server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: LanguageServer, params: types.DidCloseTextDocumentParams) -> None:
    """A closed document keeps no diagnostics."""
    uri = params.text_document.uri
    waiting = _pending.pop(uri, None)
    if waiting is not None:
        waiting.cancel()
    ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def document_symbol(
    ls: LanguageServer, params: types.DocumentSymbolParams
) -> list[types.DocumentSymbol]:
    """Materials, with their params, bindings and output fields."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.symbols(features.analysis_of(document.path, document.source))


@server.feature(types.TEXT_DOCUMENT_HOVER)
def hover(ls: LanguageServer, params: types.HoverParams) -> types.Hover | None:
    """A node's documentation and ports, or a binding's inferred type."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.hover(analysis, params.position)


@server.feature(
    types.TEXT_DOCUMENT_COMPLETION,
    types.CompletionOptions(trigger_characters=["."]),
)
def completion(ls: LanguageServer, params: types.CompletionParams) -> types.CompletionList:
    """Nodes, bindings and params, components after `.`, fields inside `output`."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.completion(analysis, params.position)


@server.feature(types.TEXT_DOCUMENT_FORMATTING)
def formatting(
    ls: LanguageServer, params: types.DocumentFormattingParams
) -> list[types.TextEdit] | None:
    """The canonical style, the same printer as `matc fmt`."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.format_edits(features.analysis_of(document.path, document.source))


@server.feature(types.TEXT_DOCUMENT_DEFINITION)
def definition(ls: LanguageServer, params: types.DefinitionParams) -> types.Location | None:
    """Where a binding or param is bound."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.definition(analysis, params.position, params.text_document.uri)


@server.feature(types.TEXT_DOCUMENT_REFERENCES)
def references(ls: LanguageServer, params: types.ReferenceParams) -> list[types.Location]:
    """Every use of a binding or param."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.references(
        analysis, params.position, params.text_document.uri, params.context.include_declaration
    )


@server.feature(types.TEXT_DOCUMENT_FOLDING_RANGE)
def folding_range(ls: LanguageServer, params: types.FoldingRangeParams) -> list[types.FoldingRange]:
    """Material and output blocks fold."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.folding_ranges(features.analysis_of(document.path, document.source))


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
def document_highlight(
    ls: LanguageServer, params: types.DocumentHighlightParams
) -> list[types.DocumentHighlight]:
    """The binding under the cursor, where it is bound and read."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.highlights(
        features.analysis_of(document.path, document.source), params.position
    )


@server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: LanguageServer, params: types.PrepareRenameParams) -> types.Range | None:
    """Bindings and params rename; keywords and node names do not."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.prepare_rename(
        features.analysis_of(document.path, document.source), params.position
    )


@server.feature(types.TEXT_DOCUMENT_RENAME)
def rename(ls: LanguageServer, params: types.RenameParams) -> types.WorkspaceEdit | None:
    """Rename a binding or param everywhere in the document."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.rename(analysis, params.position, params.new_name, params.text_document.uri)


@server.feature(types.TEXT_DOCUMENT_INLAY_HINT)
def inlay_hint(ls: LanguageServer, params: types.InlayHintParams) -> list[types.InlayHint]:
    """Inferred types after bindings."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    return features.inlay_hints(features.analysis_of(document.path, document.source))


@server.feature(
    types.TEXT_DOCUMENT_CODE_ACTION,
    types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]),
)
def code_action(ls: LanguageServer, params: types.CodeActionParams) -> list[types.CodeAction]:
    """ "Did you mean" fixes and removing unused bindings."""
    document = ls.workspace.get_text_document(params.text_document.uri)
    analysis = features.analysis_of(document.path, document.source)
    return features.code_actions(analysis, params.text_document.uri, params.range)


@server.command("matc.showGlsl")
def show_glsl(ls: LanguageServer, uri: str) -> str | None:
    """The generated fragment shader of a document's first material."""
    material = None
    from matc.source import Source

    document = ls.workspace.get_text_document(uri)
    return features.fragment_shader(
        Source(document.path or "untitled.mat", document.source), material
    )


def main(argv: Any = None) -> int:
    """`matc lsp [--stdio]`: serve over stdio (the only transport)."""
    server.start_io()
    return 0
