"""What the expression writers of every backend (GLSL, WGSL, HLSL) share: an
implementation-table entry's form (a template over the
argument expressions, how tightly the result binds, the guarded helper it
calls) and the precedences of C-like forms, and when an infix operand keeps
its parentheses."""

from __future__ import annotations

from dataclasses import dataclass

from matc.backends.helpers import Helper

# Precedence of the forms: postfix and calls bind tightest.
PREC_ATOM = 100
PREC_UNARY = 30
PREC_PRODUCT = 20
PREC_SUM = 10


@dataclass(frozen=True)
class Implementation:
    template: str  # over the promoted arguments ({helper}: the helper at the node's width)
    precedence: int = PREC_ATOM
    helper: Helper | None = None
    # where the operands are scalars and the target's built-in takes only vectors (dot)
    scalar: Implementation | None = None


def parenthesise(text: str, precedence: int, parent: int, position: int) -> str:
    """Operands of an infix node: left-associative, so a right operand of the same
    precedence keeps its parentheses (float arithmetic is not associative)."""
    if parent == PREC_UNARY:
        return text if precedence > PREC_UNARY else f"({text})"
    if precedence > parent or (precedence == parent and position == 0):
        return text
    return f"({text})"
