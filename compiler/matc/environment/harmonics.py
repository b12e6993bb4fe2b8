"""Order-2 spherical harmonics of the irradiance (Ramamoorthi & Hanrahan 2001,
"An efficient representation for irradiance environment maps").

The radiance's nine coefficients L_k = integral of L(d) Y_k(d) dd (here a sum
over a cube's texels times their solid angles), each band l convolved with the
clamped cosine (A_l / pi = 1, 2/3, 1/4: SH_COSINE_LOBE), give the irradiance
over pi, E(n) / pi = sum_k (A_l / pi) L_k Y_k(n), which is what a white Lambert
surface facing n reflects. Nine coefficients ring where the environment has a
small bright source: the sum is clamped at 0 (as the shaders do), so the
opposite side is black, never negative.
"""

from __future__ import annotations

import numpy as np

from matc.environment import SH_BASIS, SH_COSINE_LOBE
from matc.environment.cube import texel_directions, texel_solid_angles
from matc.ir.types import FloatArray


def basis(directions: FloatArray) -> FloatArray:
    """(..., 9): SH_BASIS at unit directions (..., 3)."""
    columns = []
    for term in SH_BASIS:
        value = np.zeros(directions.shape[:-1], dtype=np.float64)
        for coefficient, axes in term.monomials:
            monomial = np.full(directions.shape[:-1], coefficient, dtype=np.float64)
            for axis in axes:
                monomial = monomial * directions[..., axis]
            value = value + monomial
        columns.append(term.constant * value)
    return np.stack(columns, axis=-1)


def project(faces: FloatArray) -> FloatArray:
    """(9, 3): the irradiance-over-pi coefficients of a cube's radiance (6, s, s, 3)."""
    size = faces.shape[1]
    weights = texel_solid_angles(size)[None, :, :, None]
    y = basis(texel_directions(size))  # (6, s, s, 9)
    radiance = np.einsum("fijk,fijc->kc", y * weights, faces)
    lobe = np.array([SH_COSINE_LOBE[term.band] for term in SH_BASIS])[:, None]
    result: FloatArray = radiance * lobe
    return result


def irradiance(sh: FloatArray, normals: FloatArray) -> FloatArray:
    """E(n) / pi (n, 3) at unit normals (n, 3), clamped at 0."""
    result: FloatArray = np.maximum(basis(normals) @ sh, 0.0)
    return result
