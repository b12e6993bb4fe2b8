"""Parsing never fails: trees with spans, several errors per run, the good
statements kept, comments returned for the formatter; and IR -> text -> IR."""

from __future__ import annotations

from pathlib import Path

from conftest import example_files
from hypothesis import given, settings
from strategies import materials, mutated, scene_files

from matc import ir
from matc.driver import analyse, compile_source
from matc.syntax import tree as ast
from matc.syntax.lexer import lex
from matc.syntax.parser import keywords, parse
from matc.syntax.printer import format_file, format_material
from matc.syntax.source import Source
from matc.syntax.unparse import ir_to_syntax


def _parse(text: str) -> tuple[ast.File, list[str]]:
    result = parse(Source("t.mat", text))
    return result.tree, [d.code for d in result.diagnostics]


def test_spans_cover_each_node() -> None:
    text = "material A {\n    x = lerp(a, b: 2, t: c.r)\n}\n"
    tree, codes = _parse(text)
    assert codes == []
    binding = tree.materials[0].statements[0]
    assert isinstance(binding, ast.Binding)
    assert text[binding.span.start : binding.span.end] == "x = lerp(a, b: 2, t: c.r)"
    call = binding.value
    assert isinstance(call, ast.Call)
    assert text[call.span.start : call.span.end] == "lerp(a, b: 2, t: c.r)"
    named = call.args[2]
    assert text[named.span.start : named.span.end] == "t: c.r"


def test_operators_are_node_calls_with_precedence() -> None:
    tree, _ = _parse("material A { x = -a + b * c.r }")
    binding = tree.materials[0].statements[0]
    assert isinstance(binding, ast.Binding) and isinstance(binding.value, ast.Call)
    add = binding.value
    assert (add.callee.text, add.operator) == ("add", "+")
    left, right = (a.value for a in add.args)
    assert isinstance(left, ast.Call) and left.callee.text == "negate"
    assert isinstance(right, ast.Call) and right.callee.text == "multiply"


def test_several_errors_and_the_rest_survives() -> None:
    text = (
        "material A {\n    x = 1 +\n    y = 2\n    z = mix(y,\n    w = 3\n"
        "    param p float\n    q = @ 4\n    output { color = y + w + q }\n}\n"
    )
    tree, codes = _parse(text)
    assert codes == ["E001", "E001", "E001", "E002"]
    names = [s.name.text for s in tree.materials[0].statements if isinstance(s, ast.Binding)]
    assert names == ["y", "w", "q"]
    assert any(isinstance(s, ast.Output) for s in tree.materials[0].statements)


def test_broken_bindings_are_not_reported_again_as_unknown() -> None:
    analysis = analyse(Source("t.mat", "material A {\n x = (1 +\n output { color = x }\n}\n"))
    assert [d.code for d in analysis.diagnostics] == ["E001"]


def test_missing_braces_at_end_of_file() -> None:
    tree, codes = _parse("material A {\n    output { color = 1\n")
    assert codes == ["E001"]
    output = tree.materials[0].statements[0]
    assert isinstance(output, ast.Output) and len(output.fields) == 1


def test_garbage_and_empty_inputs() -> None:
    for text in ["", "}}}", "material", "\x00\x01", "material A { material B {", "x = 1"]:
        tree, _codes = _parse(text)
        assert isinstance(tree, ast.File)


def test_comments_are_collected() -> None:
    tree, _ = _parse("// a\nmaterial A { /* b */ output { color = 1 } } // c\n")
    assert [c.text for c in tree.comments] == ["// a", "/* b */", "// c"]


def test_keywords_come_from_the_grammar() -> None:
    assert keywords() == {
        "material",
        "shading",
        "blend",
        "param",
        "output",
        "node",
        "scene",
        "return",
        "import",
    }


def test_format_round_trip_keeps_the_tree() -> None:
    text = (
        "material A {\n  shading unlit blend masked()\n  param t: vec3 = #fff\n"
        "  x = (a - (b - c)) / -(-d).r * 1e-3\n  output { color = x }\n}\n"
    )
    tree, _ = _parse(text)
    printed = format_file(tree, text)
    again, codes = _parse(printed)
    assert codes == [] and again == tree
    assert format_file(again, printed) == printed


def test_ir_prints_back_to_text_that_compiles_the_same() -> None:
    for path in example_files():
        source = Source(str(path), path.read_text())
        first = compile_source(source)
        assert first.ok
        texts = [format_material(ir_to_syntax(m)) for m in first.analysis.checked]
        imports = "".join(f'import "{i.path.value}"\n' for i in first.analysis.tree.imports)
        second = compile_source(Source(source.path, imports + "\n".join(texts)))
        assert second.ok, [d.message for d in second.diagnostics]
        for a, b in zip(first.builds, second.builds, strict=True):
            if a.material.ir.calls:
                # Calls print inlined, so their bodies' names become the
                # material's (renamed where they clash): the same computation.
                assert _terms(a.material) == _terms(b.material)
            else:
                assert _code(a.shaders.fragment) == _code(b.shaders.fragment)


def _terms(material: ir.TypedMaterial) -> dict[str, object]:
    """What each output computes, as a term (op, width, value, attribute,
    argument terms): no names, spans, call marks or order."""
    terms: list[object] = []
    for node in material.ir.nodes:
        args = tuple(terms[a] for a in node.args)
        terms.append((node.op, node.width, node.value, node.attr, args))
    return {field: terms[node] for field, node in material.ir.outputs}


def _code(glsl: str) -> list[str]:
    """The shader without comments (line numbers move when text is reprinted)."""
    return [line.split("//")[0].rstrip() for line in glsl.splitlines() if line.split("//")[0]]


def _spans(tree: object) -> list[tuple[str, object]]:
    """Every span in a tree, in order (tree equality ignores them)."""
    import dataclasses

    out: list[tuple[str, object]] = []
    stack = [tree]
    while stack:
        node = stack.pop()
        if dataclasses.is_dataclass(node) and not isinstance(node, type):
            for field in reversed(dataclasses.fields(node)):
                value = getattr(node, field.name)
                if field.name == "span":
                    out.append((type(node).__name__, value))
                else:
                    stack.append(value)
        elif isinstance(node, tuple):
            stack.extend(reversed(node))
    return out


def _same_as_lark(text: str) -> None:
    from matc.syntax.parser import _parse_with_lark

    source = Source("t.mat", text)
    fast, lark = parse(source), _parse_with_lark(source)
    assert fast.tree == lark.tree and fast.diagnostics == lark.diagnostics
    assert fast.tree.comments == lark.tree.comments
    assert _spans(fast.tree) == _spans(lark.tree)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(text=materials())
def test_the_fast_parser_builds_lark_s_tree(text: str) -> None:
    """parser_fast is the fast path for files without errors: same tree, same spans."""
    _same_as_lark(text)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(data=mutated())
def test_the_fast_parser_gives_up_where_lark_reports(data: bytes) -> None:
    text = data.decode("utf-8", errors="replace")
    _same_as_lark(text)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(text=scene_files())
def test_the_fast_parser_builds_lark_s_tree_of_scenes(text: str) -> None:
    """Scene blocks (lights, settings, `output =`, commas or none) on both paths."""
    _same_as_lark(text)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(data=mutated(scene_files()))
def test_broken_scenes_recover_alike_on_both_paths(data: bytes) -> None:
    _same_as_lark(data.decode("utf-8", errors="replace"))


def test_the_fast_path_takes_every_example() -> None:
    from matc.syntax.parser_fast import parse_fast

    for path in example_files():
        lexed = lex(path.read_text())
        assert not lexed.bad and parse_fast(lexed.tokens) is not None, path.name


def test_recovery_uses_only_lark_s_public_api() -> None:
    """Recovery feeds Lark's interactive parser and copies of it; it never
    touches the parse table or the parser's stacks."""
    import matc

    sources = Path(matc.__file__).parent / "syntax"
    for name in ("lexer.py", "parser.py", "parser_fast.py", "recovery.py"):
        text = (sources / name).read_text()
        for private in ("lalr_analysis", "state_stack", "value_stack", "parser_state", "Shift"):
            assert private not in text, (name, private)


def test_a_block_closed_then_broken_is_closed_again() -> None:
    """A '}' too many right after a block: the block is still open to recovery
    until the next token (as on Lark's stack), so the second '}' closes it."""
    text = "material Same {\n    output}}l output { or = 1 }\n}\n"
    result = parse(Source("t.mat", text))
    found = [(d.message, text[d.span.start : d.span.end]) for d in result.diagnostics]
    assert found == [("unexpected '}'", "}"), ("unexpected '}'", "}"), ("unexpected 'l'", "l")]


def test_each_parse_keeps_its_own_comments() -> None:
    broken = parse(Source("a.mat", "// a\nmaterial A { x = 1 + }\n"))
    good = parse(Source("b.mat", "material B { /* b */ output { color = 1 } }\n"))
    assert [c.text for c in broken.tree.comments] == ["// a"]
    assert [c.text for c in good.tree.comments] == ["/* b */"]


def test_nesting_too_deep_for_the_fast_path_is_built_by_lark() -> None:
    depth = 2_000  # past Python's recursion limit for the recursive descent
    value = "(" * depth + "1" + ")" * depth
    for tail, codes in (("", []), ("\n    y = 1 +", ["E001"])):
        text = f"material A {{\n    x = {value}{tail}\n    output {{ color = x }}\n}}\n"
        tree, found = _parse(text)
        assert found == codes
        binding = tree.materials[0].statements[0]
        assert isinstance(binding, ast.Binding) and binding.name.text == "x"
        assert isinstance(binding.value, ast.Number)


def test_one_lexer_for_both_parsers() -> None:
    """Characters nothing matches are reported by position, in order with the
    tokens around them; keywords are whole names only."""
    lexed = lex("material materials { x = 1 @@ 2 }")
    assert [t[0] for t in lexed.tokens][:3] == ["MATERIAL", "NAME", "LBRACE"]
    assert lexed.bad == (27, 28)
    _, codes = _parse("material A {\n    x = 1 @@ 2\n    output { color = x }\n}\n")
    assert codes == ["E002", "E001"]
