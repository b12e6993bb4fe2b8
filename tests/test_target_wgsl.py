"""`matc build --target wgsl`: one WGSL module per material (vs_main, fs_main).

Every example's module matches its golden file (tests/golden/wgsl, rewritten by
`pytest --update-golden`), is valid for naga (wgpu's, on lavapipe), and draws
what the float64 reference computes within the GLSL path's tolerances
(tests/test_reference.py) through the WGSL fragment harness; the guarded nodes
give their documented results at the edges (tests/test_node_edges_gpu.py's
cases) and the final colour is finite whatever the inputs.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from gpu_target_cases import (
    ROOT,
    GpuTarget,
    PointRenderer,
    TargetCases,
    build_command,
)
from wgpu_harness import render_wgsl, validate_wgsl
from wgsl_fragment_harness import harness_source, pack_uniforms, run_wgsl_fragments

from matc.backends.wgsl import WgslOptions, generate
from matc.backends.wgsl.manifest import wgsl_manifest_data
from matc.backends.wgsl.names import WGSL_KEYWORDS


def _check_golden(text: str) -> None:
    assert "\n@vertex\nfn vs_main(" in text and "\n@fragment\nfn fs_main(" in text


def _draw_stages(
    module: Any, values: dict[str, Any], vertices: dict[int, np.ndarray], size: int
) -> np.ndarray:
    return render_wgsl(
        module.text, pack_uniforms(module, values), size=(size, size), vertices=vertices
    )


def _points(module: Any) -> PointRenderer:
    assert validate_wgsl(module.text) == []
    source = harness_source(module)

    def render(
        size: tuple[int, int], position: np.ndarray, draws: list[tuple[int, int, bytes]]
    ) -> np.ndarray:
        return render_wgsl(
            source,
            size=size,
            vertices=[position],
            topology="point-list",
            vertex_entry="harness_vs",
            draws=draws,
        )

    return render


RESERVED = ("fn", "let", "var", "textureSample", "uniforms", "f32", "_", "_x", "select")
WGSL = GpuTarget(
    name="wgsl",
    golden=ROOT / "tests" / "golden" / "wgsl",
    generate=generate,
    raw=WgslOptions(raw_output=True),
    draw=run_wgsl_fragments,
    problems=validate_wgsl,
    check_golden=_check_golden,
    manifest=wgsl_manifest_data,
    draw_stages=_draw_stages,
    points=_points,
    extension=".wgsl",
    fragment_start="fn fs_main(",
    uniform="uniforms.{}",
    reserved=RESERVED,
    forbidden=frozenset(WGSL_KEYWORDS | {"textureSample", "uniforms", "f32", "_", "select"}),
)


class TestWgsl(TargetCases):
    target = WGSL


def test_build_writes_the_module_and_its_manifest(tmp_path: Path) -> None:
    build_command(WGSL, "-o", str(tmp_path), str(ROOT / "examples" / "basic.mat"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Stone.json", "Stone.wgsl"]
    data = json.loads((tmp_path / "Stone.json").read_text())
    assert data["shaders"]["module"] == "Stone.wgsl"
    assert data["shaders"]["vertex_entry"] == "vs_main"
    bindings = data["bindings"]
    assert [t["binding"] for t in bindings["textures"]] == [1, 3, 5]
    assert [s["binding"] for s in bindings["samplers"]] == [2, 4, 6]
    offsets = {m["name"]: m["offset"] for m in bindings["uniform_blocks"][0]["members"]}
    assert offsets["MVP"] == 0 and offsets["NormalMatrix"] == 128
    assert validate_wgsl((tmp_path / "Stone.wgsl").read_text()) == []
