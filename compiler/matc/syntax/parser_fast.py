"""The fast path of parsing: recursive descent over grammar/matc_grammar/mat.lark.

It reads matc.syntax.lexer's tokens and builds exactly the tree (and the spans) that
Lark builds, in a fraction of the time. At the first token the grammar does not
allow it gives up; then matc.syntax.recovery runs Lark, which reports the errors and
keeps the tokens it can, and this parser builds the tree of those. So Lark
stays the reference of the syntax; tests/test_parser.py holds the two to the
same trees.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

from matc.syntax import tree as ast
from matc.syntax.lexer import STATEMENT_KEYWORDS, RawToken
from matc.syntax.source import Span

_OPERATORS = {
    "PLUS": ("add", "+"),
    "MINUS": ("subtract", "-"),
    "STAR": ("multiply", "*"),
    "SLASH": ("divide", "/"),
}
_SUM = ("PLUS", "MINUS")
_PRODUCT = ("STAR", "SLASH")
_LITERALS: dict[str, Callable[[str, Span], ast.Expr]] = {
    "NUMBER": ast.Number,
    "HEX_COLOR": ast.HexColor,
    "STRING": lambda text, span: ast.String(text[1:-1], span),
}
_STATEMENT_START = STATEMENT_KEYWORDS | {"RBRACE", "NAME"}


class _GiveUp(Exception):
    """The text is not in the grammar (or nests too deep): let Lark parse it."""


class _Parser:
    def __init__(self, tokens: list[RawToken]) -> None:
        self.tokens = tokens
        # Every token's kind, then "$END" twice: looking ahead (one token past
        # the current, as a scene statement does) needs no bounds check. (The
        # expression methods, which run for nearly every token, read it directly.)
        self.kinds = [token[0] for token in tokens] + ["$END", "$END"]
        self.at = 0

    # ---- tokens ----

    def peek(self, ahead: int = 0) -> str:
        return self.kinds[self.at + ahead]

    def take(self, kind: str) -> RawToken:
        if self.kinds[self.at] != kind:
            raise _GiveUp
        token = self.tokens[self.at]
        self.at += 1
        return token

    def ident(self) -> ast.Ident:
        _, value, start, end = self.take("NAME")
        return ast.Ident(value, Span(start, end))

    # ---- the file ----

    def file(self) -> tuple[ast.Item, ...]:
        items: list[ast.Item] = []
        while (kind := self.peek()) != "$END":
            if kind == "NODE":
                items.append(self.node_def())
            elif kind == "SCENE":
                items.append(self.scene())
            elif kind == "IMPORT":
                start = self.take("IMPORT")[2]
                _, value, path_start, end = self.take("STRING")
                path = ast.String(value[1:-1], Span(path_start, end))
                items.append(ast.Import(path, Span(start, end)))
            else:
                items.append(self.material())
        return tuple(items)

    def material(self) -> ast.Material:
        start = self.take("MATERIAL")[2]
        name = self.ident()
        statements, end = self.block()
        return ast.Material(name, statements, Span(start, end))

    def scene(self) -> ast.Scene:
        start = self.take("SCENE")[2]
        name = self.ident()
        self.take("LBRACE")
        statements: list[ast.SceneStatement] = []
        while self.peek() != "RBRACE":
            statements.append(self.scene_statement())
        end = self.take("RBRACE")[3]
        return ast.Scene(name, tuple(statements), Span(start, end))

    def scene_statement(self) -> ast.SceneStatement:
        """A setting (`name = value`, `output = value`), a light or the environment."""
        if self.peek() == "OUTPUT":  # the one setting whose name is a keyword
            _, value, start, end = self.take("OUTPUT")
            self.take("EQUAL")
            setting = self.expr()
            return ast.Field(
                ast.Ident(value, Span(start, end)), setting, Span(start, setting.span.end)
            )
        if self.peek(1) == "EQUAL":
            return self.field()
        names = [self.ident()]  # `environment`, `light NAME`, `dynamic light NAME`
        while len(names) < 3 and self.peek() == "NAME":
            names.append(self.ident())
        self.take("COLON")
        kind: ast.Ident | ast.String
        if self.peek() == "STRING":  # the environment's file
            _, value, start, end = self.take("STRING")
            kind = ast.String(value[1:-1], Span(start, end))
        else:
            kind = self.ident()
        fields: list[ast.Field] = []
        end = kind.span.end
        if self.peek() == "LBRACE":  # no braces: no fields
            self.at += 1
            while self.peek() == "NAME":
                fields.append(self.field())
                if self.peek() == "COMMA":
                    self.at += 1
            end = self.take("RBRACE")[3]
        span = Span(names[0].span.start, end)
        return ast.SceneLight(tuple(names[:-1]), names[-1], kind, tuple(fields), span)

    def block(self) -> tuple[tuple[ast.Statement, ...], int]:
        """`{ statement* }`: the statements and where the '}' ends."""
        self.take("LBRACE")
        statements: list[ast.Statement] = []
        while self.peek() != "RBRACE":
            statements.append(self.statement())
            if self.peek() not in _STATEMENT_START:
                raise _GiveUp
        return tuple(statements), self.take("RBRACE")[3]

    def node_def(self) -> ast.NodeDef:
        start = self.take("NODE")[2]
        name = self.ident()
        self.take("LPAR")
        ports: list[ast.Port] = []
        if self.peek() != "RPAR":
            ports.append(self.port())
            while self.peek() == "COMMA":
                self.take("COMMA")
                ports.append(self.port())
        self.take("RPAR")
        self.take("ARROW")
        result: ast.Ident | None = None
        outputs: list[ast.NodeOutput] = []
        if self.peek() == "LPAR":
            self.take("LPAR")
            outputs.append(self.node_output())
            while self.peek() == "COMMA":
                self.take("COMMA")
                outputs.append(self.node_output())
            self.take("RPAR")
        else:
            result = self.ident()
        statements, end = self.block()
        return ast.NodeDef(name, tuple(ports), result, tuple(outputs), statements, Span(start, end))

    def port(self) -> ast.Port:
        name, kind, default, end = self.declaration()
        return ast.Port(name, kind, default, Span(name.span.start, end))

    def declaration(self) -> tuple[ast.Ident, ast.Ident, ast.Expr | None, int]:
        """`name: type [= default]` (a param, a port): the parts and where it ends."""
        name = self.ident()
        self.take("COLON")
        kind = self.ident()
        if self.peek() != "EQUAL":
            return name, kind, None, kind.span.end
        self.take("EQUAL")
        default = self.expr()
        return name, kind, default, default.span.end

    def node_output(self) -> ast.NodeOutput:
        name = self.ident()
        self.take("COLON")
        kind = self.ident()
        return ast.NodeOutput(name, kind, Span(name.span.start, kind.span.end))

    def statement(self) -> ast.Statement:
        kind = self.peek()
        if kind == "SHADING":
            return self.shading()
        if kind == "BLEND":
            return self.blend()
        if kind == "PARAM":
            return self.param()
        if kind == "OUTPUT":
            return self.output()
        if kind == "RETURN":
            return self.return_()
        name = self.ident()
        self.take("EQUAL")
        value = self.expr()
        return ast.Binding(name, value, Span(name.span.start, value.span.end))

    def shading(self) -> ast.Shading:
        start = self.take("SHADING")[2]
        model = self.ident()
        if self.peek() != "LPAR":
            return ast.Shading(model, Span(start, model.span.end))
        self.take("LPAR")
        options: list[ast.Ident] = []
        if self.peek() != "RPAR":
            options.append(self.ident())
            while self.peek() == "COMMA":
                self.take("COMMA")
                options.append(self.ident())
        end = self.take("RPAR")[3]
        return ast.Shading(model, Span(start, end), tuple(options))

    def blend(self) -> ast.Blend:
        start = self.take("BLEND")[2]
        mode = self.ident()
        if self.peek() != "LPAR":
            return ast.Blend(mode, None, Span(start, mode.span.end))
        self.take("LPAR")
        args: list[ast.Expr] = []
        if self.peek() != "RPAR":
            args.append(self.expr())
            while self.peek() == "COMMA":
                self.take("COMMA")
                args.append(self.expr())
        end = self.take("RPAR")[3]
        return ast.Blend(mode, tuple(args), Span(start, end))

    def param(self) -> ast.Param:
        start = self.take("PARAM")[2]
        name, kind, default, end = self.declaration()
        return ast.Param(name, kind, default, Span(start, end))

    def output(self) -> ast.Output:
        start = self.take("OUTPUT")[2]
        fields, end = self.fields()
        return ast.Output(fields, Span(start, end))

    def fields(self) -> tuple[tuple[ast.Field, ...], int]:
        """`{ name = expr ... }`: the fields and where the '}' ends."""
        self.take("LBRACE")
        fields = []
        while self.peek() == "NAME":
            fields.append(self.field())
        return tuple(fields), self.take("RBRACE")[3]

    def field(self) -> ast.Field:
        """`name = expr`."""
        name = self.ident()
        self.take("EQUAL")
        value = self.expr()
        return ast.Field(name, value, Span(name.span.start, value.span.end))

    def return_(self) -> ast.Return:
        start = self.take("RETURN")[2]
        if self.peek() == "LBRACE":
            fields, end = self.fields()
            return ast.Return(None, fields, Span(start, end))
        value = self.expr()
        return ast.Return(value, None, Span(start, value.span.end))

    # ---- expressions: the grammar's precedence, left-associative ----

    def expr(self) -> ast.Expr:
        """sum: product (("+" | "-") product)*"""
        left = self.product()
        while (kind := self.kinds[self.at]) in _SUM:
            self.at += 1
            left = _operator(kind, left, self.product())
        return left

    def product(self) -> ast.Expr:
        """product: unary (("*" | "/") unary)*"""
        left = self.unary()
        while (kind := self.kinds[self.at]) in _PRODUCT:
            self.at += 1
            left = _operator(kind, left, self.unary())
        return left

    def unary(self) -> ast.Expr:
        """unary: "-" unary | atom ("." NAME)*"""
        if self.kinds[self.at] == "MINUS":
            start = self.tokens[self.at][2]
            self.at += 1
            operand = self.unary()
            span = Span(start, operand.span.end)
            argument = ast.Argument(None, operand, operand.span)
            return ast.Call(ast.Ident("negate", span), (argument,), "-", span)
        expr = self.atom()
        while self.kinds[self.at] == "DOT":
            self.at += 1
            components = self.ident()
            expr = ast.Component(expr, components, Span(expr.span.start, components.span.end))
        return expr

    def atom(self) -> ast.Expr:
        kind = self.kinds[self.at]
        if kind == "NAME":
            name = self.ident()
            if self.kinds[self.at] == "LPAR":
                return self.call(name)
            return ast.Name(name, name.span)
        if kind == "LPAR":
            start = self.tokens[self.at][2]
            self.at += 1
            inner = self.expr()
            close = self.take("RPAR")[3]
            return _respan(inner, Span(start, close))
        literal = _LITERALS.get(kind)
        if literal is None:
            raise _GiveUp
        _, value, start, end = self.tokens[self.at]
        self.at += 1
        return literal(value, Span(start, end))

    def call(self, callee: ast.Ident) -> ast.Call:
        self.take("LPAR")
        args = []
        if self.kinds[self.at] != "RPAR":
            args.append(self.argument())
            while self.kinds[self.at] == "COMMA":
                self.at += 1
                args.append(self.argument())
        end = self.take("RPAR")[3]
        return ast.Call(callee, tuple(args), None, Span(callee.span.start, end))

    def argument(self) -> ast.Argument:
        if self.kinds[self.at] == "NAME" and self.kinds[self.at + 1] == "COLON":
            name = self.ident()
            self.at += 1
            value = self.expr()
            return ast.Argument(name, value, Span(name.span.start, value.span.end))
        value = self.expr()
        return ast.Argument(None, value, value.span)


def _operator(kind: str, left: ast.Expr, right: ast.Expr) -> ast.Call:
    """`left + right` is add(left, right), written as an operator."""
    node, symbol = _OPERATORS[kind]
    span = Span(left.span.start, right.span.end)
    args = (ast.Argument(None, left, left.span), ast.Argument(None, right, right.span))
    return ast.Call(ast.Ident(node, span), args, symbol, span)


def _respan(expr: Any, span: Span) -> ast.Expr:
    """Parentheses leave no node, but their span is the expression's (as Lark's)."""
    result: ast.Expr = replace(expr, span=span)
    return result


def parse_fast(tokens: list[RawToken]) -> tuple[ast.Item, ...] | None:
    """The file's items, or None when the tokens are not a file of the grammar."""
    try:
        return _Parser(tokens).file()
    except (_GiveUp, RecursionError):
        return None
