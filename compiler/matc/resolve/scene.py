"""Scene blocks: syntax to `matc.ir.scene.Scene`, validated against its tables.

Before:  scene Lamp { light a: point { position = vec3(0, 1, 2) * 2 } ambient = 0.1 }
After:   Scene("Lamp", lights=(Light("a", "point", (("position", (0, 2, 4)),)),),
               ambient=(0.1, 0.1, 0.1))

Every value is a constant expression, folded with the evaluator (the values are
lowered as the bindings of one material of their own, resolved and checked as
any, so a value reads custom nodes and reports what a binding would); a value
that does not fold is E054. `dynamic(value)`, or every field of a `dynamic
light`, makes a uniform starting at the value. The program sees the main
file's scenes and those of the files it imports directly (as custom nodes);
an implicit import (the standard library's scenes, when a build names a scene)
is shadowed quietly.

Diagnostics: E046 (light kind), E047 (light field), E048 (setting), E049
(width), E050 (range), E051 (a spot's cone inside its inner), E052 (defined
twice), E053 (not `light`), E054 (not a constant), E055 (camera, output, mesh
attribute), E057 (dynamic misused).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from matc.check import CheckOptions, check
from matc.diagnostics import Diagnostic, Related, did_you_mean
from matc.evaluate import constant_values, folded_values
from matc.ir import ERROR
from matc.ir.scene import (
    CAMERAS,
    DEFAULT_MESH,
    LIGHT_KINDS,
    MESH_ATTRIBUTES,
    MESH_CALL,
    OUTPUT_MODES,
    OUTPUT_OPTIONS,
    SETTINGS,
    Light,
    LightKind,
    Mesh,
    Scene,
    SceneOutput,
    SceneValue,
)
from matc.ir.types import TYPE_NAMES
from matc.resolve.lowering import Context
from matc.resolve.material import MaterialResolver
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span

DYNAMIC = "dynamic"  # dynamic(value): a uniform; `dynamic light`: every field one
LIGHT = "light"
_LIGHT_WORDS = ((LIGHT,), (DYNAMIC, LIGHT))
_AMBIENT = "ambient"
_DEFAULTS = Scene("")  # what a scene that sets nothing has (ir.scene's defaults)


@dataclass(frozen=True)
class SceneResult:
    scenes: tuple[Scene, ...]  # the scenes the main file sees, its own first
    diagnostics: tuple[Diagnostic, ...]


def resolve_scenes(context: Context) -> SceneResult:
    """Every scene the main file sees, resolved; a name taken twice is E052."""
    diagnostics: list[Diagnostic] = []
    seen: dict[str, tuple[ast.Scene, bool]] = {}  # name -> (first, whether implicit)
    chosen: list[tuple[int, ast.Scene]] = []
    for file, scene, via in _visible(context):
        implicit = via is not None and via.span == NO_SPAN
        first = seen.get(scene.name.text)
        if first is not None and first[0] is scene:  # one file imported twice
            continue
        if first is None:
            seen[scene.name.text] = (scene, implicit)
            chosen.append((file, scene))
        elif not implicit and not first[1]:
            diagnostics.append(_twice(scene, first[0], via))
    scenes = []
    for file, scene in chosen:
        resolver = _SceneResolver(context, file, scene)
        scenes.append(resolver.run())
        diagnostics.extend(resolver.diagnostics)
    return SceneResult(tuple(scenes), tuple(diagnostics))


def _visible(context: Context) -> list[tuple[int, ast.Scene, ast.Import | None]]:
    """(file, scene, the import that brought it or None) for the main file's own
    scenes, then those of each file it imports directly, in import order."""
    program = context.program
    found: list[tuple[int, ast.Scene, ast.Import | None]] = [
        (0, scene, None) for scene in program.main.tree.scenes
    ]
    for statement, target in program.main.imports:
        if target >= 0:
            found += [(target, s, statement) for s in program.files[target].tree.scenes]
    return found


def _twice(scene: ast.Scene, first: ast.Scene, via: ast.Import | None) -> Diagnostic:
    name = scene.name.text
    related = (Related(first.name.span, "first defined here"),)
    if via is None:
        return Diagnostic(
            "E052", scene.name.span, f"scene '{name}' is defined twice", related=related
        )
    return Diagnostic(
        "E052",
        via.span,
        f"this import brings a second scene '{name}'",
        notes=(f"{via.path.value} defines '{name}' too; rename one of them",),
        related=(*related, Related(scene.name.span, "the imported one")),
    )


@dataclass
class _Value:
    """A value as written: its expression (dynamic(...) taken off) and field."""

    expr: ast.Expr
    dynamic: bool
    written: ast.Field


@dataclass
class _SceneResolver:
    context: Context
    file: int
    scene: ast.Scene
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def error(self, code: str, span: Span, message: str, **extra: object) -> None:
        self.diagnostics.append(Diagnostic(code, span, message, **extra))  # type: ignore[arg-type]

    def run(self) -> Scene:
        lights = [s for s in self.scene.statements if isinstance(s, ast.SceneLight)]
        settings = self._settings([s for s in self.scene.statements if isinstance(s, ast.Field)])
        numbers = {id(f): self._unwrap(f) for light in lights for f in light.fields}
        if _AMBIENT in settings:
            numbers[id(settings[_AMBIENT])] = self._unwrap(settings[_AMBIENT])
        values = self._fold([v for v in numbers.values() if v is not None])
        built = self._lights(lights, numbers, values)
        source = self.context.program.files[self.file].source.path
        return Scene(
            self.scene.name.text,
            built,
            self._ambient(settings.get(_AMBIENT), numbers, values),
            self._camera(settings.get("camera")),
            self._mesh(settings.get("mesh")),
            self._output(settings.get("output")),
            self.scene.span,
            os.path.dirname(source) if source else None,
        )

    # ---- values ----

    def _unwrap(self, written: ast.Field) -> _Value | None:
        """The value's expression, and whether `dynamic(...)` was around it."""
        value, dynamic = written.value, False
        if isinstance(value, ast.Call) and _is_dynamic(value):
            if len(value.args) != 1 or value.args[0].name is not None:
                self.error(
                    "E057",
                    value.span,
                    "dynamic(...) takes one value: the uniform's starting value",
                    notes=("e.g. ambient = dynamic(0.2)",),
                )
                return None
            value, dynamic = value.args[0].value, True
        inner = next((e for e in ast.walk_exprs(value) if _is_dynamic(e)), None)
        if inner is not None:
            self.error(
                "E057",
                inner.span,
                "dynamic(...) is around the whole value, not inside it",
                notes=("e.g. intensity = dynamic(2 * 3): the uniform starts at 6",),
            )
            return None
        return _Value(value, dynamic, written)

    def _fold(self, values: list[_Value]) -> dict[int, tuple[float, ...]]:
        """Each value folded to its components (by id of its _Value); one that
        does not fold is reported (E054) and left out."""
        if not values:
            return {}
        bindings = tuple(
            ast.Binding(ast.Ident(f"#{i}", v.expr.span), v.expr, v.expr.span)
            for i, v in enumerate(values)
        )
        block = ast.Material(self.scene.name, bindings, self.scene.span)
        resolver = MaterialResolver(self.context, block, frozenset())
        resolver.file = self.file
        lowered = resolver.run()
        checked = check(lowered, CheckOptions(check_files=False, warn_unused=False))
        self.diagnostics += resolver.diagnostics + list(checked.diagnostics)
        nodes = checked.material.nodes
        folded = folded_values(nodes)
        out: dict[int, tuple[float, ...]] = {}
        for value, binding in zip(values, checked.material.bindings, strict=True):
            number = folded[binding.node]
            if number is not None:
                out[id(value)] = tuple(float(c) for c in number.reshape(-1))
            elif nodes[binding.node].op == ERROR:
                continue  # reported where it was made
            elif constant_values(nodes)[binding.node] is not None:  # (rare: swept again)
                self.error(
                    "E050",
                    value.expr.span,
                    f"'{value.written.name.text}' is beyond the 32-bit float range",
                )
            else:
                self._not_constant(value)
        return out

    def _not_constant(self, value: _Value) -> None:
        self.error(
            "E054",
            value.expr.span,
            f"'{value.written.name.text}' must be a constant: a scene is known when "
            "the shader is built",
            notes=(
                "write numbers, colours, vec3(...) and arithmetic; "
                "dynamic(value) makes a uniform that starts at value",
            ),
        )

    def _sized(
        self, value: _Value, values: dict[int, tuple[float, ...]], width: int, what: str
    ) -> tuple[float, ...] | None:
        """The value at `width` (a float widens to a vec3), or None (E049)."""
        number = values.get(id(value))
        if number is None or len(number) == width:
            return number
        if len(number) == 1:
            return number * width
        self.error(
            "E049",
            value.expr.span,
            f"{what} takes a {TYPE_NAMES[width]}; this is a {TYPE_NAMES[len(number)]}",
        )
        return None

    def _in_range(
        self, value: _Value, number: tuple[float, ...], low: float, high: float, what: str
    ) -> bool:
        if all(low <= c <= high and math.isfinite(c) for c in number):
            return True
        bounds = f"at least {low:g}" if high == float("inf") else f"in [{low:g}, {high:g}]"
        bounds = "finite and " + bounds if not all(map(math.isfinite, number)) else bounds
        shown = ", ".join(f"{c:g}" for c in number)
        self.error("E050", value.expr.span, f"{what} must be {bounds}; this is {shown}")
        return False

    # ---- lights ----

    def _lights(
        self,
        lights: list[ast.SceneLight],
        numbers: dict[int, _Value | None],
        values: dict[int, tuple[float, ...]],
    ) -> tuple[Light, ...]:
        out: list[Light] = []
        names: dict[str, ast.SceneLight] = {}
        for light in lights:
            first = names.setdefault(light.name.text, light)
            if first is not light:
                self.error(
                    "E052",
                    light.name.span,
                    f"light '{light.name.text}' is defined twice in scene '{self.scene.name.text}'",
                    related=(Related(first.name.span, "first defined here"),),
                )
                continue
            built = self._light(light, numbers, values)
            if built is not None:
                out.append(built)
        return tuple(out)

    def _light(
        self,
        light: ast.SceneLight,
        numbers: dict[int, _Value | None],
        values: dict[int, tuple[float, ...]],
    ) -> Light | None:
        dynamic = self._words(light)
        kind = LIGHT_KINDS.get(light.kind.text)
        if kind is None:
            self.error(
                "E046",
                light.kind.span,
                f"unknown light kind '{light.kind.text}'",
                notes=("light kinds: " + ", ".join(LIGHT_KINDS),),
                suggestion=did_you_mean(light.kind.text, LIGHT_KINDS),
            )
            return None
        written: dict[str, SceneValue] = {}
        for fld in self._fields(light, kind):
            value = numbers.get(id(fld))
            number = None if value is None else self._field_value(kind, fld, value, values)
            if value is not None and number is not None:
                written[fld.name.text] = SceneValue(number, value.dynamic or dynamic, fld.span)
        if dynamic:  # every field a uniform, the unwritten ones at their defaults
            for spec in kind.fields:
                written.setdefault(spec.name, SceneValue(spec.default, True, light.span))
        self._cone(light, kind, written)
        ordered = tuple((f.name, written[f.name]) for f in kind.fields if f.name in written)
        return Light(light.name.text, kind.name, ordered, light.span)

    def _words(self, light: ast.SceneLight) -> bool:
        """Whether the light is `dynamic light` (E053 unless `light` or that)."""
        words = tuple(word.text for word in light.words)
        if words in _LIGHT_WORDS:
            return words[0] == DYNAMIC
        wrong = next(
            (
                w
                for w, want in zip(light.words, _LIGHT_WORDS[len(words) - 1], strict=True)
                if w.text != want
            ),
            light.words[0],
        )
        want = LIGHT if wrong is light.words[-1] else DYNAMIC
        self.error(
            "E053",
            wrong.span,
            f"expected '{want}' here: a scene holds settings (name = value) and lights",
            notes=("write: light NAME: KIND { ... } or dynamic light NAME: KIND { ... }",),
            suggestion=want if did_you_mean(wrong.text, (want,)) else None,
        )
        return words[0] == DYNAMIC

    def _fields(self, light: ast.SceneLight, kind: LightKind) -> list[ast.Field]:
        """The fields a light kind has, each once (E047, E052 for the others)."""
        kept: dict[str, ast.Field] = {}
        for fld in light.fields:
            name = fld.name.text
            if kind.field(name) is None:
                names = [f.name for f in kind.fields]
                self.error(
                    "E047",
                    fld.name.span,
                    f"a {kind.name} light has no field '{name}'",
                    notes=(f"its fields: {', '.join(names)}",),
                    suggestion=did_you_mean(name, names),
                )
            elif name in kept:
                self.error(
                    "E052",
                    fld.name.span,
                    f"'{name}' is set twice in light '{light.name.text}'",
                    related=(Related(kept[name].name.span, "first set here"),),
                )
            else:
                kept[name] = fld
        return list(kept.values())

    def _field_value(
        self,
        kind: LightKind,
        fld: ast.Field,
        value: _Value,
        values: dict[int, tuple[float, ...]],
    ) -> tuple[float, ...] | None:
        spec = kind.field(fld.name.text)
        assert spec is not None
        what = f"'{spec.name}' of a {kind.name} light"
        number = self._sized(value, values, spec.width, what)
        if number is None or not self._in_range(value, number, spec.low, spec.high, what):
            return None
        return number

    def _cone(self, light: ast.SceneLight, kind: LightKind, written: dict[str, SceneValue]) -> None:
        """E051: a spot whose cone (outer) is narrower than its inner cone."""
        if kind.field("cone") is None or kind.field("inner") is None:
            return
        spec_cone, spec_inner = kind.field("cone"), kind.field("inner")
        assert spec_cone is not None and spec_inner is not None
        cone = written.get("cone", SceneValue(spec_cone.default)).value[0]
        inner = written.get("inner", SceneValue(spec_inner.default)).value[0]
        if cone >= inner:
            return
        where = written["inner"].span if "inner" in written else light.name.span
        self.error(
            "E051",
            where,
            f"spot '{light.name.text}': its inner cone ({inner:g} degrees) is wider than "
            f"its cone ({cone:g} degrees)",
            notes=("the light is full inside inner and fades to 0 at cone: inner <= cone",),
        )

    # ---- settings ----

    def _settings(self, settings: list[ast.Field]) -> dict[str, ast.Field]:
        """Each known setting once (E048 unknown, E052 twice, E057 a dynamic one
        that cannot be a uniform)."""
        kept: dict[str, ast.Field] = {}
        for setting in settings:
            name = setting.name.text
            if name not in SETTINGS:
                self.error(
                    "E048",
                    setting.name.span,
                    f"unknown scene setting '{name}'",
                    notes=(f"settings: {', '.join(SETTINGS)}; lights: light NAME: KIND {{ ... }}",),
                    suggestion=did_you_mean(name, SETTINGS),
                )
            elif name in kept:
                self.error(
                    "E052",
                    setting.name.span,
                    f"'{name}' is set twice in scene '{self.scene.name.text}'",
                    related=(Related(kept[name].name.span, "first set here"),),
                )
            elif name != _AMBIENT and _is_dynamic(setting.value):
                self.error(
                    "E057",
                    setting.value.span,
                    f"{name} cannot be dynamic: it decides the shader's code, not a uniform",
                    notes=("only the ambient and the lights' fields can be dynamic",),
                )
            else:
                kept[name] = setting
        return kept

    def _ambient(
        self,
        setting: ast.Field | None,
        numbers: dict[int, _Value | None],
        values: dict[int, tuple[float, ...]],
    ) -> SceneValue:
        value = None if setting is None else numbers.get(id(setting))
        if setting is None or value is None:
            return _DEFAULTS.ambient
        number = self._sized(value, values, 3, "ambient")
        if number is None or not self._in_range(value, number, 0.0, float("inf"), "ambient"):
            return _DEFAULTS.ambient
        return SceneValue(number, value.dynamic, setting.span)

    def _camera(self, setting: ast.Field | None) -> str:
        found = None if setting is None else self._word(setting, CAMERAS, "camera")
        return found or _DEFAULTS.camera

    def _word(self, setting: ast.Field, table: dict[str, str], what: str) -> str | None:
        """A setting that is one name of `table` (E055 otherwise)."""
        value = setting.value
        text = value.ident.text if isinstance(value, ast.Name) else None
        if text in table:
            return text
        self.error(
            "E055",
            value.span,
            f"unknown {what} '{text}'" if text else f"{setting.name.text} is one of its names",
            notes=(f"{what}: {', '.join(table)}",),
            suggestion=did_you_mean(text, table) if text else None,
        )
        return None

    def _mesh(self, setting: ast.Field | None) -> Mesh:
        if setting is None:
            return Mesh()
        value = setting.value
        if isinstance(value, ast.String):
            # A mesh file: what it holds is read by the preview's mesh files
            # (matc.preview.mesh_files) where it exists; until then the default.
            return Mesh(DEFAULT_MESH, value.value, setting.span)
        if not isinstance(value, ast.Call) or value.callee.text != MESH_CALL or value.operator:
            self.error(
                "E055",
                value.span,
                f'mesh is {MESH_CALL}(NAME, ...) or a mesh file "PATH"',
                notes=("attributes: " + ", ".join(MESH_ATTRIBUTES),),
            )
            return Mesh()
        names = [self._attribute(arg) for arg in value.args]
        return Mesh(frozenset(n for n in names if n is not None), None, setting.span)

    def _attribute(self, arg: ast.Argument) -> str | None:
        value = arg.value
        text = value.ident.text if isinstance(value, ast.Name) else None
        if text in MESH_ATTRIBUTES and arg.name is None:
            return text
        self.error(
            "E055",
            value.span,
            f"unknown mesh attribute '{text}'" if text else "a mesh attribute is a name",
            notes=("attributes: " + ", ".join(MESH_ATTRIBUTES),),
            suggestion=did_you_mean(text, MESH_ATTRIBUTES) if text else None,
        )
        return None

    def _output(self, setting: ast.Field | None) -> SceneOutput:
        if setting is None:
            return SceneOutput()
        value = setting.value
        mode_expr: ast.Expr = value
        options: tuple[ast.Argument, ...] = ()
        if isinstance(value, ast.Call) and not value.operator:
            mode_expr, options = ast.Name(value.callee, value.callee.span), value.args
        mode = self._word(ast.Field(setting.name, mode_expr, setting.span), OUTPUT_MODES, "output")
        alpha = True
        for option in options:
            word = option.value.ident.text if isinstance(option.value, ast.Name) else None
            if word in OUTPUT_OPTIONS and option.name is None:
                alpha = False
                continue
            self.error(
                "E055",
                option.value.span,
                f"unknown output option '{word}'" if word else "an output option is a name",
                notes=("options: " + ", ".join(OUTPUT_OPTIONS),),
                suggestion=did_you_mean(word, OUTPUT_OPTIONS) if word else None,
            )
        return SceneOutput(mode == "hdr", alpha, setting.span)


def _is_dynamic(expr: ast.Expr) -> bool:
    return isinstance(expr, ast.Call) and expr.callee.text == DYNAMIC and not expr.operator
