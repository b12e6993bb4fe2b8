"""Target names from the user's names: safe against reserved words and collisions.

Each backend gives its Namer its reserved words and prefixes (as naga's namer
takes each backend's keyword list; GLSL's are in matc.backends.glsl.names).
A name keeps its spelling when it can. One starting with a reserved prefix
(GLSL: `gl_`, `matc_`) gets an `m_` in front, `__` (reserved by GLSL) becomes
`_`, and a reserved word gets a trailing `_`; a name longer than
MAX_NAME_LENGTH keeps its beginning and ends with a hash of the whole name
(glslang rejects names past 1,024 characters, WebGL 1 past 256); a name taken
already gets `_2`, `_3`, ... Allocation order is the source order, so output is
stable under edits elsewhere in the file.
"""

from __future__ import annotations

import hashlib
import re

MAX_NAME_LENGTH = 128  # a generated name's longest; room left for a `_2` suffix
_HASH_LENGTH = 8


class Namer:
    def __init__(self, *, reserved: frozenset[str], reserved_prefixes: tuple[str, ...]) -> None:
        self.reserved = reserved
        self.prefixes = reserved_prefixes
        self.taken: set[str] = set()

    def allocate(self, wanted: str) -> str:
        base = _safe(wanted, self.reserved, self.prefixes)
        name, counter = base, 1
        while name in self.taken:
            counter += 1
            name = f"{base}{counter}" if base.endswith("_") else f"{base}_{counter}"
        self.taken.add(name)
        return name


# A name that the three rewrites below leave as it is: ASCII letters, digits
# and single underscores, not starting with a digit. Nearly every name is one,
# and one match instead of the rewrites takes _safe from 1.9 to 1.2 us a name.
_PLAIN = re.compile(r"_?[A-Za-z](?:_?[A-Za-z0-9])*_?")
_UNSAFE = re.compile(r"[^A-Za-z0-9_]")
_UNDERSCORES = re.compile(r"__+")


def _safe(wanted: str, reserved: frozenset[str], prefixes: tuple[str, ...]) -> str:
    name = wanted
    if not _PLAIN.fullmatch(name):
        name = _UNDERSCORES.sub("_", _UNSAFE.sub("_", wanted) or "value")
        if name[0].isdigit():
            name = "n" + name
    if name.startswith(prefixes):
        name = "m_" + name
    if name in reserved:
        name += "_"
    if len(name) > MAX_NAME_LENGTH:
        # the hash of the user's spelling: names that share a beginning stay apart
        digest = hashlib.sha1(wanted.encode("utf-8")).hexdigest()[:_HASH_LENGTH]
        name = f"{name[: MAX_NAME_LENGTH - _HASH_LENGTH - 1].rstrip('_')}_{digest}"
    return name


def comment_text(text: str) -> str:
    """Text safe inside a `//` comment: printable ASCII only, and no
    backslash (a trailing one would continue the comment onto the next line)."""
    return "".join(ch if " " <= ch <= "~" and ch != "\\" else "?" for ch in text)
