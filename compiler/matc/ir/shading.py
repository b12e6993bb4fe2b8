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

# blend mode -> (takes a cutoff argument, the default cutoff)
BLEND_MODES: dict[str, tuple[bool, float]] = {
    "opaque": (False, 0.0),
    "masked": (True, 0.5),
    "translucent": (False, 0.0),
}
DEFAULT_BLEND = "opaque"
