"""The built-in `studio` environment: an analytic radiance in float64.

Everything here is smooth and bounded (largest radiance 24.3, at the key
light's centre), so the GGX prefilter converges at modest sample counts and a
mirror sphere reads as a photo studio: a soft gradient from a warm floor
through a bright horizon to a cool ceiling, three rectangular soft boxes
and a small round key light. Exact definition (d a unit direction, +Y up,
smoothstep(e0, e1, x) the cubic Hermite step, clamped):

    background(d) = mix(HORIZON, CEILING, smoothstep(0, 0.6, d.y))   where d.y >= 0
                    mix(HORIZON, FLOOR, smoothstep(0, 0.3, -d.y))    where d.y < 0
    box(d)        = RADIANCE x w(|x| - half_width) x w(|y| - half_height)
                    where d.c > 0, (x, y) = the gnomonic coordinates of d on the
                    box's plane (d / (d.c) projected on its axes u and v = c x u),
                    w(e) = 1 - smoothstep(-SOFT, SOFT, e)
    key(d)        = KEY_RADIANCE x smoothstep(cos(r + SOFT_KEY), cos(r - SOFT_KEY), d.k)
    studio(d)     = background(d) + sum of box(d) + key(d)

with the constants below.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from matc.ir.types import FloatArray

FLOOR = (0.20, 0.16, 0.12)  # warm, dark
HORIZON = (0.60, 0.58, 0.55)
CEILING = (0.30, 0.36, 0.45)  # cool


@dataclass(frozen=True)
class SoftBox:
    centre: tuple[float, float, float]  # the box's direction (normalised on use)
    up: tuple[float, float, float]  # its u axis before orthogonalisation
    half_width: float  # along u, on the plane at distance 1
    half_height: float  # along v = c x u
    radiance: tuple[float, float, float]


SOFT = 0.08  # the boxes' edge width on the plane at distance 1
BOXES = (
    SoftBox((0.0, 1.0, -0.3), (1.0, 0.0, 0.0), 0.55, 0.35, (4.0, 4.0, 4.0)),  # overhead
    SoftBox((-0.9, 0.25, 0.35), (0.0, 1.0, 0.0), 0.6, 0.15, (6.0, 5.8, 5.5)),  # left strip
    SoftBox((0.8, 0.1, -0.6), (0.0, 1.0, 0.0), 0.35, 0.3, (2.0, 2.2, 2.6)),  # right fill
)
KEY_DIRECTION = (0.5, 0.6, 0.62)
KEY_RADIUS = math.radians(6.0)
SOFT_KEY = math.radians(2.0)
KEY_RADIANCE = (24.0, 22.0, 19.0)


def _unit(vector: tuple[float, float, float] | FloatArray) -> FloatArray:
    v = np.asarray(vector, dtype=np.float64)
    result: FloatArray = v / np.linalg.norm(v)
    return result


def _dot(directions: FloatArray, axis: FloatArray) -> FloatArray:
    """directions (n, 3) . axis (3,), componentwise (a third of matmul's time
    for three columns)."""
    result: FloatArray = (
        directions[:, 0] * axis[0] + directions[:, 1] * axis[1] + directions[:, 2] * axis[2]
    )
    return result


def smoothstep(edge0: float, edge1: float, x: FloatArray) -> FloatArray:
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    result: FloatArray = t * t * (3.0 - 2.0 * t)
    return result


def background(directions: FloatArray) -> FloatArray:
    y = directions[:, 1:2]
    up = smoothstep(0.0, 0.6, y)
    down = smoothstep(0.0, 0.3, -y)
    horizon = np.asarray(HORIZON)
    above = horizon + (np.asarray(CEILING) - horizon) * up
    below = horizon + (np.asarray(FLOOR) - horizon) * down
    result: FloatArray = np.where(y >= 0.0, above, below)
    return result


def box(b: SoftBox, directions: FloatArray) -> FloatArray:
    c = _unit(b.centre)
    up = np.asarray(b.up, dtype=np.float64)
    u = _unit(up - c * float(up @ c))
    v = np.cross(c, u)
    facing = _dot(directions, c)
    safe = np.where(facing > 1e-6, facing, 1.0)
    x, y = _dot(directions, u) / safe, _dot(directions, v) / safe
    edge_x = 1.0 - smoothstep(-SOFT, SOFT, np.abs(x) - b.half_width)
    edge_y = 1.0 - smoothstep(-SOFT, SOFT, np.abs(y) - b.half_height)
    weight = np.where(facing > 1e-6, edge_x * edge_y, 0.0)
    result: FloatArray = weight[:, None] * np.asarray(b.radiance)
    return result


def key(directions: FloatArray) -> FloatArray:
    cosine = _dot(directions, _unit(KEY_DIRECTION))
    weight = smoothstep(math.cos(KEY_RADIUS + SOFT_KEY), math.cos(KEY_RADIUS - SOFT_KEY), cosine)
    result: FloatArray = weight[:, None] * np.asarray(KEY_RADIANCE)
    return result


def radiance(directions: FloatArray) -> FloatArray:
    """The studio's radiance (n, 3) at unit directions (n, 3), float64."""
    total = background(directions) + key(directions)
    for b in BOXES:
        total = total + box(b, directions)
    return total


def definition_sha256() -> str:
    """A digest of the definition (its constants), the cache's key for the studio."""
    text = repr(
        (
            FLOOR,
            HORIZON,
            CEILING,
            SOFT,
            BOXES,
            KEY_DIRECTION,
            KEY_RADIUS,
            SOFT_KEY,
            KEY_RADIANCE,
            "studio-1",
        )
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
