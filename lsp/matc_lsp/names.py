"""The names a material binds (its bindings and params) or a custom node's
body binds (its ports and bindings): where each is bound and read, and
renaming one.

A name's scope is its material or node: two materials may both bind `base`,
and highlighting, references or a rename in one never touches the other.

A rename that cannot be done is refused with the reason (`RenameRefused`), never
answered with edits that break the file: a new name that is no name, a keyword,
or one the material already binds or reads (it would be bound twice, or an
unknown name would silently start to mean this one).
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass

from lsprotocol import types

from matc.driver import Analysis
from matc.syntax import tree as ast
from matc.syntax.parser import keywords
from matc.syntax.source import Source, Span
from matc_lsp.convert import lsp_range, offset_of

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SYNTAX_ERRORS = ("E001", "E002")

# Where a name is bound: a material, or a custom node's ports and body.
Scope = ast.Material | ast.NodeDef


def scopes(tree: ast.File) -> list[Scope]:
    return [i for i in tree.items if isinstance(i, ast.Material | ast.NodeDef)]


def describe(scope: Scope) -> str:
    kind = "material" if isinstance(scope, ast.Material) else "node"
    return f"{kind} {scope.name.text}"


class RenameRefused(Exception):
    """A rename that would break the file or touches no renamable name; the
    message says why, for the user."""


@dataclass(frozen=True)
class Occurrences:
    """A name of one material or node: where it is bound (more than once
    under E010) and where it is read."""

    name: str
    material: Scope
    definitions: tuple[Span, ...]
    uses: tuple[Span, ...]

    @property
    def spans(self) -> list[Span]:
        return sorted((*self.definitions, *self.uses), key=lambda s: s.start)


def occurrences(material: Scope, name: str) -> Occurrences:
    definitions: list[Span] = []
    uses: list[Span] = []
    for port in material.ports if isinstance(material, ast.NodeDef) else ():
        if port.name.text == name:
            definitions.append(port.name.span)
    for stmt in material.statements:
        if isinstance(stmt, ast.Binding | ast.Param) and stmt.name.text == name:
            definitions.append(stmt.name.span)
        for value in ast.statement_exprs(stmt):
            uses += [
                e.ident.span
                for e in ast.walk_exprs(value)
                if isinstance(e, ast.Name) and e.ident.text == name
            ]
    return Occurrences(name, material, tuple(definitions), tuple(sorted(uses, key=_start)))


def _start(span: Span) -> int:
    return span.start


def _name_idents(stmt: ast.Statement) -> list[ast.Ident]:
    """The identifiers of a statement that are a binding's or param's name, or read one."""
    out: list[ast.Ident] = []
    if isinstance(stmt, ast.Binding | ast.Param):
        out.append(stmt.name)
    for value in ast.statement_exprs(stmt):
        out += [e.ident for e in ast.walk_exprs(value) if isinstance(e, ast.Name)]
    return out


def ident_at(tree: ast.File, offset: int) -> tuple[Scope, ast.Ident] | None:
    """The binding, param or port name (bound or read) the cursor is on or just after.
    Only the statement around the cursor is walked: the name's occurrences take
    a walk of the whole material already (at 10,000 bindings a second walk
    doubled the time of a definition or rename)."""
    for material in scopes(tree):
        if not material.span.start <= offset <= material.span.end:
            continue
        for port in material.ports if isinstance(material, ast.NodeDef) else ():
            if port.name.span.start <= offset <= port.name.span.end:
                return material, port.name
        statements = material.statements  # in source order: bisect to the cursor
        first = bisect.bisect_left(statements, offset, key=_statement_end)
        for stmt in statements[first : first + 2]:  # the one ending at it, or the next
            for ident in _name_idents(stmt):
                if ident.span.start <= offset <= ident.span.end:
                    return material, ident
    return None


def _statement_end(stmt: ast.Statement) -> int:
    return stmt.span.end


def name_at(analysis: Analysis, offset: int) -> Occurrences | None:
    """The occurrences of the name under the cursor, in its material or node."""
    found = ident_at(analysis.tree, offset)
    return None if found is None else occurrences(found[0], found[1].text)


def _renamable(analysis: Analysis, position: types.Position) -> tuple[Occurrences, Span]:
    """The name under the cursor, when it can be renamed; else RenameRefused."""
    if any(d.code in _SYNTAX_ERRORS for d in analysis.diagnostics):
        raise RenameRefused(
            "cannot rename while the file has a syntax error: what did not parse "
            "would keep the old name"
        )
    offset = offset_of(analysis.source, position)
    found = ident_at(analysis.tree, offset)
    if found is None:
        raise RenameRefused(_not_a_name(analysis, offset))
    material, ident = found
    names = occurrences(material, ident.text)
    if not names.definitions:
        raise RenameRefused(f"cannot rename `{ident.text}`: {describe(material)} does not bind it")
    if isinstance(material, ast.NodeDef) and ident.text in {p.name.text for p in material.ports}:
        raise RenameRefused(
            f"cannot rename `{ident.text}`: it is a port of {describe(material)}, "
            f"which calls may name (`{ident.text}: …`)"
        )
    return names, ident.span


def _not_a_name(analysis: Analysis, offset: int) -> str:
    """Why the cursor is on nothing that renames."""
    word = _word_at(analysis.source.text, offset)
    if not _NAME.fullmatch(word):  # blank, a number, punctuation
        return "nothing to rename here: only a binding or a param renames"
    if word in keywords():
        return f"cannot rename `{word}`: it is a keyword"
    what = _fixed_word(analysis.tree, offset)
    return f"cannot rename `{word}`: {what or 'only a binding or a param renames'}"


def _fixed_word(tree: ast.File, offset: int) -> str | None:
    """What the language names there (a node, a field, ...), or None."""
    for material in tree.materials:
        if material.name.span.start <= offset <= material.name.span.end:
            return "it is a material's name"
        for stmt in material.statements:
            if isinstance(stmt, ast.Output):
                for field in stmt.fields:
                    if field.name.span.start <= offset <= field.name.span.end:
                        return "it is an output field of the shading model"
            for value in ast.statement_exprs(stmt):
                for expr in ast.walk_exprs(value):
                    found = _fixed_in(expr, offset)
                    if found is not None:
                        return found
    return None


def _fixed_in(expr: ast.Expr, offset: int) -> str | None:
    def at(ident: ast.Ident | None) -> bool:
        return ident is not None and ident.span.start <= offset <= ident.span.end

    if isinstance(expr, ast.Call) and at(expr.callee):
        return "it is a node of the library"
    if isinstance(expr, ast.Call) and any(at(a.name) for a in expr.args):
        return f"it is an argument of `{expr.callee.text}`"
    if isinstance(expr, ast.Component) and at(expr.components):
        return "it is a swizzle of components"
    return None


def _word_at(text: str, offset: int) -> str:
    before = re.search(r"\w*\Z", text[max(0, offset - 256) : offset])
    after = re.match(r"\w*", text[offset : offset + 256])
    return (before.group() if before else "") + (after.group() if after else "")


def prepare_rename(analysis: Analysis, position: types.Position) -> types.PrepareRenamePlaceholder:
    """The name under the cursor and its range; RenameRefused when it cannot rename.
    The placeholder spares a client from cutting the name out of the line itself
    (Neovim 0.7 cuts UTF-16 columns as bytes: wrong after non-ASCII text)."""
    names, span = _renamable(analysis, position)
    return types.PrepareRenamePlaceholder(
        range=lsp_range(analysis.source, span), placeholder=names.name
    )


def rename(
    analysis: Analysis, position: types.Position, new_name: str, uri: str
) -> types.WorkspaceEdit:
    """Every occurrence in the name's material; RenameRefused when the new name
    is no name, a keyword, or already bound or read there."""
    names, _ = _renamable(analysis, position)
    if new_name != names.name:
        _check_new_name(analysis.source, names.material, new_name)
    edits = [
        types.TextEdit(range=lsp_range(analysis.source, s), new_text=new_name)
        for s in names.spans
        if new_name != names.name
    ]
    return types.WorkspaceEdit(changes={uri: edits})


def _check_new_name(source: Source, material: Scope, new_name: str) -> None:
    if not new_name:
        raise RenameRefused("cannot rename to an empty name")
    if not _NAME.fullmatch(new_name):
        raise RenameRefused(
            f"cannot rename to `{new_name}`: a name is a letter or `_`, "
            "then letters, digits and `_`"
        )
    if new_name in keywords():
        raise RenameRefused(f"cannot rename to `{new_name}`: it is a keyword")
    taken = occurrences(material, new_name)
    where = describe(material)
    if taken.definitions:
        line = lsp_range(source, taken.definitions[0]).start.line + 1
        raise RenameRefused(
            f"cannot rename to `{new_name}`: {where} already binds it (line {line})"
        )
    if taken.uses:
        line = lsp_range(source, taken.uses[0]).start.line + 1
        raise RenameRefused(
            f"cannot rename to `{new_name}`: {where} reads an unknown `{new_name}` "
            f"(line {line}), which would then mean this name"
        )
