"""`matc view FILE.mat --mesh MODEL`: the user's own mesh in the viewer. The
file is read once by preview.mesh_files (fitted, its frame completed) and its
arrays are served as mesh/file.bin, never the file itself; the written scenes
a page picks are built for what it provides. The page draws it (its frame
against `matc preview --mesh`): tests/test_viewer_browser.py."""

from __future__ import annotations

import base64
import http.client
import json
import re
import shutil
import struct
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from matc.preview.mesh_files import read_mesh
from matc.preview.meshes import Mesh
from matc.view.payload import FILE_MESH, MeshFile, pack_mesh, read_mesh_file
from matc.view.server import LiveMaterial, ViewServer

MESHES = Path(__file__).resolve().parent / "meshes"
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

TILES = """\
material Tiles {
    wood = texture("textures/wood.png")
    output {
        color = wood.rgb
        normal = vec3(0.5, 0.6, 1.0)
        specular = vec3(0.5)
    }
}

scene Sun {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
}
"""


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    shutil.copytree(EXAMPLES / "textures", tmp_path / "textures")
    (tmp_path / "tiles.mat").write_text(TILES)
    for name in ("two_parts.gltf", "icosphere_no_uv.ply", "garbage.obj"):
        shutil.copyfile(MESHES / name, tmp_path / name)
    return tmp_path


def _read(path: Path) -> Mesh:
    mesh = read_mesh(str(path))
    assert isinstance(mesh, Mesh), mesh
    return mesh


def _mesh_file(path: Path) -> MeshFile:
    found = read_mesh_file(str(path))
    assert isinstance(found, MeshFile), found
    return found


class Running:
    def __init__(self, workspace: Path, mesh: str | None) -> None:
        mesh_file = None if mesh is None else _mesh_file(workspace / mesh)
        live = LiveMaterial(str(workspace / "tiles.mat"), mesh_file=mesh_file)
        self.server = ViewServer(live, "127.0.0.1", 0).start()

    def get(self, path: str) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.server.server_address[1])
        try:
            connection.request("GET", path)
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def document(self, query: str = "") -> dict[str, Any]:
        status, body = self.get("/document" + query)
        assert status == 200, body
        found: dict[str, Any] = json.loads(body)
        return found


@pytest.fixture()
def served(workspace: Path, request: pytest.FixtureRequest) -> Iterator[Running]:
    running = Running(workspace, getattr(request, "param", "two_parts.gltf"))
    try:
        yield running
    finally:
        running.server.stop()


def _boot(page: bytes) -> dict[str, Any]:
    found = re.search(rb'<script id="matc-boot" type="application/json">(.*?)</script>', page)
    assert found is not None
    boot: dict[str, Any] = json.loads(found.group(1))
    return boot


def test_the_mesh_is_served_as_the_arrays_the_compiler_read(
    served: Running, workspace: Path
) -> None:
    status, body = served.get(f"/mesh/{FILE_MESH}.bin")
    assert status == 200
    mesh = _read(workspace / "two_parts.gltf")
    assert body == pack_mesh(mesh)
    vertices, triangles = struct.unpack("<II", body[:8])
    assert (vertices, triangles) == (47, len(mesh.indices))
    assert len(body) == 8 + vertices * 12 * 4 + triangles * 12
    status, page = served.get("/")
    assert status == 200
    boot = _boot(page)
    assert (boot["mesh"], boot["mesh_file"]) == (FILE_MESH, "two_parts.gltf")  # shown first


@pytest.mark.parametrize(
    "path",
    [
        "/mesh/two_parts.gltf.bin",
        "/mesh/two_parts.bin",
        "/two_parts.gltf",
        "/files/0/two_parts.gltf",
        "/mesh/../two_parts.gltf",
        "/mesh/%2e%2e/two_parts.gltf",
    ],
)
def test_nothing_serves_the_mesh_file_itself(served: Running, path: str) -> None:
    status, _ = served.get(path)
    assert status == 404


@pytest.mark.parametrize("served", [None], indirect=True)
def test_without_mesh_there_is_no_file_mesh(served: Running) -> None:
    status, _ = served.get(f"/mesh/{FILE_MESH}.bin")
    assert status == 404
    assert "mesh_file" not in _boot(served.get("/")[1])


@pytest.mark.parametrize("served", ["icosphere_no_uv.ply"], indirect=True)
def test_a_picked_scene_is_built_for_what_the_mesh_provides(served: Running) -> None:
    """The file has no uv: the texture's read is E065 in the scene (the
    scene's own mesh would have one)."""
    scene = served.document("?scene=Sun")
    assert not scene["ok"] and scene["materials"] == []
    assert [d["code"] for d in scene["diagnostics"]] == ["E065"]


def test_a_scene_build_reads_the_frame_the_mesh_provides(served: Running) -> None:
    """A mesh with uvs and tangents: the normal-mapped material is built for them."""
    (material,) = served.document("?scene=Sun")["materials"]
    assert "VertexTangent" in material["program"]["attributes"]


def _matc(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "matc", "view", *args]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_a_broken_mesh_file_is_its_diagnostic(workspace: Path) -> None:
    done = _matc("tiles.mat", "--mesh", "garbage.obj", "--export", "out.html", cwd=workspace)
    assert done.returncode == 1
    assert "garbage.obj:1:1: error[E062]: no mesh data in garbage.obj" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (workspace / "out.html").exists()
    missing = _matc("tiles.mat", "--mesh", "gone.glb", "--export", "out.html", cwd=workspace)
    assert missing.returncode == 1 and "E060" in missing.stderr


def test_the_exported_page_carries_the_mesh(workspace: Path) -> None:
    done = _matc("tiles.mat", "--mesh", "two_parts.gltf", "--export", "out.html", cwd=workspace)
    assert done.returncode == 0, done.stderr
    boot = _boot((workspace / "out.html").read_bytes())
    assert (boot["mesh"], boot["mesh_file"]) == (FILE_MESH, "two_parts.gltf")
    expected = pack_mesh(_read(workspace / "two_parts.gltf"))
    assert base64.b64decode(boot["meshes"][FILE_MESH]) == expected
    assert "two_parts.gltf" not in json.dumps(boot["document"])  # no path travels
