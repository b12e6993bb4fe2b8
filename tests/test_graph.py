"""`matc graph` and `matc import`: the node diagram and the graph <-> text round trip.

- golden DOT for every example material (tests/golden/dot/, regenerated with
  `pytest --update-golden`, which also redraws docs/graphs/<Material>.png);
- the SVG parses as XML and holds one node group per live IR node that is drawn
  and one edge per connection, each between the right ports (edge titles are
  `tail:port->head:port`), worked out here from the IR independently of
  matc.graph; ids and tooltips; PNG renders; --include-unused draws what is
  left out dashed; --previews; the missing-`dot` error with PATH emptied;
  200 nodes without overlapping nodes; determinism;
- the round trip: every example and random valid .mat (tests/strategies.py) ->
  JSON -> .mat -> the same IR (compared modulo node order, spans, and the nodes
  of param defaults and the cutoff, which are compiled into values) and the
  same GLSL (modulo comments, which carry line numbers); the JSON of the text
  written back is the JSON again; broken JSON gives messages and exit 1, never
  a traceback (a hypothesis fuzz of mutated graphs).
"""

from __future__ import annotations

import copy
import itertools
import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
from conftest import EXAMPLES, GOLDEN, ROOT, example_files
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import materials

from matc import cli, ir
from matc.driver import Compilation, CompileOptions, compile_source, load
from matc.evaluate import decision, folded_values
from matc.graph.build import analysis_graph, build_graph
from matc.graph.dot import dot_text
from matc.graph.json_io import from_json, json_spans, to_json
from matc.graph.model import GraphError
from matc.graph.to_mat import to_mat
from matc.ir.nodes import BY_NAME, PortKind
from matc.liveness import effective_reads, unneeded_fields
from matc.syntax.parser import parse
from matc.syntax.printer import format_file
from matc.syntax.source import Source

DOT_GOLDEN = GOLDEN / "dot"
DOCS_GRAPHS = ROOT / "docs" / "graphs"
SVG = "{http://www.w3.org/2000/svg}"
XLINK = "{http://www.w3.org/1999/xlink}"
HAS_DOT = shutil.which("dot") is not None
needs_dot = pytest.mark.skipif(not HAS_DOT, reason="Graphviz is missing (scripts/setup.sh)")
_counter = itertools.count()


def _registered() -> bool:
    parser = cli._parser()
    commands = next(a for a in parser._actions if a.dest == "command")
    return "graph" in getattr(commands, "choices", {})


def matc(*argv: str) -> int:
    """Run `matc graph|import ...` in process."""
    return cli.main(list(argv))


def _compile(path: Path | str, material: str | None = None) -> Compilation:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source, CompileOptions(material=material))
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    return compilation


def example_materials() -> list[tuple[Path, str]]:
    out = []
    for path in example_files():
        tree = parse(Source(str(path), path.read_text())).tree
        out += [(path, m.name.text) for m in tree.materials]
    return out


EXAMPLE_MATERIALS = example_materials()
IDS = [name for _, name in EXAMPLE_MATERIALS]


# ---- what the diagram must show, worked out from the IR alone ----


def expected_diagram(material: ir.Material, ids: dict[int, str]) -> tuple[int, set[str]]:
    """(the number of node groups, the edge titles) of a diagram without unused
    nodes, from the rules of the graph view: operator nodes are nodes; a port
    left to its default has no edge; an anonymous one-component swizzle of a
    drawn node is the edge from that component port; param-default and cutoff
    expressions are not drawn; only what the shader keeps is drawn."""
    nodes = material.nodes
    values = folded_values(nodes)
    live = effective_reads(material, values)
    for index in range(len(nodes) - 1, -1, -1):  # and the constant that absorbs: x * 0
        found = decision(nodes[index], values) if live[index] else None
        if found is not None and found.by:
            for position in found.by:
                live[nodes[index].args[position]] = True
        elif live[index]:
            for arg in nodes[index].args:
                live[arg] = True
    unneeded = unneeded_fields(material, values)
    defaulted = {
        arg
        for node in nodes
        if node.op in BY_NAME and node.op not in ("vec2", "vec3", "vec4", "swizzle")
        for arg, span in zip(node.args, node.arg_spans, strict=False)
        if span == node.span
    }
    as_edge: set[int] = set()
    for index, node in enumerate(nodes):
        single = node.op == "swizzle" and len(node.attr) == 1 and node.name is None
        if single and node.args[0] not in as_edge:
            as_edge.add(index)

    def tail(arg: int) -> str:
        if arg in as_edge:
            base = nodes[arg].args[0]
            letter = (
                "rgba"["xyzw".index(nodes[arg].attr)]
                if nodes[arg].attr in "xyzw"
                else nodes[arg].attr
            )
            port = f"out_{letter}" if nodes[base].width > 1 else "out"
            return f"{ids[base]}:{port}"
        return f"{ids[arg]}:out"

    drawn = [i for i, n in enumerate(nodes) if live[i] and i not in as_edge and i not in defaulted]
    edges: set[str] = set()
    for index in drawn:
        node = nodes[index]
        if node.op == "swizzle":
            ports = ["in"]
        elif node.op in ("vec2", "vec3", "vec4"):
            ports, offset = [], 0
            for arg in node.args:
                size = node.width if len(node.args) == 1 else nodes[arg].width
                ports.append("rgba"[offset : offset + size])
                offset += size
        elif node.op in BY_NAME:
            ports = [p.name for p in BY_NAME[node.op].ports if p.kind is not PortKind.PATH]
        else:
            ports = []
        for port, arg in zip(ports, node.args, strict=True):
            if arg not in defaulted and live[arg]:
                edges.add(f"{tail(arg)}->{ids[index]}:in_{port}")
    for field, node_index in material.outputs:
        if field not in unneeded and live[node_index]:
            edges.add(f"{tail(node_index)}->{material.name}.output:in_{field}")
    return len(drawn) + 1, edges


def _svg(path: Path) -> ET.Element:
    return ET.parse(path).getroot()


def _groups(root: ET.Element, kind: str) -> list[ET.Element]:
    return [g for g in root.iter(f"{SVG}g") if kind in (g.get("class") or "").split()]


def _title(group: ET.Element) -> str:
    title = group.find(f"{SVG}title")
    assert title is not None and title.text is not None
    return title.text


def _dashed(group: ET.Element) -> bool:
    return any(
        element.get("stroke-dasharray")
        for element in group.iter()
        if element.tag in (f"{SVG}path", f"{SVG}polygon")
    )


# ---- golden DOT ----


@pytest.mark.parametrize(("path", "name"), EXAMPLE_MATERIALS, ids=IDS)
def test_golden_dot(path: Path, name: str, update_golden: bool) -> None:
    compilation = _compile(path, name)
    text = dot_text(compilation, str(DOT_GOLDEN))
    assert text == dot_text(_compile(path, name), str(DOT_GOLDEN)), "not deterministic"
    golden = DOT_GOLDEN / f"{name}.dot"
    if update_golden:
        DOT_GOLDEN.mkdir(parents=True, exist_ok=True)
        golden.write_text(text, encoding="utf-8", newline="\n")
    assert golden.exists(), f"no golden {golden.name}: pytest --update-golden"
    assert text == golden.read_text(encoding="utf-8"), f"{golden.name} differs: --update-golden"


@needs_dot
@pytest.mark.parametrize(("path", "name"), EXAMPLE_MATERIALS, ids=IDS)
def test_docs_graphs(path: Path, name: str, update_golden: bool, tmp_path: Path) -> None:
    """docs/graphs/<Material>.png (for the README), with previews; redrawn with
    --update-golden."""
    target = DOCS_GRAPHS / f"{name}.png"
    if update_golden:
        assert matc("graph", str(path), "--material", name, "--previews", "-o", str(target)) == 0
    assert target.exists(), f"no {target}: pytest --update-golden"
    from PIL import Image

    with Image.open(target) as image:
        assert image.width >= 300 and image.height >= 150


# ---- SVG: nodes, edges, ids, tooltips ----


@needs_dot
@pytest.mark.parametrize(("path", "name"), EXAMPLE_MATERIALS, ids=IDS)
def test_svg_has_a_group_per_drawn_node_and_an_edge_per_connection(
    path: Path, name: str, tmp_path: Path
) -> None:
    out = tmp_path / f"{name}.svg"
    assert matc("graph", str(path), "--material", name, "-o", str(out)) == 0
    root = _svg(out)
    compilation = _compile(path, name)
    material = compilation.analysis.checked[0]
    if material.calls:
        # This oracle models the built-in nodes only; how a custom node's call
        # is drawn (one node, its ports, its doc; expanded as a cluster) is
        # tests/test_graph_custom.py's, against golden DOT and SVG.
        assert len([m for _, m in EXAMPLE_MATERIALS]) > 3
        return
    graph = build_graph(compilation.analysis.source, [material]).materials[0]
    ids = {n.index: n.id for n in graph.nodes if n.index >= 0}
    count, edges = expected_diagram(material, ids)
    nodes = _groups(root, "node")
    assert len(nodes) == count
    titles = [_title(g) for g in _groups(root, "edge")]
    assert len(titles) == len(set(titles))
    assert set(titles) == edges
    # Ids are derived from binding names; every node has a tooltip with file:line.
    by_id = {g.get("id"): g for g in nodes}
    assert f"{name}.output" in by_id
    for binding in material.bindings:
        if material.nodes[binding.node].name == binding.name and binding.node in ids:
            assert f"{name}.{binding.name}" in by_id
    for param in material.params:
        assert f"{name}.{param.name}" in by_id
    source = os.path.basename(str(path))
    for group in nodes:
        links = [a for a in group.iter(f"{SVG}a") if a.get(f"{XLINK}title")]
        assert links, f"{group.get('id')} has no tooltip"
        tooltip = links[0].get(f"{XLINK}title") or ""
        assert re.search(rf"{re.escape(source)}:\d+", tooltip), tooltip


def test_ids_tooltips_and_ports_of_redwood() -> None:
    compilation = _compile(EXAMPLES / "masks.mat")
    text = dot_text(compilation, str(EXAMPLES))
    # wood.r is the edge from wood's R port, not a node.
    assert '"RedWood.wood":out_r -> "RedWood.red":in_b' in text
    assert '"RedWood.mask":out_r -> "RedWood.patch":in_t' in text
    assert '"RedWood.patch":out -> "RedWood.output":in_color' in text
    assert 'tooltip="texture wood : vec4 (textures/wood.png) \u2014 masks.mat:10"' in text
    assert 'IMG SRC="textures/wood.png"' in text  # a thumbnail, relative to the output
    assert "param \u00b7 uniform" in text and "= 1, 0, 0, 1" in text
    assert "normal" in text and "= 0.5, 0.5, 1" in text  # an unbound field shows its default
    assert "uv" in text and "= texcoord" in text  # a port left to its default


def test_operators_are_their_nodes(tmp_path: Path) -> None:
    path = _mat(
        tmp_path,
        "material Ops { param a: vec3  b = -a + a * 2 / 3 - 1\n output { color = b } }",
    )
    graph = build_graph(*_source_and_checked(path))
    kinds = sorted(n.kind for n in graph.materials[0].nodes if n.kind in BY_NAME)
    assert kinds == sorted(
        ["param", "negate", "add", "multiply", "divide", "subtract", "const", "const", "const"]
    )


# ---- PNG, unused nodes, previews, rankdir ----


@needs_dot
def test_png_renders(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "procedural.png"
    assert matc("graph", str(EXAMPLES / "math_nodes.mat"), "-o", str(out)) == 0
    with Image.open(out) as image:
        assert image.format == "PNG"
        assert image.width >= 800 and image.height >= 300
        colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is None or len(colours) > 50  # not a blank canvas


UNUSED = """material Unused {
    uv = texcoord()
    spare = uv.x * 3          // nothing reads it
    gone = uv.y + 1           // absorbed: multiplied by 0
    param dial: float = 2     // reaches only what is absorbed
    output {
        color = vec3(uv, 1) + gone * dial * 0
        alpha = 0.5           // no effect: blend is opaque
    }
}
"""


@needs_dot
def test_include_unused_draws_what_is_left_out_dashed(tmp_path: Path) -> None:
    path = _mat(tmp_path, UNUSED)
    plain, full = tmp_path / "plain.svg", tmp_path / "full.svg"
    assert matc("graph", str(path), "-o", str(plain)) == 0
    assert matc("graph", str(path), "--include-unused", "-o", str(full)) == 0
    shown = {g.get("id"): g for g in _groups(_svg(plain), "node")}
    every = {g.get("id"): g for g in _groups(_svg(full), "node")}
    unused = set(every) - set(shown)
    assert set(shown) <= set(every)
    assert {"Unused.spare", "Unused.gone", "Unused.dial", "Unused.output.alpha.const_1"} <= unused
    assert "Unused.output.color.multiply_1" in unused  # gone * dial, absorbed by * 0
    assert "Unused.output.color.multiply_2" in shown
    for node_id, group in every.items():
        assert _dashed(group) == (node_id in unused), node_id
        assert ("unused" in (group.get("class") or "").split()) == (node_id in unused)
    dashed_edges = [_title(g) for g in _groups(_svg(full), "edge") if _dashed(g)]
    assert any(t.endswith("Unused.output:in_alpha") for t in dashed_edges)
    assert all(not _dashed(g) for g in _groups(_svg(plain), "edge"))


def test_previews_render_each_node_and_the_material(tmp_path: Path) -> None:
    pytest.importorskip("moderngl")
    from PIL import Image

    out = tmp_path / "wood.dot"
    assert matc("graph", str(EXAMPLES / "masks.mat"), "--previews", "-o", str(out)) == 0
    folder = tmp_path / "wood.previews"
    files = sorted(p.name for p in folder.glob("*.png"))
    graph = build_graph(*_source_and_checked(EXAMPLES / "masks.mat"))
    nodes = graph.materials[0].nodes
    wanted = sorted(f"{n.id}.png" for n in nodes if n.live and n.kind != "const")
    assert files == wanted
    text = out.read_text()
    for name in files:
        assert f'IMG SRC="wood.previews/{name}"' in text
    import numpy as np

    with Image.open(folder / "RedWood.mask.png") as image:
        assert image.size == (96, 96)
        mask = np.asarray(image.convert("RGB")).astype(int)
    with Image.open(folder / "RedWood.red.png") as image:
        red = np.asarray(image.convert("RGB")).astype(int)
    # red = tint * wood.r: red where the wood is light, and never green; the
    # mask's red patches show on its sphere.
    assert red[..., 0].max() > 100 and (red[..., 1] - 60).max() <= 0
    assert mask[..., 0].max() > 200


@needs_dot
def test_rankdir_tb(tmp_path: Path) -> None:
    out = tmp_path / "tb.svg"
    assert matc("graph", str(EXAMPLES / "basic.mat"), "--rankdir", "TB", "-o", str(out)) == 0
    assert _groups(_svg(out), "node")
    dot = tmp_path / "tb.dot"
    assert matc("graph", str(EXAMPLES / "basic.mat"), "--rankdir", "TB", "-o", str(dot)) == 0
    assert "rankdir=TB" in dot.read_text()


def test_missing_dot_is_one_line_naming_graphviz(tmp_path: Path) -> None:
    env = {**os.environ, "PATH": ""}
    command = [sys.executable, "-m", "matc", "graph", str(EXAMPLES / "masks.mat")]
    for out in ("out.svg", "out.png"):
        done = subprocess.run(
            [*command, "-o", str(tmp_path / out)], env=env, capture_output=True, text=True
        )
        assert done.returncode == 1
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "graphviz" in lines[0] and "Traceback" not in done.stderr
        assert not (tmp_path / out).exists()
    # DOT and JSON need no Graphviz.
    for out in ("out.dot", "out.json"):
        done = subprocess.run([*command, "-o", str(tmp_path / out)], env=env, capture_output=True)
        assert done.returncode == 0 and (tmp_path / out).stat().st_size > 0


def test_usage_and_compile_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = str(EXAMPLES / "masks.mat")
    assert matc("graph", path, "-o", str(tmp_path / "x.txt")) == 2
    assert matc("graph", path, "--previews", "-o", str(tmp_path / "x.json")) == 2
    assert matc("graph", path, "--material", "Nope", "-o", str(tmp_path / "x.dot")) == 1
    assert "E029" in capsys.readouterr().err
    broken = _mat(tmp_path, "material B { output { color = nope } }")
    assert matc("graph", str(broken), "-o", str(tmp_path / "b.dot")) == 1
    assert "E012" in capsys.readouterr().err
    assert not (tmp_path / "b.dot").exists()
    assert matc("graph", path, "--format", "json", "-o", str(tmp_path / "x.txt")) == 0
    assert json.loads((tmp_path / "x.txt").read_text())["format"] == "matc-graph"


def test_output_is_deterministic_and_does_not_depend_on_the_working_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    texts = []
    for folder in (tmp_path, ROOT, EXAMPLES):
        monkeypatch.chdir(folder)
        out = tmp_path / "same.dot"
        assert matc("graph", str(EXAMPLES / "materials.mat"), "-o", str(out)) == 0
        texts.append(out.read_bytes())
        assert matc("graph", str(EXAMPLES / "materials.mat"), "-o", str(tmp_path / "s.json")) == 0
        texts.append((tmp_path / "s.json").read_bytes())
    assert texts[0::2] == [texts[0]] * 3 and texts[1::2] == [texts[1]] * 3


@needs_dot
def test_200_nodes_without_overlaps(tmp_path: Path) -> None:
    """Readable at 200 nodes: Graphviz's default layout puts no node over another."""
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        import graph as bench_graph  # bench/graph.py
    finally:
        sys.path.remove(str(ROOT / "bench"))
    text, _, drawn = bench_graph.material_of_size(200)
    assert 180 <= drawn <= 220
    path = tmp_path / "synthetic.mat"
    os.symlink(EXAMPLES / "textures", tmp_path / "textures", target_is_directory=True)
    path.write_text(text)
    out = tmp_path / "s.svg"
    assert matc("graph", str(path), "-o", str(out)) == 0
    boxes = []
    for group in _groups(_svg(out), "node"):
        numbers = []
        for element in group.iter():
            if element.tag == f"{SVG}polygon":
                numbers += [float(v) for v in re.findall(r"-?[\d.]+", element.get("points", ""))]
            elif element.tag == f"{SVG}path":
                numbers += [float(v) for v in re.findall(r"-?[\d.]+", element.get("d", ""))]
        xs, ys = numbers[0::2], numbers[1::2]
        boxes.append((min(xs), min(ys), max(xs), max(ys)))
    assert len(boxes) == drawn
    boxes.sort()
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            if b[0] >= a[2]:
                break
            assert b[1] >= a[3] or a[1] >= b[3], f"nodes overlap: {a} {b}"


# ---- graph <-> text ----


def canonical(material: ir.Material) -> tuple[Any, ...]:
    """The IR with what the graph does not hold left out: spans, and the nodes
    only param defaults or the cutoff read (they are compiled into values: the
    param's default and the cutoff are compared instead), renumbered."""
    nodes = material.nodes
    roots = [n for _, n in material.outputs]
    roots += [b.node for b in material.bindings] + [p.node for p in material.params]
    keep = ir.reachable(nodes, roots)
    remap: dict[int, int] = {}
    rows = []
    for index, node in enumerate(nodes):
        if keep[index]:
            remap[index] = len(remap)
            args = tuple(remap[a] for a in node.args)
            rows.append((node.op, node.attr, node.value, args, node.width, node.name))
    return (
        material.name,
        material.shading,
        material.blend,
        material.cutoff,
        tuple(rows),
        tuple((f, remap[n]) for f, n in material.outputs),
        tuple((b.name, remap[b.node]) for b in material.bindings),
        tuple((p.name, p.width, remap[p.node]) for p in material.params),
    )


def _code(glsl: str) -> list[str]:
    """The shader without comments (they carry .mat line numbers)."""
    return [line.split("//")[0].rstrip() for line in glsl.splitlines() if line.split("//")[0]]


def _without(data: Any, keys: tuple[str, ...] = ("line", "source", "generator")) -> Any:
    if isinstance(data, dict):
        return {k: _without(v, keys) for k, v in data.items() if k not in keys}
    if isinstance(data, list):
        return [_without(v, keys) for v in data]
    return data


def assert_round_trip(path: Path) -> str:
    """path -> JSON -> .mat beside it -> the same IR, GLSL and JSON. Returns the text."""
    first = _compile(path)
    graph_json = to_json(analysis_graph(first.analysis))  # with the file's nodes and imports
    text = to_mat(from_json(graph_json))
    again_path = path.with_name(path.stem + "_again.mat")
    again_path.write_text(text)
    second = _compile(again_path)
    assert len(first.builds) == len(second.builds)
    for a, b in zip(first.analysis.checked, second.analysis.checked, strict=True):
        assert canonical(a) == canonical(b), f"{ir.dump(a)}\n---\n{ir.dump(b)}\n---\n{text}"
    for a, b in zip(first.builds, second.builds, strict=True):
        assert _code(a.shaders.fragment) == _code(b.shaders.fragment), text
        assert _code(a.shaders.vertex) == _code(b.shaders.vertex), text
    again_json = to_json(analysis_graph(second.analysis))
    assert _without(json.loads(again_json)) == _without(json.loads(graph_json))
    tree = parse(Source("x.mat", text)).tree
    assert format_file(tree, text) == text  # written formatted
    return text


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("graph")
    os.symlink(EXAMPLES / "textures", folder / "textures", target_is_directory=True)
    return folder


def _mat(folder: Path, text: str) -> Path:
    path = folder / f"m{next(_counter)}.mat"
    if not (folder / "textures").exists():
        os.symlink(EXAMPLES / "textures", folder / "textures", target_is_directory=True)
    path.write_text(text)
    return path


def _source_and_checked(path: Path) -> tuple[Source, tuple[ir.Material, ...]]:
    compilation = _compile(path)
    return compilation.analysis.source, compilation.analysis.checked


@pytest.mark.parametrize("path", example_files(), ids=lambda p: p.stem)
def test_examples_round_trip(path: Path, workspace: Path) -> None:
    copy_ = workspace / path.name
    copy_.write_text(path.read_text())
    assert_round_trip(copy_)


TRICKY = """material Tricky {
    shading unlit
    blend masked(k * 2)
    param p: vec3 = -#102030 * 2
    param q: float
    k = 0.25
    uv = texcoord()
    t = texture("textures/wood.png", uv: uv)
    u = texture(uv: uv * 2, file: "textures/mask.png")
    alias = t
    again = alias
    r = t.r
    w = lerp(t: u.a, y: (1).rrrr, x: (0.5).xxxx)
    c = clamp(max: 0.75, x: w.x.r)
    d = vec4(uv.yx, c, (2).r) * vec4(q)
    e = #abc + p.zyx
    output {
        alpha = r * c
        color = d + vec4(e, 1) + again
    }
}
"""


def test_round_trip_keeps_aliases_argument_order_and_defaults(workspace: Path) -> None:
    text = assert_round_trip(_mat(workspace, TRICKY))
    assert "again = t" in text and "alias = t" in text
    # written order kept; a number before `.components` never prints as `1.r`
    assert re.search(r"lerp\(t: u\.a, y: \(?1\.0\)?\.rrrr, x: \(?0\.5\)?\.xxxx\)", text), text
    assert "clamp(max: 0.75, x: w.x.r)" in text  # min left to its default
    assert "#aabbcc" in text  # a colour literal stays one const node


GRAPH_SETTINGS = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@GRAPH_SETTINGS
@given(text=materials())
def test_random_materials_round_trip(text: str, workspace: Path) -> None:
    path = _mat(workspace, text)
    source, _ = load(str(path))
    compilation = compile_source(source)
    assert compilation.ok, [d.message for d in compilation.diagnostics if d.is_error]
    assert_round_trip(path)


def test_liveness_is_the_shaders(workspace: Path) -> None:
    for path in example_files():
        source, checked = _source_and_checked(path)
        builds = _compile(path).builds
        for material, build in zip(build_graph(source, checked).materials, builds, strict=True):
            # The material's own names: a custom node's body names stay inside
            # its call, which the diagram draws as one node.
            lean_ir = build.material.ir
            own = {b.name for b in lean_ir.bindings} | {p.name for p in lean_ir.params}
            lean = {n.name for n in lean_ir.nodes if n.name and (n.call < 0 or n.name in own)}
            assert lean == {n.name for n in material.nodes if n.live and n.name}


# ---- import: errors are messages ----


def _graph_of(path: Path) -> dict[str, Any]:
    source, checked = _source_and_checked(path)
    data: dict[str, Any] = json.loads(to_json(build_graph(source, checked)))
    return data


def _import(tmp_path: Path, data: Any, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    path = tmp_path / f"g{next(_counter)}.json"
    path.write_text(data if isinstance(data, str) else json.dumps(data, indent=2))
    status = matc("import", str(path), "-o", str(tmp_path / "out.mat"))
    return status, capsys.readouterr().err


def test_import_writes_formatted_text(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, err = _import(tmp_path, _graph_of(EXAMPLES / "masks.mat"), capsys)
    assert status == 0, err
    text = (tmp_path / "out.mat").read_text()
    assert text.startswith("material RedWood {\n    param tint: vec4 = vec4(1, 0, 0, 1)")
    assert "red = tint * wood.r" in text
    assert "warning: texture file 'textures/wood.png' does not exist" in err  # not beside it


def _edit(data: dict[str, Any], change: str) -> dict[str, Any]:
    data = copy.deepcopy(data)
    material = data["materials"][0]
    nodes = {n["id"]: n for n in material["nodes"]}
    if change == "kind":
        nodes["RedWood.red"]["kind"] = "mul"
    elif change == "edge":
        material["edges"][0]["from"] = "RedWood.nothing"
    elif change == "cycle":
        material["edges"].append(
            {"from": "RedWood.patch", "from_port": "r", "to": "RedWood.wood", "to_port": "uv"}
        )
    elif change == "type":
        material["edges"].append({"from": "RedWood.tint", "to": "RedWood.wood", "to_port": "uv"})
    elif change == "port":
        material["edges"][0]["to_port"] = "c"
    elif change == "missing":
        material["edges"] = [e for e in material["edges"] if e["to_port"] != "a"]
    elif change == "outputs":
        material["outputs"] = material["outputs"][:1]
    elif change == "component":
        material["edges"][1]["from_port"] = "q"
    elif change == "number":
        nodes["RedWood.output.specular.const_1"]["value"] = ["0.3"]
    elif change == "shading":
        material["settings"]["shading"] = "phong"
    elif change == "field":
        del material["outputs"]
        material["edges"][-1]["to_port"] = "shine"
    return data


# Structural problems are the reader's, located at the JSON value; what the
# graph means is resolve's and check's, with their codes, at the JSON value the
# syntax came from and naming the graph node, edge or binding.
@pytest.mark.parametrize(
    ("change", "messages"),
    [
        (
            "kind",
            (
                ":134:19: error[E013]: unknown node 'mul'",
                "help: did you mean 'multiply'?",
                "note: in the graph: node 'RedWood.red' (materials[0].nodes[3])",
            ),
        ),
        ("edge", ("error: materials[0].edges[0].from: no node has the id 'RedWood.nothing'",)),
        (
            "cycle",
            (
                "error[E017]: cycle: wood -> patch -> wood",
                "note: in the graph: binding 'wood' (materials[0].bindings[0])",
            ),
        ),
        (
            "type",
            (
                "error[E022]: 'uv' of texture takes a vec2; this is a vec4",
                "note: in the graph: edge RedWood.tint:value -> RedWood.wood:uv",
            ),
        ),
        (
            "port",
            (
                '"to_port": "c",',
                "error[E014]: multiply has no argument 'c'",
                "in the graph: edge RedWood.tint:value -> RedWood.red:c (materials[0].edges[0])",
            ),
        ),
        (
            "missing",
            (
                "error[E015]: multiply is missing 'a'",
                "note: in the graph: node 'RedWood.red' (materials[0].nodes[3])",
            ),
        ),
        ("outputs", ("does not agree with the edges into the main node",)),
        (
            "shading",
            ('"shading": "phong"', "error[E019]: unknown shading model 'phong'"),
        ),
        (
            "field",
            (
                "error[E018]: 'shine' is not an output of shading blinn_phong",
                "help: did you mean 'shininess'?",
                "in the graph: edge RedWood.output.shininess.const_1:value -> RedWood.output:shine",
            ),
        ),
        ("component", ("edges[1].from_port: 'q' is not an output port",)),
        (
            "number",
            (":225:13: error: materials[0].nodes[5].value[0]: expected a number, found a string",),
        ),
    ],
)
def test_import_errors_are_messages(
    change: str, messages: tuple[str, ...], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = _edit(_graph_of(EXAMPLES / "masks.mat"), change)
    status, err = _import(tmp_path, data, capsys)
    assert status == 1
    for message in messages:
        assert message in err, err
    assert len(re.findall(r": error(\[E\d+\])?: ", err)) == 1, err  # one mistake, one message
    assert "Traceback" not in err
    assert not (tmp_path / "out.mat").exists()


@pytest.mark.parametrize(
    "text",
    ["", "{", "[]", '{"materials": 3}', '{"materials": []}', '{"version": 9, "materials": [{}]}'],
)
def test_import_of_what_is_not_a_graph(
    text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, err = _import(tmp_path, text, capsys)
    assert status == 1 and err.count("error") >= 1 and "Traceback" not in err


def _at(data: Any, path: tuple[Any, ...]) -> Any:
    for key in path:
        data = data[key]
    return data


@pytest.mark.parametrize("indent", [None, 2])
def test_json_spans_locate_every_value(indent: int | None) -> None:
    """Each span holds exactly the JSON text of its value, for every value."""
    data = {'odd \\ "keys"': [[], {}, -1.5e3, True, None, 'a\\"b'], **GRAPHS[0]}
    text = json.dumps(data, indent=indent)
    spans = json_spans(text)
    assert len(spans) == len(_paths(data))
    for path in _paths(data):
        span = spans[path]
        assert json.loads(text[span.start : span.end]) == _at(data, path), path


JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-3, 3)
    | st.floats(allow_nan=False)
    | st.text(max_size=6),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=6,
)


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(data, dict):
        for key, value in data.items():
            out += _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            out += _paths(value, (*prefix, index))
    return out


GRAPHS = [_graph_of(p) for p in example_files()]


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_mutated_graphs_never_crash(data: st.DataObject) -> None:
    graph = copy.deepcopy(data.draw(st.sampled_from(GRAPHS)))
    for _ in range(data.draw(st.integers(1, 3))):
        where = data.draw(st.sampled_from(_paths(graph)[1:]))
        parent = graph
        for key in where[:-1]:
            parent = parent[key]
        if data.draw(st.booleans()):
            parent[where[-1]] = data.draw(JSON_VALUES)
        elif isinstance(parent, dict):
            del parent[where[-1]]
        else:
            parent.pop(where[-1])
        if not _paths(graph)[1:]:
            break
    try:
        text = to_mat(from_json(json.dumps(graph)))
    except GraphError as error:
        assert error.problems
        return
    parse(Source("m.mat", text))  # whatever it is, it is text the parser takes


# ---- the CLI ----


@pytest.mark.skipif(not _registered(), reason="matc.cli does not register `graph` yet")
def test_cli_registers_graph_and_import(tmp_path: Path) -> None:
    out = tmp_path / "g.json"
    assert cli.main(["graph", str(EXAMPLES / "masks.mat"), "-o", str(out)]) == 0
    assert cli.main(["import", str(out), "-o", str(tmp_path / "back.mat")]) == 0
