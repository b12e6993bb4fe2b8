"""The node library (compiler/matc/ir/nodes.py) is complete, and docs/language.md agrees
with it: every node is documented with its edges text verbatim, every diagnostic
code, shading model, output field and blend mode is in the reference, and the
reference evaluator keeps the finite-ness promises that the edges texts make."""

from __future__ import annotations

import contextlib
import io
import itertools
import re
import string
from pathlib import Path

import numpy as np
import pytest

from matc import ir
from matc.backends import implementation_tables
from matc.backends.glsl.implementations import IMPLEMENTATIONS
from matc.diagnostics import CODES
from matc.ir.nodes import (
    ALIASES,
    BY_NAME,
    ELEMENTWISE,
    NODES,
    REDUCTION,
    VECTOR,
    NodeDef,
    Port,
    PortKind,
    fixed,
    is_pure,
    lookup,
    operand_width,
    port_width,
)
from matc.ir.shading import BLEND_MODES, SHADING_MODELS
from matc.ir.types import FLOAT32_MAX, FLOAT32_MIN_NORMAL, promote_array, type_name

DOC_PATH = Path(__file__).resolve().parent.parent / "docs" / "language.md"

PURE = [node for node in NODES if is_pure(node)]
SOURCES = {"texture", "texcoord"}  # values that come from outside the graph


@pytest.fixture(scope="module")
def doc() -> str:
    assert DOC_PATH.is_file(), "docs/language.md is missing"
    return DOC_PATH.read_text(encoding="utf-8")


def _section(doc: str, name: str) -> str:
    """The text under the first heading that names `name` in backquotes (or is
    `name`), up to the next heading of the same or a higher level."""
    lines = doc.splitlines()
    for index, line in enumerate(lines):
        heading = re.match(r"(#+) ", line)
        title = line[len(heading.group(0)) :] if heading else ""
        if heading and (re.search(rf"`{re.escape(name)}`", title) or title == name):
            level = len(heading.group(1))
            body = []
            for following in lines[index + 1 :]:
                deeper = re.match(r"(#+) ", following)
                if deeper and len(deeper.group(1)) <= level:
                    break
                body.append(following)
            return "\n".join(body)
    raise AssertionError(f"docs/language.md has no heading naming `{name}`")


def _node_section(doc: str, name: str) -> str:
    """A node's own subsection, inside "The node library"."""
    return _section(_section(doc, "The node library"), name)


def _paragraphs(text: str) -> list[str]:
    """Paragraphs with their line breaks joined, so a sentence may wrap."""
    return [" ".join(p.split()) for p in re.split(r"\n\s*\n", text)]


# ---- the table itself ----


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_node_is_fully_described(node: NodeDef) -> None:
    assert node.doc.strip(), f"{node.name} has no doc string"
    assert node.edges.strip(), f"{node.name} has no edges text"


def test_aliases_name_callable_nodes() -> None:
    """What users bring from GLSL and HLSL: "did you mean" names a real node."""
    assert all(lookup(target) is not None for target in ALIASES.values())
    assert ALIASES["atan"] == "atan2" and ALIASES["roundEven"] == "round"


def test_node_names_are_unique() -> None:
    names = [node.name for node in NODES]
    assert len(names) == len(set(names))


@pytest.mark.parametrize("node", [n for n in NODES if n.callable], ids=lambda n: n.name)
def test_callable_without_evaluator_is_a_source_or_constructor(node: NodeDef) -> None:
    """A callable node the reference cannot compute must be a source of outside
    data or a vector constructor (which the evaluator assembles itself)."""
    if node.evaluate is not None:
        return
    constructor = node.arity_variadic and re.fullmatch(r"vec[234]", node.name) is not None
    assert node.name in SOURCES or constructor, (
        f"{node.name} is callable but has no evaluate: the folder and the reference "
        "evaluator cannot compute it"
    )


@pytest.mark.parametrize("node", PURE, ids=lambda n: n.name)
def test_pure_template_uses_every_port(node: NodeDef) -> None:
    """The GLSL template reads each argument ({0}, {1}, ...) and nothing more."""
    implementation = IMPLEMENTATIONS[node.name]
    template = implementation.template
    fields = {f for _, f, _, _ in string.Formatter().parse(template) if f is not None}
    assert fields == {str(i) for i in range(len(node.ports))}, template
    if template.startswith("matc_"):
        helper = implementation.helper
        assert helper is not None and template.startswith(helper.name + "(")
        assert len(helper.params) == len(node.ports)


# ---- docs/language.md agrees with the tables ----


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_edges_text_is_in_the_nodes_section(doc: str, node: NodeDef) -> None:
    assert node.edges in doc, f"the edges text of {node.name} is not verbatim in the reference"
    section = _node_section(doc, node.name)
    sentences = [p for p in _paragraphs(section) if "At the edges" in p]
    assert any(node.edges in p for p in sentences), (
        f"the section of `{node.name}` has no 'At the edges' sentence with {node.edges!r}"
    )


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_ports_are_in_the_nodes_section(doc: str, node: NodeDef) -> None:
    section = _node_section(doc, node.name)
    for port in node.ports:
        assert f"`{port.name}`" in section, f"port {port.name} of {node.name} is not documented"


def test_every_node_name_is_documented(doc: str) -> None:
    missing = [n.name for n in NODES if f"`{n.name}`" not in doc]
    assert not missing, f"nodes missing from docs/language.md: {missing}"


def test_every_diagnostic_code_is_in_the_table(doc: str) -> None:
    for code, (severity, summary) in CODES.items():
        row = re.search(rf"^\| {code} \| (\w+) \| (.*?) \|", doc, re.MULTILINE)
        assert row, f"{code} has no row in the diagnostics table"
        assert row.group(1) == severity.value, f"{code}: severity {row.group(1)}"
        assert row.group(2) == summary, f"{code}: summary differs from CODES"


def test_diagnostics_table_has_no_unknown_codes(doc: str) -> None:
    listed = set(re.findall(r"^\| ([EW]\d{3}) \|", doc, re.MULTILINE))
    assert listed == set(CODES), f"codes in the table but not in CODES: {listed - set(CODES)}"


def test_shading_models_and_fields_are_documented(doc: str) -> None:
    for model in SHADING_MODELS.values():
        section = _section(_section(doc, "The main node"), model.name)
        assert model.doc in " ".join(section.split()), f"the doc of {model.name} is missing"
        for fld in model.fields:
            row = re.search(rf"^\| `{fld.name}` \|.*\|$", section, re.MULTILINE)
            assert row, f"field {fld.name} of {model.name} has no row"
            _, width, accepts, default, meaning = (c.strip() for c in row.group(0).split("|")[1:-1])
            where = f"{model.name}.{fld.name}"
            assert width == type_name(fld.width), f"{where}: type"
            wide = type_name(fld.accepts)
            assert accepts == (wide if fld.accepts == 1 else f"up to {wide}"), f"{where}: accepts"
            numbers = tuple(float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", default))
            assert numbers == fld.default, f"{where}: default {default} != {fld.default}"
            assert meaning == fld.doc, f"{where}: doc differs from compiler/matc/ir/shading.py"


def test_blend_modes_are_documented(doc: str) -> None:
    section = _section(doc, "blend")
    for mode, (takes_cutoff, default) in BLEND_MODES.items():
        assert f"`{mode}`" in section, f"blend mode {mode} is not documented"
        if takes_cutoff:
            assert f"default {default:g}" in section, f"the default cutoff of {mode}"


# ---- the numbers at the edges ----

# Finite inputs at the edges of the float range: signed zeros, the smallest
# subnormal float32, tiny and huge magnitudes, ±1, negative bases.
EXTREME = (0.0, -0.0, 1e-45, -1e-45, 1e-30, -1e-30, 1e30, -1e30, 1.0, -1.0, 0.5, -2.5, 3.0)
# Inputs of moderate size: the 32-bit result must be finite without any caveat.
MODERATE = (0.0, -0.0, 1e-3, -1e-3, 0.5, -0.5, 1.0, -1.0, 2.5, -3.0, 1e3, -1e3)


def _grid(values: tuple[float, ...], arity: int) -> list[np.ndarray]:
    """Every combination of `values` over `arity` arguments, as (N, 1) arrays."""
    combos = np.array(list(itertools.product(values, repeat=arity)), dtype=np.float64)
    return [combos[:, i : i + 1] for i in range(arity)]


def _evaluate(node: NodeDef, *args: np.ndarray) -> np.ndarray:
    """The node of (N, 1) arguments, each promoted to its port's width as the
    evaluator does (cross's vec3s); the first component of the result."""
    assert node.evaluate is not None, f"{node.name} is not pure"
    operand = operand_width(node.ports, [a.shape[-1] for a in args])
    promoted = [
        promote_array(a, port_width(p, operand)) for p, a in zip(node.ports, args, strict=True)
    ]
    return node.evaluate(*promoted)[..., :1]


def _documents_overflow(node: NodeDef) -> bool:
    return "overflow" in node.edges.lower()


def test_only_arithmetic_documents_overflow() -> None:
    """The finite-ness claims below rest on which edges texts allow overflow."""
    assert {n.name for n in PURE if _documents_overflow(n)} == {
        "add",
        "subtract",
        "multiply",
        "divide",
        "power",
        "lerp",
        "dot",
        "length",
        "distance",
        "exp",
        "exp2",
        "normalize",  # never overflowing, as length
        "cross",
        "reflect",
        "refract",
        "rgbtohsv",  # none of its differences overflows
        "hsvtorgb",
        "noise2d",  # through amplitude and pivot
        "noise3d",
        "fractal2d",  # its sum is clamped; the product with amplitude is not
        "fractal3d",
    }


# The pure nodes with a fixed port: cross's vec3s, refract's float eta, the
# noises' points and their float jitter and octave controls.
FIXED_PORTS = {
    "cross": ("a", "b"),
    "refract": ("eta",),
    "noise2d": ("texcoord",),
    "noise3d": ("position",),
    "cellnoise2d": ("texcoord",),
    "cellnoise3d": ("position",),
    "worleynoise2d": ("texcoord", "jitter"),
    "worleynoise3d": ("position", "jitter"),
    "fractal2d": ("texcoord", "octaves", "lacunarity", "diminish"),
    "fractal3d": ("position", "octaves", "lacunarity", "diminish"),
}


@pytest.mark.parametrize("node", PURE, ids=lambda n: n.name)
def test_pure_node_ports_are_generic(node: NodeDef) -> None:
    fixed_ports = tuple(p.name for p in node.ports if p.kind is not PortKind.GENERIC)
    assert fixed_ports == FIXED_PORTS.get(node.name, ())
    assert all(p.kind in (PortKind.GENERIC, PortKind.FIXED) for p in node.ports)


@pytest.mark.parametrize("node", PURE, ids=lambda n: n.name)
def test_pure_node_has_an_arithmetic_shape(node: NodeDef) -> None:
    """A pure node is elementwise, a reduction, a vector node (normalize,
    reflect, refract, the Perlin and fractal noises), cross's vec3, cell
    noise's float or Worley's (F1, F2): the widths check infers, the promotion
    the evaluator and backends make and what narrow reads follow."""
    assert node.shape in (ELEMENTWISE, REDUCTION, VECTOR, fixed(1), fixed(2), fixed(3)), node.name


def test_shapes_give_widths_and_reads() -> None:
    generic, fixed_uv = Port("x"), Port("uv", PortKind.FIXED, 2)
    assert operand_width((generic, generic), (1, 3)) == 3
    assert operand_width((fixed_uv,), (2,)) == 1  # no generic argument: a float
    assert port_width(fixed_uv, 4) == 2 and port_width(generic, 4) == 4
    assert ELEMENTWISE.result(3) == 3 and REDUCTION.result(3) == 1 and fixed(4).result(1) == 4
    # Reading the first 2 components of the result reads those of an elementwise
    # node's generic argument, all of a reduction's, all of a fixed port's.
    assert ELEMENTWISE.reads(generic, 2, 4) == 2 and ELEMENTWISE.reads(generic, 4, 1) == 1
    assert REDUCTION.reads(generic, 1, 4) == 4
    assert ELEMENTWISE.reads(fixed_uv, 1, 2) == 2
    # A vector node is as wide as its operands and reads them whole.
    assert VECTOR.result(3) == 3 and VECTOR.reads(generic, 1, 3) == 3


@pytest.mark.parametrize("node", PURE, ids=lambda n: n.name)
def test_reference_is_finite_at_extreme_inputs(node: NodeDef) -> None:
    """No node makes a NaN from finite inputs; only a node whose edges text
    documents IEEE overflow may give ±inf."""
    args = _grid(EXTREME, len(node.ports))
    with np.errstate(all="raise"):  # the evaluator must silence what it expects
        result = _evaluate(node, *args)
    assert result.shape == args[0].shape
    nan = np.isnan(result)
    assert not nan.any(), f"{node.name} is NaN at {[a[nan][:3] for a in args]}"
    if not _documents_overflow(node):
        bad = ~np.isfinite(result)
        assert not bad.any(), f"{node.name} is not finite at {[a[bad][:3] for a in args]}"
    if node.name == "power":  # "Overflow gives +inf": never -inf
        assert not np.isneginf(result).any()


@pytest.mark.parametrize(
    "node", [n for n in PURE if not _documents_overflow(n)], ids=lambda n: n.name
)
def test_moderate_inputs_give_finite_float32(node: NodeDef) -> None:
    """A node that documents no overflow (divide, mod, sqrt, log, clamp, lerp,
    ...) gives a result that fits a 32-bit float for inputs of moderate size."""
    args = _grid(MODERATE, len(node.ports))
    result = _evaluate(node, *args)
    assert np.all(np.isfinite(result)), node.name
    assert np.all(np.abs(result) <= FLOAT32_MAX), node.name


def _by_name(name: str) -> NodeDef:
    return next(n for n in NODES if n.name == name)


def _call(name: str, *values: float) -> float:
    return float(_evaluate(_by_name(name), *(np.array([[v]]) for v in values))[0, 0])


# The node docs, as numbers: one ordinary input each.
ORDINARY_CASES = [
    ("add", (1.5, 2.0), 3.5),
    ("subtract", (1.5, 2.0), -0.5),
    ("multiply", (1.5, -2.0), -3.0),
    ("divide", (3.0, -2.0), -1.5),
    ("negate", (2.5,), -2.5),
    ("power", (2.0, 10.0), 1024.0),
    ("sqrt", (6.25,), 2.5),
    ("log", (np.e,), 1.0),
    ("min", (1.0, -2.0), -2.0),
    ("max", (1.0, -2.0), 1.0),
    ("sign", (-3.0,), -1.0),
    ("sign", (0.25,), 1.0),
    ("abs", (-2.5,), 2.5),
    ("abs", (1.5,), 1.5),
    ("fract", (1.25,), 0.25),
    ("dot", (1.5, -2.0), -3.0),  # floats: the product
    ("length", (-2.5,), 2.5),  # a float: its size
    ("fract", (-1.25,), 0.75),
    ("mod", (7.5, 2.0), 1.5),
    ("clamp", (-0.5, 0.0, 1.0), 0.0),
    ("clamp", (0.25, 0.0, 1.0), 0.25),
    ("lerp", (2.0, 4.0, 0.25), 2.5),
    ("floor", (-1.25,), -2.0),
    ("ceil", (1.25,), 2.0),
    ("trunc", (-1.75,), -1.0),
    ("round", (1.25,), 1.0),
    ("round", (-1.75,), -2.0),
    ("step", (0.5, 0.75), 1.0),
    ("step", (0.5, 0.25), 0.0),
    ("exp", (1.0,), np.e),
    ("exp2", (10.0,), 1024.0),
    ("log2", (8.0,), 3.0),
    ("sin", (np.pi / 6,), 0.5),
    ("cos", (np.pi / 3,), 0.5),
    ("tan", (np.pi / 4,), 1.0),
    ("asin", (0.5,), np.pi / 6),
    ("acos", (0.5,), np.pi / 3),
    ("atan2", (1.0, -1.0), 0.75 * np.pi),
    ("atan2", (-1.0, 0.0), -np.pi / 2),
    ("smoothstep", (0.0, 1.0, 0.5), 0.5),
    ("smoothstep", (0.0, 1.0, 0.25), 0.15625),
    ("smoothstep", (0.2, 0.8, 0.1), 0.0),
    ("smoothstep", (0.2, 0.8, 0.9), 1.0),
    ("smoothstep", (2.0, 4.0, 3.0), 0.5),
    ("distance", (1.0, 4.0), 3.0),
    ("distance", (-2.0, 3.0), 5.0),
    ("normalize", (-2.5,), -1.0),
    ("cross", (2.0, 3.0), 0.0),  # floats splat: parallel vectors
    ("reflect", (-2.0, 1.0), 2.0),
    ("refract", (-1.0, 1.0, 0.5), -1.0),
    ("ifgreater", (2.0, 1.0, 5.0, 7.0), 5.0),
    ("ifgreatereq", (1.0, 2.0, 5.0, 7.0), 7.0),
    ("ifequal", (3.0, 3.0, 5.0, 7.0), 5.0),
    ("select", (0.75, 5.0, 7.0), 5.0),
    ("rgbtohsv", (0.5,), 0.0),  # a float is grey: hue 0
    ("hsvtorgb", (0.5,), 0.25),  # (0.5, 0.5, 0.5): sector 3, p = 0.25
    # the noises at (1.3, 1.3) and (1.3, 1.3, 1.3) (MaterialX's values: test_noise's parity)
    ("noise2d", (1.3, 1.0, 0.0), -0.271758816),
    ("noise3d", (1.3, 2.0, 0.5), 0.11394943263612384),  # noise * 2 + 0.5
    ("cellnoise2d", (1.3,), 0.2414688915014267),
    ("cellnoise3d", (-2.5,), 0.17062883079051971),
    ("worleynoise2d", (1.3, 1.0), 0.46364424352285455),
    ("worleynoise3d", (1.3, 0.0), (3 * 0.2**2) ** 0.5),  # jitter 0: to the cell's centre
    ("fractal2d", (1.3, 1.0, 3.0, 2.0, 0.5), -0.3283509614608587),
    ("fractal3d", (0.7, 2.0, 1.0, 2.0, 0.5), 0.18388016493528417),  # one octave
]


def test_every_pure_node_has_an_ordinary_case() -> None:
    assert {name for name, _, _ in ORDINARY_CASES} == {n.name for n in PURE}


@pytest.mark.parametrize(("name", "args", "expected"), ORDINARY_CASES)
def test_ordinary_values(name: str, args: tuple[float, ...], expected: float) -> None:
    assert _call(name, *args) == pytest.approx(expected, rel=1e-12)


# The edges texts, as numbers: (node, arguments, the result the text promises).
EDGE_CASES = [
    ("divide", (1.0, 0.0), 0.0),
    ("divide", (-5.0, -0.0), 0.0),
    ("divide", (0.0, 0.0), 0.0),
    ("mod", (3.0, 0.0), 0.0),
    ("mod", (-3.0, -0.0), 0.0),
    ("mod", (-1.0, 3.0), 2.0),
    ("mod", (1.0, -3.0), -2.0),
    ("power", (-8.0, 1.0 / 3.0), 0.0),
    ("power", (-2.0, 0.0), 1.0),
    ("power", (0.0, 0.0), 1.0),
    ("power", (-0.0, 0.0), 1.0),
    ("power", (0.0, -1.0), 0.0),
    ("power", (0.0, 2.0), 0.0),
    ("power", (4.0, 0.5), 2.0),
    ("sqrt", (-4.0,), 0.0),
    ("sqrt", (-1e-45,), 0.0),
    ("log", (0.0,), float(np.log(FLOAT32_MIN_NORMAL))),
    ("log", (1e-45,), float(np.log(FLOAT32_MIN_NORMAL))),
    ("log", (-1e30,), float(np.log(FLOAT32_MIN_NORMAL))),
    ("clamp", (0.5, 1.0, 0.0), 0.0),
    ("clamp", (2.0, 0.0, 1.0), 1.0),
    ("lerp", (0.0, 1.0, 2.0), 2.0),
    ("lerp", (0.0, 1.0, -1.0), -1.0),
    ("sign", (0.0,), 0.0),
    ("sign", (-0.0,), 0.0),
    ("abs", (-0.0,), 0.0),
    ("length", (-0.0,), 0.0),
    ("length", (-3e38,), 3e38),
    ("round", (0.5,), 0.0),  # halfway cases to the even integer
    ("round", (1.5,), 2.0),
    ("round", (2.5,), 2.0),
    ("round", (-0.5,), 0.0),
    ("round", (-2.5,), -2.0),
    ("floor", (-0.5,), -1.0),
    ("ceil", (-0.5,), 0.0),
    ("trunc", (8388609.0,), 8388609.0),  # past 2^23: an integer already
    ("floor", (-np.inf,), -np.inf),
    ("step", (1.0, 1.0), 1.0),  # at the edge: past it
    ("step", (1.0, np.nextafter(1.0, 0.0)), 0.0),
    ("step", (np.nan, 1.0), 0.0),
    ("step", (0.0, np.nan), 0.0),
    ("exp", (89.0,), np.inf),  # past the float32 range
    ("exp", (-np.inf,), 0.0),
    ("exp2", (128.0,), np.inf),
    ("exp2", (127.0,), 2.0**127),
    ("exp2", (-np.inf,), 0.0),
    ("log2", (0.0,), -126.0),
    ("log2", (-1.0,), -126.0),
    ("log2", (1e-45,), -126.0),
    ("asin", (2.0,), np.pi / 2),  # clamped to [-1, 1]
    ("asin", (-1e30,), -np.pi / 2),
    ("acos", (2.0,), 0.0),
    ("acos", (-2.0,), np.pi),
    ("atan2", (0.0, 0.0), 0.0),  # GLSL leaves it undefined
    ("atan2", (-0.0, -0.0), 0.0),
    ("atan2", (0.0, -0.0), 0.0),  # IEEE says π
    ("atan2", (np.inf, np.inf), np.pi / 4),
    ("atan2", (1.0, -np.inf), np.pi),
    ("atan2", (-np.inf, 5.0), -np.pi / 2),
    ("tan", (float(np.float32(np.pi / 2)),), -22877332.42885646),  # no float is a pole
    ("smoothstep", (1.0, 0.0, 0.25), 0.84375),  # reversed edges: falling (GLSL: undefined)
    ("smoothstep", (1.0, 0.0, 2.0), 0.0),
    ("smoothstep", (0.5, 0.5, 0.7), 0.0),  # equal edges: the division's rule
    ("smoothstep", (0.5, 0.5, 0.2), 0.0),
    ("smoothstep", (-3e38, 3e38, 0.0), 0.5),  # edge1 - edge0 overflows float32
    ("smoothstep", (3e38, -3e38, 1e38), 7.0 / 27.0),
    ("smoothstep", (0.0, 1.0, np.inf), 1.0),
    ("smoothstep", (0.0, 1.0, -np.inf), 0.0),
    ("smoothstep", (0.0, np.inf, 5.0), 0.0),
    ("distance", (3e38, -3e38), np.inf),  # the difference is past the range
    ("distance", (-0.0, 0.0), 0.0),
    ("normalize", (0.0,), 0.0),
    ("normalize", (-np.inf,), -1.0),
    ("normalize", (1e-30,), 1.0),
    ("refract", (0.5, 1.0, 2.0), 0.0),  # k < 0: the zero vector
    ("refract", (0.5, 1.0, 0.0), -1.0),  # eta = 0: -n
    ("ifgreater", (np.nan, 0.0, 5.0, 7.0), 7.0),  # a comparison with NaN is false
    ("ifgreater", (1.0, 0.0, 5.0, np.inf), 5.0),  # the branch not picked never reaches it
    ("ifgreatereq", (1.0, 1.0, 5.0, 7.0), 5.0),
    ("ifgreatereq", (0.0, np.nan, 5.0, 7.0), 7.0),
    ("ifequal", (0.0, -0.0, 5.0, 7.0), 5.0),  # 0 equals -0
    ("ifequal", (np.nan, np.nan, 5.0, 7.0), 7.0),  # NaN equals nothing
    ("select", (0.5, 5.0, 7.0), 7.0),  # exactly one half: b
    ("select", (np.nan, 5.0, 7.0), 7.0),
    ("select", (1.0, 5.0, np.inf), 5.0),  # lerp(5, inf, 0) would be NaN
    ("rgbtohsv", (-3.0,), 0.0),  # v <= 0: no hue
    ("hsvtorgb", (np.inf,), np.inf),  # (inf, inf, inf): hue 0, p = inf * -inf
    ("hsvtorgb", (-2.0,), -2.0),  # s < 0.0001: the grey v
]


@pytest.mark.parametrize(("name", "args", "expected"), EDGE_CASES)
def test_edges_text_holds(name: str, args: tuple[float, ...], expected: float) -> None:
    assert _call(name, *args) == pytest.approx(expected, rel=1e-12, abs=0.0)


def test_log_of_zero_is_the_documented_number() -> None:
    """-87.33655 is log of the smallest normal float, as a 32-bit float."""
    assert "-87.33655" in _by_name("log").edges
    assert np.float32(_call("log", 0.0)) == np.float32(-87.33655)
    assert np.float32(_call("log", -1.0)) == np.float32(-87.33655)


def test_signed_zeros_where_the_text_is_exact() -> None:
    assert np.signbit(_call("negate", 0.0)), "Exact; -0 for 0"
    assert not np.signbit(_call("abs", -0.0)), "abs(-0) = 0"
    assert not np.signbit(_call("divide", -1.0, 0.0)), "divide by 0 gives 0 (+0)"


def test_power_overflows_to_plus_infinity() -> None:
    assert _call("power", 1e30, 1e30) == np.inf
    assert _call("power", 1e-30, -1e30) == np.inf


def test_multiply_of_zero_and_infinity_is_nan() -> None:
    """The one NaN that the edges texts document (it needs an infinite input)."""
    assert np.isnan(_call("multiply", 0.0, np.inf))


# ---- coverage: every node in every backend, and in the reference (MaterialX's test) ----


def _cli_targets() -> set[str]:
    """The targets `matc build --target` offers, from its own refusal message."""
    from matc.cli import main

    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr), pytest.raises(SystemExit):
        main(["build", "--target", "no-such-target", "x.mat"])
    choices = re.search(r"choose from (.*)\)", stderr.getvalue())
    assert choices is not None, stderr.getvalue()
    return set(re.findall(r"'([^']+)'", choices.group(1)))


def test_every_target_registers_its_implementations() -> None:
    """A new backend cannot be offered without a table the tests below check."""
    # mtlx is an interchange document, not a shader: a node MaterialX lacks is
    # E040 there (tests/test_materialx_export.py holds it to the MaterialX table).
    assert set(implementation_tables()) == _cli_targets() - {"mtlx"}


@pytest.mark.parametrize("target", sorted(implementation_tables()))
def test_every_node_has_an_implementation_in_every_backend(target: str) -> None:
    table = implementation_tables()[target]
    assert set(table) == set(BY_NAME), (
        f"{target}: missing {sorted(set(BY_NAME) - set(table))}, "
        f"unknown {sorted(set(table) - set(BY_NAME))}"
    )


@pytest.mark.parametrize("node", NODES, ids=lambda n: n.name)
def test_every_node_has_a_reference_implementation(node: NodeDef) -> None:
    """The float64 reference computes each node: its evaluate, or (for what
    comes from outside or is structure) the evaluator's and the reference's own
    rules for that kind."""
    structural = {ir.CONST, ir.SWIZZLE, *ir.VECTORS}
    outside = {ir.PARAM, ir.TEXTURE, ir.TEXCOORD}
    assert (node.evaluate is not None) != (node.name in structural | outside), node.name
