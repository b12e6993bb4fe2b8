"""`shading pbr` under an environment, in float64: the Monte Carlo integral of
the BRDF (no split sum, the truth) and the split sum the shaders compute
from a Prefiltered (the prediction), so the approximation is measured.

Both return the image-based term only (N, 3): what the surface reflects
towards v of the environment's radiance, times occlusion and `intensity`,
for unit n and v (N, 3) in environment space; n.v is clamped to
pbr.MIN_N_DOT_V as every pbr term is.

- `monte_carlo`: integral of f(l, v) L(l) (n.l) dl, with pbr.brdf's terms:
  the diffuse lobe by cosine-distributed l (each sample weighs
  diffuse (1 - E_d) L(l)), the specular lobe by GGX-distributed half vectors
  (each weighs F V (n.l) 4 (v.h) / (n.h) L(l), times the compensation), as
  matc.reference.furnace does under a uniform environment. Seeded, unbiased,
  stratified (one sample in each cell of a k x k grid of the unit square).
- `split_sum`: specular = prefiltered(R, specular_lod(roughness)) x the
  compensated albedo (f0 A + f90 B) comp (pbr.Albedo.specular), diffuse =
  SH irradiance(n) / pi x diffuse (1 - E_d), R = reflect(-v, n): pbr's ambient
  term with the environment in place of the uniform radiance.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from matc.environment import Prefiltered
from matc.environment.cube import trilinear
from matc.environment.harmonics import irradiance
from matc.ir.types import FloatArray
from matc.reference import pbr

Radiance = Callable[[FloatArray], FloatArray]  # unit directions (n, 3) -> (n, 3)


def sample_cube(
    prefiltered: Prefiltered, directions: FloatArray, lod: FloatArray | float
) -> FloatArray:
    """The prefiltered cube map (n, 3), float64, at unit directions (n, 3) and
    level of detail lod (a number or (n,)): seamless trilinear, as a GPU's
    textureLod on a cube map with seamless filtering."""
    return trilinear(prefiltered.levels, directions, np.asarray(lod, dtype=np.float64))


def specular_lods(roughness: FloatArray, levels: int) -> FloatArray:
    """matc.environment.specular_lod over an array (n,)."""
    result: FloatArray = np.clip(roughness, 0.0, 1.0) * (levels - 1)
    return result


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    result: FloatArray = np.sum(a * b, axis=-1, keepdims=True)
    return result


def dominant_direction(reflected: FloatArray, n: FloatArray, alpha: FloatArray) -> FloatArray:
    """normalize(mix(R, n, alpha)): where a rough lobe's energy comes from at
    grazing views (Filament's getSpecularDominantDirection), the shaders'
    lookup; n where the mix is (nearly) zero (R = -n, alpha 1/2), as their
    matc_normalize_or falls back. bench/ibl.py measures it against R itself."""
    d = reflected + (n - reflected) * alpha
    length = np.linalg.norm(d, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = d / length
    result: FloatArray = np.where(length > 1e-15, unit, n)
    return result


def split_sum(
    surface: pbr.Surface,
    n: FloatArray,
    v: FloatArray,
    prefiltered: Prefiltered,
    intensity: float = 1.0,
    dominant: bool = True,
) -> FloatArray:
    """The shaders' image-based term (N, 3) from `prefiltered`, the cube map
    read along dominant_direction (as the shaders do) or, `dominant` False,
    along R itself (bench/ibl.py's comparison)."""
    cos = _dot(n, v)
    n_dot_v = np.maximum(cos, pbr.MIN_N_DOT_V)
    reflected = 2.0 * cos * n - v
    if dominant:
        reflected = dominant_direction(reflected, n, surface.alpha)
    lod = specular_lods(surface.roughness[:, 0], prefiltered.level_count)
    albedo = pbr.Albedo.at(surface, n_dot_v)
    specular = sample_cube(prefiltered, reflected, lod) * albedo.specular
    diffuse = irradiance(prefiltered.sh, n) * surface.diffuse * albedo.diffuse_weight
    result: FloatArray = intensity * surface.occlusion * (specular + diffuse)
    return result


def _frame(n: FloatArray) -> tuple[FloatArray, FloatArray]:
    from matc.environment.prefilter import tangent_frames

    return tangent_frames(n)


def _to_world(local: FloatArray, n: FloatArray) -> FloatArray:
    """Directions (N, S, 3) about +z turned to each fragment's normal n (N, 3)."""
    t, b = _frame(n)
    result: FloatArray = (
        t[:, None, :] * local[..., 0:1]
        + b[:, None, :] * local[..., 1:2]
        + n[:, None, :] * local[..., 2:3]
    )
    return result


def stratified(rng: np.random.Generator, shape: tuple[int, int]) -> tuple[FloatArray, FloatArray]:
    """Per row, shape[1] points of the unit square, one uniformly in each cell of
    a k x k grid (k = floor(sqrt(count)); the rest uniform): unbiased, and far
    less noisy than independent points on a smooth integrand."""
    rows, count = shape
    k = math.isqrt(count)
    i = np.arange(k * k)
    u1 = np.concatenate(
        [(i // k + rng.random((rows, k * k))) / k, rng.random((rows, count - k * k))], 1
    )
    u2 = np.concatenate(
        [(i % k + rng.random((rows, k * k))) / k, rng.random((rows, count - k * k))], 1
    )
    return u1, u2


def _cosine_local(rng: np.random.Generator, shape: tuple[int, int]) -> FloatArray:
    u1, u2 = stratified(rng, shape)
    r, phi = np.sqrt(u1), 2.0 * math.pi * u2
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(1.0 - u1, 0.0))], -1)


def _lookup(radiance: Radiance, directions: FloatArray) -> FloatArray:
    flat = directions.reshape(-1, 3)
    flat = flat / np.linalg.norm(flat, axis=-1, keepdims=True)
    return radiance(flat).reshape(directions.shape)


def _expand(field: FloatArray) -> FloatArray:
    result: FloatArray = field[:, None, :]
    return result


def monte_carlo(
    surface: pbr.Surface,
    n: FloatArray,
    v: FloatArray,
    radiance: Radiance,
    samples: int = 4096,
    seed: int = 0,
    intensity: float = 1.0,
    compensate: bool = True,
) -> FloatArray:
    """The integral (N, 3) by 2 x `samples` samples a fragment (float64)."""
    rng = np.random.default_rng(seed)
    count = n.shape[0]
    n_dot_v = np.maximum(_dot(n, v), pbr.MIN_N_DOT_V)
    albedo = pbr.Albedo.at(surface, n_dot_v)
    l_diffuse = _to_world(_cosine_local(rng, (count, samples)), n)
    diffuse = (surface.diffuse * albedo.diffuse_weight) * _lookup(radiance, l_diffuse).mean(axis=1)
    alpha = _expand(surface.alpha)[..., 0]
    h = _to_world(pbr.sample_ggx_half(alpha, *stratified(rng, (count, samples))), n)
    vv = v[:, None, :]
    v_dot_h = np.sum(vv * h, axis=-1, keepdims=True)
    l_specular = 2.0 * v_dot_h * h - vv
    nn = n[:, None, :]
    n_dot_l = np.sum(nn * l_specular, axis=-1, keepdims=True)
    n_dot_h = np.maximum(np.sum(nn * h, axis=-1, keepdims=True), 1e-300)
    lit = (n_dot_l > 0.0) & (v_dot_h > 0.0)
    nl, vh = np.clip(n_dot_l, 0.0, 1.0), np.clip(v_dot_h, 0.0, 1.0)
    nv = _expand(n_dot_v)
    weight = pbr.v_smith(nv, nl, _expand(surface.alpha)) * nl * 4.0 * vh / n_dot_h
    f = pbr.fresnel(_expand(surface.f0), _expand(surface.f90), vh)
    terms = np.where(lit, f * weight, 0.0) * _lookup(radiance, np.where(lit, l_specular, nn))
    specular = terms.mean(axis=1)
    if compensate:
        specular = specular * albedo.compensation
    result: FloatArray = intensity * surface.occlusion * (diffuse + specular)
    return result
