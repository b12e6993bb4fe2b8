"""The shared interface plan (matc.backends.shader_interface) with its names
allocated again by a target's own namer (its reserved words), in the same
order: the params, then each texture and its sampler (a target without
combined samplers: WGSL, HLSL). The writer then allocates its locals from the
same namer, so no local takes an interface name."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from matc import ir
from matc.backends import shader_interface
from matc.backends.names import Namer
from matc.backends.scene_lighting import plan_uniforms
from matc.backends.shader_interface import Interface
from matc.syntax.source import Source

if TYPE_CHECKING:
    from matc.specialise import ScenePlan


def rename_interface(
    material: ir.TypedMaterial, source: Source, namer: Namer, scene: ScenePlan | None = None
) -> tuple[Interface, tuple[tuple[str, str], ...]]:
    """The interface with `namer`'s names, and each sampler's (texture, sampler) names."""
    base = shader_interface.plan_interface(material, source, scene=scene)
    params = tuple(replace(p, name=namer.allocate(p.param)) for p in base.params)
    pairs = []
    for s in base.samplers:
        stem = s.stem  # its file's, with what sets it apart (matc.backends.textures)
        pairs.append((namer.allocate(stem + "_tex"), namer.allocate(stem + "_sampler")))
    samplers = tuple(replace(s, name=t) for s, (t, _) in zip(base.samplers, pairs, strict=True))
    uniforms, environment = base.scene_uniforms, base.environment
    if scene is not None:  # after the textures, as plan_interface allocates them
        from matc.backends import scene_environment

        uniforms = plan_uniforms(scene.scene, scene.lights, scene.ambient, namer)
        uniforms += scene_environment.plan_uniforms(scene, namer)
        environment = scene_environment.plan_names(scene, namer, len(samplers))
    renamed = replace(
        base,
        params=params,
        samplers=samplers,
        namer=namer,
        scene_uniforms=uniforms,
        environment=environment,
    )
    return renamed, tuple(pairs)
