"""What a material needs from the scene: the shaders' interface, planned once.

The vertex shader, the fragment shader and the manifest are written from this
plan, so they always agree. Nothing is declared that no live node reads: no
texture coordinates without a texture, no tangent frame without a normal map,
no view vector without a specular term, no light without lighting.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from matc import ir
from matc.backends.names import Namer, comment_text
from matc.backends.textures import allocate_names, plan_bindings
from matc.ir.shading import SHADING_MODELS
from matc.ir.texture import NO_OPTIONS, TextureOptions
from matc.scene import UNSET
from matc.syntax.source import Source

if TYPE_CHECKING:  # the plan is data; specialise is imported only where a scene is built
    from matc.backends.scene_environment import EnvironmentNames
    from matc.backends.scene_lighting import SceneUniform  # (cold start: loaded for a scene)
    from matc.specialise import ScenePlan

# Engine uniforms the fragment stage reads, with the defaults the shader declares
# (the scene's, as matc.scene.UNSET has them; each backend writes them in its syntax).
LIGHT_UNIFORMS: tuple[tuple[str, str, tuple[float, ...], str], ...] = (
    ("LightColor", "vec3", tuple(UNSET.light.color), "the light's colour"),
    (
        "LightDiffuseIntensity",
        "float",
        (UNSET.light.diffuse,),
        "scales the diffuse and specular terms",
    ),
    (
        "LightAmbientIntensity",
        "float",
        (UNSET.ambient.intensity,),
        "scales the ambient term",
    ),
)
LIGHT_DIRECTION: tuple[str, str, tuple[float, ...], str] = (
    "LightDirStatic",
    "vec3",
    tuple(UNSET.light.direction),
    "towards the light, eye space, need not be unit",
)
# What each varying holds, for the comment beside its declaration in every target.
VARYING_NOTES = {
    "TexCoord": "texture coordinates",
    "Normal": "eye space",
    "ViewDir": "towards the eye, eye space",
    "LightDirStaticTan": "towards the light, tangent space",
    "ViewDirTan": "towards the eye, tangent space",
    "Tangent": "eye space, the bitangent's sign in w",
    "EyePosition": "the shaded point, eye space",
}
# A written scene lit in tangent space: each light's direction's varying, named after it.
LIGHT_VARYING = "LightDirTan_{}"


@dataclass(frozen=True)
class Sampler:
    name: str  # the uniform (the target's namer made it safe)
    path: str  # as written in the .mat file (relative to it)
    unit: int
    # The texture's binding (matc.backends.textures, T): the space its format
    # reads it in, its sampler's wrap, filter and default, what its names start with.
    space: str = "linear"
    options: TextureOptions = NO_OPTIONS
    stem: str = "texture"


@dataclass(frozen=True)
class UniformParam:
    name: str  # the uniform (the param's name, made safe by the target's namer)
    param: str  # the .mat name
    width: int
    default: tuple[float, ...]
    line: int


@dataclass
class Interface:
    lit: bool
    texcoord: bool
    normal_map: bool
    view: bool
    samplers: tuple[Sampler, ...]
    params: tuple[UniformParam, ...]
    namer: Namer = field(repr=False)  # names taken so far; the writers go on from it
    # A scene's image-based light (matc.backends.scene_environment): its
    # matrix uniform and cube map, or None where none is written.
    environment: EnvironmentNames | None = None
    # A written scene's plan (`matc build --scene`), or None: the seed's scene,
    # its shaders byte for byte as before scenes existed.
    scene: ScenePlan | None = None
    scene_uniforms: tuple[SceneUniform, ...] = ()  # the scene's dynamic fields
    # A scene lit in tangent space (`tangent_space`): each light's varying, in
    # the lights' order (the namer made them safe beside the params).
    light_varyings: tuple[str, ...] = ()

    # Each texture node's sampler, by its index in `samplers` (T's texture bindings).
    texture_uses: dict[ir.Node, int] = field(default_factory=dict)

    def sampler_of(self, node: ir.Node) -> Sampler:
        """The sampler a texture node reads."""
        return self.samplers[self.texture_uses[node]]

    @property
    def sampler_names(self) -> dict[str, str]:
        return {s.path: s.name for s in self.samplers}

    @property
    def param_names(self) -> dict[str, str]:
        return {p.param: p.name for p in self.params}

    @property
    def tangent_space(self) -> bool:
        """A written scene lit in tangent space, as the seed is: each light's
        direction (and the view vector) turned into the mesh's tangent frame
        once per vertex, so the fragment stage builds no frame."""
        if self.scene is None:
            return False
        from matc.backends.scene_lighting import lit_in_tangent_space  # (cold start)

        return lit_in_tangent_space(self.scene)

    @property
    def unpacks_normal(self) -> bool:
        """A normal map's texel is unpacked by matc_unpack_normal: lit in tangent
        space (the seed, or a scene so lit); an eye-space scene's frame
        function unpacks it itself."""
        return self.normal_map and (self.scene is None or self.tangent_space)

    @property
    def tangent_attribute(self) -> bool:
        """The mesh's tangents are read (a scene's derivatives frame needs none)."""
        return self.normal_map and (self.scene is None or self.scene.tangent_frame == "mesh")

    @property
    def eye_position(self) -> bool:
        """A scene's shaded point reaches the fragment stage: positional lights,
        a varying view vector, the derivatives frame."""
        scene = self.scene
        if scene is None or self.tangent_space:  # tangent space: the view turned per vertex
            return False
        return scene.position or scene.tangent_frame == "derivatives"

    @property
    def attributes(self) -> list[tuple[str, str]]:
        wanted = [
            ("VertexPosition", "vec3", True),
            ("VertexTexCoord", "vec2", self.texcoord),
            ("VertexNormal", "vec3", self.lit),
            ("VertexTangent", "vec4", self.tangent_attribute),
        ]
        return [(n, t) for n, t, used in wanted if used]

    @property
    def vertex_uniforms(self) -> list[tuple[str, str]]:
        if self.scene is not None:  # in eye space no light reaches the vertex stage
            towards_eye = self.tangent_space and self.scene.view == "varying"
            scene_wanted = [
                ("MVP", "mat4", True),
                ("ModelViewMatrix", "mat4", self.eye_position or towards_eye),
                ("NormalMatrix", "mat3", self.lit),
            ]
            lights = [(u.name, u.type) for u in self.vertex_scene_uniforms]
            return [(n, t) for n, t, used in scene_wanted if used] + lights
        wanted = [
            ("MVP", "mat4", True),
            ("ModelViewMatrix", "mat4", self.view),
            ("NormalMatrix", "mat3", self.lit),
            ("LightDirStatic", "vec3", self.normal_map),
        ]
        return [(n, t) for n, t, used in wanted if used]

    @property
    def varyings(self) -> list[tuple[str, str]]:
        if self.tangent_space:
            assert self.scene is not None
            lights = [(name, "vec3") for name in self.light_varyings]
            view = [("ViewDirTan", "vec3")] if self.scene.view != "none" else []
            texcoord = [("TexCoord", "vec2")] if self.texcoord else []
            return texcoord + lights + view
        if self.scene is not None:
            scene_wanted = [
                ("TexCoord", "vec2", self.texcoord),
                ("Normal", "vec3", self.lit),
                ("Tangent", "vec4", self.tangent_attribute),
                ("EyePosition", "vec3", self.eye_position),
            ]
            return [(n, t) for n, t, used in scene_wanted if used]
        tangent, eye = self.normal_map, self.lit and not self.normal_map
        wanted = [
            ("TexCoord", "vec2", self.texcoord),
            ("Normal", "vec3", eye),
            ("ViewDir", "vec3", eye and self.view),
            ("LightDirStaticTan", "vec3", tangent),
            ("ViewDirTan", "vec3", tangent and self.view),
        ]
        return [(n, t) for n, t, used in wanted if used]

    @property
    def varying_notes(self) -> dict[str, str]:
        """What each varying holds (VARYING_NOTES, and a scene's lights' own)."""
        plan = self.scene
        if not self.light_varyings or plan is None:
            return VARYING_NOTES
        lights = zip(self.light_varyings, plan.lights, strict=True)
        own = {n: f"towards light {light.name}, tangent space" for n, light in lights}
        return {**VARYING_NOTES, **own}

    @property
    def fragment_inputs(self) -> list[str]:
        notes = self.varying_notes
        return [f"in {t} {n};  // {notes[n]}" for n, t in self.varyings]

    @property
    def vertex_defaults(self) -> dict[str, tuple[tuple[float, ...], str]]:
        """The vertex-stage uniforms that have a default, with it and their doc:
        the seed's light direction, a tangent-space scene's dynamic directions
        (the matrices have none)."""
        name, _, default, doc = LIGHT_DIRECTION
        return {
            name: (default, doc),
            **{u.name: (u.default, u.doc) for u in self.vertex_scene_uniforms},
        }

    @property
    def vertex_scene_uniforms(self) -> tuple[SceneUniform, ...]:
        """The scene's uniforms the vertex stage reads: in tangent space, a
        dynamic light direction (turned into the tangent frame there)."""
        if not self.tangent_space:
            return ()
        return tuple(u for u in self.scene_uniforms if u.field == "direction")

    @property
    def fragment_light(self) -> tuple[tuple[str, str, tuple[float, ...], str], ...]:
        """The light uniforms the fragment stage reads: (name, type, default, doc).
        With a normal map the light's direction reaches it as a varying instead.
        A default () is none: the host sets it each frame (EnvironmentMatrix)."""
        if self.scene is not None:
            vertex = self.vertex_scene_uniforms
            lights = tuple(
                (u.name, u.type, u.default, u.doc) for u in self.scene_uniforms if u not in vertex
            )
            if self.environment is None:
                return lights
            from matc.backends.scene_environment import MATRIX_DOC  # (loaded: it is planned)

            return (*lights, (self.environment.matrix, "mat3", (), MATRIX_DOC))
        if not self.lit:
            return ()
        return LIGHT_UNIFORMS if self.normal_map else (*LIGHT_UNIFORMS, LIGHT_DIRECTION)

    @property
    def sampler_lines(self) -> list[str]:
        return [
            f"uniform sampler2D {s.name};  // unit {s.unit}: {comment_text(s.path)}"
            for s in self.samplers
        ]


def plan_interface(
    material: ir.TypedMaterial,
    source: Source,
    namer: Namer | None = None,
    scene: ScenePlan | None = None,
) -> Interface:
    """`namer`: the target's (its reserved words); the names it allocates are the
    interface's, and the writer goes on from it. Without one, a namer that
    reserves nothing (a target that allocates its own names again: renaming.py).
    `scene`: the written scene's plan the shaders are specialised to, or None."""
    m = material.ir
    fields = dict(m.outputs)
    lit = m.shading != "unlit"
    model = SHADING_MODELS[m.shading]
    if namer is None:
        namer = Namer(reserved=frozenset(), reserved_prefixes=())
    params = tuple(
        UniformParam(
            namer.allocate(node.attr),
            node.attr,
            node.width,
            node.value,
            source.line_col(node.span.start)[0],
        )
        for node in m.nodes
        if node.op == ir.PARAM
    )
    bindings, texture_uses = plan_bindings(m)  # T's: a binding per file and sampler settings
    samplers = tuple(
        Sampler(name, b.path, unit, b.space, b.options, b.stem)
        for unit, (b, name) in enumerate(
            zip(bindings, allocate_names(bindings, namer, "_tex"), strict=True)
        )
    )
    texcoord = any(node.op == ir.TEXCOORD for node in m.nodes)  # a texture's uv may be other
    view = lit and (model.view_field is None or model.view_field in fields)
    uniforms: tuple[SceneUniform, ...] = ()
    light_varyings: tuple[str, ...] = ()
    environment = None
    if scene is not None:
        from matc.backends import scene_environment  # a scene's: loaded where one is built
        from matc.backends.scene_lighting import plan_uniforms  # (cold start: likewise)

        view = scene.view != "none"
        texcoord = texcoord or scene.tangent_frame == "derivatives"  # the frame follows the uv
        uniforms = plan_uniforms(scene.scene, scene.lights, scene.ambient, namer)
        uniforms += scene_environment.plan_uniforms(scene, namer)
        light_varyings = plan_light_varyings(scene, namer)
        environment = scene_environment.plan_names(scene, namer, len(samplers))
    return Interface(
        lit=lit,
        texcoord=texcoord,
        normal_map=lit and "normal" in fields,
        view=view,
        samplers=samplers,
        params=params,
        namer=namer,
        texture_uses=texture_uses,
        scene=scene,
        scene_uniforms=uniforms,
        light_varyings=light_varyings,
        environment=environment,
    )


def plan_light_varyings(scene: ScenePlan, namer: Namer) -> tuple[str, ...]:
    """Each light's tangent-space direction's varying, where the scene is lit
    in tangent space (after the scene's uniforms, from the same namer)."""
    from matc.backends.scene_lighting import lit_in_tangent_space  # (cold start)

    if not lit_in_tangent_space(scene):
        return ()
    return tuple(namer.allocate(LIGHT_VARYING.format(light.name)) for light in scene.lights)


# The lighting function each lit model's shaders call (matc_ names are the backends').
LIGHTING_FUNCTIONS = {"blinn_phong": "blinn_phong", "pbr": "matc_pbr"}


def lighting_fields(material: ir.Material, interface: Interface) -> list[tuple[str, int]]:
    """The main-node fields the lighting function takes, in order, with the
    widths it reads: pbr's clamped fields (all but the normal and alpha), or
    Blinn-Phong's colour, then its highlight's where there is a view vector."""
    if material.shading == "pbr":
        return [(f.name, f.width) for f in SHADING_MODELS["pbr"].fields if f.clamp is not None]
    highlight = [("specular", 3), ("shininess", 1)] if interface.view else []
    return [("color", 3), *highlight]
