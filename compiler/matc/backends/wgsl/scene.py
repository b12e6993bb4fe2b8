"""WGSL's lighting for a written scene (`matc build --scene`), GLSL's
(matc.backends.glsl.scene) in WGSL: the lighting function with one block per
light (matc.backends.scene_lighting), the ambient term the scene has, the
eye-space normal of a normal map (the mesh's tangent frame, or one from
screen-space derivatives) and the HDR output's final colour."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc.backends import scene_lighting
from matc.backends.scene_lighting import LightSpelling, PbrPieces
from matc.backends.wgsl.helpers import ISNAN, POWER
from matc.backends.wgsl.literals import wgsl_constant, wgsl_float

if TYPE_CHECKING:
    from matc.backends.scene_environment import EnvironmentNames, EnvironmentSpelling
    from matc.backends.shader_interface import Interface

SPELLING = LightSpelling(
    constant=wgsl_constant,
    uniform=lambda name: f"uniforms.{name}",
    local=lambda name, width, value: f"let {name} = {value};",
    variable=lambda name, width, value: f"var {name} = {value};",
    select=lambda condition, yes, no: f"select({no}, {yes}, {condition})",
)


def final_colour() -> list[str]:
    """matc_hdr: the HDR output's final colour (LDR's is matc_saturate)."""
    from matc.reference.lights import HDR_MAX  # a half float's largest

    top = wgsl_float(HDR_MAX)
    return [
        "",
        f"// ---- Final colour (HDR): NaN becomes 0, the colour clamped to [0, {top}],",
        "// a half float's range, and the alpha to [0, 1]: finite, never clamped to 1 ----",
        "fn matc_hdr(c_in: vec4f) -> vec4f {",
        f"    let c = select(c_in, vec4f(0.0), {ISNAN.at(4)}(c_in));",
        f"    return vec4f(clamp(c.rgb, vec3f(0.0), vec3f({top})), clamp(c.a, 0.0, 1.0));",
        "}",
    ]


def _unpacked() -> list[str]:
    """The frame functions' first lines after n (scene_lighting.UNPACKED_NOTE)."""
    from matc.reference import NORMAL_MAP_ZERO

    return [
        "    let v = texel * 2.0 - 1.0;",
        "    let largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        "    let t_n = select(vec3f(0.0, 0.0, 1.0), v / largest,"
        f" largest > {wgsl_float(NORMAL_MAP_ZERO)});",
    ]


def frame_functions(interface: Interface) -> list[str]:
    """The function that turns a normal map's (tangent-space) normal into eye space."""
    from matc.reference.lights import MIN_FRAME_SQUARED, TANGENT_FALLBACK

    plan = interface.scene
    assert plan is not None
    if interface.tangent_space:  # the vertex stage turned the lights into the frame
        return []
    up = "vec3f(0.0, 0.0, 1.0)"
    if plan.tangent_frame == "mesh":
        return [
            "",
            "// A normal map's texel in eye space, through the mesh's (interpolated) frame.",
            *scene_lighting.UNPACKED_NOTE,
            "fn matc_tangent_to_eye(texel: vec3f, normal: vec3f, tangent: vec4f) -> vec3f {",
            f"    let n = matc_normalize_or(normal, {up});",
            *_unpacked(),
            f"    let t = matc_normalize_or(tangent.xyz, {wgsl_constant(TANGENT_FALLBACK)});",
            "    let b = cross(n, t) * tangent.w;",
            "    return matc_normalize_or(t * t_n.x + b * t_n.y + n * t_n.z, n);",
            "}",
        ]
    return [
        "",
        "// A normal map's texel in eye space without mesh tangents: the cotangent frame",
        "// of the eye position and the uv's screen-space derivatives (Schueler 2013,",
        '// "Followup: normal mapping without precomputed tangents"); the mesh normal',
        "// where the uv does not change across the pixel.",
        *scene_lighting.UNPACKED_NOTE,
        *scene_lighting.Y_DOWN_NOTE,
        "fn matc_cotangent_to_eye(texel: vec3f, normal: vec3f, p: vec3f, uv: vec2f) -> vec3f {",
        "    let dp1 = dpdx(p);",
        "    let dp2 = -dpdy(p);",
        "    let duv1 = dpdx(uv);",
        "    let duv2 = -dpdy(uv);",
        f"    let n = matc_normalize_or(normal, {up});",
        *_unpacked(),
        "    let dp2perp = cross(dp2, n);",
        "    let dp1perp = cross(n, dp1);",
        "    let t = dp2perp * duv1.x + dp1perp * duv2.x;",
        "    let b = dp2perp * duv1.y + dp1perp * duv2.y;",
        "    let size2 = max(dot(t, t), dot(b, b));",
        "    let scale = inverseSqrt(size2);  // one scale for both: the frame's shape kept",
        "    let turned = t * (scale * t_n.x) + b * (scale * t_n.y) + n * t_n.z;",
        f"    let framed = size2 > {wgsl_float(MIN_FRAME_SQUARED)};  // else no frame: n",
        "    return matc_normalize_or(select(n, turned, framed), n);",
        "}",
    ]


def _parameters(interface: Interface) -> str:
    """The lighting function's parameters after the fields."""
    return ", ".join(f"{name}: vec3f" for name in scene_lighting.lighting_parameters(interface))


def blinn_phong(interface: Interface) -> list[str]:
    plan = interface.scene
    assert plan is not None
    view = interface.view
    fields = "diffuse: vec3f, specular: vec3f, shininess: f32" if view else "diffuse: vec3f"
    ambient = scene_lighting.scene_ambient(interface, SPELLING)
    total = f"{ambient} * diffuse" if plan.ambient else "vec3f(0.0)"
    term = [
        "        let cos_l = dot(n, l);",
        "        // a NaN normal keeps its NaN (max may drop it): the final colour maps it to 0",
        f"        let n_dot_l = select(max(cos_l, 0.0), cos_l, {ISNAN.at(1)}(cos_l));",
    ]
    if view:
        term += [
            "        let h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
            "        let n_dot_h = max(dot(n, h), 0.0);",
            f"        let highlight = select(0.0, {POWER.at(1)}(n_dot_h, max(shininess, 0.0)),"
            " n_dot_l > 0.0);",
            "        total += radiance * (diffuse * n_dot_l + specular * highlight);",
        ]
    else:
        term.append("        total += radiance * diffuse * n_dot_l;")
    return [
        "",
        f"fn blinn_phong({fields}, {_parameters(interface)}) -> vec3f {{",
        f"    var total = {total};",
        *scene_lighting.light_blocks(interface, SPELLING, term),
        "    return total;",
        "}",
    ]


def pbr(interface: Interface, fields: str, pieces: PbrPieces) -> list[str]:
    """matc_pbr for the scene, from the seed's pieces (matc.backends.wgsl.lighting)."""
    signature = f"fn matc_pbr({fields}, {_parameters(interface)}) -> vec3f {{"
    return scene_lighting.scene_pbr(interface, SPELLING, signature, pieces, environment_spelling)


def environment_spelling() -> EnvironmentSpelling:
    """WGSL's: the cube map's texture and sampler."""
    from matc.backends.scene_environment import EnvironmentSpelling

    def sample(names: EnvironmentNames, direction: str, lod: str) -> str:
        return f"textureSampleLevel({names.specular}, {names.sampler}, {direction}, {lod}).rgb"

    return EnvironmentSpelling(SPELLING, lambda m, v: f"{m} * {v}", sample, "exp2")
