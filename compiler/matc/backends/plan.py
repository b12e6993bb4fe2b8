"""What every backend writes the same way, whatever its syntax: which nodes of
a material become named values and in which order, and the `.mat` line each
one's comment points at. The GLSL and WGSL writers both read this plan, so
their outputs name the same nodes in the same order; only the spelling (the
implementation tables, literals, reserved words) is each backend's own.

A node is written in one of three ways:
- INLINE: its expression is written where it is read (constants without a
  name, params, texture coordinates and swizzles without a name, and any
  other anonymous node read once);
- CONSTANT: a named constant, a module-level constant of the shader;
- LOCAL: a local of the fragment entry point, one line, named after the
  user's binding (or `<op>_value` for a shared anonymous node); a texture
  read is always a local (sampling once, where it is written).
"""

from __future__ import annotations

import functools
import os
from enum import Enum
from typing import NamedTuple

from matc import ir
from matc.backends.names import comment_text
from matc.syntax.source import IMPORTED_BASE, Source, SourceMap, Span, source_map


class How(Enum):
    INLINE = "inline"
    CONSTANT = "constant"
    LOCAL = "local"


NOWHERE = Source("", "")  # an inline node's file: it has no line comment


class Placement(NamedTuple):
    """A NamedTuple, not a frozen dataclass: one is made per node, and a frozen
    dataclass's __init__ made placements a fifth of codegen at 10,000 nodes."""

    how: How
    wanted: str  # the name to allocate ("" when INLINE)
    line: int  # the .mat line of the node (0 when INLINE)
    file: Source = NOWHERE  # the file that holds the node (NOWHERE when INLINE)


# Kinds written where they are read unless named: nothing to compute once.
IN_PLACE = frozenset({ir.TEXCOORD, ir.SWIZZLE})


def placements(material: ir.Material, source: Source | SourceMap) -> tuple[Placement, ...]:
    """One placement per node of `material.nodes`, in order."""
    roots = [node for _, node in material.outputs]
    uses = ir.users_count(material.nodes, roots)
    sources = source_map(source)
    return tuple(
        _placement(node, _how(node, uses[index]), sources)
        for index, node in enumerate(material.nodes)
    )


_INLINE = Placement(How.INLINE, "", 0)


def _placement(node: ir.Node, how: How, sources: SourceMap) -> Placement:
    if how is How.INLINE:  # no line of its own: no name and no comment to spell
        return _INLINE
    wanted = node.name or f"{node.op}_value"
    start = node.span.start
    if start < IMPORTED_BASE:  # the main file's: located() without the call
        return Placement(how, wanted, sources.main.line_col(start)[0], sources.main)
    file, line = located(sources, node.span)
    return Placement(how, wanted, line, file)


def _how(node: ir.Node, uses: int) -> How:
    if node.op == ir.PARAM:
        return How.INLINE
    if node.op == ir.CONST:
        return How.INLINE if node.name is None else How.CONSTANT
    trivial = node.op in IN_PLACE and node.name is None
    if node.name is None and (trivial or uses <= 1) and node.op != ir.TEXTURE:
        return How.INLINE
    return How.LOCAL


def located(sources: SourceMap, span: Span) -> tuple[Source, int]:
    """The file that holds a span and its line there (a node of an imported
    file's custom node is at that file's line)."""
    if span.start < IMPORTED_BASE:
        return sources.main, sources.main.line_col(span.start)[0]
    file, offset = sources.locate(span.start)
    return file, file.line_col(offset)[0]


def origin(source: Source) -> str:
    """The .mat file's name as the line comments write it."""
    return _origin(source.path)


@functools.lru_cache(maxsize=64)
def _origin(path: str) -> str:
    # Every named node's line comment names the file: spelt once per path, not
    # per line (at 10,000 nodes the per-line spelling was a third of codegen).
    return comment_text(os.path.basename(path))


def line_comment(source: Source, line: int) -> str:
    """The trailing `  // FILE.mat:LINE` of a named node's line (GLSL and WGSL alike)."""
    return f"  // {origin(source)}:{line}"
