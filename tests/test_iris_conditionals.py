"""Conditionals the way Iris runs them: across include boundaries, and tolerant at the ends.

Iris splices every ``#include`` before it preprocesses a program once, so an included file's ``#endif``
may close an ``#if`` of its includer; its preprocessors ignore a stray ``#endif`` and close a
conditional left open at the end of input (keeping the branch that was being taken). Real packs rely
on both, in GLSL and in ``block.properties``. enigma-pack builds them with the same active lines and
says so with warnings (EP193, EP194). Fixture packs: ``tests/packs_iris/``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.codes import registry
from enigma_pack.core.diagnostics import Diagnostics, Severity
from enigma_pack.core.sourcemap import map_line
from enigma_pack.lint.run import LintOptions, lint_pack
from enigma_pack.resolve.cpp import conditionals_balanced
from enigma_pack.resolve.flatten import flatten_stage
from enigma_pack.resolve.includes import IncludeGraph
from enigma_pack.resolve.macros import standard_macros
from enigma_pack.resolve.properties_pp import read_properties

PACKS = Path(__file__).resolve().parent / "packs_iris"
FIXTURES = sorted(p.name for p in PACKS.iterdir() if (p / "shaders").is_dir())


def _build(name: str, out: Path):
    result = build_pack(PACKS / name, out)
    assert result.ok, [d.concise() for d in result.errors]
    return result, json.loads((out / "manifest.json").read_text())


def _active_lines(out: Path, manifest: dict, program: str, stage: str) -> list[tuple[str, str, int]]:
    """(text, pack path, pack line) of every code line of a flattened stage, through its source map."""
    info = manifest["programs"][program]["stages"][stage]
    lines = (out / info["path"]).read_text().splitlines()
    rows = []
    for number, text in enumerate(lines, start=1):
        if text.startswith(("#line ", "#version ")):
            continue
        path, line = map_line(info["source_map"], number)
        rows.append((text, path, line))
    return rows


def _pack_line(name: str, path: str, line: int) -> str:
    return (PACKS / name / path).read_text().splitlines()[line - 1]


# --------------------------------------------------------------------------- properties files


def test_unterminated_if_in_block_properties_builds_with_the_taken_branch(tmp_path):
    assert int(standard_macros()["MC_VERSION"]) >= 11300  # the fixture's `#if` branch is the taken one
    result, manifest = _build("props_unterminated", tmp_path / "out")
    (d,) = [d for d in result.diagnostics if d.code == "EP194"]
    assert d.severity is Severity.WARNING
    assert (d.span.path, d.span.line, d.span.column) == ("shaders/block.properties", 2, 1)
    assert "Iris" in d.message and d.help
    assert any("`#else` at shaders/block.properties:5" in n and "not taken" in n for n in d.notes)
    blocks = [(b["block"], b["id"]) for b in manifest["materials"]["blocks"]]
    assert blocks == [("minecraft:grass_block", 10), ("minecraft:oak_leaves", 10), ("minecraft:water", 11)]


@pytest.mark.parametrize("path", ["shaders/shaders.properties", "shaders/item.properties", "shaders/entity.properties"])
@pytest.mark.parametrize(
    "condition, kept",
    [("MC_VERSION >= 11300", ["new"]), ("MC_VERSION < 11300", ["old"])],
    ids=["if-taken", "else-taken"],
)
def test_every_properties_file_closes_an_open_conditional_at_its_end(path, condition, kept):
    diags = Diagnostics()
    text = f"first=1\n#if {condition}\nbranch=new\n#else\nbranch=old\n"
    entries = read_properties(text, path, standard_macros(), diags)
    assert [(e.key, e.value) for e in entries] == [("first", "1"), *(("branch", v) for v in kept)]
    assert [(d.code, d.severity, d.span.line) for d in diags] == [("EP194", Severity.WARNING, 2)]


def test_stray_closers_in_properties_are_ignored_with_a_warning():
    diags = Diagnostics()
    entries = read_properties("a=1\n#endif\n#else\nb=2\n", "shaders/block.properties", {}, diags)
    assert [(e.key, e.value) for e in entries] == [("a", "1"), ("b", "2")]
    assert [(d.code, d.severity, d.span.line) for d in diags] == [
        ("EP193", Severity.WARNING, 2), ("EP193", Severity.WARNING, 3),
    ]


# ---------------------------------------------------------------------------------------- GLSL


def test_included_header_closes_the_includers_if(tmp_path):
    out = tmp_path / "out"
    result, manifest = _build("cross_include", out)
    assert not [d for d in result.diagnostics if d.code in ("EP193", "EP194")]
    fsh, modern, legacy = "shaders/composite.fsh", "shaders/lib/modern.glsl", "shaders/lib/legacy.glsl"
    # `#if MC_VERSION >= 11300` (taken) is closed by modern.glsl's `#else … #endif`; the untaken
    # `#if MC_VERSION < 11300` includes legacy.glsl on an inactive line, whose `#else` turns it on.
    assert _active_lines(out, manifest, "composite", "fragment") == [
        ("uniform sampler2D colortex0;", fsh, 2),
        ("in vec2 texcoord;", fsh, 3),
        ("/* RENDERTARGETS: 0 */", fsh, 4),
        ("layout(location = 0) out vec4 out0;", fsh, 5),
        ("const float scale = 1.0;", fsh, 7),
        ("const float gain = 2.0;", modern, 1),
        ("const float tint = 1.0;", legacy, 3),
        ("void main() {", fsh, 12),
        ("    out0 = texture(colortex0, texcoord) * scale * gain * tint;", fsh, 13),
        ("}", fsh, 14),
    ]
    for text, path, line in _active_lines(out, manifest, "composite", "fragment"):
        assert _pack_line("cross_include", path, line) == text
    assert manifest["programs"]["composite"]["files"] == [
        fsh, "shaders/composite.vsh", legacy, modern,
    ]


def test_stray_endif_with_nothing_open_anywhere_is_a_warning(tmp_path):
    out = tmp_path / "out"
    result, manifest = _build("stray_endif", out)
    (d,) = [d for d in result.diagnostics if d.code == "EP193"]
    assert d.severity is Severity.WARNING
    assert (d.span.path, d.span.line, d.span.column) == ("shaders/lib/common.glsl", 2, 1)
    assert "ignored" in d.message and "Iris" in d.message and d.help
    texts = [t for t, _, _ in _active_lines(out, manifest, "composite", "fragment")]
    assert "float half_() { return 0.5; }" in texts and "void main() {" in texts


def test_codes_are_warnings_in_the_registry():
    for code in ("EP193", "EP194"):
        entry = registry()[code]
        assert entry.severity is Severity.WARNING
        assert "Iris" in entry.why


def _flatten(files: dict[str, str], *, once: bool = False):
    diags = Diagnostics()
    graph = IncludeGraph.build(
        [p for p in files if p.endswith((".fsh", ".vsh"))], files.get, lambda p: p in files, diags
    )
    fs = flatten_stage(
        "shaders/a.fsh", graph, lambda p: files[p].splitlines(), standard_macros(), once, diags
    )
    return fs, diags


def _mapped(fs) -> list[tuple[str, str, int]]:
    rows = []
    for number, text in enumerate(fs.text.splitlines(), start=1):
        if not text.startswith(("#line ", "#version ")):
            rows.append((text, *map_line(fs.source_map(), number)))
    return rows


def test_if_opened_in_a_header_closes_in_the_includer():
    fs, diags = _flatten({
        "shaders/a.fsh": '#version 330\n#include "/lib/open.glsl"\nold();\n#else\nnew();\n#endif\nend();\n',
        "shaders/lib/open.glsl": "#if MC_VERSION < 11300\n",
    })
    assert len(diags) == 0, diags.codes()
    assert _mapped(fs) == [("new();", "shaders/a.fsh", 5), ("end();", "shaders/a.fsh", 7)]


def test_unterminated_if_at_the_end_of_a_program_keeps_the_taken_branch():
    fs, diags = _flatten({
        "shaders/a.fsh": '#version 330\nfirst();\n#include "/lib/tail.glsl"\nlast();\n',
        "shaders/lib/tail.glsl": "#ifdef MC_VERSION\ntaken();\n#else\nnot_taken();\n",
    })
    assert [(d.code, d.severity, d.span.path, d.span.line) for d in diags] == [
        ("EP194", Severity.WARNING, "shaders/lib/tail.glsl", 1),
    ]
    assert _mapped(fs) == [("first();", "shaders/a.fsh", 2), ("taken();", "shaders/lib/tail.glsl", 2)]


def test_inactive_include_of_a_balanced_header_is_not_spliced():
    fs, diags = _flatten({
        "shaders/a.fsh": '#version 330\n#ifdef NOPE\n#include "/lib/h.glsl"\n#endif\nx();\n',
        "shaders/lib/h.glsl": "#ifdef A\na();\n#endif\nh();\n",
    })
    assert len(diags) == 0
    assert fs.included == ["shaders/a.fsh"]
    assert _mapped(fs) == [("x();", "shaders/a.fsh", 5)]


def test_include_once_keeps_one_conditional_stack_across_files():
    # Enigma packs splice a file once, at its first include on an active line; the stack of open
    # conditionals is still one for the whole program.
    fs, diags = _flatten({
        "shaders/a.fsh": (
            '#version 330\n#if MC_VERSION >= 11300\n#include "/lib/tail.glsl"\n'
            '#include "/lib/tail.glsl"\nafter();\n'
        ),
        "shaders/lib/tail.glsl": "modern();\n#else\nlegacy();\n#endif\n",
    }, once=True)
    assert len(diags) == 0, diags.codes()
    assert _mapped(fs) == [("modern();", "shaders/lib/tail.glsl", 1), ("after();", "shaders/a.fsh", 5)]


def test_enigma_pack_builds_with_a_header_closing_the_programs_if(make_pack, tmp_path):
    pack = make_pack({
        "shaders/bundle.json": '{"name": "cross", "version": "1"}',
        "shaders/program/composite.vsh": (PACKS / "cross_include/shaders/composite.vsh").read_text(),
        "shaders/program/composite.fsh": (PACKS / "cross_include/shaders/composite.fsh").read_text(),
        "shaders/lib/modern.glsl": (PACKS / "cross_include/shaders/lib/modern.glsl").read_text(),
        "shaders/lib/legacy.glsl": (PACKS / "cross_include/shaders/lib/legacy.glsl").read_text(),
    })
    out = tmp_path / "out"
    result = build_pack(pack, out)
    assert result.ok, [d.concise() for d in result.errors]
    assert not [d for d in result.diagnostics if d.code in ("EP193", "EP194")]
    manifest = json.loads((out / "manifest.json").read_text())
    texts = [t for t, _, _ in _active_lines(out, manifest, "composite", "fragment")]
    assert "const float gain = 2.0;" in texts and "const float tint = 1.0;" in texts
    assert "const float scale = 0.5;" not in texts and "const float tint = 0.25;" not in texts


@pytest.mark.parametrize(
    "lines, balanced",
    [
        (["#ifndef G", "#define G", "#endif"], True),
        (["x", "#endif"], False),
        (["#if 1", "#else"], False),
        (["#elif 1"], False),
        (["/*", "#endif", "*/"], True),
        (["#if 1 \\", "#endif", "#endif"], True),
        (["// #endif", "  #  endif /* c */ "], False),
    ],
    ids=["guard", "stray-endif", "open", "stray-elif", "in-comment", "continued", "spaced"],
)
def test_conditionals_balanced(lines, balanced):
    assert conditionals_balanced(lines) is balanced


# --------------------------------------------------------------------------- lint and render


@pytest.mark.gl
@pytest.mark.parametrize("name", FIXTURES)
def test_lint_and_render_agree_on_the_fixture_packs(name, gl, monkeypatch, tmp_path):
    from enigma_pack.app.render import render_pack  # reason: keeps moderngl out of the front-end tests

    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    linted = lint_pack(PACKS / name, LintOptions())
    assert not linted.errors, [d.concise() for d in linted.errors]
    assert linted.compiled + linted.cached == linted.programs > 0
    rendered = render_pack(PACKS / name, size=(32, 18))
    assert rendered.ok, [d.concise() for d in (rendered.build_diagnostics or [])]
    assert rendered.image is not None and rendered.image.shape[:2] == (18, 32)
