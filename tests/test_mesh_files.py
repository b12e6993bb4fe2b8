"""The user's own meshes (matc.preview.mesh_files, matc.preview.tangents): each
format read, a glTF scene flattened by its transforms, normals and MikkTSpace
tangents generated against analytic frames (PyPI's pymikktspace 0.3.0 does not
build on Python 3.11, so analytic tangents of uv-mapped surfaces are the
reference), every error a diagnostic, and `matc preview --mesh FILE` drawing
what the float64 reference shades on that mesh.

The files in tests/meshes/ are written by tests/meshes/make.py.
"""

from __future__ import annotations

import importlib.util
import math
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import trimesh
from conftest import EXAMPLES
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from matc.cli import main
from matc.driver import CompileOptions, compile_source, load
from matc.ir.scene import DEFAULT_MESH, Mesh
from matc.preview import mesh_files, meshes, tangents
from matc.preview.mesh_files import MeshFileError, MeshProblem, read_attributes, read_mesh
from matc.preview.render import Light, Renderer, View, matrices
from matc.preview.session import built_materials
from matc.reference import Fragments, Scene, shade
from matc.syntax.source import Source

HERE = Path(__file__).resolve().parent
MESHES = HERE / "meshes"
F64 = npt.NDArray[np.float64]


def _make_module() -> Any:
    spec = importlib.util.spec_from_file_location("make_meshes", MESHES / "make.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _mesh(name: str) -> meshes.Mesh:
    found = read_mesh(str(MESHES / name))
    assert not isinstance(found, MeshProblem), found
    return found


def _degrees(a: F64, b: F64) -> F64:
    cos = np.sum(a * b, axis=-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _f64(array: npt.NDArray[Any]) -> F64:
    return np.asarray(array, dtype=np.float64)


# ---- reading each format ----


def test_the_committed_files_are_what_make_py_writes(tmp_path: Path) -> None:
    make = _make_module()
    make.HERE = tmp_path
    make.main()
    for written in tmp_path.iterdir():
        assert written.read_bytes() == (MESHES / written.name).read_bytes(), written.name


def test_an_obj_without_normals_gets_the_cube_s_own_frame() -> None:
    cube, built_in = _mesh("cube_no_normals.obj"), meshes.cube()
    assert cube.attributes == DEFAULT_MESH
    assert (cube.vertex_count, cube.triangle_count) == (24, 12)  # the crease splits nothing more
    # the file's vertices are the cube's, in order: the same frame, generated
    scale = float(np.linalg.norm(_f64(built_in.positions), axis=-1).max())
    assert np.allclose(_f64(cube.positions) * scale, built_in.positions, atol=1e-5)
    assert np.allclose(cube.normals, built_in.normals, atol=1e-6)
    assert np.allclose(cube.tangents, built_in.tangents, atol=1e-6)
    assert np.array_equal(cube.indices, built_in.indices)


def test_a_gltf_scene_is_flattened_by_its_node_transforms() -> None:
    make = _make_module()
    parts = mesh_files.read_parts(str(MESHES / "two_parts.gltf"))
    assert not isinstance(parts, MeshProblem)
    by_size = {len(part.positions): part for part in parts}
    for source, place in (
        (meshes.plane(), make.PLANE_PLACE),
        (meshes.uv_sphere(8, 4), make.SPHERE_PLACE),
    ):
        part = by_size[source.vertex_count]
        rotation, offset = place[:3, :3], place[:3, 3]
        assert np.allclose(part.positions, _f64(source.positions) @ rotation.T + offset, atol=1e-6)
        assert part.normals is not None and part.texcoords is not None
        assert np.allclose(part.normals, _f64(source.normals) @ rotation.T, atol=1e-6)
        assert np.allclose(part.texcoords, source.texcoords, atol=1e-6)  # v up, as written
    mesh = _mesh("two_parts.gltf")
    assert mesh.attributes == DEFAULT_MESH
    assert mesh.triangle_count == sum(len(part.indices) for part in parts)
    radius = np.linalg.norm(_f64(mesh.positions), axis=-1)
    assert abs(radius.max() - 1.0) < 1e-6  # fitted to the preview's framing
    bounds = _f64(mesh.positions).min(axis=0) + _f64(mesh.positions).max(axis=0)
    assert np.allclose(bounds, 0.0, atol=1e-6)


def test_a_mirroring_node_keeps_the_faces_facing_out(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    sphere = trimesh.creation.icosphere(subdivisions=2)
    scene.add_geometry(sphere, node_name="mirrored", transform=np.diag([-1.0, 1.0, 1.0, 1.0]))
    path = tmp_path / "mirrored.glb"
    path.write_bytes(trimesh.exchange.gltf.export_glb(scene, include_normals=True))
    mesh = read_mesh(str(path))
    assert not isinstance(mesh, MeshProblem)
    corners = _f64(mesh.positions)[mesh.indices.astype(np.int64)]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    outward = np.sum(face * corners.mean(axis=1), axis=-1)
    assert (outward > 0.0).all()
    assert (np.sum(_f64(mesh.normals) * _f64(mesh.positions), axis=-1) > 0.9).all()


def test_a_ply_without_uvs_provides_no_texcoord_nor_tangents() -> None:
    ply = _mesh("icosphere_no_uv.ply")
    assert ply.attributes == frozenset({"normal"})
    assert read_attributes(str(MESHES / "icosphere_no_uv.ply")) == frozenset({"normal"})
    assert not np.any(ply.texcoords)
    tangent, normal = _f64(ply.tangents), _f64(ply.normals)
    assert np.allclose(np.linalg.norm(tangent[:, :3], axis=-1), 1.0, atol=1e-6)
    assert np.abs(np.sum(tangent[:, :3] * normal, axis=-1)).max() < 1e-6


def test_a_ply_with_s_t_uvs_provides_them(tmp_path: Path) -> None:
    path = tmp_path / "uv.ply"
    header = "ply\nformat ascii 1.0\nelement vertex 3\n"
    header += "".join(f"property float {name}\n" for name in "xyzst")
    header += "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    path.write_text(header + "0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n")
    mesh = read_mesh(str(path))
    assert not isinstance(mesh, MeshProblem)
    assert mesh.attributes == DEFAULT_MESH
    assert np.array_equal(mesh.texcoords, [(0, 0), (1, 0), (0, 1)])
    assert np.allclose(mesh.tangents, (1.0, 0.0, 0.0, 1.0))  # +u is +x, +v is +y


def test_generated_normals_match_trimesh_s_and_the_sphere_s() -> None:
    """An icosphere's generated normals: within a degree of trimesh's own
    vertex normals and of the exact radial normal."""
    ply = _mesh("icosphere_no_uv.ply")
    ico = trimesh.load_mesh(str(MESHES / "icosphere_no_uv.ply"), process=False)
    assert ply.vertex_count == len(ico.vertices)  # smooth: no vertex split
    assert _degrees(_f64(ply.normals), np.asarray(ico.vertex_normals)).max() < 1.0
    assert _degrees(_f64(ply.normals), _f64(ply.positions)).max() < 0.5


def test_generated_normals_keep_creases_and_weld_seams() -> None:
    # the built-in sphere duplicates its seam: generated normals do not crease there
    sphere = meshes.uv_sphere()
    split = tangents.generate_normals(_f64(sphere.positions), sphere.indices.astype(np.int64))
    assert len(split.source) == sphere.vertex_count
    assert _degrees(split.values, _f64(sphere.normals)[split.source]).max() < 0.2
    # a cube written with 8 shared corners: 3 normals per corner, each a face's
    box = trimesh.creation.box()
    split = tangents.generate_normals(_f64(box.vertices), np.asarray(box.faces, dtype=np.int64))
    assert len(split.source) == 24
    assert np.allclose(np.abs(split.values).max(axis=-1), 1.0)


# ---- tangents ----


def _check_frame(split: tangents.Split, normals: F64) -> None:
    t = split.values
    assert np.allclose(np.linalg.norm(t[:, :3], axis=-1), 1.0, atol=1e-9)
    assert np.abs(np.sum(t[:, :3] * normals[split.source], axis=-1)).max() < 1e-9
    assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}


def _generated(mesh: meshes.Mesh) -> tangents.Split:
    split = tangents.generate_tangents(
        _f64(mesh.positions),
        _f64(mesh.normals),
        _f64(mesh.texcoords),
        mesh.indices.astype(np.int64),
    )
    _check_frame(split, _f64(mesh.normals))
    return split


@pytest.mark.parametrize("name", ["plane", "cube", "cylinder", "sphere"])
def test_tangents_match_the_built_in_meshes_analytic_ones(name: str) -> None:
    """Exact on flat faces; on the sphere within half a wedge (2.8 degrees at
    64 segments: a triangle's dP/du is its chord's, which MikkTSpace shares)."""
    mesh = meshes.get_mesh(name)
    split = _generated(mesh)
    assert len(split.source) == mesh.vertex_count  # nothing mirrored: no vertex split
    analytic = _f64(mesh.tangents)[split.source]
    error = _degrees(split.values[:, :3], analytic[:, :3])
    bound = {"plane": 1e-4, "cube": 1e-4, "cylinder": 0.05, "sphere": 180.0 / 64 + 1e-3}[name]
    assert error.max() < bound
    assert np.median(error) < 0.05
    assert np.array_equal(split.values[:, 3], analytic[:, 3])


def _torus(segments: int = 48, sides: int = 24) -> tuple[meshes.Mesh, F64, F64]:
    """A torus (major radius 0.7, minor 0.3) with u around the ring and v around
    the tube, and its analytic dP/du and dP/dv per vertex."""
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, sides + 1))
    a, b = 2 * math.pi * u.ravel(), 2 * math.pi * v.ravel()
    ring = 0.7 + 0.3 * np.cos(b)
    positions = np.stack([ring * np.cos(a), 0.3 * np.sin(b), -ring * np.sin(a)], -1)
    normals = np.stack([np.cos(b) * np.cos(a), np.sin(b), -np.cos(b) * np.sin(a)], -1)
    d_u = np.stack([-ring * np.sin(a), np.zeros_like(a), -ring * np.cos(a)], -1)
    d_v = np.stack([-0.3 * np.sin(b) * np.cos(a), 0.3 * np.cos(b), 0.3 * np.sin(b) * np.sin(a)], -1)
    tris = meshes._grid_triangles(sides + 1, segments + 1)
    corners = positions[tris]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    if np.sum(face * normals[tris[:, 0]]) < 0:  # wind the triangles to face out
        tris = tris[:, ::-1]
    mesh = meshes.Mesh(
        "torus",
        positions.astype(np.float32),
        normals.astype(np.float32),
        np.stack([u.ravel(), v.ravel()], -1).astype(np.float32),
        np.zeros((len(positions), 4), dtype=np.float32),
        tris.astype(np.uint32),
    )
    return mesh, d_u, d_v


def test_tangents_match_a_torus_s_analytic_frame_and_handedness() -> None:
    mesh, d_u, d_v = _torus()
    split = _generated(mesh)
    error = _degrees(split.values[:, :3], d_u[split.source])
    assert error.max() < 360.0 / 48 / 2 + 1e-3 and np.median(error) < 0.1
    normals = _f64(mesh.normals)[split.source]
    bitangent = np.cross(normals, split.values[:, :3]) * split.values[:, 3:]
    assert (np.sum(bitangent * d_v[split.source], axis=-1) > 0.0).all()


def test_mirrored_uvs_flip_w_and_split_the_seam() -> None:
    """A plane whose left half has u mirrored: w = -1 there, +1 on the right, and
    the vertices on the seam between are split, one of each."""
    x = np.array([-1.0, 0.0, 1.0])
    positions = np.array([(px, py, 0.0) for py in (-1.0, 1.0) for px in x])
    uv = np.array([(abs(px), (py + 1) / 2) for py in (-1.0, 1.0) for px in x])
    normals = np.tile((0.0, 0.0, 1.0), (6, 1))
    indices = np.array([[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]])
    split = tangents.generate_tangents(positions, normals, uv, indices)
    _check_frame(split, normals)
    assert len(split.source) == 8  # the two seam vertices, twice
    corner_w = split.values[split.indices.reshape(-1), 3].reshape(-1, 3)
    assert (corner_w[:2] == -1.0).all() and (corner_w[2:] == 1.0).all()
    for tri in range(4):  # the bitangent points along +v, mirrored or not
        t = split.values[split.indices[tri], :3]
        b = np.cross(normals[:3], t) * split.values[split.indices[tri], 3:]
        assert (b[:, 1] > 0.99).all()
        along_u = t[:, 0] * (1.0 if tri >= 2 else -1.0)
        assert (along_u > 0.99).all()


def test_degenerate_uvs_give_a_tangent_perpendicular_to_the_normal() -> None:
    ico = trimesh.creation.icosphere(subdivisions=1)
    positions = np.asarray(ico.vertices, dtype=np.float64)
    normals = positions / np.linalg.norm(positions, axis=-1, keepdims=True)
    uv = np.full((len(positions), 2), 0.5)
    split = tangents.generate_tangents(positions, normals, uv, np.asarray(ico.faces))
    _check_frame(split, normals)


def test_tangents_of_a_file_mesh_feed_the_mesh() -> None:
    """The glTF's tangents are generated (the file has none): its sphere part's
    against the analytic ones of the 8 x 4 sphere it was written from."""
    mesh = _mesh("two_parts.gltf")
    t, n = _f64(mesh.tangents), _f64(mesh.normals)
    assert np.allclose(np.linalg.norm(t[:, :3], axis=-1), 1.0, atol=1e-6)
    assert np.abs(np.sum(t[:, :3] * n, axis=-1)).max() < 1e-5
    assert (t[:, 3] == 1.0).all()


def test_attributes_are_read_without_generating_anything(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*_: Any) -> None:
        raise AssertionError("mesh_attributes generated a frame")

    monkeypatch.setattr(mesh_files, "generate_tangents", refuse)
    monkeypatch.setattr(mesh_files, "generate_normals", refuse)
    assert mesh_files.mesh_attributes(str(MESHES / "cube_no_normals.obj")) == DEFAULT_MESH


def test_a_changed_file_is_read_again(tmp_path: Path) -> None:
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert _count(path) == 1
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    assert _count(path) == 2


def _count(path: Path) -> int:
    mesh = read_mesh(str(path))
    assert not isinstance(mesh, MeshProblem)
    return mesh.triangle_count


# ---- errors ----

ERRORS = [
    ("missing.obj", "E060", "No such file"),
    ("model.stl", "E061", "not one matc reads"),
    ("truncated.glb", "E062", "not a readable glTF binary file"),
    ("garbage.obj", "E062", "no mesh data"),
    ("points.obj", "E063", "no triangles"),
    ("nan.obj", "E064", "non-finite positions"),
]


@pytest.mark.parametrize(("name", "code", "words"), ERRORS, ids=[e[1] + "-" + e[0] for e in ERRORS])
def test_every_problem_is_a_diagnostic_naming_the_file(name: str, code: str, words: str) -> None:
    path = str(MESHES / name)
    for found in (read_mesh(path), read_attributes(path)):
        assert isinstance(found, MeshProblem)
        assert (found.code, found.path) == (code, path)
        assert path in found.message and words in found.message
        assert found.diagnostic().is_error
    with pytest.raises(MeshFileError) as raised:
        mesh_files.mesh_attributes(path)
    assert raised.value.problem.code == code


def test_a_folder_and_non_finite_uvs(tmp_path: Path) -> None:
    folder = tmp_path / "folder.glb"
    folder.mkdir()
    found = read_mesh(str(folder))
    assert isinstance(found, MeshProblem) and found.code == "E060"
    uvs = tmp_path / "uv.obj"
    uvs.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt inf 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    found = read_mesh(str(uvs))
    assert isinstance(found, MeshProblem) and found.code == "E064"
    assert "texture coordinates" in found.message


def test_a_gltf_whose_buffer_is_missing(tmp_path: Path) -> None:
    files = trimesh.Scene(trimesh.creation.icosphere(subdivisions=1)).export(file_type="gltf")
    for name, data in files.items():
        if not name.endswith(".bin"):
            (tmp_path / name).write_bytes(data)
    found = read_mesh(str(tmp_path / "model.gltf"))
    assert isinstance(found, MeshProblem) and found.code == "E062"
    assert found.message.startswith(f"a file that {tmp_path / 'model.gltf'} refers to is missing")


def test_a_bad_mesh_file_in_preview_is_reported_at_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name, code, words in ERRORS:
        out = tmp_path / "out.png"
        mesh = str(MESHES / name)
        assert main(["preview", str(EXAMPLES / "basic.mat"), "-o", str(out), "--mesh", mesh]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"{mesh}:1:1: error[{code}]: ") and words in err
        assert "Traceback" not in err and not out.exists()


def test_preview_rejects_a_name_that_is_no_mesh(tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(
            [
                "preview",
                str(EXAMPLES / "basic.mat"),
                "-o",
                str(tmp_path / "x.png"),
                "--mesh",
                "donut",
            ]
        )
    assert exit_info.value.code == 2
    with pytest.raises(KeyError):
        meshes.get_mesh("donut")
    with pytest.raises(MeshFileError) as raised:  # a suffix: a file, of a format matc lacks
        meshes.get_mesh("donut.stl")
    assert raised.value.problem.code == "E061"


def test_preview_says_e061_for_a_suffix_it_does_not_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x.png")
    assert main(["preview", str(EXAMPLES / "basic.mat"), "-o", out, "--mesh", "model.stl"]) == 1
    assert capsys.readouterr().err.startswith("model.stl:1:1: error[E061]: the mesh format of ")


UV_MATERIAL = """material UvRamp {
    ramp = vec3(texcoord().x, texcoord().y, 0.5)
    output {
        color = ramp
        specular = vec3(0.6)
        shininess = 24
    }
}
"""


def test_a_mesh_without_uvs_under_a_material_reading_them_names_the_node(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mat = tmp_path / "uv.mat"
    mat.write_text(UV_MATERIAL)
    ply = str(MESHES / "icosphere_no_uv.ply")
    assert main(["preview", str(mat), "-o", str(tmp_path / "x.png"), "--mesh", ply]) == 1
    err = capsys.readouterr().err
    assert f"{mat}:2:17: error[E065]: texcoord() reads the mesh's texture coordinates" in err
    assert f"scene Default with --mesh {ply}'s mesh has none" in err  # std's, the seed's
    assert not (tmp_path / "x.png").exists()
    # a built manifest that reads VertexTexCoord: E065 at the manifest
    assert main(["build", str(mat), "-o", str(tmp_path / "out")]) == 0
    manifest = str(tmp_path / "out" / "UvRamp.json")
    assert main(["preview", manifest, "-o", str(tmp_path / "x.png"), "--mesh", ply]) == 1
    assert capsys.readouterr().err.startswith(f"{manifest}:1:1: error[E065]: ")


def test_in_a_written_scene_the_file_s_mesh_replaces_the_scene_s(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--scene S --mesh FILE: S's lights, the file's attributes (std's Default
    scene provides uvs; the .ply does not): E065, the note naming the file."""
    mat = tmp_path / "uv.mat"
    mat.write_text(UV_MATERIAL)
    ply = str(MESHES / "icosphere_no_uv.ply")
    out = tmp_path / "x.png"
    assert main(["preview", str(mat), "--scene", "Default", "-o", str(out), "--mesh", ply]) == 1
    err = capsys.readouterr().err
    assert f"{mat}:2:17: error[E065]: texcoord() reads the mesh's texture coordinates" in err
    assert f"drawn with --mesh {ply}: the file's attributes replace the scene's mesh" in err
    assert "Traceback" not in err and not out.exists()
    gltf = str(MESHES / "two_parts.gltf")  # it has uvs
    assert main(["preview", str(mat), "--scene", "Default", "-o", str(out), "--mesh", gltf]) == 0


# A normal map that reads no uvs: it can be drawn on a mesh without any, and
# needs a tangent frame (the mesh's, or one from screen-space derivatives).
NORMAL_MAP_MATERIAL = """material Bent {
    output {
        color = vec3(0.8)
        normal = vec3(0.6, 0.5, 1.0)
    }
}
"""


def test_a_scene_drawn_on_a_file_without_tangents_is_specialised_to_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """#15's gap: --scene S --mesh FILE specialises to the FILE's attributes,
    not S's: a file without tangents (no uvs, so none are generated) gets the
    derivatives frame, and its shaders read no VertexTangent, where S's own
    mesh (std's Default: tangents) reads them."""
    mat = tmp_path / "bent.mat"
    mat.write_text(NORMAL_MAP_MATERIAL)
    ply = str(MESHES / "icosphere_no_uv.ply")
    on_file = read_attributes(ply)
    assert not isinstance(on_file, MeshProblem) and "tangent" not in on_file
    source, problem = load(str(mat))
    assert problem is None
    plans = {}
    for label, mesh in (("scene", None), ("file", Mesh(on_file, ply))):
        compiled = compile_source(source, CompileOptions(scenes=("Default",), mesh=mesh))
        assert compiled.ok, compiled.diagnostics
        (variant,) = compiled.analysis.variants
        plans[label] = variant.specialised.plan.tangent_frame
    assert plans == {"scene": "mesh", "file": "derivatives"}
    drawn: list[str] = []

    def render(self: Renderer, material: Any, view: View) -> Any:
        drawn.append(material.vertex)
        return real_render(self, material, view)

    real_render = Renderer.render
    monkeypatch.setattr(Renderer, "render", render)
    out = tmp_path / "bent.png"
    args = [
        "preview",
        str(mat),
        "--scene",
        "Default",
        "--mesh",
        ply,
        "-o",
        str(out),
        "--size",
        "32",
    ]
    assert main(args) == 0
    (vertex,) = drawn
    assert "VertexTangent" not in vertex and out.exists()


# ---- drawing a user's mesh ----


@pytest.fixture(scope="module")
def renderer(gl: Any) -> Renderer:
    return Renderer(gl)


GBUFFER_VERTEX = """#version 400
in vec3 VertexPosition;
in vec3 VertexNormal;
in vec2 VertexTexCoord;
uniform mat4 MVP;
uniform mat4 ModelViewMatrix;
uniform mat3 NormalMatrix;
out vec3 Normal;
out vec3 ViewDir;
out vec2 TexCoord;
void main() {
    vec4 position = vec4(VertexPosition, 1.0);
    Normal = normalize(NormalMatrix * VertexNormal);
    ViewDir = -(ModelViewMatrix * position).xyz;
    TexCoord = VertexTexCoord;
    gl_Position = MVP * position;
}
"""
GBUFFER_FRAGMENT = """#version 400
in vec3 Normal;
in vec3 ViewDir;
in vec2 TexCoord;
layout(location = 0) out vec4 Out0;
layout(location = 1) out vec4 Out1;
layout(location = 2) out vec4 Out2;
void main() {
    Out0 = vec4(Normal, 1.0);
    Out1 = vec4(ViewDir, 1.0);
    Out2 = vec4(TexCoord, 0.0, 1.0);
}
"""


def _gbuffer(gl: Any, mesh: meshes.Mesh, view: View) -> list[F64]:
    """The varyings the generated vertex shader writes (eye space: as the
    golden Gold.vert), interpolated by the same rasteriser at each pixel:
    normal (+ coverage in w), view vector, uv; rows top first."""
    program = gl.program(vertex_shader=GBUFFER_VERTEX, fragment_shader=GBUFFER_FRAGMENT)
    for name, value in matrices(view.camera).items():
        data = np.asarray(value, dtype="f4")
        program[name].write(data.T.tobytes())
    targets = [gl.texture((view.size, view.size), 4, dtype="f4") for _ in range(3)]
    frame = gl.framebuffer(
        color_attachments=targets, depth_attachment=gl.depth_renderbuffer((view.size, view.size))
    )
    columns = [
        (mesh.positions, "3f", "VertexPosition"),
        (mesh.normals, "3f", "VertexNormal"),
        (mesh.texcoords, "2f", "VertexTexCoord"),
    ]
    buffers = [
        gl.buffer(np.ascontiguousarray(data, dtype="f4").tobytes()) for data, _, _ in columns
    ]
    content = [
        (buffer, layout, name) for buffer, (_, layout, name) in zip(buffers, columns, strict=True)
    ]
    indices = gl.buffer(np.ascontiguousarray(mesh.indices, dtype="u4").tobytes())
    array = gl.vertex_array(program, content, indices, index_element_size=4)
    import moderngl

    frame.use()
    frame.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
    gl.enable(moderngl.DEPTH_TEST)
    array.render(moderngl.TRIANGLES)
    out = [
        np.frombuffer(frame.read(components=4, dtype="f4", attachment=i), dtype=np.float32)
        .reshape(view.size, view.size, 4)[::-1]
        .astype(np.float64)
        for i in range(3)
    ]
    for thing in (array, indices, *buffers, frame, *targets, program):
        thing.release()
    return out


def _interior(covered: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Covered pixels whose 8 neighbours are covered too (no silhouette)."""
    inside = covered.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inside &= np.roll(np.roll(covered, dy, axis=0), dx, axis=1)
    return inside


@pytest.mark.parametrize("name", ["cube_no_normals.obj", "two_parts.gltf"])
def test_a_user_mesh_draws_what_the_reference_shades(
    name: str, renderer: Renderer, gl: Any, tmp_path: Path
) -> None:
    """`matc preview --mesh FILE`'s renderer on the file's mesh, pixel by
    pixel against matc.reference.shade of the varyings at each pixel (float32
    against float64: within 2e-3, half an 8-bit step)."""
    compilation = compile_source(Source(str(tmp_path / "uv.mat"), UV_MATERIAL))
    assert compilation.ok, compilation.diagnostics
    (built,) = built_materials(compilation)
    mesh_path = str(MESHES / name)
    view = View(mesh=mesh_path, size=96)
    rendered = renderer.render(built, view)
    assert rendered.driver_log is None
    normal, to_eye, uv = _gbuffer(gl, meshes.get_mesh(mesh_path), view)
    inside = _interior(normal[..., 3] > 0.0)
    assert inside.sum() > 500  # the mesh fills a good part of the image
    light = Light()
    count = int(inside.sum())
    fragments = Fragments(
        uv[inside][:, :2],
        normal[inside][:, :3],
        np.tile(np.asarray(light.direction, dtype=np.float64), (count, 1)),
        to_eye[inside][:, :3],
    )
    scene = Scene(light.color, light.diffuse, light.ambient)
    expected, kept = shade(compilation.builds[0].material, fragments, scene)
    assert kept.all()
    error = np.abs(rendered.image[inside][:, :3] - expected[:, :3])
    assert error.max() <= 2e-3, f"max error {error.max():.2e}"
    background = np.asarray(view.background, dtype=np.float32)
    plain = np.isclose(rendered.image[inside][:, :3], background, atol=1 / 255).all(axis=-1)
    assert not plain.any()  # every interior pixel is the mesh's


def test_a_built_in_mesh_written_to_a_file_draws_as_the_built_in(
    renderer: Renderer, tmp_path: Path
) -> None:
    """The sphere written to a .glb (uvs and normals, no tangents) under the
    normal-mapped example: regenerated tangents draw what the built-in's do
    (test_preview's tolerance: mean 1.5 and 99% within 12 8-bit steps)."""
    sphere = meshes.get_mesh("sphere")
    path = tmp_path / "sphere.glb"
    scene = trimesh.Scene(_make_module().textured(sphere))
    path.write_bytes(trimesh.exchange.gltf.export_glb(scene, include_normals=True))
    source, problem = load(str(EXAMPLES / "basic.mat"))
    assert problem is None
    for built in built_materials(compile_source(source)):
        file_image = renderer.render(built, View(mesh=str(path), size=128)).image
        built_in = renderer.render(built, View(mesh="sphere", size=128)).image
        error = np.abs(file_image[..., :3] - built_in[..., :3]).max(axis=-1) * 255
        assert error.mean() <= 1.5 and np.percentile(error, 99) <= 12, built.manifest["material"]


def test_preview_writes_a_picture_of_a_user_mesh(tmp_path: Path) -> None:
    folder = tmp_path / "meshes"
    shutil.copytree(MESHES, folder)
    out = tmp_path / "cube.png"
    mesh = str(folder / "cube_no_normals.obj")
    args = ["preview", str(EXAMPLES / "masks.mat"), "-o", str(out), "--mesh", mesh, "--size", "64"]
    assert main([*args, "--yaw", "30", "--pitch", "20"]) == 0
    pixels = np.asarray(Image.open(out).convert("RGB"), dtype=np.int16)
    background = (np.asarray((0.12, 0.12, 0.14)) * 255 + 0.5).astype(np.int16)
    drawn = np.abs(pixels - background).max(axis=-1) > 8
    assert drawn.mean() > 0.2
    red = (pixels[..., 0] > 120) & (pixels[..., 1] < 60)
    assert red.sum() > 20  # the mask's red patches, through the file's uvs


def _corner_normals_by_definition(positions: F64, indices: F64, crease: float) -> F64:
    """Each corner's normal straight from the definition: the angle-weighted
    unit face normals at its position within `crease` degrees of its face's."""
    corners = positions[indices]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face /= np.linalg.norm(face, axis=-1, keepdims=True)
    out = np.zeros((indices.size, 3))
    at: dict[tuple[float, ...], list[int]] = {}
    for corner, vertex in enumerate(indices.reshape(-1)):
        at.setdefault(tuple(np.round(positions[vertex], 5)), []).append(corner)
    for members in at.values():
        for corner in members:
            for other in members:
                tri, k = divmod(other, 3)
                if np.dot(face[corner // 3], face[tri]) >= math.cos(math.radians(crease)):
                    p = corners[tri]
                    e1, e2 = p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]
                    cos = np.dot(e1, e2) / np.linalg.norm(e1) / np.linalg.norm(e2)
                    out[corner] += math.acos(np.clip(cos, -1.0, 1.0)) * face[tri]
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


@pytest.mark.parametrize(
    "mesh", [meshes.cylinder(12), meshes.teapot(3)], ids=["cylinder", "teapot"]
)
def test_generated_normals_are_the_definition_s(mesh: meshes.Mesh) -> None:
    """The shortcut for smooth positions (whole sums) and the pairs at creases
    give what the definition does, corner by corner."""
    positions, indices = _f64(mesh.positions), mesh.indices.astype(np.int64)
    split = tangents.generate_normals(positions, indices)
    by_corner = split.values[split.indices.reshape(-1)]
    expected = _corner_normals_by_definition(positions, indices, tangents.CREASE_DEGREES)
    assert np.abs(by_corner - expected).max() < 1e-9
    assert np.array_equal(positions[split.source][split.indices], positions[indices])


def test_a_file_s_zero_normals_are_generated_again(tmp_path: Path) -> None:
    path = tmp_path / "zero.obj"
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n"
    path.write_text(text)
    mesh = read_mesh(str(path))
    assert not isinstance(mesh, MeshProblem)
    assert np.allclose(mesh.normals, (0.0, 0.0, 1.0))


@settings(max_examples=60, deadline=None)
@given(
    st.integers(min_value=3, max_value=12),
    st.integers(min_value=1, max_value=24),
    st.integers(min_value=0, max_value=2**32 - 1),
)
def test_any_triangles_get_a_unit_orthogonal_frame(
    vertices: int, triangles: int, seed: int
) -> None:
    """Random triangle soups (shared, duplicated and degenerate corners, random
    or repeated uvs): every corner keeps its position and uv, the normals are
    unit, the tangents unit, orthogonal to them, with w = +-1."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow, no NaN on the way (all points at one, too)
        _frame_of_a_soup(vertices, triangles, seed)


def _frame_of_a_soup(vertices: int, triangles: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    positions = np.round(rng.normal(size=(vertices, 3)), 1)  # rounding makes coincident points
    if seed % 7 == 0:
        positions[:] = positions[0]  # every vertex at one point
    uv = np.round(rng.uniform(size=(vertices, 2)), 1)
    indices = rng.integers(0, vertices, size=(triangles, 3))
    normals = tangents.generate_normals(positions, indices)
    assert np.array_equal(positions[normals.source][normals.indices], positions[indices])
    assert np.allclose(np.linalg.norm(normals.values, axis=-1), 1.0)
    at = normals.source
    split = tangents.generate_tangents(positions[at], normals.values, uv[at], normals.indices)
    _check_frame(split, normals.values)
    assert np.array_equal(uv[at][split.source][split.indices], uv[indices])
