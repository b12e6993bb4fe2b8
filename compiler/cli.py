"""The `matc` command line: build, check, fmt.

Exit status: 0 success, 1 when any error was reported (or `fmt --check` found a
file to reformat), 2 on bad usage. Diagnostics go to stderr, as text like a C
compiler's or as JSON. A build writes nothing unless every input compiled, and
writes each file atomically.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass

from matc import __version__
from matc.backends.manifest import manifest
from matc.diagnostics import Diagnostic, render_json, render_text
from matc.driver import Compilation, CompileOptions, compile_source, load
from matc.parser import parse
from matc.printer import format_file
from matc.source import Source, Span


@dataclass(frozen=True)
class Report:
    source: Source
    diagnostics: tuple[Diagnostic, ...]


def _print_reports(reports: Sequence[Report], form: str) -> None:
    if form == "json":
        sys.stderr.write(render_json([(r.source, r.diagnostics) for r in reports]) + "\n")
        return
    for report in reports:
        for diagnostic in report.diagnostics:
            sys.stderr.write(render_text(report.source, diagnostic) + "\n")


def write_atomically(path: str, text: str) -> None:
    """Write via a temporary file in the same folder and rename over the target."""
    directory = os.path.dirname(path) or "."
    os.makedirs(directory, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=directory, prefix=".matc-", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as out:
            out.write(text)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _compile_all(paths: Sequence[str], options: CompileOptions) -> list[Compilation | Report]:
    results: list[Compilation | Report] = []
    for path in paths:
        source, problem = load(path)
        if problem is not None:
            results.append(Report(source, (problem,)))
        else:
            results.append(compile_source(source, options))
    return results


def _reports(results: Sequence[Compilation | Report]) -> list[Report]:
    return [
        r if isinstance(r, Report) else Report(r.analysis.source, r.diagnostics) for r in results
    ]


def _failed(reports: Sequence[Report]) -> bool:
    return any(d.is_error for r in reports for d in r.diagnostics)


def _missing_material(results: Sequence[Compilation | Report], wanted: str | None) -> list[Report]:
    """`--material NAME` that no input file defines: E029, reported once."""
    compilations = [r for r in results if isinstance(r, Compilation)]
    if wanted is None or not compilations or any(c.analysis.checked for c in compilations):
        return []
    names = list(
        dict.fromkeys(m.name.text for c in compilations for m in c.analysis.tree.materials)
    )
    problem = Diagnostic(
        "E029", Span(0, 0), f"no material named '{wanted}' (found: {', '.join(names) or 'none'})"
    )
    return [Report(compilations[0].analysis.source, (problem,))]


def _options(args: argparse.Namespace) -> CompileOptions:
    return CompileOptions(optimise=not args.O0, material=args.material)


def cmd_check(args: argparse.Namespace) -> int:
    results = _compile_all(args.files, _options(args))
    reports = _reports(results) + _missing_material(results, args.material)
    reports += _name_clashes([r for r in results if isinstance(r, Compilation)])
    _print_reports(reports, args.diagnostics_format)
    return 1 if _failed(reports) else 0


def _outputs(compilation: Compilation, out_dir: str) -> dict[str, str]:
    files: dict[str, str] = {}
    source = compilation.analysis.source
    for build in compilation.builds:
        name = build.material.ir.name
        files[os.path.join(out_dir, f"{name}.frag")] = build.shaders.fragment
        files[os.path.join(out_dir, f"{name}.vert")] = build.shaders.vertex
        files[os.path.join(out_dir, f"{name}.json")] = manifest(
            build.material, build.shaders.interface, source.path, out_dir, __version__
        )
    return files


def _make_escape(path: str) -> str:
    return path.replace("\\", "\\\\").replace(" ", "\\ ").replace("$", "$$").replace("#", "\\#")


def depfile_text(targets: Sequence[str], prerequisites: Sequence[str]) -> str:
    """A make rule, plus an empty rule per prerequisite (a deleted texture then
    rebuilds instead of breaking make, as gcc -MP does)."""
    head = " ".join(_make_escape(t) for t in targets)
    deps = " ".join(_make_escape(p) for p in prerequisites)
    lines = [f"{head}: {deps}", ""]
    lines += [f"{_make_escape(p)}:\n" for p in prerequisites]
    return "\n".join(lines)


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
    files: dict[str, str] = {}
    for compilation in compilations:
        outputs = _outputs(compilation, args.output)
        files.update(outputs)
        source = compilation.analysis.source
        deps = [source.path, *sorted({t for b in compilation.builds for t in b.textures})]
        if args.MD:
            stem = os.path.splitext(os.path.basename(source.path))[0]
            targets = [args.MT] if args.MT else sorted(outputs)
            files[os.path.join(args.output, f"{stem}.d")] = depfile_text(targets, deps)
    if args.depfile:
        targets = [args.MT] if args.MT else sorted(p for p in files if not p.endswith(".d"))
        deps = sorted(
            {c.analysis.source.path for c in compilations}
            | {t for c in compilations for b in c.builds for t in b.textures}
        )
        files[args.depfile] = depfile_text(targets, deps)
    for path, text in sorted(files.items()):
        write_atomically(path, text)
        if args.verbose:
            print(path)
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
        formatted = format_file(parsed.tree, source.text)
        if formatted == source.text:
            continue
        if args.check:
            print(f"would reformat {path}")
            status = 1
        else:
            write_atomically(path, formatted)
            print(f"reformatted {path}")
    _print_reports(reports, "text")
    return 1 if reports else status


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
    build.add_argument("--print", action="store_true", help="print the fragment shader only")
    build.add_argument("--depfile", metavar="FILE", help="write a make rule of the inputs")
    build.add_argument("-MD", action="store_true", help="write DIR/<file>.d beside the outputs")
    build.add_argument("-MT", metavar="TARGET", help="the depfile rule's target (default: outputs)")
    build.add_argument("-v", "--verbose", action="store_true", help="list the files written")
    build.set_defaults(run=cmd_build)

    check_cmd = commands.add_parser("check", help="report diagnostics only")
    compile_flags(check_cmd)
    check_cmd.set_defaults(run=cmd_check)

    fmt = commands.add_parser("fmt", help="rewrite files in the canonical style")
    fmt.add_argument("files", nargs="+", metavar="FILE.mat")
    fmt.add_argument("--check", action="store_true", help="only report files that would change")
    fmt.set_defaults(run=cmd_fmt)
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
