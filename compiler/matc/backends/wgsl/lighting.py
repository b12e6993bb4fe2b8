"""The WGSL lighting code per shading model, ported from the GLSL backend's
(matc.backends.glsl.lighting): the final colour's saturation every model
shares, the normalisation and the normal map's unpacking the lit ones share,
and each one's lighting (Blinn-Phong's, pbr's), written as the material's
interface needs.
The light's uniforms are members of the module's uniform struct."""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from matc import ir
from matc.backends import scene_lighting
from matc.backends.wgsl import scene
from matc.backends.wgsl.helpers import ISNAN, POWER, Helper
from matc.backends.wgsl.literals import wgsl_float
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
            "fn matc_saturate(c: vec4f) -> vec4f {",
            f"    return saturate(select(c, vec4f(0.0), {ISNAN.at(4)}(c)));",
            "}",
        ]
    if material.shading == "unlit":
        return out if plan is None else out + output_stage_functions(_stage(material, interface))
    out += [
        "",
        _TITLES[material.shading] if plan is None else scene_lighting.title(material.shading, plan),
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
    if interface.unpacks_normal:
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
    if plan is not None:
        return out + _scene_functions(material, interface)
    if material.shading == "pbr":
        return out + pbr_functions() + output_stage_functions(material.output_stage)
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


def _scene_functions(material: ir.Material, interface: Interface) -> list[str]:
    """The frame's function and the model's, for the written scene."""
    out = scene.frame_functions(interface) if interface.normal_map else []
    stage = output_stage_functions(_stage(material, interface))
    if material.shading == "blinn_phong":
        return out + scene.blinn_phong(interface) + stage
    pieces = scene_lighting.pbr_pieces(pbr_functions(), "fn matc_pbr(")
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
        "    let cos_l = dot(n, l);",
        f"    let n_dot_l = select(max(cos_l, 0.0), cos_l, {ISNAN.at(1)}(cos_l));",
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
    entries = [f"vec2f({wgsl_float(a)}, {wgsl_float(b)})" for row in table for a, b in row]
    rows = [", ".join(entries[i : i + 4]) for i in range(0, len(entries), 4)]
    u = "uniforms."
    nan3 = ISNAN.at(3)
    return [
        "",
        "// glTF 2.0 metallic-roughness (GGX), one directional light and a uniform ambient",
        "// environment (split sum). The GGX lobe's directional albedo (A, B):",
        f"// row j roughness j / {last}, column i n.v (i / {last})^2 (matc.reference.pbr).",
        f"var<private> matc_dfg_table: array<vec2f, {size * size}> = array<vec2f, {size * size}>(",
        *(f"    {row}{',' if k < len(rows) - 1 else ''}" for k, row in enumerate(rows)),
        ");",
        "",
        "// (A, B) at (n.v, roughness): bilinear in (sqrt(n.v), roughness)",
        "fn matc_dfg(n_dot_v: f32, roughness: f32) -> vec2f {",
        "    let st = vec2f(sqrt(clamp(n_dot_v, 0.0, 1.0)), clamp(roughness, 0.0, 1.0))"
        f" * {last}.0;",
        f"    let cell = min(floor(st), vec2f({last - 1}.0));",
        "    let f = st - cell;",
        f"    let i = i32(cell.x) + {size} * i32(cell.y);",
        "    let bottom = mix(matc_dfg_table[i], matc_dfg_table[i + 1], f.x);",
        f"    let top = mix(matc_dfg_table[i + {size}], matc_dfg_table[i + {size + 1}], f.x);",
        "    return mix(bottom, top, f.y);",
        "}",
        "",
        f"fn matc_pbr({_pbr_parameters()}, n: vec3f, l: vec3f, v: vec3f) -> vec3f {{",
        "    // each field into its range; NaN counts as the range's low end",
        *_pbr_clamps(),
        "    // a normal with an infinite component is NaN: only the emission is left",
        f"    if (any({nan3}(n))) {{ return emissive; }}",
        f"    let alpha = max(roughness * roughness, {wgsl_float(pbr.MIN_ALPHA)});  // GGX width",
        "    let a2 = alpha * alpha;",
        "    let t = 1.0 - 2.0 / (ior + 1.0);  // (ior - 1) / (ior + 1), 1 at an infinite ior",
        "    let f0_d = t * t * specular;  // the dielectric's f0 and f90 (= specular)",
        "    let f0 = mix(vec3f(f0_d), base_color, metallic);",
        "    let f90 = mix(vec3f(specular), vec3f(1.0), metallic);",
        f"    let n_dot_v = max(dot(n, v), {wgsl_float(pbr.MIN_N_DOT_V)});",
        "    let dfg = matc_dfg(n_dot_v, roughness);",
        "    // multiple scattering: the lobe scaled by 1 + f0 (1 / E - 1), E = A + B",
        "    let e_inv = 1.0 / (dfg.x + dfg.y) - 1.0;",
        "    let comp = 1.0 + f0 * e_inv;",
        "    // the diffuse gets what the dielectric's lobe does not reflect",
        "    let e_d = (f0_d * dfg.x + specular * dfg.y) * (1.0 + f0_d * e_inv);",
        "    let diffuse_weight = 1.0 - e_d;",
        "    let diffuse = base_color * (1.0 - metallic) * diffuse_weight;",
        "    let n_dot_l = clamp(dot(n, l), 0.0, 1.0);  // 0: the light is behind",
        "    let h = matc_normalize_or(l + v, n);  // l + v = 0: the light faces the eye",
        "    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);",
        "    let v_dot_h = clamp(dot(v, h), 0.0, 1.0);",
        "    // GGX as alpha / (|n x h|^2 + (n.h alpha)^2), squared: no 1 - (n.h)^2 cancellation;",
        "    // 0 where n.h <= 0: a microfacet facing away reflects nothing",
        "    let n_x_h = cross(n, h);",
        "    let k = select(0.0, alpha / (dot(n_x_h, n_x_h) + n_dot_h * n_dot_h * a2),"
        " n_dot_h > 0.0);",
        "    let ggx_v = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);",
        "    let ggx_l = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);",
        "    let d_vis = k * k * 0.5 / (ggx_v + ggx_l);  // pi D V: height-correlated Smith",
        "    let w = 1.0 - v_dot_h;",
        "    let fresnel = f0 + (f90 - f0) * (w * w * w * w * w);",
        "    // the light's irradiance is pi x its intensity: a white Lambert surface shows it",
        "    let direct = (diffuse + fresnel * d_vis * comp) * n_dot_l;",
        "    let ambient = (diffuse + (f0 * dfg.x + f90 * dfg.y) * comp) * occlusion;",
        f"    return {u}LightColor * ({u}LightDiffuseIntensity * direct"
        f" + {u}LightAmbientIntensity * ambient) + emissive;",
        "}",
    ]


def _pbr_fields() -> list[tuple[str, int, tuple[float, float]]]:
    """(name, width, clamp) of matc_pbr's fields: shader_interface.lighting_fields' order."""
    model = SHADING_MODELS["pbr"]
    return [(f.name, f.width, f.clamp) for f in model.fields if f.clamp is not None]


def _pbr_parameters() -> str:
    """Each field as given (WGSL's parameters are constants: the clamped value is a let)."""
    return ", ".join(f"{n}_in: {'f32' if w == 1 else f'vec{w}f'}" for n, w, _ in _pbr_fields())


def _pbr_clamps() -> list[str]:
    lines: list[str] = []
    for name, width, (low, high) in _pbr_fields():
        lo, x = wgsl_float(low), f"{name}_in"
        zero = lo if width == 1 else f"vec{width}f({lo})"
        sane = f"select({x}, {zero}, {ISNAN.at(width)}({x}))"
        if high == float("inf"):
            bound = f"max({sane}, {zero})"
        else:
            top = wgsl_float(high) if width == 1 else f"vec{width}f({wgsl_float(high)})"
            bound = f"clamp({sane}, {zero}, {top})"
        lines.append(f"    let {name} = {bound};")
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
    top = wgsl_float(colour.MAX_INPUT)
    return [
        "",
        stage.title(),
        "fn matc_output_stage(lit: vec3f) -> vec3f {",
        f"    var c = select(lit, vec3f(0.0), {ISNAN.at(3)}(lit));  // NaN: 0",
        f"    c = clamp(c, vec3f(0.0), vec3f({top}));",
        *steps,
        "    return c;",
        "}",
    ]


def _mat3(matrix: colour.Matrix) -> str:
    """WGSL's mat3x3f takes columns."""
    columns = zip(*matrix, strict=True)
    return "mat3x3f(" + ", ".join(wgsl_float(x) for column in columns for x in column) + ")"


def _aces() -> list[str]:
    a, b, c, d, e = (wgsl_float(x) for x in colour.ACES_CURVE)
    return [
        f"    c = {_mat3(colour.ACES_INPUT)} * c;",
        f"    c = (c * (c + {a}) - {b}) / (c * ({c} * c + {d}) + {e});",
        f"    c = {_mat3(colour.ACES_OUTPUT)} * c;",
    ]


def _neutral() -> list[str]:
    start, dark = wgsl_float(colour.NEUTRAL_START), wgsl_float(colour.NEUTRAL_DARK)
    return [
        "    let x = min(c.r, min(c.g, c.b));",
        f"    c -= select({wgsl_float(colour.NEUTRAL_OFFSET)}, x - 6.25 * x * x, x < {dark});",
        "    let peak = max(c.r, max(c.g, c.b));",
        f"    if (peak >= {start}) {{",
        f"        let d = 1.0 - {start};",
        f"        let new_peak = 1.0 - d * d / (peak + d - {start});",
        f"        let g = 1.0 - 1.0 / ({wgsl_float(colour.NEUTRAL_DESATURATION)}"
        " * (peak - new_peak) + 1.0);",
        "        c = mix(c * (new_peak / peak), vec3f(new_peak), g);",
        "    }",
    ]


def _srgb() -> list[str]:
    cut = wgsl_float(colour.SRGB_BREAK)
    scale, offset = wgsl_float(colour.SRGB_SCALE), wgsl_float(colour.SRGB_OFFSET)
    exponent = wgsl_float(colour.SRGB_EXPONENT)
    high = f"{scale} * pow(max(c, vec3f({cut})), vec3f({exponent})) - {offset}"
    low = f"{wgsl_float(colour.SRGB_SLOPE)} * c"
    return [f"    c = select({high}, {low}, c <= vec3f({cut}));"]
