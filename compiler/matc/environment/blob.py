"""SCENE.environment.bin, the data file a build writes beside the shaders,
and its description in the manifest.

The file is the prefiltered cube map as RGBA16F, little-endian (IEEE half
floats; A = 1), mip-major: for each mip, largest first, its six faces in the
order +X, -X, +Y, -Y, +Z, -Z, each face's rows from t = 0 (the first row a
host uploads), texels left to right. So one mip's six faces are contiguous
(one upload of a cube's six layers in WebGPU's writeTexture, one
texImage2D per face in GL at the offsets the layout lists). Values past the
half float's range are clamped to its largest, 65504. The bytes depend only
on the Prefiltered, so a build writes the same file every time.
"""

from __future__ import annotations

import hashlib

import numpy as np

from matc.environment import SH_BASIS, Prefiltered, specular_lod
from matc.environment.cube import FACES

SUFFIX = ".environment.bin"
TEXEL_BYTES = 8  # RGBA, 2 bytes each
HALF_MAX = 65504.0


def file_name(scene_name: str) -> str:
    return f"{scene_name}{SUFFIX}"


def encode(data: Prefiltered) -> bytes:
    parts = []
    for level in data.levels:
        rgb = np.clip(np.asarray(level, dtype=np.float32), 0.0, HALF_MAX)
        alpha = np.ones(rgb.shape[:-1] + (1,), dtype=np.float32)
        parts.append(np.concatenate([rgb, alpha], axis=-1).astype("<f2").tobytes())
    return b"".join(parts)


def layout(data: Prefiltered, scene_name: str | None = None) -> dict[str, object]:
    """The manifest's "environment" data entry: what the file holds and where."""
    mips, offset = [], 0
    for level in data.levels:
        size = int(level.shape[1])
        face_bytes = size * size * TEXEL_BYTES
        mips.append({"size": size, "offset": offset, "face_bytes": face_bytes})
        offset += 6 * face_bytes
    entry: dict[str, object] = {}
    if scene_name is not None:
        entry["file"] = file_name(scene_name)
    entry.update(
        {
            "format": "rgba16float",
            "byte_order": "little-endian",
            "order": "mip-major: per mip (largest first) the faces "
            + ", ".join(FACES)
            + "; a face's rows from t = 0, texels left to right",
            "faces": list(FACES),
            "face_size": data.size,
            "mip_levels": len(data.levels),
            "mips": mips,
            "bytes": offset,
            "sha256": hashlib.sha256(encode(data)).hexdigest(),
            "prefilter": {
                "method": "GGX importance sampling, N = V = R (split sum), filtered"
                " importance sampling",
                "samples": data.samples,
                "lod": "clamp(perceptual roughness, 0, 1) x"
                f" {specular_lod(1.0, len(data.levels)):g}",
            },
            "sh": {
                "basis": [term.name for term in SH_BASIS],
                "meaning": "irradiance / pi = max(sum_k sh[k] Y_k(n), 0), n in environment space",
                "coefficients": [[float(c) for c in row] for row in data.sh],
                "in_shader": True,
            },
            "source": data.source,
            "source_sha256": data.source_sha256,
        }
    )
    return entry
