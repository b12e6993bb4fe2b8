"""The MaterialX coverage measure: docs/materialx-coverage.md is what
bench/materialx_coverage.py computes from MaterialX's standard library and the
node library now (`--update-golden` rewrites it as nodes land), and every name
in the mapping (matc.interop.materialx_names) is a MaterialX node and a matc
primitive or std node, with ports both sides have."""

from __future__ import annotations

import sys
from collections.abc import Iterator

import pytest
from conftest import ROOT

from matc.interop.library import GENERIC, signatures
from matc.interop.materialx_coverage import Definition, Input, Status, cover
from matc.interop.materialx_names import NAMES, NOT_BY_POSITION

DOC = ROOT / "docs" / "materialx-coverage.md"


@pytest.fixture(scope="module")
def bench() -> Iterator[object]:
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        import materialx_coverage

        yield materialx_coverage
    finally:
        sys.path.remove(str(ROOT / "bench"))


@pytest.fixture(scope="module")
def materialx(bench: object) -> dict[str, list[Definition]]:
    by_node: dict[str, list[Definition]] = {}
    for definition in bench.definitions():  # type: ignore[attr-defined]
        by_node.setdefault(definition.node, []).append(definition)
    return by_node


def test_the_docs_table_is_the_measure_now(bench: object, update_golden: bool) -> None:
    report = bench.report(bench.judged())  # type: ignore[attr-defined]
    if update_golden:
        DOC.write_text(report, encoding="utf-8")
    assert DOC.read_text(encoding="utf-8") == report, "rerun with --update-golden"


def test_every_mapped_name_is_a_materialx_node(materialx: dict[str, list[Definition]]) -> None:
    unknown = [n.materialx for n in NAMES if n.materialx not in materialx]
    unknown += [name for name in NOT_BY_POSITION if name not in materialx]
    assert unknown == []


def test_every_mapped_input_is_a_materialx_input(materialx: dict[str, list[Definition]]) -> None:
    for name in NAMES:
        inputs = {i.name for d in materialx[name.materialx] for i in d.inputs}
        named = {m for m, _ in name.ports} | set(name.at_default) | set(name.spelled)
        assert named <= inputs, name.materialx


def test_every_mapped_matc_name_and_port_exists() -> None:
    library = signatures()
    for name in NAMES:
        if name.construct is not None:
            assert name.matc == "", name.materialx
            continue
        assert name.matc in library, name.matc
        ports = {p for p, _ in library[name.matc].ports}
        assert {p for _, p in name.ports} <= ports, name.materialx


def test_the_library_reads_std_nodes_through_the_compiler() -> None:
    library = signatures()
    assert library["remap"].file == "std/math.mat"
    assert library["luminance"].ports == (("c", 3),)
    assert library["add"].result == GENERIC and library["dot"].result == 1


def _definition(node: str, *inputs: tuple[str, str], out: str = "color3") -> Definition:
    return Definition(f"ND_{node}", node, "math", tuple(Input(*i) for i in inputs), (("out", out),))


def test_the_verdicts() -> None:
    library = signatures()
    fa = _definition("add", ("in1", "color3"), ("in2", "float"))
    assert cover(fa, library).status is Status.COVERED
    integer = _definition("add", ("in1", "integer"), ("in2", "integer"), out="integer")
    assert cover(integer, library).why == ".mat has no integer type"
    matrix = _definition("add", ("in1", "matrix33"), ("in2", "matrix33"), out="matrix33")
    assert cover(matrix, library).status is Status.OUT_OF_SCOPE
    screen = _definition("screen", ("fg", "color3"), ("bg", "color3"), ("mix", "float"))
    assert cover(screen, library).status is Status.PARTLY
    # inside's mask is a float port in std/compositing.mat
    wide = _definition("inside", ("in", "color3"), ("mask", "color3"))
    assert "mask is color3, mask a float" in cover(wide, library).why


def test_a_same_named_node_is_paired_by_position_unless_it_differs() -> None:
    library = signatures()
    # no MaterialX node is called one_minus: a node that lands later is paired so
    later = Definition("ND_x", "one_minus", "math", (Input("in", "float"),), (("out", "float"),))
    assert cover(later, library).by == "std/math.mat one_minus"
    organisation = _definition("dot", ("in", "float"), ("note", "string"), out="float")
    assert cover(organisation, library).status is Status.NOT_COVERED
    assert cover(organisation, library).why == NOT_BY_POSITION["dot"]


def test_a_same_named_node_with_other_port_names_needs_an_entry() -> None:
    # not operands (in, in1): the order may differ, as noise2d's amplitude, pivot, texcoord
    library = signatures()
    named = _definition("one_minus", ("amount", "float"), out="float")
    assert cover(named, library).status is Status.NOT_COVERED
    by_name = _definition("one_minus", ("x", "float"), out="float")
    assert cover(by_name, library).status is Status.COVERED
