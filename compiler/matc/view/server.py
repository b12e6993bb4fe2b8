"""`matc view FILE.mat`: the viewer page on a local HTTP server, live.

A watcher thread polls the .mat file, every file it imports, every texture
its materials read and every environment image its scenes name; on a change
it recompiles and pushes the new document to every open page over
Server-Sent Events. The server answers only its own routes:

    /                 the page          /viewer.js, /viewer.css   its assets
    /events           the documents (SSE)   /document   the current one (JSON)
    /events?scene=S, /document?scene=S   the same, the materials built in the
                      written scene S (one the compiled file sees, by its exact
                      name; built from that compile's analysis when first asked)
    /node?material=M&name=N   a node preview's program, compiled on demand
                      (N: a binding, or @K.NAME inside the K-th custom node call)
    /glsl?material=M[&scene=S]  the material's GLSL 4.00 twin, written when the page asks
    /mesh/NAME.bin    a preview mesh (payload.mesh_buffer); with --mesh FILE,
                      /mesh/file.bin: the arrays read from FILE (payload.MeshFile),
                      never the file itself; /mesh/file.bin?scene=S: those of the
                      mesh file written scene S names (`mesh = "model.glb"`), S one
                      the compiled file sees, without --mesh (which replaces it)
    /files/K/NAME     the K-th texture the current materials read
    /environment/S.bin  the prefiltered cube map of written scene S's environment
                      (view/environment.py), only where S is a scene the compiled
                      file sees whose build there has image-based light; made from
                      that compile's scene, never from anything the URL names

Anything else is 404, including every other file in the folder, `..` and
absolute paths: a texture is reachable only by its index in the current
document (ASCII digits, no leading zero), never by a path from the URL, and
only when texture_files.py allows it (compiled as an image, inside the .mat
file's folder or an --allow-dir one, a regular file of at most 256 MiB, sent
with its image format's type). Requests whose Host header names another
machine are refused (a web page elsewhere cannot reach the server through DNS
rebinding). Every response forbids framing, cross-origin reads and any script,
style or connection from elsewhere (SECURITY_HEADERS).

Connections: a backlog of 128 (a page opens several at once), and a client
that sends nothing for ServeOptions.timeout seconds (30) is dropped, so a slow
or stalled client cannot hold a thread for ever; the event stream only writes,
so it lives as long as the page reads it.
"""

from __future__ import annotations

import http.server
import json
import os
import re
import socket
import sys
import threading
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from matc import ir
from matc.diagnostics import render_text
from matc.driver import Compilation, Files
from matc.imports import FileCache, LoadedFile, candidates, search_path
from matc.ir.scene import Mesh
from matc.preview.meshes import MESHES
from matc.syntax import tree as ast
from matc.view.environment import ROUTE as ENVIRONMENT_ROUTE
from matc.view.environment import environment_bytes
from matc.view.page import ASSETS, asset, linked_page
from matc.view.payload import (
    FILE_MESH,
    TARGET,
    MeshFile,
    TextureUrl,
    ViewOptions,
    compile_for_view,
    desktop_shaders,
    mesh_buffer,
    node_program,
    referenced_textures,
    view_document,
)
from matc.view.scenes import against_mesh_file, build_in_scene, find_scene, scene_mesh_buffer
from matc.view.texture_files import (
    MAX_TEXTURE_BYTES,
    OpenTexture,
    TexturePolicy,
    allowed_folders,
    open_texture,
    outside,
)

POLL_SECONDS = 0.02  # a save is seen within 20 ms
KEEPALIVE_SECONDS = 15.0
CONNECTION_TIMEOUT_SECONDS = 30.0
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")
# What the viewer page needs and nothing more: its own script, style, textures
# and event stream; the favicon is a data: URI. No page may frame it.
CONTENT_SECURITY_POLICY = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)
SECURITY_HEADERS = (
    ("Content-Security-Policy", CONTENT_SECURITY_POLICY),
    ("X-Frame-Options", "DENY"),
    ("Cross-Origin-Resource-Policy", "same-origin"),
    ("X-Content-Type-Options", "nosniff"),
    ("Referrer-Policy", "no-referrer"),
)
_INDEX = re.compile(r"0|[1-9][0-9]{0,5}")  # a texture's index in /files/K/NAME
_HOST = re.compile(r"\[([0-9a-f:.]+)\](?::[0-9]*)?|([^:\[\]]*)(?::[0-9]*)?")
Stamp = tuple[int, int, int] | None


def _stamp(path: str) -> Stamp:
    try:
        info = os.stat(path)
    except OSError:
        return None
    return (info.st_mtime_ns, info.st_size, info.st_ino)


class SceneBuilds:
    """A snapshot's materials built in each written scene a page picked, each
    scene once (a page's stream and its reload ask for the same)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._built: dict[str, tuple[Compilation, bytes]] = {}
        self._environments: dict[str, bytes] = {}
        self._meshes: dict[str, bytes | None] = {}

    def get(self, snapshot: Snapshot, name: str) -> tuple[Compilation, bytes] | None:
        """None when the compiled file sees no scene of that name."""
        scene = find_scene(snapshot.compilation, name)
        if scene is None:
            return None
        with self._lock:
            if name not in self._built:
                built = build_in_scene(snapshot.compilation, scene, TARGET, snapshot.mesh)
                document = view_document(
                    snapshot.compilation.analysis.source,
                    built,
                    snapshot.texture_url,
                    desktop_glsl=False,
                    scene=name,
                )
                document["generation"] = snapshot.generation
                text = json.dumps(document, separators=(",", ":")).encode("utf-8")
                self._built[name] = (built, text)
            return self._built[name]

    def environment(self, snapshot: Snapshot, name: str) -> bytes | None:
        """The data of the scene's environment, where its build has image-based
        light (None: no such scene, or none of its builds binds one)."""
        built = self.get(snapshot, name)
        scene = find_scene(snapshot.compilation, name)
        lit = built is not None and any(b.shaders.interface.environment for b in built[0].builds)
        if not lit or scene is None or scene.environment is None:
            return None
        with self._lock:
            if name not in self._environments:
                self._environments[name] = environment_bytes(scene)
            return self._environments[name]

    def mesh(self, snapshot: Snapshot, name: str) -> bytes | None:
        """The arrays of the mesh file scene `name` writes, read once (None: no
        such scene, or it writes no readable file: scenes.scene_mesh_buffer)."""
        scene = find_scene(snapshot.compilation, name)
        if scene is None:
            return None
        with self._lock:
            if name not in self._meshes:
                self._meshes[name] = scene_mesh_buffer(scene)
            return self._meshes[name]


@dataclass(frozen=True)
class Snapshot:
    """One compile of the file: the document and what it lets the page fetch."""

    generation: int
    document: bytes  # JSON
    textures: tuple[str, ...]  # absolute paths; /files/K/ serves textures[K]
    servable: frozenset[int]  # the K that compiled as images inside the allowed folders
    notes: tuple[str, ...]  # for the terminal: why a texture that compiled is not served
    watched: dict[str, Stamp]
    compilation: Compilation
    texture_url: TextureUrl
    scenes: SceneBuilds = field(default_factory=SceneBuilds, compare=False)
    mesh: Mesh | None = None  # what --mesh FILE provides: the scenes' builds are specialised to it

    @property
    def ok(self) -> bool:
        return self.compilation.ok

    @property
    def diagnostics(self) -> list[str]:
        """Rendered, for the terminal (each at its own file's line)."""
        sources = self.compilation.analysis.sources
        return [render_text(sources, d) for d in self.compilation.diagnostics]

    def node_program(self, material: str, binding: str) -> bytes | None:
        """A node preview's program (JSON), compiled when the page asks for it."""
        program = node_program(self.compilation.analysis, material, binding, self.texture_url)
        return None if program is None else json.dumps(program, separators=(",", ":")).encode()

    def desktop_shaders(self, material: str, scene: str | None = None) -> bytes | None:
        """A material's GLSL 4.00 twin (JSON), written when the page shows it."""
        compilation = self.compilation if scene is None else self.scene_compilation(scene)
        ok = compilation is not None and compilation.ok
        shaders = desktop_shaders(compilation, material) if compilation and ok else None
        return None if shaders is None else json.dumps(shaders, separators=(",", ":")).encode()

    def scene_document(self, scene: str | None) -> bytes | None:
        """The document (JSON) with the materials built in a written scene the
        file sees (None: the default's); None for a name it does not see. A
        file with errors has one document, its diagnostics, for every scene."""
        if scene is None or not self.ok:
            seen = scene is None or find_scene(self.compilation, scene) is not None
            return self.document if seen else None
        built = self.scenes.get(self, scene)
        return None if built is None else built[1]

    def environment(self, scene: str) -> bytes | None:
        """The data the page binds for a written scene's environment (SceneBuilds.environment)."""
        return self.scenes.environment(self, scene) if self.ok else None

    def scene_mesh(self, scene: str) -> bytes | None:
        """What mesh/file.bin?scene=S serves: the mesh file S writes, where no
        --mesh FILE replaces every scene's mesh (self.mesh) and the file compiled."""
        return self.scenes.mesh(self, scene) if self.ok and self.mesh is None else None

    def scene_compilation(self, scene: str) -> Compilation | None:
        built = self.scenes.get(self, scene) if self.ok else None
        return None if built is None else built[0]


class LiveMaterial:
    """The current snapshot of one .mat file, rebuilt when it, a file it
    imports or a texture changes."""

    def __init__(
        self,
        path: str,
        material: str | None = None,
        allow_dirs: tuple[str, ...] = (),
        include: tuple[str, ...] = (),
        scene: str | None = None,
        mesh_file: MeshFile | None = None,
    ) -> None:
        self.path = path  # as the user wrote it: diagnostics name it so
        self.mesh_file = mesh_file  # --mesh FILE, read once: the page draws it
        self._absolute = os.path.abspath(path)
        self.material = material
        self.scene = scene  # the written scene the page picks first (--scene)
        self.folders = allowed_folders(path, allow_dirs)  # textures are served from these
        self._options = ViewOptions(include, std_scenes=scene is not None)
        # The imported files the last compile parsed, and nothing older (a cache
        # kept for ever would add a parse for each save of a library): a save of
        # the viewed file parses that file alone (patterns.mat's four std
        # imports: a rebuild 7.3 ms CPU against 15.6; basic.mat 2.6 against 6.5).
        self._parsed = FileCache()
        self._changed = threading.Condition()
        self.snapshot = self._build(0, {})

    def _build(self, generation: int, imported: dict[str, Stamp]) -> Snapshot:
        """`imported`: the stamps of the files the last compile imported, taken
        before it read them, so a change made during this compile is not missed."""
        watched = {self._absolute: _stamp(self._absolute), **imported}
        options = replace(self._options, files=Files(cache=self._parsed))
        source, compilation = compile_for_view(self.path, self.material, options)
        self._parsed = _last_files(compilation, self._parsed)
        if self.mesh_file is not None:  # the default's shaders are drawn on it too
            compilation = against_mesh_file(compilation, self.mesh_file.attributes)
        for path in self._import_files(compilation):  # new imports: stamped after the read
            watched.setdefault(path, _stamp(path))
        # Every texture the file names, indexed now: a node preview compiled later
        # may read one the lit shader left out.
        textures = tuple(referenced_textures(compilation))
        index = {path: k for k, path in enumerate(textures)}
        for path in [*textures, *_environment_files(compilation)]:
            watched[path] = _stamp(path)

        def url(absolute: str, written: str) -> str:
            stamp = watched.get(absolute) or (0, 0, 0)
            name = urllib.parse.quote(os.path.basename(absolute))
            return f"files/{index[absolute]}/{name}?v={stamp[0]}-{stamp[1]}"

        # The GLSL 4.00 twin is written when the page asks for it (GET /glsl),
        # not on every save: the page draws the GLSL ES program only.
        document = view_document(source, compilation, url, desktop_glsl=False)
        document["generation"] = generation
        rejected = _rejected(compilation)
        images = [k for k, path in enumerate(textures) if path not in rejected]
        far = [k for k in images if outside(textures[k], self.folders)]
        return Snapshot(
            generation,
            json.dumps(document, separators=(",", ":")).encode("utf-8"),
            textures,
            frozenset(images) - frozenset(far),
            tuple(self._outside_note(textures[k]) for k in far),
            watched,
            compilation,
            url,
            mesh=None if self.mesh_file is None else self.mesh_file.attributes,
        )

    def _outside_note(self, path: str) -> str:
        folders = ", ".join(self.folders)
        return f"matc view: not serving {path}: it is outside {folders} (--allow-dir DIR adds one)"

    def changed_files(self) -> bool:
        return any(_stamp(path) != stamp for path, stamp in self.snapshot.watched.items())

    def _import_files(self, compilation: Compilation) -> list[str]:
        """Absolute paths of every file the compile imported (directly or not),
        and of every place each import is looked for first (where a missing
        one may appear, or one that would be found before it)."""
        program = compilation.analysis.program
        if program is None:
            return []
        search = search_path(self._options.include)
        places = [p for f in program.files for i, _ in f.imports for p in _places(i, f, search)]
        found = [f.source.path for f in program.files[1:]]
        return list(dict.fromkeys(os.path.abspath(p) for p in [*found, *places]))

    def rebuild(self) -> Snapshot:
        known = self._import_files(self.snapshot.compilation)
        snapshot = self._build(self.snapshot.generation + 1, {p: _stamp(p) for p in known})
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


def _last_files(compilation: Compilation, cache: FileCache) -> FileCache:
    """The cache with only the imported files this compile used."""
    program = compilation.analysis.program
    files = program.files[1:] if program is not None else ()
    return FileCache({(f.key, f.source.text): f for f in files}, cache.next_base)


def _places(statement: ast.Import, importer: LoadedFile, search: tuple[str, ...]) -> list[str]:
    """Where an import is looked for, up to the file it found."""
    places = candidates(statement.path.value, importer.source.path, search)
    found = [k for k, place in enumerate(places) if os.path.isfile(place)]
    return list(places[: found[0] + 1] if found else places)


def _environment_files(compilation: Compilation) -> list[str]:
    """Absolute paths of the environment images the file's scenes name (a
    change re-folds their light: the page's scene is built again)."""
    return [
        os.path.abspath(os.path.join(scene.source_dir or "", scene.environment.source))
        for scene in compilation.analysis.scenes
        if scene.environment is not None and scene.environment.is_file
    ]


def _rejected(compilation: Compilation) -> set[str]:
    """Absolute paths of the textures the compile rejected: E024 (not a file) or
    E030 (not an image), reported at one of the texture's nodes."""
    spans = {d.span for d in compilation.diagnostics if d.code in ("E024", "E030")}
    return {
        os.path.abspath(os.path.join(m.source_dir or "", node.attr))
        for m in compilation.analysis.checked
        for node in m.nodes
        if node.op == ir.TEXTURE and isinstance(node.attr, str) and node.span in spans
    }


def _scene_query(query: str) -> str | None:
    """`scene=NAME` of a query (None: absent or empty, the default)."""
    return urllib.parse.parse_qs(query).get("scene", [""])[0] or None


def host_name(header: str) -> str:
    """The name in a Host header without its port (`[::1]:8137`, `[::1]` -> `::1`;
    `localhost:80` -> `localhost`); '' when malformed."""
    found = _HOST.fullmatch(header.strip().lower())
    return "" if found is None else found.group(1) or found.group(2)


def watch(live: LiveMaterial, stop: threading.Event, report: Callable[[Snapshot], None]) -> None:
    """Poll until `stop`; rebuild on every change of a watched file."""
    while not stop.wait(POLL_SECONDS):
        if live.changed_files():
            report(live.rebuild())


class _Handler(http.server.BaseHTTPRequestHandler):
    server: ViewServer
    protocol_version = "HTTP/1.1"
    # A malformed or HTTP/0.9 request line would be answered HTTP/0.9-style, with
    # no headers at all: answer it as 1.0, so it carries SECURITY_HEADERS too.
    default_request_version = "HTTP/1.0"
    # send_error's pages (400, 414, 501) are text, not the stdlib's HTML
    error_message_format = "%(code)d %(message)s\n"
    error_content_type = "text/plain; charset=utf-8"

    def setup(self) -> None:
        super().setup()
        # Reads and writes: a client that sends (or takes) nothing is dropped.
        self.connection.settimeout(self.server.options.timeout)

    def end_headers(self) -> None:
        """Every response, errors and the event stream included, carries them."""
        for name, value in SECURITY_HEADERS:
            self.send_header(name, value)
        super().end_headers()

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
        pass  # the terminal shows compiles, not requests

    def do_GET(self) -> None:  # noqa: N802 (the stdlib's name)
        if not self._host_allowed():
            self._send(403, b"forbidden host\n", "text/plain; charset=utf-8")
            return
        # Split by hand: urlsplit raises on some targets (`//[`), and only the path matters.
        route, _, query = self.path.partition("?")
        live = self.server.live
        if route in ("/", "/index.html"):
            boot = {"transport": "server", "material": live.material, "scene": live.scene}
            if live.mesh_file is not None:
                boot.update(mesh=FILE_MESH, mesh_file=live.mesh_file.name)
            self._send(200, linked_page(boot).encode("utf-8"), "text/html; charset=utf-8")
        elif route.lstrip("/") in ASSETS:
            name = route.lstrip("/")
            kind = "text/javascript" if name.endswith(".js") else "text/css"
            self._send(200, asset(name).encode("utf-8"), f"{kind}; charset=utf-8")
        elif route == "/document":
            scene = _scene_query(query)
            document = live.snapshot.scene_document(scene)
            self._json(document, b"no such scene\n")
        elif route == "/events":
            self._events(_scene_query(query))
        elif route == "/node":
            fields = urllib.parse.parse_qs(query)
            material, binding = fields.get("material", [""])[0], fields.get("name", [""])[0]
            self._json(live.snapshot.node_program(material, binding), b"no such node\n")
        elif route == "/glsl":
            material = urllib.parse.parse_qs(query).get("material", [""])[0]
            shaders = live.snapshot.desktop_shaders(material, _scene_query(query))
            self._json(shaders, b"no such material\n")
        elif route.startswith("/mesh/") and route.endswith(".bin") and route[6:-4] in MESHES:
            self._send(200, mesh_buffer(route[6:-4]), "application/octet-stream", cache=True)
        elif route == f"/mesh/{FILE_MESH}.bin" and (scene := _scene_query(query)) is not None:
            data = live.snapshot.scene_mesh(scene)
            if data is None:
                self._send(404, b"no such mesh\n", "text/plain; charset=utf-8")
            else:
                self._send(200, data, "application/octet-stream")
        elif route == f"/mesh/{FILE_MESH}.bin" and live.mesh_file is not None:
            self._send(200, live.mesh_file.buffer, "application/octet-stream")
        elif route.startswith("/files/"):
            self._texture(route[len("/files/") :])
        elif route.startswith("/" + ENVIRONMENT_ROUTE) and route.endswith(".bin"):
            data = live.snapshot.environment(route[len(ENVIRONMENT_ROUTE) + 1 : -4])
            if data is None:
                self._send(404, b"no such environment\n", "text/plain; charset=utf-8")
            else:
                self._send(200, data, "application/octet-stream")
        else:
            self._send(404, b"not found\n", "text/plain; charset=utf-8")

    def _json(self, body: bytes | None, missing: bytes) -> None:
        if body is None:
            self._send(404, missing, "text/plain; charset=utf-8")
        else:
            self._send(200, body, "application/json")

    def _host_allowed(self) -> bool:
        if not self.server.loopback_only:
            return True
        return host_name(self.headers.get("Host") or "") in LOOPBACK_NAMES

    def _texture(self, rest: str) -> None:
        snapshot = self.server.live.snapshot
        key, _, name = rest.partition("/")
        index = int(key) if _INDEX.fullmatch(key) else len(snapshot.textures)
        # The name must be the texture's own: one URL per file, nothing else answers.
        known = index < len(snapshot.textures)
        if not known or name != urllib.parse.quote(os.path.basename(snapshot.textures[index])):
            self._send(404, b"not a texture of this material\n", "text/plain; charset=utf-8")
            return
        opened: OpenTexture | str = "it did not compile as an image, or lies outside the folders"
        if index in snapshot.servable:  # and again now, on the file as it is
            opened = open_texture(snapshot.textures[index], self.server.texture_policy)
        if isinstance(opened, str):
            why = f"texture not served: {opened}\n".encode()
            self._send(404, why, "text/plain; charset=utf-8")
        else:
            self._send_texture(opened)

    def _send_texture(self, texture: OpenTexture) -> None:
        self.send_response(200)
        self.send_header("Content-Type", texture.kind)
        self.send_header("Content-Length", str(texture.size))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        try:
            complete = texture.stream(self.wfile.write)
        except (BrokenPipeError, ConnectionResetError):
            complete = False
        self.close_connection = self.close_connection or not complete

    def _events(self, scene: str | None) -> None:
        """The documents of the default, or of a written scene: a generation
        whose file no longer sees the scene sends the default's (the page
        goes back to it)."""
        live = self.server.live
        if live.snapshot.scene_document(scene) is None:
            self._send(404, b"no such scene\n", "text/plain; charset=utf-8")
            return
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        snapshot = live.snapshot
        try:
            while not self.server.stopping.is_set():
                document = snapshot.scene_document(scene) or snapshot.document
                self.wfile.write(b"event: document\ndata: " + document + b"\n\n")
                self.wfile.flush()
                newer = live.wait_newer(snapshot.generation, KEEPALIVE_SECONDS)
                while newer.generation == snapshot.generation:
                    if self.server.stopping.is_set():
                        return
                    self.wfile.write(b": keepalive\n\n")
                    self.wfile.flush()
                    newer = live.wait_newer(snapshot.generation, KEEPALIVE_SECONDS)
                snapshot = newer
        except OSError:  # the page went away, or stopped reading for `timeout` seconds
            return

    def _send(self, status: int, body: bytes, kind: str, cache: bool = False) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "max-age=3600" if cache else "no-store")
        self.end_headers()
        self.wfile.write(body)


@dataclass(frozen=True)
class ServeOptions:
    timeout: float = CONNECTION_TIMEOUT_SECONDS  # seconds a connection may send nothing
    max_texture_bytes: int = MAX_TEXTURE_BYTES


class ViewServer(http.server.ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = 128  # listen backlog: 5 made the 6th of 20 connections wait 1 s

    def __init__(
        self, live: LiveMaterial, host: str, port: int, options: ServeOptions = ServeOptions()
    ) -> None:
        self.live = live
        self.options = options
        self.texture_policy = TexturePolicy(live.folders, options.max_texture_bytes)
        self.loopback_only = host in LOOPBACK_NAMES
        self.stopping = threading.Event()
        self.address_family = socket.AF_INET6 if ":" in host else socket.AF_INET
        super().__init__((host, port), _Handler)

    @property
    def url(self) -> str:
        host, port = str(self.server_address[0]), self.server_address[1]
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}/"

    def handle_error(self, request: Any, client_address: Any) -> None:
        if isinstance(sys.exc_info()[1], ConnectionError | TimeoutError):
            return  # the client went away or stalled: nothing to report
        super().handle_error(request, client_address)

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
    options: ServeOptions = ServeOptions(),
) -> None:
    """Serve until interrupted (KeyboardInterrupt ends it cleanly)."""
    server = ViewServer(live, host, port, options)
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
