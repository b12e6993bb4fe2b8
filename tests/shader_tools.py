"""The real tools every generated shader must satisfy: glslangValidator (the
Khronos reference compiler) and Mesa, which compiles and links the pair."""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path
from typing import Any


def glslang_errors(tool: str, fragment: str, vertex: str) -> str:
    """'' when glslangValidator accepts both stages (linked as one program)."""
    with tempfile.TemporaryDirectory() as folder:
        frag, vert = Path(folder, "m.frag"), Path(folder, "m.vert")
        frag.write_text(fragment)
        vert.write_text(vertex)
        done = subprocess.run([tool, "-l", str(vert), str(frag)], capture_output=True, text=True)
        return "" if done.returncode == 0 else done.stdout + done.stderr


def link(ctx: Any, vertex: str, fragment: str) -> set[str]:
    """Compile and link in the driver; the names of the active uniforms and attributes."""
    program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
    try:
        return set(program._members)
    finally:
        program.release()


def declared(vertex: str, fragment: str) -> set[str]:
    """Uniform and attribute names the shaders declare (one declaration per line)."""
    names = set()
    for line in (vertex + fragment).splitlines():
        words = line.split(";")[0].split()
        if len(words) >= 3 and words[0] == "uniform":
            names.add(words[2])
    for line in vertex.splitlines():
        words = line.split(";")[0].split()
        if len(words) == 3 and words[0] == "in":
            names.add(words[2])
    return names
