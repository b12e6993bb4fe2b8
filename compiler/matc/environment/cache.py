"""The prefilter's on-disk cache: one file per (source bytes, parameters).

A file is named by the SHA-256 of PREFILTER_VERSION, numpy's version, the
source's digest (a file's bytes, or the studio's definition), the face size
and the sample count, and holds exactly the arrays the prefilter returned (float32 levels,
float64 SH, their bytes as computed), so a result read back is bit-identical
to one computed. The folder is $MATC_CACHE_DIR/environment where that is set,
else $XDG_CACHE_HOME/matc/environment, else ~/.cache/matc/environment. A file
that is cut short or altered (its own digest disagrees) is computed again; a
folder that cannot be written costs only the time (nothing is kept).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from matc.environment import PREFILTER_VERSION, Prefiltered
from matc.environment.sources import Source

MAGIC = b"MATCENV1"
DIGEST = 32  # bytes of SHA-256 closing each file


def folder() -> Path:
    chosen = os.environ.get("MATC_CACHE_DIR")
    if chosen:
        return Path(chosen) / "environment"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "matc" / "environment"


def key(source: Source, size: int, samples: int) -> str:
    # numpy's version too: another numpy may round a sum differently, and a
    # result read back must be the one this installation would compute
    text = f"{PREFILTER_VERSION}|{np.__version__}|{source.sha256}|{size}|{samples}"
    return hashlib.sha256(text.encode()).hexdigest()


def prefiltered(source: Source, size: int, samples: int) -> Prefiltered:
    """From the cache where it holds this key, else computed (and kept)."""
    path = folder() / f"{key(source, size, samples)}.bin"
    found = load(path, source)
    if found is not None:
        return found
    from matc.environment.prefilter import run

    result = run(source, size, samples)
    store(path, result)
    return result


def encode(data: Prefiltered) -> bytes:
    header = {
        "size": data.size,
        "samples": data.samples,
        "source_sha256": data.source_sha256,
        "shapes": [list(level.shape) for level in data.levels],
    }
    head = json.dumps(header, sort_keys=True).encode()
    body = b"".join(np.ascontiguousarray(level, "<f4").tobytes() for level in data.levels)
    payload = MAGIC + len(head).to_bytes(4, "little") + head + body
    payload += np.ascontiguousarray(data.sh, "<f8").tobytes()
    return payload + hashlib.sha256(payload).digest()


def decode(blob: bytes, source: Source) -> Prefiltered | None:
    payload, digest = blob[:-DIGEST], blob[-DIGEST:]
    if not payload.startswith(MAGIC) or hashlib.sha256(payload).digest() != digest:
        return None
    length = int.from_bytes(payload[8:12], "little")
    header = json.loads(payload[12 : 12 + length])
    if header["source_sha256"] != source.sha256:
        return None
    offset, levels = 12 + length, []
    for shape in header["shapes"]:
        count = int(np.prod(shape))
        levels.append(
            np.frombuffer(payload, "<f4", count, offset).reshape(shape).astype(np.float32)
        )
        offset += 4 * count
    sh = np.frombuffer(payload, "<f8", 27, offset).reshape(9, 3).astype(np.float64)
    return Prefiltered(
        tuple(levels), sh, source.name, source.sha256, header["size"], header["samples"]
    )


def load(path: Path, source: Source) -> Prefiltered | None:
    try:
        blob = path.read_bytes()
    except OSError:
        return None
    try:
        return decode(blob, source)
    except (ValueError, KeyError, TypeError):  # a damaged file: computed again
        return None


def store(path: Path, data: Prefiltered) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(handle, "wb") as out:
            out.write(encode(data))
        os.replace(temporary, path)
    except OSError:
        return  # a cache that cannot be written costs time, not correctness
