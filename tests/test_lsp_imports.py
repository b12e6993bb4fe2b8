"""Imports over stdio (pytest-lsp): a document is published only diagnostics
in its own text, an imported file's errors as one diagnostic at the import
line (related information in that file); its diagnostics follow an imported
file's unsaved edits and its changes on disk (workspace/didChangeWatchedFiles,
which the server registers for **/*.mat where the client can watch)."""

from __future__ import annotations

import asyncio
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import pytest_lsp
from lsp_text import SERVER_COMMAND, editor_capabilities
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient
from test_lsp import _change, _diagnostics, _open

pytestmark = pytest.mark.asyncio(loop_scope="module")

GOOD = """/// Doubles.
node twice(x: float) -> float {
    return x * 2
}
"""
BROKEN = """node twice(x: float) -> float {
    return x * nope
}
"""
MAIN = """import "lib.mat"

material M {
    output { color = vec3(twice(0.25)) }
}
"""
ROOT = Path(tempfile.mkdtemp(prefix="matc-lsp-imports-"))
REGISTRATIONS: list[types.RegistrationParams] = []


@pytest.fixture(scope="module", autouse=True)
def _remove_workspace() -> Iterator[None]:
    """The workspace is made at import (the client fixture needs its root): removed after."""
    yield
    shutil.rmtree(ROOT, ignore_errors=True)


_CONFIG = ClientServerConfig(server_command=SERVER_COMMAND)


@pytest_lsp.fixture(scope="module", config=_CONFIG)  # type: ignore[untyped-decorator]
async def client(lsp_client: LanguageClient):  # type: ignore[no-untyped-def]
    """A client that can watch files (as VS Code), recording what the server registers."""

    @lsp_client.feature(types.CLIENT_REGISTER_CAPABILITY)  # type: ignore[untyped-decorator]
    def registered(params: types.RegistrationParams) -> None:
        REGISTRATIONS.append(params)

    capabilities = editor_capabilities()
    capabilities.workspace = types.WorkspaceClientCapabilities(
        did_change_watched_files=types.DidChangeWatchedFilesClientCapabilities(
            dynamic_registration=True
        )
    )
    await lsp_client.initialize_session(
        types.InitializeParams(
            capabilities=capabilities,
            root_uri=ROOT.as_uri(),
            initialization_options={"debounce_ms": 0},
        )
    )
    yield
    await lsp_client.shutdown_session()


def _write(folder: str, files: dict[str, str]) -> Path:
    where = ROOT / folder
    where.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (where / name).write_text(text)
    return where


def _lines(found: list[types.Diagnostic]) -> list[tuple[int, str | None]]:
    return [(d.range.start.line, d.code if isinstance(d.code, str) else None) for d in found]


async def test_the_server_registers_a_watch_on_mat_files(client: LanguageClient) -> None:
    for _ in range(100):  # sent after `initialized`: it may still be on its way
        if REGISTRATIONS:
            break
        await asyncio.sleep(0.05)
    (params,) = REGISTRATIONS
    (registration,) = params.registrations
    assert registration.method == types.WORKSPACE_DID_CHANGE_WATCHED_FILES
    options = registration.register_options
    assert isinstance(options, dict)  # as it came over the wire
    assert options == {"watchers": [{"globPattern": "**/*.mat"}]}


async def test_an_imported_files_errors_are_one_diagnostic_at_the_import(
    client: LanguageClient,
) -> None:
    folder = _write("broken", {"lib.mat": BROKEN, "main.mat": MAIN})
    uri = (folder / "main.mat").as_uri()
    _open(client, uri, MAIN)
    (found,) = await _diagnostics(client, uri)
    assert found.range == types.Range(
        start=types.Position(line=0, character=0), end=types.Position(line=0, character=16)
    )
    assert found.severity == types.DiagnosticSeverity.Error
    assert found.message == "'lib.mat' has 1 error (line 2: unknown name 'nope')"
    (related,) = found.related_information or []
    assert related.location.uri == (folder / "lib.mat").resolve().as_uri()
    assert related.location.range.start == types.Position(line=1, character=15)
    assert related.message == "E012: unknown name 'nope'"
    lib = (folder / "lib.mat").as_uri()
    _open(client, lib, BROKEN)  # the imported file, opened, has its own error
    (own,) = await _diagnostics(client, lib)
    assert own.code == "E012" and own.range.start == types.Position(line=1, character=15)


async def test_diagnostics_follow_an_imported_files_unsaved_edits(client: LanguageClient) -> None:
    folder = _write("unsaved", {"lib.mat": GOOD, "main.mat": MAIN})
    uri, lib = (folder / "main.mat").as_uri(), (folder / "lib.mat").as_uri()
    _open(client, uri, MAIN)
    _open(client, lib, GOOD)
    assert not await _diagnostics(client, uri, lambda ds: not ds)
    _change(client, lib, 2, GOOD.replace("twice(", "thrice("))  # not saved
    found = await _diagnostics(client, uri, bool)
    assert _lines(found) == [(3, "E013")]  # `twice` is no node any more
    _change(client, lib, 3, GOOD)
    assert not await _diagnostics(client, uri, lambda ds: not ds)
    _change(client, lib, 4, BROKEN)
    found = await _diagnostics(client, uri, bool)
    assert [d.message for d in found] == ["'lib.mat' has 1 error (line 2: unknown name 'nope')"]


async def test_diagnostics_follow_an_imported_file_on_disk(client: LanguageClient) -> None:
    folder = _write("disk", {"lib.mat": GOOD, "main.mat": MAIN})
    uri = (folder / "main.mat").as_uri()
    _open(client, uri, MAIN)
    assert not await _diagnostics(client, uri, lambda ds: not ds)
    (folder / "lib.mat").write_text(BROKEN)
    client.workspace_did_change_watched_files(
        types.DidChangeWatchedFilesParams(
            changes=[
                types.FileEvent(
                    uri=(folder / "lib.mat").as_uri(), type=types.FileChangeType.Changed
                )
            ]
        )
    )
    found = await _diagnostics(client, uri, bool)
    assert [d.message for d in found] == ["'lib.mat' has 1 error (line 2: unknown name 'nope')"]
