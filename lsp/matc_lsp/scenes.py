"""Scenes in the editor: a faded hint on each binding, param and field a scene
does not need (matc.specialise's omissions, the same `matc explain` lists), and
completion and hover inside `scene` blocks from matc.ir.scene's tables.

The hints are made on the analysis worker (matc_lsp.background), beside the
analysis, never on the typing path. Completion and hover read only the text
before the cursor: which block it is in (`scene NAME {`, a light's braces) and
the statement being written, so a half-written scene still gets them.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from lsprotocol import types

from matc import ir
from matc.evaluate import folded_values
from matc.ir.scene import (
    CAMERAS,
    ENVIRONMENT_FIELDS,
    ENVIRONMENT_FILE_SUFFIXES,
    ENVIRONMENT_SOURCES,
    LIGHT_KINDS,
    MESH_ATTRIBUTES,
    MESH_CALL,
    OUTPUT_MODES,
    OUTPUT_OPTIONS,
    SETTINGS,
    LightField,
    Scene,
)
from matc.ir.shading import ENCODINGS, TONEMAPS
from matc.specialise import removes, specialise
from matc.syntax.source import IMPORTED_BASE, SourceMap, Span
from matc_lsp.convert import lsp_location, lsp_range
from matc_lsp.shading_words import stage_hover

HINT_CODE = "scene"  # the hints' code: not a compiler diagnostic, a scene's omission


def scene_hints(
    sources: SourceMap,
    materials: Sequence[ir.TypedMaterial | None],
    scenes: Sequence[Scene],
    uri: str = "",
) -> list[types.Diagnostic]:
    """One faded hint per binding, param or field of the main file that some of
    `scenes` do not need, naming each such scene and why."""
    found: dict[tuple[Span, str], list[tuple[str, str, Span | None]]] = {}
    for material in materials:
        if material is None:
            continue
        # a scene that removes no field leaves out nothing written: skipped, and
        # the folded values (most of specialise's cost) made once for the rest
        removing = [scene for scene in scenes if removes(material.ir, scene)]
        values = folded_values(material.ir.nodes) if removing else []
        for scene in removing:
            for omission in specialise(material, scene, values).omitted:
                span = omission.span
                if not omission.written or span.start >= IMPORTED_BASE or span.end <= span.start:
                    continue
                reason = omission.reason.removeprefix(f"scene {scene.name}: ")
                entry = (scene.name, reason, omission.scene_span)
                found.setdefault((span, omission.subject), []).append(entry)
    return [_hint(sources, span, entries, uri) for (span, _), entries in found.items()]


def _hint(
    sources: SourceMap, span: Span, entries: list[tuple[str, str, Span | None]], uri: str
) -> types.Diagnostic:
    names = ", ".join(name for name, _, _ in entries)
    reasons = "; ".join(dict.fromkeys(reason for _, reason, _ in entries))
    label = "scene" if len(entries) == 1 else "scenes"
    related = [  # each scene's statement that makes it so (in an imported file: that file)
        types.DiagnosticRelatedInformation(
            location=lsp_location(sources, where, uri), message=f"scene {name}"
        )
        for name, _, where in entries
        if where is not None and where.end > where.start
    ]
    return types.Diagnostic(
        range=lsp_range(sources.main, span),
        message=f"not needed in {label} {names}: {reasons}",
        severity=types.DiagnosticSeverity.Hint,
        code=HINT_CODE,
        source="matc",
        related_information=related or None,
        tags=[types.DiagnosticTag.Unnecessary],
    )


# ---- where the cursor is in a scene ----

_BRACES = re.compile(r'//[^\n\r]*|"[^"\n\r]*"?|[{}]')
_SCENE_HEAD = re.compile(r"(?:^|[\s}])scene\s+\w+\s*$")
_LIGHT_HEAD = re.compile(r"(?:^|[\s{,])(?:dynamic\s+)?light\s+\w+\s*:\s*(\w+)\s*$")
_ENVIRONMENT_HEAD = re.compile(r'(?:^|[\s{,])(?:dynamic\s+)?environment\s*:\s*(?:\w+|"[^"]*")\s*$')
_STATEMENT = re.compile(r"(?:^|[\r\n{},])[ \t]*(\w*)$")
ENVIRONMENT = "environment"  # Place.kind inside `environment: SOURCE { ... }`


@dataclass(frozen=True)
class Place:
    """The scene block around the cursor: its body, one light's (`kind`) or
    the environment's."""

    kind: str | None  # the light's kind as written, or ENVIRONMENT; None: the scene's body
    statement: str  # the statement before the cursor, from its start


def place(before: str) -> Place | None:
    """Whether the text before the cursor ends inside a scene block, and where."""
    heads: list[int] = []  # the offsets of the open braces
    for match in _BRACES.finditer(before):
        if match.group() == "{":
            heads.append(match.start())
        elif match.group() == "}" and heads:
            heads.pop()
    if not heads:
        return None
    inner = heads[-1]
    outer = heads[-2] if len(heads) > 1 else -1
    statement = before[max(inner, _last_break(before)) + 1 :]
    if _SCENE_HEAD.search(_head(before, inner, outer)):
        return Place(None, statement)
    if outer < 0 or not _SCENE_HEAD.search(_head(before, outer, -1)):
        return None
    fields = before[max(inner, _last_break(before, ",")) + 1 :]
    light = _LIGHT_HEAD.search(_head(before, inner, outer))
    if light:
        return Place(light.group(1), fields)
    if _ENVIRONMENT_HEAD.search(_head(before, inner, outer)):
        return Place(ENVIRONMENT, fields)
    return None


def _head(before: str, brace: int, enclosing: int) -> str:
    """The text that opens the block at `brace`: since the enclosing `{` or the
    last `}` before it."""
    start = max(enclosing, before.rfind("}", 0, brace))
    return before[start + 1 : brace]


def _last_break(before: str, extra: str = "") -> int:
    return max(before.rfind(c) for c in "\n\r{}" + extra)


# ---- completion ----

_LIGHT_KIND = re.compile(r"(?:dynamic\s+)?light\s+\w+\s*:\s*\w*$")
_ENVIRONMENT_SOURCE = re.compile(r"(?:dynamic\s+)?environment\s*:\s*\w*$")
# `output = ldr(`: the options each mode takes (a tone map and an encoding are LDR only)
_MODE_OPTIONS: dict[str, dict[str, str]] = {
    "ldr": {**OUTPUT_OPTIONS, **TONEMAPS, **ENCODINGS},
    "hdr": OUTPUT_OPTIONS,
}
_WORD_VALUE = re.compile(r"(\w+)\s*=\s*\w*$")
_OPTIONS = re.compile(r"(\w+)\s*=\s*(\w+)\s*\([^)]*$")


def completion(before: str) -> list[types.CompletionItem] | None:
    """Items inside a scene block; None outside one, or where a value is being
    written (the ordinary completion offers the nodes and constructors)."""
    where = place(before)
    if where is None:
        return None
    statement = where.statement
    if where.kind is not None:
        if not _STATEMENT.search(statement) or "=" in statement:
            return None
        return [_field_item(f) for f in _fields(where.kind)]
    if _LIGHT_KIND.search(statement):
        kinds = LIGHT_KINDS.values()
        return [_item(k.name, k.doc, types.CompletionItemKind.EnumMember) for k in kinds]
    if _ENVIRONMENT_SOURCE.search(statement):
        return _environment_sources()
    options = _OPTIONS.search(statement)
    if options:
        table = _option_table(options.group(1), options.group(2))
        return _items(table) if table is not None else None
    value = _WORD_VALUE.search(statement)
    if value:
        if value.group(1) == "camera":
            return _items(CAMERAS)
        if value.group(1) == "output":
            return _items(OUTPUT_MODES)
        if value.group(1) == "mesh":
            doc = "the attributes the mesh provides: " + ", ".join(MESH_ATTRIBUTES)
            return [_snippet(MESH_CALL, f"{MESH_CALL}($0)", doc)]
        return None
    if re.fullmatch(r"[ \t]*\w*", statement):
        items = [
            _snippet("light", "light ${1:name}: ${2|" + ",".join(LIGHT_KINDS) + "|}", "a light")
        ]
        items.append(
            _snippet(
                "dynamic light",
                "dynamic light ${1:name}: ${2|" + ",".join(LIGHT_KINDS) + "|}",
                "a light whose every field is a uniform",
            )
        )
        items += _environment_snippets()
        return items + [
            _item(name, doc, types.CompletionItemKind.Property, f"{name} = ")
            for name, doc in SETTINGS.items()
        ]
    return None


def _fields(kind: str) -> tuple[LightField, ...]:
    """The fields of a light kind as written (none for an unknown one), or the environment's."""
    if kind == ENVIRONMENT:
        return ENVIRONMENT_FIELDS
    found = LIGHT_KINDS.get(kind)
    return found.fields if found else ()


def _option_table(setting: str, mode: str) -> dict[str, str] | None:
    if setting == "output":
        return _MODE_OPTIONS.get(mode, OUTPUT_OPTIONS)
    return MESH_ATTRIBUTES if setting == "mesh" else None


_FILE_DOC = "an equirectangular, linear image file (" + ", ".join(ENVIRONMENT_FILE_SUFFIXES) + ")"


def _environment_sources() -> list[types.CompletionItem]:
    """After `environment: `: the built-in sources, then a file's quotes."""
    items = _items(ENVIRONMENT_SOURCES)
    return items + [_snippet('"FILE"', '"${1:sky.hdr}"', _FILE_DOC)]


def _environment_snippets() -> list[types.CompletionItem]:
    sources = ",".join(ENVIRONMENT_SOURCES)
    doc = "image-based light for pbr materials: a built-in source or " + _FILE_DOC
    return [
        _snippet("environment", "environment: ${1|" + sources + "|}", doc),
        _snippet(
            "dynamic environment",
            "dynamic environment: ${1|" + sources + "|}",
            "an environment whose every field is a uniform",
        ),
    ]


def _items(table: dict[str, str]) -> list[types.CompletionItem]:
    return [_item(name, doc, types.CompletionItemKind.EnumMember) for name, doc in table.items()]


def _item(
    label: str, doc: str, kind: types.CompletionItemKind, insert: str | None = None
) -> types.CompletionItem:
    return types.CompletionItem(label=label, kind=kind, detail=doc, insert_text=insert)


def _snippet(label: str, snippet: str, doc: str) -> types.CompletionItem:
    return types.CompletionItem(
        label=label,
        kind=types.CompletionItemKind.Keyword,
        detail=doc,
        insert_text=snippet,
        insert_text_format=types.InsertTextFormat.Snippet,
    )


def _field_item(spec: LightField) -> types.CompletionItem:
    return _item(spec.name, field_doc(spec), types.CompletionItemKind.Field, f"{spec.name} = ")


def field_doc(spec: LightField) -> str:
    """A light field's line: what it is, its type, default and range."""
    kind = "float" if spec.width == 1 else f"vec{spec.width}"
    default = ", ".join(f"{v:g}" for v in spec.default)
    default = default if spec.width == 1 else f"vec{spec.width}({default})"
    bounds = ""
    if spec.high != float("inf"):
        bounds = f", in [{spec.low:g}, {spec.high:g}]"
    elif spec.low != float("-inf"):
        bounds = f", at least {spec.low:g}"
    return f"{spec.doc} ({kind}, default {default}{bounds})"


# ---- hover ----


def hover(text: str, word: str, start: int) -> str | None:
    """Markdown for a scene word at `start`: a light kind and its fields, a
    light or environment field, the environment and its sources, a setting, a
    camera, an output mode or option (tone maps and encodings too), a mesh attribute."""
    where = place(text[:start])
    if where is None:
        return None
    if where.kind is not None:
        spec = next((f for f in _fields(where.kind) if f.name == word), None)
        what = ENVIRONMENT if where.kind == ENVIRONMENT else f"{where.kind} light"
        return f"**{word}** ({what}): {field_doc(spec)}" if spec else None
    if word in LIGHT_KINDS and _LIGHT_KIND.search(where.statement + word):
        kind = LIGHT_KINDS[word]
        return f"**{word}** light: {kind.doc}\n\n{_rows(kind.fields)}"
    environment = _environment_hover(where.statement, word)
    if environment is not None:
        return environment
    if _OPTIONS.search(where.statement) and stage_hover(word):
        return stage_hover(word)
    return _table_hover(word)


_ENVIRONMENT_DOC = "image-based light for pbr materials (blinn_phong and unlit ignore it)"


def _environment_hover(statement: str, word: str) -> str | None:
    """`environment` where a statement begins, or a source after `environment: `."""
    fields = _rows(ENVIRONMENT_FIELDS)
    if word == ENVIRONMENT and re.fullmatch(r"[ \t]*(?:dynamic\s+)?", statement):
        return f"**environment**: {_ENVIRONMENT_DOC}: a built-in source or {_FILE_DOC}\n\n{fields}"
    if word in ENVIRONMENT_SOURCES and _ENVIRONMENT_SOURCE.search(statement + word):
        return f"**{word}** (environment): {ENVIRONMENT_SOURCES[word]}\n\n{fields}"
    return None


def _table_hover(word: str) -> str | None:
    tables = (
        ("setting", SETTINGS),
        ("camera", CAMERAS),
        ("output", OUTPUT_MODES),
        ("output option", OUTPUT_OPTIONS),
        ("mesh attribute", MESH_ATTRIBUTES),
    )
    for what, table in tables:
        if word in table:
            return f"**{word}** ({what}): {table[word]}"
    return None


def _rows(fields: tuple[LightField, ...]) -> str:
    return "\n".join(f"- `{f.name}`: {field_doc(f)}" for f in fields)
