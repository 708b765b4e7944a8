"""Turn a scene's sky, time of day and weather into meshes: the sky sphere, sun and moon quads, clouds and rain.

Each is built in player space around the scene camera (:mod:`enigma_runtime.vertices`), with
``mc_Entity`` -1 and one region; clouds follow the world's noise and grow with rain, and rain streaks
fill the columns around the camera while it rains.
"""

from __future__ import annotations

import math

import numpy as np

from . import world as _world
from .atlas import TILES
from .scene import Scene, sun_direction
from .vertices import CUBE, Mesh, empty_mesh, plain_mesh, quad, uv_in_tiles
from .world import FACE_NORMALS, World

__all__ = ["celestial_mesh", "cloud_mesh", "rain_mesh", "sky_mesh"]


def sky_mesh(radius: float, stacks: int = 16, slices: int = 32) -> Mesh:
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
    uv, _ = uv_in_tiles(np.full(len(corners), TILES["white"]), np.full((4, 2), 0.5))
    colour = np.ones((len(corners), 4, 4))
    return plain_mesh(corners * radius, normals, tangents, uv, colour)


def celestial_mesh(time_ticks: int, sun_path_rotation: float, far: float) -> Mesh:
    distance = min(100.0, 0.5 * far)
    sun = np.asarray(sun_direction(time_ticks, sun_path_rotation))
    phi = math.radians(sun_path_rotation)
    axis = np.array([0.0, math.sin(phi), math.cos(phi)])  # the axis the sun circles about
    quads = []
    for direction, half, tile in ((sun, 0.3, "sun"), (-sun, 0.2, "moon")):
        right = np.cross(direction, axis)
        quads.append((*quad(direction * distance, right * half * distance, axis * half * distance), tile))
    corners = np.stack([q[0] for q in quads])
    uv = np.stack([uv_in_tiles(np.array([TILES[q[4]]]), q[1])[0][0] for q in quads])
    normals = np.stack([q[2] for q in quads])
    tangents = np.stack([q[3] for q in quads])
    return plain_mesh(corners, normals, tangents, uv, np.ones((2, 4, 4)))


_CLOUD_CELL = 12.0
_CLOUD_THICKNESS = 4.0
_CLOUD_SHADE = (0.9, 0.9, 1.0, 0.7, 0.8, 0.8)  # per face, FACE_NAMES order, as the game shades them


def cloud_mesh(scene: Scene, camera: np.ndarray) -> Mesh:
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
    for f, (unit_corners, _, normal, tangent, _) in enumerate(CUBE):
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
    uv, _ = uv_in_tiles(np.full(len(corners), TILES["cloud"]), CUBE[0][1])
    normals, tangents = np.concatenate(normals), np.concatenate(tangents)
    return plain_mesh(corners, normals, tangents, uv, colour, origin=tuple(camera))


_RAIN_RADIUS = 10
_RAIN_SPAN = 12.0  # rain is drawn this far above and below the eye, in one-block segments


def rain_mesh(scene: Scene, world: World, camera: np.ndarray) -> Mesh:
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
    local = np.broadcast_to(CUBE[0][1], (len(corners), 4, 2)).copy()
    flip = mirror[column]
    local[flip, :, 0] = 1.0 - local[flip, :, 0]
    uv, _ = uv_in_tiles(np.full(len(corners), TILES["rain"]), local)
    tangent = right / np.linalg.norm(right, axis=1, keepdims=True)
    return plain_mesh(corners - camera, normal, tangent, uv, colour, origin=tuple(camera))
