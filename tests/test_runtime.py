"""The moderngl runtime: manifests from `tests/runtime_packs/` rendered on llvmpipe, pixel by pixel."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest


TESTS = Path(__file__).resolve().parent
PACKS = TESTS / "runtime_packs"
SIZE = (64, 36)


# -- pure helpers (no GL) ------------------------------------------------------------------------

PREPARE_CASES = [
    ("include-in-line-comment", '// see #include "a.glsl"\nvoid main() {}\n', '// see #_nclude "a.glsl"\nvoid main() {}\n'),
    ("include-in-block-comment", '/* x\n  #include "b" */\nint y;', '/* x\n  #_nclude "b" */\nint y;'),
    ("line-directive-blanked", "#version 330\n#line 1 0\n#line 5 2\nint x;\n", "#version 330\n\n\nint x;\n"),
    ("line-inside-comment-kept", "/*\n#line 3 1 */ int x;", "/*\n#line 3 1 */ int x;"),
    ("active-code-untouched", "int include = 1; // ok\n", "int include = 1; // ok\n"),
]


@pytest.mark.parametrize("text, expected", [c[1:] for c in PREPARE_CASES], ids=[c[0] for c in PREPARE_CASES])
def test_prepare_text_defuses_includes_and_keeps_lines(text, expected):
    from enigma_pack.core.glsl.prepare import prepare_text

    out = prepare_text(text)
    assert out == expected
    assert out.count("\n") == text.count("\n")


SIZE_CASES = [("plain", "64x36", (64, 36)), ("upper-x", "320X180", (320, 180)), ("spaces", " 8 x 4 ", (8, 4))]


@pytest.mark.parametrize("text, expected", [c[1:] for c in SIZE_CASES], ids=[c[0] for c in SIZE_CASES])
def test_parse_size(text, expected):
    from enigma_pack.app.options import parse_size

    assert parse_size(text) == expected


@pytest.mark.parametrize("text", ["64", "0x10", "64x36x2", "9000x10", "axb"], ids=["one", "zero", "three", "huge", "letters"])
def test_parse_size_rejects(text):
    from enigma_pack.app.options import parse_size

    with pytest.raises(ValueError):
        parse_size(text)


# (ticks, sunAngle, shadowAngle, sun above the horizon): vanilla's eased celestial angle.
CELESTIAL = [
    ("sunrise", 0, 0.0345, 0.0345, True),
    ("noon", 6000, 0.25, 0.25, True),
    ("sunset", 12000, 0.4655, 0.4655, True),
    ("midnight", 18000, 0.75, 0.25, False),
]


@pytest.mark.parametrize("ticks, sun_angle, shadow_angle, day", [c[1:] for c in CELESTIAL], ids=[c[0] for c in CELESTIAL])
def test_celestial_model(ticks, sun_angle, shadow_angle, day):
    from enigma_runtime.uniforms import celestial

    c = celestial(ticks)
    assert c.sun_angle == pytest.approx(sun_angle, abs=1e-3)
    assert c.shadow_angle == pytest.approx(shadow_angle, abs=1e-3)
    assert (c.sun[1] > -1e-9) == day
    assert np.allclose(c.shadow_light, c.sun if day else c.moon)


FORMATS = [
    ("rgba8", "RGBA8", 4, "f1", False),
    ("rgba16f", "RGBA16F", 4, "f2", False),
    ("rgba16-normalized", "RGBA16", 4, "nu2", False),
    ("r32ui-integer", "R32UI", 1, "u4", True),
    ("r11g11b10", "R11F_G11F_B10F", 3, "f2", False),
]


@pytest.mark.parametrize("name, components, dtype, integer", [c[1:] for c in FORMATS], ids=[c[0] for c in FORMATS])
def test_format_layouts(name, components, dtype, integer):
    from enigma_runtime.formats import layout_for

    layout = layout_for(name)
    assert (layout.components, layout.dtype, layout.integer) == (components, dtype, integer)


def test_shadow_projection_covers_shadow_distance():
    from enigma_runtime.uniforms import celestial, shadow_matrices

    view, proj = shadow_matrices((10.0, 70.0, 10.0), celestial(6000), {"shadowDistance": 96.0, "shadowIntervalSize": 2.0})
    # Noon: the light is straight up, so a point 90 blocks east of the player is inside the map
    # (|x| < 1 in clip space) and one 100 blocks east is outside.
    inside = proj @ view @ np.array([90.0, 0.0, 0.0, 1.0])
    outside = proj @ view @ np.array([100.0, 0.0, 0.0, 1.0])
    assert max(abs(inside[0]), abs(inside[1])) < 1.0 < max(abs(outside[0]), abs(outside[1]))


BLOCK_IDS = [
    ("plain", "minecraft:stone", {}, 1),
    ("no-namespace", "stone", {}, 1),
    ("state-match", "minecraft:oak_log", {"axis": "y"}, 20),
    ("state-mismatch-falls-through", "minecraft:oak_log", {"axis": "x"}, 21),
    ("unmapped", "minecraft:dirt", {}, -1),
]


@pytest.mark.parametrize("name, states, expected", [c[1:] for c in BLOCK_IDS], ids=[c[0] for c in BLOCK_IDS])
def test_material_lookup(name, states, expected):
    from enigma_runtime.pipeline import material_lookup

    table = {"blocks": [
        {"block": "minecraft:stone", "id": 1, "states": {}, "tag": False},
        {"block": "minecraft:oak_log", "id": 20, "states": {"axis": "y"}, "tag": False},
        {"block": "minecraft:oak_log", "id": 21, "states": {}, "tag": False},
        {"block": "minecraft:stone", "id": 99, "states": {}, "tag": False},  # a later claim loses
        {"block": "minecraft:dirt", "id": 5, "states": {}, "tag": True},  # tags are not block names
    ]}
    assert material_lookup(table)(name, states) == expected


# -- GL fixtures ---------------------------------------------------------------------------------


def _pipeline(gl, built, name, size=SIZE):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built(name)
    return Pipeline.from_manifest(manifest, root, gl, size)


# No meshes: the fullscreen fixtures overwrite the whole screen, so the world need not be drawn.
NO_MESHES: dict = {}
WHITE_ATLAS = np.full((4, 4, 4), 255, np.uint8)


def _render(pipe, scene, frames=1):
    out = None
    for _ in range(frames):
        out = pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    return out


def _pass(manifest, pass_id):
    return next(p for p in manifest["passes"] if p["id"] == pass_id)


# -- rendering -----------------------------------------------------------------------------------


@pytest.mark.gl
@pytest.mark.parametrize("size", [(64, 36), (17, 9)], ids=["64x36", "odd-17x9"])
def test_constant_composite_gives_exact_pixels(gl, built, scene, size):
    pipe = _pipeline(gl, built, "constants", size)
    image = _render(pipe, scene)
    assert image.shape == (size[1], size[0], 4) and image.dtype == np.uint8
    assert (image == np.array([51, 102, 204, 255], np.uint8)).all()
    pipe.release()


@pytest.mark.gl
def test_pingpong_chain_reads_and_writes_the_right_sides(gl, built, scene):
    manifest, _ = built("pingpong")
    # The flip schedule the runtime must follow: composite writes colortex2 to alt, composite1 reads
    # alt and writes main, composite2 reads main; the history buffer is copied back at frame end.
    assert _pass(manifest, "composite1")["reads"]["colortex2"] == "alt"
    assert _pass(manifest, "composite2")["reads"]["colortex2"] == "main"
    assert _pass(manifest, "end_of_frame")["copies"] == [{"from": "alt", "target": "colortex3", "to": "main"}]
    pipe = _pipeline(gl, built, "pingpong")
    # red = 0.2 * 2 + 0.4 (a wrong side reads the clear colour 0 and gives 0.4 or 0.8 -> 102/204
    # only by the exact path); green = the history: 0.2 more every frame.
    expected = [(204, 51), (204, 102), (204, 153)]
    got = []
    for _ in expected:
        image = _render(pipe, scene)
        assert (image[..., :2] == image[0, 0, :2]).all()
        got.append(tuple(int(v) for v in image[0, 0, :2]))
    assert got == expected
    pipe.release()


@pytest.mark.gl
def test_per_target_blend(gl, built, scene):
    manifest, _ = built("blend")
    blends = [a["blend"] for a in _pass(manifest, "composite")["attachments"]]
    assert blends[0] != "off" and blends[1] == "off"
    pipe = _pipeline(gl, built, "blend")
    image = _render(pipe, scene)
    # colortex1 (cleared to white) blended: 0.4 * src + 0.6 * dst; colortex2 written as is.
    assert np.abs(image[0, 0, :3].astype(int) - [214, 153, 0]).max() <= 1
    blended = pipe.read_target("colortex1", "alt")[2, 2]
    plain = pipe.read_target("colortex2", "alt")[2, 2]
    assert np.allclose(blended, [1.0, 0.84, 0.6, 0.4], atol=1.5 / 255)
    assert np.allclose(plain, [1.0, 0.6, 0.0, 0.4], atol=1.5 / 255)
    pipe.release()


ALLOCATED = [
    ("constants", {"colortex0.main", "colortex0.alt", "depthtex0"}),
    ("pingpong", {"colortex0.main", "colortex0.alt", "colortex2.main", "colortex2.alt", "colortex3.main",
                  "colortex3.alt", "depthtex0"}),
    # colortex1 and colortex2 are only ever written and read on their alt side.
    ("blend", {"colortex0.main", "colortex0.alt", "colortex1.alt", "colortex2.alt", "depthtex0"}),
    ("compute", {"colortex0.main", "colortex0.alt", "colortex2.main", "depthtex0"}),
]


@pytest.mark.gl
@pytest.mark.parametrize("name, expected", ALLOCATED, ids=[c[0] for c in ALLOCATED])
def test_only_manifest_targets_are_allocated(gl, built, scene, name, expected):
    manifest, _ = built(name)
    pipe = _pipeline(gl, built, name)
    s = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, yaw=0.0, pitch=0.0))
    for _ in range(2):
        pipe.render(s, meshes={"terrain_solid": _floor(s.camera)}, atlas=WHITE_ATLAS)
    allocated = set(pipe.allocated_textures())
    assert allocated == expected
    assert {key.split(".")[0] for key in allocated} <= set(manifest["targets"])
    assert not any(k.endswith(".alt") and not manifest["targets"][k.split(".")[0]]["alt"] for k in allocated)
    pipe.release()


@pytest.mark.gl
def test_compute_pass_writes_its_image(gl, built, scene):
    manifest, _ = built("compute")
    assert _pass(manifest, "composite_a")["kind"] == "compute"
    pipe = _pipeline(gl, built, "compute")
    image = _render(pipe, scene)
    # Every texel, the odd 64x36 edge included: the dispatch is rounded up to whole work groups.
    assert (image[..., 0] == 153).all()
    pipe.release()


@pytest.mark.gl
def test_a_target_used_only_through_images_is_shared_by_its_passes(gl, built, scene):
    """colortex3 is never sampled: one compute pass stores 100 into `colorimg3`, the next raises the
    even columns to 150 with `imageAtomicMax`, a fragment pass `imageLoad`s it. The target is
    planned from its image uses (R32UI, from its format directive), so all three see one texture;
    before, it was not planned, the images stayed unbound and the frame was black."""
    manifest, _ = built("image_only")
    target = manifest["targets"]["colortex3"]
    assert target["format"] == "R32UI"
    assert set(target["written_by"]) == {"composite_compute", "composite1_compute", "composite2"}
    pipe = _pipeline(gl, built, "image_only")
    image = _render(pipe, scene)
    assert (image[:, 0::2, 0] == 150).all() and (image[:, 1::2, 0] == 100).all()
    pipe.release()


@pytest.mark.gl
def test_custom_texture_replaces_the_sampler(gl, built, scene):
    manifest, _ = built("custom_texture")
    assert _pass(manifest, "composite")["textures"] == ["colortex5"]
    pipe = _pipeline(gl, built, "custom_texture")
    image = _render(pipe, scene)
    # The 2x1 image (red, blue), nearest-filtered per its .mcmeta, stretched over the screen.
    assert (image[:, : SIZE[0] // 2, :3] == [255, 0, 0]).all()
    assert (image[:, SIZE[0] // 2 :, :3] == [0, 0, 255]).all()
    assert "colortex5.main" not in pipe.allocated_textures()
    pipe.release()


@pytest.mark.gl
def test_raw_textures_are_sampled_linearly_and_clamped_unless_their_mcmeta_says_otherwise(gl, built, scene):
    manifest, _ = built("raw_texture")
    modes = {t["name"]: (t["filter"], t["wrap"]) for t in manifest["textures"]}
    assert modes == {"colortex5": ("linear", "clamp"), "colortex6": ("nearest", "clamp")}
    pipe = _pipeline(gl, built, "raw_texture")
    image = _render(pipe, scene).astype(int)
    pipe.release()
    w, h = SIZE
    top, bottom = image[: h // 2 - 1, :, :3], image[h // 2 + 1 :, :, :3]
    # Linear: pure red and blue at the clamped ends, a blend between; repeat would blend the ends too.
    assert (top[:, : w // 4 - 1] == [255, 0, 0]).all() and (top[:, -(w // 4) + 1 :] == [0, 0, 255]).all()
    middle = top[:, w // 2]
    assert (np.abs(middle[:, 0] - 128) <= 8).all() and (np.abs(middle[:, 2] - 128) <= 8).all()
    # blur off: a hard edge in the middle.
    assert (bottom[:, : w // 2] == [255, 0, 0]).all() and (bottom[:, w // 2 :] == [0, 0, 255]).all()


@pytest.mark.gl
def test_atlas_pbr_variants_are_flat_maps_and_other_resources_read_black(gl, built, scene):
    manifest, _ = built("resource_texture")
    kinds = {t["name"]: t["resource_kind"] for t in manifest["textures"]}
    assert kinds == {"colortex5": "atlas_normals", "colortex6": "atlas_specular", "depthtex2": "unknown"}
    pipe = _pipeline(gl, built, "resource_texture")
    image = _render(pipe, scene).astype(int)
    codes = [d.code for d in pipe.diagnostics.sorted()]
    res = pipe.resources
    bound = {n: res.custom_texture(n, "composite").texture for n in ("colortex5", "colortex6", "depthtex2")}
    assert bound == {"colortex5": res.aux_texture("normals"), "colortex6": res.aux_texture("specular"),
                     "depthtex2": res.aux_texture("black")}
    pipe.release()
    w = SIZE[0]
    normal, specular, sun = image[:, 2 : w // 3 - 2, :3], image[:, w // 3 + 2 : 2 * w // 3 - 2, :3], image[:, -(w // 3) + 2 :, :3]
    assert (np.abs(normal - [128, 128, 255]) <= 1).all()  # flat tangent-space normal
    assert (specular == 0).all()  # no specular, alpha 0
    # The depth target the sampler is named after would read 1.0 (white) where nothing was drawn.
    assert (sun == 0).all()
    assert codes.count("EP436") == 1


@pytest.mark.gl
def test_mipmaps_are_generated_before_the_pass(gl, built, scene):
    manifest, _ = built("mipmaps")
    assert _pass(manifest, "composite1")["mipmaps"] == ["colortex2"]
    pipe = _pipeline(gl, built, "mipmaps")
    image = _render(pipe, scene)
    # Red: the coarsest mip level of a 0/1 checkerboard is its mean; green: level 0 is still 0 or 1.
    assert np.abs(image[..., 0].astype(int) - 128).max() <= 1
    assert set(np.unique(image[..., 1])) <= {0, 255}
    pipe.release()


TIMES = [("morning", 1000, 0.0, 192.0), ("noon", 6000, 0.0, 140.0), ("night-rain", 15000, 0.5, 230.5)]


@pytest.mark.gl
@pytest.mark.parametrize("ticks, rain, cloud_height", [c[1:] for c in TIMES], ids=[c[0] for c in TIMES])
def test_uniforms_reach_programs(gl, built, scene, ticks, rain, cloud_height):
    from enigma_runtime.uniforms import celestial

    manifest, _ = built("uniforms")
    assert [u["name"] for u in manifest["custom_uniforms"]] == ["halfWidth"]
    pipe = _pipeline(gl, built, "uniforms")
    s = dataclasses.replace(scene, time_ticks=ticks, rain=rain,
                            world=dataclasses.replace(scene.world, cloud_height=cloud_height))
    first = _render(pipe, s)
    second = _render(pipe, s)
    # final: viewWidth, viewHeight, frameCounter, and the custom uniform halfWidth = viewWidth / 2.
    assert tuple(first[0, 0]) == (64, 36, 0, 32)
    assert tuple(second[0, 0]) == (64, 36, 1, 32)
    side = _pass(manifest, "composite")["attachments"][0]["side"]
    got = pipe.read_target("colortex0", side)[1, 1]
    # cloudHeight follows the scene's world (it was once fixed at 192, whatever the scene said).
    want = [celestial(ticks).sun_angle, ticks / 24000.0, rain, cloud_height / 256.0]
    assert np.allclose(got, want, atol=1.0 / 255)
    pipe.release()


class _Region:
    def __init__(self, lo, hi, first, count):
        self.bounds_min, self.bounds_max = np.array(lo, np.float32), np.array(hi, np.float32)
        self.first, self.count = first, count


class _Mesh:
    """A stand-in mesh: one quad in player space (origin = the camera)."""

    def __init__(self, corners, color, origin):
        from enigma_runtime.mesh import VERTEX_DTYPE

        v = np.zeros(4, VERTEX_DTYPE)
        v["vaPosition"] = corners
        v["vaColor"] = color
        v["vaNormal"] = (0.0, 1.0, 0.0)
        v["vaUV2"] = (0, 240)
        self.vertices = v
        self.indices = np.array([0, 1, 2, 0, 2, 3], np.uint32)
        c = np.asarray(corners, np.float32)
        self.regions = [_Region(c.min(0), c.max(0), 0, 6)]
        self.origin = origin


def _floor(camera):
    # One block below the eye, ahead of a camera at yaw 0 (which looks towards +Z), wound
    # counter-clockwise seen from above (cross((v1 - v0), (v2 - v0)) points up).
    corners = [(-50, -1, 0.2), (-50, -1, 60), (50, -1, 60), (50, -1, 0.2)]
    return _Mesh(corners, (0.2, 0.6, 0.4, 1.0), camera.position)


@pytest.mark.gl
def test_geometry_pass_draws_the_mesh_and_clears_to_fog(gl, built, scene):
    from enigma_runtime.uniforms import sky_colors

    cam = dataclasses.replace(scene.camera, yaw=0.0, pitch=0.0)
    s = dataclasses.replace(scene, camera=cam, time_ticks=6000)
    floor = _floor(cam)
    pipe = _pipeline(gl, built, "constants")
    pipe.render(s, meshes={"terrain_solid": floor}, atlas=WHITE_ATLAS)
    # The composite writes colortex0's alt side; main keeps what the gbuffers passes drew.
    color = pipe.read_target("colortex0", "main")
    depth = pipe.read_target("depthtex0")
    fog = np.array(sky_colors(6000)[1])
    assert np.allclose(color[0, SIZE[0] // 2, :3], fog, atol=1.5 / 255)  # top row: the clear colour
    assert depth[0, SIZE[0] // 2, 0] == 1.0
    bottom = color[-1, SIZE[0] // 2, :3]
    assert depth[-1, SIZE[0] // 2, 0] < 1.0
    # gbuffers_terrain shades the vertex colour by face and light, but keeps its hue.
    assert bottom[1] > bottom[0] and bottom[1] > bottom[2] and not np.allclose(bottom, fog, atol=0.05)
    pipe.release()


@pytest.mark.gl
def test_shadow_pass_and_depth_snapshot(gl, built, scene):
    manifest, _ = built("shadows")
    assert manifest["shadow"]["enabled"]
    assert [p["id"] for p in manifest["passes"] if p["kind"] == "copy"] == ["depthtex1_snapshot"]
    cam = dataclasses.replace(scene.camera, yaw=0.0, pitch=0.0)
    s = dataclasses.replace(scene, camera=cam, time_ticks=6000)
    water = _Mesh([(-50, -0.5, 0.2), (-50, -0.5, 60), (50, -0.5, 60), (50, -0.5, 0.2)], (0.2, 0.3, 0.9, 0.5), cam.position)
    pipe = _pipeline(gl, built, "shadows")
    pipe.render(s, meshes={"terrain_solid": _floor(cam), "terrain_translucent": water}, atlas=WHITE_ATLAS)
    d0, d1 = pipe.read_target("depthtex0")[..., 0], pipe.read_target("depthtex1")[..., 0]
    # depthtex1 is copied before the water: it sees the floor where depthtex0 sees the nearer water.
    assert d0[-1, 32] < d1[-1, 32] < 1.0
    assert d0[0, 32] == d1[0, 32] == 1.0
    shadow = pipe.read_target("shadowtex0")[..., 0]
    # At noon the light looks straight down: the 100 x 60 block floor covers part of the
    # ±160-block map, the rest stays at the clear depth.
    assert shadow.min() < 1.0 and shadow.max() == 1.0
    assert (shadow < 1.0).mean() == pytest.approx(100 * 59.8 / 320**2, abs=0.005)
    assert "shadowtex1" not in pipe.allocated_textures()
    pipe.release()


@pytest.mark.gl
def test_compile_error_carries_the_driver_log(gl, built):
    from enigma_runtime.pipeline import ProgramError

    with pytest.raises(ProgramError) as info:
        _pipeline(gl, built, "broken_glsl")
    err = info.value
    assert err.program == "composite" and err.stage == "fragment"
    assert "undeclaredValue" in err.log
    spans = {(d.span.path, d.span.line) for d in err.diagnostics()}
    assert ("shaders/composite.fsh", 6) in spans


# -- the CLI -------------------------------------------------------------------------------------


@pytest.mark.gl
def test_render_cli_default_pack_writes_png(runner, tmp_path, gl):
    from PIL import Image

    from enigma_pack.cli.render import render

    out = tmp_path / "frame.png"
    r = runner.invoke(render, ["--size", "64x36", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "64x36" in r.stdout
    img = np.asarray(Image.open(out))
    assert img.shape[:2] == (36, 64)
    # Sky above, terrain below: many colours, not one flat fill.
    assert img[..., :3].std() > 10
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 50
    assert not np.array_equal(img[0, 32], img[-1, 32])


@pytest.mark.gl
def test_render_cli_maps_compile_errors_to_pack_lines(runner, tmp_path, gl):
    from enigma_pack.cli.render import render

    r = runner.invoke(render, [str(PACKS / "broken_glsl"), "--size", "16x9", "-o", str(tmp_path / "x.png"),
                               "--format", "concise"])
    assert r.exit_code == 1
    # Mesa reports a column (17 after the column fix-up); NVIDIA's log has none (column 1).
    column = 17 if "llvmpipe" in gl.info.get("GL_RENDERER", "") or "Mesa" in gl.info.get("GL_VENDOR", "") else 1
    assert f"broken_glsl/shaders/composite.fsh:6:{column}: EP431" in r.stderr
    assert "Traceback" not in r.output
    assert not (tmp_path / "x.png").exists()


CLI_ERRORS = [
    ("unknown-scene", ["--scene", "no-such-scene"], 1, "EP439"),
    ("bad-size", ["--size", "12"], 2, "WIDTHxHEIGHT"),
]


@pytest.mark.parametrize("args, code, text", [c[1:] for c in CLI_ERRORS], ids=[c[0] for c in CLI_ERRORS])
def test_render_cli_user_errors(runner, tmp_path, args, code, text):
    from enigma_pack.cli.render import render

    r = runner.invoke(render, [str(PACKS / "constants"), "-o", str(tmp_path / "x.png"), "--format", "concise", *args])
    assert r.exit_code == code
    assert text in r.output
    assert "Traceback" not in r.output
