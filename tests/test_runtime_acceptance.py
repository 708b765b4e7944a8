"""Runtime acceptance: whole frames of `tests/runtime_packs/acc_*` held against independent CPU models.

Each test renders a generated world on llvmpipe at a small size (at most 96 x 54) from a camera
placed by hand in a scene YAML written to ``tmp_path``, reads render targets back, and compares them
with what numpy computes from the same world's voxels: where translucent terrain covers the screen,
which surfaces the sun reaches, which block a pixel shows, and the raw uniform values. Tolerances
are stated next to each assertion, with why they are needed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from enigma_pack._paths import pack_path
from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load

TESTS = Path(__file__).resolve().parent
PACKS = TESTS / "runtime_packs"
DIFFS = TESTS / ".diffs"
SIZE = (96, 54)

#: Every source pack the tests build, by the name the tests use.
SOURCES = {
    "engine": pack_path("engine"),
    "flips": TESTS / "packs" / "flips",
    **{p.name: p for p in sorted(PACKS.glob("acc_*"))},
}

#: Over the lake at noon: water, the ice sheet, sand shores and the glass house are all on screen,
#: with no sky high enough for clouds (which are translucent too, but not terrain).
LAKE_SCENE = {
    "camera": {"position": [44, 74, 46], "look_at": [33, 62, 34]},
    "time_ticks": 6000,
    "world": {"size_chunks": 4, "tree_density": 0},
}


# -- fixtures ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """``built(name) -> (manifest, root)`` for a pack of :data:`SOURCES`, built once per module."""
    cache: dict[str, tuple[dict, Path]] = {}
    base = tmp_path_factory.mktemp("acceptance_builds")

    def get(name: str):
        if name not in cache:
            result = build_pack(SOURCES[name], base / name)
            assert result.ok, [d.concise() for d in result.errors]
            cache[name] = (load(base / name), base / name)
        return cache[name]

    return get


@pytest.fixture(scope="module")
def scene_file(tmp_path_factory):
    """``scene_file(mapping) -> Scene``: the mapping written as YAML and loaded like a user's file."""
    import yaml

    from enigma_runtime.scene import load_scene

    base = tmp_path_factory.mktemp("acceptance_scenes")
    count = [0]

    def write(data: dict):
        count[0] += 1
        path = base / f"scene{count[0]}.yaml"
        path.write_text(yaml.safe_dump(data), encoding="utf-8")
        return load_scene(path)

    return write


def _pipeline(gl, built, name, size=SIZE):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built(name)
    return Pipeline.from_manifest(manifest, root, gl, size)


def _side(manifest: dict, pass_id: str, target: str) -> str:
    spec = next(p for p in manifest["passes"] if p["id"] == pass_id)
    return next(a["side"] for a in spec["attachments"] if a["target"] == target)


def _save_diff(name: str, expected: np.ndarray, got: np.ndarray) -> Path:
    """A picture of two boolean masks: red = expected only, green = rendered only, grey = both."""
    from PIL import Image

    DIFFS.mkdir(exist_ok=True)
    img = np.zeros(expected.shape + (3,), np.uint8)
    img[expected & got] = 128
    img[expected & ~got] = (255, 0, 0)
    img[~expected & got] = (0, 255, 0)
    path = DIFFS / f"{name}.png"
    Image.fromarray(img).resize((img.shape[1] * 4, img.shape[0] * 4), Image.NEAREST).save(path)
    return path


# -- CPU models ----------------------------------------------------------------------------------


def _pixel_ndc(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """NDC x and y of every pixel centre, rows top first (as ``read_target`` returns them)."""
    jj, ii = np.meshgrid(np.arange(width), np.arange(height))
    return (jj + 0.5) / width * 2.0 - 1.0, 1.0 - (ii + 0.5) / height * 2.0


def _unproject(camera, size, ndc_z: np.ndarray) -> np.ndarray:
    """World positions ``(H, W, 3)`` of every pixel at NDC depth ``ndc_z`` (-1 near .. 1 far)."""
    w, h = size
    x, y = _pixel_ndc(w, h)
    clip = np.stack([x, y, ndc_z, np.ones_like(x)], axis=-1)
    inverse = np.linalg.inv(camera.view_projection(w / h).astype(np.float64))
    player = clip @ inverse.T
    return player[..., :3] / player[..., 3:] + np.asarray(camera.position, dtype=np.float64)


def _march(origins: np.ndarray, directions: np.ndarray, solid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Walk rays cell by cell through a voxel grid (Amanatides-Woo); first solid cell per ray.

    Args:
        origins: ``(N, 3)`` world positions.
        directions: ``(N, 3)`` or ``(3,)`` ray directions (need not be unit length).
        solid: ``(X, Y, Z)`` bool; outside the grid is empty.

    Returns:
        ``(hit, cell)``: ``(N,)`` bool and the ``(N, 3)`` cell each hitting ray stopped in.
    """
    n = len(origins)
    d = np.broadcast_to(np.asarray(directions, dtype=np.float64), (n, 3))
    shape = np.array(solid.shape)
    cell = np.floor(origins).astype(np.int64)
    step = np.where(d > 0, 1, -1)
    with np.errstate(divide="ignore"):
        inv = np.where(d != 0, 1.0 / np.where(d != 0, d, 1.0), np.inf)
    t_delta = np.abs(inv)
    boundary = np.where(d > 0, cell + 1, cell).astype(np.float64)
    t_max = np.where(d != 0, (boundary - origins) * inv, np.inf)
    hit = np.zeros(n, dtype=bool)
    active = np.ones(n, dtype=bool)
    rows = np.arange(n)
    # Enough steps to reach the grid from the farthest origin and to cross it.
    outside = np.maximum(np.maximum(-cell, cell - shape + 1), 0).sum(axis=1)
    for _ in range(int(shape.sum() + (outside.max() if n else 0)) + 3):
        # A ray outside the grid on an axis it moves away along never comes back.
        gone = ((cell < 0) & (step < 0)) | ((cell >= shape) & (step > 0))
        active &= ~gone.any(axis=1)
        inside = active & np.all((cell >= 0) & (cell < shape), axis=1)
        idx = np.nonzero(inside)[0]
        c = cell[idx]
        stop = solid[c[:, 0], c[:, 1], c[:, 2]]
        hit[idx[stop]] = True
        active[idx[stop]] = False
        if not active.any():
            break
        axis = np.argmin(t_max, axis=1)
        r, a = rows[active], axis[active]
        cell[r, a] += step[r, a]
        t_max[r, a] += t_delta[r, a]
    return hit, cell


MARCH_CASES = [
    # (origin, direction, solid cells, expected hit, expected cell)
    ("straight-down", (1.5, 3.5, 1.5), (0, -1, 0), [(1, 0, 1)], True, (1, 0, 1)),
    ("misses-beside", (0.5, 3.5, 1.5), (0, -1, 0), [(1, 0, 1)], False, None),
    ("diagonal", (0.2, 0.2, 0.2), (1, 1, 1), [(2, 2, 2)], True, (2, 2, 2)),
    ("leaves-the-grid", (1.5, 1.5, 1.5), (1, 0.1, 0), [(0, 1, 1)], False, None),
    ("enters-from-outside", (-2.5, 1.5, 1.5), (1, 0, 0), [(2, 1, 1)], True, (2, 1, 1)),
    ("outside-moving-away", (-2.5, 1.5, 1.5), (-1, 0, 0), [(0, 1, 1)], False, None),
    ("starts-inside-solid", (1.5, 1.5, 1.5), (0, 1, 0), [(1, 1, 1)], True, (1, 1, 1)),
]


@pytest.mark.parametrize("origin, direction, cells, hit, cell", [c[1:] for c in MARCH_CASES],
                         ids=[c[0] for c in MARCH_CASES])
def test_voxel_march_finds_the_first_solid_cell(origin, direction, cells, hit, cell):
    solid = np.zeros((3, 3, 3), dtype=bool)
    for c in cells:
        solid[c] = True
    got_hit, got_cell = _march(np.array([origin], np.float64), np.array(direction, np.float64), solid)
    assert bool(got_hit[0]) == hit
    if hit:
        assert tuple(int(v) for v in got_cell[0]) == cell


def iris_sun_angle(ticks: int) -> float:
    """``sunAngle`` as Iris computes it: vanilla's sky angle, shifted so 0 is sunrise, in float32."""
    d = ticks / 24000.0 - 0.25
    d -= math.floor(d)
    e = 0.5 - math.cos(d * math.pi) / 2.0
    sky = np.float32((d * 2.0 + e) / 3.0)
    return float(sky + np.float32(0.25) if sky < 0.75 else sky - np.float32(0.75))


# -- depthtex1 versus depthtex0 --------------------------------------------------------------------

# 24-bit depth: one step of the stored value.
DEPTH_STEP = 1.0 / (2**24 - 1)


@pytest.fixture(scope="module")
def lake_frames(gl, built, scene_file):
    """The lake scene through `acc_depth_diff` (targets read back) and `acc_water_mask`."""
    scene = scene_file(LAKE_SCENE)
    out = {"scene": scene}
    manifest, _ = built("acc_depth_diff")
    pipe = _pipeline(gl, built, "acc_depth_diff")
    pipe.render(scene)
    out["gpu_diff"] = pipe.read_target("colortex0", _side(manifest, "composite", "colortex0"))[..., 0] > 0.5
    out["depth0"] = pipe.read_target("depthtex0")[..., 0].astype(np.float64)
    out["depth1"] = pipe.read_target("depthtex1")[..., 0].astype(np.float64)
    pipe.release()
    pipe = _pipeline(gl, built, "acc_water_mask")
    pipe.render(scene)
    out["translucent"] = pipe.read_target("colortex3")[..., 0] > 0.5
    pipe.release()
    return out


@pytest.mark.gl
@pytest.mark.parametrize("source", ["composite-abs-gt-0", "readback-beyond-one-step"])
def test_depthtex1_differs_from_depthtex0_exactly_where_translucent_terrain_is(lake_frames, gl, source):
    # Depth snapshots are bit-exact copies (glCopyImageSubData), so the pack's own strict test holds
    # on Mesa too; a redraw through gl_FragDepth used to round 24-bit depth there.
    translucent = lake_frames["translucent"]
    if source == "composite-abs-gt-0":
        # The pack's own test, `abs(depthtex0 - depthtex1) > 0.0`, in its composite.
        differs = lake_frames["gpu_diff"]
    else:
        # The same comparison on the read-back depths, ignoring a one-step wobble.
        differs = lake_frames["depth1"] - lake_frames["depth0"] > 1.5 * DEPTH_STEP
    total = translucent.size
    # The scene is chosen so the comparison means something: a good part of the screen is water,
    # ice or glass, and most of it is not.
    assert 0.1 * total < translucent.sum() < 0.6 * total
    # Edge pixels may differ where the two fixtures' water programs rasterise a silhouette
    # differently; 0.5 % of the screen allows for that (in practice the masks are identical).
    mismatch = int((differs != translucent).sum())
    if mismatch > 0.005 * total:
        path = _save_diff(f"depth_snapshot_{source}", translucent, differs)
        pytest.fail(f"{mismatch} of {total} pixels disagree (diff image: {path})")
    # And the translucent surface lies in front of what depthtex1 kept.
    assert (lake_frames["depth0"][translucent] < lake_frames["depth1"][translucent]).all()


# -- shadows -------------------------------------------------------------------------------------

SHADOW_SCENES = [
    # Late afternoon, the sun low in the west: the hill throws a long shadow towards the camera.
    ("late-afternoon-hill", {"position": [40, 80, 50], "look_at": [20, 66, 24]}, 10800),
    # Morning, the sun in the east: the glass house and the hill's east flank from the south-east.
    ("morning-lake", {"position": [44, 76, 60], "look_at": [32, 62, 38]}, 1500),
]


@pytest.mark.gl
@pytest.mark.parametrize("camera, ticks", [c[1:] for c in SHADOW_SCENES], ids=[c[0] for c in SHADOW_SCENES])
def test_shadow_map_darkens_where_the_voxels_block_the_sun(gl, built, scene_file, camera, ticks):
    from enigma_runtime import world as W
    from enigma_runtime.mesh import build_terrain_meshes
    from enigma_runtime.uniforms import celestial

    manifest, _ = built("acc_shadow")
    spr = manifest["settings"]["sunPathRotation"]
    # The fixture tilts the sun's path, so no face of a block is exactly edge-on to the light.
    assert spr == 25.0 and manifest["shadow"]["shadowMapResolution"] == 2048
    scene = scene_file({"camera": camera, "time_ticks": ticks, "world": {"size_chunks": 4, "tree_density": 0}})
    # The world's voxels without the few non-cube blocks (grass tufts, torches): their cutout
    # textures cast lace-like shadows a voxel model cannot describe. Trees are off for the same
    # reason (leaves are cutout).
    base = W.generate_world(scene.world)
    blocks = base.blocks.copy()
    blocks[np.isin(blocks, [W.SHORT_GRASS, W.TORCH])] = W.AIR
    meshes = build_terrain_meshes(dataclasses.replace(base, blocks=blocks), lambda n, s: -1, scene.camera.position)

    pipe = _pipeline(gl, built, "acc_shadow")
    pipe.render(scene, meshes=meshes)
    result = pipe.read_target("colortex3")
    depth = pipe.read_target("depthtex0")[..., 0].astype(np.float64)
    pipe.release()

    normal = result[..., 1:4].astype(np.float64)
    covered = np.linalg.norm(normal, axis=-1) > 0.5
    assert covered.mean() > 0.5
    assert (depth[covered] < 1.0).all() and (depth[~covered] == 1.0).all()
    # Positions from depth alone, as a deferred pack reconstructs them.
    position = _unproject(scene.camera, SIZE, depth * 2.0 - 1.0)[covered]
    n = normal[covered]
    light = celestial(ticks, spr).shadow_light
    facing = n @ light > 0.0
    # Rays start a hundredth of a block off the surface: the depth buffer puts the point within
    # about a thousandth of a block of it at these distances.
    blocked, _ = _march(position + n * 0.01, light, blocks != W.AIR)
    cpu_lit = facing & ~blocked
    gpu_lit = result[..., 0][covered] > 0.5

    # The scene has real cast shadows, not just faces turned away from the sun.
    assert (facing & blocked).sum() > 0.08 * covered.sum()
    assert (facing & ~gpu_lit).sum() > 0.08 * covered.sum()
    # 97 %: one unfiltered (PCF-less) shadow-map texel is 1/16 block here and the lookup is pushed
    # 1/20 block along the normal, so pixels within about a tenth of a block of a shadow's edge, or
    # at a concave corner, can land on the other side; everything else must agree.
    agreement = float((cpu_lit == gpu_lit).mean())
    if agreement < 0.97:
        cpu_img = np.zeros(covered.shape, bool)
        gpu_img = np.zeros(covered.shape, bool)
        cpu_img[covered], gpu_img[covered] = cpu_lit, gpu_lit
        path = _save_diff(f"shadow_{ticks}", cpu_img, gpu_img)
        pytest.fail(f"GPU and CPU shadow tests agree on {agreement:.1%} of covered pixels (diff image: {path})")


# -- material IDs --------------------------------------------------------------------------------

MATERIAL_COLOURS = {10: (255, 0, 0), 11: (0, 255, 0), 12: (0, 0, 255)}
MATERIAL_BLOCKS = {"minecraft:water": 10, "minecraft:sand": 11, "minecraft:glass": 12}


@pytest.mark.gl
def test_material_ids_reach_the_fragment_shader_only_where_their_blocks_are(gl, built, scene_file):
    from enigma_runtime import world as W

    manifest, _ = built("acc_materials")
    assert {(e["block"], e["id"]) for e in manifest["materials"]["blocks"]} == set(MATERIAL_BLOCKS.items())
    scene = scene_file(LAKE_SCENE)
    pipe = _pipeline(gl, built, "acc_materials")
    image = pipe.render(scene)  # meshes built by the runtime, with the manifest's block IDs
    pipe.release()
    rendered = np.zeros(image.shape[:2], np.int64)
    for block_id, colour in MATERIAL_COLOURS.items():
        rendered[(image[..., :3] == colour).all(axis=-1)] = block_id

    # The block each pixel shows, by a ray walked through the world from the eye. Grass tufts and
    # torches count as air: they are thin cutout models, and no mapped block lies under them.
    world = W.generate_world(scene.world)
    solid = ~np.isin(world.blocks, [W.AIR, W.SHORT_GRASS, W.TORCH])
    far = _unproject(scene.camera, SIZE, np.ones(SIZE[::-1]))
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    hit, cell = _march(np.broadcast_to(eye, far.reshape(-1, 3).shape).copy(), far.reshape(-1, 3) - eye, solid)
    ids = {W.BLOCK_INDEX[name]: value for name, value in MATERIAL_BLOCKS.items()}
    kinds = world.blocks[cell[:, 0].clip(0, world.shape[0] - 1), cell[:, 1].clip(0, world.shape[1] - 1),
                         cell[:, 2].clip(0, world.shape[2] - 1)]
    expected = np.where(hit, np.vectorize(lambda k: ids.get(int(k), 0))(kinds), 0).reshape(rendered.shape)

    for block_id in MATERIAL_COLOURS:
        # Each material is on screen, in its exact colour, in about the expected number of pixels.
        assert (rendered == block_id).sum() > 100, f"ID {block_id} is (almost) absent"
        assert abs(int((rendered == block_id).sum()) - int((expected == block_id).sum())) < 0.1 * (expected == block_id).sum()
    # 98 %: the voxel model tops still water at the cell's top, the game 2/16 lower, so rays grazing
    # a shore can hit the neighbouring block; anything more is a wrong ID.
    agreement = float((rendered == expected).mean())
    if agreement < 0.98:
        path = _save_diff("material_ids", expected > 0, rendered > 0)
        pytest.fail(f"rendered IDs agree with the voxels on {agreement:.1%} of pixels (diff image: {path})")


# -- uniforms at full precision -------------------------------------------------------------------

UNIFORM_TIMES = [
    ("sunrise", 0, (96, 54)),
    ("morning", 1000, (96, 54)),
    ("noon", 6000, (37, 21)),
    ("sunset", 12000, (96, 54)),
    ("dusk", 13500, (64, 36)),
    ("midnight", 18000, (96, 54)),
    ("last-tick", 23999, (37, 21)),
    ("second-day-noon", 30000, (96, 54)),
]


@pytest.mark.gl
@pytest.mark.parametrize("ticks, size", [c[1:] for c in UNIFORM_TIMES], ids=[c[0] for c in UNIFORM_TIMES])
def test_uniforms_read_back_from_an_rgba32f_target(gl, built, scene_file, ticks, size):
    manifest, _ = built("acc_uniforms32")
    assert manifest["targets"]["colortex5"]["format"] == "RGBA32F"
    scene = scene_file({"time_ticks": ticks, "size": list(size), "world": {"size_chunks": 1}})
    assert scene.size == size
    pipe = _pipeline(gl, built, "acc_uniforms32", scene.size)
    pipe.render(scene, meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
    got = pipe.read_target("colortex5", _side(manifest, "composite", "colortex5"))
    pipe.release()
    assert got.dtype == np.float32 and got.shape == (size[1], size[0], 4)
    assert (got == got[0, 0]).all()  # one value per frame, on every pixel
    world_time, sun_angle, width, height = (float(v) for v in got[0, 0])
    assert world_time == ticks % 24000
    assert (width, height) == size
    # float32 both ways: Iris's own float arithmetic against the shader's float uniform.
    assert sun_angle == pytest.approx(iris_sun_angle(ticks), abs=2e-7)


# -- allocation and culling ----------------------------------------------------------------------

_GL_TEXTURE_WIDTH, _GL_TEXTURE_HEIGHT = 0x1000, 0x1001


def _live_textures(gl) -> dict[int, tuple[int, int]] | None:
    """``{GL name: (width, height)}`` of every texture object alive in the current context.

    Asks GL itself (``glIsTexture`` over the low names, ``glGetTextureLevelParameteriv`` for the
    size), independent of what the pipeline reports; None when the entry points are missing.
    """
    path = ctypes.util.find_library("EGL")
    if path is None:
        return None
    egl = ctypes.CDLL(path)
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    is_tex = egl.eglGetProcAddress(b"glIsTexture")
    level = egl.eglGetProcAddress(b"glGetTextureLevelParameteriv")
    if not is_tex or not level:
        return None
    is_texture = ctypes.CFUNCTYPE(ctypes.c_ubyte, ctypes.c_uint)(is_tex)
    get_level = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.c_uint,
                                 ctypes.POINTER(ctypes.c_int))(level)
    out = {}
    value = ctypes.c_int()
    for name in range(1, 4096):
        if is_texture(name):
            get_level(name, 0, _GL_TEXTURE_WIDTH, ctypes.byref(value))
            w = value.value
            get_level(name, 0, _GL_TEXTURE_HEIGHT, ctypes.byref(value))
            out[name] = (w, value.value)
    gl.clear_errors()
    return out


# An odd size no helper texture (atlas, lightmap, dummies) has, so GL's list can be filtered by it.
ALLOC_SIZE = (93, 51)
ALLOC_PACKS = ["engine", "flips", "acc_shadow", "acc_uniforms32"]


@pytest.mark.gl
@pytest.mark.parametrize("name", ALLOC_PACKS)
def test_only_the_manifests_targets_are_allocated(gl, built, scene_file, name):
    manifest, _ = built(name)
    scene = scene_file({"camera": {"position": [32, 80, 8], "look_at": [32, 64, 40]},
                        "world": {"size_chunks": 4, "tree_density": 0}})
    before = _live_textures(gl)
    pipe = _pipeline(gl, built, name, ALLOC_SIZE)
    for _ in range(2):  # the second frame must not add anything either (no per-frame allocations)
        pipe.render(scene)
    allocated = pipe.allocated_textures()
    targets = manifest["targets"]
    shadow_res = int(manifest["shadow"]["shadowMapResolution"])
    for key, tex in allocated.items():
        target, _, side = key.partition(".")
        assert target in targets, f"`{key}` is not a manifest target"
        assert side != "alt" or targets[target].get("alt"), f"`{key}`: the manifest gives `{target}` no alt side"
        want = (shadow_res, shadow_res) if targets[target]["kind"].startswith("shadow") else ALLOC_SIZE
        assert tuple(tex.size) == want
    # Every target the manifest's passes touch exists, and nothing else.
    assert {k.split(".")[0] for k in allocated} == set(targets)

    after = _live_textures(gl)
    if before is not None and after is not None:
        sizes = {ALLOC_SIZE, (shadow_res, shadow_res)}
        new = {n for n, s in after.items() if n not in before and s in sizes}
        ours = {tex.glo for tex in allocated.values()}
        # GL's own list: the targets plus one RGBA8 output image the final pass draws into.
        assert ours <= new
        assert len(new - ours) == 1, f"textures GL holds that are no target: {sorted(new - ours)}"
    pipe.release()
    if before is not None:
        leaked = {n for n in _live_textures(gl) if n not in before}
        assert not leaked, f"release() left {len(leaked)} textures behind"


@pytest.mark.gl
def test_regions_behind_the_camera_are_culled_without_changing_the_image(gl, built, scene_file, monkeypatch):
    from enigma_runtime import mesh as runtime_mesh

    # 80 x 80 blocks = 2 x 2 regions of 64; the camera at z = 30 looks north, so the southern row
    # (z >= 64) lies wholly behind it.
    scene = scene_file({"camera": {"position": [40, 90, 30], "yaw": 180, "pitch": 10},
                        "world": {"size_chunks": 5, "tree_density": 0}})
    camera = scene.camera
    view_proj = camera.view_projection(SIZE[0] / SIZE[1]).astype(np.float64)
    forward = np.asarray(camera.basis()[2])

    def behind(region) -> bool:
        lo, hi = region.bounds_min, region.bounds_max
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        return bool((corners @ forward < camera.near).all())

    calls = []
    real = runtime_mesh.visible_regions

    def counting(mesh, matrix):
        kept = real(mesh, matrix)
        calls.append((np.asarray(matrix, np.float64), list(mesh.regions), kept))
        return kept

    monkeypatch.setattr(runtime_mesh, "visible_regions", counting)
    pipe = _pipeline(gl, built, "engine")
    culled_image = pipe.render(scene)
    camera_calls = [c for c in calls if np.allclose(c[0], view_proj, atol=1e-4)]
    assert camera_calls, "no geometry pass culled with the camera's matrix"
    behind_total = 0
    for _matrix, regions, kept in camera_calls:
        assert all(any(k is r for r in regions) for k in kept)
        gone = [r for r in regions if behind(r)]
        behind_total += len(gone)
        assert not any(k is r for k in kept for r in gone), "a region behind the camera was drawn"
    terrain = [c for c in camera_calls if len(c[1]) == 4]
    assert terrain and all(len(kept) <= 2 for _m, _r, kept in terrain)
    assert behind_total >= 2
    # The pipeline's own counter agrees: of the four region columns, the southern two are culled.
    stats = pipe.cull_stats()
    assert (stats.visible, stats.culled) == (2, 2)

    # Drawing every region instead gives the same picture: culling only drops what is off screen.
    monkeypatch.setattr(runtime_mesh, "visible_regions", lambda mesh, matrix: list(mesh.regions))
    pipe.state = type(pipe.state)()  # the same frame counter, so frame-dependent values match
    full_image = pipe.render(scene)
    pipe.release()
    assert np.array_equal(culled_image, full_image)
