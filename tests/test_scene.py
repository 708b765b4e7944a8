"""Runtime scene side, no GL: scene YAML, camera maths, voxel world, light, meshing, culling, atlas."""

from __future__ import annotations

import hashlib
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from enigma_runtime import atlas, mesh, scene, world
from enigma_runtime.mesh import (
    VERTEX_DTYPE,
    Mesh,
    Region,
    build_scene_meshes,
    build_terrain_meshes,
    visible_regions,
)
from enigma_runtime.scene import Camera, Scene, SceneError, WorldSettings, load_scene, parse_scene
from enigma_runtime.world import BLOCKS, World, block_index, generate_world, light_levels

#: sha256 of the default world's block array. Changing the generator changes every golden image:
#: update this on purpose, together with the goldens.
DEFAULT_WORLD_SHA256 = "8ea1e43c46b5fc3df35f03d40316796c9305eaaa79eaf8138ff4e72abbe6ee2f"

MATERIALS = {
    "minecraft:stone": 1,
    "minecraft:water": 8,
    "minecraft:oak_leaves": 18,
    "minecraft:glowstone": 89,
}


def lookup(name, states):
    return MATERIALS.get(name, -1)


@pytest.fixture(scope="module")
def default_world() -> World:
    return generate_world(WorldSettings())


@pytest.fixture(scope="module")
def default_meshes() -> dict[str, Mesh]:
    return build_scene_meshes(load_scene("default"), lookup)


def hand_made(cells: dict[tuple[int, int, int], str], shape=(4, 4, 4)) -> World:
    blocks = np.zeros(shape, dtype=np.uint8)
    for pos, name in cells.items():
        blocks[pos] = block_index(name)
    return World(blocks=blocks, sea_level=0)


def quads(m: Mesh) -> int:
    return len(m.vertices) // 4


# ------------------------------------------------------------------------------------------------
# Scenes
# ------------------------------------------------------------------------------------------------


def test_builtin_scenes_are_listed():
    assert {"default", "sunset", "underwater", "rain"} <= set(scene.builtin_scenes())


@pytest.mark.parametrize("name", ["default", "sunset", "underwater", "rain"], ids=str)
def test_builtin_scene_loads(name):
    s = load_scene(name)
    assert s.name == name
    assert s.size == (320, 180)
    assert 0.0 <= s.rain <= 1.0


def test_none_and_default_are_the_same_scene():
    assert load_scene(None) == load_scene("default")


@pytest.mark.parametrize(
    ("name", "check"),
    [
        ("sunset", lambda s: 11500 <= s.time_ticks <= 13000),
        ("underwater", lambda s: s.camera.position[1] < s.world.sea_level),
        ("rain", lambda s: s.rain > 0.5),
    ],
    ids=["sunset-time", "underwater-below-sea", "rain-strength"],
)
def test_builtin_scene_models_its_subject(name, check):
    assert check(load_scene(name))


def test_underwater_camera_is_in_water():
    s = load_scene("underwater")
    assert generate_world(s.world).block_at(s.camera.position).name == "minecraft:water"


def test_scene_file_by_path_takes_the_stem_as_name(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("camera: {position: [1, 2, 3], yaw: 45}\ntime_ticks: 100\nsize: 64x36\n", "utf-8")
    s = load_scene(path)
    got = (s.name, s.camera.position, s.camera.yaw, s.time_ticks, s.size)
    assert got == ("mine", (1.0, 2.0, 3.0), 45.0, 100, (64, 36))
    assert load_scene(str(path)) == s


def test_empty_file_is_the_default_scene():
    assert parse_scene("", default_name="x") == Scene(name="x")


@pytest.mark.parametrize(
    ("text", "fragment", "line"),
    [
        ("camera: {yaw: [1", "Invalid YAML", 1),
        ("camera:\n  yaw: abc\n", "`camera.yaw` must be a number, got `abc`", 2),
        ("camerra: {}\n", "Unknown key `camerra`; did you mean `camera`?", 1),
        ("camera:\n  fvo: 60\n", "Unknown key `camera.fvo`; did you mean `camera.fov`?", 2),
        ("rain: 1.5\n", "`rain` must be at most 1.0", 1),
        ("rain: true\n", "`rain` must be a number", 1),
        ("time_ticks: 1.5\n", "`time_ticks` must be an integer", 1),
        ("size: big\n", "`size` must be `WIDTHxHEIGHT`", 1),
        ("size: 0x10\n", "`size` must be from 1x1", 1),
        ("camera: [1, 2]\n", "`camera` must be a mapping", 1),
        ("- 1\n- 2\n", "`scene` must be a mapping", 1),
        ("camera: {position: [1, 2]}\n", "`camera.position` must be a list of three numbers", 1),
        ("camera: {pitch: 95}\n", "`camera.pitch` must be at most 90.0", 1),
        ("camera: {near: 0}\n", "`camera.near` must be above 0.0", 1),
        ("camera: {near: 10, far: 5}\n", "`camera.far` (5.0) must exceed `camera.near` (10.0)", 1),
        ("camera: {look_at: [0, 0, 1], yaw: 3}\n", "`camera.yaw` cannot be combined with", 1),
        ("world: {size_chunks: 0}\n", "`world.size_chunks` must be from 1 to 32", 1),
        ("world: {sea_level: 125}\n", "must be at least 8 below `world.height`", 1),
        ("name: x\nname: y\n", "Key `name` is given twice", 2),
    ],
    ids=[
        "yaml-syntax", "not-a-number", "unknown-top-key", "unknown-camera-key", "rain-range",
        "bool-is-not-number", "ticks-integer", "size-text", "size-range", "camera-not-mapping",
        "root-not-mapping", "position-length", "pitch-range", "near-zero", "far-below-near",
        "look-at-with-yaw", "size-chunks-range", "sea-level-high", "duplicate-key",
    ],
)
def test_bad_scene_yaml_is_a_scene_error(text, fragment, line):
    with pytest.raises(SceneError) as info:
        parse_scene(text, path="scenes/bad.yaml")
    err = info.value
    assert fragment in err.message
    assert err.line == line
    assert str(err).startswith(f"scenes/bad.yaml:{line}:")
    assert not err.message.endswith(".")


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [("defualt", "Unknown scene `defualt`; did you mean `default`?"), ("nope/missing.yaml", "not found")],
    ids=["did-you-mean", "missing-file"],
)
def test_unknown_scene_is_a_scene_error(spec, fragment):
    with pytest.raises(SceneError) as info:
        load_scene(spec)
    assert fragment in str(info.value)


def test_undecodable_file_is_a_scene_error(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneError):
        load_scene(path)


# ------------------------------------------------------------------------------------------------
# Camera maths
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("yaw", "pitch", "forward"),
    [
        (0, 0, (0, 0, 1)),
        (90, 0, (-1, 0, 0)),
        (180, 0, (0, 0, -1)),
        (-90, 0, (1, 0, 0)),
        (0, 90, (0, -1, 0)),
        (0, -90, (0, 1, 0)),
    ],
    ids=["south", "west", "north", "east", "down", "up"],
)
def test_view_matrix_maps_the_look_direction_to_minus_z(yaw, pitch, forward):
    cam = Camera(position=(5.0, 6.0, 7.0), yaw=yaw, pitch=pitch)
    v = cam.view_matrix().astype(np.float64)
    np.testing.assert_allclose(v[:3, :3] @ v[:3, :3].T, np.identity(3), atol=1e-6)
    np.testing.assert_allclose(v @ np.array([*forward, 0.0]), [0, 0, -1, 0], atol=1e-6)
    np.testing.assert_allclose(cam.look_vector(), forward, atol=1e-6)
    assert np.linalg.det(v[:3, :3]) == pytest.approx(1.0, abs=1e-6)  # right-handed, no mirror
    # The world matrix is the same rotation after moving the camera to the origin.
    world_point = np.array([5.0, 6.0, 7.0, 1.0]) + np.array([*forward, 0.0]) * 3.0
    np.testing.assert_allclose(cam.world_view_matrix() @ world_point, [0, 0, -3, 1], atol=1e-5)


def test_view_matrix_keeps_up_up_and_east_left_when_facing_south():
    v = Camera(yaw=0.0, pitch=0.0).view_matrix()
    assert (v @ np.array([0.0, 1.0, 0.0, 0.0]))[1] == pytest.approx(1.0)
    assert (v @ np.array([1.0, 0.0, 0.0, 0.0]))[0] == pytest.approx(-1.0)  # east is on the left


def test_projection_maps_near_and_far_to_the_depth_range():
    cam = Camera(near=0.5, far=100.0, fov=90.0)
    p = cam.projection_matrix(2.0).astype(np.float64)
    for distance, ndc in ((0.5, -1.0), (100.0, 1.0)):
        clip = p @ np.array([0.0, 0.0, -distance, 1.0])
        assert clip[2] / clip[3] == pytest.approx(ndc, abs=1e-5)
    edge = p @ np.array([2.0, 1.0, -1.0, 1.0])  # 45 degrees up and the aspect-widened right edge
    assert edge[0] / edge[3] == pytest.approx(1.0) and edge[1] / edge[3] == pytest.approx(1.0)


def test_look_at_gives_yaw_and_pitch():
    s = parse_scene("camera: {position: [0, 10, 0], look_at: [10, 0, 0]}")
    assert s.camera.yaw == pytest.approx(-90.0)
    assert s.camera.pitch == pytest.approx(45.0)


@pytest.mark.parametrize(
    ("ticks", "expected"),
    [(0, (1, 0, 0)), (6000, (0, 1, 0)), (12000, None), (18000, (0, -1, 0))],
    ids=["sunrise-east", "noon-up", "sunset-west", "midnight-down"],
)
def test_sun_direction_follows_the_day(ticks, expected):
    d = np.array(scene.sun_direction(ticks))
    assert np.linalg.norm(d) == pytest.approx(1.0)
    if expected is None:
        assert d[0] < -0.9 and 0.0 < d[1] < 0.3
    elif ticks == 0:
        assert d[0] > 0.9 and abs(d[1]) < 0.3
    else:
        np.testing.assert_allclose(d, expected, atol=1e-6)


def test_sun_path_rotation_tilts_the_path_out_of_the_east_west_plane():
    assert scene.sun_direction(6000)[2] == pytest.approx(0.0)
    tilted = scene.sun_direction(6000, 30.0)
    assert abs(tilted[2]) == pytest.approx(0.5)
    assert tilted[1] == pytest.approx(math.cos(math.radians(30.0)))


# ------------------------------------------------------------------------------------------------
# World
# ------------------------------------------------------------------------------------------------


def test_same_settings_give_identical_worlds(default_world):
    again = generate_world.__wrapped__(WorldSettings())
    assert again is not default_world
    assert np.array_equal(again.blocks, default_world.blocks)
    assert np.array_equal(again.heightmap, default_world.heightmap)
    assert np.array_equal(light_levels(again)[0], light_levels(default_world)[0])
    assert dict(again.features) == dict(default_world.features)


def test_default_world_hash_is_pinned(default_world):
    assert default_world.blocks.shape == (128, 128, 128)
    assert hashlib.sha256(default_world.blocks.tobytes()).hexdigest() == DEFAULT_WORLD_SHA256


def test_world_is_identical_in_a_fresh_process(default_world):
    code = textwrap.dedent(
        """
        import hashlib
        from enigma_runtime.scene import WorldSettings
        from enigma_runtime.world import generate_world
        print(hashlib.sha256(generate_world(WorldSettings()).blocks.tobytes()).hexdigest())
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    out = out.stdout.strip()
    assert out == hashlib.sha256(default_world.blocks.tobytes()).hexdigest()


@pytest.mark.parametrize("seed", [2, 3], ids=lambda s: f"seed{s}")
def test_another_seed_gives_another_world(default_world, seed):
    other = generate_world(WorldSettings(seed=seed))
    assert not np.array_equal(other.blocks, default_world.blocks)


def test_generated_arrays_are_read_only(default_world):
    with pytest.raises(ValueError):
        default_world.blocks[0, 0, 0] = 0


@pytest.mark.parametrize("name", [b.name for b in BLOCKS], ids=lambda n: n.split(":")[1])
@pytest.mark.parametrize(
    "settings", [WorldSettings(), WorldSettings(seed=7, size_chunks=4)], ids=["default", "seed7-4chunks"]
)
def test_every_block_kind_is_present(settings, name):
    assert np.any(generate_world(settings).blocks == block_index(name))


def test_block_list_covers_the_layers_and_lights():
    layers = {b.layer for b in BLOCKS}
    assert {"solid", "cutout", "translucent"} <= layers
    assert {b.name for b in BLOCKS if b.layer == "cutout"} >= {"minecraft:oak_leaves"}
    translucent = {b.name for b in BLOCKS if b.layer == "translucent"}
    assert translucent >= {"minecraft:glass", "minecraft:ice", "minecraft:water"}
    assert {b.name for b in BLOCKS if b.emission > 0} == {"minecraft:glowstone", "minecraft:torch"}
    assert BLOCKS[0].name == "minecraft:air"


def test_a_cave_runs_under_the_surface(default_world):
    blocks, ground = default_world.blocks, default_world.heightmap
    y = np.arange(blocks.shape[1])[None, :, None]
    below_surface = y < ground[:, None, :] - 3
    air = blocks == world.AIR
    # Air with natural stone somewhere above it in the same column: a covered hollow.
    stone_above = np.flip(np.cumsum(np.flip(blocks == world.STONE, axis=1), axis=1), axis=1) > 0
    covered_air = air & below_surface & stone_above
    assert covered_air.sum() > 200
    chamber = default_world.features["cave_chamber"]
    assert default_world.block_at(chamber).name == "minecraft:air"
    block_light, sky_light = default_world.light_at(chamber)
    assert sky_light == 0 and block_light >= 8  # lit by its glowstone, unreachable by the sky


def test_water_fills_the_lake_up_to_sea_level_only(default_world):
    blocks, sea = default_world.blocks, default_world.sea_level
    wet = np.isin(blocks, [world.WATER, world.ICE])
    ys = np.nonzero(wet.any(axis=(0, 2)))[0]
    assert ys.max() == sea - 1
    # The lake's feature point is the cell just above the surface.
    assert default_world.block_at(default_world.features["lake"]).name == "minecraft:air"
    lake_x, _, lake_z = default_world.features["lake"]
    assert blocks[lake_x, sea - 1, lake_z] in (world.WATER, world.ICE)


def test_sand_lies_next_to_water(default_world):
    blocks, ground = default_world.blocks, default_world.heightmap
    xs, zs = np.nonzero(blocks[np.arange(128)[:, None], ground - 1, np.arange(128)[None, :]] == world.SAND)
    assert len(xs) > 50
    # Every sand top is within a few blocks of a water column.
    water_cols = (blocks == world.WATER).any(axis=1) | (blocks == world.ICE).any(axis=1)
    wx, wz = np.nonzero(water_cols)
    d = np.min(np.hypot(xs[:, None] - wx[None], zs[:, None] - wz[None]), axis=1)
    assert np.percentile(d, 95) <= 6


@pytest.mark.parametrize(
    ("offset", "expected"), [((0, 0, 0), 15), ((1, 0, 0), 14), ((3, 0, 0), 12), ((2, 2, 0), 11)],
    ids=["source", "neighbour", "three-away", "diagonal"],
)
def test_block_light_spreads_from_emitters(offset, expected):
    w = hand_made({(4, 4, 4): "glowstone"}, shape=(9, 9, 9))
    block_light, _ = light_levels(w)
    assert block_light[4 + offset[0], 4 + offset[1], 4 + offset[2]] == expected


def test_opaque_blocks_stop_sky_light_and_it_creeps_round_corners():
    cells = {(x, 5, z): "stone" for x in range(6) for z in range(6)}  # a roof
    w = hand_made(cells, shape=(8, 8, 6))
    _, sky = light_levels(w)
    assert sky[2, 6, 2] == 15  # above the roof
    assert sky[2, 5, 2] == 0  # the roof itself
    assert sky[6, 2, 2] == 15  # open column beside the roof
    assert sky[5, 2, 2] == 14 and sky[3, 2, 2] == 12  # under the roof, fed sideways


def test_water_dims_sky_light_with_depth():
    cells = {(0, y, 0): "water" for y in range(5)}
    _, sky = light_levels(hand_made(cells, shape=(1, 8, 1)))
    assert list(sky[0, :6, 0]) == [11, 12, 13, 14, 15, 15]


# ------------------------------------------------------------------------------------------------
# Meshing
# ------------------------------------------------------------------------------------------------

FACE_CASES = [
    # (cells, (solid, cutout, translucent) quad counts)
    ({(1, 1, 1): "stone"}, (6, 0, 0)),
    ({(1, 1, 1): "stone", (2, 1, 1): "stone"}, (10, 0, 0)),
    ({(x, y, z): "stone" for x in (1, 2) for y in (1, 2) for z in (1, 2)}, (24, 0, 0)),
    ({(1, 0, 1): "stone"}, (5, 0, 0)),  # the world's floor hides the bottom face
    ({(1, 1, 1): "stone", (2, 1, 1): "glass"}, (6, 0, 5)),
    ({(1, 1, 1): "glass", (2, 1, 1): "glass"}, (0, 0, 10)),
    ({(1, 1, 1): "glass", (2, 1, 1): "ice"}, (0, 0, 12)),
    ({(1, 1, 1): "water", (2, 1, 1): "water"}, (0, 0, 12)),  # 10 faces + 2 undersides of the surface
    ({(1, 1, 1): "water", (1, 2, 1): "water"}, (0, 0, 11)),
    ({(1, 1, 1): "water", (1, 2, 1): "stone"}, (6, 0, 5)),
    ({(1, 1, 1): "oak_leaves", (2, 1, 1): "oak_leaves"}, (0, 12, 0)),  # fancy leaves keep inner faces
    ({(1, 1, 1): "stone", (2, 1, 1): "oak_leaves"}, (6, 5, 0)),
    ({(1, 1, 1): "torch"}, (0, 5, 0)),
    ({(1, 1, 1): "short_grass", (1, 0, 1): "grass_block"}, (5, 4, 0)),
    ({(1, 1, 1): "glowstone", (1, 2, 1): "dirt"}, (10, 0, 0)),
]


@pytest.mark.parametrize(
    ("cells", "expected"),
    FACE_CASES,
    ids=[
        "single-cube", "two-cubes", "2x2x2-cube", "floor-culls-bottom", "stone-glass", "glass-glass",
        "glass-ice", "water-beside-water", "water-on-water", "stone-on-water", "leaves-leaves",
        "stone-leaves", "torch", "short-grass", "glowstone-dirt",
    ],
)
def test_face_culling_counts(cells, expected):
    meshes = build_terrain_meshes(hand_made(cells), lookup)
    got = tuple(quads(meshes[k]) for k in ("terrain_solid", "terrain_cutout", "terrain_translucent"))
    assert got == expected
    for m in meshes.values():
        assert len(m.indices) == quads(m) * 6
        assert sum(r.count for r in m.regions) == len(m.indices)


def test_water_surface_sits_below_the_block_top():
    m = build_terrain_meshes(hand_made({(1, 1, 1): "water"}), lookup)["terrain_translucent"]
    assert m.vertices["vaPosition"][:, 1].max() == pytest.approx(1.875)
    undersides = m.vertices[m.vertices["vaNormal"][:, 1] < -0.5]["vaPosition"][:, 1]
    assert sorted(set(np.round(undersides, 4))) == [1.0, 1.875]  # the bottom face and the surface's back


@pytest.mark.parametrize("name", mesh.GEOMETRIES, ids=str)
def test_triangles_wind_counter_clockwise_around_their_normal(default_meshes, name):
    m = (default_meshes if name != "weather" else build_scene_meshes(load_scene("rain"), lookup))[name]
    assert len(m.indices) > 0
    p = m.vertices["vaPosition"].astype(np.float64)
    tri = m.indices.reshape(-1, 3)
    cross = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    area = np.linalg.norm(cross, axis=1)
    real = area > 1e-9  # the sky's pole triangles are degenerate
    facing = np.einsum("ij,ij->i", cross[real], m.vertices["vaNormal"][tri[real, 0]])
    assert np.all(facing > 0)


@pytest.mark.parametrize("name", mesh.GEOMETRIES, ids=str)
def test_regions_partition_the_index_buffer_and_bound_their_vertices(default_meshes, name):
    m = default_meshes[name]
    assert m.vertices.dtype == VERTEX_DTYPE and m.indices.dtype == np.uint32
    expect = 0
    for r in m.regions:
        assert r.first == expect and r.count % 3 == 0 and r.count > 0
        span = m.indices[r.first : r.first + r.count]
        pts = m.vertices["vaPosition"][span]
        assert np.all(pts >= r.bounds_min - 1e-4) and np.all(pts <= r.bounds_max + 1e-4)
        expect += r.count
    assert expect == len(m.indices)
    if len(m.indices):
        assert m.indices.max() < len(m.vertices)


def test_terrain_regions_are_4x4_chunks(default_meshes):
    keys = [r.key for r in default_meshes["terrain_solid"].regions]
    assert sorted(keys) == [(0, 0), (0, 1), (1, 0), (1, 1)]  # 8 x 8 chunks -> 2 x 2 regions
    origin = np.array(default_meshes["terrain_solid"].origin)
    for r in default_meshes["terrain_solid"].regions:
        lo, hi = r.bounds_min + origin, r.bounds_max + origin
        assert lo[0] >= r.key[0] * 64 - 1e-3 and hi[0] <= (r.key[0] + 1) * 64 + 1e-3
        assert lo[2] >= r.key[1] * 64 - 1e-3 and hi[2] <= (r.key[1] + 1) * 64 + 1e-3


def test_translucent_faces_are_sorted_back_to_front(default_meshes):
    m = default_meshes["terrain_translucent"]
    for r in m.regions:
        span = m.indices[r.first : r.first + r.count].reshape(-1, 6)[:, 0] // 4
        centres = m.vertices["vaPosition"].reshape(-1, 4, 3)[span].mean(axis=1)
        d = np.linalg.norm(centres, axis=1)  # player space: the camera is the origin
        assert np.all(np.diff(d) <= 1e-4)


def test_meshes_are_in_player_space(default_meshes):
    cam = load_scene("default").camera
    m = default_meshes["terrain_solid"]
    assert m.origin == cam.position
    world_pos = m.vertices["vaPosition"] + np.array(cam.position, dtype=np.float32)
    # Back on the world's block grid (eighths: the water surface sits at 7/8).
    np.testing.assert_allclose(world_pos, np.round(world_pos * 8.0) / 8.0, atol=2e-3)


def test_material_ids_are_stamped_per_block():
    calls = []

    def record(name, states):
        calls.append((name, dict(states)))
        return MATERIALS.get(name, -1)

    cells = {(1, 1, 1): "stone", (2, 1, 1): "dirt", (1, 2, 1): "water", (2, 2, 2): "oak_leaves"}
    meshes = build_terrain_meshes(hand_made(cells), record)
    assert ("minecraft:water", {"level": "0"}) in calls
    assert all(name != "minecraft:air" for name, _ in calls)
    assert len(calls) == len(BLOCKS) - 1  # once per block type, not per vertex
    solid = meshes["terrain_solid"].vertices
    assert set(solid["mc_Entity"][:, 0]) == {1.0, -1.0}  # stone mapped, dirt unmapped
    assert set(meshes["terrain_translucent"].vertices["mc_Entity"][:, 0]) == {8.0}
    assert set(meshes["terrain_cutout"].vertices["mc_Entity"][:, 0]) == {18.0}
    assert np.all(solid["mc_Entity"][:, 1:] == 0.0)


def test_non_terrain_geometry_is_unmapped(default_meshes):
    for name in ("sky", "sky_textured", "clouds"):
        assert set(default_meshes[name].vertices["mc_Entity"][:, 0]) == {-1.0}


def test_mid_block_points_at_the_block_centre_and_carries_emission():
    cells = {(1, 1, 1): "glowstone", (2, 1, 1): "stone", (1, 2, 1): "torch"}
    meshes = build_terrain_meshes(hand_made(cells), lookup)
    for m in (meshes["terrain_solid"], meshes["terrain_cutout"]):
        v = m.vertices
        centre = v["vaPosition"] + v["at_midBlock"][:, :3] / 64.0
        np.testing.assert_allclose(centre % 1.0, 0.5, atol=1e-5)
    solid = meshes["terrain_solid"].vertices
    glow = np.floor(solid["vaPosition"] + solid["at_midBlock"][:, :3] / 64.0).astype(int)
    is_glow = np.all(glow == (1, 1, 1), axis=1)
    assert set(solid["at_midBlock"][is_glow, 3]) == {15.0}
    assert set(solid["at_midBlock"][~is_glow, 3]) == {0.0}
    assert set(meshes["terrain_cutout"].vertices["at_midBlock"][:, 3]) == {14.0}


def test_tangents_follow_u_and_normals_are_unit(default_meshes):
    m = default_meshes["terrain_solid"]
    v = m.vertices.reshape(-1, 4)
    t, n = v["at_tangent"][:, 0, :3], v["vaNormal"][:, 0]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(np.einsum("ij,ij->i", t, n), 0.0, atol=1e-5)
    assert set(v["at_tangent"][:, :, 3].ravel()) == {-1.0}
    # Moving along the tangent from corner 0 to corner 1 increases u; corner 3 (up the tile) has lower v.
    edge = v["vaPosition"][:, 1] - v["vaPosition"][:, 0]
    assert np.all(np.einsum("ij,ij->i", edge, t) > 0)
    assert np.all(v["vaUV0"][:, 1, 0] > v["vaUV0"][:, 0, 0])
    assert np.all(v["vaUV0"][:, 3, 1] < v["vaUV0"][:, 0, 1])


@pytest.mark.parametrize(
    "name", ["terrain_solid", "terrain_cutout", "terrain_translucent", "sky_textured"], ids=str
)
def test_uvs_stay_inside_the_tile_named_by_mid_tex_coord(default_meshes, name):
    table = atlas.tile_uv_table().astype(np.float64)
    centres = np.stack([(table[:, 0] + table[:, 2]) / 2, (table[:, 1] + table[:, 3]) / 2], axis=1)
    v = default_meshes[name].vertices
    mid = v["mc_midTexCoord"].astype(np.float64)
    tile = np.argmin(np.abs(mid[:, None, :] - centres[None]).sum(axis=-1), axis=1)
    np.testing.assert_allclose(centres[tile], mid, atol=1e-6)
    rect = table[tile]
    uv = v["vaUV0"].astype(np.float64)
    assert np.all(uv >= rect[:, :2] - 1e-6) and np.all(uv <= rect[:, 2:] + 1e-6)


def test_occlusion_darkens_corners_against_a_wall_but_smooth_light_skips_opaque_cells():
    cells = {(x, 0, z): "stone" for x in range(3) for z in range(3)}
    cells[(2, 1, 1)] = "stone"
    m = build_terrain_meshes(hand_made(cells, shape=(3, 3, 3)), lookup)["terrain_solid"]
    q = m.vertices.reshape(-1, 4)
    centre = q["vaPosition"].mean(axis=1)
    top = (q["vaNormal"][:, 0, 1] > 0.5) & np.all(np.abs(centre - (1.5, 1.0, 1.5)) < 1e-5, axis=1)
    assert top.sum() == 1
    corners = q[top][0]
    near_wall = corners["vaPosition"][:, 0] > 1.9
    assert near_wall.sum() == 2
    assert np.all(corners["vaColor"][near_wall, 0] < corners["vaColor"][~near_wall, 0])
    assert np.all(corners["vaColor"][:, 3] == 1.0)
    # The wall is opaque, so it is left out of the corner averages: the open sky still reads 15.
    assert set(corners["vaUV2"][:, 1]) == {240}
    assert m.vertices["vaUV2"].min() >= 0 and m.vertices["vaUV2"].max() <= 240


def test_smooth_light_blends_towards_dark_cells():
    cells = {(x, 0, z): "stone" for x in range(5) for z in range(5)}
    cells.update({(x, 2, z): "stone" for x in range(3) for z in range(5)})  # a roof over the west half
    m = build_terrain_meshes(hand_made(cells, shape=(5, 4, 5)), lookup)["terrain_solid"]
    v = m.vertices
    floor_tops = v[(v["vaNormal"][:, 1] > 0.5) & (np.abs(v["vaPosition"][:, 1] - 1.0) < 1e-6)]
    sky = floor_tops["vaUV2"][:, 1]
    assert sky.min() < sky.max()
    assert len(set(sky.tolist())) > 2  # averaged corners give in-between levels


def test_emitters_light_their_own_faces():
    meshes = build_terrain_meshes(hand_made({(1, 1, 1): "glowstone"}), lookup)
    assert set(meshes["terrain_solid"].vertices["vaUV2"][:, 0]) == {240}


def test_weather_is_empty_without_rain_and_present_with_it(default_meshes):
    assert default_meshes["weather"].regions == [] and len(default_meshes["weather"].vertices) == 0
    rainy = build_scene_meshes(load_scene("rain"), lookup)["weather"]
    assert len(rainy.vertices) > 0
    assert np.all(rainy.vertices["vaColor"][:, 3] == pytest.approx(0.6))


def test_sun_and_moon_face_the_camera_opposite_each_other(default_meshes):
    m = default_meshes["sky_textured"]
    assert len(m.vertices) == 8
    centres = m.vertices["vaPosition"].reshape(2, 4, 3).mean(axis=1)
    sun = np.array(scene.sun_direction(load_scene("default").time_ticks))
    np.testing.assert_allclose(centres[0] / np.linalg.norm(centres[0]), sun, atol=1e-5)
    np.testing.assert_allclose(centres[1] / np.linalg.norm(centres[1]), -sun, atol=1e-5)
    normals = m.vertices["vaNormal"].reshape(2, 4, 3)[:, 0]
    np.testing.assert_allclose(normals[0], -sun, atol=1e-5)


def test_sky_surrounds_the_camera_inside_the_far_plane(default_meshes):
    p = default_meshes["sky"].vertices["vaPosition"]
    r = np.linalg.norm(p, axis=1)
    far = load_scene("default").camera.far
    assert r.min() == pytest.approx(r.max(), rel=1e-5) and r.max() < far
    assert p[:, 1].min() < -0.99 * r.max() and p[:, 1].max() > 0.99 * r.max()


def test_vertex_format_pads_unused_attributes():
    fmt, names = mesh.vertex_format({"vaPosition", "mc_Entity"})
    assert names == ["vaPosition", "mc_Entity"]
    sizes = {"3f": 12, "4f": 16, "2f": 8, "2i": 8}
    total = sum(int(part[:-1]) if part.endswith("x") else sizes[part] for part in fmt.split())
    assert total == VERTEX_DTYPE.itemsize == 112
    full, all_names = mesh.vertex_format()
    assert full == "3f 4f 2f 2i 3f 4f 2f 4f 4f" and len(all_names) == 9


# ------------------------------------------------------------------------------------------------
# Culling
# ------------------------------------------------------------------------------------------------


def box(lo, hi) -> Region:
    return Region(np.array(lo, np.float32), np.array(hi, np.float32), 0, 3)


@pytest.mark.parametrize(
    ("lo", "hi", "visible"),
    [
        ((-1, -1, -11), (1, 1, -9), True),  # ahead
        ((-1, -1, 9), (1, 1, 11), False),  # behind
        ((-1, -1, -300), (1, 1, -290), False),  # beyond the far plane
        ((50, -1, -11), (60, 1, -9), False),  # far off to the side
        ((-100, -100, -20), (100, 100, 20), True),  # contains the camera
        ((5, -1, -6), (12, 1, -4), True),  # straddles the right edge
    ],
    ids=["ahead", "behind", "beyond-far", "outside-side", "around-camera", "straddling-edge"],
)
def test_visible_regions_tests_boxes_against_the_frustum(lo, hi, visible):
    cam = Camera(yaw=180.0, pitch=0.0, far=256.0)  # facing north = -Z, so view and player axes agree
    m = Mesh(np.zeros(0, VERTEX_DTYPE), np.zeros(0, np.uint32), [box(lo, hi)])
    assert (len(visible_regions(m, cam.view_projection(16 / 9))) == 1) is visible


@pytest.mark.parametrize(("yaw", "kept_x"), [(-90, 1), (90, 0)], ids=["facing-east", "facing-west"])
def test_region_culling_drops_regions_behind_the_camera(yaw, kept_x):
    s = Scene(camera=Camera(position=(64.0 + (6.0 if kept_x else -6.0), 90.0, 64.0), yaw=yaw, pitch=0.0))
    terrain = build_scene_meshes(s, lookup)["terrain_solid"]
    vp = s.camera.view_projection(16 / 9)
    kept = visible_regions(terrain, vp)
    dropped = len(terrain.regions) - len(kept)
    assert dropped == 2
    assert {r.key[0] for r in kept} == {kept_x}
    # The world-space matrix gives the same answer once the mesh origin is added back.
    eye = np.float32(s.camera.position)
    shifted = Mesh(
        terrain.vertices,
        terrain.indices,
        [Region(r.bounds_min + eye, r.bounds_max + eye, r.first, r.count, r.key) for r in terrain.regions],
    )
    world_vp = s.camera.view_projection(16 / 9, world=True)
    assert [r.key for r in visible_regions(shifted, world_vp)] == [r.key for r in kept]


def test_looking_straight_up_culls_all_terrain():
    s = Scene(camera=Camera(position=(64.0, 120.0, 64.0), pitch=-90.0, fov=40.0))
    meshes = build_scene_meshes(s, lookup)
    vp = s.camera.view_projection(1.0)
    assert visible_regions(meshes["terrain_solid"], vp) == []
    assert len(visible_regions(meshes["sky"], vp)) == 1


# ------------------------------------------------------------------------------------------------
# Atlas
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("tile", [4, 16, 32], ids=lambda t: f"tile{t}")
def test_atlas_borders_repeat_the_edge_texels(tile):
    a = atlas.block_atlas(tile)
    cell, pad = 2 * tile, tile // 2
    assert a.shape == (atlas.GRID_ROWS * cell, atlas.GRID_COLUMNS * cell, 4) and a.dtype == np.uint8
    for index in range(len(atlas.TILE_NAMES)):
        col, row = index % atlas.GRID_COLUMNS, index // atlas.GRID_COLUMNS
        c = a[row * cell : (row + 1) * cell, col * cell : (col + 1) * cell].astype(int)
        inner = c[pad : pad + tile, pad : pad + tile]
        mid = slice(pad, pad + tile)
        assert np.array_equal(c[:pad, mid], np.broadcast_to(inner[0], (pad, tile, 4)))
        assert np.array_equal(c[pad + tile :, mid], np.broadcast_to(inner[-1], (pad, tile, 4)))
        assert np.array_equal(c[mid, :pad], np.broadcast_to(inner[:, :1], (tile, pad, 4)))
        assert np.array_equal(c[mid, pad + tile :], np.broadcast_to(inner[:, -1:], (tile, pad, 4)))
        assert np.all(c[:pad, :pad] == inner[0, 0]) and np.all(c[-pad:, -pad:] == inner[-1, -1])


@pytest.mark.parametrize("tile_name", ["stone", "oak_leaves", "water"], ids=str)
def test_atlas_mipmaps_never_mix_neighbouring_tiles(tile_name):
    index = atlas.TILES[tile_name]
    a = atlas.block_atlas(16).astype(np.float64)
    cell = 32
    col, row = index % atlas.GRID_COLUMNS, index // atlas.GRID_COLUMNS
    # Same cell, garbage everywhere else: every mip texel inside the tile's rectangle is unchanged.
    noisy = np.random.default_rng(0).random(a.shape) * 255.0
    own = (slice(row * cell, (row + 1) * cell), slice(col * cell, (col + 1) * cell))
    noisy[own] = a[own]
    u0, v0, u1, v1 = atlas.tile_uv(index)
    for level in range(1, 5):
        a = (a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]) / 4.0
        noisy = (noisy[0::2, 0::2] + noisy[1::2, 0::2] + noisy[0::2, 1::2] + noisy[1::2, 1::2]) / 4.0
        h, w = a.shape[:2]
        ys = slice(int(v0 * h), max(math.ceil(v1 * h), int(v0 * h) + 1))
        xs = slice(int(u0 * w), max(math.ceil(u1 * w), int(u0 * w) + 1))
        assert np.array_equal(a[ys, xs], noisy[ys, xs]), f"level {level}"


def test_tile_uv_points_at_the_inner_tile():
    a = atlas.block_atlas(16)
    h, w = a.shape[:2]
    stone = atlas.TILES["stone"]
    u0, v0, u1, v1 = atlas.tile_uv(stone)
    assert (u1 - u0) * w == pytest.approx(16) and (v1 - v0) * h == pytest.approx(16)
    x0, y0 = round(u0 * w), round(v0 * h)
    inner = a[y0 : y0 + 16, x0 : x0 + 16]
    assert inner[..., 3].min() == 255 and 80 < inner[..., :3].mean() < 170  # opaque grey stone
    leaves = atlas.tile_uv(atlas.TILES["oak_leaves"])
    lx, ly = round(leaves[0] * w), round(leaves[1] * h)
    assert (a[ly : ly + 16, lx : lx + 16, 3] == 0).any()  # cutout holes


@pytest.mark.parametrize(
    ("call", "exc"),
    [(lambda: atlas.block_atlas(15), ValueError), (lambda: atlas.tile_uv(99), IndexError)],
    ids=["bad-tile-size", "bad-index"],
)
def test_atlas_rejects_bad_arguments(call, exc):
    with pytest.raises(exc):
        call()


def test_atlas_is_the_same_for_every_call_and_size_independent_uvs():
    assert np.array_equal(atlas.block_atlas.__wrapped__(8), atlas.block_atlas(8))
    assert atlas.tile_uv(3) == atlas.tile_uv(3)


# ------------------------------------------------------------------------------------------------
# Boundary
# ------------------------------------------------------------------------------------------------


def test_scene_side_never_imports_the_compiler():
    code = textwrap.dedent(
        """
        import sys
        import enigma_runtime.scene, enigma_runtime.world, enigma_runtime.mesh, enigma_runtime.atlas
        banned = ("lark", "networkx", "moderngl", "enigma_pack.parse", "enigma_pack.resolve")
        bad = [m for m in sys.modules if m.split(".")[0] in banned[:3] or m.startswith(banned[3:])]
        print(",".join(bad))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    out = out.stdout.strip()
    assert out == ""


def test_rain_columns_do_not_line_up_into_moire():
    """Every rain column repeats one tile; each starts at its own height and about half are mirrored,
    so the streaks of neighbouring columns do not align into diagonal lines across the view."""
    s = load_scene("rain")
    m = build_scene_meshes(s, lookup)["weather"]
    pos = m.vertices["vaPosition"].reshape(-1, 4, 3) + np.asarray(m.origin, np.float32)
    uv = m.vertices["vaUV0"].reshape(-1, 4, 2)
    centre = pos.mean(axis=1)
    columns = np.floor(centre[:, [0, 2]]).astype(int)
    keys, inverse = np.unique(columns, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    assert len(keys) > 20
    # The vertical phase (bottom height modulo one block) is constant within a column ...
    phase = np.mod(pos[:, :, 1].min(axis=1), 1.0)
    per_column = [phase[inverse == k] for k in range(len(keys))]
    assert all(np.ptp(p) < 1e-3 or np.ptp(np.mod(p + 0.5, 1.0)) < 1e-3 for p in per_column)
    # ... and spread over the block between columns.
    firsts = np.array([p[0] for p in per_column])
    assert len(np.unique(np.round(firsts, 3))) > 0.8 * len(keys)
    assert firsts.min() < 0.2 and firsts.max() > 0.8
    # Mirrored quads run their texture right to left.
    forwards = uv[:, 1, 0] > uv[:, 0, 0]
    assert 0.3 < forwards.mean() < 0.7
