"""A written scene's lights as shader code, target-neutral (`matc build --scene`).

Each light of the plan is one block of statements that sets `l` (unit, towards
the light) and `radiance` (its colour times intensity times attenuation) at
the shaded point `p` (eye space) with the surface normal `n`; the shading
model's lighting function then adds that light's term. The formulas are glTF's
KHR_lights_punctual (docs/language.md, "Lights"):

    directional: l = normalize(direction), attenuation 1
    point, spot: d = position - p, l = normalize(d),
                 attenuation = window / max(dot(d, d), 1e-4),
                 window = 1 at range 0, else clamp(1 - (dist / range)^4, 0, 1)^2
    spot:        attenuation *= s^2, s = clamp((dot(-l, normalize(direction))
                 - cos(cone)) / max(cos(inner) - cos(cone), 1e-4), 0, 1)

A constant field is folded here, in float64 (a unit direction, colour times
intensity, a cone's cosines, 1 / range^2), and written as a literal; a dynamic
field is a uniform named after the light and the field (`Light_sun_direction`,
through the target's namer). What is written uses only what GLSL, WGSL and
HLSL spell alike (dot, max, clamp, cos, radians, the operators, and the
backends' matc_normalize_or); a target gives its literals, locals, uniform
reads and selects (`LightSpelling`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from matc.backends.names import Namer
from matc.ir.scene import LIGHT_KINDS, Light, Scene, SceneValue

if TYPE_CHECKING:
    from matc.backends.scene_environment import EnvironmentSpelling
    from matc.backends.shader_interface import Interface
    from matc.specialise import ScenePlan

AMBIENT_UNIFORM = "SceneAmbient"
UNIFORM_TYPES = {1: "float", 3: "vec3"}


@dataclass(frozen=True)
class SceneUniform:
    """A dynamic field of the scene: a uniform, starting at the value written."""

    name: str  # the uniform (the target's namer made it safe)
    light: str | None  # the light's name; None: the ambient colour
    field: str  # the light kind's field, or "ambient"
    width: int
    default: tuple[float, ...]
    doc: str

    @property
    def type(self) -> str:
        return UNIFORM_TYPES[self.width]


@dataclass(frozen=True)
class LightSpelling:
    """A target's text for what the light blocks write."""

    constant: Callable[[tuple[float, ...]], str]  # a float or vec3 literal
    uniform: Callable[[str], str]  # how the lighting function reads a uniform
    local: Callable[[str, int, str], str]  # (name, width, value) -> a declaration
    variable: Callable[[str, int, str], str]  # as `local`, a value that changes (a sum)
    select: Callable[[str, str, str], str]  # (condition, if true, if false) -> an expression


def uniform_name(light: str, field: str) -> str:
    """The name a dynamic field's uniform wants (the namer may change it)."""
    return f"Light_{light}_{field}"


def plan_uniforms(
    scene: Scene, lights: tuple[Light, ...], ambient: bool, namer: Namer
) -> tuple[SceneUniform, ...]:
    """The uniforms of the lights' dynamic fields (in the lights' order, each
    kind's fields in LIGHT_KINDS's order), then the ambient's if it is dynamic."""
    out = []
    for light in lights:
        for spec in LIGHT_KINDS[light.kind].fields:
            value = light.get(spec.name)
            if value.dynamic:
                name = namer.allocate(uniform_name(light.name, spec.name))
                doc = f"light {light.name} ({light.kind}): {spec.doc}"
                out.append(SceneUniform(name, light.name, spec.name, spec.width, value.value, doc))
    if ambient and scene.ambient.dynamic:
        name = namer.allocate(AMBIENT_UNIFORM)
        doc = "the ambient light's linear RGB colour"
        out.append(SceneUniform(name, None, "ambient", 3, scene.ambient.value, doc))
    return tuple(out)


def uniform_map(uniforms: tuple[SceneUniform, ...]) -> dict[tuple[str | None, str], str]:
    return {(u.light, u.field): u.name for u in uniforms}


class _Fields:
    """One light's fields as text: a literal, or the uniform that holds it."""

    def __init__(
        self, light: Light, uniforms: Mapping[tuple[str | None, str], str], spell: LightSpelling
    ) -> None:
        self.light, self.uniforms, self.spell = light, uniforms, spell

    def value(self, field: str) -> SceneValue:
        return self.light.get(field)

    def constant(self, field: str) -> bool:
        return not self.light.get(field).dynamic

    def text(self, field: str) -> str:
        value = self.light.get(field)
        if value.dynamic:
            return self.spell.uniform(self.uniforms[(self.light.name, field)])
        return self.spell.constant(value.value)


def ambient_text(
    scene: Scene, uniforms: Mapping[tuple[str | None, str], str], spell: LightSpelling
) -> str:
    """The ambient colour: its literal, or its uniform."""
    if scene.ambient.dynamic:
        return spell.uniform(uniforms[(None, "ambient")])
    return spell.constant(_vec3(scene.ambient.value))


def light_block(
    light: Light,
    uniforms: Mapping[tuple[str | None, str], str],
    spell: LightSpelling,
    towards: str | None = None,
) -> list[str]:
    """The statements that set `l` and `radiance` for one light (inside the
    block the lighting function opens for it: their names are the block's).
    `towards`: a directional light's direction in tangent space (the vertex
    stage turned it, unnormalised), where the scene is lit there."""
    # the reference's guards (one place); imported with the first scene's light
    from matc.reference.lights import MIN_DISTANCE_SQUARED

    fields = _Fields(light, uniforms, spell)
    colour = _colour(fields)
    if light.kind == "directional":
        if towards is None:
            direction = _direction(fields, "direction", "n")
        else:  # a zero direction gives the normal, as in eye space
            direction = f"matc_normalize_or({towards}, n)"
        return [spell.local("l", 3, direction), spell.local("radiance", 3, colour)]
    lines = [
        spell.local("d", 3, f"{fields.text('position')} - p"),
        spell.local("dist2", 1, "dot(d, d)"),
        spell.local("l", 3, "matc_normalize_or(d, n)"),
    ]
    attenuation = f"1.0 / max(dist2, {spell.constant((MIN_DISTANCE_SQUARED,))})"
    window = _window(fields, lines)
    if window is not None:
        attenuation = f"{window} / max(dist2, {spell.constant((MIN_DISTANCE_SQUARED,))})"
    lines.append(spell.local("attenuation", 1, attenuation))
    if light.kind == "spot":
        lines += _spot(fields)
        lines.append(spell.local("radiance", 3, f"{colour} * (attenuation * s * s)"))
    else:
        lines.append(spell.local("radiance", 3, f"{colour} * attenuation"))
    return lines


def _vec3(value: tuple[float, ...]) -> tuple[float, ...]:
    return value * 3 if len(value) == 1 else value


def _colour(fields: _Fields) -> str:
    """colour x intensity: one literal when both are constant."""
    spell = fields.spell
    if fields.constant("color") and fields.constant("intensity"):
        (intensity,) = fields.value("intensity").value
        product = tuple(c * intensity for c in fields.value("color").value)
        return spell.constant(product)
    return f"{fields.text('color')} * {fields.text('intensity')}"


def _direction(fields: _Fields, field: str, fallback: str) -> str:
    """A unit direction: folded when constant (the fallback where it is zero)."""
    if not fields.constant(field):
        return f"matc_normalize_or({fields.text(field)}, {fallback})"
    unit = _unit(fields.value(field).value)
    return fallback if unit is None else fields.spell.constant(unit)


def _unit(v: tuple[float, ...]) -> tuple[float, ...] | None:
    length = math.sqrt(sum(c * c for c in v))
    return None if not length > 1.0e-15 else tuple(c / length for c in v)


def _window(fields: _Fields, lines: list[str]) -> str | None:
    """The range's smooth window, (clamp(1 - (dist / range)^4, 0, 1))^2, or
    None where a constant range is 0 (no window: inverse-square only)."""
    spell = fields.spell
    if fields.constant("range"):
        (reach,) = fields.value("range").value
        if reach == 0.0:
            return None
        x = f"dist2 * {spell.constant((1.0 / (reach * reach),))}"
        lines.append(spell.local("x", 1, x))
        lines.append(spell.local("window", 1, "clamp(1.0 - x * x, 0.0, 1.0)"))
        return "(window * window)"
    r = fields.text("range")
    lines.append(spell.local("x", 1, f"dist2 / max({r} * {r}, 1.0e-30)"))
    lines.append(spell.local("fade", 1, "clamp(1.0 - x * x, 0.0, 1.0)"))
    lines.append(spell.local("window", 1, spell.select(f"{r} > 0.0", "fade * fade", "1.0")))
    return "window"


def _spot(fields: _Fields) -> list[str]:
    """The cone's factor s (squared by the caller)."""
    from matc.reference.lights import MIN_CONE_GAP

    spell = fields.spell
    axis = _direction(fields, "direction", spell.constant((0.0, 0.0, -1.0)))
    if fields.constant("cone") and fields.constant("inner"):
        (cone,), (inner,) = fields.value("cone").value, fields.value("inner").value
        cos_cone, cos_inner = math.cos(math.radians(cone)), math.cos(math.radians(inner))
        scale = 1.0 / max(cos_inner - cos_cone, MIN_CONE_GAP)
        offset, factor = spell.constant((cos_cone,)), spell.constant((scale,))
        return [spell.local("s", 1, f"clamp((dot(-l, {axis}) - {offset}) * {factor}, 0.0, 1.0)")]
    outer, within = fields.text("cone"), fields.text("inner")
    width = spell.constant((MIN_CONE_GAP,))
    return [
        spell.local("cos_cone", 1, f"cos(radians({outer}))"),
        spell.local("width", 1, f"max(cos(radians({within})) - cos_cone, {width})"),
        spell.local("s", 1, f"clamp((dot(-l, {axis}) - cos_cone) / width, 0.0, 1.0)"),
    ]


# An eye-space frame's function (a normal map lit with point or spot lights, or
# on a mesh without tangents) takes the texel and unpacks it as matc_unpack_normal
# does, scaled by its largest component rather than normalised: the turned normal
# is normalised anyway, and one normalisation fewer is what brings the derivatives
# frame under the default build (bench/leanness.py).
UNPACKED_NOTE = (
    "// The texel unpacked (texel * 2 - 1; +z where no component is past 2^-7) and",
    "// scaled by its largest component: the turned normal is normalised once, at the end.",
)


# The derivatives frame is Schueler's cotangent frame scaled by its determinant,
# whose sign flips with the screen's y axis: where the framebuffer's y runs down
# (WebGPU, Direct3D, Vulkan) the y derivatives are negated, so the frame is GL's.
Y_DOWN_NOTE = ("// The framebuffer's y runs down here: the y derivatives negated, as GL's y up.",)


def light_title(light: Light) -> str:
    return f"light {light.name}: {light.kind}"


def positional(plan: ScenePlan) -> bool:
    """A point or spot light: the lighting function takes the shaded point."""
    return any(light.kind != "directional" for light in plan.lights)


def lit_in_tangent_space(plan: ScenePlan) -> bool:
    """Lit in the mesh's tangent frame, as the seed is: a normal map on a mesh
    with tangents, and no light that needs the shaded point. Each light's
    direction and the view vector are turned into the frame per vertex (a
    varying each), so the fragment stage builds no frame and reads no point;
    a point or spot light keeps the scene in eye space, as does image-based
    light (turned into the environment from eye space). So do more directional
    lights than eye space has varyings for (its Normal and Tangent, and the
    EyePosition a varying view vector reads): eye space's do not grow with the
    lights, and a stage's varyings are few (GLSL ES 3.00 guarantees 15)."""
    if plan.tangent_frame != "mesh" or positional(plan) or plan.environment:
        return False  # image-based light reads the eye-space normal
    tangent = len(plan.lights) + (plan.view != "none")
    eye = 2 + (plan.view == "varying")
    return tangent <= eye


def tangent_parameters(interface: Interface) -> tuple[str, ...]:
    """The lighting function's parameter for each light's tangent-space
    direction (none in eye space)."""
    return tuple(f"l{index}" for index in range(len(interface.light_varyings)))


def lighting_parameters(interface: Interface) -> list[str]:
    """The lighting function's parameters after the fields, each a vec3, in
    every target: n, then v, p and the lights' tangent-space directions
    where read (`lighting_arguments` are what main passes them)."""
    plan = interface.scene
    assert plan is not None
    view = ["v"] if interface.view else []
    return ["n", *view, *(["p"] if positional(plan) else []), *tangent_parameters(interface)]


def lighting_arguments(
    interface: Interface, normal: str, view_dir: str, point: str, varying: str
) -> list[str]:
    """What main passes the lighting function after the fields, in every
    target: n, then v, p and the lights' tangent-space directions where read
    (`varying` spells a varying's read: "{}", "varyings.{}")."""
    plan = interface.scene
    assert plan is not None
    at = [point] if positional(plan) else []
    towards = [varying.format(name) for name in interface.light_varyings]
    return [normal, *([view_dir] if interface.view else []), *at, *towards]


def eye_directions(interface: Interface, spell: LightSpelling) -> list[tuple[str, str]]:
    """(varying, eye-space direction) of each light lit in tangent space: the
    vertex stage turns the direction into the frame. A constant is its unit
    literal (0 where it is 0: the fragment stage then takes the normal)."""
    plan = interface.scene
    assert plan is not None
    uniforms = uniform_map(interface.scene_uniforms)
    out = []
    for name, light in zip(interface.light_varyings, plan.lights, strict=True):
        fields = _Fields(light, uniforms, spell)
        if fields.constant("direction"):
            unit = _unit(fields.value("direction").value)
            out.append((name, spell.constant(unit or (0.0, 0.0, 0.0))))
        else:
            out.append((name, fields.text("direction")))
    return out


def scene_ambient(interface: Interface, spell: LightSpelling) -> str:
    """The interface's scene's ambient colour, as the lighting function reads it."""
    plan = interface.scene
    assert plan is not None
    return ambient_text(plan.scene, uniform_map(interface.scene_uniforms), spell)


def light_blocks(interface: Interface, spell: LightSpelling, term: list[str]) -> list[str]:
    """One block per light of the interface's scene, inside the lighting
    function: its `l` and `radiance`, then the shading model's `term` (lines
    indented by 8, as the block's are)."""
    plan = interface.scene
    assert plan is not None
    uniforms = uniform_map(interface.scene_uniforms)
    towards: list[str | None] = [*tangent_parameters(interface)] or [None] * len(plan.lights)
    out: list[str] = []
    for light, direction in zip(plan.lights, towards, strict=True):
        out.append(f"    {{  // {light_title(light)}")
        out += [f"        {line}" for line in light_block(light, uniforms, spell, direction)]
        out += term
        out.append("    }")
    return out


def space(plan: ScenePlan) -> str:
    """The space a scene's shaders light in."""
    return "tangent space" if lit_in_tangent_space(plan) else "eye space"


def title(shading: str, plan: ScenePlan) -> str:
    """The lighting section's heading, in every target."""
    model = {"blinn_phong": "Blinn-Phong", "pbr": "pbr"}[shading]
    count = len(plan.lights)
    lights = f"{count} light{'s' if count != 1 else ''}"
    ambient = " and ambient" if plan.ambient else ""
    where = f"scene {plan.scene.name} ({lights}{ambient}), {space(plan)}"
    return f"// ---- Lighting: {model} in {where} ----"


def manifest_entry(plan: ScenePlan, uniforms: tuple[SceneUniform, ...]) -> dict[str, object]:
    """The manifest's "scene": the variant's scene, each light's fields as their
    constant value or the uniform that holds them, and what the shaders read."""
    names = uniform_map(uniforms)

    def value(owner: str | None, field: str, written: SceneValue) -> dict[str, object]:
        if written.dynamic:
            return {"uniform": names[(owner, field)], "default": list(written.value)}
        return {"value": list(written.value)}

    scene = plan.scene
    lights = [
        {
            "name": light.name,
            "kind": light.kind,
            "fields": {
                spec.name: value(light.name, spec.name, light.get(spec.name))
                for spec in LIGHT_KINDS[light.kind].fields
            },
        }
        for light in plan.lights
    ]
    return {
        "name": scene.name,
        "lights": lights,
        "ambient": value(None, "ambient", scene.ambient) if plan.ambient else None,
        "camera": scene.camera,
        "view": plan.view,
        "tangent_frame": plan.tangent_frame,
        "output": {"hdr": scene.output.hdr, "alpha": plan.alpha},
    }


@dataclass(frozen=True)
class PbrPieces:
    """A one-file target's seed matc_pbr, cut where a scene's is put together."""

    dfg: list[str]  # the DFG table and its lookup
    head: list[str]  # the fields into their ranges, a NaN normal's way out
    prelude: list[str]  # what every light and the ambient share
    direct: list[str]  # one light's term at unit radiance, `direct`, indented for its block
    ambient: str  # the split-sum ambient term's expression at a unit ambient colour


def scene_pbr(
    interface: Interface,
    spell: LightSpelling,
    signature: str,
    pieces: PbrPieces,
    environment: Callable[[], EnvironmentSpelling],
) -> list[str]:
    """matc_pbr for the scene, in every target, from the target's seed pieces
    (after its DFG table, where the target writes it here): the emission, the
    ambient term, the image-based light's block (matc.backends.scene_environment's,
    in the target's `environment` spelling, where the scene has one), then one
    block per light."""
    plan = interface.scene
    assert plan is not None
    if not interface.view:  # no light, no ambient: the emission only
        return ["", signature, *pieces.head, "    return emissive;", "}"]
    body = [*pieces.prelude, f"    {spell.variable('total', 3, 'emissive')}"]
    if plan.ambient:
        body.append(f"    total += {scene_ambient(interface, spell)} * ({pieces.ambient});")
    if interface.environment is not None:
        # loaded only where a scene has image-based light
        from matc.backends.scene_environment import ibl_block

        body += ibl_block(interface, environment())
    body += light_blocks(interface, spell, [*pieces.direct, "        total += radiance * direct;"])
    return [*pieces.dfg, "", signature, *pieces.head, *body, "    return total;", "}"]


def pbr_pieces(lines: list[str], signature: str) -> PbrPieces:
    """Cut the target's seed text (its pbr_functions(): the table, the lookup,
    then matc_pbr starting with `signature`) at its statements: the prelude
    starts at the GGX width, a light's term at n.l, the ambient at its own."""

    def first(text: str, after: int) -> int:
        return next(i for i in range(after, len(lines)) if text in lines[i])

    start = first(signature, 0)
    prelude, direct = first("alpha = max(roughness", start), first("n_dot_l = clamp(", start)
    ambient = first("ambient = (diffuse", direct)
    dfg = [line.replace("one directional light and", "the scene's lights and") for line in lines]
    term = lines[ambient].split("= ", 1)[1].rstrip(";")
    return PbrPieces(
        dfg[: start - 1],
        lines[start + 1 : prelude],
        lines[prelude:direct],
        ["    " + line for line in lines[direct:ambient]],
        term,
    )
