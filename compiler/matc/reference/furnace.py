"""Monte Carlo in float64 of `shading pbr`'s BRDF under a uniform environment.

The white furnace: an environment of radiance 1 in every direction; what a
surface reflects towards the eye is its directional albedo, the integral of
f(l, v) (n.l) over the hemisphere, which is 1 for a white surface that loses
no energy. This integrates the BRDF itself (`matc.reference.pbr.brdf`), each
sample's own Fresnel and visibility, with no split sum and no table, so the
shader's approximation (`pbr.ambient_albedo`) is measured against it.

Two estimators, each importance-sampled and unbiased: the diffuse term with
cosine-distributed l (weight: diffuse (1 - E_d), the same for every l), the specular term with
GGX-distributed h (weight: F V (n.l) 4 (v.h) / (n.h), times the compensation).
"""

from __future__ import annotations

import math

import numpy as np

from matc.ir.types import FloatArray
from matc.reference import pbr


def _view(n_dot_v: float) -> FloatArray:
    return np.array([math.sqrt(max(1.0 - n_dot_v * n_dot_v, 0.0)), 0.0, n_dot_v])


def _cosine_directions(rng: np.random.Generator, count: int) -> FloatArray:
    u1, u2 = rng.random(count), rng.random(count)
    r, phi = np.sqrt(u1), 2.0 * math.pi * u2
    z = np.sqrt(np.maximum(1.0 - u1, 0.0))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)


def _terms(
    v: FloatArray,
    l: FloatArray,  # noqa: E741 - the formula's name
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """n.v, n.l, n.h and v.h per sample (column vectors), clamped as the shader's."""
    h = l + v
    h = h / np.linalg.norm(h, axis=-1, keepdims=True)
    n_dot_v = np.full((l.shape[0], 1), max(float(v[2]), pbr.MIN_N_DOT_V))
    n_dot_l = np.clip(l[:, 2:3], 0.0, 1.0)
    n_dot_h = np.clip(h[:, 2:3], 0.0, 1.0)
    v_dot_h = np.clip(h @ v, 0.0, 1.0)[:, None]
    return n_dot_v, n_dot_l, n_dot_h, v_dot_h


def directional_albedo(
    surface: pbr.Surface,
    n_dot_v: float,
    samples: int = 1 << 16,
    compensate: bool = True,
    seed: int = 0,
) -> FloatArray:
    """The integral of f(l, v) (n.l) over the hemisphere (3,), for a Surface of
    one fragment (each field (1, k)), by 2 x `samples` samples."""
    rng = np.random.default_rng(seed)
    v = _view(n_dot_v)
    albedo = pbr.Albedo.at(surface, np.array([[max(n_dot_v, pbr.MIN_N_DOT_V)]]))
    _, _, _, vh = _terms(v, _cosine_directions(rng, samples))
    diffuse = np.mean(
        np.broadcast_to(surface.diffuse * albedo.diffuse_weight, (samples, 3)), axis=0
    )
    h = pbr.sample_ggx_half(surface.alpha[0, 0], rng.random(samples), rng.random(samples))
    l_s = 2.0 * (h @ v)[:, None] * h - v
    nv, nl, nh, vh = _terms(v, l_s)
    weight = pbr.v_smith(nv, nl, surface.alpha) * nl * 4.0 * vh / np.maximum(nh, 1e-300)
    specular = pbr.fresnel(surface.f0, surface.f90, vh) * np.where(l_s[:, 2:3] > 0.0, weight, 0.0)
    if compensate:
        specular = specular * albedo.compensation
    result: FloatArray = diffuse + np.mean(specular, axis=0)
    return result


def surface(
    base: float = 1.0,
    metallic: float = 0.0,
    roughness: float = 0.5,
    specular: float = 1.0,
    ior: float = 1.5,
) -> pbr.Surface:
    """One fragment's Surface (fields already in range)."""

    def col(*values: float) -> FloatArray:
        return np.array([values], dtype=np.float64)

    return pbr.Surface(
        col(base, base, base),
        col(metallic),
        col(roughness),
        col(specular),
        col(ior),
        col(1.0),
        col(0.0, 0.0, 0.0),
    )
