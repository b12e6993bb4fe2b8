"""`matc build --target hlsl`: one Shader Model 5 file per material (vs_main, fs_main).

Every example's shader matches its golden file (tests/golden/hlsl, rewritten by
`pytest --update-golden`), compiles through glslang's HLSL front end
(`glslangValidator -V -D -e ENTRY -S STAGE`) to SPIR-V that spirv-val accepts,
and, drawn through wgpu on lavapipe, gives what the float64 reference computes
within the GLSL path's tolerances (tests/test_reference.py); the guarded nodes
give their documented results at the edges and on the grid of special values,
and the final colour is finite whatever the inputs. glslang is permissive, so
this holds the HLSL to what it accepts, not to FXC or DXC (docs/language.md,
"The hlsl target").
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from gpu_target_cases import (
    EXAMPLES,
    QUAD_VERTICES,
    ROOT,
    GpuTarget,
    PointRenderer,
    TargetCases,
    build_command,
    vertex_stage_values,
)
from hlsl_fragment_harness import (
    HlslError,
    harness_stages,
    hlsl_spirv,
    run_hlsl_fragments,
    validate_hlsl,
)
from wgpu_harness import render_spirv
from wgsl_fragment_harness import pack_uniforms

from matc.backends.hlsl import HlslOptions, HlslShader, generate
from matc.backends.hlsl.literals import hlsl_constant, hlsl_float
from matc.backends.hlsl.manifest import hlsl_manifest_data
from matc.backends.hlsl.names import HLSL_INTRINSICS, HLSL_KEYWORDS
from matc.backends.wgsl import generate as generate_wgsl


def _spirv_val(spv: bytes) -> str:
    tool = shutil.which("spirv-val")
    if tool is None:
        pytest.fail("spirv-val is not on PATH (Debian spirv-tools: run scripts/setup.sh)")
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "s.spv")
        Path(path).write_bytes(spv)
        done = subprocess.run([tool, path], capture_output=True, text=True, check=False)
    return (done.stdout + done.stderr).strip() if done.returncode else ""


def _short_constructors(text: str) -> list[str]:
    """Vector constructors given fewer components than they make (`float3(x)`:
    glslang splats it, FXC refuses it)."""
    short = []
    for match in re.finditer(r"\bfloat([234])\(", text):
        depth, commas, index = 1, 0, match.end()
        while depth:
            depth += {"(": 1, ")": -1}.get(text[index], 0)
            commas += text[index] == "," and depth == 1
            index += 1
        if commas == 0:
            short.append(text[match.start() : index])
    return short


def _problems(text: str) -> list[str]:
    """What glslang's HLSL front end refuses, and the constructors FXC would."""
    return validate_hlsl(text) + _short_constructors(text)


def _check_golden(text: str) -> None:
    assert "\nVaryings vs_main(VertexInput attributes) {" in text
    assert "\nfloat4 fs_main(Varyings varyings) : SV_Target0 {" in text
    for entry, stage in (("vs_main", "vertex"), ("fs_main", "fragment")):
        assert _spirv_val(hlsl_spirv(text, entry, stage)) == ""


def _draw_stages(
    shader: HlslShader, values: dict[str, Any], vertices: dict[int, np.ndarray], size: int
) -> np.ndarray:
    return render_spirv(
        hlsl_spirv(shader.text, "vs_main", "vertex"),
        hlsl_spirv(shader.text, "fs_main", "fragment"),
        pack_uniforms(shader, values),  # type: ignore[arg-type]  # the same Layout
        size=(size, size),
        vertices=vertices,
        vertex_entry="vs_main",
        fragment_entry="fs_main",
    )


def _points(shader: HlslShader) -> PointRenderer:
    stages = harness_stages(shader)

    def render(
        size: tuple[int, int], position: np.ndarray, draws: list[tuple[int, int, bytes]]
    ) -> np.ndarray:
        return render_spirv(
            *stages,
            size=size,
            vertices=[position],
            topology="point-list",
            vertex_entry="harness_vs",
            fragment_entry="fs_main",
            draws=draws,
        )

    return render


RESERVED = ("float", "cbuffer", "lerp", "frac", "Texture2D", "float3x3", "SV_Target", "in", "mul")
HLSL = GpuTarget(
    name="hlsl",
    golden=ROOT / "tests" / "golden" / "hlsl",
    generate=generate,
    raw=HlslOptions(raw_output=True),
    draw=run_hlsl_fragments,
    problems=_problems,
    check_golden=_check_golden,
    manifest=hlsl_manifest_data,
    draw_stages=_draw_stages,
    points=_points,
    extension=".hlsl",
    fragment_start="float4 fs_main(",
    uniform="{}",
    reserved=RESERVED,
    forbidden=frozenset(HLSL_KEYWORDS | HLSL_INTRINSICS | {"float3x3", "SV_Target"}),
)


class TestHlsl(TargetCases):
    target = HLSL


def test_the_cbuffer_has_the_wgsl_buffers_layout() -> None:
    """packoffset puts every member at the WGSL struct's offset: one buffer for both."""
    for _, build, source in EXAMPLES:
        shader = generate(build.material, source)
        module = generate_wgsl(build.material, source)
        offsets = [(m.name, m.glsl_type, m.offset) for m in shader.layout.members]
        assert offsets == [(m.name, m.glsl_type, m.offset) for m in module.layout.members]
        assert shader.layout.size == module.layout.size
        assert shader.layout.textures == module.layout.textures


def test_glslang_refusals_are_reported() -> None:
    """The check has teeth: HLSL that glslang refuses is an error, not a pass."""
    _, build, source = EXAMPLES[0]
    text = generate(build.material, source).text.replace("float4 fs_main(", "float4 fs_main(x ")
    assert validate_hlsl(text)
    with pytest.raises(HlslError):
        hlsl_spirv(text, "fs_main", "fragment")


def test_a_translation_in_mvp_moves_the_quad() -> None:
    """The real vs_main reads MVP as GLSL packs it: a translation in its last
    column moves the quad (tests/gpu_target_cases.py draws it unmoved)."""
    _, build, source = next(e for e in EXAMPLES if e[0] == "materials.mat:Gold")
    shader = generate(build.material, source)
    size = 16
    moved = np.eye(4)
    moved[0, 3] = 0.5  # x + 0.5: the quad covers x in [-0.5, 1.5]
    shifted = _draw_stages(shader, vertex_stage_values(shader, moved), QUAD_VERTICES, size)
    assert (shifted[:, : size // 4, 3] == -1.0).all() and (shifted[:, size // 4 :, 3] >= 0).all()


def test_non_finite_literals_are_the_floats_of_their_bits() -> None:
    """HLSL has no infinity literal (no `1.#INF`): asfloat of the bits."""
    assert hlsl_float(math.inf) == "asfloat(0x7f800000u)"
    assert hlsl_float(-math.inf) == "asfloat(0xff800000u)"
    assert hlsl_float(math.nan) == "asfloat(0x7fc00000u)"
    assert hlsl_constant((1.0, math.inf)) == "float2(1.0, asfloat(0x7f800000u))"
    assert hlsl_float(0.1) == "0.1" and hlsl_float(3e38) == "3.0e+38"


def test_build_writes_the_shader_and_its_manifest(tmp_path: Path) -> None:
    build_command(HLSL, "-o", str(tmp_path), str(ROOT / "examples" / "basic.mat"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Stone.hlsl", "Stone.json"]
    data = json.loads((tmp_path / "Stone.json").read_text())
    assert data["shaders"]["module"] == "Stone.hlsl" and data["shaders"]["language"] == "hlsl"
    assert data["shaders"]["fragment_entry"] == "fs_main"
    bindings = data["bindings"]
    assert [t["register"] for t in bindings["textures"]] == ["t1", "t3", "t5"]
    assert [s["register"] for s in bindings["samplers"]] == ["s2", "s4", "s6"]
    members = {m["name"]: m for m in bindings["uniform_blocks"][0]["members"]}
    assert members["NormalMatrix"]["offset"] == 128
    assert members["NormalMatrix"]["packoffset"] == "c8"
    assert members["LightDiffuseIntensity"]["packoffset"] == "c12.w"
    assert validate_hlsl((tmp_path / "Stone.hlsl").read_text()) == []
