"""docs/language.md's table of the manifest says what the manifest holds."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_manifest import ONE_FILE_MANIFESTS

from matc.backends.glsl import TARGETS
from matc.driver import CompileOptions, compile_source
from matc.syntax.source import Source

DOCS = Path(__file__).resolve().parent.parent / "docs" / "language.md"
TANGENT = """material Bumpy {
    output { color = #808080 normal = vec3(0.5, 0.5, 1) specular = 0.5 }
}
"""


def _row(field: str) -> str:
    prefix = f"| `{field}` |"
    rows = [line for line in DOCS.read_text().splitlines() if line.startswith(prefix)]
    assert len(rows) == 1, f"docs/language.md has {len(rows)} rows for the manifest's {field}"
    return rows[0]


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_the_manifest_row_names_what_the_manifest_holds(target: str) -> None:
    compilation = compile_source(Source("b.mat", TANGENT), CompileOptions(target=target))
    build = compilation.builds[0]
    data = build.manifest.data(".")
    shaders = _row("shaders")
    for key, value in data["shaders"].items():
        assert f'"{key}"' in shaders, f"the shaders row does not name {key}"
        shown = json.dumps(value).replace("Bumpy", "NAME")
        assert shown in shaders, f"the shaders row does not give {key} = {value}"
    engine = _row("engine_uniforms")
    defaults = [u for u in data["engine_uniforms"] if "default" in u]
    for uniform in defaults:
        assert f"{uniform['stage']}-stage" in engine or uniform["stage"] == "fragment"
        if uniform["stage"] == "vertex":
            assert f"`{uniform['name']}`" in engine
    assert "none in the manifest" not in engine
    assert any(u["stage"] == "vertex" for u in defaults)  # LightDirStatic in tangent space


@pytest.mark.parametrize("target", ["glsl400", *sorted(ONE_FILE_MANIFESTS)])
def test_the_engine_uniforms_row_gives_each_targets_form_of_a_default(target: str) -> None:
    source = Source("b.mat", TANGENT)
    (build,) = compile_source(source).builds
    if target in ONE_FILE_MANIFESTS:
        data = ONE_FILE_MANIFESTS[target](build, source)
    else:
        data = build.manifest.data(".")
    ambient = next(u for u in data["engine_uniforms"] if u["name"] == "LightAmbientIntensity")
    assert f"`{json.dumps(ambient['default'])}`" in _row("engine_uniforms")


def test_the_pbr_row_names_what_a_pbr_manifest_holds() -> None:
    """Each key of the pbr field (with an output stage), and each option's value."""
    text = "material M { shading pbr(neutral, srgb) }"
    data = compile_source(Source("m.mat", text)).builds[0].manifest.data(".")
    row = _row("pbr")
    for key in (*data["pbr"], *data["pbr"]["dfg"]):
        assert f"`{key}`" in row, f"the pbr row does not name {key}"
    for value in ("aces", "neutral", "none", "srgb", "linear"):
        assert f'`"{value}"`' in row
    assert '`"pbr"`' in _row("shading")
