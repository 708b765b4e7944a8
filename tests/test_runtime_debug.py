"""Runtime debugging: pipeline state cache, target dumps, pass timings, NaN/Inf tracer, region overlays."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load

TESTS = Path(__file__).resolve().parent
PACKS = TESTS / "runtime_packs"
SIZE = (64, 36)
NO_MESHES: dict = {}
WHITE_ATLAS = np.full((4, 4, 4), 255, np.uint8)

# -- state cache keys (no GL) --------------------------------------------------------------------

_BLEND = {"src": "SRC_ALPHA", "dst": "ONE_MINUS_SRC_ALPHA", "src_alpha": "ONE", "dst_alpha": "ZERO"}
_BASE = {
    "id": "shadow_solid",
    "geometry": "terrain_solid",
    "attachments": [{"slot": 0, "target": "colortex1", "blend": "off"},
                    {"slot": 1, "target": "colortex2", "blend": "off"}],
    "blend_op": "ADD",
    "depth": {"test": "LEQUAL", "write": True},
    "cull": "BACK",
    "alpha_test": None,
}


def _variant(**changes) -> dict:
    spec = copy.deepcopy(_BASE)
    for key, value in changes.items():
        if key == "blend1":
            spec["attachments"][1]["blend"] = value
        else:
            spec[key] = value
    return spec


_D24 = "DEPTH_COMPONENT24"

# (id, other pass, other formats, other depth format, same entry?)
KEY_CASES = [
    ("other-pass-same-state", _variant(id="shadow_water", geometry="terrain_translucent"), None, _D24, True),
    ("blend-of-one-attachment", _variant(blend1=_BLEND), None, _D24, False),
    ("blend-op", _variant(blend_op="MAX"), None, _D24, False),
    ("depth-test", _variant(depth={"test": "GEQUAL", "write": True}), None, _D24, False),
    ("depth-write", _variant(depth={"test": "LEQUAL", "write": False}), None, _D24, False),
    ("cull", _variant(cull="NONE"), None, _D24, False),
    ("alpha-ref", _variant(alpha_test={"func": "GREATER", "ref": 0.1}), None, _D24, False),
    ("attachment-format", _BASE, ("RGBA16F", "RGBA8"), _D24, False),
    ("depth-format", _BASE, None, "DEPTH_COMPONENT32F", False),
]


@pytest.mark.parametrize("other, formats, depth_format, same", [c[1:] for c in KEY_CASES],
                         ids=[c[0] for c in KEY_CASES])
def test_state_key_identity(other, formats, depth_format, same):
    from enigma_runtime.state_cache import state_key

    base = state_key("engine_shadow", "terrain", _BASE, ("RGBA8", "RGBA8"), _D24)
    key = state_key("engine_shadow", "terrain", other, formats or ("RGBA8", "RGBA8"), depth_format)
    assert (key == base) is same
    assert (hash(key) == hash(base)) if same else True


def test_state_key_without_depth_attachment_ignores_depth_state():
    from enigma_runtime.state_cache import state_key

    a = state_key("p", "fullscreen", _variant(depth={"test": "LEQUAL", "write": True}), ["RGBA8"], None)
    b = state_key("p", "fullscreen", _variant(depth={"test": "OFF", "write": False}), ["RGBA8"], None)
    assert a == b and a.depth_test == "OFF" and not a.depth_write


LAYOUT_CASES = [
    ("terrain_solid", "terrain"), ("terrain_translucent", "terrain"), ("sky", "sky"), ("sky_textured", "sky"),
    ("clouds", "clouds"), ("weather", "weather"), (None, "fullscreen"),
]


@pytest.mark.parametrize("geometry, layout", LAYOUT_CASES, ids=[str(c[0]) for c in LAYOUT_CASES])
def test_layout_for_geometry(geometry, layout):
    from enigma_runtime.state_cache import layout_for_geometry

    assert layout_for_geometry(geometry) == layout


def test_layouts_are_created_lazily_from_the_mesh_record():
    from enigma_runtime.mesh import VERTEX_DTYPE, vertex_format
    from enigma_runtime.state_cache import LAYOUT_NAMES, LayoutRegistry

    reg = LayoutRegistry()
    assert reg.names() == []
    terrain = reg.get("terrain")
    assert reg.names() == ["terrain"]
    assert (terrain.format, list(terrain.attributes)) == vertex_format(None)
    assert terrain.stride == VERTEX_DTYPE.itemsize == 112
    # A subset pads the rest exactly as the mesh module's own helper does.
    assert terrain.format_for({"vaPosition", "vaUV0"}) == vertex_format({"vaPosition", "vaUV0"})[0]
    for name in LAYOUT_NAMES:
        assert reg.get(name).fields == terrain.fields
    assert sorted(reg.names()) == sorted(LAYOUT_NAMES)
    with pytest.raises(KeyError):
        reg.get("hand")


def test_layout_content_binds_aliases_to_their_source_bytes():
    from enigma_runtime.state_cache import LayoutRegistry

    lay = LayoutRegistry().get("terrain")
    buf = object()
    content = lay.content(buf, {"vaPosition", "iris_Entity"})
    assert content[0] == (buf, lay.format_for({"vaPosition"}), "vaPosition")
    assert content[1] == (buf, lay.format_for({"mc_Entity"}), "iris_Entity")
    assert lay.content(buf, set()) == []


def test_foreign_vertex_records_get_their_own_layout():
    from enigma_runtime.state_cache import LayoutRegistry

    reg = LayoutRegistry()
    std = reg.get("terrain")
    assert reg.matching("terrain", std.fields, std.stride) is std
    odd = reg.matching("terrain", [("vaPosition", 0, 12, "3f")], 12)
    assert odd.name == "terrain~1" and odd.format == "3f"
    assert reg.matching("terrain", [("vaPosition", 0, 12, "3f")], 12) is odd


# -- viewing and the contact sheet (no GL) -------------------------------------------------------

VIEW_CASES = [
    # Float: clamp, then sRGB; NaN and Inf magenta.
    ("float-half", "float", [0.5, 0.0, 1.0], [188, 0, 255]),
    ("float-clamped", "float", [2.0, -1.0, 0.25], [255, 0, 137]),
    ("float-nan", "float", [np.nan, 0.0, 0.0], [255, 0, 255]),
    ("float-inf", "float", [0.0, np.inf, 0.0], [255, 0, 255]),
    # Normalized: linear.
    ("unorm", "unorm", [0.2, 0.4, 0.8], [51, 102, 204]),
    ("snorm", "snorm", [-1.0, 0.0, 1.0], [0, 128, 255]),
    ("one-channel-grey", "unorm", [0.4], [102, 102, 102]),
    ("two-channels-red-green", "unorm", [0.2, 1.0], [51, 255, 0]),
]


@pytest.mark.parametrize("kind, texel, expected", [c[1:] for c in VIEW_CASES], ids=[c[0] for c in VIEW_CASES])
def test_viewable_mapping(kind, texel, expected):
    from enigma_runtime.debug import viewable

    data = np.array([[texel]], np.float32)
    assert viewable(data, kind)[0, 0].tolist() == expected


def test_depth_view_is_linearised_and_normalised():
    from enigma_runtime.debug import viewable

    near, far = 0.1, 100.0

    def ndc_depth(dist):  # window depth of a point `dist` in front of a perspective camera
        z = (far + near) / (far - near) - 2.0 * far * near / ((far - near) * dist)
        return 0.5 * z + 0.5

    data = np.array([[[ndc_depth(1.0)], [ndc_depth(45.5)], [ndc_depth(90.0)], [1.0]]], np.float32)
    grey = viewable(data, "depth", near, far)[0, :, 0].tolist()
    # Nearest black, farthest light grey, halfway in distance halfway in grey, the clear depth white.
    assert grey[0] == 0 and grey[3] == 255
    assert grey[2] == round(0.8 * 255)
    assert abs(grey[1] - 0.4 * 255) <= 2


def test_integer_view_is_false_colour():
    from enigma_runtime.debug import viewable

    data = np.array([[[0.0], [5.0], [6.0], [5.0]]], np.float32)
    rgb = viewable(data, "integer")[0]
    assert rgb[0].tolist() == [0, 0, 0]
    assert rgb[1].tolist() == rgb[3].tolist() != rgb[2].tolist()
    assert rgb[1].max() > 100


SHEET_CASES = [("one", 1, (168, 128)), ("one-row", 6, (1008, 128)), ("wraps", 7, (1008, 256)),
               ("three-rows", 13, (1008, 384))]


@pytest.mark.parametrize("count, size", [c[1:] for c in SHEET_CASES], ids=[c[0] for c in SHEET_CASES])
def test_contact_sheet_size(count, size):
    from enigma_runtime.debug import contact_sheet, contact_sheet_size

    assert contact_sheet_size(count) == size
    images = [(f"{i:02d} pass\ncolortex{i}", np.full((9, 16, 3), 40 * (i % 6), np.uint8))
              for i in range(count)]
    assert contact_sheet(images).size == size


# -- regions (no GL) -----------------------------------------------------------------------------


def _camera(**kw):
    from enigma_runtime.scene import Camera

    return Camera(**{"position": (0.0, 0.0, 0.0), "yaw": 0.0, "pitch": 0.0, **kw})


def test_box_visibility_follows_the_frustum():
    from enigma_runtime.debug import RegionBox, box_visibility, camera_world_to_clip

    boxes = [RegionBox((0, 0), (-2.0, -2.0, 10.0), (2.0, 2.0, 14.0)),   # ahead (yaw 0 looks +Z)
             RegionBox((0, -1), (-2.0, -2.0, -14.0), (2.0, 2.0, -10.0)),  # behind
             RegionBox((1, 0), (500.0, -2.0, 10.0), (510.0, 2.0, 14.0))]  # far off to the side
    assert box_visibility(boxes, camera_world_to_clip(_camera(), 16 / 9)).tolist() == [True, False, False]


def test_overlay_draws_visible_green_and_culled_red():
    from enigma_runtime.debug import RegionBox, camera_world_to_clip, overlay_regions

    image = np.zeros((36, 64, 4), np.uint8)
    image[..., 3] = 255
    boxes = [RegionBox((0, 0), (-6.0, -2.0, 10.0), (-1.0, 2.0, 14.0)),
             RegionBox((1, 0), (1.0, -2.0, 10.0), (6.0, 2.0, 14.0)),
             RegionBox((0, -1), (-2.0, -2.0, -14.0), (2.0, 2.0, -10.0))]
    to_clip = camera_world_to_clip(_camera(), 64 / 36)
    out = overlay_regions(image, boxes, np.array([True, False, True]), to_clip)
    assert out.shape == image.shape and (out[..., 3] == 255).all()
    green = (out[..., 1] > 200) & (out[..., 0] < 100)
    red = (out[..., 0] > 200) & (out[..., 1] < 100)
    assert green.any() and red.any()
    # yaw 0 looks +Z with +X on the left of the image: the green box (-X) is on the right half.
    assert np.nonzero(green)[1].min() >= 32 and np.nonzero(red)[1].max() < 32
    # The box behind the camera draws nothing (clipped at the near plane, not mirrored).
    only_behind = overlay_regions(image, boxes[2:], np.array([True]), to_clip)
    assert (only_behind == image).all()


def test_scene_cull_camera_key():
    from enigma_runtime.scene import SceneError, parse_scene

    scene = parse_scene("camera: {position: [1, 2, 3]}\n"
                        "cull_camera: {position: [4, 5, 6], yaw: 90, far: 40}\n")
    assert scene.cull_camera.position == (4.0, 5.0, 6.0) and scene.cull_camera.yaw == 90.0
    assert scene.cull_camera.far == 40.0 and scene.camera.position == (1.0, 2.0, 3.0)
    assert parse_scene("rain: 0.5\n").cull_camera is None
    with pytest.raises(SceneError, match=r"`cull_camera\.pitch` must be at most 90"):
        parse_scene("cull_camera: {pitch: 120}\n")
    with pytest.raises(SceneError, match=r"Unknown key `cull_camera\.fob`; did you mean `cull_camera\.fov`"):
        parse_scene("cull_camera: {fob: 60}\n")


# -- GL ------------------------------------------------------------------------------------------

# composite writes a clean RGBA16F colortex3; composite1 overwrites it, with `{expr}` in a 10 x 3
# rectangle (GL rows 10..12, so image rows 23..25 of 36 counting from the top) when `{expr}` is set.
_VSH = """#version 330 core
in vec3 vaPosition;
void main() { gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0); }
"""
_COMPOSITE = """#version 330 core
/*
const int colortex3Format = RGBA16F;
*/
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out3;
void main() { out3 = vec4(%s); }
"""
_COMPOSITE1 = """#version 330 core
/* RENDERTARGETS: 3 */
layout(location = 0) out vec4 out3;
void main() {
    vec2 p = gl_FragCoord.xy;
    bool hit = p.x >= 20.0 && p.x < 30.0 && p.y >= 10.0 && p.y < 13.0;
    out3 = hit ? vec4(%s) : vec4(0.5);
}
"""

FINITE_PACKS = {
    "clean": ("0.25", "0.75"),
    "nan": ("0.25", "0.0 / 0.0"),
    "inf": ("0.25", "1.0 / 0.0"),
    "nan-first-pass": ("0.0 / 0.0", "0.0 / 0.0"),
    # Packed bits, as voxel ray tracers store data: a quiet NaN's bit pattern made a float.
    "nan-bits": ("0.25", "uintBitsToFloat(0x7FC00000u)"),
}


@pytest.fixture(scope="module")
def pack_dir(tmp_path_factory):
    """``pack_dir(name) -> Path``: a `tests/runtime_packs/` pack, or a :data:`FINITE_PACKS` one written out."""
    base = tmp_path_factory.mktemp("debug_packs")

    def get(name: str) -> Path:
        if name not in FINITE_PACKS:
            return PACKS / name
        shaders = base / name / "shaders"
        if not shaders.is_dir():
            shaders.mkdir(parents=True)
            first, second = FINITE_PACKS[name]
            for stage in ("composite", "composite1"):
                (shaders / f"{stage}.vsh").write_text(_VSH)
            (shaders / "composite.fsh").write_text(_COMPOSITE % first)
            (shaders / "composite1.fsh").write_text(_COMPOSITE1 % second)
        return shaders.parent

    return get


@pytest.fixture(scope="module")
def built(tmp_path_factory, pack_dir):
    """``built(name) -> (manifest, root)`` for :func:`pack_dir` packs, built once."""
    cache: dict[str, tuple[dict, Path]] = {}
    base = tmp_path_factory.mktemp("debug_builds")

    def get(name: str):
        if name not in cache:
            result = build_pack(pack_dir(name), base / name)
            assert result.ok, [d.concise() for d in result.errors]
            cache[name] = (load(base / name), base / name)
        return cache[name]

    return get


@pytest.fixture(scope="module")
def world_meshes(scene):
    from enigma_runtime.mesh import build_scene_meshes

    return build_scene_meshes(scene, lambda name, states: -1)


def _pipeline(gl, built, name, size=SIZE, manifest=None):
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_runtime.pipeline import Pipeline

    m, root = built(name)
    return Pipeline.from_manifest(manifest or m, root, gl, size, Diagnostics())


def _pass(manifest, pass_id):
    return next(p for p in manifest["passes"] if p["id"] == pass_id)


class _Quad:
    """A stand-in terrain mesh: one quad, one region (player space, origin = the camera)."""

    def __init__(self, y, camera):
        from enigma_runtime.mesh import Region
        from enigma_runtime.mesh import VERTEX_DTYPE

        corners = np.array([(-50, y, 0.2), (-50, y, 60), (50, y, 60), (50, y, 0.2)], np.float32)
        v = np.zeros(4, VERTEX_DTYPE)
        v["vaPosition"] = corners
        v["vaColor"] = (0.3, 0.6, 0.3, 1.0)
        v["vaNormal"] = (0.0, 1.0, 0.0)
        self.vertices = v
        self.indices = np.array([0, 1, 2, 0, 2, 3], np.uint32)
        self.regions = [Region(corners.min(0), corners.max(0), 0, 6)]
        self.origin = camera.position


def _level(scene):
    return dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, yaw=0.0, pitch=0.0))


def _shadow_meshes(s):
    return {"terrain_solid": _Quad(-1.0, s.camera), "terrain_translucent": _Quad(-0.5, s.camera)}


@pytest.mark.gl
def test_second_frame_is_all_cache_hits(gl, built, scene):
    s = _level(scene)
    meshes = _shadow_meshes(s)
    pipe = _pipeline(gl, built, "shadows")
    pipe.render(s, meshes=meshes, atlas=WHITE_ATLAS)
    first = pipe.state_cache.stats()
    assert first["misses"] == first["entries"] > 0
    pipe.render(s, meshes=meshes, atlas=WHITE_ATLAS)
    second = pipe.state_cache.stats()
    lookups = first["hits"] + first["misses"]
    assert second["misses"] == first["misses"] and second["entries"] == first["entries"]
    assert second["hits"] - first["hits"] == lookups
    assert second["vertex_arrays"] == first["vertex_arrays"]
    pipe.release()


@pytest.mark.gl
@pytest.mark.parametrize("blend, entries", [("off", 1), (_BLEND, 2)],
                         ids=["identical-state-shares", "other-blend-splits"])
def test_passes_with_identical_state_share_an_entry(gl, built, scene, blend, entries):
    manifest = copy.deepcopy(built("shadows")[0])
    # shadow_solid and shadow_water draw the same program with the same state into shadowcolor0.
    solid, water = _pass(manifest, "shadow_solid"), _pass(manifest, "shadow_water")
    for key in ("program", "cull", "depth", "alpha_test"):
        assert solid[key] == water[key]
    water["attachments"][0]["blend"] = blend
    s = _level(scene)
    pipe = _pipeline(gl, built, "shadows", manifest=manifest)
    pipe.render(s, meshes=_shadow_meshes(s), atlas=WHITE_ATLAS)
    shadow = [e for e in pipe.state_cache.entries() if e.key.program == "engine_shadow"]
    assert len(shadow) == entries
    assert {e.key.layout for e in shadow} == {"terrain"}
    # shadow_water is the only pass that can find its state already there (shadow_cutout has no
    # mesh here: the stand-ins have no cutout layer).
    assert pipe.state_cache.stats()["hits"] == (1 if entries == 1 else 0)
    pipe.release()


@pytest.mark.gl
def test_dump_targets_files_sheet_and_known_colour(gl, built, scene, tmp_path):
    from PIL import Image

    from enigma_runtime.debug import TargetDumper, contact_sheet_size

    pipe = _pipeline(gl, built, "constants")
    dumper = TargetDumper(tmp_path / "dump")
    pipe.observers.append(dumper)
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    names = sorted(p.name for p in (tmp_path / "dump").iterdir())
    # No meshes: the geometry passes draw nothing, so only colortex0's alt side is ever allocated.
    assert names == [
        "08_composite_colortex0_alt.png",
        "09_final_output.png",
        "10_end_colortex0_alt.png",
        "10_end_output.png",
        "contact_sheet.png",
    ]
    got = [(d.pass_id, d.target, d.side) for d in dumper.images][:2]
    assert got == [("composite", "colortex0", "alt"), ("final", "output", "main")]
    # composite writes (0.2, 0.4, 0.8) into RGBA8: shown as stored.
    with Image.open(tmp_path / "dump" / "08_composite_colortex0_alt.png") as img:
        assert img.mode == "RGB" and img.size == SIZE
        assert set(img.get_flattened_data()) == {(51, 102, 204)}
    with Image.open(dumper.sheet) as sheet:
        assert sheet.size == contact_sheet_size(4)
        # The first cell shows the constant colour (the thumbnail centre, inside its frame).
        assert sheet.getpixel((4 + 80, 4 + 45)) == (51, 102, 204)
    # A second frame replaces the first frame's dump instead of adding to it.
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert len(dumper.images) == 4 and len(list((tmp_path / "dump").iterdir())) == 5
    pipe.release()


@pytest.mark.gl
def test_dump_of_a_float_target_is_srgb_encoded(gl, built, scene, tmp_path):
    from PIL import Image

    from enigma_runtime.debug import TargetDumper

    manifest, _ = built("clean")
    assert manifest["targets"]["colortex3"]["format"] == "RGBA16F"
    pipe = _pipeline(gl, built, "clean")
    dumper = TargetDumper(tmp_path)
    pipe.observers.append(dumper)
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    side = _pass(manifest, "composite")["attachments"][0]["side"]
    first = next(d for d in dumper.images if d.pass_id == "composite")
    assert (first.target, first.side) == ("colortex3", side)
    with Image.open(first.path) as img:
        # 0.25 linear -> sRGB 0.537 -> 137.
        assert set(img.get_flattened_data()) == {(137, 137, 137)}
    pipe.release()


@pytest.mark.gl
def test_dump_to_an_unwritable_folder_is_a_diagnostic(gl, built, scene, tmp_path):
    from enigma_runtime.debug import TargetDumper

    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    pipe = _pipeline(gl, built, "constants")
    pipe.observers.append(TargetDumper(blocker / "dump"))
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    codes = [d.code for d in pipe.diagnostics.sorted()]
    assert codes.count("EP445") == 1
    pipe.release()


# (pack, pass, count, nan pixels, inf pixels, first pixel)
FINITE_CASES = [
    ("nan", "composite1", 30, 30, 0, (20, 23)),
    ("inf", "composite1", 30, 0, 30, (20, 23)),
    ("nan-first-pass", "composite", SIZE[0] * SIZE[1], SIZE[0] * SIZE[1], 0, (0, 0)),
]


@pytest.mark.gl
@pytest.mark.parametrize("name, pass_id, count, nan, inf, first", FINITE_CASES,
                         ids=[c[0] for c in FINITE_CASES])
def test_check_finite_names_the_first_pass_and_target(gl, built, scene, name, pass_id, count, nan, inf,
                                                      first):
    from enigma_runtime.debug import FiniteChecker

    manifest, _ = built(name)
    pipe = _pipeline(gl, built, name)
    checker = FiniteChecker()
    pipe.observers.append(checker)
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    f = checker.finding
    side = _pass(manifest, pass_id)["attachments"][0]["side"]
    assert (f.pass_id, f.target, f.side) == (pass_id, "colortex3", side)
    assert (f.count, f.nan, f.inf, f.first) == (count, nan, inf, first)
    assert all(not np.isfinite(v) for v in f.value)
    diags = [d for d in pipe.diagnostics.sorted() if d.code == "EP444"]
    assert len(diags) == 1
    d = diags[0]
    assert d.span.path == f"shaders/{pass_id}.fsh"
    assert f"`{pass_id}`" in d.message and "`colortex3`" in d.message
    assert f"{count} of {SIZE[0] * SIZE[1]} pixels" in d.message
    assert f"first at ({first[0]}, {first[1]})" in d.message
    assert not any("bit patterns" in n for n in d.notes)  # `0.0 / 0.0` is a fault, not packed data
    pipe.release()


@pytest.mark.gl
def test_check_finite_says_when_the_nan_may_be_packed_bits(gl, built, scene):
    """A program that makes floats with `uintBitsToFloat` may store packed data whose bits read as
    NaN (Octray's G-buffer): EP444 still names the pass, and a note says the NaN may be data."""
    from enigma_runtime.debug import FiniteChecker

    pipe = _pipeline(gl, built, "nan-bits")
    checker = FiniteChecker()
    pipe.observers.append(checker)
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert (checker.finding.pass_id, checker.finding.nan) == ("composite1", 30)
    (d,) = [d for d in pipe.diagnostics.sorted() if d.code == "EP444"]
    assert any("bit patterns" in n and "`colortex3`" in n for n in d.notes)
    pipe.release()


@pytest.mark.gl
def test_check_finite_on_a_clean_pack_reports_nothing(gl, built, scene):
    from enigma_runtime.debug import FiniteChecker

    pipe = _pipeline(gl, built, "clean")
    checker = FiniteChecker()
    pipe.observers.append(checker)
    for _ in range(2):
        pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert checker.finding is None
    assert ("composite1", "colortex3") in {(p, t) for p, t, _side in checker.checked}
    assert not [d for d in pipe.diagnostics.sorted() if d.code == "EP444"]
    pipe.release()


@pytest.mark.gl
def test_timings_per_pass_median_after_warm_up(gl, built, scene):
    from rich.console import Console

    from enigma_runtime.debug import render_frames, timings_table

    manifest, _ = built("blend")
    pipe = _pipeline(gl, built, "blend")
    image = pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS, timings=True)
    assert image.shape == (SIZE[1], SIZE[0], 4)
    ids = [p["id"] for p in manifest["passes"]]
    assert set(pipe.last_timings) <= set(ids)
    frame = pipe.state.frame
    render_frames(pipe, scene, 3, timings=True, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert pipe.state.frame == frame + 4  # one warm-up frame, then three measured
    assert list(pipe.last_timings) == ids  # every pass, in manifest order
    assert all(isinstance(v, float) and 0.0 <= v < 4000.0 for v in pipe.last_timings.values())
    console = Console(record=True, width=120, no_color=True)
    console.print(timings_table(pipe, pipe.last_timings, 3))
    text = console.export_text()
    assert "median of 3 frames" in text and "share" in text and "composite1" in text and "fullscreen" in text
    pipe.release()


class _FakeCtx:
    def __init__(self, renderer):
        self.info = {"GL_RENDERER": renderer}


@pytest.mark.parametrize("renderer, method", [
    ("llvmpipe (LLVM 15.0.6, 256 bits)", "sync"),
    ("softpipe", "sync"),
    ("NVIDIA H100 80GB HBM3/PCIe/SSE2", "query"),
    ("AMD Radeon RX 7900 XTX (radeonsi, navi31, LLVM 17.0.6, DRM 3.57)", "query"),
    ("", "query"),
], ids=["llvmpipe", "softpipe", "nvidia", "radeonsi", "unknown"])
def test_timing_method_follows_the_renderer(renderer, method):
    from enigma_runtime.debug import timing_method_for

    assert timing_method_for(_FakeCtx(renderer)) == method


@pytest.mark.gl
@pytest.mark.parametrize("method", ["query", "sync"])
def test_both_timing_methods_time_every_pass(gl, built, scene, method):
    import time

    manifest, _ = built("blend")
    pipe = _pipeline(gl, built, "blend")
    pipe.timing_method = method
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS, timings=True)
    start = time.perf_counter()
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS, timings=True)
    wall_ms = (time.perf_counter() - start) * 1e3
    assert pipe._timer.method == method
    assert list(pipe.last_timings) == [p["id"] for p in manifest["passes"]]
    assert all(v >= 0.0 for v in pipe.last_timings.values())
    if method == "sync":
        # Each pass is finished and timed on its own: the intervals lie inside the frame's wall time.
        assert sum(pipe.last_timings.values()) <= wall_ms
    pipe.release()


@pytest.mark.gl
def test_untimed_render_keeps_the_last_timings(gl, built, scene):
    pipe = _pipeline(gl, built, "constants")
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert pipe.last_timings is None
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS, timings=True)
    kept = pipe.last_timings
    pipe.render(scene, meshes=NO_MESHES, atlas=WHITE_ATLAS)
    assert pipe.last_timings is kept and "composite" in kept
    pipe.release()


# A culling camera west of the 128-block world, looking further west (yaw 90 = -X).
AWAY = {"position": (-40.0, 80.0, 64.0), "yaw": 90.0, "pitch": 0.0}


@pytest.mark.gl
def test_cull_camera_looking_away_culls_every_region(gl, built, scene, world_meshes):
    from enigma_runtime.debug import region_overlay
    from enigma_runtime.scene import Camera

    pipe = _pipeline(gl, built, "constants")
    image = pipe.render(scene, meshes=world_meshes, atlas=WHITE_ATLAS)
    own = pipe.cull_stats()
    drawn = pipe.read_target("depthtex0")
    assert own.total == 4 and own.visible >= 1
    assert (drawn < 1.0).any()

    pipe.cull_camera = Camera(**AWAY)
    culled_image = pipe.render(scene, meshes=world_meshes, atlas=WHITE_ATLAS)
    stats = pipe.cull_stats()
    assert (stats.visible, stats.culled) == (0, own.total)
    # Culled terrain is not drawn: only the sky, clouds and celestial quads are left in the depth.
    culled_depth = pipe.read_target("depthtex0")
    assert (culled_depth >= drawn).all() and (culled_depth > drawn).any()
    # composite paints every pixel one colour, so the overlay is all that differs.
    assert (culled_image == image).all()
    overlay = region_overlay(pipe, culled_image)
    changed = np.any(overlay != culled_image, axis=2)
    assert changed.any()
    red = (overlay[..., 0] > 200) & (overlay[..., 1] < 100)
    green = (overlay[..., 1] > 200) & (overlay[..., 0] < 100)
    assert red.any() and not green.any()
    pipe.release()


@pytest.mark.gl
def test_render_cli_debug_options(runner, tmp_path, gl):
    from enigma_pack.cli.render import render

    dump = tmp_path / "dump"
    r = runner.invoke(render, [str(PACKS / "constants"), "--size", "32x18", "-o", str(tmp_path / "x.png"),
                               "--format", "concise", "--timings", "--frames", "2",
                               "--dump-targets", str(dump), "--check-finite", "--debug", "regions"])
    assert r.exit_code == 0, r.output
    assert "GPU time per pass (median of 2 frames)" in r.output and "composite" in r.output
    assert "regions:" in r.output and "visible" in r.output
    assert (dump / "contact_sheet.png").is_file() and (dump / "08_composite_colortex0_alt.png").is_file()
    assert (tmp_path / "x.png").is_file()


@pytest.mark.gl
def test_render_cli_check_finite_fails_on_nan(runner, tmp_path, gl, pack_dir):
    from enigma_pack.cli.render import render

    r = runner.invoke(render, [str(pack_dir("nan")), "--size", "64x36", "-o", str(tmp_path / "x.png"),
                               "--format", "concise", "--check-finite"])
    assert r.exit_code == 1, r.output
    line = next(ln for ln in r.output.splitlines() if "EP444" in ln)
    assert "/nan/shaders/composite1.fsh:1:1: EP444" in line
    assert "`colortex3`" in line and "30 of 2304 pixels" in line
    assert (tmp_path / "x.png").is_file()  # the image is still written


def test_render_cli_cull_camera_needs_a_scene_camera(runner, tmp_path):
    from enigma_pack.cli.render import render

    r = runner.invoke(render, [str(PACKS / "constants"), "-o", str(tmp_path / "x.png"), "--format", "concise",
                               "--cull-camera"])
    assert r.exit_code == 1
    assert "EP447" in r.output and "cull_camera" in r.output
    assert not (tmp_path / "x.png").exists()


@pytest.mark.gl
def test_render_reports_its_progress_pass_by_pass(tmp_path):
    from enigma_pack.app.render import DebugOptions, render_pack

    seen = []
    result = render_pack(PACKS / "shadows", None, size=(32, 18),
                         debug=DebugOptions(frames=2, progress=lambda what, done, total: seen.append((what, done, total))))
    assert result.failure is None
    whats = [w for w, _d, _t in seen]
    assert whats[0] == "building" and whats[1].startswith("compiling ")
    frames = [w for w in whats if w.startswith("frame ")]
    assert any(w.startswith("frame 1 · ") for w in frames) and any(w.startswith("frame 2 · ") for w in frames)
    passes = [(d, t) for w, d, t in seen if w.startswith("frame ")]
    assert all(1 <= d <= t for d, t in passes) and passes[-1][0] == passes[-1][1]  # a frame ends at its last pass
