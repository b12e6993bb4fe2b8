"""The grammar of the .mat language (mat.lark), the language's reference, shipped
as package data: matc.syntax.lexer reads it with importlib.resources."""
