"""Turn a scene's sky, time of day and weather into meshes: the sky dome, stars, sun and moon quads, clouds and rain.

Each is built in player space around the scene camera (:mod:`enigma_runtime.vertices`), with
``mc_Entity`` -1 and one region; clouds follow the world's noise and grow with rain, and rain streaks
fill the columns around the camera while it rains.

The sky carries what vanilla Minecraft feeds ``gbuffers_skybasic`` as vertex colour, so a pack that
outputs ``gl_Color`` there sees the game's sky (:func:`sky_dome_colors`): the sky colour overhead
fading into the fog colour towards the horizon (vanilla's sky disc hangs 16 blocks above the eye and
is fogged over the render distance), the fog colour below the horizon, and at sunrise and sunset the
orange glow vanilla draws as a fan on the sun's side (:func:`sunrise_glow`). The sky pass draws
without blending, so the glow is composited into the dome's colours here, as vanilla's alpha blend
would; at night the stars (small quads turning with the sun's path, :func:`star_brightness`) are
added onto the dome colour behind them, as vanilla's additive blend would. Sky and fog colours come
from :func:`enigma_runtime.uniforms.sky_colors`, the one definition the uniforms use too. The sun and
moon quads carry vanilla's colour: white, fading out with rain.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import world as _world
from .atlas import TILES
from .scene import Scene, sun_direction
from .uniforms import celestial, sky_colors
from .vertices import CUBE, Mesh, empty_mesh, plain_mesh, quad, uv_in_tiles
from .world import FACE_NORMALS, World

__all__ = [
    "SKY_DISC_HEIGHT",
    "celestial_mesh",
    "cloud_mesh",
    "rain_mesh",
    "sky_dome_colors",
    "sky_mesh",
    "star_brightness",
    "sunrise_glow",
]

#: Height of vanilla's sky disc above the eye: overhead it is barely fogged, near the horizon
#: (where it lies beyond the render distance) it is the fog colour.
SKY_DISC_HEIGHT = 16.0

# Latitude rings of the dome, in degrees: sparse below the horizon (the fog colour only), dense
# just above it, where the fog fade and the sunrise glow change fastest.
_DOME_LATITUDES = np.concatenate([[-90.0, -60.0, -30.0, -10.0, -3.0], 90.0 * (np.arange(17) / 16.0) ** 2])
_DOME_SLICES = 48

# The sunrise glow fan (vanilla's geometry, in blocks): its opaque centre sits on the horizon 100
# blocks towards the sun's side; its transparent rim is a ring of radius 120 around the eye, raised
# by 40 × the glow's opacity on the sun's side and lowered opposite.
_GLOW_CENTRE, _GLOW_RING, _GLOW_RISE, _GLOW_SEGMENTS = 100.0, 120.0, 40.0, 16

_STAR_COUNT = 1500
_STAR_SEED = 0x5EED


def sunrise_glow(sky_angle: float) -> tuple[float, float, float, float] | None:
    """The colour and opacity at the centre of vanilla's sunrise/sunset glow, or None without one.

    The glow shows while the sun's height (the sine of its elevation) is within 0.4 of the horizon;
    it turns from red (sun below) to yellow (sun above), and is most opaque with the sun on the
    horizon.

    Examples:
        >>> sunrise_glow(0.0) is None           # noon
        True
        >>> r, g, b, a = sunrise_glow(0.25)     # the sun on the horizon at sunset
        >>> round(r, 3), round(g, 3), round(b, 3), round(a, 3)
        (0.85, 0.375, 0.2, 1.0)
    """
    height = math.cos(sky_angle * 2.0 * math.pi)
    if abs(height) > 0.4:
        return None
    t = height / 0.8 + 0.5  # 0 with the sun 0.4 below the horizon, 1 with it 0.4 above
    alpha = (1.0 - 0.99 * (1.0 - math.sin(t * math.pi))) ** 2
    return (0.7 + 0.3 * t, 0.2 + 0.7 * t * t, 0.2, alpha)


def star_brightness(sky_angle: float, rain: float = 0.0) -> float:
    """Vanilla's star brightness: 0 by day, rising through dusk to 0.5 at night, dimmed by rain.

    Examples:
        >>> star_brightness(0.0), star_brightness(0.5)
        (0.0, 0.5)
    """
    s = min(1.0, max(0.0, 1.0 - (math.cos(sky_angle * 2.0 * math.pi) * 2.0 + 0.25)))
    return s * s * 0.5 * (1.0 - min(1.0, max(0.0, rain)))


def _glow_fan(side: float, alpha: float) -> np.ndarray:
    """The glow fan's triangles ``(16, 3, 3)`` (centre first), on the east (``side`` 1) or west (-1)."""
    theta = np.linspace(0.0, 2.0 * math.pi, _GLOW_SEGMENTS + 1)
    ring = np.stack([_GLOW_RING * side * np.cos(theta), _GLOW_RISE * alpha * np.cos(theta),
                     _GLOW_RING * np.sin(theta)], axis=-1)
    centre = np.broadcast_to([_GLOW_CENTRE * side, 0.0, 0.0], (_GLOW_SEGMENTS, 3))
    return np.stack([centre, ring[:-1], ring[1:]], axis=1)


def _fan_weight(dirs: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Per direction ``(n, 3)``, the weight of the fan's centre vertex where the ray from the eye
    first meets the fan (its interpolated share of the centre's opacity), 0 where it misses."""
    v0 = tris[:, 0]
    e1, e2 = tris[:, 1] - v0, tris[:, 2] - v0
    p = np.cross(dirs[:, None, :], e2[None])
    det = np.einsum("nkj,kj->nk", p, e1)
    ok = np.abs(det) > 1e-9
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = -v0  # the eye relative to each triangle's first vertex
    u = np.einsum("nkj,kj->nk", p, s) * inv
    q = np.cross(s, e1)
    v = (dirs @ q.T) * inv
    t = np.einsum("kj,kj->k", e2, q)[None] * inv
    hit = ok & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > 0.0)
    first = np.argmin(np.where(hit, t, np.inf), axis=1)
    rows = np.arange(len(dirs))
    weight = 1.0 - u[rows, first] - v[rows, first]
    return np.where(hit[rows, first], np.clip(weight, 0.0, 1.0), 0.0)


def sky_dome_colors(directions: np.ndarray, world_time: float, rain: float = 0.0, far: float = 256.0) -> np.ndarray:
    """Vanilla's sky colour ``(n, 4)`` in the player-space ``directions`` ``(n, 3)`` from the eye.

    Args:
        directions: View directions (any length but zero).
        world_time: Time of day in ticks (``worldTime``).
        rain: Rain strength 0..1.
        far: The render distance in blocks (the sky disc is fogged over it).

    Returns:
        RGBA, alpha 1: ``skyColor`` mixed towards ``fogColor`` by a smoothstep of
        ``SKY_DISC_HEIGHT / (far * elevation sine)`` (all fog at and below the horizon), then the
        sunrise glow blended over by its interpolated opacity where its fan covers the direction.
    """
    d = np.asarray(directions, dtype=np.float64)
    d = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    sky, fog = (np.asarray(c, dtype=np.float64) for c in sky_colors(world_time, rain))
    up = d[:, 1]
    x = np.clip(SKY_DISC_HEIGHT / (max(far, 1e-6) * np.maximum(up, 1e-12)), 0.0, 1.0)
    fade = np.where(up > 0.0, x * x * (3.0 - 2.0 * x), 1.0)
    rgb = sky + (fog - sky) * fade[:, None]
    sky_angle = celestial(world_time).sky_angle
    glow = sunrise_glow(sky_angle)
    if glow is not None:
        # The fan lies on the side the sun is on: east (+X) in the morning, west in the evening.
        side = 1.0 if math.sin(sky_angle * 2.0 * math.pi) < 0.0 else -1.0
        # The fan never rises above 40 blocks in 100 from the eye: only low directions can meet it.
        low = np.abs(up) < 0.4
        weight = np.zeros(len(d))
        weight[low] = glow[3] * _fan_weight(d[low], _glow_fan(side, glow[3]))
        rgb = rgb + (np.asarray(glow[:3]) - rgb) * weight[:, None]
    return np.concatenate([rgb, np.ones((len(d), 1))], axis=1)


@functools.lru_cache(maxsize=1)
def _star_field() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fixed star directions ``(n, 3)`` (uniform over the sphere), half-sizes (at distance 1) and spins."""
    rng = np.random.default_rng(_STAR_SEED)
    dirs = rng.normal(size=(_STAR_COUNT, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    return dirs, (0.15 + 0.1 * rng.random(_STAR_COUNT)) / 100.0, rng.random(_STAR_COUNT) * 2.0 * math.pi


def _star_quads(radius: float, world_time: float, sun_path_rotation: float):
    """Corners ``(n, 4, 3)`` on the sphere of ``radius``, normals and tangents of the stars now."""
    cel = celestial(world_time, sun_path_rotation)
    # The stars turn with the sun: their frame maps x to the path's axis and y to the sun.
    frame = np.stack([cel.path_axis, cel.sun, np.cross(cel.path_axis, cel.sun)], axis=1)
    base, half, spin = _star_field()
    dirs = base @ frame.T
    ref = np.where(np.abs(dirs[:, 1:2]) < 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    a = np.cross(ref, dirs)
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(dirs, a)
    c, s = np.cos(spin)[:, None], np.sin(spin)[:, None]
    right = (a * c + b * s) * (half * radius)[:, None]
    up = (b * c - a * s) * (half * radius)[:, None]
    centre = dirs * radius
    # Seen from the eye (normal -dir): BL, BR, TR, TL counter-clockwise.
    corners = np.stack([centre - right - up, centre + right - up, centre + right + up, centre - right + up], axis=1)
    corners *= radius / np.linalg.norm(corners, axis=2, keepdims=True)
    tangents = right / np.linalg.norm(right, axis=1, keepdims=True)
    return corners, -dirs, tangents


def sky_mesh(scene: Scene, sun_path_rotation: float = 0.0) -> Mesh:
    """The sky dome around the camera (radius half the far plane), facing inwards, and the stars.

    Vertex colours are vanilla's sky (:func:`sky_dome_colors`) for the scene's time and rain; stars
    (present while :func:`star_brightness` is above 0) follow the dome's quads in the index buffer.
    """
    radius = 0.5 * scene.camera.far
    world_time = scene.time_ticks % 24000
    lat = np.radians(_DOME_LATITUDES)
    lon = np.linspace(0.0, 2.0 * math.pi, _DOME_SLICES + 1)
    la0, lo0 = np.meshgrid(lat[:-1], lon[:-1], indexing="ij")
    la1, lo1 = np.meshgrid(lat[1:], lon[1:], indexing="ij")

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
    corners = corners * radius
    brightness = star_brightness(celestial(world_time).sky_angle, scene.rain)
    if brightness > 0.0:
        star_corners, star_normals, star_tangents = _star_quads(radius, world_time, sun_path_rotation)
        corners = np.concatenate([corners, star_corners])
        normals = np.concatenate([normals, star_normals])
        tangents = np.concatenate([tangents, star_tangents])
    colour = sky_dome_colors(corners.reshape(-1, 3), world_time, scene.rain, scene.camera.far).reshape(-1, 4, 4)
    if brightness > 0.0:
        # Stars add onto the sky behind them, as vanilla's additive blend does.
        colour[-_STAR_COUNT:, :, :3] = np.minimum(colour[-_STAR_COUNT:, :, :3] + brightness, 1.0)
    uv, _ = uv_in_tiles(np.full(len(corners), TILES["white"]), np.full((4, 2), 0.5))
    return plain_mesh(corners, normals, tangents, uv, colour)


def celestial_mesh(time_ticks: int, sun_path_rotation: float, far: float, rain: float = 0.0) -> Mesh:
    """The sun and moon quads (sun first), textured with the atlas's ``sun`` and ``moon`` tiles.

    Vertex colour is vanilla's: white, with alpha ``1 - rain`` (the sky pass blends it away in rain).
    """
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
    colour = np.ones((2, 4, 4))
    colour[..., 3] = 1.0 - min(1.0, max(0.0, rain))
    return plain_mesh(corners, normals, tangents, uv, colour)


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
