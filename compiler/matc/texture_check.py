"""The checker's texture rules that read the options (T; check.py calls them).

W006: a texture file that does not exist, where every call on it gives a
`default:` (the host binds a 1x1 texture of it; the build goes on). W007: a
pbr texture without a written `space:` whose value reaches colour fields
(base_color, emissive: sRGB by glTF's rule) and data fields both; it is read
linear (as stored), and the warning asks for the space to be written.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from matc import ir
from matc.diagnostics import Diagnostic
from matc.ir.texture import ambiguous_spaces, options_of


def has_default(calls: Sequence[ir.Node]) -> bool:
    """Every one of a path's texture calls gives a default."""
    return bool(calls) and all(options_of(n).default is not None for n in calls)


def missing_with_default(node: ir.Node, path: str) -> Diagnostic:
    rgba = ", ".join(f"{c:g}" for c in options_of(node).default or ())
    return Diagnostic(
        "W006",
        node.span,
        f"texture file '{path}' does not exist: it reads its default ({rgba})",
        notes=("the manifest asks the host to bind a 1x1 texture of the default",),
    )


def space_warnings(material: ir.Material, unneeded: Iterable[str]) -> list[Diagnostic]:
    """W007 for each pbr texture whose colour space glTF's rule cannot tell."""
    out = []
    for index, colour, data in ambiguous_spaces(material, unneeded):
        node = material.nodes[index]
        out.append(
            Diagnostic(
                "W007",
                node.span,
                f"texture '{node.attr}' feeds {' and '.join(colour)} (sRGB by glTF's rule) "
                f"and {', '.join(data)} (linear): it is read linear, as stored",
                notes=('write space: "srgb" or space: "linear" to say which',),
            )
        )
    return out
