"""The language server keeps analysis off its event loop, over stdio: while a
10,000-node document is analysed, hover and completion are answered at once
from its last finished analysis; diagnostics come for the newest version only,
in order; an edit that keeps the meaning (a comment) publishes the finished
analysis's diagnostics moved to their new places without analysing again."""

from __future__ import annotations

import asyncio
import time

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient

pytestmark = pytest.mark.asyncio(loop_scope="module")

client, SESSION = lsp_session({"debounce_ms": 0})

BINDINGS = 10_000


def big(count: int = BINDINGS, extra: str = "") -> str:
    """A chain of `count` vec3 bindings; `spare` is unused (one warning, W001)."""
    lines = ["// a long chain", "material Big {", "    b0 = vec3(1, 2, 3)"]
    lines += [f"    b{i} = b{i - 1} * 0.5 + 1" for i in range(1, count)]
    lines += [f"    spare = 2{extra}", f"    output {{ color = b{count - 1} }}", "}", ""]
    return "\n".join(lines)


def _open(client: LanguageClient, uri: str, text: str) -> None:
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(uri=uri, language_id="mat", version=1, text=text)
        )
    )


def _change(client: LanguageClient, uri: str, version: int, text: str) -> None:
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )


async def _published(client: LanguageClient, uri: str, version: int) -> float:
    """When the diagnostics of `version` arrived (waits up to 60 s)."""
    for _ in range(6_000):
        arrived = [t for u, v, t in PUBLISHED if u == uri and v == version]
        if arrived:
            return arrived[-1]
        await asyncio.sleep(0.01)
    raise AssertionError(f"no diagnostics of version {version}: {_versions(client, uri)}")


def _versions(client: LanguageClient, uri: str) -> list[int]:
    return [v for u, v, _ in PUBLISHED if u == uri]


PUBLISHED: list[tuple[str, int, float]] = []  # uri, version, when it arrived


@pytest.fixture(autouse=True, scope="module")
def _record(client: LanguageClient) -> None:
    """Every publication's version, in the order they came (pytest-lsp keeps the last)."""
    handlers = client.protocol.fm.features
    keep = handlers[types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS]

    def published(params: types.PublishDiagnosticsParams) -> None:
        PUBLISHED.append((params.uri, params.version or 0, time.perf_counter()))
        keep(params)

    handlers[types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS] = published


async def test_hover_and_completion_do_not_wait_for_a_running_analysis(
    client: LanguageClient,
) -> None:
    uri = (EXAMPLES / "lsp_big_running.mat").as_uri()
    text = big()
    _open(client, uri, text)
    await _published(client, uri, 1)
    edited = big(extra=" + 1")  # the tokens change: the whole file is analysed again
    _change(client, uri, 2, edited)
    await asyncio.sleep(0.05)  # the worker has begun
    doc = types.TextDocumentIdentifier(uri=uri)
    at = position(edited, edited.index("b5000 =") + 1)
    hover = await client.text_document_hover_async(
        types.HoverParams(text_document=doc, position=at)
    )
    typing = position(edited, edited.index("b5000 = b4999") + len("b5000 = b499"))
    completion = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc, position=typing)
    )
    answered = time.perf_counter()
    finished = await _published(client, uri, 2)
    assert answered < finished, "the replies waited for the analysis"
    assert hover is not None and isinstance(hover.contents, types.MarkupContent)
    assert hover.contents.value.startswith("**b5000**: vec3 — a add node (material Big)")
    assert hover.range == types.Range(
        start=types.Position(line=at.line, character=4),
        end=types.Position(line=at.line, character=9),
    )
    assert isinstance(completion, types.CompletionList)
    labels = {item.label for item in completion.items}
    assert {"b499", "b4999", "lerp"} <= labels and "spare" not in labels  # the names typed
    assert completion.is_incomplete  # 10,000 names: the editor asks again as the word grows


async def test_only_the_newest_version_is_published_in_order(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_big_versions.mat").as_uri()
    _open(client, uri, big())
    await _published(client, uri, 1)
    for version in range(2, 6):  # faster than the analyses: older ones are superseded
        _change(client, uri, version, big(extra=f" + {version}"))
        await asyncio.sleep(0.02)
    await _published(client, uri, 5)
    await asyncio.sleep(0.5)  # an analysis still running must not publish after
    versions = _versions(client, uri)
    assert versions == sorted(versions) and versions[-1] == 5
    assert 4 not in versions and 3 not in versions


async def test_a_comment_edit_moves_the_finished_diagnostics(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_big_comment.mat").as_uri()
    text = big()
    _open(client, uri, text)
    await _published(client, uri, 1)
    (before,) = client.diagnostics[uri]
    edited = "// one more line\n// a longer comment" + text[len("// a long chain") :]
    sent = time.perf_counter()
    _change(client, uri, 2, edited)
    got = await _published(client, uri, 2)
    (after,) = client.diagnostics[uri]
    assert after.code == before.code == "W001"
    assert after.range.start.line == before.range.start.line + 1
    assert after.range.start.character == before.range.start.character
    assert got - sent < 0.25, "a comment edit was analysed again"


async def test_a_request_waiting_for_a_superseded_analysis_gets_the_newer_one(
    client: LanguageClient,
) -> None:
    """A hover on a document not analysed yet waits; when an edit cancels the
    analysis it waits for (still queued behind another document's), it is
    answered from the newer text's analysis, not with an error."""
    busy = (EXAMPLES / "lsp_big_busy.mat").as_uri()
    _open(client, busy, big())  # the worker is busy with this one
    uri = (EXAMPLES / "lsp_big_queued.mat").as_uri()
    text = big()
    _open(client, uri, text)
    at = position(text, text.index("b5000 =") + 1)
    doc = types.TextDocumentIdentifier(uri=uri)
    waiting = asyncio.ensure_future(
        client.text_document_hover_async(types.HoverParams(text_document=doc, position=at))
    )
    await asyncio.sleep(0.05)
    _change(client, uri, 2, big(extra=" + 3"))  # cancels the queued analysis of version 1
    hover = await asyncio.wait_for(waiting, 60)
    assert hover is not None and isinstance(hover.contents, types.MarkupContent)
    assert hover.contents.value.startswith("**b5000**: vec3")
    await _published(client, uri, 2)
    assert 1 not in _versions(client, uri)


async def test_a_request_inside_an_edited_comment_does_not_wait(client: LanguageClient) -> None:
    """Typing in a comment keeps the meaning: a completion at the place typed is
    answered from the finished analysis read with the new text, not after a new
    analysis of 10,000 nodes."""
    uri = (EXAMPLES / "lsp_big_typing.mat").as_uri()
    text = big()
    _open(client, uri, text)
    await _published(client, uri, 1)
    edited = text.replace("// a long chain", "// a long chain of b", 1)
    _change(client, uri, 2, edited)
    doc = types.TextDocumentIdentifier(uri=uri)
    at = position(edited, len("// a long chain of b"))
    sent = time.perf_counter()
    found = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc, position=at)
    )
    assert time.perf_counter() - sent < 0.3, "the completion waited for an analysis"
    assert isinstance(found, types.CompletionList) and "b0" in {i.label for i in found.items}
