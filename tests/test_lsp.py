"""The language server end to end over stdio, with a real LSP client
(pytest-lsp): diagnostics on open and change (debounced, versioned, with
related locations and Unnecessary tags), UTF-16 positions, symbols, hover,
completion."""

from __future__ import annotations

import asyncio
import re
from collections.abc import Callable

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session
from lsprotocol import types
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient

pytestmark = pytest.mark.asyncio(loop_scope="module")


client, SESSION = lsp_session()


def _open(client: LanguageClient, uri: str, text: str, version: int = 1) -> None:
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            text_document=types.TextDocumentItem(
                uri=uri, language_id="mat", version=version, text=text
            )
        )
    )


async def _diagnostics(
    client: LanguageClient, uri: str, ready: Callable[[list[types.Diagnostic]], bool] = bool
) -> list[types.Diagnostic]:
    """The diagnostics published for `uri` once `ready` holds (waits up to 10 s)."""
    for _ in range(200):
        found = client.diagnostics.get(uri)
        if found is not None and ready(found):
            return found
        await asyncio.sleep(0.05)
    raise AssertionError(f"no such diagnostics for {uri}: {client.diagnostics.get(uri)}")


BROKEN = """// ünïcode comment: positions count UTF-16 units
material A {
    wood = texture("textures/wood.png")
    red = wood * wod
    spare = 1
    a = b
    b = a
    output { color = red }
}
"""


async def test_diagnostics_on_open(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_broken.mat").as_uri()
    _open(client, uri, BROKEN)
    found = await _diagnostics(client, uri)
    by_code = {d.code: d for d in found}
    unknown = by_code["E012"]
    assert unknown.range.start == types.Position(line=3, character=17)
    assert "did you mean 'wood'" in unknown.message
    assert list(by_code["W001"].tags or ()) == [types.DiagnosticTag.Unnecessary]
    cycle = by_code["E017"]
    assert cycle.related_information and len(cycle.related_information) == 2


async def test_diagnostics_follow_changes_with_their_version(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_change.mat").as_uri()
    _open(client, uri, "material A { output { color = 1 } }")
    assert list(await _diagnostics(client, uri, lambda found: True)) == []
    for version, text in enumerate(
        ["material A { output { color = x } }", "material A { output { color = y } }"], start=2
    ):
        client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
            )
        )
    found = await _diagnostics(client, uri, lambda ds: any("'y'" in d.message for d in ds))
    assert [d.code for d in found] == ["E012"]
    assert not any("'x'" in d.message for d in client.diagnostics[uri])  # never stale


async def test_symbols_hover_and_completion(client: LanguageClient) -> None:
    path = EXAMPLES / "masks.mat"
    uri = path.as_uri()
    text = path.read_text()
    _open(client, uri, text)
    symbols = await client.text_document_document_symbol_async(
        types.DocumentSymbolParams(text_document=types.TextDocumentIdentifier(uri=uri))
    )
    assert symbols and symbols[0].name == "RedWood"
    names = [c.name for c in symbols[0].children or []]
    assert {"tint", "wood", "mask", "red", "patch", "output"} <= set(names)

    line = next(i for i, row in enumerate(text.splitlines()) if "lerp(" in row)
    column = text.splitlines()[line].index("lerp") + 1
    info = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri),
            position=types.Position(line=line, character=column),
        )
    )
    assert info is not None and "**lerp**" in info.contents.value
    red = text.splitlines()[line].index("red") + 1
    info = await client.text_document_hover_async(
        types.HoverParams(
            text_document=types.TextDocumentIdentifier(uri=uri),
            position=types.Position(line=line, character=red),
        )
    )
    assert info is not None and "vec4" in info.contents.value

    result = await client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=uri),
            position=types.Position(line=line, character=0),
        )
    )
    labels = {item.label for item in result.items}
    assert {"lerp", "texture", "power", "wood", "tint"} <= labels


async def test_definition_references_formatting_and_folding(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_nav.mat").as_uri()
    text = "material A {\n  k = 0.5\n  x = k*2\n  output {\n    color = x + k\n  }\n}\n"
    _open(client, uri, text)
    doc = types.TextDocumentIdentifier(uri=uri)
    use = types.Position(line=2, character=6)  # the k in `x = k*2`
    found = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc, position=use)
    )
    assert isinstance(found, types.Location)
    assert found.range.start == types.Position(line=1, character=2)
    refs = await client.text_document_references_async(
        types.ReferenceParams(
            text_document=doc,
            position=use,
            context=types.ReferenceContext(include_declaration=True),
        )
    )
    assert [(r.range.start.line, r.range.start.character) for r in refs] == [
        (1, 2),
        (2, 6),
        (4, 16),
    ]
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=doc, options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert edits and "    x = k * 2\n" in edits[0].new_text
    folds = await client.text_document_folding_range_async(
        types.FoldingRangeParams(text_document=doc)
    )
    assert {(f.start_line, f.end_line) for f in folds} == {(0, 6), (3, 5)}


async def test_highlight_rename_and_inlay_hints(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_rename.mat").as_uri()
    text = "material A {\n  k = 0.5\n  x = vec3(k)\n  output { color = x * k }\n}\n"
    _open(client, uri, text)
    doc = types.TextDocumentIdentifier(uri=uri)
    at_k = types.Position(line=1, character=2)
    marks = await client.text_document_document_highlight_async(
        types.DocumentHighlightParams(text_document=doc, position=at_k)
    )
    assert len(marks) == 3 and marks[0].kind == types.DocumentHighlightKind.Write
    with pytest.raises(JsonRpcException, match="`vec3`: it is a node of the library"):
        await client.text_document_prepare_rename_async(
            types.PrepareRenameParams(
                text_document=doc, position=types.Position(line=2, character=7)
            )
        )  # tests/test_lsp_rename.py has the other refusals
    edit = await client.text_document_rename_async(
        types.RenameParams(text_document=doc, position=at_k, new_name="gain")
    )
    assert edit is not None and edit.changes is not None
    assert len(edit.changes[uri]) == 3 and {e.new_text for e in edit.changes[uri]} == {"gain"}
    hints = await client.text_document_inlay_hint_async(
        types.InlayHintParams(
            text_document=doc,
            range=types.Range(
                start=types.Position(line=0, character=0), end=types.Position(line=5, character=0)
            ),
        )
    )
    assert [h.label for h in hints] == [": float", ": vec3"]


async def test_quick_fixes_and_the_glsl_command(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_fix.mat").as_uri()
    text = "material A {\n  wood = 0.5\n  spare = 2\n  output { color = wod }\n}\n"
    _open(client, uri, text)
    await _diagnostics(client, uri, lambda ds: any(d.code == "E012" for d in ds))
    doc = types.TextDocumentIdentifier(uri=uri)
    actions = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=doc,
            range=types.Range(
                start=types.Position(line=0, character=0), end=types.Position(line=5, character=0)
            ),
            context=types.CodeActionContext(diagnostics=[]),
        )
    )
    titles = {a.title for a in actions if isinstance(a, types.CodeAction)}
    assert "Change to 'wood'" in titles and "Remove the unused binding" in titles
    good = (EXAMPLES / "masks.mat").as_uri()
    _open(client, good, (EXAMPLES / "masks.mat").read_text())
    glsl = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="matc.showGlsl", arguments=[good])
    )
    assert (
        isinstance(glsl, str) and glsl.startswith("#version 400") and "matc_lerp(wood.rgb" in glsl
    )


async def test_the_graph_command_returns_the_svg(client: LanguageClient) -> None:
    path = EXAMPLES / "basic.mat"
    _open(client, path.as_uri(), path.read_text())
    svg = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="matc.showGraph", arguments=[path.as_uri()])
    )
    assert isinstance(svg, str) and "<svg" in svg and "Stone" in svg


async def test_the_graph_command_locates_every_drawn_node(client: LanguageClient) -> None:
    path = EXAMPLES / "masks.mat"
    text = path.read_text()
    _open(client, path.as_uri(), text)
    view = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(
            command="matc.showGraph", arguments=[path.as_uri(), {"nodes": True}]
        )
    )
    assert isinstance(view, dict) and "<svg" in view["svg"]
    where = {n["id"]: (n["line"], n["character"]) for n in view["nodes"]}
    lines = text.splitlines()
    red = next(i for i, line in enumerate(lines) if line.strip().startswith("red ="))
    assert where["RedWood.red"] == (red, lines[red].index("multiply"))
    assert where["RedWood"] == (next(i for i, s in enumerate(lines) if "material" in s[:8]), 9)
    assert where["RedWood.output"][0] == next(
        i for i, s in enumerate(lines) if s.strip().startswith("color =")
    )
    # Every node group in the SVG has a location, and nothing else does.
    drawn = set(re.findall(r'<g id="([^"]+)" class="node matc&#45;node', view["svg"]))
    assert drawn and drawn == set(where) - {"RedWood"}
    broken = (EXAMPLES / "lsp_graph_broken.mat").as_uri()
    _open(client, broken, "material A {\n  output { color = \n}\n")
    none = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="matc.showGraph", arguments=[broken, {"nodes": True}])
    )
    assert none is None


def _change(client: LanguageClient, uri: str, version: int, text: str) -> None:
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )


async def test_the_view_command_compiles_the_text_as_edited(client: LanguageClient) -> None:
    from matc_lsp.view import document_for_view

    path = EXAMPLES / "masks.mat"
    uri = path.as_uri()
    text = path.read_text()
    _open(client, uri, text)
    blue = text.replace("vec4(1, 0, 0, 1)", "vec4(0, 0, 1, 1)")
    _change(client, uri, 2, blue)  # not saved: the disk still says red
    document = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="matc.viewDocument", arguments=[uri])
    )
    assert document == document_for_view(str(path), blue)
    assert document["ok"] and document["file"] == "masks.mat"
    [material] = document["materials"]
    assert material["params"][0]["default"] == [0.0, 0.0, 1.0, 1.0]
    textures = [EXAMPLES / "textures" / name for name in ("wood.png", "mask.png")]
    # file: URIs stamped with the file's mtime and size: a changed texture gets a new URL
    assert [s["url"] for s in material["program"]["samplers"]] == [
        f"{t.as_uri()}?v={t.stat().st_mtime_ns}-{t.stat().st_size}" for t in textures
    ]

    _change(client, uri, 3, blue.replace("color = patch", "color = nope"))
    broken = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(command="matc.viewDocument", arguments=[uri])
    )
    assert broken["ok"] is False and broken["materials"] == []
    [error] = [d for d in broken["diagnostics"] if d["severity"] == "error"]
    assert (error["code"], error["line"]) == ("E012", 16) and "nope" in error["text"]

    several = (EXAMPLES / "materials.mat").as_uri()
    _open(client, several, (EXAMPLES / "materials.mat").read_text())
    gold = await client.workspace_execute_command_async(
        types.ExecuteCommandParams(
            command="matc.viewDocument", arguments=[several, {"material": "Gold"}]
        )
    )
    assert [m["name"] for m in gold["materials"]] == ["Gold"]


async def test_the_mesh_command_sends_the_preview_meshes(client: LanguageClient) -> None:
    import base64

    from matc.view.payload import mesh_buffer

    for name in ("sphere", "cube", "cylinder", "teapot", "plane"):
        answer = await client.workspace_execute_command_async(
            types.ExecuteCommandParams(command="matc.viewMesh", arguments=[name])
        )
        assert base64.b64decode(answer) == mesh_buffer(name), name
    for unknown in ("../cube", "torus", 3):
        refused = await client.workspace_execute_command_async(
            types.ExecuteCommandParams(command="matc.viewMesh", arguments=[unknown])
        )
        assert refused is None, unknown


async def test_the_node_command_compiles_one_preview_program(client: LanguageClient) -> None:
    path = EXAMPLES / "masks.mat"
    uri = path.as_uri()
    _open(client, uri, path.read_text())

    async def node(options: object) -> object:
        return await asyncio.wait_for(
            client.workspace_execute_command_async(
                types.ExecuteCommandParams(command="matc.viewNode", arguments=[uri, options])
            ),
            10,
        )

    program = await node({"material": "RedWood", "name": "red"})
    assert program["raw_output"] is True and program["fragment"].startswith("#version 300 es")
    assert all(s["url"].startswith("file://") for s in program["samplers"])
    for bad in (
        {"material": "RedWood", "name": "nope"},
        {"material": "Gold", "name": "red"},
        {"name": "red"},
        "red",
        None,
    ):
        assert await node(bad) is None, bad
