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
import numpy.typing as npt

from matc.environment import EnvironmentError
from matc.ir.types import FloatArray

READERS = {".hdr": "Radiance RGBE", ".exr": "OpenEXR"}
Image = npt.NDArray[np.float32]


def read(path: Path, data: bytes, shown: str | None = None) -> Image:
    """The image (h, w, 3) of the file at `path` whose bytes are `data` (float32:
    the decoded values exactly, half the memory of float64; lookups compute in
    float64),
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


def _decode_hdr(data: bytes) -> Image:
    import imagecodecs

    image: Image = np.asarray(imagecodecs.rgbe_decode(data), dtype=np.float32)
    return image


def _decode_exr(path: Path, name: str) -> Image:
    # OpenEXR ships no type information: imported as a module of Any
    exr_module = importlib.import_module("OpenEXR")
    with exr_module.File(str(path)) as exr:
        channels = exr.channels()
        for name in ("RGB", "RGBA"):
            if name in channels:
                return np.asarray(channels[name].pixels, dtype=np.float32)[..., :3]
        if "Y" in channels:  # luminance only: grey
            grey = np.asarray(channels["Y"].pixels, dtype=np.float32)
            return np.repeat(grey[..., None], 3, axis=-1)
    raise EnvironmentError("E073", f"{name}: an OpenEXR image without R, G and B channels")


def check(name: str, image: Image) -> Image:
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


def lookup(image: Image | FloatArray, directions: FloatArray) -> FloatArray:
    """Bilinear radiance (n, 3) float64 at unit directions (n, 3)."""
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
    a, b = image[j0, i0].astype(np.float64), image[j0, i1].astype(np.float64)
    c, d = image[j1, i0].astype(np.float64), image[j1, i1].astype(np.float64)
    top, bottom = a + (b - a) * fx, c + (d - c) * fx
    result: FloatArray = top + (bottom - top) * fy
    return result


def halve(image: Image) -> Image:
    """The image at half the resolution (h and w even): each texel the mean
    of its 2 x 2, the two rows weighted by their solid angles, so a small bright
    source keeps its energy (sampling a large image at a few points per cube
    texel could miss a sun of a few texels)."""
    height, width = image.shape[:2]
    edges = np.cos(np.arange(height + 1) * (math.pi / height))
    rows = (edges[:-1] - edges[1:]).reshape(height // 2, 2, 1, 1, 1)
    pairs = image.astype(np.float64).reshape(height // 2, 2, width // 2, 2, 3)
    weighted = (pairs * rows).sum(axis=(1, 3))
    total = 2.0 * rows.sum(axis=1)[:, :, :, 0]
    result: Image = (weighted / total).astype(np.float32)
    return result


def reduced(image: Image, width: int) -> Image:
    """Halved until it is at most `width` texels wide (or cannot halve)."""
    while image.shape[1] > width and image.shape[0] % 2 == 0 and image.shape[0] > 1:
        image = halve(image)
    return image
