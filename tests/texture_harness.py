"""A texture binding as the test harnesses upload it (T's texture options):
the image the scene gives (or the call's default, a 1x1 float texel, exact as
the reference reads it), the format its colour space asks for, and the
sampler's wrap and filter: on GL through matc.preview.textures.upload (what
the preview binds), on wgpu as a wgpu_harness.Texture in WebGPU's words."""

from __future__ import annotations

from typing import Any

import numpy as np
from wgpu_harness import Texture

from matc.backends.layout import TextureBinding
from matc.backends.shader_interface import Sampler
from matc.ir.texture import MANIFEST_SPACES, linear_texels
from matc.preview.textures import SamplerState, upload
from matc.reference import Image, Scene

# The manifest's wrap words as WebGPU's address modes (docs/language.md's manifest table).
ADDRESS = {"repeat": "repeat", "clamp": "clamp-to-edge", "mirror": "mirror-repeat"}


def image_of(textures: dict[str, Image], sampler: Sampler) -> np.ndarray:
    """The scene's image for a sampler, or its call's default as a 1x1 float texel."""
    if sampler.path in textures:
        return np.asarray(textures[sampler.path])
    if sampler.options.default is not None:
        return np.array(sampler.options.default, dtype=np.float32).reshape(1, 1, 4)
    raise KeyError(f"the scene has no image for {sampler.path!r}")


def gl_texture(ctx: Any, image: Image, sampler: Sampler, level_zero: bool = False) -> Any:
    """A moderngl texture of `image` (H, W, 4) as `sampler`'s binding says;
    `level_zero`: no mip chain (a harness whose reference reads level 0)."""
    array = np.asarray(image)
    if array.ndim != 3 or array.shape[2] != 4:
        raise ValueError(f"an image is (H, W, 4) RGBA, not {array.shape}")
    import moderngl

    options = sampler.options
    state = SamplerState(
        MANIFEST_SPACES[sampler.space], options.wrap, options.filter, options.default
    )
    return upload(ctx, moderngl, array, state, level_zero)


def wgpu_texture(sampler: Sampler, binding: TextureBinding, scene: Scene) -> Texture:
    """The Texture for `binding`, read through its `sampler`'s settings."""
    image = image_of(scene.textures, sampler)
    srgb = sampler.space == "srgb"
    if srgb and image.dtype != np.uint8:  # no float sRGB format: decoded here, as before filtering
        image = linear_texels(image.astype(np.float64), "srgb").astype(np.float32)
        srgb = False
    mode = "nearest" if sampler.options.filter == "nearest" else "linear"
    address = ADDRESS[sampler.options.wrap]
    return Texture(
        image,
        binding.texture_binding,
        binding.sampler_binding,
        filter=mode,
        address=address,
        srgb=srgb,
    )
