"""The structural node kinds: the ops the language builds from literals, names
and syntax (a number, a param, `.rgb`, `vecN(...)`) and the sources whose value
comes from outside (a texture, the texture coordinates). Every stage names them
through these constants, so a kind is spelled in one place; the node library
(matc.ir.nodes) gives each of them its entry beside the math nodes.
"""

from __future__ import annotations

CONST = "const"
PARAM = "param"
SWIZZLE = "swizzle"
TEXTURE = "texture"
TEXCOORD = "texcoord"
# A value at a custom node's typed port (or result), promoted to its width. For
# a generic (`any`) port its other arguments are the call's other generic
# arguments, read only for the width (the widest): the promotion pass
# (matc.passes.promote) drops them and every promote that changes nothing.
PROMOTE = "promote"

VECTOR_WIDTHS = (2, 3, 4)


def vector(width: int) -> str:
    """The vector constructor that builds a value of `width` components."""
    return f"vec{width}"


VECTORS = tuple(vector(n) for n in VECTOR_WIDTHS)  # the vector constructors
