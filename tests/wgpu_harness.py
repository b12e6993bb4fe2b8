"""Render SPIR-V and WGSL through wgpu (naga) on lavapipe, Mesa's Vulkan llvmpipe.

The shared harness of the `vulkan` and `wgsl` targets' tests (docs/notes/targets-on-wgpu.md,
section 6). One device per process (`device()`), found by name: the Vulkan adapter (wgpu also
offers llvmpipe through its GL backend). No Vulkan adapter is a failure naming the setup step,
never a skip.

Every binding is in set/group 0, with an explicit bind-group layout visible to both stages: the
uniform block at `uniform_binding` (its bytes padded to 16), each `Texture` at its `binding` with
its sampler at `sampler_binding`. The colour target is one rgba32float image cleared to -1 (matc's
discard sentinel); the result is (H, W, 4) float32 with row 0 the TOP row (WebGPU's readback
order; naga's SPIR-V reader flips Position.y, so clip-space y points up as in GL and WGSL).

What renders is naga's translation of the module: naga drops the SPIR-V decorations it does not
know (NoContraction, from GLSL `precise`, among them; the warning it logs for each is filtered
out here), and lavapipe's optimiser then reassociates and folds as it likes.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # else the loader's Wayland probe complains

SETUP = "run scripts/setup.sh (Debian packages mesa-vulkan-drivers libvulkan1; pip wgpu==0.32.0)"
FORMATS = {1: "float32", 2: "float32x2", 3: "float32x3", 4: "float32x4"}
# A uniform block's bytes (at `uniform_binding`), or the bytes of each block by its binding.
Uniforms = bytes | Mapping[int, bytes]


class HarnessError(Exception):
    """naga's or wgpu's message, without wgpu's preamble."""


@dataclass(frozen=True)
class Texture:
    """An (H, W, 4) RGBA image: uint8 becomes rgba8unorm, anything else rgba32float. Row 0 is
    v = 0 (the first uploaded row, as in GL). Level 0 only."""

    image: Any
    binding: int
    sampler_binding: int
    filter: str = "linear"
    # A cube map instead (B's image-based light): `image` is the bytes of a
    # SCENE.environment.bin (RGBA16F, per mip the six faces), face size and mips
    cube: tuple[int, int] | None = None
    address: str = "repeat"
    srgb: bool = False  # uint8 only: rgba8unorm-srgb, decoded before filtering (T's space)


@dataclass(frozen=True)
class Timing:
    shader: float
    pipeline: float
    draw_and_read: float


_timing = Timing(0.0, 0.0, 0.0)


def last_timing() -> Timing:
    """Seconds of the last render's steps."""
    return _timing


class _DropUnknownDecorations(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return "Unknown decoration" not in record.getMessage()


def _wgpu() -> Any:
    try:
        import wgpu
    except ImportError as error:  # pragma: no cover - a set-up failure
        raise AssertionError(f"the Python package wgpu is missing: {SETUP}") from error
    logger = logging.getLogger("wgpu")
    if not any(isinstance(f, _DropUnknownDecorations) for f in logger.filters):
        logger.addFilter(_DropUnknownDecorations())
    return wgpu


@cache
def device() -> Any:
    """The lavapipe Vulkan device, cached per process; a clear failure when there is none.
    The instance opens the Vulkan backend only: wgpu's GL backend, enumerated too by
    default, makes its own EGL context current, and a moderngl context of the same
    process then creates no program ("cannot create program")."""
    wgpu = _wgpu()
    from wgpu.backends.wgpu_native.extras import set_instance_extras

    set_instance_extras(backends=["Vulkan"])  # before the instance: the first enumeration
    adapters = [a for a in wgpu.gpu.enumerate_adapters_sync() if _is_vulkan(a)]
    if not adapters:
        raise AssertionError(f"no Vulkan adapter (lavapipe) for wgpu: {SETUP}")
    adapter = adapters[0]
    features = [f for f in ("float32-filterable",) if f in adapter.features]
    return adapter.request_device_sync(required_features=features)


def _is_vulkan(adapter: Any) -> bool:
    return str(adapter.info.get("backend_type", "")).lower() == "vulkan"


def _message(error: Exception) -> str:
    text = str(error)
    for marker in ("Shader '' parsing error: ", "Shader validation error: "):
        if marker in text:
            return text.split(marker, 1)[1].strip()
    return text.replace("Validation Error\n\nCaused by:\n", "").strip()


def _module(code: str | bytes) -> Any:
    wgpu = _wgpu()
    try:
        return device().create_shader_module(code=code)
    except wgpu.GPUError as error:
        raise HarnessError(_message(error)) from error


def validate_wgsl(source: str) -> list[str]:
    """naga's errors for a WGSL module (the device's naga): [] when it is valid, else one
    'LINE:COL: message' line followed by the full report."""
    try:
        _module(source)
    except HarnessError as error:
        return [_located(str(error))]
    return []


def validate_spirv(spv: bytes) -> list[str]:
    """naga's errors for a SPIR-V module (what wgpu will render): [] when it is accepted."""
    try:
        _module(bytes(spv))
    except HarnessError as error:
        return [str(error)]
    return []


def _located(report: str) -> str:
    for line in report.splitlines():
        if "┌─" in line:
            place = line.split("┌─", 1)[1].strip().split(":")
            if len(place) >= 3:
                return f"{place[-2]}:{place[-1]}: {report.splitlines()[0]}\n{report}"
    return report


def count_spirv_instructions(spv: bytes) -> int:
    """The number of instructions in a SPIR-V module (as `spirv-dis | grep -c Op`)."""
    words = np.frombuffer(bytes(spv), dtype="<u4")
    if len(words) < 5 or words[0] != 0x07230203:
        raise ValueError("not a SPIR-V module")
    count, index = 0, 5
    while index < len(words):
        length = int(words[index]) >> 16
        if length == 0:
            raise ValueError(f"a zero-length instruction at word {index}")
        count += 1
        index += length
    return count


def render_wgsl(
    source: str,
    uniforms: Uniforms = b"",
    textures: Sequence[Texture] = (),
    size: tuple[int, int] = (64, 64),
    *,
    vertices: Sequence[Any] | Mapping[int, Any] | None = None,
    count: int | None = None,
    topology: str = "triangle-list",
    clear: float = -1.0,
    uniform_binding: int = 0,
    vertex_entry: str = "vs_main",
    fragment_entry: str = "fs_main",
    draws: Sequence[tuple[int, int, Uniforms]] | None = None,
) -> np.ndarray:
    """Draw a WGSL module; see `render_spirv` for the arguments."""
    start = time.perf_counter()
    module = _module(source)
    return _render(
        (module, vertex_entry),
        (module, fragment_entry),
        start,
        uniforms,
        textures,
        size,
        vertices,
        count,
        topology,
        clear,
        uniform_binding,
        draws,
    )


def render_spirv(
    vert_spv: bytes,
    frag_spv: bytes,
    uniforms: Uniforms = b"",
    textures: Sequence[Texture] = (),
    size: tuple[int, int] = (64, 64),
    *,
    vertices: Sequence[Any] | Mapping[int, Any] | None = None,
    count: int | None = None,
    topology: str = "triangle-list",
    clear: float = -1.0,
    uniform_binding: int = 0,
    vertex_entry: str = "main",
    fragment_entry: str = "main",
    draws: Sequence[tuple[int, int, Uniforms]] | None = None,
) -> np.ndarray:
    """Draw SPIR-V stages into a W x H rgba32float image; (H, W, 4) float32, row 0 the top.

    `vertices` holds one float array per vertex-input location ({location: array}, or a
    list: location i = vertices[i]; shape (N, k) with k in 1..4), `count` the vertex count
    (default: N, or 3 for a vertex stage that makes a full-screen triangle from its vertex
    index). `uniforms` are the uniform block's bytes (none: no uniform binding) or
    {binding: bytes} for several blocks, `textures` the images and their bindings. `draws`
    splits the drawing into (first vertex, vertex count, uniforms) draws of one render pass,
    each with its own uniform values (a uniform that differs per group of points); without
    it one draw of all vertices with `uniforms`."""
    start = time.perf_counter()
    vertex = _module(bytes(vert_spv))
    fragment = _module(bytes(frag_spv))
    return _render(
        (vertex, vertex_entry),
        (fragment, fragment_entry),
        start,
        uniforms,
        textures,
        size,
        vertices,
        count,
        topology,
        clear,
        uniform_binding,
        draws,
    )


def _render(
    vertex: tuple[Any, str],
    fragment: tuple[Any, str],
    start: float,
    uniforms: bytes,
    textures: Sequence[Texture],
    size: tuple[int, int],
    vertices: Sequence[Any] | Mapping[int, Any] | None,
    count: int | None,
    topology: str,
    clear: float,
    uniform_binding: int,
    draws: Sequence[tuple[int, int, Uniforms]] | None,
) -> np.ndarray:
    global _timing
    wgpu = _wgpu()
    gpu = device()
    shader_done = time.perf_counter()
    by_location = (
        dict(vertices) if isinstance(vertices, Mapping) else dict(enumerate(vertices or ()))
    )
    locations = sorted(by_location)
    arrays = [np.ascontiguousarray(np.asarray(by_location[n], dtype=np.float32)) for n in locations]
    arrays = [a.reshape(len(a), -1) for a in arrays]
    total = count if count is not None else (len(arrays[0]) if arrays else 3)
    draws = draws if draws is not None else [(0, total, uniforms)]
    views, keep = _textures(gpu, textures)
    blocks = [_blocks(d[2], uniform_binding) for d in draws]
    layout_entries = _layout(blocks[0], textures, views)
    buffers, layouts = [], []
    for location, array in zip(locations, arrays, strict=True):
        buffers.append(gpu.create_buffer_with_data(data=array.tobytes(), usage="VERTEX"))
        layouts.append(
            {
                "array_stride": 4 * array.shape[1],
                "step_mode": "vertex",
                "attributes": [
                    {"format": FORMATS[array.shape[1]], "offset": 0, "shader_location": location}
                ],
            }
        )
    try:
        group_layout = gpu.create_bind_group_layout(entries=layout_entries)
        pipeline = gpu.create_render_pipeline(
            layout=gpu.create_pipeline_layout(bind_group_layouts=[group_layout]),
            vertex={"module": vertex[0], "entry_point": vertex[1], "buffers": layouts},
            primitive={"topology": topology, "cull_mode": "none"},
            fragment={
                "module": fragment[0],
                "entry_point": fragment[1],
                "targets": [{"format": "rgba32float"}],
            },
        )
    except wgpu.GPUError as error:
        raise HarnessError(_message(error)) from error
    pipeline_done = time.perf_counter()
    groups = [
        gpu.create_bind_group(layout=group_layout, entries=_entries(gpu, b, textures, views, keep))
        for b in blocks
    ]
    width, height = size
    target = gpu.create_texture(
        size=(width, height, 1),
        format="rgba32float",
        usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC,
    )
    encoder = gpu.create_command_encoder()
    draw = encoder.begin_render_pass(
        color_attachments=[
            {
                "view": target.create_view(),
                "clear_value": (clear, clear, clear, clear),
                "load_op": "clear",
                "store_op": "store",
            }
        ]
    )
    draw.set_pipeline(pipeline)
    for slot, buffer in enumerate(buffers):
        draw.set_vertex_buffer(slot, buffer)
    for group, (first, number, _) in zip(groups, draws, strict=True):
        draw.set_bind_group(0, group)
        draw.draw(number, 1, first, 0)
    draw.end()
    gpu.queue.submit([encoder.finish()])
    data = gpu.queue.read_texture(
        {"texture": target, "mip_level": 0, "origin": (0, 0, 0)},
        {"offset": 0, "bytes_per_row": width * 16, "rows_per_image": height},
        (width, height, 1),
    )
    del keep
    image = np.frombuffer(data, dtype=np.float32).reshape(height, width, 4).copy()
    done = time.perf_counter()
    _timing = Timing(shader_done - start, pipeline_done - shader_done, done - pipeline_done)
    return image


def _blocks(uniforms: Uniforms, uniform_binding: int) -> dict[int, bytes]:
    if isinstance(uniforms, Mapping):
        blocks = dict(uniforms)
    else:
        blocks = {uniform_binding: bytes(uniforms)} if uniforms else {}
    return {b: bytes(data) + b"\0" * (-len(data) % 16) for b, data in blocks.items() if data}


def _textures(gpu: Any, textures: Sequence[Texture]) -> tuple[list[Any], list[Any]]:
    views, keep = [], []
    for texture in textures:
        made = _texture(gpu, texture)
        views.append(made)
        keep += [made[0], made[1]]
    return views, keep


def _layout(
    blocks: dict[int, bytes], textures: Sequence[Texture], views: list[Any]
) -> list[dict[str, Any]]:
    wgpu = _wgpu()
    both = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
    layout: list[dict[str, Any]] = [
        {"binding": binding, "visibility": both, "buffer": {}} for binding in sorted(blocks)
    ]
    for texture, (_, _, filterable) in zip(textures, views, strict=True):
        sample_type = "float" if filterable else "unfilterable-float"
        entry = {"sample_type": sample_type}
        if texture.cube is not None:
            entry["view_dimension"] = "cube"
        layout.append({"binding": texture.binding, "visibility": both, "texture": entry})
        kind = "filtering" if filterable else "non-filtering"
        layout.append(
            {"binding": texture.sampler_binding, "visibility": both, "sampler": {"type": kind}}
        )
    return layout


def _entries(
    gpu: Any,
    blocks: dict[int, bytes],
    textures: Sequence[Texture],
    views: list[Any],
    keep: list[Any],
) -> list[dict[str, Any]]:
    group: list[dict[str, Any]] = []
    for binding, data in sorted(blocks.items()):
        buffer = gpu.create_buffer_with_data(data=data, usage="UNIFORM")
        keep.append(buffer)
        resource = {"buffer": buffer, "offset": 0, "size": len(data)}
        group.append({"binding": binding, "resource": resource})
    for texture, (view, sampler, _) in zip(textures, views, strict=True):
        group.append({"binding": texture.binding, "resource": view})
        group.append({"binding": texture.sampler_binding, "resource": sampler})
    return group


def _cube(gpu: Any, texture: Texture) -> tuple[Any, Any, bool]:
    """A cube map from the environment data file's bytes, every mip, trilinear."""
    wgpu = _wgpu()
    assert texture.cube is not None
    size, levels = texture.cube
    image = gpu.create_texture(
        size=(size, size, 6),
        format="rgba16float",
        mip_level_count=levels,
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    data, at = bytes(texture.image), 0
    for level in range(levels):
        side = max(size >> level, 1)
        count = 6 * side * side * 8
        gpu.queue.write_texture(
            {"texture": image, "mip_level": level, "origin": (0, 0, 0)},
            data[at : at + count],
            {"offset": 0, "bytes_per_row": side * 8, "rows_per_image": side},
            (side, side, 6),
        )
        at += count
    sampler = gpu.create_sampler(
        mag_filter="linear",
        min_filter="linear",
        mipmap_filter="linear",
        address_mode_u="clamp-to-edge",
        address_mode_v="clamp-to-edge",
        address_mode_w="clamp-to-edge",
    )
    return image.create_view(dimension="cube"), sampler, True


def _texture(gpu: Any, texture: Texture) -> tuple[Any, Any, bool]:
    wgpu = _wgpu()
    if texture.cube is not None:
        return _cube(gpu, texture)
    array = np.asarray(texture.image)
    if array.ndim != 3 or array.shape[2] != 4:
        raise ValueError(f"an image is (H, W, 4) RGBA, not {array.shape}")
    height, width = array.shape[:2]
    if array.dtype == np.uint8:
        fmt = "rgba8unorm-srgb" if texture.srgb else "rgba8unorm"
        data, texel = np.ascontiguousarray(array), 4
    else:
        fmt, data, texel = "rgba32float", np.ascontiguousarray(array, dtype=np.float32), 16
    image = gpu.create_texture(
        size=(width, height, 1),
        format=fmt,
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    gpu.queue.write_texture(
        {"texture": image, "mip_level": 0, "origin": (0, 0, 0)},
        data.tobytes(),
        {"offset": 0, "bytes_per_row": width * texel, "rows_per_image": height},
        (width, height, 1),
    )
    filterable = fmt.startswith("rgba8unorm") or "float32-filterable" in gpu.features
    mode = texture.filter if filterable else "nearest"
    address = texture.address.replace("_", "-")
    sampler = gpu.create_sampler(
        mag_filter=mode,
        min_filter=mode,
        mipmap_filter="nearest",
        address_mode_u=address,
        address_mode_v=address,
        address_mode_w=address,
    )
    return image.create_view(), sampler, filterable
