"""Signature help: the node call around the cursor and its active parameter.

A lexical scan (comments, strings, parentheses, commas, `name:`) of the
statement text before the cursor, so it works on half-written calls the parser
could not make sense of.
"""

from __future__ import annotations

import re

from lsprotocol import types

from matc.ir.nodes import CALLABLE, PortKind
from matc.syntax.source import Source
from matc_lsp.convert import offset_of

_TOKENS = re.compile(
    r"//[^\r\n]*|/\*.*?(?:\*/|\Z)|\"[^\"\r\n]*(?:\"|(?=[\r\n])|\Z)|[A-Za-z_][A-Za-z0-9_]*|[(),:]|\S",
    re.DOTALL,
)
_MAX_SCAN = 20_000


class _Frame:
    __slots__ = ("callee", "commas", "named")

    def __init__(self, callee: str | None) -> None:
        self.callee = callee
        self.commas = 0
        self.named: str | None = None


def _scan_start(text: str, offset: int) -> int:
    """Where to begin: after the last `{` or `}` before the cursor (calls hold neither)."""
    lo = max(0, offset - _MAX_SCAN)
    brace = max(text.rfind("{", lo, offset), text.rfind("}", lo, offset))
    return brace + 1 if brace >= 0 else lo


def call_at(text: str, offset: int) -> tuple[str, int, str | None] | None:
    """(node name, index of the current argument, name written as `name:`) or None."""
    stack: list[_Frame] = []
    previous = ""
    before_previous = ""
    for match in _TOKENS.finditer(text, _scan_start(text, offset), offset):
        token = match.group()
        if token.startswith(("//", "/*", '"')):
            previous, before_previous = "string", previous
            continue
        if token == "(":
            is_name = bool(re.fullmatch(r"[A-Za-z_]\w*", previous))
            stack.append(_Frame(previous if is_name else None))
        elif token == ")":
            if stack:
                stack.pop()
        elif token == "," and stack:
            stack[-1].commas += 1
            stack[-1].named = None
        elif token == ":" and stack and previous and before_previous in ("(", ","):
            stack[-1].named = previous
        before_previous, previous = previous, token
    for frame in reversed(stack):
        if frame.callee is not None:
            if frame.callee not in CALLABLE:
                return None
            return frame.callee, frame.commas, frame.named
    return None


def string_start(text: str, offset: int) -> int | None:
    """Where the text of the string literal around `offset` begins (just after
    its opening quote), or None when `offset` is not inside a string."""
    last = None
    for match in _TOKENS.finditer(text, _scan_start(text, offset), offset):
        last = match
    if last is None or last.end() != offset:
        return None
    token = last.group()
    closed = len(token) > 1 and token.endswith('"')
    return last.start() + 1 if token.startswith('"') and not closed else None


def signature_help(source: Source, position: types.Position) -> types.SignatureHelp | None:
    offset = offset_of(source, position)
    found = call_at(source.text, offset)
    if found is None:
        return None
    name, index, named = found
    node = CALLABLE[name]
    parameters = []
    labels = []
    for port in node.ports:
        label = port.name + (": path" if port.kind is PortKind.PATH else "")
        if port.default is not None:
            label += f" = {port.default}"
        labels.append(label)
        parameters.append(types.ParameterInformation(label=label, documentation=port.doc or None))
    active = index
    if named is not None:
        names = [p.name for p in node.ports]
        active = names.index(named) if named in names else len(node.ports)
    signature = types.SignatureInformation(
        label=f"{name}({', '.join(labels)})",
        documentation=types.MarkupContent(kind=types.MarkupKind.Markdown, value=node.doc),
        parameters=parameters,
        active_parameter=active if active < len(node.ports) else None,
    )
    return types.SignatureHelp(
        signatures=[signature],
        active_signature=0,
        active_parameter=active if active < len(node.ports) else None,
    )
