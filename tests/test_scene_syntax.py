"""Scene blocks (issue 15): their syntax, what resolve makes of them
(`matc.ir.scene.Scene`), their diagnostics beyond the one golden case per code
(tests/diagnostics/scenes/), fmt, and scenes imported from other files."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from strategies import mutated, scene_files

from matc.cli import main
from matc.diagnostics import CODES
from matc.driver import Analysis, analyse
from matc.ir.scene import DEFAULT_MESH, LIGHT_KINDS, Scene
from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

TWO_LAMPS = """\
scene TwoLamps {
    light a: point { position = vec3(2, 1, 2) * 2, color = #ff0000, intensity = 5 }
    light b: spot {
        position = vec3(-2, 2, 1)
        direction = vec3(1, -1, 0)
        cone = 30
        inner = 10 + 10
    }
    dynamic light sun: directional { direction = vec3(0.3, 0.8, 0.5) }
    ambient = dynamic(0.05)
    camera = orthographic
    mesh = attributes(texcoord, normal)
    output = hdr(no_alpha)
}

material M {
    light = 0.5
    mesh = light * 2
    output { color = vec3(mesh) }
}
"""


def _analyse(text: str, path: str = "s.mat") -> Analysis:
    return analyse(Source(path, text))


def _codes(text: str) -> list[str]:
    return [d.code for d in _analyse(text).diagnostics]


def _scene(text: str, name: str) -> Scene:
    analysis = _analyse(text)
    assert not analysis.has_errors, analysis.diagnostics
    return next(s for s in analysis.scenes if s.name == name)


# ---- syntax ----


def test_a_scene_parses_into_lights_and_settings() -> None:
    parsed = parse(Source("s.mat", TWO_LAMPS))
    assert not parsed.diagnostics
    scene = parsed.tree.scenes[0]
    lights = [s for s in scene.statements if isinstance(s, ast.SceneLight)]
    settings_ = [s for s in scene.statements if isinstance(s, ast.Field)]
    assert [(tuple(w.text for w in light.words), light.name.text) for light in lights] == [
        (("light",), "a"),
        (("light",), "b"),
        (("dynamic", "light"), "sun"),
    ]
    assert [len(light.fields) for light in lights] == [3, 4, 1]  # commas or none
    assert [s.name.text for s in settings_] == ["ambient", "camera", "mesh", "output"]
    assert TWO_LAMPS[settings_[-1].span.start : settings_[-1].span.end] == "output = hdr(no_alpha)"


def test_only_scene_is_a_keyword() -> None:
    """`light`, `mesh`, `camera`, `ambient`, `dynamic` stay names in materials."""
    text = "material M {\n    light = 1\n    camera = light\n    ambient = camera\n"
    text += "    dynamic = ambient\n    output { color = vec3(dynamic) }\n}\n"
    assert _codes(text) == []
    assert _codes("material M { scene = 1 output { color = vec3(1) } }")[0] == "E001"


# ---- resolve ----


def test_values_are_folded_constants() -> None:
    scene = _scene(TWO_LAMPS, "TwoLamps")
    a, b, sun = scene.lights
    assert (a.name, a.kind) == ("a", "point")
    assert a.get("position").value == (4.0, 2.0, 4.0)
    assert a.get("color").value == (1.0, 0.0, 0.0)
    assert a.get("intensity").value == (5.0,) and not a.dynamic
    assert a.get("range").value == LIGHT_KINDS["point"].fields[3].default  # unwritten: default
    assert b.get("inner").value == (20.0,) and b.get("cone").value == (30.0,)
    assert scene.ambient.value == (0.05, 0.05, 0.05) and scene.ambient.dynamic  # a float is grey
    assert scene.camera == "orthographic"
    assert scene.mesh.attributes == frozenset({"texcoord", "normal"})
    assert scene.output.hdr and not scene.output.alpha


def test_a_dynamic_light_makes_every_field_a_uniform() -> None:
    sun = _scene(TWO_LAMPS, "TwoLamps").lights[2]
    assert [name for name, _ in sun.values] == ["direction", "color", "intensity"]
    assert all(value.dynamic for _, value in sun.values)
    assert sun.get("color").value == (1.0, 1.0, 1.0)


def test_one_dynamic_field() -> None:
    text = "scene S { light a: point { intensity = dynamic(2), color = #ffffff } }"
    light = _scene(text, "S").lights[0]
    assert light.get("intensity").dynamic and not light.get("color").dynamic
    assert light.dynamic


def test_defaults_of_an_empty_scene() -> None:
    scene = _scene("scene Empty {}", "Empty")
    assert scene == Scene("Empty", span=scene.span, source_dir=scene.source_dir)
    assert scene.mesh.attributes == DEFAULT_MESH and scene.output.alpha


def test_a_mesh_file_is_kept_as_a_path(tmp_path: Path) -> None:
    path = tmp_path / "s.mat"
    text = 'scene S { mesh = "model.glb" }'
    scene = next(s for s in analyse(Source(str(path), text)).scenes)
    assert scene.mesh.path == "model.glb" and scene.source_dir == str(tmp_path)


def test_values_call_custom_nodes() -> None:
    text = "node twice(x: float) -> float { return x * 2 }\n"
    text += "scene S { light a: point { intensity = twice(3) } }\n"
    assert _scene(text, "S").lights[0].get("intensity").value == (6.0,)


def test_a_file_of_scenes_only_checks_clean(tmp_path: Path) -> None:
    path = tmp_path / "scenes.mat"
    path.write_text("scene S {}\n")
    assert main(["check", str(path)]) == 0


# ---- diagnostics (one golden case per code in tests/diagnostics/scenes/) ----


@pytest.mark.parametrize(
    ("text", "code"),
    [
        ("scene S {}\nscene S {}", "E052"),
        ("scene S { ambient = 1 ambient = 2 }", "E052"),
        ("scene S { light a: point { intensity = 1, intensity = 2 } }", "E052"),
        ("scene S { ambient = dynamic(1, 2) }", "E057"),
        ("scene S { mesh = dynamic(attributes(normal)) }", "E057"),
        ("scene S { light a: point { intensity = 2 * dynamic(1) } }", "E057"),
        ("scene S { ambient = dynamic(dynamic(1)) }", "E057"),
        ("scene S { light a: point { intensity = 1e38 * 10 } }", "E050"),
        ("scene S { mesh = normal }", "E055"),
        ("scene S { mesh = attributes(normal, tangents) }", "E055"),
        ("scene S { output = ldrr }", "E055"),
        ("scene S { output = ldr(alpha) }", "E055"),
        ("scene S { camera = 1 }", "E055"),
        ("scene S { ambient = vec2(1, 1) }", "E049"),
        ("scene S { ambient = -1 }", "E050"),
        ("scene S { light a: point { color = vec3(1, -1, 0) } }", "E050"),
        ("scene S { dynamc light a: point {} }", "E053"),
        ("scene S { light a: spot { inner = 50 } }", "E051"),  # cone's default is 45
        ("scene S { light a: point { intensity = param_x } }", "E012"),
    ],
)
def test_bad_scenes(text: str, code: str) -> None:
    assert _codes(text) == [code]


def test_messages_say_what_to_write() -> None:
    (diagnostic,) = _analyse("scene S { dynamc light a: point {} }").diagnostics
    assert diagnostic.suggestion == "dynamic" and "'dynamic'" in diagnostic.message
    (diagnostic,) = _analyse("scene S { light a: spot { inner = 50 } }").diagnostics
    assert "inner cone (50 degrees)" in diagnostic.message


def test_a_broken_light_recovers_and_the_rest_resolves() -> None:
    text = "scene S {\n    light a point { position = vec3(1, 2, 3) }\n"
    text += "    light b: spot { cone = 30 }\n    camera = orthographic\n}\n"
    analysis = _analyse(text)
    assert [d.code for d in analysis.diagnostics] == ["E001"]
    (scene,) = analysis.scenes
    assert [light.name for light in scene.lights] == ["b"] and scene.camera == "orthographic"


# ---- imports ----


def _write(folder: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder / "main.mat"


def _program(folder: Path) -> Analysis:
    main_file = folder / "main.mat"
    return analyse(Source(str(main_file), main_file.read_text()))


MATERIAL = "material M { output { color = vec3(1) } }\n"


def test_imported_scenes_are_visible_but_not_their_imports(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "main.mat": 'import "lamps.mat"\nscene Own {}\n' + MATERIAL,
            "lamps.mat": 'import "far.mat"\nscene Lamp { light a: point {} }\n',
            "far.mat": "scene Far {}\n",
        },
    )
    analysis = _program(tmp_path)
    assert not analysis.diagnostics
    assert [s.name for s in analysis.scenes] == ["Own", "Lamp"]
    assert analysis.scenes[1].source_dir == str(tmp_path)


def test_a_scene_clash_between_imports_is_reported_at_the_import(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "main.mat": 'import "a.mat"\nimport "b.mat"\n' + MATERIAL,
            "a.mat": "scene Lamp {}\n",
            "b.mat": "scene Lamp {}\n",
        },
    )
    (diagnostic,) = _program(tmp_path).diagnostics
    assert diagnostic.code == "E052" and "import" in diagnostic.message
    text = (tmp_path / "main.mat").read_text()
    assert text[diagnostic.span.start : diagnostic.span.end] == 'import "b.mat"'


def test_a_local_scene_named_like_an_imported_one(tmp_path: Path) -> None:
    _write(tmp_path, {"main.mat": 'import "a.mat"\nscene Lamp {}\n' + MATERIAL})
    (tmp_path / "a.mat").write_text("scene Lamp {}\n")
    (diagnostic,) = _program(tmp_path).diagnostics
    assert diagnostic.code == "E052"


def test_errors_in_an_imported_scene_name_the_import(tmp_path: Path) -> None:
    _write(tmp_path, {"main.mat": 'import "a.mat"\n' + MATERIAL})
    (tmp_path / "a.mat").write_text("scene Lamp { camera = fisheye }\n")
    (diagnostic,) = _program(tmp_path).diagnostics
    assert diagnostic.code == "E055"
    assert [r.message for r in diagnostic.related] == ["imported here"]


# ---- fmt ----


def test_fmt_writes_the_canonical_scene() -> None:
    text = "scene S{light a:point{position=vec3(1,2,3) intensity=2,}\n"
    text += "output=ldr  ambient = 0.1}\n"
    assert format_file(parse(Source("s.mat", text)).tree, text) == (
        "scene S {\n"
        "    light a: point { position = vec3(1, 2, 3), intensity = 2 }\n"
        "    output = ldr\n"
        "    ambient = 0.1\n"
        "}\n"
    )


def test_fmt_keeps_comments_inside_a_light() -> None:
    text = "scene S {\n    light a: point {\n        position = vec3(1, 2, 3),  // above\n"
    text += "        intensity = 2\n    }\n}\n"
    assert format_file(parse(Source("s.mat", text)).tree, text) == text.replace(",  //", "  //")


@settings(max_examples=100, deadline=None, derandomize=True)
@given(text=scene_files())
def test_fmt_of_scenes_keeps_the_tree_and_is_idempotent(text: str) -> None:
    tree = parse(Source("s.mat", text)).tree
    formatted = format_file(tree, text)
    again = parse(Source("s.mat", formatted))
    assert not again.diagnostics and again.tree == tree
    assert [c.text.strip() for c in again.tree.comments] == [c.text.strip() for c in tree.comments]
    assert format_file(again.tree, formatted) == formatted


def test_the_standard_default_scene_is_the_seed_s() -> None:
    """std/scenes.mat's Default and matc.scene.UNSET (what the seed's uniforms
    start at) say the same: one dynamic white light towards (0, 0, 1),
    intensity 1, ambient 0.2 of its colour."""
    from matc.imports import std_directory
    from matc.scene import UNSET

    path = Path(std_directory()) / "scenes.mat"
    (default,) = [
        s for s in analyse(Source(str(path), path.read_text())).scenes if s.name == "Default"
    ]
    (sun,) = default.lights
    assert sun.kind == "directional" and all(value.dynamic for _, value in sun.values)
    assert sun.get("direction").value == UNSET.light.direction
    assert sun.get("color").value == UNSET.light.color
    assert sun.get("intensity").value == (UNSET.light.diffuse,)
    ambient = tuple(UNSET.ambient.intensity * c for c in UNSET.light.color)
    assert default.ambient.value == ambient and default.ambient.dynamic


@settings(max_examples=100, deadline=None, derandomize=True)
@given(data=mutated(scene_files()))
def test_any_scene_text_gives_diagnostics_never_a_traceback(data: bytes) -> None:
    """Random scene blocks (most of them wrong: misspelt words, unknown kinds and
    fields, non-constants, dynamic settings), damaged or not, resolve to
    diagnostics of known codes; each resolved light has only its kind's fields."""
    analysis = _analyse(data.decode("utf-8", errors="replace"))
    assert {d.code for d in analysis.diagnostics} <= set(CODES)
    for scene in analysis.scenes:
        for light in scene.lights:
            names = {f.name for f in LIGHT_KINDS[light.kind].fields}
            assert {name for name, _ in light.values} <= names
