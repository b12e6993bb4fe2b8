"""Shared fixtures: the examples, a compile helper, and one Mesa GL context."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

# The `chromium` fixture (a real headless browser) for any test module.
pytest_plugins = ["browser"]

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
GOLDEN = Path(__file__).resolve().parent / "golden"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--update-golden",
        action="store_true",
        help="rewrite the golden files from the current output",
    )


@pytest.fixture(scope="session")
def update_golden(request: pytest.FixtureRequest) -> bool:
    return bool(request.config.getoption("--update-golden")) or bool(
        os.environ.get("MATC_UPDATE_GOLDEN")
    )


# The example scenes (examples/scenes.mat): scenes only, no material, so not an
# example material; tests/test_scene_reference_gpu.py draws every example in each.
EXAMPLE_SCENES = EXAMPLES / "scenes.mat"


def example_files() -> list[Path]:
    """The example materials' files (not the example scenes)."""
    return sorted(p for p in EXAMPLES.glob("*.mat") if p != EXAMPLE_SCENES)


@pytest.fixture(scope="session")
def gl() -> Iterator[object]:
    """A real OpenGL 4.5 context: Mesa llvmpipe through EGL on CI, the GPU elsewhere."""
    import moderngl

    ctx = moderngl.create_standalone_context(backend="egl", require=400)
    yield ctx
    ctx.release()


@pytest.fixture(scope="session")
def glslang() -> str:
    tool = shutil.which("glslangValidator")
    assert tool, "glslangValidator is missing: run scripts/setup.sh (Debian package glslang-tools)"
    return tool
