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


@pytest.mark.parametrize(
    ("before", "expected"),
    [
        (SCENE + "environment: ", ["studio", '"FILE"']),
        (SCENE + "dynamic environment: st", ["studio", '"FILE"']),
        (SCENE + "environment: studio { ", ["intensity", "rotation"]),
        (SCENE + 'environment: "sky.hdr" { intensity = 2, ', ["intensity", "rotation"]),
        (SCENE + "output = ldr(", ["no_alpha", "aces", "neutral", "srgb"]),
        (SCENE + "output = ldr(aces, ", ["no_alpha", "aces", "neutral", "srgb"]),
        (SCENE + "output = hdr(", ["no_alpha"]),  # a tone map or an encoding is LDR only
    ],
)  # fmt: skip
def test_environment_and_output_stage_completion(before: str, expected: list[str]) -> None:
    items = scenes.completion(before)
    assert items is not None and [i.label for i in items] == expected


def test_a_scene_statement_offers_the_environment() -> None:
    items = scenes.completion(SCENE)
    assert items is not None
    labels = [i.label for i in items]
    assert labels[:4] == ["light", "dynamic light", "environment", "dynamic environment"]
    assert "exposure" in labels
    snippet = next(i for i in items if i.label == "environment").insert_text
    assert snippet == "environment: ${1|studio|}"
    # a value (`intensity = `) is the ordinary completion's: nodes and constructors
    assert scenes.completion(SCENE + "environment: studio { intensity = ") is None


def test_environment_hover() -> None:
    text = (
        SCENE + "environment: studio { rotation = 30 }\n    exposure = dynamic(0)\n"
        "    output = ldr(aces, srgb)\n}"
    )

    def at(word: str) -> str | None:
        return scenes.hover(text, word, text.index(word))

    assert at("rotation") == (
        "**rotation** (environment): degrees the environment is turned about its up axis "
        "(+Y); the host's EnvironmentMatrix carries it (float, default 0, in [-360, 360])"
    )
    environment, studio = at("environment"), at("studio")
    assert environment is not None and environment.startswith("**environment**: image-based")
    assert "(.hdr, .exr)" in environment and "- `intensity`:" in environment
    assert studio is not None and studio.startswith("**studio** (environment): matc's built-in")
    assert (at("exposure") or "").startswith("**exposure** (setting): exposure in stops")
    assert (at("aces") or "").startswith("**aces** (tone map): ")
    assert (at("srgb") or "").startswith("**srgb** (encoding): ")
    outside = "material M {\n    studio = 1\n}"
    assert scenes.hover(outside, "studio", outside.index("studio")) is None
