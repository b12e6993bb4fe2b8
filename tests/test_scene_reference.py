"""The float64 reference of written scenes (matc.reference.lights): each light
kind's formula against hand-computed values, several lights summing, the
ambient term, the cameras, the outputs, and the stiff cases (a light at the
shaded point, a huge intensity, grazing light, a huge shininess, a zero
normal) staying finite. The GPU's draws against it are
tests/test_scene_reference_gpu.py's.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from matc import ir
from matc.driver import CompileOptions, compile_source
from matc.ir.scene import Environment, Light, Scene, SceneOutput, SceneValue
from matc.ir.shading import OutputStage
from matc.reference import Fragments, colour, image_light, shade
from matc.reference import Scene as Host
from matc.reference import lights as L
from matc.syntax.source import Source

UP = (0.0, 0.0, 1.0)


def material(text: str) -> ir.TypedMaterial:
    compiled = compile_source(Source("t.mat", text), CompileOptions(check_files=False))
    assert compiled.ok, compiled.diagnostics
    return compiled.builds[0].material


def lambert(color: str = "vec3(1.0)", extra: str = "") -> ir.TypedMaterial:
    """A Blinn-Phong material without a highlight: colour x radiance x n.l."""
    return material(f"material M {{ output {{ color = {color}\n{extra} }} }}")


GLOSSY_TEXT = (
    "material G { output { color = vec3(0.5, 0.25, 0.125)\nspecular = vec3(0.5)\nshininess = 32 } }"
)
PBR_TEXT = (
    "material P { shading pbr\noutput { base_color = vec3(0.8, 0.5, 0.2)\n"
    "metallic = 0.25\nroughness = 0.4 } }"
)
GLOSSY, PBR = material(GLOSSY_TEXT), material(PBR_TEXT)


def light(name: str, kind: str, **values: tuple[float, ...] | float) -> Light:
    written = tuple(
        (field, SceneValue(value if isinstance(value, tuple) else (value,)))
        for field, value in values.items()
    )
    return Light(name, kind, written)


def scene(*lights: Light, ambient: float = 0.0, **options: object) -> Scene:
    return Scene("S", lights, SceneValue((ambient,) * 3), **options)  # type: ignore[arg-type]


def rgb(m: ir.TypedMaterial, s: Scene, count: int = 1, **fragments: object) -> np.ndarray:
    frags = Fragments.make(count, **fragments)  # type: ignore[arg-type]
    rgba, _ = shade(m, frags, Host(scene=s))
    return rgba[:, :3]


def at_origin(l: Light) -> L.Incident:  # noqa: E741
    """The light at a point at the origin with normal +z."""
    return L.incident(l, np.zeros((1, 3)), np.array([UP]))


# ---- each kind, by hand ----


def test_a_point_light_at_distance_2_with_intensity_4_brings_its_colour() -> None:
    lamp = light("a", "point", position=(0.0, 0.0, 2.0), color=(0.5, 0.25, 1.0), intensity=4.0)
    got = at_origin(lamp)
    np.testing.assert_allclose(got.radiance, [[0.5, 0.25, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(got.l, [UP])
    # through a Lambert material at n.l = 1: the colour itself
    lit = rgb(lambert(), scene(lamp), position=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(lit, [[0.5, 0.25, 1.0]], rtol=1e-12)


def test_a_point_light_falls_off_as_the_inverse_square() -> None:
    for distance in (0.5, 1.0, 3.0, 10.0):
        lamp = light("a", "point", position=(0.0, distance, 0.0), intensity=2.0)
        np.testing.assert_allclose(at_origin(lamp).radiance, [[2.0 / distance**2] * 3])


@pytest.mark.parametrize(
    ("distance", "reach", "window"),
    [
        (2.0, 4.0, (1.0 - (2.0 / 4.0) ** 4) ** 2),  # 225 / 256
        (1.0, 2.0, (15.0 / 16.0) ** 2),
        (3.9, 4.0, (1.0 - (3.9 / 4.0) ** 4) ** 2),
        (4.0, 4.0, 0.0),  # at the range: nothing
        (5.0, 4.0, 0.0),  # past it: nothing
        (100.0, 0.0, 1.0),  # range 0: no end
    ],
)
def test_the_range_window_is_gltfs(distance: float, reach: float, window: float) -> None:
    lamp = light("a", "point", position=(distance, 0.0, 0.0), range=reach)
    expected = window / distance**2
    np.testing.assert_allclose(at_origin(lamp).radiance, [[expected] * 3], rtol=1e-12, atol=0)


def spot_at(angle: float, cone: float = 30.0, inner: float = 10.0) -> float:
    """A spot 1 above the origin pointing `angle` degrees off straight down:
    the radiance at the origin (intensity 1, so the distance's 1 is 1)."""
    a = math.radians(angle)
    spot = light(
        "s",
        "spot",
        position=UP,
        direction=(math.sin(a), 0.0, -math.cos(a)),
        cone=cone,
        inner=inner,
    )
    return float(at_origin(spot).radiance[0, 0])


def test_a_spot_is_full_inside_its_inner_cone_and_dark_outside_its_cone() -> None:
    assert spot_at(0.0) == pytest.approx(1.0)
    assert spot_at(9.9) == pytest.approx(1.0)
    assert spot_at(30.0) == pytest.approx(0.0, abs=1e-12)
    assert spot_at(45.0) == 0.0
    assert spot_at(179.0) == 0.0


def test_a_spot_fades_as_gltfs_between_its_cones() -> None:
    cos_o, cos_i = math.cos(math.radians(30.0)), math.cos(math.radians(10.0))
    for angle in (12.0, 20.0, 28.0):
        s = (math.cos(math.radians(angle)) - cos_o) / (cos_i - cos_o)
        assert spot_at(angle) == pytest.approx(s * s, rel=1e-12)
    # monotone from the inner cone to the cone
    values = [spot_at(a) for a in np.linspace(10.0, 30.0, 41)]
    assert all(b <= a for a, b in zip(values, values[1:], strict=False))


def test_a_spot_whose_cone_is_its_inner_cone_has_a_hard_edge() -> None:
    assert spot_at(19.9, cone=20.0, inner=20.0) == pytest.approx(1.0)
    assert spot_at(20.1, cone=20.0, inner=20.0) == 0.0
    # cone 0 lights nothing (even straight down: (1 - 1) / the gap is 0)
    assert spot_at(0.0, cone=0.0, inner=0.0) == 0.0


def test_a_directional_light_is_the_same_everywhere() -> None:
    sun = light("sun", "directional", direction=(0.0, 3.0, 4.0), color=(1.0, 0.5, 0.25))
    points = np.array([[0.0, 0.0, 0.0], [100.0, -5.0, 3.0]])
    got = L.incident(sun, points, np.array([UP, UP]))
    np.testing.assert_allclose(got.l, [[0.0, 0.6, 0.8]] * 2)
    np.testing.assert_allclose(got.radiance, [[1.0, 0.5, 0.25]] * 2)
    # Lambert: colour x n.l
    np.testing.assert_allclose(rgb(lambert(), scene(sun)), [[0.8, 0.4, 0.2]], rtol=1e-12)


def test_a_zero_length_direction_is_the_normal() -> None:
    """matc_normalize_or's fallback, as the seed's LightDirStatic: fully lit."""
    sun = light("sun", "directional", direction=(0.0, 0.0, 0.0))
    n = np.array([[0.0, 0.6, 0.8]])
    np.testing.assert_allclose(L.incident(sun, None, n).l, n)


def test_two_lights_sum() -> None:
    a = light("a", "point", position=(1.0, 0.0, 1.0), color=(0.2, 0.1, 0.0), intensity=0.5)
    b = light("b", "directional", direction=(0.0, 1.0, 1.0), color=(0.0, 0.1, 0.2))
    c = light("c", "spot", position=(0.0, 0.0, 2.0), cone=40.0, intensity=0.3)
    position = np.array([[0.1, -0.2, 0.0], [0.3, 0.1, -0.5]])
    normal = np.array([[0.0, 0.3, 1.0], [0.2, 0.0, 1.0]])
    for m in (GLOSSY, PBR):
        args = {"count": 2, "position": position, "normal": normal}
        alone = [rgb(m, scene(x), **args) for x in (a, b, c)]  # type: ignore[arg-type]
        together = rgb(m, scene(a, b, c), **args)  # type: ignore[arg-type]
        np.testing.assert_allclose(together, sum(alone), rtol=1e-12)
        assert (together < 1.0).all()  # the sum is not the saturate's


def test_ambient_adds_ambient_times_diffuse_to_blinn_phong() -> None:
    color = "vec3(0.5, 0.25, 1.0)"
    np.testing.assert_allclose(
        rgb(lambert(color), scene(ambient=0.1)), [[0.05, 0.025, 0.1]], rtol=1e-12
    )
    assert (rgb(lambert(color), scene()) == 0.0).all()  # no light, no ambient: black


def test_a_scene_written_as_the_seeds_shades_as_the_seeds() -> None:
    """One directional light towards +z, white, intensity 1, ambient 0.2: the
    seed's default uniforms, on both lit models (one formula, two entries)."""
    seed = scene(light("sun", "directional", direction=UP), ambient=0.2)
    rng = np.random.default_rng(3)
    normal = rng.normal(size=(64, 3))
    view = rng.normal(size=(64, 3))
    for m in (GLOSSY, PBR, lambert("vec3(0.3, 0.6, 0.9)")):
        frags = Fragments.make(64, normal=normal, view_dir=view, light_dir=UP)
        written, _ = shade(m, frags, Host(scene=seed))
        default, _ = shade(m, frags, Host())
        np.testing.assert_allclose(written, default, rtol=1e-12, atol=1e-15)


def test_an_orthographic_camera_looks_along_z() -> None:
    sun = light("sun", "directional", direction=(0.0, 0.6, 0.8))
    far_off = {"position": (3.0, 2.0, -4.0), "view_dir": (-3.0, -2.0, 4.0)}
    ortho = rgb(GLOSSY, scene(sun, camera="orthographic"), **far_off)  # type: ignore[arg-type]
    straight = rgb(GLOSSY, scene(sun), view_dir=UP)
    np.testing.assert_allclose(ortho, straight, rtol=1e-12)
    perspective = rgb(GLOSSY, scene(sun), **far_off)  # type: ignore[arg-type]
    assert np.abs(perspective - ortho).max() > 1e-3  # the highlight moved


def test_unlit_ignores_lights() -> None:
    m = material("material U { shading unlit\noutput { color = vec3(0.25) } }")
    lamp = light("a", "point", position=UP, intensity=100.0)
    np.testing.assert_allclose(rgb(m, scene(lamp, ambient=0.5), position=(0, 0, 0)), [[0.25] * 3])


# ---- outputs ----


def test_hdr_keeps_colours_above_1_and_clamps_at_the_half_float_limit() -> None:
    lamp = light("a", "point", position=(0.0, 0.0, 1.0), intensity=3.0)
    hdr = scene(lamp, output=SceneOutput(hdr=True))
    np.testing.assert_allclose(rgb(lambert(), hdr, position=(0, 0, 0)), [[3.0] * 3])
    np.testing.assert_allclose(rgb(lambert(), scene(lamp), position=(0, 0, 0)), [[1.0] * 3])
    huge = replace(hdr, lights=(replace(lamp, values=(("intensity", SceneValue((1e30,))),)),))
    assert (rgb(lambert(), huge, position=(0, 0, 0)) == L.HDR_MAX).all()


def test_an_output_without_alpha_discards_nothing_and_writes_alpha_1() -> None:
    m = material("material C { blend masked(0.5)\noutput { color = vec3(1.0)\nalpha = 0.25 } }")
    sun = light("sun", "directional")
    frags = Fragments.make(1)
    rgba, kept = shade(m, frags, Host(scene=scene(sun)))
    assert not kept.any()
    rgba, kept = shade(m, frags, Host(scene=scene(sun, output=SceneOutput(alpha=False))))
    assert kept.all() and rgba[0, 3] == 1.0


# ---- stiff cases: finite, and continuous where the formula is ----

STIFF = {
    "light at the point": light("a", "point", position=(0.0, 0.0, 0.0), intensity=1.0),
    "huge intensity": light("a", "point", position=(0.0, 0.0, 1.0), intensity=1e30),
    "huge sun": light("sun", "directional", intensity=1e30),
    "grazing light": light("sun", "directional", direction=(1.0, 0.0, 1e-7)),
    "light behind": light("sun", "directional", direction=(0.0, 0.0, -1.0)),
    "spot cone = inner": light("s", "spot", position=UP, cone=10.0, inner=10.0),
}
STIFF_TEXTS = {
    "glossy": GLOSSY_TEXT,
    "shininess 1e6": "material H { output { color = vec3(0.5)\nspecular = vec3(1.0)\n"
    "shininess = 1000000 } }",
    "pbr": PBR_TEXT,
    "pbr roughness 0": "material Q { shading pbr\noutput { base_color = vec3(0.5)\n"
    "roughness = 0 } }",
}
STIFF_MATERIALS = {name: material(text) for name, text in STIFF_TEXTS.items()}


def stiff_fragments(count: int = 64) -> Fragments:
    """At the origin (where "light at the point" is), which is the eye: normals
    +z, zero, 1e-30 (a zero normal: (0, 0, 1)) and random ones."""
    rng = np.random.default_rng(7)
    normals = np.concatenate(
        [[UP, (0.0, 0.0, 0.0), (1e-30, 0.0, 0.0)], rng.normal(size=(count - 3, 3))]
    )
    return Fragments.make(count, normal=normals, position=(0.0, 0.0, 0.0))


@pytest.mark.parametrize("case", sorted(STIFF))
@pytest.mark.parametrize("name", sorted(STIFF_MATERIALS))
def test_stiff_cases_are_finite(case: str, name: str) -> None:
    frags = stiff_fragments()
    rgba, kept = shade(STIFF_MATERIALS[name], frags, Host(scene=scene(STIFF[case], ambient=0.1)))
    assert np.isfinite(rgba).all() and (rgba >= 0.0).all() and (rgba <= 1.0).all()
    assert kept.all()


def test_a_light_at_the_point_lights_along_the_normal_with_the_floor() -> None:
    lamp = STIFF["light at the point"]
    n = np.array([[0.0, 0.6, 0.8]])
    got = L.incident(lamp, np.zeros((1, 3)), n)
    np.testing.assert_allclose(got.l, n)
    np.testing.assert_allclose(got.radiance, [[1.0 / L.MIN_DISTANCE_SQUARED] * 3])
    # and continuous from close by: at distance 1e-2 the floor is just reached
    near = L.incident(replace(lamp, values=(("position", SceneValue((0.0, 0.0, 1e-2))),)), *_o())
    np.testing.assert_allclose(near.radiance, got.radiance, rtol=1e-9)


def _o() -> tuple[np.ndarray, np.ndarray]:
    return np.zeros((1, 3)), np.array([UP])


def test_grazing_light_goes_to_0_continuously() -> None:
    for m in (GLOSSY, PBR):
        values = []
        for z in (1e-1, 1e-3, 1e-5, 0.0):
            sun = light("sun", "directional", direction=(1.0, 0.0, z))
            values.append(float(rgb(m, scene(sun), view_dir=(0.0, 0.6, 0.8)).max()))
        assert values == sorted(values, reverse=True) and values[-1] == 0.0
        assert values[-2] < 1e-4


def test_a_huge_intensity_overflows_as_float32_does() -> None:
    """Past float32's range the radiance is inf: a lit point is white, a point
    the light does not reach (n.l = 0: inf x 0) is NaN, which the final
    colour makes 0; both finite."""
    sun = light("sun", "directional", intensity=3e38, color=(10.0, 1.0, 0.0))
    got = L.incident(sun, None, np.array([UP]))
    assert got.radiance[0, 0] == math.inf and got.radiance[0, 1] == 3e38
    lit = rgb(lambert(), scene(sun))
    np.testing.assert_array_equal(lit, [[1.0, 1.0, 0.0]])
    behind = rgb(lambert(), scene(sun), normal=(0.0, 0.0, -1.0))
    np.testing.assert_array_equal(behind, [[0.0, 0.0, 0.0]])


# ---- the derivatives' tangent frame ----


def test_the_cotangent_frame_of_a_planar_mapping_is_its_tangent_frame() -> None:
    """p = (x, y, 0), uv = (x, y) / 2 + c: t along x and b along y, unit."""
    n = np.array([UP])
    t, b = L.cotangent_frame(
        n,
        np.array([[0.01, 0.0, 0.0]]),
        np.array([[0.0, 0.01, 0.0]]),
        np.array([[0.005, 0.0]]),
        np.array([[0.0, 0.005]]),
    )
    np.testing.assert_allclose(t / np.linalg.norm(t), [[1.0, 0.0, 0.0]], atol=1e-15)
    np.testing.assert_allclose(b / np.linalg.norm(b), [[0.0, 1.0, 0.0]], atol=1e-15)
    assert max(np.linalg.norm(t), np.linalg.norm(b)) == pytest.approx(1.0)


def test_a_frame_the_uv_does_not_span_is_zero() -> None:
    zero3, zero2 = np.zeros((1, 3)), np.zeros((1, 2))
    t, b = L.cotangent_frame(np.array([UP]), zero3, zero3, zero2, zero2)
    assert (t == 0.0).all() and (b == 0.0).all()


def test_a_normal_map_is_turned_by_the_tangent_frame() -> None:
    m = material('material N { output { color = vec3(1.0)\nnormal = texture("n.png").rgb } }')
    texel = np.zeros((2, 2, 4))
    texel[...] = (1.0, 0.5, 0.5, 1.0)  # unpacks to +x: along the tangent
    sun = light("sun", "directional", direction=(0.0, 1.0, 0.0))
    frags = Fragments.make(1, tangent=(0.0, 1.0, 0.0, 1.0))  # b = n x t = -x
    rgba, _ = shade(m, frags, Host(scene=scene(sun), textures={"n.png": texel}))
    np.testing.assert_allclose(rgba[:, :3], [[1.0, 1.0, 1.0]])  # n = the tangent = l
    frags = Fragments.make(1)  # tangent x: the normal is +x, perpendicular to l
    rgba, _ = shade(m, frags, Host(scene=scene(sun), textures={"n.png": texel}))
    np.testing.assert_allclose(rgba[:, :3], [[0.0, 0.0, 0.0]], atol=1e-15)


def test_positional_lights_need_the_points_position() -> None:
    frags = Fragments(*(np.zeros((1, k)) for k in (2, 3, 3, 3)))
    lamp = light("a", "point")
    with pytest.raises(ValueError, match="position"):
        shade(lambert(), frags, Host(scene=scene(lamp)))


# ---- the scene's output stage and exposure (#15) ----

SUN = light("sun", "directional", direction=UP, intensity=0.5)
STAGES = [OutputStage("aces", "srgb"), OutputStage("neutral", None), OutputStage(None, "srgb")]


@pytest.mark.parametrize("stage", STAGES, ids=lambda s: "+".join(s.options))
@pytest.mark.parametrize("m", [lambert(), GLOSSY, PBR], ids=["lambert", "glossy", "pbr"])
def test_a_scene_s_stage_applies_to_every_material_after_its_exposure(
    m: ir.TypedMaterial, stage: OutputStage
) -> None:
    """The lit colour x 2^exposure, then the scene's tone map and encoding,
    whatever the shading (matc.reference.colour's stage): 2 stops is x4."""
    plain = rgb(m, scene(SUN, output=SceneOutput(hdr=True)))
    staged = scene(SUN, output=SceneOutput(stage=stage), exposure=SceneValue((2.0,)))
    want = colour.output_stage(plain * 4.0, stage.tonemap, stage.encoding)
    np.testing.assert_allclose(rgb(m, staged), want, rtol=1e-12, atol=1e-15)


def test_without_a_scene_stage_a_pbr_material_keeps_its_own() -> None:
    own = material(PBR_TEXT.replace("shading pbr", "shading pbr(neutral, srgb)"))
    plain = rgb(PBR, scene(SUN, output=SceneOutput(hdr=True)))
    want = colour.output_stage(plain, "neutral", "srgb")
    np.testing.assert_allclose(rgb(own, scene(SUN)), want, rtol=1e-12)
    # the scene's stage wins over the material's
    aces = scene(SUN, output=SceneOutput(stage=OutputStage("aces", None)))
    np.testing.assert_allclose(rgb(own, aces), colour.aces(plain), rtol=1e-12)


@pytest.mark.parametrize("stops", [-20.0, 20.0, 1e30, -1e30])
def test_extreme_exposures_stay_finite_and_in_range(stops: float) -> None:
    """+-20 stops (x 2^+-20), and stops past float32's exponent (clamped, as
    the shaders' literal is): an LDR output in [0, 1], an HDR one finite."""
    for output in (SceneOutput(stage=OutputStage("aces", "srgb")), SceneOutput(hdr=True)):
        got = rgb(PBR, scene(SUN, output=output, exposure=SceneValue((stops,))))
        assert np.isfinite(got).all() and (got >= 0.0).all()
        assert (got <= (L.HDR_MAX if output.hdr else 1.0)).all()
    bright = rgb(PBR, scene(SUN, output=SceneOutput(hdr=True), exposure=SceneValue((20.0,))))
    plain = rgb(PBR, scene(SUN, output=SceneOutput(hdr=True)))
    np.testing.assert_allclose(bright, np.minimum(plain * 2.0**20, L.HDR_MAX), rtol=1e-12)


# ---- the environment (#14's image-based light, #15's scene environment) ----


def studio(**values: float) -> Environment:
    return Environment("studio", tuple((k, SceneValue((v,))) for k, v in values.items()))


def lit_by(
    m: ir.TypedMaterial, env: Environment | None, count: int = 64, **kw: object
) -> np.ndarray:
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(count, 3))
    normals[:, 2] = np.abs(normals[:, 2])  # facing the eye, mostly
    s = scene(ambient=0.25, output=SceneOutput(hdr=True), environment=env, **kw)
    return rgb(m, s, count, normal=normals, view_dir=UP)


def test_the_environment_replaces_pbr_s_ambient_and_scales_with_intensity() -> None:
    none = lit_by(PBR, None)  # the ambient 0.25 alone
    once, twice = lit_by(PBR, studio()), lit_by(PBR, studio(intensity=2.0))
    assert not np.allclose(once, none, rtol=1e-3)
    np.testing.assert_allclose(twice, 2.0 * once, rtol=1e-12)
    zero = lit_by(PBR, studio(intensity=0.0))  # no term at all, nor the ambient
    np.testing.assert_array_equal(zero, np.zeros_like(zero))
    # what the environment lights is its image term alone: no ambient added
    glow = material(PBR_TEXT.replace("roughness = 0.4", "roughness = 0.4\nocclusion = 0"))
    np.testing.assert_array_equal(lit_by(glow, studio()), np.zeros((64, 3)))


def test_blinn_phong_and_unlit_ignore_the_environment() -> None:
    for m in (GLOSSY, lambert()):
        np.testing.assert_array_equal(lit_by(m, studio()), lit_by(m, None))


def test_turning_the_environment_is_turning_the_view_back() -> None:
    """EnvironmentMatrix = R_y(-rotation) x the view's inverse: an environment
    turned by 40 degrees under the identity view lights as the unturned one
    seen through a view turned by -40 degrees about +Y."""
    from matc.environment import rotation_matrix

    turned = lit_by(PBR, studio(rotation=40.0))
    view = rotation_matrix(40.0).T  # world -> eye of a view turned by -40 degrees
    s = scene(ambient=0.25, output=SceneOutput(hdr=True), environment=studio())
    rng = np.random.default_rng(3)
    normals = rng.normal(size=(64, 3))
    normals[:, 2] = np.abs(normals[:, 2])
    frags = Fragments.make(64, normal=normals, view_dir=UP)
    matrix = image_light.view_matrix(s, view)
    rgba, _ = shade(PBR, frags, Host(scene=s, environment_matrix=matrix))
    np.testing.assert_allclose(rgba[:, :3], turned, rtol=1e-12)


@pytest.mark.parametrize(
    "extra",
    [
        "roughness = 0",
        "roughness = 1",
        "metallic = 1\nroughness = 0",
        "metallic = 0\nroughness = 0.5\nemissive = vec3(1e30)",
    ],
)
def test_the_environment_s_stiff_cases_are_finite(extra: str) -> None:
    m = material(PBR_TEXT.replace("metallic = 0.25\nroughness = 0.4", extra))
    grazing = np.array([[1.0, 0.0, 1e-7], [0.0, 1.0, -0.5], [0.0, 0.0, 0.0], [1e30, 0.0, 0.0]])
    for env in (studio(), studio(intensity=1e30)):
        s = scene(environment=env, output=SceneOutput(stage=OutputStage("aces", "srgb")))
        got = rgb(m, s, 4, normal=grazing, view_dir=UP)
        assert np.isfinite(got).all() and (got >= 0.0).all() and (got <= 1.0).all()


def test_the_cube_is_read_as_its_half_floats() -> None:
    from matc.environment import prefiltered

    made = prefiltered(studio(), ".")
    uploaded = image_light.as_uploaded(made)
    for level, read in zip(made.levels, uploaded.levels, strict=True):
        np.testing.assert_array_equal(read, np.clip(level, 0, 65504).astype(np.float16))
