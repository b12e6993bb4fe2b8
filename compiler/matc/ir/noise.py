"""The procedural noises' semantics in float64 with MaterialX's integer hashing:
the reference implementations the node library (matc.ir.nodes) points at.

MaterialX's noises (its `mx_noise.glsl`, after Open Shading Language's) hash
integer lattice cells with Bob Jenkins' lookup3 (`mx_hash_int`, the final mix
`mx_bjfinal`, the mix `mx_bjmix` where a hash takes four words), in 32-bit
unsigned arithmetic that wraps. Here that arithmetic is numpy's uint32, bit for
bit what every target's `uint`/`u32` computes; the float part (fractions, the
fade curve, gradients, distances) is float64, as the rest of the reference.

The one rule the language adds (MaterialX leaves it undefined, an int
conversion of inf or NaN): each coordinate component is taken as 0 where it is
NaN and clamped to [-2^23, 2^23] elsewhere (±inf included), before its cell is
found. Every 32-bit float of that size is exact, its floor converts to an int
on every target, and past 2^23 no fraction is left anyway.

Arrays have the component axis last, as everywhere in the reference; leading
axes broadcast.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from matc.ir.types import FloatArray

U32Array = npt.NDArray[np.uint32]

# Past 2^23 every 32-bit float is an integer: a coordinate is clamped to it.
NOISE_COORD_LIMIT = 8388608.0
# lookup3's initial value, 0xdeadbeef + (length << 2) + 13, per number of words.
HASH_BASE = 0xDEADBEEF
# MaterialX's experimentally found factors that bring its gradients to about [-1, 1].
PERLIN_SCALE_2D = 0.6616
PERLIN_SCALE_3D = 0.9820
# Where MaterialX draws a vec4's fourth component (and a fractal's second one)
# from another noise: the same point moved by these.
NOISE_OFFSET_2D = (19.0, 73.0)
NOISE_OFFSET_3D = (19.0, 73.0, 29.0)
FRACTAL_OFFSET_2D = (19.0, 193.0)
FRACTAL_OFFSET_3D = (19.0, 193.0, 17.0)
# Worley's distances start here (MaterialX's 1e6): no cell nearer, none found.
WORLEY_START = 1.0e6
# fractal's octave count: its float port floored and clamped to this range.
OCTAVES_MIN, OCTAVES_MAX = 1, 16
# fractal's diminish, octave amplitude, terms and sum are clamped to this size
# (a literal every compiler reads: 3.4028235e38 is past the float maximum
# before it is rounded, and ANGLE and naga refuse it).
FRACTAL_LIMIT = 1.0e38
# uint32 -> [0, 1]: MaterialX's float(bits) / float(0xffffffff), which is 2^32 in 32 bits.
BITS_SCALE = 4294967296.0

# lookup3's rotations: the final mix's and the mix's, in order.
FINAL_ROTATIONS = (14, 11, 25, 16, 4, 14, 24)
MIX_ROTATIONS = (4, 6, 8, 16, 19, 4)


def hash_seed(words: int) -> int:
    """lookup3's initial a = b = c for a key of `words` 32-bit words."""
    return (HASH_BASE + (words << 2) + 13) & 0xFFFFFFFF


def _u32(value: int) -> np.uint32:
    return np.uint32(value & 0xFFFFFFFF)


def _rotl(x: U32Array, k: int) -> U32Array:
    return (x << _u32(k)) | (x >> _u32(32 - k))


def bjfinal(a: U32Array, b: U32Array, c: U32Array) -> U32Array:
    """lookup3's final mix of three words (MaterialX's mx_bjfinal): its c."""
    with np.errstate(over="ignore"):  # wrapping is the point (numpy warns for 0-d arrays)
        return _final(a, b, c)


def _final(a: U32Array, b: U32Array, c: U32Array) -> U32Array:
    r = FINAL_ROTATIONS
    c = (c ^ b) - _rotl(b, r[0])
    a = (a ^ c) - _rotl(c, r[1])
    b = (b ^ a) - _rotl(a, r[2])
    c = (c ^ b) - _rotl(b, r[3])
    a = (a ^ c) - _rotl(c, r[4])
    b = (b ^ a) - _rotl(a, r[5])
    c = (c ^ b) - _rotl(b, r[6])
    return c


def bjmix(a: U32Array, b: U32Array, c: U32Array) -> tuple[U32Array, U32Array, U32Array]:
    """lookup3's mix of three words (MaterialX's mx_bjmix)."""
    with np.errstate(over="ignore"):
        return _mix(a, b, c)


def _mix(a: U32Array, b: U32Array, c: U32Array) -> tuple[U32Array, U32Array, U32Array]:
    r = MIX_ROTATIONS
    a = (a - c) ^ _rotl(c, r[0])
    c = c + b
    b = (b - a) ^ _rotl(a, r[1])
    a = a + c
    c = (c - b) ^ _rotl(b, r[2])
    b = b + a
    a = (a - c) ^ _rotl(c, r[3])
    c = c + b
    b = (b - a) ^ _rotl(a, r[4])
    a = a + c
    c = (c - b) ^ _rotl(b, r[5])
    b = b + a
    return a, b, c


def words(cells: npt.NDArray[np.int64]) -> U32Array:
    """Signed cell indices as the uint32 words the hash reads (two's complement)."""
    return (cells & 0xFFFFFFFF).astype(np.uint32)


def hash_int(*cells: npt.NDArray[np.int64]) -> U32Array:
    """MaterialX's mx_hash_int of two or three signed integers."""
    seed = _u32(hash_seed(len(cells)))
    with np.errstate(over="ignore"):
        keys = [words(c) + seed for c in cells]
        zero = np.zeros(np.broadcast_shapes(*(k.shape for k in keys)), dtype=np.uint32)
        a, b = keys[0] + zero, keys[1] + zero
        c = keys[2] + zero if len(keys) == 3 else zero + seed
    return bjfinal(a, b, c)


def bits_to_01(bits: U32Array) -> FloatArray:
    """MaterialX's mx_bits_to_01: the word as a 32-bit float over 2^32, in [0, 1]."""
    return bits.astype(np.float32).astype(np.float64) / BITS_SCALE


def lattice(p: FloatArray) -> tuple[npt.NDArray[np.int64], FloatArray]:
    """Each component's cell and the fraction within it, after the coordinate
    rule: NaN is 0, and everything else is clamped to ±2^23."""
    with np.errstate(invalid="ignore"):
        q = np.where(np.isnan(p), 0.0, np.clip(p, -NOISE_COORD_LIMIT, NOISE_COORD_LIMIT))
    floor = np.floor(q)
    return floor.astype(np.int64), q - floor


def _fade(t: FloatArray) -> FloatArray:
    result: FloatArray = t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
    return result


def _negate_if(value: FloatArray, bit: U32Array) -> FloatArray:
    result: FloatArray = np.where(bit != 0, -value, value)
    return result


def gradient2(h: U32Array, x: FloatArray, y: FloatArray) -> FloatArray:
    """MaterialX's 2D mx_gradient_float: one of 8 directions (±1, ±2), (±2, ±1)."""
    h = h & _u32(7)
    low = h < 4
    u, v = np.where(low, x, y), 2.0 * np.where(low, y, x)
    result: FloatArray = _negate_if(u, h & _u32(1)) + _negate_if(v, h & _u32(2))
    return result


def gradient3(h: U32Array, x: FloatArray, y: FloatArray, z: FloatArray) -> FloatArray:
    """MaterialX's 3D mx_gradient_float: towards one of the cube's 12 edges."""
    h = h & _u32(15)
    u = np.where(h < 8, x, y)
    v = np.where(h < 4, y, np.where((h == 12) | (h == 14), x, z))
    result: FloatArray = _negate_if(u, h & _u32(1)) + _negate_if(v, h & _u32(2))
    return result


def _channels(h: U32Array, channels: int) -> list[U32Array]:
    """The hash itself for one channel; for three (mx_hash_vec3) its low three bytes."""
    if channels == 1:
        return [h]
    return [(h >> _u32(8 * k)) & _u32(0xFF) for k in range(3)]


def corners(dimensions: int) -> list[tuple[int, ...]]:
    """The cell's corners in MaterialX's order: x fastest, then y, then z."""
    return [tuple((i >> d) & 1 for d in range(dimensions)) for i in range(2**dimensions)]


def _blend(values: Sequence[FloatArray], fades: Sequence[FloatArray]) -> FloatArray:
    """mx_bilerp / mx_trilerp: the corners blended along x, then y, then z."""
    level = list(values)
    for s in fades:
        level = [a * (1.0 - s) + b * s for a, b in zip(level[0::2], level[1::2], strict=True)]
    return level[0]


def perlin(p: FloatArray, channels: int) -> FloatArray:
    """MaterialX's mx_perlin_noise_float (one channel) or _vec3 (three) of a 2D or
    3D point: gradient noise, about [-1, 1], 0 at every lattice point."""
    dimensions = p.shape[-1]
    cells, fractions = lattice(p)
    fades = [_fade(fractions[..., d]) for d in range(dimensions)]
    gradient = gradient2 if dimensions == 2 else gradient3
    scale = PERLIN_SCALE_2D if dimensions == 2 else PERLIN_SCALE_3D
    per_channel: list[list[FloatArray]] = [[] for _ in range(channels)]
    for corner in corners(dimensions):
        h = hash_int(*(cells[..., d] + corner[d] for d in range(dimensions)))
        offsets = [fractions[..., d] - corner[d] for d in range(dimensions)]
        for k, bits in enumerate(_channels(h, channels)):
            per_channel[k].append(gradient(bits, *offsets))
    return np.stack([scale * _blend(v, fades) for v in per_channel], axis=-1)


def rounded(x: FloatArray) -> FloatArray:
    """x rounded to float32 (beyond its range ±inf), as a GPU holds a point it
    moved or scaled: the lattice is found from those bits, so the reference
    finds it from the same ones (at 2^15 times a point, a rounding is a cell)."""
    with np.errstate(over="ignore", invalid="ignore"):
        result: FloatArray = x.astype(np.float32).astype(np.float64)
    return result


def _moved(p: FloatArray, offset: tuple[float, ...]) -> FloatArray:
    return rounded(p + np.array(offset))


def noise(p: FloatArray, width: int) -> FloatArray:
    """noise2d/noise3d's value before amplitude and pivot, as MaterialX builds
    each width: the float noise; the vec3 noise (cut to 2); a vec4 is the vec3
    noise and the float noise of the point moved by 19, 73 (, 29)."""
    if width == 1:
        return perlin(p, 1)
    if width < 4:
        return perlin(p, 3)[..., :width]
    offset = NOISE_OFFSET_2D if p.shape[-1] == 2 else NOISE_OFFSET_3D
    return np.concatenate([perlin(p, 3), perlin(_moved(p, offset), 1)], axis=-1)


def perlin_node(p: FloatArray, amplitude: FloatArray, pivot: FloatArray) -> FloatArray:
    """noise2d/noise3d: noise * amplitude + pivot at the operand width."""
    width = max(amplitude.shape[-1], pivot.shape[-1])
    with np.errstate(all="ignore"):
        result: FloatArray = noise(p, width) * amplitude + pivot
    return result


def cell(p: FloatArray) -> FloatArray:
    """MaterialX's mx_cell_noise_float: the cell's hash in [0, 1], constant in a cell."""
    cells, _ = lattice(p)
    h = hash_int(*(cells[..., d] for d in range(p.shape[-1])))
    return bits_to_01(h)[..., None]


def cell_vec3(cells: npt.NDArray[np.int64]) -> list[FloatArray]:
    """MaterialX's mx_cell_noise_vec3 of a cell: three values in [0, 1] (of a 2D
    cell, the 3-word hashes of (x, y, 0..2); of a 3D one, one lookup3 mix of
    (x, y, z) finished three ways)."""
    dimensions = cells.shape[-1]
    axes = [cells[..., d] for d in range(dimensions)]
    if dimensions == 2:
        return [bits_to_01(hash_int(*axes, np.full_like(axes[0], k))) for k in range(3)]
    seed = _u32(hash_seed(4))
    with np.errstate(over="ignore"):
        a, b, c = bjmix(*(words(axis) + seed for axis in axes))
        return [bits_to_01(bjfinal(a + _u32(k), b, c)) for k in range(3)]


def neighbours(dimensions: int) -> list[tuple[int, ...]]:
    """The 3^n cells around a point in MaterialX's loop order (x outermost)."""
    grid = np.indices((3,) * dimensions).reshape(dimensions, -1).T - 1
    return [tuple(int(v) for v in row) for row in grid]


def worley(p: FloatArray, jitter: FloatArray) -> FloatArray:
    """MaterialX's mx_worley_noise_vec2 with its default (Euclidean) metric and
    style 0: the distances to the nearest and second-nearest jittered feature
    point of the 3^n cells around p, (F1, F2). A distance that is NaN is never
    nearer (MaterialX's strict comparisons), so with none found a distance is
    sqrt(1e6) = 1000."""
    dimensions = p.shape[-1]
    cells, local = lattice(p)
    found = []
    with np.errstate(all="ignore"):
        for offset in neighbours(dimensions):
            step = np.array(offset)
            randoms = cell_vec3(cells + step)
            feature = [(r - 0.5) * jitter[..., 0] + 0.5 for r in randoms[:dimensions]]
            diff = [step[d] + feature[d] - local[..., d] for d in range(dimensions)]
            found.append(sum(d * d for d in diff))
        distances = np.stack(found, axis=-1)
        nearer = np.where(distances < WORLEY_START, distances, WORLEY_START)
        nearest: FloatArray = np.sqrt(np.sort(nearer, axis=-1)[..., :2])
    return nearest


def octaves(count: FloatArray) -> npt.NDArray[np.int64]:
    """fractal's octave count: floor(count) clamped to [1, 16]; NaN is 1."""
    with np.errstate(invalid="ignore"):
        n = np.where(count >= OCTAVES_MIN + 1, np.floor(np.minimum(count, OCTAVES_MAX)), 1.0)
    return n.astype(np.int64)


Noise = Callable[[FloatArray], FloatArray]


def fractal_sum(
    p: FloatArray, count: FloatArray, lacunarity: FloatArray, diminish: FloatArray, noise: Noise
) -> FloatArray:
    """MaterialX's mx_fractal_noise: the sum over the octaves of amplitude *
    noise(p), the amplitude (from 1) times diminish and p times lacunarity after
    each. The language's rule: a NaN diminish is 0, and diminish, the
    amplitude, each term and the running sum are clamped to ±1e38, so no
    overflow meets a 0 (inf * 0) or its opposite (inf - inf): the sum is finite.
    p is scaled in float32 (as the GPU's), and the coordinate rule clamps it."""
    n = octaves(count)
    limit = FRACTAL_LIMIT
    with np.errstate(all="ignore"):
        factor = np.where(np.isnan(diminish), 0.0, np.clip(diminish, -limit, limit))
        amplitude = np.ones_like(factor)
        total: FloatArray | None = None
        for octave in range(OCTAVES_MAX):
            term = np.clip(amplitude * noise(p), -limit, limit)
            step = np.where(n > octave, term, 0.0)
            total = step if total is None else np.clip(total + step, -limit, limit)
            amplitude = np.clip(amplitude * factor, -limit, limit)
            p = rounded(p * lacunarity)
    assert total is not None
    return total


def fractal(
    p: FloatArray, width: int, n: FloatArray, lac: FloatArray, dim: FloatArray
) -> FloatArray:
    """fractal2d/fractal3d's value before amplitude, as MaterialX builds each
    width: the float sum; two float sums (the second at p moved by 19, 193 (,
    17)); the vec3 sum; the vec3 sum and the moved float sum."""
    offset = FRACTAL_OFFSET_2D if p.shape[-1] == 2 else FRACTAL_OFFSET_3D

    def one(q: FloatArray) -> FloatArray:
        return fractal_sum(q, n, lac, dim, lambda x: perlin(x, 1))

    def three(q: FloatArray) -> FloatArray:
        return fractal_sum(q, n, lac, dim, lambda x: perlin(x, 3))

    if width == 1:
        return one(p)
    if width == 3:
        return three(p)
    first = one(p) if width == 2 else three(p)
    return np.concatenate([first, one(_moved(p, offset))], axis=-1)


def fractal_node(
    p: FloatArray, amplitude: FloatArray, n: FloatArray, lac: FloatArray, dim: FloatArray
) -> FloatArray:
    """fractal2d/fractal3d: the sum times amplitude at amplitude's width."""
    with np.errstate(all="ignore"):
        result: FloatArray = fractal(p, amplitude.shape[-1], n, lac, dim) * amplitude
    return result
