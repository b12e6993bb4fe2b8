"""A custom node's name across the workspace: find references and rename.

A node is known by where it is defined (its file's real path and the name's
offset there), so two files' nodes of one name are never confused. The files
that can call it are those importing its file, and that file itself: every
.mat file of the workspace is looked at (the open ones as edited), and only
those whose text holds the name are analysed.

A rename that cannot be done is refused with the reason (names.RenameRefused):
a new name that is no name, a keyword or a built-in node, a node of the
standard library (it is not the user's to edit), a file with a syntax error,
or a file where the new name already means another node.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

from lsprotocol import types

from matc.driver import Analysis
from matc.ir import kinds
from matc.ir.nodes import BY_NAME, CALLABLE
from matc.resolve.custom import CustomNode
from matc.syntax.parser import keywords
from matc.syntax.source import Span
from matc_lsp import custom_nodes
from matc_lsp.convert import lsp_location, lsp_range, offset_of
from matc_lsp.names import RenameRefused

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SYNTAX_ERRORS = ("E001", "E002")


@dataclass(frozen=True)
class WorkspaceFile:
    uri: str
    analysis: Analysis


# The workspace's files whose text holds a word: (uri, analysis), analysed on demand.
Workspace = Callable[[str], Iterable[WorkspaceFile]]


def identity(analysis: Analysis, node: CustomNode) -> tuple[str, int]:
    """Where the node is defined: its file's real path and the name's offset there."""
    assert analysis.program is not None
    key = analysis.program.files[node.file].key
    return key, analysis.sources.local(node.definition.name.span).start


@dataclass(frozen=True)
class Site:
    """One occurrence of a node's name: a call, or the definition."""

    file: WorkspaceFile
    span: Span  # a program span of the file's own analysis
    is_definition: bool

    def location(self) -> types.Location:
        return lsp_location(self.file.analysis.sources, self.span, self.file.uri)


def sites(origin: WorkspaceFile, node: CustomNode, workspace: Workspace) -> list[Site]:
    """Every call of `node` in the workspace, and its definition."""
    target = identity(origin.analysis, node)
    found = {target: Site(origin, node.definition.name.span, True)}  # kept if nothing else has it
    out: list[Site] = []
    for file in _with_origin(origin, workspace(node.name)):
        seen = custom_nodes.scope(file.analysis).get(node.name)
        if seen is None or identity(file.analysis, seen) != target:
            continue
        if seen.file == 0:
            found.pop(target, None)
            out.append(Site(file, seen.definition.name.span, True))
        out += [Site(file, s, False) for s in custom_nodes.calls_of(file.analysis.tree, node.name)]
    return [*found.values(), *out]


def _with_origin(origin: WorkspaceFile, files: Iterable[WorkspaceFile]) -> Iterator[WorkspaceFile]:
    """The origin as the client has it, then every other file."""
    yield origin
    yield from (f for f in files if f.uri != origin.uri)


def references(
    origin: WorkspaceFile, position: types.Position, workspace: Workspace, declaration: bool
) -> list[types.Location] | None:
    """The calls of the custom node under the cursor (None: there is none there)."""
    called = custom_nodes.called_at(origin.analysis, offset_of(origin.analysis.source, position))
    if called is None:
        return None
    found = sites(origin, called.node, workspace)
    return [s.location() for s in found if declaration or not s.is_definition]


def prepare_rename(
    origin: WorkspaceFile, position: types.Position
) -> types.PrepareRenamePlaceholder | None:
    """The custom node's name under the cursor (None: there is none there)."""
    analysis = origin.analysis
    called = custom_nodes.called_at(analysis, offset_of(analysis.source, position))
    if called is None:
        return None
    _renamable(analysis, called.node)
    return types.PrepareRenamePlaceholder(
        range=lsp_range(analysis.source, called.span), placeholder=called.node.name
    )


def rename(
    origin: WorkspaceFile, position: types.Position, new_name: str, workspace: Workspace
) -> types.WorkspaceEdit | None:
    """The definition and every call renamed, in every file (None: no node there)."""
    analysis = origin.analysis
    called = custom_nodes.called_at(analysis, offset_of(analysis.source, position))
    if called is None:
        return None
    node = called.node
    _renamable(analysis, node)
    if new_name == node.name:
        return types.WorkspaceEdit(changes={})
    _check_new_name(new_name)
    found = sites(origin, node, workspace)
    changes: dict[str, list[types.TextEdit]] = {}
    for site in found:
        _check_file(site.file, new_name)
        edit = types.TextEdit(range=site.location().range, new_text=new_name)
        changes.setdefault(site.location().uri, []).append(edit)
    return types.WorkspaceEdit(changes=changes)


def _renamable(analysis: Analysis, node: CustomNode) -> None:
    holder = custom_nodes.holder_path(analysis, node)
    if custom_nodes.is_std(holder):
        raise RenameRefused(
            f"cannot rename `{node.name}`: it is a node of the standard library "
            f"({custom_nodes.display(holder)})"
        )


def _check_new_name(new_name: str) -> None:
    if not _NAME.fullmatch(new_name):
        raise RenameRefused(
            f"cannot rename to `{new_name}`: a name is a letter or `_`, "
            "then letters, digits and `_`"
        )
    if new_name in keywords():
        raise RenameRefused(f"cannot rename to `{new_name}`: it is a keyword")
    if new_name in CALLABLE or new_name in BY_NAME or new_name in kinds.VECTORS:
        raise RenameRefused(f"cannot rename to `{new_name}`: it is a built-in node")


def _check_file(file: WorkspaceFile, new_name: str) -> None:
    """Refuse where the file cannot take the edit: a syntax error, or the new
    name is already a node it defines or imports."""
    analysis = file.analysis
    path = analysis.source.path
    if any(d.code in _SYNTAX_ERRORS for d in analysis.diagnostics):
        raise RenameRefused(
            f"cannot rename while {path} has a syntax error: what did not parse "
            "would keep the old name"
        )
    taken = custom_nodes.scope(analysis).get(new_name)
    if taken is not None:
        where = custom_nodes.display(custom_nodes.holder_path(analysis, taken))
        raise RenameRefused(
            f"cannot rename to `{new_name}`: {path} already has a node `{new_name}` (from {where})"
        )
