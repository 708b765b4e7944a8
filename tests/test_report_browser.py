"""The check report as a person sees it: index.html opened in headless Chromium, its screenshot
read back — the render, golden and FLIP images shown (not broken), the diff heat map present."""

from __future__ import annotations

import numpy as np
import pytest

from browser import screenshot
from test_check import _FSH, check, tiny_files  # noqa: F401 - check is the fixture


@pytest.mark.gl
def test_the_check_report_shows_its_images_in_a_browser(check, make_pack, tmp_path, gl):
    pack = make_pack(tiny_files("0.8"))
    assert check(pack, "--update-goldens", "--no-lint").exit_code == 0
    (pack / "shaders" / "composite.fsh").write_text(_FSH % "0.2")  # the box goes dark: a FAIL
    assert check(pack, "--no-lint").exit_code == 1
    shot = screenshot((tmp_path / "report" / "index.html").as_uri(), tmp_path / "shot.png")
    # The scene's grey-blue background (0.25, 0.3, 0.35 → sRGB-ish 64, 77, 89) fills the golden and
    # render thumbnails: a broken image would show none of it.
    scene = (np.abs(shot.astype(int) - (64, 77, 89)).max(axis=2) <= 3)
    assert scene.sum() > 2 * 150 * 80, scene.sum()  # two thumbnails of 192x108, mostly background
    # The diff heat map: black where equal, the changed box saturated to white.
    black = (shot.max(axis=2) <= 2).sum()
    white = (shot.min(axis=2) == 255).sum()
    assert black > 120 * 60 and white > 1000, (black, white)
    # The FLIP map beside it: dark purple around a bright yellow-orange box.
    flip = (shot[..., 0] > 200) & (shot[..., 1] > 120) & (shot[..., 2] < 170)
    assert flip.sum() > 300, flip.sum()
    # The failing status cell's red background.
    fail_red = (np.abs(shot.astype(int) - (253, 226, 226)).max(axis=2) <= 6)
    assert fail_red.sum() > 500
