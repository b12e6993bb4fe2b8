"""The vulkan target's SPIR-V: its GLSL 4.50 compiled by glslang
(`glslangValidator -V --target-env vulkan1.0`), a stage at a time."""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile

TOOL = "glslangValidator"
TARGET_ENV = "vulkan1.0"
EXTENSIONS = {"vertex": "vert", "fragment": "frag"}


class SpirvError(Exception):
    """Why no SPIR-V came out: the tool is missing, or refused the shader."""


def compile_spirv(glsl: str, stage: str, tool: str | None = None) -> bytes:
    """The SPIR-V module of one stage ("vertex" or "fragment")."""
    found = tool or shutil.which(TOOL)
    if found is None:
        raise SpirvError(
            f"{TOOL} is not on PATH: the vulkan target compiles its GLSL to SPIR-V with it"
            " (Debian package glslang-tools; scripts/setup.sh installs it)"
        )
    with tempfile.TemporaryDirectory(prefix="matc-spirv-") as folder:
        source = os.path.join(folder, f"shader.{EXTENSIONS[stage]}")
        output = os.path.join(folder, "shader.spv")
        with open(source, "w", encoding="utf-8") as file:
            file.write(glsl)
        command = [found, "-V", "--target-env", TARGET_ENV, "-o", output, source]
        try:
            done = subprocess.run(command, capture_output=True, text=True, check=False)
        except OSError as error:
            raise SpirvError(f"cannot run {found}: {error.strerror or error}") from error
        if done.returncode != 0 or not os.path.exists(output):
            report = (done.stdout + done.stderr).replace(source, f"the {stage} shader").strip()
            raise SpirvError(f"{TOOL} refused the generated {stage} shader (a matc bug): {report}")
        with open(output, "rb") as file:
            return file.read()
