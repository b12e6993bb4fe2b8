"""The pipeline, stage by stage: the one API that the CLI, the language server,
the benchmarks and the tests call.

    load -> parse -> resolve -> check -> passes -> a backend's shaders + manifest
"""

from __future__ import annotations

import gc
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from matc import __version__, ir
from matc.backends import DEFAULT_TARGET
from matc.check import CheckOptions, check
from matc.diagnostics import Diagnostic, sort_diagnostics
from matc.imports import FileCache, ImportOptions, Program, Reader, load_program, search_path
from matc.resolve import resolve
from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.source import Source, SourceMap, Span

if TYPE_CHECKING:  # imported where a build is made: analysis (matc check, editors) needs neither
    from matc.backends.glsl import Shaders
    from matc.backends.manifest import Manifest
    from matc.environment import Prefiltered
    from matc.ir.scene import Mesh, Scene  # (cold start)
    from matc.specialise import ScenePlan
    from matc.variants import Variant  # (cold start)


@dataclass(frozen=True)
class CompileOptions:
    optimise: bool = True  # False: -O0
    check_files: bool = True
    material: str | None = None  # only this material
    target: str = DEFAULT_TARGET  # a GLSL dialect: a key of matc.backends.glsl.TARGETS
    include: tuple[str, ...] = ()  # -I DIRs: where imports are looked for (then MATC_PATH)
    # --scene NAME...: build each material for each of these scenes (matc.variants;
    # "all": every scene of the program) instead of the seed's scene
    scenes: tuple[str, ...] = ()
    # matc preview --scene S --mesh FILE: the mesh each scene is specialised to
    # (the file's attributes in place of the scene's own)
    mesh: Mesh | None = None
    # the standard scenes seen without an import, building none (matc view --scene S)
    std_scenes: bool = False


@dataclass(frozen=True)
class Analysis:
    """Parse, resolve and check of one source: what editors need."""

    source: Source
    tree: ast.File
    checked: tuple[ir.Material, ...]  # with widths, errors marked
    typed: tuple[ir.TypedMaterial | None, ...]
    diagnostics: tuple[Diagnostic, ...]
    program: Program | None = None  # the file and what it imports
    scenes: tuple[Scene, ...] = ()  # the scenes it sees: its own, then its imports'
    variants: tuple[Variant, ...] = ()  # with --scene: each material in each scene named

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.diagnostics)

    @property
    def sources(self) -> SourceMap:
        """Where any span of the program is: this file or an imported one."""
        return self.program.sources if self.program is not None else SourceMap(self.source)


@dataclass(frozen=True)
class MaterialBuild:
    material: ir.TypedMaterial  # after the passes
    shaders: Shaders
    textures: tuple[str, ...]  # paths of the images it reads, as the filesystem sees them
    manifest: Manifest  # NAME.json, written from the same plan as the shaders
    scene: str | None = None  # the written scene it was built for (--scene), if any

    @property
    def stem(self) -> str:
        """What its files are named: NAME, or NAME.SCENE for a scene's variant."""
        name = self.material.ir.name
        if self.scene is None:
            return name
        from matc.ir.scene import variant_name  # (cold start: loaded for a scene)

        return variant_name(name, self.scene)


@dataclass(frozen=True)
class Compilation:
    analysis: Analysis
    builds: tuple[MaterialBuild, ...] = field(default_factory=tuple)
    # With --scene: the data of each written scene's environment that a
    # variant's shaders read (matc.variants.environment_data), by scene name:
    # `matc build` writes it beside them (SCENE.environment.bin).
    environments: tuple[tuple[str, Prefiltered], ...] = ()

    @property
    def diagnostics(self) -> tuple[Diagnostic, ...]:
        return self.analysis.diagnostics

    @property
    def ok(self) -> bool:
        return not self.analysis.has_errors


def load(path: str) -> tuple[Source, Diagnostic | None]:
    """Read a file as UTF-8; a problem is a diagnostic, not an exception."""
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as error:
        return Source(path, ""), Diagnostic(
            "E004", Span(0, 0), f"cannot read file: {error.strerror}"
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        good = data[: error.start].decode("utf-8")
        text = good + data[error.start :].decode("utf-8", errors="replace")
        return Source(path, text), Diagnostic(
            "E004",
            Span(len(good), len(good) + 1),
            f"the file is not UTF-8 (byte 0x{data[error.start]:02x} at byte offset {error.start})",
        )
    return Source(path, text), None


@contextmanager
def no_cyclic_gc() -> Iterator[None]:
    """A compile builds ~15 tracked objects per node and leaves almost no cycles:
    the cyclic collector would walk the growing heap again and again (41% of a
    100,000-node compile), so it is paused while the stages run."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


@dataclass(frozen=True)
class Files:
    """How imports are read: a cache of parsed files that an editor keeps
    between analyses, and a reader (an editor's unsaved buffers first)."""

    cache: FileCache | None = None
    read: Reader | None = None


def analyse(
    source: Source, options: CompileOptions = CompileOptions(), files: Files = Files()
) -> Analysis:
    with no_cyclic_gc():
        return _analyse(source, options, files)


def _std_scenes() -> str:
    """std/scenes.mat's import path (matc.ir.scene loads where a scene is named: cold start)."""
    from matc.ir.scene import STD_SCENES

    return STD_SCENES


def _analyse(source: Source, options: CompileOptions, files: Files = Files()) -> Analysis:
    parsed = parse(source)
    directory = os.path.dirname(source.path) if source.path else None
    broken = frozenset(parsed.broken_names)
    # A build that names a scene finds the standard ones without an import.
    implicit = (_std_scenes(),) if options.scenes or options.std_scenes else ()
    imports = ImportOptions(search_path(options.include), files.read, implicit)
    program = load_program(parsed.tree, source, broken, imports, files.cache)
    resolved = resolve(parsed.tree, directory, broken, program)
    diagnostics = list(parsed.diagnostics) + list(program.diagnostics)
    diagnostics += resolved.diagnostics
    materials = resolved.materials
    if options.material is not None:  # a name no input defines is the CLI's E029
        materials = tuple(m for m in materials if m.name == options.material)
    elif not (resolved.materials or parsed.tree.nodes or parsed.tree.scenes or parsed.diagnostics):
        diagnostics.append(
            Diagnostic(
                "E005",
                Span(0, len(source.text)),
                "the file defines no material",
                notes=("write: material Name { output { color = ... } }",),
            )
        )
    results = [check(m, CheckOptions(check_files=options.check_files)) for m in materials]
    for result in results:
        diagnostics.extend(result.diagnostics)
    body_options = CheckOptions(check_files=options.check_files, warn_unused=False)
    for body in resolved.bodies:
        diagnostics.extend(check(body, body_options).diagnostics)
    variants: tuple[Variant, ...] = ()
    if options.scenes:
        from matc.variants import specialise_all, wanted_scenes, with_mesh_files  # (cold start)

        scenes, problems = wanted_scenes(options.scenes, resolved.scenes, program)
        scenes, unreadable = with_mesh_files(scenes, (directory or ".",))
        if options.mesh is not None:  # the preview's --mesh FILE replaces the scene's mesh
            scenes = tuple(replace(scene, mesh=options.mesh) for scene in scenes)
        diagnostics += problems + unreadable
        if not any(d.is_error for d in diagnostics):  # a broken scene or material: no variant
            variants = specialise_all([r.typed for r in results], scenes)
            diagnostics += [d for v in variants for d in v.specialised.diagnostics]
    unique = program.with_import_notes(dict.fromkeys(diagnostics))
    return Analysis(
        source,
        parsed.tree,
        tuple(r.material for r in results),
        tuple(r.typed for r in results),
        tuple(sort_diagnostics(unique)),
        program,
        resolved.scenes,
        variants,
    )


def compile_source(
    source: Source, options: CompileOptions = CompileOptions(), files: Files = Files()
) -> Compilation:
    with no_cyclic_gc():
        return _compile(source, options, files)


def _compile(source: Source, options: CompileOptions, files: Files) -> Compilation:
    analysis = _analyse(source, options, files)
    if analysis.has_errors:
        return Compilation(analysis)
    from matc.passes import PassOptions, optimise

    passes = PassOptions(optimise=options.optimise)
    builds = []
    if options.scenes:  # a variant per material and scene named, and nothing else
        from matc.variants import environment_data  # (cold start)

        environments, unusable = environment_data(analysis.variants)
        if unusable:  # a file that cannot be read or used (E073-E075): nothing is built
            found = sort_diagnostics([*analysis.diagnostics, *unusable])
            return Compilation(replace(analysis, diagnostics=tuple(found)))
        for variant in analysis.variants:
            lean = optimise(variant.specialised.material, passes)
            plan = variant.specialised.plan
            build = _build(lean, analysis.sources, options.target, plan=plan)
            builds.append(replace(build, scene=variant.scene))
        return Compilation(analysis, tuple(builds), environments)
    for typed in analysis.typed:
        assert typed is not None
        lean = optimise(typed, passes)
        builds.append(_build(lean, analysis.sources, options.target))
    return Compilation(analysis, tuple(builds))


def _build(
    lean: ir.TypedMaterial,
    sources: Source | SourceMap,
    target_name: str,
    raw_output: bool = False,
    plan: ScenePlan | None = None,
) -> MaterialBuild:
    """The shaders and the manifest of a material after its passes (the
    program's files: line comments inside an imported node name its file),
    specialised to a written scene's `plan` (None: the seed's scene, as
    without `--scene`). The one-file targets (wgsl, hlsl) are written from the
    manifest, whose interface carries the plan."""
    # The backend is imported here, on the first build (a cold `matc check`
    # never loads it: a sixth of its start).
    from matc.backends.glsl import GlslOptions, generate
    from matc.backends.glsl.manifest import GlslManifestTarget
    from matc.backends.manifest import Manifest

    options = GlslOptions(raw_output=raw_output, target=target_name, scene=plan)
    shaders = generate(lean, sources, __version__, options)
    source = sources.main if isinstance(sources, SourceMap) else sources
    base = lean.ir.source_dir or ""
    textures = tuple(os.path.join(base, s.path) for s in shaders.interface.samplers)
    target = GlslManifestTarget(options.target)
    manifest = Manifest(lean, shaders.interface, source.path, __version__, target)
    return MaterialBuild(lean, shaders, textures, manifest)


def binding_address(call: int, name: str) -> str:
    """How a preview names a binding inside a custom node at one call site:
    `@K.NAME`, K its index in Material.calls (no binding name starts with @)."""
    return f"@{call}.{name}"


def find_binding(material: ir.Material, address: str) -> ir.Binding | None:
    """The binding a preview names: the material's own `NAME`, or `@K.NAME`,
    the body's binding NAME at the call Material.calls[K]."""
    if not address.startswith("@"):
        return next((b for b in material.bindings if b.name == address), None)
    index, _, name = address[1:].partition(".")
    if not (index.isascii() and index.isdigit()) or int(index) >= len(material.calls):
        return None
    return next((b for b in material.calls[int(index)].bindings if b.name == name), None)


def focus_on(material: ir.TypedMaterial, binding: str) -> ir.TypedMaterial | None:
    """The material reduced to one binding's value, as an unlit colour: what a
    node editor's per-node preview shows. `binding` is a find_binding address.
    None when there is no such binding."""
    found = find_binding(material.ir, binding)
    if found is None:
        return None
    focused = replace(
        material.ir, shading="unlit", blend="opaque", cutoff=None, outputs=(("color", found.node),)
    )
    return ir.TypedMaterial(focused)


def preview_build(
    material: ir.TypedMaterial,
    binding: str,
    source: Source | SourceMap,
    target: str = DEFAULT_TARGET,
) -> MaterialBuild | None:
    """The build that draws one binding's value, all components, unclamped
    (shaders and manifest, as for any material). None when there is no such binding."""
    focused = focus_on(material, binding)
    if focused is None:
        return None
    from matc.passes import PassOptions, optimise

    lean = optimise(focused, PassOptions(narrow=False))
    return _build(lean, source, target, raw_output=True)


def preview_shaders(
    material: ir.TypedMaterial, binding: str, source: Source, target: str = DEFAULT_TARGET
) -> Shaders | None:
    """Shaders that write one binding's value, all components, unclamped."""
    build = preview_build(material, binding, source, target)
    return None if build is None else build.shaders
