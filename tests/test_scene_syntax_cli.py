"""`matc build --scene` and `matc check --scene` (issue 15): one variant per
material and scene, named NAME.SCENE.*, for every target; `--scene all`; the
standard scenes by name; an unknown scene is E056 and nothing is written."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from matc.cli import main
from matc.imports import std_directory

LIB = """\
scene Lamp {
    light a: point { position = vec3(0, 1, 1), intensity = 3 }
}

scene Flat {
    light sun: directional { direction = vec3(0, 0, 1) }
    camera = orthographic
}
"""
MATERIALS = """\
import "lib.mat"

material Red {
    output { color = vec3(0.8, 0.1, 0.1) specular = 0.5 }
}

material Blue {
    output { color = vec3(0.1, 0.1, 0.8) }
}
"""


@pytest.fixture
def work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "lib.mat").write_text(LIB)
    (tmp_path / "m.mat").write_text(MATERIALS)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


def test_one_variant_per_material_and_scene(work: Path) -> None:
    assert main(["build", "m.mat", "--scene", "Lamp", "--scene", "Flat", "-o", "out"]) == 0
    assert _files(work / "out") == sorted(
        f"{m}.{s}.{e}"
        for m in ("Red", "Blue")
        for s in ("Lamp", "Flat")
        for e in ("frag", "vert", "json")
    )


@pytest.mark.parametrize(
    ("target", "extensions"),
    [
        ("glsl300es", ("frag", "vert", "json")),
        ("wgsl", ("wgsl", "json")),
        ("hlsl", ("hlsl", "json")),
        ("vulkan", ("frag", "vert", "json", "frag.spv", "vert.spv")),
    ],
)
def test_every_target_names_its_variants_alike(
    work: Path, target: str, extensions: tuple[str, ...]
) -> None:
    args = ["build", "m.mat", "--material", "Red", "--scene", "Lamp", "--target", target]
    assert main([*args, "-o", "out"]) == 0
    assert _files(work / "out") == sorted(f"Red.Lamp.{e}" for e in extensions)


def test_variants_are_deterministic(work: Path) -> None:
    for out in ("a", "b"):
        assert main(["build", "m.mat", "--scene", "all", "-o", out]) == 0
    assert _files(work / "a") == _files(work / "b")
    for name in _files(work / "a"):
        assert (work / "a" / name).read_bytes() == (work / "b" / name).read_bytes(), name


def test_all_is_every_scene_of_the_program_but_the_standard_ones(work: Path) -> None:
    assert main(["build", "m.mat", "--material", "Blue", "--scene", "all", "-o", "out"]) == 0
    assert {name.split(".")[1] for name in _files(work / "out")} == {"Lamp", "Flat"}
    (work / "m.mat").write_text('import "std/scenes.mat"\n' + MATERIALS)
    assert main(["build", "m.mat", "--material", "Blue", "--scene", "all", "-o", "std"]) == 0
    scenes = {name.split(".")[1] for name in _files(work / "std")}
    assert scenes == {
        "Lamp",
        "Flat",
        "Default",
        "Sun",
        "SunAndSky",
        "SunOrthographic",
        "Studio",
        "StudioSun",
    }


def test_the_standard_scenes_are_found_by_name(work: Path) -> None:
    args = ["build", "m.mat", "--material", "Blue", "--scene", "Default", "-o", "out"]
    assert main([*args, "--depfile", "out.d"]) == 0
    assert _files(work / "out") == ["Blue.Default.frag", "Blue.Default.json", "Blue.Default.vert"]
    # the variant depends on the file it came from
    assert os.path.join(std_directory(), "scenes.mat") in (work / "out.d").read_text()


def test_a_scene_of_the_program_comes_before_a_standard_one(work: Path) -> None:
    (work / "lib.mat").write_text(LIB + "scene Sun { camera = orthographic }\n")
    assert main(["check", "m.mat", "--scene", "Sun"]) == 0  # no clash with std's Sun


def test_an_unknown_scene_writes_nothing(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (work / "other.mat").write_text("material Other { output { color = vec3(1) } }\n")
    args = ["build", "other.mat", "m.mat", "--scene", "Lamp", "-o", "out"]
    assert main(args) == 1  # other.mat has no Lamp: m.mat's variants are not written either
    err = capsys.readouterr().err
    assert "other.mat:1:1: error[E056]: --scene Lamp: no scene of that name" in err
    assert _files(work / "out") == []
    assert main(["build", "m.mat", "--scene", "Lmap", "-o", "out"]) == 1
    assert "help: did you mean 'Lamp'?" in capsys.readouterr().err
    assert _files(work / "out") == []


def test_without_scene_a_scene_block_changes_no_output(work: Path) -> None:
    (work / "plain.mat").write_text(MATERIALS.replace('import "lib.mat"\n', ""))
    assert main(["build", "plain.mat", "-o", "plain"]) == 0
    (work / "plain.mat").write_text(MATERIALS.replace('import "lib.mat"\n', "") + "\n" + LIB)
    assert main(["build", "plain.mat", "-o", "scenes"]) == 0
    assert _files(work / "plain") == [
        "Blue.frag",
        "Blue.json",
        "Blue.vert",
        "Red.frag",
        "Red.json",
        "Red.vert",
    ]
    for name in _files(work / "plain"):
        assert (work / "plain" / name).read_bytes() == (work / "scenes" / name).read_bytes()


def test_check_with_a_scene_checks_the_specialisation(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (work / "lib.mat").write_text(
        LIB + "scene Bare { light a: point {} mesh = attributes(normal) }\n"
    )
    (work / "uv.mat").write_text(
        'import "lib.mat"\nmaterial Uv { output { color = vec3(texcoord(), 0) } }\n'
    )
    assert main(["check", "uv.mat"]) == 0
    assert main(["check", "uv.mat", "--scene", "Lamp"]) == 0
    assert main(["check", "uv.mat", "--scene", "Bare"]) == 1
    assert "error[E065]" in capsys.readouterr().err
    assert main(["check", "uv.mat", "--scene", "Nope"]) == 1
    assert "error[E056]" in capsys.readouterr().err


def test_a_file_of_scenes_only_has_nothing_to_build(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", "lib.mat"]) == 0
    assert main(["build", "lib.mat", "-o", "out"]) == 1
    assert "it holds only scenes (Lamp, Flat)" in capsys.readouterr().err


def test_mtlx_takes_no_scene(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["build", "m.mat", "--scene", "Lamp", "--target", "mtlx", "-o", "out"]) == 2
    assert "--scene does not apply to --target mtlx" in capsys.readouterr().err


MESHES = Path(__file__).resolve().parent / "meshes"


def test_a_scene_s_mesh_file_says_what_the_mesh_provides(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A .ply without uvs: a material reading texcoord cannot be drawn with it (E065)."""
    shutil.copy(MESHES / "icosphere_no_uv.ply", work)  # a mesh file lies in the project
    scene = 'scene Ico { light a: point {} mesh = "icosphere_no_uv.ply" }\n'
    (work / "uv.mat").write_text(scene + "material Uv { output { color = vec3(texcoord(), 0) } }\n")
    (work / "flat.mat").write_text(scene + "material Flat { output { color = vec3(1) } }\n")
    assert main(["check", "flat.mat", "--scene", "Ico"]) == 0
    assert main(["check", "uv.mat", "--scene", "Ico"]) == 1
    assert "error[E065]" in capsys.readouterr().err


def test_a_broken_mesh_file_is_reported_at_the_scene(
    work: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(MESHES / "garbage.obj", work)
    text = 'scene Bad {\n    mesh = "garbage.obj"\n}\n'
    (work / "bad.mat").write_text(text + "material M { output { color = vec3(1) } }\n")
    assert main(["build", "bad.mat", "--scene", "Bad", "-o", "out"]) == 1
    err = capsys.readouterr().err
    assert "bad.mat:2:5: error[E062]" in err and "garbage.obj" in err
    assert _files(work / "out") == []


def test_fmt_formats_scene_blocks(work: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fmt", "--check", "lib.mat"]) == 0  # LIB is canonical
    (work / "messy.mat").write_text("scene S{light a:point{intensity=2,}camera=orthographic}\n")
    assert main(["fmt", "messy.mat"]) == 0
    assert (work / "messy.mat").read_text() == (
        "scene S {\n    light a: point { intensity = 2 }\n    camera = orthographic\n}\n"
    )
    assert main(["fmt", "--check", "messy.mat"]) == 0
