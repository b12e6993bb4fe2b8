"""Imports in the language server: one parse of each imported file for every
analysis, the editor's unsaved text before the disk's, and the diagnostics a
document gets for the files it imports.

Every analysis shares one `matc.imports.FileCache`, so a hundred open files
importing one library parse it once (bench/lsp_workspace.py measures it). The
cache keeps the newest text of each file only: an edited library's older
parses are dropped after each analysis.

A document is published only diagnostics in its own text. An error inside an
imported file becomes one diagnostic at the `import` line of this document
that leads to it (directly or through other imports), its related
information pointing at each error; the imported file, when it is open, gets
its own errors from its own analysis.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

from lsprotocol import types

from matc.diagnostics import Diagnostic
from matc.driver import Analysis, Files, load
from matc.imports import FileCache, Program
from matc.syntax import tree as ast
from matc.syntax.source import IMPORTED_BASE, Source
from matc_lsp.convert import lsp_location, lsp_range, to_lsp_diagnostic

MAX_RELATED = 20  # an imported file with hundreds of errors: the first twenty are linked

# The unsaved text of an open document by its real path, or None.
OpenText = Callable[[str], str | None]


def real_path(path: str) -> str:
    return os.path.realpath(path) if path else ""


@dataclass
class ProgramFiles:
    """The parses every analysis shares, and which documents import which files."""

    cache: FileCache = field(default_factory=FileCache)
    imports_of: dict[str, frozenset[str]] = field(default_factory=dict)  # uri -> real paths

    def files(self, open_text: OpenText) -> Files:
        """How an analysis reads its imports: an open document's text, else the disk."""

        def read(path: str) -> tuple[Source, Diagnostic | None]:
            text = open_text(real_path(path))
            return (Source(path, text), None) if text is not None else load(path)

        return Files(self.cache, read)

    def analysed(self, uri: str, analysis: Analysis) -> None:
        """Remember what `uri` imports, and forget parses no file has any more."""
        program = analysis.program
        keys = frozenset(f.key for f in program.files[1:]) if program is not None else frozenset()
        self.imports_of[uri] = keys
        self._prune()

    def forget(self, uri: str) -> None:
        self.imports_of.pop(uri, None)

    def importers(self, path: str) -> list[str]:
        """The documents whose last analysis read the file at `path`."""
        key = real_path(path)
        # a snapshot: the analysis worker (matc_lsp.background) adds entries meanwhile
        return [uri for uri, keys in list(self.imports_of.items()) if key in keys]

    def _prune(self) -> None:
        newest: dict[str, tuple[str, str]] = {}
        for entry in self.cache.entries:  # insertion order: the last one per path is newest
            newest[entry[0]] = entry
        for entry in [e for e in self.cache.entries if newest[e[0]] != e]:
            del self.cache.entries[entry]


def publishable(analysis: Analysis, uri: str) -> list[types.Diagnostic]:
    """The document's own diagnostics, then one per import whose files have errors."""
    sources = analysis.sources
    own = [d for d in analysis.diagnostics if d.span.start < IMPORTED_BASE]
    out = [to_lsp_diagnostic(sources, d, uri) for d in own]
    if analysis.program is None:
        return out
    elsewhere = [d for d in analysis.diagnostics if d.span.start >= IMPORTED_BASE and d.is_error]
    for statement, errors in _by_import(analysis.program, elsewhere).items():
        out.append(_summary(analysis, statement, errors, uri))
    return out


def _by_import(
    program: Program, errors: Iterable[Diagnostic]
) -> Mapping[ast.Import, list[Diagnostic]]:
    """The errors of imported files, grouped by the main file's import that reaches them."""
    reached = _reached_by(program)
    grouped: dict[ast.Import, list[Diagnostic]] = {}
    for error in errors:
        holder = program.sources.file_of(error.span)
        for statement, files in reached:
            if any(program.files[i].source is holder for i in files):
                grouped.setdefault(statement, []).append(error)
                break
    return grouped


def _reached_by(program: Program) -> list[tuple[ast.Import, set[int]]]:
    """Each import of the main file and the files it brings in, directly or not."""
    out = []
    for statement, target in program.main.imports:
        seen: set[int] = set()
        stack = [target] if target >= 0 else []
        while stack:
            index = stack.pop()
            if index not in seen:
                seen.add(index)
                stack += [t for _, t in program.files[index].imports if t >= 0]
        out.append((statement, seen))
    return out


def _summary(
    analysis: Analysis, statement: ast.Import, errors: list[Diagnostic], uri: str
) -> types.Diagnostic:
    sources = analysis.sources
    related = [
        types.DiagnosticRelatedInformation(
            location=lsp_location(sources, e.span, uri), message=f"{e.code}: {e.message}"
        )
        for e in errors[:MAX_RELATED]
    ]
    count = f"{len(errors)} error{'s' if len(errors) != 1 else ''}"
    first = related[0]
    line = first.location.range.start.line + 1
    return types.Diagnostic(
        range=lsp_range(sources.main, statement.span),
        message=f"'{statement.path.value}' has {count} (line {line}: {errors[0].message})",
        severity=types.DiagnosticSeverity.Error,
        source="matc",
        related_information=related,
    )
