"""A client that declares nothing (LSP's oldest): every answer in forms it
can read — hovers, completion documentation and signature help as plain
strings, completions without snippets. (pytest-lsp checks each answer against
the client's capabilities; pyproject makes its warning an error.)"""

from __future__ import annotations

import asyncio

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _open

pytestmark = pytest.mark.asyncio(loop_scope="module")
TEXT = "material A {\n    w = multiply(0.5, 2)\n    output { color = w }\n}\n"


client, SESSION = lsp_session({"debounce_ms": 0}, types.ClientCapabilities())


async def test_a_bare_client_gets_plain_strings_and_no_snippets(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_bare.mat").as_uri()
    _open(client, uri, TEXT)
    doc = types.TextDocumentIdentifier(uri=uri)
    hover = await asyncio.wait_for(
        client.text_document_hover_async(
            types.HoverParams(text_document=doc, position=types.Position(line=1, character=9))
        ),
        10,
    )
    assert hover is not None and isinstance(hover.contents, str) and "multiply" in hover.contents

    completion = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(text_document=doc, position=types.Position(line=1, character=8))
        ),
        10,
    )
    assert isinstance(completion, types.CompletionList)
    multiply = next(i for i in completion.items if i.label == "multiply")
    assert multiply.insert_text_format in (None, types.InsertTextFormat.PlainText)
    assert multiply.insert_text == "multiply(a, b)"
    assert isinstance(multiply.documentation, str)

    help_ = await asyncio.wait_for(
        client.text_document_signature_help_async(
            types.SignatureHelpParams(
                text_document=doc, position=types.Position(line=1, character=17)
            )
        ),
        10,
    )
    assert help_ is not None
    assert all(not isinstance(s.documentation, types.MarkupContent) for s in help_.signatures)
