"""The grammar of the .mat language (mat.lark), shipped as package data."""
