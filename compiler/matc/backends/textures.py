"""A material's texture bindings and its sampling calls, shared by every target (T).

One binding (a GLSL sampler2D; a WGSL/HLSL texture and its sampler) per
distinct file, colour space, wrap, filter and default the calls read, in
source order: two calls on one file with different sampler settings never
share one, because the host sets a sampler's state and a texture's format
once. Each binding is named after its file, with what sets it apart:

    texture("wood.png")                      -> wood_tex      (today's name)
    texture("wood.png", wrap: "clamp")       -> wood_clamp_tex
    texture("wood.png", filter: "nearest")   -> wood_nearest_tex
    the file read sRGB and linear both       -> wood_srgb_tex beside wood_tex

(and `_sampler` for the sampler where the target has separate ones). Calls that
differ only in their default get the namer's numbered names. The level of
detail is no sampler state: `lod` and `bias` change the call the shader
writes (`TextureCalls`, each target's own text).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

from matc import ir
from matc.backends.names import Namer
from matc.ir.texture import NO_OPTIONS, TextureOptions, colour_spaces, options_of

# GL's default TEXTURE_MIN_LOD / TEXTURE_MAX_LOD: a level of detail is clamped to it anyway.
LEVEL_LIMIT = 1000.0
# What tells bindings apart: the file, its colour space, the sampler's settings.
SamplerKey = tuple[str, str, tuple[str, str, tuple[float, ...] | None]]


@dataclass(frozen=True)
class TextureCalls:
    """A target's sampling calls with a level of detail: the texture node's own
    template's fields, and {level} for the lod or bias, a float literal."""

    lod: str
    bias: str


def template(plain: str, calls: TextureCalls, node: ir.Node) -> str:
    """The call a texture node is written as: `plain` (its implementation's
    template) without a level of detail."""
    options = options_of(node)
    if options.lod is not None:
        return calls.lod
    if options.bias is not None:
        return calls.bias
    return plain


def level(node: ir.Node, literal: Callable[[float], str]) -> str:
    """The {level} field: the lod or bias as the target's literal ("" without
    one), clamped to GL's level range (LEVEL_LIMIT): past it the result is the
    same on a correct GPU, and a huge level overflows some (llvmpipe reads
    level 0 at lod 1e30)."""
    options = options_of(node)
    amount = options.lod if options.lod is not None else options.bias
    if amount is None:
        return ""
    return literal(min(max(amount, -LEVEL_LIMIT), LEVEL_LIMIT))


def texture_stem(path: str) -> str:
    """The name a texture's variables start with: its file's stem."""
    return os.path.splitext(os.path.basename(path))[0] or "texture"


@dataclass(frozen=True)
class Binding:
    """One texture binding: the file (as the .mat file names it), the space
    the host's format reads it in, and the sampler's settings."""

    path: str
    space: str
    options: TextureOptions
    stem: str  # what its names start with

    @property
    def key(self) -> SamplerKey:
        return (self.path, self.space, self.options.sampler_key)


def plan_bindings(material: ir.Material) -> tuple[tuple[Binding, ...], dict[ir.Node, int]]:
    """The bindings in source order, and each texture node's binding's index."""
    spaces = colour_spaces(material)
    keys: dict[SamplerKey, int] = {}
    found: list[Binding] = []
    uses: dict[ir.Node, int] = {}
    both = _read_in_both_spaces(material, spaces)
    for index, space in spaces.items():
        node = material.nodes[index]
        options = _sampler_options(options_of(node)) if node.value else NO_OPTIONS
        key = (node.attr, space, options.sampler_key)
        if key not in keys:
            keys[key] = len(found)
            stem = texture_stem(node.attr) + _suffix(options, space, node.attr in both)
            found.append(Binding(node.attr, space, options, stem))
        uses[node] = keys[key]
    return tuple(found), uses


def _sampler_options(options: TextureOptions) -> TextureOptions:
    """What a binding keeps of a call's options: no level of detail."""
    return TextureOptions(options.space, options.wrap, options.filter, options.default)


def _read_in_both_spaces(material: ir.Material, spaces: dict[int, str]) -> set[str]:
    seen: dict[str, set[str]] = {}
    for index, space in spaces.items():
        seen.setdefault(material.nodes[index].attr, set()).add(space)
    return {path for path, found in seen.items() if len(found) > 1}


def _suffix(options: TextureOptions, space: str, both: bool) -> str:
    parts = ["srgb"] if both and space == "srgb" else []
    parts += [options.wrap] if options.wrap != NO_OPTIONS.wrap else []
    parts += [options.filter] if options.filter != NO_OPTIONS.filter else []
    return "".join("_" + p for p in parts)


def allocate_names(bindings: tuple[Binding, ...], namer: Namer, ending: str) -> list[str]:
    """Each binding's name from `namer`: its stem and `ending` (_tex, _sampler)."""
    return [namer.allocate(b.stem + ending) for b in bindings]
