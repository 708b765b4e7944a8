"""`enigma-pack new`: the scaffold lints clean through the driver, builds, and renders a sensible frame."""

from __future__ import annotations

import pytest
from PIL import Image

from enigma_pack.cli import main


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
