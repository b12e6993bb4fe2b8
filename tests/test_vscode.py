"""The VS Code extension (editors/vscode/): npm ci, build, grammar and bundle
tests, and the packaged .vsix. Needs node and npm (the npm registry only for
the first `npm ci`); fails, never skips, without them."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXTENSION = ROOT / "editors" / "vscode"
VSIX = EXTENSION / "matc-0.1.0.vsix"
REQUIRED_IN_VSIX = [
    "extension/dist/extension.js",
    "extension/syntaxes/mat.tmLanguage.json",
    "extension/language-configuration.json",
    "extension/package.json",
]


def _matc_executable() -> str | None:
    beside = Path(sys.executable).parent / "matc"
    if beside.exists():
        return str(beside)
    return shutil.which("matc")


def _npm(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    npm = shutil.which("npm")
    if npm is None:
        pytest.fail(
            "npm is not on PATH: the VS Code extension tests need Node.js 20+ and npm "
            "(Debian: apt-get install nodejs npm)",
            pytrace=False,
        )
    env = dict(os.environ)
    matc = _matc_executable()
    if matc:
        env["MATC_LSP_PATH"] = matc
    env.setdefault("npm_config_update_notifier", "false")
    env.setdefault("npm_config_fund", "false")
    env.setdefault("npm_config_audit", "false")
    result = subprocess.run(
        [npm, *args],
        cwd=EXTENSION,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert result.returncode == 0, (
        f"npm {' '.join(args)} failed ({result.returncode}):\n"
        f"{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
    )
    return result


@pytest.fixture(scope="module")
def installed() -> None:
    modules = EXTENSION / "node_modules"
    lock = EXTENSION / "package-lock.json"
    marker = modules / ".package-lock.json"  # written by npm on install
    if not marker.exists() or lock.stat().st_mtime > marker.stat().st_mtime:
        _npm("ci", "--no-audit", "--no-fund", timeout=600)


@pytest.fixture(scope="module")
def built(installed: None) -> None:
    _npm("run", "build")


def test_typecheck(installed: None) -> None:
    _npm("run", "typecheck")


def test_grammar_and_bundle_load(built: None) -> None:
    result = _npm("test")
    out = result.stdout
    assert "tokens.test.mat run successfuly" in out, out
    assert "nodes.test.mat run successfuly" in out, out
    assert "activate registers matc.showGlsl" in out, out
    if _matc_executable():
        assert "matc.showGlsl returns the fragment shader" in out, out


def test_package_lists_bundle_grammar_and_configuration(built: None) -> None:
    VSIX.unlink(missing_ok=True)
    _npm("run", "package")
    assert VSIX.exists(), "npm run package wrote no matc-0.1.0.vsix"
    with zipfile.ZipFile(VSIX) as archive:
        names = set(archive.namelist())
        for required in REQUIRED_IN_VSIX:
            assert required in names, f"{required} missing from the .vsix: {sorted(names)}"
        assert not any(n.startswith("extension/node_modules/") for n in names)
        assert not any(n.startswith("extension/src/") for n in names)
        import json

        manifest = json.loads(archive.read("extension/package.json"))
    assert manifest["name"] == "matc" and manifest["publisher"] == "matc"
    assert manifest["engines"]["vscode"] == "^1.85.0"
    assert [lang["id"] for lang in manifest["contributes"]["languages"]] == ["mat"]
    commands = {c["command"] for c in manifest["contributes"]["commands"]}
    assert {"matc.showGlsl", "matc.build"} <= commands
