"""The language server's imported files (matc_lsp.imported.ProgramFiles): one
parse of a library for every document importing it, an open document's
unsaved text read before the disk's, only the newest parse of an edited
library kept, and which documents import a file."""

from __future__ import annotations

from pathlib import Path

from matc_lsp.features import analysis_of
from matc_lsp.imported import ProgramFiles, real_path

LIBRARY = """node twice(x: float) -> float {
    return x * 2
}
"""


def _material(index: int) -> str:
    call = f"twice(0.{index})"
    return f'import "lib.mat"\nmaterial M{index} {{\n    output {{ color = vec3({call}) }}\n}}\n'


def _workspace(tmp_path: Path, files: int) -> list[Path]:
    (tmp_path / "lib.mat").write_text(LIBRARY)
    paths = [tmp_path / f"m{i}.mat" for i in range(files)]
    for index, path in enumerate(paths):
        path.write_text(_material(index))
    return paths


def test_a_library_is_parsed_once_for_every_importer(tmp_path: Path) -> None:
    shared = ProgramFiles()
    for index, path in enumerate(_workspace(tmp_path, 20)):
        analysis = analysis_of(str(path), _material(index), shared.files(lambda _: None))
        assert not analysis.has_errors, analysis.diagnostics
    assert list(shared.cache.entries) == [(real_path(str(tmp_path / "lib.mat")), LIBRARY)]


def test_an_open_documents_text_comes_before_the_disk(tmp_path: Path) -> None:
    (path,) = _workspace(tmp_path, 1)
    library = real_path(str(tmp_path / "lib.mat"))
    edited = LIBRARY.replace("twice", "thrice")
    shared = ProgramFiles()
    unsaved = {library: edited}.get
    analysis = analysis_of(str(path), _material(0), shared.files(unsaved))
    assert [d.code for d in analysis.diagnostics] == ["E013"]  # `twice` is gone, unsaved
    assert list(shared.cache.entries) == [(library, edited)]


def test_only_the_newest_parse_of_an_edited_library_is_kept(tmp_path: Path) -> None:
    (path,) = _workspace(tmp_path, 1)
    library = real_path(str(tmp_path / "lib.mat"))
    shared = ProgramFiles()
    for step in range(5):
        text = LIBRARY + f"// edit {step}\n"
        analysis = analysis_of(str(path), _material(0), shared.files({library: text}.get))
        shared.analysed("file:///m0.mat", analysis)
        assert list(shared.cache.entries) == [(library, text)]


def test_importers_of_a_file(tmp_path: Path) -> None:
    first, second = _workspace(tmp_path, 2)
    shared = ProgramFiles()
    for index, path in enumerate((first, second)):
        analysis = analysis_of(str(path), _material(index), shared.files(lambda _: None))
        shared.analysed(path.as_uri(), analysis)
    lonely = analysis_of(str(tmp_path / "x.mat"), "material X { output { color = vec3(1) } }")
    shared.analysed("file:///x.mat", lonely)
    assert shared.importers(str(tmp_path / "lib.mat")) == [first.as_uri(), second.as_uri()]
    shared.forget(first.as_uri())
    assert shared.importers(str(tmp_path / "lib.mat")) == [second.as_uri()]
