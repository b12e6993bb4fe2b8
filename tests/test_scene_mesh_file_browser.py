"""#15: the viewer page, in a real browser, draws a picked scene's own mesh
file (`mesh = "model.glb"`): the arrays served as mesh/file.bin?scene=S,
against `matc preview --scene S`'s moderngl image of the same file (the
tolerance of tests/test_viewer_browser.py); back in the default, the sphere."""

from __future__ import annotations

import base64
import shutil
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from browser import page_errors, until

from matc.driver import CompileOptions, compile_source, load
from matc.preview.render import Renderer, View
from matc.preview.session import built_materials
from matc.view.server import LiveMaterial, ViewServer

MESHES = Path(__file__).resolve().parent / "meshes"
SIZE = 160
MEAN_STEPS, FAR_STEPS, FAR_SHARE = 1.0, 24, 0.02  # test_viewer_browser's TOLERANCE

MATERIAL = """\
material Plain {
    output {
        color = vec3(0.8, 0.4, 0.2)
        specular = vec3(0.5)
    }
}

scene OnFile {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
    mesh = "model/two_parts.gltf"
}
"""


def _capture(page: Any) -> np.ndarray:
    shot = page.evaluate("window.matcViewer.capture()")
    data = np.frombuffer(base64.b64decode(shot["rgba"]), dtype=np.uint8)
    return data.reshape(shot["height"], shot["width"], 4)[..., :3].astype(int)


def _preview(gl: Any, path: Path, mesh: str) -> np.ndarray:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions(scenes=("OnFile",)))
    assert compilation.ok
    rendered = Renderer(gl).render(
        built_materials(compilation)[0], replace(View(mesh=mesh), size=SIZE)
    )
    assert rendered.driver_log is None
    return np.asarray(np.clip(rendered.image, 0, 1) * 255 + 0.5, dtype=np.uint8)[..., :3].astype(
        int
    )


def test_a_picked_scene_draws_its_own_mesh_file(chromium: Any, gl: Any, tmp_path: Path) -> None:
    (tmp_path / "model").mkdir()
    gltf = tmp_path / "model" / "two_parts.gltf"
    shutil.copyfile(MESHES / "two_parts.gltf", gltf)
    (tmp_path / "plain.mat").write_text(MATERIAL)
    server = ViewServer(LiveMaterial(str(tmp_path / "plain.mat")), "127.0.0.1", 0).start()
    page = chromium.new_page()
    errors = page_errors(page)
    try:
        page.goto(f"{server.url}?size={SIZE}x{SIZE}&aa=0")
        until(page, "window.matcViewer && window.matcViewer.ready", 60)
        sphere = _capture(page)
        page.evaluate("window.matcViewer.setScene('OnFile')")
        page.evaluate("window.matcViewer.idle()")
        state = page.evaluate("window.matcViewer.state()")
        assert (state["drawnMesh"], state["mesh"], state["scene"]["name"]) == (
            "scene:OnFile",
            "sphere",
            "OnFile",
        )
        on_file = _capture(page)
        difference = np.abs(on_file - _preview(gl, tmp_path / "plain.mat", str(gltf)))
        assert difference.mean() <= MEAN_STEPS
        assert (difference.max(axis=2) > FAR_STEPS).mean() <= FAR_SHARE
        assert np.abs(on_file - sphere).mean() > 2
        page.evaluate("window.matcViewer.setScene(null)")
        page.evaluate("window.matcViewer.idle()")
        assert page.evaluate("window.matcViewer.state().drawnMesh") == "sphere"
    finally:
        page.close()
        server.stop()
    assert errors == []


def test_the_exported_page_draws_a_scene_s_mesh_file_from_itself(
    chromium: Any, tmp_path: Path
) -> None:
    """No server: the page's own boot.meshes["scene:OnFile"], the same image as served."""
    from matc.view.export import export_page

    (tmp_path / "model").mkdir()
    shutil.copyfile(MESHES / "two_parts.gltf", tmp_path / "model" / "two_parts.gltf")
    (tmp_path / "plain.mat").write_text(MATERIAL)
    _, _, html = export_page(str(tmp_path / "plain.mat"), None)
    assert html is not None
    (tmp_path / "out.html").write_text(html)
    page = chromium.new_page()
    errors = page_errors(page)
    try:
        page.goto(f"{(tmp_path / 'out.html').as_uri()}?size={SIZE}x{SIZE}&aa=0")
        until(page, "window.matcViewer && window.matcViewer.ready", 60)
        sphere = _capture(page)
        page.evaluate("window.matcViewer.setScene('OnFile')")
        page.evaluate("window.matcViewer.idle()")
        state = page.evaluate("window.matcViewer.state()")
        assert (state["drawnMesh"], state["lastError"]) == ("scene:OnFile", None)
        assert np.abs(_capture(page) - sphere).mean() > 2
    finally:
        page.close()
    assert errors == []
