"""`matc fmt`: rewrite files in the canonical style, or only say which would change."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from matc.cli.common import Report, print_reports, unwritable
from matc.cli.outputs import write_all
from matc.driver import load
from matc.syntax.parser import parse


def add_parser(commands: Any) -> None:
    """`matc fmt`: rewrite files in the canonical style."""
    fmt = commands.add_parser("fmt", help="rewrite files in the canonical style")
    fmt.add_argument("files", nargs="+", metavar="FILE.mat")
    fmt.add_argument("--check", action="store_true", help="only report files that would change")
    fmt.set_defaults(run=cmd_fmt)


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
        from matc.syntax.printer import format_file  # only fmt prints .mat text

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
    print_reports(reports, "text")
    return 1 if reports else status
