"""`matc check`: analyse the files and report their diagnostics, writing nothing
(the diagnostics of a compile are its analysis's: no passes, no backend; with
--scene also what is inside the scenes' environment files, E073-E075)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from matc.cli.common import (
    Report,
    analysis_only,
    compile_all,
    compile_flags,
    compile_options,
    failed,
    missing_material,
    name_clashes,
    print_reports,
    reports_of,
)
from matc.driver import Compilation


def add_parser(commands: Any) -> None:
    """`matc check`: report diagnostics only."""
    check_cmd = commands.add_parser("check", help="report diagnostics only")
    compile_flags(check_cmd)
    check_cmd.set_defaults(run=cmd_check)


def cmd_check(args: argparse.Namespace) -> int:
    results = compile_all(args.files, compile_options(args), analysis_only)
    reports = reports_of(results) + missing_material(results, args.material)
    reports += name_clashes([r for r in results if isinstance(r, Compilation)])
    reports += environment_problems(results)
    print_reports(reports, args.diagnostics_format)
    return 1 if failed(reports) else 0


def environment_problems(results: Sequence[Compilation | Report]) -> list[Report]:
    """With --scene, what a build would find inside the scenes' environment
    files (E073-E075): the files are read and prefiltered as the build does
    (into matc.environment's cache, so the build then reads them from there)."""
    out = []
    for result in results:
        if not isinstance(result, Compilation) or not result.analysis.variants:
            continue
        if result.analysis.has_errors:
            continue  # the build would stop before reading them
        from matc.variants import environment_data  # (cold start: only with --scene)

        _, problems = environment_data(result.analysis.variants)
        if problems:
            out.append(Report(result.analysis.sources, tuple(problems)))
    return out
