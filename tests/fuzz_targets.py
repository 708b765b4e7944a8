"""Grammar-shaped fuzzing of the pack readers, shared by `tests/test_fuzz.py` (a bounded number of
examples in CI) and `benchmarks/fuzz.py` (the long run).

Every target turns generated text into a pack (or a scene, or a check configuration) and runs the
real reader on it. Inputs are built from the grammar's own pieces — keys, directives, operators,
block names, option annotations — then mutated (a character dropped, doubled or swapped for a
hostile one: NUL, a lone surrogate's bytes, an unbalanced quote or bracket), so they look like what
an author writes and break in the ways a typo breaks. The property of every target: **a coded
diagnostic whose span lies inside the pack's files (an existing file, its line within the file,
column ≥ 1), or a result — never an exception, never a hang**.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import strategies as st

from enigma_pack.core.lines import split_lines

__all__ = ["TARGETS", "check_build", "check_scene", "check_config", "check_subtrees"]

_IDENT = st.sampled_from(["SHADOWS", "BLOOM", "QUALITY", "FOG", "X", "Y_2", "MC_VERSION", "ENIGMA", "a", "_"])
_NUMBER = st.sampled_from(["0", "1", "2", "-1", "11300", "0x10", "1.5", "2e3", "010", "99999999999999999999", "1."])
_OP = st.sampled_from(["+", "-", "*", "/", "%", "<", ">", "<=", ">=", "==", "!=", "&&", "||", "!", "?", ":", "&",
                       "|", "^", "<<", ">>", "(", ")", ","])
_HOSTILE = st.sampled_from(["\x00", "\ufffd", "\\", "\"", "'", "[", "]", "{", "}", "#", "=", "\t", "\r", "\n", "é",
                            "\u202e", "/*", "*/", "//"])


@st.composite
def _expression(draw, depth: int = 0) -> str:
    """A preprocessor / custom-uniform expression, sometimes malformed."""
    kind = draw(st.integers(0, 6 if depth < 3 else 2))
    if kind == 0:
        return draw(_NUMBER)
    if kind == 1:
        return draw(_IDENT)
    if kind == 2:
        return f"defined({draw(_IDENT)})" if draw(st.booleans()) else f"defined {draw(_IDENT)}"
    if kind == 3:
        return f"{draw(_expression(depth + 1))} {draw(_OP)} {draw(_expression(depth + 1))}"
    if kind == 4:
        return f"({draw(_expression(depth + 1))})"
    if kind == 5:
        return f"{draw(st.sampled_from(['!', '-', '~']))}{draw(_expression(depth + 1))}"
    return f"{draw(_expression(depth + 1))} ? {draw(_expression(depth + 1))} : {draw(_expression(depth + 1))}"


@st.composite
def _mutated(draw, text: str) -> str:
    """``text`` with up to three edits: a character dropped, doubled, or replaced by a hostile one."""
    for _ in range(draw(st.integers(0, 3))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        edit = draw(st.integers(0, 2))
        if edit == 0:
            text = text[:i] + text[i + 1:]
        elif edit == 1:
            text = text[:i] + text[i] + text[i:]
        else:
            text = text[:i] + draw(_HOSTILE) + text[i + 1:]
    return text


_PROPERTY_LINE = st.one_of(
    st.builds(lambda n, v: f"profile.{n} = {v}", st.sampled_from(["LOW", "HIGH", "low", ""]),
              st.sampled_from(["SHADOWS !BLOOM QUALITY=2", "profile.LOW", "!", "QUALITY=", "X:Y"])),
    st.builds(lambda v: f"screen = {v}", st.sampled_from(["SHADOWS BLOOM [MORE]", "<profile> <empty> *", "[", ""])),
    st.builds(lambda v: f"sliders = {v}", st.sampled_from(["QUALITY", "", "NOPE"])),
    st.builds(lambda p, v: f"blend.{p} = {v}", st.sampled_from(["gbuffers_water", "composite", "gbuffers_water.colortex1"]),
              st.sampled_from(["SRC_ALPHA ONE_MINUS_SRC_ALPHA ONE ZERO", "off", "ONE", "SRC_ALPHA NOPE 1 2"])),
    st.builds(lambda p, v: f"program.{p}.enabled = {v}", st.sampled_from(["composite", "world-1/composite", "x"]),
              st.sampled_from(["BLOOM", "!BLOOM", "false", "BLOOM && FOG", "("])),
    st.builds(lambda n, e: f"uniform.float.{n} = {e}", st.sampled_from(["myValue", "frameTimeCounter", "1x"]),
              _expression()),
    st.builds(lambda n, e: f"variable.float.{n} = {e}", st.sampled_from(["tmp", "a"]), _expression()),
    st.builds(lambda v: f"size.buffer.colortex1 = {v}", st.sampled_from(["0.5 0.5", "2.0", "a b", "-1 -1", "1e9 1e9"])),
    st.builds(lambda v: f"scale.composite = {v}", st.sampled_from(["0.5", "0.5 0.25 0.25", "2", "x"])),
    st.builds(lambda v: f"texture.composite.colortex1 = {v}", st.sampled_from(["tex/a.png", "../x.png", "/etc/passwd", ""])),
    st.builds(lambda e: f"#if {e}", _expression()), st.just("#else"), st.just("#endif"),
    st.builds(lambda n: f"#ifdef {n}", _IDENT), st.just("key = value \\"), st.just("# a comment"), st.just(""),
)

_BLOCK_LINE = st.one_of(
    st.builds(lambda n, v: f"block.{n} = {v}", st.sampled_from(["10", "11", "-1", "x", "99999999999"]),
              st.sampled_from(["minecraft:stone minecraft:dirt", "grass_block:snowy=true", "stone:a=b:c=d",
                               "minecraft:water minecraft:flowing_water", "", "%tag", "minecraft:"])),
    st.builds(lambda e: f"#if {e}", _expression()), st.just("#else"), st.just("#endif"),
    st.builds(lambda n: f"layer.translucent = {n}", st.sampled_from(["minecraft:glass", "", "x:y:z"])),
    st.just("block.30 = minecraft:water \\"), st.just("  minecraft:ice"), st.just(""),
)


@st.composite
def _program(draw) -> str:
    lines = [draw(st.sampled_from(["#version 330 core", "#version 120", "#version 460 compatibility", "#version", ""]))]
    for _ in range(draw(st.integers(0, 8))):
        lines.append(draw(st.one_of(
            st.builds(lambda e: f"#if {e}", _expression()), st.just("#else"), st.just("#endif"),
            st.builds(lambda e: f"#elif {e}", _expression()),
            st.builds(lambda n, v: f"#define {n} {v} // [0 1 2]", _IDENT, _NUMBER),
            st.builds(lambda n: f"#define {n} // an effect", _IDENT),
            st.builds(lambda v: f"/* RENDERTARGETS: {v} */", st.sampled_from(["0", "0,1,2", "", "99", "a,b", "0,,1"])),
            st.builds(lambda v: f"/* DRAWBUFFERS:{v} */", st.sampled_from(["0", "01", "x", ""])),
            st.builds(lambda v: f"const int shadowMapResolution = {v};", st.sampled_from(["2048", "-1", "x", "1e40", ""])),
            st.builds(lambda v: f"const float sunPathRotation = {v};", st.sampled_from(["30.0", "1e999", "-", "NaN"])),
            st.builds(lambda v: f'#include "{v}"', st.sampled_from(["/lib/a.glsl", "lib/a.glsl", "../../etc/x", "", "/"])),
            st.just("uniform sampler2D colortex0;"), st.just("layout(location = 0) out vec4 c;"),
        )))
    lines.append("void main() { }")
    return "\n".join(lines) + "\n"


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(text.encode("utf-8", "surrogatepass"))


def _spans_in_bounds(root: Path, diagnostics) -> None:
    for d in diagnostics:
        assert d.code.startswith("EP"), d
        s = d.span
        if s is None or s.path.startswith("engine:"):
            continue
        f = root / s.path
        assert f.is_file(), f"{d.code} points at `{s.path}`, not a file of the pack"
        # The pack's one line convention (CR LF, CR, LF: enigma_pack.core.lines), as an editor counts.
        lines = split_lines(f.read_bytes().decode("utf-8", "replace"))
        assert 1 <= s.line <= len(lines) + 1, f"{d.code} {s}: line out of bounds ({len(lines)} lines)"
        assert s.column >= 1, f"{d.code} {s}: column {s.column}"


def check_build(files: dict[str, str]) -> None:
    """Build a pack of ``files``; every diagnostic coded and in bounds, no exception."""
    from enigma_pack.build import build_pack

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "pack"
        _write(root, files)
        result = build_pack(root, Path(tmp) / "out")
        _spans_in_bounds(root, result.diagnostics)
        if result.ok:
            assert (Path(tmp) / "out" / "manifest.json").is_file()


def check_scene(text: str) -> None:
    from enigma_runtime.scene import SceneError, parse_scene

    try:
        parse_scene(text, path="scene.yaml")
    except SceneError as exc:
        assert str(exc).startswith("scene.yaml"), exc


def check_config(text: str) -> None:
    from enigma_pack.app.check.config import load_config
    from enigma_pack.core.diagnostics import Diagnostics

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "shaders").mkdir()
        (root / "enigma-check.yaml").write_bytes(text.encode("utf-8", "surrogatepass"))
        diags = Diagnostics()
        load_config(root, diags)
        _spans_in_bounds(root, diags)


_SCENE_LINE = st.one_of(
    st.just("name: s"), st.just("camera:"), st.builds(lambda v: f"  position: {v}", st.sampled_from(
        ["[1, 2, 3]", "[1, 2]", "x", "[1e400, 0, 0]", "[nan, 0, 0]"])),
    st.builds(lambda v: f"  fov: {v}", st.sampled_from(["70", "0", "180", "-1", "x", "1e9"])),
    st.builds(lambda v: f"  yaw: {v}", _NUMBER), st.builds(lambda v: f"time_ticks: {v}", _NUMBER),
    st.builds(lambda v: f"rain: {v}", st.sampled_from(["0.5", "2", "-1", "x"])),
    st.builds(lambda v: f"size: {v}", st.sampled_from(["[320, 180]", "320x180", "[0, 0]", "[99999, 1]", "a"])),
    st.builds(lambda v: f"origin: {v}", st.sampled_from(["[3e7, 0, 3e7]", "[1, 2]", "x"])),
    st.builds(lambda v: f"options: {v}", st.sampled_from(["{A: 1}", "{A: [1]}", "[A]", "{1: 2}", "{}"])),
    st.builds(lambda v: f"world: {v}", st.sampled_from(["{seed: 1}", "{size_chunks: 0}", "{sea_level: x}", "{nope: 1}"])),
    st.just("unknown: 1"), st.just("- a"), st.just(": :"), st.just("  - [")
)

_CONFIG_LINE = st.one_of(
    st.builds(lambda v: f"scenes: {v}", st.sampled_from(["[default, sunset]", "[]", "default", "[../../x.yaml]", "[nosuch]"])),
    st.builds(lambda v: f"profiles: {v}", st.sampled_from(["[LOW, HIGH]", "LOW", "[1]", "[]"])),
    st.builds(lambda v: f"size: {v}", st.sampled_from(["[160, 90]", "160x90", "[0, 1]", "x"])),
    st.builds(lambda v: f"tolerance: {v}", st.sampled_from(["{mean: 1.5}", "{flip: 2}", "{pixel: 1.5}", "{nope: 1}", "1"])),
    st.builds(lambda v: f"goldens: {v}", st.sampled_from(["goldens", "/abs", "../up", "[]"])),
    st.just("unknown: 1"), st.just("- a"), st.just(": :"),
)


_MEMO_LINE = st.one_of(
    st.builds(lambda n, v: f"#define {n} {v}", _IDENT, st.one_of(_NUMBER, _IDENT)),
    st.builds(lambda n, a: f"#define {n}(x) (x * {a})", _IDENT, _IDENT), st.builds(lambda n: f"#undef {n}", _IDENT),
    st.builds(lambda a, b: f"float v = {a}({b}) + {b};", _IDENT, _IDENT), st.just("float __LINE__;"),
)
_MEMO_COND = st.one_of(st.builds(lambda e: f"#if {e}", _expression()), st.builds(lambda n: f"#ifdef {n}", _IDENT),
                       st.builds(lambda n: f"#ifndef {n}", _IDENT))
# What the memo must refuse or budget for (stray conditionals, pasting, `#version`, comments left
# open, bad directives): rare, so most examples have memoisable headers.
_MEMO_RARE = st.sampled_from(["#define CAT(a, b) a##b", "#version 120", "#warning w", "/* open", "close */", "#frob",
                              "#endif", "#else", "#if 1"])


def _memo_file(includes: list[str]) -> st.SearchStrategy[str]:
    leaf = st.one_of(_MEMO_LINE, _MEMO_LINE, *([st.sampled_from([f'#include "{h}"' for h in includes])] * 2 if includes else []))
    block = st.recursive(
        st.lists(leaf, min_size=1, max_size=3).map("\n".join),
        lambda inner: st.one_of(
            st.tuples(_MEMO_COND, inner, st.one_of(st.none(), inner)).map(
                lambda t: "\n".join([t[0], t[1], *([] if t[2] is None else ["#else", t[2]]), "#endif"])),
            st.lists(inner, min_size=1, max_size=3).map("\n".join)),
        max_leaves=8)
    return st.lists(st.one_of(block, block, block, _MEMO_RARE), max_size=4).map("\n".join)


# Headers include only those after them (c none, b c, a b and c): no cycles, so subtrees are shared.
# Programs c and d include the same headers in the same order with nothing of their own: where the
# headers are memoisable, d replays what c recorded.
_MEMO_PACK = st.tuples(
    _memo_file(["/lib/a.glsl", "/lib/b.glsl", "/lib/c.glsl"]), _memo_file(["/lib/a.glsl", "/lib/b.glsl", "/lib/c.glsl"]),
    _memo_file(["/lib/b.glsl", "/lib/c.glsl"]), _memo_file(["/lib/c.glsl"]), _memo_file([]),
    st.lists(st.sampled_from(["a", "b", "c"]), min_size=1, max_size=4),
).map(lambda t: {"shaders/a.fsh": "#version 330\n" + t[0], "shaders/b.fsh": "#version 330\n" + t[1],
                 "shaders/c.fsh": "#version 330\n" + "".join(f'#include "/lib/{h}.glsl"\n' for h in t[5]),
                 "shaders/d.fsh": "#version 330\n" + "".join(f'#include "/lib/{h}.glsl"\n' for h in t[5]),
                 "shaders/lib/a.glsl": t[2], "shaders/lib/b.glsl": t[3], "shaders/lib/c.glsl": t[4]})


def check_subtrees(files: dict[str, str]) -> None:
    """Every program flattened with the include-subtree memo equals it flattened without."""
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.resolve.flatten import flatten_stage, subtree_store
    from enigma_pack.resolve.includes import IncludeGraph
    from enigma_pack.resolve.macros import STAGE_MACROS, standard_macros

    programs = sorted(p for p in files if p.endswith(".fsh"))
    graph = IncludeGraph.build(programs, files.get, lambda p: p in files, Diagnostics())

    def lines(path: str) -> list[str]:
        return split_lines(files[path])

    env = standard_macros()
    store = subtree_store(graph, lines, [*env, *STAGE_MACROS.values()])
    for prog in programs:
        runs = []
        for memo in (None, store):
            d = Diagnostics()
            fs = flatten_stage(prog, graph, lines, env, False, d, {}, memo)
            runs.append((None if fs is None else (fs.text, fs.segments, fs.files, fs.expanded, list(fs.macros.items()),
                                                   [(sl.text, sl.path, sl.line) for sl in fs.lines], fs.included),
                         [repr(x) for x in d]))
        assert runs[0] == runs[1], prog


def _text(lines) -> st.SearchStrategy[str]:
    return st.lists(lines, max_size=12).map("\n".join).flatmap(_mutated)


#: name -> (strategy, check): what tests/test_fuzz.py and benchmarks/fuzz.py run.
TARGETS = {
    "shaders.properties": (_text(_PROPERTY_LINE).map(lambda t: {
        "shaders/shaders.properties": t, "shaders/composite.fsh": "#version 330 core\nvoid main() {}\n"}), check_build),
    "block.properties": (_text(_BLOCK_LINE).map(lambda t: {
        "shaders/block.properties": t, "shaders/gbuffers_terrain.fsh": "#version 330 core\nvoid main() {}\n"}), check_build),
    "program (#if, comment and const directives)": (
        st.tuples(_program().flatmap(_mutated), _program()).map(lambda p: {
            "shaders/composite.fsh": p[0], "shaders/lib/a.glsl": p[1]}), check_build),
    "custom uniform expressions": (st.lists(_expression(), min_size=1, max_size=4).flatmap(
        lambda es: _mutated("\n".join(f"uniform.float.u{i} = {e}" for i, e in enumerate(es)))).map(lambda t: {
            "shaders/shaders.properties": t,
            "shaders/composite.fsh": "#version 330 core\nuniform float u0;\nvoid main() {}\n"}), check_build),
    "include subtrees (memo = no memo)": (_MEMO_PACK, check_subtrees),
    "scene YAML": (_text(_SCENE_LINE), check_scene),
    "enigma-check.yaml": (_text(_CONFIG_LINE), check_config),
}
