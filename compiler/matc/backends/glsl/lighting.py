"""The GLSL lighting code per shading model: the final colour's saturation every
model shares, and Blinn-Phong's functions (normalisation, the normal map's
unpacking, the lighting itself), written as the material's interface needs."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc import ir
from matc.backends.glsl.literals import glsl_float
from matc.reference import NORMAL_MAP_ZERO

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


def lighting_functions(material: ir.Material, interface: Interface) -> list[str]:
    out = [
        "",
        "// ---- Final colour: NaN becomes 0, then clamped to [0, 1], so it is always finite ----",
        "vec4 matc_saturate(vec4 c) {",
        "    return clamp(mix(c, vec4(0.0), isnan(c)), 0.0, 1.0);",
        "}",
    ]
    if material.shading == "unlit":
        return out
    out += [
        "",
        "// ---- Lighting: Blinn-Phong (ambient + diffuse + specular), one directional light ----",
        "// v / |v|, or `fallback` where v is (nearly) zero. Scaled by its largest component",
        "// first, so no vector is too long (or too short) for 32-bit dot products.",
        "vec3 matc_normalize_or(vec3 v, vec3 fallback) {",
        "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        "    // NaN anywhere in v: max may drop a NaN, so it is tested on its own",
        "    if (!(largest > 1.0e-15) || any(isnan(v))) return fallback;",
        "    vec3 unit = v / largest;",
        "    return unit * inversesqrt(dot(unit, unit));",
        "}",
    ]
    if interface.normal_map:
        out += [
            "",
            "// texel * 2 - 1, normalised; the mesh normal where no component is past 2^-7:",
            "// 8-bit 127 and 128 and their blends, whose direction is rounding noise.",
            "vec3 matc_unpack_normal(vec3 texel) {",
            "    vec3 v = texel * 2.0 - 1.0;",
            "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
            f"    if (!(largest > {glsl_float(NORMAL_MAP_ZERO)})) return vec3(0.0, 0.0, 1.0);",
            "    return matc_normalize_or(v, vec3(0.0, 0.0, 1.0));",
            "}",
        ]
    if interface.view:
        out += [
            "",
            "vec3 blinn_phong(vec3 diffuse, vec3 specular, float shininess,"
            " vec3 n, vec3 l, vec3 v) {",
            *_n_dot_l(),
            "    vec3 h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
            "    float n_dot_h = max(dot(n, h), 0.0);",
            "    // the power node's rule: 0^0 = 1, so shininess 0 lights every lit point fully",
            "    float highlight = n_dot_l > 0.0 ? matc_power(n_dot_h, max(shininess, 0.0)) : 0.0;",
            "    vec3 ambient = LightAmbientIntensity * LightColor * diffuse;",
            "    vec3 direct = LightDiffuseIntensity * LightColor * (diffuse * n_dot_l"
            " + specular * highlight);",
            "    return ambient + direct;",
            "}",
        ]
    else:
        out += [
            "",
            "vec3 blinn_phong(vec3 diffuse, vec3 n, vec3 l) {",
            *_n_dot_l(),
            "    vec3 ambient = LightAmbientIntensity * LightColor * diffuse;",
            "    return ambient + LightDiffuseIntensity * LightColor * diffuse * n_dot_l;",
            "}",
        ]
    return out


def _n_dot_l() -> list[str]:
    return [
        "    // A NaN normal (a component was inf) keeps its NaN, which max may drop, so the",
        "    // final colour maps it to 0 (docs/language.md, the lighting's edges).",
        "    float cos_l = dot(n, l);",
        "    float n_dot_l = isnan(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]
