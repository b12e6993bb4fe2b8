"""Custom nodes and imports under random input (issue 12).

(a) A call costs nothing a hand-written copy would not: random materials that
    call random custom nodes (fixed and generic ports, defaults, named outputs,
    nested calls; the nodes in the file or each in a library) and their
    hand-inlined twins (tests/strategies.py: `inlined_text`) compile to the
    same optimised IR, names, spans and node order aside, at -O and at -O0.
(b) Bad input never crashes: programs drawn without regard to the rules,
    then damaged (mutated bytes, imports of missing files, of themselves, of
    each other in a cycle, of odd paths, of a non-UTF-8 file) give `matc check`
    and `matc build` a diagnostic with a known code inside the file it names,
    exit 1 exactly when there is an error, and a failed build writes nothing.
"""

from __future__ import annotations

import itertools
import json
import os
import re
from pathlib import Path
from typing import Any

import pytest
import strategies
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from strategies import CustomProgram, called_files, custom_programs, inlined_text

from matc import cli, ir
from matc.diagnostics import CODES, Diagnostic
from matc.driver import Compilation, CompileOptions, analyse, compile_source, load
from matc.syntax.source import LINE_BREAK, Source

SCALE = max(1, int(os.environ.get("MATC_PROPERTY_SCALE", "1")))
SETTINGS = settings(
    max_examples=60 * SCALE,
    deadline=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.function_scoped_fixture,
    ],
)
_folders = itertools.count()
WOOD = (strategies.EXAMPLES / "textures" / "wood.png").read_bytes()


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("custom_nodes")


def _write(workspace: Path, files: dict[str, bytes]) -> Path:
    """The files in a fresh folder, with the texture they read beside the main
    file and in the libraries' folder; the first is the main file."""
    folder = workspace / f"p{next(_folders)}"
    (folder / strategies.LIBRARIES).mkdir(parents=True)
    for place in (folder, folder / strategies.LIBRARIES):
        (place / strategies.TWIN_TEXTURE).write_bytes(WOOD)
    for name, data in files.items():
        (folder / name).write_bytes(data)
    return folder / next(iter(files))


def _compile(path: Path, optimise: bool) -> Compilation:
    source, problem = load(str(path))
    assert problem is None
    return compile_source(source, CompileOptions(optimise=optimise))


def _terms(material: ir.Material) -> list[tuple[str, object]]:
    """What each output computes, as terms (op, width, value, attr, argument
    terms): no names, spans, call marks or node order."""
    terms: list[object] = []
    for node in material.nodes:
        terms.append(
            (node.op, node.width, node.value, node.attr, tuple(terms[a] for a in node.args))
        )
    return sorted((field, terms[node]) for field, node in material.outputs)


def _shape(compilation: Compilation) -> list[object]:
    errors = [d for d in compilation.diagnostics if d.is_error]
    assert not errors, errors
    return [_terms(b.material.ir) for b in compilation.builds]


# ---- (a) calls and their hand-inlined twins ----


@SETTINGS
@given(program=custom_programs(), libraries=st.booleans(), optimise=st.booleans())
def test_calls_compile_to_the_ir_of_their_hand_inlined_twins(
    program: CustomProgram, libraries: bool, optimise: bool, workspace: Path
) -> None:
    files = called_files(program, libraries)
    called = _write(workspace, {n: t.encode() for n, t in files.items()})
    twin_text = inlined_text(program, libraries)
    twin = _write(workspace, {"twin.mat": twin_text.encode()})
    event("libraries" if libraries else "one file")
    event(f"{sum(n.outputs[0][0] != '' for n in program.nodes)} nodes with named outputs")
    by_call, by_hand = _compile(called, optimise), _compile(twin, optimise)
    assert _shape(by_call) == _shape(by_hand), "\n".join([*files.values(), twin_text])


FEATURES = (
    "any",
    "named outputs",
    "defaults",
    "defaults left out",
    "named arguments",
    "nested",
    "textures in nodes",
)


def test_the_twin_has_no_call_and_the_generator_draws_what_it_should() -> None:
    """Generic ports, defaults (and calls leaving them out), named outputs and
    arguments, nested calls all come up."""
    seen: set[str] = set()

    @settings(max_examples=200, deadline=None, database=None)
    @given(program=custom_programs())
    def look(program: CustomProgram) -> None:
        twin = inlined_text(program)
        assert "node " not in twin and not re.search(r"\bn[0-9]\(", twin)
        seen.update(_features(program))

    look()
    assert seen == set(FEATURES)


def _features(program: CustomProgram) -> set[str]:
    text = called_files(program, False)["main.mat"]
    found = {
        "any": ": any" in text,
        "named outputs": any(n.outputs[0][0] for n in program.nodes),
        "defaults": any(p.default for n in program.nodes for p in n.ports),
        "defaults left out": any(_leaves_out(program, c) for c in _calls(program)),
        "named arguments": any(any(c.ports) for c in _calls(program)),
        "nested": any(re.search(r"\bn[0-9]\(", n.text().split("{", 1)[1]) for n in program.nodes),
        "textures in nodes": any("texture(" in n.text() for n in program.nodes),
    }
    return {name for name, yes in found.items() if yes}


def _calls(program: CustomProgram) -> list[strategies.Expr]:
    values = [program.color] + [e for n in program.nodes for _, e in n.bindings]
    values += [e for n in program.nodes for _, _, e in n.outputs]
    found = []
    while values:
        value = values.pop()
        found += [value] if value.kind == "call" else []
        values.extend(value.args)
    return found


def _leaves_out(program: CustomProgram, call: strategies.Expr) -> bool:
    node = next(n for n in program.nodes if n.name == call.text)
    return len(call.args) < len(node.ports)


# ---- (b) bad input: a diagnostic with a code, never a traceback ----

ODD_IMPORTS = (
    "missing.mat",
    "",
    "/",
    ".",
    "..",
    "std/nope.mat",
    "std/",
    "sub",
    "main.mat",
    "binary.mat",
    "/dev/null",
    "lib_n0.mat",
    "lib/lib_n0.mat",
    "lib/",
)


@st.composite
def damaged_programs(draw: st.DrawFn) -> dict[str, bytes]:
    """A loose program's files, main.mat first, after damage."""
    program = draw(custom_programs(loose=True))
    files = {n: t.encode() for n, t in called_files(program, draw(st.booleans())).items()}
    for _ in range(draw(st.integers(0, 3))):
        name = draw(st.sampled_from(sorted(files)))
        kind = draw(st.sampled_from(["mutate", "import", "cycle"]))
        if kind == "mutate":
            files[name] = draw(strategies._mutation(files[name]))
        elif kind == "import":
            path = draw(st.sampled_from(ODD_IMPORTS))
            files[name] = f'import "{path}"\n'.encode() + files[name]
        else:  # a library imports main.mat: a cycle through it (main.mat: itself)
            up = "../" if name.startswith(strategies.LIBRARIES) else ""
            files[name] = f'import "{up}main.mat"\n'.encode() + files[name]
    files["binary.mat"] = b"node \xff\xfe(x: float) -> float { return x }\n"
    return files


def _inside(text: str, line: int, column: int) -> bool:
    lines = LINE_BREAK.split(text)
    return 1 <= line <= len(lines) and 1 <= column <= len(lines[line - 1]) + 1


def _check_json(main: Path, capsys: Any) -> tuple[int, list[dict[str, Any]]]:
    capsys.readouterr()
    status = cli.main(["check", "--diagnostics-format", "json", str(main)])
    diagnostics: list[dict[str, Any]] = json.loads(capsys.readouterr().err)
    return status, diagnostics


def _assert_located(diagnostic: dict[str, Any], folder: Path) -> None:
    assert diagnostic["code"] in CODES, diagnostic
    path = Path(diagnostic["file"])
    assert path.resolve().is_relative_to(folder.resolve()), path  # a file of the program
    text = path.read_bytes().decode("utf-8", errors="replace") if path.is_file() else ""
    assert 0 <= diagnostic["start"] <= diagnostic["end"] <= len(text), diagnostic
    assert _inside(text, diagnostic["line"], diagnostic["column"]), diagnostic
    assert _inside(text, diagnostic["end_line"], diagnostic["end_column"]), diagnostic


@SETTINGS
@given(files=damaged_programs())
def test_damaged_programs_are_diagnostics_never_tracebacks(
    files: dict[str, bytes], workspace: Path, capsys: Any
) -> None:
    main = _write(workspace, files)
    (main.parent / "sub").mkdir()
    status, diagnostics = _check_json(main, capsys)
    assert status in (0, 1)
    errors = [d for d in diagnostics if d["severity"] == "error"]
    assert status == (1 if errors else 0), diagnostics
    for diagnostic in diagnostics:
        _assert_located(diagnostic, main.parent)
    event(f"check exits {status}")
    for code in sorted({d["code"] for d in errors}):
        event(code)
    out = main.parent / "out"
    built = cli.main(["build", str(main), "-o", str(out), "-MD"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if errors or built:
        assert built == 1 and not out.exists(), err
        assert "error[" in err
    else:
        assert built == 0 and out.is_dir(), err


# ---- what these found ----

WIDENING = "node f(a: any, b: vec3) -> any {\n    return a * b\n}\n"


def _errors(text: str) -> list[Diagnostic]:
    analysis = analyse(Source("w.mat", text))
    return [d for d in analysis.diagnostics if d.is_error]


def test_a_generic_result_is_as_wide_as_the_calls_any_arguments() -> None:
    """It was as wide as the value returned: `f(float, vec3)` gave a vec3
    where the result, like the `any` port, is a float at that call."""
    on_float = (
        WIDENING + "material M {\n    param k: float = 1\n    output { color = f(k, #ff0000) }\n}\n"
    )
    (error,) = _errors(on_float)
    assert (error.code, error.message) == ("E022", "the result of f is a float; this is a vec3")
    assert error.span.start == WIDENING.index("a * b")
    assert any("widest argument the call gives an 'any' port" in n for n in error.notes)
    on_vec3 = on_float.replace("param k: float = 1", "param k: vec3 = #336699")
    assert _errors(on_vec3) == []
    picked = on_float.replace("f(k, #ff0000)", "vec3(g(k))").replace(
        "node f", "node g(a: any) -> any {\n    return f(a, #ff0000).x\n}\n\nnode f"
    )
    assert [e.code for e in _errors(picked)] == ["E022"]  # at f's return, called inside g
