"""Random well-typed materials on GL (moderngl; Mesa llvmpipe through EGL in
CI) against the float64 reference: every node at every width
(tests/strategies.py), at -O and -O0, on both GL dialects. The check is the one
the wgpu targets' properties make (tests/numeric_chains.py's check_material:
finite colour within the GLSL path's TOLERANCE, kept masks equal away from the
cutoff, random fragments and 4x4 textures); here each build is drawn by
tests/fragment_harness.py, as test_reference.py draws the examples.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from fragment_harness import run_fragments
from hypothesis import HealthCheck, given, settings
from numeric_chains import MaterialRun, check_material
from strategies import materials

from matc.reference import Fragments, Scene

DIALECTS = ("glsl400", "glsl300es")


def _draw(gl: Any) -> MaterialRun:
    def draw(build: Any, fragments: Fragments, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        return run_fragments(gl, build.shaders, fragments, scene)

    return draw


@pytest.mark.parametrize("dialect", DIALECTS)
@settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(text=materials())
def test_random_materials_match_the_reference(dialect: str, text: str, gl: Any) -> None:
    check_material(text, _draw(gl), dialect, dialect)


# What the property has found, kept as cases (each failed before its fix).
FOUND = {
    # A subnormal highlight times the float maximum: the GPU flushes the
    # highlight to 0, and the reference now does too (it gave 0.0077).
    "subnormal_highlight": "//\r\nmaterial A {\r\n\r\n    param lit: vec2 = (0)\r\n\r\n"
    "    output { color = (0) specular = (3.4028235e38) normal = (lit) alpha = (0) }\r\n}\r\n",
}


@pytest.mark.parametrize("dialect", ["glsl400", "glsl300es"])
@pytest.mark.parametrize("name", sorted(FOUND))
def test_what_the_property_found(name: str, dialect: str, gl: Any) -> None:
    check_material(FOUND[name], _draw(gl), dialect, dialect)
