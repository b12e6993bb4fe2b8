"""`matc build --target wgsl`: one WGSL module per material (vs_main, fs_main).

Every example's module matches its golden file (tests/golden/wgsl, rewritten by
`pytest --update-golden`), is valid for naga (wgpu's, on lavapipe), and draws
what the float64 reference computes within the GLSL path's tolerances
(tests/test_reference.py) through the WGSL fragment harness; the guarded nodes
give their documented results at the edges (tests/test_node_edges_gpu.py's
cases) and the final colour is finite whatever the inputs.
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import GOLDEN, example_files
from fragment_harness import load_images, report_error
from hypothesis import HealthCheck, assume, event, given, settings
from numeric_chains import chain_fragments, chains, check_chain_but_listed, check_material
from strategies import materials
from test_node_edges_gpu import EDGES, EXTREMES, LIT, _close, _node_material, apply_reference
from test_node_edges_property import PURE, TERNARY_SPECIALS, failures
from test_node_edges_property import _arity as property_arity
from test_node_edges_property import _as_float32 as as_float32
from test_node_edges_property import _node_material as property_material
from test_node_edges_property import _specials as property_specials
from test_numerics_gpu import CANCEL, CHAIN, EXTREME_LERPS, U, _fragments
from test_reference import MASK_BAND, TOLERANCE, random_fragments
from wgpu_harness import render_wgsl, validate_wgsl
from wgsl_fragment_harness import harness_source, pack_uniforms, run_wgsl_fragments

from matc import __version__, ir
from matc.backends.wgsl import WgslOptions, generate
from matc.backends.wgsl.manifest import wgsl_manifest_data
from matc.backends.wgsl.names import WGSL_KEYWORDS
from matc.driver import CompileOptions, analyse, compile_source, focus_on, load
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, fields, shade
from matc.syntax.source import Source

ROOT = Path(__file__).resolve().parent.parent
WGSL_GOLDEN = GOLDEN / "wgsl"
COUNT = 1024  # fragments per example material


def _builds(path: Path) -> list[tuple[Any, Any]]:
    source, problem = load(str(path.relative_to(ROOT)))
    assert problem is None
    compilation = compile_source(source)
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    return [(build, source) for build in compilation.builds]


EXAMPLES = [
    (f"{path.name}:{build.material.ir.name}", build, source)
    for path in example_files()
    for build, source in _builds(path)
]


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def _files(build: Any, source: Source) -> dict[str, str]:
    module = generate(build.material, source, __version__)
    name = build.material.ir.name
    data = wgsl_manifest_data(build.manifest, module, "examples/build")
    return {f"{name}.wgsl": module.text, f"{name}.json": json.dumps(data, indent=2) + "\n"}


@pytest.mark.parametrize(("label", "build", "source"), EXAMPLES, ids=[e[0] for e in EXAMPLES])
def test_golden_and_valid_for_naga(
    label: str, build: Any, source: Source, update_golden: bool
) -> None:
    for name, text in _files(build, source).items():
        golden = WGSL_GOLDEN / name
        if update_golden:
            golden.parent.mkdir(exist_ok=True)
            golden.write_text(text)
        assert golden.exists(), f"no golden {golden}: run pytest --update-golden"
        assert text == golden.read_text(), f"{name} differs from its golden file"
        if name.endswith(".wgsl"):
            assert validate_wgsl(text) == []
            assert "\n@vertex\nfn vs_main(" in text and "\n@fragment\nfn fs_main(" in text


def _scene(build: Any) -> Scene:
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return Scene(textures=load_images(paths))


@pytest.mark.parametrize(("label", "build", "source"), EXAMPLES, ids=[e[0] for e in EXAMPLES])
def test_example_matches_reference(label: str, build: Any, source: Source) -> None:
    fragments = random_fragments(np.random.default_rng(sum(label.encode())), COUNT)
    scene = _scene(build)
    module = generate(build.material, source)
    gpu, written = run_wgsl_fragments(module, fragments, scene)
    ref, kept = shade(build.material, fragments, scene)
    assert np.isfinite(gpu).all()
    settled = np.ones(COUNT, dtype=bool)
    if build.material.ir.blend == "masked":
        alpha = fields(build.material, fragments, scene)["alpha"][:, 0]
        cutoff = float(np.float32(build.material.ir.cutoff or 0.0))
        settled = ~(np.abs(alpha - cutoff) < MASK_BAND)
        assert 0 < kept.sum() < COUNT
    disagree = np.flatnonzero((written != kept) & settled)
    assert len(disagree) == 0, f"kept masks differ at fragments {disagree[:10]}"
    report = report_error(gpu, ref, written & kept)
    assert report["count"] > 0
    assert report["max_all"] <= TOLERANCE, report


def test_harness_sees_a_wrong_reference() -> None:
    """The comparison has teeth: half a texel off, or a flipped view, fails."""
    label, build, source = next(e for e in EXAMPLES if e[0] == "basic.mat:Stone")
    fragments = random_fragments(np.random.default_rng(7), 512)
    scene = _scene(build)
    gpu, _ = run_wgsl_fragments(generate(build.material, source), fragments, scene)
    for wrong in (
        Fragments(
            fragments.texcoord + 0.5 / 256,
            fragments.normal,
            fragments.light_dir,
            fragments.view_dir,
        ),
        Fragments(fragments.texcoord, fragments.normal, fragments.light_dir, -fragments.view_dir),
    ):
        ref, _ = shade(build.material, wrong, scene)
        assert report_error(gpu, ref)["max_all"] > 20 * TOLERANCE


def test_the_real_vertex_stage_draws_what_the_harness_feeds() -> None:
    """vs_main on a full-screen quad (identity matrices, normal +z) gives pixel
    centre p Normal = (0, 0, 1) and ViewDir = -p: the harness's inputs."""
    label, build, source = next(e for e in EXAMPLES if e[0] == "materials.mat:Gold")
    module = generate(build.material, source)
    size = 16
    light = (0.3, 0.4, 0.8)
    values = {
        "MVP": np.eye(4),
        "ModelViewMatrix": np.eye(4),
        "NormalMatrix": np.eye(3),
        "LightColor": (1.0, 1.0, 1.0),
        "LightDiffuseIntensity": 1.0,
        "LightAmbientIntensity": 0.2,
        "LightDirStatic": light,
        **{p.name: p.default for p in module.interface.params},
    }
    quad = [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (-1, 1, 0), (1, -1, 0), (1, 1, 0)]
    vertices = {0: np.array(quad, dtype=np.float32), 1: np.array([(0, 0, 1)] * 6, dtype=np.float32)}
    image = render_wgsl(
        module.text, pack_uniforms(module, values), size=(size, size), vertices=vertices
    )
    centres = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(centres, -centres)  # row 0 is the top
    count = size * size
    view = -np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(count, 3)
    fragments = Fragments.make(
        count,
        normal=np.tile([0.0, 0.0, 1.0], (count, 1)),
        view_dir=view,
        light_dir=np.tile(light, (count, 1)),
    )
    ref, _ = shade(build.material, fragments, Scene())
    assert np.abs(image.reshape(count, 4) - ref).max() <= TOLERANCE


# ---- the guarded nodes at their edges, and the final colour at extremes ----


def _focus(node: str, type_name: str) -> Any:
    analysis = analyse(Source("edge.mat", _node_material(node, type_name)))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "v")
    assert focused is not None
    return generate(
        optimise(focused, PassOptions(narrow=False)),
        analysis.source,
        options=WgslOptions(raw_output=True),
    )


def _value(module: Any, values: dict[str, Any]) -> np.ndarray:
    fragments = Fragments.make(1)
    scene = Scene(params={k: tuple(np.atleast_1d(v)) for k, v in values.items()})
    gpu, _ = run_wgsl_fragments(module, fragments, scene)
    return gpu[0]


@pytest.mark.parametrize("node", sorted({case[0] for case in EDGES}))
def test_edges_on_wgsl(node: str) -> None:
    cases = [(args, want) for name, args, want in EDGES if name == node]
    tolerance = 2e-5 if node in ("power", "log") else 1e-6
    scalar, vector = _focus(node, "float"), _focus(node, "vec4")
    for start in range(0, len(cases), 4):
        chunk = cases[start : start + 4]
        columns = list(zip(*[args for args, _ in chunk], strict=True))
        lanes = _value(
            vector,
            {p: tuple(c) + (0.0,) * (4 - len(c)) for p, c in zip("abc", columns, strict=False)},
        )
        for lane, (args, want) in enumerate(chunk):
            single = _value(scalar, dict(zip("abc", args, strict=False)))[0]
            for got in (float(lanes[lane]), float(single), apply_reference(node, args)):
                assert _close(got, want, tolerance), f"{node}{args}: got {got}, want {want}"


@pytest.mark.parametrize("uniforms", EXTREMES, ids=lambda u: ",".join(u))
def test_final_colour_is_always_finite(uniforms: dict[str, Any]) -> None:
    analysis = analyse(Source("extreme.mat", LIT))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    module = generate(optimise(typed), analysis.source)
    light = uniforms.get("LightDirStatic", (0.0, 0.0, 1.0))
    fragments = Fragments.make(4, light_dir=np.tile(light, (4, 1)))
    params = {k: v for k, v in uniforms.items() if not k.startswith("Light")}
    scene = Scene(
        light_color=uniforms.get("LightColor", (1.0, 1.0, 1.0)),
        diffuse_intensity=uniforms.get("LightDiffuseIntensity", 1.0),
        params={k: tuple(np.atleast_1d(v)) for k, v in params.items()},
    )
    gpu, _ = run_wgsl_fragments(module, fragments, scene)
    assert np.isfinite(gpu).all() and (gpu >= 0.0).all() and (gpu <= 1.0).all()


# ---- what WGSL itself refuses: constant infinities, folded constant expressions ----


def _raw(text: str, optimised: bool) -> tuple[float, float]:
    analysis = analyse(Source("m.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=optimised, narrow=False))
    module = generate(lean, analysis.source, options=WgslOptions(raw_output=True))
    gpu, _ = run_wgsl_fragments(module, Fragments.make(1))
    return float(gpu[0, 0]), float(fields(lean, Fragments.make(1))["color"][0, 0])


@pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
@pytest.mark.parametrize(
    ("expression", "want"),
    [
        ("3e38 * 10", math.inf),  # unfolded (not finite): naga would refuse 3e38 * 10.0
        ("-(3e38 * 10)", -math.inf),
        ("0.1 + 0.2", float(np.float32(np.float32(0.1) + np.float32(0.2)))),  # in f32, not f64
        ("min(3e38 * 10, 1)", 1.0),
    ],
)
def test_constant_expressions_are_computed_in_f32_at_run_time(
    expression: str, want: float, optimised: bool
) -> None:
    text = f"material M {{\n    out = {expression}\n    output {{ color = out }}\n}}\n"
    got, reference = _raw(text, optimised)
    assert got == want and float(np.float32(reference)) == want


def test_reserved_words_are_renamed() -> None:
    names = ["fn", "let", "var", "textureSample", "uniforms", "f32", "_", "_x", "select"]
    params = "\n".join(f"    param {n}: float = 0.25" for n in names)
    total = " + ".join(names)
    text = f"material M {{\n{params}\n    sum = {total}\n    output {{ color = sum }}\n}}\n"
    compilation = compile_source(Source("m.mat", text), CompileOptions(optimise=False))
    assert compilation.ok, compilation.diagnostics
    build = compilation.builds[0]
    module = generate(build.material, Source("m.mat", text))
    assert validate_wgsl(module.text) == []
    members = [p.name for p in module.interface.params]
    assert not set(members) & (WGSL_KEYWORDS | {"textureSample", "uniforms", "f32", "_", "select"})
    gpu, _ = run_wgsl_fragments(module, Fragments.make(1))
    assert gpu[0, 0] == 1.0  # 9 x 0.25, clamped


# ---- exact arithmetic: what holds, and what lavapipe rewrites whatever WGSL says ----


@pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
@pytest.mark.parametrize("case", EXTREME_LERPS, ids=lambda c: f"lerp{c[:3]}")
def test_extreme_lerps_agree_at_both_optimisation_levels(
    case: tuple[float, ...], optimised: bool
) -> None:
    """Folded (-O) or computed by the GPU (-O0), lerp's overflowing terms give
    the value in range (tests/test_numerics_gpu.py's cases)."""
    x, y, t, want = case
    text = (
        "material Lerp {\n    shading unlit\n"
        f"    out = lerp({x!r}, {y!r}, {t!r}) / 3e38 / 2\n"
        "    output { color = out }\n}\n"
    )
    expected = float(np.clip(want / 6e38, 0.0, 1.0))
    compilation = compile_source(Source("m.mat", text), CompileOptions(optimise=optimised))
    build = compilation.builds[0]
    gpu, _ = run_wgsl_fragments(generate(build.material, Source("m.mat", text)), _fragments())
    assert np.allclose(gpu[:, 0], expected, rtol=1e-6), gpu[:, 0]


def _raw_all(text: str) -> tuple[np.ndarray, np.ndarray]:
    analysis = analyse(Source("c.mat", text))
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(narrow=False))
    module = generate(lean, analysis.source, options=WgslOptions(raw_output=True))
    gpu, _ = run_wgsl_fragments(module, _fragments())
    return gpu.astype(np.float64), fields(lean, _fragments())["color"]


def test_lavapipe_rewrites_what_wgsl_cannot_forbid() -> None:
    """WGSL has no `precise` and naga drops SPIR-V's NoContraction, so
    lavapipe's optimiser reassociates and folds as Mesa's GL does without
    `precise` (docs/language.md, "The wgsl target"): a chain of products by a
    constant becomes one product by +inf, inf * 0 and inf - inf become 0. This
    test pins those rewrites as the docs list them; where a value is finite in
    the reference and the chain is short, the WGSL path is exact."""
    chain, chain_ref = _raw_all(CHAIN)
    finite = np.isfinite(chain_ref[:, 0])
    assert finite[U <= 0.5].all()
    assert np.isinf(chain[1:, 0]).all()  # folded into u * 1.5636^200 = +inf
    cancel, cancel_ref = _raw_all(CANCEL)
    assert np.isnan(cancel_ref[-1]).all()
    assert (cancel[-1, 1:3] == 0.0).all()  # inf - inf: 0, not NaN
    short = "material Short {\n    shading unlit\n    out = texcoord().x * 1.5 * 1.5\n"
    short += "    output { color = out }\n}\n"
    got, want = _raw_all(short)
    assert np.allclose(got[:, 0], want[:, 0], rtol=2 * 2.0**-24, atol=0.0)


def test_build_writes_the_module_and_its_manifest(tmp_path: Path) -> None:
    example = ROOT / "examples" / "basic.mat"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "matc",
            "build",
            "--target",
            "wgsl",
            "-o",
            str(tmp_path),
            str(example),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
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


def test_print_writes_the_module(tmp_path: Path) -> None:
    example = ROOT / "examples" / "materials.mat"
    command = [sys.executable, "-m", "matc", "build", "--target", "wgsl", "--print", str(example)]
    done = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("\nfn fs_main(") == 3 and not any(tmp_path.iterdir())


@pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
def test_dot_of_vectors_and_of_floats(optimised: bool) -> None:
    """WGSL's dot takes vectors only: of two floats the module writes their product."""
    text = (
        "material D {\n    shading unlit\n    param a: vec3 = vec3(1, 2, 3)\n"
        "    param s: float = 2\n    u = texcoord().x\n"
        "    out = vec3(dot(a, vec3(u, 1, 0.5)), dot(s, u), dot(2, 3))\n"
        "    output { color = out }\n}\n"
    )
    analysis = analyse(Source("d.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=optimised, narrow=False))
    module = generate(lean, analysis.source, options=WgslOptions(raw_output=True))
    assert "dot(uniforms.a, " in module.text and "uniforms.s * u" in module.text
    gpu, _ = run_wgsl_fragments(module, _fragments())
    want = fields(lean, _fragments())["color"]
    assert np.allclose(gpu[:, :3], want, rtol=4 * 2.0**-24, atol=0.0)


@settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(text=materials())
def test_random_materials_are_valid_wgsl(text: str) -> None:
    """Every node at every width, folded or not (-O0 leaves operations on constants
    alone, which naga would fold): naga accepts the module."""
    for optimised in (True, False):
        compilation = compile_source(
            Source("m.mat", text), CompileOptions(optimise=optimised, check_files=False)
        )
        assert compilation.ok, compilation.diagnostics
        for build in compilation.builds:
            module = generate(build.material, Source("m.mat", text))
            assert validate_wgsl(module.text) == [], module.text


# ---- the numerical property tests (tests/test_node_edges_property.py) on WGSL ----


class WgslLanes:
    """A node compiled once with vec4 params (its preview module, raw), one point per
    four cases, each point a draw with its own uniform buffer."""

    def __init__(self, node: str) -> None:
        analysis = analyse(Source("edge.mat", property_material(node)))
        assert not analysis.has_errors, analysis.diagnostics
        typed = analysis.typed[0]
        assert typed is not None
        focused = focus_on(typed, "v")
        assert focused is not None
        lean = optimise(focused, PassOptions(narrow=False))
        self.module = generate(lean, analysis.source, options=WgslOptions(raw_output=True))
        assert validate_wgsl(self.module.text) == []
        self.params = "abc"[: property_arity(node)]

    def __call__(self, cases: Sequence[Sequence[float]]) -> list[float]:
        chunks = [list(cases[i : i + 4]) for i in range(0, len(cases), 4)]
        names = {p.param: p.name for p in self.module.interface.params}
        draws = []
        for index, chunk in enumerate(chunks):
            padded = chunk + [(0.0,) * len(self.params)] * (4 - len(chunk))
            columns = dict(zip(self.params, zip(*padded, strict=True), strict=True))
            values = {names[p]: column for p, column in columns.items() if p in names}
            draws.append((index, 1, pack_uniforms(self.module, values)))
        width = min(len(chunks), 256)
        height = math.ceil(len(chunks) / width)
        pixel = np.arange(len(chunks))
        px, py = pixel % width, pixel // width
        position = np.stack([(px + 0.5) / width * 2 - 1, 1 - (py + 0.5) / height * 2], axis=-1)
        image = render_wgsl(
            harness_source(self.module),
            size=(width, height),
            vertices=[position],
            topology="point-list",
            vertex_entry="harness_vs",
            draws=draws,
        )
        lanes = image[py, px].reshape(-1)
        return [float(v) for v in lanes[: len(cases)]]


@pytest.mark.parametrize("node", PURE)
def test_node_on_the_grid_of_specials(node: str) -> None:
    """Every combination of the special values, with test_node_edges_property's verdict
    (its tolerances, flushed subnormals, overflow)."""
    arity = property_arity(node)
    specials = property_specials(node) if arity < 3 else TERNARY_SPECIALS
    cases = [as_float32(c) for c in itertools.product(specials, repeat=arity)]
    problems = failures(node, cases, WgslLanes(node)(cases))
    assert not problems, f"{len(problems)} of {len(cases)} cases of {node}:\n" + "\n".join(
        problems[:10]
    )


# ---- random chains of + - * and lerp over overflowing and cancelling values ----


def _chain(text: str, optimised: bool) -> tuple[np.ndarray, np.ndarray]:
    """The binding `out` per fragment of the u ramp: GPU float32, reference float64."""
    analysis = analyse(Source("chain.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=optimised, narrow=False))
    module = generate(lean, analysis.source, options=WgslOptions(raw_output=True))
    gpu, _ = run_wgsl_fragments(module, chain_fragments())
    return gpu[:, 0].astype(np.float64), fields(lean, chain_fragments())["color"][:, 0]


@settings(max_examples=20, deadline=None, derandomize=True)
@given(text=chains(literals=False))
def test_random_chains(text: str) -> None:
    """tests/test_numerics_gpu.py's property on the wgsl target, params for the
    constants (lavapipe folds literals): the class of the value (NaN, the
    infinity, finite) is the reference's at -O and -O0, except the listed rules
    (x - x is 0 on lavapipe, and so is a product by it; docs/language.md), where
    only the reference's NaN may be lost."""
    listed = check_chain_but_listed(_chain, text, "wgsl")
    event("a NaN the listed rules may lose (x - x, x * 0)" if listed else "compared strictly")


def _draw(build: Any, fragments: Fragments, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    return run_wgsl_fragments(generate(build.material, Source("m.mat", "")), fragments, scene)


# Two open defects this property found (see the session note): a normal field
# that is a constant expression of mixed widths writes WGSL naga refuses, and a
# constant normal past the float32 range (3.4028235e38) is lit with the ambient
# term where the reference's colour is 0. Pinned below; the property leaves out
# materials whose normal is constant until they are fixed.
CONSTANT_NORMAL_CASES = [
    "material A { output { alpha = 0 normal = #000 + #0000 } }",
    "material A { output { normal = 3.4028235e38 } }",
]


def _constant_normal(text: str) -> bool:
    """Whether some material's normal field reads no param, texture or texcoord."""
    compiled = compile_source(Source("m.mat", text))
    for build in compiled.builds:
        nodes = build.material.ir.nodes
        for field, root in build.material.ir.outputs:
            if field != "normal":
                continue
            stack, seen = [root], set()
            while stack:
                index = stack.pop()
                if index in seen:
                    continue
                seen.add(index)
                if nodes[index].op in (ir.PARAM, ir.TEXTURE, ir.TEXCOORD):
                    break
                stack.extend(nodes[index].args)
            else:
                return True
    return False


@pytest.mark.xfail(strict=True, reason="open defect: a constant normal on the wgsl target")
@pytest.mark.parametrize("text", CONSTANT_NORMAL_CASES)
def test_a_constant_normal_matches_the_reference(text: str) -> None:
    check_material(text, _draw, "wgsl")


@settings(
    max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(text=materials())
def test_random_materials_match_the_reference(text: str) -> None:
    """Every node at every width (tests/strategies.py), -O and -O0: the final colour
    and the kept mask are the float64 reference's within the GLSL path's tolerance
    (materials with a constant normal aside: CONSTANT_NORMAL_CASES)."""
    assume(not _constant_normal(text))
    check_material(text, _draw, "wgsl")
