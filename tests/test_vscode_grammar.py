"""The VS Code TextMate grammar's keywords are the language's: every keyword
of the grammar (matc.syntax.lexer.keywords(), read from mat.lark) is coloured
as one, and nothing else is. (tests/test_node_lists.py does the same for the
node names; the token classes themselves are checked by vscode-tmgrammar-test
on editors/vscode/test/*.test.mat, in tests/test_vscode.py.)"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

from matc.ir.scene import ENVIRONMENT_SOURCES, SETTINGS
from matc.syntax.lexer import keywords

GRAMMAR = Path(__file__).resolve().parent.parent / "editors/vscode/syntaxes/mat.tmLanguage.json"
_LEADING_WORDS = re.compile(r"\\b\(([a-z_|]+)\)")


def _rules(value: object) -> Iterator[dict[str, object]]:
    """Every rule with a `match` regex, nested or not; a begin/end rule (a
    scene's block) as its `begin` regex and captures."""
    if isinstance(value, dict):
        if isinstance(value.get("match"), str):
            yield value
        elif isinstance(value.get("begin"), str):
            yield {"match": value["begin"], "captures": value.get("beginCaptures")}
        for child in value.values():
            yield from _rules(child)
    elif isinstance(value, list):
        for child in value:
            yield from _rules(child)


def _keyword_scope(rule: dict[str, object]) -> bool:
    """Whether the rule's first word is coloured as a keyword (not an operator)."""
    captures = rule.get("captures")
    first = captures.get("1") if isinstance(captures, dict) else None
    name = first.get("name") if isinstance(first, dict) else rule.get("name")
    return isinstance(name, str) and name.startswith("keyword.") and ".operator." not in name


def _coloured_keywords() -> set[str]:
    words: set[str] = set()
    for rule in _rules(json.loads(GRAMMAR.read_text())):
        found = _LEADING_WORDS.match(str(rule["match"]))
        if found is not None and _keyword_scope(rule):
            words.update(found.group(1).split("|"))
    return words


def test_the_vscode_grammar_colours_every_keyword_and_only_keywords() -> None:
    assert _coloured_keywords() == set(keywords())


def test_node_return_and_import_are_keywords() -> None:
    assert {"node", "return", "import"} <= _coloured_keywords()


def _light_rule() -> re.Pattern[str]:
    grammar = json.loads(GRAMMAR.read_text())
    return re.compile(grammar["repository"]["light"]["match"], re.MULTILINE)


def test_scene_is_a_keyword_and_light_is_coloured_only_as_a_scene_statement() -> None:
    assert "scene" in _coloured_keywords()
    light = _light_rule()
    found = light.search("    dynamic light lamp: spot { cone = 30 }")
    assert found is not None and found.groups() == ("dynamic", "light", "lamp", ":", "spot")
    assert light.search("  light a: point {}") is not None
    # a material may bind `light` or `dynamic`: there they are names
    assert light.search("    light = 0.5") is None
    assert light.search("    c = vec3(light) * dynamic") is None


def _repository() -> dict[str, dict[str, object]]:
    repository: dict[str, dict[str, object]] = json.loads(GRAMMAR.read_text())["repository"]
    return repository


def _words(rule: str, index: int) -> set[str]:
    """The alternatives of the rule's `(a|b|c)` group number `index`."""
    match = str(_repository()[rule]["match"])
    return set(re.findall(r"\(([a-z_|]+)\)", match)[index].split("|"))


def test_scene_settings_and_environment_sources_are_the_tables() -> None:
    """The settings a scene writes `NAME = ...` (those that are not the
    grammar's keywords: `output` is coloured as one) and the built-in
    environment sources, as matc.ir.scene lists them."""
    assert _words("scene-setting", 0) == set(SETTINGS) - set(keywords())
    assert _words("environment", -1) == set(ENVIRONMENT_SOURCES)


def test_environment_is_coloured_only_as_a_scene_statement() -> None:
    environment = re.compile(str(_repository()["environment"]["match"]), re.MULTILINE)
    found = environment.search("    dynamic environment: studio { rotation = 30 }")
    assert found is not None and found.groups() == ("dynamic", "environment", ":", "studio")
    assert environment.search('    environment: "sky.hdr"') is not None
    assert environment.search("    environment = 0.5") is None  # a binding of that name
    scene_body = [p["include"] for p in _repository()["scene-body"]["patterns"]]  # type: ignore[attr-defined]
    assert "#environment" in scene_body and "#scene-setting" in scene_body
    body = [p["include"] for p in _repository()["body"]["patterns"]]  # type: ignore[attr-defined]
    assert "#environment" not in body and "#scene-setting" not in body
