"""The on-disk cache of the built-in world's meshes: any input change misses, a hit gives the same
arrays the mesher builds, a damaged entry is rebuilt (no GL needed)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from enigma_runtime import meshcache
from enigma_runtime.mesh import build_scene_meshes
from enigma_runtime.scene import Scene, WorldSettings

MATERIALS = {"blocks": [{"id": 10, "names": ["minecraft:grass_block"]}]}
SMALL = Scene(world=WorldSettings(size_chunks=2, height=96))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.delenv("ENIGMA_PACK_NO_CACHE", raising=False)
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path))
    return tmp_path


def _block_id(name, states=None):
    return 10 if name.endswith("grass_block") else -1


@pytest.mark.parametrize("change", [
    lambda s: dataclasses.replace(s, camera=dataclasses.replace(s.camera, position=(10.5, 80.0, 9.5))),
    lambda s: dataclasses.replace(s, camera=dataclasses.replace(s.camera, far=64.0)),
    lambda s: dataclasses.replace(s, time_ticks=18000),
    lambda s: dataclasses.replace(s, rain=1.0),
    lambda s: dataclasses.replace(s, world=dataclasses.replace(s.world, seed=2)),
    lambda s: dataclasses.replace(s, world=dataclasses.replace(s.world, tree_density=0.0)),
    lambda s: dataclasses.replace(s, world=dataclasses.replace(s.world, cloud_height=128.0)),
], ids=["camera", "far", "time", "rain", "seed", "trees", "clouds"])
def test_any_scene_or_world_change_misses(change):
    base = meshcache.mesh_key(SMALL, MATERIALS, 0.0)
    assert meshcache.mesh_key(change(SMALL), MATERIALS, 0.0) != base
    # ... and so do the pack's inputs, while the scene's name alone does not matter.
    assert meshcache.mesh_key(SMALL, {"blocks": []}, 0.0) != base
    assert meshcache.mesh_key(SMALL, MATERIALS, 30.0) != base
    assert meshcache.mesh_key(dataclasses.replace(SMALL, name="another"), MATERIALS, 0.0) == base


def test_a_hit_gives_the_arrays_the_mesher_builds_and_builds_nothing(cache):
    built = []

    def build():
        built.append(1)
        return build_scene_meshes(SMALL, _block_id)

    first = meshcache.scene_meshes(SMALL, MATERIALS, 0.0, build)
    second = meshcache.scene_meshes(SMALL, MATERIALS, 0.0, build)
    assert len(built) == 1
    assert set(first) == set(second)
    for name in first:
        a, b = first[name], second[name]
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.indices, b.indices)
        assert a.origin == b.origin and len(a.regions) == len(b.regions)
        for ra, rb in zip(a.regions, b.regions):
            assert (ra.first, ra.count, ra.key) == (rb.first, rb.count, rb.key)
            assert np.array_equal(ra.bounds_min, rb.bounds_min) and np.array_equal(ra.bounds_max, rb.bounds_max)
    other = dataclasses.replace(SMALL, time_ticks=13000)
    meshcache.scene_meshes(other, MATERIALS, 0.0, lambda: build_scene_meshes(other, _block_id))
    meshcache.scene_meshes(SMALL, MATERIALS, 30.0, build)
    assert len(built) == 2  # another input: built again


def test_a_damaged_entry_is_rebuilt(cache):
    calls = []

    def build():
        calls.append(1)
        return build_scene_meshes(SMALL, _block_id)

    meshcache.scene_meshes(SMALL, MATERIALS, 0.0, build)
    # The entries (the store's ledger, `.usage`, is no entry).
    entries = [p for p in (cache / f"meshes-{meshcache.MESH_CACHE_VERSION}").rglob("*") if p.is_file() and not p.name.startswith(".")]
    assert len(entries) == 1
    entries[0].write_bytes(entries[0].read_bytes()[:-10])
    again = meshcache.scene_meshes(SMALL, MATERIALS, 0.0, build)
    assert len(calls) == 2 and again["terrain_solid"].vertices.size > 0


def test_no_cache_builds_every_time(cache, monkeypatch):
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    calls = []
    for _ in range(2):
        meshcache.scene_meshes(SMALL, MATERIALS, 0.0, lambda: calls.append(1) or {})
    assert len(calls) == 2
    assert not (cache / f"meshes-{meshcache.MESH_CACHE_VERSION}").exists()
