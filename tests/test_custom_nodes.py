"""Custom nodes and imports, through the driver: what a call means (the same
optimised IR and the same values as the hand-written copy), how ports promote,
what generic ports and named outputs do, where imports are found, and that a
problem in a node or an imported file is reported once, at the right file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from matc import ir
from matc.diagnostics import render_text
from matc.driver import Analysis, CompileOptions, analyse, compile_source
from matc.evaluate import constant_values
from matc.passes import optimise
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

TINT = """
/// Blends a colour towards itself times a tint.
node TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5) -> vec3 {
    tinted = base * tint
    return lerp(base, tinted, amount)
}
"""


def _analysis(text: str, path: str = "t.mat", **options: object) -> Analysis:
    return analyse(Source(path, text), CompileOptions(**options))  # type: ignore[arg-type]


def _codes(text: str, path: str = "t.mat") -> list[str]:
    return [d.code for d in _analysis(text, path).diagnostics]


def _shape(material: ir.TypedMaterial) -> dict[str, object]:
    """What each output of the optimised IR computes, as a term (op, width,
    value, attribute, argument terms): no names, spans, call marks or order."""
    lean = optimise(material).ir
    terms: list[object] = []
    for node in lean.nodes:
        terms.append(
            (node.op, node.width, node.value, node.attr, tuple(terms[a] for a in node.args))
        )
    return {field: terms[node] for field, node in lean.outputs}


def _typed(text: str) -> ir.TypedMaterial:
    analysis = _analysis(text)
    assert not analysis.has_errors, [render_text(analysis.sources, d) for d in analysis.diagnostics]
    typed = analysis.typed[0]
    assert typed is not None
    return typed


def _color(text: str) -> np.ndarray:
    """The folded constant colour of a material whose output is constant."""
    material = optimise(_typed(text)).ir
    node = dict(material.outputs)["color"]
    value = constant_values(material.nodes)[node]
    assert value is not None
    return value


def test_a_call_compiles_to_the_ir_of_its_hand_written_copy() -> None:
    called = (
        TINT
        + """
material M {
    param k: vec3 = #336699
    output { color = TintBlend(k, amount: 0.25) }
}
"""
    )
    by_hand = """
material M {
    param k: vec3 = #336699
    tinted = k * #ff0000
    output { color = lerp(k, tinted, 0.25) }
}
"""
    assert _shape(_typed(called)) == _shape(_typed(by_hand))


def test_a_narrower_argument_is_promoted_at_the_port() -> None:
    # A float splats to the vec3 port; a vec2 is padded with 0 (alpha with 1).
    node = "node id3(v: vec3) -> vec3 { return v }\nnode id4(v: vec4) -> vec4 { return v }\n"
    splat = _color(node + "material M { output { color = id3(0.5) } }")
    assert splat.tolist() == [0.5, 0.5, 0.5]
    padded = _color(
        node + "material M { output { color = id4(vec2(0.2, 0.4)).rgb + id4(vec2(0.2, 0.4)).a } }"
    )
    assert np.allclose(padded, [1.2, 1.4, 1.0])


def test_a_wider_argument_is_an_error_at_the_argument() -> None:
    text = "node f(v: vec2) -> vec2 { return v }\nmaterial M { output { color = f(#fff).r } }"
    (diagnostic,) = _analysis(text).diagnostics
    assert diagnostic.code == "E022"
    assert "'v' of f takes a vec2; this is a vec3" in diagnostic.message
    assert text[diagnostic.span.start : diagnostic.span.end] == "#fff"


def test_generic_ports_take_the_widest_argument() -> None:
    screen = "node screen(a: any, b: any) -> any { return 1 - (1 - a) * (1 - b) }\n"
    on_floats = _color(screen + "material M { output { color = screen(0.5, 0.5) } }")
    assert on_floats.shape[-1] == 1 and on_floats.tolist() == [0.75]
    mixed = _color(screen + "material M { output { color = screen(#ff0000, 0.5) } }")
    assert mixed.tolist() == [1.0, 0.5, 0.5]


def test_named_outputs_are_picked_by_name() -> None:
    split = "node split(c: vec4) -> (rgb: vec3, mask: float) {\n    return { rgb = c.rgb  mask = c.a }\n}\n"
    text = (
        split
        + "material M {\n    s = split(vec4(0.2, 0.4, 0.6, 0.5))\n    output { color = s.rgb * s.mask }\n}"
    )
    assert np.allclose(_color(text), [0.1, 0.2, 0.3])
    assert np.allclose(_color(split + "material M { output { color = split(#fff).mask } }"), [1.0])


def test_nested_calls_are_recorded_with_their_parent() -> None:
    text = (
        "node half(x: float) -> float { return x * 0.5 }\n"
        "node quarter(x: float) -> float { return half(half(x)) }\n"
        "material M { param p: float = 1\n output { color = quarter(p) } }"
    )
    calls = _typed(text).ir.calls
    assert [(c.node, c.parent) for c in calls] == [("quarter", -1), ("half", 0), ("half", 0)]


def test_a_body_error_is_reported_once_however_many_calls() -> None:
    text = (
        "node bad(x: float) -> float { return x.g }\n"
        "material M { output { color = bad(1) + bad(2) + bad(3) } }"
    )
    assert _codes(text) == ["E020"]


def test_an_uncalled_node_is_still_checked() -> None:
    assert _codes("node bad(x: float) -> float { return x.g }\n") == ["E020"]
    assert _codes("node bad(x: float) -> float { return y }\n") == ["E012"]


def test_a_file_of_nodes_only_checks_clean() -> None:
    assert _codes(TINT) == []


def test_a_body_binding_the_result_does_not_read_is_a_warning() -> None:
    text = "node f(x: float) -> float {\n    unused = x * 2\n    return x\n}\n"
    assert _codes(text) == ["W001"]


@pytest.mark.parametrize(
    ("text", "code"),
    [
        ("node f(x: float) -> float { return f(x) }\n", "E037"),
        ("node lerp(x: float) -> float { return x }\n", "E036"),
        (
            "node f(x: float) -> float { return x }\nnode f(x: float) -> float { return x }\n",
            "E036",
        ),
        ("node f(x: float) -> float { output { color = x } return x }\n", "E038"),
        ("node f(x: float) -> float { y = x }\n", "E038"),
        ("node f(x: float) -> float { return x return x }\n", "E038"),
        ("node f(x: float) -> float { return { a = x } }\n", "E038"),
        ("material M { return 1 output { color = 1 } }\n", "E038"),
        ("node f(x: float) -> (a: float) { return { b = x } }\n", "E039"),
        ("node f(x: vec5) -> float { return 1 }\n", "E025"),
    ],
)
def test_misuse_is_a_diagnostic(text: str, code: str) -> None:
    assert code in _codes(text)


def test_imports_are_found_and_their_errors_located_in_their_file(tmp_path: Path) -> None:
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "wood.mat").write_text(
        "node grain(x: float) -> float {\n    return x.g\n}\n"
    )
    main = tmp_path / "main.mat"
    main.write_text('import "lib/wood.mat"\nmaterial M { output { color = grain(1) } }\n')
    analysis = analyse(Source(str(main), main.read_text()))
    (diagnostic,) = analysis.diagnostics
    text = render_text(analysis.sources, diagnostic)
    assert text.startswith(f"{tmp_path / 'lib' / 'wood.mat'}:2:12: error[E020]")
    assert f"note: {main}:1:1: imported here" in text


def test_imports_search_the_include_path_then_std(tmp_path: Path) -> None:
    elsewhere = tmp_path / "shared"
    elsewhere.mkdir()
    (elsewhere / "tone.mat").write_text("node tone(x: any) -> any { return x * 0.5 }\n")
    text = 'import "tone.mat"\nimport "std/color.mat"\nmaterial M { output { color = tone(luminance(#fff)) } }\n'
    path = str(tmp_path / "main.mat")
    missing = _analysis(text, path).diagnostics
    assert [d.code for d in missing] == ["E034", "E013"]
    assert "'tone.mat', which could not be imported" in missing[1].notes[0]
    found = _analysis(text, path, include=(str(elsewhere),))
    assert not found.diagnostics
    assert found.program is not None and len(found.program.dependencies()) == 2


def test_an_import_does_not_pass_on_what_it_imports(tmp_path: Path) -> None:
    (tmp_path / "a.mat").write_text('import "b.mat"\nnode fa(x: float) -> float { return fb(x) }\n')
    (tmp_path / "b.mat").write_text("node fb(x: float) -> float { return x * 2 }\n")
    ok = 'import "a.mat"\nmaterial M { output { color = fa(1) } }\n'
    assert _codes(ok, str(tmp_path / "main.mat")) == []
    hidden = 'import "a.mat"\nmaterial M { output { color = fb(1) } }\n'
    assert _codes(hidden, str(tmp_path / "main.mat")) == ["E013"]


def test_an_import_cycle_is_reported_at_the_import(tmp_path: Path) -> None:
    (tmp_path / "a.mat").write_text('import "main.mat"\nnode fa(x: float) -> float { return x }\n')
    text = 'import "a.mat"\nmaterial M { output { color = fa(1) } }\n'
    (tmp_path / "main.mat").write_text(text)
    analysis = _analysis(text, str(tmp_path / "main.mat"))
    (cycle,) = [d for d in analysis.diagnostics if d.code == "E035"]
    assert cycle.message == "import cycle: main.mat -> a.mat -> main.mat"


def test_two_imports_defining_one_name_clash_at_the_second(tmp_path: Path) -> None:
    for name in ("a", "b"):
        (tmp_path / f"{name}.mat").write_text("node f(x: float) -> float { return x }\n")
    text = 'import "a.mat"\nimport "b.mat"\nmaterial M { output { color = f(1) } }\n'
    analysis = _analysis(text, str(tmp_path / "main.mat"))
    (clash,) = analysis.diagnostics
    assert clash.code == "E036" and text[clash.span.start : clash.span.end] == 'import "b.mat"'


def test_a_texture_inside_an_imported_node_is_relative_to_that_node(tmp_path: Path) -> None:
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "wood.mat").write_text(
        'node wood() -> vec4 { return texture("grain.png") }\n'
    )
    main = tmp_path / "main.mat"
    main.write_text('import "lib/wood.mat"\nmaterial M { output { color = wood().rgb } }\n')
    analysis = analyse(Source(str(main), main.read_text()))
    assert [d.code for d in analysis.diagnostics] == ["E024"]
    assert "'lib/grain.png'" in analysis.diagnostics[0].message


def test_the_printer_keeps_nodes_imports_and_docs() -> None:
    text = (
        'import "std/color.mat"\n'
        + TINT
        + "\nmaterial M {\n    output {\n        color = TintBlend(#fff)\n    }\n}\n"
    )
    printed = format_file(parse(Source("t.mat", text)).tree, text)
    again = parse(Source("t.mat", printed)).tree
    assert again == parse(Source("t.mat", text)).tree
    assert again.nodes[0].doc == "Blends a colour towards itself times a tint."
    assert format_file(again, printed) == printed


def test_a_build_of_a_call_writes_valid_shaders() -> None:
    text = (
        TINT + "material M {\n    param k: vec3 = #336699\n    output { color = TintBlend(k) }\n}\n"
    )
    compilation = compile_source(Source("t.mat", text))
    assert compilation.ok
    assert "lerp" in compilation.builds[0].shaders.fragment
