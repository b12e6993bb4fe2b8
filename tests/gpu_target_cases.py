"""The tests every one-file GPU target (wgsl, hlsl) passes, written once.

A target's module subclasses `TargetCases` with its `GpuTarget`: how it writes
a shader, checks its text and draws it (through wgpu on lavapipe); pytest
collects the subclass there, and each target's module runs in a process of its
own (Makefile). What the cases hold: every example's files match their goldens
(`pytest --update-golden` rewrites them) and its colours the float64
reference's within the GLSL path's tolerances (tests/test_reference.py), with
a check that the comparison has teeth; the real vs_main feeds what the
fragment harness feeds; the guarded nodes give their documented results at the
edges (tests/test_node_edges_gpu.py, length's in
tests/test_node_edges_reduction.py) and on the grid of special values
(tests/test_node_edges_property.py); the final colour is finite whatever the
inputs; constants are computed in f32 at run time; reserved words are renamed;
the rewrites lavapipe makes whatever the shader says are the documented ones;
random materials give valid shaders and, as a constant normal does, draw the
reference (numeric_chains); random chains give the reference's class of value.
What only one target has (its bindings, its syntax) stays in its module.
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from conftest import example_files
from fragment_harness import load_images, report_error
from hypothesis import HealthCheck, event, given, settings
from numeric_chains import (
    CONSTANT_NORMALS,
    chain_fragments,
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
    _close,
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
from test_numerics_gpu import CANCEL, CHAIN, EXTREME_LERPS, U, _fragments
from test_reference import MASK_BAND, TOLERANCE, random_fragments
from wgsl_fragment_harness import pack_uniforms

from matc import __version__
from matc.driver import CompileOptions, analyse, compile_source, focus_on, load
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, fields, shade
from matc.syntax.source import Source

ROOT = Path(__file__).resolve().parent.parent
COUNT = 1024  # fragments per example material

# (the target's size, each point's position, the draws: (first, count, uniform buffer)) -> RGBA
PointRenderer = Callable[[tuple[int, int], np.ndarray, list[tuple[int, int, bytes]]], np.ndarray]


@dataclass(frozen=True)
class GpuTarget:
    """What the shared cases need to know of a target."""

    name: str  # as --target spells it
    golden: Path  # its folder of golden files
    generate: Callable[..., Any]  # matc.backends.<target>.generate
    raw: Any  # the options that write an unlit colour raw (node previews)
    # the shader's fragment stage for each fragment: (RGBA, written), as run_wgsl_fragments
    draw: Callable[..., tuple[np.ndarray, np.ndarray]]
    problems: Callable[[str], list[str]]  # what the target's tools (and rules) refuse in a shader
    # the extra checks of a golden shader (the manifest is compared only)
    check_golden: Callable[[str], None]
    # the shader's manifest data, as `matc build` writes it into out_dir
    manifest: Callable[[Any, Any, str], dict[str, Any]]
    # the real vs_main and fs_main drawn: (shader, uniform values, vertex buffers, size) -> RGBA
    draw_stages: Callable[[Any, dict[str, Any], dict[int, np.ndarray], int], np.ndarray]
    # the shader's fs_main behind the harness's point-drawing vertex stage
    points: Callable[[Any], PointRenderer]
    extension: str  # the shader file's, with the dot
    fragment_start: str  # how fs_main's line starts in the text
    uniform: str  # how fs_main reads a param named {}
    reserved: tuple[str, ...]  # words the target reserves, as param names
    forbidden: frozenset[str]  # what no param may be named in the shader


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
EXAMPLE_IDS = [e[0] for e in EXAMPLES]


def example(label: str) -> tuple[str, Any, Source]:
    return next(e for e in EXAMPLES if e[0] == label)


def scene_of(build: Any) -> Scene:
    """The scene with the build's textures."""
    paths = {
        sampler.path: Path(disk)
        for sampler, disk in zip(build.shaders.interface.samplers, build.textures, strict=True)
    }
    return Scene(textures=load_images(paths))


def focus(target: GpuTarget, text: str, name: str, passes: PassOptions) -> tuple[Any, Any]:
    """The raw shader of the binding `name` of the material `text`, and its lean IR."""
    analysis = analyse(Source("m.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, name)
    assert focused is not None
    lean = optimise(focused, passes)
    return target.generate(lean, analysis.source, options=target.raw), lean


def value(target: GpuTarget, shader: Any, values: dict[str, Any]) -> np.ndarray:
    """The shader's raw output for the params `values`, at one fragment."""
    scene = Scene(params={k: tuple(np.atleast_1d(v)) for k, v in values.items()})
    gpu, _ = target.draw(shader, Fragments.make(1), scene)
    return np.asarray(gpu[0], dtype=np.float32)


def vertex_stage_values(shader: Any, mvp: np.ndarray) -> dict[str, Any]:
    """The uniforms of a draw of the real vs_main: the harness's scene, `mvp`."""
    return {
        "MVP": mvp,
        "ModelViewMatrix": np.eye(4),
        "NormalMatrix": np.eye(3),
        "LightColor": (1.0, 1.0, 1.0),
        "LightDiffuseIntensity": 1.0,
        "LightAmbientIntensity": 0.2,
        "LightDirStatic": VERTEX_STAGE_LIGHT,
        **{p.name: p.default for p in shader.interface.params},
    }


VERTEX_STAGE_LIGHT = (0.3, 0.4, 0.8)
QUAD = [(-1, -1, 0), (1, -1, 0), (-1, 1, 0), (-1, 1, 0), (1, -1, 0), (1, 1, 0)]
# a full-screen quad facing the eye: positions at location 0, normals at 1
QUAD_VERTICES = {
    0: np.array(QUAD, dtype=np.float32),
    1: np.array([(0, 0, 1)] * 6, dtype=np.float32),
}


def build_command(target: GpuTarget, *args: str, cwd: Path | None = None) -> str:
    """`matc build --target NAME ARGS`'s output; it must succeed."""
    command = [sys.executable, "-m", "matc", "build", "--target", target.name, *args]
    done = subprocess.run(command, capture_output=True, text=True, cwd=cwd)
    assert done.returncode == 0, done.stderr
    return done.stdout


def build_drawer(target: GpuTarget) -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """How numeric_chains.check_material draws a compiled material on the target."""

    def draw(build: Any, fragments: Fragments, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        shader = target.generate(build.material, Source("m.mat", ""))
        return target.draw(shader, fragments, scene)

    return draw


class Lanes:
    """A node compiled once with vec4 params (its preview shader, raw), one point per
    four cases, each point a draw with its own uniform buffer."""

    def __init__(self, target: GpuTarget, node: str) -> None:
        passes = PassOptions(narrow=False)
        self.shader, _ = focus(target, property_material(node), "v", passes)
        self.render = target.points(self.shader)
        self.params = "abcd"[: property_arity(node)]

    def __call__(self, cases: Sequence[Sequence[float]]) -> list[float]:
        chunks = [list(cases[i : i + 4]) for i in range(0, len(cases), 4)]
        params = []
        for chunk in chunks:
            padded = chunk + [(0.0,) * len(self.params)] * (4 - len(chunk))
            params.append(dict(zip(self.params, zip(*padded, strict=True), strict=True)))
        lanes = point_values(self.render, self.shader, params).reshape(-1)
        return [float(v) for v in lanes[: len(cases)]]


def point_values(
    render: PointRenderer, shader: Any, params: Sequence[dict[str, Any]]
) -> np.ndarray:
    """A raw shader's output (RGBA float32) for each set of params, one point and one
    draw each in one render pass: one pipeline for all of a node's cases."""
    names = {p.param: p.name for p in shader.interface.params}
    draws = []
    for index, values in enumerate(params):
        own = {names[p]: np.atleast_1d(v) for p, v in values.items() if p in names}
        draws.append((index, 1, pack_uniforms(shader, own)))
    width = min(len(params), 256)
    height = math.ceil(len(params) / width)
    pixel = np.arange(len(params))
    px, py = pixel % width, pixel // width
    position = np.stack([(px + 0.5) / width * 2 - 1, 1 - (py + 0.5) / height * 2], axis=-1)
    image: np.ndarray = render((width, height), position, draws)
    return image[py, px]


def unit_material(expression: str) -> str:
    return f"material M {{\n    out = {expression}\n    output {{ color = out }}\n}}\n"


def unlit_material(name: str, expression: str) -> str:
    return (
        f"material {name} {{\n    shading unlit\n    out = {expression}\n"
        "    output { color = out }\n}\n"
    )


class TargetCases:
    """The shared tests; a subclass names its target."""

    target: ClassVar[GpuTarget]

    @pytest.fixture(autouse=True)
    def _in_repo_root(self, monkeypatch: pytest.MonkeyPatch) -> None:
        monkeypatch.chdir(ROOT)

    def files(self, build: Any, source: Source) -> dict[str, str]:
        """The shader and its manifest as the goldens hold them."""
        shader = self.target.generate(build.material, source, __version__)
        name = build.material.ir.name
        data = self.target.manifest(build.manifest, shader, "examples/build")
        manifest = json.dumps(data, indent=2) + "\n"
        return {f"{name}{self.target.extension}": shader.text, f"{name}.json": manifest}

    @pytest.mark.parametrize(("label", "build", "source"), EXAMPLES, ids=EXAMPLE_IDS)
    def test_golden_and_valid(
        self, label: str, build: Any, source: Source, update_golden: bool
    ) -> None:
        for name, text in self.files(build, source).items():
            golden = self.target.golden / name
            if update_golden:
                golden.parent.mkdir(exist_ok=True)
                golden.write_text(text)
            assert golden.exists(), f"no golden {golden}: run pytest --update-golden"
            assert text == golden.read_text(), f"{name} differs from its golden file"
            if name.endswith(self.target.extension):
                assert self.target.problems(text) == []
                self.target.check_golden(text)

    @pytest.mark.parametrize(("label", "build", "source"), EXAMPLES, ids=EXAMPLE_IDS)
    def test_example_matches_reference(self, label: str, build: Any, source: Source) -> None:
        fragments = random_fragments(np.random.default_rng(sum(label.encode())), COUNT)
        scene = scene_of(build)
        gpu, written = self.target.draw(
            self.target.generate(build.material, source), fragments, scene
        )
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

    def test_harness_sees_a_wrong_reference(self) -> None:
        """The comparison has teeth: half a texel off, or a flipped view, fails."""
        _, build, source = example("basic.mat:Stone")
        fragments = random_fragments(np.random.default_rng(7), 512)
        scene = scene_of(build)
        gpu, _ = self.target.draw(self.target.generate(build.material, source), fragments, scene)
        for wrong in (
            Fragments(
                fragments.texcoord + 0.5 / 256,
                fragments.normal,
                fragments.light_dir,
                fragments.view_dir,
            ),
            Fragments(
                fragments.texcoord, fragments.normal, fragments.light_dir, -fragments.view_dir
            ),
        ):
            ref, _ = shade(build.material, wrong, scene)
            assert report_error(gpu, ref)["max_all"] > 20 * TOLERANCE

    def test_the_real_vertex_stage_draws_what_the_harness_feeds(self) -> None:
        """vs_main on a full-screen quad (identity matrices, normal +z) gives pixel
        centre p Normal = (0, 0, 1) and ViewDir = -p: the harness's inputs."""
        _, build, source = example("materials.mat:Gold")
        shader = self.target.generate(build.material, source)
        assert [n for n, _ in shader.interface.attributes][:2] == ["VertexPosition", "VertexNormal"]
        size = 16
        values = vertex_stage_values(shader, np.eye(4))
        image = self.target.draw_stages(shader, values, QUAD_VERTICES, size)
        centres = (np.arange(size) + 0.5) / size * 2.0 - 1.0
        x, y = np.meshgrid(centres, -centres)  # row 0 is the top
        count = size * size
        view = -np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(count, 3)
        fragments = Fragments.make(
            count,
            normal=np.tile([0.0, 0.0, 1.0], (count, 1)),
            view_dir=view,
            light_dir=np.tile(VERTEX_STAGE_LIGHT, (count, 1)),
        )
        ref, _ = shade(build.material, fragments, Scene())
        assert np.abs(image.reshape(count, 4) - ref).max() <= TOLERANCE

    # ---- the guarded nodes at their edges, and the final colour at extremes ----

    @pytest.mark.parametrize("node", sorted({case[0] for case in EDGES}))
    def test_edges(self, node: str) -> None:
        cases = [(args, want) for name, args, want in EDGES if name == node]
        tolerance = EDGE_TOLERANCE.get(node, 1e-6)
        passes = PassOptions(narrow=False)
        scalar, _ = focus(self.target, _node_material(node, "float"), "v", passes)
        vector, _ = focus(self.target, _node_material(node, "vec4"), "v", passes)
        four = []  # the vec4 shader's params: four cases a point, one in each lane
        for start in range(0, len(cases), 4):
            columns = list(zip(*[args for args, _ in cases[start : start + 4]], strict=True))
            four.append(
                {p: tuple(c) + (0.0,) * (4 - len(c)) for p, c in zip("abcd", columns, strict=False)}
            )
        lanes = point_values(self.target.points(vector), vector, four).reshape(-1)
        one = [dict(zip("abcd", args, strict=False)) for args, _ in cases]
        singles = point_values(self.target.points(scalar), scalar, one)[:, 0]
        for case, (args, want) in enumerate(cases):
            for got in (float(lanes[case]), float(singles[case]), apply_reference(node, args)):
                assert _close(got, want, tolerance), f"{node}{args}: got {got}, want {want}"

    @pytest.mark.parametrize("node", sorted(REDUCTION_EDGES))
    def test_reduction_edges(self, node: str) -> None:
        """tests/test_node_edges_reduction.py's length and distance edges, four lanes a draw."""

        def run(node: str, type_name: str, cases: Sequence[Lane]) -> list[float]:
            passes = PassOptions(narrow=False)
            shader, _ = focus(self.target, lanes_material(node, type_name), "v", passes)
            lanes = value(self.target, shader, lane_params(node, cases))
            return [float(v) for v in lanes[: len(cases)]]

        check_reduction_edges(node, run)

    @pytest.mark.parametrize("node", sorted(VECTOR_EDGES))
    def test_vector_edges(self, node: str) -> None:
        """tests/test_node_edges_vector.py's edges, every component of each case."""

        def run(text: str, params: dict[str, tuple[float, ...]]) -> list[float]:
            shader, _ = focus(self.target, text, "v", PassOptions(narrow=False))
            return [float(v) for v in value(self.target, shader, params)]

        check_vector_edges(node, run)

    @pytest.mark.parametrize("text", CONSTANT_NORMALS.values(), ids=CONSTANT_NORMALS)
    def test_a_constant_normal_matches_the_reference(self, text: str) -> None:
        check_material(text, build_drawer(self.target), self.target.name)

    @settings(
        max_examples=30,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(text=materials())
    def test_random_materials_match_the_reference(self, text: str) -> None:
        """Every node at every width (tests/strategies.py), -O and -O0: the final colour
        and the kept mask are the float64 reference's within the GLSL path's tolerance,
        constant normals included (CONSTANT_NORMALS)."""
        event("a constant normal" if constant_normal(text) else "no constant normal")
        check_material(text, build_drawer(self.target), self.target.name)

    @pytest.mark.parametrize("uniforms", EXTREMES, ids=lambda u: ",".join(u))
    def test_final_colour_is_always_finite(self, uniforms: dict[str, Any]) -> None:
        analysis = analyse(Source("extreme.mat", LIT))
        typed = analysis.typed[0]
        assert typed is not None and not analysis.has_errors
        shader = self.target.generate(optimise(typed), analysis.source)
        light = uniforms.get("LightDirStatic", (0.0, 0.0, 1.0))
        fragments = Fragments.make(4, light_dir=np.tile(light, (4, 1)))
        params = {k: v for k, v in uniforms.items() if not k.startswith("Light")}
        scene = Scene(
            light_color=uniforms.get("LightColor", (1.0, 1.0, 1.0)),
            diffuse_intensity=uniforms.get("LightDiffuseIntensity", 1.0),
            params={k: tuple(np.atleast_1d(v)) for k, v in params.items()},
        )
        gpu, _ = self.target.draw(shader, fragments, scene)
        assert np.isfinite(gpu).all() and (gpu >= 0.0).all() and (gpu <= 1.0).all()

    # ---- what the target's compilers would fold or refuse; reserved words ----

    @pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
    @pytest.mark.parametrize(
        ("expression", "want"),
        [
            # unfolded (not finite): naga would refuse 3e38 * 10.0, glslang fold it
            ("3e38 * 10", math.inf),
            ("-(3e38 * 10)", -math.inf),
            ("0.1 + 0.2", float(np.float32(np.float32(0.1) + np.float32(0.2)))),  # in f32
            ("min(3e38 * 10, 1)", 1.0),
        ],
    )
    def test_constant_expressions_are_computed_in_f32_at_run_time(
        self, expression: str, want: float, optimised: bool
    ) -> None:
        passes = PassOptions(optimise=optimised, narrow=False)
        shader, lean = focus(self.target, unit_material(expression), "out", passes)
        gpu, _ = self.target.draw(shader, Fragments.make(1))
        reference = float(fields(lean, Fragments.make(1))["color"][0, 0])
        assert float(gpu[0, 0]) == want and float(np.float32(reference)) == want
        assert "matc_runtime" in shader.text or optimised  # -O folds what stays finite

    def test_reserved_words_are_renamed(self) -> None:
        names = self.target.reserved
        params = "\n".join(f"    param {n}: float = 0.25" for n in names)
        total = " + ".join(names)
        text = f"material M {{\n{params}\n    sum = {total}\n    output {{ color = sum }}\n}}\n"
        compilation = compile_source(Source("m.mat", text), CompileOptions(optimise=False))
        assert compilation.ok, compilation.diagnostics
        shader = self.target.generate(compilation.builds[0].material, Source("m.mat", text))
        assert self.target.problems(shader.text) == []
        assert not {p.name for p in shader.interface.params} & self.target.forbidden
        gpu, _ = self.target.draw(shader, Fragments.make(1))
        assert gpu[0, 0] == 1.0  # 9 x 0.25, clamped

    # ---- exact arithmetic: what holds, and what lavapipe rewrites whatever the shader says ----

    @pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
    @pytest.mark.parametrize("case", EXTREME_LERPS, ids=lambda c: f"lerp{c[:3]}")
    def test_extreme_lerps_agree_at_both_optimisation_levels(
        self, case: tuple[float, ...], optimised: bool
    ) -> None:
        """Folded (-O) or computed by the GPU (-O0), lerp's overflowing terms give
        the value in range (tests/test_numerics_gpu.py's cases)."""
        x, y, t, want = case
        text = unlit_material("Lerp", f"lerp({x!r}, {y!r}, {t!r}) / 3e38 / 2")
        expected = float(np.clip(want / 6e38, 0.0, 1.0))
        compilation = compile_source(Source("m.mat", text), CompileOptions(optimise=optimised))
        shader = self.target.generate(compilation.builds[0].material, Source("m.mat", text))
        gpu, _ = self.target.draw(shader, _fragments())
        assert np.allclose(gpu[:, 0], expected, rtol=1e-6), gpu[:, 0]

    def _raw_all(self, text: str) -> tuple[np.ndarray, np.ndarray]:
        shader, lean = focus(self.target, text, "out", PassOptions(narrow=False))
        gpu, _ = self.target.draw(shader, _fragments())
        return gpu.astype(np.float64), fields(lean, _fragments())["color"]

    def test_lavapipe_rewrites_what_the_shader_does_not_ask_for(self) -> None:
        """WGSL has no `precise`, naga drops SPIR-V's NoContraction, and the HLSL
        reaches lavapipe through glslang and naga, so lavapipe's optimiser
        reassociates and folds as Mesa's GL does without `precise`
        (docs/language.md, "The wgsl target", "The hlsl target"): a chain of
        products by a constant becomes one product by +inf, inf - inf becomes
        0. This test pins those rewrites as the docs list them; where a value
        is finite in the reference and the chain is short, the path is exact."""
        chain, chain_ref = self._raw_all(CHAIN)
        finite = np.isfinite(chain_ref[:, 0])
        assert finite[U <= 0.5].all()
        assert np.isinf(chain[1:, 0]).all()  # folded into u * 1.5636^200 = +inf
        cancel, cancel_ref = self._raw_all(CANCEL)
        assert np.isnan(cancel_ref[-1]).all()
        assert (cancel[-1, 1:3] == 0.0).all()  # inf - inf: 0, not NaN
        got, want = self._raw_all(unlit_material("Short", "texcoord().x * 1.5 * 1.5"))
        assert np.allclose(got[:, 0], want[:, 0], rtol=2 * 2.0**-24, atol=0.0)

    def test_print_writes_the_shader(self, tmp_path: Path) -> None:
        example_path = str(ROOT / "examples" / "materials.mat")
        out = build_command(self.target, "--print", example_path, cwd=tmp_path)
        assert out.count(f"\n{self.target.fragment_start}") == 3 and not any(tmp_path.iterdir())

    @pytest.mark.parametrize("optimised", [True, False], ids=["-O", "-O0"])
    def test_dot_of_vectors_and_of_floats(self, optimised: bool) -> None:
        """WGSL's dot takes vectors only: of two floats the shader writes their product."""
        text = (
            "material D {\n    shading unlit\n    param a: vec3 = vec3(1, 2, 3)\n"
            "    param s: float = 2\n    u = texcoord().x\n"
            "    out = vec3(dot(a, vec3(u, 1, 0.5)), dot(s, u), dot(2, 3))\n"
            "    output { color = out }\n}\n"
        )
        passes = PassOptions(optimise=optimised, narrow=False)
        shader, lean = focus(self.target, text, "out", passes)
        uniform = self.target.uniform
        assert f"dot({uniform.format('a')}, " in shader.text
        assert f"{uniform.format('s')} * u" in shader.text
        gpu, _ = self.target.draw(shader, _fragments())
        want = fields(lean, _fragments())["color"]
        assert np.allclose(gpu[:, :3], want, rtol=4 * 2.0**-24, atol=0.0)

    @settings(
        max_examples=60,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    @given(text=materials())
    def test_random_materials_are_valid(self, text: str) -> None:
        """Every node at every width, folded or not (-O0 leaves operations on
        constants alone, which the target's compiler would fold): the target's
        tools accept both entry points."""
        for optimised in (True, False):
            compilation = compile_source(
                Source("m.mat", text), CompileOptions(optimise=optimised, check_files=False)
            )
            assert compilation.ok, compilation.diagnostics
            for build in compilation.builds:
                shader = self.target.generate(build.material, Source("m.mat", text))
                assert self.target.problems(shader.text) == [], shader.text

    # ---- the numerical property tests (tests/test_node_edges_property.py) ----

    @pytest.mark.parametrize("node", PURE)
    def test_node_on_the_grid_of_specials(self, node: str) -> None:
        """Every combination of the special values, with test_node_edges_property's verdict
        (its tolerances, flushed subnormals, overflow)."""
        arity = property_arity(node)
        specials = grid_specials(node)
        cases = [as_float32(c) for c in itertools.product(specials, repeat=arity)]
        problems = failures(node, cases, Lanes(self.target, node)(cases))
        assert not problems, f"{len(problems)} of {len(cases)} cases of {node}:\n" + "\n".join(
            problems[:10]
        )

    # ---- random chains of + - * and lerp over overflowing and cancelling values ----

    def _chain(self, text: str, optimised: bool) -> tuple[np.ndarray, np.ndarray]:
        """The binding `out` per fragment of the u ramp: GPU float32, reference float64."""
        passes = PassOptions(optimise=optimised, narrow=False)
        shader, lean = focus(self.target, text, "out", passes)
        gpu, _ = self.target.draw(shader, chain_fragments())
        return gpu[:, 0].astype(np.float64), fields(lean, chain_fragments())["color"][:, 0]

    @settings(max_examples=20, deadline=None, derandomize=True)
    @given(text=chains(literals=False))
    def test_random_chains(self, text: str) -> None:
        """tests/test_numerics_gpu.py's property on the target, params for the
        constants (lavapipe folds literals): the class of the value (NaN, the
        infinity, finite) is the reference's at -O and -O0, except the listed
        rules (x - x is 0 on lavapipe, and so is a product by it;
        docs/language.md), where only the reference's NaN may be lost."""
        listed = check_chain_but_listed(self._chain, text, self.target.name)
        event("a NaN the listed rules may lose (x - x, x * 0)" if listed else "compared strictly")
