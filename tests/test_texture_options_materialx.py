"""The texture options and MaterialX (T): `image`/`tiledimage`'s address
modes, filter type and default and the file's colorspace import as the
texture's `wrap`, `filter`, `default` and `space`, and export back (a document
MaterialX's own validate() accepts); what has no counterpart is E044 at the
input (import) or E040 (export: `lod`, `bias`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import MaterialX as mx
import pytest
from materialx_render import problems

from matc import __version__
from matc.driver import CompileOptions, compile_source
from matc.interop.materialx_export import export_material
from matc.interop.materialx_import import Imported, import_materialx
from matc.interop.materialx_texture import export_inputs, import_options
from matc.ir.texture import TextureOptions
from matc.syntax.source import Source


def _import(doc: Any) -> Imported:
    ok, why = doc.validate()
    assert ok, why
    return import_materialx(mx.writeToXmlString(doc), "test.mtlx")


def _image(tag: str, inputs: dict[str, Any], colour_space: str = "") -> Imported:
    doc = mx.createDocument()
    graph = doc.addNodeGraph("NG")
    node = graph.addNode(tag, "wood", "color3")
    file = node.setInputValue("file", "wood.png", "filename")
    if colour_space:
        file.setAttribute("colorspace", colour_space)
    for name, value in inputs.items():
        node.setInputValue(name, value)
    graph.addOutput("out", "color3").setConnectedNode(node)
    return _import(doc)


def _call(result: Imported) -> str:
    return next(line.strip() for line in result.text.splitlines() if "texture(" in line)


@pytest.mark.parametrize(
    ("inputs", "colour_space", "options"),
    [
        ({}, "", ""),
        ({"uaddressmode": "clamp", "vaddressmode": "clamp"}, "", ', wrap: "clamp"'),
        ({"uaddressmode": "mirror", "vaddressmode": "mirror"}, "", ', wrap: "mirror"'),
        ({"filtertype": "closest"}, "", ', filter: "nearest"'),
        ({"filtertype": "linear"}, "", ""),  # MaterialX's default: the trilinear filter
        ({"default": mx.Color3(0.5, 0.25, 1)}, "", ", default: vec4(0.5, 0.25, 1, 1)"),
        ({}, "srgb_texture", ', space: "srgb"'),
        ({}, "lin_rec709", ', space: "linear"'),
    ],
)
def test_image_inputs_import_as_options(
    inputs: dict[str, Any], colour_space: str, options: str
) -> None:
    result = _image("image", inputs, colour_space)
    assert [d.code for d in result.diagnostics] == []
    assert f'texture("wood.png"{options}).rgb' in _call(result)


def test_a_tiledimage_passes_its_options_through_materialx_graph() -> None:
    result = _image(
        "tiledimage",
        {"filtertype": "closest"},  # (its image's address modes are MaterialX's: periodic)
        "srgb_texture",
    )
    assert [d.code for d in result.diagnostics] == []
    assert 'filter: "nearest", space: "srgb")' in _call(result)


@pytest.mark.parametrize(
    ("inputs", "colour_space", "input_name"),
    [
        ({"uaddressmode": "clamp"}, "", "uaddressmode"),  # v stays periodic
        ({"uaddressmode": "constant", "vaddressmode": "constant"}, "", "uaddressmode"),
        ({"filtertype": "cubic"}, "", "filtertype"),
        ({}, "acescg", "file"),
    ],
)
def test_what_has_no_option_is_E044_at_its_input(
    inputs: dict[str, Any], colour_space: str, input_name: str
) -> None:
    result = _image("image", inputs, colour_space)
    assert [d.code for d in result.diagnostics] == ["E044"]
    assert f"'{input_name}'" in result.diagnostics[0].message
    line, _ = result.source.line_col(result.diagnostics[0].span.start)
    assert input_name in result.source.line_text(line)
    assert 'texture("wood.png"' in _call(result)  # the rest is imported


def test_the_mapping_round_trips() -> None:
    options = TextureOptions(wrap="mirror", filter="nearest", default=(0.5, 0.25, 1.0, 1.0))
    raw = {name: value for name, _, value in export_inputs(options, "vector4")}
    written, problems_found = import_options(raw, "vector4", "srgb_texture")
    assert problems_found == []
    assert written == [
        'wrap: "mirror"',
        'filter: "nearest"',
        "default: vec4(0.5, 0.25, 1, 1)",
        'space: "srgb"',
    ]


def _export(tmp_path: Path, call: str) -> tuple[str | None, list[str]]:
    text = f"material M {{\n    shading unlit\n    t = {call}\n    output {{ color = t.rgb }}\n}}\n"
    source = Source(str(tmp_path / "m.mat"), text)
    compilation = compile_source(source, CompileOptions(check_files=False))
    typed = compilation.analysis.typed[0]
    assert typed is not None
    exported = export_material(typed, str(tmp_path), __version__)
    return exported.text, [d.code for d in exported.diagnostics]


def test_export_writes_the_options_and_they_import_back(tmp_path: Path) -> None:
    options = 'wrap: "clamp", filter: "nearest", default: vec4(0, 0.5, 1, 1), space: "srgb"'
    call = f'texture("wood.png", {options})'
    document, codes = _export(tmp_path, call)
    assert codes == [] and document is not None
    assert problems(document) == ""  # MaterialX's validate()
    assert 'colorspace="srgb_texture"' in document
    assert '<input name="filtertype" type="string" value="closest" />' in document
    back = import_materialx(document, str(tmp_path / "M.mtlx"))
    assert 'wrap: "clamp", filter: "nearest", default: vec4(0, 0.5, 1, 1), space: "srgb")' in _call(
        back
    )


@pytest.mark.parametrize("level", ["lod: 2", "bias: 1"])
def test_a_level_of_detail_has_no_materialx_input(tmp_path: Path, level: str) -> None:
    _, codes = _export(tmp_path, f'texture("wood.png", {level})')
    assert codes == ["E040"]
