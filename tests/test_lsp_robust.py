"""The language server survives any sequence of edits (hypothesis): insertions,
deletions, garbage, very long lines and non-ASCII text arrive through
incremental didChange; after each edit every kind of request is sent at random
positions and must be answered without an error; after the last edit the
published diagnostics equal what `matc check` reports for the final text."""

from __future__ import annotations

import asyncio
import itertools
from pathlib import Path

import pytest
from conftest import EXAMPLES, example_files
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lsp_text import line_starts, lsp_session
from lsp_text import position as lsp_position
from lsprotocol import types
from pytest_lsp import LanguageClient

from matc.driver import analyse
from matc.syntax.source import Source
from matc_lsp.convert import to_lsp_diagnostic

pytestmark = pytest.mark.asyncio(loop_scope="module")

DEBOUNCE_MS = 30
EXAMPLE_TEXTS = {p.name: p.read_text(encoding="utf-8") for p in example_files()}
_serial = itertools.count()


client, SESSION = lsp_session({"debounce_ms": DEBOUNCE_MS})


# Every character but lone surrogates, the line breaks among them: LSP ends a
# line at "\n", "\r\n" and "\r" only, and the server must not take the others
# that Python's str.splitlines breaks at ("\x0b", "\x0c", "\x1c"-"\x1e",
# "\x85", "\u2028", "\u2029") for line ends.
garbage = st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=12)
fragments = st.sampled_from(
    [
        "material ",
        "(",
        ")",
        "{",
        "}",
        ",",
        ".",
        ".rgb",
        "=",
        "\n",
        'texture("',
        "lerp(",
        "output { color = ",
        "param p: float = ",
        "// ünïcode 😀\n",
        "/* ",
        "名前 = 1\n",
        "😀",
        "x: ",
        "#ff",
        "1e9",
        "\r",
        "\r\n",
        "\x0b\x0c",
        "\x1c\x1d\x1e",
        "\x85",
        "\u2028",
        "\u2029",
        "// \r comment \u2028 \x85\n",
    ]
)
long_lines = st.sampled_from(["x" * 6000, "a = " + " + ".join(["1"] * 1500) + "\n", "é" * 3000])
inserted = st.one_of(garbage, fragments, long_lines)
edit = st.one_of(
    st.tuples(st.just("insert"), st.floats(0, 1), st.just(0), inserted),
    st.tuples(st.just("delete"), st.floats(0, 1), st.integers(1, 40), st.just("")),
    st.tuples(st.just("replace"), st.floats(0, 1), st.integers(1, 10), inserted),
)
position = st.tuples(st.floats(0, 1.1), st.integers(0, 250))


def _outside_crlf(text: str, offset: int) -> int:
    """`offset`, or the one before it when it falls inside a "\r\n" (no LSP
    position names that place)."""
    return offset - 1 if text[offset - 1 : offset + 1] == "\r\n" else offset


def _apply(
    text: str, kind: str, where: float, length: int, new: str
) -> tuple[str, types.Range, str]:
    start = _outside_crlf(text, min(int(where * len(text)), len(text)))
    end = start if kind == "insert" else _outside_crlf(text, min(start + length, len(text)))
    span = types.Range(start=lsp_position(text, start), end=lsp_position(text, end))
    return text[:start] + new + text[end:], span, new


def _at(text: str, where: tuple[float, int]) -> types.Position:
    lines = len(line_starts(text))
    return types.Position(line=int(where[0] * lines), character=where[1])


async def _every_request(client: LanguageClient, uri: str, at: types.Position) -> None:
    doc = types.TextDocumentIdentifier(uri=uri)
    requests = [
        client.text_document_hover_async(types.HoverParams(text_document=doc, position=at)),
        client.text_document_completion_async(
            types.CompletionParams(text_document=doc, position=at)
        ),
        client.text_document_document_symbol_async(types.DocumentSymbolParams(text_document=doc)),
        client.text_document_formatting_async(
            types.DocumentFormattingParams(
                text_document=doc, options=types.FormattingOptions(tab_size=4, insert_spaces=True)
            )
        ),
        client.text_document_definition_async(
            types.DefinitionParams(text_document=doc, position=at)
        ),
        client.text_document_semantic_tokens_full_async(
            types.SemanticTokensParams(text_document=doc)
        ),
        client.text_document_signature_help_async(
            types.SignatureHelpParams(text_document=doc, position=at)
        ),
        client.text_document_code_action_async(
            types.CodeActionParams(
                text_document=doc,
                range=types.Range(start=at, end=at),
                context=types.CodeActionContext(diagnostics=[]),
            )
        ),
    ]
    # an error response raises here: the server must answer every request
    await asyncio.wait_for(asyncio.gather(*requests), 30)


def _expected(path: str, text: str, uri: str) -> list[tuple[object, types.Range]]:
    analysis = analyse(Source(path, text))
    return [
        (d.code, d.range)
        for d in (to_lsp_diagnostic(analysis.source, x, uri) for x in analysis.diagnostics)
    ]


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    start=st.sampled_from(sorted(EXAMPLE_TEXTS)),
    edits=st.lists(st.tuples(edit, position), min_size=1, max_size=8),
)
async def test_random_edits(client: LanguageClient, start: str, edits: list) -> None:  # type: ignore[type-arg]
    path = str(EXAMPLES / f"lsp_robust_{next(_serial)}.mat")  # never written
    uri = Path(path).as_uri()
    text = EXAMPLE_TEXTS[start]
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id="mat", version=1, text=text)
        )
    )
    await _every_request(client, uri, _at(text, (0.5, 4)))
    for version, ((kind, where, length, new), at) in enumerate(edits, start=2):
        text, span, new = _apply(text, kind, where, length, new)
        client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangePartial(range=span, text=new)],
            )
        )
        await _every_request(client, uri, _at(text, at))

    expected = _expected(path, text, uri)
    got: list[tuple[object, types.Range]] = []
    for _ in range(300):  # up to 15 s after the debounce
        await asyncio.sleep(0.05)
        got = [(d.code, d.range) for d in client.diagnostics.get(uri, ())]
        if got == expected:
            break
    assert got == expected, f"final text:\n{text!r}"
    client.text_document_did_close(
        types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
    )
