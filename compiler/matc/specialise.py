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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from matc import ir
from matc.diagnostics import Diagnostic
from matc.ir.scene import Light, Scene
from matc.syntax.source import Span

ViewVector = Literal["none", "constant", "varying"]  # constant: orthographic, (0, 0, 1)
TangentFrame = Literal["none", "mesh", "derivatives"]  # derivatives: screen-space


@dataclass(frozen=True)
class Omission:
    subject: str  # what was left out: "field specular", "binding glow", "the view vector"
    reason: str  # why, naming the scene: "scene Ortho's camera is orthographic"
    span: Span  # where an editor shows it: the material's binding or field
    scene_span: Span | None = None  # the scene statement that made it so, if one did


@dataclass(frozen=True)
class ScenePlan:
    scene: Scene
    lights: tuple[Light, ...]  # the lights the shader computes (none when unlit)
    ambient: bool  # an ambient term is written
    view: ViewVector
    tangent_frame: TangentFrame
    position: bool  # the eye-space position reaches the fragment stage
    alpha: bool  # the output keeps alpha (cutoff or blending written)


@dataclass(frozen=True)
class Specialised:
    material: ir.TypedMaterial  # the fields the scene cannot use removed
    plan: ScenePlan
    omitted: tuple[Omission, ...]
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


def specialise(material: ir.TypedMaterial, scene: Scene) -> Specialised:
    """First cut (the seam): the plan only; nothing removed or reported yet."""
    m = material.ir
    fields = dict(m.outputs)
    lit = m.shading != "unlit"
    lights = scene.lights if lit else ()
    ambient = lit and (scene.ambient.dynamic or any(c != 0.0 for c in scene.ambient.value))
    # pbr's lobes (direct and split-sum ambient) read n.v; Blinn-Phong's only its highlight
    if m.shading == "pbr":
        reads_view = bool(lights) or ambient
    else:
        reads_view = bool(lights) and "specular" in fields
    if not reads_view:
        view: ViewVector = "none"
    elif scene.camera == "orthographic":
        view = "constant"
    else:
        view = "varying"
    if not lit or "normal" not in fields:
        frame: TangentFrame = "none"
    else:
        frame = "mesh" if "tangent" in scene.mesh.attributes else "derivatives"
    positional = any(light.kind != "directional" for light in lights)
    plan = ScenePlan(
        scene,
        lights,
        ambient,
        view,
        frame,
        positional or view == "varying",
        scene.output.alpha and m.blend != "opaque",
    )
    return Specialised(material, plan, (), ())
