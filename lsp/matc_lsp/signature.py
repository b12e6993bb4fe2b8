"""Signature help: the node call around the cursor and its active parameter.

A lexical scan (comments, strings, parentheses, commas, `name:`) of the
statement text before the cursor, so it works on half-written calls the parser
could not make sense of.
"""

from __future__ import annotations

import re
from collections.abc import Container
from dataclasses import dataclass

from lsprotocol import types

from matc.driver import Analysis
from matc.ir.nodes import CALLABLE, PortKind
from matc_lsp import custom_nodes
from matc_lsp.convert import offset_of

_TOKENS = re.compile(
    r"//[^\r\n]*|/\*.*?(?:\*/|\Z)|\"[^\"\r\n]*(?:\"|(?=[\r\n])|\Z)|[A-Za-z_][A-Za-z0-9_]*|[(),:]|\S",
    re.DOTALL,
)
# How far back a call is looked for (~100 lines). A completion scans it three
# times (strings, keywords, named arguments): at 20,000 characters that was
# ~5 ms of a 10,000-node file's completion; a call written over more lines
# than this gets no signature help.
_MAX_SCAN = 4_000
_NAME = re.compile(r"[A-Za-z_]\w*")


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


def call_at(
    text: str, offset: int, known: Container[str] = CALLABLE
) -> tuple[str, int, str | None] | None:
    """(node name, index of the current argument, name written as `name:`) or
    None; the innermost call of a `known` node (the built-ins by default)."""
    stack: list[_Frame] = []
    previous = ""
    before_previous = ""
    for match in _TOKENS.finditer(text, _scan_start(text, offset), offset):
        token = match.group()
        if token.startswith(("//", "/*", '"')):
            previous, before_previous = "string", previous
            continue
        if token == "(":
            is_name = bool(_NAME.fullmatch(previous))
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
            if frame.callee not in known:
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


@dataclass(frozen=True)
class PortInfo:
    name: str
    label: str  # as signature help shows it: `amount: float = 0.5`
    doc: str | None
    default: str | None  # as written, for completion's detail


@dataclass(frozen=True)
class CallAt:
    """The node call around the cursor: which node, its ports and doc, and the
    argument being written (its index, or the name written as `name:`)."""

    name: str
    ports: list[PortInfo]
    doc: str
    index: int
    named: str | None


def call_around(analysis: Analysis, offset: int) -> CallAt | None:
    """The innermost call of a built-in or custom node around `offset`."""
    custom = custom_nodes.scope(analysis)
    found = call_at(analysis.source.text, offset, _Known(custom))
    if found is None:
        return None
    name, index, named = found
    if name in CALLABLE:
        return CallAt(name, _builtin_ports(name), CALLABLE[name].doc, index, named)
    node = custom[name]
    labels = custom_nodes.port_labels(analysis, node.definition)
    ports = [
        PortInfo(p.name, label, None, label.split(" = ", 1)[1] if " = " in label else None)
        for p, label in zip(node.ports, labels, strict=True)
    ]
    return CallAt(name, ports, custom_nodes.node_doc(analysis, node), index, named)


def signature_help(analysis: Analysis, position: types.Position) -> types.SignatureHelp | None:
    """The built-in or custom node called around the cursor, its ports and the active one."""
    call = call_around(analysis, offset_of(analysis.source, position))
    if call is None:
        return None
    names = [p.name for p in call.ports]
    active = call.index
    if call.named is not None:
        active = names.index(call.named) if call.named in names else len(names)
    return _help(call, active)


class _Known:
    """The built-in nodes and the document's custom ones."""

    def __init__(self, custom: Container[str]) -> None:
        self.custom = custom

    def __contains__(self, name: object) -> bool:
        return name in CALLABLE or name in self.custom


def _builtin_ports(name: str) -> list[PortInfo]:
    out = []
    for port in CALLABLE[name].ports:
        label = port.name + (": path" if port.kind is PortKind.PATH else "")
        if port.default is not None:
            label += f" = {port.default}"
        default = f"{port.default}" if port.default else None
        out.append(PortInfo(port.name, label, port.doc or None, default))
    return out


def _help(call: CallAt, active: int) -> types.SignatureHelp:
    parameters = [
        types.ParameterInformation(label=p.label, documentation=p.doc) for p in call.ports
    ]
    current = active if active < len(call.ports) else None
    signature = types.SignatureInformation(
        label=f"{call.name}({', '.join(p.label for p in call.ports)})",
        documentation=types.MarkupContent(kind=types.MarkupKind.Markdown, value=call.doc),
        parameters=parameters,
        active_parameter=current,
    )
    return types.SignatureHelp(signatures=[signature], active_signature=0, active_parameter=current)
