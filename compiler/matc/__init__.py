"""matc: the .mat material language compiler.

The pipeline, one sub-package or module per stage (see ARCHITECTURE.md):
syntax (text -> syntax tree) -> resolve (names -> graph IR, matc.ir) -> check
(types) -> passes (fold, cse, narrow, dce) -> backends (glsl, wgsl, hlsl; the manifest).
`matc.driver` runs the stages; `matc.cli` is the command line.
"""

__version__ = "0.1.0"
