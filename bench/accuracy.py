"""Accuracy of the GPU preview against a float64 reference (a benchmark, not a test).

    .venv/bin/python bench/accuracy.py            # full run: 256 x 256, ~5-8 minutes on 2 cores
    .venv/bin/python bench/accuracy.py --quick    # smoke run: 5 cases at 64 x 64, under a minute
    .venv/bin/python bench/accuracy.py --only Gold --size 128

Two parts (see bench/README.md):

1. arithmetic: each material's generated fragment shader on 4,096 random
   fragments in the fragment harness (tests/fragment_harness.py) against
   matc.reference.shade on the very same float32 inputs, as
   tests/test_reference.py does: the error of float32 shading alone, for the
   default build and for -O0, with float textures and with 8-bit textures
   (what the preview uploads).
2. images: every example material on the sphere, and a glossy material with
   shininess 1,000 and 10,000 on the sphere and the teapot, rendered by the
   preview renderer (matc.preview.render) at 1, 4, 16 and 64 samples per pixel
   and compared with a 256-samples-per-pixel float64 reference image. The
   reference: the mesh's per-vertex varyings are computed in float64 exactly
   as the generated vertex shader computes them (eye-space normal and view
   vector, or the light and view vectors in tangent space), the GPU only
   rasterises and interpolates them into float32 G-buffers at 16 x 16 samples
   per pixel, and every sample is shaded with matc.reference.shade in float64,
   composited as the renderer's depth test and blending would, and averaged.

Errors are in 8-bit steps (|gpu - reference| x 255) on R, G and B of the float
images, before any 8-bit rounding. The exit status is always 0.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import statistics
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from fragment_harness import load_images, report_error, run_fragments  # noqa: E402
from test_reference import MASK_BAND, random_fragments  # noqa: E402

from matc.driver import CompileOptions, MaterialBuild, compile_source, load  # noqa: E402
from matc.preview.meshes import Mesh, get_mesh  # noqa: E402
from matc.preview.render import BuiltMaterial, Renderer, View, matrices  # noqa: E402
from matc.preview.session import built_materials  # noqa: E402
from matc.preview.textures import load as load_texture  # noqa: E402
from matc.reference import Fragments, Scene, fields, shade  # noqa: E402
from matc.syntax.source import Source  # noqa: E402

F64 = npt.NDArray[np.float64]
SAMPLES = (1, 4, 16, 64)  # per pixel, the rows of each table
O0_SAMPLES = 16  # the -O0 row is rendered at this many samples
REFERENCE_GRID = 16  # 16 x 16 = 256 reference samples per pixel
TILE_PIXELS = 64  # the reference is rasterised in tiles of 64 x 64 pixels
MAX_LAYERS = 8  # depth peeling, for masked and translucent materials
JUMP = 16.0  # depth_jumps: an occlusion edge inside a pixel
FRAGMENTS = 4096  # random fragments per material in the arithmetic part
STEP = 255.0  # one 8-bit step

STIFF = """// The stiff case: a narrow highlight, n_dot_h ** {shininess}.
material Glossy{shininess} {{
    param base: vec3 = vec3(0.6, 0.12, 0.1)
    output {{
        color = base
        specular = vec3(1.0)
        shininess = {shininess}
    }}
}}
"""


@dataclass
class Material:
    label: str
    build: MaterialBuild  # the default (optimised) build
    built: BuiltMaterial
    build_o0: MaterialBuild  # -O0
    built_o0: BuiltMaterial


def compiled(source: Source) -> list[Material]:
    fast = compile_source(source)
    slow = compile_source(source, CompileOptions(optimise=False))
    assert fast.ok and slow.ok, fast.diagnostics
    name = Path(source.path).name
    return [
        Material(f"{name}:{b.material.ir.name}", b, m, b0, m0)
        for b, m, b0, m0 in zip(
            fast.builds, built_materials(fast), slow.builds, built_materials(slow), strict=True
        )
    ]


def all_materials() -> tuple[list[Material], list[Material]]:
    examples = []
    for path in sorted((ROOT / "examples").glob("*.mat")):
        source, problem = load(str(path))
        assert problem is None, problem
        examples += compiled(source)
    stiff = []
    for shininess in (1000, 10000):
        name = str(ROOT / "bench" / f"glossy{shininess}.mat")  # never written
        stiff += compiled(Source(name, STIFF.format(shininess=shininess)))
    return examples, stiff


def texture_paths(build: MaterialBuild) -> dict[str, str]:
    """{path as the .mat writes it: file on disk}."""
    samplers = build.shaders.interface.samplers
    return {s.path: disk for s, disk in zip(samplers, build.textures, strict=True)}


# ---------------------------------------------------------------------------
# 1. Arithmetic: the fragment shader against reference.shade at identical inputs
# ---------------------------------------------------------------------------


def arithmetic_error(ctx: Any, build: MaterialBuild, scene: Scene, label: str) -> dict[str, Any]:
    """As tests/test_reference.py: random fragments (rounded to float32), both
    sides, compared where both keep the fragment."""
    fragments = random_fragments(np.random.default_rng(sum(label.encode())), FRAGMENTS)
    gpu, written = run_fragments(ctx, build.shaders, fragments, scene)
    ref, kept = shade(build.material, fragments, scene)
    settled = np.ones(fragments.count, dtype=bool)
    if build.material.ir.blend == "masked":
        alpha = fields(build.material, fragments, scene)["alpha"][:, 0]
        cutoff = float(np.float32(build.material.ir.cutoff or 0.0))
        settled = ~(np.abs(alpha - cutoff) < MASK_BAND)
    report = report_error(gpu[:, :3], ref[:, :3], written & kept)
    report["mask_disagree"] = int(((written != kept) & settled).sum())
    return report


def print_arithmetic(ctx: Any, materials: list[Material]) -> None:
    print(
        f"\n1. Arithmetic error: fragment shader (GPU, float32) vs matc.reference.shade (float64)"
        f"\n   on the same {FRAGMENTS} random float32 fragments (tests/test_reference.py's"
        "\n   distribution); R, G, B; 8-bit steps. 'float tex': textures uploaded as float32"
        "\n   (only the arithmetic differs); '8-bit tex': uploaded as 8-bit, as the preview does"
        "\n   (adds the driver's filtering precision). Guarded math cannot be turned off: every"
        "\n   node's defined result is part of the language, so -O0 (no passes) is the only"
        "\n   other build."
    )
    head = "max / RMS float tex"
    print(f"   {'material':28} {'build':5} {'kept':>9}  {head:>21}  {'max / RMS 8-bit tex':>21}")
    for material in materials:
        paths = texture_paths(material.build)
        float_scene = Scene(textures=load_images(paths))
        byte_scene = Scene(textures={p: load_texture(d).rgba for p, d in paths.items()})
        for tag, build in (("-O", material.build), ("-O0", material.build_o0)):
            cells = []
            kept = ""
            for scene in (float_scene, byte_scene) if paths else (float_scene,):
                r = arithmetic_error(ctx, build, scene, material.label)
                cells.append(f"{max(r['max_8bit']):9.2e} / {max(r['rms_8bit']):9.2e}")
                kept = f"{r['count']:4}/{FRAGMENTS}"
                if r["mask_disagree"]:
                    cells[-1] += f" ({r['mask_disagree']} masks differ)"
            if len(cells) == 1:
                cells.append(f"{'(no textures)':>21}")
            print(f"   {material.label:28} {tag:5} {kept:>9}  {cells[0]:>21}  {cells[1]:>21}")


# ---------------------------------------------------------------------------
# 2. The float64 reference image
# ---------------------------------------------------------------------------

GBUFFER_VERTEX = """#version 400
// Rasterise and interpolate varyings computed on the host in float64.
in vec3 VertexPosition;
in vec2 VertexTexCoord;
in vec3 VaryingA;  // eye space: Normal; tangent space: LightDirStaticTan
in vec3 VaryingB;  // eye space: ViewDir; tangent space: ViewDirTan
uniform mat4 MVP;
out vec2 TexCoord;
out vec3 A;
out vec3 B;
void main() {
    vec4 position = vec4(VertexPosition, 1.0);  // as the generated vertex shader
    TexCoord = VertexTexCoord;
    A = VaryingA;
    B = VaryingB;
    gl_Position = MVP * position;
}
"""
GBUFFER_FRAGMENT = """#version 400
in vec2 TexCoord;
in vec3 A;
in vec3 B;
uniform sampler2D Nearer;  // depth of the layer peeled before (-1: none yet, 2: nothing left)
layout(location = 0) out vec4 Out0;
layout(location = 1) out vec4 Out1;
layout(location = 2) out vec4 Out2;
void main() {
    if (gl_FragCoord.z <= texelFetch(Nearer, ivec2(gl_FragCoord.xy), 0).r) discard;
    Out0 = vec4(TexCoord, gl_FragCoord.z, float(gl_PrimitiveID + 1));  // w = 0: no surface
    Out1 = vec4(A, 0.0);
    Out2 = vec4(B, 0.0);
}
"""


def _normalize(v: F64) -> F64:
    out: F64 = v / np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    return out


def vertex_varyings(mesh: Mesh, view: View, tangent_space: bool) -> tuple[F64, F64]:
    """What the generated vertex shader writes per vertex, in float64: eye space
    (Normal, ViewDir) or tangent space (LightDirStaticTan, ViewDirTan)."""
    m = matrices(view.camera)
    mv, nm = m["ModelViewMatrix"], m["NormalMatrix"]
    position = mesh.positions.astype(np.float64)
    normal = _normalize(mesh.normals.astype(np.float64) @ nm.T)
    to_eye = -(position @ mv[:3, :3].T + mv[:3, 3])
    if not tangent_space:
        return normal, to_eye
    tangents = mesh.tangents.astype(np.float64)
    tangent = _normalize(tangents[:, :3] @ nm.T)
    bitangent = np.cross(normal, tangent) * tangents[:, 3:]
    to_tangent = np.stack([tangent, bitangent, normal], axis=1)  # rows: the frame's axes
    light = np.asarray(view.light.direction, dtype=np.float64)
    return to_tangent @ light, np.einsum("nij,nj->ni", to_tangent, to_eye)


class GBuffer:
    """Float32 G-buffer layers of a mesh at grid x grid samples per pixel, in
    tiles (a 4096 x 4096 buffer would not fit comfortably), depth-peeled."""

    def __init__(self, ctx: Any, tile: int) -> None:
        import moderngl

        self.moderngl = moderngl
        self.ctx = ctx
        self.tile = tile
        self.program = ctx.program(vertex_shader=GBUFFER_VERTEX, fragment_shader=GBUFFER_FRAGMENT)
        self.targets = [ctx.texture((tile, tile), 4, dtype="f4") for _ in range(3)]
        self.depth = ctx.depth_renderbuffer((tile, tile))
        self.framebuffer = ctx.framebuffer(
            color_attachments=self.targets, depth_attachment=self.depth
        )
        self.nearer = ctx.texture((tile, tile), 1, dtype="f4")
        self.nearer.filter = (moderngl.NEAREST, moderngl.NEAREST)

    def release(self) -> None:
        for thing in (*self.targets, self.depth, self.framebuffer, self.nearer, self.program):
            thing.release()

    def layers(
        self,
        mesh: Mesh,
        view: View,
        tangent_space: bool,
        full: int,
        tile_x: int,
        tile_y: int,
        peel: bool,
    ) -> list[tuple[F64, F64, F64]]:
        """Layers (Out0, Out1, Out2), each (tile, tile, 4) float64, rows bottom
        first, nearest first; one layer unless `peel`."""
        ctx, moderngl = self.ctx, self.moderngl
        a, b = vertex_varyings(mesh, view, tangent_space)
        columns = [
            (mesh.positions, "3f", "VertexPosition"),
            (mesh.texcoords, "2f", "VertexTexCoord"),
            (a, "3f", "VaryingA"),
            (b, "3f", "VaryingB"),
        ]
        buffers = [ctx.buffer(np.ascontiguousarray(d, dtype="f4").tobytes()) for d, _, _ in columns]
        content = [
            (buf, layout, name) for buf, (_, layout, name) in zip(buffers, columns, strict=True)
        ]
        indices = ctx.buffer(np.ascontiguousarray(mesh.indices, dtype="u4").tobytes())
        vertex_array = ctx.vertex_array(self.program, content, indices, index_element_size=4)
        mvp = np.asarray(matrices(view.camera)["MVP"], dtype="f4")
        self.program["MVP"].write(mvp.T.tobytes())
        self.program["Nearer"].value = 0
        nearer = np.full((self.tile, self.tile), -1.0, dtype=np.float32)
        out = []
        try:
            self.framebuffer.use()
            self.framebuffer.viewport = (-tile_x * self.tile, -tile_y * self.tile, full, full)
            ctx.enable(moderngl.DEPTH_TEST)
            ctx.disable(moderngl.BLEND)
            for _ in range(MAX_LAYERS if peel else 1):
                self.nearer.write(nearer.tobytes())
                self.nearer.use(location=0)
                self.framebuffer.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
                vertex_array.render(moderngl.TRIANGLES)
                layer = tuple(
                    np.frombuffer(
                        self.framebuffer.read(components=4, dtype="f4", attachment=i),
                        dtype=np.float32,
                    )
                    .reshape(self.tile, self.tile, 4)
                    .astype(np.float64)
                    for i in range(3)
                )
                covered = layer[0][..., 3] > 0.0
                if not covered.any():
                    break
                out.append(layer)
                nearer = np.where(covered, layer[0][..., 2], 2.0).astype(np.float32)
        finally:
            vertex_array.release()
            indices.release()
            for buffer in buffers:
                buffer.release()
        return out  # type: ignore[return-value]


def shade_samples(
    build: MaterialBuild,
    scene: Scene,
    view: View,
    layer: tuple[F64, F64, F64],
    which: npt.NDArray[np.bool_],
) -> tuple[F64, npt.NDArray[np.bool_]]:
    """reference.shade on the samples `which` of one layer: RGBA and kept."""
    out0, out1, out2 = (part.reshape(-1, 4)[which] for part in layer)
    count = out0.shape[0]
    if build.shaders.interface.normal_map:  # A, B: the light and view in tangent space
        fragments = Fragments(
            out0[:, :2], np.tile((0.0, 0.0, 1.0), (count, 1)), out1[:, :3], out2[:, :3]
        )
    else:  # A, B: the normal and the view vector in eye space; the light is the uniform
        light = np.tile(np.asarray(view.light.direction, dtype=np.float64), (count, 1))
        fragments = Fragments(out0[:, :2], out1[:, :3], light, out2[:, :3])
    return shade(build.material, fragments, scene)


def reference_tile(
    build: MaterialBuild,
    scene: Scene,
    view: View,
    layers: list[tuple[F64, F64, F64]],
    stats: dict[str, float],
) -> tuple[F64, F64]:
    """Colour (samples, 3) and front-layer coverage (samples,) of one tile, as
    the renderer composites: the nearest surface (opaque), the nearest kept
    surface (masked: a discarded fragment writes no depth), or every surface
    that passes the depth test at the time it is drawn, blended over in
    triangle order (translucent: no culling, depth writes on). For the last,
    `stats` counts the samples where more than one surface is blended and the
    largest change that makes against the front surface alone, in steps."""
    count = layers[0][0].shape[0] * layers[0][0].shape[1]
    background = np.asarray(view.background, dtype=np.float64)
    color = np.tile(background, (count, 1))
    covered = [layer[0].reshape(-1, 4)[:, 3] > 0.0 for layer in layers]
    blend = build.material.ir.blend
    if blend == "opaque":
        rgba, _ = shade_samples(build, scene, view, layers[0], covered[0])
        color[covered[0]] = rgba[:, :3]
    elif blend == "masked":
        pending = np.ones(count, dtype=bool)
        for layer, hit in zip(layers, covered, strict=True):
            which = hit & pending
            rgba, kept = shade_samples(build, scene, view, layer, which)
            index = np.flatnonzero(which)[kept]
            color[index] = rgba[kept, :3]
            pending[index] = False
    else:
        depth = np.stack([layer[0].reshape(-1, 4)[:, 2] for layer in layers])
        prims = np.full((len(layers), count), np.inf)
        colours = np.zeros((len(layers), count, 4))
        for k, (layer, hit) in enumerate(zip(layers, covered, strict=True)):
            rgba, _ = shade_samples(build, scene, view, layer, hit)
            colours[k, hit] = rgba
            prims[k, hit] = layer[0].reshape(-1, 4)[hit, 3]
        order = np.argsort(prims, axis=0, kind="stable")  # the order the GPU draws them
        nearest = np.ones(count)  # the depth buffer, cleared to 1
        columns = np.arange(count)
        blended = np.zeros(count)
        front = np.where(covered[0][:, None], colours[0, :, 3:4], 0.0)
        front_only = front * colours[0, :, :3] + (1.0 - front) * color
        for j in range(len(layers)):
            k = order[j]
            z, c, prim = depth[k, columns], colours[k, columns], prims[k, columns]
            passes = np.isfinite(prim) & (z < nearest)
            a = c[:, 3:4]
            color = np.where(passes[:, None], a * c[:, :3] + (1.0 - a) * color, color)
            nearest = np.where(passes, z, nearest)
            blended += passes
        stats["blended"] = stats.get("blended", 0.0) + float((blended > 1).sum())
        change = float(np.abs(color - front_only).max()) * STEP
        stats["change"] = max(stats.get("change", 0.0), change)
    return color, covered[0].astype(np.float64)


def depth_jumps(out0: F64, grid: int) -> npt.NDArray[np.bool_]:
    """Per pixel of a tile: does the nearest surface jump in depth inside it
    (an occlusion edge inside the silhouette, such as the teapot's handle in
    front of its body)? Yes where two neighbouring samples differ in eye depth
    by more than JUMP times the median neighbour difference of the pixel (a
    smooth surface, even at grazing angles on the sphere, stays under 16)."""
    near, far = 0.1, 100.0  # render.matrices' projection
    z = out0[..., 2] * 2.0 - 1.0
    depth = np.where(
        out0[..., 3] > 0.0, 2.0 * far * near / ((far + near) - z * (far - near)), np.nan
    )
    t = depth.shape[0] // grid
    pixels = depth.reshape(t, grid, t, grid).transpose(0, 2, 1, 3)
    steps = np.concatenate(
        [
            np.abs(np.diff(pixels, axis=3)).reshape(t, t, -1),
            np.abs(np.diff(pixels, axis=2)).reshape(t, t, -1),
        ],
        axis=-1,
    )
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN pixels: off the mesh
        largest, median = np.nanmax(steps, axis=-1), np.nanmedian(steps, axis=-1)
        jump: npt.NDArray[np.bool_] = largest > JUMP * np.maximum(median, 1e-9)
    return jump


def reference_image(
    gbuffer: GBuffer, build: MaterialBuild, scene: Scene, view: View, stats: dict[str, float]
) -> tuple[F64, F64, npt.NDArray[np.bool_], int]:
    """The 256-samples-per-pixel float64 image (size, size, 3), row 0 at the
    top as the renderer's; the coverage of each pixel by the nearest surface;
    which pixels are edges (partly covered, or a depth jump inside); the
    number of depth layers seen."""
    grid, size = REFERENCE_GRID, view.size
    tile_px = gbuffer.tile // grid
    image = np.zeros((size, size, 3))
    coverage = np.zeros((size, size))
    jumps = np.zeros((size, size), dtype=bool)
    mesh = get_mesh(view.mesh)
    peel = build.material.ir.blend != "opaque"
    most = 0
    tiles = math.ceil(size / tile_px)
    for ty in range(tiles):
        for tx in range(tiles):
            layers = gbuffer.layers(
                mesh, view, build.shaders.interface.normal_map, size * grid, tx, ty, peel
            )
            y0, x0 = ty * tile_px, tx * tile_px
            h, w = min(tile_px, size - y0), min(tile_px, size - x0)
            if not layers:
                image[y0 : y0 + h, x0 : x0 + w] = view.background
                continue
            most = max(most, len(layers))
            color, covered = reference_tile(build, scene, view, layers, stats)
            stats["samples"] = stats.get("samples", 0.0) + float(covered.sum())
            t = tile_px
            color = color.reshape(t, grid, t, grid, 3).mean(axis=(1, 3))
            covered = covered.reshape(t, grid, t, grid).mean(axis=(1, 3))
            image[y0 : y0 + h, x0 : x0 + w] = color[:h, :w]
            coverage[y0 : y0 + h, x0 : x0 + w] = covered[:h, :w]
            jumps[y0 : y0 + h, x0 : x0 + w] = depth_jumps(layers[0][0], grid)[:h, :w]
    coverage, jumps = coverage[::-1].copy(), jumps[::-1].copy()
    edges = ((coverage > 0.0) & (coverage < 1.0)) | (jumps & (coverage > 0.0))
    return image[::-1].copy(), coverage, edges, most


class Level0Renderer(Renderer):
    """The preview renderer with its textures sampled as the reference samples
    them: GL_LINEAR at level 0, no mipmaps (for the `level0` rows only)."""

    def _bind_textures(self, program: Any, material: BuiltMaterial) -> list[Any]:
        bound = super()._bind_textures(program, material)
        for texture in bound:
            texture.filter = (self.moderngl.LINEAR, self.moderngl.LINEAR)
        return bound


# ---------------------------------------------------------------------------
# The tables
# ---------------------------------------------------------------------------


def median_ms(action: Callable[[], Any], runs: int) -> tuple[float, Any]:
    result = action()  # warm: shader caches, texture decode cache
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        result = action()
        times.append(time.perf_counter() - started)
    return statistics.median(times) * 1000.0, result


def error_cells(image: F64, reference: F64, coverage: F64, edge: npt.NDArray[np.bool_]) -> str:
    """RMS over the mesh's pixels, max over the image and where it is;
    RMS and max on smooth surface and on edges (see reference_image)."""
    error = np.abs(image[..., :3] - reference) * STEP
    mesh = coverage > 0.0
    inside = mesh & ~edge

    def rms(mask: npt.NDArray[np.bool_]) -> float:
        return float(np.sqrt((error[mask] ** 2).mean())) if mask.any() else 0.0

    def peak(mask: npt.NDArray[np.bool_]) -> float:
        return float(error[mask].max()) if mask.any() else 0.0

    worst = np.unravel_index(int(np.argmax(error.max(axis=-1))), coverage.shape)
    where = "edge" if edge[worst] else "inside" if inside[worst] else "off"
    return (
        f"{rms(mesh):7.3f} {float(error.max()):7.2f} {where:>6}   "
        f"{rms(inside):7.3f} {peak(inside):7.2f}   {rms(edge):7.3f} {peak(edge):7.2f}"
    )


def image_table(
    renderer: Renderer,
    level0_renderer: Renderer,
    gbuffer: GBuffer,
    material: Material,
    mesh: str,
    args: argparse.Namespace,
) -> None:
    view = View(mesh=mesh, size=args.size)
    paths = texture_paths(material.build)
    light = view.light
    scene = Scene(
        light_color=light.color,
        diffuse_intensity=light.diffuse,
        ambient_intensity=light.ambient,
        textures={p: load_texture(d).rgba for p, d in paths.items()},
    )
    started = time.perf_counter()
    stats: dict[str, float] = {}
    reference, coverage, edges, layers = reference_image(
        gbuffer, material.build, scene, view, stats
    )
    reference_s = time.perf_counter() - started
    pixels, inner = int((coverage > 0).sum()), int((edges & (coverage >= 1.0)).sum())
    print(
        f"\n{material.label} on the {mesh}, {args.size} x {args.size}, "
        f"{material.build.material.ir.blend}\n  reference: {REFERENCE_GRID * REFERENCE_GRID} "
        f"samples/px, {layers} depth layer(s), {reference_s:.1f} s; {pixels} mesh pixels, "
        f"{int(edges.sum())} edges ({inner} inside the silhouette)"
    )
    print(
        f"  {'samples/px':11} {'ms':>7}   {'RMS':>7} {'max':>7} {'at':>6}   "
        f"{'RMS in':>7} {'max in':>7}   {'RMS edg':>7} {'max edg':>7}"
    )

    def row(label: str, ms: float | None, image: F64) -> None:
        timing = f"{ms:7.1f}" if ms is not None else f"{'':7}"
        print(f"  {label:<11} {timing}   {error_cells(image, reference, coverage, edges)}")

    def render(built: BuiltMaterial, samples: int, level0: bool = False) -> F64:
        chosen = level0_renderer if level0 else renderer
        rendered = chosen.render(built, View(mesh=mesh, size=args.size, samples=samples))
        assert rendered.driver_log is None, rendered.driver_log
        return rendered.image.astype(np.float64)

    images: dict[int, F64] = {}
    for count in SAMPLES:
        ms, images[count] = median_ms(functools.partial(render, material.built, count), args.runs)
        row(str(count), ms, images[count])
    # -O0 against -O: interleaved runs, so that drift and load hit both alike.
    render(material.built_o0, O0_SAMPLES)
    times: dict[str, list[float]] = {"-O": [], "-O0": []}
    for _ in range(args.runs):
        for tag, built in (("-O", material.built), ("-O0", material.built_o0)):
            started = time.perf_counter()
            image = render(built, O0_SAMPLES)
            times[tag].append(time.perf_counter() - started)
    o0_ms, o_ms = (statistics.median(times[t]) * 1000.0 for t in ("-O0", "-O"))
    row(f"{O0_SAMPLES} -O0", o0_ms, image)
    apart = np.abs(image - images[O0_SAMPLES])[..., :3].max() * STEP
    same = material.built.fragment == material.built_o0.fragment
    print(
        f"  (-O0 {o0_ms:.1f} ms vs -O {o_ms:.1f} ms, interleaved; the images differ by at most"
        f" {apart:.2g} steps;\n   {'the same' if same else 'a different'} fragment shader)"
    )
    check = REFERENCE_GRID * REFERENCE_GRID
    started = time.perf_counter()
    image = render(material.built, check)
    row(f"{check} check", (time.perf_counter() - started) * 1000.0, image)
    if paths:  # textures sampled at level 0, as the reference does
        ms, image = median_ms(lambda: render(material.built, 64, level0=True), args.runs)
        row("64 level0", ms, image)
        row(f"{check} level0", None, render(material.built, check, level0=True))
    if "blended" in stats:
        share = stats["blended"] / max(stats["samples"], 1.0)
        print(
            f"  (translucent, no culling: at {share:.1%} of the covered samples a back face drawn"
            " before the front face is\n   blended in too; that changes the image by up to"
            f" {stats['change']:.1f} steps against the front face alone. The reference does as"
            " the GPU.)"
        )


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="5 cases at 64 x 64, 3 runs")
    parser.add_argument("--size", type=int, help="image size (default 256, 64 with --quick)")
    parser.add_argument(
        "--runs", type=int, help="timed renders per row (default 5, 3 with --quick)"
    )
    parser.add_argument("--only", help="only materials whose label contains this")
    args = parser.parse_args()
    args.size = args.size or (64 if args.quick else 256)
    args.runs = args.runs or (3 if args.quick else 5)
    started = time.perf_counter()
    load_before = os.getloadavg()

    renderer = Renderer()
    ctx = renderer.ctx
    print(
        f"GL: {ctx.info['GL_RENDERER']} ({ctx.info['GL_VERSION']}); {os.cpu_count()} CPUs; "
        f"load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}"
    )
    examples, stiff = all_materials()
    if args.quick:
        examples = [
            m for m in examples if m.label.endswith((":Stone", ":Gold", ":Leaves", ":Glass"))
        ]
        stiff = [m for m in stiff if m.label.endswith("Glossy10000")]
    if args.only:
        examples = [m for m in examples if args.only in m.label]
        stiff = [m for m in stiff if args.only in m.label]
    print_arithmetic(ctx, examples + stiff)

    print(
        f"\n2. Images against the float64 reference ({REFERENCE_GRID} x {REFERENCE_GRID} samples"
        " per pixel, shaded by matc.reference.shade),\n   8-bit steps on R, G, B."
        f" ms: median of {args.runs} renders by the preview renderer after one warm-up"
        "\n   (link, texture upload, draw, read back)."
        " RMS over the pixels the mesh touches, max over the\n   image and where it is:"
        " 'edge' (partly covered pixels, and pixels with a depth jump inside:\n   occlusion"
        " edges within the silhouette), 'inside' (the rest of the mesh) or 'off' (background);"
        "\n   then RMS and max inside and on edges apart."
        "\n   The renderer samples mipmapped textures (trilinear), the reference level 0."
        f"\n   {REFERENCE_GRID * REFERENCE_GRID} check: the renderer at the reference's own"
        " sample positions (one run, no warm-up):\n   what is left is float32 shading, 8-bit"
        " texture filtering and mipmaps, not sampling; it checks\n   the reference."
        " level0 (textured materials): the renderer with its textures sampled at level 0"
        "\n   (GL_LINEAR, no mipmaps) as the reference samples them."
        f"\n   -O0: the unoptimised build at {O0_SAMPLES} samples/px, timed interleaved with -O."
        "\n   Guarded math cannot be turned off: every node's defined result is part of the"
        "\n   language, so -O0 is the only other build."
    )
    level0 = Level0Renderer(ctx)
    gbuffer = GBuffer(ctx, TILE_PIXELS * REFERENCE_GRID)
    try:
        for material in examples:
            image_table(renderer, level0, gbuffer, material, "sphere", args)
        for material in stiff:
            for mesh in ("sphere", "teapot"):
                image_table(renderer, level0, gbuffer, material, mesh, args)
    finally:
        gbuffer.release()
    load_after = os.getloadavg()
    print(
        f"\ntotal {time.perf_counter() - started:.0f} s; load average at the end "
        f"{load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
