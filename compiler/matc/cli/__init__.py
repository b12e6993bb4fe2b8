"""The `matc` command line: one module per command (build, check, explain, fmt,
preview, graph and import, view), each adding its parser; `lsp` starts the language server.

Exit status: 0 success, 1 when any error was reported (or `fmt --check` found a
file to reformat), 2 on bad usage. Diagnostics go to stderr, as text like a C
compiler's or as JSON. A build writes nothing unless every input compiled, and
writes each file atomically.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from matc import __version__
from matc.cli import build, check, explain, fmt, graph_args, preview, view


def cmd_lsp(args: argparse.Namespace) -> int:
    from matc_lsp.server import main as serve

    status: int = serve()  # only this outermost layer knows LSP
    return status


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="matc", description="The .mat material compiler.")
    parser.add_argument("--version", action="version", version=f"matc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    build.add_parser(commands)
    check.add_parser(commands)
    explain.add_parser(commands)
    preview.add_parser(commands)
    fmt.add_parser(commands)
    graph_args.add_graph_parsers(commands)
    view.add_view_parser(commands)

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
