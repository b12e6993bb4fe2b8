"""The float64 reference of a whole material: every node, then the main node.

`evaluate.py` gives the value of one node from its arguments; this module runs
a lean `TypedMaterial` (what `driver.compile_source` builds and the backends
read) over a batch of fragments and shades it exactly as the generated
fragment shader does (`backends/glsl.py`): the same field defaults and cuts,
the same normal unpack, the same `matc_normalize_or` fallbacks, the same
Blinn-Phong (or pbr: `reference/pbr.py`, in float64 without the float32
range), masked discard, translucent alpha and final saturate. Only the
precision differs: numpy float64 here, float32 on the GPU, so the two agree
to rounding (`tests/test_reference.py` measures by how much). The range is
float32's: every node value and every step of the lighting that would round to
+-inf in 32 bits is +-inf (`float32_range`), so overflow, and the NaN that
inf - inf or 0 * inf makes of it, happen where the GPU's do. Not emulated:
subnormals a GPU flushes to 0, and what GLSL leaves undefined for NaN inputs
(min, max, clamp, comparisons, texture coordinates), where numpy's rules
(NaN propagates through min and max) are used.

Inputs are per-fragment arrays with the component axis last:

    fragments = Fragments(texcoord=uv, normal=n, light_dir=l, view_dir=v)
    rgba, kept = shade(build.material, fragments, Scene(textures=images))

`normal`, `light_dir` and `view_dir` are what the fragment shader receives,
before it normalises them, in the space the material's shader uses: eye space
(`Normal`, the `LightDirStatic` uniform, `ViewDir`) when no normal map is
bound, tangent space (`LightDirStaticTan`, `ViewDirTan`) when one is; a vector
the material does not read is ignored.

Textures are sampled as GL_LINEAR with GL_REPEAT at mip level 0, the full
resolution image (`sample_bilinear`). The node library promises trilinear
filtering with mipmaps; level 0 is what a renderer samples where the texture is
magnified or seen head-on, and it is what `tests/fragment_harness.py` makes the
GPU sample, so reference and GPU read the same texels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from matc import ir
from matc.evaluate import apply
from matc.ir import nodes
from matc.ir.nodes import BY_NAME
from matc.ir.shading import SHADING_MODELS, OutputStage
from matc.ir.texture import colour_spaces, options_of, sample
from matc.ir.types import FLOAT32_MIN_NORMAL, FloatArray, promote_array
from matc.reference import colour, pbr
from matc.scene import UNSET

if TYPE_CHECKING:  # a written scene is shaded by matc.reference.lights, loaded then
    from matc.ir.scene import Scene as WrittenScene

BoolArray = npt.NDArray[np.bool_]
# A texture as given: float in [0, 1], or 8-bit (read as x / 255, as GL does).
Image = npt.NDArray[np.float64] | npt.NDArray[np.float32] | npt.NDArray[np.uint8]

# matc_normalize_or: a vector whose squared length is at most this is "zero".
NORMALIZE_THRESHOLD = 1.0e-15  # on the largest component
FLAT_NORMAL = (0.0, 0.0, 1.0)
# matc_unpack_normal: an unpacked normal-map texel whose largest component is at
# most this is "zero" and gives FLAT_NORMAL. An 8-bit channel unpacks to
# (2k - 255) / 255: +-1/255 for 127 and 128, then +-3/255. Filtering between 127
# and 128 reads either of them where a filter rounds to 8 bits (llvmpipe does),
# or anything between where it keeps float weights; 2^-7 (1.99/255) lies a
# whole step from both +-1/255 and 3/255, so every such texel and blend, whose
# direction is rounding noise, is flat on every filter, and any other texel is
# normalised. (A stored unit normal has a component of at least 1/sqrt(3).)
NORMAL_MAP_ZERO = 2.0**-7


@dataclass(frozen=True)
class Fragments:
    """Per-fragment inputs, each (N, k) float64: what the fragment shader's
    varyings (and, in eye space, the light uniform) hold for each fragment.
    A GPU receives them as float32: to compare, round them to float32 first,
    so that both sides shade the very same numbers."""

    texcoord: FloatArray  # (N, 2): TexCoord
    normal: FloatArray  # (N, 3): Normal, eye space (used when no normal map is bound)
    light_dir: FloatArray  # (N, 3): LightDirStatic (eye space) or LightDirStaticTan
    view_dir: FloatArray  # (N, 3): ViewDir (eye space) or ViewDirTan
    # In a written scene (Scene.scene) everything is eye space: the shaded
    # point's position (EyePosition: point and spot lights read it; view_dir is
    # then -position under a perspective camera) and, for a normal map, what
    # its tangent frame is made of: the mesh's tangent (Tangent: xyz and the
    # bitangent's sign in w), or without mesh tangents the screen-space
    # derivatives dFdx(p), dFdy(p), dFdx(uv), dFdy(uv) side by side.
    position: FloatArray | None = None  # (N, 3)
    tangent: FloatArray | None = None  # (N, 4)
    derivatives: FloatArray | None = None  # (N, 10)

    def __post_init__(self) -> None:
        count = self.texcoord.shape[0]
        widths = {"texcoord": 2, "normal": 3, "light_dir": 3, "view_dir": 3}
        optional = {"position": 3, "tangent": 4, "derivatives": 10}
        for name, width in (*widths.items(), *optional.items()):
            value = getattr(self, name)
            if (value is not None or name in widths) and value.shape != (count, width):
                raise ValueError(f"{name} has shape {value.shape}, want {(count, width)}")

    @property
    def count(self) -> int:
        return int(self.texcoord.shape[0])

    @staticmethod
    def make(
        count: int,
        texcoord: npt.ArrayLike | None = None,
        normal: npt.ArrayLike | None = None,
        light_dir: npt.ArrayLike | None = None,
        view_dir: npt.ArrayLike | None = None,
        position: npt.ArrayLike | None = None,
        tangent: npt.ArrayLike | None = None,
        derivatives: npt.ArrayLike | None = None,
    ) -> Fragments:
        """Fragments from whatever is given, broadcast to `count` rows; the
        rest take the quad's values: uv 0, normal, light and view along +z,
        tangent +x (sign +1), derivatives 0, and no position unless one is
        given (then view_dir defaults to -position: towards a perspective
        camera's eye)."""

        def rows(value: npt.ArrayLike | None, default: tuple[float, ...]) -> FloatArray:
            array = np.asarray(default if value is None else value, dtype=np.float64)
            return np.array(np.broadcast_to(array, (count, len(default))), dtype=np.float64)

        eye = None if position is None else rows(position, (0.0, 0.0, 0.0))
        if view_dir is None and eye is not None:
            view_dir = -eye
        return Fragments(
            rows(texcoord, (0.0, 0.0)),
            rows(normal, FLAT_NORMAL),
            rows(light_dir, FLAT_NORMAL),
            rows(view_dir, FLAT_NORMAL),
            eye,
            rows(tangent, (1.0, 0.0, 0.0, 1.0)),
            rows(derivatives, (0.0,) * 10),
        )


if TYPE_CHECKING:  # a scene's environment, bound by the host (matc.reference.image_light)
    from matc.environment import Prefiltered
    from matc.reference.image_light import ImageLight


@dataclass
class Scene:
    """What the host sets: the light uniforms (defaults as the shader declares
    them: matc.scene.UNSET), param overrides by their .mat name, and the images
    by their path as written in the .mat file (node.attr). An image is (H, W, 4)
    RGBA with row 0 at the bottom (v = 0), the first row GL uploads; float in
    [0, 1] or uint8.

    `scene`, a written scene (`scene NAME { ... }`, matc.ir.scene.Scene), shades
    the material in its lights, ambient, camera and output instead of the
    seed's light (whose three uniforms are then unused): `matc.reference.lights`.
    A dynamic field's value is the one written; to shade it at another, pass a
    scene with that value (dataclasses.replace)."""

    light_color: tuple[float, float, float] = UNSET.light.color
    diffuse_intensity: float = UNSET.light.diffuse
    ambient_intensity: float = UNSET.ambient.intensity
    params: dict[str, tuple[float, ...]] = field(default_factory=dict)
    textures: dict[str, Image] = field(default_factory=dict)
    scene: WrittenScene | None = None
    # A written scene's environment as the host binds it (matc.reference.image_light):
    # the prefiltered data the build made (None: matc.environment's defaults) and
    # EnvironmentMatrix, eye space to environment space (None: the identity view's).
    environment: Prefiltered | None = None
    environment_matrix: FloatArray | None = None


def image_as_float(image: Image) -> FloatArray:
    """An image's texels as float64 in [0, 1] (8-bit: x / 255, as UNORM reads)."""
    if image.dtype == np.uint8:
        return np.asarray(image, dtype=np.float64) / 255.0
    return np.asarray(image, dtype=np.float64)


def sample_bilinear(image: Image, uv: FloatArray) -> FloatArray:
    """`texture(sampler, uv)` at mip level 0 with GL_LINEAR and GL_REPEAT.

    Texel i of a row covers [i, i + 1) / W, its centre at (i + 0.5) / W; a
    coordinate u reads texels floor(u W - 0.5) and the next, wrapped with a
    floor-mod, weighted by the fraction of u W - 0.5. Written as two lerps,
    a + f (b - a), as GPUs filter, so a constant region reads back exactly.
    GL leaves non-finite coordinates undefined; here they read NaN."""
    texels = image_as_float(image)
    if texels.ndim != 3 or texels.shape[2] != 4:
        raise ValueError(f"an image is (H, W, 4), not {texels.shape}")
    height, width = texels.shape[:2]
    finite: BoolArray = np.asarray(np.isfinite(uv).all(axis=-1))
    safe = np.where(finite[..., None], uv, 0.0)
    x = safe[..., 0] * width - 0.5
    y = safe[..., 1] * height - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    i0 = np.mod(x0, width).astype(np.intp)
    j0 = np.mod(y0, height).astype(np.intp)
    i1, j1 = (i0 + 1) % width, (j0 + 1) % height
    bottom = _lerp(texels[j0, i0], texels[j0, i1], fx)
    top = _lerp(texels[j1, i0], texels[j1, i1], fx)
    result = _lerp(bottom, top, fy)
    return np.where(finite[..., None], result, np.nan)


def _lerp(a: FloatArray, b: FloatArray, t: FloatArray) -> FloatArray:
    result: FloatArray = a + t * (b - a)
    return result


def evaluate_nodes(
    material: ir.TypedMaterial, fragments: Fragments, scene: Scene | None = None
) -> list[FloatArray]:
    """Every node's value for every fragment, (N, width) each, in node order,
    in float64 with the float32 range (`float32_range`)."""
    scene = scene or Scene()
    count = fragments.count
    values: list[FloatArray] = []
    spaces = colour_spaces(material.ir)  # each texture's (T: matc.ir.texture's options)
    for index, node in enumerate(material.ir.nodes):
        args = [values[a] for a in node.args]
        computed = (
            _texture_value(node, args[0], scene, spaces[index])
            if index in spaces
            else _node_value(node, args, fragments, scene)
        )
        value = float32_range(computed)
        values.append(np.array(np.broadcast_to(value, (count, node.width)), dtype=np.float64))
    return values


def _texture_value(node: ir.Node, uv: FloatArray, scene: Scene, space: str) -> FloatArray:
    """A texture call with its options (matc.ir.texture.sample); a missing
    image reads the call's default, as the host's 1x1 texture does."""
    options = options_of(node)
    image = scene.textures.get(node.attr)
    if image is None and options.default is not None:
        image = np.array(options.default, dtype=np.float64).reshape(1, 1, 4)
    if image is None:
        raise KeyError(f"the scene has no image for {node.attr!r}")
    texels = image_as_float(image)
    if texels.ndim != 3 or texels.shape[2] != 4:
        raise ValueError(f"an image is (H, W, 4), not {texels.shape}")
    return sample(texels, promote_array(uv, 2), options, space)


def _node_value(
    node: ir.Node, args: Sequence[FloatArray], fragments: Fragments, scene: Scene
) -> FloatArray:
    if node.op == ir.PARAM:
        value = scene.params.get(node.attr, node.value)
        array = np.asarray(value, dtype=np.float64).reshape(-1)
        if array.shape != (node.width,):
            raise ValueError(f"param {node.attr} takes {node.width} components, not {array.size}")
        return array
    if node.op == ir.TEXCOORD:
        return fragments.texcoord
    if node.op == ir.TEXTURE:
        image = scene.textures.get(node.attr)
        if image is None:
            raise KeyError(f"the scene has no image for {node.attr!r}")
        return sample_bilinear(image, promote_array(args[0], 2))
    computed = apply(node, args)
    if computed is None:
        raise ValueError(f"node {node.op!r} has no reference value")
    return computed


def field_values(
    material: ir.TypedMaterial, values: Sequence[FloatArray], count: int
) -> dict[str, FloatArray]:
    """Each main-node field of the material's shading model, (N, width) each,
    as glsl.py reads it: its default when unbound, a wider value cut to its
    leading components, a narrower one promoted (matc.ir.types)."""
    outputs = dict(material.ir.outputs)
    fields: dict[str, FloatArray] = {}
    for spec in SHADING_MODELS[material.ir.shading].fields:
        node = outputs.get(spec.name)
        if node is None:
            value = np.array(spec.default[: spec.width], dtype=np.float64)
        elif values[node].shape[-1] >= spec.width:
            value = values[node][..., : spec.width]
        else:
            value = promote_array(values[node], spec.width)
        fields[spec.name] = np.array(np.broadcast_to(value, (count, spec.width)))
    return fields


def fields(
    material: ir.TypedMaterial, fragments: Fragments, scene: Scene | None = None
) -> dict[str, FloatArray]:
    """The main node's fields per fragment (see `field_values`)."""
    values = evaluate_nodes(material, fragments, scene)
    return field_values(material, values, fragments.count)


def float32_range(value: npt.ArrayLike) -> FloatArray:
    """The value, with what would round to +-inf in 32 bits made +-inf: float64
    precision, float32 range, so overflow happens where the GPU's does ("IEEE:
    overflow gives +-inf", nodes.py) and a chain such as s * s - s * s with
    s = 1e30 is NaN here as it is there, not 0 (the shaders keep the driver
    from simplifying it: glsl.Target)."""
    return nodes.float32_range(np.asarray(value, dtype=np.float64))


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    result: FloatArray = float32_range(np.sum(a * b, axis=-1, keepdims=True))
    return result


def normalize_or(vector: FloatArray, fallback: FloatArray) -> FloatArray:
    """matc_normalize_or: v / |v| computed after dividing by the largest
    component (so it never overflows), or `fallback` where that component's
    magnitude is at most 1e-15, or where any component is NaN (np.max is NaN
    then, as the shaders' NaN test)."""
    with np.errstate(all="ignore"):
        largest = np.max(np.abs(vector), axis=-1, keepdims=True)
        usable = largest > NORMALIZE_THRESHOLD
        unit = vector / np.where(usable, largest, 1.0)
        scaled = unit / np.sqrt(_dot(unit, unit))
    return np.where(usable, scaled, np.broadcast_to(fallback, vector.shape))


def unpack_normal(texel: FloatArray) -> FloatArray:
    """matc_unpack_normal: texel * 2 - 1, normalised; FLAT_NORMAL where the
    largest component is at most NORMAL_MAP_ZERO (or NaN)."""
    r, flat = float32_range, np.array(FLAT_NORMAL)
    with np.errstate(all="ignore"):
        unpacked = r(r(texel * 2.0) - 1.0)
        largest = np.max(np.abs(unpacked), axis=-1, keepdims=True)
        usable = largest > NORMAL_MAP_ZERO
    return np.where(usable, normalize_or(unpacked, flat), np.broadcast_to(flat, texel.shape))


def saturate(color: FloatArray) -> FloatArray:
    """matc_saturate: NaN becomes 0, then clamped to [0, 1]."""
    return np.clip(np.where(np.isnan(color), 0.0, color), 0.0, 1.0)


def blinn_phong(
    diffuse: FloatArray,
    specular: FloatArray | None,
    shininess: FloatArray | None,
    n: FloatArray,
    l: FloatArray,  # noqa: E741 - the formula's name
    v: FloatArray | None,
    scene: Scene,
) -> FloatArray:
    """glsl.py's blinn_phong: the seed's ambient (LightAmbientIntensity x
    LightColor x diffuse) plus its one light's term (`blinn_phong_direct`)."""
    r = float32_range
    light = r(scene.light_color)
    ambient_intensity, diffuse_intensity = r(scene.ambient_intensity), r(scene.diffuse_intensity)
    with np.errstate(all="ignore"):
        ambient = r(r(ambient_intensity * light) * diffuse)
        radiance = r(diffuse_intensity * light)
        return r(ambient + blinn_phong_direct(radiance, diffuse, specular, shininess, n, l, v))


def blinn_phong_direct(
    radiance: FloatArray,
    diffuse: FloatArray,
    specular: FloatArray | None,
    shininess: FloatArray | None,
    n: FloatArray,
    l: FloatArray,  # noqa: E741 - the formula's name
    v: FloatArray | None,
) -> FloatArray:
    """One light's Blinn-Phong term, radiance x (diffuse n.l + specular (n.h)^s),
    operation by operation in the shader's order (each product rounded to the
    float32 range, so it overflows where the GPU's does); without a specular
    field (no view vector) the shader leaves the highlight out, and so does
    this: radiance x diffuse x n.l."""
    r = float32_range
    with np.errstate(all="ignore"):
        n_dot_l = np.maximum(_dot(n, l), 0.0)
        if specular is None or shininess is None or v is None:
            return r(r(radiance * diffuse) * n_dot_l)
        h = normalize_or(l + v, n)  # l + v = 0: the light faces the eye
        n_dot_h = np.maximum(_dot(n, h), 0.0)
        power = BY_NAME["power"].evaluate
        assert power is not None
        raised = r(power(n_dot_h, np.maximum(shininess, 0.0)))
        # A highlight below the smallest normal float is 0, as the GPU flushes
        # it (it matters only times a huge specular: 3.4e38 * 2e-41 is 0.008).
        raised = np.where(raised < FLOAT32_MIN_NORMAL, 0.0, raised)
        highlight = np.where(n_dot_l > 0.0, raised, 0.0)
        terms = r(r(diffuse * n_dot_l) + r(specular * highlight))
        return r(radiance * terms)


def pbr_surface(main: dict[str, FloatArray]) -> pbr.Surface:
    """The pbr fields, each clamped as its OutputField says (NaN: the low end)."""
    model = SHADING_MODELS["pbr"]

    def clamped(name: str) -> FloatArray:
        spec = model.field(name)
        assert spec is not None and spec.clamp is not None, name
        return pbr.clamp_field(main[name], *spec.clamp)

    names = ("base_color", "metallic", "roughness", "specular", "ior", "occlusion", "emissive")
    return pbr.Surface(*(clamped(name) for name in names))


def pbr_lights(scene: Scene) -> pbr.Lights:
    color = np.asarray(scene.light_color, dtype=np.float64)
    return pbr.Lights(color * scene.diffuse_intensity, color * scene.ambient_intensity)


def shade(
    material: ir.TypedMaterial, fragments: Fragments, scene: Scene | None = None
) -> tuple[FloatArray, BoolArray]:
    """The fragment shader's output: RGBA (N, 4) in [0, 1] (a written scene's
    HDR output: the colour in [0, lights.HDR_MAX]), and which fragments it keeps
    (masked blend discards where alpha < cutoff; NaN alpha is kept, as the GLSL
    comparison is false; an output that keeps no alpha discards nothing and
    writes alpha 1). A discarded fragment's colour is still computed, as if it
    had been kept."""
    from matc.reference import lights  # it reads this module's pieces

    scene = scene or Scene()
    m = material.ir
    values = evaluate_nodes(material, fragments, scene)
    count = fragments.count
    main = field_values(material, values, count)
    written = scene.scene
    keeps_alpha = written is None or written.output.alpha
    alpha = main["alpha"]
    kept: BoolArray = np.ones(count, dtype=np.bool_)
    if m.blend == "masked" and keeps_alpha:
        cutoff = float(np.float32(m.cutoff or 0.0))  # the shader's literal is 32-bit
        with np.errstate(invalid="ignore"):
            kept = ~(alpha[:, 0] < cutoff)
    out_alpha = alpha if m.blend == "translucent" and keeps_alpha else np.ones((count, 1))
    if m.shading == "unlit":
        lit = main["color"]
    elif written is not None:
        lit = lights.shade_scene(m, main, fragments, written, _image_light(m, written, scene))
    else:
        lit = _shade_seed(m, main, fragments, scene)
    if written is not None:
        lit = lights.exposed(lit, written)
    stage = output_stage(m, written)
    lit = colour.output_stage(lit, stage.tonemap, stage.encoding)
    if written is not None:
        return lights.finish(lit, out_alpha, written), kept
    return saturate(np.concatenate([lit, out_alpha], axis=-1)), kept


def _image_light(m: ir.Material, written: WrittenScene, host: Scene) -> ImageLight | None:
    if m.shading != "pbr" or written.environment is None:
        return None
    from matc.reference.image_light import image_light

    return image_light(written, host.environment, host.environment_matrix)


def output_stage(material: ir.Material, scene: WrittenScene | None) -> OutputStage:
    """The stage the shaders write: a written scene's (`output = ldr(...)`) for
    every material drawn in it, else a pbr material's own (`shading pbr(...)`),
    else none (Blinn-Phong and unlit: as stored)."""
    if scene is not None and scene.output.stage.active:
        return scene.output.stage
    return material.output_stage if material.shading == "pbr" else OutputStage()


def reads_view(material: ir.Material) -> bool:
    """Whether the lighting reads a view vector, as shader_interface.plan_interface
    decides: pbr always, Blinn-Phong only for its specular field."""
    view_field = SHADING_MODELS[material.shading].view_field
    return view_field is None or view_field in dict(material.outputs)


def _shade_seed(
    m: ir.Material, main: dict[str, FloatArray], fragments: Fragments, scene: Scene
) -> FloatArray:
    """The lit colour (N, 3) in the seed's light, before the output stage."""
    normal_map = "normal" in dict(m.outputs)  # tangent space
    view = reads_view(m)
    flat = np.array(FLAT_NORMAL)
    r = float32_range
    n = unpack_normal(main["normal"]) if normal_map else normalize_or(r(fragments.normal), flat)
    light_dir = normalize_or(r(fragments.light_dir), n)
    view_dir = normalize_or(r(fragments.view_dir), n) if view else None
    if m.shading == "pbr":
        assert view_dir is not None
        return pbr.shade_pbr(pbr_surface(main), n, light_dir, view_dir, pbr_lights(scene))
    return blinn_phong(
        main["color"],
        main["specular"] if view else None,
        main["shininess"] if view else None,
        n,
        light_dir,
        view_dir,
        scene,
    )
