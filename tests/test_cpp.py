"""The C-like preprocessor engine (`enigma_pack.resolve.cpp`)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enigma_pack.core.diagnostics import Diagnostics, Span
from enigma_pack.core.codes import registry
from enigma_pack.parse.ast import SourceLine
from enigma_pack.resolve.cpp import Macro, Preprocessor, parse_directive

PROG = "shaders/composite.fsh"


def lines_of(text: str, path: str = PROG) -> list[SourceLine]:
    return [SourceLine(t, path, i) for i, t in enumerate(text.split("\n"), start=1)]


def run(text: str, defines=None, *, mode="glsl", include=None, path=PROG, **kw):
    diags = Diagnostics()
    pp = Preprocessor(defines or {}, diags, mode=mode, include=include, **kw)
    return pp.process(lines_of(text, path)), diags


def texts(result) -> list[str]:
    return [line.text for line in result.lines]


# ------------------------------------------------------------------------------------------------
# Directives


def test_define_lines_are_kept_and_text_is_verbatim_in_glsl_mode():
    result, diags = run("#define GAIN 2.0\nvec3 c = col * GAIN;")
    assert texts(result) == ["#define GAIN 2.0", "vec3 c = col * GAIN;"]
    assert result.expanded == ["#define GAIN 2.0", "vec3 c = col * 2.0;"]
    assert result.macros["GAIN"] == Macro("GAIN", None, "2.0", SourceLine("#define GAIN 2.0", PROG, 1))
    assert len(diags) == 0


def test_undef_removes_macro():
    result, _ = run("#define A 1\nA\n#undef A\nA")
    assert result.expanded == ["#define A 1", "1", "#undef A", "A"]
    assert "A" not in result.macros


def test_whitespace_after_hash_and_before_it():
    result, _ = run("  #  define X 5\nX\n   #   ifdef X\nin\n #endif")
    assert result.expanded == ["  #  define X 5", "5", "in"]


CONDITIONAL_CASES = [
    ("if-true", "#if 1\na\n#endif", {}, ["a"]),
    ("if-false", "#if 0\na\n#endif\nb", {}, ["b"]),
    ("if-else", "#if 0\na\n#else\nb\n#endif", {}, ["b"]),
    ("elif-chain", "#if 0\na\n#elif 0\nb\n#elif 1\nc\n#elif 1\nd\n#else\ne\n#endif", {}, ["c"]),
    ("elif-after-taken-not-evaluated", "#if 1\na\n#elif 1/0\nb\n#endif", {}, ["a"]),
    ("ifdef-defined", "#ifdef X\na\n#endif", {"X": ""}, ["a"]),
    ("ifdef-undefined", "#ifdef X\na\n#else\nb\n#endif", {}, ["b"]),
    ("ifndef-undefined", "#ifndef X\na\n#endif", {}, ["a"]),
    ("ifndef-defined", "#ifndef X\na\n#endif", {"X": "0"}, []),
    (
        "nested-inner-false",
        "#if 1\na\n#if 0\nb\n#else\nc\n#endif\nd\n#endif",
        {},
        ["a", "c", "d"],
    ),
    (
        "nested-outer-false-hides-all",
        "#if 0\na\n#if 1\nb\n#else\nc\n#endif\n#else\nd\n#endif",
        {},
        ["d"],
    ),
    (
        "nested-three-deep",
        "#ifdef A\n#ifdef B\n#ifndef C\nabc\n#endif\n#endif\n#endif",
        {"A": "", "B": ""},
        ["abc"],
    ),
    ("defines-in-dead-branch-ignored", "#if 0\n#define Q 1\n#endif\n#ifdef Q\nq\n#endif", {}, []),
    ("error-in-dead-branch-ignored", "#if 0\n#error nope\n#bogus\n#endif\nok", {}, ["ok"]),
    (
        "elif-sees-earlier-define",
        "#define N 3\n#if N == 1\na\n#elif N == 3\nb\n#endif",
        {},
        ["#define N 3", "b"],
    ),
    ("if-with-parens-no-space", "#if(1)\na\n#endif", {}, ["a"]),
]


@pytest.mark.parametrize(
    "source, defines, expected", [c[1:] for c in CONDITIONAL_CASES], ids=[c[0] for c in CONDITIONAL_CASES]
)
def test_conditionals(source, defines, expected):
    result, diags = run(source, defines)
    assert texts(result) == expected
    assert not diags.has_errors


@pytest.mark.parametrize(
    "expr, expected",
    [
        ("defined X", 1),
        ("defined(X)", 1),
        ("defined ( X )", 1),
        ("defined Y", 0),
        ("!defined(Y)", 1),
        ("defined X && defined(Z)", 1),
        ("defined X && X == 0", 1),  # X's value is 0, and `defined X` does not expand X
        ("defined ALIAS", 1),  # ALIAS expands to Y, but the operand of `defined` is not expanded
        ("defined __VERSION__", 1),
        ("HAS_X", 1),  # `defined` out of a macro: its operand X is still not expanded (gcc behaviour)
    ],
    ids=["plain", "parens", "spaced-parens", "undefined", "not", "and", "value", "no-expansion", "builtin",
         "from-macro"],
)
def test_defined(expr, expected):
    diags = Diagnostics()
    pp = Preprocessor({"X": "0", "Z": "", "ALIAS": "Y", "HAS_X": "defined(X)"}, diags)
    assert pp.evaluate(expr, SourceLine("#if " + expr, PROG, 1)) == expected
    assert len(diags) == 0


def _c_div(a, b):
    q = abs(a) // abs(b)
    return -q if (a < 0) != (b < 0) else q


def _wrap(v):
    return ((v + 2**63) % 2**64) - 2**63


# (C expression, value computed in Python with C semantics spelled out)
PRECEDENCE = [
    ("1 + 2 * 3", 1 + 2 * 3),
    ("(1 + 2) * 3", (1 + 2) * 3),
    ("10 - 4 - 3", (10 - 4) - 3),
    ("64 / 4 / 2", (64 // 4) // 2),
    ("2 * 3 % 4", (2 * 3) % 4),
    ("7 % 4 * 3", (7 % 4) * 3),
    ("-7 / 2", _c_div(-7, 2)),
    ("7 / -2", _c_div(7, -2)),
    ("-7 % 2", -7 - 2 * _c_div(-7, 2)),
    ("1 << 2 + 1", 1 << (2 + 1)),
    ("256 >> 2 >> 1", (256 >> 2) >> 1),
    ("1 + 1 << 1", (1 + 1) << 1),
    ("1 < 2 == 1", int(int(1 < 2) == 1)),
    ("3 > 2 > 1", int(int(3 > 2) > 1)),
    ("1 <= 1 != 0", int(int(1 <= 1) != 0)),
    ("2 >= 3 == 0", int(int(2 >= 3) == 0)),
    ("5 & 3 == 3", 5 & int(3 == 3)),
    ("1 | 2 ^ 3 & 4", 1 | (2 ^ (3 & 4))),
    ("6 ^ 3 | 8", (6 ^ 3) | 8),
    ("12 & 10 ^ 6", (12 & 10) ^ 6),
    ("0 || 1 && 0", int(False or (True and False))),
    ("1 || 0 && 0", int(True or (False and False))),
    ("1 && 2", 1),
    ("0 ? 1 : 2", 2),
    ("1 ? 2 : 3 ? 4 : 5", 2),
    ("0 ? 2 : 0 ? 4 : 5", 5),
    ("1 ? 0 ? 7 : 8 : 9", 8),
    ("0 || 0 ? 3 : 4", 4),
    ("!0 + 1", int(not 0) + 1),
    ("!5 == 0", int(int(not 5) == 0)),
    ("~0", ~0),
    ("~5 & 0xFF", ~5 & 0xFF),
    ("- - 1", 1),
    ("-(-3) * +2", 6),
    ("!!7", 1),
    ("0x10 + 010", 0x10 + 0o10),
    ("0XfF", 255),
    ("10u + 5L + 2UL + 1ll", 18),
    ("0", 0),
    ("1 || 1 / 0", 1),  # short-circuit: the division is never evaluated
    ("0 && 1 % 0", 0),
    ("1 ? 1 : 1 / 0", 1),
    ("9223372036854775807 + 1", _wrap(2**63)),
    ("0xFFFFFFFFFFFFFFFF", _wrap(2**64 - 1)),
    ("1 << 62 << 1", _wrap(1 << 63)),
    ("UNKNOWN_NAME", 0),
    ("UNKNOWN + 2", 2),
    ("true", 0),  # C rule: any leftover identifier is 0
    ("MC_VERSION >= 11300", int(11605 >= 11300)),
    ("MC_VERSION / 100 % 100", (11605 // 100) % 100),
    ("TWICE(MC_VERSION) > 20000", int(2 * 11605 > 20000)),
    ("(((((1)))))", 1),
]


@pytest.mark.parametrize("expr, expected", PRECEDENCE, ids=[p[0] for p in PRECEDENCE])
def test_if_expression_values(expr, expected):
    diags = Diagnostics()
    pp = Preprocessor({"MC_VERSION": "11605"}, diags)
    pp.process(lines_of("#define TWICE(x) ((x) * 2)"))
    assert pp.evaluate(expr, SourceLine("#if " + expr, PROG, 1)) == expected
    assert not diags.has_errors


def test_if_expression_cache_does_not_leak_defined_state():
    pp = Preprocessor({}, Diagnostics())
    at = SourceLine("#if", PROG, 1)
    assert pp.evaluate("defined(K)", at) == 0
    pp.process(lines_of("#define K"))
    assert pp.evaluate("defined(K)", at) == 1


def test_float_in_if_warns_and_compares_as_float():
    source = "#if MC_RENDER_QUALITY > 0.5\nhigh\n#endif\n#if 0.25 > 0.5\nlow\n#endif"
    result, diags = run(source, {"MC_RENDER_QUALITY": "1.0"})
    assert texts(result) == ["high"]
    assert diags.codes() == ["EP196", "EP196"]
    first = diags.warnings[0]
    assert first.span.line == 1 and "`1.0`" in first.message
    assert any("MC_RENDER_QUALITY > 0.5" in n or "1.0 > 0.5" in n for n in first.notes)


# ------------------------------------------------------------------------------------------------
# Macro expansion


EXPANSION_CASES = [
    ("object", "#define N 4\nfloat a[N];", "float a[4];"),
    ("chain", "#define A B\n#define B C\n#define C 7\nA", "7"),
    ("function", "#define SQR(x) ((x) * (x))\nSQR(a + 1)", "((a + 1) * (a + 1))"),
    ("nested-parens-and-commas", "#define FIRST(a, b) a\nFIRST(f(1, 2), g(3))", "f(1, 2)"),
    (
        "nested-call-in-arg",
        "#define ID(x) x\n#define ADD(a, b) (a + b)\nADD(ID(1), ID(ADD(2, 3)))",
        "(1 + (2 + 3))",
    ),
    ("blank-before-paren", "#define F(x) [x]\nF  (1)", "[1]"),
    ("name-without-parens-stays", "#define F(x) [x]\nfloat F;", "float F;"),
    ("object-like-with-paren-body", "#define P (1)\nP", "(1)"),
    ("no-args-macro", "#define NOW() 42\nNOW()", "42"),
    ("empty-arg", "#define E(x) <x>\nE()", "<>"),
    ("self-reference", "#define foo foo + 1\nfoo", "foo + 1"),
    ("mutual-recursion", "#define a b\n#define b a\na b", "a b"),
    ("function-self-reference", "#define f(x) f(x + 1)\nf(2)", "f(2 + 1)"),
    ("stringify", "#define S(x) #x\nS(a  +  b)", '"a + b"'),
    ("paste", "#define CAT(a, b) a ## b\nCAT(color, tex0)", "colortex0"),
    ("paste-arg-not-expanded", "#define X 1\n#define CAT(a, b) a ## b\nCAT(X, Y)", "XY"),
    ("paste-object-like", "#define PASTE x ## 1\nPASTE", "x1"),
    ("paste-with-empty", "#define CAT(a, b) a ## b\nCAT(, z) CAT(y, )", "z y"),
    ("not-in-comment", "#define X 1\nX // X", "1 // X"),
    ("not-in-block-comment", "#define X 1\n/* X */ X", "/* X */ 1"),
    ("not-in-string", '#define X 1\n"X" X', '"X" 1'),
    ("not-in-number", "#define e5 no\n1e5 e5", "1e5 no"),
    ("body-comment-dropped", "#define X 1 // note\nX", "1"),
    ("blank-runs-in-body", "#define X a    b\nX", "a b"),
    ("line-builtin", "\n\n__LINE__", "3"),
    ("line-builtin-in-if", "\n#if __LINE__ == 2\nline2\n#endif", "line2"),
    ("version-builtin", "#version 150\n__VERSION__", "150"),
    ("rescan-with-rest-of-line", "#define LP (\n#define F(x) [x]\nF LP 1)", "F ( 1)"),
]


@pytest.mark.parametrize(
    "source, last", [c[1:] for c in EXPANSION_CASES], ids=[c[0] for c in EXPANSION_CASES]
)
def test_expansion(source, last):
    result, diags = run(source)
    assert result.expanded[-1] == last
    assert not diags.has_errors


def test_c_standard_example_3():
    # ISO C 6.10.3.5 EXAMPLE 3: the classic test of rescanning and hide sets.
    source = "\n".join(
        [
            "#define x 3",
            "#define f(a) f(x * (a))",
            "#undef x",
            "#define x 2",
            "#define g f",
            "#define z z[0]",
            "#define h g(~",
            "#define m(a) a(w)",
            "#define w 0,1",
            "#define t(a) a",
            "#define p() int",
            "#define q(x) x",
            "#define r(x,y) x ## y",
            "#define str(x) # x",
            "f(y+1) + f(f(z)) % t(t(g)(0) + t)(1);",
            "g(x+(3,4)-w) | h 5) & m(f)^m(m);",
            "p() i[q()] = { q(1), r(2,3), r(4,), r(,5), r(,) };",
            "char c[2][6] = { str(hello), str() };",
        ]
    )
    result, diags = run(source)
    squash = [e.replace(" ", "") for e in result.expanded[-4:]]
    assert squash == [
        "f(2*(y+1))+f(2*(f(2*(z[0]))))%f(2*(0))+t(1);",
        "f(2*(2+(3,4)-0,1))|f(2*(~5))&f(2*(0,1))^m(0,1);",
        "inti[]={1,23,4,5,};",
        'charc[2][6]={"hello",""};',
    ]
    assert len(diags) == 0


def test_expand_api_uses_current_table():
    pp = Preprocessor({"A": "1"}, Diagnostics())
    assert pp.expand("A + B") == "1 + B"
    pp.process(lines_of("#define B (A * 2)"))
    assert pp.expand("A + B // B") == "1 + (1 * 2) // B"


def test_function_macro_call_spanning_lines_is_left_alone():
    result, diags = run("#define F(a, b) a + b\nx = F(1,\n 2);")
    assert result.expanded[1:] == ["x = F(1,", " 2);"]
    assert len(diags) == 0


def test_wrong_argument_count():
    result, diags = run("#define MIX(a, b) (a + b)\nMIX(1)\nMIX(1, 2, 3)")
    assert result.expanded[1:] == ["MIX(1)", "MIX(1, 2, 3)"]
    assert diags.codes() == ["EP134", "EP134"]
    assert [d.span.line for d in diags] == [2, 3]


def test_depth_limit_on_long_chain():
    chain = "\n".join(f"#define M{i} M{i + 1}" for i in range(100))
    result, diags = run(chain + "\nM0", max_expansion_depth=64)
    assert result.expanded[-1] == "M0"
    assert diags.codes() == ["EP133"]
    assert "`M0`" in diags.errors[0].message and diags.errors[0].span.line == 101


def test_macro_bomb_finishes_with_diagnostic():
    # Each level doubles: L40 would be 2**40 tokens.
    defs = ["#define L0 x"] + [f"#define L{i} L{i - 1} L{i - 1}" for i in range(1, 41)]
    uses = ["L40 L40", "#if L40", "#endif", "L40", "y = L3;"]
    result, diags = run("\n".join(defs + uses))
    assert result.expanded[len(defs)] == "L40 L40"
    assert result.expanded[-1] == "y = x x x x x x x x;"
    assert "EP133" in diags.codes()
    assert all(d.code in ("EP133", "EP191") for d in diags)


def test_function_macro_bomb_through_arguments():
    defs = "#define D(x) x x\n"
    nested = "D(" * 40 + "z" + ")" * 40
    result, diags = run(defs + nested)
    assert result.expanded[-1] == nested
    assert diags.codes() == ["EP133"]


def test_many_unclosed_calls_are_bounded():
    # Each unclosed `F(` would rescan the rest of the line; the scan is charged to the budget.
    result, diags = run("#define F(x) x\n" + "F(" * 20000)
    assert diags.codes() == ["EP133"]
    assert result.expanded[-1] == "F(" * 20000


def test_long_line_of_plain_uses_is_fully_expanded():
    result, diags = run("#define A b\n" + "A " * 60000)
    assert result.expanded[-1] == "b " * 60000
    assert len(diags) == 0


# ------------------------------------------------------------------------------------------------
# Includes, hoisting, comments


def test_include_splices_lines_with_origins():
    files = {
        "lib/common.glsl": "#define ONE 1\nfloat one() { return ONE; }\n#include \"lib/deep.glsl\"",
        "lib/deep.glsl": "// deep\nint deep;",
    }
    seen = []

    def include(target, at):
        seen.append((target, at.path, at.line))
        return lines_of(files[target], target)

    source = (
        '#version 330\n#include "lib/common.glsl"\nvoid main() { ONE; }\n'
        "#if 0\n#include <nope.glsl>\n#endif"
    )
    result, diags = run(source, include=include)
    assert [(l.path, l.line) for l in result.lines] == [
        ("lib/common.glsl", 1),
        ("lib/common.glsl", 2),
        ("lib/deep.glsl", 1),
        ("lib/deep.glsl", 2),
        (PROG, 3),
    ]
    assert result.expanded[-1] == "void main() { 1; }"
    assert seen == [("lib/common.glsl", PROG, 2), ("lib/deep.glsl", "lib/common.glsl", 3)]
    assert len(diags) == 0


def test_include_target_forms_and_failure():
    targets = []

    def include(target, at):
        targets.append(target)
        return None  # failed, already reported by the callback

    result, diags = run('#include "a.glsl"\n#include <b.glsl>\n#include c.glsl\nafter', include=include)
    assert targets == ["a.glsl", "b.glsl", "c.glsl"]
    assert texts(result) == ["after"]
    assert len(diags) == 0


def test_conditionals_may_span_an_include_like_textual_inclusion():
    def include(target, at):
        return lines_of("#else\nfrom-include\n", target)

    result, diags = run("#if 0\n#include \"x\"\nnever\n#endif", include=include)
    assert texts(result) == []
    result, diags = run("#if 0\nnever\n#include \"x\"\n#endif", include=include)
    assert texts(result) == []  # the include itself sits in a dead branch


def test_include_cycle_hits_depth_limit():
    def include(target, at):
        return lines_of('#include "self.glsl"', target)

    result, diags = run('#include "self.glsl"', include=include)
    assert diags.codes() == ["EP132"]


def test_version_and_extension_hoisted_from_active_code_only():
    source = "\n".join(
        [
            "// header",
            "#version 330 core",
            "#ifdef USE_GPU_SHADER5",
            "#extension GL_ARB_gpu_shader5 : require",
            "#else",
            "#extension GL_EXT_gpu_shader4 : enable",
            "#endif",
            "#if 0",
            "#version 120",
            "#endif",
            "void main() {}",
        ]
    )
    result, diags = run(source)
    assert [(l.text, l.line) for l in result.version] == [("#version 330 core", 2)]
    assert [(l.text, l.line) for l in result.extensions] == [("#extension GL_EXT_gpu_shader4 : enable", 6)]
    assert texts(result) == ["// header", "void main() {}"]
    assert len(diags) == 0


def test_directives_inside_block_comments_are_ignored():
    source = "\n".join(
        [
            "/* options:",
            "#define HIDDEN 1",
            "#error not a directive",
            "*/ #define ALSO_HIDDEN",
            "#if 0 /* comment opens",
            "#endif still comment */",
            "#endif",
            "#ifdef HIDDEN",
            "bad",
            "#endif",
            "const int x = 1; /* RENDERTARGETS: 0,1 */",
        ]
    )
    result, diags = run(source)
    assert texts(result) == [
        "/* options:",
        "#define HIDDEN 1",
        "#error not a directive",
        "*/ #define ALSO_HIDDEN",
        "const int x = 1; /* RENDERTARGETS: 0,1 */",
    ]
    assert "HIDDEN" not in result.macros
    assert len(diags) == 0


def test_dead_branch_comment_tracking():
    # C strips comments before directives, also in skipped groups.
    result, diags = run("#if 0\n/*\n#endif\n*/\n#endif\nlive")
    assert texts(result) == ["live"]
    assert len(diags) == 0


def test_continued_define():
    result, diags = run("#define LONG(a) \\\n  ((a) + \\\n   1)\nLONG(2)")
    assert texts(result)[:3] == ["#define LONG(a) \\", "  ((a) + \\", "   1)"]
    assert result.expanded[-1] == "((2) + 1)"
    assert len(diags) == 0


def test_line_after_text_continuation_is_not_a_directive():
    result, diags = run("float x = 1.0 \\\n#define NOT_A_DIRECTIVE\n;")
    assert "NOT_A_DIRECTIVE" not in result.macros
    assert len(texts(result)) == 3


def test_pragma_kept_and_nul_removed():
    result, diags = run("#pragma optimize(on)\nfl\0oat x;")
    assert texts(result) == ["#pragma optimize(on)", "float x;"]


def test_null_directive_is_silent():
    result, diags = run("#\nx")
    assert texts(result) == ["x"] and len(diags) == 0


def test_macro_table_survives_between_runs():
    diags = Diagnostics()
    pp = Preprocessor({}, diags)
    pp.process(lines_of("#define FROM_HEADER 9", "lib/h.glsl"))
    result = pp.process(lines_of("FROM_HEADER"))
    assert result.expanded == ["9"]


# ------------------------------------------------------------------------------------------------
# Properties mode


def test_properties_mode_expands_output_and_drops_defines():
    source = "#define LEVEL 2\nk=LEVEL BLOOM\n#undef LEVEL\nj=LEVEL\n#pragma x"
    result, diags = run(source, {"BLOOM": "1"}, mode="properties", path="shaders.properties")
    assert texts(result) == ["k=2 1", "j=LEVEL", "#pragma x"]
    assert [l.line for l in result.lines] == [2, 4, 5]
    assert "LEVEL" not in result.macros
    assert len(diags) == 0


def test_properties_mode_has_no_version_handling():
    result, diags = run("#version 330\n#extension X : enable\n__LINE__", mode="properties")
    assert texts(result) == ["__LINE__"]
    assert result.version == [] and result.extensions == []
    assert diags.codes() == ["EP128", "EP128"]


def test_properties_mode_include_without_handler():
    result, diags = run('#include "other.properties"\nk=v', mode="properties")
    assert texts(result) == ["k=v"]
    assert diags.codes() == ["EP131"]


def test_bad_mode_is_a_bug():
    with pytest.raises(ValueError):
        Preprocessor({}, Diagnostics(), mode="hlsl")


# ------------------------------------------------------------------------------------------------
# Diagnostics: one case per code


ERROR_CASES = [
    ("EP125-bad-name", "#define 1X 2", "EP125", 1, 9),
    ("EP125-missing-name", "#define", "EP125", 1, None),
    ("EP125-bad-params", "#define F(a,) a", "EP125", 1, None),
    ("EP125-duplicate-param", "#define F(a, a) a", "EP125", 1, None),
    ("EP125-paste-at-end", "#define F(a) a ##", "EP125", 1, None),
    ("EP126-redefined", "#define A 1\n#define A 2", "EP126", 2, 1),
    ("EP127-reserved", "#define GL_FOO 1", "EP127", 1, 1),
    ("EP128-unknown", "#ifdeff X", "EP128", 1, 1),
    ("EP128-not-a-word", "#!x", "EP128", 1, 1),
    ("EP129-extra-endif", "#if 1\n#endif FOO", "EP129", 2, 1),
    ("EP129-extra-ifdef", "#ifdef A B\n#endif", "EP129", 1, 1),
    ("EP130-line", "#line 10", "EP130", 1, 1),
    ("EP131-no-include-handler", '#include "x.glsl"', "EP131", 1, 1),
    ("EP135-missing-space", "#define X+1", "EP135", 1, None),
    ("EP136-two-versions", "#version 330\n#version 330", "EP136", 2, 1),
    ("EP137-ifdef-no-name", "#ifdef\n#endif", "EP137", 1, None),
    ("EP137-undef-bad-name", "#undef 3", "EP137", 1, None),
    ("EP137-empty-include", '#include ""', "EP137", 1, 1),
    ("EP138-unterminated-comment", "a\n/* open\nb", "EP138", 2, 1),
    ("EP190-error", "  #error Unsupported setup", "EP190", 1, 3),
    ("EP191-syntax", "#if 1 +\n#endif", "EP191", 1, 1),
    ("EP191-empty", "#if\n#endif", "EP191", 1, 1),
    ("EP191-bad-octal", "#if 09\n#endif", "EP191", 1, 1),
    ("EP191-huge-literal", "#if 99999999999999999999999\n#endif", "EP191", 1, 1),
    ("EP191-after-expansion", "#define E\n#if E == 1\n#endif", "EP191", 2, 1),
    ("EP192-div-zero", "#define STEPS 0\n#if 64 / STEPS\n#endif", "EP192", 2, 1),
    ("EP192-mod-zero", "#if 1 % 0\n#endif", "EP192", 1, 1),
    ("EP193-else-without-if", "#else", "EP193", 1, 1),
    ("EP193-endif-without-if", "x\n#endif", "EP193", 2, 1),
    ("EP193-elif-without-if", "#elif 1", "EP193", 1, 1),
    ("EP194-unterminated", "#ifdef A\nx", "EP194", 1, 1),
    ("EP195-elif-after-else", "#if 0\n#else\n#elif 1\n#endif", "EP195", 3, 1),
    ("EP195-else-after-else", "#if 0\n#else\n#else\n#endif", "EP195", 3, 1),
    ("EP196-float", "#if 1.5\n#endif", "EP196", 1, 1),
    ("EP197-warning", "#warning slow path", "EP197", 1, 1),
    ("EP198-shift", "#if 1 << 64\n#endif", "EP198", 1, 1),
    ("EP199-trailing", "#if 1 2\n#endif", "EP199", 1, 1),
    ("EP199-single-equals", "#define A 1\n#if A = 2\n#endif", "EP199", 2, 1),
]


@pytest.mark.parametrize(
    "source, code, line, column", [c[1:] for c in ERROR_CASES], ids=[c[0] for c in ERROR_CASES]
)
def test_each_code(source, code, line, column):
    result, diags = run(source)
    matching = [d for d in diags if d.code == code]
    assert matching, diags.codes()
    d = matching[0]
    assert d.severity is registry()[code].severity
    assert d.span.path == PROG and d.span.line == line
    if column is not None:
        assert d.span.column == column
    assert not d.message.endswith(".")


def test_error_directive_message_carries_text_and_dead_error_is_silent():
    result, diags = run("#ifdef NOPE\n#error dead\n#endif\n#error \"shadow map too large\"")
    assert diags.codes() == ["EP190"]
    assert '"shadow map too large"' in diags.errors[0].message


def test_bad_if_is_false_and_processing_continues():
    result, diags = run("#if 1 +\na\n#else\nb\n#endif\nc")
    assert texts(result) == ["b", "c"]
    assert diags.codes() == ["EP191"]


@pytest.mark.parametrize("defines, expected",
                         [("", ["a", "z"]), ("#define BLUR_WATER\n", ["#define BLUR_WATER", "b", "z"])],
                         ids=["undefined", "defined"])
def test_an_expression_ending_early_is_evaluated_up_to_there(defines, expected):
    """As Iris's preprocessor (JCPP) reads it: `!defied(X)` — a misspelt `defined` — is the
    undefined identifier `defied` (0); the expression ends there and `(X) && …` is ignored with a
    warning. A public pack's shaders.properties has this line; it must build, not fail."""
    source = defines + "#if !defined(BLUR_WATER) && !defied(BLUR_DOF) && !defined(BLINDNESS)\na\n#else\nb\n#endif\nz"
    result, diags = run(source)
    assert texts(result) == expected
    assert diags.codes() == ["EP199"] and not diags.errors
    assert "(BLUR_DOF) && !defined(BLINDNESS)" in diags.warnings[0].message


def test_an_elif_ending_early_is_evaluated_up_to_there():
    result, diags = run("#if 0\na\n#elif 2 3\nb\n#endif")
    assert texts(result) == ["b"] and diags.codes() == ["EP199"]


def test_an_incomplete_expression_stays_an_error():
    """Only a complete expression followed by extra text is read as JCPP reads it; a missing
    operand, `)` or `:` is still EP191 (JCPP itself reports those as errors)."""
    for source in ("#if 1 + (2 3)\n#endif", "#if (1\n#endif", "#if 1 ? 2\n#endif", "#if 1 &&\n#endif"):
        _, diags = run(source)
        assert diags.codes() == ["EP191"], source


def test_elif_after_else_branch_is_inactive():
    result, _ = run("#if 0\na\n#else\nb\n#elif 1\nc\n#endif\nd")
    assert texts(result) == ["b", "d"]


def test_unknown_directive_suggests_close_word():
    _, diags = run("#ifdeff X")
    (d,) = diags
    assert "`#ifdef`" in (d.help or "")


def test_redefinition_with_same_body_is_silent():
    _, diags = run("#define A  (1 + 2)\n#define A (1 + 2)")
    assert len(diags) == 0


def test_invalid_define_name_in_environment_defines():
    diags = Diagnostics()
    pp = Preprocessor({"BAD NAME": "1", "OK": "2"}, diags)
    assert diags.codes() == ["EP125"] and diags.errors[0].span is None
    assert pp.expand("OK") == "2"


def test_missing_space_define_still_defines():
    result, diags = run("#define X+1\nX")
    assert result.expanded[-1] == "+1"


def test_every_registered_code_of_this_area_is_exercised():
    exercised = {c[2] for c in ERROR_CASES} | {"EP121", "EP122", "EP123", "EP132", "EP133", "EP134"}
    ours = {code for code, info in registry().items() if info.area == "preprocessor"}
    assert ours == exercised
    for code in ours:
        number = int(code[2:])
        assert 120 <= number <= 139 or 190 <= number <= 199


# ------------------------------------------------------------------------------------------------
# ppline


@pytest.mark.parametrize(
    "text, directive, name, params, body",
    [
        ("#define X", "define", "X", None, ""),
        ("#define X 1 + 2", "define", "X", None, "1 + 2"),
        ("#define F(a, b) a+b", "define", "F", ("a", "b"), "a+b"),
        ("#define F( a ,b )a", "define", "F", ("a", "b"), "a"),
        ("#define F() 1", "define", "F", (), "1"),
        ("#define F (a) a", "define", "F", None, "(a) a"),  # blank before `(`: object-like
        ("#  ifdef NAME", "ifdef", "NAME", None, ""),
        ("#ifndef NAME trailing", "ifndef", "NAME", None, "trailing"),
        ("#if defined(A) && B", "if", None, None, "defined(A) && B"),
        ('#include "lib/x.glsl"', "include", None, None, '"lib/x.glsl"'),
        ("#", "", None, None, ""),
        ("#defines X", "defines", None, None, "X"),
    ],
    ids=["object-empty", "object", "function", "function-spaced", "no-params", "object-paren-body", "ifdef",
         "ifndef-extra", "if", "include", "null", "prefix-word"],
)
def test_parse_directive(text, directive, name, params, body):
    parsed = parse_directive(text)
    assert (parsed.directive, parsed.name, parsed.params, parsed.body, parsed.error) == (
        directive, name, params, body, None,
    )


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("#define 1X", "Invalid macro name `1X`"),
        ("#define", "Missing macro name"),
        ("#define F(a,", "parameter list"),
        ("#define F(1) x", "parameter list"),
        ("#define F(a, a) x", "Duplicate parameter `a`"),
        ("#undef", "Missing macro name after `#undef`"),
    ],
    ids=["bad-name", "no-name", "unclosed-params", "numeric-param", "duplicate", "undef-no-name"],
)
def test_parse_directive_errors(text, fragment):
    parsed = parse_directive(text)
    assert parsed.error is not None and fragment in parsed.error


_DIRECTIVE_PIECES = ["#", "define", "undef", "ifdef", "if", " ", "\t", "\f", "\v", "A", "x1", "_", "1", "(", ")", ",",
                     "+", "é", "#define ", "(a, b)", "( )", "\\", "\r"]


def _shortcut_is_the_grammar(text: str) -> bool:
    from enigma_pack.resolve.cpp.directives import _simple_define, parse_directive_lark

    fast = _simple_define(text)
    return fast is None or fast == parse_directive_lark(text)


@settings(max_examples=3000, deadline=None, derandomize=True, database=None)
@given(st.lists(st.sampled_from(_DIRECTIVE_PIECES), min_size=1, max_size=14).map("".join))
def test_plain_define_shortcut_equals_the_grammar_on_generated_lines(text):
    assert _shortcut_is_the_grammar(text)
    assert _shortcut_is_the_grammar("#define " + text)


def test_plain_define_shortcut_equals_the_grammar_on_shipped_packs():
    from enigma_pack.resolve.cpp.directives import _simple_define

    root = Path(__file__).resolve().parent.parent
    lines = {line.strip() for f in [*root.glob("packs/**/*.glsl"), *root.glob("packs/**/*.?sh"), *root.glob("tests/packs*/**/*.?sh")]
             for line in f.read_text(encoding="utf-8", errors="replace").split("\n") if line.strip().startswith("#")}
    taken = [line for line in sorted(lines) if _simple_define(line) is not None]
    assert len(taken) > 50  # the shortcut is what most `#define` lines take
    assert all(_shortcut_is_the_grammar(line) for line in sorted(lines))


def test_span_of_continued_directive_covers_all_lines():
    _, diags = run("#error one \\\n  two")
    (d,) = diags
    assert d.span == Span(PROG, 1, 1, 2, 6)
    assert "one   two" in d.message
