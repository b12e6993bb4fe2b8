"""How far `.mat` covers MaterialX's node definitions, one definition at a
time: the mapping (materialx_names) applied to the definition's typed inputs
and outputs against what the language offers now (library.signatures()).

    cover(ND_add_color3FA: in1 color3, in2 float -> color3)  ->  COVERED by add
    cover(ND_screen_color3: fg, bg, mix -> color3)  ->  PARTLY (mix at its default)
    cover(ND_add_integer)  ->  NOT_COVERED: matc has no integer type

The definitions come from MaterialX (bench/materialx_coverage.py reads them),
as plain data, so this module needs no MaterialX package.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum

from matc.interop.library import GENERIC, PATH, Origin, Signature
from matc.interop.materialx_names import (
    BY_MATERIALX,
    NOT_BY_POSITION,
    WIDTHS,
    Construct,
    Name,
)
from matc.ir.types import type_name

# The categories: MaterialX's nodegroups, procedural2d and 3d as one.
CATEGORIES = (
    "math",
    "adjustment",
    "compositing",
    "conditional",
    "channel",
    "procedural",
    "geometric",
    "application",
    "texture",
)

# MaterialX's value types as widths (the one table import and export read), and
# a file name as the texture node's path port.
_WIDTHS = {**WIDTHS, "filename": PATH}


def category(nodegroup: str) -> str:
    """procedural2d and procedural3d are procedural; texture2d and 3d texture."""
    return re.sub(r"[23]d$", "", nodegroup)


class Status(Enum):
    COVERED = "covered"
    PARTLY = "partly"  # covered with some inputs at MaterialX's default only
    NOT_COVERED = "not covered"
    OUT_OF_SCOPE = "out of scope"  # matrix-typed


@dataclass(frozen=True)
class Input:
    name: str
    type: str
    uniform: bool = False


@dataclass(frozen=True)
class Definition:
    """A MaterialX nodedef as data."""

    name: str  # ND_add_color3
    node: str  # add
    group: str  # MaterialX's nodegroup
    inputs: tuple[Input, ...]
    outputs: tuple[tuple[str, str], ...]  # (name, type)

    @property
    def matrix(self) -> bool:
        types = [i.type for i in self.inputs] + [t for _, t in self.outputs]
        return any(t.startswith("matrix") for t in types)


@dataclass(frozen=True)
class Coverage:
    status: Status
    by: str = ""  # what covers it: `primitive add (+)`, `std/math.mat remap`, a construct
    why: str = ""  # what is missing, for PARTLY and NOT_COVERED


def cover(definition: Definition, library: dict[str, Signature]) -> Coverage:
    if definition.matrix:
        return Coverage(Status.OUT_OF_SCOPE, why="matrix-typed")
    name = mapping(definition, library)
    if name is None:
        why = NOT_BY_POSITION.get(definition.node, "no node or construct in .mat yet")
        return Coverage(Status.NOT_COVERED, why=why)
    if name.construct is not None:
        return _judge(name.construct.value, _construct_problems(definition, name), [])
    signature = library[name.matc]
    problems, defaults = _port_problems(definition, name, signature)
    return _judge(_by(signature), problems, defaults)


def mapping(definition: Definition, library: dict[str, Signature]) -> Name | None:
    """The table's entry, or a same-named matc node whose ports pair with the
    definition's inputs (materialx_names says how)."""
    listed = BY_MATERIALX.get(definition.node)
    if listed is not None:
        return listed if listed.construct or listed.matc in library else None
    same = library.get(definition.node)
    if same is None or definition.node in NOT_BY_POSITION:
        return None
    inputs = [i.name for i in definition.inputs]
    ports = [p for p, _ in same.ports]
    if sorted(inputs) == sorted(ports):
        return Name(definition.node, same.name, tuple((i, i) for i in inputs))
    if len(inputs) == len(ports) and all(i.startswith("in") for i in inputs):
        return Name(definition.node, same.name, tuple(zip(inputs, ports, strict=True)))
    return None


def _by(signature: Signature) -> str:
    if signature.origin is Origin.STD:
        return f"{signature.file} {signature.name}"
    return f"primitive {signature.name}"


def _judge(by: str, problems: list[str], defaults: list[str]) -> Coverage:
    if problems:
        return Coverage(Status.NOT_COVERED, by, "; ".join(dict.fromkeys(problems)))
    if defaults:
        return Coverage(Status.PARTLY, by, "only at MaterialX's default: " + ", ".join(defaults))
    return Coverage(Status.COVERED, by)


def _width(type_: str) -> int | None:
    return _WIDTHS.get(type_)


def _port_problems(
    definition: Definition, name: Name, signature: Signature
) -> tuple[list[str], list[str]]:
    """What keeps `signature` from computing the definition, and the inputs it
    takes at MaterialX's default only."""
    ports = dict(name.ports)
    problems: list[str] = []
    defaults = [
        i.name for i in definition.inputs if i.name not in ports and i.name in name.at_default
    ]
    operand = 1
    for item in definition.inputs:
        if item.name in ports:
            port = ports[item.name]
            problems += _input_problem(item, port, signature.port_width(port))
            width = _width(item.type) or 1
            operand = max(operand, width) if signature.port_width(port) == GENERIC else operand
        elif item.name not in name.at_default and item.name not in name.options:
            problems.append(f"no port for {item.name}")  # (options: the texture's, T)
    problems += _output_problem(definition, signature.result or operand, signature.result)
    return problems, defaults


def _input_problem(item: Input, port: str, port_width: int | None) -> list[str]:
    width = _width(item.type)
    if width is None:
        return [_no_type(item.type)]
    if port_width is None:
        return [f"the mapping names a port {port} the node lacks"]
    if (port_width == PATH) != (width == PATH):
        return [f"{item.name} is {item.type}, {port} a {_type_text(port_width)}"]
    if port_width not in (GENERIC, PATH) and width not in (1, port_width):
        return [f"{item.name} is {item.type}, {port} a {_type_text(port_width)}"]
    return []


def _output_problem(definition: Definition, result: int, declared: int) -> list[str]:
    if len(definition.outputs) != 1:
        return ["several outputs"]
    _, type_ = definition.outputs[0]
    width = _width(type_)
    if width is None or width == PATH:
        return [_no_type(type_)]
    # A float result promotes where it is used; a wider fixed one is cut by a swizzle.
    if result in (width, 1) or (declared != GENERIC and result > width):
        return []
    return [f"gives a {_type_text(result)}, MaterialX a {type_}"]


def _no_type(type_: str) -> str:
    return f".mat has no {type_} type"


def _type_text(width: int) -> str:
    return {GENERIC: "any", PATH: "path"}.get(width) or type_name(width)


def _construct_problems(definition: Definition, name: Name) -> list[str]:
    ports = dict(name.ports)
    problems = [
        _no_type(i.type)
        for i in definition.inputs
        if i.name in ports and _width(i.type) in (None, PATH)
    ]
    problems += [
        f"{i.name} is not uniform: a swizzle's components are fixed"
        for i in definition.inputs
        if i.name in name.spelled and not i.uniform
    ]
    problems += [
        f"no port for {i.name}"
        for i in definition.inputs
        if i.name not in ports and i.name not in name.spelled
    ]
    outputs = [_width(t) for _, t in definition.outputs]
    problems += [_no_type(t) for _, t in definition.outputs if _width(t) in (None, PATH)]
    if problems:
        return problems
    widths = [_width(i.type) or 0 for i in definition.inputs if i.name in ports]
    return _shape_problem(name.construct, widths, [w or 0 for w in outputs])


def _shape_problem(construct: Construct | None, inputs: list[int], outputs: list[int]) -> list[str]:
    if construct is Construct.LITERAL and outputs != inputs:
        return ["the value's width is not the output's"]
    if construct is Construct.CONSTRUCTOR and outputs != [sum(inputs)]:
        return ["the inputs' widths do not add up to the output's"]
    if construct is Construct.SWIZZLE and (
        any(w != 1 for w in outputs) or len(outputs) > inputs[0]
    ):
        return ["not components of the input"]
    return []
