"""A scene's environment in `matc preview` (matc.preview.environment): the
cube map uploaded level by level from the data file's bytes (each level read
back by textureLod as the data holds it), EnvironmentMatrix for the orbit
camera (the reference's view_matrix), the manifest read back (the cube's
binding, the dynamic exposure, the stage), the background through the
material's stage, and the CLI's --exposure, --environment-rotation and
--no-environment-background.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES

from matc.cli import main
from matc.environment import blob, prefiltered
from matc.ir.scene import Environment as SceneEnvironment
from matc.ir.scene import Scene
from matc.ir.shading import OutputStage
from matc.preview import environment
from matc.preview.render import model_view, perspective
from matc.reference import colour
from matc.reference.image_light import as_uploaded, view_matrix
from matc.scene import Camera

STUDIO = SceneEnvironment("studio")
ROW = 256  # lookups per row of the read-back target


def _data() -> Any:
    return prefiltered(STUDIO, ".")


def _bound(stage: OutputStage | None = None, exposure: float = 0.0) -> environment.Environment:
    data = _data()
    return environment.Environment(
        blob.encode(data),
        blob.layout(data),
        matrix_uniform="EnvironmentMatrix",
        sampler="EnvironmentSpecular",
        unit=0,
        rotation=0.0,
        intensity=1.0,
        exposure=exposure,
        stage=stage or OutputStage(),
    )


READ_VERTEX = """#version 400
in vec3 Direction;
in float Lod;
uniform vec2 Size;
flat out vec3 Ray;
flat out float Level;
void main() {  // one point per lookup, at the centre of its own pixel, row by row
    Ray = Direction;
    Level = Lod;
    vec2 pixel = vec2(gl_VertexID % int(Size.x), gl_VertexID / int(Size.x)) + 0.5;
    gl_Position = vec4(pixel / Size * 2.0 - 1.0, 0.0, 1.0);
}
"""
READ_FRAGMENT = """#version 400
flat in vec3 Ray;
flat in float Level;
uniform samplerCube EnvironmentSpecular;
layout(location = 0) out vec4 FragColor;
void main() {
    FragColor = vec4(textureLod(EnvironmentSpecular, Ray, Level).rgb, 1.0);
}
"""


def _read_back(gl: Any, env: environment.Environment, directions: np.ndarray, lod: float) -> Any:
    """textureLod of the uploaded cube along each direction, at `lod`."""
    import moderngl

    program = gl.program(vertex_shader=READ_VERTEX, fragment_shader=READ_FRAGMENT)
    texture = environment.upload(gl, env)
    count = directions.shape[0]
    data = np.concatenate([directions, np.full((count, 1), lod)], axis=1).astype("f4")
    source = gl.buffer(data.tobytes())
    array = gl.vertex_array(program, [(source, "3f 1f", "Direction", "Lod")])
    width, height = ROW, -(-count // ROW)
    target = gl.framebuffer(color_attachments=[gl.texture((width, height), 4, dtype="f4")])
    try:
        program["EnvironmentSpecular"].value = env.unit
        program["Size"].value = (float(width), float(height))
        target.use()
        target.clear(-1.0, -1.0, -1.0, -1.0)
        array.render(moderngl.POINTS, vertices=count)
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4")
        return pixels.reshape(-1, 4)[:count, :3]
    finally:
        for thing in (array, source, target, texture, program):
            thing.release()


@pytest.mark.parametrize("level", [0, 1, 2, 4])
def test_each_level_of_the_data_file_is_uploaded(gl: Any, level: int) -> None:
    """At each texel centre of each face of each level, textureLod at that
    level reads the data file's texel (bilinear at a centre is the texel)."""
    from matc.environment.cube import texel_directions

    env = _bound()
    uploaded = as_uploaded(_data()).levels[level]
    size = uploaded.shape[1]
    directions = texel_directions(size).reshape(-1, 3)
    got = _read_back(gl, env, directions, float(level))
    want = uploaded.reshape(-1, 3)
    np.testing.assert_allclose(got, want, rtol=2e-3, atol=1e-6)


def test_the_matrix_is_the_reference_s_for_the_orbit_camera() -> None:
    camera = Camera(yaw=35.0, pitch=-20.0)
    scene = Scene("S", environment=SceneEnvironment("studio", (("rotation", _value(30.0)),)))
    want = view_matrix(scene, model_view(camera)[:3, :3])
    np.testing.assert_allclose(environment.matrix(camera, 30.0), want, atol=1e-15)
    # a rotation matrix: its transpose is its inverse
    turn = environment.matrix(camera, 30.0)
    np.testing.assert_allclose(turn @ turn.T, np.eye(3), atol=1e-12)


def _value(x: float) -> Any:
    from matc.ir.scene import SceneValue

    return SceneValue((x,))


def test_the_background_goes_through_the_stage_and_the_exposure(gl: Any) -> None:
    """A pixel straight ahead (-z) under the identity matrix is the cube's
    level 0 along -z, x intensity x 2^exposure, then the stage."""
    stage = OutputStage("aces", "srgb")
    env = _bound(stage, exposure=1.0)
    target = gl.framebuffer(color_attachments=[gl.texture((9, 9), 4, dtype="f4")])
    texture = environment.upload(gl, env)
    try:
        target.use()
        target.clear(0.0, 0.0, 0.0, 0.0)
        environment.draw_background(gl, env, np.eye(3), perspective(90.0, 1.0, 0.1, 100.0))
        pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype="f4")
    finally:
        texture.release()
        target.release()
    centre = pixels.reshape(9, 9, 4)[4, 4, :3]
    from matc.environment.cube import bilinear

    ahead = bilinear(np.asarray(as_uploaded(_data()).levels[0], float), np.array([[0, 0, -1.0]]))
    want = colour.output_stage(ahead * 2.0, "aces", "srgb")[0]
    np.testing.assert_allclose(centre, want, atol=2.0 / 255.0)


def test_exposure_and_rotation_without_an_environment_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x.png"
    pbr = str(EXAMPLES / "pbr.mat")
    assert main(["preview", pbr, "-o", str(out), "--exposure", "2", "--size", "16"]) == 2
    assert "--exposure sets a dynamic exposure" in capsys.readouterr().err
    args = ["preview", pbr, "-o", str(out), "--environment-rotation", "40", "--size", "16"]
    assert main(args) == 2
    assert "--environment-rotation turns a scene's environment" in capsys.readouterr().err
    assert not out.exists()


# ---- matc preview --scene with an environment ----


def _preview(tmp_path: Path, name: str, *args: str) -> np.ndarray:
    from PIL import Image

    out = tmp_path / f"{name}.png"
    assert main(["preview", *args, "-o", str(out)]) == 0
    return np.asarray(Image.open(out).convert("RGB"), dtype=np.float64) / 255.0


CHART_ARGS = (str(EXAMPLES / "pbr_chart.mat"), "--scene", "Studio", "--size", "48")


def test_the_studio_lights_the_chart_and_is_its_background(tmp_path: Path) -> None:
    lit = _preview(tmp_path, "lit", *CHART_ARGS)
    plain = _preview(tmp_path, "plain", *CHART_ARGS, "--no-environment-background")
    corner = (slice(0, 4), slice(0, 4))  # no sphere there
    background = np.array(_background())
    assert np.abs(plain[corner] - background).max() <= 1.0 / 255.0
    assert np.abs(lit[corner] - background).max() > 0.05  # the studio behind it
    centre = (24, 24)  # the sphere's middle: the same with or without the background
    np.testing.assert_allclose(lit[centre], plain[centre], atol=1.0 / 255.0)
    assert lit[centre].max() > 0.2  # lit by the environment alone (Studio has no light)


def _background() -> tuple[float, float, float]:
    from matc.scene import PREVIEW

    return PREVIEW.background


def test_exposure_and_rotation_change_the_picture(tmp_path: Path) -> None:
    base = _preview(tmp_path, "base", *CHART_ARGS)
    brighter = _preview(tmp_path, "bright", *CHART_ARGS, "--exposure", "1.5")
    assert brighter.mean() > base.mean() + 0.03
    turned = _preview(tmp_path, "turned", *CHART_ARGS, "--environment-rotation", "120")
    assert np.abs(turned - base).max() > 0.1
    same = _preview(tmp_path, "same", *CHART_ARGS, "--exposure", "0")
    np.testing.assert_array_equal(same, base)  # the value written: dynamic(0)


def test_a_built_variant_with_its_environment_file_previews_as_the_mat(tmp_path: Path) -> None:
    out = tmp_path / "out"
    chart = str(EXAMPLES / "pbr_chart.mat")
    assert main(["build", chart, "--scene", "Studio", "-o", str(out)]) == 0
    assert (out / "Studio.environment.bin").exists()
    from_mat = _preview(tmp_path, "mat", *CHART_ARGS)
    manifest = str(out / "PbrChart.Studio.json")
    built = _preview(tmp_path, "built", manifest, "--size", "48")
    np.testing.assert_allclose(built, from_mat, atol=1.0 / 255.0)


def test_the_chart_in_the_studio_golden(tmp_path: Path, update_golden: bool) -> None:
    """The classic chart lit by the studio (ACES, sRGB), its background the
    studio: tests/golden/images/PbrChart-chart-Studio.png."""
    from conftest import GOLDEN
    from PIL import Image
    from test_preview import _close_enough, _read

    out = tmp_path / "chart.png"
    chart = str(EXAMPLES / "pbr_chart.mat")
    args = ["preview", chart, "--scene", "Studio", "--sheet", "--size", "64", "-o", str(out)]
    assert main(args) == 0
    image = np.asarray(Image.open(out).convert("RGB"))
    golden = GOLDEN / "images" / "PbrChart-chart-Studio.png"
    if update_golden and (not golden.exists() or not _close_enough(image, _read(golden))[0]):
        Image.fromarray(image).save(golden)
    assert golden.exists(), f"no golden image {golden.name}: pytest --update-golden"
    ok, how = _close_enough(image, _read(golden))
    assert ok, f"{golden.name}: {how}"


def test_the_textured_example_under_the_sky_golden(tmp_path: Path, update_golden: bool) -> None:
    """examples/pbr_textured.mat (sRGB base colour, roughness and normal maps)
    in examples/scenes.mat's Sky (a .hdr environment, Neutral and sRGB) on the
    sphere: tests/golden/images/PbrTiles-Sky.png."""
    import shutil

    from conftest import EXAMPLE_SCENES, GOLDEN
    from PIL import Image
    from test_preview import _close_enough, _read

    for folder in ("textures", "environments"):
        shutil.copytree(EXAMPLES / folder, tmp_path / folder)
    shutil.copyfile(EXAMPLE_SCENES, tmp_path / "scenes.mat")
    text = (EXAMPLES / "pbr_textured.mat").read_text(encoding="utf-8")
    (tmp_path / "tiles.mat").write_text('import "scenes.mat"\n' + text, encoding="utf-8")
    out = tmp_path / "tiles.png"
    args = ["preview", str(tmp_path / "tiles.mat"), "--scene", "Sky", "--size", "128"]
    assert main([*args, "-o", str(out)]) == 0
    image = np.asarray(Image.open(out).convert("RGB"))
    golden = GOLDEN / "images" / "PbrTiles-Sky.png"
    if update_golden and (not golden.exists() or not _close_enough(image, _read(golden))[0]):
        Image.fromarray(image).save(golden)
    assert golden.exists(), f"no golden image {golden.name}: pytest --update-golden"
    ok, how = _close_enough(image, _read(golden))
    assert ok, f"{golden.name}: {how}"
