"""One Shader Model 5 HLSL file per material, with the vertex entry point
`vs_main` and the fragment entry point `fs_main`, written from the same plan as
the GLSL and WGSL (matc.backends.plan: which nodes are named, in which order,
with the .mat line comments) and the same interface plan, with HLSL's own
names, literals, helpers and lighting.

The file's layout: the cbuffer (the engine's matrices, the light, the
material's params, each at the `packoffset` of the shared std140 layout,
matc.backends.layout), the textures (Texture2D at register tN) and their
samplers (SamplerState at sN), the vertex inputs and the varyings, constants,
guarded-math helpers, the lighting functions, vs_main and fs_main. In fs_main,
one local per named or shared node, named after the user's binding, with a
comment pointing at the .mat line; single-use anonymous nodes are inlined.
The HLSL is kept to plain functions, the cbuffer, Texture2D/SamplerState and
explicit casts: glslang's HLSL front end, which the tests compile it with,
accepts much that FXC and DXC would not.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from matc import ir
from matc.backends import textures
from matc.backends.expressions import PREC_ATOM, parenthesise
from matc.backends.function_scopes import OutParameters
from matc.backends.hlsl.helpers import RUNTIME, signature
from matc.backends.hlsl.implementations import IMPLEMENTATIONS, TEXTURE_CALLS
from matc.backends.hlsl.lighting import lighting_functions, lighting_helpers
from matc.backends.hlsl.literals import hlsl_constant, hlsl_float, hlsl_type, promote_hlsl
from matc.backends.hlsl.names import HLSL_PREFIXES, HLSL_RESERVED
from matc.backends.hlsl.scene import SPELLING as LIGHT_SPELLING
from matc.backends.hlsl.scene import environment_spelling
from matc.backends.layout import Layout, plan_layout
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
    atom,
    member_note,
    stage_structs,
)
from matc.ir.nodes import BY_NAME, operand_width, port_width
from matc.syntax.source import Source, SourceMap, source_map

if TYPE_CHECKING:
    from matc.specialise import ScenePlan

__all__ = ["FRAGMENT_ENTRY", "VERTEX_ENTRY", "HlslOptions", "HlslShader", "generate"]

VERTEX_PROFILE = "vs_5_0"
FRAGMENT_PROFILE = "ps_5_0"
UNIFORM_REGISTER = "b0"

HLSL_TYPES = {
    "float": "float",
    "vec2": "float2",
    "vec3": "float3",
    "vec4": "float4",
    "mat3": "float3x3",
    "mat4": "float4x4",
}


def _promote(value: Value, have: int, want: int) -> str:
    return promote_hlsl(atom(value) if have != want else value.text, have, want)


SPELLING = Spelling(
    title="HLSL (Shader Model 5)",
    language="HLSL",
    textures="Textures: each a Texture2D and its SamplerState",
    type_of=hlsl_type,
    literal=hlsl_float,
    constant=hlsl_constant,
    signature=signature,
    local=lambda name, t, value: f"{t} {name} = {value};",
    named_constant=lambda name, t, value: f"static const {t} {name} = {value};",
    uniforms="",
    struct_end="};",
    float_of_bool="(float)({})",
    up=hlsl_constant((0.0, 0.0, 1.0)),
    promote=_promote,
    vertex_head=(
        "// Matrices are column-major in the cbuffer (as GLSL's and WGSL's): mul(M, v) is M v.",
        f"Varyings {VERTEX_ENTRY}(VertexInput attributes) {{",
    ),
    fragment_head=(f"float4 {FRAGMENT_ENTRY}(Varyings varyings) : SV_Target0 {{",),
    vertex={
        Step.START: (
            "Varyings varyings = (Varyings)0;",
            "float4 position = float4(attributes.VertexPosition, 1.0);",
        ),
        Step.NORMAL: ("float3 normal = normalize(mul(NormalMatrix, attributes.VertexNormal));",),
        Step.TO_EYE: ("float3 to_eye = -mul(ModelViewMatrix, position).xyz;",),
        Step.TANGENT_FRAME: (
            "float3 tangent = normalize(mul(NormalMatrix, attributes.VertexTangent.xyz));",
            "float3 bitangent = cross(normal, tangent) * attributes.VertexTangent.w;",
            "// Rows of the eye-to-tangent matrix are the tangent frame's axes (HLSL's",
            "// constructor takes rows).",
            "float3x3 to_tangent = float3x3(tangent, bitangent, normal);",
        ),
        Step.LIGHT_TANGENT: ("varyings.LightDirStaticTan = mul(to_tangent, LightDirStatic);",),
        Step.VIEW_TANGENT: ("varyings.ViewDirTan = mul(to_tangent, to_eye);",),
        Step.POSITION: ("varyings.position = mul(MVP, position);",),
        Step.SCENE_TANGENT: (
            "float3 tangent = normalize(mul(NormalMatrix, attributes.VertexTangent.xyz));",
            "varyings.Tangent = float4(tangent, attributes.VertexTangent.w);",
        ),
        Step.EYE_POSITION: ("varyings.EyePosition = mul(ModelViewMatrix, position).xyz;",),
    },
    to_tangent=lambda varying, vector: f"varyings.{varying} = mul(to_tangent, {vector});",
    lighting_helpers=lighting_helpers,
    lighting_functions=lighting_functions,
    light=LIGHT_SPELLING,
    environment=environment_spelling,
)


@dataclass(frozen=True)
class HlslShader:
    text: str
    interface: Interface  # with the shader's (HLSL-safe) names
    layout: Layout  # the cbuffer's members and the texture bindings


@dataclass(frozen=True)
class HlslOptions:
    # Write an unlit material's colour as it is (all four components, no clamp):
    # node previews and tests of node values read the raw numbers.
    raw_output: bool = False
    # Write a custom node used more than once as one function (off: every call inline).
    functions: bool = True
    scene: ScenePlan | None = None  # the written scene it is specialised to; None: the seed's


def packoffset(offset: int) -> str:
    """The cbuffer register and component of a byte offset: 20 -> c1.y."""
    register, component = divmod(offset, 16)
    return f"c{register}" if component == 0 else f"c{register}.{'xyzw'[component // 4]}"


def plan_hlsl_interface(
    material: ir.TypedMaterial, source: Source, scene: ScenePlan | None = None
) -> tuple[Interface, tuple[tuple[str, str], ...]]:
    """The shared interface plan with HLSL's names (params, then each texture and
    its sampler), and each sampler's (texture, sampler) names."""
    namer = Namer(reserved=HLSL_RESERVED, reserved_prefixes=HLSL_PREFIXES)
    return rename_interface(material, source, namer, scene)


def generate(
    material: ir.TypedMaterial,
    source: Source | SourceMap,
    version: str = "",
    options: HlslOptions = HlslOptions(),
) -> HlslShader:
    """The shader; `source` is the main file, or the program's files (the
    line comments of an imported node's lines name its own file)."""
    sources = source_map(source)
    interface, pairs = plan_hlsl_interface(material, sources.main, options.scene)
    layout = plan_layout(interface, pairs, hlsl_constant)
    writer = _Writer(
        material.ir, sources, interface, layout, version, options.raw_output, options.functions
    )
    text = writer.write()
    return HlslShader(text, interface, layout)


class _Writer(OutParameters[Value], StageWriter):
    spelling = SPELLING
    writes_functions = True  # several outputs: out parameters (OutParameters)

    def _type(self, width: int) -> str:
        return hlsl_type(width)

    # ---- declarations ----

    def _uniform_lines(self) -> list[str]:
        lines = [
            "",
            f"// ---- Uniforms: register {UNIFORM_REGISTER}, {self.layout.size} bytes, each member"
            " at its std140 offset ----",
            "// No initialisers: the host sets each default (the manifest lists them).",
            f"cbuffer Uniforms : register({UNIFORM_REGISTER}) {{",
        ]
        for member in self.layout.members:
            note = member_note(member)
            lines.append(
                f"    {HLSL_TYPES[member.glsl_type]} {member.name}"
                f" : packoffset({packoffset(member.offset)});  // {note}"
            )
        lines.append("};")
        return lines

    def _texture_lines(self) -> list[str]:
        lines = []
        for t in self.layout.textures:
            where = f"unit {t.unit}: {comment_text(t.path)}"
            lines += [
                f"Texture2D {t.texture} : register(t{t.texture_binding});  // {where}",
                f"SamplerState {t.sampler} : register(s{t.sampler_binding});",
            ]
        names, cube = self.interface.environment, self.layout.environment
        if names is not None and cube is not None:
            lines += [
                f"TextureCube {names.specular} : register(t{cube[0]});  // {ENVIRONMENT_NOTE}",
                f"SamplerState {names.sampler} : register(s{cube[1]});",
            ]
        return lines

    def _stage_structs(self) -> list[str]:
        attributes = [
            f"    {HLSL_TYPES[t]} {n} : TEXCOORD{i};  // location {i}"
            for i, (n, t) in enumerate(self.interface.attributes)
        ]
        notes = self.interface.varying_notes
        varyings = ["    float4 position : SV_Position;"] + [
            f"    {HLSL_TYPES[t]} {n} : TEXCOORD{i};  // location {i}: {notes[n]}"
            for i, (n, t) in enumerate(self.interface.varyings)
        ]
        return stage_structs(self.spelling, attributes, varyings)

    # ---- expressions ----

    def _vector(self, node: ir.Node) -> Value:
        args = [self.values[a] for a in node.args]
        if len(args) == 1 and self.m.nodes[node.args[0]].width == node.width:
            return args[0]  # vec3(v) of a vec3: v itself
        if len(args) == 1:
            # one float for every component: a cast (SM5 refuses float3(x))
            return Value(promote_hlsl(atom(args[0]), 1, node.width), PREC_ATOM, args[0].constant)
        text = f"{hlsl_type(node.width)}({', '.join(a.text for a in args)})"
        return Value(text, PREC_ATOM, all(a.constant for a in args))

    def _operation(self, node: ir.Node) -> Value:
        definition = BY_NAME[node.op]
        implementation = IMPLEMENTATIONS[node.op]
        ports = definition.value_ports
        operand = operand_width(ports, [self.m.nodes[a].width for a in node.args])
        if implementation.scalar is not None and operand == 1:
            implementation = implementation.scalar
        # operands beside an operator; a template ending in a call (the cast of
        # sign) takes them as arguments, inside its parentheses
        infix = implementation.precedence < PREC_ATOM and not implementation.template.endswith(")")
        constant = bool(node.args) and all(self.values[a].constant for a in node.args)
        runtime = constant and implementation.helper is None  # else the compiler folds it
        args = []
        for position, (port, arg) in enumerate(zip(ports, node.args, strict=True)):
            value = self.values[arg]
            width = self.m.nodes[arg].width
            wanted = port_width(port, operand)
            if infix and (width == 1 or width == wanted):
                # HLSL's operators take a scalar beside a vector as it is.
                bare = value.text  # as a call's argument: no parentheses
                text = parenthesise(bare, value.precedence, implementation.precedence, position)
            elif width == wanted:
                text = bare = value.text
            else:
                text, width = promote_hlsl(atom(value), width, wanted), wanted
                bare = text
            if runtime and position == 0:
                self.helpers.use(RUNTIME, width)
                text = f"{RUNTIME.name}({bare})"
            args.append(text)
        helper = implementation.helper
        if helper is not None:
            self.helpers.use(helper, operand)  # at its parameters' width
        template, binding, level = implementation.template, None, ""
        if node.op == ir.TEXTURE:  # its sampler's binding, its lod: or bias: (T)
            unit = self.interface.sampler_of(node).unit
            binding = next(t for t in self.layout.textures if t.unit == unit)
            template = textures.template(template, TEXTURE_CALLS, node)
            level = textures.level(node, hlsl_float)
        text = template.format(
            *args,
            level=level,
            helper=helper.name if helper else "",
            type=hlsl_type(node.width),
            texture=binding.texture if binding else "",
            sampler=binding.sampler if binding else "",
        )
        return Value(text, implementation.precedence)
