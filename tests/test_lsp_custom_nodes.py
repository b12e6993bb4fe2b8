"""Custom nodes over stdio (pytest-lsp): completion snippets of the nodes a
document can call (its own, its imports', std/'s), hover and signature help
from their `///` docs, hover of a port and a binding inside a body, go to
definition into an imported file and into std/ (and of a body's names), and
completion of the path in `import "…"`; semantic tokens of a node."""

from __future__ import annotations

import asyncio
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from lsp_nodes import MAIN, WOOD, at, write_workspace
from lsp_text import lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _open
from test_lsp_features import _decode

from matc.imports import std_directory
from matc_lsp.semantic import TOKEN_TYPES

pytestmark = pytest.mark.asyncio(loop_scope="module")

ROOT = write_workspace(Path(tempfile.mkdtemp(prefix="matc-lsp-nodes-")))
client, SESSION = lsp_session(root=ROOT)


@pytest.fixture(scope="module", autouse=True)
def _remove_workspace() -> Iterator[None]:
    """The workspace is made at import (the client fixture needs its root): removed after."""
    yield
    shutil.rmtree(ROOT, ignore_errors=True)


def _doc(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


async def _hover(client: LanguageClient, uri: str, where: types.Position) -> str:
    found = await asyncio.wait_for(
        client.text_document_hover_async(
            types.HoverParams(text_document=_doc(uri), position=where)
        ),
        10,
    )
    assert found is not None and isinstance(found.contents, types.MarkupContent)
    return found.contents.value


async def _completion(
    client: LanguageClient, uri: str, where: types.Position
) -> list[types.CompletionItem]:
    found = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(text_document=_doc(uri), position=where)
        ),
        10,
    )
    assert isinstance(found, types.CompletionList)
    return list(found.items)


async def _definition(client: LanguageClient, uri: str, where: types.Position) -> types.Location:
    found = await asyncio.wait_for(
        client.text_document_definition_async(
            types.DefinitionParams(text_document=_doc(uri), position=where)
        ),
        10,
    )
    assert isinstance(found, types.Location), found
    return found


async def test_completion_offers_custom_nodes_as_snippets(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    items = {i.label: i for i in await _completion(client, uri, at(MAIN, "    output"))}
    tint, grain, luminance = items["TintBlend"], items["grain"], items["luminance"]
    assert tint.insert_text == "TintBlend(${1:base})"  # the ports without a default
    assert tint.insert_text_format == types.InsertTextFormat.Snippet
    assert grain.insert_text == "grain(${1:x})"  # from lib/wood.mat
    assert luminance.insert_text == "luminance(${1:c})"  # from std/color.mat
    assert tint.detail == "TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5) -> vec3"
    doc = grain.documentation
    assert isinstance(doc, types.MarkupContent)
    assert "Wood grain: x times a scale." in doc.value and "lib/wood.mat" in doc.value
    assert "lerp" in items  # the built-ins stay


async def test_completion_offers_a_custom_nodes_ports_by_name(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    items = await _completion(client, uri, at(MAIN, "TintBlend(vec3", len("TintBlend(")))
    named = [(i.label, i.detail) for i in items if i.label.endswith(":")]
    assert named == [
        ("base:", "TintBlend's base"),
        ("tint:", "TintBlend's tint (default #ff0000)"),
        ("amount:", "TintBlend's amount (default 0.5)"),
    ]


async def test_hover_shows_signature_and_doc(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    tint = await _hover(client, uri, at(MAIN, "TintBlend(vec3", 3))
    assert tint.startswith("**TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5)")
    assert "Blends a colour towards itself times a tint." in tint
    luminance = await _hover(client, uri, at(MAIN, "luminance(t)", 3))
    assert "Rec. 709" in luminance and "from `std/color.mat`" in luminance
    port = await _hover(client, uri, at(MAIN, "base * tint", 1))  # inside the body
    assert port == "**port base: vec3** of node TintBlend"
    defaulted = await _hover(client, uri, at(MAIN, "tinted, amount", 9))
    assert defaulted == "**port amount: float = 0.5** of node TintBlend"
    binding = await _hover(client, uri, at(MAIN, "tinted, amount", 2))
    assert binding == "**tinted** = `base * tint` — a binding of node TintBlend"


async def test_signature_help_of_a_custom_node(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    request = client.text_document_signature_help_async(
        types.SignatureHelpParams(text_document=_doc(uri), position=at(MAIN, "amount: 0.25", 8))
    )
    found = await asyncio.wait_for(request, 10)
    assert found is not None
    (signature,) = found.signatures
    assert signature.label == "TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5)"
    assert found.active_parameter == 2  # `amount:` named
    assert isinstance(signature.documentation, types.MarkupContent)
    assert "Blends a colour" in signature.documentation.value


async def test_definition_into_an_imported_file_and_std(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    wood = await _definition(client, uri, at(MAIN, "grain(lum", 2))
    assert wood.uri == (ROOT / "lib" / "wood.mat").resolve().as_uri()
    assert wood.range.start == at(WOOD, "grain(x")
    color = Path(std_directory()) / "color.mat"
    std = await _definition(client, uri, at(MAIN, "luminance(t)", 2))
    assert std.uri == color.resolve().as_uri()
    assert std.range.start == at(color.read_text(), "luminance(c")
    local = await _definition(client, uri, at(MAIN, "TintBlend(vec3", 1))
    assert local.uri == uri and local.range.start == at(MAIN, "TintBlend(base")
    file = await _definition(client, uri, at(MAIN, '"lib/wood', 4))  # the import's path
    assert file.uri == wood.uri and file.range.start == types.Position(line=0, character=0)
    body = await _definition(client, uri, at(MAIN, "tinted, amount", 2))  # inside a node
    assert body.uri == uri and body.range.start == at(MAIN, "tinted = base")
    port = await _definition(client, uri, at(MAIN, "base * tint", 1))
    assert port.uri == uri and port.range.start == at(MAIN, "base: vec3")


async def test_import_path_completion(client: LanguageClient) -> None:
    uri = (ROOT / "new.mat").as_uri()
    text = 'import "'
    _open(client, uri, text)
    top = [i.label for i in await _completion(client, uri, position(text, len(text)))]
    assert top[:2] == ["std/", "lib/"]  # std first, then the folder's own entries
    assert {"main.mat", "other.mat", "unrelated.mat"} <= set(top)
    text = 'import "std/'
    _open(client, uri, text, version=2)
    std = await _completion(client, uri, position(text, len(text)))
    listed = sorted(p.name for p in Path(std_directory()).glob("*.mat"))
    assert [i.label for i in std] == listed
    edit = std[0].text_edit
    assert isinstance(edit, types.TextEdit) and edit.new_text == "std/" + listed[0]


async def test_semantic_tokens_of_a_node(client: LanguageClient) -> None:
    uri = (ROOT / "tokens.mat").as_uri()
    text = "node twice(x: float = 1) -> float {\n    y = x * 2\n    return y\n}\n"
    _open(client, uri, text)
    tokens = await asyncio.wait_for(
        client.text_document_semantic_tokens_full_async(
            types.SemanticTokensParams(text_document=_doc(uri))
        ),
        10,
    )
    assert tokens is not None
    assert _decode(list(tokens.data), TOKEN_TYPES) == [
        (0, 5, 5, "function", 1),  # twice (declaration)
        (0, 11, 1, "parameter", 1),  # x (a port, declared)
        (0, 22, 1, "number", 0),  # 1
        (1, 4, 1, "variable", 1),  # y (declaration)
        (1, 8, 1, "parameter", 0),  # x
        (1, 12, 1, "number", 0),  # 2
        (2, 11, 1, "variable", 0),  # y
    ]


async def test_document_symbols_list_nodes_with_their_ports(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    found = await asyncio.wait_for(
        client.text_document_document_symbol_async(
            types.DocumentSymbolParams(text_document=_doc(uri))
        ),
        10,
    )
    outline = [
        (s.name, s.kind, [(c.name, c.kind) for c in s.children or []])
        for s in found or []
        if isinstance(s, types.DocumentSymbol)
    ]
    kind = types.SymbolKind
    assert outline == [
        (
            "TintBlend",
            kind.Function,
            [
                ("base", kind.Property),
                ("tint", kind.Property),
                ("amount", kind.Property),
                ("tinted", kind.Variable),
            ],
        ),
        ("M", kind.Class, [("t", kind.Variable), ("output", kind.Struct)]),
    ]


async def test_a_node_folds(client: LanguageClient) -> None:
    uri = (ROOT / "main.mat").as_uri()
    _open(client, uri, MAIN)
    found = await asyncio.wait_for(
        client.text_document_folding_range_async(types.FoldingRangeParams(text_document=_doc(uri))),
        10,
    )
    ranges = sorted((r.start_line, r.end_line) for r in found or [])
    node, material = at(MAIN, "node TintBlend").line, at(MAIN, "material M").line
    assert ranges == [(node, node + 3), (material, material + 3)]


async def test_workspace_symbols_find_nodes_and_their_bindings(client: LanguageClient) -> None:
    _open(client, (ROOT / "main.mat").as_uri(), MAIN)
    found = await asyncio.wait_for(
        client.workspace_symbol_async(types.WorkspaceSymbolParams(query="tint")), 10
    )
    seen = sorted(
        (s.name, s.kind, s.container_name)
        for s in found or []
        if isinstance(s, types.SymbolInformation) and s.location.uri.endswith("/main.mat")
    )
    kind = types.SymbolKind
    assert seen == [("TintBlend", kind.Function, None), ("tinted", kind.Variable, "TintBlend")]
