"""Byte-for-byte output of random materials, before and after a change to the compiler.

    .venv/bin/python bench/identical.py write DIR --count 300   # random .mat files into DIR
    .venv/bin/python bench/identical.py dump DIR OUT.txt        # their output, every target
    .venv/bin/python bench/identical.py compare DIR BASE_TREE   # dump with both trees, compare

`write` draws the files with a fixed seed from tests/strategies.py: materials
(tricky names, comments, several materials a file, masked and translucent
blends) and about one file in four a program of custom nodes (functions shared by
their calls, loose ports). `dump` compiles each file for glsl400, glsl300es,
vulkan (its GLSL; no SPIR-V), wgsl and hlsl, and writes every file `matc build`
would write for it (shaders and manifests) or its diagnostics, in one text.
`compare` runs `dump` twice, in processes of their own, one with BASE_TREE's
`compiler/`, `grammar/` and `lsp/` first on the path (a `git worktree` of the
commit before the change), and says whether the two texts are the same and, if
not, the first file where they differ. The exit status is 1 when they differ.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GLSL_TARGETS = ("glsl400", "glsl300es", "vulkan")
OTHER_TARGETS = ("wgsl", "hlsl")
CUSTOM_EVERY = 4  # about one file in four is a custom-node program


def write(folder: Path, count: int, seed: int) -> None:
    """`count` files drawn with `seed` (hypothesis, derandomised by the seed)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as with_seed
    from hypothesis import strategies as st
    from strategies import custom_texts, materials  # type: ignore[import-not-found]

    folder.mkdir(parents=True, exist_ok=True)
    texts: list[str] = []

    @with_seed(seed)
    @settings(
        max_examples=count,
        database=None,
        phases=[Phase.generate],
        suppress_health_check=list(HealthCheck),
        deadline=None,
    )
    @given(st.data())
    def draw(data: st.DataObject) -> None:
        custom = data.draw(st.integers(1, CUSTOM_EVERY)) == CUSTOM_EVERY
        texts.append(data.draw(custom_texts() if custom else materials(max_materials=3)))

    draw()
    for index, text in enumerate(texts):
        (folder / f"m{index:04d}.mat").write_text(text, encoding="utf-8", newline="")
    print(f"{len(texts)} files in {folder}")


def dump(folder: Path, out: Path) -> None:
    from matc import __version__
    from matc.backends.hlsl.output import material_files as hlsl_files
    from matc.backends.wgsl.output import material_files as wgsl_files
    from matc.driver import CompileOptions, compile_source, load

    parts: list[str] = []
    for path in sorted(folder.glob("*.mat")):
        source, problem = load(str(path))
        assert problem is None, path
        for target in (*GLSL_TARGETS, *OTHER_TARGETS):
            glsl = target if target in GLSL_TARGETS else "glsl400"
            compilation = compile_source(source, CompileOptions(target=glsl))
            parts.append(f"==== {path.name} {target}\n")
            for d in compilation.diagnostics:
                parts.append(f"{d.code} {d.span.start}-{d.span.end} {d.message}\n")
            sources = compilation.analysis.sources
            for build in compilation.builds:
                if target == "wgsl":
                    files = wgsl_files(build.material, build.manifest, sources, "o", __version__)
                elif target == "hlsl":
                    files = hlsl_files(build.material, build.manifest, sources, "o", __version__)
                else:
                    shaders, name = build.shaders, build.material.ir.name
                    files = {
                        f"{name}.frag": shaders.fragment,
                        f"{name}.vert": shaders.vertex,
                        f"{name}.json": build.manifest.text("o"),
                    }
                for name, text in sorted(files.items()):
                    shown = text if isinstance(text, str) else text.hex()
                    parts.append(f"---- {name}\n{shown}\n")
    out.write_text("".join(parts), encoding="utf-8")


def compare(folder: Path, base: Path) -> int:
    texts = []
    for tree in (base, ROOT):
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(str(tree / p) for p in ("compiler", "grammar", "lsp"))
        out = folder / f"dump-{'base' if tree == base else 'this'}.txt"
        command = [sys.executable, str(Path(__file__).resolve()), "dump", str(folder), str(out)]
        subprocess.run(command, check=True, env=env)
        texts.append(out.read_text(encoding="utf-8"))
    files = len(list(folder.glob("*.mat")))
    if texts[0] == texts[1]:
        sections = texts[0].count("\n==== ") + 1
        print(f"identical: {files} files, {sections} file-target outputs, {len(texts[0]):,} chars")
        return 0
    first = next(i for i, (a, b) in enumerate(zip(*texts, strict=False)) if a != b)
    header = texts[0].rfind("==== ", 0, first)
    print(f"DIFFERENT, first in: {texts[0][header : texts[0].index(chr(10), header)]}")
    return 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    w = commands.add_parser("write")
    w.add_argument("folder", type=Path)
    w.add_argument("--count", type=int, default=300)
    w.add_argument("--seed", type=int, default=16)
    d = commands.add_parser("dump")
    d.add_argument("folder", type=Path)
    d.add_argument("out", type=Path)
    c = commands.add_parser("compare")
    c.add_argument("folder", type=Path)
    c.add_argument("base", type=Path)
    args = parser.parse_args()
    if args.command == "write":
        write(args.folder, args.count, args.seed)
    elif args.command == "dump":
        dump(args.folder, args.out)
    else:
        return compare(args.folder, args.base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
