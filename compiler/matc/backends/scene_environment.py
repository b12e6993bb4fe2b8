"""A written scene's image-based light and output stage, target-neutral
(`matc build --scene` with a scene that has an `environment`, an `exposure`
or an `output = ldr(...)` stage).

Image-based light (pbr only; it replaces the uniform ambient term): inside
matc_pbr, after the terms every light shares, in eye space,

    n_env = EnvironmentMatrix * n,  r_env = EnvironmentMatrix * dominant
    dominant = normalize(mix(reflect(-v, n), n, alpha))   (alpha = roughness^2, GGX's)
    specular = textureLod(EnvironmentSpecular, r_env, lod(roughness)) * (f0 A + f90 B) * comp
    diffuse  = diffuse * max(E(n_env) / pi, 0)
    total   += (diffuse + specular) * occlusion [* EnvironmentIntensity]

The lookup is along the specular lobe's dominant direction (Filament's
getSpecularDominantDirection), not R itself: a rough lobe at a grazing view
gathers its light nearer n, and against the float64 Monte Carlo integral the
split sum's error falls from 9.3 to 5.4 8-bit steps mean (80 to 60 max,
bench/ibl.py). `lod` is matc.environment.specular_lod (linear in perceptual roughness: its
two constants are read from it), E the order-2 spherical harmonics of the
irradiance over pi (matc.environment's coefficients and basis table), folded
here in float64 with a constant intensity into one vec3 literal a monomial;
a dynamic intensity is the uniform EnvironmentIntensity. The host sets the
engine uniform EnvironmentMatrix (mat3, eye space to environment space) each
frame and binds the prefiltered cube map (the data file the build writes,
its layout in the manifest's scene.environment).

The output stage of every shading model (pbr, blinn_phong, unlit): the lit
colour times 2^exposure (folded when constant, the uniform SceneExposure when
dynamic, nothing at 0), then the stage (`output_stage`: the scene's, else a
pbr material's own `shading pbr(...)` one). Each target spells the lines
(`EnvironmentSpelling`); what is written is decided here once.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

from matc import ir
from matc.backends.names import comment_text
from matc.backends.scene_lighting import SceneUniform
from matc.ir.scene import Environment, Scene
from matc.ir.shading import OutputStage

if TYPE_CHECKING:
    from matc.backends.names import Namer
    from matc.backends.scene_lighting import LightSpelling
    from matc.backends.shader_interface import Interface
    from matc.specialise import ScenePlan

MATRIX_UNIFORM = "EnvironmentMatrix"
SPECULAR_SAMPLER = "EnvironmentSpecular"
INTENSITY_UNIFORM = "EnvironmentIntensity"
EXPOSURE_UNIFORM = "SceneExposure"
MATRIX_DOC = (
    "eye space to environment space: the view's inverse rotation, then the"
    " environment's rotation about +Y (the host sets it each frame)"
)
INTENSITY_DOC = "the environment's intensity: scales both image-based lobes"
INTENSITY_FIELD, EXPOSURE_FIELD = "environment_intensity", "exposure"  # SceneUniform.field
EXPOSURE_DOC = "the scene's exposure in stops: the lit colour times 2^exposure"
FLOAT32_MAX = 3.4028234663852886e38


@dataclass(frozen=True)
class EnvironmentNames:
    """The image-based light's names in the shaders (the target's namer made them safe)."""

    matrix: str  # the mat3 uniform
    specular: str  # the cube map's sampler (GLSL), texture (WGSL, HLSL, Vulkan)
    sampler: str  # its sampler object in WGSL and HLSL (Vulkan's is sampler_object(unit))
    unit: int  # its unit: after the material's textures


@dataclass(frozen=True)
class EnvironmentSpelling:
    """A target's text for the image-based light and the exposure."""

    light: LightSpelling  # literals, uniform reads, locals
    turn: Callable[[str, str], str]  # (mat3, vec3) -> the product
    # (the names, direction, lod) -> the cube map's rgb there, at that level
    sample: Callable[[EnvironmentNames, str, str], str]
    exp2: str  # the function 2^x


@dataclass(frozen=True)
class EnvironmentData:
    """What the shaders fold and the manifest says of matc.environment's data."""

    # E(d) / pi as (axes, rgb): the SH coefficients times matc.environment's
    # basis, summed per monomial of the unit direction (axes: 0 x, 1 y, 2 z)
    irradiance: tuple[tuple[tuple[int, ...], tuple[float, float, float]], ...]
    lod: tuple[float, float]  # specular_lod(roughness) = lod[0] * roughness + lod[1]
    layout: dict[str, Any]  # the data file (matc.environment.environment_layout)


def environment_written(plan: ScenePlan | None) -> bool:
    """Image-based light is written: the plan has an environment whose
    intensity is not a constant 0 (then both lobes are 0: nothing to bind)."""
    if plan is None or not plan.environment or plan.scene.environment is None:
        return False
    intensity = plan.scene.environment.get("intensity")
    return intensity.dynamic or intensity.value[0] != 0.0


def output_stage(material: ir.Material, plan: ScenePlan | None) -> OutputStage:
    """The stage the shaders write: without a scene the material's own; in a
    scene the plan's (the scene's, else the pbr material's own)."""
    if plan is None:
        return material.output_stage
    return plan.output if plan.output.active else material.output_stage


def exposure_written(plan: ScenePlan | None) -> bool:
    return plan is not None and plan.exposure


def plan_names(plan: ScenePlan, namer: Namer, units: int) -> EnvironmentNames | None:
    if not environment_written(plan):
        return None
    matrix, specular = namer.allocate(MATRIX_UNIFORM), namer.allocate(SPECULAR_SAMPLER)
    return EnvironmentNames(matrix, specular, namer.allocate(specular + "_sampler"), units)


def plan_uniforms(plan: ScenePlan, namer: Namer) -> tuple[SceneUniform, ...]:
    """The dynamic environment intensity's and exposure's uniforms (after the
    lights' uniforms, from the same namer)."""
    out = []
    if environment_written(plan):
        assert plan.scene.environment is not None
        intensity = plan.scene.environment.get("intensity")
        if intensity.dynamic:
            name = namer.allocate(INTENSITY_UNIFORM)
            out.append(SceneUniform(name, None, INTENSITY_FIELD, 1, intensity.value, INTENSITY_DOC))
    if exposure_written(plan) and plan.scene.exposure.dynamic:
        name = namer.allocate(EXPOSURE_UNIFORM)
        out.append(
            SceneUniform(name, None, EXPOSURE_FIELD, 1, plan.scene.exposure.value, EXPOSURE_DOC)
        )
    return tuple(out)


def _uniform(interface: Interface, field: str) -> str:
    return next(u.name for u in interface.scene_uniforms if u.light is None and u.field == field)


def environment_data(scene: Scene) -> EnvironmentData:
    """The scene's environment, prefiltered (matc.environment, cached on disk)."""
    assert scene.environment is not None
    return _data(scene.environment, scene.source_dir, scene.name)


@cache  # one scene's environment is folded into every material and target built in it
def _data(environment: Environment, source_dir: str | None, scene: str) -> EnvironmentData:
    from matc import environment as env  # numpy's data: only where a scene has one

    made = env.prefiltered(environment, source_dir)
    sums: dict[tuple[int, ...], list[float]] = {}
    for row, term in zip(made.sh, env.SH_BASIS, strict=True):
        for factor, axes in term.monomials:
            total = sums.setdefault(axes, [0.0, 0.0, 0.0])
            for i in range(3):
                total[i] += float(row[i]) * term.constant * factor
    irradiance = tuple((axes, (rgb[0], rgb[1], rgb[2])) for axes, rgb in sums.items())
    levels = made.level_count
    lod0 = env.specular_lod(0.0, levels)
    lod = (env.specular_lod(1.0, levels) - lod0, lod0)
    return EnvironmentData(irradiance, lod, env.environment_layout(made, scene))


def irradiance_terms(data: EnvironmentData, scale: float) -> list[tuple[str, tuple[float, ...]]]:
    """E(d) / pi x `scale` as (monomial's text, rgb coefficient) (a monomial
    whose coefficient is 0 is left out; "" is the constant)."""
    out = []
    for axes, rgb in data.irradiance:
        folded = tuple(_finite(v * scale) for v in rgb)
        if any(v != 0.0 for v in folded):
            out.append((" * ".join(f"d.{'xyz'[a]}" for a in axes), folded))
    return out


def _finite(value: float) -> float:
    """A folded constant within float32's range (an intensity of 1e30 stays finite)."""
    return max(-FLOAT32_MAX, min(FLOAT32_MAX, value))


def ibl_block(interface: Interface, spell: EnvironmentSpelling) -> list[str]:
    """matc_pbr's image-based term as a block of its own (after the prelude:
    f0, f90, dfg, comp, diffuse; its locals are the block's)."""
    plan = interface.scene
    names = interface.environment
    assert plan is not None and plan.scene.environment is not None and names is not None
    light = spell.light
    intensity = plan.scene.environment.get("intensity")
    scale = 1.0 if intensity.dynamic else intensity.value[0]
    data = environment_data(plan.scene)
    matrix = light.uniform(names.matrix)
    zero = light.constant((0.0, 0.0, 0.0))
    terms = [
        light.constant(c) if not monomial else f"{light.constant(c)} * ({monomial})"
        for monomial, c in irradiance_terms(data, scale)
    ]
    sh = "\n            + ".join(terms) or zero  # one term a line
    slope, offset = data.lod
    lod = f"roughness * {light.constant((slope,))}"
    if offset != 0.0:
        lod += f" + {light.constant((offset,))}"
    prefiltered = spell.sample(names, "r", lod)
    if scale != 1.0:
        prefiltered = f"{prefiltered} * {light.constant((_finite(scale),))}"
    term = "(diffuse * irradiance + prefiltered * ((f0 * dfg.x + f90 * dfg.y) * comp)) * occlusion"
    if intensity.dynamic:
        term = f"{term} * {light.uniform(_uniform(interface, INTENSITY_FIELD))}"
    lines = [
        "// n and the reflection turned into environment space; the irradiance / pi is the",
        "// spherical harmonics' (coefficients x basis x intensity, folded), >= 0 where order",
        "// 2 rings; the specular the prefiltered cube map at the split sum's level",
        light.local("d", 3, spell.turn(matrix, "n")),
        # the lobe's dominant direction (its fallback n where R = -n and alpha 1/2)
        light.local(
            "r",
            3,
            spell.turn(matrix, "matc_normalize_or(reflect(-v, n) * (1.0 - alpha) + n * alpha, n)"),
        ),
        light.local("irradiance", 3, f"max(\n            {sh},\n            {zero})"),
        light.local("prefiltered", 3, prefiltered),
        f"total += {term};",
    ]
    source = comment_text(plan.scene.environment.source)
    title = f"    {{  // image-based light: environment {source}"
    return [title, *(f"        {line}" for line in lines), "    }"]


def exposed(text: str, interface: Interface, spell: EnvironmentSpelling) -> str:
    """The lit colour times 2^exposure where the plan writes it."""
    plan = interface.scene
    if not exposure_written(plan):
        return text
    assert plan is not None
    exposure = plan.scene.exposure
    if exposure.dynamic:
        return f"{text} * {spell.exp2}({spell.light.uniform(_uniform(interface, EXPOSURE_FIELD))})"
    # 2^stops in float64, its exponent kept where float32 has one (a literal stays finite)
    stops = max(-160.0, min(130.0, exposure.value[0]))
    return f"{text} * {spell.light.constant((_finite(2.0**stops),))}"


def finished(
    text: str, material: ir.Material, interface: Interface, spell: EnvironmentSpelling | None
) -> str:
    """The lit colour as main writes it: exposed, then through the output stage."""
    if spell is not None:
        text = exposed(text, interface, spell)
    if output_stage(material, interface.scene).active:
        return f"matc_output_stage({text})"
    return text


# ---- the manifest's scene.environment and scene.output ----

SPLIT_SUM = (
    "specular = prefiltered(R, lod) x (f0 A + f90 B) x (1 + f0 (1 / (A + B) - 1)), diffuse ="
    " diffuse colour x E(n) / pi, both x occlusion (and EnvironmentIntensity where dynamic);"
    " (A, B) is the pbr entry's DFG table, in the shader"
)
HOST_MUST_NOT = (
    "the shader applies the exposure and the output stage: the host must not tone map, encode"
    " or expose again (with srgb: write to a UNORM target, not an sRGB one)"
)


def _value(interface: Interface, field: str, written: Any) -> dict[str, object]:
    if written.dynamic:
        return {"uniform": _uniform(interface, field), "default": list(written.value)}
    return {"value": list(written.value)}


def manifest_fields(
    material: ir.Material, interface: Interface, binding: dict[str, object]
) -> dict[str, object]:
    """What the manifest's "scene" entry gains: "environment" where image-based
    light is written (`binding`: how the target binds the cube map), and the
    output's stage and exposure where the scene writes them."""
    plan = interface.scene
    assert plan is not None
    out: dict[str, object] = {}
    names = interface.environment
    environment = plan.scene.environment
    if names is not None and environment is not None:
        data = environment_data(plan.scene)
        slope, offset = data.lod
        rotation = environment.get("rotation")
        layout = data.layout
        out["environment"] = {
            "source": environment.source,
            "intensity": _value(interface, INTENSITY_FIELD, environment.get("intensity")),
            "rotation": {
                "degrees": list(rotation.value),
                "dynamic": rotation.dynamic,
                "note": "about +Y; the host puts it into EnvironmentMatrix",
            },
            "matrix": {"uniform": names.matrix, "type": "mat3", "meaning": MATRIX_DOC},
            "specular": {
                "name": names.specular,
                "unit": names.unit,
                "type": "cube",
                **binding,
                "lod": f"roughness * {slope!r} + {offset!r} (explicit: no derivatives)",
                "filter": "trilinear, clamp to edge, seamless cube filtering",
            },
            "data": layout,
            "diffuse": "order-2 spherical harmonics (data.sh), folded into the shader",
            "split_sum": SPLIT_SUM,
            "replaces": "the uniform ambient term",
        }
    stage = output_stage(material, plan)
    if plan.scene.output.stage.active or exposure_written(plan):
        exposure: dict[str, object] = {"value": [0.0]}
        if exposure_written(plan):
            exposure = _value(interface, EXPOSURE_FIELD, plan.scene.exposure)
        out["output_stage"] = {
            "exposure": exposure,
            "tonemap": stage.tonemap or "none",
            "encoding": stage.encoding or "linear",
            "order": "lit x 2^exposure, then the tone map, then the encoding",
            "host": HOST_MUST_NOT,
        }
    return out
