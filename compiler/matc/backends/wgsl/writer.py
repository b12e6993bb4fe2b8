"""One WGSL module per material, with the vertex entry point `vs_main` and the
fragment entry point `fs_main`, written from the same plan as the GLSL
(matc.backends.plan: which nodes are named, in which order, with the .mat line
comments) and the same interface plan (matc.backends.shader_interface), with
WGSL's own names, literals, helpers and lighting.

The module's layout: the uniform struct (the engine's matrices, the light, the
material's params: matc.backends.wgsl.layout), the textures and their
samplers, the vertex inputs and the varyings, constants, guarded-math helpers,
the lighting functions, vs_main and fs_main. In fs_main, one `let` per named or
shared node, named after the user's binding, with a comment pointing at the
.mat line; single-use anonymous nodes are inlined.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from matc import ir
from matc.backends import textures
from matc.backends.expressions import parenthesise
from matc.backends.function_scopes import Declared
from matc.backends.functions import Function
from matc.backends.helpers import Helper
from matc.backends.names import Namer, comment_text
from matc.backends.renaming import rename_interface
from matc.backends.shader_interface import Interface
from matc.backends.stages import (
    ENVIRONMENT_NOTE,
    FRAGMENT_ENTRY,
    VERTEX_ENTRY,
    Spelling,
    StageWriter,
    Step,
    Value,
    member_note,
    stage_structs,
)
from matc.backends.wgsl.helpers import RUNTIME, signature
from matc.backends.wgsl.implementations import IMPLEMENTATIONS, PREC_ATOM, TEXTURE_CALLS
from matc.backends.wgsl.layout import (
    UNIFORM_BINDING,
    UNIFORM_GROUP,
    WGSL_TYPES,
    Layout,
    plan_layout,
)
from matc.backends.wgsl.lighting import lighting_functions, lighting_helpers
from matc.backends.wgsl.literals import promote_wgsl, wgsl_constant, wgsl_float, wgsl_type
from matc.backends.wgsl.names import WGSL_PREFIXES, WGSL_RESERVED
from matc.backends.wgsl.scene import SPELLING as LIGHT_SPELLING
from matc.backends.wgsl.scene import environment_spelling
from matc.ir.nodes import BY_NAME, operand_width, port_width
from matc.syntax.source import Source, SourceMap, source_map

if TYPE_CHECKING:
    from matc.specialise import ScenePlan

__all__ = ["FRAGMENT_ENTRY", "VERTEX_ENTRY", "WgslModule", "WgslOptions", "generate"]


def _promote(value: Value, have: int, want: int) -> str:
    return promote_wgsl(value.text, have, want)


SPELLING = Spelling(
    title="WGSL module",
    language="WGSL",
    textures="Textures: each a texture_2d<f32> and its sampler",
    type_of=wgsl_type,
    literal=wgsl_float,
    constant=wgsl_constant,
    signature=signature,
    local=lambda name, t, value: f"let {name}: {t} = {value};",
    named_constant=lambda name, t, value: f"const {name}: {t} = {value};",
    uniforms="uniforms.",
    struct_end="}",
    float_of_bool="f32({})",
    up=wgsl_constant((0.0, 0.0, 1.0)),
    promote=_promote,
    vertex_head=("@vertex", f"fn {VERTEX_ENTRY}(attributes: VertexInput) -> Varyings {{"),
    fragment_head=(
        "@fragment",
        f"fn {FRAGMENT_ENTRY}(varyings: Varyings) -> @location(0) vec4f {{",
    ),
    vertex={
        Step.START: (
            "var varyings: Varyings;",
            "let position = vec4f(attributes.VertexPosition, 1.0);",
        ),
        Step.NORMAL: ("let normal = normalize(uniforms.NormalMatrix * attributes.VertexNormal);",),
        Step.TO_EYE: ("let to_eye = -(uniforms.ModelViewMatrix * position).xyz;",),
        Step.TANGENT_FRAME: (
            "let tangent = normalize(uniforms.NormalMatrix * attributes.VertexTangent.xyz);",
            "let bitangent = cross(normal, tangent) * attributes.VertexTangent.w;",
            "// Rows of the eye-to-tangent matrix are the tangent frame's axes.",
            "let to_tangent = transpose(mat3x3f(tangent, bitangent, normal));",
        ),
        Step.LIGHT_TANGENT: ("varyings.LightDirStaticTan = to_tangent * uniforms.LightDirStatic;",),
        Step.VIEW_TANGENT: ("varyings.ViewDirTan = to_tangent * to_eye;",),
        Step.POSITION: ("varyings.position = uniforms.MVP * position;",),
        Step.SCENE_TANGENT: (
            "let tangent = normalize(uniforms.NormalMatrix * attributes.VertexTangent.xyz);",
            "varyings.Tangent = vec4f(tangent, attributes.VertexTangent.w);",
        ),
        Step.EYE_POSITION: ("varyings.EyePosition = (uniforms.ModelViewMatrix * position).xyz;",),
    },
    to_tangent=lambda varying, vector: f"varyings.{varying} = to_tangent * {vector};",
    lighting_helpers=lighting_helpers,
    lighting_functions=lighting_functions,
    light=LIGHT_SPELLING,
    environment=environment_spelling,
)


@dataclass(frozen=True)
class WgslModule:
    text: str
    interface: Interface  # with the module's (WGSL-safe) names
    layout: Layout  # the uniform struct's members and the texture bindings


@dataclass(frozen=True)
class WgslOptions:
    # Write an unlit material's colour as it is (all four components, no clamp):
    # node previews and tests of node values read the raw numbers.
    raw_output: bool = False
    # Write a custom node used more than once as one function (off: every call inline).
    functions: bool = True
    scene: ScenePlan | None = None  # the written scene it is specialised to; None: the seed's


def plan_wgsl_interface(
    material: ir.TypedMaterial, source: Source, scene: ScenePlan | None = None
) -> tuple[Interface, tuple[tuple[str, str], ...]]:
    """The shared interface plan, its names allocated again by WGSL's namer (in
    the same order: params, then each texture and its sampler), and each
    sampler's (texture, sampler) names."""
    namer = Namer(reserved=WGSL_RESERVED, reserved_prefixes=WGSL_PREFIXES)
    return rename_interface(material, source, namer, scene)


def generate(
    material: ir.TypedMaterial,
    source: Source | SourceMap,
    version: str = "",
    options: WgslOptions = WgslOptions(),
) -> WgslModule:
    """The module; `source` is the main file, or the program's files (the
    line comments of an imported node's lines name its own file)."""
    sources = source_map(source)
    interface, pairs = plan_wgsl_interface(material, sources.main, options.scene)
    layout = plan_layout(interface, pairs)
    writer = _Writer(
        material.ir, sources, interface, layout, version, options.raw_output, options.functions
    )
    text = writer.write()
    return WgslModule(text, interface, layout)


class _Writer(StageWriter):
    spelling = SPELLING
    writes_functions = True
    result_structs = True  # several outputs: a struct returned

    # ---- custom nodes' functions ----

    def _output_line(self, name: str, width: int, text: str) -> str:
        return self._local(name, width, text)  # gathered into the struct returned

    def _function(self, declared: Declared) -> list[str]:
        function = declared.function
        params = ", ".join(
            f"{p}: {wgsl_type(w)}"
            for p, w in zip(declared.parameters, function.widths, strict=True)
        )
        if not declared.results:
            result = wgsl_type(function.result_widths[0])
            tail = f"    return {declared.returned};{declared.returned_at}"
            return [f"fn {declared.name}({params}) -> {result} {{", *declared.body, tail, "}"]
        outputs = list(zip(declared.results, function.result_widths, strict=True))
        struct = declared.struct
        return [
            f"struct {struct} {{",
            *(f"    {name}: {wgsl_type(width)}," for name, width in outputs),
            "}",
            f"fn {declared.name}({params}) -> {struct} {{",
            *declared.body,
            f"    return {struct}({', '.join(declared.results)});",
            "}",
        ]

    def _several(
        self, name: str, args: list[str], function: Function, outputs: tuple[str, ...]
    ) -> tuple[list[str], list[Value]]:
        local = self.names.allocate(f"{function.node}_outputs")
        lines = [f"    let {local} = {name}({', '.join(args)});"]
        return lines, [Value(f"{local}.{output}", PREC_ATOM) for output in outputs]

    # ---- declarations ----

    def _uniform_lines(self) -> list[str]:
        lines = [
            "",
            f"// ---- Uniforms: group {UNIFORM_GROUP}, binding {UNIFORM_BINDING},"
            f" {self.layout.size} bytes ----",
            "// WGSL has no initialisers: the host sets each default (the manifest lists them).",
            "struct Uniforms {",
        ]
        for member in self.layout.members:
            note = member_note(member)
            lines.append(f"    {member.name}: {WGSL_TYPES[member.glsl_type]},  // {note}")
        lines += [
            "}",
            f"@group({UNIFORM_GROUP}) @binding({UNIFORM_BINDING}) var<uniform> uniforms: Uniforms;",
        ]
        return lines

    def _texture_lines(self) -> list[str]:
        lines = []
        for t in self.layout.textures:
            where = f"unit {t.unit}: {comment_text(t.path)}"
            lines += [
                f"@group({UNIFORM_GROUP}) @binding({t.texture_binding})"
                f" var {t.texture}: texture_2d<f32>;  // {where}",
                f"@group({UNIFORM_GROUP}) @binding({t.sampler_binding}) var {t.sampler}: sampler;",
            ]
        names, cube = self.interface.environment, self.layout.environment
        if names is not None and cube is not None:
            lines += [
                f"@group({UNIFORM_GROUP}) @binding({cube[0]})"
                f" var {names.specular}: texture_cube<f32>;  // {ENVIRONMENT_NOTE}",
                f"@group({UNIFORM_GROUP}) @binding({cube[1]}) var {names.sampler}: sampler;",
            ]
        return lines

    def _stage_structs(self) -> list[str]:
        attributes = [
            f"    @location({i}) {n}: {WGSL_TYPES[t]},"
            for i, (n, t) in enumerate(self.interface.attributes)
        ]
        notes = self.interface.varying_notes
        varyings = ["    @builtin(position) position: vec4f,"] + [
            f"    @location({i}) {n}: {WGSL_TYPES[t]},  // {notes[n]}"
            for i, (n, t) in enumerate(self.interface.varyings)
        ]
        return stage_structs(self.spelling, attributes, varyings)

    # ---- expressions ----

    def _vector(self, node: ir.Node) -> Value:
        args = [self.values[a] for a in node.args]
        text = f"{wgsl_type(node.width)}({', '.join(a.text for a in args)})"
        return Value(text, PREC_ATOM, all(a.constant for a in args))

    def _operation(self, node: ir.Node) -> Value:
        definition = BY_NAME[node.op]
        implementation = IMPLEMENTATIONS[node.op]
        ports = definition.value_ports
        operand = operand_width(ports, [self.m.nodes[a].width for a in node.args])
        if implementation.scalar is not None and operand == 1:
            implementation = implementation.scalar
        infix = implementation.precedence < PREC_ATOM
        constant = bool(node.args) and all(self.values[a].constant for a in node.args)
        runtime = constant and implementation.helper is None  # else naga folds it
        args = []
        for position, (port, arg) in enumerate(zip(ports, node.args, strict=True)):
            value = self.values[arg]
            width = self.m.nodes[arg].width
            wanted = port_width(port, operand)
            if infix and (width == 1 or width == wanted):
                # WGSL's operators take a scalar beside a vector as it is.
                bare = value.text  # as a call's argument: no parentheses
                text = parenthesise(bare, value.precedence, implementation.precedence, position)
            else:
                text, width = promote_wgsl(value.text, width, wanted), wanted
                bare = text
            if runtime and position == 0:
                self._use(RUNTIME, width)
                text = f"{RUNTIME.at(width)}({bare})"
            args.append(text)
        helper = implementation.helper
        name = ""
        if helper is not None:
            self._use(helper, operand)  # at its parameters' width
            name = helper.at(operand)
        template, binding, level = implementation.template, None, ""
        if node.op == ir.TEXTURE:  # its sampler's binding, its lod: or bias: (T)
            unit = self.interface.sampler_of(node).unit
            binding = next(t for t in self.layout.textures if t.unit == unit)
            template = textures.template(template, TEXTURE_CALLS, node)
            level = textures.level(node, wgsl_float)
        text = template.format(
            *args,
            level=level,
            helper=name,
            texture=binding.texture if binding else "",
            sampler=binding.sampler if binding else "",
        )
        return Value(text, implementation.precedence, False)

    def _use(self, helper: Helper, width: int) -> None:
        self.helpers.use(helper, width)
