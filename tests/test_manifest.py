"""The manifest is built once, by the driver, with the shaders
(`MaterialBuild.manifest`): what `matc build` writes, the preview renders from
and the viewer's programs list is that one value, wherever it lands."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from conftest import EXAMPLES

from matc.backends.hlsl import generate as generate_hlsl
from matc.backends.hlsl.manifest import hlsl_manifest_data
from matc.backends.wgsl import generate as generate_wgsl
from matc.backends.wgsl.manifest import wgsl_manifest_data
from matc.cli import main
from matc.driver import CompileOptions, MaterialBuild, compile_source, load, preview_build
from matc.scene import UNSET
from matc.view.payload import compile_for_view, node_program, view_document


def _builds(path: str, target: str = "glsl400") -> tuple[MaterialBuild, ...]:
    source, problem = load(path)
    assert problem is None
    compilation = compile_source(source, CompileOptions(target=target))
    assert compilation.ok
    return compilation.builds


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "examples"
    shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("build"))
    monkeypatch.chdir(folder)
    return folder


@pytest.mark.parametrize("out", ["out", "deep/er", "../elsewhere"])
@pytest.mark.parametrize("target", ["glsl400", "glsl300es"])
def test_build_writes_the_builds_manifest_relative_to_its_folder(
    workdir: Path, out: str, target: str
) -> None:
    assert main(["build", "basic.mat", "-o", out, "--target", target]) == 0
    (build,) = _builds("basic.mat", target)
    written = (Path(out) / "Stone.json").read_text()
    assert written == build.manifest.text(out)
    data = json.loads(written)
    assert Path(out, data["source"]).resolve() == Path("basic.mat").resolve()
    textures = [Path(out, s["texture"]).resolve() for s in data["samplers"]]
    assert textures == [Path(t).resolve() for t in build.textures]


def test_the_viewers_program_lists_the_manifests_uniforms(workdir: Path) -> None:
    source, compilation = compile_for_view("masks.mat")
    document = view_document(source, compilation, lambda path, written: written)
    (build,) = compilation.builds
    program = document["materials"][0]["program"]
    assert program["uniforms"] == build.manifest.uniforms != []
    engine = [{"name": u["name"], "type": u["type"]} for u in build.manifest.engine_uniforms]
    assert program["engine_uniforms"] == engine != []


def test_a_node_preview_is_a_whole_build(workdir: Path) -> None:
    """Its manifest is the focused material's: unlit, opaque, only the textures it reads."""
    source, compilation = compile_for_view("basic.mat")
    typed = compilation.analysis.typed[0]
    assert typed is not None
    binding = "bumps"
    build = preview_build(typed, binding, source, "glsl300es")
    assert build is not None
    data = build.manifest.data(".")
    assert (data["shading"], data["blend"]) == ("unlit", {"mode": "opaque"})
    assert [s["texture"] for s in data["samplers"]] == ["textures/stone_normal.png"]
    page = node_program(compilation.analysis, typed.ir.name, binding, lambda p, w: w)
    assert page is not None and page["uniforms"] == build.manifest.uniforms
    assert page["fragment"] == build.shaders.fragment


UNSET_DEFAULTS = {
    "LightDirStatic": list(UNSET.light.direction),
    "LightColor": list(UNSET.light.color),
    "LightDiffuseIntensity": [UNSET.light.diffuse],
    "LightAmbientIntensity": [UNSET.ambient.intensity],
}
ONE_FILE_MANIFESTS = {
    "wgsl": lambda build, source: wgsl_manifest_data(
        build.manifest, generate_wgsl(build.material, source), "."
    ),
    "hlsl": lambda build, source: hlsl_manifest_data(
        build.manifest, generate_hlsl(build.material, source), "."
    ),
}


@pytest.mark.parametrize("target", sorted(ONE_FILE_MANIFESTS))
def test_one_file_targets_give_every_default_as_numbers(target: str) -> None:
    """The host writes a wgsl or hlsl shader's defaults into its uniform buffer at
    the manifest's offsets: each is a list of floats of its type's width (the
    params' form), never a literal of some shading language."""
    source, problem = load(str(EXAMPLES / "basic.mat"))  # tangent space: a vertex-stage default
    assert problem is None
    (build,) = compile_source(source).builds
    data = ONE_FILE_MANIFESTS[target](build, source)
    listed = [u for u in data["uniforms"] + data["engine_uniforms"] if "default" in u]
    for uniform in listed:
        default = uniform["default"]
        width = 1 if uniform["type"] == "float" else int(uniform["type"][-1])
        assert isinstance(default, list) and len(default) == width, uniform
        assert all(isinstance(v, float) for v in default), uniform
    engine = {u["name"]: u["default"] for u in data["engine_uniforms"] if "default" in u}
    assert engine == UNSET_DEFAULTS
    glsl = {u["name"]: u["default"] for u in build.manifest.engine_uniforms if "default" in u}
    assert glsl["LightColor"] == "vec3(1.0)"  # the GLSL dialects keep GLSL's literals
