"""`matc explain FILE.mat --scene S`: what each material's shaders leave out in
a scene, and why, per field, binding and param (file:line:col) and per scene
input: the material's own reasons (W001-W003, matc.liveness) and the scene's
(matc.specialise) together. Text, stable for goldens, or `--json`.

    material Brick (brick.mat:1:10)
      left out by the material:
        brick.mat:9:9: field alpha: blend is opaque (...)
      left out in scene Dark (scenes.mat:3:7):
        brick.mat:7:9: field specular: scene Dark: there are no lights and ...
        the view vector: scene Dark: no term reads it (no lights)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

from matc import ir
from matc.diagnostics import Diagnostic
from matc.ir.scene import Scene
from matc.specialise import Omission, ScenePlan, material_omissions, specialise
from matc.syntax.source import Source, SourceMap, Span, source_map


@dataclass(frozen=True)
class SceneExplanation:
    scene: Scene
    plan: ScenePlan
    omitted: tuple[Omission, ...]
    diagnostics: tuple[Diagnostic, ...]


@dataclass(frozen=True)
class Explanation:
    material: ir.Material  # as checked (the names and spans the user wrote)
    own: tuple[Omission, ...]  # the material's reasons, in every scene
    scenes: tuple[SceneExplanation, ...]


def explain(material: ir.TypedMaterial, scenes: Sequence[Scene]) -> Explanation:
    """The material's omissions and, per scene, the scene's."""
    per_scene = []
    for scene in scenes:
        s = specialise(material, scene)
        per_scene.append(SceneExplanation(scene, s.plan, s.omitted, s.diagnostics))
    return Explanation(material.ir, material_omissions(material), tuple(per_scene))


def _where(files: SourceMap, span: Span) -> str:
    source = files.file_of(span)
    line, col = source.line_col(files.local(span).start)
    return f"{source.path}:{line}:{col}"


def _inputs(omission: Omission) -> bool:
    """A scene input (the view vector, a light kind), not something written."""
    return not omission.subject.startswith(("field ", "binding ", "param "))


def _line(files: SourceMap, omission: Omission) -> str:
    if _inputs(omission):
        return f"    {omission.subject}: {omission.reason}"
    return f"    {_where(files, omission.span)}: {omission.subject}: {omission.reason}"


def render_text(sources: Source | SourceMap, explanations: Sequence[Explanation]) -> str:
    files = source_map(sources)
    out = []
    for e in explanations:
        out.append(f"material {e.material.name} ({_where(files, e.material.name_span)})")
        out.append("  left out by the material:" if e.own else "  the material leaves out nothing")
        out += [_line(files, o) for o in e.own]
        for s in e.scenes:
            where = f" ({_where(files, s.scene.span)})" if s.scene.span.end else ""
            out.append(f"  left out in scene {s.scene.name}{where}:")
            out += [_line(files, o) for o in s.omitted if not _inputs(o)]
            out += [_line(files, o) for o in s.omitted if _inputs(o)]
            out += [
                f"    {_where(files, d.span)}: error[{d.code}]: {d.message}" for d in s.diagnostics
            ]
    return "\n".join(out) + "\n"


def _omission_data(files: SourceMap, omission: Omission) -> dict[str, object]:
    data: dict[str, object] = {"subject": omission.subject, "reason": omission.reason}
    if not _inputs(omission):
        source = files.file_of(omission.span)
        line, col = source.line_col(files.local(omission.span).start)
        data |= {"file": source.path, "line": line, "column": col}
    return data


def _plan_data(plan: ScenePlan) -> dict[str, object]:
    return {
        "lights": [f"{light.name}: {light.kind}" for light in plan.lights],
        "ambient": plan.ambient,
        "view": plan.view,
        "tangent_frame": plan.tangent_frame,
        "position": plan.position,
        "alpha": plan.alpha,
    }


def render_json(sources: Source | SourceMap, explanations: Sequence[Explanation]) -> str:
    files = source_map(sources)
    data = [
        {
            "material": e.material.name,
            "left_out": [_omission_data(files, o) for o in e.own],
            "scenes": [
                {
                    "scene": s.scene.name,
                    "plan": _plan_data(s.plan),
                    "left_out": [_omission_data(files, o) for o in s.omitted],
                    "errors": [d.code for d in s.diagnostics],
                }
                for s in e.scenes
            ],
        }
        for e in explanations
    ]
    return json.dumps(data, indent=2) + "\n"
