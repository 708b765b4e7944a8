"""Comment directives, const directives and the render-target format table."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from enigma_pack.core.diagnostics import Diagnostics, Span
from enigma_pack.core.codes import registry
from enigma_pack.core.formats import ALIASES, FORMATS, canonical_format
from enigma_pack.parse.ast import SourceLine
from enigma_pack.resolve.directives import (
    DirectiveState,
    apply_const_directives,
    find_comment_directive,
    program_directives,
    read_comment_directives,
    scan_const_directives,
)

PATH = "shaders/composite.fsh"


def _lines(text: str, path: str = PATH) -> list[SourceLine]:
    return [SourceLine(t, path, i + 1) for i, t in enumerate(text.split("\n"))]


def _check_shape(diags: Diagnostics) -> None:
    """Every message follows the house shape, and every code is one of ours."""
    for d in diags:
        assert "EP170" <= d.code <= "EP189", d.code
        assert not d.message.endswith("."), d.message
        assert d.message[0].isupper() or d.message[0] == "`", d.message
        if d.help:
            assert not d.help.endswith("."), d.help


def _comment(text: str) -> tuple:
    diags = Diagnostics()
    result = read_comment_directives(_lines(text), diags)
    _check_shape(diags)
    return result, diags


def _consts(text: str, expanded: str | None = None) -> tuple[DirectiveState, Diagnostics, dict]:
    lines = _lines(text)
    directives = scan_const_directives(lines, (expanded or text).split("\n"))
    diags = Diagnostics()
    state = DirectiveState()
    apply_const_directives(state, directives, diags)
    program = program_directives(directives, diags)
    _check_shape(diags)
    return state, diags, program


# ---------------------------------------------------------------------------------------------------
# Grammar


def test_grammar_is_conflict_free_in_strict_lalr():
    pytest.importorskip("interegular")
    from lark import Lark

    from enigma_pack._paths import grammar_path

    parser = Lark.open(
        str(grammar_path("directives")),
        parser="lalr",
        strict=True,
        propagate_positions=True,
        start=["render_targets", "draw_buffers", "word", "const_value"],
    )
    assert parser.parse("vec4(1.0, 2f, -3e2, .5)", start="const_value").data == "call"


# ---------------------------------------------------------------------------------------------------
# 1. Comment directives: Iris's CommentDirectiveParser test vectors

IRIS_COMMENT_VECTORS = [
    # id, key, input, expected raw value (None = no directive)
    ("normal-text", "DRAWBUFFERS",
     "Some normal text that doesn't contain a DRAWBUFFERS directive of any sort", None),
    ("partial-directive", "DRAWBUFFERS",
     "Some normal text that doesn't contain a /* DRAWBUFFERS: directive of any sort", None),
    ("bad-spacing", "DRAWBUFFERS",
     "/*DRAWBUFFERS:321*/ OptiFine will detect this directive, but ShadersMod will not...", "321"),
    ("match-at-end", "DRAWBUFFERS",
     "A line containing a drawbuffers directive: /* DRAWBUFFERS:321 */", "321"),
    ("match-at-start", "DRAWBUFFERS",
     "/* DRAWBUFFERS:31 */ This is a line containing a drawbuffers directive", "31"),
    ("match-in-middle", "DRAWBUFFERS",
     "This is a line /* DRAWBUFFERS:31 */ containing a drawbuffers directive", "31"),
    ("empty-match", "DRAWBUFFERS",
     "/* DRAWBUFFERS: */ This is a line containing an invalid but still matching drawbuffers directive", ""),
    # Iris's own test is broken: it expects `3`, but it searches DRAWBUFFERS in a text that only holds
    # `TEST:` directives, so the real result is empty. We assert the real behaviour.
    ("duplicates-broken-vector", "DRAWBUFFERS",
     "/* TEST:2 */ This line contains multiple directives, the last one should be used /* TEST:3 */", None),
    ("multi-line", "RENDERTARGETS",
     "/* Here's a random comment line */\n/* RENDERTARGETS:Duplicate handling? */\nuniform sampler2D test;\n"
     "/* RENDERTARGETS:Duplicate handling within a line? */ Let's see /* RENDERTARGETS:It works */\n",
     "It works"),
    ("bsl-composite6", "DRAWBUFFERS", "    /*DRAWBUFFERS:12*/", "12"),
]


@pytest.mark.parametrize(
    "key, text, expected", [v[1:] for v in IRIS_COMMENT_VECTORS], ids=[v[0] for v in IRIS_COMMENT_VECTORS]
)
def test_iris_comment_directive_vectors(key, text, expected):
    match = find_comment_directive(text, key)
    assert (None if match is None else match.value) == expected


@pytest.mark.parametrize(
    "text, buffers, key, codes",
    [
        ("/*DRAWBUFFERS:321*/ OptiFine will detect this directive", (3, 2, 1), "DRAWBUFFERS", []),
        ("    /*DRAWBUFFERS:12*/", (1, 2), "DRAWBUFFERS", []),
        ("/* DRAWBUFFERS: */ text", (), "DRAWBUFFERS", ["EP174"]),
        ("/* DRAWBUFFERS: directive of any sort", None, None, ["EP177"]),
        # The multi-line vector's winning value is not a list of integers; Iris fails to load it.
        (IRIS_COMMENT_VECTORS[8][2], None, "RENDERTARGETS", ["EP176", "EP176", "EP172"]),
    ],
    ids=["bad-spacing", "bsl-composite6", "empty-match", "partial", "multi-line"],
)
def test_iris_vectors_through_reader(text, buffers, key, codes):
    result, diags = _comment(text)
    assert result.draw_buffers == buffers
    assert result.draw_buffers_key == key
    assert diags.codes() == codes


DRAW_BUFFER_CASES = [
    # id, source, expected buffers, expected key, expected codes
    ("rt-plain", "/* RENDERTARGETS: 0,1 */", (0, 1), "RENDERTARGETS", []),
    ("rt-spaces-warn", "/* RENDERTARGETS: 0, 1 */", (0, 1), "RENDERTARGETS", ["EP170"]),
    ("rt-two-digit", "/* RENDERTARGETS: 12,15 */", (12, 15), "RENDERTARGETS", []),
    ("rt-order-kept", "/* RENDERTARGETS: 4,0,2 */", (4, 0, 2), "RENDERTARGETS", []),
    ("rt-out-of-range", "/* RENDERTARGETS: 0,16 */", (0,), "RENDERTARGETS", ["EP171"]),
    ("rt-negative", "/* RENDERTARGETS: -1 */", (), "RENDERTARGETS", ["EP171", "EP174"]),
    ("rt-duplicate", "/* RENDERTARGETS: 0,2,0 */", (0, 2), "RENDERTARGETS", ["EP173"]),
    ("rt-empty", "/* RENDERTARGETS: */", (), "RENDERTARGETS", ["EP174"]),
    ("rt-fraction", "/* RENDERTARGETS: 0,1.5 */", None, "RENDERTARGETS", ["EP172"]),
    ("rt-double-comma", "/* RENDERTARGETS: 0,,1 */", None, "RENDERTARGETS", ["EP172"]),
    ("rt-over-lines", "/*\n   RENDERTARGETS: 0,1\n*/", (0, 1), "RENDERTARGETS", []),
    ("db-plain", "/* DRAWBUFFERS:034 */", (0, 3, 4), "DRAWBUFFERS", []),
    ("db-comma", "/* DRAWBUFFERS:0,1 */", None, "DRAWBUFFERS", ["EP172"]),
    ("db-letter", "/* DRAWBUFFERS:0x */", None, "DRAWBUFFERS", ["EP172"]),
    ("db-dot", "/* DRAWBUFFERS:0.1 */", None, "DRAWBUFFERS", ["EP172"]),
    ("db-space-warn", "/* DRAWBUFFERS:0 1 */", (0, 1), "DRAWBUFFERS", ["EP170"]),
    ("db-duplicate", "/* DRAWBUFFERS:00 */", (0,), "DRAWBUFFERS", ["EP173"]),
    ("later-rt-wins", "/* DRAWBUFFERS:01 */\nvoid main() {}\n/* RENDERTARGETS: 2 */",
     (2,), "RENDERTARGETS", ["EP176"]),
    ("later-db-wins", "/* RENDERTARGETS: 2 */\n/* DRAWBUFFERS:01 */", (0, 1), "DRAWBUFFERS", ["EP176"]),
    ("last-in-line-comment", "/* RENDERTARGETS: 0 */\n// RENDERTARGETS: 1", None, None, ["EP177", "EP176"]),
    ("unclosed", "/* RENDERTARGETS: 0", None, None, ["EP177"]),
    ("prose-mention", "/* writes RENDERTARGETS: see below */", None, None, []),
    ("absent", "void main() { gl_FragData[0] = vec4(1.0); }", None, None, []),
    ("repeated-same-key", "/* RENDERTARGETS: 0 */\n/* RENDERTARGETS: 1 */", (1,), "RENDERTARGETS", ["EP176"]),
]


@pytest.mark.parametrize(
    "text, buffers, key, codes", [c[1:] for c in DRAW_BUFFER_CASES], ids=[c[0] for c in DRAW_BUFFER_CASES]
)
def test_draw_buffers(text, buffers, key, codes):
    result, diags = _comment(text)
    assert result.draw_buffers == buffers
    assert result.draw_buffers_key == key
    assert sorted(diags.codes()) == sorted(codes)


RENDER_STATE_CASES = [
    # id, source, field, expected value, expected codes
    ("depth-test", "/* DEPTH_TEST: LEQUAL */", "depth_test", "LEQUAL", []),
    ("depth-test-lowercase", "/* DEPTH_TEST: greater */", "depth_test", "GREATER", []),
    ("depth-test-off", "/*DEPTH_TEST:OFF*/", "depth_test", "OFF", []),
    ("depth-test-unknown", "/* DEPTH_TEST: LESSEQUAL */", "depth_test", None, ["EP175"]),
    ("depth-write-true", "/* DEPTH_WRITE: true */", "depth_write", True, []),
    ("depth-write-false", "/* DEPTH_WRITE: FALSE */", "depth_write", False, []),
    ("depth-write-number", "/* DEPTH_WRITE: 1 */", "depth_write", None, ["EP175"]),
    ("cull-none", "/* CULLFACE: NONE */", "cull_face", "NONE", []),
    ("cull-unknown", "/* CULLFACE: BAKC */", "cull_face", None, ["EP175"]),
    ("blend-reverse", "/* BLEND: REVERSE_SUBTRACT */", "blend_op", "REVERSE_SUBTRACT", []),
    ("blend-two-words", "/* BLEND: ADD MAX */", "blend_op", None, ["EP172"]),
    ("blend-empty", "/* BLEND: */", "blend_op", None, ["EP172"]),
    ("blend-last-wins", "/* BLEND: ADD */\n/* BLEND: MAX */", "blend_op", "MAX", ["EP176"]),
]


@pytest.mark.parametrize(
    "text, attr, expected, codes", [c[1:] for c in RENDER_STATE_CASES], ids=[c[0] for c in RENDER_STATE_CASES]
)
def test_render_state_directives(text, attr, expected, codes):
    result, diags = _comment(text)
    assert getattr(result, attr) == expected
    assert diags.codes() == codes


def test_unknown_word_suggests_nearest():
    _, diags = _comment("/* DEPTH_TEST: LESSEQUAL */")
    (diag,) = list(diags)
    assert diag.help == "Did you mean `LEQUAL`?"
    assert diag.message == "Unknown `DEPTH_TEST` value `LESSEQUAL`"


def test_spans_point_at_real_file_line_and_column():
    lines = [
        SourceLine("#version 330", "shaders/composite.fsh", 1),
        SourceLine("void main() {}", "shaders/lib/out.glsl", 7),
        SourceLine("  /* RENDERTARGETS: 0,16 */", "shaders/lib/out.glsl", 8),
        SourceLine("/* CULLFACE: FRONT */", "shaders/composite.fsh", 3),
    ]
    diags = Diagnostics()
    result = read_comment_directives(lines, diags)
    assert result.spans["RENDERTARGETS"] == Span("shaders/lib/out.glsl", 8, 6, 8, 25)
    assert result.spans["CULLFACE"] == Span("shaders/composite.fsh", 3, 4, 3, 19)
    (diag,) = list(diags)
    assert diag.code == "EP171"
    assert diag.message == "Render target index 16 is out of range"
    assert diag.help == "Use a colortex index from 0 to 15"
    assert diag.span == Span("shaders/lib/out.glsl", 8, 23, 8, 25)


def test_spaces_warning_names_iris_and_fix():
    _, diags = _comment("/* RENDERTARGETS: 0, 1 */")
    (diag,) = list(diags)
    assert "Iris" in diag.message
    assert diag.help == "Write `RENDERTARGETS: 0,1`"
    assert (diag.span.line, diag.span.column) == (1, 21)


# ---------------------------------------------------------------------------------------------------
# 2. Const directives: the line scan

SCAN_CASES = [
    # id, line, expected (type, name, value) or None
    ("int-with-option-comment", "const int shadowMapResolution = 2048; // [1024 2048 4096]",
     ("int", "shadowMapResolution", "2048")),
    ("indented-negative", "    const float sunPathRotation = -40.0;", ("float", "sunPathRotation", "-40.0")),
    ("extra-spaces", "const   vec4   colortex1ClearColor   =  vec4(1.0, 1.0, 1.0, 1.0) ;",
     ("vec4", "colortex1ClearColor", "vec4(1.0, 1.0, 1.0, 1.0)")),
    ("in-comment-block", "const int colortex0Format = RGBA16F;", ("int", "colortex0Format", "RGBA16F")),
    ("comment-opener-first", "/* const int colortex0Format = RGBA16F; */", None),
    ("bool", "const bool colortex6Clear = false;", ("bool", "colortex6Clear", "false")),
    ("ivec3", "const ivec3 workGroups = ivec3(16, 16, 1);", ("ivec3", "workGroups", "ivec3(16, 16, 1)")),
    ("vec2", "const vec2 workGroupsRender = vec2(0.5, 0.5);", ("vec2", "workGroupsRender", "vec2(0.5, 0.5)")),
    ("hlsl-float4", "const float4 colortex1ClearColor = float4(0.0, 0.0, 1.0, 1.0);",
     ("float4", "colortex1ClearColor", "float4(0.0, 0.0, 1.0, 1.0)")),
    ("vec3-not-a-directive-type", "const vec3 sunColor = vec3(1.0);", None),
    ("no-assignment", "const float x;", None),
    ("uniform", "uniform float x = 1.0;", None),
    ("const-prefix-word", "constant float x = 1.0;", None),
    ("type-prefix-word", "const floaty x = 1.0;", None),
    ("empty-name", "const int = 5;", None),
    ("dotted-name", "const int a.b = 5;", None),
    ("first-statement-only", "const int a = 1; const int b = 2;", ("int", "a", "1")),
    ("semicolon-before-equals", "const int a; b = 2;", None),
]


@pytest.mark.parametrize("line, expected", [c[1:] for c in SCAN_CASES], ids=[c[0] for c in SCAN_CASES])
def test_scan_const_directives(line, expected):
    found = scan_const_directives(_lines(line), [line])
    got = [(d.type, d.name, d.value) for d in found]
    assert got == ([expected] if expected else [])


def test_scan_uses_expanded_value_and_raw_column():
    raw = "  const int shadowMapResolution = SHADOW_RES;"
    expanded = "  const int shadowMapResolution = 2048;"
    (d,) = scan_const_directives(_lines(raw), [expanded])
    assert d.value == "2048"
    assert d.span == Span(PATH, 1, 13, 1, 45)


# ---------------------------------------------------------------------------------------------------
# 2b. Const directives: pack-wide state

APPLY_CASES = [
    # id, source, (state attribute, key, expected value) or None, expected codes
    # Iris AmbientOcclusionBoundsTest (§10.7): the `f` suffix parses and the value is clamped.
    ("iris-ao-bounds", "const float ambientOcclusionLevel = 2.0f;",
     ("pack", "ambientOcclusionLevel", 1.0), ["EP183"]),
    ("ao-negative", "const float ambientOcclusionLevel = -0.5;",
     ("pack", "ambientOcclusionLevel", 0.0), ["EP183"]),
    ("ao-in-range", "const float ambientOcclusionLevel = 0.25;", ("pack", "ambientOcclusionLevel", 0.25), []),
    ("int-for-float-warns", "const int shadowDistance = 128;",
     ("shadow", "shadowDistance", 128.0), ["EP178"]),
    ("int-literal-float-type", "const float shadowDistance = 128;", ("shadow", "shadowDistance", 128.0), []),
    ("integral-float-for-int", "const float shadowMapResolution = 2048.0;",
     ("shadow", "shadowMapResolution", 2048), ["EP178"]),
    ("fractional-for-int", "const float shadowMapResolution = 2048.5;", None, ["EP179"]),
    ("float-literal-int-type", "const int shadowMapResolution = 2048.0;",
     ("shadow", "shadowMapResolution", 2048), ["EP180"]),
    ("zero-resolution", "const int shadowMapResolution = 0;", None, ["EP185"]),
    ("expression-ignored", "const float shadowDistance = 16.0 * 8.0;", None, ["EP179"]),
    ("noise-resolution", "const int noiseTextureResolution = 512;",
     ("pack", "noiseTextureResolution", 512), []),
    ("sun-path", "const float sunPathRotation = -40.0f;", ("pack", "sunPathRotation", -40.0), []),
    ("exponent", "const float wetnessHalflife = 1e3;", ("pack", "wetnessHalflife", 1000.0), []),
    ("dryness-own-value", "const float drynessHalflife = 50.0d;", ("pack", "drynessHalflife", 50.0), []),
    ("fov", "const float shadowMapFov = 90.0;", ("shadow", "shadowMapFov", 90.0), []),
    ("hw-filtering", "const bool shadowHardwareFiltering = true;",
     ("shadow", "shadowHardwareFiltering", True), []),
    ("hw-filtering-number", "const bool shadowHardwareFiltering = 1;", None, ["EP179"]),
    ("alias-shadowtex-nearest", "const bool shadowtexNearest = true;",
     ("shadow", "shadowtex0Nearest", True), []),
    ("alias-minmag", "const bool shadow1MinMagNearest = true;", ("shadow", "shadowtex1Nearest", True), []),
    ("alias-shadowtex-mipmap", "const bool shadowtexMipmap = true;",
     ("shadow", "shadowtex0Mipmap", True), []),
    ("shadowcolor-mipmap", "const bool shadowColor2Mipmap = true;",
     ("shadow", "shadowcolor2Mipmap", True), []),
    ("format", "const int colortex0Format = RGBA16F;", ("colortex", 0, {"format": "RGBA16F"}), []),
    ("format-alias-lowercase", "const int gaux4Format = rgba32f;",
     ("colortex", 7, {"format": "RGBA32F"}), []),
    ("format-dxgi", "const int colortex2Format = R8G8B8A8_SNORM;",
     ("colortex", 2, {"format": "RGBA8_SNORM"}), []),
    ("format-unsized", "const int colortex4Format = RGBA;", ("colortex", 4, {"format": "RGBA8"}), []),
    ("format-unknown", "const int colortex0Format = RGBA16FF;", None, ["EP181"]),
    ("format-number", "const int colortex0Format = 5;", None, ["EP181"]),
    ("format-depth-on-colour", "const int colortex3Format = D32_FLOAT;", None, ["EP182"]),
    ("format-depthtex", "const int depthtex1Format = D32_FLOAT;",
     ("depthtex", 1, {"format": "DEPTH_COMPONENT32F"}), []),
    ("format-colour-on-shadowtex", "const int shadowtex0Format = RGBA8;", None, ["EP182"]),
    ("format-depthtex-out-of-range", "const int depthtex3Format = DEPTH_COMPONENT24;", None, ["EP186"]),
    ("format-colortex16", "const int colortex16Format = RGBA8;", None, ["EP186"]),
    ("format-shadowcolor", "const int shadowcolor1Format = RGB16F;",
     ("shadowcolor", 1, {"format": "RGB16F"}), []),
    ("clear", "const bool colortex6Clear = false;", ("colortex", 6, {"clear": False}), []),
    ("clear-color", "const vec4 colortex1ClearColor = vec4(0.0, 0.0, 1.0, 1.0);",
     ("colortex", 1, {"clear_color": (0.0, 0.0, 1.0, 1.0)}), []),
    ("clear-color-broadcast", "const vec4 gdepthClearColor = vec4(0.5);",
     ("colortex", 1, {"clear_color": (0.5, 0.5, 0.5, 0.5)}), ["EP180"]),
    ("clear-color-short", "const vec4 colortex1ClearColor = vec4(0.0, 1.0);", None, ["EP179"]),
    ("clear-color-hlsl", "const float4 colortex1ClearColor = float4(0, 0, 1, 1);",
     ("colortex", 1, {"clear_color": (0.0, 0.0, 1.0, 1.0)}), ["EP178"]),
    ("clear-color-hlsl-constructor", "const vec4 colortex1ClearColor = float4(0, 0, 1, 1);",
     ("colortex", 1, {"clear_color": (0.0, 0.0, 1.0, 1.0)}), ["EP180"]),
    ("empty-value", "const int colortex0Format = ;", None, ["EP179"]),
    ("int-beyond-32-bits", "const int shadowMapResolution = 99999999999;", None, ["EP179"]),
    ("shadowcolor-clear-color", "const vec4 shadowcolor0ClearColor = vec4(1.0, 1.0, 1.0, 1.0);",
     ("shadowcolor", 0, {"clear_color": (1.0, 1.0, 1.0, 1.0)}), []),
    ("near-miss-typo", "const int shadowMapResoluton = 2048;", None, ["EP184"]),
    ("near-miss-case", "const int colortex0format = RGBA16F;", None, ["EP184"]),
    ("suffix-is-a-habit", "const float shadowDistanceSq = 4.0;", None, []),
    ("unrelated-constant", "const float PI = 3.14159;", None, []),
    ("near-miss-other-type", "const vec4 shadowMapResoluton = vec4(1.0);", None, []),
    ("per-program-skipped", "const bool colortex3MipmapEnabled = true;", None, []),
]


def _state_part(state: DirectiveState, where: tuple):
    attr, key, expected = where
    part = getattr(state, attr)
    if isinstance(expected, dict):
        return {k: part[key][k] for k in expected}
    return part[key]


@pytest.mark.parametrize("text, where, codes", [c[1:] for c in APPLY_CASES], ids=[c[0] for c in APPLY_CASES])
def test_apply_const_directives(text, where, codes):
    state, diags, _ = _consts(text)
    assert diags.codes() == codes
    if where is None:
        assert state.colortex == state.depthtex == state.shadowtex == state.shadowcolor == {}
        assert state.shadow == state.pack == state.spans == {}
    else:
        assert _state_part(state, where) == where[2]


def test_dryness_does_not_touch_wetness():
    # Iris writes drynessHalflife into the wetness half-life; we keep them apart on purpose.
    state, _, _ = _consts("const float drynessHalflife = 50.0;")
    assert "wetnessHalflife" not in state.pack


def test_later_directive_wins_and_spans_follow():
    state, diags, _ = _consts(
        "const float shadowDistance = 100.0;\n"
        "const float shadowDistance = 200.0;\n"
        "const int gdepthFormat = RGBA16F;"
    )
    assert state.shadow["shadowDistance"] == 200.0
    assert state.spans["shadowDistance"].line == 2
    # An alias is recorded under the canonical name, in both span tables.
    assert state.spans["colortex1Format"] == state.colortex[1]["spans"]["format"]
    assert state.spans["colortex1Format"].column == 11
    assert len(diags) == 0


def test_rt_formats_example_from_the_seed():
    source = "\n".join(
        [
            "/*",
            "const int colortex0Format = R16G16B16A16_FLOAT;",
            "const int colortex1Format = R8G8B8A8_UNORM;",
            "const int colortex2Format = R8G8B8A8_SNORM;",
            "*/",
            "const bool colortex0Clear = true;",
            "const bool colortex6Clear = false;",
            "const float4 colortex1ClearColor = float4(0.0, 0.0, 1.0, 1.0);",
            "const bool   shadowcolor0Clear      = true;",
            "const float4 shadowcolor0ClearColor = float4(1.0, 1.0, 1.0, 1.0);",
        ]
    )
    state, diags, _ = _consts(source)
    assert {i: t["format"] for i, t in state.colortex.items() if "format" in t} == {
        0: "RGBA16F",
        1: "RGBA8",
        2: "RGBA8_SNORM",
    }
    assert state.colortex[0]["clear"] is True and state.colortex[6]["clear"] is False
    assert state.colortex[1]["clear_color"] == (0.0, 0.0, 1.0, 1.0)
    assert state.shadowcolor[0] == {
        "clear": True,
        "clear_color": (1.0, 1.0, 1.0, 1.0),
        "spans": state.shadowcolor[0]["spans"],
    }
    # The HLSL spellings are accepted; Iris would not see them.
    assert diags.codes() == ["EP178", "EP178"]


def test_format_error_suggests_nearest_name():
    _, diags, _ = _consts("const int colortex0Format = RGBA16FF;")
    (diag,) = list(diags)
    assert diag.message == "Unknown format `RGBA16FF` for `colortex0Format`"
    assert diag.help == "Did you mean `RGBA16F`?"


def test_type_warning_says_what_iris_does():
    _, diags, _ = _consts("const int shadowDistance = 128;")
    (diag,) = list(diags)
    assert diag.message == "Iris ignores `const int shadowDistance`; it must be declared `const float`"
    assert diag.help == "Declare it `const float shadowDistance`"
    assert diag.span == Span(PATH, 1, 11, 1, 31)


# ---------------------------------------------------------------------------------------------------
# 2c. Const directives: per program

PROGRAM_CASES = [
    # id, source, expected result, expected codes
    ("mipmaps-with-alias-and-override",
     "const bool colortex3MipmapEnabled = true;\nconst bool gaux1MipmapEnabled = true;\n"
     "const bool colortex0MipmapEnabled = true;\nconst bool colortex0MipmapEnabled = false;",
     {"mipmap": [3, 4], "work_groups": None, "work_groups_render": None}, []),
    ("work-groups", "const ivec3 workGroups = ivec3(16, 16, 1);",
     {"mipmap": [], "work_groups": [16, 16, 1], "work_groups_render": None}, []),
    ("work-groups-render", "const vec2 workGroupsRender = vec2(0.5, 0.5);",
     {"mipmap": [], "work_groups": None, "work_groups_render": [0.5, 0.5]}, []),
    ("work-groups-zero", "const ivec3 workGroups = ivec3(0, 1, 1);",
     {"mipmap": [], "work_groups": None, "work_groups_render": None}, ["EP185"]),
    ("work-groups-float", "const ivec3 workGroups = ivec3(8.0, 8, 1);",
     {"mipmap": [], "work_groups": [8, 8, 1], "work_groups_render": None}, ["EP180"]),
    ("work-groups-render-broadcast", "const vec2 workGroupsRender = vec2(1.0);",
     {"mipmap": [], "work_groups": None, "work_groups_render": [1.0, 1.0]}, ["EP180"]),
    ("pack-names-skipped", "const float shadowDistance = 64.0;",
     {"mipmap": [], "work_groups": None, "work_groups_render": None}, []),
    ("mipmap-out-of-range", "const bool colortex16MipmapEnabled = true;",
     {"mipmap": [], "work_groups": None, "work_groups_render": None}, ["EP186"]),
]


@pytest.mark.parametrize(
    "text, expected, codes", [c[1:] for c in PROGRAM_CASES], ids=[c[0] for c in PROGRAM_CASES]
)
def test_program_directives(text, expected, codes):
    directives = scan_const_directives(_lines(text), text.split("\n"))
    diags = Diagnostics()
    assert program_directives(directives, diags) == expected
    _check_shape(diags)
    assert diags.codes() == codes


# ---------------------------------------------------------------------------------------------------
# Robustness: bad input never raises, and what is wrong with it is diagnosed where it is

NASTY = [
    # id, source, comment-directive diagnostics, const-directive diagnostics: (code, span line) each
    # Not in a comment: prose, no directive and nothing to say.
    ("only-key", "RENDERTARGETS:", [], []),
    ("opener-only", "/*RENDERTARGETS:", [("EP177", 1)], []),
    ("nested-close", "/* RENDERTARGETS: */ */ DRAWBUFFERS:", [("EP174", 1)], []),
    ("unicode", "/* RENDERTARGETS: ０,１ */\n/* BLEND: ÄDD */", [("EP172", 1), ("EP172", 2)], []),
    # Control characters are whitespace to Iris's trim(): the value is `0`, and valid.
    ("control-chars", "/* DRAWBUFFERS:\x0b0\x01 */", [], []),
    ("const-garbage",
     "const int colortex0Format = ;\nconst vec4 colortex1ClearColor = vec4(,);\nconst float x = ==;",
     [], [("EP179", 1), ("EP179", 2)]),
    ("const-huge",
     "const float shadowDistance = 1e999;\nconst int shadowMapResolution = 99999999999999999999;",
     [], [("EP179", 1), ("EP179", 2)]),
    ("const-nested-call", "const vec4 colortex1ClearColor = vec4(vec2(1.0), 1.0, 1.0);", [], [("EP179", 1)]),
    ("empty", "", [], []),
]


@pytest.mark.parametrize("text, comment_codes, const_codes", [n[1:] for n in NASTY], ids=[n[0] for n in NASTY])
def test_bad_input_never_raises_and_is_diagnosed(text, comment_codes, const_codes):
    result, diags = _comment(text)
    assert [(d.code, d.span.line) for d in diags] == comment_codes
    state, const_diags, program = _consts(text)
    assert [(d.code, d.span.line) for d in const_diags] == const_codes
    # Nothing malformed reaches the pack-wide state or the program.
    assert state.colortex == state.shadow == state.pack == {}
    assert program == {"mipmap": [], "work_groups": None, "work_groups_render": None}
    if text.startswith("/* DRAWBUFFERS:\x0b"):
        assert (result.draw_buffers, result.draw_buffers_key) == ((0,), "DRAWBUFFERS")
    elif not comment_codes:
        assert result.draw_buffers is None and result.blend_op is None


# ---------------------------------------------------------------------------------------------------
# 3. Format table

# Every internal-format name of Iris's format (InternalTextureFormat).
IRIS_FORMAT_NAMES = """
RGBA R8 RG8 RGB8 RGBA8 R8_SNORM RG8_SNORM RGB8_SNORM RGBA8_SNORM R16 RG16 RGB16 RGBA16
R16_SNORM RG16_SNORM RGB16_SNORM RGBA16_SNORM R16F RG16F RGB16F RGBA16F R32F RG32F RGB32F RGBA32F
R8I RG8I RGB8I RGBA8I R8UI RG8UI RGB8UI RGBA8UI R16I RG16I RGB16I RGBA16I
R16UI RG16UI RGB16UI RGBA16UI R32I RG32I RGB32I RGBA32I R32UI RG32UI RGB32UI RGBA32UI
R3_G3_B2 RGB5_A1 RGB10_A2 R11F_G11F_B10F RGB9_E5
""".split()


@pytest.mark.parametrize("name", IRIS_FORMAT_NAMES, ids=IRIS_FORMAT_NAMES)
def test_every_iris_format_name_resolves(name):
    canonical = canonical_format(name)
    assert canonical in FORMATS
    assert canonical_format(name.lower()) == canonical
    if name != "RGBA":
        assert canonical == name


ALIAS_CASES = [
    ("R16G16B16A16_FLOAT", "RGBA16F"),
    ("R8G8B8A8_UNORM", "RGBA8"),
    ("R8G8B8A8_SNORM", "RGBA8_SNORM"),
    ("R32G32B32A32_FLOAT", "RGBA32F"),
    ("R11G11B10_FLOAT", "R11F_G11F_B10F"),
    ("R10G10B10A2_UNORM", "RGB10_A2"),
    ("R32_FLOAT", "R32F"),
    ("R16_FLOAT", "R16F"),
    ("R8_UNORM", "R8"),
    ("R16G16_UNORM", "RG16"),
    ("R32G32B32A32_UINT", "RGBA32UI"),
    ("R16_SINT", "R16I"),
    ("R9G9B9E5_SHAREDEXP", "RGB9_E5"),
    ("D32_FLOAT", "DEPTH_COMPONENT32F"),
    ("D24_UNORM_S8_UINT", "DEPTH24_STENCIL8"),
    ("D16_UNORM", "DEPTH_COMPONENT16"),
    ("D32_FLOAT_S8X24_UINT", "DEPTH32F_STENCIL8"),
    ("DXGI_FORMAT_R16G16B16A16_FLOAT", "RGBA16F"),
    ("r16g16b16a16_float", "RGBA16F"),
    ("RGBA", "RGBA8"),
    ("depth_component24", "DEPTH_COMPONENT24"),
]


@pytest.mark.parametrize("alias, canonical", ALIAS_CASES, ids=[a for a, _ in ALIAS_CASES])
def test_format_aliases(alias, canonical):
    assert canonical_format(alias) == canonical


@pytest.mark.parametrize(
    "name", ["RGBA17F", "", "GL_RGBA16F", "R16G16B16A16"], ids=["typo", "empty", "gl-prefix", "no-kind"]
)
def test_unknown_formats(name):
    assert canonical_format(name) is None


@pytest.mark.parametrize(
    "name, components, dtype, normalized, integer, depth, gl_internal, bits",
    [
        ("RGBA8", 4, "u8", True, False, False, "GL_RGBA8", 32),
        ("RGBA16F", 4, "f16", False, False, False, "GL_RGBA16F", 64),
        ("RG8_SNORM", 2, "s8", True, False, False, "GL_RG8_SNORM", 16),
        ("RGB32F", 3, "f32", False, False, False, "GL_RGB32F", 96),
        ("R32UI", 1, "ui32", False, True, False, "GL_R32UI", 32),
        ("RGBA8I", 4, "i8", False, True, False, "GL_RGBA8I", 32),
        ("R11F_G11F_B10F", 3, "packed", False, False, False, "GL_R11F_G11F_B10F", 32),
        ("RGB10_A2", 4, "packed", True, False, False, "GL_RGB10_A2", 32),
        ("DEPTH_COMPONENT24", 1, "packed", True, False, True, "GL_DEPTH_COMPONENT24", 32),
        ("DEPTH_COMPONENT32F", 1, "f32", False, False, True, "GL_DEPTH_COMPONENT32F", 32),
        ("DEPTH24_STENCIL8", 2, "packed", True, False, True, "GL_DEPTH24_STENCIL8", 32),
    ],
    ids=lambda v: v if isinstance(v, str) and v.isupper() and not v.startswith("GL_") else "",
)
def test_format_info(name, components, dtype, normalized, integer, depth, gl_internal, bits):
    info = FORMATS[name]
    assert (info.name, info.components, info.dtype, info.normalized, info.integer, info.depth) == (
        name,
        components,
        dtype,
        normalized,
        integer,
        depth,
    )
    assert (info.gl_internal, info.bits) == (gl_internal, bits)


DTYPES = {"u8", "s8", "u16", "s16", "f16", "f32", "i8", "ui8", "i16", "ui16", "i32", "ui32", "packed"}


def test_table_is_consistent():
    assert set(ALIASES.values()) <= set(FORMATS)
    for name, info in FORMATS.items():
        assert info.name == name
        assert not (info.integer and info.normalized), name
        assert info.dtype in DTYPES, name
    assert {n for n, i in FORMATS.items() if i.depth} == {
        "DEPTH_COMPONENT16",
        "DEPTH_COMPONENT24",
        "DEPTH_COMPONENT32F",
        "DEPTH24_STENCIL8",
        "DEPTH32F_STENCIL8",
    }


def test_formats_module_stays_plain_data():
    code = (
        "import sys, enigma_pack.core.formats; "
        "bad = {'lark', 'networkx', 'enigma_pack.parse', 'enigma_pack.resolve'} & set(sys.modules); "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(Path(__file__).parents[1]))


# ---------------------------------------------------------------------------------------------------
# Code registry


def test_codes_are_registered_in_our_band():
    from enigma_pack.core import codes

    path = Path(codes.__file__).with_name("directives.yaml")
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert data and all("EP170" <= code <= "EP189" for code in data)
    for code, body in data.items():
        assert registry()[code].area == "directives"
        assert {"name", "severity", "summary", "what", "why", "example", "fix"} <= set(body), code
