"""The package as a user installs it: the wheel built from this tree with pip,
installed into a fresh virtualenv without extras, and every `matc` subcommand
run once from there on a copy of an example outside the repository, so nothing
can resolve from the source tree (a missing runtime dependency, a data file the
wheel leaves out, a path read beside the sources).

The wheel and the venv are made once per test session (about 8 s on a busy
2-core machine: build 3 s, install 5 s from the package index, which pip's
usual cache serves when it can); the module takes about 13 s in all.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import pytest
from conftest import EXAMPLES, ROOT
from PIL import Image

EXAMPLE = "basic.mat"  # three textures: image loading, samplers, tangent frame
TIMEOUT = 120


@dataclass(frozen=True)
class Installed:
    src: Path  # the copy of the build's inputs that the wheel was built from
    wheel: Path
    venv: Path
    work: Path  # a copy of the example and its textures, outside the repository

    @property
    def matc(self) -> Path:
        return self.venv / "bin" / "matc"


def _pyproject() -> dict[str, Any]:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)


def _package_dirs() -> dict[str, str]:
    """Import package -> source folder, as pyproject.toml lists them (the folder
    is the import path)."""
    folders = _pyproject()["tool"]["hatch"]["build"]["targets"]["wheel"]["packages"]
    return {Path(folder).name: folder for folder in folders}


def _run(cmd: list[str | Path], cwd: Path, **kw: Any) -> subprocess.CompletedProcess[str]:
    """Run with no trace of the development environment (PYTHONPATH, an active venv)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run(
        [str(c) for c in cmd],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        check=False,
        **kw,
    )


def _ok(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 0 and "Traceback" not in result.stderr, (
        f"{result.args} exited {result.returncode}:\n{result.stdout}\n{result.stderr}"
    )
    return result.stdout


def _build_wheel(src: Path, dist: Path) -> Path:
    """`pip wheel` on a copy of the build's inputs, so the build writes nothing here."""
    src.mkdir()
    for name in ("pyproject.toml", str(_pyproject()["project"]["readme"])):
        shutil.copy2(ROOT / name, src / name)
    for folder in set(_package_dirs().values()):
        shutil.copytree(ROOT / folder, src / folder, ignore=shutil.ignore_patterns("__pycache__"))
    pip = [sys.executable, "-m", "pip"]
    _ok(_run([*pip, "wheel", "-q", "--no-deps", src, "-w", dist], cwd=src))
    (wheel,) = dist.glob("matc-*.whl")
    return wheel


def _install(wheel: Path, venv: Path) -> None:
    """A bare venv (no pip of its own: this one's pip installs into it), then the wheel."""
    _ok(_run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=venv.parent))
    python = venv / "bin" / "python"
    result = _run([sys.executable, "-m", "pip", "--python", python, "install", "-q", wheel], venv)
    if result.returncode != 0:
        pytest.fail(f"pip could not install the wheel (is PyPI reachable?):\n{result.stderr}")


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Installed:
    tmp = tmp_path_factory.mktemp("packaging")
    wheel = _build_wheel(tmp / "src", tmp / "dist")
    _install(wheel, tmp / "venv")
    work = tmp / "work"
    work.mkdir()
    shutil.copy2(EXAMPLES / EXAMPLE, work / EXAMPLE)
    shutil.copytree(EXAMPLES / "textures", work / "textures")
    return Installed(tmp / "src", wheel, tmp / "venv", work)


# ---- the wheel ----


def _source_files(src: Path) -> dict[str, Path]:
    """Every file the packages' folders hold, under the name it has in the wheel."""
    files: dict[str, Path] = {}
    for package, folder in _package_dirs().items():
        base = src / folder
        for path in base.rglob("*"):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                files[f"{package.replace('.', '/')}/{path.relative_to(base).as_posix()}"] = path
    return files


def test_wheel_holds_every_module_and_data_file(installed: Installed) -> None:
    """The grammar, the viewer's assets and every module of every subpackage."""
    names = set(zipfile.ZipFile(installed.wheel).namelist())
    missing = sorted(set(_source_files(installed.src)) - names)
    assert not missing, f"left out of the wheel: {missing}"
    assert {"matc_grammar/mat.lark", "matc/view/assets/viewer.js"} <= names


def test_wheel_ships_the_standard_library(installed: Installed) -> None:
    """std/*.mat is package data: in the wheel, and what an installed matc imports."""
    std = sorted(p.name for p in (ROOT / "compiler" / "matc" / "std").glob("*.mat"))
    assert std and {f"matc/std/{name}" for name in std} <= set(
        zipfile.ZipFile(installed.wheel).namelist()
    )
    uses = installed.work / "uses_std.mat"
    imports = "".join(f'import "std/{name}"\n' for name in std)
    uses.write_text(imports + "material S { output { color = screen(luminance(#fff), 0.5) } }\n")
    _ok(_run([installed.matc, "check", uses.name], installed.work))


def test_wheel_requires_moderngl_without_extras(installed: Installed) -> None:
    """`matc preview` and `matc graph --previews` render with moderngl: a runtime dependency."""
    with zipfile.ZipFile(installed.wheel) as wheel:
        (meta,) = [n for n in wheel.namelist() if n.endswith(".dist-info/METADATA")]
        requires = [
            line.removeprefix("Requires-Dist: ")
            for line in wheel.read(meta).decode().splitlines()
            if line.startswith("Requires-Dist: ")
        ]
    runtime = [r for r in requires if "extra ==" not in r]
    assert any(r.startswith("moderngl") for r in runtime), runtime


def test_modules_come_from_the_venv(installed: Installed) -> None:
    code = "import matc, matc_lsp, matc_grammar; print(matc.__file__, matc_lsp.__file__)"
    out = _ok(_run([installed.venv / "bin" / "python", "-c", code], installed.work))
    for path in out.split():
        assert Path(path).is_relative_to(installed.venv), out


# ---- every subcommand, once ----


def test_help_lists_the_subcommands_tested_here(installed: Installed) -> None:
    out = _ok(_run([installed.matc, "--help"], installed.work))
    listed = out.split("{", 1)[1].split("}", 1)[0].split(",")
    assert sorted(listed) == sorted(SUBCOMMANDS), "a new subcommand needs a test here"
    assert _ok(_run([installed.matc, "--version"], installed.work)).strip()
    assert _ok(_run([installed.venv / "bin" / "python", "-m", "matc", "--help"], installed.work))


def test_check(installed: Installed) -> None:
    _ok(_run([installed.matc, "check", EXAMPLE], installed.work))


def test_build(installed: Installed) -> None:
    _ok(_run([installed.matc, "build", EXAMPLE, "-o", "out"], installed.work))
    for name in ("Stone.frag", "Stone.vert", "Stone.json"):
        assert (installed.work / "out" / name).stat().st_size > 0, name
    assert json.loads((installed.work / "out" / "Stone.json").read_text())


def test_explain_and_build_a_scene(installed: Installed) -> None:
    """std's scenes ship with the wheel: a scene named on the command line is found
    without an import, explained and built as its own variant."""
    out = _ok(_run([installed.matc, "explain", EXAMPLE, "--scene", "Sun"], installed.work))
    assert "left out in scene Sun" in out and "the ambient term" in out, out
    _ok(_run([installed.matc, "build", EXAMPLE, "--scene", "Sun", "-o", "lit"], installed.work))
    for name in ("Stone.Sun.frag", "Stone.Sun.vert", "Stone.Sun.json"):
        assert (installed.work / "lit" / name).stat().st_size > 0, name


def test_fmt(installed: Installed) -> None:
    copy = installed.work / "fmt.mat"
    shutil.copy2(installed.work / EXAMPLE, copy)
    _ok(_run([installed.matc, "fmt", copy.name], installed.work))
    assert "material Stone" in copy.read_text()
    _ok(_run([installed.matc, "fmt", "--check", copy.name], installed.work))


def _assert_image(path: Path, size: tuple[int, int] | None = None) -> None:
    with Image.open(path) as image:
        image.load()
        assert size is None or image.size == size
        low, high = zip(*image.convert("RGB").getextrema(), strict=True)
        assert low != high, f"{path.name} is one flat colour"


def test_preview(installed: Installed) -> None:
    _ok(_run([installed.matc, "preview", EXAMPLE, "-o", "p.png", "--size", "64"], installed.work))
    _assert_image(installed.work / "p.png", (64, 64))


def test_graph(installed: Installed) -> None:
    work = installed.work
    _ok(_run([installed.matc, "graph", EXAMPLE, "-o", "g.svg"], work))
    assert "<svg" in (work / "g.svg").read_text()
    _ok(_run([installed.matc, "graph", EXAMPLE, "--previews", "-o", "g.png"], work))
    _assert_image(work / "g.png")


def test_import(installed: Installed) -> None:
    work = installed.work
    _ok(_run([installed.matc, "graph", EXAMPLE, "-o", "g.json"], work))
    _ok(_run([installed.matc, "import", "g.json", "-o", "back.mat"], work))
    assert "material Stone" in (work / "back.mat").read_text()
    _ok(_run([installed.matc, "check", "back.mat"], work))


def test_view_export(installed: Installed) -> None:
    _ok(_run([installed.matc, "view", EXAMPLE, "--export", "page.html"], installed.work))
    page = (installed.work / "page.html").read_text()
    assert page.startswith("<!DOCTYPE html>") or page.startswith("<!doctype html>"), page[:80]
    assert "<script" in page and "Stone" in page


def _frame(message: dict[str, Any]) -> bytes:
    body = json.dumps(message).encode()
    return b"Content-Length: %d\r\n\r\n%s" % (len(body), body)


def _read_frame(stream: IO[bytes]) -> dict[str, Any]:
    length = 0
    while (line := stream.readline()) not in (b"\r\n", b""):
        name, _, value = line.decode("ascii").partition(":")
        if name.lower() == "content-length":
            length = int(value)
    assert length, "the server closed its output without an answer"
    message: dict[str, Any] = json.loads(stream.read(length))
    return message


def _answer(stream: IO[bytes], request_id: int) -> dict[str, Any]:
    """The response to `request_id`, past any notification the server sends first."""
    while "id" not in (message := _read_frame(stream)) or message["id"] != request_id:
        pass
    return message


def test_lsp_answers_initialize(installed: Installed) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    server = subprocess.Popen(
        [str(installed.matc), "lsp", "--stdio"],
        cwd=installed.work,
        env=env,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert server.stdin and server.stdout
    watchdog = threading.Timer(TIMEOUT, server.kill)  # a hung server fails, not hangs, the test
    watchdog.start()
    try:
        params = {"processId": os.getpid(), "rootUri": installed.work.as_uri(), "capabilities": {}}
        server.stdin.write(
            _frame({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": params})
        )
        server.stdin.flush()
        reply = _answer(server.stdout, 1)
        assert reply["result"]["capabilities"]["textDocumentSync"], reply
        server.stdin.write(_frame({"jsonrpc": "2.0", "id": 2, "method": "shutdown"}))
        server.stdin.write(_frame({"jsonrpc": "2.0", "method": "exit"}))
        server.stdin.flush()
        assert "error" not in _answer(server.stdout, 2)
        _, err = server.communicate(timeout=TIMEOUT)
    finally:
        watchdog.cancel()
        server.kill()
    assert server.returncode == 0 and b"Traceback" not in err, err.decode()


SUBCOMMANDS = {
    "build": test_build,
    "check": test_check,
    "explain": test_explain_and_build_a_scene,
    "fmt": test_fmt,
    "preview": test_preview,
    "graph": test_graph,
    "import": test_import,
    "view": test_view_export,
    "lsp": test_lsp_answers_initialize,
}
