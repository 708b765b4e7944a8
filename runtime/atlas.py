"""Generate the procedural block atlas (RGBA tiles with extruded borders) and map tile indices to UVs.

Layout: a fixed grid of :data:`GRID_COLUMNS` × :data:`GRID_ROWS` cells. Each cell is twice the tile
size: the tile sits in the middle and a border of half a tile on every side repeats the tile's edge
texels. Cells are powers of two and aligned, so every mipmap level down to one texel per tile
averages texels of one tile only: mipmapping and linear filtering never bleed a neighbour in.

UV convention: ``u`` runs left to right, ``v`` runs from the **first row** of the array downwards,
which is how the array lands in a texture uploaded row by row
(``ctx.texture((w, h), 4, atlas.tobytes())``). The top of a block face uses the tile's top row.

Because the grid is fixed, :func:`tile_uv` does not depend on the tile size passed to
:func:`block_atlas`.

Textures are generated from fixed seeds, independent of any world seed, so goldens stay stable.
Grayscale tiles (grass top, leaves, short grass, water) are meant to be multiplied by the vertex
colour (biome tint), as the game does.
"""

from __future__ import annotations

import functools
from typing import Callable

import numpy as np

__all__ = [
    "GRID_COLUMNS",
    "GRID_ROWS",
    "TILES",
    "TILE_NAMES",
    "TORCH_STICK",
    "block_atlas",
    "mip_chain",
    "tile_uv",
    "tile_uv_table",
]

#: Tile names in index order; a tile's index is its position here.
TILE_NAMES: tuple[str, ...] = (
    "stone",
    "dirt",
    "grass_block_top",
    "grass_block_side",
    "sand",
    "gravel",
    "bedrock",
    "water",
    "oak_log",
    "oak_log_top",
    "oak_leaves",
    "glass",
    "ice",
    "glowstone",
    "torch",
    "short_grass",
    "sun",
    "moon",
    "rain",
    "cloud",
    "white",
)

#: Tile name -> index.
TILES: dict[str, int] = {name: i for i, name in enumerate(TILE_NAMES)}

GRID_COLUMNS = 8
GRID_ROWS = 4

assert len(TILE_NAMES) <= GRID_COLUMNS * GRID_ROWS


def tile_uv(tile_index: int) -> tuple[float, float, float, float]:
    """Return the UV rectangle of a tile's inner texels (borders excluded).

    Args:
        tile_index: Index into :data:`TILE_NAMES`.

    Returns:
        ``(u0, v0, u1, v1)`` with ``v0`` at the tile's top row.

    Raises:
        IndexError: For an index outside the grid (a bug in the caller).

    Examples:
        >>> tile_uv(0)
        (0.03125, 0.0625, 0.09375, 0.1875)
    """
    if not 0 <= tile_index < GRID_COLUMNS * GRID_ROWS:
        raise IndexError(f"tile index {tile_index} is outside the {GRID_COLUMNS}x{GRID_ROWS} atlas grid")
    col, row = tile_index % GRID_COLUMNS, tile_index // GRID_COLUMNS
    return (
        (col + 0.25) / GRID_COLUMNS,
        (row + 0.25) / GRID_ROWS,
        (col + 0.75) / GRID_COLUMNS,
        (row + 0.75) / GRID_ROWS,
    )


@functools.lru_cache(maxsize=1)
def tile_uv_table() -> np.ndarray:
    """Return every tile's :func:`tile_uv` rectangle as a read-only ``(tiles, 4)`` float32 array."""
    table = np.array([tile_uv(i) for i in range(GRID_COLUMNS * GRID_ROWS)], dtype=np.float32)
    table.flags.writeable = False
    return table


def mip_chain(image: np.ndarray) -> list[np.ndarray]:
    """Levels 1… of an RGBA8 image whose sides are powers of two, down to one texel.

    Each level averages pairs of texels along x, then pairs of those along y, rounding halves up
    each time: texel for texel what ``glGenerateMipmap`` gives on llvmpipe (``tests/test_precompile.py``
    compares the two), made on the CPU so the atlas needs no blit shader compiled at its upload.

    Raises:
        ValueError: A side is not a power of two (a bug in the caller: the atlas's always are).
    """
    level = np.asarray(image, dtype=np.uint16)
    h, w = level.shape[:2]
    if h & (h - 1) or w & (w - 1):
        raise ValueError(f"mip_chain needs power-of-two sides, got {w}x{h}")
    out = []
    while level.shape[0] > 1 or level.shape[1] > 1:
        if level.shape[1] > 1:
            level = (level[:, 0::2] + level[:, 1::2] + 1) >> 1
        if level.shape[0] > 1:
            level = (level[0::2] + level[1::2] + 1) >> 1
        out.append(level.astype(np.uint8))
    return out


@functools.lru_cache(maxsize=4)
def block_atlas(tile: int = 16) -> np.ndarray:
    """Build the block atlas.

    Args:
        tile: Tile edge in texels; a power of two from 4 to 256.

    Returns:
        A read-only ``(GRID_ROWS * 2 * tile, GRID_COLUMNS * 2 * tile, 4)`` uint8 RGBA array, first row
        at the top. Unused cells are transparent black.

    Raises:
        ValueError: For a tile size that is not a power of two in range (a bug in the caller).
    """
    if tile < 4 or tile > 256 or tile & (tile - 1):
        raise ValueError(f"atlas tile size must be a power of two from 4 to 256, got {tile}")
    pad = tile // 2
    cell = 2 * tile
    atlas = np.zeros((GRID_ROWS * cell, GRID_COLUMNS * cell, 4), dtype=np.uint8)
    for index, name in enumerate(TILE_NAMES):
        rng = np.random.default_rng(0xA71A5 + index)
        rgba = _PAINTERS[name](tile, rng)
        texels = np.clip(np.rint(rgba * 255.0), 0, 255).astype(np.uint8)
        col, row = index % GRID_COLUMNS, index // GRID_COLUMNS
        atlas[row * cell : (row + 1) * cell, col * cell : (col + 1) * cell] = np.pad(
            texels, ((pad, pad), (pad, pad), (0, 0)), mode="edge"
        )
    atlas.flags.writeable = False
    return atlas


# ------------------------------------------------------------------------------------------------
# Painters: (tile size, rng) -> float RGBA in 0..1, shape (n, n, 4). Coordinates are normalised to
# the tile so every size draws the same picture.
# ------------------------------------------------------------------------------------------------


def _grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Texel-centre coordinates in 0..1: (x to the right, y downwards)."""
    t = (np.arange(n) + 0.5) / n
    return np.meshgrid(t, t, indexing="xy")


def _blocky(n: int, rng: np.random.Generator, cells: int = 16) -> np.ndarray:
    """Per-texel noise at a fixed 16-texel design resolution, upscaled for larger tiles."""
    coarse = rng.random((cells, cells))
    reps = max(n // cells, 1)
    fine = np.kron(coarse, np.ones((reps, reps)))
    if fine.shape[0] != n:  # tiles smaller than the design resolution subsample it
        step = cells // n
        fine = coarse[::step, ::step]
    return fine


def _rgba(rgb: np.ndarray, alpha: np.ndarray | float = 1.0) -> np.ndarray:
    n = rgb.shape[0]
    out = np.empty((n, n, 4))
    out[..., :3] = rgb
    out[..., 3] = alpha
    return out


def _shade(base: tuple[float, float, float], value: np.ndarray) -> np.ndarray:
    return np.asarray(base)[None, None, :] * value[..., None]


def _stone(n, rng):
    v = 0.82 + 0.22 * _blocky(n, rng)
    streak = _blocky(n, rng) > 0.88
    v = np.where(streak, v * 0.78, v)
    return _rgba(_shade((0.50, 0.50, 0.50), v))


def _dirt(n, rng):
    v = 0.78 + 0.3 * _blocky(n, rng)
    pebble = _blocky(n, rng) > 0.9
    rgb = _shade((0.53, 0.38, 0.26), v)
    rgb[pebble] = (0.42, 0.34, 0.28)
    return _rgba(rgb)


def _grass_top(n, rng):
    # Grayscale: the biome tint in the vertex colour turns it green.
    v = 0.72 + 0.28 * _blocky(n, rng)
    return _rgba(_shade((0.75, 0.75, 0.75), v))


def _grass_side(n, rng):
    rgb = _dirt(n, rng)[..., :3]
    x, y = _grid(n)
    fringe = 0.22 + 0.12 * np.sin(x * 37.0 + 1.3) * np.cos(x * 11.0)
    green = _shade((0.36, 0.60, 0.25), 0.8 + 0.25 * _blocky(n, rng))
    rgb = np.where((y < fringe)[..., None], green, rgb)
    return _rgba(rgb)


def _sand(n, rng):
    v = 0.9 + 0.12 * _blocky(n, rng)
    return _rgba(_shade((0.86, 0.81, 0.62), v))


def _gravel(n, rng):
    v = 0.6 + 0.5 * _blocky(n, rng)
    tone = _blocky(n, rng)
    rgb = _shade((0.52, 0.49, 0.47), v)
    rgb[tone > 0.8] *= np.array([1.05, 0.95, 0.9])
    return _rgba(rgb)


def _bedrock(n, rng):
    v = 0.25 + 0.6 * _blocky(n, rng) ** 2
    return _rgba(_shade((0.55, 0.55, 0.55), v))


def _water(n, rng):
    # Grayscale, tinted by the water colour; partly transparent like the game's texture.
    x, y = _grid(n)
    ripple = 0.5 + 0.5 * np.sin((x * 2.0 + y) * 2.0 * np.pi + 3.0 * _blocky(n, rng))
    v = 0.72 + 0.22 * ripple
    return _rgba(_shade((0.85, 0.85, 0.85), v), 0.72)


def _oak_log(n, rng):
    x, _ = _grid(n)
    grooves = 0.5 + 0.5 * np.cos(x * 2.0 * np.pi * 5.0 + 0.8)
    v = 0.7 + 0.18 * grooves + 0.14 * _blocky(n, rng)
    return _rgba(_shade((0.42, 0.33, 0.20), v))


def _oak_log_top(n, rng):
    x, y = _grid(n)
    r = np.hypot(x - 0.5, y - 0.5)
    rings = 0.5 + 0.5 * np.cos(r * 2.0 * np.pi * 4.5)
    rgb = _shade((0.70, 0.56, 0.34), 0.8 + 0.16 * rings + 0.06 * _blocky(n, rng))
    bark = np.maximum(abs(x - 0.5), abs(y - 0.5)) > 0.43
    rgb[bark] = _oak_log(n, rng)[..., :3][bark]
    return _rgba(rgb)


def _oak_leaves(n, rng):
    v = 0.55 + 0.45 * _blocky(n, rng)
    holes = _blocky(n, rng) < 0.22
    return _rgba(_shade((0.78, 0.78, 0.78), v), np.where(holes, 0.0, 1.0))


def _glass(n, rng):
    x, y = _grid(n)
    edge = np.maximum(abs(x - 0.5), abs(y - 0.5)) > 0.5 - 1.0 / 16.0
    streak = (abs((x - y) - 0.25) < 0.05) | (abs((x - y) + 0.3) < 0.035)
    alpha = np.where(edge, 0.9, np.where(streak, 0.45, 0.12))
    rgb = np.where(edge[..., None], np.array([0.80, 0.88, 0.92]), np.array([0.92, 0.97, 1.0]))
    return _rgba(rgb, alpha)


def _ice(n, rng):
    x, y = _grid(n)
    crack = abs(np.sin((x * 1.7 + y * 0.6) * 9.0) * np.cos((y - x * 0.4) * 7.0)) > 0.93
    v = 0.88 + 0.1 * _blocky(n, rng)
    rgb = _shade((0.62, 0.78, 0.98), v)
    rgb[crack] = (0.88, 0.95, 1.0)
    return _rgba(rgb, 0.75)


def _glowstone(n, rng):
    v = _blocky(n, rng)
    rgb = np.where(
        (v > 0.45)[..., None], np.array([1.0, 0.88, 0.55]), np.array([0.72, 0.52, 0.26])
    ) * (0.85 + 0.15 * _blocky(n, rng))[..., None]
    return _rgba(rgb)


#: The torch's stick occupies this part of its tile (x0, y0, x1, y1 in 0..1); the mesher maps the
#: torch's box faces onto it.
TORCH_STICK = (7.0 / 16.0, 6.0 / 16.0, 9.0 / 16.0, 1.0)


def _torch(n, rng):
    x, y = _grid(n)
    x0, y0, x1, y1 = TORCH_STICK
    stick = (x >= x0) & (x < x1) & (y >= y0)
    flame = stick & (y < y0 + 2.0 / 16.0)
    rgb = np.zeros((n, n, 3))
    rgb[stick] = (0.45, 0.32, 0.17)
    rgb[flame] = (1.0, 0.85, 0.35)
    return _rgba(rgb, np.where(stick, 1.0, 0.0))


def _short_grass(n, rng):
    x, y = _grid(n)
    blades = np.zeros((n, n), dtype=bool)
    for centre, height, lean in ((0.2, 0.55, 0.1), (0.42, 0.25, -0.08), (0.62, 0.4, 0.12), (0.82, 0.6, -0.1)):
        offset = centre + lean * (1.0 - y)
        blades |= (abs(x - offset) < 0.045 + 0.03 * y) & (y > height)
    v = 0.65 + 0.35 * _blocky(n, rng)
    return _rgba(_shade((0.8, 0.8, 0.8), v), np.where(blades, 1.0, 0.0))


def _sun(n, rng):
    # Like the game's sun texture: a small square disc in the middle of a large quad.
    x, y = _grid(n)
    d = np.maximum(abs(x - 0.5), abs(y - 0.5))
    core = d < 0.13
    glow = np.clip(1.0 - (d - 0.13) / 0.17, 0.0, 1.0)
    rgb = np.where(core[..., None], np.array([1.0, 1.0, 0.92]), np.array([1.0, 0.85, 0.45]))
    return _rgba(rgb, np.where(core, 1.0, glow * glow * 0.5))


def _moon(n, rng):
    x, y = _grid(n)
    d = np.maximum(abs(x - 0.5), abs(y - 0.5))
    disc = d < 0.25
    crater = _blocky(n, rng) > 0.75
    rgb = np.where(crater[..., None], np.array([0.62, 0.64, 0.7]), np.array([0.86, 0.88, 0.93]))
    return _rgba(rgb, np.where(disc, 1.0, 0.0))


def _rain(n, rng):
    # Two thin streaks per tile at random columns and heights; the mesh repeats the tile per block.
    x, y = _grid(n)
    column = np.floor(x * 16.0).astype(int)
    alpha = np.zeros((n, n))
    for col, start in zip(rng.choice(16, size=2, replace=False), rng.random(2)):
        alpha[(column == col) & (((y - start) % 1.0) < 0.3)] = 0.75
    return _rgba(np.broadcast_to(np.array([0.62, 0.70, 0.86]), (n, n, 3)).copy(), alpha)


def _cloud(n, rng):
    return _rgba(np.ones((n, n, 3)))


_PAINTERS: dict[str, Callable[[int, np.random.Generator], np.ndarray]] = {
    "stone": _stone,
    "dirt": _dirt,
    "grass_block_top": _grass_top,
    "grass_block_side": _grass_side,
    "sand": _sand,
    "gravel": _gravel,
    "bedrock": _bedrock,
    "water": _water,
    "oak_log": _oak_log,
    "oak_log_top": _oak_log_top,
    "oak_leaves": _oak_leaves,
    "glass": _glass,
    "ice": _ice,
    "glowstone": _glowstone,
    "torch": _torch,
    "short_grass": _short_grass,
    "sun": _sun,
    "moon": _moon,
    "rain": _rain,
    "cloud": _cloud,
    "white": _cloud,
}

assert set(_PAINTERS) == set(TILE_NAMES)
