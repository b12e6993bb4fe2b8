"""The Namer's spelling rules (matc.backends.names), against the rules as its
docstring states them, on names drawn from an alphabet of the awkward cases."""

from __future__ import annotations

import re

from hypothesis import given
from hypothesis import strategies as st

from matc.backends.names import MAX_NAME_LENGTH, Namer

RESERVED = frozenset({"float", "main", "texture"})
PREFIXES = ("gl_", "matc_")


def spelled(wanted: str) -> str:
    """The rules, one after another: every character outside [A-Za-z0-9_] is
    `_`, the empty name is `value`, runs of `_` are one, a leading digit gets
    an `n`, a reserved prefix an `m_`, a reserved word a trailing `_`."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", wanted) or "value"
    name = re.sub(r"__+", "_", name)
    if name[0].isdigit():
        name = "n" + name
    if name.startswith(PREFIXES):
        name = "m_" + name
    if name in RESERVED:
        name += "_"
    return name


def namer() -> Namer:
    return Namer(reserved=RESERVED, reserved_prefixes=PREFIXES)


@given(st.text(alphabet="ab_Z09 -.é", max_size=10))
def test_a_name_is_spelt_by_the_rules(wanted: str) -> None:
    assert namer().allocate(wanted) == spelled(wanted)


def test_the_awkward_names() -> None:
    cases = {
        "wood": "wood",
        "__x": "_x",
        "a__b_": "a_b_",
        "_": "_",
        "": "value",
        "9lives": "n9lives",
        "gl_Position": "m_gl_Position",
        "matc_lerp": "m_matc_lerp",
        "float": "float_",
        "brûlé": "br_l_",
    }
    assert {w: namer().allocate(w) for w in cases} == cases


def test_taken_names_get_a_counter() -> None:
    names = namer()
    assert [names.allocate(w) for w in ("k", "k", "k_2", "float", "float")] == [
        "k",
        "k_2",
        "k_2_2",
        "float_",
        "float_2",
    ]


def test_a_long_name_keeps_its_beginning_and_a_hash() -> None:
    first, second = namer().allocate("x" * 300), namer().allocate("x" * 299 + "y")
    assert len(first) == len(second) == MAX_NAME_LENGTH
    assert first.startswith("x" * 100) and first != second
