"""The lights of a written scene (`matc.ir.scene.Scene`) in float64: what each
light sends to each shaded point, the ambient term and the view vector, in eye
space. The backends' scene lighting is its 32-bit twin and reads its constants.

The formulas are glTF's KHR_lights_punctual (docs/language.md, "Lights"):

    l = the unit vector towards the light
    radiance = color x intensity x attenuation
    directional: l = direction (normalised), attenuation 1
    point, spot: d = position - p, l = d / |d|,
                 attenuation = window / max(|d|^2, MIN_DISTANCE_SQUARED)
                 window = 1 if range = 0, else clamp(1 - (|d| / range)^4, 0, 1)^2
    spot:        attenuation x s^2, s = clamp((-l . axis - cos(cone))
                 / max(cos(inner) - cos(cone), MIN_CONE_GAP), 0, 1)

A zero-length direction to a light (a directional light's, or d = 0: a light
at the shaded point) takes `matc_normalize_or`'s fallback, the surface normal,
as the seed's light direction does; a spot's zero-length axis is its field's
default, (0, 0, -1). Each product is rounded to the float32 range (+-inf where a
32-bit float overflows), as `matc.reference.blinn_phong` does, so that a huge
intensity overflows where the GPU's does.

`shade_scene` shades a material's main-node fields with them: Blinn-Phong's
per-light term (`matc.reference.blinn_phong_direct`) or pbr's direct term
(`matc.reference.pbr.shade_pbr_lights`), summed over the lights in the order
written, plus the ambient term.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from matc import ir
from matc.ir.scene import LIGHT_KINDS, Light, Scene
from matc.ir.types import FloatArray
from matc.reference import (
    FLAT_NORMAL,
    Fragments,
    _dot,
    blinn_phong_direct,
    float32_range,
    image_light,
    normalize_or,
    pbr,
    pbr_surface,
    reads_view,
    saturate,
    unpack_normal,
)
from matc.reference.image_light import ImageLight

_SPOT_DIRECTION = LIGHT_KINDS["spot"].field("direction")
assert _SPOT_DIRECTION is not None

# A point or spot light at the shaded point: its squared distance is at least
# this (glTF leaves it open), so the radiance stays finite (1e4 x intensity).
MIN_DISTANCE_SQUARED = 1.0e-4
# A spot whose cone equals its inner cone: the fade's width in cosine is at
# least this, a hard edge rather than 0 / 0.
MIN_CONE_GAP = 1.0e-4
# The orthographic camera's one view vector (towards the eye), eye space.
ORTHOGRAPHIC_VIEW = (0.0, 0.0, 1.0)
# A spot's zero-length direction: its field's default (LIGHT_KINDS), -z.
SPOT_AXIS_FALLBACK = _SPOT_DIRECTION.default
# A mesh tangent of zero length: the frame's tangent is +x.
TANGENT_FALLBACK = (1.0, 0.0, 0.0)
# A cotangent frame whose |t|^2 and |b|^2 are both at most this is none: the uv does not
# change across the pixel (or the pixel is a point), and the normal is n.
MIN_FRAME_SQUARED = 1.0e-30
# An HDR output's colour: NaN is 0, then clamped to [0, the largest half float].
HDR_MAX = 65504.0
# Exposure's stops are clamped here, so 2^stops keeps a float32 exponent (and
# the factor is at most float32's largest): the shaders' literal stays finite.
MIN_STOPS, MAX_STOPS = -160.0, 130.0
FLOAT32_MAX = 3.4028234663852886e38


@dataclass(frozen=True)
class Incident:
    """One light at each shaded point: the unit vector towards it and the
    radiance it brings, (N, 3) each."""

    l: FloatArray  # noqa: E741 - the formula's name
    radiance: FloatArray


def field_value(light: Light, name: str) -> FloatArray:
    """A light field's value (written or the kind's default), as float64."""
    return np.asarray(light.get(name).value, dtype=np.float64)


def range_window(distance_squared: FloatArray, reach: float) -> FloatArray:
    """glTF's smooth end of a light's reach: clamp(1 - (d / range)^4, 0, 1)^2,
    written with d^2 (no square root); 1 everywhere when range is 0."""
    if reach <= 0.0:
        return np.ones_like(distance_squared)
    with np.errstate(all="ignore"):
        ratio = distance_squared / (reach * reach)
        window = np.clip(1.0 - ratio * ratio, 0.0, 1.0)
    result: FloatArray = window * window
    return result


def spot_factor(l: FloatArray, axis: FloatArray, cone: float, inner: float) -> FloatArray:  # noqa: E741
    """s^2 (N, 1): 1 inside the inner cone, 0 outside the cone, glTF's fade
    between (linear in the cosine, then squared). `axis` is the spot's unit
    direction (where it points), `l` the unit vector towards the light."""
    cos_outer = math.cos(math.radians(cone))
    cos_inner = math.cos(math.radians(inner))
    scale = 1.0 / max(cos_inner - cos_outer, MIN_CONE_GAP)
    with np.errstate(all="ignore"):
        s = np.clip((_dot(-l, axis) - cos_outer) * scale, 0.0, 1.0)
    result: FloatArray = s * s
    return result


def incident(light: Light, position: FloatArray | None, n: FloatArray) -> Incident:
    """What `light` sends to each point at `position` (eye space, (N, 3); None
    for a scene of directional lights only) with unit normal `n`."""
    r = float32_range
    colour = r(field_value(light, "color") * field_value(light, "intensity"))
    if light.kind == "directional":
        l = normalize_or(np.broadcast_to(field_value(light, "direction"), n.shape), n)  # noqa: E741
        return Incident(l, np.array(np.broadcast_to(colour, n.shape)))
    if position is None:
        raise ValueError(f"light {light.name} ({light.kind}) needs the shaded points' position")
    d = r(field_value(light, "position") - position)
    distance_squared = _dot(d, d)
    l = normalize_or(d, n)  # noqa: E741 - d = 0: the light is at the point, l = n
    reach = float(field_value(light, "range")[0])
    attenuation = range_window(distance_squared, reach) / np.maximum(
        distance_squared, MIN_DISTANCE_SQUARED
    )
    if light.kind == "spot":
        # a zero-length axis is the field's default, straight ahead (the folded
        # constant needs no normal to fall back on)
        axis = normalize_or(
            np.broadcast_to(field_value(light, "direction"), n.shape),
            np.array(SPOT_AXIS_FALLBACK),
        )
        cone, inner = float(field_value(light, "cone")[0]), float(field_value(light, "inner")[0])
        attenuation = attenuation * spot_factor(l, axis, cone, inner)
    return Incident(l, r(colour * r(attenuation)))


def incidents(scene: Scene, position: FloatArray | None, n: FloatArray) -> list[Incident]:
    """Every light of the scene at each point, in the order written."""
    return [incident(light, position, n) for light in scene.lights]


def ambient_colour(scene: Scene) -> FloatArray | None:
    """The ambient term's linear RGB, or None where the scene has none (a
    constant 0: no term at all, as the shaders write none)."""
    ambient = scene.ambient
    if not ambient.dynamic and all(c == 0.0 for c in ambient.value):
        return None
    return np.asarray(np.broadcast_to(np.asarray(ambient.value, dtype=np.float64), (3,)))


def view_vector(scene: Scene, fragments: Fragments, n: FloatArray) -> FloatArray:
    """The unit vector towards the eye: the orthographic camera's one
    direction, or the perspective camera's -p normalised (the fragments'
    view_dir where they give no position), the normal where that is zero (at
    the eye), as the shaders compute it from EyePosition."""
    if scene.camera == "orthographic":
        return np.array(np.broadcast_to(ORTHOGRAPHIC_VIEW, n.shape), dtype=np.float64)
    towards_eye = fragments.view_dir if fragments.position is None else -fragments.position
    return normalize_or(float32_range(towards_eye), n)


def blinn_phong_scene(
    diffuse: FloatArray,
    specular: FloatArray | None,
    shininess: FloatArray | None,
    n: FloatArray,
    v: FloatArray | None,
    lights: Sequence[Incident],
    ambient: FloatArray | None,
) -> FloatArray:
    """ambient x diffuse, plus each light's Blinn-Phong term, in order."""
    r = float32_range
    total = np.zeros_like(diffuse) if ambient is None else r(r(ambient) * diffuse)
    for light in lights:
        direct = blinn_phong_direct(light.radiance, diffuse, specular, shininess, n, light.l, v)
        total = r(total + direct)
    return total


def shade_scene(
    material: ir.Material,
    main: dict[str, FloatArray],
    fragments: Fragments,
    scene: Scene,
    image: ImageLight | None = None,
) -> FloatArray:
    """The lit colour (N, 3) of a lit material's main-node fields in `scene`,
    before the exposure, the output stage and the final clamp. A pbr material
    in a scene with an environment is lit by `image` (the environment as the
    host binds it; None: none is written, its intensity being 0) in place of
    the uniform ambient term."""
    n = eye_normal(main, fragments, "normal" in dict(material.outputs), scene)
    view = reads_view(material)
    v = view_vector(scene, fragments, n) if view else None
    lights = incidents(scene, fragments.position, n)
    ambient = ambient_colour(scene)
    if material.shading == "pbr":
        assert v is not None
        incident_pairs = [(light.l, light.radiance) for light in lights]
        surface = pbr_surface(main)
        if scene.environment is None:
            return pbr.shade_pbr_lights(surface, n, v, incident_pairs, ambient)
        lit_by = None if image is None else image_light.term(surface, n, v, image)
        return pbr.shade_pbr_lights(surface, n, v, incident_pairs, None, lit_by)
    specular = main["specular"] if view else None
    shininess = main["shininess"] if view else None
    return blinn_phong_scene(main["color"], specular, shininess, n, v, lights, ambient)


def eye_normal(
    main: dict[str, FloatArray], fragments: Fragments, normal_map: bool, scene: Scene
) -> FloatArray:
    """The unit normal in eye space: the interpolated normal, or a normal map's
    texel (matc_unpack_normal) turned by the tangent frame, t x + b y + n z,
    normalised (n where that is zero): the mesh's frame where the scene's mesh
    has tangents (`mesh_frame`), else the derivatives' (`cotangent_frame`)."""
    n = normalize_or(float32_range(fragments.normal), np.array(FLAT_NORMAL))
    if not normal_map:
        return n
    texel = unpack_normal(main["normal"])
    if "tangent" in scene.mesh.attributes:
        if fragments.tangent is None:
            raise ValueError("a normal map on a mesh with tangents needs the fragments' tangent")
        t, b = mesh_frame(n, fragments.tangent)
    else:
        if fragments.derivatives is None:
            raise ValueError("a normal map without mesh tangents needs the fragments' derivatives")
        d = fragments.derivatives
        t, b = cotangent_frame(n, d[:, 0:3], d[:, 3:6], d[:, 6:8], d[:, 8:10])
    with np.errstate(all="ignore"):
        turned = float32_range(t * texel[..., :1] + b * texel[..., 1:2] + n * texel[..., 2:3])
    no_frame = ((t == 0.0) & (b == 0.0)).all(axis=-1, keepdims=True)
    return np.where(no_frame, n, normalize_or(turned, n))


def mesh_frame(n: FloatArray, tangent: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The mesh's tangent frame at a point: t its tangent normalised (+x where
    it is zero), b = (n x t) times the bitangent's sign (tangent's w)."""
    t = normalize_or(float32_range(tangent[..., :3]), np.array(TANGENT_FALLBACK))
    b: FloatArray = np.cross(n, t) * tangent[..., 3:4]
    return t, b


def exposure_factor(scene: Scene) -> float:
    """2^exposure (the scene's stops, at the value written where it is
    dynamic), kept within float32's range as the shaders' literal is."""
    stops = min(max(scene.exposure.value[0], MIN_STOPS), MAX_STOPS)
    return float(min(2.0**stops, FLOAT32_MAX))


def exposed(colour: FloatArray, scene: Scene) -> FloatArray:
    """The lit colour times 2^exposure, before the output stage (every shading
    model; a constant 0 writes no factor, and 2^0 = 1 changes nothing). The
    product is rounded to the float32 range, so a bright colour times 2^20 can
    overflow where the GPU's does (the stage then sanitises it)."""
    if not scene.exposure.dynamic and scene.exposure.value[0] == 0.0:
        return colour
    with np.errstate(all="ignore"):
        return float32_range(colour * exposure_factor(scene))


def finish(colour: FloatArray, alpha: FloatArray, scene: Scene) -> FloatArray:
    """The output (N, 4): LDR saturated to [0, 1] (matc_saturate); HDR NaN as 0,
    the colour clamped to [0, HDR_MAX] and alpha to [0, 1]."""
    rgba = np.concatenate([colour, alpha], axis=-1)
    if not scene.output.hdr:
        return saturate(rgba)
    clean = np.where(np.isnan(rgba), 0.0, rgba)
    high = np.array([HDR_MAX, HDR_MAX, HDR_MAX, 1.0])
    result: FloatArray = np.clip(clean, 0.0, high)
    return result


def cotangent_frame(
    n: FloatArray,
    dp_dx: FloatArray,
    dp_dy: FloatArray,
    duv_dx: FloatArray,
    duv_dy: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """The tangent and bitangent (N, 3) a mesh without tangents is lit through:
    Schüler's cotangent frame from the screen-space derivatives of the eye
    position and the uv, both scaled by one factor, so the longer is unit and
    the frame keeps its shape. Where the uv does not change across the pixel
    (|t|^2 and |b|^2 at most MIN_FRAME_SQUARED) the frame is 0, which leaves
    the normal n itself (`eye_normal` takes n there, as the shaders do)."""
    r = float32_range
    with np.errstate(all="ignore"):
        dp2_perp = r(np.cross(dp_dy, n))
        dp1_perp = r(np.cross(n, dp_dx))
        t = r(dp2_perp * duv_dx[..., :1] + dp1_perp * duv_dy[..., :1])
        b = r(dp2_perp * duv_dx[..., 1:2] + dp1_perp * duv_dy[..., 1:2])
        size2 = np.maximum(_dot(t, t), _dot(b, b))
        usable = size2 > MIN_FRAME_SQUARED
        scale = np.where(usable, 1.0 / np.sqrt(np.where(usable, size2, 1.0)), 0.0)
    return t * scale, b * scale
