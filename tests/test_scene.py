"""The scene's defaults are written once (matc.scene): every host reads them."""

from __future__ import annotations

import re
from pathlib import Path

from matc.backends.shader_interface import LIGHT_DIRECTION, LIGHT_UNIFORMS
from matc.cli import _parser
from matc.preview.render import Light, View
from matc.reference import Scene as ReferenceScene
from matc.scene import PREVIEW, UNSET, Camera
from matc.view.payload import scene_document

VIEWER = Path(__file__).resolve().parent.parent / "compiler/matc/view/assets/viewer.js"


def test_the_shaders_declare_the_unset_scene() -> None:
    declared = {name: default for name, _, default, _ in (*LIGHT_UNIFORMS, LIGHT_DIRECTION)}
    assert declared == {
        "LightColor": (1.0, 1.0, 1.0),
        "LightDiffuseIntensity": (1.0,),
        "LightAmbientIntensity": (0.2,),
        "LightDirStatic": (0.0, 0.0, 1.0),
    }
    assert (UNSET.light.color, UNSET.light.diffuse, UNSET.ambient.intensity) == (
        (1.0, 1.0, 1.0),
        1.0,
        0.2,
    )
    reference = ReferenceScene()
    assert reference.light_color == UNSET.light.color
    assert reference.diffuse_intensity == UNSET.light.diffuse
    assert reference.ambient_intensity == UNSET.ambient.intensity


def test_matc_preview_and_its_renderer_start_from_the_preview_scene() -> None:
    args = _parser().parse_args(["preview", "m.mat", "-o", "m.png"])
    assert Camera(args.yaw, args.pitch, args.distance, args.fov) == PREVIEW.camera
    light = Light(args.light_dir, args.light_color, args.diffuse_intensity, args.ambient_intensity)
    assert light == Light()
    assert (Light().direction, Light().ambient) == (
        PREVIEW.light.direction,
        PREVIEW.ambient.intensity,
    )
    assert args.background == View().background == PREVIEW.background
    assert View().camera == PREVIEW.camera


def test_the_viewer_takes_its_defaults_from_the_document() -> None:
    document = scene_document(PREVIEW)
    assert document["camera"] == {"yaw": 30.0, "pitch": 20.0, "distance": 3.5, "fov": 40.0}
    assert document["light"]["ambient"] == PREVIEW.ambient.intensity
    assert document["background"] == [*PREVIEW.background, 1.0]
    script = VIEWER.read_text(encoding="utf-8")
    # no literal camera, light or background left in the page's script
    assert not re.search(r"\b(yaw|pitch|distance|fov|ambient|diffuse): \d", script)
    assert "0.12" not in script
