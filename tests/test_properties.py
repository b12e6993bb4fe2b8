"""Property tests over random materials (tests/strategies.py).

(a) every generated, well-typed material compiles without errors; its shaders
    pass glslangValidator and link in Mesa; nothing they declare goes unread;
    and when no value is known at compile time (every literal a param), Mesa
    finds every declared uniform and attribute active;
(b) parse -> format_file -> parse gives the same tree, formatting is
    idempotent and keeps every comment;
(c) the optimiser and -O0 agree on the value of every constant output field
    (the components the shading reads), and both builds validate and link;
(d) mutated files (a token deleted, names swapped, garbage or non-UTF-8 bytes
    inserted, truncated, emptied, a line duplicated, a comment inserted) never
    crash `matc check` or `matc fmt`; every JSON diagnostic points inside the
    file; the exit status is 1 exactly when an error is reported; a mutant that
    still parses formats round-trip; the same for files with custom nodes
    (tests/strategies.py: custom_texts), whose imports and twins are
    tests/test_custom_nodes_fuzz.py's.
Also: overflowing param defaults and cutoffs are errors (not broken GLSL); odd
file names (spaces, quotes, unicode) compile; and the generator is checked to
draw every node, port, field and blend mode of the language tables.

MATC_PROPERTY_SCALE=N runs N times the examples. Timings: about 20 s at 1 (two
cores), about 6 min at 15.

The bugs these properties found are fixed; the tests at the end keep their
reproducers (and the strategies' switches that provoke them) as regressions.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import strategies
from hypothesis import HealthCheck, Phase, assume, event, example, given, settings
from hypothesis import strategies as st
from shader_tools import declared, glslang_errors, link
from strategies import EXAMPLES, materials, mutated

from matc import cli
from matc.diagnostics import render_text
from matc.driver import Compilation, CompileOptions, compile_source, load
from matc.evaluate import constant_values
from matc.ir.nodes import CALLABLE
from matc.ir.shading import BLEND_MODES, SHADING_MODELS
from matc.ir.types import FLOAT32_MIN_NORMAL, promote_array
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import LINE_BREAK, Source

# MATC_PROPERTY_SCALE=10 runs ten times the examples (a longer hunt for bugs).
SCALE = max(1, int(os.environ.get("MATC_PROPERTY_SCALE", "1")))
SETTINGS = settings(
    max_examples=40 * SCALE,
    deadline=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.function_scoped_fixture,  # capsys is read out afresh in every example
    ],
)
FAST = settings(SETTINGS, max_examples=60 * SCALE)  # the tests that run no GLSL tools
# Regressions of fixed bugs: a few examples each.
REGRESSION = settings(SETTINGS, max_examples=20, phases=[Phase.explicit, Phase.generate])

_counter = itertools.count()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with `textures` -> examples/textures, where the .mat files go."""
    folder = tmp_path_factory.mktemp("props")
    os.symlink(EXAMPLES / "textures", folder / "textures", target_is_directory=True)
    return folder


def _write(folder: Path, data: str | bytes) -> Path:
    path = folder / f"m{next(_counter)}.mat"
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


def _compile(path: Path, optimise: bool = True) -> Compilation:
    source, problem = load(str(path))
    assert problem is None
    return compile_source(source, CompileOptions(optimise=optimise))


def _errors(compilation: Compilation) -> list[str]:
    source = compilation.analysis.source
    return [render_text(source, d) for d in compilation.diagnostics if d.is_error]


def _material_count(text: str) -> int:
    return len(parse(Source("count.mat", text)).tree.materials)


def _unread(vertex: str, fragment: str) -> set[str]:
    """Uniforms and inputs of either stage that its code never mentions."""
    unread = set()
    for stage in (vertex, fragment):
        code = [line.split("//")[0] for line in stage.splitlines()]
        for index, line in enumerate(code):
            words = line.split(";")[0].split()
            if len(words) >= 3 and words[0] in ("uniform", "in"):
                others = "\n".join(code[:index] + code[index + 1 :])
                if not re.search(rf"\b{re.escape(words[2])}\b", others):
                    unread.add(words[2])
    return unread


def _check_shaders(
    compilation: Compilation, gl: Any, glslang: str, every_input_active: bool
) -> None:
    """glslangValidator accepts both stages, Mesa links them, and nothing declared
    goes unread in the text. With `every_input_active`, also as Mesa sees it:
    asked where no value is known at compile time, because Mesa also drops
    inputs that constant values make irrelevant in ways matc does not fold
    (texcoord().x - texcoord().x, say)."""
    for build in compilation.builds:
        fragment, vertex = build.shaders.fragment, build.shaders.vertex
        problems = glslang_errors(glslang, fragment, vertex)
        assert problems == "", problems + "\n" + fragment
        active = link(gl, vertex, fragment)
        unread = _unread(vertex, fragment)
        assert not unread, f"declared but never read: {sorted(unread)}\n{vertex}\n{fragment}"
        if every_input_active:
            inactive = declared(vertex, fragment) - active
            assert not inactive, f"declared but inactive: {sorted(inactive)}\n{fragment}"


def _compiles_validates_links(
    text: str, folder: Path, gl: Any, glslang: str, every_input_active: bool = False
) -> None:
    compilation = _compile(_write(folder, text))
    assert compilation.ok, "\n".join(_errors(compilation)) + "\n" + text
    assert len(compilation.builds) == _material_count(text)
    _check_shaders(compilation, gl, glslang, every_input_active)


# ---- the generator draws the whole language ----


def test_generator_covers_the_language() -> None:
    """The strategies know every callable node with its ports, every shading model
    with its fields and what they accept, and every blend mode."""
    assert set(CALLABLE) == strategies.NODES_DRAWN
    for name, ports in strategies.PORTS_DRAWN.items():
        assert tuple(p.name for p in CALLABLE[name].ports) == ports, name
    assert {n for n in CALLABLE if CALLABLE[n].arity_variadic} == {"vec2", "vec3", "vec4"}
    assert set(SHADING_MODELS) == set(strategies.SHADING_FIELDS)
    for model, fields in strategies.SHADING_FIELDS.items():
        assert {(f.name, f.accepts) for f in SHADING_MODELS[model].fields} == set(fields)
    assert set(BLEND_MODES) == set(strategies.BLENDS_DRAWN)
    assert strategies.TEXTURE_FILES, "no textures in examples/textures"


# ---- (a) well-typed materials compile, validate and link ----


@SETTINGS
@given(text=materials())
def test_generated_materials_compile_validate_and_link(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compiles_validates_links(text, workspace, gl, glslang)


@SETTINGS
@given(text=materials(lift_literals=True))
@example(  # `.b` of texcoord promoted to vec3 is its padding 0: texcoord is not read
    text="material A {\n    a = (K_0)\n    param K_0: vec3 = #000\n"
    "    output { normal = (vec2(((min((a), y: (texcoord()))).b))) }\n}\n"
)
def test_every_input_is_active_when_no_value_is_known(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    """Every literal is a param (a uniform) and no value is read twice, so Mesa
    can fold nothing away: all that is declared must be active."""
    _compiles_validates_links(text, workspace, gl, glslang, every_input_active=True)


@SETTINGS
@given(text=materials(safe_defaults=False))
@example(text="material M {\n    param p: float = 1e38 * 10\n    output { color = p }\n}\n")
@example(text="material M {\n    blend masked(1e38 * 10)\n    output { alpha = 0.5 }\n}\n")
def test_overflowing_defaults_and_cutoffs_are_errors(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    """A param default or cutoff may overflow the 32-bit range: that is E025 or
    E027 (GLSL has no literal for it), never a shader that does not compile."""
    compilation = _compile(_write(workspace, text))
    if compilation.ok:
        _check_shaders(compilation, gl, glslang, every_input_active=False)
    else:
        codes = {d.code for d in compilation.diagnostics if d.is_error}
        assert codes <= {"E025", "E027"}, "\n".join(_errors(compilation))


def _odd_name(extra: str) -> st.SearchStrategy[str]:
    letters = "ab.-_ #$%&'()*+,;=@[]^`{}~é中\u00a0" + extra
    return st.text(letters, min_size=1, max_size=8).filter(lambda n: n not in (".", ".."))


def _compile_with_file_names(
    folder: Path, mat_name: str, texture_name: str, gl: Any, glslang: str
) -> None:
    """A .mat and two textures, one of them under an odd name, in a fresh folder."""
    here = folder / f"odd{next(_counter)}"
    here.mkdir()
    shutil.copy(EXAMPLES / "textures" / "wood.png", here / texture_name)
    shutil.copy(EXAMPLES / "textures" / "checker.png", here / "zz checker.png")
    text = (
        f'material M {{\n    output {{ color = texture("{texture_name}")'
        ' * texture("zz checker.png") }\n}\n'
    )
    path = here / f"{mat_name}.mat"
    path.write_text(text)
    compilation = _compile(path)
    assert compilation.ok, "\n".join(_errors(compilation))
    _check_shaders(compilation, gl, glslang, every_input_active=True)


@SETTINGS
@given(mat_name=_odd_name('\\"'), texture_name=_odd_name("\\"))
def test_odd_file_names(
    mat_name: str, texture_name: str, workspace: Path, gl: Any, glslang: str
) -> None:
    """Paths end up in GLSL comments (and sampler names): any name must do."""
    assume(texture_name != "zz checker.png")
    _compile_with_file_names(workspace, mat_name, texture_name, gl, glslang)


# ---- (b) the formatter round-trips ----


def _comment_words(text: str) -> list[str]:
    return sorted("".join(c.text.split()) for c in parse(Source("c.mat", text)).tree.comments)


def _round_trips(text: str) -> None:
    first = parse(Source("a.mat", text))
    assert first.diagnostics == ()
    formatted = format_file(first.tree, text)
    second = parse(Source("b.mat", formatted))
    assert second.diagnostics == (), f"formatted text does not parse:\n{formatted}"
    assert second.tree == first.tree, f"the tree changed:\n{text}\n---\n{formatted}"
    assert format_file(second.tree, formatted) == formatted, "formatting is not idempotent"
    assert _comment_words(formatted) == _comment_words(text), "a comment was lost or changed"


@FAST
@given(text=materials())
def test_format_round_trips(text: str) -> None:
    _round_trips(text)


@FAST
@given(text=strategies.custom_texts())
def test_files_with_custom_nodes_format_round_trip(text: str) -> None:
    _round_trips(text)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.mat")), ids=lambda p: p.stem)
def test_examples_format_round_trip(path: Path) -> None:
    _round_trips(path.read_text())


# ---- (c) the optimiser agrees with -O0 ----


def _read_values(compilation: Compilation) -> list[dict[str, np.ndarray]]:
    """Each material's output fields: the components its shading reads (a wider
    value is cut, a narrower one promoted), from the reference evaluator."""
    out = []
    for build in compilation.builds:
        material = build.material.ir
        model = SHADING_MODELS[material.shading]
        values = constant_values(material.nodes)
        fields = {}
        for name, node in material.outputs:
            value = values[node]
            assert value is not None, f"output {name} of a constant material is not constant"
            spec = model.field(name)
            assert spec is not None
            fields[name] = promote_array(value.reshape(-1)[: spec.width], spec.width)
        out.append(fields)
    return out


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(
        np.all(np.isclose(a, b, rtol=1e-6, atol=FLOAT32_MIN_NORMAL, equal_nan=True))
    )


@SETTINGS
@given(text=materials(constant_only=True))
def test_optimiser_agrees_with_O0(text: str, workspace: Path, gl: Any, glslang: str) -> None:
    path = _write(workspace, text)
    optimised, plain = _compile(path, optimise=True), _compile(path, optimise=False)
    assert optimised.ok and plain.ok, "\n".join(_errors(optimised)) + "\n" + text
    for fast, slow in zip(_read_values(optimised), _read_values(plain), strict=True):
        assert set(fast) == set(slow), "the two builds keep different fields"
        for name, value in fast.items():
            assert _same(value, slow[name]), f"{name}: {value} (-O) != {slow[name]} (-O0)\n{text}"
    _check_shaders(optimised, gl, glslang, every_input_active=False)
    _check_shaders(plain, gl, glslang, every_input_active=False)


_ISSUE_10_CLAMP = (
    "material M {\n    v = vec4(1, 1, 1, texcoord().x)\n    output { color = v }\n}\n",
    "material M {\n    v = vec4(1, 1, 1, texcoord().x)\n    output { color = v }\n"
    "    u = clamp(1, v)\n    w = clamp(1, 0, v)\n    z = clamp(v, v)\n}\n",
)


def _shaders(compilation: Compilation) -> list[str]:
    """Each build's stages without comments (they name the file and the lines)."""
    return [
        re.sub(r"//[^\n]*", "", b.shaders.vertex + b.shaders.fragment) for b in compilation.builds
    ]


def _lean_ir(compilation: Compilation) -> list[object]:
    """Each build's optimised IR as the expression of each output field, without
    names, spans and node order (a constant an unused binding folds to may be
    the one shared with an equal value an output reads, and lend it its name)."""
    out: list[object] = []
    for build in compilation.builds:
        material = build.material.ir
        texts: list[str] = []
        for n in material.nodes:  # arguments come first
            args = ", ".join(texts[a] for a in n.args)
            texts.append(f"{n.op}:{n.width}:{n.value}:{n.attr}({args})")
        out.append((material.shading, sorted((f, texts[n]) for f, n in material.outputs)))
    return out


@FAST
@given(pair=strategies.with_unused_nodes())
@example(pair=_ISSUE_10_CLAMP)
def test_unused_nodes_over_narrowed_values_change_nothing(
    pair: tuple[str, str], workspace: Path
) -> None:
    """Bindings no output reads, over values that narrowing cuts (vectors read in
    part, whose read part is constant), compile, and change nothing: not the
    shaders at -O0, not the optimised IR at -O (issue 10: clamp(1, v) crashed dce)."""
    live, full = pair
    paths = _write(workspace, live), _write(workspace, full)
    plain, extended = (_compile(path, optimise=False) for path in paths)
    assert plain.ok and extended.ok, "\n".join(_errors(extended)) + "\n" + full
    assert _shaders(plain) == _shaders(extended), full
    plain, extended = (_compile(path) for path in paths)
    assert plain.ok and extended.ok, "\n".join(_errors(extended)) + "\n" + full
    assert _lean_ir(plain) == _lean_ir(extended), full


# ---- (d) mutated files never crash the CLI; diagnostics point inside the file ----


def _assert_inside(text: str, line: int, column: int) -> None:
    lines = LINE_BREAK.split(text)  # "\n", "\r\n" or a lone "\r", as matc counts lines
    assert 1 <= line <= len(lines), (line, len(lines))
    assert 1 <= column <= len(lines[line - 1]) + 1, (line, column, lines[line - 1])


@FAST
@given(data=mutated())
@example(data=b"")
@example(data=b"\xff")
@example(data=b"material")
@example(data=b"material M { output { color = #12345 } }")
def test_mutants_check_cleanly(data: bytes, workspace: Path, capsys: Any) -> None:
    _check_cleanly(data, workspace, capsys)


@FAST
@given(data=mutated(strategies.custom_texts()))
def test_mutants_of_files_with_custom_nodes_check_cleanly(
    data: bytes, workspace: Path, capsys: Any
) -> None:
    """Their imports are tests/test_custom_nodes_fuzz.py's."""
    _check_cleanly(data, workspace, capsys)


def _check_cleanly(data: bytes, workspace: Path, capsys: Any) -> None:
    """`matc check` exits 0 or 1, as its JSON diagnostics say, each inside the file."""
    path = str(_write(workspace, data))
    capsys.readouterr()
    status = cli.main(["check", path])
    assert status in (0, 1)
    capsys.readouterr()
    json_status = cli.main(["check", "--diagnostics-format", "json", path])
    captured = capsys.readouterr()
    assert json_status == status
    diagnostics = json.loads(captured.err)
    text = data.decode("utf-8", errors="replace")
    for d in diagnostics:
        assert 0 <= d["start"] <= d["end"] <= len(text), d
        _assert_inside(text, d["line"], d["column"])
        _assert_inside(text, d["end_line"], d["end_column"])
        for related in d["related"]:
            _, line, column = related["location"].rsplit(":", 2)
            _assert_inside(text, int(line), int(column))
    has_error = any(d["severity"] == "error" for d in diagnostics)
    assert status == (1 if has_error else 0), diagnostics
    if not data.strip():
        assert status == 1  # an empty file defines no material


@FAST
@given(data=mutated())
def test_parsable_mutants_format_round_trip(data: bytes, workspace: Path, capsys: Any) -> None:
    _mutant_formats(data, workspace, capsys)


@FAST
@given(data=mutated(strategies.custom_texts()))
def test_parsable_mutants_with_custom_nodes_format_round_trip(
    data: bytes, workspace: Path, capsys: Any
) -> None:
    _mutant_formats(data, workspace, capsys)


def _mutant_formats(data: bytes, workspace: Path, capsys: Any) -> None:
    try:
        text: str | None = data.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is not None and parse(Source("m.mat", text)).diagnostics == ():
        event("mutant parses")
        _round_trips(text)
    else:
        event("mutant does not parse")
    # and through the CLI: fmt never crashes; after a clean fmt, fmt --check passes
    path = str(_write(workspace, data))
    capsys.readouterr()
    status = cli.main(["fmt", path])
    assert status in (0, 1)
    if status == 0:
        assert cli.main(["fmt", "--check", path]) == 0
    capsys.readouterr()


# ---- regressions: the bugs these properties found, with their reproducers ----


@pytest.mark.parametrize(("mat_name", "texture_name"), [("m", "wood\\"), ("new\nline", "w.png")])
def test_file_names_that_break_glsl_comments(
    mat_name: str, texture_name: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compile_with_file_names(workspace, mat_name, texture_name, gl, glslang)


def _assert_every_input_active(text: str, folder: Path, gl: Any) -> None:
    """No allowance for known bugs: everything declared is read and active."""
    compilation = _compile(_write(folder, text))
    assert compilation.ok, "\n".join(_errors(compilation))
    for build in compilation.builds:
        fragment, vertex = build.shaders.fragment, build.shaders.vertex
        assert not _unread(vertex, fragment)
        assert declared(vertex, fragment) <= link(gl, vertex, fragment)


@REGRESSION
@given(text=materials(bad_names=True))
@example(
    text="material M {\n    param samplerBuffer: float = 1\n"
    "    output {\n        color = samplerBuffer * texcoord().x\n    }\n}\n"
)
@example(
    text="material M {\n    image2DArray = texcoord().x\n"
    "    output {\n        color = image2DArray\n    }\n}\n"
)
def test_names_that_are_unlisted_glsl_reserved_words(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compiles_validates_links(text, workspace, gl, glslang)


@pytest.mark.parametrize("value", ["(1).r", "(65504).rrrr.yxwx", ".5 / (123456789).x"])
def test_format_round_trips_components_of_integers(value: str) -> None:
    """Bug 2 (fixed): `(1).r` was printed `1.r`, which lexes as `1.` then `r`."""
    _round_trips(f"material M {{\n    output {{\n        shininess = {value}\n    }}\n}}\n")


def _trailing_comments(text: str) -> list[str]:
    """The comments that follow code on their line (whitespace ignored)."""
    out = []
    for comment in parse(Source("t.mat", text)).tree.comments:
        line_start = text.rfind("\n", 0, comment.span.start) + 1
        before = text[line_start : comment.span.start].strip()
        if before and not before.startswith(("//", "/*")):
            out.append("".join(comment.text.split()))
    return sorted(out)


@REGRESSION
@given(text=materials())
@example(text="material M {\n    x = (1)  // c\n    output { color = x }\n}\n")
@example(text="material M {\n    output {\n        color = 1\n    }  // d\n}\n")
def test_format_keeps_trailing_comments_on_their_line(text: str) -> None:
    formatted = format_file(parse(Source("a.mat", text)).tree, text)
    assert _trailing_comments(formatted) == _trailing_comments(text), formatted


def test_texture_with_its_own_uv_needs_no_texcoord(workspace: Path, gl: Any) -> None:
    text = (
        "material M {\n    output {\n"
        '        color = texture("textures/wood.png", uv: vec2(0.5))\n    }\n}\n'
    )
    _assert_every_input_active(text, workspace, gl)


def test_absorbing_constant_with_an_overflowing_operand(workspace: Path) -> None:
    text = (
        "material M {\n    shading unlit\n    blend translucent\n    output {\n"
        "        color = 1\n        alpha = power(10, 400) * 0 + 1\n    }\n}\n"
    )
    path = _write(workspace, text)
    fast = _read_values(_compile(path, optimise=True))
    slow = _read_values(_compile(path, optimise=False))
    assert _same(fast[0]["alpha"], slow[0]["alpha"]), (fast, slow)
    param = "material M {\n    param p: float = power(10, 400) * 0\n    output { color = p }\n}\n"
    assert _compile(_write(workspace, param)).ok


@pytest.mark.parametrize(
    "fields",
    ["color = vec2(0.5, texcoord().x).x", "color = 1  specular = vec4(1, 1, 1, texcoord().x)"],
)
def test_inputs_in_unread_components_are_not_declared(
    fields: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _assert_every_input_active(f"material M {{\n    output {{ {fields} }}\n}}\n", workspace, gl)


@pytest.mark.parametrize(
    "color",
    ["lerp(texcoord().x, 0.5, 1)", "lerp(0.5, texcoord().x, 0)", "clamp(texcoord().x, 0.5, 0.5)"],
)
def test_inputs_decided_away_by_a_constant_are_not_declared(
    color: str, workspace: Path, gl: Any, glslang: str
) -> None:
    text = f"material M {{\n    shading unlit\n    output {{\n        color = {color}\n    }}\n}}\n"
    _assert_every_input_active(text, workspace, gl)
