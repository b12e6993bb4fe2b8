"""The matc language server (pygls 2): handlers only wire LSP to the compiler.

Every handler is a few lines that call the compiler's API (matc.driver.analyse)
and convert at this boundary (lsp/matc_lsp/convert.py); the compiler never imports pygls.
Diagnostics are debounced per document and carry its version, so a stale
analysis is never published.
"""

from __future__ import annotations

import asyncio
import logging
import sys
from collections.abc import Callable
from typing import Any, TypeVar

from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from matc import __version__
from matc.driver import Analysis, Files
from matc.syntax.source import Source
from matc_lsp import features, names, node_names, view
from matc_lsp.background import Analyses, Finished, Text, plan
from matc_lsp.config import Config, parse_config
from matc_lsp.convert import UNTITLED, markup_for, plain_insert
from matc_lsp.document import LspLinesDocument, LspLinesProtocol
from matc_lsp.graph_view import GraphView, graph_view
from matc_lsp.heap import IdleCollector
from matc_lsp.imported import OpenText, real_path
from matc_lsp.incremental import Translation
from matc_lsp.semantic import LEGEND, semantic_tokens
from matc_lsp.signature import signature_help as _signature_help
from matc_lsp.workspace_files import Documents, saved_analysis


class _Protocol(LspLinesProtocol):
    """Every message puts off the idle collection of the heap (lsp/matc_lsp/heap.py)."""

    def handle_message(self, message: Any) -> None:
        _idle.active()
        super().handle_message(message)


R = TypeVar("R")

server = LanguageServer("matc", __version__, protocol_cls=_Protocol)
_idle = IdleCollector()
_pending: dict[str, asyncio.Task[None]] = {}
_config = Config()
_startup_warnings: list[str] = []
# Each open document's last finished analysis, and the one wanted of a newer
# text, made on a worker thread (lsp/matc_lsp/background.py): every request and
# the diagnostics of one text share it instead of re-analysing. It also keeps
# the imported files' parses, shared by every analysis, and who imports what.
_analyses = Analyses()
_program_files = _analyses.program_files


def _open_text(ls: LanguageServer) -> OpenText:
    """An open document's text by its real path: imports read unsaved edits."""
    documents = list(ls.workspace.text_documents.values())
    return {real_path(d.path): d.source for d in documents if d.path}.get


def _text(ls: LanguageServer, uri: str) -> Text:
    document = ls.workspace.get_text_document(uri)
    source = (
        document.matc_source()
        if isinstance(document, LspLinesDocument)
        else Source(document.path or UNTITLED, document.source)
    )
    return Text(uri, document.path or "", document.version, source)


def _files(ls: LanguageServer) -> Files:
    """Read on the event loop (the open documents as they are now), used on the worker."""
    return _program_files.files(_open_text(ls))


async def _finished(ls: LanguageServer, uri: str) -> Finished:
    """The analysis of the document's text as it is now (made on the worker)."""
    return await _analyses.analysis(lambda: _text(ls, uri), lambda: _files(ls))


async def _analysis(ls: LanguageServer, uri: str) -> Analysis:
    return (await _finished(ls, uri)).analysis


def _analysis_now(ls: LanguageServer, uri: str) -> Analysis:
    """The same, blocking: for requests that read many documents (workspace rename)."""
    return _analyses.now(_text(ls, uri), lambda: _files(ls))


async def _answered(
    ls: LanguageServer,
    uri: str,
    position: types.Position,
    feature: Callable[[Analysis, types.Position], R],
    translate: Callable[[Translation, R], R],
) -> R:
    """A completion or hover without waiting for an analysis running meanwhile:
    from the last finished one, its positions translated to the text now (exact
    when the edits since kept the meaning); inside the edited region, from the
    finished analysis read with the new text. Waits only when nothing is finished
    yet."""
    document = _text(ls, uri)
    found = plan(_analyses.view(document), document.source, position)
    if found is None:
        return feature(await _analysis(ls, uri), position)
    answer = feature(found.analysis, found.position)
    return answer if found.translation is None else translate(found.translation, answer)


def _warn(ls: LanguageServer, messages: list[str]) -> None:
    for message in messages:
        ls.window_show_message(
            types.ShowMessageParams(type=types.MessageType.Warning, message=message)
        )


def _apply_settings(settings: Any) -> list[str]:
    global _config
    try:
        _config, warnings = parse_config(settings, _config)
    except Exception as error:  # never let a setting take the server down
        _config, warnings = Config(), [f"matc: could not read the settings ({error}); defaults"]
    return warnings


@server.feature(types.INITIALIZE)
def initialize(ls: LanguageServer, params: types.InitializeParams) -> None:
    """Options from initializationOptions; warnings wait for `initialized`."""
    _startup_warnings[:] = _apply_settings(params.initialization_options)


@server.feature(types.INITIALIZED)
def initialized(ls: LanguageServer, params: types.InitializedParams) -> None:
    """Startup warnings; a watch on .mat files where the client can add one;
    scene hints, made on the worker, published from the loop."""
    loop = asyncio.get_event_loop()

    def hints_ready(uri: str, version: int | None) -> None:  # on the worker
        loop.call_soon_threadsafe(_publish_hints, ls, uri, version)

    _analyses.on_hints = hints_ready
    _warn(ls, _startup_warnings)
    _startup_warnings.clear()
    workspace = ls.client_capabilities.workspace
    watching = workspace.did_change_watched_files if workspace else None
    if watching and watching.dynamic_registration:
        ls.client_register_capability(_WATCH_MAT_FILES)


_WATCH_MAT_FILES = types.RegistrationParams(
    registrations=[
        types.Registration(
            id="matc-watch-mat-files",
            method=types.WORKSPACE_DID_CHANGE_WATCHED_FILES,
            register_options=types.DidChangeWatchedFilesRegistrationOptions(
                watchers=[types.FileSystemWatcher(glob_pattern="**/*.mat")]
            ),
        )
    ]
)


@server.feature(types.WORKSPACE_DID_CHANGE_WATCHED_FILES)
def did_change_watched_files(ls: LanguageServer, params: types.DidChangeWatchedFilesParams) -> None:
    """A .mat file changed on disk: the documents importing it are analysed again."""
    for change in params.changes:
        path = to_fs_path(change.uri)
        if path:
            _refresh_importers(ls, path, "")


@server.feature(types.WORKSPACE_DID_CHANGE_CONFIGURATION)
def did_change_configuration(
    ls: LanguageServer, params: types.DidChangeConfigurationParams
) -> None:
    _warn(ls, _apply_settings(params.settings))


def _schedule(ls: LanguageServer, uri: str, delay: float) -> None:
    """Analyse `uri` after `delay`, cancelling an analysis still waiting."""
    waiting = _pending.pop(uri, None)
    if waiting is not None:
        waiting.cancel()
    _pending[uri] = asyncio.ensure_future(_publish_later(ls, uri, delay))


async def _publish_later(ls: LanguageServer, uri: str, delay: float) -> None:
    """The diagnostics of the document's newest version: the last finished
    analysis's when the edits since kept the meaning, else a new one's. An
    analysis finished after a newer edit publishes nothing (versions only grow)."""
    await asyncio.sleep(delay)
    document = _text(ls, uri)
    found = _analyses.diagnostics(document)
    if found is None:
        found = (await _finished(ls, uri)).published(uri)
    if ls.workspace.get_text_document(uri).version != document.version:
        return  # edited meanwhile: the next analysis will publish
    ls.text_document_publish_diagnostics(
        types.PublishDiagnosticsParams(uri=uri, version=document.version, diagnostics=found)
    )


def _publish_hints(ls: LanguageServer, uri: str, version: int | None) -> None:
    """A finished analysis gained its scene hints: its diagnostics again, if the
    document is still at that version (else the next publish carries them)."""
    if uri not in ls.workspace.text_documents:
        return
    document = _text(ls, uri)
    found = _analyses.diagnostics(document) if document.version == version else None
    if found is not None:
        ls.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=uri, version=version, diagnostics=found)
        )


def _refresh_importers(ls: LanguageServer, path: str, uri: str, delay: float = 0.0) -> None:
    """The open documents (other than `uri`) that import the file at `path`,
    analysed again: what they call may have changed."""
    for importer in _program_files.importers(path):
        if importer != uri and importer in ls.workspace.text_documents:
            _analyses.invalidate(importer)
            _schedule(ls, importer, delay)


def _document_path(ls: LanguageServer, uri: str) -> str:
    return ls.workspace.get_text_document(uri).path or ""


@server.feature(types.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: LanguageServer, params: types.DidOpenTextDocumentParams) -> None:
    """Diagnostics at once for a newly opened document (and for its importers,
    which now read its text as the editor has it)."""
    uri = params.text_document.uri
    _schedule(ls, uri, 0.0)
    _refresh_importers(ls, _document_path(ls, uri), uri)


@server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
def did_change(ls: LanguageServer, params: types.DidChangeTextDocumentParams) -> None:
    """Diagnostics once typing pauses, of the document and of those importing it."""
    uri = params.text_document.uri
    _schedule(ls, uri, _config.debounce_seconds)
    _refresh_importers(ls, _document_path(ls, uri), uri, _config.debounce_seconds)


@server.feature(types.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: LanguageServer, params: types.DidSaveTextDocumentParams) -> None:
    """Diagnostics again on save (texture files may have appeared)."""
    _analyses.invalidate(params.text_document.uri)
    _schedule(ls, params.text_document.uri, 0.0)


@server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: LanguageServer, params: types.DidCloseTextDocumentParams) -> None:
    """A closed document keeps no diagnostics; its importers read the disk again."""
    uri = params.text_document.uri
    _analyses.forget(uri)
    _program_files.forget(uri)
    waiting = _pending.pop(uri, None)
    if waiting is not None:
        waiting.cancel()
    ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))
    path = to_fs_path(uri)
    if path:
        _refresh_importers(ls, path, uri)


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
async def document_symbol(
    ls: LanguageServer, params: types.DocumentSymbolParams
) -> list[types.DocumentSymbol]:
    """Materials, with their params, bindings and output fields."""
    return features.symbols(await _analysis(ls, params.text_document.uri))


@server.feature(types.TEXT_DOCUMENT_HOVER)
async def hover(ls: LanguageServer, params: types.HoverParams) -> types.Hover | None:
    """A node's documentation and ports, a binding's inferred type, a texture's image."""
    uri = params.text_document.uri
    found = await _answered(
        ls, uri, params.position, lambda a, p: features.hover(a, p, uri), Translation.hover
    )
    caps = ls.client_capabilities.text_document
    formats = caps.hover.content_format if caps and caps.hover else None
    if found is not None and isinstance(found.contents, types.MarkupContent):
        found.contents = markup_for(found.contents, formats)
    return found


@server.feature(
    types.TEXT_DOCUMENT_COMPLETION,
    types.CompletionOptions(trigger_characters=[".", '"', "/"]),
)
async def completion(ls: LanguageServer, params: types.CompletionParams) -> types.CompletionList:
    """Nodes, bindings and params, components after `.`, fields inside `output`,
    files inside `texture("…")`."""
    uri = params.text_document.uri
    trigger = params.context.trigger_character if params.context is not None else None
    found = await _answered(
        ls,
        uri,
        params.position,
        lambda a, p: features.completion(a, p, uri, trigger),
        Translation.completion,
    )
    caps = ls.client_capabilities.text_document
    item_caps = caps.completion.completion_item if caps and caps.completion else None
    formats = item_caps.documentation_format if item_caps else None
    snippets = bool(item_caps and item_caps.snippet_support)
    for item in found.items:
        if isinstance(item.documentation, types.MarkupContent):
            item.documentation = markup_for(item.documentation, formats)
        if not snippets:
            plain_insert(item)
    return found


@server.feature(types.TEXT_DOCUMENT_FORMATTING)
async def formatting(
    ls: LanguageServer, params: types.DocumentFormattingParams
) -> list[types.TextEdit] | None:
    """The canonical style, the same printer as `matc fmt`."""
    return features.format_edits(await _analysis(ls, params.text_document.uri))


@server.feature(types.TEXT_DOCUMENT_DEFINITION)
async def definition(ls: LanguageServer, params: types.DefinitionParams) -> types.Location | None:
    """Where a binding or param is bound."""
    analysis = await _analysis(ls, params.text_document.uri)
    return features.definition(analysis, params.position, params.text_document.uri)


def _documents(ls: LanguageServer) -> Documents:
    """The workspace's .mat files: the open ones as edited, the others as saved."""
    opened = {u: (d.path or "", d.source) for u, d in ls.workspace.text_documents.items()}
    folders = [to_fs_path(f.uri) for f in ls.workspace.folders.values()]
    roots = [f for f in folders if f] or (
        [ls.workspace.root_path] if ls.workspace.root_path else []
    )
    saved = saved_analysis(_files(ls))
    return Documents(
        opened,
        lambda u: _analysis_now(ls, u),
        lambda path, text: _analyses.on_worker(lambda: saved(path, text)),
        tuple(roots),
    )


async def _origin(ls: LanguageServer, uri: str) -> node_names.WorkspaceFile:
    return node_names.WorkspaceFile(uri, await _analysis(ls, uri))


@server.feature(types.TEXT_DOCUMENT_REFERENCES)
async def references(ls: LanguageServer, params: types.ReferenceParams) -> list[types.Location]:
    """Every use of a binding or param; every call of a custom node in the workspace."""
    uri, declaration = params.text_document.uri, params.context.include_declaration
    analysis = await _analysis(ls, uri)
    found = features.references(analysis, params.position, uri, declaration)
    if found:
        return found
    workspace = _documents(ls).holding
    nodes = node_names.references(await _origin(ls, uri), params.position, workspace, declaration)
    return nodes or []


@server.feature(types.TEXT_DOCUMENT_FOLDING_RANGE)
async def folding_range(
    ls: LanguageServer, params: types.FoldingRangeParams
) -> list[types.FoldingRange]:
    """Material and output blocks fold."""
    return features.folding_ranges(await _analysis(ls, params.text_document.uri))


@server.feature(types.TEXT_DOCUMENT_DOCUMENT_HIGHLIGHT)
async def document_highlight(
    ls: LanguageServer, params: types.DocumentHighlightParams
) -> list[types.DocumentHighlight]:
    """The binding under the cursor, where it is bound and read."""
    return features.highlights(await _analysis(ls, params.text_document.uri), params.position)


class _Refused(JsonRpcException):
    """A request declined for a reason the user should read: the error response
    (RequestFailed) that editors show, rather than a silent null."""

    CODE = types.LSPErrorCodes.RequestFailed


def _no_refusal_tracebacks(record: logging.LogRecord) -> bool:
    """pygls logs every error response with its traceback; a refusal is no fault."""
    return not (record.exc_info and isinstance(record.exc_info[1], _Refused))


logging.getLogger("pygls.protocol.json_rpc").addFilter(_no_refusal_tracebacks)


@server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
async def prepare_rename(
    ls: LanguageServer, params: types.PrepareRenameParams
) -> types.PrepareRenamePlaceholder:
    """The binding, param or custom node under the cursor; an error saying why
    anything else is not."""
    origin = await _origin(ls, params.text_document.uri)
    try:
        node = node_names.prepare_rename(origin, params.position)
        return node or names.prepare_rename(origin.analysis, params.position)
    except names.RenameRefused as refusal:
        raise _Refused(str(refusal)) from None


@server.feature(types.TEXT_DOCUMENT_RENAME)
async def rename(ls: LanguageServer, params: types.RenameParams) -> types.WorkspaceEdit:
    """Rename a binding or param throughout its material, a custom node in every
    workspace file that calls it, or say why not."""
    origin, new_name = await _origin(ls, params.text_document.uri), params.new_name
    try:
        edit = node_names.rename(origin, params.position, new_name, _documents(ls).holding)
        return edit or names.rename(origin.analysis, params.position, new_name, origin.uri)
    except names.RenameRefused as refusal:
        raise _Refused(str(refusal)) from None


@server.feature(types.TEXT_DOCUMENT_INLAY_HINT)
async def inlay_hint(ls: LanguageServer, params: types.InlayHintParams) -> list[types.InlayHint]:
    """Inferred types after bindings."""
    return features.inlay_hints(await _analysis(ls, params.text_document.uri))


@server.feature(
    types.TEXT_DOCUMENT_CODE_ACTION,
    types.CodeActionOptions(
        code_action_kinds=[types.CodeActionKind.QuickFix, types.CodeActionKind.Refactor]
    ),
)
async def code_action(ls: LanguageServer, params: types.CodeActionParams) -> list[types.CodeAction]:
    """ "Did you mean" fixes, removing or outputting unused values, adding output fields."""
    uri = params.text_document.uri
    only = params.context.only
    return features.code_actions(await _analysis(ls, uri), uri, params.range, only)


@server.command("matc.showGlsl")
def show_glsl(ls: LanguageServer, uri: str) -> str | None:
    """The generated fragment shader of a document's first material."""
    material = None
    document = ls.workspace.get_text_document(uri)
    return features.fragment_shader(Source(document.path or UNTITLED, document.source), material)


@server.feature(
    types.TEXT_DOCUMENT_SIGNATURE_HELP,
    types.SignatureHelpOptions(trigger_characters=["(", ","]),
)
async def signature_help(
    ls: LanguageServer, params: types.SignatureHelpParams
) -> types.SignatureHelp | None:
    """The node call around the cursor, with the argument being written."""
    found = _signature_help(await _analysis(ls, params.text_document.uri), params.position)
    caps = ls.client_capabilities.text_document
    help_caps = caps.signature_help.signature_information if caps and caps.signature_help else None
    formats = help_caps.documentation_format if help_caps else None
    for signature in found.signatures if found else []:
        if isinstance(signature.documentation, types.MarkupContent):
            signature.documentation = markup_for(signature.documentation, formats)
    return found


@server.feature(types.WORKSPACE_SYMBOL)
async def workspace_symbol(
    ls: LanguageServer, params: types.WorkspaceSymbolParams
) -> list[types.SymbolInformation]:
    """Materials, params and bindings of every open document."""
    documents = [(uri, await _analysis(ls, uri)) for uri in list(ls.workspace.text_documents)]
    return features.workspace_symbols(documents, params.query)


@server.feature(types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, LEGEND)
async def semantic_tokens_full(
    ls: LanguageServer, params: types.SemanticTokensParams
) -> types.SemanticTokens:
    """Node names, bindings, params, components and numbers."""
    analysis = await _analysis(ls, params.text_document.uri)
    return semantic_tokens(analysis.source, analysis.tree)


@server.command("matc.showGraph")
async def show_graph(ls: LanguageServer, uri: str, *options: Any) -> str | GraphView | None:
    """The document's node diagram as SVG (what `matc graph` draws); given a
    second argument {"nodes": true}, {svg, nodes: [{id, line, character}]}."""
    document = ls.workspace.get_text_document(uri)
    svg = features.graph_svg(Source(document.path or UNTITLED, document.source))
    wants_nodes = bool(options) and isinstance(options[0], dict) and options[0].get("nodes")
    if svg is None or not wants_nodes:
        return svg
    return graph_view(svg, await _analysis(ls, uri))


@server.command("matc.viewDocument")
def view_document(ls: LanguageServer, uri: str, *options: Any) -> dict[str, Any]:
    """The 3D preview's document (matc.view.payload) for the text as edited, saved or
    not; a second argument {"material": NAME} keeps one material, {"scene": S}
    builds them in the written scene S (the page's scene picker)."""
    document = ls.workspace.get_text_document(uri)
    material = view.view_options(options[0] if options else None)
    scene = view.view_scene(options[0] if options else None)
    return view.document_for_view(document.path or UNTITLED, document.source, material, scene)


@server.command("matc.viewNode")
async def view_node(ls: LanguageServer, uri: str, options: Any = None) -> dict[str, Any] | None:
    """The program of one node preview, {"material": M, "name": N}, for the text as
    edited; null when there is no such node. The documents leave these out."""
    return view.node_for_view(await _analysis(ls, uri), options)


@server.command("matc.viewEnvironment")
def view_environment(ls: LanguageServer, uri: str, url: Any = None) -> str | None:
    """The data of a written scene's environment a program of the text as edited
    names (its URL, environment/SCENE.bin), in base64; null where there is none."""
    document = ls.workspace.get_text_document(uri)
    return view.environment_for_view(document.path or UNTITLED, document.source, url)


@server.command("matc.viewMesh")
def view_mesh(ls: LanguageServer, name: str, *uri: Any) -> str | None:
    """A preview mesh's buffer (payload.mesh_buffer) in base64; null for an unknown name.
    With the document's URI, "scene:S" is the mesh file scene S of the text names."""
    if uri and isinstance(uri[0], str):
        document = ls.workspace.get_text_document(uri[0])
        return view.scene_mesh_for_view(document.path or UNTITLED, document.source, name)
    return view.mesh_base64(name)


# While the worker analyses, each message the loop handles waits for the GIL
# several times, up to the switch interval each (5 ms by default): 1 ms keeps a
# hover during a 10,000-node analysis within a few ms of an idle server's.
SWITCH_INTERVAL = 0.001


def main(argv: Any = None) -> int:
    """`matc lsp [--stdio]`: serve over stdio (the only transport)."""
    sys.setswitchinterval(SWITCH_INTERVAL)
    server.start_io()
    return 0
