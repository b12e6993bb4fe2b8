"""Property tests over random materials (tests/strategies.py).

(a) every generated, well-typed material compiles without errors, and its
    shaders pass glslangValidator and link in Mesa with every declared uniform
    and attribute active;
(b) parse -> format_file -> parse gives the same tree, and formatting is
    idempotent (and keeps every comment);
(c) the optimiser and -O0 agree on the value of every constant output field,
    and both builds' GLSL validates and links;
(d) mutated files (a token deleted, names swapped, garbage or non-UTF-8 bytes
    inserted, truncated, emptied, a line duplicated) never crash `matc check`
    or `matc fmt`; every JSON diagnostic points inside the file; the exit status
    is 1 exactly when an error is reported; a mutant that still parses formats
    round-trip.

The bugs found are pinned by strict xfail tests at the end (see their reasons);
the strategies' defaults steer clear of them so the properties above stay
useful.
"""

from __future__ import annotations

import itertools
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from matc import cli
from matc.diagnostics import render_text
from matc.driver import Compilation, CompileOptions, compile_source, load
from matc.evaluate import constant_values
from matc.parser import parse
from matc.printer import format_file
from matc.source import Source
from matc.types import FLOAT32_MIN_NORMAL
from shader_tools import declared, glslang_errors, link
from strategies import EXAMPLES, materials, mutated

SETTINGS = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.function_scoped_fixture,  # capsys is read out in every example
    ],
)
FAST = settings(SETTINGS, max_examples=60)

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


def _check_shaders(compilation: Compilation, gl: Any, glslang: str) -> None:
    for build in compilation.builds:
        fragment, vertex = build.shaders.fragment, build.shaders.vertex
        problems = glslang_errors(glslang, fragment, vertex)
        assert problems == "", problems + "\n" + fragment
        inactive = declared(vertex, fragment) - link(gl, vertex, fragment)
        assert not inactive, f"declared but inactive: {sorted(inactive)}\n{fragment}"


# ---- (a) well-typed materials compile, validate and link ----


def _compiles_validates_links(text: str, folder: Path, gl: Any, glslang: str) -> None:
    compilation = _compile(_write(folder, text))
    assert compilation.ok, "\n".join(_errors(compilation)) + "\n" + text
    assert len(compilation.builds) == _material_count(text)
    _check_shaders(compilation, gl, glslang)


@SETTINGS
@given(text=materials())
def test_generated_materials_compile_validate_and_link(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compiles_validates_links(text, workspace, gl, glslang)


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


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.mat")), ids=lambda p: p.stem)
def test_examples_format_round_trip(path: Path) -> None:
    _round_trips(path.read_text())


# ---- (c) the optimiser agrees with -O0 ----


def _output_values(compilation: Compilation) -> list[dict[str, np.ndarray]]:
    out = []
    for build in compilation.builds:
        material = build.material.ir
        values = constant_values(material.nodes)
        fields = {}
        for name, node in material.outputs:
            value = values[node]
            assert value is not None, f"output {name} of a constant material is not constant"
            fields[name] = value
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
    for fast, slow in zip(_output_values(optimised), _output_values(plain), strict=True):
        assert set(fast) <= set(slow)
        for name in set(slow) - set(fast):
            # the only field the optimiser may add to what dce drops: a specular
            # that folds to 0 takes shininess with it
            assert name in ("specular", "shininess"), name
            assert "specular" not in slow or not np.any(slow["specular"]), (name, slow)
        for name, value in fast.items():
            assert _same(value, slow[name]), f"{name}: {value} (optimised) != {slow[name]} (-O0)"
    _check_shaders(optimised, gl, glslang)
    _check_shaders(plain, gl, glslang)


# ---- (d) mutated files never crash the CLI; diagnostics point inside the file ----


def _assert_inside(text: str, line: int, column: int) -> None:
    lines = text.split("\n")
    assert 1 <= line <= len(lines), (line, len(lines))
    assert 1 <= column <= len(lines[line - 1]) + 1, (line, column, lines[line - 1])


@FAST
@given(data=mutated())
@example(data=b"")
@example(data=b"\xff")
@example(data=b"material")
@example(data=b"material M { output { color = #12345 } }")
def test_mutants_check_cleanly(data: bytes, workspace: Path, capsys: Any) -> None:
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
    if not text.strip() or not data.strip():
        assert status == 1  # an empty file defines no material


# Mutations that keep a file parsing more often than not.
_GENTLE = st.sampled_from(["comment", "duplicate_line", "swap_names", "delete_token"])


@FAST
@given(data=mutated())
def test_parsable_mutants_format_round_trip(data: bytes, workspace: Path, capsys: Any) -> None:
    try:
        text = data.decode("utf-8")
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


# ---- the bugs found, pinned (each passes once its bug is fixed: then drop the xfail) ----


@pytest.mark.xfail(
    strict=True,
    reason="bug 1: a binding named lit, surface_normal, light_dir or view_dir is declared "
    "in main() beside the backend's own local of that name (GLSL redefinition)",
)
@settings(SETTINGS, max_examples=20)
@given(text=materials(bad_names=True))
@example(
    text='material M {\n    lit = texture("textures/wood.png")\n'
    "    output {\n        color = lit\n    }\n}\n"
)
def test_binding_names_that_clash_with_main_locals(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compiles_validates_links(text, workspace, gl, glslang)


@pytest.mark.xfail(
    strict=True,
    reason="bug 2: GLSL 4.00 reserved words missing from matc.backends.names "
    "(samplerBuffer, sampler2DMS, samplerCubeArray, isampler2DArray, image2DArray, ...) "
    "are written as identifiers",
)
@pytest.mark.parametrize("name", ["samplerBuffer", "samplerCubeArray", "image2DArray"])
def test_names_that_are_unlisted_glsl_reserved_words(
    name: str, workspace: Path, gl: Any, glslang: str
) -> None:
    text = (
        f"material M {{\n    param {name}: float = 1\n    shading unlit\n"
        f"    output {{\n        color = {name} * texcoord().x\n    }}\n}}\n"
    )
    _compiles_validates_links(text, workspace, gl, glslang)


@pytest.mark.xfail(
    strict=True,
    reason="bug 3: a param default or masked cutoff that overflows float32 is written as "
    "the GLSL identifier `inf` (or `nan`); glslangValidator rejects the shader",
)
@settings(SETTINGS, max_examples=20)
@given(text=materials(safe_defaults=False))
@example(
    text="material M {\n    param p: float = 1e38 * 10\n    output {\n        color = p\n    }\n}\n"
)
@example(
    text="material M {\n    blend masked(1e38 * 10)\n    output {\n        alpha = 0.5\n    }\n}\n"
)
def test_overflowing_param_defaults_and_cutoffs(
    text: str, workspace: Path, gl: Any, glslang: str
) -> None:
    _compiles_validates_links(text, workspace, gl, glslang)


@pytest.mark.xfail(
    strict=True,
    reason="bug 4: the printer writes a component of an integer literal as `1.r`, which "
    "lexes as the number `1.` then the name `r`: `(1).r` does not round-trip",
)
@settings(FAST, max_examples=30)
@given(text=materials(int_component_base=True))
@example(text="material M {\n    output {\n        color = (1).r\n    }\n}\n")
def test_format_round_trips_components_of_integers(text: str) -> None:
    _round_trips(text)
