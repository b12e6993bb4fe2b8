"""Resolve a syntax tree into graph IR: names become node references.

Reports the graph rules of the node editor: names and output fields bound twice,
unknown names, nodes and arguments (with "did you mean"), wrong arity, cycles
(naming every node on them), unknown settings. Bindings are order-independent:
they are lowered in dependency order, found without recursion, so a chain of
100,000 bindings is as fine as a short one. Custom nodes are inlined at
each call (matc.resolve.calls); which nodes a file sees, name clashes and
recursion are matc.resolve.custom's part; scene blocks (their lights and
settings, folded to constants) matc.resolve.scene's.

Before:  red = tint * wood.r
After:   %3 = swizzle 'r' (%1) ; %4 = multiply (%0, %3) ; red
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from matc import ir
from matc.diagnostics import Diagnostic, Related
from matc.imports import LoadedFile, Program
from matc.resolve.custom import Scopes, custom_scopes
from matc.resolve.lowering import Context
from matc.resolve.material import MaterialResolver
from matc.syntax import tree as ast
from matc.syntax.source import Source, SourceMap

if TYPE_CHECKING:  # a file without scenes never loads it (cold start)
    from matc.ir.scene import Scene


@dataclass(frozen=True)
class ResolveResult:
    materials: tuple[ir.Material, ...]
    diagnostics: tuple[Diagnostic, ...]
    # The main file's custom nodes that no material calls, each lowered on its
    # own (ports as inputs of their declared types) so the checker sees their
    # bodies; generic ones are left out (their widths come from calls).
    bodies: tuple[ir.Material, ...] = ()
    scopes: Scopes | None = None
    scenes: tuple[Scene, ...] = ()  # the scenes the main file sees (matc.resolve.scene)


def single_file(tree: ast.File, path: str, broken_names: frozenset[str]) -> Program:
    """A program of one file that imports nothing (its imports are not followed)."""
    source = Source(path, "")
    main = LoadedFile(path, source, 0, tree, (), broken_names)
    return Program((main,), SourceMap(source), ())


def resolve(
    tree: ast.File,
    source_dir: str | None,
    broken_names: frozenset[str] = frozenset(),
    program: Program | None = None,
) -> ResolveResult:
    """Resolve the materials of `tree` (the program's main file, whose imports
    `program` holds; without one, the file's own nodes only)."""
    if program is None:
        program = single_file(tree, os.path.join(source_dir or "", "main.mat"), broken_names)
    scopes = custom_scopes(program)
    diagnostics: list[Diagnostic] = list(scopes.diagnostics)
    materials: list[ir.Material] = []
    seen: dict[str, ast.Material] = {}
    context = Context(program, scopes, source_dir)
    for material in tree.materials:
        first = seen.setdefault(material.name.text, material)
        if first is not material:
            diagnostics.append(
                Diagnostic(
                    "E028",
                    material.name.span,
                    f"material '{material.name.text}' is defined twice",
                    related=(Related(first.name.span, "first defined here"),),
                )
            )
        resolver = MaterialResolver(context, material, broken_names)
        materials.append(resolver.run())
        diagnostics.extend(resolver.diagnostics)
    bodies = _own_bodies(context, materials, diagnostics)
    scenes, scene_problems = _scenes(context)
    diagnostics.extend(scene_problems)
    return ResolveResult(
        tuple(materials),
        tuple(dict.fromkeys(diagnostics)),
        tuple(bodies),
        scopes,
        scenes,
    )


def _scenes(context: Context) -> tuple[tuple[Scene, ...], tuple[Diagnostic, ...]]:
    """The scenes the main file sees (matc.resolve.scene, imported only where the
    file or an import writes one: a build without scenes never loads it)."""
    program = context.program
    files = [program.main, *(program.files[t] for _, t in program.main.imports if t >= 0)]
    if not any(f.tree.scenes for f in files):
        return (), ()
    from matc.resolve.scene import resolve_scenes

    result = resolve_scenes(context)
    return result.scenes, result.diagnostics


def _own_bodies(
    context: Context, materials: list[ir.Material], diagnostics: list[Diagnostic]
) -> list[ir.Material]:
    """Lower each of the main file's nodes on its own: what its body says wrong
    is reported once, called or not; the uncalled ones with typed ports are
    returned for the checker (a call checks the others)."""
    called = {c.node for m in materials for c in m.calls}
    bodies = []
    for custom in context.scopes.of(0).values():
        if custom.file != 0:
            continue
        resolver = MaterialResolver(context, None, context.program.main.broken_names)
        body = resolver.standalone(custom)
        diagnostics.extend(resolver.diagnostics)
        if custom.name not in called and all(p.width for p in custom.ports):
            bodies.append(body)
    return bodies
