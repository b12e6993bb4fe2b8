"""Writes the test meshes of tests/test_mesh_files.py beside this file (tiny, committed):

    .venv/bin/python tests/meshes/make.py

- cube_no_normals.obj: the preview's cube with its uvs but no normals (creases to keep);
- two_parts.gltf: the preview's plane and a coarse uv sphere, each placed by a node's
  transform (a rotation and a translation), with uvs and normals, no tangents;
- icosphere_no_uv.ply: an icosphere with neither uvs nor normals;
- truncated.glb, garbage.obj, points.obj, nan.obj: broken files, one per diagnostic.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent / "compiler"))

from matc.preview import meshes  # noqa: E402

# Where two_parts.gltf puts its two meshes (tests/test_mesh_files.py reads these).
PLANE_PLACE = trimesh.transformations.compose_matrix(
    angles=(0.0, np.radians(30.0), 0.0), translate=(-1.5, 0.0, 0.0)
)
SPHERE_PLACE = trimesh.transformations.compose_matrix(
    angles=(np.radians(90.0), 0.0, 0.0), translate=(1.5, 0.5, 0.0)
)


def obj_without_normals(mesh: meshes.Mesh) -> str:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.positions]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in mesh.texcoords]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in tri) for tri in mesh.indices]
    return "\n".join(lines) + "\n"


def textured(mesh: meshes.Mesh) -> trimesh.Trimesh:
    """A trimesh with the mesh's uvs and normals; a material, without which trimesh's
    glTF reader drops TEXCOORD_0."""
    visual = trimesh.visual.TextureVisuals(
        uv=np.asarray(mesh.texcoords, dtype=np.float64),
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=[200, 180, 160, 255]),
    )
    out = trimesh.Trimesh(
        vertices=np.asarray(mesh.positions, dtype=np.float64),
        faces=np.asarray(mesh.indices, dtype=np.int64),
        vertex_normals=np.asarray(mesh.normals, dtype=np.float64),
        visual=visual,
        process=False,
    )
    return out


def two_parts() -> bytes:
    scene = trimesh.Scene()
    scene.add_geometry(textured(meshes.plane()), node_name="plane", transform=PLANE_PLACE)
    sphere = textured(meshes.uv_sphere(8, 4))
    scene.add_geometry(sphere, node_name="sphere", transform=SPHERE_PLACE)
    files = trimesh.exchange.gltf.export_gltf(scene, include_normals=True, embed_buffers=True)
    return bytes(files["model.gltf"])


def main() -> None:
    (HERE / "cube_no_normals.obj").write_text(obj_without_normals(meshes.cube()))
    (HERE / "two_parts.gltf").write_bytes(two_parts())
    ico = trimesh.creation.icosphere(subdivisions=1)
    ply = trimesh.exchange.ply.export_ply(ico, encoding="ascii", include_attributes=False)
    (HERE / "icosphere_no_uv.ply").write_bytes(ply)
    glb = trimesh.exchange.gltf.export_glb(trimesh.Scene(textured(meshes.plane())))
    (HERE / "truncated.glb").write_bytes(glb[: len(glb) // 2])
    (HERE / "garbage.obj").write_text("this is not a mesh\n\x00\x01 nor is this\n")
    (HERE / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    (HERE / "nan.obj").write_text("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n")


if __name__ == "__main__":
    main()
