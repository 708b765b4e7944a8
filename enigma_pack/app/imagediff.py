"""The one golden-image metric: two RGB images turn into a per-pixel difference, its mean and the share
of pixels over a tolerance, a PSNR, and a heat map of where they differ.

Per pixel the difference is the largest absolute difference of the R, G and B channels (0..255; alpha
is ignored). Two images match when the mean over the image is at most ``Tolerance.mean`` and the share
of pixels above ``Tolerance.pixel`` is at most ``Tolerance.share``. ``enigma-pack check`` judges
goldens with it, ``enigma-pack bench`` measures profiles against their reference with it, and the
showcase golden tests use it too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .flip import flip_map

__all__ = ["HEAT_GAIN", "METRIC", "PIXEL_TOL", "Comparison", "Tolerance", "compare", "heat_map", "pixel_diff",
           "psnr"]

#: A pixel differs when its difference exceeds this much (0..255), unless a tolerance says otherwise.
PIXEL_TOL = 24
#: The metric, in words (``results.json`` and the golden sidecars carry it).
METRIC = "per-pixel max over R, G, B of |Δ| in 0..255; mean over the image, and share of pixels above `pixel`"
#: Gain of the difference heat map: a difference of 32 of 255 is already full scale.
HEAT_GAIN = 8


@dataclass(frozen=True, slots=True)
class Tolerance:
    """When a render matches its golden.

    Attributes:
        mean: Largest allowed mean of the per-pixel difference (0..255).
        pixel: A pixel "differs" when its difference exceeds this (0..255).
        share: Largest allowed share (0..1) of differing pixels.
        flip: Largest allowed mean LDR-FLIP error (0..1, :mod:`enigma_pack.app.flip`); None: FLIP is
            measured and reported but does not decide.
    """

    mean: float = 1.5
    pixel: int = PIXEL_TOL
    share: float = 0.01
    flip: float | None = None

    def to_json(self) -> dict:
        out = {"mean": self.mean, "pixel": self.pixel, "share": self.share}
        if self.flip is not None:
            out["flip"] = self.flip
        return out


@dataclass(frozen=True, slots=True)
class Comparison:
    """A render against its golden.

    Attributes:
        mean: Mean per-pixel difference (0..255).
        share: Share of pixels whose difference exceeds the tolerance's ``pixel``.
        max: Largest per-pixel difference.
        diff: ``(H, W)`` per-pixel difference, int16.
        ok: Within the tolerance.
        flip: Mean LDR-FLIP error, when measured (``compare(..., flip=True)`` or a FLIP tolerance).
        flip_map: ``(H, W)`` float32 per-pixel FLIP error, when measured.
    """

    mean: float
    share: float
    max: int
    diff: np.ndarray
    ok: bool
    flip: float | None = None
    flip_map: np.ndarray | None = None


def pixel_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The ``(H, W)`` int16 per-pixel difference of two ``(H, W, ≥3)`` uint8 images: the largest
    absolute difference of their R, G and B channels."""
    return np.abs(a[..., :3].astype(np.int16) - b[..., :3].astype(np.int16)).max(axis=2)


def compare(golden: np.ndarray, image: np.ndarray, tolerance: Tolerance = Tolerance(), flip: bool = False) -> Comparison:
    """Compare two ``(H, W, ≥3)`` uint8 images of the same size; with ``flip`` (or a tolerance that
    sets ``flip``) also their LDR-FLIP error, which then must be within ``tolerance.flip``.

    Examples:
        >>> a = np.zeros((2, 2, 3), np.uint8); b = a.copy(); b[0, 0] = (0, 30, 10)
        >>> c = compare(a, b); (c.mean, c.share, c.max, c.ok)
        (7.5, 0.25, 30, False)
    """
    diff = pixel_diff(golden, image)
    mean = float(diff.mean()) if diff.size else 0.0
    share = float((diff > tolerance.pixel).mean()) if diff.size else 0.0
    ok = mean <= tolerance.mean and share <= tolerance.share
    flip_error = error_map = None
    if (flip or tolerance.flip is not None) and diff.size:
        error_map = flip_map(golden, image)
        flip_error = float(error_map.mean())
        ok = ok and (tolerance.flip is None or flip_error <= tolerance.flip)
    return Comparison(mean, share, int(diff.max()) if diff.size else 0, diff, ok, flip_error, error_map)


def psnr(image: np.ndarray, reference: np.ndarray) -> float:
    """Peak signal-to-noise ratio of the RGB channels in dB (``inf`` when identical).

    Examples:
        >>> psnr(np.zeros((1, 1, 3), np.uint8), np.full((1, 1, 3), 255, np.uint8))
        0.0
    """
    d = image[..., :3].astype(np.int64) - reference[..., :3].astype(np.int64)
    mse = float((d * d).mean())
    return math.inf if mse == 0.0 else 10.0 * math.log10(255.0 ** 2 / mse)


def heat_map(diff: np.ndarray, gain: int = HEAT_GAIN) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 heat map of a per-pixel difference: black where equal, then red,
    yellow and white as the amplified difference grows; every non-zero difference is visible.

    Examples:
        >>> heat_map(np.array([[0, 1, 255]]))[0].tolist()
        [[0, 0, 0], [24, 0, 0], [255, 255, 255]]
    """
    t = np.clip(diff.astype(np.float64) * gain, 0.0, 255.0) / 255.0
    rgb = np.stack([np.clip(3.0 * t, 0, 1), np.clip(3.0 * t - 1.0, 0, 1), np.clip(3.0 * t - 2.0, 0, 1)], axis=-1)
    out = (rgb * 255.0 + 0.5).astype(np.uint8)
    # Rounding must not hide a difference of 1: such pixels get at least the first red step.
    out[(diff > 0) & ~out.any(axis=-1)] = (1, 0, 0)
    return out
