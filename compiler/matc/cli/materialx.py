"""`matc import FILE.mtlx -o OUT.mat`: a MaterialX document as `.mat` text
(matc.interop.materialx_import). A file named `*.mtlx` is read as MaterialX,
any other as a JSON node graph (matc.cli.graph), unless `--from mtlx|json`
says. The diagnostics are printed at the `.mtlx`'s lines; the `.mat` is
written (atomically) whenever the document could be read and its text
compiles, with a placeholder and an error for each thing not imported, so the
exit status is 1 when anything was left out, as when nothing is written."""

from __future__ import annotations

import argparse
import os
import sys

from matc.cli.common import Report, print_reports, unwritable
from matc.cli.outputs import write_all
from matc.diagnostics import Diagnostic
from matc.driver import load
from matc.interop.materialx_import import import_materialx
from matc.interop.materialx_import_xml import MAX_CHARS
from matc.syntax.source import Source, Span


def run_import_mtlx(args: argparse.Namespace) -> int:
    too_large = _too_large(args.file)
    if too_large is not None:
        print_reports([too_large], "text")
        return 1
    source, problem = load(args.file)
    if problem is not None:
        print_reports([Report(source, (problem,))], "text")
        return 1
    out_dir = os.path.dirname(os.path.abspath(args.output)) if args.output != "-" else os.getcwd()
    result = import_materialx(source.text, args.file, out_dir=out_dir)
    print_reports([Report(result.source, result.diagnostics)], "text")
    if not result.text or _write(args.output, result.text):
        return 1
    return 1 if result.has_errors else 0


def _too_large(path: str) -> Report | None:
    """E041 before reading a file too large to be a material (a bound on memory)."""
    try:
        size = os.path.getsize(path)
    except OSError:
        return None  # load reports it (E004)
    if size <= MAX_CHARS * 4:  # UTF-8 takes up to 4 bytes a character
        return None
    message = f"the file is larger than {MAX_CHARS // (1024 * 1024)} MiB"
    return Report(Source(path, ""), (Diagnostic("E041", Span(0, 0), message),))


def _write(path: str, text: str) -> int:
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return 0
    unwritten = write_all({path: text})
    if unwritten is not None:
        print_reports([unwritable(unwritten)], "text")
        return 1
    return 0
