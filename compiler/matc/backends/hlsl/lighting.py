"""The HLSL lighting code per shading model, ported from the WGSL backend's
(matc.backends.wgsl.lighting): the final colour's saturation every model
shares, and Blinn-Phong's functions (normalisation, the normal map's
unpacking, the lighting itself), written as the material's interface needs.
The light's uniforms are members of the shader's cbuffer (global names)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc import ir
from matc.backends.helpers import Helper
from matc.backends.hlsl.helpers import ISNAN, POWER
from matc.backends.hlsl.literals import hlsl_float
from matc.reference import NORMAL_MAP_ZERO

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


def lighting_helpers(material: ir.Material, interface: Interface) -> list[tuple[Helper, int]]:
    """The guarded helpers the lighting code calls, with their widths."""
    wanted: list[tuple[Helper, int]] = [(ISNAN, 4)]
    if material.shading != "unlit":
        wanted += [(ISNAN, 1), (ISNAN, 3)]  # n_dot_l's, matc_normalize_or's
    if interface.view:
        wanted.append((POWER, 1))
    return wanted


def lighting_functions(material: ir.Material, interface: Interface) -> list[str]:
    out = [
        "",
        "// ---- Final colour: NaN becomes 0, then clamped to [0, 1], so it is always finite ----",
        "float4 matc_saturate(float4 c) {",
        f"    return saturate({ISNAN.name}(c) ? float4(0.0, 0.0, 0.0, 0.0) : c);",
        "}",
    ]
    if material.shading == "unlit":
        return out
    out += [
        "",
        "// ---- Lighting: Blinn-Phong (ambient + diffuse + specular), one directional light ----",
        "// v / |v|, or `fallback` where v is (nearly) zero. Scaled by its largest component",
        "// first, so no vector is too long (or too short) for 32-bit dot products.",
        "float3 matc_normalize_or(float3 v, float3 fallback) {",
        "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        "    // NaN anywhere in v: max may drop a NaN, so it is tested on its own",
        f"    if (!(largest > 1.0e-15) || any({ISNAN.name}(v))) {{ return fallback; }}",
        "    float3 unit = v / largest;",
        "    return unit * rsqrt(dot(unit, unit));",
        "}",
    ]
    if interface.normal_map:
        out += [
            "",
            "// texel * 2 - 1, normalised; the mesh normal where no component is past 2^-7:",
            "// 8-bit 127 and 128 and their blends, whose direction is rounding noise.",
            "float3 matc_unpack_normal(float3 texel) {",
            "    float3 v = texel * 2.0 - 1.0;",
            "    float largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
            f"    if (!(largest > {hlsl_float(NORMAL_MAP_ZERO)}))"
            " { return float3(0.0, 0.0, 1.0); }",
            "    return matc_normalize_or(v, float3(0.0, 0.0, 1.0));",
            "}",
        ]
    if interface.view:
        out += [
            "",
            "float3 blinn_phong(float3 diffuse, float3 specular, float shininess,"
            " float3 n, float3 l, float3 v) {",
            *_n_dot_l(),
            "    float3 h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
            "    float n_dot_h = max(dot(n, h), 0.0);",
            "    // the power node's rule: 0^0 = 1, so shininess 0 lights every lit point fully",
            f"    float highlight = (n_dot_l > 0.0) ? {POWER.name}(n_dot_h, max(shininess, 0.0))"
            " : 0.0;",
            "    float3 ambient = LightAmbientIntensity * LightColor * diffuse;",
            "    float3 direct = LightDiffuseIntensity * LightColor * (diffuse * n_dot_l"
            " + specular * highlight);",
            "    return ambient + direct;",
            "}",
        ]
    else:
        out += [
            "",
            "float3 blinn_phong(float3 diffuse, float3 n, float3 l) {",
            *_n_dot_l(),
            "    float3 ambient = LightAmbientIntensity * LightColor * diffuse;",
            "    return ambient + LightDiffuseIntensity * LightColor * diffuse * n_dot_l;",
            "}",
        ]
    return out


def _n_dot_l() -> list[str]:
    return [
        "    // A NaN normal (a component was inf) keeps its NaN, which max may drop, so the",
        "    // final colour maps it to 0 (docs/language.md, the lighting's edges).",
        "    float cos_l = dot(n, l);",
        f"    float n_dot_l = {ISNAN.name}(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]
