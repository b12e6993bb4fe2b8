"""Completion and hover inside `scene` blocks, matc_lsp.scenes called directly
on the text before the cursor (over stdio: test_lsp_scene.py)."""

from __future__ import annotations

import pytest

from matc.ir.scene import MESH_ATTRIBUTES
from matc_lsp import scenes

SCENE = "scene S {\n    "


@pytest.mark.parametrize(
    ("before", "expected"),
    [
        (SCENE + "light a: ", ["directional", "point", "spot"]),
        (SCENE + "dynamic light a: sp", ["directional", "point", "spot"]),
        (SCENE + "light a: point { ", ["position", "color", "intensity", "range"]),
        (SCENE + "light a: spot { cone = 30, ", None),  # checked below: spot's fields
        (SCENE + "camera = ", ["perspective", "orthographic"]),
        (SCENE + "output = ", ["ldr", "hdr"]),
        (SCENE + "output = hdr(", ["no_alpha"]),
        (SCENE + "mesh = ", ["attributes"]),
        (SCENE + "mesh = attributes(normal, ", list(MESH_ATTRIBUTES)),
    ],
)  # fmt: skip
def test_completion_words(before: str, expected: list[str] | None) -> None:
    items = scenes.completion(before)
    assert items is not None
    labels = [i.label for i in items]
    if expected is None:
        assert labels[-2:] == ["cone", "inner"]
    else:
        assert labels == expected


@pytest.mark.parametrize(
    "before",
    [
        "material M {\n    ",  # a material: the ordinary completion
        SCENE + "ambient = ",  # a value: nodes and constructors
        SCENE + "light a: point { position = ",
        "scene S { }\nmaterial M {\n    ",
        "// scene S {\n",
    ],
)
def test_no_scene_completion_outside_scenes_or_in_values(before: str) -> None:
    assert scenes.completion(before) is None


def test_hover_words() -> None:
    text = SCENE + "light a: spot { cone = 30 }\n    camera = orthographic\n}"
    cone = scenes.hover(text, "cone", text.index("cone"))
    assert (
        cone == "**cone** (spot light): outer half-angle, degrees (float, default 45, in [0, 90])"
    )
    camera = scenes.hover(text, "orthographic", text.index("orthographic"))
    assert camera is not None and camera.startswith("**orthographic** (camera)")
    assert scenes.hover("material M { x = 1 }", "x", 13) is None
    light = SCENE + "light a: point { intensity = 2 }"
    intensity = scenes.hover(light, "intensity", light.index("intensity"))
    assert intensity is not None and intensity.endswith("(float, default 1, at least 0)")
