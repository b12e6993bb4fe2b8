"""`shading pbr` in float64: the BRDF, its directional-albedo (DFG) table and
the lighting every backend writes (`backends/*/lighting.py`).

The model is glTF 2.0's metallic-roughness BRDF:

    f = diffuse (1 - E_d) / pi + F D V comp
    diffuse = base (1 - metallic)
    D = GGX (Trowbridge-Reitz) with alpha = max(roughness^2, MIN_ALPHA)
    V = height-correlated Smith visibility, G / (4 n.l n.v)
    F = Schlick: f0 + (f90 - f0) (1 - v.h)^5, f0 and f90 blended by metallic
        between the dielectric's (f0 from ior, times specular; f90 = specular)
        and the metal's (f0 = base, f90 = 1)
    E_d = the dielectric lobe's directional albedo at n.v (compensated): the
        diffuse gets what the specular does not reflect (albedo scaling)
    comp = 1 + f0 (1 / E - 1): Filament's compensation for the energy the single
        scattering lobe loses, E = A + B its directional albedo at f0 = 1

The lights are the seed's: a directional light of intensity I (LightColor x
LightDiffuseIntensity) taken as irradiance pi I, so a white Lambert surface
facing it shows I as Blinn-Phong's diffuse does; and the ambient as a uniform
environment of radiance LightColor x LightAmbientIntensity, integrated with the
split sum: specular E = f0 A + f90 B from the DFG table (times comp), diffuse
times (1 - E_d), both times occlusion. `matc.reference.furnace` integrates the same BRDF by Monte
Carlo (no split sum) to measure that approximation.

The DFG table (A, B) over n.v x roughness is computed here in float64
(`compute_dfg`) and kept, rounded, in `dfg_table.py` (so every compile reads
the same numbers and none computes them); the shaders bake it as constants
and interpolate it bilinearly (`lookup_dfg`), as the reference does.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from matc.ir.shading import OutputStage
from matc.ir.types import FloatArray

# Roughness 0 is a delta lobe that 32-bit GGX cannot hold: alpha is clamped to
# Filament's minimum (perceptual roughness 0.045), a highlight of finite peak.
MIN_ROUGHNESS = 0.045
MIN_ALPHA = MIN_ROUGHNESS * MIN_ROUGHNESS
# n.v is clamped here from below (grazing and back-facing views), so the
# visibility's denominator stays positive.
MIN_N_DOT_V = 1.0e-4
# Grid points per axis: roughness at j / (DFG_SIZE - 1), n.v at (i / (DFG_SIZE -
# 1))^2, denser at grazing where the albedo turns fastest (bilinear in sqrt(n.v)
# errs 5% at most there, 1% from n.v = 0.05 on; linear in n.v erred 9%).
DFG_SIZE = 16
DFG_SAMPLES = 4096  # GGX importance samples per grid point (Hammersley)
DFG_DIGITS = 4  # the table's values are rounded to this many decimals


def alpha_of(roughness: FloatArray) -> FloatArray:
    result: FloatArray = np.maximum(roughness * roughness, MIN_ALPHA)
    return result


def d_ggx(n_dot_h: FloatArray, alpha: FloatArray) -> FloatArray:
    """Trowbridge-Reitz: alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2) where
    n.h > 0, else 0 (a microfacet facing away reflects nothing)."""
    a2 = alpha * alpha
    d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0
    result: FloatArray = np.where(n_dot_h > 0.0, a2 / (math.pi * d * d), 0.0)
    return result


def v_smith(n_dot_v: FloatArray, n_dot_l: FloatArray, alpha: FloatArray) -> FloatArray:
    """Height-correlated Smith visibility G2 / (4 n.l n.v) (Heitz 2014)."""
    a2 = alpha * alpha
    ggx_v = n_dot_l * np.sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2)
    ggx_l = n_dot_v * np.sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2)
    result: FloatArray = 0.5 / (ggx_v + ggx_l)
    return result


def schlick_weight(v_dot_h: FloatArray) -> FloatArray:
    result: FloatArray = (1.0 - v_dot_h) ** 5
    return result


def fresnel(f0: FloatArray, f90: FloatArray, v_dot_h: FloatArray) -> FloatArray:
    result: FloatArray = f0 + (f90 - f0) * schlick_weight(v_dot_h)
    return result


@dataclass(frozen=True)
class Surface:
    """The pbr fields after their clamps, each (N, k) float64."""

    base: FloatArray  # (N, 3)
    metallic: FloatArray  # (N, 1)
    roughness: FloatArray
    specular: FloatArray
    ior: FloatArray
    occlusion: FloatArray
    emissive: FloatArray  # (N, 3)

    @property
    def alpha(self) -> FloatArray:
        return alpha_of(self.roughness)

    @property
    def f0_dielectric(self) -> FloatArray:
        """((ior - 1) / (ior + 1))^2 x specular, written 1 - 2 / (ior + 1) so an
        infinite ior gives 1."""
        t = 1.0 - 2.0 / (self.ior + 1.0)
        result: FloatArray = t * t * self.specular
        return result

    @property
    def f0(self) -> FloatArray:
        return _mix(self.f0_dielectric, self.base, self.metallic)

    @property
    def f90(self) -> FloatArray:
        return _mix(self.specular, np.ones_like(self.base), self.metallic)

    @property
    def diffuse(self) -> FloatArray:
        result: FloatArray = self.base * (1.0 - self.metallic)
        return result


def _mix(a: FloatArray, b: FloatArray, t: FloatArray) -> FloatArray:
    result: FloatArray = a + (b - a) * t
    return result


def clamp_field(value: FloatArray, low: float, high: float) -> FloatArray:
    """A field's clamp (ir.shading.OutputField.clamp): NaN counts as `low`."""
    result: FloatArray = np.clip(np.where(np.isnan(value), low, value), low, high)
    return result


def brdf(
    surface: Surface,
    n_dot_v: FloatArray,
    n_dot_l: FloatArray,
    n_dot_h: FloatArray,
    v_dot_h: FloatArray,
    compensate: bool = True,
) -> FloatArray:
    """f(l, v) (N, 3) for cosines that are already clamped (n.v >= MIN_N_DOT_V,
    the rest in [0, 1]); `compensate` False leaves out the multiple-scattering
    factor (the bare single-scattering lobe)."""
    alpha = surface.alpha
    specular = fresnel(surface.f0, surface.f90, v_dot_h) * (
        d_ggx(n_dot_h, alpha) * v_smith(n_dot_v, n_dot_l, alpha)
    )
    albedo = Albedo.at(surface, n_dot_v)
    if compensate:
        specular = specular * albedo.compensation
    result: FloatArray = surface.diffuse * albedo.diffuse_weight / math.pi + specular
    return result


@dataclass(frozen=True)
class Albedo:
    """The specular lobe's directional albedo at n.v, from the DFG table."""

    surface: Surface
    a: FloatArray  # (N, 1)
    b: FloatArray

    @staticmethod
    def at(surface: Surface, n_dot_v: FloatArray) -> Albedo:
        a, b = lookup_dfg(n_dot_v, surface.roughness)
        return Albedo(surface, a, b)

    def _compensation(self, f0: FloatArray) -> FloatArray:
        result: FloatArray = 1.0 + f0 * (1.0 / (self.a + self.b) - 1.0)
        return result

    @property
    def compensation(self) -> FloatArray:
        """1 + f0 (1 / E - 1): the lobe scaled to the energy multiple scattering keeps."""
        return self._compensation(self.surface.f0)

    @property
    def specular(self) -> FloatArray:
        """What the compensated lobe reflects of a uniform environment."""
        s = self.surface
        result: FloatArray = (s.f0 * self.a + s.f90 * self.b) * self.compensation
        return result

    @property
    def diffuse_weight(self) -> FloatArray:
        """1 - the dielectric's compensated specular albedo: what its lobe leaves
        for the diffuse (albedo scaling; glTF's per-sample 1 - F(v.h) adds up to
        55% energy at grazing views, measured by bench/furnace.py's integrator)."""
        s = self.surface
        e = (s.f0_dielectric * self.a + s.specular * self.b) * self._compensation(s.f0_dielectric)
        result: FloatArray = 1.0 - e
        return result


# ---- the DFG table ----


def hammersley(count: int) -> tuple[FloatArray, FloatArray]:
    """The Hammersley points (i / count, radical inverse of i in base 2)."""
    i = np.arange(count, dtype=np.uint64)
    bits = np.zeros(count, dtype=np.float64)
    scale = 0.5
    for _ in range(max(count - 1, 1).bit_length()):
        bits += (i & 1).astype(np.float64) * scale
        i >>= np.uint64(1)
        scale *= 0.5
    return np.arange(count, dtype=np.float64) / count, bits


def sample_ggx_half(alpha: FloatArray, u1: FloatArray, u2: FloatArray) -> FloatArray:
    """Half vectors (..., 3) about +z distributed as D(h) (n.h)."""
    cos_t = np.sqrt((1.0 - u1) / (1.0 + (alpha * alpha - 1.0) * u1))
    sin_t = np.sqrt(np.maximum(1.0 - cos_t * cos_t, 0.0))
    phi = 2.0 * math.pi * u2
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=-1)


def specular_albedo_terms(
    n_dot_v: FloatArray, alpha: FloatArray, samples: int
) -> tuple[FloatArray, FloatArray]:
    """(A, B) with E = f0 A + f90 B = integral of F D V (n.l) over the
    hemisphere, by GGX importance sampling of h: each sample weighs
    V (n.l) 4 (v.h) / (n.h) (the pdf of l is D (n.h) / (4 v.h))."""
    u1, u2 = hammersley(samples)
    nv = n_dot_v[..., None]
    h = sample_ggx_half(alpha[..., None], u1, u2)
    v_dot_h = np.sqrt(1.0 - nv * nv) * h[..., 0] + nv * h[..., 2]
    n_dot_l = 2.0 * v_dot_h * h[..., 2] - nv
    lit = n_dot_l > 0.0
    nl = np.where(lit, n_dot_l, 0.0)
    weight = v_smith(nv, nl, alpha[..., None]) * nl * 4.0 * v_dot_h / h[..., 2]
    weight = np.where(lit, weight, 0.0)
    fc = schlick_weight(np.clip(v_dot_h, 0.0, 1.0))
    return np.mean(weight * (1.0 - fc), axis=-1), np.mean(weight * fc, axis=-1)


def dfg_grid() -> tuple[FloatArray, FloatArray]:
    """The table's n.v (clamped to MIN_N_DOT_V) and roughness, (SIZE, SIZE) each:
    row j is roughness j / (SIZE - 1), column i n.v (i / (SIZE - 1))^2."""
    axis = np.linspace(0.0, 1.0, DFG_SIZE)
    roughness, root = np.meshgrid(axis, axis, indexing="ij")
    return np.maximum(root * root, MIN_N_DOT_V), roughness


def compute_dfg(samples: int = DFG_SAMPLES) -> FloatArray:
    """(SIZE, SIZE, 2): A and B at each grid point, row = roughness, float64."""
    n_dot_v, roughness = dfg_grid()
    a, b = specular_albedo_terms(n_dot_v, alpha_of(roughness), samples)
    return np.stack([a, b], axis=-1)


def dfg_module_text(table: FloatArray) -> str:
    """dfg_table.py's text for `table` (rounded to DFG_DIGITS decimals)."""
    rows = []
    for row in table:
        pairs = [f"({a:.{DFG_DIGITS}f}, {b:.{DFG_DIGITS}f})," for a, b in row]
        lines = [" ".join(pairs[i : i + 4]) for i in range(0, len(pairs), 4)]
        rows.append("    (\n" + "".join(f"        {line}\n" for line in lines) + "    ),")
    return (
        '"""Generated by `python -m matc.reference.dfg`: do not edit.\n\n'
        "The DFG table of `shading pbr` (matc.reference.pbr.compute_dfg): (A, B) per\n"
        "roughness row (j / (DFG_SIZE - 1)) and n.v column ((i / (DFG_SIZE - 1))^2).\n"
        '"""\n\n'
        "# fmt: off\n"
        "DFG: tuple[tuple[tuple[float, float], ...], ...] = (\n" + "\n".join(rows) + "\n)\n"
    )


def dfg_table() -> FloatArray:
    """The shipped table, (SIZE, SIZE, 2)."""
    from matc.reference.dfg_table import DFG

    return np.asarray(DFG, dtype=np.float64)


def lookup_dfg(n_dot_v: FloatArray, roughness: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(A, B) interpolated bilinearly at (sqrt(n.v), roughness), both clamped
    to [0, 1], as the shaders' matc_dfg does."""
    table = dfg_table()
    last = DFG_SIZE - 1
    x = np.sqrt(np.clip(n_dot_v, 0.0, 1.0)) * last
    y = np.clip(roughness, 0.0, 1.0) * last
    i = np.minimum(np.floor(x), last - 1).astype(np.intp)
    j = np.minimum(np.floor(y), last - 1).astype(np.intp)
    fx, fy = (x - i)[..., None], (y - j)[..., None]
    bottom = table[j, i] + (table[j, i + 1] - table[j, i]) * fx
    top = table[j + 1, i] + (table[j + 1, i + 1] - table[j + 1, i]) * fx
    ab = bottom + (top - bottom) * fy
    return ab[..., 0], ab[..., 1]


def manifest_entry(stage: OutputStage) -> dict[str, object]:
    """The manifest's "pbr" field: the model and its table, which the shaders
    carry as constants (the host binds no texture for it), and the output stage."""
    entry = _model_entry()
    if stage.active:  # absent: no tone map, linear (the entry as before the stage)
        entry["output"] = _stage_text(stage)
        entry["tonemap"] = stage.tonemap or "none"
        entry["encoding"] = stage.encoding or "linear"
    return entry


def _stage_text(stage: OutputStage) -> str:
    tonemap = f"tone mapped ({stage.tonemap})" if stage.tonemap else "not tone mapped"
    encoding = "sRGB-encoded" if stage.encoding else "linear"
    return (
        f"{tonemap}, {encoding}, in [0, 1]: the host must not do either again"
        " (with srgb: write to a UNORM target, not an sRGB one)"
    )


def _model_entry() -> dict[str, object]:
    return {
        "brdf": "glTF 2.0 metallic-roughness: GGX, height-correlated Smith, Schlick;"
        " KHR_materials_specular factor and KHR_materials_ior",
        "min_alpha": MIN_ALPHA,
        "energy_compensation": "1 + f0 (1 / (A + B) - 1)",
        "dfg": {
            "size": [DFG_SIZE, DFG_SIZE],
            "axes": ["sqrt(n.v)", "roughness"],
            "samples": DFG_SAMPLES,
            "in_shader": True,
        },
        "direct_light": "irradiance pi x LightColor x LightDiffuseIntensity",
        "ambient": "uniform environment of radiance LightColor x LightAmbientIntensity",
        "output": "linear, saturated to [0, 1]; no tone mapping, no sRGB encoding",
    }


# ---- the lighting ----


@dataclass(frozen=True)
class Lights:
    """The seed's lights as the pbr shading reads them: radiances per RGB."""

    direct: FloatArray  # LightColor x LightDiffuseIntensity: the directional light
    ambient: FloatArray  # LightColor x LightAmbientIntensity: the uniform environment


def ambient_albedo(surface: Surface, n_dot_v: FloatArray) -> FloatArray:
    """What a uniform environment of radiance 1 reflects (N, 3), by the split
    sum: the compensated lobe's albedo plus the diffuse times its weight."""
    albedo = Albedo.at(surface, n_dot_v)
    result: FloatArray = surface.diffuse * albedo.diffuse_weight + albedo.specular
    return result


def shade_pbr(
    surface: Surface,
    n: FloatArray,
    l: FloatArray,  # noqa: E741 - the formula's name
    v: FloatArray,
    lights: Lights,
) -> FloatArray:
    """The lit colour (N, 3) before the final saturate, for unit n, l, v (N, 3):
    the seed's one directional light and its ambient (`shade_pbr_lights`)."""
    return shade_pbr_lights(surface, n, v, ((l, lights.direct),), lights.ambient)


def shade_pbr_lights(
    surface: Surface,
    n: FloatArray,
    v: FloatArray,
    incident: Sequence[tuple[FloatArray, FloatArray]],
    ambient: FloatArray | None,
    environment: FloatArray | None = None,
) -> FloatArray:
    """The lit colour (N, 3) before the final saturate: for each incident light
    (its unit direction l and its radiance, (N, 3) each; matc.reference.lights)
    the direct term radiance x pi f n.l, summed in order, then the ambient
    term of a uniform environment of radiance `ambient` (None: no term at all),
    the image-based term `environment` (N, 3) where a scene's environment
    lights it (matc.reference.image_light), then the emission. A NaN normal (a
    component of the normal field was infinite) leaves only the emission, as
    the shaders do."""
    with np.errstate(all="ignore"):
        bad = np.isnan(n).any(axis=-1, keepdims=True)
        n = np.where(bad, 0.0, n)
        n_dot_v = np.maximum(_dot(n, v), MIN_N_DOT_V)
        lit = np.zeros_like(surface.emissive)
        for l, radiance in incident:  # noqa: E741 - the formula's name
            lit = lit + radiance * direct_term(surface, n, l, v, n_dot_v)
        if ambient is not None:
            lit = lit + ambient * surface.occlusion * ambient_albedo(surface, n_dot_v)
        if environment is not None:
            lit = lit + environment
        lit = lit + surface.emissive
    result: FloatArray = np.where(bad, surface.emissive, lit)
    return result


def direct_term(
    surface: Surface,
    n: FloatArray,
    l: FloatArray,  # noqa: E741 - the formula's name
    v: FloatArray,
    n_dot_v: FloatArray,
) -> FloatArray:
    """pi f(l, v) n.l (N, 3): what a light of radiance 1 from l reflects towards v
    (a light's irradiance is pi x its radiance: a white Lambert surface facing it
    shows its radiance, as Blinn-Phong's diffuse does). n.v is already clamped."""
    n_dot_l = np.clip(_dot(n, l), 0.0, 1.0)
    h = _normalize_or(l + v, n)
    n_dot_h = np.clip(_dot(n, h), 0.0, 1.0)
    v_dot_h = np.clip(_dot(v, h), 0.0, 1.0)
    result: FloatArray = math.pi * brdf(surface, n_dot_v, n_dot_l, n_dot_h, v_dot_h) * n_dot_l
    return result


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    result: FloatArray = np.sum(a * b, axis=-1, keepdims=True)
    return result


def _normalize_or(vector: FloatArray, fallback: FloatArray) -> FloatArray:
    """matc_normalize_or's rule (matc.reference.normalize_or) for finite vectors."""
    largest = np.max(np.abs(vector), axis=-1, keepdims=True)
    usable = largest > 1.0e-15
    unit = vector / np.where(usable, largest, 1.0)
    return np.where(usable, unit / np.sqrt(_dot(unit, unit)), fallback)
