"""Value types and vec4 promotion.

A type is its width: 1 = float, 2 = vec2, 3 = vec3, 4 = vec4. Promotion widens a
value: a float splats to every component; a vec2 or vec3 is padded with 0, and
the fourth component (alpha) with 1. Narrowing is never implicit.
The numpy evaluator promotes through this module, and each backend spells the
same padding (pad_value) in its own syntax.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    FloatArray = npt.NDArray[np.float64]
else:
    # The types need no numpy: it is imported where values are computed, so a
    # module that only names the type (the checker, the passes) loads none.
    FloatArray = Any

TYPE_NAMES = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}
WIDTHS = {name: width for width, name in TYPE_NAMES.items()}

# The component letters: the node editor's R, G, B, A outputs, or x, y, z, w.
COMPONENT_SETS = ("rgba", "xyzw")


def type_name(width: int) -> str:
    return TYPE_NAMES[width]


def parse_swizzle(text: str) -> tuple[int, ...] | None:
    """Component indices of `.rgb`-style text, or None if it is not one set."""
    for letters in COMPONENT_SETS:
        if text and len(text) <= 4 and all(ch in letters for ch in text):
            return tuple(letters.index(ch) for ch in text)
    return None


def component_list(width: int) -> str:
    """The components a type offers, for messages: `.r .g` (or `.x .y`)."""
    rgba = " ".join("." + c for c in COMPONENT_SETS[0][:width])
    xyzw = " ".join("." + c for c in COMPONENT_SETS[1][:width])
    return f"{rgba} (or {xyzw})"


def pad_value(width_from: int, index: int) -> float:
    """The value promotion puts in component `index` of a narrower value."""
    return 1.0 if index == 3 else 0.0


def promote_array(value: FloatArray, to_width: int) -> FloatArray:
    """Promote an array whose last axis is the component axis."""
    import numpy as np

    width = value.shape[-1]
    if width == to_width:
        return value
    if width == 1:
        return value.repeat(to_width, axis=-1)  # (np.repeat wraps this, at twice the cost)
    pads = [np.full(value.shape[:-1] + (1,), pad_value(width, i)) for i in range(width, to_width)]
    return np.concatenate([value, *pads], axis=-1)


# numpy's finfo(float32).max and .tiny, exactly (tests/test_cold_start.py).
FLOAT32_MAX = float.fromhex("0x1.fffffep+127")
FLOAT32_MIN_NORMAL = float.fromhex("0x1p-126")


# Halfway between the largest float32 and 2**128: the least magnitude that rounds
# (to nearest, ties to even) to infinity.
_FLOAT32_OVERFLOW = 2.0**128 - 2.0**103


def fits_float32(value: float) -> bool:
    """Whether the value rounds to a finite 32-bit float (3.4028235e38 does).
    As numpy's float32 cast, without its cost (this runs for every literal)."""
    return abs(value) < _FLOAT32_OVERFLOW  # NaN compares False


def all_fit_float32(values: FloatArray) -> bool:
    """Whether every component rounds to a finite 32-bit float."""
    return all(abs(v) < _FLOAT32_OVERFLOW for v in values.reshape(-1).tolist())
