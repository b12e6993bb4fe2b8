"""Preview meshes: sphere, cube, cylinder, plane and the Utah teapot, as plain numpy arrays.

Conventions (every mesh follows all of them; ``tests/test_meshes.py`` checks each one):

* Right-handed, **Y up**. Every mesh is centred at the origin and lies inside the unit sphere
  (``|position| <= 1``), so one camera framing the unit sphere frames them all.
* Triangles are **counter-clockwise when seen from outside**: ``cross(p1 - p0, p2 - p0)`` points
  the same way as the vertex normals (OpenGL's default front face, ``GL_CCW``).
* Normals are unit length and point out of the surface.
* Texture coordinates lie in ``[0, 1]``, with OpenGL's orientation: ``(0, 0)`` is the bottom-left
  of the image, ``u`` grows to the right and ``v`` grows *upwards* (on a surface seen from outside
  with its "up" at the top).
* ``tangents`` are ``(x, y, z, w)``: ``xyz`` is a unit vector orthogonal to the normal pointing
  along increasing ``u``; ``w`` is ``+1`` or ``-1`` such that
  ``bitangent = cross(normal, tangent.xyz) * w`` points along increasing ``v`` (the MikkTSpace /
  glTF convention). Every mesh here is parameterised so that ``w = +1`` everywhere, but consumers
  must not rely on that.
* ``indices`` are ``(M, 3)`` ``uint32`` triangles into the vertex arrays. No triangle has zero
  area, and every vertex is used except in the teapot, which keeps a full grid per patch: at
  each of its 8 collapsed patch rows (lid apex, bottom centre) one of the coincident vertices is
  not referenced.

Vertices are duplicated wherever an attribute is discontinuous: along UV seams (the sphere's and
cylinder's ``u = 0 / 1`` meridian), along hard edges (cube edges, cylinder rims) and between the
teapot's Bezier patches, which are not welded.

``Mesh`` arrays are made read-only, since ``get_mesh`` hands the same cached object to every
caller.

A user's mesh file (``get_mesh("model.glb")``, read by ``matc.preview.mesh_files``) follows
the framing, winding-as-written and normal/tangent conventions but not the UV range, and may
lack texture coordinates: ``Mesh.attributes`` (``matc.ir.scene.MESH_ATTRIBUTES`` keys) says
what a mesh really provides; every built-in mesh provides ``DEFAULT_MESH``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from matc.ir.scene import DEFAULT_MESH

from . import teapot_data

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
U32 = npt.NDArray[np.uint32]
I64 = npt.NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class Mesh:
    """An indexed triangle mesh (see the module docstring for the conventions)."""

    name: str
    positions: F32  # (N, 3)
    normals: F32  # (N, 3), unit
    texcoords: F32  # (N, 2), in [0, 1]
    tangents: F32  # (N, 4), xyz unit and orthogonal to the normal, w = +-1
    indices: U32  # (M, 3), counter-clockwise seen from outside
    # what the arrays really hold (a mesh file's may lack texcoord and tangent: zeros there)
    attributes: frozenset[str] = DEFAULT_MESH

    def __post_init__(self) -> None:
        n = self.positions.shape[0]
        expected: tuple[tuple[str, npt.NDArray[np.generic], tuple[int, int], type], ...] = (
            ("positions", self.positions, (n, 3), np.float32),
            ("normals", self.normals, (n, 3), np.float32),
            ("texcoords", self.texcoords, (n, 2), np.float32),
            ("tangents", self.tangents, (n, 4), np.float32),
            ("indices", self.indices, (self.indices.shape[0], 3), np.uint32),
        )
        for field, array, shape, dtype in expected:
            if array.shape != shape or array.dtype != dtype:
                raise ValueError(
                    f"mesh {self.name!r}: {field} is {array.dtype}{list(array.shape)}, "
                    f"expected {np.dtype(dtype)}{list(shape)}"
                )
            array.setflags(write=False)

    @property
    def vertex_count(self) -> int:
        return int(self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])


# --------------------------------------------------------------------------------------------
# helpers


def _normalize(v: F64) -> F64:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0.0, length, 1.0)


def _mesh(
    name: str,
    positions: F64,
    normals: F64,
    texcoords: F64,
    tangents: F64,
    indices: npt.NDArray[np.integer],
) -> Mesh:
    """Build a Mesh from float64 working arrays (converted to the float32 / uint32 layout)."""
    return Mesh(
        name=name,
        positions=np.ascontiguousarray(positions, dtype=np.float32),
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        texcoords=np.ascontiguousarray(np.clip(texcoords, 0.0, 1.0), dtype=np.float32),
        tangents=np.ascontiguousarray(tangents, dtype=np.float32),
        indices=np.ascontiguousarray(indices.reshape(-1, 3), dtype=np.uint32),
    )


def _grid_triangles(rows: int, cols: int) -> I64:
    """Triangles of a ``rows x cols`` vertex grid laid out row-major, rows along +v and columns
    along +u: two triangles per cell, counter-clockwise in uv."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
    bl = (r * cols + c).ravel()
    br = bl + 1
    tl = bl + cols
    tr = tl + 1
    first = np.stack([bl, br, tr], -1)
    second = np.stack([bl, tr, tl], -1)
    tris: I64 = np.stack([first, second], 1).reshape(-1, 3).astype(np.int64)
    return tris


def _azimuth(u: F64) -> tuple[F64, F64]:
    """(sin, cos) of the azimuth for texture coordinate u: u = 0.5 faces +Z (towards a camera on
    +Z), u grows towards +X (to the right, seen from +Z), and the u = 0 / 1 seam is at -Z."""
    phi = (u - 0.5) * (2.0 * math.pi)
    return np.sin(phi), np.cos(phi)


# --------------------------------------------------------------------------------------------
# generators


def uv_sphere(segments: int = 64, rings: int = 32) -> Mesh:
    """Unit sphere: ``segments`` divisions around Y, ``rings`` bands from pole to pole.

    The seam at u = 0 / 1 (at -Z) is duplicated. Each pole is ``segments`` coincident vertices,
    one per triangle of the polar fan, with u at the middle of its wedge and the tangent of that
    wedge's meridian direction, so tangents are defined everywhere and no triangle is degenerate.
    v = 0 at the south pole (-Y), 1 at the north pole (+Y).
    """
    if segments < 3 or rings < 2:
        raise ValueError(f"uv_sphere needs segments >= 3 and rings >= 2, got {segments}, {rings}")
    # Interior rings 1 .. rings-1, segments + 1 columns each (seam duplicated).
    u_ring = np.arange(segments + 1, dtype=np.float64) / segments
    v_ring = np.arange(1, rings, dtype=np.float64) / rings
    uu, vv = np.meshgrid(u_ring, v_ring)  # (rings-1, segments+1)
    # Poles: one vertex per wedge.
    u_pole = (np.arange(segments, dtype=np.float64) + 0.5) / segments
    u = np.concatenate([u_pole, uu.ravel(), u_pole])
    v = np.concatenate([np.zeros(segments), vv.ravel(), np.ones(segments)])

    sin_phi, cos_phi = _azimuth(u)
    theta = v * math.pi  # 0 at the south pole
    sin_theta = np.sin(theta)
    sin_theta[0:segments] = 0.0
    sin_theta[-segments:] = 0.0
    y = -np.cos(theta)
    y[0:segments] = -1.0
    y[-segments:] = 1.0
    positions = np.stack([sin_theta * sin_phi, y, sin_theta * cos_phi], -1)
    normals = positions.copy()
    tangents = np.stack([cos_phi, np.zeros_like(u), -sin_phi, np.ones_like(u)], -1)

    cols = segments + 1
    first_ring = segments
    last_ring = segments + (rings - 2) * cols
    north = segments + (rings - 1) * cols
    j = np.arange(segments)
    south_fan = np.stack([j, first_ring + j + 1, first_ring + j], -1)
    north_fan = np.stack([last_ring + j, last_ring + j + 1, north + j], -1)
    middle = first_ring + _grid_triangles(rings - 1, cols)
    indices = np.concatenate([south_fan, middle, north_fan])
    texcoords = np.stack([u, v], -1)
    return _mesh("sphere", positions, normals, texcoords, tangents, indices)


CUBE_EDGE = 1.15


def cube() -> Mesh:
    """Axis-aligned cube of edge ``CUBE_EDGE`` (corners at radius ~0.996): 6 faces x 4 vertices,
    each face with its own normal and the full [0, 1] UV square, upright as seen from outside
    (the top and bottom faces have their "up" towards -Z and +Z respectively)."""
    h = CUBE_EDGE / 2.0
    # (normal, tangent = +u, bitangent = +v) per face, with tangent x bitangent = normal.
    frames = np.array(
        [
            [(1, 0, 0), (0, 0, -1), (0, 1, 0)],
            [(-1, 0, 0), (0, 0, 1), (0, 1, 0)],
            [(0, 1, 0), (1, 0, 0), (0, 0, -1)],
            [(0, -1, 0), (1, 0, 0), (0, 0, 1)],
            [(0, 0, 1), (1, 0, 0), (0, 1, 0)],
            [(0, 0, -1), (-1, 0, 0), (0, 1, 0)],
        ],
        dtype=np.float64,
    )
    n, t, b = frames[:, 0], frames[:, 1], frames[:, 2]
    corner_uv = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)  # CCW in uv
    su = (2.0 * corner_uv[:, 0] - 1.0)[None, :, None]
    sv = (2.0 * corner_uv[:, 1] - 1.0)[None, :, None]
    positions = h * (n[:, None, :] + su * t[:, None, :] + sv * b[:, None, :])  # (6, 4, 3)
    normals = np.broadcast_to(n[:, None, :], (6, 4, 3))
    tangents = np.concatenate([np.broadcast_to(t[:, None, :], (6, 4, 3)), np.ones((6, 4, 1))], -1)
    texcoords = np.broadcast_to(corner_uv[None], (6, 4, 2))
    base = 4 * np.arange(6)[:, None, None]
    indices = base + np.array([[0, 1, 2], [0, 2, 3]])[None]
    return _mesh(
        "cube",
        positions.reshape(-1, 3),
        normals.reshape(-1, 3),
        texcoords.reshape(-1, 2),
        tangents.reshape(-1, 4),
        indices,
    )


CYLINDER_RADIUS = 0.7
CYLINDER_HALF_HEIGHT = 0.7


def cylinder(segments: int = 64) -> Mesh:
    """Capped cylinder around Y, radius ``CYLINDER_RADIUS``, height ``2 * CYLINDER_HALF_HEIGHT``
    (rim corners at radius ~0.99).

    The side is one band of ``segments`` quads, u around (as the sphere: u = 0.5 faces +Z, seam
    at -Z, duplicated) and v from bottom (0) to top (1). Each cap is a fan with its own vertices
    (hard edges at the rims) and planar UVs: the top cap is mapped as seen from above with +X to
    the right and -Z up, the bottom cap as seen from below with +X to the right and +Z up.
    """
    if segments < 3:
        raise ValueError(f"cylinder needs segments >= 3, got {segments}")
    r, h = CYLINDER_RADIUS, CYLINDER_HALF_HEIGHT
    # Side: 2 rows of segments + 1 vertices.
    u_side = np.arange(segments + 1, dtype=np.float64) / segments
    s, c = _azimuth(u_side)
    zeros = np.zeros_like(s)
    ones = np.ones_like(s)
    side_ring = np.stack([r * s, zeros, r * c], -1)
    side_pos = np.concatenate([side_ring + [0.0, -h, 0.0], side_ring + [0.0, h, 0.0]])
    side_nrm = np.tile(np.stack([s, zeros, c], -1), (2, 1))
    side_tan = np.tile(np.stack([c, zeros, -s, ones], -1), (2, 1))
    side_uv = np.concatenate([np.stack([u_side, zeros], -1), np.stack([u_side, ones], -1)])
    side_idx = _grid_triangles(2, segments + 1)

    # Caps: centre + segments rim vertices, at exactly the side's rim positions.
    ring = side_ring[:segments]
    k = np.arange(segments)
    caps_pos: list[F64] = []
    caps_nrm: list[F64] = []
    caps_uv: list[F64] = []
    caps_idx: list[I64] = []
    base = side_pos.shape[0]
    for sign in (1.0, -1.0):  # top, bottom
        pos = np.concatenate([np.zeros((1, 3)), ring]) + [0.0, sign * h, 0.0]
        caps_pos.append(pos)
        caps_nrm.append(np.tile([0.0, sign, 0.0], (segments + 1, 1)))
        # u along +X, v along -Z (top) or +Z (bottom).
        caps_uv.append(np.stack([0.5 + pos[:, 0] / (2 * r), 0.5 - sign * pos[:, 2] / (2 * r)], -1))
        nxt = (k + 1) % segments
        fan = (
            np.stack([np.zeros_like(k), 1 + k, 1 + nxt], -1)
            if sign > 0
            else np.stack([np.zeros_like(k), 1 + nxt, 1 + k], -1)
        )
        caps_idx.append(base + fan)
        base += segments + 1
    caps_tan = np.tile([1.0, 0.0, 0.0, 1.0], (2 * (segments + 1), 1))

    return _mesh(
        "cylinder",
        np.concatenate([side_pos, *caps_pos]),
        np.concatenate([side_nrm, *caps_nrm]),
        np.concatenate([side_uv, *caps_uv]),
        np.concatenate([side_tan, caps_tan]),
        np.concatenate([side_idx, *caps_idx]),
    )


PLANE_HALF_SIZE = 0.7


def plane() -> Mesh:
    """A square in the XY plane facing +Z, side ``2 * PLANE_HALF_SIZE`` (corners at radius
    ~0.99): UV (0, 0) at the bottom-left (-X, -Y), (1, 1) at the top-right (+X, +Y)."""
    a = PLANE_HALF_SIZE
    uv = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)
    positions = np.concatenate([(2.0 * uv - 1.0) * a, np.zeros((4, 1))], -1)
    normals = np.tile([0.0, 0.0, 1.0], (4, 1))
    tangents = np.tile([1.0, 0.0, 0.0, 1.0], (4, 1))
    indices = np.array([[0, 1, 2], [0, 2, 3]])
    return _mesh("plane", positions, normals, uv, tangents, indices)


# --------------------------------------------------------------------------------------------
# teapot


def _bernstein(t: F64) -> tuple[F64, F64]:
    """Cubic Bernstein basis and its derivative at parameters t: two (len(t), 4) arrays."""
    s = 1.0 - t
    basis = np.stack([s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t], -1)
    deriv = np.stack(
        [-3.0 * s * s, 3.0 * s * (s - 2.0 * t), 3.0 * t * (2.0 * s - t), 3.0 * t * t], -1
    )
    return basis, deriv


def _evaluate_patches(control: F64, s: F64, t: F64) -> tuple[F64, F64, F64]:
    """Points and partial derivatives of bicubic patches.

    control: (P, 4, 4, 3) grids indexed [row, column]; s runs along columns, t along rows.
    s, t: (P, K) parameters per patch. Returns P, dP/ds, dP/dt, each (P, K, 3).
    """
    bs, dbs = _bernstein(s)  # (P, K, 4)
    bt, dbt = _bernstein(t)
    point = np.einsum("pki,pkj,pijc->pkc", bt, bs, control)
    d_s = np.einsum("pki,pkj,pijc->pkc", bt, dbs, control)
    d_t = np.einsum("pki,pkj,pijc->pkc", dbt, bs, control)
    return point, d_s, d_t


def teapot_control_points() -> F64:
    """The teapot's control grids, (32, 4, 4, 3) [patch, row, column, xyz], converted to Y up
    (x, y, z) -> (x, z, -y) — a rotation, so the patches keep their orientation — in the data's
    original units (not yet centred or scaled)."""
    verts = np.asarray(teapot_data.VERTICES, dtype=np.float64)
    verts = np.stack([verts[:, 0], verts[:, 2], -verts[:, 1]], -1)
    idx = np.asarray(teapot_data.PATCHES, dtype=np.int64) - 1
    grids: F64 = verts[idx].reshape(32, 4, 4, 3)
    return grids


def teapot(subdivisions: int = 10) -> Mesh:
    """The Utah teapot: Newell's 32 bicubic Bezier patches, each tessellated into a
    ``(subdivisions + 1)^2`` vertex grid (patch p owns vertices ``p * (subdivisions + 1)^2`` up
    to the next patch's; patches are in ``teapot_data.PATCHES`` order and are not welded).

    Y up, spout towards +X, handle towards -X; centred on its bounding box and scaled so the
    farthest vertex is at radius 1. Normals are analytic (cross product of the partial
    derivatives); at the collapsed first row of the lid-knob and bottom patches, where that
    cross product vanishes, the normal is taken a little way into the patch and averaged along
    the collapsed row, so the whole row shares the limit normal. Per-patch UVs cover [0, 1]:
    u = 1 - s, v = 1 - t for the data's column / row parameters, which puts v = 1 at the top of
    the rim, lid and body and makes u run counter-clockwise seen from above, so an image reads
    upright and unmirrored on the body. Tangents are dP/du orthogonalised against the normal.
    Triangles that would be zero-area at the collapsed rows are left out, which leaves one
    vertex of each collapsed row unreferenced; the others get the u of the middle of the one
    triangle they serve, as at the sphere's poles.
    """
    if subdivisions < 2:
        # At 1 the corners of the spout's tip patches are collinear: whole patches go flat.
        raise ValueError(f"teapot needs subdivisions >= 2, got {subdivisions}")
    control = teapot_control_points()
    patches = control.shape[0]
    n = subdivisions + 1
    grid = np.arange(n, dtype=np.float64) / subdivisions
    tt, ss = np.meshgrid(grid, grid, indexing="ij")  # rows: t, columns: s
    s = np.broadcast_to(ss.ravel(), (patches, n * n))
    t = np.broadcast_to(tt.ravel(), (patches, n * n))
    point, d_s, d_t = _evaluate_patches(control, s, t)
    # u = 1 - s, v = 1 - t: dP/du = -dP/ds, dP/dv = -dP/dt, cross(dP/du, dP/dv) unchanged.
    d_u, d_v = -d_s, -d_t
    cross = np.cross(d_u, d_v)
    cross_len = np.linalg.norm(cross, axis=-1)
    scale = float(np.abs(control).max())
    degenerate = cross_len < 1e-9 * scale * scale

    # A grid row whose points all coincide (the lid knob's and the bottom's centre).
    collapsed = np.broadcast_to(
        degenerate.reshape(patches, n, n).all(axis=2, keepdims=True), (patches, n, n)
    ).reshape(patches, n * n)
    # Only one triangle per cell touches a collapsed row: at the cell's first column for a
    # first row (the only kind this data has), at its last column for a last row. Give that
    # vertex the u of the middle of its cell, as at the sphere's poles.
    half_cell = np.where(t < 0.5, 0.5, -0.5) / subdivisions
    s_uv = np.where(collapsed, np.clip(s + half_cell, 0.0, 1.0), s)
    if degenerate.any():
        # Step a little way into the patch and take the analytic frame there.
        step = 1e-3
        s2 = np.where(s_uv < 0.5, s_uv + step, s_uv - step)
        t2 = np.where(t < 0.5, t + step, t - step)
        _, d_s2, d_t2 = _evaluate_patches(control, s2, t2)
        unit2 = _normalize(np.cross(-d_s2, -d_t2))
        # Along a collapsed row (one point) use the mean of those: the row's limit normal.
        grid2 = unit2.reshape(patches, n, n, 3)
        row_mean = np.broadcast_to(_normalize(grid2.mean(axis=2, keepdims=True)), grid2.shape)
        fallback = np.where(collapsed[..., None], row_mean.reshape(patches, n * n, 3), unit2)
        cross = np.where(degenerate[..., None], fallback, cross)
        # dP/du vanishes there too: take the derivatives from the nudged point.
        d_u = np.where(degenerate[..., None], -d_s2, d_u)
        d_v = np.where(degenerate[..., None], -d_t2, d_v)
    normals = _normalize(cross)

    tangent = d_u - normals * np.sum(d_u * normals, axis=-1, keepdims=True)
    tangent = _normalize(tangent)
    handed = np.sign(np.sum(np.cross(normals, tangent) * d_v, axis=-1, keepdims=True))
    handed = np.where(handed == 0.0, 1.0, handed)
    tangents = np.concatenate([tangent, handed], -1)

    # Fit: centre the bounding box of the evaluated surface, scale to radius 1.
    flat = point.reshape(-1, 3)
    centre = 0.5 * (flat.min(axis=0) + flat.max(axis=0))
    flat = flat - centre
    flat = flat / float(np.linalg.norm(flat, axis=-1).max())

    # Triangles: the grid is laid out row-major along s (columns = +u reversed) and t (rows);
    # since (u, v) = (1 - s, 1 - t) is a half-turn of (s, t), CCW in (s, t) is CCW in (u, v).
    offsets = np.arange(patches, dtype=np.int64)[:, None, None] * (n * n)
    tris = (offsets + _grid_triangles(n, n)[None]).reshape(-1, 3)
    corners = flat[tris]
    area2 = np.linalg.norm(
        np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=-1
    )
    tris = tris[area2 > 1e-10]

    texcoords = np.stack([1.0 - s_uv, 1.0 - t], -1).reshape(-1, 2)
    return _mesh("teapot", flat, normals.reshape(-1, 3), texcoords, tangents.reshape(-1, 4), tris)


# --------------------------------------------------------------------------------------------
# registry

MESHES: dict[str, Callable[[], Mesh]] = {
    "sphere": uv_sphere,
    "cube": cube,
    "cylinder": cylinder,
    "teapot": teapot,
    "plane": plane,
}


def get_mesh(name: str) -> Mesh:
    """The named preview mesh at its default resolution, generated once and cached; or a
    mesh file (a name with a suffix, such as .obj, .glb, .gltf or .ply, or a path), read by
    matc.preview.mesh_files, which raises MeshFileError for a bad file (callers that
    report diagnostics read it first with mesh_files.read_mesh)."""
    if name in MESHES:
        return _built_in(name)
    from matc.preview import mesh_files

    if mesh_files.is_mesh_file(name):
        return mesh_files.load_mesh(name)
    known = ", ".join(sorted(MESHES))
    raise KeyError(f"unknown mesh {name!r}; known: {known}, or a .obj, .glb, .gltf or .ply file")


@functools.cache
def _built_in(name: str) -> Mesh:
    return MESHES[name]()
