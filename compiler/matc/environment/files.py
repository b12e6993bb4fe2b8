"""A user's environment file: an equirectangular Radiance `.hdr` (RGBE) or
OpenEXR `.exr`, linear RGB, read by maintained libraries (imagecodecs' RGBE
codec for .hdr, the OpenEXR project's own bindings for .exr), each imported
only when such a file is read.

The mapping (environment space, +Y up): the image's top row looks up (+Y),
its bottom row down; column u in [0, 1) looks along
    (sin phi, 0, -cos phi) x sin theta + (0, cos theta, 0),
    phi = 2 pi (u - 0.5), theta = pi v,
so the centre column looks along -Z (ahead of a camera at rest) and u grows
towards +X. Texel (i, j) covers u in [i / w, (i + 1) / w), v likewise; the
lookup is bilinear between texel centres, wrapping in u, clamped in v.
"""

from __future__ import annotations

import importlib
import math
from pathlib import Path

import numpy as np

from matc.environment import EnvironmentError
from matc.ir.types import FloatArray

READERS = {".hdr": "Radiance RGBE", ".exr": "OpenEXR"}


def read(path: Path, data: bytes, shown: str | None = None) -> FloatArray:
    """The image (h, w, 3) float64 of the file at `path` whose bytes are `data`,
    checked: E073 where it cannot be decoded, E074 where it is not 2:1, E075
    where a texel is NaN, infinite or negative. Messages name it `shown`."""
    name = shown if shown is not None else str(path)
    suffix = path.suffix.lower()
    if suffix not in READERS:
        raise EnvironmentError("E073", f"{name}: not a .hdr or .exr file")
    try:
        image = _decode_hdr(data) if suffix == ".hdr" else _decode_exr(path, name)
    except EnvironmentError:
        raise
    except Exception as error:  # the libraries raise their own types for bad data
        raise EnvironmentError(
            "E073", f"{name}: not a readable {READERS[suffix]} image ({error})"
        ) from None
    return check(name, image)


def _decode_hdr(data: bytes) -> FloatArray:
    import imagecodecs

    image = np.asarray(imagecodecs.rgbe_decode(data), dtype=np.float64)
    return image


def _decode_exr(path: Path, name: str) -> FloatArray:
    # OpenEXR ships no type information: imported as a module of Any
    exr_module = importlib.import_module("OpenEXR")
    with exr_module.File(str(path)) as exr:
        channels = exr.channels()
        for name in ("RGB", "RGBA"):
            if name in channels:
                return np.asarray(channels[name].pixels, dtype=np.float64)[..., :3]
        if "Y" in channels:  # luminance only: grey
            grey = np.asarray(channels["Y"].pixels, dtype=np.float64)
            return np.repeat(grey[..., None], 3, axis=-1)
    raise EnvironmentError("E073", f"{name}: an OpenEXR image without R, G and B channels")


def check(name: str, image: FloatArray) -> FloatArray:
    if image.ndim != 3 or image.shape[2] != 3:
        raise EnvironmentError("E073", f"{name}: not an RGB image (shape {image.shape})")
    height, width = image.shape[:2]
    if height < 1 or width != 2 * height:
        raise EnvironmentError(
            "E074",
            f"{name}: {width}x{height} is not an equirectangular image"
            " (width must be twice the height)",
        )
    bad = ~np.isfinite(image) | (image < 0.0)
    if bad.any():
        row, column, _ = (int(i) for i in np.argwhere(bad)[0])
        value = float(image[row, column][bad[row, column]][0])
        raise EnvironmentError(
            "E075",
            f"{name}: {int(bad.any(axis=-1).sum())} texel(s) are NaN, infinite or"
            f" negative (the first at column {column}, row {row}: {value})",
        )
    return image


def directions_to_uv(directions: FloatArray) -> tuple[FloatArray, FloatArray]:
    x, y, z = directions[:, 0], directions[:, 1], directions[:, 2]
    u = 0.5 + np.arctan2(x, -z) / (2.0 * math.pi)
    v = np.arccos(np.clip(y, -1.0, 1.0)) / math.pi
    return u, v


def lookup(image: FloatArray, directions: FloatArray) -> FloatArray:
    """Bilinear radiance (n, 3) at unit directions (n, 3)."""
    height, width = image.shape[:2]
    u, v = directions_to_uv(directions)
    x = u * width - 0.5
    y = np.clip(v * height - 0.5, 0.0, height - 1.0)
    x0, y0 = np.floor(x), np.minimum(np.floor(y), max(height - 2, 0))
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    i0 = x0.astype(np.intp) % width
    i1 = (i0 + 1) % width
    j0 = y0.astype(np.intp)
    j1 = np.minimum(j0 + 1, height - 1)
    top = image[j0, i0] + (image[j0, i1] - image[j0, i0]) * fx
    bottom = image[j1, i0] + (image[j1, i1] - image[j1, i0]) * fx
    result: FloatArray = top + (bottom - top) * fy
    return result
