"""The MaterialX mapping: each MaterialX standard-library node name and what it
is in `.mat` (a primitive or std node, with MaterialX's inputs named as that
node's ports, or a language construct), and why the others are not covered.
MaterialX import and export and the coverage measure
(bench/materialx_coverage.py, docs/materialx-coverage.md) read it; nothing
else spells a MaterialX name.

A MaterialX node listed here is mapped by its entry. One that is not listed
but shares its name with a matc node (a primitive or std node added later:
`sin`) is mapped to it, unless `NOT_BY_POSITION` says why that would be wrong:
input to port by name where the names are the same, else by position where
MaterialX names its inputs as operands only (`in`, `in1`, `iny`), as the math
nodes do. Any other node needs its entry here.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Construct(Enum):
    """The language's syntax that does a MaterialX node's work."""

    SWIZZLE = "swizzle"  # `.x`, `.rgb`: separate2/3/4 (one output each), extract
    CONSTRUCTOR = "vector constructor"  # vec3(a, b, c): combine2/3/4
    CONVERSION = "promotion or swizzle"  # a float splats, vec3 -> vec4 pads alpha 1, .xy narrows
    LITERAL = "a literal"  # a number, a vector, a #colour: constant


@dataclass(frozen=True)
class Name:
    """One MaterialX node and its `.mat` counterpart."""

    materialx: str
    matc: str = ""  # a primitive's or std node's name; "" for a construct
    ports: tuple[tuple[str, str], ...] = ()  # (MaterialX input, matc port)
    construct: Construct | None = None
    # Inputs `.mat` takes only at MaterialX's default (the node is then partly covered).
    at_default: tuple[str, ...] = ()
    # Uniform inputs the construct spells in its text (extract's index: `.y`).
    spelled: tuple[str, ...] = ()
    # Export: inputs written as these constants (exp2 is power with in1 = 2).
    values: tuple[tuple[str, float], ...] = ()
    # Export: MaterialX's node decides on floats (ifgreatereq's value1 and value2),
    # so a vector is written one component at a time and combined.
    per_component: bool = False
    # Import: inputs written at the node's type (MaterialX's "FA" noises: a float
    # amplitude for a vector result, which the .mat node's width follows).
    widened: tuple[str, ...] = ()
    # Export: inputs MaterialX takes as floats at every type (noise's pivot): a
    # wider value has no counterpart (E040).
    floats: tuple[str, ...] = ()
    # Export: MaterialX's integer inputs (fractal's octaves), written as the
    # integer the .mat node makes of a constant (E040 for any other value).
    integers: tuple[str, ...] = ()
    # Inputs that are the matc node's named options, not ports (image's address
    # modes, filter and default: matc.interop.materialx_texture).
    options: tuple[str, ...] = ()


def _same(materialx: str, matc: str, *ports: str) -> Name:
    """A node whose inputs pair with the matc node's ports in order."""
    names = ports[::2], ports[1::2]
    return Name(materialx, matc, tuple(zip(*names, strict=True)))


_COMPOSITE = ("mix",)  # compositing's blend amount: `.mat`'s blend nodes have none

NAMES: tuple[Name, ...] = (
    # math
    _same("add", "add", "in1", "a", "in2", "b"),
    _same("subtract", "subtract", "in1", "a", "in2", "b"),
    _same("multiply", "multiply", "in1", "a", "in2", "b"),
    _same("divide", "divide", "in1", "a", "in2", "b"),
    _same("modulo", "mod", "in1", "x", "in2", "y"),
    _same("power", "power", "in1", "x", "in2", "y"),
    _same("absval", "abs", "in", "x"),
    _same("ln", "log", "in", "x"),
    _same("sqrt", "sqrt", "in", "x"),
    _same("sign", "sign", "in", "x"),
    _same("fract", "fract", "in", "x"),
    _same("min", "min", "in1", "x", "in2", "y"),
    _same("max", "max", "in1", "x", "in2", "y"),
    _same("clamp", "clamp", "in", "x", "low", "min", "high", "max"),
    _same("dotproduct", "dot", "in1", "a", "in2", "b"),
    _same("magnitude", "length", "in", "x"),
    # MaterialX's normalize of a zero vector is undefined; the primitive's is zero.
    _same("normalize", "normalize", "in", "x"),
    _same("distance", "distance", "in1", "a", "in2", "b"),
    # Named alike, listed for export, which writes their inputs without MaterialX's
    # library. round: MaterialX leaves halfway cases to GLSL's round, matc's go to even.
    *(_same(n, n, "in", "x") for n in ("floor", "ceil", "round", "exp")),
    *(_same(n, n, "in", "x") for n in ("sin", "cos", "tan", "asin", "acos")),
    _same("atan2", "atan2", "iny", "y", "inx", "x"),
    # adjustment
    _same(
        "remap",
        "remap",
        *("in", "x", "inlow", "from_min", "inhigh", "from_max"),
        *("outlow", "to_min", "outhigh", "to_max"),
    ),
    # Alike for low < high; where low >= high MaterialX tests in >= high first (1), and
    # smoothstep divides by high - low (0 where they are equal).
    _same("smoothstep", "smoothstep", "in", "x", "low", "edge0", "high", "edge1"),
    _same("contrast", "contrast", "in", "c", "amount", "amount", "pivot", "pivot"),
    _same("hsvadjust", "hsvadjust", "in", "c", "amount", "amount"),
    Name(
        "colorcorrect",
        "colorcorrect",
        (("in", "c"),)
        + tuple(
            (n, n)
            for n in ("hue", "saturation", "gamma", "lift", "gain", "contrast")
            + ("contrastpivot", "exposure")
        ),
    ),
    # std range and place2d take doclamp and operationorder as float ports (0 or 1);
    # MaterialX's are a boolean and an integer, which `.mat` does not have yet.
    Name(
        "range",
        "range",
        tuple((n, n) for n in ("in", "inlow", "inhigh", "gamma", "outlow", "outhigh")),
        at_default=("doclamp",),
    ),
    Name(
        "place2d",
        "place2d",
        tuple((n, n) for n in ("texcoord", "pivot", "scale", "rotate", "offset")),
        at_default=("operationorder",),
    ),
    # compositing: MaterialX's bg is the base, fg the layer over it
    _same("mix", "lerp", "bg", "x", "fg", "y", "mix", "t"),
    # std/compositing.mat: plus, minus, burn, dodge, over, in, ... by name, with mix
    Name("overlay", "overlay", (("bg", "a"), ("fg", "b")), at_default=_COMPOSITE),
    Name("difference", "difference", (("bg", "a"), ("fg", "b")), at_default=_COMPOSITE),
    Name("screen", "screen", (("bg", "a"), ("fg", "b")), at_default=_COMPOSITE),
    # channel
    Name("combine2", ports=(("in1", ""), ("in2", "")), construct=Construct.CONSTRUCTOR),
    Name(
        "combine3", ports=(("in1", ""), ("in2", ""), ("in3", "")), construct=Construct.CONSTRUCTOR
    ),
    Name(
        "combine4",
        ports=(("in1", ""), ("in2", ""), ("in3", ""), ("in4", "")),
        construct=Construct.CONSTRUCTOR,
    ),
    Name("separate2", ports=(("in", ""),), construct=Construct.SWIZZLE),
    Name("separate3", ports=(("in", ""),), construct=Construct.SWIZZLE),
    Name("separate4", ports=(("in", ""),), construct=Construct.SWIZZLE),
    Name("extract", ports=(("in", ""),), construct=Construct.SWIZZLE, spelled=("index",)),
    Name("convert", ports=(("in", ""),), construct=Construct.CONVERSION),
    # vector (issue 13's primitives; reflect's and refract's MaterialX normal
    # defaults to the world normal, which `.mat` takes only as an argument)
    _same("crossproduct", "cross", "in1", "a", "in2", "b"),
    _same("reflect", "reflect", "in", "i", "normal", "n"),
    _same("refract", "refract", "in", "i", "normal", "n", "ior", "eta"),
    # conditional: ifgreater, ifgreatereq and ifequal pair with matc's by name (the
    # same ports); MaterialX's value1 and value2 are floats, so export writes a
    # vector condition one component at a time (EXPORT_ONLY, below). matc's select
    # is ifgreater(mask, 0.5, a, b).
    # rgbtohsv and hsvtorgb pair by name too (port `in`; MaterialX's color3 and color4
    # forms are one matc node); export writes a float or vec2 as the color3 it
    # promotes to (EXPORT_ONLY, COLOUR3_ONLY).
    # procedural
    Name("constant", ports=(("value", ""),), construct=Construct.LITERAL),
    # the noises (ir/noise.py: MaterialX's algorithms and hashing, the same pixels)
    *(
        Name(
            f"noise{d}d",
            f"noise{d}d",
            ((point, point), ("amplitude", "amplitude"), ("pivot", "pivot")),
            widened=("amplitude",),
            floats=("pivot",),
        )
        for d, point in ((2, "texcoord"), (3, "position"))
    ),
    *(
        Name(
            f"fractal{d}d",
            f"fractal{d}d",
            ((point, point), *((n, n) for n in ("amplitude", "octaves", "lacunarity", "diminish"))),
            widened=("amplitude",),
            integers=("octaves",),
        )
        for d, point in ((2, "texcoord"), (3, "position"))
    ),
    *(
        Name(f"cellnoise{d}d", f"cellnoise{d}d", ((p, p),))
        for d, p in ((2, "texcoord"), (3, "position"))
    ),
    # style 0 (distance) only: MaterialX's float is F1 (.x of matc's (F1, F2)), its
    # vector2 the node; its vector3 (F3) is not covered
    *(
        Name(
            f"worleynoise{d}d",
            f"worleynoise{d}d",
            ((p, p), ("jitter", "jitter")),
            at_default=("style",),
        )
        for d, p in ((2, "texcoord"), (3, "position"))
    ),
    # std/pattern.mat by name; staggered a float port there, as range's doclamp
    *(
        Name(
            n,
            n,
            tuple((i, i) for i in ("texcoord", "uvtiling", "uvoffset", size)),
            at_default=("staggered",),
        )
        for n, size in (
            ("grid", "thickness"),
            ("crosshatch", "thickness"),
            ("tiledcircles", "size"),
            ("tiledcloverleafs", "size"),
            ("tiledhexagons", "size"),
        )
    ),
    # geometric and texture: `.mat` has one UV set; image's options are the texture's
    Name("texcoord", "texcoord", at_default=("index",)),
    Name(
        "image",
        "texture",
        (("file", "file"), ("texcoord", "uv")),
        at_default=("layer", "framerange", "frameoffset", "frameendaction"),
        options=("uaddressmode", "vaddressmode", "filtertype", "default"),
    ),
)

BY_MATERIALX: dict[str, Name] = {n.materialx: n for n in NAMES}

# Export only: a matc node written as a MaterialX node whose other inputs keep
# their defaults (subtract's in1 is 0), which import reads as that node.
EXPORT_ONLY: tuple[Name, ...] = (
    Name("subtract", "negate", (("in2", "x"),)),
    Name("normalize", "safe_normalize", (("in", "v"),)),  # std's, as the primitive
    Name("power", "exp2", (("in2", "x"),), values=(("in1", 2.0),)),
    # step(edge, x) is 1 where x >= edge, 0 where not or where either is NaN
    Name(
        "ifgreatereq",
        "step",
        (("value1", "x"), ("value2", "edge")),
        values=(("in1", 1.0), ("in2", 0.0)),
        per_component=True,
    ),
    # the conditionals (see "conditional" above), one per component
    *(
        Name(n, n, tuple((p, p) for p in ("value1", "value2", "in1", "in2")), per_component=True)
        for n in ("ifgreater", "ifgreatereq", "ifequal")
    ),
    Name(
        "ifgreater",
        "select",
        (("value1", "mask"), ("in1", "a"), ("in2", "b")),
        values=(("value2", 0.5),),
        per_component=True,
    ),
    *(Name(n, n, (("in", "in"),)) for n in ("rgbtohsv", "hsvtorgb")),
)

# What export writes for a matc node or std node: the first entry naming it
# (add, not plus; multiply, not inside).
BY_MATC: dict[str, Name] = {n.matc: n for n in reversed((*NAMES, *EXPORT_ONLY)) if n.matc}

# The MaterialX nodes defined for float, color3 and color4 only, not vectors
# (export writes a vector there as a colour, a vec2 padded to color3) ...
COLOUR_ONLY = frozenset(
    ("burn", "difference", "disjointover", "dodge", "in", "inside", "mask", "matte")
    + ("minus", "out", "outside", "over", "overlay", "plus", "premult", "screen", "unpremult")
    + ("colorcorrect", "hsvadjust", "luminance", "saturate")
)
# ... or color3 and color4 only (a float splats to a color3, a vec2 is padded) ...
COLOUR3_ONLY = frozenset(("hsvtorgb", "rgbtohsv"))
# ... those whose result is a colour over vector and float inputs (the patterns) ...
COLOUR_RESULT = frozenset(
    ("checkerboard", "crosshatch", "grid", "tiledcircles", "tiledcloverleafs", "tiledhexagons")
)
# ... and those whose operands are vector2-4 only (export writes a float as (x, 0)).
VECTORS_ONLY = frozenset(("distance", "dotproduct", "magnitude", "normalize"))
# ... or vector3 only (a float or vec2 padded with 0; a vec4 is E040).
VECTOR3_ONLY = frozenset(("crossproduct", "reflect", "refract"))

# Why a same-named matc node must not be paired with a MaterialX node by position.
NOT_BY_POSITION: dict[str, str] = {
    "saturate": "MaterialX's saturate is a colour saturation (std saturation), not clamp(x, 0, 1)",
    "luminance": "std luminance has Rec. 709 weights; MaterialX's takes lumacoeffs "
    "(ACEScg's by default) and gives a colour",
    "dot": "MaterialX's dot passes its input through (a graph's organisation), "
    "not the dot product (its dotproduct)",
}

# MaterialX's value types that `.mat` has, as widths (import's values, params, ports).
WIDTHS: dict[str, int] = {
    "float": 1,
    "vector2": 2,
    "vector3": 3,
    "vector4": 4,
    "color3": 3,
    "color4": 4,
}
