"""A custom node's references and rename across the workspace, over stdio
(pytest-lsp): every call in the files that import its file (open or only on
disk), its definition, never another file's node of the same name; refusals
(RequestFailed, with the reason) for a clash, a built-in, a keyword and a node
of the standard library. A binding of a node's body renames inside the body; a
port does not (calls may name it)."""

from __future__ import annotations

import asyncio
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from lsp_nodes import MAIN, OTHER, WOOD, at, write_workspace
from lsp_text import apply_edits, lsp_session
from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient
from test_lsp import _open

from matc.driver import analyse
from matc.syntax.source import Source

pytestmark = pytest.mark.asyncio(loop_scope="module")

ROOT = write_workspace(Path(tempfile.mkdtemp(prefix="matc-lsp-rename-")))
client, SESSION = lsp_session(root=ROOT)


@pytest.fixture(scope="module", autouse=True)
def _remove_workspace() -> Iterator[None]:
    """The workspace is made at import (the client fixture needs its root): removed after."""
    yield
    shutil.rmtree(ROOT, ignore_errors=True)


MAIN_URI = (ROOT / "main.mat").as_uri()


def _uri(name: str) -> str:
    return (ROOT / name).resolve().as_uri()


async def _rename(
    client: LanguageClient, where: types.Position, new_name: str
) -> types.WorkspaceEdit:
    request = client.text_document_rename_async(
        types.RenameParams(
            text_document=types.TextDocumentIdentifier(uri=MAIN_URI),
            position=where,
            new_name=new_name,
        )
    )
    found = await asyncio.wait_for(request, 20)
    assert found is not None
    return found


async def _refusal(client: LanguageClient, where: types.Position, new_name: str) -> str:
    with pytest.raises(JsonRpcException) as refused:
        await _rename(client, where, new_name)
    assert refused.value.code == types.LSPErrorCodes.RequestFailed
    return refused.value.message


async def test_references_of_an_imported_node_span_the_workspace(client: LanguageClient) -> None:
    _open(client, MAIN_URI, MAIN)
    request = client.text_document_references_async(
        types.ReferenceParams(
            text_document=types.TextDocumentIdentifier(uri=MAIN_URI),
            position=at(MAIN, "grain(lum", 1),
            context=types.ReferenceContext(include_declaration=True),
        )
    )
    found = await asyncio.wait_for(request, 20)
    places = sorted((loc.uri.rsplit("/", 1)[1], loc.range.start.line) for loc in found or [])
    # two calls in other.mat (not open), one in main.mat, the definition in lib/wood.mat;
    # unrelated.mat's own `grain` is another node
    assert places == [("main.mat", 11), ("other.mat", 3), ("other.mat", 4), ("wood.mat", 1)]


async def test_rename_edits_the_definition_and_every_importer(
    client: LanguageClient, tmp_path: Path
) -> None:
    _open(client, MAIN_URI, MAIN)
    edit = await _rename(client, at(MAIN, "grain(lum", 2), "fibre")
    changes = edit.changes or {}
    assert sorted(changes) == sorted([MAIN_URI, _uri("other.mat"), _uri("lib/wood.mat")])
    texts = {MAIN_URI: MAIN, _uri("other.mat"): OTHER, _uri("lib/wood.mat"): WOOD}
    renamed = {uri: apply_edits(texts[uri], edits) for uri, edits in changes.items()}
    assert renamed[_uri("lib/wood.mat")] == WOOD.replace("node grain(", "node fibre(")
    assert renamed[_uri("other.mat")] == OTHER.replace("grain(", "fibre(")
    assert renamed[MAIN_URI] == MAIN.replace("grain(", "fibre(")
    folder = tmp_path  # the renamed files compile
    (folder / "lib").mkdir()
    for uri, text in renamed.items():
        name = "lib/wood.mat" if uri.endswith("lib/wood.mat") else uri.rsplit("/", 1)[1]
        (folder / name).write_text(text)
    for name in ("main.mat", "other.mat"):
        path = folder / name
        assert not analyse(Source(str(path), path.read_text())).has_errors, name


async def test_prepare_rename_of_a_node(client: LanguageClient) -> None:
    _open(client, MAIN_URI, MAIN)
    request = client.text_document_prepare_rename_async(
        types.PrepareRenameParams(
            text_document=types.TextDocumentIdentifier(uri=MAIN_URI),
            position=at(MAIN, "TintBlend(vec3", 2),
        )
    )
    found = await asyncio.wait_for(request, 10)
    assert isinstance(found, types.PrepareRenamePlaceholder)
    assert found.placeholder == "TintBlend"
    assert found.range.start == at(MAIN, "TintBlend(vec3")


async def test_rename_of_a_node_is_refused_where_it_would_break(client: LanguageClient) -> None:
    _open(client, MAIN_URI, MAIN)
    tint = at(MAIN, "TintBlend(vec3", 2)
    assert await _refusal(client, tint, "grain") == (
        f"cannot rename to `grain`: {ROOT / 'main.mat'} already has a node `grain` "
        f"(from {ROOT / 'lib/wood.mat'})"
    )
    assert await _refusal(client, tint, "lerp") == "cannot rename to `lerp`: it is a built-in node"
    assert await _refusal(client, tint, "node") == "cannot rename to `node`: it is a keyword"
    assert "a name is a letter" in await _refusal(client, tint, "1x")
    std = at(MAIN, "luminance(t)", 2)
    assert await _refusal(client, std, "lum") == (
        "cannot rename `luminance`: it is a node of the standard library (std/color.mat)"
    )


async def test_names_inside_a_node_body_rename_there(client: LanguageClient) -> None:
    _open(client, MAIN_URI, MAIN)
    edit = await _rename(client, at(MAIN, "tinted, amount", 2), "mixed")
    (edits,) = (edit.changes or {}).values()
    assert apply_edits(MAIN, edits) == MAIN.replace("tinted", "mixed")
    assert await _refusal(client, at(MAIN, "tinted, amount", 2), "base") == (
        "cannot rename to `base`: node TintBlend already binds it (line 5)"
    )
    assert await _refusal(client, at(MAIN, "base * tint", 1), "colour") == (
        "cannot rename `base`: it is a port of node TintBlend, which calls may name (`base: …`)"
    )
