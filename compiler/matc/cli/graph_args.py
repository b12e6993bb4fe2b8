"""The arguments of `matc graph` and `matc import`, apart from the commands
themselves (matc.cli.graph): every `matc` run builds the whole argument parser,
and the graph package, its JSON reader and writer and the DOT writer are loaded
only when one of these two commands runs."""

from __future__ import annotations

import argparse
from typing import Any

from matc.cli.common import include_flag

FORMATS = ("svg", "png", "dot", "json")


def add_graph_parsers(commands: Any) -> None:
    """Add `graph` and `import` to the CLI's subcommands (argparse subparsers)."""
    graph = commands.add_parser(
        "graph", help="draw a material's node graph (SVG, PNG, DOT) or write it as JSON"
    )
    graph.add_argument("file", metavar="FILE.mat")
    graph.add_argument("--material", metavar="NAME", help="only this material (default: all)")
    include_flag(graph)
    graph.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT.svg|OUT.png|OUT.dot|OUT.json",
        help="the format follows the extension unless --format says; - is stdout",
    )
    graph.add_argument("--format", choices=FORMATS, help="svg, png, dot or json")
    graph.add_argument(
        "--previews", action="store_true", help="show each node's value on a small sphere"
    )
    graph.add_argument("--preview-size", type=int, default=48, metavar="PX", help="(48)")
    graph.add_argument(
        "--include-unused",
        action="store_true",
        help="also draw what the shader leaves out (faded, dashed)",
    )
    graph.add_argument(
        "--scene",
        metavar="NAME",
        help="grey the nodes a scene does not need (one the file defines or imports, or a "
        "standard one; JSON: in_scene)",
    )
    graph.add_argument("--rankdir", choices=("LR", "TB"), default="LR", help="LR (default) or TB")
    graph.add_argument(
        "--expand",
        action="append",
        default=[],
        metavar="NAME",
        help="draw what each call of custom node NAME holds, as a cluster (repeatable)",
    )
    graph.add_argument(
        "--expand-all", action="store_true", help="draw what every custom-node call holds"
    )
    graph.set_defaults(run=_run_graph)

    imported = commands.add_parser(
        "import", help="write .mat text from a JSON node graph or a MaterialX document"
    )
    imported.add_argument("file", metavar="GRAPH.json|FILE.mtlx")
    imported.add_argument("-o", "--output", required=True, metavar="OUT.mat", help="- is stdout")
    imported.add_argument(
        "--from",
        dest="source_format",
        choices=("json", "mtlx"),
        help="what FILE is (default: mtlx for *.mtlx, else json)",
    )
    imported.set_defaults(run=_run_import)


def _run_graph(args: argparse.Namespace) -> int:
    from matc.cli.graph import run_graph

    return run_graph(args)


def _run_import(args: argparse.Namespace) -> int:
    mtlx = args.file.lower().endswith(".mtlx")
    if args.source_format == "mtlx" or (args.source_format is None and mtlx):
        from matc.cli.materialx import run_import_mtlx

        return run_import_mtlx(args)
    from matc.cli.graph import run_import

    return run_import(args)
