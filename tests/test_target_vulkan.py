"""`matc build --target vulkan`: GLSL 4.50 with explicit set/binding/location, compiled to
SPIR-V by glslang, validated by spirv-val, and rendered through wgpu (naga) on lavapipe
(tests/wgpu_harness.py) against the float64 reference with the GLSL path's tolerances.

The fragment shader is the compiler's; the harness vertex stage draws one point per fragment
(as tests/fragment_harness.py does for GL), in Vulkan GLSL, feeding the varyings at the
locations the manifest gives. What lavapipe rewrites whatever the shader says (naga drops
`precise`) is shown by its own tests and listed in docs/language.md ("Exact arithmetic").
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import os
import re
import shutil
import struct
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import GOLDEN, example_files
from fragment_harness import VARYING_SOURCES, load_images, report_error
from hypothesis import HealthCheck, event, given, settings
from numeric_chains import (
    CONSTANT_NORMALS,
    chains,
    check_chain_but_listed,
    check_material,
    constant_normal,
)
from strategies import materials
from test_node_edges_gpu import (
    EDGE_TOLERANCE,
    EDGES,
    EXTREMES,
    LIT,
    _node_material,
    apply_reference,
)
from test_node_edges_property import PURE, failures, grid_specials
from test_node_edges_property import _arity as property_arity
from test_node_edges_property import _as_float32 as as_float32
from test_node_edges_property import _node_material as property_material
from test_node_edges_reduction import (
    REDUCTION_EDGES,
    Lane,
    check_reduction_edges,
    lane_params,
    lanes_material,
)
from test_node_edges_vector import VECTOR_EDGES, check_vector_edges
from test_numerics_gpu import CANCEL, CHAIN, MASKED, U, _fragments
from test_reference import COUNT, MASK_BAND, TOLERANCE, random_fragments
from texture_harness import wgpu_texture
from wgpu_harness import Texture, count_spirv_instructions, device, render_spirv

from matc.backends.glsl import GlslOptions, Shaders, generate
from matc.backends.glsl.spirv import compile_spirv
from matc.backends.glsl.target import (
    ATTRIBUTE_LOCATIONS,
    MATERIAL_BINDING,
    VARYING_LOCATIONS,
    VERTEX_BINDING,
    Block,
    texture_bindings,
    uniform_blocks,
)
from matc.backends.layout import TextureBinding
from matc.cli import main
from matc.driver import (
    CompileOptions,
    MaterialBuild,
    analyse,
    compile_source,
    focus_on,
    load,
    preview_shaders,
)
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, fields, shade
from matc.syntax.source import Source

ROOT = Path(__file__).resolve().parent.parent
VULKAN_GOLDEN = GOLDEN / "vulkan"
ROW = 256  # points per row of the harness's image
DECLARATION = re.compile(r"(layout\(location = \d+\) )?(precise )?(in|out) \w+ \w+;")


def spirv_val_tool() -> str:
    tool = shutil.which("spirv-val")
    assert tool, "spirv-val is missing: run scripts/setup.sh (Debian package spirv-tools)"
    return tool


@pytest.fixture(scope="module")
def spirv_val() -> str:
    return spirv_val_tool()


@pytest.fixture(scope="module")
def vulkan() -> Any:
    return device()  # fails, naming scripts/setup.sh, where there is no Vulkan adapter


def _validate(tool: str, spirv: bytes) -> str:
    with tempfile.NamedTemporaryFile(suffix=".spv") as file:
        file.write(spirv)
        file.flush()
        done = subprocess.run(
            [tool, "--target-env", "vulkan1.0", file.name], capture_output=True, text=True
        )
    return (done.stdout + done.stderr).strip() if done.returncode else ""


def _compile(path: Path) -> Any:
    source, problem = load(str(path.relative_to(ROOT)))
    assert problem is None
    compilation = compile_source(source, CompileOptions(target="vulkan"))
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    return compilation


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


# ---- the files: golden GLSL and manifest, SPIR-V that spirv-val accepts ----


@pytest.mark.parametrize("path", example_files(), ids=lambda p: p.stem)
def test_golden(path: Path, update_golden: bool) -> None:
    for build in _compile(path).builds:
        name = build.material.ir.name
        files = {
            f"{name}.frag": build.shaders.fragment,
            f"{name}.vert": build.shaders.vertex,
            f"{name}.json": build.manifest.text("examples/build"),
        }
        for file, text in files.items():
            golden = VULKAN_GOLDEN / file
            if update_golden:
                golden.parent.mkdir(exist_ok=True)
                golden.write_text(text)
            assert golden.exists(), f"no golden {golden}: run pytest --update-golden"
            assert text == golden.read_text(), f"{file} differs from its golden file"


def _offsets(spirv_dis: str, spirv: bytes) -> dict[str, list[int]]:
    """Each uniform block's member offsets as the SPIR-V decorates them."""
    with tempfile.NamedTemporaryFile(suffix=".spv") as file:
        file.write(spirv)
        file.flush()
        text = subprocess.run([spirv_dis, file.name], capture_output=True, text=True).stdout
    offsets: dict[str, list[int]] = {}
    for line in text.splitlines():
        words = line.split()
        if words[:1] == ["OpMemberDecorate"] and words[3] == "Offset":
            offsets.setdefault(words[1].lstrip("%"), []).append(int(words[4]))
    return offsets


def test_build_writes_spirv_that_spirv_val_accepts(tmp_path: Path, spirv_val: str) -> None:
    """Every example: NAME.frag.spv and NAME.vert.spv beside the GLSL, valid for Vulkan 1.0,
    with the uniform block offsets, bindings and locations the manifest gives."""
    status = main(["build", "--target", "vulkan", "-o", str(tmp_path), *map(str, example_files())])
    assert status == 0
    spirv_dis = shutil.which("spirv-dis")
    assert spirv_dis, "spirv-dis is missing: run scripts/setup.sh (Debian package spirv-tools)"
    manifests = sorted(tmp_path.glob("*.json"))
    materials = {
        m.name
        for path in example_files()
        for m in analyse(Source(str(path), path.read_text())).checked
    }
    assert {m.stem for m in manifests} == materials
    for manifest in manifests:
        data = json.loads(manifest.read_text())
        assert data["shaders"]["glsl_version"] == 450
        assert data["shaders"]["uniform_defaults_in_shader"] is False
        decorated: dict[str, list[int]] = {}
        for stage in ("vertex", "fragment"):
            spirv = (tmp_path / data["shaders"]["spirv"][stage]).read_bytes()
            assert _validate(spirv_val, spirv) == "", manifest.name
            assert count_spirv_instructions(spirv) > 10
            decorated |= _offsets(spirv_dis, spirv)
        for block in data["bindings"]["uniform_blocks"]:
            assert decorated[block["name"]] == [m["offset"] for m in block["members"]]
        glsl = (tmp_path / data["shaders"]["fragment"]).read_text()
        for texture, sampler in zip(
            data["bindings"]["textures"], data["bindings"]["samplers"], strict=True
        ):
            assert f"binding = {texture['binding']}) uniform texture2D {texture['name']};" in glsl
            assert f"binding = {sampler['binding']}) uniform sampler {sampler['name']};" in glsl


def test_no_loose_uniforms_and_no_combined_samplers() -> None:
    for path in example_files():
        for build in _compile(path).builds:
            for text in (build.shaders.fragment, build.shaders.vertex):
                assert text.startswith("#version 450\n")
                assert not [line for line in text.splitlines() if line.startswith("uniform ")]
                assert "sampler2D " not in text  # only sampler2D(texture, sampler) in calls
                declarations = [DECLARATION.match(line) for line in text.splitlines()]
                found = [d for d in declarations if d]
                assert found and all(d.group(1) for d in found)


def test_a_missing_glslang_is_E033_and_nothing_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "out"
    status = main(["build", "--target", "vulkan", "-o", str(out), "examples/basic.mat"])
    err = capsys.readouterr().err
    assert status == 1
    assert "error[E033]" in err and "glslangValidator is not on PATH" in err, err
    assert "scripts/setup.sh" in err and "Traceback" not in err
    assert not out.exists()


# ---- the fragment harness, in Vulkan ----


def _harness_vertex(shaders: Shaders) -> str:
    lines = ["#version 450", "layout(location = 0) in vec2 HarnessPosition;"]
    body = []
    for index, (name, kind) in enumerate(shaders.interface.varyings):
        lines.append(f"layout(location = {index + 1}) in {kind} Harness{name};")
        lines.append(f"layout(location = {VARYING_LOCATIONS[name]}) out {kind} {name};")
        body.append(f"    {name} = Harness{name};")
    lines += [
        "void main() {",
        *body,
        "    gl_Position = vec4(HarnessPosition, 0.0, 1.0);",
        "    gl_PointSize = 1.0;",
        "}",
    ]
    return "\n".join(lines) + "\n"


def _pack(block: Block, values: dict[str, Any]) -> bytes:
    """A std140 block's bytes from {member: value} (a matrix as columns)."""
    data = bytearray(block.size)
    for member in block.members:
        value = np.asarray(values[member.name], dtype=np.float32)
        if member.type.startswith("mat"):
            for column in range(value.shape[1]):
                at = member.offset + 16 * column
                data[at : at + 4 * value.shape[0]] = value[:, column].tobytes()
        else:
            flat = value.reshape(-1).tobytes()
            data[member.offset : member.offset + len(flat)] = flat
    return bytes(data)


def _values(shaders: Shaders, scene: Scene) -> dict[str, Any]:
    values: dict[str, Any] = {
        "LightColor": scene.light_color,
        "LightDiffuseIntensity": scene.diffuse_intensity,
        "LightAmbientIntensity": scene.ambient_intensity,
        "LightDirStatic": (0.0, 0.0, 1.0),
    }
    for param in shaders.interface.params:
        values[param.name] = scene.params.get(param.param, param.default)
    return values


def _textures(shaders: Shaders, scene: Scene) -> list[Texture]:
    """Each sampler's image through its settings (tests/texture_harness.py, as the
    WGSL and HLSL harnesses bind them: an sRGB texture decoded by its format), at
    the vulkan target's bindings."""
    textures = []
    for s in shaders.interface.samplers:
        texture, sampler = texture_bindings(s.unit)
        binding = TextureBinding(s.name, "", texture, sampler, s.path, s.unit)
        textures.append(wgpu_texture(s, binding, scene))
    return textures


# glslangValidator is a process a stage (~50-90 ms here): the harness's vertex
# stage is the same text for every shader of the same varyings, and the edge
# tests draw one fragment shader many times, so each text is compiled once.
spirv = functools.cache(compile_spirv)


def run_fragments_vulkan(
    shaders: Shaders, fragments: Fragments, scene: Scene | None = None, spirv_val: str = ""
) -> tuple[np.ndarray, np.ndarray]:
    """As fragment_harness.run_fragments, through glslang's SPIR-V, naga and lavapipe:
    RGBA (N, 4) float32 (-1 where discarded) and which fragments were written."""
    scene = scene or Scene()
    frag = spirv(shaders.fragment, "fragment")
    vert = spirv(_harness_vertex(shaders), "vertex")
    if spirv_val:
        assert _validate(spirv_val, frag) == "" and _validate(spirv_val, vert) == ""
    count = fragments.count
    width = max(1, min(count, ROW))
    height = max(1, math.ceil(count / width))
    index = np.arange(count)
    pixel = np.stack([index % width, index // width], axis=-1).astype(np.float64)
    position = (pixel + 0.5) / np.array([width, height]) * 2.0 - 1.0

    blocks = {b.binding: b for b in uniform_blocks(shaders.interface) if b.stage == "fragment"}
    material = blocks.get(MATERIAL_BINDING)
    eye_light = material is not None and any(m.name == "LightDirStatic" for m in material.members)
    light = np.asarray(fragments.light_dir, dtype=np.float32)
    if eye_light:
        lights, group = np.unique(light, axis=0, return_inverse=True)
        group = group.reshape(-1)
    else:
        lights, group = light[:1], np.zeros(count, dtype=np.intp)
    order = np.argsort(group, kind="stable")
    starts = np.searchsorted(group[order], np.arange(len(lights) + 1))

    arrays = [position]
    for name, _ in shaders.interface.varyings:
        arrays.append(np.asarray(getattr(fragments, VARYING_SOURCES[name])))
    vertices = [np.ascontiguousarray(a[order], dtype=np.float32) for a in arrays]
    values = _values(shaders, scene)
    draws = []
    for number, direction in enumerate(lights):
        first, last = int(starts[number]), int(starts[number + 1])
        uniforms = {}
        if material is not None:
            uniforms[MATERIAL_BINDING] = _pack(material, values | {"LightDirStatic": direction})
        if last > first:
            draws.append((first, last - first, uniforms))
    image = render_spirv(
        vert,
        frag,
        textures=_textures(shaders, scene),
        size=(width, height),
        vertices=vertices,
        topology="point-list",
        draws=draws,
    )
    # clip-space y points up here (naga's SPIR-V reader flips it), readback row 0 is the top
    rgba = image[::-1].reshape(height * width, 4)[:count].copy()  # pixel i: fragment i
    written = rgba[:, 3] != -1.0
    return rgba, written


def run_scenes_vulkan(shaders: Shaders, scenes: Sequence[Scene]) -> np.ndarray:
    """One fragment (Fragments.make's) per scene, each its own draw of one render
    pass with that scene's params: RGBA (len(scenes), 4) float32, what
    run_fragments_vulkan gives each alone, for one pipeline instead of one each."""
    count = len(scenes)
    fragments = Fragments.make(count)
    width = max(1, min(count, ROW))
    height = max(1, math.ceil(count / width))
    index = np.arange(count)
    pixel = np.stack([index % width, index // width], axis=-1).astype(np.float64)
    arrays = [(pixel + 0.5) / np.array([width, height]) * 2.0 - 1.0]
    for name, _ in shaders.interface.varyings:
        arrays.append(np.asarray(getattr(fragments, VARYING_SOURCES[name])))
    blocks = {b.binding: b for b in uniform_blocks(shaders.interface) if b.stage == "fragment"}
    material = blocks.get(MATERIAL_BINDING)
    light = {"LightDirStatic": np.asarray(fragments.light_dir, dtype=np.float32)[0]}
    draws = [
        (
            i,
            1,
            {}
            if material is None
            else {MATERIAL_BINDING: _pack(material, _values(shaders, s) | light)},
        )
        for i, s in enumerate(scenes)
    ]
    image = render_spirv(
        spirv(_harness_vertex(shaders), "vertex"),
        spirv(shaders.fragment, "fragment"),
        textures=_textures(shaders, scenes[0]),
        size=(width, height),
        vertices=[np.ascontiguousarray(a, dtype=np.float32) for a in arrays],
        topology="point-list",
        draws=draws,
    )
    return image[::-1].reshape(height * width, 4)[:count].copy()


# ---- the examples against the reference ----


def _example_builds() -> list[tuple[str, MaterialBuild]]:
    builds = []
    for path in example_files():
        source, problem = load(str(path))
        assert problem is None
        compiled = compile_source(source, CompileOptions(target="vulkan"))
        assert compiled.ok, compiled.diagnostics
        builds += [(f"{path.name}:{b.material.ir.name}", b) for b in compiled.builds]
    return builds


EXAMPLES = _example_builds()
VULKAN_COUNT = COUNT // 4  # 1,024 fragments per example: one draw per light direction


def _scene(build: MaterialBuild) -> Scene:
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return Scene(textures=load_images(paths))


@pytest.mark.parametrize(("label", "build"), EXAMPLES, ids=[label for label, _ in EXAMPLES])
def test_example_matches_reference(
    label: str, build: MaterialBuild, vulkan: Any, spirv_val: str
) -> None:
    """test_reference.py's check: the same random fragments, kept masks and tolerance."""
    seed = sum(label.encode())
    fragments = random_fragments(np.random.default_rng(seed), VULKAN_COUNT)
    scene = _scene(build)
    gpu, written = run_fragments_vulkan(build.shaders, fragments, scene, spirv_val)
    ref, kept = shade(build.material, fragments, scene)
    assert np.isfinite(gpu).all()
    settled = np.ones(fragments.count, dtype=bool)
    if build.material.ir.blend == "masked":
        alpha = fields(build.material, fragments, scene)["alpha"][:, 0]
        cutoff = float(np.float32(build.material.ir.cutoff or 0.0))
        settled = ~(np.abs(alpha - cutoff) < MASK_BAND)
        assert 0 < kept.sum() < fragments.count
    disagree = np.flatnonzero((written != kept) & settled)
    assert len(disagree) == 0, f"kept masks differ at fragments {disagree[:10]}"
    report = report_error(gpu, ref, written & kept)
    assert report["count"] > 0
    worst = report["worst_fragment"]
    assert report["max_all"] <= TOLERANCE, (
        f"max error {report['max_all']:.3g} at fragment {worst}: gpu {gpu[worst]}, ref {ref[worst]}"
    )


# ---- the real vertex stage ----

QUAD = {
    "VertexPosition": [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (1, 1, 0)],
    "VertexTexCoord": [(0, 0), (1, 0), (0, 1), (1, 1)],
    "VertexNormal": [(0, 0, 1)] * 4,
    "VertexTangent": [(1, 0, 0, 1)] * 4,
}


def render_material(shaders: Shaders, uniforms: dict[str, Any], size: int = 8) -> np.ndarray:
    """The material's own two stages on a full-screen quad (identity matrices), rows bottom
    to top as GL reads them."""
    values = _values(shaders, Scene()) | {
        "MVP": np.eye(4),
        "ModelViewMatrix": np.eye(4),
        "NormalMatrix": np.eye(3),
    }
    for param in shaders.interface.params:  # uniforms by param name, as tests/gpu.py takes them
        values[param.name] = uniforms.get(param.param, values[param.name])
    values |= {k: v for k, v in uniforms.items() if k[0].isupper()}
    blocks = {b.binding: _pack(b, values) for b in uniform_blocks(shaders.interface)}
    vertices = {ATTRIBUTE_LOCATIONS[n]: QUAD[n] for n, _ in shaders.interface.attributes}
    image = render_spirv(
        spirv(shaders.vertex, "vertex"),
        spirv(shaders.fragment, "fragment"),
        blocks,
        size=(size, size),
        vertices=vertices,
        topology="triangle-strip",
    )
    return image[::-1]


def test_the_real_vertex_stage_agrees_with_the_harness(vulkan: Any) -> None:
    """Gold (eye space, specular) through its own vertex shader: the vertex block at binding
    0 carries the matrices; on the quad (identity matrices, normal +z) pixel centre p sees
    Normal = (0, 0, 1) and ViewDir = -p, as the harness feeds it (test_reference.py's check)."""
    build = next(b for _, b in EXAMPLES if b.material.ir.name == "Gold")
    assert {b.binding for b in uniform_blocks(build.shaders.interface)} == {
        VERTEX_BINDING,
        MATERIAL_BINDING,
    }
    size, light = 16, (0.3, 0.4, 0.8)
    quad = render_material(build.shaders, {"LightDirStatic": light}, size=size)
    centres = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(centres, centres)  # row j = y, as GL reads back
    position = np.stack([x.ravel(), y.ravel(), np.zeros(size * size)], axis=-1)
    f32 = np.float32
    fragments = Fragments.make(
        size * size,
        normal=(0.0, 0.0, 1.0),
        light_dir=np.asarray(light, f32).astype(np.float64),
        view_dir=(-position).astype(f32).astype(np.float64),
    )
    gpu, written = run_fragments_vulkan(build.shaders, fragments)
    assert written.all()
    assert np.abs(gpu - quad.reshape(-1, 4)).max() <= 1e-4
    ref, _ = shade(build.material, fragments)
    assert np.abs(gpu - ref).max() <= TOLERANCE


# ---- the node edge cases and the finite final colour ----


def _focus(node: str, type_name: str) -> Shaders:
    return _focus_text(_node_material(node, type_name))


def _focus_text(text: str) -> Shaders:
    """The shaders of the material's binding `v`, written raw (no lighting)."""
    analysis = analyse(Source("edge.mat", text))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    focused = focus_on(typed, "v")
    assert focused is not None
    lean = optimise(focused, PassOptions(narrow=False))
    options = GlslOptions(raw_output=True, target="vulkan")
    return generate(lean, analysis.source, options=options)


@pytest.mark.parametrize("node", sorted({case[0] for case in EDGES}))
def test_edges_on_vulkan(node: str, vulkan: Any) -> None:
    """test_node_edges_gpu's cases, each node at float and vec4 width, one fragment each."""
    cases = [(args, want) for name, args, want in EDGES if name == node]
    tolerance = EDGE_TOLERANCE.get(node, 1e-6)
    scalar, vector = _focus(node, "float"), _focus(node, "vec4")
    four = []  # the vec4 shader's scenes: four cases a fragment, one in each lane
    for start in range(0, len(cases), 4):
        columns = list(zip(*[args for args, _ in cases[start : start + 4]], strict=True))
        lanes_in = {
            p: tuple(c) + (0.0,) * (4 - len(c)) for p, c in zip("abcd", columns, strict=False)
        }
        four.append(Scene(params=lanes_in))
    lanes = run_scenes_vulkan(vector, four).reshape(-1)
    singles = run_scenes_vulkan(
        scalar,
        [Scene(params={p: (a,) for p, a in zip("abcd", args, strict=False)}) for args, _ in cases],
    )[:, 0]
    for case, (args, want) in enumerate(cases):
        for got in (float(lanes[case]), float(singles[case]), apply_reference(node, args)):
            assert _close(got, want, tolerance), f"{node}{args}: got {got}, want {want}"


@pytest.mark.parametrize("node", sorted(REDUCTION_EDGES))
def test_reduction_edges_on_vulkan(node: str, vulkan: Any) -> None:
    """tests/test_node_edges_reduction.py's length and distance edges, four lanes a draw."""

    def run(node: str, type_name: str, cases: Sequence[Lane]) -> list[float]:
        shaders = _focus_text(lanes_material(node, type_name))
        scene = Scene(params=lane_params(node, cases))
        lanes = run_fragments_vulkan(shaders, Fragments.make(1), scene)[0][0]
        return [float(v) for v in lanes[: len(cases)]]

    check_reduction_edges(node, run)


@pytest.mark.parametrize("node", sorted(VECTOR_EDGES))
def test_vector_edges_on_vulkan(node: str, vulkan: Any) -> None:
    """tests/test_node_edges_vector.py's edges, every component of each case."""

    def run(text: str, params: dict[str, tuple[float, ...]]) -> list[float]:
        scene = Scene(params=params)
        return [
            float(v)
            for v in run_fragments_vulkan(_focus_text(text), Fragments.make(1), scene)[0][0]
        ]

    check_vector_edges(node, run)


def _close(got: float, want: float, relative: float) -> bool:
    if math.isinf(want):
        return got == want
    return abs(got - want) <= relative * max(1.0, abs(want))


@pytest.mark.parametrize("uniforms", EXTREMES, ids=lambda u: ",".join(u))
def test_final_colour_is_always_finite(uniforms: dict[str, Any], vulkan: Any) -> None:
    compilation = compile_source(Source("extreme.mat", LIT), CompileOptions(target="vulkan"))
    assert compilation.ok
    image = render_material(compilation.builds[0].shaders, uniforms)
    assert np.isfinite(image).all()
    assert (image >= 0.0).all() and (image <= 1.0).all()


def test_uniform_block_packing_is_std140() -> None:
    from matc.backends.glsl.target import std140

    assert std140(["vec3", "float", "vec2", "mat3", "float", "mat4"]) == (
        [0, 12, 16, 32, 80, 96],
        160,
    )
    assert struct.calcsize("<16f") == 64


def test_harness_sees_a_wrong_value(vulkan: Any) -> None:
    """The harness is not blind: a param moved by 0.01 is seen."""
    shaders = _focus("add", "float")
    one = Fragments.make(1)
    got = run_fragments_vulkan(shaders, one, Scene(params={"a": (1.0,), "b": (2.0,)}))[0][0, 0]
    assert got == 3.0
    got = run_fragments_vulkan(shaders, one, Scene(params={"a": (1.01,), "b": (2.0,)}))[0][0, 0]
    assert abs(got - 3.0) > 5e-3


# ---- exact arithmetic: what the SPIR-V asks for, and what lavapipe does through naga ----


def _raw(text: str, optimised: bool = True) -> tuple[Shaders, np.ndarray, np.ndarray]:
    """The binding `out` per fragment of test_numerics_gpu's u ramp: the shaders, the GPU's
    float32 value and the float64 reference."""
    analysis = analyse(Source("chain.mat", text))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=optimised, narrow=False))
    shaders = generate(lean, analysis.source, options=GlslOptions(raw_output=True, target="vulkan"))
    gpu, _ = run_fragments_vulkan(shaders, _fragments())
    return shaders, gpu.astype(np.float64), fields(lean, _fragments())["color"]


def test_the_spirv_asks_for_exact_arithmetic(spirv_val: str) -> None:
    """`precise` becomes NoContraction on every operation of the chain: what a Vulkan driver
    that reads the SPIR-V itself (Mesa's RADV, ANV, lavapipe without naga) honours."""
    shaders, _, _ = _raw(CHAIN)
    spirv = compile_spirv(shaders.fragment, "fragment")
    assert _validate(spirv_val, spirv) == ""
    words = np.frombuffer(spirv, dtype="<u4")
    op_decorate, no_contraction = 71, 42
    decorations = [
        index
        for index in range(5, len(words) - 2)
        if words[index] == (3 << 16 | op_decorate) and words[index + 2] == no_contraction
    ]
    assert len(decorations) >= 200  # one per product at least


# What lavapipe computes through wgpu, whatever the SPIR-V says: naga, which wgpu runs every
# SPIR-V module through, drops NoContraction, and lavapipe's optimiser then reassociates and
# folds x * 0 and x - x as Mesa GL does without `precise`. Each test shows one rewrite from
# docs/language.md's list ("Exact arithmetic", the vulkan target); should one start to hold,
# the test fails and the list is out of date.


def test_listed_lavapipe_reassociates_a_chain_of_products() -> None:
    """u * 1.5636 * ... (200 products) is u * 1.5636^200 = u * inf: +inf where the chain is
    finite (0 < u <= 0.507), NaN at u = 0 (the reference: 0)."""
    _, gpu, ref = _raw(CHAIN)
    gpu, ref = gpu[:, 0], ref[:, 0]
    finite = np.isfinite(ref) & (U > 0.0)
    assert finite.sum() == 7 and np.isinf(gpu[finite]).all()
    assert ref[0] == 0.0 and np.isnan(gpu[0])
    assert (np.isinf(gpu[~np.isfinite(ref)])).all()  # where the chain overflows, both agree


def test_listed_lavapipe_folds_cancelling_overflow() -> None:
    """At u = 1: inf - inf (twice - twice, s * s - s * s) is 0, not NaN; inf * zero stays
    NaN, zero being a runtime value (texcoord().y)."""
    _, gpu, ref = _raw(CANCEL)
    assert np.isnan(ref[-1]).all()
    assert np.isnan(gpu[-1, 0]) and gpu[-1, 1] == 0.0 and gpu[-1, 2] == 0.0


@pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
def test_listed_lavapipe_folds_the_masked_alpha_inf_minus_inf(optimised: bool) -> None:
    """alpha = big - big with big = inf (params): 0 on lavapipe, so every fragment is
    discarded; the reference keeps all but u = 0 (NaN is not below the cutoff)."""
    compilation = compile_source(
        Source("m.mat", MASKED), CompileOptions(optimise=optimised, target="vulkan")
    )
    assert compilation.ok
    build = compilation.builds[0]
    _, kept = run_fragments_vulkan(build.shaders, _fragments())
    _, ref_kept = shade(build.material, _fragments())
    assert ref_kept[1:].all() and not ref_kept[0]
    assert not kept.any()


@pytest.mark.parametrize(
    "text",
    [
        "material R {\n shading unlit\n param k: float = 1.5636\n param n: float = 3e38\n"
        " v = texcoord().x * n\n out = (v * k) * k - (v * k) * k\n output { color = out }\n}\n",
        "material R {\n shading unlit\n param a: float = 1e30\n param b: float = 2\n"
        " out = lerp(texcoord().x * a, a * b, 0.5)\n output { color = out }\n}\n",
    ],
    ids=["cancel", "lerp"],
)
def test_what_is_not_cancelling_infinity_matches(text: str) -> None:
    """Where no inf or NaN has to survive a rewrite, the values match the reference: finite
    operands by params only (no constant for lavapipe to fold)."""
    _, gpu, ref = _raw(text)
    finite = np.isfinite(ref[:, 0])
    assert finite.any()
    assert np.allclose(gpu[finite, 0], ref[finite, 0], rtol=1e-6, atol=0.0)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with `textures` -> examples/textures, where the .mat files go."""
    folder = tmp_path_factory.mktemp("vulkan")
    os.symlink(ROOT / "examples" / "textures", folder / "textures", target_is_directory=True)
    return folder


@settings(
    max_examples=15,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(text=materials())
def test_random_materials_compile_to_valid_spirv(
    text: str, spirv_val: str, workspace: Path
) -> None:
    """Every node at every width (tests/strategies.py), and a binding's own preview shader:
    glslang takes the GLSL 4.50 and spirv-val the SPIR-V."""
    path = workspace / "m.mat"
    path.write_text(text)
    source, _ = load(str(path))
    compilation = compile_source(source, CompileOptions(target="vulkan"))
    assert compilation.ok
    for build in compilation.builds:
        for stage in ("fragment", "vertex"):
            assert _validate(spirv_val, compile_spirv(getattr(build.shaders, stage), stage)) == ""
    typed = analyse(source).typed[0]
    assert typed is not None
    for binding in typed.ir.bindings[:1]:
        shaders = preview_shaders(typed, binding.name, source, "vulkan")
        assert shaders is not None
        assert _validate(spirv_val, compile_spirv(shaders.fragment, "fragment")) == ""


# ---- the numerical property tests (tests/test_node_edges_property.py) on vulkan ----


class VulkanLanes:
    """A node compiled once with vec4 params (its preview shader, raw), one point per four
    cases, each point a draw with its own params: test_node_edges_property's Lanes."""

    def __init__(self, node: str) -> None:
        analysis = analyse(Source("edge.mat", property_material(node)))
        assert not analysis.has_errors, analysis.diagnostics
        typed = analysis.typed[0]
        assert typed is not None
        shaders = preview_shaders(typed, "v", analysis.source, "vulkan")
        assert shaders is not None
        self.shaders, self.params = shaders, "abcd"[: property_arity(node)]
        self.fragment = compile_spirv(shaders.fragment, "fragment")
        self.vertex = compile_spirv(_harness_vertex(shaders), "vertex")
        blocks = uniform_blocks(shaders.interface)
        self.block = next(b for b in blocks if b.binding == MATERIAL_BINDING)

    def __call__(self, cases: Sequence[Sequence[float]]) -> list[float]:
        chunks = [list(cases[i : i + 4]) for i in range(0, len(cases), 4)]
        values = _values(self.shaders, Scene())
        draws = []
        for index, chunk in enumerate(chunks):
            padded = chunk + [(0.0,) * len(self.params)] * (4 - len(chunk))
            columns = dict(zip(self.params, zip(*padded, strict=True), strict=True))
            names = {p.param: p.name for p in self.shaders.interface.params}
            params = {names[p]: column for p, column in columns.items() if p in names}
            draws.append((index, 1, {MATERIAL_BINDING: _pack(self.block, values | params)}))
        width = min(len(chunks), ROW)
        height = math.ceil(len(chunks) / width)
        pixel = np.arange(len(chunks))
        position = np.stack([pixel % width, pixel // width], axis=-1) + 0.5
        position = position / np.array([width, height]) * 2.0 - 1.0
        image = render_spirv(
            self.vertex,
            self.fragment,
            size=(width, height),
            vertices=[position],
            topology="point-list",
            draws=draws,
        )
        lanes = image[::-1].reshape(-1, 4)[: len(chunks)].reshape(-1)
        return [float(v) for v in lanes[: len(cases)]]


@pytest.mark.parametrize("node", PURE)
def test_node_on_the_grid_of_specials(node: str, vulkan: Any) -> None:
    """Every combination of the special values, with test_node_edges_property's verdict
    (its tolerances, flushed subnormals, overflow)."""
    arity = property_arity(node)
    specials = grid_specials(node)
    cases = [as_float32(c) for c in itertools.product(specials, repeat=arity)]
    problems = failures(node, cases, VulkanLanes(node)(cases))
    assert not problems, f"{len(problems)} of {len(cases)} cases of {node}:\n" + "\n".join(
        problems[:10]
    )


def test_vulkan_glsl_words_are_reserved(spirv_val: str) -> None:
    """GL_KHR_vulkan_glsl's types (sampler, texture2D, subpassInput, ...) are names in the
    other dialects, words in this one: a binding or param so named is renamed here only."""
    text = """material K {
    shading unlit
    param sampler: float = 0.5
    texture2D = texcoord().x * sampler
    subpassInput = texture2D * 2
    output { color = subpassInput + texture2D }
}
"""
    fragments = {}
    for target in ("vulkan", "glsl400"):
        compilation = compile_source(Source("k.mat", text), CompileOptions(target=target))
        assert compilation.ok
        fragments[target] = compilation.builds[0].shaders.fragment
    assert "float texture2D_ = " in fragments["vulkan"] and "sampler_;" in fragments["vulkan"]
    assert "float texture2D = " in fragments["glsl400"]
    spirv = compile_spirv(fragments["vulkan"], "fragment")
    assert _validate(spirv_val, spirv) == ""


# ---- random chains of + - * and lerp over overflowing and cancelling values ----


def _chain(text: str, optimised: bool) -> tuple[np.ndarray, np.ndarray]:
    """The binding `out` per fragment of the u ramp: GPU float32, reference float64."""
    _, gpu, ref = _raw(text, optimised)
    return gpu[:, 0], ref[:, 0]


@settings(max_examples=20, deadline=None, derandomize=True)
@given(text=chains(literals=False))
def test_random_chains(text: str) -> None:
    """tests/test_numerics_gpu.py's property on the vulkan target (glslang, naga,
    lavapipe), params for the constants (lavapipe folds literals): the class of
    the value (NaN, the infinity, finite) is the reference's at -O and -O0,
    except the listed rules (x - x is 0 on lavapipe, and so is a product by it;
    docs/language.md), where only the reference's NaN may be lost."""
    listed = check_chain_but_listed(_chain, text, "vulkan")
    event("a NaN the listed rules may lose (x - x, x * 0)" if listed else "compared strictly")


def draw_vulkan(build: Any, fragments: Fragments, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    return run_fragments_vulkan(build.shaders, fragments, scene)


# glslang folds the NaN component's constant expression to an inf constant in
# the SPIR-V, which naga's SPIR-V front end refuses ("Float literal is
# infinite"), so the vulkan target draws it on no wgpu harness.
VULKAN_CONSTANT_NORMALS = {k: v for k, v in CONSTANT_NORMALS.items() if k != "a NaN component"}


@pytest.mark.parametrize("text", VULKAN_CONSTANT_NORMALS.values(), ids=VULKAN_CONSTANT_NORMALS)
def test_a_constant_normal_matches_the_reference(text: str) -> None:
    check_material(text, draw_vulkan, "vulkan", dialect="vulkan")


@settings(
    max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(text=materials())
def test_random_materials_match_the_reference(text: str) -> None:
    """Every node at every width (tests/strategies.py), -O and -O0: the final colour
    and the kept mask are the float64 reference's within the GLSL path's tolerance,
    constant normals included (CONSTANT_NORMALS)."""
    event("a constant normal" if constant_normal(text) else "no constant normal")
    check_material(text, draw_vulkan, "vulkan", dialect="vulkan")
