"""GLSL's lighting for a written scene (`matc build --scene`): the lighting
function with one block per light (matc.backends.scene_lighting writes each
block's light direction and radiance), the ambient term the scene has, the
eye-space normal of a normal map (the mesh's tangent frame, or one from
screen-space derivatives), and the HDR output's final colour."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc import ir
from matc.backends import scene_lighting
from matc.backends.glsl.literals import glsl_constant, glsl_float
from matc.backends.scene_lighting import LightSpelling, PbrPieces
from matc.ir.types import type_name

if TYPE_CHECKING:
    from matc.backends.scene_environment import EnvironmentNames, EnvironmentSpelling
    from matc.backends.shader_interface import Interface
    from matc.specialise import ScenePlan

SPELLING = LightSpelling(
    constant=glsl_constant,
    uniform=lambda name: name,
    local=lambda name, width, value: f"{type_name(width)} {name} = {value};",
    variable=lambda name, width, value: f"{type_name(width)} {name} = {value};",
    select=lambda condition, yes, no: f"({condition} ? {yes} : {no})",
)


def final_colour(hdr: bool) -> list[str]:
    """matc_hdr: the HDR output's final colour (LDR's is matc_saturate)."""
    from matc.reference.lights import HDR_MAX  # a half float's largest

    if not hdr:
        return []
    top = glsl_float(HDR_MAX)
    return [
        "",
        f"// ---- Final colour (HDR): NaN becomes 0, the colour clamped to [0, {top}],",
        "// a half float's range, and the alpha to [0, 1]: finite, never clamped to 1 ----",
        "vec4 matc_hdr(vec4 c) {",
        "    c = mix(c, vec4(0.0), isnan(c));",
        f"    return vec4(clamp(c.rgb, 0.0, {top}), clamp(c.a, 0.0, 1.0));",
        "}",
    ]


def _unpacked() -> list[str]:
    """The frame functions' first lines after n (scene_lighting.UNPACKED_NOTE)."""
    from matc.reference import NORMAL_MAP_ZERO

    return [
        "    vec3 v = texel * 2.0 - 1.0;",
        "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        "    vec3 t_n = mix(vec3(0.0, 0.0, 1.0), v / largest,"
        f" bvec3(largest > {glsl_float(NORMAL_MAP_ZERO)}));",
    ]


def frame_functions(interface: Interface, explicit_layout: bool = False) -> list[str]:
    """The function that turns a normal map's (tangent-space) normal into eye space.
    `explicit_layout`: Vulkan, whose framebuffer's y runs down (Y_DOWN_NOTE)."""
    from matc.reference.lights import MIN_FRAME_SQUARED, TANGENT_FALLBACK

    scene = interface.scene
    assert scene is not None
    if interface.tangent_space:  # the vertex stage turned the lights into the frame
        return []
    if scene.tangent_frame == "mesh":
        return [
            "",
            "// A normal map's texel in eye space, through the mesh's (interpolated) frame.",
            *scene_lighting.UNPACKED_NOTE,
            "vec3 matc_tangent_to_eye(vec3 texel, vec3 normal, vec4 tangent) {",
            "    vec3 n = matc_normalize_or(normal, vec3(0.0, 0.0, 1.0));",
            *_unpacked(),
            f"    vec3 t = matc_normalize_or(tangent.xyz, {glsl_constant(TANGENT_FALLBACK)});",
            "    vec3 b = cross(n, t) * tangent.w;",
            "    return matc_normalize_or(mat3(t, b, n) * t_n, n);",
            "}",
        ]
    if scene.tangent_frame == "derivatives":
        return [
            "",
            "// A normal map's texel in eye space without mesh tangents: the cotangent frame",
            "// of the eye position and the uv's screen-space derivatives (Schueler 2013,",
            '// "Followup: normal mapping without precomputed tangents"); the mesh normal',
            "// where the uv does not change across the pixel.",
            *scene_lighting.UNPACKED_NOTE,
            *(scene_lighting.Y_DOWN_NOTE if explicit_layout else ()),
            "vec3 matc_cotangent_to_eye(vec3 texel, vec3 normal, vec3 p, vec2 uv) {",
            "    vec3 n = matc_normalize_or(normal, vec3(0.0, 0.0, 1.0));",
            *_unpacked(),
            "    vec3 dp1 = dFdx(p);",
            f"    vec3 dp2 = {'-' if explicit_layout else ''}dFdy(p);",
            "    vec2 duv1 = dFdx(uv);",
            f"    vec2 duv2 = {'-' if explicit_layout else ''}dFdy(uv);",
            "    vec3 dp2perp = cross(dp2, n);",
            "    vec3 dp1perp = cross(n, dp1);",
            "    vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;",
            "    vec3 b = dp2perp * duv1.y + dp1perp * duv2.y;",
            "    float size2 = max(dot(t, t), dot(b, b));",
            "    float scale = inversesqrt(size2);  // one scale for both: the frame's shape kept",
            "    vec3 turned = mat3(t * scale, b * scale, n) * t_n;",
            f"    bool framed = size2 > {glsl_float(MIN_FRAME_SQUARED)};  // else no frame: n",
            "    return matc_normalize_or(mix(n, turned, bvec3(framed)), n);",
            "}",
        ]
    return []


def parameters(interface: Interface) -> str:
    """The lighting function's parameters after the fields."""
    return ", ".join(f"vec3 {name}" for name in scene_lighting.lighting_parameters(interface))


def _ambient(interface: Interface) -> str:
    return scene_lighting.scene_ambient(interface, SPELLING)


def _blocks(interface: Interface, term: list[str]) -> list[str]:
    return scene_lighting.light_blocks(interface, SPELLING, term)


def blinn_phong(interface: Interface) -> list[str]:
    plan = interface.scene
    assert plan is not None
    view = interface.view
    fields = "vec3 diffuse, vec3 specular, float shininess" if view else "vec3 diffuse"
    total = f"{_ambient(interface)} * diffuse" if plan.ambient else "vec3(0.0)"
    term = [
        "        float cos_l = dot(n, l);",
        "        // a NaN normal keeps its NaN (max may drop it): the final colour maps it to 0",
        "        float n_dot_l = isnan(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]
    if view:
        term += [
            "        vec3 h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
            "        float n_dot_h = max(dot(n, h), 0.0);",
            "        float highlight = n_dot_l > 0.0"
            " ? matc_power(n_dot_h, max(shininess, 0.0)) : 0.0;",
            "        total += radiance * (diffuse * n_dot_l + specular * highlight);",
        ]
    else:
        term.append("        total += radiance * diffuse * n_dot_l;")
    return [
        "",
        f"vec3 blinn_phong({fields}, {parameters(interface)}) {{",
        f"    vec3 total = {total};",
        *_blocks(interface, term),
        "    return total;",
        "}",
    ]


def pbr(
    interface: Interface,
    parameters_of_fields: str,
    head: list[str],
    prelude: list[str],
    direct: list[str],
    ambient_term: str,
    explicit_layout: bool = False,
) -> list[str]:
    """matc_pbr for the scene, from the seed's pieces (matc.backends.glsl.lighting)."""
    signature = f"vec3 matc_pbr({parameters_of_fields}, {parameters(interface)}) {{"
    pieces = PbrPieces([], head, prelude, direct, ambient_term)
    return scene_lighting.scene_pbr(
        interface, SPELLING, signature, pieces, lambda: environment_spelling(explicit_layout)
    )


def environment_spelling(explicit_layout: bool) -> EnvironmentSpelling:
    """GLSL's: a samplerCube, or Vulkan's texture and sampler."""
    from matc.backends.glsl.target import sampler_object
    from matc.backends.scene_environment import EnvironmentSpelling

    def sample(names: EnvironmentNames, direction: str, lod: str) -> str:
        cube = names.specular
        if explicit_layout:
            cube = f"samplerCube({cube}, {sampler_object(names.unit)})"
        return f"textureLod({cube}, {direction}, {lod}).rgb"

    return EnvironmentSpelling(SPELLING, lambda m, v: f"{m} * {v}", sample, "exp2")


def environment_lines(interface: Interface, es: bool, explicit_layout: bool) -> list[str]:
    """The cube map's declarations in the Textures section."""
    from matc.backends.glsl.target import SET, sampler_object, texture_bindings

    names = interface.environment
    if names is None:
        return []
    what = "the environment's GGX-prefiltered cube map (manifest: scene.environment)"
    if not explicit_layout:
        precision = "highp " if es else ""  # ES's samplerCube is lowp by default
        return [f"uniform {precision}samplerCube {names.specular};  // unit {names.unit}: {what}"]
    texture, sampler = texture_bindings(names.unit)
    return [
        f"layout(set = {SET}, binding = {texture}) uniform textureCube {names.specular};"
        f"  // {what}",
        f"layout(set = {SET}, binding = {sampler}) uniform sampler {sampler_object(names.unit)};"
        f"  // {names.specular}'s filter (trilinear, clamp)",
    ]


def title(material: ir.Material, plan: ScenePlan) -> str:
    return scene_lighting.title(material.shading, plan)
