"""A scene's environment in the preview: the cube map the shaders sample, the
EnvironmentMatrix the host sets each frame, and the background.

The cube map is what `matc build` writes beside the shaders (the data file
SCENE.environment.bin, RGBA16F, its layout in the manifest's
scene.environment.data: matc.environment.blob), uploaded level by level to a
GL cube texture with trilinear filtering (GL 3.2's seamless cube filtering is
on in every moderngl context). moderngl writes only a cube's first level, so
the other levels go through glTexSubImage2D, called by ctypes on the
context's own library.

EnvironmentMatrix turns eye space into environment space: the orbit camera's
view rotation undone, then the environment's rotation about +Y
(matc.reference.image_light.view_matrix). The background is the cube's
sharpest level (the radiance at the data's face size) along each pixel's view
ray, times the environment's intensity and 2^exposure, through the material's
own output stage (the text the backend writes, matc.backends.glsl.lighting),
so the background and the mesh are encoded alike.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
import numpy.typing as npt

from matc.backends.glsl import background
from matc.ir.shading import OutputStage
from matc.scene import Camera

GL_TEXTURE_CUBE_MAP_POSITIVE_X = 0x8515
GL_RGBA = 0x1908
GL_HALF_FLOAT = 0x140B
GL_UNPACK_ALIGNMENT = 0x0CF5


@dataclass(frozen=True)
class Environment:
    """What the preview binds of a scene's environment."""

    data: bytes  # SCENE.environment.bin
    layout: dict[str, Any]  # the manifest's scene.environment.data
    matrix_uniform: str  # EnvironmentMatrix's name in the shaders
    sampler: str  # the cube map's sampler
    unit: int  # its texture unit
    rotation: float  # degrees about +Y (the scene's, or --environment-rotation)
    intensity: float  # the background's (the shaders have their own, folded or uniform)
    exposure: float  # stops, the background's (the shaders': folded or SceneExposure)
    stage: OutputStage  # the output stage the material's shaders write


def matrix(camera: Camera, rotation: float) -> npt.NDArray[np.float64]:
    """EnvironmentMatrix for the preview's orbit camera (the mesh turned by
    yaw, then pitch: its view rotation) and the environment's `rotation`."""
    from matc.environment import rotation_matrix
    from matc.preview.render import model_view

    view = model_view(camera)[:3, :3]
    result: npt.NDArray[np.float64] = rotation_matrix(rotation) @ view.T
    return result


def upload(ctx: Any, environment: Environment) -> Any:
    """The cube texture of every level in the data file, trilinear."""
    import moderngl

    layout = environment.layout
    mips = layout["mips"]
    size = int(mips[0]["size"])
    texture = ctx.texture_cube((size, size), 4, dtype="f2")
    texture.build_mipmaps(0, len(mips) - 1)  # allocates the levels; then written below
    texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    texture.use(location=environment.unit)
    gl = _gl()
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 1)
    for level, mip in enumerate(mips):
        side, offset, face_bytes = int(mip["size"]), int(mip["offset"]), int(mip["face_bytes"])
        for face in range(6):
            start = offset + face * face_bytes
            texels = environment.data[start : start + face_bytes]
            buffer = ctypes.create_string_buffer(texels, len(texels))
            target = GL_TEXTURE_CUBE_MAP_POSITIVE_X + face
            gl.glTexSubImage2D(target, level, 0, 0, side, side, GL_RGBA, GL_HALF_FLOAT, buffer)
    return texture


@cache
def _gl() -> Any:
    """The GL library the EGL context's calls dispatch through (glvnd's libOpenGL)."""
    for name in ("OpenGL", "GL"):
        found = ctypes.util.find_library(name)
        if found:
            return ctypes.CDLL(found)
    raise OSError("no OpenGL library (libOpenGL.so or libGL.so) to upload a cube map's levels")


def background_fragment(environment: Environment) -> str:
    """The background's fragment shader: the cube's level 0 along the view ray."""
    return background.background_fragment("glsl400", environment.stage)


def draw_background(
    ctx: Any,
    environment: Environment,
    environment_matrix: npt.NDArray[np.float64],
    projection: npt.NDArray[np.float64],
) -> None:
    """The environment behind everything, in the current viewport (with the
    depth test off, so no depth is written: the mesh is drawn over it)."""
    import moderngl

    program = ctx.program(
        vertex_shader=background.background_vertex("glsl400"),
        fragment_shader=background_fragment(environment),
    )
    vertex_array = ctx.vertex_array(program, [])
    try:
        values = {
            "InverseProjection": np.linalg.inv(projection).T,
            "EnvironmentMatrix": environment_matrix.T,
            "Scale": environment.intensity * 2.0 ** min(max(environment.exposure, -160), 127),
        }
        for name, value in values.items():
            if name in program:
                program[name].write(np.asarray(value, dtype="f4").tobytes())
        if "EnvironmentSpecular" in program:
            program["EnvironmentSpecular"].value = environment.unit
        ctx.disable(moderngl.DEPTH_TEST)
        vertex_array.render(moderngl.TRIANGLES, vertices=3)
    finally:
        vertex_array.release()
        program.release()


def read_data(folder: str, scene_name: str, layout: dict[str, Any]) -> bytes:
    """The data file a build wrote beside its manifest (SCENE.environment.bin)."""
    from matc.environment import blob

    name = str(layout.get("file") or blob.file_name(scene_name))
    with open(os.path.join(folder, name), "rb") as handle:
        return handle.read()
