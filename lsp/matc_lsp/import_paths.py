"""Completion of the path inside `import "…"`: the .mat files and folders
beside the document (as the compiler looks first), and `std/…`, the standard
library inside the package. The listing is textures.py's, offering .mat files."""

from __future__ import annotations

import os
import re

from lsprotocol import types

from matc.imports import STD_PREFIX, std_directory
from matc.syntax.source import Source, Span
from matc_lsp.convert import lsp_range
from matc_lsp.textures import RETRIGGER, document_folder, path_completion

_IMPORT_BEFORE = re.compile(r"\bimport\s*\Z")


def names_an_import(text: str, string_start: int) -> bool:
    """Whether the string that begins at `string_start` (after its quote) is an import's path."""
    return _IMPORT_BEFORE.search(text, max(0, string_start - 64), string_start - 1) is not None


def is_mat(name: str) -> bool:
    return name.endswith(".mat")


def completion(source: Source, start: int, offset: int, uri: str) -> types.CompletionList:
    typed = source.text[start:offset]
    if typed.startswith(STD_PREFIX):  # "std/" joined to the package folder is std/ itself
        return path_completion(source, start, offset, os.path.dirname(std_directory()), is_mat)
    found = path_completion(source, start, offset, document_folder(uri), is_mat)
    if STD_PREFIX.startswith(typed):
        found.items = [_std_item(source, start, offset), *found.items]
    return found


def _std_item(source: Source, start: int, offset: int) -> types.CompletionItem:
    where = lsp_range(source, Span(start, offset))
    return types.CompletionItem(
        label=STD_PREFIX,
        kind=types.CompletionItemKind.Folder,
        detail="the standard library",
        filter_text=STD_PREFIX,
        sort_text="    ",  # before the folder's own entries
        text_edit=types.TextEdit(range=where, new_text=STD_PREFIX),
        command=RETRIGGER,
    )
