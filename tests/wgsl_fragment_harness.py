"""Run a generated WGSL module's fragment stage through wgpu (naga) on lavapipe
for arbitrary per-fragment inputs: the WGSL twin of fragment_harness.py.

The module is the compiler's; the harness appends its own vertex entry point,
`harness_vs`, which draws one point per fragment at the centre of its own pixel
and fills the module's `Varyings` straight from vertex buffers (a point has
constant varyings: what fs_main reads is exactly the input). In eye space the
light direction is the uniform `uniforms.LightDirStatic`, one value per draw;
rather than one draw per fragment, the harness gives the fragment stage that
direction as an extra varying (`uniforms.LightDirStatic` in fs_main's main-node
line becomes `varyings.HarnessLightDir`: the only text it changes). The
uniform buffer is packed from the module's layout (`WgslModule.layout`: the
offsets the manifest lists), each texture bound at its binding.

The target is cleared to -1 first; matc_saturate only writes [0, 1], so a
pixel whose alpha is still -1 was discarded.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Mapping
from typing import Any

import numpy as np
from texture_harness import wgpu_texture
from wgpu_harness import render_wgsl, validate_wgsl

from matc.backends.wgsl import WgslModule
from matc.reference import Fragments, Scene

SENTINEL = -1.0
ROW = 256
VARYING_SOURCES = {
    "TexCoord": "texcoord",
    "Normal": "normal",
    "ViewDir": "view_dir",
    "LightDirStaticTan": "light_dir",
    "ViewDirTan": "view_dir",
}
IDENTITY = {"MVP": np.eye(4), "ModelViewMatrix": np.eye(4), "NormalMatrix": np.eye(3)}


def pack_uniforms(module: WgslModule, values: Mapping[str, Any]) -> bytes:
    """The uniform buffer, each member at the layout's offset (missing: 0);
    matrices column by column, a mat3x3f's columns 16 bytes apart."""
    data = bytearray(module.layout.size)
    for member in module.layout.members:
        if member.name not in values:
            continue
        value = np.asarray(values[member.name], dtype=np.float32)
        if value.ndim == 2:  # a matrix: columns
            columns = [value[:, c] for c in range(value.shape[1])]
            stride = 16
            for c, column in enumerate(columns):
                struct.pack_into(f"<{len(column)}f", data, member.offset + c * stride, *column)
        else:
            flat = value.reshape(-1)
            struct.pack_into(f"<{len(flat)}f", data, member.offset, *flat)
    return bytes(data)


def harness_source(module: WgslModule) -> str:
    """The module with the harness's vertex entry point (and, in eye space, the
    light direction as a varying)."""
    varyings = module.interface.varyings
    text = module.text
    eye_light = "uniforms.LightDirStatic" in text.split("@fragment", 1)[1]
    fields = [(n, t) for n, t in varyings]
    if eye_light:
        location = len(varyings)
        head, fragment = text.split("@fragment", 1)
        head = head.replace(
            "struct Varyings {\n",
            f"struct Varyings {{\n    @location({location}) HarnessLightDir: vec3f,\n",
        )
        fragment = fragment.replace("uniforms.LightDirStatic", "varyings.HarnessLightDir")
        text = head + "@fragment" + fragment
        fields.append(("HarnessLightDir", "vec3"))
    types = {"vec2": "vec2f", "vec3": "vec3f", "vec4": "vec4f"}
    inputs = ["    @location(0) position: vec2f,"] + [
        f"    @location({i + 1}) {n}: {types[t]}," for i, (n, t) in enumerate(fields)
    ]
    body = [f"    varyings.{n} = input.{n};" for n, _ in fields]
    return "\n".join(
        [
            text.rstrip("\n"),
            "",
            "// ---- Fragment harness: one point per fragment, varyings from vertex buffers ----",
            "struct HarnessInput {",
            *inputs,
            "}",
            "",
            "@vertex",
            "fn harness_vs(input: HarnessInput) -> Varyings {",
            "    var varyings: Varyings;",
            "    varyings.position = vec4f(input.position, 0.0, 1.0);",
            *body,
            "    return varyings;",
            "}",
            "",
        ]
    )


def run_wgsl_fragments(
    module: WgslModule, fragments: Fragments, scene: Scene | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """fs_main's output for each fragment: RGBA (N, 4) float32 (-1 where
    discarded) and which fragments it wrote. The module passes naga first."""
    scene = scene or Scene()
    assert validate_wgsl(module.text) == [], validate_wgsl(module.text)
    source = harness_source(module)
    count = fragments.count
    width = max(1, min(count, ROW))
    height = max(1, math.ceil(count / width))
    index = np.arange(count)
    px, py = index % width, index // width
    position = np.stack([(px + 0.5) / width * 2 - 1, 1 - (py + 0.5) / height * 2], axis=-1)
    vertices = [position]
    for name, _ in module.interface.varyings:
        vertices.append(getattr(fragments, VARYING_SOURCES[name]))
    if "HarnessLightDir" in source:
        vertices.append(fragments.light_dir)
    values: dict[str, Any] = {
        **IDENTITY,
        "LightColor": scene.light_color,
        "LightDiffuseIntensity": scene.diffuse_intensity,
        "LightAmbientIntensity": scene.ambient_intensity,
        "LightDirStatic": fragments.light_dir[0],
    }
    for param in module.interface.params:
        values[param.name] = scene.params.get(param.param, param.default)
    textures = []
    for binding in module.layout.textures:  # each through its sampler's settings (T)
        textures.append(wgpu_texture(module.interface.samplers[binding.unit], binding, scene))
    image = render_wgsl(
        source,
        pack_uniforms(module, values),
        textures,
        size=(width, height),
        vertices=vertices,
        count=count,
        topology="point-list",
        clear=SENTINEL,
        vertex_entry="harness_vs",
    )
    rgba = image[py, px].copy()
    return rgba, rgba[:, 3] != SENTINEL
