"""The preview meshes: array layout, unit frames, winding, watertightness, UV orientation, and
the teapot's patch data. Pure numpy; nothing is rendered."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import pytest

from matc.preview import meshes, teapot_data
from matc.preview.meshes import MESHES, Mesh, get_mesh

F64 = npt.NDArray[np.float64]

NAMES = sorted(MESHES)
CLOSED = ["sphere", "cube", "cylinder"]

# The default meshes plus a few coarse variants, so the invariants do not hold only by accident
# of one resolution.
VARIANTS: dict[str, Callable[[], Mesh]] = {
    **{name: functools.partial(get_mesh, name) for name in NAMES},
    "sphere-3x2": lambda: meshes.uv_sphere(3, 2),
    "sphere-7x5": lambda: meshes.uv_sphere(7, 5),
    "cylinder-3": lambda: meshes.cylinder(3),
    "teapot-2": lambda: meshes.teapot(2),
    "teapot-4": lambda: meshes.teapot(4),
}


def _kind(variant: str) -> str:
    return variant.split("-")[0]


@pytest.fixture(params=sorted(VARIANTS))
def mesh(request: pytest.FixtureRequest) -> Mesh:
    return VARIANTS[request.param]()


def _f64(a: npt.NDArray[np.float32]) -> F64:
    return a.astype(np.float64)


def _corners(m: Mesh) -> tuple[F64, F64, F64]:
    p = _f64(m.positions)
    i = m.indices.astype(np.int64)
    return p[i[:, 0]], p[i[:, 1]], p[i[:, 2]]


def _face_normals(m: Mesh) -> F64:
    p0, p1, p2 = _corners(m)
    return np.cross(p1 - p0, p2 - p0)


def _weld(m: Mesh) -> npt.NDArray[np.int64]:
    """Per-vertex id of its position rounded to 1e-5 (vertices at the same place share it)."""
    keys = np.rint(_f64(m.positions) * 1e5).astype(np.int64)
    _, ids = np.unique(keys, axis=0, return_inverse=True)
    return ids.reshape(-1).astype(np.int64)


def _directed_edges(tris: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    return np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])


def _uv_derivatives(m: Mesh) -> tuple[F64, F64, npt.NDArray[np.bool_]]:
    """dP/du and dP/dv of every triangle, solved from its edges and UV deltas, with a mask of
    the triangles whose UV mapping is not degenerate."""
    p0, p1, p2 = _corners(m)
    uv = _f64(m.texcoords)
    i = m.indices.astype(np.int64)
    d1 = uv[i[:, 1]] - uv[i[:, 0]]
    d2 = uv[i[:, 2]] - uv[i[:, 0]]
    e1, e2 = p1 - p0, p2 - p0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-12
    det = np.where(ok, det, 1.0)[:, None]
    dpdu = (d2[:, 1:2] * e1 - d1[:, 1:2] * e2) / det
    dpdv = (d1[:, 0:1] * e2 - d2[:, 0:1] * e1) / det
    return dpdu, dpdv, ok


# ------------------------------------------------------------------------------------------
# every mesh


def test_registry_names() -> None:
    assert set(MESHES) == {"sphere", "cube", "cylinder", "teapot", "plane"}
    for name in NAMES:
        assert get_mesh(name).name == name


def test_shapes_dtypes_finite(mesh: Mesh) -> None:
    n, m = mesh.vertex_count, mesh.triangle_count
    assert n > 0 and m > 0
    for array, shape, dtype in (
        (mesh.positions, (n, 3), np.float32),
        (mesh.normals, (n, 3), np.float32),
        (mesh.texcoords, (n, 2), np.float32),
        (mesh.tangents, (n, 4), np.float32),
        (mesh.indices, (m, 3), np.uint32),
    ):
        assert array.shape == shape
        assert array.dtype == dtype
        assert array.flags.c_contiguous
        assert not array.flags.writeable
        assert np.all(np.isfinite(array))


def test_normals_are_unit(mesh: Mesh) -> None:
    length = np.linalg.norm(_f64(mesh.normals), axis=1)
    assert np.abs(length - 1.0).max() < 1e-5


def test_tangent_frames(mesh: Mesh) -> None:
    t = _f64(mesh.tangents)
    assert np.abs(np.linalg.norm(t[:, :3], axis=1) - 1.0).max() < 1e-5
    assert np.abs(np.sum(t[:, :3] * _f64(mesh.normals), axis=1)).max() < 1e-4
    assert set(np.unique(t[:, 3]).tolist()) <= {-1.0, 1.0}


def test_texcoords_in_unit_square(mesh: Mesh) -> None:
    assert mesh.texcoords.min() >= 0.0
    assert mesh.texcoords.max() <= 1.0


def test_indices_in_range_and_vertices_used(mesh: Mesh) -> None:
    assert int(mesh.indices.max()) < mesh.vertex_count
    unused = np.setdiff1d(np.arange(mesh.vertex_count), mesh.indices.ravel())
    if _kind(mesh.name) == "teapot":
        # One coincident vertex per collapsed row (4 lid-knob + 4 bottom patches).
        assert len(unused) == 8
        p = _f64(mesh.positions)
        counts = (np.linalg.norm(p[unused][:, None] - p[None], axis=-1) < 1e-6).sum(axis=1)
        assert np.all(counts > 1), "an unused teapot vertex is not a duplicate of a used one"
    else:
        assert len(unused) == 0


def test_no_degenerate_triangles(mesh: Mesh) -> None:
    area = 0.5 * np.linalg.norm(_face_normals(mesh), axis=1)
    degenerate = area < 1e-9
    allowed = np.zeros_like(degenerate)
    if mesh.name == "sphere":
        # Only triangles at a pole could be degenerate; the polar fans avoid even those.
        y = _f64(mesh.positions)[mesh.indices.astype(np.int64), 1]
        allowed = np.any(np.abs(np.abs(y) - 1.0) < 1e-6, axis=1)
    assert int((degenerate & ~allowed).sum()) == 0
    assert int(degenerate.sum()) == 0  # the pole allowance is not even needed


def test_fits_unit_sphere(mesh: Mesh) -> None:
    radius = np.linalg.norm(_f64(mesh.positions), axis=1)
    assert radius.max() <= 1.0 + 1e-6  # float32 rounding of points exactly on the sphere
    # and fills it reasonably, so one camera suits all of them
    assert radius.max() > 0.95


@pytest.mark.parametrize("name", NAMES)
def test_centred(name: str) -> None:
    # (At the default resolutions: an odd segment count is not symmetric about the origin.)
    p = _f64(get_mesh(name).positions)
    centre = 0.5 * (p.min(axis=0) + p.max(axis=0))
    assert np.abs(centre).max() < 1e-5


def test_winding_matches_normals(mesh: Mesh) -> None:
    vertex_normals = _f64(mesh.normals)[mesh.indices.astype(np.int64)].sum(axis=1)
    agree = np.sum(_face_normals(mesh) * vertex_normals, axis=1) > 0
    if _kind(mesh.name) == "teapot":
        assert agree.mean() > 0.99
    else:
        assert agree.all()


def test_tangent_and_bitangent_follow_uv(mesh: Mesh) -> None:
    """tangent.xyz along dP/du and cross(n, t) * w along dP/dv, from each triangle's UVs."""
    dpdu, dpdv, ok = _uv_derivatives(mesh)
    idx = mesh.indices.astype(np.int64)
    n = _f64(mesh.normals)
    t = _f64(mesh.tangents)
    bitangent = np.cross(n, t[:, :3]) * t[:, 3:4]
    tri_t = t[idx, :3].mean(axis=1)
    tri_b = bitangent[idx].mean(axis=1)
    along_u = np.sum(_unit(tri_t) * _unit(dpdu), axis=1)[ok]
    along_v = np.sum(_unit(tri_b) * _unit(dpdv), axis=1)[ok]
    assert ok.mean() > 0.99
    # A triangle's secant frame only approximates the vertex frames: more so when coarse.
    close = 0.8 if mesh.name == "teapot" and mesh.vertex_count < 32 * 25 else 0.9
    assert along_u.mean() > close
    assert along_v.mean() > close
    assert (along_u > 0).mean() > 0.99
    assert (along_v > 0).mean() > 0.99


def _unit(v: F64) -> F64:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(length > 0, length, 1.0)


def test_bad_resolutions_are_refused() -> None:
    with pytest.raises(ValueError):
        meshes.uv_sphere(2, 8)
    with pytest.raises(ValueError):
        meshes.uv_sphere(8, 1)
    with pytest.raises(ValueError):
        meshes.cylinder(2)
    with pytest.raises(ValueError):
        meshes.teapot(1)


def test_deterministic() -> None:
    for name, make in MESHES.items():
        a, b = make(), make()
        for field in ("positions", "normals", "texcoords", "tangents", "indices"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), (name, field)


def test_get_mesh_is_cached() -> None:
    for name in NAMES:
        assert get_mesh(name) is get_mesh(name)
    with pytest.raises(KeyError, match="unknown mesh"):
        get_mesh("torus")


def test_mesh_rejects_bad_arrays() -> None:
    good = meshes.plane()
    with pytest.raises(ValueError, match="normals"):
        Mesh(
            name="bad",
            positions=good.positions.copy(),
            normals=good.normals[:, :2].copy(),
            texcoords=good.texcoords.copy(),
            tangents=good.tangents.copy(),
            indices=good.indices.copy(),
        )


# ------------------------------------------------------------------------------------------
# closed meshes


@pytest.mark.parametrize("name", CLOSED)
@pytest.mark.parametrize("small", [False, True])
def test_closed_meshes_are_watertight(name: str, small: bool) -> None:
    """Welded by position, every edge is used by exactly two triangles, once in each direction
    (a closed, consistently oriented surface)."""
    coarse = {"sphere": meshes.uv_sphere(5, 3), "cylinder": meshes.cylinder(4)}
    m = coarse.get(name, get_mesh(name)) if small else get_mesh(name)
    ids = _weld(m)
    tris = ids[m.indices.astype(np.int64)]
    edges = _directed_edges(tris)
    assert np.all(edges[:, 0] != edges[:, 1])  # no edge collapses when welded
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 1), "a directed edge is used twice: inconsistent winding"
    reverse = {tuple(e) for e in unique[:, ::-1].tolist()}
    assert reverse == {tuple(e) for e in unique.tolist()}, "an edge has only one triangle"


@pytest.mark.parametrize(
    ("name", "volume"),
    [
        ("sphere", 4.0 / 3.0 * math.pi),
        ("cube", meshes.CUBE_EDGE**3),
        ("cylinder", math.pi * meshes.CYLINDER_RADIUS**2 * 2 * meshes.CYLINDER_HALF_HEIGHT),
    ],
)
def test_closed_meshes_enclose_positive_volume(name: str, volume: float) -> None:
    """The signed volume is positive (normals and winding face outwards) and about right."""
    p0, p1, p2 = _corners(get_mesh(name))
    signed = float(np.sum(p0 * np.cross(p1, p2)) / 6.0)
    assert signed == pytest.approx(volume, rel=0.01)


# ------------------------------------------------------------------------------------------
# specific meshes


def test_sphere_layout() -> None:
    m = meshes.uv_sphere(64, 32)
    assert m.vertex_count == 2 * 64 + 31 * 65
    assert m.triangle_count == 2 * 64 * 31
    p = _f64(m.positions)
    assert np.abs(np.linalg.norm(p, axis=1) - 1.0).max() < 1e-6
    assert np.allclose(_f64(m.normals), p, atol=1e-6)
    # v runs from the south pole (0) to the north pole (1); u = 0.5 faces +Z.
    uv = _f64(m.texcoords)
    assert np.allclose(p[uv[:, 1] == 0.0], [0, -1, 0])
    assert np.allclose(p[uv[:, 1] == 1.0], [0, 1, 0], atol=1e-6)
    front = np.argmax(p[:, 2])
    assert uv[front, 0] == pytest.approx(0.5)


def test_sphere_pole_tangents_follow_u() -> None:
    m = get_mesh("sphere")
    uv = _f64(m.texcoords)
    t = _f64(m.tangents)[:, :3]
    phi = (uv[:, 0] - 0.5) * 2 * math.pi
    expected = np.stack([np.cos(phi), np.zeros_like(phi), -np.sin(phi)], -1)
    assert np.allclose(t, expected, atol=1e-6)


def test_cube_faces() -> None:
    m = get_mesh("cube")
    assert (m.vertex_count, m.triangle_count) == (24, 12)
    n = _f64(m.normals).reshape(6, 4, 3)
    assert np.all(n == n[:, :1])  # one normal per face
    assert sorted(map(tuple, n[:, 0].tolist())) == sorted(
        [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    )
    uv = _f64(m.texcoords).reshape(6, 4, 2)
    for face in uv:
        assert sorted(map(tuple, face.tolist())) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    p = _f64(m.positions)
    assert np.allclose(np.abs(p), meshes.CUBE_EDGE / 2)
    assert 1.1 < meshes.CUBE_EDGE < 1.2


def test_cylinder_parts() -> None:
    m = meshes.cylinder(64)
    assert m.vertex_count == 2 * 65 + 2 * 65
    assert m.triangle_count == 2 * 64 + 2 * 64
    n = _f64(m.normals)
    p = _f64(m.positions)
    cap = np.abs(n[:, 1]) > 0.5
    assert np.allclose(np.abs(p[cap, 1]), meshes.CYLINDER_HALF_HEIGHT)
    assert np.allclose(n[~cap, 1], 0.0)
    radial = np.linalg.norm(p[~cap][:, [0, 2]], axis=1)
    assert np.allclose(radial, meshes.CYLINDER_RADIUS)
    # Planar cap UVs: the rim circle maps onto the circle inscribed in the unit square.
    uv = _f64(m.texcoords)[cap]
    assert np.abs(np.linalg.norm(uv - 0.5, axis=1)[1:].max() - 0.5) < 1e-6


def test_plane() -> None:
    m = get_mesh("plane")
    assert (m.vertex_count, m.triangle_count) == (4, 2)
    p, uv = _f64(m.positions), _f64(m.texcoords)
    assert np.all(p[:, 2] == 0.0)
    assert np.all(_f64(m.normals) == [0, 0, 1])
    bottom_left = np.argmin(p[:, 0] + p[:, 1])
    top_right = np.argmax(p[:, 0] + p[:, 1])
    assert uv[bottom_left].tolist() == [0.0, 0.0]
    assert uv[top_right].tolist() == [1.0, 1.0]
    # u along +X, v along +Y
    assert np.allclose(np.sign(p[:, :2]), 2 * uv - 1)


# ------------------------------------------------------------------------------------------
# teapot


def _patch_blocks(m: Mesh, subdivisions: int) -> tuple[F64, F64, F64]:
    """Positions, normals and texcoords as (32, (subdivisions + 1)^2, k) blocks, one per patch."""
    k = (subdivisions + 1) ** 2
    return (
        _f64(m.positions).reshape(32, k, 3),
        _f64(m.normals).reshape(32, k, 3),
        _f64(m.texcoords).reshape(32, k, 2),
    )


@pytest.mark.parametrize("subdivisions", [2, 4, 10])
def test_teapot_counts(subdivisions: int) -> None:
    m = meshes.teapot(subdivisions)
    assert m.vertex_count == (subdivisions + 1) ** 2 * 32
    # two triangles per cell, less one per cell along each of the 8 collapsed rows
    assert m.triangle_count == 32 * 2 * subdivisions**2 - 8 * subdivisions


def test_teapot_proportions() -> None:
    m = get_mesh("teapot")
    p = _f64(m.positions)
    size = p.max(axis=0) - p.min(axis=0)
    assert size[1] > 0.5  # height (Y up)
    assert size[0] > 1.2  # spout to handle (X)
    assert size[0] > size[1] > size[2] * 0.7
    # the original is 3.15 tall and ~6.4 from handle to spout tip, 4 deep
    assert size[0] / size[1] == pytest.approx(6.43 / 3.15, rel=0.03)
    assert size[2] / size[1] == pytest.approx(4.0 / 3.15, rel=0.01)
    # Y up: the lid knob is the highest point and it is on the axis; the spout is at +X.
    top = np.argmax(p[:, 1])
    assert abs(p[top, 0] - 0.5 * (p[:, 0].max() + p[:, 0].min()) - (-0.2625 / 3.4)) < 0.05
    assert p[np.argmax(p[:, 0]), 1] > 0.0  # the spout tip is high up, on the +X side


def test_teapot_normals_face_outwards() -> None:
    sub = 10
    m = get_mesh("teapot")
    p, n, uv = _patch_blocks(m, sub)
    parts = teapot_data.PARTS
    # Extreme points of the pot: normal along the axis of that extreme.
    flat_p, flat_n = p.reshape(-1, 3), n.reshape(-1, 3)
    assert flat_n[np.argmax(flat_p[:, 1]), 1] > 0.99  # lid knob top
    assert flat_n[np.argmin(flat_p[:, 1]), 1] < -0.99  # bottom centre
    assert flat_n[np.argmax(flat_p[:, 2]), 2] > 0.99  # body, front
    assert flat_n[np.argmin(flat_p[:, 2]), 2] < -0.99  # body, back
    assert flat_n[np.argmin(flat_p[:, 0]), 0] < -0.9  # handle, outer curve
    # The pot's axis: vertical through the lid knob (the mesh is centred on its bounding box,
    # which the spout and handle make lopsided, so the axis is not at x = 0).
    top = flat_p[np.argmax(flat_p[:, 1])]
    centre = np.array([top[0], 0.5 * (flat_p[:, 1].max() + flat_p[:, 1].min()), top[2]])
    # Body and bottom: seen from a point on the axis inside the pot, normals point away.
    # (Not so the lid, whose knob has an underside, nor the rim, whose lip turns inwards.)
    for part in ("body", "bottom"):
        q = p[list(parts[part])].reshape(-1, 3) - centre
        d = np.sum(q * n[list(parts[part])].reshape(-1, 3), axis=1)
        assert np.all(d > 0), part
    # Rim and lid: at their widest (the rim's outer edge, the lid's skirt) normals point out.
    for part in ("rim", "lid"):
        pp, nn = p[list(parts[part])].reshape(-1, 3), n[list(parts[part])].reshape(-1, 3)
        radial = (pp - centre) * [1.0, 0.0, 1.0]
        r = np.linalg.norm(radial, axis=1)
        widest = r > 0.99 * r.max()
        assert widest.sum() >= 4 * sub
        assert np.all(np.sum(_unit(radial[widest]) * nn[widest], axis=1) > 0.4), part
    # Handle and spout: tubes made of two patches side by side; each cross-section (same v)
    # has its centre inside the tube and the normals point away from it -- except where the
    # spout's tip rolls over into its opening (the tip patches' v < 0.6, v = 0 at the far
    # edge): there the surface is the inside of the tube and faces its centre.
    for part in ("handle", "spout"):
        ids = list(parts[part])
        for pair in (ids[0:2], ids[2:4]):
            pp, nn, vv = p[pair].reshape(-1, 3), n[pair].reshape(-1, 3), uv[pair][..., 1].ravel()
            key = np.rint(vv * sub).astype(np.int64)
            for level in np.unique(key):
                sel = key == level
                d = np.sum((pp[sel] - pp[sel].mean(axis=0)) * nn[sel], axis=1)
                if part == "spout" and pair == ids[2:4] and level < 0.6 * sub:
                    if level == 0:
                        assert np.all(d < 0), "the spout's rolled-over lip"
                    continue
                assert np.all(d > 0), (part, pair, level)


def test_teapot_patches_are_oriented_consistently() -> None:
    """Where two patches meet along a shared edge (welded by position), the two triangles
    traverse it in opposite directions: no patch is flipped relative to its neighbours."""
    m = get_mesh("teapot")
    ids = _weld(m)
    tris = ids[m.indices.astype(np.int64)]
    edges = _directed_edges(tris)
    edges = edges[edges[:, 0] != edges[:, 1]]
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 1), "a directed edge is used twice: a flipped patch"


def test_teapot_normals_continuous_across_patch_seams() -> None:
    """Coincident vertices of neighbouring patches (not welded) carry the same normal: the
    patches are tangent-continuous and the analytic normals (and the fallback at the collapsed
    rows) agree."""
    sub = 10
    m = get_mesh("teapot")
    ids = _weld(m)
    n = _f64(m.normals)
    part = np.empty(32, dtype=object)
    for name, patches in teapot_data.PARTS.items():
        part[list(patches)] = name
    vertex_part = np.repeat(part, (sub + 1) ** 2)
    order = np.argsort(ids, kind="stable")
    same = ids[order][1:] == ids[order][:-1]
    a, b = order[:-1][same], order[1:][same]
    # The handle's lower end touches the body at one point (control point 69), at an angle.
    handle_on_body = (vertex_part[a] == "handle") != (vertex_part[b] == "handle")
    assert handle_on_body.sum() == 1
    dots = np.sum(n[a] * n[b], axis=1)[~handle_on_body]
    assert len(dots) > 500
    assert dots.min() > 0.999


def test_teapot_uvs_per_patch() -> None:
    sub = 4
    m = meshes.teapot(sub)
    _, _, uv = _patch_blocks(m, sub)
    for patch in uv:
        assert patch[:, 0].min() == 0.0 and patch[:, 0].max() == 1.0
        assert patch[:, 1].min() == 0.0 and patch[:, 1].max() == 1.0
    # On the body v grows upwards and u runs to the right when seen from outside:
    # at the front (+Z), u increases towards +X.
    p, _, uv = _patch_blocks(m, sub)
    body = list(teapot_data.PARTS["body"])
    front = body[0]  # the first body patch spans +X .. +Z (Y up)
    bp, buv = p[front], uv[front]
    assert np.corrcoef(buv[:, 1], bp[:, 1])[0, 1] > 0.9
    row = np.isclose(buv[:, 1], 0.5)
    assert np.all(np.diff(bp[row][np.argsort(buv[row, 0]), 0]) > 0)


# ------------------------------------------------------------------------------------------
# teapot data (guards the typed-in table)


def test_teapot_table_shape() -> None:
    assert len(teapot_data.VERTICES) == 306
    assert all(len(v) == 3 for v in teapot_data.VERTICES)
    assert len(teapot_data.PATCHES) == 32
    assert all(len(p) == 16 for p in teapot_data.PATCHES)
    used = {i for p in teapot_data.PATCHES for i in p}
    assert min(used) == 1 and max(used) == 306
    assert set(range(1, 307)) - used == {205, 206, 216, 223}
    parts = teapot_data.PARTS
    assert sorted(i for r in parts.values() for i in r) == list(range(32))
    # extent of the original: z from 0 to 3.15, x from -3 to 3.525, y within +-2
    v = np.array(teapot_data.VERTICES)
    assert v.min(axis=0).tolist() == [-3.0, -2.0, 0.0]
    assert v.max(axis=0).tolist() == [3.525, 2.0, 3.15]


def _grids() -> F64:
    v = np.array(teapot_data.VERTICES, dtype=np.float64)
    idx = np.array(teapot_data.PATCHES) - 1
    grids: F64 = v[idx].reshape(32, 4, 4, 3)
    return grids


def test_teapot_table_symmetry() -> None:
    """Each quarter of the rim, body and lid is the previous one turned -90 degrees about Z (the
    bottom, listed the other way round, +90); each half of the handle and spout is the other one
    mirrored in y. A mistyped number breaks one of these."""
    g = _grids()

    def turn(grid: F64, sign: float) -> F64:
        return np.stack([sign * grid[..., 1], -sign * grid[..., 0], grid[..., 2]], -1)

    for part, sign in (("rim", 1.0), ("body", 1.0), ("lid", 1.0), ("bottom", -1.0)):
        ids = list(teapot_data.PARTS[part])
        for ring in range(0, len(ids), 4):
            for k in range(4):
                a, b = ids[ring + k], ids[ring + (k + 1) % 4]
                assert np.array_equal(turn(g[a], sign), g[b]), (part, a, b)
    for part in ("handle", "spout"):
        ids = list(teapot_data.PARTS[part])
        for a, b in ((ids[0], ids[1]), (ids[2], ids[3])):
            assert np.array_equal((g[a] * [1, -1, 1])[:, ::-1], g[b]), (part, a, b)


def test_teapot_table_bottom_meets_body() -> None:
    """The bottom patches' outer rows are the body's lower edge (the same points, listed again
    as 271-306, in the opposite direction)."""
    g = _grids()
    body_edges = {tuple(map(tuple, g[p][3].tolist())) for p in teapot_data.PARTS["body"][4:]}
    for p in teapot_data.PARTS["bottom"]:
        assert tuple(map(tuple, g[p][3][::-1].tolist())) in body_edges
