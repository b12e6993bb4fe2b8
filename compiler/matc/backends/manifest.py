"""The manifest NAME.json: everything an engine needs to bind the material
without reading its GLSL. Written from the same interface plan as the shaders."""

from __future__ import annotations

import json
import os

from matc import ir
from matc.backends.glsl import DEFAULT_TARGET, TARGETS
from matc.backends.shader_interface import LIGHT_DIRECTION, Interface
from matc.ir.types import type_name

VERTEX_UNIFORM_MEANING = {
    "MVP": "projection * view * model",
    "ModelViewMatrix": "view * model",
    "NormalMatrix": "inverse transpose of the upper 3x3 of ModelViewMatrix",
    "LightDirStatic": LIGHT_DIRECTION[3],
}


def param_uniforms(interface: Interface) -> list[dict[str, object]]:
    """The material's params as uniforms, with their defaults (the host sets them)."""
    return [
        {"name": p.name, "param": p.param, "type": type_name(p.width), "default": list(p.default)}
        for p in interface.params
    ]


def manifest(
    material: ir.TypedMaterial,
    interface: Interface,
    source_path: str,
    out_dir: str,
    version: str,
    target: str = DEFAULT_TARGET,
) -> str:
    """JSON text; paths are relative to `out_dir` (where the manifest lands), with '/'."""
    m = material.ir
    base = m.source_dir or "."

    def relative(path: str) -> str:
        return os.path.relpath(os.path.join(base, path), out_dir).replace(os.sep, "/")

    direction, _, direction_default, _ = LIGHT_DIRECTION
    engine: list[dict[str, str]] = [
        {"name": n, "type": t, "stage": "vertex", "meaning": VERTEX_UNIFORM_MEANING[n]}
        | ({"default": direction_default} if n == direction else {})
        for n, t in interface.vertex_uniforms
    ]
    engine += [
        {"name": n, "type": t, "stage": "fragment", "default": d, "meaning": doc}
        for n, t, d, doc in interface.fragment_light
    ]
    data = {
        "generator": f"matc {version}",
        "material": m.name,
        "source": relative(os.path.basename(source_path)),
        "shading": m.shading,
        "lighting_space": None
        if not interface.lit
        else ("tangent" if interface.normal_map else "eye"),
        "blend": {"mode": m.blend, **({"cutoff": m.cutoff} if m.blend == "masked" else {})},
        "shaders": {
            "vertex": f"{m.name}.vert",
            "fragment": f"{m.name}.frag",
            "glsl_version": TARGETS[target].manifest_version,
            # GLSL ES has no uniform initialisers: the host sets every default listed here.
            "uniform_defaults_in_shader": TARGETS[target].uniform_initialisers,
        },
        "uniforms": param_uniforms(interface),
        "samplers": [
            {
                "name": s.name,
                "unit": s.unit,
                "texture": relative(s.path),
                "wrap": "repeat",
                "filter": "trilinear",
                "color_space": "as stored",
            }
            for s in interface.samplers
        ],
        "engine_uniforms": engine,
        "attributes": [{"name": n, "type": t} for n, t in interface.attributes],
        "varyings": [{"name": n, "type": t} for n, t in interface.varyings],
        "outputs": [{"name": "FragColor", "type": "vec4", "location": 0}],
    }
    return json.dumps(data, indent=2) + "\n"
