"""The texture node's options: `texture(file, uv, space:, wrap:, filter:,
default:, lod: | bias:)`, semantics only.

What each option may be (the tables below, which resolve, the docs, the
language server and the MaterialX mapping read), how a texture node carries
them, which colour space a texture is read in where none is written (glTF's
rule), and the float64 sampling the reference runs (wrap, filter, sRGB decode,
an explicit level of detail). How a target writes a level of detail is that
backend's `implementations.py`; what the host sets (the texture's format, the
sampler's state, a missing file's 1x1 default) is the manifest's texture entry.

A texture node carries its options in `Node.value` (`encode`, `options_of`):
every pass already keeps, compares and hashes that tuple, so two calls with
different options are never merged, and a call without options keeps the
empty tuple every existing texture node has (byte-identical outputs).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from matc import ir
from matc.ir.types import FloatArray

SPACES = ("srgb", "linear")
WRAPS = ("repeat", "clamp", "mirror")
FILTERS = ("trilinear", "linear", "nearest")
# The options whose value is one of a few words, each with its choices.
CHOICES: dict[str, tuple[str, ...]] = {"space": SPACES, "wrap": WRAPS, "filter": FILTERS}
# The options whose value is a constant: its widths (default: a vec4, a vec3
# with alpha 1, or one float for every component).
CONSTANTS: dict[str, tuple[int, ...]] = {"default": (1, 3, 4), "lod": (1,), "bias": (1,)}
OPTION_NAMES = (*CHOICES, *CONSTANTS)
# Where a pbr material reads colour (glTF 2.0: baseColorTexture and
# emissiveTexture are sRGB, every other texture linear).
COLOUR_FIELDS = frozenset({"base_color", "emissive"})
# The manifest's words for a texture's format (the one place they are spelt).
AS_STORED = "as stored"
MANIFEST_SPACES = {"srgb": "srgb", "linear": AS_STORED}

_LEVELS = ("", "lod", "bias")


@dataclass(frozen=True)
class TextureOptions:
    """One texture call's options; the defaults are a call that writes none."""

    space: str | None = None  # None: glTF's rule (`colour_spaces`)
    wrap: str = "repeat"
    filter: str = "trilinear"
    default: tuple[float, float, float, float] | None = None  # a missing file's RGBA
    lod: float | None = None  # an explicit level of detail
    bias: float | None = None  # added to the level the derivatives give

    def encode(self) -> tuple[float, ...]:
        """The node's `value`: () for the defaults, else ten numbers."""
        if self == NO_OPTIONS:
            return ()
        level = 1 if self.lod is not None else 2 if self.bias is not None else 0
        amount = self.lod if self.lod is not None else self.bias or 0.0
        return (
            float(SPACES.index(self.space) + 1 if self.space else 0),
            float(WRAPS.index(self.wrap)),
            float(FILTERS.index(self.filter)),
            float(level),
            float(amount),
            float(self.default is not None),
            *(self.default or (0.0, 0.0, 0.0, 0.0)),
        )

    @property
    def sampler_key(self) -> tuple[str, str, tuple[float, ...] | None]:
        """What the host's sampler state and missing-file texture depend on
        (not the level of detail, which the shader writes)."""
        return (self.wrap, self.filter, self.default)


NO_OPTIONS = TextureOptions()


def decode(value: Sequence[float]) -> TextureOptions:
    """The options `TextureOptions.encode` made `value` from."""
    if not value:
        return NO_OPTIONS
    space, wrap, filter_, level, amount, has_default, *rgba = value
    default = (rgba[0], rgba[1], rgba[2], rgba[3]) if has_default else None
    kind = _LEVELS[int(level)]
    return TextureOptions(
        SPACES[int(space) - 1] if space else None,
        WRAPS[int(wrap)],
        FILTERS[int(filter_)],
        default,
        amount if kind == "lod" else None,
        amount if kind == "bias" else None,
    )


def options_of(node: ir.Node) -> TextureOptions:
    """A texture node's options."""
    return decode(node.value)


def as_rgba(components: Sequence[float]) -> tuple[float, float, float, float]:
    """A default's components as RGBA: a float for every component, a vec3
    with alpha 1 (as an image without alpha reads)."""
    if len(components) == 1:
        return (components[0], components[0], components[0], components[0])
    r, g, b, *a = components
    return (r, g, b, a[0] if a else 1.0)


def option_arguments(options: TextureOptions) -> list[tuple[str, str | tuple[float, ...]]]:
    """The options a call writes, in OPTION_NAMES' order: a word, or a
    constant's components (what ir_to_syntax and the graph's .mat write)."""
    words = {"space": options.space, "wrap": options.wrap, "filter": options.filter}
    out: list[tuple[str, str | tuple[float, ...]]] = [
        (name, word)
        for name, word in words.items()
        if word is not None and word != getattr(NO_OPTIONS, name)
    ]
    numbers = {"default": options.default, "lod": options.lod, "bias": options.bias}
    for name, value in numbers.items():
        if isinstance(value, tuple):
            out.append((name, value))
        elif value is not None:
            out.append((name, (value,)))
    return out


def options_data(options: TextureOptions) -> dict[str, object]:
    """The options as JSON (the graph's "options"): only those written."""
    out: dict[str, object] = {}
    for name, value in option_arguments(options):
        if isinstance(value, str):
            out[name] = value
        else:
            out[name] = list(value) if name == "default" else value[0]
    return out


def options_from_data(data: object) -> TextureOptions | str:
    """The options a graph's "options" object gives, or why it gives none."""
    if not isinstance(data, dict):
        return "texture options are an object of option: value"
    unknown = [k for k in data if k not in OPTION_NAMES]
    if unknown:
        return f"no texture option {unknown[0]!r} (options: {', '.join(OPTION_NAMES)})"
    words = {k: data[k] for k in CHOICES if k in data}
    for name, word in words.items():
        if word not in CHOICES[name]:
            return f"{name} is one of {', '.join(CHOICES[name])}, not {word!r}"
    default, lod, bias = data.get("default"), data.get("lod"), data.get("bias")
    if default is not None and not (
        isinstance(default, list) and len(default) == 4 and all(_number(c) for c in default)
    ):
        return "default is a list of four numbers (RGBA)"
    if any(v is not None and not _number(v) for v in (lod, bias)):
        return "lod and bias are numbers"
    return TextureOptions(
        words.get("space"),
        words.get("wrap", NO_OPTIONS.wrap),
        words.get("filter", NO_OPTIONS.filter),
        as_rgba([float(c) for c in default]) if default is not None else None,
        float(lod) if lod is not None else None,
        float(bias) if bias is not None else None,
    )


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


# ---- the colour space where none is written ----


def fields_reached(material: ir.Material) -> dict[int, frozenset[str]]:
    """Each texture node's index, with the main-node fields its value reaches:
    one backward sweep (nodes are in topological order), each node's fields a
    bit mask its arguments take."""
    names = [name for name, _ in material.outputs]
    masks = [0] * len(material.nodes)
    for bit, (_, root) in enumerate(material.outputs):
        masks[root] |= 1 << bit
    for index in range(len(material.nodes) - 1, -1, -1):
        mask = masks[index]
        if mask:
            for arg in material.nodes[index].args:
                masks[arg] |= mask
    return {
        index: frozenset(n for bit, n in enumerate(names) if masks[index] >> bit & 1)
        for index, node in enumerate(material.nodes)
        if node.op == ir.TEXTURE and masks[index]
    }


def closure(nodes: Sequence[ir.Node], root: int) -> set[int]:
    """The indices of `root` and every node it reads."""
    seen = {root}
    stack = [root]
    while stack:
        for arg in nodes[stack.pop()].args:
            if arg not in seen:
                seen.add(arg)
                stack.append(arg)
    return seen


def default_space(shading: str, fields: Iterable[str]) -> str:
    """glTF's rule: sRGB where a pbr texture reaches only base_color and
    emissive; linear (as stored) otherwise, and for every other shading model
    (Blinn-Phong and unlit read texels as stored, as the seed did). A texture
    that reaches colour and data fields both is read linear: W007 says so."""
    reached = frozenset(fields)
    if shading == "pbr" and reached and reached <= COLOUR_FIELDS:
        return "srgb"
    return "linear"


def colour_spaces(material: ir.Material) -> dict[int, str]:
    """Each texture node's index, with the space it is read in."""
    written = {  # (a call without options has no value: nothing to decode)
        index: options_of(node).space if node.value else None
        for index, node in enumerate(material.nodes)
        if node.op == ir.TEXTURE
    }
    # Only pbr's rule reads the fields, and only for a texture that writes no space.
    needed = material.shading == "pbr" and None in written.values()
    reached = fields_reached(material) if needed else {}
    return {
        index: space or default_space(material.shading, reached.get(index, ()))
        for index, space in written.items()
    }


def ambiguous_spaces(
    material: ir.Material, unneeded: Iterable[str] = ()
) -> list[tuple[int, list[str], list[str]]]:
    """The pbr texture nodes without a written space whose value reaches colour
    fields and data fields both (the fields in `unneeded` left out): each with
    the colour fields and the others, in the material's order."""
    if material.shading != "pbr":
        return []
    left_out = frozenset(unneeded)
    order = [name for name, _ in material.outputs]
    out = []
    for index, names in fields_reached(material).items():
        live = [n for n in order if n in names and n not in left_out]
        colour = [n for n in live if n in COLOUR_FIELDS]
        data = [n for n in live if n not in COLOUR_FIELDS]
        if colour and data and options_of(material.nodes[index]).space is None:
            out.append((index, colour, data))
    return sorted(out)


# ---- float64 sampling (the reference) ----


def decode_srgb(values: FloatArray) -> FloatArray:
    """sRGB's decoding (IEC 61966-2-1), the inverse of
    matc.reference.colour.encode_srgb, whose constants it reads."""
    from matc.reference.colour import (
        SRGB_BREAK,
        SRGB_EXPONENT,
        SRGB_OFFSET,
        SRGB_SCALE,
        SRGB_SLOPE,
    )

    low = values / SRGB_SLOPE
    high = np.power((np.maximum(values, 0.0) + SRGB_OFFSET) / SRGB_SCALE, 1.0 / SRGB_EXPONENT)
    out: FloatArray = np.where(values <= SRGB_BREAK * SRGB_SLOPE, low, high)
    return out


def linear_texels(texels: FloatArray, space: str) -> FloatArray:
    """An image's texels (H, W, 4) as the shader reads them before filtering:
    an sRGB texture's RGB decoded (its alpha is linear), as the GPU's sRGB
    formats do."""
    if space != "srgb":
        return texels
    out = texels.copy()
    out[..., :3] = decode_srgb(texels[..., :3])
    return out


def wrap_index(index: FloatArray, size: int, wrap: str) -> FloatArray:
    """Texel indices wrapped into [0, size) as GL_REPEAT, GL_CLAMP_TO_EDGE and
    GL_MIRRORED_REPEAT do."""
    if wrap == "clamp":
        return np.clip(index, 0, size - 1)
    if wrap == "mirror":
        folded = np.mod(index, 2 * size)
        return np.where(folded < size, folded, 2 * size - 1 - folded)
    return np.mod(index, size)


def mip_chain(texels: FloatArray) -> list[FloatArray]:
    """Level 0 and each halving down to 1x1: the mean of each 2x2 block (a
    side of one texel, or an odd side's last row or column, is kept as it is),
    as glGenerateMipmap's box filter makes a power-of-two image's levels."""
    levels = [texels]
    while max(levels[-1].shape[:2]) > 1:
        level = levels[-1]
        height, width = level.shape[:2]
        h, w = max(height // 2, 1), max(width // 2, 1)
        rows = level[: 2 * h] if height > 1 else level
        rows = rows.reshape(h, -1, width, 4).mean(axis=1)
        cols = rows[:, : 2 * w] if width > 1 else rows
        levels.append(cols.reshape(h, w, -1, 4).mean(axis=2))
    return levels


def sample_level(texels: FloatArray, uv: FloatArray, options: TextureOptions) -> FloatArray:
    """One mip level (H, W, 4) at `uv` (N, 2) with the options' wrap: the texel
    under the point (nearest), or the bilinear mix of the four around it, as
    two lerps a + f (b - a), as GPUs filter."""
    height, width = texels.shape[:2]
    x = uv[..., 0] * width
    y = uv[..., 1] * height
    if options.filter == "nearest":
        i = wrap_index(np.floor(x), width, options.wrap).astype(np.intp)
        j = wrap_index(np.floor(y), height, options.wrap).astype(np.intp)
        picked: FloatArray = texels[j, i]
        return picked
    x0, y0 = np.floor(x - 0.5), np.floor(y - 0.5)
    fx, fy = (x - 0.5 - x0)[..., None], (y - 0.5 - y0)[..., None]
    i0, i1 = (wrap_index(x0 + k, width, options.wrap).astype(np.intp) for k in (0, 1))
    j0, j1 = (wrap_index(y0 + k, height, options.wrap).astype(np.intp) for k in (0, 1))
    bottom = _lerp(texels[j0, i0], texels[j0, i1], fx)
    top = _lerp(texels[j1, i0], texels[j1, i1], fx)
    return _lerp(bottom, top, fy)


def _lerp(a: FloatArray, b: FloatArray, t: FloatArray) -> FloatArray:
    result: FloatArray = a + t * (b - a)
    return result


def level_of_detail(options: TextureOptions) -> float:
    """The level the reference samples: `lod`, else 0. The reference has no
    screen-space derivatives: it reads a texture as magnified (derivatives 0,
    as a GPU does for a point), where a `bias` changes nothing. The linear and
    nearest filters have one level (E079 refuses a level with them)."""
    if options.filter != "trilinear" or options.lod is None:
        return 0.0
    return options.lod


def sample(texels: FloatArray, uv: FloatArray, options: TextureOptions, space: str) -> FloatArray:
    """`texture(file, uv, ...)` in float64: texels (H, W, 4) in [0, 1] as
    stored, `uv` (N, 2); the level of detail between two levels mixed
    linearly (trilinear), clamped to the chain. GL leaves non-finite
    coordinates undefined; here they read NaN."""
    finite: npt.NDArray[np.bool_] = np.asarray(np.isfinite(uv).all(axis=-1))
    safe = np.where(finite[..., None], uv, 0.0)
    linear = linear_texels(texels, space)
    level = level_of_detail(options)
    if level <= 0.0:
        result = sample_level(linear, safe, options)
    else:
        chain = mip_chain(linear)
        top = len(chain) - 1
        low = min(int(np.floor(level)), top)
        high = min(low + 1, top)
        t = min(level - low, 1.0) if low < top else 0.0
        result = _lerp(
            sample_level(chain[low], safe, options),
            sample_level(chain[high], safe, options),
            np.asarray(t),
        )
    out: FloatArray = np.where(finite[..., None], result, np.nan)
    return out
