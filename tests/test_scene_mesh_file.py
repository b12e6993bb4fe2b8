"""#15: a scene that writes `mesh = "model.glb"` is drawn on that file.

`matc preview --scene S` draws S's mesh file (read by preview.mesh_files, as
`--mesh FILE` reads one); `--mesh` on the command line wins. The viewer
serves it as the compile's data (mesh/file.bin), never the raw path:
tests/test_view_mesh.py's style, no browser."""

from __future__ import annotations

import http.client
import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from matc.cli import main
from matc.preview.mesh_files import read_mesh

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


class Served:
    def __init__(self, path: Path, mesh_file: Any = None) -> None:
        from matc.view.server import LiveMaterial, ViewServer

        self.server = ViewServer(LiveMaterial(str(path), mesh_file=mesh_file), "127.0.0.1", 0)
        self.server.start()

    def get(self, path: str) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.server.server_address[1])
        try:
            connection.request("GET", path)
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()


@pytest.fixture()
def served(project: Path) -> Iterator[Served]:
    running = Served(project / "plain.mat")
    try:
        yield running
    finally:
        running.server.stop()


def test_view_serves_a_picked_scene_s_mesh_file_as_its_arrays(
    served: Served, project: Path
) -> None:
    """mesh/file.bin?scene=S: the arrays preview.mesh_files read from S's file
    (what `matc preview --scene S` draws), named in S's entry by its base name
    only; a scene without a file, or one the file does not see, is 404."""
    from matc.preview.meshes import Mesh
    from matc.view.payload import FILE_MESH, pack_mesh

    status, body = served.get(f"/mesh/{FILE_MESH}.bin?scene=OnFile")
    assert status == 200
    mesh = read_mesh(str(project / "model" / "two_parts.gltf"))
    assert isinstance(mesh, Mesh) and body == pack_mesh(mesh)
    status, raw = served.get("/document?scene=OnFile")
    document = json.loads(raw)
    entries = {s["name"]: s["mesh_file"] for s in document["scenes"]}
    assert entries == {"OnFile": "two_parts.gltf", "OnSphere": None}
    assert "model/" not in raw.decode()  # no path travels
    for query in ("?scene=OnSphere", "?scene=Moon", "?scene=", "?scene=../model/two_parts"):
        assert served.get(f"/mesh/{FILE_MESH}.bin{query}")[0] == 404, query
    assert served.get(f"/mesh/{FILE_MESH}.bin")[0] == 404  # no --mesh given
    assert served.get("/model/two_parts.gltf")[0] == 404


def test_view_mesh_on_the_command_line_replaces_the_scene_s(project: Path) -> None:
    """With --mesh FILE every scene is drawn (and built) on FILE: the scene's
    own file is not served."""
    from matc.view.payload import FILE_MESH

    ply = project / "icosphere_no_uv.ply"
    shutil.copyfile(MESHES / "icosphere_no_uv.ply", ply)
    running = Served(project / "plain.mat", _view_mesh(ply))
    try:
        assert running.get(f"/mesh/{FILE_MESH}.bin?scene=OnFile")[0] == 404
        assert running.get(f"/mesh/{FILE_MESH}.bin")[0] == 200
    finally:
        running.server.stop()


def test_a_scene_mesh_outside_the_project_is_never_read(tmp_path: Path) -> None:
    """A scene whose file lies outside the project is E060 in its build, and
    nothing is served for it (nothing reads it)."""
    from matc.view.payload import FILE_MESH

    inside = tmp_path / "project"
    inside.mkdir()
    shutil.copyfile(MESHES / "two_parts.gltf", tmp_path / "outside.gltf")
    text = MATERIAL.replace("model/two_parts.gltf", "../outside.gltf")
    (inside / "plain.mat").write_text(text)
    running = Served(inside / "plain.mat")
    try:
        document = json.loads(running.get("/document?scene=OnFile")[1])
        assert [d["code"] for d in document["diagnostics"]] == ["E060"]
        assert running.get(f"/mesh/{FILE_MESH}.bin?scene=OnFile")[0] == 404
    finally:
        running.server.stop()


def test_the_exported_page_carries_each_scene_s_mesh_file(project: Path) -> None:
    """No server to ask: the page carries S's arrays as boot.meshes["scene:S"]."""
    import base64
    import re

    from matc.view.payload import pack_mesh

    out = project / "out.html"
    assert main(["view", str(project / "plain.mat"), "--export", str(out)]) == 0
    found = re.search(
        rb'<script id="matc-boot" type="application/json">(.*?)</script>', out.read_bytes()
    )
    assert found is not None
    boot = json.loads(found.group(1))
    mesh = read_mesh(str(project / "model" / "two_parts.gltf"))
    assert base64.b64decode(boot["meshes"]["scene:OnFile"]) == pack_mesh(mesh)
    assert "scene:OnSphere" not in boot["meshes"]


def test_the_editor_serves_a_scene_s_mesh_file_from_the_text_as_edited(project: Path) -> None:
    """matc.viewMesh("scene:S", URI) (the VS Code preview): the arrays of the
    file S names in the editor's text, saved or not; a scene without one, an
    unknown one or a text with errors: None (the page keeps the picked mesh)."""
    import base64

    from matc.preview.meshes import Mesh
    from matc.view.payload import pack_mesh
    from matc_lsp import view

    path = str(project / "plain.mat")
    mesh = read_mesh(str(project / "model" / "two_parts.gltf"))
    assert isinstance(mesh, Mesh)
    found = view.scene_mesh_for_view(path, MATERIAL, "scene:OnFile")
    assert found is not None and base64.b64decode(found) == pack_mesh(mesh)
    # the page's name carries the file's base name after the scene's
    assert view.scene_mesh_for_view(path, MATERIAL, "scene:OnFile:two_parts.gltf") == found
    for name in ("scene:OnSphere", "scene:Moon", "scene:", "model/two_parts.gltf"):
        assert view.scene_mesh_for_view(path, MATERIAL, name) is None, name
    assert view.scene_mesh_for_view(path, MATERIAL + "broken {", "scene:OnFile") is None
    assert view.scene_mesh_for_view(path, MATERIAL, "sphere") == view.mesh_base64("sphere")
