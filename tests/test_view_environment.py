"""`matc view` and a scene's environment (image-based light): the document
describes it, a pbr program built in it carries what the page binds (its
cube map's layout and URL, the matrix, the background's shaders), the server
sends the data only for a scene the compiled file sees whose build binds it
(the bytes `matc build --scene` writes), an exported page carries it, and a
change of the environment's image rebuilds. The page's frames against `matc
preview --scene Studio`: tests/test_viewer_browser.py."""

from __future__ import annotations

import base64
import http.client
import json
import re
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from matc.environment import environment_files, prefiltered
from matc.view.server import LiveMaterial, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

TEXT = """\
material Copper {
    shading pbr
    output {
        base_color = vec3(0.95, 0.64, 0.54)
        metallic = 1
        roughness = 0.35
    }
}

material Clay {
    output { color = vec3(0.8) }
}

scene Studio2 {
    environment: studio { rotation = 30 }
    exposure = dynamic(0.5)
    output = ldr(aces, srgb)
}

scene Sky {
    dynamic environment: "sky.hdr" { intensity = 2 }
}

scene Lamp {
    light bulb: point { position = vec3(0, 1, 2) }
}
"""


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    (tmp_path / "lit.mat").write_text(TEXT)
    shutil.copyfile(EXAMPLES / "environments" / "sky.hdr", tmp_path / "sky.hdr")
    return tmp_path


class Running:
    def __init__(self, server: ViewServer) -> None:
        self.server = server

    def get(self, path: str) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection(
            "127.0.0.1", self.server.server_address[1], timeout=60
        )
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
def running(workspace: Path) -> Iterator[Running]:
    server = ViewServer(LiveMaterial(str(workspace / "lit.mat")), "127.0.0.1", 0).start()
    try:
        yield Running(server)
    finally:
        server.stop()


def _programs(document: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {m["name"]: m["program"] for m in document["materials"]}


def _scene(running: Running, name: str) -> Any:
    snapshot = running.server.live.snapshot
    return next(s for s in snapshot.compilation.analysis.scenes if s.name == name)


def test_the_document_describes_each_scenes_environment_and_exposure(running: Running) -> None:
    scenes = {s["name"]: s for s in running.document()["scenes"]}
    studio = scenes["Studio2"]
    assert studio["exposure"] == {"value": [0.5], "dynamic": True}
    assert studio["environment"]["source"] == "studio"
    fields = {f["name"]: f for f in studio["environment"]["fields"]}
    assert fields["rotation"]["value"] == [30.0] and not fields["rotation"]["dynamic"]
    assert (fields["rotation"]["low"], fields["rotation"]["high"]) == (-360.0, 360.0)
    assert fields["intensity"]["low"] == 0.0 and fields["intensity"]["high"] is None
    assert scenes["Sky"]["environment"]["source"] == "sky.hdr"
    assert all(f["dynamic"] for f in scenes["Sky"]["environment"]["fields"])
    assert scenes["Lamp"]["environment"] is None
    assert scenes["Lamp"]["exposure"] == {"value": [0.0], "dynamic": False}


def test_a_pbr_program_in_the_scene_carries_what_the_page_binds(running: Running) -> None:
    programs = _programs(running.document("?scene=Studio2"))
    assert "environment" not in programs["Clay"]  # blinn_phong ignores the environment
    copper = programs["Copper"]
    environment = copper["environment"]
    assert environment["url"] == "environment/Studio2.bin"
    assert (environment["matrix"], environment["sampler"]) == (
        "EnvironmentMatrix",
        "EnvironmentSpecular",
    )
    assert environment["unit"] == len(copper["samplers"])  # after the material's textures
    assert (environment["rotation"], environment["intensity"], environment["exposure"]) == (
        30.0,
        1.0,
        0.5,
    )
    mips = environment["mips"]
    assert [m["size"] for m in mips] == [64, 32, 16, 8, 4]
    assert all(m["face_bytes"] == m["size"] ** 2 * 8 for m in mips)  # RGBA16F
    assert mips[-1]["offset"] + 6 * mips[-1]["face_bytes"] == environment["bytes"]
    assert "EnvironmentMatrix" in {u["name"] for u in copper["engine_uniforms"]}
    assert {u["name"]: u["field"] for u in copper["scene_uniforms"]} == {
        "SceneExposure": "exposure"
    }
    sky = _programs(running.document("?scene=Sky"))["Copper"]
    assert {u["field"] for u in sky["scene_uniforms"]} == {"environment_intensity"}
    assert "environment" not in _programs(running.document())["Copper"]  # the default


@pytest.mark.parametrize(("scene", "tonemap"), [("Studio2", "aces"), ("Sky", None)])
def test_the_background_shaders_are_valid_glsl_es(
    running: Running, tmp_path: Path, scene: str, tonemap: str | None
) -> None:
    """glslang on the background's two stages (GLSL ES 3.00); the output stage
    is the material's (Studio2's ACES + sRGB; Sky writes none)."""
    background = _programs(running.document(f"?scene={scene}"))["Copper"]["environment"][
        "background"
    ]
    assert ("matc_output_stage" in background["fragment"]) == (tonemap is not None)
    for stage, suffix in (("vertex", "vert"), ("fragment", "frag")):
        path = tmp_path / f"background.{suffix}"
        path.write_text(background[stage])
        done = subprocess.run(
            ["glslangValidator", str(path)], capture_output=True, text=True, check=False
        )
        assert done.returncode == 0, done.stdout + done.stderr


def test_the_data_is_served_only_for_a_scene_whose_build_binds_it(running: Running) -> None:
    """The same bytes `matc build --scene` writes; nothing for a scene without
    image-based light, a name the file does not see, or anything path-like."""
    status, data = running.get("/environment/Studio2.bin")
    assert status == 200
    studio = _scene(running, "Studio2")
    made = prefiltered(studio.environment, studio.source_dir)
    assert data == next(iter(environment_files("Studio2", made).values()))
    status, sky = running.get("/environment/Sky.bin")  # the .hdr file's, prefiltered
    assert status == 200 and len(sky) == len(data) and sky != data
    refused = ("Lamp.bin", "Nope.bin", "../lit.mat", "Studio2", "%53tudio2.bin", "sky.hdr")
    for route in refused:
        assert running.get("/environment/" + route)[0] == 404, route
    assert running.get("/sky.hdr")[0] == 404


def test_a_changed_environment_image_rebuilds(running: Running, workspace: Path) -> None:
    before = running.server.live.snapshot.generation
    time.sleep(0.05)
    shutil.copyfile(EXAMPLES / "environments" / "sky.hdr", workspace / "sky.hdr")
    (workspace / "sky.hdr").touch()
    deadline = time.monotonic() + 10
    while running.server.live.snapshot.generation == before:
        assert time.monotonic() < deadline, "no rebuild after the environment's image changed"
        time.sleep(0.02)


def test_an_exported_page_carries_each_scenes_environment(workspace: Path) -> None:
    import sys

    out = workspace / "page.html"
    command = [sys.executable, "-m", "matc", "view", "lit.mat", "--export", str(out)]
    done = subprocess.run(command, cwd=workspace, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    found = re.search(
        r'<script id="matc-boot" type="application/json">(.*?)</script>', out.read_text()
    )
    assert found is not None
    boot = json.loads(found.group(1))
    assert set(boot["environments"]) == {"Studio2", "Sky"}  # not Lamp's: it has none
    live = LiveMaterial(str(workspace / "lit.mat"))
    studio = next(s for s in live.snapshot.compilation.analysis.scenes if s.name == "Studio2")
    made = prefiltered(studio.environment, studio.source_dir)
    expected = next(iter(environment_files("Studio2", made).values()))
    assert base64.b64decode(boot["environments"]["Studio2"]) == expected


def test_the_language_servers_environment_for_the_text_as_edited(workspace: Path) -> None:
    """matc.viewEnvironment (the VS Code preview's data): by the URL a program
    names, for the unsaved text; nothing for a scene without one, a name the
    text does not see, or anything that is not such a URL."""
    from matc_lsp import view

    path = str(workspace / "lit.mat")
    text = TEXT.replace("rotation = 30", "rotation = 45")  # unsaved: the editor's text
    found = view.environment_for_view(path, text, "environment/Studio2.bin")
    assert found is not None
    live = LiveMaterial(path)
    studio = next(s for s in live.snapshot.compilation.analysis.scenes if s.name == "Studio2")
    made = prefiltered(studio.environment, studio.source_dir)
    assert base64.b64decode(found) == next(iter(environment_files("Studio2", made).values()))
    for url in (
        "environment/Lamp.bin",
        "environment/Nope.bin",
        "sky.hdr",
        "environment/../x.bin",
        3,
    ):
        assert view.environment_for_view(path, text, url) is None, url
    broken = text.replace("metallic = 1", "metallic = nope")
    assert view.environment_for_view(path, broken, "environment/Studio2.bin") is None


def test_view_scene_finds_the_standard_scenes_as_build_does(tmp_path: Path) -> None:
    """`matc view m.mat --scene Studio` without an import: as `matc build
    --scene` does, the standard scenes are seen (the picker lists them then);
    without --scene the picker is the file's own; an unknown name is E056."""
    import sys

    path = tmp_path / "copper.mat"
    path.write_text(TEXT.split("scene Studio2")[0])  # the materials, no scene
    out = tmp_path / "page.html"
    view = [sys.executable, "-m", "matc", "view", str(path), "--export", str(out)]
    done = subprocess.run([*view, "--scene", "Studio"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    found = re.search(
        r'<script id="matc-boot" type="application/json">(.*?)</script>', out.read_text()
    )
    assert found is not None
    boot = json.loads(found.group(1))
    assert boot["scene"] == "Studio" and "Studio" in boot["scene_documents"]
    names = [s["name"] for s in boot["document"]["scenes"]]
    assert {"Default", "Studio", "StudioSun"} <= set(names)
    assert set(boot["environments"]) == {"Studio", "StudioSun"}
    plain = subprocess.run(view, capture_output=True, text=True, timeout=300)
    assert plain.returncode == 0, plain.stderr
    found = re.search(
        r'<script id="matc-boot" type="application/json">(.*?)</script>', out.read_text()
    )
    assert found is not None and json.loads(found.group(1))["document"]["scenes"] == []
    moon = subprocess.run([*view, "--scene", "Moon"], capture_output=True, text=True, timeout=300)
    assert (
        moon.returncode == 1 and "error[E056]: --scene Moon: no scene of that name" in moon.stderr
    )
