"""Generated vertex frames for user meshes: normals where a file has none,
MikkTSpace-compatible tangents where it has texture coordinates.

Both work on an indexed triangle list and return a new one: a vertex whose
corners want different normals (a crease) or tangents (mirrored uvs) is split,
so the result stays an indexed mesh that a vertex buffer can hold.

Normals (`generate_normals`): each corner's normal is the sum of the unit face
normals around its position (positions within `WELD` of the mesh's size of
each other are one, so a uv seam does not crease), each weighted by the face's angle at that
corner, over the faces within `CREASE_DEGREES` of the corner's own face: a
cube's edges stay sharp, a sphere tessellated finer than that is smooth.

Tangents (`generate_tangents`), MikkTSpace's construction (Morten Mikkelsen's
reference implementation, which glTF names the default): per triangle the
direction of dP/du from its uv derivatives, and whether its uvs keep their
orientation (the signed uv area's sign); per corner that direction projected
onto the tangent plane of the corner's normal, weighted by the corner's angle
in that plane; summed over the corners that share position, normal, uv and
orientation; normalised. `w` is +1 where the uvs keep their orientation and -1
where they are mirrored, so `bitangent = cross(normal, tangent.xyz) * w`.
Where a vertex has no usable uv derivative (every triangle around it has
zero uv area) its tangent is some unit vector perpendicular to the normal.
Unlike the reference, corners that share a vertex but no edge are not told
apart, and a degenerate triangle takes nothing from its neighbours.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

CREASE_DEGREES = 60.0
# Corner pairs examined per position group for the crease test; beyond this
# (a fan of thousands of triangles at one point) every face around is summed.
PAIR_BUDGET = 20_000_000
_TINY = 1e-20
WELD = 1e-6  # of the mesh's largest extent: positions closer than that are one


@dataclass(frozen=True, eq=False)
class Split:
    """A re-indexed mesh: vertex i of the result is vertex `source[i]` of the
    input, carrying `values[i]` (normals (n, 3) or tangents (n, 4))."""

    source: I64  # (n,)
    values: F64
    indices: I64  # (M, 3) into the result's vertices


def _dot(a: F64, b: F64) -> F64:
    """Row by row dot products, (n, k) x (n, k) -> (n,)."""
    out: F64 = np.einsum("...i,...i->...", a, b)
    return out


def _unit(v: F64) -> tuple[F64, npt.NDArray[np.bool_]]:
    length = np.sqrt(_dot(v, v))[..., None]
    ok = length[..., 0] > _TINY
    return v / np.where(length > _TINY, length, 1.0), ok


def _corner_angles(corners: F64, normals: F64 | None = None) -> F64:
    """Each corner's angle, (3M,), between its two edges, from (M, 3, 3) points;
    with per-corner `normals` (M, 3, 3), between the edges projected onto the
    tangent plane of the corner's own normal (MikkTSpace's weight)."""
    a, b = np.roll(corners, -1, axis=1) - corners, np.roll(corners, 1, axis=1) - corners
    if normals is not None:
        a, b = a - normals * _dot(normals, a)[..., None], b - normals * _dot(normals, b)[..., None]
    # the angle without normalising either edge: atan2(|a x b|, a . b)
    across = np.cross(a, b)
    angles: F64 = np.arctan2(np.sqrt(_dot(across, across)), _dot(a, b)).reshape(-1)
    return angles


def _welded(positions: F64) -> npt.NDArray[np.int64]:
    """Positions on a grid of WELD times the mesh's size, from its least corner
    (so the numbers stay within 1 / WELD): equal rows, one point."""
    if not positions.size:
        return np.zeros(positions.shape, dtype=np.int64)
    low = positions.min(axis=0)
    extent = float(np.max(positions.max(axis=0) - low))
    if extent == 0.0:  # every vertex at one point
        return np.zeros(positions.shape, dtype=np.int64)
    grid: npt.NDArray[np.int64] = np.round((positions - low) / (extent * WELD)).astype(np.int64)
    return grid


def _groups(keys: npt.NDArray[np.generic]) -> I64:
    """A group number per row of `keys` (n, k): equal rows, equal numbers. One
    column at a time, each folded into the numbering so far (1-D sorts, far
    quicker than sorting the rows as bytes)."""
    label = np.zeros(keys.shape[0], dtype=np.int64)
    for column in np.asarray(keys).T:
        _, values = np.unique(column, return_inverse=True)
        combined = label * (int(values.max(initial=0)) + 1) + values.reshape(-1)
        _, label = np.unique(combined, return_inverse=True)
        label = label.reshape(-1).astype(np.int64)
    return label


def _resplit(corner_vertex: I64, corner_class: I64, values: F64) -> Split:
    """One result vertex per distinct (input vertex, class) of the corners;
    `values` are per corner and equal within such a pair."""
    key = corner_vertex * (int(corner_class.max(initial=0)) + 1) + corner_class
    unique, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    del unique
    return Split(corner_vertex[first], values[first], inverse.reshape(-1, 3).astype(np.int64))


def _pairs(group: I64) -> tuple[I64, I64] | None:
    """Every (corner, corner) pair within each group, or None past PAIR_BUDGET."""
    order = np.argsort(group, kind="stable")
    sizes = np.bincount(group)
    if int(np.sum(sizes.astype(np.int64) ** 2)) > PAIR_BUDGET:
        return None
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    size_of = sizes[group[order]]
    start_of = starts[group[order]]
    a = np.repeat(order, size_of)
    offsets = np.arange(a.size) - np.repeat(np.cumsum(size_of) - size_of, size_of)
    b = order[np.repeat(start_of, size_of) + offsets]
    return a, b


def _accumulate(target: I64, vectors: F64, count: int) -> F64:
    """Sum of `vectors` per target index, (count, k): bincount per component,
    in input order, so equal contributions give bitwise equal sums."""
    return np.stack(
        [
            np.bincount(target, weights=vectors[:, k], minlength=count)
            for k in range(vectors.shape[1])
        ],
        axis=-1,
    )


def generate_normals(positions: F64, indices: I64, crease_degrees: float = CREASE_DEGREES) -> Split:
    """Per-vertex normals for a mesh that has none (see the module docstring)."""
    tris = indices.reshape(-1, 3)
    corners = positions[tris]
    face, face_ok = _unit(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
    face = np.where(face_ok[:, None], face, 0.0)
    weight = _corner_angles(corners) * np.repeat(face_ok, 3)
    corner_vertex = tris.reshape(-1).astype(np.int64)
    group = _groups(_welded(positions))[corner_vertex]
    corner_face = np.repeat(face, 3, axis=0)
    contribution = corner_face * weight[:, None]
    whole = _accumulate(group, contribution, int(group.max(initial=-1)) + 1)
    summed = whole[group]
    # A position whose faces all lie within half the crease angle of their mean
    # has every pair within the crease: the whole sum is each corner's (most of
    # a smooth mesh). Only the others are summed pair by pair.
    mean, _ = _unit(whole)
    near = _dot(corner_face, mean[group]) >= math.cos(math.radians(crease_degrees / 2))
    smooth = np.ones(whole.shape[0], dtype=bool)
    smooth[group[~(near | ~np.repeat(face_ok, 3))]] = False
    creased = np.flatnonzero(~smooth[group])
    cos_crease = math.cos(math.radians(crease_degrees))
    summed[creased] = _creased_sums(
        group[creased], corner_face[creased], contribution[creased], cos_crease
    )
    normal, ok = _unit(summed)
    if not ok.all():  # a corner of a degenerate face: its position's whole sum, else +z
        fallback, whole_ok = _unit(whole[group])
        fallback = np.where(whole_ok[:, None], fallback, (0.0, 0.0, 1.0))
        normal = np.where(ok[:, None], normal, fallback)
    classes = np.zeros(corner_vertex.size, dtype=np.int64)  # a smooth position: one normal
    classes[creased] = 1 + _groups(normal[creased])
    return _resplit(corner_vertex, classes, normal)


def _creased_sums(group: I64, face: F64, contribution: F64, cos_crease: float) -> F64:
    """Each corner's sum over the corners of its position whose faces are within
    the crease of its own (every face around, past PAIR_BUDGET)."""
    _, group = np.unique(group, return_inverse=True)
    pairs = _pairs(group.reshape(-1))
    if pairs is None:
        return _accumulate(group, contribution, int(group.max(initial=-1)) + 1)[group]
    a, b = pairs
    close = _dot(face[a], face[b]) >= cos_crease
    return _accumulate(a[close], contribution[b[close]], group.size)


def perpendicular(normal: F64) -> F64:
    """A unit vector perpendicular to each unit normal (Duff et al.'s branchless
    orthonormal basis: continuous except where the normal crosses z = 0's sign)."""
    x, y, z = normal[..., 0], normal[..., 1], normal[..., 2]
    sign = np.where(z >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    return np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=-1)


def generate_tangents(positions: F64, normals: F64, texcoords: F64, indices: I64) -> Split:
    """Per-vertex tangents (xyz, w) from the uvs (see the module docstring)."""
    tris = indices.reshape(-1, 3)
    corner_vertex = tris.reshape(-1).astype(np.int64)
    p, uv = positions[tris], texcoords[tris]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    t21, t31 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    area = t21[:, 0] * t31[:, 1] - t21[:, 1] * t31[:, 0]
    keeps = area >= 0.0  # a degenerate triangle counts as keeping: it adds nothing
    direction = t31[:, 1:2] * d1 - t21[:, 1:2] * d2  # dP/du times the signed area
    direction, ok = _unit(direction * np.where(keeps, 1.0, -1.0)[:, None])
    usable = ok & (np.abs(area) > _TINY)
    n = normals[corner_vertex]
    corner_direction = np.repeat(np.where(usable[:, None], direction, 0.0), 3, axis=0)
    projected, _ = _unit(corner_direction - n * _dot(n, corner_direction)[:, None])
    weight = _corner_angles(p, n.reshape(-1, 3, 3))
    orient = np.repeat(keeps, 3).astype(np.int64)
    same = (_welded(positions), normals.astype(np.float32), texcoords.astype(np.float32))
    vertex_group = _groups(np.concatenate([k.astype(np.float64) for k in same], axis=1))
    group = vertex_group[corner_vertex] * 2 + orient
    count = int(group.max(initial=-1)) + 1
    summed = _accumulate(group, projected * weight[:, None], count)[group]
    summed = summed - n * _dot(n, summed)[:, None]
    tangent, found = _unit(summed)
    if not found.all():  # no usable uv derivative around the vertex
        tangent[~found] = perpendicular(n[~found])
    values = np.concatenate([tangent, np.where(orient == 1, 1.0, -1.0)[:, None]], axis=1)
    return _resplit(corner_vertex, orient, values)
