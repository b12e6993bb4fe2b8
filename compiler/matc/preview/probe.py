"""Whether a texture file is an image matc can read (check's E030), the header
and chunks only, no pixels.

A plain PNG is judged here without Pillow: its import (with numpy, which
matc.preview.textures needs for decoding) was a fifth of a cold `matc build`
of an example that reads a texture, and build only asks whether the file is
an image. Only what Pillow surely reads passes here: the signature, IHDR
first with a size within Pillow's pixel limit and a bit depth and colour type
PNG defines, then only chunks of `_PLAIN_CHUNKS`, each with its CRC right, an
IDAT and an IEND. Anything else (another format, an ancillary chunk this
module does not know, a broken file) goes to Pillow's `verify`
(matc.preview.textures.probe), which also says what is wrong, so every
message is Pillow's as before.
"""

from __future__ import annotations

import struct
import zlib

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# (bit depth, colour type) pairs the PNG specification allows; Pillow reads each.
_PNG_MODES = frozenset(
    [(d, 0) for d in (1, 2, 4, 8, 16)]
    + [(8, 2), (16, 2)]
    + [(d, 3) for d in (1, 2, 4, 8)]
    + [(8, 4), (16, 4), (8, 6), (16, 6)]
)
# Chunks whose reading in Pillow cannot fail when their CRC is right.
_PLAIN_CHUNKS = frozenset({b"IHDR", b"PLTE", b"IDAT", b"IEND", b"gAMA", b"cHRM", b"sRGB"})
_PLAIN_CHUNKS |= {b"pHYs", b"bKGD", b"tIME", b"tEXt"}
# Pillow's Image.MAX_IMAGE_PIXELS (a larger image warns, twice that fails).
PILLOW_MAX_PIXELS = 1024 * 1024 * 1024 // 4 // 3


def probe(path: str) -> str | None:
    """Why `path` is not an image Pillow can read, or None."""
    if _plain_png(path):
        return None
    from matc.preview.textures import probe as pillow_probe

    return pillow_probe(path)


def _plain_png(path: str) -> bool:
    try:
        with open(path, "rb") as file:
            data = file.read()
    except OSError:
        return False
    return data.startswith(_SIGNATURE) and _sound_chunks(data, len(_SIGNATURE))


def _sound_chunks(data: bytes, at: int) -> bool:
    seen: list[bytes] = []
    while at + 12 <= len(data):
        (length,) = struct.unpack_from(">I", data, at)
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        end = at + 12 + length
        if kind not in _PLAIN_CHUNKS or end > len(data) or (kind == b"IHDR") != (not seen):
            return False
        (crc,) = struct.unpack_from(">I", data, end - 4)
        if zlib.crc32(kind + body) != crc or (kind == b"IHDR" and not _plain_header(body)):
            return False
        seen.append(kind)
        if kind == b"IEND":
            return b"IDAT" in seen
        at = end
    return False


def _plain_header(body: bytes) -> bool:
    if len(body) != 13:
        return False
    width, height, depth, colour, compression, filtering, interlace = struct.unpack(
        ">IIBBBBB", body
    )
    return (
        0 < width * height <= PILLOW_MAX_PIXELS
        and (depth, colour) in _PNG_MODES
        and compression == 0
        and filtering == 0
        and interlace in (0, 1)
    )
