"""A scene's environment, exposure and output stage (issue 15): their syntax
(`environment: SOURCE { ... }`, braces optional, `dynamic environment`,
`exposure = ...`, `output = ldr(TONEMAP, ENCODING)`), what resolve makes of
them (ir.scene's Environment, Scene.exposure, SceneOutput.stage), the file
checks of an environment file (E068: a .mat is untrusted) and the codes beyond
their golden cases (E067-E072)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from matc.driver import Analysis, analyse
from matc.ir.scene import ENVIRONMENT_FIELDS, Scene, SceneValue
from matc.ir.shading import OutputStage
from matc.syntax import parser_fast, parser_lark
from matc.syntax import tree as ast
from matc.syntax.lexer import lex
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

STUDIO = """\
scene Studio {
    environment: studio { intensity = 1, rotation = 30 }
    light sun: directional { direction = vec3(0.3, 0.8, 0.5), intensity = 2 }
    exposure = dynamic(0)
    output = ldr(aces, srgb)
}

scene Sky {
    dynamic environment: "sky.hdr"
    output = hdr(no_alpha)
}

material M {
    environment = 0.5
    exposure = environment * 2
    output {
        color = vec3(exposure)
    }
}
"""


def _analyse(text: str, path: str) -> Analysis:
    return analyse(Source(path, text))


def _scene(analysis: Analysis, name: str) -> Scene:
    assert not analysis.has_errors, analysis.diagnostics
    return next(s for s in analysis.scenes if s.name == name)


def _codes(text: str, path: str) -> list[str]:
    return [d.code for d in _analyse(text, path).diagnostics]


@pytest.fixture
def project(tmp_path: Path) -> Path:
    (tmp_path / "sky.hdr").write_bytes(b"#?RADIANCE\n")
    return tmp_path


# ---- syntax ----


def test_the_environment_is_one_statement_with_lights_both_parsers_alike() -> None:
    tokens = lex(STUDIO).tokens
    fast = parser_fast.parse_fast(tokens)
    assert fast is not None and fast == parser_lark.build_with_lark(tokens)
    studio, sky = (item for item in fast if isinstance(item, ast.Scene))
    environment = studio.statements[0]
    assert isinstance(environment, ast.SceneLight)
    assert (environment.words, environment.name.text) == ((), "environment")
    assert isinstance(environment.kind, ast.Ident) and environment.kind.text == "studio"
    assert environment.braces
    file = sky.statements[0]
    assert isinstance(file, ast.SceneLight)
    assert [w.text for w in file.words] == ["dynamic"]
    assert isinstance(file.kind, ast.String) and file.kind.value == "sky.hdr"
    assert not file.braces and file.span.end == file.kind.span.end


def test_fmt_keeps_the_braces_as_written_and_is_idempotent() -> None:
    text = 'scene S {\n    environment:   "sky.hdr"\n    light a: point {}\n}\n'
    parsed = parse(Source("s.mat", text))
    once = format_file(parsed.tree, text)
    assert once == 'scene S {\n    environment: "sky.hdr"\n    light a: point {}\n}\n'
    assert format_file(parse(Source("s.mat", once)).tree, once) == once
    assert format_file(parse(Source("s.mat", STUDIO)).tree, STUDIO) == STUDIO


def test_an_unclosed_scene_is_a_diagnostic_not_a_traceback() -> None:
    # The fast path looked one token past the end (IndexError) at `scene A {`.
    assert parser_fast.parse_fast(lex("scene A {").tokens) is None
    assert parse(Source("s.mat", "scene A {")).diagnostics


# ---- resolve ----


def test_the_studio_scene_resolves_to_its_environment_exposure_and_stage(project: Path) -> None:
    analysis = _analyse(STUDIO, str(project / "s.mat"))
    studio = _scene(analysis, "Studio")
    assert studio.environment is not None
    assert studio.environment.source == "studio" and not studio.environment.is_file
    assert studio.environment.get("intensity").value == (1.0,)
    assert studio.environment.get("rotation").value == (30.0,)
    assert studio.exposure.value == (0.0,) and studio.exposure.dynamic
    assert studio.output.stage == OutputStage("aces", "srgb")
    assert not studio.output.hdr and studio.output.alpha
    sky = _scene(analysis, "Sky")
    assert sky.environment is not None and sky.environment.source == "sky.hdr"
    for spec in ENVIRONMENT_FIELDS:  # dynamic environment: every field a uniform
        assert sky.environment.get(spec.name).value == spec.default
        assert sky.environment.get(spec.name).dynamic
    assert sky.environment.is_file and sky.source_dir == str(project)
    assert sky.output.hdr and not sky.output.alpha and sky.output.stage == OutputStage()
    assert sky.exposure == SceneValue((0.0,))  # not written: a constant 0


def test_output_options_in_any_order(project: Path) -> None:
    text = "scene S {\n    output = ldr(no_alpha, srgb, neutral)\n}\n"
    scene = _scene(_analyse(text, str(project / "s.mat")), "S")
    assert scene.output.stage == OutputStage("neutral", "srgb") and not scene.output.alpha
    text = "scene S {\n    output = ldr(srgb)\n    exposure = -1.5 * 2\n}\n"
    scene = _scene(_analyse(text, str(project / "s.mat")), "S")
    assert scene.output.stage == OutputStage(None, "srgb")
    assert scene.exposure == SceneValue((-3.0,), False, scene.exposure.span)


def test_values_fold_to_their_own_fields_whatever_the_statement_order(project: Path) -> None:
    # Regression: the folded values were matched to the fields by list order,
    # which the resolver's binding order is not: an ambient written before a
    # light took the light's intensity and the light the ambient.
    text = (
        "scene Lamp {\n    ambient = 0.1\n    exposure = 2\n"
        "    environment: studio { rotation = 45 }\n"
        "    light a: point { position = vec3(1, 2, 3), intensity = 5 }\n}\n"
    )
    scene = _scene(_analyse(text, str(project / "s.mat")), "Lamp")
    assert scene.ambient.value == (0.1, 0.1, 0.1)
    assert scene.exposure.value == (2.0,)
    assert scene.lights[0].get("position").value == (1.0, 2.0, 3.0)
    assert scene.lights[0].get("intensity").value == (5.0,)
    assert scene.environment is not None
    assert scene.environment.get("rotation").value == (45.0,)


def test_a_dynamic_field_of_the_environment_is_a_uniform(project: Path) -> None:
    text = "scene S {\n    environment: studio { intensity = dynamic(2) }\n}\n"
    environment = _scene(_analyse(text, str(project / "s.mat")), "S").environment
    assert environment is not None
    assert environment.get("intensity").value == (2.0,) and environment.get("intensity").dynamic
    assert not environment.get("rotation").dynamic


def test_the_file_is_relative_to_the_file_that_writes_the_scene(project: Path) -> None:
    (project / "scenes").mkdir()
    (project / "scenes" / "far.hdr").write_bytes(b"#?RADIANCE\n")
    (project / "scenes" / "lit.mat").write_text('scene Far {\n    environment: "far.hdr"\n}\n')
    text = 'import "scenes/lit.mat"\nmaterial M {\n    output { color = vec3(1) }\n}\n'
    far = _scene(_analyse(text, str(project / "main.mat")), "Far")
    assert far.environment is not None and far.environment.source == "far.hdr"
    assert far.source_dir == str(project / "scenes")


@pytest.mark.parametrize(
    ("written", "message"),
    [
        ('"nothing.hdr"', "no environment file 'nothing.hdr'"),
        ('"sky.png"', "is not an environment file matc reads"),
        ('"folder.hdr"', "is a folder"),
        ('"../outside.hdr"', "lies outside the project"),
        ('"/etc/hosts.hdr"', "lies outside the project"),
        ('"link.hdr"', "lies outside the project"),  # a symlink out of the project
        ('"pipe.hdr"', "is not a regular file"),
        ('"device.exr"', "lies outside the project"),  # a symlink to /dev/zero
    ],
)
def test_an_environment_file_that_may_not_be_read_is_e068(
    tmp_path: Path, written: str, message: str
) -> None:
    project = tmp_path / "project"
    project.mkdir()
    (project / "folder.hdr").mkdir()
    (tmp_path / "outside.hdr").write_bytes(b"#?RADIANCE\n")
    (project / "link.hdr").symlink_to(tmp_path / "outside.hdr")
    os.mkfifo(project / "pipe.hdr")  # reading a pipe would hang the build
    (project / "device.exr").symlink_to("/dev/zero")  # reading it would never end
    text = f"scene S {{\n    environment: {written}\n}}\n"
    (diagnostic,) = _analyse(text, str(project / "s.mat")).diagnostics
    assert diagnostic.code == "E068" and message in diagnostic.message
    assert text[diagnostic.span.start : diagnostic.span.end] == written


def test_a_missing_file_suggests_the_closest_of_a_known_suffix(project: Path) -> None:
    text = 'scene S {\n    environment: "skyy.hdr"\n}\n'
    (diagnostic,) = _analyse(text, str(project / "s.mat")).diagnostics
    assert diagnostic.code == "E068" and diagnostic.suggestion == '"sky.hdr"'


@pytest.mark.parametrize(
    ("body", "codes"),
    [
        ("environment: studio { intensity = 1e30, rotation = -360 }", []),  # the edges
        ("environment: studio { intensity = 0 }\n    exposure = -1e30", []),
        ("environment: studoi", ["E067"]),
        ("environment: studio { intensity = -1 }", ["E050"]),
        ("environment: studio { rotation = 400 }", ["E050"]),
        ("environment: studio { intensity = vec3(1) }", ["E049"]),
        ("environment: studio { intensity = 1, intensity = 2 }", ["E052"]),
        ("environment: studio { rotaton = 1 }", ["E069"]),
        ("environment: studio\n    environment: studio", ["E071"]),
        ("environment = studio", ["E072"]),
        ("dynamc environment: studio", ["E053", "E046"]),
        ("enviroment: studio", ["E053", "E046"]),
        ('light a: "sky.hdr"', ["E046"]),
        ("output = hdr(aces)", ["E070"]),
        ("output = hdr(no_alpha, srgb)", ["E070"]),
        ("output = ldr(srgb, srgb)", ["E071"]),
        ("output = ldr(no_alpha, no_alpha)", ["E071"]),
        ("output = ldr(acse)", ["E055"]),
        ("exposure = vec3(1)", ["E049"]),
        ("exposure = 1e30 * 1e30", ["E050"]),
        ("exposure = dynamic(texcoord().x)", ["E054"]),
        ("camera = dynamic(orthographic)", ["E057"]),
    ],
)
def test_what_is_wrong_in_an_environment_or_output_is_reported(
    project: Path, body: str, codes: list[str]
) -> None:
    assert _codes(f"scene S {{\n    {body}\n}}\n", str(project / "s.mat")) == codes


def test_a_light_named_environment_is_still_a_light(project: Path) -> None:
    text = "scene S {\n    light environment: point { intensity = 2 }\n}\n"
    scene = _scene(_analyse(text, str(project / "s.mat")), "S")
    assert scene.environment is None and scene.lights[0].name == "environment"


def test_the_standard_studio_scenes() -> None:
    text = 'import "std/scenes.mat"\nmaterial M {\n    output { color = vec3(1) }\n}\n'
    analysis = _analyse(text, "m.mat")
    for name, lights in (("Studio", 0), ("StudioSun", 1)):
        scene = _scene(analysis, name)
        assert scene.environment is not None
        assert (scene.environment.source, scene.environment.values) == ("studio", ())
        assert len(scene.lights) == lights
        assert scene.exposure.dynamic and scene.exposure.value == (0.0,)
        assert scene.output.stage == OutputStage("aces", "srgb")


# ---- the build: the environment's data beside the shaders ----

PBR_MAT = """\
material Gold {
    shading pbr
    output {
        base_color = vec3(1, 0.8, 0.3)
        metallic = 1
        roughness = 0.4
    }
}
"""


@pytest.fixture
def cached(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    # One cache for the module's builds: the studio is prefiltered once.
    monkeypatch.setenv("MATC_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "matc-cache"))


def _outputs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.exists() else {}


@pytest.mark.usefixtures("cached")
def test_a_build_in_the_studio_writes_its_data_file_with_the_same_bytes_each_time(
    project: Path,
) -> None:
    from matc import environment
    from matc.cli import main
    from matc.ir.scene import Environment

    (project / "m.mat").write_text(PBR_MAT)
    for out in ("a", "b"):
        assert (
            main(["build", str(project / "m.mat"), "--scene", "Studio", "-o", str(project / out)])
            == 0
        )
    first, second = _outputs(project / "a"), _outputs(project / "b")
    assert first == second
    assert sorted(first) == [
        "Gold.Studio.frag", "Gold.Studio.json", "Gold.Studio.vert", "Studio.environment.bin",
    ]  # fmt: skip
    data = environment.prefiltered(Environment("studio"), None)
    assert (
        first["Studio.environment.bin"]
        == environment.environment_files("Studio", data)["Studio.environment.bin"]
    )


@pytest.mark.usefixtures("cached")
def test_a_material_the_environment_does_not_light_writes_no_data(project: Path) -> None:
    from matc.cli import main

    (project / "m.mat").write_text("material Flat {\n    output { color = vec3(1) }\n}\n")
    assert (
        main(["build", str(project / "m.mat"), "--scene", "Studio", "-o", str(project / "o")]) == 0
    )
    assert sorted(_outputs(project / "o")) == [
        "Flat.Studio.frag",
        "Flat.Studio.json",
        "Flat.Studio.vert",
    ]


@pytest.mark.parametrize("target", ["wgsl", "hlsl", "vulkan"])
@pytest.mark.usefixtures("cached")
def test_every_target_writes_the_data_file(project: Path, target: str) -> None:
    from matc.cli import main

    (project / "m.mat").write_text(PBR_MAT)
    out = project / target
    args = ["build", str(project / "m.mat"), "--scene", "StudioSun", "--target", target]
    assert main([*args, "-o", str(out)]) == 0
    assert "StudioSun.environment.bin" in _outputs(out)


def test_an_unusable_environment_file_is_a_diagnostic_at_its_statement_and_nothing_is_written(
    project: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from matc.cli import main

    monkeypatch.setenv("MATC_CACHE_DIR", str(project / "cache"))
    (project / "broken.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n")
    text = 'scene Sky {\n    environment: "broken.hdr" { intensity = 2 }\n}\n\n' + PBR_MAT
    (project / "m.mat").write_text(text)
    out = project / "out"
    assert main(["build", str(project / "m.mat"), "--scene", "Sky", "-o", str(out)]) == 1
    error = capsys.readouterr().err
    assert "m.mat:2:5: error[E07" in error, error
    assert "Traceback" not in error
    assert not out.exists()  # nothing, not the shaders either


def test_the_depfile_names_the_environment_file(
    project: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import imagecodecs
    import numpy as np

    from matc.cli import main

    monkeypatch.setenv("MATC_CACHE_DIR", str(project / "cache"))
    image = np.full((8, 16, 3), 0.5, np.float32)
    (project / "grey.hdr").write_bytes(imagecodecs.rgbe_encode(image))
    text = 'scene Grey {\n    environment: "grey.hdr"\n}\n\n' + PBR_MAT
    (project / "m.mat").write_text(text)
    out = project / "out"
    args = ["build", str(project / "m.mat"), "--scene", "Grey", "-o", str(out)]
    assert main([*args, "--depfile", str(project / "m.d")]) == 0
    assert "Grey.environment.bin" in _outputs(out)
    assert str(project / "grey.hdr") in (project / "m.d").read_text()


def test_check_with_the_scene_finds_what_the_build_would_in_the_file(
    project: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from matc.cli import main

    monkeypatch.setenv("MATC_CACHE_DIR", str(project / "cache"))
    (project / "broken.hdr").write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 16\n")
    (project / "m.mat").write_text('scene Sky {\n    environment: "broken.hdr"\n}\n\n' + PBR_MAT)
    assert main(["check", str(project / "m.mat")]) == 0  # without --scene: not read
    assert main(["check", str(project / "m.mat"), "--scene", "Sky"]) == 1
    error = capsys.readouterr().err
    assert "m.mat:2:5: error[E07" in error and "Traceback" not in error


def test_two_inputs_writing_different_data_for_one_scene_name_is_e052(
    project: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import imagecodecs
    import numpy as np

    from matc.cli import main

    monkeypatch.setenv("MATC_CACHE_DIR", str(project / "cache"))
    (project / "grey.hdr").write_bytes(
        imagecodecs.rgbe_encode(np.full((8, 16, 3), 0.5, np.float32))
    )
    sources = {"a": "studio { rotation = 0 }", "b": "studio { rotation = 90 }", "c": '"grey.hdr"'}
    for name, source in sources.items():
        scene = f"scene Lit {{\n    environment: {source}\n}}\n\n"
        (project / f"{name}.mat").write_text(scene + PBR_MAT.replace("Gold", f"Gold{name}"))
    inputs = [str(project / f"{name}.mat") for name in "ab"]
    # The data is the source's: a rotation is the host's matrix, so a and b agree.
    assert main(["build", *inputs, "--scene", "Lit", "-o", str(project / "ab")]) == 0
    inputs = [str(project / f"{name}.mat") for name in "ac"]
    assert main(["build", *inputs, "--scene", "Lit", "-o", str(project / "ac")]) == 1
    error = capsys.readouterr().err
    assert "c.mat:2:5: error[E052]: scene 'Lit' is also defined by another input" in error, error
    assert not (project / "ac").exists()


@pytest.mark.parametrize(
    ("written", "message"),
    [
        ('"../outside.glb"', "lies outside the project"),
        ('"pipe.glb"', "is not a regular file"),
    ],
)
def test_a_mesh_file_outside_the_project_or_not_a_file_is_e060_before_any_read(
    tmp_path: Path, written: str, message: str
) -> None:
    # As the environment's: before, the mesh file was opened as named (a pipe
    # hung the build, a file anywhere on the machine was read).
    project = tmp_path / "project"
    project.mkdir()
    (tmp_path / "outside.glb").write_bytes(b"glTF")
    os.mkfifo(project / "pipe.glb")
    text = f"scene S {{\n    light a: directional {{}}\n    mesh = {written}\n}}\n" + PBR_MAT
    source = Source(str(project / "m.mat"), text)
    from matc.driver import CompileOptions

    analysis = analyse(source, CompileOptions(scenes=("S",)))
    (diagnostic,) = analysis.diagnostics
    assert diagnostic.code == "E060" and message in diagnostic.message
    assert text[diagnostic.span.start : diagnostic.span.end] == f"mesh = {written}"
