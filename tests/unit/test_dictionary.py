"""Unit tests for josephine.case.dictionary: values, directives, macros, errors, writing."""

from __future__ import annotations

import math

import pytest

from josephine.case.dictionary import (
    Dictionary,
    DictionaryError,
    Dimensions,
    Location,
    format_value,
    parse_file,
    parse_string,
    write_dictionary,
)
from josephine.errors import JosephineError


def parse(text: str, file: str = "test") -> Dictionary:
    return parse_string(text, file)


def error(text: str, file: str = "test") -> DictionaryError:
    with pytest.raises(DictionaryError) as info:
        parse_string(text, file)
    return info.value


def body(d) -> dict:
    """The entries of a parsed file without its FoamFile header, as plain Python values."""
    return {k: plain(v) for k, v in d.items() if k != "FoamFile"}


def plain(v):
    if isinstance(v, Dictionary):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    if isinstance(v, tuple):
        return tuple(plain(x) for x in v)
    return v


# ------------------------------------------------------------------------------------------
# Values
# ------------------------------------------------------------------------------------------


class TestValues:
    def test_integers_stay_int(self):
        d = parse("a 10; b -3; c +7; d 0;")
        assert [d[k] for k in "abcd"] == [10, -3, 7, 0]
        assert all(type(d[k]) is int for k in "abcd")

    @pytest.mark.parametrize(
        "text, value",
        [("1e-6", 1e-6), ("0.5", 0.5), (".5", 0.5), ("1.", 1.0), ("-2.5E+3", -2500.0)],
    )
    def test_reals_are_float(self, text, value):
        v = parse(f"a {text};")["a"]
        assert type(v) is float and v == value

    def test_words(self):
        d = parse("startFrom latestTime; w runTime; s linear; p List<scalar>; q a/b.c;")
        assert body(d) == {
            "startFrom": "latestTime",
            "w": "runTime",
            "s": "linear",
            "p": "List<scalar>",
            "q": "a/b.c",
        }

    def test_word_with_balanced_parentheses(self):
        d = parse("div(phi,U) Gauss linear;")
        assert d["div(phi,U)"] == ("Gauss", "linear")

    def test_quoted_strings_and_escapes(self):
        d = parse(r'a "a b"; b "say \"hi\""; c "back\\slash"; "quoted key" 1;')
        assert d["a"] == "a b"
        assert d["b"] == 'say "hi"'
        assert d["c"] == "back\\slash"
        assert d["quoted key"] == 1

    @pytest.mark.parametrize(
        "word, value",
        [
            ("true", True),
            ("false", False),
            ("yes", True),
            ("no", False),
            ("on", True),
            ("off", False),
        ],
    )
    def test_switches_are_bool(self, word, value):
        assert parse(f"a {word};")["a"] is value

    def test_dimensions(self):
        d = parse("nu [0 2 -1 0 0 0 0] 1e-6;")
        dims, value = d["nu"]
        assert dims == Dimensions((0, 2, -1, 0, 0, 0, 0))
        assert all(type(x) is int for x in dims.exponents)
        assert value == 1e-6

    def test_short_dimensions_are_padded(self):
        dims = parse("a [1 -1 -2 0 0];")["a"]
        assert dims.exponents == (1, -1, -2, 0, 0, 0, 0)

    def test_real_dimension_exponents(self):
        assert parse("a [0 0.5 0 0 0 0 0];")["a"].exponents[1] == 0.5

    def test_several_tokens_make_a_tuple(self):
        d = parse("value uniform 0; type probes; v uniform (1 2 3);")
        assert d["value"] == ("uniform", 0)
        assert d["type"] == "probes"
        assert d["v"] == ("uniform", [1, 2, 3])

    def test_lists(self):
        d = parse('a (1 2.5 word "s t" yes); e (); n ((0 0 0) (1 2 3));')
        assert d["a"] == [1, 2.5, "word", "s t", True]
        assert d["e"] == []
        assert d["n"] == [[0, 0, 0], [1, 2, 3]]

    def test_multiline_list(self):
        d = parse("points\n(\n    (0 0 0)\n    (1 1 1)\n);\nnext 1;")
        assert d["points"] == [[0, 0, 0], [1, 1, 1]]
        assert d["next"] == 1

    def test_list_of_dictionaries(self):
        d = parse("walls ( left { type slip; } right { type noSlip; } );")
        walls = d["walls"]
        assert walls[0] == "left" and walls[2] == "right"
        assert isinstance(walls[1], Dictionary) and walls[1]["type"] == "slip"
        assert walls[3]["type"] == "noSlip"

    def test_sized_lists(self):
        d = parse("a 3(1 2 3); b\n2\n(\n4\n5\n); c 0();")
        assert d["a"] == [1, 2, 3]
        assert d["b"] == [4, 5]
        assert d["c"] == []

    def test_typed_lists_absorb_the_type_word(self):
        d = parse(
            "a List<scalar> 3(1 2 3); b List<vector> 2((0 0 0)(1 1 1)); c labelList (4 5);"
            " v nonuniform List<scalar> 2(0.5 1.5);"
        )
        assert d["a"] == [1, 2, 3]
        assert d["b"] == [[0, 0, 0], [1, 1, 1]]
        assert d["c"] == [4, 5]
        assert d["v"] == ("nonuniform", [0.5, 1.5])

    def test_type_word_alone_is_a_word(self):
        assert parse("type labelList;")["type"] == "labelList"

    def test_uniform_list(self):
        assert parse("a 4{0.5};")["a"] == [0.5] * 4

    def test_number_then_list_with_a_space_is_not_a_sized_list(self):
        d = parse("table ((0 (1 0 0)) (1.5 (2 0 0)));")
        assert d["table"] == [[0, [1, 0, 0]], [1.5, [2, 0, 0]]]

    def test_sub_dictionaries(self):
        d = parse("functions\n{\n    probes1\n    {\n        type probes;\n    }\n}\n")
        sub = d["functions"]["probes1"]
        assert isinstance(sub, Dictionary)
        assert sub.name == "functions/probes1"
        assert sub["type"] == "probes"
        assert sub.where() == Location("test", 4, 5)
        assert d["functions"].where() == Location("test", 2, 1)

    def test_foamfile_header_is_an_entry(self):
        d = parse("FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }")
        assert d["FoamFile"]["object"] == "controlDict"
        assert d.name == "controlDict"

    def test_name_defaults_to_file_name(self):
        assert parse_string("a 1;", "case/system/fvSolution").name == "fvSolution"

    def test_mapping_protocol(self):
        d = parse("b 1; a 2; c 3;")
        assert list(d) == ["b", "a", "c"]
        assert len(d) == 3 and "a" in d and "z" not in d
        assert d.get("z") is None and d.get("a") == 2
        with pytest.raises(KeyError):
            d["z"]
        assert d == {"a": 2, "b": 1, "c": 3}

    def test_duplicate_keyword_later_wins(self):
        d = parse("a 1;\nb 2;\na 3;")
        assert d["a"] == 3
        assert d.location("a") == Location("test", 3, 1)
        assert list(d) == ["a", "b"]

    def test_comments(self):
        d = parse("// line\na 1; /* block\n spanning { ( lines */ b 2; // trailing\n/**/c 3;")
        assert body(d) == {"a": 1, "b": 2, "c": 3}

    def test_locations(self):
        d = parse_string("a 1;\n  b\n  {\n    c 2;\n  }\n", "system/x")
        assert d.location("a") == Location("system/x", 1, 1)
        assert d.location("b") == Location("system/x", 2, 3)
        assert d["b"].location("c") == Location("system/x", 4, 5)
        assert d.where() == Location("system/x", 1, 1)
        assert str(d.location("a")) == "system/x:1:1"
        with pytest.raises(KeyError):
            d.location("zz")

    def test_semicolon_after_sub_dictionary_is_accepted(self):
        assert parse("a { b 1; }; c 2;")["c"] == 2

    def test_value_on_continuation_line_that_is_not_a_word(self):
        d = parse("a 1\n  2;\nb\n(1 2);")
        assert d["a"] == (1, 2)
        assert d["b"] == [1, 2]

    def test_dictionary_error_is_a_josephine_error(self):
        assert issubclass(DictionaryError, JosephineError)


# ------------------------------------------------------------------------------------------
# #include, #includeIfPresent
# ------------------------------------------------------------------------------------------


class TestInclude:
    def test_include_merges_entries_at_that_point(self, tmp_path):
        (tmp_path / "common").write_text("FoamFile { object common; }\nrho 1000;\nmu 1e-3;\n")
        main = tmp_path / "main"
        main.write_text('FoamFile { object main; }\na 1;\n#include "common"\nmu 2e-3;\n')
        d = parse_file(main)
        assert list(d) == ["FoamFile", "a", "rho", "mu"]
        assert d["FoamFile"]["object"] == "main"
        assert d["rho"] == 1000 and d["mu"] == 2e-3
        assert d.location("rho") == Location(str(tmp_path / "common"), 2, 1)
        assert d.location("mu").file == str(main)

    def test_include_is_relative_to_the_including_file(self, tmp_path):
        (tmp_path / "sub").mkdir()
        (tmp_path / "sub" / "inner").write_text('#include "../leaf"\nx 1;\n')
        (tmp_path / "leaf").write_text("y 2;\n")
        (tmp_path / "main").write_text('s { #include "sub/inner" }\n')
        d = parse_file(tmp_path / "main")
        assert body(d) == {"s": {"y": 2, "x": 1}}

    def test_macros_in_included_file_see_the_including_scope(self, tmp_path):
        (tmp_path / "inc").write_text("b $a;\n")
        (tmp_path / "main").write_text('a 5;\nd { #include "inc" }\n')
        assert parse_file(tmp_path / "main")["d"]["b"] == 5

    def test_include_if_present_skips_a_missing_file(self, tmp_path):
        (tmp_path / "main").write_text('a 1;\n#includeIfPresent "nothere"\nb 2;\n')
        assert body(parse_file(tmp_path / "main")) == {"a": 1, "b": 2}

    def test_include_if_present_reads_an_existing_file(self, tmp_path):
        (tmp_path / "extra").write_text("c 3;\n")
        (tmp_path / "main").write_text('#includeIfPresent "extra"\n')
        assert parse_file(tmp_path / "main")["c"] == 3

    def test_missing_include_is_an_error_at_the_directive(self, tmp_path):
        main = tmp_path / "main"
        main.write_text('a 1;\n  #include "missing"\n')
        with pytest.raises(DictionaryError) as info:
            parse_file(main)
        e = info.value
        assert "#include: cannot read file" in e.message and "no such file" in e.message
        assert str(tmp_path / "missing") in e.message
        assert (e.file, e.line, e.column) == (str(main), 2, 3)

    def test_include_cycle_is_an_error(self, tmp_path):
        (tmp_path / "a").write_text('#include "b"\n')
        (tmp_path / "b").write_text('x 1;\n#include "a"\n')
        with pytest.raises(DictionaryError) as info:
            parse_file(tmp_path / "a")
        assert "#include cycle" in info.value.message
        assert info.value.file == str(tmp_path / "b") and info.value.line == 2

    def test_include_needs_a_file_name(self):
        e = error("#include 12\n")
        assert e.message == "#include must be followed by a quoted file name, found number '12'"
        assert (e.line, e.column) == (1, 10)

    def test_include_inside_a_value_is_an_error(self):
        e = error('a (1 #include "x");')
        assert "#include must stand where a keyword is expected" in e.message
        assert (e.line, e.column) == (1, 6)

    def test_error_in_included_file_names_that_file(self, tmp_path):
        (tmp_path / "inc").write_text("x 1;\ny 2\nz 3;\n")
        (tmp_path / "main").write_text('#include "inc"\n')
        with pytest.raises(DictionaryError) as info:
            parse_file(tmp_path / "main")
        assert info.value.file == str(tmp_path / "inc") and info.value.line == 2


# ------------------------------------------------------------------------------------------
# Macros
# ------------------------------------------------------------------------------------------


class TestMacros:
    def test_same_scope(self):
        assert parse("a 1; b $a;")["b"] == 1

    def test_braces(self):
        assert parse("a 1; b ${a};")["b"] == 1

    def test_enclosing_scope_is_searched(self):
        d = parse("a 1; s { t { b $a; } }")
        assert d["s"]["t"]["b"] == 1

    def test_inner_scope_shadows_outer(self):
        d = parse("a 1; s { a 2; b $a; }")
        assert d["s"]["b"] == 2

    def test_parent_scope(self):
        d = parse("a 1; s { a 2; b $../a; t { c $../../a; d $../a; } }")
        assert d["s"]["b"] == 1
        assert d["s"]["t"]["c"] == 1
        assert d["s"]["t"]["d"] == 2

    def test_top_level_scope(self):
        d = parse("g { h 7; } s { g { h 8; } a $:g/h; b $/g/h; c ${:g/h}; d $g/h; }")
        assert d["s"]["a"] == d["s"]["b"] == d["s"]["c"] == 7
        assert d["s"]["d"] == 8

    def test_relative_path_into_sub_dictionary(self):
        d = parse("defaults { wall { type slip; } } w $defaults/wall/type;")
        assert d["w"] == "slip"

    def test_multi_token_macro_is_spliced(self):
        d = parse("v uniform (1 2 3); w $v; l ($v 4);")
        assert d["w"] == ("uniform", [1, 2, 3])
        assert d["l"] == ["uniform", [1, 2, 3], 4]

    def test_dictionary_macro_as_value_copies_it(self):
        d = parse("a { x 1; } b $a;")
        assert isinstance(d["b"], Dictionary)
        assert d["b"] == {"x": 1} and d["b"].name == "b"
        assert d["b"] is not d["a"]

    def test_macro_entry_merges_a_dictionary(self):
        d = parse(
            "defaults { type probes; n 2; }\np1\n{\n    $defaults\n    n 3;\n}\np2 { $defaults; }"
        )
        assert body(d)["p1"] == {"type": "probes", "n": 3}
        assert body(d)["p2"] == {"type": "probes", "n": 2}
        # merged entries keep the location where they were written
        assert d["p1"].location("type") == Location("test", 1, 12)
        assert d["p1"].location("n") == Location("test", 5, 5)

    def test_macro_sees_only_earlier_entries(self):
        e = error("b $a;\na 1;")
        assert "unknown macro '$a'" in e.message

    def test_macro_of_list_of_lists(self):
        d = parse("p ((0 0 0) (1 2 3)); q $p;")
        assert d["q"] == [[0, 0, 0], [1, 2, 3]]


# ------------------------------------------------------------------------------------------
# #calc
# ------------------------------------------------------------------------------------------


class TestCalc:
    @pytest.mark.parametrize(
        "expression, value",
        [
            ("1 + 2 * 3", 7),
            ("7 // 2", 3),
            ("7 % 4", 3),
            ("2 ** 10", 1024),
            ("-(3 - 5)", 2),
            ("+4", 4),
            ("7 / 2", 3.5),
            ("sqrt(16)", 4.0),
            ("pow(2, 3)", 8),
            ("abs(-2.5)", 2.5),
            ("min(3, 1, 2) + max(1, 5)", 6),
            ("floor(2.7) + ceil(0.2)", 3),
            ("atan2(1, 1) * 4", math.pi),
            ("sin(pi / 2) + cos(0) + tan(0)", 2.0),
            ("asin(1) + acos(1) + atan(0)", math.pi / 2),
            ("sinh(0) + cosh(0) + tanh(0)", 1.0),
            ("exp(0) + log(e) + log10(100)", 4.0),
        ],
    )
    def test_good_expressions(self, expression, value):
        result = parse(f'a #calc "{expression}";')["a"]
        assert result == pytest.approx(value)
        assert type(result) is type(value)

    def test_macros_are_expanded_first(self):
        d = parse('h 0.5; n 3; g { depth $h; } a #calc "$n * ${h} + $:g/depth";')
        assert d["a"] == pytest.approx(2.0)

    def test_negative_macro_value_keeps_its_sign_under_power(self):
        assert parse('x -3; a #calc "$x ** 2";')["a"] == 9

    def test_calc_in_a_list_and_a_tuple(self):
        d = parse('a (1 #calc "1+1" 3); b uniform #calc "2*2";')
        assert d["a"] == [1, 2, 3]
        assert d["b"] == ("uniform", 4)

    @pytest.mark.parametrize(
        "expression, fragment",
        [
            ("__import__('os')", "calling '__import__' is not allowed"),
            ("open('x')", "calling 'open' is not allowed"),
            ("x + 1", "the name 'x' is not allowed"),
            ("(1).real", "attribute access '.real' is not allowed"),
            ("math.sqrt(2)", "calling 'math.sqrt' is not allowed"),
            ("[1, 2][0]", "subscripts are not allowed"),
            ("(lambda: 1)()", "calling 'lambda: 1' is not allowed"),
            ("lambda: 1", "lambda is not allowed"),
            ("'abc'", "the literal 'abc' is not allowed"),
            ("True + 1", "the literal True is not allowed"),
            ("1 << 2", "the operator 'LShift' is not allowed"),
            ("1 < 2", "Compare expressions are not allowed"),
            ("sqrt(x=4)", "keyword or starred arguments to 'sqrt' are not allowed"),
        ],
    )
    def test_forbidden_expressions(self, expression, fragment):
        e = error(f'a #calc "{expression}";')
        assert e.message.startswith("#calc: ")
        assert fragment in e.message
        assert "not allowed" in e.message
        assert (e.line, e.column, e.keyword) == (1, 3, "a")

    @pytest.mark.parametrize(
        "expression, fragment",
        [
            ("1 / 0", "division by zero"),
            ("sqrt(-1)", "math domain error"),
            ("2 ** 100000", "result too large"),
            ("10.0 ** 400", "result too large"),
            ("sin(1, 2)", "wrong number of arguments (2) to 'sin'"),
            ("1 +", "is not a valid expression"),
            ("(" * 300 + "1" + ")" * 300, "..."),
        ],
    )
    def test_failing_expressions(self, expression, fragment):
        e = error(f'\n a #calc "{expression}";')
        assert e.message.startswith("#calc: ") and fragment in e.message
        assert (e.line, e.column) == (2, 4)

    def test_macro_that_is_not_a_number(self):
        e = error('w word; a #calc "$w + 1";')
        assert e.message == "#calc: macro '$w' is 'word', not a number"

    def test_calc_needs_a_quoted_expression(self):
        e = error("a #calc pi;")
        assert e.message == "#calc must be followed by a quoted expression, found word 'pi'"
        e = error("a #calc (1);")
        assert e.message == "#calc must be followed by a quoted expression, found '('"
        assert (e.line, e.column) == (1, 9)

    def test_calc_cannot_be_a_keyword(self):
        e = error('#calc "1";')
        assert e.message == "expected a keyword, found '#calc'"


# ------------------------------------------------------------------------------------------
# Errors: one test per message
# ------------------------------------------------------------------------------------------


class TestErrors:
    def test_missing_semicolon(self):
        e = error("application x;\nendTime 10\ndeltaT 0.1;\n", "system/controlDict")
        assert e.message == "missing ';' after 'endTime 10'?"
        assert (e.file, e.line, e.column) == ("system/controlDict", 2, 11)
        assert str(e) == "system/controlDict:2:11: missing ';' after 'endTime 10'?"

    def test_missing_semicolon_after_multiline_list(self):
        e = error("a\n(\n 1\n 2\n)\nb 1;")
        assert e.message == "missing ';' after 'a ( 1 2 )'?"
        assert (e.line, e.column) == (5, 2)

    def test_missing_semicolon_ignores_comments_in_snippet(self):
        e = error("endTime /* c */ 10 // note\ndeltaT 1;")
        assert e.message == "missing ';' after 'endTime 10'?"

    def test_missing_semicolon_before_include(self):
        e = error('a 1\n#include "x"')
        assert e.message == "missing ';' after 'a 1'?"

    def test_missing_semicolon_at_end_of_file(self):
        e = error("a 1;\nb 2\n\n")
        assert e.message == "missing ';' after 'b 2'? (end of file reached)"
        assert (e.line, e.column) == (2, 4)

    def test_missing_semicolon_before_closing_brace(self):
        e = error("s\n{\n    b 1\n}\n")
        assert e.message == "missing ';' after 'b 1'?"
        assert (e.line, e.column) == (3, 8)

    def test_long_snippet_is_shortened(self):
        e = error("a " + " ".join(["word"] * 20) + "\nb 1;")
        assert e.message.startswith("missing ';' after 'a word word")
        assert "...'?" in e.message

    def test_unclosed_brace(self):
        e = error("a 1;\ns\n{\n    b 2;\n")
        assert e.message == "unclosed '{' opened at line 3"
        assert e.line == 4

    def test_unclosed_parenthesis(self):
        e = error("a\n(\n1 2\n")
        assert e.message == "unclosed '(' opened at line 2"
        assert e.line == 3

    def test_unclosed_bracket(self):
        e = error("a [0 1\n")
        assert e.message == "unclosed '[' opened at line 1"

    def test_unexpected_closing_brace(self):
        e = error("a 1;\n}\n")
        assert e.message == "unexpected '}' with no matching '{'"
        assert (e.line, e.column) == (2, 1)

    def test_unexpected_closing_parenthesis_at_entry(self):
        e = error("a 1;\n )\n")
        assert e.message == "unexpected ')' with no matching '('"
        assert (e.line, e.column) == (2, 2)

    def test_unexpected_closing_parenthesis_in_value(self):
        e = error("a 1 );")
        assert e.message == "unexpected ')' with no matching '('"
        assert (e.line, e.column) == (1, 5)

    def test_unexpected_closing_bracket(self):
        e = error("]")
        assert e.message == "unexpected ']' with no matching '['"

    def test_parenthesis_closed_by_brace(self):
        e = error("s { a (1 2\n}")
        assert e.message == "'(' opened at line 1 closed by '}'"
        assert (e.line, e.column) == (2, 1)

    def test_brace_closed_by_parenthesis(self):
        e = error("s {\n a 1;\n)")
        assert e.message == "'{' opened at line 1 closed by ')'"
        assert (e.line, e.column) == (3, 1)

    def test_bracket_closed_by_parenthesis(self):
        e = error("a [0 1 )")
        assert e.message == "'[' opened at line 1 closed by ')'"

    def test_keyword_is_a_number(self):
        e = error("a 1;\n10 b;")
        assert e.message == "expected a keyword, found number '10'"
        assert (e.line, e.column) == (2, 1)

    def test_keyword_is_a_parenthesis(self):
        e = error("(a b);")
        assert e.message == "expected a keyword, found '('"

    def test_stray_semicolon(self):
        e = error("a 1;;")
        assert e.message == "expected a keyword, found ';'"
        assert e.column == 5

    def test_keyword_without_value(self):
        e = error("a 1;\n  key;")
        assert e.message == "keyword 'key' has no value"
        assert (e.line, e.column, e.keyword) == (2, 3, "key")

    def test_keyword_without_value_at_end_of_file(self):
        e = error("a 1;\nkey")
        assert e.message == "keyword 'key' has no value"
        assert e.line == 2

    def test_semicolon_inside_list(self):
        e = error("a (1;\n 2);")
        assert e.message == (
            "';' inside the list opened at line 1; list items are separated by spaces"
        )
        assert (e.line, e.column, e.keyword) == (1, 5, "a")

    def test_sized_list_count_mismatch(self):
        e = error("a\n3(1 2);")
        assert e.message == "list declares 3 elements but holds 2"
        assert (e.line, e.column) == (2, 1)

    def test_uniform_list_with_two_values(self):
        e = error("a 3{1 2};")
        assert (
            e.message
            == "uniform list '3{...}' must hold exactly one value, found number '2' after it"
        )

    def test_uniform_list_empty(self):
        e = error("a 3{};")
        assert e.message == "uniform list '3{...}' must hold exactly one value, found '}'"

    def test_dimensions_wrong_count(self):
        e = error("nu [0 2 -1] 1;")
        assert e.message == "dimensions need 5 or 7 exponents, found 3"
        assert (e.line, e.column) == (1, 4)

    def test_dimensions_hold_numbers_only(self):
        e = error("nu [m s] 1;")
        assert e.message == "dimensions [ ... ] hold exponents (numbers) only, found word 'm'"

    def test_unterminated_comment(self):
        e = error("a 1;\n  /* never closed\nb 2;\n")
        assert e.message == "unterminated comment: '/*' is never closed by '*/'"
        assert (e.line, e.column) == (2, 3)

    def test_unterminated_string(self):
        e = error('a 1;\nb "abc;\nc 2;')
        assert e.message == "unterminated string: the opening '\"' has no closing '\"' on its line"
        assert (e.line, e.column) == (2, 3)

    def test_unknown_directive(self):
        e = error("a 1;\n#remove a\n")
        assert e.message == (
            "unknown directive '#remove'; known directives are "
            "#include, #includeIfPresent and #calc"
        )
        assert (e.line, e.column) == (2, 1)

    def test_malformed_directive(self):
        e = error("#{ code #}")
        assert e.message == "unknown directive '#'"

    def test_invalid_number(self):
        e = error("a 1;\nendTime 10s;")
        assert e.message == "invalid number '10s'"
        assert (e.line, e.column) == (2, 9)

    def test_unknown_macro_with_suggestion(self):
        e = error("deltaT 1;\nendTime 2;\nx $deltat;")
        assert e.message == "unknown macro '$deltat'; did you mean '$deltaT'?"
        assert (e.line, e.column, e.keyword) == (3, 3, "x")

    def test_unknown_macro_suggestion_in_scoped_path(self):
        e = error("g { depth 1; } s { a $:g/deph; }")
        assert e.message == "unknown macro '$:g/deph'; did you mean '$:g/depth'?"

    def test_unknown_macro_without_suggestion(self):
        e = error("a 1; b $zzzz;")
        assert e.message == "unknown macro '$zzzz' (no entry 'zzzz' is visible here)"

    def test_macro_entry_must_name_a_dictionary(self):
        e = error("a 1;\ns { $a }")
        assert e.message.startswith("macro '$a' stands where a keyword is expected")
        assert (e.line, e.column) == (2, 5)

    def test_macro_above_top_level(self):
        e = error("a $../b;")
        assert e.message == "macro '$../b' goes above the top level"

    def test_macro_path_through_a_non_dictionary(self):
        e = error("a 1; b $a/c;")
        assert e.message == "macro '$a/c': 'a' is not a dictionary, so it has no 'c'"

    def test_malformed_macro(self):
        e = error("a { b 1; } c $a//b;")
        assert e.message == "malformed macro '$a//b'"

    def test_unterminated_braced_macro(self):
        e = error("a ${b;\n}")
        assert e.message == "unterminated macro: '${' has no closing '}'"

    def test_dollar_without_name(self):
        e = error("a $ ;")
        assert e.message == "'$' must be followed by a macro name"

    def test_missing_file(self, tmp_path):
        path = tmp_path / "controlDict"
        with pytest.raises(DictionaryError) as info:
            parse_file(path)
        assert info.value.message == "cannot read file: no such file"
        assert info.value.file == str(path)
        assert str(info.value) == f"{path}: cannot read file: no such file"

    def test_directory_is_not_a_file(self, tmp_path):
        with pytest.raises(DictionaryError, match="cannot read file: it is a directory"):
            parse_file(tmp_path)

    def test_not_utf8(self, tmp_path):
        path = tmp_path / "bad"
        path.write_bytes(b"a 1;\nb \xff;\n")
        with pytest.raises(DictionaryError) as info:
            parse_file(path)
        assert info.value.message == "cannot read file: it is not UTF-8 text (bad byte on line 2)"

    def test_nesting_too_deep(self):
        e = error("a " + "(" * 5000 + ")" * 5000 + ";")
        assert e.message == "brackets nested too deeply"

    def test_error_keyword_prefix(self):
        e = error("points 2(1 2 3);", "system/particleDict")
        assert str(e) == (
            "system/particleDict:1:8: keyword 'points': list declares 2 elements but holds 3"
        )


# ------------------------------------------------------------------------------------------
# Writing and round trips
# ------------------------------------------------------------------------------------------


class TestWrite:
    @pytest.mark.parametrize(
        "value, text",
        [
            (True, "true"),
            (False, "false"),
            (3, "3"),
            (1e-6, "1e-06"),
            (2.0, "2.0"),
            ("latestTime", "latestTime"),
            ("a b", '"a b"'),
            ('say "hi"', '"say \\"hi\\""'),
            ("yes", '"yes"'),
            ("0.5", '"0.5"'),
            ("", '""'),
            (Dimensions((0, 2, -1, 0, 0, 0, 0)), "[0 2 -1 0 0 0 0]"),
            ([1, 2, [3, 4]], "(1 2 (3 4))"),
            ((Dimensions((0, 2, -1, 0, 0)), 1e-6), "[0 2 -1 0 0 0 0] 1e-06"),
            (("uniform", (0, 0, 0)), "uniform (0 0 0)"),
            ([], "()"),
        ],
    )
    def test_format_value(self, value, text):
        assert format_value(value) == text

    def test_format_value_of_mapping(self):
        assert format_value({"a": 1}) == "{\n    a           1;\n}"

    def test_format_value_rejects_bad_values(self):
        with pytest.raises(ValueError):
            format_value(float("nan"))
        with pytest.raises(ValueError):
            format_value(())
        with pytest.raises(TypeError):
            format_value(object())
        with pytest.raises(TypeError):
            write_dictionary({1: 2})

    def test_numpy_values(self):
        np = pytest.importorskip("numpy")
        assert format_value(np.float64(0.5)) == "0.5"
        assert format_value(np.arange(3)) == "(0 1 2)"
        assert format_value(np.bool_(True)) == "true"

    def test_header_and_layout(self):
        text = write_dictionary({"endTime": 10}, header={"object": "controlDict"})
        assert text.startswith("/*")
        assert "FoamFile\n{\n    version     2.0;\n    format      ascii;\n" in text
        assert "    object      controlDict;\n}\n" in text
        assert "\nendTime         10;\n" in text
        d = parse_string(text)
        assert d["FoamFile"]["class"] == "dictionary"
        assert d.name == "controlDict"

    def test_round_trip_of_plain_values(self):
        original = {
            "application": "josephineSolver",
            "endTime": 10,
            "deltaT": 1e-4,
            "flag": True,
            "off": False,
            "title": "a string with spaces",
            "quote": 'say "hi" \\ back',
            "numberLike": "0.5",
            "nu": (Dimensions((0, 2, -1, 0, 0, 0, 0)), 1e-6),
            "points": [[0, 0, 0], [1.5, 2, 3]],
            "empty": [],
            "words": ["a", "b c", 1, False],
            "table": [[0, [1, 0, 0]], [1, [2, 0, 0]]],
            "functions": {
                "probes1": {"type": "probes", "fields": ["p", "U"], "n": 3},
                "empty": {},
            },
            "walls": [{"type": "slip"}, 1, {"type": "noSlip", "e": {"x": 1}}, 2, [3, 4]],
            "key with space": 1,
            "div(phi,U)": ("Gauss", "linear"),
        }
        d = parse_string(write_dictionary(original, header={"object": "x"}))
        assert body(d) == original

    def test_round_trip_of_long_lists(self):
        original = {
            "n": list(range(50)),
            "v": [[i, i + 0.5, 0] for i in range(30)],
            "m": [5, [1, 2]] * 20,
        }
        d = parse_string(write_dictionary(original))
        assert body(d) == original

    def test_round_trip_of_a_parsed_file(self):
        text = """
FoamFile { version 2.0; format ascii; class dictionary; object particleDict; }
defaults { type slip; }
walls { left { $defaults } top { type noSlip; } }
points List<vector> 2((0 0 0) (1 1 1));
calc #calc "2 * 3";
"""
        d = parse_string(text)
        again = parse_string(write_dictionary(d))
        assert again == d
        assert again.name == "particleDict"
        assert list(again) == list(d)

    def test_tuple_inside_list_is_written_as_a_list(self):
        d = parse_string(write_dictionary({"p": [(1, 2), (3, 4)]}))
        assert d["p"] == [[1, 2], [3, 4]]
