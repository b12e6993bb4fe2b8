"""WGSL helpers of the procedural noises, as the GLSL ones
(matc.backends.glsl.noise; semantics and the float64 reference in
matc.ir.noise): MaterialX's lookup3 hashing in `u32`, whose arithmetic wraps
and whose shifts are written with constant amounts below 32; i32 cells
reinterpreted as u32 by `u32(...)`; parameters are immutable, so what a
helper changes is a `var` copy. The coordinate rule (NaN is 0, the rest
clamped to ±2^23) runs before any float becomes an i32."""

from __future__ import annotations

from collections.abc import Callable

from matc.backends.wgsl.helpers import ISNAN, Helper
from matc.backends.wgsl.literals import wgsl_float, wgsl_type
from matc.ir import noise

INT_VECTORS = {2: "vec2i", 3: "vec3i"}
AXES = "xyz"


def _rotl(x: str, k: int) -> str:
    return f"(({x} << {k}u) | ({x} >> {32 - k}u))"


def _final_body(w: int) -> str:
    steps = zip("cabcabc", "bcabcab", noise.FINAL_ROTATIONS, strict=True)
    lines = [f"{t} ^= {s}; {t} -= {_rotl(s, k)};" for t, s, k in steps]
    return "\n    ".join(["var a = a_in;", "var b = b_in;", "var c = c_in;", *lines, "return c;"])


BJFINAL = Helper(
    "matc_bjfinal",
    ("a_in", "b_in", "c_in"),
    "lookup3's final mix of three words (MaterialX's mx_bjfinal)",
    _final_body,
    declaration=lambda w: "fn matc_bjfinal_f32(a_in: u32, b_in: u32, c_in: u32) -> u32",
    width=1,
)


def _seed(words: int) -> str:
    return f"0x{noise.hash_seed(words):08x}u"


def _hash(dimensions: int) -> Helper:
    """MaterialX's mx_hash_int of a 2D or 3D cell."""
    keys = [f"s + u32(c.{a})" for a in AXES[:dimensions]]
    if dimensions == 2:
        keys.append("s")
    name = f"matc_hash{dimensions}"
    return Helper(
        name,
        ("c",),
        f"MaterialX's mx_hash_int of {dimensions} ints: lookup3 of their words",
        lambda w: f"let s = {_seed(dimensions)};\n    return {BJFINAL.at(1)}({', '.join(keys)});",
        needs=(BJFINAL,),
        declaration=lambda w: f"fn {name}_f32(c: {INT_VECTORS[dimensions]}) -> u32",
        width=1,
    )


HASH2, HASH3 = _hash(2), _hash(3)


def _coord(dimensions: int) -> Helper:
    t, limit = wgsl_type(dimensions), wgsl_float(noise.NOISE_COORD_LIMIT)
    return Helper(
        "matc_noise_coord",
        ("p",),
        "the point noise hashes: NaN components 0, the rest clamped to ±2^23",
        lambda w: (
            f"return select(clamp(p, {t}(-{limit}), {t}({limit})), {t}(0.0), "
            f"{ISNAN.at(dimensions)}(p));"
        ),
        needs=(ISNAN,),
        width=dimensions,
    )


COORD2, COORD3 = _coord(2), _coord(3)
GRADIENT2 = Helper(
    "matc_gradient2",
    ("h_in", "x", "y"),
    "MaterialX's 2D mx_gradient_float: one of 8 directions",
    lambda w: (
        "let h = h_in & 7u;\n"
        "    let u = select(y, x, h < 4u);\n"
        "    let v = 2.0 * select(x, y, h < 4u);\n"
        "    return select(u, -u, (h & 1u) != 0u) + select(v, -v, (h & 2u) != 0u);"
    ),
    declaration=lambda w: "fn matc_gradient2_f32(h_in: u32, x: f32, y: f32) -> f32",
    width=1,
)
GRADIENT3 = Helper(
    "matc_gradient3",
    ("h_in", "x", "y", "z"),
    "MaterialX's 3D mx_gradient_float: towards one of the cube's 12 edges",
    lambda w: (
        "let h = h_in & 15u;\n"
        "    let u = select(y, x, h < 8u);\n"
        "    let v = select(select(z, x, h == 12u || h == 14u), y, h < 4u);\n"
        "    return select(u, -u, (h & 1u) != 0u) + select(v, -v, (h & 2u) != 0u);"
    ),
    declaration=lambda w: "fn matc_gradient3_f32(h_in: u32, x: f32, y: f32, z: f32) -> f32",
    width=1,
)


def _lattice(dimensions: int, point: str = "p") -> list[str]:
    """The point's cell `c` and fraction `f`, after the coordinate rule."""
    coord = (COORD2 if dimensions == 2 else COORD3).at(dimensions)
    return [
        f"let q = {coord}({point});",
        "let i = floor(q);",
        "let f = q - i;",
        f"let c = {INT_VECTORS[dimensions]}(i);",
    ]


def _corner_lines(dimensions: int, corner: tuple[int, ...], channels: int) -> list[str]:
    """The gradient at one corner of the cell (`g` and the corner's digits)."""
    digits = "".join(map(str, corner))
    it = INT_VECTORS[dimensions]
    cell = f"c + {it}({', '.join(map(str, corner))})" if any(corner) else "c"
    offsets = ", ".join(
        f"f.{a} - 1.0" if corner[d] else f"f.{a}" for d, a in enumerate(AXES[:dimensions])
    )
    gradient = (GRADIENT2 if dimensions == 2 else GRADIENT3).at(1)
    h = f"{(HASH2 if dimensions == 2 else HASH3).at(1)}({cell})"
    if channels == 1:
        return [f"let g{digits} = {gradient}({h}, {offsets});"]
    # mx_hash_vec3: the hash's low three bytes, one a channel (the gradient reads 3 bits)
    shifted = [f"h{digits}", f"h{digits} >> 8u", f"h{digits} >> 16u"]
    parts = ", ".join(f"{gradient}({h3}, {offsets})" for h3 in shifted)
    return [f"let h{digits} = {h};", f"let g{digits} = vec3f({parts});"]


def _perlin_body(dimensions: int, channels: int) -> Callable[[int], str]:
    scale = wgsl_float(noise.PERLIN_SCALE_2D if dimensions == 2 else noise.PERLIN_SCALE_3D)

    def body(w: int) -> str:
        lines = _lattice(dimensions)
        lines.append("let u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);")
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
    t, suffix = ("f32", "") if channels == 1 else ("vec3f", "_vec3")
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
        declaration=lambda w: f"fn {name}_f32(p: {wgsl_type(dimensions)}) -> {t}",
        width=1,
    )


PERLIN2, PERLIN2_VEC3 = _perlin(2, 1), _perlin(2, 3)
PERLIN3, PERLIN3_VEC3 = _perlin(3, 1), _perlin(3, 3)


def _perlins(dimensions: int) -> tuple[str, str]:
    """The float and the vec3 Perlin noise's names."""
    one, three = (PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3)
    return one.at(1), three.at(1)


def _offset(dimensions: int, offset: tuple[float, ...]) -> str:
    return f"{wgsl_type(dimensions)}({', '.join(wgsl_float(v) for v in offset)})"


def _vec_noise(dimensions: int, w: int, point: str, offset: tuple[float, ...]) -> str:
    """A width's noise of `point` as MaterialX builds it (matc.ir.noise.noise)."""
    one, three = _perlins(dimensions)
    if w == 1:
        return f"{one}({point})"
    if w < 4:
        return f"{three}({point})" + (".xy" if w == 2 else "")
    return f"vec4f({three}({point}), {one}({point} + {_offset(dimensions, offset)}))"


def _noise_node(dimensions: int) -> Helper:
    name = f"matc_noise{dimensions}d"
    offset = noise.NOISE_OFFSET_2D if dimensions == 2 else noise.NOISE_OFFSET_3D
    point = wgsl_type(dimensions)
    return Helper(
        name,
        ("p", "amplitude", "pivot"),
        f"noise{dimensions}d: MaterialX's Perlin noise times amplitude plus pivot",
        lambda w: f"return {_vec_noise(dimensions, w, 'p', offset)} * amplitude + pivot;",
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"fn {name}_{wgsl_type(w)}(p: {point}, amplitude: {wgsl_type(w)}, "
            f"pivot: {wgsl_type(w)}) -> {wgsl_type(w)}"
        ),
    )


NOISE2D, NOISE3D = _noise_node(2), _noise_node(3)


def _cell_node(dimensions: int) -> Helper:
    name = f"matc_cellnoise{dimensions}d"
    scale = wgsl_float(noise.BITS_SCALE)
    hash_ = (HASH2 if dimensions == 2 else HASH3).at(1)
    return Helper(
        name,
        ("p",),
        f"cellnoise{dimensions}d: MaterialX's mx_cell_noise_float, the cell's hash in [0, 1]",
        lambda w: "\n    ".join([*_lattice(dimensions), f"return f32({hash_}(c)) / {scale};"]),
        needs=(COORD2, HASH2) if dimensions == 2 else (COORD3, HASH3),
        declaration=lambda w: f"fn {name}_f32(p: {wgsl_type(dimensions)}) -> f32",
        width=1,
    )


CELLNOISE2D, CELLNOISE3D = _cell_node(2), _cell_node(3)


def _cell2_body(w: int) -> str:
    scale, hash_ = wgsl_float(noise.BITS_SCALE), HASH3.at(1)
    return f"return vec2f(f32({hash_}(vec3i(c, 0))), f32({hash_}(vec3i(c, 1)))) / {scale};"


def _cell3_body(w: int) -> str:
    scale, final = wgsl_float(noise.BITS_SCALE), BJFINAL.at(1)
    steps = [("a", "c", "b"), ("b", "a", "c"), ("c", "b", "a")] * 2
    mix = [
        f"{x} -= {y}; {x} ^= {_rotl(y, k)}; {y} += {z};"
        for (x, y, z), k in zip(steps, noise.MIX_ROTATIONS, strict=True)
    ]
    return "\n    ".join(
        [
            f"let s = {_seed(4)};",
            "var a = s + u32(cell.x);",
            "var b = s + u32(cell.y);",
            "var c = s + u32(cell.z);",
            *mix,
            f"return vec3f(f32({final}(a, b, c)), f32({final}(a + 1u, b, c)), "
            f"f32({final}(a + 2u, b, c))) / {scale};",
        ]
    )


CELL2 = Helper(
    "matc_cell2",
    ("c",),
    "MaterialX's mx_cell_noise_vec3 of a 2D cell, its x and y",
    _cell2_body,
    needs=(HASH3,),
    declaration=lambda w: "fn matc_cell2_f32(c: vec2i) -> vec2f",
    width=1,
)
CELL3 = Helper(
    "matc_cell3",
    ("cell",),
    "MaterialX's mx_cell_noise_vec3 of a 3D cell: one lookup3 mix, finished three ways",
    _cell3_body,
    needs=(BJFINAL,),
    declaration=lambda w: "fn matc_cell3_f32(cell: vec3i) -> vec3f",
    width=1,
)


def _worley_body(dimensions: int) -> Callable[[int], str]:
    t, it = wgsl_type(dimensions), INT_VECTORS[dimensions]
    start = wgsl_float(noise.WORLEY_START)
    axes = AXES[:dimensions]
    cell = (CELL2 if dimensions == 2 else CELL3).at(1)

    def body(w: int) -> str:
        lines = _lattice(dimensions)
        lines.append(f"var d = vec2f({start});")
        indent = "    "
        for depth, a in enumerate(axes):
            lines.append(f"{indent * depth}for (var {a} = -1; {a} <= 1; {a}++) {{")
        inner = indent * dimensions
        step = f"{it}({', '.join(axes)})"
        lines += [
            f"{inner}let diff = {t}({step}) + (({cell}(c + {step}) - 0.5) * jitter + 0.5) - f;",
            f"{inner}let dist = dot(diff, diff);",
            f"{inner}if (dist < d.x) {{ d = vec2f(dist, d.x); }} "
            "else if (dist < d.y) { d.y = dist; }",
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
        declaration=lambda w: f"fn {name}_f32(p: {wgsl_type(dimensions)}, jitter: f32) -> vec2f",
        width=1,
    )


WORLEYNOISE2D, WORLEYNOISE3D = _worley_node(2), _worley_node(3)


def _fractal_body(dimensions: int) -> Callable[[int], str]:
    offset = noise.FRACTAL_OFFSET_2D if dimensions == 2 else noise.FRACTAL_OFFSET_3D
    lowest, highest = wgsl_float(noise.OCTAVES_MIN + 1), wgsl_float(noise.OCTAVES_MAX)
    limit = wgsl_float(noise.FRACTAL_LIMIT)

    def body(w: int) -> str:
        one, three = _perlins(dimensions)
        octave = {
            1: f"{one}(p)",
            2: f"vec2f({one}(p), {one}(m))",
            3: f"{three}(p)",
            4: f"vec4f({three}(p), {one}(m))",
        }[w]
        t = wgsl_type(w)
        return "\n    ".join(
            [
                "var n = 1;",
                f"if (octaves >= {lowest}) {{ n = i32(min(octaves, {highest})); }}",
                "var p = p_in;",
                f"var m = p_in + {_offset(dimensions, offset)};",
                # a NaN diminish is 0 (every comparison false), the rest clamped
                f"let d = select(select(select(0.0, -{limit}, diminish < 0.0), {limit}, "
                f"diminish > 0.0), diminish, abs(diminish) <= {limit});",
                f"var total = {t}(0.0);",
                "var a = 1.0;",
                f"for (var i = 0; i < {noise.OCTAVES_MAX}; i++) {{",
                "    if (i >= n) { break; }",
                f"    total = clamp(total + clamp(a * {octave}, {t}(-{limit}), {t}({limit})), "
                f"{t}(-{limit}), {t}({limit}));",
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
    point = wgsl_type(dimensions)
    return Helper(
        name,
        ("p_in", "amplitude", "octaves", "lacunarity", "diminish"),
        f"fractal{dimensions}d: MaterialX's mx_fractal_noise, 1 to 16 octaves of Perlin noise",
        _fractal_body(dimensions),
        needs=(PERLIN2, PERLIN2_VEC3) if dimensions == 2 else (PERLIN3, PERLIN3_VEC3),
        declaration=lambda w: (
            f"fn {name}_{wgsl_type(w)}(p_in: {point}, amplitude: {wgsl_type(w)}, "
            f"octaves: f32, lacunarity: f32, diminish: f32) -> {wgsl_type(w)}"
        ),
    )


FRACTAL2D, FRACTAL3D = _fractal_node(2), _fractal_node(3)
