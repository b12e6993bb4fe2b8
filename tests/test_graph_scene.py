"""`matc graph --scene S`: the nodes S's shaders leave out greyed (DOT: class
scene-unused, faded, a legend line naming the scene), and in the JSON each
such node and main-node port flagged `in_scene: false` under the material's
`scene`; without --scene the output is as before (test_graph's goldens)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from matc.cli import main
from matc.driver import analyse
from matc.graph.build import analysis_graph
from matc.graph.json_io import from_json, to_json
from matc.syntax.source import Source

TEXT = """material Brick {
    param tint: vec3 = vec3(1, 0.5, 0.2)
    shine = 16 + 16
    output {
        color = tint
        specular = vec3(0.5)
        shininess = shine
    }
}

scene Sun {
    light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
}

scene Dim {
    ambient = 0.05
}
"""


@pytest.fixture
def brick(tmp_path: Path) -> Path:
    path = tmp_path / "brick.mat"
    path.write_text(TEXT)
    return path


def _graph(brick: Path, capsys: pytest.CaptureFixture[str], *flags: str) -> dict[str, object]:
    assert main(["graph", str(brick), "-o", "-", "--format", "json", *flags]) == 0
    data: dict[str, object] = json.loads(capsys.readouterr().out)
    return data


def test_json_flags_what_the_scene_leaves_out(
    brick: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (material,) = _graph(brick, capsys, "--scene", "Dim")["materials"]  # type: ignore[misc]
    assert material["scene"] == "Dim"
    flags = {n["id"]: n.get("in_scene", True) for n in material["nodes"]}
    assert flags["Brick.shine"] is False and flags["Brick.tint"] is True
    assert all(n["live"] for n in material["nodes"])  # the material's own liveness is kept
    main_node = next(n for n in material["nodes"] if n["kind"] == "output")
    ports = {p["port"]: p.get("in_scene", True) for p in main_node["inputs"]}
    assert ports == {
        "color": True, "specular": False, "shininess": False, "normal": True, "alpha": True,
    }  # fmt: skip


def test_a_scene_that_needs_everything_flags_nothing(
    brick: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with_sun = _graph(brick, capsys, "--scene", "Sun")
    plain = _graph(brick, capsys)
    (material,) = with_sun["materials"]  # type: ignore[misc]
    assert material.pop("scene") == "Sun"
    assert with_sun == plain  # no in_scene anywhere
    assert "in_scene" not in json.dumps(plain)


def test_dot_greys_and_names_the_scene(brick: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["graph", str(brick), "-o", "-", "--format", "dot", "--scene", "Dim"]) == 0
    dot = capsys.readouterr().out
    assert "in scene Dim: greyed nodes are not needed" in dot
    shine = next(line for line in dot.splitlines() if line.startswith('    "Brick.shine" ['))
    assert 'class="matc-node scene-unused kind-add"' in shine
    assert "not needed in scene Dim" in shine and "66" in shine  # faded
    tint = next(line for line in dot.splitlines() if line.startswith('    "Brick.tint" ['))
    assert "matc-node live" in tint
    assert "(not in Dim)" in dot  # the main node's specular and shininess
    assert main(["graph", str(brick), "-o", "-", "--format", "dot"]) == 0
    assert "scene" not in capsys.readouterr().out


def test_an_unknown_scene_is_e056(brick: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["graph", str(brick), "-o", "-", "--format", "json", "--scene", "Moon"]) == 1
    err = capsys.readouterr().err
    assert "error[E056]: --scene Moon: no scene of that name" in err


def test_the_json_reads_back(brick: Path) -> None:
    analysis = analyse(Source(str(brick), TEXT))
    graph = analysis_graph(analysis, "brick.mat", analysis.scenes[1])
    text = to_json(graph)
    back = from_json(text)
    assert [n.id for n in back.materials[0].nodes] == [n.id for n in graph.materials[0].nodes]


def test_what_an_expanded_call_holds_is_greyed_too(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "called.mat"
    path.write_text(
        "node Double(x: float) -> float {\n    twice = x * 2\n    return twice\n}\n"
        "material M {\n    output {\n        color = vec3(0.5)\n"
        "        shininess = Double(8)\n        specular = vec3(0.5)\n    }\n}\n"
        "scene Dim {\n    ambient = 0.05\n}\n"
    )
    flags = ["-o", "-", "--format", "dot", "--scene", "Dim", "--expand-all"]
    assert main(["graph", str(path), *flags]) == 0
    dot = capsys.readouterr().out
    twice = next(line for line in dot.splitlines() if '/twice" [' in line)
    assert "scene-unused" in twice


LIT = """material Chrome {
    shading pbr
    output {
        base_color = vec3(0.9)
        roughness = 0.3
    }
}

material Clay {
    output { color = vec3(0.8) }
}

scene Studio2 {
    environment: studio { rotation = dynamic(30) }
    light sun: directional { direction = vec3(0, 1, 0) }
}
"""


def test_a_scenes_environment_is_an_input_of_the_pbr_main_node(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Drawn for a scene whose plan lights a pbr material with its environment:
    the environment (its source and fields) in the JSON and as a node wired to
    the main node's `environment` row; blinn_phong ignores it, and without
    --scene nothing changes."""
    path = tmp_path / "lit.mat"
    path.write_text(LIT)
    chrome, clay = _graph(path, capsys, "--scene", "Studio2")["materials"]  # type: ignore[misc]
    assert chrome["environment"] == {
        "source": "studio",
        "fields": [
            {"name": "intensity", "value": 1.0, "dynamic": False},
            {"name": "rotation", "value": 30.0, "dynamic": True},
        ],
    }
    assert "environment" not in clay  # blinn_phong: the plan has no environment
    plain = _graph(path, capsys)["materials"]  # type: ignore[index]
    assert not any("environment" in m for m in plain)  # type: ignore[attr-defined]
    assert main(["graph", str(path), "-o", "-", "--format", "dot", "--scene", "Studio2"]) == 0
    dot = capsys.readouterr().out
    node = next(line for line in dot.splitlines() if line.startswith('    "Chrome/environment" ['))
    assert "kind-environment" in node and "rotation = 30 (dynamic)" in node
    assert '"Chrome/environment":out_value -> "Chrome.output":in_environment' in dot
    assert '<TD PORT="in_environment">' in dot and '"Clay/environment"' not in dot
    analysis = analyse(Source(str(path), LIT))
    (studio,) = analysis.scenes
    back = from_json(to_json(analysis_graph(analysis, "lit.mat", studio)))  # import ignores it
    assert [m.name for m in back.materials] == ["Chrome", "Clay"]
