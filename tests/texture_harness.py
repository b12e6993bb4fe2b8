"""A texture binding as the wgpu harnesses upload it (T's texture options):
the image the scene gives (or the call's default, a 1x1 float texel), the
format its colour space asks for, and the sampler's wrap and filter in
WebGPU's words. The GL harness's is matc.preview.textures.upload."""

from __future__ import annotations

import numpy as np
from wgpu_harness import Texture

from matc.backends.layout import TextureBinding
from matc.backends.shader_interface import Sampler
from matc.ir.texture import linear_texels
from matc.reference import Scene

# The manifest's wrap words as WebGPU's address modes (docs/language.md's manifest table).
ADDRESS = {"repeat": "repeat", "clamp": "clamp-to-edge", "mirror": "mirror-repeat"}


def wgpu_texture(sampler: Sampler, binding: TextureBinding, scene: Scene) -> Texture:
    """The Texture for `binding`, read through its `sampler`'s settings."""
    if sampler.path in scene.textures:
        image = np.asarray(scene.textures[sampler.path])
    elif sampler.options.default is not None:
        image = np.array(sampler.options.default, dtype=np.float32).reshape(1, 1, 4)
    else:
        raise KeyError(f"the scene has no image for {sampler.path!r}")
    srgb = sampler.space == "srgb"
    if srgb and image.dtype != np.uint8:  # no float sRGB format: decoded here, as before filtering
        image = linear_texels(image.astype(np.float64), "srgb").astype(np.float32)
        srgb = False
    mode = "nearest" if sampler.options.filter == "nearest" else "linear"
    address = ADDRESS[sampler.options.wrap]
    return Texture(image, binding.texture_binding, binding.sampler_binding, mode, address, srgb)
