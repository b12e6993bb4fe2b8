"""pbr's output stage (`shading pbr(aces | neutral, srgb)`): the float64 curves
(matc.reference.colour) against their published definitions, the syntax and
its diagnostics, the manifest, and GL (moderngl, llvmpipe) against the
reference at ordinary values and the edges: 0, 1, HDR 1e6, infinite,
negative and NaN inputs. tests/test_pbr_output_wgpu.py draws the same cases
on WGSL, HLSL and vulkan (in a process of its own, as the Makefile's WGPU_TESTS).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from fragment_harness import report_error, run_fragments
from hypothesis import given, settings
from hypothesis import strategies as st
from test_pbr_gpu import TOLERANCE, check, random_fragments

from matc.driver import CompileOptions, MaterialBuild, analyse, compile_source
from matc.ir import TypedMaterial
from matc.ir.shading import ENCODINGS, TONEMAPS, OutputStage
from matc.reference import Fragments, Scene, colour, shade
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

INF, NAN = math.inf, math.nan
# every combination of a tone map (or none) and an encoding (or linear), but none at all
OPTIONS = [
    ", ".join(o for o in (t, e) if o)
    for t in (None, *TONEMAPS)
    for e in (None, *ENCODINGS)
    if t or e
]


# ---- the curves in float64 ----


def grey(value: float) -> np.ndarray:
    return np.full((1, 3), value)


def test_the_option_tables_agree() -> None:
    assert set(colour.TONEMAPS) == set(TONEMAPS)
    assert set(colour.ENCODINGS) == set(ENCODINGS)


def test_srgb_is_the_exact_piecewise_curve() -> None:
    """IEC 61966-2-1's values: 0 -> 0, 1 -> 1, 0.5 -> 0.735357, linear below
    0.0031308 (12.92 x), continuous at it within 1e-7; its inverse undoes it."""
    x = np.array([[0.0, 1.0, 0.5], [0.001, 0.0031308, 0.2]])
    out = colour.encode_srgb(x)
    assert out[0, 0] == 0.0 and out[0, 1] == pytest.approx(1.0, abs=1e-15)
    assert out[0, 2] == pytest.approx(0.7353569830524495, abs=1e-12)
    assert out[1, 0] == pytest.approx(0.01292, abs=1e-15)
    above = 1.055 * 0.0031308 ** (1 / 2.4) - 0.055
    assert abs(out[1, 1] - above) < 1e-7
    decoded = np.where(out <= 0.04045, out / 12.92, ((out + 0.055) / 1.055) ** 2.4)
    assert np.allclose(decoded, x, atol=1e-12)


def test_aces_is_hills_fit() -> None:
    """Greys stay grey (each matrix's rows sum to 1 within 1e-5), 0 is black,
    the curve rises and stays below 1; 1e6 is white."""
    for matrix in (colour.ACES_INPUT, colour.ACES_OUTPUT):
        assert np.allclose(np.sum(matrix, axis=1), 1.0, atol=1e-5)
    values = [colour.aces(grey(v))[0] for v in (0.0, 0.18, 1.0, 4.0, 16.0, 1e6)]
    assert values[0].max() == 0.0
    means = [v.mean() for v in values]
    assert all(a < b for a, b in zip(means, means[1:-1], strict=False))
    # grey 1 through the curve alone: (1.0245786 - 0.000090537) / (0.983729 + 0.432951 + 0.238081)
    assert np.ptp(values[2]) < 1e-4 and means[2] == pytest.approx(0.619113, abs=1e-5)
    assert values[-1] == pytest.approx(1.0)


def test_neutral_is_the_published_formula() -> None:
    """Below the start of compression a colour loses only the offset (0.04, or
    x - 6.25 x^2 in the darks); a peak of 1e6 maps to 1 (within 1e-6)."""
    mid = np.array([[0.3, 0.5, 0.7]])
    assert np.allclose(colour.neutral(mid), mid - 0.04)
    dark = np.array([[0.02, 0.3, 0.5]])
    assert np.allclose(colour.neutral(dark), dark - (0.02 - 6.25 * 0.02**2))
    assert colour.neutral(grey(0.0)).max() == 0.0
    bright = colour.neutral(np.array([[1e6, 2.0, 0.5]]))
    assert bright.max() == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("options", OPTIONS)
def test_the_stage_is_finite_and_in_range_whatever_comes_in(options: str) -> None:
    """NaN counts as 0, negatives as 0, anything above 65504 (inf too) as 65504."""
    names = options.split(", ")
    tonemap = next((n for n in names if n in TONEMAPS), None)
    encoding = next((n for n in names if n in ENCODINGS), None)
    rgb = np.array([[NAN, -1.0, -1e30], [INF, 1e6, 65504.0], [-INF, 0.0, 1e-30]])
    out = colour.output_stage(rgb, tonemap, encoding)
    assert np.isfinite(out).all() and (out >= 0).all() and (out <= 1).all()
    clean = colour.output_stage(np.array([[0.0, 0.0, 0.0], [65504.0] * 3]), tonemap, encoding)
    assert np.array_equal(out[0], clean[0, [0, 0, 0]])  # NaN and negatives: 0
    assert np.array_equal(out[1], clean[1])  # inf and 1e6 (and above): the top


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=32)


@settings(max_examples=200, deadline=None)
@given(
    rgb=st.lists(ANY_FLOAT, min_size=3, max_size=3),
    options=st.sampled_from(OPTIONS),
)
def test_the_stage_is_finite_for_any_32_bit_colour(rgb: list[float], options: str) -> None:
    names = options.split(", ")
    tonemap = next((n for n in names if n in TONEMAPS), None)
    encoding = next((n for n in names if n in ENCODINGS), None)
    out = colour.output_stage(np.array([rgb]), tonemap, encoding)
    assert np.isfinite(out).all() and (out >= 0).all() and (out <= 1).all()


@pytest.mark.parametrize("tonemap", sorted(TONEMAPS))
def test_each_tone_map_brightens_a_grey_monotonically(tonemap: str) -> None:
    greys = np.repeat(np.geomspace(1e-4, 1e5, 400)[:, None], 3, axis=1)
    out = colour.output_stage(greys, tonemap, None)[:, 1]
    assert (np.diff(out) >= 0).all() and out[-1] == pytest.approx(1.0, abs=1e-5)


def test_no_options_leaves_the_colour_as_stored() -> None:
    rgb = np.array([[2.0, -1.0, NAN]])
    assert colour.output_stage(rgb, None, None) is rgb


# ---- the syntax ----


def errors(text: str) -> list[tuple[str, str]]:
    analysis = analyse(Source("m.mat", text))
    return [(d.code, d.message) for d in analysis.diagnostics if d.is_error]


def test_options_are_checked() -> None:
    assert errors("material M { shading pbr(aces, srgb) }") == []
    assert errors("material M { shading pbr() }") == []
    assert errors("material M { shading blinn_phong(aces) }") == [
        ("E019", "shading blinn_phong takes no options: it writes its colour as stored")
    ]
    assert errors("material M { shading pbr(acs) }") == [("E019", "unknown output option 'acs'")]
    assert errors("material M { shading pbr(aces, neutral, srgb, srgb) }") == [
        ("E019", "a second tone map: 'neutral' after 'aces'"),
        ("E019", "a second encoding: 'srgb' after 'srgb'"),
    ]


def test_fmt_keeps_the_options() -> None:
    text = "material M {\n    shading pbr(neutral, srgb)\n}\n"
    messy = "material M { shading pbr( neutral ,srgb ) }"
    assert format_file(parse(Source("m.mat", messy)).tree, messy) == text


def test_the_manifest_reports_the_stage() -> None:
    text = "material M { shading pbr(aces, srgb) }"
    build = compile_source(Source("m.mat", text)).builds[0]
    entry = build.manifest.data(".")["pbr"]
    assert entry["tonemap"] == "aces" and entry["encoding"] == "srgb"
    assert "must not" in entry["output"]
    plain = compile_source(Source("m.mat", "material M { shading pbr }")).builds[0]
    assert "tonemap" not in plain.manifest.data(".")["pbr"]


# ---- GL against the reference ----

STAGE = """
material Stage {{
    shading pbr({options})
    param base: vec3 = vec3(0.8, 0.5, 0.2)
    param glow: vec3 = vec3(0)
    param spread: float = 4
    output {{
        base_color = base
        metallic = 0
        roughness = 0.5
        emissive = glow + spread * vec3(texcoord(), 1 - texcoord().x)
    }}
}}
"""
# label -> the params: the stage's input is the lit colour plus the emission
CASES: dict[str, dict[str, tuple[float, ...]]] = {
    "HDR 0..4": {},
    "darks 0..0.1": {"spread": (0.1,), "base": (0.05, 0.02, 0.01)},
    "zero": {"spread": (0.0,), "base": (0.0, 0.0, 0.0)},
    "one": {"spread": (0.0,), "base": (0.0, 0.0, 0.0), "glow": (1.0, 1.0, 1.0)},
    "1e6": {"spread": (0.0,), "glow": (1e6, 1e6, 1e6)},
    "infinite": {"spread": (0.0,), "glow": (INF, 1.0, 0.0)},
    "negative and NaN": {"spread": (-1.0,), "glow": (-1.0, NAN, -1e30)},
}


def stage_build(options: str, target: str = "glsl400") -> MaterialBuild:
    source = Source("stage.mat", STAGE.format(options=options))
    compiled = compile_source(source, CompileOptions(target=target, check_files=False))
    assert compiled.ok, compiled.diagnostics
    return compiled.builds[0]


def stage_fragments(label: str) -> Fragments:
    return random_fragments(np.random.default_rng(len(label)), 512)


@pytest.mark.parametrize("label", CASES)
@pytest.mark.parametrize("options", OPTIONS)
def test_gl_draws_the_reference(options: str, label: str, gl: Any) -> None:
    scene = Scene(params=CASES[label])
    check(gl, stage_build(options), stage_fragments(label), scene, [], f"{options}: {label}")


def test_the_comparison_has_teeth(gl: Any) -> None:
    """The reference of another option (or none) is far outside the tolerance."""
    build = stage_build("aces, srgb")
    fragments = stage_fragments("HDR 0..4")
    gpu, _ = run_fragments(gl, build.shaders, fragments, Scene())
    for other in (OutputStage("neutral", "srgb"), OutputStage("aces"), OutputStage()):
        material = TypedMaterial(replace(build.material.ir, output_stage=other))
        ref, _ = shade(material, fragments, Scene())
        assert report_error(gpu, ref)["max_all"] > 5 * TOLERANCE, other


def test_a_broken_option_list_is_a_syntax_error() -> None:
    """E001 with what was expected (a name, or the closing parenthesis), no traceback."""
    codes = [code for code, _ in errors("material M { shading pbr(1) }")]
    assert codes == ["E001"]
    assert errors("material M { shading pbr(aces,) }")[0][0] == "E001"
