"""matc: the .mat material language compiler.

The pipeline, one module per stage (see ARCHITECTURE.md):
parser (text -> syntax tree) -> resolve (names -> graph IR) -> check (types)
-> passes (fold, cse, dce) -> backends.glsl / manifest.
`matc.driver` runs the stages; `matc.cli` is the command line.
"""

__version__ = "0.1.0"
