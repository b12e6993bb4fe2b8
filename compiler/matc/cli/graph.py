"""`matc graph` and `matc import`: a material as a node diagram (SVG, PNG, DOT)
or as a JSON node graph, and a JSON node graph back to `.mat` text.

    matc graph FILE.mat [--material NAME] -o OUT.svg|OUT.png|OUT.dot|OUT.json
               [--format svg|png|dot|json] [--previews] [--include-unused] [--rankdir LR|TB]
               [--expand NAME ... | --expand-all]
    matc import GRAPH.json -o OUT.mat

matc writes the DOT itself (matc.graph.dot) and runs Graphviz's `dot` for
SVG and PNG, in the output's folder, where the image paths of the DOT start.
`--previews` renders each drawn node's own value (matc.driver.preview_build)
on a small sphere into OUT.previews/NODE-ID.png beside an SVG or DOT (a PNG
embeds them, so they are rendered into a temporary folder), and the whole
material on the main node; constants show their value as text (and a colour
swatch) instead. A custom-node call is one node; `--expand NAME` (repeatable)
or `--expand-all` draws what its calls hold as nested clusters. Exit status as
for the other commands: 0 done, 1 errors (diagnostics, a graph that is not
valid, Graphviz missing or failing), 2 bad usage.

`matc import` reads the JSON's structure (matc.graph.json_io), builds the
syntax tree (matc.graph.to_mat) and runs the ordinary analysis on it, resolve
and check, which judge everything the graph means; their diagnostics point
into the JSON and name the graph node they are about. Only a graph without
errors is written, in fmt's style.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import replace
from typing import Any

from matc import __version__, ir
from matc.check import CheckOptions, check
from matc.cli.common import (
    compile_all,
    failed,
    missing_material,
    print_reports,
    reports_of,
    unwritable,
)
from matc.cli.graph_args import FORMATS
from matc.cli.outputs import write_all
from matc.diagnostics import Diagnostic, render_text, sort_diagnostics
from matc.driver import Compilation, CompileOptions
from matc.graph.build import analysis_graph, graph_of
from matc.graph.dot import BODY, dot_text
from matc.graph.json_io import from_json, json_spans, to_json
from matc.graph.model import Graph, GraphError, GraphMaterial, JsonPath, path_text
from matc.graph.to_mat import graph_syntax, head_source, written_text
from matc.imports import FileCache, ImportOptions, load_program, search_path
from matc.ir.scene import Scene
from matc.resolve import resolve
from matc.syntax import tree as ast
from matc.syntax.parser import ParseResult, parse
from matc.syntax.source import IMPORTED_BASE, NO_SPAN, Source, SourceMap, Span

MISSING_DOT = (
    "matc graph: Graphviz's `dot` is not installed, and {what} needs it: install the "
    "Debian package graphviz (apt-get install graphviz), or write -o OUT.dot"
)


def _format(args: argparse.Namespace) -> str | None:
    if args.format:
        return str(args.format)
    extension = os.path.splitext(args.output)[1].lower().lstrip(".")
    if args.output == "-":
        return "dot"
    return extension if extension in FORMATS else None


def _write_bytes(path: str, data: bytes) -> int:
    """`-` is stdout; a file is written as build writes (outputs.write_all:
    atomically, 0666 less the umask), and one it cannot write is E031. The
    command's exit status."""
    if path == "-":
        sys.stdout.buffer.write(data)
        sys.stdout.flush()
        return 0
    unwritten = write_all({path: data})
    if unwritten is not None:
        print_reports([unwritable(unwritten)], "text")
        return 1
    return 0


def _compile(args: argparse.Namespace) -> Compilation | None:
    """Compile FILE.mat, printing its diagnostics; None when there was an error."""
    scenes = (args.scene,) if getattr(args, "scene", None) else ()  # a variant per material
    options = CompileOptions(material=args.material, include=tuple(args.include), scenes=scenes)
    results = compile_all([args.file], options)
    reports = reports_of(results) + missing_material(results, args.material)
    print_reports(reports, "text")
    if failed(reports):
        return None
    compilation = results[0]
    assert isinstance(compilation, Compilation)
    return compilation


def run_graph(args: argparse.Namespace) -> int:
    form = _format(args)
    if form is None:
        print(
            f"matc graph: cannot tell the format of {args.output!r}: name it .svg, .png, .dot "
            "or .json, or give --format",
            file=sys.stderr,
        )
        return 2
    if args.previews and (args.output == "-" or form == "json"):
        print(
            "matc graph: --previews draws images beside a file: give -o OUT.svg|.png|.dot",
            file=sys.stderr,
        )
        return 2
    if not 8 <= args.preview_size <= 512:
        print("matc graph: --preview-size takes 8 to 512 pixels", file=sys.stderr)
        return 2
    dot = shutil.which("dot") if form in ("svg", "png") else None
    if form in ("svg", "png") and dot is None:
        print(MISSING_DOT.format(what=f"-o *.{form}"), file=sys.stderr)
        return 1
    compilation = _compile(args)
    if compilation is None:
        return 1
    unknown = _unknown_expanded(compilation, args.expand)
    if unknown:
        print(unknown, file=sys.stderr)
        return 2
    scene = _scene(compilation)
    out_dir = os.path.dirname(os.path.abspath(args.output)) if args.output != "-" else os.getcwd()
    if form == "json":
        text = to_json(graph_of(compilation, out_dir, scene), f"matc {__version__}")
        return _write_bytes(args.output, text.encode("utf-8"))
    with tempfile.TemporaryDirectory(prefix="matc-graph-") as scratch:
        previews: dict[str, str] = {}
        if args.previews:
            folder = (
                os.path.join(scratch, "previews")
                if form == "png"
                else os.path.splitext(args.output)[0] + ".previews"
            )
            try:
                previews = render_previews(
                    compilation, folder, args.preview_size, args.include_unused
                )
            except PreviewError as error:
                print(f"matc graph: {error}", file=sys.stderr)
                return 1
        text = dot_text(
            compilation,
            out_dir,
            rankdir=args.rankdir,
            include_unused=args.include_unused,
            previews=previews,
            expand=frozenset(args.expand),
            expand_all=args.expand_all,
            scene=scene,
        )
        if form == "dot":
            return _write_bytes(args.output, text.encode("utf-8"))
        assert dot is not None
        os.makedirs(out_dir, exist_ok=True)  # dot runs there
        return _run_dot(dot, form, text, out_dir, args.output)


def _scene(compilation: Compilation) -> Scene | None:
    """The scene `--scene` named (the driver found it: E056 otherwise), if any."""
    variants = compilation.analysis.variants
    return variants[0].specialised.plan.scene if variants else None


def _unknown_expanded(compilation: Compilation, names: list[str]) -> str:
    """The usage error for an --expand NAME no drawn material calls ("" if none)."""
    called = sorted({c.node for m in compilation.analysis.checked for c in m.calls})
    missing = [name for name in names if name not in called]
    if not missing:
        return ""
    listed = ", ".join(called) if called else "none"
    return (
        f"matc graph: --expand {missing[0]}: no material here calls it "
        f"(custom nodes called: {listed})"
    )


def _run_dot(dot: str, form: str, text: str, out_dir: str, output: str) -> int:
    command = [dot, f"-T{form}"] + (["-Gdpi=120"] if form == "png" else [])
    try:
        done = subprocess.run(
            command, input=text.encode("utf-8"), cwd=out_dir, capture_output=True, check=False
        )
    except OSError as error:
        print(f"matc graph: cannot run {dot}: {error.strerror}", file=sys.stderr)
        return 1
    if done.returncode != 0 or not done.stdout:
        problem = done.stderr.decode("utf-8", "replace").strip().splitlines()
        print(
            f"matc graph: Graphviz's dot failed ({done.returncode}): "
            + (problem[-1] if problem else "no output"),
            file=sys.stderr,
        )
        return 1
    return _write_bytes(output, done.stdout)


# ---- previews ----


class PreviewError(Exception):
    pass


def render_previews(
    compilation: Compilation,
    folder: str,
    size: int = 48,
    include_unused: bool = False,
    renderer: Any = None,
) -> dict[str, str]:
    """Each drawn node's value (all components, unclamped, as an unlit colour)
    on a sphere, and the material itself on the main node: FOLDER/NODE-ID.png.
    Returns node id -> file."""
    try:
        from PIL import Image

        from matc.preview.render import Renderer, View, to_8bit
        from matc.preview.session import built_materials

        renderer = renderer or Renderer()
    except Exception as error:  # no moderngl, no EGL, no GL 4.0
        raise PreviewError(f"--previews needs an OpenGL 4.0 context (Mesa EGL): {error}") from None
    source = compilation.analysis.source
    # Twice the size it is drawn at (sharp at the PNG's 120 dpi), on the node's colour.
    view = View(mesh="sphere", size=2 * size, samples=4, background=_rgb(BODY))
    os.makedirs(folder, exist_ok=True)
    graph = analysis_graph(compilation.analysis)  # the ids the DOT's nodes have
    files: dict[str, str] = {}

    def save(node_id: str, image: Any) -> None:
        path = os.path.join(folder, f"{node_id}.png")
        Image.fromarray(to_8bit(image)[..., :3], "RGB").save(path, format="PNG")
        files[node_id] = path

    built = built_materials(compilation)
    for material, typed, whole in zip(
        graph.materials, compilation.analysis.typed, built, strict=True
    ):
        assert typed is not None
        for node in material.nodes:
            if node.index < 0 or node.kind == ir.CONST or not (node.live or include_unused):
                continue  # a constant shows its value (and a colour its swatch) already
            shown = _focused(typed, node.index, source)
            if shown is not None:
                save(node.id, renderer.render(shown, view).image)
        save(material.main_id, renderer.render(whole, view).image)
    return files


def _rgb(colour: str) -> tuple[float, float, float]:
    return tuple(int(colour[i : i + 2], 16) / 255.0 for i in (1, 3, 5))  # type: ignore[return-value]


def _focused(typed: ir.TypedMaterial, index: int, source: Source) -> Any:
    """The material that shows node `index`'s raw value (what preview_build
    writes for a binding), ready for the renderer."""
    from matc.driver import preview_build
    from matc.preview.session import built_material

    key = f"#node{index}"  # no binding can be called that
    node = typed.ir.nodes[index]
    extra = ir.Binding(key, index, node.span, node.span)
    marked = ir.TypedMaterial(replace(typed.ir, bindings=(extra, *typed.ir.bindings)))
    build = preview_build(marked, key, source)
    return None if build is None else built_material(build)


# ---- import ----


def run_import(args: argparse.Namespace) -> int:
    text = _read_graph(args.file)
    if text is None:
        return 1
    json_source = Source(args.file, text)
    try:
        graph = from_json(text)
        written = _text_of(graph, json_source, args.output)
    except GraphError as error:
        _print_problems(json_source, error)
        return 1
    except RecursionError:
        print(f"{args.file}: error: the graph nests too deeply to print", file=sys.stderr)
        return 1
    if written is None:
        return 1
    mat, materials = written
    if _write_bytes(args.output, mat.encode("utf-8")):
        return 1
    _warn_missing_textures(materials, args.output)
    return 0


def _read_graph(path: str) -> str | None:
    try:
        with open(path, encoding="utf-8") as handle:
            return handle.read()
    except (OSError, UnicodeDecodeError) as error:
        why = error.strerror if isinstance(error, OSError) else "it is not UTF-8"
        print(f"{path}: error: cannot read the graph: {why}", file=sys.stderr)
        return None


def _text_of(graph: Graph, json_source: Source, out: str) -> tuple[str, list[ir.Material]] | None:
    """The .mat text of a graph and its checked materials; None after printing
    the errors parse, imports, resolve and check found, located in the JSON (or
    in the text of its node definitions, named after the JSON)."""
    head = head_source(graph, f"{json_source.path} (node definitions)")
    parsed = parse(head, IMPORTED_BASE)  # placed after the JSON, as an imported file is
    escaped = _escaped(graph, parsed.tree, bool(parsed.diagnostics))
    if escaped:
        print(f"{json_source.path}: error: {escaped}", file=sys.stderr)
        return None
    tree = graph_syntax(graph)
    materials, errors, files = _analyse(parsed, head, tree, json_source, out)
    if errors:  # again, located: finding every value in the JSON costs more than the rest
        spans = json_spans(json_source.text)
        _, errors, files = _analyse(parsed, head, graph_syntax(graph, spans), json_source, out)
        origins = _Origins(graph, spans)
        for diagnostic in errors:
            print(render_text(files, origins.noted(diagnostic)), file=sys.stderr)
        return None
    return written_text(head, parse(head).tree, tree), materials  # fmt reads its own offsets


def _escaped(graph: Graph, head: ast.File, broken: bool) -> str:
    """What is wrong when the definitions' text (a body, a default) closes its
    node and says more: the head must be the graph's imports and nodes, in order
    (where a syntax error lost one, its diagnostic says what is wrong)."""
    wanted = [f"import {p!r}" for p in graph.imports] + [
        f"node {d.name}" for d in graph.definitions
    ]
    found = [
        f"import {i.path.value!r}"
        if isinstance(i, ast.Import)
        else f"{_item_kind(i)} {i.name.text}"
        for i in head.items
    ]
    if found == wanted or (broken and len(found) <= len(wanted)):
        return ""
    extra = next((f for f, w in zip(found, wanted, strict=False) if f != w), None)
    extra = extra or (found[len(wanted)] if len(found) > len(wanted) else "fewer items")
    return (
        "the text of `definitions` (a body, a port's default) must stay inside its node: "
        f"it reads as {extra}"
    )


def _item_kind(item: ast.Material | ast.NodeDef | ast.Scene) -> str:
    if isinstance(item, ast.Scene):
        return "scene"
    return "material" if isinstance(item, ast.Material) else "node"


def _print_problems(json_source: Source, error: GraphError) -> None:
    """Structural problems, each at the JSON value it is about (or the nearest
    value around it that the text has)."""
    if error.line_col is not None:
        where = [f":{error.line_col[0]}:{error.line_col[1]}"] * len(error.problems)
    else:
        spans = json_spans(json_source.text)
        where = [_location(json_source, spans, problem.where) for problem in error.problems]
    for at, problem in zip(where, error.problems, strict=True):
        print(f"{json_source.path}{at}: error: {problem}", file=sys.stderr)


def _location(json_source: Source, spans: dict[JsonPath, Span], path: JsonPath) -> str:
    for length in range(len(path), -1, -1):
        span = spans.get(path[:length])
        if span is not None:
            line, col = json_source.line_col(span.start)
            return f":{line}:{col}"
    return ""


def _analyse(
    parsed: ParseResult, head: Source, tree: ast.File, json_source: Source, out: str
) -> tuple[list[ir.Material], list[Diagnostic], SourceMap]:
    """Load the imports, resolve and check the head's definitions and the
    tree's materials as one file written at `out` (texture files aside: they
    are only warned about); the checked materials, the errors in source order,
    and where their spans lie (the JSON, the head's text, imported files)."""
    path = out if out != "-" else os.path.join(os.getcwd(), "-")
    folder = os.path.dirname(path)
    whole = ast.File((*parsed.tree.items, *tree.items))
    cache = FileCache(next_base=IMPORTED_BASE + len(head.text) + 1)
    program = load_program(
        whole, Source(path, ""), parsed.broken_names, ImportOptions(search_path()), cache
    )
    resolved = resolve(whole, folder, parsed.broken_names, program)
    files = SourceMap(json_source, ((IMPORTED_BASE, head), *program.sources.imported))
    diagnostics = list(parsed.diagnostics)
    diagnostics += [*program.diagnostics, *resolved.diagnostics]
    materials = []
    for material in resolved.materials:
        result = check(material, CheckOptions(check_files=False))
        diagnostics.extend(result.diagnostics)
        materials.append(result.material)
    for body in resolved.bodies:
        diagnostics.extend(
            check(body, CheckOptions(check_files=False, warn_unused=False)).diagnostics
        )
    noted = program.with_import_notes(dict.fromkeys(diagnostics))
    return materials, [d for d in sort_diagnostics(noted) if d.is_error], files


class _Origins:
    """Which graph node, edge or binding a diagnostic's span lies in, as a note."""

    def __init__(self, graph: Graph, spans: dict[JsonPath, Span]) -> None:
        self.places: list[tuple[Span, str]] = []
        for index, material in enumerate(graph.materials):
            where: JsonPath = ("materials", index)
            for label, path in _labels(material, where):
                span = spans.get(path)
                if span is not None:
                    self.places.append((span, f"{label} ({path_text(path)})"))

    def noted(self, diagnostic: Diagnostic) -> Diagnostic:
        start = diagnostic.span.start
        inside = [(s.end - s.start, label) for s, label in self.places if s.start <= start < s.end]
        if not inside or diagnostic.span == NO_SPAN:
            return diagnostic
        note = f"in the graph: {min(inside)[1]}"
        return replace(diagnostic, notes=(*diagnostic.notes, note))


def _labels(material: GraphMaterial, where: JsonPath) -> list[tuple[str, JsonPath]]:
    out = [(f"node '{n.id}'", (*where, "nodes", i)) for i, n in enumerate(material.nodes)]
    for i, e in enumerate(material.edges):
        out.append(
            (f"edge {e.source}:{e.source_port} -> {e.target}:{e.target_port}", (*where, "edges", i))
        )
    out += [
        (f"binding '{name}'", (*where, "bindings", i))
        for i, (name, _) in enumerate(material.bindings)
    ]
    return out


def _warn_missing_textures(materials: list[ir.Material], out: str) -> None:
    if out == "-":
        return
    base = os.path.dirname(out) or "."
    for material in materials:
        for path in dict.fromkeys(n.attr for n in material.nodes if n.op == ir.TEXTURE):
            if not os.path.isfile(os.path.join(base, path)):
                print(
                    f"{out}: warning: texture file '{path}' does not exist beside it "
                    f"(paths are relative to the .mat file's folder)",
                    file=sys.stderr,
                )
