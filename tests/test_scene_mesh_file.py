"""#15: a scene that writes `mesh = "model.glb"` is drawn on that file.

`matc preview --scene S` draws S's mesh file (read by preview.mesh_files, as
`--mesh FILE` reads one); `--mesh` on the command line wins. The viewer
serves it as the compile's data (mesh/file.bin), never the raw path:
tests/test_view_mesh.py's style, no browser."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from matc.cli import main

MESHES = Path(__file__).resolve().parent / "meshes"

MATERIAL = """\
material Plain {
    output {
        color = vec3(0.8, 0.4, 0.2)
        specular = vec3(0.5)
    }
}

scene OnFile {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
    mesh = "model/two_parts.gltf"
}

scene OnSphere {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
}
"""


@pytest.fixture()
def project(tmp_path: Path) -> Path:
    (tmp_path / "model").mkdir()
    shutil.copyfile(MESHES / "two_parts.gltf", tmp_path / "model" / "two_parts.gltf")
    (tmp_path / "plain.mat").write_text(MATERIAL)
    return tmp_path


def _preview(project: Path, name: str, *extra: str) -> np.ndarray:
    out = project / f"{name}.png"
    args = ["preview", str(project / "plain.mat"), "-o", str(out), "--size", "64", *extra]
    assert main(args) == 0
    return np.asarray(Image.open(out).convert("RGB"), dtype=np.int16)


def test_preview_draws_the_scene_s_mesh_file(
    project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The scene's file, relative to the .mat file: the same image as
    --mesh FILE (the same lights), unlike the built-in sphere's."""
    on_file = _preview(project, "scene", "--scene", "OnFile")
    gltf = str(project / "model" / "two_parts.gltf")
    given = _preview(project, "given", "--scene", "OnSphere", "--mesh", gltf)
    sphere = _preview(project, "sphere", "--scene", "OnSphere")
    assert np.array_equal(on_file, given)
    assert np.abs(on_file - sphere).max() > 64  # two quads, not a ball
    assert capsys.readouterr().err == ""


def test_mesh_on_the_command_line_wins(project: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--mesh sphere under a scene whose mesh is a file draws the sphere, and
    says nothing about it."""
    chosen = _preview(project, "chosen", "--scene", "OnFile", "--mesh", "sphere")
    sphere = _preview(project, "sphere", "--scene", "OnSphere")
    assert np.array_equal(chosen, sphere)
    assert capsys.readouterr().err == ""


PBR = """\
material Gold {
    shading pbr
    output {
        base_color = vec3(1.0, 0.78, 0.34)
        metallic = 1
        roughness = 0.3
    }
}
"""

STANDARD = ["Default", "Sun", "SunAndSky", "SunOrthographic", "Studio", "StudioSun"]


def test_the_editor_s_scene_picker_lists_the_standard_scenes(tmp_path: Path) -> None:
    """The VS Code preview's picker (matc.viewDocument's "scenes", server side):
    std/scenes.mat's scenes after the file's own, as `matc view --scene`'s
    page lists them; picking Studio builds in it and its environment's data
    is served (matc.viewEnvironment); an unknown name is the default's."""
    from matc_lsp import view

    path = str(tmp_path / "gold.mat")
    own = PBR + "\nscene Mine {\n    light sun: directional { direction = vec3(0, 1, 0) }\n}\n"
    names = [s["name"] for s in view.document_for_view(path, own)["scenes"]]
    assert names == ["Mine", *STANDARD]
    studio = view.document_for_view(path, PBR, None, "Studio")
    assert studio["ok"] and studio["scene_name"] == "Studio"
    assert [s["name"] for s in studio["scenes"]] == STANDARD
    data = view.environment_for_view(path, PBR, "environment/Studio.bin")
    assert data is not None and len(data) > 1000
    assert view.environment_for_view(path, PBR, "environment/Moon.bin") is None
    assert view.document_for_view(path, PBR, None, "Moon")["scene_name"] is None


UV_MATERIAL = """\
material Ramp {
    output {
        color = vec3(texcoord(), 0.5)
        specular = vec3(0.5)
    }
}
"""


def _view_mesh(path: Path) -> Any:
    from matc.view.payload import MeshFile, read_mesh_file

    found = read_mesh_file(str(path))
    assert isinstance(found, MeshFile), found
    return found


def test_view_mesh_without_a_scene_checks_the_file_s_attributes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`matc view --mesh FILE`, no scene picked: a material reading uvs the
    file lacks is E065 as `matc preview --mesh FILE` says it (before, the
    default's shaders were drawn with uvs of 0); a file with uvs draws."""
    from matc.view.server import LiveMaterial

    mat = tmp_path / "ramp.mat"
    mat.write_text(UV_MATERIAL)
    ply = tmp_path / "icosphere_no_uv.ply"
    shutil.copyfile(MESHES / "icosphere_no_uv.ply", ply)
    live = LiveMaterial(str(mat), mesh_file=_view_mesh(ply))
    assert not live.snapshot.ok
    (line,) = live.snapshot.diagnostics
    assert line.startswith(f"{mat}:3:22: error[E065]: texcoord() reads the mesh's texture")
    assert f"scene Default with --mesh {ply}'s mesh has none" in line
    document = json.loads(live.snapshot.document)
    assert [d["code"] for d in document["diagnostics"]] == ["E065"]
    assert document["materials"] == []
    gltf = tmp_path / "two_parts.gltf"
    shutil.copyfile(MESHES / "two_parts.gltf", gltf)
    assert LiveMaterial(str(mat), mesh_file=_view_mesh(gltf)).snapshot.ok
    assert LiveMaterial(str(mat)).snapshot.ok  # the built-in meshes have uvs
    # the exported page: the same diagnostic, exit 1, nothing written
    out = tmp_path / "out.html"
    assert main(["view", str(mat), "--mesh", str(ply), "--export", str(out)]) == 1
    err = capsys.readouterr().err
    assert "error[E065]" in err and "Traceback" not in err and not out.exists()
    preview = main(["preview", str(mat), "--mesh", str(ply), "-o", str(tmp_path / "x.png")])
    assert preview == 1 and capsys.readouterr().err == err  # preview says the same
