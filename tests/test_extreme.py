"""Stability at the extremes: the `extreme_*` scenes render finite at every EnigmaDefault profile,
the world 30,000,000 blocks out looks like the world at the origin, and the scene keys behind
them (`origin`, `frame_time`, `thunder`) reach the uniforms."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from enigma_pack.app.imagediff import Tolerance, compare
from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

REPO = Path(__file__).resolve().parent.parent
PROFILES = ["POTATO", "LOW", "MEDIUM", "HIGH", "ULTRA"]
EXTREMES = sorted(p.stem for p in (REPO / "runtime" / "scenes").glob("extreme_*.yaml"))


def test_the_extreme_scenes_are_there():
    assert len(EXTREMES) >= 8
    for name in ("extreme_origin", "extreme_far", "extreme_time", "extreme_sun_horizon", "extreme_new_moon_midnight",
                 "extreme_inside_block", "extreme_near_plane", "extreme_fov_narrow", "extreme_fov_wide",
                 "extreme_storm", "extreme_emissive"):
        assert name in EXTREMES


def test_scene_keys_of_the_extremes_reach_the_uniforms():
    from enigma_runtime.scene import load_scene
    from enigma_runtime.uniforms import FrameState, frame_uniforms

    far = load_scene("extreme_far")
    assert far.origin == (30000000.0, 0.0, 30000000.0)
    near = load_scene("extreme_origin")
    assert far.camera == near.camera  # the same local view
    state = FrameState()
    values = frame_uniforms(far, {}, (64, 36), state).values
    assert values["cameraPositionInt"] == (30000064, 75, 30000030)
    assert values["cameraPositionFract"] == pytest.approx((0.5, 0.0, 0.5))
    # The meshes' space does not move: chunkOffset-relevant camera stays local.
    assert tuple(frame_uniforms(far, {}, (64, 36), FrameState()).camera_position) == near.camera.position
    late = frame_uniforms(load_scene("extreme_time"), {}, (64, 36), FrameState()).values
    assert late["frameTimeCounter"] == pytest.approx(3599.9)
    assert late["worldTime"] == 6000 and late["worldDay"] == 100_000_000
    storm = frame_uniforms(load_scene("extreme_storm"), {}, (64, 36), FrameState()).values
    assert storm["thunderStrength"] == 1.0 and storm["rainStrength"] == 1.0
    assert frame_uniforms(load_scene("extreme_new_moon_midnight"), {}, (64, 36), FrameState()).values["moonPhase"] == 4


def test_scene_keys_are_checked():
    from enigma_runtime.scene import SceneError, parse_scene

    with pytest.raises(SceneError, match="frame_time"):
        parse_scene("frame_time: 4000\n")
    with pytest.raises(SceneError, match="thunder"):
        parse_scene("thunder: 2\n")
    with pytest.raises(SceneError, match="origin"):
        parse_scene("origin: [1, 2]\n")
    assert parse_scene("options: {B: true, A: 1.5e6}\n").options == (("A", "1.5e6"), ("B", "true"))
    with pytest.raises(SceneError, match="options"):
        parse_scene("options: [A]\n")
    with pytest.raises(SceneError, match="options"):
        parse_scene("options: {A: [1]}\n")


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    """(profile, scene options) -> the EnigmaDefault build folder."""
    from enigma_pack.app.render import scene_selection
    from enigma_runtime.scene import Scene, load_scene

    base = tmp_path_factory.mktemp("extreme")
    out = {}
    for prof in PROFILES:
        for options in sorted({load_scene(name).options for name in EXTREMES}):
            folder = base / f"{prof}-{len(out)}"
            selection = scene_selection(Selection(profile=prof), Scene(options=options))
            r = build_pack(REPO / "packs" / "EnigmaDefault", folder, selection)
            assert r.ok, [d.concise() for d in r.errors]
            out[(prof, options)] = folder
    return out


@pytest.mark.gl
@pytest.mark.parametrize("prof", PROFILES)
def test_every_extreme_scene_is_finite_at_every_profile(gl, builds, prof):
    from enigma_runtime.debug import FiniteChecker, render_frames
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    pipes = {}
    try:
        for name in EXTREMES:
            scene = load_scene(name)
            if scene.options not in pipes:
                root = builds[(prof, scene.options)]
                pipes[scene.options] = Pipeline.from_manifest(load(root), root, gl, (48, 27))
            checker = FiniteChecker()
            image = render_frames(pipes[scene.options], scene, 2, observers=[checker])
            assert checker.finding is None, f"{name} at {prof}: {checker.finding}"
            assert image[..., :3].max() > 0, f"{name} at {prof} is black"
    finally:
        for pipe in pipes.values():
            pipe.release()


@pytest.mark.gl
def test_the_emissive_extreme_goes_past_half_float_range(gl, builds):
    """Not vacuous: with the scene's options the deferred pass's HDR colour reaches the largest
    half float (the pack clamps there instead of storing inf), and the frame stays finite."""
    from enigma_runtime.debug import FiniteChecker, render_frames
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    scene = load_scene("extreme_emissive")
    assert dict(scene.options)["BLOCK_LIGHT_STRENGTH"] == "1000000.0"
    root = builds[("HIGH", scene.options)]
    pipe = Pipeline.from_manifest(load(root), root, gl, (48, 27))
    peak = []

    class Peak:
        def after_pass(self, pipeline, index, spec):
            if spec.get("id") == "deferred1":
                peak.append(float(np.abs(pipeline.read_target("colortex0", "alt")).max()))

        def after_frame(self, pipeline):
            pass

    try:
        checker = FiniteChecker()
        render_frames(pipe, scene, 1, observers=[checker, Peak()])
    finally:
        pipe.release()
    assert checker.finding is None
    assert peak and peak[0] >= 65504.0


@pytest.mark.gl
@pytest.mark.parametrize("prof", ["LOW", "HIGH"])
def test_the_world_30_million_blocks_out_looks_like_the_origin(gl, builds, prof, tmp_path):
    """The pack works in camera-relative (wrapped) positions: float32 world positions would turn
    clouds, caustics and waves into two-block steps out there (before: mean |ΔRGB| 2.0, 1.8 % of
    pixels over 24, max 63; now 0.03, none, 4)."""
    from enigma_runtime.capture import write_png
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    root = builds[(prof, ())]
    pipe = Pipeline.from_manifest(load(root), root, gl, (160, 90))
    try:
        images = {name: [pipe.render(load_scene(name)) for _ in range(2)][-1] for name in ("extreme_origin", "extreme_far")}
    finally:
        pipe.release()
    result = compare(images["extreme_origin"], images["extreme_far"], Tolerance(mean=2.0, pixel=24, share=0.005))
    if not result.ok:
        write_png(np.concatenate([images["extreme_origin"], images["extreme_far"]], axis=1), tmp_path / "far_vs_origin.png")
    assert result.ok, f"mean |ΔRGB| {result.mean:.2f}, {100 * result.share:.2f}% of pixels over 24, max {result.max}"
    assert images["extreme_origin"][..., :3].std() > 10  # a real view, not a blank frame
