"""`matc view`: the server's routes, what it refuses, live reload over SSE, the
CLI and `--export`. The page itself is tested in a real browser in
tests/test_viewer_browser.py."""

from __future__ import annotations

import base64
import http.client
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from matc import __version__
from matc.backends.glsl import GlslOptions, generate
from matc.preview.meshes import MESHES, get_mesh
from matc.view.payload import compile_for_view, mesh_buffer
from matc.view.server import LiveMaterial, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MASKS = (EXAMPLES / "masks.mat").read_text()


@pytest.fixture()
def workspace(tmp_path: Path) -> Path:
    """masks.mat with copies of its textures (the tests change them), and a secret beside."""
    shutil.copytree(EXAMPLES / "textures", tmp_path / "textures")
    (tmp_path / "masks.mat").write_text(MASKS)
    (tmp_path / "secret.txt").write_text("not for the page\n")
    return tmp_path


class Running:
    def __init__(self, server: ViewServer) -> None:
        self.server = server
        self.port = server.server_address[1]

    def get(self, path: str, host: str | None = None) -> tuple[int, bytes, dict[str, str]]:
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        try:
            headers = {"Host": host} if host else {}
            connection.request("GET", path, headers=headers)
            response = connection.getresponse()
            return response.status, response.read(), dict(response.getheaders())
        finally:
            connection.close()


@pytest.fixture()
def running(workspace: Path) -> Iterator[Running]:
    server = ViewServer(LiveMaterial(str(workspace / "masks.mat")), "127.0.0.1", 0).start()
    try:
        yield Running(server)
    finally:
        server.stop()


def _document(running: Running) -> dict[str, Any]:
    status, body, _ = running.get("/document")
    assert status == 200
    data: dict[str, Any] = json.loads(body)
    return data


# ---- routes ----


def test_document_describes_the_material(running: Running) -> None:
    document = _document(running)
    assert document["format"] == "matc-view" and document["ok"]
    (material,) = document["materials"]
    assert material["name"] == "RedWood"
    assert material["program"]["fragment"].startswith("#version 300 es")
    assert [p["name"] for p in material["params"]] == ["tint"]
    assert {n["name"] for n in material["nodes"]} == {"wood", "mask", "red", "patch"}
    assert document["meshes"] == list(MESHES)


def test_textures_are_served_by_their_index_in_the_document(running: Running) -> None:
    samplers = _document(running)["materials"][0]["program"]["samplers"]
    for sampler in samplers:
        status, body, headers = running.get("/" + sampler["url"])
        assert status == 200, sampler
        assert headers["Content-Type"] == "image/png"
        expected = running.server.live.path.rsplit("/", 1)[0] + "/" + sampler["path"]
        assert body == Path(expected).read_bytes()


@pytest.mark.parametrize("name", list(MESHES))
def test_meshes_are_the_preview_meshes(running: Running, name: str) -> None:
    status, body, _ = running.get(f"/mesh/{name}.bin")
    assert status == 200 and body == mesh_buffer(name)
    mesh = get_mesh(name)
    vertices, triangles = int.from_bytes(body[:4], "little"), int.from_bytes(body[4:8], "little")
    assert (vertices, triangles) == (len(mesh.positions), len(mesh.indices))
    assert len(body) == 8 + vertices * 12 * 4 + triangles * 12


REFUSED = [
    "/masks.mat",
    "/secret.txt",
    "/textures/wood.png",
    "/files/",
    "/files/0/",
    "/files/0/secret.txt",
    "/files/0/../../masks.mat",
    "/files/0/..%2f..%2fmasks.mat",
    "/files/7/wood.png",
    "/files/-1/wood.png",
    "/files//etc/passwd",
    "/../masks.mat",
    "/%2e%2e/masks.mat",
    "//etc/passwd",
    "/etc/passwd",
    "/mesh/../masks.mat",
    "/mesh/teapot.obj",
    "/mesh/torus.bin",
    "/viewer.js/../masks.mat",
    "/assets/viewer.js",
]


@pytest.mark.parametrize("path", REFUSED)
def test_other_paths_are_refused(running: Running, path: str) -> None:
    status, body, _ = running.get(path)
    assert status == 404, path
    assert b"not for the page" not in body and b"material RedWood" not in body


def test_requests_naming_another_host_are_refused(running: Running) -> None:
    assert running.get("/document", host="evil.example:80")[0] == 403
    assert running.get("/document", host=f"localhost:{running.port}")[0] == 200


# ---- live ----


def _events(port: int) -> Iterator[dict[str, Any]]:
    """The documents the server pushes over SSE, as they come."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    connection.request("GET", "/events")
    response = connection.getresponse()
    assert response.status == 200
    assert response.getheader("Content-Type") == "text/event-stream"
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
    """As editors do: write a temporary file, then rename it over the old one."""
    temporary = path.with_suffix(".tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


def test_an_edit_is_pushed_a_broken_one_reports_and_a_fix_restores(
    running: Running, workspace: Path
) -> None:
    stream = _events(running.port)
    first = next(stream)
    assert first["ok"] and first["materials"][0]["params"][0]["default"] == [1.0, 0.0, 0.0, 1.0]

    started = time.monotonic()
    _save(workspace / "masks.mat", MASKS.replace("vec4(1, 0, 0, 1)", "vec4(0, 0, 1, 1)"))
    edited = next(stream)
    latency = time.monotonic() - started
    assert edited["ok"] and edited["generation"] > first["generation"]
    assert edited["materials"][0]["params"][0]["default"] == [0.0, 0.0, 1.0, 1.0]
    assert latency < 1.0  # the target (100 ms) is measured by bench/viewer.py

    _save(workspace / "masks.mat", MASKS.replace("output {", "output { color = nope"))
    broken = next(stream)
    assert not broken["ok"] and broken["materials"] == []
    errors = [d for d in broken["diagnostics"] if d["severity"] == "error"]
    assert errors[0]["code"] == "E012" and "nope" in errors[0]["message"]
    assert re.search(r"masks\.mat:15:\d+: error\[E012\]", errors[0]["text"])

    _save(workspace / "masks.mat", MASKS)
    fixed = next(stream)
    assert fixed["ok"] and fixed["materials"][0]["name"] == "RedWood"


def test_a_changed_texture_is_pushed_with_a_new_url(running: Running, workspace: Path) -> None:
    stream = _events(running.port)
    before = next(stream)["materials"][0]["program"]["samplers"]
    time.sleep(0.01)  # a new mtime even on coarse clocks
    texture = workspace / "textures" / "mask.png"
    _save(texture, "")  # replaced by the bytes below
    shutil.copyfile(EXAMPLES / "textures" / "wood.png", texture)
    after = next(stream)["materials"][0]["program"]["samplers"]
    changed = {s["path"] for s, t in zip(before, after, strict=True) if s["url"] != t["url"]}
    assert "textures/mask.png" in changed
    url = next(s["url"] for s in after if s["path"] == "textures/mask.png")
    assert running.get("/" + url)[1] == (EXAMPLES / "textures" / "wood.png").read_bytes()


def test_a_missing_texture_that_appears_rebuilds(running: Running, workspace: Path) -> None:
    stream = _events(running.port)
    next(stream)
    _save(workspace / "masks.mat", MASKS.replace("textures/mask.png", "textures/new.png"))
    assert not next(stream)["ok"]  # no such file yet
    shutil.copyfile(EXAMPLES / "textures" / "mask.png", workspace / "textures" / "new.png")
    assert next(stream)["ok"]


# ---- the command line ----


def _matc(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "matc", *args], capture_output=True, text=True, cwd=cwd, timeout=60
    )


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_view_serves_on_loopback_and_stops_cleanly(workspace: Path, stop: int) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "matc", "view", str(workspace / "masks.mat"), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # A background job (a CI runner's, without job control) starts ignoring
        # SIGINT, and matc keeps an inherited ignore (__main__): give it Ctrl-C's
        # default, as test_cli_hardening's Ctrl-C test does.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        found = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert found, line
        connection = http.client.HTTPConnection("127.0.0.1", int(found.group(1)), timeout=10)
        connection.request("GET", "/")
        response = connection.getresponse()
        page = response.read().decode()
        assert response.status == 200 and '"transport":"server"' in page
        assert 'src="viewer.js"' in page
    finally:
        process.send_signal(stop)
        _, errors = process.communicate(timeout=20)
    assert process.returncode == 0, errors
    assert "Traceback" not in errors


def test_view_of_a_missing_file_is_a_diagnostic(tmp_path: Path) -> None:
    done = _matc("view", str(tmp_path / "none.mat"), "--port", "0")
    assert done.returncode == 1
    assert "error[E004]" in done.stderr and "Traceback" not in done.stderr


def test_view_of_an_unknown_material_is_e029(workspace: Path) -> None:
    done = _matc("view", str(workspace / "masks.mat"), "--material", "Nope", "--port", "0")
    assert done.returncode == 1 and "error[E029]" in done.stderr and "RedWood" in done.stderr


def test_view_on_a_busy_port_says_so(running: Running, workspace: Path) -> None:
    done = _matc("view", str(workspace / "masks.mat"), "--port", str(running.port))
    assert done.returncode == 1 and "cannot listen" in done.stderr
    assert "Traceback" not in done.stderr


def test_export_is_one_self_contained_page(workspace: Path) -> None:
    out = workspace / "out" / "masks.html"
    done = _matc("view", str(workspace / "masks.mat"), "--export", str(out))
    assert done.returncode == 0, done.stderr
    page = out.read_text()
    boot = json.loads(
        re.search(r'<script id="matc-boot" type="application/json">(.*?)</script>', page, re.S)
        .group(1)  # type: ignore[union-attr]
        .replace("<\\/", "</")
    )
    assert boot["transport"] == "embedded"
    # no server to ask: every node preview's program is in the page
    nodes = boot["document"]["materials"][0]["nodes"]
    assert nodes and all(n["program"]["fragment"].startswith("#version 300 es") for n in nodes)
    for sampler in boot["document"]["materials"][0]["program"]["samplers"]:
        head, data = sampler["url"].split(",", 1)
        assert head == "data:image/png;base64"
        assert base64.b64decode(data) == (workspace / sampler["path"]).read_bytes()
    assert {n: base64.b64decode(b) for n, b in boot["meshes"].items()} == {
        n: mesh_buffer(n) for n in MESHES
    }
    assert not re.search(r'(src|href)="(?!data:)', page)  # nothing fetched from elsewhere
    again = workspace / "again.html"
    assert _matc("view", str(workspace / "masks.mat"), "--export", str(again)).returncode == 0
    assert again.read_bytes() == out.read_bytes()  # deterministic


def test_export_of_a_broken_file_writes_nothing(workspace: Path) -> None:
    (workspace / "masks.mat").write_text(MASKS.replace("output {", "output { color = nope"))
    out = workspace / "broken.html"
    done = _matc("view", str(workspace / "masks.mat"), "--export", str(out))
    assert done.returncode == 1 and "error[" in done.stderr
    assert not out.exists()


def test_diagnostics_name_the_file_as_given(workspace: Path, monkeypatch: Any) -> None:
    """Not the absolute path: an exported or shared page must not show the author's folders."""
    (workspace / "masks.mat").write_text(MASKS.replace("output {", "output { color = nope"))
    monkeypatch.chdir(workspace)
    document = json.loads(LiveMaterial("masks.mat").snapshot.document)
    texts = [d["text"] for d in document["diagnostics"]]
    assert texts and all(t.startswith("masks.mat:") for t in texts)
    assert not any(str(workspace) in t for t in texts)


def test_node_programs_are_compiled_when_the_page_asks(running: Running, workspace: Path) -> None:
    """Documents leave them out (a 1,000-binding material would compile 1,000 programs
    on every save); /node compiles one, and its textures are served like the others'."""
    (material,) = _document(running)["materials"]
    assert all("program" not in node for node in material["nodes"])
    status, body, headers = running.get("/node?material=RedWood&name=red")
    assert status == 200 and headers["Content-Type"] == "application/json"
    program = json.loads(body)
    assert program["raw_output"] and program["fragment"].startswith("#version 300 es")
    for sampler in program["samplers"]:
        assert running.get("/" + sampler["url"])[0] == 200
    for query in ("material=RedWood&name=nope", "material=Nope&name=red", "name=red", ""):
        assert running.get(f"/node?{query}")[0] == 404, query


def test_the_glsl_400_twin_is_written_when_the_page_asks(running: Running) -> None:
    """Documents leave it out (a second code generation on every save, for a panel
    the page may never open); /glsl writes what `matc build` writes."""
    (material,) = _document(running)["materials"]
    assert "glsl" not in material
    status, body, headers = running.get("/glsl?material=RedWood")
    assert status == 200 and headers["Content-Type"] == "application/json"
    _, compilation = compile_for_view(running.server.live.path)
    build = compilation.builds[0]
    written = generate(build.material, compilation.analysis.sources, __version__, GlslOptions())
    assert json.loads(body) == {"fragment": written.fragment, "vertex": written.vertex}
    assert written.fragment.startswith("#version 400")
    for query in ("material=Nope", "material=", ""):
        assert running.get(f"/glsl?{query}")[0] == 404, query


def test_a_node_may_read_a_texture_the_lit_shader_leaves_out(workspace: Path) -> None:
    (workspace / "masks.mat").write_text(
        MASKS.replace("output {", 'spare = texture("textures/leaf_alpha.png")\n    output {')
    )
    server = ViewServer(LiveMaterial(str(workspace / "masks.mat")), "127.0.0.1", 0).start()
    try:
        running = Running(server)
        lit = _document(running)["materials"][0]["program"]["samplers"]
        assert "textures/leaf_alpha.png" not in {s["path"] for s in lit}
        status, body, _ = running.get("/node?material=RedWood&name=spare")
        assert status == 200
        (sampler,) = json.loads(body)["samplers"]
        status, image, _ = running.get("/" + sampler["url"])
        assert status == 200
        assert image == (workspace / "textures" / "leaf_alpha.png").read_bytes()
    finally:
        server.stop()
