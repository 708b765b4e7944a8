"""Turn a scene's world into vertex/index arrays per geometry (terrain layers, sky, sun/moon, clouds, rain).

Every mesh is built in **player space** (world axes, origin at the scene camera), so a pass can use
``modelViewMatrix = gbufferModelView`` and ``chunkOffset = 0``; :attr:`Mesh.origin` records the
camera position that was subtracted. :func:`build_scene_meshes` builds every geometry a frame draws:

* the terrain layers from the world's blocks (:mod:`enigma_runtime.terrain`), grouped into culling
  regions of 4 × 4 chunks;
* the sky dome (with vanilla's sky colours as vertex colour, and the stars at night), sun and moon,
  clouds and rain (:mod:`enigma_runtime.sky`).

The vertex record and the :class:`Mesh`/:class:`Region` types are in :mod:`enigma_runtime.vertices`
and re-exported here. :func:`visible_regions` culls a mesh's regions against a view frustum.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from .scene import Scene
from .sky import celestial_mesh, cloud_mesh, rain_mesh, sky_mesh
from .terrain import REGION_BLOCKS, build_terrain_meshes
from .vertices import ATTRIBUTES, VERTEX_DTYPE, Mesh, Region, empty_mesh, vertex_format
from .world import generate_world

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
    "frustum_planes",
    "vertex_format",
    "visible_regions",
]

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
        sun_path_rotation: The pack's ``sunPathRotation`` in degrees, for the sun, moon and stars.

    Returns:
        ``{geometry: Mesh}`` for every name in :data:`GEOMETRIES`; ``weather`` is empty without rain.
    """
    world = generate_world(scene.world)
    camera = np.asarray(scene.camera.position, dtype=np.float64)
    meshes = build_terrain_meshes(world, block_id, tuple(camera))
    meshes["sky"] = sky_mesh(scene, sun_path_rotation)
    meshes["sky_textured"] = celestial_mesh(scene.time_ticks, sun_path_rotation, scene.camera.far, scene.rain)
    meshes["clouds"] = cloud_mesh(scene, camera)
    meshes["weather"] = rain_mesh(scene, world, camera)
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
