"""MaterialX's surface shaders on `.mat`'s shading models, one table: each
shader's `.mat` model, and each of its output fields as a `.mat` expression
over the shader's inputs (`{base_color}` stands for what the input is
connected to, or its value, or its definition's default). docs/materialx.md
has the table as prose.

    <standard_surface> base 0.5, base_color (1, 0, 0), metalness 1
      ->  shading pbr
          output { base_color = vec3(0.5, 0, 0)  metallic = 1  roughness = 0.2 ... }

The physically based shaders go onto `pbr` (glTF 2.0's metallic-roughness
model): gltf_pbr input for input, as `--target mtlx` writes it
(materialx_export_surface), UsdPreviewSurface's metallic workflow likewise,
and the base layers of standard_surface, open_pbr_surface (OpenPBR) and
disney_principled (their base weight times colour, metalness, specular
roughness, weight and IOR, emission, opacity); a lobe pbr has not (coat,
sheen or fuzz, subsurface, transmission, thin film, a specular tint or
anisotropy: each shader's `lobes`) is dropped with a warning (W005) naming the
input where it is set; another input read nowhere (UsdPreviewSurface's specular
workflow) is E044. surface_unlit goes onto `unlit`. A world-space normal is
imported from a `normalmap` node, as the texel it reads (with its `scale`
through std/normal.mat's `normal_strength`); UsdPreviewSurface's own
tangent-space normal in [-1, 1] is packed into a texel.
"""

from __future__ import annotations

from dataclasses import dataclass

NORMAL_MAP = "normalmap"  # the MaterialX node whose `in` is a normal-map texel


@dataclass(frozen=True)
class Shader:
    """One surface shader: its model, its fields' expressions and the inputs
    that decide the blend mode and the normal."""

    shading: str
    fields: tuple[tuple[str, str], ...]  # (the model's field, template over inputs)
    normal: str = ""  # the input that takes a world-space normal (a normalmap's output)
    tangent_normal: str = ""  # an input that takes a tangent-space normal in [-1, 1]
    opacity: str = ""  # translucent when connected or not at its default
    cutoff: str = ""  # masked(cutoff) when above 0 (UsdPreviewSurface's opacityThreshold)
    alpha_mode: str = ""  # glTF's integer: 0 opaque, 1 masked (by `mask_cutoff`), 2 blend
    mask_cutoff: str = ""
    # Inputs read at their default only (a value set is a diagnostic): switches.
    at_default: tuple[str, ...] = ()
    # (input name or prefix, the lobe): inputs of a lobe pbr has not, dropped
    # with W005 where set (E044 is for any other input not read).
    lobes: tuple[tuple[str, str], ...] = ()

    def lobe(self, name: str) -> str:
        """The lobe pbr lacks that input `name` belongs to; "" for none."""
        return next((lobe for prefix, lobe in self.lobes if name.startswith(prefix)), "")

    def inputs(self) -> frozenset[str]:
        """Every input this entry reads."""
        read = {self.normal, self.tangent_normal, self.opacity, self.cutoff}
        read |= {self.alpha_mode, self.mask_cutoff, *self.at_default}
        for _, template in self.fields:
            read |= set(template_inputs(template))
        return frozenset(read - {""})


def template_inputs(template: str) -> list[str]:
    """The inputs a template names, in order: `{a} * {b}` -> [a, b]."""
    return [part.split("}")[0] for part in template.split("{")[1:]]


SHADERS: dict[str, Shader] = {
    "gltf_pbr": Shader(
        "pbr",
        fields=(
            ("base_color", "{base_color}"),
            ("metallic", "{metallic}"),
            ("roughness", "{roughness}"),
            ("occlusion", "{occlusion}"),
            ("emissive", "{emissive} * {emissive_strength}"),
            ("specular", "{specular}"),
            ("ior", "{ior}"),
            ("alpha", "{alpha}"),
        ),
        normal="normal",
        alpha_mode="alpha_mode",
        mask_cutoff="alpha_cutoff",
        lobes=(
            ("clearcoat", "coat"),
            ("sheen", "sheen"),
            ("transmission", "transmission"),
            ("thickness", "transmission"),
            ("attenuation", "transmission"),
            ("dispersion", "transmission"),
            ("iridescence", "thin film"),
            ("specular_color", "specular tint"),
            ("anisotropy", "anisotropy"),
            ("tangent", "anisotropy"),
        ),
    ),
    "standard_surface": Shader(
        "pbr",
        fields=(
            ("base_color", "{base_color} * {base}"),
            ("metallic", "{metalness}"),
            ("roughness", "{specular_roughness}"),
            ("specular", "{specular}"),
            ("ior", "{specular_IOR}"),
            ("emissive", "{emission_color} * {emission}"),
            ("alpha", "{opacity}.r"),
        ),
        normal="normal",
        opacity="opacity",
        lobes=(
            ("coat", "coat"),
            ("sheen", "sheen"),
            ("subsurface", "subsurface"),
            ("transmission", "transmission"),
            ("thin_film", "thin film"),
            ("thin_walled", "thin-walled"),
            ("specular_color", "specular tint"),
            ("specular_anisotropy", "anisotropy"),
            ("specular_rotation", "anisotropy"),
            ("tangent", "anisotropy"),
            ("diffuse_roughness", "rough (Oren-Nayar) diffuse"),
        ),
    ),
    # OpenPBR 1.1's base layer. Emission as MaterialX's own graph of the node
    # computes it (emission_color x emission_luminance, in nits, unscaled).
    "open_pbr_surface": Shader(
        "pbr",
        fields=(
            ("base_color", "{base_color} * {base_weight}"),
            ("metallic", "{base_metalness}"),
            ("roughness", "{specular_roughness}"),
            ("specular", "{specular_weight}"),
            ("ior", "{specular_ior}"),
            ("emissive", "{emission_color} * {emission_luminance}"),
            ("alpha", "{geometry_opacity}"),
        ),
        normal="geometry_normal",
        opacity="geometry_opacity",
        lobes=(
            ("coat", "coat"),
            ("geometry_coat", "coat"),
            ("fuzz", "fuzz"),
            ("subsurface", "subsurface"),
            ("transmission", "transmission"),
            ("thin_film", "thin film"),
            ("geometry_thin_walled", "thin-walled"),
            ("specular_color", "specular tint"),
            ("specular_roughness_anisotropy", "anisotropy"),
            ("geometry_tangent", "anisotropy"),
            ("base_diffuse_roughness", "rough (Oren-Nayar) diffuse"),
        ),
    ),
    # Disney's 2012 BRDF: its f0 is 0.08 x specular, pbr's 0.04 x specular at
    # ior 1.5, so specular doubles (f90 then 2 x specular, Disney's 1: equal at
    # the default 0.5); its ior is the transmission's.
    "disney_principled": Shader(
        "pbr",
        fields=(
            ("base_color", "{baseColor}"),
            ("metallic", "{metallic}"),
            ("roughness", "{roughness}"),
            ("specular", "{specular} * 2"),
        ),
        lobes=(
            ("subsurface", "subsurface"),
            ("sheen", "sheen"),
            ("clearcoat", "coat"),
            ("specTrans", "transmission"),
            ("ior", "transmission"),
            ("specularTint", "specular tint"),
            ("anisotropic", "anisotropy"),
        ),
    ),
    # The metallic workflow (useSpecularWorkflow 0, the default) only.
    "UsdPreviewSurface": Shader(
        "pbr",
        fields=(
            ("base_color", "{diffuseColor}"),
            ("metallic", "{metallic}"),
            ("roughness", "{roughness}"),
            ("occlusion", "{occlusion}"),
            ("emissive", "{emissiveColor}"),
            ("ior", "{ior}"),
            ("alpha", "{opacity}"),
        ),
        tangent_normal="normal",
        opacity="opacity",
        cutoff="opacityThreshold",
        at_default=("useSpecularWorkflow",),
        lobes=(("clearcoat", "coat"),),
    ),
    "surface_unlit": Shader(
        "unlit",
        fields=(("color", "{emission_color} * {emission}"), ("alpha", "{opacity}")),
        opacity="opacity",
    ),
}
