"""Random chains of `+ - *` and `lerp` over overflowing and cancelling values:
the strategy tests/test_numerics_gpu.py draws for the GL dialects and the
wgpu targets' tests (vulkan, wgsl, hlsl) draw too, and the float64 reference
as their oracle (`same_class`).

On lavapipe through wgpu (naga drops SPIR-V's NoContraction; WGSL has no
`precise`) rewrites the language forbids are documented and not held
(docs/language.md, "Exact arithmetic" and the wgsl and hlsl targets): `x - x`
is 0 where x is inf or NaN, and `x * 0` is 0 where x is inf.
`lavapipe_loses_a_nan` names those rules; the wgpu targets' properties relax
the comparison for the chains it matches (only the reference's NaN may be
lost) and count them. Their chains use params only: lavapipe folds literal
factors whatever the module says.

`check_material` holds a random material's final colour and mask to the
reference on a wgpu target, as tests/test_target_*.py hold the examples.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
from hypothesis import strategies as st

from matc import ir
from matc.driver import CompileOptions, analyse, compile_source, focus_on
from matc.passes import PassOptions, optimise
from matc.reference import Fragments, Scene, evaluate_nodes, fields, shade
from matc.syntax.source import Source

# Param values: the host's, so no driver can fold them (GLSL ES also gets no
# literal operand: Mesa's front end still folds two literal factors of one
# product chain, docs/language.md "Exact arithmetic").
PARAM_VALUES = (3e38, 1e30, 1.5636, 2.0, 0.5, 1.0, 0.0)
LITERALS = ("3e38", "1e30", "1.5636", "2", "0.5", "0")
OPS = ("+", "-", "*", "lerp")
FORMS = (  # what a driver likes to rewrite: chains by constants, x - x, x * 0
    "{a} {op} {b} {op} {c}",
    "{a} {op} ({b} {op} {c})",
    "({a} {op} {b}) - ({a} {op} {b})",
    "{a} * {b} * {c} - {a} * {b} * {c}",
)
U = np.linspace(0.0, 1.0, 16)  # texcoord().x per fragment; v is 0


def chain_fragments(u: np.ndarray = U) -> Fragments:
    return Fragments.make(len(u), texcoord=np.stack([u, np.zeros_like(u)], axis=-1))


@st.composite
def chains(draw: st.DrawFn, literals: bool) -> str:
    """A material whose binding `out` ends a chain of + - * and lerp over the
    texture coordinate, params and (in GLSL 4.00) literals, with operands used
    more than once so that terms cancel."""
    params = draw(st.lists(st.sampled_from(PARAM_VALUES), min_size=2, max_size=3))
    names = ["u", *(f"p{i}" for i in range(len(params)))]
    pool = [*names, *(LITERALS if literals else ())]
    lines = ["    shading unlit", *(f"    param p{i}: float = {v!r}" for i, v in enumerate(params))]
    lines.append("    u = texcoord().x")
    for index in range(draw(st.integers(2, 6))):
        operands = [draw(st.sampled_from(pool)) for _ in range(3)]
        op = draw(st.sampled_from(OPS))
        form = draw(st.sampled_from(FORMS)) if op != "lerp" else "lerp({a}, {b}, {c})"
        expression = form.format(*operands, a=operands[0], b=operands[1], c=operands[2], op=op)
        lines.append(f"    v{index} = {expression}")
        pool.append(f"v{index}")
    lines += [f"    out = {pool[-1]}", "    output { color = out }"]
    return "material Random {\n" + "\n".join(lines) + "\n}\n"


def same_class(gpu: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per value: both NaN, both the same infinity, or both finite."""
    nan = np.isnan(gpu) & np.isnan(ref)
    inf = np.isinf(gpu) & (gpu == ref)
    finite = np.isfinite(gpu) & np.isfinite(ref)
    return np.asarray(nan | inf | finite)


Raw = Callable[[str, bool], tuple[np.ndarray, np.ndarray]]  # (text, -O?) -> (GPU, reference)
LEVELS = {"-O": True, "-O0": False}


def check_chain(raw: Raw, text: str, target: str) -> None:
    """The binding `out` on the GPU is of the reference's class (NaN, the same
    infinity, finite) on every fragment, at -O and at -O0."""
    for level, optimised in LEVELS.items():
        gpu, ref = raw(text, optimised)
        wrong = ~same_class(gpu, ref)
        assert not wrong.any(), f"{level} {target}\n{text}GPU {gpu[wrong]}, reference {ref[wrong]}"


def check_chain_but_listed(raw: Raw, text: str, target: str) -> bool:
    """check_chain for a wgpu target: a chain that subtracts itself (the listed
    rules: x - x is 0, and so is a product by it) may differ only where the
    reference is NaN (the NaN of inf - inf or inf * 0, which lavapipe's 0 took
    away). Returns whether the chain was one of those."""
    listed = lavapipe_loses_a_nan(text)
    for level, optimised in LEVELS.items():
        gpu, ref = raw(text, optimised)
        wrong = ~same_class(gpu, ref)
        if listed:
            wrong &= ~np.isnan(ref)
        assert not wrong.any(), f"{level} {target}\n{text}GPU {gpu[wrong]}, reference {ref[wrong]}"
    return listed


# ---- the documented rule lavapipe breaks: x - x is 0 where x is inf or NaN ----

_LINE = re.compile(r"^    (v\d+) = (.*)$")
_NAME = re.compile(r"\bv\d+\b")
_TOKEN = r"([\w.+]+)"
_FORMS = {  # each form of `chains` by what it subtracts from itself
    "chain": re.compile(rf"^{_TOKEN} (\S) {_TOKEN} \2 {_TOKEN}$"),
    "nested": re.compile(rf"^{_TOKEN} (\S) \({_TOKEN} \2 {_TOKEN}\)$"),
    "self": re.compile(r"^\((.+)\) - \(\1\)$|^(\S+ \* \S+ \* \S+) - \2$"),
    "lerp": re.compile(rf"^lerp\({_TOKEN}, {_TOKEN}, {_TOKEN}\)$"),
}


def _value(text: str, expression: str) -> np.ndarray:
    """The reference's value of `expression` (after the chain's lines) per fragment."""
    lines = text.splitlines()
    end = next(i for i, line in enumerate(lines) if line.startswith("    out = "))
    probe = "\n".join([*lines[:end], f"    out = {expression}", *lines[end + 1 :]]) + "\n"
    analysis = analyse(Source("probe.mat", probe))
    typed = analysis.typed[0]
    assert typed is not None and not analysis.has_errors
    focused = focus_on(typed, "out")
    assert focused is not None
    lean = optimise(focused, PassOptions(optimise=False, narrow=False))
    return np.asarray(fields(lean, chain_fragments())["color"][:, 0])


def _self_subtractions(text: str) -> list[str]:
    """What the chain's lines subtract from themselves as a driver that merges
    equal expressions sees them (the bindings expanded)."""
    expanded: dict[str, str] = {}
    found: list[str] = []

    def same(a: str, b: str) -> bool:
        return _NAME.sub(lambda m: expanded[m.group(0)], a) == _NAME.sub(
            lambda m: expanded[m.group(0)], b
        )

    for line in text.splitlines():
        match = _LINE.match(line)
        if match is None:
            continue
        name, expression = match.groups()
        if chain := _FORMS["chain"].match(expression):
            a, op, b, _ = chain.groups()
            if op == "-" and same(a, b):
                found.append(a)
        elif nested := _FORMS["nested"].match(expression):
            _, op, b, c = nested.groups()
            if op == "-" and same(b, c):
                found.append(b)
        elif itself := _FORMS["self"].match(expression):
            x = itself.group(1) or itself.group(2)
            found.append(x)
        elif lerp := _FORMS["lerp"].match(expression):
            x, y, _ = lerp.groups()
            if same(x, y):  # matc_lerp's fallback x + t * (y - x)
                found.append(x)
        expanded[name] = "(" + _NAME.sub(lambda m: expanded[m.group(0)], expression) + ")"
    return found


def subtracts_itself(text: str) -> bool:
    """Whether the chain subtracts an expression from itself (in lerp(x, x, t),
    matc_lerp's fallback x + t * (y - x) does): lavapipe makes x - x a constant
    0, where x may be inf or NaN, and then folds a product by it to 0, where the
    other factor may be inf (docs/language.md, "Exact arithmetic" and the wgsl
    target: the rules the wgpu path does not hold). Only where the reference
    is NaN can the rewrite show (+ - * and lerp carry a NaN to `out`)."""
    return bool(_self_subtractions(text))


def lavapipe_loses_a_nan(text: str) -> bool:
    """Whether the listed rules can change the chain's `out`: it subtracts
    itself and the reference's `out` is NaN on some fragment."""
    if not subtracts_itself(text):
        return False
    out = next(line for line in text.splitlines() if line.startswith("    out = "))
    return bool(np.isnan(_value(text, out.removeprefix("    out = "))).any())


# ---- random materials: a target's final colour against the reference ----

MaterialRun = Callable[[Any, Fragments, Scene], tuple[np.ndarray, np.ndarray]]
MATERIAL_FRAGMENTS = 256


def check_material(text: str, run: MaterialRun, target: str, dialect: str = "glsl400") -> int:
    """Each build of `text` at -O and -O0, drawn by `run(build, fragments, scene)`
    (RGBA and which fragments were written) over random fragments and random
    4x4 textures: the kept masks agree away from the cutoff (test_reference's
    MASK_BAND), and the colour is finite and within the GLSL path's TOLERANCE
    of the float64 reference. The builds' shaders are `dialect`'s (vulkan's for
    the vulkan target). Returns how many fragments were compared."""
    from fragment_harness import report_error
    from test_reference import MASK_BAND, TOLERANCE, random_fragments

    compared = 0
    for level, optimised in LEVELS.items():
        compilation = compile_source(
            Source("m.mat", text),
            CompileOptions(optimise=optimised, check_files=False, target=dialect),
        )
        assert compilation.ok, compilation.diagnostics
        for build in compilation.builds:
            rng = np.random.default_rng(len(text))
            paths = {p.path for p in build.shaders.interface.samplers}
            scene = Scene(textures={p: rng.random((4, 4, 4)) for p in sorted(paths)})
            fragments = random_fragments(rng, MATERIAL_FRAGMENTS)
            gpu, written = run(build, fragments, scene)
            ref, kept = shade(build.material, fragments, scene)
            assert np.isfinite(gpu).all(), f"{level} {target}\n{text}"
            settled = np.ones(fragments.count, dtype=bool)
            if build.material.ir.blend == "masked":
                alpha = fields(build.material, fragments, scene)["alpha"][:, 0]
                cutoff = float(np.float32(build.material.ir.cutoff or 0.0))
                settled = ~(np.abs(alpha - cutoff) < MASK_BAND)
            defined = _defined_fragments(build.material, fragments, scene)
            disagree = np.flatnonzero((written != kept) & settled)
            assert len(disagree) == 0, f"{level} {target}: masks differ at {disagree[:10]}\n{text}"
            report = report_error(gpu, ref, written & kept & defined)
            worst = report["worst_fragment"]
            assert report["max_all"] <= TOLERANCE, (
                f"{level} {target}: error {report['max_all']:.3g} at fragment {worst}: "
                f"GPU {gpu[worst]}, reference {ref[worst]}\n{text}"
            )
            compared += int((written & kept & defined).sum())
    return compared


# Where docs/language.md leaves a GPU's value open, per node: the fragments
# where a node the build computes (not folded: a folded one is float64's on
# both sides) gets such arguments are not compared. sin, cos, tan: a finite
# |x| > 2^16, any value in [-1, 1] (tan: any; a 32-bit argument reduction loses
# the phase: llvmpipe's sin(1e30) is 0, float64's 0.0093). refract: a term past
# about 1e19 overflows 32 bits (the GPU gives ±inf or NaN, the reference
# float64). texture: a finite |uv| > 2^16 keeps under 7 bits of the repeat's
# fraction, so the texel read is the GPU's rounding of the coordinate.
LOOSE_LIMITS = {"sin": 65536.0, "cos": 65536.0, "tan": 65536.0, "texture": 65536.0}
REFRACT_LIMIT = 1e19


def _largest(value: np.ndarray) -> np.ndarray:
    return np.nan_to_num(np.abs(value), nan=0.0, posinf=0.0).max(axis=1)


def _defined_fragments(
    material: ir.TypedMaterial, fragments: Fragments, scene: Scene
) -> np.ndarray:
    """The fragments where every node the build computes is within what the
    docs hold a GPU to."""
    defined = np.ones(fragments.count, dtype=bool)
    loose = [n for n in material.ir.nodes if n.op in LOOSE_LIMITS or n.op == "refract"]
    if not loose:
        return defined
    values = evaluate_nodes(material, fragments, scene)
    for node in loose:
        if node.op == "refract":
            i, n, eta = (_largest(values[a]) for a in node.args)
            beyond = (i * n > REFRACT_LIMIT) | (eta * i * n > REFRACT_LIMIT)
            beyond |= eta > REFRACT_LIMIT
        else:
            beyond = _largest(values[node.args[0]]) > LOOSE_LIMITS[node.op]
        defined &= ~beyond
    return defined


# Constant normals, the main node's edges on each target (the random-materials
# property found the first and third): a constant operand passed to matc_runtime
# kept its unpromoted text (mixed widths: naga refused the WGSL, glslang the
# HLSL), and a normal past the float32 range unpacks to NaN, which max dropped
# from n_dot_l, so it was lit where the reference's colour is 0; a NaN
# component takes matc_normalize_or's fallback (max dropped that NaN too).
CONSTANT_NORMALS = {
    "mixed widths": "material A { output { alpha = 0 normal = #000 + #0000 } }",
    "mixed widths, a vec2 promoted": "material A { output { normal = vec2(0.9, 0.1) + #000 } }",
    "past the float32 range": "material A { output { normal = 3.4028235e38 } }",
    "past the range, negative": "material A { output { normal = -3.4028235e38 } }",
    "one huge component, specular": (
        "material A { output { normal = vec3(3.4028235e38, 0.5, 1) specular = 1 } }"
    ),
    "a NaN component": "material A { output { normal = vec3(3.4e38 * 10 - 3.4e38 * 10, 1, 1) } }",
    "zero": "material A { output { normal = vec3(0, 0, 0) } }",
    "unpacks to zero": "material A { output { normal = vec3(0.5, 0.5, 0.5) specular = 1 } }",
    "negative": "material A { output { normal = vec3(-1, -2, -3) specular = 0.5 } }",
    "a float": "material A { output { normal = 0.75 } }",
    "a vec4": "material A { output { normal = vec4(0.2, 0.8, 1, 0.5) } }",
}
_INPUTS = (ir.PARAM, ir.TEXTURE, ir.TEXCOORD)


def constant_normal(text: str) -> bool:
    """Whether some material's normal field reads no param, texture or texcoord."""
    for build in compile_source(Source("m.mat", text)).builds:
        outputs = dict(build.material.ir.outputs)
        if "normal" in outputs and not _reads_an_input(build.material.ir, outputs["normal"]):
            return True
    return False


def _reads_an_input(material: ir.Material, root: int) -> bool:
    stack, seen = [root], set()
    while stack:
        index = stack.pop()
        if index in seen:
            continue
        seen.add(index)
        if material.nodes[index].op in _INPUTS:
            return True
        stack.extend(material.nodes[index].args)
    return False
