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


@dataclass(frozen=True)
class ShadingModel:
    name: str
    doc: str
    fields: tuple[OutputField, ...]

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
            OutputField(
                "normal",
                3,
                4,
                (0.5, 0.5, 1.0),
                "tangent-space normal-map texel in [0, 1], unpacked as 2x - 1 and "
                "normalised; unbound: the mesh normal",
            ),
            _ALPHA,
        ),
    ),
    "unlit": ShadingModel(
        "unlit",
        "No lighting: the colour is written as it is.",
        (_COLOR, _ALPHA),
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
