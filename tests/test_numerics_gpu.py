"""Chains of nodes on the GPU against the float64 reference: the driver must
compute the arithmetic the language defines, not a rewrite of it.

Single nodes cannot show what a driver's optimiser does across nodes: Mesa
reassociates `v * c * c ...` into `v * c^200` (+inf), turns `s * s - s * s`
into 0 where it is NaN and `x - x` into 0 where x is inf. The shaders ask for
exact arithmetic (`precise` in GLSL 4.00, an `invariant` output in GLSL ES
3.00: glsl.Target); these tests hold both dialects to it on Mesa llvmpipe,
through the fragment harness, with the raw value of a binding (no final clamp)
read back in float32.
"""

from __future__ import annotations

from typing import Any

import numeric_chains
import numpy as np
import pytest
from fragment_harness import run_fragments
from hypothesis import given, settings
from numeric_chains import LEVELS, chain_fragments, chains, same_class
from shader_tools import glslang_errors, link

from matc.backends.glsl import TARGETS, GlslOptions, generate
from matc.backends.manifest import param_uniforms
from matc.backends.names import MAX_NAME_LENGTH
from matc.driver import CompileOptions, analyse, compile_source, focus_on
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, fields, shade
from matc.syntax.source import Source

U = numeric_chains.U  # texcoord().x per fragment (the targets' tests draw it too)
DIALECTS = sorted(t for t in TARGETS if not TARGETS[t].explicit_layout)  # GL's (vulkan: its own)


def _fragments(u: np.ndarray = U) -> Fragments:
    return chain_fragments(u)


def raw_binding(
    gl: Any, text: str, target: str, optimised: bool = True, binding: str = "out"
) -> tuple[np.ndarray, np.ndarray]:
    """The binding's value per fragment: GPU float32 and reference float64."""
    analysis = analyse(Source("chain.mat", text))
    assert not analysis.has_errors, analysis.diagnostics
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, binding)
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=optimised, narrow=False))
    shaders = generate(lean, analysis.source, options=GlslOptions(raw_output=True, target=target))
    fragments = _fragments()
    gpu, _ = run_fragments(gl, shaders, fragments)
    return gpu[:, 0].astype(np.float64), fields(lean, fragments)["color"][:, 0]


def shaded(gl: Any, text: str, target: str, optimised: bool) -> tuple[Any, Any, Any, Any]:
    """A whole material's colour and kept mask: GPU, then reference."""
    compilation = compile_source(
        Source("m.mat", text), CompileOptions(optimise=optimised, target=target)
    )
    assert compilation.ok, compilation.diagnostics
    build = compilation.builds[0]
    fragments = _fragments()
    gpu, kept = run_fragments(gl, build.shaders, fragments)
    ref, ref_kept = shade(build.material, fragments)
    return gpu, kept, ref, ref_kept


# ---- the three rewrites the issue found ----

CHAIN = (
    "material Chain {\n    shading unlit\n    v0 = texcoord().x\n"
    + "".join(f"    v{i + 1} = v{i} * 1.5636\n" for i in range(200))
    + "    out = v200\n    output { color = out }\n}\n"
)


@pytest.mark.parametrize("target", DIALECTS)
def test_a_chain_of_products_is_not_reassociated(target: str, gl: Any) -> None:
    """1.5636^200 is past the float range, the chain is not (for u <= 0.507):
    reassociated into one product by the constant, it was +inf everywhere."""
    gpu, ref = raw_binding(gl, CHAIN, target)
    assert np.isfinite(ref[U <= 0.5]).all() and np.isinf(ref[U > 0.51]).all()
    assert (same_class(gpu, ref)).all(), f"GPU {gpu}, reference {ref}"
    finite = np.isfinite(ref)
    # 200 roundings of 2^-24 each, at most
    assert np.allclose(gpu[finite], ref[finite], rtol=200 * 2.0**-24, atol=0.0)


CANCEL = """material Cancel {
    shading unlit
    s = texcoord().x * 3e38
    zero = texcoord().y
    twice = s * 2
    out = vec3(twice * zero, twice - twice, s * s - s * s)
    output { color = out }
}
"""


@pytest.mark.parametrize("target", DIALECTS)
def test_cancelling_overflow_stays_nan(target: str, gl: Any) -> None:
    """inf * 0, inf - inf and inf - inf again: NaN (Mesa made them 0)."""
    gpu, ref = _components(gl, target)
    assert np.isnan(ref[-1]).all(), ref[-1]  # u = 1: s * 2 and s * s overflow
    assert same_class(gpu, ref).all(), f"GPU {gpu}, reference {ref}"


def _components(gl: Any, target: str) -> tuple[np.ndarray, np.ndarray]:
    analysis = analyse(Source("c.mat", CANCEL))
    typed = analysis.typed[0]
    assert typed is not None
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(narrow=False))
    shaders = generate(lean, analysis.source, options=GlslOptions(raw_output=True, target=target))
    gpu, _ = run_fragments(gl, shaders, _fragments())
    return gpu[:, :3].astype(np.float64), fields(lean, _fragments())["color"]


MASKED = """material Masked {
    shading unlit
    blend masked(0.5)
    param scale: float = 3e38
    param thousand: float = 1000
    big = texcoord().x * scale * thousand
    output { color = vec3(1) alpha = big - big }
}
"""


@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("target", DIALECTS)
def test_masked_alpha_inf_minus_inf_is_kept(target: str, level: str, gl: Any) -> None:
    """alpha = inf - inf is NaN, not below the cutoff: kept (Mesa made it 0 and
    discarded every fragment)."""
    _, kept, _, ref_kept = shaded(gl, MASKED, target, LEVELS[level])
    assert ref_kept[1:].all() and not ref_kept[0]  # u = 0: 0 - 0 is below the cutoff
    assert (kept == ref_kept).all(), f"GPU kept {kept}, reference {ref_kept}"


# ---- random chains: overflowing and cancelling values ----
# The strategy is tests/numeric_chains.py's, shared with the wgpu targets' tests.


def check_chain(gl: Any, text: str, target: str) -> None:
    def raw(text: str, optimised: bool) -> tuple[np.ndarray, np.ndarray]:
        return raw_binding(gl, text, target, optimised)

    numeric_chains.check_chain(raw, text, target)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(text=chains(literals=True))
def test_random_chains_glsl400(text: str, gl: Any) -> None:
    check_chain(gl, text, "glsl400")


@settings(max_examples=20, deadline=None, derandomize=True)
@given(text=chains(literals=False))
def test_random_chains_glsl300es(text: str, gl: Any) -> None:
    check_chain(gl, text, "glsl300es")


def test_the_listed_rule_matches_few_chains() -> None:
    """How many of the wgpu targets' chains (params only) the listed rules
    (x - x is 0 on lavapipe, and so is a product by it) take out of the strict
    comparison: some, so the relaxed check is exercised, and at most two in
    five (a quarter to a third is usual), so the property still compares most
    chains strictly. Reference only: no GPU."""
    drawn: list[bool] = []

    @settings(max_examples=100, deadline=None, derandomize=True, database=None)
    @given(text=chains(literals=False))
    def draw(text: str) -> None:
        drawn.append(numeric_chains.lavapipe_loses_a_nan(text))

    draw()
    assert len(drawn) == 100
    assert 0 < sum(drawn) <= 40, f"{sum(drawn)} of {len(drawn)} chains match the listed rule"


# Found by the wgpu targets' property (tests/numeric_chains.py, 400 draws): t = inf,
# x = 0 (a param) and y = u, so a = 0 * -inf = NaN and b = inf. `huge` was once
# max(|a|, |b|) > limit, NaN in numpy and inf in Mesa (GLSL leaves max with a NaN
# operand undefined); it is now |a| > limit or |b| > limit, per component, on every
# target and in the reference: true here, so the value is the fallback's.
NAN_TERM_LERP = """material Random {
    shading unlit
    param p0: float = 1e+30
    param p1: float = 0.0
    param p2: float = 1e+30
    u = texcoord().x
    v0 = lerp(u, p2, p0)
    v1 = lerp(p1, u, v0)
    out = v1
    output { color = out }
}
"""


@pytest.mark.parametrize("target", DIALECTS)
def test_a_lerp_with_a_nan_term_agrees(target: str, gl: Any) -> None:
    check_chain(gl, NAN_TERM_LERP, target)


# ---- lerp: a result in range is not lost to an overflowing term ----

# (x, y, t, the result): each has a term beyond the float range
EXTREME_LERPS = [
    (3e38, 2e38, 2.0, 1e38),  # y * t = 4e38
    (-3e38, -2e38, 2.0, -1e38),
    (2e38, 3e38, -1.0, 1e38),  # x * (1 - t) = 4e38
    (1e30, 1e30, 1e30, 1e30),  # terms of 1e60 either way: x + t * (y - x)
    (3e38, 3.4e38, 3.0, 3.4028235e38 * 2.0),  # beyond the range: +inf
]


@pytest.mark.parametrize("target", DIALECTS)
@pytest.mark.parametrize("case", EXTREME_LERPS, ids=lambda c: f"lerp{c[:3]}")
def test_extreme_lerps_agree_at_both_optimisation_levels(
    case: tuple[float, ...], target: str, gl: Any
) -> None:
    """Folded (-O: the reference evaluator) or computed by the GPU (-O0), the
    same value; the colour is the result / 6e38, in [0, 1] where it is in range."""
    x, y, t, want = case
    text = (
        "material Lerp {\n    shading unlit\n"
        f"    out = lerp({x!r}, {y!r}, {t!r}) / 3e38 / 2\n"
        "    output { color = out }\n}\n"
    )
    expected = float(np.clip(want / 6e38, 0.0, 1.0))  # +inf: 1
    for level, optimised in LEVELS.items():
        gpu, _, ref, _ = shaded(gl, text, target, optimised)
        assert np.allclose(ref[:, 0], expected, rtol=1e-6), f"{level}: reference {ref[0]}"
        assert np.allclose(gpu[:, 0], expected, rtol=1e-6), f"{level}: GPU {gpu[0]}"


# ---- a normal-map texel filtered to (0.5, 0.5, 0.5) ----

BUMPY = """material Bumpy {
    n = texture("checker.png")
    output { color = #808080 normal = n.rgb }
}
"""


def _checker() -> np.ndarray:
    """8 x 8 texels of 127 and 128 (every channel): bilinear filtering between
    them reads 0.5 (up to float32 rounding) half-way, a zero normal."""
    i, j = np.meshgrid(np.arange(8), np.arange(8))
    grey = np.where((i + j) % 2 == 0, 127, 128).astype(np.uint8)
    return np.dstack([grey, grey, grey, np.full_like(grey, 255)])


@pytest.mark.parametrize("target", DIALECTS)
def test_a_normal_map_filtered_to_zero_gives_the_mesh_normal(target: str, gl: Any) -> None:
    """The unpacked texel is rounding noise there: within half an 8-bit step
    of zero, the normal is (0, 0, 1) on both sides (it was 224 steps apart)."""
    options = CompileOptions(target=target, check_files=False)  # the image is in memory
    build = compile_source(Source("b.mat", BUMPY), options).builds[0]
    rng = np.random.default_rng(7)
    count = 512
    uv = rng.uniform(0.0, 1.0, (count, 2))
    uv[: count // 2] = (np.floor(uv[: count // 2] * 8.0) + 1.0) / 8.0  # texel corners: (0.5,)*3
    light = np.array([0.0, 0.6, 0.8], dtype=np.float32).astype(np.float64)
    fragments = Fragments.make(count, texcoord=uv.astype(np.float32), light_dir=light)
    scene = Scene(textures={"checker.png": _checker()})
    gpu, _ = run_fragments(gl, build.shaders, fragments, scene)
    ref, _ = shade(build.material, fragments, scene)
    flat = 0.2 * (128 / 255) + 0.8 * (128 / 255)  # ambient + n . l = 0.8 for n = (0, 0, 1)
    assert np.allclose(ref[: count // 2, 0], flat, atol=1e-6)
    error = np.abs(gpu.astype(np.float64) - ref).max()
    assert error <= 2e-3, f"{error * 255:.1f} 8-bit steps apart"


# ---- names past glslang's limit ----

LONG = "a" * 1100
LONG_TWIN = "a" * 1099 + "b"  # the same beginning: the hash keeps them apart


@pytest.mark.parametrize("target", DIALECTS)
def test_names_past_glslangs_limit_are_shortened(target: str, glslang: str, gl: Any) -> None:
    """glslang rejects a name over 1,024 characters ("name too long"): the
    shader's names are cut to MAX_NAME_LENGTH with a hash, stay unique, and the
    manifest maps each param's .mat name to the uniform the shader declares."""
    text = (
        f"material Long {{\n    shading unlit\n"
        f"    param {LONG}: float = 0.25\n    param {LONG_TWIN}: float = 0.5\n"
        f"    {LONG}_sum = {LONG} + {LONG_TWIN} + texcoord().x\n"
        f"    output {{ color = vec3({LONG}_sum) }}\n}}\n"
    )
    compilation = compile_source(Source("long.mat", text), CompileOptions(target=target))
    assert compilation.ok, compilation.diagnostics
    shaders = compilation.builds[0].shaders
    assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""
    uniforms = param_uniforms(shaders.interface)
    assert [u["param"] for u in uniforms] == [LONG, LONG_TWIN]
    names = [str(u["name"]) for u in uniforms]
    assert len(set(names)) == 2 and all(len(n) <= MAX_NAME_LENGTH for n in names)
    assert all(n.startswith("a" * 100) for n in names)
    assert names[0] in link(gl, shaders.vertex, shaders.fragment)
    gpu, _ = run_fragments(gl, shaders, _fragments())
    assert np.allclose(gpu[:, 0], np.clip(0.75 + U, 0.0, 1.0), atol=1e-6)
