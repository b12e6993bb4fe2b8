"""A checked material in a written scene: what the scene lets its shaders leave out.

    check -> specialise(typed, scene) -> passes -> backends (with the plan)

`specialise` is pure: it returns the material with the main-node fields the
scene cannot use removed (the passes then drop what only they read), the plan
the backends write the scene's code from (which lights, whether an ambient
term, which view vector, which tangent frame), what was left out and why (for
`matc explain` and the editor's faded hints), and the errors a scene makes of a
material (an attribute the mesh lacks, naming the node that reads it).

Without a scene (no `--scene`) nothing calls it: the build is the seed's scene,
byte for byte.

Which fields a scene cannot use is `matc.liveness.scene_unneeded_fields` (one
set of rules beside the material's own, `unneeded_fields`); which nodes that
leaves dead is the walk dce's liveness does (`effective_reads`), so what
`matc explain` and the editor say is left out is what the shaders leave out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

from matc import ir
from matc.diagnostics import Diagnostic, Related
from matc.evaluate import folded_values
from matc.ir.scene import LIGHT_KINDS, Environment, Light, Scene
from matc.ir.shading import SHADING_MODELS, OutputStage
from matc.ir.types import FloatArray
from matc.liveness import (
    SceneCause,
    SceneUnneeded,
    SceneUse,
    effective_reads,
    fed_by,
    scene_unneeded_fields,
    unneeded_fields,
)
from matc.syntax.source import Span

ViewVector = Literal["none", "constant", "varying"]  # constant: orthographic, (0, 0, 1)
TangentFrame = Literal["none", "mesh", "derivatives"]  # derivatives: screen-space


@dataclass(frozen=True)
class Omission:
    subject: str  # what was left out: "field specular", "binding glow", "the view vector"
    reason: str  # why, naming the scene: "scene Ortho's camera is orthographic"
    span: Span  # where an editor shows it: the material's binding or field
    scene_span: Span | None = None  # the scene statement that made it so, if one did

    @property
    def written(self) -> bool:
        """Something the user wrote (a field, binding, param or an unnamed
        texture call), not a scene input."""
        return self.subject.startswith(("field ", "binding ", "param ", "texture "))


@dataclass(frozen=True)
class ScenePlan:
    scene: Scene
    lights: tuple[Light, ...]  # the lights the shader computes (none when unlit)
    ambient: bool  # an ambient term is written
    view: ViewVector
    tangent_frame: TangentFrame
    position: bool  # the eye-space position reaches the fragment stage
    alpha: bool  # the output keeps alpha (cutoff or blending written)
    # Image-based light is written (the scene has an environment and the
    # material is pbr): it replaces pbr's uniform ambient environment.
    environment: bool = False
    # The output stage the shader writes: the scene's where it writes one, else
    # the material's own (`shading pbr(...)`), else none.
    output: OutputStage = OutputStage()
    exposure: bool = False  # a 2^exposure factor is written (nonzero or dynamic)


@dataclass(frozen=True)
class Specialised:
    material: ir.TypedMaterial  # the fields the scene cannot use removed
    plan: ScenePlan
    omitted: tuple[Omission, ...]
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


def removes(material: ir.Material, scene: Scene) -> bool:
    """Whether the scene removes a field (cheap: no values folded), so that a
    caller that wants only the fields and nodes left out may skip the rest."""
    return bool(scene_unneeded_fields(material, scene_use(material, scene)))


def scene_use(material: ir.Material, scene: Scene) -> SceneUse:
    """What the scene gives this material's lighting and output. A pbr
    material's environment replaces its ambient term (the uniform ambient
    environment of the split sum): the scene's `ambient` then lights only the
    other models' materials (docs/language.md, "Scenes")."""
    lit = material.shading != "unlit"
    replaced = _lit_by_environment(material, scene)
    ambient = scene.ambient.dynamic or any(c != 0.0 for c in scene.ambient.value)
    return SceneUse(
        lit and bool(scene.lights),
        lit and ambient and not replaced,
        scene.output.alpha,
        replaced and scene.environment is not None and not _dark(scene.environment),
    )


def _lit_by_environment(material: ir.Material, scene: Scene) -> bool:
    """Whether the scene's environment takes the ambient term's place (pbr)."""
    return material.shading == "pbr" and scene.environment is not None


def _dark(environment: Environment) -> bool:
    """An intensity of constant 0: no image-based light is written at all."""
    intensity = environment.get("intensity")
    return not intensity.dynamic and intensity.value[0] == 0.0


def specialise(
    material: ir.TypedMaterial, scene: Scene, values: Sequence[FloatArray | None] | None = None
) -> Specialised:
    """The material with what `scene` cannot use removed, the plan of the
    scene's code, what was left out and why, and the scene's errors. `values`:
    the material's folded_values, where a caller specialising it to several
    scenes has them (they are most of the cost)."""
    m = material.ir
    values = list(values) if values is not None else folded_values(m.nodes)
    use = scene_use(m, scene)
    removed = _noting_the_environment(scene_unneeded_fields(m, use), m, scene)
    lean = _without(m, frozenset(removed))
    plan = _plan(lean, values, scene, use)
    omitted = _field_omissions(m, removed, scene) + _node_omissions(m, lean, values, removed, scene)
    omitted += _input_omissions(m, lean, values, plan)
    diagnostics = _mesh_errors(lean, values, scene, plan)
    return Specialised(ir.TypedMaterial(lean), plan, omitted, diagnostics)


def _noting_the_environment(
    removed: dict[str, SceneUnneeded], m: ir.Material, scene: Scene
) -> dict[str, SceneUnneeded]:
    """Where a scene's environment does not light the material's model, the
    reasons the lights give say so (else "nothing is lit" puzzles beside an
    environment, in explain and the editor's hints alike)."""
    if scene.environment is None or m.shading == "pbr":
        return removed
    note = f" (its environment lights only pbr materials; this one is {m.shading})"
    return {
        name: replace(why, reason=why.reason + note) if why.cause == "lights" else why
        for name, why in removed.items()
    }


def _without(m: ir.Material, removed: frozenset[str]) -> ir.Material:
    """The material without the fields; without alpha it is opaque (no cutoff,
    no blending: the output keeps none)."""
    if not removed:
        return m
    lean = replace(
        m,
        outputs=tuple((f, n) for f, n in m.outputs if f not in removed),
        output_spans=tuple((f, s) for f, s in m.output_spans if f not in removed),
    )
    if "alpha" in removed:
        lean = replace(lean, blend="opaque", cutoff=None)
    return lean


def _plan(
    m: ir.Material, values: list[FloatArray | None], scene: Scene, use: SceneUse
) -> ScenePlan:
    # The fields the lighting reads: the scene's rules applied, then the
    # material's own (specular 0 reads no view vector).
    unneeded = unneeded_fields(m, values)
    fields = {name for name, _ in m.outputs if name not in unneeded}
    lights = scene.lights if use.lights else ()
    # pbr's lobes (direct, split-sum ambient, image-based) read n.v; Blinn-Phong's
    # only its highlight
    unlit_term = use.ambient or use.environment  # pbr's terms without a light
    if m.shading == "pbr":
        reads_view = bool(lights) or unlit_term
    else:
        reads_view = bool(lights) and "specular" in fields
    view: ViewVector = "none"
    if reads_view:
        view = "constant" if scene.camera == "orthographic" else "varying"
    frame: TangentFrame = "none"
    if "normal" in fields and (lights or (unlit_term and m.shading == "pbr")):
        frame = "mesh" if "tangent" in scene.mesh.attributes else "derivatives"
    positional = any(light.kind != "directional" for light in lights)
    alpha = use.alpha and m.blend != "opaque"
    return ScenePlan(
        scene,
        lights,
        use.ambient,
        view,
        frame,
        positional or view == "varying",
        alpha,
        use.environment,
        output_stage(m, scene),
        exposes(scene),
    )


def output_stage(m: ir.Material, scene: Scene) -> OutputStage:
    """The stage a material's shader writes in the scene: the scene's where it
    writes one (for every shading model), else the material's own (`shading
    pbr(...)`; none for the others)."""
    return scene.output.stage if scene.output.stage.active else m.output_stage


def exposes(scene: Scene) -> bool:
    """Whether a 2^exposure factor is written: a nonzero or dynamic exposure."""
    return scene.exposure.dynamic or scene.exposure.value[0] != 0.0


def _cause_span(scene: Scene, cause: SceneCause) -> Span:
    spans = {"lights": scene.span, "ambient": scene.ambient.span, "output": scene.output.span}
    return _cause_span_of(spans[cause], scene)


def _field_omissions(
    m: ir.Material, removed: dict[str, SceneUnneeded], scene: Scene
) -> tuple[Omission, ...]:
    spans = dict(m.output_spans)
    return tuple(
        Omission(
            f"field {name}",
            f"scene {scene.name}: {why.reason}",
            spans.get(name, m.name_span),
            _cause_span(scene, why.cause),
        )
        for name, why in removed.items()
    )


def _node_omissions(
    m: ir.Material,
    lean: ir.Material,
    values: list[FloatArray | None],
    removed: dict[str, SceneUnneeded],
    scene: Scene,
) -> tuple[Omission, ...]:
    """Each binding and param the material's output reads but the scene's does
    not, with the fields it fed."""
    # The fields the material itself reads (not those its own rules drop) and
    # what each feeds, in one sweep: a node they read that the specialised
    # material does not is left out by the scene.
    fields, unneeded = dict(m.outputs), unneeded_fields(m, values)
    names = [name for name in removed if name not in unneeded]
    feeds = fed_by(m, values, [fields[name] for name in names])
    after = effective_reads(lean, values)
    out = []
    for subject, node, span in _named(m) + _textures(m):
        if not feeds[node] or after[node]:
            continue
        fed = [name for bit, name in enumerate(names) if feeds[node] >> bit & 1]
        why = removed[fed[0]]
        reason = f"scene {scene.name}: it feeds only {', '.join(fed)} ({why.reason})"
        out.append(Omission(subject, reason, span, _cause_span(scene, why.cause)))
    return tuple(out)


def _default_reads_view(m: ir.Material, values: list[FloatArray | None]) -> bool:
    """Whether the build without a scene has a view vector (the seed's light)."""
    if m.shading == "unlit":
        return False
    unneeded = unneeded_fields(m, values)
    view_field = SHADING_MODELS[m.shading].view_field
    return view_field is None or (view_field in dict(m.outputs) and view_field not in unneeded)


def _input_omissions(
    original: ir.Material, m: ir.Material, values: list[FloatArray | None], plan: ScenePlan
) -> tuple[Omission, ...]:
    """What the scene lets the shader go without that the seed's scene gives
    the material (`original`; `m` is the specialised one)."""
    scene = plan.scene
    name = f"scene {scene.name}"
    where = m.name_span
    scene_only = _environment_omissions(m, plan) + _exposure_omissions(m, plan)
    if m.shading == "unlit":
        if not scene.lights:
            return scene_only
        lights = Omission(
            "the lights", f"{name}'s lights: the material is unlit", where, scene.span
        )
        return (lights, *scene_only)
    out: list[Omission] = []
    if plan.view == "constant":
        out.append(
            Omission(
                "the per-point view vector",
                f"{name}'s camera is orthographic: one view direction, (0, 0, 1)",
                where,
                scene.span,
            )
        )
    elif plan.view == "none" and _default_reads_view(original, values):
        out.append(
            Omission("the view vector", f"{name}: no term reads it (no lights)", where, scene.span)
        )
    if plan.tangent_frame == "derivatives":
        out.append(
            Omission(
                "the mesh tangents",
                f"{name}'s mesh has no tangents: the normal map's tangent frame is built "
                "from screen-space derivatives",
                dict(m.output_spans).get("normal", where),
                _cause_span_of(scene.mesh.span, scene),
            )
        )
    if not plan.ambient:
        why = f"{name}'s ambient is 0"
        if _lit_by_environment(m, scene) and scene_use(m, replace(scene, environment=None)).ambient:
            why = f"{name}'s environment replaces the ambient term for pbr materials"
        out.append(Omission("the ambient term", why, where, _cause_span(scene, "ambient")))
    present = scene.kinds()
    out += [
        Omission(f"{kind} lights", f"{name} has no {kind} light", where, scene.span)
        for kind in LIGHT_KINDS
        if kind not in present
    ]
    return (*out, *scene_only)


def _environment_omissions(m: ir.Material, plan: ScenePlan) -> tuple[Omission, ...]:
    """The scene's environment where the material's model is not lit by it."""
    environment = plan.scene.environment
    if environment is None or plan.environment:
        return ()
    why = (
        f"scene {plan.scene.name}'s environment: the material is {m.shading}, and "
        "image-based light is pbr's"
    )
    if m.shading == "pbr":  # _dark
        why = f"scene {plan.scene.name}'s environment has intensity 0"
    span = _cause_span_of(environment.span, plan.scene)
    return (Omission("the environment", why, m.name_span, span),)


def _exposure_omissions(m: ir.Material, plan: ScenePlan) -> tuple[Omission, ...]:
    if plan.exposure:
        return ()
    span = _cause_span_of(plan.scene.exposure.span, plan.scene)
    why = f"scene {plan.scene.name}'s exposure is 0 stops"
    return (Omission("the exposure", why, m.name_span, span),)


def _cause_span_of(span: Span, scene: Scene) -> Span:
    return span if span.end > span.start else scene.span


def _mesh_errors(
    m: ir.Material, values: list[FloatArray | None], scene: Scene, plan: ScenePlan
) -> tuple[Diagnostic, ...]:
    """What the specialised material reads that the scene's mesh does not
    provide: texture coordinates (E065) and, lit, normals (E066)."""
    attributes = scene.mesh.attributes
    mesh = Related(
        _cause_span_of(scene.mesh.span, scene),
        f"scene {scene.name}'s mesh provides {', '.join(sorted(attributes)) or 'no attributes'}",
    )
    out = []
    if "texcoord" not in attributes:
        live = effective_reads(m, values)
        for index, node in enumerate(m.nodes):
            if node.op == ir.TEXCOORD and live[index]:
                out.append(
                    Diagnostic(
                        "E065",
                        node.span,
                        f"{_texcoord_reader(m, index)} reads the mesh's texture coordinates, "
                        f"and scene {scene.name}'s mesh has none",
                        notes=(
                            "give it coordinates of its own (a texture's uv), or use a mesh "
                            "with texcoord",
                        ),
                        related=(mesh,),
                    )
                )
    lit = bool(plan.lights) or ((plan.ambient or plan.environment) and m.shading == "pbr")
    if lit and "normal" not in attributes:
        out.append(
            Diagnostic(
                "E066",
                m.name_span,
                f"material {m.name} is lit, and scene {scene.name}'s mesh has no normals",
                related=(mesh,),
            )
        )
    return tuple(out)


def _texcoord_reader(m: ir.Material, index: int) -> str:
    """How the user wrote the read: a texture's default uv, or texcoord()."""
    node = m.nodes[index]
    for user in m.nodes[index + 1 :]:
        if user.op == ir.TEXTURE and user.args[:1] == (index,) and user.span == node.span:
            named = f" ('{user.name}')" if user.name else ""
            return f'texture "{user.attr}"{named} (at its default uv, texcoord())'
    return f"texcoord(){f' ({node.name!r})' if node.name else ''}"


def material_omissions(material: ir.TypedMaterial) -> tuple[Omission, ...]:
    """What any scene's shaders leave out by the material's own reasons (W001,
    W002, W003: matc.liveness), which `matc explain` lists beside a scene's."""
    m = material.ir
    values = folded_values(m.nodes)
    unneeded = unneeded_fields(m, values)
    spans = dict(m.output_spans)
    out = [
        Omission(f"field {name}", why.reason, spans.get(name, m.name_span))
        for name, why in unneeded.items()
    ]
    live = effective_reads(m, values)
    read = ir.reachable(m.nodes, [n for _, n in m.outputs])
    for subject, node, span in _named(m):
        if not live[node] and m.nodes[node].op != ir.ERROR:
            why = "it feeds only what is left out" if read[node] else "the output does not read it"
            out.append(Omission(subject, why, span))
    return tuple(out)


def _textures(m: ir.Material) -> list[tuple[str, int, Span]]:
    """The texture calls no binding names (`specular = texture("s.png").rgb`): a
    sampler a scene may leave out; a named one is its binding."""
    return [
        (f'texture "{node.attr}"', index, node.span)
        for index, node in enumerate(m.nodes)
        if node.op == ir.TEXTURE and node.name is None and node.call < 0
    ]


def _named(m: ir.Material) -> list[tuple[str, int, Span]]:
    """The material's bindings and params: what a user can look up by name."""
    named = [(f"binding {b.name}", b.node, b.name_span) for b in m.bindings]
    return named + [(f"param {p.name}", p.node, p.name_span) for p in m.params]
