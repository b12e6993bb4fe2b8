"""The syntax tree: what the parser returns, with a span on every node.

The tree keeps what the formatter needs to print the text back (operator sugar,
number spellings, statement order, comments); it knows nothing of types.
Structural equality ignores spans (`same_tree`), so print -> parse round trips
can be compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from matc.quick_init import quick_init
from matc.syntax.source import NO_SPAN, Span


def _span() -> Span:
    return field(default=NO_SPAN, compare=False, repr=False)


@quick_init
@dataclass(frozen=True, slots=True)
class Ident:
    text: str
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Number:
    text: str  # as written, so the formatter keeps `1e-3` as `1e-3`
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class HexColor:
    text: str  # with the leading '#'
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class String:
    value: str  # without the quotes
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Name:
    """A reference to a binding or a param."""

    ident: Ident
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Argument:
    name: Ident | None
    value: Expr
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Call:
    """A node call; `operator` is set when it was written as infix/prefix sugar."""

    callee: Ident
    args: tuple[Argument, ...]
    operator: str | None = None
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Component:
    """`.r`, `.xy`, `.rgb`, ...: a component output port of a value."""

    base: Expr
    components: Ident
    span: Span = _span()


Expr = Number | HexColor | String | Name | Call | Component


@quick_init
@dataclass(frozen=True, slots=True)
class Shading:
    model: Ident
    span: Span = _span()
    options: tuple[Ident, ...] = ()  # `shading pbr(aces, srgb)`: the output stage


@quick_init
@dataclass(frozen=True, slots=True)
class Blend:
    mode: Ident
    args: tuple[Expr, ...] | None  # None: no parentheses were written
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Param:
    name: Ident
    type: Ident
    default: Expr | None
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Binding:
    name: Ident
    value: Expr
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Field:
    name: Ident
    value: Expr
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Output:
    fields: tuple[Field, ...]
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Return:
    """`return expr` (a node with one result) or `return { name = expr ... }`
    (a node with named outputs): exactly one of `value` and `fields` is set."""

    value: Expr | None
    fields: tuple[Field, ...] | None
    span: Span = _span()


Statement = Shading | Blend | Param | Binding | Output | Return


@quick_init
@dataclass(frozen=True, slots=True)
class Material:
    name: Ident
    statements: tuple[Statement, ...]
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class Port:
    """A custom node's input: `name: type` with an optional default."""

    name: Ident
    type: Ident  # float, vec2, vec3, vec4, or `any` (a generic port)
    default: Expr | None
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class NodeOutput:
    """One of a custom node's named outputs: `name: type`."""

    name: Ident
    type: Ident
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class NodeDef:
    """`node Name(ports) -> type { ... }`, or `-> (name: type, ...)` for named
    outputs (then `result` is None). `doc` is the `///` comment lines above it,
    without the slashes (attached after parsing: the parsers see no comments)."""

    name: Ident
    ports: tuple[Port, ...]
    result: Ident | None
    outputs: tuple[NodeOutput, ...]
    statements: tuple[Statement, ...]
    span: Span = _span()
    doc: str = ""


@quick_init
@dataclass(frozen=True, slots=True)
class Import:
    """`import "path.mat"`: the nodes of another file."""

    path: String
    span: Span = _span()


@quick_init
@dataclass(frozen=True, slots=True)
class SceneLight:
    """`light NAME: KIND { field = value, ... }` in a scene, and the one
    statement of the same shape, `environment: SOURCE { ... }`. `words` are the
    names before NAME (`light`, or `dynamic light`; none or `dynamic` before
    `environment`): they are names, not keywords, so resolve checks them and
    tells the two apart (a material may bind `light` or `environment`). `kind`
    is a name, or for the environment a file (a String). The braces may be left
    out where there are no fields: then the span ends at `kind`."""

    words: tuple[Ident, ...]
    name: Ident
    kind: Ident | String
    fields: tuple[Field, ...]
    span: Span = _span()

    @property
    def braces(self) -> bool:
        """Whether `{ ... }` was written (the printer keeps what was)."""
        return self.span.end > self.kind.span.end


# A scene's settings (`ambient = 0.05`, `camera = orthographic`) are Fields.
SceneStatement = SceneLight | Field


@quick_init
@dataclass(frozen=True, slots=True)
class Scene:
    """`scene NAME { ... }`: lights and settings (matc.resolve.scene reads them)."""

    name: Ident
    statements: tuple[SceneStatement, ...]
    span: Span = _span()


Item = Material | NodeDef | Scene | Import


@quick_init
@dataclass(frozen=True, slots=True)
class Comment:
    text: str  # including `//` or `/* */`
    span: Span


@quick_init
@dataclass(frozen=True, slots=True)
class File:
    items: tuple[Item, ...]  # in source order
    comments: tuple[Comment, ...] = field(default=(), compare=False)
    span: Span = _span()

    @property
    def materials(self) -> tuple[Material, ...]:
        return tuple(i for i in self.items if isinstance(i, Material))

    @property
    def nodes(self) -> tuple[NodeDef, ...]:
        return tuple(i for i in self.items if isinstance(i, NodeDef))

    @property
    def scenes(self) -> tuple[Scene, ...]:
        return tuple(i for i in self.items if isinstance(i, Scene))

    @property
    def imports(self) -> tuple[Import, ...]:
        return tuple(i for i in self.items if isinstance(i, Import))


def same_tree(a: object, b: object) -> bool:
    """Structural equality that ignores spans (dataclass eq already skips them)."""
    return a == b


def statement_exprs(stmt: Statement) -> list[Expr]:
    """The expressions a statement holds (a binding's value, a param's default,
    the output fields, the blend's arguments)."""
    if isinstance(stmt, Binding):
        return [stmt.value]
    if isinstance(stmt, Param):
        return [stmt.default] if stmt.default is not None else []
    if isinstance(stmt, Output):
        return [f.value for f in stmt.fields]
    if isinstance(stmt, Blend):
        return list(stmt.args or ())
    if isinstance(stmt, Return):
        return [stmt.value] if stmt.value is not None else [f.value for f in stmt.fields or ()]
    return []


def walk_exprs(expr: Expr) -> list[Expr]:
    """Every expression in `expr`, parents before children."""
    out: list[Expr] = []
    stack: list[Expr] = [expr]
    while stack:
        node = stack.pop()
        out.append(node)
        if isinstance(node, Call):
            stack.extend(reversed([a.value for a in node.args]))
        elif isinstance(node, Component):
            stack.append(node.base)
    return out


def shifted(value: Any, base: int) -> Any:
    """A syntax tree (or a diagnostic) with every span moved by `base` (for an
    imported file the recovering parser read: the fast path parses at its base
    directly). Each node is rebuilt through its own __init__."""
    if base == 0:
        return value
    if isinstance(value, Span):
        return Span(value.start + base, value.end + base)
    if isinstance(value, tuple):
        return tuple([shifted(v, base) for v in value])
    names = _fields(type(value))
    if not names:
        return value
    return type(value)(*[shifted(getattr(value, name), base) for name in names])


def _fields(kind: type) -> tuple[str, ...]:
    """The init fields of a dataclass, in order (none for anything else)."""
    declared = getattr(kind, "__dataclass_fields__", None)
    if declared is None:
        return ()
    return tuple(name for name, f in declared.items() if f.init)
