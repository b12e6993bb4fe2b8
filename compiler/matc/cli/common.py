"""What the commands share: compiling the files they are given and printing
the diagnostics, as `matc check`, `build` and `graph` all report them."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from matc.backends import DEFAULT_TARGET
from matc.cli.outputs import WriteError
from matc.diagnostics import CODES, Diagnostic, render_json, render_text
from matc.driver import Compilation, CompileOptions, Files, analyse, compile_source, load
from matc.imports import FileCache
from matc.syntax.source import Source, SourceMap, Span


@dataclass(frozen=True)
class Report:
    source: Source | SourceMap  # a source map for a file that imports others
    diagnostics: tuple[Diagnostic, ...]


def print_reports(reports: Sequence[Report], form: str) -> None:
    if form == "json":
        sys.stderr.write(render_json([(r.source, r.diagnostics) for r in reports]) + "\n")
        return
    for report in reports:
        for diagnostic in report.diagnostics:
            sys.stderr.write(render_text(report.source, diagnostic) + "\n")


# What a command makes of one loaded file (compile_source, or analysis_only).
Stage = Callable[[Source, CompileOptions, Files], Compilation]


def analysis_only(source: Source, options: CompileOptions, files: Files) -> Compilation:
    """Parse, resolve and check, no passes or shaders: every diagnostic of a
    compile is the analysis's (`Compilation.diagnostics`), so `matc check`
    reports the same without loading the optimiser or a backend."""
    return Compilation(analyse(source, options, files))


def compile_all(
    paths: Sequence[str], options: CompileOptions, stage: Stage = compile_source
) -> list[Compilation | Report]:
    """Each file compiled; the files they import are parsed once for them all."""
    results: list[Compilation | Report] = []
    files = Files(cache=FileCache())
    for path in paths:
        source, problem = load(path)
        if problem is not None:
            results.append(Report(source, (problem,)))
        else:
            results.append(stage(source, options, files))
    return results


def reports_of(results: Sequence[Compilation | Report]) -> list[Report]:
    return [
        r if isinstance(r, Report) else Report(r.analysis.sources, r.diagnostics) for r in results
    ]


def failed(reports: Sequence[Report]) -> bool:
    return any(d.is_error for r in reports for d in r.diagnostics)


def missing_material(results: Sequence[Compilation | Report], wanted: str | None) -> list[Report]:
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


def compile_flags(sub: argparse.ArgumentParser) -> None:
    """The inputs and flags `build` and `check` share."""
    sub.add_argument("files", nargs="+", metavar="FILE.mat")
    sub.add_argument("--material", metavar="NAME", help="only this material")
    sub.add_argument("-O0", action="store_true", help="no folding or shared subexpressions")
    sub.add_argument("--diagnostics-format", choices=("text", "json"), default="text")
    sub.add_argument(
        "--scene",
        dest="scenes",
        action="append",
        default=[],
        metavar="NAME",
        help="specialise to this written scene (repeatable; 'all': every scene of the file"
        " and its imports; the standard ones, e.g. Default, by name): NAME.SCENE.* per material",
    )
    include_flag(sub)


def include_flag(sub: argparse.ArgumentParser) -> None:
    """`-I DIR`, which every command that compiles takes (args.include)."""
    sub.add_argument(
        "-I",
        dest="include",
        action="append",
        default=[],
        metavar="DIR",
        help="look for imports in DIR too (after the importing file's folder; then MATC_PATH)",
    )


def compile_options(args: argparse.Namespace) -> CompileOptions:
    return CompileOptions(
        optimise=not args.O0,
        material=args.material,
        target=getattr(args, "target", DEFAULT_TARGET),
        include=tuple(getattr(args, "include", ())),
        scenes=tuple(getattr(args, "scenes", ())),
    )


def nothing_to_build(results: Sequence[Compilation | Report]) -> list[Report]:
    """E005 for each file that compiled but holds only custom nodes: `check`
    accepts such a library, a command that must draw or write a material cannot."""
    reports = []
    for result in results:
        if not isinstance(result, Compilation) or result.builds or not result.ok:
            continue
        tree = result.analysis.tree
        if tree.materials or not (tree.nodes or tree.scenes):
            continue  # --material picked none (E029), or E005 is the driver's already
        source = result.analysis.source
        names = ", ".join([n.name.text for n in tree.nodes] + [s.name.text for s in tree.scenes])
        kinds = (
            "custom nodes" if not tree.scenes else "scenes" if not tree.nodes else "nodes, scenes"
        )
        notes = (
            f"it holds only {kinds} ({names}): a library for other files to import",
            'import it from a file with a material: import "' + _base_name(source) + '"',
        )
        problem = Diagnostic("E005", Span(0, len(source.text)), CODES["E005"][1], notes=notes)
        reports.append(Report(result.analysis.sources, (problem,)))
    return reports


def _base_name(source: Source) -> str:
    return os.path.basename(source.path) or "library.mat"


def name_clashes(compilations: Sequence[Compilation]) -> list[Report]:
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


def unwritable(error: WriteError) -> Report:
    """E031 at 1:1 of the file that could not be written."""
    message = f"cannot write {error.path}: {error.reason}"
    return Report(Source(error.path, ""), (Diagnostic("E031", Span(0, 0), message),))
