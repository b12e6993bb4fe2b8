"""Values and IR back to a syntax tree, which matc.syntax.printer (fmt's printer, the
one `.mat` writer) turns into text.

The literals every writer of syntax shares live here (numbers, constants,
`#colours`, made-up binding names): `ir_to_syntax` and matc.graph.to_mat use
them, so a value prints one way whichever way it came.

`ir_to_syntax`: named nodes become bindings (in IR order, so definitions read
before uses); anonymous nodes used once are written inline; anonymous nodes
used more than once get a binding named after their kind. Operator nodes are
written as operators. The result resolves and checks to the same graph.
Custom-node calls are written inlined, as the IR holds them: a `promote` that
changes nothing is its argument, one that widens the vector constructor with
promotion's padding (as matc.passes.promote lowers it); names bound inside a
node's body are not the material's, so they become made-up bindings (`tinted_1`).
"""

from __future__ import annotations

import math

from matc import ir
from matc.ir.nodes import BY_NAME, PortKind
from matc.ir.shading import DEFAULT_BLEND, DEFAULT_SHADING
from matc.ir.types import pad_value, type_name
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span


def number_text(value: float) -> str:
    """A non-negative number as .mat reads it back exactly (`2`, `0.25`, `1e+20`)."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def number(value: float, span: Span = NO_SPAN) -> ast.Expr:
    """A number literal, negated (`-0.5`, `-0`) when its sign is set."""
    literal = ast.Number(number_text(abs(value)), span)
    if math.copysign(1.0, value) < 0:
        return ast.Call(ast.Ident("negate", span), (ast.Argument(None, literal, span),), "-", span)
    return literal


def hex_colour(values: tuple[float, ...]) -> str | None:
    """`#rrggbb(aa)` when every component is exactly a byte / 255, as a colour reads."""
    if len(values) not in (3, 4):
        return None
    digits = []
    for value in values:
        byte = round(value * 255.0)
        if not 0 <= byte <= 255 or byte / 255.0 != value or math.copysign(1.0, value) < 0:
            return None
        digits.append(f"{byte:02x}")
    return "#" + "".join(digits)


def constant(values: tuple[float, ...], *, colours: bool, span: Span = NO_SPAN) -> ast.Expr:
    """A constant: a number, a `#colour` (with `colours`, where the values are
    bytes: it reads back as one const node) or a vector constructor of numbers."""
    if len(values) == 1:
        return number(values[0], span)
    colour = hex_colour(values) if colours else None
    if colour is not None:
        return ast.HexColor(colour, span)
    parts = tuple(ast.Argument(None, number(v, span), span) for v in values)
    return ast.Call(ast.Ident(f"vec{len(values)}", span), parts, None, span)


def texture_option_arguments(
    value: tuple[float, ...], span: Span = NO_SPAN
) -> tuple[ast.Argument, ...]:
    """A texture node's options (its value: matc.ir.texture's encoding) as
    named arguments, T's; none for a call without options."""
    if not value:
        return ()
    from matc.ir.texture import decode, option_arguments  # (only where options are written)

    out = []
    for name, given in option_arguments(decode(value)):
        expr = ast.String(given, span) if isinstance(given, str) else _components(given, span)
        out.append(ast.Argument(ast.Ident(name, span), expr, span))
    return tuple(out)


def _components(values: tuple[float, ...], span: Span) -> ast.Expr:
    if len(values) == 1:
        return number(values[0], span)
    return constant(values, colours=False, span=span)


def fresh_name(stem: str, taken: set[str]) -> str:
    """`stem_1`, `stem_2`, ...: the first that is not taken (and take it)."""
    counter = 1
    while f"{stem}_{counter}" in taken:
        counter += 1
    taken.add(f"{stem}_{counter}")
    return f"{stem}_{counter}"


class _Unparser:
    def __init__(self, material: ir.Material) -> None:
        self.m = material
        roots = [node for _, node in material.outputs]
        roots += [p.node for p in material.params]
        self.uses = ir.users_count(material.nodes, roots)
        # The material's own names: a node's name inside a body is that body's.
        own = {(b.name, b.node) for b in material.bindings}
        self.names = [
            n.name if n.call < 0 or (n.name, i) in own else None
            for i, n in enumerate(material.nodes)
        ]
        self.taken = {n for n in self.names if n} | {p.name for p in material.params}
        nodes = material.nodes
        for index in range(len(nodes) - 1, -1, -1):  # a promote that changes nothing
            node = nodes[index]  # passes its readers on to its argument
            plain = node.op == ir.PROMOTE and nodes[node.args[0]].width == node.width
            if plain and self.names[index] is None:
                self.uses[node.args[0]] += self.uses[index] - 1
        self.exprs: list[ast.Expr] = []
        self.bindings: list[ast.Statement] = []

    def run(self) -> ast.Material:
        for index, node in enumerate(self.m.nodes):
            self.exprs.append(self.node(index, node))
        statements: list[ast.Statement] = []
        if self.m.shading != DEFAULT_SHADING:
            options = tuple(ast.Ident(o) for o in self.m.output_stage.options)
            statements.append(ast.Shading(ast.Ident(self.m.shading), options=options))
        if self.m.blend != DEFAULT_BLEND:
            args = (number(float(self.m.cutoff or 0.0)),) if self.m.blend == "masked" else None
            statements.append(ast.Blend(ast.Ident(self.m.blend), args))
        for param in self.m.params:
            value = self.m.nodes[param.node].value
            default = constant(value, colours=False) if value else None
            statements.append(
                ast.Param(ast.Ident(param.name), ast.Ident(type_name(param.width)), default)
            )
        statements += self.bindings
        fields = tuple(
            ast.Field(ast.Ident(name), self.exprs[node]) for name, node in self.m.outputs
        )
        statements.append(ast.Output(fields))
        return ast.Material(ast.Ident(self.m.name), tuple(statements))

    def node(self, index: int, node: ir.Node) -> ast.Expr:
        if node.op == ir.PARAM:
            return ast.Name(ast.Ident(node.attr))
        expr = self.expression(node)
        name = self.names[index]
        if (
            node.op == ir.PROMOTE
            and name is None
            and self.m.nodes[node.args[0]].width == node.width
        ):
            return expr  # the argument itself: named where the argument is
        if name is None and (self.uses[index] <= 1 or node.op in (ir.CONST, ir.TEXCOORD)):
            return expr
        stem = ir.vector(node.width) if node.op == ir.PROMOTE else node.op
        name = name or fresh_name(node.name or stem, self.taken)
        self.bindings.append(ast.Binding(ast.Ident(name), expr))
        return ast.Name(ast.Ident(name))

    def expression(self, node: ir.Node) -> ast.Expr:
        if node.op == ir.CONST:
            return constant(node.value, colours=False)
        if node.op == ir.SWIZZLE:
            return ast.Component(self.exprs[node.args[0]], ast.Ident(node.attr))
        if node.op == ir.PROMOTE:
            return self.promoted(node)
        args = [self.exprs[a] for a in node.args]
        definition = BY_NAME[node.op]
        if definition.operator is not None:
            return ast.Call(
                ast.Ident(node.op), tuple(ast.Argument(None, a) for a in args), definition.operator
            )
        if node.op == ir.TEXTURE:
            path = ast.Argument(None, ast.String(node.attr))
            uv = self.m.nodes[node.args[0]]
            options = texture_option_arguments(node.value)  # T's texture options
            if uv.op == ir.TEXCOORD:
                return ast.Call(ast.Ident(ir.TEXTURE), (path, *options))
            given = (path, ast.Argument(ast.Ident("uv"), args[0]), *options)
            return ast.Call(ast.Ident(ir.TEXTURE), given)
        ports = [p for p in definition.ports if p.kind is not PortKind.PATH]
        named = [ast.Argument(None, a) for a in args]
        if ports and len(ports) != len(args):
            named = [ast.Argument(ast.Ident(p.name), a) for p, a in zip(ports, args, strict=False)]
        return ast.Call(ast.Ident(node.op), tuple(named))

    def promoted(self, node: ir.Node) -> ast.Expr:
        """A custom node's port or result: its value (args[0]; the others only
        gave the width), widened as promotion widens it."""
        value = self.exprs[node.args[0]]
        have = self.m.nodes[node.args[0]].width
        if have == node.width:
            return value
        padding = [number(pad_value(have, i)) for i in range(have, node.width)] if have > 1 else []
        parts = tuple(ast.Argument(None, a) for a in (value, *padding))
        return ast.Call(ast.Ident(f"vec{node.width}"), parts)


def ir_to_syntax(material: ir.Material) -> ast.Material:
    return _Unparser(material).run()
