"""Texture paths: completion of the path inside `texture("…")` from the file
system, and hover with what the image's header says.

Paths are relative to the .mat file's folder, as the compiler reads them; a
document that is not a saved file (an `untitled:` buffer) has no folder, so it
gets no entries and a hover that says so. Listing is lexical (it works on a
half-written call the parser gave up on); hover reads the syntax tree.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Callable, Sequence
from functools import cache
from urllib.parse import urlparse

from lsprotocol import types
from pygls.uris import to_fs_path

from matc.ir.nodes import CALLABLE, PortKind
from matc.syntax import tree as ast
from matc.syntax.source import Source, Span
from matc_lsp.convert import lsp_range
from matc_lsp.signature import call_at

MAX_ENTRIES = 500  # a folder of 10,000 frames: the first 500 that match, and ask again
# VS Code's command to open the suggestions again once a folder is accepted.
RETRIGGER = types.Command(title="Suggest", command="editor.action.triggerSuggest")


def document_folder(uri: str) -> str | None:
    """The folder of a `file:` document; None for anything else (unsaved buffers)."""
    if urlparse(uri).scheme != "file":
        return None
    path = to_fs_path(uri)
    return os.path.dirname(path) if path else None


@cache
def image_extensions() -> frozenset[str]:
    """The file extensions of every format Pillow opens (".png", ".jpg", ...)."""
    from PIL import Image

    Image.init()
    return frozenset(
        ext for ext, kind in Image.registered_extensions().items() if kind in Image.OPEN
    )


def names_a_file(text: str, string_start: int) -> bool:
    """Whether the string that begins at `string_start` (after its quote) is the
    argument of a node's path port (texture's `file`)."""
    call = call_at(text, string_start - 1)
    if call is None:
        return False
    name, index, named = call
    ports = CALLABLE[name].ports
    if named is not None:
        port = next((p for p in ports if p.name == named), None)
    else:
        port = ports[index] if index < len(ports) else None
    return port is not None and port.kind is PortKind.PATH


def is_image(name: str) -> bool:
    return os.path.splitext(name)[1].lower() in image_extensions()


# Whether a file's name is one to offer (an image for texture paths).
FileFilter = Callable[[str], bool]


def folder_entries(
    directory: str, prefix: str, offered: FileFilter = is_image
) -> tuple[list[tuple[str, bool]], bool]:
    """Sorted (name, is a folder) of the visible sub-folders and `offered` files
    in `directory` whose names start with `prefix` (case-insensitive), folders
    first, at most MAX_ENTRIES; and whether some were left out."""
    wanted = prefix.lower()
    found: list[tuple[str, bool]] = []
    try:
        with os.scandir(directory) as entries:
            for entry in entries:
                name = entry.name
                if name.startswith(".") or not name.lower().startswith(wanted):
                    continue
                try:
                    is_folder = entry.is_dir()
                except OSError:
                    continue  # a broken link, a file gone meanwhile
                if is_folder or offered(name):
                    found.append((name, is_folder))
    except OSError:
        return [], False  # missing, not a folder, not readable
    found.sort(key=lambda e: (not e[1], e[0].lower(), e[0]))
    return found[:MAX_ENTRIES], len(found) > MAX_ENTRIES


def path_completion(
    source: Source, start: int, offset: int, folder: str | None, offered: FileFilter = is_image
) -> types.CompletionList:
    """Entries for the path typed between `start` and the cursor: each replaces
    all of it (so the client filters on the whole path), folders end in `/` and
    open the suggestions again."""
    typed = source.text[start:offset]
    if folder is None:
        return types.CompletionList(is_incomplete=False, items=[])
    head = typed[: typed.rfind("/") + 1]  # "textures/" of "textures/wo"
    entries, cut = folder_entries(os.path.join(folder, head), typed[len(head) :], offered)
    where = lsp_range(source, Span(start, offset))
    items = []
    for rank, (name, is_folder) in enumerate(entries):
        label = name + "/" if is_folder else name
        items.append(
            types.CompletionItem(
                label=label,
                kind=types.CompletionItemKind.Folder
                if is_folder
                else types.CompletionItemKind.File,
                filter_text=head + label,
                sort_text=f"{rank:04d}",
                text_edit=types.TextEdit(range=where, new_text=head + label),
                command=RETRIGGER if is_folder else None,
            )
        )
    return types.CompletionList(is_incomplete=cut, items=items)


def statements_at(statements: Sequence[ast.Statement], offset: int) -> list[ast.Statement]:
    """The statements whose span holds `offset`, in order: at most the two that
    meet there (statements come in source order and do not overlap), found by
    bisection rather than by trying each of a 10,000-line material's."""
    after = bisect.bisect_right(statements, offset, key=lambda s: s.span.start)
    return [s for s in statements[max(0, after - 2) : after] if s.span.end >= offset]


def texture_at(tree: ast.File, offset: int) -> tuple[ast.Call, ast.String, Span] | None:
    """The texture call whose name or path string is under `offset`: the call,
    its path and the span hovered."""
    for material in tree.materials:
        for stmt in statements_at(material.statements, offset):
            for value in ast.statement_exprs(stmt):
                for expr in ast.walk_exprs(value):
                    found = _texture_part(expr, offset)
                    if found is not None:
                        return found
    return None


def _texture_part(expr: ast.Expr, offset: int) -> tuple[ast.Call, ast.String, Span] | None:
    if not isinstance(expr, ast.Call) or expr.operator is not None:
        return None
    node = CALLABLE.get(expr.callee.text)
    if node is None or not any(p.kind is PortKind.PATH for p in node.ports):
        return None
    strings = [a.value for a in expr.args if isinstance(a.value, ast.String)]
    if not strings:
        return None
    if expr.callee.span.start <= offset <= expr.callee.span.end:
        return expr, strings[0], expr.callee.span
    for string in strings:
        if string.span.start <= offset <= string.span.end:
            return expr, string, string.span
    return None


def describe_image(path: str, folder: str | None) -> str:
    """Markdown: the image's size, mode and channels and where it was looked for,
    or why it cannot be read. Only the header is read."""
    from matc.preview.textures import header

    if folder is None:
        return f"`{path}`: the document is not saved, so the path has no folder to resolve against"
    full = os.path.normpath(os.path.join(folder, path))
    found = header(full)
    if isinstance(found, str):
        why = "does not exist" if found == "the file does not exist" else f"is {found}"
        return f"**{os.path.basename(path) or path}** {why}\n\n`{full}`"
    channels = f"{found.channels} channel{'s' if found.channels != 1 else ''}"
    kind = f", {found.format}" if found.format else ""
    return (
        f"**{os.path.basename(path)}**: {found.width} × {found.height} pixels, "
        f"{found.mode} ({channels}){kind}\n\n`{full}`"
    )
