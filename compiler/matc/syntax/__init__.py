"""Text to syntax tree and back, the first stage of the pipeline:

- `source`: a file's text and the spans (character offsets) everything carries;
- `lexer`: the one lexer, built from the grammar's terminals (matc_grammar);
- `parser`: `parse`, the fast path (`parser_fast`) or Lark with `recovery`;
- `tree`: the syntax tree's nodes;
- `printer`: fmt's printer, the one `.mat` writer; `unparse`: values and IR
  back to syntax trees for it.
"""
