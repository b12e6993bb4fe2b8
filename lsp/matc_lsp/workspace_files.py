"""The .mat files of the workspace, for what spans files (a custom node's
references and rename): the open documents as edited, then every other .mat
file under the workspace folders as saved. Only files whose text holds the
word asked for are analysed (a rename of `grain` reads a hundred files but
analyses the few that say `grain`)."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

from matc.driver import Analysis, Files, load
from matc_lsp.convert import file_uri
from matc_lsp.imported import real_path
from matc_lsp.node_names import WorkspaceFile

MAX_FILES = 5_000  # a folder holding a whole asset library: the first 5,000 (sorted)
_SKIPPED = frozenset({"node_modules", "__pycache__"})


def mat_files(roots: Iterable[str]) -> list[str]:
    """Every .mat file under `roots` (hidden folders and node_modules left out), sorted."""
    found: set[str] = set()
    for root in roots:
        for folder, subfolders, names in os.walk(root):
            subfolders[:] = [d for d in subfolders if not d.startswith(".") and d not in _SKIPPED]
            found.update(os.path.join(folder, n) for n in names if n.endswith(".mat"))
    return sorted(found)[:MAX_FILES]


@dataclass(frozen=True)
class Documents:
    """What the server knows: the open documents (uri -> text and path), how to
    analyse one of them, and how to analyse a saved file."""

    open: dict[str, tuple[str, str]]  # uri -> (path, text)
    analysis: Callable[[str], Analysis]  # an open document's (cached) analysis
    analyse: Callable[[str, str], Analysis]  # (path, text) of a saved file
    roots: tuple[str, ...]

    def holding(self, word: str) -> Iterator[WorkspaceFile]:
        opened = {real_path(path) for path, _ in self.open.values() if path}
        for uri, (_, text) in self.open.items():
            if word in text:
                yield WorkspaceFile(uri, self.analysis(uri))
        for path in mat_files(self.roots):
            if real_path(path) in opened:
                continue
            source, problem = load(path)
            if problem is None and word in source.text:
                yield WorkspaceFile(file_uri(path), self.analyse(path, source.text))


def saved_analysis(files: Files) -> Callable[[str, str], Analysis]:
    from matc_lsp.features import analysis_of

    return lambda path, text: analysis_of(path, text, files)
