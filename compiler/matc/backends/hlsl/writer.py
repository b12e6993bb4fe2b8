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

from matc import ir
from matc.backends.expressions import PREC_ATOM, PREC_UNARY, parenthesise
from matc.backends.helpers import HelperUses
from matc.backends.hlsl.helpers import RUNTIME, signature
from matc.backends.hlsl.implementations import IMPLEMENTATIONS
from matc.backends.hlsl.lighting import lighting_functions, lighting_helpers
from matc.backends.hlsl.literals import hlsl_constant, hlsl_float, hlsl_type, promote_hlsl
from matc.backends.hlsl.names import HLSL_PREFIXES, HLSL_RESERVED
from matc.backends.layout import Layout, plan_layout
from matc.backends.names import Namer, comment_text
from matc.backends.plan import How, line_comment, origin, placements
from matc.backends.renaming import rename_interface
from matc.backends.shader_interface import Interface
from matc.ir.nodes import BY_NAME, operand_width, port_width
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import parse_swizzle
from matc.syntax.source import Source

VERTEX_ENTRY = "vs_main"
FRAGMENT_ENTRY = "fs_main"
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


def packoffset(offset: int) -> str:
    """The cbuffer register and component of a byte offset: 20 -> c1.y."""
    register, component = divmod(offset, 16)
    return f"c{register}" if component == 0 else f"c{register}.{'xyzw'[component // 4]}"


def plan_hlsl_interface(
    material: ir.TypedMaterial, source: Source
) -> tuple[Interface, tuple[tuple[str, str], ...]]:
    """The shared interface plan with HLSL's names (params, then each texture and
    its sampler), and each sampler's (texture, sampler) names."""
    namer = Namer(reserved=HLSL_RESERVED, reserved_prefixes=HLSL_PREFIXES)
    return rename_interface(material, source, namer)


def generate(
    material: ir.TypedMaterial,
    source: Source,
    version: str = "",
    options: HlslOptions = HlslOptions(),
) -> HlslShader:
    interface, pairs = plan_hlsl_interface(material, source)
    layout = plan_layout(interface, pairs, hlsl_constant)
    text = _Writer(material.ir, source, interface, layout, version, options).write()
    return HlslShader(text, interface, layout)


@dataclass
class _Value:
    text: str
    precedence: int
    constant: bool = False  # literals only: the compiler would fold an operation on them


class _Writer:
    def __init__(
        self,
        material: ir.Material,
        source: Source,
        interface: Interface,
        layout: Layout,
        version: str,
        options: HlslOptions,
    ) -> None:
        self.m = material
        self.source = source
        self.interface = interface
        self.layout = layout
        self.version = version
        self.options = options
        self.names = interface.namer
        self.plan = placements(material, source)
        self.values: list[_Value] = []
        self.helpers = HelperUses()
        self.constants: list[str] = []
        self.body: list[str] = []

    def write(self) -> str:
        for index, node in enumerate(self.m.nodes):
            self.values.append(self._node(index, node))
        for helper, width in lighting_helpers(self.m, self.interface):
            self.helpers.use(helper, width)
        main = self._main_node()
        tool = f"matc {self.version}".strip()
        out = [
            f"// HLSL (Shader Model 5) of material {self.m.name} (vertex stage {VERTEX_ENTRY},"
            f" fragment stage {FRAGMENT_ENTRY}), generated by {tool} from {origin(self.source)}.",
            "// Edit the .mat file, not this one.",
            f"// Shading: {self.m.shading}{self._space()}; blend: {self._blend()}.",
        ]
        out += self._uniform_lines()
        out += _section("Textures: each a Texture2D and its SamplerState", self._texture_lines())
        out += self._stage_structs()
        out += _section("Constants", self.constants)
        out += self._helper_lines()
        out += lighting_functions(self.m, self.interface)
        out += self._vertex_stage()
        out += [
            "",
            f"float4 {FRAGMENT_ENTRY}(Varyings varyings) : SV_Target0 {{",
            *self.body,
            *main,
            "}",
        ]
        return "\n".join(out) + "\n"

    def _space(self) -> str:
        if self.m.shading == "unlit":
            return ""
        return " in tangent space" if self.interface.normal_map else " in eye space"

    def _blend(self) -> str:
        if self.m.blend == "masked":
            return f"masked({hlsl_float(float(self.m.cutoff or 0.0))})"
        return self.m.blend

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
            notes = [f"offset {member.offset}"]
            if member.default is not None:
                notes.append(f"default {member.default}")
            note = ", ".join(notes) + (f": {comment_text(member.doc)}" if member.doc else "")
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
        return lines

    def _stage_structs(self) -> list[str]:
        notes = {
            "TexCoord": "texture coordinates",
            "Normal": "eye space",
            "ViewDir": "towards the eye, eye space",
            "LightDirStaticTan": "towards the light, tangent space",
            "ViewDirTan": "towards the eye, tangent space",
        }
        attributes = [
            f"    {HLSL_TYPES[t]} {n} : TEXCOORD{i};  // location {i}"
            for i, (n, t) in enumerate(self.interface.attributes)
        ]
        varyings = ["    float4 position : SV_Position;"] + [
            f"    {HLSL_TYPES[t]} {n} : TEXCOORD{i};  // location {i}: {notes[n]}"
            for i, (n, t) in enumerate(self.interface.varyings)
        ]
        return [
            "",
            "// ---- Vertex attributes ----",
            "struct VertexInput {",
            *attributes,
            "};",
            "",
            "// ---- Outputs of the vertex stage, inputs of the fragment stage ----",
            "struct Varyings {",
            *varyings,
            "};",
        ]

    # ---- expressions ----

    def _node(self, index: int, node: ir.Node) -> _Value:
        value = self._expression(node)
        placement = self.plan[index]
        if placement.how is How.INLINE:
            return value
        name = self.names.allocate(placement.wanted)
        at = line_comment(self.source, placement.line)
        t = hlsl_type(node.width)
        if placement.how is How.CONSTANT:
            self.constants.append(f"static const {t} {name} = {value.text};{at}")
            return _Value(name, PREC_ATOM, True)
        self.body.append(f"    {t} {name} = {value.text};{at}")
        return _Value(name, PREC_ATOM)

    def _expression(self, node: ir.Node) -> _Value:
        if node.op == ir.CONST:
            literal = hlsl_constant(node.value)
            return _Value(literal, PREC_UNARY if literal.startswith("-") else PREC_ATOM, True)
        if node.op == ir.PARAM:
            return _Value(self.interface.param_names[node.attr], PREC_ATOM)
        if node.op == ir.SWIZZLE:
            return self._swizzle(node)
        if node.op in ir.VECTORS:
            args = [self.values[a] for a in node.args]
            if len(args) == 1 and self.m.nodes[node.args[0]].width == node.width:
                return args[0]  # vec3(v) of a vec3: v itself
            if len(args) == 1:
                # one float for every component: a cast (SM5 refuses float3(x))
                return _Value(
                    promote_hlsl(_atom(args[0]), 1, node.width), PREC_ATOM, args[0].constant
                )
            text = f"{hlsl_type(node.width)}({', '.join(a.text for a in args)})"
            return _Value(text, PREC_ATOM, all(a.constant for a in args))
        return self._operation(node)

    def _operation(self, node: ir.Node) -> _Value:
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
                text = parenthesise(
                    value.text, value.precedence, implementation.precedence, position
                )
            elif width == wanted:
                text = value.text
            else:
                text, width = promote_hlsl(_atom(value), width, wanted), wanted
            if runtime and position == 0:
                self.helpers.use(RUNTIME, width)
                text = f"{RUNTIME.name}({value.text if infix else text})"
            args.append(text)
        helper = implementation.helper
        if helper is not None:
            self.helpers.use(helper, node.width)
        binding = next((t for t in self.layout.textures if t.path == node.attr), None)
        text = implementation.template.format(
            *args,
            helper=helper.name if helper else "",
            type=hlsl_type(node.width),
            texture=binding.texture if binding else "",
            sampler=binding.sampler if binding else "",
        )
        return _Value(text, implementation.precedence)

    def _swizzle(self, node: ir.Node) -> _Value:
        base = self.m.nodes[node.args[0]]
        value = self.values[node.args[0]]
        if base.width == 1:  # a scalar's swizzle: cast it
            if node.width == 1:
                return value
            return _Value(promote_hlsl(_atom(value), 1, node.width), PREC_ATOM, value.constant)
        indices = parse_swizzle(node.attr)
        if indices == tuple(range(base.width)):
            return value
        return _Value(f"{_atom(value)}.{node.attr}", PREC_ATOM, value.constant)

    # ---- the main node ----

    def _field(self, name: str, width: int) -> str:
        """The field's value as a `width` HLSL expression (wider values are cut;
        an unbound field is the shading model's default)."""
        node = dict(self.m.outputs).get(name)
        if node is None:
            spec = SHADING_MODELS[self.m.shading].field(name)
            assert spec is not None, name
            return hlsl_constant(spec.default[:width])
        value = self.values[node]
        have = self.m.nodes[node].width
        if have > width:
            return f"{_atom(value)}.{'rgba'[:width]}"
        return promote_hlsl(_atom(value) if have != width else value.text, have, width)

    def _main_node(self) -> list[str]:
        lines = ["    // Main node"]
        alpha = self._field("alpha", 1)
        out_alpha = alpha if self.m.blend == "translucent" else "1.0"
        if self.m.blend == "masked":
            cutoff = hlsl_float(float(self.m.cutoff or 0.0))
            lines.append(f"    float surface_alpha = {alpha};")
            lines.append(f"    if (surface_alpha < {cutoff}) {{ discard; }}")
            out_alpha = f"1.0 - (float)(surface_alpha < {cutoff})"  # 1 where kept
        color = self._field("color", 3)
        if self.m.shading == "unlit" and self.options.raw_output:
            lines.append(f"    return {self._field('color', 4)};")
            return lines
        if self.m.shading == "unlit":
            lines.append(f"    return matc_saturate(float4({color}, {out_alpha}));")
            return lines
        tangent = self.interface.normal_map
        if tangent:
            normal = f"matc_unpack_normal({self._field('normal', 3)})"
        else:
            normal = "matc_normalize_or(varyings.Normal, float3(0.0, 0.0, 1.0))"
        light = "varyings.LightDirStaticTan" if tangent else "LightDirStatic"
        args = [color]
        if self.interface.view:
            args += [self._field("specular", 3), self._field("shininess", 1)]
        lines.append(f"    float3 surface_normal = {normal};")
        lines.append(f"    float3 light_dir = matc_normalize_or({light}, surface_normal);")
        args += ["surface_normal", "light_dir"]
        if self.interface.view:
            view = "varyings.ViewDirTan" if tangent else "varyings.ViewDir"
            lines.append(f"    float3 view_dir = matc_normalize_or({view}, surface_normal);")
            args.append("view_dir")
        lines.append(f"    float3 lit = blinn_phong({', '.join(args)});")
        lines.append(f"    return matc_saturate(float4(lit, {out_alpha}));")
        return lines

    def _helper_lines(self) -> list[str]:
        if not self.helpers:
            return []
        out = ["", "// ---- Guarded math: defined results where HLSL leaves them undefined ----"]
        for helper, width in self.helpers.ordered():
            out += [f"// {helper.doc}", signature(helper, width), f"    {helper.body(width)}", "}"]
        return out

    # ---- the vertex stage ----

    def _vertex_stage(self) -> list[str]:
        interface = self.interface
        body = [
            "    Varyings varyings = (Varyings)0;",
            "    float4 position = float4(attributes.VertexPosition, 1.0);",
        ]
        if "TexCoord" in dict(interface.varyings):
            body.append("    varyings.TexCoord = attributes.VertexTexCoord;")
        if interface.lit:
            body.append(
                "    float3 normal = normalize(mul(NormalMatrix, attributes.VertexNormal));"
            )
        if interface.view:
            body.append("    float3 to_eye = -mul(ModelViewMatrix, position).xyz;")
        if interface.normal_map:
            body += [
                "    float3 tangent = normalize(mul(NormalMatrix, attributes.VertexTangent.xyz));",
                "    float3 bitangent = cross(normal, tangent) * attributes.VertexTangent.w;",
                "    // Rows of the eye-to-tangent matrix are the tangent frame's axes (HLSL's",
                "    // constructor takes rows).",
                "    float3x3 to_tangent = float3x3(tangent, bitangent, normal);",
                "    varyings.LightDirStaticTan = mul(to_tangent, LightDirStatic);",
            ]
            if interface.view:
                body.append("    varyings.ViewDirTan = mul(to_tangent, to_eye);")
        elif interface.lit:
            body.append("    varyings.Normal = normal;")
            if interface.view:
                body.append("    varyings.ViewDir = to_eye;")
        body += ["    varyings.position = mul(MVP, position);", "    return varyings;"]
        return [
            "",
            "// Matrices are column-major in the cbuffer (as GLSL's and WGSL's): mul(M, v) is M v.",
            f"Varyings {VERTEX_ENTRY}(VertexInput attributes) {{",
            *body,
            "}",
        ]


def _atom(value: _Value) -> str:
    return value.text if value.precedence >= PREC_ATOM else f"({value.text})"


def _section(title: str, lines: list[str]) -> list[str]:
    return ["", f"// ---- {title} ----", *lines] if lines else []
