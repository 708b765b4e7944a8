"""Unused-function removal (``enigma_pack/lint/unused.py``): what is removed, what is kept, and that the
text around it, the line count and every preprocessor line survive."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from helpers import no_gl

from enigma_pack.core.glsl.unused import mask_source, remove_unused_functions

REPO = Path(__file__).resolve().parent.parent

# (id, source, removed names, names whose text must survive, the lines (1-based) removal blanks)
CASES = [
    (
        "unused-helper-with-undeclared-uniform",
        "float fog() { return rainStrength; }\nvoid main() { gl_FragColor = vec4(1.0); }\n",
        ["fog"],
        ["main"],
        [1],
    ),
    (
        "transitive-use-is-kept",
        "float b() { return 1.0; }\nfloat a() { return b(); }\nfloat c() { return b(); }\n"
        "void main() { float x = a(); }\n",
        ["c"],
        ["a()", "b()"],
        [3],
    ),
    (
        "overloads-kept-together",
        "float sq(float x) { return x * x; }\nvec2 sq(vec2 v) { return v * v; }\n"
        "void main() { float y = sq(2.0); }\n",
        [],
        ["float sq(float x)", "vec2 sq(vec2 v)"],
        [],
    ),
    (
        "overloads-removed-together",
        "float sq(float x) { return x * x; }\nvec2 sq(vec2 v) { return v * v; }\nvoid main() {}\n",
        ["sq"],
        [],
        [1, 2],
    ),
    (
        "unused-prototype-removed",
        "vec3 shade(vec3 c);\nvoid main() {}\nvec3 shade(vec3 c) { return c; }\n",
        ["shade"],
        [],
        [1, 3],
    ),
    (
        "used-prototype-kept",
        "vec3 shade(vec3 c);\nvoid main() { vec3 x = shade(vec3(1.0)); }\nvec3 shade(vec3 c) { return c; }\n",
        [],
        ["vec3 shade(vec3 c);"],
        [],
    ),
    (
        "name-in-define-body-kept",
        "#define SHADE(c) tonemap(c)\nvec3 tonemap(vec3 c) { return c; }\nvoid main() {}\n",
        [],
        ["vec3 tonemap"],
        [],
    ),
    (
        "token-paste-fragment-kept",
        "#define GET(n) get_##n()\nfloat get_color() { return 1.0; }\nfloat other() { return 0.0; }\n"
        "void main() { float c = GET(color); }\n",
        ["other"],
        ["get_color"],
        [3],
    ),
    (
        "function-named-like-a-macro-kept",
        "#define luma luma_v2\nfloat luma(vec3 c) { return c.g; }\nvoid main() {}\n",
        [],
        ["float luma"],
        [],
    ),
    (
        "global-initialiser-keeps-function",
        "float half_pi() { return 1.5707963; }\nconst float k = half_pi();\nvoid main() {}\n",
        [],
        ["half_pi() {"],
        [],
    ),
    (
        "mention-in-comment-does-not-keep",
        "float f() { return 1.0; }\nvoid main() { // f() is not called any more\n /* f(); { */ }\n",
        ["f"],
        ["// f() is not called"],
        [1],
    ),
    (
        "struct-block-layout-and-array-initialiser-untouched",
        "struct Light { vec3 color; float power; };\n"
        "layout(std140) uniform Lights { Light lights[4]; } u;\n"
        "layout(location = 0) out vec4 fragColor;\n"
        "const float weights[3] = { 0.25, 0.5, 0.25 };\n"
        "float unused(Light l) { return l.power; }\n"
        "void main() { fragColor = vec4(weights[0]); }\n",
        ["unused"],
        ["struct Light", "uniform Lights", "layout(location = 0) out", "weights[3] = {"],
        [5],
    ),
    (
        "subroutine-kept",
        "subroutine vec3 Shade(vec3 c);\nsubroutine(Shade) vec3 flat_shade(vec3 c) { return c; }\n"
        "subroutine uniform Shade shade;\nvoid main() {}\n",
        [],
        ["flat_shade"],
        [],
    ),
    (
        "array-return-type",
        "float[2] pair() { return float[2](1.0, 2.0); }\nvoid main() {}\n",
        ["pair"],
        [],
        [1],
    ),
    (
        "braces-in-continued-define-ignored",
        "#define BLOCK { \\\n  }  }\nfloat f() { return 1.0; }\nvoid main() { float x = f(); }\n",
        [],
        ["float f()"],
        [],
    ),
    (
        "block-comment-opened-in-directive",
        "#define A 1 /* a comment with {\nand } and ( */\nfloat g() { return 1.0; }\nvoid main() {}\n",
        ["g"],
        ["and } and ( */"],
        [3],
    ),
]


@pytest.mark.parametrize(("source", "removed", "kept", "blanked"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_removal(source, removed, kept, blanked):
    out, names = remove_unused_functions(source)
    assert names == removed
    assert out.count("\n") == source.count("\n")
    for text in kept:
        assert text in out
    for name in removed:
        assert re.search(rf"[\w\]]\s+{name}\s*\(", out) is None  # no definition or prototype left
    # Every line outside a removed function is byte-for-byte the same; every line of one is emptied.
    expected = ["" if number in blanked else line for number, line in enumerate(source.split("\n"), 1)]
    assert out.split("\n") == expected
    assert out == "\n".join(expected)


# (id, source) that must come back unchanged, with nothing removed.
UNCHANGED = [
    ("no-main", "float f() { return 1.0; }\n"),
    ("main-only-prototyped", "void main();\nfloat f() { return 1.0; }\n"),
    ("unbalanced-braces", "float f() { return 1.0; \nvoid main() { }\n"),
    ("stray-closing-paren", "float f() { return 1.0; })\nvoid main() { }\n"),
    ("empty", ""),
]


@pytest.mark.parametrize("source", [c[1] for c in UNCHANGED], ids=[c[0] for c in UNCHANGED])
def test_left_alone(source):
    assert remove_unused_functions(source) == (source, [])


def test_preprocessor_lines_inside_a_removed_body_survive():
    source = (
        "#version 330 core\n"
        "#line 1 1\n"
        "float unused(float x) {\n"
        "#define INSIDE 2.0\n"
        "#line 40 2\n"
        "    return x * INSIDE;\n"
        "}\n"
        "void main() {}\n"
    )
    out, names = remove_unused_functions(source)
    assert names == ["unused"]
    assert out.split("\n") == [
        "#version 330 core", "#line 1 1", "", "#define INSIDE 2.0", "#line 40 2", "", "", "void main() {}", "",
    ]


def test_partly_covered_lines_keep_their_other_code_in_place():
    source = "float a; float f() {\n  return a;\n} float b;\nvoid main() { a = b; }\n"
    out, names = remove_unused_functions(source)
    assert names == ["f"]
    assert out.split("\n") == ["float a;            ", "", "  float b;", "void main() { a = b; }", ""]
    _assert_only_blanked(source, out)


def test_qualified_return_type_is_blanked_from_the_qualifier():
    out, names = remove_unused_functions("highp float f() { return 1.0; }\nvoid main() {}\n")
    assert names == ["f"]
    assert out == "\nvoid main() {}\n"


def test_crlf_line_endings_survive():
    source = "float f() {\r\n  return 1.0;\r\n}\r\nvoid main() {}\r\n"
    out, names = remove_unused_functions(source)
    assert names == ["f"]
    assert out == "\r\n\r\n\r\nvoid main() {}\r\n"


def test_mask_source_keeps_lengths_and_flags_directives():
    lines = ["#define A(x) x /* c", "still comment */ float y;", "float z; // tail", "  # pragma once"]
    m = mask_source(lines)
    assert [len(a) for a in m.lines] == [len(b) for b in lines]
    assert m.directive == (True, False, False, True)
    assert m.lines[1].strip() == "float y;" and m.lines[2].strip() == "float z;"
    assert m.macros == {"A": frozenset({"x"})}


def _big_source(functions: int) -> str:
    parts = ["#version 330 core", "uniform float rainStrength;", "// a large generated library"]
    for i in range(functions):
        parts += [
            f"/* helper {i} */",
            f"vec3 helper{i}(vec3 c, float k) {{",
            f"    if (k > {i}.0) {{ c *= rainStrength; }}",
            f"    return c * k + helper{max(i - 1, 0)}(c, k - 1.0);" if i else "    return c;",
            "}",
        ]
    parts += ["out vec4 color;", "void main() { color = vec4(helper10(vec3(1.0), 2.0), 1.0); }", ""]
    return "\n".join(parts)


def test_ten_thousand_lines_are_handled():
    # (Its speed is measured by benchmarks/bench_hotloops.py; tests assert no wall-clock times.)
    source = _big_source(2000)
    assert source.count("\n") >= 10_000
    out, names = remove_unused_functions(source)
    assert len(names) == 2000 - 11 and "helper10" not in names and "helper0" not in names
    assert out.count("\n") == source.count("\n")  # every line kept (removed bodies blanked)


# --------------------------------------------------------------------------------- real driver


@pytest.fixture(scope="module")
def gl():
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:  # pragma: no cover - depends on the machine
        no_gl(f"no EGL context: {exc}")
    yield ctx
    ctx.release()


_VERTEX = "#version 330 core\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"


@pytest.mark.gl
def test_driver_accepts_the_program_only_after_removal(gl):
    fragment = (
        "#version 330 core\n"
        "out vec4 color;\n"
        "// Iris removes this before compiling, so packs keep such helpers\n"
        "float wetness() { return rainStrength * 2.0; }\n"
        "void main() { color = vec4(1.0); }\n"
    )
    with pytest.raises(Exception, match="rainStrength"):
        gl.program(vertex_shader=_VERTEX, fragment_shader=fragment)
    out, names = remove_unused_functions(fragment)
    assert names == ["wetness"]
    gl.program(vertex_shader=_VERTEX, fragment_shader=out).release()


def _assert_only_blanked(before: str, after: str) -> None:
    """Each line of ``after`` is its line of ``before`` unchanged, emptied, or with removed code turned
    into spaces in place (every other character at its column)."""
    for number, (old, new) in enumerate(zip(before.split("\n"), after.split("\n"), strict=True), 1):
        if new in (old, ""):
            continue
        assert len(new) == len(old) and all(n in (o, " ") for o, n in zip(old, new)), (number, old, new)


@pytest.mark.gl
def test_engine_programs_still_link_after_removal(gl, tmp_path):
    from enigma_pack.build import build_pack

    out = tmp_path / "engine"
    assert build_pack(REPO / "packs" / "engine", out).ok
    manifest = json.loads((out / "manifest.json").read_text())
    removed_any = False
    for key, program in manifest["programs"].items():
        src = {}
        for stage, spec in program["stages"].items():
            text = (out / spec["path"]).read_text()
            stripped, names = remove_unused_functions(text)
            assert stripped.count("\n") == text.count("\n")
            _assert_only_blanked(text, stripped)
            removed_any |= bool(names)
            src[stage] = stripped
        gl.program(vertex_shader=src["vertex"], fragment_shader=src["fragment"]).release()
    assert removed_any
