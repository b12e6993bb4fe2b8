"""One input per diagnostic code (tests/diagnostics/CODE.mat): the code is
reported at the right place with the right message (golden CODE.txt, the exact
text users see), and the exit status is 1 for errors, 0 for warnings only."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from matc.cli import main
from matc.diagnostics import CODES

CASES = Path(__file__).resolve().parent / "diagnostics"


def _cases() -> list[Path]:
    # scenes/: the scene blocks' codes (E046-E057), beside the others
    return sorted(CASES.glob("*.mat")) + sorted(CASES.glob("scenes/*.mat"))


def test_every_code_has_a_case() -> None:
    cli_only = {"E029"}  # --material NAME: tested in test_cli.py
    cli_only |= {"E031", "E032"}  # files build writes: tests/test_cli_hardening.py
    cli_only |= {"E033"}  # the vulkan target's SPIR-V: tests/test_target_vulkan.py
    cli_only |= {"E040"}  # --target mtlx: tests/test_materialx_export.py
    cli_only |= {"E041", "E042", "E043", "E044", "E045"}  # .mtlx: tests/test_materialx_import.py
    cli_only |= {"W005"}  # a lobe pbr has not, in a .mtlx: tests/test_materialx_import.py
    cli_only |= {"E060", "E061", "E062", "E063", "E064"}  # mesh files: tests/test_mesh_files.py
    cli_only |= {"E065", "E066"}  # a material in a written scene: tests/test_specialise.py
    cli_only |= {"E073", "E074", "E075"}  # environment files: tests/test_environment_files.py
    cli_only |= {"E056"}  # --scene NAME: tests/test_scene_syntax_cli.py
    assert {p.stem for p in _cases()} == set(CODES) - cli_only


@pytest.mark.parametrize("case", _cases(), ids=lambda p: p.stem)
def test_diagnostic(
    case: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    update_golden: bool,
) -> None:
    monkeypatch.chdir(case.parent)
    status = main(["check", case.name])
    text = capsys.readouterr().err
    code = case.stem
    assert f"[{code}]" in text
    assert status == (1 if code.startswith("E") else 0)
    golden = case.with_suffix(".txt")
    if update_golden:
        golden.write_text(text)
    assert text == golden.read_text()


@pytest.mark.parametrize("case", _cases(), ids=lambda p: p.stem)
def test_json_spans_are_inside_the_file(
    case: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(case.parent)
    main(["check", "--diagnostics-format", "json", case.name])
    reports = json.loads(capsys.readouterr().err)
    text = case.read_bytes().decode("utf-8", errors="replace")
    lines = text.split("\n")
    assert reports, "no diagnostics"
    for report in reports:
        assert report["file"] == case.name
        assert 0 <= report["start"] <= report["end"] <= len(text)
        assert 1 <= report["line"] <= len(lines)
        assert 1 <= report["column"] <= len(lines[report["line"] - 1]) + 1
        assert report["code"] in CODES
