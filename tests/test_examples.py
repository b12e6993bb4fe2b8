"""Every example compiles; its output matches the golden files; the shaders are
accepted by glslangValidator and linked by Mesa, with nothing declared inactive."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from conftest import GOLDEN, example_files
from shader_tools import declared, glslang_errors, link

from matc.driver import compile_source, load


def _build(path: Path) -> dict[str, str]:
    source, problem = load(str(path.relative_to(path.parent.parent)))
    assert problem is None
    compilation = compile_source(source)
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    files = {}
    for build in compilation.builds:
        name = build.material.ir.name
        files[f"{name}.frag"] = build.shaders.fragment
        files[f"{name}.vert"] = build.shaders.vertex
        files[f"{name}.json"] = build.manifest.text("examples/build")
    return files


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(Path(__file__).resolve().parent.parent)


@pytest.mark.parametrize("path", example_files(), ids=lambda p: p.stem)
def test_golden(path: Path, update_golden: bool) -> None:
    for name, text in _build(path).items():
        golden = GOLDEN / name
        if update_golden:
            golden.parent.mkdir(exist_ok=True)
            golden.write_text(text)
        assert golden.exists(), f"no golden {golden}: run pytest --update-golden"
        assert text == golden.read_text(), f"{name} differs from its golden file"


@pytest.mark.parametrize("path", example_files(), ids=lambda p: p.stem)
def test_shaders_validate_and_link(path: Path, gl: Any, glslang: str) -> None:
    files = _build(path)
    for name in [n[:-5] for n in files if n.endswith(".frag")]:
        fragment, vertex = files[f"{name}.frag"], files[f"{name}.vert"]
        assert glslang_errors(glslang, fragment, vertex) == ""
        active = link(gl, vertex, fragment)
        assert declared(vertex, fragment) <= active, "a declared uniform or attribute is inactive"
