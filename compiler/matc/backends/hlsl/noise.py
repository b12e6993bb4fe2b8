"""HLSL helpers of the procedural noises, as the GLSL ones
(matc.backends.glsl.noise; semantics and the float64 reference in
matc.ir.noise): MaterialX's lookup3 hashing in `uint`, which wraps; int cells
reinterpreted by `asuint`; the coordinate rule (NaN is 0, found from the bits
by matc_isnan, the rest clamped to ±2^23) before any float becomes an int."""

from __future__ import annotations

from collections.abc import Callable

from matc.backends.helpers import Helper
from matc.backends.hlsl.helpers import ISNAN
from matc.backends.hlsl.literals import hlsl_float, hlsl_type
from matc.ir import noise

INT_VECTORS = {2: "int2", 3: "int3"}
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
    declaration=lambda w: "uint matc_bjfinal(uint a, uint b, uint c)",
    width=1,
)


def _seed(words: int) -> str:
    return f"0x{noise.hash_seed(words):08x}u"


def _hash(dimensions: int) -> Helper:
    """MaterialX's mx_hash_int of a 2D or 3D cell."""
    keys = [f"s + asuint(c.{a})" for a in AXES[:dimensions]]
    if dimensions == 2:
        keys.append("s")
    return Helper(
        f"matc_hash{dimensions}",
        ("c",),
        f"MaterialX's mx_hash_int of {dimensions} ints: lookup3 of their words",
        lambda w: f"uint s = {_seed(dimensions)};\n    return matc_bjfinal({', '.join(keys)});",
        needs=(BJFINAL,),
        declaration=lambda w: f"uint matc_hash{dimensions}({INT_VECTORS[dimensions]} c)",
        width=1,
    )


HASH2, HASH3 = _hash(2), _hash(3)


def _coord(dimensions: int) -> Helper:
    t, limit = hlsl_type(dimensions), hlsl_float(noise.NOISE_COORD_LIMIT)
    return Helper(
        "matc_noise_coord",
        ("p",),
        "the point noise hashes: NaN components 0, the rest clamped to ±2^23",
        lambda w: f"return matc_isnan(p) ? ({t})0.0 : clamp(p, -{limit}, {limit});",
        needs=(ISNAN,),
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
    declaration=lambda w: "float matc_gradient2(uint h, float x, float y)",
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
    declaration=lambda w: "float matc_gradient3(uint h, float x, float y, float z)",
    width=1,
)


def _lattice(dimensions: int) -> list[str]:
    """The point's cell `c` and fraction `f`, after the coordinate rule."""
    t = hlsl_type(dimensions)
    return [
        f"{t} q = matc_noise_coord(p);",
        f"{t} i = floor(q);",
        f"{t} f = q - i;",
        f"{INT_VECTORS[dimensions]} c = ({INT_VECTORS[dimensions]})i;",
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
    return [f"uint h{digits} = {h};", f"float3 g{digits} = float3({parts});"]


def _perlin_body(dimensions: int, channels: int) -> Callable[[int], str]:
    scale = hlsl_float(noise.PERLIN_SCALE_2D if dimensions == 2 else noise.PERLIN_SCALE_3D)
    point = hlsl_type(dimensions)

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
    t, suffix = ("float", "") if channels == 1 else ("float3", "_vec3")
    name = f"matc_perlin{dimensions}{suffix}"
    return Helper(
        name,
        ("p",),
        f"MaterialX's mx_perlin_noise_{'float' if channels == 1 else 'vec3'} of a "
        f"{dimensions}D point",
        _perlin_body(dimensions, channels),
        needs=(
            COORD2 if dimensions == 2 else COORD3,
            HASH2 if dimensions == 2 else HASH3,
            GRADIENT2 if dimensions == 2 else GRADIENT3,
        ),
        declaration=lambda w: f"{t} {name}({hlsl_type(dimensions)} p)",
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
    moved = f"{point} + {hlsl_type(dimensions)}({', '.join(hlsl_float(v) for v in offset)})"
    return f"float4(matc_perlin{dimensions}_vec3({point}), matc_perlin{dimensions}({moved}))"


def _noise_node(dimensions: int) -> Helper:
    name = f"matc_noise{dimensions}d"
    offset = noise.NOISE_OFFSET_2D if dimensions == 2 else noise.NOISE_OFFSET_3D
    point = hlsl_type(dimensions)
    return Helper(
        name,
        ("p", "amplitude", "pivot"),
        f"noise{dimensions}d: MaterialX's Perlin noise times amplitude plus pivot",
        lambda w: f"return {_vec_noise(dimensions, w, 'p', offset)} * amplitude + pivot;",
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"{hlsl_type(w)} {name}({point} p, {hlsl_type(w)} amplitude, {hlsl_type(w)} pivot)"
        ),
    )


NOISE2D, NOISE3D = _noise_node(2), _noise_node(3)


def _cell_node(dimensions: int) -> Helper:
    name = f"matc_cellnoise{dimensions}d"
    scale = hlsl_float(noise.BITS_SCALE)
    return Helper(
        name,
        ("p",),
        f"cellnoise{dimensions}d: MaterialX's mx_cell_noise_float, the cell's hash in [0, 1]",
        lambda w: (
            "\n    ".join(_lattice(dimensions))
            + f"\n    return (float)matc_hash{dimensions}(c) / {scale};"
        ),
        needs=(COORD2, HASH2) if dimensions == 2 else (COORD3, HASH3),
        declaration=lambda w: f"float {name}({hlsl_type(dimensions)} p)",
        width=1,
    )


CELLNOISE2D, CELLNOISE3D = _cell_node(2), _cell_node(3)


def _cell2_body(w: int) -> str:
    scale = hlsl_float(noise.BITS_SCALE)
    return f"return float2((float)matc_hash3(int3(c, 0)), (float)matc_hash3(int3(c, 1))) / {scale};"


def _cell3_body(w: int) -> str:
    scale = hlsl_float(noise.BITS_SCALE)
    r = noise.MIX_ROTATIONS
    steps = [("a", "c", "b"), ("b", "a", "c"), ("c", "b", "a")] * 2
    mix = [
        f"{x} -= {y}; {x} ^= {_rotl(y, k)}; {y} += {z};"
        for (x, y, z), k in zip(steps, r, strict=True)
    ]
    return "\n    ".join(
        [
            f"uint s = {_seed(4)};",
            "uint a = s + asuint(cell.x);",
            "uint b = s + asuint(cell.y);",
            "uint c = s + asuint(cell.z);",
            *mix,
            "return float3((float)matc_bjfinal(a, b, c), (float)matc_bjfinal(a + 1u, b, c), "
            f"(float)matc_bjfinal(a + 2u, b, c)) / {scale};",
        ]
    )


CELL2 = Helper(
    "matc_cell2",
    ("c",),
    "MaterialX's mx_cell_noise_vec3 of a 2D cell, its x and y",
    _cell2_body,
    needs=(HASH3,),
    declaration=lambda w: "float2 matc_cell2(int2 c)",
    width=1,
)
CELL3 = Helper(
    "matc_cell3",
    ("cell",),
    "MaterialX's mx_cell_noise_vec3 of a 3D cell: one lookup3 mix, finished three ways",
    _cell3_body,
    needs=(BJFINAL,),
    declaration=lambda w: "float3 matc_cell3(int3 cell)",
    width=1,
)


def _worley_body(dimensions: int) -> Callable[[int], str]:
    t, it = hlsl_type(dimensions), INT_VECTORS[dimensions]
    start = hlsl_float(noise.WORLEY_START)
    axes = AXES[:dimensions]

    def body(w: int) -> str:
        lines = _lattice(dimensions)
        lines.append(f"float2 d = float2({start}, {start});")
        indent = "    "
        for depth, a in enumerate(axes):
            lines.append(f"{indent * depth}for (int {a} = -1; {a} <= 1; ++{a}) {{")
        inner = indent * dimensions
        step = f"{it}({', '.join(axes)})"
        lines += [
            f"{inner}{t} r = matc_cell{dimensions}(c + {step});",
            f"{inner}{t} diff = ({t}){step} + ((r - 0.5) * jitter + 0.5) - f;",
            f"{inner}float dist = dot(diff, diff);",
            f"{inner}if (dist < d.x) d = float2(dist, d.x);",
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
        declaration=lambda w: f"float2 {name}({hlsl_type(dimensions)} p, float jitter)",
        width=1,
    )


WORLEYNOISE2D, WORLEYNOISE3D = _worley_node(2), _worley_node(3)


def _fractal_body(dimensions: int) -> Callable[[int], str]:
    offset = noise.FRACTAL_OFFSET_2D if dimensions == 2 else noise.FRACTAL_OFFSET_3D
    point = hlsl_type(dimensions)
    moved = f"{point}({', '.join(hlsl_float(v) for v in offset)})"
    lowest, highest = hlsl_float(noise.OCTAVES_MIN + 1), hlsl_float(noise.OCTAVES_MAX)
    limit = hlsl_float(noise.FRACTAL_LIMIT)

    def body(w: int) -> str:
        one, three = f"matc_perlin{dimensions}", f"matc_perlin{dimensions}_vec3"
        octave = {
            1: f"{one}(p)",
            2: f"float2({one}(p), {one}(m))",
            3: f"{three}(p)",
            4: f"float4({three}(p), {one}(m))",
        }[w]
        t = hlsl_type(w)
        return "\n    ".join(
            [
                "int n = 1;",
                f"if (octaves >= {lowest}) n = (int)min(octaves, {highest});",
                # a NaN diminish is 0 (every comparison false), the rest clamped
                f"float d = abs(diminish) <= {limit} ? diminish : "
                f"(diminish > 0.0 ? {limit} : (diminish < 0.0 ? -{limit} : 0.0));",
                f"{point} m = p + {moved};",
                f"{t} total = ({t})0.0;",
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
    point = hlsl_type(dimensions)
    return Helper(
        name,
        ("p", "amplitude", "octaves", "lacunarity", "diminish"),
        f"fractal{dimensions}d: MaterialX's mx_fractal_noise, 1 to 16 octaves of Perlin noise",
        _fractal_body(dimensions),
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"{hlsl_type(w)} {name}({point} p, {hlsl_type(w)} amplitude, float octaves, "
            "float lacunarity, float diminish)"
        ),
    )


FRACTAL2D, FRACTAL3D = _fractal_node(2), _fractal_node(3)
