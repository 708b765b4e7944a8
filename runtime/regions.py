"""Turn a frame's terrain meshes into culling-region boxes, cull counts and a region overlay image.

:func:`terrain_boxes`, :func:`cull_stats` and :func:`region_overlay` show the terrain culling regions,
green where the culling camera sees them and red where it culls them (``--debug regions``,
``--cull-camera``); :func:`box_visibility` is the frustum test the pipeline culls with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PIL import Image, ImageDraw

from .mesh import frustum_planes

__all__ = [
    "CullStats",
    "RegionBox",
    "box_visibility",
    "camera_world_to_clip",
    "cull_stats",
    "overlay_regions",
    "region_overlay",
    "terrain_boxes",
]

@dataclass(frozen=True, slots=True)
class RegionBox:
    """The box of one terrain culling region over every terrain layer, in world coordinates.

    Attributes:
        key: Region coordinates ``(x // 64, z // 64)``.
        lo: ``(3,)`` lower corner.
        hi: ``(3,)`` upper corner.
    """

    key: tuple[int, int]
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class CullStats:
    """Terrain regions the culling camera keeps and drops.

    Attributes:
        visible: Regions whose box touches the culling frustum.
        culled: Regions wholly outside it.
    """

    visible: int
    culled: int

    @property
    def total(self) -> int:
        return self.visible + self.culled


_TERRAIN = ("terrain_solid", "terrain_cutout", "terrain_translucent")


def terrain_boxes(meshes: dict) -> list[RegionBox]:
    """One :class:`RegionBox` per terrain region key, the union of the layers' boxes, sorted by key."""
    boxes: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}
    for name in _TERRAIN:
        mesh = (meshes or {}).get(name)
        if mesh is None:
            continue
        origin = np.asarray(getattr(mesh, "origin", (0.0, 0.0, 0.0)), np.float64)
        for r in getattr(mesh, "regions", None) or []:
            if int(getattr(r, "count", 0)) <= 0:
                continue
            key = tuple(getattr(r, "key", (0, 0)))
            lo = np.asarray(r.bounds_min, np.float64) + origin
            hi = np.asarray(r.bounds_max, np.float64) + origin
            if key in boxes:
                lo, hi = np.minimum(lo, boxes[key][0]), np.maximum(hi, boxes[key][1])
            boxes[key] = (lo, hi)
    return [RegionBox(k, tuple(map(float, lo)), tuple(map(float, hi)))  # type: ignore[arg-type]
            for k, (lo, hi) in sorted(boxes.items())]


def camera_world_to_clip(camera, aspect: float) -> np.ndarray:
    """World -> clip matrix (float64) of a scene camera."""
    proj = np.asarray(camera.projection_matrix(aspect), np.float64)
    return proj @ np.asarray(camera.world_view_matrix(), np.float64)


def box_visibility(boxes: list[RegionBox], world_to_clip: np.ndarray) -> np.ndarray:
    """Per box, whether it touches the frustum of ``world_to_clip`` (the test the pipeline culls with)."""
    if not boxes:
        return np.zeros(0, bool)
    planes = frustum_planes(world_to_clip)
    lo = np.array([b.lo for b in boxes], np.float64)
    hi = np.array([b.hi for b in boxes], np.float64)
    normal = planes[:, :3]
    far_corner = np.where(normal[None] >= 0.0, hi[:, None, :], lo[:, None, :])
    dist = np.einsum("rpk,pk->rp", far_corner, normal) + planes[None, :, 3]
    return np.all(dist >= 0.0, axis=1)


def _last_scene(pipeline):
    cache = pipeline.scene_meshes
    if cache is None:
        return None, {}
    return cache.scene, cache.meshes or {}


def _cull_camera(pipeline, scene):
    own = getattr(pipeline, "cull_camera", None)
    return own if own is not None else getattr(scene, "camera", None)


def cull_stats(pipeline) -> CullStats:
    """Terrain regions of the last rendered frame that the culling camera keeps and drops.

    The culling camera is ``pipeline.cull_camera`` when set, else the scene camera.
    """
    scene, meshes = _last_scene(pipeline)
    camera = _cull_camera(pipeline, scene)
    boxes = terrain_boxes(meshes)
    if camera is None or not boxes:
        return CullStats(0, 0)
    w, h = pipeline.size
    visible = box_visibility(boxes, camera_world_to_clip(camera, w / h))
    return CullStats(int(visible.sum()), int((~visible).sum()))


_BOX_EDGES = ((0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7))
_GREEN, _RED, _YELLOW = (40, 230, 60), (235, 40, 40), (250, 220, 40)


def _box_corners(lo, hi) -> np.ndarray:
    pick = [(hi if i & 1 else lo, hi if i & 2 else lo, hi if i & 4 else lo) for i in range(8)]
    corners = [[x[0], y[1], z[2]] for x, y, z in pick]
    return np.array(corners, np.float64)


def _clip_segment(a: np.ndarray, b: np.ndarray):
    """Liang-Barsky in homogeneous clip space against the near, left, right, bottom and top planes."""
    t0, t1 = 0.0, 1.0
    for sign, axis in ((1, 2), (1, 0), (-1, 0), (1, 1), (-1, 1)):
        # Inside where w + sign * coord >= 0.
        da = a[3] + sign * a[axis]
        db = b[3] + sign * b[axis]
        if da < 0 and db < 0:
            return None
        if da < 0 or db < 0:
            t = da / (da - db)
            if da < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return None
    return a + (b - a) * t0, a + (b - a) * t1


def _project_lines(segments_world: list[tuple[np.ndarray, np.ndarray]], world_to_clip: np.ndarray,
                   size: tuple[int, int]) -> list[list[tuple[float, float]]]:
    w, h = size
    out = []
    for pa, pb in segments_world:
        a = world_to_clip @ np.append(pa, 1.0)
        b = world_to_clip @ np.append(pb, 1.0)
        clipped = _clip_segment(a, b)
        if clipped is None:
            continue
        pts = []
        for c in clipped:
            wc = c[3] if abs(c[3]) > 1e-9 else 1e-9
            x, y = c[0] / wc, c[1] / wc
            pts.append(((x * 0.5 + 0.5) * w, (0.5 - y * 0.5) * h))
        out.append(pts)
    return out


def _frustum_segments(camera, aspect: float) -> list[tuple[np.ndarray, np.ndarray]]:
    inv = np.linalg.inv(camera_world_to_clip(camera, aspect))
    corners = []
    for i in range(8):
        ndc = np.array([1.0 if i & 1 else -1.0, 1.0 if i & 2 else -1.0, 1.0 if i & 4 else -1.0, 1.0])
        p = inv @ ndc
        corners.append(p[:3] / p[3])
    return [(corners[i], corners[j]) for i, j in _BOX_EDGES]


def overlay_regions(image: np.ndarray, boxes: list[RegionBox], visible: np.ndarray, world_to_clip: np.ndarray,
                    frustum: list[tuple[np.ndarray, np.ndarray]] | None = None) -> np.ndarray:
    """Draw region boxes over an image: green where ``visible``, red where culled.

    Args:
        image: ``(H, W, 3|4)`` uint8, top row first (the render).
        boxes: World-space boxes (:func:`terrain_boxes`).
        visible: Per box, kept by the culling camera (:func:`box_visibility`).
        world_to_clip: The render camera's world -> clip matrix (the image's projection).
        frustum: World-space segments of the culling camera's frustum, drawn yellow.

    Returns:
        A new image of the same shape; the lines are clipped at the near plane and the image edge.
    """
    h, w = image.shape[:2]
    pil = Image.fromarray(np.ascontiguousarray(image[..., :3], dtype=np.uint8), "RGB")
    draw = ImageDraw.Draw(pil)
    width = max(1, round(h / 240))
    # Culled boxes first, so a visible box's edges stay on top where they overlap.
    for want in (False, True):
        for box, keep in zip(boxes, visible):
            if bool(keep) != want:
                continue
            c = _box_corners(box.lo, box.hi)
            for line in _project_lines([(c[i], c[j]) for i, j in _BOX_EDGES], world_to_clip, (w, h)):
                draw.line(line, fill=_GREEN if keep else _RED, width=width)
    for line in _project_lines(frustum or [], world_to_clip, (w, h)):
        draw.line(line, fill=_YELLOW, width=width)
    out = np.array(image, copy=True)
    out[..., :3] = np.asarray(pil)
    return out


def region_overlay(pipeline, image: np.ndarray) -> np.ndarray:
    """The last frame's image with its terrain regions drawn over it (see :func:`overlay_regions`).

    Regions are classified by the culling camera (``pipeline.cull_camera``, else the scene camera)
    and drawn with the scene camera; a separate culling camera's frustum is drawn too.
    """
    scene, meshes = _last_scene(pipeline)
    camera = getattr(scene, "camera", None)
    if camera is None:
        return np.array(image, copy=True)
    w, h = pipeline.size
    aspect = w / h
    boxes = terrain_boxes(meshes)
    cull = _cull_camera(pipeline, scene)
    visible = box_visibility(boxes, camera_world_to_clip(cull, aspect))
    frustum = _frustum_segments(cull, aspect) if cull is not camera else None
    return overlay_regions(image, boxes, visible, camera_world_to_clip(camera, aspect), frustum)
