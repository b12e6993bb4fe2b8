"""GLSL helpers of the procedural noises (matc.ir.noise has their semantics and
the float64 reference): MaterialX's lookup3 hashing in `uint` (which wraps, on
GLSL 4.00, ES 3.00 and Vulkan alike), its Perlin gradients, cell, Worley and
fractal noise. The coordinate rule (NaN is 0, the rest clamped to ±2^23) runs
before any float becomes an int, so no conversion is undefined."""

from __future__ import annotations

from collections.abc import Callable

from matc.backends.glsl.literals import glsl_float
from matc.backends.helpers import Helper
from matc.ir import noise
from matc.ir.types import type_name

INT_VECTORS = {2: "ivec2", 3: "ivec3"}
# Every integer the hash holds is highp: an ES 3.00 fragment shader's ints are
# mediump by default, which need not hold 32 bits (llvmpipe's do not).
UINT = "highp uint"
INTS = {2: "highp ivec2", 3: "highp ivec3"}
AXES = "xyz"


def _rotl(x: str, k: int) -> str:
    return f"(({x} << {k}u) | ({x} >> {32 - k}u))"


def _final_body(w: int) -> str:
    steps = zip("cabcabc", "bcabcab", noise.FINAL_ROTATIONS, strict=True)
    lines = [f"{t} ^= {s}; {t} -= {_rotl(s, k)};" for t, s, k in steps]
    return "\n    ".join([*lines, "return c;"])


BJFINAL = Helper(
    "matc_bjfinal",
    ("a", "b", "c"),
    "lookup3's final mix of three words (MaterialX's mx_bjfinal)",
    _final_body,
    declaration=lambda w: f"{UINT} matc_bjfinal({UINT} a, {UINT} b, {UINT} c)",
    width=1,
)


def _seed(words: int) -> str:
    return f"0x{noise.hash_seed(words):08x}u"


def _hash(dimensions: int) -> Helper:
    """MaterialX's mx_hash_int of a 2D or 3D cell."""
    keys = [f"s + uint(c.{a})" for a in AXES[:dimensions]]
    if dimensions == 2:
        keys.append("s")
    return Helper(
        f"matc_hash{dimensions}",
        ("c",),
        f"MaterialX's mx_hash_int of {dimensions} ints: lookup3 of their words",
        lambda w: f"{UINT} s = {_seed(dimensions)};\n    return matc_bjfinal({', '.join(keys)});",
        needs=(BJFINAL,),
        declaration=lambda w: f"{UINT} matc_hash{dimensions}({INTS[dimensions]} c)",
        width=1,
    )


HASH2, HASH3 = _hash(2), _hash(3)


def _coord(dimensions: int) -> Helper:
    t, limit = type_name(dimensions), glsl_float(noise.NOISE_COORD_LIMIT)
    return Helper(
        "matc_noise_coord",
        ("p",),
        "the point noise hashes: NaN components 0, the rest clamped to ±2^23",
        lambda w: f"return mix(clamp(p, -{limit}, {limit}), {t}(0.0), isnan(p));",
        width=dimensions,
    )


COORD2, COORD3 = _coord(2), _coord(3)
GRADIENT2 = Helper(
    "matc_gradient2",
    ("h", "x", "y"),
    "MaterialX's 2D mx_gradient_float: one of 8 directions",
    lambda w: (
        "h &= 7u;\n"
        "    float u = h < 4u ? x : y;\n"
        "    float v = 2.0 * (h < 4u ? y : x);\n"
        "    return ((h & 1u) != 0u ? -u : u) + ((h & 2u) != 0u ? -v : v);"
    ),
    declaration=lambda w: f"float matc_gradient2({UINT} h, float x, float y)",
    width=1,
)
GRADIENT3 = Helper(
    "matc_gradient3",
    ("h", "x", "y", "z"),
    "MaterialX's 3D mx_gradient_float: towards one of the cube's 12 edges",
    lambda w: (
        "h &= 15u;\n"
        "    float u = h < 8u ? x : y;\n"
        "    float v = h < 4u ? y : (h == 12u || h == 14u ? x : z);\n"
        "    return ((h & 1u) != 0u ? -u : u) + ((h & 2u) != 0u ? -v : v);"
    ),
    declaration=lambda w: f"float matc_gradient3({UINT} h, float x, float y, float z)",
    width=1,
)


def _lattice(dimensions: int) -> list[str]:
    """The point's cell `c` and fraction `f`, after the coordinate rule."""
    t = type_name(dimensions)
    return [
        f"{t} q = matc_noise_coord(p);",
        f"{t} i = floor(q);",
        f"{t} f = q - i;",
        f"{INTS[dimensions]} c = {INT_VECTORS[dimensions]}(i);",
    ]


def _corner_lines(dimensions: int, corner: tuple[int, ...], channels: int) -> list[str]:
    """The gradient at one corner of the cell (`g` and the corner's digits)."""
    digits = "".join(map(str, corner))
    it = INT_VECTORS[dimensions]
    cell = f"c + {it}({', '.join(map(str, corner))})" if any(corner) else "c"
    offsets = ", ".join(
        f"f.{a} - 1.0" if corner[d] else f"f.{a}" for d, a in enumerate(AXES[:dimensions])
    )
    gradient, h = f"matc_gradient{dimensions}", f"matc_hash{dimensions}({cell})"
    if channels == 1:
        return [f"float g{digits} = {gradient}({h}, {offsets});"]
    # mx_hash_vec3: the hash's low three bytes, one a channel (the gradient reads 3 bits)
    shifted = [f"h{digits}", f"h{digits} >> 8u", f"h{digits} >> 16u"]
    parts = ", ".join(f"{gradient}({h3}, {offsets})" for h3 in shifted)
    return [f"{UINT} h{digits} = {h};", f"vec3 g{digits} = vec3({parts});"]


def _perlin_body(dimensions: int, channels: int) -> Callable[[int], str]:
    scale = glsl_float(noise.PERLIN_SCALE_2D if dimensions == 2 else noise.PERLIN_SCALE_3D)
    point = type_name(dimensions)

    def body(w: int) -> str:
        lines = _lattice(dimensions)
        lines.append(f"{point} u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);")
        level = []
        for corner in noise.corners(dimensions):
            lines += _corner_lines(dimensions, corner, channels)
            level.append("g" + "".join(map(str, corner)))
        for a in AXES[:dimensions]:  # mx_bilerp, mx_trilerp: along x, then y, then z
            level = [
                f"({lo} * (1.0 - u.{a}) + {hi} * u.{a})"
                for lo, hi in zip(level[0::2], level[1::2], strict=True)
            ]
        lines.append(f"return {scale} * {level[0]};")
        return "\n    ".join(lines)

    return body


def _perlin(dimensions: int, channels: int) -> Helper:
    t, suffix = ("float", "") if channels == 1 else ("vec3", "_vec3")
    name = f"matc_perlin{dimensions}{suffix}"
    return Helper(
        name,
        ("p",),
        f"MaterialX's mx_perlin_noise_{t} of a {dimensions}D point",
        _perlin_body(dimensions, channels),
        needs=(
            COORD2 if dimensions == 2 else COORD3,
            HASH2 if dimensions == 2 else HASH3,
            GRADIENT2 if dimensions == 2 else GRADIENT3,
        ),
        declaration=lambda w: f"{t} {name}({type_name(dimensions)} p)",
        width=1,
    )


PERLIN2, PERLIN2_VEC3 = _perlin(2, 1), _perlin(2, 3)
PERLIN3, PERLIN3_VEC3 = _perlin(3, 1), _perlin(3, 3)


def _vec_noise(dimensions: int, w: int, point: str, offset: tuple[float, ...]) -> str:
    """A width's noise of `point` as MaterialX builds it (matc.ir.noise.noise)."""
    if w == 1:
        return f"matc_perlin{dimensions}({point})"
    if w < 4:
        return f"matc_perlin{dimensions}_vec3({point})" + (".xy" if w == 2 else "")
    moved = f"{point} + {type_name(dimensions)}({', '.join(glsl_float(v) for v in offset)})"
    return f"vec4(matc_perlin{dimensions}_vec3({point}), matc_perlin{dimensions}({moved}))"


def _noise_node(dimensions: int) -> Helper:
    name = f"matc_noise{dimensions}d"
    offset = noise.NOISE_OFFSET_2D if dimensions == 2 else noise.NOISE_OFFSET_3D
    point = type_name(dimensions)
    return Helper(
        name,
        ("p", "amplitude", "pivot"),
        f"noise{dimensions}d: MaterialX's Perlin noise times amplitude plus pivot",
        lambda w: f"return {_vec_noise(dimensions, w, 'p', offset)} * amplitude + pivot;",
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"{type_name(w)} {name}({point} p, {type_name(w)} amplitude, {type_name(w)} pivot)"
        ),
    )


NOISE2D, NOISE3D = _noise_node(2), _noise_node(3)


def _cell_node(dimensions: int) -> Helper:
    name = f"matc_cellnoise{dimensions}d"
    scale = glsl_float(noise.BITS_SCALE)
    return Helper(
        name,
        ("p",),
        f"cellnoise{dimensions}d: MaterialX's mx_cell_noise_float, the cell's hash in [0, 1]",
        lambda w: (
            "\n    ".join(_lattice(dimensions))
            + f"\n    return float(matc_hash{dimensions}(c)) / {scale};"
        ),
        needs=(COORD2, HASH2) if dimensions == 2 else (COORD3, HASH3),
        declaration=lambda w: f"float {name}({type_name(dimensions)} p)",
        width=1,
    )


CELLNOISE2D, CELLNOISE3D = _cell_node(2), _cell_node(3)


def _cell2_body(w: int) -> str:
    scale = glsl_float(noise.BITS_SCALE)
    return f"return vec2(float(matc_hash3(ivec3(c, 0))), float(matc_hash3(ivec3(c, 1)))) / {scale};"


def _cell3_body(w: int) -> str:
    scale = glsl_float(noise.BITS_SCALE)
    r = noise.MIX_ROTATIONS
    steps = [("a", "c", "b"), ("b", "a", "c"), ("c", "b", "a")] * 2
    mix = [
        f"{x} -= {y}; {x} ^= {_rotl(y, k)}; {y} += {z};"
        for (x, y, z), k in zip(steps, r, strict=True)
    ]
    return "\n    ".join(
        [
            f"{UINT} s = {_seed(4)};",
            f"{UINT} a = s + uint(cell.x);",
            f"{UINT} b = s + uint(cell.y);",
            f"{UINT} c = s + uint(cell.z);",
            *mix,
            "return vec3(float(matc_bjfinal(a, b, c)), float(matc_bjfinal(a + 1u, b, c)), "
            f"float(matc_bjfinal(a + 2u, b, c))) / {scale};",
        ]
    )


CELL2 = Helper(
    "matc_cell2",
    ("c",),
    "MaterialX's mx_cell_noise_vec3 of a 2D cell, its x and y",
    _cell2_body,
    needs=(HASH3,),
    declaration=lambda w: f"vec2 matc_cell2({INTS[2]} c)",
    width=1,
)
CELL3 = Helper(
    "matc_cell3",
    ("cell",),
    "MaterialX's mx_cell_noise_vec3 of a 3D cell: one lookup3 mix, finished three ways",
    _cell3_body,
    needs=(BJFINAL,),
    declaration=lambda w: f"vec3 matc_cell3({INTS[3]} cell)",
    width=1,
)


def _worley_body(dimensions: int) -> Callable[[int], str]:
    t, it = type_name(dimensions), INT_VECTORS[dimensions]
    start = glsl_float(noise.WORLEY_START)
    axes = AXES[:dimensions]

    def body(w: int) -> str:
        lines = _lattice(dimensions)
        lines.append(f"vec2 d = vec2({start});")
        indent = "    "
        for depth, a in enumerate(axes):
            lines.append(f"{indent * depth}for (int {a} = -1; {a} <= 1; ++{a}) {{")
        inner = indent * dimensions
        step = f"{it}({', '.join(axes)})"
        lines += [
            f"{inner}{t} o = {t}({step});",
            f"{inner}{t} r = matc_cell{dimensions}(c + {step});",
            f"{inner}{t} diff = o + ((r - 0.5) * jitter + 0.5) - f;",
            f"{inner}float dist = dot(diff, diff);",
            f"{inner}if (dist < d.x) d = vec2(dist, d.x);",
            f"{inner}else if (dist < d.y) d.y = dist;",
        ]
        for depth in reversed(range(dimensions)):
            lines.append(f"{indent * depth}}}")
        lines.append("return sqrt(d);")
        return "\n    ".join(lines)

    return body


def _worley_node(dimensions: int) -> Helper:
    name = f"matc_worleynoise{dimensions}d"
    return Helper(
        name,
        ("p", "jitter"),
        f"worleynoise{dimensions}d: MaterialX's Euclidean Worley noise, (F1, F2)",
        _worley_body(dimensions),
        needs=(COORD2, CELL2) if dimensions == 2 else (COORD3, CELL3),
        declaration=lambda w: f"vec2 {name}({type_name(dimensions)} p, float jitter)",
        width=1,
    )


WORLEYNOISE2D, WORLEYNOISE3D = _worley_node(2), _worley_node(3)


def _fractal_body(dimensions: int) -> Callable[[int], str]:
    offset = noise.FRACTAL_OFFSET_2D if dimensions == 2 else noise.FRACTAL_OFFSET_3D
    point = type_name(dimensions)
    moved = f"{point}({', '.join(glsl_float(v) for v in offset)})"
    lowest, highest = glsl_float(noise.OCTAVES_MIN + 1), glsl_float(noise.OCTAVES_MAX)
    limit = glsl_float(noise.FRACTAL_LIMIT)

    def body(w: int) -> str:
        one, three = f"matc_perlin{dimensions}", f"matc_perlin{dimensions}_vec3"
        octave = {
            1: f"{one}(p)",
            2: f"vec2({one}(p), {one}(m))",
            3: f"{three}(p)",
            4: f"vec4({three}(p), {one}(m))",
        }[w]
        t = type_name(w)
        return "\n    ".join(
            [
                f"int n = octaves >= {lowest} ? int(min(octaves, {highest})) : 1;",
                # a NaN diminish is 0 (every comparison false), the rest clamped
                f"float d = abs(diminish) <= {limit} ? diminish : "
                f"(diminish > 0.0 ? {limit} : (diminish < 0.0 ? -{limit} : 0.0));",
                f"{point} m = p + {moved};",
                f"{t} total = {t}(0.0);",
                "float a = 1.0;",
                f"for (int i = 0; i < {noise.OCTAVES_MAX}; ++i) {{",
                "    if (i >= n) break;",
                f"    total = clamp(total + clamp(a * {octave}, -{limit}, {limit}), -{limit}, "
                f"{limit});",
                f"    a = clamp(a * d, -{limit}, {limit});",
                "    p *= lacunarity;",
                "    m *= lacunarity;",
                "}",
                "return total * amplitude;",
            ]
        )

    return body


def _fractal_node(dimensions: int) -> Helper:
    name = f"matc_fractal{dimensions}d"
    point = type_name(dimensions)
    return Helper(
        name,
        ("p", "amplitude", "octaves", "lacunarity", "diminish"),
        f"fractal{dimensions}d: MaterialX's mx_fractal_noise, 1 to 16 octaves of Perlin noise",
        _fractal_body(dimensions),
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"{type_name(w)} {name}({point} p, {type_name(w)} amplitude, float octaves, "
            "float lacunarity, float diminish)"
        ),
    )


FRACTAL2D, FRACTAL3D = _fractal_node(2), _fractal_node(3)
