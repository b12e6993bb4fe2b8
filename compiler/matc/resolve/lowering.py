"""Lowering of a block's bindings and expressions into graph IR: the state
every resolver shares (the nodes built, the names in scope, the file and the
custom-node call being lowered), bindings in dependency order, and each
expression kind. Custom-node calls are `matc.resolve.calls`' part; a material's
statements are `matc.resolve.material`'s."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from matc import ir
from matc.diagnostics import Diagnostic, Related, did_you_mean
from matc.imports import Program
from matc.ir.nodes import ALIASES, CALLABLE, NodeDef, PortKind, lookup
from matc.ir.types import fits_float32
from matc.resolve.custom import CustomNode, Scopes
from matc.resolve.order import cycle_path, strongly_connected, topological_order
from matc.syntax import tree as ast
from matc.syntax.source import Span


@dataclass(frozen=True)
class Text:
    """A string literal: only a path port takes it."""

    value: str
    span: Span


@dataclass(frozen=True)
class Outputs:
    """The value of a call of a node with named outputs: one is picked with `.name`."""

    node: CustomNode
    outputs: dict[str, int]
    span: Span


Value = int | Text | Outputs


@dataclass(frozen=True)
class Context:
    program: Program
    scopes: Scopes
    source_dir: str | None  # the main file's folder: textures are relative to it


@dataclass
class Lowering:
    context: Context
    material: ast.Material | None  # None: a node's body lowered on its own
    broken_names: frozenset[str]
    diagnostics: list[Diagnostic] = field(default_factory=list)
    nodes: list[ir.Node] = field(default_factory=list)
    env: dict[str, int | Outputs] = field(default_factory=dict)
    declared: dict[str, Span] = field(default_factory=dict)  # every name bound, first span
    file: int = 0  # the file whose text is being lowered (a node's, inside a call)
    call: int = -1  # the call being inlined, if any
    calls: list[ir.CallSite | None] = field(default_factory=list)

    @property
    def source_dir(self) -> str | None:
        return self.context.source_dir

    @property
    def scope(self) -> dict[str, CustomNode]:
        return self.context.scopes.of(self.file)

    def error(self, code: str, span: Span, message: str, **extra: object) -> None:
        self.diagnostics.append(Diagnostic(code, span, message, **extra))  # type: ignore[arg-type]

    def add(self, node: ir.Node) -> int:
        if self.call >= 0:
            node = ir.with_call(node, self.call)
        self.nodes.append(node)
        return len(self.nodes) - 1

    def _call_sites(self) -> tuple[ir.CallSite, ...]:
        return tuple(c for c in self.calls if c is not None)

    def poison(self, span: Span) -> int:
        return self.add(ir.Node(ir.ERROR, span=span))

    def _claim(self, name: str, span: Span) -> bool:
        """Report a name bound twice; True if `name` was already taken."""
        if name not in self.declared:
            self.declared[name] = span
            return False
        self.error(
            "E010",
            span,
            f"'{name}' is bound twice",
            related=(Related(self.declared[name], "first bound here"),),
        )
        return True

    # ---- bindings, in dependency order ----

    def _bindings(self, bindings: list[ast.Binding]) -> tuple[ir.Binding, ...]:
        unique = [b for b in bindings if not self._claim(b.name.text, b.name.span)]
        by_name = {b.name.text: b for b in unique}
        # Each value's expressions are listed once: for its dependencies, then to lower it.
        orders = {b.name.text: _postorder(b.value) for b in unique}
        deps = {
            name: [
                e.ident.text for e in order if isinstance(e, ast.Name) and e.ident.text in by_name
            ]
            for name, order in orders.items()
        }
        components = strongly_connected(list(by_name), deps)
        cyclic = self._report_cycles(by_name, deps, components)
        out = []
        for name in topological_order(list(by_name), deps, components, cyclic):
            binding = by_name[name]
            if name in cyclic:
                node = self.poison(binding.span)
            else:
                value = self._lower(orders[name], name)
                if isinstance(value, Outputs):  # picked from by name later: `s.mask`
                    self.env[name] = value
                    continue
                node = self._operand(value, "binding '{}'", name)
                if self.nodes[node].name is None:  # an error node, made or read
                    self.nodes[node] = ir.with_name(self.nodes[node], name)
            self.env[name] = node
            out.append(ir.Binding(name, node, binding.span, binding.name.span))
        out.sort(key=lambda b: b.span.start)
        return tuple(out)

    def _report_cycles(
        self,
        by_name: dict[str, ast.Binding],
        deps: dict[str, list[str]],
        components: list[list[str]],
    ) -> set[str]:
        cyclic: set[str] = set()
        for component in components:
            if len(component) == 1 and component[0] not in deps[component[0]]:
                continue
            members = sorted(component, key=lambda n: by_name[n].span.start)
            path = cycle_path(members, deps)
            first = by_name[members[0]]
            self.error(
                "E017",
                first.name.span,
                "cycle: " + " -> ".join(path + [path[0]]),
                notes=("a node cannot feed itself, directly or through others",),
                related=tuple(
                    Related(by_name[n].name.span, f"'{n}' is on the cycle") for n in path
                ),
            )
            cyclic.update(component)
        return cyclic

    # ---- expressions (iterative post-order) ----

    def _value(self, expr: ast.Expr, where: str) -> int:
        return self._operand(self._lower(_postorder(expr)), where)

    def _lower(self, order: list[ast.Expr], binding: str | None = None) -> Value:
        """Lower an expression listed in post-order: each one's operands are the
        last values built. The node that the whole expression makes is named
        after `binding` as it is made."""
        values: list[Value] = []
        for expr in order[:-1]:
            values.append(self._build(expr, values, None))
        return self._build(order[-1], values, binding)

    def _build(self, expr: ast.Expr, values: list[Value], binding: str | None) -> Value:
        """The value of `expr`, taking its operands off the end of `values`."""
        # `type() is`, commonest kinds first, not isinstance in source order: with
        # _operand's int test, 5% of resolve at 10,000 nodes
        if type(expr) is ast.Call:
            split = len(values) - len(expr.args)
            args = values[split:]
            del values[split:]
            return self._call(expr, args, binding)
        if type(expr) is ast.Name:
            return self._name(expr)
        if type(expr) is ast.Number:
            return self._number(expr, binding)
        if type(expr) is ast.Component:
            return self._component(expr, values.pop(), binding)
        if type(expr) is ast.HexColor:
            return self._hex(expr, binding)
        assert isinstance(expr, ast.String)
        return Text(expr.value, expr.span)

    def _component(self, expr: ast.Component, value: Value, binding: str | None) -> int:
        if isinstance(value, Outputs):
            return self._pick_output(value, expr.components)
        base = self._operand(value, "swizzled")
        swizzle = ir.Node(
            ir.SWIZZLE,
            (base,),
            span=expr.span,
            name=binding,
            attr=expr.components.text,
            arg_spans=(expr.base.span,),
        )
        return self.add(swizzle)

    def _operand(self, value: Value, role: str, *names: str) -> int:
        """The node of a value; a string is reported. The message says what the
        value is: `role`, its `{}` filled from `names` (only for the message)."""
        if type(value) is int:  # nearly always
            return value
        if isinstance(value, Text):
            self.error(
                "E023",
                value.span,
                f"a string cannot be {role.format(*names) if names else role}",
                notes=('strings only name files, as in texture("wood.png")',),
            )
            return self.poison(value.span)
        if isinstance(value, Outputs):
            name, first = value.node.name, next(iter(value.outputs), "")
            self.error(
                "E039",
                value.span,
                f"{name} has several outputs: pick one, as in {name}(...).{first}",
                notes=(f"{name}'s outputs: {', '.join(value.outputs)}",),
            )
            return self.poison(value.span)
        return value

    def _pick_output(self, value: Outputs, picked: ast.Ident) -> int:
        if picked.text in value.outputs:
            return value.outputs[picked.text]
        names = list(value.outputs)
        self.error(
            "E039",
            picked.span,
            f"{value.node.name} has no output '{picked.text}'",
            notes=(f"{value.node.name}'s outputs: {', '.join(names)}",),
            suggestion=did_you_mean(picked.text, names),
        )
        return self.poison(picked.span)

    def _number(self, expr: ast.Number, binding: str | None) -> int:
        value = float(expr.text)
        if not fits_float32(value):
            self.error(
                "E003",
                expr.span,
                f"{expr.text} is out of range for a 32-bit float (largest: 3.4028235e38)",
            )
            return self.poison(expr.span)
        return self.add(ir.Node(ir.CONST, (), 1, expr.span, binding, value=(value,)))

    def _hex(self, expr: ast.HexColor, binding: str | None) -> int:
        digits = expr.text[1:]
        if len(digits) in (3, 4):
            digits = "".join(ch * 2 for ch in digits)
        if len(digits) not in (6, 8):
            self.error(
                "E003",
                expr.span,
                f"'{expr.text}' is not a colour",
                notes=("write #rgb, #rgba, #rrggbb or #rrggbbaa",),
            )
            return self.poison(expr.span)
        values = tuple(int(digits[i : i + 2], 16) / 255.0 for i in range(0, len(digits), 2))
        return self.add(ir.Node(ir.CONST, (), len(values), expr.span, binding, value=values))

    def _name(self, expr: ast.Name) -> Value:
        name = expr.ident.text
        if name in self.env:
            value = self.env[name]
            if isinstance(value, Outputs):  # a misuse is reported where it is named
                return Outputs(value.node, value.outputs, expr.span)
            return value
        if name in self.broken_names or name in self.declared:
            return self.poison(expr.span)  # its own statement already reported
        hint = did_you_mean(name, list(self.declared))
        notes: tuple[str, ...] = ()
        if lookup(name) is not None or name in self.scope:
            notes = (f"'{name}' is a node: call it, as in {name}(...)",)
        self.error("E012", expr.span, f"unknown name '{name}'", notes=notes, suggestion=hint)
        return self.poison(expr.span)

    def _call(self, call: ast.Call, args: list[Value], binding: str | None) -> Value:
        name = call.callee.text
        node = lookup(name)
        if node is None:
            custom = self.scope.get(name)
            if custom is not None:
                return self._custom_call(custom, call, args, binding)
            known = [*CALLABLE, *self.scope]
            hint = ALIASES.get(name) or did_you_mean(name, known)
            failed = [
                s.path.value
                for s, target in self.context.program.files[self.file].imports
                if target < 0
            ]
            notes = tuple(f"it may be in '{path}', which could not be imported" for path in failed)
            self.error(
                "E013", call.callee.span, f"unknown node '{name}'", notes=notes, suggestion=hint
            )
            return self.poison(call.span)
        if node.arity_variadic:
            return self._construct(node, call, args, binding)
        ports, optional = _SIGNATURES[node.name]
        options: tuple[float, ...] = ()  # a texture's options, as its node's value
        if node.name == ir.TEXTURE and _named_beyond(call, ports):
            # its options are no ports (T; loaded only where a call writes one)
            from matc.resolve.texture import split_options

            call, args, found, errors = split_options(call, args, self.nodes, ports)
            self.diagnostics += errors
            if found is None:
                return self.poison(call.span)
            options = found.encode()
        given = self._match_ports(node.name, ports, optional, call, args)
        if given is None:
            return self.poison(call.span)
        bound = [
            given.get(p.name) or (self._default(p.default, call.span), call.span)
            for p in node.ports
        ]
        path = ""
        operands: list[int] = []
        operand_spans: list[Span] = []
        for port, (value, span) in zip(node.ports, bound, strict=True):
            if port.kind is PortKind.PATH:
                if not isinstance(value, Text):
                    self.error(
                        "E023",
                        value.span if isinstance(value, Outputs) else self.nodes[value].span,
                        f"'{port.name}' of {name} takes a file path in quotes",
                    )
                    return self.poison(call.span)
                path = self._texture_path(value.value)
            else:
                operands.append(self._operand(value, "'{}' of {}", port.name, name))
                operand_spans.append(span)
        return self.add(
            ir.Node(
                name,
                tuple(operands),
                node.shape.width,
                call.span,
                binding,
                value=options,
                attr=path,
                arg_spans=tuple(operand_spans),
            )
        )

    def _construct(
        self, node: NodeDef, call: ast.Call, args: list[Value], binding: str | None
    ) -> int:
        named = [a for a in call.args if a.name is not None]
        if named:
            self.error(
                "E014",
                named[0].name.span if named[0].name else named[0].span,
                f"{node.name} takes positional components, not named arguments",
            )
            return self.poison(call.span)
        operands = tuple(self._operand(v, "a component of {}", node.name) for v in args)
        spans = tuple(a.value.span for a in call.args)
        width = node.result_width or 0
        return self.add(ir.Node(node.name, operands, width, call.span, binding, arg_spans=spans))

    def _texture_path(self, path: str) -> str:
        """A texture path as the material's folder sees it (a node's textures are
        relative to the node's own file)."""
        if self.file == 0 or os.path.isabs(path):
            return path
        folder = os.path.dirname(self.context.program.files[self.file].source.path)
        return os.path.relpath(os.path.join(folder, path), self.source_dir or ".")

    def _match_ports(
        self,
        title: str,
        ports: tuple[str, ...],
        optional: frozenset[str],
        call: ast.Call,
        args: list[Value],
    ) -> dict[str, tuple[Value, Span]] | None:
        """Each argument by its port, with where it was written; None after a
        diagnostic (an unknown, repeated or missing port, too many arguments)."""
        given: dict[str, tuple[Value, Span]] = {}
        seen_named = False
        for argument, value in zip(call.args, args, strict=True):
            if argument.name is None:
                if seen_named:
                    self.error("E016", argument.span, "a positional argument after a named one")
                    return None
                if len(given) >= len(ports):
                    self.error(
                        "E015",
                        argument.span,
                        f"{title} takes {_count(len(ports))}, got {len(call.args)}",
                        notes=(f"{title}({', '.join(ports)})",),
                    )
                    return None
                given[ports[len(given)]] = (value, argument.value.span)
                continue
            seen_named = True
            key = argument.name.text
            if key not in ports:
                hint = did_you_mean(key, ports)
                self.error(
                    "E014",
                    argument.name.span,
                    f"{title} has no argument '{key}'",
                    notes=(f"{title}({', '.join(ports)})",),
                    suggestion=hint,
                )
                return None
            if key in given:
                self.error("E016", argument.name.span, f"argument '{key}' is given twice")
                return None
            given[key] = (value, argument.value.span)
        missing = [p for p in ports if p not in given and p not in optional]
        if missing:
            self.error(
                "E015",
                call.span,
                f"{title} is missing {', '.join(repr(m) for m in missing)}",
                notes=(f"{title}({', '.join(ports)})",),
            )
            return None
        return given

    def _default(self, default: float | str | None, span: Span) -> int:
        if isinstance(default, str):
            return self.add(ir.Node(default, (), 2, span))
        return self.add(ir.Node(ir.CONST, (), 1, span, value=(float(default or 0.0),)))

    def _custom_call(
        self, custom: CustomNode, call: ast.Call, args: list[Value], binding: str | None
    ) -> Value:
        raise NotImplementedError  # matc.resolve.calls.CustomCalls


# Each node's port names and the optional ones, read at every call.
_SIGNATURES = {
    name: (
        tuple(p.name for p in node.ports),
        frozenset(p.name for p in node.ports if p.default is not None),
    )
    for name, node in CALLABLE.items()
}


def _named_beyond(call: ast.Call, ports: tuple[str, ...]) -> bool:
    """A named argument that is none of the ports (a texture's option, or a typo)."""
    return any(a.name is not None and a.name.text not in ports for a in call.args)


def _count(n: int) -> str:
    return "no arguments" if n == 0 else f"{n} argument{'s' if n != 1 else ''}"


def _postorder(root: ast.Expr) -> list[ast.Expr]:
    """Every expression in `root`, operands (left to right) before their user,
    without recursion: the reverse of a preorder that visits operands right to left."""
    out: list[ast.Expr] = []
    stack = [root]
    while stack:
        expr = stack.pop()
        out.append(expr)
        if isinstance(expr, ast.Call):
            stack.extend(a.value for a in expr.args)
        elif isinstance(expr, ast.Component):
            stack.append(expr.base)
    out.reverse()
    return out
