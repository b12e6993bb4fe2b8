"""The manifest is built once, by the driver, with the shaders
(`MaterialBuild.manifest`): what `matc build` writes, the preview renders from
and the viewer's programs list is that one value, wherever it lands."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from conftest import EXAMPLES

from matc.cli import main
from matc.driver import CompileOptions, MaterialBuild, compile_source, load, preview_build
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
