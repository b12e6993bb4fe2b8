"""`matc view FILE.mat --export OUT.html`: the viewer as one self-contained page.

The page carries the script, the style, the compiled document, the five meshes
(and the user's, with --mesh FILE) and every texture as a data: URI, so it
works from disk, offline, and can be shared or embedded in docs. It has the
same controls as the live viewer (it is the same script), only nothing
reloads; the scene picker switches between documents built in each written
scene the file sees, all in the page.
"""

from __future__ import annotations

import base64
from typing import Any

from matc.driver import Compilation
from matc.preview.meshes import MESHES
from matc.syntax.source import Source
from matc.view.environment import environment_bytes
from matc.view.page import data_uri, inline_page
from matc.view.payload import (
    FILE_MESH,
    TARGET,
    MeshFile,
    ViewOptions,
    compile_for_view,
    mesh_buffer,
    view_document,
)
from matc.view.scenes import SCENE_MESH, against_mesh_file, build_in_scene, scene_mesh_buffer


def export_page(
    path: str,
    material: str | None,
    options: ViewOptions | None = None,
    scene: str | None = None,
    mesh_file: MeshFile | None = None,
) -> tuple[Source, Compilation, str | None]:
    """The page's HTML, or None when the file does not compile. `mesh_file`
    (--mesh FILE): its arrays go in the page, shown first, and the written
    scenes' builds are specialised to what it provides."""
    source, compilation = compile_for_view(path, material, options or ViewOptions())
    if mesh_file is not None:  # the default's shaders are drawn on it too
        compilation = against_mesh_file(compilation, mesh_file.attributes)
    if not compilation.ok:
        return source, compilation, None

    # No server to ask: every node preview's program goes in the page.
    def url(absolute: str, _: str) -> str:
        return data_uri(absolute)

    document = view_document(source, compilation, url, node_programs=True)
    on_file = None if mesh_file is None else mesh_file.attributes
    # A node preview is unlit, the same in every scene: the scenes' documents
    # leave its program out, and the page takes the default document's.
    built = {
        scene.name: build_in_scene(compilation, scene, TARGET, on_file)
        for scene in compilation.analysis.scenes
    }
    scenes = {name: view_document(source, b, url, scene=name) for name, b in built.items()}
    # each scene's environment whose builds bind one: the data, in the page
    environments = {
        scene.name: _base64(environment_bytes(scene))
        for scene in compilation.analysis.scenes
        if scene.environment is not None
        and any(b.shaders.interface.environment for b in built[scene.name].builds)
    }
    meshes = {name: _base64(mesh_buffer(name)) for name in MESHES}
    if mesh_file is not None:
        meshes[FILE_MESH] = _base64(mesh_file.buffer)
    else:  # each scene's own mesh file (`mesh = "model.glb"`), which --mesh replaces
        for written in compilation.analysis.scenes:
            data = scene_mesh_buffer(written) if built[written.name].ok else None
            if data is not None:
                meshes[SCENE_MESH + written.name] = _base64(data)
    boot: dict[str, Any] = {
        "transport": "embedded",
        "material": material,
        "scene": scene,  # the written scene the page shows first
        "document": document,
        "scene_documents": scenes,
        "environments": environments,
        "meshes": meshes,
    }
    if mesh_file is not None:
        boot.update(mesh=FILE_MESH, mesh_file=mesh_file.name)
    return source, compilation, inline_page(boot)


def _base64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")
