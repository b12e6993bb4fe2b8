"""The backends: one sub-package per target family, each with its own table of
node implementations, literal syntax, reserved words and lighting code.

A backend registers its targets' implementation tables in `implementation_tables`;
tests/test_node_library.py holds every registered table to the node library
(every node implemented, nothing else) and every `--target` to this registry.
"""

from __future__ import annotations

from collections.abc import Mapping

# The targets with a backend package of their own (the GLSL dialects are
# matc.backends.glsl.TARGETS). Named here so that the command line can offer
# them without importing their writers: `matc build` for GLSL imports neither.
WGSL = "wgsl"
HLSL = "hlsl"
# The GLSL dialects' names (matc.backends.glsl.target.TARGETS' keys, which
# tests/test_cold_start.py holds to this) and the default target, for the same
# reason: `matc check` and an editor's analysis import no backend at all.
GLSL_TARGETS = ("glsl400", "glsl300es", "vulkan")
DEFAULT_TARGET = "glsl400"


def implementation_tables() -> dict[str, Mapping[str, object]]:
    """Each target's table node name -> implementation, by `--target` name."""
    # Imported here: the backends themselves import this package.
    from matc.backends import hlsl, wgsl
    from matc.backends.glsl import TARGETS
    from matc.backends.glsl.implementations import IMPLEMENTATIONS
    from matc.backends.hlsl.implementations import IMPLEMENTATIONS as HLSL_IMPLEMENTATIONS
    from matc.backends.wgsl.implementations import IMPLEMENTATIONS as WGSL_IMPLEMENTATIONS

    tables: dict[str, Mapping[str, object]] = {name: IMPLEMENTATIONS for name in TARGETS}
    tables[wgsl.TARGET] = WGSL_IMPLEMENTATIONS
    tables[hlsl.TARGET] = HLSL_IMPLEMENTATIONS
    return tables
