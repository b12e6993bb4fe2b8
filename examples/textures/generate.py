"""Generate the procedural example textures used by the matc examples and tests.

Run ``python examples/textures/generate.py`` (from any directory); the PNGs are
written next to this script.  The output is deterministic: every random number
comes from a fixed-seed ``numpy.random.Generator``, and the PNGs are saved
without any metadata chunks (no time stamp, no text, no DPI), so re-running the
script produces byte-identical files.

Images (all 256x256 unless stated):

``wood.png`` (RGB)
    Wood grain: concentric growth rings distorted by smooth value noise, light
    and dark brown bands plus fine fibres.  Its R channel varies strongly, so
    it can also serve as a scalar mask / blend factor.
``mask.png`` (RGB)
    Patch mask: a checker-ish grid of rounded, noise-wobbled blobs.  Selected
    patches are pure red (255, 0, 0), the rest black, with a ~3 pixel smooth
    transition.  The R channel is the mask (1 = patch).
``stone_diffuse.png`` (RGB)
    Diffuse / albedo map for the "basic" example: running-bond stone bricks
    with per-brick colour variation and light mortar joints.
``stone_specular.png`` (RGB, grey content)
    Specular map matching the bricks: bricks moderately shiny, mortar dull.
``stone_normal.png`` (RGB)
    Tangent-space normal map derived from a height field of the same bricks
    (mortar grooves low, bevelled bricks high with bumpy noise).  Encoded as
    ``n * 0.5 + 0.5`` with +X right, +Y up (OpenGL convention, green = +V up)
    and +Z out of the surface; flat areas are (128, 128, 255).
``leaf_diffuse.png`` (RGB)
    Green leaf colours with a midrib and lateral veins, aligned with the
    silhouettes in ``leaf_alpha.png``; the background is a darker foliage
    green so filtering at the alpha edges does not bleed black.
``leaf_alpha.png`` (L)
    Alpha / cut-out mask: several rotated, pointed leaf silhouettes, white
    (255) on black (0) with anti-aliased edges.
``checker.png`` (RGB, 64x64)
    Plain 8x8 black/white checker (8 pixel squares, white top-left), handy for
    tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

SIZE = 256
OUT_DIR = Path(__file__).resolve().parent

FloatArray = np.ndarray


# --------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------


def smoothstep(edge0: float, edge1: float, x: FloatArray) -> FloatArray:
    """Hermite smoothstep of ``x`` between ``edge0`` and ``edge1``."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def mix(a: FloatArray, b: FloatArray, t: FloatArray) -> FloatArray:
    """Linear interpolation ``a + (b - a) * t`` (broadcasting)."""
    return a + (b - a) * t


def pixel_grid(size: int = SIZE) -> tuple[FloatArray, FloatArray]:
    """Return (x, y) pixel-centre coordinates in [0, 1), shape (size, size).

    ``x`` grows to the right, ``y`` grows downwards (image row order).
    """
    coords = (np.arange(size, dtype=np.float64) + 0.5) / size
    y, x = np.meshgrid(coords, coords, indexing="ij")
    return x, y


def lattice_noise(
    rng: np.random.Generator, u: FloatArray, v: FloatArray, period_u: int, period_v: int
) -> FloatArray:
    """Smooth value noise at lattice coordinates (u, v), periodic in both."""
    lattice = rng.random((period_v, period_u))
    iu, iv = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
    tu, tv = smoothstep(0.0, 1.0, u - iu), smoothstep(0.0, 1.0, v - iv)
    u0, u1 = iu % period_u, (iu + 1) % period_u
    v0, v1 = iv % period_v, (iv + 1) % period_v
    top = mix(lattice[v0, u0], lattice[v0, u1], tu)
    bottom = mix(lattice[v1, u0], lattice[v1, u1], tu)
    return mix(top, bottom, tv)


def value_noise(
    rng: np.random.Generator, cells_x: int, cells_y: int, size: int = SIZE
) -> FloatArray:
    """Tileable smooth value noise in [0, 1] with a cells_x * cells_y lattice."""
    x, y = pixel_grid(size)
    return lattice_noise(rng, x * cells_x, y * cells_y, cells_x, cells_y)


def fbm(
    rng: np.random.Generator,
    cells_x: int,
    cells_y: int,
    octaves: int = 4,
    persistence: float = 0.5,
    size: int = SIZE,
) -> FloatArray:
    """Fractal sum of value-noise octaves, normalised to [0, 1]."""
    total = np.zeros((size, size))
    amplitude, norm = 1.0, 0.0
    for octave in range(octaves):
        scale = 2**octave
        total += amplitude * value_noise(rng, cells_x * scale, cells_y * scale, size)
        norm += amplitude
        amplitude *= persistence
    return total / norm


def to_u8(values: FloatArray) -> np.ndarray:
    """Map floats in [0, 1] to uint8 with round-half-up."""
    return np.floor(np.clip(values, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def save_png(array: np.ndarray, name: str, mode: str) -> Path:
    """Save a uint8 array as a metadata-free PNG next to this script."""
    path = OUT_DIR / name
    image = Image.fromarray(array)  # uint8 HxW -> "L", HxWx3 -> "RGB"
    assert image.mode == mode, (image.mode, mode)
    # No pnginfo / dpi / icc: Pillow then writes only IHDR, IDAT and IEND,
    # and fixed zlib settings make the byte stream reproducible.
    image.save(path, format="PNG", optimize=False, compress_level=9)
    return path


# --------------------------------------------------------------------------
# Wood
# --------------------------------------------------------------------------


def make_wood(rng: np.random.Generator) -> np.ndarray:
    """Concentric rings around an off-image pith, warped by value noise."""
    x, y = pixel_grid()
    warp = fbm(rng, 4, 4, octaves=3) - 0.5
    # Pith to the left of the image; squash x so the rings run as long bands.
    dx, dy = (x + 0.6) * 0.35, (y - 0.45)
    radius = np.sqrt(dx * dx + dy * dy) + 0.06 * warp
    rings = radius * 18.0
    phase = rings - np.floor(rings)
    # Asymmetric ring profile: slow light early wood, sharper dark late wood.
    ring = smoothstep(0.55, 0.85, phase) * (1.0 - smoothstep(0.9, 1.0, phase))
    # Vary ring darkness from ring to ring.
    ring_strength = 0.6 + 0.4 * np.sin(np.floor(rings) * 2.399) ** 2
    dark = ring * ring_strength
    # Fine fibres that follow the rings: dense across the rings (radius),
    # long along them (angle around the pith).
    angle = np.arctan2(dy, dx)
    fibres = lattice_noise(rng, radius * 700.0, angle * 12.0, 1024, 64) - 0.5
    tone = np.clip(dark + 0.18 * fibres + 0.15 * (warp * 2.0), 0.0, 1.0)

    light = np.array([0.80, 0.58, 0.36])
    deep = np.array([0.36, 0.20, 0.09])
    rgb = mix(light, deep, tone[..., None])
    return to_u8(rgb)


# --------------------------------------------------------------------------
# Mask
# --------------------------------------------------------------------------


def make_mask(rng: np.random.Generator) -> np.ndarray:
    """Checker-ish 4x4 grid of rounded blobs; chosen blobs red, others black."""
    cells = 4
    size_px = SIZE / cells
    x, y = pixel_grid()
    px, py = x * SIZE, y * SIZE
    cx = np.floor(px / size_px)
    cy = np.floor(py / size_px)
    # Local coordinates relative to the cell centre, in pixels.
    lx = px - (cx + 0.5) * size_px
    ly = py - (cy + 0.5) * size_px
    # Rounded-box signed distance (pixels), half extent 24 px, corner 12 px.
    half, corner = 24.0, 12.0
    qx = np.abs(lx) - (half - corner)
    qy = np.abs(ly) - (half - corner)
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    dist = outside + inside - corner
    dist += (fbm(rng, 8, 8, octaves=2) - 0.5) * 10.0  # wobble into blobs

    # Pick patches: a checker with a few random flips, so it is checker-ish.
    checker = (cx + cy) % 2 == 0
    flips = rng.random((cells, cells)) < 0.25
    selected = checker ^ flips[cy.astype(int), cx.astype(int)]

    coverage = 1.0 - smoothstep(-1.5, 1.5, dist)  # ~3 px soft edge
    red = np.where(selected, coverage, 0.0)
    rgb = np.zeros((SIZE, SIZE, 3))
    rgb[..., 0] = red
    return to_u8(rgb)


# --------------------------------------------------------------------------
# Stone bricks (diffuse, specular, normal)
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Bricks:
    """Per-pixel brick layout data."""

    edge_dist: FloatArray  # distance (px) from the mortar-joint centre line
    brick_id: np.ndarray  # integer id of the brick each pixel belongs to
    mortar: FloatArray  # 1 in mortar, 0 on bricks, smooth in between


BRICK_W, BRICK_H, MORTAR_HALF = 64, 32, 2.5


def brick_layout() -> Bricks:
    """Running-bond layout, 4 bricks per row, 8 rows, tileable."""
    x, y = pixel_grid()
    px, py = x * SIZE, y * SIZE
    row = np.floor(py / BRICK_H)
    shifted = px + (row % 2) * (BRICK_W / 2)
    col = np.floor(shifted / BRICK_W) % (SIZE // BRICK_W)
    fx = shifted - np.floor(shifted / BRICK_W) * BRICK_W
    fy = py - row * BRICK_H
    edge_dist = np.minimum(
        np.minimum(fx, BRICK_W - fx), np.minimum(fy, BRICK_H - fy)
    )
    brick_id = (row * (SIZE // BRICK_W) + col).astype(np.int64)
    mortar = 1.0 - smoothstep(MORTAR_HALF - 0.75, MORTAR_HALF + 0.75, edge_dist)
    return Bricks(edge_dist=edge_dist, brick_id=brick_id, mortar=mortar)


def make_stone_diffuse(rng: np.random.Generator, bricks: Bricks) -> np.ndarray:
    """Stone bricks with per-brick tint and light grey mortar."""
    n_bricks = int(bricks.brick_id.max()) + 1
    warm, cool = np.array([0.62, 0.52, 0.42]), np.array([0.50, 0.50, 0.50])
    tints = mix(warm, cool, rng.random(n_bricks)[:, None])
    brightness = 0.8 + 0.35 * rng.random(n_bricks)
    brick_rgb = tints[bricks.brick_id] * brightness[bricks.brick_id][..., None]

    grain = fbm(rng, 8, 8, octaves=4)
    speckle = value_noise(rng, 64, 64)
    brick_rgb = brick_rgb * (0.75 + 0.35 * grain + 0.1 * speckle)[..., None]
    # Slightly darker near the edges of each brick (wear / ambient occlusion).
    edge_shade = 0.85 + 0.15 * smoothstep(MORTAR_HALF, MORTAR_HALF + 6.0, bricks.edge_dist)
    brick_rgb = brick_rgb * edge_shade[..., None]

    mortar_rgb = np.array([0.70, 0.68, 0.64]) * (0.85 + 0.2 * speckle)[..., None]
    rgb = mix(brick_rgb, mortar_rgb, bricks.mortar[..., None])
    return to_u8(rgb)


def make_stone_specular(rng: np.random.Generator, bricks: Bricks) -> np.ndarray:
    """Grey specular: bricks moderately shiny with variation, mortar dull."""
    variation = fbm(rng, 16, 16, octaves=3)
    brick_spec = 0.45 + 0.25 * (variation - 0.5)
    spec = mix(brick_spec, np.full_like(brick_spec, 0.08), bricks.mortar)
    grey = to_u8(spec)
    return np.repeat(grey[..., None], 3, axis=2)


def stone_height(rng: np.random.Generator, bricks: Bricks) -> FloatArray:
    """Height field in pixels: mortar grooves low, bevelled bumpy bricks high."""
    bevel = smoothstep(MORTAR_HALF - 0.5, MORTAR_HALF + 4.0, bricks.edge_dist)
    bumps = fbm(rng, 8, 8, octaves=4) - 0.5
    n_bricks = int(bricks.brick_id.max()) + 1
    brick_offset = (rng.random(n_bricks) - 0.5) * 0.8
    brick_top = 3.0 + brick_offset[bricks.brick_id] + 2.5 * bumps
    return bevel * brick_top


def height_to_normal(height: FloatArray, strength: float = 1.0) -> np.ndarray:
    """Tangent-space normal map (OpenGL convention) from a tileable height field.

    The height is in pixel units.  U (tangent, +X) increases with the column
    index.  V (bitangent, +Y) increases *upwards*, but image rows increase
    *downwards*, so dh/dv = (h[row - 1] - h[row + 1]) / 2, i.e. the negated
    row derivative.  With that, a bump's upper edge has a normal pointing
    up (+Y, green > 128), as expected for green-up (OpenGL) normal maps.
    The normal is normalize(-dh/du, -dh/dv, 1), encoded as n * 0.5 + 0.5.
    """
    h = height * strength
    dh_du = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) * 0.5
    dh_dv = (np.roll(h, 1, axis=0) - np.roll(h, -1, axis=0)) * 0.5  # rows go down
    normal = np.stack([-dh_du, -dh_dv, np.ones_like(h)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return to_u8(normal * 0.5 + 0.5)


# --------------------------------------------------------------------------
# Leaves
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Leaf:
    """A pointed leaf: base point (px), direction (radians), length, half-width."""

    base_x: float
    base_y: float
    angle: float
    length: float
    half_width: float


LEAVES: tuple[Leaf, ...] = (
    Leaf(10.0, 125.0, math.radians(-42.0), 160.0, 38.0),
    Leaf(145.0, 10.0, math.radians(62.0), 135.0, 33.0),
    Leaf(12.0, 252.0, math.radians(-28.0), 140.0, 33.0),
    Leaf(248.0, 250.0, math.radians(-118.0), 150.0, 36.0),
    Leaf(248.0, 128.0, math.radians(-170.0), 115.0, 28.0),
)


def leaf_coords(leaf: Leaf) -> tuple[FloatArray, FloatArray]:
    """Per-pixel (along, across) coordinates in pixels in the leaf's frame."""
    x, y = pixel_grid()
    dx, dy = x * SIZE - leaf.base_x, y * SIZE - leaf.base_y
    c, s = math.cos(leaf.angle), math.sin(leaf.angle)
    along = dx * c + dy * s
    across = -dx * s + dy * c
    return along, across


def leaf_coverage(leaf: Leaf) -> FloatArray:
    """Anti-aliased coverage (0..1) of one leaf silhouette."""
    along, across = leaf_coords(leaf)
    t = np.clip(along / leaf.length, 0.0, 1.0)
    # Widest a little below the middle, pointed at the tip, rounded at the base.
    width = leaf.half_width * np.sin(math.pi * t) ** 0.9 * (1.15 - 0.3 * t)
    dist = np.maximum(np.abs(across) - width, np.maximum(-along, along - leaf.length))
    return np.clip(0.5 - dist, 0.0, 1.0)  # ~1 px anti-aliasing ramp


def leaf_colour(rng: np.random.Generator, leaf: Leaf) -> FloatArray:
    """RGB colour of one leaf: green blade, pale midrib and lateral veins."""
    along, across = leaf_coords(leaf)
    t = np.clip(along / leaf.length, 0.0, 1.0)
    width = np.maximum(leaf.half_width * np.sin(math.pi * t) ** 0.9 * (1.15 - 0.3 * t), 1e-3)
    rel = np.clip(np.abs(across) / width, 0.0, 1.0)  # 0 at midrib, 1 at rim

    blade_light = np.array([0.36, 0.62, 0.16])
    blade_dark = np.array([0.14, 0.36, 0.07])
    mottling = fbm(rng, 8, 8, octaves=3)
    shade = np.clip(0.25 + 0.5 * rel + 0.4 * (mottling - 0.5), 0.0, 1.0)
    rgb = mix(blade_light, blade_dark, shade[..., None])

    vein_colour = np.array([0.62, 0.78, 0.34])
    midrib = 1.0 - smoothstep(0.6, 1.8, np.abs(across))
    spacing = 16.0
    lateral_phase = (along - 0.9 * np.abs(across)) / spacing
    lateral_dist = np.abs(lateral_phase - np.round(lateral_phase)) * spacing
    lateral = (1.0 - smoothstep(0.3, 1.2, lateral_dist)) * (1.0 - smoothstep(0.6, 0.95, rel))
    veins = np.maximum(midrib, 0.7 * lateral)
    return mix(rgb, vein_colour, veins[..., None])


def make_leaves(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Return (leaf_diffuse RGB, leaf_alpha L) with matching leaves."""
    background = fbm(rng, 8, 8, octaves=3)
    rgb = mix(np.array([0.10, 0.26, 0.06]), np.array([0.20, 0.40, 0.10]), background[..., None])
    alpha = np.zeros((SIZE, SIZE))
    for leaf in LEAVES:  # later leaves are drawn on top
        cover = leaf_coverage(leaf)
        rgb = mix(rgb, leaf_colour(rng, leaf), cover[..., None])
        alpha = np.maximum(alpha, cover)
    return to_u8(rgb), to_u8(alpha)


# --------------------------------------------------------------------------
# Checker
# --------------------------------------------------------------------------


def make_checker(size: int = 64, squares: int = 8) -> np.ndarray:
    """``squares`` x ``squares`` black/white checker, white in the top-left."""
    cell = size // squares
    idx = np.arange(size) // cell
    white = (idx[:, None] + idx[None, :]) % 2 == 0
    grey = np.where(white, 255, 0).astype(np.uint8)
    return np.repeat(grey[..., None], 3, axis=2)


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------


def main() -> None:
    """Write all example textures next to this script."""
    written = [
        save_png(make_wood(np.random.default_rng(1)), "wood.png", "RGB"),
        save_png(make_mask(np.random.default_rng(2)), "mask.png", "RGB"),
    ]
    bricks = brick_layout()
    written.append(
        save_png(make_stone_diffuse(np.random.default_rng(3), bricks), "stone_diffuse.png", "RGB")
    )
    written.append(
        save_png(make_stone_specular(np.random.default_rng(4), bricks), "stone_specular.png", "RGB")
    )
    height = stone_height(np.random.default_rng(5), bricks)
    written.append(save_png(height_to_normal(height), "stone_normal.png", "RGB"))
    leaf_rgb, leaf_a = make_leaves(np.random.default_rng(6))
    written.append(save_png(leaf_rgb, "leaf_diffuse.png", "RGB"))
    written.append(save_png(leaf_a, "leaf_alpha.png", "L"))
    written.append(save_png(make_checker(), "checker.png", "RGB"))
    for path in written:
        print(f"wrote {path.name} ({path.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
