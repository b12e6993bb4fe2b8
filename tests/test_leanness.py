"""bench/leanness.py's target held in CI: its quick mode's rows (three example
materials x the five example scenes, SPIR-V through glslang and spirv-opt -O)
meet it, and its SPIR-V counts are right on shaders whose interface is known."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def _bench(name: str) -> ModuleType:
    if name in sys.modules:
        return sys.modules[name]
    sys.path.insert(0, str(ROOT / "bench"))
    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


VERTEX = """\
#version 450
layout(location = 0) in vec3 VertexPosition;
layout(location = 1) in vec2 VertexTexCoord;
layout(set = 0, binding = 0) uniform Vertex { mat4 MVP; vec3 Unused; };
layout(location = 0) out vec2 TexCoord;
void main() {
    TexCoord = VertexTexCoord;
    gl_Position = MVP * vec4(VertexPosition, 1.0);
}
"""
FRAGMENT = """\
#version 450
layout(location = 0) in vec2 TexCoord;
layout(set = 0, binding = 1) uniform Fragment { vec4 tint; float gain; };
layout(set = 0, binding = 2) uniform texture2D wood;
layout(set = 0, binding = 3) uniform sampler filter0;
layout(set = 0, binding = 4) uniform sampler2D pair[2];
layout(location = 0) out vec4 FragColor;
void main() {
    vec4 pick = texture(pair[1], TexCoord);
    FragColor = tint * gain * texture(sampler2D(wood, filter0), TexCoord) + pick;
}
"""
# MaterialX's GLSL: loose uniforms (glslang -R gathers them into one block), an out block
LOOSE_VERTEX = """\
#version 400
in vec3 i_position;
uniform mat4 u_worldMatrix;
out VertexData { vec3 normalWorld; vec2 texcoord_0; } vd;
void main() {
    vd.normalWorld = i_position;
    vd.texcoord_0 = i_position.xy;
    gl_Position = u_worldMatrix * vec4(i_position, 1.0);
}
"""
LOOSE_FRAGMENT = """\
#version 400
in VertexData { vec3 normalWorld; vec2 texcoord_0; } vd;
uniform mat4 u_worldMatrix;
uniform float u_gain;
uniform sampler2D u_envRadiance;
out vec4 out1;
void main() {
    out1 = texture(u_envRadiance, vd.texcoord_0) * u_gain + u_worldMatrix[0];
}
"""


def test_counts_of_a_known_interface() -> None:
    counts = _bench("spirv_counts")
    got = counts.Compiler().counts(VERTEX, FRAGMENT)
    # uniforms: MVP, Unused (declared, unread: still bound), tint, gain; built-ins do not count
    assert (got.uniforms, got.varyings, got.attributes) == (4, 1, 2)
    assert got.samplers == 3  # wood and pair's two; the sampler object is wood's filter
    assert got.instructions > 0


def test_counts_of_loose_uniforms_and_blocks() -> None:
    counts = _bench("spirv_counts")
    got = counts.Compiler().counts(LOOSE_VERTEX, LOOSE_FRAGMENT, relaxed=True)
    # the same uniform in both stages counts once; an out block counts its members
    assert (got.uniforms, got.varyings, got.attributes, got.samplers) == (2, 2, 1, 1)


def test_optimised_instructions_drop_dead_code() -> None:
    counts = _bench("spirv_counts")
    compiler = counts.Compiler()
    dead = FRAGMENT.replace("void main() {", "void main() {\n    float w = gain * gain + 2.0;")
    assert (
        compiler.counts(VERTEX, dead).instructions == compiler.counts(VERTEX, FRAGMENT).instructions
    )
    assert (
        compiler.stage(dead, "frag", False)[0].instructions
        != compiler.stage(FRAGMENT, "frag", False)[0].instructions
    )  # the count is of spirv-opt -O's module, not glslang's


def test_a_missing_rule_is_a_failure() -> None:
    """The check fails a row whose rule says a column shrinks and it did not."""
    leanness = _bench("leanness")
    counts = _bench("spirv_counts")
    same = counts.Counts(100, 8, 3, 4, 2)
    scene = leanness.example_scenes()[0]
    rule = leanness.RULES[0]
    row = leanness.Row("x.mat:X", scene, same, same, same, (rule,))
    assert row.problems() == [f"x.mat:X in {scene.name}: {rule.name}, yet uniforms 8 >= 8"]
    bigger = counts.Counts(101, 8, 3, 4, 2)
    row = leanness.Row("x.mat:X", scene, bigger, same, same, ())
    assert len(row.problems()) == 2  # against the unspecialised and the default build


def _quick_rows() -> list[Any]:
    leanness = _bench("leanness")
    counts = _bench("spirv_counts")
    paths = [leanness.EXAMPLES / name for name in leanness.QUICK]
    materials, rows = leanness.measure(
        paths, leanness.example_scenes(), leanness.QUICK_MATERIALS, None, counts.Compiler()
    )
    assert [m.label.split(":")[1] for m in materials] == list(leanness.QUICK_MATERIALS)
    assert len(rows) == 3 * 5
    return list(rows)


def test_the_quick_rows_are_leaner_than_the_unspecialised_build() -> None:
    leanness = _bench("leanness")
    rows = _quick_rows()
    assert [p for row in rows for p in row.against_unspecialised()] == []
    # every rule but alpha's is exercised (alpha needs a scene with output no_alpha)
    applied = {rule.name for row in rows for rule in row.rules}
    assert applied == {rule.name for rule in leanness.RULES[:4]}


def test_the_ten_variant_source_builds_ten_variants() -> None:
    """The timing's source: basic.mat's Stone in the five example scenes and five more."""
    from matc.driver import CompileOptions, compile_source

    leanness = _bench("leanness")
    source, names = leanness.variants_source()
    assert len(names) == 10
    compilation = compile_source(source, CompileOptions(target="vulkan", scenes=names))
    assert compilation.ok, compilation.diagnostics
    assert [b.stem for b in compilation.builds] == [f"Stone.{name}" for name in names]


def test_the_quick_rows_are_no_bigger_than_the_default_build() -> None:
    """A scene of at most the default's one directional light costs no more
    than the build without --scene, in any column."""
    rows = _quick_rows()
    assert [p for row in rows for p in row.against_default()] == []
