"""What every backend's guarded helpers share, whatever their syntax: a helper
is a function written once per width it is called at (its parameters' width:
the operand width of the node that calls it) (WGSL has no overloads,
so its names end in the type; HLSL overloads one name), with the helpers its
body calls at the same width; `HelperUses` collects which are called, and
lists them in a fixed order (by name, then width) for the writer."""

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
        self._uses.setdefault((helper.name, width), helper)
        for needed in helper.needs:
            self.use(needed, width)

    def __bool__(self) -> bool:
        return bool(self._uses)

    def ordered(self) -> list[tuple[Helper, int]]:
        return [(helper, width) for (_, width), helper in sorted(self._uses.items())]
