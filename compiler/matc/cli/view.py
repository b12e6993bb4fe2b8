"""The `matc view` subcommand: serve the live viewer, or export it as one page."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from typing import TYPE_CHECKING, Any

from matc.cli.common import (
    Report,
    include_flag,
    missing_material,
    nothing_to_build,
    print_reports,
)
from matc.diagnostics import render_text
from matc.driver import Compilation
from matc.syntax.source import Source
from matc.view.texture_files import MAX_TEXTURE_BYTES

if TYPE_CHECKING:
    from matc.view.payload import MeshFile

DEFAULT_PORT = 8137


def add_view_parser(commands: Any) -> None:
    view = commands.add_parser(
        "view",
        help="draw the material live in the browser (WebGL2), or --export a page",
        description=(
            "Serve a live viewer page for FILE.mat. The server answers only its own "
            "routes; it sends a texture only when it compiled as an image, is a regular "
            f"file of at most {MAX_TEXTURE_BYTES // 2**20} MiB whose real path (symlinks "
            "resolved) lies in the .mat file's folder or an --allow-dir folder, and only "
            "with its image format's content type."
        ),
    )
    view.add_argument("file", metavar="FILE.mat")
    view.add_argument("--material", metavar="NAME", help="which material to show first")
    view.add_argument(
        "--scene",
        metavar="NAME",
        help="which written scene to show first (the page's scene picker lists the others)",
    )
    view.add_argument(
        "--mesh",
        metavar="FILE",
        help="also draw the mesh in FILE (.obj, .glb, .gltf, .ply), shown first; the written "
        "scenes are specialised to what it provides",
    )
    view.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help=f"({DEFAULT_PORT}; 0 picks a free one)"
    )
    view.add_argument(
        "--host", default="127.0.0.1", help="interface to listen on (127.0.0.1: this machine only)"
    )
    view.add_argument(
        "--allow-dir",
        metavar="DIR",
        action="append",
        default=[],
        help="also serve textures from DIR (repeatable; by default only the .mat file's folder)",
    )
    include_flag(view)
    view.add_argument("--open", action="store_true", help="open the page in the web browser")
    view.add_argument(
        "--export", metavar="OUT.html", help="write one self-contained page instead of serving"
    )
    view.set_defaults(run=run_view)


def _cannot_show(compilation: Compilation, wanted: str | None, scene: str | None) -> bool:
    """E029 as build and check report it, or E005 for a file of nodes only, or
    E056 for a --scene the file does not see (a file with errors says those instead)."""
    if not compilation.ok:
        return False
    reports = missing_material([compilation], wanted) or nothing_to_build([compilation])
    if not reports and scene is not None:
        reports = _unknown_scene(compilation, scene)
    print_reports(reports, "text")
    return bool(reports)


def _unknown_scene(compilation: Compilation, scene: str) -> list[Report]:
    """E056 as `matc build --scene` says it, for a scene the file does not see
    (its own, its imports' and, as `--scene` is given, the standard ones)."""
    from matc.variants import wanted_scenes

    analysis = compilation.analysis
    if analysis.program is None or any(s.name == scene for s in analysis.scenes):
        return []
    _, problems = wanted_scenes((scene,), analysis.scenes, analysis.program)
    return [Report(analysis.source, tuple(problems))]


def _print_diagnostics(compilation: Compilation) -> None:
    sources = compilation.analysis.sources
    for diagnostic in compilation.diagnostics:
        sys.stderr.write(render_text(sources, diagnostic) + "\n")


def run_view(args: argparse.Namespace) -> int:
    mesh_file, problem = _mesh_file(args.mesh)
    if problem:
        return 1
    if args.export:
        return _export(args, mesh_file)
    return _serve(args, mesh_file)


def _mesh_file(path: str | None) -> tuple[MeshFile | None, bool]:
    """--mesh FILE read (None without it), or True after printing its E060-E064."""
    if path is None:
        return None, False
    from matc.view.payload import MeshFile, read_mesh_file

    found = read_mesh_file(path)
    if isinstance(found, MeshFile):
        return found, False
    print_reports([Report(Source(path, ""), (found.diagnostic(),))], "text")
    return None, True


def _export(args: argparse.Namespace, mesh_file: MeshFile | None) -> int:
    from matc.cli.common import unwritable
    from matc.cli.outputs import write_all
    from matc.view.export import export_page
    from matc.view.payload import ViewOptions

    options = ViewOptions(tuple(args.include), std_scenes=args.scene is not None)
    _, compilation, html = export_page(args.file, args.material, options, args.scene, mesh_file)
    _print_diagnostics(compilation)
    if html is None or _cannot_show(compilation, args.material, args.scene):
        return 1
    error = write_all({args.export: html})
    if error is not None:  # E031, as matc build reports it
        print_reports([unwritable(error)], "text")
        return 1
    return 0


def _serve(args: argparse.Namespace, mesh_file: MeshFile | None) -> int:
    from matc.view.server import LiveMaterial, Snapshot, ViewServer, serve

    live = LiveMaterial(
        args.file, args.material, tuple(args.allow_dir), tuple(args.include), args.scene, mesh_file
    )
    compilation = live.snapshot.compilation
    if not os.path.isfile(args.file):
        _print_diagnostics(compilation)  # E004: cannot read it
        return 1
    if _cannot_show(compilation, args.material, args.scene):
        return 1

    def report(snapshot: Snapshot) -> None:
        for line in [*snapshot.diagnostics, *snapshot.notes]:
            sys.stderr.write(line + "\n")
        state = "compiled" if snapshot.ok else "has errors; the page keeps the last good shader"
        sys.stderr.write(f"matc view: {args.file} {state} (update {snapshot.generation})\n")
        sys.stderr.flush()

    def ready(server: ViewServer) -> None:
        print(f"matc view: serving {args.file} at {server.url} (Ctrl-C stops)", flush=True)
        if args.open:
            import webbrowser  # only to open a page

            webbrowser.open(server.url)

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # SIGTERM stops it as Ctrl-C does: sockets closed, exit 0

    signal.signal(signal.SIGTERM, interrupt)
    report(live.snapshot)
    try:
        serve(live, args.host, args.port, ready, report)
    except OSError as error:
        print(
            f"matc view: cannot listen on {args.host}:{args.port}: {error.strerror or error}"
            " (--port 0 picks a free port)",
            file=sys.stderr,
        )
        return 1
    return 0
