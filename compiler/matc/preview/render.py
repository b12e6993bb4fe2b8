"""Render a built material on a mesh, headless (moderngl over EGL).

The renderer takes exactly what `matc build` writes: the vertex and fragment
shaders and the manifest, which says which attributes, samplers, params and
engine uniforms to bind. Mesa's llvmpipe gives a real OpenGL 4.5 context on a
machine without a GPU; a GPU is used where there is one.

If the driver rejects a shader, the mesh is drawn with a magenta checker
instead (the preview never goes blank) and the driver's log comes back in the
result, for the caller to report.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from matc.preview import environment
from matc.preview.environment import Environment
from matc.preview.meshes import Mesh, get_mesh
from matc.preview.textures import SamplerState, texels_for, upload
from matc.scene import PREVIEW, Camera, Vec3

FloatImage = npt.NDArray[np.float32]


@dataclass(frozen=True)
class Light:
    """The preview's light and ambient: the uniforms the renderer sets."""

    direction: Vec3 = PREVIEW.light.direction  # towards the light, eye space
    color: Vec3 = PREVIEW.light.color
    diffuse: float = PREVIEW.light.diffuse
    ambient: float = PREVIEW.ambient.intensity


@dataclass(frozen=True)
class View:
    mesh: str = "sphere"
    size: int = 512
    samples: int = 1  # per pixel: 1, 4, 9, 16, ... (a square grid)
    background: Vec3 = PREVIEW.background
    camera: Camera = PREVIEW.camera
    light: Light = field(default_factory=Light)
    # A scene's environment is drawn behind the mesh (False: the plain background colour).
    environment_background: bool = True


@dataclass(frozen=True)
class BuiltMaterial:
    """What `matc build` writes, in memory: shader texts and the manifest data."""

    vertex: str
    fragment: str
    manifest: dict[str, Any]
    base_dir: str  # where the manifest's relative texture paths start
    # Built for a written scene (`--scene`): its camera (a matc.ir.scene.CAMERAS
    # key; orthographic sees at every depth the height the perspective camera
    # sees at the mesh's centre) and its dynamic fields' uniforms, each set to the
    # value written. The seed's light uniforms are then absent from the shaders.
    camera: str = "perspective"
    scene_uniforms: dict[str, tuple[float, ...]] = field(default_factory=dict)
    # A scene's environment (image-based light): its cube map, rotation and the
    # background's values (matc.preview.environment); None without one.
    environment: Environment | None = None


@dataclass(frozen=True)
class Rendered:
    image: FloatImage  # (size, size, 4), row 0 = top, in [0, 1]
    driver_log: str | None  # set when the fallback material was drawn


# ---- matrices ----


def perspective(fov: float, aspect: float, near: float, far: float) -> npt.NDArray[np.float64]:
    f = 1.0 / math.tan(math.radians(fov) / 2.0)
    return np.array(
        [
            [f / aspect, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
            [0, 0, -1, 0],
        ]
    )


def orthographic(
    half_height: float, aspect: float, near: float, far: float
) -> npt.NDArray[np.float64]:
    """Eye space to clip space along -z: x in [-h aspect, h aspect], y in [-h, h]."""
    return np.array(
        [
            [1.0 / (half_height * aspect), 0, 0, 0],
            [0, 1.0 / half_height, 0, 0],
            [0, 0, -2.0 / (far - near), -(far + near) / (far - near)],
            [0, 0, 0, 1],
        ]
    )


def _rotation(axis: int, degrees: float) -> npt.NDArray[np.float64]:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def model_view(camera: Camera) -> npt.NDArray[np.float64]:
    """The mesh turned by yaw then pitch, then pushed `distance` away."""
    push = np.eye(4)
    push[2, 3] = -camera.distance
    return push @ _rotation(0, camera.pitch) @ _rotation(1, camera.yaw)


def projection(
    camera: Camera, aspect: float = 1.0, kind: str = "perspective"
) -> npt.NDArray[np.float64]:
    """The camera's projection; an orthographic one sees, at every depth, the
    height the perspective one sees at the mesh's centre."""
    if kind == "orthographic":
        half_height = camera.distance * math.tan(math.radians(camera.fov) / 2.0)
        return orthographic(half_height, aspect, 0.1, 100.0)
    return perspective(camera.fov, aspect, 0.1, 100.0)


def matrices(
    camera: Camera, aspect: float = 1.0, kind: str = "perspective"
) -> dict[str, npt.NDArray[np.float64]]:
    mv = model_view(camera)
    mvp = projection(camera, aspect, kind) @ mv
    return {
        "MVP": mvp,
        "ModelViewMatrix": mv,
        "NormalMatrix": np.asarray(np.linalg.inv(mv[:3, :3]).T, dtype=np.float64),
    }


# ---- the fallback: a magenta checker that needs no material ----

FALLBACK_VERTEX = """#version 400
in vec3 VertexPosition;
in vec2 VertexTexCoord;
in vec3 VertexNormal;
uniform mat4 MVP;
uniform mat3 NormalMatrix;
out vec2 TexCoord;
out vec3 Normal;
void main() {
    TexCoord = VertexTexCoord;
    Normal = NormalMatrix * VertexNormal;
    gl_Position = MVP * vec4(VertexPosition, 1.0);
}
"""
FALLBACK_FRAGMENT = """#version 400
in vec2 TexCoord;
in vec3 Normal;
layout(location = 0) out vec4 FragColor;
void main() {
    float check = mod(floor(TexCoord.x * 8.0) + floor(TexCoord.y * 8.0), 2.0);
    float light = 0.35 + 0.65 * max(normalize(Normal).z, 0.0);
    FragColor = vec4(mix(vec3(1.0, 0.0, 1.0), vec3(0.15, 0.0, 0.15), check) * light, 1.0);
}
"""


class Renderer:
    """One GL context, reused across renders (creating one costs ~50 ms)."""

    def __init__(self, ctx: Any = None) -> None:
        import moderngl

        self.moderngl = moderngl
        self.ctx = ctx or moderngl.create_standalone_context(backend="egl", require=400)  # type: ignore[arg-type]

    def render(self, material: BuiltMaterial, view: View) -> Rendered:
        return self.render_cells(material, view, ({},), columns=1)

    def render_cells(
        self,
        material: BuiltMaterial,
        view: View,
        cells: Sequence[Mapping[str, tuple[float, ...]]],
        columns: int,
    ) -> Rendered:
        """The material drawn once per cell, each in its own `view.size` square
        (row by row, `columns` to a row), with one program: a cell's uniforms
        (params by their uniform name) set over the material's own. An image
        (rows x size, columns x size, 4)."""
        program, log = self._program(material)
        scale = _grid(view.samples)
        size = view.size * scale
        rows = math.ceil(len(cells) / columns)
        width, height = size * columns, size * rows
        target = self.ctx.framebuffer(
            color_attachments=[self.ctx.texture((width, height), 4, dtype="f4")],
            depth_attachment=self.ctx.depth_renderbuffer((width, height)),
        )
        mesh = get_mesh(view.mesh)
        try:
            textures = [] if log else self._bind_textures(program, material)
            textures += [] if log else self._bind_environment(program, material, view)
            self._set_uniforms(program, material, view, fallback=log is not None)
            target.use()
            target.clear(*view.background, 1.0, depth=1.0)
            for index, cell in enumerate(cells):
                row, column = divmod(index, columns)
                target.viewport = (column * size, (rows - 1 - row) * size, size, size)
                if not log:
                    _write_uniforms(program, cell)
                self._draw_background(material, view)
                self._draw(program, mesh, view, material, log is not None)
            pixels = np.frombuffer(target.read(components=4, dtype="f4"), dtype=np.float32)
        finally:
            target.release()
            program.release()
            for texture in textures:
                texture.release()
        image = pixels.reshape(height, width, 4)[::-1]  # GL reads bottom row first
        if scale > 1:
            image = image.reshape(height // scale, scale, width // scale, scale, 4).mean(
                axis=(1, 3)
            )
        return Rendered(np.clip(image, 0.0, 1.0).astype(np.float32), log)

    def _program(self, material: BuiltMaterial) -> tuple[Any, str | None]:
        try:
            program = self.ctx.program(
                vertex_shader=material.vertex, fragment_shader=material.fragment
            )
            return program, None
        except self.moderngl.Error as error:
            fallback = self.ctx.program(
                vertex_shader=FALLBACK_VERTEX, fragment_shader=FALLBACK_FRAGMENT
            )
            return fallback, str(error)

    def _bind_textures(self, program: Any, material: BuiltMaterial) -> list[Any]:
        bound = []
        for sampler in material.manifest["samplers"]:
            state = SamplerState.of(sampler)  # T: its format, wrap, filter and default
            texels = texels_for(os.path.join(material.base_dir, sampler["texture"]), state)
            texture = upload(self.ctx, self.moderngl, texels, state)
            texture.use(location=sampler["unit"])
            if sampler["name"] in program:
                program[sampler["name"]].value = sampler["unit"]
            bound.append(texture)
        return bound

    def _bind_environment(self, program: Any, material: BuiltMaterial, view: View) -> list[Any]:
        """The scene's cube map at its unit, and EnvironmentMatrix for the view."""
        env = material.environment
        if env is None:
            return []
        texture = environment.upload(self.ctx, env)
        if env.sampler in program:
            program[env.sampler].value = env.unit
        turn = environment.matrix(view.camera, env.rotation)
        _write_uniforms(program, {env.matrix_uniform: turn})
        return [texture]

    def _draw_background(self, material: BuiltMaterial, view: View) -> None:
        env = material.environment
        if env is None or not view.environment_background:
            return
        turn = environment.matrix(view.camera, env.rotation)
        environment.draw_background(
            self.ctx, env, turn, projection(view.camera, 1.0, material.camera)
        )

    def _set_uniforms(
        self, program: Any, material: BuiltMaterial, view: View, fallback: bool
    ) -> None:
        light = view.light
        values: dict[str, Any] = dict(matrices(view.camera, kind=material.camera))
        values.update(
            LightDirStatic=light.direction,
            LightColor=light.color,
            LightDiffuseIntensity=light.diffuse,
            LightAmbientIntensity=light.ambient,
        )
        if not fallback:
            values.update({u["name"]: u["default"] for u in material.manifest["uniforms"]})
            values.update(material.scene_uniforms)
        _write_uniforms(program, values)

    def _draw(
        self, program: Any, mesh: Mesh, view: View, material: BuiltMaterial, fallback: bool
    ) -> None:
        columns = {
            "VertexPosition": (mesh.positions, "3f"),
            "VertexTexCoord": (mesh.texcoords, "2f"),
            "VertexNormal": (mesh.normals, "3f"),
            "VertexTangent": (mesh.tangents, "4f"),
        }
        content, buffers = [], []
        for name, (data, layout) in columns.items():
            if name in program:
                buffer = self.ctx.buffer(np.ascontiguousarray(data, dtype="f4").tobytes())
                buffers.append(buffer)
                content.append((buffer, layout, name))
        indices = self.ctx.buffer(np.ascontiguousarray(mesh.indices, dtype="u4").tobytes())
        vertex_array = self.ctx.vertex_array(program, content, indices, index_element_size=4)
        try:
            self.ctx.enable(self.moderngl.DEPTH_TEST)
            translucent = not fallback and material.manifest["blend"]["mode"] == "translucent"
            if translucent:
                self.ctx.enable(self.moderngl.BLEND)
                self.ctx.blend_func = self.moderngl.SRC_ALPHA, self.moderngl.ONE_MINUS_SRC_ALPHA
            vertex_array.render(self.moderngl.TRIANGLES)
            self.ctx.disable(self.moderngl.BLEND)
        finally:
            vertex_array.release()
            indices.release()
            for buffer in buffers:
                buffer.release()


def _write_uniforms(program: Any, values: Mapping[str, Any]) -> None:
    """Each value the program declares (a matrix transposed: GL's columns)."""
    for name, value in values.items():
        if name in program:
            data = np.asarray(value, dtype="f4")
            program[name].write((data.T if data.ndim == 2 else data).tobytes())


def _grid(samples: int) -> int:
    """Samples per pixel as the side of a square grid (4 -> 2 x 2)."""
    side = math.isqrt(samples)
    if side * side != samples or side < 1:
        raise ValueError(f"--samples takes a square number (1, 4, 9, 16, ...), not {samples}")
    return side


def to_8bit(image: FloatImage) -> npt.NDArray[np.uint8]:
    return (np.clip(image, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
