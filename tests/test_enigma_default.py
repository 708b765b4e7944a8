"""EnigmaDefault's structure, shadows, sky, G-buffer terrain and deferred lighting (H14's part).

Three kinds of checks:

* the pack as data: block IDs, profiles, fallback rules and the sub-bundle, from built manifests;
* the pack's own `lib/` functions evaluated on the GPU by a compute probe (built through a fixture
  pack, so they are flattened exactly as the programs get them) against float64 numpy references;
* frames rendered on llvmpipe: every profile finite and non-constant, the G-buffer contract, and
  ablations (SSAO, shadows, glare, stars, sunset warmth) that must change the image where the
  effect acts and nowhere else. Targets are captured right after the pass under test through the
  runtime's observer hook, so the water and post-processing passes do not blur what is measured.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import no_gl
from probe import build_probe

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

REPO = Path(__file__).resolve().parent.parent
PACK = REPO / "packs" / "EnigmaDefault"
SIZE = (96, 54)
# Tests that do not look at shadows use a small shadow map: on llvmpipe most of a frame's time is
# the shadow pass.
SMALL_SHADOWS = {"shadowMapResolution": "512"}

# -- builds --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """``built(profile=None, sub=None, **defines) -> (manifest, root)``, each selection built once."""
    from enigma_pack.build import open_source
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.resolve.cache import BuildCache

    base = tmp_path_factory.mktemp("enigma_default")
    cache: dict[tuple, tuple[dict, Path]] = {}
    # One source and one build cache: the pack's files are read and parsed once for all selections.
    source = open_source(PACK, Diagnostics())
    build_cache = BuildCache()

    def get(profile: str | None = None, sub: str | None = None, **defines: str):
        key = (profile, sub, tuple(sorted(defines.items())))
        if key not in cache:
            out = base / f"build{len(cache)}"
            sel = Selection(profile=profile, defines=dict(defines), sub_bundle=sub, use_selection_file=False)
            result = build_pack(source, out, sel, cache=build_cache)
            assert result.ok, [d.concise() for d in result.errors]
            cache[key] = (load(out), out)
        return cache[key]

    return get


# -- the pack as data ----------------------------------------------------------------------------

# Every block the runtime's world places has a material ID whose tens digit is its class.
BLOCK_IDS = [
    ("stone", "minecraft:stone", 10),
    ("gravel", "minecraft:gravel", 10),
    ("bedrock", "minecraft:bedrock", 10),
    ("dirt", "minecraft:dirt", 11),
    ("grass-block", "minecraft:grass_block", 11),
    ("oak-log", "minecraft:oak_log", 11),
    ("sand", "minecraft:sand", 12),
    ("leaves", "minecraft:oak_leaves", 20),
    ("short-grass", "minecraft:short_grass", 21),
    ("water", "minecraft:water", 30),
    ("glass", "minecraft:glass", 40),
    ("ice", "minecraft:ice", 41),
    ("glowstone", "minecraft:glowstone", 50),
    ("torch", "minecraft:torch", 51),
]


@pytest.mark.parametrize("block, expected", [c[1:] for c in BLOCK_IDS], ids=[c[0] for c in BLOCK_IDS])
def test_block_ids(built, block, expected):
    from enigma_runtime.pipeline import material_lookup
    from enigma_runtime.world import BLOCKS

    manifest, _ = built()
    lookup = material_lookup(manifest["materials"])
    states = next(b.state_map for b in BLOCKS if b.name == block)
    assert lookup(block, states) == expected


def test_every_world_block_is_mapped(built):
    from enigma_runtime.pipeline import material_lookup
    from enigma_runtime.world import BLOCKS

    lookup = material_lookup(built()[0]["materials"])
    unmapped = [b.name for b in BLOCKS[1:] if lookup(b.name, b.state_map) < 0]
    assert unmapped == []
    assert {b.name for b in BLOCKS[1:]} == {c[1] for c in BLOCK_IDS}


# (profile, shadowMapResolution, shadowDistance, SHADOW_PCF_SAMPLES, SSAO, SSAO_SAMPLES, SPECULAR_MODEL)
PROFILES = [
    ("POTATO", 512, 64.0, "1", "false", "4", "0"),
    ("LOW", 1024, 96.0, "4", "true", "4", "0"),
    ("MEDIUM", 1024, 128.0, "8", "true", "4", "1"),
    ("HIGH", 2048, 128.0, "16", "true", "12", "1"),
    ("ULTRA", 2048, 160.0, "16", "true", "12", "1"),
]


@pytest.mark.parametrize("profile, resolution, distance, pcf, ssao, ssao_samples, specular",
                         [c for c in PROFILES], ids=[c[0] for c in PROFILES])
def test_profile_selects_quality(built, profile, resolution, distance, pcf, ssao, ssao_samples, specular):
    manifest, _ = built(profile)
    values = manifest["options"]["values"]
    assert manifest["selection"]["profile"] == profile
    assert manifest["shadow"]["shadowMapResolution"] == resolution
    assert manifest["shadow"]["shadowDistance"] == distance
    assert (values["SHADOW_PCF_SAMPLES"], values["SSAO"], values["SSAO_SAMPLES"], values["SPECULAR_MODEL"]) == (
        pcf, ssao, ssao_samples, specular)


# H14's options (include/settings.glsl up to the water & post block).
H14_OPTIONS = ("SHADOWS", "shadowMapResolution", "shadowDistance", "sunPathRotation", "SHADOW_DISTORTION",
               "SHADOW_PCF_SAMPLES", "SHADOW_SOFTNESS", "SHADOW_FADE_BLOCKS", "SHADOW_COLOR", "WATER_CAUSTICS",
               "SKY_GLARE", "SUN_GLARE_STRENGTH", "SUN_GLARE_VISFACTOR", "SUNSET_WARMTH", "STARS",
               "DIFFUSE_MODEL", "SPECULAR", "SPECULAR_MODEL", "BLOCK_LIGHT_STRENGTH", "AMBIENT_STRENGTH",
               "DISTANCE_FOG", "SSAO", "SSAO_SAMPLES", "SSAO_RADIUS", "SSAO_INTENSITY", "VOLUMETRIC_CLOUDS",
               "CLOUD_SAMPLES")


def test_defaults_are_the_high_profile(built):
    default, high = built()[0]["options"]["values"], built("HIGH")[0]["options"]["values"]
    assert {k: default[k] for k in H14_OPTIONS} == {k: high[k] for k in H14_OPTIONS}


def _fragment_text(entry, program: str) -> str:
    manifest, root = entry
    return (root / manifest["programs"][program]["stages"]["fragment"]["path"]).read_text(encoding="utf-8")


def test_shadow_off_stops_deferred_lighting_sampling_the_map(built):
    on, off = _fragment_text(built(), "deferred1"), _fragment_text(built(SHADOWS="false"), "deferred1")
    for sampler in ("shadowtex0", "shadowtex1", "shadowcolor0", "shadowcolor1"):
        assert f"uniform sampler2D {sampler};" in on
        assert f"uniform sampler2D {sampler};" not in off


# (pass, the program it resolves to, the layer it comes from)
RESOLUTIONS = [
    ("terrain-solid", None, "gbuffers_terrain_solid", "gbuffers_terrain", "program"),
    ("terrain-cutout", None, "gbuffers_terrain_cutout", "gbuffers_terrain", "program"),
    ("shadow-cutout", None, "shadow_cutout", "shadow", "program"),
    ("shadow-water", None, "shadow_water", "shadow", "program"),
    ("deferred1", None, "deferred1", "deferred1", "program"),
    ("potato-deferred1", "potato", "deferred1", "deferred1", "bundle/potato"),
    ("potato-keeps-terrain", "potato", "gbuffers_terrain_cutout", "gbuffers_terrain", "program"),
]


@pytest.mark.parametrize("sub, pass_id, program, layer", [c[1:] for c in RESOLUTIONS], ids=[c[0] for c in RESOLUTIONS])
def test_fallback_rules_and_sub_bundle(built, sub, pass_id, program, layer):
    manifest, _ = built(sub=sub)
    spec = next(p for p in manifest["passes"] if p["id"] == pass_id)
    assert (spec["resolution"]["program"], spec["resolution"]["layer"]) == (program, layer)


def test_render_target_contract(built):
    targets = built()[0]["targets"]
    expected = {
        "colortex0": ("RGBA16F", "fog"),
        "colortex1": ("RGBA8", [0.0, 0.0, 0.0, 0.0]),
        "colortex2": ("RGBA16F", [0.0, 0.0, 0.0, 0.0]),
        "colortex3": ("RGBA8", [0.0, 0.0, 0.0, 0.0]),
        "shadowcolor0": ("RGBA8", [1.0, 1.0, 1.0, 1.0]),
        "shadowcolor1": ("RGBA8", [1.0, 1.0, 1.0, 1.0]),
    }
    for name, (fmt, clear) in expected.items():
        assert (targets[name]["format"], targets[name]["clear_color"]) == (fmt, clear), name


# -- lint ----------------------------------------------------------------------------------------


# (sub-bundle, lint every profile): the base pack at all six selections; the potato sub-bundle,
# which replaces one program, at the default selection.
LINTS = [("base-all-profiles", None, True, 6), ("potato", "potato", False, 1)]


@pytest.mark.gl
@pytest.mark.parametrize("sub, all_profiles, variants", [c[1:] for c in LINTS], ids=[c[0] for c in LINTS])
def test_lint_clean(sub, all_profiles, variants):
    from enigma_pack.lint.run import LintOptions, lint_pack

    selection = Selection(sub_bundle=sub, use_selection_file=False)
    result = lint_pack(PACK, LintOptions(selection=selection, all_profiles=all_profiles))
    if result.driver is None:
        no_gl("no GL driver")
    # Clean: no errors, no warnings (notes such as "program disabled by the profile" are fine).
    assert [d.concise() for d in result.diagnostics if d.severity.value in ("error", "warning")] == []
    assert len(result.variants) == variants
    # Every program went through the driver (freshly or from its cache).
    assert result.programs > 0 and result.compiled + result.cached > 0


def _lint_findings(selection, **options):
    from enigma_pack.lint.run import LintOptions, lint_pack

    result = lint_pack(PACK, LintOptions(selection=selection, **options))
    if result.driver is None:
        no_gl("no GL driver")
    return result, [d.concise() for d in result.diagnostics if d.severity.value in ("error", "warning")]


@pytest.mark.gl
def test_lint_clean_for_pairwise_boolean_options():
    """Every pair of values of every boolean option (each effect's off switch) compiles cleanly."""
    result, findings = _lint_findings(Selection(use_selection_file=False), options="pairwise")
    assert findings == []
    assert len(result.variants) >= 6


@pytest.mark.gl
@pytest.mark.parametrize("taps", [1, 2, 4, 8, 12, 16])
def test_lint_clean_at_every_shadow_filter_tier(taps):
    _, findings = _lint_findings(Selection(defines={"SHADOW_PCF_SAMPLES": str(taps)}, use_selection_file=False))
    assert findings == []


# -- library probe ---------------------------------------------------------------------------------

PROBE = """#version 430
layout(local_size_x = 64) in;
#include "/lib/common.glsl"
#include "/lib/noise.glsl"
#include "/lib/shadow.glsl"
#include "/lib/atmosphere.glsl"
#include "/lib/skyGlare.glsl"
#include "/lib/lighting.glsl"
#include "/lib/clouds.glsl"

layout(std430, binding = 0) readonly buffer Inputs { vec4 inputs[]; };
layout(std430, binding = 1) writeonly buffer Outputs { vec4 outputs[]; };
uniform int probeMode;
uniform int probeCount;

void main() {
    int i = int(gl_GlobalInvocationID.x);
    if (i >= probeCount) {
        return;
    }
    vec4 x = inputs[i];
    vec4 y = vec4(0.0);
    if (probeMode == 0) {
        y = vec4(distortShadowClip(x.xyz), shadowDistortionFactor(x.xy));
    } else if (probeMode == 1) {
        y.x = shadowTexelBlocks(x.xy);
    } else if (probeMode == 2) {
        y = vec4(srgbToLinear(x.xyz), linearToSrgb(srgbToLinear(x.xyz)).x);
    } else if (probeMode == 3) {
        // x.x = view angle, x.y = light angle (from the normal), x.z = azimuth between, x.w = roughness.
        vec3 n = vec3(0.0, 0.0, 1.0);
        vec3 v = vec3(sin(x.x), 0.0, cos(x.x));
        vec3 l = vec3(sin(x.y) * cos(x.z), sin(x.y) * sin(x.z), cos(x.y));
        y = vec4(specularGGX(n, v, l, x.w), specularBlinnPhong(n, v, l, x.w), 0.0, 0.0);
    } else if (probeMode == 4) {
        y.xy = vogelDisk(int(x.x), int(x.y), x.z);
    } else if (probeMode == 5) {
        y.x = interleavedGradientNoise(x.xy);
    } else if (probeMode == 6) {
        y = vec4(atmosphereColor(normalize(x.xyz)), 0.0);
    } else if (probeMode == 7) {
        y = vec4(skyGlare(normalize(x.xyz)), 0.0);
    } else if (probeMode == 8) {
        y.x = materialMask(materialId(x.x));
    } else if (probeMode == 9) {
        y = vec4(sunIrradiance(), 0.0);
    } else if (probeMode == 10) {
        y.x = henyeyGreenstein(x.x, x.y);
    }
    outputs[i] = y;
}
"""

MODES = {"distort": 0, "texel": 1, "srgb": 2, "specular": 3, "vogel": 4, "noise": 5, "sky": 6, "glare": 7,
         "mask": 8, "sun": 9, "phase": 10}


SHADOW_HALF = 128.0


def _ortho(half: float, near: float = 0.05, far: float = 256.0) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = m[1, 1] = 1.0 / half
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


@pytest.fixture(scope="module")
def probe(gl, tmp_path_factory):
    p = build_probe(gl, tmp_path_factory.mktemp("h14_probe"), PROBE, MODES)
    p.set(shadowProjection=_ortho(SHADOW_HALF), upPosition=(0.0, 100.0, 0.0), rainStrength=0.0, moonPhase=0)
    return p


def _distort_reference(p: np.ndarray, k: float) -> np.ndarray:
    r = np.linalg.norm(p[:, :2], axis=1, keepdims=True)
    d = 1.0 + (r - 1.0) * k
    return np.concatenate([p[:, :2] / d, p[:, 2:3] * 0.2], axis=1)


@pytest.mark.gl
def test_shadow_distortion_matches_reference_and_keeps_the_edge(probe):
    k = probe.number("SHADOW_DISTORTION")
    rng = np.random.default_rng(3)
    pts = np.concatenate([rng.uniform(-1.0, 1.0, (4000, 3)), [[0.0, 0.0, 0.5], [1.0, 0.0, -1.0], [0.0, -1.0, 1.0]]])
    got = probe.run("distort", np.concatenate([pts, np.zeros((len(pts), 1))], axis=1))
    np.testing.assert_allclose(got[:, :3], _distort_reference(pts, k), rtol=1e-5, atol=1e-6)
    # The map's edge stays put; the centre is magnified by 1 / (1 - k).
    np.testing.assert_allclose(got[-2:, :2], pts[-2:, :2], atol=1e-6)
    np.testing.assert_allclose(got[-3, 3], 1.0 - k, rtol=1e-6)


@pytest.mark.gl
def test_shadow_distortion_is_monotonic_along_rays(probe):
    r = np.linspace(0.0, 1.0, 2001)
    for angle in (0.0, 0.7, 2.1, 4.0):
        pts = np.stack([r * math.cos(angle), r * math.sin(angle), r * 0.0, r * 0.0], axis=1)
        out = np.linalg.norm(probe.run("distort", pts)[:, :2], axis=1)
        assert np.all(np.diff(out) > 0.0)
        assert out[-1] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.gl
def test_shadow_texel_size_follows_the_distortion(probe):
    # The normal-offset bias sizes itself with shadowTexelBlocks; it must agree with the world size
    # of one texel of the distorted map measured from the distortion itself.
    res = probe.number("shadowMapResolution")
    eps = 1e-3
    r = np.linspace(0.02, 0.98, 49)
    inner = probe.run("distort", np.stack([r - eps, r * 0, r * 0, r * 0], axis=1))[:, 0]
    outer = probe.run("distort", np.stack([r + eps, r * 0, r * 0, r * 0], axis=1))[:, 0]
    magnification = (outer - inner) / (2.0 * eps)
    expected = 2.0 * SHADOW_HALF / res / magnification
    got = probe.run("texel", np.stack([r, r * 0, r * 0, r * 0], axis=1))[:, 0]
    np.testing.assert_allclose(got, expected, rtol=2e-3)
    # Texels grow away from the camera: more of them near it.
    assert np.all(np.diff(got) > 0.0)


def _srgb_decode(c):
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@pytest.mark.gl
def test_srgb_decode_matches_iec_61966_and_round_trips(probe):
    x = np.linspace(0.0, 1.0, 4001)
    got = probe.run("srgb", np.stack([x, x, x, x], axis=1))
    np.testing.assert_allclose(got[:, 0], _srgb_decode(x), rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(got[:, 3], x, atol=2e-5)


def _ggx_reference(theta_v, theta_l, phi, roughness):
    n = np.array([0.0, 0.0, 1.0])
    v = np.stack([np.sin(theta_v), 0 * theta_v, np.cos(theta_v)], axis=1)
    l = np.stack([np.sin(theta_l) * np.cos(phi), np.sin(theta_l) * np.sin(phi), np.cos(theta_l)], axis=1)
    h = v + l
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    ndl = np.maximum(l @ n, 0.0)
    ndv = np.maximum(v @ n, 1e-3)
    ndh = np.maximum(h @ n, 0.0)
    alpha = np.maximum(roughness**2, 0.02)
    a2 = alpha**2
    d = a2 / (np.pi * (ndh**2 * (a2 - 1.0) + 1.0) ** 2)
    k = (roughness + 1.0) ** 2 / 8.0
    g = ndl / (ndl * (1 - k) + k) * ndv / (ndv * (1 - k) + k)
    f = 0.04 + 0.96 * (1.0 - np.clip(np.sum(h * v, axis=1), 0, 1)) ** 5
    return d * g * f / np.maximum(4.0 * ndv * ndl, 1e-4) * ndl


@pytest.mark.gl
def test_ggx_specular_matches_reference(probe):
    rng = np.random.default_rng(5)
    n = 3000
    tv, tl = rng.uniform(0.0, 1.5, n), rng.uniform(0.0, 1.5, n)
    phi, rough = rng.uniform(0.0, 2 * np.pi, n), rng.uniform(0.05, 1.0, n)
    got = probe.run("specular", np.stack([tv, tl, phi, rough], axis=1))
    np.testing.assert_allclose(got[:, 0], _ggx_reference(tv, tl, phi, rough), rtol=2e-3, atol=1e-6)
    assert np.all(np.isfinite(got[:, :2])) and np.all(got[:, :2] >= 0.0)


@pytest.mark.gl
def test_specular_models_peak_at_the_mirror_direction(probe):
    # View at 40 degrees; the light sweeps through the mirror direction (40 degrees, azimuth pi).
    tl = np.linspace(0.0, 1.5, 301)
    got = probe.run("specular", np.stack([tl * 0 + 0.7, tl, tl * 0 + np.pi, tl * 0 + 0.3], axis=1))
    for model in (0, 1):
        assert abs(tl[np.argmax(got[:, model])] - 0.7) < 0.03


@pytest.mark.gl
@pytest.mark.parametrize("count", [4, 8, 16], ids=["4", "8", "16"])
def test_vogel_disc_is_inside_the_unit_disc_and_spread(probe, count):
    idx = np.arange(count, dtype=np.float64)
    pts = probe.run("vogel", np.stack([idx, idx * 0 + count, idx * 0 + 1.3, idx * 0], axis=1))[:, :2]
    assert np.all(np.linalg.norm(pts, axis=1) <= 1.0 + 1e-6)
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(count) * 9
    # Evenly spread: no two taps closer than half the spacing of `count` points on a unit disc.
    assert dist.min() > 0.5 * math.sqrt(math.pi / count)


@pytest.mark.gl
def test_noise_ranges(probe):
    ys, xs = np.mgrid[0:64, 0:64]
    px = np.stack([xs.ravel() + 0.5, ys.ravel() + 0.5, xs.ravel() * 0.37, xs.ravel() * 0.0], axis=1)
    got = probe.run("noise", px)
    ign = got[:, 0]
    assert ign.min() >= 0.0 and ign.max() < 1.0 and abs(ign.mean() - 0.5) < 0.02


MASKS = [("unmapped", -1, 1), ("stone", 10, 1), ("sand", 12, 1), ("leaves", 20, 2), ("grass", 21, 2),
         ("water", 30, 3), ("glass", 40, 4), ("ice", 41, 4), ("glowstone", 50, 5), ("torch", 51, 5),
         ("unknown-class", 77, 1), ("below-classes", 3, 1)]


@pytest.mark.gl
def test_material_masks(probe):
    got = probe.run("mask", np.array([[c[1], 0, 0, 0] for c in MASKS], np.float64))[:, 0]
    assert dict(zip([c[0] for c in MASKS], got)) == {c[0]: float(c[2]) for c in MASKS}


def _directions(n: int, seed: int = 9) -> np.ndarray:
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


# Sun heights (sine of the elevation) from the zenith through the horizon to the nadir.
SUN_HEIGHTS = [("zenith", 1.0), ("high", 0.6), ("low", 0.08), ("horizon", 0.0), ("below", -0.15), ("nadir", -1.0)]


@pytest.mark.gl
@pytest.mark.parametrize("rain", [0.0, 1.0], ids=["clear", "rain"])
@pytest.mark.parametrize("height", [c[1] for c in SUN_HEIGHTS], ids=[c[0] for c in SUN_HEIGHTS])
def test_sky_is_finite_and_non_negative_everywhere(probe, height, rain):
    sun = np.array([math.sqrt(max(1.0 - height * height, 0.0)), height, 0.0]) * 100.0
    probe.set(sunPosition=sun, moonPosition=-sun, shadowLightPosition=sun if height >= 0 else -sun,
              rainStrength=rain)
    dirs = np.concatenate([_directions(2000), [[0, 1, 0], [0, -1, 0], sun / 100.0, -sun / 100.0]])
    for mode in ("sky", "glare"):
        got = probe.run(mode, np.concatenate([dirs, np.zeros((len(dirs), 1))], axis=1))[:, :3]
        assert np.all(np.isfinite(got)) and np.all(got >= 0.0), mode
    probe.set(rainStrength=0.0)


@pytest.mark.gl
def test_day_sky_is_bluer_overhead_than_at_the_horizon_and_night_is_dark(probe):
    sun = np.array([0.6, 0.8, 0.0]) * 100.0
    probe.set(sunPosition=sun, moonPosition=-sun, shadowLightPosition=sun)
    zenith, horizon = probe.run("sky", np.array([[0, 1, 0, 0], [0, 0.02, 1, 0]], np.float64))[:, :3]
    assert zenith[2] / zenith[0] > horizon[2] / horizon[0] > 1.0
    probe.set(sunPosition=-sun, moonPosition=sun, shadowLightPosition=sun)
    night = probe.run("sky", np.array([[0, 1, 0, 0]], np.float64))[0, :3]
    assert night.max() < 0.05 * zenith.max()


@pytest.mark.gl
def test_sunlight_reddens_towards_the_horizon(probe):
    colours = []
    for height in (1.0, 0.5, 0.15, 0.03):
        sun = np.array([math.sqrt(1 - height * height), height, 0.0]) * 100.0
        probe.set(sunPosition=sun, moonPosition=-sun, shadowLightPosition=sun)
        colours.append(probe.run("sun", np.zeros((1, 4)))[0, :3])
    ratios = [c[0] / c[2] for c in colours]
    assert all(a < b for a, b in zip(ratios, ratios[1:]))
    assert colours[0].sum() > colours[-1].sum()


@pytest.mark.gl
def test_glare_falls_off_from_the_sun_and_rain_dims_and_widens_it(probe):
    sun = np.array([0.0, 0.5, -math.sqrt(0.75)])
    probe.set(sunPosition=sun * 100, moonPosition=-sun * 100, shadowLightPosition=sun * 100)
    angles = np.radians(np.linspace(0.0, 60.0, 121))
    # Directions turned away from the sun about the x axis.
    base = math.atan2(sun[1], -sun[2])
    dirs = np.stack([0 * angles, np.sin(base + angles), -np.cos(base + angles), 0 * angles], axis=1)
    profiles = {}
    for rain in (0.0, 1.0):
        probe.set(rainStrength=rain)
        profiles[rain] = probe.run("glare", dirs)[:, :3].sum(axis=1)
    probe.set(rainStrength=0.0)
    clear, rainy = profiles[0.0], profiles[1.0]
    assert np.all(np.diff(clear) <= 1e-7) and np.all(np.diff(rainy) <= 1e-7)
    assert rainy[0] < clear[0]  # dims
    at = np.searchsorted(np.degrees(angles), 20.0)
    assert rainy[at] / rainy[0] > clear[at] / clear[0]  # widens


@pytest.mark.gl
@pytest.mark.parametrize("g", [0.0, 0.3, 0.6, 0.85], ids=["isotropic", "g0.3", "g0.6", "g0.85"])
def test_cloud_phase_function_is_normalised_and_forward(probe, g):
    mu = np.linspace(-1.0, 1.0, 20001)
    p = probe.run("phase", np.stack([mu, mu * 0 + g, mu * 0, mu * 0], axis=1))[:, 0]
    # Integral over the sphere: 2 pi * integral over cos(theta).
    assert 2.0 * np.pi * np.trapezoid(p, mu) == pytest.approx(1.0, rel=2e-3)
    if g > 0:
        assert np.all(np.diff(p) > 0.0)  # more light forward (towards the sun) than back


# -- rendering -------------------------------------------------------------------------------------


class Capture:
    """Observer: copies of chosen targets right after chosen passes, and the final depth."""

    def __init__(self, wanted: dict[str, tuple[str, ...]]):
        self.wanted = wanted
        self.images: dict[tuple[str, str], np.ndarray] = {}

    def after_pass(self, pipeline, index, spec):
        from enigma_runtime.debug import written_targets

        names = self.wanted.get(str(spec.get("id")))
        if not names:
            return
        sides = dict(written_targets(pipeline, spec))
        for name in names:
            side = sides.get(name) or pipeline.progress.latest.get(name, "main")
            self.images[(spec["id"], name)] = pipeline.read_target(name, side)

    def after_frame(self, pipeline):
        pass


_MESHES: dict = {}


def render(gl, built_entry, scene, size=SIZE, wanted=None, stop_after=None):
    """Render one frame; returns (final RGBA8, captures, the FiniteChecker).

    ``stop_after`` ends the frame after that pass (the sky tests need nothing later); the world is
    then a single chunk, since no terrain pass runs to show it.
    """
    from enigma_runtime.debug import FiniteChecker
    from enigma_runtime.mesh import build_scene_meshes
    from enigma_runtime.pipeline import Pipeline, material_lookup
    from enigma_runtime.scene import WorldSettings

    manifest, root = built_entry
    if stop_after is not None:
        ids = [p["id"] for p in manifest["passes"]]
        manifest = dict(manifest, passes=manifest["passes"][: ids.index(stop_after) + 1])
        scene = replace(scene, world=WorldSettings(size_chunks=1))
        key = ("sky", scene.time_ticks, scene.camera.far)
    else:
        key = (scene.camera, scene.time_ticks, scene.rain, scene.world)
    if key not in _MESHES:
        spr = float(manifest["settings"]["sunPathRotation"])
        _MESHES[key] = build_scene_meshes(scene, material_lookup(manifest["materials"]), sun_path_rotation=spr)
    pipe = Pipeline.from_manifest(manifest, root, gl, size)
    try:
        checker = FiniteChecker()
        capture = Capture(wanted or {})
        pipe.observers = [checker, capture]
        image = pipe.render(scene, meshes=_MESHES[key])
        capture.images[("frame", "depthtex0")] = pipe.read_target("depthtex0")
        return image, capture.images, checker
    finally:
        pipe.release()


def _scene(name=None, **changes):
    from enigma_runtime.scene import load_scene

    scene = load_scene(name)
    return replace(scene, **changes) if changes else scene


def _camera(position, direction, fov=70.0):
    from enigma_runtime.scene import Camera

    d = np.asarray(direction, np.float64)
    yaw = math.degrees(math.atan2(-d[0], d[2]))
    pitch = math.degrees(math.atan2(-d[1], math.hypot(d[0], d[2])))
    return Camera(position=tuple(position), yaw=yaw, pitch=pitch, fov=fov)


def _luma(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


RENDER_SELECTIONS = [
    ("default", None, None),
    ("POTATO", "POTATO", None),
    ("LOW", "LOW", None),
    ("MEDIUM", "MEDIUM", None),
    ("HIGH", "HIGH", None),
    ("ULTRA", "ULTRA", None),
    ("potato-sub-bundle", None, "potato"),
]


@pytest.mark.gl
@pytest.mark.parametrize("profile, sub", [c[1:] for c in RENDER_SELECTIONS], ids=[c[0] for c in RENDER_SELECTIONS])
def test_every_profile_renders_finite_and_non_constant(gl, built, profile, sub):
    image, shots, checker = render(gl, built(profile, sub), _scene(), wanted={"deferred1": ("colortex0",)})
    assert checker.finding is None, checker.finding
    assert len(checker.checked) > 5  # every float target of every pass was read back
    hdr = shots[("deferred1", "colortex0")][..., :3]
    assert np.isfinite(hdr).all() and hdr.min() >= 0.0
    assert hdr.std() > 0.02
    assert image.shape == (SIZE[1], SIZE[0], 4)
    assert image[..., :3].std() > 10 and len(np.unique(image.reshape(-1, 4), axis=0)) > 100


@pytest.mark.gl
def test_gbuffer_contract(gl, built):
    _, shots, _ = render(gl, built(**SMALL_SHADOWS), _scene(),
                         wanted={"gbuffers_terrain_cutout": ("colortex1", "colortex2", "colortex3", "depthtex0")})
    albedo = shots[("gbuffers_terrain_cutout", "colortex1")]
    normal = shots[("gbuffers_terrain_cutout", "colortex2")]
    light = shots[("gbuffers_terrain_cutout", "colortex3")]
    depth = shots[("gbuffers_terrain_cutout", "depthtex0")][..., 0]
    geo, sky = depth < 1.0, depth >= 1.0
    assert geo.mean() > 0.3 and sky.mean() > 0.1
    assert np.all(albedo[geo, 3] == 1.0) and np.all(albedo[sky] == 0.0)
    np.testing.assert_allclose(np.linalg.norm(normal[geo, :3], axis=1), 1.0, atol=2e-3)
    masks = normal[..., 3]
    # Masks are small integers stored as themselves (not divided by 255).
    assert np.all(masks == np.round(masks))
    assert np.all(masks[sky] == 0.0)
    assert set(np.unique(masks[geo])) <= {1.0, 2.0, 5.0} and {1.0, 2.0} <= set(np.unique(masks[geo]))
    assert np.all(light[sky] == 0.0)
    assert light[geo, 1].mean() > 0.8  # a daylit meadow is under open sky
    assert 0.3 < light[geo, 2].min() and light[geo, 2].max() == pytest.approx(1.0, abs=1 / 255)


def _closeup():
    """Looking down at the glass house, trees and grass tufts beside it, early in the morning:
    creases for the occlusion, long shadows from low sun."""
    return _scene(camera=_camera((74.5, 71.0, 44.5), (5.0, -4.0, 7.0)), time_ticks=1000)


@pytest.mark.gl
def test_ssao_darkens_geometry_only(gl, built):
    scene = _closeup()
    wanted = {"deferred1": ("colortex0",)}
    _, on, _ = render(gl, built(**SMALL_SHADOWS), scene, wanted=wanted)
    _, off, _ = render(gl, built(SSAO="false", **SMALL_SHADOWS), scene, wanted=wanted)
    a, b = on[("deferred1", "colortex0")][..., :3], off[("deferred1", "colortex0")][..., :3]
    sky = on[("frame", "depthtex0")][..., 0] >= 1.0
    assert sky.any() and np.array_equal(a[sky], b[sky])
    assert np.all(_luma(a) <= _luma(b) * 1.001 + 1e-4)
    darker = _luma(a) < _luma(b) * 0.97
    assert 0.02 < darker[~sky].mean() < 0.9


@pytest.mark.gl
def test_shadows_darken_terrain_only(gl, built):
    scene = _closeup()
    wanted = {"deferred1": ("colortex0",), "gbuffers_terrain_cutout": ("colortex3",)}
    _, on, _ = render(gl, built(), scene, wanted=wanted)
    _, off, _ = render(gl, built(SHADOWS="false"), scene, wanted=wanted)
    a, b = on[("deferred1", "colortex0")][..., :3], off[("deferred1", "colortex0")][..., :3]
    sky = on[("frame", "depthtex0")][..., 0] >= 1.0
    assert np.array_equal(a[sky], b[sky])
    # Without the map, light is assumed from the sky lightmap; under fully open sky that is full
    # light, so there the map can only take light away.
    open_sky = ~sky & (on[("gbuffers_terrain_cutout", "colortex3")][..., 1] >= 0.96)
    assert open_sky.mean() > 0.3
    assert np.all(_luma(a[open_sky]) <= _luma(b[open_sky]) * 1.001 + 1e-4)
    assert (_luma(a) < _luma(b) * 0.7)[open_sky].mean() > 0.03


@pytest.mark.gl
def test_clouds_change_the_sky_only(gl, built):
    wanted = {"deferred1": ("colortex0",)}
    _, on, _ = render(gl, built(**SMALL_SHADOWS), _scene(), wanted=wanted)
    _, off, _ = render(gl, built(VOLUMETRIC_CLOUDS="false", **SMALL_SHADOWS), _scene(), wanted=wanted)
    a, b = on[("deferred1", "colortex0")][..., :3], off[("deferred1", "colortex0")][..., :3]
    sky = on[("frame", "depthtex0")][..., 0] >= 1.0
    assert np.array_equal(a[~sky], b[~sky])
    changed = np.abs(_luma(a) - _luma(b)) > 0.01
    assert 0.05 < changed[sky].mean() < 0.95  # clouds cover part of the sky, not all of it
    # Without volumetric clouds the vanilla cloud layer is drawn instead.
    assert "gbuffers_clouds" not in {p["id"] for p in built(**SMALL_SHADOWS)[0]["passes"]}
    assert "gbuffers_clouds" in {p["id"] for p in built(VOLUMETRIC_CLOUDS="false", **SMALL_SHADOWS)[0]["passes"]}


def _view_angles(camera, size) -> np.ndarray:
    """Angle of each pixel's ray from the camera's forward axis, in degrees."""
    w, h = size
    t = math.tan(math.radians(camera.fov) / 2.0)
    ys, xs = np.mgrid[0:h, 0:w]
    x = ((xs + 0.5) / w * 2.0 - 1.0) * t * w / h
    y = ((ys + 0.5) / h * 2.0 - 1.0) * t
    return np.degrees(np.arctan(np.hypot(x, y)))


def _full_sky(built):
    return built(**SMALL_SHADOWS)


def _plain_sky(built):
    """The sky without glare and stars, to subtract from the full sky."""
    return built(SKY_GLARE="false", STARS="false", **SMALL_SHADOWS)


def _sky(gl, built_entry, scene, size=SIZE):
    """colortex0 right after the sky passes: the dome, glare, stars, sun and moon."""
    _, shots, checker = render(gl, built_entry, scene, size, wanted={"gbuffers_skytextured": ("colortex0",)},
                               stop_after="gbuffers_skytextured")
    assert checker.finding is None
    return shots[("gbuffers_skytextured", "colortex0")][..., :3]


@pytest.mark.gl
def test_sky_glare_rain_widens_dims_and_greys(gl, built):
    from enigma_runtime.scene import sun_direction

    spr = float(built()[0]["settings"]["sunPathRotation"])
    ticks = 2000
    camera = _camera((64.5, 90.0, 64.5), sun_direction(ticks, spr))
    angles = _view_angles(camera, SIZE)
    glare = {}
    for rain in (0.0, 1.0):
        scene = _scene(camera=camera, time_ticks=ticks, rain=rain)
        glare[rain] = _sky(gl, _full_sky(built), scene) - _sky(gl, _plain_sky(built), scene)
    clear, rainy = glare[0.0], glare[1.0]
    assert clear.min() >= -1e-3 and rainy.min() >= -1e-3
    core, ring = angles < 4.0, (angles > 15.0) & (angles < 25.0)
    assert _luma(rainy[core]).mean() < 0.8 * _luma(clear[core]).mean()  # dims
    widen = lambda g: _luma(g[ring]).mean() / _luma(g[core]).mean()  # noqa: E731
    assert widen(rainy) > 1.5 * widen(clear)  # widens

    def saturation(g):
        m = g[ring].mean(axis=0)
        return (m.max() - m.min()) / m.max()

    assert saturation(rainy) < 0.5 * saturation(clear)  # greys


def _isolated_bright(rgb: np.ndarray) -> np.ndarray:
    """Pixels much brighter than every neighbour: point lights such as stars."""
    y = _luma(rgb)
    pad = np.pad(y, 1, mode="edge")
    neighbours = np.stack([pad[1 + dy:pad.shape[0] - 1 + dy, 1 + dx:pad.shape[1] - 1 + dx]
                           for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dy, dx) != (0, 0)])
    return y > np.median(neighbours, axis=0) * 1.5 + 0.003


@pytest.mark.gl
def test_stars_only_at_night(gl, built):
    camera = _camera((64.5, 90.0, 64.5), (0.0, 1.0, -0.8))  # up and north, away from sun and moon
    entry = _full_sky(built)
    night = _isolated_bright(_sky(gl, entry, _scene(camera=camera, time_ticks=18000)))
    noon = _isolated_bright(_sky(gl, entry, _scene(camera=camera, time_ticks=6000)))
    starless = _isolated_bright(_sky(gl, _plain_sky(built), _scene(camera=camera, time_ticks=18000)))
    assert 5 <= night.sum() < 0.05 * night.size
    assert noon.sum() == 0 and starless.sum() == 0


@pytest.mark.gl
def test_sunset_warms_the_horizon_towards_the_sun(gl, built):
    from enigma_runtime.scene import sun_direction

    spr = float(built()[0]["settings"]["sunPathRotation"])
    entry = _plain_sky(built)
    ratios = {}
    for ticks, labels in ((12600, ("towards", "away")), (6000, ("towards",))):
        sun = np.asarray(sun_direction(ticks, spr))
        flat = np.array([sun[0], 0.0, sun[2]])
        flat = flat / np.linalg.norm(flat)
        for label in labels:
            direction = flat if label == "towards" else -flat
            cam = _camera((64.5, 90.0, 64.5), direction + np.array([0.0, 0.08, 0.0]), fov=30.0)
            sky = _sky(gl, entry, _scene(camera=cam, time_ticks=ticks)).reshape(-1, 3).mean(axis=0)
            ratios[(ticks, label)] = sky[0] / sky[2]
    assert ratios[(12600, "towards")] > 1.0 > ratios[(6000, "towards")]
    assert ratios[(12600, "towards")] > ratios[(12600, "away")]
