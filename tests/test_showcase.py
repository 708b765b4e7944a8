"""The seed's showcase shots (runtime/scenes/showcase_*.yaml) render with EnigmaDefault at every
profile without a non-finite value in any float target after any pass, and show content."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from enigma_pack.app.imagediff import Tolerance, compare, heat_map
from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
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
def builds(tmp_path_factory):
    """Profile -> the EnigmaDefault build folder of that profile."""
    base = tmp_path_factory.mktemp("showcase")
    out = {}
    for prof in PROFILES:
        r = build_pack(REPO / "packs" / "EnigmaDefault", base / prof, Selection(profile=prof))
        assert r.ok, [d.concise() for d in r.errors]
        out[prof] = base / prof
    return out


@pytest.fixture(scope="module")
def pipelines(gl, builds):
    from enigma_runtime.pipeline import Pipeline

    out = {prof: Pipeline.from_manifest(load(root), root, gl, (64, 36)) for prof, root in builds.items()}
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
# Metric: per-pixel absolute difference of RGB in 0..255 (the largest of the three channels). A
# golden matches when the mean over all pixels is ≤ MEAN_TOL and at most P99_SHARE of the pixels
# differ by more than PIXEL_TOL (edges of shadows and SSAO flip under tiny rounding changes).
#
# Goldens are compared on every llvmpipe, whatever its Mesa/LLVM version (the sidecar
# `<scene>.json` records the renderer they were made on; a failure names both). The tolerance was
# not widened for that: switching llvmpipe to its other texture-sampling code path
# (GALLIVM_PERF=no_aos_sampling, the kind of change between Mesa releases) moves the worst scene
# to a mean of 0.96 and a share of 0.04 %. On a GPU driver the frames legitimately differ (other
# filtering, other transcendental functions), so there the test checks content only and skips.
#
# A frame depends on the frames before it (frame counter, smoothed wetness and eye adaptation,
# previous matrices), so goldens are rendered after a fixed history, whatever tests ran before:
# a fresh HIGH pipeline renders every showcase scene once, then each scene in order; the second
# pass is what the goldens record. `pytest --update-goldens` rewrites them; a mismatch writes
# tests/.diffs/<scene>.png (golden | render | amplified difference).

GOLDEN_DIR = REPO / "tests" / "golden" / "images"
DIFFS = REPO / "tests" / ".diffs"
MEAN_TOL = 1.5
PIXEL_TOL = 24
P99_SHARE = 0.01
TOLERANCE = Tolerance(MEAN_TOL, PIXEL_TOL, P99_SHARE)


@pytest.fixture(scope="module")
def golden_frames(gl, builds):
    """Scene name -> the ``(36, 64, 3)`` uint8 HIGH frame its golden records (see above)."""
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    scenes = {name: load_scene(name) for name in SCENES}
    pipe = Pipeline.from_manifest(load(builds["HIGH"]), builds["HIGH"], gl, (64, 36))
    try:
        for scene in scenes.values():
            pipe.render(scene)
        return {name: pipe.render(scene)[..., :3] for name, scene in scenes.items()}
    finally:
        pipe.release()


def is_llvmpipe(renderer: str) -> bool:
    return "llvmpipe" in renderer.lower()


def compare_golden(golden: np.ndarray, image: np.ndarray) -> tuple[float, float, np.ndarray]:
    """``(mean |ΔRGB|, share of pixels with |ΔRGB| > PIXEL_TOL, per-pixel |ΔRGB|)`` by the one metric."""
    c = compare(golden, image, TOLERANCE)
    return c.mean, c.share, c.diff


def test_golden_metric_flags_a_real_change_and_passes_rounding():
    rng = np.random.default_rng(0)
    golden = rng.integers(0, 256, (36, 64, 3), dtype=np.uint8)
    rounding = np.clip(golden.astype(int) + rng.integers(-1, 2, golden.shape), 0, 255).astype(np.uint8)
    mean, share, _ = compare_golden(golden, rounding)
    assert mean <= 1.0 and share == 0.0
    patch = golden.copy()
    patch[:6, :12] = 255 - patch[:6, :12]  # 3 % of the frame visibly changed
    mean, share, _ = compare_golden(golden, patch)
    assert share > P99_SHARE
    assert is_llvmpipe("llvmpipe (LLVM 17.0.6, 128 bits)") and is_llvmpipe("llvmpipe (LLVM 15.0.6, 256 bits)")
    assert not is_llvmpipe("NVIDIA H100 80GB HBM3/PCIe/SSE2")


@pytest.mark.parametrize("scene_name", SCENES)
def test_showcase_golden_image(golden_frames, scene_name, gl, update_goldens):
    import json

    from PIL import Image

    image = golden_frames[scene_name]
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
    if not is_llvmpipe(renderer):
        assert np.ptp(image.astype(int)) > 8, f"{scene_name}: flat frame on {renderer}"
        pytest.skip(f"goldens are compared on llvmpipe only (recorded on {info['renderer']}); "
                    f"this renderer is {renderer}: content checked only")
    golden = np.asarray(Image.open(png).convert("RGB"))
    assert golden.shape == image.shape, (golden.shape, image.shape)
    mean, share, diff = compare_golden(golden, image)
    if mean > MEAN_TOL or share > P99_SHARE:
        DIFFS.mkdir(parents=True, exist_ok=True)
        strip = np.concatenate([golden, image, heat_map(diff)], axis=1)
        Image.fromarray(strip.astype(np.uint8)).save(DIFFS / f"{scene_name}.png")
        drivers = (f"golden and render both on {renderer}" if info["renderer"] == renderer else
                   f"golden recorded on {info['renderer']}, rendered on {renderer}")
        raise AssertionError(f"{scene_name}: mean |Δ| {mean:.2f} (≤ {MEAN_TOL}), share > {PIXEL_TOL}: {share:.3%} "
                             f"(≤ {P99_SHARE:.0%}); {drivers}; diff image in {DIFFS / scene_name}.png")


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


# -- per-effect ablations on the showcase shots ---------------------------------------------------
#
# Each switches one effect off and compares final images at HIGH. Effects that spread light over the
# screen (bloom) are off in both renders where a test locates a change, so a difference marks where
# the effect itself acts. Shadow maps are 512² to keep the renders cheap.

ABLATION_SIZE = (128, 72)
QUIET = {"BLOOM": "false", "shadowMapResolution": "512"}


class Shot:
    """One final image plus the buffers a test needs to say where a change landed."""

    def __init__(self, image, depth, normal, mask, water, cloud, uniforms, hdr):
        self.image, self.depth, self.normal, self.mask = image, depth, normal, mask
        self.water, self.cloud, self.uniforms = water, cloud, uniforms
        self.hdr = hdr  # {pass id: colortex0 (linear HDR) right after that pass}

    def view_positions(self) -> np.ndarray:
        """View-space position of every pixel from the depth buffer (OpenGL conventions)."""
        h, w = self.depth.shape
        ys, xs = np.mgrid[0:h, 0:w]
        ndc = np.stack([(xs + 0.5) / w * 2 - 1, 1 - (ys + 0.5) / h * 2, self.depth * 2 - 1, np.ones_like(self.depth)], -1)
        p = ndc @ np.linalg.inv(self.uniforms.projection).T
        return p[..., :3] / p[..., 3:4]

    def view_directions(self) -> np.ndarray:
        h, w = self.depth.shape
        ys, xs = np.mgrid[0:h, 0:w]
        ndc = np.stack([(xs + 0.5) / w * 2 - 1, 1 - (ys + 0.5) / h * 2, np.ones((h, w)), np.ones((h, w))], -1)
        p = ndc @ np.linalg.inv(self.uniforms.projection).T
        d = p[..., :3] / p[..., 3:4]
        return d / np.linalg.norm(d, axis=-1, keepdims=True)


_SHOT_MESHES: dict = {}
_SHOT_BUILDS: dict = {}


class _HdrCapture:
    def __init__(self, passes):
        self.passes, self.images = passes, {}

    def after_pass(self, pipeline, index, spec):
        from enigma_runtime.debug import written_targets

        if spec.get("id") in self.passes:
            side = dict(written_targets(pipeline, spec)).get("colortex0")
            if side is not None:
                self.images[spec["id"]] = pipeline.read_target("colortex0", side)[..., :3].astype(np.float64)

    def after_frame(self, pipeline):
        pass


def _shot(gl, tmp_path, scene_name: str, defines: dict, size=ABLATION_SIZE, hdr_after=()) -> Shot:
    from enigma_runtime.mesh import build_scene_meshes
    from enigma_runtime.pipeline import Pipeline, material_lookup
    from enigma_runtime.scene import load_scene
    from enigma_runtime.uniforms import FrameState, frame_uniforms

    key = tuple(sorted(defines.items()))
    if key not in _SHOT_BUILDS:
        out = tmp_path / f"build{len(_SHOT_BUILDS)}"
        r = build_pack(REPO / "packs" / "EnigmaDefault", out, Selection(profile="HIGH", defines=defines))
        assert r.ok, [d.concise() for d in r.errors]
        _SHOT_BUILDS[key] = out
    out = _SHOT_BUILDS[key]
    manifest = load(out)
    scene = load_scene(scene_name)
    if scene_name not in _SHOT_MESHES:
        spr = float(manifest["settings"]["sunPathRotation"])
        _SHOT_MESHES[scene_name] = build_scene_meshes(scene, material_lookup(manifest["materials"]), sun_path_rotation=spr)
    pipe = Pipeline.from_manifest(manifest, out, gl, size)
    capture = _HdrCapture(hdr_after)
    pipe.observers = [capture]
    try:
        image = pipe.render(scene, meshes=_SHOT_MESHES[scene_name])[..., :3].astype(np.float64)

        def target(name):
            return pipe.read_target(name, pipe.progress.latest.get(name, "main")) if name in pipe.targets.specs else None

        gbuf = target("colortex2")
        cloud = target("colortex7")
        return Shot(image, target("depthtex0")[..., 0].astype(np.float64), gbuf[..., :3], np.rint(gbuf[..., 3]),
                    target("colortex5")[..., 3] > 0.5, cloud[..., :2] if cloud is not None else None,
                    frame_uniforms(scene, manifest, size, FrameState()), capture.images)
    finally:
        pipe.release()


def _luma(rgb):
    return rgb @ np.array([0.2126, 0.7152, 0.0722])


def _neighbours(a: np.ndarray, r: int):
    """Every shift of `a` within r pixels (edge-padded), as (dy, dx, shifted)."""
    h, w = a.shape[:2]
    pad = np.pad(a, ((r, r), (r, r)) + ((0, 0),) * (a.ndim - 2), mode="edge")
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dy or dx:
                yield dy, dx, pad[r + dy: r + dy + h, r + dx: r + dx + w]


def classify_geometry(shot: Shot, r: int = 2):
    """Per pixel: creases (a differently facing surface within r pixels stands in front of this
    pixel's plane: an inside corner), convex edges (differently facing neighbours only behind the
    plane) and flat pixels (every neighbour on the same plane)."""
    pos = shot.view_positions()
    n = shot.normal / np.maximum(np.linalg.norm(shot.normal, axis=-1, keepdims=True), 1e-6)
    geo = shot.depth < 1.0
    dist = np.linalg.norm(pos, axis=-1)
    tol = 0.02 * dist + 0.02
    crease = np.zeros(geo.shape, bool)
    turned = np.zeros(geo.shape, bool)
    off_plane = np.zeros(geo.shape, bool)
    for (_dy, _dx, qpos), (_, _, qn), (_, _, qgeo) in zip(_neighbours(pos, r), _neighbours(n, r), _neighbours(geo, r)):
        height = ((qpos - pos) * n).sum(-1)  # how far the neighbour stands out of this pixel's plane
        differs = qgeo & ((qn * n).sum(-1) < 0.8)
        crease |= differs & (height > tol)
        turned |= differs
        off_plane |= ~qgeo | (np.abs(height) > tol)
    crease &= geo
    convex = geo & turned & ~crease
    flat = geo & ~turned & ~off_plane
    return crease, convex, flat


def test_ablation_ssao_darkens_creases_and_corners_not_open_sky(gl, tmp_path):
    on = _shot(gl, tmp_path, "showcase_terrain_closeup_ssao", QUIET)
    off = _shot(gl, tmp_path, "showcase_terrain_closeup_ssao", {**QUIET, "SSAO": "false"})
    sky = on.depth >= 1.0
    assert sky.mean() > 0.02, "the close-up should show some sky"
    # Open sky: not a single value changes.
    assert np.array_equal(on.image[sky], off.image[sky])
    darkening = _luma(off.image) - _luma(on.image)
    # SSAO only ever takes light away (8-bit rounding aside).
    assert darkening.min() >= -1.0
    crease, convex, flat = classify_geometry(on)
    assert crease.sum() > 100 and flat.sum() > 200 and convex.sum() > 50, (crease.sum(), flat.sum(), convex.sum())
    at_crease, at_convex, at_flat = darkening[crease].mean(), darkening[convex].mean(), darkening[flat].mean()
    # Inside corners darken several times more than flat ground and than outside edges (measured
    # at 128×72: ~11, ~2.5 and ~2 of 255).
    assert at_crease > 2.5 * max(at_flat, 0.25), (at_crease, at_flat)
    assert at_crease > 2.0 * max(at_convex, 0.25), (at_crease, at_convex)
    assert (darkening[crease] > 2).mean() > 0.5


def _sun_angle(shot: Shot) -> np.ndarray:
    """Degrees between each pixel's view ray and the anti-solar point."""
    sun = np.asarray(shot.uniforms.values["sunPosition"], np.float64)
    sun /= np.linalg.norm(sun)
    return np.degrees(np.arccos(np.clip(shot.view_directions() @ -sun, -1.0, 1.0)))


def test_ablation_rainbow_appears_only_in_the_rain_at_sunset_shot(gl, tmp_path):
    changed = {}
    for name in SCENES:
        on = _shot(gl, tmp_path, name, QUIET, size=(64, 36))
        off = _shot(gl, tmp_path, name, {**QUIET, "RAINBOW": "false"}, size=(64, 36))
        changed[name] = float((np.abs(on.image - off.image).max(axis=2) > 0).mean())
    assert changed.pop("showcase_rain_sunset_rainbow") > 0.05
    # Dry, high-sun, night and underwater shots: not one pixel differs.
    assert all(v == 0.0 for v in changed.values()), changed


def test_ablation_rainbow_is_an_arc_around_the_antisolar_point(gl, tmp_path):
    on = _shot(gl, tmp_path, "showcase_rain_sunset_rainbow", QUIET)
    off = _shot(gl, tmp_path, "showcase_rain_sunset_rainbow", {**QUIET, "RAINBOW": "false"})
    added = on.image - off.image
    # It only adds light (a channel may drop by a few levels: grading saturates the added colour).
    assert _luma(added).min() >= -1.0, "the rainbow darkens the image"
    changed = added.max(axis=2) > 2
    angle = _sun_angle(on)
    assert changed.sum() > 100
    # Every visibly changed pixel lies on a ring 41.5 ± 5 degrees from the anti-solar point ...
    assert angle[changed].min() > 36.0 and angle[changed].max() < 47.0, (angle[changed].min(), angle[changed].max())
    # ... the ring's centre line is lit wherever it crosses the open sky ...
    sky = on.depth >= 1.0
    line = sky & (np.abs(angle - 41.5) < 0.8)
    assert line.sum() > 20 and changed[line].mean() > 0.8, (line.sum(), changed[line].mean())
    # ... it is an arc across the frame, not a patch ...
    cols = np.flatnonzero(changed.any(axis=0))
    assert cols.max() - cols.min() > 0.6 * changed.shape[1]
    # ... and red lies outside, violet inside.
    redness = added[..., 0] - added[..., 2]
    outer, inner = changed & (angle > 42.3), changed & (angle < 40.7)
    assert redness[outer].mean() > redness[inner].mean() + 2, (redness[outer].mean(), redness[inner].mean())


# Share of the water pixels each layer must change. Looking down at noon most reflected rays meet
# the sky, which the fallback reproduces; only the shore's reflection changes (~12 % measured). At a
# low angle the reflected terrain fills the lake (~65 %, the mirrored image alone ~49 %).
REFLECTION_ABLATIONS = [
    ("noon-all-layers", "showcase_noon_water", "WATER_REFLECTIONS", 0.06),
    ("noon-ssr", "showcase_noon_water", "WATER_SSR", 0.06),
    ("low-angle-all-layers", "showcase_low_angle_water", "WATER_REFLECTIONS", 0.4),
    ("low-angle-mirror", "showcase_low_angle_water", "WATER_MIRROR_REFLECTION", 0.25),
]


@pytest.mark.parametrize("scene_name, option, share", [c[1:] for c in REFLECTION_ABLATIONS],
                         ids=[c[0] for c in REFLECTION_ABLATIONS])
def test_ablation_reflections_change_only_water_pixels(gl, tmp_path, scene_name, option, share):
    on = _shot(gl, tmp_path, scene_name, QUIET)
    off = _shot(gl, tmp_path, scene_name, {**QUIET, option: "false"})
    changed = np.abs(on.image - off.image).max(axis=2) > 0
    # Water by its own mask (colortex5.a), and glass or ice (mask 4) in front of water.
    water = on.water | (on.mask == 4)
    assert on.water.mean() > 0.15, "the shot should look at the water"
    assert not np.any(changed & ~water), np.argwhere(changed & ~water)[:10]
    assert changed[on.water].mean() > share, changed[on.water].mean()


def test_cloud_depth_output_matches_the_cloud_layer(gl, tmp_path):
    shot = _shot(gl, tmp_path, "showcase_sunrise_mountain", QUIET)
    from enigma_runtime.scene import load_scene

    scene = load_scene("showcase_sunrise_mountain")
    transmittance, distance = shot.cloud[..., 0], shot.cloud[..., 1]
    sky = shot.depth >= 1.0
    assert np.isfinite(shot.cloud).all()
    assert transmittance.min() >= 0.0 and transmittance.max() <= 1.0 + 1e-3
    # The camera is below the layer: geometry pixels see no cloud in front of them.
    assert scene.camera.position[1] < scene.world.cloud_height
    assert np.all(transmittance[~sky] == 1.0)
    cloudy = sky & (transmittance < 0.5)
    assert 0.03 < cloudy.mean() < 0.9, cloudy.mean()
    # Where a sky ray meets cloud, the distance lies between where it enters and leaves the slab.
    dirs = shot.view_directions() @ np.asarray(shot.uniforms.model_view)[:3, :3]  # view -> player
    up = dirs[..., 1]
    eye_y = float(shot.uniforms.camera_position[1])
    enter = (scene.world.cloud_height - eye_y) / np.maximum(up, 1e-6)
    leave = (scene.world.cloud_height + 48.0 - eye_y) / np.maximum(up, 1e-6)
    ok = cloudy & (up > 0.05)
    assert ok.sum() > 20
    # fp16 storage: a relative tolerance of 1 % plus the march's jittered first step.
    assert np.all(distance[ok] >= enter[ok] * 0.99 - 2.0)
    assert np.all(distance[ok] <= np.minimum(leave[ok], 3000.0) * 1.01 + 2.0)


def test_ablation_clouds_block_the_light_shafts(gl, tmp_path):
    """Shafts do not shine through cloud bodies: the light composite1 adds (HDR, before bloom and
    tonemap) over cloud bodies is far less than over the same pixels with the clouds off, and
    through the gaps it keeps most of its strength."""
    base = {**QUIET, "shadowMapResolution": "1024"}
    steps = ("composite", "composite1")
    cloudy = _shot(gl, tmp_path, "showcase_sunrise_mountain", base, hdr_after=steps)
    clear = _shot(gl, tmp_path, "showcase_sunrise_mountain", {**base, "VOLUMETRIC_CLOUDS": "false"}, hdr_after=steps)
    shafts = _luma(cloudy.hdr["composite1"] - cloudy.hdr["composite"])
    shafts_clear = _luma(clear.hdr["composite1"] - clear.hdr["composite"])
    assert shafts.min() >= -1e-3 and shafts_clear.min() >= -1e-3
    sky = cloudy.depth >= 1.0
    body = sky & (cloudy.cloud[..., 0] < 0.2)
    gap = sky & (cloudy.cloud[..., 0] > 0.95)
    lit = shafts_clear > 0.05 * shafts_clear.max()  # where the shafts show at all without clouds
    assert (body & lit).sum() > 10 and (gap & lit).sum() > 10
    ratio_body = shafts[body & lit].mean() / shafts_clear[body & lit].mean()
    ratio_gap = shafts[gap & lit].mean() / shafts_clear[gap & lit].mean()
    assert ratio_body < 0.35, ratio_body
    assert ratio_gap > 0.5, ratio_gap


def test_ablation_underwater_shafts_come_from_the_sun_through_the_surface(gl, tmp_path):
    """Under water the shafts add light only looking towards the sun (nothing where the view ray
    points away from it), and switching them off removes exactly that light."""
    steps = ("composite", "composite1")
    shot = _shot(gl, tmp_path, "showcase_underwater_shafts", QUIET, hdr_after=steps)
    shafts = _luma(shot.hdr["composite1"] - shot.hdr["composite"])
    assert shafts.min() >= -1e-4
    sun = np.asarray(shot.uniforms.values["sunPosition"], np.float64)
    facing = shot.view_directions() @ (sun / np.linalg.norm(sun))
    towards, away = facing > 0.5, facing < 0.0
    assert towards.mean() > 0.05 and away.mean() > 0.05, "the shot should see both sides of the sun"
    assert np.all(shafts[away] == 0.0)
    assert shafts[towards].mean() > 0.01, shafts[towards].mean()
    # Turning the shafts off removes exactly this light and nothing else.
    off = _shot(gl, tmp_path, "showcase_underwater_shafts", {**QUIET, "VOLUMETRIC_LIGHT": "false"}, hdr_after=steps)
    np.testing.assert_array_equal(off.hdr["composite1"], off.hdr["composite"])


@pytest.mark.gl
@pytest.mark.parametrize("prof", ["LOW", "HIGH", "ULTRA"])
def test_every_fullscreen_pass_lowers_and_gives_the_fragment_pixels(gl, builds, prof):
    """The bloom pair samples colortex0's mip levels: its `texture` calls go through function
    parameters bound to unmipmapped targets, so every pass of the pack runs as compute where
    compute is chosen, with the fragment path's pixels (one 8-bit step)."""
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    scene = load_scene("showcase_glow_night_bloom")
    root = builds[prof]
    images, reports = {}, {}
    for mode in ("fragment", "compute"):
        pipe = Pipeline.from_manifest(load(root), root, gl, (96, 54), fullscreen=mode)
        try:
            for _ in range(2):
                images[mode] = pipe.render(scene)
            reports[mode] = pipe.lowering_report()
        finally:
            pipe.release()
    assert reports["compute"], "no fullscreen passes"
    assert [e.pass_id for e in reports["compute"] if e.mode != "compute"] == [], reports["compute"]
    assert {e.pass_id for e in reports["compute"]} >= {"composite4", "composite5"}
    diff = np.abs(images["fragment"].astype(int) - images["compute"].astype(int))
    assert diff.max() <= 1, f"{int((diff > 1).sum())} channels differ by more than one step"
    assert images["fragment"].std() > 5  # a real picture, not a blank frame
