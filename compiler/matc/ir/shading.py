"""The main node: each shading model's output fields, and the blend modes.

One table, read by the checker (which fields exist, their types), the passes
(which fields a scene can do without), every backend and the docs.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class OutputField:
    name: str
    width: int  # how many components the shading reads (the rest of a wider value is cut)
    accepts: int  # the widest value it takes (wider components are ignored)
    default: tuple[float, ...]
    doc: str
    # (low, high): the shading clamps each component into it, and NaN counts as
    # low; None: the model has its own rule (blinn_phong's, docs/language.md)
    clamp: tuple[float, float] | None = None


@dataclass(frozen=True)
class ShadingModel:
    name: str
    doc: str
    fields: tuple[OutputField, ...]
    # The view vector is read only where this field is bound; None: whenever lit.
    view_field: str | None = None

    def field(self, name: str) -> OutputField | None:
        return next((f for f in self.fields if f.name == name), None)


_COLOR = OutputField(
    "color",
    3,
    4,
    (0.8, 0.8, 0.8, 1.0),
    "diffuse colour (RGB; A is not used: alpha comes from `alpha`)",
)
_ALPHA = OutputField(
    "alpha", 1, 1, (1.0,), "coverage: cut against the cutoff (masked) or blended (translucent)"
)
_NORMAL = OutputField(
    "normal",
    3,
    4,
    (0.5, 0.5, 1.0),
    "tangent-space normal-map texel in [0, 1], unpacked as 2x - 1 and "
    "normalised; unbound: the mesh normal",
)
_INF = float("inf")

# glTF 2.0's metallic-roughness material (defaults as its core gives them), with
# KHR_materials_specular's factor and KHR_materials_ior's index for dielectrics.
_PBR_FIELDS = (
    OutputField(
        "base_color",
        3,
        4,
        (1.0, 1.0, 1.0),
        "linear base colour (RGB; A is not used: alpha comes from `alpha`): the diffuse "
        "albedo of a dielectric, the specular colour (f0) of a metal",
        (0.0, 1.0),
    ),
    OutputField(
        "metallic", 1, 1, (1.0,), "0: dielectric, 1: metal; between, a linear blend", (0.0, 1.0)
    ),
    OutputField(
        "roughness",
        1,
        1,
        (1.0,),
        "perceptual roughness; the GGX width is its square, clamped from below (see the "
        "pbr model's edges)",
        (0.0, 1.0),
    ),
    _NORMAL,
    OutputField(
        "occlusion", 1, 1, (1.0,), "ambient occlusion: scales the ambient light only", (0.0, 1.0)
    ),
    OutputField(
        "emissive", 3, 4, (0.0, 0.0, 0.0), "linear emitted radiance, added unlit", (0.0, _INF)
    ),
    _ALPHA,
    OutputField(
        "specular",
        1,
        1,
        (1.0,),
        "KHR_materials_specular's factor: scales a dielectric's f0 and f90 (0: no "
        "reflection, only diffuse); metals ignore it",
        (0.0, 1.0),
    ),
    OutputField(
        "ior",
        1,
        1,
        (1.5,),
        "KHR_materials_ior: a dielectric's index of refraction, f0 = ((ior - 1) / "
        "(ior + 1))^2 (1.5: 0.04); metals ignore it",
        (1.0, _INF),
    ),
)

SHADING_MODELS: dict[str, ShadingModel] = {
    "blinn_phong": ShadingModel(
        "blinn_phong",
        "Blinn-Phong: ambient + diffuse + specular from one directional light, computed in "
        "tangent space when `normal` is bound and in eye space otherwise.",
        (
            _COLOR,
            OutputField(
                "specular",
                3,
                4,
                (0.0, 0.0, 0.0),
                "specular colour (RGB; a vec4's A is ignored); 0 leaves the term out",
            ),
            OutputField(
                "shininess", 1, 1, (32.0,), "Blinn-Phong exponent; negative values count as 0"
            ),
            _NORMAL,
            _ALPHA,
        ),
        view_field="specular",
    ),
    "unlit": ShadingModel(
        "unlit",
        "No lighting: the colour is written as it is.",
        (_COLOR, _ALPHA),
    ),
    "pbr": ShadingModel(
        "pbr",
        "Physically based (glTF 2.0 metallic-roughness): GGX specular with height-correlated "
        "Smith visibility and Schlick Fresnel, Lambert diffuse weighted by what the lobe leaves, "
        "energy compensation for multiple scattering; one directional light and a uniform "
        "ambient environment (split-sum), in tangent space when `normal` is bound, eye space "
        "otherwise.",
        _PBR_FIELDS,
    ),
}

DEFAULT_SHADING = "blinn_phong"

# pbr's output stage, written `shading pbr(OPTION, ...)`: at most one tone map and
# one encoding (docs/language.md, "The output stage"; the numbers are
# matc.reference.colour's). Without either the colour is written as stored.
TONEMAPS: dict[str, str] = {
    "aces": "Stephen Hill's fit of ACES (RRT + sRGB ODT), as glTF-Sample-Viewer's",
    "neutral": "Khronos PBR Neutral: colours below 0.76 pass, highlights roll off to 1",
}
ENCODINGS: dict[str, str] = {
    "srgb": "sRGB's piecewise curve (12.92 x below 0.0031308, else 1.055 x^(1/2.4) - 0.055)",
}
OUTPUT_STAGE_MODELS = ("pbr",)  # the models that take the options


@dataclass(frozen=True)
class OutputStage:
    """What the shader does to the lit colour before it writes it."""

    tonemap: str | None = None  # a TONEMAPS key; None: none
    encoding: str | None = None  # an ENCODINGS key; None: linear

    @property
    def active(self) -> bool:
        return self.tonemap is not None or self.encoding is not None

    @property
    def options(self) -> tuple[str, ...]:
        """As `shading pbr(...)` writes them: the tone map, then the encoding."""
        return tuple(o for o in (self.tonemap, self.encoding) if o is not None)

    def title(self) -> str:
        """The shaders' comment over the stage's function."""
        return (
            f"// ---- Output stage: {self.tonemap or 'no'} tone map, {self.encoding or 'linear'}"
            ' output (docs/language.md, "The output stage") ----'
        )


# blend mode -> (takes a cutoff argument, the default cutoff)
BLEND_MODES: dict[str, tuple[bool, float]] = {
    "opaque": (False, 0.0),
    "masked": (True, 0.5),
    "translucent": (False, 0.0),
}
DEFAULT_BLEND = "opaque"
