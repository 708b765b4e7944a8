"""Generate EnigmaDefault's `shaders/textures/cloud-water.png`: three tileable noise fields in one RGBA8 image.

    python packs/EnigmaDefault/tools/make_cloud_water.py [OUT.png]

Channels (every one tiles seamlessly, so shaders sample it with `wrap: repeat`):

* R: caustic ridges: 1 - (F2 - F1) of a periodic Worley (cellular) field, sharpened, so the light
  focused by a wavy surface shows as thin bright lines between darker cells. The shadow pass blends
  two frequencies of it drifting apart.
* G: four octaves of periodic value noise at a finer base scale: detail that erodes cloud edges.
* B: five octaves of periodic value noise: the cloud cover pattern. lib/clouds.glsl thresholds it
  with an 8th-power edge.
* A: 255 (unused; kept opaque so no loader premultiplies the colour).

The image is deterministic (fixed seeds, numpy only), so regenerating it reproduces the committed
file exactly; tests/test_enigma_textures.py checks that.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

SIZE = 256
OUT = Path(__file__).resolve().parent.parent / "shaders" / "textures" / "cloud-water.png"


def periodic_value_noise(size: int, cells: int, rng: np.random.Generator) -> np.ndarray:
    """Value noise on a `cells`×`cells` lattice that wraps, sampled on a `size`² grid, in [0, 1]."""
    lattice = rng.random((cells, cells))
    coord = np.arange(size) * (cells / size)
    i0 = np.floor(coord).astype(int)
    f = coord - i0
    u = f * f * f * (f * (f * 6 - 15) + 10)  # quintic fade: continuous second derivative
    i1 = (i0 + 1) % cells
    i0 %= cells
    a = lattice[np.ix_(i0, i0)]
    b = lattice[np.ix_(i0, i1)]
    c = lattice[np.ix_(i1, i0)]
    d = lattice[np.ix_(i1, i1)]
    uy, ux = u[:, None], u[None, :]
    return (a * (1 - ux) + b * ux) * (1 - uy) + (c * (1 - ux) + d * ux) * uy


def periodic_fbm(size: int, base_cells: int, octaves: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    total = np.zeros((size, size))
    weight, norm = 1.0, 0.0
    for octave in range(octaves):
        total += periodic_value_noise(size, base_cells << octave, rng) * weight
        norm += weight
        weight *= 0.5
    total /= norm
    # Stretch to the full range so the shader's thresholds mean the same share of the sky.
    lo, hi = np.percentile(total, [0.5, 99.5])
    return np.clip((total - lo) / (hi - lo), 0.0, 1.0)


def periodic_worley_ridges(size: int, cells: int, seed: int) -> np.ndarray:
    """1 - (F2 - F1) of one jittered feature point per cell, distances taken on the torus."""
    rng = np.random.default_rng(seed)
    pts = (np.stack(np.meshgrid(np.arange(cells), np.arange(cells), indexing="ij"), -1)
           + rng.random((cells, cells, 2))).reshape(-1, 2) / cells
    grid = (np.stack(np.meshgrid(np.arange(size), np.arange(size), indexing="ij"), -1) + 0.5) / size
    d = np.abs(grid[:, :, None, :] - pts[None, None, :, :])
    d = np.minimum(d, 1.0 - d)  # wrap-around distance
    dist = np.sqrt((d * d).sum(-1))
    part = np.partition(dist, 1, axis=-1)
    edge = (part[..., 1] - part[..., 0]) * cells  # ~0 on cell borders, ~0.5+ at centres
    return np.clip(1.0 - edge * 2.2, 0.0, 1.0) ** 3


def make() -> np.ndarray:
    rgba = np.empty((SIZE, SIZE, 4), dtype=np.uint8)
    channels = (
        periodic_worley_ridges(SIZE, 8, seed=11),
        periodic_fbm(SIZE, 8, 4, seed=23),
        periodic_fbm(SIZE, 4, 5, seed=37),
    )
    for i, channel in enumerate(channels):
        rgba[..., i] = np.round(channel * 255).astype(np.uint8)
    rgba[..., 3] = 255
    return rgba


def main(argv: list[str]) -> None:
    from PIL import Image

    out = Path(argv[1]) if len(argv) > 1 else OUT
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(make(), "RGBA").save(out, optimize=True)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
