"""What the browser viewer draws: one .mat file compiled for WebGL2, as JSON.

The server (`matc view`), the exported page (`--export`) and the VS Code
webview all feed the same viewer script (assets/viewer.js) the same document,
built here; only the way it travels and the texture URLs differ.

    {
      "format": "matc-view", "version": 1,
      "file": "masks.mat",           # base name
      "ok": true,                     # false: diagnostics has an error, materials is []
      "diagnostics": [{"severity", "code", "message", "line", "column", "text"}],
      "materials": [{
        "name": "RedWood", "shading": "blinn_phong", "lit": true,
        "blend": {"mode": "opaque"|"masked"|"translucent", "cutoff": 0.5},
        "program": PROGRAM,           # the lit material (GLSL ES 3.00)
        "glsl": {"fragment", "vertex"},  # what `matc build` writes (GLSL 4.00), to show and
                                      # save; not in a served document: the page asks
                                      # (GET glsl?material=M) when its shader panel shows it
        "params": [{"name", "uniform", "type", "width", "default", "line",
                    "control": "color"|"slider"|"vector", "min", "max"}],
        "nodes": [{"name", "type", "line", "program": PROGRAM}],  # per-binding previews;
                                      # "program" only in exported pages: else the page
                                      # asks (GET node?material=M&name=N, or a
                                      # {type: "node"} message in VS Code). A binding
                                      # inside a custom node, at one call, is named
                                      # "@K.NAME" (driver.find_binding) and has
                                      # "label" and "call": {"index", "node", "binding"};
                                      # its line is the call's
      }],
      "meshes": ["sphere", "cube", "cylinder", "teapot", "plane"],
      "scene": {"camera": {"yaw", "pitch", "distance", "fov"},   # matc.scene.PREVIEW:
                "light": {"color", "diffuse", "ambient", "direction"},  # the page has
                "background": [r, g, b, a]},                            # no defaults
      "scenes": [...],                # the written scenes the file sees (view/scenes.py)
      "scene_name": NAME | null       # the one the programs were built in (null: none)
    }

    PROGRAM = {"vertex", "fragment",           # GLSL ES 3.00 source
               "attributes": [names],          # of VertexPosition/TexCoord/Normal/Tangent
               "uniforms": [{"name", "param", "type", "default"}],   # the manifest's params
               "engine_uniforms": [{"name", "type"}],  # the manifest's (the page sets them)
               "scene_uniforms": [{"name", "light", "field", "type", "default"}],  # a
                                               # written scene's dynamic fields ([] without)
               "samplers": [{"name", "unit", "path", "url",   # and the manifest's state:
                             "color_space", "wrap", "filter", "default"}],
               "blend": {...}, "raw_output": bool,
               "environment": {...}}           # only built in a scene with image-based
                                               # light (view/environment.py)

A node preview writes the binding's value unlit and unclamped (what a node
editor's per-node preview shows); the page clamps by drawing to an 8-bit canvas.
Defaults are lists of floats. Every uniform must be set by the page: GLSL ES
has no uniform initialisers.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from matc import __version__, ir
from matc.backends.glsl import GlslOptions, generate
from matc.backends.shader_interface import Sampler, UniformParam
from matc.diagnostics import Diagnostic, render_text
from matc.driver import (
    Analysis,
    Compilation,
    CompileOptions,
    Files,
    MaterialBuild,
    binding_address,
    compile_source,
    load,
    no_cyclic_gc,
    preview_build,
)
from matc.ir.scene import Mesh as SceneMesh
from matc.ir.texture import MANIFEST_SPACES
from matc.ir.types import type_name
from matc.preview.meshes import MESHES, Mesh, get_mesh
from matc.scene import PREVIEW, Scene
from matc.syntax.source import IMPORTED_BASE, Source, SourceMap
from matc.view.scenes import scene_list, scene_uniforms

if TYPE_CHECKING:
    from matc.preview.mesh_files import MeshProblem

FORMAT = "matc-view"
VERSION = 1
TARGET = "glsl300es"
# The page's name for the user's mesh (`matc view --mesh FILE`): served as
# mesh/file.bin, from the arrays the compiler read, never by the file's path.
FILE_MESH = "file"

# (absolute path of a texture, its path as the .mat file writes it) -> URL for the page
TextureUrl = Callable[[str, str], str]


@dataclass(frozen=True)
class ViewOptions:
    include: tuple[str, ...] = ()  # -I DIRs: where imports are looked for
    files: Files = Files()  # how imports are read (an editor: its cache and unsaved buffers)
    # The standard scenes in the picker too, as `matc build --scene` finds them
    # without an import: where `matc view --scene S` names a scene.
    std_scenes: bool = False


def compile_for_view(
    path: str, material: str | None = None, options: ViewOptions = ViewOptions()
) -> tuple[Source, Compilation]:
    """The file compiled for WebGL2 (and read from disk now)."""
    source, problem = load(path)
    compilation = compile_text_for_view(source, material, options)
    if problem is not None:  # unreadable: the read's diagnostic says all there is to say
        analysis = replace(compilation.analysis, checked=(), typed=(), diagnostics=(problem,))
        compilation = Compilation(analysis)
    return source, compilation


def compile_text_for_view(
    source: Source, material: str | None = None, options: ViewOptions = ViewOptions()
) -> Compilation:
    """A text compiled for WebGL2: an editor's unsaved buffer, say."""
    compile_options = CompileOptions(
        target=TARGET, material=material, include=options.include, std_scenes=options.std_scenes
    )
    return compile_source(source, compile_options, options.files)


def mesh_buffer(name: str) -> bytes:
    """A preview mesh as the page uploads it (pack_mesh)."""
    return pack_mesh(get_mesh(name))


@dataclass(frozen=True)
class MeshFile:
    """The user's mesh (`matc view --mesh FILE`), read once by preview.mesh_files."""

    name: str  # the file's base name: the page's label for it
    buffer: bytes  # pack_mesh of what was read (fitted, its frame completed)
    attributes: SceneMesh  # what it provides: a written scene's builds are specialised to it


def read_mesh_file(path: str) -> MeshFile | MeshProblem:
    """The file as the page draws it, or its problem (E060-E064)."""
    from matc.preview.mesh_files import MeshProblem, read_mesh  # only for a mesh file

    mesh = read_mesh(path)
    if isinstance(mesh, MeshProblem):
        return mesh
    return MeshFile(os.path.basename(path), pack_mesh(mesh), SceneMesh(mesh.attributes, path))


def pack_mesh(mesh: Mesh) -> bytes:
    """A mesh as the page uploads it, little-endian: uint32 vertex count N,
    uint32 triangle count M, then float32 positions (N*3), normals (N*3),
    texcoords (N*2), tangents (N*4) and uint32 indices (M*3). The same arrays
    the moderngl preview draws, so both draw the same triangles (a mesh file's
    too: preview.mesh_files read it, fitted and its frame completed)."""
    head = np.array([len(mesh.positions), len(mesh.indices)], dtype="<u4")
    parts = [head] + [
        np.ascontiguousarray(a, dtype="<f4")
        for a in (mesh.positions, mesh.normals, mesh.texcoords, mesh.tangents)
    ]
    parts.append(np.ascontiguousarray(mesh.indices, dtype="<u4"))
    return b"".join(part.tobytes() for part in parts)


def view_document(
    source: Source,
    compilation: Compilation,
    texture_url: TextureUrl,
    node_programs: bool = False,
    *,
    desktop_glsl: bool = True,
    scene: str | None = None,
) -> dict[str, Any]:
    """The JSON document the viewer draws (see the module docstring). Node
    programs are left out unless asked for: a material of 1,000 bindings would
    compile 1,000 more programs (seconds, megabytes) on every save, and the
    page asks for the one the user picks (node_program). So is, with
    `desktop_glsl=False`, the GLSL 4.00 twin, which only the shader panel
    shows (desktop_shaders): the server leaves it to the page to ask for, a
    second code generation on every save (54 ms of 10,000 nodes' 560).
    `scene`: the written scene the compilation's builds were made in (None: the default)."""
    # The compiled heap is large and almost cycle-free: the collector walking
    # it doubled this document's time at 10,000 nodes (151 ms against 79).
    with no_cyclic_gc():
        document = _document(source, compilation, texture_url, node_programs, desktop_glsl)
    document["scenes"] = scene_list(compilation.analysis.scenes)
    document["scene_name"] = scene
    return document


def _document(
    source: Source,
    compilation: Compilation,
    texture_url: TextureUrl,
    node_programs: bool,
    desktop_glsl: bool,
) -> dict[str, Any]:
    sources = compilation.analysis.sources
    diagnostics = [
        {
            "severity": d.severity.value,
            "code": d.code,
            "message": d.message,
            "line": source.line_col(_in_this_file(d))[0],
            "column": source.line_col(_in_this_file(d))[1],
            "text": render_text(sources, d),
        }
        for d in compilation.diagnostics
    ]
    materials = []
    if compilation.ok:
        typed_by_name = {t.ir.name: t for t in compilation.analysis.typed if t is not None}
        for build in compilation.builds:
            typed = typed_by_name.get(build.material.ir.name, build.material)
            materials.append(
                _material(sources, build, typed, texture_url, node_programs, desktop_glsl)
            )
    return {
        "format": FORMAT,
        "version": VERSION,
        "generator": f"matc {__version__}",
        "file": os.path.basename(source.path),
        "ok": compilation.ok,
        "diagnostics": diagnostics,
        "materials": materials,
        "meshes": list(MESHES),
        "scene": scene_document(PREVIEW),
    }


def _in_this_file(diagnostic: Diagnostic) -> int:
    """Where in the viewed file a diagnostic is: its own place, or for one in
    an imported file the import that brought it in (the page reveals lines of
    this file only); the start of the file when no note says."""
    spans = [diagnostic.span, *(r.span for r in diagnostic.related)]
    return next((s.start for s in spans if s.start < IMPORTED_BASE), 0)


def scene_document(scene: Scene) -> dict[str, Any]:
    """The scene the page starts from and resets to, in the page's own terms
    (its light holds the ambient; colours are RGBA)."""
    light = scene.light
    return {
        "camera": asdict(scene.camera),
        "light": {
            "color": list(light.color),
            "diffuse": light.diffuse,
            "ambient": scene.ambient.intensity,
            "direction": list(light.direction),
        },
        "background": [*scene.background, 1.0],
    }


def referenced_textures(compilation: Compilation) -> list[str]:
    """Absolute paths of every image the file's materials name, compiled or not:
    a page waiting on a missing texture must hear when it appears."""
    paths = {
        os.path.abspath(os.path.join(m.source_dir or "", node.attr))
        for m in compilation.analysis.checked
        for node in m.nodes
        if node.op == ir.TEXTURE and isinstance(node.attr, str)
    }
    return sorted(paths)


def node_program(
    analysis: Analysis, material: str, binding: str, texture_url: TextureUrl
) -> dict[str, Any] | None:
    """The program that draws one binding's value (a node preview); None when
    the material or the binding is not there (or does not compile). It needs
    only the analysis (checked, not optimised), so a caller's cached one serves."""
    if analysis.has_errors:
        return None
    typed = next((t for t in analysis.typed if t and t.ir.name == material), None)
    if typed is None or _previewable(typed).get(binding) is None:
        return None
    build = preview_build(typed, binding, analysis.sources, TARGET)
    assert build is not None  # the binding exists
    return _program(build, texture_url, raw_output=True)


def _previewable(typed: ir.TypedMaterial) -> dict[str, tuple[int, ir.Binding]]:
    """The bindings a node preview can draw, by address (driver.find_binding),
    each with its call (-1: the material's own): every one with a value type,
    the material's own first, then each custom node call's body bindings."""
    found = {b.name: (-1, b) for b in typed.ir.bindings}
    for index, call in enumerate(typed.ir.calls):
        found.update((binding_address(index, b.name), (index, b)) for b in call.bindings)
    return {k: v for k, v in found.items() if typed.ir.nodes[v[1].node].width in (1, 2, 3, 4)}


def _outermost(material: ir.Material, call: int) -> ir.CallSite:
    """The call in the material's own text that a (nested) call is inside."""
    site = material.calls[call]
    while site.parent >= 0:
        site = material.calls[site.parent]
    return site


def _node_entry(
    source: Source, typed: ir.TypedMaterial, address: str, call: int, binding: ir.Binding
) -> dict[str, Any]:
    """A node preview the page lists: a call's binding is shown, and revealed,
    at the line of the call in this file (its body may be in another)."""
    entry: dict[str, Any] = {
        "name": address,
        "type": type_name(typed.ir.nodes[binding.node].width),
        "line": source.line_col(binding.span.start)[0],
    }
    if call >= 0:
        site = typed.ir.calls[call]
        entry["line"] = source.line_col(_outermost(typed.ir, call).span.start)[0]
        entry["call"] = {"index": call, "node": site.node, "binding": binding.name}
        # Numbered among the calls of the same node (from 1), for people; the
        # address keeps the index into all calls (nested ones too).
        ordinal = 1 + sum(c.node == site.node for c in typed.ir.calls[:call])
        entry["label"] = f"{site.node}#{ordinal}.{binding.name}"
    return entry


def _material(
    sources: SourceMap,
    build: MaterialBuild,
    typed: ir.TypedMaterial,
    texture_url: TextureUrl,
    node_programs: bool,
    desktop_glsl: bool,
) -> dict[str, Any]:
    m = build.material.ir
    blend = {"mode": m.blend, **({"cutoff": float(m.cutoff or 0.0)} if m.blend == "masked" else {})}
    nodes = []
    for address, (call, binding) in _previewable(typed).items():
        entry = _node_entry(sources.main, typed, address, call, binding)
        if node_programs:
            focused = preview_build(typed, address, sources, TARGET)
            assert focused is not None
            entry["program"] = _program(focused, texture_url, raw_output=True)
        nodes.append(entry)
    return {
        "name": m.name,
        "shading": m.shading,
        "lit": build.shaders.interface.lit,
        "blend": blend,
        "program": _program(build, texture_url, raw_output=False, blend=blend),
        **({"glsl": _desktop(build, sources)} if desktop_glsl else {}),
        "params": [_param(p) for p in build.shaders.interface.params],
        "nodes": nodes,
    }


def desktop_shaders(compilation: Compilation, material: str) -> dict[str, str] | None:
    """One material's GLSL 4.00 twin, {"fragment", "vertex"}: what `matc build`
    writes, for the shader panel; None when the compile has no such material."""
    build = next((b for b in compilation.builds if b.material.ir.name == material), None)
    if build is None:
        return None
    with no_cyclic_gc():
        return _desktop(build, compilation.analysis.sources)


def _desktop(build: MaterialBuild, sources: SourceMap) -> dict[str, str]:
    # the build's scene plan too: a scene's twin is lit by the scene's lights
    options = GlslOptions(scene=build.shaders.interface.scene)
    desktop = generate(build.material, sources, __version__, options)
    return {"fragment": desktop.fragment, "vertex": desktop.vertex}


def _program(
    build: MaterialBuild,
    texture_url: TextureUrl,
    raw_output: bool,
    blend: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """What the page needs to draw one build: its uniforms are the manifest's
    (the page sets the engine's from its own camera and light)."""
    shaders, manifest = build.shaders, build.manifest
    return {
        "vertex": shaders.vertex,
        "fragment": shaders.fragment,
        "attributes": [name for name, _ in shaders.interface.attributes],
        "uniforms": manifest.uniforms,
        "engine_uniforms": [
            {"name": u["name"], "type": u["type"]} for u in manifest.engine_uniforms
        ],
        "scene_uniforms": scene_uniforms(build),
        "samplers": [
            {
                "name": s.name,
                "unit": s.unit,
                "path": s.path,
                "url": texture_url(os.path.abspath(disk), s.path),
                **_sampler_state(s, disk),
            }
            for s, disk in zip(shaders.interface.samplers, build.textures, strict=True)
        ],
        "blend": blend or {"mode": "opaque"},
        "raw_output": raw_output,
        **_environment(build),
    }


def _environment(build: MaterialBuild) -> dict[str, Any]:
    """A written scene's image-based light, where the shaders have one (view/environment.py)."""
    if build.scene is None or build.shaders.interface.environment is None:
        return {}
    from matc.view.environment import program_environment, url

    return {"environment": program_environment(build, url(build.scene))}


def _sampler_state(sampler: Sampler, disk: str) -> dict[str, Any]:
    """What the page binds the texture with, as the manifest's sampler entry
    says (T's options): its format's colour space ("srgb": the GPU decodes
    before filtering; "as stored"), wrap, filter, and where the file is
    missing now, the 1x1 value its `default:` draws (None: the file is there,
    or there is no default), which the page binds without asking for the file
    (a new document comes when it appears)."""
    default = sampler.options.default if not os.path.exists(disk) else None
    return {
        "color_space": MANIFEST_SPACES[sampler.space],
        "wrap": sampler.options.wrap,
        "filter": sampler.options.filter,
        "default": None if default is None else [float(v) for v in default],
    }


def _param(param: UniformParam) -> dict[str, Any]:
    """A control for the page: a colour picker for colours in [0, 1], else sliders."""
    default = [float(v) for v in param.default]
    in_unit = all(0.0 <= v <= 1.0 for v in default)
    if param.width in (3, 4) and in_unit:
        control, low, high = "color", 0.0, 1.0
    else:
        span = max([1.0, *(abs(v) * 2.0 for v in default)])
        low = 0.0 if all(v >= 0.0 for v in default) else -span
        control, high = ("slider" if param.width == 1 else "vector"), span
    return {
        "name": param.param,
        "uniform": param.name,
        "type": type_name(param.width),
        "width": param.width,
        "default": default,
        "line": param.line,
        "control": control,
        "min": low,
        "max": high,
    }
