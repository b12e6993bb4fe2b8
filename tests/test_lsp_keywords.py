"""Completion of the language's own words, over stdio: `material` at the top
level; `shading`, `blend`, `param`, `output` where a statement begins inside a
material; the values after `shading` and `blend`; a param's types; and the
named arguments of the call around the cursor."""

from __future__ import annotations

import asyncio

import pytest
from conftest import EXAMPLES
from lsp_text import lsp_session, position
from lsprotocol import types
from pytest_lsp import LanguageClient
from test_lsp import _open

from matc.driver import analyse
from matc.syntax.source import Source

pytestmark = pytest.mark.asyncio(loop_scope="module")
client, SESSION = lsp_session({"debounce_ms": 0})
_serial = iter(range(1_000_000))


async def _complete(client: LanguageClient, text: str, at: int) -> list[types.CompletionItem]:
    uri = (EXAMPLES / f"lsp_keywords_{next(_serial)}.mat").as_uri()
    _open(client, uri, text)
    found = await asyncio.wait_for(
        client.text_document_completion_async(
            types.CompletionParams(
                text_document=types.TextDocumentIdentifier(uri=uri), position=position(text, at)
            )
        ),
        10,
    )
    assert isinstance(found, types.CompletionList)
    return found.items


def _labels(items: list[types.CompletionItem], kind: types.CompletionItemKind) -> list[str]:
    return [i.label for i in items if i.kind == kind]


KEYWORD = types.CompletionItemKind.Keyword
BODY = "material A {\n    w = 0.5\n    \n    output { color = w }\n}\n"


async def test_material_at_the_top_level(client: LanguageClient) -> None:
    text = "// a new file\n"
    items = await _complete(client, text, len(text))
    assert _labels(items, KEYWORD) == ["material", "node", "scene", "import"]
    (material,) = [i for i in items if i.label == "material"]
    assert material.insert_text_format == types.InsertTextFormat.Snippet
    written = material.insert_text.replace("${1:Name}", "Name").replace("$0", "0.5")  # type: ignore[union-attr]
    assert not analyse(Source("a.mat", text + written)).has_errors


async def test_statement_keywords_inside_a_material(client: LanguageClient) -> None:
    at = BODY.index("\n    \n") + 5
    items = await _complete(client, BODY, at)
    assert _labels(items, KEYWORD) == ["shading", "blend", "param", "output"]
    assert "w" in [i.label for i in items]  # bindings, nodes and the rest still come
    # not after `x = `, not inside an output block, not inside a call
    for text, where in (
        (BODY, BODY.index("0.5")),
        (BODY, BODY.index("color") + 2),
        ("material A {\n    x = lerp(\n        \n}\n", 33),
    ):
        assert _labels(await _complete(client, text, where), KEYWORD) == [], text[:where]


@pytest.mark.parametrize(
    ("line", "expected"),
    [
        ("shading ", ["blinn_phong", "unlit", "pbr"]),
        ("shading un", ["blinn_phong", "unlit", "pbr"]),
        ("blend ", ["opaque", "masked", "translucent"]),
        ("param tint: ", ["float", "vec2", "vec3", "vec4"]),
        ("param tint:v", ["float", "vec2", "vec3", "vec4"]),
    ],
)
async def test_setting_values(client: LanguageClient, line: str, expected: list[str]) -> None:
    text = f"material A {{\n    {line}\n    output {{ color = 0.5 }}\n}}\n"
    items = await _complete(client, text, text.index(line) + len(line))
    assert [i.label for i in items] == expected  # only what fits there


async def test_masked_takes_its_cutoff(client: LanguageClient) -> None:
    text = "material A {\n    blend \n    output { alpha = 0.5 }\n}\n"
    at = text.index("blend ") + len("blend ")
    (masked,) = [i for i in await _complete(client, text, at) if i.label == "masked"]
    assert masked.insert_text == "masked(${1:0.5})"
    written = text[:at] + "masked(0.5)" + text[at:]
    assert not analyse(Source("a.mat", written)).has_errors


async def test_named_arguments_of_the_call_come_first(client: LanguageClient) -> None:
    text = "material A {\n    w = lerp(x: 0.2, \n    output { color = w }\n}\n"
    at = text.index("0.2, ") + len("0.2, ")
    items = await _complete(client, text, at)
    named = [i for i in items if i.kind == types.CompletionItemKind.Property]
    assert [i.label for i in named] == ["y:", "t:"]  # x is written already
    assert named[0].insert_text == "y: "
    assert sorted(items, key=lambda i: i.sort_text or i.label)[0].label == "y:"
    assert "power" in [i.label for i in items]  # a value may go there too


async def test_the_keywords_offered_are_the_grammars() -> None:
    """Completion offers the grammar's keywords (through the lexer), no list of its own."""
    from matc.syntax.lexer import keywords
    from matc_lsp.keywords import _ITEM_WORDS, _NODE_WORDS, _material_keywords

    assert {*_material_keywords(), *_ITEM_WORDS, *_NODE_WORDS} == keywords()
    assert frozenset({"material", "node", "scene", "import"}) == _ITEM_WORDS
    assert frozenset({"return"}) == _NODE_WORDS
