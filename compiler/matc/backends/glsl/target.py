"""The GLSL dialects this backend writes, as `--target` names them."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Target:
    """A GLSL dialect. The two differ only in their header, in uniform
    initialisers, which GLSL ES does not have, and in how they keep the driver
    from rewriting arithmetic; the node templates are common.

    Drivers reassociate and simplify float arithmetic unless told not to (Mesa
    turns `s * s - s * s` into 0 where it is NaN, and 200 products by 1.5636
    into one by +inf). GLSL 4.00 has `precise`: on every local and on the
    output, it makes the driver compute them as written. GLSL ES 3.00 has no
    `precise`: an `invariant` output is what Mesa honours the same way for
    whatever contributes to it (docs/language.md, "Exact arithmetic")."""

    name: str  # as --target spells it
    version_line: str
    manifest_version: int | str
    precision: tuple[str, ...]  # default precision statements
    uniform_initialisers: bool
    local_qualifier: str  # in front of every local of main
    output_declaration: str


TARGETS = {
    target.name: target
    for target in (
        Target(
            "glsl400",
            "#version 400",
            400,
            (),
            True,
            "precise ",
            "layout(location = 0) precise out vec4 FragColor;",
        ),
        # highp samplers: lowp/mediump texels would round (Mesa lowers them to 16 bits)
        Target(
            "glsl300es",
            "#version 300 es",
            "300 es",
            ("precision highp float;", "precision highp sampler2D;"),
            False,
            "",
            # ANGLE (WebGL2) refuses `invariant` and `layout` in one declaration
            "layout(location = 0) out vec4 FragColor;\ninvariant FragColor;",
        ),
    )
}
DEFAULT_TARGET = "glsl400"
