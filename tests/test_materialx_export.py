"""`matc build --target mtlx`: MaterialX documents that MaterialX accepts and
that draw what matc draws.

Every example's materials and one material per mapped node (at a float and a
vec3) are validated by MaterialX's own `validate()`; two examples' documents
are golden files (tests/golden/mtlx, rewritten by `--update-golden`); and each
node's document goes through MaterialX's GLSL generator and is drawn beside
matc's shader for the same material on the same quad (the parity measure:
the mean and largest difference in 8-bit steps, printed as a table with
`pytest -s`)."""

from __future__ import annotations

import functools
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import strategies
from conftest import EXAMPLES, GOLDEN, example_files
from fragment_harness import load_images
from gpu import render
from hypothesis import HealthCheck, assume, event, given, settings
from materialx_render import draw, generated_glsl, import_materialx, problems
from strategies import CustomProgram, called_files, custom_programs

from matc import __version__
from matc.cli import main
from matc.driver import CompileOptions, compile_source, load
from matc.interop import materialx_export_surface
from matc.interop.library import GENERIC, PATH, signatures, std_files
from matc.interop.materialx_export import export_material
from matc.interop.materialx_names import BY_MATC
from matc.ir import TEXTURE, TypedMaterial
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, fields
from matc.syntax.source import Source

STD = "".join(f'import "{path}"\n' for path in std_files())

# One expression per node the MaterialX table maps (and the constructs), over
# operands A, B, C in [0, 1] that vary across the quad, at inputs where both
# MaterialX's result and matc's are defined (no log(0), no mod by 0, no
# negative power base, no normalize of 0, no degenerate smoothstep or clamp).
CASES: dict[str, str] = {
    "add": "add(A, B) * 0.5",
    "subtract": "subtract(A, B) + 0.5",
    "multiply": "multiply(A, B)",
    "divide": "divide(A, B + 1)",
    "negate": "-A + 1",
    "power": "power(A, B * 2 + 0.5)",
    "sqrt": "sqrt(A)",
    "log": "log(A * 4 + 1) * 0.5",
    "min": "min(A, B)",
    "max": "max(A, B)",
    "sign": "sign(A - 0.5) * 0.5 + 0.5",
    "abs": "abs(A - 0.5) * 2",
    "fract": "fract(A * 3)",
    "mod": "mod(A * 3, B + 0.5)",
    "clamp": "clamp(A * 2 - 0.5, 0.2, 0.8)",
    "lerp": "lerp(A, B, C)",
    "dot": "dot(A, B) * 0.3",
    "length": "length(A) * 0.5",
    "distance": "distance(A, B)",
    "floor": "floor(A * 3) / 3",
    "ceil": "ceil(A * 3) / 3",
    "round": "round(A * 3) / 3",
    "exp": "exp(A - 1)",
    "sin": "sin(A * 6) * 0.5 + 0.5",
    "cos": "cos(A * 6) * 0.5 + 0.5",
    "tan": "tan(A - 0.5) + 0.5",
    "asin": "asin(A * 2 - 1) * 0.3 + 0.5",
    "acos": "acos(A * 2 - 1) * 0.3",
    "atan2": "atan2(A - 0.4, B - 0.6) * 0.15 + 0.5",
    "smoothstep": "smoothstep(0.2, 0.8, A)",
    "screen": "screen(A, B)",
    "difference": "difference(A, B)",
    "contrast": "contrast(A, 1.5)",
    "remap": "remap(A, 0.2, 0.8, 0.1, 0.9)",
    "safe_normalize": "safe_normalize(A - 0.5) * 0.5 + 0.5",
    "step": "step(B, A)",
    "ifgreater": "ifgreater(A, B, C, 1 - C)",
    "ifgreatereq": "ifgreatereq(A, B, A, B * 0.5)",
    "ifequal": "ifequal(floor(A * 2), floor(B * 2), A, B)",
    "select": "select(A, B, C)",
    "rgbtohsv": "rgbtohsv(vec3(A.x, B.x, 0.3)) * 0.8",  # a float is a grey: hue 0
    "hsvtorgb": "hsvtorgb(A)",
    # the noises (MaterialX's own algorithms: the same pixels)
    "noise2d": "noise2d(uv * 4, A, 0.5)",
    "noise3d": "noise3d(vec3(uv * 3, 0.5), A * 0.5, 0.5)",
    "cellnoise2d": "cellnoise2d(uv * 4) * A",
    "cellnoise3d": "cellnoise3d(vec3(uv * 4, 0.5)) * A",
    "worleynoise2d": "worleynoise2d(uv * 4, 0.8).x * A",
    "worleynoise3d": "worleynoise3d(vec3(uv * 4, 0.5)).y * A * 0.5",
    "fractal2d": "fractal2d(uv * 3, A, 4) * 0.5 + 0.5",
    "fractal3d": "fractal3d(vec3(uv * 3, 0.5), A, 3, 2, 0.5) * 0.5 + 0.5",
    "exp2": "exp2(A - 1)",
    "trunc": "trunc(A * 6 - 3) / 6 + 0.5",  # written sign(x) * floor(abs(x))
    "log2": "log2(A * 4 + 1) * 0.3",  # written ln(x) / ln(2)
    "normalize": "normalize(A - 0.5) * 0.5 + 0.5",
    "texcoord": "vec3(texcoord(), 0.25)",
    "texture": 'texture("textures/checker.png", uv: uv * 2).rgb',
    # constructs: a swizzle, a constructor, a param, promotion
    "(swizzle)": "vec3(A.x, B.x, C.x).zxy",
    "(constructor)": "vec3(A.x, vec2(B.x, 0.5))",
    "(param)": "P * A",
    "(promotion)": "vec3(0.2, 0.4, 0.6) + A.x * 0.4",
}
NOT_DRAWN = {"texture": "an image: MaterialX's sampler is not bound here"}
OPERANDS = {
    1: {"A": "uv.x", "B": "uv.y", "C": "(uv.x * 0.5 + 0.25)"},
    3: {
        "A": "vec3(uv, 1 - uv.x)",
        "B": "vec3(uv.y, 0.5, uv.x)",
        "C": "vec3(0.25, uv.x * 0.5, uv.y)",
    },
}


FIXED = {1: "uv.x", 2: "uv", 3: "vec3(uv, 0.5)", 4: "vec4(uv, 0.5, 1)"}


def _call_of(name: str) -> str:
    """A call of a node the table maps that has no case of its own (one added
    since): A, B, C at its generic ports, a fixed port at its width."""
    generic = iter("ABCDEFG")
    args = []
    for _, width in signatures()[name].ports:
        if width == GENERIC:
            args.append(next(generic).replace("D", "A").replace("E", "B").replace("F", "C"))
        else:
            args.append('"textures/checker.png"' if width == PATH else FIXED[width])
    return f"{name}({', '.join(args)})"


def _case_text(case: str, width: int) -> str:
    expression = CASES[case] if case in CASES else _call_of(case)
    for placeholder, operand in OPERANDS[width].items():
        expression = expression.replace(placeholder, operand)
    return (
        f"{STD}material Case {{\n    shading unlit\n    param P: float = 0.7\n"
        f"    uv = texcoord()\n    output {{ color = {expression} }}\n}}\n"
    )


def _typed(text: str, path: str = "case.mat") -> TypedMaterial:
    compilation = compile_source(
        Source(str(EXAMPLES / path), text), CompileOptions(check_files=False)
    )
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    typed = compilation.analysis.typed[0]
    assert typed is not None
    return typed


def _exported(typed: TypedMaterial, out_dir: Path = EXAMPLES) -> str:
    exported = export_material(typed, str(out_dir), __version__)
    assert exported.text is not None, [d.message for d in exported.diagnostics]
    return exported.text


def _example_materials() -> list[tuple[Path, int]]:
    found = []
    for path in example_files():
        source, _ = load(str(path))
        found += [(path, i) for i in range(len(compile_source(source).builds))]
    return found


EXAMPLE_MATERIALS = _example_materials()


def test_every_example_material_is_exported() -> None:
    assert len(EXAMPLE_MATERIALS) >= 9  # 9 when the export landed


@pytest.mark.parametrize(("path", "index"), EXAMPLE_MATERIALS, ids=lambda v: str(v))
def test_every_example_validates(path: Path, index: int, tmp_path: Path) -> None:
    source, _ = load(str(path))
    typed = compile_source(source).analysis.typed[index]
    assert typed is not None
    assert problems(_exported(typed, tmp_path)) == ""


@pytest.mark.parametrize("width", [1, 3])
@pytest.mark.parametrize("case", sorted(set(CASES) | set(BY_MATC)))
def test_each_node_validates(case: str, width: int) -> None:
    text = _exported(_typed(_case_text(case, width)))
    assert problems(text) == ""


@pytest.mark.parametrize("example", ["basic.mat", "masks_blend.mat"])
def test_golden_documents(example: str, update_golden: bool) -> None:
    """Stone: textures, a param, a std node inlined around a mapped one
    (safe_normalize); RedWoodScreen: colour-only screen, contrast mapped."""
    source, _ = load(str(EXAMPLES / example))
    folder = GOLDEN / "mtlx"
    for typed in compile_source(source).analysis.typed:
        assert typed is not None
        text = _exported(typed, folder)
        golden = folder / f"{typed.ir.name}.mtlx"
        if update_golden:
            folder.mkdir(exist_ok=True)
            golden.write_text(text)
        assert text == golden.read_text()


def test_build_writes_one_document_per_material(tmp_path: Path) -> None:
    """Only NAME.mtlx (the document names its params, defaults and files: no
    manifest), the same bytes on every build."""
    out = tmp_path / "out"
    assert main(["build", str(EXAMPLES / "materials.mat"), "--target", "mtlx", "-o", str(out)]) == 0
    first = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(first) == ["Emissive.mtlx", "Glass.mtlx", "Gold.mtlx"]
    assert all(problems(text.decode()) == "" for text in first.values())
    assert main(["build", str(EXAMPLES / "materials.mat"), "--target", "mtlx", "-o", str(out)]) == 0
    assert {p.name: p.read_bytes() for p in out.iterdir()} == first


def test_other_targets_do_not_import_the_writer(tmp_path: Path) -> None:
    """`matc build` for GLSL loads neither the exporter nor xml.etree (cold start)."""
    code = (
        "import sys; from matc.cli import main; "
        f"main(['build', {str(EXAMPLES / 'basic.mat')!r}, '-o', {str(tmp_path)!r}]); "
        "print(sorted(m for m in sys.modules if 'materialx_export' in m or m == 'xml.etree'))"
    )
    ran = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert ran.stdout.strip() == "[]"


def test_print_writes_the_documents(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["build", str(EXAMPLES / "materials.mat"), "--target", "mtlx", "--print"]
    assert main([*args, "--material", "Gold"]) == 0
    text = capsys.readouterr().out
    assert text.count("<materialx ") == 1 and '<surfacematerial name="Gold"' in text


def test_a_node_without_counterpart_is_E040_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mat = tmp_path / "t.mat"
    mat.write_text(
        "node chop(x: vec4) -> vec4 {\n    return reflect(x, x)\n}\n"
        "material Fine { output { color = vec3(0.5) } }\n"
        "material T {\n    uv = texcoord()\n    output { color = chop(vec4(uv, 0, 1)).rgb }\n}\n"
    )
    out = tmp_path / "out"
    assert main(["build", str(mat), "--target", "mtlx", "-o", str(out)]) == 1
    error = capsys.readouterr().err
    assert f"{mat}:2:12: error[E040]: reflect of a vec4 has no MaterialX counterpart" in error
    assert not out.exists() or not any(out.iterdir())


def test_a_shading_model_without_surface_is_E040(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delitem(materialx_export_surface.SURFACES, "unlit")
    text = "material Flat {\n    shading unlit\n    output { color = vec3(1) }\n}\n"
    exported = export_material(_typed(text), ".", __version__)
    assert exported.text is None
    assert [d.code for d in exported.diagnostics] == ["E040"]
    assert "shading unlit has no MaterialX surface shader" in exported.diagnostics[0].message


def test_blinn_phong_fields_map_onto_standard_surface() -> None:
    """The table's conversions: roughness from shininess, the cutoff as
    ifgreatereq, the opacity only where the blend reads alpha."""
    text = (
        "material M {\n    blend masked(0.4)\n    uv = texcoord()\n"
        "    output { color = vec3(uv, 0)\n alpha = uv.x\n specular = 0.5\n shininess = 30 }\n}\n"
    )
    document = _exported(_typed(text))
    assert problems(document) == ""
    assert '<ifgreatereq name="coverage" type="float">' in document
    assert '<input name="value2" type="float" value="0.4" />' in document
    assert '<power name="roughness" type="float">' in document
    assert '<input name="specular_color" type="color3" value="0.5, 0.5, 0.5" />' in document
    opaque = _exported(_typed(text.replace("blend masked(0.4)", "")))
    assert "opacity" not in opaque


EDGES = """\
node split(c: vec3) -> (hi: vec3, lo: float) {
    m = c * 2
    return {
        hi = m
        lo = m.x
    }
}
node twice(x: any) -> any {
    t = x + x
    return t
}
material Params {
    blend translucent
    param p: float = 0.5
    param q: vec2 = vec2(0.1, 0.2)
    uv = texcoord()
    s = split(vec3(uv, p))
    f = uv.x
    output {
        color = twice(s.hi) + f.xxx + twice(q.y)
        alpha = p
        specular = vec4(q, q)
        shininess = -3
    }
}
"""


def test_names_calls_and_shared_components() -> None:
    """Bindings (a body's too, in its nodegraph) name their nodes; a generic
    node called at two widths is two definitions, each call an instance; one
    extract per value and component (so `f = uv.x` is the constructor's extract
    of uv, already made); the opacity a convert of the param."""
    document = _exported(_typed(EDGES))
    assert problems(document) == ""
    for name in ("uv", "m", "t", "split", "twice", "twice_1"):
        assert f' name="{name}" ' in document
    for nodedef in ("ND_matc_split_vector3", "ND_matc_twice_vector3", "ND_matc_twice_float"):
        assert document.count(f'<nodedef name="{nodedef}"') == 1
        assert f'<nodegraph name="NG_{nodedef[3:]}" nodedef="{nodedef}">' in document
    assert '<twice name="twice_1" type="float" nodedef="ND_matc_twice_float">' in document
    assert document.count('<input name="in" type="vector2" nodename="uv" />') == 2  # x, y
    assert document.count('<input name="in" type="vector2" interfacename="q" />') == 2
    assert '<input name="opacity" type="color3" nodegraph="NG_Params" output="opacity" />' in (
        document
    )


def test_roughness_only_with_specular() -> None:
    """Without specular the exponent has no effect (the language drops it), so
    no roughness is written; specular_color is the field's default, 0."""
    document = _exported(_typed("material Lit { output { color = vec3(1, 0.5, 0.25) } }\n"))
    assert "roughness" not in document
    assert '<input name="specular_color" type="color3" value="0, 0, 0" />' in document
    assert '<input name="base_color" type="color3" value="1, 0.5, 0.25" />' in document


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(strategies.materials())
def test_random_materials_validate_or_are_E040(text: str) -> None:
    """Every material the generator draws is exported and MaterialX accepts
    it, or it is E040 only, at a node (no partial document, no traceback)."""
    compilation = compile_source(
        Source(str(EXAMPLES / "r.mat"), text), CompileOptions(check_files=False)
    )
    for typed in compilation.analysis.typed:
        assert typed is not None
        exported = export_material(typed, str(EXAMPLES), __version__)
        if exported.text is None:
            assert exported.diagnostics
            assert {d.code for d in exported.diagnostics} == {"E040"}
        else:
            assert problems(exported.text) == ""


FRAGMENTS = Fragments.make(64, texcoord=np.random.default_rng(13).uniform(0, 1, (64, 2)))


def _colour(material: TypedMaterial) -> np.ndarray:
    """The main node's colour at FRAGMENTS, by the float64 reference, at -O0
    (export's own stage: -O can differ where dce's decided constants do, as
    lerp's t before promotion, ir/nodes.py _decide_lerp)."""
    lean = optimise(material, PassOptions(optimise=False))
    base = Path(lean.ir.source_dir or ".")
    paths = {n.attr: base / n.attr for n in lean.ir.nodes if n.op == TEXTURE}
    return fields(lean, FRAGMENTS, Scene(textures=load_images(paths)))["color"]


def _graph_only(document: str) -> str:
    """The document's nodegraphs and nodedefs alone: import reads the
    material's (used by nothing) as an unlit material of its (first) output
    and the custom nodes' as custom nodes: the graph's round trip, whatever
    the shading."""
    root = ET.fromstring(document)
    for element in list(root):
        if element.tag not in ("nodegraph", "nodedef"):
            root.remove(element)
    return ET.tostring(root, encoding="unicode")


def _round_trip(typed: TypedMaterial, folder: Path) -> tuple[str, TypedMaterial] | None:
    """The material's first field's graph, exported as an unlit material's
    (the document) and imported back (the material); None where it does not
    export (E040) or the field is a constant (no graph)."""
    outputs = (("color", typed.ir.outputs[0][1]),)  # the first field's graph, whatever the model
    unlit = replace(typed.ir, shading="unlit", blend="opaque", cutoff=None, outputs=outputs)
    exported = export_material(TypedMaterial(unlit), str(folder), __version__)
    if exported.text is None or "<output " not in _graph_only(exported.text):
        return None
    assert problems(exported.text) == ""
    imported = import_materialx(
        _graph_only(exported.text), str(folder / "r.mtlx"), out_dir=str(folder)
    )
    assert not imported.has_errors, [d.message for d in imported.diagnostics]
    back = compile_source(Source(str(folder / "back.mat"), imported.text))
    assert back.ok, [d.message for d in back.diagnostics]
    again = back.analysis.typed[0]
    assert again is not None
    return exported.text, again


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(strategies.materials(max_materials=1))
def test_round_trip_through_import_keeps_the_values(text: str) -> None:
    """.mat -> .mtlx -> .mat (matc import) over the exported subset: each
    material's first field's graph, exported as an unlit material's nodegraph, comes
    back as the same values at every fragment (the float64 reference, exactly).
    Not the same GLSL: the names come back as MaterialX's (extract, convert)
    and a swizzle as extracts and a combine; the surface shaders are not in it
    (import maps standard_surface onto its own model, not back to Blinn-Phong)."""
    original = compile_source(Source(str(EXAMPLES / "r.mat"), text))
    typed = original.analysis.typed[0]
    assert typed is not None
    assume(bool(typed.ir.outputs))
    assume("log2(" not in text)  # ln(x) / ln(2) back: equal to rounding (the next test)
    trip = _round_trip(typed, EXAMPLES)
    assume(trip is not None)  # E040 (not in the exported subset), or a constant colour
    assert trip is not None
    event("with nodedefs" if "<nodedef " in trip[0] else "without nodedefs")
    assert np.array_equal(_colour(_unlit(typed)), _colour(trip[1]), equal_nan=True)


def test_trunc_and_log2_round_trip_through_materialx_nodes() -> None:
    """MaterialX has neither: trunc is sign(x) * floor(abs(x)) (exact, -0
    and the integers past 2^23 included), log2 is ln(x) / ln(2), which comes
    back as log(x) / 0.6931471805599453 (equal to float64 rounding, not bit
    for bit)."""
    text = (
        "material T {\n    shading unlit\n    uv = texcoord()\n    x = (uv.x - 0.5) * 1e8\n"
        "    output { color = vec3(trunc(uv.x * 7 - 3.5), trunc(x), log2(uv.y * 8 + 0.5)) }\n}\n"
    )
    typed = _typed(text)
    document = _exported(typed)
    assert problems(document) == ""
    assert "<sign " in document and "<floor " in document and "<absval " in document
    assert '<ln name="ln" type="float">' in document and 'value="0.6931471805599453"' in document
    trip = _round_trip(typed, EXAMPLES)
    assert trip is not None
    ours, back = _colour(_unlit(typed)), _colour(trip[1])
    assert np.array_equal(ours[:, :2], back[:, :2])  # trunc: exact
    np.testing.assert_allclose(ours[:, 2], back[:, 2], rtol=1e-12)  # log2: to rounding


def _unlit(typed: TypedMaterial) -> TypedMaterial:
    outputs = (("color", typed.ir.outputs[0][1]),)
    return TypedMaterial(
        replace(typed.ir, shading="unlit", blend="opaque", cutoff=None, outputs=outputs)
    )


TEXTURES = EXAMPLES / "textures"  # where the generator's texture("wood.png") is


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(custom_programs())
def test_custom_nodes_round_trip_as_nodedefs(program: CustomProgram) -> None:
    """Random custom nodes (generic ports, defaults taken or not, named
    outputs, nested calls, textures in bodies), each call an instance of a
    nodedef MaterialX validates, import back as custom nodes whose material
    has the same values at every fragment (the float64 reference, exactly)."""
    text = called_files(program, libraries=False)["main.mat"]
    original = compile_source(Source(str(TEXTURES / "main.mat"), text))
    assert original.ok, [d.message for d in original.diagnostics]
    typed = original.analysis.typed[0]
    assert typed is not None
    trip = _round_trip(typed, TEXTURES)
    assume(trip is not None)
    assert trip is not None
    nodedefs = trip[0].count("<nodedef ")
    event(f"{min(nodedefs, 4)} nodedefs")
    assert nodedefs <= len(typed.ir.calls)  # once per node, types and body; never more than calls
    assert np.array_equal(_colour(_unlit(typed)), _colour(trip[1]), equal_nan=True)


NESTED = """\
node twice(x: any) -> any {
    t = x + x
    return t
}
node quad(x: float, k: float = 0.5) -> float {
    q = twice(x) * k
    return twice(q)
}
node split(c: vec3) -> (hi: vec3, lo: float) {
    return {
        hi = c * 2
        lo = c.x - 1
    }
}
material M {
    shading unlit
    uv = texcoord()
    s = split(vec3(uv, 0.25))
    output { color = vec3(quad(uv.x), twice(uv.y), s.lo) + twice(s.hi) }
}
"""


def test_custom_nodes_are_nodedefs_and_nodegraphs_callees_first() -> None:
    """Each custom node once per types (twice at float and vec3), its nodegraph
    implementing its nodedef, the callee before its caller; a call is an
    instance naming its nodedef, a node of several outputs a multioutput read
    by output; a default the call took is the nodedef's default."""
    document = _exported(_typed(NESTED))
    assert problems(document) == ""
    order = [line.split('"')[1] for line in document.splitlines() if "<nodedef " in line]
    assert order == [
        "ND_matc_split_multioutput",
        "ND_matc_twice_float",
        "ND_matc_quad_float",
        "ND_matc_twice_vector3",
    ]
    assert '<nodegraph name="NG_matc_quad_float" nodedef="ND_matc_quad_float">' in document
    assert '<input name="k" type="float" value="0.5" />' in document
    assert '<twice name="twice" type="float" nodedef="ND_matc_twice_float">' in document  # in quad
    assert '<split name="split" type="multioutput" nodedef="ND_matc_split_multioutput">' in document
    assert 'nodename="split" output="lo"' in document and 'output="hi"' in document
    trip = _round_trip(_typed(NESTED), EXAMPLES)
    assert trip is not None
    assert "node matc_twice_float(" in _import_text(trip[0]) and "node quad(" in _import_text(
        trip[0]
    )
    assert np.array_equal(_colour(_typed(NESTED)), _colour(trip[1]), equal_nan=True)


def _import_text(document: str) -> str:
    return import_materialx(_graph_only(document), str(EXAMPLES / "r.mtlx")).text


def test_a_std_node_is_a_nodedef_too() -> None:
    """A std node MaterialX has no node for (std/pattern.mat's ramplr) is
    written as a definition like the user's; one MaterialX has stays its node."""
    text = f"{STD}material P {{\n    shading unlit\n    uv = texcoord()\n"
    text += (
        "    output { color = ramplr(vec3(1, 0, 0), vec3(0, 0, 1), uv) + screen(uv.x, 0.5) }\n}\n"
    )
    document = _exported(_typed(text))
    assert problems(document) == ""
    assert '<nodedef name="ND_matc_ramplr_vector3" node="ramplr">' in document
    assert "<screen " in document and "ND_screen" not in document


def test_parity_of_custom_nodes(gl: object) -> None:
    """A material of nested user nodes, a node of several outputs and std
    nodes written as nodedefs (ramplr; splitlr, whose MaterialX namesake
    antialiases: with MaterialX's own nodedef name, ND_splitlr_vector3, its
    generator took its library's and differed by up to 15 steps), drawn from
    MaterialX's GLSL of the exported document (its generator writes each
    nodegraph implementation) and from matc's: the same 8-bit steps."""
    text = STD + NESTED.replace(
        "output { color = vec3(quad(uv.x), twice(uv.y), s.lo) + twice(s.hi) }",
        "output { color = (vec3(quad(uv.x), twice(uv.y), -s.lo) + twice(s.hi)) * 0.2"
        " + ramplr(vec3(0.1), vec3(0.3, 0.2, 0.1), uv)"
        " + splitlr(vec3(0.2), vec3(0.1, 0, 0.3), 0.5, uv) }",
    )
    compilation = compile_source(Source(str(EXAMPLES / "case.mat"), text))
    ours = render(gl, compilation.builds[0].shaders, size=(32, 32))
    document = _exported(_typed(text))
    for name in ("ramplr_vector3", "splitlr_vector3", "quad_float"):
        assert f'<nodedef name="ND_matc_{name}"' in document
    vertex, fragment = generated_glsl(document, "NG_M", "emission_color")
    theirs = draw(gl, vertex, fragment, (32, 32))
    assert np.ptp(theirs[..., :3]) > 0.1
    difference = np.abs(_steps(ours) - _steps(theirs))
    assert float(difference.mean()) <= 0.01 and float(difference.max()) <= 1


def _steps(image: np.ndarray) -> np.ndarray:
    return np.round(np.clip(image[..., :3], 0.0, 1.0) * 255.0)


# test_parity_table prints what test_parity_with_materialx_glsl measures: each
# case is compiled, generated by MaterialX and drawn once (13 s a run less).
@functools.cache
def _parity(gl: object, case: str, width: int) -> tuple[float, float]:
    """Mean and largest difference, in 8-bit steps, of MaterialX's GLSL and
    matc's for one case's material, drawn on a 32 x 32 quad."""
    text = _case_text(case, width)
    compilation = compile_source(Source(str(EXAMPLES / "case.mat"), text))
    ours = render(gl, compilation.builds[0].shaders, size=(32, 32))
    document = _exported(_typed(text))
    vertex, fragment = generated_glsl(document, "NG_Case", "emission_color")
    theirs = draw(gl, vertex, fragment, (32, 32))
    assert np.ptp(theirs[..., :3]) > 0.1, "every case varies across the quad"
    difference = np.abs(_steps(ours) - _steps(theirs))
    return float(difference.mean()), float(difference.max())


DRAWN = sorted(set(CASES) - set(NOT_DRAWN))


@pytest.mark.parametrize("width", [1, 3])
@pytest.mark.parametrize("case", DRAWN)
def test_parity_with_materialx_glsl(gl: object, case: str, width: int) -> None:
    mean, _ = _parity(gl, case, width)
    assert mean <= 1.0


def test_parity_table(gl: object, capsys: pytest.CaptureFixture[str]) -> None:
    """The issue's measure, printed (pytest -s): per node, float and vec3."""
    rows = ["| node | float mean | float max | vec3 mean | vec3 max |", "|---|---|---|---|---|"]
    for case in DRAWN:
        (m1, x1), (m3, x3) = _parity(gl, case, 1), _parity(gl, case, 3)
        rows.append(f"| {case} | {m1:.3f} | {x1:.0f} | {m3:.3f} | {x3:.0f} |")
    with capsys.disabled():
        print("\n" + "\n".join(rows))
