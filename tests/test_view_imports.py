"""`matc view` of a file that imports others (issue 12): it reloads when any
imported file changes, a texture read by an imported node is served only
from the .mat file's folder or an --allow-dir one, a node preview can show a
binding inside a custom node at one call site (`@K.NAME`), and a diagnostic
in an imported file names that file."""

from __future__ import annotations

import http.client
import json
import os
import shutil
import time
import urllib.parse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from matc.driver import analyse, binding_address, find_binding, load
from matc.view.payload import ViewOptions, compile_for_view, node_program, view_document
from matc.view.server import LiveMaterial, ViewServer

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
WOOD = (EXAMPLES / "textures" / "wood.png").read_bytes()

GRAIN = "node grain(x: float) -> float {\n    return x * 2\n}\n"
TINT = (
    'import "grain.mat"\n\n'
    "node tint(c: vec3, k: float = 0.5) -> vec3 {\n"
    "    scaled = c * grain(k)\n"
    "    return scaled.bgr\n"
    "}\n"
)
MAIN = (
    'import "lib/tint.mat"\n\n'
    "material M {\n"
    "    a = tint(#ff0000)\n"
    "    b = tint(#00ff00, 0.25)\n"
    "    output { color = a + b }\n"
    "}\n"
)


@pytest.fixture()
def project(tmp_path: Path) -> Path:
    """main.mat importing lib/tint.mat, which imports lib/grain.mat."""
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "grain.mat").write_text(GRAIN)
    (tmp_path / "lib" / "tint.mat").write_text(TINT)
    (tmp_path / "main.mat").write_text(MAIN)
    return tmp_path


class Client:
    def __init__(self, server: ViewServer) -> None:
        self.server = server
        self.port = server.server_address[1]

    def get(self, path: str) -> tuple[int, bytes]:
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        try:
            connection.request("GET", path)
            response = connection.getresponse()
            return response.status, response.read()
        finally:
            connection.close()

    def document(self) -> dict[str, Any]:
        status, body = self.get("/document")
        assert status == 200
        found: dict[str, Any] = json.loads(body)
        return found


@contextmanager
def serving(live: LiveMaterial) -> Iterator[Client]:
    server = ViewServer(live, "127.0.0.1", 0).start()
    try:
        yield Client(server)
    finally:
        server.stop()


def _save(path: Path, text: str) -> None:
    """As editors do: a temporary file renamed over the old one."""
    temporary = path.with_suffix(".tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


def _newer(client: Client, generation: int, timeout: float = 5.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        document = client.document()
        if document["generation"] > generation:
            return document
        time.sleep(0.02)
    raise AssertionError("no new document")


# ---- reloads ----


@pytest.mark.parametrize("library", ["lib/tint.mat", "lib/grain.mat"])
def test_a_change_to_an_imported_file_reloads(project: Path, library: str) -> None:
    """Imported directly, or through another library."""
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        first = client.document()
        assert first["ok"]
        before = first["materials"][0]["program"]["fragment"]
        path = project / library
        _save(path, path.read_text().replace("x * 2", "x * 3").replace(".bgr", ".gbr"))
        edited = _newer(client, first["generation"])
        assert edited["ok"] and edited["materials"][0]["program"]["fragment"] != before
        _save(path, path.read_text().replace("return", "return nope +"))
        broken = _newer(client, edited["generation"])
        assert not broken["ok"]
        (error,) = [d for d in broken["diagnostics"] if d["severity"] == "error"]
        assert error["text"].startswith(f"{path}:")  # named at the library's line
        assert error["code"] == "E012"
        # The page reveals lines of the viewed file: the import that brought it in.
        assert error["line"] == 1 and error["column"] == 1


def _trees(live: LiveMaterial) -> dict[str, Any]:
    program = live.snapshot.compilation.analysis.program
    assert program is not None
    return {os.path.basename(f.key): f.tree for f in program.files[1:]}


def test_a_save_parses_only_the_files_that_changed(project: Path) -> None:
    """The imported files the last compile parsed are reused while their text
    is the same, and a library's old parse is not kept once it changed."""
    main = project / "main.mat"
    live = LiveMaterial(str(main))
    first = _trees(live)
    _save(main, MAIN.replace("0.25", "0.75"))
    live.rebuild()
    assert all(tree is first[name] for name, tree in _trees(live).items())
    before = live.snapshot.compilation.builds[0].shaders.fragment
    _save(project / "lib" / "grain.mat", GRAIN.replace("x * 2", "x * 3"))
    live.rebuild()
    second = _trees(live)
    assert second["tint.mat"] is first["tint.mat"] and second["grain.mat"] is not first["grain.mat"]
    assert live.snapshot.compilation.builds[0].shaders.fragment != before
    assert len(live._parsed.entries) == 2  # the last compile's files only


def test_an_import_added_later_is_watched_too(project: Path) -> None:
    (project / "main.mat").write_text("material M {\n    output { color = #ffffff }\n}\n")
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        first = client.document()
        _save(project / "main.mat", MAIN)
        second = _newer(client, first["generation"])
        assert second["ok"]
        _save(project / "lib" / "grain.mat", GRAIN.replace("x * 2", "x * nope"))
        assert not _newer(client, second["generation"])["ok"]


def test_a_library_found_with_dash_I_is_watched(project: Path) -> None:
    (project / "far.mat").write_text(MAIN.replace('"lib/tint.mat"', '"tint.mat"'))
    assert not LiveMaterial(str(project / "far.mat")).snapshot.ok  # E034 without -I
    live = LiveMaterial(str(project / "far.mat"), include=(str(project / "lib"),))
    with serving(live) as client:
        first = client.document()
        assert first["ok"]
        _save(project / "lib" / "grain.mat", GRAIN.replace("x * 2", "x * nope"))
        assert not _newer(client, first["generation"])["ok"]


def test_a_missing_import_that_appears_rebuilds(project: Path) -> None:
    (project / "lib" / "grain.mat").unlink()
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        first = client.document()
        assert not first["ok"]
        assert "E034" in {d["code"] for d in first["diagnostics"]}
        (project / "lib" / "grain.mat").write_text(GRAIN)
        assert _newer(client, first["generation"])["ok"]


def test_an_import_that_appears_earlier_in_the_search_rebuilds(project: Path) -> None:
    """far.mat imports "tint.mat", found in -I lib; one written beside far.mat
    comes first."""
    (project / "far.mat").write_text(MAIN.replace('"lib/tint.mat"', '"tint.mat"'))
    live = LiveMaterial(str(project / "far.mat"), include=(str(project / "lib"),))
    with serving(live) as client:
        first = client.document()
        assert first["ok"]
        (project / "tint.mat").write_text(TINT.replace("c * grain(k)", "nope"))
        second = _newer(client, first["generation"])
        assert not second["ok"]
        (error,) = [d for d in second["diagnostics"] if d["severity"] == "error"]
        assert error["text"].startswith(f"{project / 'tint.mat'}:")


# ---- textures of an imported node ----


def _library_with_texture(project: Path, where: Path) -> Path:
    """A library in `where` whose node reads its own wood.png; main.mat calls it."""
    where.mkdir(exist_ok=True)
    (where / "wood.png").write_bytes(WOOD)
    (where / "woody.mat").write_text(
        'node woody(k: float) -> vec3 {\n    return texture("wood.png").rgb * k\n}\n'
    )
    relative = os.path.relpath(where / "woody.mat", project)
    (project / "main.mat").write_text(
        f'import "{relative}"\n\nmaterial M {{\n    output {{ color = woody(0.5) }}\n}}\n'
    )
    return where / "wood.png"


def _texture_url(client: Client) -> str:
    (sampler,) = client.document()["materials"][0]["program"]["samplers"]
    return "/" + str(sampler["url"])


def test_a_texture_of_a_library_inside_the_folder_is_served(project: Path) -> None:
    texture = _library_with_texture(project, project / "lib")
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        assert client.server.live.snapshot.notes == ()
        assert client.get(_texture_url(client)) == (200, texture.read_bytes())


def test_a_texture_of_a_library_elsewhere_needs_allow_dir(tmp_path: Path) -> None:
    """The library beside the .mat file's folder: its texture is `../shared/wood.png`
    from there, outside; --allow-dir serves it, as for any texture."""
    project = tmp_path / "work"
    project.mkdir()
    texture = _library_with_texture(project, tmp_path / "shared")
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        snapshot = client.server.live.snapshot
        assert snapshot.ok
        (note,) = snapshot.notes
        assert "not serving" in note and "--allow-dir" in note
        (sampler,) = client.document()["materials"][0]["program"]["samplers"]
        assert sampler["path"] == "../shared/wood.png"
        status, body = client.get(_texture_url(client))
        assert status == 404 and WOOD not in body
    allowed = LiveMaterial(str(project / "main.mat"), allow_dirs=(str(tmp_path / "shared"),))
    with serving(allowed) as client:
        assert client.server.live.snapshot.notes == ()
        assert client.get(_texture_url(client)) == (200, texture.read_bytes())


def test_a_texture_of_a_library_elsewhere_reloads_when_it_changes(tmp_path: Path) -> None:
    project = tmp_path / "work"
    project.mkdir()
    texture = _library_with_texture(project, tmp_path / "shared")
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        first = client.document()
        time.sleep(0.01)
        shutil.copyfile(EXAMPLES / "textures" / "mask.png", texture)
        _newer(client, first["generation"])


# ---- node previews at a call site ----


def test_the_document_lists_each_call_sites_bindings(project: Path) -> None:
    source, compilation = compile_for_view(str(project / "main.mat"))
    document = view_document(source, compilation, lambda absolute, _: absolute)
    nodes = document["materials"][0]["nodes"]
    assert [n["name"] for n in nodes[:2]] == ["a", "b"]  # the material's own first
    calls = [n for n in nodes if "call" in n]
    labels = {n["label"]: n for n in calls}
    # tint's calls are 0 and 2 (1 is grain's, inside the first: nothing bound there)
    assert set(labels) == {"tint#1.scaled", "tint#2.scaled"}
    assert [n["call"]["index"] for n in calls] == [0, 2]
    for label, line in (("tint#1.scaled", 4), ("tint#2.scaled", 5)):
        entry = labels[label]
        assert entry["line"] == line  # the call's line in main.mat
        assert entry["type"] == "vec3" and entry["call"]["node"] == "tint"
        assert entry["name"] == binding_address(entry["call"]["index"], "scaled")


def test_a_node_preview_shows_one_call_sites_value(project: Path) -> None:
    with serving(LiveMaterial(str(project / "main.mat"))) as client:
        calls = [n for n in client.document()["materials"][0]["nodes"] if "call" in n]
        programs = []
        for entry in calls:
            query = urllib.parse.urlencode({"material": "M", "name": entry["name"]})
            status, body = client.get(f"/node?{query}")
            assert status == 200, entry
            programs.append(json.loads(body)["fragment"])
        # #ff0000 * grain(0.5) and #00ff00 * grain(0.25), before the swizzle
        assert len(set(programs)) == 2
        assert "scaled = vec3(1.0, 0.0, 0.0)" in programs[0]
        assert "scaled = vec3(0.0, 0.5, 0.0)" in programs[1]
        for name in ("@9.scaled", "@0.nope", "@x.scaled", "@0", "@", "@\u0661.scaled"):
            query = urllib.parse.urlencode({"material": "M", "name": name})
            assert client.get(f"/node?{query}")[0] == 404, name


def test_find_binding_addresses(project: Path) -> None:
    source, _ = load(str(project / "main.mat"))
    (material,) = analyse(source).checked
    assert find_binding(material, "a") is not None
    assert find_binding(material, "scaled") is None  # only inside the node
    at_call = [find_binding(material, binding_address(k, "scaled")) for k in (0, 2)]
    assert all(b is not None for b in at_call)
    assert at_call[0] != at_call[1]
    assert find_binding(material, "@1.scaled") is None  # grain's call binds nothing
    assert find_binding(material, "@4.scaled") is None


def test_an_exported_page_holds_the_call_sites_programs(project: Path) -> None:
    from matc.view.export import export_page

    _, compilation, html = export_page(str(project / "main.mat"), None)
    assert html is not None and compilation.ok
    assert "tint#2.scaled" in html


def test_node_program_answers_the_lsp_with_an_address(project: Path) -> None:
    source, _ = load(str(project / "main.mat"))
    analysis = analyse(source)
    program = node_program(analysis, "M", "@2.scaled", lambda absolute, _: absolute)
    assert program is not None and program["raw_output"]


def test_view_options_carry_the_include_folders(project: Path) -> None:
    (project / "far.mat").write_text(MAIN.replace('"lib/tint.mat"', '"tint.mat"'))
    _, without = compile_for_view(str(project / "far.mat"))
    assert "E034" in [d.code for d in without.diagnostics]
    _, found = compile_for_view(
        str(project / "far.mat"), None, ViewOptions((str(project / "lib"),))
    )
    assert found.ok


def test_line_comments_of_a_call_sites_preview_name_the_nodes_file(project: Path) -> None:
    """The node preview's shader and the GLSL 4.00 twin the page shows say
    where a body line is: lib/tint.mat, not a line past the end of main.mat."""
    (project / "main.mat").write_text(
        MAIN.replace("material M {", "material M {\n    param p: vec3 = #ff0000").replace(
            "tint(#ff0000)", "tint(p)"
        )
    )
    source, compilation = compile_for_view(str(project / "main.mat"))
    document = view_document(source, compilation, lambda absolute, _: absolute, True)
    (material,) = document["materials"]
    (entry,) = [n for n in material["nodes"] if n["name"] == "@0.scaled"]
    (line,) = [t for t in entry["program"]["fragment"].splitlines() if "scaled =" in t]
    assert line.endswith("// tint.mat:4"), line
    assert "// tint.mat:4" in material["glsl"]["fragment"]
