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


def _fetch(level: FloatArray, face: FloatArray, i: FloatArray, j: FloatArray) -> FloatArray:
    """Texels (n, 3) at integer (i, j) of `face`, which may lie one texel past
    the face's edge: such a texel centre is carried onto the face it falls on
    (the seamless rule)."""
    n = level.shape[1]
    outside = (i < 0) | (i >= n) | (j < 0) | (j >= n)
    if outside.any():
        sc = (i[outside] + 0.5) / n * 2.0 - 1.0
        tc = (j[outside] + 0.5) / n * 2.0 - 1.0
        f2, s2, t2 = direction_faces(face_directions(face[outside], sc, tc))
        face, i, j = face.copy(), i.copy(), j.copy()
        face[outside] = f2
        i[outside] = np.minimum((s2 * n).astype(np.intp), n - 1)
        j[outside] = np.minimum((t2 * n).astype(np.intp), n - 1)
    result: FloatArray = level[face, j, i]
    return result


def bilinear(level: FloatArray, directions: FloatArray) -> FloatArray:
    """Seamless bilinear lookup (n, 3) in one level (6, s, s, 3)."""
    n = level.shape[1]
    face, s, t = direction_faces(directions)
    x, y = s * n - 0.5, t * n - 0.5
    i0, j0 = np.floor(x).astype(np.intp), np.floor(y).astype(np.intp)
    fx, fy = (x - i0)[:, None], (y - j0)[:, None]
    top = _fetch(level, face, i0, j0) * (1.0 - fx) + _fetch(level, face, i0 + 1, j0) * fx
    bottom = _fetch(level, face, i0, j0 + 1) * (1.0 - fx) + _fetch(level, face, i0 + 1, j0 + 1) * fx
    result: FloatArray = top * (1.0 - fy) + bottom * fy
    return result


def trilinear(
    levels: Sequence[npt.NDArray[Any]], directions: FloatArray, lod: FloatArray
) -> FloatArray:
    """Seamless trilinear lookup (n, 3): bilinear in the two levels around each
    direction's lod (n,) (clamped to the chain), then linear between them."""
    last = len(levels) - 1
    lod = np.clip(np.broadcast_to(np.asarray(lod, dtype=np.float64), directions.shape[:1]), 0, last)
    low = np.minimum(np.floor(lod).astype(np.intp), max(last - 1, 0))
    frac = (lod - low)[:, None]
    result = np.zeros(directions.shape, dtype=np.float64)
    for level in np.unique(low):
        at = low == level
        lower = bilinear(np.asarray(levels[level], np.float64), directions[at])
        if last == 0:
            result[at] = lower
            continue
        upper = bilinear(np.asarray(levels[level + 1], np.float64), directions[at])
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
