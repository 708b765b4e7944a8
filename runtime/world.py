"""Generate the built-in voxel world (terrain, water, trees, glass, ice, lights, a cave) from settings.

The world is a dense ``(X, Y, Z)`` uint8 array of indices into :data:`BLOCKS`; block ``(x, y, z)``
fills ``[x, x+1] × [y, y+1] × [z, z+1]`` in world coordinates (+X east, +Y up, +Z south).

Everything is a pure function of :class:`~enigma_runtime.scene.WorldSettings`: the noise is our own
gradient noise driven by ``numpy.random.default_rng(seed)``, so the same settings give bit-identical
arrays on every machine. The layout is designed rather than left to chance, so every scene shows the
same kinds of things for any seed: a lake in the south-centre (water, sand shores, gravel floor, an
ice sheet), a hill in the north-west with a cave tunnelled into it (a chamber lit by glowstone,
torches along the tunnel), a glass house with a glowstone lamp by the lake, oak trees with leaves and
short grass on the meadows. :attr:`World.features` gives their positions.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from .atlas import TILES
from .scene import WorldSettings

__all__ = [
    "BLOCKS",
    "BLOCK_INDEX",
    "FACE_NAMES",
    "FACE_NORMALS",
    "BlockType",
    "World",
    "block_index",
    "generate_world",
    "gradient_noise",
    "light_levels",
]

#: Face order used by every per-face table: east (+X), west (-X), up (+Y), down (-Y), south (+Z), north (-Z).
FACE_NAMES = ("east", "west", "up", "down", "south", "north")
FACE_NORMALS = np.array(
    [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], dtype=np.int64
)

LAYERS = ("none", "solid", "cutout", "translucent")
SHAPES = ("none", "cube", "cross", "torch")
TINTS = ("none", "grass", "foliage", "water")


@dataclass(frozen=True, slots=True)
class BlockType:
    """One kind of block.

    Attributes:
        name: Namespaced id, ``minecraft:stone``.
        layer: Render layer: ``solid``, ``cutout``, ``translucent`` (``none`` for air).
        emission: Block light emitted, 0..15.
        tiles: Atlas tile index per face, in :data:`FACE_NAMES` order.
        shape: ``cube``, ``cross`` (two diagonal planes, like grass), ``torch`` (a thin post) or
            ``none`` (air).
        states: Block-state properties passed to the material-ID lookup, as sorted ``(key, value)``
            pairs.
        tint: Biome colour multiplied into the vertex colour: ``none``, ``grass``, ``foliage``, ``water``.
        tinted_faces: Faces the tint applies to (grass blocks tint only their top).
        opacity: How much light one block of it takes away: 15 stops light, 1 dims sky light (water,
            leaves, ice), 0 lets it through.
    """

    name: str
    layer: str
    emission: int = 0
    tiles: tuple[int, int, int, int, int, int] = (0, 0, 0, 0, 0, 0)
    shape: str = "cube"
    states: tuple[tuple[str, str], ...] = ()
    tint: str = "none"
    tinted_faces: tuple[bool, bool, bool, bool, bool, bool] = (True,) * 6
    opacity: int = 15

    @property
    def state_map(self) -> Mapping[str, str]:
        """:attr:`states` as a read-only mapping."""
        return MappingProxyType(dict(self.states))

    @property
    def is_opaque_cube(self) -> bool:
        """True when the block fills its cell and hides the faces of its neighbours."""
        return self.shape == "cube" and self.layer == "solid"


def _all(tile: str) -> tuple[int, int, int, int, int, int]:
    return (TILES[tile],) * 6


def _column(side: str, top: str, bottom: str) -> tuple[int, int, int, int, int, int]:
    s, t, b = TILES[side], TILES[top], TILES[bottom]
    return (s, s, t, b, s, s)


#: Every block the generator places; index 0 is air. ``World.blocks`` holds indices into this tuple.
BLOCKS: tuple[BlockType, ...] = (
    BlockType("minecraft:air", "none", shape="none", opacity=0),
    BlockType("minecraft:stone", "solid", tiles=_all("stone")),
    BlockType("minecraft:dirt", "solid", tiles=_all("dirt")),
    BlockType(
        "minecraft:grass_block",
        "solid",
        tiles=_column("grass_block_side", "grass_block_top", "dirt"),
        states=(("snowy", "false"),),
        tint="grass",
        tinted_faces=(False, False, True, False, False, False),
    ),
    BlockType("minecraft:sand", "solid", tiles=_all("sand")),
    BlockType("minecraft:gravel", "solid", tiles=_all("gravel")),
    BlockType("minecraft:bedrock", "solid", tiles=_all("bedrock")),
    BlockType(
        "minecraft:water",
        "translucent",
        tiles=_all("water"),
        states=(("level", "0"),),
        tint="water",
        opacity=1,
    ),
    BlockType(
        "minecraft:oak_log",
        "solid",
        tiles=_column("oak_log", "oak_log_top", "oak_log_top"),
        states=(("axis", "y"),),
    ),
    BlockType(
        "minecraft:oak_leaves",
        "cutout",
        tiles=_all("oak_leaves"),
        states=(("distance", "1"), ("persistent", "false"), ("waterlogged", "false")),
        tint="foliage",
        opacity=1,
    ),
    BlockType("minecraft:glass", "translucent", tiles=_all("glass"), opacity=0),
    BlockType("minecraft:ice", "translucent", tiles=_all("ice"), opacity=1),
    BlockType("minecraft:glowstone", "solid", emission=15, tiles=_all("glowstone")),
    BlockType("minecraft:torch", "cutout", emission=14, tiles=_all("torch"), shape="torch", opacity=0),
    BlockType(
        "minecraft:short_grass", "cutout", tiles=_all("short_grass"), shape="cross", tint="grass", opacity=0
    ),
)

#: Block name -> index into :data:`BLOCKS`.
BLOCK_INDEX: Mapping[str, int] = MappingProxyType({b.name: i for i, b in enumerate(BLOCKS)})


def block_index(name: str) -> int:
    """Index of a block by name; a bare name gets the ``minecraft:`` namespace.

    Raises:
        KeyError: For a block the world does not have.
    """
    return BLOCK_INDEX[name if ":" in name else f"minecraft:{name}"]


# Indices into BLOCKS, for the generator.
AIR, STONE, DIRT, GRASS, SAND, GRAVEL, BEDROCK, WATER = range(8)
LOG, LEAVES, GLASS, ICE, GLOWSTONE, TORCH, SHORT_GRASS = range(8, 15)
assert len(BLOCKS) == 15
assert BLOCKS[SHORT_GRASS].name == "minecraft:short_grass"

# Per-block lookup tables for vectorised code: index with a block array.
OPACITY = np.array([b.opacity for b in BLOCKS], dtype=np.uint8)
EMISSION = np.array([b.emission for b in BLOCKS], dtype=np.uint8)


@dataclass(frozen=True, slots=True, eq=False)
class World:
    """A generated (or hand-made) voxel world.

    Attributes:
        blocks: ``(X, Y, Z)`` uint8 indices into :data:`BLOCKS`.
        sea_level: Water surface height, for consumers that care (fog, eye-in-water).
        temperature: ``(X, Z)`` float32 0..1 driving the biome tint; ``None`` = uniform 0.5.
        heightmap: ``(X, Z)`` int, the ground height (cells below it are terrain); ``None`` when unknown.
        features: Named positions of the designed features (``lake``, ``cave_entrance``,
            ``cave_chamber``, ``glass_house``, ``hill``, ``spawn``), world block coordinates.
        settings: The settings it was generated from, ``None`` for a hand-made world.
    """

    blocks: np.ndarray
    sea_level: int = 62
    temperature: np.ndarray | None = None
    heightmap: np.ndarray | None = None
    features: Mapping[str, tuple[int, int, int]] = field(default_factory=dict)
    settings: WorldSettings | None = None

    @property
    def shape(self) -> tuple[int, int, int]:
        return tuple(self.blocks.shape)  # type: ignore[return-value]

    def block_at(self, position: tuple[float, float, float]) -> BlockType:
        """The block containing a world position; air outside the world."""
        idx = tuple(math.floor(c) for c in position)
        if all(0 <= i < n for i, n in zip(idx, self.blocks.shape)):
            return BLOCKS[int(self.blocks[idx])]
        return BLOCKS[AIR]

    def light_at(self, position: tuple[float, float, float]) -> tuple[int, int]:
        """``(block, sky)`` light level 0..15 of the cell containing a world position."""
        idx = tuple(math.floor(c) for c in position)
        if all(0 <= i < n for i, n in zip(idx, self.blocks.shape)):
            block, sky = light_levels(self)
            return int(block[idx]), int(sky[idx])
        return 0, 15


# ------------------------------------------------------------------------------------------------
# Noise
# ------------------------------------------------------------------------------------------------


def gradient_noise(x: np.ndarray, z: np.ndarray, seed: int) -> np.ndarray:
    """2D gradient (Perlin-style) noise in about -1..1, smooth, zero at lattice points.

    Args:
        x: Sample coordinates (any shape, broadcast with ``z``), lattice spacing 1.
        z: Sample coordinates.
        seed: Selects the gradient table; the same seed gives the same field.
    """
    rng = np.random.default_rng([seed & 0xFFFFFFFF, (seed >> 32) & 0xFFFFFFFF, 0x6E01])
    perm = rng.permutation(256).astype(np.int64)
    perm = np.concatenate([perm, perm])
    angles = rng.random(256) * 2.0 * np.pi
    grads = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    x = np.asarray(x, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    x, z = np.broadcast_arrays(x, z)
    x0, z0 = np.floor(x), np.floor(z)
    fx, fz = x - x0, z - z0
    xi, zi = x0.astype(np.int64) & 255, z0.astype(np.int64) & 255

    def corner(dx: int, dz: int) -> np.ndarray:
        g = grads[perm[perm[xi + dx] + ((zi + dz) & 255)]]
        return g[..., 0] * (fx - dx) + g[..., 1] * (fz - dz)

    u = fx * fx * fx * (fx * (fx * 6.0 - 15.0) + 10.0)
    v = fz * fz * fz * (fz * (fz * 6.0 - 15.0) + 10.0)
    top = corner(0, 0) + u * (corner(1, 0) - corner(0, 0))
    bottom = corner(0, 1) + u * (corner(1, 1) - corner(0, 1))
    return (top + v * (bottom - top)) * math.sqrt(2.0)


def _fbm(x: np.ndarray, z: np.ndarray, seed: int, octaves: int) -> np.ndarray:
    total = np.zeros(np.broadcast_shapes(np.shape(x), np.shape(z)))
    amplitude, frequency, norm = 1.0, 1.0, 0.0
    for octave in range(octaves):
        total += amplitude * gradient_noise(x * frequency, z * frequency, seed * 7919 + octave)
        norm += amplitude
        amplitude *= 0.5
        frequency *= 2.0
    return total / norm


def _smooth_bump(x: np.ndarray, z: np.ndarray, cx: float, cz: float, radius: float) -> np.ndarray:
    """1 at the centre falling smoothly to 0 at ``radius``."""
    d = np.clip(np.hypot(x - cx, z - cz) / radius, 0.0, 1.0)
    return (1.0 - d * d) ** 2


# ------------------------------------------------------------------------------------------------
# Generation
# ------------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=4)
def generate_world(settings: WorldSettings) -> World:
    """Generate the world for some settings.

    The result is cached and its arrays are read-only: copy ``blocks`` before editing it.

    Args:
        settings: World settings (seed, size, sea level, ...).

    Returns:
        The world; :attr:`World.features` names where the designed features are.
    """
    size = settings.size_chunks * 16
    height = settings.height
    sea = settings.sea_level
    rng = np.random.default_rng([settings.seed & 0xFFFFFFFF, (settings.seed >> 32) & 0xFFFFFFFF, 0x3D])

    coords = np.arange(size) + 0.5
    gx, gz = np.meshgrid(coords, coords, indexing="ij")  # (X, Z)

    # Designed layout, in fractions of the world size so any size keeps it.
    lake = (0.5 * size, 0.64 * size, 0.2 * size)
    hill = (0.26 * size, 0.3 * size, 0.2 * size)
    house = (int(0.62 * size), int(0.4 * size))

    rolling = _fbm(gx / 40.0, gz / 40.0, settings.seed, 4)
    detail = _fbm(gx / 11.0, gz / 11.0, settings.seed + 1, 2)
    ground = sea + 5.0 + 6.0 * rolling + 1.5 * detail
    ground += 16.0 * _smooth_bump(gx, gz, hill[0], hill[1], hill[2])
    basin = _smooth_bump(gx, gz, lake[0], lake[1], lake[2])
    ground -= 15.0 * basin
    heightmap = np.clip(np.rint(ground), 4, height - 24).astype(np.int64)

    # Flat pad for the glass house (5 × 5 with a one-block margin) at its surroundings' mean height.
    hx0, hz0 = house[0] - 3, house[1] - 3
    hx1, hz1 = min(house[0] + 4, size), min(house[1] + 4, size)
    hx0, hz0 = max(hx0, 0), max(hz0, 0)
    pad_height = sea + 2
    if hx1 > hx0 and hz1 > hz0:
        pad_height = int(max(round(float(heightmap[hx0:hx1, hz0:hz1].mean())), sea + 2))
    heightmap[hx0:hx1, hz0:hz1] = pad_height

    y = np.arange(height)[None, :, None]
    h = heightmap[:, None, :]
    blocks = np.zeros((size, height, size), dtype=np.uint8)
    blocks[y < h - 4] = STONE
    blocks[(y >= h - 4) & (y < h)] = DIRT
    top = y == h - 1
    beach = (heightmap <= sea + 1)[:, None, :]
    deep = (heightmap < sea - 4)[:, None, :]
    blocks[top & ~beach] = GRASS
    blocks[(y >= h - 3) & (y < h) & beach & ~deep] = SAND
    blocks[(y >= h - 2) & (y < h) & deep] = GRAVEL
    bedrock_noise = rng.random((size, 3, size))
    blocks[:, 0, :] = BEDROCK
    blocks[:, 1:3, :][bedrock_noise[:, 1:3, :] < np.array([0.5, 0.2])[None, :, None]] = BEDROCK

    water_cells = (y < sea) & (y >= h)
    blocks[water_cells] = WATER

    features: dict[str, tuple[int, int, int]] = {
        "lake": (int(lake[0]), sea, int(lake[1])),
        "hill": (int(hill[0]), int(heightmap[int(hill[0]), int(hill[1])]), int(hill[1])),
    }

    _freeze_lake(blocks, heightmap, sea, lake, features)
    _carve_cave(blocks, heightmap, sea, hill, size, rng, features)
    _build_glass_house(blocks, house, pad_height, size, height, features)
    _plant_trees(blocks, heightmap, sea, size, height, settings.tree_density, rng)
    _place_torches(blocks, heightmap, sea, size, height, lake, rng, features)
    _scatter_grass(blocks, heightmap, size, height, rng)

    temperature = (0.5 + 0.35 * _fbm(gx / 70.0, gz / 70.0, settings.seed + 2, 2)).astype(np.float32)
    spawn_x, spawn_z = int(0.5 * size), int(0.16 * size)
    features["spawn"] = (spawn_x, int(heightmap[spawn_x, spawn_z]), spawn_z)

    for array in (blocks, heightmap, temperature):
        array.flags.writeable = False
    return World(
        blocks=blocks,
        sea_level=sea,
        temperature=temperature,
        heightmap=heightmap,
        features=MappingProxyType(features),
        settings=settings,
    )


def _freeze_lake(blocks, heightmap, sea, lake, features) -> None:
    """Turn the surface water of a disc in the lake's west into ice."""
    if sea < 1:
        return
    size = blocks.shape[0]
    cx, cz, radius = lake[0] - 0.45 * lake[2], lake[1] - 0.15 * lake[2], max(0.4 * lake[2], 2.0)
    xs = np.arange(size) + 0.5
    disc = (xs[:, None] - cx) ** 2 + (xs[None, :] - cz) ** 2 < radius * radius
    surface = blocks[:, sea - 1, :] == WATER
    ice = disc & surface
    blocks[:, sea - 1, :][ice] = ICE
    if ice.any():
        ix, iz = np.argwhere(ice)[len(np.argwhere(ice)) // 2]
        features["ice"] = (int(ix), sea - 1, int(iz))


def _carve_cave(blocks, heightmap, sea, hill, size, rng, features) -> None:
    """Tunnel from the hill's eastern flank down into a chamber under its top; light it."""
    height = blocks.shape[1]
    hx, hz, hr = hill
    # Entrance: walk east from the hill top to where the flank has come down 9 blocks.
    top = heightmap[int(hx), int(hz)]
    ex = int(hx)
    while ex < size - 2 and heightmap[ex, int(hz)] > top - 9:
        ex += 1
    ez = int(hz)
    entrance_y = int(heightmap[ex, ez]) if ex < size else int(top)
    chamber = np.array([hx - 0.1 * hr, max(min(top - 14, entrance_y - 6), 6), hz + 0.05 * hr])
    start = np.array([ex + 1.5, entrance_y + 0.5, ez + 0.5])
    t = np.linspace(0.0, 1.0, 48)[:, None]
    wobble = rng.normal(0.0, 1.0, (3,))
    path = start + (chamber - start) * t
    path[:, 2] += 2.0 * wobble[2] * np.sin(t[:, 0] * np.pi)
    path[:, 1] += 1.5 * np.sin(t[:, 0] * np.pi * 2.0) * (1.0 - t[:, 0])
    radius = np.where(t[:, 0] > 0.85, 4.2, 2.1)

    lo = np.maximum(np.floor(path.min(axis=0) - 5).astype(int), 1)
    hi = np.minimum(np.ceil(path.max(axis=0) + 6).astype(int), (size, height - 1, size))
    if np.any(hi <= lo):
        return
    gx, gy, gz = np.meshgrid(*(np.arange(a, b) + 0.5 for a, b in zip(lo, hi)), indexing="ij")
    cells = np.stack([gx, gy, gz], axis=-1)
    inside = np.zeros(gx.shape, dtype=bool)
    for point, r in zip(path, radius):
        d2 = ((cells - point) ** 2).sum(axis=-1)
        inside |= d2 < r * r
    region = blocks[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
    column_top = heightmap[lo[0] : hi[0], lo[2] : hi[2]][:, None, :]
    y_cells = np.arange(lo[1], hi[1])[None, :, None]
    # Keep a roof of at least three blocks except at the mouth, and never open the cave into water.
    near_mouth = (np.abs(gx - start[0]) < 4.0) & (np.abs(gz - start[2]) < 4.0)
    covered = (y_cells < column_top - 3) | (near_mouth & (column_top > sea + 1))
    carve = inside & covered & (region != WATER) & (region != BEDROCK)
    region[carve] = AIR
    features["cave_entrance"] = tuple(int(c) for c in start)  # type: ignore[assignment]
    features["cave_chamber"] = tuple(int(c) for c in chamber)  # type: ignore[assignment]

    # Glowstone in the chamber roof: the first solid cell above the chamber centre.
    cx, cy, cz = (int(c) for c in chamber)
    for yy in range(cy, min(cy + 8, height - 1)):
        if blocks[cx, yy, cz] != AIR:
            blocks[cx, yy, cz] = GLOWSTONE
            break
    # Torches on the tunnel floor every few steps.
    for point in path[6:40:8]:
        px, pz = int(point[0]), int(point[2])
        for yy in range(int(point[1]), max(int(point[1]) - 4, 1), -1):
            if blocks[px, yy, pz] == AIR and BLOCKS[int(blocks[px, yy - 1, pz])].is_opaque_cube:
                blocks[px, yy, pz] = TORCH
                break


def _build_glass_house(blocks, house, floor_y, size, height, features) -> None:
    """A 5 × 5 glass room with a stone floor and a glowstone lamp, on the levelled pad."""
    x0, z0 = house[0] - 2, house[1] - 2
    x1, z1 = x0 + 5, z0 + 5
    if x0 < 0 or z0 < 0 or x1 > size or z1 > size or floor_y + 6 >= height:
        return
    blocks[x0:x1, floor_y - 1, z0:z1] = STONE
    blocks[x0:x1, floor_y : floor_y + 5, z0:z1] = GLASS
    blocks[x0 + 1 : x1 - 1, floor_y : floor_y + 4, z0 + 1 : z1 - 1] = AIR
    blocks[x0 + 2, floor_y : floor_y + 3, z0] = AIR  # a door on the north side
    blocks[x0 + 2, floor_y, z0 + 2] = GLOWSTONE
    features["glass_house"] = (x0 + 2, floor_y, z0 + 2)


def _plant_trees(blocks, heightmap, sea, size, height, density, rng) -> None:
    """Oak trees on a jittered grid of grass columns."""
    spacing = 7
    cells = range(2, size - 2, spacing)
    jitter = rng.integers(0, spacing - 2, size=(len(cells), len(cells), 2))
    chance = rng.random((len(cells), len(cells)))
    trunks = rng.integers(4, 7, size=(len(cells), len(cells)))
    corner_keep = rng.random((len(cells), len(cells), 4))
    for i, cx in enumerate(cells):
        for j, cz in enumerate(cells):
            if chance[i, j] > 0.33 * density:
                continue
            x, z = cx + int(jitter[i, j, 0]), cz + int(jitter[i, j, 1])
            if not (2 <= x < size - 2 and 2 <= z < size - 2):
                continue
            ground = int(heightmap[x, z])
            trunk = int(trunks[i, j])
            if blocks[x, ground - 1, z] != GRASS or ground + trunk + 2 >= height:
                continue
            if np.any(blocks[x - 2 : x + 3, ground : ground + trunk + 2, z - 2 : z + 3] != AIR):
                continue  # something already there (glass house, another tree)
            blocks[x, ground - 1, z] = DIRT
            top = ground + trunk
            for dy, r in ((-3, 2), (-2, 2), (-1, 1), (0, 1)):
                yy = top + dy
                patch = blocks[x - r : x + r + 1, yy, z - r : z + r + 1]
                fill = patch == AIR
                if r == 2 and dy == -2:  # ragged corners, one random choice each
                    for k, (a, b) in enumerate(((0, 0), (0, 4), (4, 0), (4, 4))):
                        if corner_keep[i, j, k] < 0.5:
                            fill[a, b] = False
                if r == 1 and dy == 0:
                    for a, b in ((0, 0), (0, 2), (2, 0), (2, 2)):
                        fill[a, b] = False
                patch[fill] = LEAVES
            blocks[x, ground:top, z] = LOG


def _place_torches(blocks, heightmap, sea, size, height, lake, rng, features) -> None:
    """A ring of torches on the dry land around the lake."""
    cx, cz, r = lake
    placed = 0
    for k in range(8):
        angle = k * math.pi / 4.0 + 0.3
        x = int(cx + math.cos(angle) * (r + 2.5))
        z = int(cz + math.sin(angle) * (r + 2.5))
        if not (0 <= x < size and 0 <= z < size):
            continue
        ground = int(heightmap[x, z])
        if ground < sea + 1 or ground >= height - 1:
            continue
        if blocks[x, ground, z] == AIR and BLOCKS[int(blocks[x, ground - 1, z])].is_opaque_cube:
            blocks[x, ground, z] = TORCH
            placed += 1
            features.setdefault("torch", (x, ground, z))


def _scatter_grass(blocks, heightmap, size, height, rng) -> None:
    """Short grass on some free grass blocks."""
    chance = rng.random((size, size))
    xs, zs = np.nonzero(chance < 0.12)
    ground = heightmap[xs, zs]
    ok = ground < height - 1
    xs, zs, ground = xs[ok], zs[ok], ground[ok]
    free = (blocks[xs, ground - 1, zs] == GRASS) & (blocks[xs, ground, zs] == AIR)
    blocks[xs[free], ground[free], zs[free]] = SHORT_GRASS


# ------------------------------------------------------------------------------------------------
# Light
# ------------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=4)
def light_levels(world: World) -> tuple[np.ndarray, np.ndarray]:
    """Propagate block light and sky light through the world.

    Sky light is 15 in open air and loses one level per block of water, ice or leaves on the way
    down; opaque blocks stop it. Both kinds then spread into every non-opaque cell, one level per
    step (the game's flood fill, without its per-block exceptions). Emissive blocks keep their own
    emission even though most of them are opaque, so their faces can read it.

    Returns:
        ``(block_light, sky_light)``, read-only ``(X, Y, Z)`` uint8 arrays of levels 0..15.
    """
    blocks = world.blocks
    sx, sy, sz = blocks.shape
    opacity = OPACITY[blocks]
    emission = EMISSION[blocks]
    # The flood fill only changes cells between the lowest layer that lets light through and the
    # reach of the highest emitter or the layer above the highest block: above, everything is open
    # sky and dark to block light; below, everything is opaque and stays dark.
    occupied = np.nonzero((blocks != AIR).any(axis=(0, 2)))[0]
    emitting = np.nonzero((emission > 0).any(axis=(0, 2)))[0]
    passable_layers = np.nonzero((opacity < 15).any(axis=(0, 2)))[0]
    top = int(occupied[-1]) + 2 if occupied.size else 0
    if emitting.size:
        top = max(top, int(emitting[-1]) + 16)
    top = min(top, sy)
    bottom = max(int(passable_layers[0]) - 1, 0) if passable_layers.size else 0

    # Direct sky light: 15 minus the opacity of the cells above (a layer loop: the slab is thin and
    # a cumulative sum along the strided Y axis is several times slower).
    sky = np.zeros((sx, sy, sz), dtype=np.uint8)
    sky[:, top:, :] = 15
    above = np.zeros((sx, sz), dtype=np.int32)
    for yy in range(top - 1, bottom - 1, -1):
        layer = opacity[:, yy, :]
        sky[:, yy, :] = np.where(layer >= 15, 0, np.clip(15 - above, 0, 15))
        above += layer

    block = emission.copy()
    if top > bottom:
        slab = slice(bottom, top)
        passable = opacity[:, slab, :] < 15
        stack = np.stack([block[:, slab, :], sky[:, slab, :]])
        spread = np.empty_like(stack)
        for _ in range(15):
            spread[...] = stack
            for axis in (1, 2, 3):
                lo = [slice(None)] * 4
                hi = [slice(None)] * 4
                lo[axis], hi[axis] = slice(None, -1), slice(1, None)
                np.maximum(spread[tuple(lo)], stack[tuple(hi)], out=spread[tuple(lo)])
                np.maximum(spread[tuple(hi)], stack[tuple(lo)], out=spread[tuple(hi)])
            # A cell gets its brightest neighbour's level minus one, if it lets light in.
            np.subtract(spread, 1, out=spread, where=spread > 0)
            spread *= passable[None]
            np.maximum(spread, stack, out=spread)
            if np.array_equal(spread, stack):
                break
            stack, spread = spread, stack
        block[:, slab, :] = stack[0]
        sky[:, slab, :] = stack[1]
    block.flags.writeable = False
    sky.flags.writeable = False
    return block, sky
