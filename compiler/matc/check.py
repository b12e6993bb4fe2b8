"""Type-check a material: infer every node's type and apply vec4 promotion.

Each node's type is the narrowest its inputs allow, as its node's `Shape` says
(an elementwise node is as wide as its widest generic argument, a reduction is a
float, a fixed shape has its own width; narrower arguments are promoted). Narrowing is never
implicit. Also checked here: components and swizzles, vector constructor
widths, param defaults and the masked cutoff (constants), output field types,
texture files, and what the main node does not reach (warnings).

Returns a TypedMaterial only when there is no error, so unchecked IR cannot
reach the passes or the backends.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

from matc import ir
from matc.diagnostics import Diagnostic
from matc.evaluate import constant_values, folded_values
from matc.ir.nodes import BY_NAME
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import (
    COMPONENT_SETS,
    FloatArray,
    all_fit_float32,
    component_list,
    parse_swizzle,
    promote_array,
    type_name,
)
from matc.liveness import effective_reads, unneeded_fields
from matc.syntax.source import Span

_GENERIC_WIDTH = (
    "an 'any' port or result is as wide as the widest argument the call gives an 'any' port"
)


@dataclass(frozen=True)
class CheckOptions:
    check_files: bool = True  # look for texture files (off for unsaved buffers)
    # Warn of what the output does not use (off for a custom node's body checked
    # on its own: resolve reports what its result does not read).
    warn_unused: bool = True


@dataclass(frozen=True)
class CheckResult:
    material: ir.Material  # with widths; error nodes where a diagnostic was made
    typed: ir.TypedMaterial | None
    diagnostics: tuple[Diagnostic, ...]


def check(material: ir.Material, options: CheckOptions = CheckOptions()) -> CheckResult:
    checker = _Checker(material)
    nodes = checker.infer_widths()
    # What the folder will see, swept once: setting the params' defaults below
    # changes no folded value (a param is never a constant).
    folded = folded_values(nodes)
    typed_nodes = checker.param_defaults(nodes, folded)
    cutoff = checker.cutoff(typed_nodes)
    checker.outputs(typed_nodes)
    checker.texture_spaces(typed_nodes, folded)
    if options.check_files:
        checker.texture_files(typed_nodes)
    if options.warn_unused:
        checker.unused(typed_nodes, folded)
    result = replace(material, nodes=tuple(typed_nodes), cutoff=cutoff)
    errors = any(d.is_error for d in checker.diagnostics)
    typed = None if errors else ir.TypedMaterial(result)
    return CheckResult(result, typed, tuple(checker.diagnostics))


class _Checker:
    def __init__(self, material: ir.Material) -> None:
        self.material = material
        self.diagnostics: list[Diagnostic] = []

    def error(self, code: str, span: Span, message: str, **extra: object) -> None:
        self.diagnostics.append(Diagnostic(code, span, message, **extra))  # type: ignore[arg-type]

    # ---- types ----

    def infer_widths(self) -> list[ir.Node]:
        nodes = list(self.material.nodes)
        for index, node in enumerate(nodes):
            if node.op == ir.ERROR:
                continue
            args = [nodes[a] for a in node.args]
            if ir.ERROR in [a.op for a in args]:  # (a list: a generator is slower per node)
                nodes[index] = replace(node, op=ir.ERROR, width=0)
                continue
            width = self._width(node, args)
            if not width:
                nodes[index] = replace(node, op=ir.ERROR)
            elif width != node.width:
                nodes[index] = ir.with_width(node, width)
        return nodes

    def _width(self, node: ir.Node, args: list[ir.Node]) -> int:
        """The node's width, or 0 after reporting why it has none."""
        if node.op in _GIVEN_WIDTH:
            return node.width
        if node.op == ir.SWIZZLE:
            return self._swizzle(node, args[0])
        if node.op == ir.PROMOTE:
            return self._promote(node, args)
        if node.op in ir.VECTORS:
            return self._construct(node, args)
        definition = BY_NAME[node.op]
        fixed = definition.fixed_widths
        generic = [a.width for f, a in zip(fixed, args, strict=True) if not f]  # (as above)
        operand = max(generic) if generic else 1
        for position, (port_fixed, arg) in enumerate(zip(fixed, args, strict=True)):
            wanted = port_fixed or operand
            if arg.width > wanted:
                port = definition.value_ports[position]
                self.error(
                    "E022",
                    node.arg_spans[position] if node.arg_spans else arg.span,
                    f"'{port.name}' of {node.op} takes a {type_name(wanted)}; "
                    f"this is a {type_name(arg.width)}",
                    notes=(
                        f"narrowing is never implicit: pick components, "
                        f"e.g. .{COMPONENT_SETS[1][:wanted]}",
                    ),
                )
                return 0
        return definition.shape.result(operand)

    def _promote(self, node: ir.Node, args: list[ir.Node]) -> int:
        """A custom node's port or result: its declared width (a generic one: the
        widest of the call's generic arguments, args[1:]; the value itself, a
        result wider than them, does not count); narrowing is never implicit."""
        width = node.width or max((a.width for a in args[1:]), default=args[0].width)
        if args[0].width <= width:
            return width
        self.error(
            "E022",
            node.arg_spans[0] if node.arg_spans else args[0].span,
            f"{node.attr} a {type_name(width)}; this is a {type_name(args[0].width)}",
            notes=(
                f"narrowing is never implicit: pick components, e.g. .{COMPONENT_SETS[1][:width]}",
                *(() if node.width else (_GENERIC_WIDTH,)),
            ),
        )
        return 0

    def _swizzle(self, node: ir.Node, base: ir.Node) -> int:
        indices = parse_swizzle(node.attr)
        if indices is None:
            self.error(
                "E021",
                node.span,
                f"'.{node.attr}' is not a swizzle",
                notes=("use up to four of r g b a, or of x y z w, without mixing the sets",),
            )
            return 0
        missing = [node.attr[i] for i, c in enumerate(indices) if c >= base.width]
        if missing:
            self.error(
                "E020",
                node.span,
                f"a {type_name(base.width)} has no component '.{missing[0]}'",
                notes=(f"a {type_name(base.width)} has {component_list(base.width)}",),
            )
            return 0
        return len(indices)

    def _construct(self, node: ir.Node, args: list[ir.Node]) -> int:
        total = sum(a.width for a in args)
        if total == node.width or (len(args) == 1 and args[0].width == 1):
            return node.width
        self.error(
            "E026",
            node.span,
            f"{node.op} needs {node.width} components; these give {total}",
            notes=(
                f"give {node.width} floats, values whose widths add up to "
                f"{node.width}, or one float for every component",
            ),
        )
        return 0

    # ---- constants: param defaults and the cutoff ----

    def param_defaults(
        self, nodes: list[ir.Node], folded: list[FloatArray | None]
    ) -> list[ir.Node]:
        # As the folder sees them (x * 0 is 0), or exactly where that is not finite.
        exact: list[FloatArray | None] = []  # swept only when a default does not fold
        for param in self.material.params:
            default = (0.0,) * param.width
            if param.default is not None:
                value = folded[param.default]
                if value is None:
                    exact = exact or constant_values(nodes)
                    value = exact[param.default]
                arg = nodes[param.default]
                if arg.op == ir.ERROR:
                    continue
                if value is None or arg.width > param.width or not all_fit_float32(value):
                    why = (
                        "is not a constant"
                        if value is None
                        else f"is a {type_name(arg.width)}"
                        if arg.width > param.width
                        else "is beyond the 32-bit float range"
                    )
                    self.error(
                        "E025",
                        arg.span,
                        f"the default of '{param.name}' {why}; "
                        f"it must be a constant {type_name(param.width)}",
                    )
                    continue
                default = tuple(float(v) for v in promote_array(value.reshape(-1), param.width))
            nodes[param.node] = replace(nodes[param.node], value=default)
        return nodes

    def cutoff(self, nodes: list[ir.Node]) -> float | None:
        cutoff = self.material.cutoff
        if not isinstance(cutoff, int) or isinstance(cutoff, bool):
            return cutoff
        if nodes[cutoff].op == ir.ERROR:
            return 0.5
        value = constant_values(nodes[: cutoff + 1])[cutoff]
        if value is None or value.shape[-1] != 1 or not all_fit_float32(value):
            reads_param = any(
                nodes[i].op == ir.PARAM
                for i, r in enumerate(ir.reachable(tuple(nodes), [cutoff]))
                if r
            )
            notes = (
                ("it is compiled into the shader, so a param cannot set it",) if reads_param else ()
            )
            self.error(
                "E027",
                self.material.cutoff_span,
                "the masked cutoff must be a constant float",
                notes=notes,
            )
            return 0.5
        number = float(value[0])
        if not 0.0 <= number <= 1.0:
            self.error(
                "W004",
                self.material.cutoff_span,
                f"cutoff {number:g} is outside [0, 1]: every fragment is "
                f"{'kept' if number < 0 else 'discarded'}",
            )
        return number

    # ---- the main node ----

    def outputs(self, nodes: list[ir.Node]) -> None:
        model = SHADING_MODELS[self.material.shading]
        spans = dict(self.material.output_spans)
        for name, index in self.material.outputs:
            field, node = model.field(name), nodes[index]
            assert field is not None
            if node.op != ir.ERROR and node.width > field.accepts:
                hint = "e.g. .r" if field.accepts == 1 else "e.g. .rgb"
                self.error(
                    "E022",
                    spans.get(name, node.span),
                    f"output '{name}' takes a {type_name(field.accepts)}; "
                    f"this is a {type_name(node.width)}",
                    notes=(f"narrowing is never implicit: pick components, {hint}",),
                )

    def texture_files(self, nodes: list[ir.Node]) -> None:
        base = self.material.source_dir or "."
        calls: dict[str, list[ir.Node]] = {}  # each path's texture calls, in one sweep
        for n in nodes:
            if n.op == ir.TEXTURE:
                calls.setdefault(n.attr, []).append(n)
        for path, on_path in calls.items():
            node = on_path[0]
            full = os.path.join(base, path)
            if not os.path.exists(full):
                from matc import texture_check  # (T's W006; loaded where a file is missing)

                if texture_check.has_default(on_path):
                    self.diagnostics.append(texture_check.missing_with_default(node, path))
                    continue
            if not os.path.isfile(full):
                self.error(
                    "E024",
                    node.span,
                    f"texture file '{path}' "
                    + ("is not a regular file" if os.path.exists(full) else "does not exist"),
                    notes=(
                        f"paths are relative to the .mat file's folder ({os.path.normpath(base)})",
                    ),
                )
                continue
            from matc.preview.probe import probe  # Pillow only for what is not a plain PNG

            problem = probe(full)
            if problem is not None:
                self.error("E030", node.span, f"texture file '{path}' is {problem}")

    def texture_spaces(self, nodes: list[ir.Node], values: list[FloatArray | None]) -> None:
        """W007: a pbr texture that glTF's rule cannot give a colour space."""
        if self.material.shading == "pbr" and any(n.op == ir.TEXTURE for n in nodes):
            from matc.texture_check import space_warnings  # (T's; pbr with textures only)

            material = replace(self.material, nodes=tuple(nodes))
            self.diagnostics += space_warnings(material, unneeded_fields(material, values))

    def unused(self, nodes: list[ir.Node], values: list[FloatArray | None]) -> None:
        material = replace(self.material, nodes=tuple(nodes))
        unneeded = unneeded_fields(material, values)
        for name, span in self.material.output_spans:
            if name in unneeded and unneeded[name].warn:
                reason = unneeded[name].reason
                self.error("W003", span, f"'{name}' has no effect: {reason}", unnecessary=True)
        # What the user asked for counts as used: a field set to 0 on purpose, a
        # param default, the cutoff.
        extra = [n for f, n in self.material.outputs if f in unneeded and not unneeded[f].warn]
        extra += [p.default for p in self.material.params if p.default is not None]
        if isinstance(self.material.cutoff, int) and not isinstance(self.material.cutoff, bool):
            extra.append(self.material.cutoff)
        read = ir.reachable(tuple(nodes), [n for _, n in self.material.outputs] + extra)
        effective = effective_reads(material, values, extra)
        for binding in self.material.bindings:
            if not effective[binding.node] and nodes[binding.node].op != ir.ERROR:
                self.error(
                    "W001",
                    binding.name_span,
                    f"'{binding.name}' {_left_out(read[binding.node])}",
                    unnecessary=True,
                )
        for param in self.material.params:
            if not effective[param.node]:
                self.error(
                    "W002",
                    param.name_span,
                    f"param '{param.name}' {_left_out(read[param.node])}",
                    unnecessary=True,
                )


def _left_out(read: bool) -> str:
    if not read:
        return "is not used by the output; it is left out"
    return (
        "has no effect on the output (it feeds only what is ignored); the optimiser leaves it out"
    )


# The kinds whose width resolve already gave (a literal, a declared type, vec2).
_GIVEN_WIDTH = frozenset({ir.CONST, ir.PARAM, ir.TEXCOORD})
