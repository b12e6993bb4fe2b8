"""GL (moderngl) and wgpu in one process: acquiring the wgpu device
(tests/wgpu_harness.py) leaves the moderngl context able to create programs.
wgpu's instance enumerates its GL backend too unless told otherwise, and that
backend makes its own EGL context current: every later glCreateProgram of the
moderngl context returned 0 ("cannot create program"), which is what stopped
GL late in a run that had drawn on a wgpu target first."""

from __future__ import annotations

from typing import Any

from wgpu_harness import device

VERTEX = "#version 400\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"
FRAGMENT = "#version 400\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"


def test_gl_creates_programs_after_the_wgpu_device(gl: Any) -> None:
    gl.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT).release()
    assert device() is not None
    gl.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT).release()
