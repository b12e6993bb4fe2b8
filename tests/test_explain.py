"""`matc explain`: what a material's shaders leave out in each scene, and why
(the material's reasons and the scene's), as stable text (a golden) and JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from matc.cli import main
from matc.cli.explain import explain, render_json, render_text
from matc.driver import analyse
from matc.ir.scene import Light, Mesh, Scene, SceneOutput, SceneValue
from matc.syntax.source import Source

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden" / "explain"
TEXT = """material Brick {
    shading blinn_phong
    blend masked(0.5)
    param tint: vec3 = vec3(1, 0.5, 0.2)
    shine = 16 + 16
    unused = 3
    output {
        color = tint
        specular = vec3(0.5)
        shininess = shine
        alpha = texcoord().x
    }
}
"""
SCENES = (
    Scene("OneSun", (Light("sun", "directional", ()),)),
    Scene("Ambient", ambient=SceneValue((0.05,) * 3)),
    Scene(
        "Ortho",
        (Light("lamp", "point", ()),),
        camera="orthographic",
        mesh=Mesh(frozenset({"normal"})),
        output=SceneOutput(alpha=False),
    ),
    Scene("NoUv", (Light("sun", "directional", ()),), mesh=Mesh(frozenset({"normal"}))),
)


def _explained() -> tuple[Source, list[object]]:
    source = Source("brick.mat", TEXT)
    analysis = analyse(source)
    material = analysis.typed[0]
    assert material is not None
    return source, [explain(material, SCENES)]


def test_text_is_the_golden(update_golden: bool) -> None:
    source, explanations = _explained()
    text = render_text(source, explanations)  # type: ignore[arg-type]
    golden = GOLDEN / "brick.txt"
    if update_golden:
        golden.parent.mkdir(exist_ok=True)
        golden.write_text(text)
    assert text == golden.read_text()


def test_text_names_each_reason() -> None:
    source, explanations = _explained()
    text = render_text(source, explanations)  # type: ignore[arg-type]
    assert "brick.mat:6:5: binding unused: the output does not read it" in text
    # the scene's reasons, at the field and the nodes only it read
    assert "brick.mat:9:9: field specular: scene Ambient: there are no lights" in text
    assert "brick.mat:5:5: binding shine: scene Ambient: it feeds only shininess" in text
    assert "the per-point view vector: scene Ortho's camera is orthographic" in text
    assert "brick.mat:11:17: error[E065]: texcoord() reads the mesh's texture" in text
    # without alpha the texcoord is not read: Ortho's mesh lacks it and is fine
    ortho = text.split("left out in scene Ortho")[1].split("left out in scene NoUv")[0]
    assert "E065" not in ortho and "field alpha" in ortho


def test_json_carries_the_plan_and_locations() -> None:
    source, explanations = _explained()
    data = json.loads(render_json(source, explanations))  # type: ignore[arg-type]
    (brick,) = data
    assert brick["material"] == "Brick"
    scenes = {s["scene"]: s for s in brick["scenes"]}
    assert scenes["Ortho"]["plan"]["view"] == "constant"
    assert scenes["Ortho"]["plan"]["lights"] == ["lamp: point"]
    assert scenes["NoUv"]["errors"] == ["E065"]
    field = next(o for o in scenes["Ambient"]["left_out"] if o["subject"] == "field specular")
    assert (field["file"], field["line"], field["column"]) == ("brick.mat", 9, 9)
    inputs = [o for o in scenes["Ambient"]["left_out"] if "file" not in o]
    assert {"the view vector", "directional lights"} <= {o["subject"] for o in inputs}


# ---- the command, end to end from .mat text ----

FILE = (
    TEXT
    + """
scene Dim {
    ambient = 0.05
}

scene Bare {
    light sun: directional { direction = vec3(0, 0, 1) }
    mesh = attributes(normal)
}
"""
)


def _run(tmp_path: Path, capsys: pytest.CaptureFixture[str], *flags: str) -> tuple[int, str, str]:
    path = tmp_path / "brick.mat"
    path.write_text(FILE)
    status = main(["explain", str(path), *flags])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_the_command_explains_every_scene_of_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, err = _run(tmp_path, capsys)
    assert status == 1  # Bare's mesh has no texcoord, which alpha reads: E065
    assert "error[E065]: texcoord() reads the mesh's texture coordinates" in err
    assert "left out in scene Dim (" in out and "left out in scene Bare (" in out
    assert "brick.mat:10:9: field shininess: scene Dim: there are no lights" in out


def test_the_command_takes_scenes_by_name_and_the_standard_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, err = _run(tmp_path, capsys, "--scene", "Dim", "--scene", "Default")
    assert status == 0 and "error" not in err  # W001 for the unused binding only
    scenes = [line for line in out.splitlines() if line.startswith("  left out in scene")]
    assert [line.split()[4] for line in scenes] == ["Dim", "Default"]
    assert "std/scenes.mat" in scenes[1]


def test_an_unknown_scene_is_e056(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = _run(tmp_path, capsys, "--scene", "Dimm")
    assert status == 1 and out == ""
    assert "error[E056]: --scene Dimm: no scene of that name" in err
    assert "did you mean 'Dim'" in err


def test_the_command_writes_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _run(tmp_path, capsys, "--scene", "Dim", "--json")
    assert status == 0
    (brick,) = json.loads(out)
    (dim,) = brick["scenes"]
    assert dim["scene"] == "Dim" and dim["plan"]["ambient"] is True
    assert {"field specular", "binding shine"} <= {o["subject"] for o in dim["left_out"]}


def test_a_material_with_errors_is_not_explained(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "broken.mat"
    path.write_text("material B { output { color = wod } }\nscene Dim { ambient = 0.1 }\n")
    assert main(["explain", str(path)]) == 1
    out = capsys.readouterr()
    assert out.out == "" and "error[E012]" in out.err


def test_explain_in_the_studio_says_whom_its_environment_lights(
    capsys: pytest.CaptureFixture[str],
) -> None:
    examples = HERE.parent / "examples"
    assert main(["explain", str(examples / "basic.mat"), "--scene", "Studio"]) == 0
    out = capsys.readouterr().out
    assert "the environment: scene Studio's environment: the material is blinn_phong" in out
    assert main(["explain", str(examples / "pbr.mat"), "--scene", "Studio"]) == 0
    out = capsys.readouterr().out
    assert "the environment" not in out  # it lights both pbr materials
    assert "field " not in out  # nothing lit is left out
