"""Images for the preview (and the check that a texture is an image at all).

Colour space: values are used as stored. A texel of 128 is 0.502 in the shader,
as in the origin editor: no sRGB decoding on read and no encoding on write, so
the preview shows exactly the numbers the shader computes. Images are flipped
on load so that v = 0 is the bottom row (OpenGL's convention) and an image
reads upright on a mesh whose v grows upwards.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt
from PIL import Image, UnidentifiedImageError


class TextureError(Exception):
    """An image that cannot be read; the message names the problem."""


@dataclass(frozen=True, eq=False)
class Texture:
    path: str
    rgba: npt.NDArray[np.uint8]  # (height, width, 4), row 0 = bottom (v = 0)

    @property
    def size(self) -> tuple[int, int]:
        return int(self.rgba.shape[1]), int(self.rgba.shape[0])

    def as_float(self) -> npt.NDArray[np.float64]:
        """Texel values in [0, 1], as a shader reads an 8-bit texture."""
        return self.rgba.astype(np.float64) / 255.0


@dataclass(frozen=True)
class ImageHeader:
    """What an image's header says: enough to describe it without decoding it."""

    width: int
    height: int
    mode: str  # Pillow's: "RGB", "RGBA", "L", "P", ...
    channels: int
    format: str | None  # "PNG", "JPEG", ...


_UNREADABLE = (UnidentifiedImageError, OSError, SyntaxError, ValueError)


def _problem(error: Exception) -> str:
    if isinstance(error, FileNotFoundError):
        return "the file does not exist"
    return f"not an image Pillow can read ({error})"


def probe(path: str) -> str | None:
    """Why `path` is not an image Pillow can read, or None: the header only."""
    try:
        with Image.open(path) as image:
            image.verify()
    except _UNREADABLE as error:
        return _problem(error)
    return None


def header(path: str) -> ImageHeader | str:
    """The size and mode of the image at `path`, or why it cannot be read. Pillow
    opens lazily: this reads the header and decodes no pixels."""
    try:
        with Image.open(path) as image:
            bands = len(image.getbands())
            return ImageHeader(image.width, image.height, image.mode, bands, image.format)
    except _UNREADABLE as error:
        return _problem(error)


def load(path: str) -> Texture:
    """The whole image, decoded; TextureError when it cannot be."""
    stamp = os.stat(path).st_mtime_ns if os.path.exists(path) else 0
    return _load(os.path.abspath(path), stamp)


@lru_cache(maxsize=64)
def _load(path: str, stamp: int) -> Texture:
    try:
        with Image.open(path) as image:
            rgba = np.asarray(image.convert("RGBA"), dtype=np.uint8)
    except FileNotFoundError as error:
        raise TextureError(f"texture file '{path}' does not exist") from error
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as error:
        raise TextureError(f"texture file '{path}' cannot be read: {error}") from error
    flipped = np.ascontiguousarray(rgba[::-1])
    flipped.setflags(write=False)
    return Texture(path, flipped)
