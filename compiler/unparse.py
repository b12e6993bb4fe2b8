"""IR back to a syntax tree, which matc.printer turns into .mat text.

Named nodes become bindings (in IR order, so definitions read before uses);
anonymous nodes used once are written inline; anonymous nodes used more than
once get a binding named after their kind. Operator nodes are written as
operators. The result resolves and checks to the same graph.
"""

from __future__ import annotations

from matc import ir
from matc import syntax as ast
from matc.nodes import BY_NAME, PortKind
from matc.shading import DEFAULT_BLEND, DEFAULT_SHADING
from matc.types import type_name


def number_text(value: float) -> str:
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


class _Unparser:
    def __init__(self, material: ir.Material) -> None:
        self.m = material
        roots = [node for _, node in material.outputs]
        roots += [p.node for p in material.params]
        self.uses = ir.users_count(material.nodes, roots)
        self.exprs: list[ast.Expr] = []
        self.bindings: list[ast.Statement] = []
        self.taken = {n.name for n in material.nodes if n.name} | {p.name for p in material.params}

    def fresh(self, stem: str) -> str:
        counter = 1
        while f"{stem}_{counter}" in self.taken:
            counter += 1
        self.taken.add(f"{stem}_{counter}")
        return f"{stem}_{counter}"

    def run(self) -> ast.Material:
        for index, node in enumerate(self.m.nodes):
            self.exprs.append(self.node(index, node))
        statements: list[ast.Statement] = []
        if self.m.shading != DEFAULT_SHADING:
            statements.append(ast.Shading(ast.Ident(self.m.shading)))
        if self.m.blend != DEFAULT_BLEND:
            args = (
                (ast.Number(number_text(float(self.m.cutoff or 0.0))),)
                if self.m.blend == "masked"
                else None
            )
            statements.append(ast.Blend(ast.Ident(self.m.blend), args))
        for param in self.m.params:
            value = self.m.nodes[param.node].value
            default = self.constant(value) if value else None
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
        if node.op == "param":
            return ast.Name(ast.Ident(node.attr))
        expr = self.expression(node)
        if node.name is None and (self.uses[index] <= 1 or node.op in ("const", "texcoord")):
            return expr
        name = node.name or self.fresh(node.op)
        self.bindings.append(ast.Binding(ast.Ident(name), expr))
        return ast.Name(ast.Ident(name))

    def constant(self, values: tuple[float, ...]) -> ast.Expr:
        parts = [self.number(v) for v in values]
        if len(parts) == 1:
            return parts[0]
        return ast.Call(ast.Ident(f"vec{len(parts)}"), tuple(ast.Argument(None, p) for p in parts))

    @staticmethod
    def number(value: float) -> ast.Expr:
        literal = ast.Number(number_text(abs(value)))
        if value < 0 or (value == 0 and str(value).startswith("-")):
            return ast.Call(ast.Ident("negate"), (ast.Argument(None, literal),), "-")
        return literal

    def expression(self, node: ir.Node) -> ast.Expr:
        if node.op == "const":
            return self.constant(node.value)
        if node.op == "swizzle":
            return ast.Component(self.exprs[node.args[0]], ast.Ident(node.attr))
        args = [self.exprs[a] for a in node.args]
        definition = BY_NAME[node.op]
        if definition.operator is not None:
            return ast.Call(
                ast.Ident(node.op), tuple(ast.Argument(None, a) for a in args), definition.operator
            )
        if node.op == "texture":
            path = ast.Argument(None, ast.String(node.attr))
            uv = self.m.nodes[node.args[0]]
            if uv.op == "texcoord":
                return ast.Call(ast.Ident("texture"), (path,))
            return ast.Call(ast.Ident("texture"), (path, ast.Argument(ast.Ident("uv"), args[0])))
        ports = [p for p in definition.ports if p.kind is not PortKind.PATH]
        named = [ast.Argument(None, a) for a in args]
        if ports and len(ports) != len(args):
            named = [ast.Argument(ast.Ident(p.name), a) for p, a in zip(ports, args, strict=False)]
        return ast.Call(ast.Ident(node.op), tuple(named))


def ir_to_syntax(material: ir.Material) -> ast.Material:
    return _Unparser(material).run()
