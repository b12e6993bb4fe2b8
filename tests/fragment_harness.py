"""Run a generated fragment shader on the GPU for arbitrary per-fragment inputs.

The fragment shader is the compiler's, unchanged; only the vertex stage is
replaced. The harness vertex shader draws one GL_POINT per fragment, of size
1, at the centre of its own pixel of a W x H RGBA32F framebuffer, and passes
the varyings the fragment shader declares (`shaders.interface.varyings`)
straight from vertex attributes that hold the arrays. A point is one primitive
with constant varyings, so what the fragment shader reads is exactly the input
(no interpolation), its derivatives are 0, and a texture is sampled at mip
level 0 (magnified: a `bias:` changes nothing) unless its call gives a `lod:`,
with the format, wrap and filter its binding says (matc.preview.textures.upload),
which is what `matc.reference` computes (matc.ir.texture.sample).

In eye space the light direction is the fragment shader's uniform
LightDirStatic, not a varying: fragments are drawn in groups, one draw per
distinct light direction. In tangent space it is the varying LightDirStaticTan;
a written scene lit in tangent space has a LightDirTan_LIGHT per light and its
ViewDirTan, which the harness turns from the lights and the fragments' normal,
tangent and position (tangent_space_varyings), as the vertex stage would.

The framebuffer is cleared to -1 first. matc_saturate only writes values in
[0, 1], so a pixel whose alpha is still -1 was discarded.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from PIL import Image as PILImage
from shader_tools import glslang_errors
from texture_harness import gl_texture, image_of

from matc.backends.glsl import Shaders
from matc.backends.shader_interface import Interface
from matc.reference import FLAT_NORMAL, Fragments, Image, Scene, float32_range, normalize_or
from matc.reference import lights as scene_reference

SENTINEL = -1.0  # the clear colour: no value matc_saturate can write
ROW = 256  # framebuffer width in pixels (fragments per row)

# Each varying the generated fragment shader may declare, and where its value comes from.
VARYING_SOURCES = {
    "TexCoord": "texcoord",
    "Normal": "normal",
    "ViewDir": "view_dir",
    "LightDirStaticTan": "light_dir",
    "ViewDirTan": "view_dir",
    # a written scene's (eye space): the shaded point, and the mesh's tangent with its sign
    "EyePosition": "position",
    "Tangent": "tangent",
}
ATTRIBUTE_PREFIX = "Harness"  # attribute `HarnessTexCoord` feeds varying `TexCoord`


def f32(array: Any) -> np.ndarray:
    """The values rounded to float32, held as float64: an input both the GPU
    and the float64 reference see exactly."""
    rounded: np.ndarray = np.asarray(np.asarray(array, dtype=np.float32), dtype=np.float64)
    return rounded


def units(rng: np.random.Generator, count: int) -> np.ndarray:
    """`count` random unit vectors, uniform over the sphere, shape (count, 3)."""
    vectors = rng.normal(size=(count, 3))
    unit: np.ndarray = vectors / np.linalg.norm(vectors, axis=1, keepdims=True)
    return unit


def harness_vertex_shader(interface: Interface, version_line: str = "#version 400") -> str:
    """The vertex stage: one point per fragment at its pixel centre, in the
    fragment shader's dialect (a program cannot mix GLSL and GLSL ES)."""
    lines = [
        version_line,
        "// Fragment harness: one point per fragment, varyings from attributes.",
        "in vec2 HarnessPosition;  // the pixel centre, clip space",
    ]
    body = []
    for name, kind in interface.varyings:
        if name not in VARYING_SOURCES and name not in interface.light_varyings:
            raise ValueError(f"the harness does not know the varying {name}")
        lines.append(f"in {kind} {ATTRIBUTE_PREFIX}{name};")
        lines.append(f"out {kind} {name};")
        body.append(f"    {name} = {ATTRIBUTE_PREFIX}{name};")
    lines += [
        "",
        "void main() {",
        *body,
        "    gl_Position = vec4(HarnessPosition, 0.0, 1.0);",
        "    gl_PointSize = 1.0;",
        "}",
    ]
    return "\n".join(lines) + "\n"


def tangent_space_varyings(interface: Interface, fragments: Fragments) -> dict[str, np.ndarray]:
    """A written scene lit in tangent space: each light's direction (its
    written value) and the view vector turned into the fragments' tangent frame
    (rows t, b, n: the vertex stage's to_tangent, with the reference's frame),
    as the vertex stage writes them. Empty in eye space."""
    plan = interface.scene
    if plan is None or not interface.tangent_space:
        return {}
    assert fragments.tangent is not None, "a tangent-space scene needs the fragments' tangent"
    n = normalize_or(float32_range(fragments.normal), np.array(FLAT_NORMAL))
    t, b = scene_reference.mesh_frame(n, fragments.tangent)

    def to_tangent(v: np.ndarray) -> np.ndarray:
        v = np.broadcast_to(v, n.shape)
        return np.stack([(t * v).sum(-1), (b * v).sum(-1), (n * v).sum(-1)], axis=-1)

    out = {}
    for name, light in zip(interface.light_varyings, plan.lights, strict=True):
        direction = np.asarray(light.get("direction").value, dtype=np.float64)
        length = np.linalg.norm(direction)
        out[name] = to_tangent(direction / length if length > 1e-15 else direction)
    if plan.view == "varying":
        towards_eye = fragments.view_dir if fragments.position is None else -fragments.position
        out["ViewDirTan"] = to_tangent(towards_eye)
    elif plan.view == "constant":
        out["ViewDirTan"] = to_tangent(np.array(scene_reference.ORTHOGRAPHIC_VIEW))
    return out


def _write(program: Any, name: str, value: Any) -> None:
    if name in set(program):
        program[name].write(np.asarray(value, dtype="f4").tobytes())


def run_fragments(
    ctx: Any, shaders: Shaders, fragments: Fragments, scene: Scene | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The fragment shader's output for each fragment: RGBA (N, 4) float32 (the
    clear colour -1 where discarded) and which fragments it wrote."""
    scene = scene or Scene()
    interface = shaders.interface
    vertex = harness_vertex_shader(interface, shaders.fragment.split("\n", 1)[0])
    tool = shutil.which("glslangValidator")
    assert tool, "glslangValidator is missing: run scripts/setup.sh"
    assert glslang_errors(tool, shaders.fragment, vertex) == ""
    count = fragments.count
    width = max(1, min(count, ROW))
    height = max(1, math.ceil(count / width))
    index = np.arange(count)
    pixel = np.stack([index % width, index // width], axis=-1).astype(np.float64)
    position = (pixel + 0.5) / np.array([width, height]) * 2.0 - 1.0

    program = ctx.program(vertex_shader=vertex, fragment_shader=shaders.fragment)
    members = set(program)
    eye_light = "LightDirStatic" in members  # a fragment-stage uniform in eye space
    light = np.asarray(fragments.light_dir, dtype=np.float32)
    if eye_light:
        lights, group = np.unique(light, axis=0, return_inverse=True)
        group = group.reshape(-1)
    else:
        lights, group = light[:1], np.zeros(count, dtype=np.intp)
    order = np.argsort(group, kind="stable")
    starts = np.searchsorted(group[order], np.arange(len(lights) + 1))

    arrays = {"HarnessPosition": position}
    turned = tangent_space_varyings(interface, fragments)
    for name, _ in interface.varyings:
        source = turned[name] if name in turned else getattr(fragments, VARYING_SOURCES[name])
        arrays[ATTRIBUTE_PREFIX + name] = source
    buffers, content = [], []
    for name, array in arrays.items():
        if name not in members:  # declared but read by nothing: the linker dropped it
            continue
        data = np.ascontiguousarray(array[order], dtype=np.float32)
        buffer = ctx.buffer(data.tobytes())
        buffers.append(buffer)
        content.append((buffer, f"{data.shape[1]}f", name))

    textures = []
    _write(program, "LightColor", scene.light_color)
    _write(program, "LightDiffuseIntensity", scene.diffuse_intensity)
    _write(program, "LightAmbientIntensity", scene.ambient_intensity)
    for param in interface.params:
        _write(program, param.name, scene.params.get(param.param, param.default))
    for sampler in interface.samplers:
        texture = gl_texture(ctx, image_of(scene.textures, sampler), sampler)  # (T's options)
        texture.use(location=sampler.unit)
        textures.append(texture)
        if sampler.name in members:
            program[sampler.name].value = sampler.unit

    target = ctx.framebuffer(color_attachments=[ctx.texture((width, height), 4, dtype="f4")])
    vertex_array = ctx.vertex_array(program, content)
    ctx.enable(moderngl.PROGRAM_POINT_SIZE)
    try:
        target.use()
        target.viewport = (0, 0, width, height)
        target.clear(SENTINEL, SENTINEL, SENTINEL, SENTINEL)
        for group_index, direction in enumerate(lights):
            first, last = int(starts[group_index]), int(starts[group_index + 1])
            if last == first:
                continue
            if eye_light:
                _write(program, "LightDirStatic", direction)
            vertex_array.render(mode=moderngl.POINTS, vertices=last - first, first=first)
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4")
    finally:
        ctx.disable(moderngl.PROGRAM_POINT_SIZE)
        vertex_array.release()
        for attachment in target.color_attachments:
            attachment.release()
        target.release()
        program.release()
        for buffer in buffers:
            buffer.release()
        for texture in textures:
            texture.release()
    rgba = pixels.reshape(height * width, 4)[:count].copy()
    written = rgba[:, 3] != SENTINEL
    return rgba, written


def report_error(
    gpu: np.ndarray, ref: np.ndarray, mask: np.ndarray | None = None
) -> dict[str, Any]:
    """Absolute error per channel (R, G, B, A) over the fragments in `mask`:
    the maximum and the RMS, in linear units and in 8-bit steps (x 255)."""
    gpu64 = np.asarray(gpu, dtype=np.float64)
    ref64 = np.asarray(ref, dtype=np.float64)
    rows = np.arange(gpu64.shape[0])
    if mask is not None:
        gpu64, ref64, rows = gpu64[mask], ref64[mask], rows[mask]
    error = np.abs(gpu64 - ref64)
    count = error.shape[0]
    worst = error.max(axis=0) if count else np.zeros(4)
    rms = np.sqrt((error**2).mean(axis=0)) if count else np.zeros(4)
    return {
        "count": count,
        "max": worst.tolist(),
        "rms": rms.tolist(),
        "max_8bit": (worst * 255.0).tolist(),
        "rms_8bit": (rms * 255.0).tolist(),
        "max_all": float(worst.max()) if count else 0.0,
        "worst_fragment": int(rows[np.argmax(error.max(axis=1))]) if count else -1,
    }


def load_image(path: str | Path) -> np.ndarray:
    """An image file as the GPU sees it: RGBA float64 in [0, 1] (no alpha reads
    1), rows flipped so row 0 is the bottom (v = 0), the first row GL uploads."""
    with PILImage.open(path) as image:
        rgba = np.asarray(image.convert("RGBA"), dtype=np.float64) / 255.0
    return np.ascontiguousarray(rgba[::-1])


def load_images(paths: Mapping[str, str | Path]) -> dict[str, Image]:
    """Images by their .mat path, from {path as written: file on disk}."""
    return {written: load_image(path) for written, path in paths.items()}
