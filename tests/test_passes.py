"""Each pass alone, through one helper: compile text, run one pass, compare the
IR printout. And every pass run twice changes nothing more."""

from __future__ import annotations

import pytest

from matc import ir
from matc.driver import analyse
from matc.passes import PassOptions, optimise
from matc.passes.cse import cse
from matc.passes.dce import dce
from matc.passes.fold import fold
from matc.passes.narrow import narrow
from matc.syntax.source import Source


def typed(body: str, header: str = "") -> ir.TypedMaterial:
    analysis = analyse(Source("t.mat", f"material T {{\n{header}\n{body}\n}}\n"))
    assert not analysis.has_errors, analysis.diagnostics
    material = analysis.typed[0]
    assert material is not None
    return material


def ops(material: ir.TypedMaterial) -> list[str]:
    """Each live node as `op width`, constants with their values."""
    out = []
    for node in dce(material).ir.nodes:
        text = f"{node.op}{node.width}"
        if node.op == "const":
            text += str(list(node.value))
        out.append(text)
    return out


def test_fold_computes_with_the_reference() -> None:
    material = fold(typed("x = 2 * 3 + 1\noutput { color = x / 4 }"))
    assert ops(material) == ["const1[1.75]"]


def test_fold_keeps_overflow_unfolded() -> None:
    material = fold(typed("x = 1e30 * 1e30\noutput { color = x }"))
    assert [o[:8] for o in ops(material)] == ["const1[1", "const1[1", "multiply"]


def test_fold_absorbing_constants() -> None:
    body = "t = texcoord().x\noutput { color = vec3(t / 0, mod(t, 0), power(t, 0)) }"
    assert ops(fold(typed(body))) == ["const3[0.0, 0.0, 1.0]"]


def test_lerp_decides_on_its_promoted_t() -> None:
    # t = vec2(1, 1) is (1, 1, 0) at vec3: y in x and y, x in z, so no end decides it
    body = "x = texcoord().x\noutput { color = lerp(vec3(x), 0, sign(vec2(3))) }"
    assert "lerp3" in ops(fold(typed(body)))


def test_params_never_fold() -> None:
    material = fold(typed("output { color = p * 2 }", "param p: float = 3"))
    assert "param1" in ops(material)


def test_cse_shares_equal_nodes_and_keeps_the_first_name() -> None:
    body = "t = texcoord()\na = t.x * 2\nb = t.x * 2\noutput { color = a + b }"
    material = cse(typed(body))
    live = dce(material).ir.nodes
    assert [n.op for n in live].count("multiply") == 1
    assert any(n.name == "a" for n in live) and not any(n.name == "b" for n in live)


def test_dce_drops_specular_terms_at_zero_and_alpha_when_opaque() -> None:
    material = dce(typed("output { color = 1\nspecular = 0\nshininess = 9\nalpha = 0.5 }"))
    assert [f for f, _ in material.ir.outputs] == ["color"]


def test_dce_black_without_highlights_needs_no_light() -> None:
    material = dce(typed("output { color = vec3(0) }"))
    assert material.ir.shading == "unlit"


def test_narrow_computes_only_what_the_main_node_reads() -> None:
    body = 't = texture("examples/textures/wood.png")\nx = t * 2\noutput { specular = x.g }'
    analysis = analyse(Source("examples/../t.mat", f"material T {{ {body} }}"))
    material = analysis.typed[0]
    assert material is not None
    narrowed = dce(narrow(material)).ir
    widths = {n.op: n.width for n in narrowed.nodes}
    # `.g` is pushed through the multiply (`t.g * 2`): one component computed.
    assert widths["multiply"] == 1 and widths["texture"] == 4


def test_a_swizzle_of_padding_reads_the_padding_constant() -> None:
    """`min(k, uv).b` reads component b of the vec2 `uv` promoted to vec3: its
    padding 0, so the swizzle is pushed through the min (`min(k.b, 0.0)`) and
    texcoord is read by no one (a property test's draw)."""
    material = typed(
        "a = (K_0)\nparam K_0: vec3 = #000\n"
        "output { normal = (vec2(((min((a), y: (texcoord()))).b))) }"
    )
    assert ops(dce(narrow(material))) == ["param3", "swizzle1", "const1[0.0]", "min1", "vec22"]
    assert "texcoord" not in ops(optimise(material))


def test_a_swizzle_is_pushed_through_a_chain_of_elementwise_nodes() -> None:
    """`.b` of the add is pushed onto `k.b` and onto the multiply, and through
    it: texcoord's `.b` is its padding 0, so the multiply folds (`x * 0`)."""
    material = typed(
        "param k: vec4 = #0000\nparam j: vec3 = #000\n"
        "x = (k + j * texcoord()).b\noutput { specular = x }"
    )
    assert ops(optimise(material)) == ["param4", "swizzle1", "const1[0.0]", "add1"]


def test_a_swizzle_of_a_node_read_twice_is_not_pushed() -> None:
    """Pushing `.g` through a node someone else also reads would compute it twice."""
    material = typed("param k: vec3 = #000\nx = k * 2\noutput { color = x  specular = x.g }")
    assert ops(dce(narrow(material))).count("multiply3") == 1
    assert "multiply1" not in ops(dce(narrow(material)))


def test_pushing_swizzles_keeps_a_100000_node_chain_iterative() -> None:
    """A swizzle pushed through 100,000 elementwise nodes needs no recursion."""
    chain = "\n".join(f"x{i + 1} = x{i} * 2" for i in range(100_000))
    material = typed(f"param k: vec3 = #000\nx0 = k\n{chain}\noutput {{ specular = x100000.b }}")
    widths = {n.width for n in dce(narrow(material)).ir.nodes if n.op == "multiply"}
    assert widths == {1}


def test_a_node_no_one_reads_demands_nothing_of_its_arguments() -> None:
    """An unused texture (any node that does not narrow) leaves `u` as narrow as
    its one reader wants, as if it were not there; dce drops it (at width 0)."""
    body = "u = texcoord() * 2\noutput { specular = 1  shininess = u.r }"
    unused = 't = texture("examples/textures/wood.png", uv: u)\n'
    for text in (body, unused + body):
        analysis = analyse(Source("examples/../t.mat", f"material T {{ {text} }}"))
        material = analysis.typed[0]
        assert material is not None
        widths = {n.op: n.width for n in dce(narrow(material)).ir.nodes}
        assert widths["multiply"] == 1 and "texture" not in widths, text


@pytest.mark.parametrize("run", [fold, cse, narrow, dce])
def test_a_pass_run_twice_changes_nothing_more(run: object) -> None:
    body = (
        "p2 = p * 2\nq = p2.x + vec4(1, 2, 3, 4).x\nr = q * q + 0 * q\n"
        "output { color = vec4(r, 1, 2, 3)\nspecular = r }"
    )
    material = typed(body, "param p: vec4 = vec4(1)")
    assert callable(run)
    once = run(material)
    assert ir.dump(run(once).ir) == ir.dump(once.ir)


def test_minus_zero_survives_the_optimiser() -> None:
    plain = ops(optimise(typed("output { color = -0.0 }"), PassOptions(optimise=False)))
    folded = ops(optimise(typed("output { color = -0.0 }")))
    assert folded == ["const1[-0.0]"] and plain[-1] == "negate1"
