"""fmt's printer takes the operators' precedence from the grammar (the one
place it is written), and prints the fewest parentheses that keep the tree."""

from __future__ import annotations

import pytest

from matc.syntax import tree as ast
from matc.syntax.parser import parse
from matc.syntax.printer import _levels, expression
from matc.syntax.source import Source


def test_levels_follow_the_grammar() -> None:
    levels = _levels()
    assert levels["add"] == levels["subtract"] < levels["multiply"] == levels["divide"]
    assert levels["divide"] < levels["negate"] < levels["atom"]


@pytest.mark.parametrize(
    ("text", "printed"),
    [
        ("(a + b) * c", "(a + b) * c"),
        ("a + (b * c)", "a + b * c"),
        ("a - (b - c)", "a - (b - c)"),
        ("(a - b) - c", "a - b - c"),
        ("-(a * b)", "-(a * b)"),
        ("(-a) * b", "-a * b"),
        ("-(-a)", "-(-a)"),
        ("(a + b).r", "(a + b).r"),
        ("(-a).r", "(-a).r"),
        ("a / (b / c)", "a / (b / c)"),
    ],
)
def test_fewest_parentheses(text: str, printed: str) -> None:
    source = Source("p.mat", f"material M {{\n    v = {text}\n    output {{ color = v }}\n}}\n")
    parsed = parse(source)
    assert not parsed.diagnostics
    binding = parsed.tree.materials[0].statements[0]
    assert isinstance(binding, ast.Binding)
    assert expression(binding.value) == printed
