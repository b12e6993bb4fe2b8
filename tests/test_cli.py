"""The command line as users and Makefiles use it: outputs, exit codes,
atomicity, determinism, depfiles and incremental rebuilds."""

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

BROKEN = "material Broken {\n    x = nope\n    output { color = x }\n}\n"


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the examples (with their textures) to build in."""
    folder = tmp_path / "examples"
    shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("build"))
    monkeypatch.chdir(folder)
    return folder


def test_build_writes_shaders_and_manifest(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["build", "masks.mat", "-o", "out", "-v"]) == 0
    assert sorted(p.name for p in (workdir / "out").iterdir()) == [
        "RedWood.frag",
        "RedWood.json",
        "RedWood.vert",
    ]
    assert "out/RedWood.frag" in capsys.readouterr().out


def test_build_is_byte_identical_across_runs_and_folders(workdir: Path) -> None:
    assert main(["build", "basic.mat", "materials.mat", "-o", "a"]) == 0
    assert main(["build", "basic.mat", "materials.mat", "-o", "b"]) == 0
    os.chdir(workdir.parent)
    assert main(["build", "examples/basic.mat", "examples/materials.mat", "-o", "examples/c"]) == 0
    for name in os.listdir(workdir / "a"):
        a = (workdir / "a" / name).read_bytes()
        assert a == (workdir / "b" / name).read_bytes()
        if not name.endswith(".json"):  # the manifest's paths are relative to its folder
            assert a == (workdir / "c" / name).read_bytes()


def test_failed_build_leaves_no_output(workdir: Path) -> None:
    (workdir / "broken.mat").write_text(BROKEN)
    assert main(["build", "masks.mat", "broken.mat", "-o", "out"]) == 1
    assert not (workdir / "out").exists()


def test_failed_build_keeps_previous_output(workdir: Path) -> None:
    assert main(["build", "masks.mat", "-o", "out"]) == 0
    before = (workdir / "out" / "RedWood.frag").read_bytes()
    (workdir / "masks.mat").write_text(BROKEN.replace("Broken", "RedWood"))
    assert main(["build", "masks.mat", "-o", "out"]) == 1
    assert (workdir / "out" / "RedWood.frag").read_bytes() == before
    assert not [p for p in (workdir / "out").iterdir() if p.name.startswith(".matc-")]


def test_print_shows_the_fragment_shader(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["build", "--print", "masks.mat"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("#version 400") and "void main()" in out
    assert not list(workdir.glob("*.frag"))


def test_material_option(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["build", "materials.mat", "--material", "Gold", "-o", "out"]) == 0
    assert sorted(p.stem for p in (workdir / "out").iterdir()) == ["Gold"] * 3
    assert main(["build", "materials.mat", "--material", "Silver", "-o", "out2"]) == 1
    err = capsys.readouterr().err
    assert "error[E029]: no material named 'Silver' (found: Gold, Glass, Emissive)" in err


def test_check_exit_status(workdir: Path) -> None:
    (workdir / "broken.mat").write_text(BROKEN)
    assert main(["check", "masks.mat"]) == 0
    assert main(["check", "broken.mat"]) == 1
    assert main(["check", "missing.mat"]) == 1
    assert main(["check", "."]) == 1  # a folder is a diagnostic, not a traceback


def test_usage_errors_exit_2() -> None:
    for argv in (["build"], ["frobnicate"], ["build", "--no-such-flag", "x.mat"], []):
        with pytest.raises(SystemExit) as exit_info:
            main(argv)
        assert exit_info.value.code == 2


def test_whole_process_never_prints_a_traceback(workdir: Path) -> None:
    (workdir / "bad.mat").write_bytes(b"material \xff\x00 { output { color = \n")
    done = subprocess.run(
        [sys.executable, "-m", "matc", "build", "bad.mat"], capture_output=True, text=True
    )
    assert done.returncode == 1
    assert "Traceback" not in done.stderr and "error[E004]" in done.stderr


def test_depfile_lists_the_mat_file_and_textures(workdir: Path) -> None:
    assert main(["build", "basic.mat", "-o", "out", "--depfile", "out/basic.d"]) == 0
    rule = (workdir / "out" / "basic.d").read_text().splitlines()[0]
    targets, prerequisites = rule.split(": ")
    assert targets.split() == ["out/Stone.frag", "out/Stone.json", "out/Stone.vert"]
    imported = [os.path.join(std_directory(), name) for name in ("normal.mat", "math.mat")]
    assert prerequisites.split() == sorted(
        [
            "basic.mat",
            *imported,  # basic.mat imports std/normal.mat, which imports std/math.mat
            "textures/stone_diffuse.png",
            "textures/stone_normal.png",
            "textures/stone_specular.png",
        ]
    )
    assert main(["build", "basic.mat", "-o", "out", "-MD"]) == 0
    assert (workdir / "out" / "basic.d").read_text().startswith("out/Stone.frag out/Stone.json")
    assert main(["build", "basic.mat", "-o", "out", "-MD", "-MT", "stamp"]) == 0
    assert (workdir / "out" / "basic.d").read_text().startswith("stamp: basic.mat ")


def test_same_material_in_two_files_is_an_error(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy("masks.mat", "copy.mat")
    assert main(["build", "masks.mat", "copy.mat", "-o", "out"]) == 1
    assert "error[E028]: material 'RedWood' is also defined in masks.mat" in capsys.readouterr().err
    assert not (workdir / "out").exists()


def test_optimiser_off_still_builds(workdir: Path) -> None:
    assert main(["build", "-O0", "math_nodes.mat", "-o", "o0"]) == 0
    assert main(["build", "math_nodes.mat", "-o", "o2"]) == 0
    unfolded = (workdir / "o0" / "Procedural.frag").read_text()
    folded = (workdir / "o2" / "Procedural.frag").read_text()
    assert "matc_log(9.0)" in unfolded and "matc_log(9.0)" not in folded


def _mtimes(folder: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in folder.iterdir()}


def test_make_rebuilds_only_what_a_texture_touches(workdir: Path) -> None:
    matc = shutil.which("matc", path=os.path.dirname(sys.executable))
    assert matc, "the matc console script is not installed beside the interpreter"
    make = ["make", "-s", f"MATC={matc}"]
    subprocess.run(make, check=True, capture_output=True)
    # Sources long ago; outputs later, and after the std/ files examples import
    # (the package's, not copied); then the texture, still in the past.
    newest = max(p.stat().st_mtime for p in Path(std_directory()).glob("*.mat"))
    now = time.time()
    outputs, texture = newest + (now - newest) / 3, newest + 2 * (now - newest) / 3
    for path in workdir.rglob("*"):
        stamp = outputs if path.parent.name == "build" else outputs - 100
        os.utime(path, (stamp, stamp))
    before = _mtimes(workdir / "build")
    os.utime(workdir / "textures" / "mask.png", (texture, texture))
    done = subprocess.run([*make, "--debug=b"], check=True, capture_output=True, text=True)
    after = _mtimes(workdir / "build")
    changed = sorted(name for name in after if after[name] != before.get(name))
    # masks.mat and masks_blend.mat read the mask; nothing else is rebuilt.
    assert changed == [
        "RedWood.frag",
        "RedWood.json",
        "RedWood.vert",
        "RedWoodScreen.frag",
        "RedWoodScreen.json",
        "RedWoodScreen.vert",
        "masks.d",
        "masks.stamp",
        "masks_blend.d",
        "masks_blend.stamp",
    ]
    assert "masks.mat" in done.stdout or "masks" in done.stdout
    nothing = subprocess.run(make, check=True, capture_output=True, text=True)
    assert _mtimes(workdir / "build") == after, nothing.stdout


def test_fmt_check_and_rewrite(workdir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fmt", "--check", *sorted(str(p.name) for p in workdir.glob("*.mat"))]) == 0
    messy = workdir / "messy.mat"
    messy.write_text("material M{x=1+2 // c\noutput{color=x}}\n")
    assert main(["fmt", "--check", "messy.mat"]) == 1
    assert main(["fmt", "messy.mat"]) == 0
    assert messy.read_text() == (
        "material M {\n    x = 1 + 2  // c\n    output {\n        color = x\n    }\n}\n"
    )
    assert main(["fmt", "--check", "messy.mat"]) == 0
    (workdir / "broken.mat").write_text("material {")
    assert main(["fmt", "broken.mat"]) == 1
    assert (workdir / "broken.mat").read_text() == "material {"
    capsys.readouterr()


def test_the_compiler_does_not_import_pygls() -> None:
    compiler = Path(__file__).resolve().parent.parent / "compiler"
    for module in compiler.rglob("*.py"):
        assert "pygls" not in module.read_text(), module
