"""Generate examples/environments/sky.hdr: a small equirectangular sky.

Run ``python examples/environments/make_sky.py`` (from any directory). A
128 x 64 Radiance RGBE image (imagecodecs' encoder, the library matc reads
.hdr files with): a blue sky brightening to a warm horizon, a low sun (a disc
of radiance ~40, 5 degrees across, at azimuth 60 degrees, elevation 25) and a
darker ground. The image is computed, not drawn: the same bytes every run.
Its mapping is matc.environment.files': the top row looks up (+Y), the centre
column along -Z, u growing towards +X.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

WIDTH, HEIGHT = 128, 64
SUN_AZIMUTH, SUN_ELEVATION, SUN_RADIUS = 60.0, 25.0, 2.5  # degrees
SUN_RADIANCE = (40.0, 34.0, 26.0)
OUT = Path(__file__).resolve().parent / "sky.hdr"

Array = npt.NDArray[np.float64]


def directions() -> Array:
    """(HEIGHT, WIDTH, 3): each texel centre's direction."""
    u = (np.arange(WIDTH) + 0.5) / WIDTH
    v = (np.arange(HEIGHT) + 0.5) / HEIGHT
    phi, theta = np.meshgrid(2.0 * math.pi * (u - 0.5), math.pi * v)
    return np.stack(
        [np.sin(phi) * np.sin(theta), np.cos(theta), -np.cos(phi) * np.sin(theta)], axis=-1
    )


def sun_direction() -> Array:
    a, e = math.radians(SUN_AZIMUTH), math.radians(SUN_ELEVATION)
    return np.array([math.sin(a) * math.cos(e), math.sin(e), -math.cos(a) * math.cos(e)])


def radiance(d: Array) -> Array:
    up = d[..., 1:2]
    zenith, horizon = np.array([0.15, 0.3, 0.8]), np.array([1.0, 0.75, 0.5])
    sky = horizon + (zenith - horizon) * np.sqrt(np.clip(up, 0.0, 1.0))
    ground = np.array([0.12, 0.1, 0.08]) * (1.0 + up)  # darker straight down
    colour = np.where(up >= 0.0, sky, ground)
    sun = np.degrees(np.arccos(np.clip(d @ sun_direction(), -1.0, 1.0))) <= SUN_RADIUS
    result: Array = np.where(sun[..., None], np.array(SUN_RADIANCE), colour)
    return result


def main() -> None:
    import imagecodecs

    image = radiance(directions()).astype(np.float32)
    OUT.write_bytes(imagecodecs.rgbe_encode(image))


if __name__ == "__main__":
    main()
