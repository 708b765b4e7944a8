"""The include DAG: parsing include lines, path resolution and confinement, cycles, invalidation."""

from __future__ import annotations

import pytest

from enigma_pack.core.diagnostics import Diagnostics
from enigma_pack.pack import PackPathError, normalize
from enigma_pack.resolve.includes import IncludeGraph, parse_include_line, resolve_target


@pytest.mark.parametrize(
    "line, target, delim, trailing",
    [
        ('#include "/lib/a.glsl"', "/lib/a.glsl", '"', ""),
        ("   #include   \"lib/a.glsl\"   // note", "lib/a.glsl", '"', "// note"),
        ("#include <lib/a.glsl>", "lib/a.glsl", "<", ""),
        ("#include lib/a.glsl", "lib/a.glsl", "", ""),
        ('#include "unterminated', "unterminated", '"', ""),
    ],
    ids=["quoted-absolute", "trailing-comment", "angle", "bare", "unterminated"],
)
def test_parse_include_line(line, target, delim, trailing):
    got = parse_include_line(line)
    assert got[:3] == (target, delim, trailing)


def test_commented_include_is_not_an_include():
    assert parse_include_line("// #include \"x\"") is None


@pytest.mark.parametrize(
    "includer, target, expected",
    [
        ("shaders/program/a.fsh", "/lib/x.glsl", "shaders/lib/x.glsl"),
        ("shaders/program/a.fsh", "x.glsl", "shaders/program/x.glsl"),
        ("shaders/program/a.fsh", "../lib/./x.glsl", "shaders/lib/x.glsl"),
        ("engine:shaders/program/a.fsh", "/include/core.glsl", "engine:shaders/include/core.glsl"),
    ],
)
def test_resolve_target(includer, target, expected):
    assert resolve_target(includer, target) == expected


@pytest.mark.parametrize(
    "target, reason",
    [("../../x.glsl", "parent"), ("C:/x.glsl", "absolute"), ("~/x.glsl", "absolute"), ("\\\\server\\x", "absolute")],
)
def test_resolve_target_refuses_escapes(target, reason):
    with pytest.raises(PackPathError) as e:
        resolve_target("shaders/program/a.fsh", target)
    assert e.value.reason == reason


def test_normalize_never_climbs_above_root():
    with pytest.raises(PackPathError):
        normalize("../x")
    assert normalize("a/../b") == "b"


def _graph(files: dict[str, str]):
    diags = Diagnostics()
    g = IncludeGraph.build(
        [p for p in files if p.endswith((".fsh", ".vsh"))],
        lambda p: files.get(p),
        lambda p: p in files,
        diags,
    )
    return g, diags


def test_three_cycle_is_printed_whole():
    g, d = _graph(
        {
            "shaders/a.fsh": '#include "/lib/a.glsl"\n',
            "shaders/lib/a.glsl": '#include "b.glsl"\n',
            "shaders/lib/b.glsl": '#include "c.glsl"\n',
            "shaders/lib/c.glsl": '\n#include "a.glsl"\n',
        }
    )
    cyc = [x for x in d if x.code == "EP202"]
    assert len(cyc) == 1
    assert cyc[0].message == "Include cycle `shaders/lib/a.glsl` -> `shaders/lib/b.glsl` -> `shaders/lib/c.glsl` -> `shaders/lib/a.glsl`"
    assert (cyc[0].span.path, cyc[0].span.line) == ("shaders/lib/c.glsl", 2)
    assert g.in_cycle("shaders/a.fsh")


def test_self_include_is_a_cycle():
    _, d = _graph({"shaders/a.fsh": '#include "a.fsh"\n'})
    assert [x.code for x in d] == ["EP202"]


def test_include_in_dead_branch_is_still_followed():
    # Iris resolves includes before preprocessing: a missing file in an inactive branch is an error.
    _, d = _graph({"shaders/a.fsh": '#if 0\n#include "/gone.glsl"\n#endif\n'})
    assert [(x.code, x.span.line) for x in d] == [("EP201", 2)]


def test_dependants_through_ancestors():
    g, _ = _graph(
        {
            "shaders/a.fsh": '#include "/lib/mid.glsl"\n',
            "shaders/b.fsh": "void main(){}\n",
            "shaders/lib/mid.glsl": '#include "leaf.glsl"\n',
            "shaders/lib/leaf.glsl": "\n",
        }
    )
    assert g.dependants({"shaders/lib/leaf.glsl"}) == {"shaders/lib/leaf.glsl", "shaders/lib/mid.glsl", "shaders/a.fsh"}


def test_case_mismatch_suggestion():
    diags = Diagnostics()
    files = {"shaders/a.fsh": '#include "/lib/Common.glsl"\n', "shaders/lib/common.glsl": ""}
    IncludeGraph.build(
        ["shaders/a.fsh"], files.get, lambda p: p in files, diags,
        case_match=lambda p: next((f for f in files if f.lower() == p.lower() and f != p), None),
    )
    (d,) = list(diags)
    assert d.code == "EP201" and "shaders/lib/common.glsl" in d.help


@pytest.mark.parametrize(
    "text, guard",
    [
        ("// header\n#ifndef A_GLSL\n#define A_GLSL\nfloat a;\n#endif\n", "A_GLSL"),
        ("#ifndef A\n#define A\n#ifdef X\nfloat x;\n#endif\n#endif // A\n", "A"),
        ("#ifndef A\n#define A\n#endif\nfloat outside;\n", None),
        ("#ifndef A\n#define B\nfloat a;\n#endif\n", None),
        ("#ifndef A\n#define A\n#endif\n#ifdef Q\n#endif\n", None),
        ("float a;\n", None),
    ],
    ids=["guarded", "nested", "code-after", "mismatched-define", "two-blocks", "no-guard"],
)
def test_include_guard_detection(text, guard):
    from enigma_pack.resolve.includes import FileNode

    assert FileNode("x", text.splitlines(), "").guard() == guard


def test_guarded_header_every_occurrence_same_code(make_pack, tmp_path):
    from enigma_pack.build import build_pack

    body = '#version 330 core\n#include "/lib/g.glsl"\n#include "/lib/g.glsl"\nout vec4 c;\nvoid main() { c = vec4(G); }\n'
    header = "#ifndef G_GLSL\n#define G_GLSL\n#define G 1.0\n#endif\n"
    pack = make_pack({"shaders/composite.fsh": body, "shaders/lib/g.glsl": header})
    assert build_pack(pack, tmp_path / "out").ok
    text = (tmp_path / "out" / "programs" / "composite.fsh").read_text()
    assert text.count("#define G 1.0") == 1 and "#define G_GLSL" in text
