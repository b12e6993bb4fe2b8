"""What the writers of one-file targets (WGSL, HLSL) share: the file's
sections in their order, fs_main's named values, the main node's statements
(the alpha test, the normal, the light and view directions, the lighting
call) and the vertex stage's, each decided once from the material and its
interface plan. Only the text is a target's: its `Spelling`.

`StageWriter` is the writer both targets subclass; a subclass writes the
expressions (how a node, a swizzle and a field are spelled, with the target's
own promotions and casts) and the declarations (the uniform block, the
textures, the stage structs); the rest is here. Each vertex-stage statement
is a `Step`; which steps run is `vertex_steps`, and a target's spelling maps
each step to its lines (the steps written the same way everywhere are
`SHARED_STEPS`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum, auto
from functools import cache
from typing import TYPE_CHECKING, ClassVar

from matc import ir
from matc.backends.expressions import PREC_ATOM, PREC_UNARY
from matc.backends.function_scopes import FunctionScopes, function_section
from matc.backends.functions import plan_functions
from matc.backends.helpers import Helper, HelperUses
from matc.backends.layout import Layout, Member
from matc.backends.names import comment_text
from matc.backends.plan import How, line_comment, origin, placements
from matc.backends.scene_lighting import (
    LightSpelling,
    eye_directions,
    lighting_arguments,
    space,
)
from matc.backends.shader_interface import LIGHTING_FUNCTIONS, Interface, lighting_fields
from matc.ir.shading import SHADING_MODELS
from matc.ir.types import parse_swizzle
from matc.syntax.source import Source, SourceMap, source_map

if TYPE_CHECKING:
    from matc.backends.scene_environment import EnvironmentSpelling

VERTEX_ENTRY = "vs_main"
FRAGMENT_ENTRY = "fs_main"
INDENT = "    "
ENVIRONMENT_NOTE = "the environment's GGX-prefiltered cube map (manifest: scene.environment)"


class Step(Enum):
    """One statement (or a few that go together) of vs_main."""

    START = auto()  # the varyings, the position in homogeneous coordinates
    TEXCOORD = auto()
    NORMAL = auto()  # the eye-space normal
    TO_EYE = auto()  # the eye-space vector towards the eye
    TANGENT_FRAME = auto()  # the eye-to-tangent matrix
    LIGHT_TANGENT = auto()  # the seed's light in tangent space
    VIEW_TANGENT = auto()
    EYE_NORMAL = auto()
    EYE_VIEW = auto()
    POSITION = auto()  # the clip-space position
    RETURN = auto()
    # a written scene's (lit in eye space): the eye-space tangent and shaded point
    SCENE_TANGENT = auto()
    EYE_POSITION = auto()


SHARED_STEPS: Mapping[Step, tuple[str, ...]] = {
    Step.TEXCOORD: ("varyings.TexCoord = attributes.VertexTexCoord;",),
    Step.EYE_NORMAL: ("varyings.Normal = normal;",),
    Step.EYE_VIEW: ("varyings.ViewDir = to_eye;",),
    Step.RETURN: ("return varyings;",),
}


@dataclass
class Value:
    text: str
    precedence: int
    constant: bool = False  # literals only: the target's compiler would fold an operation on them


@dataclass(frozen=True)
class Spelling:
    """A target's own text for what the stages share."""

    title: str  # what the file is, in its first line: "WGSL module"
    language: str  # in the guarded helpers' heading: "WGSL"
    textures: str  # the textures section's title
    type_of: Callable[[int], str]  # a float's or vector's type by width
    literal: Callable[[float], str]
    constant: Callable[[tuple[float, ...]], str]
    signature: Callable[[Helper, int], str]  # a helper's first line at a width
    # a named value of fs_main, a named constant of the file: (name, type, value) -> text
    local: Callable[[str, str, str], str]
    named_constant: Callable[[str, str, str], str]
    uniforms: str  # what a uniform's name follows where fs_main reads it
    struct_end: str  # the line that closes a struct
    float_of_bool: str  # a comparison's 0 or 1: {}
    up: str  # the eye-space normal where the interpolated one is 0: +z
    # a value `have` wide at a width `want` (the same or wider)
    promote: Callable[[Value, int, int], str]
    vertex_head: tuple[str, ...]  # the lines before vs_main's body, the brace last
    fragment_head: tuple[str, ...]  # the lines before fs_main's body, the brace last
    vertex: Mapping[Step, tuple[str, ...]]  # the steps not in SHARED_STEPS
    # a varying set to an eye-space vector turned into the tangent frame:
    # (varying, vector) -> the statement (a tangent-space scene's lights and view)
    to_tangent: Callable[[str, str], str]
    lighting_helpers: Callable[[ir.Material, Interface], Sequence[tuple[Helper, int]]]
    lighting_functions: Callable[[ir.Material, Interface], list[str]]
    light: LightSpelling  # the scene's light values (the vertex stage reads them too)
    # a scene's image-based light and exposure (made where a scene is written)
    environment: Callable[[], EnvironmentSpelling]
    # every step's lines, indented: the shared ones and the target's, joined once
    steps: Mapping[Step, tuple[str, ...]] = field(init=False)
    types: tuple[str, ...] = field(init=False)  # type_of's, by width (from 1)

    def __post_init__(self) -> None:
        joined = {**SHARED_STEPS, **self.vertex}
        indented = {step: tuple(INDENT + line for line in lines) for step, lines in joined.items()}
        object.__setattr__(self, "steps", indented)
        object.__setattr__(self, "types", ("", *(self.type_of(w) for w in range(1, 5))))


def atom(value: Value) -> str:
    return value.text if value.precedence >= PREC_ATOM else f"({value.text})"


def section(title: str, lines: list[str]) -> list[str]:
    return ["", f"// ---- {title} ----", *lines] if lines else []


def member_note(member: Member) -> str:
    """A uniform member's comment: its offset, the default the host sets, its doc."""
    notes = [f"offset {member.offset}"]
    if member.default is not None:
        notes.append(f"default {member.default}")
    return ", ".join(notes) + (f": {comment_text(member.doc)}" if member.doc else "")


def stage_structs(spelling: Spelling, attributes: list[str], varyings: list[str]) -> list[str]:
    """The vertex stage's inputs and outputs, given each member's line."""
    return [
        "",
        "// ---- Vertex attributes ----",
        "struct VertexInput {",
        *attributes,
        spelling.struct_end,
        "",
        "// ---- Outputs of the vertex stage, inputs of the fragment stage ----",
        "struct Varyings {",
        *varyings,
        spelling.struct_end,
    ]


def vertex_steps(interface: Interface) -> tuple[Step, ...]:
    """vs_main's statements for what the fragment stage reads."""
    if interface.scene is not None:
        varyings = dict(interface.varyings)
        return _scene_steps(
            interface.texcoord, interface.lit, "Tangent" in varyings, "EyePosition" in varyings
        )
    return _steps(interface.texcoord, interface.lit, interface.view, interface.normal_map)


@cache
def _scene_steps(texcoord: bool, lit: bool, tangent: bool, position: bool) -> tuple[Step, ...]:
    wanted = [
        (Step.TEXCOORD, texcoord),
        (Step.NORMAL, lit),
        (Step.EYE_NORMAL, lit),
        (Step.SCENE_TANGENT, tangent),
        (Step.EYE_POSITION, position),
    ]
    return (Step.START, *(step for step, used in wanted if used), Step.POSITION, Step.RETURN)


@cache  # sixteen cases at most; an Enum member costs a lookup each time it is named
def _steps(texcoord: bool, lit: bool, view: bool, normal_map: bool) -> tuple[Step, ...]:
    steps = [Step.START]
    if texcoord:
        steps.append(Step.TEXCOORD)
    if lit:
        steps.append(Step.NORMAL)
    if view:
        steps.append(Step.TO_EYE)
    if normal_map:
        steps += [Step.TANGENT_FRAME, Step.LIGHT_TANGENT] + ([Step.VIEW_TANGENT] if view else [])
    elif lit:
        steps += [Step.EYE_NORMAL] + ([Step.EYE_VIEW] if view else [])
    return (*steps, Step.POSITION, Step.RETURN)


def vertex_stage(interface: Interface, spelling: Spelling) -> list[str]:
    lines = spelling.steps
    if interface.tangent_space:
        return ["", *spelling.vertex_head, *_tangent_space_body(interface, spelling), "}"]
    body = [line for step in vertex_steps(interface) for line in lines[step]]
    return ["", *spelling.vertex_head, *body, "}"]


def _tangent_space_body(interface: Interface, spelling: Spelling) -> list[str]:
    """vs_main of a scene lit in tangent space: the seed's frame, then each
    light's direction and the view vector turned into it."""
    plan = interface.scene
    assert plan is not None
    lines = spelling.steps
    wanted = [
        (Step.START, True),
        (Step.TEXCOORD, interface.texcoord),
        (Step.NORMAL, True),
        (Step.TO_EYE, plan.view == "varying"),
        (Step.TANGENT_FRAME, True),
    ]
    body = [line for step, used in wanted if used for line in lines[step]]
    for varying, direction in eye_directions(interface, spelling.light):
        body.append(INDENT + spelling.to_tangent(varying, direction))
    if plan.view == "varying":
        body += lines[Step.VIEW_TANGENT]
    elif plan.view == "constant":  # orthographic: the one view direction, turned
        body.append(INDENT + spelling.to_tangent("ViewDirTan", spelling.up))
    return [*body, *lines[Step.POSITION], *lines[Step.RETURN]]


class StageWriter(FunctionScopes[Value], ABC):
    """One shader file of a one-file target, from the shared plans."""

    spelling: ClassVar[Spelling]
    # whether the target spells custom nodes' functions (function_scopes' hooks)
    writes_functions: ClassVar[bool] = False

    def __init__(
        self,
        material: ir.Material,
        source: Source | SourceMap,
        interface: Interface,
        layout: Layout,
        version: str,
        raw_output: bool,
        functions: bool = True,
    ) -> None:
        self.m = material
        self.sources = source_map(source)
        self.source = self.sources.main
        self.interface = interface
        self.layout = layout
        self.version = version
        self.raw_output = raw_output
        self.names = interface.namer
        self.param_names = interface.param_names  # a property: a new dict each time
        self.plan = placements(material, self.sources)
        self.functions = plan_functions(material, functions and self.writes_functions)
        self.function_lines: list[str] = []
        # each node's value in the scope being written
        self.values: list[Value] = [Value("", PREC_ATOM)] * len(material.nodes)
        self.helpers = HelperUses()
        self.constants: list[str] = []
        self.body: list[str] = []

    # ---- what each target writes ----

    @abstractmethod
    def _vector(self, node: ir.Node) -> Value:
        """A vector constructor's value."""

    @abstractmethod
    def _operation(self, node: ir.Node) -> Value:
        """A node of the library's (its implementation table's template)."""

    @abstractmethod
    def _uniform_lines(self) -> list[str]: ...

    @abstractmethod
    def _texture_lines(self) -> list[str]: ...

    @abstractmethod
    def _stage_structs(self) -> list[str]: ...

    # ---- the file ----

    def write(self) -> str:
        spelling = self.spelling
        self._walk()
        for helper, width in spelling.lighting_helpers(self.m, self.interface):
            self.helpers.use(helper, width)
        main = self._main_node()
        out = self._header()
        out += self._uniform_lines()
        out += section(spelling.textures, self._texture_lines())
        out += self._stage_structs()
        out += section("Constants", self.constants)
        out += self._helper_lines()
        out += function_section(self.function_lines)
        out += spelling.lighting_functions(self.m, self.interface)
        out += vertex_stage(self.interface, spelling)
        out += ["", *spelling.fragment_head, *self.body, *main, "}"]
        return "\n".join(out) + "\n"

    def _header(self) -> list[str]:
        tool = f"matc {self.version}".strip()
        return [
            f"// {self.spelling.title} of material {self.m.name} (vertex stage {VERTEX_ENTRY},"
            f" fragment stage {FRAGMENT_ENTRY}), generated by {tool} from {origin(self.source)}.",
            "// Edit the .mat file, not this one.",
            f"// Shading: {self.m.shading}{self._space()}; blend: {self._blend()}.",
        ]

    def _space(self) -> str:
        if self.m.shading == "unlit":
            return ""
        plan = self.interface.scene
        if plan is not None:
            return f" in {space(plan)}, scene {plan.scene.name}"
        return " in tangent space" if self.interface.normal_map else " in eye space"

    @property
    def blend(self) -> str:
        """The material's blend, or opaque where the scene's output keeps no alpha."""
        plan = self.interface.scene
        return "opaque" if plan is not None and not plan.alpha else self.m.blend

    def _blend(self) -> str:
        if self.blend == "masked":
            return f"masked({self.spelling.literal(float(self.m.cutoff or 0.0))})"
        return self.blend

    def _helper_lines(self) -> list[str]:
        if not self.helpers:
            return []
        language = self.spelling.language
        out = [
            "",
            f"// ---- Guarded math: defined results where {language} leaves them undefined ----",
        ]
        for helper, width in self.helpers.ordered():
            signature = self.spelling.signature(helper, width)
            out += [f"// {helper.doc}", signature, f"{INDENT}{helper.body(width)}", "}"]
        return out

    # ---- fs_main ----

    def _local(self, name: str, width: int, value: str) -> str:
        spelling = self.spelling
        return INDENT + spelling.local(name, spelling.types[width], value)

    def _node(self, index: int, node: ir.Node) -> Value:
        value = self._expression(node)
        placement = self.plan[index]
        if placement.how is How.INLINE:
            return value
        at = line_comment(placement.file, placement.line)
        if placement.how is How.CONSTANT:  # its name is global
            name = self._constant_name(index, placement)
            t = self.spelling.types[node.width]
            text = self.spelling.named_constant(name, t, value.text)
            self.constants.append(text + at)
            return Value(name, PREC_ATOM, True)
        name = self.names.allocate(placement.wanted)  # a local of the scope being written
        self.body.append(self._local(name, node.width, value.text) + at)
        return Value(name, PREC_ATOM)

    # ---- custom nodes' functions (function_scopes walks them) ----

    def _named(self, name: str) -> Value:
        return Value(name, PREC_ATOM)

    def _text(self, value: Value) -> str:
        return value.text

    def _local_line(self, name: str, width: int, text: str) -> str:
        return self._local(name, width, text)

    def _expression(self, node: ir.Node) -> Value:
        if node.op == ir.CONST:
            literal = self.spelling.constant(node.value)
            return Value(literal, PREC_UNARY if literal.startswith("-") else PREC_ATOM, True)
        if node.op == ir.PARAM:
            return Value(self.spelling.uniforms + self.param_names[node.attr], PREC_ATOM)
        if node.op == ir.SWIZZLE:
            return self._swizzle(node)
        if node.op in ir.VECTORS:
            return self._vector(node)
        return self._operation(node)

    def _swizzle(self, node: ir.Node) -> Value:
        base = self.m.nodes[node.args[0]]
        value = self.values[node.args[0]]
        if base.width == 1:  # a scalar's swizzle (neither target has one): promote it
            if node.width == 1:
                return value
            return Value(self.spelling.promote(value, 1, node.width), PREC_ATOM, value.constant)
        if parse_swizzle(node.attr) == tuple(range(base.width)):
            return value
        return Value(f"{atom(value)}.{node.attr}", PREC_ATOM, value.constant)

    def _field(self, name: str, width: int) -> str:
        """The field's value as a `width` expression (wider values are cut; an
        unbound field is the shading model's default)."""
        node = dict(self.m.outputs).get(name)
        if node is None:
            spec = SHADING_MODELS[self.m.shading].field(name)
            assert spec is not None, name
            return self.spelling.constant(spec.default[:width])
        value = self.values[node]
        have = self.m.nodes[node].width
        if have > width:
            return f"{atom(value)}.{'rgba'[:width]}"
        return self.spelling.promote(value, have, width)

    # ---- the main node ----

    def _main_node(self) -> list[str]:
        lines = [f"{INDENT}// Main node"]
        out_alpha = self._alpha(lines)
        if self.m.shading == "unlit" and self.raw_output:
            return [*lines, f"{INDENT}return {self._field('color', 4)};"]
        rgba = self.spelling.types[4]
        plan = self.interface.scene
        finish = "matc_hdr" if plan is not None and plan.scene.output.hdr else "matc_saturate"
        if self.m.shading == "unlit":
            color = self._finished(self._field("color", 3))
            return [*lines, f"{INDENT}return {finish}({rgba}({color}, {out_alpha}));"]
        if plan is None:
            lit = self._lighting(lines)
            if self.m.output_stage.active:
                lit = f"matc_output_stage({lit})"
        else:
            lit = self._finished(self._scene_lighting(lines))
        return [*lines, f"{INDENT}return {finish}({rgba}({lit}, {out_alpha}));"]

    def _finished(self, lit: str) -> str:
        """A scene's lit colour exposed and through its output stage (the seed's as it is)."""
        if self.interface.scene is None:
            return lit
        from matc.backends.scene_environment import finished

        return finished(lit, self.m, self.interface, self.spelling.environment())

    def _alpha(self, lines: list[str]) -> str:
        """The output's alpha, after the masked test's lines."""
        if self.blend != "masked":
            return self._field("alpha", 1) if self.blend == "translucent" else "1.0"
        alpha = self._field("alpha", 1)
        cutoff = self.spelling.literal(float(self.m.cutoff or 0.0))
        lines.append(self._local("surface_alpha", 1, alpha))
        lines.append(f"{INDENT}if (surface_alpha < {cutoff}) {{ discard; }}")
        kept = self.spelling.float_of_bool.format(f"surface_alpha < {cutoff}")
        return f"1.0 - {kept}"  # 1 where kept

    def _lighting(self, lines: list[str]) -> str:
        """The lit colour's name, after the lines that compute it."""
        spelling = self.spelling
        tangent = self.interface.normal_map
        if tangent:
            normal = f"matc_unpack_normal({self._field('normal', 3)})"
        else:
            normal = f"matc_normalize_or(varyings.Normal, {spelling.up})"
        light = "varyings.LightDirStaticTan" if tangent else spelling.uniforms + "LightDirStatic"
        fields = lighting_fields(self.m, self.interface)
        args = [self._field(name, width) for name, width in fields]
        lines.append(self._local("surface_normal", 3, normal))
        lines.append(self._local("light_dir", 3, f"matc_normalize_or({light}, surface_normal)"))
        args += ["surface_normal", "light_dir"]
        if self.interface.view:
            view = "varyings.ViewDirTan" if tangent else "varyings.ViewDir"
            lines.append(self._local("view_dir", 3, f"matc_normalize_or({view}, surface_normal)"))
            args.append("view_dir")
        call = f"{LIGHTING_FUNCTIONS[self.m.shading]}({', '.join(args)})"
        lines.append(self._local("lit", 3, call))
        return "lit"

    def _scene_lighting(self, lines: list[str]) -> str:
        """The lit colour in the written scene (eye space), after its lines."""
        plan = self.interface.scene
        assert plan is not None
        lines.append(self._local("surface_normal", 3, self._scene_normal(plan.tangent_frame)))
        if self.interface.tangent_space and plan.view != "none":  # turned per vertex
            towards_eye = "matc_normalize_or(varyings.ViewDirTan, surface_normal)"
            lines.append(self._local("view_dir", 3, towards_eye))
        elif plan.view == "varying":
            towards_eye = "matc_normalize_or(-varyings.EyePosition, surface_normal)"
            lines.append(self._local("view_dir", 3, towards_eye))
        elif plan.view == "constant":  # orthographic: one view direction
            lines.append(self._local("view_dir", 3, self.spelling.up))
        args = [self._field(name, width) for name, width in lighting_fields(self.m, self.interface)]
        args += lighting_arguments(
            self.interface, "surface_normal", "view_dir", "varyings.EyePosition", "varyings.{}"
        )
        call = f"{LIGHTING_FUNCTIONS[self.m.shading]}({', '.join(args)})"
        lines.append(self._local("lit", 3, call))
        return "lit"

    def _scene_normal(self, frame: str) -> str:
        if frame == "none":
            return f"matc_normalize_or(varyings.Normal, {self.spelling.up})"
        texel = self._field("normal", 3)  # an eye-space frame's function unpacks it
        if self.interface.tangent_space:  # the lights are in the frame: the texel as it is
            return f"matc_unpack_normal({texel})"
        if frame == "mesh":
            return f"matc_tangent_to_eye({texel}, varyings.Normal, varyings.Tangent)"
        return (
            f"matc_cotangent_to_eye({texel}, varyings.Normal, varyings.EyePosition,"
            " varyings.TexCoord)"
        )
