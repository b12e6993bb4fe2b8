"""Scenes and builds the scene-shader tests share (tests/test_scene_shaders*.py):
the example scenes (examples/scenes.mat's), a few more written here (dynamic
fields, HDR, no alpha), and each example material built in each of them
through specialise and the passes."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from conftest import EXAMPLES, example_files

from matc import driver
from matc.driver import CompileOptions, MaterialBuild, load
from matc.ir.scene import Light, Scene, SceneValue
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


# Beyond examples/scenes.mat's: dynamic fields of every width and kind, two
# directional lights (one direction dynamic: lit in tangent space, the vertex
# stage reads it), three (lit in eye space: fewer varyings), an HDR output
# that keeps no alpha.
EXTRA_SCENES = """
scene Dynamic {
    light lamp: point {
        position = dynamic(vec3(0.5, 1, -1)), range = dynamic(8),
        color = dynamic(vec3(1, 0.9, 0.8)), intensity = 3
    }
    light spot: spot {
        position = vec3(-0.5, 0.5, 0), direction = dynamic(vec3(0.2, -0.2, -1)),
        intensity = dynamic(4), cone = dynamic(30), inner = dynamic(10)
    }
    light sun: directional { direction = dynamic(vec3(0, 1, 1)) }
    ambient = dynamic(0.05)
}

scene TwoSuns {
    light sun: directional { direction = dynamic(vec3(0.5, 0.7, 1)), color = #fff4e6 }
    light rim: directional { direction = vec3(-1, 0.2, 0.3), intensity = 0.5 }
    ambient = 0.05
}

scene ThreeSuns {
    light a: directional { direction = vec3(0.5, 0.7, 1) }
    light b: directional { direction = vec3(-1, 0.2, 0.3), intensity = 0.5 }
    light c: directional { direction = vec3(0, -1, 0.5), color = #a6c8ff }
}

scene HdrOpaque {
    light sun: directional { direction = vec3(0.2, 0.3, 1), intensity = 6 }
    ambient = 0.1
    output = hdr(no_alpha)
}
"""


def _scenes() -> dict[str, Scene]:
    """examples/scenes.mat's scenes, then EXTRA_SCENES, from their .mat text."""
    example, problem = load(str(EXAMPLES / "scenes.mat"))
    assert problem is None
    scenes = {}
    for source in (example, Source("extra_scenes.mat", EXTRA_SCENES)):
        analysis = driver.analyse(source)
        assert not analysis.has_errors, analysis.diagnostics
        scenes.update({scene.name: scene for scene in analysis.scenes})
    return scenes


SCENES = _scenes()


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
