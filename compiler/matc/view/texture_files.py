"""Which texture files `matc view` sends, and how it reads them.

The page names a texture by its index in the current document; the server
sends that file only when every one of these holds:

- it compiled as an image: no E024/E030 for it (the snapshot's `servable`);
- its real path (symlinks resolved) lies inside the .mat file's folder or a
  folder named with `--allow-dir`;
- it is a regular file of at most MAX_TEXTURE_BYTES (256 MiB). Anything else
  (/dev/zero, a FIFO, a socket) is never opened: it is stat'ed first, opened
  with O_NONBLOCK (a FIFO swapped in after the stat cannot block the open) and
  stat'ed again through the descriptor that is read;
- Pillow recognises its bytes as an image format with an image MIME type, and
  that type is the response's Content-Type. The name plays no part: a PNG
  called x.html goes out as image/png, an HTML file called x.png not at all.

Every request checks all of this again, on the file it reads, so a file
replaced after the compile cannot slip through. The file is then streamed in
CHUNK_BYTES pieces, never read whole.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import BinaryIO

MAX_TEXTURE_BYTES = 256 * 1024 * 1024
CHUNK_BYTES = 64 * 1024
# Never follow a link at open (the path is already resolved), never wait on a FIFO,
# never take a terminal as the controlling one. Absent flags (Windows) are 0.
_OPEN_FLAGS = (
    os.O_RDONLY
    | getattr(os, "O_NONBLOCK", 0)
    | getattr(os, "O_NOFOLLOW", 0)
    | getattr(os, "O_NOCTTY", 0)
    | getattr(os, "O_CLOEXEC", 0)
    | getattr(os, "O_BINARY", 0)
)


@dataclass(frozen=True)
class TexturePolicy:
    folders: tuple[str, ...]  # real paths: a texture must lie inside one of them
    max_bytes: int = MAX_TEXTURE_BYTES


def allowed_folders(mat_path: str, allow_dirs: Sequence[str] = ()) -> tuple[str, ...]:
    """The .mat file's folder (where its texture paths start), then the user's, resolved."""
    own = os.path.dirname(os.path.abspath(mat_path))
    return tuple(dict.fromkeys(os.path.realpath(d) for d in (own, *allow_dirs)))


def outside(path: str, folders: Sequence[str]) -> bool:
    """Whether `path`, symlinks resolved, lies outside every one of `folders`."""
    real = os.path.realpath(path)
    return not any(os.path.commonpath([real, folder]) == folder for folder in folders)


@dataclass
class OpenTexture:
    handle: BinaryIO
    size: int  # bytes to send: the size when it was checked
    kind: str  # the Content-Type, from the image format

    def stream(self, write: Callable[[bytes], object]) -> bool:
        """Send `size` bytes in chunks; False when the file shrank since it was
        checked (the promised Content-Length cannot be kept). Closes the file."""
        with self.handle:
            left = self.size
            while left > 0:
                chunk = self.handle.read(min(CHUNK_BYTES, left))
                if not chunk:
                    return False
                write(chunk)
                left -= len(chunk)
        return True


def open_texture(path: str, policy: TexturePolicy) -> OpenTexture | str:
    """The texture at `path` opened for sending, or why it is refused."""
    real = os.path.realpath(path)
    if outside(real, policy.folders):
        return "outside the folders it may be served from"
    try:
        problem = _not_sendable(os.stat(real), policy)  # a device or FIFO is never opened
        if problem is not None:
            return problem
        handle = os.fdopen(os.open(real, _OPEN_FLAGS), "rb")
    except OSError:
        return "unreadable"
    try:
        return _checked(handle, policy)
    except OSError:
        handle.close()
        return "unreadable"


def _checked(handle: BinaryIO, policy: TexturePolicy) -> OpenTexture | str:
    """The opened file checked again: it may not be the one stat'ed a moment ago."""
    info = os.fstat(handle.fileno())
    problem = _not_sendable(info, policy)
    kind = None if problem else image_kind(handle)
    if kind is None:
        handle.close()
        return problem or "not an image format a browser is sent"
    handle.seek(0)
    return OpenTexture(handle, info.st_size, kind)


def _not_sendable(info: os.stat_result, policy: TexturePolicy) -> str | None:
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file"
    if info.st_size > policy.max_bytes:
        return f"larger than {policy.max_bytes} bytes"
    return None


def image_kind(handle: BinaryIO) -> str | None:
    """The MIME type of the image format Pillow finds in `handle` (header only),
    or None when it finds none or the format's type is not an image type."""
    from PIL import Image  # only when a texture is asked for

    try:
        with Image.open(handle) as image:
            kind = Image.MIME.get(image.format or "")
    except Exception:  # whatever Pillow raises on these bytes, they are not an image
        return None
    if kind is None or not kind.startswith("image/") or "svg" in kind:
        return None
    return kind
