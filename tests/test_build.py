"""End-to-end build: golden manifests, broken packs with exact diagnostics, CLI exit codes, atomicity."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

from enigma_pack.build import build_pack
from enigma_pack.cli import main
from enigma_pack.resolve.resolver import Selection
from helpers import assert_golden_dir

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
FIXTURE_PACKS = sorted(p.name for p in (TESTS / "packs").iterdir() if p.is_dir())
SHIPPED_PACKS = sorted(p.name for p in (REPO / "packs").iterdir() if (p / "shaders").is_dir())
BROKEN = sorted(p.name for p in (TESTS / "broken").iterdir() if (p / "expect.yaml").is_file())


def _build(pack: Path, out: Path, **sel):
    result = build_pack(pack, out, Selection(**sel))
    assert result.ok, "\n".join(d.concise() for d in result.errors)
    return result


@pytest.mark.parametrize("name", FIXTURE_PACKS)
def test_fixture_pack_golden(name, tmp_path, update_goldens):
    _build(TESTS / "packs" / name, tmp_path / "out")
    assert_golden_dir(tmp_path / "out", f"fixtures/{name}", update_goldens)


def test_sub_bundle_golden(tmp_path, update_goldens):
    _build(TESTS / "packs" / "sub_bundle", tmp_path / "out", sub_bundle="low")
    assert_golden_dir(tmp_path / "out", "fixtures/sub_bundle@low", update_goldens)


@pytest.mark.parametrize("name", SHIPPED_PACKS)
def test_shipped_pack_golden(name, tmp_path, update_goldens):
    _build(REPO / "packs" / name, tmp_path / "out")
    assert_golden_dir(tmp_path / "out", f"packs/{name}", update_goldens, engine_programs=True)


def _manifest(out: Path) -> dict:
    return json.loads((out / "manifest.json").read_text())


def _pass(m: dict, pid: str) -> dict:
    for p in m["passes"]:
        if p["id"] == pid:
            return p
    raise KeyError(pid)


def test_include_every_occurrence_vs_once(tmp_path):
    every = _manifest(_build(TESTS / "packs" / "iris_every", tmp_path / "a").out)
    once = _manifest(_build(TESTS / "packs" / "enigma_once", tmp_path / "b").out)
    assert every["pack"]["include_mode"] == "every"
    assert once["pack"]["include_mode"] == "once"
    every_text = (tmp_path / "a" / "programs" / "composite.fsh").read_text()
    once_text = (tmp_path / "b" / "programs" / "composite.fsh").read_text()
    assert every_text.count("#define COMMON_SCALE 2.0") == 2
    assert once_text.count("float half_()") == 1


def test_include_mode_overridable_in_bundle_json(tmp_path, make_pack):
    pack = make_pack(
        {
            "shaders/bundle.json": '{"include_mode": "every"}',
            "shaders/program/composite.fsh": '#version 330 core\n#include "/lib/x.glsl"\n#include "/lib/x.glsl"\nvoid main() {}\n',
            "shaders/lib/x.glsl": "// x\n",
        }
    )
    _build(pack, tmp_path / "out")
    assert (tmp_path / "out" / "programs" / "composite.fsh").read_text().count("// x") == 2


def test_sub_bundle_overrides_program(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "sub_bundle", tmp_path / "out", sub_bundle="low").out)
    assert _pass(m, "composite")["resolution"]["layer"] == "bundle/low"
    # composite1 is not in the sub-bundle: it comes from program/.
    assert _pass(m, "composite1")["resolution"]["layer"] == "program"
    assert "vec4(0.0, 0.0, 1.0, 1.0)" in (tmp_path / "out" / "programs" / "composite.fsh").read_text()


def test_fallback_to_engine_records_tried(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "engine_fallback", tmp_path / "out").out)
    water = _pass(m, "gbuffers_water")
    assert water["resolution"]["layer"] == "engine"
    assert water["resolution"]["program"] == "gbuffers_water"
    assert water["resolution"]["tried"][:2] == ["root:gbuffers_water", "root:gbuffers_terrain"]
    assert water["resolution"]["tried"][-1] == "engine:gbuffers_water"
    assert _pass(m, "final")["resolution"]["layer"] == "engine"
    comp = m["programs"]["composite"]
    assert comp["stages"]["vertex"]["entry"] == "engine:shaders/include/fullscreen.vsh"


def test_per_rt_blend_lands_on_physical_slot(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "blend_per_rt", tmp_path / "out").out)
    water = _pass(m, "gbuffers_water")
    assert water["draw_buffers"] == [0, 4]
    slots = {a["slot"]: a for a in water["attachments"]}
    assert slots[0]["target"] == "colortex0" and slots[0]["blend"] != "off"
    assert slots[1]["target"] == "colortex4" and slots[1]["blend"] == "off"


def test_flips_across_three_composites(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "flips", tmp_path / "out").out)
    c0, c1, c2, final = (_pass(m, n) for n in ("composite", "composite1", "composite2", "final"))
    assert c0["reads"]["colortex0"] == "main" and c0["attachments"][0]["side"] == "alt"
    assert c1["reads"]["colortex0"] == "alt" and c1["attachments"][0]["side"] == "main"
    assert c1["attachments"][1] == {**c1["attachments"][1], "target": "colortex1", "side": "alt"}
    assert c2["reads"] == {"colortex0": "main", "colortex1": "alt"}
    assert c2["attachments"][0]["side"] == "alt"
    assert final["reads"]["colortex0"] == "alt"


def test_depthtex1_snapshot_before_translucents(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "depth_snapshot", tmp_path / "out").out)
    ids = [p["id"] for p in m["passes"]]
    snap = ids.index("depthtex1_snapshot")
    assert ids.index("gbuffers_terrain_cutout") < snap < ids.index("deferred") < ids.index("gbuffers_water")
    assert "depthtex1" in m["targets"] and "depthtex2" not in m["targets"]
    assert "depthtex2_snapshot" not in ids


def test_unused_targets_absent(tmp_path):
    m = _manifest(_build(TESTS / "packs" / "unused_targets", tmp_path / "out").out)
    assert "colortex0" in m["targets"]
    assert "colortex5" not in m["targets"] and "colortex7" not in m["targets"]
    assert not any(t.startswith("shadow") for t in m["targets"])
    assert not any(p["group"] == "shadow" for p in m["passes"])


def test_changed_header_invalidates_exactly_dependants(make_pack):
    from enigma_pack.build import resolve

    pack = make_pack(
        {
            "shaders/composite.fsh": '#version 330 core\n#include "/lib/shared.glsl"\nvoid main() {}\n',
            "shaders/composite1.fsh": '#version 330 core\n#include "/lib/deep.glsl"\nvoid main() {}\n',
            "shaders/composite2.fsh": "#version 330 core\nvoid main() {}\n",
            "shaders/lib/deep.glsl": '#include "shared.glsl"\n',
            "shaders/lib/shared.glsl": "// shared\n",
            "shaders/lib/other.glsl": "// used by nobody\n",
        }
    )
    resolved, diags = resolve(pack)
    assert not diags.has_errors
    assert resolved.invalidated({"shaders/lib/shared.glsl"}) == {"composite", "composite1"}
    assert resolved.invalidated({"shaders/lib/deep.glsl"}) == {"composite1"}
    assert resolved.invalidated({"shaders/lib/other.glsl"}) == set()
    assert resolved.invalidated({"shaders/shaders.properties"}) == set(resolved.programs)


def test_manifest_is_deterministic_and_relative(tmp_path):
    a = _build(TESTS / "packs" / "flips", tmp_path / "a")
    b = _build(TESTS / "packs" / "flips", tmp_path / "b")
    ta = (tmp_path / "a" / "manifest.json").read_text()
    assert ta == (tmp_path / "b" / "manifest.json").read_text()
    assert ta.startswith('{\n  "schema_version"')
    assert str(tmp_path) not in ta and str(REPO) not in ta
    assert a.manifest.data == json.loads(ta)


def test_manifest_validates_against_shipped_schema(tmp_path):
    from enigma_pack.manifest.schema import validate

    for name in FIXTURE_PACKS:
        out = tmp_path / name
        _build(TESTS / "packs" / name, out)
        assert validate(_manifest(out)) == [], name


def test_source_map_maps_every_body_line(tmp_path):
    from enigma_pack.core.sourcemap import map_line

    out = tmp_path / "out"
    _build(TESTS / "packs" / "enigma_once", out)
    m = _manifest(out)
    stage = m["programs"]["composite"]["stages"]["fragment"]
    text = (out / stage["path"]).read_text().splitlines()
    pack = TESTS / "packs" / "enigma_once"
    for i, line in enumerate(text, start=1):
        if line.startswith("#line") or line.startswith("#version"):
            continue
        where = map_line(stage["source_map"], i)
        assert where is not None
        path, src_line = where
        if path.startswith("<"):
            continue
        original = (pack / path).read_text().splitlines()[src_line - 1]
        assert original == line, (i, path, src_line)


def test_line_directive_conventions(make_pack, tmp_path):
    body = '#include "/lib/x.glsl"\nvoid main() {}\n'
    for version, convention in (("120", "same"), ("330 core", "next")):
        pack = make_pack({"shaders/composite.fsh": f"#version {version}\n" + body, "shaders/lib/x.glsl": "// one\n// two\n"}, name=f"p{version[:3]}")
        out = tmp_path / f"o{version[:3]}"
        _build(pack, out)
        m = _manifest(out)
        st = m["programs"]["composite"]["stages"]["fragment"]
        assert st["line_convention"] == convention
        lines = (out / st["path"]).read_text().splitlines()
        idx = lines.index("// one")
        directive = lines[idx - 1]
        fid = st["source_map"]["files"].index("shaders/lib/x.glsl")
        assert directive == (f"#line 0 {fid}" if convention == "same" else f"#line 1 {fid}")


@pytest.mark.parametrize("name", BROKEN)
def test_broken_pack_diagnostic(name, tmp_path, runner):
    expect = yaml.safe_load((TESTS / "broken" / name / "expect.yaml").read_text())
    pack = TESTS / "broken" / name / "pack"
    result = build_pack(pack, tmp_path / "out")
    hits = [d for d in result.diagnostics if d.code == expect["code"]]
    assert hits, [d.concise() for d in result.diagnostics]
    assert (hits[0].span.path, hits[0].span.line) == (expect["path"], expect["line"])
    assert not (tmp_path / "out").exists()
    cli = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "out2"), "--format", "concise"])
    assert cli.exit_code == expect["exit"], cli.output
    assert "Traceback" not in cli.output
    assert f"{expect['path']}:{expect['line']}:" in cli.stderr and expect["code"] in cli.stderr


def test_symlink_escape_is_refused(make_pack, tmp_path, runner):
    secret = tmp_path / "secret.glsl"
    secret.write_text("SECRET_CONTENT\n")
    pack = make_pack({"shaders/composite.fsh": '#version 330 core\n#include "/lib/link.glsl"\nvoid main() {}\n'})
    (pack / "shaders" / "lib").mkdir()
    os.symlink(secret, pack / "shaders" / "lib" / "link.glsl")
    result = build_pack(pack, tmp_path / "out")
    codes = {(d.code, d.span.path, d.span.line) for d in result.diagnostics if d.span}
    assert ("EP203", "shaders/composite.fsh", 2) in codes
    assert ("EP103", "shaders/lib/link.glsl", 1) in codes
    assert not result.ok
    assert not (tmp_path / "out").exists()
    cli = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "out"), "--format", "concise"])
    assert cli.exit_code == 1 and "Traceback" not in cli.output
    assert "SECRET_CONTENT" not in cli.output
    assert "shaders/composite.fsh:2:1: EP203" in cli.stderr


def test_failed_build_keeps_previous_output(make_pack, tmp_path):
    pack = make_pack({"shaders/composite.fsh": "#version 330 core\nvoid main() {}\n"})
    out = tmp_path / "out"
    _build(pack, out)
    before = (out / "manifest.json").read_text()
    (pack / "shaders" / "composite.fsh").write_text('#version 330 core\n#include "/nope.glsl"\nvoid main() {}\n')
    result = build_pack(pack, out)
    assert not result.ok
    assert (out / "manifest.json").read_text() == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]


def test_zip_pack_builds_like_folder(tmp_path):
    src = TESTS / "packs" / "flips"
    archive = tmp_path / "flips.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in sorted(src.rglob("*")):
            if p.is_file():
                z.write(p, "flips/" + p.relative_to(src).as_posix())
    _build(src, tmp_path / "dir")
    _build(archive, tmp_path / "zip")
    a = _manifest(tmp_path / "dir")
    b = _manifest(tmp_path / "zip")
    a["pack"].pop("name"), b["pack"].pop("name")
    assert a == b


def test_zip_entry_escaping_root_is_reported(tmp_path):
    archive = tmp_path / "evil.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("shaders/composite.fsh", "#version 330 core\nvoid main() {}\n")
        z.writestr("../../evil.glsl", "x")
    result = build_pack(archive, tmp_path / "out")
    assert "EP103" in {d.code for d in result.diagnostics}


def test_cli_usage_error_exit_2(runner, tmp_path):
    r = runner.invoke(main, ["build", str(tmp_path / "missing"), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2
    r = runner.invoke(main, ["build", str(TESTS / "packs" / "flips"), "-o", str(tmp_path / "o"), "-D", "=x"])
    assert r.exit_code == 2


def test_cli_build_success_and_graph(runner, tmp_path):
    r = runner.invoke(main, ["build", str(TESTS / "packs" / "enigma_once"), "-o", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "manifest.json" in r.stdout
    r = runner.invoke(main, ["graph", str(TESTS / "packs" / "enigma_once"), "--dot"])
    assert r.exit_code == 0
    assert '"shaders/lib/a.glsl" -> "shaders/lib/common.glsl"' in r.stdout
    r = runner.invoke(main, ["graph", str(TESTS / "packs" / "enigma_once")])
    assert "shaders/lib/common.glsl" in r.stdout


def test_cli_profile_and_define(runner, tmp_path, make_pack):
    pack = make_pack(
        {
            "shaders/shaders.properties": "profile.LOW = !BLOOM\nprofile.HIGH = BLOOM\n",
            "shaders/composite.fsh": "#version 330 core\n#define BLOOM // bloom on\n#ifdef BLOOM\nfloat bloom = 1.0;\n#endif\nvoid main() {}\n",
        }
    )
    r = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "low"), "--profile", "LOW"])
    assert r.exit_code == 0, r.output
    assert "float bloom" not in (tmp_path / "low" / "programs" / "composite.fsh").read_text()
    r = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "d"), "--profile", "LOW", "-D", "BLOOM=true"])
    assert "float bloom" in (tmp_path / "d" / "programs" / "composite.fsh").read_text()
    r = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "x"), "--profile", "ULTRA"])
    # What the command line asked for does not exist: a usage error (exit 2), as click's are.
    assert r.exit_code == 2 and "EP231" in r.stderr
    r = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "x"), "-D", "BLOMM=true"])
    assert r.exit_code == 2 and "did you mean `BLOOM`?" in r.stderr
    r = runner.invoke(main, ["render", str(pack), "-o", str(tmp_path / "no" / "such" / "x.png")])
    assert r.exit_code == 2 and "does not exist" in r.output and not (tmp_path / "no").exists()
    r = runner.invoke(main, ["render", str(pack), "--size", "16x9", "--parents", "-o", str(tmp_path / "no" / "such" / "x.png")])
    assert r.exit_code == 0 and (tmp_path / "no" / "such" / "x.png").is_file()


def test_shaderbundle_yml_selection(tmp_path, make_pack):
    pack = make_pack(
        {
            "shaderbundle.yml": "sub_bundle: low\noptions:\n  FANCY: false\n",
            "shaders/bundle.json": "{}",
            "shaders/program/composite.fsh": "#version 330 core\n#define FANCY\n#ifdef FANCY\nint fancy;\n#endif\nvoid main() {}\n",
            "shaders/bundle/low/composite1.fsh": "#version 330 core\nvoid main() {}\n",
        }
    )
    m = _manifest(_build(pack, tmp_path / "out").out)
    assert m["selection"]["sub_bundle"] == "low"
    assert m["options"]["values"]["FANCY"] == "false"
    assert "int fancy" not in (tmp_path / "out" / "programs" / "composite.fsh").read_text()


def test_build_never_imports_moderngl(tmp_path):
    code = (
        "import sys; from enigma_pack.cli import main; "
        f"sys.argv=['enigma-pack','build',{str(TESTS / 'packs' / 'flips')!r},'-o',{str(tmp_path / 'o')!r}]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert e.code in (0, None), e.code\n"
        "assert 'moderngl' not in sys.modules, 'moderngl imported'\n"
        "assert 'enigma_runtime' not in sys.modules\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr


def test_no_color_follows_its_spec(monkeypatch):
    """https://no-color.org: set and non-empty turns colour off; empty does not."""
    from enigma_pack import console

    monkeypatch.setenv("NO_COLOR", "")
    assert console._color() and not console.stdout().no_color
    monkeypatch.setenv("NO_COLOR", "1")
    assert not console._color() and console.stdout().no_color
    monkeypatch.delenv("NO_COLOR")
    assert console._color()
