"""The language features, as pure functions of an analysis and a position."""

from __future__ import annotations

import heapq
import os
from collections.abc import Sequence

from lsprotocol import types

from matc import ir
from matc.driver import Analysis, CompileOptions, Files, analyse
from matc.ir.nodes import CALLABLE, PortKind
from matc.ir.types import COMPONENT_SETS, TYPE_NAMES
from matc.syntax import tree as ast
from matc.syntax.source import Source, Span
from matc_lsp import (
    custom_nodes,
    import_paths,
    keywords,
    names,
    output_fields,
    scenes,
    shading_words,
    textures,
)
from matc_lsp.convert import UNTITLED, lsp_range, offset_of
from matc_lsp.signature import string_start


def analysis_of(path: str, text: str, files: Files | None = None) -> Analysis:
    source = Source(path or UNTITLED, text)
    return analyse(source, CompileOptions(), files if files is not None else Files())


def symbols(analysis: Analysis) -> list[types.DocumentSymbol]:
    """Materials and custom nodes, in order, with their params or ports,
    bindings and output fields."""
    out = []
    for item in analysis.tree.items:
        if isinstance(item, ast.Import):
            continue
        ports = item.ports if isinstance(item, ast.NodeDef) else ()
        children: list[types.DocumentSymbol | None] = [
            _port_symbol(analysis.source, p) for p in ports
        ]
        children += [_statement_symbol(analysis.source, s) for s in item.statements]
        out.append(
            types.DocumentSymbol(
                name=item.name.text,
                kind=_SYMBOL_KINDS.get(type(item), types.SymbolKind.Function),
                range=lsp_range(analysis.source, item.span),
                selection_range=lsp_range(analysis.source, item.name.span),
                children=[c for c in children if c is not None],
            )
        )
    return out


# A file's item as an outline shows it: a custom node is a function.
_SYMBOL_KINDS = {ast.Material: types.SymbolKind.Class, ast.Scene: types.SymbolKind.Namespace}


def _port_symbol(source: Source, port: ast.Port) -> types.DocumentSymbol:
    return types.DocumentSymbol(
        name=port.name.text,
        kind=types.SymbolKind.Property,
        detail=port.type.text,
        range=lsp_range(source, port.span),
        selection_range=lsp_range(source, port.name.span),
    )


def _statement_symbol(
    source: Source, stmt: ast.Statement | ast.SceneStatement
) -> types.DocumentSymbol | None:
    if isinstance(stmt, ast.SceneLight):
        return types.DocumentSymbol(
            name=stmt.name.text,
            kind=types.SymbolKind.Object,
            # an environment's kind may be a file: its path
            detail=stmt.kind.text if isinstance(stmt.kind, ast.Ident) else f'"{stmt.kind.value}"',
            range=lsp_range(source, stmt.span),
            selection_range=lsp_range(source, stmt.name.span),
        )
    if isinstance(stmt, ast.Param):
        kind, name = types.SymbolKind.Property, stmt.name
    elif isinstance(stmt, ast.Binding):
        kind, name = types.SymbolKind.Variable, stmt.name
    elif isinstance(stmt, ast.Output):
        fields = [
            types.DocumentSymbol(
                name=f.name.text,
                kind=types.SymbolKind.Field,
                range=lsp_range(source, f.span),
                selection_range=lsp_range(source, f.name.span),
            )
            for f in stmt.fields
        ]
        return types.DocumentSymbol(
            name="output",
            kind=types.SymbolKind.Struct,
            range=lsp_range(source, stmt.span),
            selection_range=lsp_range(source, stmt.span),
            children=fields,
        )
    else:
        return None
    return types.DocumentSymbol(
        name=name.text,
        kind=kind,
        range=lsp_range(source, stmt.span),
        selection_range=lsp_range(source, name.span),
    )


def _word_at(text: str, offset: int) -> tuple[str, Span]:
    start = offset
    while start > 0 and (text[start - 1].isalnum() or text[start - 1] == "_"):
        start -= 1
    end = offset
    while end < len(text) and (text[end].isalnum() or text[end] == "_"):
        end += 1
    return text[start:end], Span(start, end)


def _node_doc(name: str) -> str:
    node = CALLABLE[name]
    ports = ", ".join(
        p.name
        + (": path" if p.kind is PortKind.PATH else "")
        + (f" = {p.default}" if p.default is not None else "")
        for p in node.ports
    )
    return f"**{name}**({ports})\n\n{node.doc}\n\nAt the edges: {node.edges}"


def hover(analysis: Analysis, position: types.Position, uri: str = "") -> types.Hover | None:
    """A texture's image, a node's doc and ports, a binding's type, a param's default."""
    offset = offset_of(analysis.source, position)
    texture = textures.texture_at(analysis.tree, offset)
    if texture is not None:
        call, path, span = texture
        value = textures.describe_image(path.value, textures.document_folder(uri))
        if span != path.span:  # the node's name: its doc, then the image
            value = _node_doc(call.callee.text) + "\n\n---\n\n" + value
        return _markdown_hover(analysis.source, span, value)
    custom = custom_nodes.hover(analysis, offset)
    if custom is not None:
        return _markdown_hover(analysis.source, *custom)
    word, span = _word_at(analysis.source.text, offset)
    if not word:
        return None
    text = analysis.source.text
    scene_doc = scenes.hover(text, word, span.start) or _shading_doc(analysis, word, span)
    if scene_doc is not None:
        return _markdown_hover(analysis.source, span, scene_doc)
    doc = (
        _node_doc(word)
        if word in CALLABLE and text[span.end : span.end + 1] == "("
        else _binding_doc(analysis, word, offset)
    )
    return None if doc is None else _markdown_hover(analysis.source, span, doc)


def _shading_doc(analysis: Analysis, word: str, span: Span) -> str | None:
    """A main-node field where `output {` binds it (`word =`), or an option of
    `shading pbr(...)`."""
    text = analysis.source.text
    before = text[: span.start]
    if _inside_output(before) and text[span.end :].lstrip(" \t").startswith("="):
        return shading_words.field_hover(shading_words.model_at(analysis.tree, span.start), word)
    return shading_words.stage_hover(word) if shading_words.in_stage_options(before) else None


def _markdown_hover(source: Source, span: Span, value: str) -> types.Hover:
    return types.Hover(
        contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=value),
        range=lsp_range(source, span),
    )


def _material_at(analysis: Analysis, offset: int) -> list[ir.Material]:
    """The checked material around the cursor (a name's scope), if any."""
    return [m for m in analysis.checked if m.span.start <= offset <= m.span.end][:1]


def _binding_doc(analysis: Analysis, word: str, offset: int) -> str | None:
    for material in _material_at(analysis, offset):
        for binding in material.bindings:
            if binding.name == word:
                node = material.nodes[binding.node]
                kind = TYPE_NAMES.get(node.width, "?")
                return f"**{word}**: {kind} — a {node.op} node (material {material.name})"
        for param in material.params:
            if param.name == word:
                value = material.nodes[param.node].value
                default = ", ".join(f"{v:g}" for v in value)
                return (
                    f"**param {word}**: {TYPE_NAMES[param.width]} = ({default}) — a uniform "
                    f"the host may set"
                )
    return None


# Past this many bindings and params in scope, completion lists only the names
# that begin with the word typed, this many at most, and says the list is
# incomplete (the editor asks again as the word grows): 10,000 items cost
# ~80 ms to build, send and read, the user sees the first few.
MAX_NAMES = 100
# Typed to start or go on with a texture path; elsewhere they open no list.
_PATH_TRIGGERS = ('"', "/")


def completion(
    analysis: Analysis, position: types.Position, uri: str = "", trigger: str | None = None
) -> types.CompletionList:
    offset = offset_of(analysis.source, position)
    text = analysis.source.text
    string = string_start(text, offset)
    if string is not None and textures.names_a_file(text, string):
        folder = textures.document_folder(uri)
        return textures.path_completion(analysis.source, string, offset, folder)
    if string is not None and import_paths.names_an_import(text, string):
        return import_paths.completion(analysis.source, string, offset, uri)
    if string is not None or trigger in _PATH_TRIGGERS:
        # inside another string, or `/` typed in a comment or a division: nothing
        return types.CompletionList(is_incomplete=False, items=[])
    before = text[:offset]
    word, word_span = _word_at(text, offset)
    word_start = word_span.start
    if before[: len(before) - len(word)].endswith("."):
        items = [
            types.CompletionItem(label=c, kind=types.CompletionItemKind.Field)
            for letters in COMPONENT_SETS
            for c in (*letters, letters[:3], letters)
        ]
        return types.CompletionList(is_incomplete=False, items=items)
    in_scene = scenes.completion(before)
    if in_scene is not None:
        return types.CompletionList(is_incomplete=False, items=in_scene)
    options = shading_words.stage_options(before)
    if options is not None:
        return types.CompletionList(is_incomplete=False, items=options)
    settings = keywords.setting_values(before)
    if settings is not None:
        return types.CompletionList(is_incomplete=False, items=settings)
    if _inside_output(before):
        items = shading_words.field_items(shading_words.model_at(analysis.tree, offset))
    else:
        items = keywords.statement_keywords(analysis.tree, before, offset)
    items = keywords.named_arguments(analysis, offset) + items
    items += [
        types.CompletionItem(
            label=name,
            kind=types.CompletionItemKind.Function,
            detail=node.doc,
            documentation=types.MarkupContent(
                kind=types.MarkupKind.Markdown, value=_node_doc(name)
            ),
            insert_text=f"{name}("
            + ", ".join(
                f"${{{i + 1}:{p.name}}}" for i, p in enumerate(node.ports) if p.default is None
            )
            + ")",
            insert_text_format=types.InsertTextFormat.Snippet,
        )
        for name, node in sorted(CALLABLE.items())
    ]
    items += custom_nodes.completion_items(analysis)
    names_in_scope, complete = _names_typed(analysis, offset, text[word_start:offset])
    items += [types.CompletionItem(label=name, kind=kind) for name, kind in names_in_scope]
    return types.CompletionList(is_incomplete=not complete, items=items)


def _inside_output(before: str) -> bool:
    """Whether the cursor is inside an `output {` block: some `{` after the last
    `}` has `output` and only whitespace before it (the regex
    `output\\s*\\{[^}]*$`, looking back from the cursor instead of searching the
    whole file)."""
    close = before.rfind("}")
    opening = len(before)
    while (opening := before.rfind("{", close + 1, opening)) >= 0:
        end = opening
        while end > close + 1 and before[end - 1].isspace():
            end -= 1
        if end - len("output") > close and before.startswith("output", end - len("output")):
            return True
    return False


def _names_typed(
    analysis: Analysis, offset: int, typed: str
) -> tuple[list[tuple[str, types.CompletionItemKind]], bool]:
    """The names in scope to list, and whether that is all of them: past
    MAX_NAMES, those beginning with the word typed (the first MAX_NAMES in order)."""
    found = _scope(analysis, offset)
    if len(found) <= MAX_NAMES:
        return sorted(found.items()), True
    first = heapq.nsmallest(MAX_NAMES, (n for n in found if n.startswith(typed)))
    return [(n, found[n]) for n in first], False


def _scope(analysis: Analysis, offset: int) -> dict[str, types.CompletionItemKind]:
    """The bindings and params of the material the cursor is in."""
    out: dict[str, types.CompletionItemKind] = {}
    for material in _material_at(analysis, offset):
        for binding in material.bindings:
            out[binding.name] = types.CompletionItemKind.Variable
        for param in material.params:
            out[param.name] = types.CompletionItemKind.Property
    return out


def format_edits(analysis: Analysis) -> list[types.TextEdit] | None:
    """The whole document in the canonical style (`matc fmt`); None with syntax errors."""
    from matc.syntax.printer import format_file

    if any(d.code in ("E001", "E002") for d in analysis.diagnostics):
        return None  # the tree is partial: formatting would drop what did not parse
    text = analysis.source.text
    try:
        formatted = format_file(analysis.tree, text)
    except RecursionError:  # the printer recurses per operand: a very long `1 + 1 + ...` chain
        return None
    if formatted == text:
        return []
    return [
        types.TextEdit(range=lsp_range(analysis.source, Span(0, len(text))), new_text=formatted)
    ]


def definition(analysis: Analysis, position: types.Position, uri: str) -> types.Location | None:
    """Where the name under the cursor is bound in its material, or the custom
    node (in this file or an imported one) it calls."""
    offset = offset_of(analysis.source, position)
    found = names.name_at(analysis, offset)
    if found is None or not found.definitions:
        return custom_nodes.definition(analysis, offset, uri)
    return types.Location(uri=uri, range=lsp_range(analysis.source, found.definitions[0]))


def references(
    analysis: Analysis, position: types.Position, uri: str, include_declaration: bool
) -> list[types.Location]:
    found = names.name_at(analysis, offset_of(analysis.source, position))
    if found is None:
        return []
    spans = found.spans if include_declaration else list(found.uses)
    return [types.Location(uri=uri, range=lsp_range(analysis.source, s)) for s in spans]


def folding_ranges(analysis: Analysis) -> list[types.FoldingRange]:
    source = analysis.source
    blocks: list[Span] = [node.span for node in analysis.tree.nodes]
    for material in analysis.tree.materials:
        blocks.append(material.span)
        blocks += [s.span for s in material.statements if isinstance(s, ast.Output)]
    out = []
    for span in blocks:
        start, end = lsp_range(source, span).start.line, lsp_range(source, span).end.line
        if end > start:
            out.append(types.FoldingRange(start_line=start, end_line=end))
    return out


def highlights(analysis: Analysis, position: types.Position) -> list[types.DocumentHighlight]:
    found = names.name_at(analysis, offset_of(analysis.source, position))
    if found is None:
        return []
    kind = types.DocumentHighlightKind
    return [
        types.DocumentHighlight(range=lsp_range(analysis.source, s), kind=kind.Write)
        for s in found.definitions
    ] + [
        types.DocumentHighlight(range=lsp_range(analysis.source, s), kind=kind.Read)
        for s in found.uses
    ]


def inlay_hints(analysis: Analysis) -> list[types.InlayHint]:
    """The inferred type after each binding's name."""
    out = []
    for material in analysis.checked:
        for binding in material.bindings:
            width = material.nodes[binding.node].width
            if width:
                out.append(
                    types.InlayHint(
                        position=lsp_range(analysis.source, binding.name_span).end,
                        label=f": {TYPE_NAMES[width]}",
                        kind=types.InlayHintKind.Type,
                        padding_left=False,
                    )
                )
    return out


def code_actions(
    analysis: Analysis, uri: str, wanted: types.Range, only: Sequence[str] | None = None
) -> list[types.CodeAction]:
    """Quick fixes ("did you mean", remove or output an unused value) and, inside
    an output block, adding the fields not bound yet; only the kinds in `only`
    (and their sub-kinds) when the client asks for some."""
    actions = _quick_fixes(analysis, uri, wanted) + output_fields.add_field_actions(
        analysis, uri, offset_of(analysis.source, wanted.start)
    )
    if only is None:
        return actions
    return [a for a in actions if a.kind is not None and any(_of_kind(a.kind, k) for k in only)]


def _of_kind(kind: str, wanted: str) -> bool:
    return kind == wanted or kind.startswith(wanted + ".")


def _quick_fixes(analysis: Analysis, uri: str, wanted: types.Range) -> list[types.CodeAction]:
    source = analysis.source
    out = []
    for diagnostic in analysis.diagnostics:
        where = lsp_range(source, diagnostic.span)
        if where.end.line < wanted.start.line or where.start.line > wanted.end.line:
            continue
        if diagnostic.suggestion is not None:
            edit = types.TextEdit(range=where, new_text=diagnostic.suggestion)
            out.append(
                types.CodeAction(
                    title=f"Change to '{diagnostic.suggestion}'",
                    kind=types.CodeActionKind.QuickFix,
                    edit=types.WorkspaceEdit(changes={uri: [edit]}),
                )
            )
        if diagnostic.code == "W001":
            statement = _statement_at(analysis, diagnostic.span.start)
            if statement is not None:
                removed = lsp_range(source, _removal(source, statement))
                out.append(
                    types.CodeAction(
                        title="Remove the unused binding",
                        kind=types.CodeActionKind.QuickFix,
                        edit=types.WorkspaceEdit(
                            changes={uri: [types.TextEdit(range=removed, new_text="")]}
                        ),
                    )
                )
        if diagnostic.code in ("W001", "W002"):
            out += output_fields.bind_unused_actions(analysis, uri, diagnostic)
    return out


def _removal(source: Source, statement: Span) -> Span:
    """What removing a statement deletes: its whole lines (with a trailing comment)
    when nothing else is on them, else only the statement and the blanks after it
    (`material A { x = 1 }` keeps its material)."""
    text, starts = source.text, source.line_starts()
    first, _ = source.line_col(statement.start)
    last, _ = source.line_col(max(statement.end - 1, statement.start))
    line_begin = starts[first - 1]
    line_end = starts[last] if last < len(starts) else len(text)
    before = text[line_begin : statement.start]
    after = text[statement.end : line_end].strip()
    if not before.strip() and (not after or after.startswith("//")):
        return Span(line_begin, line_end)
    end = statement.end
    while end < len(text) and text[end] in " \t":
        end += 1
    return Span(statement.start, end)


def _statement_at(analysis: Analysis, offset: int) -> Span | None:
    for material in analysis.tree.materials:
        for stmt in material.statements:
            if isinstance(stmt, ast.Binding) and stmt.span.start <= offset < stmt.span.end:
                return stmt.span
    return None


def fragment_shader(analysis_source: Source, material: str | None) -> str | None:
    """`matc.showGlsl`: the fragment shader `matc build` would write."""
    from matc.driver import CompileOptions, compile_source

    compilation = compile_source(analysis_source, CompileOptions(material=material))
    if not compilation.ok or not compilation.builds:
        return None
    return compilation.builds[0].shaders.fragment


def workspace_symbols(
    documents: list[tuple[str, Analysis]], query: str
) -> list[types.SymbolInformation]:
    """Materials, custom nodes, params and bindings of every open document whose
    name holds `query`'s letters in order (case-insensitive; an empty query
    matches all)."""
    wanted = query.lower()

    def matches(name: str) -> bool:
        rest = iter(name.lower())
        return all(char in rest for char in wanted)

    out = []
    for uri, analysis in documents:
        source = analysis.source
        for material in names.scopes(analysis.tree):
            if material.name.text and matches(material.name.text):
                out.append(
                    types.SymbolInformation(
                        name=material.name.text,
                        kind=types.SymbolKind.Class
                        if isinstance(material, ast.Material)
                        else types.SymbolKind.Function,
                        location=types.Location(uri=uri, range=lsp_range(source, material.span)),
                    )
                )
            for stmt in material.statements:
                if not isinstance(stmt, ast.Binding | ast.Param) or not stmt.name.text:
                    continue
                if not matches(stmt.name.text):
                    continue
                kind = (
                    types.SymbolKind.Property
                    if isinstance(stmt, ast.Param)
                    else types.SymbolKind.Variable
                )
                out.append(
                    types.SymbolInformation(
                        name=stmt.name.text,
                        kind=kind,
                        location=types.Location(uri=uri, range=lsp_range(source, stmt.name.span)),
                        container_name=material.name.text,
                    )
                )
    return out


def graph_svg(source: Source) -> str | None:
    """`matc.showGraph`: the node diagram `matc graph` draws, as SVG text (None
    when the material does not compile or Graphviz is missing)."""
    import shutil
    import subprocess

    from matc.driver import compile_source
    from matc.graph.dot import dot_text

    compilation = compile_source(source)
    dot = shutil.which("dot")
    if not compilation.ok or dot is None:
        return None
    folder = os.path.dirname(source.path) or "."
    done = subprocess.run(
        [dot, "-Tsvg"],
        input=dot_text(compilation, folder).encode("utf-8"),
        cwd=folder,
        capture_output=True,
        check=False,
    )
    return done.stdout.decode("utf-8") if done.returncode == 0 else None
