"""The viewer page in a real browser: Debian's chromium, headless, WebGL2 on
SwiftShader, served by `matc view`'s server (and the exported page from disk).

Its frames are compared with the moderngl preview (Mesa llvmpipe) of the same
camera, light and params: two independent GL implementations drawing the same
meshes with the same shaders' two dialects. The tolerance (TOLERANCE below) is
in 8-bit steps; the pixels that differ most lie on silhouettes, where the two
rasterisers' coverage differs by a pixel, and on textures seen at an angle,
where their mipmap level selection differs.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from browser import page_errors, until

from matc.driver import CompileOptions, compile_source, focus_on, load
from matc.preview.render import BuiltMaterial, Camera, Light, Renderer, View
from matc.preview.session import built_materials
from matc.view.payload import MeshFile, read_mesh_file
from matc.view.server import LiveMaterial, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SIZE = 160
MESHES = ("sphere", "cube", "cylinder", "teapot", "plane")


@dataclass(frozen=True)
class Tolerance:
    mean: float  # mean |difference| over the image, 8-bit steps
    outliers: float  # fraction of pixels more than `far` steps off
    far: int = 24


TOLERANCE = Tolerance(mean=1.0, outliers=0.02)


# ---- fixtures ----


class Served:
    def __init__(self, path: Path, mesh_file: MeshFile | None = None) -> None:
        self.live = LiveMaterial(str(path), mesh_file=mesh_file)
        self.server = ViewServer(self.live, "127.0.0.1", 0).start()
        self.url = self.server.url

    def close(self) -> None:
        self.server.stop()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("viewer")
    shutil.copytree(EXAMPLES / "textures", folder / "textures")
    shutil.copytree(EXAMPLES / "environments", folder / "environments")  # scenes.mat's sky
    for path in EXAMPLES.glob("*.mat"):
        shutil.copyfile(path, folder / path.name)
    (folder / "extremes.mat").write_text(EXTREMES)
    return folder


@pytest.fixture(scope="module")
def servers(workspace: Path) -> Iterator[dict[str, Served]]:
    running: dict[str, Served] = {}

    class Lazy(dict[str, Served]):
        def __missing__(self, name: str) -> Served:
            running[name] = self[name] = Served(workspace / f"{name}.mat")
            return running[name]

    yield Lazy()
    for served in running.values():
        served.close()


@pytest.fixture(scope="module")
def renderer(gl: Any) -> Renderer:
    return Renderer(gl)


@contextmanager
def _viewer(context: Any, url: str, query: str = "") -> Iterator[Any]:
    """A viewer page, ready; closed after, and no page error or console error on the way."""
    page, errors = _open(context, url, query)
    try:
        yield page
    finally:
        page.close()
    assert errors == []


def _open(context: Any, url: str, query: str = "") -> tuple[Any, list[str]]:
    page = context.new_page()
    errors = page_errors(page)
    page.goto(f"{url}?size={SIZE}x{SIZE}&aa=0{query}")
    until(page, "window.matcViewer && window.matcViewer.ready", 60)
    return page, errors


def _capture(page: Any) -> np.ndarray:
    shot = page.evaluate("window.matcViewer.capture()")
    data = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
    return data.reshape(shot["height"], shot["width"], 4)


def _idle(page: Any) -> None:
    """Until a frame is drawn with nothing loading (mesh, program, textures)."""
    page.evaluate("window.matcViewer.idle()")


def _built(path: Path, material: str | None = None) -> BuiltMaterial:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions(material=material))
    assert compilation.ok
    return built_materials(compilation)[0]


def _reference(renderer: Renderer, material: BuiltMaterial, view: View) -> np.ndarray:
    rendered = renderer.render(material, replace(view, size=SIZE))
    assert rendered.driver_log is None
    return np.asarray(np.clip(rendered.image, 0, 1) * 255 + 0.5, dtype=np.uint8)


def _assert_close(webgl: np.ndarray, reference: np.ndarray, what: str) -> tuple[float, float]:
    assert webgl.shape == reference.shape, what
    difference = np.abs(webgl[..., :3].astype(int) - reference[..., :3].astype(int))
    mean = float(difference.mean())
    outliers = float((difference.max(axis=2) > TOLERANCE.far).mean())
    assert mean <= TOLERANCE.mean and outliers <= TOLERANCE.outliers, (
        f"{what}: mean {mean:.3f} steps, {outliers:.2%} pixels over {TOLERANCE.far} steps"
    )
    return mean, outliers


def _materials(path: Path) -> list[str]:
    source, _ = load(str(path))
    return [m.name for m in compile_source(source).analysis.checked]


CASES = [(p.stem, name) for p in sorted(EXAMPLES.glob("*.mat")) for name in _materials(p)]


# ---- the first frame agrees with the moderngl preview ----


@pytest.mark.parametrize(("stem", "material"), CASES, ids=[f"{s}-{m}" for s, m in CASES])
def test_first_frame_on_each_mesh_matches_the_preview(
    chromium: Any, servers: dict[str, Served], renderer: Renderer, stem: str, material: str
) -> None:
    served = servers[stem]
    with _viewer(chromium, served.url, f"&material={material}") as page:
        built = _built(EXAMPLES / f"{stem}.mat", material)
        for mesh in MESHES:
            page.click(f'button[data-mesh="{mesh}"]')
            _idle(page)
            assert page.evaluate("window.matcViewer.state().mesh") == mesh
            _assert_close(
                _capture(page),
                _reference(renderer, built, View(mesh=mesh)),
                f"{stem}/{material} on the {mesh}",
            )


def test_a_mesh_file_draws_what_the_preview_draws(
    chromium: Any, workspace: Path, renderer: Renderer
) -> None:
    """`matc view --mesh FILE` against `matc preview --mesh FILE`: the same
    arrays (read once, fitted, tangents generated) drawn by both; shown first,
    its button labelled with the file's name, beside the built-in meshes."""
    path = workspace / "two_parts.gltf"
    shutil.copyfile(Path(__file__).parent / "meshes" / "two_parts.gltf", path)
    mesh_file = read_mesh_file(str(path))
    assert isinstance(mesh_file, MeshFile)
    served = Served(workspace / "basic.mat", mesh_file)
    try:
        with _viewer(chromium, served.url) as page:
            assert page.evaluate("window.matcViewer.state().mesh") == "file"
            assert page.locator('button[data-mesh="file"]').inner_text() == "two_parts.gltf"
            built = _built(EXAMPLES / "basic.mat")
            on_file = _capture(page)
            _assert_close(on_file, _reference(renderer, built, View(mesh=str(path))), "the file")
            page.click('button[data-mesh="sphere"]')
            _idle(page)
            assert np.abs(_capture(page).astype(int) - on_file.astype(int)).mean() > 2
    finally:
        served.close()


EXTREMES = """// Stiff and extreme inputs, where GLSL alone is undefined or ill-conditioned.
material Extremes {
    uv = texcoord()
    negative = power(uv.x - 0.5, 2.5)       // pow of a negative base
    log_zero = log(uv.y - uv.y)             // log 0
    over_zero = (uv.x + 1) / (uv.y - uv.y)  // x / 0
    output {
        color = vec3(negative + 0.2, log_zero * -0.001, over_zero + 0.5)
        specular = 1
        shininess = 100000                  // a highlight about a pixel wide
        normal = vec3(0.5, 0.5, 0.5)        // a zero-length normal after * 2 - 1
    }
}
"""


@pytest.mark.parametrize("mesh", ["sphere", "teapot"])
def test_extreme_inputs_draw_what_the_preview_draws(
    chromium: Any, servers: dict[str, Served], renderer: Renderer, workspace: Path, mesh: str
) -> None:
    """SwiftShader and llvmpipe agree on the defined results of the guarded math,
    on a highlight of shininess 100,000 and at grazing angles (the silhouettes)."""
    with _viewer(chromium, servers["extremes"].url, f"&mesh={mesh}") as page:
        _assert_close(
            _capture(page),
            _reference(renderer, _built(workspace / "extremes.mat"), View(mesh=mesh)),
            f"extremes on the {mesh}",
        )


# ---- controls ----


def _drag(page: Any, dx: float, dy: float, button: str = "left") -> None:
    box = page.locator("#matc-canvas").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down(button=button)
    page.mouse.move(x + dx, y + dy, steps=5)
    page.mouse.up(button=button)


def test_dragging_turns_the_mesh_and_the_frame_follows(
    chromium: Any, servers: dict[str, Served], renderer: Renderer
) -> None:
    with _viewer(chromium, servers["masks"].url, "&mesh=teapot") as page:
        start = page.evaluate("window.matcViewer.state().camera")
        first = _capture(page)
        _drag(page, 40, 25)
        _idle(page)
        camera = page.evaluate("window.matcViewer.state().camera")
        assert camera["yaw"] > start["yaw"] and camera["pitch"] > start["pitch"]
        turned = _capture(page)
        assert np.abs(turned.astype(int) - first.astype(int)).mean() > 2
        view = View(mesh="teapot", camera=Camera(**camera))
        _assert_close(
            turned, _reference(renderer, _built(EXAMPLES / "masks.mat"), view), "after a drag"
        )

        _drag(page, 0, 40, button="right")
        _idle(page)
        dollied = page.evaluate("window.matcViewer.state().camera")
        assert dollied["distance"] != camera["distance"]
        assert (dollied["yaw"], dollied["pitch"]) == (camera["yaw"], camera["pitch"])

        page.mouse.wheel(0, 200)
        _idle(page)
        assert page.evaluate("window.matcViewer.state().camera")["fov"] != dollied["fov"]


def test_light_controls_change_the_light_as_the_preview_does(
    chromium: Any, servers: dict[str, Served], renderer: Renderer
) -> None:
    with _viewer(chromium, servers["materials"].url, "&material=Gold") as page:
        built = _built(EXAMPLES / "materials.mat", "Gold")
        page.locator("#light-diffuse").fill("0.5")
        page.locator("#light-ambient").fill("0.4")
        page.locator("#light-color").fill("#ff8000")
        _idle(page)
        until(page, "window.matcViewer.state().light.ambient === 0.4", 10)
        light = page.evaluate("window.matcViewer.state().light")
        assert light["diffuse"] == 0.5 and light["ambient"] == 0.4
        color = tuple(light["color"])
        assert np.allclose(color, (1.0, 128 / 255, 0.0), atol=1e-3)
        view = View(
            light=Light(tuple(light["direction"]), color, 0.5, 0.4)  # type: ignore[arg-type]
        )
        _assert_close(_capture(page), _reference(renderer, built, view), "light controls")


def test_param_controls_set_the_uniform_live(
    chromium: Any, servers: dict[str, Served], renderer: Renderer
) -> None:
    with _viewer(chromium, servers["masks"].url) as page:
        built = _built(EXAMPLES / "masks.mat")
        programs = page.evaluate("window.matcViewer.programs")
        page.locator('[data-param="tint"] input[type="color"]').fill("#00ff00")
        _idle(page)
        assert page.evaluate("window.matcViewer.programs") == programs  # no recompile
        tint = page.evaluate("window.matcViewer.state().params.tint")
        assert np.allclose(tint[:3], (0.0, 1.0, 0.0))
        manifest = json.loads(json.dumps(built.manifest))
        manifest["uniforms"][0]["default"] = tint
        _assert_close(
            _capture(page),
            _reference(renderer, replace(built, manifest=manifest), View()),
            "tint set to green",
        )


def test_preview_node_draws_one_bindings_value(
    chromium: Any, servers: dict[str, Served], renderer: Renderer
) -> None:
    from matc.driver import analyse, preview_shaders

    with _viewer(chromium, servers["masks"].url) as page:
        page.select_option("#preview-node", "red")
        _idle(page)
        assert page.evaluate("window.matcViewer.state().node") == "red"
        source, _ = load(str(EXAMPLES / "masks.mat"))
        typed = analyse(source).typed[0]
        assert typed is not None and focus_on(typed, "red") is not None
        shaders = preview_shaders(typed, "red", source)
        assert shaders is not None
        built = _built(EXAMPLES / "masks.mat")
        node = replace(built, vertex=shaders.vertex, fragment=shaders.fragment)
        manifest = dict(built.manifest)
        manifest["blend"] = {"mode": "opaque"}
        node = replace(node, manifest=manifest)
        _assert_close(_capture(page), _reference(renderer, node, View()), "preview of node 'red'")


CALLS = """node tint(c: vec3, k: float = 0.5) -> vec3 {
    scaled = c * k
    return scaled.bgr
}

material Calls {
    wood = texture("textures/wood.png").rgb
    output { color = tint(wood) + tint(#336699, 0.25) }
}
"""


def test_preview_node_draws_a_binding_inside_a_custom_node_at_one_call(
    chromium: Any, servers: dict[str, Served], renderer: Renderer, workspace: Path
) -> None:
    """`scaled` of tint's first call (wood * 0.5): listed by its label, drawn as
    the driver's preview of the address @0.scaled draws it."""
    from matc.driver import analyse, preview_shaders

    (workspace / "calls.mat").write_text(CALLS)
    with _viewer(chromium, servers["calls"].url) as page:
        labels = page.eval_on_selector_all("#preview-node option", "os => os.map(o => o.text)")
        assert "tint#1.scaled : vec3" in labels and "tint#2.scaled : vec3" in labels
        page.select_option("#preview-node", "@0.scaled")
        _idle(page)
        assert page.evaluate("window.matcViewer.state().node") == "@0.scaled"
        source, _ = load(str(workspace / "calls.mat"))
        typed = analyse(source).typed[0]
        assert typed is not None
        shaders = preview_shaders(typed, "@0.scaled", source)
        assert shaders is not None
        built = _built(workspace / "calls.mat")
        node = replace(built, vertex=shaders.vertex, fragment=shaders.fragment)
        node = replace(node, manifest={**built.manifest, "blend": {"mode": "opaque"}})
        _assert_close(_capture(page), _reference(renderer, node, View()), "tint#1.scaled")


# ---- live: a broken edit keeps the last image; the fix restores the view ----


def _save(path: Path, text: str) -> None:
    temporary = path.with_suffix(".tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


def test_a_broken_edit_shows_the_overlay_and_keeps_the_image(
    chromium: Any, workspace: Path, tmp_path: Path
) -> None:
    shutil.copytree(workspace / "textures", tmp_path / "textures")
    path = tmp_path / "masks.mat"
    text = (EXAMPLES / "masks.mat").read_text()
    path.write_text(text)
    served = Served(path)
    try:
        with _viewer(chromium, served.url) as page:
            good = _capture(page)
            assert not page.evaluate("window.matcViewer.state().overlay")
            documents = page.evaluate("window.matcViewer.documents")
            _save(path, text.replace("output {", "output { color = nope"))
            until(page, f"window.matcViewer.documents > {documents}", 10)
            until(page, "window.matcViewer.state().overlay", 10)
            overlay = page.locator("text=E012").first
            assert overlay.is_visible()
            assert "nope" in page.inner_text("body")
            # the error leads, before the warnings that come earlier in the file
            first = page.locator(".matc-diagnostics > *").first
            assert "error[E012]" in first.inner_text()
            assert np.array_equal(_capture(page), good)  # still the last good shader

            programs = page.evaluate("window.matcViewer.programs")
            _save(path, text.replace("vec4(1, 0, 0, 1)", "vec4(0, 0, 1, 1)"))
            until(page, f"window.matcViewer.programs > {programs}", 10)
            until(page, "!window.matcViewer.state().overlay", 10)
            time.sleep(0.1)
            fixed = _capture(page)
            assert np.abs(fixed.astype(int) - good.astype(int)).mean() > 0.5  # blue, not red
    finally:
        served.close()


# ---- the shader panel ----


def test_show_shader_opens_the_glsl_and_saves_it(chromium: Any, servers: dict[str, Served]) -> None:
    with _viewer(chromium, servers["masks"].url) as page:
        page.click("#show-shader")
        panel = page.locator("#shader-panel")
        assert panel.is_visible()
        document = json.loads(servers["masks"].live.snapshot.document)
        # The served document leaves the GLSL 4.00 twin out: the panel asked for it.
        glsl = json.loads(servers["masks"].live.snapshot.desktop_shaders("RedWood") or b"null")
        until(page, "document.querySelector('#shader-code').textContent.length > 0", 10)
        assert "blinn_phong" in panel.inner_text()
        assert page.inner_text("#shader-code").startswith("#version 400")
        with page.expect_download() as download_info:
            page.click("#save-shader")
        download = download_info.value
        saved = Path(download.path()).read_text()
        assert download.suggested_filename.startswith("RedWood.")
        assert saved in (glsl["fragment"], glsl["vertex"]) or saved in (
            document["materials"][0]["program"]["fragment"],
            document["materials"][0]["program"]["vertex"],
        )


# ---- the exported page ----


def test_the_exported_page_draws_what_the_server_draws(
    chromium: Any, servers: dict[str, Served], tmp_path: Path
) -> None:
    from matc.view.export import export_page

    _, _, html = export_page(str(EXAMPLES / "masks.mat"), None)
    assert html is not None
    out = tmp_path / "masks.html"
    out.write_text(html)
    with (
        _viewer(chromium, servers["masks"].url, "&mesh=teapot") as served_page,
        _viewer(chromium, out.as_uri(), "&mesh=teapot") as exported_page,
    ):
        assert np.array_equal(_capture(exported_page), _capture(served_page))


# ---- written scenes (issue 15): the picker, the gizmos, a dynamic light moved ----

SCENES = """\
material Clay {
    grey = vec3(0.8, 0.8, 0.8)
    output {
        color = grey
        specular = vec3(0.2)
        shininess = 16
    }
}

scene Lamp {
    dynamic light bulb: point { position = vec3(0, 0, -1.5), intensity = 2 }
    light fixed: spot {
        position = vec3(0, 1, -1), direction = vec3(0, -1, -1), cone = 30, intensity = 0.5
    }
}

scene Sun {
    light sun: directional { direction = vec3(0, 0, 1) }
}

scene Flat {
    light sun: directional { direction = vec3(0, 0, 1) }
    camera = orthographic
}

scene NoNormals {
    light sun: directional { direction = vec3(0, 0, 1) }
    mesh = attributes(texcoord)
}
"""


def _coverage(image: np.ndarray) -> int:
    """Pixels the mesh covers: any that is not the background's colour."""
    corner = image[0, 0].astype(int)
    return int((np.abs(image.astype(int) - corner).max(axis=2) > 8).sum())


def _halves(image: np.ndarray) -> tuple[float, float]:
    """Mean brightness of the left and right halves (RGB, 8-bit)."""
    half = image.shape[1] // 2
    rgb = image[:, :, :3].astype(float)
    return float(rgb[:, :half].mean()), float(rgb[:, half:].mean())


def test_a_picked_scene_draws_its_lights_and_a_dynamic_one_moves(
    chromium: Any, workspace: Path, renderer: Renderer
) -> None:
    (workspace / "scenes_lamp.mat").write_text(SCENES)
    served = Served(workspace / "scenes_lamp.mat")
    try:
        with _viewer(chromium, served.url) as page:
            options = page.locator("#scene-select option").all_inner_texts()
            assert options == ["default (one light)", "Lamp", "Sun", "Flat", "NoNormals"]
            assert page.evaluate("window.matcViewer.state().scene.name") is None
            default = _capture(page)

            page.select_option("#scene-select", "Lamp")
            _idle(page)
            scene = page.evaluate("window.matcViewer.state().scene")
            assert scene["name"] == "Lamp"
            lamp = _capture(page)
            assert np.abs(lamp.astype(int) - default.astype(int)).mean() > 2
            gizmos = {g["light"]: g for g in scene["gizmos"]}
            assert set(gizmos) == {"bulb", "fixed"}  # point and spot lights have a place
            assert gizmos["bulb"]["dynamic"] and not gizmos["fixed"]["dynamic"]
            assert gizmos["bulb"]["visible"] and gizmos["fixed"]["visible"]
            assert page.locator('.matc-gizmo-fixed[data-light="fixed"]').count() == 1

            # drag the dynamic light to the left: no rebuild, the left half lights up
            programs = page.evaluate("window.matcViewer.programs")
            left, right = _halves(lamp)
            box = page.locator('.matc-gizmo[data-light="bulb"]').bounding_box()
            x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            canvas = page.locator("#matc-canvas").bounding_box()
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x - canvas["width"] * 0.3, y, steps=5)
            page.mouse.up()
            _idle(page)
            moved = page.evaluate("window.matcViewer.state().scene")
            position = moved["values"]["bulb"]["position"]
            assert position[0] < -0.2 and position[2] == pytest.approx(-1.5)
            assert page.evaluate("window.matcViewer.programs") == programs
            dragged = _capture(page)
            new_left, new_right = _halves(dragged)
            assert new_left - new_right > left - right + 5
            assert moved["gizmos"][0]["x"] < gizmos["bulb"]["x"]  # the gizmo followed
            # the page sets the light's uniform as the preview does at that value
            built = _built_in_scene(workspace / "scenes_lamp.mat", "Lamp")
            assert "Light_bulb_position" in built.scene_uniforms
            uniforms = {**built.scene_uniforms, "Light_bulb_position": tuple(position)}
            preview = _reference(renderer, replace(built, scene_uniforms=uniforms), View())
            _assert_close(dragged, preview, "the dynamic light dragged")

            # its slider sets the same uniform; the fixed light has no control
            page.locator("#light-bulb-intensity").fill("0")
            _idle(page)
            assert page.evaluate("window.matcViewer.state().scene.values.bulb.intensity") == [0.0]
            dimmed = _capture(page)
            assert dimmed[:, :, :3].mean() < dragged[:, :, :3].mean() - 5
            assert page.locator('[id^="light-fixed-"]').count() == 0

            # another scene: a rebuild, and no gizmo for a directional light
            page.evaluate("window.matcViewer.setScene('Sun')")
            assert page.evaluate("window.matcViewer.state().scene.gizmos") == []
            sun = _capture(page)
            # an orthographic scene's camera: the same sphere, no perspective (a
            # smaller silhouette than the one seen from 3.5 units away)
            page.evaluate("window.matcViewer.setScene('Flat')")
            flat = _capture(page)
            assert 0 < _coverage(flat) < _coverage(sun)
            # ?scene=NAME: a page that starts in the scene
            with _viewer(chromium, served.url, "&scene=Lamp") as started:
                _idle(started)
                assert started.evaluate("window.matcViewer.state().scene.name") == "Lamp"
                assert started.locator("#scene-select").input_value() == "Lamp"

            # a scene the material cannot be drawn in: its diagnostic over the view
            page.evaluate("window.matcViewer.setScene('NoNormals')")
            assert page.evaluate("window.matcViewer.state().overlay")
            assert "E066" in page.locator("#matc-overlay").inner_text()
            back = page.evaluate("window.matcViewer.setScene(null)")
            assert back is None and page.evaluate("window.matcViewer.state().scene.name") is None
            assert not page.evaluate("window.matcViewer.state().overlay")
            assert np.abs(_capture(page).astype(int) - default.astype(int)).mean() < 0.5
    finally:
        served.close()


def test_the_exported_page_switches_scenes_from_its_own_documents(
    chromium: Any, workspace: Path, tmp_path: Path
) -> None:
    from matc.view.export import export_page

    (workspace / "scenes_lamp.mat").write_text(SCENES)
    _, _, html = export_page(str(workspace / "scenes_lamp.mat"), None)
    assert html is not None
    out = tmp_path / "scenes.html"
    out.write_text(html)
    with _viewer(chromium, out.as_uri()) as page:
        default = _capture(page)
        page.evaluate("window.matcViewer.setScene('Lamp')")
        scene = page.evaluate("window.matcViewer.state().scene")
        assert scene["name"] == "Lamp" and len(scene["gizmos"]) == 2
        assert np.abs(_capture(page).astype(int) - default.astype(int)).mean() > 2
        page.evaluate("window.matcViewer.setSceneLight('bulb', 'intensity', [0])")
        assert page.evaluate("window.matcViewer.state().scene.values.bulb.intensity") == [0.0]
        # a node preview in a scene: its program from the page's default document
        before = _capture(page)
        page.evaluate("window.matcViewer.setNode('grey')")
        state = page.evaluate("window.matcViewer.state()")
        assert state["node"] == "grey" and state["lastError"] is None
        assert np.abs(_capture(page).astype(int) - before.astype(int)).mean() > 2


def _built_in_scene(path: Path, scene: str) -> BuiltMaterial:
    """The first material as `matc build --scene SCENE` builds it, for the preview."""
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions(scenes=(scene,)))
    assert compilation.ok
    return built_materials(compilation)[0]


@pytest.mark.parametrize("example", ["basic", "pbr"])
def test_every_example_scene_draws_in_webgl(
    chromium: Any, workspace: Path, renderer: Renderer, example: str
) -> None:
    """Each of examples/scenes.mat's scenes compiles and links in WebGL2 (a
    normal map through the mesh's tangents and through screen derivatives, pbr
    under point and spot lights and in the environments of a .hdr file and the
    studio), draws other than the default scene, and draws what `matc preview
    --scene` draws (moderngl, Mesa)."""
    text = (EXAMPLES / f"{example}.mat").read_text()
    (workspace / f"scened_{example}.mat").write_text('import "scenes.mat"\n' + text)
    served = Served(workspace / f"scened_{example}.mat")
    try:
        with _viewer(chromium, served.url) as page:
            names = page.locator("#scene-select option").all_inner_texts()[1:]
            assert names == [
                "OneSun", "SunAmbient", "TwoLampsSpot", "Ortho", "NoTangents",
                "Sky", "StudioOpaque",  # image-based light (a file's, the studio): pbr's
            ]  # fmt: skip
            images = {None: _capture(page)}
            for name in names:
                page.evaluate(f"window.matcViewer.setScene({name!r})")
                state = page.evaluate("window.matcViewer.state()")
                assert state["scene"]["name"] == name
                assert not state["fallback"] and state["lastError"] is None, name
                images[name] = _capture(page)
                preview = _built_in_scene(workspace / f"scened_{example}.mat", name)
                _assert_close(images[name], _reference(renderer, preview, View()), name)
            assert images["OneSun"][:, :, :3].mean() > 5  # lit, not black
            for name in names:
                assert np.abs(images[name].astype(int) - images[None].astype(int)).mean() > 0.5
    finally:
        served.close()


TEXTURE_OPTIONS = """material Options {
    uv = texcoord() * 3 - 1
    wood = texture("textures/wood.png", uv, wrap: "mirror", filter: "nearest")
    edge = texture("textures/wood.png", uv, wrap: "clamp", space: "srgb")
    gone = texture("textures/gone.png", default: vec4(0.2, 0.6, 1, 1))
    output {
        color = lerp(wood.rgb, edge.rgb, 0.5) * gone.rgb
        specular = vec3(0.3)
    }
}
"""


def test_texture_options_bind_as_the_preview_binds_them(
    chromium: Any, workspace: Path, renderer: Renderer
) -> None:
    """T's texture options in the viewer: the wrap, filter and colour space
    (SRGB8_ALPHA8) of each sampler, and a missing file's default, as the
    manifest says and the preview binds them."""
    path = workspace / "options.mat"
    path.write_text(TEXTURE_OPTIONS)
    served = Served(path)
    try:
        with _viewer(chromium, served.url) as page:
            assert page.evaluate("window.matcViewer.state().lastError") is None
            _assert_close(_capture(page), _reference(renderer, _built(path), View()), "options")
    finally:
        served.close()


STUDIO = """import "std/scenes.mat"

material Copper {
    shading pbr
    output {
        base_color = vec3(0.95, 0.64, 0.54)
        metallic = 1
        roughness = 0.35
    }
}
"""


def test_a_scenes_environment_draws_what_the_preview_draws(
    chromium: Any, workspace: Path, renderer: Renderer
) -> None:
    """std's Studio (the built-in studio, ACES + sRGB, dynamic exposure): the
    viewer binds the cube map the build makes (its mips), sets
    EnvironmentMatrix from its orbit camera and draws the studio behind the
    mesh as `matc preview --scene Studio` does; the rotation and exposure
    controls are live (no new program) and agree with the preview at the same
    values; the background toggles off."""
    path = workspace / "studio.mat"
    path.write_text(STUDIO)
    served = Served(path)
    try:
        with _viewer(chromium, served.url, "&scene=Studio") as page:
            _idle(page)
            scene = page.evaluate("window.matcViewer.state().scene")
            assert scene["name"] == "Studio" and scene["environment"] and scene["background"]
            assert scene["settings"] == {"exposure": [0.0], "environment_intensity": [1.0],
                                         "environment_rotation": [0.0]}  # fmt: skip
            built = _built_in_scene(path, "Studio")
            assert built.environment is not None
            studio = _capture(page)
            _assert_close(studio, _reference(renderer, built, View()), "Copper in Studio")

            programs = page.evaluate("window.matcViewer.programs")
            page.evaluate("window.matcViewer.setSceneLight(null, 'environment_rotation', [120])")
            turned = _capture(page)
            assert np.abs(turned.astype(int) - studio.astype(int)).mean() > 1
            rotated = replace(built, environment=replace(built.environment, rotation=120.0))
            _assert_close(turned, _reference(renderer, rotated, View()), "turned 120 degrees")

            page.locator("#light--exposure").fill("1")
            _idle(page)
            assert page.evaluate("window.matcViewer.state().scene.settings.exposure") == [1.0]
            brighter = _capture(page)
            assert brighter[:, :, :3].mean() > turned[:, :, :3].mean() + 5
            exposed = replace(
                rotated,
                scene_uniforms={**rotated.scene_uniforms, "SceneExposure": (1.0,)},
                environment=replace(rotated.environment, exposure=1.0),
            )
            _assert_close(brighter, _reference(renderer, exposed, View()), "exposure +1")
            assert page.evaluate("window.matcViewer.programs") == programs  # all live

            page.evaluate("window.matcViewer.setBackground(false)")
            plain = _capture(page)
            view = View(environment_background=False)
            _assert_close(plain, _reference(renderer, exposed, view), "no background")
            assert page.locator("#environment-background").is_checked() is False
    finally:
        served.close()


EXTREME_STUDIO = """material Probe {
    shading pbr
    param rough: float = 0.5
    output {
        base_color = vec3(0.9, 0.9, 0.9)
        metallic = 1
        roughness = rough
    }
}

scene Bright {
    dynamic environment: studio { intensity = 1 }
    output = ldr(neutral, srgb)
}
"""


@pytest.mark.parametrize(("rough", "intensity"), [(0.0, 1.0), (1.0, 1.0), (0.5, 0.0), (0.0, 1e30)])
def test_stiff_environment_cases_draw_what_the_preview_draws(
    chromium: Any, workspace: Path, renderer: Renderer, rough: float, intensity: float
) -> None:
    """The cube's sharpest and roughest mips (roughness 0 and 1: lod 0 and the
    last), grazing angles at the silhouette, and a dynamic intensity of 0 and
    1e30 (finite through PBR Neutral and sRGB: white, never NaN), set live,
    against the preview at the same values."""
    path = workspace / "extreme_studio.mat"
    path.write_text(EXTREME_STUDIO)
    served = Served(path)
    try:
        with _viewer(chromium, served.url, "&scene=Bright") as page:
            _idle(page)
            page.evaluate(f"window.matcViewer.setParam('rough', [{rough}])")
            page.evaluate(
                f"window.matcViewer.setSceneLight(null, 'environment_intensity', [{intensity}])"
            )
            assert page.evaluate("window.matcViewer.state().lastError") is None
            built = _built_in_scene(path, "Bright")
            assert built.environment is not None
            manifest = json.loads(json.dumps(built.manifest))
            (param,) = manifest["uniforms"]
            param["default"] = [rough]
            preview = replace(
                built,
                manifest=manifest,
                scene_uniforms={**built.scene_uniforms, "EnvironmentIntensity": (intensity,)},
                environment=replace(built.environment, intensity=intensity),
            )
            image = _capture(page)
            _assert_close(image, _reference(renderer, preview, View()), f"{rough=} {intensity=}")
            if intensity > 1e29:
                assert image[..., :3].min() >= 250  # saturated to white everywhere
    finally:
        served.close()
