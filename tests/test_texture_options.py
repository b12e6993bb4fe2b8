"""The texture node's options (#13, #14): `space:`, `wrap:`, `filter:`,
`default:`, `lod:`, `bias:` — how they are read (and refused), which colour
space a texture gets where none is written (glTF's rule under pbr), the
bindings they make (never one sampler for two settings), the calls each target
writes, the manifest's sampler entries, and the float64 sampling the
reference runs. The GPU side is tests/test_texture_options_gpu.py."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from matc import ir
from matc.backends.glsl import TARGETS
from matc.cli import main
from matc.driver import CompileOptions, MaterialBuild, analyse, compile_source
from matc.ir.shading import SHADING_MODELS
from matc.ir.texture import (
    COLOUR_FIELDS,
    NO_OPTIONS,
    TextureOptions,
    decode,
    decode_srgb,
    mip_chain,
    options_of,
    sample,
    wrap_index,
)
from matc.syntax.source import Source


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    Image.new("RGBA", (4, 4), (200, 100, 50, 255)).save(tmp_path / "wood.png")
    return tmp_path


def _source(folder: Path, text: str) -> Source:
    path = folder / "m.mat"
    path.write_text(text)
    return Source(str(path), text)


def _codes(folder: Path, text: str) -> list[str]:
    return [d.code for d in analyse(_source(folder, text)).diagnostics]


def _build(folder: Path, text: str, target: str = "glsl400") -> MaterialBuild:
    compilation = compile_source(_source(folder, text), CompileOptions(target=target))
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    return compilation.builds[0]


def _unlit(*calls: str) -> str:
    bindings = "\n".join(f"    t{i} = {call}" for i, call in enumerate(calls))
    total = " + ".join(f"t{i}" for i in range(len(calls)))
    output = f"    output {{ color = ({total}).rgb }}"
    return f"material M {{\n    shading unlit\n{bindings}\n{output}\n}}\n"


def _pbr(call: str, fields: str) -> str:
    return f"material M {{\n    shading pbr\n    t = {call}\n    output {{ {fields} }}\n}}\n"


# ---- the options as data ----


def test_no_options_encode_as_every_existing_texture_node() -> None:
    assert NO_OPTIONS.encode() == ()
    assert decode(()) == NO_OPTIONS


@pytest.mark.parametrize(
    "options",
    [
        TextureOptions(space="srgb"),
        TextureOptions(space="linear", wrap="mirror", filter="nearest"),
        TextureOptions(wrap="clamp", default=(0.5, 0.25, 1.0, 0.0)),
        TextureOptions(lod=2.5),
        TextureOptions(bias=-1.0, filter="trilinear"),
        TextureOptions(default=(0.0, 0.0, 0.0, 0.0)),
    ],
)
def test_options_round_trip_through_the_node_value(options: TextureOptions) -> None:
    assert decode(options.encode()) == options


def test_the_colour_fields_are_pbr_fields() -> None:
    names = {f.name for f in SHADING_MODELS["pbr"].fields}
    assert names >= COLOUR_FIELDS


# ---- reading the options, and the diagnostics ----


def test_every_option_is_read(folder: Path) -> None:
    call = (
        'texture("wood.png", texcoord() * 2, space: "srgb", wrap: "mirror", '
        'filter: "trilinear", default: vec3(0.5, 0.5, 1), bias: -0.5)'
    )
    build = _build(folder, _unlit(call))
    node = next(n for n in build.material.ir.nodes if n.op == ir.TEXTURE)
    assert options_of(node) == TextureOptions(
        "srgb", "mirror", "trilinear", (0.5, 0.5, 1.0, 1.0), None, -0.5
    )


def test_a_default_folds_arithmetic_and_a_float_fills_every_component(folder: Path) -> None:
    build = _build(folder, _unlit('texture("wood.png", default: 0.25 * 2, lod: 1 + 1)'))
    node = next(n for n in build.material.ir.nodes if n.op == ir.TEXTURE)
    assert options_of(node).default == (0.5, 0.5, 0.5, 0.5)
    assert options_of(node).lod == 2.0


@pytest.mark.parametrize(
    ("call", "code"),
    [
        ('texture("wood.png", wrap: "clmap")', "E076"),
        ('texture("wood.png", space: "sRGB")', "E076"),
        ('texture("wood.png", filter: 2)', "E076"),
        ('texture("wood.png", lod: texcoord().x)', "E077"),
        ('texture("wood.png", default: vec2(0, 1))', "E077"),
        ('texture("wood.png", bias: "1")', "E077"),
        ('texture("wood.png", default: vec4(0, 0, 2, 1))', "E077"),
        ('texture("wood.png", default: -0.5)', "E077"),
        ('texture("wood.png", lod: 1, bias: 1)', "E078"),
        ('texture("wood.png", filter: "linear", lod: 1)', "E079"),
        ('texture("wood.png", filter: "nearest", bias: 1)', "E079"),
        ('texture("wood.png", wrp: "clamp")', "E014"),
        ('texture("wood.png", wrap: "clamp", wrap: "mirror")', "E016"),
    ],
)
def test_bad_options_are_diagnostics(folder: Path, call: str, code: str) -> None:
    assert _codes(folder, _unlit(call)) == [code]


def test_an_unknown_value_suggests_the_word(folder: Path) -> None:
    [diagnostic] = analyse(
        _source(folder, _unlit('texture("wood.png", wrap: "clmap")'))
    ).diagnostics
    assert diagnostic.suggestion == '"clamp"'
    [diagnostic] = analyse(_source(folder, _unlit('texture("wood.png", wrp: "clamp")'))).diagnostics
    assert diagnostic.suggestion == "wrap"


def test_a_missing_file_with_a_default_is_a_warning_and_builds(folder: Path) -> None:
    text = _unlit('texture("gone.png", default: vec4(0, 0.5, 1, 1))')
    assert _codes(folder, text) == ["W006"]
    build = _build(folder, text)
    [entry] = build.manifest.data(str(folder))["samplers"]
    assert entry["default"] == [0.0, 0.5, 1.0, 1.0]
    assert _codes(folder, _unlit('texture("gone.png")')) == ["E024"]


# ---- the colour space where none is written ----


@pytest.mark.parametrize(
    ("text", "space"),
    [
        (_unlit('texture("wood.png")'), "as stored"),
        (_unlit('texture("wood.png", space: "srgb")'), "srgb"),
        (_pbr('texture("wood.png")', "base_color = t.rgb"), "srgb"),
        (_pbr('texture("wood.png")', "emissive = t.rgb"), "srgb"),
        (_pbr('texture("wood.png")', "base_color = t.rgb\n emissive = t.rgb"), "srgb"),
        (_pbr('texture("wood.png")', "roughness = t.g"), "as stored"),
        (_pbr('texture("wood.png")', "base_color = t.rgb\n alpha = t.a"), "srgb"),
        (_pbr('texture("wood.png", space: "linear")', "base_color = t.rgb"), "as stored"),
        (_pbr('texture("wood.png")', "base_color = t.rgb\n roughness = t.a"), "as stored"),
    ],
)
def test_glTFs_rule_gives_the_space(folder: Path, text: str, space: str) -> None:
    [entry] = _build(folder, text).manifest.data(str(folder))["samplers"]
    assert entry["color_space"] == space


def test_a_texture_feeding_colour_and_data_warns(folder: Path) -> None:
    assert _codes(folder, _pbr('texture("wood.png")', "base_color = t.rgb\n roughness = t.a")) == [
        "W007"
    ]
    written = _pbr('texture("wood.png", space: "srgb")', "base_color = t.rgb\n roughness = t.a")
    assert _codes(folder, written) == []
    # alpha under blend opaque is no field the output reads (W003 says so)
    assert _codes(folder, _pbr('texture("wood.png")', "base_color = t.rgb\n alpha = t.a")) == [
        "W003"
    ]


# ---- bindings ----


def _samplers(build: MaterialBuild, folder: Path) -> list[dict[str, object]]:
    samplers: list[dict[str, object]] = build.manifest.data(str(folder))["samplers"]
    return samplers


def test_calls_with_different_settings_get_their_own_sampler(folder: Path) -> None:
    calls = (
        'texture("wood.png")',
        'texture("wood.png", wrap: "clamp")',
        'texture("wood.png", texcoord() * 2, wrap: "clamp", filter: "nearest")',
        'texture("wood.png", texcoord() * 3, lod: 2)',  # a level is no sampler state
    )
    build = _build(folder, _unlit(*calls))
    names = [(s["name"], s["wrap"], s["filter"]) for s in _samplers(build, folder)]
    assert names == [
        ("wood_tex", "repeat", "trilinear"),
        ("wood_clamp_tex", "clamp", "trilinear"),
        ("wood_clamp_nearest_tex", "clamp", "nearest"),
    ]
    assert "textureLod(wood_tex, TexCoord * 3.0, 2.0)" in build.shaders.fragment


def test_one_file_in_two_spaces_is_two_bindings(folder: Path) -> None:
    text = (
        "material M {\n    shading pbr\n"
        '    a = texture("wood.png")\n    b = texture("wood.png", texcoord() * 2)\n'
        "    output { base_color = a.rgb\n roughness = b.g }\n}\n"
    )
    samplers = _samplers(_build(folder, text), folder)
    assert [(s["name"], s["color_space"]) for s in samplers] == [
        ("wood_srgb_tex", "srgb"),
        ("wood_tex", "as stored"),
    ]


def test_calls_that_agree_share_one_binding(folder: Path) -> None:
    calls = (
        'texture("wood.png", wrap: "clamp")',
        'texture("wood.png", texcoord() * 2, wrap: "clamp")',
    )
    assert len(_samplers(_build(folder, _unlit(*calls)), folder)) == 1


# ---- each target's calls ----

LEVELS = _unlit('texture("wood.png", lod: 1.5)', 'texture("wood.png", texcoord() * 2, bias: -1)')


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_glsl_dialects_write_the_level(folder: Path, target: str) -> None:
    fragment = _build(folder, LEVELS, target).shaders.fragment
    sampler = "sampler2D(wood_tex, matc_sampler0)" if target == "vulkan" else "wood_tex"
    assert f"textureLod({sampler}, TexCoord, 1.5)" in fragment
    assert f"texture({sampler}, TexCoord * 2.0, -1.0)" in fragment


def _written(folder: Path, text: str, target: str) -> dict[str, str]:
    """What `matc build --target TARGET` writes for the material, by file name."""
    source = _source(folder, text)
    out = folder / target
    assert main(["build", "--target", target, source.path, "-o", str(out)]) == 0
    return {p.name: p.read_text() for p in out.iterdir() if p.suffix != ".spv"}


def test_wgsl_writes_the_level(folder: Path) -> None:
    module = _written(folder, LEVELS, "wgsl")["M.wgsl"]
    assert "textureSampleLevel(wood_tex, wood_sampler, varyings.TexCoord, 1.5)" in module
    assert "textureSampleBias(wood_tex, wood_sampler, varyings.TexCoord * 2.0, -1.0)" in module


def test_hlsl_writes_the_level(folder: Path) -> None:
    module = _written(folder, LEVELS, "hlsl")["M.hlsl"]
    assert "wood_tex.SampleLevel(wood_sampler, varyings.TexCoord, 1.5)" in module
    assert "wood_tex.SampleBias(wood_sampler, varyings.TexCoord * 2.0, -1.0)" in module


@pytest.mark.parametrize("target", ["wgsl", "hlsl"])
def test_one_file_targets_bind_each_sampler(folder: Path, target: str) -> None:
    text = _unlit('texture("wood.png")', 'texture("wood.png", wrap: "mirror")')
    data = json.loads(_written(folder, text, target)["M.json"])
    samplers = [(s["name"], s["wrap"]) for s in data["samplers"]]
    assert samplers == [("wood_tex", "repeat"), ("wood_mirror_tex", "mirror")]
    bound = [s["name"] for s in data["bindings"]["samplers"]]
    assert bound == ["wood_sampler", "wood_mirror_sampler"]


# ---- the float64 sampling ----


def test_srgb_decodes_mid_grey() -> None:
    assert decode_srgb(np.array([0.5]))[0] == pytest.approx(0.21404, abs=1e-5)
    assert decode_srgb(np.array([0.0, 1.0])).tolist() == pytest.approx([0.0, 1.0])
    assert decode_srgb(np.array([0.04045]))[0] == pytest.approx(0.04045 / 12.92)


def test_wrap_modes_fold_indices() -> None:
    index = np.array([-2.0, -1.0, 0.0, 3.0, 4.0, 5.0, 8.0])
    assert wrap_index(index, 4, "repeat").tolist() == [2, 3, 0, 3, 0, 1, 0]
    assert wrap_index(index, 4, "clamp").tolist() == [0, 0, 0, 3, 3, 3, 3]
    assert wrap_index(index, 4, "mirror").tolist() == [1, 0, 0, 3, 3, 2, 0]


def _row(values: list[float]) -> np.ndarray:
    texels = np.zeros((1, len(values), 4))
    texels[0, :, 0] = values
    return texels


def test_sample_wraps_filters_and_decodes() -> None:
    texels = _row([0.0, 1.0, 0.0, 0.5])
    uv = np.array([[1.5 + 0.125, 0.5], [0.25, 0.5]])
    repeat = sample(texels, uv, NO_OPTIONS, "linear")[:, 0]
    clamp = sample(texels, uv, TextureOptions(wrap="clamp"), "linear")[:, 0]
    nearest = sample(texels, uv, TextureOptions(filter="nearest"), "linear")[:, 0]
    assert repeat.tolist() == pytest.approx([0.0, 0.5])  # texel 2, then between 0 and 1
    assert clamp.tolist() == pytest.approx([0.5, 0.5])  # the last texel
    assert nearest.tolist() == pytest.approx([0.0, 1.0])  # texel 2, then texel 1
    grey = sample(np.full((1, 1, 4), 0.5), uv[:1], NO_OPTIONS, "srgb")[0]
    assert grey.tolist() == pytest.approx([0.21404, 0.21404, 0.21404, 0.5], abs=1e-5)


def test_lod_reads_the_mip_chain() -> None:
    texels = np.zeros((4, 4, 4))
    texels[:, 2:, 0] = 1.0  # the right half red
    chain = mip_chain(texels)
    assert [level.shape[:2] for level in chain] == [(4, 4), (2, 2), (1, 1)]
    uv = np.array([[0.125, 0.5]])
    at = {
        lod: sample(texels, uv, TextureOptions(wrap="clamp", lod=lod), "linear")[0, 0]
        for lod in (-1e30, -1, 0, 1, 1.5, 2, 9, 1e30)
    }
    expected = {-1e30: 0.0, -1: 0.0, 0: 0.0, 1: 0.0, 1.5: 0.25, 2: 0.5, 9: 0.5, 1e30: 0.5}
    assert at == pytest.approx(expected)


# ---- the options travel: the graph's JSON, the IR written back as .mat ----

OPTIONS_CALL = (
    'texture("wood.png", texcoord() * 2, space: "srgb", wrap: "mirror", filter: "nearest", '
    "default: vec4(0, 0.5, 1, 1))"
)


def test_the_graph_json_keeps_the_options(folder: Path) -> None:
    source = _source(folder, _unlit(OPTIONS_CALL, 'texture("wood.png", lod: 2)'))
    assert main(["graph", source.path, "-o", str(folder / "m.json")]) == 0
    data = json.loads((folder / "m.json").read_text())
    options = [n.get("options") for n in data["materials"][0]["nodes"] if n["kind"] == "texture"]
    assert options == [
        {"space": "srgb", "wrap": "mirror", "filter": "nearest", "default": [0.0, 0.5, 1.0, 1.0]},
        {"lod": 2.0},
    ]
    assert main(["import", str(folder / "m.json"), "-o", str(folder / "back.mat")]) == 0
    back = _build(folder, (folder / "back.mat").read_text())
    built = _build(folder, source.text)
    assert _calls(back) == _calls(built) and len(_calls(built)) == 2
    assert _samplers(back, folder) == _samplers(built, folder)


def _calls(build: MaterialBuild) -> list[str]:
    """The fragment shader's texture calls, without their .mat line comments."""
    lines = build.shaders.fragment.splitlines()
    return [
        line.split("//")[0].split("=")[1] for line in lines if "texture" in line and "=" in line
    ]


def test_bad_graph_options_are_reported(folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = _source(folder, _unlit('texture("wood.png", wrap: "clamp")'))
    assert main(["graph", source.path, "-o", str(folder / "m.json")]) == 0
    text = (folder / "m.json").read_text().replace('"clamp"', '"clmap"')
    (folder / "m.json").write_text(text)
    assert main(["import", str(folder / "m.json"), "-o", str(folder / "back.mat")]) == 1
    assert "wrap is one of repeat, clamp, mirror" in capsys.readouterr().err


def test_ir_to_syntax_writes_the_options(folder: Path) -> None:
    from matc.syntax.printer import format_material
    from matc.syntax.unparse import ir_to_syntax

    build = _build(folder, _unlit(OPTIONS_CALL))
    written = format_material(ir_to_syntax(build.material.ir))
    assert (
        'space: "srgb", wrap: "mirror", filter: "nearest", default: vec4(0, 0.5, 1, 1))' in written
    )


def test_a_huge_level_is_clamped_to_gls_range(folder: Path) -> None:
    fragment = _build(folder, _unlit('texture("wood.png", lod: 1e30)')).shaders.fragment
    assert "textureLod(wood_tex, TexCoord, 1000.0)" in fragment
    fragment = _build(folder, _unlit('texture("wood.png", bias: -1e30)')).shaders.fragment
    assert "texture(wood_tex, TexCoord, -1000.0)" in fragment


def test_srgb_decoding_at_the_edges() -> None:
    """Float texels outside [0, 1] (a harness's or host's float image; files are
    8-bit): negative ones on the linear segment, huge ones past float32, NaN kept."""
    decoded = decode_srgb(np.array([-0.5, 1e30, np.nan, 0.0]))
    assert decoded[0] == pytest.approx(-0.5 / 12.92)
    assert decoded[1] > 3.4e38  # the reference's float32 range makes it inf, as the GPU's
    assert np.isnan(decoded[2]) and decoded[3] == 0.0
