"""Imports: the files a source reaches through `import "…"`, loaded and parsed once.

`import "lib/wood.mat"` is looked up relative to the importing file, then in
each search directory (`-I DIR`, then the `MATC_PATH` list); `import "std/…"`
names the standard library inside the package. Every imported file gets its
own base offset (matc.syntax.source.SourceMap): it is parsed at that offset,
so a span anywhere in the program says which file it is in.

A `FileCache` keeps each file's parse (keyed by its real path and its text), so
an editor that analyses a hundred files importing one library parses the
library once. Bases are given out by the cache in the order files are first
met; nothing printed depends on them (messages print file, line and column).

Diagnostics here: a file that cannot be found or read (E034), an import cycle
(E035); both at the `import` line, the other location as a related note. A
syntax error in an imported file is reported at that file's line, with the
line that imported it as a note.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import matc
from matc.diagnostics import Diagnostic, Related
from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.source import IMPORTED_BASE, NO_SPAN, Source, SourceMap, Span
from matc.syntax.tree import shifted

STD_PREFIX = "std/"
SEARCH_PATH_VARIABLE = "MATC_PATH"

# Reads a file: its source and a problem (E004-style), as matc.driver.load does.
Reader = Callable[[str], tuple[Source, Diagnostic | None]]


@dataclass(frozen=True)
class LoadedFile:
    """One file of the program: its source, its base and its tree (spans shifted)."""

    key: str  # the real path, or the display path of the main source
    source: Source
    base: int
    tree: ast.File
    diagnostics: tuple[Diagnostic, ...]  # its syntax errors, spans shifted
    broken_names: frozenset[str]
    # Each import of this file and the index in Program.files it loaded (-1: none).
    imports: tuple[tuple[ast.Import, int], ...] = ()


@dataclass(frozen=True)
class Program:
    """The main file (files[0]) and every file it imports, directly or not."""

    files: tuple[LoadedFile, ...]
    sources: SourceMap
    diagnostics: tuple[Diagnostic, ...]  # import problems and imported syntax errors

    @property
    def main(self) -> LoadedFile:
        return self.files[0]

    def dependencies(self) -> tuple[str, ...]:
        """The paths of every imported file (for a depfile), in load order."""
        return tuple(f.source.path for f in self.files[1:])

    def import_of(self, span: Span) -> ast.Import | None:
        """The import statement that first brought in the file holding `span`."""
        if span.start < IMPORTED_BASE:
            return None
        holder = self.sources.file_of(span)
        for loaded in self.files:
            for statement, target in loaded.imports:
                if target >= 0 and self.files[target].source is holder:
                    return statement
        return None

    def with_import_notes(self, diagnostics: Iterable[Diagnostic]) -> list[Diagnostic]:
        """Each diagnostic in an imported file with a note at the line that
        imported it (once: the loader already notes its syntax errors)."""
        out = []
        for diagnostic in diagnostics:
            statement = self.import_of(diagnostic.span)
            if statement is not None and statement.span == NO_SPAN:  # an implicit import
                statement = None
            if statement is not None and all(r.span != statement.span for r in diagnostic.related):
                diagnostic = _imported_from(diagnostic, statement)
            out.append(diagnostic)
        return out


# The parse of an imported file at a base, shared by every program that puts it
# there: a FileCache lives for one compile or one CLI run, so each compile
# re-parsed the std files it imports (half of masks_blend.mat's compile time).
# The parse is pure and its result immutable; 64 entries bound the memory.
_parse_imported = functools.lru_cache(maxsize=64)(parse)


@dataclass
class FileCache:
    """Parsed imported files by real path and text, with the bases they were given."""

    entries: dict[tuple[str, str], LoadedFile] = field(default_factory=dict)
    next_base: int = IMPORTED_BASE

    def parsed(self, key: str, source: Source, problem: Diagnostic | None) -> LoadedFile:
        found = self.entries.get((key, source.text))
        if found is not None:
            return found
        base = self.next_base
        self.next_base += len(source.text) + 1
        parsed = _parse_imported(source, base)
        problem = shifted(problem, base) if problem is not None else None
        problems = ((problem,) if problem is not None else ()) + parsed.diagnostics
        loaded = LoadedFile(key, source, base, parsed.tree, problems, parsed.broken_names)
        self.entries[(key, source.text)] = loaded
        return loaded


@dataclass(frozen=True)
class ImportOptions:
    search_path: tuple[str, ...] = ()  # -I DIRs, then MATC_PATH's
    read: Reader | None = None  # None: the file system (matc.driver.load)
    # Imported by the main file after the ones it writes, as if written (the
    # standard scenes, when a build names a scene): their statements have no
    # span, so nothing is reported at them.
    implicit: tuple[str, ...] = ()


def search_path(include: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The -I directories, then those of the MATC_PATH variable."""
    listed = os.environ.get(SEARCH_PATH_VARIABLE, "")
    return include + tuple(d for d in listed.split(os.pathsep) if d)


def std_directory() -> str:
    # The package is installed as files (pyproject.toml's packages), so this is
    # what importlib.resources would give, without its import (a cold start's tenth).
    return os.path.join(os.path.dirname(matc.__file__), "std")


def load_program(
    main: ast.File,
    source: Source,
    broken_names: frozenset[str],
    options: ImportOptions = ImportOptions(),
    cache: FileCache | None = None,
) -> Program:
    """The main file and everything it imports (a file met twice is loaded once)."""
    loader = _Loader(options, cache if cache is not None else FileCache())
    key = os.path.realpath(source.path) if source.path else ""
    first = LoadedFile(key, source, 0, main, (), broken_names)
    loader.files.append(first)
    loader.visit(0, [])
    imported = tuple((f.base, f.source) for f in sorted(loader.files[1:], key=lambda f: f.base))
    return Program(tuple(loader.files), SourceMap(source, imported), tuple(loader.diagnostics))


@dataclass
class _Loader:
    options: ImportOptions
    cache: FileCache
    files: list[LoadedFile] = field(default_factory=list)
    by_key: dict[str, int] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def visit(self, index: int, chain: list[tuple[int, ast.Import]]) -> None:
        """Load the imports of files[index], depth first; `chain` is how it was reached."""
        loaded = self.files[index]
        targets: list[tuple[ast.Import, int]] = []
        statements = loaded.tree.imports
        if index == 0:
            statements += tuple(
                ast.Import(ast.String(path, NO_SPAN), NO_SPAN) for path in self.options.implicit
            )
        for statement in statements:
            targets.append((statement, self._follow(index, statement, chain)))
        self.files[index] = dataclasses.replace(loaded, imports=tuple(targets))

    def _follow(
        self, index: int, statement: ast.Import, chain: list[tuple[int, ast.Import]]
    ) -> int:
        importer = self.files[index]
        found = self._find(statement.path.value, importer)
        if found is None:
            self._not_found(statement, importer)
            return -1
        key = os.path.realpath(found)
        on_chain = [i for i, (file, _) in enumerate(chain) if self.files[file].key == key]
        if key == importer.key or on_chain:
            self._cycle(statement, chain[on_chain[0] :] if on_chain else [], index)
            return -1
        if key in self.by_key:
            return self.by_key[key]
        source, problem = (self.options.read or _read)(found)
        loaded = self.cache.parsed(key, source, problem)
        self.diagnostics.extend(_imported_from(d, statement) for d in loaded.diagnostics)
        self.files.append(loaded)
        self.by_key[key] = len(self.files) - 1
        if problem is None:
            self.visit(len(self.files) - 1, [*chain, (index, statement)])
        return self.by_key[key]

    def _find(self, path: str, importer: LoadedFile) -> str | None:
        places = candidates(path, importer.source.path, self.options.search_path)
        return next((candidate for candidate in places if os.path.isfile(candidate)), None)

    def _not_found(self, statement: ast.Import, importer: LoadedFile) -> None:
        path = statement.path.value
        if path.startswith(STD_PREFIX):
            names = sorted(n for n in os.listdir(std_directory()) if n.endswith(".mat"))
            notes: tuple[str, ...] = (
                "the standard library has: " + ", ".join(STD_PREFIX + n for n in names),
            )
        else:
            here = os.path.dirname(importer.source.path) or "."
            places = [here, *self.options.search_path]
            notes = (
                "looked in: " + ", ".join(places),
                "add a folder with -I DIR or the MATC_PATH variable",
            )
        self.diagnostics.append(
            Diagnostic("E034", statement.path.span, f"cannot find '{path}' to import", notes)
        )

    def _cycle(self, statement: ast.Import, loop: list[tuple[int, ast.Import]], index: int) -> None:
        names = [self.files[file].source.path for file, _ in loop] + [self.files[index].source.path]
        names.append(names[0])
        related = tuple(Related(s.span, "imported here") for _, s in loop)
        self.diagnostics.append(
            Diagnostic(
                "E035",
                statement.span,
                "import cycle: " + " -> ".join(os.path.basename(n) for n in names),
                notes=("files cannot import each other, directly or through others",),
                related=related,
            )
        )


def candidates(path: str, importer: str, search: tuple[str, ...]) -> tuple[str, ...]:
    """Where `import "path"` in the file `importer` is looked for, in order:
    the first that is a file is the one imported (a watcher that waits for a
    missing import watches them all)."""
    if os.path.isabs(path):
        return (path,)
    if path.startswith(STD_PREFIX):
        return (os.path.join(std_directory(), path[len(STD_PREFIX) :]),)
    return tuple(os.path.join(d, path) for d in (os.path.dirname(importer), *search))


def _read(path: str) -> tuple[Source, Diagnostic | None]:
    from matc.driver import load  # the one reader of .mat files

    return load(path)


def _imported_from(diagnostic: Diagnostic, statement: ast.Import) -> Diagnostic:
    note = Related(statement.span, "imported here")
    return dataclasses.replace(diagnostic, related=(*diagnostic.related, note))
