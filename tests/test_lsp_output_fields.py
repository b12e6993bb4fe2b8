"""Code actions that bind output fields, end to end over stdio (pytest-lsp): the
quick fix that outputs an unused binding or param (W001/W002) as a field, and
the refactors that add each unbound field of the shading model with its
default. Every edit is applied and the result must pass `matc check`
(matc.driver.analyse: no errors), laid out as `matc fmt` lays it out."""

from __future__ import annotations

import asyncio

import pytest
from conftest import EXAMPLES
from lsp_text import apply_edits, lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _diagnostics, _open

from matc.driver import analyse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

pytestmark = pytest.mark.asyncio(loop_scope="module")


client, SESSION = lsp_session({"debounce_ms": 0})


async def _actions(
    client: LanguageClient, uri: str, at: types.Position, only: list[str] | None = None
) -> dict[str, types.CodeAction]:
    found = await asyncio.wait_for(
        client.text_document_code_action_async(
            types.CodeActionParams(
                text_document=types.TextDocumentIdentifier(uri=uri),
                range=types.Range(start=at, end=at),
                context=types.CodeActionContext(diagnostics=[], only=only),
            )
        ),
        10,
    )
    return {a.title: a for a in found or [] if isinstance(a, types.CodeAction)}


def _checked(uri: str, text: str, action: types.CodeAction) -> str:
    """The text after `action`, which `matc check` accepts."""
    assert action.edit is not None and action.edit.changes is not None
    edited = apply_edits(text, action.edit.changes[uri])
    analysis = analyse(Source(str(EXAMPLES / "lsp_fields.mat"), edited))
    assert not analysis.has_errors, [d.message for d in analysis.diagnostics]
    return edited


FORMATTED = """// ünïcode 😀 comment
material Wood {
    wood = texture("textures/wood.png")

    output {
        color = wood  // the grain
    }
}
"""


async def test_code_action_kinds_are_advertised(client: LanguageClient) -> None:
    assert SESSION.capabilities is not None
    provider = SESSION.capabilities.code_action_provider
    assert isinstance(provider, types.CodeActionOptions)
    assert set(provider.code_action_kinds or ()) == {
        types.CodeActionKind.QuickFix,
        types.CodeActionKind.Refactor,
    }


async def test_add_each_unbound_field_inside_the_output_block(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_fields_formatted.mat").as_uri()
    _open(client, uri, FORMATTED)
    actions = await _actions(client, uri, position(FORMATTED, FORMATTED.index("color")))
    assert list(actions) == [
        "Add output field specular",
        "Add output field shininess",
        "Add output field normal",
        "Add output field alpha",
    ]  # blinn_phong's fields but the bound `color`, in the table's order
    for action in actions.values():
        assert action.kind == types.CodeActionKind.Refactor and not action.is_preferred
    edited = _checked(uri, FORMATTED, actions["Add output field normal"])
    assert edited == FORMATTED.replace(
        "  // the grain\n", "  // the grain\n        normal = vec3(0.5, 0.5, 1)\n"
    )
    assert format_file(analyse(Source("f.mat", edited)).tree, edited) == edited
    for action in actions.values():  # every default compiles
        _checked(uri, FORMATTED, action)
    # outside the block (on the binding), nothing to add
    assert await _actions(client, uri, position(FORMATTED, FORMATTED.index("wood ="))) == {}


async def test_the_shading_model_decides_the_fields(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_fields_unlit.mat").as_uri()
    text = "material U {\n    shading unlit\n    output {}\n}\n"
    _open(client, uri, text)
    actions = await _actions(client, uri, position(text, text.index("{}") + 1))
    assert list(actions) == ["Add output field color", "Add output field alpha"]
    edited = _checked(uri, text, actions["Add output field color"])
    assert (
        edited
        == "material U {\n    shading unlit\n    output {\n        color = vec3(0.8)\n    }\n}\n"
    )


async def test_output_an_unused_binding_adds_the_block(client: LanguageClient) -> None:
    uri = (EXAMPLES / "lsp_fields_none.mat").as_uri()
    text = "material N {\n    param gain: float = 2\n    wood = vec3(0.5)\n}\n"
    _open(client, uri, text)
    await _diagnostics(client, uri, lambda ds: {d.code for d in ds} == {"W001", "W002"})
    actions = await _actions(client, uri, position(text, text.index("wood")))
    fixes = {t: a for t, a in actions.items() if a.kind == types.CodeActionKind.QuickFix}
    assert list(fixes) == [
        "Remove the unused binding",
        "Output 'wood' as color",
        "Output 'wood' as specular",
        "Output 'wood' as normal",
    ]  # a vec3 does not fit shininess or alpha
    fix = fixes["Output 'wood' as color"]
    assert fix.diagnostics and fix.diagnostics[0].code == "W001"
    edited = _checked(uri, text, fix)
    assert edited == (
        "material N {\n    param gain: float = 2\n    wood = vec3(0.5)\n"
        "    output {\n        color = wood\n    }\n}\n"
    )
    assert analyse(Source("n.mat", edited)).diagnostics[0].code == "W002"  # only gain is unused
    # the param (W002): a float fits every field
    actions = await _actions(
        client, uri, position(text, text.index("gain")), [types.CodeActionKind.QuickFix]
    )
    assert "Output 'gain' as alpha" in actions
    assert all(a.kind == types.CodeActionKind.QuickFix for a in actions.values())  # `only`
    # no output block: the refactors add it, anywhere in the material
    actions = await _actions(
        client, uri, position(text, text.index("wood")), [types.CodeActionKind.Refactor]
    )
    assert list(actions)[0] == "Add output field color" and len(actions) == 5
    _checked(uri, text, actions["Add output field shininess"])


async def test_one_line_blocks_and_other_layouts(client: LanguageClient) -> None:
    cases = [
        # a one-line block on its own line opens up, the formatter's way
        (
            "material A {\n  x = 0.5\n  output { color = x }\n}\n",
            "Add output field alpha",
            "material A {\n  x = 0.5\n  output {\n      color = x\n      alpha = 1\n  }\n}\n",
        ),
        # a material on one line stays on one line
        (
            "material B { x = 0.5 output { color = x } }\n",
            "Add output field alpha",
            "material B { x = 0.5 output { color = x alpha = 1 } }\n",
        ),
        (
            "material C { x = 0.5 }\n",
            "Output 'x' as color",
            "material C { x = 0.5 output { color = x } }\n",
        ),
        # a brace after the last field moves to its own line
        (
            "material D {\n    x = 0.5\n    output {\n        color = x }\n}\n",
            "Add output field alpha",
            "material D {\n    x = 0.5\n    output {\n        color = x\n"
            "        alpha = 1\n    }\n}\n",
        ),
        # Windows line ends stay Windows line ends
        (
            "material E {\r\n    x = 0.5\r\n}\r\n",
            "Output 'x' as color",
            "material E {\r\n    x = 0.5\r\n    output {\r\n        color = x\r\n    }\r\n}\r\n",
        ),
    ]
    for index, (text, title, expected) in enumerate(cases):
        uri = (EXAMPLES / f"lsp_fields_layout_{index}.mat").as_uri()
        _open(client, uri, text)
        await _diagnostics(client, uri, lambda found: True)
        at = position(text, text.index("x ="))
        actions = await _actions(client, uri, at if "Output" in title else _end_of_x(text))
        assert title in actions, (text, list(actions))
        assert _checked(uri, text, actions[title]) == expected


def _end_of_x(text: str) -> types.Position:
    """Inside the output block: on the `x` that `color` is bound to."""
    return position(text, text.index("color = x") + len("color = "))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # alone on its line, with its trailing comment: the whole line goes
        (
            "material A {\n    x = 1  // note\n    output { color = 0.5 }\n}\n",
            "material A {\n    output { color = 0.5 }\n}\n",
        ),
        # sharing its line with the material: only the statement goes
        ("material A { x = 1 }\n", "material A { }\n"),
        ("material A {\r    x = 1\r    output { color = 0.5 }\r}\r", None),  # lone \r lines
    ],
    ids=["own-line", "shared-line", "lone-cr"],
)
async def test_removing_an_unused_binding_keeps_its_neighbours(
    client: LanguageClient, text: str, expected: str | None
) -> None:
    uri = (EXAMPLES / "lsp_fields_remove.mat").as_uri()
    _open(client, uri, text)
    await _diagnostics(client, uri, lambda ds: "W001" in {d.code for d in ds})
    at = position(text, text.index("x = 1"))
    remove = (await _actions(client, uri, at))["Remove the unused binding"]
    assert remove.edit is not None and remove.edit.changes is not None
    (edit,) = remove.edit.changes[uri]
    if expected is None:  # positions count lines at a lone \r too
        assert (edit.range.start.line, edit.range.start.character) == (1, 0)
        assert (edit.range.end.line, edit.range.end.character) == (2, 0)
        return
    assert apply_edits(text, [edit]) == expected
    assert not analyse(Source("a.mat", expected)).has_errors
