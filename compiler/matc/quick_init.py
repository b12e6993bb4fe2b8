"""Frozen dataclasses that are quick to build.

A frozen dataclass's __init__ stores each field with `object.__setattr__` (its
own __setattr__ refuses), which finds the field's slot by a generic attribute
lookup every time: ~60 ns a field. The parser and the resolver build the syntax
tree and the IR a node at a time, so on a big file that is a tenth of
`matc.driver.analyse`, the analysis an editor waits for after each edit.

`quick_init` gives a frozen, slotted dataclass an __init__ with the same
parameters that stores through the slots' own descriptors, which is what
`object.__setattr__` ends up calling. The instances are exactly the same:
frozen, compared, hashed and printed as before; only the building is faster.

    @quick_init
    @dataclass(frozen=True, slots=True)
    class Span:
        ...
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

T = TypeVar("T")


def quick_init(cls: type[T]) -> type[T]:
    params = getattr(cls, "__dataclass_params__", None)
    if params is None or not params.frozen or "__slots__" not in vars(cls):
        raise TypeError(f"{cls.__name__}: quick_init takes a frozen, slotted dataclass")
    if hasattr(cls, "__post_init__"):
        raise TypeError(f"{cls.__name__}: quick_init does not run __post_init__")
    namespace: dict[str, Any] = {}
    parameters, body = [], []
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if not f.init or f.kw_only or f.default_factory is not dataclasses.MISSING:
            raise TypeError(f"{cls.__name__}.{f.name}: quick_init takes plain fields only")
        namespace[f"_set_{f.name}"] = vars(cls)[f.name].__set__
        if f.default is dataclasses.MISSING:
            parameters.append(f.name)
        else:
            namespace[f"_default_{f.name}"] = f.default
            parameters.append(f"{f.name}=_default_{f.name}")
        body.append(f"    _set_{f.name}(self, {f.name})")
    source = f"def __init__(self, {', '.join(parameters)}):\n" + "\n".join(body or ["    pass"])
    exec(source, namespace)
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    setattr(cls, "__init__", init)  # noqa: B010 (mypy refuses assigning to a method)
    return cls
