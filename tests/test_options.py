"""Tests for option discovery, application, profiles and the selection (enigma_pack.resolve.options)."""

from __future__ import annotations

from dataclasses import FrozenInstanceError
from pathlib import Path

import pytest
import yaml

from enigma_pack.core.diagnostics import Diagnostics, Severity, Span
from enigma_pack.core.codes import registry
from enigma_pack.parse.ast import PropEntry
from enigma_pack.resolve.options import (
    CHANGED_MARKER,
    CONFIGURABLE_CONSTS,
    BoolOption,
    OptionValues,
    Profile,
    StringOption,
    apply_options,
    discover_options,
    macro_defines,
    parse_profiles,
    resolve_selection,
)

CODES_FILE = Path(__file__).resolve().parents[1] / "enigma_pack" / "core" / "codes" / "options.yaml"


def discover(text_or_files, diags=None):
    diags = diags if diags is not None else Diagnostics()
    files = {"shaders/a.fsh": text_or_files.split("\n")} if isinstance(text_or_files, str) else text_or_files
    return discover_options(files, diags), diags


def props(text: str, path: str = "shaders/shaders.properties") -> list[PropEntry]:
    """Single-line `key=value` entries with real spans (enough for profile tests)."""
    out = []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        key, _, value = line.partition("=")
        out.append(
            PropEntry(
                key,
                value,
                Span(path, n, 1, n, len(key) + 1),
                Span(path, n, len(key) + 2, n, len(line) + 1),
            )
        )
    return out


def codes(diags: Diagnostics) -> list[str]:
    return [d.code for d in diags]


# --------------------------------------------------------------------------------------------------
# Iris's OptionDiscoverTest vectors (Iris's own expectations)

DISCOVER_VECTORS = [
    # id, source, expected booleans, expected strings {name: (default, allowed)}
    ("testSingleValueDefine", "#define SECRET 0 //[0]", {}, {"SECRET": ("0", ("0",))}),
    ("testAstraLexDefine", "#define SECRET 0//[0]", {}, {"SECRET": ("0", ("0",))}),
    ("testInferredDefaultDefine", "#define OPT 1 //[0]", {}, {"OPT": ("1", ("0", "1"))}),
    ("nonConfigurable-pi-comment", "#define PI 3.14 // It's PI.", {}, {}),
    ("nonConfigurable-pi-bare", "#define PI 3.14", {}, {}),
    ("nonConfigurable-const-no-list", "const int noiseTextureResolution = 512;", {}, {}),
    (
        "nonConfigurable-const-unclosed",
        "const int noiseTextureResolution = 512; // Default noise texture size [",
        {},
        {},
    ),
]


@pytest.mark.parametrize(
    "source, booleans, strings", [v[1:] for v in DISCOVER_VECTORS], ids=[v[0] for v in DISCOVER_VECTORS]
)
def test_iris_discover_vectors(source, booleans, strings):
    opts, _ = discover(source)
    assert {n: o.default for n, o in opts.booleans.items()} == booleans
    assert {n: (o.default, o.allowed) for n, o in opts.strings.items()} == strings


def test_unclosed_allowed_list_is_reported_with_span():
    line = "const int noiseTextureResolution = 512; // Default noise texture size ["
    _, diags = discover(line)
    (d,) = list(diags)
    assert d.code == "EP222" and d.severity is Severity.WARNING
    assert (d.span.path, d.span.line, d.span.column) == ("shaders/a.fsh", 1, line.index("noise") + 1)
    assert "`noiseTextureResolution`" in d.message


# Number-token quirk (§10.3 note): run while this char or the next is a digit, an `f` only when more
# text follows, then Java's float syntax decides; otherwise the scanner falls back to a word.
NUMBER_QUIRKS = [
    ("float-f-suffix-before-comment", "#define X 1.0f // [1.0f 2.0f]", "1.0f"),
    ("int-f-suffix", "#define X 2f // [2f 4f]", "2f"),
    ("negative", "#define X -1 // [-1 0 1]", "-1"),
    ("leading-dot", "#define X .5 // [.5 1]", ".5"),
    ("exponent", "#define X 1e3 // [1e3]", "1e3"),
    ("word-with-digit-swallowed-then-word", "#define X a1 // [a1 b1]", "a1"),
    ("underscore-number-is-word", "#define X 1_000 // [1_000]", "1_000"),
    ("version-like-rejected", "#define X 1.5.2 // [1.5.2]", None),
    ("digit-then-letters-rejected", "#define X 12ab // [12ab]", None),
    ("line-final-f-not-taken", "const float sunPathRotation = 1.0f; // [0.0 1.0f]", "1.0f"),
]


@pytest.mark.parametrize("source, default", [q[1:] for q in NUMBER_QUIRKS], ids=[q[0] for q in NUMBER_QUIRKS])
def test_number_token_quirk(source, default):
    opts, _ = discover(source)
    found = opts.strings.get("X") or opts.strings.get("sunPathRotation")
    assert (found.default if found else None) == default


def test_line_final_f_suffix_leaves_plain_define():
    # `#define X 1.0f` ends in `f` with nothing after it: the number is `1.0`, the `f` is junk, so
    # the line is an ordinary macro (and not worth a diagnostic: it has no allowed list).
    opts, diags = discover("#define X 1.0f")
    assert not opts.strings and not list(diags)


def test_rejected_annotated_value_warns():
    opts, diags = discover("#define X 1.5.2 // [1.5.2]")
    assert not opts.strings
    assert codes(diags) == ["EP223"]


# --------------------------------------------------------------------------------------------------
# Iris's OptionApplyTest vectors

# The Iris vectors end each changed line with Iris's own marker text ("OptionAnnotatedSource:
# Changed option"); that prose is Iris's, so our output carries our marker instead and the tables
# below assert ours in its place.
APPLY_VECTORS = [
    (
        "testWeirdDefine",
        "#define NAME fine // [fine notfine]",
        {"NAME": "notfine"},
        f"#define NAME notfine {CHANGED_MARKER}\n",
    ),
    (
        "testWeirdDefine2",
        "#define MODE_DEFAULT MODE_D // [MODE_A MODE_D]",
        {"MODE_DEFAULT": "MODE_A"},
        f"#define MODE_DEFAULT MODE_A {CHANGED_MARKER}\n",
    ),
    (
        # Indentation is dropped, as in Iris.
        "testNormalDefine",
        "   #define    OPTION       A // [A B C]",
        {"OPTION": "C"},
        f"#define OPTION C {CHANGED_MARKER}\n",
    ),
]


@pytest.mark.parametrize(
    "source, changes, expected", [v[1:] for v in APPLY_VECTORS], ids=[v[0] for v in APPLY_VECTORS]
)
def test_iris_apply_vectors(source, changes, expected):
    lines = source.split("\n")
    opts, _ = discover({"shaders/x.fsh": lines})
    sel = resolve_selection(opts, {}, profile=None, overrides=changes, diags=Diagnostics())
    out = apply_options("shaders/x.fsh", lines, opts, sel.values)
    assert "".join(line + "\n" for line in out) == expected
    assert CHANGED_MARKER == "// enigma-pack: changed option"


# --------------------------------------------------------------------------------------------------
# The `options` test pack of OptionApplyTest, rebuilt from its description (§10.4)

OPTIONS_VSH = """\
#version 120

#define GODRAYS 32 // [16 32 64 128] Number of godrays
#define SHADOWS
#define GRASS_SHADOWS // whether tallgrass casts shadows
//#define GALAXIES
// #define  volumetricLighting
//#define ANNOYING_STUFF
#define UNCONFIRMED_OR_UNUSED
#define VSH
//#define FSH
//#define  // not really a valid define

const int shadowDistance = 128; // [16 32 64 128 256 512]
const float shadowDistanceRenderMul = 1; // [-1 0 1]
const float ambientOcclusionLevel = 1.0; // [0.0 1.0]

void main() {
#ifdef SHADOWS
#endif
#ifdef GRASS_SHADOWS
#endif
#ifndef GALAXIES
#endif
#ifdef volumetricLighting
#endif
#ifdef ANNOYING_STUFF
#endif
#ifdef VSH
#endif
}"""

OPTIONS_FSH = """\
#version 120

//#define VSH
#define FSH

void main() {
#ifdef FSH
#endif
}"""

OPTIONS_PACK = {
    "shaders/gbuffers_basic.vsh": OPTIONS_VSH.split("\n"),
    "shaders/gbuffers_basic.fsh": OPTIONS_FSH.split("\n"),
}
OPTIONS_CHANGES = {
    "SHADOWS": "false",
    "ambientOcclusionLevel": "0.0",
    "shadowDistance": "64",
    "ANNOYING_STUFF": "true",
    "GODRAYS": "16",
}


@pytest.fixture(scope="module")
def options_pack():
    diags = Diagnostics()
    return discover_options(OPTIONS_PACK, diags), diags


EXPECTED_BOOLEANS = [
    # name, default, comment
    ("SHADOWS", True, None),
    ("GRASS_SHADOWS", True, "whether tallgrass casts shadows"),
    ("GALAXIES", False, None),
    ("volumetricLighting", False, None),
    ("ANNOYING_STUFF", False, None),
]


@pytest.mark.parametrize("name, default, comment", EXPECTED_BOOLEANS, ids=[b[0] for b in EXPECTED_BOOLEANS])
def test_options_pack_booleans(options_pack, name, default, comment):
    opts, _ = options_pack
    opt = opts.booleans[name]
    assert (opt.default, opt.comment, opt.kind) == (default, comment, "define")


EXPECTED_STRINGS = [
    ("GODRAYS", "32", ("16", "32", "64", "128"), "Number of godrays", "define"),
    ("shadowDistance", "128", ("16", "32", "64", "128", "256", "512"), None, "const"),
    ("shadowDistanceRenderMul", "1", ("-1", "0", "1"), None, "const"),
    ("ambientOcclusionLevel", "1.0", ("0.0", "1.0"), None, "const"),
]


@pytest.mark.parametrize(
    "name, default, allowed, comment, kind", EXPECTED_STRINGS, ids=[s[0] for s in EXPECTED_STRINGS]
)
def test_options_pack_strings(options_pack, name, default, allowed, comment, kind):
    opts, _ = options_pack
    opt = opts.strings[name]
    assert (opt.default, opt.allowed, opt.comment, opt.kind) == (default, allowed, comment, kind)


def test_options_pack_has_exactly_these_options(options_pack):
    opts, _ = options_pack
    assert set(opts.booleans) == {b[0] for b in EXPECTED_BOOLEANS}
    assert set(opts.strings) == {s[0] for s in EXPECTED_STRINGS}
    assert "UNCONFIRMED_OR_UNUSED" not in opts.booleans  # never tested with #ifdef


@pytest.mark.parametrize("name", ["VSH", "FSH"])
def test_options_pack_ambiguity_warns_with_both_locations(options_pack, name):
    opts, diags = options_pack
    assert opts.get(name) is None
    (warn,) = [d for d in diags if d.code == "EP220" and f"`{name}`" in d.message]
    assert warn.severity is Severity.WARNING
    sites = {loc.path for loc in opts.ambiguous[name]}
    assert sites == {"shaders/gbuffers_basic.vsh", "shaders/gbuffers_basic.fsh"}
    assert len(warn.notes) == 2
    assert any("vsh" in n for n in warn.notes) and any("fsh" in n for n in warn.notes)


def test_options_pack_invalid_define_is_info_only(options_pack):
    _, diags = options_pack
    lineno = OPTIONS_VSH.split("\n").index("//#define  // not really a valid define") + 1
    (info,) = [d for d in diags if d.code == "EP221"]
    assert info.severity is Severity.INFO
    assert (info.span.path, info.span.line, info.span.column) == ("shaders/gbuffers_basic.vsh", lineno, 1)


def test_options_pack_locations_point_at_the_name(options_pack):
    opts, _ = options_pack
    (loc,) = opts.booleans["volumetricLighting"].locations
    line = OPTIONS_VSH.split("\n")[loc.line - 1]
    assert line[loc.column - 1 : loc.end_column - 1] == "volumetricLighting"


APPLIED_VSH = {
    # original line -> expected line after OPTIONS_CHANGES (every other line is unchanged)
    "#define GODRAYS 32 // [16 32 64 128] Number of godrays": f"#define GODRAYS 16 {CHANGED_MARKER}",
    "#define SHADOWS": "//#define SHADOWS",
    "//#define GALAXIES": "////#define GALAXIES",
    "// #define  volumetricLighting": "//// #define  volumetricLighting",
    "//#define ANNOYING_STUFF": "#define ANNOYING_STUFF",
    "//#define FSH": "////#define FSH",
    "const int shadowDistance = 128; // [16 32 64 128 256 512]":
        "const int shadowDistance = 64; // [16 32 64 128 256 512]",
    "const float ambientOcclusionLevel = 1.0; // [0.0 1.0]":
        "const float ambientOcclusionLevel = 0.0; // [0.0 1.0]",
}
APPLIED_FSH = {"//#define VSH": "////#define VSH"}


@pytest.mark.parametrize(
    "path, edits",
    [("shaders/gbuffers_basic.vsh", APPLIED_VSH), ("shaders/gbuffers_basic.fsh", APPLIED_FSH)],
    ids=["vsh", "fsh"],
)
def test_options_pack_apply(options_pack, path, edits):
    opts, _ = options_pack
    sel = resolve_selection(opts, {}, profile=None, overrides=OPTIONS_CHANGES, diags=Diagnostics())
    lines = OPTIONS_PACK[path]
    out = apply_options(path, lines, opts, sel.values)
    assert len(out) == len(lines)
    assert out == [edits.get(line, line) for line in lines]


def test_apply_with_changed_only_equals_apply_with_all_values(options_pack):
    opts, _ = options_pack
    sel = resolve_selection(opts, {}, profile=None, overrides=OPTIONS_CHANGES, diags=Diagnostics())
    lines = OPTIONS_PACK["shaders/gbuffers_basic.vsh"]
    assert apply_options("x", lines, opts, sel.changed) == apply_options("x", lines, opts, sel.values)


# --------------------------------------------------------------------------------------------------
# Boolean application quirks (§6.4)

BOOL_APPLY = [
    # id, line, value, expected
    ("true-uncomments-keeping-rest", "// #define X", "true", " #define X"),
    ("true-strips-extra-slashes", "////#define X // tip", "true", "#define X // tip"),
    ("true-indented-trims-both-ends", "  //#define X  ", "true", "#define X"),
    ("true-already-on-unchanged", "  #define X", "true", "  #define X"),
    ("false-prefixes", "#define X", "false", "//#define X"),
    ("false-prefixes-even-if-commented", "//#define X", "false", "////#define X"),
    ("false-prefixes-indented", "    #define X // tip", "false", "//    #define X // tip"),
]


@pytest.mark.parametrize("line, value, expected", [b[1:] for b in BOOL_APPLY], ids=[b[0] for b in BOOL_APPLY])
def test_boolean_apply(line, value, expected):
    lines = [line, "#ifdef X", "#endif"]
    opts, _ = discover({"shaders/a.fsh": lines})
    assert "X" in opts.booleans
    out = apply_options("shaders/a.fsh", lines, opts, {"X": value})
    assert out == [expected, "#ifdef X", "#endif"]


def test_unreferenced_define_keeps_its_own_default_and_ignores_values():
    lines = ["#define ON", "//#define OFF"]
    opts, _ = discover({"a": lines})
    assert not opts.booleans
    out = apply_options("a", lines, opts, {"ON": "false", "OFF": "true"})
    assert out == ["#define ON", "////#define OFF"]


def test_apply_keeps_line_count_and_terminators():
    lines = ["#define X\n", "#ifdef X\r\n", "plain\n", "#endif"]
    opts, _ = discover({"a": lines})
    out = apply_options("a", lines, opts, {"X": "false"})
    assert out == ["//#define X\n", "#ifdef X\r\n", "plain\n", "#endif"]


def test_const_bool_option_needs_reference_and_edits_first_occurrence():
    lines = [
        "const bool shadowHardwareFiltering = true; // true here",
        "#ifdef shadowHardwareFiltering",
        "#endif",
    ]
    opts, _ = discover({"a": lines})
    opt = opts.booleans["shadowHardwareFiltering"]
    assert (opt.kind, opt.default, opt.comment) == ("const", True, "true here")
    out = apply_options("a", lines, opts, {"shadowHardwareFiltering": "false"})
    assert out[0] == "const bool shadowHardwareFiltering = false; // true here"
    unreferenced, _ = discover({"a": lines[:1]})
    assert not unreferenced.booleans


def test_const_edit_replaces_first_occurrence_after_equals():
    # `1` also appears inside `shadowDistanceRenderMul`'s list and later on the line: only the first
    # match after `=` changes.
    lines = ["const float shadowDistanceRenderMul = 1; // [-1 0 1] 1x"]
    opts, _ = discover({"a": lines})
    assert apply_options("a", lines, opts, {"shadowDistanceRenderMul": "0"}) == [
        "const float shadowDistanceRenderMul = 0; // [-1 0 1] 1x"
    ]


def test_string_option_at_default_is_left_alone():
    lines = ["   #define MODE A // [A B]"]
    opts, _ = discover({"a": lines})
    assert apply_options("a", lines, opts, {"MODE": "A"}) == lines


# --------------------------------------------------------------------------------------------------
# Discovery details

LINE_CASES = [
    # id, lines, expected booleans {name: default}, expected strings {name: default}, expected codes
    ("ifdef-trailing-comment-no-ref", ["#define X // tip", "#ifdef X // why"], {}, {}, ["EP226"]),
    ("if-defined-no-ref", ["//#define X", "#if defined(X)"], {}, {}, ["EP226"]),
    ("elif-defined-no-ref", ["//#define X", "#elif defined X && Y"], {}, {}, ["EP226"]),
    ("spaced-hash-ifdef-no-ref", ["//#define X", "# ifdef X"], {}, {}, ["EP226"]),
    ("internal-flag-no-note", ["#define X", "#if defined(X)"], {}, {}, []),
    ("ifndef-counts", ["//#define X", "#ifndef X"], {"X": False}, {}, []),
    ("ifdef-no-space", ["#define X", "#ifdefX"], {}, {}, []),
    ("leading-comment-value-define", ["//#define X 1 // [0 1]"], {}, {}, ["EP221"]),
    ("commented-plain-constant", ["//#define X 1"], {}, {}, []),
    ("function-like-macro", ["#define F(a) (a*2) // [1]"], {}, {}, []),
    ("expression-value", ["#define X 2.0 * PI // [1.0 2.0]"], {}, {}, ["EP223"]),
    ("define-without-name", ["#define"], {}, {}, ["EP221"]),
    ("define-in-prose", ["float x; // see #define X"], {}, {}, []),
    ("vector-const-annotated", ["const vec3 shadowDistance = vec3(1); // [1]"], {}, {}, ["EP224"]),
    ("vector-const-plain", ["const vec3 sunColor = vec3(1.0);"], {}, {}, []),
    ("unknown-const-annotated", ["const float cloudHeight = 128.0; // [64.0 128.0]"], {}, {}, ["EP224"]),
    ("unknown-const-plain", ["const float cloudHeight = 128.0;"], {}, {}, []),
    # A bracketed note that does not list the const's value is a comment (a public pack's format const)
    ("unknown-const-bracket-note", ["const int colortex8Format = RGBA16F; // [RGB] Previous color | [A] Luminance"],
     {}, {}, []),
    ("unknown-const-list-without-value", ["const float cloudHeight = 128.0; // [64.0 96.0]"], {}, {}, ["EP224"]),
    ("unknown-const-word-list-with-value", ["const int mode = LOW; // [LOW HIGH]"], {}, {}, ["EP224"]),
    ("const-bool-bad-value", ["const bool generateShadowMipmap = 1;"], {}, {}, ["EP225"]),
    ("const-expr-annotated", ["const float sunPathRotation = 2.0 * x; // [0.0 2.0]"], {}, {}, ["EP223"]),
    (
        "const-int-float-type-unchecked",
        ["const int sunPathRotation = 25.0; // [0.0 25.0]"],
        {},
        {"sunPathRotation": "25.0"},
        [],
    ),
    ("doubled-space-empty-entry", ["#define X 1 // [1  2]"], {}, {"X": "1"}, []),
    ("unclosed-define-list", ["#define X 1 // [1 2"], {}, {}, ["EP222"]),
    (
        "garbage",
        ["#ifdef", "const", "#define \x00", "const int = ;", "// #define", "#ifndef  ", "#if defined("],
        {},
        {},
        ["EP221"],
    ),
]


@pytest.mark.parametrize(
    "lines, booleans, strings, expected_codes", [c[1:] for c in LINE_CASES], ids=[c[0] for c in LINE_CASES]
)
def test_discovery_lines(lines, booleans, strings, expected_codes):
    opts, diags = discover({"shaders/a.fsh": lines})
    assert {n: o.default for n, o in opts.booleans.items()} == booleans
    assert {n: o.default for n, o in opts.strings.items()} == strings
    assert sorted(set(codes(diags))) == sorted(set(expected_codes))


def test_allowed_values_split_on_single_spaces():
    opts, _ = discover("#define X 3 // [1  2 ] tip")
    assert opts.strings["X"].allowed == ("1", "", "2", "3")
    assert opts.strings["X"].comment == "tip"


def test_references_are_recorded_per_name_with_spans():
    opts, _ = discover({"a.glsl": ["  #ifdef FOO", "#ifndef FOO"], "b.glsl": ["#ifdef BAR"]})
    found = [(s.path, s.line, s.column) for s in opts.references["FOO"]]
    assert found == [("a.glsl", 1, 10), ("a.glsl", 2, 9)]
    assert list(opts.references) == ["FOO", "BAR"]


def test_reference_in_another_file_is_enough():
    opts, _ = discover({"lib/settings.glsl": ["#define BLOOM // Bloom"], "composite.fsh": ["#ifdef BLOOM"]})
    assert opts.booleans["BLOOM"].comment == "Bloom"


def test_merge_pools_locations_and_keeps_first_comment():
    files = {
        "a.fsh": ["#define X", "#ifdef X"],
        "b.fsh": ["#define X // first tip"],
        "c.fsh": ["#define X // second tip"],
    }
    opts, diags = discover(files)
    opt = opts.booleans["X"]
    assert opt.comment == "first tip"
    assert [s.path for s in opt.locations] == ["a.fsh", "b.fsh", "c.fsh"]
    assert not list(diags)


def test_string_merge_and_ambiguity():
    files = {
        "a": ["#define Q 1 // [1 2] Quality"],
        "b": ["#define Q 1 // [1 2 3]"],
        "c": ["#define R 1 // [1 2]"],
        "d": ["#define R 2 // [1 2]"],
    }
    opts, diags = discover(files)
    assert opts.strings["Q"].allowed == ("1", "2") and len(opts.strings["Q"].locations) == 2
    assert "R" not in opts.strings and codes(diags) == ["EP220"]


def test_conflict_stays_a_conflict_with_a_third_definition():
    # Iris would re-add the option on the third line; we deliberately keep it dropped.
    files = {"a": ["#define X", "#ifdef X"], "b": ["//#define X"], "c": ["//#define X"]}
    opts, diags = discover(files)
    assert "X" not in opts.booleans
    (warn,) = [d for d in diags if d.code == "EP220"]
    assert len(warn.notes) == 3
    assert len(opts.ambiguous["X"]) == 3


def test_booleans_and_strings_are_separate_namespaces():
    opts, _ = discover({"a": ["#define X", "#ifdef X"], "b": ["#define X 1 // [1 2]"]})
    assert "X" in opts.booleans and "X" in opts.strings
    assert isinstance(opts.get("X"), BoolOption)
    assert not opts.ambiguous


def test_configurable_const_list():
    assert {"shadowMapResolution", "noiseTextureResolution", "superSamplingLevel"} <= CONFIGURABLE_CONSTS
    assert {"shadowcolor7Mipmap", "shadowColor0MinMagNearest", "shadowHardwareFiltering3"} <= (
        CONFIGURABLE_CONSTS
    )
    assert "shadowcolor8Mipmap" not in CONFIGURABLE_CONSTS and "colortex0Format" not in CONFIGURABLE_CONSTS
    assert len(CONFIGURABLE_CONSTS) == 25 + 7 * 8


# --------------------------------------------------------------------------------------------------
# Values and the selection


@pytest.fixture()
def small_pack():
    lines = [
        "#define SHADOWS // Shadows",
        "//#define BLOOM",
        "#define GODRAYS 32 // [16 32 64]",
        "const float sunPathRotation = 0.0; // [-20.0 0.0 20.0]",
        "#ifdef SHADOWS",
        "#endif",
        "#ifdef BLOOM",
        "#endif",
    ]
    opts, _ = discover({"shaders/lib/settings.glsl": lines})
    return opts


def test_defaults_selection(small_pack):
    sel = resolve_selection(small_pack, {}, profile=None, overrides={}, diags=Diagnostics())
    assert sel.values == {"SHADOWS": "true", "BLOOM": "false", "GODRAYS": "32", "sunPathRotation": "0.0"}
    assert sel.changed == {} and sel.profile is None and sel.disabled_programs == ()


OVERRIDE_CASES = [
    # id, overrides, expected changed, expected codes
    ("bool-words", {"SHADOWS": "false", "BLOOM": "true"}, {"SHADOWS": "false", "BLOOM": "true"}, []),
    ("bool-numeric-warns", {"BLOOM": "1", "SHADOWS": "0"}, {"BLOOM": "true", "SHADOWS": "false"}, ["EP227"]),
    ("bool-invalid-error", {"BLOOM": "yes"}, {}, ["EP228"]),
    ("string-allowed", {"GODRAYS": "64"}, {"GODRAYS": "64"}, []),
    ("string-not-allowed-warns-but-applies", {"GODRAYS": "48"}, {"GODRAYS": "48"}, ["EP229"]),
    ("default-value-not-changed", {"GODRAYS": "32", "SHADOWS": "true"}, {}, []),
    ("unknown-option-error", {"SHADOW": "false"}, {}, ["EP230"]),
]


@pytest.mark.parametrize(
    "overrides, changed, expected_codes", [c[1:] for c in OVERRIDE_CASES], ids=[c[0] for c in OVERRIDE_CASES]
)
def test_overrides(small_pack, overrides, changed, expected_codes):
    diags = Diagnostics()
    sel = resolve_selection(small_pack, {}, profile=None, overrides=overrides, diags=diags)
    assert sel.changed == changed
    assert sorted(set(codes(diags))) == expected_codes


def test_unknown_option_suggests_and_uses_override_span(small_pack):
    diags = Diagnostics()
    where = Span("shaders/shaderbundle.yml", 4, 3)
    resolve_selection(
        small_pack, {}, profile=None, overrides={"SHADOW": "false"}, diags=diags, override_span=where
    )
    (d,) = list(diags)
    assert d.severity is Severity.ERROR and d.span == where
    assert d.message == "Unknown option `SHADOW`; did you mean `SHADOWS`?"
    assert d.help.startswith("Did you mean `SHADOWS`?")


def test_override_of_ambiguous_name_explains(options_pack):
    opts, _ = options_pack
    diags = Diagnostics()
    resolve_selection(opts, {}, profile=None, overrides={"VSH": "true"}, diags=diags)
    (d,) = list(diags)
    assert d.code == "EP230" and "different defaults" in d.notes[0]


# --------------------------------------------------------------------------------------------------
# Profiles

PROFILES = """\
profile.LOW=!SHADOWS   GODRAYS=16 !program.composite2 !program.deferred1
profile.MEDIUM=profile.LOW SHADOWS GODRAYS:32
profile.HIGH=profile.MEDIUM BLOOM=true GODRAYS=64 sunPathRotation=20.0
profile.ULTRA=BLOOM=true profile.HIGH
screen=SHADOWS BLOOM
"""


@pytest.fixture()
def profiles(small_pack):
    diags = Diagnostics()
    return parse_profiles(props(PROFILES), small_pack, diags), diags


def test_profile_tokens(profiles):
    profs, diags = profiles
    assert list(profs) == ["LOW", "MEDIUM", "HIGH", "ULTRA"]
    low = profs["LOW"]
    assert low.values == {"SHADOWS": "false", "GODRAYS": "16"}
    assert low.disabled_programs == ("composite2", "deferred1")
    assert low.inherits == () and low.span.line == 1
    assert not list(diags)


def test_profile_inheritance_is_flattened(profiles):
    profs, _ = profiles
    assert profs["MEDIUM"].values == {"SHADOWS": "true", "GODRAYS": "32"}
    assert profs["MEDIUM"].disabled_programs == ("composite2", "deferred1")
    high = profs["HIGH"]
    assert high.inherits == ("MEDIUM",)
    assert high.values == {"SHADOWS": "true", "GODRAYS": "64", "BLOOM": "true", "sunPathRotation": "20.0"}


def test_own_tokens_override_inherited_ones_wherever_written(small_pack):
    # B writes its own GODRAYS before `profile.A`; inherited values are laid down first regardless
    # (Iris would let the later-positioned inherited value win).
    text = "profile.A=GODRAYS=16 BLOOM\nprofile.B=GODRAYS=64 profile.A"
    profs = parse_profiles(props(text), small_pack, Diagnostics())
    assert profs["B"].values == {"GODRAYS": "64", "BLOOM": "true"}
    assert profs["B"].inherits == ("A",)


def test_later_own_tokens_override_earlier(small_pack):
    profs = parse_profiles(props("profile.P=BLOOM !BLOOM GODRAYS=16 GODRAYS=64"), small_pack, Diagnostics())
    assert profs["P"].values == {"BLOOM": "false", "GODRAYS": "64"}


def test_duplicate_profile_key_last_value_first_position(small_pack):
    text = "profile.A=BLOOM\nprofile.B=!BLOOM\nprofile.A=!SHADOWS"
    profs = parse_profiles(props(text), small_pack, Diagnostics())
    assert list(profs) == ["A", "B"] and profs["A"].values == {"SHADOWS": "false"}


def test_profile_cycle_is_an_error_and_still_returns(small_pack):
    diags = Diagnostics()
    text = "profile.A=profile.B BLOOM\nprofile.B=profile.A !SHADOWS"
    profs = parse_profiles(props(text), small_pack, diags)
    (d,) = [d for d in diags if d.code == "EP232"]
    assert d.severity is Severity.ERROR and "`A` -> `B` -> `A`" in d.message
    assert d.span.line == 2 and d.span.column == len("profile.B=") + 1
    assert profs["A"].values == {"SHADOWS": "false", "BLOOM": "true"}
    assert profs["B"].values == {"SHADOWS": "false"}


def test_profile_self_inheritance_is_a_cycle(small_pack):
    diags = Diagnostics()
    parse_profiles(props("profile.A=profile.A BLOOM"), small_pack, diags)
    assert codes(diags) == ["EP232"]


def test_profile_diamond_is_fine(small_pack):
    # Iris's shared parent list would flag this diamond as recursion; it is not a cycle.
    text = "profile.D=BLOOM\nprofile.B=profile.D\nprofile.C=profile.D\nprofile.A=profile.B profile.C"
    diags = Diagnostics()
    profs = parse_profiles(props(text), small_pack, diags)
    assert not list(diags) and profs["A"].values == {"BLOOM": "true"}


def test_deep_profile_chain_does_not_crash(small_pack):
    text = "\n".join(f"profile.P{i}=profile.P{i + 1}" for i in range(400)) + "\nprofile.P400=BLOOM"
    diags = Diagnostics()
    profs = parse_profiles(props(text), small_pack, diags)
    assert len(profs) == 401 and "EP232" in codes(diags)


PROFILE_TOKEN_CASES = [
    # id, value, expected values, expected codes
    ("tokens-split-on-runs-of-spaces", "BLOOM    \t GODRAYS=16", {"BLOOM": "true", "GODRAYS": "16"}, []),
    ("unknown-option-warns", "BLOM", {}, ["EP233"]),
    ("unknown-negated-warns", "!BLOM", {}, ["EP233"]),
    ("bare-string-option-warns", "GODRAYS", {}, ["EP236"]),
    ("negated-string-option-warns", "!GODRAYS", {}, ["EP236"]),
    ("bool-numeric-warns", "BLOOM=1", {"BLOOM": "true"}, ["EP227"]),
    ("bool-invalid-warns", "BLOOM=on", {}, ["EP235"]),
    ("string-not-allowed-warns", "GODRAYS=48", {"GODRAYS": "48"}, ["EP229"]),
    ("colon-separator", "GODRAYS:64 BLOOM:false", {"GODRAYS": "64", "BLOOM": "false"}, []),
    ("unknown-parent-errors", "profile.MEDUIM", {}, ["EP234"]),
]


@pytest.mark.parametrize(
    "value, values, expected_codes",
    [c[1:] for c in PROFILE_TOKEN_CASES],
    ids=[c[0] for c in PROFILE_TOKEN_CASES],
)
def test_profile_token_cases(small_pack, value, values, expected_codes):
    diags = Diagnostics()
    profs = parse_profiles(props(f"profile.P={value}\nprofile.MEDIUM=BLOOM"), small_pack, diags)
    assert profs["P"].values == values
    assert sorted(set(codes(diags))) == expected_codes


def test_unknown_profile_option_has_did_you_mean_and_token_span(small_pack):
    diags = Diagnostics()
    parse_profiles(props("profile.LOW=BLOOM !SHADOW"), small_pack, diags)
    (d,) = list(diags)
    assert d.code == "EP233" and d.help == "Did you mean `SHADOWS`?"
    start = len("profile.LOW=BLOOM ") + 1
    assert (d.span.line, d.span.column, d.span.end_column) == (1, start, start + len("!SHADOW"))


def test_empty_profile_name_warns(small_pack):
    diags = Diagnostics()
    assert parse_profiles(props("profile.=BLOOM"), small_pack, diags) == {}
    assert codes(diags) == ["EP237"]


# --------------------------------------------------------------------------------------------------
# Precedence: defaults < profile < overrides


def test_precedence_defaults_profile_overrides(small_pack, profiles):
    profs, _ = profiles
    diags = Diagnostics()
    sel = resolve_selection(small_pack, profs, profile="LOW", overrides={"GODRAYS": "64"}, diags=diags)
    assert sel.values["SHADOWS"] == "false"  # profile beats default
    assert sel.values["GODRAYS"] == "64"  # override beats profile
    assert sel.values["BLOOM"] == "false" and sel.values["sunPathRotation"] == "0.0"  # defaults remain
    assert sel.changed == {"SHADOWS": "false", "GODRAYS": "64"}
    assert sel.profile == "LOW" and sel.disabled_programs == ("composite2", "deferred1")
    assert not list(diags)


def test_override_can_restore_a_default_over_a_profile(small_pack, profiles):
    profs, _ = profiles
    sel = resolve_selection(
        small_pack, profs, profile="LOW", overrides={"SHADOWS": "true"}, diags=Diagnostics()
    )
    assert sel.values["SHADOWS"] == "true" and "SHADOWS" not in sel.changed


def test_unknown_profile_is_error_with_suggestion(small_pack, profiles):
    profs, _ = profiles
    diags = Diagnostics()
    sel = resolve_selection(small_pack, profs, profile="HGIH", overrides={}, diags=diags)
    (d,) = list(diags)
    assert d.code == "EP231" and d.severity is Severity.ERROR
    assert d.message == "Unknown profile `HGIH`; did you mean `HIGH`? (profiles: LOW, MEDIUM, HIGH, ULTRA)"
    assert d.help == "Did you mean `HIGH`?"
    assert d.notes == ("known profiles: `LOW`, `MEDIUM`, `HIGH`, `ULTRA`",)
    assert sel.profile is None and sel.changed == {}


def test_a_profile_in_the_wrong_case_is_suggested(small_pack, profiles):
    profs, _ = profiles
    diags = Diagnostics()
    resolve_selection(small_pack, profs, profile="high", overrides={}, diags=diags)
    (d,) = list(diags)
    assert d.help == "Did you mean `HIGH`?"


def test_without_profile_the_matching_profile_is_reported(small_pack, profiles):
    profs, _ = profiles
    sel = resolve_selection(
        small_pack, profs, profile=None, overrides={"SHADOWS": "false", "GODRAYS": "16"}, diags=Diagnostics()
    )
    assert sel.profile == "LOW" and sel.disabled_programs == ("composite2", "deferred1")
    # More constrained profiles are tried first: HIGH (4 values) before MEDIUM (2 values).
    sel = resolve_selection(
        small_pack,
        profs,
        profile=None,
        overrides={"BLOOM": "true", "GODRAYS": "64", "sunPathRotation": "20.0"},
        diags=Diagnostics(),
    )
    assert sel.profile == "HIGH"
    sel = resolve_selection(small_pack, profs, profile=None, overrides={"GODRAYS": "64"}, diags=Diagnostics())
    assert sel.profile is None and sel.disabled_programs == ()


def test_profile_then_apply_end_to_end(small_pack, profiles):
    profs, _ = profiles
    sel = resolve_selection(small_pack, profs, profile="HIGH", overrides={}, diags=Diagnostics())
    lines = ["#define SHADOWS // Shadows", "//#define BLOOM", "#define GODRAYS 32 // [16 32 64]",
             "const float sunPathRotation = 0.0; // [-20.0 0.0 20.0]"]
    assert apply_options("shaders/lib/settings.glsl", lines, small_pack, sel.values) == [
        "#define SHADOWS // Shadows",
        "#define BLOOM",
        f"#define GODRAYS 64 {CHANGED_MARKER}",
        "const float sunPathRotation = 20.0; // [-20.0 0.0 20.0]",
    ]


def test_macro_defines(small_pack):
    sel = resolve_selection(small_pack, {}, profile=None, overrides={"SHADOWS": "false", "BLOOM": "true"},
                            diags=Diagnostics())
    assert macro_defines(small_pack, sel) == {"BLOOM": "1", "GODRAYS": "32", "sunPathRotation": "0.0"}


def test_records_are_frozen():
    opt = StringOption("A", "1", ("1",), None, "define", ())
    with pytest.raises(AttributeError):
        opt.default = "2"  # type: ignore[misc]
    prof = Profile("P", {}, (), Span("x"), ())
    with pytest.raises(AttributeError):
        prof.name = "Q"  # type: ignore[misc]
    values = OptionValues({}, None, (), {})
    assert values.profile is None
    with pytest.raises(FrozenInstanceError):
        values.profile = "P"  # type: ignore[misc]


# --------------------------------------------------------------------------------------------------
# Code registry


def test_codes_registered_in_range_with_docs():
    data = yaml.safe_load(CODES_FILE.read_text(encoding="utf-8"))
    assert set(data) == {f"EP{n}" for n in range(220, 238)}
    reg = registry()
    for code, body in data.items():
        assert reg[code].area == "options"
        for key in ("name", "severity", "summary", "what", "why", "example", "fix"):
            assert str(body[key]).strip(), (code, key)


# --------------------------------------------------------------------------------------------------
# No input raises


def test_random_lines_never_raise():
    import random

    rnd = random.Random(7)
    pieces = ["#define", " ", "//", "/", "#ifdef", "#ifndef", "const", "int", "bool", "vec3", "=", ";",
              "[", "]", "1", "0.5", "f", "X", "-", "\t", "\u2003", "\x00", "(", "true", "profile.", "!", ":"]
    for _ in range(1500):
        line = "".join(rnd.choice(pieces) for _ in range(rnd.randint(0, 10)))
        lines = [line, "#ifdef X"]
        diags = Diagnostics()
        opts = discover_options({"a": lines}, diags)
        assert len(apply_options("a", lines, opts, {"X": "false"})) == 2
        entry = PropEntry("profile.A", line, Span("p", 1, 1), Span("p", 1, 11))
        profs = parse_profiles([entry], opts, diags)
        resolve_selection(opts, profs, profile="A", overrides={"X": line[:2]}, diags=diags)
