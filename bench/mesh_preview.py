"""A user's mesh in `matc preview` (not a test): a generated 100,000-triangle
torus with uvs, written to a temporary .glb (with normals) and .obj (without:
its normals are generated), then per file the load (trimesh's parse and the
flattening), the normal generation (the .obj), the tangent generation, the
whole frame completion (`mesh_files.read_mesh`, cold), and the first frame of
`matc preview m.mat --mesh FILE` run in-process (compile, GL context, mesh,
render, PNG), against the same command on the built-in sphere. Each figure
is the fastest of `--runs` cold runs (every file read again): on a shared
machine, the least disturbed.

    .venv/bin/python bench/mesh_preview.py [--runs 5] [--triangles 100000] [--size 512]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "compiler"))

from matc.cli import main as matc  # noqa: E402
from matc.preview import mesh_files, tangents  # noqa: E402

MATERIAL = ROOT / "examples" / "basic.mat"  # a normal map: tangents are read


def torus(triangles: int) -> trimesh.Trimesh:
    """A torus of about `triangles` triangles, u around the ring, v around the tube."""
    sides = max(3, round(math.sqrt(triangles / 2 / 2.5)))
    segments = max(3, round(triangles / 2 / sides))
    u, v = np.meshgrid(np.linspace(0, 1, segments + 1), np.linspace(0, 1, sides + 1))
    a, b = 2 * math.pi * u.ravel(), 2 * math.pi * v.ravel()
    ring = 0.7 + 0.3 * np.cos(b)
    positions = np.stack([ring * np.cos(a), 0.3 * np.sin(b), -ring * np.sin(a)], -1)
    normals = np.stack([np.cos(b) * np.cos(a), np.sin(b), -np.cos(b) * np.sin(a)], -1)
    r, c = np.meshgrid(np.arange(sides), np.arange(segments), indexing="ij")
    bl = (r * (segments + 1) + c).ravel()
    br, tl = bl + 1, bl + segments + 1
    faces = np.concatenate([np.stack([bl, tl + 1, br], -1), np.stack([bl, tl, tl + 1], -1)])
    visual = trimesh.visual.TextureVisuals(
        uv=np.stack([u.ravel(), v.ravel()], -1),
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=[200, 200, 200, 255]),
    )
    return trimesh.Trimesh(positions, faces, vertex_normals=normals, visual=visual, process=False)


def write(mesh: trimesh.Trimesh, folder: Path) -> dict[str, Path]:
    glb = folder / "torus.glb"
    glb.write_bytes(trimesh.exchange.gltf.export_glb(trimesh.Scene(mesh), include_normals=True))
    obj = folder / "torus.obj"
    obj.write_text(trimesh.exchange.obj.export_obj(mesh, include_normals=False))
    return {"glb": glb, "obj": obj}


def cold() -> None:
    """Forget every file read, so the next read parses again."""
    mesh_files._parts.cache_clear()
    mesh_files._built.cache_clear()


def best_ms(action: Callable[[], Any], runs: int) -> float:
    samples = []
    for _ in range(runs):
        cold()
        started = time.perf_counter()
        action()
        samples.append(time.perf_counter() - started)
    return min(samples) * 1000.0


def frame_parts(path: Path) -> tuple[Any, ...]:
    """What read_mesh generates from, as it does: the file's normals, or generated."""
    parts = mesh_files.read_parts(str(path))
    assert not isinstance(parts, mesh_files.MeshProblem), parts
    return parts


def measure(name: str, path: Path, runs: int, size: int, out: Path) -> None:
    parts = frame_parts(path)
    (part,) = parts
    load = best_ms(lambda: frame_parts(path), runs)
    normals = "-"
    if part.normals is None:
        ms = best_ms(lambda: tangents.generate_normals(part.positions, part.indices), runs)
        normals = f"{ms:8.0f}"
    positions, unit, uv, indices = mesh_files._with_normals(part)
    assert uv is not None
    tangent = best_ms(lambda: tangents.generate_tangents(positions, unit, uv, indices), runs)
    whole = best_ms(lambda: mesh_files.read_mesh(str(path)), runs)
    args = ["preview", str(MATERIAL), "-o", str(out), "--mesh", str(path), "--size", str(size)]
    first = best_ms(lambda: matc(args), runs)
    mesh = mesh_files.load_mesh(str(path))
    print(
        f"{name:<5} {path.stat().st_size / 1e6:6.1f} {mesh.triangle_count:>9,} "
        f"{mesh.vertex_count:>9,} {load:8.0f} {normals:>8} {tangent:8.0f} {whole:8.0f} "
        f"{first:10.0f}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--triangles", type=int, default=100_000)
    parser.add_argument("--size", type=int, default=512)
    options = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        files = write(torus(options.triangles), Path(folder))
        out = Path(folder) / "frame.png"
        print(f"matc preview {MATERIAL.name} --mesh FILE at {options.size} x {options.size}, ms:")
        print("file    MB triangles  vertices     load  normals tangents    frame first-frame")
        for name, path in files.items():
            measure(name, path, options.runs, options.size, out)
        args = ["preview", str(MATERIAL), "-o", str(out), "--size", str(options.size)]
        sphere = best_ms(lambda: matc(args), options.runs)
        print(f"built-in sphere (2,048 triangles), first frame: {sphere:.0f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
