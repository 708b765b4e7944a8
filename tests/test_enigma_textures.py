"""EnigmaDefault's noise image: the committed PNG is what its generator makes, every channel tiles,
the sidecar reaches the manifest, and the stages that sample it have it bound."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load

REPO = Path(__file__).resolve().parent.parent
PACK = REPO / "packs" / "EnigmaDefault"
PNG = PACK / "shaders" / "textures" / "cloud-water.png"


def _generator():
    spec = importlib.util.spec_from_file_location("make_cloud_water", PACK / "tools" / "make_cloud_water.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def pixels():
    return np.asarray(Image.open(PNG).convert("RGBA")).astype(np.int64)


def test_committed_image_is_what_the_generator_makes(pixels):
    # Regenerate with `python packs/EnigmaDefault/tools/make_cloud_water.py` after changing it.
    assert np.array_equal(_generator().make(), pixels)


@pytest.mark.parametrize("channel", [0, 1, 2], ids=["caustics", "detail", "cover"])
def test_every_channel_tiles_without_a_seam(pixels, channel):
    c = pixels[..., channel]
    # Mean step between neighbouring columns (rows) inside the image, per column (row) pair.
    steps_x = np.abs(np.diff(c, axis=1)).mean(axis=0)
    steps_y = np.abs(np.diff(c, axis=0)).mean(axis=1)
    # Across the wrap the step is like one inside: within the inner range, near its neighbours'.
    seam_x, seam_y = np.abs(c[:, 0] - c[:, -1]).mean(), np.abs(c[0, :] - c[-1, :]).mean()
    assert seam_x <= steps_x.max() and seam_x < 1.5 * max(steps_x[0], steps_x[-1]) + 1
    assert seam_y <= steps_y.max() and seam_y < 1.5 * max(steps_y[0], steps_y[-1]) + 1
    # A deliberately seamed copy fails the same check (the test can see a seam).
    shifted = np.roll(c, 37, axis=1)
    shifted[:, :37] = 255 - shifted[:, :37]
    assert np.abs(shifted[:, 37] - shifted[:, 36]).mean() > 1.5 * max(steps_x[0], steps_x[-1]) + 1


def test_channels_have_the_ranges_the_shaders_assume(pixels):
    r, g, b, a = (pixels[..., i] / 255.0 for i in range(4))
    assert np.all(a == 1.0)
    # Cover and detail span the full range, so the weather's thresholds mean a share of the sky:
    # the share of cover above a threshold t is close to 1 - t.
    for field in (g, b):
        assert field.min() == 0.0 and field.max() == 1.0
    for t in (0.3, 0.5, 0.7):
        assert abs((b > t).mean() - (1 - t)) < 0.2
    # Caustics are thin bright ridges between dark cells.
    assert 0.05 < (r > 0.5).mean() < 0.35 and (r < 0.1).mean() > 0.4


def test_sidecar_and_bindings_reach_the_manifest(tmp_path):
    result = build_pack(PACK, tmp_path / "out")
    assert result.ok, [d.concise() for d in result.errors]
    manifest = load(tmp_path / "out")
    entries = [t for t in manifest["textures"] if t["name"] == "cloudtex"]
    assert {t["stage"] for t in entries} == {"gbuffers", "deferred", "composite"}
    for t in entries:
        assert (t["filter"], t["wrap"], t["mipmaps"], t["format"]) == ("linear", "repeat", False, "RGBA8")
        assert (t["width"], t["height"]) == (256, 256)
        assert (tmp_path / "out" / t["path"]).read_bytes() == PNG.read_bytes()
    passes = {p["id"]: p for p in manifest["passes"]}
    for pid in ("shadow_water", "deferred1", "composite1"):
        assert "cloudtex" in passes[pid].get("textures", []), pid
