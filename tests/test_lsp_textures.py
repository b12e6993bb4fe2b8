"""Texture paths in the language server, end to end over stdio (pytest-lsp):
completion of the files and folders inside `texture("…")` relative to the .mat
file's folder, and hover with the image's size, mode and resolved path."""

from __future__ import annotations

import asyncio
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsp_text import editor_capabilities
from lsprotocol import types
from PIL import Image
from pytest_lsp import ClientServerConfig, LanguageClient
from test_lsp import _open

pytestmark = pytest.mark.asyncio(loop_scope="module")
FOLDER: Path | None = None


@pytest_lsp.fixture(
    scope="module",
    config=ClientServerConfig(server_command=[sys.executable, "-m", "matc", "lsp", "--stdio"]),
)
async def client(lsp_client: LanguageClient, tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    global FOLDER
    FOLDER = _make_folder(tmp_path_factory.mktemp("lsp_textures"))
    await lsp_client.initialize_session(
        types.InitializeParams(capabilities=editor_capabilities(), root_uri=FOLDER.as_uri())
    )
    yield
    await lsp_client.shutdown_session()


def _make_folder(root: Path) -> Path:
    textures = root / "textures"
    (textures / "sub").mkdir(parents=True)
    (textures / ".cache").mkdir()
    Image.new("RGBA", (3, 2), (255, 0, 0, 128)).save(textures / "a.png")
    Image.new("RGB", (5, 4)).save(textures / "b.jpg")
    Image.new("L", (7, 1)).save(textures / "Ünï.tga")
    (textures / "broken.png").write_text("not an image")
    (textures / "notes.txt").write_text("not listed")
    (textures / ".hidden.png").write_bytes((textures / "a.png").read_bytes())
    # A PNG cut after its header: hover reads the size without decoding a pixel.
    Image.new("RGB", (640, 480), (1, 2, 3)).save(root / "big.png")
    (root / "cut.png").write_bytes((root / "big.png").read_bytes()[:64])
    many = root / "many"
    many.mkdir()
    for index in range(600):
        (many / f"frame{index:03d}.png").touch()
    return root


def _utf16(text: str) -> int:
    return len(text.encode("utf-16-le")) // 2


def _end_of(text: str, needle: str) -> types.Position:
    """The position just after `needle` (UTF-16 columns, "\\n" lines)."""
    index = text.index(needle) + len(needle)
    line_start = text.rfind("\n", 0, index) + 1
    return types.Position(line=text.count("\n", 0, index), character=_utf16(text[line_start:index]))


async def _complete(
    client: LanguageClient, uri: str, at: types.Position, trigger: str | None = None
) -> types.CompletionList:
    context = types.CompletionContext(
        trigger_kind=types.CompletionTriggerKind.TriggerCharacter
        if trigger
        else types.CompletionTriggerKind.Invoked,
        trigger_character=trigger,
    )
    result = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(
                text_document=types.TextDocumentIdentifier(uri=uri), position=at, context=context
            )
        ),
        10,
    )
    assert isinstance(result, types.CompletionList)
    return result


async def _hover(client: LanguageClient, uri: str, at: types.Position) -> types.Hover | None:
    return await asyncio.wait_for(
        client.text_document_hover_async(
            types.HoverParams(text_document=types.TextDocumentIdentifier(uri=uri), position=at)
        ),
        10,
    )


TEXT = """/* ü😀 */ material A {
    w = texture("textures/")
    b = texture("textures/b")
    top = texture("")
    named = texture(uv: texcoord(), file: "textures/sub/")
    output { color = w * b * top * named }
}
"""


async def test_completion_lists_the_images_and_folders_of_the_typed_folder(
    client: LanguageClient,
) -> None:
    assert FOLDER is not None
    uri = (FOLDER / "paths.mat").as_uri()
    _open(client, uri, TEXT)
    at = _end_of(TEXT, 'w = texture("textures/')
    result = await _complete(client, uri, at, "/")
    # folders first, then files, by name; no hidden entries, nothing Pillow cannot open
    assert [i.label for i in result.items] == ["sub/", "a.png", "b.jpg", "broken.png", "Ünï.tga"]
    assert not result.is_incomplete
    folder, image = result.items[0], result.items[1]
    assert folder.kind == types.CompletionItemKind.Folder
    assert folder.command is not None and folder.command.command == "editor.action.triggerSuggest"
    assert image.kind == types.CompletionItemKind.File and image.command is None
    # each entry replaces the whole typed path, from just after the quote
    start = types.Position(line=1, character=len('    w = texture("'))
    for item in result.items:
        assert isinstance(item.text_edit, types.TextEdit)
        assert item.text_edit.range == types.Range(start=start, end=at)
        assert item.text_edit.new_text == "textures/" + item.label == item.filter_text


async def test_completion_narrows_to_the_typed_name_and_counts_utf16(
    client: LanguageClient,
) -> None:
    assert FOLDER is not None
    uri = (FOLDER / "paths.mat").as_uri()
    result = await _complete(client, uri, _end_of(TEXT, 'b = texture("textures/b'))
    assert [i.label for i in result.items] == ["b.jpg", "broken.png"]
    # the folder of the .mat file itself, between auto-closed quotes
    at = _end_of(TEXT, 'top = texture("')
    result = await _complete(client, uri, at, '"')
    assert [i.label for i in result.items] == ["many/", "textures/", "big.png", "cut.png"]
    edit = result.items[0].text_edit
    assert isinstance(edit, types.TextEdit) and edit.range.start == edit.range.end == at
    # a named `file:` argument after another one
    result = await _complete(client, uri, _end_of(TEXT, 'file: "textures/sub/'))
    assert not result.items  # an empty folder
    # on the first line, after an emoji (two UTF-16 units)
    line = '/* ü😀 */ k = texture("textures/a'
    text = line + '")\n'
    _open(client, (FOLDER / "utf16.mat").as_uri(), text)
    result = await _complete(client, (FOLDER / "utf16.mat").as_uri(), _end_of(text, line))
    assert [i.label for i in result.items] == ["a.png"]
    edit = result.items[0].text_edit
    assert isinstance(edit, types.TextEdit)
    assert edit.range.start.character == _utf16('/* ü😀 */ k = texture("') == 23


async def test_completion_caps_a_crowded_folder(client: LanguageClient) -> None:
    assert FOLDER is not None
    uri = (FOLDER / "many.mat").as_uri()
    text = 'material M { t = texture("many/") output { color = t } }\n'
    _open(client, uri, text)
    result = await _complete(client, uri, _end_of(text, 'texture("many/'))
    assert len(result.items) == 500 and result.is_incomplete  # typing more asks again
    assert result.items[0].label == "frame000.png" and result.items[-1].label == "frame499.png"
    narrowed = 'material M { t = texture("many/frame59") output { color = t } }\n'
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=2),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=narrowed)],
        )
    )
    result = await _complete(client, uri, _end_of(narrowed, "many/frame59"))
    assert [i.label for i in result.items] == [f"frame59{d}.png" for d in range(10)]
    assert not result.is_incomplete


async def test_no_paths_without_a_folder_or_outside_a_texture_string(
    client: LanguageClient,
) -> None:
    untitled = "untitled:Untitled-1"
    # not even relative to the server's working directory (the tests run where
    # examples/ is)
    text = 'material U {\n  t = texture("examples/")\n  // a comment /\n  x = 1 /\n}\n'
    _open(client, untitled, text)
    result = await _complete(client, untitled, _end_of(text, 'texture("examples/'), "/")
    assert not result.items
    # "/" typed in a comment or a division opens no list
    assert not (await _complete(client, untitled, _end_of(text, "comment /"), "/")).items
    assert not (await _complete(client, untitled, _end_of(text, "x = 1 /"), "/")).items
    # asked for in the division: the usual names
    labels = {i.label for i in (await _complete(client, untitled, _end_of(text, "x = 1 /"))).items}
    assert "texture" in labels


HOVER_TEXT = """material H {
    a = texture("textures/a.png")
    gone = texture("textures/gone.png")
    broken = texture("textures/broken.png")
    cut = texture(file: "cut.png")
    output { color = a * gone * broken * cut }
}
"""


async def test_hover_shows_the_image_size_mode_and_resolved_path(client: LanguageClient) -> None:
    assert FOLDER is not None
    uri = (FOLDER / "hover.mat").as_uri()
    _open(client, uri, HOVER_TEXT)
    info = await _hover(client, uri, _end_of(HOVER_TEXT, 'a = texture("text'))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    resolved = FOLDER / "textures" / "a.png"
    assert info.contents.value == (
        f"**a.png**: 3 × 2 pixels, RGBA (4 channels), PNG\n\n`{resolved}`"
    )
    assert info.range == types.Range(
        start=types.Position(line=1, character=16), end=types.Position(line=1, character=32)
    )  # the string, quotes included
    # on the node's name: its documentation, then the image
    info = await _hover(client, uri, _end_of(HOVER_TEXT, "a = tex"))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    assert info.contents.value.startswith("**texture**(file: path")
    assert "3 × 2 pixels" in info.contents.value
    # the header alone: a file cut after it still tells its size
    info = await _hover(client, uri, _end_of(HOVER_TEXT, 'file: "cu'))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    assert "640 × 480 pixels, RGB (3 channels)" in info.contents.value


async def test_hover_says_when_the_image_cannot_be_read(client: LanguageClient) -> None:
    assert FOLDER is not None
    uri = (FOLDER / "hover.mat").as_uri()
    info = await _hover(client, uri, _end_of(HOVER_TEXT, 'gone = texture("t'))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    assert info.contents.value == (
        f"**gone.png** does not exist\n\n`{FOLDER / 'textures' / 'gone.png'}`"
    )
    info = await _hover(client, uri, _end_of(HOVER_TEXT, 'broken = texture("t'))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    assert info.contents.value.startswith("**broken.png** is not an image Pillow can read")
    untitled = "untitled:Untitled-2"
    _open(client, untitled, HOVER_TEXT)
    info = await _hover(client, untitled, _end_of(HOVER_TEXT, 'a = texture("t'))
    assert info is not None and isinstance(info.contents, types.MarkupContent)
    assert "not saved" in info.contents.value
