"""matc.specialise: what a written scene lets a material's shaders leave out,
each rule from the light formulas (docs/language.md, "Lights"), the omissions
reported per field, node and scene input, and the mesh's errors (E065, E066)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import materials
from test_reference import random_fragments, units

from matc import ir
from matc.driver import analyse
from matc.ir.scene import (
    DEFAULT_MESH,
    LIGHT_KINDS,
    Environment,
    Light,
    Mesh,
    Scene,
    SceneOutput,
    SceneValue,
)
from matc.ir.shading import OutputStage
from matc.reference import Scene as Host
from matc.reference import shade
from matc.specialise import Specialised, specialise
from matc.syntax.source import Source, Span

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SUN = Light("sun", "directional", ())
GREY = SceneValue((0.1, 0.1, 0.1))


def typed(body: str, shading: str = "blinn_phong", blend: str = "opaque") -> ir.TypedMaterial:
    text = f"material M {{\n    shading {shading}\n    blend {blend}\n{body}\n}}\n"
    analysis = analyse(Source(str(EXAMPLES / "t.mat"), text))
    assert not analysis.has_errors, analysis.diagnostics
    material = analysis.typed[0]
    assert material is not None
    return material


def fields(s: Specialised) -> list[str]:
    return [name for name, _ in s.material.ir.outputs]


def subjects(s: Specialised) -> list[str]:
    return [o.subject for o in s.omitted]


BLINN = """    param tint: vec3 = vec3(1, 0.5, 0.2)
    shine = 16 + 16
    output {
        color = tint
        specular = vec3(0.5)
        shininess = shine
        normal = vec3(0.5, 0.5, 1)
    }"""

PBR = """    rough = 0.25 + 0.25
    output {
        base_color = vec3(0.8, 0.2, 0.1)
        metallic = 0
        roughness = rough
        occlusion = 0.5
        emissive = vec3(0.1)
        normal = vec3(0.5, 0.5, 1)
    }"""


def test_one_sun_and_ambient_removes_nothing() -> None:
    for material in (typed(BLINN), typed(PBR, "pbr")):
        s = specialise(material, Scene("Seed", (SUN,), GREY))
        assert s.material == material
        assert not any(o.subject.startswith(("field", "binding", "param")) for o in s.omitted)
        assert s.plan.view == "varying" and s.plan.tangent_frame == "mesh" and s.plan.ambient
        assert s.ok


def test_blinn_phong_in_the_dark_keeps_no_lit_field() -> None:
    s = specialise(typed(BLINN), Scene("Dark"))
    assert fields(s) == []
    assert {"field color", "field specular", "field shininess", "field normal"} <= set(subjects(s))
    # the nodes only those fields read: named with the field and the scene
    node = {o.subject: o.reason for o in s.omitted}
    assert "it feeds only shininess" in node["binding shine"]
    assert node["param tint"].startswith("scene Dark: it feeds only color")
    assert "the view vector" in subjects(s) and "the ambient term" in subjects(s)
    assert s.plan.lights == () and s.plan.view == "none" and s.plan.tangent_frame == "none"


def test_blinn_phong_with_ambient_only_keeps_the_colour() -> None:
    s = specialise(typed(BLINN), Scene("Amb", ambient=GREY))
    assert fields(s) == ["color"]  # ambient x diffuse reads no normal, no highlight
    reason = {o.subject: o.reason for o in s.omitted}["field normal"]
    assert reason == "scene Amb: there are no lights and the ambient term reads only color"


def test_pbr_with_ambient_only_keeps_every_field() -> None:
    # the split-sum ambient reads the whole surface, roughness and n.v included
    material = typed(PBR, "pbr")
    s = specialise(material, Scene("Amb", ambient=GREY))
    assert s.material == material
    assert s.plan.view == "varying" and s.plan.tangent_frame == "mesh"


def test_pbr_in_the_dark_keeps_only_the_emission() -> None:
    s = specialise(typed(PBR, "pbr"), Scene("Dark"))
    assert fields(s) == ["emissive"]
    assert "binding rough" in subjects(s)


def test_pbr_without_ambient_drops_the_occlusion() -> None:
    ambient = SceneValue((0.0, 0.0, 0.0), span=Span(5, 9))
    s = specialise(typed(PBR, "pbr"), Scene("Sun", (SUN,), ambient, span=Span(0, 40)))
    assert [f for f in dict(typed(PBR, "pbr").ir.outputs) if f not in fields(s)] == ["occlusion"]
    omission = next(o for o in s.omitted if o.subject == "field occlusion")
    assert omission.scene_span == Span(5, 9)  # the ambient statement
    assert "ambient is 0" in omission.reason


def test_a_dynamic_ambient_is_an_ambient_term() -> None:
    s = specialise(typed(PBR, "pbr"), Scene("Sun", (SUN,), SceneValue((0.0,) * 3, dynamic=True)))
    assert "occlusion" in fields(s) and s.plan.ambient


def test_no_alpha_output_drops_alpha_and_the_cutoff() -> None:
    body = "    output {\n        color = vec3(1)\n        alpha = 0.25 + 0.25\n    }"
    for blend in ("masked(0.3)", "translucent"):
        material = typed(body, blend=blend)
        s = specialise(material, Scene("Opaque", (SUN,), output=SceneOutput(alpha=False)))
        assert fields(s) == ["color"]
        assert s.material.ir.blend == "opaque" and s.material.ir.cutoff is None
        assert not s.plan.alpha
        again = specialise(material, Scene("Keeps", (SUN,)))
        assert "alpha" in fields(again) and again.plan.alpha


def test_an_orthographic_camera_removes_nothing_but_has_one_view_direction() -> None:
    material = typed(BLINN)
    s = specialise(material, Scene("Ortho", (SUN,), GREY, camera="orthographic"))
    assert s.material == material
    assert s.plan.view == "constant"
    assert "the per-point view vector" in subjects(s)


def test_a_mesh_without_tangents_builds_the_frame_from_derivatives() -> None:
    mesh = Mesh(frozenset({"texcoord", "normal"}))
    s = specialise(typed(BLINN), Scene("Bare", (SUN,), mesh=mesh))
    assert s.ok  # a normal map is fine without tangents
    assert s.plan.tangent_frame == "derivatives"
    assert "the mesh tangents" in subjects(s)


def test_absent_light_kinds_are_reported() -> None:
    lamp = Light("lamp", "point", ())
    s = specialise(typed(BLINN), Scene("Lamp", (lamp,)))
    assert [x for x in subjects(s) if x.endswith("lights")] == ["directional lights", "spot lights"]
    assert s.plan.position  # a point light reads the shaded point


def test_an_unlit_material_needs_no_lights() -> None:
    material = typed("    output {\n        color = vec3(1)\n    }", "unlit")
    s = specialise(material, Scene("Sun", (SUN,)))
    assert s.material == material and s.plan.lights == ()
    assert subjects(s) == ["the lights", "the exposure"]


TEXTURED = """    wood = texture("textures/checker.png")
    output {
        color = wood.rgb
        specular = vec3(texcoord().x)
    }"""


def test_a_mesh_without_texcoord_is_an_error_at_each_reading_node() -> None:
    mesh = Mesh(frozenset({"normal", "tangent"}), span=Span(3, 7))
    s = specialise(typed(TEXTURED), Scene("NoUv", (SUN,), mesh=mesh))
    assert not s.ok
    codes = [(d.code, d.message) for d in s.diagnostics]
    assert [c for c, _ in codes] == ["E065", "E065"]
    assert "texture \"textures/checker.png\" ('wood')" in codes[0][1]
    assert "scene NoUv's mesh has none" in codes[0][1]
    assert codes[1][1].startswith("texcoord() reads")
    assert s.diagnostics[0].related[0].span == Span(3, 7)  # the scene's mesh
    material = typed(TEXTURED).ir
    texture = next(n for n in material.nodes if n.op == ir.TEXTURE)
    assert s.diagnostics[0].span == texture.span  # at the node, not the material


def test_texcoord_read_only_by_a_removed_field_is_fine() -> None:
    # in the dark with ambient, only the colour is read: the specular's texcoord is not
    mesh = Mesh(frozenset({"normal"}))
    body = "    output {\n        color = vec3(1)\n        specular = vec3(texcoord().x)\n    }"
    s = specialise(typed(body), Scene("Amb", ambient=GREY, mesh=mesh))
    assert s.ok and fields(s) == ["color"]


def test_a_lit_material_needs_normals() -> None:
    mesh = Mesh(frozenset({"texcoord"}))
    s = specialise(typed(BLINN), Scene("Flat", (SUN,), mesh=mesh))
    assert [d.code for d in s.diagnostics] == ["E066"]
    assert specialise(typed(BLINN), Scene("FlatDark", mesh=mesh)).ok


# ---- properties over random materials and scenes ----


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    kinds = draw(st.lists(st.sampled_from(sorted(LIGHT_KINDS)), max_size=3))
    lights = tuple(Light(f"l{i}", kind, ()) for i, kind in enumerate(kinds))
    ambient = SceneValue(draw(st.sampled_from([(0.0,) * 3, (0.2,) * 3])), draw(st.booleans()))
    attributes = frozenset(draw(st.sets(st.sampled_from(sorted(DEFAULT_MESH | {"color"})))))
    # The environment, the exposure and the output stage (#15), as the float64
    # reference shades them (matc.reference.image_light: E's studio, prefiltered
    # once and cached).
    intensity = SceneValue(draw(st.sampled_from([(1.0,), (0.0,), (2.5,)])), draw(st.booleans()))
    rotation = SceneValue(draw(st.sampled_from([(0.0,), (30.0,), (-90.0,)])))
    studio = Environment("studio", (("intensity", intensity), ("rotation", rotation)))
    environment = draw(st.sampled_from([None, studio]))
    stage = draw(st.sampled_from([OutputStage(), OutputStage("aces", "srgb")]))
    exposure = draw(st.sampled_from([SceneValue((0.0,)), SceneValue((1.5,), draw(st.booleans()))]))
    return Scene(
        "S",
        lights,
        ambient,
        draw(st.sampled_from(["perspective", "orthographic"])),
        Mesh(attributes),
        SceneOutput(alpha=draw(st.booleans()), stage=stage),
        environment=environment,
        exposure=exposure,
    )


def _typed_all(text: str) -> list[ir.TypedMaterial]:
    analysis = analyse(Source(str(EXAMPLES / "random.mat"), text))
    return [m for m in analysis.typed if m is not None]


@settings(
    max_examples=60, deadline=None, derandomize=True, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
@given(text=materials(), scene=scenes())
def test_specialise_never_adds_and_is_idempotent(text: str, scene: Scene) -> None:
    for material in _typed_all(text):
        once = specialise(material, scene)
        before, after = dict(material.ir.outputs), dict(once.material.ir.outputs)
        assert set(after) <= set(before)
        assert all(before[name] == node for name, node in after.items())
        assert once.material.ir.nodes == material.ir.nodes  # the passes drop what is dead
        twice = specialise(once.material, scene)
        assert twice.material == once.material
        assert twice.plan == once.plan
        assert not [o for o in twice.omitted if o.subject.startswith("field")]


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(text=materials(), ambient=st.booleans())
def test_the_seed_like_scene_removes_nothing(text: str, ambient: bool) -> None:
    # DEFAULT_MESH and one directional light: only pbr's occlusion goes, at ambient 0
    scene = Scene("Sun", (SUN,), GREY if ambient else SceneValue((0.0,) * 3))
    for material in _typed_all(text):
        s = specialise(material, scene)
        removed = set(dict(material.ir.outputs)) - set(dict(s.material.ir.outputs))
        expected = set()
        if not ambient and material.ir.shading == "pbr":
            expected = {"occlusion"} & set(dict(material.ir.outputs))
        assert removed == expected
        assert s.ok


@st.composite
def lit_scenes(draw: st.DrawFn) -> Scene:
    """Scenes whose lights stand somewhere (a point or spot at the shaded point
    is the reference's floor, not what this property is about)."""
    scene = draw(scenes())
    placed = tuple(
        Light(light.name, light.kind, (("position", SceneValue((0.5, 1.0, 2.0 + i))),))
        if light.kind != "directional"
        else light
        for i, light in enumerate(scene.lights)
    )
    return replace(scene, lights=placed)


@settings(
    max_examples=60, deadline=None, derandomize=True, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
@given(text=materials(), scene=lit_scenes())
def test_the_specialised_material_shades_as_the_unspecialised(text: str, scene: Scene) -> None:
    """Under the float64 reference (matc.reference.lights), in the scene, what
    specialise removed cannot change a fragment: colour, alpha and mask alike."""
    for material in _typed_all(text):
        s = specialise(material, scene)
        if not s.ok:
            continue  # the mesh lacks what the material reads: E065 / E066
        rng = np.random.default_rng(len(text))
        paths = sorted({n.attr for n in material.ir.nodes if n.op == ir.TEXTURE})
        host = Host(textures={p: rng.random((4, 4, 4)) for p in paths}, scene=scene)
        count = 24
        fragments = replace(
            random_fragments(rng, count),
            position=rng.uniform(-2.0, 2.0, (count, 3)),
            tangent=np.concatenate([units(rng, count), np.ones((count, 1))], axis=1),
            derivatives=rng.uniform(-0.1, 0.1, (count, 10)),
        )
        before, kept_before = shade(material, fragments, host)
        after, kept_after = shade(s.material, fragments, host)
        np.testing.assert_array_equal(after, before, err_msg=text)
        np.testing.assert_array_equal(kept_after, kept_before, err_msg=text)


def test_an_unnamed_texture_the_scene_leaves_out_is_named_by_its_file() -> None:
    body = """    output {
        color = vec3(0.5)
        specular = texture("textures/checker.png").rgb
    }"""
    material = typed(body)
    s = specialise(material, Scene("Dim", ambient=GREY))
    (texture,) = [o for o in s.omitted if o.subject.startswith("texture")]
    assert texture.subject == 'texture "textures/checker.png"' and texture.written
    node = next(n for n in material.ir.nodes if n.op == ir.TEXTURE)
    assert texture.span == node.span
    assert texture.reason.startswith("scene Dim: it feeds only specular")


# ---- the environment, the exposure and the output stage (#15) ----

STUDIO = Environment("studio")


def test_an_environment_lights_pbr_in_place_of_the_ambient_term() -> None:
    for ambient in (SceneValue((0.0,) * 3), GREY):
        s = specialise(typed(PBR, "pbr"), Scene("Studio", environment=STUDIO, ambient=ambient))
        assert fields(s) == fields(specialise(typed(PBR, "pbr"), Scene("Sun", (SUN,), GREY)))
        assert "occlusion" in fields(s)  # it scales the image-based light
        assert s.plan.environment and not s.plan.ambient
        assert (s.plan.view, s.plan.tangent_frame) == ("varying", "mesh")
        why = {o.subject: o.reason for o in s.omitted}["the ambient term"]
        replaced = "replaces the ambient term" in why
        assert replaced == (ambient == GREY), why
        assert "the environment" not in subjects(s)


def test_blinn_phong_and_unlit_are_not_lit_by_the_environment() -> None:
    scene = Scene("Studio", environment=STUDIO, ambient=GREY)
    for material in (typed(BLINN), typed("    output {\n        color = vec3(1)\n    }", "unlit")):
        s = specialise(material, scene)
        assert not s.plan.environment
        (omission,) = [o for o in s.omitted if o.subject == "the environment"]
        assert material.ir.shading in omission.reason
    blinn = specialise(typed(BLINN), scene)
    assert blinn.plan.ambient and fields(blinn) == ["color"]  # the ambient reads only colour


def test_a_lit_pbr_material_in_an_environment_needs_normals() -> None:
    mesh = Mesh(frozenset({"texcoord"}))
    s = specialise(typed(PBR, "pbr"), Scene("Bare", environment=STUDIO, mesh=mesh))
    assert [d.code for d in s.diagnostics] == ["E066"]


def test_the_scene_output_stage_wins_over_the_materials_and_reaches_every_model() -> None:
    aces = SceneOutput(stage=OutputStage("aces", "srgb"))
    own = typed(PBR, "pbr(neutral)")
    assert own.ir.output_stage == OutputStage("neutral")
    assert specialise(own, Scene("Plain", (SUN,))).plan.output == OutputStage("neutral")
    assert specialise(own, Scene("Graded", (SUN,), output=aces)).plan.output == aces.stage
    assert specialise(typed(BLINN), Scene("Graded", (SUN,), output=aces)).plan.output == aces.stage
    assert specialise(typed(BLINN), Scene("Plain", (SUN,))).plan.output == OutputStage()


def test_an_exposure_is_written_where_it_is_nonzero_or_dynamic() -> None:
    for exposure, written in (
        (SceneValue((0.0,)), False),
        (SceneValue((1.5,)), True),
        (SceneValue((0.0,), True), True),
    ):
        s = specialise(typed(BLINN), Scene("S", (SUN,), exposure=exposure))
        assert s.plan.exposure == written
        assert ("the exposure" in subjects(s)) == (not written)


def test_an_environment_of_intensity_0_lights_nothing() -> None:
    dark = Environment("studio", (("intensity", SceneValue((0.0,))),))
    s = specialise(typed(PBR, "pbr"), Scene("Dark", environment=dark, ambient=GREY))
    assert not s.plan.environment and not s.plan.ambient
    assert fields(s) == ["emissive"]  # nothing is lit: only the emission is left
    reasons = {o.subject: o.reason for o in s.omitted}
    assert "intensity 0" in reasons["the environment"]
    dimmed = Environment("studio", (("intensity", SceneValue((0.0,), True)),))
    assert specialise(typed(PBR, "pbr"), Scene("Dim", environment=dimmed)).plan.environment


def test_what_no_light_leaves_out_beside_an_environment_says_why() -> None:
    s = specialise(typed(BLINN), Scene("Studio", environment=STUDIO))
    reasons = [o.reason for o in s.omitted if o.written]
    assert reasons and all(
        "lights only pbr materials; this one is blinn_phong" in r for r in reasons
    )
