"""The grammar of the .mat language (mat.lark), the language's reference, shipped
as package data, with terminals.json, its terminals as Lark reads them (which
matc.syntax.lexer loads instead of Lark on the success path)."""
