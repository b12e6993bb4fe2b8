"""`matc graph` and `matc import` with custom nodes and imports (issue 12).

- a call is one node (its name, its ports, its outputs, its doc as tooltip);
  `--expand NAME` / `--expand-all` draw what it holds as a nested cluster
  between its boundary points; golden DOT both ways (tests/golden/dot/custom/),
  drawn by Graphviz and read back as SVG;
- the JSON keeps the file's node definitions and imports, and `matc import`
  writes them back: the same IR and GLSL, on a fixed file and on random files
  whose nodes live in the file and in an imported library under a temp dir.
"""

from __future__ import annotations

import itertools
import json
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import GOLDEN
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_graph import _code, _without, canonical

from matc import cli, ir
from matc.driver import Compilation, CompileOptions, compile_source, load
from matc.graph.build import analysis_graph
from matc.graph.json_io import from_json, to_json
from matc.graph.to_mat import to_mat
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

GOLDEN_DIR = GOLDEN / "dot" / "custom"
SVG = "{http://www.w3.org/2000/svg}"
_counter = itertools.count()

LIBRARY = """/// Twice a value.
node twice(x: any) -> any {
    return x * 2
}

node grain(x: float, scale: float = 3) -> float {
    return fract(x * scale)
}
"""

MAIN = """import "lib/wood.mat"

/// Blends a colour towards itself times a tint.
node TintBlend(base: vec3, tint: vec3 = #ff0000, amount: float = 0.5) -> vec3 {
    tinted = twice(base * tint)
    return lerp(base, tinted, amount)
}

node Split(c: vec4) -> (rgb: vec3, mask: float) {
    return {
        rgb = c.rgb
        mask = c.a
    }
}

node unused(a: float) -> float {
    return a + 1
}

material Custom {
    blend masked(0.5)
    param k: float = 0.3

    s = Split(vec4(0.2, 0.4, 0.6, 0.5))
    t = TintBlend(amount: k, base: s.rgb)

    output {
        color = t * grain(t.g)
        alpha = s.mask
    }
}
"""


def matc(*argv: str) -> int:
    return cli.main(list(argv))


def _write(folder: Path, main: str = MAIN, library: str = LIBRARY) -> Path:
    (folder / "lib").mkdir(exist_ok=True)
    (folder / "lib" / "wood.mat").write_text(library)
    path = folder / f"m{next(_counter)}.mat"
    path.write_text(main)
    return path


def _compile(path: Path) -> Compilation:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions())
    assert compilation.ok, [d.message for d in compilation.diagnostics if d.is_error]
    return compilation


def _dot(path: Path, out: Path, *flags: str) -> str:
    assert matc("graph", str(path), *flags, "-o", str(out)) == 0
    return out.read_text()


def _svg(dot_text: str, folder: Path) -> ET.Element:
    done = subprocess.run(
        ["dot", "-Tsvg"], input=dot_text.encode(), cwd=folder, capture_output=True, check=True
    )
    return ET.fromstring(done.stdout)


def _classes(root: ET.Element, wanted: str) -> list[ET.Element]:
    return [g for g in root.iter(f"{SVG}g") if wanted in (g.get("class") or "").split()]


def _ids(root: ET.Element, wanted: str) -> set[str]:
    return {g.get("id", "") for g in _classes(root, wanted)}


@pytest.mark.parametrize(
    ("name", "flags"),
    [("Custom", ()), ("Custom.expanded", ("--expand-all",))],
    ids=["collapsed", "expanded"],
)
def test_golden_dot(name: str, flags: tuple[str, ...], tmp_path: Path, update_golden: bool) -> None:
    """The DOT of a material with custom nodes, collapsed and expanded; Graphviz draws it."""
    path = _write(tmp_path)
    text = _dot(path, tmp_path / "g.dot", *flags).replace(path.name, "custom.mat")
    golden = GOLDEN_DIR / f"{name}.dot"
    if update_golden:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(text, encoding="utf-8", newline="\n")
    assert golden.exists(), f"no golden {golden}: pytest --update-golden"
    assert text == golden.read_text(encoding="utf-8"), f"{golden.name} differs: --update-golden"
    assert shutil.which("dot") is not None, "Graphviz is missing (scripts/setup.sh)"
    _svg(text, tmp_path)  # Graphviz reads it


def test_a_call_is_one_node_with_its_ports_outputs_and_doc(tmp_path: Path) -> None:
    root = _svg(_dot(_write(tmp_path), tmp_path / "g.dot"), tmp_path)
    calls = _classes(root, "custom")
    assert {g.get("id") for g in calls} == {
        "Custom.s",
        "Custom.t",
        "Custom.output.color.grain_1",
    }
    tint = next(g for g in calls if g.get("id") == "Custom.t")
    texts = " ".join(t.text or "" for t in tint.iter(f"{SVG}text"))
    assert "TintBlend" in texts and "base" in texts and "tint" in texts and "#ff0000" in texts
    tips = [a.get("{http://www.w3.org/1999/xlink}title", "") for a in tint.iter(f"{SVG}a")]
    assert any("Blends a colour towards itself" in tip for tip in tips), tips
    split = next(g for g in calls if g.get("id") == "Custom.s")
    assert "rgb" in " ".join(t.text or "" for t in split.iter(f"{SVG}text"))
    # nothing a call holds is drawn collapsed: not its body, nor the call nested in it
    assert not any("/" in (g.get("id") or "") for g in _classes(root, "matc-node"))
    edges = {t.text for g in _classes(root, "edge") for t in g.iter(f"{SVG}title")}
    assert "Custom.s:out_rgb->Custom.t:in_base" in edges
    assert "Custom.t:out_g->Custom.output.color.grain_1:in_x" in edges


def test_expand_names_one_node_and_nested_calls_stay_collapsed(tmp_path: Path) -> None:
    path = _write(tmp_path)
    root = _svg(_dot(path, tmp_path / "g.dot", "--expand", "TintBlend"), tmp_path)
    clusters = {g.get("id") for g in _classes(root, "cluster")}
    assert "Custom.t" in clusters and "Custom.s" not in clusters
    nodes = _ids(root, "matc-node")
    assert {"Custom.t/in.base", "Custom.t/in.tint", "Custom.t/in.amount", "Custom.t/out"} <= nodes
    assert "Custom.t" not in nodes and "Custom.s" in nodes
    assert "Custom.t/tinted" in nodes  # the call of twice, collapsed inside, is named by it
    edges = {t.text for g in _classes(root, "edge") for t in g.iter(f"{SVG}title")}
    assert "Custom.s:out_rgb->Custom.t/in.base:in_in" in edges  # into the boundary point
    assert "Custom.t/out:out_g->Custom.output.color.grain_1:in_x" in edges
    everything = _svg(_dot(path, tmp_path / "all.dot", "--expand-all"), tmp_path)
    clusters = {g.get("id") for g in _classes(everything, "cluster")}
    assert {"Custom.t", "Custom.s", "Custom.t/tinted"} <= clusters  # nested cluster too


def _round_trip(path: Path) -> str:
    """path -> JSON -> `matc import` beside it -> the same IR, GLSL and JSON."""
    first = _compile(path)
    graph_json = to_json(analysis_graph(first.analysis))
    json_path = path.with_suffix(".json")
    json_path.write_text(graph_json)
    again = path.with_name(path.stem + "_again.mat")
    assert matc("import", str(json_path), "-o", str(again)) == 0
    text = again.read_text()
    assert text == to_mat(from_json(graph_json))
    second = _compile(again)
    for a, b in zip(first.analysis.checked, second.analysis.checked, strict=True):
        assert canonical(a) == canonical(b), text
    for built, rebuilt in zip(first.builds, second.builds, strict=True):
        assert _code(built.shaders.fragment) == _code(rebuilt.shaders.fragment), text
    again_json = to_json(analysis_graph(second.analysis))
    assert _without(json.loads(again_json)) == _without(json.loads(graph_json))
    assert format_file(parse(Source("x.mat", text)).tree, text) == text
    return text


def test_import_writes_back_definitions_and_imports(tmp_path: Path) -> None:
    text = _round_trip(_write(tmp_path))
    assert text.startswith('import "lib/wood.mat"\n\n/// Blends a colour towards itself')
    assert "node unused(a: float) -> float {" in text  # uncalled definitions too
    assert "node Split(c: vec4) -> (rgb: vec3, mask: float) {" in text
    assert "s = Split(" in text and "alpha = s.mask" in text


def test_import_reports_a_broken_definition_in_its_text(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    compilation = _compile(_write(tmp_path))
    data = json.loads(to_json(analysis_graph(compilation.analysis)))
    data["definitions"][0]["body"][0] = "tinted = twice(base * nothing)"
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    assert matc("import", str(path), "-o", str(tmp_path / "out.mat")) == 1
    err = capsys.readouterr().err
    assert "broken.json (node definitions):" in err and "'nothing'" in err
    assert not (tmp_path / "out.mat").exists()


# ---- the property: random files with custom nodes and an imported library ----

TYPES = ("float", "vec3", "any")


@st.composite
def _expr(draw: st.DrawFn, names: list[str], depth: int = 2) -> str:
    if depth == 0 or draw(st.booleans()):
        return draw(st.sampled_from([*names, "0.5", "2", "0.25"]))
    op = draw(st.sampled_from(["+", "-", "*"]))
    return f"({draw(_expr(names, depth - 1))} {op} {draw(_expr(names, depth - 1))})"


@st.composite
def _node(draw: st.DrawFn, name: str, callable_: list[str]) -> str:
    count = draw(st.integers(1, 3))
    ports = [f"p{i}" for i in range(count)]
    types = [draw(st.sampled_from(("float", "any"))) for _ in ports]
    defaults = [i > 0 for i in range(count)]  # a call gives p0 alone: the rest default
    header = ", ".join(
        f"{p}: {t}" + (" = 0.5" if d else "")
        for p, t, d in zip(ports, types, defaults, strict=True)
    )
    body = draw(_expr(ports))
    wrapped: bool = draw(st.booleans())
    if callable_ and wrapped:
        body = f"{draw(st.sampled_from(callable_))}({body})"
    result = "any" if "any" in types else "float"
    doc = f"/// {name}, drawn.\n" if draw(st.booleans()) else ""
    return f"{doc}node {name}({header}) -> {result} {{\n    v = {body}\n    return v * 1.5\n}}\n"


@st.composite
def custom_files(draw: st.DrawFn) -> tuple[str, str]:
    """(main, library): nodes in both, the main file calling them with
    positional, named and defaulted arguments, nested, at float and vec3."""
    library = [draw(_node(f"lib{i}", [f"lib{j}" for j in range(i)])) for i in range(2)]
    known = ["lib0", "lib1"]
    own = [draw(_node(f"own{i}", known + [f"own{j}" for j in range(i)])) for i in range(2)]
    callable_ = known + ["own0", "own1"]
    args = ["k", "0.5", "c.r", "c.g"]
    lines = []
    for i in range(draw(st.integers(1, 3))):
        callee = draw(st.sampled_from(callable_))
        arg = draw(st.sampled_from(args))
        named = draw(st.booleans())
        lines.append(f"    b{i} = {callee}({'p0: ' if named else ''}{arg})")
        args.append(f"b{i}")
    last = args[-1]
    main = (
        'import "lib/nodes.mat"\n\n'
        + "\n".join(own)
        + "\nmaterial R {\n    param k: float = 0.75\n    c = #336699\n"
        + "\n".join(lines)
        + f"\n    output {{\n        color = c * {last}\n    }}\n}}\n"
    )
    return main, "\n".join(library)


@settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(files=custom_files())
def test_random_files_with_custom_nodes_and_imports_round_trip(
    files: tuple[str, str], tmp_path: Path
) -> None:
    main, library = files
    folder = tmp_path / f"r{next(_counter)}"
    folder.mkdir()
    (folder / "lib").mkdir()
    (folder / "lib" / "nodes.mat").write_text(library)
    path = folder / "r.mat"
    path.write_text(main)
    _round_trip(path)


def test_ir_to_syntax_writes_calls_inlined(tmp_path: Path) -> None:
    """matc.syntax.unparse on IR with calls: promotes are their argument or the
    widening constructor, a body's names stay inside it (two calls bind
    `tinted` twice), and the text compiles to the same shaders."""
    from matc.syntax.printer import format_material
    from matc.syntax.unparse import ir_to_syntax

    text = MAIN.replace("blend masked(0.5)", "blend masked(0.5)\n    u = TintBlend(k)")
    text = text.replace("color = t * grain(t.g)", "color = t * grain(t.g) + u")
    first = _compile(_write(tmp_path, text))
    written = "\n".join(format_material(ir_to_syntax(m)) for m in first.analysis.checked)
    assert "vec3_1 = vec3(k)" in written  # the float argument widened to the vec3 port
    assert "t = lerp(" in written and "promote" not in written  # the material's name kept
    assert "tinted" not in written  # a body's name is not the material's
    second = compile_source(Source(str(tmp_path / "w.mat"), written))
    assert second.ok, [d.message for d in second.diagnostics]
    for a, b in zip(first.builds, second.builds, strict=True):  # the same optimised IR
        assert _lean(a.material.ir) == _lean(b.material.ir), written


def _lean(material: ir.Material) -> list[tuple[str, object]]:
    """Each output's value as a tree of (op, attr, value, width, args): the
    optimised IR without names, call stamps and node order (the first has a
    body's names and its calls, which the GLSL writes as functions)."""
    trees: list[object] = []
    for node in material.nodes:
        args = tuple(trees[a] for a in node.args)
        trees.append((node.op, node.attr, node.value, node.width, args))
    return [(name, trees[root]) for name, root in material.outputs]


def test_expand_of_a_node_no_material_calls_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(tmp_path)
    out = tmp_path / "g.dot"
    assert matc("graph", str(path), "--expand", "unused", "-o", str(out)) == 2
    err = capsys.readouterr().err
    assert "--expand unused: no material here calls it" in err and "TintBlend" in err
    assert not out.exists()


def test_a_node_of_an_imported_body_names_its_file(tmp_path: Path) -> None:
    text = _dot(_write(tmp_path), tmp_path / "g.dot", "--expand", "grain")
    fract = next(line for line in text.splitlines() if "kind-fract" in line)
    assert 'tooltip="fract : float \u2014 wood.mat:7"' in fract  # the library's line 7
    assert "result.in" in text  # an edge into a result point names it so


def test_the_editor_finds_each_drawn_call_where_it_is_written(tmp_path: Path) -> None:
    """lsp graph_view: the ids are the SVG's, and a call is at its call, not in its body."""
    from matc_lsp.graph_view import node_locations

    path = _write(tmp_path)
    compilation = _compile(path)
    located = {n["id"]: n["line"] for n in node_locations(compilation.analysis)}
    text = _dot(path, tmp_path / "g.dot")
    drawn = set(re.findall(r'^    "([^"]+)" \[id=', text, re.M))
    assert drawn <= set(located)
    lines = MAIN.splitlines()
    assert lines[located["Custom.s"]].strip().startswith("s = Split(")
    assert lines[located["Custom.t"]].strip().startswith("t = TintBlend(")
    assert "grain(t.g)" in lines[located["Custom.output.color.grain_1"]]


def test_previews_are_named_as_the_diagram_names_its_calls(tmp_path: Path) -> None:
    """--previews: one image per drawn node, a call's its result, by the DOT's ids."""
    pytest.importorskip("moderngl")
    path = _write(tmp_path)
    text = _dot(path, tmp_path / "g.dot", "--previews")
    files = sorted(p.name for p in (tmp_path / "g.previews").glob("*.png"))
    assert "Custom.s.png" in files and "Custom.t.png" in files
    for name in files:
        assert f'IMG SRC="g.previews/{name}"' in text


def test_a_body_that_closes_its_node_is_an_error_not_a_material(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    compilation = _compile(_write(tmp_path))
    data = json.loads(to_json(analysis_graph(compilation.analysis)))
    data["definitions"][2]["body"] = [
        "return a + 1\n}\nmaterial Evil {\n    output {\n        color = 1\n    }\n}\n"
        "node again(a: float) -> float {\n    return a"
    ]
    path = tmp_path / "escape.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "out.mat"
    assert matc("import", str(path), "-o", str(out)) == 1
    assert "must stay inside its node: it reads as material Evil" in capsys.readouterr().err
    assert not out.exists()


@pytest.fixture(scope="module")
def custom_json(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """A folder with the library, and the JSON of MAIN (its definitions and import)."""
    folder = tmp_path_factory.mktemp("fuzz")
    return folder, to_json(analysis_graph(_compile(_write(folder)).analysis))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    where=st.sampled_from(["body", "default", "doc", "type", "result", "import"]),
    text=st.text(st.sampled_from(list('ab1 .,:=+*(){}"#/\n\\-')), max_size=30),
)
def test_definitions_of_any_text_never_crash_import(
    where: str, text: str, custom_json: tuple[Path, str]
) -> None:
    """matc import of definitions holding any text: written, or messages and exit 1."""
    folder, graph_json = custom_json
    data = json.loads(graph_json)
    definition = data["definitions"][0]
    if where == "body":
        definition["body"][0] = text
    elif where == "default":
        definition["ports"][1]["default"] = text
    elif where == "import":
        data["imports"] = [text]
    else:
        definition[where] = text
    path = folder / f"f{next(_counter)}.json"
    path.write_text(json.dumps(data))
    assert matc("import", str(path), "-o", str(folder / "out.mat")) in (0, 1)
