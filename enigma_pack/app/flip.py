"""LDR-FLIP: two sRGB images turn into a per-pixel perceived difference in [0, 1], its mean, and a heat map.

It follows Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström and Fairchild, "FLIP: A Difference
Evaluator for Alternating Images" (HPG 2020), written anew in numpy from the paper's equations:

* Colour pipeline: sRGB → linear RGB → YCxCz opponent space (D65 white), each channel filtered with the
  paper's contrast sensitivity function (sums of Gaussians whose width in pixels grows with ``ppd``);
  back to linear RGB, clamped to the RGB cube, to CIE L*a*b* with the Hunt adjustment
  (a*, b* scaled by 0.01·L*); the HyAB distance raised to ``qc`` = 0.7 is remapped with ``pc`` = 0.4 and
  ``pt`` = 0.95 against the largest distance, the one between green and blue, giving ΔEc.
* Feature pipeline: the achromatic channel normalised to [0, 1] (the relative luminance, (Y + 16)/116 of
  YCxCz) is filtered with first (edges) and second (points) derivatives of a Gaussian of standard
  deviation 0.5·0.082·``ppd`` pixels; the larger of the edge and point magnitude differences over √2,
  raised to ``qf`` = 0.5, gives ΔEf.
* Per pixel, ΔE = ΔEc^(1 − ΔEf).

``ppd`` (pixels per degree of visual angle) defaults to 67, a 0.7 m wide 3840-pixel monitor seen from
0.7 m, as in the paper. Borders are replicated before filtering. Only numpy is needed.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DEFAULT_PPD", "flip_heat_map", "flip_map", "flip_mean"]

#: Pixels per degree: 0.7 m from a 0.7 m wide 3840-pixel monitor (the paper's default).
DEFAULT_PPD = 67.0

_QC, _PC, _PT = 0.7, 0.4, 0.95  # colour-difference exponent and remapping constants
_QF = 0.5  # feature-difference exponent
_W_FEATURE = 0.082  # feature width, degrees
# Contrast sensitivity (a1, b1, a2, b2) of the achromatic, red-green and blue-yellow channels.
_CSF = ((1.0, 0.0047, 0.0, 1e-5), (1.0, 0.0053, 0.0, 1e-5), (34.1, 0.04, 13.5, 0.025))

# Linear sRGB → XYZ (D65), its white, and YCxCz = _M_YCXCZ @ rgb - (16, 0, 0).
_M_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                   [0.2126729, 0.7151522, 0.0721750],
                   [0.0193339, 0.1191920, 0.9503041]])
_WHITE = _M_XYZ.sum(axis=1)
_M_REL = _M_XYZ / _WHITE[:, None]  # rgb → (X/Xn, Y/Yn, Z/Zn)
_M_YCXCZ = np.array([[0.0, 116.0, 0.0], [500.0, -500.0, 0.0], [0.0, 200.0, -200.0]]) @ _M_REL
_M_YCXCZ_INV = np.linalg.inv(_M_YCXCZ)

_c = np.arange(256) / 255.0
_SRGB_LUT = np.where(_c <= 0.04045, _c / 12.92, ((_c + 0.055) / 1.055) ** 2.4).astype(np.float32)
del _c

# Heat-map ramp: (position, (R, G, B)) stops, near black → purple → red → orange → pale yellow.
_RAMP = ((0.0, (2, 1, 8)), (0.25, (72, 16, 116)), (0.5, (170, 44, 118)), (0.75, (240, 110, 76)),
         (0.9, (253, 190, 110)), (1.0, (252, 250, 180)))


def _lab_hunt(rgb: np.ndarray) -> np.ndarray:
    """(3, ...) linear RGB in [0, 1] → (3, ...) Hunt-adjusted L*a*b* (L*, 0.01·L*·a*, 0.01·L*·b*)."""
    rel = np.tensordot(_M_REL.astype(rgb.dtype), rgb, axes=1)
    delta = 6.0 / 29.0
    f = np.where(rel > delta ** 3, rel ** (1.0 / 3.0), rel / (3 * delta * delta) + 4.0 / 29.0)
    lum = 116.0 * f[1] - 16.0
    return np.stack((lum, 5.0 * lum * (f[0] - f[1]), 2.0 * lum * (f[1] - f[2])))


def _hyab(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a[0] - b[0]) + np.hypot(a[1] - b[1], a[2] - b[2])


_CMAX = float(_hyab(_lab_hunt(np.array([0.0, 1.0, 0.0])), _lab_hunt(np.array([0.0, 0.0, 1.0]))) ** _QC)


def _rows(x: np.ndarray, taps: np.ndarray, block: int = 32) -> np.ndarray:
    """Valid correlation of ``x`` (..., R, C) with odd-length ``taps`` down its rows (axis -2).

    The rows are cut into overlapping bands of ``block`` + len(taps) - 1 rows and ``width`` columns,
    each multiplied by one banded matrix: a batched BLAS product instead of a Python loop over taps.
    The tiles are kept small enough that BLAS runs each on one thread (no thread start-up per tile).
    """
    k = len(taps)
    n = x.shape[-2] - k + 1
    width = max(32, (1 << 18) // (block * (block + k - 1)) // 8 * 8)
    nb, nc = -(-n // block), -(-x.shape[-1] // width)
    more_rows, more_cols = nb * block + k - 1 - x.shape[-2], nc * width - x.shape[-1]
    if more_rows > 0 or more_cols > 0:
        x = np.pad(x, [(0, 0)] * (x.ndim - 2) + [(0, max(more_rows, 0)), (0, more_cols)])
    s = x.strides
    tiles = np.lib.stride_tricks.as_strided(
        x, x.shape[:-2] + (nb, nc, block + k - 1, width),
        s[:-2] + (block * s[-2], width * s[-1], s[-2], s[-1]), writeable=False)
    band = np.zeros((block, block + k - 1), dtype=np.float32)
    for i in range(block):
        band[i, i:i + k] = taps
    out = np.empty(x.shape[:-2] + (nb * block, nc * width), dtype=np.float32)
    o = out.strides
    np.matmul(band, tiles, out=np.lib.stride_tricks.as_strided(
        out, out.shape[:-2] + (nb, nc, block, width), o[:-2] + (block * o[-2], width * o[-1], o[-2], o[-1])))
    return out[..., :n, :x.shape[-1] - more_cols]


def _separable(x: np.ndarray, down: np.ndarray, across: np.ndarray) -> np.ndarray:
    """Valid 2-D correlation of (..., H, W) ``x`` with the kernel down[y]·across[x], transposed: (..., W, H)."""
    return _rows(_rows(x, down).swapaxes(-1, -2), across)


def _gauss(radius: int, sigma: float) -> np.ndarray:
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    return np.exp(-x * x / (2.0 * sigma * sigma))


def _csf_filter(chan: np.ndarray, csf: tuple[float, float, float, float], ppd: float, radius: int):
    """Filter a (N, H, W) channel stack with a CSF (a unit-sum sum of separable 2-D Gaussians) → (N, W, H)."""
    p = np.pad(chan, ((0, 0), (radius, radius), (radius, radius)), mode="edge")
    parts = []
    for a, b in (csf[:2], csf[2:]):
        if a == 0.0:
            continue
        g = _gauss(radius, math.sqrt(b / (2.0 * math.pi ** 2)) * ppd)
        g = g[g > 1e-9 * g.max()]  # drop taps that cannot matter in float32
        cut = radius - len(g) // 2
        q = p[:, cut:p.shape[1] - cut, cut:p.shape[2] - cut]
        parts.append((a * math.sqrt(math.pi / b) * g.sum() ** 2, _separable(q, g / g.sum(), g / g.sum())))
    norm = sum(w for w, _ in parts)
    out = parts[0][1] * np.float32(parts[0][0] / norm)
    for w, img in parts[1:]:
        out += img * np.float32(w / norm)
    return out


def _feature_magnitudes(lum: np.ndarray, ppd: float) -> tuple[np.ndarray, np.ndarray]:
    """(N, H, W) normalised luminance → edge and point response magnitudes, each transposed (N, W, H)."""
    sigma = 0.5 * _W_FEATURE * ppd
    radius = math.ceil(3.0 * sigma)
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    g = _gauss(radius, sigma)

    def normalised(d: np.ndarray) -> np.ndarray:
        # The 2-D kernel d(x)·g(y) has its positive weights scaled to sum 1 and its negative ones to -1.
        pos, neg = d[d > 0].sum() * g.sum(), -d[d < 0].sum() * g.sum()
        return np.where(d > 0, d / pos, d / neg)

    p = np.pad(lum, ((0, 0), (radius, radius), (radius, radius)), mode="edge")
    smooth = _rows(p, g)  # blurred down, for the derivative across
    mags = []
    for d in (normalised(-x * g), normalised((x * x / (sigma * sigma) - 1.0) * g)):
        across = _rows(smooth.swapaxes(-1, -2), d)
        mags.append(np.hypot(across, _separable(p, d, g)))
    return mags[0], mags[1]


def _check(reference: np.ndarray, test: np.ndarray) -> None:
    for name, img in (("reference", reference), ("test", test)):
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] < 3:
            raise ValueError(f"{name} must be an (H, W, >=3) uint8 image, got {img.dtype} {img.shape}")
    if reference.shape[:2] != test.shape[:2]:
        raise ValueError(f"image sizes differ: {reference.shape[:2]} vs {test.shape[:2]}")


def flip_map(reference: np.ndarray, test: np.ndarray, ppd: float = DEFAULT_PPD) -> np.ndarray:
    """The (H, W) float32 LDR-FLIP error, in [0, 1], of ``test`` against ``reference`` (uint8 sRGB)."""
    _check(reference, test)
    # (3, 2, H, W): channel-major, the two images side by side so every filter runs once. YCxCz is
    # kept without its -16 offset on Y: the unit-sum filters commute with it.
    rgb = np.empty((3, 2) + reference.shape[:2], dtype=np.float32)
    for i, img in enumerate((reference, test)):
        for c in range(3):
            rgb[c, i] = _SRGB_LUT[img[..., c]]
    ycc = np.tensordot(_M_YCXCZ.astype(np.float32), rgb, axes=1)

    radius = math.ceil(3.0 * math.sqrt(max(max(c[1], c[3]) for c in _CSF) / (2 * math.pi ** 2)) * ppd)
    # From here on every plane is transposed, (W, H), as the separable filters leave it.
    filtered = np.stack([_csf_filter(ycc[i], _CSF[i], ppd, radius) for i in range(3)])
    lin = np.clip(np.tensordot(_M_YCXCZ_INV.astype(np.float32), filtered, axes=1), 0.0, 1.0)
    lab = _lab_hunt(lin)
    delta = _hyab(lab[:, 0], lab[:, 1]) ** np.float32(_QC)
    knee = _PC * _CMAX
    colour = np.where(delta < knee, delta * np.float32(_PT / knee),
                      np.float32(_PT) + (delta - np.float32(knee)) * np.float32((1.0 - _PT) / (_CMAX - knee)))

    edges, points = _feature_magnitudes(ycc[0] / np.float32(116.0), ppd)  # (Y + 16) / 116 in [0, 1]
    feature = np.sqrt(np.maximum(np.abs(edges[0] - edges[1]), np.abs(points[0] - points[1]))
                      * np.float32(math.sqrt(0.5)))  # ** qf, qf = 0.5
    return np.ascontiguousarray(np.clip(colour ** (1.0 - feature), 0.0, 1.0).T)


def flip_mean(reference: np.ndarray, test: np.ndarray, ppd: float = DEFAULT_PPD) -> float:
    """The mean LDR-FLIP error over the image (the number FLIP reports)."""
    return float(flip_map(reference, test, ppd).mean(dtype=np.float64))


def flip_heat_map(error: np.ndarray) -> np.ndarray:
    """(H, W) error in [0, 1] → (H, W, 3) uint8: near black at 0 through purple and orange to pale yellow."""
    e = np.clip(np.asarray(error, dtype=np.float32), 0.0, 1.0)
    pos = np.array([s[0] for s in _RAMP])
    cols = np.array([s[1] for s in _RAMP], dtype=np.float64)
    out = np.stack([np.interp(e, pos, cols[:, c]) for c in range(3)], axis=-1)
    return np.rint(out).astype(np.uint8)
