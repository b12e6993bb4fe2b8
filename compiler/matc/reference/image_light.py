"""A scene's environment as the shaders light a pbr material with it, in float64.

What the host binds (the data file's cube map, the engine uniform
EnvironmentMatrix, EnvironmentIntensity where it is dynamic) and the term
the shaders add in place of the uniform ambient environment (B's
backends/scene_environment.py writes it; matc.reference.ibl.split_sum is its
formula, in environment space):

    n_env = M n,  r_env = M normalize(mix(reflect(-v, n), n, alpha))   (M: EnvironmentMatrix)
    term  = intensity x occlusion x (prefiltered(r_env, lod) x (f0 A + f90 B) comp
                                     + diffuse (1 - E_d) x E(n_env) / pi)

The prefiltered cube is read as the GPU reads it: the data file's RGBA16F
texels (matc.environment.blob, decoded here, so the half floats' rounding and
clamp are the GPU's), seamless trilinear (matc.environment.cube). The SH
irradiance E / pi is folded into the shaders in float64 (no rounding here).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from matc.ir.scene import Scene
from matc.ir.types import FloatArray
from matc.reference import FLAT_NORMAL as FLAT
from matc.reference import float32_range, pbr

if TYPE_CHECKING:  # matc.environment's data modules are loaded only when called
    from matc.environment import Prefiltered


@dataclass(frozen=True)
class ImageLight:
    """The environment as the host binds it for one draw."""

    prefiltered: Prefiltered  # the levels as the GPU reads them (`as_uploaded`)
    matrix: FloatArray  # (3, 3) EnvironmentMatrix: eye space -> environment space
    intensity: float  # the environment's intensity (a dynamic one's value)


def as_uploaded(data: Prefiltered) -> Prefiltered:
    """`data` with each level as the data file holds it (RGBA16F: clamped to
    [0, 65504], rounded to half floats) and read back as float32."""
    from matc.environment import blob

    encoded = np.frombuffer(blob.encode(data), dtype="<f2")
    levels, at = [], 0
    for level in data.levels:
        count = level.shape[0] * level.shape[1] * level.shape[2] * 4
        texels = encoded[at : at + count].reshape(*level.shape[:3], 4)
        levels.append(texels[..., :3].astype(np.float32))
        at += count
    return replace(data, levels=tuple(levels))


def view_matrix(scene: Scene, view_rotation: FloatArray | None = None) -> FloatArray:
    """EnvironmentMatrix for a view whose rotation (world to eye, (3, 3)) is
    `view_rotation` (None: the identity, eye = world): its inverse, then the
    environment's rotation about +Y (matc.environment.rotation_matrix)."""
    from matc.environment import rotation_matrix

    assert scene.environment is not None
    turn = rotation_matrix(scene.environment.get("rotation").value[0])
    eye_to_world = np.eye(3) if view_rotation is None else np.asarray(view_rotation).T
    result: FloatArray = turn @ eye_to_world
    return result


def image_light(
    scene: Scene,
    prefiltered: Prefiltered | None = None,
    matrix: FloatArray | None = None,
) -> ImageLight | None:
    """The scene's environment as bound (None where it has none, or its
    intensity is a constant 0: the shaders then write no term): `prefiltered`
    as the build made it (None: matc.environment's defaults, from the cache),
    `matrix` the host's EnvironmentMatrix (None: `view_matrix` at the identity view)."""
    environment = scene.environment
    if environment is None:
        return None
    intensity = environment.get("intensity")
    if not intensity.dynamic and intensity.value[0] == 0.0:
        return None
    if prefiltered is None:
        from matc.environment import prefiltered as prefilter

        prefiltered = prefilter(environment, scene.source_dir or ".")
    chosen = view_matrix(scene) if matrix is None else np.asarray(matrix, dtype=np.float64)
    return ImageLight(as_uploaded(prefiltered), chosen, float(intensity.value[0]))


def term(surface: pbr.Surface, n: FloatArray, v: FloatArray, light: ImageLight) -> FloatArray:
    """The image-based term (N, 3) for unit eye-space n and v (N, 3), rounded
    to the float32 range (an intensity of 1e30 overflows where the GPU's does)."""
    from matc.reference.ibl import split_sum

    # a NaN normal (an infinite normal field) leaves only the emission, as the
    # shaders do (pbr.shade_pbr_lights): any direction serves for its lookup
    finite = np.isfinite(n).all(axis=-1, keepdims=True)
    n = np.where(finite, n, np.array(FLAT))
    n_env, v_env = n @ light.matrix.T, v @ light.matrix.T
    with np.errstate(all="ignore"):
        found = split_sum(surface, n_env, v_env, light.prefiltered, light.intensity)
    return float32_range(found)
