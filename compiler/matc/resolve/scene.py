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

The environment (`[dynamic] environment: studio { ... }` or a file in quotes)
is the statement a light is, told apart by its words (`matc.syntax.tree`'s
SceneLight); its file is checked with stat only (`resolve.scene_files`), never
read here. `exposure = ...` and `output = ldr(TONEMAP, ENCODING, no_alpha)` are
settings.

Diagnostics: E046 (light kind), E047 (light field), E048 (setting), E049
(width), E050 (range), E051 (a spot's cone inside its inner), E052 (defined
twice), E053 (not `light`), E054 (not a constant), E055 (camera, output, mesh
attribute), E057 (dynamic misused); E067 (environment source), E068 (its file),
E069 (its field), E070 (a tone map or encoding with hdr), E071 (a second
environment, or output option of one kind), E072 (`environment = ...`).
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
    ENVIRONMENT_FIELDS,
    ENVIRONMENT_FILE_SUFFIXES,
    ENVIRONMENT_SOURCES,
    LIGHT_KINDS,
    MESH_ATTRIBUTES,
    MESH_CALL,
    OUTPUT_MODES,
    OUTPUT_OPTIONS,
    SETTINGS,
    Environment,
    Light,
    LightField,
    LightKind,
    Mesh,
    Scene,
    SceneOutput,
    SceneValue,
    environment_field,
)
from matc.ir.shading import ENCODINGS, TONEMAPS, OutputStage
from matc.ir.types import TYPE_NAMES
from matc.resolve.lowering import Context
from matc.resolve.material import MaterialResolver
from matc.resolve.scene_files import environment_file_problem
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span

DYNAMIC = "dynamic"  # dynamic(value): a uniform; `dynamic light`: every field one
LIGHT = "light"
ENVIRONMENT = "environment"  # `[dynamic] environment: SOURCE { ... }`
_LIGHT_WORDS = ((LIGHT,), (DYNAMIC, LIGHT))
_AMBIENT = "ambient"
_EXPOSURE = "exposure"
_DYNAMIC_SETTINGS = (_AMBIENT, _EXPOSURE)  # the settings that may be uniforms
# An output option's kind, by the table that names it (at most one of each).
_OPTION_KINDS: tuple[tuple[str, dict[str, str]], ...] = (
    ("tone map", TONEMAPS),
    ("encoding", ENCODINGS),
    ("option", OUTPUT_OPTIONS),
)
_DEFAULTS = Scene("")  # what a scene that sets nothing has (ir.scene's defaults)
# the numeric settings: their width and lowest value (E049, E050); none has a top
_NUMERIC_SETTINGS: dict[str, tuple[int, float]] = {
    _AMBIENT: (3, 0.0),
    _EXPOSURE: (1, -float("inf")),
}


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
        written = [s for s in self.scene.statements if isinstance(s, ast.SceneLight)]
        lights = [s for s in written if not is_environment(s)]
        environments = self._one_environment([s for s in written if is_environment(s)])
        settings = self._settings([s for s in self.scene.statements if isinstance(s, ast.Field)])
        numbers = {id(f): self._unwrap(f) for s in lights + environments for f in s.fields}
        for name in _DYNAMIC_SETTINGS:
            if name in settings:
                numbers[id(settings[name])] = self._unwrap(settings[name])
        values = self._fold([v for v in numbers.values() if v is not None])
        built = self._lights(lights, numbers, values)
        source = self.context.program.files[self.file].source.path
        folder = os.path.dirname(source) if source else None
        environment = None
        if environments:
            environment = self._environment(environments[0], numbers, values, folder)
        return Scene(
            self.scene.name.text,
            built,
            self._setting_value(_AMBIENT, settings.get(_AMBIENT), numbers, values),
            self._camera(settings.get("camera")),
            self._mesh(settings.get("mesh")),
            self._output(settings.get("output")),
            self.scene.span,
            folder,
            environment,
            self._setting_value(_EXPOSURE, settings.get(_EXPOSURE), numbers, values),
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
        # By name: the bindings come back in the resolver's order, not the list's.
        by_name = {binding.name: binding for binding in checked.material.bindings}
        for i, value in enumerate(values):
            binding = by_name.get(f"#{i}")
            if binding is None:  # (not lowered: what stopped it is reported)
                continue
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
        if isinstance(light.kind, ast.String):
            self.error(
                "E046",
                light.kind.span,
                "a light's kind is a name, not a file",
                notes=(
                    "light kinds: " + ", ".join(LIGHT_KINDS),
                    'an environment file is written environment: "FILE"',
                ),
            )
            return None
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
        if not words:  # `NAME: KIND`: `light` left out, or `environment` misspelt
            close = did_you_mean(light.name.text, (ENVIRONMENT,))
            self.error(
                "E053",
                light.name.span,
                f"expected 'light' before '{light.name.text}': a scene holds settings "
                "(name = value), lights and its environment",
                notes=("write: light NAME: KIND { ... }, or environment: SOURCE { ... }",),
                suggestion=close or f"light {light.name.text}",
            )
            return False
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
        return self._known_fields(
            light, kind.fields, "E047", f"a {kind.name} light", f"light '{light.name.text}'"
        )

    def _known_fields(
        self,
        statement: ast.SceneLight,
        specs: tuple[LightField, ...],
        code: str,
        owner: str,
        where: str,
    ) -> list[ast.Field]:
        """The fields of `specs` written, each once (`code` for one it lacks, E052
        for one set twice)."""
        names = [f.name for f in specs]
        kept: dict[str, ast.Field] = {}
        for fld in statement.fields:
            name = fld.name.text
            if name not in names:
                self.error(
                    code,
                    fld.name.span,
                    f"{owner} has no field '{name}'",
                    notes=(f"its fields: {', '.join(names)}",),
                    suggestion=did_you_mean(name, names),
                )
            elif name in kept:
                self.error(
                    "E052",
                    fld.name.span,
                    f"'{name}' is set twice in {where}",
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
        return self._spec_value(spec, value, values, f"'{spec.name}' of a {kind.name} light")

    def _spec_value(
        self,
        spec: LightField,
        value: _Value,
        values: dict[int, tuple[float, ...]],
        what: str,
    ) -> tuple[float, ...] | None:
        """A field's value at its width and in its range (E049, E050), or None."""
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
            if name == ENVIRONMENT:
                self.error(
                    "E072",
                    setting.span,
                    "the environment is a statement of its own, not a setting",
                    notes=(
                        'write: environment: studio { intensity = 1 }, or environment: "sky.hdr"',
                    ),
                    suggestion=_environment_spelling(setting.value),
                )
            elif name not in SETTINGS:
                self.error(
                    "E048",
                    setting.name.span,
                    f"unknown scene setting '{name}'",
                    notes=(
                        f"settings: {', '.join(SETTINGS)}; lights: light NAME: KIND {{ ... }}; "
                        "the environment: environment: SOURCE { ... }",
                    ),
                    suggestion=did_you_mean(name, SETTINGS),
                )
            elif name in kept:
                self.error(
                    "E052",
                    setting.name.span,
                    f"'{name}' is set twice in scene '{self.scene.name.text}'",
                    related=(Related(kept[name].name.span, "first set here"),),
                )
            elif name not in _DYNAMIC_SETTINGS and _is_dynamic(setting.value):
                self.error(
                    "E057",
                    setting.value.span,
                    f"{name} cannot be dynamic: it decides the shader's code, not a uniform",
                    notes=(
                        "only the ambient, the exposure and the lights' and environment's "
                        "fields can be dynamic",
                    ),
                )
            else:
                kept[name] = setting
        return kept

    def _setting_value(
        self,
        name: str,
        setting: ast.Field | None,
        numbers: dict[int, _Value | None],
        values: dict[int, tuple[float, ...]],
    ) -> SceneValue:
        """A numeric setting (`ambient`: a linear RGB >= 0, a float grey;
        `exposure`: stops, one finite float; either may be dynamic(...)), its
        default where it is not written or wrong (E049 width, E050 range)."""
        width, low = _NUMERIC_SETTINGS[name]
        default: SceneValue = getattr(_DEFAULTS, name)
        value = None if setting is None else numbers.get(id(setting))
        if setting is None or value is None:
            return default
        number = self._sized(value, values, width, name)
        if number is None or not self._in_range(value, number, low, float("inf"), name):
            return default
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
        """`output = ldr(aces, srgb, no_alpha)`: the mode, then at most one tone
        map, one encoding and no_alpha, in any order (E055 unknown, E071 a
        second of one kind, E070 a tone map or encoding with hdr)."""
        if setting is None:
            return SceneOutput()
        value = setting.value
        mode_expr: ast.Expr = value
        options: tuple[ast.Argument, ...] = ()
        if isinstance(value, ast.Call) and not value.operator:
            mode_expr, options = ast.Name(value.callee, value.callee.span), value.args
        mode = self._word(ast.Field(setting.name, mode_expr, setting.span), OUTPUT_MODES, "output")
        chosen: dict[str, ast.Ident] = {}
        for option in options:
            word = option.value.ident if isinstance(option.value, ast.Name) else None
            kind = _option_kind(word.text) if word is not None and option.name is None else None
            if word is None or kind is None:
                self._unknown_option(option, word)
            elif kind in chosen:
                first = chosen[kind]
                self.error(
                    "E071",
                    word.span,
                    f"a second {kind} in the output: '{word.text}' after '{first.text}'",
                    notes=("the output takes at most one tone map, one encoding and no_alpha",),
                    related=(Related(first.span, "first written here"),),
                )
            elif mode == "hdr" and kind != "option":
                self.error(
                    "E070",
                    word.span,
                    f"hdr output writes the colour as computed: it takes no {kind} ('{word.text}')",
                    notes=(
                        f"write output = ldr({word.text}) to map the colour into [0, 1], "
                        "or leave the host to do it",
                    ),
                )
            else:
                chosen[kind] = word
        texts = {kind: word.text for kind, word in chosen.items()}
        stage = OutputStage(texts.get("tone map"), texts.get("encoding"))
        return SceneOutput(mode == "hdr", "option" not in chosen, setting.span, stage)

    def _unknown_option(self, option: ast.Argument, word: ast.Ident | None) -> None:
        known = [name for _, table in _OPTION_KINDS for name in table]
        self.error(
            "E055",
            option.value.span,
            f"unknown output option '{word.text}'" if word else "an output option is a name",
            notes=(
                "tone maps: " + ", ".join(TONEMAPS),
                "encodings: " + ", ".join(ENCODINGS),
                "options: " + ", ".join(OUTPUT_OPTIONS),
            ),
            suggestion=did_you_mean(word.text, known) if word else None,
        )

    # ---- the environment ----

    def _one_environment(self, written: list[ast.SceneLight]) -> list[ast.SceneLight]:
        """The first environment statement; each later one is E071."""
        for later in written[1:]:
            self.error(
                "E071",
                later.name.span,
                f"a second environment in scene '{self.scene.name.text}'",
                notes=("a scene has one environment",),
                related=(Related(written[0].name.span, "the first one"),),
            )
        return written[:1]

    def _environment(
        self,
        statement: ast.SceneLight,
        numbers: dict[int, _Value | None],
        values: dict[int, tuple[float, ...]],
        folder: str | None,
    ) -> Environment | None:
        """`[dynamic] environment: SOURCE { field = value, ... }` (E067 an unknown
        source, E068 a file that may not be read, E069 an unknown field)."""
        dynamic = bool(statement.words)  # `dynamic` (is_environment checked the words)
        source = self._source(statement.kind, folder)
        written: dict[str, SceneValue] = {}
        fields = self._known_fields(
            statement, ENVIRONMENT_FIELDS, "E069", "the environment", "the environment"
        )
        for fld in fields:
            value = numbers.get(id(fld))
            spec = environment_field(fld.name.text)
            assert spec is not None
            what = f"the environment's '{spec.name}'"
            number = None if value is None else self._spec_value(spec, value, values, what)
            if value is not None and number is not None:
                written[spec.name] = SceneValue(number, value.dynamic or dynamic, fld.span)
        if dynamic:  # every field a uniform, the unwritten ones at their defaults
            for spec in ENVIRONMENT_FIELDS:
                written.setdefault(spec.name, SceneValue(spec.default, True, statement.span))
        if source is None:
            return None
        ordered = tuple((f.name, written[f.name]) for f in ENVIRONMENT_FIELDS if f.name in written)
        return Environment(source, ordered, statement.span)

    def _source(self, kind: ast.Ident | ast.String, folder: str | None) -> str | None:
        """The environment's source: a built-in's name, or a file that may be read."""
        if isinstance(kind, ast.Ident):
            if kind.text in ENVIRONMENT_SOURCES:
                return kind.text
            self.error(
                "E067",
                kind.span,
                f"unknown environment '{kind.text}'",
                notes=(
                    "environments: "
                    + ", ".join(ENVIRONMENT_SOURCES)
                    + ', or a file "PATH" ('
                    + ", ".join(ENVIRONMENT_FILE_SUFFIXES)
                    + ")",
                ),
                suggestion=did_you_mean(kind.text, ENVIRONMENT_SOURCES),
            )
            return None
        main = self.context.program.main.source.path
        project = (folder or ".", os.path.dirname(main) or ".")
        problem = environment_file_problem(kind.value, folder, project, ENVIRONMENT_FILE_SUFFIXES)
        if problem is None:
            return kind.value
        self.error(
            "E068",
            kind.span,
            problem.message,
            notes=(problem.note,),
            suggestion=None if problem.suggestion is None else f'"{problem.suggestion}"',
        )
        return None


def is_environment(statement: ast.SceneLight) -> bool:
    """Whether the statement is the environment (`environment: ...` or `dynamic
    environment: ...`), not a light: a light's words end in `light`."""
    words = tuple(word.text for word in statement.words)
    return statement.name.text == ENVIRONMENT and words in ((), (DYNAMIC,))


def _option_kind(word: str) -> str | None:
    return next((kind for kind, table in _OPTION_KINDS if word in table), None)


def _environment_spelling(value: ast.Expr) -> str | None:
    """`environment = studio` as the statement it should be, where it is a name or file."""
    if isinstance(value, ast.Name):
        return f"environment: {value.ident.text}"
    if isinstance(value, ast.String):
        return f'environment: "{value.value}"'
    return None


def _is_dynamic(expr: ast.Expr) -> bool:
    return isinstance(expr, ast.Call) and expr.callee.text == DYNAMIC and not expr.operator
