"""The GGX prefilter: a Source into the cube map's mip chain (Karis 2013,
"Real Shading in Unreal Engine 4": the split sum's first factor, with N = V = R).

Mip 0 is the source itself, rendered into the cube (each texel the mean of
k x k samples over it, k set by the source's resolution; a file's image is
first box-filtered down to at most 16 texels per face texel around the
equator, so a small sun keeps its energy). Mip m >= 1 holds, at
each texel direction N, the GGX-weighted mean of the radiance at perceptual
roughness m / (levels - 1) (alpha = max(roughness^2, pbr.MIN_ALPHA)):

    sum_k L(l_k) (n.l_k) / sum_k (n.l_k)

over `samples` Hammersley half vectors h_k ~ D(h) (n.h), l_k = reflect(-N, h_k),
those with n.l_k > 0. Filtered importance sampling (Krivanek & Colbert 2008,
GPU Gems 3 ch. 20) reads each l_k from the source's box-filtered pyramid at
lod 0.5 log2(omega_s / omega_p), omega_s = 1 / (samples pdf(l_k)) the
solid angle the sample stands for (pdf = D / 4 when N = V), omega_p a
mip-0 texel's (without Krivanek's + 1, measured: LOD_BIAS): a sample stands
for its neighbourhood's mean, so a bright texel spreads over the lobe instead
of becoming a firefly. Everything is float64; the levels are stored as float32.
"""

from __future__ import annotations

import math

import numpy as np

from matc.environment import Prefiltered, level_roughness, mip_levels
from matc.environment.cube import pad, pyramid, texel_directions, trilinear_padded
from matc.environment.harmonics import project
from matc.environment.sources import Source
from matc.ir.types import FloatArray
from matc.reference import pbr

MAX_SUPERSAMPLE = 8  # per axis: a cube texel averages at most 8 x 8 source samples
ANALYTIC_SUPERSAMPLE = 3  # an analytic source's per axis (antialiases its edges)
LOD_BIAS = 0.0  # added to filtered importance sampling's lod
CHUNK = 1 << 19  # directions looked up at once (bounds the memory: ~100 MB)


def run(source: Source, size: int, samples: int) -> Prefiltered:
    """The Prefiltered of `source` at face `size` (a power of two) and
    `samples` GGX samples per texel; deterministic."""
    if size < 1 or size & (size - 1) or samples < 1:
        raise ValueError(f"face size {size} is not a power of two, or samples {samples} < 1")
    base = render(source, size)
    chain = [pad(level) for level in pyramid(base)]
    count = mip_levels(size)
    levels = [base.astype(np.float32)]
    for m in range(1, count):
        roughness = level_roughness(m, count)
        levels.append(prefilter_level(chain, size >> m, roughness, samples).astype(np.float32))
    return Prefiltered(tuple(levels), project(base), source.name, source.sha256, size, samples)


def supersample(width: int, size: int) -> int:
    """Samples per axis a cube texel averages: for an image `width` texels
    around the equator, enough to cover its texels (a face spans a quarter)."""
    if width <= 0:
        return ANALYTIC_SUPERSAMPLE
    return max(1, min(MAX_SUPERSAMPLE, math.ceil(width / (4 * size))))


def render(source: Source, size: int) -> FloatArray:
    """Mip 0 (6, size, size, 3) float64: each texel the mean of k x k samples."""
    function, width = source.for_face(size)
    k = supersample(width, size)
    fine = texel_directions(size * k).reshape(-1, 3)
    values = np.concatenate([function(fine[i : i + CHUNK]) for i in range(0, fine.shape[0], CHUNK)])
    result: FloatArray = values.reshape(6, size, k, size, k, 3).mean(axis=(2, 4))
    return result


def tangent_frames(normals: FloatArray) -> tuple[FloatArray, FloatArray]:
    """An orthonormal (t, b) per unit normal (n, 3) (Duff et al. 2017, branchless)."""
    x, y, z = normals[:, 0], normals[:, 1], normals[:, 2]
    sign = np.where(z >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    t = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=-1)
    bitangent = np.stack([b, sign + y * y * a, -y], axis=-1)
    return t, bitangent


def lobe_samples(
    roughness: float, samples: int, base_size: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The lobe's sample directions about +z (k, 3), their weights n.l (k,)
    and the source lod each is read at (k,): only those with n.l > 0."""
    alpha = float(pbr.alpha_of(np.array(roughness)))
    u1, u2 = pbr.hammersley(samples)
    h = pbr.sample_ggx_half(np.array(alpha), u1, u2)
    n_dot_h = h[:, 2]
    light = 2.0 * n_dot_h[:, None] * h - np.array([0.0, 0.0, 1.0])
    n_dot_l = light[:, 2]
    keep = n_dot_l > 0.0
    pdf = pbr.d_ggx(n_dot_h[keep], np.array(alpha)) / 4.0
    omega_s = 1.0 / (samples * pdf)
    omega_p = 4.0 * math.pi / (6.0 * base_size * base_size)
    # no "+ 1" (Karis's bias): against 4096 samples, 64 err 2-5% a mip with it
    # 4-9% (over-blurred); -0.5 and -1 err more again (tests/test_environment)
    lod = np.maximum(0.5 * np.log2(omega_s / omega_p) + LOD_BIAS, 0.0)
    return light[keep], n_dot_l[keep], lod


def prefilter_level(
    chain: list[FloatArray], size: int, roughness: float, samples: int
) -> FloatArray:
    """One mip (6, size, size, 3) of the GGX lobe at `roughness`, from the
    source's padded pyramid (cube.pad)."""
    normals = texel_directions(size).reshape(-1, 3)
    local, weight, lod = lobe_samples(roughness, samples, chain[0].shape[1] - 2)
    t, b = tangent_frames(normals)
    total = np.zeros(normals.shape, dtype=np.float64)
    per_chunk = max(1, CHUNK // max(local.shape[0], 1))
    for start in range(0, normals.shape[0], per_chunk):
        end = start + per_chunk
        n, tt, bb = normals[start:end], t[start:end], b[start:end]
        directions = (
            tt[:, None, :] * local[None, :, 0:1]
            + bb[:, None, :] * local[None, :, 1:2]
            + n[:, None, :] * local[None, :, 2:3]
        ).reshape(-1, 3)
        lods = np.broadcast_to(lod, (n.shape[0], lod.shape[0])).reshape(-1)
        values = trilinear_padded(chain, directions, lods).reshape(n.shape[0], -1, 3)
        total[start:end] = np.einsum("nkc,k->nc", values, weight)
    result: FloatArray = (total / weight.sum()).reshape(6, size, size, 3)
    return result
