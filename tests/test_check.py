"""Checker behaviour beyond one code per file: what is warned about as left
out must be exactly what the passes leave out."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
import pytest
from shader_tools import declared, glslang_errors, link

from matc.driver import analyse, compile_source
from matc.ir.types import all_fit_float32, fits_float32
from matc.syntax.source import Source


def codes(text: str) -> list[tuple[str, str]]:
    analysis = analyse(
        Source("t.mat", text),
    )
    return [(d.code, text[d.span.start : d.span.end]) for d in analysis.diagnostics]


def test_shininess_without_specular_has_no_effect() -> None:
    text = "material A { s = 10 * texcoord().x output { color = 1 shininess = s } }"
    assert codes(text) == [("W001", "s"), ("W003", "shininess = s")]


def test_an_operand_times_zero_is_left_out_with_a_warning() -> None:
    text = "material A { s = texcoord().x output { color = 1 specular = s * 0 } }"
    assert ("W001", "s") in codes(text)


def test_a_binding_read_by_a_param_default_or_the_cutoff_is_used() -> None:
    text = (
        "material A { k = 0.25 c = 0.5 param p: float = k blend masked(c)\n"
        " output { color = p alpha = texcoord().x } }"
    )
    assert codes(text) == []
    built = compile_source(Source("t.mat", text))
    fragment = built.builds[0].shaders.fragment
    assert built.ok and "float surface_alpha = TexCoord.x;" in fragment
    assert "if (surface_alpha < 0.5) discard;" in fragment


def test_a_param_cannot_be_the_cutoff() -> None:
    text = "material A { param c: float = 0.5 blend masked(c) output { color = 1 alpha = 0 } }"
    assert ("E027", "c") in codes(text)


@pytest.mark.parametrize(
    "text",
    [
        "material A { param p: float = 1e38 * 10 output { color = p } }",
        "material A { blend masked(1e38 * 10) output { color = 1 alpha = 0.5 } }",
    ],
)
def test_constants_beyond_float_range_are_errors(text: str) -> None:
    assert {c for c, _ in codes(text)} & {"E025", "E027"}


def test_the_float32_range_is_numpy_s() -> None:
    """fits_float32 compares against the rounding boundary instead of casting."""
    largest = float(np.finfo(np.float32).max)
    edge = 2.0**128 - 2.0**103  # halfway to 2**128: rounds to infinity
    samples = [0.0, -0.0, 1.0, largest, edge, math.nextafter(edge, 0.0), math.inf, math.nan]
    samples += [math.nextafter(largest, math.inf), 1e38, 1e39, -1e39, 5e-324]
    for value in samples + [-v for v in samples]:
        with np.errstate(over="ignore"):
            expected = bool(np.isfinite(np.float32(value)))
        assert fits_float32(value) is expected, value
    assert all_fit_float32(np.array([1.0, -largest])) and not all_fit_float32(np.array([0, edge]))


def test_black_and_no_specular_needs_no_normal() -> None:
    text = (
        'material A { n = texture("examples/textures/stone_normal.png")\n'
        " output { color = vec3(0) normal = n } }"
    )
    assert ("W003", "normal = n") in codes(text) and ("W001", "n") in codes(text)


@pytest.mark.parametrize(
    "text",
    [
        "material A { lit = texcoord().x * 2 view_dir = lit + 1\n"
        " output { color = vec3(lit, view_dir, lit) specular = lit } }",
        "material A { param light_dir: float = 0.5 surface_normal = light_dir\n"
        " output { color = surface_normal specular = 1 } }",
    ],
)
def test_user_names_never_clash_with_the_shader_s_own(text: str, gl: Any, glslang: str) -> None:
    built = compile_source(Source("t.mat", text))
    assert built.ok
    shaders = built.builds[0].shaders
    assert glslang_errors(glslang, shaders.fragment, shaders.vertex) == ""
    assert declared(shaders.vertex, shaders.fragment) <= link(gl, shaders.vertex, shaders.fragment)


@pytest.mark.parametrize("kind", ["device", "fifo", "folder", "missing"])
def test_a_texture_path_that_is_not_a_regular_file_says_so(tmp_path: Any, kind: str) -> None:
    """E024 says "does not exist" only when nothing is there: /dev/zero, a FIFO
    or a folder exist, and reading one as an image would hang or fail."""
    path = {"device": "/dev/zero", "fifo": str(tmp_path / "pipe"), "folder": str(tmp_path)}.get(
        kind, str(tmp_path / "gone.png")
    )
    if kind == "fifo":
        os.mkfifo(path)
    text = f'material M {{ output {{ color = texture("{path}").rgb }} }}'
    (error,) = analyse(Source(str(tmp_path / "m.mat"), text)).diagnostics
    why = "does not exist" if kind == "missing" else "is not a regular file"
    assert (error.code, error.message) == ("E024", f"texture file '{path}' {why}")
