"""Language-server features end to end over stdio (pytest-lsp): signature help,
workspace symbols, semantic tokens, and configuration (initializationOptions and
workspace/didChangeConfiguration, with bad values falling back and a warning)."""

from __future__ import annotations

import asyncio
from collections.abc import Callable

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _open

from matc_lsp.semantic import TOKEN_TYPES

pytestmark = pytest.mark.asyncio(loop_scope="module")


client, SESSION = lsp_session({"debounce_ms": "soon"})  # bad: default and a warning


def _change(client: LanguageClient, uri: str, version: int, text: str) -> None:
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )


async def _until(check: Callable[[], bool], seconds: float = 10.0) -> None:
    for _ in range(int(seconds / 0.02)):
        if check():
            return
        await asyncio.sleep(0.02)
    raise AssertionError("timed out")


def _pos(text: str, needle: str, after: int = 0) -> types.Position:
    """The position just after the first `needle` (UTF-16, as LSP counts)."""
    index = text.index(needle) + len(needle) + after
    line = text.count("\n", 0, index)
    column = index - (text.rfind("\n", 0, index) + 1)
    before = text[index - column : index]
    return types.Position(line=line, character=len(before.encode("utf-16-le")) // 2)


# ---------------------------------------------------------------------------
# Signature help


SIGNATURES = """// ünïcode 😀 comment
material S {
    a = 0.5
    b = lerp(a, clamp(1, 2, 3), t: 0.2)
    c = lerp(a,
    output { color = b }
}
"""


async def _signature(client: LanguageClient, uri: str, at: types.Position, trigger: str | None):
    context = types.SignatureHelpContext(
        trigger_kind=types.SignatureHelpTriggerKind.TriggerCharacter
        if trigger
        else types.SignatureHelpTriggerKind.Invoked,
        trigger_character=trigger,
        is_retrigger=False,
    )
    return await asyncio.wait_for(
        client.text_document_signature_help_async(
            types.SignatureHelpParams(
                text_document=types.TextDocumentIdentifier(uri=uri), position=at, context=context
            )
        ),
        10,
    )


async def test_capabilities_are_advertised(client: LanguageClient) -> None:
    capabilities = SESSION.capabilities
    assert capabilities is not None
    options = capabilities.signature_help_provider
    assert options is not None and set(options.trigger_characters or ()) == {"(", ","}
    assert capabilities.workspace_symbol_provider
    tokens = capabilities.semantic_tokens_provider
    assert tokens is not None and list(tokens.legend.token_types) == TOKEN_TYPES
    assert tokens.full


async def test_signature_help_active_parameter(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_signature.mat").as_uri()
    _open(client, uri, SIGNATURES)
    # just after `lerp(`: the first port, x
    help_ = await _signature(client, uri, _pos(SIGNATURES, "b = lerp("), "(")
    assert help_ is not None and help_.signatures[0].label.startswith("lerp(")
    names = [p.label for p in help_.signatures[0].parameters or []]
    assert names[:3] == ["x", "y", "t"]
    assert help_.active_parameter == 0
    # after the first `,`: y
    help_ = await _signature(client, uri, _pos(SIGNATURES, "b = lerp(a,"), ",")
    assert help_ is not None and help_.active_parameter == 1
    # inside the nested clamp(1, 2,|3): clamp's third port, max
    help_ = await _signature(client, uri, _pos(SIGNATURES, "clamp(1, 2,"), ",")
    assert help_ is not None and help_.signatures[0].label.startswith("clamp(")
    assert help_.active_parameter == 2
    # back in lerp after the nested call closed: still y
    help_ = await _signature(client, uri, _pos(SIGNATURES, "clamp(1, 2, 3)"), None)
    assert help_ is not None and help_.signatures[0].label.startswith("lerp(")
    assert help_.active_parameter == 1
    # a named argument `t:` selects t whatever its place
    help_ = await _signature(client, uri, _pos(SIGNATURES, "t: 0"), None)
    assert help_ is not None and help_.active_parameter == 2
    # a half-written call (the parser gave up on it) still gets help
    help_ = await _signature(client, uri, _pos(SIGNATURES, "c = lerp(a,"), ",")
    assert help_ is not None and help_.active_parameter == 1
    # outside any call: nothing
    assert await _signature(client, uri, _pos(SIGNATURES, "a = 0"), None) is None


# ---------------------------------------------------------------------------
# Workspace symbols


async def test_workspace_symbols_across_open_documents(client: LanguageClient) -> None:
    one = (EXAMPLES / "lsp_ws_one.mat").as_uri()
    two = (EXAMPLES / "lsp_ws_two.mat").as_uri()
    _open(
        client,
        one,
        "material Alpha {\n  param gain: float = 1\n  zebra = gain\n"
        "  output { color = zebra }\n}\n",
    )
    _open(
        client, two, "// ✓ ünïcode\nmaterial Beta {\n  zebu = 0.5\n  output { color = zebu }\n}\n"
    )
    found = await asyncio.wait_for(
        client.workspace_symbol_async(types.WorkspaceSymbolParams(query="")), 10
    )
    assert isinstance(found, list)
    by_name = {s.name: s for s in found}
    assert {"Alpha", "Beta", "gain", "zebra", "zebu"} <= set(by_name)
    assert by_name["gain"].kind == types.SymbolKind.Property
    assert by_name["zebra"].kind == types.SymbolKind.Variable
    assert by_name["zebra"].container_name == "Alpha"
    assert by_name["zebu"].location.uri == two
    assert by_name["zebu"].location.range.start == types.Position(line=2, character=2)
    found = await asyncio.wait_for(
        client.workspace_symbol_async(types.WorkspaceSymbolParams(query="zeb")), 10
    )
    assert {s.name for s in found or []} == {"zebra", "zebu"}


# ---------------------------------------------------------------------------
# Semantic tokens


def _decode(data: list[int], legend: list[str]) -> list[tuple[int, int, int, str, int]]:
    out, line, char = [], 0, 0
    for i in range(0, len(data), 5):
        dl, dc, length, kind, mods = data[i : i + 5]
        line += dl
        char = char + dc if dl == 0 else dc
        out.append((line, char, length, legend[kind], mods))
    return out


async def test_semantic_tokens_full(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_tokens.mat").as_uri()
    text = (
        "material T {\n"
        "  param gain: float = 0.5\n"
        "  /* 😀 */ k = lerp(gain, 2, 0.25).r\n"
        "  output { color = k * #ff0000 }\n"
        "}\n"
    )
    _open(client, uri, text)
    tokens = await asyncio.wait_for(
        client.text_document_semantic_tokens_full_async(
            types.SemanticTokensParams(text_document=types.TextDocumentIdentifier(uri=uri))
        ),
        10,
    )
    assert tokens is not None and len(tokens.data) % 5 == 0
    decoded = _decode(list(tokens.data), TOKEN_TYPES)
    k_col = len("  /* 😀 */ ".encode("utf-16-le")) // 2  # the emoji is 2 UTF-16 units
    assert decoded == [
        (1, 8, 4, "parameter", 1),  # gain (declaration)
        (1, 22, 3, "number", 0),  # 0.5
        (2, k_col, 1, "variable", 1),  # k (declaration)
        (2, k_col + 4, 4, "function", 0),  # lerp
        (2, k_col + 9, 4, "parameter", 0),  # gain
        (2, k_col + 15, 1, "number", 0),  # 2
        (2, k_col + 18, 4, "number", 0),  # 0.25
        (2, k_col + 24, 1, "property", 0),  # r
        (3, 19, 1, "variable", 0),  # k
        (3, 23, 7, "number", 0),  # #ff0000
    ]


# ---------------------------------------------------------------------------
# Configuration


async def test_bad_initialization_option_warns_and_falls_back(client: LanguageClient) -> None:
    await _until(lambda: any("debounce_ms" in m.message for m in client.messages))
    warning = next(m for m in client.messages if "debounce_ms" in m.message)
    assert warning.type == types.MessageType.Warning and "200" in warning.message
    # the server is alive and the default debounce applies
    uri = (EXAMPLES / "lsp_config_default.mat").as_uri()
    _open(client, uri, "material A { output { color = 1 } }")
    await _until(lambda: uri in client.diagnostics)


async def test_did_change_configuration(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_config.mat").as_uri()
    _open(client, uri, "material A { output { color = 1 } }")
    await _until(lambda: uri in client.diagnostics)
    before = len(client.messages)

    # a long debounce: a change is not published for a while
    client.workspace_did_change_configuration(
        types.DidChangeConfigurationParams(settings={"matc": {"debounce_ms": 3000}})
    )
    _change(client, uri, 2, "material A { output { color = x } }")
    await asyncio.sleep(1.0)
    assert not client.diagnostics[uri]
    # no debounce: the next change is published at once (and the old one never)
    client.workspace_did_change_configuration(
        types.DidChangeConfigurationParams(settings={"debounce_ms": 0})
    )
    _change(client, uri, 3, "material A { output { color = y } }")
    await _until(lambda: any("'y'" in d.message for d in client.diagnostics[uri]), 1.5)
    assert len(client.messages) == before  # good values: no warnings

    # bad values of every kind: a warning each, the default (200 ms), no crash
    for bad in (-5, True, 1.5, "x", None, [1], 10**9):
        client.workspace_did_change_configuration(
            types.DidChangeConfigurationParams(settings={"debounce_ms": bad})
        )
    client.workspace_did_change_configuration(types.DidChangeConfigurationParams(settings=7))
    await _until(lambda: len(client.messages) - before >= 8)
    assert all(m.type == types.MessageType.Warning for m in client.messages[before:])
    _change(client, uri, 4, "material A { output { color = z } }")
    await asyncio.sleep(0.1)
    assert not any("'z'" in d.message for d in client.diagnostics[uri])  # debounced again
    await _until(lambda: any("'z'" in d.message for d in client.diagnostics[uri]), 3)
