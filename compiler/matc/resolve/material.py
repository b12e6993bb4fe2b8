"""A material block: its settings (shading, blend and cutoff), params, bindings
and main-node fields, lowered into one `ir.Material`."""

from __future__ import annotations

from dataclasses import dataclass

from matc import ir
from matc.diagnostics import Related, did_you_mean
from matc.ir.shading import (
    BLEND_MODES,
    DEFAULT_BLEND,
    DEFAULT_SHADING,
    ENCODINGS,
    OUTPUT_STAGE_MODELS,
    SHADING_MODELS,
    TONEMAPS,
    OutputStage,
)
from matc.ir.types import WIDTHS
from matc.resolve.calls import CustomCalls
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span


@dataclass
class MaterialResolver(CustomCalls):
    # ---- the material block ----

    def run(self) -> ir.Material:
        assert self.material is not None
        statements = self.material.statements
        self._misplaced_in_material(statements)
        shadings = [s for s in statements if isinstance(s, ast.Shading)]
        shading = self._setting(shadings)
        stage = self._output_stage(shadings[0] if shadings else None, shading)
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
            stage,
        )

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

    def _output_stage(self, shading: ast.Shading | None, model: str) -> OutputStage:
        """`shading pbr(aces, srgb)`: at most one tone map and one encoding (E019)."""
        if shading is None or not shading.options:
            return OutputStage()
        if model not in OUTPUT_STAGE_MODELS:
            self.error(
                "E019",
                shading.options[0].span,
                f"shading {model} takes no options: it writes its colour as stored",
                notes=("tone mapping and encoding are options of shading pbr",),
            )
            return OutputStage()
        chosen: dict[str, ast.Ident] = {}
        for option in shading.options:
            kind = self._option_kind(option)
            if kind is not None and kind in chosen:
                first = chosen[kind]
                self.error(
                    "E019",
                    option.span,
                    f"a second {kind}: '{option.text}' after '{first.text}'",
                    related=(Related(first.span, "first set here"),),
                )
            elif kind is not None:
                chosen[kind] = option
        texts = {kind: option.text for kind, option in chosen.items()}
        return OutputStage(texts.get("tone map"), texts.get("encoding"))

    def _option_kind(self, option: ast.Ident) -> str | None:
        if option.text in TONEMAPS:
            return "tone map"
        if option.text in ENCODINGS:
            return "encoding"
        names = {**TONEMAPS, **ENCODINGS}
        self.error(
            "E019",
            option.span,
            f"unknown output option '{option.text}'",
            notes=(f"tone maps: {', '.join(TONEMAPS)}; encodings: {', '.join(ENCODINGS)}",),
            suggestion=did_you_mean(option.text, names),
        )
        return None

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
