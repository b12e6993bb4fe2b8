"""A material as a node graph, one package from IR to pictures and back:

- `model`: the graph (nodes, ports, edges; ids), and the structural errors;
- `build`: the checked IR -> the graph;
- `json_io`: the graph <-> JSON (reading checks the structure only);
- `to_mat`: the graph -> a syntax tree, which fmt's printer writes as `.mat`;
- `dot`: the graph -> Graphviz DOT (SVG and PNG through `dot`);
- `matc graph` and `matc import` are commands of the CLI (`matc.cli.graph`).

`matc import` judges what a graph means with the ordinary analysis (resolve
and check of the syntax tree), not with rules of its own.
"""
