"""`shading pbr` in the language and in the float64 reference (matc.reference.pbr).

The model's table (fields, glTF defaults, clamps), its diagnostics, the BRDF's
properties (hypothesis: reciprocity of the lobe, energy <= 1, GGX
normalisation, Fresnel -> 1 at grazing), the white furnace against the Monte
Carlo integrator (matc.reference.furnace), the DFG table against the code that
makes it, and the edges (roughness 0, grazing and back-facing views and
lights, bad normals, fields out of range, NaN and infinities): the shaded
colour is always finite. The GPU's agreement is tests/test_pbr_gpu.py's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from matc.driver import CompileOptions, compile_source
from matc.ir.shading import SHADING_MODELS
from matc.reference import Fragments, Scene, furnace, pbr, shade
from matc.syntax.source import Source

MODEL = SHADING_MODELS["pbr"]
unit = st.floats(0.0, 1.0)


def build(output: str, params: str = "", extra: str = "") -> object:
    text = f"material M {{\n    shading pbr\n{params}{extra}    output {{\n{output}    }}\n}}\n"
    return compile_source(Source("m.mat", text), CompileOptions(check_files=False))


# ---- the model's table ----


def test_fields_and_gltf_defaults() -> None:
    defaults = {f.name: f.default for f in MODEL.fields}
    assert defaults == {
        "base_color": (1.0, 1.0, 1.0),
        "metallic": (1.0,),
        "roughness": (1.0,),
        "normal": (0.5, 0.5, 1.0),
        "occlusion": (1.0,),
        "emissive": (0.0, 0.0, 0.0),
        "alpha": (1.0,),
        "specular": (1.0,),
        "ior": (1.5,),
    }
    clamped = {f.name for f in MODEL.fields if f.clamp is not None}
    assert clamped == set(defaults) - {"normal", "alpha"}  # those follow the seed's rules
    assert MODEL.view_field is None  # the view vector is always read


def test_a_blinn_phong_field_is_a_diagnostic() -> None:
    compiled = build("        color = vec3(1)\n")
    assert not compiled.ok  # type: ignore[attr-defined]
    (diagnostic,) = compiled.diagnostics  # type: ignore[attr-defined]
    assert diagnostic.code == "E018"
    assert "not an output of shading pbr" in diagnostic.message


def test_a_vec4_base_colour_needs_no_swizzle_but_a_vec2_metallic_does() -> None:
    assert build("        base_color = vec4(1, 0, 0, 1)\n").ok  # type: ignore[attr-defined]
    compiled = build("        metallic = vec2(1, 0)\n")
    assert [d.code for d in compiled.diagnostics] == ["E022"]  # type: ignore[attr-defined]


def test_specular_zero_is_kept() -> None:
    """Blinn-Phong drops a zero specular (no highlight); pbr's scales a
    dielectric's Fresnel, so 0 is read (the dielectric shows only diffuse)."""
    compiled = build("        metallic = 0\n        specular = 0\n")
    (material,) = compiled.builds  # type: ignore[attr-defined]
    assert "specular" in dict(material.material.ir.outputs)
    assert "matc_pbr(vec3(1.0), 0.0, 1.0, 1.0, vec3(0.0), 0.0, 1.5," in material.shaders.fragment


@pytest.mark.parametrize("metallic", ["", "        metallic = 1\n", "        metallic = 2\n"])
def test_a_metal_leaves_out_the_dielectric_fields(metallic: str) -> None:
    """At metallic 1 (the default, or clamped to it) f0 is the base colour, f90 is
    1 and the diffuse 0: specular and ior cannot change the output, so they are
    W003 and left out with what only they read (Mesa drops them too: the
    random-materials property found a texcoord declared but inactive)."""
    fields = "        specular = t.x\n        ior = 1.4 + t.y\n"
    compiled = build(metallic + fields, extra="    t = texcoord()\n")
    codes = sorted((d.code, d.message.split("'")[1]) for d in compiled.diagnostics)  # type: ignore[attr-defined]
    assert codes == [("W001", "t"), ("W003", "ior"), ("W003", "specular")]
    (material,) = compiled.builds  # type: ignore[attr-defined]
    assert "TexCoord" not in material.shaders.fragment


@pytest.mark.parametrize("metallic", ["0.99", "m"])
def test_a_metal_that_may_not_be_one_keeps_them(metallic: str) -> None:
    compiled = build(
        f"        metallic = {metallic}\n        specular = 0.5\n        ior = 1.4\n",
        params="    param m: float = 1\n" if metallic == "m" else "",
    )
    assert [d.code for d in compiled.diagnostics] == []  # type: ignore[attr-defined]


def test_the_manifest_names_the_model_and_binds_nothing_for_it() -> None:
    compiled = build("        metallic = 0\n")
    (material,) = compiled.builds  # type: ignore[attr-defined]
    data = material.manifest.data(".")
    assert data["shading"] == "pbr"
    assert data["pbr"]["dfg"] == {
        "size": [pbr.DFG_SIZE, pbr.DFG_SIZE],
        "axes": ["sqrt(n.v)", "roughness"],
        "samples": pbr.DFG_SAMPLES,
        "in_shader": True,
    }
    assert data["samplers"] == []  # the table is in the shader, not a texture
    assert {u["name"] for u in data["engine_uniforms"]} >= {"ModelViewMatrix", "LightColor"}
    blinn = compile_source(Source("b.mat", "material B {\n}\n")).builds[0]
    assert "pbr" not in blinn.manifest.data(".")


# ---- the BRDF ----


def one(value: float) -> np.ndarray:
    return np.array([[value]])


def surface(base: float, metallic: float, roughness: float, ior: float = 1.5) -> pbr.Surface:
    return furnace.surface(base=base, metallic=metallic, roughness=roughness, ior=ior)


def cosines(n: np.ndarray, l: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:  # noqa: E741
    h = (l + v) / np.linalg.norm(l + v)
    dots = (n @ v, n @ l, n @ h, v @ h)
    return tuple(one(max(d, pbr.MIN_N_DOT_V) if i == 0 else d) for i, d in enumerate(dots))


def direction(theta: float, phi: float) -> np.ndarray:
    return np.array(
        [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)]
    )


@settings(max_examples=200, deadline=None)
@given(unit, unit, unit, st.floats(0.0, 1.5), st.floats(0.0, 6.28), st.floats(0.0, 1.5), unit)
def test_the_lobe_is_reciprocal(
    base: float, metallic: float, roughness: float, t1: float, p1: float, t2: float, p2: float
) -> None:
    """f(l, v) = f(v, l) for the specular lobe (D, V and F(v.h) are symmetric);
    the diffuse's weight and the compensation depend on n.v alone, as the split
    sum's do, so the whole BRDF is reciprocal only where they are 1."""
    n, a, b = np.array([0.0, 0.0, 1.0]), direction(t1, p1), direction(t2, 6.28 * p2)
    s = surface(base, metallic, roughness)
    s = pbr.Surface(
        s.base * 0.0, s.metallic, s.roughness, s.specular, s.ior, s.occlusion, s.emissive
    )
    forward = pbr.brdf(s, *cosines(n, a, b), compensate=False)
    backward = pbr.brdf(s, *cosines(n, b, a), compensate=False)
    np.testing.assert_allclose(forward, backward, rtol=1e-9, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(unit, unit, unit, st.floats(0.02, 1.0))
def test_energy_at_most_one(base: float, metallic: float, roughness: float, n_dot_v: float) -> None:
    """The directional albedo (Monte Carlo) is at most 1: without the
    compensation within the estimator's noise, with it within the furnace's
    tolerance (the table's bilinear error)."""
    s = surface(base, metallic, roughness)
    single = furnace.directional_albedo(s, n_dot_v, 1 << 13, compensate=False)
    compensated = furnace.directional_albedo(s, n_dot_v, 1 << 13)
    assert (single <= 1.0 + 0.01).all(), single
    assert (compensated <= 1.0 + 0.03).all(), compensated


@settings(max_examples=60, deadline=None)
@given(st.floats(pbr.MIN_ALPHA, 1.0))
def test_ggx_is_normalised(alpha: float) -> None:
    """The integral of D(h) (n.h) over the hemisphere is 1: with x = (n.h)^2 it
    is pi x the integral of D over x in [0, 1], taken on a grid that is
    geometric towards x = 1, where D peaks (height 1 / (pi alpha^2))."""
    y = np.concatenate([[0.0], np.geomspace(1e-14, 1.0, 40001)])  # y = 1 - x
    middle = 0.5 * (y[1:] + y[:-1])  # midpoints: D is 0 at n.h = 0 itself
    d = pbr.d_ggx(np.sqrt(1.0 - middle), np.full_like(middle, alpha))
    integral = math.pi * float(np.sum(d * np.diff(y)))
    assert abs(integral - 1.0) < 1e-4


@given(unit, unit)
def test_fresnel_is_one_at_grazing(f0: float, metallic: float) -> None:
    s = surface(f0, metallic, 0.5)
    np.testing.assert_allclose(pbr.fresnel(s.f0, s.f90, one(0.0)), 1.0 if metallic == 1 else s.f90)
    metal = surface(f0, 1.0, 0.5)
    np.testing.assert_allclose(pbr.fresnel(metal.f0, metal.f90, one(0.0)), 1.0)
    assert abs(float(pbr.fresnel(one(f0), one(1.0), one(1e-6))[0, 0]) - 1.0) < 1e-4


def test_f0_from_ior() -> None:
    assert math.isclose(float(surface(1, 0, 0.5).f0_dielectric[0, 0]), 0.04)
    assert float(surface(1, 0, 0.5, ior=1.0).f0_dielectric[0, 0]) == 0.0
    assert float(surface(1, 0, 0.5, ior=math.inf).f0_dielectric[0, 0]) == 1.0


# ---- the white furnace ----


@pytest.mark.parametrize("metallic", [0.0, 1.0])
@pytest.mark.parametrize("roughness", [0.0, 0.25, 0.5, 0.75, 1.0])
@pytest.mark.parametrize("n_dot_v", [1.0, 0.5, 0.1])
def test_white_furnace(metallic: float, roughness: float, n_dot_v: float) -> None:
    s = surface(1.0, metallic, roughness)
    mc = furnace.directional_albedo(s, n_dot_v, 1 << 15)
    shader = pbr.ambient_albedo(s, one(n_dot_v))[0]
    assert np.abs(mc - 1.0).max() <= 0.03
    assert np.abs(shader - 1.0).max() <= 0.03


def test_without_compensation_a_rough_metal_loses_energy() -> None:
    single = furnace.directional_albedo(surface(1.0, 1.0, 1.0), 1.0, 1 << 15, compensate=False)
    assert abs(float(single[0]) - (1.0 - math.log(2.0))) < 0.01  # alpha 1: 1 - ln 2 in closed form


def test_the_shipped_dfg_table_is_what_the_code_computes() -> None:
    """dfg_table.py is compute_dfg() rounded (`python -m matc.reference.dfg`)."""
    computed = pbr.compute_dfg()
    assert np.abs(pbr.dfg_table() - computed).max() <= 0.5 * 10.0**-pbr.DFG_DIGITS + 1e-12


def test_the_table_matches_fresh_integration_off_its_grid() -> None:
    """Bilinear lookup against the integrator at points between the grid's,
    from n.v = 0.05 (below it the error grows, docs/language.md)."""
    rng = np.random.default_rng(3)
    n_dot_v, roughness = rng.uniform(0.05, 1.0, 500), rng.uniform(0.0, 1.0, 500)
    a, b = pbr.specular_albedo_terms(n_dot_v, pbr.alpha_of(roughness), 4096)
    la, lb = pbr.lookup_dfg(n_dot_v, roughness)
    assert np.abs((la + lb) / (a + b) - 1.0).max() < 0.015


# ---- the edges, through the whole material ----

# The edge material: in eye space here; test_pbr_gpu.py also fills in a normal map.
EDGE = """
material Edge {{
    shading pbr
    param base: vec3 = vec3(0.8, 0.5, 0.2)
    param metal: float = 0
    param rough: float = 0.5
    param glow: vec3 = vec3(0)
    param spec: float = 1
    param index: float = 1.5
    param ao: float = 1
    {bumps}
    output {{
        base_color = base
        metallic = metal
        roughness = rough
        emissive = glow
        specular = spec
        ior = index
        occlusion = ao
        {normal}
    }}
}}
"""
EDGE_MATERIAL = EDGE.format(bumps="", normal="")
INF, NAN = math.inf, math.nan
EDGE_PARAMS: dict[str, dict[str, tuple[float, ...]]] = {
    "roughness 0": {"rough": (0.0,)},
    "roughness 0, metal": {"rough": (0.0,), "metal": (1.0,)},
    "roughness 1, metal": {"rough": (1.0,), "metal": (1.0,)},
    "base colour > 1": {"base": (4.0, 1e30, 2.0)},
    "base colour < 0": {"base": (-1.0, -1e30, 0.5)},
    "NaN fields": {"base": (NAN, 0.5, 0.5), "metal": (NAN,), "rough": (NAN,), "ao": (NAN,)},
    "infinite emissive": {"glow": (INF, -INF, 1.0)},
    "infinite ior": {"index": (INF,)},
    "ior below 1": {"index": (0.5,)},
    "negative roughness and metallic": {"rough": (-3.0,), "metal": (-1.0,)},
}


def edge_fragments() -> Fragments:
    """Head-on, grazing (n.v = 0 and 1e-6), back-facing views and lights, the
    light and view opposite, and zero-length normals."""
    up, side, back = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 0.3, -1.0)
    views = [up, side, (1.0, 0.0, 1e-6), back, up, (0.0, -0.6, -0.8), up, (0.3, 0.2, 0.9)]
    lights = [up, up, up, up, back, (0.0, 0.6, 0.8), side, (0.3, 0.2, 0.9)]
    normals = [up] * 6 + [(0.0, 0.0, 0.0), (1e-30, 0.0, 0.0)]
    return Fragments.make(len(views), normal=normals, light_dir=lights, view_dir=views)


@pytest.mark.parametrize("label", EDGE_PARAMS)
def test_edges_stay_finite(label: str) -> None:
    compiled = compile_source(Source("edge.mat", EDGE_MATERIAL), CompileOptions(check_files=False))
    (material,) = compiled.builds
    rgba, _ = shade(material.material, edge_fragments(), Scene(params=EDGE_PARAMS[label]))
    assert np.isfinite(rgba).all() and (rgba >= 0.0).all() and (rgba <= 1.0).all()


def test_clamped_fields_shade_as_their_clamp() -> None:
    """Out of range is the range's end: base (4, -1, 0.5) shades as (1, 0, 0.5);
    NaN as the low end."""
    compiled = compile_source(Source("edge.mat", EDGE_MATERIAL), CompileOptions(check_files=False))
    (material,) = compiled.builds
    fragments = edge_fragments()

    def colour(params: dict[str, tuple[float, ...]]) -> np.ndarray:
        return shade(material.material, fragments, Scene(params=params))[0]

    wild = colour({"base": (4.0, -1.0, 0.5), "rough": (7.0,), "ao": (NAN,)})
    tame = colour({"base": (1.0, 0.0, 0.5), "rough": (1.0,), "ao": (0.0,)})
    np.testing.assert_array_equal(wild, tame)


def test_a_nan_normal_leaves_only_the_emission() -> None:
    s = surface(1.0, 0.0, 0.5)
    s = pbr.Surface(
        s.base, s.metallic, s.roughness, s.specular, s.ior, s.occlusion, one(0.25) + 0.0 * s.base
    )
    lights = pbr.Lights(np.ones(3), np.ones(3))
    nan = np.array([[NAN, 0.0, 1.0]])
    v = np.array([[0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(pbr.shade_pbr(s, nan, v, v, lights), [[0.25, 0.25, 0.25]])
