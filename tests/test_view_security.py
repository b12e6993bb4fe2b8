"""`matc view` under attack: each case of issue 10 against a real running server.

A texture is served only when it compiled as an image, lies (symlinks resolved)
in the .mat file's folder or an --allow-dir one, is a regular file under the
size cap, and only with its image format's type; indices are parsed strictly;
every response carries the security headers; connections have a backlog and a
timeout; IPv6 loopback works."""

from __future__ import annotations

import http.client
import json
import os
import re
import socket
import subprocess
import sys
import threading
import time
import urllib.parse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from PIL import Image

from matc.view.server import LiveMaterial, ServeOptions, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
WOOD = (EXAMPLES / "textures" / "wood.png").read_bytes()
HTML = b"<!doctype html><script>fetch('/files/0/x').then(r => r.text()).then(alert)</script>\n"


def _material(*paths: str) -> str:
    reads = "\n".join(f'    t{k} = texture("{path}")' for k, path in enumerate(paths))
    color = " + ".join(f"t{k}.rgb" for k in range(len(paths)))
    return f"material M {{\n{reads}\n    output {{ color = {color} }}\n}}\n"


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    """The .mat file's folder (with wood.png), beside an `outside` folder holding a PNG."""
    inside = tmp_path / "work"
    inside.mkdir()
    (inside / "wood.png").write_bytes(WOOD)
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "far.png").write_bytes(WOOD)
    return inside


class Client:
    def __init__(self, server: ViewServer) -> None:
        self.server = server
        self.host = str(server.server_address[0])
        self.port = server.server_address[1]

    def get(
        self, path: str, headers: dict[str, str] | None = None, method: str = "GET"
    ) -> tuple[int, bytes, http.client.HTTPMessage]:
        connection = http.client.HTTPConnection(self.host, self.port, timeout=5)
        try:
            connection.request(method, path, headers=headers or {})
            response = connection.getresponse()
            return response.status, response.read(), response.headers
        finally:
            connection.close()

    def url(self, path: str) -> str:
        """/files/K/NAME of the texture at `path` (absolute) in the current snapshot."""
        index = self.server.live.snapshot.textures.index(os.path.abspath(path))
        return f"/files/{index}/{urllib.parse.quote(os.path.basename(path))}"


@contextmanager
def serving(
    mat: Path,
    text: str | None = None,
    allow_dirs: tuple[str, ...] = (),
    options: ServeOptions | None = None,
    host: str = "127.0.0.1",
    watch: bool = True,
) -> Iterator[Client]:
    """A running server for `mat`; without `watch`, files may change under it unseen."""
    if text is not None:
        mat.write_text(text)
    live = LiveMaterial(str(mat), allow_dirs=allow_dirs)
    server = ViewServer(live, host, 0, options or ServeOptions())
    if watch:
        server.start()
    else:
        threading.Thread(target=server.serve_forever, args=(0.05,), daemon=True).start()
    try:
        yield Client(server)
    finally:
        server.stop()


def _refused(client: Client, path: str) -> bytes:
    status, body, headers = client.get(path)
    assert status == 404, (path, body)
    assert headers["Content-Type"].startswith("text/plain")
    assert WOOD not in body and b"root:" not in body and b"<script" not in body
    return body


# ---- which files ----


def test_files_the_compile_rejected_are_not_served(folder: Path) -> None:
    """E030 for /etc/passwd (absolute and through ../../..) and for an HTML "texture"."""
    (folder / "page.html").write_bytes(HTML)
    ups = "../" * (len(folder.parts) + 2) + "etc/passwd"
    paths = ("/etc/passwd", ups, "page.html")
    with serving(folder / "a.mat", _material(*paths)) as client:
        codes = [d.code for d in client.server.live.snapshot.compilation.diagnostics]
        assert codes.count("E030") == 3
        for path in ("/etc/passwd", str(folder / "page.html")):
            assert b"did not compile" in _refused(client, client.url(path))


def test_images_outside_the_folder_are_served_only_from_an_allowed_dir(folder: Path) -> None:
    """An absolute path, ../, and a symlink in the folder all reach ../outside/far.png."""
    far = folder.parent / "outside" / "far.png"
    (folder / "link.png").symlink_to(far)
    (folder / "inner.png").symlink_to(folder / "wood.png")  # resolves inside: fine
    paths = (str(far), "../outside/far.png", "link.png", "inner.png")
    text = _material(*paths)
    with serving(folder / "a.mat", text) as client:
        snapshot = client.server.live.snapshot
        assert snapshot.ok  # the compile accepts them all; the server does not
        assert len(snapshot.notes) == 2 and all("--allow-dir" in n for n in snapshot.notes)
        for path in (str(far), str(folder / "link.png")):
            _refused(client, client.url(path))
        assert client.get(client.url(str(folder / "inner.png")))[:2] == (200, WOOD)
    with serving(folder / "a.mat", allow_dirs=(str(far.parent),)) as client:
        assert client.server.live.snapshot.notes == ()
        for path in (str(far), str(folder / "link.png")):
            status, body, headers = client.get(client.url(path))
            assert (status, body, headers["Content-Type"]) == (200, WOOD, "image/png")


def test_a_symlink_pointed_outside_after_the_compile_is_refused(folder: Path) -> None:
    link = folder / "link.png"
    link.symlink_to(folder / "wood.png")
    with serving(folder / "a.mat", _material("link.png"), watch=False) as client:
        url = client.url(str(link))
        assert client.get(url)[:2] == (200, WOOD)
        link.unlink()
        link.symlink_to(folder.parent / "outside" / "far.png")
        assert b"outside" in _refused(client, url)


@pytest.mark.parametrize(
    "path",
    [
        "/files/0/..%2f..%2foutside%2ffar.png",
        "/files/0/%2e%2e%2fwood.png",
        "/files/%2e%2e/wood.png",
        "/files/0%2f..%2f0/wood.png",
        "/files/0/../0/wood.png",
        "/files/0/wood.png/..",
        "/files/0//etc/passwd",
        "/files/0/%2fetc%2fpasswd",
    ],
)
def test_encoded_dot_dot_and_paths_in_the_url_are_refused(folder: Path, path: str) -> None:
    with serving(folder / "a.mat", _material("wood.png")) as client:
        _refused(client, path)


def test_the_type_is_the_image_format_not_the_name(folder: Path) -> None:
    (folder / "image.html").write_bytes(WOOD)  # a PNG named .html: sent as a PNG
    with Image.open(folder / "wood.png") as image:
        image.convert("RGB").save(folder / "photo.png", format="JPEG")
    (folder / "page.png").write_bytes(HTML)  # HTML named .png: E030, never sent
    with serving(folder / "a.mat", _material("image.html", "photo.png", "page.png")) as client:
        status, body, headers = client.get(client.url(str(folder / "image.html")))
        assert (status, body, headers["Content-Type"]) == (200, WOOD, "image/png")
        status, body, headers = client.get(client.url(str(folder / "photo.png")))
        assert (status, headers["Content-Type"]) == (200, "image/jpeg")
        assert body == (folder / "photo.png").read_bytes()
        _refused(client, client.url(str(folder / "page.png")))


def test_a_texture_replaced_by_html_after_the_compile_is_refused(folder: Path) -> None:
    with serving(folder / "a.mat", _material("wood.png"), watch=False) as client:
        url = client.url(str(folder / "wood.png"))
        (folder / "wood.png").write_bytes(HTML)
        assert b"not an image" in _refused(client, url)


# ---- what is not a regular file, and size ----


def _rss() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_dev_zero_is_never_read(folder: Path) -> None:
    """Named directly (E024), and swapped in for a texture that compiled, with /dev allowed."""
    with serving(folder / "a.mat", _material("/dev/zero")) as client:
        before, started = _rss(), time.monotonic()
        body = _refused(client, client.url("/dev/zero"))
        assert time.monotonic() - started < 2 and len(body) < 200
    texture = folder / "wood.png"
    with serving(folder / "b.mat", _material("wood.png"), ("/dev",), watch=False) as client:
        url = client.url(str(texture))
        texture.unlink()
        texture.symlink_to("/dev/zero")
        started = time.monotonic()
        assert b"not a regular file" in _refused(client, url)
        assert time.monotonic() - started < 2
    assert _rss() - before < 50 * 2**20


def test_a_fifo_never_blocks_a_handler(folder: Path) -> None:
    os.mkfifo(folder / "pipe.png")
    with serving(folder / "a.mat", _material("pipe.png")) as client:
        assert b"did not compile" in _refused(client, client.url(str(folder / "pipe.png")))
    texture = folder / "wood.png"
    with serving(folder / "b.mat", _material("wood.png"), watch=False) as client:
        url = client.url(str(texture))
        texture.unlink()
        os.mkfifo(texture)
        started = time.monotonic()
        assert b"not a regular file" in _refused(client, url)  # the client waits 5 s at most
        assert time.monotonic() - started < 2
        assert client.get("/document")[0] == 200  # and the server still answers


def test_textures_over_the_size_cap_are_refused(folder: Path) -> None:
    options = ServeOptions(max_texture_bytes=len(WOOD) - 1)
    with serving(folder / "a.mat", _material("wood.png"), options=options) as client:
        assert b"larger than" in _refused(client, client.url(str(folder / "wood.png")))
    options = ServeOptions(max_texture_bytes=len(WOOD))
    with serving(folder / "a.mat", options=options) as client:
        assert client.get(client.url(str(folder / "wood.png")))[:2] == (200, WOOD)


def test_a_texture_larger_than_a_chunk_arrives_whole(folder: Path) -> None:
    noise = Image.frombytes("RGBA", (512, 512), os.urandom(512 * 512 * 4))
    noise.save(folder / "noise.png")
    expected = (folder / "noise.png").read_bytes()
    assert len(expected) > 4 * 64 * 1024
    with serving(folder / "a.mat", _material("noise.png")) as client:
        status, body, headers = client.get(client.url(str(folder / "noise.png")))
        assert (status, headers["Content-Length"]) == (200, str(len(expected)))
        assert body == expected


# ---- indices ----


@pytest.mark.parametrize(
    "key",
    [
        b"\xb2",
        b"\xb9",
        b"%C2%B2",
        b"\xd9\xa0",
        b"9" * 5000,
        b"00",
        b"01",
        b"+0",
        b"-0",
        b"0x0",
        b"",
    ],
    ids=lambda key: repr(key[:8]),
)
def test_indices_are_ascii_digits_without_leading_zeros(
    folder: Path, key: bytes, capsys: pytest.CaptureFixture[str]
) -> None:
    """Raw bytes: the server reads the request line as latin-1, where 0xb2 is '²'
    (str.isdigit() says yes, int() says ValueError)."""
    with serving(folder / "a.mat", _material("wood.png")) as client:
        assert client.get("/files/0/wood.png")[:2] == (200, WOOD)
        request = b"GET /files/" + key + b"/wood.png HTTP/1.1\r\nHost: localhost\r\n\r\n"
        head, _, body = _raw(client, request).partition(b"\r\n\r\n")
        assert re.match(rb"HTTP/1\.1 40[04] ", head) and WOOD not in body, head
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.parametrize("target", ["//[/", "//[::1/x", "*", "http://evil.example/", "/?%zz"])
def test_odd_request_targets_get_an_answer_not_a_traceback(
    folder: Path, target: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with serving(folder / "a.mat", _material("wood.png")) as client:
        assert client.get(target)[0] in (200, 403, 404)  # 403: http.client sends its Host
    assert "Traceback" not in capsys.readouterr().err


# ---- headers ----


def _raw(client: Client, data: bytes) -> bytes:
    with socket.create_connection((client.host, client.port), timeout=5) as connection:
        connection.sendall(data)
        return connection.recv(65536)


def _assert_secure(headers: http.client.HTTPMessage | dict[str, str], what: str) -> None:
    policy = headers.get("Content-Security-Policy") or ""
    assert "frame-ancestors 'none'" in policy and "default-src 'none'" in policy, what
    assert headers.get("X-Frame-Options") == "DENY", what
    assert headers.get("Cross-Origin-Resource-Policy") == "same-origin", what
    assert headers.get("X-Content-Type-Options") == "nosniff", what


def test_every_response_carries_the_security_headers(folder: Path) -> None:
    with serving(folder / "a.mat", _material("wood.png")) as client:
        for path, status in [
            ("/", 200),
            ("/viewer.js", 200),
            ("/viewer.css", 200),
            ("/document", 200),
            ("/node?material=M&name=t0", 200),
            ("/mesh/sphere.bin", 200),
            ("/files/0/wood.png", 200),
            ("/files/00/wood.png", 404),
            ("/nothing", 404),
        ]:
            got, _, headers = client.get(path)
            assert got == status, path
            _assert_secure(headers, path)
        got, _, headers = client.get("/", headers={"Host": "evil.example"})
        assert got == 403
        _assert_secure(headers, "403")
        got, body, headers = client.get("/", method="POST")
        assert got == 501 and headers["Content-Type"].startswith("text/plain")
        _assert_secure(headers, "501")
        connection = http.client.HTTPConnection(client.host, client.port, timeout=5)
        connection.request("GET", "/events")
        response = connection.getresponse()
        assert response.headers["Content-Type"] == "text/event-stream"
        _assert_secure(response.headers, "events")
        connection.close()
        long = b"GET /" + b"x" * 70000 + b" HTTP/1.1\r\n\r\n"
        for request in (b"NONSENSE\r\n\r\n", long, b"GET /\r\n\r\n"):  # the last: HTTP/0.9
            head = _raw(client, request).split(b"\r\n\r\n")[0].decode()
            assert re.match(r"HTTP/1\.[01] [24]\d\d", head), head
            fields = dict(line.split(": ", 1) for line in head.split("\r\n")[1:])
            _assert_secure(fields, head.splitlines()[0])


# ---- connections ----


def test_twenty_simultaneous_connections_are_answered_at_once(folder: Path) -> None:
    with serving(folder / "a.mat", _material("wood.png")) as client:
        barrier, times = threading.Barrier(20), []

        def one() -> None:
            barrier.wait()
            started = time.monotonic()
            assert client.get("/viewer.css")[0] == 200
            times.append(time.monotonic() - started)

        workers = [threading.Thread(target=one) for _ in range(20)]
        for worker in workers:
            worker.start()
        for worker in workers:
            worker.join(10)
    assert len(times) == 20 and max(times) < 0.5, sorted(times)


def test_a_client_that_sends_nothing_is_dropped_after_the_timeout(folder: Path) -> None:
    options = ServeOptions(timeout=0.3)
    with serving(folder / "a.mat", _material("wood.png"), options=options) as client:
        for sent in (b"", b"GET /document HTTP/1.1\r\n"):  # nothing, or half a request
            with socket.create_connection((client.host, client.port), timeout=5) as slow:
                slow.sendall(sent)
                started = time.monotonic()
                assert slow.recv(1024) == b""  # closed by the server, not by our 5 s
                assert 0.2 < time.monotonic() - started < 2


def test_the_event_stream_outlives_the_timeout(folder: Path) -> None:
    options = ServeOptions(timeout=0.3)
    mat = folder / "a.mat"
    with serving(mat, _material("wood.png"), options=options) as client:
        connection = http.client.HTTPConnection(client.host, client.port, timeout=5)
        connection.request("GET", "/events")
        response = connection.getresponse()
        for generation in (0, 1):
            assert response.readline() == b"event: document\n"
            data = response.readline()
            assert json.loads(data[len(b"data: ") :])["generation"] == generation
            assert response.readline() == b"\n"
            if generation == 0:
                time.sleep(1.0)  # idle for three timeouts, then an edit
                mat.write_text(_material("wood.png").replace("t0.rgb", "t0.bgr"))
        connection.close()


def test_ipv6_loopback_is_served_and_its_host_accepted(folder: Path) -> None:
    with serving(folder / "a.mat", _material("wood.png"), host="::1") as client:
        assert client.server.url == f"http://[::1]:{client.port}/"
        for host in ("[::1]", f"[::1]:{client.port}", "localhost", f"127.0.0.1:{client.port}"):
            assert client.get("/document", headers={"Host": host})[0] == 200, host
        for host in ("::1", "[::2]", "[::1]x", "evil.example", "[::1].evil.example", ""):
            assert client.get("/document", headers={"Host": host})[0] == 403, host


def test_host_without_port_on_ipv4(folder: Path) -> None:
    with serving(folder / "a.mat", _material("wood.png")) as client:
        for host in ("127.0.0.1", "localhost", "[::1]", "LOCALHOST:1"):
            assert client.get("/document", headers={"Host": host})[0] == 200, host
        assert client.get("/document", headers={"Host": "localhost.evil.example"})[0] == 403


# ---- the command line ----


def test_view_help_documents_allow_dir() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "matc", "view", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0
    text = " ".join(done.stdout.split())
    assert "--allow-dir DIR" in text and "256 MiB" in text and "regular file" in text


def test_view_on_ipv6_with_allow_dir(folder: Path) -> None:
    """`matc view --host ::1` serves; --allow-dir lets a texture outside the folder through."""
    far = folder.parent / "outside" / "far.png"
    (folder / "a.mat").write_text(_material(str(far)))
    command = [sys.executable, "-m", "matc", "view", str(folder / "a.mat"), "--port", "0"]
    for extra, status in (([], 404), (["--allow-dir", str(far.parent)], 200)):
        process = subprocess.Popen(
            [*command, "--host", "::1", *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            assert process.stdout is not None
            line = process.stdout.readline()
            found = re.search(r"http://\[::1\]:(\d+)/", line)
            assert found, line
            connection = http.client.HTTPConnection("::1", int(found.group(1)), timeout=5)
            connection.request("GET", f"/files/0/{far.name}")
            assert connection.getresponse().status == status
        finally:
            process.terminate()
            _, errors = process.communicate(timeout=20)
        assert process.returncode == 0 and "Traceback" not in errors, errors
        assert ("not serving" in errors) == (status == 404), errors
