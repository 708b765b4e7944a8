"""The built-in world's meshes, kept on disk across renders (content-addressed, like the build cache).

Meshing the scene's world (terrain faces, culling regions, sky, clouds, rain) costs ~0.5 s of a
preview render on a 2-core machine and gives the same arrays every time for the same inputs, so
:func:`scene_meshes` keeps them in the ``meshes`` namespace of :class:`enigma_pack.core.store.Store`
(checksummed, atomically written, LRU-evicted). The key is everything the meshes depend on: the
whole scene (camera, time, weather, world settings: any scene or world change misses), the pack's
material table (``mc_Entity`` IDs are stamped into terrain vertices), its ``sunPathRotation``, and
the runtime's own files (size and mtime of every module: an upgrade or an edit never reuses old
meshes). Entries are stored uncompressed (packing ~30 MB costs more than reading it). The values
the camera's block gives (``isEyeInWater``, ``eyeBrightness``: :func:`eye_environment`) are kept
beside them, so a render served from the store never generates the world. ``$ENIGMA_PACK_NO_CACHE``
turns both off.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

from enigma_pack.core.store import Store, cache_disabled, digest, files_fingerprint

__all__ = ["MESH_CACHE_VERSION", "eye_environment", "mesh_key", "scene_meshes"]

#: Bumped when the stored layout of meshes changes (the runtime fingerprint covers code edits).
MESH_CACHE_VERSION = "2"

_HERE = Path(__file__).resolve().parent
_FINGERPRINT: str | None = None


def runtime_fingerprint() -> str:
    """Size and mtime of every file of the runtime package (stat only, once per process)."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        _FINGERPRINT = files_fingerprint(_HERE, suffixes=(".py", ".yaml", ".glsl"))
    return _FINGERPRINT


def mesh_key(scene, materials: dict, sun_path_rotation: float) -> str:
    """The cache key of the meshes of ``scene`` for a pack's ``materials`` and ``sunPathRotation``.

    The scene's name is not part of it (two files describing the same scene share meshes).
    """
    return digest("meshes", MESH_CACHE_VERSION, runtime_fingerprint(),
                  repr(dataclasses.replace(scene, name="")),
                  json.dumps(materials, sort_keys=True, default=str), repr(float(sun_path_rotation)))


def scene_meshes(scene, materials: dict, sun_path_rotation: float, build: Callable[[], dict]) -> dict:
    """``build()``'s meshes for these inputs, from the store when it has them (and stored if not)."""
    if cache_disabled():
        return build()
    # Stored raw: a scene's meshes are ~30 MB that zlib takes 0.2 s to pack and 0.1 s to unpack.
    store = Store("meshes", MESH_CACHE_VERSION, compress=False)
    key = mesh_key(scene, materials, sun_path_rotation)
    meshes = store.get_object(key, dict)
    if meshes is None:
        meshes = build()
        if store.put_object(key, meshes):
            store.evict()
    return meshes


def eye_environment(scene, compute: Callable[[], dict | None]) -> dict | None:
    """``compute()``'s ``isEyeInWater``/``eyeBrightness`` for ``scene`` (the block around its camera),
    from the store when it has them: finding them generates the scene's whole world (~0.1 s), which
    a render whose meshes come from the store would otherwise do for these two values alone."""
    if cache_disabled():
        return compute()
    store = Store("meshes", MESH_CACHE_VERSION)
    key = digest("eye", MESH_CACHE_VERSION, runtime_fingerprint(), repr(dataclasses.replace(scene, name="")))
    hit = store.get_object(key, dict)
    if hit is not None:
        return hit.get("eye")
    value = compute()
    store.put_object(key, {"eye": value})
    return value
