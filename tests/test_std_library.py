"""The standard library (compiler/matc/std/*.mat): every file checks clean,
every node is documented (in its file and in docs/language.md), compiles at
every width its generic ports take, has a golden GLSL of a tiny material that
calls it, and gives the values its doc promises on the GPU (Mesa llvmpipe in
CI) and in the float64 reference alike, ordinary and extreme inputs both."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import GOLDEN, ROOT
from gpu import render, render_each

from matc.cli import main
from matc.diagnostics import render_text
from matc.driver import Analysis, MaterialBuild, analyse, compile_source, preview_build
from matc.imports import STD_PREFIX, std_directory
from matc.ir.types import FLOAT32_MAX, WIDTHS
from matc.reference import Fragments, Scene, evaluate_nodes
from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.printer import node_header
from matc.syntax.source import Source

STD_FILES = sorted(Path(std_directory()).glob("*.mat"))
GENERIC = "any"


@dataclass(frozen=True)
class StdNode:
    """One node of the library and the import that brings it in."""

    path: str  # as imported: std/blend.mat
    definition: ast.NodeDef

    @property
    def name(self) -> str:
        return self.definition.name.text

    @property
    def port_types(self) -> tuple[str, ...]:
        return tuple(p.type.text for p in self.definition.ports)


def _std_nodes() -> list[StdNode]:
    nodes = []
    for path in STD_FILES:
        tree = parse(Source(str(path), path.read_text(encoding="utf-8"))).tree
        nodes += [StdNode(STD_PREFIX + path.name, n) for n in tree.nodes]
    return nodes


NODES = _std_nodes()
BY_NAME = {n.name: n for n in NODES}


def _messages(analysis: Analysis) -> list[str]:
    return [render_text(analysis.sources, d) for d in analysis.diagnostics]


# ---- the files and their docs ----


@pytest.mark.parametrize("path", STD_FILES, ids=lambda p: p.name)
def test_every_std_file_checks_clean(path: Path) -> None:
    """No error and no warning, as `matc check` would print them."""
    analysis = analyse(Source(str(path), path.read_text(encoding="utf-8")))
    assert _messages(analysis) == []


def test_matc_check_says_nothing_about_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", *map(str, STD_FILES)]) == 0
    printed = capsys.readouterr()
    assert (printed.out, printed.err) == ("", "")


def test_the_library_has_the_files_the_docs_promise() -> None:
    names = {p.name for p in STD_FILES}
    assert {"math.mat", "color.mat", "blend.mat", "normal.mat"} <= names


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_every_std_node_has_a_doc_comment(node: StdNode) -> None:
    assert node.definition.doc.strip(), f"{node.name} in {node.path} has no /// doc"


def test_std_node_names_are_unique_across_the_library() -> None:
    names = [n.name for n in NODES]
    assert len(names) == len(set(names)), names


def _documented() -> dict[str, tuple[str, str]]:
    """docs/language.md's library reference: name -> (the header line, its doc)."""
    doc = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    section = doc.split("## The standard library", 1)[1].split("\n## ", 1)[0]
    entries = re.findall(r"^- `((\w+)\(.*\) -> .*?)`\n((?:  .*\n?)+)", section, re.M)
    return {name: (header, " ".join(body.split())) for header, name, body in entries}


def test_the_docs_list_every_std_node_with_its_header_and_doc() -> None:
    documented = _documented()
    assert sorted(documented) == sorted(BY_NAME), "docs/language.md's library list"
    for node in NODES:
        header, text = documented[node.name]
        signature = node_header(node.definition).removeprefix("node ").removesuffix(" {")
        assert header == signature, node.name
        assert text == " ".join(node.definition.doc.split()), node.name


def test_the_readme_example_of_a_custom_node_compiles() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    (block,) = [b for b in re.findall(r"```\n(.*?)```", readme, re.S) if 'import "std/' in b]
    analysis = analyse(Source(str(ROOT / "examples" / "readme.mat"), block))  # its textures
    assert _messages(analysis) == []


# ---- a tiny material per node: every width, and the golden GLSL ----


def _width_of(port_type: str, generic_width: int) -> int:
    return generic_width if port_type == GENERIC else WIDTHS[port_type]


def _material(node: StdNode, generic_width: int, shading: str = "unlit") -> str:
    """A material whose params p0, p1, ... feed the node's ports, `v` its value."""
    params = "".join(
        f"    param p{i}: {_type_name(_width_of(t, generic_width))}\n"
        for i, t in enumerate(node.port_types)
    )
    arguments = ", ".join(f"p{i}" for i in range(len(node.port_types)))
    return (
        f'import "{node.path}"\n\nmaterial Std {{\n    shading {shading}\n\n{params}\n'
        f"    v = {node.name}({arguments})\n\n    output {{\n        color = v\n    }}\n}}\n"
    )


def _type_name(width: int) -> str:
    return {v: k for k, v in WIDTHS.items()}[width]


def _analysis(node: StdNode, generic_width: int) -> Analysis:
    analysis = analyse(Source(f"{node.name}.mat", _material(node, generic_width)))
    assert _messages(analysis) == [], node.name
    return analysis


def _generic(node: StdNode) -> bool:
    return GENERIC in node.port_types


@pytest.mark.parametrize("node", [n for n in NODES if _generic(n)], ids=lambda n: n.name)
@pytest.mark.parametrize("width", [1, 2, 3, 4])
def test_generic_nodes_compile_at_every_width(node: StdNode, width: int) -> None:
    typed = _analysis(node, width).typed[0]
    assert typed is not None
    result = node.definition.result
    assert result is not None
    value = next(b for b in typed.ir.bindings if b.name == "v")
    expected = width if result.text == GENERIC else WIDTHS[result.text]
    assert typed.ir.nodes[value.node].width == expected


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_golden_glsl(node: StdNode, update_golden: bool) -> None:
    """The fragment shader of the node's tiny material (generic ports as vec3)."""
    source = Source(f"{node.name}.mat", _material(node, 3))
    compilation = compile_source(source)
    assert compilation.ok, _messages(compilation.analysis)
    (build,) = compilation.builds
    golden = GOLDEN / "std" / Path(node.path).stem / f"{node.name}.frag"
    if update_golden:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(build.shaders.fragment)
    assert golden.exists(), f"no golden {golden}: run pytest --update-golden"
    assert build.shaders.fragment == golden.read_text(), f"{node.name} differs from {golden}"


# ---- values on the GPU and in the reference ----

Value = float | tuple[float, ...]
Meaning = Callable[..., np.ndarray]
BIG = 1e30
TOP = 3e38  # near the float maximum: a square or a sum of two overflows


@dataclass(frozen=True)
class Values:
    """Inputs for a node at one width of its generic ports, and what the node
    means in float64 (numpy over the component axis), written apart from the
    .mat text: a wrong formula in the library fails against it."""

    node: str
    generic_width: int
    cases: tuple[tuple[Value, ...], ...]
    meaning: Meaning
    tolerance: float = 1e-6  # relative, of max(1, |want|): test_node_edges_gpu's


def _lanes(cases: Sequence[tuple[float, ...]]) -> tuple[tuple[Value, ...], ...]:
    """Scalar cases four at a time in the lanes of vec4 arguments."""
    out = []
    for start in range(0, len(cases), 4):
        chunk = list(cases[start : start + 4])
        chunk += [chunk[-1]] * (4 - len(chunk))
        out.append(tuple(tuple(column) for column in zip(*chunk, strict=True)))
    return tuple(out)


def _elementwise(node: str, cases: Sequence[tuple[float, ...]], meaning: Meaning) -> list[Values]:
    """A generic elementwise node: each case as floats, and four to a vec4."""
    return [
        Values(node, 1, tuple(cases), meaning),
        Values(node, 4, _lanes(cases), meaning),
    ]


def _lerp(x: np.ndarray, y: np.ndarray, t: np.ndarray) -> np.ndarray:
    result: np.ndarray = x * (1 - t) + y * t
    return result


def _divide(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b == 0, 0.0, a / np.where(b == 0, 1.0, b))


def _normalize(v: np.ndarray) -> np.ndarray:
    """v / |v|, 0 for the zero vector, computed so that no square overflows."""
    size = np.abs(v).max(axis=-1, keepdims=True)
    unit = _divide(v, size)
    return _divide(unit, np.sqrt((unit * unit).sum(axis=-1, keepdims=True)))


REC709 = np.array([0.2126, 0.7152, 0.0722])


def _luminance(c: np.ndarray) -> np.ndarray:
    result: np.ndarray = (c * REC709).sum(axis=-1, keepdims=True)
    return result


def _unpack(texel: np.ndarray) -> np.ndarray:
    result: np.ndarray = texel[..., :3] * 2 - 1
    return result


def _strength(texel: np.ndarray, s: np.ndarray) -> np.ndarray:
    n = _unpack(texel)
    return _normalize(np.concatenate([n[..., :2] * s, n[..., 2:]], axis=-1)) * 0.5 + 0.5


def _whiteout(base: np.ndarray, detail: np.ndarray) -> np.ndarray:
    a, b = _unpack(base), _unpack(detail)
    r = np.concatenate([a[..., :2] + b[..., :2], a[..., 2:] * b[..., 2:]], axis=-1)
    return _normalize(r) * 0.5 + 0.5


def _reoriented(base: np.ndarray, detail: np.ndarray) -> np.ndarray:
    """Barré-Brisebois and Hill's form on unit normals: t * dot(t, u) / t.z - u."""
    t = _normalize(_unpack(base)) + np.array([0.0, 0.0, 1.0])
    u = _normalize(_unpack(detail)) * np.array([-1.0, -1.0, 1.0])
    dot = (t * u).sum(axis=-1, keepdims=True)
    return _normalize(t * _divide(dot, t[..., 2:]) - u) * 0.5 + 0.5


def _overlay(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    result: np.ndarray = np.where(a < 0.5, 2 * a * b, 1 - 2 * (1 - a) * (1 - b))
    return result


def _soft_light(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """W3C's soft-light, as its spec writes it (not the library's text)."""
    with np.errstate(invalid="ignore"):
        d = np.where(a <= 0.25, ((16 * a - 12) * a + 4) * a, np.sqrt(np.abs(a)))
    result: np.ndarray = np.where(
        b <= 0.5, a - (1 - 2 * b) * a * (1 - a), a + (2 * b - 1) * (d - a)
    )
    return result


def _hue_shift(c: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation about the unit grey axis k by the matrix of Rodrigues' formula."""
    k = np.full(3, 3**-0.5)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = float(np.asarray(angle).reshape(-1)[0])
    rotation = np.cos(t) * np.eye(3) + np.sin(t) * cross + (1 - np.cos(t)) * np.outer(k, k)
    result: np.ndarray = c @ rotation.T
    return result


# Layers in and around [0, 1], where a blend mode picks between its formulas
# (each side of 0.25 and 0.5, on them, outside), and big but not overflowing.
LAYERS: list[tuple[float, ...]] = [
    (0.25, 0.5),
    (0.1, 0.2),
    (0.2, 0.8),
    (0.3, 0.3),
    (0.5, 0.25),
    (0.75, 0.6),
    (0.0, 1.0),
    (1.0, 0.0),
    (-0.5, 2.0),
    (1.5, -1.0),
    (-0.0, 0.0),
    (1e9, 0.75),
]
# Where the formula picked overflows to +-inf (the other one is not read: the
# lerp by step these nodes were gave NaN here).
OVERFLOWING: list[tuple[float, ...]] = [
    (1e20, 0.75),
    (-1e20, 0.3),
    (0.3, 1e20),
    (0.7, -1e20),
    (1e20, 1e20),
    (-1e20, 1e20),
]
HUES = [(1.0, 0.0, 0.0), (0.2, 0.5, 0.9), (0.3, 0.3, 0.3), (0.0, 0.0, 0.0), (-1.0, 2.0, 0.5)]
ANGLES = [0.0, 0.5, 2.0943951, 3.1415927, -1.0, 6.2831855, 40.0]

PAIRS: list[tuple[float, ...]] = [
    (0.25, 0.5),
    (0.75, 0.6),
    (0.0, 1.0),
    (1.0, 0.0),
    (-0.5, 2.0),
    (-0.0, 0.0),
    (BIG, 0.5),
    (-BIG, BIG),
    (TOP, TOP),
    (-TOP, -TOP),
    (TOP, -TOP),
    (1e-30, -1e-30),
]
ONES: list[tuple[float, ...]] = [
    (0.25,),
    (0.0,),
    (-0.0,),
    (1.0,),
    (2.5,),
    (-1.0,),
    (BIG,),
    (-BIG,),
    (TOP,),
    (-TOP,),
]
LIGHT = 3.0e38 / 4  # a vec4 of these is 1.5e38 long: its squares overflow, its length not
TEXELS = [
    (0.5, 0.5, 1.0, 1.0),  # flat
    (0.5, 0.5, 0.5, 1.0),  # unpacks to zero
    (0.8, 0.3, 0.9, 1.0),
    (0.1, 0.9, 0.6, 0.0),
    (0.5, 0.5, 0.0, 1.0),  # (0, 0, -1): facing inwards
    (7.0, -3.0, 100.0, 1.0),  # far outside [0, 1]
    (BIG, -BIG, BIG, 1.0),
]


# ---- MaterialX's nodes: its formulas (genglsl sources and stdlib_ng graphs),
# written here apart from the .mat text; where MaterialX divides by 0 the
# library's documented rule (0) is taken instead ----

EPS = 1e-8  # MaterialX's M_FLOAT_EPS


def _blend(result: np.ndarray, bg: np.ndarray, mix: np.ndarray) -> np.ndarray:
    """MaterialX's mix input: mix * result + (1 - mix) * bg."""
    blended: np.ndarray = mix * result + (1 - mix) * bg
    return blended


def _premult(c: np.ndarray) -> np.ndarray:
    return np.concatenate([c[:3] * c[3], c[3:]])


def _unpremult(c: np.ndarray) -> np.ndarray:
    return np.concatenate([_divide(c[:3], c[3]), c[3:]])


def _burn(fg: np.ndarray, bg: np.ndarray, mix: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        burned = _blend(1 - (1 - bg) / fg, bg, mix)
    return np.where(np.abs(fg) < EPS, 0.0, burned)


def _dodge(fg: np.ndarray, bg: np.ndarray, mix: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        dodged = _blend(bg / (1 - fg), bg, mix)
    return np.where(np.abs(1 - fg) < EPS, 0.0, dodged)


def _disjointover(fg: np.ndarray, bg: np.ndarray, mix: np.ndarray) -> np.ndarray:
    """mx_disjointover_color4, its branches as it writes them."""
    summed = fg[3] + bg[3]
    if summed <= 1:
        rgb = fg[:3] + bg[:3]
    elif abs(bg[3]) < EPS:
        rgb = np.zeros(3)
    else:
        rgb = fg[:3] + bg[:3] * ((1 - fg[3]) / bg[3])
    return _blend(np.concatenate([rgb, [min(summed, 1.0)]]), bg, mix)


def _matte(fg: np.ndarray, bg: np.ndarray, mix: np.ndarray) -> np.ndarray:
    rgb = fg[:3] * fg[3] + bg[:3] * (1 - fg[3])
    return _blend(np.concatenate([rgb, [fg[3] + bg[3] * (1 - fg[3])]]), bg, mix)


def _power(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The library's power: x^y for x > 0; 1 where y = 0, else 0, for x <= 0."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        raised = np.power(np.where(x > 0, x, 1.0), y)
    return np.where(x > 0, raised, np.where(y == 0, 1.0, 0.0))


def _range(
    x: np.ndarray,
    inlow: np.ndarray,
    inhigh: np.ndarray,
    gamma: np.ndarray,
    outlow: np.ndarray,
    outhigh: np.ndarray,
    doclamp: np.ndarray,
) -> np.ndarray:
    """NG_range: remap to [0, 1], sign(t) |t|^(1/gamma), remap out, clamp if asked."""
    t = _divide(x - inlow, inhigh - inlow)
    curved = _power(np.abs(t), _divide(np.ones_like(gamma), gamma)) * np.sign(t)
    out = outlow + curved * (outhigh - outlow)
    if doclamp[0] >= 0.5:
        out = np.clip(out, np.minimum(outlow, outhigh), np.maximum(outlow, outhigh))
    result: np.ndarray = out
    return result


def _ramp4(tl: Any, tr: Any, bl: Any, br: Any, uv: np.ndarray) -> np.ndarray:
    s, t = np.clip(uv, 0, 1)
    return _lerp(_lerp(bl, br, s), _lerp(tl, tr, s), t)


def _checkerboard(c1: Any, c2: Any, tiling: Any, offset: Any, uv: np.ndarray) -> np.ndarray:
    """NG_checkerboard: mix(color2, color1, mod(dot(floor(uv * tiling - offset), 1), 2))."""
    total = np.floor(uv * tiling - offset).sum()
    return _lerp(c2, c1, total - 2 * np.floor(total / 2))


def _f32_range(x: np.ndarray) -> np.ndarray:
    """x with what is past the float32 range at +-inf, as a GPU has it."""
    with np.errstate(over="ignore"):
        return np.asarray(x, dtype=np.float32).astype(np.float64)


def _circle(uv: np.ndarray, center: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """NG_circle: ifgreater(dot(d, d), radius * radius, 0, 1), squares in float32's range."""
    delta = uv - center
    inside = _f32_range((delta * delta).sum()) <= _f32_range(radius * radius)
    return np.atleast_1d(np.where(inside, 1.0, 0.0))


def _rotate2d(v: np.ndarray, degrees: np.ndarray) -> np.ndarray:
    """mx_rotate_vector2."""
    a = np.radians(degrees[0])
    return np.array([np.cos(a) * v[0] + np.sin(a) * v[1], -np.sin(a) * v[0] + np.cos(a) * v[1]])


def _rotate3d(v: np.ndarray, degrees: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """mx_rotate_vector3 (Rodrigues' formula, cross(in, axis)), the axis normalised."""
    a, n = np.radians(degrees[0]), _normalize(axis)
    turned: np.ndarray = v * np.cos(a) + np.cross(v, n) * np.sin(a) + n * (n @ v) * (1 - np.cos(a))
    return turned


def _switch(*ports: np.ndarray) -> np.ndarray:
    """NG_switch_float: ifgreater(k, which, in_k, the next) from in10 (else 0) down to in1."""
    *values, which = ports
    picked: np.ndarray = np.zeros_like(values[0])
    for k in range(10, 0, -1):
        picked = values[k - 1] if k > which[0] else picked
    return picked


def _mx_rgbtohsv(c: np.ndarray) -> np.ndarray:
    """MaterialX's mx_rgbtohsv (lib/mx_hsv.glsl, Foley & van Dam), as it reads."""
    r, g, b = c[:3]
    top, delta = max(r, g, b), max(r, g, b) - min(r, g, b)
    s = delta / top if top > 0 else 0.0
    if s <= 0:
        return np.array([0.0, s, top])
    h = (g - b) / delta if r >= top else 2 + (b - r) / delta if g >= top else 4 + (r - g) / delta
    h /= 6
    return np.array([h + 1 if h < 0 else h, s, top])


def _mx_hsvtorgb(hsv: np.ndarray) -> np.ndarray:
    """MaterialX's mx_hsvtorgb, as it reads."""
    h, s, v = hsv
    if s < 0.0001:
        return np.array([v, v, v])
    h = 6 * (h - np.floor(h))
    sector, f = int(np.trunc(h)), h - np.trunc(h)
    p, q, t = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
    return np.array(
        [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)][min(sector, 5)]
    )


def _hsvadjust(c: np.ndarray, amount: np.ndarray) -> np.ndarray:
    """NG_hsvadjust_color4: (hsv + amount * (1, 0, 0)) * (amount * (0, 1, 1) + (1, 0, 0))."""
    hsv = (_mx_rgbtohsv(c) + amount * [1, 0, 0]) * (amount * [0, 1, 1] + [1, 0, 0])
    return np.concatenate([_mx_hsvtorgb(hsv), c[3:]])


ACESCG = np.array([0.2722287, 0.6740818, 0.0536895])  # MaterialX's saturate's default


def _colorcorrect(c: np.ndarray, *steps: np.ndarray) -> np.ndarray:
    """NG_colorcorrect_color4: hsvadjust, saturate, range's gamma, lift, gain,
    contrast, exposure, alpha apart."""
    hue, saturation, gamma, lift, gain, contrast, pivot, exposure = (float(v[0]) for v in steps)
    x = _hsvadjust(c, np.array([hue, 1.0, 1.0]))[:3]
    x = _lerp(np.full(3, x @ ACESCG), x, saturation)
    x = _power(np.abs(x), _divide(np.ones(1), np.array([gamma]))) * np.sign(x)
    x = (x * (1 - lift) + lift) * gain
    return np.concatenate([_lerp(pivot, x, contrast) * 2.0**exposure, c[3:]])


def _place2d(
    uv: Any, pivot: Any, scale: Any, rotate: Any, offset: Any, order: np.ndarray
) -> np.ndarray:
    """NG_place2d: SRT (0) or TRS (1), MaterialX's switch between them."""
    if order[0] < 0.5:
        srt: np.ndarray = _rotate2d(_divide(uv - pivot, scale), rotate) - offset + pivot
        return srt
    trs: np.ndarray = _divide(_rotate2d(uv - pivot - offset, rotate), scale) + pivot
    return trs


def _split(at: int) -> Meaning:
    """splitlr (at 0, u) and splittb (at 1, v): the second value from the centre on."""

    def meaning(first: Any, second: Any, center: Any, uv: np.ndarray) -> np.ndarray:
        picked: np.ndarray = np.where(uv[at] >= center, second, first)
        return picked

    return meaning


def _step_gt(value: float, limit: float) -> float:
    """MaterialX's ifgreater(value, limit, 0, 1): 1 where value <= limit."""
    return 0.0 if value > limit else 1.0


def _line(uv: np.ndarray, center: Any, radius: Any, p1: Any, p2: Any) -> np.ndarray:
    """NG_line (Inigo Quilez's segment distance): ifgreater(distance, radius, 0, 1)."""
    pa, ba = uv - center - p1, p2 - p1
    h = np.clip(_divide(np.array([pa @ ba]), np.array([ba @ ba]))[0], 0, 1)
    return np.array([_step_gt(float(np.linalg.norm(pa - ba * h)), float(radius[0]))])


def _cloverleaf(uv: np.ndarray, center: Any, radius: Any) -> np.ndarray:
    """NG_cloverleaf: four circles about 2 * center, of the radius, at 2 uv +- radius."""
    s, c, r = 2 * uv, 2 * center, radius
    shifted = [(s[0] + r[0], s[1]), (s[0] - r[0], s[1]), (s[0], s[1] - r[0]), (s[0], s[1] + r[0])]
    inside: np.ndarray = np.max([_circle(np.array(p), c, r) for p in shifted], axis=0)
    return inside


def _hexagon(uv: np.ndarray, center: Any, radius: Any) -> np.ndarray:
    """NG_hexagon, node by node (its sqrt of the sum, then ifgreater(..., 0, 0, 1))."""
    k = np.array([-0.866025, 0.5, 0.57735])
    p = np.abs(uv - center)[::-1]
    p = p - k[:2] * min(float(k[:2] @ p), 0.0) * 2
    q = np.array([-k[0], k[1]])
    p = p - q * min(float(q @ p), 0.0) * 2
    r = float(radius[0])
    p = p - np.array([np.clip(p[0], -k[2] * r, k[2] * r), r])
    total = float(p.sum())
    return np.array([_step_gt(np.sqrt(total) if total >= 0 else -1.0, 0.0)])


def _mx_mod(x: Any, y: float = 1.0) -> Any:
    return x - y * np.floor(x / y)


def _cells(uv: Any, tiling: Any, offset: Any, staggered: Any) -> tuple[np.ndarray, float]:
    """grid's and crosshatch's: the biased coordinates, and x with the stagger shift."""
    at = uv * tiling - offset
    shift = 0.5 if _mx_mod(at[1], 2) > 1 else 0.0
    return at, at[0] + shift if staggered[0] >= 0.5 else at[0]


def _grid(uv: Any, tiling: Any, offset: Any, thickness: Any, staggered: Any) -> np.ndarray:
    at, x = _cells(uv, tiling, offset, staggered)
    size = 1 - float(thickness[0])
    detect = [_step_gt(abs(_mx_mod(v) * 2 - 1), size) for v in (x, at[1])]
    return np.full(3, 1 - min(detect))


def _crosshatch(uv: Any, tiling: Any, offset: Any, thickness: Any, staggered: Any) -> np.ndarray:
    at, x = _cells(uv, tiling, offset, staggered)
    cell = np.array([_mx_mod(x) * 2 - 1, _mx_mod(at[1]) * 2 - 1])
    ends = (((1.0, 1.0), (-1.0, -1.0)), ((-1.0, 1.0), (1.0, -1.0)))
    hits = [_line(cell, np.zeros(2), thickness, np.array(a), np.array(b)) for a, b in ends]
    return np.full(3, max(hits[0][0], hits[1][0]))


Shape = Callable[[np.ndarray, Any, Any], np.ndarray]


def _tiled(shape: Shape, row: float) -> Meaning:
    """NG_tiledcircles, NG_tiledcloverleafs, NG_tiledhexagons: one graph, a shape
    and the rows' spacing (0.866025 for circles and hexagons, 0.5 for clovers)."""

    def meaning(uv: Any, tiling: Any, offset: Any, size: Any, staggered: Any) -> np.ndarray:
        at = uv * tiling - offset
        regular = shape(_mx_mod(at) * 2 - 1, np.zeros(2), size)[0]
        x = _mx_mod(at[0] + (0.5 if _mx_mod(at[1], 2 * row) > row else 0.0))
        y = _mx_mod(at[1], row)
        half = size / 2
        points = ((x, y), (1 - x, y), (x - 0.5, row - y))
        packed = max(shape(np.array(p), np.zeros(2), half)[0] for p in points)
        return np.full(3, packed if staggered[0] >= 0.5 else regular)

    return meaning


RGBA = [
    (0.2, 0.4, 0.6, 0.5),
    (1.0, 0.5, 0.25, 1.0),
    (0.3, 0.3, 0.3, 0.0),  # alpha 0
    (0.8, 0.1, 0.9, 0.75),
    (2.0, -1.0, 0.5, 1.5),  # outside [0, 1]
    (BIG, -BIG, 0.0, 0.5),
]
LAYER_PAIRS = [(fg, bg, mix) for fg in RGBA for bg in RGBA[:4] for mix in (1.0, 0.0, 0.3)]
# fg at burn's pole (0, and below 1e-8), dodge's (1) and near them; a mix past 1.
POLES: list[tuple[float, ...]] = [
    *[(fg, bg, 1.0) for fg, bg in LAYERS],
    (0.0, 0.5, 1.0),
    (0.0, 0.5, 0.25),
    (-0.0, 0.2, 1.0),
    (5e-9, 0.5, 1.0),
    (1e-6, 0.5, 1.0),
    (1.0, 0.5, 1.0),
    (1.0, 0.5, 0.5),
    (1 + 2**-22, 0.5, 1.0),  # next to the pole, exact in float32
    (2.0, 0.5, 1.0),
    (0.5, 0.5, 2.0),
]
UVS = [(0.25, 0.75), (0.0, 0.0), (1.0, 1.0), (-0.5, 2.0), (1.5, -3.0), (0.5, 0.5), (0.1, 0.9)]
DEGREES = [0.0, 90.0, 45.0, -30.0, 180.0, 360.0, 1000.0]


VALUES: list[Values] = [
    Values(
        "remap",
        1,
        (
            (0.5, 0.0, 1.0, 0.0, 1.0),
            (0.25, 0.0, 0.5, 10.0, 20.0),
            (3.0, 1.0, 2.0, 0.0, 1.0),  # outside: not clamped
            (0.5, 1.0, 0.0, 0.0, 1.0),  # a reversed range
            (0.5, 2.0, 2.0, 7.0, 9.0),  # an empty range: to_min
            (-BIG, 0.0, 1.0, 0.0, 1.0),
            (BIG, 0.0, 1.0, 0.0, 2.0),
            (TOP, 0.0, 2.0, TOP, -TOP),  # the lerp's terms overflow, the result not
        ),
        lambda x, a, b, c, d: _lerp(c, d, _divide(x - a, b - a)),
    ),
    Values(
        "remap",
        4,
        ((tuple(range(4)), 0.0, 3.0, (1.0, -1.0, 0.0, BIG), 2.0),),
        lambda x, a, b, c, d: _lerp(c, d, _divide(x - a, b - a)),
    ),
    *_elementwise("one_minus", ONES, lambda x: 1 - x),
    *_elementwise("saturate", [*ONES, (0.5,), (1.0000001,)], lambda x: np.clip(x, 0, 1)),
    Values(
        "safe_normalize",
        3,
        (
            ((3.0, 4.0, 0.0),),
            ((0.0, 0.0, 0.0),),  # zero stays zero
            ((-1.0, 2.0, -2.0),),
            ((BIG, -BIG, 0.0),),
            ((TOP, TOP, TOP),),  # its length is past the range, half of it is not
            ((1e-30, 0.0, -1e-30),),
            ((0.0, -5e-20, 0.0),),
        ),
        _normalize,
        2e-6,  # length's 2^-20 and a division's 2.5 ulp (docs/language.md)
    ),
    Values(
        "safe_normalize",
        4,
        (((LIGHT, -LIGHT, LIGHT, -LIGHT),), ((FLOAT32_MAX, 0.0, 0.0, 0.0),)),
        _normalize,
        2e-6,
    ),
    Values("safe_normalize", 1, ((-2.0,), (0.0,), (BIG,), (-1e-30,)), np.sign),
    Values(
        "luminance",
        3,
        (
            ((1.0, 1.0, 1.0),),
            ((1.0, 0.0, 0.0),),
            ((0.0, 1.0, 0.0),),
            ((0.0, 0.0, 1.0),),
            ((0.0, 0.0, 0.0),),
            ((-1.0, 2.0, 0.5),),
            ((BIG, BIG, BIG),),
            ((TOP, TOP, TOP),),
        ),
        _luminance,
    ),
    Values(
        "contrast",
        1,
        (
            (0.75, 2.0, 0.5),
            (0.25, 0.0, 0.5),
            (0.2, -1.0, 0.5),
            (0.6, 1.0, 0.18),
            (0.9, 0.5, 0.0),
            (BIG, 2.0, 0.5),
            (TOP, 0.5, -TOP),
        ),
        lambda c, a, p: _lerp(p, c, a),
    ),
    Values(
        "contrast",
        4,
        (((0.1, 0.4, 0.7, 1.0), 1.5, 0.5), ((0.0, 1.0, -1.0, 0.5), 0.0, 0.25)),
        lambda c, a, p: _lerp(p, c, a),
    ),
    Values(
        "saturation",
        3,
        (
            ((1.0, 0.0, 0.0), 0.0),
            ((1.0, 0.0, 0.0), 1.0),
            ((0.2, 0.5, 0.9), 2.0),
            ((0.2, 0.5, 0.9), 0.5),
            ((0.3, 0.3, 0.3), 5.0),  # a grey stays grey
            ((0.0, 0.0, 0.0), 3.0),
            ((BIG, -BIG, 0.0), 0.5),
        ),
        lambda c, a: _lerp(_luminance(c), c, a),
    ),
    *_elementwise("screen", PAIRS, lambda a, b: 1 - (1 - a) * (1 - b)),
    *_elementwise("difference", PAIRS, lambda a, b: np.abs(a - b)),
    *_elementwise("lighten", PAIRS, np.maximum),
    *_elementwise("darken", PAIRS, np.minimum),
    *_elementwise("linear_dodge", PAIRS, lambda a, b: np.minimum(a + b, 1)),
    *_elementwise("linear_burn", PAIRS, lambda a, b: np.maximum(a + b - 1, 0)),
    *_elementwise("overlay", LAYERS + OVERFLOWING, _overlay),
    *_elementwise("soft_light", LAYERS + OVERFLOWING, _soft_light),
    Values(
        "hue_shift",
        1,
        tuple((c, angle) for c in HUES for angle in ANGLES),
        _hue_shift,
        1e-4,  # sin and cos: the GPU's within 2^-11 (docs), llvmpipe's far closer here
    ),
    Values("unpack_normal", 1, tuple((t,) for t in TEXELS), _unpack),
    Values(
        "pack_normal",
        1,
        (((0.0, 0.0, 1.0),), ((-1.0, 0.0, 0.0),), ((0.6, -0.8, 0.0),), ((BIG, -BIG, 2.0),)),
        lambda n: n * 0.5 + 0.5,
    ),
    Values(
        "normal_strength",
        1,
        tuple((t, s) for t in TEXELS for s in (1.0, 0.0, 2.5, -1.0))
        + tuple((t, BIG) for t in TEXELS[:5]),  # BIG * BIG would overflow to inf * 0
        _strength,
        2e-6,
    ),
    Values(
        "blend_whiteout",
        1,
        tuple((a, b) for a in TEXELS for b in TEXELS[:4]),
        _whiteout,
        2e-6,
    ),
    Values(
        "blend_reoriented",
        1,
        tuple((a, b) for a in TEXELS for b in TEXELS[:4] if a[2] > 0.0),
        _reoriented,
        2e-6,
    ),
    # MaterialX's compositing (std/compositing.mat)
    Values("premult", 1, tuple((c,) for c in RGBA), _premult),
    Values("unpremult", 1, tuple((c,) for c in RGBA), _unpremult),
    Values("plus", 1, tuple(POLES), lambda fg, bg, m: _blend(bg + fg, bg, m)),
    Values(
        "plus",
        4,
        tuple((fg, bg, 0.5) for fg in RGBA[:3] for bg in RGBA[3:]),
        lambda fg, bg, m: _blend(bg + fg, bg, m),
    ),
    Values("minus", 1, tuple(POLES), lambda fg, bg, m: _blend(bg - fg, bg, m)),
    Values(
        "minus",
        4,
        tuple((fg, bg, 1.0) for fg in RGBA[:3] for bg in RGBA[3:]),
        lambda fg, bg, m: _blend(bg - fg, bg, m),
    ),
    Values("burn", 1, tuple(POLES), _burn),
    Values(
        "burn",
        4,
        (
            ((0.0, 5e-9, 0.5, 2.0), (0.25, 0.5, 0.75, 1.0), 1.0),
            ((0.0, 5e-9, 0.5, 2.0), (0.25, 0.5, 0.75, 1.0), 0.5),
        ),
        _burn,
    ),
    # at the poles the result is 0 whatever bg is, an infinite one too (a selection)
    Values("burn", 1, ((0.0, math.inf, 1.0), (5e-9, -math.inf, 0.5)), _burn),
    Values("dodge", 1, ((1.0, math.inf, 1.0),), _dodge),
    Values("dodge", 1, tuple(POLES), _dodge),
    Values(
        "dodge",
        4,
        (
            ((1.0, 0.0, 0.5, 2.0), (0.25, 0.5, 0.75, 1.0), 1.0),
            ((1.0, 0.0, 0.5, 2.0), (0.25, 0.5, 0.75, 1.0), 0.3),
        ),
        _dodge,
    ),
    Values("over", 1, tuple(LAYER_PAIRS), lambda fg, bg, m: _blend(fg + bg * (1 - fg[3]), bg, m)),
    Values("disjointover", 1, tuple(LAYER_PAIRS), _disjointover),
    Values("in", 1, tuple(LAYER_PAIRS), lambda fg, bg, m: _blend(fg * bg[3], bg, m)),
    Values("out", 1, tuple(LAYER_PAIRS), lambda fg, bg, m: _blend(fg * (1 - bg[3]), bg, m)),
    Values("mask", 1, tuple(LAYER_PAIRS), lambda fg, bg, m: _blend(bg * fg[3], bg, m)),
    Values("matte", 1, tuple(LAYER_PAIRS), _matte),
    Values("inside", 1, tuple(PAIRS[:7]), lambda x, m: x * m),
    Values("inside", 3, (((0.2, 0.5, BIG), 0.5), ((1.0, -1.0, 0.0), 0.0)), lambda x, m: x * m),
    Values("outside", 1, tuple(PAIRS[:7]), lambda x, m: x * (1 - m)),
    Values(
        "outside", 3, (((0.2, 0.5, BIG), 0.25), ((1.0, -1.0, 0.0), 1.0)), lambda x, m: x * (1 - m)
    ),
    # MaterialX's invert and range (std/math.mat)
    *_elementwise("invert", PAIRS, lambda x, amount: amount - x),
    Values(
        "range",
        1,
        (
            (0.5, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0),
            (0.25, 0.0, 1.0, 2.2, 0.0, 1.0, 0.0),
            (0.25, 0.0, 1.0, 0.4545, 10.0, 20.0, 0.0),
            (-0.5, 0.0, 1.0, 2.0, 0.0, 1.0, 0.0),  # the sign is kept
            (1.5, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0),  # clamped
            (1.5, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0),  # not clamped
            (-1.0, 0.0, 1.0, 1.0, 1.0, 0.0, 1.0),  # a reversed out range, clamped
            (0.75, 0.2, 0.6, 1.0, 1.0, 0.0, 0.7),
            (0.3, 0.5, 0.5, 1.0, 7.0, 9.0, 0.0),  # an empty in range: outlow
            (0.3, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0),  # gamma 0: sign(t)
            (0.3, 0.0, 1.0, -1.0, 0.0, 1.0, 0.0),  # gamma -1: 1 / t
            (0.0, 0.0, 1.0, -1.0, 0.0, 1.0, 0.0),
            (TOP, -TOP, TOP, 1.0, 0.0, 1.0, 0.0),  # the differences overflow, the halves not
            (BIG, 0.0, 1.0, 0.5, 0.0, 1.0, 1.0),  # t squared is past the range: clamped
            (BIG, 0.0, 1.0, 0.5, 0.0, 1.0, 0.0),  # unclamped: at the float maximum
        ),
        _range,
        1e-5,  # power: exp2(y log2 x) on the GPU (docs/language.md)
    ),
    Values(
        "range",
        4,
        (((0.1, 0.5, 0.9, 1.2), 0.0, 1.0, (1.0, 2.2, 0.5, 1.0), 0.0, (1.0, 1.0, 1.0, 2.0), 1.0),),
        _range,
        1e-5,
    ),
    # MaterialX's procedural2d (std/pattern.mat), at given texture coordinates
    Values(
        "ramplr",
        1,
        tuple((0.0, 1.0, uv) for uv in UVS) + ((-2.0, 5.0, (0.3, 0.0)),),
        lambda left, right, uv: _lerp(left, right, np.clip(uv[0], 0, 1)),
    ),
    Values(
        "ramplr",
        3,
        tuple(((1.0, 0.0, 0.0), (0.0, 0.5, 1.0), uv) for uv in UVS),
        lambda left, right, uv: _lerp(left, right, np.clip(uv[0], 0, 1)),
    ),
    Values(
        "ramptb",
        1,
        tuple((1.0, 0.0, uv) for uv in UVS),
        lambda top, bottom, uv: _lerp(bottom, top, np.clip(uv[1], 0, 1)),
    ),
    Values(
        "ramptb",
        4,
        tuple(((1.0, 0.0, 0.0, 1.0), 0.25, uv) for uv in UVS),
        lambda top, bottom, uv: _lerp(bottom, top, np.clip(uv[1], 0, 1)),
    ),
    Values("ramp4", 1, tuple((1.0, 2.0, 3.0, 4.0, uv) for uv in UVS), _ramp4),
    Values(
        "ramp4",
        3,
        tuple(((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), 1.0, uv) for uv in UVS),
        _ramp4,
    ),
    Values(
        "splitlr",
        1,
        tuple((0.0, 1.0, c, uv) for uv in UVS for c in (0.5, 0.25, 0.0))
        # a selection: the side not picked may be infinite
        + ((math.inf, 1.0, 0.5, (0.7, 0.0)), (1.0, -math.inf, 0.5, (0.2, 0.0))),
        _split(0),
    ),
    Values(
        "splitlr",
        3,
        tuple(((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5, uv) for uv in UVS),
        _split(0),
    ),
    Values(
        "splittb",
        1,
        tuple((1.0, 0.0, c, uv) for uv in UVS for c in (0.5, 0.75, 1.0)),
        lambda top, bottom, c, uv: _split(1)(bottom, top, c, uv),
    ),
    Values(
        "checkerboard",
        1,
        tuple(
            ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), tiling, offset, uv)
            for uv in UVS
            for tiling, offset in (((8.0, 8.0), 0.0), ((3.0, 5.0), (0.5, -0.25)))
        )
        + (((1.0, 1.0, 1.0), 0.0, (8.0, 8.0), 0.0, (-BIG, BIG)),),
        _checkerboard,
    ),
    Values(
        "circle",
        1,
        tuple((uv, (0.5, 0.5), 0.3) for uv in UVS)
        + (
            ((0.5, 0.0), 0.0, 0.5),  # on the edge: inside
            ((0.5, 0.0), 0.0, -0.5),  # a negative radius
            ((0.0, 0.0), 0.0, 0.0),  # radius 0: only the centre
            ((0.1, 0.0), 0.0, 0.0),
            ((BIG, 0.0), 0.0, 1.0),  # the square is past the range: outside
            ((BIG, 0.0), 0.0, 1e20),  # the radius's too: inside
        ),
        _circle,
    ),
    Values(
        "contrast",
        3,
        (
            ((0.2, 0.5, 0.9), (2.0, 0.5, 1.0), (0.5, 0.18, 0.0)),
            ((1.0, 0.0, -1.0), 0.0, (0.1, 0.2, 0.3)),
        ),
        lambda c, a, p: _lerp(p, c, a),
    ),
    Values(
        "trianglewave",
        1,
        tuple((x,) for x in (0.0, 0.25, 0.5, 0.75, 1.0, -0.25, -3.6, 7.1, 2.0**24, -BIG)),
        lambda x: 0.5 - np.abs(np.where(np.abs(x) >= 2**24, 0.0, _mx_mod(np.abs(x))) - 0.5),
    ),
    Values(
        "trianglewave",
        4,
        (((0.1, 0.6, -1.4, 12.5),),),
        lambda x: 0.5 - np.abs(_mx_mod(np.abs(x)) - 0.5),
    ),
    Values(
        "line",
        1,
        tuple((uv, 0.0, 0.1, (0.25, 0.25), (0.75, 0.75)) for uv in UVS)
        + (
            ((0.5, 0.6), 0.0, 0.2, (0.25, 0.25), (0.75, 0.75)),
            ((0.9, 0.9), 0.0, 0.2, (0.25, 0.25), (0.75, 0.75)),  # past the end, rounded
            ((0.95, 0.95), 0.0, 0.2, (0.25, 0.25), (0.75, 0.75)),
            ((0.6, 0.5), (0.1, 0.0), 0.05, (0.25, 0.25), (0.75, 0.75)),  # moved by center
            ((0.3, 0.3), 0.0, 0.1, (0.25, 0.25), (0.25, 0.25)),  # a point: a disc
            ((0.5, 0.5), 0.0, 0.0, (0.0, 0.0), (1.0, 1.0)),  # radius 0: on the segment
        ),
        _line,
    ),
    Values(
        "cloverleaf",
        1,
        tuple((uv, (0.5, 0.5), 0.5) for uv in UVS)
        + tuple(
            (uv, 0.0, 0.5) for uv in ((0.1, 0.2), (0.3, 0.0), (0.2, 0.2), (0.0, 0.0), (0.4, 0.4))
        ),
        _cloverleaf,
    ),
    Values(
        "hexagon",
        1,
        tuple((uv, (0.5, 0.5), 0.4) for uv in UVS)
        + tuple(
            ((x, y), 0.0, 0.5)
            for x, y in (
                (0.0, 0.45),
                (0.45, 0.0),
                (0.3, 0.3),
                (0.4, 0.1),
                (0.1, 0.55),
                (-0.2, -0.3),
                (0.0, 0.55),  # towards a corner: inside
                (0.55, 0.0),  # towards a side: outside
                (0.0, -0.57),
                (-0.52, 0.0),
            )
        ),
        _hexagon,
    ),
    Values(
        "grid",
        1,
        tuple((uv, (4.0, 4.0), 0.0, 0.1, s) for uv in UVS for s in (0.0, 1.0))
        + tuple(((0.49, y), (2.0, 2.0), (0.3, 0.0), 0.2, 1.0) for y in (0.2, 0.7, 1.3))
        # a cell's middle (x 0.5), in a row kept (y 0.7) and in one shifted onto a line (1.5)
        + tuple(((0.25, v), (2.0, 2.0), 0.0, 0.1, s) for v in (0.35, 0.75) for s in (0.0, 1.0)),
        _grid,
    ),
    Values(
        "crosshatch",
        1,
        tuple((uv, (3.0, 3.0), 0.0, 0.1, s) for uv in UVS for s in (0.0, 1.0))
        + tuple(((x, x), 1.0, 0.0, 0.05, 0.0) for x in (0.5, 0.52, 0.6)),
        _crosshatch,
    ),
    Values(
        "tiledcircles",
        1,
        tuple((uv, (3.0, 3.0), (0.1, 0.0), 0.6, s) for uv in UVS for s in (0.0, 1.0)),
        _tiled(_circle, 0.866025),
    ),
    Values(
        "tiledcloverleafs",
        1,
        tuple((uv, (3.0, 3.0), (0.13, 0.07), 0.8, s) for uv in UVS for s in (0.0, 1.0)),
        _tiled(_cloverleaf, 0.5),
    ),
    Values(
        "tiledhexagons",
        1,
        tuple((uv, (3.0, 3.0), (0.1, 0.0), 0.7, s) for uv in UVS for s in (0.0, 1.0)),
        _tiled(_hexagon, 0.866025),
    ),
    Values(
        "safepower",
        1,
        tuple(
            (x, y)
            for x in (0.5, -0.5, 2.0, -8.0, 0.0, -0.0)
            for y in (2.0, 0.5, 1.0 / 3, 0.0, -1.0)
        )
        + ((-BIG, 2.0),),  # past the range: -inf on both sides
        lambda x, y: np.sign(x) * _power(np.abs(x), y),
        1e-5,  # power's exp2(y log2 x)
    ),
    Values(
        "safepower",
        3,
        (((-0.25, 0.25, 3.0), (2.0, 0.5, -2.0)), ((-1.0, 0.0, 1.0), 0.0)),
        lambda x, y: np.sign(x) * _power(np.abs(x), y),
        1e-5,
    ),
    Values(
        "switch",
        1,
        tuple(
            (*(float(k) for k in range(1, 11)), w)
            for w in (0.0, 0.99, 1.0, 2.5, 9.0, 9.99, 10.0, 11.0, -3.0)
        )
        + ((1.0, BIG, TOP, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),),  # huge values not picked
        _switch,
    ),
    Values(
        "switch",
        3,
        tuple((*(((k, -k, 0.5 * k)) for k in range(1, 11)), w) for w in (0.5, 4.2, 12.0)),
        _switch,
    ),
    Values(
        "hsvadjust",
        1,
        tuple(
            (c, amount)
            for c in (
                (0.8, 0.3, 0.1, 1.0),
                (0.2, 0.5, 0.9, 0.4),
                (0.3, 0.3, 0.3, 1.0),
                (0.0, 0.0, 0.0, 0.5),
            )
            for amount in (
                (0.0, 1.0, 1.0),
                (0.25, 1.0, 1.0),
                (-0.6, 0.5, 1.2),
                (1.5, 0.0, 0.7),
                (0.1, 2.0, 1.0),
            )
        ),
        _hsvadjust,
        1e-5,  # rgbtohsv's and hsvtorgb's tolerances (docs/language.md)
    ),
    Values(
        "colorcorrect",
        1,
        tuple(
            (c, *steps)
            for c in ((0.8, 0.3, 0.1, 1.0), (0.2, 0.5, 0.9, 0.4), (0.5, 0.5, 0.5, 1.0))
            for steps in (
                (0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.5, 0.0),  # the defaults: c as it is
                (0.2, 1.0, 1.0, 0.0, 1.0, 1.0, 0.5, 0.0),
                (0.0, 0.3, 1.0, 0.0, 1.0, 1.0, 0.5, 0.0),
                (0.0, 1.0, 2.2, 0.0, 1.0, 1.0, 0.5, 0.0),
                (0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.5, 0.0),  # gamma 0: the sign
                (0.0, 1.0, 1.0, 0.2, 0.8, 1.0, 0.5, 0.0),
                (0.0, 1.0, 1.0, 0.0, 1.0, 1.6, 0.18, 0.0),
                (0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.5, -1.5),
                (-0.3, 1.8, 0.6, 0.1, 1.2, 0.7, 0.4, 0.5),
            )
        ),
        _colorcorrect,
        1e-5,
    ),
    # MaterialX's rotate2d and place2d (std/transform.mat)
    Values(
        "rotate2d",
        1,
        tuple((v, d) for v in ((1.0, 0.0), (0.3, -0.7)) for d in DEGREES),
        _rotate2d,
        1e-4,
    ),  # sin and cos, as hue_shift
    Values(
        "rotate3d",
        1,
        tuple(
            (v, d, axis)
            for v in ((1.0, 0.0, 0.0), (0.3, -0.7, 0.2))
            for d in (0.0, 90.0, -30.0, 200.0)
            for axis in ((0.0, 1.0, 0.0), (0.0, 0.0, 2.0), (1.0, 1.0, 1.0))
        )
        + (((0.3, -0.7, 0.2), 45.0, (0.0, 0.0, 0.0)),),  # a zero axis: in * cos a
        _rotate3d,
        1e-4,  # sin and cos
    ),
    Values(
        "place2d",
        1,
        tuple(
            (uv, (0.5, 0.5), (2.0, 4.0), 30.0, (0.1, 0.2), order)
            for uv in UVS
            for order in (0.0, 1.0)
        )
        + (
            ((0.25, 0.75), 0.0, 1.0, 0.0, 0.0, 0.0),  # the identity
            ((0.25, 0.75), (0.5, 0.5), (0.0, 2.0), 0.0, 0.0, 0.0),  # scale 0: 0 there
            ((0.25, 0.75), 0.0, 1.0, 90.0, (0.5, 0.0), 0.7),
        ),
        _place2d,
        1e-4,
    ),
]


def test_every_std_node_has_values_tested() -> None:
    assert {v.node for v in VALUES} == set(BY_NAME)


@dataclass(frozen=True)
class Compiled:
    build: MaterialBuild  # the preview of `v`: all components, unclamped
    widths: tuple[int, ...]  # of p0, p1, ...
    result_width: int


def _compile(values: Values) -> Compiled:
    node = BY_NAME[values.node]
    analysis = _analysis(node, values.generic_width)
    typed = analysis.typed[0]
    assert typed is not None
    build = preview_build(typed, "v", analysis.source)
    assert build is not None
    widths = tuple(_width_of(t, values.generic_width) for t in node.port_types)
    value = next(b for b in typed.ir.bindings if b.name == "v")
    return Compiled(build, widths, typed.ir.nodes[value.node].width)


def _components(value: Value, width: int) -> tuple[float, ...]:
    return (value,) * width if isinstance(value, float) else value


def _reference(compiled: Compiled, params: dict[str, tuple[float, ...]]) -> np.ndarray:
    material = compiled.build.material
    values = evaluate_nodes(material, Fragments.make(1), Scene(params=params))
    value = values[dict(material.ir.outputs)["color"]][0]
    with np.errstate(over="ignore"):  # an overflow to inf is a value here
        return np.asarray(value, dtype=np.float32).astype(np.float64)


def _close(got: float, want: float, tolerance: float) -> bool:
    if math.isinf(want):
        return got == want
    return abs(got - want) <= tolerance * max(1.0, abs(want))


def _in_range(value: np.ndarray) -> bool:
    return bool(np.isfinite(value).all() and (np.abs(value) <= FLOAT32_MAX).all())


@pytest.mark.parametrize("values", VALUES, ids=lambda v: f"{v.node}-{_type_name(v.generic_width)}")
def test_values_on_gpu_and_reference(values: Values, gl: Any) -> None:
    """GPU against the reference on every case; and both against the node's
    meaning wherever that is in the float range (beyond it the GPU's and the
    reference's +-inf are what the node's arithmetic gives)."""
    compiled = _compile(values)
    every = [
        {
            f"p{i}": _components(v, w)
            for i, (v, w) in enumerate(zip(case, compiled.widths, strict=True))
        }
        for case in values.cases
    ]
    images = render_each(gl, compiled.build.shaders, every)  # validated and linked once
    for case, params, image in zip(values.cases, every, images, strict=True):
        reference = _reference(compiled, params)
        assert not np.isnan(reference).any(), f"{values.node}{case}: NaN in the reference"
        gpu = image[0, 0, : compiled.result_width]
        meaning = values.meaning(*[np.array(v, dtype=np.float64) for v in params.values()])
        meaning = np.broadcast_to(meaning, reference.shape)
        for lane, want in enumerate(reference.tolist()):
            got = float(gpu[lane])
            assert _close(got, want, values.tolerance), f"{values.node}{case}[{lane}]: GPU {got}"
        if _in_range(meaning):
            for lane, want in enumerate(meaning.tolist()):
                got = float(reference[lane])
                assert _close(got, want, values.tolerance), (
                    f"{values.node}{case}[{lane}]: reference {got}, meaning {want}"
                )


# ---- what the normal nodes promise ----


def _texel_value(text: str) -> np.ndarray:
    """The value of `v` in a constant material of the normal library."""
    material = (
        f'import "std/normal.mat"\nmaterial N {{\n    v = {text}\n    output {{ normal = v }}\n}}\n'
    )
    analysis = analyse(Source("n.mat", material))
    assert _messages(analysis) == []
    typed = analysis.typed[0]
    assert typed is not None
    build = preview_build(typed, "v", analysis.source)
    assert build is not None
    values = evaluate_nodes(build.material, Fragments.make(1))
    value: np.ndarray = values[dict(build.material.ir.outputs)["color"]][0]
    return value


FLAT = "vec4(0.5, 0.5, 1, 1)"
BUMP = "vec4(0.8, 0.3, 0.9, 1)"


def test_a_flat_detail_keeps_the_base_and_a_flat_base_takes_the_detail() -> None:
    bump = _texel_value(f"normal_strength({BUMP})")  # the bump, normalised
    for node in ("blend_whiteout", "blend_reoriented"):
        assert np.allclose(_texel_value(f"{node}({BUMP}, {FLAT})"), bump), node
        assert np.allclose(_texel_value(f"{node}({FLAT}, {BUMP})"), bump), node


def test_strength_zero_is_flat_and_one_only_normalises() -> None:
    assert np.allclose(_texel_value(f"normal_strength({BUMP}, 0)"), [0.5, 0.5, 1.0])
    unit = _normalize(np.array([0.6, -0.4, 0.8]))
    assert np.allclose(_texel_value(f"normal_strength({BUMP})"), unit * 0.5 + 0.5)


def test_the_results_are_what_the_normal_field_reads() -> None:
    """A blend of two texels, unpacked as the main node does (2x - 1), is unit length."""
    for node in ("blend_whiteout", "blend_reoriented"):
        texel = _texel_value(f"{node}({BUMP}, vec4(0.3, 0.6, 0.8, 1))")
        assert math.isclose(float(np.linalg.norm(texel * 2 - 1)), 1.0, rel_tol=1e-6), node


# ---- MaterialX's patterns at their default texcoord, drawn over the quad ----

RED, GREEN, BLUE, WHITE, BLACK = np.eye(3)[0], np.eye(3)[1], np.eye(3)[2], np.ones(3), np.zeros(3)
PATTERN_DRAWS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    # the text of `v`, and its meaning at a pixel centre's texture coordinates
    "checkerboard(#ff0000, #0000ff, vec2(4, 3), vec2(0.5, 0))": lambda p: _checkerboard(
        RED, BLUE, np.array([4.0, 3.0]), np.array([0.5, 0]), p
    ),
    "vec3(circle(center: vec2(0.5), radius: 0.3))": lambda p: np.repeat(
        _circle(p, np.full(2, 0.5), np.array(0.3)), 3
    ),
    "ramp4(#ff0000, #00ff00, #0000ff, #ffffff)": lambda p: _ramp4(RED, GREEN, BLUE, WHITE, p),
    "splitlr(#ff0000, #0000ff, 0.3) + ramptb(#000000, #00ff00)": lambda p: (
        np.where(p[0] >= 0.3, BLUE, RED) + _lerp(GREEN, BLACK, np.clip(p[1], 0, 1))
    ),
    "checkerboard(texcoord: place2d(pivot: vec2(0.5), scale: vec2(2), rotate: 30))": lambda p: (
        _checkerboard(
            WHITE,
            BLACK,
            np.full(2, 8.0),
            np.zeros(2),
            _place2d(
                p, np.full(2, 0.5), np.full(2, 2.0), np.array([30.0]), np.zeros(2), np.zeros(1)
            ),
        )
    ),
}
SIDE = 16


@pytest.mark.parametrize("text", PATTERN_DRAWS)
def test_patterns_over_the_mesh_texcoord(text: str, gl: Any) -> None:
    """A pattern left at its default texcoord, drawn over a 16 x 16 quad: the GPU
    against the reference at the pixel centres, and the reference against
    MaterialX's formula there (no centre lies on a cell's edge)."""
    material = (
        'import "std/pattern.mat"\nimport "std/transform.mat"\n'
        f"material P {{\n    shading unlit\n    v = {text}\n    output {{ color = v }}\n}}\n"
    )
    analysis = analyse(Source("p.mat", material))
    assert _messages(analysis) == []
    typed = analysis.typed[0]
    assert typed is not None
    build = preview_build(typed, "v", analysis.source)
    assert build is not None
    centres = (np.arange(SIDE) + 0.5) / SIDE
    uv = np.array([(u, v) for v in centres for u in centres], dtype=np.float32).astype(np.float64)
    values = evaluate_nodes(build.material, Fragments.make(len(uv), texcoord=uv))
    reference = values[dict(build.material.ir.outputs)["color"]][:, :3]
    gpu = render(gl, build.shaders, size=(SIDE, SIDE))[:, :, :3].reshape(-1, 3)
    assert np.abs(gpu - reference).max() <= 1e-5, text
    meaning = np.array([PATTERN_DRAWS[text](p) for p in uv])
    assert np.abs(reference - meaning).max() <= 1e-6, text


# ---- parity: MaterialX's own GLSL of its node beside the std node's ----


def _mx(kind: str, type_: str, name: str, *inputs: tuple[str, str, str]) -> str:
    """One MaterialX node: inputs (name, type, value), a value '@node' connects."""
    body = "".join(
        f'<input name="{n}" type="{t}" nodename="{v[1:]}" />'
        if v.startswith("@")
        else f'<input name="{n}" type="{t}" value="{v}" />'
        for n, t, v in inputs
    )
    return f'<{kind} name="{name}" type="{type_}">{body}</{kind}>'


RAMP_U = _mx("ramplr", "float", "u", ("valuel", "float", "0.1"), ("valuer", "float", "0.9"))
RAMP_V = _mx("ramptb", "float", "v", ("valuet", "float", "1"), ("valueb", "float", "0.2"))
UV = '<texcoord name="uv" type="vector2" />'
# fg: a colour ramp with alpha u, bg: a checkerboard under alpha v (each as MaterialX
# combines a color3 and a float into a color4)
LAYERS_MX = (
    RAMP_U
    + RAMP_V
    + _mx(
        "ramptb",
        "color3",
        "top",
        ("valuet", "color3", "1, 0.2, 0"),
        ("valueb", "color3", "0, 0.5, 1"),
    )
    + _mx("checkerboard", "color3", "board", ("uvtiling", "vector2", "4, 4"))
    + _mx("combine2", "color4", "fg", ("in1", "color3", "@top"), ("in2", "float", "@u"))
    + _mx("combine2", "color4", "bg", ("in1", "color3", "@board"), ("in2", "float", "@v"))
)
FG = "vec4(ramptb(vec3(1, 0.2, 0), vec3(0, 0.5, 1)), ramplr(0.1, 0.9))"
BG = "vec4(checkerboard(uvtiling: vec2(4, 4)), ramptb(1, 0.2))"
FLOATS = "ramplr(0.1, 0.9), ramptb(1, 0.2)"


def _layers(node: str, *extra: tuple[str, str, str]) -> str:
    return LAYERS_MX + _mx(
        node, "color4", "n", ("fg", "color4", "@fg"), ("bg", "color4", "@bg"), *extra
    )


def _floats(node: str, *extra: tuple[str, str, str]) -> str:
    return (
        RAMP_U
        + RAMP_V
        + _mx(node, "float", "n", ("fg", "float", "@u"), ("bg", "float", "@v"), *extra)
    )


PLACED = (
    ("pivot", "vector2", "0.5, 0.5"),
    ("scale", "vector2", "2, 1.5"),
    ("rotate", "float", "30"),
    ("offset", "vector2", "0.1, 0.2"),
)
PLACE = "pivot: vec2(0.5), scale: vec2(2, 1.5), rotate: 30, offset: vec2(0.1, 0.2)"
CENTRED = (("center", "vector2", "0.5, 0.5"),)
PARITY: dict[str, tuple[str, str]] = {
    # case: (the std node's text for `color`, MaterialX's nodes, the last one `n`)
    "ramplr": (
        "ramplr(#ff0000, #0000ff)",
        _mx(
            "ramplr",
            "color3",
            "n",
            ("valuel", "color3", "1, 0, 0"),
            ("valuer", "color3", "0, 0, 1"),
        ),
    ),
    "ramptb": (
        "ramptb(#00ff00, #ff00ff)",
        _mx(
            "ramptb",
            "color3",
            "n",
            ("valuet", "color3", "0, 1, 0"),
            ("valueb", "color3", "1, 0, 1"),
        ),
    ),
    "ramp4": (
        "ramp4(#ff0000, #00ff00, #0000ff, #ffffff)",
        _mx(
            "ramp4",
            "color3",
            "n",
            ("valuetl", "color3", "1, 0, 0"),
            ("valuetr", "color3", "0, 1, 0"),
            ("valuebl", "color3", "0, 0, 1"),
            ("valuebr", "color3", "1, 1, 1"),
        ),
    ),
    "splitlr": (
        "splitlr(#ff0000, #0000ff, 0.3)",
        _mx(
            "splitlr",
            "color3",
            "n",
            ("valuel", "color3", "1, 0, 0"),
            ("valuer", "color3", "0, 0, 1"),
            ("center", "float", "0.3"),
        ),
    ),
    "splittb": (
        "splittb(#ff0000, #0000ff, 0.6)",
        _mx(
            "splittb",
            "color3",
            "n",
            ("valuet", "color3", "1, 0, 0"),
            ("valueb", "color3", "0, 0, 1"),
            ("center", "float", "0.6"),
        ),
    ),
    "checkerboard": (
        "checkerboard(#ff0000, uvtiling: vec2(4, 3))",
        _mx(
            "checkerboard",
            "color3",
            "n",
            ("color1", "color3", "1, 0, 0"),
            ("uvtiling", "vector2", "4, 3"),
        ),
    ),
    "circle": (
        "circle(center: vec2(0.5), radius: 0.3)",
        _mx("circle", "float", "n", *CENTRED, ("radius", "float", "0.3")),
    ),
    "line": (
        "line(center: vec2(0.1), radius: 0.05)",
        _mx("line", "float", "n", ("center", "vector2", "0.1, 0.1"), ("radius", "float", "0.05")),
    ),
    "cloverleaf": (
        "cloverleaf(center: vec2(0.5), radius: 0.4)",
        _mx("cloverleaf", "float", "n", *CENTRED, ("radius", "float", "0.4")),
    ),
    "hexagon": (
        "hexagon(center: vec2(0.5), radius: 0.3)",
        _mx("hexagon", "float", "n", *CENTRED, ("radius", "float", "0.3")),
    ),
    "grid": (
        "grid(uvtiling: vec2(4), thickness: 0.1)",
        _mx("grid", "color3", "n", ("uvtiling", "vector2", "4, 4"), ("thickness", "float", "0.1")),
    ),
    "grid staggered": (
        "grid(uvtiling: vec2(4), thickness: 0.1, staggered: 1)",
        _mx(
            "grid",
            "color3",
            "n",
            ("uvtiling", "vector2", "4, 4"),
            ("thickness", "float", "0.1"),
            ("staggered", "boolean", "true"),
        ),
    ),
    "crosshatch": (
        "crosshatch(uvtiling: vec2(3), thickness: 0.08, staggered: 1)",
        _mx(
            "crosshatch",
            "color3",
            "n",
            ("uvtiling", "vector2", "3, 3"),
            ("thickness", "float", "0.08"),
            ("staggered", "boolean", "true"),
        ),
    ),
    "tiledcircles": (
        "tiledcircles(uvtiling: vec2(3), size: 0.6)",
        _mx(
            "tiledcircles", "color3", "n", ("uvtiling", "vector2", "3, 3"), ("size", "float", "0.6")
        ),
    ),
    "tiledcircles staggered": (
        "tiledcircles(uvtiling: vec2(3), size: 0.6, staggered: 1)",
        _mx(
            "tiledcircles",
            "color3",
            "n",
            ("uvtiling", "vector2", "3, 3"),
            ("size", "float", "0.6"),
            ("staggered", "boolean", "true"),
        ),
    ),
    "tiledcloverleafs": (
        "tiledcloverleafs(uvtiling: vec2(2), size: 0.8, staggered: 1)",
        _mx(
            "tiledcloverleafs",
            "color3",
            "n",
            ("uvtiling", "vector2", "2, 2"),
            ("size", "float", "0.8"),
            ("staggered", "boolean", "true"),
        ),
    ),
    "tiledhexagons": (
        "tiledhexagons(uvtiling: vec2(3), size: 0.7)",
        _mx(
            "tiledhexagons",
            "color3",
            "n",
            ("uvtiling", "vector2", "3, 3"),
            ("size", "float", "0.7"),
        ),
    ),
    # Not "tiledhexagons staggered": MaterialX's hexagon takes the square root of a
    # negative sum inside the shape (undefined in GLSL), and llvmpipe draws its
    # staggered form all black; `p3_sum > 0` for `sqrt(p3_sum) > 0` there gives
    # matc's image (checked by hand).
    "place2d": (
        f"checkerboard(texcoord: place2d({PLACE}))",
        _mx("place2d", "vector2", "p", ("texcoord", "vector2", "@uv"), *PLACED).replace(
            "<place2d", UV + "<place2d"
        )
        + _mx("checkerboard", "color3", "n", ("texcoord", "vector2", "@p")),
    ),
    "place2d TRS": (
        f"checkerboard(texcoord: place2d({PLACE}, operationorder: 1))",
        UV
        + _mx(
            "place2d",
            "vector2",
            "p",
            ("texcoord", "vector2", "@uv"),
            *PLACED,
            ("operationorder", "integer", "1"),
        )
        + _mx("checkerboard", "color3", "n", ("texcoord", "vector2", "@p")),
    ),
    "rotate2d": (
        "checkerboard(texcoord: rotate2d(texcoord(), 30))",
        UV
        + _mx("rotate2d", "vector2", "r", ("in", "vector2", "@uv"), ("amount", "float", "30"))
        + _mx("checkerboard", "color3", "n", ("texcoord", "vector2", "@r")),
    ),
    "range": (
        "range(ramplr(0.1, 0.9), gamma: 2.2, outlow: 0.2, outhigh: 0.7, doclamp: 1)",
        RAMP_U
        + _mx(
            "range",
            "float",
            "n",
            ("in", "float", "@u"),
            ("gamma", "float", "2.2"),
            ("outlow", "float", "0.2"),
            ("outhigh", "float", "0.7"),
            ("doclamp", "boolean", "true"),
        ),
    ),
    "trianglewave": (
        "trianglewave(ramplr(-2, 3)) * 2",
        RAMP_U.replace('"0.1"', '"-2"').replace('"0.9"', '"3"')
        + _mx("trianglewave", "float", "t", ("in", "float", "@u"))
        + _mx("multiply", "float", "n", ("in1", "float", "@t"), ("in2", "float", "2")),
    ),
    "hsvadjust": (
        f"hsvadjust({FG}, vec3(0.3, 0.7, 1.2)).rgb",
        LAYERS_MX
        + _mx(
            "hsvadjust",
            "color4",
            "n",
            ("in", "color4", "@fg"),
            ("amount", "vector3", "0.3, 0.7, 1.2"),
        ),
    ),
    "colorcorrect": (
        f"colorcorrect({FG}, 0.2, 1.4, 1.8, 0.1, 0.9, 1.3, 0.4, 0.5).rgb",
        LAYERS_MX
        + _mx(
            "colorcorrect",
            "color4",
            "n",
            ("in", "color4", "@fg"),
            *(
                (name, "float", value)
                for name, value in zip(
                    (
                        "hue",
                        "saturation",
                        "gamma",
                        "lift",
                        "gain",
                        "contrast",
                        "contrastpivot",
                        "exposure",
                    ),
                    ("0.2", "1.4", "1.8", "0.1", "0.9", "1.3", "0.4", "0.5"),
                    strict=True,
                )
            ),
        ),
    ),
    "invert": (
        "invert(ramplr(0.1, 0.9))",
        RAMP_U + _mx("invert", "float", "n", ("in", "float", "@u")),
    ),
    "premult": (
        f"premult({FG}).rgb",
        LAYERS_MX + _mx("premult", "color4", "n", ("in", "color4", "@fg")),
    ),
    "unpremult": (
        f"unpremult({BG}).rgb * 0.5",
        LAYERS_MX
        + _mx("unpremult", "color4", "q", ("in", "color4", "@bg"))
        + _mx("multiply", "color4", "n", ("in1", "color4", "@q"), ("in2", "float", "0.5")),
    ),
    **{
        node: (f"{node}({FG}, {BG}).rgb", _layers(node))
        for node in ("over", "disjointover", "in", "out", "mask", "matte")
    },
    "over mix": (f"over({FG}, {BG}, 0.4).rgb", _layers("over", ("mix", "float", "0.4"))),
    **{node: (f"{node}({FLOATS})", _floats(node)) for node in ("plus", "minus", "burn", "dodge")},
    # std/blend.mat's (base a = MaterialX's bg, layer b = its fg; mix at its default)
    **{
        node: (f"{node}(ramptb(1, 0.2), ramplr(0.1, 0.9))", _floats(node))
        for node in ("screen", "difference", "overlay")
    },
    "burn mix": (f"burn({FLOATS}, 0.6)", _floats("burn", ("mix", "float", "0.6"))),
    "inside": (
        "inside(ramplr(0.1, 0.9), ramptb(1, 0.2))",
        RAMP_U
        + RAMP_V
        + _mx("inside", "float", "n", ("in", "float", "@u"), ("mask", "float", "@v")),
    ),
    "outside": (
        "outside(ramplr(0.1, 0.9), ramptb(1, 0.2))",
        RAMP_U
        + RAMP_V
        + _mx("outside", "float", "n", ("in", "float", "@u"), ("mask", "float", "@v")),
    ),
}
PARITY_SIDE = 128


def _parity(gl: Any, case: str) -> tuple[float, float]:
    """Mean and largest difference in 8-bit steps between MaterialX's GLSL of its
    node (MaterialX.PyMaterialXGenGlsl) and matc's std node, on one quad."""
    from materialx_render import draw, generated_glsl

    text, nodes = PARITY[case]
    imports = "".join(f'import "{p}"\n' for p in sorted({n.path for n in NODES}))
    material = (
        f"{imports}material Case {{\n    shading unlit\n    output {{ color = {text} }}\n}}\n"
    )
    compilation = compile_source(Source("case.mat", material))
    assert compilation.ok, _messages(compilation.analysis)
    ours = render(gl, compilation.builds[0].shaders, size=(PARITY_SIDE, PARITY_SIDE))
    out_type = re.findall(r'name="n" type="(\w+)"', nodes)[0]
    document = (
        '<?xml version="1.0"?>\n<materialx version="1.39"><nodegraph name="NG_Case">'
        f'{nodes}<output name="out" type="{out_type}" nodename="n" /></nodegraph></materialx>'
    )
    theirs = draw(gl, *generated_glsl(document, "NG_Case", "out"), (PARITY_SIDE, PARITY_SIDE))
    assert np.ptp(theirs[..., :3]) > 0.1, f"{case} varies across the quad"

    def steps(image: np.ndarray) -> np.ndarray:
        rounded: np.ndarray = np.round(np.clip(image[..., :3], 0.0, 1.0) * 255.0)
        return rounded

    difference = np.abs(steps(ours) - steps(theirs))
    return float(difference.mean()), float(difference.max())


@pytest.mark.parametrize("case", PARITY)
def test_parity_with_materialx_glsl(case: str, gl: Any) -> None:
    """The issue's parity measure for the std nodes of MaterialX's names: at most
    one 8-bit step on average (the splits differ in the one column MaterialX
    antialiases with derivatives)."""
    mean, _ = _parity(gl, case)
    assert mean <= 1.0, case
