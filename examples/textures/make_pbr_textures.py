"""Generate the textures of examples/pbr_textured.mat: glazed ceramic tiles.

Run ``python examples/textures/make_pbr_textures.py`` (from any directory); the
PNGs are written next to this script. The output is deterministic (a fixed-seed
``numpy.random.Generator``, PNGs saved without metadata chunks), so re-running
it gives byte-identical files.

Images (128 x 128, RGB, 4 x 4 tiles with grout between, tileable):

``tiles_base_color.png`` (sRGB-encoded, as glTF stores base colour)
    Each tile one glaze of a small palette, slightly mottled; the grout a
    warm grey.
``tiles_roughness.png`` (linear, grey)
    Glaze glossy (0.12 to 0.3 with smudges), the grout rough (0.85).
``tiles_normal.png`` (linear, tangent space)
    From a height field: the tiles raised with rounded bevels, the grout a
    groove. Encoded as ``n * 0.5 + 0.5``, +X right, +Y up (OpenGL's
    convention: green is +V), +Z out of the surface; flat is (128, 128, 255).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image

SIZE = 128
TILES = 4
GROUT = 0.06  # the grout's half-width, in tile units
BEVEL = 0.08  # the tile edge's rounding, in tile units
OUT_DIR = Path(__file__).resolve().parent
PALETTE = (  # linear RGB glazes
    (0.62, 0.12, 0.08),
    (0.05, 0.22, 0.45),
    (0.75, 0.62, 0.35),
    (0.08, 0.32, 0.18),
    (0.8, 0.78, 0.72),
)
GROUT_COLOUR = (0.32, 0.29, 0.26)

Array = npt.NDArray[np.float64]


def tile_coordinates() -> tuple[Array, Array, npt.NDArray[np.int64]]:
    """Per pixel: the position inside its tile (x, y in [0, 1)) and the tile's index.
    Row 0 of the image is the top (v = 1), as PNG stores it."""
    centres = (np.arange(SIZE) + 0.5) / SIZE * TILES
    u, v = np.meshgrid(centres, centres[::-1])
    index = (np.floor(v) * TILES + np.floor(u)).astype(np.int64)
    return u % 1.0, v % 1.0, index


def edge_distance(x: Array, y: Array) -> Array:
    """Distance to the nearest tile edge, in tile units."""
    result: Array = np.minimum(np.minimum(x, 1.0 - x), np.minimum(y, 1.0 - y))
    return result


def smooth_noise(rng: np.random.Generator, cells: int) -> Array:
    """Tileable value noise in [0, 1]: a random grid, cosine-interpolated."""
    grid = rng.random((cells, cells))
    t = np.arange(SIZE) / SIZE * cells
    i = np.floor(t).astype(np.int64)
    f = (1.0 - np.cos(np.pi * (t - i))) / 2.0
    j = (i + 1) % cells
    rows = grid[i][:, i] * (1 - f)[None, :] + grid[i][:, j] * f[None, :]
    next_rows = grid[j][:, i] * (1 - f)[None, :] + grid[j][:, j] * f[None, :]
    result: Array = rows * (1 - f)[:, None] + next_rows * f[:, None]
    return result


def height(x: Array, y: Array) -> Array:
    """1 on a tile's face, rounding down over BEVEL to 0 at the grout."""
    d = edge_distance(x, y) - GROUT
    rise = np.clip(d / BEVEL, 0.0, 1.0)
    result: Array = np.sqrt(1.0 - (1.0 - rise) ** 2)  # a quarter circle
    return result


def encode_srgb(linear: Array) -> Array:
    low = 12.92 * linear
    high = 1.055 * np.power(np.maximum(linear, 0.0031308), 1.0 / 2.4) - 0.055
    result: Array = np.where(linear <= 0.0031308, low, high)
    return result


def base_color(rng: np.random.Generator, x: Array, y: Array, index: Array) -> Array:
    glaze_of_tile = rng.integers(0, len(PALETTE), TILES * TILES)
    glaze = np.asarray(PALETTE)[glaze_of_tile[index]]
    mottle = 0.9 + 0.2 * smooth_noise(rng, 16)[..., None]
    on_tile = (edge_distance(x, y) > GROUT)[..., None]
    linear = np.where(on_tile, glaze * mottle, np.asarray(GROUT_COLOUR))
    return encode_srgb(np.clip(linear, 0.0, 1.0))


def roughness(rng: np.random.Generator, x: Array, y: Array) -> Array:
    smudge = 0.12 + 0.18 * smooth_noise(rng, 8) ** 2
    result: Array = np.where(edge_distance(x, y) > GROUT, smudge, 0.85)
    return result


def normals(h: Array) -> Array:
    """Tangent-space normals of a height field (tile units: 1 = one tile's
    bevel depth 0.04 of a tile), central differences, wrapping."""
    depth = 0.04 * SIZE / TILES  # height 1 in pixels
    dx = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / 2.0 * depth
    dy = (np.roll(h, 1, axis=0) - np.roll(h, -1, axis=0)) / 2.0 * depth  # row 0 is the top
    n = np.stack([-dx, -dy, np.ones_like(h)], axis=-1)
    result: Array = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return result


def to_png(path: Path, image: Array) -> None:
    data = np.clip(np.round(image * 255.0), 0, 255).astype(np.uint8)
    Image.fromarray(data, "RGB").save(path, format="PNG", optimize=True)


def main() -> None:
    rng = np.random.default_rng(14)
    x, y, index = tile_coordinates()
    to_png(OUT_DIR / "tiles_base_color.png", base_color(rng, x, y, index))
    grey = roughness(rng, x, y)
    to_png(OUT_DIR / "tiles_roughness.png", np.repeat(grey[..., None], 3, axis=-1))
    to_png(OUT_DIR / "tiles_normal.png", normals(height(x, y)) * 0.5 + 0.5)


if __name__ == "__main__":
    main()
