"""The conditionals (`ifgreater`, `ifgreatereq`, `ifequal`, `select`) beyond
the per-lane edges (tests/test_node_edges_gpu.py's EDGES, run on every target):
a float condition picking whole vectors on the GPU, every component read; and
the folder's rule, a constant condition that picks the same branch in every
component making the node that branch, so the other is left out of the shader.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from gpu import render
from test_node_edges_gpu import focus_shaders

from matc import ir
from matc.driver import CompileOptions, compile_source
from matc.evaluate import decision
from matc.ir.nodes import BY_NAME, NODES
from matc.syntax.source import Source

CONDITIONALS = ["ifequal", "ifgreater", "ifgreatereq", "select"]
INF = math.inf


def test_the_conditionals_choose() -> None:
    assert sorted(n.name for n in NODES if n.chooses) == CONDITIONALS


def _build(text: str, optimise: bool = True) -> tuple[ir.Material, str]:
    result = compile_source(Source("c.mat", text), CompileOptions(optimise=optimise))
    assert result.ok, result.diagnostics
    (built,) = result.builds
    return built.material.ir, built.shaders.fragment


def _material(value: str) -> str:
    params = "    param a: vec3\n    param b: vec3\n    param s: float\n"
    return f"material C {{\n{params}    output {{ color = {value} }}\n}}\n"


@pytest.mark.parametrize(
    ("value", "kept", "gone"),
    [
        ("ifgreater(1, 0, a, b * 9)", "a", "b"),
        ("ifgreater(0, 0, a * 9, b)", "b", "a"),
        ("ifgreatereq(0, -0, a, b * 9)", "a", "b"),  # 0 >= -0
        ("ifequal(vec3(1, 2, 3), vec3(1, 2, 3), a, b * 9)", "a", "b"),
        ("select(0.5, a * 9, b)", "b", "a"),  # exactly one half: b
        ("select(vec3(1, 0.75, 2), a, b * 9)", "a", "b"),
    ],
)
def test_a_constant_condition_leaves_the_other_branch_out(value: str, kept: str, gone: str) -> None:
    lean, fragment = _build(_material(value))
    assert not any(node.op in CONDITIONALS for node in lean.nodes)
    params = {node.attr for node in lean.nodes if node.op == ir.PARAM}
    assert kept in params and gone not in params, params
    assert f"matc_{value.split('(')[0]}" not in fragment


def test_the_branch_picked_is_promoted_to_the_node_width() -> None:
    """A float branch of a vec3 conditional splats: the forwarded node is vec3(s)."""
    lean, _ = _build(_material("ifgreater(1, 0, s, a)"))
    (root,) = [n for f, n in lean.outputs if f == "color"]
    node = lean.nodes[root]
    assert node.op == ir.vector(3) and lean.nodes[node.args[0]].op == ir.PARAM


def test_a_condition_split_across_components_is_not_forwarded() -> None:
    lean, _ = _build(_material("ifgreater(vec3(1, 0, 1), 0.5, a, b)"))
    assert [n.op for n in lean.nodes if n.op in CONDITIONALS] == ["ifgreater"]


def test_a_non_constant_condition_is_not_forwarded() -> None:
    lean, _ = _build(_material("select(s, a, b)"))
    assert [n.op for n in lean.nodes if n.op in CONDITIONALS] == ["select"]


def test_at_O0_a_constant_branch_picked_folds_and_another_is_computed() -> None:
    """The rule for a constant result is the language's (dce, at -O0 too);
    forwarding a branch that is not a constant is the folder's."""
    constant, _ = _build(_material("ifgreater(1, 0, vec3(0.25), b)"), optimise=False)
    assert [n.op for n in constant.nodes] == [ir.CONST]
    computed, _ = _build(_material("ifgreater(1, 0, a, b)"), optimise=False)
    assert [n.op for n in computed.nodes if n.op in CONDITIONALS] == ["ifgreater"]


def test_the_decision_names_the_condition_and_the_branch() -> None:
    one, zero = np.array([1.0]), np.array([0.0])
    node = ir.Node("ifgreater", (0, 1, 2, 3), 3)
    found = decision(node, [one, zero, None, None])
    assert found is not None and found.chosen == 2 and found.value is None and found.by == (0, 1)
    constant = decision(node, [zero, one, None, np.array([4.0])])
    assert constant is not None and constant.chosen == 3
    assert constant.value is not None and constant.value.tolist() == [4.0, 4.0, 4.0]
    assert decision(node, [np.array([1.0, 0.0, 1.0]), np.array([0.5]), None, None]) is None
    assert BY_NAME["select"].decide is not None


# (s, t, a, b, the documented ifgreater(s, t, a, b)): float conditions, vec3 branches
FLOAT_CONDITIONS = [
    ((1.0, 0.0, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), (1.0, 2.0, 3.0)),
    ((0.0, 0.0, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), (4.0, 5.0, 6.0)),
    ((math.nan, 0.0, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), (4.0, 5.0, 6.0)),
    ((2.0, 1.0, (-INF, 0.0, 1e30), (INF, math.nan, 0.0)), (-INF, 0.0, 1e30)),
]


def test_a_float_condition_picks_whole_vectors_on_gpu(gl: Any) -> None:
    text = (
        "material F {\n    param s: float\n    param t: float\n    param a: vec3\n"
        "    param b: vec3\n    v = ifgreater(s, t, a, b)\n    output { color = 1 }\n}\n"
    )
    shaders = focus_shaders(text)
    for (s, t, a, b), want in FLOAT_CONDITIONS:
        got = render(gl, shaders, {"s": s, "t": t, "a": a, "b": b})[0, 0, :3].tolist()
        assert got == [np.float32(w) for w in want], f"ifgreater({s}, {t}, {a}, {b}): {got}"
