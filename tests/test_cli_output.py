"""Diagnostic output formats and `explain`, read as a person (and a CI log parser) would."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from enigma_pack.cli import main
from enigma_pack.core.codes import registry

BROKEN = Path(__file__).resolve().parent / "broken"


def _run(runner, fmt, tmp_path, case="EP201_missing_include"):
    return runner.invoke(main, ["build", str(BROKEN / case / "pack"), "-o", str(tmp_path / "o"), "--format", fmt])


def test_full_format_has_snippet_caret_notes_help(runner, tmp_path):
    r = _run(runner, "full", tmp_path)
    err = r.stderr
    assert r.exit_code == 1
    assert "error[EP201]: Included file `/lib/missing.glsl` does not exist" in err
    assert "shaders/lib/b.glsl:3:1" in err
    assert '3 | #include "/lib/missing.glsl"' in err
    assert "  | " + "^" * len('#include "/lib/missing.glsl"') in err
    assert "= note: `shaders/lib/a.glsl` is included from `shaders/composite.fsh:2`" in err
    assert "= help:" in err


def test_full_format_caret_under_bad_factor(runner, tmp_path):
    err = _run(runner, "full", tmp_path, "EP241_bad_blend_factor").stderr
    line = next(l for l in err.splitlines() if l.startswith("2 | "))
    caret = next(l for l in err.splitlines() if "^" in l)
    start = line.index("ONE_MINUS_SRC_ALPA")
    assert caret.index("^") == start and caret.count("^") == len("ONE_MINUS_SRC_ALPA")


def test_json_format_is_machine_readable(runner, tmp_path):
    r = _run(runner, "json", tmp_path)
    data = json.loads(r.stdout)
    (d,) = [d for d in data if d["code"] == "EP201"]
    assert d["severity"] == "error" and d["span"]["line"] == 3 and d["span"]["path"].endswith("shaders/lib/b.glsl")
    assert len(d["notes"]) == 2


def test_github_format(runner, tmp_path):
    err = _run(runner, "github", tmp_path).stderr
    line = next(l for l in err.splitlines() if l.startswith("::error "))
    assert "file=" in line and "shaders/lib/b.glsl,line=3,col=1,title=EP201::EP201 Included file" in line


def test_concise_paths_relative_to_cwd(runner, tmp_path, monkeypatch):
    monkeypatch.chdir(BROKEN)
    r = runner.invoke(main, ["build", "EP201_missing_include/pack", "-o", str(tmp_path / "o"), "--format", "concise"])
    assert "EP201_missing_include/pack/shaders/lib/b.glsl:3:1: EP201 " in r.stderr


@pytest.mark.parametrize("code", sorted(registry()))
def test_every_code_is_explained(runner, code):
    info = registry()[code]
    assert info.what and info.why and info.example and info.fix, code
    assert info.code.startswith("EP") and len(info.code) == 5
    r = runner.invoke(main, ["explain", code.lower()])
    assert r.exit_code == 0 and info.name in r.stdout


def test_code_bands_match_stage_areas():
    bands = {"pack": "1", "preprocessor": "1", "directives": "1", "expressions": "1", "materials": "1",
             "includes": "2", "options": "2", "properties": "2", "plan": "2", "programs": "2",
             "lint": "3", "lint_glsl": "3", "gl": "4", "runtime": "4", "check": "5", "bench": "5"}
    for code, info in registry().items():
        assert code[2] == bands[info.area], (code, info.area)


def test_explain_unknown_code_is_usage_error(runner):
    r = runner.invoke(main, ["explain", "EP999"])
    assert r.exit_code == 2


def test_every_registered_code_is_emitted_somewhere():
    root = Path(__file__).resolve().parent.parent
    source = "\n".join(p.read_text() for d in ("enigma_pack", "runtime") for p in (root / d).rglob("*.py"))
    unused = [c for c in registry() if f'"{c}"' not in source and f"'{c}'" not in source]
    assert not unused, f"registered but never emitted: {unused}"


def test_an_internal_error_exits_3_with_its_traceback(runner, tmp_path, monkeypatch):
    def boom(*_args, **_kwargs):
        raise RuntimeError("injected bug")

    monkeypatch.setattr("enigma_pack.cli.build.build_pack", boom)
    r = runner.invoke(main, ["build", str(BROKEN / "EP201_missing_include" / "pack"), "-o", str(tmp_path / "o")])
    assert r.exit_code == 3, r.output
    assert "internal error" in r.stderr and "RuntimeError: injected bug" in r.stderr
    assert "Traceback" in r.stderr
    assert not (tmp_path / "o").exists()
