"""The `matc` command line: build, check, fmt.

Exit status: 0 success, 1 when any error was reported (or `fmt --check` found a
file to reformat), 2 on bad usage. Diagnostics go to stderr, as text like a C
compiler's or as JSON. A build writes nothing unless every input compiled, and
writes each file atomically.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from collections.abc import Sequence
from typing import Any

from matc import __version__
from matc.backends.glsl import DEFAULT_TARGET, TARGETS
from matc.build_files import Destination, build_files, unwritable
from matc.build_files import write as build_files_write
from matc.cli_common import Report
from matc.cli_common import compile_all as _compile_all
from matc.cli_common import failed as _failed
from matc.cli_common import missing_material as _missing_material
from matc.cli_common import print_reports as _print_reports
from matc.cli_common import reports_of as _reports
from matc.diagnostics import Diagnostic
from matc.driver import Compilation, CompileOptions, load
from matc.graph.command import add_graph_parsers
from matc.outputs import write_all
from matc.parser import parse
from matc.printer import format_file
from matc.view.command import add_view_parser


def _options(args: argparse.Namespace) -> CompileOptions:
    return CompileOptions(
        optimise=not args.O0, material=args.material, target=getattr(args, "target", DEFAULT_TARGET)
    )


def cmd_check(args: argparse.Namespace) -> int:
    results = _compile_all(args.files, _options(args))
    reports = _reports(results) + _missing_material(results, args.material)
    reports += _name_clashes([r for r in results if isinstance(r, Compilation)])
    _print_reports(reports, args.diagnostics_format)
    return 1 if _failed(reports) else 0


def _name_clashes(compilations: Sequence[Compilation]) -> list[Report]:
    """Two input files defining the same material would write the same outputs."""
    first: dict[str, Compilation] = {}
    reports = []
    for compilation in compilations:
        for material in compilation.analysis.checked:
            earlier = first.setdefault(material.name, compilation)
            if earlier is compilation:
                continue
            where = earlier.analysis.source.path
            problem = Diagnostic(
                "E028",
                material.name_span,
                f"material '{material.name}' is also defined in {where}",
                notes=("both would be written to the same files",),
            )
            reports.append(Report(compilation.analysis.source, (problem,)))
    return reports


def cmd_build(args: argparse.Namespace) -> int:
    results = _compile_all(args.files, _options(args))
    reports = _reports(results) + _missing_material(results, args.material)
    _print_reports(reports, args.diagnostics_format)
    if _failed(reports):
        return 1
    compilations = [r for r in results if isinstance(r, Compilation)]
    clashes = _name_clashes(compilations)
    if clashes:
        _print_reports(clashes, args.diagnostics_format)
        return 1
    if args.print:
        for compilation in compilations:
            for build in compilation.builds:
                sys.stdout.write(build.shaders.fragment)
        return 0
    to = Destination(args.output, args.target, args.depfile, args.MD, args.MT)
    files, problems = build_files(compilations, to)
    problems = problems or build_files_write(files, compilations)
    if problems:
        _print_reports(problems, args.diagnostics_format)
        return 1
    if args.verbose:
        print("\n".join(sorted(files)))
    return 0


def cmd_fmt(args: argparse.Namespace) -> int:
    reports: list[Report] = []
    status = 0
    for path in args.files:
        source, problem = load(path)
        if problem is not None:
            reports.append(Report(source, (problem,)))
            continue
        parsed = parse(source)
        if parsed.diagnostics:
            reports.append(Report(source, parsed.diagnostics))
            continue
        try:
            formatted = format_file(parsed.tree, source.text)
        except RecursionError:  # the printer recurses on expression depth
            print(f"{path}: error: an expression is nested too deeply to format", file=sys.stderr)
            status = 1
            continue
        if formatted == source.text:
            continue
        if args.check:
            print(f"would reformat {path}")
            status = 1
        else:
            unwritten = write_all({path: formatted})
            if unwritten is not None:
                reports.append(unwritable(unwritten))
                continue
            print(f"reformatted {path}")
    _print_reports(reports, "text")
    return 1 if reports else status


def _triple(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers like 1,0.5,0: {text!r}") from None
    return x, y, z


def _square(text: str) -> int:
    value = int(text) if text.isdigit() else -1
    if value < 1 or math.isqrt(value) ** 2 != value:
        raise argparse.ArgumentTypeError(f"a square number of samples (1, 4, 16, 64...): {text!r}")
    return value


def _positive(text: str) -> int:
    value = int(text) if text.isdigit() else 0
    if not 1 <= value <= 8192:
        raise argparse.ArgumentTypeError(f"a whole number from 1 to 8192: {text!r}")
    return value


def _image_bytes(path: str, frames: list[Any]) -> bytes:
    """PNG for one frame, an animated GIF for several (or for a .gif name)."""
    from matc.preview.render import to_8bit
    from PIL import Image

    images = [Image.fromarray(to_8bit(frame)[..., :3], "RGB") for frame in frames]
    data = io.BytesIO()
    if len(images) > 1 or path.lower().endswith(".gif"):
        images[0].save(
            data,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=40,
            loop=0,
            optimize=False,
        )
    else:
        images[0].save(data, format="PNG")
    return data.getvalue()


def cmd_preview(args: argparse.Namespace) -> int:
    from matc.preview.render import Camera, Light, Renderer, View
    from matc.preview.session import (
        built_from_manifest,
        built_materials,
        explain_driver_log,
        render_views,
    )
    from matc.preview.textures import TextureError

    if args.turntable and not args.output.lower().endswith(".gif"):
        print(
            "matc preview: --turntable writes an animated GIF: name the output *.gif",
            file=sys.stderr,
        )
        return 2
    if args.file.endswith(".json"):
        material = built_from_manifest(args.file)
    else:
        results = _compile_all([args.file], CompileOptions(material=args.material))
        reports = _reports(results) + _missing_material(results, args.material)
        _print_reports(reports, "text")
        if _failed(reports):
            return 1
        compilation = results[0]
        assert isinstance(compilation, Compilation)
        material = built_materials(compilation)[0]
    view = View(
        mesh=args.mesh,
        size=args.size,
        samples=args.samples,
        background=args.background,
        camera=Camera(args.yaw, args.pitch, args.distance, args.fov),
        light=Light(
            args.light_dir, args.light_color, args.diffuse_intensity, args.ambient_intensity
        ),
    )
    try:
        frames, log = render_views(
            Renderer(), material, view, sheet=args.sheet, turntable=args.turntable
        )
    except TextureError as error:
        print(f"{args.file}: error[E030]: {error}", file=sys.stderr)
        return 1
    unwritten = write_all({args.output: _image_bytes(args.output, frames)})
    if unwritten is not None:  # written as build writes: 0666 less the umask, atomically
        _print_reports([unwritable(unwritten)], "text")
        return 1
    if log is not None:
        print(
            f"{args.file}: error: the driver rejected the shader; drew the fallback material",
            file=sys.stderr,
        )
        for line in explain_driver_log(log, material.fragment, material.vertex):
            print(f"  {line}", file=sys.stderr)
        return 1
    return 0


def cmd_lsp(args: argparse.Namespace) -> int:
    from matc_lsp.server import main as serve

    status: int = serve()  # only this outermost layer knows LSP
    return status


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="matc", description="The .mat material compiler.")
    parser.add_argument("--version", action="version", version=f"matc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    def compile_flags(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("files", nargs="+", metavar="FILE.mat")
        sub.add_argument("--material", metavar="NAME", help="only this material")
        sub.add_argument("-O0", action="store_true", help="no folding or shared subexpressions")
        sub.add_argument("--diagnostics-format", choices=("text", "json"), default="text")

    build = commands.add_parser("build", help="write NAME.frag, NAME.vert and NAME.json")
    compile_flags(build)
    build.add_argument("-o", "--output", default=".", metavar="DIR", help="output folder")
    build.add_argument(
        "--target",
        choices=sorted(TARGETS),
        default=DEFAULT_TARGET,
        help=f"GLSL dialect (default {DEFAULT_TARGET}; glsl300es for WebGL2 and OpenGL ES 3)",
    )
    build.add_argument("--print", action="store_true", help="print the fragment shader only")
    build.add_argument("--depfile", metavar="FILE", help="write a make rule of the inputs")
    build.add_argument("-MD", action="store_true", help="write DIR/<file>.d beside the outputs")
    build.add_argument("-MT", metavar="TARGET", help="the depfile rule's target (default: outputs)")
    build.add_argument("-v", "--verbose", action="store_true", help="list the files written")
    build.set_defaults(run=cmd_build)

    check_cmd = commands.add_parser("check", help="report diagnostics only")
    compile_flags(check_cmd)
    check_cmd.set_defaults(run=cmd_check)

    preview = commands.add_parser("preview", help="render the material on a mesh to PNG or GIF")
    preview.add_argument(
        "file",
        metavar="FILE.mat|NAME.json",
        help="a .mat file, or a manifest that matc build wrote",
    )
    preview.add_argument("--material", metavar="NAME", help="which material (default: first)")
    preview.add_argument("-o", "--output", required=True, metavar="OUT.png|OUT.gif")
    preview.add_argument(
        "--mesh", default="sphere", choices=("sphere", "cube", "cylinder", "teapot", "plane")
    )
    preview.add_argument("--size", type=_positive, default=512, help="pixels per side (512)")
    preview.add_argument("--samples", type=_square, default=1, help="per pixel: 1, 4, 16, 64...")
    preview.add_argument("--yaw", type=float, default=30.0, metavar="DEG")
    preview.add_argument("--pitch", type=float, default=20.0, metavar="DEG")
    preview.add_argument("--distance", type=float, default=3.5, metavar="D")
    preview.add_argument("--fov", type=float, default=40.0, metavar="DEG")
    preview.add_argument(
        "--light-dir",
        type=_triple,
        default=(0.5, 0.7, 1.0),
        metavar="X,Y,Z",
        help="towards the light, in eye space",
    )
    preview.add_argument("--light-color", type=_triple, default=(1.0, 1.0, 1.0), metavar="R,G,B")
    preview.add_argument("--diffuse-intensity", type=float, default=1.0, metavar="F")
    preview.add_argument("--ambient-intensity", type=float, default=0.2, metavar="F")
    preview.add_argument("--background", type=_triple, default=(0.12, 0.12, 0.14), metavar="R,G,B")
    preview.add_argument(
        "--sheet", action="store_true", help="sphere, cube, cylinder and teapot side by side"
    )
    preview.add_argument(
        "--turntable",
        type=int,
        default=0,
        metavar="N",
        help="N frames about the Y axis, as an animated GIF",
    )
    preview.set_defaults(run=cmd_preview)

    fmt = commands.add_parser("fmt", help="rewrite files in the canonical style")
    fmt.add_argument("files", nargs="+", metavar="FILE.mat")
    fmt.add_argument("--check", action="store_true", help="only report files that would change")
    fmt.set_defaults(run=cmd_fmt)
    add_graph_parsers(commands)
    add_view_parser(commands)

    lsp = commands.add_parser("lsp", help="run the language server (LSP over stdio)")
    lsp.add_argument("--stdio", action="store_true", help="the transport (the only one)")
    lsp.set_defaults(run=cmd_lsp)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        status: int = args.run(args)
        return status
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 1


if __name__ == "__main__":
    sys.exit(main())
