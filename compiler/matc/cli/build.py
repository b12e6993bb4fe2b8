"""What `matc build` writes: each material's shaders and manifest, and the
depfiles, all checked before anything is written and then written all at once
(`outputs.write_all`). A file that cannot be written is E031; a file name a
make rule cannot express is E032, at the texture call that names it. The vulkan
target's SPIR-V (NAME.frag.spv, NAME.vert.spv) comes from glslang; without it,
or should it refuse a shader, the build is E033 at the material's name."""

from __future__ import annotations

import argparse
import errno
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from matc import __version__, ir
from matc.backends import DEFAULT_TARGET, GLSL_TARGETS, HLSL, WGSL
from matc.cli.common import (
    Report,
    compile_all,
    compile_flags,
    compile_options,
    failed,
    missing_material,
    name_clashes,
    nothing_to_build,
    print_reports,
    reports_of,
    unwritable,
)
from matc.cli.outputs import WriteError, depfile_text, make_problem, write_all
from matc.diagnostics import Diagnostic
from matc.driver import Compilation, MaterialBuild
from matc.interop import MTLX
from matc.syntax import tree as ast
from matc.syntax.source import Source, SourceMap, Span


@dataclass(frozen=True)
class Destination:
    folder: str = "."  # -o
    depfile: str | None = None  # --depfile FILE
    per_input_depfile: bool = False  # -MD
    rule_target: str | None = None  # -MT
    wgsl: bool = False  # --target wgsl: NAME.wgsl and its manifest
    hlsl: bool = False  # --target hlsl: NAME.hlsl and its manifest
    mtlx: bool = False  # --target mtlx: NAME.mtlx, a MaterialX document (no manifest)


@dataclass(frozen=True)
class _Rule:
    targets: list[str]
    prerequisites: list[str]


def outputs(
    compilation: Compilation, folder: str, wgsl_module: bool = False, hlsl_file: bool = False
) -> tuple[dict[str, str | bytes], list[Report]]:
    """The files of each material, and E033 for each whose SPIR-V glslang did not make."""
    files: dict[str, str | bytes] = environment_outputs(compilation, folder)
    problems: list[Report] = []
    for build in compilation.builds:
        name = build.stem  # NAME, or NAME.SCENE for a scene's variant
        if wgsl_module:
            from matc.backends.wgsl.output import material_files  # only for --target wgsl

            sources = compilation.analysis.sources  # an imported node's lines name its file
            module = material_files(build.material, build.manifest, sources, folder, __version__)
            files.update(_stemmed(module, build))
            continue
        if hlsl_file:
            from matc.backends.hlsl.output import material_files as hlsl_files  # --target hlsl

            sources = compilation.analysis.sources
            made = hlsl_files(build.material, build.manifest, sources, folder, __version__)
            files.update(_stemmed(made, build))
            continue
        files[os.path.join(folder, f"{name}.frag")] = build.shaders.fragment
        files[os.path.join(folder, f"{name}.vert")] = build.shaders.vertex
        files[os.path.join(folder, f"{name}.json")] = build.manifest.text(folder)
        from matc.backends.glsl import TARGETS  # (the build imported it: check does not)

        if TARGETS[build.manifest.target.name].explicit_layout:
            # Only vulkan runs glslang (the module imports subprocess, tempfile, shutil).
            from matc.backends.glsl.spirv import SpirvError, compile_spirv

            try:
                for stage, extension in (("fragment", "frag"), ("vertex", "vert")):
                    spirv = compile_spirv(getattr(build.shaders, stage), stage)
                    files[os.path.join(folder, f"{name}.{extension}.spv")] = spirv
            except SpirvError as error:
                span = build.material.ir.name_span
                diagnostic = Diagnostic("E033", span, str(error))
                problems.append(Report(compilation.analysis.source, (diagnostic,)))
    return files, problems


def environment_outputs(compilation: Compilation, folder: str) -> dict[str, str | bytes]:
    """SCENE.environment.bin of each scene whose environment a variant reads
    (matc.environment's data file: the prefiltered cube map the manifest's
    scene.environment describes), the same bytes for the same source."""
    if not compilation.environments:
        return {}
    from matc.environment import environment_files  # only for a scene with one

    files: dict[str, str | bytes] = {}
    for scene, data in compilation.environments:
        made = environment_files(scene, data)
        files.update({os.path.join(folder, name): blob for name, blob in made.items()})
    return files


def _stemmed(files: dict[str, str], build: MaterialBuild) -> dict[str, str]:
    """A one-file target's NAME.wgsl / NAME.json as NAME.SCENE.* for a scene's variant."""
    name = build.material.ir.name
    if build.stem == name:
        return files
    renamed = {}
    for path, text in files.items():
        folder, base = os.path.split(path)
        assert base.startswith(name + "."), base
        renamed[os.path.join(folder, build.stem + base[len(name) :])] = text
    return renamed


def mtlx_outputs(
    compilation: Compilation, folder: str
) -> tuple[dict[str, str | bytes], list[Report]]:
    """NAME.mtlx of each material (written from the checked material, not the
    optimised one: see materialx_export), and E040 for what MaterialX lacks."""
    from matc.interop.materialx_export import export_material  # only for --target mtlx

    files: dict[str, str | bytes] = {}
    problems: list[Diagnostic] = []
    for typed in compilation.analysis.typed:
        assert typed is not None  # a compilation with builds has no error
        exported = export_material(typed, folder, __version__)
        problems += exported.diagnostics
        if exported.text is not None:
            files[os.path.join(folder, f"{typed.ir.name}.mtlx")] = exported.text
    reports = [Report(compilation.analysis.sources, tuple(problems))] if problems else []
    return files, reports


def build_files(
    compilations: Sequence[Compilation], to: Destination
) -> tuple[dict[str, str | bytes], list[Report]]:
    """Every file the build writes, or the reports of the depfile names make
    cannot read and of SPIR-V not made (then nothing may be written)."""
    files: dict[str, str | bytes] = {}
    rules: dict[str, _Rule] = {}
    spirv_problems: list[Report] = []
    for compilation in compilations:
        if to.mtlx:
            written, not_made = mtlx_outputs(compilation, to.folder)
        else:
            written, not_made = outputs(compilation, to.folder, to.wgsl, to.hlsl)
        spirv_problems += not_made
        spirv_problems += _environment_clashes(files, written, compilation)
        files.update(written)
        if to.per_input_depfile:
            source = compilation.analysis.source
            stem = os.path.splitext(os.path.basename(source.path))[0]
            targets = [to.rule_target] if to.rule_target else sorted(written)
            inputs = [source.path, *sorted(_read_too([compilation]))]
            rules[os.path.join(to.folder, f"{stem}.d")] = _Rule(targets, inputs)
    if to.depfile:
        targets = [to.rule_target] if to.rule_target else sorted(files)
        inputs = sorted({c.analysis.source.path for c in compilations} | _read_too(compilations))
        rules[to.depfile] = _Rule(targets, inputs)
    problems = spirv_problems + _unexpressible(rules, compilations)
    files.update({p: depfile_text(r.targets, r.prerequisites) for p, r in rules.items()})
    return files, problems


def _environment_clashes(
    files: dict[str, str | bytes], written: dict[str, str | bytes], compilation: Compilation
) -> list[Report]:
    """E052 where two input files' scenes of one name would write different
    environment data to the same SCENE.environment.bin."""
    problems = []
    for path, data in written.items():
        if path in files and files[path] != data and isinstance(data, bytes):
            scene = os.path.basename(path).split(".")[0]
            span = _environment_span(compilation, scene)
            message = f"scene '{scene}' is also defined by another input, with another environment"
            note = f"both would be written to {path}; rename one of the scenes"
            diagnostic = Diagnostic("E052", span, message, notes=(note,))
            problems.append(Report(compilation.analysis.sources, (diagnostic,)))
    return problems


def _environment_span(compilation: Compilation, scene: str) -> Span:
    for variant in compilation.analysis.variants:
        written = variant.specialised.plan.scene
        if written.name == scene and written.environment is not None:
            return written.environment.span
    return Span(0, 0)


def _read_too(compilations: Sequence[Compilation]) -> set[str]:
    """What the outputs depend on besides the input files: the files they
    import (directly or not), the textures they read and the environment
    files their scenes' data is made from."""
    textures = {t for c in compilations for b in c.builds for t in b.textures}
    return (
        textures
        | _environment_inputs(compilations)
        | {path for c in compilations for path in _imported(c)}
    )


def _environment_inputs(compilations: Sequence[Compilation]) -> set[str]:
    out = set()
    for compilation in compilations:
        built = {scene for scene, _ in compilation.environments}
        for variant in compilation.analysis.variants:
            scene = variant.specialised.plan.scene
            environment = scene.environment
            if scene.name in built and environment is not None and environment.is_file:
                out.add(os.path.join(scene.source_dir or "", environment.source))
    return out


def _imported(compilation: Compilation) -> tuple[str, ...]:
    program = compilation.analysis.program
    return () if program is None else program.dependencies()


def _unexpressible(rules: dict[str, _Rule], compilations: Sequence[Compilation]) -> list[Report]:
    """E032 once per file name make cannot read, where the user wrote it."""
    reports: dict[str, Report] = {}
    for depfile, rule in rules.items():
        for word in [*rule.targets, *rule.prerequisites]:
            reason = make_problem(word)
            if reason is not None and word not in reports:
                source, span = _where_named(word, compilations) or (Source(depfile, ""), Span(0, 0))
                message = f"cannot write the depfile {depfile}: {reason}"
                reports[word] = Report(source, (Diagnostic("E032", span, message),))
    return list(reports.values())


def _where_named(
    path: str, compilations: Sequence[Compilation]
) -> tuple[Source | SourceMap, Span] | None:
    """The texture call that names `path`, the import that reads it, or 1:1
    of the .mat file it is."""
    for compilation in compilations:
        source = compilation.analysis.source
        if source.path == path:
            return source, Span(0, 0)
        statement = _import_of(path, compilation)
        if statement is not None:
            return compilation.analysis.sources, statement.path.span
        for build in compilation.builds:
            base = build.material.ir.source_dir or ""
            for node in build.material.ir.nodes:
                if node.op == ir.TEXTURE and os.path.join(base, node.attr) == path:
                    return source, node.span
    return None


def _import_of(path: str, compilation: Compilation) -> ast.Import | None:
    """The import statement that first brought in the file at `path`."""
    program = compilation.analysis.program
    if program is None:
        return None
    found = next((f for f in program.files[1:] if f.source.path == path), None)
    return None if found is None else program.import_of(Span(found.base, found.base))


def write(files: dict[str, str | bytes], compilations: Sequence[Compilation]) -> list[Report]:
    """Write them all, or none and E031 for the file that could not be written:
    at the material's name when its name is too long for a file name."""
    error = write_all(files)
    if error is None:
        return []
    message = f"cannot write {error.path}: {error.reason}"
    if error.errno == errno.ENAMETOOLONG:
        named = _material_named(error, compilations)
        if named is not None:
            note = "the material's name is the file's name"
            return [Report(named[0], (Diagnostic("E031", named[1], message, notes=(note,)),))]
    return [unwritable(error)]


def _material_named(
    error: WriteError, compilations: Sequence[Compilation]
) -> tuple[Source, Span] | None:
    stem = os.path.splitext(os.path.basename(error.path))[0]
    for compilation in compilations:
        for build in compilation.builds:
            if build.stem == stem:
                return compilation.analysis.source, build.material.ir.name_span
    return None


def add_parser(commands: Any) -> None:
    """`matc build`: write each material's shaders and manifest."""
    build = commands.add_parser("build", help="write NAME.frag, NAME.vert and NAME.json")
    compile_flags(build)
    build.add_argument("-o", "--output", default=".", metavar="DIR", help="output folder")
    build.add_argument(
        "--target",
        choices=sorted([*GLSL_TARGETS, WGSL, HLSL, MTLX]),
        default=DEFAULT_TARGET,
        help=f"the target (default {DEFAULT_TARGET}; glsl300es for WebGL2 and OpenGL ES 3;"
        " vulkan: GLSL 4.50 and its SPIR-V; wgsl: one WebGPU module; hlsl: Shader Model 5;"
        " mtlx: a MaterialX document)",
    )
    build.add_argument("--print", action="store_true", help="print the fragment shader only")
    build.add_argument("--depfile", metavar="FILE", help="write a make rule of the inputs")
    build.add_argument("-MD", action="store_true", help="write DIR/<file>.d beside the outputs")
    build.add_argument("-MT", metavar="TARGET", help="the depfile rule's target (default: outputs)")
    build.add_argument("-v", "--verbose", action="store_true", help="list the files written")
    build.set_defaults(run=cmd_build)


def _print_mtlx(compilations: Sequence[Compilation], args: argparse.Namespace) -> int:
    """--print --target mtlx: each document (texture paths from -o), or E040."""
    made = [mtlx_outputs(c, args.output) for c in compilations]
    problems = [report for _, reports in made for report in reports]
    if problems:
        print_reports(problems, args.diagnostics_format)
        return 1
    sys.stdout.write("".join(str(text) for files, _ in made for text in files.values()))
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    if args.scenes and args.target == MTLX:
        print("matc build: error: --scene does not apply to --target mtlx", file=sys.stderr)
        return 2
    options = compile_options(args)
    if args.target in (WGSL, HLSL, MTLX):  # these writers run on the compiled material
        options = replace(options, target=DEFAULT_TARGET)
    results = compile_all(args.files, options)
    reports = reports_of(results) + missing_material(results, args.material)
    reports += nothing_to_build(results)
    print_reports(reports, args.diagnostics_format)
    if failed(reports):
        return 1
    compilations = [r for r in results if isinstance(r, Compilation)]
    clashes = name_clashes(compilations)
    if clashes:
        print_reports(clashes, args.diagnostics_format)
        return 1
    if args.print and args.target == MTLX:
        return _print_mtlx(compilations, args)
    if args.print:
        for compilation in compilations:
            for build in compilation.builds:
                if args.target == WGSL:
                    from matc.backends import wgsl

                    source = compilation.analysis.source
                    scene = wgsl.WgslOptions(scene=build.manifest.interface.scene)
                    sys.stdout.write(wgsl.generate(build.material, source, __version__, scene).text)
                elif args.target == HLSL:
                    from matc.backends import hlsl

                    source = compilation.analysis.source
                    in_scene = hlsl.HlslOptions(scene=build.manifest.interface.scene)
                    text = hlsl.generate(build.material, source, __version__, in_scene).text
                    sys.stdout.write(text)
                else:
                    sys.stdout.write(build.shaders.fragment)
        return 0
    to = Destination(
        args.output,
        args.depfile,
        args.MD,
        args.MT,
        args.target == WGSL,
        args.target == HLSL,
        args.target == MTLX,
    )
    files, problems = build_files(compilations, to)
    problems = problems or write(files, compilations)
    if problems:
        print_reports(problems, args.diagnostics_format)
        return 1
    if args.verbose:
        print("\n".join(sorted(files)))
    return 0
