"""The seed's showcase shots (runtime/scenes/showcase_*.yaml) render with EnigmaDefault at every
profile without a non-finite value in any float target after any pass, and show content."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.manifest.build import load
from enigma_pack.resolve.resolver import Selection

REPO = Path(__file__).resolve().parent.parent
SCENES = sorted(p.stem for p in (REPO / "runtime" / "scenes").glob("showcase_*.yaml"))
PROFILES = ["POTATO", "LOW", "MEDIUM", "HIGH", "ULTRA"]

pytestmark = pytest.mark.gl


def test_the_seed_shots_are_all_there():
    assert len(SCENES) == 11
    for name in ("sunrise_mountain", "night_moonlight", "noon_water", "low_angle_water", "underwater_shafts",
                 "rain_sunset_rainbow", "terrain_closeup_ssao", "glow_night_bloom", "sunset_atmosphere",
                 "clouds_above", "golden_hour_glare"):
        assert f"showcase_{name}" in SCENES


@pytest.fixture(scope="module")
def pipelines(gl, tmp_path_factory):
    from enigma_runtime.pipeline import Pipeline

    base = tmp_path_factory.mktemp("showcase")
    out = {}
    for prof in PROFILES:
        r = build_pack(REPO / "packs" / "EnigmaDefault", base / prof, Selection(profile=prof))
        assert r.ok, [d.concise() for d in r.errors]
        out[prof] = Pipeline.from_manifest(load(base / prof), base / prof, gl, (64, 36))
    yield out
    for p in out.values():
        p.release()


@pytest.mark.parametrize("scene_name", SCENES)
def test_showcase_scene_is_finite_at_every_profile(pipelines, scene_name):
    from enigma_runtime.debug import FiniteChecker, render_frames
    from enigma_runtime.scene import load_scene

    scene = load_scene(scene_name)
    for prof, pipe in pipelines.items():
        checker = FiniteChecker()
        image = render_frames(pipe, scene, 1, observers=[checker])
        assert checker.finding is None, (prof, checker.finding)
        assert checker.checked, "no float target was checked"
        assert image.shape == (36, 64, 4)
        assert np.ptp(image[..., :3].astype(int)) > 8, (prof, "flat image")


# -- golden images -------------------------------------------------------------------------------
#
# Metric: per-pixel absolute difference of RGB in 0..255. A golden matches when the mean over all
# pixels is ≤ MEAN_TOL and at most P99_SHARE of the pixels differ by more than PIXEL_TOL (edges of
# shadows and SSAO flip under tiny rounding changes). Goldens are compared only on the renderer
# recorded in their sidecar (`<scene>.json`); on any other driver the test only checks that the frame
# has content. `pytest --update-goldens` rewrites them; a mismatch writes tests/.diffs/<scene>.png
# (golden | render | amplified difference).

GOLDEN_DIR = REPO / "tests" / "golden" / "images"
DIFFS = REPO / "tests" / ".diffs"
MEAN_TOL = 1.5
PIXEL_TOL = 24
P99_SHARE = 0.01


@pytest.mark.parametrize("scene_name", SCENES)
def test_showcase_golden_image(pipelines, scene_name, gl, update_goldens):
    import json

    from PIL import Image

    from enigma_runtime.scene import load_scene

    image = pipelines["HIGH"].render(load_scene(scene_name))[..., :3]
    renderer = gl.info.get("GL_RENDERER", "?")
    png, meta = GOLDEN_DIR / f"{scene_name}.png", GOLDEN_DIR / f"{scene_name}.json"
    if update_goldens:
        GOLDEN_DIR.mkdir(parents=True, exist_ok=True)
        Image.fromarray(image).save(png)
        meta.write_text(json.dumps({"renderer": renderer, "size": [64, 36], "profile": "HIGH",
                                    "metric": "mean |ΔRGB| and share of pixels with |ΔRGB| > 24",
                                    "tolerance": {"mean": MEAN_TOL, "pixel": PIXEL_TOL, "share": P99_SHARE}}, indent=2) + "\n")
        return
    assert png.is_file(), f"no golden for {scene_name}: run pytest --update-goldens"
    info = json.loads(meta.read_text())
    if info["renderer"] != renderer:
        assert np.ptp(image.astype(int)) > 8
        pytest.skip(f"golden recorded on {info['renderer']}, this is {renderer}: content checked only")
    golden = np.asarray(Image.open(png).convert("RGB"))
    diff = np.abs(golden.astype(int) - image.astype(int)).max(axis=2)
    mean, share = float(diff.mean()), float((diff > PIXEL_TOL).mean())
    if mean > MEAN_TOL or share > P99_SHARE:
        DIFFS.mkdir(parents=True, exist_ok=True)
        amp = np.clip(diff * 8, 0, 255).astype(np.uint8)
        strip = np.concatenate([golden, image, np.stack([amp] * 3, axis=2)], axis=1)
        Image.fromarray(strip.astype(np.uint8)).save(DIFFS / f"{scene_name}.png")
        raise AssertionError(f"{scene_name}: mean |Δ| {mean:.2f} (≤ {MEAN_TOL}), share > {PIXEL_TOL}: {share:.3%} "
                             f"(≤ {P99_SHARE:.0%}); diff image in tests/.diffs/{scene_name}.png")


def _render(gl, tmp_path, name: str, scene_name: str, defines: dict, size=(96, 54)):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    out = tmp_path / name
    r = build_pack(REPO / "packs" / "EnigmaDefault", out, Selection(profile="HIGH", defines=defines))
    assert r.ok, [d.concise() for d in r.errors]
    pipe = Pipeline.from_manifest(load(out), out, gl, size)
    try:
        return pipe.render(load_scene(scene_name))[..., :3].astype(np.float64)
    finally:
        pipe.release()


def test_ablation_volumetric_light_brightens_only_towards_the_sun(gl, tmp_path):
    """Turning the light shafts off changes the sunrise shot only around the sun's direction."""
    w, h = 96, 54
    on = _render(gl, tmp_path, "on", "showcase_sunrise_mountain", {})
    off = _render(gl, tmp_path, "off", "showcase_sunrise_mountain", {"VOLUMETRIC_LIGHT": "false"})
    diff = (on - off).mean(axis=2)
    assert diff.max() > 4, "the light shafts change nothing"
    assert (diff < -2).mean() < 0.01, "the light shafts darken the image"
    # The sun disc is the brightest pixel of the upper half of the frame (the shot looks into it).
    upper = on[: h // 2].mean(axis=2)
    _sy, sx = np.unravel_index(upper.argmax(), upper.shape)
    cols = diff.mean(axis=0)
    near = cols[max(0, sx - w // 5): sx + w // 5].mean()
    opposite = 0 if sx > w / 2 else w - w // 6
    away = cols[opposite: opposite + w // 6].mean()
    # The shafts follow their forward lobe: columns around the sun brighten far more than the
    # opposite side of the frame (measured here: ~14 vs ~3 of 255).
    assert near > 2.5 * max(away, 0.05), (near, away, sx)
