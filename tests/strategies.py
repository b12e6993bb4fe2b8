"""Hypothesis strategies: random well-typed .mat files, and mutations of them.

`materials()` draws the text of a file of one or two materials. Every value's
width is tracked while it is drawn, so each material is well-typed by
construction: generic node arguments are at most the node's width (narrower
ones are promoted), the texture's `uv` is at most a vec2, vector constructors
get components that add up exactly (or one float), swizzles only name
components the value has, and output fields get values no wider than they
accept. Everything else is drawn freely: every callable node of the library,
operator sugar with the fewest or with extra parentheses, positional and named
arguments, params of every type with and without defaults, bindings written in
any order (they are order-independent, and several may share a line), shading
and blend settings with cutoffs, names that GLSL reserves or that shadow the
language's own words, odd number spellings and edge values, comments, blank
lines, tabs and CRLF line ends.

`constant_only=True` draws materials whose outputs depend on constants alone
(no texture, texcoord or param), for comparing the optimiser against -O0.
`lift_literals=True` makes every literal a param and reads every value once,
so a GLSL compiler knows no value and can drop no input. The other options
switch on what the known bugs trip over (see `materials`).

`with_unused_nodes()` draws a file twice: as it is, and with bindings no
output reads over values that narrowing cuts (partially constant vectors that
an output reads in part), for checking that they change nothing.

`mutated()` draws the bytes of a generated file after random damage.

Files read textures as `textures/<name>.png`: the tests write the .mat into a
folder with a `textures` link to examples/textures.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from matc.ir.nodes import BY_NAME, operand_width
from matc.syntax.lexer import keywords

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
TEXTURE_FILES = tuple(sorted(p.name for p in (EXAMPLES / "textures").glob("*.png")))

# The language's reserved words, from the grammar (names must avoid them).
KEYWORDS = keywords()
TYPE_NAMES = {1: "float", 2: "vec2", 3: "vec3", 4: "vec4"}

# Locals the GLSL backend declares in main() (a binding of that name once
# collided with them; the namer reserves them now).
MAIN_LOCALS = ("lit", "surface_normal", "light_dir", "view_dir")
# GLSL 4.x reserved words that matc.backends.names once did not know (bug 1):
# a name among them was written into the shader as it is.
UNLISTED_GLSL_WORDS = frozenset(
    """
samplerBuffer isamplerBuffer usamplerBuffer sampler2DMS isampler2DMS usampler2DMS
sampler2DMSArray isampler2DMSArray usampler2DMSArray samplerCubeArray
isamplerCubeArray usamplerCubeArray samplerCubeArrayShadow sampler2DRectShadow
isampler2DRect usampler2DRect isampler1DArray usampler1DArray isampler2DArray
usampler2DArray image1DArray image2DArray iimage1D iimage2D iimage3D uimage1D uimage2D
uimage3D imageBuffer iimageBuffer uimageBuffer image2DRect imageCubeArray
image2DMS image2DMSArray iimageCube uimageCube image1DShadow image2DShadow
""".split()
)

# Names that are legal in .mat but need care in GLSL (the namer's job), or that
# shadow node, field and setting names of the language.
TRICKY_NAMES = (
    *MAIN_LOCALS,
    # GLSL keywords, types, built-ins and interface names the namer knows
    "float",
    "vec3",
    "vec4",
    "int",
    "main",
    "in",
    "out",
    "uniform",
    "const",
    "discard",
    "sample",
    "patch",
    "input",
    "half",
    "filter",
    "pow",
    "mix",
    "dot",
    "texture",
    "normalize",
    "isnan",
    "clamp",
    "min",
    "max",
    "log",
    "sqrt",
    "abs",
    "mod",
    "sign",
    "TexCoord",
    "Normal",
    "FragColor",
    "ViewDir",
    "LightColor",
    "LightDirStatic",
    "MVP",
    "VertexPosition",
    "blinn_phong",
    "sampler2D",
    "lowp",
    "precise",
    "true",
    "false",
    # names the namer rewrites, and what they are rewritten to
    "gl_Position",
    "gl_x",
    "m_gl_x",
    "matc_divide",
    "matc_saturate",
    "matc_x",
    "m_matc_x",
    "a__b",
    "a_b",
    "__x",
    "_",
    "x__",
    "float_",
    "float_2",
    "vec3_",
    "texture_",
    "add_value",
    "multiply_value",
    "wood_tex",
    "wood_tex_2",
    "checker_tex",
    # function-local names of the generated helpers and lighting
    "n_dot_l",
    "cos_l",
    "n_dot_h",
    "highlight",
    "ambient",
    "direct",
    "length_squared",
    "at_zero",
    "diffuse",
    "specular",
    "shininess",
    "fallback",
    "position",
    "normal",
    "tangent",
    "to_eye",
    "c",
    "h",
    "l",
    "n",
    "v",
    "a",
    "b",
    "x",
    "y",
    "t",
    # the language's own vocabulary (not reserved: they are names in a binding)
    "color",
    "alpha",
    "add",
    "negate",
    "texcoord",
    "vec2",
    "lerp",
    "unlit",
    "opaque",
    "masked",
    "translucent",
    "uv",
    "file",
)

_PLAIN_NAME = st.from_regex(r"[a-z][a-z0-9_]{0,5}", fullmatch=True)

ATOM, UNARY, PRODUCT, SUM = 100, 30, 20, 10

# Number spellings: integers, decimals, leading/trailing dots, exponents.
_SMALL_NUMBERS = st.one_of(
    st.integers(0, 20).map(str),
    st.sampled_from(
        [
            "0.5",
            "0.25",
            ".5",
            "1.",
            "2.0",
            "1e-3",
            "2.5e-1",
            "1E2",
            "3e+0",
            "0.0",
            "00",
            "0.1",
            "0.75",
            "10",
            "255",
            "1.5",
            "4",
            "0.001",
        ]
    ),
    st.floats(0, 100, allow_nan=False, allow_infinity=False).map(lambda f: repr(round(f, 4))),
)
_EDGE_NUMBERS = st.sampled_from(
    [
        "1e30",
        "3.4028235e38",
        "1e-40",
        "5e-324",
        "1e-30",
        "65504",
        "16777217",
        "1e20",
        "0.1e-10",
        "123456789",
        "1e38",
        "400",  # power(10, 400) overflows even float64
        "1000",
    ]
)
_ANY_NUMBER = st.one_of(_SMALL_NUMBERS, _SMALL_NUMBERS, _SMALL_NUMBERS, _EDGE_NUMBERS)


@dataclass
class _Value:
    text: str
    width: int
    prec: int


@dataclass
class _Name:
    name: str
    width: int
    constant: bool  # depends on constants only
    safe: bool = False  # moderate literals only, names nothing: a param default may name it


@dataclass
class _Gen:
    draw: st.DrawFn
    constant_only: bool
    safe_numbers: bool = False  # only moderate literals, no power, exp, exp2: cannot overflow
    names: list[_Name] = field(default_factory=list)
    # When a list: every literal becomes a param with that default (its statement
    # goes here), so the GLSL compiler knows no value and can fold nothing away.
    lifted: list[str] | None = None
    # With `lifted`: every name, texcoord() and texture file is read once, so no
    # two operands are the same value (x - x is 0 to a GLSL compiler, too).
    used: set[str] = field(default_factory=set)
    # Partially constant bindings (unused_nodes): how many leading components are constant.
    prefixes: dict[str, int] = field(default_factory=dict)
    # Those an output reads in part (narrowing cuts them).
    cut: list[_Name] = field(default_factory=list)

    # ---- small helpers ----

    def coin(self, p: float = 0.5) -> bool:
        return bool(self.draw(st.integers(0, 999)) < p * 1000)  # floats favour 0.0

    def pick(self, items: Any) -> Any:
        return self.draw(st.sampled_from(list(items)))

    def number(self) -> str:
        return str(self.draw(_SMALL_NUMBERS if self.safe_numbers else _ANY_NUMBER))

    def literal(self, text: str, width: int) -> str:
        if self.lifted is None:
            return text
        name = f"K_{len(self.lifted)}"
        self.lifted.append(f"param {name}: {TYPE_NAMES[width]} = {text}")
        return name

    def atom(self, value: _Value) -> str:
        return value.text if value.prec >= ATOM else f"({value.text})"

    def maybe_parens(self, value: _Value) -> _Value:
        """Redundant parentheses now and then: the parser drops them."""
        if self.coin(0.1):
            return _Value(f"({value.text})", value.width, ATOM)
        return value

    # ---- expressions of an exact width ----

    def expr(self, width: int, depth: int, constant: bool = False) -> _Value:
        constant = constant or self.constant_only
        if depth <= 0 or self.coin(0.25):
            value = self.leaf(width, constant)
        else:
            kinds = ["unary", "binary", "binary", "clamp", "ternary", "swizzle"]
            if width == 1:
                kinds += ["dot", "length"]  # reductions: a float from arguments of any width
            if width >= 2:
                kinds += ["vec", "vec"]
            kinds += ["vector"]  # normalize, reflect, refract (cross at vec3)
            kinds += ["conditional"]  # ifgreater, ifgreatereq, ifequal, select
            kinds += ["noise"]  # Perlin, cell, Worley and fractal noise of a 2D or 3D point
            if width == 4 and not constant:
                kinds += ["texture"]  # with its own uv, or the one texcoord() read
            value = getattr(self, "_" + self.pick(kinds))(width, depth - 1, constant)
        return self.maybe_parens(value)

    def leaf(self, width: int, constant: bool) -> _Value:
        options: list[str] = []
        named = [
            n
            for n in self.names
            if n.width == width and (n.constant or not constant) and self.unused(n.name)
        ]
        if named:
            options += ["name", "name"]
        if width == 1:
            options += ["number", "number", "negative"]
        if width in (3, 4):
            options += ["hex"]
        if width == 2 and not constant and self.unused("texcoord()"):
            options += ["texcoord"]
        if width == 4 and not constant and self.unused("texcoord()"):
            options += ["texture_plain"]
        if width >= 2:
            options += ["splat", "numbers"]
        options += ["number_swizzle"]
        kind = self.pick(options)
        if kind == "name":
            return _Value(self.use(self.pick(n.name for n in named)), width, ATOM)
        if kind == "number":
            return _Value(self.literal(self.number(), 1), 1, ATOM)
        if kind == "negative":
            return _Value("-" + self.literal(self.number(), 1), 1, UNARY)
        if kind == "hex":
            count = self.pick((3, 6) if width == 3 else (4, 8))
            digits = self.draw(st.text("0123456789abcdefABCDEF", min_size=count, max_size=count))
            return _Value(self.literal("#" + digits, width), width, ATOM)
        if kind == "texcoord":
            return _Value(self.use("texcoord()"), 2, ATOM)
        if kind == "texture_plain":
            if self.lifted is not None:
                self.use("texcoord()")
            return _Value(f'texture("{self.texture_path()}")', 4, ATOM)
        if kind == "splat":
            return _Value(f"vec{width}({self.literal(self.number(), 1)})", width, ATOM)
        if kind == "numbers":
            parts = ", ".join(self.literal(self.number(), 1) for _ in range(width))
            return _Value(f"vec{width}({parts})", width, ATOM)
        # a float's only component, as often as wanted: (2).rrr
        base = self.number()
        integer = re.fullmatch(r"\d+", base) is not None  # `1.r` lexes as `1.` `r`
        base = self.literal(base, 1)
        letters = self.pick(("r", "x")) * width
        if integer or self.coin():
            return _Value(f"({base}).{letters}", width, ATOM)
        return _Value(f"{base}.{letters}", width, ATOM)

    def texture_path(self) -> str:
        name = self.pick(TEXTURE_FILES)
        prefix = self.pick(("textures/", "textures/", "textures/", "./textures/"))
        return str(prefix + name)

    def unused(self, key: str) -> bool:
        return self.lifted is None or key not in self.used

    def use(self, key: str) -> str:
        if self.lifted is not None:
            self.used.add(key)
        return key

    def widths(self, count: int, width: int) -> list[int]:
        """Argument widths for a generic node of `width`: at most it, one of them it."""
        widths = [self.draw(st.integers(1, width)) for _ in range(count)]
        widths[self.draw(st.integers(0, count - 1))] = width
        return widths

    def call(self, node: str, args: list[tuple[str, str]], optional_from: int) -> str:
        """`node(...)` with the given (port, text) pairs in port order; a prefix is
        positional (up to the first omitted optional port), the rest named in any order."""
        positional = self.draw(st.integers(0, min(len(args), optional_from)))
        named = args[positional:]
        named = self.draw(st.permutations(named)) if named else []
        parts = [text for _, text in args[:positional]]
        parts += [f"{port}: {text}" for port, text in named]
        return f"{node}({', '.join(parts)})"

    def _unary(self, width: int, depth: int, constant: bool) -> _Value:
        arg = self.expr(width, depth, constant)
        nodes = ["negate", "negate", "sqrt", "log", "sign", "abs", "fract", "log2"]
        nodes += ["floor", "ceil", "trunc", "round", "sin", "cos", "tan", "asin", "acos"]
        if not self.safe_numbers:
            nodes += ["exp", "exp2"]  # exp(88.8) overflows
        node = self.pick(nodes)
        if node == "negate" and self.coin(0.7):
            operand = arg.text if arg.prec >= UNARY else f"({arg.text})"
            return _Value("-" + operand, width, UNARY)
        return _Value(self.call(node, [("x", arg.text)], 1), width, ATOM)

    def _binary(self, width: int, depth: int, constant: bool) -> _Value:
        nodes = ["add", "subtract", "multiply", "divide", "min", "max", "mod", "step", "atan2"]
        if not self.safe_numbers:
            nodes.append("power")
        node = self.pick(nodes)
        w1, w2 = self.widths(2, width)
        left, right = self.expr(w1, depth, constant), self.expr(w2, depth, constant)
        operators = {"add": ("+", SUM), "subtract": ("-", SUM)}
        operators |= {"multiply": ("*", PRODUCT), "divide": ("/", PRODUCT)}
        if node in operators and self.coin(0.7):
            symbol, prec = operators[node]
            lhs = left.text if left.prec >= prec else f"({left.text})"
            rhs = right.text if right.prec > prec else f"({right.text})"
            space = " " if self.coin(0.9) else ""
            return _Value(f"{lhs}{space}{symbol}{space}{rhs}", width, prec)
        ports = ("a", "b") if node in operators else PORTS_DRAWN[node]
        return _Value(
            self.call(node, [(ports[0], left.text), (ports[1], right.text)], 2), width, ATOM
        )

    def _dot(self, width: int, depth: int, constant: bool) -> _Value:
        """dot, or distance: a float from two arguments of any width."""
        node = self.pick(["dot", "dot", "distance"])
        operand = self.draw(st.integers(1, 4))
        a, b = (self.expr(w, depth, constant) for w in self.widths(2, operand))
        return _Value(self.call(node, [("a", a.text), ("b", b.text)], 2), width, ATOM)

    def _length(self, width: int, depth: int, constant: bool) -> _Value:
        x = self.expr(self.draw(st.integers(1, 4)), depth, constant)
        return _Value(self.call("length", [("x", x.text)], 1), width, ATOM)

    def _vector(self, width: int, depth: int, constant: bool) -> _Value:
        """A vector node: normalize, reflect, refract (eta a float), rgbtohsv, hsvtorgb at `width`;
        at vec3 also cross, of arguments up to vec3 (its fixed ports pad them)."""
        vector_nodes = ["normalize", "reflect", "refract", "rgbtohsv", "hsvtorgb"]
        node = self.pick([*vector_nodes, *(["cross"] * (width == 3))])
        ports = PORTS_DRAWN[node]
        if node == "cross":
            widths = [self.draw(st.integers(1, 3)) for _ in ports]
        else:
            widths = self.widths(min(len(ports), 2), width) + [1] * (node == "refract")
        args = [(p, self.expr(w, depth, constant).text) for p, w in zip(ports, widths, strict=True)]
        return _Value(self.call(node, args, len(args)), width, ATOM)

    def _noise(self, width: int, depth: int, constant: bool) -> _Value:
        """A procedural noise of a 2D or 3D point (a narrower one promoted): noise and
        fractal at `width` (their amplitude's), cell noise at a float, Worley's (F1,
        F2) at vec2 or one of them at a float."""
        dims = self.pick([2, 3])
        families = ["noise", "fractal"] + ["cellnoise", "worleynoise"] * (width == 1)
        family = self.pick(families + ["worleynoise"] * (width == 2))
        node = f"{family}{dims}d"
        ports = PORTS_DRAWN[node]
        widths = {"noise": self.widths(2, width), "fractal": [width, 1, 1, 1]}.get(family, [1])
        if family == "cellnoise":
            widths = []
        point = self.expr(self.draw(st.integers(1, dims)), depth, constant)
        args = [(ports[0], point.text)]
        args += [
            (port, self.expr(w, depth, constant).text)
            for port, w in zip(ports[1:], widths, strict=True)
        ]
        text = self.call(node, args, len(args))
        if family == "worleynoise" and width == 1:
            return _Value(f"{text}.{self.pick(['x', 'y'])}", 1, ATOM)
        return _Value(text, width, ATOM)

    def _conditional(self, width: int, depth: int, constant: bool) -> _Value:
        """A conditional, every port generic: a float condition picks whole values."""
        node = self.pick(["ifgreater", "ifgreatereq", "ifequal", "select"])
        ports = PORTS_DRAWN[node]
        args = [
            (port, self.expr(w, depth, constant).text)
            for port, w in zip(ports, self.widths(len(ports), width), strict=True)
        ]
        return _Value(self.call(node, args, len(args)), width, ATOM)

    def _clamp(self, width: int, depth: int, constant: bool) -> _Value:
        given = [True, self.coin(), self.coin()]
        widths = self.widths(3, width)
        if widths.index(width) not in [i for i, g in enumerate(given) if g]:
            widths[0] = width  # the widest given argument sets the width
        args = [
            (port, self.expr(w, depth, constant).text)
            for port, w, g in zip(("x", "min", "max"), widths, given, strict=True)
            if g
        ]
        first_missing = given.index(False) if False in given else 3
        return _Value(self.call("clamp", args, first_missing), width, ATOM)

    def _ternary(self, width: int, depth: int, constant: bool) -> _Value:
        node = self.pick(["lerp", "lerp", "smoothstep"])
        args = [
            (port, self.expr(w, depth, constant).text)
            for port, w in zip(PORTS_DRAWN[node], self.widths(3, width), strict=True)
        ]
        return _Value(self.call(node, args, 3), width, ATOM)

    def _swizzle(self, width: int, depth: int, constant: bool) -> _Value:
        base_width = self.draw(st.integers(1, 4))
        base = self.expr(base_width, depth, constant)
        letters = self.pick(("rgba", "xyzw"))[:base_width]
        components = "".join(self.pick(letters) for _ in range(width))
        text = self.atom(base)
        if re.fullmatch(r"\d+", text):
            text = f"({text})"  # `1.r` lexes as `1.` `r`; the printer writes (1).r
        return _Value(f"{text}.{components}", width, ATOM)

    def _vec(self, width: int, depth: int, constant: bool) -> _Value:
        if self.coin(0.2):
            return _Value(f"vec{width}({self.expr(1, depth, constant).text})", width, ATOM)
        texts = [self.expr(w, depth, constant).text for w in self.split(width)]
        return _Value(f"vec{width}({', '.join(texts)})", width, ATOM)

    # ---- unused nodes over values that narrowing cuts ----

    def partial(self, width: int, last: int, depth: int) -> _Value:
        """vecN whose leading parts are constant and whose `last` components
        vary: read up to the constant ones, it narrows to a constant vector."""
        parts = [*self.split(width - last), last]
        texts = [self.expr(w, depth, constant=True).text for w in parts[:-1]]
        texts.append(self.varying(last))
        return _Value(f"vec{width}({', '.join(texts)})", width, ATOM)

    def varying(self, width: int) -> str:
        """A value no constant decides: texture coordinates, a texel or a param
        (a constant in a constant-only material)."""
        if self.constant_only:
            return self.expr(width, 1).text
        params = [n.name for n in self.names if not n.constant and n.width == width]
        kinds = ["texcoord"] * (width <= 2) + ["texture"] + ["param"] * bool(params)
        kind = self.pick(kinds)
        if kind == "param":
            return str(self.pick(params))
        if kind == "texcoord":
            return f"texcoord().{'xy'[:width]}"
        return f'texture("{self.texture_path()}").{"rgba"[:width]}'

    def split(self, width: int) -> list[int]:
        parts: list[int] = []
        while sum(parts) < width:
            parts.append(self.draw(st.integers(1, width - sum(parts))))
        return parts

    def narrowed(self, width: int, names: list[_Name]) -> _Value:
        """One of `names` of that width, the leading components of a wider one,
        or now and then a number."""
        exact = [n.name for n in names if n.width == width]
        wider = [n.name for n in names if n.width > width]
        kinds = ["number"] + ["name"] * bool(exact) * 4 + ["swizzle"] * bool(wider) * 2
        kind = self.pick(kinds)
        if kind == "name":
            return _Value(self.pick(exact), width, ATOM)
        if kind == "swizzle":
            return _Value(f"{self.pick(wider)}.{'xyzw'[:width]}", width, ATOM)
        number = self.literal(self.number(), 1)
        return _Value(number if width == 1 else f"vec{width}({number})", width, ATOM)

    def read_in_part(self, accepts: int, partials: list[_Name]) -> _Value:
        """A partial vector read whole (a field reading fewer components narrows
        it), or its constant leading components, or some more."""
        partial = self.pick(partials)
        width = min(accepts, partial.width)
        if self.coin(0.7):
            width = min(width, self.prefixes[partial.name])
        if width < partial.width or accepts == 4:  # (color, normal and specular read 3)
            self.cut.append(partial)
        return self.narrowed(width, [partial])

    def unused_node(self) -> _Value:
        """A node no output reads, over narrowed values: `clamp(1, v)` where `v`
        is read only as `v.rgb` once (the optimiser once crashed on it). The
        nodes a constant argument can decide (clamp, lerp, x * 0...) come often."""
        others = sorted(set(PORTS_DRAWN) - {"texture", "texcoord"})
        node = self.pick([*others, *["clamp", "lerp", "multiply", "divide", "mod"] * 3])
        ports = PORTS_DRAWN[node]
        count = self.pick((1, 2, 2, 3)) if node == "clamp" else len(ports)
        partials = self.cut
        widest = self.pick([n.width for n in partials] or [1, 2, 3, 4])
        widths = self.widths(count, widest if self.coin(0.7) else self.draw(st.integers(1, 4)))
        args = []
        definition = BY_NAME[node]
        # a fixed port (cross's vec3s, refract's eta) takes at most its own width
        widths = [min(w, p.width or w) for p, w in zip(definition.ports, widths, strict=False)]
        for port, width in zip(ports, widths, strict=False):
            names = partials if self.coin(0.7) else self.names
            args.append((port, self.narrowed(width, names).text))
        # a reduction (dot, length) is a float, cross a vec3
        result = definition.shape.result(operand_width(definition.ports[:count], widths))
        return _Value(self.call(node, args, count), result, ATOM)

    def _texture(self, width: int, depth: int, constant: bool) -> _Value:
        path = f'"{self.texture_path()}"'
        args = [("file", path)]
        if self.coin(0.6) or not self.unused("texcoord()"):
            uv = self.expr(self.draw(st.integers(1, 2)), depth, constant)
            args.append(("uv", uv.text))
        else:
            self.use("texcoord()")
        return _Value(self.call("texture", args, len(args)), 4, ATOM)


# What the generator draws, checked against the node library and the shading
# table by test_generator_covers_the_language (a new node or field fails it).
NODES_DRAWN = frozenset(
    """add subtract multiply divide negate power sqrt log min max sign abs fract mod clamp lerp
    dot length texture texcoord vec2 vec3 vec4 floor ceil trunc round step exp exp2 log2
    sin cos tan asin acos atan2 smoothstep distance normalize cross reflect refract
    ifgreater ifgreatereq ifequal select rgbtohsv hsvtorgb noise2d noise3d cellnoise2d
    cellnoise3d worleynoise2d worleynoise3d fractal2d fractal3d""".split()
)
PORTS_DRAWN = {
    "add": ("a", "b"), "subtract": ("a", "b"), "multiply": ("a", "b"), "divide": ("a", "b"),
    "negate": ("x",), "sqrt": ("x",), "log": ("x",), "sign": ("x",), "abs": ("x",),
    "fract": ("x",), "dot": ("a", "b"), "length": ("x",),
    "power": ("x", "y"), "min": ("x", "y"), "max": ("x", "y"), "mod": ("x", "y"),
    "clamp": ("x", "min", "max"), "lerp": ("x", "y", "t"), "texture": ("file", "uv"),
    "texcoord": (), "floor": ("x",), "ceil": ("x",), "trunc": ("x",), "round": ("x",),
    "step": ("edge", "x"), "exp": ("x",), "exp2": ("x",), "log2": ("x",), "sin": ("x",),
    "cos": ("x",), "tan": ("x",), "asin": ("x",), "acos": ("x",), "atan2": ("y", "x"),
    "smoothstep": ("edge0", "edge1", "x"), "distance": ("a", "b"), "normalize": ("x",),
    "cross": ("a", "b"), "reflect": ("i", "n"), "refract": ("i", "n", "eta"),
    **dict.fromkeys(("ifgreater", "ifgreatereq", "ifequal"), ("value1", "value2", "in1", "in2")),
    "select": ("mask", "a", "b"), "rgbtohsv": ("in",), "hsvtorgb": ("in",),
    "noise2d": ("texcoord", "amplitude", "pivot"), "noise3d": ("position", "amplitude", "pivot"),
    "cellnoise2d": ("texcoord",), "cellnoise3d": ("position",),
    "worleynoise2d": ("texcoord", "jitter"), "worleynoise3d": ("position", "jitter"),
    **{
        f"fractal{d}d": (p, "amplitude", "octaves", "lacunarity", "diminish")
        for d, p in ((2, "texcoord"), (3, "position"))
    },
}  # fmt: skip
BLENDS_DRAWN = ("opaque", "masked", "translucent")
SHADING_FIELDS = {
    "blinn_phong": (("color", 4), ("specular", 4), ("shininess", 1), ("normal", 4), ("alpha", 1)),
    "unlit": (("color", 4), ("alpha", 1)),
    "pbr": (
        ("base_color", 4),
        ("metallic", 1),
        ("roughness", 1),
        ("normal", 4),
        ("occlusion", 1),
        ("emissive", 4),
        ("alpha", 1),
        ("specular", 1),
        ("ior", 1),
    ),
}


@dataclass
class _Statement:
    lines: list[str]


def _comment(draw: st.DrawFn) -> str:
    words = draw(st.text('abc xyz*/=.{}#"', max_size=12)).replace("*/", "* /")
    return draw(st.sampled_from([f"// {words}".rstrip(), f"/* {words} */"]))


def _unique_names(
    draw: st.DrawFn,
    count: int,
    tricky: bool,
    bad_names: bool,
    taken: set[str],
) -> list[str]:
    names: list[str] = []
    tricky_pool = st.sampled_from([*TRICKY_NAMES, *sorted(UNLISTED_GLSL_WORDS)])
    pool = st.one_of(_PLAIN_NAME, tricky_pool) if tricky else _PLAIN_NAME
    if bad_names:
        pool = st.one_of(pool, st.sampled_from(sorted(UNLISTED_GLSL_WORDS)))
    for _ in range(count):
        name = draw(pool)
        if name in KEYWORDS or name in taken:
            name = f"{name}_{len(taken)}"  # unique, and no keyword
            while name in taken:
                name += "_"
        taken.add(name)
        names.append(name)
    return names


def _material(
    draw: st.DrawFn,
    name: str,
    constant_only: bool,
    tricky_names: bool,
    comments: bool,
    bad_names: bool,
    safe_defaults: bool,
    lift_literals: bool,
    unused_nodes: bool = False,
) -> tuple[list[str], list[str]]:
    """The lines of a material but its closing brace, and (with `unused_nodes`)
    lines of bindings that no output reads, to go before that brace."""
    gen = _Gen(draw, constant_only)
    if lift_literals:
        gen.lifted = []
    statements: list[list[str]] = []

    shading = draw(st.sampled_from([None, *SHADING_FIELDS]))
    if shading is not None:
        statements.append([f"shading {shading}"])
    model = shading or "blinn_phong"

    blend = draw(st.sampled_from([None, *BLENDS_DRAWN]))

    n_params = 0 if constant_only else draw(st.integers(0, 3))
    n_bindings = draw(st.integers(0, 5))
    taken: set[str] = set()
    param_names = _unique_names(draw, n_params, tricky_names, bad_names, taken)
    binding_names = _unique_names(draw, n_bindings, tricky_names, bad_names, taken)

    params = [_Name(p, draw(st.integers(1, 4)), False) for p in param_names]
    gen.names.extend(params)
    # Param defaults and the cutoff are constants (of at most the param's width;
    # a float); they may name constant bindings. They are drawn with moderate
    # numbers and no power, so they cannot overflow (unless `safe_defaults` is
    # off: an overflowing default or cutoff is an error, E025 or E027).
    safe = _Gen(draw, True, safe_numbers=safe_defaults)
    safe_bindings: list[_Name] = []
    for binding in binding_names:
        width = draw(st.integers(1, 4))
        if not lift_literals and draw(st.integers(0, 3)) == 0:
            value = safe.expr(width, draw(st.integers(0, 2)))
            safe_bindings.append(_Name(binding, width, True, True))
            gen.names.append(safe_bindings[-1])
        else:
            constant = constant_only or draw(st.booleans())
            value = gen.expr(width, draw(st.integers(0, 3)), constant)
            gen.names.append(_Name(binding, width, constant))
        statements.append([f"{binding} = {value.text}"])
    safe.names = safe_bindings
    partials = _partial_bindings(draw, gen, taken, statements) if unused_nodes else []
    if blend is not None:
        if blend == "masked" and draw(st.booleans()):
            cutoff = safe.expr(1, draw(st.integers(0, 2)))
            statements.append([f"blend masked({cutoff.text})"])
        else:
            parens = "()" if draw(st.integers(0, 5)) == 0 else ""
            statements.append([f"blend {blend}{parens}"])
    for param in params:
        type_name = TYPE_NAMES[param.width]
        if draw(st.booleans()):
            default = safe.expr(draw(st.integers(1, param.width)), draw(st.integers(0, 2)))
            statements.append([f"param {param.name}: {type_name} = {default.text}"])
        else:
            statements.append([f"param {param.name}: {type_name}"])

    fields = [f for f in SHADING_FIELDS[model] if draw(st.booleans())]
    fields = draw(st.permutations(fields))
    lines = []
    for field_name, accepts in fields:
        width = draw(st.integers(1, accepts))
        if partials and draw(st.integers(0, 3)) > 0:
            value = gen.read_in_part(accepts, partials)
        else:
            value = gen.expr(width, draw(st.integers(0, 3)))
        lines.append(f"{field_name} = {value.text}")
    statements.extend([line] for line in gen.lifted or [])
    if not lines and draw(st.booleans()):
        statements.append(["output {}"])
    elif draw(st.integers(0, 4)) == 0:
        statements.append(["output { " + " ".join(lines) + " }"])
    else:
        statements.append(["output {", *("    " + line for line in lines), "}"])

    statements = draw(st.permutations(statements))
    body: list[str] = []
    indent = draw(st.sampled_from(["    ", "    ", "\t", "  ", ""]))
    for statement in statements:
        if comments and draw(st.integers(0, 6)) == 0:
            body.append(_comment(draw))
        if draw(st.integers(0, 4)) == 0:
            body.append("")
        text = [indent + line for line in statement]
        if (
            len(text) == 1
            and body
            and body[-1].strip()
            and "//" not in body[-1]
            and draw(st.integers(0, 7)) == 0
        ):
            body[-1] += " " + text[0].strip()  # statements need no separator
            continue
        if comments and draw(st.integers(0, 6)) == 0:
            text[-1] += "  " + draw(st.sampled_from(["// trailing", "/* trailing */"]))
        body.extend(text)
    unused = _unused_bindings(draw, gen, taken, indent) if unused_nodes else []
    return [f"material {name} {{", *body], unused


def _partial_bindings(
    draw: st.DrawFn, gen: _Gen, taken: set[str], statements: list[list[str]]
) -> list[_Name]:
    """Bindings of partially constant vectors, for outputs to read in part."""
    partials = []
    for name in _unique_names(draw, draw(st.integers(1, 2)), False, False, taken):
        width = draw(st.sampled_from((2, 3, 4, 4)))
        last = 1 if draw(st.integers(0, 3)) > 0 else draw(st.integers(1, width - 1))
        value = gen.partial(width, last, draw(st.integers(0, 1)))
        statements.append([f"{name} = {value.text}"])
        partials.append(_Name(name, width, gen.constant_only))
        gen.prefixes[name] = width - last
    gen.names += partials
    return partials


def _unused_bindings(draw: st.DrawFn, gen: _Gen, taken: set[str], indent: str) -> list[str]:
    """Bindings no output reads (each may read the ones before it)."""
    lines = []
    for name in _unique_names(draw, draw(st.integers(1, 3)), False, False, taken):
        value = gen.unused_node()
        lines.append(f"{indent}{name} = {value.text}")
        gen.names.append(_Name(name, value.width, gen.constant_only))
    return lines


@st.composite
def materials(
    draw: st.DrawFn,
    constant_only: bool = False,
    tricky_names: bool = True,
    comments: bool = True,
    max_materials: int = 2,
    bad_names: bool = False,
    safe_defaults: bool = True,
    lift_literals: bool = False,
) -> str:
    """The text of a file of well-typed materials (see the module docstring).

    `bad_names` draws the GLSL reserved words the namer once missed (bug 1) more
    often. `safe_defaults=False` draws param defaults and cutoffs that may
    overflow (which the checker rejects: E025, E027).
    `lift_literals` turns every literal outside param defaults and the cutoff
    into a param (a uniform), so no value is known when the shader compiles."""
    options = (constant_only, tricky_names, comments, bad_names, safe_defaults, lift_literals)
    return _file(draw, max_materials, options, unused_nodes=False)[0]


@st.composite
def with_unused_nodes(draw: st.DrawFn, constant_only: bool = False) -> tuple[str, str]:
    """A file, and the same file with bindings that no output reads added to each
    material: nodes over partially constant vectors the outputs read in part
    (`v = vec4(1, 1, 1, texcoord().x)` read as `color = v`), their leading
    components, and each other, so that narrowing, folding and dce meet them."""
    options = (constant_only, True, True, False, True, False)
    return _file(draw, 2, options, unused_nodes=True)


def _file(
    draw: st.DrawFn, max_materials: int, options: tuple[bool, ...], unused_nodes: bool
) -> tuple[str, str]:
    """The file without and with its unused bindings (the same without `unused_nodes`)."""
    count = draw(st.integers(1, max_materials))
    names = draw(
        st.lists(
            _PLAIN_NAME.filter(lambda n: n not in KEYWORDS).map(str.capitalize),
            min_size=count,
            max_size=count,
            unique=True,
        )
    )
    blocks = [_material(draw, name, *options, unused_nodes=unused_nodes) for name in names]
    comments = options[2]
    lead = _comment(draw) + "\n" if comments and draw(st.integers(0, 4)) == 0 else ""
    crlf = draw(st.integers(0, 9)) == 0
    texts = []
    for with_unused in (False, True):
        shown = [[*body, *(unused if with_unused else []), "}"] for body, unused in blocks]
        text = lead + "\n\n".join("\n".join(lines) for lines in shown) + "\n"
        texts.append(text.replace("\n", "\r\n") if crlf else text)  # Windows line ends
    return texts[0], texts[1]


# ---- mutations of valid files ----

TOKEN = re.compile(
    r"""\s+|//[^\n]*|/\*.*?\*/|"[^"\n]*"|\#[0-9A-Fa-f]+
    |(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?|[A-Za-z_][A-Za-z0-9_]*|.""",
    re.VERBOSE | re.DOTALL,
)
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def tokens(text: str) -> list[tuple[int, int]]:
    """Spans of the non-space tokens of `text` (comments count as tokens)."""
    return [m.span() for m in TOKEN.finditer(text) if not m.group().isspace()]


@st.composite
def _mutation(draw: st.DrawFn, data: bytes) -> bytes:
    text = data.decode("utf-8", errors="replace")
    spans = tokens(text)
    kind = draw(
        st.sampled_from(
            [
                "delete_token",
                "swap_names",
                "garbage",
                "bytes",
                "truncate",
                "empty",
                "duplicate_line",
                "comment",
                "delete_range",
            ]
        )
    )
    if kind == "delete_token" and spans:
        start, end = draw(st.sampled_from(spans))
        return (text[:start] + text[end:]).encode()
    if kind == "swap_names":
        names = [s for s in spans if NAME.fullmatch(text[s[0] : s[1]])]
        if len(names) >= 2:
            first, second = sorted(draw(st.lists(st.sampled_from(names), min_size=2, max_size=2)))
            if first != second:
                a, b = text[first[0] : first[1]], text[second[0] : second[1]]
                return (
                    text[: first[0]] + b + text[first[1] : second[0]] + a + text[second[1] :]
                ).encode()
        return data
    if kind == "garbage":
        at = draw(st.integers(0, len(text)))
        junk = draw(
            st.one_of(
                st.text(min_size=1, max_size=6),
                st.text(
                    "{}()=.,:;#\"/*+-\\\t\r\n\x00\x0b\x0c\u2028\ufeff@$`'", min_size=1, max_size=6
                ),
            )
        )
        return (text[:at] + junk + text[at:]).encode("utf-8", errors="surrogatepass")
    if kind == "bytes":
        at = draw(st.integers(0, len(data)))
        raw = draw(
            st.one_of(
                st.sampled_from(
                    [
                        b"\xff",
                        b"\x80",
                        b"\xc3",
                        b"\xe2\x82",
                        b"\xf0\x9f",
                        b"\xc0\xaf",
                        b"\xed\xa0\x80",
                        b"\xfe\xfe",
                    ]
                ),
                st.binary(min_size=1, max_size=4),
            )
        )
        return data[:at] + raw + data[at:]
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text)))].encode()
    if kind == "empty":
        return draw(st.sampled_from([b"", b"\n", b"   ", b"// only a comment\n", b"/*"]))
    if kind == "duplicate_line":
        lines = text.split("\n")
        index = draw(st.integers(0, len(lines) - 1))
        lines.insert(index, lines[index])
        return "\n".join(lines).encode()
    if kind == "comment" and spans:
        _, end = draw(st.sampled_from(spans))
        comment = draw(st.sampled_from(["/* c */", "// c\n", "/*\n  two lines\n*/", " /**/ "]))
        return (text[:end] + comment + text[end:]).encode()
    if kind == "delete_range":
        start = draw(st.integers(0, len(text)))
        end = draw(st.integers(start, min(len(text), start + 20)))
        return (text[:start] + text[end:]).encode()
    return data


@st.composite
def mutated(draw: st.DrawFn, text_strategy: st.SearchStrategy[str] | None = None) -> bytes:
    """The bytes of a valid file after one to three random mutations."""
    text = draw(text_strategy if text_strategy is not None else materials(max_materials=1))
    data = text.encode()
    for _ in range(draw(st.integers(1, 3))):
        data = draw(_mutation(data))
    return data


# ---- custom nodes and imports (issue 12) ----
#
# `custom_programs()` draws random custom node definitions (fixed and generic
# `any` ports, defaults, named outputs, bindings, calls of earlier nodes) and a
# material calling them, as data: `called_files()` writes it as a main file
# (the nodes in it, or each in a library it imports), `inlined_text()` as its
# hand-inlined twin (each call's body bindings renamed, ports replaced by the
# argument expressions, promoted explicitly where the port is wider). With
# `loose=True` calls are drawn without regard to the rules (unknown or missing
# arguments, too wide values, later nodes and so recursion, wrong outputs):
# for the fuzzer.

GENERIC = 0  # the width of an `any` port in its body: the call's, unknown there


@dataclass(frozen=True)
class Expr:
    kind: str  # lit, ref, tex, op, swz, call
    text: str = ""  # lit: its text; ref: the name; tex: the file; op: + - * min max abs;
    # swz: letters; call: node
    args: tuple[Expr, ...] = ()
    width: int = 1  # of a lit or a ref (GENERIC: an any port)
    ports: tuple[str, ...] = ()  # call: each argument's port name, "" when positional
    pick: str = ""  # call: the named output it reads ("" for a single result)


@dataclass(frozen=True)
class CustomPort:
    name: str
    width: int  # GENERIC: any
    default: Expr | None = None


@dataclass(frozen=True)
class CustomNode:
    name: str
    ports: tuple[CustomPort, ...]
    bindings: tuple[tuple[str, Expr], ...]
    outputs: tuple[tuple[str, int, Expr], ...]  # ("", width, expr): a single result

    def text(self) -> str:
        ports = ", ".join(
            f"{p.name}: {_type_of(p.width)}" + (f" = {render(p.default)}" if p.default else "")
            for p in self.ports
        )
        if self.outputs[0][0]:
            result = "(" + ", ".join(f"{n}: {_type_of(w)}" for n, w, _ in self.outputs) + ")"
            fields = "  ".join(f"{n} = {render(e)}" for n, _, e in self.outputs)
            back = f"return {{ {fields} }}"
        else:
            result, back = _type_of(self.outputs[0][1]), f"return {render(self.outputs[0][2])}"
        lines = [f"    {name} = {render(e)}" for name, e in self.bindings]
        return "\n".join([f"node {self.name}({ports}) -> {result} {{", *lines, f"    {back}", "}"])


@dataclass(frozen=True)
class CustomProgram:
    nodes: tuple[CustomNode, ...]
    params: tuple[tuple[str, int, Expr], ...]
    color: Expr


def _type_of(width: int) -> str:
    return "any" if width == GENERIC else TYPE_NAMES[width]


def render(e: Expr) -> str:
    """The expression as .mat text, every operation in parentheses."""
    if e.kind in ("lit", "ref"):
        return e.text
    if e.kind == "tex":
        return f'texture("{e.text}")'
    args = [render(a) for a in e.args]
    if e.kind == "op":
        if e.text in "+-*":
            return f"({args[0]} {e.text} {args[1]})"
        return f"{e.text}({', '.join(args)})"
    if e.kind == "swz":
        return f"({args[0]}).{e.text}"
    named = ", ".join(f"{p}: {a}" if p else a for p, a in zip(e.ports, args, strict=True))
    return f"{e.text}({named})" + (f".{e.pick}" if e.pick else "")


_FLOATS = ("0.5", "2", "0.25", "1.5", "3", "0.125", "1")


@dataclass
class _Scope:
    refs: dict[str, int]  # name -> width
    nodes: tuple[CustomNode, ...]  # callable from here
    generic: bool  # inside a generic node: values are floats or GENERIC wide
    loose: bool
    later: tuple[str, ...] = ()  # loose: names of nodes not callable (recursion)


def _literal(draw: st.DrawFn, width: int) -> Expr:
    if width == 1:
        return Expr("lit", draw(st.sampled_from(_FLOATS)), width=1)
    if width == 3 and draw(st.booleans()):
        return Expr("lit", "#" + draw(st.sampled_from(["336699", "ff0000", "80c0ff"])), width=3)
    parts = ", ".join(draw(st.sampled_from(_FLOATS)) for _ in range(width))
    return Expr("lit", f"vec{width}({parts})", width=width)


def width_of(e: Expr, nodes: dict[str, CustomNode]) -> int:
    """The width a well-formed expression has in its body (GENERIC for the call's)."""
    if e.kind in ("lit", "ref", "tex"):
        return e.width
    if e.kind == "swz":
        return len(e.text)
    widths = [width_of(a, nodes) for a in e.args]
    if e.kind == "op":
        return GENERIC if GENERIC in widths else max(widths)
    node = nodes[e.text]
    by_port = _bound(node, e)
    generic = [width_of(a, nodes) for p, a in by_port.items() if _port(node, p).width == GENERIC]
    call_width = GENERIC if GENERIC in generic else max(generic, default=1)
    width = next(w for n, w, _ in node.outputs if n == e.pick)
    return call_width if width == GENERIC else width


def _port(node: CustomNode, name: str) -> CustomPort:
    return next(p for p in node.ports if p.name == name)


def _bound(node: CustomNode, call: Expr) -> dict[str, Expr]:
    """Each port a (well-formed) call gives, and its argument."""
    names = [p or node.ports[k].name for k, p in enumerate(call.ports)]
    return dict(zip(names, call.args, strict=True))


def _narrowed(e: Expr, width: int, at_most: int) -> Expr:
    """`e` cut to at most `at_most` components (a swizzle), when it is wider."""
    if width == GENERIC or width <= at_most:
        return e
    return Expr("swz", "xyzw"[:at_most], (e,))


def _expr(draw: st.DrawFn, scope: _Scope, depth: int) -> Expr:
    known = {n.name: n for n in scope.nodes}
    choice = draw(st.integers(0, 9)) if depth > 0 else 0
    if choice <= 2 or (choice >= 8 and not scope.nodes and not scope.later):
        refs = [n for n, w in scope.refs.items() if not scope.generic or w in (1, GENERIC)]
        if bool(refs) and draw(st.integers(0, 3)) > 0:  # values that do not fold, mostly
            name = draw(st.sampled_from(sorted(refs)))
            return Expr("ref", name, width=scope.refs[name])
        if not scope.generic and draw(st.integers(0, 5)) == 0:  # beside the file that reads it
            return Expr("tex", TWIN_TEXTURE, width=4)
        return _literal(draw, 1 if scope.generic else draw(st.integers(1, 4)))
    if choice <= 5:
        op = draw(st.sampled_from(["+", "-", "*", "min", "max"]))
        return Expr("op", op, (_expr(draw, scope, depth - 1), _expr(draw, scope, depth - 1)))
    if choice == 6:
        return Expr("op", "abs", (_expr(draw, scope, depth - 1),))
    if choice == 7 and not scope.generic:
        inner = _expr(draw, scope, depth - 1)
        width = 4 if scope.loose else width_of(inner, known)  # loose: any letters
        if width >= 2:
            letters = draw(st.text("xyzw"[:width], min_size=1, max_size=4))
            return Expr("swz", letters, (inner,))
        return inner
    return _call(draw, scope, depth)


def _call(draw: st.DrawFn, scope: _Scope, depth: int) -> Expr:
    callable_nodes = [n for n in scope.nodes if n.ports and (not scope.generic or _generic(n))]
    if scope.loose and scope.later and draw(st.integers(0, 4)) == 0:
        name = draw(st.sampled_from(scope.later))  # a later node (or this one): recursion
        return Expr("call", name, (_expr(draw, scope, 0),), ports=("",))
    if not callable_nodes:
        return _literal(draw, 1)
    node = draw(st.sampled_from(callable_nodes))
    known = {n.name: n for n in scope.nodes}
    positional = draw(st.integers(0, len(node.ports)))
    args: list[tuple[str, Expr]] = []
    for k, port in enumerate(node.ports):
        if k >= positional and port.default is not None and draw(st.booleans()):
            continue  # left to its default
        arg = _argument(draw, scope, port, depth, known)
        args.append(("" if k < positional else port.name, arg))
    named = draw(st.permutations(args[positional:])) if len(args) > positional else []
    args = args[:positional] + list(named)
    pick = draw(st.sampled_from([n for n, _, _ in node.outputs]))
    if scope.loose:
        args, pick = _loosened(draw, args, pick)
    return Expr(
        "call", node.name, tuple(a for _, a in args), ports=tuple(p for p, _ in args), pick=pick
    )


def _argument(
    draw: st.DrawFn, scope: _Scope, port: CustomPort, depth: int, known: dict[str, CustomNode]
) -> Expr:
    if scope.generic and port.width != GENERIC:  # a float port inside a generic body
        floats = [n for n, w in scope.refs.items() if w == 1]
        if bool(floats) and draw(st.booleans()):
            return Expr("ref", draw(st.sampled_from(sorted(floats))), width=1)
        return _literal(draw, 1)
    arg = _expr(draw, scope, depth - 1)
    if port.width == GENERIC or scope.loose:
        return arg
    return _narrowed(arg, width_of(arg, known), port.width)


def _loosened(
    draw: st.DrawFn, args: list[tuple[str, Expr]], pick: str
) -> tuple[list[tuple[str, Expr]], str]:
    """A call's arguments and output after a random misuse (or none)."""
    kind = draw(st.integers(0, 7))
    if kind == 0 and args:
        return args[1:], pick  # a missing argument
    if kind == 1:
        return [*args, ("zz", _literal(draw, 4))], pick  # an unknown port
    if kind == 2:
        return [*args, ("", _literal(draw, 2))], pick  # one too many
    if kind == 3 and args:
        return [*args, args[0]], pick  # a port given twice
    if kind == 4:
        return args, draw(st.sampled_from(["", "nope", "rgb", "o0", "x"]))
    if kind == 5 and args:
        return [("", _literal(draw, 4))] + args[1:], pick  # too wide for its port
    return args, pick


def _generic(node: CustomNode) -> bool:
    return any(p.width == GENERIC for p in node.ports)


def _node(
    draw: st.DrawFn, index: int, earlier: tuple[CustomNode, ...], count: int, loose: bool
) -> CustomNode:
    generic = draw(st.booleans())
    size = draw(st.integers(1, 3))
    ports: list[CustomPort] = []
    for k in range(size):
        width = GENERIC if generic and (k == 0 or draw(st.booleans())) else 1
        if not generic:
            width = draw(st.integers(1, 4))
        default = None
        if width != GENERIC and k > 0 and draw(st.booleans()):
            default = _literal(draw, draw(st.integers(1, width)))
        ports.append(CustomPort(f"p{k}", width, default))
    later = tuple(f"n{j}" for j in range(index, count)) if loose else ()
    scope = _Scope({p.name: p.width for p in ports}, earlier, generic, loose, later)
    bindings = []
    for k in range(draw(st.integers(0, 3))):
        bindings.append((f"b{k}", _expr(draw, scope, 2)))
        known = {n.name: n for n in earlier}
        scope.refs[f"b{k}"] = width_of(bindings[-1][1], known) if not loose else 1
    return CustomNode(f"n{index}", tuple(ports), tuple(bindings), _outputs(draw, scope, generic))


def _outputs(draw: st.DrawFn, scope: _Scope, generic: bool) -> tuple[tuple[str, int, Expr], ...]:
    known = {n.name: n for n in scope.nodes}
    if generic:
        return (("", GENERIC, _expr(draw, scope, 2)),)
    names = [""] if draw(st.booleans()) else [f"o{k}" for k in range(draw(st.integers(1, 3)))]
    outputs = []
    for name in names:
        value = _expr(draw, scope, 2)
        width = 1 if scope.loose else width_of(value, known)
        outputs.append((name, draw(st.integers(max(width, 1), 4)), value))
    return tuple(outputs)


@st.composite
def custom_programs(draw: st.DrawFn, loose: bool = False) -> CustomProgram:
    """Custom nodes n0.. (each may call earlier ones) and a material calling them."""
    count = draw(st.integers(1, 4))
    nodes: tuple[CustomNode, ...] = ()
    for index in range(count):
        nodes = (*nodes, _node(draw, index, nodes, count, loose))
    params = []
    for k in range(draw(st.integers(1, 3))):
        width = draw(st.integers(1, 4))
        params.append((f"k{k}", width, _literal(draw, width)))
    scope = _Scope({n: w for n, w, _ in params}, nodes, False, loose)
    color = Expr("op", "+", (_call(draw, scope, 2), _expr(draw, scope, 2)))
    if not loose:
        color = _narrowed(color, width_of(color, {n.name: n for n in nodes}), 3)
    return CustomProgram(nodes, tuple(params), color)


def _material_text(program: CustomProgram, lines: list[str], color: str) -> str:
    params = [f"    param {n}: {TYPE_NAMES[w]} = {render(d)}" for n, w, d in program.params]
    body = [*params, *(f"    {line}" for line in lines), f"    output {{ color = {color} }}"]
    return "material M {\n" + "\n".join(body) + "\n}\n"


LIBRARIES = "lib/"  # where called_files puts the libraries, relative to main.mat
TWIN_TEXTURE = "wood.png"  # read as texture("wood.png"): beside main.mat and in lib/


def called_files(program: CustomProgram, libraries: bool) -> dict[str, str]:
    """The program's files by name, main.mat first: its nodes in main.mat, or
    each node in lib/lib_nK.mat, importing every earlier library (imports pass
    nothing on, so main.mat imports them all). A texture a node reads is
    relative to the node's own file."""
    material = _material_text(program, [], render(program.color))
    if not libraries:
        return {"main.mat": "\n\n".join(n.text() for n in program.nodes) + "\n\n" + material}
    files = {}
    imports: list[str] = []
    for node in program.nodes:
        files[f"{LIBRARIES}lib_{node.name}.mat"] = "".join(imports) + node.text() + "\n"
        imports.append(f'import "lib_{node.name}.mat"\n')
    main = "".join(i.replace('"', f'"{LIBRARIES}', 1) for i in imports) + "\n" + material
    return {"main.mat": main, **files}


@dataclass
class _Twin:
    nodes: dict[str, CustomNode]
    folder: str  # of the nodes' files, relative to main.mat: their textures' prefix
    lines: list[str] = field(default_factory=list)


def inlined_text(program: CustomProgram, libraries: bool = False) -> str:
    """The hand-inlined twin of `called_files`' material: no node, no call."""
    twin = _Twin({n.name: n for n in program.nodes}, LIBRARIES if libraries else "")
    refs = {n: (n, w) for n, w, _ in program.params}
    color, _ = _inline(program.color, refs, twin, "")
    return _material_text(program, twin.lines, color)


def _promoted(text: str, width: int, to: int) -> str:
    """`text` widened as a port or a result promotes it (matc.ir.types)."""
    if width == to:
        return text
    if width == 1:
        return f"vec{to}({text})"
    pads = ["0"] * (min(to, 3) - width) + (["1"] if to == 4 else [])
    return f"vec{to}({text}, {', '.join(pads)})"


def _inline(e: Expr, refs: dict[str, tuple[str, int]], twin: _Twin, folder: str) -> tuple[str, int]:
    """`e` written out, in the file whose textures start at `folder`."""
    if e.kind == "lit":
        return e.text, e.width
    if e.kind == "ref":
        return refs[e.text]
    if e.kind == "tex":
        return f'texture("{folder}{e.text}")', e.width
    parts = [_inline(a, refs, twin, folder) for a in e.args]
    texts = [t for t, _ in parts]
    if e.kind == "swz":
        return f"({texts[0]}).{e.text}", len(e.text)
    if e.kind == "op":
        width = max(w for _, w in parts)
        if e.text in "+-*":
            return f"({texts[0]} {e.text} {texts[1]})", width
        return f"{e.text}({', '.join(texts)})", width
    return _inline_call(e, parts, twin)


def _inline_call(e: Expr, parts: list[tuple[str, int]], twin: _Twin) -> tuple[str, int]:
    node, lines = twin.nodes[e.text], twin.lines
    given = dict(zip(_bound(node, e), parts, strict=True))
    generic = [w for p, (_, w) in given.items() if _port(node, p).width == GENERIC]
    call_width = max(generic, default=1)
    refs: dict[str, tuple[str, int]] = {}
    for port in node.ports:
        default = port.default
        if port.name in given:
            text, width = given[port.name]
        else:
            assert default is not None  # a call leaves out only ports with defaults
            text, width = default.text, default.width
        to = call_width if port.width == GENERIC else port.width
        refs[port.name] = (_promoted(text, width, to), to)
    call = len(lines)  # a fresh prefix per call: body names never collide
    for name, value in node.bindings:
        text, width = _inline(value, refs, twin, twin.folder)
        lines.append(f"c{call}_{len(lines)}_{name} = {text}")
        refs[name] = (lines[-1].split(" = ", 1)[0], width)
    _, declared, value = next(o for o in node.outputs if o[0] == e.pick)
    text, width = _inline(value, refs, twin, twin.folder)
    to = call_width if declared == GENERIC else declared
    return _promoted(text, width, to), to


@st.composite
def custom_texts(draw: st.DrawFn) -> str:
    """One file of custom nodes and a material calling them, well-formed or loose."""
    program = draw(custom_programs(loose=draw(st.booleans())))
    return called_files(program, libraries=False)["main.mat"]


# ---- scene blocks (issue 15) ----
#
# `scene_files()` draws files of scene blocks beside a material: lights with
# the words resolve accepts and others (`light`, `dynamic light`, misspellings),
# kinds and fields from matc.ir.scene's table and made-up ones, values that are
# numbers, colours, vec3(...), arithmetic, names and dynamic(...), fields with
# and without commas, every setting (`output` is spelt as a keyword) and
# unknown ones, comments and blank lines. The syntax is what is drawn: most
# files parse but do not resolve.


def _scene_value(draw: st.DrawFn) -> str:
    number = draw(_SMALL_NUMBERS)
    vector = "vec3({}, {}, {})".format(*(draw(_SMALL_NUMBERS) for _ in range(3)))
    simple = draw(
        st.sampled_from(
            [number, vector, "#ffddaa", f"-{number}", f"{vector} * {number}", "texcoord().x"]
        )
    )
    return f"dynamic({simple})" if draw(st.integers(0, 4)) == 0 else simple


def _scene_light(draw: st.DrawFn) -> str:
    from matc.ir.scene import LIGHT_KINDS

    words = draw(st.sampled_from(["light", "light", "dynamic light", "ligth", "dynamic lamp"]))
    name = draw(_PLAIN_NAME.filter(lambda n: n not in KEYWORDS))
    kind = draw(st.sampled_from([*LIGHT_KINDS, "pont"]))
    names = [f.name for k in LIGHT_KINDS.values() for f in k.fields] + ["colr"]
    fields = [
        f"{draw(st.sampled_from(names))} = {_scene_value(draw)}"
        for _ in range(draw(st.integers(0, 4)))
    ]
    separator = draw(st.sampled_from([", ", " ", "\n        ", ",\n        "]))
    body = separator.join(fields) + (draw(st.sampled_from(["", ","])) if fields else "")
    return f"{words} {name}: {kind} {{ {body} }}" if body else f"{words} {name}: {kind} {{}}"


def _scene_environment(draw: st.DrawFn) -> str:
    """`[dynamic] environment: SOURCE { ... }`, braces optional; also misspelt
    words, sources and fields (the syntax is drawn, not its meaning)."""
    from matc.ir.scene import ENVIRONMENT_FIELDS, ENVIRONMENT_SOURCES

    words = draw(st.sampled_from(["", "", "dynamic ", "dynamc "]))
    name = draw(st.sampled_from(["environment", "environment", "enviroment"]))
    source = draw(st.sampled_from([*ENVIRONMENT_SOURCES, "studo", '"sky.hdr"', '"a/b.exr"']))
    names = [f.name for f in ENVIRONMENT_FIELDS] + ["rotaton"]
    fields = [
        f"{draw(st.sampled_from(names))} = {_scene_value(draw)}"
        for _ in range(draw(st.integers(0, 3)))
    ]
    separator = draw(st.sampled_from([", ", " ", "\n        "]))
    body = separator.join(fields)
    braces = draw(st.sampled_from(["", " {}"])) if not body else f" {{ {body} }}"
    return f"{words}{name}: {source}{braces}"


def _scene_setting(draw: st.DrawFn) -> str:
    return draw(
        st.sampled_from(
            [
                f"ambient = {_scene_value(draw)}",
                f"exposure = {_scene_value(draw)}",
                "camera = orthographic",
                "camera = perspective",
                "mesh = attributes(texcoord, normal)",
                'mesh = "model.glb"',
                "output = ldr",
                "output = hdr(no_alpha)",
                "output = ldr(aces, srgb)",
                "output = ldr(no_alpha, neutral)",
                "output = ldr(srgb)",
                "output = hdr(aces)",
                "light = 1",
                "environment = 2",
                f"glow = {_scene_value(draw)}",
            ]
        )
    )


def _scene(draw: st.DrawFn, name: str, comments: bool) -> str:
    lines = [f"scene {name} {{"]
    for _ in range(draw(st.integers(0, 5))):
        if comments and draw(st.integers(0, 5)) == 0:
            lines.append("    " + _comment(draw))
        if draw(st.integers(0, 6)) == 0:
            lines.append("")
        statement = draw(st.sampled_from([_scene_light, _scene_setting, _scene_environment]))(draw)
        trailing = "  " + _comment(draw) if comments and draw(st.integers(0, 5)) == 0 else ""
        lines.append("    " + statement + trailing)
    lines.append("}")
    return "\n".join(lines)


@st.composite
def scene_files(draw: st.DrawFn, comments: bool = True) -> str:
    """The text of a file of one to three scene blocks and a material binding
    `light` and `environment` (names inside materials)."""
    count = draw(st.integers(1, 3))
    names = draw(
        st.lists(
            _PLAIN_NAME.filter(lambda n: n not in KEYWORDS).map(str.capitalize),
            min_size=count,
            max_size=count,
            unique=True,
        )
    )
    blocks = [_scene(draw, name, comments) for name in names]
    blocks.insert(
        draw(st.integers(0, count)),
        "material M {\n    light = 1\n    environment = 2\n"
        "    output { color = vec3(light, environment, 0) }\n}",
    )
    return "\n\n".join(blocks) + "\n"
