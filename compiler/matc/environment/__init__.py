"""A scene's environment as image-based light (`environment:` in a scene).

The build-time data behind pbr's image-based light: the source's radiance
(the built-in `studio` or an equirectangular `.hdr`/`.exr` file), a GGX
prefiltered cube map (the specular lobe, Karis's split sum) and order-2
spherical harmonics of the irradiance (the diffuse lobe), cached on disk,
and the data file a build writes beside the shaders.

    studio.py     the built-in procedural studio (float64, analytic)
    files.py      reading an equirectangular .hdr / .exr and looking it up
    sources.py    an Environment as a Source: its radiance and its cache key
    cube.py       cube-map faces (GL orientation), solid angles, seamless lookup
    prefilter.py  the GGX mip chain (filtered importance sampling)
    harmonics.py  SH2 projection and the irradiance's evaluation
    cache.py      the on-disk cache (MATC_CACHE_DIR)
    blob.py       SCENE.environment.bin (RGBA16F) and its manifest layout

This module holds the tables the shaders read (the SH basis, the lod mapping,
the defaults) and the entry points; numpy is imported only by the modules the
entry points call, so a build without an environment never loads it.
Directions are in environment space: +Y up, the equirectangular image's
centre column looking along -Z (see files.py), GL's cube-map faces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

    from matc.ir.scene import Environment
    from matc.ir.types import FloatArray

    Float32Array = npt.NDArray[np.float32]

# ---- the defaults (chosen by bench/ibl.py's measurements: see docs/language.md) ----
DEFAULT_SIZE = 64  # the cube map's face size at mip 0, texels
DEFAULT_SAMPLES = 64  # GGX importance samples per texel of each prefiltered mip
SMALLEST_FACE = 4  # the chain's last (roughest) mip's face size
PREFILTER_VERSION = 4  # part of the cache key: bump when the prefilter's output changes


class EnvironmentError(Exception):  # noqa: A001 - the seam's name; not OSError's alias
    """An environment that cannot be used: `code` is E073-E075, `message` names
    the file and what is wrong (the scene's resolver reports it at the
    environment's span)."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


def mip_levels(size: int) -> int:
    """How many mips a chain of face `size` has: from `size` down to
    SMALLEST_FACE (or 1 for a smaller cube), halving."""
    smallest = min(SMALLEST_FACE, size)
    return int(math.log2(size // smallest)) + 1


def specular_lod(roughness: float, levels: int) -> float:
    """The mip level a perceptual roughness reads (the one formula the shaders
    write: clamp(roughness, 0, 1) x (levels - 1)); mip m was prefiltered at
    roughness m / (levels - 1)."""
    return min(max(roughness, 0.0), 1.0) * (levels - 1)


def level_roughness(level: int, levels: int) -> float:
    """The perceptual roughness mip `level` holds (specular_lod's inverse)."""
    return level / (levels - 1) if levels > 1 else 0.0


# ---- order-2 spherical harmonics: the basis the shaders and the reference read ----


@dataclass(frozen=True)
class SHTerm:
    """One real SH basis function: constant x the polynomial, a sum of
    monomials (coefficient, axes) in the unit direction's x, y, z (axes
    indices 0, 1, 2; () is 1)."""

    name: str  # Y_l^m
    band: int  # l
    constant: float
    monomials: tuple[tuple[float, tuple[int, ...]], ...]


_PI = math.pi
SH_BASIS: tuple[SHTerm, ...] = (
    SHTerm("Y00", 0, 0.5 * math.sqrt(1.0 / _PI), ((1.0, ()),)),
    SHTerm("Y1-1", 1, math.sqrt(3.0 / (4.0 * _PI)), ((1.0, (1,)),)),
    SHTerm("Y10", 1, math.sqrt(3.0 / (4.0 * _PI)), ((1.0, (2,)),)),
    SHTerm("Y11", 1, math.sqrt(3.0 / (4.0 * _PI)), ((1.0, (0,)),)),
    SHTerm("Y2-2", 2, 0.5 * math.sqrt(15.0 / _PI), ((1.0, (0, 1)),)),
    SHTerm("Y2-1", 2, 0.5 * math.sqrt(15.0 / _PI), ((1.0, (1, 2)),)),
    SHTerm("Y20", 2, 0.25 * math.sqrt(5.0 / _PI), ((3.0, (2, 2)), (-1.0, ()))),
    SHTerm("Y21", 2, 0.5 * math.sqrt(15.0 / _PI), ((1.0, (0, 2)),)),
    SHTerm("Y22", 2, 0.25 * math.sqrt(15.0 / _PI), ((1.0, (0, 0)), (-1.0, (1, 1)))),
)
# Ramamoorthi & Hanrahan's cosine-lobe convolution per band, divided by pi:
# Prefiltered.sh holds the irradiance over pi (the radiance a white Lambert
# surface reflects), so a uniform environment of radiance L gives exactly L.
SH_COSINE_LOBE: tuple[float, ...] = (1.0, 2.0 / 3.0, 1.0 / 4.0)


@dataclass(frozen=True)
class Prefiltered:
    """An environment ready for the shaders, in environment space.

    levels: per mip, largest first, a float32 (6, s, s, 3) array: faces +X, -X,
        +Y, -Y, +Z, -Z in GL's orientation, rows from t = 0; mip m holds the
        GGX lobe (N = V = R) at perceptual roughness m / (len(levels) - 1).
    sh: float64 (9, 3), SH_BASIS order: the irradiance over pi,
        E(n) / pi = max(sum_k sh[k] Y_k(n), 0).
    """

    levels: tuple[Float32Array, ...]
    sh: FloatArray
    source: str  # "studio" or the file path as the scene wrote it
    source_sha256: str  # of the file's bytes, or of the studio's definition
    size: int
    samples: int

    @property
    def level_count(self) -> int:
        return len(self.levels)


def prefiltered(
    environment: Environment,
    source_dir: str | None,
    *,
    size: int = DEFAULT_SIZE,
    samples: int = DEFAULT_SAMPLES,
) -> Prefiltered:
    """The environment prefiltered (from the on-disk cache where it holds the
    same source bytes and parameters; bit-identical either way). Raises
    EnvironmentError (E073-E075) for a file that cannot be used."""
    from matc.environment import cache, sources

    return cache.prefiltered(sources.source_of(environment, source_dir), size, samples)


def radiance(
    environment: Environment, source_dir: str | None, directions: FloatArray
) -> FloatArray:
    """The source's own radiance (n, 3) float64 at unit `directions` (n, 3) in
    environment space: intensity 1, rotation 0 (the scene's intensity and
    rotation are the caller's: `rotation_matrix`)."""
    from matc.environment import sources

    return sources.source_of(environment, source_dir).radiance(directions)


def rotation_matrix(degrees: float) -> FloatArray:
    """World (eye, with the view's rotation undone) to environment space for
    an environment turned `degrees` about +Y: a feature at environment
    direction e is seen at R_y(degrees) e, so this is R_y(-degrees)."""
    import numpy as np

    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    result: FloatArray = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    return result


def environment_files(scene_name: str, data: Prefiltered) -> dict[str, bytes]:
    """The data files a build writes beside the shaders: {SCENE.environment.bin: bytes}."""
    from matc.environment import blob

    return {blob.file_name(scene_name): blob.encode(data)}


def environment_layout(data: Prefiltered, scene_name: str | None = None) -> dict[str, object]:
    """The manifest's description of the data file (blob.layout)."""
    from matc.environment import blob

    return blob.layout(data, scene_name)
