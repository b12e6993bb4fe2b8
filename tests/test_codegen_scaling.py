"""Work in the GLSL writer that grows with the material, counted (not timed):
what it reads per node must not be rebuilt per node."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from matc.backends.shader_interface import Interface
from matc.driver import compile_source
from matc.syntax.source import Source

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
PARAMS = 40


def _material() -> str:
    """PARAMS params and texture reads (at scaled coordinates: no two alike), each
    read by its own node."""
    lines = ["material Many {", "    shading unlit"]
    lines += [f"    param p{i}: float = {i}" for i in range(PARAMS)]
    lines.append('    v0 = texture("textures/wood.png").rgb')
    for i in range(PARAMS):
        texture = f'texture("textures/checker.png", uv: texcoord() * {i + 2}).rgb'
        lines.append(f"    v{i + 1} = v{i} * p{i} + {texture}")
    lines += ["    output {", f"        color = v{PARAMS}", "    }", "}"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("table", ["param_names", "sampler_names"])
def test_the_writer_reads_the_interface_names_once(
    table: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Interface.param_names and sampler_names build a dict at each read; read
    # per node, they made codegen quadratic in the params (600 params at 10,000
    # nodes: a third of codegen).
    reads: Counter[str] = Counter()
    built = getattr(Interface, table)

    def counted(interface: Interface) -> dict[str, str]:
        reads[table] += 1
        return built.fget(interface)  # type: ignore[no-any-return]

    monkeypatch.setattr(Interface, table, property(counted))
    compilation = compile_source(Source(str(EXAMPLES / "many.mat"), _material()))
    assert compilation.ok, compilation.diagnostics
    assert f"p{PARAMS - 1}" in compilation.builds[0].shaders.fragment
    assert 1 <= reads[table] <= 2
