"""The pbr output stage in float64: tone mapping, then the output encoding.

The one place of the stage's constants (the ACES fit's matrices and rational
curve, Khronos PBR Neutral's parameters, the sRGB curve's breakpoints): every
backend's lighting.py spells them from here, and `output_stage` is the stage
the shaders compute. docs/language.md, "The output stage", says what each does.

    lit (linear, >= 0) -> sanitise (NaN: 0, into [0, MAX_INPUT]) -> tone map
    -> saturate -> encode (sRGB's piecewise curve)
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Matrix = tuple[tuple[float, float, float], ...]  # row-major: out = M @ rgb

# An input above the largest half float counts as it: every curve is flat there
# (ACES's curve within 1e-5 of its limit, Neutral within 1e-6 of 1), and the
# fit's x * (x + a) stays finite in 32 bits, where 1e20 would make inf / inf.
MAX_INPUT = 65504.0

# Stephen Hill's fit of ACES (the RRT and sRGB ODT), as glTF-Sample-Viewer's
# toneMapACES_Hill uses it (without its exposure boost): sRGB -> AP1 (with the
# RRT's saturation), the rational curve, then back (with the ODT's saturation).
ACES_INPUT: Matrix = (
    (0.59719, 0.35458, 0.04823),
    (0.07600, 0.90834, 0.01566),
    (0.02840, 0.13383, 0.83777),
)
ACES_OUTPUT: Matrix = (
    (1.60475, -0.53108, -0.07367),
    (-0.10208, 1.10813, -0.00605),
    (-0.00327, -0.07276, 1.07602),
)
# (x * (x + A) - B) / (x * (C * x + D) + E); the denominator is >= 0.19 for every x
ACES_CURVE = (0.0245786, 0.000090537, 0.983729, 0.4329510, 0.238081)

# Khronos PBR Neutral (its published formula): below the start of compression
# (0.8 minus the offset's 0.04) colours pass, less a small offset in the darks.
NEUTRAL_START = 0.8 - 0.04
NEUTRAL_DESATURATION = 0.15
NEUTRAL_OFFSET = 0.04  # subtracted where the darkest component is >= NEUTRAL_DARK
NEUTRAL_DARK = 0.08  # below it the offset is x - 6.25 x^2 (continuous at 0.08)

# sRGB's encoding (IEC 61966-2-1): 12.92 x up to the breakpoint, 1.055 x^(1/2.4) - 0.055 above
SRGB_BREAK = 0.0031308
SRGB_SLOPE = 12.92
SRGB_SCALE = 1.055
SRGB_OFFSET = 0.055
SRGB_EXPONENT = 1.0 / 2.4


def sanitise(rgb: FloatArray) -> FloatArray:
    """The stage's input: NaN as 0, clamped into [0, MAX_INPUT]."""
    clean: FloatArray = np.clip(np.nan_to_num(rgb, nan=0.0), 0.0, MAX_INPUT)
    return clean


def _apply(matrix: Matrix, rgb: FloatArray) -> FloatArray:
    out: FloatArray = rgb @ np.array(matrix).T
    return out


def aces(rgb: FloatArray) -> FloatArray:
    """Hill's ACES fit of sanitised (N, 3) colours, clamped to [0, 1]."""
    a, b, c, d, e = ACES_CURVE
    x = _apply(ACES_INPUT, rgb)
    fitted = (x * (x + a) - b) / (x * (c * x + d) + e)
    out: FloatArray = np.clip(_apply(ACES_OUTPUT, fitted), 0.0, 1.0)
    return out


def neutral(rgb: FloatArray) -> FloatArray:
    """Khronos PBR Neutral of sanitised (N, 3) colours."""
    x = rgb.min(axis=-1, keepdims=True)
    offset = np.where(x < NEUTRAL_DARK, x - 6.25 * x * x, NEUTRAL_OFFSET)
    color = rgb - offset
    peak = color.max(axis=-1, keepdims=True)
    d = 1.0 - NEUTRAL_START
    compress = peak >= NEUTRAL_START
    safe_peak = np.where(compress, peak, 1.0)
    new_peak = 1.0 - d * d / (safe_peak + d - NEUTRAL_START)
    scaled = color * (new_peak / safe_peak)
    g = 1.0 - 1.0 / (NEUTRAL_DESATURATION * (safe_peak - new_peak) + 1.0)
    compressed = scaled * (1.0 - g) + new_peak * g
    out: FloatArray = np.where(compress, compressed, color)
    return out


def encode_srgb(rgb: FloatArray) -> FloatArray:
    """sRGB's piecewise curve of colours in [0, 1]."""
    high = SRGB_SCALE * np.power(np.maximum(rgb, SRGB_BREAK), SRGB_EXPONENT) - SRGB_OFFSET
    out: FloatArray = np.where(rgb <= SRGB_BREAK, SRGB_SLOPE * rgb, high)
    return out


TONEMAPS = {"aces": aces, "neutral": neutral}
ENCODINGS = {"srgb": encode_srgb}


def output_stage(rgb: FloatArray, tonemap: str | None, encoding: str | None) -> FloatArray:
    """The stage on lit (N, 3) colours: in [0, 1] and finite, whatever comes in."""
    if tonemap is None and encoding is None:
        return rgb  # as stored: the final saturate alone, as before the stage
    color = sanitise(rgb)
    if tonemap is not None:
        color = TONEMAPS[tonemap](color)
    color = np.clip(color, 0.0, 1.0)
    return ENCODINGS[encoding](color) if encoding is not None else color
