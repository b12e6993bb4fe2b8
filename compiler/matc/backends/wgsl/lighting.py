"""The WGSL lighting code per shading model, ported from the GLSL backend's
(matc.backends.glsl.lighting): the final colour's saturation every model
shares, and Blinn-Phong's functions (normalisation, the normal map's
unpacking, the lighting itself), written as the material's interface needs.
The light's uniforms are members of the module's uniform struct."""

from __future__ import annotations

from typing import TYPE_CHECKING

from matc import ir
from matc.backends.wgsl.helpers import ISNAN, POWER, Helper
from matc.backends.wgsl.literals import wgsl_float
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
        "fn matc_saturate(c: vec4f) -> vec4f {",
        f"    return saturate(select(c, vec4f(0.0), {ISNAN.at(4)}(c)));",
        "}",
    ]
    if material.shading == "unlit":
        return out
    out += [
        "",
        "// ---- Lighting: Blinn-Phong (ambient + diffuse + specular), one directional light ----",
        "// v / |v|, or `fallback` where v is (nearly) zero. Scaled by its largest component",
        "// first, so no vector is too long (or too short) for 32-bit dot products.",
        "fn matc_normalize_or(v: vec3f, fallback: vec3f) -> vec3f {",
        "    let largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
        "    // NaN anywhere in v: max may drop a NaN, so it is tested on its own",
        f"    if (!(largest > 1.0e-15) || any({ISNAN.at(3)}(v))) {{ return fallback; }}",
        "    let unit = v / largest;",
        "    return unit * inverseSqrt(dot(unit, unit));",
        "}",
    ]
    if interface.normal_map:
        out += [
            "",
            "// texel * 2 - 1, normalised; the mesh normal where no component is past 2^-7:",
            "// 8-bit 127 and 128 and their blends, whose direction is rounding noise.",
            "fn matc_unpack_normal(texel: vec3f) -> vec3f {",
            "    let v = texel * 2.0 - 1.0;",
            "    let largest = max(max(abs(v.x), abs(v.y)), abs(v.z));",
            f"    if (!(largest > {wgsl_float(NORMAL_MAP_ZERO)}))"
            " { return vec3f(0.0, 0.0, 1.0); }",
            "    return matc_normalize_or(v, vec3f(0.0, 0.0, 1.0));",
            "}",
        ]
    light = "uniforms.LightColor"
    if interface.view:
        out += [
            "",
            "fn blinn_phong(diffuse: vec3f, specular: vec3f, shininess: f32,"
            " n: vec3f, l: vec3f, v: vec3f) -> vec3f {",
            *_n_dot_l(),
            "    let h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
            "    let n_dot_h = max(dot(n, h), 0.0);",
            "    // the power node's rule: 0^0 = 1, so shininess 0 lights every lit point fully",
            f"    let highlight = select(0.0, {POWER.at(1)}(n_dot_h, max(shininess, 0.0)),"
            " n_dot_l > 0.0);",
            f"    let ambient = uniforms.LightAmbientIntensity * {light} * diffuse;",
            f"    let direct = uniforms.LightDiffuseIntensity * {light} * (diffuse * n_dot_l"
            " + specular * highlight);",
            "    return ambient + direct;",
            "}",
        ]
    else:
        out += [
            "",
            "fn blinn_phong(diffuse: vec3f, n: vec3f, l: vec3f) -> vec3f {",
            *_n_dot_l(),
            f"    let ambient = uniforms.LightAmbientIntensity * {light} * diffuse;",
            f"    return ambient + uniforms.LightDiffuseIntensity * {light} * diffuse * n_dot_l;",
            "}",
        ]
    return out


def _n_dot_l() -> list[str]:
    return [
        "    // A NaN normal (a component was inf) keeps its NaN, which max may drop, so the",
        "    // final colour maps it to 0 (docs/language.md, the lighting's edges).",
        "    let cos_l = dot(n, l);",
        f"    let n_dot_l = select(max(cos_l, 0.0), cos_l, {ISNAN.at(1)}(cos_l));",
    ]
