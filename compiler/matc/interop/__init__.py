"""Interchange with other material systems. `materialx_names` is the one table
of MaterialX node names and what each is in `.mat`; `library` lists what the
language offers such a table (its primitives and std nodes, with their ports),
which MaterialX import, export and the coverage measure
(bench/materialx_coverage.py) all read."""

# `matc build --target mtlx` (materialx_export): named here so that the command
# line can offer it without importing the writer.
MTLX = "mtlx"
