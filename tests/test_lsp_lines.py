"""Lines as LSP counts them: a line ends at "\\n", "\\r\\n" or a lone "\\r", and at
nothing else ("\\x0b", "\\x0c", "\\x1c"-"\\x1e", "\\x85", "\\u2028", "\\u2029" are
characters of their line, though Python's str.splitlines breaks at them). The
compiler (`matc check`'s file:line:col) and the server agree on that, end to end
over stdio (pytest-lsp): diagnostics, hover, completion, rename and incremental
changes on files with lone "\\r" line ends and those other characters."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import EXAMPLES
from lsp_text import apply_edits, editor_capabilities, line_starts, lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _diagnostics, _open

from matc.diagnostics import render_text
from matc.driver import analyse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

on_the_server = pytest.mark.asyncio(loop_scope="module")
NOT_LINE_BREAKS = "\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"


# A client that would rather count in UTF-8 (as Neovim's list begins): the
# server's positions are UTF-16 only, so it must not accept that.
client, SESSION = lsp_session(
    {"debounce_ms": 0},
    editor_capabilities(
        types.GeneralClientCapabilities(
            position_encodings=[types.PositionEncodingKind.Utf8, types.PositionEncodingKind.Utf16]
        )
    ),
)


def _at(text: str, needle: str, after: int = 0) -> types.Position:
    return position(text, text.index(needle) + after)


# ---------------------------------------------------------------------------
# The compiler


def test_the_compiler_ends_lines_where_lsp_does() -> None:
    text = "a\rb\r\nc\nd" + NOT_LINE_BREAKS + "e\r"
    source = Source("x.mat", text)
    assert source.line_starts() == line_starts(text)
    assert [source.line_text(n) for n in range(1, 6)] == [
        "a",
        "b",
        "c",
        "d" + NOT_LINE_BREAKS + "e",
        "",
    ]
    assert source.line_col(text.index("e")) == (4, 10)


CR_TEXT = (
    "// ünïcode\rmaterial A {\r  wood = 0.5 // one\r  red = wood * wod\r"
    "  output { color = red }\r}\r"
)


def test_matc_check_names_the_line_an_editor_shows(tmp_path: Path) -> None:
    path = tmp_path / "cr.mat"
    path.write_bytes(CR_TEXT.encode("utf-8"))
    done = subprocess.run(
        [sys.executable, "-m", "matc", "check", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert f"{path}:4:16: error[E012]: unknown name 'wod'" in done.stdout + done.stderr
    # a line comment ends at the lone "\r": the material after it is code
    analysis = analyse(Source(str(path), CR_TEXT))
    assert [d.code for d in analysis.diagnostics] == ["E012"]
    shown = render_text(analysis.source, analysis.diagnostics[0])
    assert "   4 |   red = wood * wod\n" in shown


def test_format_reads_lone_cr_lines_as_lines() -> None:
    """Comments stay on their lines and blank lines are kept, as with "\n"."""
    text = "material A {\r  x = 1 /* one\r  two */\r  // about y\r\r  y = x // trailing\r"
    text += "  output { color = y }\r}\r"
    unix = text.replace("\r", "\n")
    formatted = format_file(analyse(Source("a.mat", text)).tree, text)
    assert formatted == format_file(analyse(Source("a.mat", unix)).tree, unix)
    assert "    y = x  // trailing\n" in formatted and "\r" not in formatted


# ---------------------------------------------------------------------------
# The server


@on_the_server
async def test_positions_are_utf16_whatever_the_client_prefers(client: LanguageClient) -> None:
    assert SESSION.capabilities is not None
    assert SESSION.capabilities.position_encoding in (None, types.PositionEncodingKind.Utf16)


@on_the_server
async def test_lone_cr_diagnostics_hover_completion_and_rename(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_lines_cr.mat").as_uri()
    _open(client, uri, CR_TEXT)
    doc = types.TextDocumentIdentifier(uri=uri)
    found = await _diagnostics(client, uri)
    assert [(d.code, d.range.start, d.range.end) for d in found] == [
        ("E012", types.Position(line=3, character=15), types.Position(line=3, character=18))
    ]
    hover = await asyncio.wait_for(
        client.text_document_hover_async(
            types.HoverParams(text_document=doc, position=_at(CR_TEXT, "wood *", 1))
        ),
        10,
    )
    assert hover is not None and isinstance(hover.contents, types.MarkupContent)
    assert "**wood**: float" in hover.contents.value
    assert hover.range == types.Range(
        start=types.Position(line=3, character=8), end=types.Position(line=3, character=12)
    )
    items = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(text_document=doc, position=_at(CR_TEXT, "color"))
        ),
        10,
    )
    assert isinstance(items, types.CompletionList)
    assert "shininess" in {i.label for i in items.items}  # in `output {`
    edit = await asyncio.wait_for(
        client.text_document_rename_async(
            types.RenameParams(text_document=doc, position=_at(CR_TEXT, "wood"), new_name="oak")
        ),
        10,
    )
    assert edit is not None and edit.changes is not None
    assert apply_edits(CR_TEXT, edit.changes[uri]) == CR_TEXT.replace("wood", "oak")


@on_the_server
async def test_incremental_changes_after_characters_that_are_not_line_breaks(
    client: LanguageClient,
) -> None:
    uri = (EXAMPLES / "lsp_lines_other.mat").as_uri()
    text = f"// {NOT_LINE_BREAKS} ünïcode\r\nmaterial B {{ /* {NOT_LINE_BREAKS} */ k = 1\r\n"
    text += "  output { color = k }\r}\n"
    _open(client, uri, text)
    assert list(await _diagnostics(client, uri, lambda found: True)) == []
    # Rename k on line 1 after the characters pygls's splitlines would break at;
    # then a typo on the last line, and a character past a line's end (its end).
    changes = [
        (_at(text, "k = 1"), _at(text, "k = 1", 1), "gain"),
        (_at(text, "color = k", 8), _at(text, "color = k", 9), "gian"),
        (types.Position(line=0, character=999), types.Position(line=0, character=1000), " x"),
    ]
    for version, (start, end, new) in enumerate(changes, start=2):
        text = apply_edits(text, [types.TextEdit(types.Range(start=start, end=end), new)])
        client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[
                    types.TextDocumentContentChangePartial(
                        range=types.Range(start=start, end=end), text=new
                    )
                ],
            )
        )
    assert text.startswith(f"// {NOT_LINE_BREAKS} ünïcode x\r\n")
    found = await _diagnostics(client, uri, lambda ds: any("'gian'" in d.message for d in ds))
    typo = next(d for d in found if d.code == "E012")
    assert typo.range.start == _at(text, "gian")
    edits = await asyncio.wait_for(
        client.text_document_formatting_async(
            types.DocumentFormattingParams(
                text_document=types.TextDocumentIdentifier(uri=uri),
                options=types.FormattingOptions(tab_size=4, insert_spaces=True),
            )
        ),
        10,
    )
    assert edits is not None and len(edits) == 1  # the server holds the editor's text
    assert edits[0].new_text == format_file(analyse(Source("b.mat", text)).tree, text)
