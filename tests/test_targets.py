"""`matc build --target glsl300es`: GLSL ES 3.00 for WebGL2 (the browser viewer).

Each ES shader is validated by glslangValidator in the ES profile (its
`#version 300 es` line selects it), compiled and linked by Mesa (desktop GL 4.5
accepts ES 3.00 shaders), and draws exactly the image its GLSL 4.00 twin draws.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import example_files
from hypothesis import HealthCheck, given, settings
from shader_tools import glslang_errors, link
from strategies import materials

from matc.backends.glsl import TARGETS
from matc.driver import CompileOptions, analyse, compile_source, load, preview_shaders
from matc.preview.render import Renderer, View
from matc.preview.session import built_materials
from matc.syntax.source import Source

EXAMPLES = example_files()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with `textures` -> examples/textures, where the .mat files go."""
    folder = tmp_path_factory.mktemp("targets")
    os.symlink(EXAMPLES[0].parent / "textures", folder / "textures", target_is_directory=True)
    return folder


def _compile(path: Path, target: str) -> Any:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions(target=target))
    assert compilation.ok
    return compilation


# GLSL 4.00 returns a custom node's result through a precise local (Mesa refuses
# a precise return type), where ES, which has no `precise`, returns it directly.
_PRECISE_RESULT = re.compile(r"^(\s*)precise \w+ (\w+) = (.*?);(.*)\n\s*return \2;$", re.M)


def _body(shader: str) -> list[str]:
    """The lines that are not the dialect's: no version, precision, uniforms,
    output declarations or `precise` (glsl.Target: GLSL ES has none)."""
    return [
        line.replace("precise ", "")
        for line in _PRECISE_RESULT.sub(r"\1return \3;\4", shader).splitlines()
        if not line.startswith(("#version", "precision", "uniform "))
        and not line.endswith(("out vec4 FragColor;", "invariant FragColor;"))
    ]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_es_shaders_validate_in_the_es_profile_and_link(path: Path, glslang: str, gl: Any) -> None:
    for build in _compile(path, "glsl300es").builds:
        fragment, vertex = build.shaders.fragment, build.shaders.vertex
        assert fragment.startswith("#version 300 es\n") and vertex.startswith("#version 300 es\n")
        assert "precision highp float;" in fragment
        assert glslang_errors(glslang, fragment, vertex) == ""
        link(gl, vertex, fragment)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_es_differs_from_glsl400_only_in_header_and_uniform_defaults(path: Path) -> None:
    desktop = _compile(path, "glsl400").builds
    es = _compile(path, "glsl300es").builds
    for a, b in zip(desktop, es, strict=True):
        for stage in ("fragment", "vertex"):
            text_400, text_es = getattr(a.shaders, stage), getattr(b.shaders, stage)
            assert _body(text_400) == _body(text_es)
            uniforms_es = [line for line in text_es.splitlines() if line.startswith("uniform ")]
            assert all(" = " not in line.split(";")[0] for line in uniforms_es)
            uniforms_400 = [line for line in text_400.splitlines() if line.startswith("uniform ")]
            assert [u.split(";")[0].split(" = ")[0] for u in uniforms_400] == [
                u.split(";")[0] for u in uniforms_es
            ]


def test_es_differs_from_glsl400_only_in_dialect_with_custom_node_functions() -> None:
    text = (
        "node twice(x: float) -> float {\n    return x * 2 + 1\n}\n"
        "material F {\n    t = texcoord()\n"
        "    output { color = vec3(twice(t.x), twice(t.y), 0) }\n}\n"
    )
    shaders = [
        compile_source(Source("f.mat", text), CompileOptions(target=target)).builds[0].shaders
        for target in ("glsl400", "glsl300es")
    ]
    assert "precise float result = x * 2.0 + 1.0;" in shaders[0].fragment  # the case above
    assert _body(shaders[0].fragment) == _body(shaders[1].fragment)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_es_draws_the_glsl400_image(path: Path, gl: Any) -> None:
    renderer = Renderer(gl)
    view = View(mesh="teapot", size=96)
    desktop = built_materials(_compile(path, "glsl400"))
    es = built_materials(_compile(path, "glsl300es"))
    for a, b in zip(desktop, es, strict=True):
        image_400, image_es = renderer.render(a, view), renderer.render(b, view)
        assert image_400.driver_log is None and image_es.driver_log is None
        assert np.array_equal(image_400.image, image_es.image)


def test_manifest_names_the_dialect(tmp_path: Path) -> None:
    example = next(p for p in EXAMPLES if p.stem == "materials")
    for target, version, initialised in (("glsl400", 400, True), ("glsl300es", "300 es", False)):
        out = tmp_path / target
        done = subprocess.run(
            [sys.executable, "-m", "matc", "build", "--target", target, "-o", str(out), example],
            capture_output=True,
            text=True,
        )
        assert done.returncode == 0, done.stderr
        data = json.loads((out / "Gold.json").read_text())
        assert data["shaders"]["glsl_version"] == version
        assert data["shaders"]["uniform_defaults_in_shader"] is initialised


def test_unknown_target_is_a_usage_error(tmp_path: Path) -> None:
    example = EXAMPLES[0]
    done = subprocess.run(
        [sys.executable, "-m", "matc", "build", "--target", "metal", "-o", str(tmp_path), example],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert "glsl300es" in done.stderr and "Traceback" not in done.stderr
    assert not any(tmp_path.iterdir())


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(text=materials())
def test_random_materials_validate_as_es(text: str, glslang: str, workspace: Path) -> None:
    """Every node at every width, and each binding's own preview shader too."""
    source_path = workspace / "m.mat"
    source_path.write_text(text)
    source, _ = load(str(source_path))
    compilation = compile_source(source, CompileOptions(target="glsl300es"))
    assert compilation.ok
    for build in compilation.builds:
        assert glslang_errors(glslang, build.shaders.fragment, build.shaders.vertex) == ""
    analysis = analyse(source)
    for typed in analysis.typed:
        assert typed is not None
        for binding in typed.ir.bindings[:3]:
            shaders = preview_shaders(typed, binding.name, source, "glsl300es")
            assert shaders is not None
            assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""


def test_every_target_is_listed_in_the_docs() -> None:
    doc = (Path(__file__).resolve().parent.parent / "docs" / "language.md").read_text()
    for name in TARGETS:
        assert f"`{name}`" in doc, name
