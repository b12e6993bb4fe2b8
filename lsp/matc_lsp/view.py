"""The 3D preview's data for an editor: `matc.viewDocument`, `matc.viewMesh`
and `matc.viewEnvironment`.

The document is matc.view.payload's (its docstring is the contract), compiled
for WebGL2 from the text the editor holds, saved or not; with {"scene": S},
the file's materials built in the written scene S it sees (the page's scene
picker, as `matc view`'s /document?scene=S: matc.view.scenes), or the
default's document for a name it does not see (the page goes back to it). Each sampler's `url`
is the texture's `file:` URI with `?v=` its stamp: the editor maps it to what its webview may load
(VS Code: `webview.asWebviewUri`). A mesh is payload.mesh_buffer's bytes in
base64, the form a JSON-RPC answer can carry.
"""

from __future__ import annotations

import base64
import os
from pathlib import Path
from typing import Any

from matc.driver import Analysis
from matc.preview.meshes import MESHES
from matc.syntax.source import Source
from matc.view.environment import ROUTE, SUFFIX, environment_bytes
from matc.view.payload import (
    TARGET,
    ViewOptions,
    compile_text_for_view,
    mesh_buffer,
    node_program,
    view_document,
)
from matc.view.scenes import SCENE_MESH, build_in_scene, find_scene, scene_mesh_buffer

# The editor has no --scene: its picker lists the standard scenes (std/scenes.mat:
# Default, Sun, ..., Studio, StudioSun) after the file's own, as `matc view --scene`'s does.
EDITOR_VIEW = ViewOptions(std_scenes=True)


def view_options(options: Any) -> str | None:
    """The material named by {"material": NAME}; anything else means every material."""
    if isinstance(options, dict) and isinstance(options.get("material"), str):
        return str(options["material"])
    return None


def view_scene(options: Any) -> str | None:
    """The written scene named by {"scene": NAME}; None (the default) otherwise."""
    if isinstance(options, dict) and isinstance(options.get("scene"), str):
        return str(options["scene"]) or None
    return None


def document_for_view(
    path: str, text: str, material: str | None = None, scene: str | None = None
) -> dict[str, Any]:
    """The viewer's document for `text` (which need not be what is on disk at `path`),
    without node programs: the page asks for the one it shows (node_for_view)."""
    source = Source(path, text)
    compilation = compile_text_for_view(source, material, EDITOR_VIEW)
    found = None if scene is None or not compilation.ok else find_scene(compilation, scene)
    if found is None:
        return view_document(source, compilation, texture_uri)
    built = build_in_scene(compilation, found, TARGET)
    return view_document(source, built, texture_uri, scene=found.name)


def node_for_view(analysis: Analysis, options: Any) -> dict[str, Any] | None:
    """`matc.viewNode`: the program of one binding's preview, given
    {"material": M, "name": N}, from the document's (cached) analysis; None when
    there is no such node."""
    if not isinstance(options, dict):
        return None
    material, name = options.get("material"), options.get("name")
    if not isinstance(material, str) or not isinstance(name, str):
        return None
    return node_program(analysis, material, name, texture_uri)


def texture_uri(absolute: str, written: str) -> str:
    """The file's URI with its stamp as the query: a changed texture gets a new
    URL, which the page (caching textures by URL) loads again."""
    try:
        info = os.stat(absolute)
        stamp = f"{info.st_mtime_ns}-{info.st_size}"
    except OSError:
        stamp = "0"
    return f"{Path(absolute).as_uri()}?v={stamp}"


def environment_for_view(path: str, text: str, url: Any) -> str | None:
    """`matc.viewEnvironment`: the data of the written scene's environment that
    a program of `text` names (`environment/SCENE.bin`, what the page asks
    for), in base64; None unless the text compiles, sees that scene and a
    material's build in it binds one (the URL names a scene, never a file)."""
    if not isinstance(url, str) or not url.startswith(ROUTE) or not url.endswith(SUFFIX):
        return None
    source = Source(path, text)
    compilation = compile_text_for_view(source, options=EDITOR_VIEW)
    scene = find_scene(compilation, url[len(ROUTE) : -len(SUFFIX)]) if compilation.ok else None
    if scene is None or scene.environment is None:
        return None
    built = build_in_scene(compilation, scene, TARGET)
    if not any(b.shaders.interface.environment for b in built.builds):
        return None
    return base64.b64encode(environment_bytes(scene)).decode("ascii")


def scene_mesh_for_view(path: str, text: str, name: Any) -> str | None:
    """`matc.viewMesh` of SCENE_MESH + S (+ ":FILE") with the document's URI: the arrays of
    the mesh file written scene S of the text as edited names (`mesh =
    "model.glb"`), in base64 (view.scenes.scene_mesh_buffer: read only after
    the project and readability checks); None unless the text compiles and
    sees S, and S names a readable file (the page draws the picked mesh then).
    Any other name is a preview mesh's (mesh_base64)."""
    if not isinstance(name, str) or not name.startswith(SCENE_MESH):
        return mesh_base64(name)
    compilation = compile_text_for_view(Source(path, text), options=EDITOR_VIEW)
    wanted = name[len(SCENE_MESH) :].split(":")[0]  # the page's SCENE_MESH + S + ":" + FILE
    scene = find_scene(compilation, wanted) if compilation.ok else None
    data = None if scene is None else scene_mesh_buffer(scene)
    return None if data is None else base64.b64encode(data).decode("ascii")


def mesh_base64(name: Any) -> str | None:
    """A preview mesh's buffer in base64; None for a name that is not a mesh."""
    if not isinstance(name, str) or name not in MESHES:
        return None
    return base64.b64encode(mesh_buffer(name)).decode("ascii")
