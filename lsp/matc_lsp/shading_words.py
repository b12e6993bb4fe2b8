"""The main node's words in the editor: inside `output {`, the fields of the
material's own shading model (its type, default and range from
matc.ir.shading's table), in completion and hover; after `shading pbr(`, the
output stage's options (the tone maps, then the encodings) and their hover.

Each is decided from the text before the cursor and the parse tree (which
material the cursor is in, what `shading` it writes), so a half-written
material still gets them.
"""

from __future__ import annotations

import re

from lsprotocol import types

from matc.ir.shading import (
    ENCODINGS,
    OUTPUT_STAGE_MODELS,
    SHADING_MODELS,
    TONEMAPS,
    OutputField,
    ShadingModel,
)
from matc.ir.types import type_name
from matc.syntax import tree as ast
from matc_lsp.keywords import last_line
from matc_lsp.output_fields import default_text, shading_model

_OPTIONS = re.compile(r"(?:^|[\s{])shading[ \t]+(\w+)[ \t]*\(([^)]*)$")


def model_at(tree: ast.File, offset: int) -> ShadingModel | None:
    """The shading model of the material around `offset` (None: outside every
    material, or one naming no model)."""
    material = next((m for m in tree.materials if m.span.start < offset <= m.span.end), None)
    return None if material is None else shading_model(material)


def field_doc(field: OutputField) -> str:
    """A field's line: what it is, its type, default and range (the shading
    clamps into the range, NaN counting as its low end)."""
    kind = type_name(field.width)
    wider = f"; a {type_name(field.accepts)} is cut to it" if field.accepts > field.width else ""
    bounds = ""
    if field.clamp is not None:
        low, high = field.clamp
        bounds = f", clamped to [{low:g}, {high:g}]" if high != float("inf") else ""
        bounds = bounds or f", clamped to at least {low:g}"
    return f"{field.doc} ({kind}{wider}, default {default_text(field)}{bounds})"


def field_items(model: ShadingModel | None) -> list[types.CompletionItem]:
    """The fields `output {` takes: the model's own in its table's order (every
    model's, by name, where the material names none the table has)."""
    fields = (
        list(model.fields)
        if model is not None
        else sorted(
            {f.name: f for m in SHADING_MODELS.values() for f in m.fields}.values(),
            key=lambda f: f.name,
        )
    )
    return [
        types.CompletionItem(
            label=f.name,
            kind=types.CompletionItemKind.Field,
            detail=field_doc(f),
            insert_text=f"{f.name} = ",
        )
        for f in fields
    ]


def field_hover(model: ShadingModel | None, word: str) -> str | None:
    field = None if model is None else model.field(word)
    if field is None or model is None:
        return None
    return f"**{word}** ({model.name} field): {field_doc(field)}"


def stage_options(before: str) -> list[types.CompletionItem] | None:
    """After `shading pbr(` (and any options written): the tone maps while none
    is written, then the encodings; None elsewhere. A model without an output
    stage gets an empty list (it takes no options)."""
    found = _OPTIONS.search(last_line(before))
    if found is None:
        return None
    if found.group(1) not in OUTPUT_STAGE_MODELS:
        return []
    written = set(re.findall(r"\w+", found.group(2)))
    tables = [t for t in (TONEMAPS, ENCODINGS) if not written & t.keys()]
    return [
        types.CompletionItem(label=name, kind=types.CompletionItemKind.EnumMember, detail=doc)
        for table in tables
        for name, doc in table.items()
    ]


def stage_hover(word: str) -> str | None:
    """A tone map's or an encoding's line (`shading pbr(...)`, a scene's `output = ldr(...)`)."""
    if word in TONEMAPS:
        return f"**{word}** (tone map): {TONEMAPS[word]}"
    if word in ENCODINGS:
        return f"**{word}** (encoding): {ENCODINGS[word]}"
    return None


def in_stage_options(before: str) -> bool:
    """Whether `before` ends inside `shading MODEL(`'s parentheses."""
    return _OPTIONS.search(last_line(before)) is not None
