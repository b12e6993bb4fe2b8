"""HLSL's lighting for a written scene (`matc build --scene`), GLSL's
(matc.backends.glsl.scene) in HLSL: the lighting function with one block per
light (matc.backends.scene_lighting), the ambient term the scene has, the
eye-space normal of a normal map (the mesh's tangent frame, or one from
screen-space derivatives) and the HDR output's final colour."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc.backends import scene_lighting
from matc.backends.hlsl.helpers import ISNAN, POWER
from matc.backends.hlsl.literals import hlsl_constant, hlsl_float, hlsl_type
from matc.backends.scene_lighting import LightSpelling, PbrPieces

if TYPE_CHECKING:
    from matc.backends.scene_environment import EnvironmentNames, EnvironmentSpelling
    from matc.backends.shader_interface import Interface

SPELLING = LightSpelling(
    constant=hlsl_constant,
    uniform=lambda name: name,  # the constant buffer's members are globals
    local=lambda name, width, value: f"{hlsl_type(width)} {name} = {value};",
    variable=lambda name, width, value: f"{hlsl_type(width)} {name} = {value};",
    select=lambda condition, yes, no: f"(({condition}) ? {yes} : {no})",
)
UP = "float3(0.0, 0.0, 1.0)"


def final_colour() -> list[str]:
    """matc_hdr: the HDR output's final colour (LDR's is matc_saturate)."""
    from matc.reference.lights import HDR_MAX  # a half float's largest

    top = hlsl_float(HDR_MAX)
    return [
        "",
        f"// ---- Final colour (HDR): NaN becomes 0, the colour clamped to [0, {top}],",
        "// a half float's range, and the alpha to [0, 1]: finite, never clamped to 1 ----",
        "float4 matc_hdr(float4 c) {",
        f"    c = {ISNAN.name}(c) ? float4(0.0, 0.0, 0.0, 0.0) : c;",
        f"    return float4(clamp(c.rgb, 0.0, {top}), clamp(c.a, 0.0, 1.0));",
        "}",
    ]


def _unpacked() -> list[str]:
    """The frame functions' first lines after n (scene_lighting.UNPACKED_NOTE)."""
    from matc.reference import NORMAL_MAP_ZERO

    return [
        "    float3 v = texel * 2.0 - 1.0;",
        "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        f"    float3 t_n = (largest > {hlsl_float(NORMAL_MAP_ZERO)}) ? v / largest : {UP};",
    ]


def frame_functions(interface: Interface) -> list[str]:
    """The function that turns a normal map's (tangent-space) normal into eye space."""
    from matc.reference.lights import MIN_FRAME_SQUARED, TANGENT_FALLBACK

    plan = interface.scene
    assert plan is not None
    if interface.tangent_space:  # the vertex stage turned the lights into the frame
        return []
    if plan.tangent_frame == "mesh":
        return [
            "",
            "// A normal map's texel in eye space, through the mesh's (interpolated) frame.",
            *scene_lighting.UNPACKED_NOTE,
            "float3 matc_tangent_to_eye(float3 texel, float3 normal, float4 tangent) {",
            f"    float3 n = matc_normalize_or(normal, {UP});",
            *_unpacked(),
            f"    float3 t = matc_normalize_or(tangent.xyz, {hlsl_constant(TANGENT_FALLBACK)});",
            "    float3 b = cross(n, t) * tangent.w;",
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
        "float3 matc_cotangent_to_eye(float3 texel, float3 normal, float3 p, float2 uv) {",
        "    float3 dp1 = ddx(p);",
        "    float3 dp2 = -ddy(p);",
        "    float2 duv1 = ddx(uv);",
        "    float2 duv2 = -ddy(uv);",
        f"    float3 n = matc_normalize_or(normal, {UP});",
        *_unpacked(),
        "    float3 dp2perp = cross(dp2, n);",
        "    float3 dp1perp = cross(n, dp1);",
        "    float3 t = dp2perp * duv1.x + dp1perp * duv2.x;",
        "    float3 b = dp2perp * duv1.y + dp1perp * duv2.y;",
        "    float size2 = max(dot(t, t), dot(b, b));",
        "    float scale = rsqrt(size2);  // one scale for both: the frame's shape kept",
        "    float3 turned = t * (scale * t_n.x) + b * (scale * t_n.y) + n * t_n.z;",
        f"    bool framed = size2 > {hlsl_float(MIN_FRAME_SQUARED)};  // else no frame: n",
        "    return matc_normalize_or(framed ? turned : n, n);",
        "}",
    ]


def _parameters(interface: Interface) -> str:
    """The lighting function's parameters after the fields."""
    return ", ".join(f"float3 {name}" for name in scene_lighting.lighting_parameters(interface))


def blinn_phong(interface: Interface) -> list[str]:
    plan = interface.scene
    assert plan is not None
    view = interface.view
    fields = "float3 diffuse, float3 specular, float shininess" if view else "float3 diffuse"
    ambient = scene_lighting.scene_ambient(interface, SPELLING)
    total = f"{ambient} * diffuse" if plan.ambient else "float3(0.0, 0.0, 0.0)"
    term = [
        "        float cos_l = dot(n, l);",
        "        // a NaN normal keeps its NaN (max may drop it): the final colour maps it to 0",
        f"        float n_dot_l = {ISNAN.name}(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]
    if view:
        term += [
            "        // l + v = 0: the light faces the eye",
            "        float3 h = matc_normalize_or(l + v, n);",
            "        float n_dot_h = max(dot(n, h), 0.0);",
            "        float highlight = (n_dot_l > 0.0)"
            f" ? {POWER.name}(n_dot_h, max(shininess, 0.0)) : 0.0;",
            "        total += radiance * (diffuse * n_dot_l + specular * highlight);",
        ]
    else:
        term.append("        total += radiance * diffuse * n_dot_l;")
    return [
        "",
        f"float3 blinn_phong({fields}, {_parameters(interface)}) {{",
        f"    float3 total = {total};",
        *scene_lighting.light_blocks(interface, SPELLING, term),
        "    return total;",
        "}",
    ]


def pbr(interface: Interface, fields: str, pieces: PbrPieces) -> list[str]:
    """matc_pbr for the scene, from the seed's pieces (matc.backends.hlsl.lighting)."""
    signature = f"float3 matc_pbr({fields}, {_parameters(interface)}) {{"
    return scene_lighting.scene_pbr(interface, SPELLING, signature, pieces, environment_spelling)


def environment_spelling() -> EnvironmentSpelling:
    """HLSL's: the cube map's texture and sampler."""
    from matc.backends.scene_environment import EnvironmentSpelling

    def sample(names: EnvironmentNames, direction: str, lod: str) -> str:
        return f"{names.specular}.SampleLevel({names.sampler}, {direction}, {lod}).rgb"

    return EnvironmentSpelling(SPELLING, lambda m, v: f"mul({m}, {v})", sample, "exp2")
