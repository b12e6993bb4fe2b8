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

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from matc import ir
from matc.cli.common import (
    analysis_only,
    compile_all,
    failed,
    include_flag,
    missing_material,
    print_reports,
    reports_of,
)
from matc.diagnostics import Diagnostic
from matc.driver import Analysis, Compilation, CompileOptions
from matc.syntax.source import Source, SourceMap, Span, source_map

if TYPE_CHECKING:  # loaded when the command runs: every `matc` run builds the parser
    from matc.ir.scene import Scene  # (cold start: a build or check loads neither)
    from matc.specialise import Omission, ScenePlan, Specialised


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
    from matc.specialise import material_omissions, specialise

    per_scene = tuple(_scene_explanation(specialise(material, scene)) for scene in scenes)
    return Explanation(material.ir, material_omissions(material), per_scene)


def _scene_explanation(s: Specialised) -> SceneExplanation:
    return SceneExplanation(s.plan.scene, s.plan, s.omitted, s.diagnostics)


def _where(files: SourceMap, span: Span) -> str:
    source = files.file_of(span)
    line, col = source.line_col(files.local(span).start)
    return f"{source.path}:{line}:{col}"


def _line(files: SourceMap, omission: Omission) -> str:
    if not omission.written:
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
            out += [_line(files, o) for o in s.omitted if o.written]
            out += [_line(files, o) for o in s.omitted if not o.written]
            out += [
                f"    {_where(files, d.span)}: error[{d.code}]: {d.message}" for d in s.diagnostics
            ]
    return "\n".join(out) + "\n"


def _omission_data(files: SourceMap, omission: Omission) -> dict[str, object]:
    data: dict[str, object] = {"subject": omission.subject, "reason": omission.reason}
    if omission.written:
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


def add_parser(commands: Any) -> None:
    """`matc explain`: what each scene's shaders leave out, and why."""
    sub = commands.add_parser(
        "explain", help="list what each scene's shaders leave out of each material, and why"
    )
    sub.add_argument("files", nargs="+", metavar="FILE.mat")
    sub.add_argument(
        "--scene",
        action="append",
        default=[],
        metavar="NAME|all",
        help="a scene the files define or import, or a standard one (repeatable; "
        "default: all, every scene of the file and its imports)",
    )
    sub.add_argument("--material", metavar="NAME", help="only this material")
    sub.add_argument("--json", action="store_true", help="JSON instead of text")
    sub.add_argument("--diagnostics-format", choices=("text", "json"), default="text")
    include_flag(sub)
    sub.set_defaults(run=cmd_explain)


def cmd_explain(args: argparse.Namespace) -> int:
    """The driver specialises each material to each scene named (matc.variants:
    E056 for a name no scene has; E065/E066 join the diagnostics), as build does."""
    from matc.variants import ALL_SCENES  # (cold start)

    scenes = tuple(args.scene) or (ALL_SCENES,)
    options = CompileOptions(material=args.material, include=tuple(args.include), scenes=scenes)
    results = compile_all(args.files, options, analysis_only)
    reports = reports_of(results) + missing_material(results, args.material)
    render = render_json if args.json else render_text
    texts = []
    for result in results:
        # no variants: --scene named none (E056), or no material checked
        if isinstance(result, Compilation) and result.analysis.variants:
            texts.append(render(result.analysis.sources, explained(result.analysis)))
    print_reports(reports, args.diagnostics_format)
    sys.stdout.write("".join(texts))
    return 1 if failed(reports) else 0


def explained(analysis: Analysis) -> list[Explanation]:
    """Each checked material with the driver's variants of it (one per scene)."""
    from matc.specialise import material_omissions

    out = []
    for index, material in enumerate(analysis.typed):
        if material is None:
            continue
        per_scene = tuple(
            _scene_explanation(v.specialised) for v in analysis.variants if v.material == index
        )
        out.append(Explanation(material.ir, material_omissions(material), per_scene))
    return out
