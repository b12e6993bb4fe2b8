"""The HLSL lighting code per shading model, ported from the WGSL backend's
(matc.backends.wgsl.lighting): the final colour's saturation every model
shares, the normalisation and the normal map's unpacking the lit ones share,
and each one's lighting (Blinn-Phong's, pbr's), written as the material's
interface needs.
The light's uniforms are members of the shader's cbuffer (global names)."""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from matc import ir
from matc.backends import scene_lighting
from matc.backends.helpers import Helper
from matc.backends.hlsl import scene
from matc.backends.hlsl.helpers import ISNAN, POWER
from matc.backends.hlsl.literals import hlsl_float
from matc.ir.shading import SHADING_MODELS, OutputStage
from matc.reference import NORMAL_MAP_ZERO, colour, pbr

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


def lighting_helpers(material: ir.Material, interface: Interface) -> list[tuple[Helper, int]]:
    """The guarded helpers the lighting code calls, with their widths."""
    wanted: list[tuple[Helper, int]] = [(ISNAN, 4)]
    if material.shading != "unlit":
        wanted += [(ISNAN, 1), (ISNAN, 3)]  # n_dot_l's, matc_normalize_or's
    if material.shading == "blinn_phong" and interface.view:
        wanted.append((POWER, 1))
    scene_stage = material.shading == "unlit" and interface.scene is not None
    if scene_stage and _stage(material, interface).active:  # a scene's output stage
        wanted.append((ISNAN, 3))
    return wanted


_TITLES = {
    "blinn_phong": "// ---- Lighting: Blinn-Phong (ambient + diffuse + specular),"
    " one directional light ----",
    "pbr": '// ---- Lighting: pbr (docs/language.md, "The pbr model") ----',
}


def lighting_functions(material: ir.Material, interface: Interface) -> list[str]:
    plan = interface.scene
    if plan is not None and plan.scene.output.hdr:
        out = scene.final_colour()
    else:
        out = [
            "",
            "// ---- Final colour: NaN becomes 0, then clamped to [0, 1], so it is always"
            " finite ----",
            "float4 matc_saturate(float4 c) {",
            f"    return saturate({ISNAN.name}(c) ? float4(0.0, 0.0, 0.0, 0.0) : c);",
            "}",
        ]
    if material.shading == "unlit":
        return out if plan is None else out + output_stage_functions(_stage(material, interface))
    out += [
        "",
        _TITLES[material.shading] if plan is None else scene_lighting.title(material.shading, plan),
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
    if interface.unpacks_normal:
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
    if plan is not None:
        return out + _scene_functions(material, interface)
    if material.shading == "pbr":
        return out + pbr_functions() + output_stage_functions(material.output_stage)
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


def _scene_functions(material: ir.Material, interface: Interface) -> list[str]:
    """The frame's function and the model's, for the written scene."""
    out = scene.frame_functions(interface) if interface.normal_map else []
    stage = output_stage_functions(_stage(material, interface))
    if material.shading == "blinn_phong":
        return out + scene.blinn_phong(interface) + stage
    pieces = scene_lighting.pbr_pieces(pbr_functions(), "float3 matc_pbr(")
    out += scene.pbr(interface, _pbr_parameters(), pieces)
    return out + stage


def _stage(material: ir.Material, interface: Interface) -> OutputStage:
    """The output stage a scene's shaders write (matc.backends.scene_environment)."""
    from matc.backends.scene_environment import output_stage

    return output_stage(material, interface.scene)


def _n_dot_l() -> list[str]:
    return [
        "    // A NaN normal (a component was inf) keeps its NaN, which max may drop, so the",
        "    // final colour maps it to 0 (docs/language.md, the lighting's edges).",
        "    float cos_l = dot(n, l);",
        f"    float n_dot_l = {ISNAN.name}(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]


@cache  # pure, and the table's 512 literals are most of a pbr shader's writing time
def _pbr_text() -> tuple[str, ...]:
    return tuple(_pbr_lines())


def pbr_functions() -> list[str]:
    return list(_pbr_text())


def _pbr_lines() -> list[str]:
    """The DFG table and its lookup, then matc_pbr (GLSL's, matc.reference.pbr's)."""
    size, last = pbr.DFG_SIZE, pbr.DFG_SIZE - 1
    table = pbr.dfg_table()
    entries = [f"float2({hlsl_float(a)}, {hlsl_float(b)})" for row in table for a, b in row]
    rows = [", ".join(entries[i : i + 4]) for i in range(0, len(entries), 4)]
    isnan = ISNAN.name
    return [
        "",
        "// glTF 2.0 metallic-roughness (GGX), one directional light and a uniform ambient",
        "// environment (split sum). The GGX lobe's directional albedo (A, B):",
        f"// row j roughness j / {last}, column i n.v (i / {last})^2 (matc.reference.pbr).",
        "// static, not const: SPIR-V copies a const array indexed at run time at each use.",
        f"static float2 matc_dfg_table[{size * size}] = {{",
        *(f"    {row}{',' if k < len(rows) - 1 else ''}" for k, row in enumerate(rows)),
        "};",
        "",
        "// (A, B) at (n.v, roughness): bilinear in (sqrt(n.v), roughness)",
        "float2 matc_dfg(float n_dot_v, float roughness) {",
        "    float2 st = float2(sqrt(clamp(n_dot_v, 0.0, 1.0)), clamp(roughness, 0.0, 1.0))"
        f" * {last}.0;",
        f"    float2 cell = min(floor(st), float2({last - 1}.0, {last - 1}.0));",
        "    float2 f = st - cell;",
        f"    int i = (int)cell.x + {size} * (int)cell.y;",
        "    float2 bottom = lerp(matc_dfg_table[i], matc_dfg_table[i + 1], f.x);",
        f"    float2 top = lerp(matc_dfg_table[i + {size}], matc_dfg_table[i + {size + 1}], f.x);",
        "    return lerp(bottom, top, f.y);",
        "}",
        "",
        f"float3 matc_pbr({_pbr_parameters()}, float3 n, float3 l, float3 v) {{",
        "    // each field into its range; NaN counts as the range's low end",
        *_pbr_clamps(),
        "    // a normal with an infinite component is NaN: only the emission is left",
        f"    if (any({isnan}(n))) {{ return emissive; }}",
        f"    float alpha = max(roughness * roughness, {hlsl_float(pbr.MIN_ALPHA)});  // GGX width",
        "    float a2 = alpha * alpha;",
        "    float t = 1.0 - 2.0 / (ior + 1.0);  // (ior - 1) / (ior + 1), 1 at an infinite ior",
        "    float f0_d = t * t * specular;  // the dielectric's f0 and f90 (= specular)",
        "    float3 f0 = lerp(float3(f0_d, f0_d, f0_d), base_color, metallic);",
        "    float3 f90 = lerp(float3(specular, specular, specular), float3(1.0, 1.0, 1.0),"
        " metallic);",
        f"    float n_dot_v = max(dot(n, v), {hlsl_float(pbr.MIN_N_DOT_V)});",
        "    float2 dfg = matc_dfg(n_dot_v, roughness);",
        "    // multiple scattering: the lobe scaled by 1 + f0 (1 / E - 1), E = A + B",
        "    float e_inv = 1.0 / (dfg.x + dfg.y) - 1.0;",
        "    float3 comp = 1.0 + f0 * e_inv;",
        "    // the diffuse gets what the dielectric's lobe does not reflect",
        "    float e_d = (f0_d * dfg.x + specular * dfg.y) * (1.0 + f0_d * e_inv);",
        "    float diffuse_weight = 1.0 - e_d;",
        "    float3 diffuse = base_color * (1.0 - metallic) * diffuse_weight;",
        "    float n_dot_l = clamp(dot(n, l), 0.0, 1.0);  // 0: the light is behind",
        "    float3 h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
        "    float n_dot_h = clamp(dot(n, h), 0.0, 1.0);",
        "    float v_dot_h = clamp(dot(v, h), 0.0, 1.0);",
        "    // GGX as alpha / (|n x h|^2 + (n.h alpha)^2), squared: no 1 - (n.h)^2 cancellation;",
        "    // 0 where n.h <= 0: a microfacet facing away reflects nothing",
        "    float3 n_x_h = cross(n, h);",
        "    float k = n_dot_h > 0.0 ? alpha / (dot(n_x_h, n_x_h) + n_dot_h * n_dot_h * a2) : 0.0;",
        "    float ggx_v = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);",
        "    float ggx_l = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);",
        "    float d_vis = k * k * 0.5 / (ggx_v + ggx_l);  // pi D V: height-correlated Smith",
        "    float w = 1.0 - v_dot_h;",
        "    float3 fresnel = f0 + (f90 - f0) * (w * w * w * w * w);",
        "    // the light's irradiance is pi x its intensity: a white Lambert surface shows it",
        "    float3 direct = (diffuse + fresnel * d_vis * comp) * n_dot_l;",
        "    float3 ambient = (diffuse + (f0 * dfg.x + f90 * dfg.y) * comp) * occlusion;",
        "    return LightColor * (LightDiffuseIntensity * direct"
        " + LightAmbientIntensity * ambient) + emissive;",
        "}",
    ]


def _pbr_fields() -> list[tuple[str, int, tuple[float, float]]]:
    """(name, width, clamp) of matc_pbr's fields: shader_interface.lighting_fields' order."""
    model = SHADING_MODELS["pbr"]
    return [(f.name, f.width, f.clamp) for f in model.fields if f.clamp is not None]


def _pbr_parameters() -> str:
    return ", ".join(f"{'float' if w == 1 else f'float{w}'} {n}" for n, w, _ in _pbr_fields())


def _splat(width: int, literal: str) -> str:
    return literal if width == 1 else f"float{width}({', '.join([literal] * width)})"


def _pbr_clamps() -> list[str]:
    lines: list[str] = []
    for name, width, (low, high) in _pbr_fields():
        lo = _splat(width, hlsl_float(low))
        sane = f"{ISNAN.name}({name}) ? {lo} : {name}"
        if high == float("inf"):
            bound = f"max({sane}, {lo})"
        else:
            bound = f"clamp({sane}, {lo}, {_splat(width, hlsl_float(high))})"
        lines.append(f"    {name} = {bound};")
    return lines


# ---- pbr's output stage (matc.reference.colour's numbers and order) ----


def output_stage_functions(stage: OutputStage) -> list[str]:
    """matc_output_stage, the lit colour as written; nothing where the stage is off."""
    if not stage.active:
        return []
    tonemap = {"aces": _aces, "neutral": _neutral}
    steps = tonemap[stage.tonemap]() if stage.tonemap else []
    steps.append("    c = saturate(c);")
    steps += _srgb() if stage.encoding else []
    zero, top = _splat(3, "0.0"), _splat(3, hlsl_float(colour.MAX_INPUT))
    return [
        "",
        stage.title(),
        "float3 matc_output_stage(float3 c) {",
        f"    c = clamp({ISNAN.name}(c) ? {zero} : c, {zero}, {top});",
        *steps,
        "    return c;",
        "}",
    ]


def _mat3(matrix: colour.Matrix) -> str:
    """HLSL's float3x3 takes rows (and mul(m, c) is m @ c)."""
    return "float3x3(" + ", ".join(hlsl_float(x) for row in matrix for x in row) + ")"


def _aces() -> list[str]:
    a, b, c, d, e = (hlsl_float(x) for x in colour.ACES_CURVE)
    return [
        f"    c = mul({_mat3(colour.ACES_INPUT)}, c);",
        f"    c = (c * (c + {a}) - {b}) / (c * ({c} * c + {d}) + {e});",
        f"    c = mul({_mat3(colour.ACES_OUTPUT)}, c);",
    ]


def _neutral() -> list[str]:
    start, dark = hlsl_float(colour.NEUTRAL_START), hlsl_float(colour.NEUTRAL_DARK)
    return [
        "    float x = min(c.r, min(c.g, c.b));",
        f"    c -= x < {dark} ? x - 6.25 * x * x : {hlsl_float(colour.NEUTRAL_OFFSET)};",
        "    float peak = max(c.r, max(c.g, c.b));",
        f"    if (peak >= {start}) {{",
        f"        float d = 1.0 - {start};",
        f"        float new_peak = 1.0 - d * d / (peak + d - {start});",
        f"        float g = 1.0 - 1.0 / ({hlsl_float(colour.NEUTRAL_DESATURATION)}"
        " * (peak - new_peak) + 1.0);",
        f"        c = lerp(c * (new_peak / peak), {_splat(3, 'new_peak')}, g);",
        "    }",
    ]


def _srgb() -> list[str]:
    cut = hlsl_float(colour.SRGB_BREAK)
    scale, offset = hlsl_float(colour.SRGB_SCALE), hlsl_float(colour.SRGB_OFFSET)
    exponent = _splat(3, hlsl_float(colour.SRGB_EXPONENT))
    high = f"{scale} * pow(max(c, {cut}), {exponent}) - {offset}"
    return [f"    c = c <= {cut} ? {hlsl_float(colour.SRGB_SLOPE)} * c : {high};"]
