"""Reusing a finished analysis is exact (matc_lsp.background, matc_lsp.incremental):
after any sequence of edits (characters and lines inserted, deleted or
replaced, syntax broken and fixed, bindings renamed, imports added and
removed, comments and documentation changed), wherever the server answers
from a finished analysis and calls the answer exact, its diagnostics, hovers
and completions are a fresh full analysis's."""

from __future__ import annotations

import re

from conftest import EXAMPLES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lsp_text import position
from lsprotocol import types

from matc.syntax.source import Source
from matc_lsp import features
from matc_lsp.background import Finished, diagnostics_of, plan, view_of
from matc_lsp.incremental import Edit, edit_between, edited, same_meaning

PATH = str(EXAMPLES / "incremental_property.mat")
URI = (EXAMPLES / "incremental_property.mat").as_uri()

START = """// a material for random edits
import "std/color.mat"

/// Doubles a value.
node twice(x: any) -> any {
    return x * 2
}

material A {
    shading blinn_phong
    param tint: vec3 = vec3(1, 0.5, 0.25)
    /* a block
       comment */
    wood = texture("textures/wood.png")
    red = wood.rgb * tint   // trailing
    spare = twice(red.r)
    gloss = 0.5
    output { color = red  specular = gloss }
}
"""

NAMES = ("wood", "red", "spare", "gloss", "tint", "twice")
PIECES = (
    " ",
    "\n",
    "  ",
    "// c",
    "/// d",
    "/*",
    "*/",
    "x",
    "1",
    ".",
    "=",
    "(",
    ")",
    "{",
    "}",
    '"',
    "#",
    "+",
    "wood",
    "red2",
    "vec3(1, 2, 3)",
    "\r\n",
    "é",
)
LINES = (
    "    // a new comment",
    "",
    "    extra = red * 2",
    'import "std/noise.mat"',
    "    broken = = 1",
    "/// documentation",
    "material B { output { color = 1 } }",
)


@st.composite
def edit(draw: st.DrawFn, text: str) -> str:
    kind = draw(st.sampled_from(("insert", "delete", "replace", "line", "drop line", "rename")))
    at = draw(st.integers(0, len(text)))
    if kind == "insert":
        return text[:at] + draw(st.sampled_from(PIECES)) + text[at:]
    if kind == "delete":
        return text[:at] + text[at + draw(st.integers(1, 6)) :]
    if kind == "replace":
        return text[:at] + draw(st.sampled_from(PIECES)) + text[at + draw(st.integers(1, 4)) :]
    lines = text.split("\n")
    index = draw(st.integers(0, len(lines)))
    if kind == "line":
        return "\n".join([*lines[:index], draw(st.sampled_from(LINES)), *lines[index:]])
    if kind == "drop line":
        return "\n".join(lines[:index] + lines[index + 1 :])
    old, new = draw(st.sampled_from(NAMES)), draw(st.sampled_from(("bark", "red", "g2")))
    return re.sub(rf"\b{old}\b", new, text)


def _fresh(text: str) -> Finished:
    return Finished(1, features.analysis_of(PATH, text))


def _positions(text: str) -> list[int]:
    """A spread of offsets: each word's first and middle characters, and the ends."""
    out = {0, len(text)}
    for match in re.finditer(r"[\w.\"/]+", text):
        out |= {match.start(), (match.start() + match.end()) // 2, match.end()}
    return sorted(out)


def _same_answers(base: Finished, text: str) -> int:
    """Compare every exact answer of `base` for `text` with a fresh analysis's;
    returns how many were compared."""
    source = Source(PATH, text)
    view = view_of(base, source)
    if not view.exact:
        return 0
    fresh = _fresh(text)
    assert diagnostics_of(base, view, URI) == fresh.published(URI)
    compared = 1
    for offset in _positions(text):
        at = position(text, offset)
        found = plan(view, source, at)
        assert found is not None  # a finished analysis always answers at once
        if not found.exact:
            continue
        move = found.translation
        hover = features.hover(found.analysis, found.position, URI)
        assert (move.hover(hover) if move else hover) == features.hover(fresh.analysis, at, URI)
        if offset % 3 == 0:
            listed = features.completion(found.analysis, found.position, URI)
            expected = features.completion(fresh.analysis, at, URI)
            assert (move.completion(listed) if move else listed) == expected
        compared += 1
    return compared


@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(st.data())
def test_reused_answers_are_a_full_analysis(data: st.DataObject) -> None:
    text = START
    base = _fresh(text)
    for _ in range(data.draw(st.integers(1, 6))):
        text = data.draw(edit(text))
        _same_answers(base, text)
        if data.draw(st.booleans()):  # the worker finished the new text meanwhile
            base = _fresh(text)


def test_comment_and_space_edits_keep_the_meaning() -> None:
    """The claims the property relies on, on purpose: whitespace and plain
    comments keep the meaning; a token, a doc comment or a block comment does not."""
    kept = [
        START.replace("// trailing", "// longer trailing text"),
        START.replace("    gloss = 0.5", "\n\n    gloss  =  0.5"),
        START.replace("// a material", "// the material"),
    ]
    changed = [
        START.replace("0.5\n", "0.6\n"),
        START.replace("/// Doubles", "/// Triples"),
        START.replace("comment */", "comment */ x = 1"),
        START.replace("red = wood", "red = wod"),
    ]
    for text in kept:
        assert same_meaning(START, text, edit_between(START, text)), text
        assert _same_answers(_fresh(START), text) > 10
    for text in changed:
        assert not same_meaning(START, text, edit_between(START, text)), text


def test_the_edit_is_the_one_region_that_differs() -> None:
    assert edit_between("abcdef", "abXYef") == Edit(2, 4, 4)
    assert edit_between("aaa", "aaaa") == Edit(3, 3, 4)
    assert edit_between("abc", "abc") == Edit(3, 3, 3)
    assert edit_between("", "xy") == Edit(0, 0, 2)
    move = Edit(2, 4, 7)  # "cd" became five characters
    assert (move.start_to_new(1), move.start_to_new(4), move.end_to_new(2)) == (1, 7, 2)
    assert (move.to_old(1), move.to_old(3), move.to_old(7), move.to_old(8)) == (1, None, None, 5)


@given(st.text(alphabet="output{} \n\tx", max_size=40))
def test_inside_output_is_the_pattern_it_replaces(before: str) -> None:
    """features._inside_output looks back from the cursor; the regex searched all."""
    pattern = re.compile(r"output\s*\{[^}]*$")
    assert features._inside_output(before) == bool(pattern.search(before))


@given(st.text(alphabet="shadingblendparm: {\n\r\tx1", max_size=40))
def test_the_last_line_is_all_the_setting_patterns_read(before: str) -> None:
    from matc_lsp import keywords

    for pattern in (keywords._SETTING, keywords._PARAM_TYPE, keywords._STATEMENT_START):
        whole, line = pattern.search(before), pattern.search(keywords.last_line(before))
        assert bool(whole) == bool(line)
        assert (whole.groups() if whole else None) == (line.groups() if line else None)


def test_a_long_scope_lists_the_names_typed() -> None:
    """Past MAX_NAMES names in scope, completion lists those beginning with the
    word typed (at most MAX_NAMES) and says the list is incomplete."""
    count = features.MAX_NAMES + 50
    lines = [f"    n{i} = {i}" for i in range(count)] + ["    other = 1"]
    text = "material A {\n" + "\n".join(lines) + "\n    output { color = n1 }\n}\n"
    analysis = _fresh(text).analysis
    at = position(text, text.index("color = n1") + len("color = n1"))
    found = features.completion(analysis, at, URI)
    names = [i.label for i in found.items if i.kind == types.CompletionItemKind.Variable]
    assert found.is_incomplete and names == sorted(n for n in names if n.startswith("n1"))
    assert len(names) == sum(1 for i in range(count) if str(i).startswith("1"))
    short = _fresh(START).analysis
    listed = features.completion(short, position(START, START.index("gloss }")), URI)
    assert not listed.is_incomplete
    assert {"wood", "red", "spare", "gloss", "tint"} <= {i.label for i in listed.items}


@given(st.data())
def test_an_edited_line_table_is_a_fresh_one(data: st.DataObject) -> None:
    """matc_lsp.incremental.edited moves the old line table; splitting the new
    text gives the same (a "\\r" anywhere: split anew)."""
    old = data.draw(st.text(alphabet="ab\n\r", max_size=30))
    start = data.draw(st.integers(0, len(old)))
    end = data.draw(st.integers(start, len(old)))
    piece = data.draw(st.text(alphabet="xy\n\r", max_size=6))
    new = old[:start] + piece + old[end:]
    moved = edited(Source("a.mat", old), new, Edit(start, end, start + len(piece)))
    assert moved.text == new
    assert moved.line_starts() == Source("a.mat", new).line_starts()
