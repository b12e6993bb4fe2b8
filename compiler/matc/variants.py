"""`--scene`: which written scenes a build is specialised to, and each
material's variant in each of them.

    --scene OneSun --scene Ortho   ->  (OneSun, Ortho)
    --scene all                    ->  every scene the program sees but the standard ones
    --scene Default                ->  std/scenes.mat's, found without an import

A scene's mesh file is read for the attributes it holds (E060-E064 where it
cannot be). A name the program does not have is E056 (at 1:1 of the file, with "did you
mean"). The standard scenes (`std/scenes.mat`) are imported implicitly when a
build names a scene (matc.imports' `implicit`): a scene of the program's own
with the same name comes first, and `all` leaves them out unless the file
imports them itself.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from matc import ir
from matc.diagnostics import Diagnostic, did_you_mean
from matc.imports import Program
from matc.ir.scene import Scene
from matc.syntax.source import NO_SPAN, Span

if TYPE_CHECKING:  # loaded only when a scene is named (matc check without one needs neither)
    from matc.environment import Prefiltered
    from matc.specialise import Specialised

ALL_SCENES = "all"  # --scene all: every scene of the program


@dataclass(frozen=True)
class Variant:
    """One material specialised to one scene."""

    material: int  # its index in Analysis.typed
    specialised: Specialised

    @property
    def scene(self) -> str:
        return self.specialised.plan.scene.name


def wanted_scenes(
    names: Sequence[str], scenes: Sequence[Scene], program: Program
) -> tuple[tuple[Scene, ...], list[Diagnostic]]:
    """The scenes `--scene` names, each once, in the order named (E056 for a
    name the program does not have)."""
    by_name = {scene.name: scene for scene in scenes}
    chosen: dict[str, Scene] = {}
    problems: list[Diagnostic] = []
    for name in names:
        if name == ALL_SCENES:
            own = [scene for scene in scenes if not _implicit(scene, program)]
            chosen.update((scene.name, scene) for scene in own)
            if not own:
                problems.append(_no_scenes(list(by_name)))
        elif name in by_name:
            chosen[name] = by_name[name]
        else:
            problems.append(_unknown(name, list(by_name)))
    return tuple(chosen.values()), problems


def with_mesh_files(
    scenes: Sequence[Scene], project: Sequence[str] = (".",)
) -> tuple[tuple[Scene, ...], list[Diagnostic]]:
    """Each scene whose mesh is a file (`mesh = "model.glb"`) with the
    attributes the file holds (generated normals and tangents included); a file
    that cannot be read is E060-E064 at the scene's `mesh =`, and one outside
    `project` (the main file's folder, or the scene's own) or neither a regular
    file nor a folder (a pipe, a device: reading it could hang) is E060 before
    anything reads it (resolve.scene_files)."""
    out: list[Scene] = []
    problems: list[Diagnostic] = []
    for scene in scenes:
        path = scene.mesh.path
        if path is None:
            out.append(scene)
            continue
        from matc.resolve.scene_files import mesh_file_problem

        unsafe = mesh_file_problem(path, scene.source_dir, (scene.source_dir or ".", *project))
        if unsafe is not None:
            note = (unsafe.note,)
            problems.append(Diagnostic("E060", scene.mesh.span, unsafe.message, notes=note))
            out.append(scene)
            continue
        from matc.preview.mesh_files import MeshProblem, read_attributes  # only for a file

        found = read_attributes(os.path.join(scene.source_dir or "", path))
        if isinstance(found, MeshProblem):
            problems.append(found.diagnostic(scene.mesh.span))
            found = scene.mesh.attributes
        out.append(replace(scene, mesh=replace(scene.mesh, attributes=found)))
    return tuple(out), problems


def specialise_all(
    typed: Sequence[ir.TypedMaterial | None], scenes: Sequence[Scene]
) -> tuple[Variant, ...]:
    """Each checked material in each scene, material by material."""
    from matc.specialise import specialise

    return tuple(
        Variant(index, specialise(material, scene))
        for index, material in enumerate(typed)
        if material is not None
        for scene in scenes
    )


def environment_data(
    variants: Sequence[Variant],
) -> tuple[tuple[tuple[str, Prefiltered], ...], list[Diagnostic]]:
    """Each scene's environment prefiltered (matc.environment, from its disk
    cache where it has it), once per scene whose environment some variant's
    shaders read; a file that cannot be used is its EnvironmentError's code
    (E073-E075) at the scene's `environment:` statement."""
    plans = [v.specialised.plan for v in variants]
    wanted = {plan.scene.name: plan.scene for plan in plans if plan.environment}
    if not wanted:
        return (), []
    from matc import environment  # numpy and the prefilter: only for an environment

    made: list[tuple[str, Prefiltered]] = []
    problems: list[Diagnostic] = []
    for name, scene in wanted.items():
        assert scene.environment is not None
        try:
            made.append((name, environment.prefiltered(scene.environment, scene.source_dir)))
        except environment.EnvironmentError as error:
            problems.append(Diagnostic(error.code, scene.environment.span, error.message))
    return tuple(made), problems


def _implicit(scene: Scene, program: Program) -> bool:
    """Whether only the implicit import of the standard scenes brings it."""
    statement = program.import_of(scene.span)
    return statement is not None and statement.span == NO_SPAN


def _unknown(name: str, known: list[str]) -> Diagnostic:
    return Diagnostic(
        "E056",
        Span(0, 0),
        f"--scene {name}: no scene of that name",
        notes=(f"scenes: {', '.join(known) or 'none'}; --scene all builds every scene",),
        suggestion=did_you_mean(name, known),
    )


def _no_scenes(known: list[str]) -> Diagnostic:
    return Diagnostic(
        "E056",
        Span(0, 0),
        "--scene all: the file defines no scene and imports none",
        notes=(f"the standard scenes can be named: {', '.join(known)}",),
    )
