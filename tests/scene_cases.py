"""Scenes and builds the scene-shader tests share (tests/test_scene_shaders*.py):
the example scenes (examples/scenes.mat's, written as Scene objects), a few
more (dynamic fields, HDR, no alpha, a point light with a range), and each
example material built in each of them through specialise and the passes."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from conftest import example_files

from matc import driver
from matc.driver import CompileOptions, MaterialBuild, load
from matc.ir.scene import Light, Mesh, Scene, SceneOutput, SceneValue
from matc.passes import optimise
from matc.specialise import specialise
from matc.syntax.source import Source


def light(name: str, kind: str, dynamic: frozenset[str] = frozenset(), **values: object) -> Light:
    """A light with its written fields; those named in `dynamic` are uniforms."""
    written = []
    for field, value in values.items():
        numbers = tuple(value) if isinstance(value, tuple) else (float(value),)  # type: ignore[arg-type]
        written.append((field, SceneValue(numbers, field in dynamic)))
    return Light(name, kind, tuple(written))


SUN_COLOUR = (1.0, 0.957, 0.902)  # #fff4e6
SUN = light("sun", "directional", direction=(0.5, 0.7, 1.0), color=SUN_COLOUR)
AMBIENT = SceneValue((0.1, 0.1, 0.1))
SCENES: dict[str, Scene] = {
    "OneSun": Scene("OneSun", (SUN,)),
    "SunAmbient": Scene("SunAmbient", (SUN,), AMBIENT),
    "TwoLampsSpot": Scene(
        "TwoLampsSpot",
        (
            light("warm", "point", position=(2.5, 1.5, -1.5), color=(1, 0.851, 0.651), intensity=6),
            light(
                "cool",
                "point",
                position=(-2.5, -1.0, -2.0),
                color=(0.651, 0.784, 1.0),
                intensity=4,
                range=6,
            ),
            light(
                "spot",
                "spot",
                position=(0.5, 0.5, 0.0),
                direction=(-0.15, -0.15, -1.0),
                intensity=10,
                cone=16,
                inner=8,
            ),
        ),
    ),
    "Ortho": Scene("Ortho", (SUN,), AMBIENT, camera="orthographic"),
    "NoTangents": Scene("NoTangents", (SUN,), mesh=Mesh(frozenset({"texcoord", "normal"}))),
    # beyond the examples: every kind of field dynamic, HDR, and no alpha
    "Dynamic": Scene(
        "Dynamic",
        (
            light(
                "lamp",
                "point",
                frozenset({"position", "range", "color"}),
                color=(1.0, 0.9, 0.8),
                position=(0.5, 1.0, -1.0),
                range=8,
                intensity=3,
            ),
            light(
                "spot",
                "spot",
                frozenset({"direction", "cone", "inner", "intensity"}),
                position=(-0.5, 0.5, 0.0),
                direction=(0.2, -0.2, -1.0),
                intensity=4,
                cone=30,
                inner=10,
            ),
            light("sun", "directional", frozenset({"direction"}), direction=(0.0, 1.0, 1.0)),
        ),
        SceneValue((0.05, 0.05, 0.05), True),
    ),
    "HdrOpaque": Scene(
        "HdrOpaque",
        (light("sun", "directional", direction=(0.2, 0.3, 1.0), intensity=6),),
        AMBIENT,
        output=SceneOutput(hdr=True, alpha=False),
    ),
}


@cache
def example_builds(scene: str, target: str = "glsl400") -> tuple[tuple[str, MaterialBuild], ...]:
    """Each example material built in SCENES[scene] for `target`."""
    return tuple(
        (f"{path.name}:{b.material.ir.name}", b)
        for path in example_files()
        for b in build_file(path, SCENES[scene], target)
    )


def build_file(path: Path, scene: Scene | None, target: str = "glsl400") -> list[MaterialBuild]:
    """The file's materials through check, specialise (when `scene`), the
    passes and the backend: what `matc build --scene` writes."""
    source, problem = load(str(path))
    assert problem is None
    return build_source(source, scene, target)


def build_source(
    source: Source, scene: Scene | None, target: str = "glsl400"
) -> list[MaterialBuild]:
    """build_file's builds of a source text."""
    analysis = driver.analyse(source, CompileOptions(target=target))
    assert not analysis.has_errors, analysis.diagnostics
    builds = []
    for typed in analysis.typed:
        assert typed is not None
        if scene is None:
            builds.append(driver._build(optimise(typed), analysis.sources, target))
            continue
        specialised = specialise(typed, scene)
        assert specialised.ok, specialised.diagnostics
        lean = optimise(specialised.material)
        builds.append(driver._build(lean, analysis.sources, target, plan=specialised.plan))
    return builds
