"""The scene a material is shown in: camera, light and ambient, with their defaults.

One definition that every host of a material reads: `matc preview`'s options and
its renderer, the float64 reference, the uniform initialisers the shaders declare
(and the manifest lists) and the viewer (its document's `scene`, which the page
starts from and resets to).

Two scenes are named. `PREVIEW` is what matc itself shows a material in: a key
light above and to the right of the eye. `UNSET` is what a shader's uniforms
start as when the engine sets nothing: the same light and ambient, but from the
eye, so every surface that faces the viewer is lit whatever the mesh.

This module is data only, and top-level rather than in `ir`: no stage of the
language reads it today. When a `.mat` file can write a `scene` block, resolve
will build a `Scene` from it, and more kinds of light join `DirectionalLight`
as further members of `Scene` (a tuple of lights then, each kind its own
frozen dataclass).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Camera:
    """An orbit camera about the mesh's centre."""

    yaw: float = 30.0  # degrees about Y
    pitch: float = 20.0  # degrees about X
    distance: float = 3.5  # from the centre, in the mesh's units
    fov: float = 40.0  # vertical field of view, degrees


@dataclass(frozen=True)
class DirectionalLight:
    direction: Vec3 = (0.5, 0.7, 1.0)  # towards the light, eye space, need not be unit
    color: Vec3 = (1.0, 1.0, 1.0)
    diffuse: float = 1.0  # scales the diffuse and specular terms


@dataclass(frozen=True)
class Ambient:
    intensity: float = 0.2  # scales the ambient term (of the light's colour)


@dataclass(frozen=True)
class Scene:
    camera: Camera = field(default_factory=Camera)
    light: DirectionalLight = field(default_factory=DirectionalLight)
    ambient: Ambient = field(default_factory=Ambient)
    background: Vec3 = (0.12, 0.12, 0.14)  # what no fragment covers (linear RGB)


PREVIEW = Scene()
UNSET = replace(PREVIEW, light=replace(PREVIEW.light, direction=(0.0, 0.0, 1.0)))
