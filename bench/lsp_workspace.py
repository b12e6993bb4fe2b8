"""The language server's analysis of a workspace that imports one library (a
benchmark script, not a test).

    .venv/bin/python bench/lsp_workspace.py            # 100 files, a 40-node library
    .venv/bin/python bench/lsp_workspace.py --quick    # fewer repeats

Writes a library of NODES custom nodes (each BINDINGS bindings long) and FILES
materials that import it and call three of its nodes, into a temporary folder;
then analyses every file as the server does (matc_lsp.features.analysis_of with
the reader of matc_lsp.imported.ProgramFiles), in one run:

- with the cache: one ProgramFiles for all files, as the server keeps it, so
  the library is parsed once;
- without: a fresh FileCache per file, so each file parses the library again
  (what the server did before it kept one).

Prints the median analysis time per file of each (ms, over the FILES files,
the best of REPEATS sweeps), their ratio, and how many times the library was
parsed. Target: with the cache, a file's analysis costs no more than a file
that imports nothing would plus the calls' own resolve and check (the library
is not re-analysed per file): at least 2x faster than without. Prints PASS or
FAIL; the exit status is always 0.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from matc.imports import FileCache
from matc_lsp.features import analysis_of
from matc_lsp.imported import ProgramFiles

FILES = 100
NODES = 40
BINDINGS = 25
TARGET_RATIO = 2.0


def library() -> str:
    """NODES nodes, each a chain of BINDINGS bindings over its two ports."""
    out = []
    for n in range(NODES):
        lines = [f"/// Node {n}.", f"node n{n}(a: vec3, k: float = 0.5) -> vec3 {{", "    b0 = a"]
        for i in range(1, BINDINGS):
            lines.append(f"    b{i} = lerp(b{i - 1}, a * k, {i / BINDINGS:.3f}) + {n}")
        lines += [f"    return b{BINDINGS - 1}", "}", ""]
        out.append("\n".join(lines))
    return "\n".join(out)


def material(index: int) -> str:
    first, second, third = ((index + j * 7) % NODES for j in range(3))
    return f"""import "lib/library.mat"

material M{index} {{
    param tint: vec3 = #8fd16a
    x = n{first}(tint)
    y = n{second}(x, k: 0.25)
    output {{ color = n{third}(y) * 0.5 }}
}}
"""


def write(folder: Path) -> list[tuple[str, str]]:
    (folder / "lib").mkdir()
    (folder / "lib" / "library.mat").write_text(library())
    files = []
    for index in range(FILES):
        path, text = folder / f"m{index:03d}.mat", material(index)
        path.write_text(text)
        files.append((str(path), text))
    return files


def sweep(files: list[tuple[str, str]], cached: bool) -> tuple[list[float], int]:
    """Each file's analysis time (ms), and how many times the library was parsed."""
    shared = ProgramFiles()
    parses = 0
    times = []
    for path, text in files:
        program = shared if cached else ProgramFiles(FileCache())
        reading = program.files(lambda _path: None)  # no open documents
        before = len(program.cache.entries)
        start = time.perf_counter()
        analysis = analysis_of(path, text, reading)
        times.append((time.perf_counter() - start) * 1000)
        assert not analysis.has_errors, analysis.diagnostics[:3]
        parses += len(program.cache.entries) - before
    return times, parses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    repeats = 2 if parser.parse_args().quick else 5
    with tempfile.TemporaryDirectory(prefix="matc-lsp-workspace-") as folder:
        files = write(Path(folder))
        sweep(files[:5], True)  # warm up imports and the parser's tables
        results = {}
        for cached in (True, False):
            runs = [sweep(files, cached) for _ in range(repeats)]
            best = min(statistics.median(times) for times, _ in runs)
            results[cached] = (best, runs[0][1])
    (with_cache, parses_with), (without, parses_without) = results[True], results[False]
    print(f"{FILES} files importing one library of {NODES} nodes x {BINDINGS} bindings")
    print(f"{'':16}{'ms per file':>12}{'library parses':>16}")
    print(f"{'with the cache':16}{with_cache:12.2f}{parses_with:16d}")
    print(f"{'without':16}{without:12.2f}{parses_without:16d}")
    ratio = without / with_cache
    ok = ratio >= TARGET_RATIO and parses_with == 1
    verdict = "PASS" if ok else "FAIL"
    print(f"{verdict}: {ratio:.1f}x faster with the cache (target {TARGET_RATIO}x)")


if __name__ == "__main__":
    main()
