"""GLSL source rules (``enigma_pack/lint/glsl_rules.py``): reserved words used as names, and the
placement of ``#version`` and ``#extension`` in program files, with exact spans."""

from __future__ import annotations

from pathlib import Path

import pytest

from enigma_pack.core.diagnostics import Diagnostics, Severity, Span
from enigma_pack.core.codes import lookup
from enigma_pack.lint.glsl_rules import RESERVED, check_file_layout, check_glsl
from enigma_pack.parse.ast import SourceLine

REPO = Path(__file__).resolve().parent.parent
PATH = "shaders/lib/common.glsl"


def _lines(source: str, first: int = 1) -> list[SourceLine]:
    return [SourceLine(t, PATH, n) for n, t in enumerate(source.split("\n"), start=first)]


def _run(source: str, version: int | None = None, first: int = 1) -> list:
    lines = _lines(source, first)
    diags = Diagnostics()
    check_glsl(lines, [ln.text for ln in lines], "fragment", diags, version=version)
    return diags.sorted()


def _found(diags) -> list[tuple]:
    return [(d.code, d.span.line, d.span.column, d.span.end_column) for d in diags]


# (id, source, version, [(code, line, column, end_column)], words of the first message)
RESERVED_CASES = [
    ("variable", "vec4 output = vec4(0.0);", None, [("EP310", 1, 6, 12)], "`output` used as a variable name"),
    ("function", "float filter(float x) { return x; }", None, [("EP310", 1, 7, 13)], "used as a function name"),
    ("parameter", "float f(in vec3 sample) { return 1.0; }", 120, [("EP311", 1, 17, 23)], "used as a parameter name"),
    ("parameter-under-400", "float f(vec3 sample) { return 1.0; }", 400, [("EP312", 1, 14, 20)], "under `#version 400`"),
    ("struct-name", "struct filter { float a; };", None, [("EP310", 1, 8, 14)], "used as a struct name"),
    ("struct-member", "struct Light {\n    vec3 input;\n};", None, [("EP310", 2, 10, 15)], "used as a member name"),
    ("struct-variable", "struct L { float a; } common;", None, [("EP310", 1, 23, 29)], "used as a variable name"),
    ("block-name", "uniform patch { float a; };", 330, [("EP311", 1, 9, 14)], "used as a block name"),
    ("block-instance", "uniform B { float a; } shared;", 330, [("EP311", 1, 24, 30)], "used as a block instance name"),
    ("array-type", "float[2] buffer = float[2](1.0, 2.0);", None, [("EP311", 1, 10, 16)], "used as a variable name"),
    ("array-name", "float precise[3];", 130, [("EP311", 1, 7, 14)], "reserved from GLSL 4.00 on"),
    ("declarator-list", "float a = max(1.0, 2.0), output;", None, [("EP310", 1, 26, 32)], "used as a variable name"),
    ("for-loop", "void main() { for (int layout = 0; layout < 2; layout++) {} }", 330, [("EP312", 1, 24, 30)],
     "used as a variable name"),
    ("user-type", "struct M { float a; };\nM sample;", 150, [("EP311", 2, 3, 9)], "used as a variable name"),
    ("included-file-lines", "\n  vec3 sample;", None, [("EP311", 41, 8, 14)], "used as a variable name"),
    ("old-reserved-packed", "vec4 packed = vec4(0.0);", 330, [("EP310", 1, 6, 12)], "`packed`"),
]


@pytest.mark.parametrize(
    ("source", "version", "expected", "words"),
    [c[1:] for c in RESERVED_CASES],
    ids=[c[0] for c in RESERVED_CASES],
)
def test_reserved_word_spans(source, version, expected, words):
    first = 40 if source.startswith("\n") else 1
    diags = _run(source, version, first)
    assert _found(diags) == expected
    assert words in diags[0].message
    assert diags[0].span.path == PATH
    assert diags[0].help.startswith("Rename it; ")


# Legitimate uses of the same words: qualifiers, types, calls, comments and directives.
CLEAN = [
    ("sample-qualifier", "sample in vec3 normal;"),
    ("interpolation-qualifiers", "flat out int id;\nsmooth centroid in vec2 uv;\nnoperspective in float d;"),
    ("layout-qualifier", "layout(location = 0) out vec4 color;\nlayout(std140) uniform;"),
    ("precision", "precision highp float;\nuniform lowp sampler2D tex;"),
    ("image-qualifiers", "layout(rgba8) uniform coherent restrict writeonly image2D img;"),
    ("buffer-block", "layout(std430) buffer Data { float values[]; } data;\nshared float tile[64];"),
    ("switch", "void main() { switch (x) { case 1: break; default: break; } }"),
    ("uses-not-declarations", "void main() { foo(a, sample); x = output * filter; return; }"),
    ("constructor-with-space", "void main() { vec3 c = vec3 (sample); }"),
    ("comments", "// vec3 sample;\n/* float filter;\n   vec4 output; */ float ok;"),
    ("directives", "#define filter filter0\n#ifdef output\n#endif"),
    ("patch-qualifier", "patch out vec4 data;\nprecise out float depth;"),
    ("uint-types", "const uint n = 3u;\nvoid f(uint a, double b) {}"),
    ("invariant", "invariant gl_Position;"),
    ("subroutine", "subroutine vec3 Shade(vec3 c);\nsubroutine uniform Shade shade;"),
]


@pytest.mark.parametrize("source", [c[1] for c in CLEAN], ids=[c[0] for c in CLEAN])
def test_no_false_positives(source):
    assert _run(source, version=460) == []


def test_version_picks_the_code():
    source = "float sample = 1.0;"
    assert _found(_run(source, None)) == [("EP311", 1, 7, 13)]
    assert _found(_run(source, 330)) == [("EP311", 1, 7, 13)]
    assert _found(_run(source, 400)) == [("EP312", 1, 7, 13)]
    assert _found(_run("float filter = 1.0;", 400)) == [("EP310", 1, 7, 13)]


def test_name_is_read_after_macro_expansion_with_the_real_column():
    raw = ["#define DECLARE(n) float n = 1.0", "  DECLARE(sample);", "#define OUT_NAME output", "vec4 OUT_NAME;"]
    lines = [SourceLine(t, PATH, i) for i, t in enumerate(raw, start=10)]
    expanded = [raw[0], "  float sample = 1.0;", raw[2], "vec4 output;"]
    diags = Diagnostics()
    check_glsl(lines, expanded, "vertex", diags)
    got = diags.sorted()
    # `sample` is written on the line: the span is that token. `output` only comes from a macro: the
    # span is the whole line, and a note says why.
    assert _found(got) == [("EP311", 11, 11, 17), ("EP310", 13, 1, 15)]
    assert any("macro" in n for n in got[1].notes)
    assert "`vertex` stage" in got[0].notes[0]


def test_macro_renaming_the_word_is_the_fix():
    raw = ["#define sample sample0", "vec3 sample;"]
    lines = [SourceLine(t, PATH, i) for i, t in enumerate(raw, start=1)]
    diags = Diagnostics()
    check_glsl(lines, [raw[0], "vec3 sample0;"], "fragment", diags)
    assert len(diags) == 0


def test_codes_are_registered_with_their_severities():
    assert lookup("EP310").severity is Severity.WARNING
    assert lookup("EP311").severity is Severity.WARNING
    assert lookup("EP312").severity is Severity.ERROR
    for code in ("EP313", "EP314", "EP315"):
        assert lookup(code).severity is Severity.WARNING


@pytest.mark.parametrize(
    ("word", "version", "reserved"),
    [("sample", 330, False), ("sample", 400, True), ("filter", 110, True), ("buffer", 420, False),
     ("buffer", 430, True), ("layout", 130, False), ("layout", 140, True), ("highp", 120, True)],
    ids=lambda v: str(v),
)
def test_reserved_in_version(word, version, reserved):
    assert RESERVED[word].reserved_in(version) is reserved


# ----------------------------------------------------------------------------------- file layout

ENTRY = "shaders/program/composite.fsh"

# (id, file text, [(code, line, column, end_line, end_column)])
LAYOUT_CASES = [
    ("clean", "// header\n/* block\n   comment */\n\n#version 330 core\n#extension GL_ARB_x : enable\n"
     "#define A 1\nuniform float u;\nvoid main() {}", []),
    ("bom-then-version", "\ufeff#version 120\nvoid main() {}", []),
    ("define-before-version", "#define PROGRAM_COMPOSITE\n#version 330 core\nvoid main() {}",
     [("EP313", 2, 1, 2, 18)]),
    ("indented-version-after-code", "uniform float u;\n  #version 120", [("EP313", 2, 3, 2, 15)]),
    ("version-in-branches", "#ifdef MC_GL_VENDOR_ATI\n#version 130\n#else\n#version 120\n#endif",
     [("EP313", 2, 1, 2, 13), ("EP314", 4, 1, 4, 13)]),
    ("second-version", "#version 330\n#version 330", [("EP314", 2, 1, 2, 13)]),
    ("extension-after-code", "#version 330\nuniform sampler2D tex;\n    #extension GL_ARB_texture_query_lod : enable",
     [("EP315", 3, 5, 3, 49)]),
    ("extension-after-continued-define", "#version 330\n#define A \\\n  1\n#extension GL_X : enable\nvoid main() {}",
     []),
    ("extension-in-comment-after-code", "#version 330\nfloat x;\n/*\n#extension GL_X : enable\n*/", []),
    ("code-after-comment-on-same-line", "#version 330\n/* a */ float x;\n#extension GL_X : enable",
     [("EP315", 3, 1, 3, 25)]),
    ("continued-directive-span", "float x;\n#extension GL_X \\\n  : enable", [("EP315", 2, 1, 3, 11)]),
]


@pytest.mark.parametrize(("text", "expected"), [c[1:] for c in LAYOUT_CASES], ids=[c[0] for c in LAYOUT_CASES])
def test_file_layout(text, expected):
    diags = Diagnostics()
    check_file_layout(ENTRY, text.split("\n"), diags)
    got = [(d.code, d.span.line, d.span.column, d.span.end_line, d.span.end_column) for d in diags.sorted()]
    assert got == expected
    assert all(d.span.path == ENTRY for d in diags)


def test_layout_notes_point_at_the_cause():
    diags = Diagnostics()
    check_file_layout(ENTRY, ["#version 330", "float x;", "#extension GL_X : enable", "#version 330"], diags)
    by_code = {d.code: d for d in diags}
    assert set(by_code) == {"EP314", "EP315"}
    assert by_code["EP315"].notes[0] == f"Code starts at {ENTRY}:2"
    assert by_code["EP314"].notes[0] == f"The first one is at {ENTRY}:1"
    assert by_code["EP314"].span == Span(ENTRY, 4, 1, 4, 13)


# ------------------------------------------------------------------------ a clean realistic source


@pytest.fixture(scope="module")
def engine():
    from enigma_pack.build import resolve

    resolved, diags = resolve(REPO / "packs" / "engine")
    assert resolved is not None, [d.concise() for d in diags]
    return resolved


def test_engine_pack_has_no_findings(engine):
    diags = Diagnostics()
    stages = 0
    for program in engine.programs.values():
        for stage, flat in program.stages.items():
            check_glsl(flat.lines, flat.expanded, stage, diags, version=flat.version)
            stages += 1
        for path in program.entry_files.values():
            node = engine.graph.nodes.get(path)
            if node is not None:
                check_file_layout(path, node.lines, diags)
    assert stages >= 10
    assert [d.concise() for d in diags] == []


def test_a_reserved_name_in_an_engine_program_is_found(engine):
    flat = next(iter(engine.programs.values())).stages["fragment"]
    lines = list(flat.lines)
    expanded = list(flat.expanded)
    # Turn the last `void main()` line into a declaration that misuses a reserved word.
    i = max(k for k, t in enumerate(expanded) if t.startswith("void main"))
    lines[i] = SourceLine("float filter; " + lines[i].text, lines[i].path, lines[i].line)
    expanded[i] = "float filter; " + expanded[i]
    diags = Diagnostics()
    check_glsl(lines, expanded, "fragment", diags, version=flat.version)
    assert _found(diags) == [("EP310", lines[i].line, 7, 13)]
    assert diags.sorted()[0].span.path == lines[i].path
