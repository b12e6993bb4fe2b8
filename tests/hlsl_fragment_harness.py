"""Run a generated HLSL shader's fragment stage through glslang's HLSL front end
(to SPIR-V) and wgpu on lavapipe, for arbitrary per-fragment inputs: the HLSL
twin of wgsl_fragment_harness.py, with its packing and its inputs.

The shader is the compiler's; the harness appends its own vertex entry point,
`harness_vs`, which draws one point per fragment at the centre of its own pixel
and fills the shader's `Varyings` straight from vertex buffers. In eye space
the light direction is the cbuffer's `LightDirStatic`; the harness gives the
fragment stage that direction as an extra varying (`LightDirStatic` in
fs_main becomes `varyings.HarnessLightDir`: the only text it changes). The
uniform buffer is packed from the shader's layout (the shared std140 offsets
its packoffsets name), each texture bound at its register's binding.
"""

from __future__ import annotations

import functools
import math
import os
import re
import shutil
import subprocess
import tempfile
from typing import Any

import numpy as np
from texture_harness import wgpu_texture
from wgpu_harness import render_spirv
from wgsl_fragment_harness import IDENTITY, ROW, SENTINEL, VARYING_SOURCES, pack_uniforms

from matc.backends.hlsl import HlslShader
from matc.reference import Fragments, Scene

TOOL = "glslangValidator"
STAGES = {"vertex": "vert", "fragment": "frag"}


class HlslError(Exception):
    """glslang refused the HLSL (or is missing)."""


# One glslangValidator process per text, entry and stage (~50-90 ms each): the
# edge tests draw one shader per case and the harness's vertex stage repeats.
@functools.cache
def hlsl_spirv(text: str, entry: str, stage: str, optimise: bool = True) -> bytes:
    """`glslangValidator -V -D -e ENTRY -S STAGE`: the SPIR-V of one entry point;
    without `optimise`, with `-Od` (no spirv-opt after the front end: its inlining
    and constant propagation fold a constant-only expression through matc_runtime
    in f32, and naga refuses the infinite constants that makes)."""
    tool = shutil.which(TOOL)
    if tool is None:
        raise HlslError(f"{TOOL} is not on PATH (Debian glslang-tools: run scripts/setup.sh)")
    with tempfile.TemporaryDirectory(prefix="matc-hlsl-") as folder:
        source = os.path.join(folder, "shader.hlsl")
        output = os.path.join(folder, "shader.spv")
        with open(source, "w", encoding="utf-8") as file:
            file.write(text)
        command = [tool, "-V", "-D", *([] if optimise else ["-Od"]), "-e", entry]
        command += ["-S", STAGES[stage], "-o", output, source]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        if done.returncode != 0 or not os.path.exists(output):
            raise HlslError(f"glslang refused {entry} ({stage}):\n{done.stdout}{done.stderr}")
        with open(output, "rb") as file:
            return file.read()


def validate_hlsl(text: str) -> list[str]:
    """glslang's complaints about the shader's two entry points (none: [])."""
    problems = []
    for entry, stage in (("vs_main", "vertex"), ("fs_main", "fragment")):
        try:
            hlsl_spirv(text, entry, stage)
        except HlslError as error:
            problems.append(str(error))
    return problems


def harness_source(shader: HlslShader) -> str:
    """The shader with the harness's vertex entry point (and, in eye space, the
    light direction as a varying)."""
    varyings = shader.interface.varyings
    text = shader.text
    head, fragment = text.split("float4 fs_main(", 1)
    eye_light = re.search(r"\bLightDirStatic\b", fragment) is not None
    fields = list(varyings)
    if eye_light:
        head = head.replace(
            "    float4 position : SV_Position;\n",
            "    float4 position : SV_Position;\n"
            f"    float3 HarnessLightDir : TEXCOORD{len(varyings)};\n",
        )
        fragment = re.sub(r"\bLightDirStatic\b", "varyings.HarnessLightDir", fragment)
        text = head + "float4 fs_main(" + fragment
        fields.append(("HarnessLightDir", "vec3"))
    types = {"vec2": "float2", "vec3": "float3", "vec4": "float4"}
    inputs = ["    float2 position : TEXCOORD0;"] + [
        f"    {types[t]} {n} : TEXCOORD{i + 1};" for i, (n, t) in enumerate(fields)
    ]
    body = [f"    varyings.{n} = harness.{n};" for n, _ in fields]
    return "\n".join(
        [
            text.rstrip("\n"),
            "",
            "// ---- Fragment harness: one point per fragment, varyings from vertex buffers ----",
            "struct HarnessInput {",
            *inputs,
            "};",
            "",
            "Varyings harness_vs(HarnessInput harness) {",
            "    Varyings varyings = (Varyings)0;",
            "    varyings.position = float4(harness.position, 0.0, 1.0);",
            *body,
            "    return varyings;",
            "}",
            "",
        ]
    )


def harness_stages(shader: HlslShader) -> tuple[bytes, bytes]:
    """The SPIR-V of harness_vs and of fs_main."""
    source = harness_source(shader)
    vert = hlsl_spirv(source, "harness_vs", "vertex", optimise=False)
    return vert, hlsl_spirv(source, "fs_main", "fragment", optimise=False)


def run_hlsl_fragments(
    shader: HlslShader, fragments: Fragments, scene: Scene | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """fs_main's output for each fragment: RGBA (N, 4) float32 (-1 where
    discarded) and which fragments it wrote, the SPIR-V as glslang's front end
    makes it (`-Od`: computed at run time what the shader computes at run time)."""
    scene = scene or Scene()
    vert, frag = harness_stages(shader)
    count = fragments.count
    width = max(1, min(count, ROW))
    height = max(1, math.ceil(count / width))
    index = np.arange(count)
    px, py = index % width, index // width
    position = np.stack([(px + 0.5) / width * 2 - 1, 1 - (py + 0.5) / height * 2], axis=-1)
    vertices = [position]
    for name, _ in shader.interface.varyings:
        vertices.append(getattr(fragments, VARYING_SOURCES[name]))
    if "HarnessLightDir" in harness_source(shader):
        vertices.append(fragments.light_dir)
    values: dict[str, Any] = {
        **IDENTITY,
        "LightColor": scene.light_color,
        "LightDiffuseIntensity": scene.diffuse_intensity,
        "LightAmbientIntensity": scene.ambient_intensity,
        "LightDirStatic": fragments.light_dir[0],
    }
    for param in shader.interface.params:
        values[param.name] = scene.params.get(param.param, param.default)
    textures = []
    for binding in shader.layout.textures:  # each through its sampler's settings (T)
        textures.append(wgpu_texture(shader.interface.samplers[binding.unit], binding, scene))
    image = render_spirv(
        vert,
        frag,
        pack_uniforms(shader, values),  # type: ignore[arg-type]  # the same Layout
        textures,
        size=(width, height),
        vertices=vertices,
        count=count,
        topology="point-list",
        clear=SENTINEL,
        vertex_entry="harness_vs",
        fragment_entry="fs_main",
    )
    rgba = image[py, px].copy()
    return rgba, rgba[:, 3] != SENTINEL
