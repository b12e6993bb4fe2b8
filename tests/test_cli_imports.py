"""Imports on the command line (issue 12): depfiles list every imported file
and GNU make rebuilds a material when a library it imports changes; every
command that compiles takes `-I DIR`, and MATC_PATH works; a file of nodes
only is fine for `check` but E005 for `build` and `preview`, with nothing
written."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import EXAMPLES

from matc.cli import main
from matc.imports import std_directory

GRAIN = "/// Twice its input.\nnode grain(x: float) -> float {\n    return x * 2\n}\n"
TINT = 'import "grain.mat"\n\nnode tint(c: vec3) -> vec3 {\n    return c * grain(0.25)\n}\n'
MAIN = (
    'import "lib/tint.mat"\nimport "std/color.mat"\n\n'
    "material Tinted {\n    output { color = tint(vec3(luminance(#336699))) }\n}\n"
)


@pytest.fixture
def project(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """main.mat importing lib/tint.mat, which imports lib/grain.mat, and std/color.mat."""
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "grain.mat").write_text(GRAIN)
    (tmp_path / "lib" / "tint.mat").write_text(TINT)
    (tmp_path / "main.mat").write_text(MAIN)
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MATC_PATH", raising=False)
    return tmp_path


def _rule_words(depfile: Path) -> list[str]:
    head = depfile.read_text().splitlines()[0]
    return head.split(": ", 1)[1].split()


COLOR = os.path.join(std_directory(), "color.mat")


@pytest.mark.parametrize("flag", [["-MD"], ["--depfile", "out/main.d"]])
def test_depfiles_list_every_imported_file(project: Path, flag: list[str]) -> None:
    """Directly or through another library, the standard library's too."""
    assert main(["build", "main.mat", "-o", "out", *flag]) == 0
    words = _rule_words(project / "out" / "main.d")
    assert set(words) == {"main.mat", "lib/tint.mat", "lib/grain.mat", COLOR}
    text = (project / "out" / "main.d").read_text()
    assert "lib/grain.mat:\n" in text  # an empty rule: a deleted library rebuilds


def test_a_file_without_imports_keeps_its_depfile(project: Path) -> None:
    (project / "plain.mat").write_text("material Plain {\n    output { color = #ffffff }\n}\n")
    assert main(["build", "plain.mat", "-o", "out", "-MD"]) == 0
    assert (project / "out" / "plain.d").read_text() == (
        "out/Plain.frag out/Plain.json out/Plain.vert: plain.mat\n\nplain.mat:\n"
    )


def test_an_imported_file_make_cannot_name_is_E032_at_its_import(
    project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(project / "lib" / "grain.mat", project / "a=b.mat")
    (project / "odd.mat").write_text(
        'import "a=b.mat"\n\nmaterial Odd {\n    output { color = vec3(grain(0.5)) }\n}\n'
    )
    assert main(["build", "odd.mat", "-o", "out", "-MD"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("odd.mat:1:8: error[E032]: cannot write the depfile out/odd.d: ")
    assert not (project / "out").exists()


def _make(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    make = shutil.which("make")
    if make is None:
        pytest.fail("GNU make is not installed (apt-get install make)")
    matc = f"{sys.executable} -m matc"
    return subprocess.run(
        [make, f"MATC={matc}", *args], cwd=folder, capture_output=True, text=True, timeout=120
    )


def test_the_examples_makefile_rebuilds_when_an_imported_library_changes(
    project: Path,
) -> None:
    """examples/Makefile as it is, over main.mat and its libraries (in lib/,
    which its wildcard does not build on their own)."""
    shutil.copy(EXAMPLES / "Makefile", project / "Makefile")
    first = _make(project)
    assert first.returncode == 0, first.stderr
    assert (project / "build" / "Tinted.frag").exists()
    assert _make(project, "-q").returncode == 0  # up to date
    for library in ("lib/grain.mat", "lib/tint.mat"):
        time.sleep(0.01)
        os.utime(project / library, None)
        assert _make(project, "-q").returncode == 1, f"touching {library} rebuilds nothing"
        before = (project / "build" / "Tinted.frag").stat().st_mtime_ns
        again = _make(project)
        assert again.returncode == 0, again.stderr
        assert "main.mat -o build" in again.stdout
        assert (project / "build" / "Tinted.frag").stat().st_mtime_ns > before
        assert _make(project, "-q").returncode == 0


def test_a_library_that_stops_compiling_fails_the_make(project: Path) -> None:
    shutil.copy(EXAMPLES / "Makefile", project / "Makefile")
    assert _make(project).returncode == 0
    time.sleep(0.01)
    (project / "lib" / "grain.mat").write_text(GRAIN.replace("x * 2", "x * nope"))
    broken = _make(project)
    assert broken.returncode != 0
    assert "lib/grain.mat:3:16: error[E012]" in broken.stderr, broken.stderr


def test_the_examples_makefile_passes_matcflags(elsewhere: Path) -> None:
    """-I through MATCFLAGS, and a library found there rebuilds when it changes."""
    (elsewhere / "main.mat").unlink()
    shutil.copy(EXAMPLES / "Makefile", elsewhere / "Makefile")
    assert _make(elsewhere).returncode != 0  # far.mat's tint.mat is not found without -I
    built = _make(elsewhere, "MATCFLAGS=-I lib")
    assert built.returncode == 0, built.stderr
    time.sleep(0.01)
    os.utime(elsewhere / "lib" / "grain.mat", None)
    assert _make(elsewhere, "-q", "MATCFLAGS=-I lib").returncode == 1


# ---- -I and MATC_PATH ----


@pytest.fixture
def elsewhere(project: Path) -> Path:
    """main.mat imports "tint.mat", which lies only in lib/: found with -I lib."""
    (project / "far.mat").write_text(MAIN.replace('"lib/tint.mat"', '"tint.mat"'))
    # What the diagram draws of custom nodes is another part of issue 12: this
    # file imports one and calls none.
    (project / "unused.mat").write_text(
        'import "tint.mat"\n\nmaterial Plain {\n    output { color = #ffffff }\n}\n'
    )
    return project


COMMANDS = {
    "check": ["check", "far.mat"],
    "build": ["build", "far.mat", "-o", "out"],
    "preview": ["preview", "far.mat", "-o", "out/far.png", "--size", "8"],
    "view": ["view", "far.mat", "--export", "out/far.html"],
    "graph": ["graph", "unused.mat", "-o", "out/far.dot"],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_that_compiles_takes_dash_I(
    command: str, elsewhere: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = COMMANDS[command]
    assert main(args) == 1
    assert "error[E034]: cannot find 'tint.mat' to import" in capsys.readouterr().err
    assert not (elsewhere / "out").exists()
    assert main([*args, "-I", "lib"]) == 0, capsys.readouterr().err


def test_matc_path_is_searched_after_dash_I(
    elsewhere: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("MATC_PATH", os.pathsep.join(["nowhere", str(elsewhere / "lib")]))
    assert main(["build", "far.mat", "-o", "out"]) == 0, capsys.readouterr().err
    assert (elsewhere / "out" / "Tinted.frag").exists()
    (elsewhere / "first").mkdir()  # -I comes first: a tint.mat there wins
    (elsewhere / "first" / "tint.mat").write_text(TINT.replace("grain(0.25)", "nope"))
    assert main(["check", "far.mat", "-I", "first"]) == 1
    assert "first/tint.mat:4:16: error[E012]" in capsys.readouterr().err


def test_a_dash_I_run_as_a_subprocess(elsewhere: Path) -> None:
    """The flag as the shell passes it, and its help."""
    done = subprocess.run(
        [sys.executable, "-m", "matc", "check", "far.mat", "-I", "lib"],
        capture_output=True,
        text=True,
        cwd=elsewhere,
    )
    assert done.returncode == 0, done.stderr
    for command in COMMANDS:
        shown = subprocess.run(
            [sys.executable, "-m", "matc", command, "--help"], capture_output=True, text=True
        )
        assert "-I DIR" in shown.stdout, command


# ---- a file of nodes only ----


def test_check_of_a_library_is_clean(project: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "lib/grain.mat"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("command", ["build", "preview", "view"])
def test_build_preview_and_view_of_a_library_are_E005(
    command: str, project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = {
        "build": ["build", "lib/tint.mat", "-o", "out", "-MD"],
        "preview": ["preview", "lib/tint.mat", "-o", "out/x.png", "--size", "8"],
        "view": ["view", "lib/tint.mat", "--export", "out/x.html"],
    }[command]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.startswith("lib/tint.mat:1:1: error[E005]: the file defines no material\n")
    assert "note: it holds only custom nodes (tint): a library for other files to import" in err
    assert 'import "tint.mat"' in err
    assert err.count("error[") == 1
    assert not (project / "out").exists()


def test_a_library_among_materials_fails_the_whole_build(
    project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["build", "main.mat", "lib/grain.mat", "-o", "out"]) == 1
    assert "lib/grain.mat:1:1: error[E005]" in capsys.readouterr().err
    assert not (project / "out").exists()
