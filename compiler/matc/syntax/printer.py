"""The one canonical .mat style: syntax tree (and so any IR) back to text.

`format_file` prints a parsed file with its comments; `format_material` prints a
tree with none (what `ir_to_syntax` gives). The style: four-space indents,
statements in the order written, one blank line kept where the source had any,
`a * b` for operator sugar with the fewest parentheses that keep the tree, and
comments kept beside the statement they lead or trail. Idempotent.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache

from matc.syntax import tree as ast
from matc.syntax.lexer import grammar
from matc.syntax.source import LINE_BREAK

INDENT = "    "
# A line ends at "\n", "\r\n" or a lone "\r" (matc.syntax.source.LINE_BREAK).
_BREAK = r"(?:\r\n|\r(?!\n)|\n)"
_BLANK_LINE = re.compile(_BREAK + r"[ \t]*" + _BREAK)


@cache
def _levels() -> dict[str, int]:
    """How tightly each operator node and an atom bind, read from the grammar's
    expression rules (`?expr: sum`, `?sum: product | sum "+" product -> add`,
    ...): a rule's place in that chain, lowest first, so the printer's
    parentheses and the parser's precedence are one fact."""
    rules = grammar().rules
    below = {
        r.origin.name: r.expansion[0].name
        for r in rules
        if r.alias is None and len(r.expansion) == 1 and r.origin.name != r.expansion[0].name
    }
    chain, name = [], "expr"
    while name in below:
        chain.append(name)
        name = below[name]
    chain.append(name)  # expr, sum, product, unary, postfix, atom, call
    levels = {
        r.alias: chain.index(r.origin.name) for r in rules if r.origin.name in chain and r.alias
    }
    levels[_ATOM_RULE] = chain.index(_ATOM_RULE)
    return levels


_ATOM_RULE = "atom"  # numbers, names, calls, groups (and components) bind tightest


def expression(expr: ast.Expr) -> str:
    return _expr(expr)[0]


def _expr(expr: ast.Expr) -> tuple[str, int]:
    """Text and precedence, iteratively safe for the depths people write."""
    levels = _levels()
    tightest = levels[_ATOM_RULE]
    if isinstance(expr, ast.Number):
        return expr.text, tightest
    if isinstance(expr, ast.HexColor):
        return expr.text, tightest
    if isinstance(expr, ast.String):
        return f'"{expr.value}"', tightest
    if isinstance(expr, ast.Name):
        return expr.ident.text, tightest
    if isinstance(expr, ast.Component):
        base, precedence = _expr(expr.base)
        # `1.r` would lex as the number `1.` and the name `r`
        bare = precedence >= tightest and not isinstance(expr.base, ast.Number)
        atom = base if bare else f"({base})"
        return f"{atom}.{expr.components.text}", tightest
    if expr.operator is not None and len(expr.args) == 1:
        operand, precedence = _expr(expr.args[0].value)
        own = levels[expr.callee.text]
        return "-" + (operand if precedence > own else f"({operand})"), own
    if expr.operator is not None:
        own = levels[expr.callee.text]
        left, lp = _expr(expr.args[0].value)
        right, rp = _expr(expr.args[1].value)
        left = left if lp >= own else f"({left})"
        right = right if rp > own else f"({right})"
        return f"{left} {expr.operator} {right}", own
    args = ", ".join(
        (f"{a.name.text}: " if a.name is not None else "") + _expr(a.value)[0] for a in expr.args
    )
    return f"{expr.callee.text}({args})", tightest


def statement(stmt: ast.Statement) -> list[str]:
    """The lines of one statement, unindented."""
    if isinstance(stmt, ast.Shading):
        options = ", ".join(o.text for o in stmt.options)
        return [f"shading {stmt.model.text}" + (f"({options})" if stmt.options else "")]
    if isinstance(stmt, ast.Blend):
        args = "" if stmt.args is None else "(" + ", ".join(map(expression, stmt.args)) + ")"
        return [f"blend {stmt.mode.text}{args}"]
    if isinstance(stmt, ast.Param):
        default = f" = {expression(stmt.default)}" if stmt.default is not None else ""
        return [f"param {stmt.name.text}: {stmt.type.text}{default}"]
    if isinstance(stmt, ast.Binding):
        return [f"{stmt.name.text} = {expression(stmt.value)}"]
    if isinstance(stmt, ast.Return) and stmt.value is not None:
        return [f"return {expression(stmt.value)}"]
    keyword, fields = _field_block(stmt)
    if not fields:
        return [f"{keyword} {{}}"]
    lines = [INDENT + f"{f.name.text} = {expression(f.value)}" for f in fields]
    return [f"{keyword} {{", *lines, "}"]


def _field_block(stmt: ast.Output | ast.Return) -> tuple[str, tuple[ast.Field, ...]]:
    """`output { ... }` and `return { ... }`: the keyword and the fields."""
    if isinstance(stmt, ast.Output):
        return "output", stmt.fields
    return "return", stmt.fields or ()


def node_header(node: ast.NodeDef) -> str:
    """`node Name(port: type = default, ...) -> type {` (or `-> (name: type, ...)`)."""
    ports = ", ".join(
        f"{p.name.text}: {p.type.text}"
        + (f" = {expression(p.default)}" if p.default is not None else "")
        for p in node.ports
    )
    if node.result is not None:
        result = node.result.text
    else:
        result = "(" + ", ".join(f"{o.name.text}: {o.type.text}" for o in node.outputs) + ")"
    return f"node {node.name.text}({ports}) -> {result} {{"


def item_header(item: ast.Material | ast.NodeDef | ast.Scene) -> str:
    if isinstance(item, ast.Material):
        return f"material {item.name.text} {{"
    if isinstance(item, ast.Scene):
        return f"scene {item.name.text} {{"
    return node_header(item)


def light_header(light: ast.SceneLight) -> str:
    """`light NAME: KIND` (or `dynamic light NAME: KIND`, `environment: "sky.hdr"`)."""
    words = "".join(word.text + " " for word in light.words)
    kind = light.kind
    source = f'"{kind.value}"' if isinstance(kind, ast.String) else kind.text
    return f"{words}{light.name.text}: {source}"


def light_line(light: ast.SceneLight) -> str:
    """A light on one line: `light a: point { position = vec3(1, 2, 3), intensity = 5 }`
    (empty braces as written: `environment: studio` needs none)."""
    fields = ", ".join(f"{f.name.text} = {expression(f.value)}" for f in light.fields)
    if not fields:
        return light_header(light) + (" {}" if light.braces else "")
    return light_header(light) + f" {{ {fields} }}"


# A light longer than this (indent included) is printed one field a line.
LINE_WIDTH = 100


@dataclass
class _Printer:
    text: str
    comments: list[ast.Comment]
    lines: list[str]
    trailing: dict[int, str] = field(default_factory=dict)  # line index -> its comment
    # Comments are taken in source order (a trailing one may go early): a cursor
    # and flags make each lookup cheap, so formatting stays linear in the file.
    front: int = 0
    used: list[bool] = field(default_factory=list)
    starts: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.used = [False] * len(self.comments)
        self.starts = [c.span.start for c in self.comments]

    def trail(self, comment: ast.Comment | None) -> None:
        if comment is not None:
            self.trailing[len(self.lines) - 1] = comment.text.rstrip(" \t\r")

    def finish(self) -> list[str]:
        """Lines with trailing comments aligned in each run of consecutive lines."""
        out = list(self.lines)
        indices = sorted(self.trailing)
        run: list[int] = []

        def indent(i: int) -> int:
            return len(out[i]) - len(out[i].lstrip()) if i >= 0 else -1

        for index in [*indices, -2]:
            if run and (index != run[-1] + 1 or indent(index) != indent(run[-1])):
                column = max(len(out[i]) for i in run) + 2
                for i in run:
                    out[i] = out[i].ljust(column) + self.trailing[i]
                run = []
            run.append(index)
        return out

    def take_before(self, offset: int) -> list[ast.Comment]:
        """The comments not yet printed that start before `offset`, in order."""
        taken = []
        while self.front < len(self.comments) and self.comments[self.front].span.start < offset:
            if not self.used[self.front]:
                taken.append(self.comments[self.front])
                self.used[self.front] = True
            self.front += 1
        return taken

    def take_trailing(self, end: int) -> ast.Comment | None:
        """A one-line comment after `end` with only spaces between."""
        index = bisect.bisect_left(self.starts, end, lo=self.front)
        while index < len(self.comments) and self.used[index]:
            index += 1
        if index == len(self.comments):
            return None
        comment = self.comments[index]
        gap = self.text[end : comment.span.start]
        if gap.strip() or LINE_BREAK.search(gap) or LINE_BREAK.search(comment.text):
            return None
        self.used[index] = True
        return comment

    def emit_comments(self, comments: Sequence[ast.Comment], depth: int) -> None:
        for comment in comments:
            for line in LINE_BREAK.split(comment.text):
                line = line.strip(" \t\r") if depth else line.rstrip(" \t\r")
                self.lines.append(INDENT * depth + line)

    def blank_between(self, end: int, start: int) -> bool:
        """Whether the source has an empty line between two statements."""
        return _BLANK_LINE.search(self.text, end, start) is not None

    def item(self, lines: list[str], start: int, end: int, depth: int) -> None:
        self.emit_comments(self.take_before(start), depth)
        inner = self.take_before(end)  # comments inside a multi-line statement
        if inner:
            self.emit_comments(inner, depth)
        trailing = self.take_trailing(end)
        self.lines.extend(INDENT * depth + line for line in lines)
        self.trail(trailing)

    def comment_inside(self, start: int, end: int) -> bool:
        """Whether a comment not yet printed starts inside [start, end)."""
        index = bisect.bisect_left(self.starts, start, lo=self.front)
        return index < len(self.starts) and self.starts[index] < end

    def after_comma(self, end: int) -> int:
        """Past a `,` right after `end` (a light's field), so a comment after it trails."""
        rest = len(self.text) - len(self.text[end:].lstrip(" \t"))
        return rest + 1 if self.text.startswith(",", rest) else end

    def block(self, block: ast.Material | ast.NodeDef | ast.Scene) -> None:
        """A material or a custom node: its header, then its statements."""
        self.emit_comments(self.take_before(block.span.start), 0)
        body = block.statements[0].span.start if block.statements else block.span.end
        brace = self.text.rfind("{", block.name.span.end, body)
        self.lines.append(item_header(block))
        self.trail(self.take_trailing(brace + 1) if brace >= 0 else None)
        previous_end: int | None = None
        for stmt in block.statements:
            if previous_end is not None and self.blank_between(previous_end, stmt.span.start):
                self.lines.append("")
            self.statement(stmt)
            previous_end = stmt.span.end
        self.emit_comments(self.take_before(block.span.end), 1)
        self.lines.append("}")
        self.trail(self.take_trailing(block.span.end))

    def statement(self, stmt: ast.Statement | ast.SceneStatement) -> None:
        if isinstance(stmt, ast.SceneLight):
            self.light(stmt)
            return
        if isinstance(stmt, ast.Field):  # a scene's setting
            line = f"{stmt.name.text} = {expression(stmt.value)}"
            self.item([line], stmt.span.start, stmt.span.end, 1)
            return
        if not isinstance(stmt, ast.Output | ast.Return) or not _field_block(stmt)[1]:
            self.item(statement(stmt), stmt.span.start, stmt.span.end, 1)
            return
        keyword, fields = _field_block(stmt)
        self.emit_comments(self.take_before(stmt.span.start), 1)
        brace = self.text.rfind("{", stmt.span.start, fields[0].span.start)
        self.lines.append(INDENT + keyword + " {")
        self.trail(self.take_trailing(brace + 1) if brace >= 0 else None)
        for fld in fields:
            self.item(
                [f"{fld.name.text} = {expression(fld.value)}"],
                fld.span.start,
                fld.span.end,
                2,
            )
        self.emit_comments(self.take_before(stmt.span.end), 2)
        self.lines.append(INDENT + "}")
        self.trail(self.take_trailing(stmt.span.end))

    def light(self, light: ast.SceneLight) -> None:
        """On one line when it fits and holds no comment, else one field a line."""
        line = light_line(light)
        inside = self.comment_inside(light.span.start, light.span.end)
        if not light.fields or (not inside and len(INDENT + line) <= LINE_WIDTH):
            self.item([line], light.span.start, light.span.end, 1)
            return
        self.emit_comments(self.take_before(light.span.start), 1)
        brace = self.text.find("{", light.kind.span.end)
        self.lines.append(INDENT + light_header(light) + " {")
        self.trail(self.take_trailing(brace + 1) if brace >= 0 else None)
        for fld in light.fields:
            text = f"{fld.name.text} = {expression(fld.value)}"
            self.item([text], fld.span.start, self.after_comma(fld.span.end), 2)
        self.emit_comments(self.take_before(light.span.end), 2)
        self.lines.append(INDENT + "}")
        self.trail(self.take_trailing(light.span.end))


def format_file(tree: ast.File, text: str) -> str:
    """Canonical text of a parsed file; every comment is kept."""
    printer = _Printer(text, sorted(tree.comments, key=lambda c: c.span.start), [])
    previous: ast.Item | None = None
    for item in tree.items:
        if previous is not None and not (
            isinstance(item, ast.Import) and isinstance(previous, ast.Import)
        ):
            printer.lines.append("")
        if isinstance(item, ast.Import):
            printer.item([f'import "{item.path.value}"'], item.span.start, item.span.end, 0)
        else:
            printer.block(item)
        previous = item
    rest = printer.take_before(len(text) + 1)
    if rest and printer.lines:
        printer.lines.append("")
    printer.emit_comments(rest, 0)
    lines = printer.finish()
    return "\n".join(lines) + "\n" if lines else ""


def format_material(material: ast.Material) -> str:
    """Canonical text of a material built in code (no comments, no blank lines
    but one after the settings and one before the output)."""
    lines = [f"material {material.name.text} {{"]
    previous: str | None = None
    for stmt in material.statements:
        group = {
            ast.Shading: "settings",
            ast.Blend: "settings",
            ast.Param: "params",
            ast.Output: "output",
        }.get(type(stmt), "bindings")
        if previous is not None and group is not previous:
            lines.append("")
        lines.extend(INDENT + line for line in statement(stmt))
        previous = group
    lines.append("}")
    return "\n".join(lines) + "\n"
