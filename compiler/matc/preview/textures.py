"""Images for the preview (and the check that a texture is an image at all),
and their GL textures as the manifest's sampler entries say (`upload`).

Colour space: a texture's `color_space` is the manifest's. "as stored" (every
Blinn-Phong and unlit texture unless `space: "srgb"` is written): a texel of
128 is 0.502 in the shader, as in the origin editor; "srgb" (pbr's colour
textures by glTF's rule, or `space: "srgb"`): the image is uploaded as
SRGB8_ALPHA8, so the GPU decodes it before filtering and 128 reads 0.216. No
encoding on write: the preview shows the numbers the shader computes. Images
are flipped on load so that v = 0 is the bottom row (OpenGL's convention) and
an image reads upright on a mesh whose v grows upwards. A missing file with a
`default` is a 1x1 texture of it, as the manifest asks a host to bind.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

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


# GL enums moderngl has no names for (GL 4.x core's values).
GL_SRGB8_ALPHA8 = 0x8C43
GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T = 0x2802, 0x2803
GL_MIRRORED_REPEAT = 0x8370
SCRATCH_UNIT = 79  # GL 4.0's minimum of combined texture units is 80


@dataclass(frozen=True)
class SamplerState:
    """What the host sets for one texture binding (the manifest's sampler entry)."""

    space: str = "as stored"  # the manifest's color_space: "srgb" or "as stored"
    wrap: str = "repeat"
    filter: str = "trilinear"
    default: tuple[float, ...] | None = None

    @staticmethod
    def of(entry: dict[str, Any]) -> SamplerState:
        default = entry.get("default")
        return SamplerState(
            entry.get("color_space", "as stored"),
            entry.get("wrap", "repeat"),
            entry.get("filter", "trilinear"),
            tuple(default) if default is not None else None,
        )


def texels_for(path: str, state: SamplerState) -> npt.NDArray[np.uint8]:
    """The file's RGBA (row 0 = v = 0), or a 1x1 of the default where the
    file does not exist and the call gives one (8 bits, as any texel)."""
    if state.default is not None and not os.path.exists(path):
        return default_texel(state.default)
    return load(path).rgba


def default_texel(default: Sequence[float]) -> npt.NDArray[np.uint8]:
    """A default as one 8-bit RGBA texel (rounded, clamped to [0, 1])."""
    values = np.clip(np.asarray(default, dtype=np.float64), 0.0, 1.0)
    return np.rint(values * 255.0).astype(np.uint8).reshape(1, 1, 4)


def upload(
    ctx: Any, moderngl: Any, texels: npt.NDArray[Any], state: SamplerState, level_zero: bool = False
) -> Any:
    """A moderngl texture of `texels` (H, W, 4: 8-bit, or float in [0, 1] as
    stored) with the state's format, wrap and filter. sRGB 8-bit texels take
    SRGB8_ALPHA8 (the GPU decodes); sRGB float ones are decoded here (there
    is no float sRGB format), which is the same before filtering.
    `level_zero`: no mip chain even for trilinear (a test harness whose
    fragments have no meaningful derivatives)."""
    height, width = texels.shape[:2]
    srgb = state.space == "srgb"
    if texels.dtype == np.uint8:
        data = np.ascontiguousarray(texels).tobytes()
        fmt = {"internal_format": GL_SRGB8_ALPHA8} if srgb else {}
        texture = ctx.texture((width, height), 4, data, dtype="f1", **fmt)
    else:
        from matc.ir.texture import linear_texels

        floats = linear_texels(np.asarray(texels, dtype=np.float64), "srgb" if srgb else "linear")
        data = np.ascontiguousarray(floats, dtype=np.float32).tobytes()
        texture = ctx.texture((width, height), 4, data, dtype="f4")
    _filter(texture, moderngl, state.filter, level_zero)
    _wrap(texture, state.wrap)
    texture.anisotropy = 1.0
    return texture


def _filter(texture: Any, moderngl: Any, filter_: str, level_zero: bool) -> None:
    if filter_ == "nearest":
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    elif filter_ == "linear" or level_zero:
        texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
    else:
        texture.build_mipmaps()
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)


def _wrap(texture: Any, wrap: str) -> None:
    """repeat and clamp through moderngl; mirror (which moderngl does not name)
    through GL itself, on the texture bound for it."""
    texture.repeat_x = texture.repeat_y = wrap != "clamp"
    if wrap == "mirror":
        gl = _gl()
        for axis in (GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T):
            if hasattr(gl, "glTextureParameteri"):  # GL 4.5's: no unit is rebound
                gl.glTextureParameteri(texture.glo, axis, GL_MIRRORED_REPEAT)
            else:  # bound on the last unit GL 4 guarantees, which no material reaches
                texture.use(location=SCRATCH_UNIT)
                gl.glTexParameteri(GL_TEXTURE_2D, axis, GL_MIRRORED_REPEAT)


@lru_cache(maxsize=1)
def _gl() -> Any:
    """The GL library the context's functions are in (glvnd's, then the old one)."""
    import ctypes

    for name in ("libOpenGL.so.0", "libGL.so.1", "libGL.so"):
        try:
            return ctypes.CDLL(name)
        except OSError:
            continue
    raise TextureError("no GL library to set a mirrored wrap with")
