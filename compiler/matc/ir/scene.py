"""A written scene: what a shader is specialised to (`scene NAME { ... }`).

Its lights (each kind a table entry: the fields, their widths, defaults and
ranges), the ambient term, what the mesh provides, the camera's projection and
what the output keeps. One table, read by resolve (which fields exist), the
specialiser (`matc.specialise`: what a material needs in a scene), every
backend (the lights' code and uniforms), the float64 reference, the language
server and the docs.

Positions and directions are in eye space, as the seed's light is: a light
rides with the camera. A field's value is a constant, folded into the shader,
unless it is dynamic (`dynamic(value)`, or every field of a `dynamic light`):
then it is a uniform the manifest names, starting at the value.

Not to be confused with `matc.scene`, the preview's viewpoint (its orbit
camera and the seed's one light), which `matc preview` and the viewer start from.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from matc.ir.shading import OutputStage
from matc.syntax.source import NO_SPAN, Span

_INF = float("inf")


@dataclass(frozen=True)
class LightField:
    name: str
    width: int  # 1 or 3
    default: tuple[float, ...]
    doc: str
    low: float = -_INF  # each component's range; outside it is a diagnostic
    high: float = _INF


@dataclass(frozen=True)
class LightKind:
    name: str
    doc: str
    fields: tuple[LightField, ...]

    def field(self, name: str) -> LightField | None:
        return next((f for f in self.fields if f.name == name), None)


_COLOR = LightField("color", 3, (1.0, 1.0, 1.0), "linear RGB colour", 0.0)
_INTENSITY = LightField(
    "intensity", 1, (1.0,), "scales the colour: irradiance (directional) or intensity", 0.0
)
_POSITION = LightField("position", 3, (0.0, 0.0, 0.0), "where the light is, eye space")
_RANGE = LightField(
    "range",
    1,
    (0.0,),
    "distance at which the light's reach ends (a smooth window, as glTF's "
    "KHR_lights_punctual); 0: no end, inverse-square only",
    0.0,
)

LIGHT_KINDS: dict[str, LightKind] = {
    "directional": LightKind(
        "directional",
        "a light at infinity (the sun): the same direction and irradiance everywhere",
        (
            LightField(
                "direction", 3, (0.0, 0.0, 1.0), "towards the light, eye space, need not be unit"
            ),
            _COLOR,
            _INTENSITY,
        ),
    ),
    "point": LightKind(
        "point",
        "a light at a point: inverse-square falloff (intensity / distance^2), windowed to "
        "0 at `range` when one is given",
        (_POSITION, _COLOR, _INTENSITY, _RANGE),
    ),
    "spot": LightKind(
        "spot",
        "a point light limited to a cone: full inside `inner`, fading (smoothly, as "
        "glTF's) to 0 at `cone`",
        (
            _POSITION,
            LightField("direction", 3, (0.0, 0.0, -1.0), "where the spot points, eye space"),
            _COLOR,
            _INTENSITY,
            _RANGE,
            LightField("cone", 1, (45.0,), "outer half-angle, degrees", 0.0, 90.0),
            LightField("inner", 1, (0.0,), "inner half-angle, degrees (at most `cone`)", 0.0, 90.0),
        ),
    ),
}

# The attributes a mesh can provide; a scene's mesh provides DEFAULT_MESH's
# unless it says otherwise (a mesh file: what the file holds, normals and
# tangents generated where it has none).
MESH_ATTRIBUTES: dict[str, str] = {
    "texcoord": "the first UV set",
    "normal": "vertex normals",
    "tangent": "tangents (xyz) with the bitangent's sign (w)",
    "color": "vertex colour",
    "texcoord1": "the second UV set",
}
DEFAULT_MESH = frozenset({"texcoord", "normal", "tangent"})
# A scene's settings (`NAME = value` in its block): which exist, for resolve's
# "unknown setting" and the docs. Only ambient and exposure take `dynamic(...)`.
SETTINGS: dict[str, str] = {
    "ambient": "the ambient colour (a float is grey); 0: no ambient term",
    "camera": "the projection: a CAMERAS key",
    "mesh": 'what the mesh provides: attributes(NAME, ...) or a mesh file "PATH"',
    "output": "ldr or hdr, with options in parentheses: no_alpha (the target keeps no "
    "alpha), and for ldr a tone map and an encoding (ir.shading's TONEMAPS, ENCODINGS)",
    "exposure": "exposure in stops (EV): the lit colour times 2^exposure before the output "
    "stage; 0 writes nothing; may be dynamic",
}
MESH_CALL = "attributes"  # mesh = attributes(texcoord, normal)
OUTPUT_MODES: dict[str, str] = {
    "ldr": "the colour clamped to [0, 1] (the default)",
    "hdr": "the colour as computed, unclamped",
}
OUTPUT_OPTIONS: dict[str, str] = {"no_alpha": "the target keeps no alpha: nothing blends"}
CAMERAS: dict[str, str] = {
    "perspective": "a perspective camera: the view direction varies per point",
    "orthographic": "an orthographic camera: one view direction, (0, 0, 1) in eye space",
}


def variant_name(material: str, scene: str) -> str:
    """The stem of a material's files built for a scene (`matc build --scene`):
    NAME.SCENE.frag, NAME.SCENE.json, NAME.SCENE.wgsl, ... (the names of both
    are identifiers, so no two pairs share one)."""
    return f"{material}.{scene}"


STD_SCENES = "std/scenes.mat"  # the standard scenes, Default the seed's (no --scene)


@dataclass(frozen=True)
class SceneValue:
    value: tuple[float, ...]
    dynamic: bool = False  # a uniform (the manifest names it), starting at `value`
    span: Span = NO_SPAN


@dataclass(frozen=True)
class Light:
    name: str
    kind: str  # a LIGHT_KINDS key
    values: tuple[tuple[str, SceneValue], ...]  # the fields written; the rest take defaults
    span: Span = NO_SPAN

    def get(self, name: str) -> SceneValue:
        for written, value in self.values:
            if written == name:
                return value
        spec = LIGHT_KINDS[self.kind].field(name)
        assert spec is not None, f"{self.kind} has no field {name}"
        return SceneValue(spec.default)

    @property
    def dynamic(self) -> bool:
        return any(value.dynamic for _, value in self.values)


@dataclass(frozen=True)
class Mesh:
    attributes: frozenset[str] = DEFAULT_MESH  # MESH_ATTRIBUTES keys
    path: str | None = None  # a mesh file (relative to the .mat file) they were read from
    span: Span = NO_SPAN


@dataclass(frozen=True)
class SceneOutput:
    hdr: bool = False  # False: the colour is clamped to [0, 1] (LDR), as the seed's
    alpha: bool = True  # False: the target keeps no alpha, so no blending is written
    span: Span = NO_SPAN
    # `output = ldr(aces, srgb)`: the scene's tone map and encoding, for every
    # material drawn in it (whatever its shading). Where the scene writes none,
    # a pbr material's own `shading pbr(...)` options apply. LDR only.
    stage: OutputStage = field(default_factory=OutputStage)


# ---- The environment: image-based light (pbr only) ----
# `environment: studio { intensity = 1.5, rotation = 90 }` or
# `environment: "sky.hdr"` in a scene. Its directions are in environment space
# (+Y up, GL's cube-map face conventions); the shader turns eye-space
# directions into it by the engine uniform `EnvironmentMatrix` (mat3), which
# the host sets to the view's inverse rotation followed by the rotation about
# +Y, so the environment stays put while the camera moves. matc prefilters it
# at build time (matc.environment: GGX mips for the specular lobe, order-2
# spherical harmonics for the diffuse one) and writes the data beside the
# shaders; the manifest says how to bind it.
ENVIRONMENT_SOURCES: dict[str, str] = {
    "studio": "matc's built-in procedural studio (matc.environment): no file needed",
}
ENVIRONMENT_FILE_SUFFIXES = (".hdr", ".exr")  # Radiance RGBE, OpenEXR: equirectangular, linear
ENVIRONMENT_FIELDS: tuple[LightField, ...] = (
    LightField("intensity", 1, (1.0,), "scales the environment's radiance", 0.0),
    LightField(
        "rotation",
        1,
        (0.0,),
        "degrees the environment is turned about its up axis (+Y); the host's "
        "EnvironmentMatrix carries it",
        -360.0,
        360.0,
    ),
)


def environment_field(name: str) -> LightField | None:
    return next((f for f in ENVIRONMENT_FIELDS if f.name == name), None)


@dataclass(frozen=True)
class Environment:
    source: str  # an ENVIRONMENT_SOURCES key, or a file path relative to Scene.source_dir
    values: tuple[tuple[str, SceneValue], ...] = ()  # the fields written
    span: Span = NO_SPAN

    @property
    def is_file(self) -> bool:
        return self.source not in ENVIRONMENT_SOURCES

    def get(self, name: str) -> SceneValue:
        for written, value in self.values:
            if written == name:
                return value
        spec = environment_field(name)
        assert spec is not None, f"an environment has no field {name}"
        return SceneValue(spec.default)


@dataclass(frozen=True)
class Scene:
    name: str
    lights: tuple[Light, ...] = ()
    ambient: SceneValue = SceneValue((0.0, 0.0, 0.0))  # linear RGB; 0: no ambient term
    camera: str = "perspective"  # a CAMERAS key
    mesh: Mesh = field(default_factory=Mesh)
    output: SceneOutput = field(default_factory=SceneOutput)
    span: Span = NO_SPAN
    source_dir: str | None = None  # where a mesh or environment path is relative to
    environment: Environment | None = None  # image-based light, for pbr materials
    exposure: SceneValue = SceneValue((0.0,))  # stops; 0 (constant): no exposure term

    def kinds(self) -> tuple[str, ...]:
        """The light kinds present, in LIGHT_KINDS's order."""
        present = {light.kind for light in self.lights}
        return tuple(kind for kind in LIGHT_KINDS if kind in present)
