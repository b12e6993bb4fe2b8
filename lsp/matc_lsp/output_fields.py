"""Code actions that bind output fields of the main node.

Every field is optional in .mat (an unbound one takes its default), so no
diagnostic reports a missing field. What the compiler does report is a binding
or param the output never reads (W001, W002): its quick fixes bind it to each
unbound field that takes its type ("Output 'wood' as color"). Inside an output
block, or in a material that has none, refactors add each unbound field of the
material's shading model with its default written out ("Add output field
alpha"), which changes nothing until it is edited.

Edits follow the formatter's layout: one field per line, four spaces deeper
than the block, in the file's own line break; a block written on one line
after other code stays on one line.
"""

from __future__ import annotations

import bisect
import re

from lsprotocol import types

from matc.diagnostics import Diagnostic
from matc.driver import Analysis
from matc.ir.shading import DEFAULT_SHADING, SHADING_MODELS, OutputField, ShadingModel
from matc.syntax import tree as ast
from matc.syntax.source import LINE_BREAK, Source, Span
from matc.syntax.unparse import number_text
from matc_lsp.convert import lsp_range, to_lsp_diagnostic

INDENT = "    "  # matc.syntax.printer's


def default_text(field: OutputField) -> str:
    """The field's default as .mat text: `32`, `vec3(0.8)`, `vec3(0.5, 0.5, 1)`."""
    numbers = [number_text(v) for v in field.default[: field.width]]  # as fmt writes them
    if len(numbers) == 1:
        return numbers[0]
    if len(set(numbers)) == 1:
        return f"vec{len(numbers)}({numbers[0]})"
    return f"vec{len(numbers)}({', '.join(numbers)})"


def shading_model(material: ast.Material) -> ShadingModel | None:
    """The material's shading model; None when it names no model (E019)."""
    names = [s.model.text for s in material.statements if isinstance(s, ast.Shading)]
    return SHADING_MODELS.get(names[0] if names else DEFAULT_SHADING)


def unbound_fields(material: ast.Material, model: ShadingModel) -> list[OutputField]:
    bound = {
        f.name.text for s in material.statements if isinstance(s, ast.Output) for f in s.fields
    }
    return [f for f in model.fields if f.name not in bound]


def bind_unused_actions(
    analysis: Analysis, uri: str, diagnostic: Diagnostic
) -> list[types.CodeAction]:
    """Quick fixes for W001/W002: bind the unused value to an unbound field."""
    found = _unused_value(analysis, diagnostic.span)
    if found is None:
        return []
    material, name, width = found
    model = shading_model(material)
    if model is None:
        return []
    lsp_diagnostic = to_lsp_diagnostic(analysis.source, diagnostic, uri)
    out = []
    for field in unbound_fields(material, model):
        if field.accepts < width:
            continue
        edit = field_edit(analysis.source, material, f"{field.name} = {name}")
        if edit is not None:
            out.append(
                types.CodeAction(
                    title=f"Output '{name}' as {field.name}",
                    kind=types.CodeActionKind.QuickFix,
                    diagnostics=[lsp_diagnostic],
                    edit=types.WorkspaceEdit(changes={uri: [edit]}),
                )
            )
    return out


def add_field_actions(analysis: Analysis, uri: str, offset: int) -> list[types.CodeAction]:
    """Refactors inside an output block (or a material without one): add each
    unbound field of the shading model with its default."""
    material = next((m for m in analysis.tree.materials if _inside(m.span, offset)), None)
    if material is None:
        return []
    blocks = [s for s in material.statements if isinstance(s, ast.Output)]
    if blocks and not any(_inside(b.span, offset) for b in blocks):
        return []
    model = shading_model(material)
    if model is None:
        return []
    out = []
    for field in unbound_fields(material, model):
        edit = field_edit(analysis.source, material, f"{field.name} = {default_text(field)}")
        if edit is not None:
            out.append(
                types.CodeAction(
                    title=f"Add output field {field.name}",
                    kind=types.CodeActionKind.Refactor,
                    is_preferred=False,
                    edit=types.WorkspaceEdit(changes={uri: [edit]}),
                )
            )
    return out


def _inside(span: Span, offset: int) -> bool:
    return span.start <= offset <= span.end


def _unused_value(analysis: Analysis, span: Span) -> tuple[ast.Material, str, int] | None:
    """The material, name and width of the binding or param named at `span`."""
    for material in analysis.tree.materials:
        if not _inside(material.span, span.start):
            continue
        checked = next((m for m in analysis.checked if m.name == material.name.text), None)
        if checked is None:
            return None
        named = [(b.name, b.name_span, b.node) for b in checked.bindings]
        named += [(p.name, p.name_span, p.node) for p in checked.params]
        for name, name_span, node in named:
            if name_span == span:
                width = checked.nodes[node].width
                return (material, name, width) if width else None
    return None


def field_edit(source: Source, material: ast.Material, line: str) -> types.TextEdit | None:
    """Insert `line` (`name = value`) into the material's first output block, or
    add the block; None when the braces are not there (a half-written file)."""
    blocks = [s for s in material.statements if isinstance(s, ast.Output)]
    found = _into_block(source, blocks[0], line) if blocks else _new_block(source, material, line)
    if found is None:
        return None
    span, new_text = found
    return types.TextEdit(range=lsp_range(source, span), new_text=new_text)


def _into_block(source: Source, block: ast.Output, line: str) -> tuple[Span, str] | None:
    text = source.text
    close = block.span.end - 1
    opening = text.find("{", block.span.start, close)
    if opening < 0 or text[close] != "}":
        return None
    outer = _indent(source, block.span.start)
    if LINE_BREAK.search(text, opening, close) is None:  # written on one line
        rest = text[opening + 1 : close]
        for field in block.fields:
            rest = rest.replace(text[field.span.start : field.span.end], "", 1)
        if not _starts_line(source, block.span.start) or rest.strip():
            return _inline(text, close, line)  # after other code, or holding comments
        nl = _line_break(text)
        lines = [text[f.span.start : f.span.end] for f in block.fields] + [line]
        body = "".join(nl + outer + INDENT + one for one in lines)
        return Span(opening + 1, close), body + nl + outer
    last = block.fields[-1] if block.fields else None
    inner = (
        _indent(source, last.span.start)
        if last is not None and _starts_line(source, last.span.start)
        else outer + INDENT
    )
    return _before_close(source, close, inner + line, outer)


def _new_block(source: Source, material: ast.Material, line: str) -> tuple[Span, str] | None:
    text = source.text
    close = material.span.end - 1
    if text[close] != "}" or "{" not in text[material.name.span.end : close]:
        return None
    if LINE_BREAK.search(text, material.span.start, close) is None:  # written on one line
        return _inline(text, close, f"output {{ {line} }}")
    outer = _indent(source, material.span.start)
    last = material.statements[-1] if material.statements else None
    inner = (
        _indent(source, last.span.start)
        if last is not None and _starts_line(source, last.span.start)
        else outer + INDENT
    )
    nl = _line_break(text)
    block = f"{inner}output {{{nl}{inner}{INDENT}{line}{nl}{inner}}}"
    return _before_close(source, close, block, outer)


def _before_close(source: Source, close: int, lines: str, outer: str) -> tuple[Span, str]:
    """`lines` (indented already) on their own line(s) before the `}` at
    `close`, which stays at the `outer` indentation."""
    nl = _line_break(source.text)
    if _starts_line(source, close):
        start = _line_start(source, close)
        return Span(start, start), lines + nl
    return Span(_end_of_code(source.text, close), close), nl + lines + nl + outer


def _inline(text: str, close: int, words: str) -> tuple[Span, str]:
    """`words` before the `}` at `close`, on the same line, one space either side."""
    return Span(_end_of_code(text, close), close), f" {words} "


def _end_of_code(text: str, offset: int) -> int:
    """`offset`, moved back over the spaces and tabs before it."""
    while offset > 0 and text[offset - 1] in " \t":
        offset -= 1
    return offset


def _line_break(text: str) -> str:
    """The file's own line break (its first), "\n" in a file of one line."""
    found = LINE_BREAK.search(text)
    return found.group() if found else "\n"


def _line_start(source: Source, offset: int) -> int:
    starts = source.line_starts()
    return starts[bisect.bisect_right(starts, offset) - 1]


def _indent(source: Source, offset: int) -> str:
    start = _line_start(source, offset)
    found = re.match(r"[ \t]*", source.text[start:offset])
    return found.group() if found else ""


def _starts_line(source: Source, offset: int) -> bool:
    return _end_of_code(source.text, offset) == _line_start(source, offset)
