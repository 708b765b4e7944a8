"""Driver info logs -> LogEntry (every fixture), source preparation and line mapping; no GL needed."""

from __future__ import annotations

from pathlib import Path

import pytest

from enigma_pack.core.driverlog import DriverInfo, map_entry, source_column
from enigma_pack.core.glsl.prepare import prepare_stage, prepare_text
from enigma_pack.core.driverlog import LogEntry, parse_log

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "driver_logs"


def _none(text: str) -> str | None:
    return None if text == "-" else text


def load_fixture(path: Path) -> tuple[str | None, list[tuple], str]:
    """A fixture is `# key: value` header lines, `# ---`, then the log verbatim.

    Each `# expect: severity | source | line | column | code | message` line is one entry, `-` for
    None and `\\n` for a line break inside a message.
    """
    head, _, log = path.read_text(encoding="utf-8").partition("# ---\n")
    vendor, expected = None, []
    for line in head.splitlines():
        if line.startswith("# vendor: "):
            vendor = _none(line[len("# vendor: ") :].strip())
        elif line.startswith("# expect: "):
            sev, src, ln, col, code, msg = (p.strip() for p in line[len("# expect: ") :].split(" | ", 5))
            as_int = lambda s: None if s == "-" else int(s)  # noqa: E731
            message = msg.replace("\\n", "\n")
            expected.append((sev, as_int(src), as_int(ln), as_int(col), _none(code), message))
    return vendor, expected, log


FIXTURE_FILES = sorted(FIXTURES.glob("*.log"))


def test_fixtures_exist_for_every_dialect():
    prefixes = {p.name.split("_")[0] for p in FIXTURE_FILES}
    assert {"mesa", "nvidia", "glslang", "amd", "threedlabs"} <= prefixes


@pytest.mark.parametrize("path", FIXTURE_FILES, ids=[p.stem for p in FIXTURE_FILES])
def test_parse_log_fixture(path):
    vendor, expected, log = load_fixture(path)
    assert expected, "a fixture must expect at least one entry"
    entries = parse_log(log, vendor)
    got = [(e.severity, e.source, e.line, e.column, e.code, e.message) for e in entries]
    assert got == expected
    # The raw text of every entry is a line (or lines) of the log.
    for e in entries:
        for raw in e.raw.split("\n"):
            assert raw in log.splitlines()


@pytest.mark.parametrize("path", FIXTURE_FILES, ids=[p.stem for p in FIXTURE_FILES])
def test_autodetect_matches_explicit_vendor(path):
    vendor, _, log = load_fixture(path)
    assert parse_log(log, None) == parse_log(log, vendor)


@pytest.mark.parametrize(
    "log, vendor, expected",
    [
        ("0:3(5): error: `x' undeclared\r\n0:4(1): warning: w\r\n", "mesa",
         [("error", 3, "`x' undeclared"), ("warning", 4, "w")]),
        ("", None, []),
        ("\n\n  \n", None, []),
        ("0:3(5): error: a\n", "other", [("error", 3, "a")]),
        ("something went badly\n", None, [("info", None, "something went badly")]),
        ("Internal error: out of registers\n", None, [("error", None, "Internal error: out of registers")]),
        ("error: first\n    second line\n", "mesa", [("error", None, "first\nsecond line")]),
        ("0:7(2): info: just so you know\n", "mesa", [("info", 7, "just so you know")]),
        ("0(3) : fatal error C9999: out of memory\n", "nvidia", [("error", 3, "out of memory")]),
        ("NOTE: 0:4: 'f' : note text\n", "glslang", [("info", 4, "'f' : note text")]),
        # Mesa's preprocessor: the location line ends at `error: `, the message is the next line.
        ('16:13(47): preprocessor error: \nPasting "f_8" and "(" does not give a valid preprocessing token.\n'
         '16:13(47): preprocessor error: \nPasting "g_0" and "(" does not give a valid preprocessing token.\n',
         "mesa", [("error", 13, 'Pasting "f_8" and "(" does not give a valid preprocessing token.'),
                  ("error", 13, 'Pasting "g_0" and "(" does not give a valid preprocessing token.')]),
        ("0:2(1): error: \n", "mesa", [("error", 2, "")]),
    ],
    ids=["crlf", "empty", "blank-lines", "other-family-autodetects", "unmatched-info", "unmatched-error",
         "indented-continuation", "mesa-info", "nvidia-fatal", "glslang-note", "mesa-message-on-next-line",
         "mesa-empty-message-at-end"],
)
def test_parse_log_edge_cases(log, vendor, expected):
    assert [(e.severity, e.line, e.message) for e in parse_log(log, vendor)] == expected


def test_parse_log_unknown_vendor_is_a_programming_error():
    with pytest.raises(ValueError, match="unknown log dialect"):
        parse_log("", "intel")


def test_vendor_restricts_dialect():
    # A Mesa line read as NVIDIA is not understood: it stays a located-less entry, not a wrong line.
    (entry,) = parse_log("0:5(12): error: `x' undeclared\n", "nvidia")
    assert (entry.line, entry.source) == (None, None)


# ---------------------------------------------------------------------------------------------------
# the one source preparation (enigma_pack.core.glsl.prepare)


FLAT = (
    "#version 330 core\n"  # 1
    "#line 2 1\n"  # 2
    "// see #include \"lib/a.glsl\" for details\n"  # 3
    "#line 1 2\n"  # 4
    "/* a block comment\n"  # 5
    "#line 99 9\n"  # 6  (inside the comment: not a directive, kept)
    "*/ float x; #include \"x\"\n"  # 7
    "  #  line 5 3\n"  # 8  (spaces are allowed around `#`)
    "void main() {}\n"  # 9
)


def test_prepare_text_blanks_line_directives_and_keeps_line_count():
    out = prepare_text(FLAT)
    lines = out.split("\n")
    assert len(lines) == len(FLAT.split("\n"))
    assert lines[1] == "" and lines[3] == "" and lines[7] == ""
    assert lines[5] == "#line 99 9"
    assert lines[0] == "#version 330 core" and lines[8] == "void main() {}"


def test_prepare_text_defuses_include_text_keeping_columns():
    out = prepare_text(FLAT).split("\n")
    assert "#include" not in "\n".join(out)
    assert out[2] == '// see #_nclude "lib/a.glsl" for details'
    assert len(out[2]) == len(FLAT.split("\n")[2])
    assert out[6].index("float") == FLAT.split("\n")[6].index("float")


def test_prepare_stage_removes_unused_functions_only_when_asked():
    src = "#version 330\n#line 2 1\nfloat unused() { return 1.0; }\nvoid main() {}\n"
    kept = prepare_stage(src, "fragment", remove_unused=False)
    assert kept.text == "#version 330\n\nfloat unused() { return 1.0; }\nvoid main() {}\n" and kept.removed == ()
    removed = prepare_stage(src, "fragment")
    assert removed.text == "#version 330\n\n\nvoid main() {}\n"
    assert removed.removed == ("unused",)


def test_prepare_stage_rejects_a_transform_that_moves_lines(monkeypatch):
    import enigma_pack.core.glsl.prepare as prepare

    monkeypatch.setattr(prepare, "remove_unused_functions", lambda text: (text.replace("a\n", ""), ["a"]))
    with pytest.raises(RuntimeError, match="line count"):
        prepare.prepare_stage("a\nb\n", "fragment")


def test_prepare_stage_rewrites_compatibility_profile_keeping_numbers():
    src = "#version 120\nfloat helper(float x) {\n    return x;\n}\nvoid main() { gl_FragColor = vec4(0); }\n"
    out = prepare_stage(src, "fragment")
    assert "helper" not in out.text and out.removed == ("helper",)
    assert out.rewritten and "gl_FragColor" not in out.text
    # line i of numbered() is what the driver calls line i (the rewrite's header lines dropped)
    assert out.numbered().split("\n")[4].startswith("void main()")
    as_written = prepare_stage(src, "fragment", core=False)
    assert not as_written.rewritten and "gl_FragColor" in as_written.text
    assert as_written.text.count("\n") == src.count("\n")


# ---------------------------------------------------------------------------------------------------
# map_entry

SOURCE_MAP = {
    "files": ["<generated>", "shaders/composite.fsh", "shaders/lib/a.glsl", "shaders/lib/c.glsl"],
    "segments": [[1, 1, 1], [3, 1, 2], [5, 2, 1], [7, 3, 1], [12, 2, 3], [14, 1, 4]],
}


def _entry(line, source=0):
    return LogEntry("error", source, line, 1, None, "m", "m")


@pytest.mark.parametrize(
    "line, expected",
    [
        (1, ("shaders/composite.fsh", 1)),
        (3, ("shaders/composite.fsh", 2)),
        (6, ("shaders/lib/a.glsl", 2)),
        (10, ("shaders/lib/c.glsl", 4)),
        (12, ("shaders/lib/a.glsl", 3)),
        (20, ("shaders/composite.fsh", 10)),
        (None, None),
    ],
    ids=["version", "entry", "header", "deep-header", "back-in-header", "entry-tail", "no-line"],
)
def test_map_entry_prepared(line, expected):
    assert map_entry(_entry(line), SOURCE_MAP) == expected


def test_map_entry_before_first_segment_is_unmapped():
    sm = {"files": ["<generated>", "a"], "segments": [[3, 1, 1]]}
    assert map_entry(_entry(2), sm) is None


@pytest.mark.parametrize(
    "source, line, expected",
    [(3, 4, ("shaders/lib/c.glsl", 4)), (0, 1, ("<generated>", 1)), (9, 4, None), (None, 4, None)],
    ids=["file-id", "generated", "bad-id", "no-source"],
)
def test_map_entry_unprepared_trusts_driver_numbers(source, line, expected):
    assert map_entry(_entry(line, source), SOURCE_MAP, prepared=False) == expected


# ---------------------------------------------------------------------------------------------------
# DriverInfo


@pytest.mark.parametrize(
    "vendor, renderer, version, family, compat",
    [
        ("Mesa/X.org", "llvmpipe (LLVM 15.0.6)", "4.5 (Core Profile) Mesa 22.3.6", "mesa", False),
        ("Mesa/X.org", "llvmpipe (LLVM 15.0.6)", "4.6 (Compatibility Profile) Mesa 22.3.6", "mesa", True),
        ("AMD", "AMD Radeon RX 6600 (radeonsi)", "4.6 (Compatibility Profile) Mesa 23.1", "mesa", True),
        ("Intel", "Mesa Intel(R) UHD Graphics 620", "4.6 (Compatibility Profile) Mesa 23.0", "mesa", True),
        ("NVIDIA Corporation", "NVIDIA GeForce RTX 3070/PCIe", "4.6.0 NVIDIA 535.104", "nvidia", False),
        ("ATI Technologies Inc.", "AMD Radeon RX 580", "4.6.14761 Compatibility Profile", "amd", True),
        ("Apple", "Apple M1", "2.1 Metal - 83.1", "other", True),
    ],
    ids=[
        "llvmpipe-core", "llvmpipe-compat", "radeonsi", "intel-mesa", "nvidia", "amd-windows", "apple-legacy",
    ],
)
def test_driver_info_family(vendor, renderer, version, family, compat):
    info = DriverInfo(vendor, renderer, version, "4.60")
    assert info.family == family
    assert info.compat_profile is compat
    assert info.identity() == f"{vendor}|{renderer}|{version}|4.60"


# ---------------------------------------------------------------------------------------------------
# source_column: Mesa's columns count a re-spaced line (values measured on llvmpipe 22.3.6)


@pytest.mark.parametrize(
    "line, mesa_column, real_column",
    [
        ("    c = vec4(undefinedVar);", 11, 14),
        ("\t\tc = vec4(undefinedVar);", 11, 12),
        ("c   =   vec4(undefinedVar);", 10, 14),
        ("c = vec4(  undefinedVar);", 11, 12),
        ("c = /* comment */ vec4(undefinedVar);", 10, 24),
        ("c = vec4(1.0);\t/* a */  /* b */ c += vec4(undefinedVar);", 26, 43),
        ("void main(){ float x = 1; }", 14, 14),
    ],
    ids=["indent", "tabs", "inner-runs", "after-paren", "comment", "comments-and-tab", "unchanged"],
)
def test_source_column_undoes_mesa_respacing(line, mesa_column, real_column):
    text = "#version 330 core\n" + line + "\n"
    entry = LogEntry("error", 0, 2, mesa_column, None, "m", "m")
    assert source_column(entry, text, "mesa") == real_column
    assert source_column(entry, text, "nvidia") == mesa_column


def test_source_column_line_inside_a_block_comment():
    text = "/* one\n   two */  x = y;\n"
    entry = LogEntry("error", 0, 2, 2, None, "m", "m")
    assert source_column(entry, text, "mesa") == text.split("\n")[1].index("x") + 1


@pytest.mark.parametrize(
    "line, column",
    [(None, 3), (2, None), (99, 3), (2, 999)],
    ids=["no-line", "no-column", "line-out-of-range", "column-out-of-range"],
)
def test_source_column_falls_back_to_the_driver_column(line, column):
    entry = LogEntry("error", 0, line, column, None, "m", "m")
    assert source_column(entry, "a\n  b\n", "mesa") == column


def test_a_stage_needing_a_missing_extension_is_a_driver_limit_with_its_followers_noted():
    from enigma_pack.core.driverlog import log_diagnostics, parse_log

    log = ("0:2(12): error: extension `GL_KHR_shader_subgroup_quad' unsupported in compute shader\n"
           "0:9(22): error: `gl_SubgroupID' undeclared\n"
           "0:9(22): warning: `x' used uninitialized\n")
    sm = {"files": ["<generated>", "shaders/a.csh"], "segments": [[1, 0, 1], [2, 1, 1]]}
    diags = log_diagnostics(parse_log(log, "mesa"), subject="compute shader of `c1`", error_code="EP401",
                            warning_code="EP402", limit_code="EP405", source_map=sm, family="mesa")
    assert [(d.code, d.span.line) for d in diags] == [("EP405", 1), ("EP405", 8), ("EP402", 8)]
    assert not any("may follow" in n for n in diags[0].notes)
    assert any("lacks `GL_KHR_shader_subgroup_quad`" in n for n in diags[1].notes)
    # Without a limit code (the runtime's failures) every error stays an error.
    plain = log_diagnostics(parse_log(log, "mesa"), subject="s", error_code="EP401", source_map=sm, family="mesa")
    assert [d.code for d in plain] == ["EP401", "EP401"]
    assert any("lacks `GL_KHR_shader_subgroup_quad`" in n for n in plain[1].notes)
    # Asked with `: enable`, Mesa warns about the extension and fails on its built-ins.
    enable = ("0:1(12): warning: extension `GL_KHR_shader_subgroup_ballot' unsupported in compute shader\n"
              "0:9(22): error: `gl_SubgroupID' undeclared\n")
    got = log_diagnostics(parse_log(enable, "mesa"), subject="s", error_code="EP401", warning_code="EP402",
                          limit_code="EP405", source_map=sm, family="mesa")
    assert [d.code for d in got] == ["EP405", "EP405"]
    # NVIDIA words it differently.
    nv = parse_log("0(3) : error C0202: extension GL_KHR_shader_subgroup_basic not supported in profile gp5cp\n",
                   "nvidia")
    assert [d.code for d in log_diagnostics(nv, subject="s", error_code="EP401", limit_code="EP405")] == ["EP405"]


def test_prepare_text_defuses_pastes_beside_a_punctuator_keeping_columns():
    from enigma_pack.core.glsl.prepare import prepare_text

    src = ("#define CONV(a, b, x) conv_ ## a ## _to_ ## b ##(x)\n#define CAT(a, b) a ## b\n"
           "/* #define K(x) x ##( */\nfloat y = CONV(1, 2, 3.0);\n")
    out = prepare_text(src)
    lines = out.split("\n")
    assert lines[0] == "#define CONV(a, b, x) conv_ ## a ## _to_ ## b   (x)"
    assert lines[1] == "#define CAT(a, b) a ## b"  # a valid paste stays
    assert lines[2] == "/* #define K(x) x ##( */"  # inside a comment: untouched
    assert [len(a) for a in src.split("\n")] == [len(b) for b in lines]


@pytest.mark.gl
def test_a_paste_iris_accepts_compiles_here(gl):
    from enigma_pack.core.glsl.prepare import prepare_text

    frag = ("#version 330 core\n#define CONV(a, b, x) conv_ ## a ## _to_ ## b ##(x)\n"
            "float conv_1_to_2(float v) { return v * 0.5; }\nout vec4 o;\n"
            "void main() { o = vec4(CONV(1, 2, 1.0)); }\n")
    vert = "#version 330 core\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"
    import moderngl

    with pytest.raises(moderngl.Error):
        gl.program(vertex_shader=vert, fragment_shader=frag)
    gl.program(vertex_shader=vert, fragment_shader=prepare_text(frag)).release()
