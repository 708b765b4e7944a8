"""Turn a world's blocks into the three terrain meshes (solid, cutout, translucent), grouped by culling region.

Terrain is meshed with face culling: a cube face is dropped when its neighbour is an opaque cube,
or the same translucent block (water against water, glass against glass). The whole world is
culled in one vectorised pass; since the neighbour test looks across chunk borders the way the game
does, this is the same as meshing chunk by chunk. Faces are then grouped by 4 × 4-chunk region
(64 × 64 blocks) into one span per region and layer, the unit
:func:`enigma_runtime.mesh.visible_regions` culls. Translucent spans are ordered back to front from
the camera, and so are the faces inside them. Cross and torch shapes are drawn whole, lit by their
own cell. Vertex attributes are described in :mod:`enigma_runtime.vertices`.
"""

from __future__ import annotations

from typing import Callable, Mapping

import numpy as np

from . import world as _world
from .atlas import TILES, TORCH_STICK
from .vertices import CUBE, Mesh, Quads, empty_mesh, quad, uv_in_tiles, write_mesh
from .world import BLOCKS, FACE_NORMALS, World, light_levels

__all__ = ["REGION_BLOCKS", "build_terrain_meshes"]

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


def _shape_templates() -> dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]]:
    """Quads of the non-cube shapes in the unit cell, UVs already mapped inside the tile (0..1)."""
    cross = []
    lo, hi = 0.15, 0.85
    for a, b in (((lo, lo), (hi, hi)), ((lo, hi), (hi, lo))):
        centre = np.array([0.5, 0.5, 0.5])
        half = np.array([(b[0] - a[0]) / 2.0, 0.0, (b[1] - a[1]) / 2.0])
        up = np.array([0.0, 0.5, 0.0])
        cross.append(quad(centre, half, up))
        cross.append(quad(centre, -half, up))  # the back side, mirrored like the game's model
    torch = []
    x0, y0, x1, y1 = TORCH_STICK
    w, tall = (x1 - x0) / 2.0, 10.0 / 16.0
    for n in FACE_NORMALS.astype(np.float64):
        if n[1] < 0:
            continue  # the bottom rests on a block
        if n[1] > 0:
            corners, uv, normal, tangent = quad((0.5, tall, 0.5), (w, 0, 0), (0, 0, -w))
            uv = np.column_stack([x0 + uv[:, 0] * (x1 - x0), y0 + uv[:, 1] * (2.0 / 16.0)])
        else:
            up = np.array([0.0, tall / 2.0, 0.0])
            right = np.cross(-n, [0.0, 1.0, 0.0]) * w
            corners, uv, normal, tangent = quad(0.5 + n * w + up, right, up)
            uv = np.column_stack([x0 + uv[:, 0] * (x1 - x0), y0 + uv[:, 1] * (y1 - y0)])
        torch.append((corners, uv, normal, tangent))
    return {"cross": cross, "torch": torch}


_SHAPES = _shape_templates()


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
) -> list[Quads]:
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
    for f, (corners, uv_local, normal, tangent, ao_off) in enumerate(CUBE):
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
        uv, mid = uv_in_tiles(tiles, uv_local)
        tint = np.where(tables.tinted[kind, f], tables.tint[kind], 0)
        temp = temperature[x, z] if temperature is not None else np.full(len(x), 0.5, np.float32)
        rgb = _tint_colours(tint, temp)[:, None, :] * _AO_LEVELS[ao][..., None]
        colour = np.concatenate([rgb, np.ones((len(x), 4, 1), np.float32)], axis=-1)
        parts.append(
            Quads(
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


def _water_undersides(tops: Quads, is_water, x, y, z, padded, block_pad, sky_pad) -> Quads:
    sel = is_water & ~(padded[x + 1, y + 2, z + 1] == _world.WATER)
    base = tops.take(np.nonzero(sel)[0])
    corners, uv_local, normal, tangent, _ = CUBE[3]  # the down face, moved up to the surface
    m = len(base)
    cell = base.block_centre - 0.5
    quad_corners = cell[:, None, :] + corners[None] + np.array([0.0, _WATER_SURFACE, 0.0])
    xs, ys, zs = x[sel] + 1, y[sel] + 1, z[sel] + 1
    own = np.stack([block_pad[xs, ys, zs], sky_pad[xs, ys, zs]], axis=-1)  # the water cell itself
    tiles = np.full(m, TILES["water"])
    uv, mid = uv_in_tiles(tiles, uv_local)
    return Quads(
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


def _shape_quads(world: World, tables: _Tables, block_light, sky_light) -> list[Quads]:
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
            uv, mid = uv_in_tiles(tiles, uv_local)
            parts.append(
                Quads(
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


def _group_terrain(quads: Quads, layer: np.ndarray, camera: np.ndarray) -> dict[str, Mesh]:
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
        out[name] = write_mesh(quads, camera, groups)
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
    quads = Quads.concat(parts)
    kinds = np.concatenate([_kinds_of(p, world) for p in parts])
    return _group_terrain(quads, tables.layer[kinds], camera)


def _kinds_of(q: Quads, world: World) -> np.ndarray:
    cell = np.floor(q.block_centre).astype(np.int64)
    return world.blocks[cell[:, 0], cell[:, 1], cell[:, 2]]
