"""`matc preview --scene NAME`: the material drawn with its scene variant's
shaders (its lights, ambient, camera), the dynamic fields' uniforms set to the
values written, and what a preview cannot do with a scene reported.

The examples are previewed in the example scenes from a copy that imports
examples/scenes.mat (a scene of another file is seen through an import, as in
`matc build --scene`).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLE_SCENES, EXAMPLES
from PIL import Image
from test_scene_reference_gpu import SCENE_NAMES

from matc.cli import main
from matc.driver import CompileOptions, compile_source, load
from matc.preview.render import matrices, projection
from matc.preview.session import built_material, manifest_scene_uniforms
from matc.scene import PREVIEW

BACKGROUND = np.array(PREVIEW.background)
LAMP = (
    "scene Lamp {\n"
    "    light a: point { position = dynamic(vec3(1, 2, -2)), intensity = 3 }\n"
    "    ambient = dynamic(0.25)\n"
    "}\n"
    "material M { output { color = vec3(0.5) } }\n"
)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """basic.mat and pbr.mat importing the example scenes, beside their textures."""
    here = tmp_path_factory.mktemp("scenes")
    shutil.copytree(EXAMPLES / "textures", here / "textures")
    shutil.copytree(EXAMPLES / "environments", here / "environments")  # Sky's
    shutil.copyfile(EXAMPLE_SCENES, here / "scenes.mat")
    for name in ("basic.mat", "pbr.mat"):
        text = (EXAMPLES / name).read_text(encoding="utf-8")
        (here / name).write_text('import "scenes.mat"\n' + text, encoding="utf-8")
    return here


def preview(folder: Path, *args: str) -> np.ndarray:
    out = folder / "out.png"
    assert main(["preview", str(folder / "basic.mat"), "-o", str(out), "--size", "96", *args]) == 0
    with Image.open(out) as image:
        return np.asarray(image.convert("RGB"), dtype=np.float64) / 255.0


def covered(image: np.ndarray) -> np.ndarray:
    return np.abs(image - BACKGROUND).max(axis=-1) > 1.5 / 255.0


@pytest.mark.parametrize("scene", SCENE_NAMES)
def test_each_example_scene_previews(folder: Path, scene: str) -> None:
    image = preview(folder, "--scene", scene)
    mesh = covered(image)
    assert 0.2 < mesh.mean() < 0.8  # the sphere, not a blank or a fallback
    assert image[mesh].max() > 0.3  # lit


def test_the_scene_changes_the_image(folder: Path) -> None:
    """No ambient darkens what the sun does not reach; the lamps and spot
    light it differently; an orthographic camera draws another silhouette."""
    one_sun, sun_ambient = (
        preview(folder, "--scene", "OneSun"),
        preview(folder, "--scene", "SunAmbient"),
    )
    mesh = covered(sun_ambient)
    brighter = sun_ambient[mesh].sum(axis=-1) - one_sun[mesh].sum(axis=-1)
    assert (brighter >= -1.5 / 255).all() and brighter.mean() > 0.02
    lamps = preview(folder, "--scene", "TwoLampsSpot")
    assert np.abs(lamps - one_sun)[mesh].mean() > 0.05
    ortho = preview(folder, "--scene", "Ortho")
    assert (covered(ortho) != covered(sun_ambient)).sum() > 20


def test_a_scene_written_as_the_seeds_previews_as_no_scene(folder: Path) -> None:
    """The standard Default scene (the seed's light, towards the eye) against
    no --scene with the preview's light set to the same values."""
    seed = preview(folder, "--light-dir", "0,0,1")
    default = preview(folder, "--scene", "Default")
    assert np.abs(seed - default).max() <= 2.0 / 255.0


def test_orthographic_sees_at_every_depth_what_perspective_sees_at_the_centre() -> None:
    camera = PREVIEW.camera
    for depth in (camera.distance - 1.0, camera.distance, camera.distance + 1.0):
        point = np.array([0.3, 1.0, -depth, 1.0])  # eye space
        clip = projection(camera, kind="orthographic") @ point
        at_centre = projection(camera) @ np.array([0.3, 1.0, -camera.distance, 1.0])
        np.testing.assert_allclose(clip[:2] / clip[3], at_centre[:2] / at_centre[3])
    assert not np.allclose(matrices(camera)["MVP"], matrices(camera, kind="orthographic")["MVP"])


def test_dynamic_fields_are_set_from_the_scene(tmp_path: Path) -> None:
    path = tmp_path / "lamp.mat"
    path.write_text(LAMP, encoding="utf-8")
    source, problem = load(str(path))
    assert problem is None
    compiled = compile_source(source, CompileOptions(scenes=("Lamp",)))
    assert compiled.ok, compiled.diagnostics
    built = built_material(compiled.builds[0])
    values = sorted(built.scene_uniforms.values())
    assert values == [(0.25, 0.25, 0.25), (1.0, 2.0, -2.0)]
    assert all(name in built.fragment for name in built.scene_uniforms)


def test_preview_scene_mistakes_are_reported(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(folder / "x.png")
    assert main(["preview", str(folder / "basic.mat"), "-o", out, "--scene", "OneSon"]) == 1
    err = capsys.readouterr().err
    assert "E056" in err and "OneSun" in err  # unknown, with did-you-mean
    with pytest.raises(SystemExit) as exit_:
        main(["preview", str(folder / "basic.mat"), "-o", out, "--scene", "all"])
    assert exit_.value.code == 2
    assert "one scene" in capsys.readouterr().err
    build = folder / "build"
    assert main(["build", str(folder / "basic.mat"), "-o", str(build)]) == 0
    manifest = str(build / "Stone.json")
    assert main(["preview", manifest, "-o", out, "--scene", "OneSun"]) == 2
    assert "manifest" in capsys.readouterr().err


def test_a_built_variants_manifest_gives_its_camera_and_dynamic_fields(tmp_path: Path) -> None:
    """NAME.SCENE.json from matc build --scene: the preview reads the camera
    and each dynamic field's value from its `scene` entry."""
    lamp = tmp_path / "lamp.mat"
    lamp.write_text(LAMP + "scene Flat { camera = orthographic }\n", encoding="utf-8")
    out = tmp_path / "out"
    assert main(["build", str(lamp), "--scene", "Lamp", "--scene", "Flat", "-o", str(out)]) == 0
    lit = json.loads((out / "M.Lamp.json").read_text(encoding="utf-8"))
    assert manifest_scene_uniforms(lit["scene"]) == {
        "Light_a_position": (1.0, 2.0, -2.0),
        "SceneAmbient": (0.25, 0.25, 0.25),
    }
    flat = json.loads((out / "M.Flat.json").read_text(encoding="utf-8"))
    assert flat["scene"]["camera"] == "orthographic"
    assert manifest_scene_uniforms(flat["scene"]) == {}


def test_a_built_variant_previews_as_its_mat_file(folder: Path, tmp_path: Path) -> None:
    """matc preview NAME.SCENE.json draws what matc preview FILE.mat --scene
    SCENE draws: its shaders, its camera, its dynamic fields' values."""
    out = tmp_path / "out"
    assert main(["build", str(folder / "basic.mat"), "--scene", "Ortho", "-o", str(out)]) == 0
    image = tmp_path / "json.png"
    assert main(["preview", str(out / "Stone.Ortho.json"), "-o", str(image), "--size", "96"]) == 0
    with Image.open(image) as loaded:
        from_json = np.asarray(loaded.convert("RGB"), dtype=np.float64) / 255.0
    assert np.abs(from_json - preview(folder, "--scene", "Ortho")).max() <= 1.0 / 255.0
