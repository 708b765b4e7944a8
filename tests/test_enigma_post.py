"""EnigmaDefault's water and post-processing libraries, evaluated on the GPU against float64 references.

Each check compiles one compute probe that includes the pack's own `lib/` files (built through a
fixture pack with ``build_pack``, so the libraries are flattened exactly as the pack's programs get
them), runs it over a table of inputs in an SSBO, and compares what the driver computed with a numpy
float64 model of the same formula. On CI the "GPU" is Mesa's llvmpipe; the probe is plain GLSL 4.30.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

from probe import LibraryProbe, build_probe

REPO = Path(__file__).resolve().parent.parent
PACK = REPO / "packs" / "EnigmaDefault"

FLT_MAX = float(np.finfo(np.float32).max)
HALF_MAX = 65504.0

# One probe for every library function under test; `mode` picks the function. Each invocation
# reads one vec4 of inputs and writes one vec4 of outputs.
PROBE = """#version 430
layout(local_size_x = 64) in;
#define ENIGMA_USE_SHADOWTEX0
#define ENIGMA_USE_SHADOWTEX1
#define ENIGMA_USE_SHADOWCOLOR1
#include "/include/core.glsl"
#include "/lib/tonemap.glsl"
#include "/lib/bloom.glsl"
#include "/lib/water.glsl"
#include "/lib/fog.glsl"
#include "/lib/underwaterDistortion.glsl"
#include "/lib/rainbow.glsl"
#include "/lib/volumetricLight.glsl"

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
        y = vec4(lottesCurve(x.x), lottesCurve(x.yzw));
    } else if (probeMode == 1) {
        y = vec4(tonemap(x.rgb), 0.0);
    } else if (probeMode == 2) {
        y = vec4(srgbEncode(x.x), srgbEncode(x.yzw));
    } else if (probeMode == 3) {
        y.x = waterFresnel(x.x);
    } else if (probeMode == 4) {
        // x.x = angle from the normal in radians, x.y = length of the view vector (unnormalised).
        vec3 n = vec3(0.0, 1.0, 0.0);
        vec3 v = vec3(sin(x.x), cos(x.x), 0.0) * x.y;
        y.x = waterFresnel(dot(n, v));
    } else if (probeMode == 5) {
        float e = bloomEncode(x.x);
        y = vec4(e, bloomDecode(e), bloomDecode(bloomEncode(x.yzw)).x, 0.0);
    } else if (probeMode == 6) {
        y = bloomTileRect(int(x.x), x.yz);
    } else if (probeMode == 7) {
        // x.x = view angle, x.y = light angle (both from the normal, radians), x.z = azimuth between.
        vec3 n = vec3(0.0, 0.0, 1.0);
        vec3 v = vec3(sin(x.x), 0.0, cos(x.x));
        vec3 l = vec3(sin(x.y) * cos(x.z), sin(x.y) * sin(x.z), cos(x.y));
        y = vec4(waterGlint(n, v, l, vec3(3.2), 0.14), 0.0);
    } else if (probeMode == 8) {
        y = vec4(underwaterTransmittance(x.x), 0.0);
    } else if (probeMode == 9) {
        y = vec4(underwaterDistort(x.xy, x.z), 0.0, 0.0);
    } else if (probeMode == 10) {
        y = vec4(rainbowColor(normalize(x.xyz)), rainbowVisibility());
    } else if (probeMode == 11) {
        y.x = vlPhase(x.x);
    }
    outputs[i] = y;
}
"""

MODES = {"lottes": 0, "tonemap": 1, "srgb": 2, "fresnel": 3, "fresnel_angle": 4, "bloom": 5,
         "tile_rect": 6, "glint": 7, "underwater": 8, "distort": 9, "rainbow": 10, "vl_phase": 11}


@pytest.fixture(scope="module")
def probe_factory(gl, tmp_path_factory):
    """``probe(**defines)``: the probe built against the pack's libraries with those option values."""
    base = tmp_path_factory.mktemp("post_probe")
    cache: dict[tuple, LibraryProbe] = {}

    def make(**defines: str) -> LibraryProbe:
        key = tuple(sorted(defines.items()))
        if key not in cache:
            cache[key] = build_probe(gl, base / f"pack{len(cache)}", PROBE, MODES, defines, dtype=np.float32)
        return cache[key]

    return make


@pytest.fixture(scope="module")
def probe(probe_factory):
    return probe_factory()


# -- float64 references --------------------------------------------------------------------------


def lottes_coefficients(a, d, hdr_max, mid_in, mid_out):
    """Lottes 2016's b and c for contrast a, shoulder d: f(mid_in) = mid_out, f(hdr_max) = 1."""
    denom = (hdr_max ** (a * d) - mid_in ** (a * d)) * mid_out
    b = (hdr_max**a * mid_out - mid_in**a) / denom
    c = (hdr_max ** (a * d) * mid_in**a - hdr_max**a * mid_in ** (a * d) * mid_out) / denom
    return b, c


def lottes_reference(x, probe: LibraryProbe) -> np.ndarray:
    a, d = probe.number("TONEMAP_CONTRAST"), probe.number("TONEMAP_SHOULDER")
    b, c = lottes_coefficients(a, d, probe.number("TONEMAP_HDR_MAX"), probe.number("TONEMAP_MID_IN"),
                               probe.number("TONEMAP_MID_OUT"))
    x = np.clip(np.asarray(x, np.float64), 0.0, HALF_MAX)
    return np.minimum(x**a / (x ** (a * d) * b + c), 1.0)


def srgb_reference(x) -> np.ndarray:
    """IEC 61966-2-1 encoding, in float64."""
    x = np.clip(np.asarray(x, np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1.0 / 2.4) - 0.055)


def fresnel_reference(cos_theta) -> np.ndarray:
    m = 1.0 - np.clip(np.asarray(cos_theta, np.float64), 0.0, 1.0)
    return 0.15 + 0.85 * m**3


def dense_hdr_grid() -> np.ndarray:
    """0, then logarithmic from 1e-6 to 65504, plus a fine linear run over the curve's knee."""
    return np.unique(np.concatenate([[0.0], np.geomspace(1e-6, HALF_MAX, 20000),
                                     np.linspace(0.0, 20.0, 20001),
                                     [HALF_MAX]])).astype(np.float32)


# -- Lottes curve and tonemap ----------------------------------------------------------------------

# Option corners of the curve: every allowed value is in the settings' lists, and b, c stay positive
# (so the curve is monotonic) across all of them.
CURVE_OPTIONS = [
    ("defaults", {}),
    ("soft-low-max", {"TONEMAP_CONTRAST": "1.0", "TONEMAP_SHOULDER": "0.95", "TONEMAP_HDR_MAX": "4.0"}),
    ("hard-high-max", {"TONEMAP_CONTRAST": "1.7", "TONEMAP_SHOULDER": "0.99", "TONEMAP_HDR_MAX": "32.0",
                       "TONEMAP_MID_OUT": "0.26"}),
]


@pytest.mark.gl
@pytest.mark.parametrize("defines", [c[1] for c in CURVE_OPTIONS], ids=[c[0] for c in CURVE_OPTIONS])
def test_lottes_curve_matches_reference_and_is_monotonic(probe_factory, defines):
    probe = probe_factory(**defines)
    x = dense_hdr_grid()
    y = probe.run("lottes", x)[:, 0].astype(np.float64)
    ref = lottes_reference(x, probe)
    assert np.all(np.isfinite(y))
    np.testing.assert_allclose(y, ref, rtol=2e-4, atol=1e-6)
    # Monotonic over all of [0, 65504]: no step down beyond float32 rounding (a few ulps of 1.0) ...
    assert np.diff(y).min() >= -4.0 * np.finfo(np.float32).eps
    # ... and genuinely rising, not merely flat, up to the white point.
    below = x < probe.number("TONEMAP_HDR_MAX") * 0.95
    coarse = y[below][:: 50]
    assert np.all(np.diff(coarse) > 0.0)
    assert y[0] == 0.0
    assert y[-1] == pytest.approx(1.0)
    # The anchors the coefficients were solved for.
    anchors = probe.run("lottes", [probe.number("TONEMAP_MID_IN"), probe.number("TONEMAP_HDR_MAX")])[:, 0]
    assert anchors[0] == pytest.approx(probe.number("TONEMAP_MID_OUT"), rel=1e-4)
    assert anchors[1] == pytest.approx(1.0, rel=1e-4)


@pytest.mark.gl
def test_lottes_curve_channels_are_independent(probe):
    x = np.array([[0.02, 0.5, 4.0, 900.0], [1.0, 0.0, 2.0, 0.18]], np.float32)
    y = probe.run("lottes", x)
    np.testing.assert_allclose(y, lottes_reference(x, probe), rtol=2e-4, atol=1e-6)


@pytest.mark.gl
@pytest.mark.parametrize("defines", [c[1] for c in CURVE_OPTIONS], ids=[c[0] for c in CURVE_OPTIONS])
def test_tonemap_of_black_is_black(probe_factory, defines):
    y = probe_factory(**defines).run("tonemap", np.zeros((4, 4), np.float32))
    assert np.all(y[:, :3] == 0.0)


# Inputs at and beyond the top of half and single floats, and infinity itself: what a blown-out glint,
# an overflowed sum or a bad sample can leave in colortex0.
INF_INPUTS = [
    ("half-max", [HALF_MAX] * 3),
    ("just-above-half-max", [65520.0] * 3),
    ("huge", [1e30, 1e20, 1e10]),
    ("float-max", [FLT_MAX] * 3),
    ("infinity", [np.inf] * 3),
    ("mixed", [np.inf, 0.0, 1e-30]),
    ("negative", [-FLT_MAX, -1.0, -np.inf]),
]


@pytest.mark.gl
@pytest.mark.parametrize("rgb", [c[1] for c in INF_INPUTS], ids=[c[0] for c in INF_INPUTS])
def test_tonemap_is_finite_for_extreme_inputs(probe, rgb):
    x = np.array([rgb + [0.0]], np.float32)
    y = probe.run("tonemap", x)[0, :3]
    assert np.all(np.isfinite(y)), y
    assert np.all((y >= 0.0) & (y <= 1.0)), y
    curve = probe.run("lottes", x)[0, :3]
    assert np.all(np.isfinite(curve)) and np.all((curve >= 0.0) & (curve <= 1.0)), curve
    # Through the curve alone, overflowing channels saturate and channels at or below zero stay
    # black; the full chain then pulls a saturated colour towards white (white compression).
    for value, out in zip(rgb, curve):
        if value >= HALF_MAX:
            assert out == pytest.approx(1.0, abs=1e-6)
        elif value <= 0.0:
            assert out == 0.0
    if max(rgb) <= 0.0:
        assert np.all(y == 0.0)
    if min(rgb) >= HALF_MAX:
        assert np.all(y == pytest.approx(1.0, abs=1e-3))


@pytest.mark.gl
def test_tonemap_grey_ramp_rises_and_stays_grey(probe):
    x = dense_hdr_grid()
    y = probe.run("tonemap", np.stack([x, x, x, x], axis=1))[:, :3].astype(np.float64)
    assert np.all(np.isfinite(y)) and y.min() >= 0.0 and y.max() <= 1.0
    np.testing.assert_allclose(y[:, 0], y[:, 1], atol=2e-6)
    np.testing.assert_allclose(y[:, 0], y[:, 2], atol=2e-6)
    assert np.diff(y[:, 0]).min() >= -4.0 * np.finfo(np.float32).eps
    # Mid grey lands on the display value the curve was solved for (then sRGB-encoded and lifted a
    # little by the dark-lift stage, which only acts below a luma of 0.25).
    mid_in = probe.number("TONEMAP_MID_IN") / probe.number("TONEMAP_EXPOSURE")
    mid = probe.run("tonemap", [[mid_in] * 4])[0, 0]
    assert mid == pytest.approx(srgb_reference(probe.number("TONEMAP_MID_OUT")), abs=2e-3)


@pytest.mark.gl
def test_grading_boosts_muted_colours_more_than_vivid_ones(probe_factory):
    # A muted and a vivid colour of the same hue, midtones (no dark or white stage acts there).
    x = np.array([[0.30, 0.22, 0.18, 0.0], [0.45, 0.08, 0.03, 0.0]], np.float32)
    graded = probe_factory().run("tonemap", x)[:, :3].astype(np.float64)
    plain = probe_factory(COLOR_GRADING="false").run("tonemap", x)[:, :3].astype(np.float64)
    spread = lambda c: c.max(axis=1) - c.min(axis=1)  # noqa: E731
    gain = spread(graded) / spread(plain)
    assert np.all(gain > 1.0), gain
    assert gain[0] > gain[1], gain
    # Hue order is kept and luma barely moves.
    assert np.all(np.argsort(graded, axis=1) == np.argsort(plain, axis=1))
    weights = np.array([0.2126, 0.7152, 0.0722])
    np.testing.assert_allclose(graded @ weights, plain @ weights, atol=2e-3)


# -- sRGB ------------------------------------------------------------------------------------------


@pytest.mark.gl
def test_srgb_encode_matches_iec_61966_2_1(probe):
    x = np.unique(np.concatenate([np.linspace(0.0, 1.0, 10001), np.linspace(0.0025, 0.0037, 2001),
                                  np.geomspace(1e-7, 1.0, 2000), [0.0031308, 1.0]])).astype(np.float32)
    y = probe.run("srgb", x)
    np.testing.assert_allclose(y[:, 0], srgb_reference(x), rtol=0.0, atol=1e-4)
    np.testing.assert_allclose(y[:, 1:], np.stack([srgb_reference(x)] * 3, axis=1), rtol=0.0, atol=1e-4)
    assert y[0, 0] == 0.0 and y[-1, 0] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.gl
def test_srgb_encode_clamps_out_of_range(probe):
    y = probe.run("srgb", np.array([-1.0, -np.inf, 2.0, np.inf], np.float32))[:, 0]
    assert list(y) == pytest.approx([0.0, 0.0, 1.0, 1.0], abs=1e-6)


# -- Fresnel ---------------------------------------------------------------------------------------


@pytest.mark.gl
def test_fresnel_floor_and_ceiling_for_every_cosine(probe):
    cos = np.unique(np.concatenate([np.linspace(-2.0, 2.0, 8001), [-np.inf, -1.0, 0.0, 1e-7, 1.0, np.inf]]))
    y = probe.run("fresnel", cos.astype(np.float32))[:, 0]
    assert np.all((y >= 0.15 - 1e-7) & (y <= 1.0 + 1e-7))
    np.testing.assert_allclose(y, fresnel_reference(cos), atol=1e-6)
    assert y[cos == 1.0][0] == pytest.approx(0.15, abs=1e-7)
    assert y[cos == 0.0][0] == pytest.approx(1.0, abs=1e-7)


# View vectors from the normal out to exact grazing (90 degrees) and past it, normalised or not.
ANGLE_CASES = [
    ("unit", 1.0),
    ("short-vector", 0.25),
    ("long-vector", 40.0),
]


@pytest.mark.gl
@pytest.mark.parametrize("length", [c[1] for c in ANGLE_CASES], ids=[c[0] for c in ANGLE_CASES])
def test_fresnel_over_angles_including_grazing(probe, length):
    grazing = [np.pi / 2, np.nextafter(np.float32(np.pi / 2), 0)]
    theta = np.concatenate([np.linspace(0.0, np.pi, 3601), grazing])
    x = np.stack([theta, np.full_like(theta, length), np.zeros_like(theta), np.zeros_like(theta)], axis=1)
    y = probe.run("fresnel_angle", x)[:, 0]
    assert np.all((y >= 0.15 - 1e-6) & (y <= 1.0 + 1e-6))
    ref = fresnel_reference(np.cos(theta.astype(np.float32).astype(np.float64)) * length)
    np.testing.assert_allclose(y, ref, atol=2e-5)
    # Rising from normal incidence to grazing.
    rising = y[: 1801]
    assert np.diff(rising).min() >= -1e-6
    assert y[-2] == pytest.approx(1.0, abs=1e-5)


# -- bloom -----------------------------------------------------------------------------------------


@pytest.mark.gl
def test_bloom_encoding_round_trips(probe):
    x = np.unique(np.concatenate([np.linspace(0.0, 128.0, 12801), np.geomspace(1e-6, 128.0, 2000)]))
    x = x.astype(np.float32)
    y = probe.run("bloom", x)
    encoded, decoded = y[:, 0].astype(np.float64), y[:, 1].astype(np.float64)
    np.testing.assert_allclose(encoded, (x.astype(np.float64) / 128.0) ** 0.25, atol=2e-6)
    assert np.all((encoded >= 0.0) & (encoded <= 1.0))
    np.testing.assert_allclose(decoded, x, rtol=0.0, atol=1e-3)
    np.testing.assert_allclose(y[:, 2], x, rtol=0.0, atol=1e-3)
    # Above the range the code saturates at 1 (decoding to 128) instead of overflowing the target.
    top = probe.run("bloom", np.array([500.0, np.inf], np.float32))
    assert list(top[:, 0]) == pytest.approx([1.0, 1.0]) and list(top[:, 1]) == pytest.approx([128.0, 128.0])


SCREENS = [("96x54", (96, 54)), ("320x180", (320, 180)), ("1280x720", (1280, 720)),
           ("1920x1080", (1920, 1080)), ("ultrawide-3440x1440", (3440, 1440))]


@pytest.mark.gl
@pytest.mark.parametrize("size", [c[1] for c in SCREENS], ids=[c[0] for c in SCREENS])
def test_bloom_tiles_are_mip_sized_disjoint_and_on_screen(probe, size):
    w, h = size
    x = np.array([[t, w, h, 0.0] for t in range(7)], np.float32)
    rects = probe.run("tile_rect", x).astype(np.float64)
    for t, (rx, ry, rw, rh) in enumerate(rects):
        lod = t + 2
        assert (rw, rh) == (max(1, w >> lod), max(1, h >> lod)), f"tile {t} is not mip level {lod}'s size"
        assert rx >= 2 and ry >= 2 and rx + rw + 2 <= w and ry + rh + 2 <= h, f"tile {t} leaves the screen"
    for i in range(7):
        for j in range(i + 1, 7):
            a, b = rects[i], rects[j]
            # At least the padding (2 pixels each side) between any two tiles.
            gap_x = max(b[0] - (a[0] + a[2]), a[0] - (b[0] + b[2]))
            gap_y = max(b[1] - (a[1] + a[3]), a[1] - (b[1] + b[3]))
            assert max(gap_x, gap_y) >= 4, f"tiles {i} and {j} touch"


# -- water lighting and fog -------------------------------------------------------------------------


@pytest.mark.gl
def test_glints_are_finite_and_non_negative_at_every_angle(probe):
    grid = np.linspace(0.0, np.pi / 2, 46)
    view, light, azimuth = np.meshgrid(grid, grid, np.linspace(0.0, np.pi, 7), indexing="ij")
    x = np.stack([view.ravel(), light.ravel(), azimuth.ravel(), np.zeros(view.size)], axis=1)
    y = probe.run("glint", x)[:, :3]
    assert np.all(np.isfinite(y)) and y.min() >= 0.0
    # The mirror direction (light = view, opposite azimuth) is the brightest point of a glint.
    mirror = probe.run("glint", [[0.6, 0.6, np.pi, 0.0], [0.6, 0.6, 0.0, 0.0], [0.6, 0.9, np.pi, 0.0]])[:, 0]
    assert mirror[0] > mirror[1] and mirror[0] > mirror[2]
    # Light below the horizon of the surface gives nothing.
    assert probe.run("glint", [[0.3, 1.7, np.pi, 0.0]])[0, 0] == 0.0


@pytest.mark.gl
def test_underwater_fog_takes_red_first(probe):
    d = np.array([0.0, 1.0, 4.0, 16.0, 64.0, 1e6, np.inf], np.float32)
    y = probe.run("underwater", d)[:, :3].astype(np.float64)
    assert np.all(np.isfinite(y)) and y.min() >= 0.0 and y.max() <= 1.0
    assert list(y[0]) == [1.0, 1.0, 1.0]
    assert np.all(y[1:5, 0] < y[1:5, 1]) and np.all(y[1:5, 1] < y[1:5, 2])
    assert np.all(np.diff(y, axis=0) <= 0.0)
    # Squared-exponential: exp(-(k d)^2) per channel, k from the library times the density option.
    fog = (PACK / "shaders/lib/fog.glsl").read_text(encoding="utf-8")
    k = re.search(r"UNDERWATER_EXTINCTION = vec3\(([^)]*)\)", fog).group(1)
    k = np.array([float(v) for v in k.split(",")]) * probe.number("UNDERWATER_FOG_DENSITY")
    np.testing.assert_allclose(y[:5], np.exp(-(k[None, :] * d[:5, None].astype(np.float64)) ** 2), rtol=1e-5)


@pytest.mark.gl
def test_underwater_distortion_is_small_and_pins_the_border(probe):
    uv = np.linspace(0.0, 1.0, 41)
    u, v = np.meshgrid(uv, uv)
    t = np.full(u.size, 1234.5)
    x = np.stack([u.ravel(), v.ravel(), t, np.zeros(u.size)], axis=1).astype(np.float32)
    y = probe.run("distort", x)[:, :2]
    shift = np.abs(y - x[:, :2])
    assert shift.max() < 0.01 and shift.max() > 1e-4
    border = (x[:, 0] == 0.0) | (x[:, 0] == 1.0) | (x[:, 1] == 0.0) | (x[:, 1] == 1.0)
    assert np.all(shift[border] == 0.0)


# -- rainbow and light shafts ----------------------------------------------------------------------


def _sun_uniforms(height: float, rain: float) -> dict:
    """Engine uniforms for a sun at elevation sine ``height`` in the view's x-y plane (up = +y)."""
    e = np.arcsin(height)
    sun = (100.0 * np.cos(e), 100.0 * np.sin(e), 0.0)
    return {"sunPosition": sun, "moonPosition": tuple(-c for c in sun), "shadowLightPosition": sun,
            "upPosition": (0.0, 100.0, 0.0), "rainStrength": rain, "wetness": rain, "moonPhase": 0}


def _around_antisolar(height: float, angles_deg: np.ndarray, roll_deg: float = 60.0) -> np.ndarray:
    """View directions at ``angles_deg`` from the anti-solar point, all on one side of it."""
    e = np.arcsin(height)
    anti = -np.array([np.cos(e), np.sin(e), 0.0])
    # A unit vector perpendicular to the anti-solar direction, turned by `roll` around it.
    side = np.cross(anti, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, anti)
    r = np.radians(roll_deg)
    off = np.cos(r) * up + np.sin(r) * side
    a = np.radians(angles_deg)[:, None]
    dirs = np.cos(a) * anti[None, :] + np.sin(a) * off[None, :]
    return np.concatenate([dirs, np.zeros((len(dirs), 1))], axis=1).astype(np.float32)


@pytest.mark.gl
def test_rainbow_is_an_arc_around_the_antisolar_point(probe):
    angles = np.linspace(20.0, 60.0, 401)
    y = probe.run("rainbow", _around_antisolar(0.18, angles), _sun_uniforms(0.18, 1.0))
    brightness = y[:, :3].sum(axis=1)
    assert np.all(np.isfinite(y)) and y[:, :3].min() >= 0.0
    peak = angles[np.argmax(brightness)]
    assert 40.0 <= peak <= 43.0, peak
    assert brightness[angles < 36.0].max() < 1e-3 * brightness.max()
    assert brightness[angles > 47.0].max() < 1e-3 * brightness.max()
    # Red on the outside of the bow, blue-violet on the inside.
    outer = y[np.argmin(np.abs(angles - (peak + 1.2))), :3]
    inner = y[np.argmin(np.abs(angles - (peak - 1.2))), :3]
    assert outer[0] > outer[2] and inner[2] > inner[0], (outer, inner)
    # The same angle all around the anti-solar point gives the same colour: a circle, not a blob.
    sun = _sun_uniforms(0.18, 1.0)
    ring = [probe.run("rainbow", _around_antisolar(0.18, np.array([peak]), roll), sun)[0, :3]
            for roll in (0.0, 45.0, 90.0)]
    np.testing.assert_allclose(ring[0], ring[1], rtol=1e-3, atol=1e-6)
    np.testing.assert_allclose(ring[0], ring[2], rtol=1e-3, atol=1e-6)


RAINBOW_ABSENT = [
    ("no-rain", 0.18, 0.0),
    ("noon-rain", 0.95, 1.0),
    ("sun-on-horizon", 0.02, 1.0),
    ("night-rain", -0.5, 1.0),
]


@pytest.mark.gl
@pytest.mark.parametrize("height, rain", [c[1:] for c in RAINBOW_ABSENT], ids=[c[0] for c in RAINBOW_ABSENT])
def test_rainbow_needs_rain_and_a_low_sun(probe, height, rain):
    dirs = _around_antisolar(height, np.linspace(30.0, 50.0, 81))
    y = probe.run("rainbow", dirs, _sun_uniforms(height, rain))
    assert np.all(y == 0.0)


@pytest.mark.gl
def test_light_shafts_favour_the_light_direction(probe):
    v_dot_l = np.linspace(-1.0, 1.0, 201).astype(np.float32)
    phase = probe.run("vl_phase", v_dot_l)[:, 0]
    assert np.all(np.isfinite(phase)) and phase.min() >= 0.0 and phase[0] == 0.0
    assert np.diff(phase).min() >= 0.0
    assert phase[-1] > 20.0 * phase[0]


# -- end to end: the water effects act on water and nowhere else -----------------------------------

LAKE_SCENE = """
name: lake
camera: {position: [64.5, 66.0, 62.5], yaw: 0, pitch: 14}
time_ticks: 6000
size: [64, 36]
world: {seed: 1, size_chunks: 8, sea_level: 62}
"""

# Cheap passes elsewhere (one shadow tap, no SSAO), and nothing that spreads a change across the
# screen: bloom blurs the whole frame, and light shafts do not depend on water at all.
ABLATION_BASE = {"BLOOM": "false", "SSAO": "false", "SHADOW_PCF_SAMPLES": "1", "VOLUMETRIC_LIGHT": "false",
                 "RAINBOW": "false"}
WATER_EFFECTS_OFF = {"WATER_REFLECTIONS": "false", "WATER_GLINTS": "false", "REFRACTION": "false"}


@pytest.mark.gl
def test_reflections_and_refraction_change_only_water_pixels(gl, tmp_path):
    from enigma_runtime.mesh import build_scene_meshes
    from enigma_runtime.pipeline import Pipeline, material_lookup
    from enigma_runtime.scene import parse_scene

    scene = parse_scene(LAKE_SCENE, "lake.yaml")
    runs = {}
    meshes = None
    for name, defines in (("on", ABLATION_BASE), ("off", {**ABLATION_BASE, **WATER_EFFECTS_OFF})):
        out = tmp_path / name
        result = build_pack(PACK, out, Selection(defines=defines, use_selection_file=False))
        assert result.ok, [d.concise() for d in result.errors]
        manifest = load(out)
        if meshes is None:
            spr = float(manifest["settings"].get("sunPathRotation", 0.0) or 0.0)
            meshes = build_scene_meshes(scene, material_lookup(manifest["materials"]), sun_path_rotation=spr)
        pipe = Pipeline.from_manifest(manifest, out, gl, (64, 36))
        try:
            image = pipe.render(scene, meshes=meshes)
            water = pipe.read_target("colortex5")[..., 3] > 0.5
            # Glass and ice in front of water show the water through them.
            pane = np.rint(pipe.read_target("colortex2")[..., 3]) == 4.0
            runs[name] = (image, water, pane)
        finally:
            pipe.release()
    (on, water, pane), (off, _, _) = runs["on"], runs["off"]
    changed = np.any(on != off, axis=2)
    assert water.sum() > 200, "the scene should look at the lake"
    assert not np.any(changed & ~(water | pane)), np.argwhere(changed & ~(water | pane))[:10]
    # And the effects do act: most of the lake looks different with them.
    assert changed[water].mean() > 0.5
