"""An Environment as a Source: its radiance function and the digest that keys
the cache (a file's bytes, or the studio's definition)."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property, partial
from pathlib import Path

import numpy as np

from matc.environment import EnvironmentError, files, studio
from matc.ir.scene import Environment
from matc.ir.types import FloatArray

Radiance = Callable[[FloatArray], FloatArray]


@dataclass(frozen=True)
class Source:
    """What the prefilter reads: the radiance (the float64 truth) and, for a
    cube of a face size, what mip 0 is rendered from with its resolution in
    texels around the equator (0 for an analytic source, sampled at will),
    which sets how many samples a cube texel averages. For a file, either
    decodes the image, so its errors are raised before any work."""

    name: str
    sha256: str
    function: Radiance = field(repr=False, compare=False)
    renders: Callable[[int], tuple[Radiance, int]] | None = field(
        default=None, repr=False, compare=False
    )

    def radiance(self, directions: FloatArray) -> FloatArray:
        return self.function(directions)

    def for_face(self, size: int) -> tuple[Radiance, int]:
        return self.renders(size) if self.renders is not None else (self.function, 0)


class _FileImage:
    """A file's image, decoded on first use (a cache hit never decodes it)."""

    def __init__(self, path: Path, data: bytes, shown: str) -> None:
        self.path, self.data, self.shown = path, data, shown

    @cached_property
    def image(self) -> files.Image:
        return files.read(self.path, self.data, self.shown)

    def radiance(self, directions: FloatArray) -> FloatArray:
        return files.lookup(self.image, directions)

    def for_face(self, size: int) -> tuple[Radiance, int]:
        """The image box-filtered down to at most 16 x `size` texels wide (each
        cube texel then averages 2 x 2 to 4 x 4 lookups of it), and that width."""
        image = files.reduced(self.image, 16 * size)
        return partial(files.lookup, image), int(image.shape[1])


def studio_source() -> Source:
    return Source("studio", studio.definition_sha256(), studio.radiance)


def constant_source(rgb: tuple[float, float, float]) -> Source:
    """A uniform environment (the white furnace's), for tests and benches."""
    colour = np.asarray(rgb, dtype=np.float64)

    def uniform(directions: FloatArray) -> FloatArray:
        result: FloatArray = np.broadcast_to(colour, directions.shape).copy()
        return result

    digest = hashlib.sha256(repr(("constant", tuple(rgb))).encode()).hexdigest()
    return Source(f"constant{tuple(rgb)}", digest, uniform)


def analytic_source(name: str, function: Radiance) -> Source:
    """An analytic environment under a unique `name` (its cache key)."""
    return Source(name, hashlib.sha256(name.encode()).hexdigest(), function)


def file_source(path: Path, shown: str) -> Source:
    """A .hdr/.exr file's source; E073 where it cannot be read (the image is
    decoded, and checked, on first use)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise EnvironmentError("E073", f"{shown}: no such environment file") from None
    except OSError as error:
        raise EnvironmentError("E073", f"{shown}: cannot read ({error.strerror})") from None
    if path.suffix.lower() not in files.READERS:
        raise EnvironmentError("E073", f"{shown}: not a .hdr or .exr file")
    image = _FileImage(path, data, shown)
    return Source(shown, hashlib.sha256(data).hexdigest(), image.radiance, image.for_face)


def source_of(environment: Environment, source_dir: str | None) -> Source:
    if not environment.is_file:
        return studio_source()
    base = Path(source_dir) if source_dir is not None else Path.cwd()
    return file_source(base / environment.source, environment.source)
