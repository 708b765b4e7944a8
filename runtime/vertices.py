"""Turn per-quad arrays (corners, atlas UVs, normals, colours, light) into indexed meshes of the runtime's vertex record.

Every mesh is built in **player space** (world axes, origin at the scene camera), so a pass can use
``modelViewMatrix = gbufferModelView`` and ``chunkOffset = 0``; :attr:`Mesh.origin` records the
camera position that was subtracted. Triangles are counter-clockwise seen from the side their
normal points to (blocks: from outside; the sky: from inside).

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

:class:`Quads` batches are concatenated, sorted and written out by :func:`write_mesh`, one
:class:`Region` per group; :data:`CUBE` and :func:`quad` are the quad templates the terrain
(:mod:`enigma_runtime.terrain`) and sky (:mod:`enigma_runtime.sky`) meshers share.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Collection

import numpy as np

from .atlas import tile_uv_table
from .world import FACE_NORMALS

__all__ = [
    "ATTRIBUTES",
    "CUBE",
    "VERTEX_DTYPE",
    "Mesh",
    "Quads",
    "Region",
    "empty_mesh",
    "plain_mesh",
    "quad",
    "uv_in_tiles",
    "vertex_format",
    "write_mesh",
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


def quad(centre, right_half, up_half) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
        corners, uv, normal, tangent = quad(0.5 + n / 2.0, right / 2.0, up / 2.0)
        ao = np.zeros((4, 3, 3), dtype=np.int64)
        for k, (a, b) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
            ao[k, 0] = n + a * right
            ao[k, 1] = n + b * up
            ao[k, 2] = n + a * right + b * up
        out.append((corners, uv, normal, tangent, ao))
    return out


CUBE = _cube_templates()


# ------------------------------------------------------------------------------------------------
# Quad batches: parallel per-quad arrays, concatenated, sorted, then written out as vertices.
# ------------------------------------------------------------------------------------------------


@dataclass(slots=True)
class Quads:
    """Parallel per-quad arrays: one row per quad, four corners each."""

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
    def concat(parts: list[Quads]) -> Quads:
        return Quads(*(np.concatenate([getattr(p, f) for p in parts]) for f in Quads.__slots__))

    def take(self, order: np.ndarray) -> Quads:
        return Quads(*(getattr(self, f)[order] for f in Quads.__slots__))

    def __len__(self) -> int:
        return len(self.corners)


def uv_in_tiles(tiles: np.ndarray, local_uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map tile-local UVs ``(n, 4, 2)`` (or ``(4, 2)``) into the atlas; also return tile centres."""
    rect = tile_uv_table()[tiles]  # (n, 4)
    u0, v0, u1, v1 = (rect[:, i : i + 1] for i in range(4))
    local = np.broadcast_to(local_uv, (len(tiles), 4, 2))
    uv = np.stack([u0 + local[..., 0] * (u1 - u0), v0 + local[..., 1] * (v1 - v0)], axis=-1)
    mid = np.column_stack([(u0 + u1)[:, 0] / 2.0, (v0 + v1)[:, 0] / 2.0])
    return uv.astype(np.float32), mid.astype(np.float32)


def write_mesh(quads: Quads, origin: np.ndarray, groups: list[tuple[tuple[int, int], np.ndarray]]) -> Mesh:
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


def plain_mesh(corners, normals, tangents, uv, colour, light=(0.0, 15.0), origin=(0.0, 0.0, 0.0)) -> Mesh:
    """A mesh of quads that are not blocks: ``mc_Entity`` -1, no ``at_midBlock``, one region."""
    m = len(corners)
    if m == 0:
        return empty_mesh(origin)
    mid = uv.mean(axis=1)
    q = Quads(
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
    mesh = write_mesh(q, np.zeros(3), [((0, 0), np.arange(m))])
    mesh.vertices["at_midBlock"] = 0.0
    return Mesh(mesh.vertices, mesh.indices, mesh.regions, tuple(float(c) for c in origin))
