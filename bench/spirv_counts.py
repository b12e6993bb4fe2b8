"""What a vulkan shader pair costs, counted in its SPIR-V (bench/leanness.py).

Each stage is compiled by glslang (`glslangValidator -V`, with `-R --amb --aml`
for MaterialX's GLSL 4.00, whose loose uniforms glslang gathers into one
default block) and then optimised by `spirv-opt -O`. Counted:

- instructions: of both stages after `spirv-opt -O` (the module's whole
  instruction stream: types, decorations and code);
- what both stages declare, read from glslang's module before `-O` (what an
  application must provide and bind, used or not): uniforms (each member of a
  block counts once, the same name in both stages once; an array is one
  member), varyings (the vertex stage's outputs), vertex attributes (its
  inputs) and samplers (each texture, combined with its sampler or beside a
  sampler object, counts once; an array counts its length). Built-ins
  (gl_Position, gl_FragCoord) do not count.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import tempfile
from dataclasses import dataclass, field

GLSLANG = "glslangValidator"
SPIRV_OPT = "spirv-opt"
STAGES = (("vertex", "vert"), ("fragment", "frag"))

# SPIR-V opcodes and enumerants read here (the SPIR-V 1.0 specification).
OP_NAME, OP_MEMBER_NAME = 5, 6
OP_TYPE_IMAGE, OP_TYPE_SAMPLER, OP_TYPE_SAMPLED_IMAGE = 25, 26, 27
OP_TYPE_ARRAY, OP_TYPE_STRUCT, OP_TYPE_POINTER = 28, 30, 32
OP_CONSTANT, OP_VARIABLE, OP_DECORATE, OP_MEMBER_DECORATE = 43, 59, 71, 72
DECORATION_BLOCK, DECORATION_BUILTIN = 2, 11
UNIFORM_CONSTANT, INPUT, UNIFORM, OUTPUT, PUSH_CONSTANT = 0, 1, 2, 3, 9
OPAQUE = (OP_TYPE_IMAGE, OP_TYPE_SAMPLED_IMAGE)  # a texture; a bare sampler is its filter


class ToolError(Exception):
    """glslang or spirv-opt is missing or refused a shader."""


@dataclass(frozen=True)
class Counts:
    instructions: int
    uniforms: int
    varyings: int
    attributes: int
    samplers: int

    COLUMNS = ("instructions", "uniforms", "varyings", "attributes", "samplers")

    def values(self) -> tuple[int, ...]:
        return tuple(int(getattr(self, name)) for name in self.COLUMNS)


@dataclass
class Module:
    """The parts of one SPIR-V module that the counts read."""

    instructions: list[tuple[int, list[int]]] = field(default_factory=list)
    names: dict[int, str] = field(default_factory=dict)
    member_names: dict[tuple[int, int], str] = field(default_factory=dict)
    types: dict[int, tuple[int, list[int]]] = field(default_factory=dict)  # id: (op, operands)
    constants: dict[int, int] = field(default_factory=dict)
    blocks: set[int] = field(default_factory=set)
    builtins: set[int] = field(default_factory=set)
    builtin_members: set[tuple[int, int]] = field(default_factory=set)
    variables: list[tuple[int, int, int]] = field(default_factory=list)  # id, pointee, storage


def _string(words: list[int]) -> str:
    raw = struct.pack(f"<{len(words)}I", *words)
    return raw.split(b"\0", 1)[0].decode("utf-8", "replace")


def parse(binary: bytes) -> Module:
    words = struct.unpack(f"<{len(binary) // 4}I", binary)
    if not words or words[0] != 0x07230203:
        raise ToolError("not a little-endian SPIR-V module")
    module = Module()
    at = 5  # the header: magic, version, generator, bound, schema
    while at < len(words):
        count, op = words[at] >> 16, words[at] & 0xFFFF
        operands = list(words[at + 1 : at + count])
        module.instructions.append((op, operands))
        _read(module, op, operands)
        at += max(count, 1)
    return module


def _read(module: Module, op: int, operands: list[int]) -> None:
    if op == OP_NAME:
        module.names[operands[0]] = _string(operands[1:])
    elif op == OP_MEMBER_NAME:
        module.member_names[(operands[0], operands[1])] = _string(operands[2:])
    elif op in (*OPAQUE, OP_TYPE_SAMPLER, OP_TYPE_ARRAY, OP_TYPE_STRUCT, OP_TYPE_POINTER):
        module.types[operands[0]] = (op, operands[1:])
    elif op == OP_CONSTANT:
        module.constants[operands[1]] = operands[2]
    elif op == OP_DECORATE and operands[1] == DECORATION_BLOCK:
        module.blocks.add(operands[0])
    elif op == OP_DECORATE and operands[1] == DECORATION_BUILTIN:
        module.builtins.add(operands[0])
    elif op == OP_MEMBER_DECORATE and operands[2] == DECORATION_BUILTIN:
        module.builtin_members.add((operands[0], operands[1]))
    elif op == OP_VARIABLE:
        pointer = module.types.get(operands[0])
        pointee = pointer[1][1] if pointer is not None and pointer[0] == OP_TYPE_POINTER else -1
        module.variables.append((operands[1], pointee, operands[2]))


def declared(module: Module, storage: tuple[int, ...]) -> list[str]:
    """The names a stage declares in these storage classes: a block's members
    (built-ins left out), else the variable; opaque types left out."""
    found: list[str] = []
    for variable, pointee, where in module.variables:
        if where not in storage or variable in module.builtins:
            continue
        kind, operands = module.types.get(pointee, (0, []))
        if kind in (*OPAQUE, OP_TYPE_SAMPLER) or _element(module, pointee)[0] in OPAQUE:
            continue
        name = module.names.get(variable) or module.names.get(pointee, f"%{variable}")
        if kind == OP_TYPE_STRUCT and pointee in module.blocks:
            block = module.names.get(pointee, name)
            found += [
                f"{block}.{module.member_names.get((pointee, k), str(k))}"
                for k in range(len(operands))
                if (pointee, k) not in module.builtin_members
            ]
        else:
            found.append(name)
    return found


def _element(module: Module, type_id: int) -> tuple[int, int]:
    """An array's element kind and how many there are (1 for a non-array)."""
    kind, operands = module.types.get(type_id, (0, []))
    length = 1
    while kind == OP_TYPE_ARRAY:
        length *= module.constants.get(operands[1], 1)
        kind, operands = module.types.get(operands[0], (0, []))
    return kind, length


def textures(module: Module) -> dict[str, int]:
    """Each texture variable's name and how many textures it holds."""
    found: dict[str, int] = {}
    for variable, pointee, where in module.variables:
        kind, length = _element(module, pointee)
        if where == UNIFORM_CONSTANT and kind in OPAQUE:
            found[module.names.get(variable, f"%{variable}")] = length
    return found


@dataclass
class Compiler:
    """glslang and spirv-opt, each shader text compiled once (a row's variants
    often share a stage)."""

    glslang: str = field(default_factory=lambda: _tool(GLSLANG, "glslang-tools"))
    optimiser: str = field(default_factory=lambda: _tool(SPIRV_OPT, "spirv-tools"))
    _done: dict[tuple[str, str, bool], tuple[Module, Module]] = field(default_factory=dict)

    def stage(self, text: str, extension: str, relaxed: bool) -> tuple[Module, Module]:
        """The stage's module as glslang wrote it and after `spirv-opt -O`."""
        key = (text, extension, relaxed)
        if key not in self._done:
            self._done[key] = self._compile(text, extension, relaxed)
        return self._done[key]

    def _compile(self, text: str, extension: str, relaxed: bool) -> tuple[Module, Module]:
        with tempfile.TemporaryDirectory(prefix="matc-leanness-") as folder:
            source = os.path.join(folder, f"shader.{extension}")
            raw, optimised = os.path.join(folder, "raw.spv"), os.path.join(folder, "opt.spv")
            with open(source, "w", encoding="utf-8") as file:
                file.write(text)
            loose = ["-R", "--amb", "--aml"] if relaxed else []
            _run([self.glslang, "-V", *loose, "--target-env", "vulkan1.0", "-o", raw, source])
            _run([self.optimiser, "-O", raw, "-o", optimised])
            return _read_module(raw), _read_module(optimised)

    def counts(self, vertex: str, fragment: str, relaxed: bool = False) -> Counts:
        """The counts of one vertex and fragment shader pair (see the module docstring)."""
        vert_raw, vert_opt = self.stage(vertex, "vert", relaxed)
        frag_raw, frag_opt = self.stage(fragment, "frag", relaxed)
        storage = (UNIFORM, PUSH_CONSTANT, UNIFORM_CONSTANT)
        uniforms = {*declared(vert_raw, storage), *declared(frag_raw, storage)}
        samplers = {**textures(vert_raw), **textures(frag_raw)}
        return Counts(
            len(vert_opt.instructions) + len(frag_opt.instructions),
            len(uniforms),
            len(declared(vert_raw, (OUTPUT,))),
            len(declared(vert_raw, (INPUT,))),
            sum(samplers.values()),
        )


def _tool(name: str, package: str) -> str:
    found = shutil.which(name)
    if found is None:
        raise ToolError(f"{name} is not on PATH (Debian package {package}; scripts/setup.sh)")
    return found


def _run(command: list[str]) -> None:
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ToolError(f"{os.path.basename(command[0])} failed: {done.stdout}{done.stderr}")


def _read_module(path: str) -> Module:
    with open(path, "rb") as file:
        return parse(file.read())
