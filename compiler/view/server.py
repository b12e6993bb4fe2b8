"""`matc view FILE.mat`: the viewer page on a local HTTP server, live.

A watcher thread polls the .mat file and every texture its materials read; on
a change it recompiles and pushes the new document to every open page over
Server-Sent Events. The server answers only its own routes:

    /                 the page          /viewer.js, /viewer.css   its assets
    /events           the documents (SSE)   /document   the current one (JSON)
    /node?material=M&name=N   a node preview's program, compiled on demand
    /mesh/NAME.bin    a preview mesh (payload.mesh_buffer)
    /files/K/NAME     the K-th texture the current materials read

Anything else is 404, including every other file in the folder, `..` and
absolute paths: a texture is reachable only by its index in the current
document, never by a path from the URL. Requests whose Host header names
another machine are refused (a web page elsewhere cannot reach the server
through DNS rebinding).
"""

from __future__ import annotations

import http.server
import json
import os
import threading
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from matc.diagnostics import render_text
from matc.driver import Compilation
from matc.preview.meshes import MESHES
from matc.view.page import ASSETS, asset, linked_page, texture_kind
from matc.view.payload import (
    TextureUrl,
    compile_for_view,
    mesh_buffer,
    node_program,
    referenced_textures,
    view_document,
)

POLL_SECONDS = 0.02  # a save is seen within 20 ms
KEEPALIVE_SECONDS = 15.0
Stamp = tuple[int, int, int] | None


def _stamp(path: str) -> Stamp:
    try:
        info = os.stat(path)
    except OSError:
        return None
    return (info.st_mtime_ns, info.st_size, info.st_ino)


@dataclass(frozen=True)
class Snapshot:
    """One compile of the file: the document and what it lets the page fetch."""

    generation: int
    document: bytes  # JSON
    textures: tuple[str, ...]  # absolute paths; /files/K/ serves textures[K]
    watched: dict[str, Stamp]
    compilation: Compilation
    texture_url: TextureUrl

    @property
    def ok(self) -> bool:
        return self.compilation.ok

    @property
    def diagnostics(self) -> list[str]:
        """Rendered, for the terminal."""
        source = self.compilation.analysis.source
        return [render_text(source, d) for d in self.compilation.diagnostics]

    def node_program(self, material: str, binding: str) -> bytes | None:
        """A node preview's program (JSON), compiled when the page asks for it."""
        program = node_program(self.compilation.analysis, material, binding, self.texture_url)
        return None if program is None else json.dumps(program, separators=(",", ":")).encode()


class LiveMaterial:
    """The current snapshot of one .mat file, rebuilt when it or a texture changes."""

    def __init__(self, path: str, material: str | None = None) -> None:
        self.path = path  # as the user wrote it: diagnostics name it so
        self._absolute = os.path.abspath(path)
        self.material = material
        self._changed = threading.Condition()
        self.snapshot = self._build(0)

    def _build(self, generation: int) -> Snapshot:
        # Stamped before the read, so no change is missed.
        watched = {self._absolute: _stamp(self._absolute)}
        source, compilation = compile_for_view(self.path, self.material)
        # Every texture the file names, indexed now: a node preview compiled later
        # may read one the lit shader left out.
        textures = tuple(referenced_textures(compilation))
        index = {path: k for k, path in enumerate(textures)}
        for path in textures:
            watched[path] = _stamp(path)

        def url(absolute: str, written: str) -> str:
            stamp = watched.get(absolute) or (0, 0, 0)
            name = urllib.parse.quote(os.path.basename(absolute))
            return f"files/{index[absolute]}/{name}?v={stamp[0]}-{stamp[1]}"

        document = view_document(source, compilation, url)
        document["generation"] = generation
        return Snapshot(
            generation,
            json.dumps(document, separators=(",", ":")).encode("utf-8"),
            textures,
            watched,
            compilation,
            url,
        )

    def changed_files(self) -> bool:
        return any(_stamp(path) != stamp for path, stamp in self.snapshot.watched.items())

    def rebuild(self) -> Snapshot:
        snapshot = self._build(self.snapshot.generation + 1)
        with self._changed:
            self.snapshot = snapshot
            self._changed.notify_all()
        return snapshot

    def wake_all(self) -> None:
        """Wake every waiting event stream (to end it)."""
        with self._changed:
            self._changed.notify_all()

    def wait_newer(self, generation: int, timeout: float) -> Snapshot:
        with self._changed:
            self._changed.wait_for(lambda: self.snapshot.generation > generation, timeout)
            return self.snapshot


def watch(live: LiveMaterial, stop: threading.Event, report: Callable[[Snapshot], None]) -> None:
    """Poll until `stop`; rebuild on every change of a watched file."""
    while not stop.wait(POLL_SECONDS):
        if live.changed_files():
            report(live.rebuild())


class _Handler(http.server.BaseHTTPRequestHandler):
    server: ViewServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
        pass  # the terminal shows compiles, not requests

    def do_GET(self) -> None:  # noqa: N802 (the stdlib's name)
        if not self._host_allowed():
            self._send(403, b"forbidden host\n", "text/plain; charset=utf-8")
            return
        route = urllib.parse.urlsplit(self.path).path
        live = self.server.live
        if route in ("/", "/index.html"):
            boot = {"transport": "server", "material": live.material}
            self._send(200, linked_page(boot).encode("utf-8"), "text/html; charset=utf-8")
        elif route.lstrip("/") in ASSETS:
            name = route.lstrip("/")
            kind = "text/javascript" if name.endswith(".js") else "text/css"
            self._send(200, asset(name).encode("utf-8"), f"{kind}; charset=utf-8")
        elif route == "/document":
            self._send(200, live.snapshot.document, "application/json")
        elif route == "/events":
            self._events()
        elif route == "/node":
            query = urllib.parse.parse_qs(urllib.parse.urlsplit(self.path).query)
            material, binding = query.get("material", [""])[0], query.get("name", [""])[0]
            program = live.snapshot.node_program(material, binding)
            if program is None:
                self._send(404, b"no such node\n", "text/plain; charset=utf-8")
            else:
                self._send(200, program, "application/json")
        elif route.startswith("/mesh/") and route.endswith(".bin") and route[6:-4] in MESHES:
            self._send(200, mesh_buffer(route[6:-4]), "application/octet-stream", cache=True)
        elif route.startswith("/files/"):
            self._texture(route[len("/files/") :])
        else:
            self._send(404, b"not found\n", "text/plain; charset=utf-8")

    def _host_allowed(self) -> bool:
        if not self.server.loopback_only:
            return True
        host = (self.headers.get("Host") or "").rsplit(":", 1)[0].strip("[]").lower()
        return host in ("127.0.0.1", "localhost", "::1")

    def _texture(self, rest: str) -> None:
        textures = self.server.live.snapshot.textures
        key, _, name = rest.partition("/")
        known = key.isdigit() and int(key) < len(textures)
        # The name must be the texture's own: one URL per file, nothing else answers.
        if not known or name != urllib.parse.quote(os.path.basename(textures[int(key)])):
            self._send(404, b"not a texture of this material\n", "text/plain; charset=utf-8")
            return
        path = textures[int(key)]
        try:
            with open(path, "rb") as handle:
                data = handle.read()
        except OSError:
            self._send(404, b"texture unreadable\n", "text/plain; charset=utf-8")
            return
        self._send(200, data, texture_kind(path))

    def _events(self) -> None:
        live = self.server.live
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        snapshot = live.snapshot
        try:
            while not self.server.stopping.is_set():
                self.wfile.write(b"event: document\ndata: " + snapshot.document + b"\n\n")
                self.wfile.flush()
                newer = live.wait_newer(snapshot.generation, KEEPALIVE_SECONDS)
                while newer.generation == snapshot.generation:
                    if self.server.stopping.is_set():
                        return
                    self.wfile.write(b": keepalive\n\n")
                    self.wfile.flush()
                    newer = live.wait_newer(snapshot.generation, KEEPALIVE_SECONDS)
                snapshot = newer
        except (BrokenPipeError, ConnectionResetError):
            return

    def _send(self, status: int, body: bytes, kind: str, cache: bool = False) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "max-age=3600" if cache else "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(body)


class ViewServer(http.server.ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, live: LiveMaterial, host: str, port: int) -> None:
        self.live = live
        self.loopback_only = host in ("127.0.0.1", "localhost", "::1")
        self.stopping = threading.Event()
        super().__init__((host, port), _Handler)

    @property
    def url(self) -> str:
        host, port = str(self.server_address[0]), self.server_address[1]
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}/"

    def shutdown(self) -> None:
        self.stopping.set()
        self.live.wake_all()
        super().shutdown()

    def watch_in_background(self, report: Callable[[Snapshot], None] = lambda _: None) -> None:
        """Rebuild on every change until the server stops."""
        threading.Thread(target=watch, args=(self.live, self.stopping, report), daemon=True).start()

    def start(self) -> ViewServer:
        """Serve and watch on daemon threads (tests, benchmarks, scripts); stop() ends both."""
        threading.Thread(
            target=self.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        ).start()
        self.watch_in_background()
        return self

    def stop(self) -> None:
        self.shutdown()
        self.server_close()


def serve(
    live: LiveMaterial,
    host: str,
    port: int,
    on_ready: Callable[[ViewServer], None],
    report: Callable[[Snapshot], None],
) -> None:
    """Serve until interrupted (KeyboardInterrupt ends it cleanly)."""
    server = ViewServer(live, host, port)
    server.watch_in_background(report)
    on_ready(server)
    try:
        server.serve_forever(poll_interval=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        server.stopping.set()
        live.wake_all()
        server.server_close()
