"""The procedural noises (noise2d/3d, cellnoise2d/3d, worleynoise2d/3d,
fractal2d/3d): the float64 reference (matc.ir.noise) against known values of
MaterialX's lookup3 hash, GLSL on the GPU (Mesa llvmpipe) against the
reference at ordinary and edge inputs, the GPU's integer hash against numpy's
bit for bit, and matc's shaders beside MaterialX's own generated GLSL of the
same node. The wgpu targets (WGSL, HLSL) are tests/test_noise_wgpu.py's."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from fragment_harness import run_fragments
from test_node_edges_gpu import focus_shaders

from matc.backends.glsl import noise as glsl_noise
from matc.backends.glsl.helpers import signature
from matc.backends.helpers import HelperUses
from matc.driver import analyse, preview_shaders
from matc.ir import noise
from matc.ir.nodes import BY_NAME
from matc.reference import Fragments, Scene
from matc.syntax.source import Source

# Every noise node with a 2D point and its 3D twin.
NOISES = ("noise", "cellnoise", "worleynoise", "fractal")
# Worst GPU-vs-reference error allowed, per node (float32 arithmetic against
# float64; fractal sums up to 16 octaves, Worley takes square roots). Cell
# noise is the hash's top 24 bits over 2^32 on both sides: exact.
TOLERANCE = {"noise": 2e-5, "cellnoise": 0.0, "worleynoise": 2e-5, "fractal": 1e-4}


def lookup3_final(a: int, b: int, c: int) -> int:
    """Bob Jenkins' final() in plain Python integers: an independent spelling."""
    m = 0xFFFFFFFF

    def rot(x: int, k: int) -> int:
        return ((x << k) | (x >> (32 - k))) & m

    c ^= b
    c = (c - rot(b, 14)) & m
    a ^= c
    a = (a - rot(c, 11)) & m
    b ^= a
    b = (b - rot(a, 25)) & m
    c ^= b
    c = (c - rot(b, 16)) & m
    a ^= c
    a = (a - rot(c, 4)) & m
    b ^= a
    b = (b - rot(a, 14)) & m
    c ^= b
    c = (c - rot(b, 24)) & m
    return c


def python_hash(*cells: int) -> int:
    seed = (0xDEADBEEF + (len(cells) << 2) + 13) & 0xFFFFFFFF
    words = [(seed + (c & 0xFFFFFFFF)) & 0xFFFFFFFF for c in cells] + [seed] * (3 - len(cells))
    return lookup3_final(*words)


def test_hash_matches_an_independent_lookup3() -> None:
    rng = np.random.default_rng(13)
    cells = rng.integers(-(2**31), 2**31, size=(500, 3))
    got2 = noise.hash_int(cells[:, 0], cells[:, 1])
    got3 = noise.hash_int(cells[:, 0], cells[:, 1], cells[:, 2])
    for row, h2, h3 in zip(cells.tolist(), got2.tolist(), got3.tolist(), strict=True):
        assert h2 == python_hash(row[0], row[1])
        assert h3 == python_hash(*row)


def test_lattice_rule_at_the_edges() -> None:
    p = np.array([math.nan, math.inf, -math.inf, 1e30, -1e30, 8388609.0, -2.5, 0.75])
    cells, fractions = noise.lattice(p)
    assert cells.tolist() == [0, 2**23, -(2**23), 2**23, -(2**23), 2**23, -3, 0]
    assert fractions.tolist() == [0.0] * 6 + [0.5, 0.75]


def test_perlin_is_zero_on_the_lattice_and_bounded() -> None:
    rng = np.random.default_rng(1)
    lattice_points = rng.integers(-1000, 1000, size=(200, 3)).astype(np.float64)
    for dims in (2, 3):
        p = lattice_points[:, :dims]
        assert np.all(noise.perlin(p, 1) == 0.0) and np.all(noise.perlin(p, 3) == 0.0)
        anywhere = rng.uniform(-50, 50, size=(4000, dims))
        assert np.abs(noise.perlin(anywhere, 3)).max() < 1.2
    assert 0.3 < np.abs(noise.perlin(rng.uniform(-9, 9, (4000, 2)), 1)).max() < 1.2


def test_octaves_are_floored_and_clamped() -> None:
    counts = np.array([math.nan, -3.0, 0.0, 1.0, 1.9, 2.0, 3.7, 16.0, 17.0, math.inf])
    assert noise.octaves(counts).tolist() == [1, 1, 1, 1, 1, 2, 3, 16, 16, 16]


def test_worley_of_a_grid_is_the_distance_to_the_centres() -> None:
    """jitter 0 puts every feature point at its cell's centre."""
    p = np.array([[0.5, 0.5], [0.25, 0.5], [3.0, -2.0]])
    got = noise.worley(p, np.zeros((3, 1)))
    want = np.array([[0.0, 1.0], [0.25, 0.75], [math.sqrt(0.5), math.sqrt(0.5)]])
    assert np.allclose(got, want)


def test_worley_without_a_finite_jitter_is_1000() -> None:
    p = np.array([[0.3, 0.6], [0.3, 0.6]])
    got = noise.worley(p, np.array([[math.nan], [math.inf]]))
    assert np.all(got == 1000.0)


# ---- the GPU's integer hash against numpy's, bit for bit ----

HASH_SIDE = 64
# (origin, stride): cells from 0 up, around ±2^23 (the clamp) and near ±2^31
HASH_GRIDS = [((0, 0, 0), 1), ((-(2**23), -5, 77), 65537), ((-(2**31) + 1, 2**30, -99), 2**20)]


def _hash_shader() -> str:
    uses = HelperUses()
    for helper in (glsl_noise.HASH2, glsl_noise.HASH3, glsl_noise.CELL3):
        uses.use(helper, 1)
    helpers = [
        line
        for helper, width in uses.ordered()
        for line in (signature(helper, width), f"    {helper.body(width)}", "}")
    ]
    return "\n".join(
        [
            "#version 400",
            "uniform ivec3 Origin;",
            "uniform int Stride;",
            "out uvec4 Bits;",
            *helpers,
            "void main() {",
            "    ivec2 pixel = ivec2(gl_FragCoord.xy);",
            "    ivec3 cell = Origin + ivec3(pixel, pixel.x - pixel.y) * Stride;",
            "    vec3 cells = matc_cell3(cell);",
            "    Bits = uvec4(matc_hash2(cell.xy), matc_hash3(cell), floatBitsToUint(cells.x),",
            "                 floatBitsToUint(cells.z));",
            "}",
        ]
    )


QUAD_VERTEX = (
    "#version 400\nin vec2 position;\nvoid main() { gl_Position = vec4(position, 0.0, 1.0); }"
)


def _gpu_hashes(gl: Any, origin: tuple[int, int, int], stride: int) -> np.ndarray:
    program = gl.program(vertex_shader=QUAD_VERTEX, fragment_shader=_hash_shader())
    program["Origin"].value = origin
    program["Stride"].value = stride
    quad = gl.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4").tobytes())
    vertices = gl.vertex_array(program, [(quad, "2f", "position")])
    target = gl.framebuffer(color_attachments=[gl.texture((HASH_SIDE,) * 2, 4, dtype="u4")])
    try:
        target.use()
        vertices.render(mode=gl.TRIANGLE_STRIP)
        data = target.read(components=4, dtype="u4")
        return np.frombuffer(data, dtype=np.uint32).reshape(HASH_SIDE, HASH_SIDE, 4)
    finally:
        for thing in (vertices, target, quad, program):
            thing.release()


@pytest.mark.parametrize("grid", HASH_GRIDS, ids=lambda g: str(g[0]))
def test_gpu_hash_is_numpys_bit_for_bit(grid: tuple[tuple[int, int, int], int], gl: Any) -> None:
    """lookup3 of 2 and 3 ints (mx_hash_int) and of 3 through its mix
    (mx_cell_noise_vec3's), on 4096 cells each: every bit as numpy's."""
    origin, stride = grid
    gpu = _gpu_hashes(gl, origin, stride)
    y, x = np.mgrid[0:HASH_SIDE, 0:HASH_SIDE].astype(np.int64)
    cell = [origin[0] + x * stride, origin[1] + y * stride, origin[2] + (x - y) * stride]
    assert np.array_equal(gpu[..., 0], noise.hash_int(cell[0], cell[1]))
    assert np.array_equal(gpu[..., 1], noise.hash_int(*cell))
    cells = noise.cell_vec3(np.stack(cell, axis=-1))
    assert np.array_equal(gpu[..., 2].view(np.float32), cells[0].astype(np.float32))
    assert np.array_equal(gpu[..., 3].view(np.float32), cells[2].astype(np.float32))


# ---- GLSL on the GPU against the reference ----


def _points(count: int, seed: int) -> np.ndarray:
    """Ordinary points over many cells, and the edge coordinates."""
    rng = np.random.default_rng(seed)
    ordinary = rng.uniform(-40.0, 40.0, size=(count, 2))
    edges = [math.nan, math.inf, -math.inf, 1e30, -3e38, 8388607.5, 8388608.0, -0.0]
    pairs = [(e, 0.3) for e in edges] + [(0.7, e) for e in edges]
    return np.concatenate([ordinary, np.array(pairs)]).astype(np.float32).astype(np.float64)


def _call(family: str, dims: int, width: int) -> str:
    point = "texcoord()" if dims == 2 else "vec3(texcoord(), z)"
    amplitude = "1.0" if width == 1 else f"vec{width}(1.0)"
    if family == "noise":
        return f"noise{dims}d({point}, {amplitude}, 0.0)"
    if family == "fractal":
        return f"fractal{dims}d({point}, {amplitude}, 5.0, 2.0, 0.5)"
    return f"{family}{dims}d({point})"


def _material(call: str) -> str:
    return (
        f"material M {{\n    param z: float = 0.0\n    v = {call}\n    output {{ color = 1 }}\n}}\n"
    )


def reference(family: str, dims: int, width: int, uv: np.ndarray, z: float) -> np.ndarray:
    """The node's reference value at the points (the call `_call` writes)."""
    p = uv if dims == 2 else np.concatenate([uv, np.full((len(uv), 1), z)], axis=-1)
    node = BY_NAME[f"{family}{dims}d"]
    ones, zeros = np.ones((1, width)), np.zeros((1, width))
    assert node.evaluate is not None
    if family == "noise":
        return node.evaluate(p, ones, zeros)
    if family == "fractal":
        scalars = [np.array([[v]]) for v in (5.0, 2.0, 0.5)]
        return node.evaluate(p, ones, *scalars)
    return node.evaluate(p) if family == "cellnoise" else node.evaluate(p, np.ones((1, 1)))


CASES = [
    (family, dims, width)
    for family in NOISES
    for dims in (2, 3)
    for width in ((1, 2, 3, 4) if family in ("noise", "fractal") else (1,))
]


def _case_id(case: tuple[str, int, int]) -> str:
    return f"{case[0]}{case[1]}d-{case[2]}"


def _width(family: str, width: int) -> int:
    return 2 if family == "worleynoise" else width


def _shaders(text: str, target: str) -> Any:
    """The raw preview shaders of binding `v` for a GLSL dialect."""
    analysis = analyse(Source("m.mat", text))
    typed = analysis.typed[0]
    assert typed is not None
    return preview_shaders(typed, "v", analysis.source, target=target)


@pytest.mark.parametrize("target", ["glsl400", "glsl300es"])
@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_glsl_draws_the_reference(case: tuple[str, int, int], target: str, gl: Any) -> None:
    """GLSL 4.00 and ES 3.00 (whose default int precision, mediump, the hash
    must not take: its integers are declared highp)."""
    family, dims, width = case
    shaders = _shaders(_material(_call(family, dims, width)), target)
    uv = _points(600, dims * 10 + width)
    z = 0.37
    gpu, written = run_fragments(
        gl, shaders, Fragments.make(len(uv), texcoord=uv), Scene(params={"z": (z,)})
    )
    assert written.all()
    n = _width(family, width)
    want = reference(family, dims, width, uv, z)[..., :n]
    got = gpu[:, :n].astype(np.float64)
    error = np.abs(got - want)
    assert error.max() <= TOLERANCE[family], (error.max(), uv[np.argmax(error.max(axis=-1))])


# ---- beside MaterialX's own GLSL of the same node ----

MX_TYPES = {1: "float", 2: "vector2", 3: "vector3", 4: "vector4"}
PARITY_SIDE = 64


def _mx_document(family: str, dims: int, width: int) -> str:
    """A nodegraph: the node of texcoord * 7 - 3 (2D) or (that, 0.37) (3D)."""
    out = MX_TYPES[_width(family, width)]
    point = "texcoord" if dims == 2 else "position"
    nodes = (
        '<texcoord name="uv" type="vector2" />'
        '<multiply name="s" type="vector2"><input name="in1" type="vector2" nodename="uv" />'
        '<input name="in2" type="float" value="7" /></multiply>'
        '<subtract name="p2" type="vector2"><input name="in1" type="vector2" nodename="s" />'
        '<input name="in2" type="float" value="3" /></subtract>'
    )
    if dims == 3:
        nodes += (
            '<combine3 name="p3" type="vector3"><input name="in1" type="float" nodename="px" />'
            '<input name="in2" type="float" nodename="py" /><input name="in3" type="float" '
            'value="0.37" /></combine3>'
            '<extract name="px" type="float"><input name="in" type="vector2" nodename="p2" />'
            '<input name="index" type="integer" value="0" /></extract>'
            '<extract name="py" type="float"><input name="in" type="vector2" nodename="p2" />'
            '<input name="index" type="integer" value="1" /></extract>'
        )
    extra = ""
    if family == "fractal":
        extra = '<input name="octaves" type="integer" value="5" />'
    if family in ("noise", "fractal") and width > 1:
        extra += f'<input name="amplitude" type="{out}" value="{", ".join(["1"] * width)}" />'
    nodes += (
        f'<{family}{dims}d name="n" type="{out}"><input name="{point}" type="vector{dims}" '
        f'nodename="p{dims}" />{extra}</{family}{dims}d>'
    )
    return (
        '<?xml version="1.0"?>\n<materialx version="1.39"><nodegraph name="NG">'
        f'{nodes}<output name="out" type="{out}" nodename="n" /></nodegraph></materialx>'
    )


def _ours(family: str, dims: int, width: int) -> str:
    point = "texcoord() * 7.0 - 3.0"
    if dims == 3:
        point = f"vec3({point}, 0.37)"
    amplitude = "1.0" if width == 1 else f"vec{width}(1.0)"
    call = {
        "noise": f"noise{dims}d({point}, {amplitude}, 0.0)",
        "fractal": f"fractal{dims}d({point}, {amplitude}, 5.0)",
    }.get(family, f"{family}{dims}d({point})")
    return f"material M {{\n    v = {call}\n    output {{ color = 1 }}\n}}\n"


def parity(gl: Any, case: tuple[str, int, int]) -> float:
    """The largest difference between MaterialX's GLSL of the node and matc's,
    both drawn on the same quad (raw float32 values)."""
    from gpu import render
    from materialx_render import draw, generated_glsl

    family, dims, width = case
    n = _width(family, width)
    size = (PARITY_SIDE, PARITY_SIDE)
    theirs = draw(gl, *generated_glsl(_mx_document(family, dims, width), "NG", "out"), size)
    ours = render(gl, focus_shaders(_ours(family, dims, width)), size=size)
    assert np.ptp(theirs[..., :n]) > 0.1, "the node varies across the quad"
    return float(np.abs(ours[..., :n] - theirs[..., :n]).max())


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_parity_with_materialx_glsl(case: tuple[str, int, int], gl: Any) -> None:
    """The same noise as MaterialX's: its GLSL and matc's within float32 rounding."""
    assert parity(gl, case) <= TOLERANCE[case[0]]


# (octaves, lacunarity, diminish) at the edges of fractal's controls
FRACTAL_EDGES = [
    (math.nan, 2.0, 0.5),
    (0.0, 2.0, 0.5),
    (-5.0, 2.0, 0.5),
    (100.0, 2.0, 0.5),
    (math.inf, 2.0, 0.5),
    (3.9, -2.0, 0.5),
    (16.0, math.inf, 0.5),
    (16.0, math.nan, 0.5),
    (16.0, 1e30, 0.5),
    (16.0, 2.0, 1e30),
    (16.0, 2.0, math.inf),
    (16.0, 2.0, -math.inf),
    (16.0, 2.0, math.nan),
    (16.0, 2.0, -1e20),
]
FRACTAL_MATERIAL = (
    "material M {\n    param o: float = 3\n    param l: float = 2\n    param d: float = 0.5\n"
    "    v = fractal2d(texcoord(), vec4(1.0), o, l, d)\n    output { color = 1 }\n}\n"
)


@pytest.mark.parametrize("controls", FRACTAL_EDGES, ids=str)
def test_fractal_controls_at_the_edges(controls: tuple[float, float, float], gl: Any) -> None:
    """Every octave count, lacunarity and diminish gives a finite sum, the same on
    the GPU as in the reference, relative to the sums' size (which reaches the
    clamp, 1e38: float32 noise times 1e38 differs from float64's by ~1e31)."""
    octaves, lacunarity, diminish = controls
    uv = _points(100, 7)[:100]
    scene = Scene(params={"o": (octaves,), "l": (lacunarity,), "d": (diminish,)})
    fragments = Fragments.make(len(uv), texcoord=uv)
    gpu, _ = run_fragments(gl, focus_shaders(FRACTAL_MATERIAL), fragments, scene)
    node = BY_NAME["fractal2d"]
    assert node.evaluate is not None
    want = node.evaluate(uv, np.ones((1, 4)), *(np.array([[v]]) for v in controls))
    assert np.isfinite(want).all() and np.isfinite(gpu).all()
    size = max(1.0, float(np.abs(want).max()))
    assert np.abs(gpu.astype(np.float64) - want).max() / size <= TOLERANCE["fractal"]


# ---- matc import of MaterialX's noise nodes ----

IMPORTED = """<?xml version="1.0"?>
<materialx version="1.39">
  <nodegraph name="NG">
    <texcoord name="uv" type="vector2" />
    <noise2d name="fa" type="color3"><input name="amplitude" type="float" value="2" /></noise2d>
    <noise3d name="n" type="vector3"><input name="position" type="vector3" value="1, 2, 3" />
      <input name="amplitude" type="vector3" value="0.5, 0.5, 0.5" /></noise3d>
    <fractal2d name="f" type="float"><input name="octaves" type="integer" value="5" />
      <input name="texcoord" type="vector2" nodename="uv" /></fractal2d>
    <worleynoise2d name="w" type="float"><input name="jitter" type="float" value="0.7" />
      <input name="texcoord" type="vector2" nodename="uv" /></worleynoise2d>
    <worleynoise2d name="w3" type="vector3" />
    <worleynoise3d name="s" type="float"><input name="style" type="integer" value="1" />
      <input name="position" type="vector3" value="1, 2, 3" /></worleynoise3d>
    <output name="o1" type="color3" nodename="fa" />
    <output name="o2" type="vector3" nodename="n" />
    <output name="o3" type="float" nodename="f" />
    <output name="o4" type="float" nodename="w" />
    <output name="o5" type="vector3" nodename="w3" />
    <output name="o6" type="float" nodename="s" />
  </nodegraph>
</materialx>
"""


def test_import_writes_the_noise_nodes() -> None:
    """A float amplitude of a colour (MaterialX's FA form) is splatted, so the
    node gives three channels; Worley's float is F1; octaves an integer;
    Worley's vector3 (F3) and style 1 (solid) are reported, not guessed."""
    from matc.interop.materialx_import import import_materialx

    imported = import_materialx(IMPORTED, "noise.mtlx")
    text = imported.text
    assert "fa = noise2d(amplitude: vec3(2), pivot: 0)" in text
    assert "n = noise3d(vec3(1, 2, 3), vec3(0.5, 0.5, 0.5), 0)" in text
    assert "f = fractal2d(uv, 1, 5, 2, 0.5)" in text
    assert "w = worleynoise2d(uv, 0.7).r" in text
    codes = sorted(d.code for d in imported.diagnostics)
    messages = " ".join(d.message for d in imported.diagnostics)
    assert codes == ["E042", "E044"], messages
    assert "vector3 is not imported" in messages and "'style'" in messages


@pytest.mark.parametrize(
    ("call", "what"),
    [
        ("noise2d(texcoord(), 1, vec3(0.5))", "noise2d of a vector pivot"),
        ("fractal2d(texcoord(), 1, o)", "fractal2d's octaves other than a literal number"),
    ],
)
def test_export_refuses_what_materialx_cannot_take(call: str, what: str) -> None:
    """MaterialX's pivot is a float at every type, its octaves an integer."""
    from matc import __version__
    from matc.interop.materialx_export import export_material

    text = f"material M {{\n    param o: float = 3\n    output {{ color = {call} }}\n}}\n"
    analysis = analyse(Source("m.mat", text))
    typed = analysis.typed[0]
    assert typed is not None
    exported = export_material(typed, ".", __version__)
    assert exported.text is None
    assert [(d.code, d.message) for d in exported.diagnostics] == [
        ("E040", f"{what} has no MaterialX counterpart")
    ]
