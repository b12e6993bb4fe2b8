"""Rename over stdio (pytest-lsp): edits that keep the file compiling, scoped to
the name's material, and error responses (RequestFailed, with the reason) for
every rename that would break the file or touches no binding or param."""

from __future__ import annotations

import asyncio

import pytest
from conftest import EXAMPLES
from lsp_text import apply_edits, lsp_session, position
from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient
from test_lsp import _open

from matc.driver import analyse
from matc.syntax.source import Source

pytestmark = pytest.mark.asyncio(loop_scope="module")

client, SESSION = lsp_session()

MASKS = (EXAMPLES / "masks.mat").read_text()
TWO = """material A {
    wood = 0.5
    x = vec3(wood)
    output { color = x * wood }
}

material B {
    wood = 0.25
    output { color = vec3(wood) }
}
"""


def _at(text: str, needle: str, nth: int = 0, after: int = 0) -> types.Position:
    index = -1
    for _ in range(nth + 1):
        index = text.index(needle, index + 1)
    return position(text, index + after)


async def _rename(
    client: LanguageClient, uri: str, at: types.Position, new_name: str
) -> types.WorkspaceEdit | None:
    doc = types.TextDocumentIdentifier(uri=uri)
    request = client.text_document_rename_async(
        types.RenameParams(text_document=doc, position=at, new_name=new_name)
    )
    return await asyncio.wait_for(request, 10)


async def _refusal(client: LanguageClient, uri: str, at: types.Position, new_name: str) -> str:
    """The message of the error response a rename gets (it must get one)."""
    with pytest.raises(JsonRpcException) as refused:
        await _rename(client, uri, at, new_name)
    assert refused.value.code == types.LSPErrorCodes.RequestFailed
    return refused.value.message


async def _prepare(
    client: LanguageClient, uri: str, at: types.Position
) -> types.PrepareRenamePlaceholder | str:
    """prepareRename's range and placeholder, or the message of its error response."""
    doc = types.TextDocumentIdentifier(uri=uri)
    request = client.text_document_prepare_rename_async(
        types.PrepareRenameParams(text_document=doc, position=at)
    )
    try:
        found = await asyncio.wait_for(request, 10)
    except JsonRpcException as refused:
        assert refused.code == types.LSPErrorCodes.RequestFailed
        return refused.message
    assert isinstance(found, types.PrepareRenamePlaceholder), found
    return found


def _compiles(text: str) -> bool:
    return not analyse(Source(str(EXAMPLES / "masks.mat"), text)).diagnostics


async def test_rename_into_a_bound_name_is_refused(client: LanguageClient) -> None:
    uri = (EXAMPLES / "masks.mat").as_uri()
    _open(client, uri, MASKS)
    message = await _refusal(client, uri, _at(MASKS, "wood ="), "mask")
    assert message == "cannot rename to `mask`: material RedWood already binds it (line 11)"
    message = await _refusal(client, uri, _at(MASKS, "wood.r"), "tint")  # a param
    assert "already binds it (line 8)" in message


@pytest.mark.parametrize(
    ("new_name", "why"),
    [
        ("", "cannot rename to an empty name"),
        ("output", "cannot rename to `output`: it is a keyword"),
        ("material", "cannot rename to `material`: it is a keyword"),
        ("2wood", "cannot rename to `2wood`: a name is a letter or `_`, then letters"),
        ("oak tree", "cannot rename to `oak tree`: a name is"),
        ("ünï", "cannot rename to `ünï`: a name is"),
    ],
)
async def test_a_new_name_that_is_no_name_is_refused(
    client: LanguageClient, new_name: str, why: str
) -> None:
    uri = (EXAMPLES / "masks.mat").as_uri()
    _open(client, uri, MASKS)
    assert (await _refusal(client, uri, _at(MASKS, "wood ="), new_name)).startswith(why)


async def test_a_name_read_but_unbound_is_not_captured(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_rename_capture.mat").as_uri()
    text = "material A {\n    wood = 0.5\n    output { color = vec3(wood * wod) }\n}\n"
    _open(client, uri, text)
    message = await _refusal(client, uri, _at(text, "wood"), "wod")
    assert "reads an unknown `wod` (line 3), which would then mean this name" in message
    assert "does not bind it" in await _refusal(client, uri, _at(text, "wod)"), "oak")


async def test_a_rename_keeps_the_file_compiling(client: LanguageClient) -> None:
    uri = (EXAMPLES / "masks.mat").as_uri()
    _open(client, uri, MASKS)
    for at, new_name, count in [
        (_at(MASKS, "wood ="), "grain", 3),
        (_at(MASKS, "wood.r", after=4), "grain", 3),  # just after a use
        (_at(MASKS, "tint,"), "hue", 2),
        (_at(MASKS, "patch\n"), "texture", 2),  # names and nodes never clash
    ]:
        edit = await _rename(client, uri, at, new_name)
        assert edit is not None and edit.changes is not None
        assert [e.new_text for e in edit.changes[uri]] == [new_name] * count
        assert _compiles(apply_edits(MASKS, edit.changes[uri]))  # no use left behind
    same = await _rename(client, uri, _at(MASKS, "wood ="), "wood")
    assert same is not None and same.changes is not None and not same.changes[uri]


async def test_a_rename_stays_in_its_material(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_rename_two.mat").as_uri()
    _open(client, uri, TWO)
    edit = await _rename(client, uri, _at(TWO, "wood", nth=3), "oak")  # B's
    assert edit is not None and edit.changes is not None
    renamed = apply_edits(TWO, edit.changes[uri])
    assert renamed == TWO[: TWO.index("material B")] + TWO[TWO.index("material B") :].replace(
        "wood", "oak"
    )
    doc = types.TextDocumentIdentifier(uri=uri)
    marks = await client.text_document_document_highlight_async(
        types.DocumentHighlightParams(text_document=doc, position=_at(TWO, "wood"))
    )
    assert [(m.range.start.line, m.kind) for m in marks] == [
        (1, types.DocumentHighlightKind.Write),
        (2, types.DocumentHighlightKind.Read),
        (3, types.DocumentHighlightKind.Read),
    ]
    found = await client.text_document_references_async(
        types.ReferenceParams(
            text_document=doc,
            position=_at(TWO, "wood", nth=4),
            context=types.ReferenceContext(include_declaration=True),
        )
    )
    assert [r.range.start.line for r in found] == [7, 8]


async def test_prepare_rename_says_what_does_not_rename(client: LanguageClient) -> None:
    uri = (EXAMPLES / "masks.mat").as_uri()
    _open(client, uri, MASKS)
    wood = _at(MASKS, "wood =")
    assert await _prepare(client, uri, wood) == types.PrepareRenamePlaceholder(
        range=types.Range(
            start=wood, end=types.Position(line=wood.line, character=wood.character + 4)
        ),
        placeholder="wood",
    )
    cases = {
        "texture(": "cannot rename `texture`: it is a node of the library",
        "output": "cannot rename `output`: it is a keyword",
        "shading": "cannot rename `shading`: it is a keyword",
        "blinn_phong": "cannot rename `blinn_phong`: only a binding or a param renames",
        "color =": "cannot rename `color`: it is an output field of the shading model",
        "x: wood": "cannot rename `x`: it is an argument of `lerp`",
        "RedWood": "cannot rename `RedWood`: it is a material's name",
        "r)": "cannot rename `r`: it is a swizzle of components",
        "0.3": "nothing to rename here: only a binding or a param renames",
        "Experiment": "cannot rename `Experiment`: only a binding or a param renames",  # comment
        "  // a uniform": "nothing to rename here: only a binding or a param renames",
    }
    for needle, why in cases.items():
        assert await _prepare(client, uri, _at(MASKS, needle)) == why, needle


async def test_no_rename_while_the_file_has_a_syntax_error(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_rename_broken.mat").as_uri()
    text = "material A {\n    k = 1\n    j = k +\n    output { color = vec3(k) }\n}\n"
    _open(client, uri, text)
    message = await _refusal(client, uri, _at(text, "k = 1"), "gain")
    assert message.startswith("cannot rename while the file has a syntax error")


async def test_hover_and_completion_read_the_material_at_the_cursor(
    client: LanguageClient,
) -> None:
    uri = (EXAMPLES / "lsp_rename_two.mat").as_uri()
    _open(client, uri, TWO)
    doc = types.TextDocumentIdentifier(uri=uri)
    hover = await client.text_document_hover_async(
        types.HoverParams(text_document=doc, position=_at(TWO, "wood", nth=3))
    )
    assert hover is not None and isinstance(hover.contents, types.MarkupContent)
    assert hover.contents.value == "**wood**: float — a const node (material B)"
    items = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc, position=_at(TWO, "vec3(wood)", nth=1, after=5))
    )
    assert isinstance(items, types.CompletionList)
    names = {i.label for i in items.items if i.kind == types.CompletionItemKind.Variable}
    assert names == {"wood"}  # not A's `x`
