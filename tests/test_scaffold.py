"""`enigma-pack new`: the scaffold lints clean through the driver, builds, and renders a sensible frame."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from enigma_pack.cli import main

REPO = Path(__file__).resolve().parent.parent


def test_new_refuses_bad_names_and_non_empty_folders(runner, tmp_path):
    assert runner.invoke(main, ["new", "bad/name", "-o", str(tmp_path / "x")]).exit_code == 2
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "f").write_text("x")
    r = runner.invoke(main, ["new", "Pack", "-o", str(tmp_path / "full")])
    assert r.exit_code == 2 and "not empty" in r.output


@pytest.mark.gl
def test_new_pack_lints_clean_and_renders(runner, tmp_path, monkeypatch):
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    dest = tmp_path / "MyPack"
    r = runner.invoke(main, ["new", "MyPack", "-o", str(dest)])
    assert r.exit_code == 0, r.output
    r = runner.invoke(main, ["lint", str(dest), "--format", "concise"])
    assert r.exit_code == 0 and "0 errors, 0 warnings" in r.stderr, r.stderr
    r = runner.invoke(main, ["lint", str(dest), "--all-profiles", "--format", "concise"])
    assert r.exit_code == 0, r.stderr
    out = tmp_path / "f.png"
    r = runner.invoke(main, ["render", str(dest), "--size", "64x36", "-o", str(out)])
    assert r.exit_code == 0, r.output
    im = Image.open(out).convert("RGB")
    # The deferred pass keeps sky pixels (depthtex0 == 1 there): the top centre stays sky blue, not
    # darkened by the lighting (a depth texture sampled with comparison on would read 0 here).
    r_, g, b = im.getpixel((32, 2))
    assert b > 140 and b > r_, (r_, g, b)


@pytest.mark.gl
def test_new_pack_is_gated_by_check_from_the_start(runner, tmp_path, monkeypatch):
    import yaml

    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    dest = tmp_path / "Gated"
    assert runner.invoke(main, ["new", "Gated", "-o", str(dest)]).exit_code == 0
    config = yaml.safe_load((dest / "enigma-check.yaml").read_text())
    assert config["profiles"] == ["LOW", "HIGH"] and "default" in config["scenes"]
    workflow = yaml.safe_load((dest / ".github" / "workflows" / "shaders.yml").read_text())
    steps = workflow["jobs"]["check"]["steps"]
    # The workflow uses this repository's Action, which installs Mesa, lints to SARIF and checks.
    from enigma_pack.scaffold import ACTION_REF

    (gate,) = [s for s in steps if s.get("uses") == ACTION_REF]
    assert gate["with"]["pack"] == "."
    assert workflow["permissions"]["security-events"] == "write"
    action = yaml.safe_load((REPO / "action.yml").read_text())
    run = "\n".join(s.get("run", "") for s in action["runs"]["steps"])
    assert "libgl1-mesa-dri" in run and "enigma-pack" in run and "check" in run
    assert set(gate["with"]) <= set(action["inputs"])
    monkeypatch.chdir(dest)
    # Small renders keep the test quick; the config's scenes and profiles still apply.
    r = runner.invoke(main, ["check", ".", "--size", "48x27", "--update-goldens", "--format", "concise"])
    assert r.exit_code == 0, r.output
    assert len(list((dest / "goldens").rglob("*.png"))) == len(config["scenes"]) * len(config["profiles"])
    r = runner.invoke(main, ["check", ".", "--size", "48x27", "--format", "concise"])
    assert r.exit_code == 0 and r.output.count("PASS") == 4, r.output


def test_pre_commit_hooks_lint_a_new_pack(runner, tmp_path, monkeypatch):
    import shlex

    import yaml

    hooks = {h["id"]: h for h in yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())}
    assert set(hooks) == {"enigma-pack-lint", "enigma-pack-lint-driver"}
    for h in hooks.values():
        assert h["language"] == "python" and h["pass_filenames"] is False and h["entry"].startswith("enigma-pack lint")
    dest = tmp_path / "Hooked"
    assert runner.invoke(main, ["new", "Hooked", "-o", str(dest)]).exit_code == 0
    monkeypatch.chdir(dest)
    fast = hooks["enigma-pack-lint"]
    argv = shlex.split(fast["entry"])[1:] + fast["args"]
    assert "--no-driver" in argv
    r = runner.invoke(main, argv)
    assert r.exit_code == 0, r.output
    program = sorted((dest / "shaders").rglob("*.fsh"))[0]
    program.write_text(program.read_text() + '#include "/lib/no_such_file.glsl"\n', encoding="utf-8")
    blocked = runner.invoke(main, argv)
    assert blocked.exit_code == 1 and "EP201" in blocked.output  # the hook blocks the commit


@pytest.mark.gl
def test_new_iris_pack_lints_clean_renders_and_passes_check(runner, tmp_path, monkeypatch):
    import json

    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    dest = tmp_path / "IrisPack"
    r = runner.invoke(main, ["new", "IrisPack", "--layout", "iris", "-o", str(dest)])
    assert r.exit_code == 0, r.output
    shaders = dest / "shaders"
    # The Iris layout: programs at shaders/, no bundle.json, a program set per dimension.
    assert not (shaders / "bundle.json").exists() and not (shaders / "include").exists()
    for folder in (shaders, shaders / "world-1", shaders / "world1"):
        for program in ("gbuffers_terrain", "deferred", "composite", "final"):
            assert (folder / f"{program}.vsh").is_file() and (folder / f"{program}.fsh").is_file()
    # No engine includes: it runs in Iris as it is.
    assert not any('"/include/core.glsl"' in p.read_text() for p in shaders.rglob("*sh*"))
    r = runner.invoke(main, ["lint", str(dest), "--all-profiles", "--format", "concise"])
    assert r.exit_code == 0 and "0 errors, 0 warnings" in r.stderr, r.stderr
    out = tmp_path / "f.png"
    r = runner.invoke(main, ["render", str(dest), "--size", "64x36", "-o", str(out)])
    assert r.exit_code == 0, r.output
    r_, g, b = Image.open(out).convert("RGB").getpixel((32, 2))
    assert b > 140 and b > r_, (r_, g, b)  # sky kept by the deferred pass
    # The Nether build takes world-1's programs, with their dimension define.
    r = runner.invoke(main, ["build", str(dest), "-o", str(tmp_path / "nether"), "--dimension", "nether"])
    assert r.exit_code == 0, r.output
    manifest = json.loads((tmp_path / "nether" / "manifest.json").read_text())
    layers = {p["id"]: p["resolution"]["layer"] for p in manifest["passes"] if p.get("resolution")}
    assert layers["composite"] == layers["deferred"] == layers["gbuffers_terrain_solid"] == "world-1"
    assert "#define DIMENSION_NETHER" in (tmp_path / "nether" / "programs" / "composite.fsh").read_text()
    monkeypatch.chdir(dest)
    assert runner.invoke(main, ["check", ".", "--size", "48x27", "--update-goldens", "--format", "concise"]).exit_code == 0
    r = runner.invoke(main, ["check", ".", "--size", "48x27", "--format", "concise"])
    assert r.exit_code == 0 and "check passed: 4 cases" in r.output, r.output
