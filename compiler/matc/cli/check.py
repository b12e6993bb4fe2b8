"""`matc check`: analyse the files and report their diagnostics, writing nothing
(the diagnostics of a compile are its analysis's: no passes, no backend)."""

from __future__ import annotations

import argparse
from typing import Any

from matc.cli.common import (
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
    print_reports(reports, args.diagnostics_format)
    return 1 if failed(reports) else 0
