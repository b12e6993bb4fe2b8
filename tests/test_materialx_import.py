"""`matc import FILE.mtlx`: MaterialX documents written with MaterialX's own
Python API, imported, compiled by matc, and the compiled material's values
(matc's float64 reference) compared with the MaterialX graph's meaning,
computed here independently in numpy; hostile documents give diagnostics,
never a traceback or a file."""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import MaterialX as mx  # type: ignore[import-untyped]
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from materialx_render import import_materialx

from matc.cli import main
from matc.diagnostics import render_text
from matc.driver import CompileOptions, analyse
from matc.interop.materialx_import import Imported
from matc.interop.materialx_import_defs import installed_graphs, installed_library, library_folder
from matc.interop.materialx_import_xml import MAX_DEPTH
from matc.reference import Fragments, evaluate_nodes
from matc.syntax.source import Source

UV = np.array([[0.0, 0.0], [0.25, 0.5], [0.75, 0.125], [1.0, 1.0]])


@functools.cache
def _materialx_library() -> Any:
    library = mx.createDocument()
    mx.loadLibraries(mx.getDefaultDataLibraryFolders(), mx.getDefaultDataSearchPath(), library)
    return library


def _import(doc: Any, **options: Any) -> Imported:
    doc.setDataLibrary(_materialx_library())  # validated against, not written
    ok, why = doc.validate()
    assert ok, why  # MaterialX itself accepts the document
    return import_materialx(mx.writeToXmlString(doc), "test.mtlx", **options)


def _codes(result: Imported) -> list[str]:
    return [d.code for d in result.diagnostics]


def _clean(result: Imported) -> str:
    messages = [render_text(result.source, d) for d in result.diagnostics]
    assert not messages, "\n".join(messages)
    return result.text


def _values(text: str, field: str = "color", material: int = 0) -> np.ndarray:
    """The field's value at each of UV's texture coordinates, by matc's reference."""
    analysis = analyse(Source("imported.mat", text), CompileOptions(check_files=False))
    errors = [render_text(analysis.source, d) for d in analysis.diagnostics if d.is_error]
    assert not errors, "\n".join(errors) + "\n" + text
    typed = analysis.typed[material]
    assert typed is not None
    count = len(UV)
    zeros = np.zeros((count, 3))
    fragments = Fragments(UV, zeros + [0, 0, 1], zeros + [0, 0, 1], zeros + [0, 0, 1])
    values = evaluate_nodes(typed, fragments)
    value: np.ndarray = values[dict(typed.ir.outputs)[field]]
    return value


def _graph(doc: Any, name: str = "NG") -> Any:
    return doc.addNodeGraph(name)


# ---- node graphs of each category ----


def test_a_math_graph_is_an_unlit_material_of_its_output() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    scaled = ng.addNode("multiply", "scaled", "vector2")
    scaled.setConnectedNode("in1", uv)
    scaled.setInputValue("in2", mx.Vector2(4, 2))
    offset = ng.addNode("subtract", "offset", "vector2")
    offset.setConnectedNode("in1", scaled)
    offset.setInputValue("in2", mx.Vector2(1, 0.5))
    clamped = ng.addNode("clamp", "clamped", "vector2")
    clamped.setConnectedNode("in", offset)  # low and high left at 0 and 1
    ng.addOutput("out", "vector2").setConnectedNode(clamped)
    text = _clean(_import(doc))
    assert "shading unlit" in text and "clamp(" in text
    expected = np.clip(UV * [4, 2] - [1, 0.5], 0, 1)
    np.testing.assert_allclose(_values(text), expected)


def test_inputs_left_out_take_materialx_defaults() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    product = ng.addNode("multiply", "product", "vector2")  # in2 defaults to (1, 1)
    product.setConnectedNode("in1", uv)
    mixed = ng.addNode("mix", "mixed", "vector2")  # fg, bg, mix default to 0
    mixed.setConnectedNode("fg", product)
    mixed.setInputValue("mix", 0.25)
    ng.addOutput("out", "vector2").setConnectedNode(mixed)
    text = _clean(_import(doc))
    np.testing.assert_allclose(_values(text), UV * 0.25)


def test_std_nodes_come_with_their_import() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    split = ng.addNode("separate2", "split", "multioutput")
    split.setConnectedNode("in", uv)
    remapped = ng.addNode("remap", "remapped", "float")
    remapped.addInput("in", "float").setConnectedNode(split)
    remapped.getInput("in").setOutputString("outx")
    remapped.setInputValue("inlow", 0.0)
    remapped.setInputValue("inhigh", 0.5)
    remapped.setInputValue("outlow", 1.0)
    remapped.setInputValue("outhigh", 3.0)
    ng.addOutput("out", "float").setConnectedNode(remapped)
    text = _clean(_import(doc))
    assert text.startswith('import "std/math.mat"\n')
    np.testing.assert_allclose(_values(text)[:, 0], 1 + UV[:, 0] / 0.5 * 2)


def test_channels_combine_separate_extract_and_convert() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    parts = ng.addNode("separate2", "parts", "multioutput")
    parts.setConnectedNode("in", uv)
    colour = ng.addNode("combine3", "colour", "color3")
    for port, output in (("in1", "outy"), ("in2", "outx")):
        colour.addInput(port, "float").setConnectedNode(parts)
        colour.getInput(port).setOutputString(output)
    colour.setInputValue("in3", 0.5)
    wide = ng.addNode("convert", "wide", "color4")
    wide.setConnectedNode("in", colour)
    red = ng.addNode("extract", "red", "float")
    red.setConnectedNode("in", wide)
    red.setInputValue("index", 1)
    final = ng.addNode("combine4", "final", "color4")
    final.setConnectedNode("in1", red)
    for port in ("in2", "in3"):
        final.setInputValue(port, 0.0)
    final.setInputValue("in4", 1.0)
    ng.addOutput("out", "color4").setConnectedNode(final)
    text = _clean(_import(doc))
    expected = np.stack([UV[:, 0], 0 * UV[:, 0], 0 * UV[:, 0], 1 + 0 * UV[:, 0]], axis=1)
    np.testing.assert_allclose(_values(text), expected)


def test_without_materialx_library_an_unset_input_is_reported() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    product = ng.addNode("multiply", "product", "vector2")  # in2: MaterialX's default 1
    product.setConnectedNode("in1", uv)
    ng.addOutput("out", "vector2").setConnectedNode(product)
    result = _import(doc, library={})
    assert _codes(result) == ["E044"]
    assert "input b of <multiply" in result.diagnostics[0].message
    assert "pip install 'matc[materialx]'" in " ".join(result.diagnostics[0].notes)
    assert "param product: vec2" in result.text


def test_a_dot_passes_its_input_through() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    uv = ng.addNode("texcoord", "uv", "vector2")
    through = ng.addNode("dot", "through", "vector2")
    through.setConnectedNode("in", uv)
    ng.addOutput("out", "vector2").setConnectedNode(through)
    text = _clean(_import(doc))
    assert "through = uv" in text
    np.testing.assert_allclose(_values(text), UV)


def test_constants_of_every_type() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    values: dict[str, Any] = {
        "float": 0.5,
        "vector2": mx.Vector2(1, 2),
        "vector3": mx.Vector3(1, 2, 3),
        "vector4": mx.Vector4(1, 2, 3, 4),
        "color3": mx.Color3(1, 0, 0.25),
        "color4": mx.Color4(0, 1, 0, 0.5),
    }
    for type_, value in values.items():
        node = ng.addNode("constant", f"k_{type_}", type_)
        node.setInputValue("value", value)
        ng.addOutput(f"o_{type_}", type_).setConnectedNode(node)
    text = _clean(_import(doc))
    np.testing.assert_allclose(_values(text)[0], [0.5])  # the first output is shown
    for type_ in values:
        assert f"k_{type_} = " in text, text
    assert "vec4(1, 2, 3, 4)" in text and "#ff0040" not in text


# ---- interface inputs, nodedefs, images ----


def test_interface_inputs_are_params_with_their_defaults() -> None:
    doc = mx.createDocument()
    ng = _graph(doc, "NG_tinted")
    tint = ng.addInput("tint", "color3")
    tint.setValue(mx.Color3(1, 0.5, 0))
    gain = ng.addInput("gain", "float")
    gain.setValue(2.0)
    product = ng.addNode("multiply", "product", "color3")
    product.addInput("in1", "color3").setInterfaceName("tint")
    product.addInput("in2", "float").setInterfaceName("gain")
    ng.addOutput("out", "color3").setConnectedNode(product)
    text = _clean(_import(doc))
    assert "param tint: vec3 = vec3(1, 0.5, 0)" in text and "param gain: float = 2" in text
    np.testing.assert_allclose(_values(text), np.tile([2.0, 1.0, 0.0], (len(UV), 1)))


def test_a_nodedef_with_a_nodegraph_is_a_custom_node() -> None:
    doc = mx.createDocument()
    nd = doc.addNodeDef("ND_offset_vector2", "vector2", "offset")
    nd.setInputValue("in", mx.Vector2(0, 0))
    nd.setInputValue("by", mx.Vector2(0.5, 0.25))
    impl = doc.addNodeGraph("NG_offset_vector2")
    impl.setNodeDef(nd)
    added = impl.addNode("add", "added", "vector2")
    added.addInput("in1", "vector2").setInterfaceName("in")
    added.addInput("in2", "vector2").setInterfaceName("by")
    impl.addOutput("out", "vector2").setConnectedNode(added)
    ng = _graph(doc, "NG_use")
    uv = ng.addNode("texcoord", "uv", "vector2")
    moved = ng.addNode("offset", "moved", "vector2")
    moved.setConnectedNode("in", uv)
    ng.addOutput("out", "vector2").setConnectedNode(moved)
    text = _clean(_import(doc))
    assert "node offset(in: vec2 = vec2(0, 0), by: vec2 = vec2(0.5, 0.25)) -> vec2 {" in text
    np.testing.assert_allclose(_values(text), UV + [0.5, 0.25])


def test_a_nodedef_of_several_outputs_returns_them_by_name() -> None:
    doc = mx.createDocument()
    nd = doc.addNodeDef("ND_split", "multioutput", "split")
    nd.removeOutput("out")
    nd.addOutput("low", "float")
    nd.addOutput("high", "float")
    nd.setInputValue("x", 0.0)
    impl = doc.addNodeGraph("NG_split")
    impl.setNodeDef(nd)
    low = impl.addNode("multiply", "low_part", "float")
    low.addInput("in1", "float").setInterfaceName("x")
    low.setInputValue("in2", 0.5)
    high = impl.addNode("add", "high_part", "float")
    high.addInput("in1", "float").setInterfaceName("x")
    high.setInputValue("in2", 1.0)
    impl.addOutput("low", "float").setConnectedNode(low)
    impl.addOutput("high", "float").setConnectedNode(high)
    ng = _graph(doc, "NG_use")
    uv = ng.addNode("texcoord", "uv", "vector2")
    u = ng.addNode("extract", "u", "float")
    u.setConnectedNode("in", uv)
    parts = ng.addNode("split", "parts", "multioutput")
    parts.setConnectedNode("x", u)
    both = ng.addNode("combine2", "both", "vector2")
    for port, output in (("in1", "low"), ("in2", "high")):
        both.addInput(port, "float").setConnectedNode(parts)
        both.getInput(port).setOutputString(output)
    ng.addOutput("out", "vector2").setConnectedNode(both)
    text = _clean(_import(doc))
    assert "-> (low: float, high: float)" in text and "parts.high" in text
    np.testing.assert_allclose(_values(text), np.stack([UV[:, 0] * 0.5, UV[:, 0] + 1], axis=1))


def test_an_image_is_a_texture_relative_to_the_mat(tmp_path: Path) -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    image = ng.addNode("image", "wood", "color3")
    image.setInputValue("file", "textures/wood.png", "filename")
    uv = ng.addNode("texcoord", "uv", "vector2")
    tiled = ng.addNode("multiply", "tiled", "vector2")
    tiled.setConnectedNode("in1", uv)
    tiled.setInputValue("in2", mx.Vector2(4, 4))
    image.setConnectedNode("texcoord", tiled)
    ng.addOutput("out", "color3").setConnectedNode(image)
    text = _clean(_import(doc))
    assert 'wood = texture("textures/wood.png", tiled).rgb' in text
    moved = import_materialx(
        mx.writeToXmlString(doc), str(tmp_path / "in" / "a.mtlx"), out_dir=str(tmp_path / "out")
    )
    assert 'texture("../in/textures/wood.png", tiled)' in moved.text


def test_a_tiledimage_is_materialx_own_graph_of_a_texture() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    tiles = ng.addNode("tiledimage", "tiles", "color3")
    tiles.setInputValue("file", "wood.png", "filename")
    tiles.setInputValue("uvtiling", mx.Vector2(4, 2))
    tiles.setInputValue("uvoffset", mx.Vector2(0.5, 0))
    ng.addOutput("out", "color3").setConnectedNode(tiles)
    text = _clean(_import(doc))
    # NG_tiledimage_color3: (texcoord * uvtiling - uvoffset) / realworldimagesize
    # * realworldtilesize, then the image
    assert "texcoord() * vec2(4, 2)" in text and "- vec2(0.5, 0)" in text
    assert 'texture("wood.png", N_multtilesize_color3).rgb' in text


def test_a_tiledimage_input_matc_cannot_take_is_reported_at_the_node() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    tiles = ng.addNode("tiledimage", "tiles", "color3")
    tiles.setInputValue("file", "wood.png", "filename")
    tiles.setInputValue("filtertype", "cubic")  # closest is filter: "nearest" (T)
    ng.addOutput("out", "color3").setConnectedNode(tiles)
    result = _import(doc)
    assert _codes(result) == ["E044"]
    line, _ = result.source.line_col(result.diagnostics[0].span.start)
    assert "filtertype" in result.source.line_text(line)  # the document's line, not the library's


def test_an_image_input_matc_cannot_take_is_reported_and_the_rest_imported() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    image = ng.addNode("image", "wood", "color4")
    image.setInputValue("file", "wood.png", "filename")
    image.setInputValue("uaddressmode", "clamp")
    ng.addOutput("out", "color4").setConnectedNode(image)
    result = _import(doc)
    assert _codes(result) == ["E044"]
    assert "uaddressmode" in result.diagnostics[0].message
    assert 'texture("wood.png")' in result.text


# ---- surface shaders ----


def _shaded(shader: str, inputs: dict[str, Any]) -> Imported:
    doc = mx.createDocument()
    node = doc.addNode(shader, "SR", "surfaceshader")
    for name, value in inputs.items():
        node.setInputValue(name, value)
    doc.addMaterialNode("M", node)
    return _import(doc)


def _constant_field(text: str, field: str) -> np.ndarray:
    first: np.ndarray = _values(text, field)[0]
    return first


def test_standard_surface_maps_onto_pbr() -> None:
    result = _shaded(
        "standard_surface",
        {"base": 0.5, "base_color": mx.Color3(1, 0.5, 0), "metalness": 0.25},
    )
    text = _clean(result)
    assert "material M {" in text and "shading pbr" in text
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.5, 0.25, 0])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0.25])
    # standard_surface's default specular_roughness, not pbr's 1
    np.testing.assert_allclose(_constant_field(text, "roughness"), [0.2])
    assert "ior =" not in text and "specular =" not in text  # MaterialX's defaults are pbr's


def test_usd_preview_surface_maps_opacity_threshold_to_masked() -> None:
    result = _shaded(
        "UsdPreviewSurface",
        {"diffuseColor": mx.Color3(0.2, 0.4, 0.6), "roughness": 0.25, "opacityThreshold": 0.3},
    )
    text = _clean(result)
    assert "blend masked(0.3)" in text and "shading pbr" in text
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.2, 0.4, 0.6])
    np.testing.assert_allclose(_constant_field(text, "roughness"), [0.25])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0.0])  # USD's default
    assert "alpha =" not in text  # opacity 1: pbr's default


def test_gltf_pbr_alpha_mode_blend_is_translucent() -> None:
    result = _shaded(
        "gltf_pbr",
        {"base_color": mx.Color3(1, 0, 0), "metallic": 0.0, "alpha": 0.5, "alpha_mode": 2},
    )
    text = _clean(result)
    assert "blend translucent" in text
    np.testing.assert_allclose(_constant_field(text, "base_color"), [1, 0, 0])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0])
    np.testing.assert_allclose(_constant_field(text, "alpha"), [0.5])
    assert "roughness =" not in text  # glTF's default 1 is pbr's


def test_gltf_pbr_alpha_mode_mask_is_masked_at_the_cutoff() -> None:
    result = _shaded("gltf_pbr", {"alpha": 0.5, "alpha_mode": 1, "alpha_cutoff": 0.25})
    assert "blend masked(0.25)" in _clean(result)


def test_surface_unlit_is_unlit() -> None:
    result = _shaded("surface_unlit", {"emission_color": mx.Color3(1, 0.5, 0), "emission": 2.0})
    text = _clean(result)
    assert "shading unlit" in text
    np.testing.assert_allclose(_constant_field(text, "color"), [2, 1, 0])


def test_a_shader_input_from_a_graph_is_its_expression() -> None:
    doc = mx.createDocument()
    ng = _graph(doc, "NG_rough")
    uv = ng.addNode("texcoord", "uv", "vector2")
    u = ng.addNode("extract", "u", "float")
    u.setConnectedNode("in", uv)
    ng.addOutput("out", "float").setConnectedNode(u)
    shader = doc.addNode("standard_surface", "SR", "surfaceshader")
    shader.addInput("specular_roughness", "float").setConnectedOutput(ng.getOutput("out"))
    shader.setInputValue("base", 0.5)
    doc.addMaterialNode("M", shader)
    text = _clean(_import(doc))
    assert "roughness = u" in text
    np.testing.assert_allclose(_values(text, "roughness")[:, 0], UV[:, 0])
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.4, 0.4, 0.4])


def test_a_normal_map_feeds_the_normal_field() -> None:
    doc = mx.createDocument()
    ng = _graph(doc, "NG_bumps")
    image = ng.addNode("image", "bumps", "vector3")
    image.setInputValue("file", "bumps.png", "filename")
    normal = ng.addNode("normalmap", "nmap", "vector3")
    normal.setConnectedNode("in", image)
    normal.setInputValue("scale", 0.5)
    ng.addOutput("out", "vector3").setConnectedNode(normal)
    shader = doc.addNode("standard_surface", "SR", "surfaceshader")
    shader.addInput("normal", "vector3").setConnectedOutput(ng.getOutput("out"))
    doc.addMaterialNode("M", shader)
    text = _clean(_import(doc))
    assert 'import "std/normal.mat"' in text
    assert "normal = normal_strength(bumps, 0.5)" in text


def test_shader_inputs_of_a_lobe_pbr_lacks_are_warned_and_dropped() -> None:
    result = _shaded("standard_surface", {"coat": 0.5, "base": 1.0})
    assert _codes(result) == ["W005"]
    assert "'coat'" in result.diagnostics[0].message and "no coat lobe" in (
        result.diagnostics[0].message
    )
    assert "material M {" in result.text and not result.has_errors


def test_a_shader_input_read_nowhere_is_E044() -> None:
    result = _shaded("UsdPreviewSurface", {"useSpecularWorkflow": 1})
    assert _codes(result) == ["E044"] and "'useSpecularWorkflow'" in result.diagnostics[0].message


def test_open_pbr_surface_maps_its_base_layer_onto_pbr() -> None:
    result = _shaded(
        "open_pbr_surface",
        {
            "base_weight": 0.5,
            "base_color": mx.Color3(1, 0.5, 0),
            "base_metalness": 0.25,
            "specular_weight": 0.75,
            "specular_roughness": 0.6,
            "specular_ior": 1.8,
            "emission_color": mx.Color3(1, 0.5, 0.25),
            "emission_luminance": 4.0,
            "geometry_opacity": 0.5,
        },
    )
    text = _clean(result)
    assert "shading pbr" in text and "blend translucent" in text
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.5, 0.25, 0])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0.25])
    np.testing.assert_allclose(_constant_field(text, "roughness"), [0.6])
    np.testing.assert_allclose(_constant_field(text, "specular"), [0.75])
    np.testing.assert_allclose(_constant_field(text, "ior"), [1.8])
    # MaterialX's own graph of the node: emission_color x emission_luminance, unscaled
    np.testing.assert_allclose(_constant_field(text, "emissive"), [4, 2, 1])
    np.testing.assert_allclose(_constant_field(text, "alpha"), [0.5])


def test_open_pbr_surface_defaults_are_openpbr_not_pbr() -> None:
    """Left out, each input is OpenPBR's default (base 0.8 grey, roughness 0.3,
    no emission: its luminance 0), not pbr's."""
    text = _clean(_shaded("open_pbr_surface", {"base_weight": 1.0}))
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.8, 0.8, 0.8], atol=2e-3)
    np.testing.assert_allclose(_constant_field(text, "roughness"), [0.3])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0])
    assert "emissive =" not in text and "blend" not in text


def test_open_pbr_lobes_are_warned_by_name() -> None:
    result = _shaded("open_pbr_surface", {"coat_weight": 1.0, "fuzz_weight": 0.5})
    assert _codes(result) == ["W005", "W005"] and not result.has_errors
    messages = [d.message for d in result.diagnostics]
    assert "'coat_weight'" in messages[0] and "no coat lobe" in messages[0]
    assert "'fuzz_weight'" in messages[1] and "no fuzz lobe" in messages[1]
    gltf = _shaded("gltf_pbr", {"clearcoat": 0.5, "transmission": 0.25})
    assert _codes(gltf) == ["W005", "W005"] and not gltf.has_errors


def test_disney_principled_maps_onto_pbr() -> None:
    """Disney's f0 is 0.08 x specular, pbr's 0.04 x specular: specular doubles."""
    result = _shaded(
        "disney_principled",
        {"baseColor": mx.Color3(0.2, 0.4, 0.6), "metallic": 0.5, "specular": 0.25},
    )
    text = _clean(result)
    np.testing.assert_allclose(_constant_field(text, "base_color"), [0.2, 0.4, 0.6])
    np.testing.assert_allclose(_constant_field(text, "metallic"), [0.5])
    np.testing.assert_allclose(_constant_field(text, "roughness"), [0.5])  # Disney's default
    np.testing.assert_allclose(_constant_field(text, "specular"), [0.5])


EXAMPLES_MTLX = Path(__file__).parent / "materialx_examples"
# MaterialX's own example materials (tests/materialx_examples/README.md): what
# each drops (W005), by lobe. Every one is written, compiles, with no error.
DROPPED = {
    "OpenPbr/open_pbr_aluminum_brushed.mtlx": {"anisotropy", "specular tint"},
    "OpenPbr/open_pbr_carpaint.mtlx": {"coat"},
    "OpenPbr/open_pbr_default.mtlx": set(),  # every input written at its default
    "OpenPbr/open_pbr_glass.mtlx": {"transmission"},
    "OpenPbr/open_pbr_honey.mtlx": {"transmission"},
    "OpenPbr/open_pbr_ketchup.mtlx": {"subsurface"},
    "OpenPbr/open_pbr_lightbulb.mtlx": set(),
    "OpenPbr/open_pbr_pearl.mtlx": {"coat", "subsurface", "thin film"},
    "OpenPbr/open_pbr_soapbubble.mtlx": {"thin film", "thin-walled", "transmission"},
    "OpenPbr/open_pbr_velvet.mtlx": {"fuzz"},
    "DisneyPrincipled/disney_principled_carpaint.mtlx": {"anisotropy", "coat"},
    "DisneyPrincipled/disney_principled_default.mtlx": set(),
    "DisneyPrincipled/disney_principled_glass.mtlx": {"transmission"},
    "DisneyPrincipled/disney_principled_gold.mtlx": set(),
    "DisneyPrincipled/disney_principled_plastic.mtlx": set(),
}


def test_the_examples_folder_holds_exactly_the_listed_files() -> None:
    found = {p.relative_to(EXAMPLES_MTLX).as_posix() for p in EXAMPLES_MTLX.glob("*/*.mtlx")}
    assert found == set(DROPPED)


@pytest.mark.parametrize("name", sorted(DROPPED))
def test_materialx_example_materials_import(name: str) -> None:
    path = EXAMPLES_MTLX / name
    result = import_materialx(path.read_text(), str(path))
    assert {d.code for d in result.diagnostics} <= {"W005"}, [d.message for d in result.diagnostics]
    lobes = {d.message.rsplit(" has no ", 1)[1].removesuffix(" lobe") for d in result.diagnostics}
    assert lobes == DROPPED[name]
    assert "shading pbr" in result.text
    analysis = analyse(Source("imported.mat", result.text), CompileOptions(check_files=False))
    assert not [d for d in analysis.diagnostics if d.is_error] and analysis.typed[0] is not None


def test_open_pbr_light_bulb_is_emissive() -> None:
    path = EXAMPLES_MTLX / "OpenPbr" / "open_pbr_lightbulb.mtlx"
    text = import_materialx(path.read_text(), str(path)).text
    np.testing.assert_allclose(_constant_field(text, "emissive"), [10000, 4150, 990])


def test_an_output_of_a_node_of_several_is_written_through_materialx_graph() -> None:
    doc = mx.createDocument()
    image = doc.addNode("gltf_colorimage", "base", "multioutput")  # outcolor and outa
    image.setInputValue("file", "base.png", "filename")
    shader = doc.addNode("gltf_pbr", "SR", "surfaceshader")
    shader.addInput("base_color", "color3").setConnectedNode(image)
    shader.getInput("base_color").setOutputString("outcolor")
    doc.addMaterialNode("M", shader)
    text = _clean(_import(doc))
    assert 'texture("base.png"' in text and "base_color = " in text


def test_an_output_of_a_node_not_imported_reads_its_placeholder() -> None:
    graph = (
        '<geompropvalue name="g" type="multioutput"/>'
        '<add name="a" type="float"><input name="in1" type="float" nodename="g" output="x"/>'
        '</add><output name="out" type="float" nodename="a"/>'
    )
    result = import_materialx(_text("", graph), "g.mtlx")
    assert "E042" in _codes(result) and "a = g + 0" in result.text


def test_gltf_image_is_written_through_materialx_graph() -> None:
    doc = mx.createDocument()
    image = doc.addNode("gltf_image", "rough", "float")
    image.setInputValue("file", "rough.png", "filename")
    shader = doc.addNode("gltf_pbr", "SR", "surfaceshader")
    shader.addInput("roughness", "float").setConnectedNode(image)
    doc.addMaterialNode("M", shader)
    text = _clean(_import(doc))
    assert 'texture("rough.png"' in text and "roughness = rough" in text


def test_gltf_normalmap_feeds_the_normal_field_through_its_graph() -> None:
    doc = mx.createDocument()
    bumps = doc.addNode("gltf_normalmap", "bumps", "vector3")
    bumps.setInputValue("file", "bumps.png", "filename")
    shader = doc.addNode("gltf_pbr", "SR", "surfaceshader")
    shader.addInput("normal", "vector3").setConnectedNode(bumps)
    doc.addMaterialNode("M", shader)
    text = _clean(_import(doc))
    assert 'texture("bumps.png"' in text and "normal = " in text


def test_a_displacement_shader_after_the_surface_shader_is_reported() -> None:
    """Every input of a surfacematerial but its surfaceshader is E044, before or
    after it (the reader stopped at the surface shader); an empty one is nothing."""
    doc = mx.createDocument()
    shader = doc.addNode("gltf_pbr", "SR", "surfaceshader")
    bumps = doc.addNode("displacement", "D", "displacementshader")
    material = doc.addMaterialNode("M", shader)
    material.addInput("displacementshader", "displacementshader").setConnectedNode(bumps)
    result = _import(doc)
    assert _codes(result) == ["E044"] and "'displacementshader'" in result.diagnostics[0].message
    material.removeInput("displacementshader")
    material.addInput("displacementshader", "displacementshader").setValueString("")
    assert _codes(_import(doc)) == []


def test_a_shader_input_at_its_default_with_ui_attributes_is_not_reported() -> None:
    doc = mx.createDocument()
    shader = doc.addNode("standard_surface", "SR", "surfaceshader")
    shader.setInputValue("coat", 0.0)  # coat's default: nothing is lost
    shader.getInput("coat").setAttribute("uiname", "Coat")
    doc.addMaterialNode("M", shader)
    assert _codes(_import(doc)) == []


def test_an_unknown_shader_is_reported_and_the_material_kept() -> None:
    result = _shaded("surface", {"opacity": 0.5})  # pbrlib's BSDF-built surface
    assert "E042" in _codes(result)
    assert "material M {" in result.text


# ---- what is not imported ----


def test_a_hextiledimage_says_why_and_the_rest_is_imported() -> None:
    """MaterialX's hex tiling has no nodegraph (shading code only): E042
    says what it does and what is close, a placeholder stands in, the
    shader's other inputs are imported."""
    doc = mx.createDocument()
    tiles = doc.addNode("hextiledimage", "tiles", "color3")
    tiles.setInputValue("file", "onyx.png", "filename")
    shader = doc.addNode("gltf_pbr", "SR", "surfaceshader")
    shader.addInput("base_color", "color3").setConnectedNode(tiles)
    shader.setInputValue("roughness", 0.25)
    doc.addMaterialNode("M", shader)
    result = _import(doc)
    assert _codes(result) == ["E042"]
    message = result.diagnostics[0].message
    assert message.startswith("MaterialX node <hextiledimage> is not imported: ")
    assert "hexagonal cell" in message and "tiledimage" in message
    assert "param tiles: vec3" in result.text and "roughness = 0.25" in result.text


def test_an_unknown_node_becomes_a_placeholder_param() -> None:
    doc = mx.createDocument()
    ng = _graph(doc)
    occlusion = ng.addNode("geompropvalue", "occlusion", "float")  # a named mesh attribute
    scaled = ng.addNode("multiply", "scaled", "float")
    scaled.setConnectedNode("in1", occlusion)
    scaled.setInputValue("in2", 2.0)
    ng.addOutput("out", "float").setConnectedNode(scaled)
    result = _import(doc)
    assert _codes(result) == ["E042"]
    assert "geompropvalue" in result.diagnostics[0].message
    assert "// MaterialX <geompropvalue>: not imported (E042); a placeholder" in result.text
    assert "param occlusion: float" in result.text
    np.testing.assert_allclose(_values(result.text)[:, 0], 0)


def _text(body: str, graph: str = "") -> str:
    head = f'<nodegraph name="NG">{graph}</nodegraph>' if graph else ""
    return f'<?xml version="1.0"?>\n<materialx version="1.39">\n{head}{body}</materialx>\n'


def _lines(result: Imported) -> list[tuple[str, int, int]]:
    out = []
    for diagnostic in result.diagnostics:
        line, col = result.source.line_col(diagnostic.span.start)
        out.append((diagnostic.code, line, col))
    return out


def test_bad_types_and_values_are_reported_where_they_are() -> None:
    graph = (
        '\n  <add name="i" type="integer"/>'
        '\n  <add name="a" type="float">'
        '\n    <input name="in1" type="float" value="abc"/>'
        '\n    <input name="in2" type="float" nodename="i"/>'
        "\n  </add>"
        '\n  <output name="out" type="float" nodename="a"/>\n'
    )
    result = import_materialx(_text("", graph), "bad.mtlx")
    assert _lines(result) == [("E043", 4, 3), ("E043", 6, 5)]
    assert "material NG {" in result.text


def test_a_cycle_is_reported_and_broken() -> None:
    graph = (
        '<add name="a" type="float"><input name="in1" type="float" nodename="b"/></add>'
        '<add name="b" type="float"><input name="in1" type="float" nodename="a"/></add>'
        '<output name="out" type="float" nodename="a"/>'
    )
    result = import_materialx(_text("", graph), "cycle.mtlx")
    assert _codes(result) == ["E045", "E045"]
    assert "a cycle: a -> b -> a" in result.diagnostics[0].message or "b -> a -> b" in (
        result.diagnostics[0].message
    )
    assert result.text


def test_an_include_is_reported_not_followed(tmp_path: Path) -> None:
    secret = tmp_path / "other.mtlx"
    secret.write_text(_text("", '<output name="out" type="float" value="1"/>'))
    body = f'<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" href="{secret}"/>'
    result = import_materialx(_text(body, '<output name="o" type="float" value="1"/>'), "i.mtlx")
    assert "E042" in _codes(result)
    assert "reads no other file" in result.diagnostics[0].message


def test_a_connection_to_nothing_is_reported() -> None:
    graph = (
        '<add name="a" type="float"><input name="in1" type="float" nodename="nope"/></add>'
        '<output name="out" type="float" nodename="a"/>'
    )
    result = import_materialx(_text("", graph), "broken.mtlx")
    assert _codes(result) == ["E045"]
    assert "nodename 'nope' names nothing in 'NG'" in result.diagnostics[0].message


HOSTILE: dict[str, str] = {
    "billion laughs": '<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
    + "".join(f' <!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10}">\n' for i in range(1, 10))
    + "]>\n<materialx>&lol9;</materialx>",
    "external entity": '<?xml version="1.0"?><!DOCTYPE m [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
    "<materialx>&x;</materialx>",
    "undefined entity": "<materialx>&x;</materialx>",
    "deep nesting": "<materialx>" + "<a>" * 100_000 + "</a>" * 100_000 + "</materialx>",
    "malformed": '<materialx><add name="a"></materialx>',
    "not xml": "\x00\x01 hello",
    "empty": "",
    "another root": "<svg/>",
}


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_documents_give_e041_and_no_text(name: str) -> None:
    result = import_materialx(HOSTILE[name], "hostile.mtlx")
    assert _codes(result) == ["E041"] and result.text == ""
    render_text(result.source, result.diagnostics[0])  # locatable


def test_a_long_chain_of_nodes_is_imported_without_recursion() -> None:
    count = 5000  # each node a binding: the reader and the analysis are iterative
    nodes = ['<texcoord name="n0" type="vector2"/>']
    for i in range(1, count):
        nodes.append(
            f'<add name="n{i}" type="vector2"><input name="in1" type="vector2" '
            f'nodename="n{i - 1}"/><input name="in2" type="vector2" value="0.5, 0.5"/></add>'
        )
    nodes.append(f'<output name="out" type="vector2" nodename="n{count - 1}"/>')
    result = import_materialx(_text("", "".join(nodes)), "chain.mtlx")
    text = _clean(result)
    np.testing.assert_allclose(_values(text), UV + 0.5 * (count - 1))


def test_nesting_just_below_the_bound_is_read() -> None:
    text = "<materialx>" + "<a>" * (MAX_DEPTH - 2) + "</a>" * (MAX_DEPTH - 2) + "</materialx>"
    assert "E041" not in _codes(import_materialx(text, "deep.mtlx"))


# ---- the command ----


def test_matc_import_writes_the_mat(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    doc = mx.createDocument()
    node = doc.addNode("standard_surface", "SR", "surfaceshader")
    node.setInputValue("base_color", mx.Color3(1, 0, 0))
    doc.addMaterialNode("Red", node)
    source = tmp_path / "red.mtlx"
    source.write_text(mx.writeToXmlString(doc))
    out = tmp_path / "out" / "red.mat"
    assert main(["import", str(source), "-o", str(out)]) == 0
    assert "material Red {" in out.read_text()
    assert main(["check", str(out)]) == 0
    other = tmp_path / "red.xml"
    other.write_text(source.read_text())
    assert main(["import", "--from", "mtlx", str(other), "-o", str(tmp_path / "b.mat")]) == 0
    node.setInputValue("coat", 0.5)  # a lobe pbr lacks: dropped with a warning, status 0
    source.write_text(mx.writeToXmlString(doc))
    assert main(["import", str(source), "-o", str(out)]) == 0
    assert "material Red {" in out.read_text()
    assert "red.mtlx:5:5: warning[W005]: input 'coat'" in capsys.readouterr().err
    usd = doc.addNode("UsdPreviewSurface", "SR_usd", "surfaceshader")
    usd.setInputValue("useSpecularWorkflow", 1)  # not imported: written, the status is 1
    source.write_text(mx.writeToXmlString(doc))
    assert main(["import", str(source), "-o", str(out)]) == 1
    assert "error[E044]: input 'useSpecularWorkflow'" in capsys.readouterr().err


def test_matc_import_writes_nothing_for_a_broken_document(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = tmp_path / "bad.mtlx"
    source.write_text(HOSTILE["billion laughs"])
    out = tmp_path / "bad.mat"
    assert main(["import", str(source), "-o", str(out)]) == 1
    assert not out.exists()
    assert "bad.mtlx:2:1: error[E041]" in capsys.readouterr().err


def test_matc_import_refuses_a_huge_file_before_reading_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = tmp_path / "huge.mtlx"
    with open(source, "wb") as handle:
        handle.truncate(80 * 1024 * 1024)  # sparse: nothing is written to disk
    assert main(["import", str(source), "-o", str(tmp_path / "huge.mat")]) == 1
    assert "[E041]" in capsys.readouterr().err


# ---- MaterialX's own graphs ----


def _library_graphs() -> list[tuple[str, str]]:
    """Each nodegraph of MaterialX's standard library (stdlib_ng.mtlx) with its
    nodedef, as a document of its own (the installed package ships no example
    materials: resources/Materials/Examples is not in the wheel)."""
    folder = library_folder()
    assert folder is not None
    library = mx.createDocument()
    mx.readFromXmlFile(library, os.path.join(folder, "stdlib", "stdlib_defs.mtlx"))
    graphs = mx.createDocument()
    mx.readFromXmlFile(graphs, os.path.join(folder, "stdlib", "stdlib_ng.mtlx"))
    out = []
    for graph in graphs.getNodeGraphs():
        nodedef = library.getNodeDef(graph.getNodeDefString())
        if nodedef is None:
            continue
        doc = mx.createDocument()
        doc.copyContentFrom(_wrapped(nodedef, graph))
        out.append((graph.getName(), mx.writeToXmlString(doc)))
    return out


def _wrapped(nodedef: Any, graph: Any) -> Any:
    doc = mx.createDocument()
    doc.addChildOfCategory("nodedef", nodedef.getName()).copyContentFrom(nodedef)
    doc.addNodeGraph(graph.getName()).copyContentFrom(graph)
    return doc


def test_materialx_library_graphs_import_without_a_traceback() -> None:
    graphs = _library_graphs()
    library, implementations = installed_library(), installed_graphs()
    clean = 0
    for name, text in graphs:
        result = import_materialx(text, f"{name}.mtlx", library, graphs=implementations)
        assert result.text or result.has_errors, name
        clean += not result.diagnostics
    # Measured: see docs/materialx.md; most need nodes .mat does not have yet.
    assert len(graphs) > 100 and clean >= 40, (clean, len(graphs))


# ---- random graphs ----

TYPES = {"float": 1, "vector2": 2, "vector3": 3, "color3": 3, "color4": 4}
Meaning = Callable[[list[np.ndarray]], np.ndarray]
NODES: dict[str, tuple[tuple[str, ...], Meaning]] = {
    "add": (("in1", "in2"), lambda a: a[0] + a[1]),
    "subtract": (("in1", "in2"), lambda a: a[0] - a[1]),
    "multiply": (("in1", "in2"), lambda a: a[0] * a[1]),
    "max": (("in1", "in2"), lambda a: np.maximum(a[0], a[1])),
    "min": (("in1", "in2"), lambda a: np.minimum(a[0], a[1])),
    "mix": (("fg", "bg", "mix"), lambda a: a[1] + (a[0] - a[1]) * a[2]),
    "clamp": (("in", "low", "high"), lambda a: np.minimum(np.maximum(a[0], a[1]), a[2])),
    "absval": (("in",), lambda a: np.abs(a[0])),
}


@st.composite
def _random_graph(draw: st.DrawFn) -> tuple[str, np.ndarray]:
    """A MaterialX document of random nodes of one type, and its output's value
    at UV (computed here, by MaterialX's meaning of each node)."""
    type_ = draw(st.sampled_from(sorted(TYPES)))
    width = TYPES[type_]
    doc = mx.createDocument()
    ng = doc.addNodeGraph("NG")
    uv = ng.addNode("texcoord", "uv", "vector2")
    start = ng.addNode("convert", "start", type_) if width != 2 else None
    made: list[tuple[Any, np.ndarray]] = [(uv, UV)]
    if start is not None:
        start.setConnectedNode("in", uv)
        made = [(start, _converted(UV, width))]
    for index in range(draw(st.integers(1, 8))):
        kind = draw(st.sampled_from(sorted(NODES)))
        ports, meaning = NODES[kind]
        node = ng.addNode(kind, f"n{index}", type_)
        args = []
        for port in ports:
            scalar = port == "mix"
            if not scalar and draw(st.booleans()):
                source, value = made[draw(st.integers(0, len(made) - 1))]
                node.setConnectedNode(port, source)
                args.append(value)
                continue
            number = draw(st.integers(-32, 32)) / 8  # MaterialX writes 6 digits: exact
            node.setInputValue(port, _mx_value("float" if scalar else type_, number))
            args.append(np.full((len(UV), 1 if scalar else width), number))
        made.append((node, meaning(args)))
    ng.addOutput("out", type_).setConnectedNode(made[-1][0])
    return mx.writeToXmlString(doc), made[-1][1]


def _converted(uv: np.ndarray, width: int) -> np.ndarray:
    """MaterialX's convert of a vector2: padded with 0 (and 1 for a fourth)."""
    if width == 1:
        return uv[:, :1]
    pad = [np.zeros(len(uv)), np.ones(len(uv))][: width - 2]
    return np.stack([uv[:, 0], uv[:, 1], *pad], axis=1) if width > 2 else uv


def _mx_value(type_: str, number: float) -> Any:
    if type_ == "float":
        return number
    return {
        "vector2": mx.Vector2,
        "vector3": mx.Vector3,
        "color3": mx.Color3,
        "color4": mx.Color4,
    }[type_](*([number] * TYPES[type_]))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_random_graph())
def test_random_graphs_import_compile_and_mean_the_same(case: tuple[str, np.ndarray]) -> None:
    text, expected = case
    result = import_materialx(text, "random.mtlx")
    mat = _clean(result)
    np.testing.assert_allclose(_values(mat), expected, rtol=1e-6, atol=1e-6)


# ---- the round trip through --target mtlx ----


def _shader_lines(folder: Path) -> dict[str, list[str]]:
    """Each shader's lines without comments (which name the file and its lines)."""
    out = {}
    for path in sorted(folder.glob("*.frag")) + sorted(folder.glob("*.vert")):
        lines = [line.split("//")[0].rstrip() for line in path.read_text().splitlines()]
        out[path.name] = [line for line in lines if line]
    return out


@pytest.mark.parametrize("example", ["pbr.mat"])
def test_export_then_import_gives_the_same_glsl(
    example: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A pbr material through `matc build --target mtlx` and back through
    `matc import` compiles to the GLSL it compiled to (names, order and all)."""
    source = Path(__file__).resolve().parent.parent / "examples" / example
    assert main(["build", str(source), "--target", "mtlx", "-o", str(tmp_path / "mtlx")]) == 0
    imported = []
    for document in sorted((tmp_path / "mtlx").glob("*.mtlx")):
        out = tmp_path / "mat" / (document.stem + ".mat")
        assert main(["import", str(document), "-o", str(out)]) == 0, capsys.readouterr().err
        imported.append(out.read_text())
    again = tmp_path / "again.mat"
    again.write_text("\n".join(imported))
    assert main(["build", str(source), "-o", str(tmp_path / "a")]) == 0
    assert main(["build", str(again), "-o", str(tmp_path / "b")]) == 0
    assert _shader_lines(tmp_path / "a") == _shader_lines(tmp_path / "b")


def _mapped_definitions() -> list[Any]:
    """MaterialX's standard nodedefs that materialx_names maps (by its table or
    by name) whose inputs and output are all of types .mat has."""
    library = _materialx_library()
    wanted = set(TYPES) | {"vector4"}
    found = []
    for nodedef in library.getNodeDefs():
        types = [i.getType() for i in nodedef.getActiveInputs()]
        outputs = nodedef.getActiveOutputs()
        if len(outputs) != 1 or outputs[0].getType() not in wanted:
            continue
        if not set(types) <= wanted or nodedef.getNodeGroup() in ("texture2d", "texture3d"):
            continue
        if nodedef.getNodeString() in ("constant", "convert", "dot", "separate2", "separate3"):
            continue
        found.append(nodedef)
    return found


@functools.cache
def _mapped() -> list[Any]:
    from matc.interop.library import signatures
    from matc.interop.materialx_coverage import Definition, Input, mapping

    library = signatures()
    out = []
    for nodedef in _mapped_definitions():
        inputs = tuple(Input(i.getName(), i.getType()) for i in nodedef.getActiveInputs())
        outputs = ((nodedef.getActiveOutputs()[0].getName(), nodedef.getType()),)
        typed = Definition(nodedef.getName(), nodedef.getNodeString(), "", inputs, outputs)
        if mapping(typed, library) is not None:
            out.append(nodedef)
    return out


@st.composite
def _library_graph(draw: st.DrawFn) -> str:
    """A graph of random mapped MaterialX nodes, each input connected to an
    earlier node of its type or left at its default."""
    doc = mx.createDocument()
    ng = doc.addNodeGraph("NG")
    made: dict[str, list[Any]] = {}
    for index in range(draw(st.integers(1, 6))):
        nodedef = draw(st.sampled_from(_mapped()))
        node = ng.addNodeInstance(nodedef, f"n{index}")
        for port in nodedef.getActiveInputs():
            sources: list[Any] = made.get(port.getType(), [])
            connect: bool = draw(st.booleans())
            if sources and connect:
                node.setConnectedNode(port.getName(), draw(st.sampled_from(sources)))
        made.setdefault(nodedef.getType(), []).append(node)
    last = ng.getNodes()[-1]
    ng.addOutput("out", last.getType()).setConnectedNode(last)
    return str(mx.writeToXmlString(doc))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_library_graph())
def test_random_graphs_of_every_mapped_node_import_and_compile(text: str) -> None:
    result = import_materialx(text, "random.mtlx")
    problems = [render_text(result.source, d) for d in result.diagnostics]
    assert result.text, "\n".join(problems)
    codes = {d.code for d in result.diagnostics}
    assert codes <= {"E044"}, "\n".join(problems)  # only inputs .mat takes at defaults
    analysis = analyse(Source("random.mat", result.text), CompileOptions(check_files=False))
    assert not [d for d in analysis.diagnostics if d.is_error]
