"""Turn a scene's world into vertex/index arrays per geometry (terrain layers, sky, sun/moon, clouds, rain).

Every mesh is built in **player space** (world axes, origin at the scene camera), so a pass can use
``modelViewMatrix = gbufferModelView`` and ``chunkOffset = 0``; :attr:`Mesh.origin` records the
camera position that was subtracted. Triangles are counter-clockwise seen from the side their
normal points to (blocks: from outside; the sky: from inside).

Terrain is meshed with face culling: a cube face is dropped when its neighbour is an opaque cube,
or the same translucent block (water against water, glass against glass). The whole world is
culled in one vectorised pass; since the neighbour test looks across chunk borders the way the game
does, this is the same as meshing chunk by chunk. Faces are then grouped by 4 × 4-chunk region
(64 × 64 blocks) into one span per region and layer, the unit :func:`visible_regions` culls.
Translucent spans are ordered back to front from the camera, and so are the faces inside them.

Vertex attributes (Iris names, see ``packs/engine/shaders/include/core.glsl``):

* ``vaPosition`` player-space position; ``vaNormal`` unit face normal.
* ``vaColor`` rgb = biome tint × ambient occlusion (per vertex, from the three neighbours at each
  corner), a = 1 (clouds and rain carry their opacity in a).
* ``vaUV0`` atlas coordinate (:mod:`enigma_runtime.atlas`); ``mc_midTexCoord`` the tile's centre.
* ``vaUV2`` ``(block light × 16, sky light × 16)``, smooth lighting: the average over the up to four
  non-opaque cells in front of each corner, so values fall between multiples of 16.
* ``mc_Entity`` x = ``block_id(name, states)`` (-1 for unmapped and non-terrain geometry), y, z, w = 0.
* ``at_tangent`` xyz = direction of increasing u, w = -1: the MikkTSpace sign, bitangent
  ``w · cross(normal, tangent)`` = direction of increasing v (down the tile), so the usual
  ``cross(tangent, normal) · w`` points up the tile (OpenGL-style normal maps).
* ``at_midBlock`` xyz = (block centre − vertex) × 64, w = the block's light emission.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Collection, Mapping

import numpy as np

from . import world as _world
from .atlas import TILES, TORCH_STICK, tile_uv_table
from .scene import Scene, sun_direction
from .world import BLOCKS, FACE_NORMALS, World, generate_world, light_levels

__all__ = [
    "ATTRIBUTES",
    "GEOMETRIES",
    "REGION_BLOCKS",
    "VERTEX_DTYPE",
    "Mesh",
    "Region",
    "build_scene_meshes",
    "build_terrain_meshes",
    "empty_mesh",
    "vertex_format",
    "visible_regions",
]

#: (attribute name, numpy field type, moderngl format) in buffer order.
ATTRIBUTES: tuple[tuple[str, str, str], ...] = (
    ("vaPosition", "3f4", "3f"),
    ("vaColor", "4f4", "4f"),
    ("vaUV0", "2f4", "2f"),
    ("vaUV2", "2i4", "2i"),
    ("vaNormal", "3f4", "3f"),
    ("mc_Entity", "4f4", "4f"),
    ("mc_midTexCoord", "2f4", "2f"),
    ("at_tangent", "4f4", "4f"),
    ("at_midBlock", "4f4", "4f"),
)

#: The interleaved vertex record: 112 bytes, no padding.
VERTEX_DTYPE = np.dtype([(name, fmt) for name, fmt, _ in ATTRIBUTES])

#: Mesh names, as the manifest's geometry passes name them.
GEOMETRIES = (
    "sky",
    "sky_textured",
    "terrain_solid",
    "terrain_cutout",
    "terrain_translucent",
    "clouds",
    "weather",
)

#: Edge of a culling region in blocks: 4 × 4 chunks of 16.
REGION_BLOCKS = 64

_AO_LEVELS = np.array([0.45, 0.64, 0.82, 1.0], dtype=np.float32)
_WATER_SURFACE = 0.875  # the game draws still water 14/16 high when nothing but water is above
_TINT_COLOURS = {
    # (dry or cold, lush or warm) ends, mixed by the world's temperature map.
    "grass": ((0.62, 0.75, 0.36), (0.38, 0.66, 0.25)),
    "foliage": ((0.52, 0.68, 0.24), (0.30, 0.56, 0.15)),
    "water": ((0.25, 0.46, 0.89), (0.25, 0.46, 0.89)),
}


@dataclass(frozen=True, slots=True, eq=False)
class Region:
    """A span of a mesh's index buffer and the box its geometry fits in.

    Attributes:
        bounds_min: ``(3,)`` float32 lower corner, player space.
        bounds_max: ``(3,)`` float32 upper corner.
        first: Offset of the span's first index (in indices, not bytes).
        count: Number of indices (a multiple of 3).
        key: Region coordinates ``(x // 64, z // 64)`` for terrain, ``(0, 0)`` otherwise.
    """

    bounds_min: np.ndarray
    bounds_max: np.ndarray
    first: int
    count: int
    key: tuple[int, int] = (0, 0)


@dataclass(frozen=True, slots=True, eq=False)
class Mesh:
    """Indexed triangles with the :data:`VERTEX_DTYPE` layout.

    Attributes:
        vertices: Structured array of :data:`VERTEX_DTYPE`.
        indices: uint32 triangle list.
        regions: Spans of ``indices`` to draw (each one a culling unit); they cover every index.
        origin: World position of the player-space origin (the scene camera).
    """

    vertices: np.ndarray
    indices: np.ndarray
    regions: list[Region]
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def triangle_count(self) -> int:
        return len(self.indices) // 3


def empty_mesh(origin: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Mesh:
    """A mesh with no vertices, indices or regions (nothing to draw)."""
    return Mesh(np.zeros(0, VERTEX_DTYPE), np.zeros(0, np.uint32), [], origin)


def vertex_format(used: Collection[str] | None = None) -> tuple[str, list[str]]:
    """The moderngl buffer format for :data:`VERTEX_DTYPE`, skipping attributes a program lacks.

    Args:
        used: Attribute names the program declares; ``None`` = all.

    Returns:
        ``(format, names)`` for ``ctx.vertex_array(program, [(vbo, format, *names)], ibo)``; unused
        attributes become padding (``12x``).

    Examples:
        >>> vertex_format({"vaPosition", "vaUV0"})
        ('3f 16x 2f 8x 12x 16x 8x 16x 16x', ['vaPosition', 'vaUV0'])
    """
    parts, names = [], []
    for name, fmt, gl in ATTRIBUTES:
        if used is None or name in used:
            parts.append(gl)
            names.append(name)
        else:
            parts.append(f"{np.dtype(fmt).itemsize}x")
    return " ".join(parts), names


# ------------------------------------------------------------------------------------------------
# Quad templates
# ------------------------------------------------------------------------------------------------


def _quad(centre, right_half, up_half) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Corners (BL, BR, TR, TL), tile UVs, normal and tangent of a rectangle.

    Counter-clockwise seen from the normal's side; u runs along ``right``, v down along ``-up``.
    """
    c, r, u = (np.asarray(a, dtype=np.float64) for a in (centre, right_half, up_half))
    corners = np.array([c - r - u, c + r - u, c + r + u, c - r + u])
    uv = np.array([(0.0, 1.0), (1.0, 1.0), (1.0, 0.0), (0.0, 0.0)])
    normal = np.cross(r, u)
    normal /= np.linalg.norm(normal)
    tangent = r / np.linalg.norm(r)
    return corners, uv, normal, tangent


def _face_up(normal: np.ndarray) -> np.ndarray:
    """The 'up' of a cube face's texture: +Y on the sides, north (-Z) on top, south (+Z) below."""
    if normal[1] > 0:
        return np.array([0.0, 0.0, -1.0])
    if normal[1] < 0:
        return np.array([0.0, 0.0, 1.0])
    return np.array([0.0, 1.0, 0.0])


def _cube_templates():
    """Per face: corners (4,3) in the unit cell, uv (4,2), normal, tangent, AO offsets (4,3,3)."""
    out = []
    for n in FACE_NORMALS.astype(np.float64):
        up = _face_up(n)
        right = np.cross(-n, up)
        corners, uv, normal, tangent = _quad(0.5 + n / 2.0, right / 2.0, up / 2.0)
        ao = np.zeros((4, 3, 3), dtype=np.int64)
        for k, (a, b) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
            ao[k, 0] = n + a * right
            ao[k, 1] = n + b * up
            ao[k, 2] = n + a * right + b * up
        out.append((corners, uv, normal, tangent, ao))
    return out


_CUBE = _cube_templates()


def _shape_templates() -> dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]]:
    """Quads of the non-cube shapes in the unit cell, UVs already mapped inside the tile (0..1)."""
    cross = []
    lo, hi = 0.15, 0.85
    for a, b in (((lo, lo), (hi, hi)), ((lo, hi), (hi, lo))):
        centre = np.array([0.5, 0.5, 0.5])
        half = np.array([(b[0] - a[0]) / 2.0, 0.0, (b[1] - a[1]) / 2.0])
        up = np.array([0.0, 0.5, 0.0])
        cross.append(_quad(centre, half, up))
        cross.append(_quad(centre, -half, up))  # the back side, mirrored like the game's model
    torch = []
    x0, y0, x1, y1 = TORCH_STICK
    w, tall = (x1 - x0) / 2.0, 10.0 / 16.0
    for n in FACE_NORMALS.astype(np.float64):
        if n[1] < 0:
            continue  # the bottom rests on a block
        if n[1] > 0:
            corners, uv, normal, tangent = _quad((0.5, tall, 0.5), (w, 0, 0), (0, 0, -w))
            uv = np.column_stack([x0 + uv[:, 0] * (x1 - x0), y0 + uv[:, 1] * (2.0 / 16.0)])
        else:
            up = np.array([0.0, tall / 2.0, 0.0])
            right = np.cross(-n, [0.0, 1.0, 0.0]) * w
            corners, uv, normal, tangent = _quad(0.5 + n * w + up, right, up)
            uv = np.column_stack([x0 + uv[:, 0] * (x1 - x0), y0 + uv[:, 1] * (y1 - y0)])
        torch.append((corners, uv, normal, tangent))
    return {"cross": cross, "torch": torch}


_SHAPES = _shape_templates()


# ------------------------------------------------------------------------------------------------
# Quad batches: parallel per-quad arrays, concatenated, sorted, then written out as vertices.
# ------------------------------------------------------------------------------------------------


@dataclass(slots=True)
class _Quads:
    corners: np.ndarray  # (n, 4, 3) float64 world
    uv: np.ndarray  # (n, 4, 2) float32 atlas
    mid_uv: np.ndarray  # (n, 2)
    normal: np.ndarray  # (n, 3)
    tangent: np.ndarray  # (n, 3)
    colour: np.ndarray  # (n, 4, 4)
    light: np.ndarray  # (n, 4, 2) float, 0..15
    entity: np.ndarray  # (n,) float
    block_centre: np.ndarray  # (n, 3) world, for at_midBlock
    emission: np.ndarray  # (n,)
    flip: np.ndarray  # (n,) bool: split along BR-TL instead of BL-TR

    @staticmethod
    def concat(parts: list[_Quads]) -> _Quads:
        return _Quads(*(np.concatenate([getattr(p, f) for p in parts]) for f in _Quads.__slots__))

    def take(self, order: np.ndarray) -> _Quads:
        return _Quads(*(getattr(self, f)[order] for f in _Quads.__slots__))

    def __len__(self) -> int:
        return len(self.corners)


def _uv_in_tiles(tiles: np.ndarray, local_uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map tile-local UVs ``(n, 4, 2)`` (or ``(4, 2)``) into the atlas; also return tile centres."""
    rect = tile_uv_table()[tiles]  # (n, 4)
    u0, v0, u1, v1 = (rect[:, i : i + 1] for i in range(4))
    local = np.broadcast_to(local_uv, (len(tiles), 4, 2))
    uv = np.stack([u0 + local[..., 0] * (u1 - u0), v0 + local[..., 1] * (v1 - v0)], axis=-1)
    mid = np.column_stack([(u0 + u1)[:, 0] / 2.0, (v0 + v1)[:, 0] / 2.0])
    return uv.astype(np.float32), mid.astype(np.float32)


class _Tables:
    """Per-block lookup arrays for the vectorised mesher."""

    def __init__(self, block_ids: np.ndarray):
        self.entity = block_ids.astype(np.float32)
        self.layer = np.array([_world.LAYERS.index(b.layer) for b in BLOCKS], dtype=np.int8)
        self.cube = np.array([b.shape == "cube" for b in BLOCKS])
        self.opaque = np.array([b.is_opaque_cube for b in BLOCKS])
        self.translucent = np.array([b.layer == "translucent" for b in BLOCKS])
        # Ambient occlusion comes from full, non-translucent cubes (stone, logs, leaves), as in the game.
        self.occluder = self.cube & ~self.translucent
        self.tiles = np.array([b.tiles for b in BLOCKS], dtype=np.int64)
        self.emission = np.array([b.emission for b in BLOCKS], dtype=np.float32)
        self.tint = np.array([_world.TINTS.index(b.tint) for b in BLOCKS], dtype=np.int8)
        self.tinted = np.array([b.tinted_faces for b in BLOCKS])
        self.water = np.array([b.name == "minecraft:water" for b in BLOCKS])


def _tint_colours(kind: np.ndarray, temperature: np.ndarray) -> np.ndarray:
    """Biome colours ``(n, 3)`` for tint kinds (indices into TINTS) at temperatures 0..1."""
    out = np.ones((len(kind), 3), dtype=np.float32)
    t = np.clip(temperature, 0.0, 1.0)[:, None]
    for name, (dry, lush) in _TINT_COLOURS.items():
        sel = kind == _world.TINTS.index(name)
        if sel.any():
            out[sel] = (np.asarray(dry) * (1.0 - t[sel]) + np.asarray(lush) * t[sel]).astype(np.float32)
    return out


def _cube_faces(
    world: World, tables: _Tables, block_light: np.ndarray, sky_light: np.ndarray
) -> list[_Quads]:
    blocks = world.blocks
    sx, sy, sz = blocks.shape
    # Padding: open air around the sides and above, an opaque floor below the world. The world's
    # sides show as cliffs, but only down to a little below the lowest ground: deeper side faces
    # would be a third of all faces and are hidden by the terrain from any camera above it.
    padded = np.zeros((sx + 2, sy + 2, sz + 2), dtype=blocks.dtype)
    padded[1:-1, 1:-1, 1:-1] = blocks
    padded[:, 0, :] = _world.STONE
    if world.heightmap is not None and world.heightmap.size:
        cutoff = max(int(world.heightmap.min()) - 4, 0)
        padded[[0, -1], : cutoff + 1, :] = _world.STONE
        padded[:, : cutoff + 1, [0, -1]] = _world.STONE
    # Gathers use flat indices into the padded arrays: one integer add per neighbour offset.
    strides = np.array([(sy + 2) * (sz + 2), sz + 2, 1], dtype=np.int64)
    occ = tables.occluder[padded].ravel()
    light_stop = tables.opaque[padded].ravel()
    block_pad = np.zeros((sx + 2, sy + 2, sz + 2), dtype=np.float32)
    sky_pad = np.full((sx + 2, sy + 2, sz + 2), 15.0, dtype=np.float32)
    block_pad[1:-1, 1:-1, 1:-1] = block_light
    sky_pad[1:-1, 1:-1, 1:-1] = sky_light
    sky_pad[:, 0, :] = 0.0
    block_flat, sky_flat = block_pad.ravel(), sky_pad.ravel()

    cube = tables.cube[blocks]
    own_translucent = tables.translucent[blocks]
    temperature = world.temperature
    parts = []
    for f, (corners, uv_local, normal, tangent, ao_off) in enumerate(_CUBE):
        n = FACE_NORMALS[f]
        nb = padded[1 + n[0] : 1 + n[0] + sx, 1 + n[1] : 1 + n[1] + sy, 1 + n[2] : 1 + n[2] + sz]
        visible = cube & ~tables.opaque[nb] & ~(own_translucent & (nb == blocks))
        x, y, z = np.nonzero(visible)
        if x.size == 0:
            continue
        kind = blocks[x, y, z]
        pos = np.stack([x, y, z], axis=-1)
        quad_corners = pos[:, None, :].astype(np.float64) + corners[None]
        # Ambient occlusion and smooth light from the cells around each corner, in front of the face.
        here = (pos + 1) @ strides
        front = here + int(n @ strides)
        front_block, front_sky = block_flat[front], sky_flat[front]
        ao = np.empty((len(x), 4), dtype=np.int64)
        lit = np.empty((len(x), 4, 2), dtype=np.float32)
        for k in range(4):
            cells = [here + int(ao_off[k, j] @ strides) for j in range(3)]
            s1, s2, c = (occ[q] for q in cells)
            ao[:, k] = np.where(s1 & s2, 0, 3 - (s1.astype(np.int64) + s2 + c))
            w1, w2, wc = (~light_stop[q] for q in cells)
            wc &= w1 | w2
            total_block, total_sky = front_block.copy(), front_sky.copy()
            count = np.ones(len(x), dtype=np.float32)
            for q, wq in zip(cells, (w1, w2, wc)):
                total_block += block_flat[q] * wq
                total_sky += sky_flat[q] * wq
                count += wq
            lit[:, k, 0] = total_block / count
            lit[:, k, 1] = total_sky / count
        is_water = tables.water[kind]
        ao[is_water] = 3
        lit[..., 0] = np.maximum(lit[..., 0], tables.emission[kind][:, None])
        if is_water.any():
            _lower_water_tops(quad_corners, is_water, blocks, x, y, z, padded)

        tiles = tables.tiles[kind, f]
        uv, mid = _uv_in_tiles(tiles, uv_local)
        tint = np.where(tables.tinted[kind, f], tables.tint[kind], 0)
        temp = temperature[x, z] if temperature is not None else np.full(len(x), 0.5, np.float32)
        rgb = _tint_colours(tint, temp)[:, None, :] * _AO_LEVELS[ao][..., None]
        colour = np.concatenate([rgb, np.ones((len(x), 4, 1), np.float32)], axis=-1)
        parts.append(
            _Quads(
                corners=quad_corners,
                uv=uv,
                mid_uv=mid,
                normal=np.broadcast_to(normal, (len(x), 3)).astype(np.float32),
                tangent=np.broadcast_to(tangent, (len(x), 3)).astype(np.float32),
                colour=colour.astype(np.float32),
                light=lit,
                entity=tables.entity[kind],
                block_centre=pos + 0.5,
                emission=tables.emission[kind],
                # Split each quad along the diagonal joining its darker corners, so occlusion
                # gradients stay symmetric instead of creasing along the other diagonal.
                flip=(ao[:, 0] + ao[:, 2]) > (ao[:, 1] + ao[:, 3]),
            )
        )
        if f == 2 and is_water.any():  # the underside of the water surface, seen from below
            parts.append(_water_undersides(parts[-1], is_water, x, y, z, padded, block_pad, sky_pad))
    return parts


def _lower_water_tops(corners, is_water, blocks, x, y, z, padded) -> None:
    """Lower the top corners of water faces to the surface height unless water is above."""
    above = padded[x + 1, y + 2, z + 1]
    lower = is_water & ~(above == _world.WATER)
    top = np.isclose(corners[..., 1], (y + 1)[:, None]) & lower[:, None]
    corners[..., 1] -= top * (1.0 - _WATER_SURFACE)


def _water_undersides(tops: _Quads, is_water, x, y, z, padded, block_pad, sky_pad) -> _Quads:
    sel = is_water & ~(padded[x + 1, y + 2, z + 1] == _world.WATER)
    base = tops.take(np.nonzero(sel)[0])
    corners, uv_local, normal, tangent, _ = _CUBE[3]  # the down face, moved up to the surface
    m = len(base)
    cell = base.block_centre - 0.5
    quad_corners = cell[:, None, :] + corners[None] + np.array([0.0, _WATER_SURFACE, 0.0])
    xs, ys, zs = x[sel] + 1, y[sel] + 1, z[sel] + 1
    own = np.stack([block_pad[xs, ys, zs], sky_pad[xs, ys, zs]], axis=-1)  # the water cell itself
    tiles = np.full(m, TILES["water"])
    uv, mid = _uv_in_tiles(tiles, uv_local)
    return _Quads(
        corners=quad_corners,
        uv=uv,
        mid_uv=mid,
        normal=np.broadcast_to(normal, (m, 3)).astype(np.float32),
        tangent=np.broadcast_to(tangent, (m, 3)).astype(np.float32),
        colour=base.colour,
        light=np.repeat(own[:, None, :], 4, axis=1).astype(np.float32),
        entity=base.entity,
        block_centre=base.block_centre,
        emission=base.emission,
        flip=np.zeros(m, dtype=bool),
    )


def _shape_quads(world: World, tables: _Tables, block_light, sky_light) -> list[_Quads]:
    """Cross and torch shapes: every quad drawn, lit by the block's own cell, no occlusion."""
    parts = []
    blocks = world.blocks
    for shape, templates in _SHAPES.items():
        kinds = [i for i, b in enumerate(BLOCKS) if b.shape == shape]
        x, y, z = np.nonzero(np.isin(blocks, kinds))
        if x.size == 0:
            continue
        kind = blocks[x, y, z]
        pos = np.stack([x, y, z], axis=-1).astype(np.float64)
        own = np.stack([block_light[x, y, z], sky_light[x, y, z]], axis=-1).astype(np.float32)
        own[:, 0] = np.maximum(own[:, 0], tables.emission[kind])
        temp = world.temperature[x, z] if world.temperature is not None else np.full(len(x), 0.5, np.float32)
        rgb = _tint_colours(tables.tint[kind], temp)
        colour = np.ones((len(x), 4, 4), np.float32)
        colour[..., :3] = rgb[:, None, :]
        for corners, uv_local, normal, tangent in templates:
            tiles = tables.tiles[kind, 0]
            uv, mid = _uv_in_tiles(tiles, uv_local)
            parts.append(
                _Quads(
                    corners=pos[:, None, :] + corners[None],
                    uv=uv,
                    mid_uv=mid,
                    normal=np.broadcast_to(normal, (len(x), 3)).astype(np.float32),
                    tangent=np.broadcast_to(tangent, (len(x), 3)).astype(np.float32),
                    colour=colour.astype(np.float32),
                    light=np.repeat(own[:, None, :], 4, axis=1),
                    entity=tables.entity[kind],
                    block_centre=pos + 0.5,
                    emission=tables.emission[kind],
                    flip=np.zeros(len(x), dtype=bool),
                )
            )
    return parts


def _write_mesh(quads: _Quads, origin: np.ndarray, groups: list[tuple[tuple[int, int], np.ndarray]]) -> Mesh:
    """Write sorted quads as vertices and indices, one region per ``(key, quad indices)`` group."""
    order = np.concatenate([g for _, g in groups]) if groups else np.zeros(0, np.int64)
    q = quads.take(order)
    m = len(q)
    v = np.zeros(m * 4, dtype=VERTEX_DTYPE)
    player = (q.corners - origin).astype(np.float32)
    v["vaPosition"] = player.reshape(-1, 3)
    v["vaColor"] = q.colour.reshape(-1, 4)
    v["vaUV0"] = q.uv.reshape(-1, 2)
    v["vaUV2"] = np.rint(q.light * 16.0).astype(np.int32).reshape(-1, 2)
    v["vaNormal"] = np.repeat(q.normal, 4, axis=0)
    entity = np.zeros((m * 4, 4), dtype=np.float32)
    entity[:, 0] = np.repeat(q.entity, 4)
    v["mc_Entity"] = entity
    v["mc_midTexCoord"] = np.repeat(q.mid_uv, 4, axis=0)
    tangent = np.empty((m * 4, 4), dtype=np.float32)
    tangent[:, :3] = np.repeat(q.tangent, 4, axis=0)
    tangent[:, 3] = -1.0
    v["at_tangent"] = tangent
    mid_block = np.empty((m, 4, 4), dtype=np.float32)
    mid_block[..., :3] = (q.block_centre[:, None, :] - q.corners) * 64.0
    mid_block[..., 3] = q.emission[:, None]
    v["at_midBlock"] = mid_block.reshape(-1, 4)

    base = (np.arange(m, dtype=np.uint32) * 4)[:, None]
    straight = np.array([0, 1, 2, 0, 2, 3], dtype=np.uint32)
    flipped = np.array([1, 2, 3, 1, 3, 0], dtype=np.uint32)
    indices = (base + np.where(q.flip[:, None], flipped, straight)).reshape(-1).astype(np.uint32)

    regions = []
    start = 0
    for key, group in groups:
        count = len(group)
        pts = player[start : start + count].reshape(-1, 3)
        regions.append(Region(pts.min(axis=0), pts.max(axis=0), start * 6, count * 6, key))
        start += count
    return Mesh(v, indices, regions, tuple(float(c) for c in origin))


def _group_terrain(quads: _Quads, layer: np.ndarray, camera: np.ndarray) -> dict[str, Mesh]:
    centre = quads.corners.mean(axis=1)
    cell = np.floor(quads.block_centre).astype(np.int64)
    rx, rz = cell[:, 0] // REGION_BLOCKS, cell[:, 2] // REGION_BLOCKS
    chunk = (cell[:, 0] // 16) * 4096 + (cell[:, 2] // 16)
    out = {}
    for name, layer_id in (("terrain_solid", 1), ("terrain_cutout", 2), ("terrain_translucent", 3)):
        sel = np.nonzero(layer == layer_id)[0]
        translucent = layer_id == 3
        keys = sorted(set(zip(rx[sel].tolist(), rz[sel].tolist())))
        groups = []
        for key in keys:
            members = sel[(rx[sel] == key[0]) & (rz[sel] == key[1])]
            if translucent:
                # Back to front: blending composites translucent faces in draw order.
                d = np.linalg.norm(centre[members] - camera, axis=1)
                members = members[np.argsort(-d, kind="stable")]
            else:
                members = members[np.argsort(chunk[members], kind="stable")]
            groups.append((key, members))
        if translucent:
            groups.sort(key=lambda g: -float(np.linalg.norm(centre[g[1]].mean(axis=0) - camera)))
        out[name] = _write_mesh(quads, camera, groups)
    return out


def build_terrain_meshes(
    world: World,
    block_id: Callable[[str, Mapping[str, str]], int],
    camera_position: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> dict[str, Mesh]:
    """Mesh a world's blocks into ``terrain_solid``, ``terrain_cutout`` and ``terrain_translucent``.

    Args:
        world: The world (generated or hand-made).
        block_id: Material ID of a block name and its states (``-1`` when unmapped); called once per
            block type.
        camera_position: World position that becomes the player-space origin; translucent faces are
            sorted back to front from it.

    Returns:
        The three terrain meshes (possibly empty).
    """
    ids = np.array([-1 if b.shape == "none" else int(block_id(b.name, b.state_map)) for b in BLOCKS])
    tables = _Tables(ids)
    block_light, sky_light = light_levels(world)
    parts = _cube_faces(world, tables, block_light, sky_light)
    parts += _shape_quads(world, tables, block_light, sky_light)
    camera = np.asarray(camera_position, dtype=np.float64)
    if not parts:
        names = ("terrain_solid", "terrain_cutout", "terrain_translucent")
        return {name: empty_mesh(tuple(camera)) for name in names}
    quads = _Quads.concat(parts)
    kinds = np.concatenate([_kinds_of(p, world) for p in parts])
    return _group_terrain(quads, tables.layer[kinds], camera)


def _kinds_of(q: _Quads, world: World) -> np.ndarray:
    cell = np.floor(q.block_centre).astype(np.int64)
    return world.blocks[cell[:, 0], cell[:, 1], cell[:, 2]]


# ------------------------------------------------------------------------------------------------
# Sky, sun and moon, clouds, rain
# ------------------------------------------------------------------------------------------------


def _plain_mesh(corners, normals, tangents, uv, colour, light=(0.0, 15.0), origin=(0.0, 0.0, 0.0)) -> Mesh:
    """A mesh of quads that are not blocks: ``mc_Entity`` -1, no ``at_midBlock``, one region."""
    m = len(corners)
    if m == 0:
        return empty_mesh(origin)
    mid = uv.mean(axis=1)
    q = _Quads(
        corners=corners,
        uv=uv.astype(np.float32),
        mid_uv=mid.astype(np.float32),
        normal=normals.astype(np.float32),
        tangent=tangents.astype(np.float32),
        colour=colour.astype(np.float32),
        light=np.broadcast_to(np.asarray(light, np.float32), (m, 4, 2)).copy(),
        entity=np.full(m, -1.0, np.float32),
        block_centre=corners.mean(axis=1),
        emission=np.zeros(m, np.float32),
        flip=np.zeros(m, dtype=bool),
    )
    mesh = _write_mesh(q, np.zeros(3), [((0, 0), np.arange(m))])
    mesh.vertices["at_midBlock"] = 0.0
    return Mesh(mesh.vertices, mesh.indices, mesh.regions, tuple(float(c) for c in origin))


def _sky_mesh(radius: float, stacks: int = 16, slices: int = 32) -> Mesh:
    """A UV sphere around the camera, facing inwards; vertex colour white (packs colour the sky)."""
    lat = np.linspace(-math.pi / 2.0, math.pi / 2.0, stacks + 1)
    lon = np.linspace(0.0, 2.0 * math.pi, slices + 1)
    la0, lo0 = np.meshgrid(lat[:-1], lon[:-1], indexing="ij")
    la1, lo1 = la0 + (lat[1] - lat[0]), lo0 + (lon[1] - lon[0])

    def point(la, lo):
        return np.stack([np.cos(la) * np.cos(lo), np.sin(la), np.cos(la) * np.sin(lo)], axis=-1)

    # Seen from inside, walking the quad BL -> BR -> TR -> TL is counter-clockwise when the
    # longitude increases to the right (+X towards +Z is clockwise seen from above).
    corners = np.stack([point(la0, lo0), point(la0, lo1), point(la1, lo1), point(la1, lo0)], axis=2)
    corners = corners.reshape(-1, 4, 3)
    dirs = corners.mean(axis=1)
    normals = -dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    tangents = corners[:, 1] - corners[:, 0]
    tangents /= np.maximum(np.linalg.norm(tangents, axis=1, keepdims=True), 1e-12)
    # Pole quads have two coincident corners; their tangent comes from the top edge instead.
    bad = np.linalg.norm(corners[:, 1] - corners[:, 0], axis=1) < 1e-9
    edge = corners[bad, 2] - corners[bad, 3]
    tangents[bad] = edge / np.linalg.norm(edge, axis=1, keepdims=True)
    uv, _ = _uv_in_tiles(np.full(len(corners), TILES["white"]), np.full((4, 2), 0.5))
    colour = np.ones((len(corners), 4, 4))
    return _plain_mesh(corners * radius, normals, tangents, uv, colour)


def _celestial_mesh(time_ticks: int, sun_path_rotation: float, far: float) -> Mesh:
    distance = min(100.0, 0.5 * far)
    sun = np.asarray(sun_direction(time_ticks, sun_path_rotation))
    phi = math.radians(sun_path_rotation)
    axis = np.array([0.0, math.sin(phi), math.cos(phi)])  # the axis the sun circles about
    quads = []
    for direction, half, tile in ((sun, 0.3, "sun"), (-sun, 0.2, "moon")):
        right = np.cross(direction, axis)
        quads.append((*_quad(direction * distance, right * half * distance, axis * half * distance), tile))
    corners = np.stack([q[0] for q in quads])
    uv = np.stack([_uv_in_tiles(np.array([TILES[q[4]]]), q[1])[0][0] for q in quads])
    normals = np.stack([q[2] for q in quads])
    tangents = np.stack([q[3] for q in quads])
    return _plain_mesh(corners, normals, tangents, uv, np.ones((2, 4, 4)))


_CLOUD_CELL = 12.0
_CLOUD_THICKNESS = 4.0
_CLOUD_SHADE = (0.9, 0.9, 1.0, 0.7, 0.8, 0.8)  # per face, FACE_NAMES order, as the game shades them


def _cloud_mesh(scene: Scene, camera: np.ndarray) -> Mesh:
    far = scene.camera.far
    base_y = scene.world.cloud_height
    i0 = math.floor((camera[0] - far) / _CLOUD_CELL)
    i1 = math.ceil((camera[0] + far) / _CLOUD_CELL)
    k0 = math.floor((camera[2] - far) / _CLOUD_CELL)
    k1 = math.ceil((camera[2] + far) / _CLOUD_CELL)
    ii, kk = np.meshgrid(np.arange(i0, i1), np.arange(k0, k1), indexing="ij")
    coverage = 0.3 + 0.45 * scene.rain
    field_ = _world.gradient_noise(ii / 5.3 + 0.37, kk / 5.3 + 0.61, scene.world.seed + 11)
    field_ += 0.5 * _world.gradient_noise(ii / 2.1 + 0.11, kk / 2.1 + 0.73, scene.world.seed + 12)
    # Map the coverage fraction to a threshold on the noise's rough distribution.
    threshold = np.quantile(field_, 1.0 - coverage) if field_.size else 0.0
    solid = field_ > threshold
    # Keep a disc of cells within the render distance.
    cx = (ii + 0.5) * _CLOUD_CELL - camera[0]
    cz = (kk + 0.5) * _CLOUD_CELL - camera[2]
    solid &= np.hypot(cx, cz) < far
    padded = np.pad(solid, 1)
    corners, normals, tangents, shades = [], [], [], []
    size = np.array([_CLOUD_CELL, _CLOUD_THICKNESS, _CLOUD_CELL])
    for f, (unit_corners, _, normal, tangent, _) in enumerate(_CUBE):
        n = FACE_NORMALS[f]
        if n[1] == 0:
            neighbour = padded[1 + n[0] : padded.shape[0] - 1 + n[0], 1 + n[2] : padded.shape[1] - 1 + n[2]]
            visible = solid & ~neighbour
        else:
            visible = solid
        a, b = np.nonzero(visible)
        if a.size == 0:
            continue
        origin = np.stack([ii[a, b] * _CLOUD_CELL, np.full(a.size, base_y), kk[a, b] * _CLOUD_CELL], axis=-1)
        corners.append(origin[:, None, :] + unit_corners[None] * size)
        normals.append(np.broadcast_to(normal, (a.size, 3)))
        tangents.append(np.broadcast_to(tangent, (a.size, 3)))
        shades.append(np.full(a.size, _CLOUD_SHADE[f]))
    if not corners:
        return empty_mesh(tuple(camera))
    corners = np.concatenate(corners) - camera
    shade = np.concatenate(shades)
    colour = np.empty((len(corners), 4, 4))
    colour[..., :3] = shade[:, None, None]
    colour[..., 3] = 0.8
    uv, _ = _uv_in_tiles(np.full(len(corners), TILES["cloud"]), _CUBE[0][1])
    normals, tangents = np.concatenate(normals), np.concatenate(tangents)
    return _plain_mesh(corners, normals, tangents, uv, colour, origin=tuple(camera))


_RAIN_RADIUS = 10
_RAIN_SPAN = 12.0  # rain is drawn this far above and below the eye, in one-block segments


def _rain_mesh(scene: Scene, world: World, camera: np.ndarray) -> Mesh:
    """Rain streak quads in the columns around the camera, facing it; empty without rain."""
    if scene.rain <= 0.0:
        return empty_mesh(tuple(camera))
    cx, cz = math.floor(camera[0]), math.floor(camera[2])
    span = np.arange(-_RAIN_RADIUS, _RAIN_RADIUS + 1)
    dx, dz = np.meshgrid(span, span, indexing="ij")
    keep = (dx * dx + dz * dz <= _RAIN_RADIUS * _RAIN_RADIUS) & ((dx != 0) | (dz != 0))
    # A fixed per-column lottery decides which columns rain at this strength.
    rng = np.random.default_rng(scene.world.seed + 97)
    lottery = rng.random(dx.shape)
    # Each column's streaks start at its own height and half the columns are mirrored, so the one
    # rain tile repeated over a regular grid of columns does not line up into moiré diagonals.
    phase = rng.random(dx.shape)[keep & (lottery < scene.rain)]
    mirror = rng.random(dx.shape)[keep & (lottery < scene.rain)] < 0.5
    keep &= lottery < scene.rain
    x, z = (cx + dx)[keep], (cz + dz)[keep]
    blocks = world.blocks
    sx, sy, sz = blocks.shape
    ground = np.zeros(len(x))
    inside = (x >= 0) & (x < sx) & (z >= 0) & (z < sz)
    if inside.any():
        cols = blocks[x[inside], :, z[inside]] != _world.AIR  # (m, Y)
        top = sy - np.argmax(cols[:, ::-1], axis=1)
        ground[inside] = np.where(cols.any(axis=1), top, 0)
    lo = np.floor(np.maximum(ground, camera[1] - _RAIN_SPAN))
    hi = math.ceil(camera[1] + _RAIN_SPAN)
    segments = np.maximum(hi - lo, 0).astype(np.int64)
    if segments.sum() == 0:
        return empty_mesh(tuple(camera))
    column = np.repeat(np.arange(len(x)), segments)
    first = np.cumsum(segments) - segments
    bottom = lo[column] + (np.arange(column.size) - first[column])
    centre = np.stack([x[column] + 0.5, bottom + 0.5 + phase[column], z[column] + 0.5], axis=-1)
    # Each quad faces the camera horizontally (a cylindrical billboard, as the game draws rain).
    to_cam = camera[[0, 2]] - centre[:, [0, 2]]
    to_cam /= np.maximum(np.linalg.norm(to_cam, axis=1, keepdims=True), 1e-6)
    normal = np.stack([to_cam[:, 0], np.zeros(len(centre)), to_cam[:, 1]], axis=-1)
    right = np.cross([0.0, 1.0, 0.0], normal) * 0.5
    up = np.array([0.0, 0.5, 0.0])
    corners = np.stack(
        [centre - right - up, centre + right - up, centre + right + up, centre - right + up], axis=1
    )
    colour = np.ones((len(corners), 4, 4))
    colour[..., 3] = 0.6 * scene.rain
    local = np.broadcast_to(_CUBE[0][1], (len(corners), 4, 2)).copy()
    flip = mirror[column]
    local[flip, :, 0] = 1.0 - local[flip, :, 0]
    uv, _ = _uv_in_tiles(np.full(len(corners), TILES["rain"]), local)
    tangent = right / np.linalg.norm(right, axis=1, keepdims=True)
    return _plain_mesh(corners - camera, normal, tangent, uv, colour, origin=tuple(camera))


def build_scene_meshes(
    scene: Scene,
    block_id: Callable[[str, Mapping[str, str]], int],
    *,
    sun_path_rotation: float = 0.0,
) -> dict[str, Mesh]:
    """Build every mesh a frame of ``scene`` draws, keyed by :data:`GEOMETRIES`.

    Args:
        scene: The scene; its world is generated (and cached) from ``scene.world``.
        block_id: Material ID for a block name and states (``-1`` when unmapped), stamped into
            ``mc_Entity.x`` of terrain vertices.
        sun_path_rotation: The pack's ``sunPathRotation`` in degrees, for the sun and moon quads.

    Returns:
        ``{geometry: Mesh}`` for every name in :data:`GEOMETRIES`; ``weather`` is empty without rain.
    """
    world = generate_world(scene.world)
    camera = np.asarray(scene.camera.position, dtype=np.float64)
    meshes = build_terrain_meshes(world, block_id, tuple(camera))
    meshes["sky"] = _sky_mesh(0.5 * scene.camera.far)
    meshes["sky_textured"] = _celestial_mesh(scene.time_ticks, sun_path_rotation, scene.camera.far)
    meshes["clouds"] = _cloud_mesh(scene, camera)
    meshes["weather"] = _rain_mesh(scene, world, camera)
    for name in ("sky", "sky_textured"):
        m = meshes[name]
        meshes[name] = Mesh(m.vertices, m.indices, m.regions, tuple(camera))
    return {name: meshes[name] for name in GEOMETRIES}


# ------------------------------------------------------------------------------------------------
# Culling
# ------------------------------------------------------------------------------------------------


def frustum_planes(view_proj: np.ndarray) -> np.ndarray:
    """The six clip planes ``(6, 4)`` (a, b, c, d; inside where ``a·x + b·y + c·z + d >= 0``)."""
    m = np.asarray(view_proj, dtype=np.float64)
    return np.array([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2], m[3] - m[2]])


def visible_regions(mesh: Mesh, view_proj: np.ndarray) -> list[Region]:
    """The regions of a mesh whose boxes touch the view frustum, in mesh order.

    Args:
        mesh: Any mesh from :func:`build_scene_meshes`.
        view_proj: ``projection @ view`` mapping the mesh's space (player space) to clip space, e.g.
            ``camera.view_projection(aspect)`` or the shadow projection × shadow model-view.

    Returns:
        The regions not entirely outside one of the six planes (conservative: a box that straddles
        a frustum corner may be kept).
    """
    if not mesh.regions:
        return []
    planes = frustum_planes(view_proj)
    lo = np.stack([r.bounds_min for r in mesh.regions]).astype(np.float64)
    hi = np.stack([r.bounds_max for r in mesh.regions]).astype(np.float64)
    normal = planes[:, :3]
    # The box corner furthest along each plane's normal decides whether it is wholly outside.
    far_corner = np.where(normal[None] >= 0.0, hi[:, None, :], lo[:, None, :])
    dist = np.einsum("rpk,pk->rp", far_corner, normal) + planes[None, :, 3]
    inside = np.all(dist >= 0.0, axis=1)
    return [r for r, keep in zip(mesh.regions, inside) if keep]
