"""matc.quick_init: the same frozen dataclasses, built faster."""

from __future__ import annotations

import dataclasses
import inspect

import pytest

from matc import ir
from matc.quick_init import quick_init
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span

QUICK = [Span, ir.Node, ir.Binding, ir.ParamDecl] + [
    cls
    for cls in vars(ast).values()
    if isinstance(cls, type) and dataclasses.is_dataclass(cls) and cls.__module__ == ast.__name__
]


@pytest.mark.parametrize("cls", QUICK, ids=lambda cls: cls.__qualname__)
def test_the_parameters_are_the_dataclass_s(cls: type) -> None:
    parameters = list(inspect.signature(cls.__init__).parameters.values())[1:]
    fields = dataclasses.fields(cls)
    assert [p.name for p in parameters] == [f.name for f in fields]
    for parameter, f in zip(parameters, fields, strict=True):
        missing = f.default is dataclasses.MISSING
        assert parameter.default is (inspect.Parameter.empty if missing else f.default)


def test_instances_are_frozen_and_compare_as_before() -> None:
    node = ir.Node("add", (0, 1), 2, Span(3, 4), attr="x")
    assert node == ir.Node("add", (0, 1), 2, Span(3, 4), None, (), "x", ())
    assert hash(node) == hash(ir.Node("add", (0, 1), 2, Span(3, 4), attr="x"))
    assert node.span is not NO_SPAN and ast.Ident("a").span is NO_SPAN
    assert dataclasses.replace(node, width=3).width == 3
    with pytest.raises(dataclasses.FrozenInstanceError):
        node.width = 3  # type: ignore[misc]
    with pytest.raises(TypeError):
        ir.Node()  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        Span(1, 2, 3)  # type: ignore[call-arg]


def test_only_plain_frozen_slotted_dataclasses() -> None:
    @dataclasses.dataclass(frozen=True)
    class NoSlots:
        x: int

    @dataclasses.dataclass(frozen=True, slots=True)
    class Factory:
        x: list[int] = dataclasses.field(default_factory=list)

    for cls in (NoSlots, Factory):
        with pytest.raises(TypeError):
            quick_init(cls)
