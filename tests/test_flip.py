"""LDR-FLIP (enigma_pack.app.flip): its properties, and its agreement with NVIDIA's reference
implementation (the ``flip-evaluator`` package, a test-only dependency) where that is installed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from enigma_pack.app import flip
from enigma_pack.app.flip import DEFAULT_PPD, flip_heat_map, flip_map, flip_mean

H, W = 72, 112


def _u8(a) -> np.ndarray:
    return np.clip(np.rint(np.asarray(a, dtype=np.float64)), 0, 255).astype(np.uint8)


def _gradient(h: int = H, w: int = W) -> np.ndarray:
    """A smooth, rendered-looking image: colour ramps with soft sinusoidal shading."""
    y, x = np.mgrid[:h, :w].astype(np.float64)
    return _u8(np.stack([x * 255 / w, y * 255 / h, 128 + 60 * np.sin(x / 9.0) * np.cos(y / 7.0)], -1))


def _checker(h: int = H, w: int = W, size: int = 8) -> np.ndarray:
    y, x = np.mgrid[:h, :w]
    return _u8(((x // size + y // size) % 2 * 255)[..., None].repeat(3, 2))


def _box_blur(img: np.ndarray, passes: int = 2) -> np.ndarray:
    f = img.astype(np.float64)
    for _ in range(passes):
        for axis in (0, 1):
            f = (np.roll(f, 1, axis) + f + np.roll(f, -1, axis)) / 3
    return _u8(f)


def _shifted(img: np.ndarray, delta) -> np.ndarray:
    return _u8(img.astype(np.float64) + np.asarray(delta, dtype=np.float64))


def _edge(column: int, h: int = H, w: int = W) -> np.ndarray:
    img = np.full((h, w, 3), 64, np.uint8)
    img[:, column:] = 192
    return img


def _ramp(offset: int, h: int = H, w: int = W) -> np.ndarray:
    """64 → 192 across the width, moved right by ``offset`` pixels."""
    v = 64 + (np.arange(w) - offset) * 128.0 / w
    return np.repeat(_u8(v)[None, :, None], h, 0).repeat(3, 2)


def test_default_ppd_is_the_papers_viewing_setup():
    # 0.7 m from a 0.7 m wide monitor of 3840 pixels.
    assert DEFAULT_PPD == 67.0
    assert DEFAULT_PPD == pytest.approx(0.7 * (3840 / 0.7) * math.pi / 180, abs=0.05)


def test_identical_images_give_zero_everywhere():
    for img in (_gradient(), _checker(), np.random.default_rng(0).integers(0, 256, (H, W, 3), np.uint8)):
        err = flip_map(img, img.copy())
        assert err.shape == (H, W) and err.dtype == np.float32
        assert np.all(err == 0.0)
        assert flip_mean(img, img) == 0.0


def test_inverse_image_scores_high():
    img = _gradient()
    assert flip_mean(img, 255 - img) > 0.5


def test_error_grows_with_a_uniform_colour_shift():
    img = _gradient()
    means = [flip_mean(img, _shifted(img, d)) for d in (5, 20, 60)]
    assert 0.0 < means[0] < means[1] < means[2]


def test_map_shape_dtype_and_range():
    rng = np.random.default_rng(1)
    ref = rng.integers(0, 256, (37, 53, 3), np.uint8)
    test = rng.integers(0, 256, (37, 53, 3), np.uint8)
    err = flip_map(ref, test)
    assert err.shape == (37, 53) and err.dtype == np.float32
    assert err.min() >= 0.0 and err.max() <= 1.0
    assert err.max() > 0.5  # unrelated noise is clearly visible
    assert flip_mean(ref, test) == pytest.approx(float(err.mean()), rel=1e-6)


def test_alpha_is_ignored():
    img = _gradient()
    other = _shifted(img, (10, 0, -10))
    alpha_a = np.concatenate([img, np.full((H, W, 1), 255, np.uint8)], -1)
    alpha_b = np.concatenate([other, np.zeros((H, W, 1), np.uint8)], -1)
    assert np.array_equal(flip_map(alpha_a, alpha_b), flip_map(img, other))


def test_bad_inputs_are_refused():
    img = _gradient()
    with pytest.raises(ValueError):
        flip_map(img, img[:-1])
    with pytest.raises(ValueError):
        flip_map(img.astype(np.float32), img)
    with pytest.raises(ValueError):
        flip_map(img[..., :2], img[..., :2])


def test_pixel_noise_is_less_visible_from_further_away():
    img = _gradient()
    noisy = _shifted(img, np.random.default_rng(2).integers(-30, 31, img.shape))
    assert flip_mean(img, noisy, ppd=20.0) > flip_mean(img, noisy, ppd=DEFAULT_PPD) > flip_mean(
        img, noisy, ppd=150.0)


def test_a_sharp_edge_shift_peaks_higher_than_the_same_shift_spread_as_a_gradient():
    # Moving a 64|192 edge by one pixel changes one column by 128; moving a 64→192 ramp by one pixel
    # changes every column by about 128 / W: the same total change, spread out.
    edge = flip_map(_edge(W // 2), _edge(W // 2 + 1))
    ramp = flip_map(_ramp(0), _ramp(1))
    assert edge.max() > 0.4
    assert edge.max() > 5 * ramp.max()


def test_the_feature_pipeline_raises_the_error_at_a_moved_edge(monkeypatch):
    ref, test = _edge(W // 2), _edge(W // 2 + 1)
    full = flip_map(ref, test)
    # Without edge and point responses ΔEf is 0 and ΔE falls back to the colour difference ΔEc.
    monkeypatch.setattr(flip, "_feature_magnitudes",
                        lambda lum, ppd: (np.zeros_like(lum.swapaxes(-1, -2)),) * 2)
    colour_only = flip_map(ref, test)
    assert np.all(full >= colour_only - 1e-6)
    assert full.max() > colour_only.max() + 0.05
    assert full.mean() > colour_only.mean() * 1.2


def test_heat_map_is_dark_at_zero_and_bright_at_one():
    zero = flip_heat_map(np.zeros((4, 5), np.float32))
    one = flip_heat_map(np.ones((4, 5), np.float32))
    for hm in (zero, one):
        assert hm.shape == (4, 5, 3) and hm.dtype == np.uint8
    assert zero.max() <= 16
    assert one[..., 0].min() >= 220 and one[..., 1].min() >= 220  # pale yellow
    # Out-of-range values are clamped.
    assert np.array_equal(flip_heat_map(np.array([[-1.0, 2.0]])), flip_heat_map(np.array([[0.0, 1.0]])))


def test_heat_map_brightness_rises_with_the_error():
    ramp = flip_heat_map(np.linspace(0.0, 1.0, 256)[None, :])[0].astype(np.float64)
    luminance = ramp @ np.array([0.2126, 0.7152, 0.0722])
    assert np.all(np.diff(luminance) >= 0)
    assert luminance[-1] - luminance[0] > 200


def _pairs():
    rng = np.random.default_rng(7)
    grad, check = _gradient(), _checker()
    return {
        "noise": (grad, _shifted(grad, rng.integers(-30, 31, grad.shape))),
        "checker-blur": (check, _box_blur(check)),
        "colour-shift": (grad, _shifted(grad, (20, -10, 35))),
        "banding": (grad, grad // 16 * 16),
        "edge-shift": (_edge(W // 2), _edge(W // 2 + 1)),
        "random": (rng.integers(0, 256, (H, W, 3), np.uint8), rng.integers(0, 256, (H, W, 3), np.uint8)),
    }


@pytest.mark.parametrize("ppd", [DEFAULT_PPD, 30.0])
@pytest.mark.parametrize("name", list(_pairs()))
def test_agrees_with_the_reference_implementation(name, ppd):
    fe = pytest.importorskip("flip_evaluator")
    ref, test = _pairs()[name]
    # LDR mode takes sRGB values in [0, 1] and returns (error map, mean, parameters).
    their_map, their_mean, _ = fe.evaluate(ref / 255.0, test / 255.0, "LDR", inputsRGB=True,
                                           applyMagma=False, parameters={"ppd": ppd})
    their_map = np.squeeze(np.asarray(their_map, dtype=np.float64))
    ours = flip_map(ref, test, ppd=ppd).astype(np.float64)
    assert their_map.shape == ours.shape
    assert abs(ours.mean() - their_mean) <= 1e-3
    assert np.abs(ours - their_map).max() <= 5e-3
    assert np.corrcoef(ours.ravel(), their_map.ravel())[0, 1] > 0.999
