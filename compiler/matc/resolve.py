"""Resolve a syntax tree into graph IR: names become node references.

Reports the graph rules of the node editor: names and output fields bound twice,
unknown names, nodes and arguments (with "did you mean"), wrong arity, cycles
(naming every node on them), unknown settings. Bindings are order-independent:
they are lowered in dependency order, found without recursion, so a chain of
100,000 bindings is as fine as a short one.

Before:  red = tint * wood.r
After:   %3 = swizzle 'r' (%1) ; %4 = multiply (%0, %3) ; red
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field

from matc import ir
from matc.diagnostics import Diagnostic, Related, did_you_mean
from matc.ir.nodes import ALIASES, CALLABLE, NodeDef, PortKind, lookup
from matc.ir.shading import BLEND_MODES, DEFAULT_BLEND, DEFAULT_SHADING, SHADING_MODELS
from matc.ir.types import WIDTHS, fits_float32
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span


@dataclass(frozen=True)
class ResolveResult:
    materials: tuple[ir.Material, ...]
    diagnostics: tuple[Diagnostic, ...]


@dataclass(frozen=True)
class _Text:
    """A string literal: only a path port takes it."""

    value: str
    span: Span


_Value = int | _Text


def resolve(
    tree: ast.File, source_dir: str | None, broken_names: frozenset[str] = frozenset()
) -> ResolveResult:
    diagnostics: list[Diagnostic] = []
    materials: list[ir.Material] = []
    seen: dict[str, ast.Material] = {}
    for material in tree.materials:
        first = seen.setdefault(material.name.text, material)
        if first is not material:
            diagnostics.append(
                Diagnostic(
                    "E028",
                    material.name.span,
                    f"material '{material.name.text}' is defined twice",
                    related=(Related(first.name.span, "first defined here"),),
                )
            )
        resolver = _MaterialResolver(material, source_dir, broken_names)
        materials.append(resolver.run())
        diagnostics.extend(resolver.diagnostics)
    return ResolveResult(tuple(materials), tuple(diagnostics))


@dataclass
class _MaterialResolver:
    material: ast.Material
    source_dir: str | None
    broken_names: frozenset[str]
    diagnostics: list[Diagnostic] = field(default_factory=list)
    nodes: list[ir.Node] = field(default_factory=list)
    env: dict[str, int] = field(default_factory=dict)
    declared: dict[str, Span] = field(default_factory=dict)  # every name bound, first span

    def error(self, code: str, span: Span, message: str, **extra: object) -> None:
        self.diagnostics.append(Diagnostic(code, span, message, **extra))  # type: ignore[arg-type]

    def add(self, node: ir.Node) -> int:
        self.nodes.append(node)
        return len(self.nodes) - 1

    def poison(self, span: Span) -> int:
        return self.add(ir.Node(ir.ERROR, span=span))

    # ---- the material block ----

    def run(self) -> ir.Material:
        statements = self.material.statements
        shading = self._setting([s for s in statements if isinstance(s, ast.Shading)])
        blend, cutoff_expr = self._blend([s for s in statements if isinstance(s, ast.Blend)])
        declared = self._params([s for s in statements if isinstance(s, ast.Param)])
        bindings = self._bindings([s for s in statements if isinstance(s, ast.Binding)])
        params = self._param_defaults(declared)
        # Like defaults, the cutoff is lowered after the bindings: it may name one.
        cutoff = (
            cutoff_expr
            if not isinstance(cutoff_expr, ast.Expr)
            else self._value(cutoff_expr, "the cutoff")
        )
        outputs, output_spans = self._outputs(
            [s for s in statements if isinstance(s, ast.Output)], shading
        )
        return ir.Material(
            self.material.name.text,
            self.material.span,
            self.material.name.span,
            shading,
            blend,
            cutoff,
            tuple(self.nodes),
            outputs,
            output_spans,
            bindings,
            params,
            self.source_dir,
            cutoff_expr.span if isinstance(cutoff_expr, ast.Expr) else NO_SPAN,
        )

    def _setting(self, shadings: list[ast.Shading]) -> str:
        for extra in shadings[1:]:
            self.error(
                "E019",
                extra.span,
                "shading is set twice",
                related=(Related(shadings[0].span, "first set here"),),
            )
        if not shadings:
            return DEFAULT_SHADING
        model = shadings[0].model
        if model.text in SHADING_MODELS:
            return model.text
        hint = did_you_mean(model.text, SHADING_MODELS)
        self.error(
            "E019",
            model.span,
            f"unknown shading model '{model.text}'",
            notes=(f"shading models: {', '.join(SHADING_MODELS)}",),
            suggestion=hint,
        )
        return DEFAULT_SHADING

    def _blend(self, blends: list[ast.Blend]) -> tuple[str, float | ast.Expr | None]:
        for extra in blends[1:]:
            self.error(
                "E019",
                extra.span,
                "blend is set twice",
                related=(Related(blends[0].span, "first set here"),),
            )
        if not blends:
            return DEFAULT_BLEND, None
        mode, args = blends[0].mode, blends[0].args or ()
        if mode.text not in BLEND_MODES:
            self.error(
                "E019",
                mode.span,
                f"unknown blend mode '{mode.text}'",
                notes=(f"blend modes: {', '.join(BLEND_MODES)}",),
                suggestion=did_you_mean(mode.text, BLEND_MODES),
            )
            return DEFAULT_BLEND, None
        takes_cutoff, default = BLEND_MODES[mode.text]
        if len(args) > (1 if takes_cutoff else 0):
            wanted = "at most one argument (the cutoff)" if takes_cutoff else "no arguments"
            self.error("E015", blends[0].span, f"blend {mode.text} takes {wanted}")
            return mode.text, default
        if not args:
            return mode.text, default if takes_cutoff else None
        return mode.text, args[0]

    def _param_defaults(
        self, declared: list[tuple[ast.Param, int, int]]
    ) -> tuple[ir.ParamDecl, ...]:
        """Defaults are lowered after the bindings, so one may name a constant binding."""
        return tuple(
            ir.ParamDecl(
                param.name.text,
                node,
                width,
                self._value(param.default, "a param default") if param.default else None,
                param.span,
                param.name.span,
            )
            for param, node, width in declared
        )

    def _params(self, params: list[ast.Param]) -> list[tuple[ast.Param, int, int]]:
        decls = []
        for param in params:
            name = param.name.text
            if self._claim(name, param.name.span):
                continue
            width = WIDTHS.get(param.type.text)
            if width is None:
                self.error(
                    "E025",
                    param.type.span,
                    f"unknown type '{param.type.text}'",
                    notes=("param types: float, vec2, vec3, vec4",),
                    suggestion=did_you_mean(param.type.text, WIDTHS),
                )
                self.env[name] = self.poison(param.span)
                continue
            node = self.add(ir.Node(ir.PARAM, (), width, param.span, name, attr=name))
            self.env[name] = node
            decls.append((param, node, width))
        return decls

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
        components = _strongly_connected(list(by_name), deps)
        cyclic = self._report_cycles(by_name, deps, components)
        out = []
        for name in _topological_order(list(by_name), deps, components, cyclic):
            binding = by_name[name]
            if name in cyclic:
                node = self.poison(binding.span)
            else:
                node = self._operand(self._lower(orders[name], name), "binding '{}'", name)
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
            path = _cycle_path(members, deps)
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

    # ---- outputs ----

    def _outputs(
        self, blocks: list[ast.Output], shading: str
    ) -> tuple[tuple[tuple[str, int], ...], tuple[tuple[str, Span], ...]]:
        model = SHADING_MODELS[shading]
        for extra in blocks[1:]:
            self.error(
                "E011",
                extra.span,
                "a second output block: the main node is bound once",
                related=(Related(blocks[0].span, "the first output block"),),
            )
        bound: dict[str, Span] = {}
        outputs: list[tuple[str, int]] = []
        for fld in blocks[0].fields if blocks else ():
            name = fld.name.text
            if model.field(name) is None:
                names = [f.name for f in model.fields]
                self.error(
                    "E018",
                    fld.name.span,
                    f"'{name}' is not an output of shading {shading}",
                    notes=(f"{shading} outputs: {', '.join(names)}",),
                    suggestion=did_you_mean(name, names),
                )
                self._value(fld.value, f"output '{name}'")
                continue
            if name in bound:
                self.error(
                    "E011",
                    fld.name.span,
                    f"output field '{name}' is bound twice",
                    related=(Related(bound[name], "first bound here"),),
                )
                continue
            bound[name] = fld.span
            outputs.append((name, self._value(fld.value, f"output '{name}'")))
        return tuple(outputs), tuple(bound.items())

    # ---- expressions (iterative post-order) ----

    def _value(self, expr: ast.Expr, where: str) -> int:
        return self._operand(self._lower(_postorder(expr)), where)

    def _lower(self, order: list[ast.Expr], binding: str | None = None) -> _Value:
        """Lower an expression listed in post-order: each one's operands are the
        last values built. The node that the whole expression makes is named
        after `binding` as it is made."""
        values: list[_Value] = []
        for expr in order[:-1]:
            values.append(self._build(expr, values, None))
        return self._build(order[-1], values, binding)

    def _build(self, expr: ast.Expr, values: list[_Value], binding: str | None) -> _Value:
        """The value of `expr`, taking its operands off the end of `values`."""
        if isinstance(expr, ast.Call):
            split = len(values) - len(expr.args)
            args = values[split:]
            del values[split:]
            return self._call(expr, args, binding)
        if isinstance(expr, ast.Component):
            return self._component(expr, values.pop(), binding)
        if isinstance(expr, ast.Name):
            return self._name(expr)
        if isinstance(expr, ast.Number):
            return self._number(expr, binding)
        if isinstance(expr, ast.HexColor):
            return self._hex(expr, binding)
        return _Text(expr.value, expr.span)

    def _component(self, expr: ast.Component, value: _Value, binding: str | None) -> int:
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

    def _operand(self, value: _Value, role: str, *names: str) -> int:
        """The node of a value; a string is reported. The message says what the
        value is: `role`, its `{}` filled from `names` (only for the message)."""
        if isinstance(value, _Text):
            self.error(
                "E023",
                value.span,
                f"a string cannot be {role.format(*names) if names else role}",
                notes=('strings only name files, as in texture("wood.png")',),
            )
            return self.poison(value.span)
        return value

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

    def _name(self, expr: ast.Name) -> int:
        name = expr.ident.text
        if name in self.env:
            return self.env[name]
        if name in self.broken_names or name in self.declared:
            return self.poison(expr.span)  # its own statement already reported
        hint = did_you_mean(name, list(self.declared))
        notes: tuple[str, ...] = ()
        if lookup(name) is not None:
            notes = (f"'{name}' is a node: call it, as in {name}(...)",)
        self.error("E012", expr.span, f"unknown name '{name}'", notes=notes, suggestion=hint)
        return self.poison(expr.span)

    def _call(self, call: ast.Call, args: list[_Value], binding: str | None) -> int:
        name = call.callee.text
        node = lookup(name)
        if node is None:
            hint = ALIASES.get(name) or did_you_mean(name, CALLABLE)
            self.error("E013", call.callee.span, f"unknown node '{name}'", suggestion=hint)
            return self.poison(call.span)
        if node.arity_variadic:
            return self._construct(node, call, args, binding)
        bound = self._match_ports(node, call, args)
        if bound is None:
            return self.poison(call.span)
        path = ""
        operands: list[int] = []
        operand_spans: list[Span] = []
        for port, (value, span) in zip(node.ports, bound, strict=True):
            if port.kind is PortKind.PATH:
                if not isinstance(value, _Text):
                    self.error(
                        "E023",
                        self.nodes[value].span,
                        f"'{port.name}' of {name} takes a file path in quotes",
                    )
                    return self.poison(call.span)
                path = value.value
            else:
                operands.append(self._operand(value, "'{}' of {}", port.name, name))
                operand_spans.append(span)
        return self.add(
            ir.Node(
                name,
                tuple(operands),
                node.result_width or 0,
                call.span,
                binding,
                attr=path,
                arg_spans=tuple(operand_spans),
            )
        )

    def _construct(
        self, node: NodeDef, call: ast.Call, args: list[_Value], binding: str | None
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

    def _match_ports(
        self, node: NodeDef, call: ast.Call, args: list[_Value]
    ) -> list[tuple[_Value, Span]] | None:
        """Arguments in port order, each with where it was written (defaults are
        filled in, written at the call); None after a diagnostic."""
        ports = _PORT_NAMES[node.name]
        given: dict[str, tuple[_Value, Span]] = {}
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
                        f"{node.name} takes {_count(len(ports))}, got {len(call.args)}",
                        notes=(f"{node.name}({', '.join(ports)})",),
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
                    f"{node.name} has no argument '{key}'",
                    notes=(f"{node.name}({', '.join(ports)})",),
                    suggestion=hint,
                )
                return None
            if key in given:
                self.error("E016", argument.name.span, f"argument '{key}' is given twice")
                return None
            given[key] = (value, argument.value.span)
        missing = [p.name for p in node.ports if p.name not in given and p.default is None]
        if missing:
            self.error(
                "E015",
                call.span,
                f"{node.name} is missing {', '.join(repr(m) for m in missing)}",
                notes=(f"{node.name}({', '.join(ports)})",),
            )
            return None
        return [
            given[p.name] if p.name in given else (self._default(p.default, call.span), call.span)
            for p in node.ports
        ]

    def _default(self, default: float | str | None, span: Span) -> int:
        if isinstance(default, str):
            return self.add(ir.Node(default, (), 2, span))
        return self.add(ir.Node(ir.CONST, (), 1, span, value=(float(default or 0.0),)))


_PORT_NAMES = {name: tuple(p.name for p in node.ports) for name, node in CALLABLE.items()}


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


def _topological_order(
    names: list[str],
    deps: dict[str, list[str]],
    components: list[list[str]],
    cyclic: set[str],
) -> list[str]:
    """Dependencies first, otherwise source order; cycles broken arbitrarily.

    Tarjan's components (`_strongly_connected`) come dependencies first, found by
    the same depth-first search: without a cycle each is one binding, in this
    order, so the search is run again only when there is a cycle."""
    if not cyclic:
        return [component[0] for component in components]
    order: list[str] = []
    state: dict[str, int] = {}  # 1 = in progress, 2 = done
    for root in names:
        if root in state:
            continue
        stack = [(root, 0)]
        state[root] = 1
        while stack:
            name, index = stack.pop()
            if index < len(deps[name]):
                stack.append((name, index + 1))
                dep = deps[name][index]
                if dep not in state:
                    state[dep] = 1
                    stack.append((dep, 0))
                continue
            state[name] = 2
            order.append(name)
    return order


def _strongly_connected(names: list[str], deps: dict[str, list[str]]) -> list[list[str]]:
    """Tarjan's algorithm without recursion: the components, dependencies first."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    components: list[list[str]] = []
    work: list[tuple[str, Iterator[str]]] = []  # the search's path, each with its unseen deps

    def visit(name: str) -> None:
        index[name] = low[name] = len(index)
        stack.append(name)
        on_stack.add(name)
        work.append((name, iter(deps[name])))

    for root in names:
        if root in index:
            continue
        visit(root)
        while work:
            name, unseen = work[-1]
            for dep in unseen:
                if dep not in index:
                    visit(dep)
                    break
                if dep in on_stack:
                    low[name] = min(low[name], index[dep])
            else:  # every dependency seen: `name` is finished
                work.pop()
                if low[name] == index[name]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == name:
                            break
                    components.append(component)
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[name])
    return components


def _cycle_path(members: list[str], deps: dict[str, list[str]]) -> list[str]:
    """A shortest cycle through the first member (breadth-first inside the component)."""
    start, inside = members[0], set(members)
    parent: dict[str, str] = {}
    queue = deque([start])
    while queue:
        name = queue.popleft()
        for dep in deps[name]:
            if dep not in inside:
                continue
            if dep == start:
                path = [name]
                while path[-1] != start:
                    path.append(parent[path[-1]])
                return list(reversed(path))
            if dep not in parent:
                parent[dep] = name
                queue.append(dep)
    return [start]
