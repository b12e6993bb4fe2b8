"""The hand-kept lists of nodes (the VS Code grammar, the README) are the node table's."""

from __future__ import annotations

import json
import re
from pathlib import Path

from matc.ir.nodes import CALLABLE

ROOT = Path(__file__).resolve().parent.parent


def _patterns(rule: object) -> list[str]:
    """Every `match` regex in a TextMate grammar, nested or not."""
    if isinstance(rule, dict):
        found = [rule["match"]] if isinstance(rule.get("match"), str) else []
        return found + [p for value in rule.values() for p in _patterns(value)]
    if isinstance(rule, list):
        return [p for value in rule for p in _patterns(value)]
    return []


def test_the_vscode_grammar_colours_every_node_and_only_nodes() -> None:
    grammar = json.loads((ROOT / "editors/vscode/syntaxes/mat.tmLanguage.json").read_text())
    calls = [p for p in _patterns(grammar) if p.endswith(r"(?=\s*\()")]
    (call,) = calls  # the one rule for a node call
    words = re.fullmatch(r"\\b\((.*)\)\\b\(\?=\\s\*\\\(\)", call)
    assert words is not None, call
    assert sorted(words.group(1).split("|")) == sorted(CALLABLE)


def test_the_readme_lists_every_node() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    listed = re.search(r"\*\*Nodes\*\*: `([^`]*)`", readme)
    assert listed is not None
    assert sorted(listed.group(1).split()) == sorted(CALLABLE)
