"""ARCHITECTURE.md against the tree: every path and module it names exists, and
the import invariants it states hold.

Imports are read with `ast` (nothing is imported), including the imports inside
functions: a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
import re
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COMPILER = ROOT / "compiler"
ARCHITECTURE = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
TOP_LEVEL = ("compiler/", "lsp/", "grammar/", "tests/", "editors/", "docs/", "bench/", "scripts/")
BACKEND_PACKAGES = ("glsl", "wgsl", "hlsl")
SEMANTIC = (
    "matc.ir",
    "matc.resolve",
    "matc.check",
    "matc.evaluate",
    "matc.liveness",
    "matc.passes",
)
PROTOCOL_LIBRARIES = ("pygls", "lsprotocol")
PACKAGE_ROOTS = {"matc": COMPILER, "matc_lsp": ROOT / "lsp", "matc_grammar": ROOT / "grammar"}


def _quoted() -> list[str]:
    """Every `code` span of ARCHITECTURE.md, split at commas and spaces."""
    spans = re.findall(r"`([^`\n]+)`", ARCHITECTURE)
    return [word.strip("(),:;") for span in spans for word in re.split(r"[\s,]+", span)]


def _named_paths() -> list[str]:
    """Paths (`a/b.py`, `a/`) and module files (`plan.py`)."""
    pattern = r"[\w./-]+/|[\w./-]+\.(py|lark|js|json|md)"
    return sorted({w for w in _quoted() if re.fullmatch(pattern, w)})


def _named_modules() -> list[str]:
    return sorted({w for w in _quoted() if re.fullmatch(r"matc(_lsp|_grammar)?(\.\w+)+", w)})


def _module_file(module: str) -> Path | None:
    base = PACKAGE_ROOTS[module.split(".")[0]].joinpath(*module.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _defines(path: Path, name: str) -> bool:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and node.name == name:
            return True
        targets = node.targets if isinstance(node, ast.Assign) else []
        if isinstance(node, ast.AnnAssign):
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            return True
        imports = node.names if isinstance(node, ast.ImportFrom | ast.Import) else []
        if any((a.asname or a.name) == name for a in imports):
            return True
    return False


def _path_exists(path: str) -> bool:
    """A path from the repository root when it starts with a top-level folder;
    otherwise relative to compiler/matc/ (as ARCHITECTURE.md says), or a file
    of that name inside a package folder (a stage's own modules, named in its
    paragraph)."""
    if path.startswith(TOP_LEVEL):
        return (ROOT / path.rstrip("/")).exists() or "<" in path
    if (COMPILER / "matc" / path.rstrip("/")).exists():
        return True
    packages = (COMPILER / "matc", ROOT / "lsp" / "matc_lsp", ROOT / "grammar" / "matc_grammar")
    return any(
        p.as_posix().endswith("/" + path.rstrip("/")) for pkg in packages for p in pkg.rglob("*")
    )


def test_architecture_names_real_paths() -> None:
    named = _named_paths()
    assert any(p.startswith("compiler/") for p in named), "no path found: the pattern is wrong"
    missing = [p for p in named if not _path_exists(p)]
    assert not missing, f"ARCHITECTURE.md names paths that do not exist: {missing}"


def test_architecture_names_real_modules() -> None:
    named = _named_modules()
    missing = []
    for module in named:
        if _module_file(module):
            continue
        parent, _, name = module.rpartition(".")
        owner = _module_file(parent) if "." in parent or parent in PACKAGE_ROOTS else None
        if owner is None or not _defines(owner, name):
            missing.append(module)
    assert not missing, f"ARCHITECTURE.md names modules that do not exist: {missing}"


def _module_name(path: Path) -> str:
    parts = path.relative_to(COMPILER).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def _imports() -> dict[str, frozenset[str]]:
    """Each compiler module -> what it imports: modules and `module.name`s."""
    found = {}
    for path in sorted((COMPILER / "matc").rglob("*.py")):
        module = _module_name(path)
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        names: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, *([base] if base else [])])
                names.add(base)
                names.update(f"{base}.{a.name}" for a in node.names)
        found[module] = frozenset(names)
    return found


def _within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def test_the_module_walk_sees_the_compiler() -> None:
    imports = _imports()
    assert {"matc.check", "matc.backends.glsl.writer", "matc.passes.fold"} <= imports.keys()
    assert "matc.backends.plan" in imports["matc.backends.glsl.writer"]


def test_the_compiler_imports_no_editor_protocol() -> None:
    offending = {
        module: sorted(n for n in names if any(_within(n, lib) for lib in PROTOCOL_LIBRARIES))
        for module, names in _imports().items()
    }
    offending = {m: n for m, n in offending.items() if n}
    assert not offending, f"compiler modules import an editor protocol library: {offending}"


def test_semantic_modules_import_no_backend() -> None:
    offending = {
        module: sorted(n for n in names if _within(n, "matc.backends"))
        for module, names in _imports().items()
        if any(_within(module, s) for s in SEMANTIC)
    }
    offending = {m: n for m, n in offending.items() if n}
    assert not offending, f"semantic modules import a backend: {offending}"


def test_no_backend_imports_another() -> None:
    offending = {}
    for module, names in _imports().items():
        own = next((b for b in BACKEND_PACKAGES if _within(module, f"matc.backends.{b}")), None)
        if own is None:
            continue
        others = [b for b in BACKEND_PACKAGES if b != own]
        bad = sorted(n for n in names for b in others if _within(n, f"matc.backends.{b}"))
        if bad:
            offending[module] = bad
    assert not offending, f"a backend package imports another: {offending}"


def test_shared_backend_modules_import_no_target() -> None:
    """What the backends share (every module of matc.backends outside a target
    package) is target-neutral; the registry (`matc.backends` itself, whose
    `implementation_tables` gathers the targets' tables) is the one exception."""
    targets = [f"matc.backends.{b}" for b in BACKEND_PACKAGES]
    shared = {
        module: names
        for module, names in _imports().items()
        if _within(module, "matc.backends")
        and module != "matc.backends"
        and not any(_within(module, t) for t in targets)
    }
    assert {"matc.backends.shader_interface", "matc.backends.manifest"} <= shared.keys()
    offending = {
        module: sorted(n for n in names if any(_within(n, t) for t in targets))
        for module, names in shared.items()
    }
    offending = {m: n for m, n in offending.items() if n}
    assert not offending, f"shared backend modules import a target package: {offending}"
