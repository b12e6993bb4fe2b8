"""A texture call's options (`space:`, `wrap:`, `filter:`, `default:`,
`lod:`, `bias:`; matc.ir.texture's tables), taken out of the call before its
ports are matched and checked here.

    texture("wood.png", wrap: "clamp", lod: 2)
    -> the ports file and uv as any call's, and TextureOptions(wrap="clamp", lod=2.0),
       which the texture node carries in its value (matc.ir.texture.encode)

A word option is one of its words in quotes (E076, with "did you mean"); a
constant option is a constant expression of the right width (E077: folded
as a scene's values are, through the checker and the evaluator, so anything a
binding may compute from numbers is allowed); `lod` and `bias` exclude each
other (E078) and need the trilinear filter's mip chain (E079).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from matc import ir
from matc.diagnostics import Diagnostic, did_you_mean
from matc.ir.texture import (
    CHOICES,
    CONSTANTS,
    OPTION_NAMES,
    TextureOptions,
    as_rgba,
    closure,
)
from matc.ir.types import type_name
from matc.syntax import tree as ast
from matc.syntax.source import NO_SPAN, Span

if TYPE_CHECKING:
    from matc.resolve.lowering import Value

SIGNATURE = "texture(file, uv, space:, wrap:, filter:, default:, lod: | bias:)"


def split_options(
    call: ast.Call, args: list[Value], nodes: Sequence[ir.Node], ports: Sequence[str]
) -> tuple[ast.Call, list[Value], TextureOptions | None, list[Diagnostic]]:
    """The call without its options, their values, and the options (None
    after a diagnostic); `args` are the lowered arguments (`nodes` holds
    the ones that are nodes)."""
    kept: list[tuple[ast.Argument, Value]] = []
    given: dict[str, tuple[ast.Argument, Value]] = {}
    errors: list[Diagnostic] = []
    for argument, value in zip(call.args, args, strict=True):
        name = argument.name
        if name is None or name.text in ports:
            kept.append((argument, value))
        elif name.text not in OPTION_NAMES:
            errors.append(_unknown_argument(name, ports))
        elif name.text in given:
            errors.append(Diagnostic("E016", name.span, f"argument '{name.text}' is given twice"))
        else:
            given[name.text] = (argument, value)
    stripped = replace(call, args=tuple(a for a, _ in kept))
    values = [v for _, v in kept]
    if errors or not given:
        return stripped, values, None if errors else TextureOptions(), errors
    options = _options(given, nodes, errors)
    return stripped, values, options if not errors else None, errors


def _unknown_argument(name: ast.Ident, ports: Sequence[str]) -> Diagnostic:
    known = [*ports, *OPTION_NAMES]
    return Diagnostic(
        "E014",
        name.span,
        f"texture has no argument '{name.text}'",
        notes=(SIGNATURE,),
        suggestion=did_you_mean(name.text, known),
    )


def _options(
    given: dict[str, tuple[ast.Argument, Value]],
    nodes: Sequence[ir.Node],
    errors: list[Diagnostic],
) -> TextureOptions:
    words = {
        key: _word(key, argument, value, nodes, errors)
        for key, (argument, value) in given.items()
        if key in CHOICES
    }
    numbers = {
        key: _constant(key, argument, value, nodes, errors)
        for key, (argument, value) in given.items()
        if key in CONSTANTS
    }
    options = TextureOptions(
        space=words.get("space"),
        wrap=words.get("wrap") or "repeat",
        filter=words.get("filter") or "trilinear",
        default=_rgba(numbers.get("default")),
        lod=_first(numbers.get("lod")),
        bias=_first(numbers.get("bias")),
    )
    _check_level(given, options, errors)
    return options


def _rgba(value: tuple[float, ...] | None) -> tuple[float, float, float, float] | None:
    return as_rgba(value) if value else None


def _first(value: tuple[float, ...] | None) -> float | None:
    return value[0] if value else None


def _word(
    key: str,
    argument: ast.Argument,
    value: Value,
    nodes: Sequence[ir.Node],
    errors: list[Diagnostic],
) -> str | None:
    """A word option's value; None after a diagnostic (or an error already reported)."""
    choices = CHOICES[key]
    spelled = ", ".join(f'"{c}"' for c in choices)
    text = getattr(value, "value", None)
    if isinstance(text, str) and text in choices:
        return text
    if isinstance(value, int) and nodes[value].op == ir.ERROR:
        return None  # its own diagnostic was reported where it was made
    message = (
        f"'{key}' of texture takes one of {spelled}, not \"{text}\""
        if isinstance(text, str)
        else f"'{key}' of texture takes one of {spelled} (in quotes)"
    )
    hint = did_you_mean(text, list(choices)) if isinstance(text, str) else None
    errors.append(
        Diagnostic(
            "E076",
            argument.value.span,
            message,
            suggestion=f'"{hint}"' if hint else None,
        )
    )
    return None


def _constant(
    key: str,
    argument: ast.Argument,
    value: Value,
    nodes: Sequence[ir.Node],
    errors: list[Diagnostic],
) -> tuple[float, ...] | None:
    """A constant option's components; None after a diagnostic."""
    widths = CONSTANTS[key]
    wanted = " or ".join(type_name(w) for w in widths)
    folded = constant_components(nodes, value) if isinstance(value, int) else None
    if folded == ():
        return None  # reported where it was made (an error node, a width mismatch)
    if folded is None:
        errors.append(
            Diagnostic(
                "E077",
                argument.value.span,
                f"'{key}' of texture must be a constant {wanted}: it is fixed when the "
                "shader is built",
                notes=("write numbers, colours, vec4(...) and arithmetic, not params or names",),
            )
        )
        return None
    if len(folded) not in widths:
        errors.append(
            Diagnostic(
                "E077",
                argument.value.span,
                f"'{key}' of texture takes a {wanted}; this is a {type_name(len(folded))}",
            )
        )
        return None
    if key == "default" and not all(0.0 <= c <= 1.0 for c in folded):
        # a texel as an 8-bit image stores it: the host's 1x1 texture could not hold more
        errors.append(
            Diagnostic(
                "E077",
                argument.value.span,
                "'default' of texture is a texel: each component in [0, 1]",
            )
        )
        return None
    return folded


def _check_level(
    given: dict[str, tuple[ast.Argument, Value]],
    options: TextureOptions,
    errors: list[Diagnostic],
) -> None:
    """E078 for lod and bias together, E079 for a level under a filter of one level."""
    levels = [key for key in ("lod", "bias") if key in given]
    if len(levels) == 2:
        later = max((given[k][0] for k in levels), key=lambda a: a.span.start)
        assert later.name is not None
        errors.append(
            Diagnostic(
                "E078",
                later.name.span,
                "a texture takes 'lod' or 'bias', not both",
                notes=("lod sets the level of detail; bias moves the one the derivatives give",),
            )
        )
    elif levels and options.filter != "trilinear":
        argument = given[levels[0]][0]
        assert argument.name is not None
        errors.append(
            Diagnostic(
                "E079",
                argument.name.span,
                f"'{levels[0]}' needs the trilinear filter's mip chain; "
                f'filter "{options.filter}" reads level 0 only',
                notes=('leave filter out (it is "trilinear") or drop the level',),
            )
        )


def constant_components(nodes: Sequence[ir.Node], root: int) -> tuple[float, ...] | None:
    """The value of node `root` as components where it depends on constants
    only; () where it is broken (an error node, a width mismatch: reported by
    its own stage); None where it is not a constant. Its nodes are checked and
    folded on their own (the material's check types them again, as it does
    every node)."""
    order = sorted(closure(nodes, root))
    if any(nodes[i].op == ir.ERROR for i in order):
        return ()
    if any(not nodes[i].args and nodes[i].op != ir.CONST for i in order):
        return None  # a param, texcoord, a texture or another source
    from matc.check import CheckOptions, check  # only where an option is written
    from matc.evaluate import folded_values

    index = {old: new for new, old in enumerate(order)}
    own = tuple(ir.with_args(nodes[i], tuple(index[a] for a in nodes[i].args)) for i in order)
    checked = check(_material(own), CheckOptions(check_files=False, warn_unused=False))
    if checked.typed is None:
        return ()
    value = folded_values(checked.material.nodes)[-1]
    if value is None:
        return None
    return tuple(float(v) for v in value.reshape(-1))


def _material(nodes: tuple[ir.Node, ...]) -> ir.Material:
    """A material of these nodes alone: nothing bound, so only their types are checked."""
    span: Span = NO_SPAN
    return ir.Material("", span, span, "unlit", "opaque", None, nodes, (), (), (), (), None)
