"""Completion of the language's own words: keywords where a statement begins,
the values of the `shading` and `blend` settings, a param's type, and the named
arguments of the node call around the cursor.

Each is decided from the text just before the cursor (and, for "inside a
material", the parse tree), so a half-written line still gets them.
"""

from __future__ import annotations

import re

from lsprotocol import types

from matc.driver import Analysis
from matc.ir.scene import LIGHT_KINDS
from matc.ir.shading import BLEND_MODES, DEFAULT_BLEND, DEFAULT_SHADING, SHADING_MODELS
from matc.ir.types import TYPE_NAMES
from matc.syntax import tree as ast
from matc.syntax.lexer import ITEM_KEYWORDS, keywords
from matc.syntax.unparse import number_text
from matc_lsp.signature import call_around, call_at

_SETTING = re.compile(r"(?:^|[\s{])(shading|blend)[ \t]+(\w*)$")
_PARAM_TYPE = re.compile(r"(?:^|[\s{])param[ \t]+\w+[ \t]*:[ \t]*(\w*)$")
_STATEMENT_START = re.compile(r"(?:^|[\r\n{])[ \t]*\w*$")

# The grammar's keywords (matc_grammar/mat.lark, through the lexer) are the
# words offered; this adds a snippet and what each is. A keyword the grammar
# gains later is offered plainly until it has an entry here.
_SNIPPETS = {
    "shading": ("shading ${1|" + ",".join(SHADING_MODELS) + "|}", "the lighting model"),
    "blend": ("blend ${1|" + ",".join(BLEND_MODES) + "|}", "how the surface covers what is behind"),
    "param": ("param ${1:name}: ${2|float,vec2,vec3,vec4|} = ${3:0}", "a uniform with a default"),
    "output": ("output {\n    $0\n}", "the main node: the shading model's fields"),
    "material": (
        "material ${1:Name} {\n    output {\n        color = $0\n    }\n}",
        "a material: its nodes and its output",
    ),
    "node": (
        "node ${1:Name}(${2:x}: ${3|float,vec2,vec3,vec4,any|}) -> ${4|float,vec2,vec3,vec4,any|} {"
        "\n    return $0\n}",
        "a custom node: ports, a body and its result",
    ),
    "scene": (
        "scene ${1:Name} {\n    light ${2:sun}: ${3|" + ",".join(LIGHT_KINDS) + "|} { $0 }\n}",
        "a scene: the lights, ambient, camera, mesh and output a shader is specialised to",
    ),
    "import": ('import "${1:std/color.mat}"', "the nodes of another file"),
    "return": ("return $0", "a custom node's result"),
}
_ITEM_WORDS = frozenset(k.lower() for k in ITEM_KEYWORDS)  # what begins a file's item
_NODE_WORDS = frozenset({"return"})  # the only keyword that begins a statement of a node


def _keyword_item(word: str) -> types.CompletionItem:
    snippet, detail = _SNIPPETS.get(word, (word, "keyword"))
    return _keyword(word, snippet, detail)


def _ordered(words: frozenset[str]) -> list[str]:
    """In _SNIPPETS' order, then any other the grammar has gained."""
    return [w for w in _SNIPPETS if w in words] + sorted(words - _SNIPPETS.keys())


def _material_keywords() -> list[str]:
    """The keywords that begin a statement inside a material."""
    return _ordered(keywords() - _ITEM_WORDS - _NODE_WORDS)


def _keyword(label: str, snippet: str, detail: str) -> types.CompletionItem:
    return types.CompletionItem(
        label=label,
        kind=types.CompletionItemKind.Keyword,
        detail=detail,
        insert_text=snippet,
        insert_text_format=types.InsertTextFormat.Snippet,
    )


def _value(label: str, detail: str, snippet: str | None = None) -> types.CompletionItem:
    return types.CompletionItem(
        label=label,
        kind=types.CompletionItemKind.EnumMember,
        detail=detail,
        insert_text=snippet,
        insert_text_format=types.InsertTextFormat.Snippet if snippet else None,
    )


def last_line(before: str) -> str:
    """The text before the cursor on its line: all that the patterns above can
    match (each ends at the cursor and holds no line break; `^` stands for the
    break), without searching a 10,000-line file from its start."""
    return before[max(before.rfind("\n"), before.rfind("\r")) + 1 :]


def setting_values(before: str) -> list[types.CompletionItem] | None:
    """After `shading ` / `blend ` / `param x: `: only the words that fit there."""
    line = last_line(before)
    found = _SETTING.search(line)
    if found is not None and found.group(1) == "shading":
        return [
            _value(name, model.doc + (" (the default)" if name == DEFAULT_SHADING else ""))
            for name, model in SHADING_MODELS.items()
        ]
    if found is not None:
        items = []
        for name, (cutoff, default) in BLEND_MODES.items():
            detail = "the default" if name == DEFAULT_BLEND else "blend mode"
            snippet = f"{name}(${{1:{number_text(default)}}})" if cutoff else None
            items.append(_value(name, f"{detail}; a cutoff" if cutoff else detail, snippet))
        return items
    typed = _PARAM_TYPE.search(line)
    if typed is not None:
        return [
            types.CompletionItem(label=name, kind=types.CompletionItemKind.TypeParameter)
            for name in TYPE_NAMES.values()
        ]
    return None


def statement_keywords(tree: ast.File, before: str, offset: int) -> list[types.CompletionItem]:
    """Where a statement may begin: `material`, `node` and `import` outside every
    block, `shading`, `blend`, `param`, `output` inside a material and `return`
    inside a node."""
    if not _STATEMENT_START.search(last_line(before)) or call_at(before, len(before)) is not None:
        return []
    if any(m.span.start < offset <= m.span.end for m in tree.materials):
        return [_keyword_item(word) for word in _material_keywords()]
    if any(n.span.start < offset <= n.span.end for n in tree.nodes):
        return [_keyword_item(word) for word in _ordered(_NODE_WORDS)]
    return [_keyword_item(word) for word in _ordered(_ITEM_WORDS)]


def named_arguments(analysis: Analysis, offset: int) -> list[types.CompletionItem]:
    """Inside a node call (built-in or custom): each port not yet written, as
    `name: ` (first in the list)."""
    call = call_around(analysis, offset)
    if call is None:
        return []
    written = _written_names(analysis.source.text, offset)
    return [
        types.CompletionItem(
            label=f"{port.name}:",
            kind=types.CompletionItemKind.Property,
            detail=f"{call.name}'s {port.name}"
            + (f" (default {port.default})" if port.default else ""),
            documentation=port.doc,
            insert_text=f"{port.name}: ",
            sort_text=f"0{index}",
        )
        for index, port in enumerate(call.ports)
        if port.name not in written
    ]


def _written_names(text: str, offset: int) -> set[str]:
    """The `name:` arguments already in the innermost open call before the cursor."""
    depth = 0
    start = offset
    while start > 0:
        start -= 1
        char = text[start]
        if char == ")":
            depth += 1
        elif char == "(":
            if depth == 0:
                break
            depth -= 1
        elif char in "{}":
            break
    return set(re.findall(r"(?:^|[(,])\s*([A-Za-z_]\w*)\s*:", text[start:offset]))
