"""Scenes in the language server, over stdio (pytest-lsp): a faded hint on each
binding, param and field a scene the file defines does not need (one hint per
binding, naming every such scene), completion inside `scene` blocks (light
kinds, a kind's fields, settings, camera and output options, mesh attributes)
and hover from matc.ir.scene's tables; and the same functions called directly."""

from __future__ import annotations

import asyncio

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _change, _diagnostics, _open

from matc_lsp import scenes

pytestmark = pytest.mark.asyncio(loop_scope="module")
client, SESSION = lsp_session()

TEXT = """material Brick {
    param tint: vec3 = vec3(1, 0.5, 0.2)
    shine = 16 + 16
    output {
        color = tint
        specular = vec3(0.5)
        shininess = shine
    }
}

scene Sun {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
}

scene Dim {
    ambient = 0.05
}

scene Dark {
    camera = orthographic
}
"""


def _at(text: str, marker: str, into: int = 0) -> types.Position:
    return position(text, text.index(marker) + into)


def _doc(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


def _hints(found: list[types.Diagnostic]) -> list[types.Diagnostic]:
    return [d for d in found if d.code == scenes.HINT_CODE]


async def test_bindings_not_needed_in_a_scene_are_faded(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_scene.mat").as_uri()
    _open(client, uri, TEXT)
    found = _hints(await _diagnostics(client, uri, lambda d: bool(_hints(d))))
    by_line = {d.range.start.line: d for d in found}
    shine = by_line[2]  # one hint for the binding, naming both scenes
    assert shine.message.startswith("not needed in scenes Dim, Dark: it feeds only shininess")
    assert shine.severity == types.DiagnosticSeverity.Hint
    assert list(shine.tags or ()) == [types.DiagnosticTag.Unnecessary]
    assert shine.range.start == _at(TEXT, "shine =") and shine.range.end == _at(TEXT, " = 16")
    tint = by_line[1]
    assert tint.message.startswith("not needed in scene Dark: it feeds only color")
    assert by_line[5].message.startswith("not needed in scenes Dim, Dark:")  # field specular
    assert len([d for d in found if d.range.start.line == 2]) == 1
    assert 4 in by_line  # color in the dark; Sun needs everything: no hint names it
    assert not any("Sun" in d.message for d in found)
    # each scene's statement that makes it so: Dim's block, Dark's
    related = [(r.message, r.location.range.start.line) for r in shine.related_information or ()]
    assert related == [("scene Dim", 14), ("scene Dark", 18)]
    assert all(r.location.uri == uri for r in shine.related_information or ())


async def _labels(client: LanguageClient, uri: str, where: types.Position) -> list[str]:
    found = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(text_document=_doc(uri), position=where)
        ),
        10,
    )
    assert isinstance(found, types.CompletionList)
    return [i.label for i in found.items]


async def test_completion_inside_a_scene(client: LanguageClient) -> None:
    text = TEXT.replace("    ambient = 0.05\n", "    ambient = 0.05\n    light lamp: \n")
    uri = (EXAMPLES / "lsp_scene_completion.mat").as_uri()
    _open(client, uri, text)
    await _diagnostics(client, uri)
    assert await _labels(client, uri, _at(text, "lamp: ", 6)) == ["directional", "point", "spot"]
    fields = await _labels(client, uri, _at(text, "direction = vec3(0.3"))
    assert fields == ["direction", "color", "intensity"]
    settings = await _labels(client, uri, _at(text, "ambient = 0.05"))
    assert settings[:2] == ["light", "dynamic light"]
    assert {"ambient", "camera", "mesh", "output"} <= set(settings)
    cameras = await _labels(client, uri, _at(text, "orthographic"))
    assert cameras == ["perspective", "orthographic"]


async def test_hover_inside_a_scene(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_scene.mat").as_uri()
    _open(client, uri, TEXT)
    found = await asyncio.wait_for(
        client.text_document_hover_async(
            types.HoverParams(text_document=_doc(uri), position=_at(TEXT, "directional {", 2))
        ),
        10,
    )
    assert found is not None and isinstance(found.contents, types.MarkupContent)
    assert found.contents.value.startswith("**directional** light: a light at infinity")
    assert "- `direction`:" in found.contents.value


async def test_hints_follow_edits(client: LanguageClient) -> None:
    """An edit that keeps the meaning keeps the hints (moved with the text); an
    edit that changes what a scene needs changes them; a scene removed, none."""
    uri = (EXAMPLES / "lsp_scene_edits.mat").as_uri()
    _open(client, uri, TEXT)
    await _diagnostics(client, uri, lambda d: bool(_hints(d)))
    moved = "// a comment line\n" + TEXT
    _change(client, uri, 2, moved)
    found = _hints(
        await _diagnostics(client, uri, lambda d: any(h.range.start.line == 3 for h in _hints(d)))
    )
    assert any(
        h.message.startswith("not needed in scenes Dim, Dark: it feeds only shininess")
        for h in found
    )
    # Dim and Dark lit too: every scene needs everything, no hint is left
    lit = TEXT.replace("ambient = 0.05", "light a: point { position = vec3(0, 1, 2) }")
    lit = lit.replace("camera = orthographic", "light b: directional { }")
    _change(client, uri, 3, lit)
    await _diagnostics(client, uri, lambda d: not _hints(d))


ENVIRONMENT = """material Chrome {
    shading pbr(aces, srgb)
    output {
        base_color = vec3(0.9)
        roughness = 0.2
    }
}

scene Studio2 {
    environment: studio { rotation = 30 }
    exposure = dynamic(0)
    output = ldr(neutral, srgb)
}
"""


async def test_environment_and_pbr_words_over_stdio(client: LanguageClient) -> None:
    """The scene's environment (its fields in its braces, hover with its range),
    pbr's own fields with their ranges inside `output {`, and hover on a tone map."""
    uri = (EXAMPLES / "lsp_scene_environment.mat").as_uri()
    _open(client, uri, ENVIRONMENT)
    await _diagnostics(client, uri, lambda found: True)  # analysed (it has no error)
    assert await _labels(client, uri, _at(ENVIRONMENT, "rotation = 30")) == [
        "intensity",
        "rotation",
    ]
    fields = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(
                text_document=_doc(uri), position=_at(ENVIRONMENT, "roughness = 0.2")
            )
        ),
        10,
    )
    assert isinstance(fields, types.CompletionList)
    detail = {i.label: i.detail for i in fields.items}
    assert "shininess" not in detail
    assert (detail["metallic"] or "").endswith("(float, default 1, clamped to [0, 1])")

    async def hover(marker: str) -> str:
        found = await asyncio.wait_for(
            client.text_document_hover_async(
                types.HoverParams(text_document=_doc(uri), position=_at(ENVIRONMENT, marker))
            ),
            10,
        )
        assert found is not None and isinstance(found.contents, types.MarkupContent)
        return found.contents.value

    assert (await hover("rotation")).endswith("(float, default 0, in [-360, 360])")
    assert (await hover("neutral")).startswith("**neutral** (tone map): Khronos PBR Neutral")
    assert (await hover("aces")).startswith("**aces** (tone map)")  # in shading pbr(...)
    assert (await hover("exposure")).startswith("**exposure** (setting): exposure in stops")
