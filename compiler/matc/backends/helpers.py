"""What every backend's guarded helpers share, whatever their syntax: a helper
is a function written once per width it is called at (its parameters' width:
the operand width of the node that calls it) (WGSL has no overloads,
so its names end in the type; HLSL overloads one name), with the helpers its
body calls at the same width; `HelperUses` collects which are called, and
lists them in a fixed order (by name, then width, each after the helpers it
needs, which GLSL and HLSL must have declared first) for the writer. A helper
whose parameters are not all of the width it is written at (a noise's position
beside its amplitude, the integer hash) gives its target's own first line, and
one that every width shares (the hash) gives the one width it is written at."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Helper:
    name: str
    params: tuple[str, ...]
    doc: str
    body: Callable[[int], str]  # width -> the statements inside the braces
    needs: tuple[Helper, ...] = ()  # helpers the body calls, at the same width
    returns_bool: bool = False
    # a reduction's helper (length): a float from parameters of the width it is
    # written for, which is its node's operand width, not the node's own
    reduces: bool = False
    # its first line (without the brace) at a width, in the target's syntax,
    # where its parameters or result are not all floats of that width (noise)
    declaration: Callable[[int], str] | None = None
    # the one width it is written at, whatever its caller's (0: the caller's):
    # the noises' hash and lattice helpers, shared by every width
    width: int = 0

    def result_width(self, width: int) -> int:
        """The width it returns, written for parameters `width` wide."""
        return 1 if self.reduces else width

    def at(self, width: int) -> str:
        """The name at `width`: the same at every width where the target overloads."""
        return self.name


class HelperUses:
    """The helpers a shader calls, each at the widths it is called at."""

    def __init__(self) -> None:
        self._uses: dict[tuple[str, int], Helper] = {}

    def use(self, helper: Helper, width: int) -> None:
        width = helper.width or width
        self._uses.setdefault((helper.name, width), helper)
        for needed in helper.needs:
            self.use(needed, width)

    def __bool__(self) -> bool:
        return bool(self._uses)

    def ordered(self) -> list[tuple[Helper, int]]:
        """By name and width, each helper after the ones it needs (so a helper
        that sorts before what it calls moves what it calls up)."""
        out: list[tuple[Helper, int]] = []
        placed: set[tuple[str, int]] = set()
        for key in sorted(self._uses):
            self._place(key, out, placed)
        return out

    def _place(
        self, key: tuple[str, int], out: list[tuple[Helper, int]], placed: set[tuple[str, int]]
    ) -> None:
        if key in placed:
            return
        placed.add(key)
        helper = self._uses[key]
        for needed in sorted({(n.name, n.width or key[1]) for n in helper.needs}):
            self._place(needed, out, placed)
        out.append((helper, key[1]))
