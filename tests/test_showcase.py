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
