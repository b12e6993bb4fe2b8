"""Cold start (issue 16): `matc build` and `matc check` of the examples load only
what they use, and the lexer's saved terminal table is the grammar's.

The timing is bench/cold_start.py's (a benchmark, never a timed test); this
module holds the import structure that the timing depends on, so a module
that starts importing numpy or Lark on the success path fails here."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import EXAMPLES, example_files

from matc.syntax import lexer

# Each command's success path imports none of these (a texture's image is
# read by the preview and the viewer, not by build; Lark only for a syntax
# error; Graphviz, moderngl and the language server only for their commands).
FORBIDDEN = ("lark", "PIL", "graphviz", "moderngl", "pygls", "lsprotocol", "matc_lsp")

# Runs one command in a fresh interpreter and prints the top-level packages it
# loaded (json), after the command's own output.
RUNNER = """\
import json, sys
from matc.cli import main
status = main(sys.argv[1:])
print(json.dumps([status, sorted(sys.modules)]))
"""
# What `matc check` needs of a compile is its analysis: no optimiser, no
# backend, and it writes nothing (tempfile, with shutil, is for writing).
NOT_FOR_CHECK = (
    "matc.passes",
    "matc.backends.glsl",
    "matc.backends.wgsl",
    "matc.backends.hlsl",
    "tempfile",
)


def _modules(args: list[str], cwd: Path) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", RUNNER, *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    status, modules = json.loads(done.stdout.splitlines()[-1])
    assert status == 0, done.stderr
    return set(modules)


def _loaded(args: list[str], cwd: Path) -> set[str]:
    """The top-level packages the command loaded."""
    return {name.split(".")[0] for name in _modules(args, cwd)}


@pytest.mark.parametrize("example", [p.name for p in example_files()])
def test_build_and_check_load_only_what_they_use(example: str, tmp_path: Path) -> None:
    assert _loaded(["build", example, "-o", str(tmp_path)], EXAMPLES) & set(FORBIDDEN) == set()
    checked = _modules(["check", example], EXAMPLES)
    assert {name.split(".")[0] for name in checked} & set(FORBIDDEN) == set()
    assert {n for n in checked if n.startswith(NOT_FOR_CHECK)} == set()


# What `matc check` of a file without scenes needs of them: nothing (the scene
# tables, the variants and the specialiser load where a scene is written or named).
NOT_WITHOUT_SCENES = ("matc.ir.scene", "matc.variants", "matc.specialise", "matc.resolve.scene")


def test_a_check_without_scenes_loads_no_scene_module() -> None:
    checked = _modules(["check", "basic.mat"], EXAMPLES)
    assert {n for n in checked if n.startswith(NOT_WITHOUT_SCENES)} == set()


# What a build without scenes writes needs none of a scene's shader code either.
SCENE_BACKENDS = (
    "matc.backends.scene_lighting",
    "matc.backends.scene_environment",
    "matc.backends.glsl.scene",
)


def test_a_build_without_scenes_loads_no_scene_module(tmp_path: Path) -> None:
    built = _modules(["build", "basic.mat", "-o", str(tmp_path)], EXAMPLES)
    assert {n for n in built if n.startswith(NOT_WITHOUT_SCENES + SCENE_BACKENDS)} == set()


def test_the_command_line_names_the_glsl_dialects() -> None:
    """matc.backends names them for the command line without importing the backend."""
    from matc import backends
    from matc.backends.glsl import DEFAULT_TARGET, TARGETS

    assert tuple(TARGETS) == backends.GLSL_TARGETS
    assert backends.DEFAULT_TARGET == DEFAULT_TARGET in TARGETS


def test_the_runner_sees_an_import() -> None:
    """The check above can fail: `matc fmt --check` of a file reads the
    grammar's operator precedence through Lark."""
    assert "lark" in _loaded(["fmt", "--check", "basic.mat"], EXAMPLES)


def test_the_saved_terminals_are_the_grammars(update_golden: bool) -> None:
    from matc.syntax.parser_lark import terminal_table

    text = lexer.grammar_text()
    expected = lexer.table_json(terminal_table(lexer.grammar()), text)
    path = Path(lexer._grammar_path(lexer.TERMINALS_FILE))
    if update_golden:
        path.write_text(expected, encoding="utf-8")
    assert path.read_text(encoding="utf-8") == expected
    assert lexer.terminals() == terminal_table(lexer.grammar())


def test_an_edited_grammar_is_read_through_lark() -> None:
    """A table saved for other grammar text is not used (then `terminals` asks Lark)."""
    text = lexer.grammar_text()
    assert lexer._saved_terminals(text) is not None
    assert lexer._saved_terminals(text + "\n// edited\n") is None
    saved = json.loads(Path(lexer._grammar_path(lexer.TERMINALS_FILE)).read_text())
    assert saved["grammar"] == lexer.checksum(text)


# ---- texture files: a plain PNG is judged without Pillow ----

_MODES = ["1", "L", "P", "RGB", "RGBA", "LA", "I;16"]


def _png(tmp_path: Path, mode: str, **save: object) -> bytes:
    from PIL import Image

    path = tmp_path / f"{mode.replace(';', '_')}.png"
    Image.new(mode, (5, 3)).save(path, **save)  # type: ignore[arg-type]
    return path.read_bytes()


@pytest.mark.parametrize("mode", _MODES)
def test_a_plain_png_passes_without_pillow(mode: str, tmp_path: Path) -> None:
    from matc.preview import probe, textures

    for save in ({}, {"optimize": True}, {"bits": 4} if mode == "P" else {}):
        path = tmp_path / "t.png"
        path.write_bytes(_png(tmp_path, mode, **save))
        assert probe._plain_png(str(path)) and textures.probe(str(path)) is None


def test_whatever_passes_without_pillow_pillow_reads(tmp_path: Path) -> None:
    """Every one-byte change and every truncation of a PNG: where the plain
    check says yes, Pillow's verify says yes too (else Pillow gives the
    message, as before)."""
    from matc.preview import probe, textures

    data = _png(tmp_path, "RGB")
    path = tmp_path / "m.png"
    mutants = [data[:cut] for cut in range(len(data))]
    mutants += [data[:i] + bytes([data[i] ^ 0x41]) + data[i + 1 :] for i in range(len(data))]
    passed = 0
    for mutant in mutants:
        path.write_bytes(mutant)
        if probe._plain_png(str(path)):
            passed += 1
            assert textures.probe(str(path)) is None, mutant
        assert probe.probe(str(path)) == textures.probe(str(path))
    assert passed < len(mutants) // 4  # the CRCs catch nearly every change


def test_a_png_with_other_chunks_goes_to_pillow(tmp_path: Path) -> None:
    from PIL import PngImagePlugin

    from matc.preview import probe

    info = PngImagePlugin.PngInfo()
    info.add_itxt("Comment", "an iTXt chunk")
    path = tmp_path / "i.png"
    path.write_bytes(_png(tmp_path, "RGB", pnginfo=info))
    assert not probe._plain_png(str(path)) and probe.probe(str(path)) is None


def test_the_float32_limits_are_numpys() -> None:
    import numpy as np

    from matc.ir import types

    assert float(np.finfo(np.float32).max) == types.FLOAT32_MAX
    assert float(np.finfo(np.float32).tiny) == types.FLOAT32_MIN_NORMAL


def test_a_broken_table_is_read_through_lark(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A missing, unreadable or foreign terminals.json: the terminals come from Lark."""
    from matc.syntax.parser_lark import terminal_table

    text = lexer.grammar_text()
    for content in (None, "[1, 2]", "{not json", '{"grammar": "crc32:0"}'):
        path = tmp_path / lexer.TERMINALS_FILE
        if content is not None:
            path.write_text(content, encoding="utf-8")
        monkeypatch.setattr(lexer, "_grammar_path", lambda name: str(tmp_path / name))
        assert lexer._saved_terminals(text) is None
    assert terminal_table(lexer.grammar()) == lexer.terminals()
