"""The user's own meshes: a .obj, .glb, .gltf or .ply file as a preview `Mesh`.

trimesh reads the file (imported only here, and only when a file is read).
A file that holds a scene (a glTF with nodes) is flattened: every triangle
mesh in it, placed by its node's transform, becomes one indexed mesh. What
the file lacks is generated (`matc.preview.tangents`): normals where a part
has none (or has a zero or non-finite one), tangents wherever the whole mesh
has texture coordinates. A mesh without texture coordinates provides none,
nor tangents: its `texcoords` are zeros and its tangents some unit vector
perpendicular to the normal, and its `attributes` (matc.ir.scene's
MESH_ATTRIBUTES keys) say so. trimesh reads glTF's TEXCOORD_0 only on a
primitive with a material, and neither TANGENT nor TEXCOORD_1: glTF tangents
are always generated (MikkTSpace, as glTF asks of a file without them).

The mesh is fitted to the preview's framing, as the built-in meshes are:
its bounding box centred at the origin, scaled so its farthest vertex lies at
radius 1. Texture coordinates keep OpenGL's orientation (v up; trimesh turns
glTF's v down over) and are not clamped.

Every problem is a `MeshProblem` (a diagnostic's code and message naming the
file), never a traceback: E060 a file that cannot be read, E061 a format
matc does not read, E062 a file the library cannot parse, E063 no triangles,
E064 non-finite values.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from matc.diagnostics import Diagnostic
from matc.preview.meshes import Mesh
from matc.preview.tangents import Split, generate_normals, generate_tangents, perpendicular
from matc.syntax.source import NO_SPAN, Span

if TYPE_CHECKING:
    from matc.ir.scene import Mesh as SceneMesh
    from matc.ir.scene import Scene

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

# suffix: (trimesh's file type, the format's name in messages)
FORMATS: dict[str, tuple[str, str]] = {
    ".obj": ("obj", "OBJ"),
    ".glb": ("glb", "glTF binary"),
    ".gltf": ("gltf", "glTF"),
    ".ply": ("ply", "PLY"),
}


@dataclass(frozen=True)
class MeshProblem:
    code: str  # E060-E064
    path: str
    message: str  # names the file

    def diagnostic(self, span: Span = NO_SPAN) -> Diagnostic:
        """At `span` of the file that names the mesh (a scene), or 1:1 of the mesh file."""
        return Diagnostic(self.code, span, self.message)


class MeshFileError(ValueError):
    """For callers that cannot take a MeshProblem back (matc.preview.meshes.get_mesh)."""

    def __init__(self, problem: MeshProblem) -> None:
        super().__init__(problem.message)
        self.problem = problem


@dataclass(frozen=True, eq=False)
class Part:
    """One triangle mesh of the file, in the file's units, placed."""

    positions: F64  # (n, 3)
    indices: I64  # (m, 3)
    normals: F64 | None  # (n, 3) as the file has them, or None
    texcoords: F64 | None  # (n, 2), or None
    colors: bool  # the file gives it per-vertex colours


def is_mesh_file(name: str) -> bool:
    """A name `--mesh` reads as a file, not a built-in mesh: one with a suffix
    (one matc does not read is then E061) or a folder."""
    return bool(os.path.splitext(name)[1]) or os.sep in name or "/" in name


@dataclass(frozen=True)
class _Failure:
    """A problem before it is told which name the user gave the file."""

    code: str
    lead: str  # the message is lead, the file's name, then tail
    tail: str = ""

    def named(self, path: str) -> MeshProblem:
        return MeshProblem(self.code, path, f"{self.lead} {path}{self.tail}")


def read_mesh(path: str) -> Mesh | MeshProblem:
    """The file as a preview mesh, its frame completed, or what is wrong with it."""
    stamp = _stamp(path)
    built = stamp if isinstance(stamp, _Failure) else _built(*stamp)
    return built.named(path) if isinstance(built, _Failure) else built


def read_parts(path: str) -> tuple[Part, ...] | MeshProblem:
    """The file's triangle meshes, placed, in its own units: nothing generated."""
    stamp = _stamp(path)
    parts = stamp if isinstance(stamp, _Failure) else _parts(*stamp)
    return parts.named(path) if isinstance(parts, _Failure) else parts


def read_attributes(path: str) -> frozenset[str] | MeshProblem:
    """What the file provides, MESH_ATTRIBUTES keys (generated normals and
    tangents included), without generating anything."""
    parts = read_parts(path)
    return parts if isinstance(parts, MeshProblem) else attributes_of(parts)


def mesh_attributes(path: str) -> frozenset[str]:
    """read_attributes, raising MeshFileError (its `.problem`) for a bad file."""
    found = read_attributes(path)
    if isinstance(found, MeshProblem):
        raise MeshFileError(found)
    return found


def load_mesh(path: str) -> Mesh:
    """read_mesh, raising MeshFileError (its `.problem`) for a bad file."""
    found = read_mesh(path)
    if isinstance(found, MeshProblem):
        raise MeshFileError(found)
    return found


def attributes_of(parts: tuple[Part, ...]) -> frozenset[str]:
    """A part without uvs (or colours) leaves the whole mesh without them."""
    found = {"normal"}
    if all(part.texcoords is not None for part in parts):
        found |= {"texcoord", "tangent"}
    if all(part.colors for part in parts):
        found.add("color")
    return frozenset(found)


# ---- reading ----

Stamp = tuple[str, int, int]  # real path, mtime in ns, size: a changed file is read again


def _stamp(path: str) -> Stamp | _Failure:
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in FORMATS:
        known = ", ".join(FORMATS)
        return _Failure("E061", "the mesh format of", f" is not one matc reads ({known})")
    try:
        with open(path, "rb"):
            pass
        info = os.stat(path)
    except OSError as error:
        return _Failure("E060", "cannot read the mesh file", f": {error.strerror or error}")
    return os.path.realpath(path), info.st_mtime_ns, info.st_size


@functools.lru_cache(maxsize=8)
def _parts(path: str, mtime: int, size: int) -> tuple[Part, ...] | _Failure:
    del mtime, size  # the cache's key only
    scene = _load_scene(path)
    if isinstance(scene, _Failure):
        return scene
    if not scene.geometry:
        return _Failure("E062", "no mesh data in", f" (is it {_kind(path)}?)")
    read = (_part(scene, node) for node in scene.graph.nodes_geometry)
    parts = tuple(part for part in read if part is not None and part.indices.size)
    if not parts:
        return _Failure("E063", "no triangles in the mesh file", " (only points or lines)")
    return _finite(parts) or parts


def _load_scene(path: str) -> Any:
    import trimesh

    file_type = FORMATS[os.path.splitext(path)[1].lower()][0]
    try:  # process=False: the file's vertices as written, none merged or dropped
        return trimesh.load_scene(path, file_type=file_type, process=False)
    except FileNotFoundError as error:  # a .gltf's buffer or image beside it
        return _Failure("E062", "a file that", f" refers to is missing: {error.args[0]}")
    except Exception as error:  # the library's own parse errors: any type
        detail = str(error).strip() or type(error).__name__
        return _Failure("E062", f"not a readable {_kind(path)} file:", f" ({detail})")


def _kind(path: str) -> str:
    return FORMATS[os.path.splitext(path)[1].lower()][1]


def _part(scene: Any, node: str) -> Part | None:
    """A node of the scene's graph, its geometry placed by the node's transform
    (None: not triangles). trimesh's own flattening (Scene.dump) copies the
    geometry and loses the file's normals, so the transform is applied here."""
    import trimesh

    transform, name = scene.graph[node]
    geometry = scene.geometry[name]
    if not isinstance(geometry, trimesh.Trimesh):
        return None  # a point cloud or a path: nothing to shade
    place = np.asarray(transform, dtype=np.float64)
    positions = np.asarray(geometry.vertices, dtype=np.float64).reshape(-1, 3)
    positions = positions @ place[:3, :3].T + place[:3, 3]
    indices = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
    if np.linalg.det(place[:3, :3]) < 0.0:  # a mirroring node: keep the front faces front
        indices = indices[:, ::-1]
    # trimesh computes vertex_normals on first read; only a cached one came from the file
    normals = geometry.vertex_normals if "vertex_normals" in geometry._cache else None
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64) @ np.linalg.inv(place[:3, :3])
    visual: Any = geometry.visual
    kind = getattr(visual, "kind", None)
    uv = getattr(visual, "uv", None) if kind == "texture" else None
    colors = kind == "vertex" or "color" in getattr(visual, "vertex_attributes", {})
    return Part(
        positions,
        indices,
        _per_vertex(normals, positions.shape[0], 3),
        _per_vertex(uv, positions.shape[0], 2),
        bool(colors),
    )


def _per_vertex(values: Any, count: int, width: int) -> F64 | None:
    if values is None:
        return None
    array = np.asarray(values, dtype=np.float64)
    return array.reshape(-1, width) if array.size == count * width else None


def _finite(parts: tuple[Part, ...]) -> _Failure | None:
    for what, arrays in (
        ("positions", [p.positions for p in parts]),
        ("texture coordinates", [p.texcoords for p in parts if p.texcoords is not None]),
    ):
        if not all(np.isfinite(a).all() for a in arrays):
            return _Failure("E064", f"non-finite {what} (NaN or infinity) in", "")
    if any(part.indices.min() < 0 or part.indices.max() >= len(part.positions) for part in parts):
        return _Failure("E062", "a triangle refers to a vertex that is not there in", "")
    return None


# ---- completing the frame ----


@functools.lru_cache(maxsize=4)
def _built(path: str, mtime: int, size: int) -> Mesh | _Failure:
    parts = _parts(path, mtime, size)
    if isinstance(parts, _Failure):
        return parts
    return _mesh(os.path.basename(path), parts)


def _with_normals(part: Part) -> tuple[F64, F64, F64 | None, I64]:
    """positions, unit normals, uvs, triangles: the file's normals, else generated."""
    if part.normals is not None:
        length = np.linalg.norm(part.normals, axis=-1, keepdims=True)
        if np.isfinite(part.normals).all() and (length > 1e-12).all():
            return part.positions, part.normals / length, part.texcoords, part.indices
    split = generate_normals(part.positions, part.indices)
    uv = None if part.texcoords is None else part.texcoords[split.source]
    return part.positions[split.source], split.values, uv, split.indices


def _mesh(name: str, parts: tuple[Part, ...]) -> Mesh:
    framed = [_with_normals(part) for part in parts]
    attributes = attributes_of(parts)
    offsets = np.cumsum([0] + [len(f[0]) for f in framed[:-1]])
    positions = np.concatenate([f[0] for f in framed])
    normals = np.concatenate([f[1] for f in framed])
    indices = np.concatenate([f[3] + offset for f, offset in zip(framed, offsets, strict=True)])
    if "texcoord" in attributes:
        texcoords = np.concatenate([f[2] for f in framed if f[2] is not None])
        split: Split = generate_tangents(positions, normals, texcoords, indices)
        positions, normals, texcoords = (a[split.source] for a in (positions, normals, texcoords))
        tangents, indices = split.values, split.indices
    else:
        texcoords = np.zeros((len(positions), 2))
        tangents = np.concatenate([perpendicular(normals), np.ones((len(normals), 1))], axis=1)
    return Mesh(
        name,
        np.ascontiguousarray(_fitted(positions), dtype=np.float32),
        np.ascontiguousarray(normals, dtype=np.float32),
        np.ascontiguousarray(texcoords, dtype=np.float32),
        np.ascontiguousarray(tangents, dtype=np.float32),
        np.ascontiguousarray(indices, dtype=np.uint32),
        attributes,
    )


def _fitted(positions: F64) -> F64:
    """Centred on the bounding box, the farthest vertex at radius 1."""
    centred = positions - 0.5 * (positions.min(axis=0) + positions.max(axis=0))
    radius = float(np.sqrt(np.max(np.sum(centred * centred, axis=-1))))
    fitted: F64 = centred / radius if radius > 0.0 else centred
    return fitted


def seed_mesh_diagnostics(typed: Sequence[Any], on_file: SceneMesh) -> list[Diagnostic]:
    """What the checked materials (`Analysis.typed`) read that a mesh file
    lacks, where no written scene was specialised to it (`matc preview --mesh
    FILE`, `matc view --mesh FILE` with no scene picked): E065 and E066,
    matc.specialise's rule, in the seed's scene (std/scenes.mat's Default)
    with the file's mesh in place of its own, named so the message says which."""
    from dataclasses import replace

    from matc.specialise import specialise

    seed = _seed_scene()
    named = replace(seed, name=f"{seed.name} with --mesh {on_file.path}", mesh=on_file)
    return [d for t in typed if t is not None for d in specialise(t, named).diagnostics]


def _seed_scene() -> Scene:
    """What a build without --scene is lit by: std/scenes.mat's Default (the
    seed's scene), its spans cleared (they are the std file's, and a report
    is printed with the material's sources)."""
    from dataclasses import replace

    import matc
    from matc.driver import analyse, load
    from matc.ir.scene import STD_SCENES

    source, problem = load(os.path.join(os.path.dirname(matc.__file__), STD_SCENES))
    assert problem is None, problem  # the package's own file
    default = next(scene for scene in analyse(source).scenes if scene.name == "Default")
    return replace(default, span=NO_SPAN)
