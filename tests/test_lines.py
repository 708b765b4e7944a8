"""One line convention for every span and snippet (enigma_pack.core.lines): CR LF, CR and LF end a
line; form feed, NEL and U+2028 do not (``str.splitlines`` breaks at them, an editor and the GLSL
driver do not)."""

from __future__ import annotations

import json

from enigma_pack.cli import main
from enigma_pack.core.lines import split_lines


def test_split_lines_breaks_at_cr_lf_and_crlf_only():
    assert split_lines("a\r\nb\rc\nd") == ["a", "b", "c", "d"]
    assert split_lines("a\x0cb\x85c\u2028d\x1ce\n") == ["a\x0cb\x85c\u2028d\x1ce"]
    assert split_lines("a\n\n") == ["a", ""]
    assert split_lines("\r") == [""]
    assert split_lines("") == []


def _diags(runner, root, out):
    r = runner.invoke(main, ["build", str(root), "-o", str(out), "--warnings", "--format", "json"])
    assert "Traceback" not in r.output
    return json.JSONDecoder().raw_decode(r.stdout.lstrip())[0], r


def test_a_glsl_span_counts_lines_as_the_editor_does(tmp_path, runner):
    """A form feed and a U+2028 in comments above a missing include: the span is on the include's
    line as an editor numbers it (4), and the snippet is that line."""
    root = tmp_path / "pack"
    (root / "shaders").mkdir(parents=True)
    (root / "shaders" / "composite.fsh").write_text(
        "#version 330 core\n// page\x0cbreak\n// line\u2028separator\r#include \"/lib/none.glsl\"\nvoid main() {}\n",
        encoding="utf-8")
    diags, _ = _diags(runner, root, tmp_path / "out")
    missing = [d for d in diags if "none.glsl" in d["message"]]
    assert missing, diags
    assert missing[0]["span"]["line"] == 4, missing[0]
    r = runner.invoke(main, ["build", str(root), "-o", str(tmp_path / "out2"), "--format", "full"])
    assert '#include "/lib/none.glsl"' in r.stderr, r.stderr


def test_a_lone_cr_in_block_properties_is_a_line_break(tmp_path, runner):
    """Java's Properties (which Iris reads block.properties with) ends a line at a lone CR: the
    warning for the second entry points at line 2 of what an editor shows."""
    root = tmp_path / "pack"
    (root / "shaders").mkdir(parents=True)
    (root / "shaders" / "composite.fsh").write_text("#version 330 core\nvoid main() {}\n")
    (root / "shaders" / "block.properties").write_bytes(b"block.10=minecraft:stone\rlock.11=minecraft:dirt\r")
    diags, _ = _diags(runner, root, tmp_path / "out")
    bad = [d for d in diags if d["code"] == "EP147"]
    assert bad and bad[0]["span"]["line"] == 2, diags
