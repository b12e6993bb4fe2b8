"""The main node's words in the editor (matc_lsp.shading_words): inside
`output {`, the fields of the material's own shading model with their types,
defaults and ranges; after `shading pbr(`, the tone maps and encodings. Called
through matc_lsp.features on an analysis, as the server does (over stdio:
test_lsp_features.py's sessions share the same functions)."""

from __future__ import annotations

from lsprotocol import types

from matc.driver import analyse
from matc.ir.shading import ENCODINGS, SHADING_MODELS, TONEMAPS
from matc.syntax.source import Source
from matc_lsp import features, shading_words
from matc_lsp.convert import lsp_position

PBR = """material Chrome {
    shading pbr(aces, srgb)
    output {
        base_color = vec3(0.9)
        roughness = 0.2
        $
    }
}

material Brick {
    output {
        color = vec3(0.8)
        $
    }
}
""".replace("$", "")


def _position(text: str, offset: int) -> types.Position:
    return lsp_position(Source("t.mat", text), offset)


def _labels(text: str, offset: int) -> list[str]:
    analysis = analyse(Source("t.mat", text))
    found = features.completion(analysis, _position(text, offset))
    return [i.label for i in found.items]


def _hover(text: str, offset: int) -> str | None:
    found = features.hover(analyse(Source("t.mat", text)), _position(text, offset))
    if found is None:
        return None
    assert isinstance(found.contents, types.MarkupContent)
    return found.contents.value


def test_output_completion_offers_the_materials_own_model() -> None:
    pbr = _labels(PBR, PBR.index("        \n    }"))
    fields = [f.name for f in SHADING_MODELS["pbr"].fields]
    assert pbr[: len(fields)] == fields
    assert "shininess" not in pbr  # blinn_phong's, not pbr's
    brick = _labels(PBR, PBR.rindex("        \n    }"))
    assert brick[:5] == ["color", "specular", "shininess", "normal", "alpha"]
    assert "roughness" not in brick


def test_a_fields_detail_says_type_default_and_range() -> None:
    analysis = analyse(Source("t.mat", PBR))
    items = features.completion(analysis, _position(PBR, PBR.index("        \n    }"))).items
    detail = {i.label: i.detail for i in items}
    assert (detail["roughness"] or "").endswith("(float, default 1, clamped to [0, 1])")
    assert (detail["base_color"] or "").endswith(
        "(vec3; a vec4 is cut to it, default vec3(1), clamped to [0, 1])"
    )
    assert (detail["ior"] or "").endswith("(float, default 1.5, clamped to at least 1)")
    assert (detail["emissive"] or "").endswith("default vec3(0), clamped to at least 0)")


def test_hover_on_a_bound_field() -> None:
    found = _hover(PBR, PBR.index("roughness") + 2)
    assert found == (
        "**roughness** (pbr field): perceptual roughness; the GGX width is its square, "
        "clamped from below (see the pbr model's edges) (float, default 1, clamped to [0, 1])"
    )
    color = _hover(PBR, PBR.index("color = vec3(0.8)"))
    assert color is not None and color.startswith("**color** (blinn_phong field): diffuse")


def test_shading_options_completion_and_hover() -> None:
    text = PBR.replace("shading pbr(aces, srgb)", "shading pbr(")
    assert _labels(text, text.index("pbr(") + 4) == [*TONEMAPS, *ENCODINGS]
    written = PBR.replace("pbr(aces, srgb)", "pbr(aces, )")
    assert _labels(written, written.index(", )") + 2) == list(ENCODINGS)  # a tone map is written
    plain = PBR.replace("shading pbr(aces, srgb)", "shading blinn_phong(")
    assert _labels(plain, plain.index("phong(") + 6) == []  # it takes no options
    assert (_hover(PBR, PBR.index("aces")) or "").startswith("**aces** (tone map): Stephen Hill")
    assert (_hover(PBR, PBR.index("srgb")) or "").startswith("**srgb** (encoding): sRGB's")


def test_field_doc_of_a_field_without_a_clamp() -> None:
    alpha = SHADING_MODELS["pbr"].field("alpha")
    assert alpha is not None
    assert shading_words.field_doc(alpha).endswith("(float, default 1)")
