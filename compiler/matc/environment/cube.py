"""Cube maps in float64: GL's faces, texel directions and solid angles, a
seamless trilinear lookup and the box-filtered mip pyramid.

A face is indexed [row, column] = [t, s]: texel (j, i) sits at
s = (i + 0.5) / n, t = (j + 0.5) / n, rows from t = 0 (the first row a host
uploads). GL's table (the OpenGL 4.6 specification, 8.13 "Cube Map Texture
Selection"; WebGPU, Vulkan and D3D agree) maps a direction to the face of
its largest component ma and to sc, tc, s = (sc / |ma| + 1) / 2 and
t = (tc / |ma| + 1) / 2:

    face  ma   sc   tc        face  ma   sc   tc
    +X    +x   -z   -y        -X    -x   +z   -y
    +Y    +y   +x   +z        -Y    -y   +x   -z
    +Z    +z   +x   -y        -Z    -z   -x   -y
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from matc.ir.types import FloatArray

FACES = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")
# Per face: the direction at (sc, tc) is MAJOR + sc SC_AXIS + tc TC_AXIS.
_MAJOR = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
_SC_AXIS = np.array([[0, 0, -1], [0, 0, 1], [1, 0, 0], [1, 0, 0], [1, 0, 0], [-1, 0, 0]], float)
_TC_AXIS = np.array([[0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, -1, 0], [0, -1, 0]], float)


def face_directions(face: int | FloatArray, sc: FloatArray, tc: FloatArray) -> FloatArray:
    """Unit directions (..., 3) at face coordinates sc, tc in [-1, 1] (or past
    them: the face's plane extended)."""
    f = np.asarray(face, dtype=np.intp)
    d = _MAJOR[f] + sc[..., None] * _SC_AXIS[f] + tc[..., None] * _TC_AXIS[f]
    result: FloatArray = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return result


def texel_directions(size: int) -> FloatArray:
    """(6, size, size, 3): each texel centre's unit direction."""
    centres = (np.arange(size, dtype=np.float64) + 0.5) / size * 2.0 - 1.0
    tc, sc = np.meshgrid(centres, centres, indexing="ij")
    return np.stack([face_directions(f, sc, tc) for f in range(6)])


def texel_solid_angles(size: int) -> FloatArray:
    """(size, size): each texel's solid angle (the same on every face); they
    add up to 4 pi over the six faces."""
    edges = np.arange(size + 1, dtype=np.float64) / size * 2.0 - 1.0

    def area(x: FloatArray, y: FloatArray) -> FloatArray:
        result: FloatArray = np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))
        return result

    y, x = np.meshgrid(edges, edges, indexing="ij")
    a = area(x, y)
    result: FloatArray = a[1:, 1:] - a[:-1, 1:] - a[1:, :-1] + a[:-1, :-1]
    return result


def direction_faces(directions: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(face, s, t) of directions (n, 3): face indices and s, t in [0, 1]. Ties
    between components go to x, then y (GL leaves them open)."""
    a = np.abs(directions)
    axis = np.where(
        (a[:, 0] >= a[:, 1]) & (a[:, 0] >= a[:, 2]), 0, np.where(a[:, 1] >= a[:, 2], 1, 2)
    )
    rows = np.arange(directions.shape[0])
    major = directions[rows, axis]
    face = 2 * axis + (major < 0.0)
    ma = np.where(np.abs(major) > 0.0, np.abs(major), 1.0)
    sc = np.einsum("ij,ij->i", directions, _SC_AXIS[face]) / ma
    tc = np.einsum("ij,ij->i", directions, _TC_AXIS[face]) / ma
    return face, np.clip((sc + 1.0) * 0.5, 0.0, 1.0), np.clip((tc + 1.0) * 0.5, 0.0, 1.0)


def pad(level: FloatArray) -> FloatArray:
    """The level (6, n, n, 3) with a one-texel border (6, n + 2, n + 2, 3): each
    border texel is the texel of the neighbouring face its centre falls on (the
    face's plane extended one texel, carried onto the cube), so a bilinear
    lookup near an edge blends across it, as a GPU's seamless cube filtering
    does. A corner's border texel is the one its diagonal falls on."""
    n = level.shape[1]
    index = np.arange(-1, n + 1)
    j, i = np.meshgrid(index, index, indexing="ij")
    sc, tc = (i + 0.5) / n * 2.0 - 1.0, (j + 0.5) / n * 2.0 - 1.0
    out = np.empty((6, n + 2, n + 2, 3), dtype=np.float64)
    for f in range(6):
        face, s, t = direction_faces(face_directions(f, sc, tc).reshape(-1, 3))
        ii = np.minimum((s * n).astype(np.intp), n - 1)
        jj = np.minimum((t * n).astype(np.intp), n - 1)
        out[f] = level[face, jj, ii].reshape(n + 2, n + 2, 3)
    out[:, 1:-1, 1:-1] = level  # the face itself, exactly
    return out


def bilinear_padded(padded: FloatArray, directions: FloatArray) -> FloatArray:
    """Seamless bilinear lookup (n, 3) in one padded level (pad's result)."""
    return bilinear_at(padded, *direction_faces(directions))


def bilinear_at(padded: FloatArray, face: FloatArray, s: FloatArray, t: FloatArray) -> FloatArray:
    """bilinear_padded at directions already turned into (face, s, t), which
    every level shares (trilinear finds them once for its two levels)."""
    size = padded.shape[1]
    n = size - 2
    x, y = s * n + 0.5, t * n + 0.5  # in the padded face's texel coordinates
    i0 = np.minimum(np.floor(x).astype(np.intp), size - 2)
    j0 = np.minimum(np.floor(y).astype(np.intp), size - 2)
    fx, fy = (x - i0)[:, None], (y - j0)[:, None]
    flat = padded.reshape(-1, 3)
    corner = (face * size + j0) * size + i0
    top = flat[corner] * (1.0 - fx) + flat[corner + 1] * fx
    bottom = flat[corner + size] * (1.0 - fx) + flat[corner + size + 1] * fx
    result: FloatArray = top * (1.0 - fy) + bottom * fy
    return result


def bilinear(level: FloatArray, directions: FloatArray) -> FloatArray:
    """Seamless bilinear lookup (n, 3) in one level (6, s, s, 3)."""
    return bilinear_padded(pad(np.asarray(level, dtype=np.float64)), directions)


def trilinear(
    levels: Sequence[npt.NDArray[Any]], directions: FloatArray, lod: FloatArray
) -> FloatArray:
    """Seamless trilinear lookup (n, 3): bilinear in the two levels around each
    direction's lod (n,) (clamped to the chain), then linear between them."""
    return trilinear_padded(
        [pad(np.asarray(level, np.float64)) for level in levels], directions, lod
    )


def trilinear_padded(
    padded: Sequence[FloatArray], directions: FloatArray, lod: FloatArray
) -> FloatArray:
    """trilinear on levels already padded (the prefilter pads its pyramid once)."""
    last = len(padded) - 1
    lod = np.clip(np.broadcast_to(np.asarray(lod, dtype=np.float64), directions.shape[:1]), 0, last)
    low = np.minimum(np.floor(lod).astype(np.intp), max(last - 1, 0))
    frac = (lod - low)[:, None]
    face, s, t = direction_faces(directions)
    result = np.zeros(directions.shape, dtype=np.float64)
    for level in np.unique(low):
        at = low == level
        where = face[at], s[at], t[at]
        lower = bilinear_at(padded[level], *where)
        if last == 0:
            result[at] = lower
            continue
        upper = bilinear_at(padded[level + 1], *where)
        result[at] = lower + (upper - lower) * frac[at]
    return result


def downsample(level: FloatArray) -> FloatArray:
    """The next mip (6, s/2, s/2, 3): each texel the solid-angle-weighted mean
    of its four."""
    n = level.shape[1]
    w = texel_solid_angles(n)[None, :, :, None]
    weighted = (level * w).reshape(6, n // 2, 2, n // 2, 2, 3).sum(axis=(2, 4))
    total = w.reshape(1, n // 2, 2, n // 2, 2, 1).sum(axis=(2, 4))
    result: FloatArray = weighted / total
    return result


def pyramid(base: FloatArray) -> list[FloatArray]:
    """base and its mips down to 1x1 per face."""
    chain = [base]
    while chain[-1].shape[1] > 1:
        chain.append(downsample(chain[-1]))
    return chain
