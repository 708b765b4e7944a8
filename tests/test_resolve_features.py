"""Resolve-stage features seen through a build: dimensions, disabled programs, directives read from
active code only, custom textures with sidecars, materials, custom uniforms, compute dispatch."""

from __future__ import annotations

import json
import struct
import zlib

from enigma_pack.build import build_pack
from enigma_pack.resolve.resolver import Selection

FSH = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"


def _png(w: int, h: int) -> bytes:
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + b"\x80\x80\x80\xff" * w for _ in range(h))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def _build(pack, out, **sel):
    r = build_pack(pack, out, Selection(**sel))
    assert r.ok, [d.concise() for d in r.errors]
    return r, json.loads((out / "manifest.json").read_text())


def _ids(m):
    return [p["id"] for p in m["passes"]]


def test_dimension_properties_maps_folders(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/dimension.properties": "dimension.world_hot = minecraft:the_nether\ndimension.world_cold = the_end\n",
            "shaders/composite.fsh": FSH,
            "shaders/world_hot/composite1.fsh": FSH,
            "shaders/world_cold/composite2.fsh": FSH,
        }
    )
    _, base = _build(pack, tmp_path / "a")
    _, hot = _build(pack, tmp_path / "b", dimension="nether")
    _, cold = _build(pack, tmp_path / "c", dimension="end")
    assert "composite" in _ids(base) and "composite1" not in _ids(base)
    # A dimension folder is a complete program set of its own: no merging with the root programs.
    assert "composite1" in _ids(hot) and "composite" not in _ids(hot)
    assert "composite2" in _ids(cold)
    assert hot["selection"]["dimension"] == "world_hot"


def test_world0_is_base_for_every_dimension(make_pack, tmp_path):
    pack = make_pack({"shaders/composite.fsh": FSH, "shaders/world0/composite3.fsh": FSH})
    _, m = _build(pack, tmp_path / "a", dimension="nether")
    assert "composite3" in _ids(m) and "composite" not in _ids(m)


def test_program_enabled_expression_disables_pass(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/shaders.properties": "program.composite1.enabled = BLOOM\n",
            "shaders/composite.fsh": "#version 330 core\n//#define BLOOM // bloom\n#ifdef BLOOM\n#endif\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
            "shaders/composite1.fsh": FSH,
        }
    )
    r, m = _build(pack, tmp_path / "a")
    assert "composite1" not in _ids(m) and "composite1" in m["selection"]["disabled_programs"]
    assert any(d.code == "EP269" for d in r.diagnostics)
    _, m = _build(pack, tmp_path / "b", defines={"BLOOM": "true"})
    assert "composite1" in _ids(m)


def test_directives_in_inactive_code_are_invisible(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/composite.fsh": (
                "#version 330 core\n#ifdef NEVER\n/* RENDERTARGETS: 0,3 */\nconst int colortex3Format = RGBA16F;\n#endif\n"
                "/* RENDERTARGETS: 0,2 */\nlayout(location = 0) out vec4 a;\nlayout(location = 1) out vec4 b;\n"
                "void main() { a = vec4(1.0); b = vec4(0.0); }\n"
            ),
        }
    )
    _, m = _build(pack, tmp_path / "a")
    comp = next(p for p in m["passes"] if p["id"] == "composite")
    assert comp["draw_buffers"] == [0, 2]
    assert "colortex3" not in m["targets"] and "colortex2" in m["targets"]


def test_const_directives_set_formats_and_clears(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/composite.fsh": (
                "#version 330 core\n#define HDR_FORMAT RGBA16F\n/*\nconst int colortex2Format = R16G16B16A16_FLOAT;\n*/\n"
                "const bool colortex2Clear = false;\nconst vec4 colortex2ClearColor = vec4(0.5, 0.25, 0.0, 1.0);\n"
                "const float sunPathRotation = -30.0;\nconst int shadowMapResolution = 2048;\n"
                "/* RENDERTARGETS: 2 */\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
            ),
        }
    )
    _, m = _build(pack, tmp_path / "a")
    t = m["targets"]["colortex2"]
    assert (t["format"], t["clear"], t["clear_color"]) == ("RGBA16F", False, [0.5, 0.25, 0.0, 1.0])
    assert m["settings"]["sunPathRotation"] == -30.0
    assert m["shadow"]["shadowMapResolution"] == 2048


def test_custom_textures_with_sidecars_and_slots(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/bundle.json": "{}",
            "shaders/shaders.properties": (
                "texture.deferred.3 = textures/cloud-water.png\ntexture.composite.lut = /textures/lut.png\n"
                "texture.gbuffers.gaux1.2 = textures/lut.png\ntexture.noise = minecraft:dynamic/lightmap_1\n"
            ),
            "shaders/program/deferred.fsh": FSH,
            "shaders/program/composite.fsh": FSH,
            "shaders/textures/cloud-water.png": _png(4, 2),
            "shaders/textures/cloud-water.png.enigmeta": "filter: nearest\nwrap: clamp\nmipmaps: true\nformat: R8G8B8A8_UNORM\n",
            "shaders/textures/lut.png": _png(16, 1),
        }
    )
    _, m = _build(pack, tmp_path / "a")
    tex = {(t["stage"], t["name"]): t for t in m["textures"]}
    cw = tex[("deferred", "3")]
    assert (cw["slot"], cw["width"], cw["height"], cw["filter"], cw["wrap"], cw["mipmaps"], cw["format"]) == (
        3, 4, 2, "nearest", "clamp", True, "RGBA8")
    assert tex[("gbuffers", "gaux1")]["path"] == "assets/textures/lut.png"
    assert tex[("*", "noisetex")]["resource_kind"] == "lightmap"
    assert (tmp_path / "a" / "assets" / "textures" / "cloud-water.png").read_bytes()[:4] == b"\x89PNG"
    deferred = next(p for p in m["passes"] if p["id"] == "deferred")
    composite = next(p for p in m["passes"] if p["id"] == "composite")
    assert "3" in deferred["textures"] and "3" not in composite.get("textures", [])
    assert "lut" in composite["textures"]


def test_missing_texture_is_an_error(make_pack, tmp_path):
    pack = make_pack({"shaders/shaders.properties": "\ntexture.composite.lut = textures/nope.png\n", "shaders/composite.fsh": FSH})
    r = build_pack(pack, tmp_path / "a")
    (d,) = [d for d in r.errors]
    assert (d.code, d.span.path, d.span.line) == ("EP280", "shaders/shaders.properties", 2)


def test_materials_first_claim_wins_and_layers(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/block.properties": "block.10 = water stone\nblock.11 = stone:axis=y\nlayer.translucent = glass\n",
            "shaders/composite.fsh": FSH,
        }
    )
    r, m = _build(pack, tmp_path / "a")
    blocks = [(b["block"], b["id"]) for b in m["materials"]["blocks"]]
    assert ("minecraft:water", 10) in blocks and ("minecraft:stone", 10) in blocks
    assert m["materials"]["layers"]["minecraft:glass"] == "translucent"
    assert any(d.code == "EP142" for d in r.diagnostics)  # stone claimed twice


def test_custom_uniforms_reach_manifest_in_dependency_order(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/shaders.properties": (
                "uniform.float.sunHeight = clamp(sunDir + 1.0, 0.0, 1.0)\n"
                "variable.float.sunDir = sunPosition.y / 100.0\n"
            ),
            "shaders/composite.fsh": FSH,
        }
    )
    _, m = _build(pack, tmp_path / "a")
    names = [u["name"] for u in m["custom_uniforms"]]
    assert names == ["sunDir", "sunHeight"]
    assert m["custom_uniforms"][1]["depends"] == ["sunDir"]


def test_compute_programs_with_letters_run_before_their_slot(make_pack, tmp_path):
    csh = "#version 430\nlayout(local_size_x = 8, local_size_y = 8) in;\nconst ivec3 workGroups = ivec3(4, 2, 1);\nvoid main() {}\n"
    pack = make_pack(
        {
            "shaders/composite.fsh": FSH,
            "shaders/composite.csh": csh,
            "shaders/composite_a.csh": csh.replace("const ivec3 workGroups = ivec3(4, 2, 1);", "const vec2 workGroupsRender = vec2(0.5, 0.5);"),
            "shaders/composite_c.csh": csh,
        }
    )
    r, m = _build(pack, tmp_path / "a")
    ids = _ids(m)
    # composite.csh, composite_a.csh, then the fragment pass of the slot.
    assert ids.index("composite_compute") + 1 == ids.index("composite_a") == ids.index("composite") - 1
    comp = [p for p in m["passes"] if p["kind"] == "compute"]
    assert [(p["id"], p["work_groups"], p["work_groups_render"]) for p in comp] == [
        ("composite_compute", [4, 2, 1], None), ("composite_a", None, [0.5, 0.5])]
    assert m["programs"]["composite_compute"]["stages"]["compute"]["entry"] == "shaders/composite.csh"
    assert set(m["programs"]["composite"]["stages"]) == {"vertex", "fragment"}
    assert any(d.code == "EP263" for d in r.diagnostics)  # composite_c after the missing _b


def test_program_files_of_other_mods_are_a_note_not_an_unknown_name(make_pack, tmp_path):
    """`clrwl_*` (Colorwheel) and `physics_ocean` (Physics Mod) are known names that Iris does not
    run: a note (EP270) each, no pass; a misspelt program name is still EP262 with its suggestion."""
    fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    pack = make_pack({
        "shaders/composite.fsh": fs,
        "shaders/world0/clrwl_gbuffers.fsh": fs,
        "shaders/world0/clrwl_shadow.vsh": fs,
        "shaders/physics_ocean.fsh": fs,
        "shaders/composit1.fsh": fs,
    })
    r, m = _build(pack, tmp_path / "a")
    notes = sorted((d.span.path, d.severity.value) for d in r.diagnostics if d.code == "EP270")
    assert notes == [("shaders/physics_ocean.fsh", "info"), ("shaders/world0/clrwl_gbuffers.fsh", "info"),
                     ("shaders/world0/clrwl_shadow.vsh", "info")]
    assert "Colorwheel" in next(d.message for d in r.diagnostics if d.code == "EP270" and "clrwl" in d.span.path)
    unknown = [d for d in r.diagnostics if d.code == "EP262"]
    assert [d.span.path for d in unknown] == ["shaders/composit1.fsh"]
    assert unknown[0].help == "Did you mean `composite1`?"
    assert not any(p.get("program", "").startswith(("clrwl", "physics")) for p in m["passes"])


def test_setup_and_shadowcomp_dispatches_get_read_sides(make_pack, tmp_path):
    """Compute dispatches outside the flip groups read colour targets as their group sees them
    (`setup` before any flip, `shadowcomp` as the shadow pass) and may use shadow images; a pack
    with both (Alpha Piscium) ended the build in a KeyError."""
    cs = ("#version 430 core\nlayout(local_size_x = 8) in;\nconst ivec3 workGroups = ivec3(1, 1, 1);\n"
          "uniform sampler2D colortex1;\nuniform sampler2D shadowcolor0;\n"
          "layout(rgba8) uniform image2D shadowcolorimg1;\n"
          "void main() { imageStore(shadowcolorimg1, ivec2(0), texture(colortex1, vec2(0.5)) + texture(shadowcolor0, vec2(0.5))); }\n")
    pack = make_pack({
        "shaders/setup.csh": cs,
        "shaders/shadowcomp.csh": cs,
        "shaders/shadow.vsh": "#version 330 core\nin vec3 vaPosition;\nvoid main() { gl_Position = vec4(vaPosition, 1.0); }\n",
        "shaders/shadow.fsh": "#version 330 core\n/* RENDERTARGETS: 0 */\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
        "shaders/composite.fsh": ("#version 330 core\n/* RENDERTARGETS: 1 */\nout vec4 c;\n"
                                  "void main() { c = vec4(1.0); }\n"),
    })
    _, m = _build(pack, tmp_path / "a")
    computes = {p["group"]: p for p in m["passes"] if p["kind"] == "compute" and p["group"] in ("setup", "shadowcomp")}
    assert set(computes) == {"setup", "shadowcomp"}
    for p in computes.values():
        assert p["reads"]["colortex1"] == "main"
        assert "shadowcolorimg1" not in p["reads"]
    assert computes["setup"]["reads"]["shadowcolor0"] == "main"
    assert set(m["targets"]["shadowcolor1"]["written_by"]) == {p["id"] for p in computes.values()}


def test_per_buffer_blend_for_unwritten_buffer_warns(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/shaders.properties": "blend.composite.colortex5 = off\n",
            "shaders/composite.fsh": "#version 330 core\n/* RENDERTARGETS: 0 */\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n",
        }
    )
    r, _ = _build(pack, tmp_path / "a")
    (d,) = [d for d in r.diagnostics if d.code == "EP247"]
    assert (d.span.path, d.span.line) == ("shaders/shaders.properties", 1)


def test_mipmap_points_and_filters(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/shaders.properties": "mipmap.colortex3 = alpha_srgb\nmipmap.colortex4 = blurry\n",
            "shaders/composite.fsh": (
                "#version 330 core\nconst bool colortex3MipmapEnabled = true;\nconst bool gaux1MipmapEnabled = true;\n"
                "uniform sampler2D colortex3;\nuniform sampler2D colortex4;\nout vec4 c;\n"
                "void main() { c = textureLod(colortex3, vec2(0.5), 2.0) + textureLod(colortex4, vec2(0.5), 1.0); }\n"
            ),
        }
    )
    r = build_pack(pack, tmp_path / "a")
    bad = [d for d in r.diagnostics if d.code == "EP243"]
    assert bad and (bad[0].span.line, bad[0].help) == (2, "Use one of `box`, `alpha`, `srgb`, `alpha_srgb`")
    pack2 = make_pack({**{"shaders/shaders.properties": "mipmap.colortex3 = alpha_srgb\n"},
                       "shaders/composite.fsh": (pack / "shaders/composite.fsh").read_text()}, name="p2")
    _, m = _build(pack2, tmp_path / "b")
    comp = next(p for p in m["passes"] if p["id"] == "composite")
    assert comp["mipmaps"] == ["colortex3", "colortex4"]
    assert m["targets"]["colortex3"]["mipmap_filter"] == "alpha_srgb"
    assert m["targets"]["colortex4"]["mipmap_filter"] == "box"


# -- Iris feature flags -------------------------------------------------------

FEATURE_FSH = """#version 330 core
out vec4 c;
void main() {
    c = vec4(0.0);
#ifdef IRIS_FEATURE_BLOCK_EMISSION_ATTRIBUTE
    c.r = 1.0; // MARK_EMISSION
#endif
#ifdef IRIS_FEATURE_SEPARATE_HARDWARE_SAMPLERS
    c.g = 1.0; // MARK_HW_SAMPLERS
#endif
#ifdef IRIS_FEATURE_compute_shaders
    c.b = 1.0; // MARK_COMPUTE_AS_WRITTEN
#endif
#ifdef IRIS_FEATURE_PER_BUFFER_BLENDING
    c.a = 1.0; // MARK_NOT_OPTIONAL
#endif
}
"""


def test_optional_feature_flags_become_glsl_macros_only_when_supported(make_pack, tmp_path):
    pack = make_pack({
        "shaders/composite.fsh": FEATURE_FSH,
        "shaders/shaders.properties": "iris.features.optional = SEPARATE_HARDWARE_SAMPLERS BLOCK_EMISSION_ATTRIBUTE compute_shaders\n"
                                      "#ifdef IRIS_FEATURE_COMPUTE_SHADERS\nprogram.composite1.enabled = false\n#endif\n"
                                      "#ifdef IRIS_FEATURE_SEPARATE_HARDWARE_SAMPLERS\nprogram.composite.enabled = false\n#endif\n",
        "shaders/composite1.fsh": FSH,
    })
    r, m = _build(pack, tmp_path / "a")
    text = (tmp_path / "a" / m["programs"]["composite"]["stages"]["fragment"]["path"]).read_text()
    active = [ln for ln in text.splitlines() if "MARK_" in ln]
    # Supported and optional: defined, spelled as the pack wrote it; separate hardware samplers are not
    # implemented, so a pack sees them absent; a flag the pack did not list is not defined in GLSL.
    assert any("MARK_EMISSION" in ln for ln in active)
    assert any("MARK_COMPUTE_AS_WRITTEN" in ln for ln in active)
    assert not any("MARK_HW_SAMPLERS" in ln for ln in active)
    assert not any("MARK_NOT_OPTIONAL" in ln for ln in active)
    # shaders.properties sees every supported flag by its enum name, listed or not (not the others).
    assert "composite1" not in _ids(m) and "composite" in _ids(m)
    assert not [d for d in r.diagnostics if d.code == "EP248"]


def test_required_feature_that_is_not_implemented_is_reported(make_pack, tmp_path):
    pack = make_pack({
        "shaders/composite.fsh": FSH,
        "shaders/shaders.properties": "# needs\niris.features.required = COMPUTE_SHADERS SSBO REVERSED_CULLING CUSTOM_IMAGES WARP_DRIVE\n",
    })
    r, _ = _build(pack, tmp_path / "a")
    found = sorted((d.span.line, d.message) for d in r.diagnostics if d.code == "EP248")
    assert [line for line, _ in found] == [2, 2]
    assert "`REVERSED_CULLING` is not implemented" in found[0][1] + found[1][1]
    assert "`WARP_DRIVE` is not an Iris feature flag" in found[0][1] + found[1][1]
