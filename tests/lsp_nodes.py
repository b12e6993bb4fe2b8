"""The custom-node workspace the language-server tests share: a library
(lib/wood.mat), main.mat and other.mat importing it, and unrelated.mat with a
`grain` of its own; and positions by needle."""

from __future__ import annotations

from pathlib import Path

from lsp_text import position
from lsprotocol import types

WOOD = """/// Wood grain: x times a scale.
node grain(x: float, scale: float = 2) -> float {
    return x * scale
}
"""
MAIN = """import "std/color.mat"
import "lib/wood.mat"

/// Blends a colour towards itself times a tint.
node TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5) -> vec3 {
    tinted = base * tint
    return lerp(base, tinted, amount)
}

material M {
    t = TintBlend(vec3(0.5), amount: 0.25)
    output { color = t * grain(luminance(t)) }
}
"""
OTHER = """import "lib/wood.mat"

material O {
    g = grain(0.5)
    output { color = vec3(g, grain(0.25), 0) }
}
"""
UNRELATED = """node grain(x: float) -> float {
    return x
}

material U {
    output { color = vec3(grain(0.5)) }
}
"""


def write_workspace(folder: Path) -> Path:
    """main.mat and other.mat importing lib/wood.mat, and unrelated.mat with a
    `grain` of its own; returns the folder."""
    (folder / "lib").mkdir(parents=True, exist_ok=True)
    for name, text in {
        "lib/wood.mat": WOOD,
        "main.mat": MAIN,
        "other.mat": OTHER,
        "unrelated.mat": UNRELATED,
    }.items():
        (folder / name).write_text(text)
    return folder


def at(text: str, needle: str, after: int = 0) -> types.Position:
    return position(text, text.index(needle) + after)
