"""`watch --serve`: the live preview page on loopback — its endpoints, and the page itself in
headless Chromium, refreshed by a rebuild (green with the new preview; red, preview kept, after a
failure)."""

from __future__ import annotations

import io
import urllib.error
import urllib.request

import numpy as np
import pytest
from PIL import Image

from browser import screenshot
from enigma_pack.app.live import LivePreview
from enigma_pack.cli import main


def _png(colour) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (64, 36), colour).save(buf, format="PNG")
    return buf.getvalue()


def _get(url: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, b""


@pytest.fixture
def live():
    lp = LivePreview("MyPack")
    url = lp.start(0)
    assert url.startswith("http://127.0.0.1:")
    yield lp
    lp.stop()


def test_the_page_its_preview_and_its_version(live):
    assert _get(live.url + "preview.png")[0] == 404  # nothing rendered yet
    status, page = _get(live.url)
    assert status == 200 and b"waiting for the first build" in page
    before = int(_get(live.url + "version")[1])
    live.update(True, "rebuilt in 0.10s", [], _png((255, 0, 255)))
    assert int(_get(live.url + "version")[1]) == before + 1
    status, png = _get(live.url + "preview.png")
    assert status == 200 and Image.open(io.BytesIO(png)).getpixel((0, 0)) == (255, 0, 255)
    live.update(False, "failed (1 error)", ["shaders/composite.fsh:4:9: EP431 `oops' undeclared"])
    page = _get(live.url)[1].decode()
    assert 'class="bar bad"' in page and "EP431" in page and "preview.png" in page  # the last preview kept
    assert _get(live.url + "nothing")[0] == 404


def test_the_page_in_a_browser_shows_the_preview_and_the_verdict(live, tmp_path):
    live.update(True, "rebuilt in 0.10s — shaders/composite.fsh: 1 programs invalidated", [], _png((255, 0, 255)))
    shot = screenshot(live.url, tmp_path / "ok.png", size=(900, 600), wait_ms=500)
    magenta = (shot[..., 0] > 240) & (shot[..., 1] < 20) & (shot[..., 2] > 240)
    green = (np.abs(shot.astype(int) - (0x1F, 0x6F, 0x3B)).max(axis=2) <= 3)
    assert magenta.sum() > 480 * 200 and green.sum() > 5000, (magenta.sum(), green.sum())
    live.update(False, "failed (1 error)", ["shaders/composite.fsh:4:9: EP431 `oops' undeclared"])
    shot = screenshot(live.url, tmp_path / "bad.png", size=(900, 600), wait_ms=500)
    red = (np.abs(shot.astype(int) - (0x9B, 0x1C, 0x1C)).max(axis=2) <= 3)
    magenta = (shot[..., 0] > 240) & (shot[..., 1] < 20) & (shot[..., 2] > 240)
    assert red.sum() > 5000 and magenta.sum() > 480 * 200  # the failure shown, the last preview kept


@pytest.mark.gl
def test_watch_serve_prints_where_it_serves(runner, make_pack, tmp_path):
    vsh = ("#version 330 core\nin vec3 vaPosition;\nin vec2 vaUV0;\nout vec2 texcoord;\n"
           "void main() { gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0); texcoord = vaUV0; }\n")
    fsh = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0, 0.0, 1.0, 1.0); }\n"
    pack = make_pack({"shaders/composite.vsh": vsh, "shaders/composite.fsh": fsh})
    r = runner.invoke(main, ["watch", str(pack), "--serve", "--port", "0", "--once", "--size", "32x18"])
    assert r.exit_code == 0, r.output
    assert "serving the preview at http://127.0.0.1:" in r.output and "rebuilt" in r.output
