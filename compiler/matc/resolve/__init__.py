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

import os
from dataclasses import dataclass, field

from matc import ir
from matc.diagnostics import Diagnostic, Related, did_you_mean
from matc.imports import LoadedFile, Program
from matc.ir.nodes import ALIASES, CALLABLE, NodeDef, PortKind, lookup
from matc.ir.shading import BLEND_MODES, DEFAULT_BLEND, DEFAULT_SHADING, SHADING_MODELS
from matc.ir.types import WIDTHS, fits_float32
from matc.resolve.custom import CustomNode, Scopes, custom_scopes
from matc.resolve.order import cycle_path, strongly_connected, topological_order
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, SourceMap, Span


@dataclass(frozen=True)
class ResolveResult:
    materials: tuple[ir.Material, ...]
    diagnostics: tuple[Diagnostic, ...]
    # The main file's custom nodes that no material calls, each lowered on its
    # own (ports as inputs of their declared types) so the checker sees their
    # bodies; generic ones are left out (their widths come from calls).
    bodies: tuple[ir.Material, ...] = ()
    scopes: Scopes | None = None


@dataclass(frozen=True)
class _Text:
    """A string literal: only a path port takes it."""

    value: str
    span: Span


@dataclass(frozen=True)
class _Outputs:
    """The value of a call of a node with named outputs: one is picked with `.name`."""

    node: CustomNode
    outputs: dict[str, int]
    span: Span


_Value = int | _Text | _Outputs


def single_file(tree: ast.File, path: str, broken_names: frozenset[str]) -> Program:
    """A program of one file that imports nothing (its imports are not followed)."""
    from matc.syntax.source import Source

    source = Source(path, "")
    main = LoadedFile(path, source, 0, tree, (), broken_names)
    return Program((main,), SourceMap(source), ())


def resolve(
    tree: ast.File,
    source_dir: str | None,
    broken_names: frozenset[str] = frozenset(),
    program: Program | None = None,
) -> ResolveResult:
    """Resolve the materials of `tree` (the program's main file, whose imports
    `program` holds; without one, the file's own nodes only)."""
    if program is None:
        program = single_file(tree, os.path.join(source_dir or "", "main.mat"), broken_names)
    scopes = custom_scopes(program)
    diagnostics: list[Diagnostic] = list(scopes.diagnostics)
    materials: list[ir.Material] = []
    seen: dict[str, ast.Material] = {}
    context = _Context(program, scopes, source_dir)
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
        resolver = _MaterialResolver(context, material, broken_names)
        materials.append(resolver.run())
        diagnostics.extend(resolver.diagnostics)
    bodies = _own_bodies(context, materials, diagnostics)
    return ResolveResult(tuple(materials), tuple(dict.fromkeys(diagnostics)), tuple(bodies), scopes)


def _own_bodies(
    context: _Context, materials: list[ir.Material], diagnostics: list[Diagnostic]
) -> list[ir.Material]:
    """Lower each of the main file's nodes on its own: what its body says wrong
    is reported once, called or not; the uncalled ones with typed ports are
    returned for the checker (a call checks the others)."""
    called = {c.node for m in materials for c in m.calls}
    bodies = []
    for custom in context.scopes.of(0).values():
        if custom.file != 0:
            continue
        resolver = _MaterialResolver(context, None, context.program.main.broken_names)
        body = resolver.standalone(custom)
        diagnostics.extend(resolver.diagnostics)
        if custom.name not in called and all(p.width for p in custom.ports):
            bodies.append(body)
    return bodies


@dataclass(frozen=True)
class _Context:
    program: Program
    scopes: Scopes
    source_dir: str | None  # the main file's folder: textures are relative to it


@dataclass
class _MaterialResolver:
    context: _Context
    material: ast.Material | None  # None: a node's body lowered on its own
    broken_names: frozenset[str]
    diagnostics: list[Diagnostic] = field(default_factory=list)
    nodes: list[ir.Node] = field(default_factory=list)
    env: dict[str, int | _Outputs] = field(default_factory=dict)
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

    def poison(self, span: Span) -> int:
        return self.add(ir.Node(ir.ERROR, span=span))

    # ---- the material block ----

    def run(self) -> ir.Material:
        assert self.material is not None
        statements = self.material.statements
        self._misplaced_in_material(statements)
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
            self._call_sites(),
        )

    def _call_sites(self) -> tuple[ir.CallSite, ...]:
        return tuple(c for c in self.calls if c is not None)

    def _misplaced_in_material(self, statements: tuple[ast.Statement, ...]) -> None:
        for statement in statements:
            if isinstance(statement, ast.Return):
                self.error(
                    "E038",
                    statement.span,
                    "return belongs in a node; a material gives its result in output { ... }",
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
        components = strongly_connected(list(by_name), deps)
        cyclic = self._report_cycles(by_name, deps, components)
        out = []
        for name in topological_order(list(by_name), deps, components, cyclic):
            binding = by_name[name]
            if name in cyclic:
                node = self.poison(binding.span)
            else:
                value = self._lower(orders[name], name)
                if isinstance(value, _Outputs):  # picked from by name later: `s.mask`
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
        if isinstance(value, _Outputs):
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
        if isinstance(value, _Outputs):
            name, first = value.node.name, next(iter(value.outputs), "")
            self.error(
                "E039",
                value.span,
                f"{name} has several outputs: pick one, as in {name}(...).{first}",
                notes=(f"{name}'s outputs: {', '.join(value.outputs)}",),
            )
            return self.poison(value.span)
        return value

    def _pick_output(self, value: _Outputs, picked: ast.Ident) -> int:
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

    def _name(self, expr: ast.Name) -> _Value:
        name = expr.ident.text
        if name in self.env:
            value = self.env[name]
            if isinstance(value, _Outputs):  # a misuse is reported where it is named
                return _Outputs(value.node, value.outputs, expr.span)
            return value
        if name in self.broken_names or name in self.declared:
            return self.poison(expr.span)  # its own statement already reported
        hint = did_you_mean(name, list(self.declared))
        notes: tuple[str, ...] = ()
        if lookup(name) is not None or name in self.scope:
            notes = (f"'{name}' is a node: call it, as in {name}(...)",)
        self.error("E012", expr.span, f"unknown name '{name}'", notes=notes, suggestion=hint)
        return self.poison(expr.span)

    def _call(self, call: ast.Call, args: list[_Value], binding: str | None) -> _Value:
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
        optional = frozenset(p.name for p in node.ports if p.default is not None)
        given = self._match_ports(node.name, _PORT_NAMES[node.name], optional, call, args)
        if given is None:
            return self.poison(call.span)
        bound = [
            given[p.name] if p.name in given else (self._default(p.default, call.span), call.span)
            for p in node.ports
        ]
        path = ""
        operands: list[int] = []
        operand_spans: list[Span] = []
        for port, (value, span) in zip(node.ports, bound, strict=True):
            if port.kind is PortKind.PATH:
                if not isinstance(value, _Text):
                    self.error(
                        "E023",
                        value.span if isinstance(value, _Outputs) else self.nodes[value].span,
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

    # ---- custom nodes: each call inlined ----

    def _custom_call(
        self, custom: CustomNode, call: ast.Call, args: list[_Value], binding: str | None
    ) -> _Value:
        if custom.broken:
            return self.poison(call.span)  # its recursion is reported
        optional = frozenset(p.name for p in custom.ports if p.default is not None)
        given = self._match_ports(custom.name, custom.port_names, optional, call, args)
        if given is None:
            return self.poison(call.span)
        index = self._open_call()
        values: list[tuple[int, Span]] = []
        for port in custom.ports:
            if port.name in given:
                value, span = given[port.name]
                values.append((self._operand(value, "'{}' of {}", port.name, custom.name), span))
            else:
                assert port.default is not None
                values.append((self._port_default(custom, port.default, index), call.span))
        outputs = self._inline(custom, values, index, call.span, binding)
        if custom.single:
            return outputs[""]
        return _Outputs(custom, outputs, call.span)

    def _port_default(self, custom: CustomNode, default: ast.Expr, index: int) -> int:
        """A port's default, lowered in the node's own file and in no binding's scope."""
        saved = (self.env, self.declared, self.file, self.call)
        self.env, self.declared, self.file, self.call = {}, {}, custom.file, index
        node = self._value(default, "a port default")
        self.env, self.declared, self.file, self.call = saved
        return node

    def _open_call(self) -> int:
        """The index of a new call site (filled in when its body is lowered)."""
        self.calls.append(None)
        return len(self.calls) - 1

    def _inline(
        self,
        custom: CustomNode,
        values: list[tuple[int, Span]],
        index: int,
        at: Span,
        binding: str | None,
    ) -> dict[str, int]:
        """Lower the node's body with its ports bound to `values`: the node of
        each output. The body's nodes carry the call's index."""
        saved = (self.env, self.declared, self.file, self.call, self.broken_names)
        parent = self.call
        self.call, self.file = index, custom.file
        self.broken_names = self.context.program.files[custom.file].broken_names
        generic = [v for (v, _), p in zip(values, custom.ports, strict=True) if not p.width]
        ports: list[tuple[str, int]] = []
        self.env, self.declared = {}, {}
        for port, definition, (value, span) in zip(
            custom.ports, custom.definition.ports, values, strict=True
        ):
            others = tuple(v for v in generic if v != value) if not port.width else ()
            promoted = self.add(
                ir.Node(
                    ir.PROMOTE,
                    (value, *others),
                    port.width,
                    span,
                    attr=f"'{port.name}' of {custom.name} takes",
                    arg_spans=(span,),
                )
            )
            self.env[port.name] = promoted
            self.declared.setdefault(port.name, definition.name.span)
            ports.append((port.name, promoted))
        statements = custom.definition.statements
        self._misplaced_in_node(custom, statements)
        bindings = self._bindings([s for s in statements if isinstance(s, ast.Binding)])
        outputs = self._returned(custom, statements, generic, binding)
        self.calls[index] = ir.CallSite(
            custom.name,
            at,
            parent,
            tuple(ports),
            tuple(outputs.items()),
            bindings,
            custom.definition.name.span,
        )
        self.env, self.declared, self.file, self.call, self.broken_names = saved
        return outputs

    def _misplaced_in_node(self, custom: CustomNode, statements: tuple[ast.Statement, ...]) -> None:
        for statement in statements:
            if isinstance(statement, ast.Param):
                self.declared.setdefault(statement.name.text, statement.name.span)  # uses: quiet
                self.error(
                    "E038",
                    statement.span,
                    f"a param belongs to a material, not to node {custom.name}",
                    notes=("give the node a port instead, and pass the param at the call",),
                )
            elif isinstance(statement, ast.Shading | ast.Blend | ast.Output):
                word = {ast.Shading: "shading", ast.Blend: "blend", ast.Output: "output"}
                self.error(
                    "E038",
                    statement.span,
                    f"{word[type(statement)]} belongs to a material, not to node {custom.name}",
                    notes=("a node gives its result with return",),
                )

    def _returned(
        self,
        custom: CustomNode,
        statements: tuple[ast.Statement, ...],
        generic: list[int],
        binding: str | None,
    ) -> dict[str, int]:
        """The node of each output, promoted to its declared type."""
        returns = [s for s in statements if isinstance(s, ast.Return)]
        for extra in returns[1:]:
            self.error(
                "E038",
                extra.span,
                f"node {custom.name} returns twice",
                related=(Related(returns[0].span, "first return"),),
            )
        values = self._return_values(custom, returns[0] if returns else None)
        outputs: dict[str, int] = {}
        for name, width in custom.outputs:
            value, span = values.get(name, (None, custom.definition.name.span))
            if value is None:
                outputs[name] = self.poison(span)
                continue
            what = f"output '{name}' of" if name else "the result of"
            others = tuple(v for v in generic if v != value) if not width else ()
            outputs[name] = self.add(
                ir.Node(
                    ir.PROMOTE,
                    (value, *others),
                    width,
                    span,
                    binding if custom.single else None,
                    attr=f"{what} {custom.name} is",
                    arg_spans=(span,),
                )
            )
        return outputs

    def _return_values(
        self, custom: CustomNode, returned: ast.Return | None
    ) -> dict[str, tuple[int, Span]]:
        name = custom.name
        if returned is None:
            self.error(
                "E038",
                custom.definition.name.span,
                f"node {name} has no return",
                notes=("end its body with: return <value>",),
            )
            return {}
        if custom.single:
            if returned.value is None:
                self.error(
                    "E038",
                    returned.span,
                    f"node {name} has one result: return a value, not {{ ... }}",
                )
                return {}
            return {"": (self._value(returned.value, f"the result of {name}"), returned.value.span)}
        if returned.fields is None:
            outputs = ", ".join(f"{o} = ..." for o, _ in custom.outputs)
            self.error(
                "E038",
                returned.span,
                f"node {name} has named outputs: return {{ {outputs} }}",
            )
            return {}
        return self._return_fields(custom, returned)

    def _return_fields(
        self, custom: CustomNode, returned: ast.Return
    ) -> dict[str, tuple[int, Span]]:
        declared = [o for o, _ in custom.outputs]
        values: dict[str, tuple[int, Span]] = {}
        for fld in returned.fields or ():
            key = fld.name.text
            if key not in declared:
                self.error(
                    "E039",
                    fld.name.span,
                    f"node {custom.name} has no output '{key}'",
                    notes=(f"{custom.name}'s outputs: {', '.join(declared)}",),
                    suggestion=did_you_mean(key, declared),
                )
                self._value(fld.value, f"output '{key}'")
                continue
            if key in values:
                self.error("E039", fld.name.span, f"output '{key}' is returned twice")
                continue
            values[key] = (self._value(fld.value, f"output '{key}'"), fld.value.span)
        missing = [o for o in declared if o not in values]
        if missing:
            self.error(
                "E039",
                returned.span,
                f"node {custom.name} does not return {', '.join(repr(m) for m in missing)}",
            )
        return values

    def standalone(self, custom: CustomNode) -> ir.Material:
        """The node's body lowered once on its own, its ports as inputs of their
        declared types (a float for a generic port): a material with no
        outputs that the checker can type. Also reports the body's bindings
        that its result does not read."""
        values: list[tuple[int, Span]] = []
        for port in custom.definition.ports:
            width = custom.ports[len(values)].width or 1
            node = ir.Node(ir.PARAM, (), width, port.span, port.name.text, attr=port.name.text)
            values.append((self.add(node), port.span))
        index = self._open_call()
        outputs = self._inline(custom, values, index, custom.definition.name.span, None)
        site = self.calls[index]
        assert site is not None
        read = ir.reachable(tuple(self.nodes), list(outputs.values()))
        for body_binding in site.bindings:
            if not read[body_binding.node] and self.nodes[body_binding.node].op != ir.ERROR:
                self.error(
                    "W001",
                    body_binding.name_span,
                    f"'{body_binding.name}' is not used by {custom.name}'s result; it is left out",
                    unnecessary=True,
                )
        definition = custom.definition
        folder = os.path.dirname(self.context.program.files[custom.file].source.path)
        return ir.Material(
            custom.name,
            definition.span,
            definition.name.span,
            DEFAULT_SHADING,
            DEFAULT_BLEND,
            None,
            tuple(self.nodes),
            (),
            (),
            site.bindings,
            (),
            folder or self.source_dir,
            NO_SPAN,
            self._call_sites(),
        )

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
        args: list[_Value],
    ) -> dict[str, tuple[_Value, Span]] | None:
        """Each argument by its port, with where it was written; None after a
        diagnostic (an unknown, repeated or missing port, too many arguments)."""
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
