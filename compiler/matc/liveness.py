"""What the output really reads: the fields a scene can do without, and the
nodes whose value cannot change the output.

One definition for the checker (which warns about what is left out) and the
dead-node pass (which leaves it out), so the two always agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from matc import ir
from matc.evaluate import decided
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import FloatArray


@dataclass(frozen=True)
class Unneeded:
    reason: str
    warn: bool  # False when the user asked for exactly this (specular = 0)


def decided_value(
    index: int, node: ir.Node, values: Sequence[FloatArray | None]
) -> FloatArray | None:
    """What constants decide node `index` to be whatever its other arguments
    are (evaluate.decided), given the material's folded_values: where an
    argument is not constant, its folded value is that decision already (not
    deciding it again per node saves 15 ms of a 10,000-node chain's ~450)."""
    if any(values[a] is None for a in node.args):
        return values[index]
    return decided(node, values)


def _zero(value: FloatArray | None, components: int) -> bool:
    return value is not None and bool((value[:components] == 0.0).all())


def lighting_adds_nothing(material: ir.Material, values: Sequence[FloatArray | None]) -> bool:
    """A black diffuse colour and no specular term: every lit term is a product
    with 0, so the material needs no light, normal or view vector."""
    fields = dict(material.outputs)
    color, specular = fields.get("color"), fields.get("specular")
    return (
        material.shading != "unlit"
        and (specular is None or _zero(values[specular], 3))
        and color is not None
        and _zero(values[color], 3)
    )


def _is_metal(metallic: int | None, values: Sequence[FloatArray | None]) -> bool:
    """pbr's metallic is 1 (its default, or a constant clamped to 1; NaN counts
    as 0): f0 is the base colour, f90 is 1 and the diffuse is 0, so the
    dielectric's specular and ior cannot change the output."""
    if metallic is None:
        default = SHADING_MODELS["pbr"].field("metallic")
        return default is not None and default.default[0] >= 1.0
    value = values[metallic]
    return value is not None and bool(value[0] >= 1.0)


def unneeded_fields(
    material: ir.Material, values: Sequence[FloatArray | None]
) -> dict[str, Unneeded]:
    """Bound main-node fields that cannot change the output, with the reason."""
    fields = dict(material.outputs)
    out: dict[str, Unneeded] = {}
    if material.blend == "opaque" and "alpha" in fields:
        out["alpha"] = Unneeded("blend is opaque (use blend masked(cutoff) or translucent)", True)
    specular = fields.get("specular")
    # Blinn-Phong's specular is a term of its own; pbr's scales a dielectric's
    # Fresnel, so 0 there is a value the lighting reads.
    if material.shading == "blinn_phong" and (specular is None or _zero(values[specular], 3)):
        if specular is not None:
            out["specular"] = Unneeded("it is 0", False)
        if "shininess" in fields:
            why = "specular is 0" if specular is not None else "specular is not bound"
            out["shininess"] = Unneeded(f"there is no specular term ({why})", True)
    if material.shading == "pbr" and _is_metal(fields.get("metallic"), values):
        for name in ("specular", "ior"):
            if name in fields:
                out[name] = Unneeded(
                    "the surface is a metal (metallic is 1): no dielectric lobe", True
                )
    if "normal" in fields and lighting_adds_nothing(material, values):
        out["normal"] = Unneeded("the colour is black and there is no specular term", True)
    return out


def effective_reads(
    material: ir.Material, values: Sequence[FloatArray | None], extra_roots: Sequence[int] = ()
) -> list[bool]:
    """Reachability from the needed fields, not through absorbed arguments."""
    unneeded = unneeded_fields(material, values)
    roots = [node for name, node in material.outputs if name not in unneeded]
    return live_from(material, values, roots + list(extra_roots))


def live_from(
    material: ir.Material, values: Sequence[FloatArray | None], roots: Sequence[int]
) -> list[bool]:
    """The nodes the roots read, not through absorbed arguments (x * 0 reads no x)."""
    live = [False] * len(material.nodes)
    for root in roots:
        live[root] = True
    for index in range(len(material.nodes) - 1, -1, -1):
        node = material.nodes[index]
        if live[index] and decided_value(index, node, values) is None:
            for arg in node.args:
                live[arg] = True
    return live


def fed_by(
    material: ir.Material, values: Sequence[FloatArray | None], roots: Sequence[int]
) -> list[int]:
    """Per node, which of `roots` read it (bit k: roots[k]), by live_from's walk,
    all roots in one sweep."""
    masks = [0] * len(material.nodes)
    for bit, root in enumerate(roots):
        masks[root] |= 1 << bit
    for index in range(len(material.nodes) - 1, -1, -1):
        mask = masks[index]
        node = material.nodes[index]
        if mask and decided_value(index, node, values) is None:
            for arg in node.args:
                masks[arg] |= mask
    return masks


# What in a scene makes a field unneeded: the statement an editor points at.
SceneCause = Literal["lights", "ambient", "output"]


@dataclass(frozen=True)
class SceneUse:
    """What a written scene gives a lit material (matc.specialise reads it from
    the scene): any light, a non-zero ambient term, an output that keeps alpha,
    and image-based light (an environment, for pbr: it takes the ambient term's
    place, reading what it reads)."""

    lights: bool
    ambient: bool
    alpha: bool
    environment: bool = False


@dataclass(frozen=True)
class SceneUnneeded:
    reason: str  # why, without the scene's name (the caller names it)
    cause: SceneCause


# Each model's fields that only its lighting reads (every field but alpha and
# pbr's emissive, which is added unlit).
_LIT_ONLY = {
    model.name: tuple(f.name for f in model.fields if f.name not in ("alpha", "emissive"))
    for model in SHADING_MODELS.values()
    if model.name != "unlit"
}
# What each model's ambient term reads (docs/language.md, "Lights"): Blinn-Phong
# ambient x diffuse colour; pbr's split sum the whole surface and n.v.
_AMBIENT_READS = {
    "blinn_phong": ("color",),
    "pbr": ("base_color", "metallic", "roughness", "normal", "occlusion", "specular", "ior"),
}
_NO_LIGHT = "there are no lights"


def scene_unneeded_fields(material: ir.Material, use: SceneUse) -> dict[str, SceneUnneeded]:
    """Bound main-node fields a scene's lighting and output cannot read, with
    the reason, from the light formulas: without lights only the ambient term
    reads the surface; without an ambient term pbr's occlusion scales nothing;
    an output without alpha reads no alpha."""
    fields = dict(material.outputs)
    out: dict[str, SceneUnneeded] = {}
    if not use.alpha and "alpha" in fields and material.blend != "opaque":
        out["alpha"] = SceneUnneeded(
            "its output keeps no alpha (no_alpha): no blending, no cutoff", "output"
        )
    lit = _LIT_ONLY.get(material.shading, ())
    if not use.lights:
        unlit_term = use.ambient or use.environment
        reads = _AMBIENT_READS.get(material.shading, ()) if unlit_term else ()
        term = "environment" if use.environment else "ambient term"
        why = f"{_NO_LIGHT} and the {term} reads only {', '.join(reads)}" if reads else ""
        for name in lit:
            if name in fields and name not in reads:
                reason = why or f"{_NO_LIGHT} and no ambient term: nothing is lit"
                out[name] = SceneUnneeded(reason, "lights")
    if (
        not use.ambient
        and not use.environment
        and material.shading == "pbr"
        and "occlusion" in fields
    ):
        out.setdefault(
            "occlusion",
            SceneUnneeded("its ambient is 0: occlusion scales only the ambient", "ambient"),
        )
    return out
