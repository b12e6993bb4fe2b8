"""The language-server tests' common ground: a `matc lsp` session fixture, and
positions as LSP counts them: lines end at
"\\n", "\\r\\n" or a lone "\\r", characters are UTF-16 code units. One copy, so
every test converts (and applies edits) the same way."""

from __future__ import annotations

import bisect
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest_lsp
from conftest import EXAMPLES
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient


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


SERVER_COMMAND = [sys.executable, "-m", "matc", "lsp", "--stdio"]


@dataclass
class Session:
    """What the server answered to `initialize`, for tests that read it."""

    capabilities: types.ServerCapabilities | None = None


def lsp_session(
    options: object = None,
    capabilities: types.ClientCapabilities | None = None,
    root: Path | None = None,
) -> tuple[Any, Session]:
    """A module-scoped `client` fixture (`matc lsp` over stdio, initialised with
    these options and capabilities: the editor's by default) and its Session.

        client, SESSION = lsp_session({"debounce_ms": 0})
    """
    session = Session()

    @pytest_lsp.fixture(scope="module", config=ClientServerConfig(server_command=SERVER_COMMAND))
    async def client(lsp_client: LanguageClient):  # type: ignore[no-untyped-def]
        result = await lsp_client.initialize_session(
            types.InitializeParams(
                capabilities=capabilities if capabilities is not None else editor_capabilities(),
                root_uri=(root or EXAMPLES).as_uri(),
                initialization_options=options,
            )
        )
        session.capabilities = result.capabilities
        yield
        await lsp_client.shutdown_session()

    return client, session
