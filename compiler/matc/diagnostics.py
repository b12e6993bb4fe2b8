"""Diagnostics are data: every stage returns them beside its result.

Each code is defined once in CODES with its severity and a one-line summary; the
reference (docs/language.md) lists the same table.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum

from matc.syntax.source import Source, SourceMap, Span, source_map


class Severity(Enum):
    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True, slots=True)
class Related:
    """A secondary location that explains a diagnostic (e.g. each node of a cycle)."""

    span: Span
    message: str


@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str
    span: Span
    message: str
    notes: tuple[str, ...] = ()
    related: tuple[Related, ...] = ()
    # Replacement text offered as a fix at `span` ("did you mean"), for editors.
    suggestion: str | None = None
    # True for code that is left out of the shader (editors fade it).
    unnecessary: bool = False

    @property
    def severity(self) -> Severity:
        return CODES[self.code][0]

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR


E, W = Severity.ERROR, Severity.WARNING

CODES: dict[str, tuple[Severity, str]] = {
    "E001": (E, "syntax error: unexpected token"),
    "E002": (E, "syntax error: unexpected character"),
    "E003": (E, "invalid literal (number out of range, malformed colour)"),
    "E004": (E, "the file cannot be read or is not UTF-8"),
    "E005": (E, "the file defines no material"),
    "E010": (E, "a name is bound twice"),
    "E011": (E, "an output field is bound twice"),
    "E012": (E, "unknown name"),
    "E013": (E, "unknown node"),
    "E014": (E, "unknown argument name"),
    "E015": (E, "wrong number of arguments"),
    "E016": (E, "an argument is given twice, or positionally after a named one"),
    "E017": (E, "a cycle: a node feeds itself"),
    "E018": (E, "unknown output field"),
    "E019": (E, "unknown or repeated setting"),
    "E020": (E, "a component the value does not have"),
    "E021": (E, "malformed swizzle"),
    "E022": (E, "a value that cannot be promoted to the type wanted"),
    "E023": (E, "wrong kind of argument (text where a value is wanted, or the reverse)"),
    "E024": (E, "a texture file that does not exist"),
    "E025": (E, "a param default that is not a constant of the param's type"),
    "E026": (E, "a vector constructor with the wrong number of components"),
    "E027": (E, "a setting argument that is not a constant"),
    "E028": (E, "two materials with the same name"),
    "E029": (E, "no material of that name (--material)"),
    "E030": (E, "a texture file that is not an image Pillow can read"),
    "E031": (E, "an output file that cannot be written (-o, --depfile, preview's -o)"),
    "E032": (E, "a file name that a depfile's make rule cannot express"),
    "E033": (E, "no SPIR-V for the vulkan target: glslangValidator is missing or refused it"),
    "E034": (E, "an imported file that cannot be found or read"),
    "E035": (E, "an import cycle: files that import each other"),
    "E036": (
        E,
        "a custom node's name taken twice (in a file, by two imports, by a local node "
        "shadowing an import, or by a built-in)",
    ),
    "E037": (E, "recursion: a custom node that calls itself, directly or through others"),
    "E038": (
        E,
        "a statement in the wrong block (a param or output in a node, return in a "
        "material) or a node without exactly one return",
    ),
    "E039": (E, "a node's named outputs: none picked, or one it does not have"),
    "E040": (E, "a node or shading model with no MaterialX counterpart (--target mtlx)"),
    # A user's mesh file (matc.preview.mesh_files: preview's --mesh, a scene's mesh = "FILE")
    "E060": (E, "a mesh file that cannot be read (missing, a folder, no permission)"),
    "E061": (E, "a mesh file of a format matc does not read (not .obj, .glb, .gltf or .ply)"),
    "E062": (E, "a mesh file that the mesh library cannot parse (truncated, not that format)"),
    "E063": (E, "a mesh file with no triangles (only points or lines)"),
    "E064": (E, "a mesh file with non-finite positions or texture coordinates"),
    "E041": (E, "a .mtlx file that is not a MaterialX document (malformed XML, a DTD, too large)"),
    "E042": (E, "a MaterialX node or element that matc import cannot import (a placeholder)"),
    "E043": (E, "a MaterialX type or value that .mat does not have (a placeholder)"),
    "E044": (E, "a MaterialX input that matc import does not read, set to other than its default"),
    "E045": (E, "a MaterialX connection to nothing, or a cycle (a placeholder)"),
    # Specialisation to a written scene (matc.specialise)
    "E065": (E, "the material reads texture coordinates the scene's mesh does not provide"),
    "E066": (E, "a lit material in a scene whose mesh has no normals"),
    # A scene's environment and output stage (matc.resolve.scene)
    "E067": (E, "an unknown environment source in a scene (not studio, not a file)"),
    "E068": (
        E,
        "an environment file that may not be read: missing, not .hdr or .exr, a folder or "
        "device, or outside the project",
    ),
    "E069": (E, "an unknown field of the environment"),
    "E070": (E, "a tone map or encoding with hdr output"),
    "E071": (E, "a second environment in a scene, or a second output option of one kind"),
    "E072": (E, "the environment written as a setting (environment = ...)"),
    # A scene's environment file (matc.environment's EnvironmentError)
    "E073": (E, "an environment file that cannot be read or decoded (cut short, not its format)"),
    "E074": (E, "an environment image that is not equirectangular (width twice the height)"),
    "E075": (E, "an environment image with NaN, infinite or negative texels"),
    "E046": (E, "an unknown light kind in a scene"),
    "E047": (E, "an unknown field of a light"),
    "E048": (E, "an unknown scene setting"),
    "E049": (E, "a scene value of the wrong width"),
    "E050": (E, "a scene value outside its field's range"),
    "E051": (E, "a spot light whose cone is smaller than its inner cone"),
    "E052": (E, "a scene, light, field or setting defined twice"),
    "E053": (E, "a scene statement that is neither a setting nor `light` / `dynamic light`"),
    "E054": (E, "a scene value that is not a constant"),
    "E055": (E, "an unknown camera, output mode or option, or mesh attribute"),
    "E056": (E, "--scene names no scene of the program"),
    "E057": (E, "dynamic(...) misused: not one value, or around a setting that is no uniform"),
    # A texture call's options (matc.resolve.texture, matc.ir.texture)
    "E076": (E, "a texture option's value is not one of its words (space, wrap, filter)"),
    "E077": (E, "a texture's default, lod or bias that is not a constant of the right width"),
    "E078": (E, "a texture call with both lod and bias"),
    "E079": (E, "a texture's lod or bias under a filter without mipmaps (linear, nearest)"),
    "W001": (W, "a node that has no effect on the output; it is left out"),
    "W002": (W, "a param that has no effect on the output; it is left out"),
    "W003": (
        W,
        "an output field that has no effect (alpha when opaque, shininess without specular, ...)",
    ),
    "W004": (W, "a masked cutoff outside [0, 1]"),
    "W005": (W, "a MaterialX shader input of a lobe pbr has not (coat, sheen, ...): dropped"),
    "W006": (W, "a texture file that does not exist, read as its default (the host binds 1x1)"),
    "W007": (W, "a pbr texture feeding colour and data fields with no space: read linear"),
}


@dataclass(frozen=True)
class Diagnostics:
    """The diagnostics of one source, in the order they were found."""

    source: Source
    items: tuple[Diagnostic, ...] = field(default_factory=tuple)

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.items)


def sort_diagnostics(items: Iterable[Diagnostic]) -> list[Diagnostic]:
    """Source order, then code: the order every front end prints."""
    return sorted(items, key=lambda d: (d.span.start, d.span.end, d.code, d.message))


def render_text(sources: Source | SourceMap, diagnostic: Diagnostic) -> str:
    """`path:line:col: error[E012]: message`, the source line, a caret, then notes.
    A span in an imported file is printed at that file's line."""
    files = source_map(sources)
    source = files.file_of(diagnostic.span)
    span = files.local(diagnostic.span)
    line, col = source.line_col(span.start)
    kind = diagnostic.severity.value
    out = [f"{source.path}:{line}:{col}: {kind}[{diagnostic.code}]: {diagnostic.message}"]
    if source.text:
        text = source.line_text(line)
        end_line, end_col = source.line_col(max(span.end, span.start))
        width = (end_col - col) if end_line == line else len(text) - col + 1
        gutter = f"{line:>4} | "
        out.append(gutter + text.expandtabs(1))
        out.append(" " * (len(gutter) + col - 1) + "^" + "~" * max(width - 1, 0))
    out.extend(f"  note: {note}" for note in diagnostic.notes)
    if diagnostic.suggestion is not None:
        out.append(f"  help: did you mean '{diagnostic.suggestion}'?")
    for rel in diagnostic.related:
        out.append(f"  note: {files.location(rel.span)}: {rel.message}")
    return "\n".join(out)


def to_json_obj(sources: Source | SourceMap, diagnostic: Diagnostic) -> dict[str, object]:
    files = source_map(sources)
    source = files.file_of(diagnostic.span)
    span = files.local(diagnostic.span)
    line, col = source.line_col(span.start)
    end_line, end_col = source.line_col(span.end)
    return {
        "file": source.path,
        "code": diagnostic.code,
        "severity": diagnostic.severity.value,
        "message": diagnostic.message,
        "line": line,
        "column": col,
        "end_line": end_line,
        "end_column": end_col,
        "start": span.start,
        "end": span.end,
        "notes": list(diagnostic.notes),
        "related": [
            {"location": files.location(r.span), "message": r.message} for r in diagnostic.related
        ],
        "suggestion": diagnostic.suggestion,
    }


def render_json(reports: Sequence[tuple[Source | SourceMap, Sequence[Diagnostic]]]) -> str:
    objs = [to_json_obj(src, d) for src, ds in reports for d in ds]
    return json.dumps(objs, indent=2)


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """The closest candidate to a misspelt name, if one is close enough."""
    import difflib

    matches = difflib.get_close_matches(name, sorted(set(candidates)), n=1, cutoff=0.6)
    return matches[0] if matches else None
