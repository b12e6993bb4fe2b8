"""MaterialX's surface shaders on `.mat`'s shading model, one table: each
shader's inputs that `matc import` reads, and each `blinn_phong` output field
as a `.mat` expression over them (`{base_color}` stands for what the input is
connected to, or its value, or its definition's default). An approximation,
documented in docs/materialx.md: a physically based shader has no exact
Blinn-Phong equivalent; once `.mat` has a PBR model, these map onto it.

    <standard_surface> base 1, base_color (1, 0, 0), metalness 0, specular_roughness 0.2
      ->  color = base_color * base * (1 - metalness)
          specular = lerp(specular_color * specular * 0.04, base_color * base, metalness)
          shininess = 2 / max(power(specular_roughness, 4), 0.0001) - 2

Common to all three:
- diffuse colour: the base colour, less what metal takes (a metal has no diffuse);
- specular colour: 0.04 (the reflectance of a dielectric of IOR 1.5, times the
  shader's specular weight) for a dielectric, the base colour for a metal;
- shininess: the Blinn-Phong exponent of the same highlight width as the
  roughness r, with alpha = r^2: 2 / alpha^2 - 2 (r = 1 gives 0; r near 0 is
  held at 19,998);
- normal: the normal map texel behind a `normalmap` node (its `scale` through
  std/normal.mat's `normal_strength`); UsdPreviewSurface's own tangent-space
  normal in [-1, 1] is packed into a texel;
- alpha: opacity (standard_surface's is a colour: its red channel), with the
  blend mode each shader's inputs say.

Every other input of a shader is not imported: one set to anything but its
default is a diagnostic (materialx_import).
"""

from __future__ import annotations

from dataclasses import dataclass

SHININESS = "2 / max(power({r}, 4), 0.0001) - 2"
NORMAL_MAP = "normalmap"  # the MaterialX node whose `in` is a normal-map texel


@dataclass(frozen=True)
class Shader:
    """One surface shader: its fields' expressions and the inputs that decide
    the blend mode."""

    fields: tuple[tuple[str, str], ...]  # (blinn_phong field, template over inputs)
    normal: str = ""  # the input that takes a world-space normal (a normalmap's output)
    tangent_normal: str = ""  # an input that takes a tangent-space normal in [-1, 1]
    opacity: str = ""  # translucent when connected or not at its default
    cutoff: str = ""  # masked(cutoff) when above 0 (UsdPreviewSurface's opacityThreshold)
    alpha_mode: str = ""  # glTF's integer: 0 opaque, 1 masked (by `mask_cutoff`), 2 blend
    mask_cutoff: str = ""
    # Inputs read at their default only (a value set is a diagnostic): switches.
    at_default: tuple[str, ...] = ()

    def inputs(self) -> frozenset[str]:
        """Every input this entry reads."""
        read = {self.normal, self.tangent_normal, self.opacity, self.cutoff}
        read |= {self.alpha_mode, self.mask_cutoff, *self.at_default}
        for _, template in self.fields:
            read |= {part.split("}")[0] for part in template.split("{")[1:]}
        return frozenset(read - {""})


SHADERS: dict[str, Shader] = {
    "standard_surface": Shader(
        fields=(
            ("color", "{base_color} * {base} * (1 - {metalness})"),
            (
                "specular",
                "lerp({specular_color} * {specular} * 0.04, {base_color} * {base}, {metalness})",
            ),
            ("shininess", SHININESS.format(r="{specular_roughness}")),
            ("alpha", "{opacity}.r"),
        ),
        normal="normal",
        opacity="opacity",
    ),
    # The metallic workflow (useSpecularWorkflow 0, the default) only.
    "UsdPreviewSurface": Shader(
        fields=(
            ("color", "{diffuseColor} * (1 - {metallic})"),
            ("specular", "lerp(vec3(0.04), {diffuseColor}, {metallic})"),
            ("shininess", SHININESS.format(r="{roughness}")),
            ("alpha", "{opacity}"),
        ),
        tangent_normal="normal",
        opacity="opacity",
        cutoff="opacityThreshold",
        at_default=("useSpecularWorkflow",),
    ),
    "gltf_pbr": Shader(
        fields=(
            ("color", "{base_color} * (1 - {metallic})"),
            ("specular", "lerp(vec3(0.04), {base_color}, {metallic})"),
            ("shininess", SHININESS.format(r="{roughness}")),
            ("alpha", "{alpha}"),
        ),
        normal="normal",
        alpha_mode="alpha_mode",
        mask_cutoff="alpha_cutoff",
    ),
}
