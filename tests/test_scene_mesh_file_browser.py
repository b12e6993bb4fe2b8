"""#15: the viewer page, in a real browser, draws a picked scene's own mesh
file (`mesh = "model.glb"`): the arrays served as mesh/file.bin?scene=S,
against `matc preview --scene S`'s moderngl image of the same file (the
tolerance of tests/test_viewer_browser.py); back in the default, the sphere."""

from __future__ import annotations

import base64
import os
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
            "scene:OnFile:two_parts.gltf",
            "sphere",
            "OnFile",
        )
        on_file = _capture(page)
        difference = np.abs(on_file - _preview(gl, tmp_path / "plain.mat", str(gltf)))
        assert difference.mean() <= MEAN_STEPS
        assert (difference.max(axis=2) > FAR_STEPS).mean() <= FAR_SHARE
        assert np.abs(on_file - sphere).mean() > 2
        # a save that names another file: that one is fetched and drawn
        shutil.copyfile(MESHES / "cube_no_normals.obj", tmp_path / "model" / "cube.obj")
        documents = page.evaluate("window.matcViewer.documents")
        text = MATERIAL.replace("two_parts.gltf", "cube.obj")
        (tmp_path / "plain.tmp").write_text(text)
        os.replace(tmp_path / "plain.tmp", tmp_path / "plain.mat")
        until(page, f"window.matcViewer.documents > {documents}", 20)
        page.evaluate("window.matcViewer.idle()")
        assert page.evaluate("window.matcViewer.state().drawnMesh") == "scene:OnFile:cube.obj"
        assert np.abs(_capture(page) - on_file).mean() > 2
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
        assert (state["drawnMesh"], state["lastError"]) == ("scene:OnFile:two_parts.gltf", None)
        assert np.abs(_capture(page) - sphere).mean() > 2
    finally:
        page.close()
    assert errors == []


STUB = """
window.posted = [];
const answers = %s;  // what the extension answers: matc.viewMesh, matc.viewDocument
window.acquireVsCodeApi = () => ({
  postMessage: (message) => {
    window.posted.push(message);
    const reply = (m) => setTimeout(() => window.postMessage(m, "*"));
    if (message.type === "ready") reply({ type: "document", document: answers.documents[""] });
    if (message.type === "scene") {
      reply({ type: "document", document: answers.documents[message.name || ""] });
    }
    if (message.type === "mesh") {
      const base64 = answers.meshes[message.name];
      reply({ type: "mesh", name: message.name, ...(base64 ? { base64 } : { error: "none" }) });
    }
  },
  getState: () => undefined,
  setState: () => undefined,
});
"""


def test_the_vscode_page_draws_a_scene_s_mesh_file_the_server_sends(
    chromium: Any, tmp_path: Path
) -> None:
    """viewer.js's VS Code transport under a stub extension that answers as
    lsp/matc_lsp/view.py does: picking OnFile asks matc.viewMesh for
    "scene:OnFile" and draws it."""
    import json

    from matc.preview.meshes import MESHES as BUILT_IN
    from matc.view.page import asset, linked_page
    from matc_lsp import view

    (tmp_path / "model").mkdir()
    shutil.copyfile(MESHES / "two_parts.gltf", tmp_path / "model" / "two_parts.gltf")
    path = str(tmp_path / "plain.mat")
    documents = {
        name: view.document_for_view(path, MATERIAL, None, name or None) for name in ("", "OnFile")
    }
    meshes = {name: view.mesh_base64(name) for name in BUILT_IN}
    name = "scene:OnFile:two_parts.gltf"  # the page's name for it
    meshes[name] = view.scene_mesh_for_view(path, MATERIAL, name)
    html = linked_page({"transport": "vscode", "material": None})
    origin = "http://webview.test"

    def answer(route: Any) -> None:
        name = route.request.url[len(origin) + 1 :].split("?")[0]
        if name in ("viewer.js", "viewer.css"):
            kind = "text/javascript" if name.endswith(".js") else "text/css"
            route.fulfill(body=asset(name), content_type=kind)
        else:
            route.fulfill(body=html, content_type="text/html")

    page = chromium.new_page()
    errors = page_errors(page)
    page.add_init_script(STUB % json.dumps({"documents": documents, "meshes": meshes}))
    page.route(origin + "/**", answer)
    try:
        page.goto(f"{origin}/index.html?size={SIZE}x{SIZE}&aa=0")
        until(page, "window.matcViewer && window.matcViewer.ready", 60)
        sphere = _capture(page)
        page.evaluate("window.matcViewer.setScene('OnFile')")
        page.evaluate("window.matcViewer.idle()")
        state = page.evaluate("window.matcViewer.state()")
        assert (state["drawnMesh"], state["lastError"]) == ("scene:OnFile:two_parts.gltf", None)
        asked = page.evaluate("window.posted.filter(m => m.type === 'mesh').map(m => m.name)")
        assert name in asked
        assert np.abs(_capture(page) - sphere).mean() > 2
    finally:
        page.close()
    assert errors == []
