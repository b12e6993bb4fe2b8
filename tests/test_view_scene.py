"""`matc view` and written scenes: the document lists the scenes the file sees,
the server builds the file's materials in the scene a page picks (from the
compile that document came from), and serves nothing a compile did not make.
The page's picker, gizmos and light controls: tests/test_viewer_browser.py."""

from __future__ import annotations

import http.client
import json
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from matc.view.server import LiveMaterial, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

LAMP = """\
import "lights.mat"

material Clay {
    wood = texture("textures/wood.png")
    output {
        color = wood.rgb
        specular = vec3(0.5)
        shininess = 32
    }
}

scene Lamp {
    dynamic light bulb: point { position = vec3(0.5, 0.5, -2), intensity = 3 }
    light fixed: spot { position = vec3(-0.5, 0.5, -1.5), direction = vec3(0, 0, -1), cone = 40 }
    ambient = 0.05
}

scene Bare {
    light sun: directional { direction = vec3(0, 1, 1) }
    mesh = attributes(normal)
}
"""
LIGHTS = """\
scene Sun {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
}
"""
ELSEWHERE = """\
scene Hidden {
    light far: point { position = vec3(0, 0, -1) }
}
"""


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    shutil.copytree(EXAMPLES / "textures", tmp_path / "textures")
    (tmp_path / "lamp.mat").write_text(LAMP)
    (tmp_path / "lights.mat").write_text(LIGHTS)
    (tmp_path / "elsewhere.mat").write_text(ELSEWHERE)  # not imported: not the page's
    return tmp_path


class Running:
    def __init__(self, server: ViewServer) -> None:
        self.server = server
        self.port = server.server_address[1]

    def get(self, path: str) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        try:
            connection.request("GET", path)
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def document(self, query: str = "") -> dict[str, Any]:
        status, body = self.get("/document" + query)
        assert status == 200, body
        data: dict[str, Any] = json.loads(body)
        return data


@pytest.fixture()
def running(workspace: Path) -> Iterator[Running]:
    server = ViewServer(LiveMaterial(str(workspace / "lamp.mat")), "127.0.0.1", 0).start()
    try:
        yield Running(server)
    finally:
        server.stop()


def _program(document: dict[str, Any]) -> dict[str, Any]:
    (material,) = document["materials"]
    program: dict[str, Any] = material["program"]
    return program


def test_the_document_lists_the_scenes_the_file_sees(running: Running) -> None:
    document = running.document()
    assert document["scene_name"] is None  # the default: the seed's light
    assert [s["name"] for s in document["scenes"]] == ["Lamp", "Bare", "Sun"]  # own, imported
    lamp = document["scenes"][0]
    bulb, fixed = lamp["lights"]
    assert (bulb["name"], bulb["kind"], bulb["dynamic"]) == ("bulb", "point", True)
    fields = {f["name"]: f for f in bulb["fields"]}
    assert list(fields) == ["position", "color", "intensity", "range"]  # the kind's table
    assert fields["position"]["value"] == [0.5, 0.5, -2.0] and fields["position"]["dynamic"]
    assert fields["color"]["color"] and fields["color"]["low"] == 0.0
    assert fields["position"]["low"] is None  # unbounded: JSON has no infinity
    assert not fixed["dynamic"] and not any(f["dynamic"] for f in fixed["fields"])
    assert lamp["ambient"] == {"value": [0.05, 0.05, 0.05], "dynamic": False}
    assert _program(document)["scene_uniforms"] == []
    assert "LightColor" in {u["name"] for u in _program(document)["engine_uniforms"]}


def test_a_picked_scene_rebuilds_the_materials_in_it(running: Running) -> None:
    lamp = running.document("?scene=Lamp")
    assert lamp["ok"] and lamp["scene_name"] == "Lamp"
    program = _program(lamp)
    assert "scene Lamp" in program["fragment"]
    # the dynamic light's fields are uniforms the page sets; the fixed one's are folded
    uniforms = program["scene_uniforms"]
    assert {(u["light"], u["field"]) for u in uniforms} == {
        ("bulb", "position"),
        ("bulb", "color"),
        ("bulb", "intensity"),
        ("bulb", "range"),
    }
    position = next(u for u in uniforms if u["field"] == "position")
    assert position["type"] == "vec3" and position["default"] == [0.5, 0.5, -2.0]
    assert position["name"] in program["fragment"]
    assert not any("fixed" in u["name"] for u in uniforms)
    assert "LightColor" not in program["fragment"]  # the seed's light is not this scene's

    sun = running.document("?scene=Sun")  # an imported scene: a build of its own
    assert sun["scene_name"] == "Sun" and _program(sun)["scene_uniforms"] == []
    assert _program(sun)["fragment"] != program["fragment"]
    assert running.document("?scene=Lamp") == lamp  # built once per compile


def test_a_scene_texture_is_served_as_the_default_documents(running: Running) -> None:
    (sampler,) = _program(running.document("?scene=Lamp"))["samplers"]
    (default,) = _program(running.document())["samplers"]
    assert sampler["url"] == default["url"]
    status, body = running.get("/" + sampler["url"])
    assert status == 200 and body == (EXAMPLES / "textures" / "wood.png").read_bytes()


def test_a_scene_the_material_cannot_be_drawn_in_is_its_diagnostic(running: Running) -> None:
    bare = running.document("?scene=Bare")  # the mesh has no texcoord; the texture reads one
    assert not bare["ok"] and bare["materials"] == [] and bare["scene_name"] == "Bare"
    (error,) = [d for d in bare["diagnostics"] if d["severity"] == "error"]
    assert error["code"] == "E065" and "Bare" in error["message"]
    assert running.document()["ok"]  # the default build is untouched


@pytest.mark.parametrize(
    "name",
    [
        "Hidden",
        "lamp",
        "Lamp%20",
        "../lights.mat",
        "/etc/passwd",
        "Lamp%00",
        "%2e%2e",
        "Sun%2F..%2F",
    ],
)
def test_only_the_scenes_the_compiled_file_sees_are_built(running: Running, name: str) -> None:
    for route in ("/document?scene=", "/events?scene=", "/glsl?material=Clay&scene="):
        status, body = running.get(route + name)
        assert status == 404 and b"<" not in body, (route, name)


def test_the_glsl_400_twin_of_a_scene_build(running: Running) -> None:
    status, body = running.get("/glsl?material=Clay&scene=Lamp")
    assert status == 200
    shaders = json.loads(body)
    assert shaders["fragment"].startswith("#version 400") and "scene Lamp" in shaders["fragment"]
    default = json.loads(running.get("/glsl?material=Clay")[1])
    assert "scene Lamp" not in default["fragment"]


def _events(port: int, query: str) -> Iterator[dict[str, Any]]:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    connection.request("GET", "/events" + query)
    response = connection.getresponse()
    assert response.status == 200
    kind = None
    try:
        while True:
            line = response.readline()
            if not line:
                return
            text = line.decode().rstrip("\n")
            if text.startswith("event: "):
                kind = text[len("event: ") :]
            elif text.startswith("data: ") and kind == "document":
                yield json.loads(text[len("data: ") :])
    finally:
        connection.close()


def _save(path: Path, text: str) -> None:
    temporary = path.with_suffix(".tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


def test_a_scene_stream_rebuilds_in_the_scene_on_every_save(
    running: Running, workspace: Path
) -> None:
    stream = _events(running.port, "?scene=Lamp")
    first = next(stream)
    assert first["scene_name"] == "Lamp"
    _save(workspace / "lamp.mat", LAMP.replace("intensity = 3", "intensity = 7"))
    edited = next(stream)
    assert edited["scene_name"] == "Lamp" and edited["generation"] > first["generation"]
    intensity = next(u for u in _program(edited)["scene_uniforms"] if u["field"] == "intensity")
    assert intensity["default"] == [7.0]
    # a save that removes the scene: the stream goes on with the default's documents
    _save(workspace / "lamp.mat", LAMP.replace("scene Lamp", "scene Renamed"))
    gone = next(stream)
    assert gone["ok"] and gone["scene_name"] is None
    assert "Renamed" in [s["name"] for s in gone["scenes"]]


def test_an_imported_scene_file_that_changes_rebuilds(running: Running, workspace: Path) -> None:
    stream = _events(running.port, "?scene=Sun")
    assert next(stream)["scene_name"] == "Sun"
    _save(workspace / "lights.mat", LIGHTS.replace("light sun", "dynamic light sun"))
    edited = next(stream)
    assert edited["scene_name"] == "Sun"
    assert {u["field"] for u in _program(edited)["scene_uniforms"]} == {
        "direction",
        "color",
        "intensity",
    }


def test_export_carries_a_document_per_scene(workspace: Path) -> None:
    out = workspace / "lamp.html"
    done = subprocess.run(
        [sys.executable, "-m", "matc", "view", str(workspace / "lamp.mat"), "--export", str(out)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    found = re.search(
        r'<script id="matc-boot" type="application/json">(.*?)</script>', out.read_text(), re.S
    )
    assert found is not None
    boot = json.loads(found.group(1).replace("<\\/", "</"))
    scenes = boot["scene_documents"]
    assert sorted(scenes) == ["Bare", "Lamp", "Sun"]
    assert scenes["Lamp"]["scene_name"] == "Lamp" and scenes["Lamp"]["ok"]
    assert "scene Lamp" in _program(scenes["Lamp"])["fragment"]
    assert not scenes["Bare"]["ok"]
    assert boot["document"]["scene_name"] is None
    # node previews are unlit, the same in every scene: only the default carries them
    assert all("program" in n for n in boot["document"]["materials"][0]["nodes"])
    assert not any("program" in n for n in scenes["Lamp"]["materials"][0]["nodes"])


def test_a_scene_mesh_file_is_read_for_what_it_holds(workspace: Path) -> None:
    """As `matc build --scene` does: a mesh file without uv makes the texture's
    read E065; one that cannot be read is its E06x at the scene's `mesh =`."""
    shutil.copyfile(
        Path(__file__).parent / "meshes" / "icosphere_no_uv.ply", workspace / "ball.ply"
    )
    scenes = (
        "scene Ball {\n    light sun: directional { direction = vec3(0, 0, 1) }\n"
        '    mesh = "ball.ply"\n}\n'
        "scene Gone {\n    light sun: directional { direction = vec3(0, 0, 1) }\n"
        '    mesh = "gone.obj"\n}\n'
    )
    (workspace / "lamp.mat").write_text(LAMP + scenes)
    server = ViewServer(LiveMaterial(str(workspace / "lamp.mat")), "127.0.0.1", 0).start()
    try:
        running = Running(server)
        ball = running.document("?scene=Ball")
        assert not ball["ok"]
        assert [d["code"] for d in ball["diagnostics"] if d["severity"] == "error"] == ["E065"]
        gone = running.document("?scene=Gone")
        assert not gone["ok"]
        assert [d["code"] for d in gone["diagnostics"] if d["severity"] == "error"] == ["E060"]
        assert running.get("/ball.ply")[0] == 404  # read to specialise, never served
    finally:
        server.stop()


def test_a_scene_stream_opened_while_the_file_is_broken_waits_for_the_fix(
    running: Running, workspace: Path
) -> None:
    """The page keeps its scene while a save breaks the file (the stream sends
    the diagnostics), and gets the scene's build again once it compiles."""
    _save(workspace / "lamp.mat", LAMP.replace("color = wood.rgb", "color = nope"))
    running.server.live.rebuild()
    assert running.get("/document?scene=Lamp")[0] == 200  # the scene is still written
    assert running.get("/document?scene=Hidden")[0] == 404
    stream = _events(running.port, "?scene=Lamp")
    broken = next(stream)
    assert not broken["ok"] and broken["scene_name"] is None
    assert any(d["code"] == "E012" for d in broken["diagnostics"])
    _save(workspace / "lamp.mat", LAMP)
    fixed = next(stream)
    assert fixed["ok"] and fixed["scene_name"] == "Lamp"


def _matc(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "matc", *args], capture_output=True, text=True, check=False
    )


def test_view_scene_names_the_scene_shown_first(workspace: Path) -> None:
    done = _matc("view", str(workspace / "lamp.mat"), "--scene", "Lapm", "--port", "0")
    assert done.returncode == 1
    assert "error[E056]: --scene Lapm: no scene of that name" in done.stderr
    assert "did you mean 'Lamp'?" in done.stderr
    # as `matc build --scene` does, --scene finds the standard scenes too (e406a8e)
    standard = workspace / "standard.html"
    done = _matc(
        "view", str(workspace / "lamp.mat"), "--scene", "Default", "--export", str(standard)
    )
    assert done.returncode == 0, done.stderr
    found = re.search(
        r'id="matc-boot" type="application/json">(.*?)</script>', standard.read_text()
    )
    assert (
        found is not None and json.loads(found.group(1).replace("<\\/", "</"))["scene"] == "Default"
    )
    out = workspace / "first.html"
    done = _matc("view", str(workspace / "lamp.mat"), "--scene", "Sun", "--export", str(out))
    assert done.returncode == 0, done.stderr
    found = re.search(r'id="matc-boot" type="application/json">(.*?)</script>', out.read_text())
    assert found is not None and json.loads(found.group(1).replace("<\\/", "</"))["scene"] == "Sun"


def test_the_served_page_boots_in_the_scene_asked_for(workspace: Path) -> None:
    live = LiveMaterial(str(workspace / "lamp.mat"), scene="Lamp")
    server = ViewServer(live, "127.0.0.1", 0).start()
    try:
        status, page = Running(server).get("/")
        found = re.search(rb'id="matc-boot" type="application/json">(.*?)</script>', page)
        assert status == 200 and found is not None
        assert json.loads(found.group(1))["scene"] == "Lamp"
    finally:
        server.stop()


def test_the_language_servers_document_in_a_written_scene(workspace: Path) -> None:
    """matc.viewDocument's {"scene": S} (the VS Code preview's picker): the
    text as edited built in S, as /document?scene=S is; a name the text does
    not see, or none, is the default's document."""
    from matc_lsp import view

    path = str(workspace / "lamp.mat")
    text = LAMP.replace("ambient = 0.05", "ambient = 0.25")  # unsaved: the editor's text
    lamp = view.document_for_view(path, text, None, view.view_scene({"scene": "Lamp"}))
    assert lamp["scene_name"] == "Lamp" and lamp["ok"]
    uniforms = _program(lamp)["scene_uniforms"]
    assert {u["light"] for u in uniforms} == {"bulb"}  # the dynamic light's fields
    assert "Light_bulb_position" in _program(lamp)["fragment"]
    assert [s["ambient"]["value"] for s in lamp["scenes"] if s["name"] == "Lamp"] == [[0.25] * 3]
    for scene in ("Hidden", "", None):
        default = view.document_for_view(path, text, None, view.view_scene({"scene": scene}))
        assert default["scene_name"] is None and _program(default)["scene_uniforms"] == []
    assert view.view_scene(None) is None and view.view_scene({"material": "Clay"}) is None
