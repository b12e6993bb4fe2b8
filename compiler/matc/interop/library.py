"""What `.mat` offers a node of another system: each callable primitive of the
node table (matc.ir.nodes) and each node of the standard library (std/*.mat,
read through the compiler as a file importing all of them would see them), as
a `Signature`: its value ports and its result's width.

    signatures()["clamp"]  ->  Signature("clamp", PRIMITIVE, (x: any, min: any, max: any) -> any)
    signatures()["luminance"]  ->  Signature("luminance", STD, (c: vec3) -> float, "std/color.mat")
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from matc.driver import analyse
from matc.imports import STD_PREFIX, std_directory
from matc.ir import nodes
from matc.ir.types import type_name
from matc.resolve.custom import CustomNode, custom_scopes
from matc.syntax.source import Source

GENERIC = 0  # a port (or result) as wide as the call's widest generic argument
PATH = -1  # a port that takes a file path


class Origin(Enum):
    PRIMITIVE = "primitive"  # a node of the node table
    STD = "std"  # a custom node of the standard library


@dataclass(frozen=True)
class Signature:
    name: str
    origin: Origin
    ports: tuple[tuple[str, int], ...]  # (name, width; GENERIC or PATH)
    result: int  # GENERIC: the operand width
    file: str = ""  # a std node's import path: std/math.mat

    def port_width(self, port: str) -> int | None:
        return dict(self.ports).get(port)

    def text(self) -> str:
        """`name(port: type, ...) -> type`, the language's spelling."""
        ports = ", ".join(f"{n}: {_type_text(w)}" for n, w in self.ports)
        return f"{self.name}({ports}) -> {_type_text(self.result)}"


def _type_text(width: int) -> str:
    return {GENERIC: "any", PATH: "path"}.get(width) or type_name(width)


def _primitive(node: nodes.NodeDef) -> Signature:
    ports = tuple((p.name, _port_width(p)) for p in node.ports)
    return Signature(node.name, Origin.PRIMITIVE, ports, node.shape.width)  # 0: GENERIC


def _port_width(port: nodes.Port) -> int:
    if port.kind is nodes.PortKind.PATH:
        return PATH
    return port.width if port.kind is nodes.PortKind.FIXED else GENERIC


def std_files() -> tuple[str, ...]:
    """Every file of the standard library, as an import names it."""
    return tuple(STD_PREFIX + p.name for p in sorted(Path(std_directory()).glob("*.mat")))


def _std_nodes() -> list[tuple[str, CustomNode]]:
    """Each std node with its file's import path, from a program that imports
    every std file (so the compiler, not a second reader, says what they hold)."""
    text = "".join(f'import "{path}"\n' for path in std_files())
    program = analyse(Source("<std>", text)).program
    assert program is not None  # analyse always loads the program
    scope = custom_scopes(program).of(0)
    by_key = {_real(path): path for path in std_files()}
    return [(by_key.get(program.files[n.file].key, ""), n) for n in scope.values()]


def _real(import_path: str) -> str:
    return os.path.realpath(os.path.join(std_directory(), import_path.removeprefix(STD_PREFIX)))


def _std(path: str, node: CustomNode) -> Signature:
    ports = tuple((p.name, p.width) for p in node.ports)
    return Signature(node.name, Origin.STD, ports, node.outputs[0][1], path)


def signatures() -> dict[str, Signature]:
    """Every name a `.mat` file can call for a value: primitives, then std nodes."""
    found = {n.name: _primitive(n) for n in nodes.NODES if n.callable and not n.arity_variadic}
    for path, node in _std_nodes():
        if node.single:  # a node of several outputs is no one value (none maps to one yet)
            found.setdefault(node.name, _std(path, node))
    return found
