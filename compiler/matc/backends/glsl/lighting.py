"""The GLSL lighting code per shading model: the final colour's saturation every
model shares, the normalisation and the normal map's unpacking the lit ones
share, and each one's lighting (Blinn-Phong's, pbr's: matc.reference.pbr is its
float64 twin and holds its constants), written as the material's interface needs."""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from matc import ir
from matc.backends.glsl.literals import glsl_float
from matc.ir.shading import SHADING_MODELS, OutputStage
from matc.reference import NORMAL_MAP_ZERO, colour, pbr

if TYPE_CHECKING:
    from matc.backends.shader_interface import Interface


_TITLES = {
    "blinn_phong": "// ---- Lighting: Blinn-Phong (ambient + diffuse + specular),"
    " one directional light ----",
    "pbr": '// ---- Lighting: pbr (docs/language.md, "The pbr model") ----',
}


def final_function(interface: Interface) -> str:
    """The function main writes the final colour through: LDR's or HDR's."""
    plan = interface.scene
    return "matc_hdr" if plan is not None and plan.scene.output.hdr else "matc_saturate"


def lighting_functions(
    material: ir.Material, interface: Interface, explicit: bool = False
) -> list[str]:
    """`explicit`: the target binds textures and samplers apart (Vulkan)."""
    plan = interface.scene
    if final_function(interface) == "matc_hdr":
        from matc.backends.glsl import scene  # (cold start: loaded for a scene)

        out = scene.final_colour(True)
    else:
        out = [
            "",
            "// ---- Final colour: NaN becomes 0, then clamped to [0, 1], so it is always"
            " finite ----",
            "vec4 matc_saturate(vec4 c) {",
            "    return clamp(mix(c, vec4(0.0), isnan(c)), 0.0, 1.0);",
            "}",
        ]
    if material.shading == "unlit":
        return out if plan is None else out + output_stage_functions(_stage(material, interface))
    out += [
        "",
        _TITLES[material.shading] if plan is None else _scene_title(material, interface),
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
    if interface.unpacks_normal:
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
    if plan is not None:
        return out + _scene_functions(material, interface, explicit)
    if material.shading == "pbr":
        return out + pbr_functions() + output_stage_functions(material.output_stage)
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


def _stage(material: ir.Material, interface: Interface) -> OutputStage:
    """The output stage a scene's shaders write (matc.backends.scene_environment)."""
    from matc.backends.scene_environment import output_stage

    return output_stage(material, interface.scene)


def _scene_title(material: ir.Material, interface: Interface) -> str:
    """The lighting's title comment for the written scene (cold start: its module
    is loaded for a scene only)."""
    from matc.backends.glsl import scene

    assert interface.scene is not None
    return scene.title(material, interface.scene)


def _scene_functions(material: ir.Material, interface: Interface, explicit: bool) -> list[str]:
    """The frame's function and the model's, for the written scene."""
    from matc.backends.glsl import scene  # (cold start: loaded for a scene)

    out = scene.frame_functions(interface, explicit) if interface.normal_map else []
    if material.shading == "blinn_phong":
        return (
            out + scene.blinn_phong(interface) + output_stage_functions(_stage(material, interface))
        )
    if interface.view:
        out += _dfg_text("the scene's lights and a uniform ambient")
    head, prelude, direct = _pbr_head(), _pbr_prelude(), _pbr_direct("        ")
    out += scene.pbr(interface, _pbr_parameters(), head, prelude, direct, PBR_AMBIENT, explicit)
    return out + output_stage_functions(_stage(material, interface))


def _n_dot_l() -> list[str]:
    return [
        "    // A NaN normal (a component was inf) keeps its NaN, which max may drop, so the",
        "    // final colour maps it to 0 (docs/language.md, the lighting's edges).",
        "    float cos_l = dot(n, l);",
        "    float n_dot_l = isnan(cos_l) ? cos_l : max(cos_l, 0.0);",
    ]


@cache  # pure, and the table's 512 literals are most of a pbr shader's writing time
def _pbr_text() -> tuple[str, ...]:
    return tuple(_pbr_lines())


def pbr_functions() -> list[str]:
    return list(_pbr_text())


_SEED_LIGHTS = "one directional light and a uniform ambient"


def _pbr_lines() -> list[str]:
    """The DFG table and its lookup, then matc_pbr (matc.reference.pbr.shade_pbr)."""
    return [
        *_dfg_text(_SEED_LIGHTS),
        "",
        f"vec3 matc_pbr({_pbr_parameters()}, vec3 n, vec3 l, vec3 v) {{",
        *_pbr_head(),
        *_pbr_prelude(),
        *_pbr_direct(),
        f"    vec3 ambient = {PBR_AMBIENT};",
        "    return LightColor * (LightDiffuseIntensity * direct + LightAmbientIntensity * ambient)"
        " + emissive;",
        "}",
    ]


# pbr's ambient term (split sum) at the ambient light's unit colour
PBR_AMBIENT = "(diffuse + (f0 * dfg.x + f90 * dfg.y) * comp) * occlusion"


@cache
def _dfg_text(lights: str) -> tuple[str, ...]:
    """The DFG table and its lookup, the lights named in the heading."""
    size, last = pbr.DFG_SIZE, pbr.DFG_SIZE - 1
    table = pbr.dfg_table()
    entries = [f"vec2({glsl_float(a)}, {glsl_float(b)})" for row in table for a, b in row]
    rows = [", ".join(entries[i : i + 4]) for i in range(0, len(entries), 4)]
    return (
        "",
        f"// glTF 2.0 metallic-roughness (GGX), {lights}",
        "// environment (split sum). The GGX lobe's directional albedo (A, B):",
        f"// row j roughness j / {last}, column i n.v (i / {last})^2 (matc.reference.pbr).",
        "// A global, not a const: SPIR-V copies a const array indexed at run time at each use.",
        f"vec2 matc_dfg_table[{size * size}] = vec2[{size * size}](",
        *(f"    {row}{',' if k < len(rows) - 1 else ''}" for k, row in enumerate(rows)),
        ");",
        "",
        "// (A, B) at (n.v, roughness): bilinear in (sqrt(n.v), roughness)",
        "vec2 matc_dfg(float n_dot_v, float roughness) {",
        "    vec2 st = vec2(sqrt(clamp(n_dot_v, 0.0, 1.0)), clamp(roughness, 0.0, 1.0))"
        f" * {last}.0;",
        f"    vec2 cell = min(floor(st), vec2({last - 1}.0));",
        "    vec2 f = st - cell;",
        f"    int i = int(cell.x) + {size} * int(cell.y);",
        "    vec2 bottom = mix(matc_dfg_table[i], matc_dfg_table[i + 1], f.x);",
        f"    vec2 top = mix(matc_dfg_table[i + {size}], matc_dfg_table[i + {size + 1}], f.x);",
        "    return mix(bottom, top, f.y);",
        "}",
    )


def _pbr_head() -> list[str]:
    """matc_pbr's first lines: the fields into their ranges, a NaN normal's way out."""
    return [
        "    // each field into its range; NaN counts as the range's low end",
        *_pbr_clamps(),
        "    // a normal with an infinite component is NaN: only the emission is left",
        "    if (any(isnan(n))) return emissive;",
    ]


def _pbr_prelude() -> list[str]:
    """What every light and the ambient share: f0, f90, the DFG terms, the diffuse."""
    return [
        f"    float alpha = max(roughness * roughness, {glsl_float(pbr.MIN_ALPHA)});  // GGX width",
        "    float a2 = alpha * alpha;",
        "    float t = 1.0 - 2.0 / (ior + 1.0);  // (ior - 1) / (ior + 1), 1 at an infinite ior",
        "    float f0_d = t * t * specular;  // the dielectric's f0 and f90 (= specular)",
        "    vec3 f0 = mix(vec3(f0_d), base_color, metallic);",
        "    vec3 f90 = mix(vec3(specular), vec3(1.0), metallic);",
        f"    float n_dot_v = max(dot(n, v), {glsl_float(pbr.MIN_N_DOT_V)});",
        "    vec2 dfg = matc_dfg(n_dot_v, roughness);",
        "    // multiple scattering: the lobe scaled by 1 + f0 (1 / E - 1), E = A + B",
        "    float e_inv = 1.0 / (dfg.x + dfg.y) - 1.0;",
        "    vec3 comp = 1.0 + f0 * e_inv;",
        "    // the diffuse gets what the dielectric's lobe does not reflect",
        "    float e_d = (f0_d * dfg.x + specular * dfg.y) * (1.0 + f0_d * e_inv);",
        "    float diffuse_weight = 1.0 - e_d;",
        "    vec3 diffuse = base_color * (1.0 - metallic) * diffuse_weight;",
    ]


def _pbr_direct(indent: str = "    ") -> list[str]:
    """One light's term at unit radiance, `direct`, for the light direction l."""
    lines = [
        "    float n_dot_l = clamp(dot(n, l), 0.0, 1.0);  // 0: the light is behind",
        "    vec3 h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
        "    float n_dot_h = clamp(dot(n, h), 0.0, 1.0);",
        "    float v_dot_h = clamp(dot(v, h), 0.0, 1.0);",
        "    // GGX as alpha / (|n x h|^2 + (n.h alpha)^2), squared: no 1 - (n.h)^2 cancellation",
        "    vec3 n_x_h = cross(n, h);",
        "    // 0 where n.h <= 0: a microfacet facing away reflects nothing",
        "    float k = n_dot_h > 0.0 ? alpha / (dot(n_x_h, n_x_h) + n_dot_h * n_dot_h * a2) : 0.0;",
        "    float ggx_v = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);",
        "    float ggx_l = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);",
        "    float d_vis = k * k * 0.5 / (ggx_v + ggx_l);  // pi D V: height-correlated Smith",
        "    float w = 1.0 - v_dot_h;",
        "    vec3 fresnel = f0 + (f90 - f0) * (w * w * w * w * w);",
        "    // the light's irradiance is pi x its intensity: a white Lambert surface shows it",
        "    vec3 direct = (diffuse + fresnel * d_vis * comp) * n_dot_l;",
    ]
    return [indent + line[4:] for line in lines]


def _pbr_fields() -> list[tuple[str, int, tuple[float, float]]]:
    """(name, width, clamp) of matc_pbr's fields: shader_interface.lighting_fields' order."""
    model = SHADING_MODELS["pbr"]
    return [(f.name, f.width, f.clamp) for f in model.fields if f.clamp is not None]


def _pbr_parameters() -> str:
    return ", ".join(f"{'float' if w == 1 else f'vec{w}'} {n}" for n, w, _ in _pbr_fields())


def _pbr_clamps() -> list[str]:
    lines: list[str] = []
    for name, width, (low, high) in _pbr_fields():
        lo = glsl_float(low)
        if width == 1:
            sane = f"isnan({name}) ? {lo} : {name}"
        else:
            sane = f"mix({name}, vec{width}({lo}), isnan({name}))"
        bound = (
            f"max({sane}, {lo})"
            if high == float("inf")
            else f"clamp({sane}, {lo}, {glsl_float(high)})"
        )
        lines.append(f"    {name} = {bound};")
    return lines


# ---- pbr's output stage (matc.reference.colour's numbers and order) ----


def output_stage_functions(stage: OutputStage) -> list[str]:
    """matc_output_stage, the lit colour as written; nothing where the stage is off."""
    if not stage.active:
        return []
    tonemap = {"aces": _aces, "neutral": _neutral}
    steps = tonemap[stage.tonemap]() if stage.tonemap else []
    steps.append("    c = clamp(c, 0.0, 1.0);")
    steps += _srgb() if stage.encoding else []
    return [
        "",
        stage.title(),
        "vec3 matc_output_stage(vec3 c) {",
        f"    c = clamp(mix(c, vec3(0.0), isnan(c)), 0.0, {glsl_float(colour.MAX_INPUT)});",
        *steps,
        "    return c;",
        "}",
    ]


def _mat3(matrix: colour.Matrix) -> str:
    """GLSL's mat3 takes columns."""
    columns = zip(*matrix, strict=True)
    return "mat3(" + ", ".join(glsl_float(x) for column in columns for x in column) + ")"


def _aces() -> list[str]:
    a, b, c, d, e = (glsl_float(x) for x in colour.ACES_CURVE)
    return [
        f"    c = {_mat3(colour.ACES_INPUT)} * c;",
        f"    c = (c * (c + {a}) - {b}) / (c * ({c} * c + {d}) + {e});",
        f"    c = {_mat3(colour.ACES_OUTPUT)} * c;",
    ]


def _neutral() -> list[str]:
    start, dark = glsl_float(colour.NEUTRAL_START), glsl_float(colour.NEUTRAL_DARK)
    return [
        "    float x = min(c.r, min(c.g, c.b));",
        f"    c -= x < {dark} ? x - 6.25 * x * x : {glsl_float(colour.NEUTRAL_OFFSET)};",
        "    float peak = max(c.r, max(c.g, c.b));",
        f"    if (peak >= {start}) {{",
        f"        float d = 1.0 - {start};",
        f"        float new_peak = 1.0 - d * d / (peak + d - {start});",
        f"        float g = 1.0 - 1.0 / ({glsl_float(colour.NEUTRAL_DESATURATION)}"
        " * (peak - new_peak) + 1.0);",
        "        c = mix(c * (new_peak / peak), vec3(new_peak), g);",
        "    }",
    ]


def _srgb() -> list[str]:
    cut = glsl_float(colour.SRGB_BREAK)
    scale, offset = glsl_float(colour.SRGB_SCALE), glsl_float(colour.SRGB_OFFSET)
    high = f"{scale} * pow(max(c, {cut}), vec3({glsl_float(colour.SRGB_EXPONENT)})) - {offset}"
    low = f"{glsl_float(colour.SRGB_SLOPE)} * c"
    return [f"    c = mix({high}, {low}, lessThanEqual(c, vec3({cut})));"]
