"""Java-properties parsing (`parse_properties`) and Iris-style preprocessing (`preprocess_properties`)."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enigma_pack.core.diagnostics import Diagnostics, Severity, Span
from enigma_pack.core.codes import registry
from enigma_pack.parse.properties import parse_properties
from enigma_pack.resolve.properties_pp import preprocess_properties, read_properties

PATH = "shaders/shaders.properties"


def parse(text: str) -> tuple[list[tuple[str, str]], Diagnostics]:
    diags = Diagnostics()
    entries = parse_properties(text, PATH, diags)
    return [(e.key, e.value) for e in entries], diags


# ------------------------------------------------------------------------------------------------
# Properties.load semantics

LOAD_CASES = [
    ("sep-equals", "a=b", [("a", "b")]),
    ("sep-colon", "a:b", [("a", "b")]),
    ("sep-space", "a b", [("a", "b")]),
    ("sep-tab", "a\tb", [("a", "b")]),
    ("sep-blanks-around-equals", "a  =  b", [("a", "b")]),
    ("sep-blank-then-colon", "a :b", [("a", "b")]),
    ("second-equals-is-value", "a==b", [("a", "=b")]),
    ("blank-equals-blank-equals", "a = = b", [("a", "= b")]),
    ("space-sep-then-text-with-equals", "a b=c", [("a", "b=c")]),
    ("empty-value", "a=", [("a", "")]),
    ("key-only", "lonely", [("lonely", "")]),
    ("key-trailing-blank", "lonely   ", [("lonely", "")]),
    ("empty-key", "=v", [("", "v")]),
    ("empty-key-colon-after-blank", "  : v", [("", "v")]),
    ("leading-blanks-ignored", "   \t a=b", [("a", "b")]),
    ("trailing-blanks-kept-in-value", "a=b  ", [("a", "b  ")]),
    ("continuation-drops-leading-blanks", "a=one \\\n     two", [("a", "one two")]),
    ("continuation-in-key", "ke\\\n   y=v", [("key", "v")]),
    ("continuation-before-separator", "key \\\n  = v", [("key", "v")]),
    ("continuation-after-separator", "key = \\\n  v", [("key", "v")]),
    ("continuation-three-lines", "k=a\\\n b\\\n\t c", [("k", "abc")]),
    ("continuation-then-blank-line", "k=a\\\n\nb=c", [("k", "a"), ("b", "c")]),
    ("continuation-at-eof", "k=a\\", [("k", "a")]),
    ("even-backslashes-do-not-continue", "k=a\\\\\nb=c", [("k", "a\\"), ("b", "c")]),
    ("odd-backslashes-continue", "k=a\\\\\\\n b", [("k", "a\\b")]),
    ("unicode-escape", "k=caf\\u00e9", [("k", "café")]),
    ("unicode-escape-upper-hex", "k=\\u00C9", [("k", "É")]),
    ("unicode-escape-in-key", "\\u0041=1", [("A", "1")]),
    ("surrogate-pair", "k=\\uD83D\\uDE00", [("k", "\U0001F600")]),
    ("escaped-equals-in-key", "a\\=b=c", [("a=b", "c")]),
    ("escaped-colon-in-key", "a\\:b:c", [("a:b", "c")]),
    ("escaped-space-in-key", "a\\ b c", [("a b", "c")]),
    ("simple-escapes", "k=\\t\\n\\r\\f", [("k", "\t\n\r\f")]),
    ("unknown-escape-drops-backslash", "k=\\q\\#\\!", [("k", "q#!")]),
    ("escaped-leading-blank-in-value", "k=\\  x", [("k", "  x")]),
    ("hash-comment", "# a=b\nc=d", [("c", "d")]),
    ("bang-comment", "! a=b\nc=d", [("c", "d")]),
    ("indented-comment", "   # a=b\nc=d", [("c", "d")]),
    ("comment-ending-in-backslash-not-continued", "# note \\\nc=d", [("c", "d")]),
    ("bang-comment-ending-in-backslash", "!x\\\nc=d", [("c", "d")]),
    ("hash-inside-value-is-text", "k=a#b", [("k", "a#b")]),
    ("hash-inside-key-is-text", "a#b=c", [("a#b", "c")]),
    ("bang-after-continuation-is-text", "k=a\\\n!b", [("k", "a!b")]),
    ("blank-lines", "\n\n  \n\t\na=b\n\n", [("a", "b")]),
    ("crlf", "a=1\r\nb=2\r\n", [("a", "1"), ("b", "2")]),
    ("cr-only", "a=1\rb=2", [("a", "1"), ("b", "2")]),
    ("crlf-continuation", "a=1\\\r\n  2", [("a", "12")]),
    ("duplicates-in-file-order", "k=1\nj=0\nk=2", [("k", "1"), ("j", "0"), ("k", "2")]),
    ("weird-iris-continuation", "\\\nTest", [("Test", "")]),
    ("empty-file", "", []),
    (
        "id-map-style-value",
        "block.37=red_stained_glass \\\n    blue_stained_glass    \\\n  white_stained_glass",
        [("block.37", "red_stained_glass blue_stained_glass    white_stained_glass")],
    ),
]


@pytest.mark.parametrize("text, expected", [c[1:] for c in LOAD_CASES], ids=[c[0] for c in LOAD_CASES])
def test_properties_load_semantics(text, expected):
    entries, diags = parse(text)
    assert entries == expected
    assert len(diags) == 0


def test_key_and_value_spans_of_simple_entry():
    diags = Diagnostics()
    (entry,) = parse_properties("\n  shadowMapResolution = 2048\n", PATH, diags)
    assert entry.key_span == Span(PATH, 2, 3, 2, 22)
    assert entry.value_span == Span(PATH, 2, 25, 2, 29)


def test_value_span_of_continued_value_ends_on_last_physical_line():
    text = "block.37=red \\\n    blue \\\n  white\nnext=1"
    entries = parse_properties(text, PATH, Diagnostics())
    first = entries[0]
    assert first.value == "red blue white"
    assert (first.value_span.line, first.value_span.column) == (1, 10)
    assert (first.value_span.end_line, first.value_span.end_column) == (3, 8)
    assert entries[1].key_span.line == 4


@pytest.mark.parametrize(
    "text, line, column",
    [("k=", 1, 3), ("k", 1, 2), ("k  ", 1, 4), ("  k =  ", 1, 8)],
    ids=["after-equals", "key-only", "key-then-blanks", "blanks-everywhere"],
)
def test_empty_value_span_points_after_separator(text, line, column):
    (entry,) = parse_properties(text, PATH, Diagnostics())
    assert entry.value == ""
    assert (entry.value_span.line, entry.value_span.column) == (line, column)


def test_empty_key_span_is_on_the_separator():
    (entry,) = parse_properties("   = v", PATH, Diagnostics())
    assert (entry.key, entry.key_span.column, entry.value_span.column) == ("", 4, 6)


def test_malformed_unicode_escape_is_reported_and_later_lines_survive():
    text = "a=1\nbad=caf\\u00e\nc=3\n  d=\\uZZZZ\ne=5"
    diags = Diagnostics()
    entries = parse_properties(text, PATH, diags)
    assert [(e.key, e.value) for e in entries] == [("a", "1"), ("c", "3"), ("e", "5")]
    assert diags.codes() == ["EP121", "EP121"]
    first, second = diags
    assert (first.span.line, first.span.column) == (2, 8)
    assert (second.span.line, second.span.column) == (4, 5)
    assert first.severity is Severity.ERROR
    assert "\\uXXXX" in first.message


def test_malformed_unicode_escape_in_key_drops_entry():
    entries, diags = parse("\\u12=x\nok=1")
    assert entries == [("ok", "1")]
    assert diags.codes() == ["EP121"]


def test_escaped_backslash_before_u_is_not_an_escape():
    entries, diags = parse("k=\\\\u12")
    assert entries == [("k", "\\u12")]
    assert len(diags) == 0


def test_hostile_inputs_never_raise():
    rng = random.Random(1234)
    alphabet = ["\\", "u", "0", "=", ":", " ", "\t", "\n", "\r", "#", "!", "a", "\f", "\x00", "é"]
    for _ in range(300):
        text = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 30)))
        diags = Diagnostics()
        entries = parse_properties(text, PATH, diags)
        assert all(isinstance(e.key, str) for e in entries)
        assert set(diags.codes()) <= {"EP121"}


def test_ep121_is_registered_as_error():
    info = registry()["EP121"]
    assert info.severity is Severity.ERROR
    assert info.area == "preprocessor"


# ------------------------------------------------------------------------------------------------
# Iris PreprocessorTest vectors

# Iris's TEST_ENVIRONMENT_DEFINES (empty value = valueless define).
IRIS_TEST_DEFINES = {
    "MC_OS_WINDOWS": "",
    "MC_VERSION": "11605",
    "MC_GL_VERSION": "460",
    "MC_GLSL_VERSION": "460",
    "MC_GL_RENDERER_GEFORCE": "",
    "MC_GL_VENDOR_NVIDIA": "",
    "MC_RENDER_QUALITY": "1.0",
    "MC_SHADOW_QUALITY": "1.0",
    "MC_NORMAL_MAP": "",
    "MC_SPECULAR_MAP": "",
    "MC_HAND_DEPTH": "0.125",
}

# (id, input, our exact output, entries after Properties.load, why ours differs from Iris's expectation)
IRIS_VECTORS = [
    (
        "testWeirdPropertiesLineContinuation",
        "\\\t\t   \nTest",
        # Iris's test expects `Test\n`; current Iris code (and we) keep the backslash. After trimming it
        # ends the line, so Properties.load reads the same single key `Test` either way.
        "\\\nTest",
        [("Test", "")],
    ),
    (
        "testNormalPropertiesLineContinuation",
        "Test \\\nTest",
        # Iris expects `Test Test\n`; we keep the continuation for Properties.load, which gives the
        # equivalent key `Test`, value `Test`.
        "Test \\\nTest",
        [("Test", "Test")],
    ),
    (
        "testWeirdHashComment",
        "test= #[Comment]",
        # Iris's stale test expects the line unchanged; current Iris code deletes every `#` in a
        # non-directive line, and we follow the code (with an EP123 warning).
        "test= [Comment]",
        [("test", "[Comment]")],
    ),
    ("testHashComment", "# Test\n#test comment\n#1xxx\n", "\n\n\n", []),
    (
        "testPreprocessorDirectives",
        "#if MC_VERSION >= 11300\nblock.1=minecraft:grass_block\n#else\nblock.1=minecraft:grass\n#endif\n",
        "\nblock.1=minecraft:grass_block\n\n\n\n",
        [("block.1", "minecraft:grass_block")],
    ),
    ("testWeirdDefineDoesNotCrash", "# define TEST", "", []),
]


@pytest.mark.parametrize(
    "source, ours, entries", [v[1:] for v in IRIS_VECTORS], ids=[v[0] for v in IRIS_VECTORS]
)
def test_iris_preprocessor_vectors(source, ours, entries):
    diags = Diagnostics()
    out = preprocess_properties(source, PATH, IRIS_TEST_DEFINES, diags)
    assert out == ours
    assert out.count("\n") == source.count("\n")
    parsed = parse_properties(out, PATH, Diagnostics())
    assert [(e.key, e.value) for e in parsed] == entries
    assert not diags.has_errors


@pytest.mark.parametrize(
    "source, trimmed",
    [
        ("# Test\n#test comment\n#1xxx\n", ""),
        ("#if MC_VERSION >= 11300\nblock.1=minecraft:grass_block\n#else\nblock.1=minecraft:grass\n#endif\n",
         "block.1=minecraft:grass_block"),
        ("# define TEST", ""),
    ],
    ids=["testHashComment", "testPreprocessorDirectives", "testWeirdDefineDoesNotCrash"],
)
def test_iris_vectors_after_trim(source, trimmed):
    assert preprocess_properties(source, PATH, IRIS_TEST_DEFINES, Diagnostics()).strip() == trimmed


def test_iris_id_map_vector_block_properties():
    # Iris's format: the `id_maps` test pack's block.properties, preprocessed then loaded.
    source = (
        "#if MC_VERSION >= 11300 || MC_VERSION < 11300\n"
        "layer.translucent=glass_pane    fence    minecraft:wooden_door\n"
        "layer.solid=minecraft:oak_leaves\n"
        "layer.cutout=terrestria:hemlock_leaves\n"
        "layer.cutout_mipped=grass\n"
        "# a comment\n"
        "block.37=red_stained_glass \\\n"
        "    blue_stained_glass    \\\n"
        "  white_stained_glass\n"
        "#else\n"
        "# another comment\n"
        "block.37=minecraft:barrier\n"
        "#endif\n"
    )
    entries = read_properties(source, "shaders/block.properties", IRIS_TEST_DEFINES, Diagnostics())
    got = {e.key: e.value for e in entries}
    assert got["layer.translucent"] == "glass_pane    fence    minecraft:wooden_door"
    assert got["block.37"].split() == ["red_stained_glass", "blue_stained_glass", "white_stained_glass"]
    assert len(entries) == 5
    block = next(e for e in entries if e.key == "block.37")
    assert (block.key_span.line, block.value_span.end_line) == (7, 9)


# ------------------------------------------------------------------------------------------------
# Our preprocessing: line numbers, defines, warnings


def test_lines_keep_their_original_numbers_and_columns():
    source = "#ifdef BLOOM\n  bloom.strength = 2\n#endif\n\n   sun = 1\n"
    diags = Diagnostics()
    entries = read_properties(source, PATH, {"BLOOM": ""}, diags)
    assert [(e.key, e.key_span.line, e.key_span.column) for e in entries] == [
        ("bloom.strength", 2, 3),
        ("sun", 5, 4),
    ]


def test_option_names_in_values_are_expanded():
    source = "program.composite1.enabled=BLOOM\nprogram.composite2.enabled=FOG\nsize=RES\n"
    entries = read_properties(source, PATH, {"BLOOM": "", "RES": "1024"}, Diagnostics())
    assert [(e.key, e.value) for e in entries] == [
        ("program.composite1.enabled", "1"),
        ("program.composite2.enabled", "FOG"),  # not defined: stays a name
        ("size", "1024"),
    ]


def test_empty_define_stays_empty_without_empty_as_one():
    source = "#if defined(DIM)\nk=[DIM]\n#endif"
    entries = read_properties(source, PATH, {"DIM": ""}, Diagnostics(), empty_as_one=False)
    assert [(e.key, e.value) for e in entries] == [("k", "[]")]


def test_defines_inside_the_file_apply_and_are_dropped():
    source = "#define LEVEL 3\n#if LEVEL > 2\nhigh=LEVEL\n#endif\n#undef LEVEL\nafter=LEVEL"
    out = preprocess_properties(source, PATH, {}, Diagnostics())
    assert out.split("\n") == ["", "", "high=3", "", "", "after=LEVEL"]


def test_continuations_survive_preprocessing():
    source = "block.5=stone \\\n   dirt\nk=\\u0041"
    entries = read_properties(source, PATH, {}, Diagnostics())
    assert [(e.key, e.value) for e in entries] == [("block.5", "stone dirt"), ("k", "A")]


def test_name_glued_to_backslash_is_not_expanded_like_iris():
    # Iris replaces `\` by an identifier, so `X\` reads as one word and `X` is not expanded.
    entries = read_properties("a=X\\\n  X", PATH, {"X": "7"}, Diagnostics())
    assert entries[0].value == "X7"


def test_input_containing_our_marker_is_unharmed():
    source = "k=ENIGMA_BACKSLASH_0_ \\\n  more"
    entries = read_properties(source, PATH, {}, Diagnostics())
    assert entries[0].value == "ENIGMA_BACKSLASH_0_ more"


@pytest.mark.parametrize(
    "line, kept",
    [
        ("#ifdef X", True),
        ("#iffy", True),  # prefix match: a directive word starts the line
        ("#defines", True),
        ("#lines are cool", True),
        ("# define X", False),
        ("#comment", False),
        ("#1xxx", False),
        ("#", False),
    ],
    ids=["ifdef", "iffy", "defines", "lines", "spaced-define", "comment", "digit", "bare-hash"],
)
def test_hash_lines_are_directives_only_by_word_prefix(line, kept):
    diags = Diagnostics()
    preprocess_properties(line + "\n", PATH, {}, diags)
    # A kept line reaches the preprocessor: unknown words are reported there (EP128), known ones
    # open a conditional (EP194 unterminated); comments produce nothing from the engine.
    engine_codes = {c for c in diags.codes() if c not in ("EP122",)}
    assert bool(engine_codes) == kept


def test_spaced_directive_comment_warns():
    diags = Diagnostics()
    out = preprocess_properties("x=1\n   # ifdef BLOOM\n# if you want fog, enable FOG\n", PATH, {}, diags)
    assert out == "x=1\n\n\n"
    assert diags.codes() == ["EP122"]
    (d,) = diags
    assert (d.span.line, d.span.column) == (2, 4)
    assert "#ifdef BLOOM" in d.help


def test_hash_in_property_line_warns_and_is_deleted():
    diags = Diagnostics()
    entries = read_properties("  shadowMapResolution=2048 # sharper\n!c #x\n", PATH, {}, diags)
    assert [(e.key, e.value) for e in entries] == [("shadowMapResolution", "2048  sharper")]
    assert diags.codes() == ["EP123"]
    assert (diags.errors, diags.warnings[0].span.column) == ([], 28)


def test_directive_errors_in_properties_are_reported_at_the_file_line():
    diags = Diagnostics()
    preprocess_properties("a=1\n#if 1 +\nb=2\n#endif\n#else\n", PATH, {}, diags)
    assert [(d.code, d.span.line) for d in diags] == [("EP191", 2), ("EP193", 5)]


def test_a_misspelt_defined_in_properties_is_read_as_iris_reads_it():
    """Shrimple's shaders.properties: `!defied(EFFECT_BLUR_DOF)` ends the `#if` expression early
    (EP199, a warning); the branch is taken as Iris takes it, and the file is read on."""
    diags = Diagnostics()
    text = ("#if !defined(EFFECT_BLUR_WATER) && !defied(EFFECT_BLUR_DOF)\n"
            "    program.composite50.enabled=false\n#endif\nsun=false\n")
    entries = read_properties(text, PATH, {}, diags)
    assert [(e.key, e.value) for e in entries] == [("program.composite50.enabled", "false"), ("sun", "false")]
    assert diags.codes() == ["EP199"] and diags.warnings[0].span.line == 1
    entries = read_properties(text, PATH, {"EFFECT_BLUR_WATER": "1"}, Diagnostics())
    assert [e.key for e in entries] == ["sun"]


def test_java_trim_is_not_unicode_strip():
    # Java's trim() strips control characters but not U+00A0; Python's strip() does the opposite.
    out = preprocess_properties("\x01k=v\x02\n\u00a0x=y", PATH, {}, Diagnostics())
    assert out.split("\n") == ["k=v", "\u00a0x=y"]


_PROPERTY_PIECES = ["a", "b", "=", ":", " ", "\t", "\f", "\v", "\n", "\r\n", "\r", "#", "!", "é", "key", "val", "\udc80",
                    "x=y", "  =", ":: ", "block.1=", "minecraft:stone:axis=y", "\\\n", "\\\r\n", "\\", " \\\n",
                    "x\\\n  ", "\\\\", "#x\\\n", " \\\n#y"]


def _by_line_equals_the_grammar(text: str) -> None:
    from enigma_pack.parse.properties import parse_properties_lark

    fast, parsed = Diagnostics(), Diagnostics()
    assert parse_properties(text, "block.properties", fast) == parse_properties_lark(text, "block.properties", parsed)
    assert list(fast) == list(parsed)


@settings(max_examples=3000, deadline=None, derandomize=True, database=None)
@given(st.lists(st.sampled_from(_PROPERTY_PIECES), max_size=16).map("".join))
def test_line_reader_equals_the_grammar_on_generated_text(text):
    # Texts whose backslashes only continue lines take the line reader; the rest (escapes, lone
    # `\r`, a blank line continued) the grammar itself.
    _by_line_equals_the_grammar(text)


def test_line_reader_equals_the_grammar_on_pack_files():
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    files = [*root.glob("packs/**/*.properties"), *root.glob("tests/**/*.properties")]
    assert files
    for f in files:
        text = f.read_text(encoding="utf-8")
        _by_line_equals_the_grammar(text)
        # Without its backslashes every file takes the line reader.
        _by_line_equals_the_grammar(text.replace("\\", ""))
