"""Custom-node calls, inlined: each call's ports become `promote` nodes bound to
its arguments, its body is lowered with them in scope (in the node's own file),
and its result or named outputs are `promote` nodes of their declared types.
The body's nodes carry the call's index (`ir.Node.call`, into
`ir.Material.calls`). A node's body lowered on its own (`standalone`) is what
the checker sees of a node no material calls.

Before:  node half(x: float) -> float { return x * 0.5 }   color = half(p)
After:   %1 = promote (%0 p) : float ; %2 = const 0.5 ; %3 = multiply (%1, %2)
         %4 = promote (%3) : float     (calls: half at %1 -> %4)
"""

from __future__ import annotations

import os

from matc import ir
from matc.diagnostics import Related, did_you_mean
from matc.ir.shading import DEFAULT_BLEND, DEFAULT_SHADING
from matc.resolve.custom import CustomNode
from matc.resolve.lowering import Lowering, Outputs, Value
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span


class CustomCalls(Lowering):
    # ---- custom nodes: each call inlined ----

    def _custom_call(
        self, custom: CustomNode, call: ast.Call, args: list[Value], binding: str | None
    ) -> Value:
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
        return Outputs(custom, outputs, call.span)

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
            others = tuple(generic) if not port.width else ()  # the call's width: check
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
            custom.definition.doc,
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
            others = tuple(generic) if not width else ()  # the call's width, not the value's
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
