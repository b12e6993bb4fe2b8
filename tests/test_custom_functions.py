"""Custom nodes as functions (issue 12, readable output), on the GLSL dialects.

A node called more than once with the same optimised body is one function
named after it with its `///` doc; a single call, or one whose body the
optimiser merged with its surroundings, stays inline. The cases (CASES) are
shared with the wgpu targets' modules (test_custom_functions_<target>.py,
each in a pytest process of its own, through tests/custom_function_cases.py). Here: the glsl400 and glsl300es goldens
(tests/golden/custom_*, tests/golden/glsl300es/custom_*, `pytest
--update-golden` rewrites them), validated by glslangValidator and linked by
Mesa, drawn by moderngl against the float64 reference at -O and -O0; the plan
(which calls are functions); determinism across import orders; and the
option that turns functions off.
"""

from __future__ import annotations

import tempfile
from contextlib import chdir
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from conftest import GOLDEN
from fragment_harness import run_fragments
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from numeric_chains import check_material
from shader_tools import glslang_errors, link
from strategies import CustomProgram, Expr, called_files, custom_programs

from matc.backends.functions import plan_functions
from matc.backends.glsl import GlslOptions, generate
from matc.backends.hlsl import generate as generate_hlsl
from matc.backends.wgsl import generate as generate_wgsl
from matc.driver import CompileOptions, MaterialBuild, compile_source
from matc.syntax.source import Source, SourceMap

BLEND_LIBRARY = """\
/// Screen blend: lightens, never darkens.
/// From std/blend.mat's formula.
node screen(a: any, b: any) -> any {
    inverse = (1 - a) * (1 - b)
    return 1 - inverse
}
"""

TINT = """\
/// Blends a colour towards itself times a tint.
node TintBlend(base: vec3, tint: vec3 = #ff8000, amount: float = 0.5) -> vec3 {
    tinted = base * tint
    return lerp(base, tinted, amount)
}
"""

PARAMS = """\
    param p: float = 0.3
    param q: float = 0.6
    param c1: vec3 = #336699
    param c2: vec3 = #b38019
"""

# name -> (the main file, the other files it imports by path)
CASES: dict[str, tuple[str, dict[str, str]]] = {
    "twice": (
        TINT
        + "material custom_twice {\n"
        + PARAMS
        + "    a = TintBlend(c1, amount: p)\n"
        + "    b = TintBlend(c2, amount: q)\n"
        + "    output { color = a + b }\n}\n",
        {},
    ),
    "once": (
        TINT
        + "material custom_once {\n"
        + PARAMS
        + "    a = TintBlend(c1, amount: p)\n"
        + "    output { color = a }\n}\n",
        {},
    ),
    "generic": (
        BLEND_LIBRARY
        + "material custom_generic {\n"
        + PARAMS
        + "    param r: float = 0.1\n"
        + "    param s: float = 0.8\n"
        + "    f = screen(p, q)\n"
        + "    g = screen(r, s)\n"
        + "    output { color = screen(c1, c2) * f + screen(c2 * 0.5, c1 * g) }\n}\n",
        {},
    ),
    "outputs": (
        """\
/// A texel's colour, doubled, and its coverage.
node Split(uv: vec2) -> (rgb: vec3, mask: float) {
    texel = texture("t.png", uv)
    return { rgb = texel.rgb * 2  mask = texel.a * 0.5 }
}

material custom_outputs {
    param p: float = 0.3
    param q: float = 0.6
    blend masked(0.25)
    near = Split(texcoord() * p)
    far = Split(texcoord() * q + 0.5)
    output {
        color = near.rgb * far.mask + far.rgb
        alpha = near.mask + far.mask
    }
}
""",
        {},
    ),
    "nested": (
        BLEND_LIBRARY
        + """\
/// Screens a colour with a tinted copy of itself.
node Glow(c: vec3, tint: vec3, strength: float = 0.5) -> vec3 {
    lit = screen(c, c * tint)
    return lerp(c, lit, strength)
}

material custom_nested {
"""
        + PARAMS
        + "    a = Glow(c1, c2, p)\n"
        + "    b = Glow(c2, c1, q)\n"
        + "    output { color = a * 0.5 + b }\n}\n",
        {},
    ),
    "nested_outputs": (
        BLEND_LIBRARY
        + """\
/// A colour screened with its half, and a level: named outputs, one from a call.
node Pair(c: vec3) -> (lit: vec3, level: float) {
    return { lit = screen(c, c * 0.5)  level = c.x * 2 }
}

material custom_nested_outputs {
"""
        + PARAMS
        + "    one = Pair(c1)\n"
        + "    two = Pair(c2 * p)\n"
        + "    output { color = one.lit * two.level + two.lit * one.level }\n}\n",
        {},
    ),
    "imported": (
        'import "lib/blend.mat"\n\nmaterial custom_imported {\n'
        + PARAMS
        + "    a = screen(c1, c2 * p)\n"
        + "    b = screen(c2, c1 * q)\n"
        + "    output { color = a * b }\n}\n",
        {"lib/blend.mat": "// Blend modes, as layers in a paint program.\n\n" + BLEND_LIBRARY},
    ),
}

# glsl300es's goldens go in a folder of their own; glsl400's at the top, as the examples'.
GLSL_GOLDEN = {"glsl400": GOLDEN, "glsl300es": GOLDEN / "glsl300es"}


def write_case(folder: Path, case: str) -> Path:
    """The case's files under `folder`; the main file's path."""
    text, imported = CASES[case]
    for name, content in imported.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(content)
    main = folder / f"custom_{case}.mat"
    main.write_text(text)
    return main


def compile_case(
    folder: Path, case: str, target: str = "glsl400", optimise: bool = True
) -> tuple[MaterialBuild, SourceMap]:
    """The case's one material, compiled for `target` from files under
    `folder`, and the program's files (what the one-file targets' writers take)."""
    main = write_case(folder, case)
    source = Source(main.name, main.read_text())
    options = CompileOptions(optimise=optimise, check_files=False, target=target)
    with chdir(folder):
        compilation = compile_source(source, options)
    assert compilation.ok, compilation.diagnostics
    (build,) = compilation.builds
    return build, compilation.analysis.sources


def compile_case_text(text: str, target: str = "glsl400") -> tuple[MaterialBuild, SourceMap]:
    """A one-file material's one build for `target` and its files."""
    compilation = compile_source(Source("m.mat", text), CompileOptions(target=target))
    assert compilation.ok, compilation.diagnostics
    return compilation.builds[0], compilation.analysis.sources


def build_case(
    folder: Path, case: str, target: str = "glsl400", optimise: bool = True
) -> MaterialBuild:
    return compile_case(folder, case, target, optimise)[0]


def check_golden(path: Path, text: str, update: bool) -> None:
    if update:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    assert path.exists(), f"no golden {path}: run pytest --update-golden"
    assert text == path.read_text(), f"{path.name} differs from its golden file"


def check_case_against_reference(case: str, run: Any, target: str, folder: Path) -> None:
    """numeric_chains.check_material on the case (-O and -O0), inside `folder`."""
    main = write_case(folder, case)
    with chdir(folder):
        assert check_material(main.read_text(), run, target, dialect=_dialect(target)) > 0


def _dialect(target: str) -> str:
    return target if target in ("glsl400", "glsl300es", "vulkan") else "glsl400"


@pytest.mark.parametrize("target", sorted(GLSL_GOLDEN))
@pytest.mark.parametrize("case", sorted(CASES))
def test_golden_and_valid(
    case: str, target: str, tmp_path: Path, glslang: str, gl: Any, update_golden: bool
) -> None:
    shaders = build_case(tmp_path, case, target).shaders
    for stage, text in (("frag", shaders.fragment), ("vert", shaders.vertex)):
        check_golden(GLSL_GOLDEN[target] / f"custom_{case}.{stage}", text, update_golden)
    assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""
    if target == "glsl400":
        assert link(gl, shaders.vertex, shaders.fragment)


@pytest.mark.parametrize("case", sorted(CASES))
def test_matches_the_reference(case: str, tmp_path: Path, gl: Any) -> None:
    def run(build: MaterialBuild, fragments: Any, scene: Any) -> Any:
        return run_fragments(gl, build.shaders, fragments, scene)

    check_case_against_reference(case, run, "glsl400", tmp_path)


def _function_names(case: str, folder: Path, optimise: bool = True) -> list[str]:
    plan = plan_functions(build_case(folder, case, optimise=optimise).material.ir)
    return [f.wanted for f in plan.functions]


@pytest.mark.parametrize(
    ("case", "functions"),
    [
        ("twice", ["TintBlend"]),
        ("once", []),
        ("generic", ["screen_float", "screen_vec3"]),
        ("outputs", ["Split"]),
        ("nested", ["screen", "Glow"]),
        ("imported", ["screen"]),
        ("nested_outputs", ["screen", "Pair"]),
    ],
)
def test_which_calls_are_functions(case: str, functions: list[str], tmp_path: Path) -> None:
    assert _function_names(case, tmp_path) == functions
    assert _function_names(case, tmp_path, optimise=False) == functions


def test_a_call_the_optimiser_merged_with_another_stays_inline(tmp_path: Path) -> None:
    """screen(p, q) and screen(p * 2, q) share `1 - q` after CSE: neither body
    is the other's any more, so both are inline (and the shader is valid)."""
    text = BLEND_LIBRARY + (
        "material M {\n" + PARAMS + "    output { color = screen(p, q) + screen(p * 2, q) }\n}\n"
    )
    compilation = compile_source(Source("m.mat", text))
    (build,) = compilation.builds
    assert not plan_functions(build.material.ir)
    assert "Custom nodes" not in build.shaders.fragment
    at_o0 = compile_source(Source("m.mat", text), CompileOptions(optimise=False)).builds[0]
    assert [f.wanted for f in plan_functions(at_o0.material.ir).functions] == ["screen"]


def test_functions_off_writes_every_call_inline(tmp_path: Path) -> None:
    build = build_case(tmp_path, "twice")
    inline = generate(
        build.material, Source("custom_twice.mat", ""), "", GlslOptions(functions=False)
    )
    assert "TintBlend" not in inline.fragment
    assert "vec3 TintBlend(vec3 base, float amount) {" in build.shaders.fragment


def test_an_imported_node_s_lines_name_its_file(tmp_path: Path) -> None:
    """Its lines are at the imported file's lines (the library starts with two
    lines of its own), and its doc comes along."""
    fragment = build_case(tmp_path, "imported").shaders.fragment
    doc = "// Screen blend: lightens, never darkens.\n// From std/blend.mat's formula.\n"
    assert doc + "// node screen, blend.mat:5\n" in fragment
    assert "inverse_ = (1.0 - a) * (1.0 - b);  // blend.mat:6\n" in fragment
    assert "1.0 - inverse_;  // blend.mat:7\n" in fragment


def test_the_same_program_with_imports_in_two_orders_writes_the_same_shaders(
    tmp_path: Path,
) -> None:
    library = {
        "lib/a.mat": "/// A.\nnode twice(x: vec3) -> vec3 {\n    return x * 2\n}\n",
        "lib/b.mat": "/// B.\nnode halve(x: vec3) -> vec3 {\n    return x * 0.5\n}\n",
    }
    body = (
        "material M {\n"
        + PARAMS
        + "    output { color = twice(c1) + twice(c2) + halve(c1 * p) + halve(c2 * q) }\n}\n"
    )
    outputs = []
    for first, second in (("a", "b"), ("b", "a")):
        folder = tmp_path / first
        for name, content in library.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(content)
        text = f'import "lib/{first}.mat"\nimport "lib/{second}.mat"\n' + body
        with chdir(folder):
            for target in ("glsl400", "glsl300es", "vulkan"):
                compilation = compile_source(Source("m.mat", text), CompileOptions(target=target))
                shaders = compilation.builds[0].shaders
                outputs.append((target, shaders.fragment, shaders.vertex))
            lean, sources = compilation.builds[0].material, compilation.analysis.sources
            outputs.append(("wgsl", generate_wgsl(lean, sources).text, ""))
            outputs.append(("hlsl", generate_hlsl(lean, sources).text, ""))
    assert outputs[:5] == outputs[5:]
    assert "vec3 twice(vec3 x) {" in outputs[0][1] and "vec3 halve(vec3 x) {" in outputs[0][1]
    assert "fn twice(x: vec3f) -> vec3f {" in outputs[3][1]
    assert "float3 halve(float3 x) {" in outputs[4][1]


WAVE = """\
node Wave(scale: float) -> float {
    uv = texcoord() * scale
    return uv.x * uv.y
}

material M {
    shading unlit
    param p: float = 2
    param q: float = 3
    output { color = vec3(Wave(p), Wave(q), 0.5) }
}
"""


def test_a_texture_coordinate_inside_a_node_is_passed_in(glslang: str) -> None:
    """The one-file targets read it from fs_main's input, so no function reads
    it itself: it is a parameter, named after its kind."""
    shaders = compile_source(Source("m.mat", WAVE)).builds[0].shaders
    assert "float Wave(vec2 texcoord, float scale) {" in shaders.fragment
    assert "vec3(Wave(TexCoord, p), Wave(TexCoord, q), 0.5)" in shaders.fragment
    assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""


@settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(program=custom_programs(), libraries=st.booleans())
def test_random_programs_draw_the_reference_with_their_functions(
    program: CustomProgram, libraries: bool, gl: Any
) -> None:
    """tests/strategies.py's random custom nodes (generic ports, defaults, named
    outputs, nested calls), in one file or each in a library, the colour's
    calls made twice (at other params): the shaders are
    valid (run_fragments asks glslangValidator first) and draw the float64
    reference at -O and -O0, functions and all."""

    def run(build: MaterialBuild, fragments: Any, scene: Any) -> Any:
        return run_fragments(gl, build.shaders, fragments, scene)

    check_random_program(program, libraries, run, "glsl400")


def check_random_program(program: CustomProgram, libraries: bool, run: Any, target: str) -> None:
    """check_material on the program with its colour's calls made twice, its
    files in a folder of their own."""
    files = called_files(_twice(program), libraries)

    def counted(build: MaterialBuild, fragments: Any, scene: Any) -> Any:
        event(f"{len(plan_functions(build.material.ir).functions)} functions")
        return run(build, fragments, scene)

    with tempfile.TemporaryDirectory() as folder:
        for name, text in files.items():
            Path(folder, name).parent.mkdir(parents=True, exist_ok=True)
            Path(folder, name).write_text(text)
        with chdir(folder):
            check_material(files["main.mat"], counted, target, dialect=_dialect(target))


def _twice(program: CustomProgram) -> CustomProgram:
    """The program whose colour adds its own expression over halved params:
    each call is made again at other inputs, so most become functions."""

    def halved(e: Expr) -> Expr:
        if e.kind == "ref":
            return Expr("op", "*", (e, Expr("lit", "0.5")))
        return replace(e, args=tuple(halved(a) for a in e.args))

    color = Expr("op", "+", (program.color, halved(program.color)))
    return replace(program, color=color)


# Node names a target reserves (GLSL's inverse(), WGSL's and HLSL's uniform
# block), and bindings named as the nodes they call.
CLASHES = """\
node inverse(x: vec3) -> vec3 {
    return 1 - x
}

node uniforms(x: vec3) -> vec3 {
    texel = x * 0.5
    return texel + x
}

material M {
    param c1: vec3 = #336699
    param c2: vec3 = #b38019
    inverse = inverse(c1) + inverse(c2)
    uniforms = uniforms(c1) * uniforms(c2 * 0.5)
    output { color = inverse * uniforms }
}
"""


def test_functions_are_named_apart_from_reserved_words_and_bindings(glslang: str) -> None:
    shaders = compile_source(Source("m.mat", CLASHES)).builds[0].shaders
    assert "vec3 inverse_(vec3 x) {" in shaders.fragment  # GLSL's built-in inverse()
    assert "precise vec3 inverse_2 = inverse_(c1) + inverse_(c2);" in shaders.fragment
    assert "precise vec3 uniforms_2 = uniforms(c1) * uniforms(" in shaders.fragment
    assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""
