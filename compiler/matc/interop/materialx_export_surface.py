"""How each shading model's main node is written as a MaterialX surface shader
(`matc build --target mtlx`): one table, `SURFACES`, of the shader node each
model becomes and where each of its inputs comes from. The conversions are
written as MaterialX nodes in the material's nodegraph by
matc.interop.materialx_export; this module holds only the data.

blinn_phong -> standard_surface (an approximation, documented in docs/materialx.md):
- base = 1 and base_color <- color: standard_surface's diffuse is base * base_color
  (its default base is 0.8), Blinn-Phong's is the colour.
- specular_color <- specular, specular = 1: the specular tint; standard_surface
  adds Fresnel (specular_IOR 1.5), which Blinn-Phong has not.
- specular_roughness <- shininess, where specular is bound: the Beckmann slope
  alpha that matches the Blinn-Phong exponent n is sqrt(2 / (n + 2)) (Walter et
  al. 2007), and standard_surface's roughness r has alpha = r^2, so
  r = (2 / (max(n, 0) + 2))^(1/4) (negative exponents count as 0, as in `.mat`):
  n = 32 gives r = 0.49.
- normal <- normalmap(normal): the tangent-space texel in [0, 1], unpacked and
  turned to world space as the main node does; unbound, the mesh normal (MaterialX's
  default).
- opacity <- alpha where the blend reads it: translucent as it is, masked as
  ifgreatereq(alpha, cutoff, 1, 0) (MaterialX's surfaces have no cutoff); opaque
  writes none.
unlit -> surface_unlit: emission_color <- color, emission = 1, opacity as above.
pbr -> gltf_pbr: the fields are glTF's metallic-roughness ones, named as gltf_pbr
names its inputs (base_color, metallic, roughness, occlusion, emissive, specular,
ior); normal and alpha as above, and alpha_mode 1 (mask) or 2 (blend) by the blend.

A shading model without an entry is E040 at the material's name.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Conversion(Enum):
    """What turns a `.mat` field's value into the shader input's."""

    AS_IS = "as it is (promoted or cut to the input's type)"
    ROUGHNESS = "(2 / (max(n, 0) + 2))^(1/4): a Blinn-Phong exponent as a roughness"
    NORMAL_MAP = "normalmap: a tangent-space texel in [0, 1] as a world-space normal"
    COVERAGE = "alpha; masked: ifgreatereq(alpha, cutoff, 1, 0)"


@dataclass(frozen=True)
class SurfaceInput:
    name: str  # the shader node's input
    type: str  # its MaterialX type
    field: str = ""  # the `.mat` output field it is made from; "" for `value`
    value: tuple[float, ...] = ()  # a fixed value, written whatever the material
    conversion: Conversion = Conversion.AS_IS
    blends: tuple[str, ...] = ()  # written only under these blend modes; () under all
    needs: str = ""  # written only where this field is bound (it has no effect without)


@dataclass(frozen=True)
class Surface:
    node: str  # the MaterialX surface shader node (its type is surfaceshader)
    inputs: tuple[SurfaceInput, ...]


_SEEN_THROUGH = ("masked", "translucent")  # the blend modes that read alpha

SURFACES: dict[str, Surface] = {
    "blinn_phong": Surface(
        "standard_surface",
        (
            SurfaceInput("base", "float", value=(1.0,)),
            SurfaceInput("base_color", "color3", "color"),
            SurfaceInput("specular", "float", value=(1.0,)),
            SurfaceInput("specular_color", "color3", "specular"),
            SurfaceInput(
                "specular_roughness",
                "float",
                "shininess",
                conversion=Conversion.ROUGHNESS,
                needs="specular",
            ),
            SurfaceInput("normal", "vector3", "normal", conversion=Conversion.NORMAL_MAP),
            SurfaceInput(
                "opacity", "color3", "alpha", conversion=Conversion.COVERAGE, blends=_SEEN_THROUGH
            ),
        ),
    ),
    "pbr": Surface(
        "gltf_pbr",
        (
            SurfaceInput("base_color", "color3", "base_color"),
            SurfaceInput("metallic", "float", "metallic"),
            SurfaceInput("roughness", "float", "roughness"),
            SurfaceInput("normal", "vector3", "normal", conversion=Conversion.NORMAL_MAP),
            SurfaceInput("occlusion", "float", "occlusion"),
            SurfaceInput("emissive", "color3", "emissive"),
            SurfaceInput("specular", "float", "specular"),
            SurfaceInput("ior", "float", "ior"),
            SurfaceInput(
                "alpha", "float", "alpha", conversion=Conversion.COVERAGE, blends=_SEEN_THROUGH
            ),
            SurfaceInput("alpha_mode", "integer", value=(1.0,), blends=("masked",)),
            SurfaceInput("alpha_mode", "integer", value=(2.0,), blends=("translucent",)),
        ),
    ),
    "unlit": Surface(
        "surface_unlit",
        (
            SurfaceInput("emission", "float", value=(1.0,)),
            SurfaceInput("emission_color", "color3", "color"),
            SurfaceInput(
                "opacity", "float", "alpha", conversion=Conversion.COVERAGE, blends=_SEEN_THROUGH
            ),
        ),
    ),
}
