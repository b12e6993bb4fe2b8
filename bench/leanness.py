"""Issue 15's "leanness, measured": what a shader specialised to a scene
leaves out, counted in its SPIR-V (bench/spirv_counts.py), and the cost of
building many variants.

    .venv/bin/python bench/leanness.py [--quick] [--no-materialx] [--no-timing]

For each example material (examples/*.mat) and each scene of
examples/scenes.mat (OneSun, SunAmbient, TwoLampsSpot, Ortho, NoTangents), the
vulkan target's shaders, compiled by glslang and `spirv-opt -O`, are counted:
SPIR-V instructions, uniforms, varyings, vertex attributes and samplers.

- *specialised*: `matc build --scene S`, the material specialised to the scene
  (`matc.specialise`, then the passes, then the backend with the plan);
- *unspecialised*: the same material built for the same lights with nothing the
  scene says used: every light field and the ambient dynamic (uniforms), the
  default mesh (tangents), a perspective camera and alpha kept — the shader a
  compiler that does not specialise writes for these lights. For a scene of
  one directional light this is the seed's default build's shape;
- *default*: the build without `--scene` (the seed's one dynamic directional
  light and ambient), and MaterialX 1.39.5's own GLSL generator
  (GlslShaderGenerator and its standard library) over our `--target mtlx`
  export of the same material, where the export exists.

The target (exit status 1 when missed): specialised <= unspecialised in every
column of every row, strictly fewer in the column each rule names wherever the
scene leaves out what the unspecialised build has (the row lists the rules that
apply), and specialised <= default in every column for the scenes whose lights
are at most the default's one directional light.

Then image-based light (#14): each pbr material in std's Studio (the studio
environment: its cube map, EnvironmentMatrix, the SH folded into the shader)
beside its default build and MaterialX's generator for its export (gltf_pbr,
whose GLSL carries MaterialX's own FIS environment: a radiance and an
irradiance map and their uniforms), for information (no target: a scene with
an environment binds what the default build does not).

Then the compile time of a 10-variant build against one variant: one material,
ten scenes (the five and five with 1-5 point lights), built as `matc build
--target vulkan --scene S...` builds them (the driver's compile_source with
CompileOptions.scenes: one analysis, then each variant specialised, optimised
and written; SPIR-V left out), against the same build of one scene; the median
CPU time of several warm runs, as a ratio.
--quick: three materials (lit Blinn-Phong with a normal map, pbr, unlit) and no
timing repeats beyond three; tests/test_leanness.py runs its checks.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from spirv_counts import Compiler, Counts  # noqa: E402

from matc import __version__, ir  # noqa: E402
from matc.driver import (  # noqa: E402
    Analysis,
    CompileOptions,
    MaterialBuild,
    _build,
    analyse,
    compile_source,
)
from matc.ir.scene import (  # noqa: E402
    LIGHT_KINDS,
    Light,
    Mesh,
    Scene,
    SceneValue,
)
from matc.passes import PassOptions, optimise  # noqa: E402
from matc.specialise import ScenePlan, specialise  # noqa: E402
from matc.syntax.source import Source  # noqa: E402

TARGET = "vulkan"
EXAMPLES = ROOT / "examples"
QUICK = ("basic.mat", "pbr.mat", "materials.mat")
QUICK_MATERIALS = ("Stone", "PbrPlastic", "Emissive")


# ---------------------------------------------------------------------------
# The scenes
# ---------------------------------------------------------------------------


def _light(name: str, kind: str, **values: tuple[float, ...]) -> Light:
    return Light(name, kind, tuple((k, SceneValue(v)) for k, v in values.items()))


SCENES = EXAMPLES / "scenes.mat"
SCENE_NAMES = ("OneSun", "SunAmbient", "TwoLampsSpot", "Ortho", "NoTangents")


def example_scenes() -> tuple[Scene, ...]:
    """examples/scenes.mat's five scenes, as the issue names them."""
    analysis = analysed(SCENES)
    found = {scene.name: scene for scene in analysis.scenes}
    missing = [name for name in SCENE_NAMES if name not in found]
    if analysis.has_errors or missing:
        raise SystemExit(f"{SCENES} does not compile or lacks {', '.join(missing)}")
    return tuple(found[name] for name in SCENE_NAMES)


# Five more scenes for the ten-variant build: 1-5 point lights, as text.
EXTRA_SCENES = "".join(
    f"scene Points{n} {{\n"
    + "".join(
        f"    light p{k}: point {{ position = vec3({k}, 1, -2), intensity = 2 }}\n"
        for k in range(n)
    )
    + "}\n"
    for n in range(1, 6)
)
VARIANTS_MATERIAL = EXAMPLES / "basic.mat"


def variants_source() -> tuple[Source, tuple[str, ...]]:
    """basic.mat importing examples/scenes.mat, with five scenes more, and the
    ten scenes' names. Its path is in examples/ (never written), so the import
    and the textures resolve as they do for basic.mat."""
    text = f'import "scenes.mat"\n{VARIANTS_MATERIAL.read_text(encoding="utf-8")}\n{EXTRA_SCENES}'
    names = (*SCENE_NAMES, *(f"Points{n}" for n in range(1, 6)))
    return Source(str(EXAMPLES / "leanness_variants.mat"), text), names


def unspecialised(scene: Scene) -> Scene:
    """The scene as a compiler that does not specialise sees it: its lights,
    every field a uniform; the ambient a uniform; the default mesh, camera and output."""
    lights = tuple(
        Light(
            light.name,
            light.kind,
            tuple(
                (f.name, SceneValue(light.get(f.name).value, True))
                for f in LIGHT_KINDS[light.kind].fields
            ),
        )
        for light in scene.lights
    )
    return Scene(scene.name, lights, replace(scene.ambient, dynamic=True), "perspective", Mesh())


def _default_lights(scene: Scene) -> bool:
    """At most the default scene's one directional light."""
    return len(scene.lights) <= 1 and all(light.kind == "directional" for light in scene.lights)


# ---------------------------------------------------------------------------
# The builds
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Variant:
    build: MaterialBuild
    plan: ScenePlan | None


def analysed(path: Path) -> Analysis:
    source = Source(str(path), path.read_text(encoding="utf-8"))
    return analyse(source, CompileOptions(target=TARGET))


def build(analysis: Analysis, typed: ir.TypedMaterial, scene: Scene | None) -> Variant:
    """The material's vulkan build, specialised to `scene` (None: the default build)."""
    if scene is None:
        return Variant(_build(optimise(typed, PassOptions()), analysis.sources, TARGET), None)
    specialised = specialise(typed, scene)
    if not specialised.ok:
        shown = "; ".join(f"{d.code} {d.message}" for d in specialised.diagnostics)
        raise SystemExit(f"{typed.ir.name} in scene {scene.name}: {shown}")
    lean = optimise(specialised.material, PassOptions())
    plan = specialised.plan
    return Variant(_build(lean, analysis.sources, TARGET, plan=plan), plan)


# ---------------------------------------------------------------------------
# The rules: what a scene leaves out, and the column that must then shrink
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Rule:
    name: str
    column: str  # a Counts column that is strictly smaller where the rule applies
    applies: Callable[[ScenePlan, ScenePlan], bool]  # (unspecialised plan, specialised plan)
    # Columns that may grow where it applies: the scene lacks what the other
    # builds read (they cannot draw its mesh), so the shader computes it.
    grows: tuple[str, ...] = ()


def _constant_light(full: ScenePlan, lean: ScenePlan) -> bool:
    return any(not value.dynamic for light in lean.lights for _, value in _fields(light))


def _fields(light: Light) -> list[tuple[str, SceneValue]]:
    return [(f.name, light.get(f.name)) for f in LIGHT_KINDS[light.kind].fields]


RULES = (
    Rule("constant light values folded", "uniforms", _constant_light),
    Rule("no ambient term", "uniforms", lambda full, lean: full.ambient and not lean.ambient),
    # instructions: in eye space the view vector's varying goes, in tangent
    # space (a normal map) its per-vertex eye position and ModelViewMatrix
    Rule(
        "one view direction (orthographic)",
        "instructions",
        lambda full, lean: full.view == "varying" and lean.view != "varying" and not lean.position,
    ),
    Rule(
        "no mesh tangents (screen-space frame)",
        "attributes",
        lambda full, lean: full.tangent_frame == "mesh" and lean.tangent_frame != "mesh",
        ("instructions",),  # the frame from dFdx/dFdy, per fragment
    ),
    Rule("no alpha kept", "instructions", lambda full, lean: full.alpha and not lean.alpha),
)


# ---------------------------------------------------------------------------
# MaterialX's shader for the same graph
# ---------------------------------------------------------------------------


class MaterialX:
    """MaterialX's GlslShaderGenerator with its standard library loaded once."""

    def __init__(self) -> None:
        import MaterialX as mx  # type: ignore[import-untyped]
        import MaterialX.PyMaterialXGenGlsl as mx_glsl  # type: ignore[import-untyped]
        import MaterialX.PyMaterialXGenShader as mx_gen  # type: ignore[import-untyped]

        self.mx, self.gen = mx, mx_gen
        self.library = mx.createDocument()
        search = mx.getDefaultDataSearchPath()
        mx.loadLibraries(mx.getDefaultDataLibraryFolders(), search, self.library)
        self.generator = mx_glsl.GlslShaderGenerator.create()
        self.context = mx_gen.GenContext(self.generator)
        self.context.registerSourceCodeSearchPath(search)

    def shaders(self, typed: ir.TypedMaterial) -> tuple[str, str] | None:
        """(vertex, fragment) of our export of the material; None when it has none (E040)."""
        from matc.interop.materialx_export import export_material

        exported = export_material(typed, str(EXAMPLES), __version__)
        if exported.text is None:
            return None
        document = self.mx.createDocument()
        self.mx.readFromXmlString(document, exported.text)
        document.setDataLibrary(self.library)
        element = document.getChild(typed.ir.name)
        shader = self.generator.generate(typed.ir.name, element, self.context)
        stages = (self.gen.VERTEX_STAGE, self.gen.PIXEL_STAGE)
        vertex, fragment = (str(shader.getSourceCode(stage)) for stage in stages)
        return vertex, fragment


# ---------------------------------------------------------------------------
# The rows and the check
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Row:
    material: str  # file:Material
    scene: Scene
    specialised: Counts
    unspecialised: Counts
    default: Counts
    rules: tuple[Rule, ...]

    def problems(self) -> list[str]:
        return self.against_unspecialised() + self.against_default()

    def against_unspecialised(self) -> list[str]:
        """<= in every column, < in each rule's."""
        where = f"{self.material} in {self.scene.name}"
        found = [
            f"{where}: {column} {lean} > {full} unspecialised"
            for column, lean, full in _columns(self.specialised, self.unspecialised)
            if lean > full and column not in self.grows
        ]
        for rule in self.rules:
            lean = getattr(self.specialised, rule.column)
            full = getattr(self.unspecialised, rule.column)
            if lean >= full:
                found.append(f"{where}: {rule.name}, yet {rule.column} {lean} >= {full}")
        return found

    def against_default(self) -> list[str]:
        """<= the build without --scene in every column, for a scene of at
        most the default's one directional light."""
        if not _default_lights(self.scene):
            return []
        where = f"{self.material} in {self.scene.name}"
        return [
            f"{where}: {column} {lean} > {full} of the default build"
            for column, lean, full in _columns(self.specialised, self.default)
            if lean > full and column not in self.grows
        ]

    @property
    def grows(self) -> set[str]:
        return {column for rule in self.rules for column in rule.grows}


def _columns(a: Counts, b: Counts) -> list[tuple[str, int, int]]:
    return list(zip(Counts.COLUMNS, a.values(), b.values(), strict=True))


@dataclass(frozen=True)
class Material:
    label: str  # file:Material
    default: Counts
    materialx: Counts | None


def measure(
    paths: Sequence[Path],
    scenes: Sequence[Scene],
    only: Sequence[str] | None,
    materialx: MaterialX | None,
    compiler: Compiler,
) -> tuple[list[Material], list[Row]]:
    materials: list[Material] = []
    rows: list[Row] = []
    for path in paths:
        analysis = analysed(path)
        if analysis.has_errors:
            continue
        for typed in analysis.typed:
            assert typed is not None
            if only is not None and typed.ir.name not in only:
                continue
            label = f"{path.name}:{typed.ir.name}"
            default = _counts(compiler, build(analysis, typed, None))
            theirs = materialx.shaders(typed) if materialx is not None else None
            other = None if theirs is None else compiler.counts(*theirs, relaxed=True)
            materials.append(Material(label, default, other))
            rows += [_row(compiler, analysis, typed, label, scene, default) for scene in scenes]
    return materials, rows


def _row(
    compiler: Compiler,
    analysis: Analysis,
    typed: ir.TypedMaterial,
    label: str,
    scene: Scene,
    default: Counts,
) -> Row:
    lean, full = build(analysis, typed, scene), build(analysis, typed, unspecialised(scene))
    assert lean.plan is not None and full.plan is not None
    rules = tuple(rule for rule in RULES if rule.applies(full.plan, lean.plan))
    return Row(label, scene, _counts(compiler, lean), _counts(compiler, full), default, rules)


def _counts(compiler: Compiler, variant: Variant) -> Counts:
    return compiler.counts(variant.build.shaders.vertex, variant.build.shaders.fragment)


# ---------------------------------------------------------------------------
# Printing
# ---------------------------------------------------------------------------


def materials_table(materials: Sequence[Material]) -> str:
    lines = [
        "| material | " + " | ".join(Counts.COLUMNS) + " |",
        "|---|" + "---:|" * len(Counts.COLUMNS),
    ]
    for m in materials:
        theirs = m.materialx.values() if m.materialx else (None,) * len(Counts.COLUMNS)
        cells = [
            f"{ours} / {'-' if other is None else other}"
            for ours, other in zip(m.default.values(), theirs, strict=True)
        ]
        lines.append(f"| {m.label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def studio() -> Scene:
    """std's Studio (the built-in studio environment, no lights, ACES + sRGB)."""
    source = Source("studio.mat", "")
    analysis = analyse(source, CompileOptions(target=TARGET, scenes=("Studio",)))
    found = [scene for scene in analysis.scenes if scene.name == "Studio"]
    if not found:
        raise SystemExit("std/scenes.mat has no Studio scene")
    return found[0]


def environment_table(paths: Sequence[Path], peer: MaterialX | None, compiler: Compiler) -> str:
    """Each pbr material in std's Studio (image-based light: the cube map,
    EnvironmentMatrix, the folded SH) beside its default build (the seed's one
    light and ambient) and MaterialX's generator for its export (gltf_pbr,
    whose GLSL carries MaterialX's own FIS environment: radiance and
    irradiance maps, their uniforms)."""
    scene = studio()
    lines = [
        "| pbr material | " + " | ".join(Counts.COLUMNS) + " |",
        "|---|" + "---:|" * len(Counts.COLUMNS),
    ]
    for path in paths:
        analysis = analysed(path)
        for typed in analysis.typed:
            if typed is None or typed.ir.shading != "pbr":
                continue
            lit = build(analysis, typed, scene).build.shaders
            default = build(analysis, typed, None).build.shaders
            ours = compiler.counts(lit.vertex, lit.fragment).values()
            base = compiler.counts(default.vertex, default.fragment).values()
            pair = peer.shaders(typed) if peer is not None else None
            theirs = (
                compiler.counts(*pair, relaxed=True).values()
                if pair is not None
                else (None,) * len(ours)
            )
            cells = [
                f"{a} / {b} / {'-' if c is None else c}"
                for a, b, c in zip(ours, base, theirs, strict=True)
            ]
            lines.append(f"| {path.name}: {typed.ir.name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _rule_text(rule: Rule) -> str:
    grows = f" ({', '.join(rule.grows)} may grow)" if rule.grows else ""
    return f"{rule.name}: fewer {rule.column}{grows}"


def rows_table(rows: Sequence[Row]) -> str:
    lines = [
        "| material | scene | " + " | ".join(Counts.COLUMNS) + " | left out (rule) |",
        "|---|---|" + "---:|" * len(Counts.COLUMNS) + "---|",
    ]
    for row in rows:
        cells = [
            f"{lean} / {full}" for _, lean, full in _columns(row.specialised, row.unspecialised)
        ]
        rules = "; ".join(_rule_text(rule) for rule in row.rules) or "nothing (<= only)"
        lines.append(
            f"| {row.material} | {row.scene.name} | " + " | ".join(cells) + f" | {rules} |"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# Ten variants against one
# ---------------------------------------------------------------------------


def variant_time(scenes: Sequence[str], rounds: int) -> float:
    """Median CPU seconds of `matc build --target vulkan --scene S...` of the
    variants source in process (the driver's compile_source: one analysis, a
    variant per scene; no SPIR-V), after one warm-up. CPU time: on the shared
    2-core machine wall time varied by half between runs, CPU time far less."""
    source, _ = variants_source()
    options = CompileOptions(target=TARGET, scenes=tuple(scenes))
    times = []
    for _ in range(rounds + 1):
        fresh = Source(source.path, source.text)
        start = time.process_time()
        compilation = compile_source(fresh, options)
        times.append(time.process_time() - start)
        if len(compilation.builds) != len(scenes):
            shown = "; ".join(f"{d.code} {d.message}" for d in compilation.diagnostics[:3])
            raise SystemExit(f"the variants source did not build: {shown}")
    return statistics.median(times[1:])


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="three materials, few repeats")
    parser.add_argument("--no-materialx", action="store_true", help="leave MaterialX out")
    parser.add_argument("--no-timing", action="store_true", help="leave the variant timing out")
    args = parser.parse_args(argv)
    paths = [EXAMPLES / name for name in QUICK] if args.quick else sorted(EXAMPLES.glob("*.mat"))
    paths = [p for p in paths if p != SCENES]
    only = QUICK_MATERIALS if args.quick else None
    scenes = example_scenes()
    peer = None if args.no_materialx else MaterialX()
    materials, rows = measure(paths, scenes, only, peer, Compiler())
    print("## The default build (no --scene) / MaterialX's GLSL generator\n")
    print(materials_table(materials) + "\n")
    print("## Specialised (--scene S) / unspecialised\n")
    print(rows_table(rows) + "\n")
    print("## Image-based light: Studio / the default build / MaterialX (its FIS environment)\n")
    print(environment_table(paths, peer, Compiler()) + "\n")
    problems = [p for row in rows for p in row.problems()]
    if not args.no_timing:
        rounds = 3 if args.quick else 15
        _, ten = variants_source()
        one = variant_time(ten[:1], rounds)
        many = variant_time(ten, rounds)
        print(f"10 variants {many * 1e3:.1f} ms, 1 variant {one * 1e3:.1f} ms: {many / one:.2f}x")
        print(f"(basic.mat's Stone, vulkan, no SPIR-V; CPU, median of {rounds} warm builds)\n")
    for problem in problems:
        print(f"FAIL {problem}")
    print("PASS" if not problems else f"FAIL: {len(problems)} of the target missed")
    return 1 if problems else 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    sys.exit(main())
